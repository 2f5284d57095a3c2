"""``prepare_kitti``: targets, LiDAR counts, ground planes and net samples of a KITTI folder.

Before any image is decoded, every frame's rows in the sample arrays are known (one image per
camera); the arrays are created as partial files ``O/.cache/<range>_<split>.npy.part`` (their
``.npy`` header, disk space reserved). Worker processes decode each frame, write its net inputs
straight into their rows (plain ``pwrite``; no second copy, no memory map) and hand back its
small results (targets, plane, sample labels), which the parent appends to the journal
``O/.cache/done.jsonl``. Once every frame is done the tables (``frame_targets.csv``,
``ground_planes.csv``, ``samples/<range>_<split>.parquet``, ``report.json``) are written
atomically, the arrays renamed to ``samples/<range>_<split>.npy`` (copied without the rows of
skipped frames if any were), and ``meta.json`` is written last. A killed run resumes from the
journal (frames journalled are complete) and ends with the same bytes as an uninterrupted one.
Memory stays at a few frames per process whatever the number of frames.
"""

from __future__ import annotations

import io
import json
import logging
import multiprocessing as mp
import os
import shutil
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pandas as pd

from kitti_affordance.core.config import at_least, fraction, positive
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import atomic_path, write_bytes, write_csv, write_json, write_parquet, write_report
from kitti_affordance.core.progress import progress_bar
from kitti_affordance.core.workers import keep_freed_memory, worker_initializer
from kitti_affordance.core.zones import FRAME_RANGE, RANGES, ZONES
from kitti_affordance.kitti.calib import KITTI_LIDAR_HEIGHT_M, Calibration
from kitti_affordance.kitti.frames import KittiFolder, KittiFrame
from kitti_affordance.kitti.images import read_image
from kitti_affordance.kitti.layout import SplitPlan, plan_splits
from kitti_affordance.kitti.lidar import (
    calibration_ground_plane,
    counts_and_ground_plane,
    read_velodyne_if_any,
    warm_up_kernels,
)
from kitti_affordance.ranging import area_resize
from kitti_affordance.ranging.targets import (
    closest_per_zone,
    positions_in_views,
    reference_points_rect,
    vehicle_mask,
    zone_targets,
)

log = logging.getLogger(__name__)

INPUT_W, INPUT_H = 497, 150
TARGET_COLUMNS = ("x_left", "y_left", "x_central", "y_central", "x_right", "y_right")
PRESENT_COLUMNS = ("present_left", "present_central", "present_right")
FRAME_TARGET_COLUMNS = ("frame_id", "zone", "present", "x", "y", "fully_visible", "cls", "truncated",
                        "occluded", "num_lidar_points")
PLANE_COLUMNS = ("frame_id", "a", "b", "c", "d", "inliers", "source")  # source: lidar | calibration | none
_CACHE_VERSION = 2  # 2: augmented samples' targets in their own image geometry


@dataclass(frozen=True)
class PrepareConfig:
    """Settings of ``prepare_kitti`` (``configs/prepare.yaml``)."""

    classes: tuple[str, ...] = ("Car", "Van")
    train_splits: tuple[str, ...] = ("train",)
    use_image_3: bool = True
    mirror: bool = True
    negatives: bool = True
    fully_visible_max_truncation: float = fraction(0.01)
    lidar_height_m: float = positive(KITTI_LIDAR_HEIGHT_M)
    plane_max_range_m: float = positive(40.0)
    plane_distance_threshold_m: float = positive(0.15)
    plane_iterations: int = at_least(100, 1)


# ----------------------------------------------------------------------------- net inputs
def near_input(rgb: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Near-range net input: the whole image resized to 497×150 (area interpolation: OpenCV's
    ``INTER_AREA`` weights, :mod:`~kitti_affordance.ranging.area_resize`), uint8 RGB; written
    into ``out`` (150×497×3 uint8, C-contiguous) when given."""
    return area_resize.resize_area(rgb, (INPUT_W, INPUT_H), out)


def far_input(rgb: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Far-range net input: the 497×150 crop at native resolution centred on the image centre
    (zero-padded where the image is smaller); written into ``out`` (150×497×3 uint8) when given."""
    h, w = rgb.shape[:2]
    x0 = int(round(w / 2 - INPUT_W / 2))
    y0 = int(round(h / 2 - INPUT_H / 2))
    sx0, sy0 = max(x0, 0), max(y0, 0)
    sx1, sy1 = min(x0 + INPUT_W, w), min(y0 + INPUT_H, h)
    if out is None:
        out = np.zeros((INPUT_H, INPUT_W, 3), dtype=np.uint8)
    elif (sx1 - sx0, sy1 - sy0) != (INPUT_W, INPUT_H):
        out[...] = 0  # padding around a smaller image
    out[sy0 - y0:sy1 - y0, sx0 - x0:sx1 - x0] = rgb[sy0:sy1, sx0:sx1]
    return out


INPUT_FUNCS = {"near": near_input, "far": far_input}


def mirror_axis(range_name: str, width: int) -> float:
    """Pixel column (of the full ``width``-wide image) about which the flipped net input of
    ``range_name`` mirrors it: the image centre ``(width − 1)/2`` for the near input (a resize of
    the whole image), the crop's centre for the far input."""
    if range_name == "far":
        return int(round(width / 2 - INPUT_W / 2)) + (INPUT_W - 1) / 2
    return (width - 1) / 2


# ----------------------------------------------------------------------------- one frame
def frame_target_rows(frame_id: str, objects: list, xy: np.ndarray, counts: np.ndarray,
                      cfg: PrepareConfig) -> list[dict[str, Any]]:
    """The three ``frame_targets.csv`` rows of one frame (``xy``: positions of ``objects``)."""
    mask = vehicle_mask(objects, cfg.classes)
    veh = np.flatnonzero(mask)
    idx = closest_per_zone(xy[veh], FRAME_RANGE) if veh.size else {z: None for z in ZONES}
    rows = []
    for zone in ZONES:
        i = idx[zone]
        if i is None:
            rows.append({"frame_id": frame_id, "zone": zone, "present": 0, "x": None, "y": None,
                         "fully_visible": None, "cls": None, "truncated": None, "occluded": None,
                         "num_lidar_points": None})
            continue
        k = int(veh[i])
        o = objects[k]
        rows.append({"frame_id": frame_id, "zone": zone, "present": 1, "x": round(float(xy[k, 0]), 4),
                     "y": round(float(xy[k, 1]), 4),
                     "fully_visible": int(o.truncated < cfg.fully_visible_max_truncation), "cls": o.type,
                     "truncated": o.truncated, "occluded": o.occluded,
                     "num_lidar_points": None if counts is None else int(counts[k])})
    return rows


def process_frame(folder: KittiFolder, frame_id: str, augment: bool, cfg: PrepareConfig) -> dict[str, Any]:
    """Everything ``prepare_kitti`` needs from one frame. Raises :class:`BadInput` on bad files."""
    frame = folder.frame(frame_id)
    calib = frame.calib
    objects = frame.labels
    cams = [2] + ([3] if augment and cfg.use_image_3 and frame.has_image_3 else [])
    inputs, widths = _net_inputs(frame, cams)
    counts, plane, inliers, source, notes = _lidar_of(frame, objects, cfg)
    ref = reference_points_rect(objects, calib)  # every object's, rect frame
    xy = calib.rect_to_host(ref)[:, :2]
    rows = frame_target_rows(frame_id, objects, xy, counts, cfg)
    metas = sample_meta(ref[vehicle_mask(objects, cfg.classes)], calib, list(zip(cams, widths)), augment, cfg)
    samples = {rname: {"images": inputs[rname], "meta": metas[rname]} for rname in RANGES}
    return {"rows": rows, "plane": [frame_id, *plane.tolist(), int(inliers), source], "samples": samples,
            "cameras": cams, "notes": notes}


def _net_inputs(frame: KittiFrame, cams: list[int]) -> tuple[dict[str, np.ndarray], list[int]]:
    """Per range, the net inputs of the frame's ``cams`` (n×150×497×3 uint8, camera order), and
    each image's width. Each image is cut into its inputs as soon as it is decoded, while it is
    still in the CPU's cache (not after the next image and the scan have pushed it out), and not
    kept on the frame."""
    per_range = {rname: np.empty((len(cams), INPUT_H, INPUT_W, 3), np.uint8) for rname in RANGES}
    widths = []
    for i, cam in enumerate(cams):
        img = read_image(frame.paths.image_2 if cam == 2 else frame.paths.image_3)
        widths.append(img.shape[1])
        for rname in RANGES:
            INPUT_FUNCS[rname](img, per_range[rname][i])  # straight into the frame's batch
    return per_range, widths


def sample_meta(ref_veh: np.ndarray, calib: Calibration, cams: list[tuple[int, int]], augment: bool,
                cfg: PrepareConfig) -> dict[str, np.ndarray]:
    """Per range, the sample rows of one frame: n×12 ``(image row within the frame, camera,
    mirror, x_l, y_l, x_c, y_c, x_r, y_r, present_l, present_c, present_r)``, one per camera of
    ``cams`` (``(camera, image width)``) and, when ``augment`` and ``cfg.mirror``, its flip too;
    targets as each sample's image shows the vehicles ``ref_veh`` (K×3, rect frame: camera 3's
    baseline, the flip's axis; :func:`~kitti_affordance.ranging.targets.positions_in_views`).
    Without ``cfg.negatives``, augmented samples with no vehicle in range are left out."""
    specs = [(rname, ci, cam, mirror, mirror_axis(rname, width) if mirror else None)
             for rname in RANGES for ci, (cam, width) in enumerate(cams)
             for mirror in ((0, 1) if augment and cfg.mirror else (0,))]
    seen: dict[tuple[int, float | None], np.ndarray] = {}
    for cam in dict.fromkeys(cam for _, _, cam, _, _ in specs):
        axes = list(dict.fromkeys(axis for _, _, c, _, axis in specs if c == cam))
        seen.update(zip(((cam, a) for a in axes), positions_in_views(ref_veh, calib, cam, axes)))
    vals, present = zone_targets(np.stack([seen[(cam, axis)] for _, _, cam, _, axis in specs]),
                                 [RANGES[rname] for rname, *_ in specs])
    meta: dict[str, list] = {rname: [] for rname in RANGES}
    for (rname, ci, cam, mirror, _), v, p in zip(specs, vals, present):
        if augment and not cfg.negatives and not p.any():
            continue
        meta[rname].append([ci, cam, mirror, *v.tolist(), *p.tolist()])
    return {r: np.array(m, dtype=np.float64).reshape(-1, 12) for r, m in meta.items()}


def _lidar_of(frame: KittiFrame, objects: list, cfg: PrepareConfig
              ) -> tuple[np.ndarray | None, np.ndarray, int, str, list[dict[str, str]]]:
    """LiDAR counts per object, the ground plane ``abcd`` (rect frame), its inlier count, where the
    plane comes from and the frame's notes. No velodyne file: counts None, plane NaN, source
    ``none`` (a set without LiDAR). An empty (0-byte) or unreadable one: counts None, the
    calibration's plane (host z = 0, 0 inliers), source ``calibration`` and a note."""
    calib = frame.calib
    pts, problem = read_velodyne_if_any(frame.paths.velodyne)
    if problem is not None:
        return None, calibration_ground_plane(calib), 0, "calibration", [{
            "frame_id": frame.frame_id, "file": str(frame.paths.velodyne),
            "reason": f"{problem}: no LiDAR counts; ground plane from the calibration (host z = 0)"}]
    if pts is None:
        return None, np.full(4, np.nan), 0, "none", []
    counts, plane, inliers = counts_and_ground_plane(pts, objects, calib, max_range_m=cfg.plane_max_range_m,
                                                     distance_threshold_m=cfg.plane_distance_threshold_m,
                                                     iterations=cfg.plane_iterations)
    return counts, plane, inliers, "lidar", []


# ----------------------------------------------------------------------------- output arrays
_IMG_BYTES = INPUT_H * INPUT_W * 3


def _npy_header(n_images: int) -> bytes:
    """The ``.npy`` (format 1.0) header of an n×150×497×3 uint8 array, as ``np.save`` writes it."""
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": "|u1", "fortran_order": False,
                                               "shape": (n_images, INPUT_H, INPUT_W, 3)})
    return buf.getvalue()


@dataclass(frozen=True)
class _Slots:
    """Where each frame's images go: per (range, split) array, the first row of every member
    frame (splits in order, 1 image per camera), the rows in all, the length of its ``.npy``
    header and the partial file."""

    first_row: dict[tuple[str, str], dict[str, int]]
    rows: dict[tuple[str, str], int]
    header_len: dict[tuple[str, str], int]
    n_images: dict[str, int]
    part: dict[tuple[str, str], Path]

    def offset(self, key: tuple[str, str], frame_id: str) -> int:
        """Byte offset of ``frame_id``'s first image in the partial array of ``key``."""
        return self.header_len[key] + self.first_row[key][frame_id] * _IMG_BYTES


def _plan_slots(out: Path, sets: dict[str, list[str]], augment_of: dict[str, bool],
                folder_of: dict[str, KittiFolder], cfg: PrepareConfig) -> _Slots:
    """Rows of every frame in the arrays, known before any image is decoded: a frame has one
    image per camera (image_3 too when it is augmented, ``use_image_3`` and the file exists)."""
    n_images = {f: 1 + int(aug and cfg.use_image_3 and folder_of[f].frame(f).has_image_3)
                for f, aug in augment_of.items()}
    first_row, rows, header_len, part = {}, {}, {}, {}
    for sname, members in sets.items():
        for rname in RANGES:
            key = (rname, sname)
            first_row[key], row = {}, 0
            for f in members:
                first_row[key][f], row = row, row + n_images[f]
            rows[key], part[key] = row, out / ".cache" / f"{rname}_{sname}.npy.part"
            header_len[key] = len(_npy_header(row))
    return _Slots(first_row, rows, header_len, n_images, part)


def _final_npy(part: Path) -> Path:
    """``O/samples/<range>_<split>.npy`` of the partial array ``O/.cache/<range>_<split>.npy.part``."""
    return part.parent.parent / "samples" / part.name.removesuffix(".part")


def _open_parts(slots: _Slots, resuming: bool) -> dict[tuple[str, str], int]:
    """File descriptors of the partial arrays (header + every row, disk space reserved up front:
    a full disk is an error here, never a signal later); kept as they are when resuming."""
    fds = {}
    for key, path in slots.part.items():
        if resuming and not path.is_file() and _final_npy(path).is_file():
            continue  # moved by a run killed while assembling (a resumed run had all its parts)
        header = _npy_header(slots.rows[key])
        size = slots.header_len[key] + slots.rows[key] * _IMG_BYTES
        fresh = not (path.is_file() and path.stat().st_size == size)
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | (os.O_TRUNC if fresh else 0), 0o644)
            if fresh:
                os.pwrite(fd, header, 0)
                if size > len(header):
                    os.posix_fallocate(fd, 0, size)
        except OSError as err:
            raise BadInput(path, f"cannot reserve {size} bytes for the samples ({err.strerror})") from None
        fds[key] = fd
    return fds


def _finish_array(slots: _Slots, key: tuple[str, str], frames: list[str], fd: int | None, npy: Path) -> None:
    """Move the partial array of ``key`` to ``npy``; when frames were skipped, copy the rows of
    the ``frames`` kept (in order) into a new array instead (``fd`` None: done already)."""
    if fd is None:
        return
    if len(frames) == len(slots.first_row[key]):
        os.close(fd)
        os.replace(slots.part[key], npy)
        return
    n = sum(slots.n_images[f] for f in frames)
    with atomic_path(npy) as tmp, open(tmp, "wb") as fh:
        fh.write(_npy_header(n))
        for f in frames:  # one frame's images at a time: memory stays bounded
            fh.write(os.pread(fd, slots.n_images[f] * _IMG_BYTES, slots.offset(key, f)))
    os.close(fd)
    slots.part[key].unlink()


# ----------------------------------------------------------------------------- resume journal
def _journal_path(out: Path) -> Path:
    return out / ".cache" / "done.jsonl"


def _read_journal(path: Path) -> dict[str, dict[str, Any]]:
    """Finished frames (id → entry) of a killed run; a half-written last line is dropped (and
    cut from the file, so that appends go on from a whole line)."""
    done: dict[str, dict[str, Any]] = {}
    if not path.is_file():
        return done
    raw = path.read_bytes()
    good = 0
    for line in raw.splitlines(keepends=True):
        try:
            entry = json.loads(line)
        except ValueError:
            break
        if not line.endswith(b"\n"):
            break
        done[entry["frame_id"]] = entry
        good += len(line)
    if good < len(raw):
        with open(path, "r+b") as fh:
            fh.truncate(good)
    return done


# ----------------------------------------------------------------------------- worker glue
_W: dict[str, Any] = {}


def _init_worker(folder_of: dict[str, KittiFolder], slots: _Slots, fds: dict[tuple[str, str], int],
                 cfg: PrepareConfig) -> None:
    cv2.setNumThreads(1)
    _W.update(folder_of=folder_of, slots=slots, fds=fds, cfg=cfg)


def _init_pool_worker(*init_args: Any) -> None:
    """A forked worker: :func:`_init_worker`, and malloc keeping freed memory (its frames'
    image buffers reused, not page-faulted in again: :func:`keep_freed_memory`)."""
    keep_freed_memory()
    _init_worker(*init_args)


def _work(task: tuple[str, bool, list[tuple[str, str]]]) -> str:
    """Process one frame, write its images into their rows of the partial arrays (plain
    ``pwrite`` at the row's offset), and return its journal line (no images in it)."""
    frame_id, augment, keys = task
    try:
        res = process_frame(_W["folder_of"][frame_id], frame_id, augment, _W["cfg"])
    except BadInput as err:
        return json.dumps({"frame_id": frame_id, "skip": {"frame_id": frame_id,
                                                          "file": str(err.path) if err.path else None,
                                                          "reason": str(err)}}) + "\n"
    slots = _W["slots"]
    for rname, sname in keys:
        images = res["samples"][rname]["images"]
        if len(images) != slots.n_images[frame_id]:  # the plan and the frame disagree: a bug, not input
            raise RuntimeError(f"frame {frame_id}: {len(images)} images, {slots.n_images[frame_id]} planned")
        os.pwrite(_W["fds"][(rname, sname)], np.ascontiguousarray(images),  # the array's own buffer
                  slots.offset((rname, sname), frame_id))
    small = {k: v for k, v in res.items() if k != "samples"}
    small["meta"] = {r: res["samples"][r]["meta"].tolist() for r in RANGES}
    return json.dumps({"frame_id": frame_id, "res": small}) + "\n"


# ----------------------------------------------------------------------------- the command
def _resolve_splits(split_dir: Path, split: str | None, split_files: dict[str, Path] | None,
                    allow_overlap: bool) -> SplitPlan:
    """The splits to prepare (see :func:`kitti_affordance.kitti.layout.plan_splits`), only
    ``split`` if given."""
    plan = plan_splits(split_dir, split_files, allow_overlap)
    if split is not None:
        if split not in plan.ids:
            raise BadInput(split_dir, f"no split {split!r}; known: {', '.join(sorted(plan.ids))}")
        plan = SplitPlan({split: plan.ids[split]}, {split: plan.folders[split]}, {split: plan.files[split]},
                         plan.left_out)
    return plan


def _start_or_resume(out: Path, split_dir: Path, sets: dict[str, list[str]], augment_of: dict[str, bool],
                     folder_of: dict[str, KittiFolder], cfg: PrepareConfig) -> tuple[_Slots, dict]:
    """The row plan and the open partial arrays: those of a killed run with the same settings,
    splits and frames (``.cache/settings.json``), else a fresh start (earlier outputs stay
    until replaced)."""
    (out / ".cache").mkdir(exist_ok=True)
    slots = _plan_slots(out, sets, augment_of, folder_of, cfg)
    settings = json.dumps({"v": _CACHE_VERSION, "config": asdict(cfg), "root": str(split_dir), "sets": sets,
                           "images": slots.n_images}, sort_keys=True)
    stamp = out / ".cache" / "settings.json"
    if stamp.is_file() and stamp.read_text() == settings:
        return slots, _open_parts(slots, resuming=True)
    if stamp.is_file():
        log.info("settings or frames changed since the interrupted run: starting afresh")
    shutil.rmtree(out / ".cache")
    (out / ".cache").mkdir()
    fds = _open_parts(slots, resuming=False)
    write_bytes(stamp, settings.encode())  # last: a run that finds the stamp finds every part
    return slots, fds


def _run_frames(tasks: list, workers: int, init_args: tuple):
    """Journal lines of ``tasks`` as they finish, in ``workers`` forked processes (or here)."""
    if workers > 1 and len(tasks) > 1:
        warm_up_kernels()  # compiled (or loaded from numba's cache) once, before the fork
        area_resize.warm_up()
        with mp.get_context("fork").Pool(workers, **worker_initializer(_init_pool_worker, init_args)) as pool:
            yield from pool.imap_unordered(_work, tasks, chunksize=4)
    else:
        _init_worker(*init_args)
        for task in tasks:
            yield _work(task)


def augmented_frames(sets: dict[str, list[str]], cfg: PrepareConfig) -> dict[str, bool]:
    """Frame id → whether it is augmented (image_3, mirror): it is in one of ``cfg.train_splits``."""
    augment_of: dict[str, bool] = {}
    for name, members in sets.items():
        for f in members:
            augment_of[f] = augment_of.get(f, False) or name in cfg.train_splits
    return augment_of


def prepare_kitti(root: str | Path, out: str | Path, split: str | None = None, workers: int = 1,
                  cfg: PrepareConfig | None = None, split_files: dict[str, Path] | None = None,
                  progress: bool = True, allow_overlap: bool = False) -> dict[str, Any]:
    """Prepare a KITTI object folder (SPEC §2, §4) into ``out``; returns the report dict.
    Splits per :func:`kitti_affordance.kitti.layout.plan_splits` (a frame in two splits is
    :class:`BadInput` unless ``allow_overlap``); the ``train_splits`` are augmented."""
    t0 = time.time()
    cfg = cfg or PrepareConfig()
    folder = KittiFolder.find(root, lidar_height=cfg.lidar_height_m).resolve()
    split_dir = folder.split_dir
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise BadInput(out, "output path exists and is not a folder")
    if not folder.frame_ids():
        raise BadInput(split_dir / "label_2", "no label files (*.txt) found")
    plan = _resolve_splits(split_dir, split, split_files, allow_overlap)  # before anything is written
    out.mkdir(parents=True, exist_ok=True)
    sets = plan.ids
    folder_of = {f: KittiFolder(d, folder.lidar_height) for f, d in plan.folder_of().items()}
    augment_of = augmented_frames(sets, cfg)
    todo_ids = sorted(augment_of)

    slots, fds = _start_or_resume(out, split_dir, sets, augment_of, folder_of, cfg)
    journal = _read_journal(_journal_path(out))
    keys_of: dict[str, list[tuple[str, str]]] = {f: [] for f in todo_ids}
    for key, first in slots.first_row.items():
        for f in first:
            keys_of[f].append(key)
    tasks = [(f, augment_of[f], keys_of[f]) for f in todo_ids if f not in journal]
    log.info("%d frames (%d done before), %d workers", len(todo_ids), len(todo_ids) - len(tasks), workers)
    with progress_bar(total=len(tasks), desc="prepare_kitti", unit="frame", disable=not progress) as bar, \
            open(_journal_path(out), "ab") as jf:
        for line in _run_frames(tasks, workers, (folder_of, slots, fds, cfg)):
            jf.write(line.encode())  # after the frame's images: a journalled frame is complete
            jf.flush()
            entry = json.loads(line)
            journal[entry["frame_id"]] = entry
            bar.update()
    report = _assemble(out, folder, sets, augment_of, journal, slots, fds, cfg)
    report["inputs"] = {"root": str(root), "split_files": [str(p) for p in (split_files or {}).values()] or None}
    report["seconds"] = round(time.time() - t0, 3)
    report["workers"] = workers
    report["split_folders"] = {k: str(v) for k, v in plan.folders.items()}
    report["splits_left_out"] = plan.left_out
    write_report(out, report)
    write_json(out / "meta.json", {"root": str(split_dir), "splits": report["splits"],
                                   "roots": report["split_folders"], "splits_left_out": plan.left_out,
                                   "ranges": {k: list(v) for k, v in RANGES.items()},
                                   "input_size": [INPUT_W, INPUT_H], "classes": list(cfg.classes),
                                   "config": asdict(cfg)})
    shutil.rmtree(out / ".cache", ignore_errors=True)
    return report


def _assemble(out: Path, folder: KittiFolder, sets: dict[str, list[str]], augment_of: dict[str, bool],
              journal: dict[str, dict[str, Any]], slots: _Slots, fds: dict, cfg: PrepareConfig) -> dict[str, Any]:
    """Write the tables and move the sample arrays to their final names (every frame is done)."""
    todo_ids = sorted(augment_of)
    results = {f: journal[f]["res"] for f in todo_ids if "res" in journal[f]}
    skipped = [journal[f]["skip"] for f in todo_ids if "skip" in journal[f]]
    lidar_notes = [n for f in todo_ids if "res" in journal[f] for n in journal[f]["res"].get("notes", [])]
    for n in lidar_notes:
        log.warning("frame %s: %s: %s", n["frame_id"], n["file"], n["reason"])
    for s in skipped:
        log.warning("skipped frame %s: %s", s["frame_id"], s["reason"])

    rows = [r for f in sorted(results) for r in results[f]["rows"]]
    targets = pd.DataFrame(rows, columns=list(FRAME_TARGET_COLUMNS))
    for col in ("present", "fully_visible", "occluded", "num_lidar_points"):
        targets[col] = targets[col].astype("Int64")
    write_csv(out / "frame_targets.csv", targets)
    planes = pd.DataFrame([results[f]["plane"] for f in sorted(results)], columns=list(PLANE_COLUMNS))
    planes["inliers"] = planes["inliers"].astype("int64")
    write_csv(out / "ground_planes.csv", planes)

    counts: dict[str, Any] = {"frames": {}, "samples": {}, "vehicles": {}}
    (out / "samples").mkdir(exist_ok=True)
    for sname, members in sets.items():
        ok = [f for f in members if f in results]
        counts["frames"][sname] = len(ok)
        for rname in RANGES:
            idx = _write_samples(out / "samples", rname, sname, ok, results, slots, fds.get((rname, sname)))
            counts["samples"][f"{rname}_{sname}"] = int(len(idx))
            unaug = idx[(idx.camera == 2) & (idx.mirror == 0)]
            counts["vehicles"][f"{rname}_{sname}"] = {z: int(unaug[f"present_{z}"].sum()) for z in ZONES}
    present = targets[targets.present == 1]
    samples = [f"samples/{r}_{s}.{ext}" for s in sets for r in RANGES for ext in ("npy", "parquet")]
    return {
        "command": "prepare_kitti",
        "outputs": [str(out / n) for n in ("frame_targets.csv", "ground_planes.csv", *samples, "meta.json")],
        "did": f"{len(results)} of {len(todo_ids)} frames read: targets, LiDAR counts, ground planes, "
               f"{sum(counts['samples'].values())} net samples",
        "root": str(folder.split_dir), "out": str(out.resolve()),
        "frames_listed": len(todo_ids), "frames_read": len(results), "frames_skipped": len(skipped),
        "skipped": skipped, "lidar_notes": lidar_notes, "splits": {k: [f for f in v if f in results] for k, v in sets.items()},
        "vehicles_per_zone": {z: int((present.zone == z).sum()) for z in ZONES},
        "vehicles_per_zone_and_range": counts["vehicles"], "samples": counts["samples"],
        "frames_per_split": counts["frames"], "config": asdict(cfg),
    }


def _write_samples(folder: Path, rname: str, sname: str, frames: list[str], results: dict[str, Any],
                   slots: _Slots, fd: int | None) -> pd.DataFrame:
    """Put ``<range>_<split>.npy`` (written row by row by the workers) under its final name and
    write its Parquet index atomically; return the index."""
    metas = [np.asarray(results[f]["meta"][rname], dtype=np.float64).reshape(-1, 12) for f in frames]
    m = np.concatenate(metas) if metas else np.empty((0, 12))
    per_frame = [len(x) for x in metas]
    first_rows = np.cumsum([0] + [slots.n_images[f] for f in frames])[:-1]  # the frame's first image row
    present = m[:, 9:12].astype(np.int64)
    columns = {"row": np.repeat(first_rows, per_frame).astype(np.int64) + m[:, 0].astype(np.int64),
               "frame_id": np.repeat(np.array(frames, dtype=object), per_frame),
               "camera": m[:, 1].astype(np.int64), "mirror": m[:, 2].astype(np.int64),
               "negative": (~present.any(axis=1)).astype(np.int64),
               **{c: m[:, 3 + i].astype(np.float32) for i, c in enumerate(TARGET_COLUMNS)},
               **{c: present[:, i] for i, c in enumerate(PRESENT_COLUMNS)}}
    _finish_array(slots, (rname, sname), frames, fd, folder / f"{rname}_{sname}.npy")
    idx = pd.DataFrame(columns)
    write_parquet(folder / f"{rname}_{sname}.parquet", idx)
    return idx
