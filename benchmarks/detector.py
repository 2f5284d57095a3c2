"""DPM detector speed at KITTI resolution (1242×375) on CPU, beside the floor of one HOG pyramid.

Run by hand on a quiet machine:

    python benchmarks/detector.py [--model W/model.npz] [--frames N] [--threads T]
                                  [--labels-root R [--max-frames M]]

Prints, per path — ``reference`` (today's numpy features and scoring, every row), ``fast``
(compiled kernels, every row: the same detections) and ``fast+band`` (only where a vehicle on
the ground can stand, the default of ``evaluate --baseline proj``) — the median milliseconds of
the feature pyramid, of the filters + distance transform and of a whole ``detect`` (with NMS),
and frames/s. The floor: one HOG pyramid of the same scales by OpenCV's ``HOGDescriptor``
(8 px cells, 2×2-cell blocks, 9 bins, one window per level covering the image) and the ratio of
each path's pyramid to it. Without ``--model`` the filters are random with the shapes of
``configs/dpm_car.yaml`` (speed depends on the shapes, not the weights).

``--labels-root R`` (a KITTI folder with label_2/, calib/, image_2/; ``--frame-list F`` picks its
frames, e.g. ``R/ImageSets/val.txt``): the ground band's recall ceiling, the share of Moderate Car / Van boxes whose bottom edge lies in the band; with
``--model`` also AP (official R40 and exact, Moderate) of the detector with and without the band
on those frames.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import cv2
import numpy as np
import torch

from kitti_affordance.core.config import load_config
from kitti_affordance.core.resources import config_path, kitti_sample_root
from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.images import read_image
from kitti_affordance.kitti.labels import read_labels
from kitti_affordance.kitti.layout import resolve_split_dir
from kitti_affordance.ranging.baselines.ap import MODERATE, average_precision
from kitti_affordance.ranging.baselines.dpm.detect import (
    GroundBand,
    banded_pyramid,
    detect,
    pyramid_for,
    to_objects,
)
from kitti_affordance.ranging.baselines.dpm.features import pyramid_scales
from kitti_affordance.ranging.baselines.dpm.model import Component, DPMModel, score_pyramid
from kitti_affordance.ranging.baselines.dpm.train import DPMTrainConfig

SAMPLE = kitti_sample_root() / "training"


def random_model(cfg: DPMTrainConfig, seed: int = 0) -> DPMModel:
    rng = np.random.default_rng(seed)
    comps = []
    for aspect in (1.25, 2.5)[: cfg.n_components]:
        rh = cfg.root_height_cells
        rw = int(round(aspect * rh))
        ps = cfg.part_size_cells
        anchors = np.stack([rng.integers(0, 2 * rh - ps + 1, cfg.n_parts), rng.integers(0, 2 * rw - ps + 1, cfg.n_parts)], 1)
        comps.append(Component(rng.normal(0, 0.05, (rh, rw, 31)).astype(np.float32),
                               rng.normal(0, 0.05, (cfg.n_parts, ps, ps, 31)).astype(np.float32),
                               anchors, np.tile(np.float32([0, 0.1, 0, 0.1]), (cfg.n_parts, 1)), -1.0))
    return DPMModel(comps, cfg.sbin, cfg.interval, cfg.max_scale, cfg.min_scale, cfg.deform_radius,
                    threshold=cfg.detect_threshold)


def opencv_pyramid(model: DPMModel, rgb: np.ndarray) -> None:
    """One HOG pyramid of the model's scales by OpenCV (the fastest HOG code at hand)."""
    h, w = rgb.shape[:2]
    min_cells = (min(c.root_shape[0] for c in model.components), min(c.root_shape[1] for c in model.components))
    for s in pyramid_scales(h, w, model.sbin, model.interval, model.max_scale, min_cells, model.min_scale):
        img = rgb if abs(s - 1) < 1e-9 else cv2.resize(rgb, (int(round(w * s)), int(round(h * s))),
                                                        interpolation=cv2.INTER_AREA)
        win = (img.shape[1] // 8 * 8, img.shape[0] // 8 * 8)
        cv2.HOGDescriptor(win, (16, 16), (8, 8), (8, 8), 9).compute(img[: win[1], : win[0]])


def _median_ms(fn, frames: list) -> float:
    ts = []
    for item in frames:
        t0 = time.perf_counter()
        fn(item)
        ts.append(time.perf_counter() - t0)
    return 1000 * float(np.median(ts))


def speed(model: DPMModel, frames: list[tuple[np.ndarray, float]]) -> None:
    band = GroundBand()
    floor = _median_ms(lambda f: opencv_pyramid(model, f[0]), frames)
    print(f"floor: one HOG pyramid by OpenCV HOGDescriptor: median {floor:.1f} ms")
    paths = {
        "reference": (lambda f: (pyramid_for(model, f[0], reference=True), None), True, None),
        "fast": (lambda f: (pyramid_for(model, f[0]), None), False, None),
        "fast+band": (lambda f: banded_pyramid(model, f[0], f[1], band), False, band),
    }
    for name, (pyr_fn, ref, b) in paths.items():
        detect(model, frames[0][0], horizon_row=frames[0][1], band=b, reference=ref)  # warm-up / compile
        t_pyr = _median_ms(pyr_fn, frames)
        built = [pyr_fn(f) for f in frames]
        t_score = _median_ms(lambda pr: score_pyramid(model, pr[0], rows=pr[1], reference=ref), built)
        t_all = _median_ms(lambda f: detect(model, f[0], horizon_row=f[1], band=b, reference=ref), frames)
        print(f"{name:>10}: pyramid {t_pyr:7.1f} ms ({t_pyr / floor:4.2f}x the floor), filters + DT "
              f"{t_score:6.1f} ms, detect {t_all:7.1f} ms = {1000 / t_all:5.2f} frames/s at 1242x375")


def band_recall(model: DPMModel | None, root: Path, max_frames: int, frame_list: Path | None) -> None:
    split = resolve_split_dir(root)
    band = GroundBand()
    ids = frame_list.read_text().split() if frame_list else sorted(p.stem for p in (split / "label_2").glob("*.txt"))
    ids = ids[:max_frames or None]
    n_in = n_all = 0
    gts, with_band, without = {}, {}, {}
    for fid in ids:
        labels = read_labels(split / "label_2" / f"{fid}.txt")
        cy = float(Calibration.from_file(split / "calib" / f"{fid}.txt").P2[1, 2])
        boxes = np.array([o.bbox for o in labels if o.type in ("Car", "Van") and o.truncated <= 0.3
                          and o.occluded <= 1 and o.bbox[3] - o.bbox[1] > 25]).reshape(-1, 4)
        n_in += int(band.contains(boxes, cy).sum())
        n_all += len(boxes)
        if model is not None:
            rgb = read_image(split / "image_2" / f"{fid}.png")
            gts[fid] = labels
            with_band[fid] = to_objects(detect(model, rgb, horizon_row=cy, band=band))
            without[fid] = to_objects(detect(model, rgb))
    print(f"ground band recall ceiling: {n_in} of {n_all} Moderate Car/Van boxes in the band "
          f"({100 * n_in / max(n_all, 1):.2f} %) over {len(ids)} frames of {split}")
    if model is not None:
        for name, det in (("without band", without), ("with band", with_band)):
            r = average_precision(gts, det, "Car", MODERATE)
            print(f"AP Car Moderate {name}: official R40 {100 * (r['ap'] or 0):.2f}, "
                  f"exact R40 {100 * (r['ap_r40_exact'] or 0):.2f} (valid cars {r['n_gt']})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", type=Path)
    ap.add_argument("--config", type=Path, default=config_path("dpm_car"))
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--labels-root", type=Path, help="KITTI folder for the ground band's recall cost")
    ap.add_argument("--max-frames", type=int, default=0, help="frames of --labels-root (0: all)")
    ap.add_argument("--frame-list", type=Path, help="ids of --labels-root to use (e.g. its ImageSets/val.txt)")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    cv2.setNumThreads(args.threads)
    model = DPMModel.load(args.model) if args.model else random_model(load_config(args.config, DPMTrainConfig))
    frames = []
    for p in sorted((SAMPLE / "image_2").glob("*.png")):
        img = read_image(p)
        if img.shape[:2] == (375, 1242):  # 000000 is 1224×370
            frames.append((img, float(Calibration.from_file(SAMPLE / "calib" / f"{p.stem}.txt").P2[1, 2])))
    frames = [frames[i % len(frames)] for i in range(args.frames)]
    print(f"model: {'random' if args.model is None else args.model}, components {len(model.components)}, "
          f"root shapes {[c.root_shape for c in model.components]}, parts {model.components[0].n_parts}, "
          f"root levels {len(pyramid_for(model, frames[0][0]).root_levels())}, threads {args.threads}, "
          f"frames {args.frames}")
    speed(model, frames)
    if args.labels_root is not None:
        band_recall(model if args.model else None, args.labels_root, args.max_frames, args.frame_list)


if __name__ == "__main__":
    main()
