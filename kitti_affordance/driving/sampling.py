"""Training frames near the indicator systems' state steps drawn more often (an option beyond the
paper): the frames where the gated net's state logits decide between a value and a sentinel.

The in-lane system is active while the host centre is at least ``IN_LANE_MIN`` (0.6 m) from every
marking, the on-marking one while its nearest marking is at most ``ON_MARKING_MAX`` (1.2 m) away
(:mod:`kitti_affordance.sim.ground_truth`). A frame whose nearest-marking distance ``m`` lies within
``band_m`` of either step weighs ``weight``, every other frame 1::

    marking            host centre                       lane centre
       |<-- m -->|          ·                                 |
       0        0.6 ------------------ 1.2                ~1.75 m (half a lane)
            [0.6 ± band]          [1.2 ± band]    ← weight; 1 elsewhere
"""

from __future__ import annotations

import numpy as np

from kitti_affordance.core.indicators import IN_LANE_MIN, ON_MARKING_MAX
from kitti_affordance.eval.table1 import nearest_marking_m


def boundary_weights(physical: np.ndarray, weight: float, band_m: float) -> np.ndarray:
    """N×13 true indicators → (N,) sampling weights: ``weight`` where the nearest marking is within
    ``band_m`` (m) of 0.6 or 1.2 m (:func:`kitti_affordance.eval.table1.nearest_marking_m`), 1 elsewhere."""
    m = nearest_marking_m(physical)
    near = (np.abs(m - IN_LANE_MIN) <= band_m) | (np.abs(m - ON_MARKING_MAX) <= band_m)
    return np.where(near, float(weight), 1.0)
