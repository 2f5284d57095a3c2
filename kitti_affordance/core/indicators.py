"""The 13 affordance indicators of DeepDriving: names, units, inactive encoding, normalisation.

Shared by ``sim/ground_truth.py`` (which computes them from the simulator's ground truth),
``driving/controller.py`` (which drives from them) and the affordance ConvNet (which estimates them), so
that none of these has to import another.

Conventions (see docs/driving.md):
- ``angle`` (rad) = road tangent heading − host heading, so positive means the host must turn
  left (counter-clockwise) to align with the road; ``angle`` is always active.
- ``toMarking_*`` (m) are lateral offsets of a lane marking from the host's centre, measured
  across the road, **positive to the right** (like the host frame's ``x``). Markings to the
  left are negative.
- ``dist_*`` (m) are bumper-to-bumper gaps along the road from the host's front to the rear of
  the preceding car in that lane; no car within :data:`DIST_CAP` gives ``DIST_CAP``.
- An inactive indicator holds its sentinel :attr:`Indicator.inactive`, placed outside the
  values it can take when active; :func:`active_mask` tells them apart with a threshold half-way
  between the active range and the sentinel, so noisy estimates decode the same way.
- Normalisation maps ``[lo, hi]`` of each indicator linearly onto ``[0.1, 0.9]`` (the paper's
  choice); sentinels sit at one end of that range.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DIST_CAP = 60.0
"""Gap (m) reported when no car is ahead within this distance."""
DIST_INACTIVE = 75.0
"""Gap (m) encoding an inactive car-distance indicator (missing lane or inactive system)."""
IN_LANE_MIN = 0.6
"""In-lane system active while the host centre is at least this far (m) from every marking."""
ON_MARKING_MAX = 1.2
"""On-marking system active while the nearest marking is at most this far (m) from the host centre."""


@dataclass(frozen=True)
class Indicator:
    """One indicator: name, normalisation range ``[lo, hi]`` (physical unit), sentinel, threshold."""

    name: str
    unit: str
    lo: float
    hi: float
    inactive: float | None  # None: always active (angle)
    threshold: float | None  # |value| beyond this (on the sentinel's side) → inactive


INDICATORS: tuple[Indicator, ...] = (
    Indicator("angle", "rad", -0.5, 0.5, None, None),
    Indicator("toMarking_LL", "m", -9.0, -3.0, -9.0, -8.2),
    Indicator("toMarking_ML", "m", -5.0, 0.0, -5.0, -4.2),
    Indicator("toMarking_MR", "m", 0.0, 5.0, 5.0, 4.2),
    Indicator("toMarking_RR", "m", 3.0, 9.0, 9.0, 8.2),
    Indicator("dist_LL", "m", 0.0, 75.0, DIST_INACTIVE, 67.5),
    Indicator("dist_MM", "m", 0.0, 75.0, DIST_INACTIVE, 67.5),
    Indicator("dist_RR", "m", 0.0, 75.0, DIST_INACTIVE, 67.5),
    Indicator("toMarking_L", "m", -7.0, -1.5, -7.0, -6.1),
    Indicator("toMarking_M", "m", -3.0, 3.0, 3.0, 2.1),
    Indicator("toMarking_R", "m", 1.5, 7.0, 7.0, 6.1),
    Indicator("dist_L", "m", 0.0, 75.0, DIST_INACTIVE, 67.5),
    Indicator("dist_R", "m", 0.0, 75.0, DIST_INACTIVE, 67.5),
)
NAMES: tuple[str, ...] = tuple(i.name for i in INDICATORS)
INDEX: dict[str, int] = {n: k for k, n in enumerate(NAMES)}
N_INDICATORS = len(INDICATORS)
IN_LANE = ("toMarking_LL", "toMarking_ML", "toMarking_MR", "toMarking_RR", "dist_LL", "dist_MM", "dist_RR")
ON_MARKING = ("toMarking_L", "toMarking_M", "toMarking_R", "dist_L", "dist_R")

_LO = np.array([i.lo for i in INDICATORS])
_HI = np.array([i.hi for i in INDICATORS])
_SENT = np.array([np.nan if i.inactive is None else i.inactive for i in INDICATORS])
_THR = np.array([np.nan if i.threshold is None else i.threshold for i in INDICATORS])


_INACTIVE = np.nan_to_num(_SENT, nan=0.0)  # built once: called per control step
_ALWAYS = np.isnan(_SENT)  # angle: no sentinel, always active
_THR0 = np.nan_to_num(_THR, nan=0.0)
_SENT_BELOW = np.nan_to_num(_SENT, nan=0.0) < _THR0  # the sentinel lies below the threshold


def inactive_values() -> np.ndarray:
    """The 13 sentinels (``angle`` → 0), physical units: a vector with every system inactive."""
    return _INACTIVE.copy()


def normalise(values: np.ndarray) -> np.ndarray:
    """Physical indicator values (…×13) → the ConvNet's targets in ``[0.1, 0.9]`` (clipped)."""
    v = np.asarray(values, dtype=np.float64)
    return np.clip(0.1 + 0.8 * (v - _LO) / (_HI - _LO), 0.1, 0.9)


def denormalise(values01: np.ndarray) -> np.ndarray:
    """Inverse of :func:`normalise`: ConvNet outputs (…×13, ``[0.1, 0.9]``) → physical units."""
    v = np.asarray(values01, dtype=np.float64)
    return _LO + (v - 0.1) / 0.8 * (_HI - _LO)


def active_mask(values: np.ndarray) -> np.ndarray:
    """Boolean …×13: which indicators are active (beyond the threshold towards the sentinel → not)."""
    v = np.asarray(values, dtype=np.float64)
    beyond = np.where(_SENT_BELOW, v <= _THR0, v >= _THR0)
    return ~beyond | _ALWAYS


# the indicator each one is read from in the mirrored image, and its sign there
_MIRROR_FROM = np.array([INDEX[n] for n in (
    "angle", "toMarking_RR", "toMarking_MR", "toMarking_ML", "toMarking_LL", "dist_RR", "dist_MM", "dist_LL",
    "toMarking_R", "toMarking_M", "toMarking_L", "dist_R", "dist_L")])
_MIRROR_SIGN = np.array([-1.0, -1, -1, -1, -1, 1, 1, 1, -1, -1, -1, 1, 1])


# a mirrored pair's normalisation ranges are mirrored too (lo = −hi of its source where the sign
# flips, equal where it does not), so a normalised value maps by n → 1 − n or n → n, no clipping
assert np.allclose(np.where(_MIRROR_SIGN < 0, -_HI[_MIRROR_FROM], _LO[_MIRROR_FROM]), _LO)


def mirror_source(name: str) -> str:
    """The indicator that ``name`` is read from in the horizontally flipped image (``toMarking_LL``
    → ``toMarking_RR``, ``dist_MM`` → itself)."""
    return NAMES[_MIRROR_FROM[INDEX[name]]]


def mirror_normalised(values01: np.ndarray) -> np.ndarray:
    """The ConvNet's normalised regressions (…×13, :func:`normalise` units, any value) of the
    horizontally flipped image, each read as a value (no sentinel rule: the gated net's state
    comes from its logits): ``n_i ← 1 − n_from(i)`` where :func:`mirror` negates, else ``n_from(i)``."""
    v = np.asarray(values01, dtype=np.float64)[..., _MIRROR_FROM]
    return np.where(_MIRROR_SIGN < 0, 1.0 - v, v)


def mirror(values: np.ndarray) -> np.ndarray:
    """The indicators (…×13, physical units) of the horizontally flipped image.

    A flip about the principal point's column, with the camera on the host's centreline and
    level (the simulator's ``torcs`` camera: ``cx = (W − 1)/2``, ``left = 0``), is the image of
    the world mirrored across the host's axis: lateral offsets change sign, left and right swap,
    gaps stay::

        angle → −angle            toMarking_LL ↔ −toMarking_RR    dist_LL ↔ dist_RR
        toMarking_ML ↔ −toMarking_MR    toMarking_M → −toMarking_M    dist_MM → dist_MM
        toMarking_L ↔ −toMarking_R      dist_L ↔ dist_R

    An indicator read from an inactive one takes its own sentinel (``toMarking_M``'s is +3
    on both sides, so it is not negated). Gaps are measured along the host's line, which the
    mirror keeps, so they are exact on curves too.
    """
    v = np.asarray(values, dtype=np.float64)
    src = v[..., _MIRROR_FROM]
    return np.where(active_mask(v)[..., _MIRROR_FROM], src * _MIRROR_SIGN, _INACTIVE)
