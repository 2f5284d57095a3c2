"""Frames near the state steps (driving/sampling.py): the nearest marking's distance it reads
(eval.table1.nearest_marking_m) and the draw weights, worked by hand on indicators the simulator's ground truth computes for known positions."""

from __future__ import annotations

import numpy as np
import pytest

from kitti_affordance.core.indicators import mirror
from kitti_affordance.driving.sampling import boundary_weights
from kitti_affordance.eval.table1 import nearest_marking_m
from kitti_affordance.sim.ground_truth import compute_indicators

W = 3.5  # lane width (m); markings of the 3-lane road at d = 0, 3.5, 7.0, 10.5 (d positive to the left)
NO_CARS = (np.zeros(0),) * 4
# host centre d (m) -> its distance to the nearest marking, by hand
BY_HAND = {1.75: 1.75, 0.5: 0.5, 4.5: 1.0, 5.25: 1.75, 2.6: 0.9, 8.2: 1.2, 9.35: 1.15, 4.0: 0.5, -0.7: 0.7}


def _rows(ds: list[float]) -> np.ndarray:
    return np.stack([compute_indicators(3, W, 100.0, d, 0.0, 4.5, *NO_CARS) for d in ds])


def test_nearest_marking_from_either_system():
    ds = list(BY_HAND)
    got = nearest_marking_m(_rows(ds))
    assert got == pytest.approx([BY_HAND[d] for d in ds], abs=1e-9)


def test_off_the_road_beyond_both_systems_reads_the_in_lane_sentinels_far_from_any_step():
    # 2.0 m right of the right edge: no lane holds the centre, no marking within 1.2 m; both systems
    # are off, so the reading is min(|-5|, |5|) m of the in-lane sentinels: weight 1 at any band under 3.8 m
    assert nearest_marking_m(_rows([-2.0])) == pytest.approx([5.0])
    assert boundary_weights(_rows([-2.0]), 3.0, 3.7).tolist() == [1.0]


def test_a_mirrored_frame_has_the_same_nearest_marking():
    rows = _rows(list(BY_HAND))
    assert nearest_marking_m(mirror(rows)) == pytest.approx(nearest_marking_m(rows), abs=1e-9)


def test_weights_mark_the_bands_round_both_steps():
    # nearest 0.5 (|0.5 - 0.6| = 0.1), 1.3 (0.1 past 1.2), 1.1: in a 0.15 m band; 1.0 (0.2 short of
    # 1.2), 0.9 (0.3 past 0.6), 1.75 (lane centre) and off the road: weight 1
    ds = [0.5, 3.5 + 1.3, 3.5 - 1.1, 4.5, 2.6, 1.75, -2.0]
    assert boundary_weights(_rows(ds), 3.0, 0.15).tolist() == [3.0, 3.0, 3.0, 1.0, 1.0, 1.0, 1.0]
    assert boundary_weights(_rows(ds), 3.0, 0.25).tolist() == [3.0, 3.0, 3.0, 3.0, 1.0, 1.0, 1.0]  # 0.9: 0.3 from both
