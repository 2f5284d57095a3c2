"""Velodyne scans: ``.bin`` files, points inside 3D boxes, and a per-frame ground plane.

A scan is N×4 float32 ``(x, y, z, reflectance)`` in the LiDAR frame (m), stored raw,
little-endian, 16 bytes a point.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kitti_affordance.errors import BadInput
from kitti_affordance.fileio import write_bytes
from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.labels import Object3D

_POINT = np.dtype("<f4")


def read_velodyne(path: str | Path) -> np.ndarray:
    """Read ``velodyne/<frame>.bin`` → N×4 float32 (LiDAR frame, m).

    A size that is not a multiple of 16 bytes, or non-finite coordinates, is :class:`BadInput`.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise BadInput(path, "velodyne file not found") from None
    except IsADirectoryError:
        raise BadInput(path, "expected a .bin file, found a folder") from None
    if len(raw) % 16:
        raise BadInput(path, f"size {len(raw)} bytes is not a multiple of 16 (truncated scan?)")
    pts = np.frombuffer(raw, dtype=_POINT).reshape(-1, 4)
    if not np.isfinite(pts[:, :3]).all():
        raise BadInput(path, "scan holds NaN or infinite coordinates")
    return pts


def write_velodyne(path: str | Path, pts: np.ndarray) -> None:
    """Write N×4 points (x, y, z, reflectance; LiDAR frame, m) as a KITTI ``.bin``, atomically."""
    pts = np.ascontiguousarray(np.asarray(pts, dtype=_POINT).reshape(-1, 4))
    write_bytes(path, pts.tobytes())


def points_in_box_mask(pts_rect: np.ndarray, obj: Object3D) -> np.ndarray:
    """Boolean mask of the N×3 rect-frame points (m) inside ``obj``'s 3D box.

    The box spans ±l/2 along its heading, ±w/2 across it, and from its bottom (label ``y``)
    up ``h`` (camera y points down, so ``y - h ≤ y_pt ≤ y``).
    """
    rel = np.asarray(pts_rect, dtype=np.float64)[:, :3] - obj.location
    c, s = np.cos(obj.ry), np.sin(obj.ry)
    # inverse of R_y(ry): object-frame x = c·dx − s·dz, z = s·dx + c·dz
    ox = c * rel[:, 0] - s * rel[:, 2]
    oz = s * rel[:, 0] + c * rel[:, 2]
    return ((np.abs(ox) <= obj.l / 2) & (np.abs(oz) <= obj.w / 2)
            & (rel[:, 1] <= 0.0) & (rel[:, 1] >= -obj.h))


def count_points_in_boxes(pts_velo: np.ndarray, objects: list[Object3D], calib: Calibration) -> np.ndarray:
    """Number of LiDAR points inside each object's 3D box (one int per object; 0 for DontCare)."""
    if not objects:
        return np.zeros(0, dtype=np.int64)
    pts_rect = calib.velo_to_rect(pts_velo[:, :3])
    counts = np.zeros(len(objects), dtype=np.int64)
    for i, obj in enumerate(objects):  # one vectorised test per box, not per point
        if obj.is_dontcare:
            continue
        near = np.abs(pts_rect[:, 2] - obj.z) <= max(obj.l, obj.w)  # cheap prefilter on depth
        counts[i] = int(points_in_box_mask(pts_rect[near], obj).sum())
    return counts


def fit_ground_plane(pts_velo: np.ndarray, calib: Calibration, *, max_range_m: float = 40.0,
                     half_width_m: float = 15.0, max_height_m: float = -1.0,
                     distance_threshold_m: float = 0.15, iterations: int = 500,
                     seed: int = 0) -> tuple[np.ndarray, int]:
    """Fit the ground plane of one scan with open3d's RANSAC (``segment_plane``).

    Uses points ahead of the car (0 < x_velo < ``max_range_m``, |y_velo| < ``half_width_m``)
    below the sensor (z_velo < ``max_height_m``). Returns ``(abcd, inliers)``: the plane
    ``a·x + b·y + c·z + d = 0`` in the **rectified camera frame** with unit normal pointing up
    (b < 0, camera y is down), and the inlier count. Too few points → ``(NaN×4, 0)``.
    """
    import open3d as o3d

    p = np.asarray(pts_velo, dtype=np.float64)[:, :3]
    keep = (p[:, 0] > 0) & (p[:, 0] < max_range_m) & (np.abs(p[:, 1]) < half_width_m) & (p[:, 2] < max_height_m)
    sel = p[keep]
    if len(sel) < 50:
        return np.full(4, np.nan), 0
    pts_rect = calib.velo_to_rect(sel)
    o3d.utility.random.seed(seed)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts_rect))
    plane, inliers = cloud.segment_plane(distance_threshold=distance_threshold_m, ransac_n=3,
                                         num_iterations=iterations)
    abcd = np.asarray(plane, dtype=np.float64)
    abcd /= np.linalg.norm(abcd[:3])
    if abcd[1] > 0:
        abcd = -abcd
    return abcd, len(inliers)
