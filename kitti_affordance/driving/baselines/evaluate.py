"""The paper's hand-made-feature baselines for the 13 affordance indicators (Tables 1 and 3).

- ``gist-whole`` / ``gist-half``: GIST descriptors (:mod:`kitti_affordance.driving.baselines.gist`) of a
  ``collect_driving`` set's 280×210 images → 13 SVR + 6 SVC (:mod:`.baselines.affordance_svr`),
  trained on the two-lane roads of the *train* split (at most ``max_train`` samples, the paper's
  libsvm-sized subset), scored on the whole held-out *test* split;
- ``lane``: the lane-marking detector (:mod:`kitti_affordance.driving.baselines.lane_detector`) at
  640×480 on one traffic-free road, its top two markings → 8 SVR + 6 SVC. Its data set (train
  and test episodes on the same road, as in the paper) is rendered by :func:`collect_lane_set`
  into the ``data`` folder when that folder holds none yet.

Scoring (:func:`table_mae`): mean absolute error per indicator (rad for ``angle``, m else)
over the test samples whose true indicator is active; the ``dist_*`` columns only where the
true distance lies in [2, 50] m (the paper's Table 1). A prediction that calls an active
indicator inactive is scored at its sentinel, so missed states cost their full error.
"""

from __future__ import annotations

import dataclasses
import hashlib
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from kitti_affordance.core.config import any_number, at_least, fraction, load_config, positive, ranged
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import atomic_path, write_csv, write_json, write_parquet, write_report
from kitti_affordance.core.indicators import INDEX, NAMES
from kitti_affordance.core.progress import progress_bar
from kitti_affordance.core.resources import config_path
from kitti_affordance.driving.baselines.svr import LANE_INDICATORS, AffordanceSVR, SVRParams
from kitti_affordance.eval.table1 import format_header, format_row, table_mae
from kitti_affordance.sim.camera import TORCS_SIZE

log = logging.getLogger(__name__)
KINDS = ("gist-whole", "gist-half", "lane")


@dataclass(frozen=True)
class GistBaselineConfig:
    """configs/gist.yaml: descriptor, training subset and SVR/SVC settings."""

    size: int = at_least(128, 8)
    n_scales: int = at_least(4, 1)
    n_orientations: int = at_least(8, 1)
    grid: int = at_least(4, 1)
    wavelength: float = positive(4.0)
    sigma_per_wavelength: float = positive(0.56)
    prefilter_sigma: float = positive(6.0)
    train_lanes: int = at_least(2, 0)  # train on roads with this many lanes only (0: all)
    max_train: int = at_least(4000, 1)  # samples per model at most
    svr_c: float = positive(1.0)
    svr_epsilon: float = at_least(0.01, 0)
    svc_c: float = positive(1.0)
    seed: int = at_least(0, 0)


@dataclass(frozen=True)
class LaneBaselineConfig:
    """configs/lane_baseline.yaml: the traffic-free 640×480 set, detector and SVR/SVC settings."""

    # data set (rendered when the --data folder holds none)
    n_lanes: int = at_least(3, 1)
    road_length: float = at_least(4000.0, 200)
    train_frames: int = at_least(1000, 1)
    test_frames: int = at_least(1000, 1)
    episode_steps: int = at_least(300, 1)
    record_every: int = at_least(3, 1)
    drift_prob: float = fraction(0.03)
    drift_steer: tuple[float, float] = at_least((0.01, 0.04), 0, increasing=True)
    drift_s: tuple[float, float] = positive((1.0, 3.0), increasing=True)
    set_seed: int = at_least(8, 0)
    width: int = at_least(640, 16)
    height: int = at_least(480, 16)
    focal: float = positive(457.142857)  # px: the torcs preset's 200 px × 640/280 (same field of view)
    cam_forward: float = any_number(0.3)
    cam_up: float = positive(1.25)
    # detector
    x_near: float = at_least(5.0, 0)
    x_far: float = positive(35.0)
    y_half: float = positive(8.0)
    quantile: float = ranged(0.975, 0, 1, lo_open=True)
    band: float = positive(0.35)
    inlier: float = positive(0.1)
    anchors: tuple[float, ...] = at_least((0.0, 10.0, 20.0), 0)
    # SVR / SVC
    max_train: int = at_least(4000, 1)
    svr_c: float = positive(1.0)
    svr_epsilon: float = at_least(0.01, 0)
    svc_c: float = positive(1.0)
    seed: int = at_least(0, 0)


# ---------------------------------------------------------------------------------- data
def _read_collected(root: Path) -> tuple[np.ndarray, pd.DataFrame]:
    from kitti_affordance.driving.nets import read_driving_set

    return read_driving_set(root)


def lane_camera(cfg: LaneBaselineConfig):
    """The lane baseline's level pinhole camera (``width × height``, the torcs field of view)."""
    from kitti_affordance.sim.camera import Camera

    return Camera(cfg.width, cfg.height, cfg.focal, cfg.focal, (cfg.width - 1) / 2, (cfg.height - 1) / 2,
                  forward=cfg.cam_forward, up=cfg.cam_up)


def lane_detector(cfg: LaneBaselineConfig):
    from kitti_affordance.driving.baselines.lane_detector import LaneDetector, LaneDetectorParams

    params = LaneDetectorParams(x_near=cfg.x_near, x_far=cfg.x_far, y_half=cfg.y_half, quantile=cfg.quantile,
                                band=cfg.band, inlier=cfg.inlier, anchors=cfg.anchors, seed=cfg.seed)
    return LaneDetector(lane_camera(cfg), params)


def _refuse_other_data_set(out: Path) -> None:
    """BadInput when ``out`` holds a data set that is not a lane set (rendering would overwrite it)."""
    if (out / "lane_features.npy").exists():
        return
    found = [n for n in ("images.npy", "labels.parquet") if (out / n).exists()]
    if found:
        raise BadInput(out, f"holds a data set ({', '.join(found)}) but no lane set (lane_features.npy): "
                            "the lane set is rendered into --data, which would overwrite it; "
                            "give a new folder for the lane set")


@dataclass
class _LaneSetBuffer:
    """The lane set being recorded: preallocated features and images, label rows, frames per split."""

    want: dict[str, int]
    images: np.ndarray  # N×210×280×3 uint8
    feats: np.ndarray  # N×8
    rows: list[dict[str, Any]] = field(default_factory=list)
    got: dict[str, int] = field(default_factory=lambda: {"train": 0, "test": 0})

    def full(self, split: str) -> bool:
        return self.got[split] >= self.want[split]


def _lane_episode(buf: _LaneSetBuffer, road: Any, cfg: LaneBaselineConfig, rng: np.random.Generator,
                  split: str, ep: int, renderers: tuple[Any, Any], det: Any, bar: Any) -> None:
    """Drive one traffic-free episode on ``road`` with the paper's controller on true indicators
    and random steering drifts, recording every ``record_every``-th step into ``buf``."""
    from kitti_affordance.driving.baselines.lane_detector import marking_features
    from kitti_affordance.driving.controller import Controller, ControllerConfig
    from kitti_affordance.sim.traffic import Traffic, TrafficParams
    from kitti_affordance.sim.vehicle import HostCar, HostState
    from kitti_affordance.sim.world import World

    big, small = renderers
    span = cfg.episode_steps * 0.1 * 25.0
    s0 = float(rng.uniform(50.0, max(60.0, road.length - span - 100.0)))
    lane = int(rng.integers(0, road.n_lanes))
    host = HostCar(HostState(s=s0, d=float(road.lane_center(lane)), v=float(rng.uniform(12.0, 20.0))))
    world = World(road, Traffic.populate(road, s0, host.state.d, TrafficParams(density=0.0), rng), host)
    ctrl = Controller(ControllerConfig(max_accel=host.params.max_accel, max_decel=host.params.max_decel))
    drift_left, bias = 0.0, 0.0
    for step in range(cfg.episode_steps):  # one control step per iteration
        truth = world.indicators()
        cmd = ctrl.step(truth, world.host.state.v)
        if drift_left <= 0 and rng.random() < cfg.drift_prob:
            drift_left = rng.uniform(*cfg.drift_s)
            bias = rng.choice([-1.0, 1.0]) * rng.uniform(*cfg.drift_steer)
        steer = cmd.steer + (bias if drift_left > 0 else 0.0)
        drift_left -= world.control_dt
        if step % cfg.record_every == 0 and not buf.full(split):
            k = len(buf.rows)
            scene = world.scene()
            buf.feats[k] = marking_features(det.detect(big.render(scene)), cfg.anchors)
            buf.images[k] = small.render(scene)
            buf.rows.append({"episode": ep, "split": split, "step": step,
                             **{nm: float(truth[i]) for i, nm in enumerate(NAMES)},
                             "steer": cmd.steer, "speed": world.host.state.v, "n_lanes": road.n_lanes,
                             "texture_id": road.texture_id})
            buf.got[split] += 1
            bar.update(1)
        world.step(steer, cmd.throttle, cmd.brake)
        if world.offroad() or buf.full(split):
            break


def collect_lane_set(out: str | Path, cfg: LaneBaselineConfig | None = None, progress: bool = True) -> dict[str, Any]:
    """Render the traffic-free lane set into ``out``: episodes on ONE road (seed ``set_seed``),
    alternately train and test, the paper's controller driving on true indicators with
    steering drifts; per recorded frame the 640×480 detector features (``lane_features.npy``,
    N×8), the 280×210 ``torcs`` image (``images.npy``, so an affordance ConvNet can be scored on
    the same frames) and ``labels.parquet`` in the ``collect_driving`` layout. A folder that already
    holds another data set (a ``collect_driving`` one: ``images.npy`` or ``labels.parquet`` without
    ``lane_features.npy``) is refused, never overwritten."""
    _refuse_other_data_set(Path(out))
    from kitti_affordance.sim.camera import preset
    from kitti_affordance.sim.render import Renderer
    from kitti_affordance.sim.road import Road

    t0 = time.time()
    cfg = cfg or LaneBaselineConfig()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(cfg.set_seed)
    road = Road.random(rng, n_lanes=cfg.n_lanes, length=cfg.road_length)
    renderers = (Renderer(lane_camera(cfg)), Renderer(preset("torcs")))
    det = lane_detector(cfg)
    want = {"train": cfg.train_frames, "test": cfg.test_frames}
    n = sum(want.values())
    buf = _LaneSetBuffer(want, np.zeros((n, TORCS_SIZE[1], TORCS_SIZE[0], 3), np.uint8),
                         np.zeros((n, 2 * (len(cfg.anchors) + 1)), np.float64))
    bar = progress_bar(total=n, unit="frame", desc="lane set", disable=not progress)
    ep = 0
    while len(buf.rows) < n:
        split = "train" if ep % 2 == 0 else "test"
        if buf.full(split):
            split = "test" if split == "train" else "train"
        _lane_episode(buf, road, cfg, rng, split, ep, renderers, det, bar)
        ep += 1
    bar.close()
    with atomic_path(out / "images.npy") as tmp, open(tmp, "wb") as fh:
        np.save(fh, buf.images)
    with atomic_path(out / "lane_features.npy") as tmp, open(tmp, "wb") as fh:
        np.save(fh, buf.feats)
    write_parquet(out / "labels.parquet", pd.DataFrame(buf.rows))
    report = {"command": "evaluate", "inputs": {},
              "outputs": [str(out / n) for n in ("images.npy", "lane_features.npy", "labels.parquet")],
              "did": {"frames": buf.got, "episodes": ep, "road_seed": cfg.set_seed, "n_lanes": road.n_lanes,
                      "camera": [cfg.width, cfg.height], "config": dataclasses.asdict(cfg)},
              "skipped": [], "seconds": round(time.time() - t0, 2), "mode": "lane set"}
    write_report(out, report)
    return report


# ---------------------------------------------------------------------------------- runs
def _svr_params(cfg: GistBaselineConfig | LaneBaselineConfig) -> SVRParams:
    return SVRParams(svr_c=cfg.svr_c, svr_epsilon=cfg.svr_epsilon, svc_c=cfg.svc_c,
                     max_train=cfg.max_train, seed=cfg.seed)


def gist_subset(labels: pd.DataFrame, cfg: GistBaselineConfig) -> np.ndarray:
    """Row indices of the GIST training subset: train split, ``train_lanes``-lane roads (all
    when 0), at most ``max_train`` rows drawn with ``seed``, in file order."""
    keep = labels["split"].to_numpy() == "train"
    if cfg.train_lanes:
        keep &= labels["n_lanes"].to_numpy() == cfg.train_lanes
    idx = np.flatnonzero(keep)
    if len(idx) > cfg.max_train:
        idx = np.sort(np.random.default_rng(cfg.seed).choice(idx, cfg.max_train, replace=False))
    return idx


def _gist_features(images: np.ndarray, idx: np.ndarray, cfg: GistBaselineConfig, progress: bool,
                   data_dir: Path | None = None) -> np.ndarray:
    """Whole GIST descriptors of rows ``idx``; with ``data_dir`` (the set holding ``images``),
    kept in its ``.cache/`` as ``gist_<key>.npy`` (key: a hash of the descriptor settings, the rows and the images file's
    size and time) so that gist-whole and gist-half, and reruns, compute them once."""
    from kitti_affordance.driving.baselines.gist import GistParams, gist

    params = GistParams(size=cfg.size, n_scales=cfg.n_scales, n_orientations=cfg.n_orientations, grid=cfg.grid,
                        wavelength=cfg.wavelength, sigma_per_wavelength=cfg.sigma_per_wavelength,
                        prefilter_sigma=cfg.prefilter_sigma)
    cache = None
    if data_dir is not None:
        st = (data_dir / "images.npy").stat()
        h = hashlib.sha256(repr((dataclasses.astuple(params), st.st_size, st.st_mtime_ns)).encode())
        h.update(np.ascontiguousarray(idx, dtype=np.int64).tobytes())
        cache = data_dir / ".cache" / f"gist_{h.hexdigest()[:16]}.npy"
        if cache.exists():
            try:
                feats = np.load(cache)
                if feats.shape == (len(idx), params.n_features):
                    log.info("GIST of %d images read from %s", len(idx), cache)
                    return feats
            except (OSError, ValueError):
                pass
            log.warning("%s: unreadable or of the wrong shape, computing the descriptors again", cache)
    chunk = 512
    parts = [gist(np.asarray(images[idx[a:a + chunk]]), params)
             for a in progress_bar(range(0, len(idx), chunk), desc="GIST", unit="chunk", disable=not progress)]
    feats = np.concatenate(parts) if parts else np.zeros((0, params.n_features), np.float32)
    if cache is not None:
        with atomic_path(cache) as tmp, open(tmp, "wb") as fh:
            np.save(fh, feats)
    return feats


def _baseline_config(kind: str, config: str | Path | GistBaselineConfig | LaneBaselineConfig | None
                     ) -> tuple[GistBaselineConfig | LaneBaselineConfig, str | Path]:
    """(config, where it came from) of baseline ``kind``: a config object as given, else a YAML
    path, else the shipped configs/gist.yaml or configs/lane_baseline.yaml."""
    cfg_cls = LaneBaselineConfig if kind == "lane" else GistBaselineConfig
    if isinstance(config, (GistBaselineConfig, LaneBaselineConfig)):
        if not isinstance(config, cfg_cls):
            raise BadInput(None, f"{kind} needs a {cfg_cls.__name__}, got {type(config).__name__}")
        return config, "<object>"
    cfg_path = Path(config) if config is not None else config_path("lane_baseline" if kind == "lane" else "gist")
    return load_config(cfg_path, cfg_cls), cfg_path


def _lane_inputs(data: Path, cfg: LaneBaselineConfig, progress: bool, did: dict[str, Any]) -> tuple:
    """(labels, train rows, test rows, train features, test features) of the lane set in ``data``
    (rendered first when absent; ``did`` records it and the detection rate)."""
    if not (data / "lane_features.npy").exists():
        log.info("no lane set in %s: rendering it (%d + %d frames)", data, cfg.train_frames, cfg.test_frames)
        did["rendered_lane_set"] = collect_lane_set(data, cfg, progress)["did"]["frames"]
    labels = pd.read_parquet(data / "labels.parquet")
    feats = np.load(data / "lane_features.npy")
    if len(feats) != len(labels):
        raise BadInput(data / "lane_features.npy", f"{len(feats)} rows for {len(labels)} labels")
    split = labels["split"].to_numpy()
    tr, te = np.flatnonzero(split == "train"), np.flatnonzero(split == "test")
    did["detected_both_markings_test"] = float((feats[te][:, [3, 7]].sum(1) == 2).mean()) if len(te) else 0.0
    return labels, tr, te, feats[tr], feats[te]


def _gist_inputs(kind: str, data: Path, cfg: GistBaselineConfig, progress: bool) -> tuple:
    """(labels, train rows, test rows, train descriptors, test descriptors) of a collected set:
    the whole GIST, or its half (``gist-half``)."""
    images, labels = _read_collected(data)
    tr = gist_subset(labels, cfg)
    te = np.flatnonzero(labels["split"].to_numpy() == "test")
    x_tr = _gist_features(images, tr, cfg, progress, data_dir=data)
    x_te = _gist_features(images, te, cfg, progress, data_dir=data)
    if kind == "gist-half":
        from kitti_affordance.driving.baselines.gist import GistParams, half_descriptor

        gp = GistParams(size=cfg.size, n_scales=cfg.n_scales, n_orientations=cfg.n_orientations, grid=cfg.grid)
        x_tr, x_te = half_descriptor(x_tr, gp), half_descriptor(x_te, gp)
    return labels, tr, te, x_tr, x_te


def _baseline_predictions(labels: pd.DataFrame, te: np.ndarray, truth: np.ndarray, pred: np.ndarray,
                          names: tuple[str, ...]) -> pd.DataFrame:
    """``predictions.csv``: the test rows, their episode, true and estimated indicators."""
    df = pd.DataFrame({"row": te, "episode": labels["episode"].to_numpy()[te]})
    for n in names:
        df[f"true_{n}"] = truth[te, INDEX[n]]
        df[f"pred_{n}"] = pred[:, INDEX[n]]
    return df


def evaluate_affordance_baseline(kind: str, data: str | Path, out: str | Path | None = None,
                                 config: str | Path | GistBaselineConfig | LaneBaselineConfig | None = None,
                                 progress: bool = True) -> dict[str, Any]:
    """Train and score one baseline (``gist-whole``, ``gist-half`` or ``lane``) on ``data``;
    writes ``table.json``, ``predictions.csv`` (true and estimated indicators of the test
    samples) and ``report.json`` into ``out`` (default ``data/baseline_<kind>``); prints the
    Table 1 (GIST) or Table 3 (lane) row; returns the table dict. ``config``: a YAML path, a
    config object, or None for configs/gist.yaml / configs/lane_baseline.yaml."""
    t0 = time.time()
    if kind not in KINDS:
        raise BadInput(None, f"--affordance-baseline must be one of {', '.join(KINDS)}, got {kind!r}")
    data = Path(data)
    out = Path(out) if out is not None else data / f"baseline_{kind}"
    is_lane = kind == "lane"
    cfg, cfg_path = _baseline_config(kind, config)
    did: dict[str, Any] = {}
    labels, tr, te, x_tr, x_te = (_lane_inputs(data, cfg, progress, did) if is_lane
                                  else _gist_inputs(kind, data, cfg, progress))
    names = LANE_INDICATORS if is_lane else NAMES
    if len(tr) == 0 or len(te) == 0:
        raise BadInput(data, f"needs train and test samples, found {len(tr)} train (subset), {len(te)} test")
    truth = labels[list(NAMES)].to_numpy(np.float64)
    model = AffordanceSVR(names, _svr_params(cfg)).fit(x_tr, truth[tr], progress=progress)
    pred = model.predict(x_te)
    mae = table_mae(pred, truth[te], names)
    method = {"gist-whole": "GIST whole", "gist-half": "GIST half", "lane": "Caltech lane"}[kind]
    table = {"method": method, "kind": kind, "table": 3 if is_lane else 1, "mae": mae,
             "n_train": int(len(tr)), "n_test": int(len(te)), "features": int(x_tr.shape[1])}
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "table.json", table)
    write_csv(out / "predictions.csv", _baseline_predictions(labels, te, truth, pred, names))
    write_report(out, {"command": "evaluate", "mode": f"affordance-baseline {kind}",
                       "inputs": {"data": str(data), "config": str(cfg_path)},
                       "outputs": [str(out / "table.json"), str(out / "predictions.csv")],
                       "did": {**did, "n_train": int(len(tr)), "n_test": int(len(te)),
                               "train_subset": "train split, two-lane roads" if not is_lane and cfg.train_lanes == 2
                               else "train split", "models": f"{len(model.svr)} SVR + {len(model.svc)} SVC"},
                       "skipped": [], "seconds": round(time.time() - t0, 2)})
    print(format_header(names))
    print(format_row(method, mae))
    return table


def evaluate_affordance_convnet(checkpoint: str | Path, data: str | Path, names: tuple[str, ...] = NAMES,
                                method: str = "ConvNet", batch: int = 64) -> dict[str, Any]:
    """The same table for an affordance ConvNet checkpoint on ``data``'s test split (its
    280×210 ``images.npy``; a lane set holds them too), for the rows beside the baselines."""
    from kitti_affordance.driving.nets import load_affordance_checkpoint

    images, labels = _read_collected(Path(data))
    te = np.flatnonzero(labels["split"].to_numpy() == "test")
    predictor, task = load_affordance_checkpoint(checkpoint)
    if task != "affordance":
        raise BadInput(checkpoint, f"is a {task} checkpoint, not affordance")
    pred = np.concatenate([predictor.predict(np.asarray(images[te[a:a + batch]])) for a in range(0, len(te), batch)])
    mae = table_mae(pred, labels[list(NAMES)].to_numpy(np.float64)[te], names)
    print(format_header(names))
    print(format_row(method, mae))
    return {"method": method, "mae": mae, "n_test": int(len(te))}


def write_subset_set(data: str | Path, out: str | Path, train_lanes: int = 2) -> dict[str, int]:
    """A ``collect_driving`` folder ``out`` holding the ``train_lanes``-lane rows of ``data``'s
    train split and its whole test split (the "ConvNet sub" training set); returns row counts."""
    t0 = time.time()
    images, labels = _read_collected(Path(data))
    split, lanes = labels["split"].to_numpy(), labels["n_lanes"].to_numpy()
    rows = np.flatnonzero(((split == "train") & (lanes == train_lanes)) | (split == "test"))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "images.npy") as tmp, open(tmp, "wb") as fh:
        np.save(fh, np.asarray(images[rows]))
    write_parquet(out / "labels.parquet", labels.iloc[rows].reset_index(drop=True))
    counts = {"train": int((split[rows] == "train").sum()), "test": int((split[rows] == "test").sum())}
    write_report(out, {"command": "write_subset_set", "inputs": {"data": str(data)},
                       "outputs": [str(out / "images.npy"), str(out / "labels.parquet")],
                       "did": {"train_lanes": train_lanes, **counts}, "skipped": [],
                       "seconds": round(time.time() - t0, 2)})
    return counts
