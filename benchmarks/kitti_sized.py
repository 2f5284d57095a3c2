"""A KITTI-sized object folder (7,481 frames, both cameras, ImageSets train/val 3,712/3,769 drawn
with ``default_rng(0)``) made of hard links to the frames of a smaller KITTI-layout set (frame i
links to the (i mod n)-th labelled frame of its ``training/``): a 7,481-frame prepare benchmark
without 28 GB of copies (the same file read twice comes from the page cache, for the floor and
prepare alike).

    .venv/bin/python benchmarks/kitti_sized.py SRC_ROOT DST_ROOT
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/prepare.py --root DST_ROOT --workers 2 --old-rev 6a4e69d
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

from kitti_affordance.kitti.layout import frame_ids

FILES = {"image_2": "png", "image_3": "png", "label_2": "txt", "calib": "txt", "velodyne": "bin"}
N_FRAMES, N_TRAIN = 7481, 3712


def build(src: Path, dst: Path) -> None:
    """Hard-link ``dst/training/*`` to ``src/training/*`` and write ``dst/ImageSets``."""
    have = frame_ids(src / "training")
    for d, ext in FILES.items():
        (dst / "training" / d).mkdir(parents=True, exist_ok=True)
        for i in range(N_FRAMES):
            link = dst / "training" / d / f"{i:06d}.{ext}"
            if not link.exists():
                os.link(src / "training" / d / f"{have[i % len(have)]}.{ext}", link)
    perm = np.random.default_rng(0).permutation(N_FRAMES)
    (dst / "ImageSets").mkdir(exist_ok=True)
    for name, ids in (("train", perm[:N_TRAIN]), ("val", perm[N_TRAIN:])):
        (dst / "ImageSets" / f"{name}.txt").write_text("".join(f"{i:06d}\n" for i in sorted(ids)))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("src", type=Path, help="a KITTI-layout root with training/ (both cameras, velodyne)")
    p.add_argument("dst", type=Path, help="the folder to build (same file system as src)")
    args = p.parse_args()
    build(args.src, args.dst)
    print(f"built {args.dst}: {N_FRAMES} frames, train/val {N_TRAIN}/{N_FRAMES - N_TRAIN}")


if __name__ == "__main__":
    main()
