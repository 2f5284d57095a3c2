"""Felzenszwalb's 31-dimensional HOG features and the feature pyramid of the DPM detector.

Per ``sbin``×``sbin`` pixel cell (image pixels at the level's scale):

* gradients with the centred ``[-1, 0, 1]`` filter (OpenCV ``Sobel`` with ``ksize=1``) on each
  RGB channel; per pixel the channel with the largest magnitude wins;
* the orientation is snapped to the nearest of 18 contrast-sensitive bins (20° each);
* votes go to the four nearest cell centres with bilinear weights in space;
* each cell is normalised by the energy of the four 2×2 cell blocks that contain it, clipped at
  0.2, and reduced to 18 sensitive + 9 insensitive orientation features (summed over the four
  normalisations, × 0.5) + 4 texture features (the sum over the 18 sensitive bins of each
  normalisation, × 0.2357), as in Felzenszwalb et al., PAMI 2010 and their ``features.cc``.

Output maps have one cell per ``sbin`` pixels: map cell ``(i, j)`` covers pixel rows
``[i·sbin, (i+1)·sbin)`` and columns ``[j·sbin, (j+1)·sbin)`` of the level's image. The outer
ring of cells (which has no full 2×2 neighbourhood) is zero, as is Felzenszwalb's padding.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import cv2
import numpy as np

from kitti_affordance.ranging.baselines.dpm import kernels

NUM_FEATURES = 31
_N_ORIENT = 18
_CLIP = 0.2
_TEXTURE_SCALE = 0.2357
_EPS = 1e-4


@functools.lru_cache(maxsize=64)
def _bilinear_votes(n: int, sbin: int) -> tuple[np.ndarray, np.ndarray]:
    """Along one axis of ``n`` pixels: the lower of the two nearest cells (padded index, cell
    ``c`` → ``c + 1``) and the weight of the upper one, for cells centred at ``(c + 0.5)·sbin``."""
    pos = (np.arange(n) + 0.5) / sbin - 0.5
    lo = np.floor(pos)
    frac = (pos - lo).astype(np.float32)
    lo = (lo + 1).astype(np.int64)
    lo.setflags(write=False)
    frac.setflags(write=False)
    return lo, frac


def orientation_histograms(rgb: np.ndarray, sbin: int = 8) -> np.ndarray:
    """Bilinearly interpolated 18-bin gradient histograms per cell → ``Hc×Wc×18`` float32.

    ``Hc = H // sbin``, ``Wc = W // sbin``; pixels beyond the last whole cell are dropped.
    """
    hc, wc = rgb.shape[0] // sbin, rgb.shape[1] // sbin
    if hc < 1 or wc < 1:
        return np.zeros((max(hc, 0), max(wc, 0), _N_ORIENT), np.float32)
    img = np.ascontiguousarray(rgb[: hc * sbin, : wc * sbin])
    if img.dtype != np.uint8:
        img = img.astype(np.float32)
    planes = cv2.split(img) if img.ndim == 3 else [img]
    dxs = [cv2.Sobel(p, cv2.CV_32F, 1, 0, ksize=1, borderType=cv2.BORDER_REPLICATE) for p in planes]
    dys = [cv2.Sobel(p, cv2.CV_32F, 0, 1, ksize=1, borderType=cv2.BORDER_REPLICATE) for p in planes]
    gx, gy = dxs[0], dys[0]
    mag = cv2.magnitude(gx, gy)
    for gx2, gy2 in zip(dxs[1:], dys[1:]):  # per pixel, the colour channel of largest magnitude
        mag2 = cv2.magnitude(gx2, gy2)
        wins = cv2.compare(mag2, mag, cv2.CMP_GT)
        cv2.copyTo(gx2, wins, gx)
        cv2.copyTo(gy2, wins, gy)
        mag = cv2.max(mag, mag2)
    ang = cv2.phase(gx, gy)  # [0, 2π), image axes (v down)
    obin = (ang * np.float32(_N_ORIENT / (2 * np.pi)) + np.float32(0.5)).astype(np.int64)
    obin[obin >= _N_ORIENT] = 0
    # bilinear voting in space: each pixel votes to its four nearest cell centres
    ly, fy = _bilinear_votes(hc * sbin, sbin)
    lx, fx = _bilinear_votes(wc * sbin, sbin)
    wp = wc + 2  # padded grid: cells -1 .. wc
    base = (ly[:, None] * wp + lx[None, :]) * _N_ORIENT + obin
    my = mag * (1.0 - fy)[:, None]
    py = mag * fy[:, None]
    size = (hc + 2) * wp * _N_ORIENT
    hist = np.zeros(size)
    for idx, wt in ((base, my * (1.0 - fx)[None, :]), (base + _N_ORIENT, my * fx[None, :]),
                    (base + wp * _N_ORIENT, py * (1.0 - fx)[None, :]),
                    (base + (wp + 1) * _N_ORIENT, py * fx[None, :])):
        hist += np.bincount(idx.ravel(), weights=wt.ravel(), minlength=size)
    return hist.reshape(hc + 2, wp, _N_ORIENT)[1:-1, 1:-1].astype(np.float32)


def _cell_rows(hc: int, rows: tuple[int, int] | None) -> tuple[int, int]:
    return (0, hc) if rows is None else (max(0, int(rows[0])), min(hc, int(rows[1])))


def _whole_cells(img: np.ndarray, sbin: int) -> np.ndarray:
    """The image cut to whole ``sbin`` cells (the part levels' input: twice the root map's cells)."""
    return img[: img.shape[0] // sbin * sbin, : img.shape[1] // sbin * sbin]


def _compiled_input(rgb: np.ndarray, sbin: int) -> np.ndarray:
    """The kernels' input: the image cut to whole ``sbin`` cells, H×W×C uint8 (else float32), contiguous."""
    img = _whole_cells(rgb, sbin)
    img = img if img.dtype == np.uint8 else img.astype(np.float32)
    return np.ascontiguousarray(img if img.ndim == 3 else img[..., None])


def hog31(rgb: np.ndarray, sbin: int = 8, rows: tuple[int, int] | None = None) -> np.ndarray:
    """Felzenszwalb HOG of an RGB (or grey) image → ``(H//sbin)×(W//sbin)×31`` float32 map.

    ``rows = (c0, c1)``: only map rows ``c0 … c1 − 1`` are computed (from the pixels they need,
    so they equal the whole map's), the others are zero. Compiled kernels (``kernels.py``).
    """
    hc, wc = rgb.shape[0] // sbin, rgb.shape[1] // sbin
    out = np.zeros((max(hc, 0), max(wc, 0), NUM_FEATURES), np.float32)
    c0, c1 = _cell_rows(hc, rows)
    if hc < 3 or wc < 3 or c1 <= c0:
        return out
    hist = kernels.cell_histograms(_compiled_input(rgb, sbin), sbin, c0, c1)
    kernels.normalise_cells(hist, c0, c1, out)
    return out


def hog31_octave(rgb: np.ndarray, sbin: int, rows: tuple[int, int] | None,
                 half_rows: tuple[int, int] | None) -> tuple[np.ndarray, np.ndarray]:
    """HOG maps of one image at ``sbin`` and at ``sbin // 2`` from one gradient pass.

    Both are computed on the image cut to whole ``sbin`` cells, so the fine map is exactly twice
    the coarse one: ``(2·Hc)×(2·Wc)×31`` beside ``Hc×Wc×31``, each equal to :func:`hog31` of that
    cut image. ``rows`` / ``half_rows``: the map rows to compute of each (``None``: all).
    """
    hc, wc = rgb.shape[0] // sbin, rgb.shape[1] // sbin
    coarse = np.zeros((max(hc, 0), max(wc, 0), NUM_FEATURES), np.float32)
    fine = np.zeros((max(2 * hc, 0), max(2 * wc, 0), NUM_FEATURES), np.float32)
    if hc < 2 or wc < 2:
        return coarse, fine
    c0, c1 = _cell_rows(hc, rows) if hc >= 3 and wc >= 3 else (0, 0)
    f0, f1 = _cell_rows(2 * hc, half_rows)
    img = _compiled_input(rgb, sbin)
    h_fine, h_coarse = kernels.cell_histogram_pair(img, sbin // 2, f0, f1, sbin, c0, c1)
    kernels.normalise_cells(h_coarse, c0, c1, coarse)
    kernels.normalise_cells(h_fine, f0, f1, fine)
    return coarse, fine


def hog31_reference(rgb: np.ndarray, sbin: int = 8) -> np.ndarray:
    """:func:`hog31` in numpy: the reference that the compiled kernels are tested against."""
    hist = orientation_histograms(rgb, sbin)
    hc, wc = hist.shape[:2]
    out = np.zeros((hc, wc, NUM_FEATURES), np.float32)
    if hc < 3 or wc < 3:
        return out
    insens = hist[..., :9] + hist[..., 9:]
    energy = (insens * insens).sum(axis=2)
    block = energy[:-1, :-1] + energy[1:, :-1] + energy[:-1, 1:] + energy[1:, 1:]  # (hc-1)×(wc-1)
    inv = 1.0 / np.sqrt(block + _EPS)
    # interior cells (1..hc-2): the four blocks whose top-left cell is (y-1|y, x-1|x)
    norms = (inv[1:, 1:], inv[1:, :-1], inv[:-1, 1:], inv[:-1, :-1])
    sens_c = hist[1:-1, 1:-1]
    ins_c = insens[1:-1, 1:-1]
    feat = out[1:-1, 1:-1]
    for k, n in enumerate(norms):
        hs = np.minimum(sens_c * n[..., None], _CLIP)
        feat[..., :18] += 0.5 * hs
        feat[..., 18:27] += 0.5 * np.minimum(ins_c * n[..., None], _CLIP)
        feat[..., 27 + k] = _TEXTURE_SCALE * hs.sum(axis=2)
    return out


@dataclass(frozen=True)
class Pyramid:
    """A feature pyramid of one image.

    ``feats[j]`` is a 31-channel HOG map whose cells are ``sbin / scales[j]`` original pixels
    wide. Root filters run on levels ``j ≥ interval``; the part filters of root level ``j``
    run on level ``j - interval`` (twice the resolution). Levels ``j < interval`` are computed
    with ``sbin/2`` cells on the image of root map ``j + interval`` (scale ``scales[j] / 2``, cut to
    whole ``sbin`` cells), so each is exactly twice that root map's size (:func:`hog31_octave`).
    """

    feats: tuple[np.ndarray, ...]
    scales: tuple[float, ...]
    interval: int
    sbin: int
    image_shape: tuple[int, int]
    n_part: int

    def root_levels(self) -> list[tuple[float, int, int]]:
        """``(root scale, root map index, part map index)`` for every root level."""
        n_part = self.n_part
        out = []
        for k in range(len(self.feats) - n_part):
            part = k if k < self.interval else n_part + k - self.interval
            out.append((self.scales[n_part + k], n_part + k, part))
        return out


def pyramid_scales(h: int, w: int, sbin: int = 8, interval: int = 4, max_scale: float = 1.0,
                   min_root_cells: tuple[int, int] = (4, 4), min_scale: float = 0.0) -> list[float]:
    """Root scales ``max_scale · 2^(-k/interval)``, k = 0, 1, … of an ``h×w`` image, down to the
    first whose map is smaller than ``min_root_cells`` (rows, cols) or whose scale is below ``min_scale``."""
    out = []
    k = 0
    while True:
        s = max_scale * 2.0 ** (-k / interval)
        if s < min_scale or int(h * s) // sbin < min_root_cells[0] or int(w * s) // sbin < min_root_cells[1]:
            return out
        out.append(s)
        k += 1


def _scaled(rgb: np.ndarray, s: float) -> np.ndarray:
    """The image resized by ``s`` (area averaging down, bilinear up), from the original."""
    h, w = rgb.shape[:2]
    if abs(s - 1.0) < 1e-9:
        return rgb
    size = (max(1, int(round(w * s))), max(1, int(round(h * s))))
    return cv2.resize(rgb, size, interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR)


def level_images(rgb: np.ndarray, root_scales: Sequence[float], interval: int) -> list[np.ndarray]:
    """The image of every root level, by one resize chain: the first octave (``interval`` levels)
    resized from the original, every later level the level one octave up halved by 2×2 area
    averaging (``H×W×3`` → ``(H//2)×(W//2)×3``; each level scale ``root_scales[k]`` nominally).

    Halving costs a fraction of area-resizing the whole original again for each level.
    """
    out: list[np.ndarray] = []
    for k, s in enumerate(root_scales):
        if k < interval:
            out.append(_scaled(rgb, s))
            continue
        up = out[k - interval]
        h, w = up.shape[0] // 2, up.shape[1] // 2
        out.append(cv2.resize(up[: 2 * h, : 2 * w], (max(w, 1), max(h, 1)), interpolation=cv2.INTER_AREA))
    return out


def _pyramid_reference(rgb: np.ndarray, sbin: int, interval: int, root_scales: list[float]) -> Pyramid:
    """Today's pyramid: numpy features of every row, level by level."""
    n_part = min(interval, len(root_scales))
    images = level_images(rgb, root_scales, interval)
    feats = [hog31_reference(_whole_cells(images[k], sbin), sbin // 2) for k in range(n_part)]
    feats += [hog31_reference(img, sbin) for img in images]
    scales = [2.0 * s for s in root_scales[:n_part]] + list(root_scales)
    return Pyramid(tuple(feats), tuple(scales), interval, sbin, rgb.shape[:2], n_part)


def feature_pyramid(rgb: np.ndarray, sbin: int = 8, interval: int = 4, max_scale: float = 1.0,
                    min_root_cells: tuple[int, int] = (4, 4), min_scale: float = 0.0,
                    windows: Sequence[tuple[int, int] | None] | None = None, reference: bool = False,
                    threads: int = 2) -> Pyramid:
    """Build the pyramid for the root scales of :func:`pyramid_scales`.

    ``windows[j]``: the map rows ``(c0, c1)`` to compute for map ``j`` (part levels first, as in
    :class:`Pyramid`), ``None`` for all; rows outside are zero. ``reference``: today's numpy
    features (:func:`hog31_reference`, whole maps) instead of the compiled ones. Levels are
    computed ``threads`` at a time.
    """
    h, w = rgb.shape[:2]
    root_scales = pyramid_scales(h, w, sbin, interval, max_scale, min_root_cells, min_scale)
    n_part = min(interval, len(root_scales))
    if windows is None:
        windows = [None] * (n_part + len(root_scales))
    if reference:
        return _pyramid_reference(rgb, sbin, interval, root_scales)
    feats: list[np.ndarray | None] = [None] * (n_part + len(root_scales))
    images = level_images(rgb, root_scales, interval)

    def level(k: int) -> None:  # root map n_part + k, and part map k in the first octave
        img = images[k]
        if k < n_part:
            feats[n_part + k], feats[k] = hog31_octave(img, sbin, windows[n_part + k], windows[k])
        else:
            feats[n_part + k] = hog31(img, sbin, windows[n_part + k])

    with ThreadPoolExecutor(max(1, threads)) as pool:  # the kernels and cv2.resize release the GIL
        list(pool.map(level, range(len(root_scales))))
    scales = [2.0 * s for s in root_scales[:n_part]] + list(root_scales)
    return Pyramid(tuple(feats), tuple(scales), interval, sbin, (h, w), n_part)
