"""Running a DPM on images: pyramid → scores → boxes → non-maximum suppression → KITTI results."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
import torchvision

from kitti_affordance.kitti.labels import Object3D, write_labels
from kitti_affordance.ranging.baselines.dpm.features import Pyramid, feature_pyramid, pyramid_scales
from kitti_affordance.ranging.baselines.dpm.model import DPMModel, placement_box, score_pyramid

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Detections:
    """Boxes ``N×4 (x1, y1, x2, y2)`` in image_2 pixels, ``N`` scores, best first."""

    boxes: np.ndarray
    scores: np.ndarray
    components: np.ndarray

    def __len__(self) -> int:
        return len(self.scores)


@dataclass(frozen=True)
class GroundBand:
    """Where a vehicle standing on the road can appear: the bottom edge of a box ``H`` px high lies
    between ``H · camera_height / max_object_height`` and ``H · camera_height / min_object_height``
    px below the horizon row (``cy`` of the calibration's P2), widened by ``margin_px + margin_frac · H``
    for pitch, slopes and box error. Root placements outside it are not scored (configs/baseline.yaml)."""

    camera_height_m: float = 1.65
    min_object_height_m: float = 1.2
    max_object_height_m: float = 3.5
    margin_px: float = 20.0
    margin_frac: float = 0.15

    def bottom_limits(self, box_height: np.ndarray | float, horizon_row: float) -> tuple[np.ndarray, np.ndarray]:
        """Lowest and highest image row (px) of the bottom edge of a box ``box_height`` px high."""
        H = np.asarray(box_height, np.float64)
        m = self.margin_px + self.margin_frac * H
        return (horizon_row + H * self.camera_height_m / self.max_object_height_m - m,
                horizon_row + H * self.camera_height_m / self.min_object_height_m + m)

    def contains(self, boxes: np.ndarray, horizon_row: float) -> np.ndarray:
        """Which N×4 boxes ``(x1, y1, x2, y2)`` (px) stand in the band → N bools."""
        b = np.asarray(boxes, np.float64).reshape(-1, 4)
        lo, hi = self.bottom_limits(b[:, 3] - b[:, 1], horizon_row)
        return (b[:, 3] >= lo) & (b[:, 3] <= hi)


def band_rows(model: DPMModel, scales: list[float], horizon_row: float, band: GroundBand
              ) -> list[tuple[int, int]]:
    """Per root level (scale ``scales[k]``), the root placement rows ``[r0, r1)`` whose corrected
    box bottom lies in ``band`` (the union over components)."""
    rows = []
    for s in scales:
        cell = model.sbin / s
        lo_all, hi_all = [], []
        for comp in model.components:
            rh = comp.root_shape[0]
            o = np.asarray(comp.bbox_offsets, np.float64)
            h = rh * cell
            lo, hi = band.bottom_limits(h * (1.0 + o[3] - o[1]), horizon_row)  # bottom edge, px
            lo_all.append(int(np.floor((lo - o[3] * h) / cell - rh)))
            hi_all.append(int(np.ceil((hi - o[3] * h) / cell - rh)) + 1)
        rows.append((max(min(lo_all), 0), max(hi_all)))
    return rows


def _map_windows(model: DPMModel, n_part: int, n_root: int, interval: int, rows: list[tuple[int, int]]
                 ) -> list[tuple[int, int] | None]:
    """The map rows each pyramid map must hold for root rows ``rows`` (union of its root and part uses)."""
    rh = max(c.root_shape[0] for c in model.components)
    with_parts = [c for c in model.components if c.n_parts]
    win: list[list[int] | None] = [None] * (n_part + n_root)

    def add(j: int, a: int, b: int) -> None:
        if b > a:
            win[j] = [a, b] if win[j] is None else [min(win[j][0], a), max(win[j][1], b)]

    for k, (r0, r1) in enumerate(rows):
        add(n_part + k, r0, r1 + rh - 1)
        if with_parts and r1 > r0:
            pj = k if k < interval else n_part + k - interval
            a = min(2 * r0 + int(c.anchors[:, 0].min()) for c in with_parts) - model.deform_radius
            b = max(2 * (r1 - 1) + int(c.anchors[:, 0].max()) + c.parts.shape[1] for c in with_parts)
            add(pj, a, b + model.deform_radius)
    return [(0, 0) if w is None else (max(w[0], 0), w[1]) for w in win]


def pyramid_for(model: DPMModel, rgb: np.ndarray, reference: bool = False) -> Pyramid:
    """The feature pyramid that ``model`` expects for an RGB image (every row of every level)."""
    return feature_pyramid(rgb, *_pyramid_args(model), reference=reference)


def _pyramid_args(model: DPMModel) -> tuple:
    min_cells = (min(c.root_shape[0] for c in model.components), min(c.root_shape[1] for c in model.components))
    return model.sbin, model.interval, model.max_scale, min_cells, model.min_scale


def banded_pyramid(model: DPMModel, rgb: np.ndarray, horizon_row: float, band: GroundBand
                   ) -> tuple[Pyramid, list[tuple[int, int]]]:
    """The pyramid computed only where the ground band needs features, and the root rows to score."""
    args = _pyramid_args(model)
    scales = pyramid_scales(rgb.shape[0], rgb.shape[1], *args)
    rows = band_rows(model, scales, horizon_row, band)
    windows = _map_windows(model, min(model.interval, len(scales)), len(scales), model.interval, rows)
    return feature_pyramid(rgb, *args, windows=windows), rows


def _candidates(model: DPMModel, levels: list, thr: float, shape: tuple[int, int], keep: int
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clipped boxes, scores and components of placements above ``thr``, at most ``keep`` a level
    (the best), in level order."""
    h, w = shape
    boxes, scores, comps = [], [], []
    for ls in levels:
        ys, xs = np.nonzero(ls.score > thr)
        if ys.size == 0:
            continue
        sc = ls.score[ys, xs]
        if keep and sc.size > keep:
            top = np.sort(np.argpartition(-sc, keep - 1)[:keep])
            ys, xs, sc = ys[top], xs[top], sc[top]
        b = placement_box(model, model.components[ls.component], ls.scale, ys, xs)
        b[:, [0, 2]] = np.clip(b[:, [0, 2]], 0, w - 1)
        b[:, [1, 3]] = np.clip(b[:, [1, 3]], 0, h - 1)
        ok = (b[:, 2] - b[:, 0] > 1) & (b[:, 3] - b[:, 1] > 1)
        boxes.append(b[ok])
        scores.append(sc[ok])
        comps.append(np.full(int(ok.sum()), ls.component))
    if not boxes:
        return np.zeros((0, 4)), np.zeros(0), np.zeros(0, np.int64)
    return np.concatenate(boxes), np.concatenate(scores).astype(np.float64), np.concatenate(comps)


def _nms_top(b: np.ndarray, s: np.ndarray, nms_iou: float, max_detections: int) -> np.ndarray:
    """Indices kept by NMS, best first, at most ``max_detections``: NMS over the best ``K`` boxes
    only, ``K`` doubled until ``max_detections`` survive or all boxes are in (greedy NMS keeps a box
    by the boxes above it alone, so the result is that of NMS over all boxes)."""
    order = np.argsort(-s, kind="stable")
    k = max(10 * max_detections, 1000)
    while True:
        idx = order[:k]
        keep = torchvision.ops.nms(torch.from_numpy(b[idx]), torch.from_numpy(s[idx]), nms_iou).numpy()
        if len(keep) >= max_detections or k >= len(order):
            return idx[keep[:max_detections]]
        k *= 4


def detect(model: DPMModel, rgb: np.ndarray, threshold: float | None = None, nms_iou: float = 0.5,
           max_detections: int = 100, horizon_row: float | None = None, band: GroundBand | None = None,
           reference: bool = False) -> Detections:
    """Detect in one H×W×3 RGB uint8 image; boxes clipped to the image, NMS at ``nms_iou``.

    ``band`` with ``horizon_row`` (the calibration's ``P2[1, 2]``): only placements where a vehicle
    on the ground can stand are scored (:class:`GroundBand`). ``reference``: today's numpy
    features and scoring over every placement, with NMS over every candidate (the slow path that
    the tests compare the fast one with).
    """
    thr = model.threshold if threshold is None else threshold
    if band is not None and horizon_row is not None and not reference:
        pyr, rows = banded_pyramid(model, rgb, horizon_row, band)
    else:
        pyr, rows = pyramid_for(model, rgb, reference), None
    levels = score_pyramid(model, pyr, rows=rows, reference=reference)
    keep_per_level = 0 if reference else max(10 * max_detections, 1000)
    b, s, c = _candidates(model, levels, thr, rgb.shape[:2], keep_per_level)
    if len(s) == 0:
        return Detections(np.zeros((0, 4)), np.zeros(0), np.zeros(0, np.int64))
    if reference:
        keep = torchvision.ops.nms(torch.from_numpy(b), torch.from_numpy(s), nms_iou).numpy()[:max_detections]
    else:
        keep = _nms_top(b, s, nms_iou, max_detections)
    return Detections(b[keep], s[keep], c[keep])


def to_objects(dets: Detections, cls: str = "Car") -> list[Object3D]:
    """Detections as KITTI results records, 2D only: dimensions 0, location −1000, angles −10
    (KITTI's 2D results use −1 dimensions, which this package's label reader rejects)."""
    return [Object3D(cls, -1.0, -1, -10.0, tuple(float(v) for v in b), 0.0, 0.0, 0.0,
                     -1000.0, -1000.0, -1000.0, -10.0, float(s)) for b, s in zip(dets.boxes, dets.scores)]


def write_results(path: str | Path, dets: Detections, cls: str = "Car") -> None:
    """Write one frame's detections as a KITTI results file (16 fields, score last), atomically."""
    write_labels(path, to_objects(dets, cls))
