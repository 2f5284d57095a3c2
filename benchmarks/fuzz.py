"""Long hostile-input runs: every reader's property test with thousands of examples.

Runs the ``fuzz``-marked tests of ``tests/robustness/`` (deselected in the normal suite) through
pytest with ``--examples`` examples each (fresh random examples every run, unlike the suite's
derandomized ones) and prints, per reader, the outcome, the examples and the seconds taken.

    python benchmarks/fuzz.py --examples 3000          # about 1 min per reader on one core
    python benchmarks/fuzz.py --examples 500 -k labels # one reader
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import pytest

ROBUSTNESS_TESTS = Path(__file__).resolve().parents[1] / "tests" / "robustness"


class _Timings:
    """A pytest plugin that keeps each test's outcome and call duration."""

    def __init__(self) -> None:
        self.rows: list[tuple[str, str, float]] = []

    def pytest_runtest_logreport(self, report) -> None:  # noqa: ANN001 - pytest's hook signature
        if report.when == "call" or (report.when == "setup" and report.outcome != "passed"):
            self.rows.append((report.nodeid.split("::")[-1], report.outcome, report.duration))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--examples", type=int, default=3000, help="hypothesis examples per reader")
    ap.add_argument("-k", default=None, help="pytest -k expression to pick readers")
    args = ap.parse_args()
    os.environ["KITTI_AFFORDANCE_FUZZ_EXAMPLES"] = str(args.examples)
    timings = _Timings()
    argv = [str(ROBUSTNESS_TESTS), "-m", "fuzz", "-q", "-p", "no:cacheprovider", "-x"]
    if args.k:
        argv += ["-k", args.k]
    t0 = time.perf_counter()
    rc = pytest.main(argv, plugins=[timings])
    total = time.perf_counter() - t0
    print(f"\n{'reader test':40s} {'outcome':8s} {'examples':>8s} {'seconds':>8s} {'examples/s':>10s}")
    for name, outcome, secs in timings.rows:
        print(f"{name:40s} {outcome:8s} {args.examples:8d} {secs:8.1f} {args.examples / max(secs, 1e-9):10.0f}")
    print(f"total {total:.1f} s, pytest exit status {int(rc)}")
    return int(rc)


if __name__ == "__main__":
    raise SystemExit(main())
