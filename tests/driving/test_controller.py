"""The paper's controller: OV model numbers, steering sign, lane-change logic, closed-loop behaviour."""

import math

import numpy as np
import pytest

from kitti_affordance.core.indicators import INDEX, inactive_values
from kitti_affordance.driving.controller import Controller, ControllerConfig, ov_equilibrium_gap, ov_speed
from kitti_affordance.sim.road import Road, Section
from kitti_affordance.sim.traffic import Traffic, TrafficParams
from kitti_affordance.sim.vehicle import HostCar, HostState
from kitti_affordance.sim.world import World


def in_lane(offset_left=0.0, w=3.6, left=True, right=True, mm=60.0, ll=60.0, rr=60.0):
    """Indicators of a host ``offset_left`` m left of its lane centre (in-lane system only)."""
    ind = inactive_values()
    ind[INDEX["toMarking_ML"]] = -(w / 2 - offset_left)
    ind[INDEX["toMarking_MR"]] = w / 2 + offset_left
    ind[INDEX["dist_MM"]] = mm
    if left:
        ind[INDEX["toMarking_LL"]] = -(1.5 * w - offset_left)
        ind[INDEX["dist_LL"]] = ll
    if right:
        ind[INDEX["toMarking_RR"]] = 1.5 * w + offset_left
        ind[INDEX["dist_RR"]] = rr
    return ind


def test_ov_model_hand_values():
    # 20·(1 − exp(−1.5/20·20 + 0.3)) = 20·(1 − e^−1.2) = 13.9761
    assert ov_speed(20.0, 20.0, 1.5, -0.3) == pytest.approx(13.9761, abs=1e-3)
    assert ov_speed(4.0, 20.0, 1.5, -0.3) == pytest.approx(0.0, abs=1e-9)  # standstill gap −d·v/c
    assert ov_speed(1.0, 20.0, 1.5, -0.3) == 0.0
    # −(20/1.5)·(ln(1 − 12/20) − 0.3) = 13.333·1.21629 = 16.217
    assert ov_equilibrium_gap(12.0, 20.0, 1.5, -0.3) == pytest.approx(16.217, abs=1e-3)


def test_steering_sign_and_gain():
    c = Controller(ControllerConfig())
    cmd = c.step(in_lane(offset_left=0.2), speed=5.0)
    assert cmd.steer == pytest.approx(-0.2 / 3.6, abs=1e-9)  # C·(0 − 0.2/3.6): steer right
    # far off the centre line the offset term saturates at 0.08 rad (bounded approach heading)
    assert Controller().step(in_lane(offset_left=0.5), 5.0).steer == pytest.approx(-0.08, abs=1e-9)
    ind = in_lane()
    ind[INDEX["angle"]] = 0.05  # road turns left of the host's heading
    assert Controller().step(ind, 5.0).steer == pytest.approx(0.05, abs=1e-9)


def test_lane_change_left_first_then_right_then_slow_down():
    c = Controller()
    c.step(in_lane(mm=25.0), 20.0)
    assert c.mode == "left"
    c = Controller()
    c.step(in_lane(mm=25.0, left=False), 20.0)
    assert c.mode == "right"
    c = Controller()
    cmd = c.step(in_lane(mm=12.0, ll=30.0, rr=30.0), 20.0)  # both adjacent lanes busy
    assert c.mode == "keep" and c.slowing
    # OV speed at 12 m: 20·(1 − e^(−0.9+0.3)) = 9.02 m/s, 10.98 m/s too fast (> 4): emergency,
    # braking −8 m/s² reached at 25 m/s³: −2.5, −5, −7.5, −8 m/s² → brake 0.3125, 0.625, 0.9375, 1
    brakes = [cmd.brake] + [c.step(in_lane(mm=12.0, ll=30.0, rr=30.0), 20.0).brake for _ in range(3)]
    assert brakes == pytest.approx([0.3125, 0.625, 0.9375, 1.0]) and cmd.throttle == 0.0


def test_an_emergency_brake_is_released_fast_down_to_comfort_braking():
    """Braked to 8 m/s² behind a car 12 m ahead (as above), the car is gone and the host is at the
    desired 20 m/s (asks 0 m/s²): the braking beyond 3 m/s² goes at the emergency 25 m/s³ (2.5 m/s²
    a step: −5.5, −3.0), then at the comfort 3 m/s³ (−2.7, −2.4); brake = −a/8. Released at the
    comfort jerk all the way (−7.7, −7.4, …), 8 m/s² took 2.7 s and shed 38 km/h."""
    c = Controller(ControllerConfig(overtake_timer_s=0.0))
    for _ in range(4):
        c.step(in_lane(mm=12.0, ll=12.0, rr=12.0), 20.0)
    assert c.acc_cmd == pytest.approx(-8.0)
    brakes = [c.step(in_lane(ll=12.0, rr=12.0), 20.0).brake for _ in range(4)]
    assert brakes == pytest.approx([5.5 / 8, 3.0 / 8, 2.7 / 8, 2.4 / 8])


def test_comfortable_braking_is_rate_and_magnitude_limited():
    c = Controller()
    # car 40 m ahead at 20 m/s: OV 20·(1 − e^(−2.7)) = 18.6559 m/s, asks −1.3441 m/s²; jerk 3 m/s³
    # → −0.3, −0.6, −0.9, −1.2, −1.3441 m/s² (brake = a/8)
    brakes = [c.step(in_lane(mm=40.0, ll=30.0, rr=30.0), 20.0).brake for _ in range(6)]
    assert brakes == pytest.approx([0.0375, 0.075, 0.1125, 0.15, 0.16801, 0.16801], abs=1e-5)
    # 3.5 m/s too fast, no car: not an emergency, so braking stops at the comfortable 3 m/s²
    c = Controller()
    brakes = [c.step(in_lane(), 23.5).brake for _ in range(15)]
    assert brakes[0] == pytest.approx(0.3 / 8) and brakes[-1] == pytest.approx(3.0 / 8)


def test_lane_change_aborted_when_a_car_enters_the_objective_lane():
    c = Controller()
    c.step(in_lane(mm=25.0), 20.0)
    assert c.mode == "left"
    c.step(in_lane(mm=25.0, ll=5.0), 20.0)  # a car merged into the left lane 5 m ahead
    assert c.mode == "keep" and c.aborted == 1
    # and the steering goes back to the own lane centre (host on it: angle 0, offset 0)
    assert c.step(in_lane(mm=25.0, ll=5.0), 20.0).steer == pytest.approx(0.0, abs=1e-12)


def test_overtake_timer_blocks_then_allows():
    c = Controller(ControllerConfig(overtake_timer_s=4.0, lane_change_cooldown_s=0.0))
    c.step(in_lane(ll=10.0, left=True, right=False), 20.0)  # a close car in the left lane
    for _ in range(20):  # 2 s later: the left lane looks free but the timer forbids it
        c.step(in_lane(right=False), 20.0)
    c.step(in_lane(mm=25.0, right=False), 20.0)
    assert c.mode == "keep"
    for _ in range(25):  # 4.6 s after: allowed
        c.step(in_lane(right=False), 20.0)
    c.step(in_lane(mm=25.0, right=False), 20.0)
    assert c.mode == "left"


def _empty_world(road, d0, theta0=0.0, v0=20.0):
    host = HostCar(HostState(s=50.0, d=d0, theta=theta0, v=v0))
    traffic = Traffic.populate(road, 50.0, d0, TrafficParams(density=0.0), np.random.default_rng(0))
    return World(road, traffic, host)


@pytest.mark.parametrize("kappa", [0.0, 1.0 / 300.0, -1.0 / 250.0])
def test_holds_lane_centre_on_straight_and_curved_roads(kappa):
    road = Road(3, 3.6, (Section(3000.0, kappa),))
    world = _empty_world(road, d0=5.4 + 0.8, theta0=0.02)
    c = Controller()
    offsets = []
    for _ in range(400):  # 40 s
        cmd = c.step(world.indicators(), world.host.state.v)
        world.step(cmd.steer, cmd.throttle, cmd.brake)
        offsets.append(world.host.state.d - 5.4)
    assert abs(offsets[-1]) < 0.1
    assert max(abs(o) for o in offsets[-100:]) < 0.1
    assert world.host.state.v == pytest.approx(20.0, abs=0.3 if kappa == 0 else 2.5)


def test_follows_slower_car_at_ov_gap():
    road = Road(1, 3.6, (Section(5000.0, 0.0),))
    world = _empty_world(road, d0=1.8, v0=15.0)
    tr = world.traffic
    n = 1
    tr.s, tr.d, tr.v, tr.v_des = np.array([120.0]), np.array([1.8]), np.array([12.0]), np.array([12.0])
    tr.length, tr.width, tr.height = np.array([4.0]), np.array([1.8]), np.array([1.5])
    tr.is_van, tr.body, tr.color = np.zeros(n, bool), np.zeros(n, int), np.zeros((n, 3), np.uint8)
    tr.lane, tr.lc_from, tr.lc_t = np.zeros(n, int), np.zeros(n), -np.ones(n)
    tr.next_decision, tr.accel = np.zeros(n), np.zeros(n)
    c = Controller()
    for _ in range(900):  # 90 s
        cmd = c.step(world.indicators(), world.host.state.v)
        world.step(cmd.steer, cmd.throttle, cmd.brake)
    gap = tr.s[0] - world.host.state.s - 0.5 * (4.0 + world.host.params.length)
    assert world.host.state.v == pytest.approx(12.0, abs=0.05)
    assert gap == pytest.approx(ov_equilibrium_gap(12.0, 20.0, 1.5, -0.3), abs=0.3)
    assert math.isclose(ov_equilibrium_gap(12.0, 20.0, 1.5, -0.3), 16.217, abs_tol=1e-3)


def test_blind_spot_vetoes_a_lane_change_and_aborts_one_not_yet_across():
    # approaching a car 25 m ahead, both adjacent lanes free ahead: left first (the paper's rule)
    c = Controller()
    c.step(in_lane(mm=25.0), 20.0, alongside=(True, False))  # a car beside on the left
    assert c.mode == "right"
    c = Controller()
    c.step(in_lane(mm=25.0), 20.0, alongside=(True, True))
    assert c.mode == "keep" and c.slowing and c.lane_changes_started == 0
    c = Controller()
    c.step(in_lane(mm=25.0), 20.0, alongside=(False, False))
    assert c.mode == "left"  # the same as without the sensor
    c.step(in_lane(mm=25.0), 20.0, alongside=(True, False))  # a car came up beside, host not across
    assert c.mode == "keep" and c.aborted == 1


def _two_car_world():
    """Host in lane 1 of 3 at 20 m/s, a car 22 m ahead in its lane at 12 m/s, a car level with
    it in lane 2 (left) at 20 m/s: the left lane looks free to the forward indicators."""
    road = Road(3, 3.6, (Section(5000.0, 0.0),))
    world = _empty_world(road, d0=5.4, v0=20.0)
    tr, n = world.traffic, 2
    tr.s, tr.d, tr.v, tr.v_des = np.array([50.0 + 26.25, 50.0]), np.array([5.4, 9.0]), np.array([12.0, 20.0]), np.array([12.0, 20.0])
    tr.length, tr.width, tr.height = np.full(n, 4.0), np.full(n, 1.8), np.full(n, 1.5)
    tr.is_van, tr.body, tr.color = np.zeros(n, bool), np.zeros(n, int), np.zeros((n, 3), np.uint8)
    tr.lane, tr.lc_from, tr.lc_t = np.array([1, 2]), np.zeros(n), -np.ones(n)
    tr.next_decision, tr.accel = np.full(n, 1e9), np.zeros(n)
    return world


@pytest.mark.parametrize("blind_spot", [False, True])
def test_the_drive_loop_hands_the_blind_spot_sensor_to_the_controller(blind_spot):
    from kitti_affordance.driving.drive import DriveConfig, _command, _Perception

    world = _two_car_world()
    assert world.indicators()[INDEX["dist_LL"]] == 60.0  # level: not "preceding", unseen
    cfg = DriveConfig(blind_spot=blind_spot)
    c = Controller()
    cmd, *_ = _command(_Perception("gt", None, cfg, need_image=False), world, c, cfg, None, want_image=False)
    # 22 m ahead (< 30): change lanes; the paper's rule picks the left, the sensor sees it taken
    assert c.mode == ("right" if blind_spot else "left")


def test_the_recent_steering_mean_is_numpys_to_the_bit():
    """The controller's curve-speed input, the mean of its last ≤ 10 |steering| values, equals
    ``np.mean`` of the same deque exactly (any last-bit change would move every recorded drive)."""
    from collections import deque

    from kitti_affordance.driving.controller import _mean

    rng = np.random.default_rng(0)
    for _ in range(3000):
        n = int(rng.integers(1, 11))
        d = deque((abs(float(x)) * 10.0 ** float(rng.uniform(-8, 1)) for x in rng.normal(size=n)), maxlen=10)
        assert _mean(d) == float(np.mean(d))
