"""The README's main job on the embedded default data.

Runs ``prepare_kitti`` on the three bundled real KITTI frames and prints their closest-car
targets. (Later stages, the synthetic data set, the nets, the baseline and the drive, are added
as they land.)
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

from kitti_affordance.cli.common import run_command, setup_logging
from kitti_affordance.prepare import prepare_kitti

log = logging.getLogger(__name__)

PACKAGE_ROOT = Path(__file__).resolve().parent
REPO_ROOT = PACKAGE_ROOT.parent
SAMPLE_ROOT = REPO_ROOT / "tests" / "data" / "kitti_sample"


def run_demo(out: Path) -> dict:
    """Run every demo stage into ``out``; returns the timings per stage (s)."""
    out.mkdir(parents=True, exist_ok=True)
    timings = {}
    t0 = time.time()
    report = prepare_kitti(SAMPLE_ROOT, out / "kitti_sample_prepared")
    timings["prepare_kitti_sample"] = round(time.time() - t0, 2)
    print(f"[demo] prepare_kitti on the bundled KITTI frames: {report['frames_read']} frames")
    print((out / "kitti_sample_prepared" / "frame_targets.csv").read_text())
    return timings


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="kitti_affordance.demo", description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=REPO_ROOT / "demo_out")
    args = p.parse_args(argv)
    setup_logging()
    return run_command("demo", lambda: (run_demo(args.out.resolve()), 0)[1])


if __name__ == "__main__":
    raise SystemExit(main())
