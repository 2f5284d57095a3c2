"""Compiled (numba) kernels of the DPM: HOG cells, their normalisation, the distance transform.

Each kernel computes what the numpy reference in ``features.py`` / ``model.py`` computes, in the
same float32 arithmetic, over a window of rows only; the per-pixel loops run in machine code
(numba), not in Python. The orientation uses the polynomial arctangent of OpenCV's
``cv2.phase`` (``fastAtan32f``), so bins agree with the reference except where two float32
roundings straddle a bin edge.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_N_ORIENT = 18
_F = np.float32
_P1 = _F(0.9997878412794807 * (180 / math.pi))
_P3 = _F(-0.3258083974640975 * (180 / math.pi))
_P5 = _F(0.1555786518463281 * (180 / math.pi))
_P7 = _F(-0.04432655554792128 * (180 / math.pi))
_TINY = _F(2.220446049250313e-16)
_DEG2RAD = _F(math.pi / 180)
_BIN = _F(_N_ORIENT / (2 * math.pi))
_HALF = _F(0.5)
_CLIP = _F(0.2)
_TEXTURE = _F(0.2357)
_EPS = _F(1e-4)
_ONE = _F(1.0)
_ZERO = _F(0.0)


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _orientation_bin(gy, gx):  # pragma: no cover - compiled
    """The nearest of 18 contrast-sensitive bins of the gradient ``(gx, gy)``: OpenCV's fast
    ``atan2`` (``cv2.phase``, degrees → radians, [0, 2π)) × 18 / 2π, rounded; written with
    selects, not branches, so that the row loop compiles to vector code."""
    ax, ay = abs(gx), abs(gy)
    steep = ay > ax
    c = (ax if steep else ay) / ((ay if steep else ax) + _TINY)
    c2 = c * c
    a = (((_P7 * c2 + _P5) * c2 + _P3) * c2 + _P1) * c
    a = (_F(90.0) - a) if steep else a
    a = (_F(180.0) - a) if gx < 0 else a
    a = (_F(360.0) - a) if gy < 0 else a
    o = int(a * _DEG2RAD * _BIN + _HALF)
    return 0 if o >= _N_ORIENT else o


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _gradient_row(img, y, mag, obin):  # pragma: no cover - compiled
    """Pixel row ``y``: per pixel the colour channel of largest centred-difference gradient (edges
    replicated; the first channel wins ties), its magnitude into ``mag`` and its bin into ``obin``."""
    H, W, C = img.shape
    row, up, down = img[y], img[max(y - 1, 0)], img[min(y + 1, H - 1)]
    for x in range(W):
        xm = x - 1 if x > 0 else 0
        xp = x + 1 if x < W - 1 else W - 1
        gx = _F(row[xp, 0]) - _F(row[xm, 0])
        gy = _F(down[x, 0]) - _F(up[x, 0])
        sq = gx * gx + gy * gy  # squared magnitudes compare as the magnitudes do
        for ch in range(1, C):
            gx2 = _F(row[xp, ch]) - _F(row[xm, ch])
            gy2 = _F(down[x, ch]) - _F(up[x, ch])
            sq2 = gx2 * gx2 + gy2 * gy2
            wins = sq2 > sq
            gx = gx2 if wins else gx
            gy = gy2 if wins else gy
            sq = sq2 if wins else sq
        mag[x] = np.float32(math.sqrt(sq))
        obin[x] = _orientation_bin(gy, gx)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _cell_votes(n, sbin):  # pragma: no cover - compiled
    """Along an axis of ``n`` pixels: the lower of the two nearest cell centres (padded index) and
    the weight of the upper one, for cells centred at ``(c + 0.5)·sbin``."""
    lo = np.empty(n, np.int64)
    frac = np.empty(n, np.float32)
    for i in range(n):
        pos = (i + 0.5) / sbin - 0.5
        f = math.floor(pos)
        frac[i] = np.float32(pos - f)
        lo[i] = f + 1
    return lo, frac


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _vote_row(hist, y, sbin, mag, obin, lx, fx):  # pragma: no cover - compiled
    """Cast the votes of pixel row ``y`` into the padded ``hist``: bilinear in space, float64 sums."""
    pos = (y + 0.5) / sbin - 0.5
    f = math.floor(pos)
    fy = np.float32(pos - f)
    stride = hist.shape[1] * _N_ORIENT
    flat = hist.reshape(-1)
    top = (f + 1) * stride
    bottom = top + stride
    for x in range(mag.shape[0]):
        my = mag[x] * (_ONE - fy)
        py = mag[x] * fy
        wx = fx[x]
        b = lx[x] * _N_ORIENT + obin[x]
        flat[top + b] += my * (_ONE - wx)
        flat[top + b + _N_ORIENT] += my * wx
        flat[bottom + b] += py * (_ONE - wx)
        flat[bottom + b + _N_ORIENT] += py * wx


@numba.njit(cache=True, nogil=True, error_model="numpy")
def cell_histogram_pair(img, sbin_a, c0a, c1a, sbin_b, c0b, c1b):  # pragma: no cover - compiled
    """18-bin histograms of one image at two cell sizes from one gradient pass → two padded
    ``(hc+2)×(wc+2)×18`` float64 arrays (``sbin_b = 0``: none, a 1×1×18 placeholder).

    ``img``: H×W×C uint8/float32, cut to whole cells of both sizes. For each cell size only the
    votes of pixel rows ``[(c0 − 2)·sbin, (c1 + 2)·sbin)`` are cast, so the histograms of cells
    ``c0 − 1 … c1`` are exact and the rest are partial or empty. The first octave of the DPM
    pyramid needs each image at ``sbin`` and ``sbin/2``: the gradients are computed once.
    """
    H, W, C = img.shape
    ha = np.zeros((H // sbin_a + 2, W // sbin_a + 2, _N_ORIENT), np.float64)
    ya0, ya1 = (max(0, (c0a - 2) * sbin_a), min(H, (c1a + 2) * sbin_a)) if c1a > c0a else (0, 0)
    lxa, fxa = _cell_votes(W, sbin_a)
    if sbin_b > 0:
        hb = np.zeros((H // sbin_b + 2, W // sbin_b + 2, _N_ORIENT), np.float64)
        yb0, yb1 = (max(0, (c0b - 2) * sbin_b), min(H, (c1b + 2) * sbin_b)) if c1b > c0b else (0, 0)
        lxb, fxb = _cell_votes(W, sbin_b)
    else:
        hb = np.zeros((1, 1, _N_ORIENT), np.float64)
        yb0, yb1 = ya0, ya0
        lxb, fxb = lxa, fxa
    if ya1 <= ya0:
        y_lo, y_hi = yb0, yb1
    elif yb1 <= yb0:
        y_lo, y_hi = ya0, ya1
    else:
        y_lo, y_hi = min(ya0, yb0), max(ya1, yb1)
    mag = np.empty(W, np.float32)
    obin = np.empty(W, np.int64)
    for y in range(y_lo, y_hi):
        _gradient_row(img, y, mag, obin)
        if ya0 <= y < ya1:
            _vote_row(ha, y, sbin_a, mag, obin, lxa, fxa)
        if yb0 <= y < yb1:
            _vote_row(hb, y, sbin_b, mag, obin, lxb, fxb)
    return ha, hb


@numba.njit(cache=True, nogil=True, error_model="numpy")
def cell_histograms(img, sbin, c0, c1):  # pragma: no cover - compiled
    """18-bin histograms of the cells, padded by one cell all round → ``(hc+2)×(wc+2)×18`` float64:
    :func:`cell_histogram_pair` at one cell size (exact for cells ``c0 − 1 … c1``)."""
    return cell_histogram_pair(img, sbin, c0, c1, 0, 0, 0)[0]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def normalise_cells(hist, c0, c1, out):  # pragma: no cover - compiled
    """Felzenszwalb's 31 features of cells ``c0 … c1 − 1`` into ``out`` (hc×wc×31, zeroed).

    ``hist``: the padded histograms of :func:`cell_histograms`; the outer ring of cells stays
    zero. Four 2×2-block normalisations, clipped at 0.2: 18 sensitive and 9 insensitive sums × 0.5,
    and 4 texture features (0.2357 × the sum of the 18 clipped sensitive values).
    """
    hc, wc = hist.shape[0] - 2, hist.shape[1] - 2
    y0, y1 = max(c0, 1), min(c1, hc - 1)
    if y1 <= y0 or wc < 3:
        return
    ey0, ey1 = y0 - 1, y1 + 1  # energy rows needed (cell indices)
    energy = np.zeros((ey1 - ey0, wc), np.float32)
    for y in range(ey0, ey1):
        for x in range(wc):
            e = _ZERO
            for o in range(9):
                v = np.float32(hist[y + 1, x + 1, o]) + np.float32(hist[y + 1, x + 1, o + 9])
                e += v * v
            energy[y - ey0, x] = e
    inv = np.zeros((ey1 - ey0 - 1, wc - 1), np.float32)  # block with top-left cell (ey0 + i, j)
    for i in range(ey1 - ey0 - 1):
        for j in range(wc - 1):
            b = energy[i, j] + energy[i + 1, j] + energy[i, j + 1] + energy[i + 1, j + 1]
            inv[i, j] = _ONE / np.float32(math.sqrt(b + _EPS))
    sens = np.empty(18, np.float32)
    for y in range(y0, y1):
        i = y - ey0
        for x in range(1, wc - 1):
            for o in range(18):
                sens[o] = np.float32(hist[y + 1, x + 1, o])
            for k in range(4):
                n = inv[i - (k // 2), x - (k % 2)]  # blocks (y, x), (y, x−1), (y−1, x), (y−1, x−1)
                t = _ZERO
                for o in range(18):
                    h = min(sens[o] * n, _CLIP)
                    out[y, x, o] += _HALF * h
                    t += h
                for o in range(9):
                    out[y, x, 18 + o] += _HALF * min((sens[o] + sens[o + 9]) * n, _CLIP)
                out[y, x, 27 + k] = _TEXTURE * t


@numba.njit(cache=True, nogil=True, error_model="numpy")
def part_distance_transform(resp, q0, ay, ax, lin_x, quad_x, lin_y, quad_y, radius, r0, r1, ws,
                            total, dys, dxs, p):  # pragma: no cover - compiled
    """Best placement of part ``p`` for root placements rows ``r0 … r1 − 1``, columns ``0 … ws − 1``.

    ``resp``: the part's response rows ``q0 …`` of the padded part level; the part of root
    placement ``(y, x)`` sits at ``(2y + ay + dy − q0, 2x + ax + dx)`` with ``|dy|, |dx| ≤
    radius`` (positions off the map do not count). Adds the best ``resp − cost`` to ``total`` and
    writes the displacements into ``dys[p]``, ``dxs[p]`` — the x displacement chosen first per row,
    then the row, the first maximum in each, as the separable reference does.
    """
    Hr, Wr = resp.shape
    if r1 <= r0 or ws <= 0:
        return
    # 1. per part-map row that some placement reaches: the best x displacement at each column
    lo = max(2 * r0 + ay - radius - q0, 0)
    hi = min(2 * (r1 - 1) + ay + radius - q0 + 1, Hr)
    n = max(hi - lo, 0)
    row_best = np.full((max(n, 1), ws), -np.inf, np.float32)
    row_dx = np.zeros((max(n, 1), ws), np.int16)
    for r in range(lo, hi):
        for x in range(ws):
            rbest = -np.inf
            rdx = 0
            for dx in range(-radius, radius + 1):
                col = 2 * x + ax + dx
                if col < 0 or col >= Wr:
                    continue
                c = resp[r, col] - (lin_x * _F(dx) + quad_x * _F(dx) * _F(dx))
                if c > rbest:
                    rbest = c
                    rdx = dx
            row_best[r - lo, x] = rbest
            row_dx[r - lo, x] = rdx
    # 2. per placement: the best row among those, with that row's x displacement
    for y in range(r0, r1):
        for x in range(ws):
            best = -np.inf
            bdy = 0
            bdx = 0
            for dy in range(-radius, radius + 1):
                row = 2 * y + ay + dy - q0
                if row < lo or row >= hi:
                    continue
                c = row_best[row - lo, x] - (lin_y * _F(dy) + quad_y * _F(dy) * _F(dy))
                if c > best:
                    best = c
                    bdy = dy
                    bdx = row_dx[row - lo, x]
            total[y, x] += best
            dys[p, y, x] = bdy
            dxs[p, y, x] = bdx
