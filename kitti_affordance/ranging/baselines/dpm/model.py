"""The deformable part model: mixture components of a root filter and part filters.

A component scores a root placement ``(y, x)`` (top-left cell on a root level of the pyramid)
as ``root·φ(y, x) + Σ_p max_{dy,dx} [part_p·φ₂(2y + ay_p + dy, 2x + ax_p + dx) − d_p·(dx, dx², dy,
dy²)] + bias`` where ``φ₂`` are the features at twice the resolution (the part level), ``(ay,
ax)`` the part's anchor in part-level cells and ``|dx|, |dy| ≤ radius``. Filters are applied as
convolutions (one BLAS product per map and filter size, then shifted sums); the inner maximum is a generalised distance
transform, bounded to ``radius`` cells and computed separably (exact for a separable quadratic
cost) with whole-array shifts.
"""

from __future__ import annotations

import functools
import io
import json
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from threadpoolctl import ThreadpoolController

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import atomic_path, read_input_bytes
from kitti_affordance.core.zoo import resolve
from kitti_affordance.ranging.baselines.dpm import kernels
from kitti_affordance.ranging.baselines.dpm.features import NUM_FEATURES, Pyramid

MODEL_FORMAT = "kitti_affordance.dpm/1"


@dataclass
class Component:
    """One mixture component (all filters ``rows×cols×31`` float32, cells)."""

    root: np.ndarray  # rh×rw×31
    parts: np.ndarray  # P×ph×pw×31 (P may be 0)
    anchors: np.ndarray  # P×2 int (row, col) of each part's top-left, part-level cells from 2× the root's
    deform: np.ndarray  # P×4 cost coefficients of (dx, dx², dy, dy²), part-level cells
    bias: float = 0.0
    bbox_offsets: np.ndarray = field(default_factory=lambda: np.zeros(4))  # (x1, y1, x2, y2) × (w, h, w, h)

    @property
    def root_shape(self) -> tuple[int, int]:
        return int(self.root.shape[0]), int(self.root.shape[1])

    @property
    def n_parts(self) -> int:
        return int(self.parts.shape[0])

    def dim(self) -> int:
        """Length of this component's block of the latent-SVM weight vector."""
        return int(self.root.size + self.parts.size + self.deform.size + 1)

    def to_vector(self, bias_feature: float) -> np.ndarray:
        """This component's weights ``[root, parts, deform, bias / bias_feature]``."""
        return np.concatenate([self.root.ravel(), self.parts.ravel(), self.deform.ravel(),
                               [self.bias / bias_feature]]).astype(np.float64)

    def set_vector(self, w: np.ndarray, bias_feature: float, min_quadratic: float = 0.01) -> None:
        """Inverse of :meth:`to_vector`; quadratic deformation costs are kept ≥ ``min_quadratic``."""
        if len(w) != self.dim():
            raise ValueError(f"weight vector has {len(w)} values, the component {self.dim()}")
        off = 0
        for name in ("root", "parts", "deform"):
            arr = getattr(self, name)
            setattr(self, name, np.asarray(w[off: off + arr.size], np.float32).reshape(arr.shape))
            off += arr.size
        if self.n_parts:
            self.deform[:, 1] = np.maximum(self.deform[:, 1], min_quadratic)
            self.deform[:, 3] = np.maximum(self.deform[:, 3], min_quadratic)
        self.bias = float(w[off]) * bias_feature


@dataclass
class DPMModel:
    """A mixture of components and the pyramid settings they were trained with."""

    components: list[Component]
    sbin: int = 8
    interval: int = 4
    max_scale: float = 1.0
    min_scale: float = 0.1
    deform_radius: int = 4
    bias_feature: float = 10.0
    threshold: float = -0.5
    meta: dict = field(default_factory=dict)

    # ----------------------------------------------------------------- saving / loading
    def save(self, path: str | Path) -> None:
        """Write the model as one ``.npz`` file, atomically."""
        arrays: dict[str, np.ndarray] = {}
        for i, c in enumerate(self.components):
            arrays[f"c{i}_root"] = c.root
            arrays[f"c{i}_parts"] = c.parts
            arrays[f"c{i}_anchors"] = c.anchors
            arrays[f"c{i}_deform"] = c.deform
            arrays[f"c{i}_bias"] = np.array(c.bias)
            arrays[f"c{i}_bbox_offsets"] = np.asarray(c.bbox_offsets, np.float64)
        header = {"format": MODEL_FORMAT, "n_components": len(self.components), "sbin": self.sbin,
                  "interval": self.interval, "max_scale": self.max_scale, "min_scale": self.min_scale,
                  "deform_radius": self.deform_radius, "bias_feature": self.bias_feature,
                  "threshold": self.threshold, "meta": self.meta}
        arrays["header"] = np.array(json.dumps(header))
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.savez(fh, **arrays)

    @classmethod
    def load(cls, path: str | Path) -> "DPMModel":
        """Read a model written by :meth:`save`; anything else is :class:`BadInput`."""
        path = resolve(path)  # zoo:<name>: the shipped file, its sha256 checked
        raw = read_input_bytes(path, "model file")
        try:
            with np.load(io.BytesIO(raw), allow_pickle=False) as z:
                header = json.loads(str(z["header"]))
                found = header.get("format") if isinstance(header, dict) else None
                if found != MODEL_FORMAT:
                    raise BadInput(path, f"a DPM model of format {found!r}, this detector reads {MODEL_FORMAT!r} "
                                   "(another detector version: retrain with `train configs/dpm_car.yaml`)")
                comps = []
                for i in range(int(header["n_components"])):
                    comps.append(Component(
                        root=z[f"c{i}_root"].astype(np.float32), parts=z[f"c{i}_parts"].astype(np.float32),
                        anchors=z[f"c{i}_anchors"].astype(np.int64), deform=z[f"c{i}_deform"].astype(np.float32),
                        bias=float(z[f"c{i}_bias"]), bbox_offsets=z[f"c{i}_bbox_offsets"].astype(np.float64)))
        except (OSError, ValueError, KeyError, json.JSONDecodeError) as err:
            raise BadInput(path, f"not a readable DPM model (.npz): {err}") from None
        for i, c in enumerate(comps):
            if c.root.ndim != 3 or c.root.shape[2] != NUM_FEATURES:
                raise BadInput(path, f"component {i}: root filter must be rows×cols×{NUM_FEATURES}")
        return cls(comps, **{k: header[k] for k in ("sbin", "interval", "max_scale", "min_scale",
                                                    "deform_radius", "bias_feature", "threshold", "meta")})


# --------------------------------------------------------------------- convolution and DT
def filter_responses(feat: np.ndarray, filters: list[np.ndarray]) -> list[np.ndarray]:
    """Cross-correlate a ``H×W×31`` map with same-shaped filters (``h×w×31``) → valid maps.

    Response ``(y, x)`` is ``Σ filter[i, j, c] · feat[y + i, x + j, c]``; shape
    ``(H − h + 1)×(W − w + 1)`` (empty when the filter does not fit). Computed as one BLAS
    product of the map with every filter tap (``HW×31 · 31×(h·w·K)``) followed by ``h·w``
    shifted sums: the same convolution, far faster on CPU than ``conv2d`` with 31 channels
    and a handful of outputs.
    """
    if not filters:
        return []
    h, w = filters[0].shape[:2]
    H, W, C = feat.shape
    if H < h or W < w:
        return [np.zeros((0, 0), np.float32) for _ in filters]
    k = len(filters)
    taps = np.stack(filters).astype(np.float32).transpose(1, 2, 0, 3).reshape(h * w * k, C)  # (i, j, k) × C
    flat = np.ascontiguousarray(feat, np.float32).reshape(H * W, C)
    prod = (taps @ flat.T).reshape(h, w, k, H, W)  # one contiguous H×W map per tap
    hs, ws = H - h + 1, W - w + 1
    out = np.zeros((k, hs, ws), np.float32)
    for i in range(h):  # over filter taps, never over pixels
        for j in range(w):
            out += prod[i, j, :, i: i + hs, j: j + ws]
    return list(out)


def distance_transform(resp: np.ndarray, deform: np.ndarray, radius: int
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bounded generalised distance transform of ``P×H×W`` part responses.

    ``D[p, y, x] = max_{|dy|,|dx| ≤ radius} resp[p, y+dy, x+dx] − d_p·(dx, dx², dy, dy²)``
    with ``d_p = deform[p]``; positions beyond the map do not count. Returns ``(D, DY, DX)``, the
    maximum and the arg-max displacements (int16), all ``P×H×W``.
    """
    resp = np.asarray(resp, np.float32)
    P, H, W = resp.shape
    d = np.asarray(deform, np.float32).reshape(P, 4)

    def one_axis(arr: np.ndarray, axis: int, lin: np.ndarray, quad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pad = [(0, 0)] * 3
        pad[axis] = (radius, radius)
        padded = np.pad(arr, pad, constant_values=-np.inf)
        n = arr.shape[axis]
        best = np.full_like(arr, -np.inf)
        arg = np.zeros(arr.shape, np.int16)
        for s in range(-radius, radius + 1):  # over displacements, never over pixels
            sl = [slice(None)] * 3
            sl[axis] = slice(radius + s, radius + s + n)
            cand = padded[tuple(sl)] - (lin * s + quad * s * s)[:, None, None]
            better = cand > best
            np.copyto(best, cand, where=better)
            np.copyto(arg, np.int16(s), where=better)
        return best, arg

    best_x, arg_x = one_axis(resp, 2, d[:, 0], d[:, 1])
    best, arg_y = one_axis(best_x, 1, d[:, 2], d[:, 3])
    # the x displacement belongs to the row that the y step chose
    rows = np.clip(np.arange(resp.shape[1])[None, :, None] + arg_y, 0, resp.shape[1] - 1)
    arg_dx = np.take_along_axis(arg_x, rows.astype(np.int64), axis=1)
    return best, arg_y, arg_dx


# --------------------------------------------------------------------- scoring a pyramid
@dataclass
class LevelScores:
    """Scores of one component on one root level, with what is needed to read placements back."""

    component: int
    level: int  # index into Pyramid.root_levels()
    scale: float
    score: np.ndarray  # Hs×Ws total score per root placement (top-left cell)
    part_dy: np.ndarray  # P×Hs×Ws chosen displacements (part-level cells)
    part_dx: np.ndarray


def _part_maps(model: DPMModel, comp: Component, resp: list[np.ndarray], pad: int, hs: int, ws: int
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Part contributions, summed, and chosen displacements at every root placement (Hs×Ws).

    ``resp[p]`` are part responses on the part level zero-padded by ``pad`` cells: index
    ``Y + pad`` holds the part's top-left at part-level cell ``Y`` (which may be negative).
    """
    P = comp.n_parts
    total = np.zeros((hs, ws), np.float32)
    dys = np.zeros((P, hs, ws), np.int16)
    dxs = np.zeros((P, hs, ws), np.int16)
    if P == 0:
        return total, dys, dxs
    D, DY, DX = distance_transform(np.stack(resp), comp.deform, model.deform_radius)
    for p in range(P):
        ay, ax = (int(v) + pad for v in comp.anchors[p])
        sl = (slice(ay, ay + 2 * hs - 1, 2), slice(ax, ax + 2 * ws - 1, 2))
        total += D[p][sl]
        dys[p] = DY[p][sl]
        dxs[p] = DX[p][sl]
    return total, dys, dxs


def score_pyramid_reference(model: DPMModel, pyr: Pyramid, components: list[int] | None = None
                            ) -> list[LevelScores]:
    """:func:`score_pyramid` in numpy over whole maps: the reference for the compiled path."""
    comps = range(len(model.components)) if components is None else components
    out: list[LevelScores] = []
    for li, (scale, ri, pi) in enumerate(pyr.root_levels()):
        feat, pfeat = pyr.feats[ri], pyr.feats[pi]
        # all part filters of one size share one convolution call
        by_shape: dict[tuple[int, ...], list[tuple[int, int]]] = {}
        for ci in comps:
            for p in range(model.components[ci].n_parts):
                by_shape.setdefault(model.components[ci].parts[p].shape, []).append((ci, p))
        part_resp: dict[tuple[int, int], np.ndarray] = {}
        pad = model.deform_radius + max((max(sh[:2]) for sh in by_shape), default=0)
        padded = np.pad(pfeat, ((pad, pad), (pad, pad), (0, 0))) if by_shape else pfeat
        for shape, keys in by_shape.items():
            maps = filter_responses(padded, [model.components[ci].parts[p] for ci, p in keys])
            part_resp.update(zip(keys, maps))
        for ci in comps:
            comp = model.components[ci]
            (root_map,) = filter_responses(feat, [comp.root])
            if root_map.size == 0:
                continue
            hs, ws = root_map.shape
            resp = [part_resp[(ci, p)] for p in range(comp.n_parts)]
            parts, dys, dxs = _part_maps(model, comp, resp, pad, hs, ws)
            out.append(LevelScores(ci, li, scale, root_map + parts + comp.bias, dys, dxs))
    return out


def _part_rows(model: DPMModel, comps: list[int], r0: int, r1: int, pad: int) -> tuple[int, int]:
    """Rows ``[q0, q1)`` of the padded part level where the parts of root rows ``r0 … r1 − 1`` can sit."""
    lo, hi = [], []
    for ci in comps:
        a = model.components[ci].anchors
        if len(a):
            lo.append(2 * r0 + int(a[:, 0].min()) + pad - model.deform_radius)
            hi.append(2 * (r1 - 1) + int(a[:, 0].max()) + pad + model.deform_radius + 1)
    return (min(lo), max(hi)) if lo else (0, 0)


def _padded_rows(pfeat: np.ndarray, pad: int, q0: int, q1: int) -> np.ndarray:
    """Rows ``q0 … q1 − 1`` of ``pfeat`` zero-padded by ``pad`` cells on every side."""
    H = pfeat.shape[0]
    a, b = max(q0 - pad, 0), min(q1 - pad, H)
    core = pfeat[a:b] if b > a else pfeat[:0]
    top = max(0, min(q1, pad) - q0)
    rows = q1 - q0
    return np.pad(core, ((top, rows - top - core.shape[0]), (pad, pad), (0, 0)))


def score_pyramid(model: DPMModel, pyr: Pyramid, components: list[int] | None = None,
                  rows: list[tuple[int, int]] | None = None, reference: bool = False,
                  threads: int = 2) -> list[LevelScores]:
    """Score every root placement of every component on every root level of ``pyr``.

    ``rows[level] = (r0, r1)``: score only root placements (top-left cell rows) ``r0 … r1 − 1`` of
    that level; the others score −inf and need no features. Part responses are computed for the
    rows the parts can reach, the distance transform at the placements only (``kernels.py``);
    levels are scored ``threads`` at a time (the products and kernels release the GIL).
    ``reference``: :func:`score_pyramid_reference` (whole maps, numpy), which ``rows`` does not limit.
    """
    with _one_blas_thread():
        if reference:
            return score_pyramid_reference(model, pyr, components)
        return _score_levels(model, pyr, components, rows, threads)


@functools.cache
def _threadpools() -> ThreadpoolController:
    return ThreadpoolController()


def _one_blas_thread():
    """A context in which BLAS runs on one thread: the levels run on the scorer's own threads, and
    OpenBLAS's threads, left spinning after each small product, would take their cores from the
    next levels and from the feature pyramid (46 ms with one BLAS thread, 70–84 ms without)."""
    return _threadpools().limit(limits=1, user_api="blas")


def _score_levels(model: DPMModel, pyr: Pyramid, components: list[int] | None,
                  rows: list[tuple[int, int]] | None, threads: int) -> list[LevelScores]:
    comps = list(range(len(model.components)) if components is None else components)
    sizes = [max(model.components[ci].parts.shape[1:3]) for ci in comps if model.components[ci].n_parts]
    pad = model.deform_radius + max(sizes, default=0)  # as the reference: same zeros, same −inf beyond
    levels = list(enumerate(pyr.root_levels()))

    def one(item: tuple[int, tuple[float, int, int]]) -> list[LevelScores]:
        li, level = item
        return _score_level(model, pyr, comps, li, level, None if rows is None else rows[li], pad)

    with ThreadPoolExecutor(max(1, threads)) as pool:
        return [ls for out in pool.map(one, levels) for ls in out]


def _score_level(model: DPMModel, pyr: Pyramid, comps: list[int], li: int, level: tuple[float, int, int],
                 rows: tuple[int, int] | None, pad: int) -> list[LevelScores]:
    """The components ``comps`` on root level ``li`` (``(scale, root map, part map)``), root rows ``rows``."""
    scale, ri, pi = level
    feat, pfeat = pyr.feats[ri], pyr.feats[pi]
    ph_max = max((model.components[ci].parts.shape[1] for ci in comps if model.components[ci].n_parts), default=1)
    lims = {}
    for ci in comps:
        rh, rw = model.components[ci].root_shape
        hs, ws = feat.shape[0] - rh + 1, feat.shape[1] - rw + 1
        lo, hi = (0, hs) if rows is None else rows
        if hs > 0 and ws > 0 and min(hi, hs) > max(lo, 0):
            lims[ci] = (max(lo, 0), min(hi, hs), hs, ws)
    if not lims:
        return []
    q0 = min(_part_rows(model, [ci], r0, r1, pad)[0] for ci, (r0, r1, _, _) in lims.items())
    q1 = max(_part_rows(model, [ci], r0, r1, pad)[1] for ci, (r0, r1, _, _) in lims.items())
    q0, end = max(q0, 0), min(q1 + ph_max - 1, pfeat.shape[0] + 2 * pad)  # padded-map rows to read
    resp = _part_responses(model, list(lims), _padded_rows(pfeat, pad, q0, end)) if end > q0 else {}
    return [_score_rows(model, ci, li, scale, feat, resp, q0, pad, r0, r1, hs, ws)
            for ci, (r0, r1, hs, ws) in lims.items()]


def _part_responses(model: DPMModel, comps: list[int], padded: np.ndarray) -> dict[tuple[int, int], np.ndarray]:
    """Responses of every part filter of ``comps`` on ``padded``, one batched product per filter size."""
    by_shape: dict[tuple[int, ...], list[tuple[int, int]]] = {}
    for ci in comps:
        for p in range(model.components[ci].n_parts):
            by_shape.setdefault(model.components[ci].parts[p].shape, []).append((ci, p))
    resp: dict[tuple[int, int], np.ndarray] = {}
    for keys in by_shape.values():
        resp.update(zip(keys, filter_responses(padded, [model.components[ci].parts[p] for ci, p in keys])))
    return resp


def _score_rows(model: DPMModel, ci: int, li: int, scale: float, feat: np.ndarray,
                resp: dict[tuple[int, int], np.ndarray], q0: int, pad: int, r0: int, r1: int, hs: int, ws: int
                ) -> LevelScores:
    """One component on one level, placements rows ``r0 … r1 − 1`` (the rest −inf)."""
    comp = model.components[ci]
    rh, _ = comp.root_shape
    (root,) = filter_responses(feat[r0: r1 + rh - 1], [comp.root])
    P = comp.n_parts
    total = np.zeros((hs, ws), np.float32)
    dys = np.zeros((P, hs, ws), np.int16)
    dxs = np.zeros((P, hs, ws), np.int16)
    d = np.asarray(comp.deform, np.float32).reshape(P, 4)
    for p in range(P):
        ay, ax = (int(v) + pad for v in comp.anchors[p])
        kernels.part_distance_transform(resp[(ci, p)], q0, ay, ax, d[p, 0], d[p, 1], d[p, 2], d[p, 3],
                                        model.deform_radius, r0, r1, ws, total, dys, dxs, p)
    score = np.full((hs, ws), -np.inf, np.float32)
    score[r0:r1] = root + total[r0:r1] + comp.bias
    return LevelScores(ci, li, scale, score, dys, dxs)


def placement_box(model: DPMModel, comp: Component, scale: float, y: np.ndarray, x: np.ndarray,
                  corrected: bool = True) -> np.ndarray:
    """N×4 boxes ``(x1, y1, x2, y2)`` in original image pixels of root placements ``(y, x)``.

    With ``corrected``, the component's learned ``bbox_offsets`` move the edges.
    """
    rh, rw = comp.root_shape
    cell = model.sbin / scale
    x1 = np.asarray(x, np.float64) * cell
    y1 = np.asarray(y, np.float64) * cell
    w, h = rw * cell, rh * cell
    box = np.stack([x1, y1, x1 + w, y1 + h], axis=-1)
    if corrected:
        box = box + np.asarray(comp.bbox_offsets) * np.array([w, h, w, h])
    return box


def placement_features(model: DPMModel, pyr: Pyramid, ls: LevelScores, y: int, x: int) -> np.ndarray:
    """The latent-SVM feature vector of one placement, laid out like :meth:`Component.to_vector`
    of its component: ``[root features, part features, −(dx, dx², dy, dy²) per part, bias_feature]``."""
    comp = model.components[ls.component]
    _, ri, pi = pyr.root_levels()[ls.level]
    rh, rw = comp.root_shape
    blocks = []
    blocks.append(_window(pyr.feats[ri], y, x, rh, rw).ravel())
    pf = pyr.feats[pi]
    dfeat = np.zeros((comp.n_parts, 4), np.float32)
    for p in range(comp.n_parts):
        dy, dx = int(ls.part_dy[p, y, x]), int(ls.part_dx[p, y, x])
        py = 2 * y + int(comp.anchors[p, 0]) + dy
        px = 2 * x + int(comp.anchors[p, 1]) + dx
        ph, pw = comp.parts.shape[1:3]
        blocks.append(_window(pf, py, px, ph, pw).ravel())
        dfeat[p] = (-dx, -dx * dx, -dy, -dy * dy)
    blocks.append(dfeat.ravel())
    blocks.append(np.array([model.bias_feature], np.float32))
    return np.concatenate(blocks).astype(np.float32)


def _window(feat: np.ndarray, y: int, x: int, h: int, w: int) -> np.ndarray:
    """``feat[y:y+h, x:x+w]`` with zeros where the window leaves the map."""
    out = np.zeros((h, w, feat.shape[2]), np.float32)
    y0, x0 = max(y, 0), max(x, 0)
    y1, x1 = min(y + h, feat.shape[0]), min(x + w, feat.shape[1])
    if y1 > y0 and x1 > x0:
        out[y0 - y: y1 - y, x0 - x: x1 - x] = feat[y0:y1, x0:x1]
    return out
