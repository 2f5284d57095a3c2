"""KITTI object labels (ground truth, 15 fields) and results (detections, 16 fields with score).

A line is ``type truncated occluded alpha x1 y1 x2 y2 h w l x y z ry [score]``: the 2D box in
image_2 pixels, dimensions in metres, ``(x, y, z)`` the bottom centre of the 3D box in the
rectified camera frame (m), ``ry`` the rotation about camera y (rad). ``DontCare`` lines are
ignore regions: they are read and kept but never count as vehicles.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import read_input_bytes, write_text

if TYPE_CHECKING:
    from kitti_affordance.kitti.calib import Calibration

KNOWN_TYPES = ("Car", "Van", "Truck", "Pedestrian", "Person_sitting", "Cyclist", "Tram", "Misc", "DontCare")


@dataclass(frozen=True)
class Object3D:
    """One label or detection line. Box ``bbox = (x1, y1, x2, y2)`` in image_2 pixels."""

    type: str
    truncated: float
    occluded: int
    alpha: float
    bbox: tuple[float, float, float, float]
    h: float
    w: float
    l: float
    x: float
    y: float
    z: float
    ry: float
    score: float | None = None

    @property
    def is_dontcare(self) -> bool:
        return self.type == "DontCare"

    @property
    def location(self) -> np.ndarray:
        """Bottom centre of the 3D box, rectified camera frame (m)."""
        return np.array([self.x, self.y, self.z], dtype=np.float64)

    def corners_rect(self) -> np.ndarray:
        """8×3 corners of the 3D box in the rectified camera frame (m).

        Rows 0–3 are the bottom (ground) face, 4–7 the top face, both in the order
        (+l/2,+w/2), (+l/2,−w/2), (−l/2,−w/2), (−l/2,+w/2) in the object frame (x along l).
        """
        return box_corners_rect(boxes_array([self]))[0]

    def to_line(self) -> str:
        """The KITTI text line (results format when ``score`` is set)."""
        x1, y1, x2, y2 = self.bbox
        parts = [self.type, f"{self.truncated:.2f}", f"{int(self.occluded)}", f"{self.alpha:.2f}",
                 f"{x1:.2f}", f"{y1:.2f}", f"{x2:.2f}", f"{y2:.2f}",
                 f"{self.h:.2f}", f"{self.w:.2f}", f"{self.l:.2f}",
                 f"{self.x:.2f}", f"{self.y:.2f}", f"{self.z:.2f}", f"{self.ry:.2f}"]
        if self.score is not None:
            parts.append(f"{self.score:.4f}")
        return " ".join(parts)


def boxes_array(objects: list[Object3D]) -> np.ndarray:
    """M×7 float64 boxes ``(h, w, l, x, y, z, ry)`` of ``objects`` (rect frame, bottom centre; m, rad)."""
    return np.array([[o.h, o.w, o.l, o.x, o.y, o.z, o.ry] for o in objects], dtype=np.float64).reshape(-1, 7)


def box_corners_rect(boxes: np.ndarray) -> np.ndarray:
    """M×7 boxes ``(h, w, l, x, y, z, ry)`` (rect frame, bottom centre) → M×8×3 corners (m).

    Vectorised form of :meth:`Object3D.corners_rect`: corner = R_y(ry) · (dx, dy, dz) + (x, y, z)
    with dx ∈ ±l/2, dz ∈ ±w/2, dy ∈ {0 (bottom), −h (top)} (camera y points down).
    """
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    h, w, l, x, y, z, ry = boxes.T
    sx = np.array([1, 1, -1, -1, 1, 1, -1, -1], dtype=np.float64)
    sz = np.array([1, -1, -1, 1, 1, -1, -1, 1], dtype=np.float64)
    top = np.array([0, 0, 0, 0, 1, 1, 1, 1], dtype=np.float64)
    dx = sx[None, :] * (l[:, None] / 2)
    dz = sz[None, :] * (w[:, None] / 2)
    dy = -top[None, :] * h[:, None]
    c, s = np.cos(ry)[:, None], np.sin(ry)[:, None]
    # R_y(ry) = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    cx = c * dx + s * dz + x[:, None]
    cy = dy + y[:, None]
    cz = -s * dx + c * dz + z[:, None]
    return np.stack([cx, cy, cz], axis=-1)


def parse_label_line(line: str, path: str | Path | None = None, lineno: int | None = None,
                     results: bool | None = None) -> Object3D:
    """Parse one line; ``results=True`` needs 16 fields, ``False`` 15, ``None`` either."""
    fields = line.split()
    allowed = {True: (16,), False: (15,), None: (15, 16)}[results]
    if len(fields) not in allowed:
        want = " or ".join(map(str, allowed))
        raise BadInput(path, f"expected {want} fields, got {len(fields)}", lineno)
    try:
        nums = [float(v) for v in fields[1:]]
    except ValueError:
        bad = next(v for v in fields[1:] if not _is_float(v))
        raise BadInput(path, f"field {bad[:20]!r} is not a number", lineno) from None
    if not all(math.isfinite(v) for v in nums):
        raise BadInput(path, "fields must be finite numbers (found nan or inf)", lineno)
    typ = fields[0]
    if not typ.isprintable() or not typ:
        raise BadInput(path, "object type is not printable text", lineno)
    trunc, occ, alpha, x1, y1, x2, y2, h, w, l, x, y, z, ry = nums[:14]
    if typ != "DontCare":
        if x2 < x1 or y2 < y1:
            raise BadInput(path, f"2D box has x2 < x1 or y2 < y1 ({x1}, {y1}, {x2}, {y2})", lineno)
        if min(h, w, l) < 0 and not (h == w == l == -1):  # -1 -1 -1: a 2D-only result, as KITTI writes
            raise BadInput(path, f"negative dimensions h={h} w={w} l={l}", lineno)
    score = nums[14] if len(nums) == 15 else None
    return Object3D(typ, trunc, int(round(occ)), alpha, (x1, y1, x2, y2), h, w, l, x, y, z, ry, score)


def _is_float(v: str) -> bool:
    try:
        float(v)
    except ValueError:
        return False
    return True


def read_labels(path: str | Path, results: bool | None = None) -> list[Object3D]:
    """Read a ``label_2/<frame>.txt`` (or results) file; blank lines are skipped.

    Any bad line is :class:`BadInput` naming the file and line, so the frame can be skipped.
    """
    path = Path(path)
    raw = read_input_bytes(path, "label file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise BadInput(path, "not a UTF-8 text label file") from None
    objects = []
    for lineno, line in enumerate(re.split(r"\r\n|\r|\n", text), start=1):
        if line.strip():
            objects.append(parse_label_line(line, path, lineno, results))
    return objects


def read_results(path: str | Path) -> list[Object3D]:
    """Read a KITTI results file (16 fields, last is the score)."""
    return read_labels(path, results=True)


def write_labels(path: str | Path, objects: list[Object3D]) -> None:
    """Write objects as a KITTI label/results file, atomically."""
    write_text(path, "".join(o.to_line() + "\n" for o in objects))


def boxes_in_camera(objects: list[Object3D], calib: Calibration, cam: int) -> list[Object3D]:
    """The labels of image_2 moved to image ``cam`` (2 or 3) of the same rectified pair.

    Rectified cameras share rows, so a box keeps ``y1, y2``; its left and right edges move by the
    difference between the extents of its 3D box projected through ``P<cam>`` and through ``P2``
    (for a point at depth z: ``u_cam − u_2 = (P<cam>[0,3] − P2[0,3]) / z`` px, ≈ −380 / z on KITTI
    for image_3). The annotated box of image_2 is kept as drawn, only shifted. Objects whose 3D box
    reaches behind the camera, and DontCare regions (no 3D box), are returned unchanged.
    """
    if cam == 2:
        return list(objects)
    out = []
    for o in objects:
        if o.is_dontcare:
            out.append(o)
            continue
        corners = o.corners_rect()
        if corners[:, 2].min() <= 0.1:
            out.append(o)
            continue
        u2 = calib.rect_to_image(corners, 2)[0][:, 0]
        uc = calib.rect_to_image(corners, cam)[0][:, 0]
        dx1, dx2 = uc.min() - u2.min(), uc.max() - u2.max()
        x1, y1, x2, y2 = o.bbox
        out.append(Object3D(o.type, o.truncated, o.occluded, o.alpha, (x1 + dx1, y1, x2 + dx2, y2),
                            o.h, o.w, o.l, o.x, o.y, o.z, o.ry, o.score))
    return out
