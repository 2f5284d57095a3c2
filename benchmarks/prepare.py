"""prepare_kitti frames/s against the floor (decode every image, read every .bin) on the same
frames and workers, with its peak memory, for this tree and (``--old-rev``) an older one, in
one run.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/prepare.py [--frames 60] [--workers 2] \
        [--old-rev 3cb4e30] [--root R]

Without ``--root`` it builds a folder of copies of the three bundled real KITTI frames
(``--image-3`` adds a copy of each image as ``image_3``, as KITTI has, and an
``ImageSets/train.txt`` naming every frame: only a training split's frames are augmented, so
only they have their ``image_3`` read). Each prepare runs in a
fresh Python process that imports the package, then times ``prepare_kitti(root, out,
workers=…)`` (imports excluded, as in the floor); ``--old-rev`` runs the same call from that
git revision's package (``git archive`` into a temporary folder). The floor (``cv2.imread`` of every image prepare reads —
``image_2`` of every frame, ``image_3`` of the frames of a training split, from prepare's own
split plan —, ``np.fromfile`` of every ``.bin``, the same forked workers with the same malloc setting, warm page cache) is
measured before each prepare; with ``--repeats`` above 1 the trees alternate which runs first
(old, new, new, old, …): at 7,481 frames the second tree's floor came out 11.6 % and 14.0 % under
the first's in the two AB runs of 2026-12-17 (12:11, 12:18; it runs after the first tree's 4.7 GB
of writes, the likely cause, not measured). Before any timing, each tree prepares a 4-frame folder once,
untimed: numba compiles its kernels into the tree's ``__pycache__`` (an unpacked ``--old-rev``
has none), so no tree is timed compiling.

Memory: while a prepare runs, every 20 ms the benchmark reads ``RssAnon`` (anonymous resident
memory: heap, numpy arrays; not the file-backed pages of memory-mapped outputs or the page
cache) and ``VmRSS`` from ``/proc/<pid>/status`` of the prepare process and of each of its
child processes (``/proc/<pid>/task/*/children``), and prints the peak of their sum and of the
largest single process.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import cv2
import numpy as np

from kitti_affordance.core.resources import kitti_sample_root
from kitti_affordance.core.workers import keep_freed_memory
from kitti_affordance.kitti.layout import plan_splits
from kitti_affordance.ranging.prepare import PrepareConfig, augmented_frames

SAMPLE = kitti_sample_root() / "training"
REPO = Path(__file__).resolve().parents[1]
_RUNNER = """
import sys, time
from pathlib import Path
import kitti_affordance
from kitti_affordance.ranging.prepare import prepare_kitti
print(kitti_affordance.__file__, file=sys.stderr)
t0 = time.perf_counter()
prepare_kitti(Path(sys.argv[1]), Path(sys.argv[2]), workers=int(sys.argv[3]), progress=False)
print(time.perf_counter() - t0)
"""


def build_copies(dst: Path, n: int, image_3: bool) -> Path:
    """A KITTI-layout folder of ``n`` copies of the bundled frames (``image_3``: copies of image_2)."""
    dirs = ["image_2", "label_2", "calib", "velodyne"] + (["image_3"] if image_3 else [])
    for d in dirs:
        (dst / "training" / d).mkdir(parents=True, exist_ok=True)
    for i in range(n):
        for d, ext in (("image_2", "png"), ("label_2", "txt"), ("calib", "txt"), ("velodyne", "bin")):
            shutil.copy(SAMPLE / d / f"00000{i % 3}.{ext}", dst / "training" / d / f"{i:06d}.{ext}")
        if image_3:
            shutil.copy(SAMPLE / "image_2" / f"00000{i % 3}.png", dst / "training" / "image_3" / f"{i:06d}.png")
    if image_3:  # a training split, so that prepare reads image_3 (it augments training frames only)
        (dst / "ImageSets").mkdir()
        (dst / "ImageSets" / "train.txt").write_text("".join(f"{i:06d}\n" for i in range(n)))
    return dst


def _floor_one(files: tuple[Path, ...]) -> int:
    n = 0
    for f in files:
        n += cv2.imread(str(f), cv2.IMREAD_COLOR).size if f.suffix == ".png" else np.fromfile(f, np.float32).size
    return n


def floor_tasks(split_dir: Path) -> list[tuple[Path, ...]]:
    """Per frame, the files prepare reads: ``image_2``, ``image_3`` where prepare augments the
    frame (:func:`augmented_frames` of its split plan, with ``use_image_3``) and the file exists,
    and ``velodyne``."""
    cfg = PrepareConfig()
    plan = plan_splits(split_dir)
    folder_of = plan.folder_of()
    tasks = []
    for f, aug in sorted(augmented_frames(plan.ids, cfg).items()):
        folder = folder_of[f]
        cand = [folder / "image_2" / f"{f}.png"] + ([folder / "image_3" / f"{f}.png"] if aug and cfg.use_image_3 else [])
        tasks.append(tuple(p for p in cand + [folder / "velodyne" / f"{f}.bin"] if p.is_file()))
    return tasks


def floor(tasks: list[tuple[Path, ...]], workers: int) -> float:
    """Frames/s of decoding the images and reading the .bin of every task over ``workers``
    forked processes, whose malloc keeps freed memory as prepare's workers do
    (:func:`~kitti_affordance.core.workers.keep_freed_memory`; ≈ 4 % less floor CPU on 1,000 frames)."""
    t0 = time.perf_counter()
    if workers > 1:
        with mp.get_context("fork").Pool(workers, initializer=keep_freed_memory) as pool:
            list(pool.imap_unordered(_floor_one, tasks, chunksize=4))
    else:
        list(map(_floor_one, tasks))
    return len(tasks) / (time.perf_counter() - t0)


def _status_kb(pid: int) -> tuple[int, int]:
    """(RssAnon, VmRSS) of ``pid`` in kB, (0, 0) once it is gone."""
    anon = rss = 0
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("RssAnon:"):
                anon = int(line.split()[1])
            elif line.startswith("VmRSS:"):
                rss = int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        pass
    return anon, rss


def _tree(pid: int) -> list[int]:
    """``pid`` and its descendants (from /proc/<pid>/task/*/children)."""
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        for task in Path(f"/proc/{p}/task").glob("*/children"):
            try:
                todo += [int(c) for c in task.read_text().split()]
            except (FileNotFoundError, ProcessLookupError):
                pass
    return out


def run_prepare(tree: Path, root: Path, out: Path, workers: int) -> dict[str, float]:
    """Run ``prepare_kitti`` of source tree ``tree`` in a fresh process; wall s and peak memory (MB)."""
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
    cmd = [sys.executable, "-c", _RUNNER, str(root), str(out), str(workers)]
    peak = {"anon_sum": 0, "anon_max": 0, "rss_sum": 0}
    t0 = time.perf_counter()
    # cwd: the output's parent, not this checkout (``python -c`` puts the cwd first on sys.path)
    proc = subprocess.Popen(cmd, env=env, cwd=out.parent, stdout=subprocess.PIPE, stderr=subprocess.PIPE)

    def sample() -> None:
        while proc.poll() is None:
            stats = [_status_kb(p) for p in _tree(proc.pid)]
            peak["anon_sum"] = max(peak["anon_sum"], sum(a for a, _ in stats))
            peak["anon_max"] = max(peak["anon_max"], max((a for a, _ in stats), default=0))
            peak["rss_sum"] = max(peak["rss_sum"], sum(r for _, r in stats))
            time.sleep(0.02)

    th = threading.Thread(target=sample)
    th.start()
    res, err = proc.communicate()
    wall = time.perf_counter() - t0
    th.join()
    if proc.returncode != 0:
        raise SystemExit(f"prepare_kitti of {tree} failed ({proc.returncode}): {err.decode()[-2000:]}")
    return {"seconds": float(res.decode().split()[-1]), "process_s": wall, **{k: v / 1024.0 for k, v in peak.items()}}


def old_tree(rev: str, where: Path) -> Path:
    """The package of git revision ``rev`` unpacked into ``where`` (``git archive``)."""
    where.mkdir(parents=True)
    tar = subprocess.run(["git", "-C", str(REPO), "archive", rev, "kitti_affordance"], check=True,
                         capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(where)], input=tar, check=True)
    return where


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--root", type=Path)
    p.add_argument("--frames", type=int, default=60)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--image-3", action="store_true", help="copies also get image_3 (both cameras, as KITTI)")
    p.add_argument("--old-rev", default=None, help="also run this git revision's prepare_kitti (e.g. 3cb4e30)")
    p.add_argument("--repeats", type=int, default=1)
    args = p.parse_args()
    cv2.setNumThreads(1)
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        root = args.root or build_copies(tmp / "kitti", args.frames, args.image_3)
        os.sync()  # the copies' dirty pages written now, not by the flusher beside the first run timed
        split_dir = root / "training" if (root / "training").is_dir() else root
        tasks = floor_tasks(split_dir)
        n = len(tasks)
        n_image_3 = sum(p.parent.name == "image_3" for t in tasks for p in t)
        trees = {"new": REPO}
        if args.old_rev:
            trees = {"old": old_tree(args.old_rev, tmp / "old_tree"), **trees}
        floor(tasks, args.workers)  # warm the page cache
        warm = build_copies(tmp / "warm", 4, image_3=True)
        for name, tree in trees.items():  # untimed: each tree's numba cache built, as a user's second run finds it
            run_prepare(tree, warm, tmp / f"warm_out_{name}", args.workers)
        print(f"frames={n} workers={args.workers}: image_2 {n}, image_3 {n_image_3} (those prepare reads), velodyne "
              f"{sum(p.suffix == '.bin' for t in tasks for p in t)}")
        best: dict[str, tuple] = {}
        ratios: dict[str, list[float]] = {name: [] for name in trees}
        for r in range(args.repeats):  # the trees interleaved, so that the VM's drift reaches both alike,
            # in ABBA order: the tree that runs second follows the other's 5 GB of writes, every other repeat
            for name, tree in (list(trees.items()) if r % 2 == 0 else list(trees.items())[::-1]):
                f_fps = floor(tasks, args.workers)
                res = run_prepare(tree, root, tmp / f"out_{name}_{r}", args.workers)
                # gone before the next run: a kept 5 GB output would push the inputs out of the page cache
                shutil.rmtree(tmp / f"out_{name}_{r}")
                p_fps = n / res["seconds"]
                print(f"  repeat {r} {name}: floor {f_fps:.1f} frames/s, prepare_kitti {p_fps:.1f} frames/s, "
                      f"ratio {f_fps / p_fps:.2f}x", flush=True)
                ratios[name].append(f_fps / p_fps)
                if name not in best or f_fps / p_fps < best[name][0]:
                    best[name] = (f_fps / p_fps, f_fps, p_fps, res)
        for name, (ratio, f_fps, p_fps, res) in best.items():
            print(f"{name:>4}: floor {f_fps:7.1f} frames/s, prepare_kitti {p_fps:7.1f} frames/s "
                  f"({res['seconds']:.2f} s; process with imports {res['process_s']:.2f} s), "
                  f"ratio {ratio:5.2f}x (aim <= 1.3x); peak RssAnon {res['anon_sum']:7.1f} MB all processes, "
                  f"{res['anon_max']:7.1f} MB largest; peak VmRSS {res['rss_sum']:7.1f} MB all")
            if args.repeats > 1:
                print(f"{name:>4}: ratio over the {args.repeats} repeats: median {np.median(ratios[name]):.2f}x "
                      f"({min(ratios[name]):.2f}-{max(ratios[name]):.2f}x); the line above is the best repeat")


if __name__ == "__main__":
    main()
