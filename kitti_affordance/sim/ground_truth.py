"""The 13 affordance indicators computed from the simulator's ground truth.

Definitions, signs, sentinels and ranges are in :mod:`kitti_affordance.core.indicators` and
docs/driving.md. Geometry in road Frenet coordinates (``s`` along the right road edge, ``d``
positive to the left, m); lane ``i`` spans ``[i·W, (i+1)·W]``, marking ``k`` lies at ``k·W``.

- in-lane system: active while the host centre is on the road and at least ``IN_LANE_MIN`` from
  every marking; the current lane is the one holding the host centre;
- on-marking system: active while the nearest marking is within ``ON_MARKING_MAX``; ``M`` is
  that marking, ``L``/``R`` its neighbours (inactive beyond the road edges);
- a car is "in" a lane when its lateral extent overlaps that lane by more than ``occupy_m`` or
  its centre is in it; it precedes the host when its centre is ahead of the host's centre; its
  distance is the bumper-to-bumper gap along the host's lateral offset (≥ 0), capped at
  ``DIST_CAP``.
"""

from __future__ import annotations

import math

import numpy as np

from kitti_affordance.core.indicators import DIST_CAP, IN_LANE_MIN, INDEX, ON_MARKING_MAX, inactive_values
from kitti_affordance.sim.kernels import _occupy_row, lane_gaps_kernel


def lane_gaps(n_lanes: int, lane_width: float, host_s: float, host_d: float, host_length: float,
              cars_s: np.ndarray, cars_d: np.ndarray, cars_length: np.ndarray,
              cars_width: np.ndarray, kappa: float = 0.0, occupy_m: float = 0.3) -> np.ndarray:
    """Gap (m) to the nearest preceding car in each lane (``n_lanes``,), ``DIST_CAP`` when none.

    The gap is bumper to bumper along the host's line, ``max((s_car − s_host)·(1 − κ·d_host)
    − (l_car + l_host)/2, 0)``; a car counts in every lane it occupies (compiled loop:
    :func:`kitti_affordance.sim.kernels.lane_gaps_kernel`).
    """
    as_f64 = lambda x: np.ascontiguousarray(x, dtype=np.float64)  # noqa: E731
    return lane_gaps_kernel(int(n_lanes), float(lane_width), float(host_s), float(host_d),
                            float(host_length), as_f64(cars_s), as_f64(cars_d), as_f64(cars_length),
                            as_f64(cars_width), float(kappa), float(occupy_m), float(DIST_CAP))


def compute_indicators(n_lanes: int, lane_width: float, host_s: float, host_d: float,
                       host_theta: float, host_length: float, cars_s: np.ndarray,
                       cars_d: np.ndarray, cars_length: np.ndarray, cars_width: np.ndarray,
                       kappa: float = 0.0) -> np.ndarray:
    """The 13 indicators (physical units, order of ``indicators.NAMES``) for one host.

    ``host_theta``: host heading − road heading (rad, + left); ``kappa``: reference-line
    curvature at the host (1/m), used only to measure gaps along the host's line.
    """
    W, n = float(lane_width), int(n_lanes)
    out = inactive_values()
    out[INDEX["angle"]] = -float(host_theta)
    gaps = lane_gaps(n, W, host_s, host_d, host_length, cars_s, cars_d, cars_length,
                     cars_width, kappa)
    k_near = min(max(round(host_d / W), 0), n)  # round(): half to even, as np.rint
    to_near = abs(host_d - k_near * W)
    if 0.0 <= host_d <= n * W and to_near >= IN_LANE_MIN:
        i = min(max(math.floor(host_d / W), 0), n - 1)
        out[INDEX["toMarking_ML"]] = host_d - (i + 1) * W
        out[INDEX["toMarking_MR"]] = host_d - i * W
        out[INDEX["dist_MM"]] = gaps[i]
        if i + 1 < n:
            out[INDEX["toMarking_LL"]] = host_d - (i + 2) * W
            out[INDEX["dist_LL"]] = gaps[i + 1]
        if i - 1 >= 0:
            out[INDEX["toMarking_RR"]] = host_d - (i - 1) * W
            out[INDEX["dist_RR"]] = gaps[i - 1]
    if to_near <= ON_MARKING_MAX:
        out[INDEX["toMarking_M"]] = host_d - k_near * W
        if k_near + 1 <= n:
            out[INDEX["toMarking_L"]] = host_d - (k_near + 1) * W
        if k_near - 1 >= 0:
            out[INDEX["toMarking_R"]] = host_d - (k_near - 1) * W
        if k_near < n:  # lane left of marking k is lane k
            out[INDEX["dist_L"]] = gaps[k_near]
        if k_near > 0:
            out[INDEX["dist_R"]] = gaps[k_near - 1]
    return out


def lanes_occupied_alongside(n_lanes: int, lane_width: float, host_s: float, host_d: float,
                             host_length: float, cars_s: np.ndarray, cars_d: np.ndarray,
                             cars_length: np.ndarray, cars_width: np.ndarray, behind_m: float,
                             ahead_m: float, occupy_m: float = 0.3) -> tuple[bool, bool]:
    """(left, right): whether a car occupies the lane left / right of the host's lane beside it —
    a blind-spot sensor's answer, not one of the paper's indicators (docs/driving.md).

    Beside means the car's extent along the road ``[s − l/2, s + l/2]`` overlaps the zone
    ``[host_s − host_length/2 − behind_m, host_s + host_length/2 + ahead_m]`` (m, road ``s``);
    a car occupies a lane as for :func:`lane_gaps` (lateral overlap > ``occupy_m``, or its
    centre in it). The host's lane is the one holding its centre; a lane beyond the road edge is
    never occupied. Road frame: ``d`` positive to the left, lane ``i`` spans ``[i·W, (i+1)·W]``::

              left lane  (i+1)  ░░░[car]░░░        ← zone: behind_m | host | ahead_m
        ────────────────────────────────────────
              host lane   (i)    ←behind [HOST] ahead→
        ────────────────────────────────────────
              right lane (i−1)
    """
    s, half_l = np.asarray(cars_s, np.float64), 0.5 * np.asarray(cars_length, np.float64)
    beside = ((s + half_l > host_s - 0.5 * host_length - behind_m)
              & (s - half_l < host_s + 0.5 * host_length + ahead_m))
    occupied = np.zeros(int(n_lanes), np.bool_)
    row = np.zeros(int(n_lanes), np.bool_)
    for i in np.flatnonzero(beside):  # the few cars beside; the lane rule of the gaps (kernels._occupy_row)
        _occupy_row(float(cars_d[i]), float(cars_width[i]), float(lane_width), int(n_lanes), float(occupy_m), row)
        occupied |= row
    lane = math.floor(host_d / lane_width)
    side = lambda k: bool(0 <= k < n_lanes and occupied[k])  # noqa: E731
    return side(lane + 1), side(lane - 1)
