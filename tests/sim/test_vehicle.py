"""Kinematic bicycle host and oriented-footprint overlap, against hand-worked values."""

import math

import numpy as np
import pytest

from kitti_affordance.sim.vehicle import HostCar, HostState, VehicleParams, boxes_overlap, footprint_corners


def test_throttle_from_standstill_euler_hand_value():
    car = HostCar(HostState(s=0.0, d=1.8))
    for _ in range(100):  # 2 s at 0.02 s, full throttle: a = 2.5 m/s²
        car.step(0.02, 0.0, 1.0, 0.0, 0.0)
    assert car.state.v == pytest.approx(5.0)
    # explicit Euler: s = Σ_k 2.5·k·0.02·0.02 for k = 0..99 = 4.95 m
    assert car.state.s == pytest.approx(4.95)
    assert car.state.d == pytest.approx(1.8)


def test_full_brake_stops_and_never_reverses():
    car = HostCar(HostState(s=0.0, d=0.0, v=8.0))
    for _ in range(100):
        car.step(0.02, 0.0, 0.0, 1.0, 0.0)  # 8 m/s² → stops after 1 s
    assert car.state.v == 0.0
    assert car.state.s == pytest.approx(sum(8.0 - 8.0 * 0.02 * k for k in range(50)) * 0.02)


def test_constant_steer_drives_the_bicycle_circle():
    p = VehicleParams()
    car = HostCar(HostState(s=0.0, d=0.0, v=10.0, steer=0.1), p)
    beta = math.atan(p.rear_to_center / p.wheelbase * math.tan(0.1))
    radius = p.wheelbase / (math.cos(beta) * math.tan(0.1))  # 26.94 m
    assert radius == pytest.approx(26.94, abs=0.01)
    t_lap = 2 * math.pi * radius / 10.0
    n = round(t_lap / 0.001)
    xs, ys = [], []
    for _ in range(n):  # on a straight road Frenet (s, d) are plain x, y
        car.step(0.001, 0.1, 0.0, 0.0, 0.0)
        xs.append(car.state.s)
        ys.append(car.state.d)
    assert max(ys) == pytest.approx(2 * radius, rel=2e-3)  # the circle's diameter to the left
    assert math.hypot(car.state.s, car.state.d) < 0.1  # back at the start after one lap


def test_follows_a_curved_lane_with_its_curvature():
    p = VehicleParams()
    kappa, d = 1.0 / 300.0, 5.4
    k_lane = kappa / (1 - kappa * d)  # the lane's own curvature
    steer = math.atan(k_lane * p.wheelbase / math.sqrt(1 - (k_lane * p.rear_to_center) ** 2))
    theta = -math.asin(k_lane * p.rear_to_center)  # the centre moves along heading + β
    car = HostCar(HostState(s=0.0, d=d, v=20.0, steer=steer, theta=theta), p)
    for _ in range(1000):  # 20 s
        car.step(0.02, steer, 0.0, 0.0, kappa)
    assert car.state.d == pytest.approx(d, abs=0.05)
    assert car.state.s == pytest.approx(20.0 * 20.0 / (1 - kappa * d), rel=1e-3)


def test_steering_rate_limit():
    car = HostCar(HostState(s=0.0, d=0.0, v=10.0), VehicleParams(max_steer_rate=1.0))
    car.step(0.02, 0.4, 0.0, 0.0, 0.0)
    assert car.state.steer == pytest.approx(0.02)


def test_oriented_box_overlap_hand_cases():
    sq = footprint_corners(np.array([[0.0, 0.0]]), np.array([0.0]), 2.0, 2.0)  # [-1, 1]²
    apart = footprint_corners(np.array([[2.01, 0.0]]), np.array([0.0]), 2.0, 2.0)
    touching = footprint_corners(np.array([[1.99, 0.0]]), np.array([0.0]), 2.0, 2.0)
    assert not boxes_overlap(sq, apart)[0] and boxes_overlap(sq, touching)[0]
    # a 2×2 square turned 45° reaches sqrt(2) = 1.414 from its centre along x
    diamonds = footprint_corners(np.array([[2.3, 0.0], [2.5, 0.0], [2.3, 2.3]]),
                                 np.full(3, math.pi / 4), 2.0, 2.0)
    assert boxes_overlap(sq, diamonds).tolist() == [True, False, False]
    # axis-aligned bounding boxes would overlap here, oriented ones do not
    long_a = footprint_corners(np.array([[0.0, 0.0]]), np.array([math.pi / 4]), 6.0, 1.0)
    long_b = footprint_corners(np.array([[1.6, -1.6]]), np.array([math.pi / 4]), 6.0, 1.0)
    assert not boxes_overlap(long_a, long_b)[0]
