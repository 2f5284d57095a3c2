"""Velodyne scans: ``.bin`` files, points inside 3D boxes, and a per-frame ground plane.

A scan is N×4 float32 ``(x, y, z, reflectance)`` in the LiDAR frame (m), stored raw,
little-endian, 16 bytes a point.
"""

from __future__ import annotations

import functools
import inspect
import os
from pathlib import Path

import numpy as np
from numba import njit

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import open_input, write_bytes
from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.labels import Object3D, boxes_array

_POINT = np.dtype("<f4")


def read_velodyne(path: str | Path) -> np.ndarray:
    """Read ``velodyne/<frame>.bin`` → N×4 float32 (LiDAR frame, m), read straight into the array.

    A size that is not a multiple of 16 bytes, or non-finite coordinates, is :class:`BadInput`.
    """
    path = Path(path)
    with open_input(path, "velodyne file") as f:
        size = os.fstat(f.fileno()).st_size
        if size % 16:
            raise BadInput(path, f"size {size} bytes is not a multiple of 16 (truncated scan?)")
        pts = np.empty((size // 16, 4), dtype=_POINT)
        got = f.readinto(pts) if size else 0
    if got != size:
        raise BadInput(path, f"read {got} of {size} bytes (the file changed while read?)")
    # min and max propagate NaN and meet ±inf: two vectorised reductions instead of a mask
    if pts.size and not (np.isfinite(pts.min()) and np.isfinite(pts.max())) and not np.isfinite(pts[:, :3]).all():
        raise BadInput(path, "scan holds NaN or infinite coordinates")  # a NaN reflectance alone is kept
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
    return points_in_boxes(pts_rect, boxes_array([obj]))[:, 0]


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
def _velo_bounds(boxes, cs, t_velo_rect):
    """Axis-aligned bounds (lo, hi: 3 float32 each, LiDAR frame, m) of the corners of the B×7
    rect-frame boxes (``cs``: B×2 cos, sin of ry), widened by 1 mm; lo > hi when B = 0."""
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for b in range(boxes.shape[0]):
        h, w, l, x, y, z = boxes[b, 0], boxes[b, 1], boxes[b, 2], boxes[b, 3], boxes[b, 4], boxes[b, 5]
        c, s = cs[b, 0], cs[b, 1]
        for sx in (-0.5, 0.5):
            for sz in (-0.5, 0.5):
                for top in (0.0, 1.0):
                    dx, dz = sx * l, sz * w  # corner = R_y(ry)·(dx, −top·h, dz) + (x, y, z)
                    cx, cy, cz = c * dx + s * dz + x, y - top * h, -s * dx + c * dz + z
                    for r in range(3):
                        v = t_velo_rect[r, 0] * cx + t_velo_rect[r, 1] * cy + t_velo_rect[r, 2] * cz + t_velo_rect[r, 3]
                        lo[r], hi[r] = min(lo[r], v), max(hi[r], v)
    return (lo - 1e-3).astype(np.float32), (hi + 1e-3).astype(np.float32)


@njit(cache=True)
def _scan_pass(p, t_rect_velo, max_range, half_width, max_height, boxes, cs, lo, hi):
    """One pass over the scan ``p`` (N×≥3 float32, LiDAR frame).

    Returns ``(cand, counts)``: ``cand`` 3×K float64, the rect-frame coordinates of the ground
    candidates (0 < x < ``max_range``, |y| < ``half_width``, z < ``max_height``; float32
    comparisons, as numpy's on the float32 scan), in scan order, one row per axis; ``counts``
    (B int64) the points inside each of the B×7 rect-frame boxes ``(h, w, l, x, y, z, ry)``
    (``cs``: cos, sin of ry), tested as :func:`points_in_boxes` does, on the points inside
    the boxes' LiDAR-frame bounds ``lo``, ``hi`` only.
    """
    n, nb = p.shape[0], boxes.shape[0]
    cand = np.empty((3, n))
    counts = np.zeros(nb, np.int64)
    k = 0
    for i in range(n):
        px, py, pz = p[i, 0], p[i, 1], p[i, 2]
        ground = px > 0 and px < max_range and abs(py) < half_width and pz < max_height
        inside = lo[0] <= px <= hi[0] and lo[1] <= py <= hi[1] and lo[2] <= pz <= hi[2]
        if not (ground or inside):
            continue
        x, y, z = np.float64(px), np.float64(py), np.float64(pz)
        r0 = t_rect_velo[0, 0] * x + t_rect_velo[0, 1] * y + t_rect_velo[0, 2] * z + t_rect_velo[0, 3]
        r1 = t_rect_velo[1, 0] * x + t_rect_velo[1, 1] * y + t_rect_velo[1, 2] * z + t_rect_velo[1, 3]
        r2 = t_rect_velo[2, 0] * x + t_rect_velo[2, 1] * y + t_rect_velo[2, 2] * z + t_rect_velo[2, 3]
        if ground:
            cand[0, k], cand[1, k], cand[2, k] = r0, r1, r2
            k += 1
        if inside:
            for b in range(nb):
                dx, dy, dz = r0 - boxes[b, 3], r1 - boxes[b, 4], r2 - boxes[b, 5]
                ox = cs[b, 0] * dx - cs[b, 1] * dz
                oz = cs[b, 1] * dx + cs[b, 0] * dz
                if (abs(ox) <= boxes[b, 2] / 2 and abs(oz) <= boxes[b, 1] / 2
                        and dy <= 0.0 and dy >= -boxes[b, 0]):
                    counts[b] += 1
    return cand[:, :k], counts


def _scan(pts_velo: np.ndarray, calib: Calibration, boxes: np.ndarray,
          ground: tuple[float, float, float] | None) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_scan_pass` of the N×≥3 scan with the B×7 ``boxes`` and the ground limits
    ``(max_range, half_width, max_height)`` (m; None: no candidates)."""
    p = np.ascontiguousarray(pts_velo, dtype=np.float32)
    if p.ndim != 2 or p.shape[1] < 3:
        raise ValueError(f"pts_velo: expected an N×3 array, got shape {p.shape}")
    boxes = np.ascontiguousarray(boxes, dtype=np.float64).reshape(-1, 7)
    cs = np.ascontiguousarray(np.column_stack([np.cos(boxes[:, 6]), np.sin(boxes[:, 6])]))
    lo, hi = _velo_bounds(boxes, cs, np.array(calib.T_velo_rect))
    limits = (0.0, 0.0, 0.0) if ground is None else ground
    return _scan_pass(p, np.array(calib.T_rect_velo), *(np.float32(v) for v in limits), boxes, cs, lo, hi)


def _boxes_of(objects: list[Object3D]) -> tuple[list[int], np.ndarray]:
    """The indices of the objects that are not DontCare, and their B×7 boxes ``(h, w, l, x, y, z, ry)``."""
    keep = [i for i, o in enumerate(objects) if not o.is_dontcare]
    return keep, boxes_array([objects[i] for i in keep])


def count_points_in_boxes(pts_velo: np.ndarray, objects: list[Object3D], calib: Calibration) -> np.ndarray:
    """Number of LiDAR points inside each object's 3D box (one int per object; 0 for DontCare).

    One compiled pass over the scan (:func:`_scan_pass`) tests the points inside the
    axis-aligned bounds (LiDAR frame) of all the boxes' corners (a few thousand of ~120k)
    exactly, every box at once, in the rect frame as :func:`points_in_boxes` does.
    """
    return counts_and_ground_plane(pts_velo, objects, calib, plane=False)[0]


def counts_and_ground_plane(pts_velo: np.ndarray, objects: list[Object3D], calib: Calibration, *,
                            plane: bool = True, **plane_args: float
                            ) -> tuple[np.ndarray, np.ndarray, int]:
    """:func:`count_points_in_boxes` and :func:`fit_ground_plane` (``plane_args``: its keyword
    arguments) from one pass over the N×4 scan (LiDAR frame, m). Returns ``(counts per object,
    abcd (rect frame), inliers)``; without ``plane``, ``(counts, NaN×4, 0)``."""
    unknown = sorted(set(plane_args) - set(_PLANE_DEFAULTS))
    if unknown:
        raise TypeError(f"counts_and_ground_plane: unknown plane argument(s) {', '.join(unknown)}")
    args = {**_PLANE_DEFAULTS, **plane_args}
    keep, boxes = _boxes_of(objects)
    ground = (args["max_range_m"], args["half_width_m"], args["max_height_m"]) if plane else None
    cand, box_counts = _scan(pts_velo, calib, boxes, ground)
    counts = np.zeros(len(objects), dtype=np.int64)
    counts[keep] = box_counts
    if not plane:
        return counts, np.full(4, np.nan), 0
    abcd, inliers = _plane_of_candidates(cand, args)
    return counts, abcd, inliers


@njit(cache=True)
def _ransac_plane(x, y, z, triples, threshold):
    """RANSAC: of the planes through each row of ``triples`` (indices into the points ``(x, y,
    z)``, three float64 arrays, rect frame), the one (a, b, c, d; unit normal) with most points
    within ``threshold``, the first on ties; degenerate (collinear or repeated) triples are
    skipped; NaN×4 when all are. One array per axis, so that the count over the points is one
    vectorised loop."""
    best, plane = -1, np.full(4, np.nan)
    for it in range(triples.shape[0]):
        i, j, m = triples[it, 0], triples[it, 1], triples[it, 2]
        u0, u1, u2 = x[j] - x[i], y[j] - y[i], z[j] - z[i]
        v0, v1, v2 = x[m] - x[i], y[m] - y[i], z[m] - z[i]
        n0, n1, n2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
        norm = np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        if not norm > 1e-9:
            continue
        n0, n1, n2 = n0 / norm, n1 / norm, n2 / norm
        d = -(n0 * x[i] + n1 * y[i] + n2 * z[i])
        count = 0
        for q in range(x.shape[0]):
            count += abs(n0 * x[q] + n1 * y[q] + n2 * z[q] + d) < threshold
        if count > best:
            best = count
            plane[0], plane[1], plane[2], plane[3] = n0, n1, n2, d
    return plane


@njit(cache=True)
def _within(x, y, z, abcd, threshold):
    """Booleans: which of the points ``(x, y, z)`` (float64 arrays) lie within ``threshold`` of plane ``abcd``."""
    out = np.empty(x.shape[0], np.bool_)
    for i in range(x.shape[0]):
        out[i] = abs(abcd[0] * x[i] + abcd[1] * y[i] + abcd[2] * z[i] + abcd[3]) < threshold
    return out


@njit(cache=True)
def _scatter(x, y, z, inl):
    """(count, centroid, 3×3 scatter about it) of the points ``(x, y, z)`` where ``inl`` is true."""
    m = 0
    centre = np.zeros(3)
    for i in range(x.shape[0]):
        if inl[i]:
            m += 1
            centre[0] += x[i]
            centre[1] += y[i]
            centre[2] += z[i]
    centre /= max(m, 1)
    scatter = np.zeros((3, 3))
    for i in range(x.shape[0]):
        if inl[i]:
            d0, d1, d2 = x[i] - centre[0], y[i] - centre[1], z[i] - centre[2]
            scatter[0, 0] += d0 * d0
            scatter[0, 1] += d0 * d1
            scatter[0, 2] += d0 * d2
            scatter[1, 0] += d1 * d0
            scatter[1, 1] += d1 * d1
            scatter[1, 2] += d1 * d2
            scatter[2, 0] += d2 * d0
            scatter[2, 1] += d2 * d1
            scatter[2, 2] += d2 * d2
    return m, centre, scatter


@njit(cache=True)
def _refit_plane(x, y, z, abcd, threshold, rounds):
    """Least-squares refits of plane ``abcd`` to the points ``(x, y, z)`` (float64 arrays, rect
    frame) within ``threshold`` of it (the smallest principal axis of their scatter through their
    centroid: LAPACK's symmetric eigensolver, as ``np.linalg.eigh``), up to ``rounds`` times or
    until the inlier set stops changing; fewer than 3 inliers keep the plane as it is. Compiled
    as one loop (no per-round dispatch: 0.8 → 0.3 ms a frame)."""
    inl = _within(x, y, z, abcd, threshold)
    for _ in range(rounds):
        m, centre, scatter = _scatter(x, y, z, inl)
        if m < 3:
            break
        normal = np.linalg.eigh(scatter)[1][:, 0]  # smallest principal axis
        abcd = np.empty(4)
        abcd[:3] = normal
        abcd[3] = -(normal[0] * centre[0] + normal[1] * centre[1] + normal[2] * centre[2])
        new_inl = _within(x, y, z, abcd, threshold)
        if (new_inl == inl).all():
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
    args = dict(max_range_m=max_range_m, half_width_m=half_width_m, max_height_m=max_height_m,
                distance_threshold_m=distance_threshold_m, iterations=iterations, max_points=max_points,
                seed=seed)
    cand, _ = _scan(pts_velo, calib, np.empty((0, 7)), (max_range_m, half_width_m, max_height_m))
    return _plane_of_candidates(cand, args)


#: fit_ground_plane's keyword arguments and their defaults (its signature is the one source)
_PLANE_DEFAULTS = {name: p.default for name, p in inspect.signature(fit_ground_plane).parameters.items()
                   if p.kind is inspect.Parameter.KEYWORD_ONLY}


def _plane_of_candidates(cand: np.ndarray, args: dict) -> tuple[np.ndarray, int]:
    """:func:`fit_ground_plane`'s RANSAC and refits on its candidates ``cand`` (3×K, rect frame)."""
    if cand.shape[1] < 50:
        return np.full(4, np.nan), 0
    threshold = float(args["distance_threshold_m"])
    stride = max(1, int(np.ceil(cand.shape[1] / args["max_points"])))
    sub = tuple(np.ascontiguousarray(cand[r, ::stride]) for r in range(3))
    triples = _triples(int(args["seed"]), len(sub[0]), max(int(args["iterations"]), 1))
    abcd = _ransac_plane(*sub, triples, threshold)
    refit = tuple(np.ascontiguousarray(cand[r, :: max(1, stride // 4)]) for r in range(3))  # up to 4× the RANSAC points
    abcd = _refit_plane(*refit, abcd, threshold, 5)
    inliers = int(_within(*(np.ascontiguousarray(cand[r]) for r in range(3)), abcd, threshold).sum())
    if abcd[1] > 0:
        abcd = -abcd
    return abcd, inliers


def warm_up_kernels() -> None:
    """Compile (or load from numba's cache) this module's loops on a toy scan, e.g. once in a
    parent before it forks workers, so that they do not each compile them. numba compiles one
    specialisation per argument type, read-only arrays included, so the kernels are warmed with
    the types real calls pass (a writable scan, as :func:`read_velodyne` returns it; RANSAC's
    read-only triples of :func:`_triples`)."""
    boxes, cs, eye = np.zeros((1, 7)), np.zeros((1, 2)), np.eye(4)
    lo, hi = _velo_bounds(boxes, cs, eye)
    one = np.float32(1.0)
    _scan_pass(np.zeros((4, 4), np.float32), eye, one, one, one, boxes, cs, lo, hi)
    xyz = tuple(np.ones(3) for _ in range(3))
    plane = _ransac_plane(*xyz, _triples(0, 3, 1), 0.1)
    _refit_plane(*xyz, plane, 0.1, 1)
