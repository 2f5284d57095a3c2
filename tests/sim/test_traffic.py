"""IDM and MOBIL traffic: accelerations and gaps against hand-worked values, lane changes, density."""

import numpy as np
import pytest

from kitti_affordance.sim.road import Road, Section
from kitti_affordance.sim.traffic import Traffic, TrafficParams, idm_accel, idm_equilibrium_gap
from kitti_affordance.sim.vehicle import HostState, VehicleParams

P = TrafficParams()  # a 1.5, b 2, T 1.5, s0 2.5, δ 4


def test_idm_acceleration_hand_value():
    # s* = 2.5 + 20·1.5 + 20·5/(2·sqrt(1.5·2)) = 61.3675; a = 1.5·(1 − (2/3)^4 − (61.3675/30)^2)
    a = idm_accel(np.array([20.0]), np.array([30.0]), np.array([30.0]), np.array([15.0]), P)
    assert a[0] == pytest.approx(-5.0729, abs=1e-3)
    free = idm_accel(np.array([10.0]), np.array([20.0]), np.array([np.inf]), np.array([0.0]), P)
    assert free[0] == pytest.approx(1.5 * (1 - 0.5 ** 4))  # 1.40625


def test_idm_equilibrium_gap_hand_value():
    # (2.5 + 15·1.5) / sqrt(1 − (15/25)^4) = 25 / 0.932952 = 26.797
    assert idm_equilibrium_gap(15.0, 25.0, P) == pytest.approx(26.797, abs=1e-3)


def _traffic(road, s, d, v, v_des, length=4.0):
    n = len(s)
    t = Traffic.populate(road, -5000.0, 1.0, TrafficParams(density=0.0), np.random.default_rng(1))
    t.s, t.d, t.v, t.v_des = (np.asarray(x, float) for x in (s, d, v, v_des))
    t.length, t.width, t.height = np.full(n, length), np.full(n, 1.8), np.full(n, 1.5)
    t.is_van, t.body, t.color = np.zeros(n, bool), np.zeros(n, int), np.zeros((n, 3), np.uint8)
    t.lane = np.floor(t.d / road.lane_width).astype(int)
    t.lc_from, t.lc_t = t.d.copy(), -np.ones(n)
    t.next_decision, t.accel = np.full(n, 1e9), np.zeros(n)
    return t


FAR_HOST = (HostState(s=-5000.0, d=1.8, v=0.0), VehicleParams())  # far behind: no influence


def test_follower_settles_at_idm_equilibrium_gap():
    road = Road(1, 3.6, (Section(10000.0, 0.0),))
    t = _traffic(road, s=[100.0, 30.0], d=[1.8, 1.8], v=[15.0, 15.0], v_des=[15.0, 25.0])
    for _ in range(4000):  # 200 s at 0.05 s
        t.step(0.05, FAR_HOST)
    gap = t.s[0] - t.s[1] - 4.0
    assert t.v[1] == pytest.approx(15.0, abs=0.01)
    assert gap == pytest.approx(26.797, abs=0.05)


def test_mobil_changes_to_free_lane_and_not_beside_a_car():
    road = Road(2, 3.6, (Section(10000.0, 0.0),))
    # car 1 crawls behind a slow car 0 in lane 0; lane 1 is empty → it moves left
    t = _traffic(road, s=[60.0, 30.0], d=[1.8, 1.8], v=[8.0, 8.0], v_des=[8.0, 25.0])
    t.next_decision = np.array([1e9, 0.5])
    for _ in range(100):  # 5 s: decision at 0.5 s, 3.5 s manoeuvre
        t.step(0.05, FAR_HOST)
    assert t.lane[1] == 1 and t.d[1] == pytest.approx(5.4)
    # same, but a car drives alongside in lane 1: unsafe, it stays
    t = _traffic(road, s=[60.0, 30.0, 31.0], d=[1.8, 1.8, 5.4], v=[8.0, 8.0, 8.0], v_des=[8.0, 25.0, 8.0])
    t.next_decision = np.array([1e9, 0.5, 1e9])
    for _ in range(20):
        t.step(0.05, FAR_HOST)
    assert t.lane[1] == 0 and t.lane_changes == 0


def test_cars_behind_host_do_not_overtake_it():
    road = Road(2, 3.6, (Section(10000.0, 0.0),))
    t = _traffic(road, s=[50.0], d=[5.4], v=[20.0], v_des=[25.0])  # fast car, other lane
    host = (HostState(s=100.0, d=1.8, v=0.0), VehicleParams())  # standing host in lane 0
    for _ in range(600):  # 30 s
        t.step(0.05, host)
    gap = (100.0 - 4.5 / 2) - (t.s[0] + 4.0 / 2)  # host rear − car front
    assert t.v[0] == pytest.approx(0.0, abs=0.05)
    assert 1.5 < gap < 4.0  # stopped about s0 = 2.5 m behind, though in the other lane


@pytest.mark.parametrize("density", [0.0, 5.0, 12.0])
def test_density_knob_cars_per_km_per_lane(density):
    road = Road(3, 3.6, (Section(5000.0, 0.0),))
    p = TrafficParams(density=density, behind=100.0, ahead=300.0, spawn_gap=10.0)
    t = Traffic.populate(road, 1000.0, 1.8, p, np.random.default_rng(3))
    assert len(t.s) == 3 * round(density * 0.4)
    for lane in range(3):
        s = np.sort(t.s[t.lane == lane])
        assert np.all(np.diff(s) >= 10.0)
    assert np.all(np.abs(t.s[t.lane == 0] - 1000.0) > 25.0)  # host's own lane kept clear


@pytest.mark.parametrize("host_theta, changes", [(0.0, True), (-0.1, False)])
def test_no_merge_into_the_lane_the_host_is_moving_into(host_theta, changes):
    road = Road(3, 3.6, (Section(10000.0, 0.0),))
    # car 1 crawls behind slow car 0 in lane 0 and wants lane 1; the host drives in lane 2
    # just behind it (its front 0.75 m behind car 1's rear). Heading 0.1 rad right at 10 m/s,
    # its centre reaches 9.0 − 10·sin(0.1)·2 s = 7.0 m (lane 1) within the 2 s signal time: lane 1
    # would then have the host as new follower 0.75 m behind (< 1 m, unsafe), so car 1 stays.
    t = _traffic(road, s=[60.0, 30.0], d=[1.8, 1.8], v=[8.0, 8.0], v_des=[8.0, 25.0])
    t.next_decision = np.array([1e9, 0.5])
    host = (HostState(s=25.0, d=9.0, theta=host_theta, v=10.0), VehicleParams())
    for _ in range(20):  # 1 s: the decision at 0.5 s
        t.step(0.05, host)
    assert (t.lane[1] == 1) == changes
