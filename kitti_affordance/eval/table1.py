"""Table 1 / Table 3 of the paper: mean absolute error per affordance indicator (rad / m).

Scored as the paper does (docs/other_baselines.md): an indicator counts on a sample only where its
true value is active; ``dist_*`` only where the true distance lies in [2, 50] m.
"""

from __future__ import annotations

import numpy as np

from kitti_affordance.core.indicators import INDEX, NAMES, active_mask

SHORT = {n: n.replace("toMarking_", "to_") for n in NAMES}
DIST_SCORED_M = (2.0, 50.0)
"""True distances (m) over which a ``dist_*`` indicator is scored (the paper's Table 1)."""
PAPER_CONVNET_MAE: dict[str, float] = dict(zip(NAMES, (
    0.033, 0.188, 0.155, 0.159, 0.183, 5.085, 4.738, 7.983, 0.316, 0.308, 0.294, 8.784, 10.740)))
"""The paper's Table 1 row "ConvNet full" (rad / m), the aim of issue 17."""
CLOSE_GAP_M = 15.0
"""True gaps (m) at or under which :func:`error_breakdown` reports a ``dist_*`` bias apart."""


def scored_samples(truth: np.ndarray, act: np.ndarray, n: str) -> np.ndarray:
    """Samples on which indicator ``n`` is scored: true value active (``dist_*``: in [2, 50] m)."""
    j = INDEX[n]
    keep = act[:, j].copy()
    if n.startswith("dist_"):
        keep &= (truth[:, j] >= DIST_SCORED_M[0]) & (truth[:, j] <= DIST_SCORED_M[1])
    return keep


def table_mae(pred: np.ndarray, truth: np.ndarray, names: tuple[str, ...] = NAMES) -> dict[str, dict[str, float]]:
    """Per indicator ``{"mae", "n"}`` (rad / m) over samples with an active true value
    (``dist_*``: true value in [2, 50] m); N×13 physical arrays; ``mae`` None when ``n`` is 0."""
    pred, truth = np.asarray(pred, np.float64), np.asarray(truth, np.float64)
    act = active_mask(truth)
    out = {}
    for n in names:
        j, keep = INDEX[n], scored_samples(truth, act, n)
        err = np.abs(pred[keep, j] - truth[keep, j])
        out[n] = {"mae": float(err.mean()) if len(err) else None, "n": int(keep.sum())}
    return out


def paper_ratio(pred: np.ndarray, truth: np.ndarray) -> float:
    """Mean over the 13 indicators of :func:`table_mae` ÷ :data:`PAPER_CONVNET_MAE` (1.0: the
    paper's ConvNet on average; lower is better); an indicator with no scored sample is left out."""
    table = table_mae(pred, truth)
    ratios = [table[n]["mae"] / PAPER_CONVNET_MAE[n] for n in NAMES if table[n]["mae"] is not None]
    return float(np.mean(ratios)) if ratios else float("nan")


def _mean(x: np.ndarray) -> float | None:
    return float(x.mean()) if len(x) else None


def error_breakdown(pred: np.ndarray, truth: np.ndarray, names: tuple[str, ...] = NAMES) -> dict[str, dict]:
    """Where each indicator's Table 1 error comes from (N×13 physical arrays; rad / m).

    Over the samples :func:`table_mae` scores, per indicator:

    - ``n``, ``mae``, ``median`` (of the absolute errors), ``bias`` (mean of estimate − truth);
    - ``missed``: the share of them whose estimate decodes as *inactive*
      (:func:`~kitti_affordance.core.indicators.active_mask`: the net says "no marking / no car"
      where there is one), ``missed_error_share`` the share of the summed error they give and
      ``mae_read_active`` the MAE of the others;
    - ``false_active``: of the samples whose true value is inactive (``n_inactive``), the share
      read as active (not in Table 1, but the controller acts on them);
    - ``dist_*`` only: ``close_n`` and ``close_bias``, the scored samples with a true gap
      ≤ :data:`CLOSE_GAP_M` and their mean estimate − truth (a gap read long there is a late brake).

    Shares and means are None where they have no samples."""
    pred, truth = np.asarray(pred, np.float64), np.asarray(truth, np.float64)
    act_true, act_pred = active_mask(truth), active_mask(pred)
    out: dict[str, dict] = {}
    for n in names:
        j, keep = INDEX[n], scored_samples(truth, act_true, n)
        signed = pred[keep, j] - truth[keep, j]
        err, missed = np.abs(signed), ~act_pred[keep, j]
        inactive = ~act_true[:, j]
        row = {"n": int(keep.sum()), "mae": _mean(err), "median": float(np.median(err)) if len(err) else None,
               "bias": _mean(signed), "missed": _mean(missed),
               "missed_error_share": float(err[missed].sum() / err.sum()) if err.sum() > 0 else None,
               "mae_read_active": _mean(err[~missed]), "n_inactive": int(inactive.sum()),
               "false_active": _mean(act_pred[inactive, j])}
        if n.startswith("dist_"):
            close = truth[keep, j] <= CLOSE_GAP_M
            row.update(close_n=int(close.sum()), close_bias=_mean(signed[close]))
        out[n] = row
    return out


STATE_EDGES_M = tuple(round(0.6 + 0.05 * k, 2) for k in range(25))
"""Bins (m, 0.6–1.8) of the host centre's distance to its nearest marking in :func:`on_marking_state`."""


def nearest_marking_m(truth: np.ndarray) -> np.ndarray:
    """N×13 true indicators → N distances (m) from the host centre to its nearest lane marking:
    ``|to_M|`` where the on-marking system is active, else ``min(|to_ML|, |to_MR|)`` of the
    in-lane system (one of the two is always active; docs/driving.md)."""
    truth = np.asarray(truth, np.float64)
    act = active_mask(truth)
    in_lane = np.minimum(np.abs(truth[:, INDEX["toMarking_ML"]]), np.abs(truth[:, INDEX["toMarking_MR"]]))
    return np.where(act[:, INDEX["toMarking_M"]], np.abs(truth[:, INDEX["toMarking_M"]]), in_lane)


def on_marking_state(pred: np.ndarray, truth: np.ndarray, edges: tuple[float, ...] = STATE_EDGES_M) -> list[dict]:
    """How the on-marking system's state is read against the host's true distance to its nearest
    marking (N×13 physical arrays): per bin ``[lo, hi)`` of :func:`nearest_marking_m`, ``n`` and
    the shares ``true_active`` (the truth's state: active up to ``ON_MARKING_MAX``, 1.2 m) and
    ``read_active`` (the estimate's ``to_M`` decodes as active). A sharp reader steps from 1 to 0
    at 1.2 m; the width of its step is where to_L / to_M / to_R's missed samples come from."""
    pred, truth = np.asarray(pred, np.float64), np.asarray(truth, np.float64)
    d = nearest_marking_m(truth)
    true_on, read_on = active_mask(truth)[:, INDEX["toMarking_M"]], active_mask(pred)[:, INDEX["toMarking_M"]]
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (d >= lo) & (d < hi)
        rows.append({"lo": lo, "hi": hi, "n": int(m.sum()), "true_active": _mean(true_on[m]),
                     "read_active": _mean(read_on[m])})
    return rows


def format_breakdown(rows: dict[str, dict]) -> list[str]:
    """:func:`error_breakdown` as text lines, one per indicator (shares in %)."""
    def f(v: float | None, fmt: str, scale: float = 1.0) -> str:
        return "–" if v is None else format(scale * v, fmt)

    lines = [f"{'indicator':<9} {'n':>6} {'mae':>7} {'median':>7} {'bias':>7} {'missed%':>7} "
             f"{'err%':>6} {'mae_act':>7} {'false%':>6} {'close_bias':>10}"]
    for n, r in rows.items():
        lines.append(f"{SHORT[n]:<9} {r['n']:>6} {f(r['mae'], '.3f'):>7} {f(r['median'], '.3f'):>7} "
                     f"{f(r['bias'], '+.3f'):>7} {f(r['missed'], '.1f', 100):>7} {f(r['missed_error_share'], '.1f', 100):>6} "
                     f"{f(r['mae_read_active'], '.3f'):>7} {f(r['false_active'], '.1f', 100):>6} "
                     f"{f(r.get('close_bias'), '+.3f'):>10}")
    return lines


def format_row(method: str, mae: dict[str, dict[str, float]]) -> str:
    """One Table 1 / Table 3 row: ``method | v | v …`` (3 decimals), columns in ``mae``'s order."""
    return " | ".join([f"{method:<13}"] + ["–" if v["mae"] is None else f"{v['mae']:.3f}" for v in mae.values()])


def format_header(names: tuple[str, ...]) -> str:
    return " | ".join([f"{'method':<13}"] + [SHORT[n] for n in names])
