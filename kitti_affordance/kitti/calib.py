r"""KITTI object calibration: the one source of truth for a frame's geometry.

Frames (SPEC §1), all in metres:

* **velo**: LiDAR, x forward, y left, z up.
* **rect**: rectified camera 0, x right, y down, z forward (labels live here).
* **image2 / image3**: pixels (u right, v down) of the left / right colour camera.
* **host**: origin at the LiDAR origin dropped to the ground; x right, y forward, z up.

Equations (homogeneous 4-vectors, ``T_<to>_<from>`` maps points of ``<from>`` into ``<to>``)::

    X_rect  = T_rect_velo · X_velo,   T_rect_velo = R0_rect(4×4) · Tr_velo_to_cam(4×4)
    λ·[u v 1]ᵀ = P2 · X_rect          (image_2; P3 for image_3: the baselines are in P2/P3)
    X_host  = T_host_velo · X_velo,   x_host = −y_velo, y_host = x_velo, z_host = z_velo + h_lidar
    X_host  = T_host_velo · T_velo_rect · X_rect

``h_lidar`` is the LiDAR's height above the ground (1.73 m on KITTI's car).
"""

from __future__ import annotations

import dataclasses
import functools
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import read_input_bytes

KITTI_LIDAR_HEIGHT_M = 1.73

#: keys and their matrix shapes; the first five are required
_SHAPES: dict[str, tuple[int, int]] = {
    "P0": (3, 4), "P1": (3, 4), "P2": (3, 4), "P3": (3, 4),
    "R0_rect": (3, 3), "Tr_velo_to_cam": (3, 4), "Tr_imu_to_velo": (3, 4),
}
_REQUIRED = ("P2", "R0_rect", "Tr_velo_to_cam")
_ALIASES = {"R_rect": "R0_rect", "Tr_velo_cam": "Tr_velo_to_cam", "Tr_imu_velo": "Tr_imu_to_velo"}


def _h(m: np.ndarray) -> np.ndarray:
    """3×3 or 3×4 → 4×4 homogeneous."""
    out = np.eye(4)
    out[: m.shape[0], : m.shape[1]] = m
    return out


def _rigid_inverse(t: np.ndarray) -> np.ndarray:
    """Inverse of a 4×4 rigid (or near-rigid) transform, computed exactly with a general inverse."""
    return np.linalg.inv(t)


def _as_points(pts: np.ndarray, name: str) -> np.ndarray:
    pts = np.asarray(pts, dtype=np.float64)
    if pts.ndim == 1:
        pts = pts[None, :]
    if pts.ndim != 2 or pts.shape[1] < 3:
        raise ValueError(f"{name}: expected an N×3 array, got shape {pts.shape}")
    return pts[:, :3]


def _apply(t: np.ndarray, pts: np.ndarray) -> np.ndarray:
    return pts @ t[:3, :3].T + t[:3, 3]


def _cached_matrix(fn):
    """A property computed once per calibration (the 4×4 transforms: ~10 uses a frame, each an
    inverse and products), returned read-only so that no caller can change the cached copy."""
    def compute(self):
        m = fn(self)
        m.flags.writeable = False
        return m

    compute.__doc__, compute.__name__ = fn.__doc__, fn.__name__
    return functools.cached_property(compute)


@dataclass(frozen=True, eq=False)
class Calibration:
    """One frame's calibration (KITTI ``calib/*.txt``), parsed by key.

    Matrices are float64 numpy arrays: ``P0``–``P3`` 3×4, ``R0_rect`` 3×3, ``Tr_velo_to_cam``
    and ``Tr_imu_to_velo`` 3×4. ``lidar_height`` is the LiDAR's height above the ground in
    metres (not in KITTI's files; 1.73 m on KITTI's car).
    """

    P2: np.ndarray
    R0_rect: np.ndarray
    Tr_velo_to_cam: np.ndarray
    P0: np.ndarray | None = None
    P1: np.ndarray | None = None
    P3: np.ndarray | None = None
    Tr_imu_to_velo: np.ndarray | None = None
    lidar_height: float = KITTI_LIDAR_HEIGHT_M
    source: Path | None = field(default=None, compare=False)

    # ------------------------------------------------------------------ reading / writing
    @classmethod
    def from_text(cls, text: str, source: str | Path | None = None,
                  lidar_height: float = KITTI_LIDAR_HEIGHT_M) -> "Calibration":
        """Parse the text of a KITTI calib file (``key: v1 v2 …`` lines, any order)."""
        values: dict[str, np.ndarray] = {}
        for lineno, raw in enumerate(re.split(r"\r\n|\r|\n", text), start=1):
            line = raw.strip()
            if not line:
                continue
            if ":" not in line:
                raise BadInput(source, f"expected 'key: numbers', got {line[:40]!r}", lineno)
            key, _, rest = line.partition(":")
            key = _ALIASES.get(key.strip(), key.strip())
            if key not in _SHAPES:
                continue  # other keys (e.g. R_rect_00 of raw data) are not ours
            shape = _SHAPES[key]
            try:
                nums = np.array([float(v) for v in rest.split()], dtype=np.float64)
            except ValueError:
                raise BadInput(source, f"{key}: values are not all numbers", lineno) from None
            if nums.size != shape[0] * shape[1]:
                raise BadInput(source, f"{key}: expected {shape[0] * shape[1]} numbers, got {nums.size}", lineno)
            if not np.all(np.isfinite(nums)):
                raise BadInput(source, f"{key}: values must be finite", lineno)
            nums.flags.writeable = False  # shared by the frames of one calibration (from_file)
            values[key] = nums.reshape(shape)
        missing = [k for k in _REQUIRED if k not in values]
        if missing:
            raise BadInput(source, f"missing {', '.join(missing)}")
        t = _h(values["R0_rect"]) @ _h(values["Tr_velo_to_cam"])
        if abs(np.linalg.det(t[:3, :3])) < 1e-6:
            raise BadInput(source, "R0_rect · Tr_velo_to_cam is singular")
        return cls(source=None if source is None else Path(source), lidar_height=lidar_height, **values)

    @classmethod
    def from_file(cls, path: str | Path, lidar_height: float = KITTI_LIDAR_HEIGHT_M) -> "Calibration":
        """Read ``calib/<frame>.txt``; :class:`BadInput` names the file on any problem. A text
        read before (KITTI's frames of one drive share one) is not parsed again: the frame gets
        the same read-only matrices with its own ``source``."""
        path = Path(path)
        raw = read_input_bytes(path, "calibration file")
        try:
            text = raw.decode("ascii")
        except UnicodeDecodeError:
            raise BadInput(path, "not a text calibration file (non-ASCII bytes)") from None
        try:
            parsed = _parsed(text, lidar_height)
        except BadInput:
            return cls.from_text(text, path, lidar_height)  # raises the same problem, naming the file
        frame_calib = dataclasses.replace(parsed, source=path)
        frame_calib.__dict__.update((name, parsed.__dict__[name]) for name in _CACHED_MATRICES)  # computed once
        return frame_calib

    def to_text(self) -> str:
        """The KITTI calib file text (``%.12e`` numbers, KITTI's key order)."""
        lines = []
        for key in ("P0", "P1", "P2", "P3", "R0_rect", "Tr_velo_to_cam", "Tr_imu_to_velo"):
            m = getattr(self, key)
            if m is None:
                continue
            lines.append(f"{key}: " + " ".join(f"{v:.12e}" for v in np.asarray(m).ravel()))
        return "\n".join(lines) + "\n"

    # ------------------------------------------------------------------ 4×4 transforms
    @_cached_matrix
    def T_rect_velo(self) -> np.ndarray:
        """4×4: LiDAR → rectified camera (``R0_rect · Tr_velo_to_cam``)."""
        return _h(self.R0_rect) @ _h(self.Tr_velo_to_cam)

    @_cached_matrix
    def T_velo_rect(self) -> np.ndarray:
        """4×4: rectified camera → LiDAR."""
        return _rigid_inverse(self.T_rect_velo)

    @_cached_matrix
    def T_host_velo(self) -> np.ndarray:
        """4×4: LiDAR → host (x right = −y_velo, y forward = x_velo, z up = z_velo + h)."""
        t = np.zeros((4, 4))
        t[0, 1] = -1.0
        t[1, 0] = 1.0
        t[2, 2] = 1.0
        t[2, 3] = self.lidar_height
        t[3, 3] = 1.0
        return t

    @_cached_matrix
    def T_velo_host(self) -> np.ndarray:
        """4×4: host → LiDAR."""
        return _rigid_inverse(self.T_host_velo)

    @_cached_matrix
    def T_host_rect(self) -> np.ndarray:
        """4×4: rectified camera → host."""
        return self.T_host_velo @ self.T_velo_rect

    @_cached_matrix
    def T_rect_host(self) -> np.ndarray:
        """4×4: host → rectified camera."""
        return self.T_rect_velo @ self.T_velo_host

    @property
    def T_velo_imu(self) -> np.ndarray:
        """4×4: IMU → LiDAR (identity when the file had no ``Tr_imu_to_velo``)."""
        return np.eye(4) if self.Tr_imu_to_velo is None else _h(self.Tr_imu_to_velo)

    def P(self, cam: int) -> np.ndarray:
        """3×4 projection matrix of camera ``cam`` (0–3) from the rectified frame."""
        m = {0: self.P0, 1: self.P1, 2: self.P2, 3: self.P3}.get(cam)
        if m is None:
            raise BadInput(self.source, f"no P{cam} in the calibration")
        return m

    # ------------------------------------------------------------------ vectorised mappings
    def velo_to_rect(self, pts_velo: np.ndarray) -> np.ndarray:
        """N×3 LiDAR points (m) → N×3 rectified-camera points (m)."""
        return _apply(self.T_rect_velo, _as_points(pts_velo, "pts_velo"))

    def rect_to_velo(self, pts_rect: np.ndarray) -> np.ndarray:
        """N×3 rectified-camera points (m) → N×3 LiDAR points (m)."""
        return _apply(self.T_velo_rect, _as_points(pts_rect, "pts_rect"))

    def rect_to_host(self, pts_rect: np.ndarray) -> np.ndarray:
        """N×3 rectified-camera points (m) → N×3 host points (m)."""
        return _apply(self.T_host_rect, _as_points(pts_rect, "pts_rect"))

    def host_to_rect(self, pts_host: np.ndarray) -> np.ndarray:
        """N×3 host points (m) → N×3 rectified-camera points (m)."""
        return _apply(self.T_rect_host, _as_points(pts_host, "pts_host"))

    def velo_to_host(self, pts_velo: np.ndarray) -> np.ndarray:
        """N×3 LiDAR points (m) → N×3 host points (m)."""
        return _apply(self.T_host_velo, _as_points(pts_velo, "pts_velo"))

    def rect_to_image(self, pts_rect: np.ndarray, cam: int = 2) -> tuple[np.ndarray, np.ndarray]:
        """N×3 rectified points → (N×2 pixels ``uv``, N depths ``z`` in m) through ``P<cam>``.

        Points with depth ≤ 0 get NaN pixels (they are behind the camera).
        """
        pts = _as_points(pts_rect, "pts_rect")
        proj = pts @ self.P(cam)[:, :3].T + self.P(cam)[:, 3]
        depth = proj[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = proj[:, :2] / depth[:, None]
        uv[depth <= 1e-9] = np.nan
        return uv, depth

    def image_to_rect_ray(self, uv: np.ndarray, cam: int = 2) -> tuple[np.ndarray, np.ndarray]:
        """N×2 pixels of camera ``cam`` → (camera centre 3-vector, N×3 unit ray directions), rect frame.

        Solves ``P[:, :3] · X + P[:, 3] = λ [u, v, 1]`` for the rays through each pixel.
        """
        p = self.P(cam)
        m_inv = np.linalg.inv(p[:, :3])
        centre = -m_inv @ p[:, 3]
        uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
        homog = np.column_stack([uv, np.ones(len(uv))])
        dirs = homog @ m_inv.T
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        return centre, dirs


@functools.lru_cache(maxsize=64)
def _parsed(text: str, lidar_height: float) -> Calibration:
    """:meth:`Calibration.from_text` of ``text``, kept per distinct text (no ``source``), with
    its 4×4 transforms computed (read-only, shared with every frame of that text)."""
    calib = Calibration.from_text(text, None, lidar_height)
    for name in _CACHED_MATRICES:
        getattr(calib, name)
    return calib


#: the 4×4 transforms that a calibration computes once (:func:`_cached_matrix`)
_CACHED_MATRICES = tuple(name for name, v in vars(Calibration).items() if isinstance(v, functools.cached_property))
