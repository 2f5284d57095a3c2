"""Area-interpolated downscaling of camera images: OpenCV's ``INTER_AREA`` weights, compiled.

``cv2.resize(img, (497, 150), interpolation=cv2.INTER_AREA)`` of a 1242×375 KITTI image is a
non-integer scale (×1/2.499 across, ×1/2.5 down), which OpenCV serves with its generic
per-pixel table: 3.1–3.5 ms an image inside ``prepare_kitti``'s frame loop on this project's
2-core machine, against 2.1–2.3 ms for the same weights as two separable passes (alternate
frames of one run), 1.0–1.3 ms since the column pass sums a pixel's three channels together
(hot images, beside a training run; benchmarks/README.md)::

    out[v, u, c] = Σ_y wy[v, y] · Σ_x wx[u, x] · src[y, x, c]        (rounded half to even)

where, along each axis of ``n_in`` source cells scaled to ``n_out`` (scale ``s = n_in/n_out``),
output cell ``d`` spans source ``[d·s, d·s + s)`` and a source cell's weight is the length of
its overlap with that span over the span's length (``min(s, n_in − d·s)``; overlaps under
1e-3 of a cell dropped), exactly as OpenCV's ``computeResizeAreaTab``::

    source x:  |  0  |  1  |  2  |  3  |  4  |        s = 2.5
    output u:  |     0      ... |      1      |
    weights:   0.4   0.4   0.2 | 0.2   0.4   0.4

The passes run rows first (3 rows of 3,726 values, contiguous) then columns, in float32; the sum
order differs from OpenCV's (columns first), so about 4 pixels in 100,000 differ from
``cv2.resize`` by 1 (a value within float32 rounding of a half). Upscaling (``n_out > n_in``
on an axis) and integer scales, which OpenCV serves fast with integer sums, go to ``cv2.resize``.
"""

from __future__ import annotations

import functools

import cv2
import numpy as np
from numba import njit


@functools.lru_cache(maxsize=16)
def area_taps(n_in: int, n_out: int) -> tuple[np.ndarray, np.ndarray]:
    """Per output cell ``d`` of an axis of ``n_in`` source cells resized to ``n_out ≤ n_in``:
    ``(index n_out×K int64, weight n_out×K float32)``, the source cells it averages (ascending,
    from its first one) and their weights; unused taps have weight 0 (and a valid index)."""
    scale = 1.0 / (n_out / n_in)  # as OpenCV: 1 / inv_scale
    f1 = np.arange(n_out, dtype=np.float64) * scale  # span [f1, f2) of each output cell
    f2 = f1 + scale
    cell = np.minimum(scale, n_in - f1)
    s2 = np.minimum(np.floor(f2), n_in - 1)  # the last (partial) source cell
    s1 = np.minimum(np.ceil(f1), s2)  # the first whole one
    idx = (s1 - 1)[:, None] + np.arange(int(np.ceil(scale)) + 2)[None, :]  # cells s1 − 1, s1, …
    first = np.where(s1 - f1 > 1e-3, (s1 - f1) / cell, 0.0)
    last = np.where(f2 - s2 > 1e-3, np.minimum(np.minimum(f2 - s2, 1.0), cell) / cell, 0.0)
    w = np.where((idx >= s1[:, None]) & (idx < s2[:, None]), 1.0 / cell[:, None], 0.0)
    w = np.where(idx == (s1 - 1)[:, None], first[:, None], w)
    w = np.where(idx == s2[:, None], last[:, None], w)
    # each row's used taps first (they are adjacent: a stable sort keeps them in order)
    order = np.argsort(w == 0, axis=1, kind="stable")[:, : int((w > 0).sum(axis=1).max())]
    idx, w = np.take_along_axis(idx, order, axis=1), np.take_along_axis(w, order, axis=1)
    return np.clip(idx, 0, n_in - 1).astype(np.int64), w.astype(np.float32)


@njit(cache=True, nogil=True)
def _columns(buf, xi, xw, o):
    """Row ``o`` (W'×C uint8) ← the column taps ``(xi, xw)`` applied to ``buf`` (W·C float32)."""
    c = o.shape[1]
    for ox in range(o.shape[0]):
        for ch in range(c):
            s = np.float32(0.0)
            for k in range(xi.shape[1]):
                s += xw[ox, k] * buf[xi[ox, k] * c + ch]
            o[ox, ch] = np.uint8(min(max(np.rint(s), 0.0), 255.0))


@njit(cache=True, nogil=True)
def _columns_rgb(buf, xi, xw, o):
    """:func:`_columns` for 3 channels: the three sums of a pixel share each tap's weight and
    index (the same sums, in the same order; about half the time)."""
    for ox in range(o.shape[0]):
        s0, s1, s2 = np.float32(0.0), np.float32(0.0), np.float32(0.0)
        for k in range(xi.shape[1]):
            wt, b = xw[ox, k], xi[ox, k] * 3
            s0 += wt * buf[b]
            s1 += wt * buf[b + 1]
            s2 += wt * buf[b + 2]
        o[ox, 0] = np.uint8(min(max(np.rint(s0), 0.0), 255.0))
        o[ox, 1] = np.uint8(min(max(np.rint(s1), 0.0), 255.0))
        o[ox, 2] = np.uint8(min(max(np.rint(s2), 0.0), 255.0))


@njit(cache=True, nogil=True)
def _resize_area(src, yi, yw, xi, xw, out):
    """``out`` (H'×W'×C uint8) ← area average of ``src`` (H×W×C uint8, C-contiguous) with the
    taps of :func:`area_taps` for rows (``yi, yw``) and columns (``xi, xw``)."""
    h, w, c = src.shape
    flat = src.reshape(h, w * c)
    buf = np.empty(w * c, np.float32)
    for oy in range(out.shape[0]):
        row = flat[yi[oy, 0]]
        w0 = yw[oy, 0]
        for j in range(w * c):
            buf[j] = w0 * np.float32(row[j])
        for k in range(1, yi.shape[1]):
            wk = yw[oy, k]
            if wk != 0:
                row = flat[yi[oy, k]]
                for j in range(w * c):
                    buf[j] += wk * np.float32(row[j])
        if c == 3:
            _columns_rgb(buf, xi, xw, out[oy])
        else:
            _columns(buf, xi, xw, out[oy])
    return out


def resize_area(img: np.ndarray, size_wh: tuple[int, int], out: np.ndarray | None = None) -> np.ndarray:
    """``img`` (H×W×C or H×W uint8) area-averaged to ``size_wh = (width, height)``; the same
    weights as ``cv2.resize(img, size_wh, interpolation=cv2.INTER_AREA)`` (module docstring).
    OpenCV itself serves an axis that grows (area interpolation is a downscale) and integer
    scales on both axes (its fast integer path, which rounds halves up). ``out``: a
    C-contiguous array of the result's shape and dtype to write into (e.g. a row of a batch)."""
    out_w, out_h = size_wh
    h, w = img.shape[:2]
    want = (out_h, out_w) + img.shape[2:]
    if out is not None and (out.shape != want or out.dtype != img.dtype or not out.flags.c_contiguous):
        raise ValueError(f"out: expected a C-contiguous {img.dtype} array of shape {want}, got {out.dtype} {out.shape}")
    if img.dtype != np.uint8 or out_w > w or out_h > h or (w % out_w == 0 and h % out_h == 0):
        res = cv2.resize(img, (out_w, out_h), interpolation=cv2.INTER_AREA)
        if out is None:
            return res
        out[...] = res
        return out
    src = np.ascontiguousarray(img if img.ndim == 3 else img[:, :, None])
    yi, yw = area_taps(h, out_h)
    xi, xw = area_taps(w, out_w)
    res = np.empty(want, np.uint8) if out is None else out
    _resize_area(src, yi, yw, xi, xw, res if img.ndim == 3 else res[:, :, None])
    return res


def warm_up() -> None:
    """Compile (or load from numba's cache) the kernel on a toy image, e.g. before forking."""
    resize_area(np.zeros((5, 5, 3), np.uint8), (2, 2))
