"""``collect_driving`` frames/s beside its render-only floor, with the new (compiled) world step
and the old (numpy) one, on the same workers, in one run.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/collect.py [--frames 1200] [--workers 2]

Floor: the same number of 280×210 frames drawn as ``collect_driving`` draws a recorded frame
(``Renderer.render(world.scene(), jitter, rng)``) from stored world states of collect's own
episodes (drawn the same way, driven by the controller), split over the same forked workers,
pool start-up included. ``collect_driving`` adds per frame: 3 control steps of world +
controller + true indicators, the offset views' controller copy, the labels and the files.
"Old" runs the same collector with each episode's world swapped for the pre-issue-16 numpy
world (``tests/reference_traffic.py``) in the same state. Ratios are collect time / floor
time (aim ≤ 1.5×). Each figure is the best of ``--repeats`` runs.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import importlib.util
import multiprocessing as mp
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from kitti_affordance.driving import collect
from kitti_affordance.driving.controller import Controller, ControllerConfig
from kitti_affordance.sim.camera import preset
from kitti_affordance.sim.render import Jitter, Renderer

REFERENCE = Path(__file__).resolve().parents[1] / "tests" / "reference_traffic.py"
_SCENES: list = []  # (world snapshot, jitter) pairs, built before the workers fork
_RENDERER: list = []


def _reference_module():
    """tests/reference_traffic.py (the pre-issue-16 numpy step), or None outside a checkout."""
    if not REFERENCE.exists():
        return None
    spec = importlib.util.spec_from_file_location("reference_traffic", REFERENCE)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def _collect_scenes(cfg: collect.CollectConfig, n: int, seed: int) -> list:
    """(world copy, jitter) pairs at recorded steps of collect-like episodes (controller on truth)."""
    out = []
    ep = 0
    while len(out) < n:
        rng = np.random.default_rng([seed, ep])
        test = cfg.split_cycle[ep % len(cfg.split_cycle)] == "test"
        world = collect._episode_world(rng, ep, test, cfg, 2000.0)
        ctrl = Controller(ControllerConfig())
        jitter = Jitter.draw(rng, cfg.jitter)
        for step in range(3 * 40):
            if step % cfg.record_every == 0:
                out.append((copy.deepcopy(world), jitter))
            cmd = ctrl.step(world.indicators(), world.host.state.v)
            if world.step(cmd.steer, cmd.throttle, cmd.brake).collisions:
                break
        ep += 1
    return out[:n]


def _render_chunk(idx: list[int]) -> int:
    renderer = _RENDERER[0]
    rng = np.random.default_rng(idx[0])
    buf = np.empty((210, 280, 3), np.uint8)
    for i in idx:
        world, jitter = _SCENES[i % len(_SCENES)]
        buf[...] = renderer.render(world.scene(), jitter, rng)
    return len(idx)


def floor(frames: int, workers: int) -> float:
    """Render-only frames/s over ``workers`` forked processes (pool start-up included)."""
    chunks = [list(range(k, frames, workers)) for k in range(workers)]
    t0 = time.perf_counter()
    if workers == 1:
        _render_chunk(chunks[0])
    else:
        with mp.get_context("fork").Pool(workers) as pool:
            pool.map(_render_chunk, chunks)
    return frames / (time.perf_counter() - t0)


def collect_rate(frames: int, workers: int, seed: int, cfg: collect.CollectConfig) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        collect.collect_driving(Path(tmp) / "set", frames, seed, cfg, progress=False, workers=workers)
        return frames / (time.perf_counter() - t0)


def _old_world_collector(ref):
    """Swap collect's episode worlds for the numpy reference world (same state)."""
    new_episode_world = collect._episode_world

    def episode_world(*args, **kwargs):
        world = new_episode_world(*args, **kwargs)
        tr = world.traffic
        fields = {f.name: copy.deepcopy(getattr(tr, f.name)) for f in dataclasses.fields(ref.RefTraffic)}
        fields["road"] = tr.road
        host = ref.RefHostCar(copy.deepcopy(world.host.state), world.host.params)
        return ref.RefWorld(world.road, ref.RefTraffic(**fields), host, world.control_dt, world.physics_dt)

    return new_episode_world, episode_world


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=1200)
    ap.add_argument("--old-frames", type=int, default=300, help="frames for the old (numpy) world (0: skip it)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    cfg = collect.CollectConfig()
    _SCENES.extend(_collect_scenes(cfg, 60, args.seed))
    _RENDERER.append(Renderer(preset("torcs")))
    print(f"floor world states: {len(_SCENES)}, {np.mean([len(w.scene().vehicles) for w, _ in _SCENES]):.1f} "
          "vehicles in view each")
    collect_rate(20, 1, args.seed, cfg)  # warm: kernels loaded, renderer tables
    ref = _reference_module()
    fl, new, fl_old, old = [], [], [], []
    for _ in range(args.repeats):
        fl.append(floor(args.frames, args.workers))
        new.append(collect_rate(args.frames, args.workers, args.seed, cfg))
        if ref is not None and args.old_frames > 0:
            fl_old.append(floor(args.old_frames, args.workers))
            keep, old_world = _old_world_collector(ref)
            collect._episode_world = old_world
            try:
                old.append(collect_rate(args.old_frames, args.workers, args.seed, cfg))
            finally:
                collect._episode_world = keep
    w = args.workers
    print(f"render-only floor, {w} workers, {args.frames} frames: {max(fl):7.1f} frames/s")
    print(f"collect_driving new world step, {w} workers:      {max(new):7.1f} frames/s  "
          f"= {max(fl) / max(new):.2f}x the floor (aim <= 1.5x)")
    if old:
        print(f"render-only floor, {w} workers, {args.old_frames} frames: {max(fl_old):7.1f} frames/s")
        print(f"collect_driving old world step, {w} workers:      {max(old):7.1f} frames/s  "
              f"= {max(fl_old) / max(old):.2f}x the floor")


if __name__ == "__main__":
    main()
