"""``collect_driving``: 280×210 images with their 13 true indicators (and the controller's
steering) while the controller drives on true indicators with injected perturbations.

Episodes of ``episode_steps`` control steps each run on a fresh road: 1, 2 and 3 lanes in turn,
a random traffic density, asphalt texture, jitter. Perturbations (each drawn per step with a
small probability, lasting a few seconds): a steering bias that drifts the host onto and over
markings before the controller recovers, and inflated car distances fed to the controller so
it closes in on the car ahead (close approaches). Episode ``e`` goes to split
``split_cycle[e % len]`` (train / val / test: disjoint roads); each episode draws its road,
traffic and perturbations from its own generator ``numpy.random.default_rng([seed, e])``, so a
road is named by (seed, episode) and never coincides with a ``drive`` road (those come from a
single integer seed). *Test* roads are drawn with textures, body shapes and colours that no
train or val road uses (the paper holds out tracks and cars); val roads look like train roads
and serve model selection only, unless ``val_held_out`` gives them textures and colours of their
own, which no train road uses either (docs/driving.md "Splits and roads"). Output folder: ``images.npy`` (N×210×280×3 uint8 RGB),
``labels.parquet`` (``episode``, ``split``, ``step``, the 13 indicators in physical units,
``steer`` rad, ``speed`` m/s, ``n_lanes``, ``texture_id``, ``view_dtheta`` rad and
``view_dd`` m: the augmentation's heading and lateral offsets, 0 for unchanged frames),
``report.json``.
"""

from __future__ import annotations

import copy
import dataclasses
import errno
import logging
import multiprocessing as mp
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from kitti_affordance.core.config import at_least, fraction, one_of, positive
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import atomic_path, remove_stale_temps, write_parquet, write_report
from kitti_affordance.core.indicators import DIST_CAP, INDEX, NAMES
from kitti_affordance.core.progress import progress_bar
from kitti_affordance.core.workers import worker_initializer
from kitti_affordance.driving.controller import Controller, ControllerConfig
from kitti_affordance.sim.camera import TORCS_SIZE, preset
from kitti_affordance.sim.render import Jitter, Renderer
from kitti_affordance.sim.road import Road
from kitti_affordance.sim.scene import PALETTE, SHAPES
from kitti_affordance.sim.traffic import TrafficParams
from kitti_affordance.sim.world import World

log = logging.getLogger(__name__)
DIST_NAMES = ("dist_LL", "dist_MM", "dist_RR", "dist_L", "dist_R")


@dataclass(frozen=True)
class CollectConfig:
    """collect_driving settings (SI units)."""

    episode_steps: int = at_least(600, 1)  # control steps per road (60 s at 10 Hz)
    record_every: int = at_least(3, 1)  # keep every n-th control step
    split_cycle: tuple[str, ...] = one_of(("train", "train", "train", "val", "test", "train", "train", "train",
                                           "train", "test"), "train", "val", "test")  # split of episode e: [e % len]
    density_max: float = at_least(20.0, 0)  # traffic density drawn uniform in [0, this] cars/km/lane
    drift_prob: float = fraction(0.01)  # per step: start a steering drift
    drift_steer: tuple[float, float] = at_least((0.01, 0.03), 0, increasing=True)  # rad, either side
    drift_s: tuple[float, float] = positive((1.0, 3.0), increasing=True)
    close_prob: float = fraction(0.03)  # per step: start a close approach
    close_factor: float = positive(2.5)  # distances fed to the controller are multiplied by this
    close_s: tuple[float, float] = positive((3.0, 6.0), increasing=True)
    jitter: float = at_least(0.5, 0)
    test_textures_mod: int = at_least(8, 1)  # texture ids ≡ 7 (mod 8) are test-only
    test_shapes: tuple[int, ...] = at_least((4,), 0)  # coupe: test-only body shape
    test_colours: int = at_least(4, 0)  # the last 4 palette colours are test-only
    val_held_out: bool = False  # val roads hold out appearance too: texture ids ≡ 6 (mod 8) and val_colours
    val_colours: int = at_least(2, 0)  # with val_held_out: the palette colours before the test-only ones, val and test only
    view_prob: float = fraction(0.5)  # share of recorded frames rendered from an offset pose (0: none)
    view_angle: float = at_least(0.3, 0)  # rad: heading offset uniform in ±this
    view_shift: float = at_least(1.2, 0)  # m: lateral offset uniform in ±this (kept on the road)


def _offset_view(world: World, ctrl: Controller, renderer: Renderer, jitter: Jitter,
                 rng: np.random.Generator, cfg: CollectConfig) -> tuple[np.ndarray, np.ndarray, float, float, float]:
    """(image, indicators, steering, dθ, dd) of the host's pose turned by dθ and moved by dd
    (road frame; the host is restored afterwards). The steering is what a copy of the
    controller commands there, so the reflex labels steer back."""
    st = world.host.state
    theta, d = st.theta, st.d
    dtheta = float(rng.uniform(-cfg.view_angle, cfg.view_angle))
    half = 0.5 * world.host.params.width
    dd = float(np.clip(d + rng.uniform(-cfg.view_shift, cfg.view_shift), half, world.road.width - half) - d)
    st.theta, st.d = theta + dtheta, d + dd
    try:
        image = renderer.render(world.scene(), jitter, rng)
        truth = world.indicators()
        steer = copy.deepcopy(ctrl, {id(ctrl.config): ctrl.config}).step(truth, st.v).steer  # config: frozen
    finally:
        st.theta, st.d = theta, d
    return image, truth, steer, dtheta, dd


SPLITS = ("train", "val", "test")


def _check_splits(cfg: CollectConfig) -> None:
    """:class:`BadInput` for a split cycle with unknown names, or a val hold-out with no room left."""
    bad = [s for s in cfg.split_cycle if s not in SPLITS]
    if not cfg.split_cycle or bad:
        raise BadInput(None, f"split_cycle must be a non-empty list of train / val / test, got {list(cfg.split_cycle)}")
    if cfg.val_held_out and (cfg.test_textures_mod < 3 or len(PALETTE) - cfg.test_colours - cfg.val_colours < 1):
        raise BadInput(None, f"val_held_out needs test_textures_mod >= 3 and a colour left for train roads "
                             f"({len(PALETTE)} palette colours, test_colours {cfg.test_colours}, val_colours {cfg.val_colours})")


def _texture_for(split: str, tex: int, cfg: CollectConfig) -> int:
    """Texture id of a ``split`` road drawn as ``tex``: test roads take the residue m − 1 (mod
    ``test_textures_mod`` = m), and with ``val_held_out`` val roads m − 2; other roads step down
    past the held-out residues (to m − 2, or m − 3 with ``val_held_out``) within their block of m."""
    m = cfg.test_textures_mod
    held = (m - 1, m - 2) if cfg.val_held_out else (m - 1,)
    own = {"test": m - 1, "val": m - 2 if cfg.val_held_out else None}.get(split)
    if own is not None:
        return tex - tex % m + own
    if tex % m in held:
        return tex - tex % m + m - 1 - len(held)
    return tex


def _colours_for(split: str, cfg: CollectConfig) -> np.ndarray:
    """Palette indices a ``split`` road's cars are drawn from: all on test roads; on val roads all
    but the test-only ones; on train roads (and on val roads without ``val_held_out``) all but
    the test-only ones and, with ``val_held_out``, the val-only ones before them."""
    n_col = len(PALETTE) - cfg.test_colours
    if split == "test":
        return np.arange(len(PALETTE))
    if split == "val" or not cfg.val_held_out:
        return np.arange(n_col)
    return np.arange(n_col - cfg.val_colours)


def _episode_world(rng: np.random.Generator, ep: int, split: str, cfg: CollectConfig,
                   length: float) -> World:
    lanes = 1 + ep % 3
    road = Road.random(rng, n_lanes=lanes, length=length)
    road = dataclasses.replace(road, texture_id=int(_texture_for(split, road.texture_id, cfg)))
    all_shapes = np.arange(len(SHAPES))
    held = np.isin(all_shapes, cfg.test_shapes)
    shapes = tuple(int(s) for s in (all_shapes if split == "test" else all_shapes[~held]))
    traffic = TrafficParams(density=float(rng.uniform(0.0, cfg.density_max)))
    return World.random(rng, road=road, traffic=traffic, start_speed=float(rng.uniform(8.0, 20.0)),
                        bodies=shapes, colors=_colours_for(split, cfg))


def _perturbed_command(world: World, truth: np.ndarray, ctrl: Controller, rng: np.random.Generator,
                       cfg: CollectConfig, state: dict[str, float]) -> tuple[Any, float]:
    """The controller's command on the true indicators ``truth`` with the close-approach and drift perturbations
    (their remaining seconds and the drift bias live in ``state``); returns (cmd, steer applied)."""
    seen = truth.copy()
    if state["close_left"] <= 0 and rng.random() < cfg.close_prob:
        state["close_left"] = rng.uniform(*cfg.close_s)
    if state["close_left"] > 0:
        idx = [INDEX[n] for n in DIST_NAMES]
        active = seen[idx] < DIST_CAP
        seen[idx] = np.where(active, np.minimum(seen[idx] * cfg.close_factor, DIST_CAP), seen[idx])
        state["close_left"] -= world.control_dt
    cmd = ctrl.step(seen, world.host.state.v)
    if state["drift_left"] <= 0 and rng.random() < cfg.drift_prob:
        state["drift_left"] = rng.uniform(*cfg.drift_s)
        state["bias"] = rng.choice([-1.0, 1.0]) * rng.uniform(*cfg.drift_steer)
    steer = cmd.steer + (state["bias"] if state["drift_left"] > 0 else 0.0)
    state["drift_left"] -= world.control_dt
    return cmd, steer


@dataclass
class _Episode:
    """One episode's recording: frames (k×210×280×3 uint8), their label rows, and whether a
    collision ended it (after its last frame)."""

    images: np.ndarray | None
    rows: list[dict[str, Any]]
    collided: bool
    spool: str | None = None  # the frames in this temporary file instead (from a pool worker)


def _record_episode(seed: int, ep: int, cap: int, cfg: CollectConfig) -> _Episode:
    """Drive episode ``ep`` on its own road (generator ``default_rng([seed, ep])``) and record
    at most ``cap`` frames (it stops at the ``cap``-th). An episode cut at a cap is a prefix of
    the uncut one: its first k frames do not depend on ``cap`` ≥ k."""
    split = cfg.split_cycle[ep % len(cfg.split_cycle)]
    rng = np.random.default_rng([seed, ep])
    renderer = _renderer()
    world = _episode_world(rng, ep, split, cfg, cfg.episode_steps * 25.0 * 0.1 + 500.0)
    ctrl = Controller(ControllerConfig(max_accel=world.host.params.max_accel,
                                       max_decel=world.host.params.max_decel))
    jitter = Jitter.draw(rng, cfg.jitter)
    state = {"drift_left": 0.0, "close_left": 0.0, "bias": 0.0}
    images = np.empty((min(cap, _frames_per_episode(cfg)), TORCS_SIZE[1], TORCS_SIZE[0], 3), np.uint8)
    rows: list[dict[str, Any]] = []
    for step in range(cfg.episode_steps):  # one control step per iteration
        truth = world.indicators()
        cmd, steer = _perturbed_command(world, truth, ctrl, rng, cfg, state)
        if step % cfg.record_every == 0:
            k = len(rows)
            rec, rec_steer, dtheta, dd = truth, cmd.steer, 0.0, 0.0
            if cfg.view_prob > 0 and rng.random() < cfg.view_prob:
                images[k], rec, rec_steer, dtheta, dd = _offset_view(world, ctrl, renderer, jitter, rng, cfg)
            else:
                images[k] = renderer.render(world.scene(), jitter, rng)
            row = {"episode": ep, "split": split, "step": step}
            row.update({n: float(rec[i]) for i, n in enumerate(NAMES)})
            row.update({"steer": rec_steer, "speed": world.host.state.v,
                        "n_lanes": world.road.n_lanes, "texture_id": world.road.texture_id,
                        "view_dtheta": dtheta, "view_dd": dd})
            rows.append(row)
            if len(rows) >= cap:
                return _Episode(images[: len(rows)], rows, False)
        if world.step(steer, cmd.throttle, cmd.brake).collisions:
            return _Episode(images[: len(rows)], rows, True)
    return _Episode(images[: len(rows)], rows, False)


SPOOL_NAME = "images_spool"  # a worker's frames: ``.images_spool.<pid>.<random>.tmp`` in the output folder
_FRAME_BYTES = TORCS_SIZE[0] * TORCS_SIZE[1] * 3


def _record_to_spool(seed: int, ep: int, cap: int, cfg: CollectConfig, folder: str) -> _Episode:
    """:func:`_record_episode` in a pool worker, its frames written to a temporary file in
    ``folder`` so that only the file's name goes back through the pool's pipe (not 35 MB that
    the worker would pickle and the parent unpickle: a sixth of the machine's CPU at 6,000 frames)."""
    res = _record_episode(seed, ep, cap, cfg)
    fd, tmp = tempfile.mkstemp(prefix=f".{SPOOL_NAME}.{os.getpid()}.", suffix=".tmp", dir=folder)
    with os.fdopen(fd, "wb") as fh:
        fh.write(memoryview(np.ascontiguousarray(res.images)).cast("B"))
    return _Episode(None, res.rows, res.collided, tmp)


def _append_frames(out_fd: int, res: _Episode, used: int) -> None:
    """Append the first ``used`` frames of an episode to the open file ``out_fd``: from its array,
    or copied in the kernel from its spool file (then removed)."""
    if res.spool is None:
        _write_all(out_fd, memoryview(np.ascontiguousarray(res.images[:used])).cast("B"))
        return
    left = used * _FRAME_BYTES
    with open(res.spool, "rb", buffering=0) as src:
        while left > 0:
            n = _copy_some(src.fileno(), out_fd, left)
            if n == 0:
                raise BadInput(res.spool, f"a worker's frames end {left} bytes early")
            left -= n
    os.unlink(res.spool)


def _copy_some(src_fd: int, dst_fd: int, count: int) -> int:
    """Copy up to ``count`` bytes at the files' offsets: in the kernel where the file system can
    (``copy_file_range``), else through a 16 MB buffer. Returns the bytes copied (0: end of file)."""
    try:
        return os.copy_file_range(src_fd, dst_fd, count)
    except OSError as err:
        if err.errno not in (errno.EXDEV, errno.ENOSYS, errno.EOPNOTSUPP, errno.EINVAL):
            raise
    chunk = os.read(src_fd, min(count, 1 << 24))
    _write_all(dst_fd, memoryview(chunk))
    return len(chunk)


def _write_all(fd: int, view: memoryview) -> None:
    """Write every byte of ``view`` to ``fd`` (``os.write`` may write fewer at a time)."""
    while view:
        view = view[os.write(fd, view):]


def _frames_per_episode(cfg: CollectConfig) -> int:
    """Frames an episode records when nothing ends it early."""
    return -(-cfg.episode_steps // cfg.record_every)


_RENDERER: list[Renderer] = []


def _renderer() -> Renderer:
    """This process's 280×210 renderer (built once: it caches per-road tables)."""
    if not _RENDERER:
        _RENDERER.append(Renderer(preset("torcs")))
    return _RENDERER[0]


IN_FLIGHT_PER_WORKER = 4  # episodes queued per worker (≤ 4 × 35 MB of images each): none waits for a slower one


def _episodes_in_order(frames: int, seed: int, cfg: CollectConfig, workers: int, spool: Path):
    """Yield (episode index, its recording, frames used of it) in episode order until
    ``frames`` frames are out.

    Episodes run in ``workers`` forked processes, each asked for as many frames as the set
    still needs if every episode before it runs to its end. When an earlier one ends early
    (a collision) and a later one was cut short of what is then needed, that one is driven
    again with the larger cap; being a prefix, its frames are the same. So the output does not
    depend on ``workers``."""
    per_ep = _frames_per_episode(cfg)
    pool = mp.get_context("fork").Pool(workers, **worker_initializer()) if workers > 1 else None
    try:
        pending: dict[int, tuple[Any, int]] = {}  # ep -> (async result or _Episode, cap)
        given, ep_next, ep_out = 0, 0, 0
        while given < frames:
            promised = given + sum(cap for _, cap in pending.values())
            while len(pending) < IN_FLIGHT_PER_WORKER * workers and promised < frames:
                cap = min(per_ep, frames - promised)
                pending[ep_next] = (_submit(pool, seed, ep_next, cap, cfg, spool), cap)
                ep_next, promised = ep_next + 1, promised + cap
            job, cap = pending.pop(ep_out)
            res = job.get() if pool else job
            need = frames - given
            if len(res.rows) < need and len(res.rows) == cap and not res.collided and cap < per_ep:
                log.debug("episode %d was cut at %d frames and %d are needed: driven again", ep_out, cap, need)
                if res.spool is not None:
                    os.unlink(res.spool)
                res = _record_episode(seed, ep_out, min(per_ep, need), cfg)  # cut too short: again
            used = min(len(res.rows), need)
            yield ep_out, res, used
            given, ep_out = given + used, ep_out + 1
    finally:
        if pool:
            pool.terminate()
            pool.join()
            remove_stale_temps(spool, SPOOL_NAME)  # the workers are gone: what they left is stale


def _submit(pool, seed: int, ep: int, cap: int, cfg: CollectConfig, spool: Path):
    """Episode ``ep`` started in ``pool`` (an async result), or run here when there is none."""
    if pool is None:
        return _record_episode(seed, ep, cap, cfg)
    return pool.apply_async(_record_to_spool, (seed, ep, cap, cfg, str(spool)))


def collect_driving(out: str | Path, frames: int, seed: int, config: CollectConfig | None = None,
                    progress: bool = True, workers: int = 1) -> dict[str, Any]:
    """Drive and record ``frames`` samples into ``out`` (see the module docstring), episodes
    in ``workers`` processes (the output is the same for any ``workers``)."""
    t0 = time.time()
    cfg = config or CollectConfig()
    if frames < 1:
        raise BadInput(None, f"--frames must be ≥ 1, got {frames}")
    if workers < 1:
        raise BadInput(None, f"--workers must be ≥ 1, got {workers}")
    _check_splits(cfg)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = []
    ep = collisions = 0
    _renderer()  # built before the workers fork, so they share it
    with progress_bar(total=frames, unit="frame", desc="collect_driving", disable=not progress) as bar, \
            atomic_path(out / "images.npy") as tmp, open(tmp, "wb", buffering=0) as fh:
        # the .npy header, then the frames as they come, in order (memory: the episodes in flight)
        np.lib.format.write_array_header_1_0(fh, {"descr": "|u1", "fortran_order": False,
                                                  "shape": (frames, TORCS_SIZE[1], TORCS_SIZE[0], 3)})
        for ep_i, res, used in _episodes_in_order(frames, seed, cfg, workers, out):
            _append_frames(fh.fileno(), res, used)
            # a collision counts where a one-process run meets it: after the episode's last frame,
            # unless that frame completed the set
            collisions += int(res.collided and used == len(res.rows) and len(rows) + used < frames)
            rows += res.rows[:used]
            ep = ep_i + 1
            bar.update(used)
    labels = pd.DataFrame(rows)
    write_parquet(out / "labels.parquet", labels)
    report = {
        "command": "collect_driving", "inputs": {},
        "outputs": [str(out / "images.npy"), str(out / "labels.parquet")],
        "did": {"frames": frames, "episodes": ep, "seed": seed, "workers": workers,
                **{f"{n}_frames": int((labels["split"] == n).sum()) for n in SPLITS},
                "road_seed": "numpy.random.default_rng([seed, episode])",
                "roads": {n: sorted(int(e) for e in set(labels.loc[labels["split"] == n, "episode"]))
                          for n in SPLITS},
                "lanes": {str(k): int(v) for k, v in labels["n_lanes"].value_counts().items()},
                "episodes_ended_by_collision": collisions, "config": dataclasses.asdict(cfg)},
        "skipped": [], "seconds": round(time.time() - t0, 2),
    }
    write_report(out, report)
    log.info("collected %d frames over %d episodes in %.1f s (roads: %s)", frames, ep, report["seconds"],
             report["did"]["roads"])
    return report
