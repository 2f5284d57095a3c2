"""Closed-loop steps/s (run by hand): gt (no rendering), and render + affordance ConvNet
inference (small nets, the light one of configs/affordance_light.yaml among them, and the paper net; untrained weights: the speed does not depend on them) on CPU,
batch 1 under torch.inference_mode, contiguous (NCHW) and channels_last weights; the light gated
net with mirror test-time averaging (``mirror_tta``: the net twice a step) and as the output average
of 2 or 3 nets (``members``, driving/ensemble.py); routed pairs of width-2.0 and width-1.5 + 2.0 nets (driving/routing.py);
and the render alone.

    .venv/bin/python benchmarks/drive.py [--steps 300]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from kitti_affordance.driving.controller import Controller
from kitti_affordance.driving.nets import AffordancePredictor, AffordanceSpec, build_affordance_net
from kitti_affordance.sim.camera import preset
from kitti_affordance.sim.render import Renderer
from kitti_affordance.sim.traffic import TrafficParams
from kitti_affordance.sim.world import World


def run(steps: int, predictor: AffordancePredictor | None, render_only: bool = False) -> float:
    rng = np.random.default_rng(0)
    world = World.random(rng, n_lanes=3, length=steps * 3.0 + 500, traffic=TrafficParams())
    ctrl = Controller()
    renderer = Renderer(preset("torcs")) if predictor is not None or render_only else None
    t0 = time.perf_counter()
    for _ in range(steps):
        if predictor is None:
            if render_only:
                renderer.render(world.scene())
            ind = world.indicators()
        else:
            with torch.inference_mode():
                ind = predictor.predict(renderer.render(world.scene())[None])[0]
        cmd = ctrl.step(ind, world.host.state.v)
        world.step(cmd.steer, cmd.throttle, cmd.brake)
    return steps / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=300)
    args = ap.parse_args()
    torch.set_num_threads(1)
    print(f"torch threads: {torch.get_num_threads()}")
    r = run(args.steps, None)
    print(f"gt (no rendering): {r:.0f} steps/s = {r / 10:.1f}x real time at 10 Hz")
    r = run(max(50, args.steps // 3), None, render_only=True)
    print(f"render only (+ gt indicators): {r:.1f} steps/s = {r / 10:.1f}x real time at 10 Hz")
    for model, width, scale in (("small", 0.5, 0.5), ("small", 1.0, 0.5), ("small", 0.5, 1.0), ("small", 1.0, 1.0),
                                 ("paper", 1.0, 1.0)):
        spec = AffordanceSpec(task="affordance", model=model, width=width, input_scale=scale)
        for fmt in ("contiguous", "channels_last"):
            net = build_affordance_net(spec)
            if fmt == "channels_last":
                net = net.to(memory_format=torch.channels_last)
            r = run(max(50, args.steps // 3), AffordancePredictor(net, spec))
            print(f"render + {model} net (width {width}, input_scale {scale}, {fmt}): {r:.1f} steps/s = {r / 10:.1f}x real time at 10 Hz")
    for width, tta, k in ((0.5, False, 1), (0.5, True, 1), (1.0, False, 1), (1.0, True, 1), (1.0, False, 2),
                          (1.0, True, 2), (1.0, False, 3)):  # the shipped gated nets' shapes; k: nets averaged
        spec = AffordanceSpec(task="affordance", model="small", width=width, input_scale=0.5, gated=True, members=k)
        r = run(max(50, args.steps // 3), AffordancePredictor(build_affordance_net(spec), spec, mirror_tta=tta))
        print(f"render + small gated net (width {width}, input_scale 0.5, members {k}), mirror_tta {tta}: "
              f"{r:.1f} steps/s = {r / 10:.1f}x real time at 10 Hz")
    for widths, tta in (((2.0, 2.0), False), ((2.0, 2.0), True), ((1.5, 2.0), True)):  # routed pairs (driving/routing.py)
        spec = AffordanceSpec(task="affordance", model="small", width=max(widths), input_scale=0.5, gated=True,
                              members=2, routed=True, member_widths=widths)
        r = run(max(50, args.steps // 3), AffordancePredictor(build_affordance_net(spec), spec, mirror_tta=tta))
        print(f"render + routed pair of small gated nets (widths {widths[0]} and {widths[1]}, input_scale 0.5), "
              f"mirror_tta {tta}: {r:.1f} steps/s = {r / 10:.1f}x real time at 10 Hz")


if __name__ == "__main__":
    main()
