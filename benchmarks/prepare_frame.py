"""``process_frame``'s time a frame in one process (no pool, no writing): what a worker of
``prepare_kitti`` spends on one frame, for this tree and (``--old-rev``) an older one, each with
the forked workers' malloc setting (``keep_freed_memory``) and without it (a ``workers=1`` run),
interleaved.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/prepare_frame.py --root K7481 [--frames 600] \
        [--old-rev 1690a41] [--repeats 2]

Each measurement is a fresh Python process (``PYTHONPATH`` = the tree) that warms the compiled
kernels and the page cache on the first 5 frames, then times ``process_frame`` over the first
``--frames`` frames of the sorted frame ids (augmented as prepare would: image_3 and mirror
for the frames of a training split) and prints the mean ms a frame, and ``cv2.imread`` of the
same images alone (the decoding floor inside it).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from prepare import REPO, old_tree  # benchmarks/prepare.py, beside this script

_RUNNER = """
import sys, time
from pathlib import Path
import cv2
from kitti_affordance.core.workers import keep_freed_memory
from kitti_affordance.kitti.frames import KittiFolder
from kitti_affordance.kitti.layout import plan_splits
from kitti_affordance.kitti.lidar import warm_up_kernels
from kitti_affordance.ranging import area_resize
from kitti_affordance.ranging.prepare import PrepareConfig, augmented_frames, process_frame
root, n, keep = Path(sys.argv[1]), int(sys.argv[2]), sys.argv[3] == "keep"
if keep:
    keep_freed_memory()
cv2.setNumThreads(1)
folder = KittiFolder.find(root).resolve()
cfg = PrepareConfig()
aug = augmented_frames(plan_splits(folder.split_dir).ids, cfg)
ids = sorted(aug)[:n]
warm_up_kernels(); area_resize.warm_up()
for f in ids[:5]:
    process_frame(folder, f, aug[f], cfg)
images = [folder.paths(f).image_2 for f in ids] + [folder.paths(f).image_3 for f in ids
                                                   if aug[f] and folder.paths(f).image_3.is_file()]
t0 = time.perf_counter()
for f in ids:
    process_frame(folder, f, aug[f], cfg)
t1 = time.perf_counter()
for p in images:
    cv2.imread(str(p), cv2.IMREAD_COLOR_RGB)
t2 = time.perf_counter()
print((t1 - t0) / len(ids) * 1e3, (t2 - t1) / len(ids) * 1e3)
"""


def run(tree: Path, root: Path, frames: int, malloc: str, cwd: Path) -> tuple[float, float]:
    """(process_frame ms a frame, imread ms a frame) of ``tree`` in a fresh process."""
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
    out = subprocess.run([sys.executable, "-c", _RUNNER, str(root), str(frames), malloc], env=env, cwd=cwd,
                         capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"{tree}: {out.stderr[-2000:]}")
    ms, decode = (float(v) for v in out.stdout.split())
    return ms, decode


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--root", type=Path, required=True)
    p.add_argument("--frames", type=int, default=600)
    p.add_argument("--old-rev", default=None)
    p.add_argument("--repeats", type=int, default=2)
    args = p.parse_args()
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        trees = {"new": REPO}
        if args.old_rev:
            trees = {"old": old_tree(args.old_rev, tmp / "old_tree"), **trees}
        for name, tree in trees.items():  # untimed: numba's cache of each tree built
            run(tree, args.root, 6, "keep", tmp)
        for r in range(args.repeats):
            order = list(trees.items()) if r % 2 == 0 else list(trees.items())[::-1]
            for malloc in ("keep", "default"):
                for name, tree in order:
                    ms, decode = run(tree, args.root, args.frames, malloc, tmp)
                    print(f"  repeat {r} {name:>3} malloc {malloc:<7}: process_frame {ms:6.2f} ms a frame "
                          f"(imread alone {decode:5.2f} ms: {ms / decode:.2f}x)", flush=True)


if __name__ == "__main__":
    main()
