"""Simulator speed: camera frames/s (280×210, 1242×375), LiDAR scans/s, exporter frames/s.

Run by hand: ``OMP_NUM_THREADS=1 python benchmarks/sim.py [--frames 40] [--workers 2] [--png-compression 1]``.
Prints one line per figure. The scenes are exporter scenes (seed 0), so they hold typical
traffic (≈ 11 vehicles). Each figure is given twice: from wall-clock time (what a user sees on
this machine now) and from the CPU time the work used (``time.process_time``; for the exporter
the CPU time of the worker processes too, via ``resource.getrusage``), which is what the code
costs on a core of its own: on a shared, loaded machine the wall-clock figure is lower. The
world's simulated steps/s (traffic + host) is the driving engineer's part and is measured in its
own benchmark.
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

from kitti_affordance.sim.camera import preset
from kitti_affordance.sim.export import FrameMaker, SyntheticConfig, draw_scene, make_synthetic_kitti
from kitti_affordance.sim.lidar import Lidar
from kitti_affordance.sim.render import Renderer


def _rate(fn, scenes, repeat: int) -> tuple[float, float, float]:
    """(calls/s by wall clock, calls/s by this process's CPU time, calls/s from the median
    wall time of one call). On a loaded machine a ~1 ms call mostly runs within one time slice,
    so the median is close to the cost on a free core, while the totals count preemption."""
    for s in scenes:  # warm up: per-road tables and atlases are built on first use
        fn(s)
    each = np.empty(repeat)
    t0, c0 = time.perf_counter(), time.process_time()
    for i in range(repeat):
        t = time.perf_counter()
        fn(scenes[i % len(scenes)])
        each[i] = time.perf_counter() - t
    return repeat / (time.perf_counter() - t0), repeat / (time.process_time() - c0), 1.0 / float(np.median(each))


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=40, help="exporter frames")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--png-compression", type=int, default=1, help="exporter PNG zlib level (0 = stored)")
    args = ap.parse_args()
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    cfg = SyntheticConfig(png_compression=args.png_compression)
    maker = FrameMaker(cfg)
    scenes = [maker.snap(draw_scene(cfg, 0, i)[0]) for i in range(20)]
    print(f"vehicles per scene: {np.mean([len(s.vehicles) for s in scenes]):.1f}")
    for name in ("torcs", "kitti"):
        r = Renderer(preset(name))
        wall, cpu, med = _rate(r.render, scenes, 2000 if name == "torcs" else 300)
        print(f"camera {name} {r.camera.width}x{r.camera.height}: {wall:.0f} frames/s wall, {cpu:.0f} frames/s "
              f"per CPU-second, {med:.0f} frames/s from the median frame time (one core)")
    lidar = Lidar()
    rng = np.random.default_rng(0)
    wall, cpu, med = _rate(lambda s: lidar.scan(s, rng), scenes, 100)
    print(f"lidar 64 x 1800 rays: {wall:.1f} scans/s wall, {cpu:.1f} scans/s per CPU-second, {med:.1f} scans/s "
          f"from the median scan time (one core)")
    with tempfile.TemporaryDirectory() as tmp:
        t0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
        make_synthetic_kitti(Path(tmp) / "set", args.frames, 0, workers=args.workers, config=cfg, progress=False)
        dt = time.perf_counter() - t0
        cpu = time.process_time() - c0 + _children_cpu() - k0
    print(f"exporter (PNG level {args.png_compression}): {args.frames / dt:.1f} frames/s wall with {args.workers} workers "
          f"({args.frames} frames incl. "
          f"worker start-up); {cpu / args.frames * 1000:.0f} CPU-ms a frame = "
          f"{args.workers * args.frames / cpu:.1f} frames/s if the {args.workers} workers had a core each")


if __name__ == "__main__":
    main()
