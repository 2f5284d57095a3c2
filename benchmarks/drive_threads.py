"""Closed-loop ``drive`` steps/s by torch thread count, alone and two side by side (run by hand).

    .venv/bin/python benchmarks/drive_threads.py [--km 2] [--threads 1 2]

For each thread count n the ``drive`` command (``--perception convnet``, the shipped
``zoo:affordance``, development road 0) runs as it is installed, in fresh processes with
``OMP_NUM_THREADS=n`` (torch's intra-op threads; ``torch_threads`` of the drive config, when the
tree has it, set to the same n): once alone, then two at once (roads 0 and 1), as the docs'
commands run the evaluation roads. Steps/s are each drive's control steps
(``drive_seed*.json``) over its ``seconds`` (``report.json``: from the drive call's start, the net's
loading included, Python's imports not); the ratio is to the 1-thread drive alone of the same run, the floor.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

DRIVE = Path(sys.executable).with_name("drive")


def start(work: Path, seed: int, km: float, threads: int) -> subprocess.Popen:
    """One ``drive`` process into ``work/seed<seed>/`` with ``threads`` torch threads."""
    out = work / f"seed{seed}"
    out.mkdir(parents=True)
    cfg = out / "drive.yaml"
    cfg.write_text(f"torch_threads: {threads}\n")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    cmd = [str(DRIVE), "--perception", "convnet", "--km", str(km), "--seed", str(seed),
           "--out", str(out / "drive.json"), "--no-progress", "--config", str(cfg)]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def steps_per_s(work: Path, seed: int) -> float:
    """Control steps over the drive's own seconds."""
    out = work / f"seed{seed}"
    steps = json.loads((out / "drive.json").read_text())["steps"]
    return steps / float(json.loads((out / "report.json").read_text())["seconds"])


def run(km: float, threads: int, seeds: list[int]) -> list[float]:
    """Steps/s of drives of ``seeds`` started together, each with ``threads`` threads."""
    with tempfile.TemporaryDirectory() as tmp:
        procs = [start(Path(tmp), s, km, threads) for s in seeds]
        for p in procs:
            _, err = p.communicate()
            if p.returncode != 0:
                raise SystemExit(f"drive failed ({p.returncode}): {err.decode()[-1500:]}")
        return [steps_per_s(Path(tmp), s) for s in seeds]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--km", type=float, default=2.0)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args()
    print("load average: %.2f %.2f %.2f on %d cores" % (*os.getloadavg(), os.cpu_count()))
    floor = None
    for n in args.threads:
        for seeds in ([0], [0, 1]):
            rates = run(args.km, n, seeds)
            floor = floor or (rates[0] if n == 1 and len(seeds) == 1 else None)
            ratio = "" if floor is None else "  (" + ", ".join(f"{r / floor:.2f}x" for r in rates) + " the floor)"
            print(f"  threads {n}, {len(seeds)} drive(s) at once: "
                  + ", ".join(f"{r:.1f} steps/s = {r / 10:.1f}x real time" for r in rates) + ratio, flush=True)
    print("load average: %.2f %.2f %.2f" % os.getloadavg())


if __name__ == "__main__":
    main()
