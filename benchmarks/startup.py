"""prepare_kitti's fixed start-up cost, taken apart, beside the 60-frame floor of the same run.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/startup.py [--repeats 5] [--frames 60] [--workers 2]

Each repeat starts fresh Python processes (numba's cache already built: run ``benchmarks/prepare.py``
or the tests once first) that import the package and then time, with ``time.perf_counter``:

- ``warm cold``: ``kitti.lidar.warm_up_kernels()`` as ``prepare_kitti`` calls it before it forks
  (numba loads the LiDAR kernels from its cache; its first call of any compiled function also
  refreshes its CPU target, which imports ``numba.np.arraymath``, which imports
  ``scipy.linalg.cython_blas`` when SciPy is installed);
- ``scipy.linalg``: the import of ``scipy.linalg`` alone, in a process that has not yet made it;
- ``warm after scipy``: ``warm_up_kernels()`` in a process that imported ``scipy.linalg`` first
  (numba's own share of the cold figure).

The floor is ``benchmarks/prepare.py``'s (``cv2.imread`` of every image prepare reads and
``np.fromfile`` of every ``.bin`` of ``--frames`` copies of the bundled KITTI frames over
``--workers`` forked processes), measured in this process between the repeats; its seconds are
the budget that 1.3× the floor leaves for everything prepare does beyond decoding.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import cv2
from prepare import build_copies, floor, floor_tasks  # benchmarks/prepare.py, beside this script

_PROBE = """
import json, sys, time
import kitti_affordance.kitti.lidar as lidar
out = {}
if sys.argv[1] == "scipy":
    t = time.perf_counter(); import scipy.linalg; out["scipy.linalg"] = time.perf_counter() - t
    t = time.perf_counter(); lidar.warm_up_kernels(); out["warm after scipy"] = time.perf_counter() - t
else:
    t = time.perf_counter(); lidar.warm_up_kernels(); out["warm cold"] = time.perf_counter() - t
print(json.dumps(out))
"""


def probe(kind: str, cwd: Path) -> dict[str, float]:
    """One fresh process's timings (s) of ``kind``: ``cold`` or ``scipy``."""
    env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
    res = subprocess.run([sys.executable, "-c", _PROBE, kind], env=env, cwd=cwd, check=True,
                         capture_output=True, text=True)
    return json.loads(res.stdout.splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    cv2.setNumThreads(1)
    print("load average: %.2f %.2f %.2f on %d cores" % (*os.getloadavg(), os.cpu_count()))
    with tempfile.TemporaryDirectory() as tmp:
        root = build_copies(Path(tmp) / "copies", args.frames, image_3=False)
        tasks = floor_tasks(root / "training")
        floor(tasks, args.workers)  # warm the page cache
        rows: dict[str, list[float]] = {}
        for r in range(args.repeats):
            for kind in ("cold", "scipy"):
                for key, s in probe(kind, Path(tmp)).items():
                    rows.setdefault(key, []).append(s)
            rows.setdefault("floor", []).append(len(tasks) / floor(tasks, args.workers))
            print(f"  repeat {r}: " + ", ".join(f"{k} {v[-1]:.3f} s" for k, v in rows.items()))
    med = {k: statistics.median(v) for k, v in rows.items()}
    print(f"median over {args.repeats}: " + ", ".join(f"{k} {v:.3f} s" for k, v in med.items()))
    print(f"floor of {len(tasks)} frames on {args.workers} workers {med['floor']:.3f} s; 1.3x of it leaves "
          f"{0.3 * med['floor']:.3f} s beyond decoding; the cold warm-up alone is {med['warm cold'] / med['floor']:.2f}x "
          f"the floor, numba's share (after scipy) {med['warm after scipy'] / med['floor']:.2f}x, "
          f"scipy.linalg's import {med['scipy.linalg'] / med['floor']:.2f}x")
    print("load average: %.2f %.2f %.2f" % os.getloadavg())


if __name__ == "__main__":
    main()
