"""Road geometry against hand-worked values (a straight followed by a quarter circle of R = 200 m)."""

import math

import numpy as np
import pytest

from kitti_affordance.sim.road import Road, Section

R = 200.0


@pytest.fixture
def road() -> Road:
    # 100 m east along +x from the origin, then a left quarter circle of radius 200 m
    return Road(n_lanes=2, lane_width=3.5, sections=(Section(100.0, 0.0), Section(math.pi / 2 * R, 1 / R)))


def test_positions_heading_curvature_by_hand(road: Road) -> None:
    assert road.length == pytest.approx(100.0 + 100.0 * math.pi)
    np.testing.assert_allclose(road.frenet_to_world(50.0, 3.5), [[50.0, 3.5]], atol=1e-9)
    # end of the arc: centre (100, 200), heading north, position (300, 200)
    np.testing.assert_allclose(road.frenet_to_world(road.length, 0.0), [[300.0, 200.0]], atol=1e-9)
    np.testing.assert_allclose(road.heading([0.0, 50.0, road.length]), [0.0, 0.0, math.pi / 2], atol=1e-12)
    np.testing.assert_allclose(road.curvature([50.0, 150.0]), [0.0, 0.005])
    # halfway round the arc, d = 5 m to the left lies on radius 195 m about the centre (100, 200)
    c = math.cos(math.pi / 4)
    np.testing.assert_allclose(road.frenet_to_world(100.0 + 50.0 * math.pi, 5.0),
                               [[100.0 + 195.0 * c, 200.0 - 195.0 * c]], atol=1e-9)
    # past the end the last section continues: 10 m more of the same circle
    ang = math.pi / 2 + 10.0 / R
    np.testing.assert_allclose(road.frenet_to_world(road.length + 10.0, 0.0),
                               [[100.0 + R * math.sin(ang), 200.0 - R * math.cos(ang)]], atol=1e-9)


def test_world_to_frenet_inverts_by_hand(road: Road) -> None:
    c = math.cos(math.pi / 4)
    s, d = road.world_to_frenet(np.array([[100.0 + 195.0 * c, 200.0 - 195.0 * c], [40.0, -2.0], [300.0 - 7.0, 200.0]]))
    np.testing.assert_allclose(s, [100.0 + 50.0 * math.pi, 40.0, road.length], atol=1e-6)
    np.testing.assert_allclose(d, [5.0, -2.0, 7.0], atol=1e-6)


def test_lanes_and_markings(road: Road) -> None:
    np.testing.assert_allclose(road.lane_center([0, 1]), [1.75, 5.25])
    np.testing.assert_allclose(road.marking_offsets(), [0.0, 3.5, 7.0])
    assert road.lane_of(np.array([-0.1, 0.5, 3.6, 6.99, 7.0, np.nan])).tolist() == [-1, 0, 1, 1, -1, -1]
    assert road.width == 7.0


def test_random_roads_follow_the_issue() -> None:
    a = Road.random(np.random.default_rng(5))
    b = Road.random(np.random.default_rng(5))
    assert a.sections == b.sections and a.lane_width == b.lane_width and a.n_lanes == b.n_lanes
    lanes = set()
    for seed in range(40):
        r = Road.random(np.random.default_rng(seed), length=1500.0)
        lanes.add(r.n_lanes)
        assert 3.3 <= r.lane_width <= 4.0
        assert r.length >= 1500.0
        radii = [1 / abs(s.curvature) for s in r.sections if s.curvature]
        assert radii and min(radii) >= 200.0 - 1e-9
        # heading is continuous along the line: positions 0.5 m apart are 0.5 m apart
        ss = np.arange(0.0, r.length, 0.5)
        step = np.linalg.norm(np.diff(r.frenet_to_world(ss, 0.0), axis=0), axis=1)
        np.testing.assert_allclose(step, 0.5, atol=1e-6)
        # a random point round-trips through world_to_frenet
        rng = np.random.default_rng(seed)
        s0, d0 = rng.uniform(0, r.length, 50), rng.uniform(-15, 25, 50)
        s1, d1 = r.world_to_frenet(r.frenet_to_world(s0, d0))
        np.testing.assert_allclose(s1, s0, atol=1e-6)
        np.testing.assert_allclose(d1, d0, atol=1e-6)
    assert lanes == {1, 2, 3}


def test_the_section_of_each_s_by_hand() -> None:
    """Sections start at 0, 100 and 150 m: an ``s`` belongs to the last one starting at or before it,
    the first before the road and the last past its end (curvature tells them apart)."""
    road = Road(n_lanes=1, lane_width=3.5, sections=(Section(100.0, 0.0), Section(50.0, 0.001), Section(200.0, -0.002)))
    s = [-5.0, 0.0, 99.999, 100.0, 149.0, 150.0, 349.0, 1000.0]
    np.testing.assert_array_equal(road.curvature(s), [0.0, 0.0, 0.0, 0.001, 0.001, -0.002, -0.002, -0.002])
    assert [road.curvature_at(x) for x in s] == [0.0, 0.0, 0.0, 0.001, 0.001, -0.002, -0.002, -0.002]
