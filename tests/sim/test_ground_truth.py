"""The 13 indicators on constructed scenes, worked out by hand (3.6 m lanes unless said)."""

import numpy as np
import pytest

from kitti_affordance.core.indicators import (
    DIST_CAP,
    INDEX,
    NAMES,
    active_mask,
    denormalise,
    inactive_values,
    normalise,
)
from kitti_affordance.sim.ground_truth import compute_indicators

W = 3.6
NO_CARS = (np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0))


def ind(d, n_lanes=3, theta=0.0, cars=NO_CARS, s=100.0):
    out = compute_indicators(n_lanes, W, s, d, theta, 4.5, *cars)
    return {k: float(out[INDEX[k]]) for k in NAMES}


def test_centred_in_middle_of_three_lanes():
    v = ind(5.4)
    assert (v["toMarking_LL"], v["toMarking_ML"], v["toMarking_MR"], v["toMarking_RR"]) == \
        pytest.approx((-5.4, -1.8, 1.8, 5.4))
    assert (v["dist_LL"], v["dist_MM"], v["dist_RR"]) == (DIST_CAP,) * 3
    assert (v["toMarking_L"], v["toMarking_M"], v["toMarking_R"], v["dist_L"], v["dist_R"]) == \
        (-7.0, 3.0, 7.0, 75.0, 75.0)  # on-marking system inactive


def test_on_marking_only():
    v = ind(3.9)  # 0.3 m left of marking 1
    assert (v["toMarking_L"], v["toMarking_M"], v["toMarking_R"]) == pytest.approx((-3.3, 0.3, 3.9))
    assert (v["toMarking_LL"], v["toMarking_ML"], v["toMarking_MR"], v["toMarking_RR"]) == (-9.0, -5.0, 5.0, 9.0)
    assert v["dist_MM"] == 75.0 and v["dist_L"] == DIST_CAP and v["dist_R"] == DIST_CAP


def test_overlap_area_both_systems():
    v = ind(4.5)  # 0.9 m from marking 1: in lane 1 and over the marking
    assert (v["toMarking_LL"], v["toMarking_ML"], v["toMarking_MR"], v["toMarking_RR"]) == \
        pytest.approx((-6.3, -2.7, 0.9, 4.5))
    assert (v["toMarking_L"], v["toMarking_M"], v["toMarking_R"]) == pytest.approx((-2.7, 0.9, 4.5))


def test_boundary_lanes_and_one_lane_road():
    v = ind(9.0)  # leftmost lane of three
    assert v["toMarking_LL"] == -9.0 and v["dist_LL"] == 75.0
    assert v["toMarking_RR"] == pytest.approx(5.4) and v["dist_RR"] == DIST_CAP
    v = ind(1.8, n_lanes=1)
    assert (v["toMarking_LL"], v["toMarking_RR"], v["dist_LL"], v["dist_RR"]) == (-9.0, 9.0, 75.0, 75.0)
    assert (v["toMarking_ML"], v["toMarking_MR"]) == pytest.approx((-1.8, 1.8))
    v = ind(0.2, n_lanes=2)  # over the right edge line: no marking (or lane) to its right
    assert v["toMarking_M"] == pytest.approx(0.2) and v["toMarking_R"] == 7.0 and v["dist_R"] == 75.0
    assert v["toMarking_L"] == pytest.approx(0.2 - 3.6)


def test_cars_ahead_at_known_gaps():
    # host (4.5 m long) at s = 100 in lane 1; cars 4 m long: gap = Δs − (4.5 + 4)/2
    cars = (np.array([125.0, 140.0, 170.0, 90.0, 130.0]),  # s
            np.array([5.4, 9.0, 1.8, 5.4, 1.8]),  # d: lane 1, 2, 0, 1 (behind), 0
            np.full(5, 4.0), np.full(5, 1.8))
    v = ind(5.4, cars=cars)
    assert v["dist_MM"] == pytest.approx(20.75)
    assert v["dist_LL"] == pytest.approx(35.75)
    assert v["dist_RR"] == pytest.approx(25.75)  # nearest of 130 and 170 in lane 0
    far = (np.array([170.0]), np.array([5.4]), np.array([4.0]), np.array([1.8]))
    assert ind(5.4, cars=far)["dist_MM"] == DIST_CAP  # 65.75 m → capped
    # a car half-way into lane 1 from lane 0 (centre at d = 3.3) already counts in lane 1
    cut_in = (np.array([120.0]), np.array([3.3]), np.array([4.0]), np.array([1.8]))
    v = ind(5.4, cars=cut_in)
    assert v["dist_MM"] == pytest.approx(15.75) and v["dist_RR"] == pytest.approx(15.75)
    # on marking 1 (d = 3.7): dist_L is lane 1, dist_R lane 0
    v = ind(3.7, cars=cars)
    assert v["dist_L"] == pytest.approx(20.75) and v["dist_R"] == pytest.approx(25.75)


def test_angle_sign():
    assert ind(5.4, theta=0.05)["angle"] == pytest.approx(-0.05)  # host turned left of the road


def test_normalisation_and_inactive_decoding():
    sent = inactive_values()
    assert active_mask(sent).tolist() == [True] + [False] * 12
    n = normalise(sent)
    assert np.allclose(np.minimum(np.abs(n[1:] - 0.1), np.abs(n[1:] - 0.9)), 0.0)  # range ends
    v = compute_indicators(3, W, 0.0, 4.5, 0.02, 4.5, *NO_CARS)
    assert np.all(active_mask(v))  # overlap area: every indicator active
    assert denormalise(normalise(v)) == pytest.approx(v)
    # angle range ±0.5 rad → [0.1, 0.9]: 0.25 rad → 0.1 + 0.8·0.75 = 0.7
    x = np.zeros(13)
    x[0] = 0.25
    assert normalise(x)[0] == pytest.approx(0.7)


def test_blind_spot_sensor_by_hand():
    from kitti_affordance.sim.ground_truth import lanes_occupied_alongside

    def side(s, d, behind=10.0, ahead=2.0, host_d=5.4, n_lanes=3):
        cars = (np.atleast_1d(np.float64(s)), np.atleast_1d(np.float64(d)), np.full(np.size(s), 4.0),
                np.full(np.size(s), 1.8))
        return lanes_occupied_alongside(n_lanes, W, 100.0, host_d, 4.5, *cars, behind, ahead)

    # host (4.5 m) at s = 100 in lane 1 (d 3.6–7.2): zone [100 − 2.25 − 10, 100 + 2.25 + 2] = [87.75, 104.25]
    assert side(100.0, 9.0) == (True, False)  # level with the host in lane 2 (left: d grows leftwards)
    assert side(100.0, 1.8) == (False, True)  # level, lane 0
    assert side(86.0, 9.0) == (True, False)  # its front at 88.0 reaches into the zone
    assert side(85.5, 9.0) == (False, False)  # front at 87.5: behind the zone
    assert side(106.0, 9.0) == (True, False)  # rear at 104.0: inside
    assert side(106.5, 9.0) == (False, False)  # rear at 104.5: ahead of the zone (the camera's)
    assert side(100.0, 5.4) == (False, False)  # in the host's own lane: neither side
    # half-way over marking 1 from lane 1 (centre 3.9, extent 3.0–4.8): 0.6 m into lane 0
    assert side(100.0, 3.9, host_d=9.0) == (False, True)  # host in lane 2: lane 1 is its right
    assert side(100.0, 3.9) == (False, True)  # host in lane 1: its 0.6 m in lane 0 (> 0.3) counts there
    assert side(100.0, 3.9, host_d=1.8) == (True, False)  # host in lane 0: the car is in lane 1 too
    # the road's edges: no lane there, never occupied; no cars: nothing
    assert side(100.0, 9.0, host_d=9.0) == (False, False)
    assert side(np.zeros(0), np.zeros(0)) == (False, False)
