"""Simulator speed: camera frames/s (280×210, 1242×375), LiDAR scans/s, exporter frames/s.

Run by hand: ``OMP_NUM_THREADS=1 python benchmarks/sim.py [--frames 20] [--workers 2]``.
Prints one line per figure. The scenes are exporter scenes (seed 0), so they hold typical
traffic (≈ 8–15 vehicles). The world's simulated steps/s (traffic + host) is the driving
engineer's part and is measured in its own benchmark.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from kitti_affordance.sim.camera import preset
from kitti_affordance.sim.export import FrameMaker, SyntheticConfig, draw_scene, make_synthetic_kitti
from kitti_affordance.sim.lidar import Lidar
from kitti_affordance.sim.render import Renderer


def _rate(fn, scenes, repeat: int) -> float:
    fn(scenes[0])
    t0 = time.perf_counter()
    for i in range(repeat):
        fn(scenes[i % len(scenes)])
    return repeat / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=20, help="exporter frames")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    cfg = SyntheticConfig()
    maker = FrameMaker(cfg)
    scenes = [maker.snap(draw_scene(cfg, 0, i)[0]) for i in range(20)]
    print(f"vehicles per scene: {np.mean([len(s.vehicles) for s in scenes]):.1f}")
    for name in ("torcs", "kitti"):
        r = Renderer(preset(name))
        fps = _rate(r.render, scenes, 400 if name == "torcs" else 60)
        print(f"camera {name} {r.camera.width}x{r.camera.height}: {fps:.0f} frames/s (one core)")
    lidar = Lidar()
    rng = np.random.default_rng(0)
    print(f"lidar 64 x 1800 rays: {_rate(lambda s: lidar.scan(s, rng), scenes, 20):.1f} scans/s (one core)")
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        make_synthetic_kitti(Path(tmp) / "set", args.frames, 0, workers=args.workers, config=cfg, progress=False)
        dt = time.perf_counter() - t0
    print(f"exporter: {args.frames / dt:.1f} frames/s with {args.workers} workers "
          f"({args.frames} frames incl. worker start-up)")


if __name__ == "__main__":
    main()
