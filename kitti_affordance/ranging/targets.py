"""Closest-car targets of SPEC §2, in the host frame (x right, y forward; m).

A vehicle's position is the midpoint of its 3D-box footprint edge nearest the host origin (the
centre of the face the host sees); zones split positions by ``x``; a zone's target is the
vehicle with the smallest ``y`` within a ``y`` range.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from kitti_affordance.core.zones import RANGES, X_REF, ZONES
from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.labels import Object3D, box_corners_rect, boxes_array

DEFAULT_CLASSES: tuple[str, ...] = ("Car", "Van")
ZONE_X_LIMIT = 12.0
CENTRAL_HALF_WIDTH = 1.6


def zone_of(x: np.ndarray | float) -> np.ndarray:
    """Zone index per host ``x`` (m): 0 left ``[-12, -1.6)``, 1 central ``[-1.6, 1.6]``,
    2 right ``(1.6, 12]``, −1 outside every zone."""
    x = np.asarray(x, dtype=np.float64)
    out = np.full(x.shape, -1, dtype=np.int64)
    out[(x >= -ZONE_X_LIMIT) & (x < -CENTRAL_HALF_WIDTH)] = 0
    out[(x >= -CENTRAL_HALF_WIDTH) & (x <= CENTRAL_HALF_WIDTH)] = 1
    out[(x > CENTRAL_HALF_WIDTH) & (x <= ZONE_X_LIMIT)] = 2
    return out


def reference_points_rect(objects: Sequence[Object3D], calib: Calibration) -> np.ndarray:
    """K×3 rectified-frame points (m) of ``objects``: the footprint-edge midpoint nearest the
    host origin (the point whose host ``(x, y)`` is the vehicle's position)."""
    if not objects:
        return np.zeros((0, 3))
    ground = box_corners_rect(boxes_array(objects))[:, :4, :]  # K×4×3 bottom corners, rect frame
    mids = (ground + np.roll(ground, -1, axis=1)) / 2.0  # K×4×3 edge midpoints (rect)
    host = calib.rect_to_host(mids.reshape(-1, 3)).reshape(-1, 4, 3)[:, :, :2]
    nearest = np.argmin(np.linalg.norm(host, axis=2), axis=1)
    return mids[np.arange(len(objects)), nearest]


def vehicle_positions_host(objects: Sequence[Object3D], calib: Calibration) -> np.ndarray:
    """K×2 host-frame positions ``(x, y)`` (m) of ``objects``: the footprint-edge midpoint
    nearest the host origin."""
    return calib.rect_to_host(reference_points_rect(objects, calib))[:, :2]


def sample_positions(ref_rect: np.ndarray, calib: Calibration, camera: int = 2,
                     mirror_axis_u: float | None = None) -> np.ndarray:
    """K×2 host-frame targets ``(x, y)`` (m) of the points ``ref_rect`` (rect frame, K×3) as a
    sample shows them: the point seen through camera 2's calibration at the pixel column where
    the sample's image shows it, at the same depth.

    The sample is camera ``camera``'s image (``P<camera>``), left–right flipped about pixel
    column ``mirror_axis_u`` when given (``u → 2·axis − u``). Camera 2 unflipped: the host
    position itself. ``image_3`` moves a point by camera 3's baseline (≈ 0.53 m left on
    KITTI); the flip of a 1242-wide image about its centre (620.5) rather than the principal
    point (cx ≈ 609.6) adds ≈ (1241 − 2·cx)/fx · depth ≈ 0.03·y. Because every sample's target
    is in camera 2's geometry, a net's estimate on a camera-2 image is a host-frame position
    through that frame's calibration (``rect_to_host``), with nothing left to undo."""
    return positions_in_views(ref_rect, calib, camera, [mirror_axis_u])[0]


def positions_in_views(ref_rect: np.ndarray, calib: Calibration, camera: int,
                       mirror_axes_u: Sequence[float | None]) -> np.ndarray:
    """:func:`sample_positions` of the K×3 rect points for camera ``camera`` and several flips
    at once (``None``: unflipped) → A×K×2 host ``(x, y)`` (m), one row per axis.

    Per point: ``u = P_c[0]·h / P_c[2]·h`` (``h = [x, y, z, 1]``), flipped ``u' = 2·axis − u``;
    camera 2's ``x`` at that column and the same ``(y, z)`` solves
    ``P_2[0]·[x, y, z, 1] = u'·P_2[2]·[x, y, z, 1]``."""
    ref = np.asarray(ref_rect, dtype=np.float64).reshape(-1, 3)
    n_views = len(mirror_axes_u)
    x = np.broadcast_to(ref[:, 0], (n_views, len(ref))).copy()  # A×K rect x of camera 2
    solve = [i for i, a in enumerate(mirror_axes_u) if a is not None or camera != 2]
    if solve and len(ref):
        pc, p2 = calib.P(camera), calib.P(2)
        h = np.c_[ref, np.ones(len(ref))]
        rest = h[:, 1:]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = (h @ pc[0]) / (h @ pc[2])
            axes = np.array([np.nan if mirror_axes_u[i] is None else mirror_axes_u[i] for i in solve])[:, None]
            u = np.where(np.isnan(axes), u[None, :], 2.0 * axes - u[None, :])
            xs = (u * (rest @ p2[2, 1:]) - rest @ p2[0, 1:]) / (p2[0, 0] - u * p2[2, 0])
        x[solve] = np.where(np.isfinite(xs), xs, ref[None, :, 0])  # a point at the camera plane: as it is
    pts = np.concatenate([x.reshape(-1, 1), np.tile(ref[:, 1:], (n_views, 1))], axis=1)
    return calib.rect_to_host(pts)[:, :2].reshape(n_views, len(ref), 2)


def zone_targets(xy_host: np.ndarray, ranges: Sequence[tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    """Targets of S samples at once: ``xy_host`` S×K×2 (the vehicles' positions as each sample
    shows them), ``ranges`` one ``(lo, hi)`` per sample → ``(S×6 float32 x_l, y_l, x_c, y_c,
    x_r, y_r; S×3 uint8 presence)``: per zone the smallest-``y`` vehicle with
    ``lo ≤ y ≤ hi`` (the first of equals), absent → ``x = X_REF``, ``y = hi``."""
    vals = np.zeros((len(ranges), 6), dtype=np.float32)
    present = np.zeros((len(ranges), 3), dtype=np.uint8)
    if not len(ranges):
        return vals, present
    xy = np.asarray(xy_host, dtype=np.float64).reshape(len(ranges), -1, 2)
    if xy.shape[1] == 0:  # no vehicle: one that is in no zone
        xy = np.full((len(ranges), 1, 2), np.nan)
    lo, hi = (np.array(v, dtype=np.float64)[:, None] for v in zip(*ranges))
    x, y = xy[..., 0], xy[..., 1]
    inside = (y >= lo) & (y <= hi)
    zones = zone_of(x)
    rows = np.arange(len(ranges))
    for zi, name in enumerate(ZONES):
        member = inside & (zones == zi)
        has = member.any(axis=1)
        j = np.argmin(np.where(member, y, np.inf), axis=1)
        vals[:, 2 * zi] = np.where(has, x[rows, j], X_REF[name])
        vals[:, 2 * zi + 1] = np.where(has, y[rows, j], hi[:, 0])
        present[:, zi] = has
    return vals, present


@dataclass(frozen=True)
class ZoneTarget:
    """The closest vehicle of one zone (``index`` into the frame's object list)."""

    zone: str
    index: int
    x: float
    y: float


def closest_per_zone(xy_host: np.ndarray, y_range: tuple[float, float]) -> dict[str, int | None]:
    """For K×2 positions, the index of the smallest-``y`` position per zone with
    ``y_range[0] ≤ y ≤ y_range[1]`` (``None`` when the zone is absent)."""
    xy = np.asarray(xy_host, dtype=np.float64).reshape(-1, 2)
    zones = zone_of(xy[:, 0])
    inside = (xy[:, 1] >= y_range[0]) & (xy[:, 1] <= y_range[1])
    out: dict[str, int | None] = {}
    for zi, name in enumerate(ZONES):
        cand = np.flatnonzero(inside & (zones == zi))
        out[name] = None if cand.size == 0 else int(cand[np.argmin(xy[cand, 1])])
    return out


def vehicle_mask(objects: Sequence[Object3D], classes: Sequence[str] = DEFAULT_CLASSES) -> np.ndarray:
    """Which objects count as vehicles (``DontCare`` never does)."""
    return np.array([o.type in classes and not o.is_dontcare for o in objects], dtype=bool)


def range_targets(xy_host: np.ndarray, range_name: str) -> tuple[np.ndarray, np.ndarray]:
    """A net's targets for one range: ``(6 floats x_l, y_l, x_c, y_c, x_r, y_r; 3 presence flags)``.

    ``xy_host`` holds the vehicles' positions only. Absent → ``y = range max``, ``x = X_REF``.
    """
    vals, present = zone_targets(np.asarray(xy_host, dtype=np.float64).reshape(1, -1, 2), [RANGES[range_name]])
    return vals[0], present[0]
