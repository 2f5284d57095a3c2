"""KITTI frames with the estimates drawn in, beside their LiDAR bird's-eye view (Figure 14b).

Colours (RGB): ground truth black, the ConvNet's estimates green, the detector's boxes and
their ground projections red. On the camera image (image_2 pixels): ground-truth 2D boxes,
detector boxes, and each host-frame estimate ``(x, y)`` (m) drawn where that ground point
projects (a filled dot for the ConvNet), a cross at each detector box's lower-edge centre. The bird's-eye
view: host frame, ``x`` ∈ [−12, 12] m across, ``y`` ∈ [0, 56] m up the panel; LiDAR points
grey (brighter = higher), true box footprints black, estimates as on the image, zone borders
(x = ±1.6 m) dashed.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from kitti_affordance.eval.score import MAX_Y
from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.frames import KittiFolder
from kitti_affordance.kitti.labels import Object3D, box_corners_rect, boxes_array, read_results
from kitti_affordance.ranging.targets import DEFAULT_CLASSES

BLACK, GREEN, RED = (0, 0, 0), (0, 200, 0), (230, 0, 0)
BEV_X = (-12.0, 12.0)  # m, host x
BEV_Y = (0.0, 56.0)  # m, host y
BEV_BG = (255, 255, 255)


@dataclass(frozen=True)
class FrameOverlay:
    """What to draw on one frame: host-frame points (K×2, m) and image boxes (K×4 px)."""

    gt_boxes: np.ndarray  # true 2D boxes (x1, y1, x2, y2) of the counted classes
    gt_footprints: np.ndarray  # K×4×2 host-frame bottom corners of those boxes
    gt_xy: np.ndarray  # the true per-zone targets (frame_targets.csv)
    convnet_xy: np.ndarray
    det_boxes: np.ndarray
    det_xy: np.ndarray  # ground projections of det_boxes


def _host_to_image(xy_host: np.ndarray, calib: Calibration) -> np.ndarray:
    """K×2 ground points (host frame, z = 0) → K×2 image_2 pixels (NaN behind the camera)."""
    xy = np.asarray(xy_host, float).reshape(-1, 2)
    pts = np.column_stack([xy, np.zeros(len(xy))])
    uv, _ = calib.rect_to_image(calib.host_to_rect(pts), cam=2)
    return uv


def _ok(p: np.ndarray) -> bool:
    return bool(np.all(np.isfinite(p)))


def draw_image(image: np.ndarray, calib: Calibration, ov: FrameOverlay) -> np.ndarray:
    """Copy of ``image`` (RGB, image_2) with true boxes (black), detector boxes (red) and the
    ConvNet's ground points (green dots); red crosses mark the detector boxes' lower-edge centres,
    the pixels that the baseline projects onto its ground plane."""
    img = np.ascontiguousarray(image.copy())
    t = max(1, round(img.shape[0] / 190))
    for boxes, col in ((ov.gt_boxes, BLACK), (ov.det_boxes, RED)):
        for b in np.asarray(boxes, float).reshape(-1, 4):
            if _ok(b):
                cv2.rectangle(img, (int(b[0]), int(b[1])), (int(b[2]), int(b[3])), col, t)
    for uv in np.column_stack([(ov.det_boxes[:, 0] + ov.det_boxes[:, 2]) / 2, ov.det_boxes[:, 3]]):
        if _ok(uv):  # the lower-edge centre: the pixel that the baseline projects to the ground
            cv2.drawMarker(img, (int(uv[0]), int(uv[1])), RED, cv2.MARKER_CROSS, 6 * t, t)
    for uv in _host_to_image(ov.convnet_xy, calib):
        if _ok(uv):
            cv2.circle(img, (int(uv[0]), int(uv[1])), 3 * t, GREEN, -1)
    return img


def bev_pixels(xy_host: np.ndarray, height_px: int) -> np.ndarray:
    """K×2 host points (m) → K×2 float pixel positions (u right, v down) in a bird's-eye view
    of ``height_px`` rows covering :data:`BEV_X` × :data:`BEV_Y`."""
    s = height_px / (BEV_Y[1] - BEV_Y[0])
    xy = np.asarray(xy_host, float).reshape(-1, 2)
    return np.column_stack([(xy[:, 0] - BEV_X[0]) * s, (BEV_Y[1] - xy[:, 1]) * s])


def draw_bev(pts_velo: np.ndarray, calib: Calibration, ov: FrameOverlay, height_px: int) -> np.ndarray:
    """RGB bird's-eye view (``height_px`` rows, width from the 24 m by 56 m extent)."""
    s = height_px / (BEV_Y[1] - BEV_Y[0])
    w = int(round((BEV_X[1] - BEV_X[0]) * s))
    img = np.full((height_px, w, 3), BEV_BG, np.uint8)
    if len(pts_velo):
        host = calib.velo_to_host(np.asarray(pts_velo)[:, :3])
        uv = np.floor(bev_pixels(host[:, :2], height_px)).astype(int)
        inside = (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < height_px)
        z = np.clip(host[inside, 2], 0.0, 2.5) / 2.5  # 0 m (ground) .. 2.5 m
        grey = (200 - 150 * z).astype(np.uint8)
        img[uv[inside, 1], uv[inside, 0]] = grey[:, None]
    for e in (-1.6, 1.6):
        u = int(round((e - BEV_X[0]) * s))
        img[::6, u] = (150, 150, 150)
    host0 = bev_pixels(np.zeros((1, 2)), height_px)[0]
    cv2.drawMarker(img, (int(host0[0]), int(host0[1]) - 2), (0, 0, 255), cv2.MARKER_TRIANGLE_UP, 8, 2)
    for fp in np.asarray(ov.gt_footprints, float).reshape(-1, 4, 2):
        poly = np.round(bev_pixels(fp, height_px)).astype(np.int32)
        cv2.polylines(img, [poly], True, BLACK, 1)
    for p in bev_pixels(ov.gt_xy, height_px):
        if _ok(p):
            cv2.circle(img, (int(p[0]), int(p[1])), 3, BLACK, 1)
    for p in bev_pixels(ov.det_xy, height_px):
        if _ok(p):
            cv2.drawMarker(img, (int(p[0]), int(p[1])), RED, cv2.MARKER_CROSS, 7, 2)
    for p in bev_pixels(ov.convnet_xy, height_px):
        if _ok(p):
            cv2.circle(img, (int(p[0]), int(p[1])), 3, GREEN, -1)
    return img


def frame_panel(image: np.ndarray, pts_velo: np.ndarray, calib: Calibration, ov: FrameOverlay) -> np.ndarray:
    """The camera image with its overlays, and the bird's-eye view beside it (same height)."""
    left = draw_image(image, calib, ov)
    bev = draw_bev(pts_velo, calib, ov, left.shape[0])
    sep = np.full((left.shape[0], 4, 3), 255, np.uint8)
    return np.concatenate([left, sep, bev], axis=1)


def _present_xy(preds: pd.DataFrame | None, frame_id: str) -> np.ndarray:
    """K×2 positions of the present (``y < MAX_Y``, 50 m) rows of ``preds`` for ``frame_id``."""
    if preds is None:
        return np.zeros((0, 2))
    p = preds[(preds["frame_id"] == frame_id) & preds["present"].astype(bool) & (preds["y"] < MAX_Y)]
    return p[["x", "y"]].to_numpy(float)


def overlay_for_frame(split_dir: Path, frame_id: str, targets: pd.DataFrame | None = None,
                      convnet_preds: pd.DataFrame | None = None, detections_dir: Path | None = None,
                      classes: tuple[str, ...] = DEFAULT_CLASSES, min_score: float | None = None,
                      ground_plane: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, Calibration, FrameOverlay]:
    """Read one KITTI frame and the results about it: ``(image, pts_velo, calib, overlay)``.

    ``targets`` / ``convnet_preds``: frame_targets.csv / predictions.csv tables (frame ids as
    strings); ``detections_dir``: KITTI results files ``<frame>.txt`` (boxes projected onto the
    flat ground plane of the baseline, or ``ground_plane`` (a, b, c, d) in the rect frame).
    """
    from kitti_affordance.ranging.baselines.projection import flat_ground_plane, project_boxes_host

    frame = KittiFolder(Path(split_dir)).frame(frame_id)
    calib = frame.calib
    image = frame.image_2
    pts = frame.velodyne if frame.has_velodyne else np.zeros((0, 4), np.float32)
    objs: list[Object3D] = [o for o in frame.labels if o.type in classes] if frame.has_labels else []
    gt_boxes = np.array([o.bbox for o in objs], float).reshape(-1, 4)
    if objs:
        bottom = box_corners_rect(boxes_array(objs))[:, :4, :]
        foot = calib.rect_to_host(bottom.reshape(-1, 3)).reshape(-1, 4, 3)[:, :, :2]
    else:
        foot = np.zeros((0, 4, 2))
    gt_xy = _present_xy(targets, frame_id)
    det_boxes, det_xy = np.zeros((0, 4)), np.zeros((0, 2))
    if detections_dir is not None and (Path(detections_dir) / f"{frame_id}.txt").is_file():
        dets = [o for o in read_results(Path(detections_dir) / f"{frame_id}.txt")
                if o.type in classes and (min_score is None or (o.score or 0.0) >= min_score)]
        det_boxes = np.array([o.bbox for o in dets], float).reshape(-1, 4)
        plane = flat_ground_plane() if ground_plane is None else ground_plane
        det_xy = project_boxes_host(det_boxes, calib, plane).reshape(-1, 2)
    ov = FrameOverlay(gt_boxes, foot, gt_xy, _present_xy(convnet_preds, frame_id), det_boxes, det_xy)
    return image, pts, calib, ov


def frame_grid(panels: list[np.ndarray], columns: int = 1, width: int = 1100) -> np.ndarray:
    """Panels resized to ``width`` px and stacked ``columns`` per row (white gaps), RGB uint8."""
    if not panels:
        return np.full((10, width, 3), 255, np.uint8)
    rs = [cv2.resize(p, (width, max(1, round(p.shape[0] * width / p.shape[1]))), interpolation=cv2.INTER_AREA)
          for p in panels]
    h = max(r.shape[0] for r in rs)
    rs = [np.pad(r, ((0, h - r.shape[0]), (0, 0), (0, 0)), constant_values=255) for r in rs]
    while len(rs) % columns:
        rs.append(np.full_like(rs[0], 255))
    rows = []
    for k in range(0, len(rs), columns):
        row = []
        for r in rs[k:k + columns]:
            row += [r, np.full((h, 8, 3), 255, np.uint8)]
        rows += [np.concatenate(row[:-1], axis=1), np.full((8, columns * width + 8 * (columns - 1), 3), 255, np.uint8)]
    return np.concatenate(rows[:-1], axis=0)


def pick_frames(targets: pd.DataFrame, frames: list[str], n: int) -> list[str]:
    """Up to ``n`` of ``frames``, those with the most present cars first (then by id)."""
    t = targets[targets["frame_id"].isin(set(frames))]
    count = t.groupby("frame_id")["present"].sum().reindex(frames, fill_value=0)
    order = sorted(frames, key=lambda f: (-int(count[f]), f))
    return order[:n]


def results_grid(convnet, detector, n_frames: int = 4, columns: int = 1,
                 width: int = 1100) -> tuple[np.ndarray, list[str]]:
    """The Figure-14b grid for two :class:`~kitti_affordance.viz.results.MethodRun`\\ s (either
    may be None): frames of the ConvNet's (else the detector's) predictions, the KITTI split
    folder from the prepared set's ``meta.json`` beside its targets. Returns (RGB grid, frame ids)."""
    from kitti_affordance.core.errors import BadInput
    from kitti_affordance.eval.score import read_predictions, read_targets
    from kitti_affordance.viz.results import read_json

    base = convnet if convnet is not None and convnet.predictions is not None else detector
    if base is None or base.predictions is None or base.targets is None:
        raise BadInput(None, "no method with predictions.csv and targets to draw frames of")
    from kitti_affordance.ranging.samples import frame_roots

    meta = read_json(base.targets.parent / "meta.json")
    roots = frame_roots(meta)
    targets = read_targets(base.targets)
    conv = read_predictions(convnet.predictions) if convnet is not None and convnet.predictions else None
    det_dir = detector.folder / "detections" if detector is not None else None
    frames = sorted(set(read_predictions(base.predictions)["frame_id"]))
    chosen = pick_frames(targets, frames, n_frames)
    panels = []
    for fid in chosen:
        image, pts, calib, ov = overlay_for_frame(roots.get(fid, Path(meta["root"])), fid, targets, conv,
                                                  det_dir if det_dir is not None and det_dir.is_dir() else None)
        panels.append(frame_panel(image, pts, calib, ov))
    return frame_grid(panels, columns, width), chosen
