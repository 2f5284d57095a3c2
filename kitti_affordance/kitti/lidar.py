"""Velodyne scans: ``.bin`` files, points inside 3D boxes, and a per-frame ground plane.

A scan is N×4 float32 ``(x, y, z, reflectance)`` in the LiDAR frame (m), stored raw,
little-endian, 16 bytes a point.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import numpy as np
from numba import njit

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import read_input_bytes, write_bytes
from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.labels import Object3D, box_corners_rect

_POINT = np.dtype("<f4")


def read_velodyne(path: str | Path) -> np.ndarray:
    """Read ``velodyne/<frame>.bin`` → N×4 float32 (LiDAR frame, m).

    A size that is not a multiple of 16 bytes, or non-finite coordinates, is :class:`BadInput`.
    """
    path = Path(path)
    raw = read_input_bytes(path, "velodyne file")
    if len(raw) % 16:
        raise BadInput(path, f"size {len(raw)} bytes is not a multiple of 16 (truncated scan?)")
    pts = np.frombuffer(raw, dtype=_POINT).reshape(-1, 4)
    finite = np.isfinite(pts)  # the whole buffer at once (a strided x, y, z view is ~10× slower)
    if not finite.all() and not finite[:, :3].all():  # a NaN reflectance alone is kept
        raise BadInput(path, "scan holds NaN or infinite coordinates")
    return pts


def read_velodyne_if_any(path: str | Path) -> tuple[np.ndarray | None, str | None]:
    """The frame's scan, if it has a usable one: ``(N×4 points, None)``; ``(None, None)`` when
    there is no velodyne file at all (a set without LiDAR); ``(None, problem)`` when the file is
    empty (0 bytes) or cannot be read (no permission, an I/O error, a symbolic-link loop).
    A corrupt scan (truncated, NaN coordinates) is still :class:`BadInput`."""
    path = Path(path)
    if not os.path.lexists(path):
        return None, None
    try:
        pts = read_velodyne(path)
    except BadInput as err:
        if "cannot read" in err.problem or "not found" in err.problem or "found a folder" in err.problem:
            return None, err.problem
        raise
    if len(pts) == 0:
        return None, "velodyne file is empty (0 bytes)"
    return pts, None


def calibration_ground_plane(calib: Calibration) -> np.ndarray:
    """The ground plane the calibration implies (host ``z = 0``: ``lidar_height`` below the LiDAR),
    as ``abcd`` in the rectified camera frame with unit normal pointing up (b < 0)."""
    abcd = np.asarray(calib.T_host_rect[2], dtype=np.float64).copy()  # z_host of a rect point
    abcd /= np.linalg.norm(abcd[:3])
    return -abcd if abcd[1] > 0 else abcd


def write_velodyne(path: str | Path, pts: np.ndarray) -> None:
    """Write N×4 points (x, y, z, reflectance; LiDAR frame, m) as a KITTI ``.bin``, atomically."""
    pts = np.ascontiguousarray(np.asarray(pts, dtype=_POINT).reshape(-1, 4))
    write_bytes(path, pts.tobytes())


def points_in_box_mask(pts_rect: np.ndarray, obj: Object3D) -> np.ndarray:
    """Boolean mask of the N×3 rect-frame points (m) inside ``obj``'s 3D box (see
    :func:`points_in_boxes`)."""
    return points_in_boxes(pts_rect, np.array([[obj.h, obj.w, obj.l, obj.x, obj.y, obj.z, obj.ry]]))[:, 0]


def points_in_boxes(pts_rect: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """N×B booleans: which of the N×3 rect-frame points (m) lie inside each of the B×7 boxes
    ``(h, w, l, x, y, z, ry)`` (bottom centre, rect frame).

    A box spans ±l/2 along its heading, ±w/2 across it, and from its bottom (label ``y``)
    up ``h`` (camera y points down, so ``y - h ≤ y_pt ≤ y``)::

        object frame (top view, camera y into the page):   ox = c·dx − s·dz,  oz = s·dx + c·dz
        (dx, dz) = point − box centre, c = cos ry, s = sin ry  (the inverse of R_y(ry))
    """
    pts = np.asarray(pts_rect, dtype=np.float64).reshape(-1, 3)
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    rel = pts[:, None, :] - b[None, :, 3:6]  # N×B×3
    c, s = np.cos(b[:, 6]), np.sin(b[:, 6])
    ox = c * rel[:, :, 0] - s * rel[:, :, 2]
    oz = s * rel[:, :, 0] + c * rel[:, :, 2]
    return ((np.abs(ox) <= b[:, 2] / 2) & (np.abs(oz) <= b[:, 1] / 2)
            & (rel[:, :, 1] <= 0.0) & (rel[:, :, 1] >= -b[:, 0]))


@njit(cache=True)
def _inside_bounds(p, lo, hi):
    """Indices of the points (N×≥3 float32) with ``lo ≤ (x, y, z) ≤ hi`` (float32 bounds)."""
    out = np.empty(p.shape[0], np.int64)
    n = 0
    for i in range(p.shape[0]):
        if (lo[0] <= p[i, 0] <= hi[0]) and (lo[1] <= p[i, 1] <= hi[1]) and (lo[2] <= p[i, 2] <= hi[2]):
            out[n] = i
            n += 1
    return out[:n]


def count_points_in_boxes(pts_velo: np.ndarray, objects: list[Object3D], calib: Calibration) -> np.ndarray:
    """Number of LiDAR points inside each object's 3D box (one int per object; 0 for DontCare).

    One compiled pass over the scan keeps the points inside the axis-aligned bounds (LiDAR
    frame) of all the boxes' corners (a few thousand of ~120k); the exact test
    (:func:`points_in_boxes`) runs on those only, every box at once.
    """
    counts = np.zeros(len(objects), dtype=np.int64)
    keep = [i for i, o in enumerate(objects) if not o.is_dontcare]
    if not keep:
        return counts
    boxes = np.array([[o.h, o.w, o.l, o.x, o.y, o.z, o.ry] for o in (objects[i] for i in keep)])
    corners_velo = calib.rect_to_velo(box_corners_rect(boxes).reshape(-1, 3)).reshape(-1, 8, 3)
    p = np.ascontiguousarray(pts_velo, dtype=np.float32)
    q = p[_inside_bounds(p, corners_velo.min(axis=(0, 1)).astype(np.float32),
                         corners_velo.max(axis=(0, 1)).astype(np.float32)), :3]
    counts[keep] = points_in_boxes(calib.velo_to_rect(q), boxes).sum(axis=0)
    return counts


@njit(cache=True)
def _ground_candidates_rect(p, t_rect_velo, max_range, half_width, max_height):
    """Rect-frame coordinates (K×3 float64, m) of the scan points ``p`` (N×≥3 float32, LiDAR
    frame) with 0 < x < ``max_range``, |y| < ``half_width``, z < ``max_height`` (float32
    comparisons, as numpy's on the float32 scan), in scan order: one pass to count, one to map."""
    n = 0
    for i in range(p.shape[0]):
        if p[i, 0] > 0 and p[i, 0] < max_range and abs(p[i, 1]) < half_width and p[i, 2] < max_height:
            n += 1
    out = np.empty((n, 3))
    k = 0
    for i in range(p.shape[0]):
        if p[i, 0] > 0 and p[i, 0] < max_range and abs(p[i, 1]) < half_width and p[i, 2] < max_height:
            x, y, z = np.float64(p[i, 0]), np.float64(p[i, 1]), np.float64(p[i, 2])
            for r in range(3):
                out[k, r] = t_rect_velo[r, 0] * x + t_rect_velo[r, 1] * y + t_rect_velo[r, 2] * z + t_rect_velo[r, 3]
            k += 1
    return out


@njit(cache=True)
def _ransac_plane(pts, triples, threshold):
    """RANSAC: of the planes through each row of ``triples`` (indices into the N×3 ``pts``), the
    one (a, b, c, d; unit normal) with most points within ``threshold``, the first on ties;
    degenerate (collinear or repeated) triples are skipped; NaN×4 when all are."""
    best, plane = -1, np.full(4, np.nan)
    for it in range(triples.shape[0]):
        a, b, c = pts[triples[it, 0]], pts[triples[it, 1]], pts[triples[it, 2]]
        u0, u1, u2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
        v0, v1, v2 = c[0] - a[0], c[1] - a[1], c[2] - a[2]
        n0, n1, n2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
        norm = np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        if not norm > 1e-9:
            continue
        n0, n1, n2 = n0 / norm, n1 / norm, n2 / norm
        d = -(n0 * a[0] + n1 * a[1] + n2 * a[2])
        count = 0
        for i in range(pts.shape[0]):
            if abs(n0 * pts[i, 0] + n1 * pts[i, 1] + n2 * pts[i, 2] + d) < threshold:
                count += 1
        if count > best:
            best = count
            plane[0], plane[1], plane[2], plane[3] = n0, n1, n2, d
    return plane


@njit(cache=True)
def _within(pts, abcd, threshold):
    """Booleans: which of the N×3 points lie within ``threshold`` of plane ``abcd``."""
    out = np.empty(pts.shape[0], np.bool_)
    for i in range(pts.shape[0]):
        out[i] = abs(abcd[0] * pts[i, 0] + abcd[1] * pts[i, 1] + abcd[2] * pts[i, 2] + abcd[3]) < threshold
    return out


@njit(cache=True)
def _scatter(pts, inl):
    """(count, centroid, 3×3 scatter about it) of the N×3 points where ``inl`` is true."""
    m = 0
    centre = np.zeros(3)
    for i in range(pts.shape[0]):
        if inl[i]:
            m += 1
            for j in range(3):
                centre[j] += pts[i, j]
    centre /= max(m, 1)
    scatter = np.zeros((3, 3))
    for i in range(pts.shape[0]):
        if inl[i]:
            for j in range(3):
                for k in range(3):
                    scatter[j, k] += (pts[i, j] - centre[j]) * (pts[i, k] - centre[k])
    return m, centre, scatter


def _refit_plane(pts: np.ndarray, abcd: np.ndarray, threshold: float, rounds: int) -> np.ndarray:
    """Least-squares refits of plane ``abcd`` to the N×3 points within ``threshold`` of it (the
    smallest principal axis of their scatter through their centroid), up to ``rounds`` times or
    until the inlier set stops changing; fewer than 3 inliers keep the plane as it is."""
    inl = _within(pts, abcd, threshold)
    for _ in range(rounds):
        m, centre, scatter = _scatter(pts, inl)
        if m < 3:
            break
        normal = np.linalg.eigh(scatter)[1][:, 0]  # smallest principal axis
        abcd = np.append(normal, -normal @ centre)
        new_inl = _within(pts, abcd, threshold)
        if np.array_equal(new_inl, inl):
            break
        inl = new_inl
    return abcd


@functools.lru_cache(maxsize=4096)
def _triples(seed: int, n: int, iterations: int) -> np.ndarray:
    """RANSAC's point triples: ``iterations``×3 indices below ``n`` from ``default_rng(seed)``
    (kept per ``(seed, n, iterations)``: creating the generator costs more than the draw)."""
    out = np.random.default_rng(seed).integers(0, n, size=(iterations, 3))
    out.setflags(write=False)
    return out


def fit_ground_plane(pts_velo: np.ndarray, calib: Calibration, *, max_range_m: float = 40.0,
                     half_width_m: float = 15.0, max_height_m: float = -1.0,
                     distance_threshold_m: float = 0.15, iterations: int = 100,
                     max_points: int = 2000, seed: int = 0) -> tuple[np.ndarray, int]:
    """Fit the ground plane of one scan: RANSAC, then least-squares refits.

    Uses points ahead of the car (0 < x_velo < ``max_range_m``, |y_velo| < ``half_width_m``)
    below the sensor (z_velo < ``max_height_m``). RANSAC (:func:`_ransac_plane`) scores
    ``iterations`` planes through point triples drawn from ``default_rng(seed)`` on at most
    ``max_points`` of them (an even stride), so reruns agree; the plane is then refit by least
    squares (:func:`_refit_plane`) to every point (of up to 4× as many) within
    ``distance_threshold_m``, repeated until the inlier set is stable: the result depends on
    the RANSAC plane only through that set. The loops over points are compiled (numba).
    Returns ``(abcd, inliers)``: the plane ``a·x + b·y + c·z + d = 0`` in the **rectified
    camera frame** with unit normal pointing up (b < 0, camera y is down), and the inlier
    count over all the points used. Too few points → ``(NaN×4, 0)``.
    """
    p = np.ascontiguousarray(pts_velo, dtype=np.float32)
    pts_rect = _ground_candidates_rect(p, np.array(calib.T_rect_velo, dtype=np.float64),  # writable copy
                                       np.float32(max_range_m), np.float32(half_width_m),
                                       np.float32(max_height_m))
    if len(pts_rect) < 50:
        return np.full(4, np.nan), 0
    stride = max(1, int(np.ceil(len(pts_rect) / max_points)))
    sub = np.ascontiguousarray(pts_rect[::stride])
    triples = _triples(seed, len(sub), max(int(iterations), 1))
    abcd = _ransac_plane(sub, triples, float(distance_threshold_m))
    refit_pts = np.ascontiguousarray(pts_rect[:: max(1, stride // 4)])  # up to 4× the RANSAC points
    abcd = _refit_plane(refit_pts, abcd, float(distance_threshold_m), 5)
    inliers = int(_within(pts_rect, abcd, float(distance_threshold_m)).sum())
    if abcd[1] > 0:
        abcd = -abcd
    return abcd, inliers


def warm_up_kernels() -> None:
    """Compile (or load from numba's cache) this module's loops on a toy scan, e.g. once in a
    parent before it forks workers, so that they do not each compile them. numba compiles one
    specialisation per argument type, read-only arrays included, so the toy scan is warmed both
    writable and read-only (as :func:`read_velodyne` returns it) and RANSAC with the read-only
    triples of :func:`_triples`."""
    writable = np.zeros((4, 4), np.float32)
    for pts in (writable, np.frombuffer(writable.tobytes(), np.float32).reshape(4, 4)):
        rect = _ground_candidates_rect(pts, np.eye(4), np.float32(1.0), np.float32(1.0), np.float32(1.0))
        _inside_bounds(pts, np.zeros(3, np.float32), np.ones(3, np.float32))
    plane = _ransac_plane(np.eye(3), _triples(0, 3, 1), 0.1)
    _scatter(np.eye(3), np.ones(3, np.bool_))
    _within(rect, plane, 0.1)
