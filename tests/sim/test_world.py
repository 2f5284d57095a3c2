"""World stepping: control period over physics sub-steps, collisions, off-road."""

import numpy as np
import pytest

from kitti_affordance.sim.road import Road, Section
from kitti_affordance.sim.traffic import Traffic, TrafficParams
from kitti_affordance.sim.vehicle import HostCar, HostState
from kitti_affordance.sim.world import World


def world_with_car(car_s, car_d, host_d=1.8, v=10.0, kappa=0.0):
    road = Road(2, 3.6, (Section(2000.0, kappa),))
    traffic = Traffic.populate(road, 100.0, host_d, TrafficParams(density=0.0), np.random.default_rng(0))
    n = len(car_s)
    tr = traffic
    tr.s, tr.d = np.asarray(car_s, float), np.asarray(car_d, float)
    tr.v, tr.v_des = np.zeros(n), np.full(n, 0.01)
    tr.length, tr.width, tr.height = np.full(n, 4.0), np.full(n, 1.8), np.full(n, 1.5)
    tr.is_van, tr.body, tr.color = np.zeros(n, bool), np.zeros(n, int), np.zeros((n, 3), np.uint8)
    tr.lane = np.floor(tr.d / 3.6).astype(int)
    tr.lc_from, tr.lc_t, tr.next_decision, tr.accel = tr.d.copy(), -np.ones(n), np.full(n, 1e9), np.zeros(n)
    return World(road, traffic, HostCar(HostState(s=100.0, d=host_d, v=v)))


def test_one_control_period_at_constant_speed():
    w = world_with_car([], [])
    assert w.substeps == 5
    w.step(0.0, 0.0, 0.0)
    assert w.host.state.s == pytest.approx(101.0) and w.t == pytest.approx(0.1)


def test_collision_with_stopped_car_counted_once():
    # host front at 102.25, car rear at 106 − 2 = 104: contact after 0.175 s at 10 m/s
    w = world_with_car([106.0], [1.8])
    first = w.step(0.0, 0.0, 0.0)
    assert first.collisions == []
    second = w.step(0.0, 0.0, 0.0)
    assert second.collisions == [0]
    assert w.step(0.0, 0.0, 0.0).collisions == []  # same contact, not a new one


def test_car_in_next_lane_alongside_is_not_a_collision():
    # host spans d 0.9–2.7, car in lane 1 spans 4.5–6.3
    w = world_with_car([100.5], [5.4])
    assert all(w.step(0.0, 0.0, 0.0).collisions == [] for _ in range(3))
    # but one only 1.9 m to the left (spans 2.8–4.6 vs 0.9–2.7) touches once the host turns
    w = world_with_car([100.0], [3.7])
    assert len(w.collisions_now()) == 0
    w.host.state.theta = 0.3  # a 4.5 m car turned 0.3 rad reaches 0.5·(4.5·sin 0.3 + 1.8·cos 0.3) = 1.52 m
    assert w.collisions_now().tolist() == [0]


def test_offroad_when_centre_beyond_an_edge():
    w = world_with_car([], [], host_d=0.05)
    w.host.state.theta = -0.05
    assert not w.offroad()
    for _ in range(3):
        info = w.step(0.0, 0.0, 0.0)
    assert info.offroad and w.host.state.d < 0
