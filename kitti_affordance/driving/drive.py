"""Closed-loop highway driving: world + perception (ground truth, affordance ConvNet or reflex
ConvNet) + the paper's controller at 10 Hz; writes ``drive.json`` (SPEC §4) and an optional video.

Perception ``gt`` reads the 13 true indicators and renders nothing; ``convnet`` renders the
280×210 ``torcs`` camera and estimates the indicators with an affordance checkpoint; ``reflex``
renders the same image and takes the steering angle straight from a reflex checkpoint (speed is
held at the controller's 72 km/h by the same throttle/brake law, as the reflex net has no
notion of cars). Metrics are measured on the simulator's truth; see docs/driving.md.
"""

from __future__ import annotations

import json
import logging
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from kitti_affordance.core.config import at_least, positive, ranged
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import check_output_dir, write_csv, write_json, write_report
from kitti_affordance.core.indicators import IN_LANE_MIN
from kitti_affordance.core.progress import progress_bar
from kitti_affordance.driving.controller import KEEP, Controller, ControllerConfig
from kitti_affordance.eval.rates import poisson_interval
from kitti_affordance.sim.road import Road
from kitti_affordance.sim.traffic import TrafficParams
from kitti_affordance.sim.world import World

log = logging.getLogger(__name__)
PERCEPTIONS = ("gt", "convnet", "reflex")


@dataclass(frozen=True)
class DriveConfig:
    """Drive set-up (configs/drive.yaml): road, traffic, rates, camera."""

    n_lanes: int = at_least(3, 1)
    traffic_density: float = at_least(12.0, 0)  # cars per km per lane around the host
    traffic_speed_min_kmh: float = positive(40.0, not_above="traffic_speed_max_kmh")
    traffic_speed_max_kmh: float = positive(62.0)
    start_speed_kmh: float = at_least(54.0, 0)
    control_hz: float = positive(10.0)
    physics_hz: float = positive(50.0)
    camera: str = "torcs"
    max_sim_s_per_km: float = positive(600.0)  # give up (and report) when this slow
    device: str = "cpu"
    torch_threads: int = at_least(0, 0)  # CPU threads of the net (torch.set_num_threads; 0: torch's default, one per core)
    video_every: int = at_least(1, 1)  # write every n-th control step to the video
    video_from_s: float = at_least(0.0, 0)  # video: only the control steps at simulated t >= this (s)
    video_to_s: float = at_least(0.0, 0)  # ... and t <= this (s; 0: to the end): a clip of one moment
    angle_smoothing: float = ranged(0.0, 0, 1, hi_open=True)  # convnet: weight of the previous estimate in an EMA of `angle` (0: none)
    mirror_tta: bool | None = None  # beyond the paper: convnet / reflex also read the frame flipped, outputs averaged (driving/nets.py); None: as the checkpoint's spec says
    blind_spot: bool = False  # beyond the paper: the controller also reads a blind-spot sensor (docs/driving.md)
    blind_spot_behind_m: float = at_least(10.0, 0)  # its zone: from this far behind the host's rear ...
    blind_spot_ahead_m: float = at_least(2.0, 0)  # ... to this far ahead of its front (m)


def smooth_angle(previous: float | None, estimate: np.ndarray, weight: float) -> np.ndarray:
    """Indicators with ``angle`` (rad, index 0) replaced by the exponential moving average
    ``weight·previous + (1 − weight)·angle``; the other 12 are left as they are (their values
    jump between active values and sentinels when the host crosses a marking, so averaging
    them would invent states). ``previous`` None: the estimate itself."""
    out = np.array(estimate, dtype=float, copy=True)
    if previous is not None and weight > 0:
        out[0] = weight * previous + (1.0 - weight) * out[0]
    return out


def _true_lead(world: World) -> tuple[float, float]:
    """(gap m, closing speed m/s) to the nearest car ahead in the host's lane (inf, 0 if none)."""
    st, tr, W = world.host.state, world.traffic, world.road.lane_width
    lane = math.floor(st.d / W)
    lo = np.maximum(tr.d - tr.width / 2, lane * W)
    hi = np.minimum(tr.d + tr.width / 2, (lane + 1) * W)
    in_lane = (hi - lo > 0.3) & (tr.s > st.s)
    if not in_lane.any():
        return math.inf, 0.0
    gap = (tr.s - st.s) - 0.5 * (tr.length + world.host.params.length)
    gap = np.where(in_lane, gap, np.inf)
    i = int(np.argmin(gap))
    return float(gap[i]), float(st.v - tr.v[i])


# the checkpoint of each learned perception when none is given: the shipped nets (core.zoo)
DEFAULT_CHECKPOINT = {"convnet": "zoo:affordance", "reflex": "zoo:reflex"}


class _Perception:
    """Turns the world (and its image) into 13 indicators, or a steering angle for ``reflex``."""

    def __init__(self, kind: str, checkpoint: Path | None, cfg: DriveConfig, need_image: bool) -> None:
        self.kind = kind
        self.renderer = None
        self.model = None
        if kind != "gt":
            if checkpoint is None:
                raise BadInput(None, f"--perception {kind} needs --checkpoint")
            from kitti_affordance.driving.nets import load_affordance_checkpoint
            if cfg.torch_threads > 0:
                import torch

                torch.set_num_threads(cfg.torch_threads)
            self.model, self.task = load_affordance_checkpoint(checkpoint, cfg.device, mirror_tta=cfg.mirror_tta)
            want = "affordance" if kind == "convnet" else "reflex"
            if self.task != want:
                raise BadInput(checkpoint, f"is a {self.task} checkpoint, --perception {kind} needs {want}")
        if kind != "gt" or need_image:
            from kitti_affordance.sim.camera import preset
            from kitti_affordance.sim.render import Renderer
            self.renderer = Renderer(preset(cfg.camera))

    def image(self, world: World, wanted: bool = True) -> np.ndarray | None:
        """The camera frame, when the perception needs it (convnet, reflex) or the caller does
        (``wanted``: a video frame of gt perception); else None, nothing rendered."""
        needed = self.kind != "gt" or wanted
        return None if self.renderer is None or not needed else self.renderer.render(world.scene())

    def estimate(self, world: World, image: np.ndarray | None) -> np.ndarray:
        """13 indicators (physical) for gt/convnet; a 1-vector steering angle (rad) for reflex."""
        if self.kind == "gt":
            return world.indicators()
        import torch

        with torch.inference_mode():  # batch 1, the rendered frame as a zero-copy view
            return self.model.predict(image[None])[0]


# Road seeds (docs/driving.md): development roads are where the controller, the collection
# settings and anything else may be tuned and replayed; evaluation roads are only driven to
# report figures. A collected training road is default_rng([seed, episode]), never one of these.
DEV_SEEDS = range(0, 1000)
EVAL_SEEDS = range(1000, 2000)


def road_kind(seed: int) -> str:
    """``development``, ``evaluation`` or ``other`` for a road seed."""
    return "development" if seed in DEV_SEEDS else "evaluation" if seed in EVAL_SEEDS else "other"


def _check_drive_args(perception: str, km: float, out: Path | None) -> Path:
    if out is None:
        raise BadInput(None, "drive needs out (the drive.json to write)")
    if perception not in PERCEPTIONS:
        raise BadInput(None, f"perception must be one of {', '.join(PERCEPTIONS)}, got {perception!r}")
    if not km > 0:
        raise BadInput(None, f"km must be > 0, got {km}")
    out = Path(out)
    check_output_dir(out.parent)  # fail now, not after the drive
    return out


def make_world(seed: int, km: float, cfg: DriveConfig) -> World:
    """Road seed ``seed``'s world: a random road ``km`` + 1 km long with traffic, the host at
    the configured start speed, stepping at the configured control and physics rates."""
    rng = np.random.default_rng(seed)
    road = Road.random(rng, n_lanes=cfg.n_lanes, length=km * 1000.0 + 1000.0)
    traffic = TrafficParams(density=cfg.traffic_density,
                            speed_kmh=(cfg.traffic_speed_min_kmh, cfg.traffic_speed_max_kmh))
    world = World.random(rng, road=road, traffic=traffic, start_speed=cfg.start_speed_kmh / 3.6)
    world.control_dt = 1.0 / cfg.control_hz
    world.substeps = max(1, int(round(cfg.physics_hz / cfg.control_hz)))
    world.physics_dt = world.control_dt / world.substeps
    return world


class _Tally:
    """The drive's measurements, updated once per control step (on the simulator's truth)."""

    def __init__(self, world: World, perception: str) -> None:
        self.perception = perception
        self.dist = self.offroad_s = 0.0
        self.collisions = self.lane_changes = 0
        self.last_lane: int | None = None
        self.offsets: list[float] = []
        self.speeds: list[float] = []
        self.accels: list[float] = []
        self.lats: list[float] = []
        self.trace: list[tuple[float, float, float, float]] = []  # t (s), speed (km/h), offset (m), gap (m)
        self.min_gap = self.min_ttc = math.inf

    def collide(self, world: World, info) -> None:
        """Count each contact, then take that car out of the way."""
        st = world.host.state
        for i in info.collisions:
            self.collisions += 1
            st.v = min(st.v, float(world.traffic.v[i]))
            world.traffic.s[i] = st.s - 1e4
        if info.collisions:
            world.traffic.recycle(st.s)

    def update(self, world: World, info, ctrl: Controller, step: int) -> None:
        st, road, dt = world.host.state, world.road, world.control_dt
        W = road.lane_width
        self.dist += st.v * dt
        self.collide(world, info)
        self.offroad_s += dt if info.offroad else 0.0
        self.speeds.append(st.v)
        self.accels.append(st.accel)
        self.lats.append(world.host.lateral_accel())
        lane = math.floor(st.d / W)
        to_mark = min(st.d - lane * W, (lane + 1) * W - st.d)
        if 0 <= lane < road.n_lanes and to_mark >= IN_LANE_MIN:
            if self.last_lane is not None and lane != self.last_lane:
                self.lane_changes += 1
            self.last_lane = lane
            if self.perception == "reflex" or ctrl.mode == KEEP:
                self.offsets.append(abs(st.d - (lane + 0.5) * W))
        gap, closing = _true_lead(world)
        self.trace.append((step * dt, st.v * 3.6, st.d - (min(max(lane, 0), road.n_lanes - 1) + 0.5) * W, gap))
        self.min_gap = min(self.min_gap, gap)
        if closing > 0.1 and math.isfinite(gap):
            self.min_ttc = min(self.min_ttc, max(gap, 0.0) / closing)

    def result(self, world: World, ctrl: Controller, seed: int, step: int) -> dict[str, Any]:
        """The drive.json dict (SPEC §4)."""
        dt = world.control_dt
        acc = np.asarray(self.accels)
        jerk = np.abs(np.diff(acc)) / dt if len(acc) > 1 else np.zeros(1)
        off = np.asarray(self.offsets) if self.offsets else np.zeros(1)
        return {
            "km": round(self.dist / 1000.0, 4),
            "collisions": self.collisions,
            "collisions_per_100km": round(self.collisions / max(self.dist / 1e5, 1e-9), 3),
            "lane_changes": self.lane_changes,
            "offroad_s": round(self.offroad_s, 2),
            "mean_abs_center_offset_m": round(float(off.mean()), 4),
            "p95_abs_center_offset_m": round(float(np.percentile(off, 95)), 4),
            "mean_speed_kmh": round(float(np.mean(self.speeds)) * 3.6, 3) if self.speeds else 0.0,
            "min_gap_m": None if not math.isfinite(self.min_gap) else round(self.min_gap, 3),
            "min_ttc_s": None if not math.isfinite(self.min_ttc) else round(self.min_ttc, 3),
            "max_long_accel": round(float(np.abs(acc).max()), 3) if len(acc) else 0.0,
            "max_lat_accel": round(float(np.abs(self.lats).max()), 3) if self.lats else 0.0,
            "max_jerk": round(float(jerk.max()), 3),
            "perception": self.perception,
            "seed": seed,
            "road": road_kind(seed),
            "sim_s": round(step * dt, 1),
            "steps": step,
            "n_lanes": world.road.n_lanes,
            "traffic_cars": int(len(world.traffic.s)),
            "traffic_lane_changes": int(world.traffic.lane_changes),
            "controller_lane_changes_started": ctrl.lane_changes_started,
            "controller_lane_changes_aborted": ctrl.aborted,
        }


def _command(percept: _Perception, world: World, ctrl: Controller, cfg: DriveConfig,
             prev_angle: float | None, want_image: bool = True
             ) -> tuple[Any, float, np.ndarray, np.ndarray | None, float | None]:
    """One control step's perception and command: (cmd, steer rad, estimate, image, angle kept
    for the smoothing); ``want_image``: the frame is wanted beyond the perception (a video)."""
    image = percept.image(world, want_image)
    est = percept.estimate(world, image)
    if percept.kind == "convnet" and cfg.angle_smoothing > 0:
        est = smooth_angle(prev_angle, est, cfg.angle_smoothing)
        prev_angle = float(est[0])
    v = world.host.state.v
    if percept.kind == "reflex":
        cmd = ctrl.step(world_free_indicators(), v)  # speed law only: no cars, lane at centre
        return cmd, float(est[0]), est, image, prev_angle
    alongside = world.occupied_alongside(cfg.blind_spot_behind_m, cfg.blind_spot_ahead_m) if cfg.blind_spot else None
    cmd = ctrl.step(est, v, alongside)
    return cmd, cmd.steer, est, image, prev_angle


def _in_clip(t: float, cfg: DriveConfig) -> bool:
    """Whether simulated time ``t`` (s) is inside the video window ``[video_from_s, video_to_s]``."""
    return t >= cfg.video_from_s - 1e-9 and (cfg.video_to_s <= 0 or t <= cfg.video_to_s + 1e-9)


def _run_loop(world: World, ctrl: Controller, percept: _Perception, cfg: DriveConfig, km: float,
              writer, progress: bool) -> tuple[_Tally, int]:
    """Drive until ``km`` km or the ``max_sim_s_per_km`` budget; returns (tally, steps)."""
    tally = _Tally(world, percept.kind)
    target_m = km * 1000.0
    max_steps = int(math.ceil(cfg.max_sim_s_per_km * km / world.control_dt))
    step = 0
    prev_angle: float | None = None
    with progress_bar(total=round(target_m), unit="m", desc=f"drive {percept.kind}", disable=not progress) as bar:
        while tally.dist < target_m and step < max_steps:
            record = writer is not None and step % cfg.video_every == 0 and _in_clip(world.t, cfg)
            cmd, steer, est, image, prev_angle = _command(percept, world, ctrl, cfg, prev_angle, record)
            if record:
                writer.add(image, world, est if percept.kind != "reflex" else None)
            info = world.step(steer, cmd.throttle, cmd.brake)
            step += 1
            tally.update(world, info, ctrl, step)
            bar.update(round(tally.dist) - bar.n)
    return tally, step


def _write_drive(out: Path, result: dict[str, Any], tally: _Tally) -> None:
    """drive.json and its ``<stem>_trace.csv``."""
    write_json(out, result)
    trace_df = pd.DataFrame(tally.trace, columns=["t_s", "speed_kmh", "center_offset_m", "gap_m"])
    trace_df["gap_m"] = trace_df["gap_m"].where(np.isfinite(trace_df["gap_m"]))  # no car ahead → empty
    write_csv(out.with_name(out.stem + "_trace.csv"), trace_df.round(4))


def _drive_one(perception: str, percept: _Perception, km: float, seed: int, out: Path, video: Path | None,
               cfg: DriveConfig, controller: ControllerConfig | None,
               progress: bool) -> tuple[dict[str, Any], dict, bool]:
    """Drive road ``seed`` and write its drive.json + trace; returns (result, controller config,
    whether the whole distance was driven)."""
    world = make_world(seed, km, cfg)
    ctrl_cfg = controller or ControllerConfig(dt=world.control_dt, max_accel=world.host.params.max_accel,
                                              max_decel=world.host.params.max_decel)
    ctrl = Controller(ctrl_cfg)
    writer = None
    if video is not None:
        from kitti_affordance.driving.topdown_video import VideoWriter
        writer = VideoWriter(Path(video), fps=cfg.control_hz / cfg.video_every)
    try:
        tally, step = _run_loop(world, ctrl, percept, cfg, km, writer, progress)
    except BaseException:
        if writer is not None:
            writer.discard()
        raise
    result = tally.result(world, ctrl, seed, step)
    _write_drive(out, result, tally)
    if writer is not None:  # after the drive's own files: a video that cannot be written loses only itself
        writer.close()
    log.info("road %d (%s): drove %.2f km (%s): %d collisions, %d lane changes, %.1f km/h", seed,
             road_kind(seed), result["km"], perception, result["collisions"], result["lane_changes"],
             result["mean_speed_kmh"])
    return result, asdict(ctrl_cfg), tally.dist >= km * 1000.0


def drive(perception: str = "gt", checkpoint: Path | None = None, km: float = 0.5, seed: int = 0,
          out: Path | None = None, video: Path | None = None, config: DriveConfig | None = None,
          controller: ControllerConfig | None = None, progress: bool = True) -> dict[str, Any]:
    """Drive ``km`` km on road ``seed`` with ``perception``; write ``out`` (drive.json)
    and ``report.json`` beside it (and ``video``), and the time series ``<stem>_trace.csv``
    (``t_s, speed_kmh, center_offset_m, gap_m``: per control step; the offset from the nearest
    lane's centre line, positive to the left; the bumper gap to the car ahead, empty when none);
    return the drive.json dict (SPEC §4).

    The README demo calls ``drive(perception="gt", checkpoint=None, km=0.5, seed=0, out=...)``:
    with ground truth there is no rendering, so 0.5 km takes a few seconds. Without a
    ``checkpoint``, ``convnet`` and ``reflex`` drive with the shipped net (:data:`DEFAULT_CHECKPOINT`)."""
    t0 = time.time()
    cfg = config or DriveConfig()
    out = _check_drive_args(perception, km, out)
    if checkpoint is None and perception in DEFAULT_CHECKPOINT:
        checkpoint = Path(DEFAULT_CHECKPOINT[perception])
    percept = _Perception(perception, checkpoint, cfg, need_image=video is not None)
    result, ctrl_cfg, completed = _drive_one(perception, percept, km, seed, out, video, cfg, controller, progress)
    write_report(out.parent, {
        "command": "drive", "inputs": {"checkpoint": None if checkpoint is None else str(checkpoint)},
        "outputs": [str(out), str(out.with_name(out.stem + "_trace.csv"))] + ([] if video is None else [str(video)]),
        "did": {"perception": perception, "km_asked": km, "km_driven": result["km"], "steps": result["steps"],
                "video": None if video is None else str(video), "config": asdict(cfg),
                "controller": ctrl_cfg},
        "skipped": [] if completed else [{"reason": f"stopped after {result['steps']} steps "
                                                    f"(max_sim_s_per_km {cfg.max_sim_s_per_km})"}],
        "seconds": round(time.time() - t0, 2),
    })
    return result


def parse_seeds(text: str) -> list[int]:
    """``"A-B"`` (inclusive) or ``"A"`` → road seeds; :class:`BadInput` otherwise."""
    a, sep, b = str(text).partition("-")
    try:
        lo, hi = int(a), int(b) if sep else int(a)
    except ValueError:
        raise BadInput(None, f"--seeds expects A-B (e.g. 1000-1009), got {text!r}") from None
    if lo < 0 or hi < lo:
        raise BadInput(None, f"--seeds expects 0 ≤ A ≤ B, got {text!r}")
    return list(range(lo, hi + 1))


def summarise_roads(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Totals over driven roads: km, collisions, collisions per 100 km with its exact 95 %
    Poisson interval, time off road, the smallest gap and TTC, lane changes."""
    km = sum(r["km"] for r in results)
    k = sum(r["collisions"] for r in results)
    lo, hi = poisson_interval(k, km / 100.0)
    gaps = [r["min_gap_m"] for r in results if r["min_gap_m"] is not None]
    ttcs = [r["min_ttc_s"] for r in results if r["min_ttc_s"] is not None]
    return {"roads": len(results), "seeds": [r["seed"] for r in results],
            "road_kinds": sorted({r["road"] for r in results}),
            "km": round(km, 4), "collisions": k,
            "collisions_per_100km": round(k / max(km / 100.0, 1e-9), 3),
            "collisions_per_100km_95ci": [round(lo, 3), round(hi, 3)],
            "offroad_s": round(sum(r["offroad_s"] for r in results), 2),
            "min_gap_m": min(gaps) if gaps else None, "min_ttc_s": min(ttcs) if ttcs else None,
            "lane_changes": sum(r["lane_changes"] for r in results),
            "mean_speed_kmh": round(sum(r["mean_speed_kmh"] * r["km"] for r in results) / max(km, 1e-9), 3)}


def drive_roads(perception: str, checkpoint: Path | None, km: float, seeds: list[int], out: Path,
                config: DriveConfig | None = None, controller: ControllerConfig | None = None,
                progress: bool = True) -> dict[str, Any]:
    """Drive ``km`` km on each road of ``seeds``; write ``<stem>_seed<N>.json`` (+ trace) per road
    beside ``out``, ``out`` itself (``{"per_road": [...], "all": summary}``) and report.json;
    return that dict. A rerun skips the roads whose drive.json is already there."""
    t0 = time.time()
    cfg = config or DriveConfig()
    out = _check_drive_args(perception, km, out)
    if checkpoint is None and perception in DEFAULT_CHECKPOINT:
        checkpoint = Path(DEFAULT_CHECKPOINT[perception])
    if not seeds:
        raise BadInput(None, "--seeds names no road")
    percept = _Perception(perception, checkpoint, cfg, need_image=False)
    per_road, ctrl_cfg = [], None
    for seed in seeds:
        road_out = out.with_name(f"{out.stem}_seed{seed}.json")
        if road_out.is_file():  # resume
            per_road.append(json.loads(road_out.read_text()))
            continue
        result, ctrl_cfg, _ = _drive_one(perception, percept, km, seed, road_out, None, cfg, controller, progress)
        per_road.append(result)
    summary = {"perception": perception, "km_per_road": km, "per_road": per_road, "all": summarise_roads(per_road)}
    write_json(out, summary)
    write_report(out.parent, {
        "command": "drive --seeds", "inputs": {"checkpoint": None if checkpoint is None else str(checkpoint)},
        "outputs": [str(out)] + [str(out.with_name(f"{out.stem}_seed{s}.json")) for s in seeds],
        "did": {"perception": perception, "seeds": seeds, "all": summary["all"], "config": asdict(cfg),
                "controller": ctrl_cfg}, "skipped": [], "seconds": round(time.time() - t0, 2)})
    return summary


def world_free_indicators() -> np.ndarray:
    """Indicators of an empty lane with the host on its centre line (for the reflex speed law)."""
    from kitti_affordance.core.indicators import DIST_CAP, INDEX, inactive_values
    ind = inactive_values()
    ind[INDEX["toMarking_ML"]], ind[INDEX["toMarking_MR"]] = -1.8, 1.8
    ind[INDEX["dist_MM"]] = DIST_CAP
    return ind
