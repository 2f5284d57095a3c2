"""GPU check (run by hand; prints figures): the paper's near, far and affordance AlexNets trained
for a fixed time each with AMP and DataLoader workers, then the fused near+far inference speed.

Sized for about 8 minutes of one H100 with the defaults (data ≈ 1–2 min on 16 cores, three
trainings of ``--seconds`` 100 each, inference ≈ 20 s). Runs through the toolkit's own code:
``make_synthetic_kitti`` + ``prepare_kitti`` and ``collect_driving`` (unless ``--prepared`` /
``--driving`` name existing sets), then ``train`` with ``configs/near.yaml``, ``far.yaml`` and
``affordance.yaml`` (the paper's nets and settings) overridden only in ``iterations`` (large),
``max_minutes`` (= ``--seconds``), ``workers``, ``device`` and ``amp: true``. Prints per net
images/s (median of the logged intervals after the first, and overall), the train loss of the
last logged interval and the validation MAE at the end; then fused frames/s (near + far net on
test images of the prepared set, decode, fusion rule) at batch 1 and ``--fused-batch`` (64).

    python benchmarks/gpu.py                                  # on the GPU machine
    python benchmarks/gpu.py --device cpu --seconds 5 --prepared P --driving D --workers 1 --batch-size 4 --val-samples 8 --fused-batch 4
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import pandas as pd
import torch
import yaml

from kitti_affordance.core.config import read_yaml_mapping
from kitti_affordance.core.resources import config_path

NETS = (("near", "near.yaml"), ("far", "far.yaml"), ("affordance", "affordance.yaml"))


def make_data(work: Path, frames: int, driving_frames: int, workers: int) -> tuple[Path, Path]:
    """A synthetic KITTI-layout set (prepared) and a collect_driving set under ``work``."""
    from kitti_affordance.driving.collect import collect_driving
    from kitti_affordance.ranging.prepare import prepare_kitti
    from kitti_affordance.sim.export import make_synthetic_kitti

    t0 = time.perf_counter()
    make_synthetic_kitti(work / "synth", frames, 0, workers=workers, progress=False)
    prepare_kitti(work / "synth", work / "prepared", workers=workers, progress=False)
    t1 = time.perf_counter()
    collect_driving(work / "driving", driving_frames, seed=0, progress=False)
    print(f"data: {frames} synthetic KITTI frames + prepare {t1 - t0:.0f} s; "
          f"{driving_frames} driving frames {time.perf_counter() - t1:.0f} s")
    return work / "prepared", work / "driving"


def train_for(name: str, config: str, data: Path, work: Path, seconds: float, workers: int,
              device: str, val_samples: int = 512, batch_size: int | None = None) -> dict[str, Any]:
    """Train the paper net of ``config`` for ``seconds`` on ``data``; returns its figures."""
    from kitti_affordance.driving.train import train_affordance
    from kitti_affordance.ranging.train import train_range

    cfg = dict(read_yaml_mapping(config_path(config)))
    cfg.update(iterations=10**9, max_minutes=seconds / 60.0, workers=workers, device=device, amp=True,
               val_every=10**9, val_max_samples=val_samples, log_every=10)
    if batch_size:
        cfg["batch_size"] = batch_size
    run = work / f"run_{name}"
    cfg_file = work / f"{name}.yaml"
    cfg_file.write_text(yaml.safe_dump(cfg))
    if name == "affordance":
        summary = train_affordance(cfg_file, data, run)
    else:
        summary = train_range(cfg_file, data, run, progress=False)
    log = pd.read_csv(run / "log.csv")
    speed = pd.read_csv(run / "speed.csv")  # images/s of each logged interval (the loop's speed log)
    rates = speed["images_per_s"].dropna().tolist()[1:] or speed["images_per_s"].dropna().tolist()
    images = int(summary["iterations_to"]) * int(cfg["batch_size"])
    return {"net": name, "iterations": summary["iterations_to"], "images": images,
            "images_per_s": statistics.median(rates) if rates else float("nan"),
            "overall_images_per_s": images / max(summary["seconds"], 1e-9),
            "loss": float(log["loss"].iloc[-1]), "val_mae": summary.get("best_val_mae"),
            "amp": summary.get("amp"), "device": summary.get("device"), "best": run / "best.pt"}


def fused_rate(prepared: Path, near_ckpt: Path, far_ckpt: Path, device: str, batch: int, repeats: int) -> float:
    """Frames/s of the fused pair on test images: both nets (AMP on CUDA), decode, fusion rule."""
    import numpy as np

    from kitti_affordance.ranging.datasets import RangeSamples
    from kitti_affordance.ranging.evaluate import load_range_net
    from kitti_affordance.ranging.fusion import fuse
    from kitti_affordance.ranging.normalise import decode

    dev = torch.device(device)
    near, _ = load_range_net(near_ckpt, "near")
    far, _ = load_range_net(far_ckpt, "far")
    near, far = near.to(dev), far.to(dev)
    sets = [RangeSamples(prepared, r, "test", unaugmented=True) for r in ("near", "far")]
    n = min(len(s) for s in sets)
    idx = np.arange(batch) % n
    x_near, x_far = (s.batch(idx).to(dev) for s in sets)

    def step() -> None:
        with torch.inference_mode(), torch.autocast(dev.type, enabled=dev.type == "cuda"):
            a = decode(near(x_near).float(), "near").cpu().numpy()
            b = decode(far(x_far).float(), "far").cpu().numpy()
        fuse(a, b)

    for _ in range(3):
        step()
    if dev.type == "cuda":
        torch.cuda.synchronize()
    t0 = time.perf_counter()
    for _ in range(repeats):
        step()
    return batch * repeats / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--seconds", type=float, default=100.0, help="training time per net")
    ap.add_argument("--workers", type=int, default=min(8, os.cpu_count() or 1), help="DataLoader workers")
    ap.add_argument("--frames", type=int, default=600, help="synthetic KITTI frames to make (no --prepared)")
    ap.add_argument("--driving-frames", type=int, default=4000, help="collect_driving frames (no --driving)")
    ap.add_argument("--prepared", type=Path, default=None, help="an existing prepared set")
    ap.add_argument("--driving", type=Path, default=None, help="an existing collect_driving set")
    ap.add_argument("--work", type=Path, default=None, help="work folder (default: a temporary one)")
    ap.add_argument("--fused-batch", type=int, default=64, help="the larger batch of the fused inference")
    ap.add_argument("--val-samples", type=int, default=512, help="validation samples scored after the run")
    ap.add_argument("--batch-size", type=int, default=None, help="override the configs' batch (default: theirs)")
    args = ap.parse_args()
    work = args.work or Path(tempfile.mkdtemp(prefix="ka_gpu_"))
    work.mkdir(parents=True, exist_ok=True)
    name = torch.cuda.get_device_name(0) if args.device.startswith("cuda") and torch.cuda.is_available() else "cpu"
    print(f"torch {torch.__version__}, device {args.device} ({name}), {args.workers} loader workers, "
          f"{args.seconds:g} s per net, work {work}")
    prepared, driving = args.prepared, args.driving
    if prepared is None or driving is None:
        made_p, made_d = make_data(work, args.frames, args.driving_frames, max(1, os.cpu_count() or 1))
        prepared, driving = prepared or made_p, driving or made_d
    rows = []
    for net, cfg in NETS:
        rows.append(train_for(net, cfg, driving if net == "affordance" else prepared, work, args.seconds,
                              args.workers, args.device, args.val_samples, args.batch_size))
        r = rows[-1]
        print(f"{net}: {r['iterations']} it. ({r['images']} images) on {r['device']} amp={r['amp']}: "
              f"{r['images_per_s']:.4g} images/s (overall {r['overall_images_per_s']:.4g}), "
              f"loss after the run {r['loss']:.4g}, val MAE {r['val_mae']}", flush=True)
    print("| net | iterations | images/s (median) | images/s (overall) | train loss after | val MAE |")
    print("|---|---:|---:|---:|---:|---:|")
    for r in rows:
        val = "n/a" if r["val_mae"] is None else f"{r['val_mae']:.3f}"
        print(f"| {r['net']} (paper AlexNet) | {r['iterations']} | {r['images_per_s']:.4g} | "
              f"{r['overall_images_per_s']:.4g} | {r['loss']:.4g} | {val} |")
    reps = 2 if args.device == "cpu" else 50
    for batch in (1, args.fused_batch):
        rate = fused_rate(prepared, rows[0]["best"], rows[1]["best"], args.device, batch, reps)
        print(f"fused near+far inference, batch {batch}: {rate:.1f} frames/s")


if __name__ == "__main__":
    main()
