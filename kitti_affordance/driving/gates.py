"""Gated outputs of the affordance net (``gated: true``, an option beyond the paper): beside the
13 regressions, one *activity* logit per indicator that can be inactive (the 12 but ``angle``) and
one *car-present* logit per ``dist_*`` indicator (a car within :data:`~kitti_affordance.core.indicators.DIST_CAP`).

Why: the paper's net regresses every indicator through its sentinel (to_LL = −9 m when there is no
left-left lane, dist = 75 m when the system is off, 60 m when no car is ahead). Under the Euclidean
loss an uncertain state is estimated at the *mean* of its active value and its sentinel, so every
estimate leans towards the sentinel (docs/results.md: biases of 55–78 % of the MAE). Gated, each
regression is trained only where its truth is a value (``to_*``: active; ``dist_*``: active and a
car present); the state itself is a classification, decoded at probability ½::

    to_X   = regression            if σ(activity) > ½   else sentinel
    dist_X = sentinel (75 m)       if σ(activity) ≤ ½
           = DIST_CAP (60 m)       if σ(car) ≤ ½        (active, no car within the cap)
           = min(regression, 60 m) otherwise

Under Table 1's absolute error this is the conditional median of a two-state mixture (the state
more likely than not, then the value), where the Euclidean mean is neither. The net's output is
``B×(13 + 12 + 5)``: normalised regressions (:func:`~kitti_affordance.core.indicators.normalise`),
then activity logits in :data:`ACT_NAMES` order, then car logits in :data:`CAR_NAMES` order; its
targets have the same layout with 0/1 flags in place of logits.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from kitti_affordance.core.indicators import (
    DIST_CAP,
    INDEX,
    N_INDICATORS,
    NAMES,
    active_mask,
    denormalise,
    inactive_values,
    mirror_normalised,
    mirror_source,
    normalise,
)

ACT_NAMES: tuple[str, ...] = NAMES[1:]
"""Indicators with an activity logit: every one but ``angle`` (always active)."""
CAR_NAMES: tuple[str, ...] = tuple(n for n in NAMES if n.startswith("dist_"))
"""Indicators with a car-present logit: the five gaps."""
N_GATES = len(ACT_NAMES) + len(CAR_NAMES)
GATED_OUT_DIM = N_INDICATORS + N_GATES
CAR_MARGIN_M = 0.01
"""An active gap below ``DIST_CAP − CAR_MARGIN_M`` has a car (the simulator writes exactly DIST_CAP for none)."""

_ACT_COLS = np.array([INDEX[n] for n in ACT_NAMES])
_CAR_COLS = np.array([INDEX[n] for n in CAR_NAMES])
_SENTINEL = inactive_values()


def gate_flags(physical: np.ndarray) -> np.ndarray:
    """N×13 physical indicators → N×17 0/1 flags: activity of :data:`ACT_NAMES`, then car present
    (active and under ``DIST_CAP − CAR_MARGIN_M``) of :data:`CAR_NAMES`."""
    v = np.asarray(physical, dtype=np.float64)
    act = active_mask(v)
    car = act[:, _CAR_COLS] & (v[:, _CAR_COLS] < DIST_CAP - CAR_MARGIN_M)
    return np.concatenate([act[:, _ACT_COLS], car], axis=1).astype(np.float64)


def gated_targets(physical: np.ndarray) -> np.ndarray:
    """N×13 physical indicators → the gated net's N×30 targets (normalised values, then flags)."""
    return np.concatenate([normalise(physical), gate_flags(physical)], axis=1)


def regression_mask(flags: torch.Tensor) -> torch.Tensor:
    """B×17 flags → B×13 weights of the regressions: 1 where the truth is a value (``angle``
    always; ``to_*`` where active; ``dist_*`` where a car is present), else 0."""
    n_act = len(ACT_NAMES)
    mask = torch.ones(flags.shape[0], N_INDICATORS, dtype=flags.dtype, device=flags.device)
    mask[:, torch.as_tensor(_ACT_COLS, device=flags.device)] = flags[:, :n_act]
    mask[:, torch.as_tensor(_CAR_COLS, device=flags.device)] = flags[:, n_act:]
    return mask


class GatedLoss:
    """``regression + gate_weight · BCE``: the regression loss of :mod:`kitti_affordance.training.loop`
    (``euclidean``: ½Σ(p − t)², ``l1``: Σ|p − t|, normalised units) over the indicators whose truth
    is a value (:func:`regression_mask`; the others are zeroed on both sides, so they add nothing),
    the binary cross-entropy summed over the 17 logits; both averaged over the batch.

    ``focus`` (indicator names, an option beyond the paper) weighs those indicators' terms by
    ``focus_weight``: the regression term (``w·|p − t|``, ``½·w·(p − t)²``) and the cross-entropy
    of each logit that decides their state (the activity logit; a ``dist_*``'s car logit too).
    Every other term keeps weight 1, so an empty ``focus`` is the loss above to the bit."""

    def __init__(self, regression: str = "euclidean", gate_weight: float = 0.1,
                 focus: tuple[str, ...] = (), focus_weight: float = 1.0) -> None:
        from kitti_affordance.training.loop import euclidean_loss, l1_loss

        losses = {"euclidean": euclidean_loss, "l1": l1_loss}
        if regression not in losses:
            raise ValueError(f"unknown regression loss {regression!r}; known: {', '.join(losses)}")
        unknown = sorted(set(focus) - set(NAMES))
        if unknown:
            raise ValueError(f"unknown indicator(s) in focus: {', '.join(unknown)}; known: {', '.join(NAMES)}")
        self.regression, self.gate_weight = losses[regression], gate_weight
        self.reg_scale, self.gate_scale = focus_scales(focus, focus_weight, squared=regression == "euclidean")

    def __call__(self, pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        pred, target = pred.float(), target.float()
        mask = regression_mask(target[:, N_INDICATORS:])
        if self.reg_scale is not None:
            mask = mask * self.reg_scale.to(mask.device)
        reg = self.regression(pred[:, :N_INDICATORS] * mask, target[:, :N_INDICATORS] * mask)
        bce = nn.functional.binary_cross_entropy_with_logits(pred[:, N_INDICATORS:], target[:, N_INDICATORS:],
                                                             reduction="none")
        if self.gate_scale is not None:
            bce = bce * self.gate_scale.to(bce.device)
        return reg + self.gate_weight * bce.sum(dim=1).mean()


def focus_scales(focus: tuple[str, ...], weight: float, *, squared: bool) -> tuple[torch.Tensor | None, torch.Tensor | None]:
    """The factors :class:`GatedLoss` multiplies into (13 regressions, 17 logits) for ``focus``
    at ``weight``, or ``(None, None)`` with nothing to weigh. The regressions are scaled on both
    sides of the loss, so under the Euclidean loss (``squared``) the factor is √weight."""
    if not focus or weight == 1.0:
        return None, None
    reg = torch.ones(N_INDICATORS)
    reg[[INDEX[n] for n in focus]] = float(np.sqrt(weight)) if squared else float(weight)
    gate = torch.ones(N_GATES)
    gate[[k for k, n in enumerate(ACT_NAMES) if n in focus]] = weight
    gate[[len(ACT_NAMES) + k for k, n in enumerate(CAR_NAMES) if n in focus]] = weight
    return reg, gate


def _mirror_order(names: tuple[str, ...]) -> np.ndarray:
    """Position in ``names`` of the indicator each one is read from in the mirrored image."""
    return np.array([names.index(mirror_source(n)) for n in names])


_ACT_FROM = _mirror_order(ACT_NAMES)
_CAR_FROM = _mirror_order(CAR_NAMES)


def mirror_outputs(out: np.ndarray) -> np.ndarray:
    """An affordance net's raw outputs (N×13 normalised regressions, or N×30 with the gated
    logits) on a horizontally flipped frame → the outputs of the frame itself: regressions by
    :func:`~kitti_affordance.core.indicators.mirror_normalised`, each logit taken from its
    mirrored indicator's (``toMarking_LL``'s activity from ``toMarking_RR``'s, ``dist_L``'s car
    from ``dist_R``'s …). Its own inverse."""
    out = np.asarray(out, dtype=np.float64)
    reg = mirror_normalised(out[:, :N_INDICATORS])
    if out.shape[1] == N_INDICATORS:
        return reg
    n_act = len(ACT_NAMES)
    act, car = out[:, N_INDICATORS:N_INDICATORS + n_act], out[:, N_INDICATORS + n_act:]
    return np.concatenate([reg, act[:, _ACT_FROM], car[:, _CAR_FROM]], axis=1)


def decode_gated(out: np.ndarray) -> np.ndarray:
    """The gated net's N×30 outputs (or its N×30 targets: a flag of 1 reads as
    a positive logit) → N×13 physical indicators (rad / m), by the rule in this module's docstring."""
    out = np.asarray(out, dtype=np.float64)
    values = denormalise(out[:, :N_INDICATORS])
    act, car = out[:, N_INDICATORS:N_INDICATORS + len(ACT_NAMES)] > 0, out[:, N_INDICATORS + len(ACT_NAMES):] > 0
    dist = values[:, _CAR_COLS]
    values[:, _CAR_COLS] = np.where(car, np.minimum(dist, DIST_CAP), DIST_CAP)
    values[:, _ACT_COLS] = np.where(act, values[:, _ACT_COLS], _SENTINEL[_ACT_COLS])
    return values
