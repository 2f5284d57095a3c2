"""How much a Table 1 row would move on other roads: a bootstrap over whole roads.

Frames of one road share its asphalt, paint wear, light and traffic, so they are not independent
samples; the split's roads are. :func:`road_bootstrap` draws ``resamples`` sets of R roads with
replacement from the R roads of the split (each drawn road brings all its frames) and scores each set
as :func:`~kitti_affordance.eval.table1.table_mae` does. With S[r, j] the sum of road r's absolute
errors on indicator j over its scored samples and C[r, j] their number, a resample that draws road r
W[b, r] times has

    MAE[b, j] = Σ_r W[b, r] S[r, j] / Σ_r W[b, r] C[r, j],

so the whole bootstrap is two matrix products (B×R by R×13). Reported per indicator: the central
``level`` interval of MAE[b, j] and the share of resamples at or under the aim (the paper's ConvNet).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from kitti_affordance.core.indicators import INDEX, NAMES, active_mask
from kitti_affordance.eval.table1 import PAPER_CONVNET_MAE, SHORT, scored_samples


def road_sums(pred: np.ndarray, truth: np.ndarray, roads: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per road the sum of absolute errors and the number of scored samples of every indicator.

    Args:
        pred, truth: N×13 physical indicators (rad / m), scored as :func:`table_mae` scores them.
        roads: N road ids (the ``episode`` column of a ``collect_driving`` set).

    Returns:
        ``(ids, S, C)``: the R distinct road ids, S (R×13, rad / m) and C (R×13 counts).
    """
    pred, truth = np.asarray(pred, np.float64), np.asarray(truth, np.float64)
    ids, road_of = np.unique(np.asarray(roads), return_inverse=True)
    act = active_mask(truth)
    sums, counts = np.zeros((len(ids), len(NAMES))), np.zeros((len(ids), len(NAMES)))
    for n in NAMES:
        j, keep = INDEX[n], scored_samples(truth, act, n)
        np.add.at(sums[:, j], road_of[keep], np.abs(pred[keep, j] - truth[keep, j]))
        np.add.at(counts[:, j], road_of[keep], 1.0)
    return ids, sums, counts


def road_bootstrap(pred: np.ndarray, truth: np.ndarray, roads: np.ndarray, resamples: int = 2000,
                   seed: int = 0, level: float = 0.90,
                   aim: dict[str, float] = PAPER_CONVNET_MAE) -> dict[str, Any]:
    """Bootstrap over whole roads of the Table 1 MAE of ``pred`` (N×13) against ``truth`` (N×13).

    Returns:
        ``{"roads", "resamples", "seed", "level", "indicators", "all_at_or_under_aim",
        "mean_ratio"}``: ``indicators`` per name ``{"lo", "hi", "at_or_under_aim"}`` (rad / m: the
        interval's ends; the share of resamples whose MAE is at or under ``aim``), ``all_at_or_under_aim``
        the share of resamples with every indicator there, ``mean_ratio`` ``{"lo", "hi"}`` of the mean
        of MAE ÷ aim over the indicators it scores. A resample without a scored sample of an indicator
        counts as not at the aim; an indicator the split never scores has ``lo`` = ``hi`` = None.
    """
    ids, sums, counts = road_sums(pred, truth, roads)
    rng = np.random.default_rng(seed)
    draws = rng.multinomial(len(ids), np.full(len(ids), 1.0 / len(ids)), size=resamples).astype(np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        mae = (draws @ sums) / (draws @ counts)  # B×13; NaN where a resample scored nothing
    goal = np.array([aim[n] for n in NAMES])
    under = np.nan_to_num(mae, nan=np.inf) <= goal
    tail = 100.0 * (1.0 - level) / 2.0
    ends = [[float(e) for e in np.nanpercentile(mae[:, j], [tail, 100.0 - tail])] if counts[:, j].any()
            else [None, None] for j in range(len(NAMES))]  # an indicator the split never scores has no interval
    ratio = np.nanmean(mae / goal, axis=1)  # angle is scored on every sample: never an empty row
    return {"roads": int(len(ids)), "resamples": int(resamples), "seed": int(seed), "level": float(level),
            "indicators": {n: {"lo": ends[j][0], "hi": ends[j][1], "at_or_under_aim": float(under[:, j].mean())}
                           for j, n in enumerate(NAMES)},
            "all_at_or_under_aim": float(under.all(axis=1).mean()),
            "mean_ratio": dict(zip(("lo", "hi"), map(float, np.percentile(ratio, [tail, 100.0 - tail]))))}


def format_bootstrap(boot: dict[str, Any], aim: dict[str, float] = PAPER_CONVNET_MAE) -> list[str]:
    """Printed lines: one per indicator (interval in rad / m and as multiples of ``aim``, share at or
    under it), then the whole row's."""
    pct = round(100 * boot["level"])
    lines = [f"{pct} % interval over roads ({boot['resamples']} resamples of the split's {boot['roads']} roads, "
             f"seed {boot['seed']}), as x the paper's ConvNet; share of resamples at or under it"]
    for n, b in boot["indicators"].items():
        span = (f"[{b['lo']:.3f}, {b['hi']:.3f}] = [{b['lo'] / aim[n]:.3f}, {b['hi'] / aim[n]:.3f}]x"
                if b["lo"] is not None else "(never scored)")
        lines.append(f"  {SHORT[n]:8s} {span}  {b['at_or_under_aim']:.3f}")
    m = boot["mean_ratio"]
    lines.append(f"  all 13 at or under: {boot['all_at_or_under_aim']:.3f}; mean ratio [{m['lo']:.3f}, {m['hi']:.3f}]")
    return lines
