"""Camera images: PNG files ↔ RGB uint8 H×W×3 arrays (OpenCV's BGR stays at the file edge)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import read_input_bytes, write_bytes


def read_image(path: str | Path) -> np.ndarray:
    """Read an image file → H×W×3 uint8 RGB; unreadable or truncated files are :class:`BadInput`.

    A regular file is decoded by OpenCV straight from disk, as RGB (no BGR copy, no Python-side
    read); where that fails, the file is read again to name the problem."""
    path = Path(path)
    if path.is_file():
        rgb = cv2.imread(str(path), cv2.IMREAD_COLOR_RGB)
        if rgb is not None:
            return rgb
    raw = np.frombuffer(read_input_bytes(path, "image file"), dtype=np.uint8)  # not found, a folder, …
    rgb = cv2.imdecode(raw, cv2.IMREAD_COLOR_RGB) if raw.size else None
    if rgb is None:
        raise BadInput(path, "cannot decode image (corrupt or not an image)")
    return rgb


def encode_png(rgb: np.ndarray) -> bytes:
    """H×W×3 uint8 RGB → PNG bytes."""
    ok, buf = cv2.imencode(".png", cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2BGR))
    if not ok:
        raise ValueError("PNG encoding failed")
    return buf.tobytes()


def write_image(path: str | Path, rgb: np.ndarray) -> None:
    """Write an RGB uint8 image as PNG, atomically."""
    write_bytes(path, encode_png(rgb))
