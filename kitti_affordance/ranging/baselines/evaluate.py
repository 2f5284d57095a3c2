"""``evaluate --data O --baseline proj …``: 2D boxes → ground projection → closest per zone → scored.

Box sources: the trained DPM (``detector="hog"``), any detector's KITTI results files
(``detections=D``, ``D/<frame>.txt``) or the ground-truth 2D boxes (``detector="oracle"``).
Ground models (docs/baseline.md): ``camera`` (the plane y_rect = camera height; ``calib`` is its
old name), ``velodyne`` (the host's z = 0 through ``Tr_velo_to_cam`` and ``R0_rect``) or ``lidar`` (the frame's fitted plane
from ``O/ground_planes.csv``; frames whose fit failed fall back to the flat plane and are listed).
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from kitti_affordance.core.config import any_number, at_least, config_from_mapping, fraction, load_config, positive
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import read_input_json, write_csv, write_json, write_report
from kitti_affordance.core.progress import progress_bar
from kitti_affordance.core.resources import configs_dir
from kitti_affordance.core.zones import FRAME_RANGE
from kitti_affordance.eval.score import read_predictions, read_targets, score
from kitti_affordance.kitti.frames import KittiFolder
from kitti_affordance.kitti.labels import read_results
from kitti_affordance.ranging.baselines.dpm.detect import GroundBand, detect, write_results
from kitti_affordance.ranging.baselines.dpm.model import DPMModel
from kitti_affordance.ranging.baselines.projection import (
    DEFAULT_CAMERA_HEIGHT_M,
    GROUND_MODELS,
    flat_ground_plane,
    project_boxes_host,
    velodyne_ground_plane,
    zone_rows,
)
from kitti_affordance.ranging.baselines.svr import train_box_regressor
from kitti_affordance.ranging.samples import evaluation_split, split_root

log = logging.getLogger(__name__)

DEFAULT_CONFIG = configs_dir() / "baseline.yaml"


@dataclass(frozen=True)
class BaselineConfig:
    """``configs/baseline.yaml``. ``model`` is relative to the config file's folder."""

    model: str = "../runs/dpm_car/model.npz"
    score_threshold: float = any_number(0.0)
    camera_height_m: float = positive(DEFAULT_CAMERA_HEIGHT_M)
    classes: tuple[str, ...] = ("Car", "Van")
    nms_iou: float = fraction(0.5)
    sweep_min: float = any_number(-1.5)
    sweep_max: float = any_number(1.5)
    sweep_step: float = positive(0.1)
    ground_band: bool = True  # DPM: score only where a vehicle on the ground can stand (detect.GroundBand)
    band_min_object_height_m: float = positive(1.2)
    band_max_object_height_m: float = positive(3.5)
    band_margin_px: float = at_least(20.0, 0)
    band_margin_frac: float = fraction(0.15)


def _read_meta(data: Path) -> dict[str, Any]:
    path = data / "meta.json"
    if not path.exists():
        raise BadInput(path, "not a prepared set (no meta.json; run prepare_kitti first)")
    meta = read_input_json(path, "prepared set's meta.json")
    if not isinstance(meta, dict) or "root" not in meta:
        raise BadInput(path, "expected an object with 'root' (the KITTI split folder)")
    if "splits" not in meta and (data / "splits.json").is_file():
        meta["splits"] = read_input_json(data / "splits.json", "splits file")
    return meta


def _read_planes(path: Path) -> dict[str, np.ndarray]:
    try:
        df = pd.read_csv(path, dtype={"frame_id": str})
    except FileNotFoundError:
        raise BadInput(path, "ground planes file not found (needed for --ground lidar)") from None
    missing = [c for c in ("frame_id", "a", "b", "c", "d") if c not in df.columns]
    if missing:
        raise BadInput(path, f"missing column(s) {', '.join(missing)}", 1)
    ids = df["frame_id"].astype(str).str.zfill(6)
    vals = df[["a", "b", "c", "d"]].to_numpy(np.float64)
    if "source" in df.columns:  # no usable scan: prepare wrote the calibration's plane; use (and list) flat
        vals[(df["source"] != "lidar").to_numpy()] = np.nan
    return dict(zip(ids, vals))


def _boxes_of(objs: list, classes: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    sel = [o for o in objs if o.type in classes and not o.is_dontcare]
    boxes = np.array([o.bbox for o in sel], np.float64).reshape(-1, 4)
    scores = np.array([1.0 if o.score is None else o.score for o in sel], np.float64)
    return boxes, scores


def _rows_at(cache: dict[str, tuple[np.ndarray, np.ndarray]], threshold: float | None) -> pd.DataFrame:
    rows = []
    for fid, (xy, sc) in cache.items():
        keep = np.ones(len(sc), bool) if threshold is None else sc >= threshold
        rows += zone_rows(fid, xy[keep], sc[keep], FRAME_RANGE)
    return pd.DataFrame(rows, columns=["frame_id", "zone", "present", "x", "y", "score"])


def _ground_model(ground: str) -> str:
    """The ground model's name (``calib`` is the old name of ``camera``)."""
    if ground == "calib":
        log.warning("--ground calib is now called camera (the plane y_rect = camera height)")
        return "camera"
    if ground not in GROUND_MODELS:
        raise BadInput(None, f"--ground must be one of {', '.join(GROUND_MODELS)}, got {ground!r}")
    return ground


@dataclass
class _Run:
    """What one baseline run reads and how it locates boxes (built by :func:`_plan_run`)."""

    data: Path
    out: Path
    cfg: BaselineConfig
    cfg_path: Path
    source: str  # hog | oracle | detections
    ground: str
    split: str
    root: Path
    folder: KittiFolder
    frames: list[str]
    targets: pd.DataFrame
    det_dir: Path | None = None
    dpm: DPMModel | None = None
    model_path: Path | None = None
    band: GroundBand | None = None
    planes: dict[str, np.ndarray] | None = None
    svr: Any = None
    svr_stats: dict[str, Any] | None = None


def _box_source(detector: str | None, detections: str | Path | None) -> tuple[str, Path | None]:
    """(``hog`` | ``oracle`` | ``detections``, the detections folder or None)."""
    if detections is not None:
        det_dir = Path(detections)
        if not det_dir.is_dir():
            raise BadInput(det_dir, "detections folder not found (expected <frame>.txt KITTI results)")
        return "detections", det_dir
    if detector in ("hog", "oracle", None):
        return detector or "hog", None
    raise BadInput(None, f"--detector must be hog or oracle (or give --detections), got {detector!r}")


def _frames_of(data: Path, meta: dict[str, Any], split: str, targets: pd.DataFrame) -> list[str]:
    """The ``split`` frames that have targets (BadInput when the split is unknown or has none)."""
    splits = meta.get("splits", {})
    if split not in splits:
        raise BadInput(data / "meta.json", f"no split {split!r}; known: {', '.join(sorted(splits)) or 'none'}")
    with_targets = set(targets["frame_id"])
    frames = [f for f in splits[split] if f in with_targets]
    if not frames:
        raise BadInput(data / "frame_targets.csv", f"no targets for the {split} frames")
    return frames


def _plan_run(data: Path, out: Path, detector: str | None, detections: str | Path | None,
              model: str | Path | None, ground: str, split: str | None, config: str | Path | None,
              locate: str, score_threshold: float | None = None) -> _Run:
    """Read the config, the prepared set's meta and targets, the detector and (``locate="svr"``)
    fit the box → distance SVR on the train split's ground-truth boxes."""
    cfg_path = Path(config) if config is not None else DEFAULT_CONFIG
    cfg = (load_config(cfg_path, BaselineConfig, score_threshold=score_threshold)
           if cfg_path.is_file() or config is not None
           else config_from_mapping({}, BaselineConfig, score_threshold=score_threshold))
    ground = _ground_model(ground)
    source, det_dir = _box_source(detector, detections)
    meta = _read_meta(data)
    split = evaluation_split(meta, split)[0]
    root = split_root(meta, split)
    targets = read_targets(data / "frame_targets.csv")
    frames = _frames_of(data, meta, split, targets)
    run = _Run(data, out, cfg, cfg_path, source, ground, split, root, KittiFolder(root), frames, targets, det_dir)
    run.planes = _read_planes(data / "ground_planes.csv") if ground == "lidar" else {}
    if source == "hog":
        run.model_path = Path(model) if model is not None else (cfg_path.parent / cfg.model)
        run.dpm = DPMModel.load(run.model_path)
    run.band = GroundBand(cfg.camera_height_m, cfg.band_min_object_height_m, cfg.band_max_object_height_m,
                          cfg.band_margin_px, cfg.band_margin_frac) if cfg.ground_band else None
    if locate == "svr":
        splits = meta.get("splits", {})
        if "train" not in splits:
            raise BadInput(data / "meta.json", "no 'train' split to fit the box → distance SVR on")
        run.svr, run.svr_stats = train_box_regressor(KittiFolder(split_root(meta, "train")),
                                                     [f for f in splits["train"] if f not in set(frames)])
    return run


def _frame_boxes(run: _Run, frame: Any, sweep_threshold: bool) -> tuple[np.ndarray, np.ndarray]:
    """N×4 boxes (x1, y1, x2, y2 px) and N scores of one frame from the run's box source; the
    DPM's detections are also written to ``out/detections/<frame>.txt``."""
    cfg = run.cfg
    if run.source == "oracle":
        return _boxes_of(frame.labels, cfg.classes)
    if run.source == "detections":
        return _boxes_of(read_results(run.det_dir / f"{frame.frame_id}.txt"), cfg.classes)
    d = detect(run.dpm, frame.image_2, threshold=min(cfg.score_threshold, cfg.sweep_min)
               if sweep_threshold else cfg.score_threshold, nms_iou=cfg.nms_iou,
               horizon_row=float(frame.calib.P2[1, 2]), band=run.band)
    write_results(run.out / "detections" / f"{frame.frame_id}.txt", d, run.dpm.meta.get("cls", "Car"))
    return d.boxes, d.scores


def _locate(run: _Run, frame: Any, boxes: np.ndarray, flat: np.ndarray,
            flat_fallback: list[str]) -> np.ndarray:
    """N×2 host-frame (x, y) m of ``boxes``: the SVR's estimate, or the projection of each box's
    bottom centre onto the run's ground model (a frame without a fitted plane: the flat one)."""
    if run.svr is not None:
        return run.svr.predict(boxes, frame.image_2.shape[:2])
    calib = frame.calib
    plane = velodyne_ground_plane(calib) if run.ground == "velodyne" else flat
    if run.ground == "lidar":
        p = run.planes.get(frame.frame_id)
        if p is None or not np.all(np.isfinite(p)):
            flat_fallback.append(frame.frame_id)
        else:
            plane = p
    return project_boxes_host(boxes, calib, plane)


def _locate_frames(run: _Run, sweep_threshold: bool, progress: bool
                   ) -> tuple[dict[str, tuple[np.ndarray, np.ndarray]], list[dict[str, str]], list[str]]:
    """Per frame id the located (x, y) and scores of its boxes; the skipped frames (file, reason)
    and the frames that fell back to the flat ground."""
    cache: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    skipped: list[dict[str, str]] = []
    flat_fallback: list[str] = []
    flat = flat_ground_plane(run.cfg.camera_height_m)
    for fid in progress_bar(run.frames, desc=f"baseline {run.source}", unit="frame", disable=not progress):
        frame = run.folder.frame(fid)
        try:
            boxes, scores = _frame_boxes(run, frame, sweep_threshold)
        except BadInput as err:
            if run.source == "detections" and err.path is not None and err.path.parent == run.det_dir:
                raise  # a missing or bad results file is the user's input: stop and name it
            log.warning("skipping frame %s: %s", fid, err)
            skipped.append({"frame_id": fid, "file": str(err.path), "reason": err.problem})
            continue
        cache[fid] = (_locate(run, frame, boxes, flat, flat_fallback), scores)
    return cache, skipped, flat_fallback


def _threshold_sweep(run: _Run, scored_targets: pd.DataFrame,
                     cache: dict[str, tuple[np.ndarray, np.ndarray]]) -> list[dict[str, Any]]:
    """Table 4's d and d\\FP at each score threshold of the config's sweep; writes ``out/sweep.csv``."""
    cfg, sweep = run.cfg, []
    for thr in np.arange(cfg.sweep_min, cfg.sweep_max + 1e-9, cfg.sweep_step):
        m = score(scored_targets, _rows_at(cache, float(thr)), note_extra=False)
        sweep.append({"threshold": round(float(thr), 6), "d": m["penalized"]["d"], "d_no_fp": m["no_fp"]["d"],
                      "n": m["penalized"]["n"]})
        log.info("threshold %.2f: d %.3f, d\\FP %s", thr, m["penalized"]["d"],
                 "n/a" if m["no_fp"]["d"] is None else f"{m['no_fp']['d']:.3f}")
    write_csv(run.out / "sweep.csv", pd.DataFrame(sweep))
    return sweep


def evaluate_baseline(data: str | Path, out: str | Path, detector: str | None = "hog",
                      detections: str | Path | None = None, model: str | Path | None = None,
                      ground: str = "camera", split: str | None = None, sweep_threshold: bool = False,
                      config: str | Path | None = None, progress: bool = True,
                      method: str | None = None, locate: str = "proj",
                      score_threshold: float | None = None) -> dict[str, Any]:
    """Run the projection baseline on the ``split`` frames of the prepared set ``data``.

    Writes ``out/predictions.csv``, ``out/metrics.json`` (SPEC §3–4), ``out/report.json``,
    with ``detector="hog"`` the DPM's KITTI results in ``out/detections/``, and with
    ``sweep_threshold`` ``out/sweep.csv`` (threshold, d, d\\FP). Returns the metrics dict (with
    ``"sweep"`` when asked). ``locate="svr"``: boxes → positions by the SVR of ``svr.py``, fitted
    on the ground-truth boxes of the ``train`` split, instead of the ground projection.
    ``score_threshold`` overrides the config's (detections scoring below it are dropped).
    """
    t0 = time.time()
    data, out = Path(data), Path(out)
    run = _plan_run(data, out, detector, detections, model, ground, split, config, locate, score_threshold)
    out.mkdir(parents=True, exist_ok=True)
    cache, skipped, flat_fallback = _locate_frames(run, sweep_threshold, progress)

    threshold = None if run.source == "oracle" else run.cfg.score_threshold
    write_csv(out / "predictions.csv", _rows_at(cache, threshold))
    if method is None:  # the default name says where the boxes came from and which ground
        method = {"hog": "DPM", "oracle": "Oracle boxes", "detections": "Detections"}[run.source]
        method += " + SVR" if run.svr is not None else f" + Proj. ({run.ground} ground)"
    # scored on the split's frames that were read (skipped frames are listed in the report)
    scored_targets = run.targets[run.targets["frame_id"].isin(list(cache))].copy()
    scored_targets.attrs["path"] = str(data / "frame_targets.csv")
    metrics = score(scored_targets, read_predictions(out / "predictions.csv"))
    metrics["method"] = method
    write_json(out / "metrics.json", metrics)
    sweep = _threshold_sweep(run, scored_targets, cache) if sweep_threshold and run.source != "oracle" else None
    if sweep is not None:
        metrics["sweep"] = sweep
    _write_baseline_report(run, detections, method, threshold, cache, skipped, flat_fallback, sweep, locate,
                           time.time() - t0)
    return metrics


def _write_baseline_report(run: _Run, detections: str | Path | None, method: str, threshold: float | None,
                           cache: dict[str, Any], skipped: list[dict[str, str]], flat_fallback: list[str],
                           sweep: list[dict[str, Any]] | None, locate: str, seconds: float) -> None:
    out, model_path = run.out, run.model_path
    write_report(out, {
        "command": "evaluate", "mode": "baseline proj",
        "inputs": {"data": str(run.data), "root": str(run.root),
                   "model": None if model_path is None else str(model_path),
                   "detections": None if detections is None else str(detections), "config": str(run.cfg_path)},
        "outputs": [str(out / n) for n in ("predictions.csv", "metrics.json")]
        + ([str(out / "detections")] if run.source == "hog" else []) + ([str(out / "sweep.csv")] if sweep else []),
        "did": f"{method}: {len(cache)} of {len(run.frames)} {run.split} frames projected and scored",
        "baseline": "proj", "source": run.source, "ground": run.ground, "split": run.split,
        "data": str(run.data), "root": str(run.root), "model": None if model_path is None else str(model_path),
        "detections": None if detections is None else str(detections), "config": str(run.cfg_path),
        "settings": asdict(run.cfg), "frames_listed": len(run.frames), "frames_scored": len(cache),
        "skipped": skipped, "lidar_plane_missing_used_flat": flat_fallback,
        "score_threshold": threshold, "method": method, "sweep": sweep, "locate": locate, "svr": run.svr_stats,
        "seconds": round(seconds, 3),
    })
