"""The compiled world step drives exactly as the numpy step it replaced (tests/reference_traffic.py).

Both worlds start from one state (a random curved road, traffic, the host) and the host is
driven by the same commands computed from the new world's state: it weaves between lanes
(so cars brake for it, see its turn signal and change lanes around it) and holds ~25 m/s.
Every control step, every car's lane and lane-change source must be the same and its Frenet s,
d, speed, acceleration and lane-change clock and the host's state agree within 1e-6 (m, m/s,
m/s², s: the issue's bound) over 2 km. They agree bit for bit where numpy's ``**`` is the C
library's ``pow`` (as numba's is); numpy on CPUs with AVX-512 runs ``**`` through its own SIMD
kernels, within an ulp of it (1.7e-16 m/s² apart on a 2026-12-21 machine), and the test then
reports the largest difference it saw.
"""

import copy
import dataclasses

import numpy as np
import pytest
from reference_traffic import RefHostCar, RefTraffic, RefWorld

from kitti_affordance.sim.traffic import TrafficParams
from kitti_affordance.sim.world import World

CAR_FIELDS = ("s", "d", "v", "lane", "lc_t", "lc_from", "next_decision", "accel", "length", "v_des")
EXACT_FIELDS = ("lane", "lc_from")  # integers: a lane decided differently is a different drive
TOLERANCE = 1e-6


def reference_copy(world: World) -> RefWorld:
    """The old-code world in the same state as ``world`` (deep copies, same random stream)."""
    tr = world.traffic
    fields = {f.name: copy.deepcopy(getattr(tr, f.name)) for f in dataclasses.fields(RefTraffic)}
    fields["road"] = tr.road
    host = RefHostCar(copy.deepcopy(world.host.state), world.host.params)
    return RefWorld(world.road, RefTraffic(**fields), host, world.control_dt, world.physics_dt)


def commands(world: World, target_lane: int) -> tuple[float, float, float]:
    """A lane-keeping P controller towards ``target_lane`` at ~25 m/s (steer rad, throttle, brake)."""
    st = world.host.state
    err = float(world.road.lane_center(target_lane)) - st.d
    steer = float(np.clip(0.05 * err - 0.8 * st.theta, -0.1, 0.1))
    return steer, (0.6 if st.v < 25.0 else 0.0), 0.0


@pytest.mark.parametrize("seed, lanes, density, pass_host", [(3, 3, 20.0, False), (8, 2, 14.0, True)])
def test_two_km_match_the_numpy_step(seed, lanes, density, pass_host):
    params = TrafficParams(density=density, pass_host=pass_host)
    new = World.random(np.random.default_rng(seed), n_lanes=lanes, length=2600.0, traffic=params,
                       start_speed=20.0)
    old = reference_copy(new)
    start_s, steps, changes, collisions, worst = new.host.state.s, 0, 0, 0, 0.0
    while new.host.state.s - start_s < 2000.0:
        lane = (steps // 120) % lanes  # a new target lane every 12 s
        cmd = commands(new, lane)
        info_new, info_old = new.step(*cmd), old.step(*cmd)
        steps += 1
        assert info_new.collisions == info_old.collisions and info_new.offroad == info_old.offroad
        for name in CAR_FIELDS:
            a, b = getattr(new.traffic, name), getattr(old.traffic, name)
            if name in EXACT_FIELDS:
                assert np.array_equal(a, b), f"step {steps}: traffic.{name} differs"
            else:
                worst = max(worst, float(np.max(np.abs(a - b), initial=0.0)))
        worst = max(worst, *(abs(x - y) for x, y in zip(dataclasses.astuple(new.host.state),
                                                         dataclasses.astuple(old.host.state))))
        assert worst <= TOLERANCE, f"step {steps}: {worst:.3g} apart"
        collisions += len(info_new.collisions)
    changes = new.traffic.lane_changes
    assert changes == old.traffic.lane_changes
    assert changes >= 5  # the drive exercised MOBIL, not just car-following
    assert steps > 700  # 2 km at ≤ 25 m/s is ≥ 80 s of 10 Hz control
    print(f"largest difference over {steps} steps: {worst:.3g}")


def test_lane_gaps_match_the_numpy_version():
    from reference_traffic import ref_lane_gaps

    from kitti_affordance.sim.ground_truth import lane_gaps

    rng = np.random.default_rng(0)
    for trial in range(3000):  # random hosts and cars, a quarter at whole metres (ties), markings
        n, lanes, w = int(rng.integers(0, 20)), int(rng.integers(1, 4)), float(rng.uniform(3.3, 4.0))
        host_s, host_d = float(rng.uniform(0, 100)), float(rng.uniform(-1, lanes * w + 1))
        if trial % 3 == 0:
            host_d = round(host_d / w * 2) * w / 2
        cs = rng.uniform(host_s - 50, host_s + 100, n)
        cs[: n // 4] = np.round(cs[: n // 4])
        args = (lanes, w, host_s, host_d, 4.5, cs, rng.uniform(-1, lanes * w + 1, n), rng.uniform(3, 6, n),
                rng.uniform(1.5, 2.2, n), float(rng.choice([0.0, rng.uniform(-0.005, 0.005)])))
        assert np.array_equal(lane_gaps(*args), ref_lane_gaps(*args))
