"""Simulated steps/s of the bundled world (road + IDM/MOBIL traffic + bicycle host) beside
highway-env's ``highway-v0`` with the same traffic count, in the same run.

    .venv/bin/pip install -e ".[bench]"      # highway-env, for this benchmark only
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/world.py [--steps 2000] [--seconds 10]

Both step at 10 Hz with 50 Hz physics (highway-env: ``policy_frequency=10``,
``simulation_frequency=50``), 3 lanes, no rendering; the host holds its lane at a constant
command. Printed: control steps/s and simulated seconds per wall second for each, and the ratio.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from kitti_affordance.sim.traffic import TrafficParams
from kitti_affordance.sim.world import World


def bench_world(steps: int, seed: int) -> tuple[float, int]:
    world = World.random(np.random.default_rng(seed), n_lanes=3, length=steps * 3.0 + 2000.0,
                         traffic=TrafficParams(), start_speed=20.0)
    world.control_dt, world.substeps = 0.1, 5
    world.physics_dt = 0.02
    n_cars = len(world.traffic.s)
    t0 = time.perf_counter()
    for _ in range(steps):
        world.step(0.0, 0.2, 0.0)
    return steps / (time.perf_counter() - t0), n_cars


def bench_highway_env(steps: int, vehicles: int, seconds: float) -> float | None:
    try:
        import gymnasium as gym
        import highway_env  # noqa: F401  (registers highway-v0)
    except ImportError:
        return None
    env = gym.make("highway-v0", config={"lanes_count": 3, "vehicles_count": vehicles,
                                         "policy_frequency": 10, "simulation_frequency": 50,
                                         "duration": 10 ** 6, "offscreen_rendering": True})
    env.reset(seed=0)
    idle = 1  # IDLE in the default discrete meta-action space
    n, t0 = 0, time.perf_counter()
    while n < steps and time.perf_counter() - t0 < seconds:
        _, _, terminated, truncated, _ = env.step(idle)
        n += 1
        if terminated or truncated:
            env.reset()
    return n / (time.perf_counter() - t0)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--seconds", type=float, default=10.0, help="time cap for highway-env")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    ours, n_cars = bench_world(args.steps, args.seed)
    print(f"kitti_affordance World ({n_cars} traffic cars): {ours:9.1f} steps/s = {ours * 0.1:8.1f} simulated s/s")
    theirs = bench_highway_env(args.steps, n_cars, args.seconds)
    if theirs is None:
        print("highway-env not installed (pip install -e '.[bench]'): no comparison")
        return
    print(f"highway-env highway-v0 ({n_cars} vehicles):   {theirs:9.1f} steps/s = {theirs * 0.1:8.1f} simulated s/s")
    print(f"ratio: {ours / theirs:.1f}x  (aim >= 100x)")


if __name__ == "__main__":
    main()
