"""What the affordance training's loader reads from storage per frame: memmap page faults
against one ``pread`` a frame (``DrivingSamples._read_row``), on a ``collect_driving`` set.

    .venv/bin/python benchmarks/train_reads.py --data drv200 [--batches 40] [--split train]

Each method reads ``--batches`` random batches of 64 frames of the split (its own rows, drawn
from a seeded generator, disjoint from the other method's), after dropping the file's clean
pages from the page cache (``POSIX_FADV_DONTNEED``), so both start cold. Prints frames/s and the
bytes the process fetched from storage (``read_bytes`` of ``/proc/self/io``) per frame against
the frame's own 176,400 bytes: the read amplification, which, unlike frames/s, does not depend
on what else the machine is doing. Run it with nothing else using the disk.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from kitti_affordance.driving.nets import DrivingSamples


def read_bytes() -> int:
    """Bytes this process caused to be fetched from storage so far (Linux ``/proc/self/io``)."""
    for line in Path("/proc/self/io").read_text().splitlines():
        if line.startswith("read_bytes:"):
            return int(line.split()[1])
    raise RuntimeError("/proc/self/io has no read_bytes")


def drop_cache(path: str) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.posix_fadvise(fd, 0, 0, os.POSIX_FADV_DONTNEED)
    finally:
        os.close(fd)


def readahead_file(path: str) -> Path:
    """The ``read_ahead_kb`` file of the block device holding ``path`` (its disk's, for a partition)."""
    st = os.stat(path)
    dev = Path(f"/sys/dev/block/{os.major(st.st_dev)}:{os.minor(st.st_dev)}")
    return dev / "queue" / "read_ahead_kb" if (dev / "queue").exists() else dev / ".." / "queue" / "read_ahead_kb"


def timed(name: str, read, rows: np.ndarray, frame_bytes: int) -> None:
    b0, t0 = read_bytes(), time.perf_counter()
    for batch in rows:
        np.stack([read(int(r)) for r in batch])
    dt, fetched = time.perf_counter() - t0, read_bytes() - b0
    n = rows.size
    print(f"{name:24s} {n / dt:8.1f} frames/s   fetched {fetched / n / 1e6:7.3f} MB a frame "
          f"= {fetched / n / frame_bytes:6.2f}x the frame ({fetched / 1e9:.2f} GB for {n} frames)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", required=True, type=Path)
    ap.add_argument("--split", default="train")
    ap.add_argument("--batches", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    ds = DrivingSamples(args.data, "affordance", args.split)
    frame_bytes = int(np.prod(ds.images.shape[1:]))
    rows = np.random.default_rng(args.seed).permutation(ds.rows)[: 2 * args.batches * 64].reshape(2, args.batches, 64)
    ra = readahead_file(ds.images.filename)
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}; {args.data}: {len(ds.images)} frames, "
          f"split {args.split} {len(ds.rows)}; {args.batches} batches of 64 per method"
          + (f"; read_ahead_kb {ra.read_text().strip()}" if ra.exists() else ""))
    drop_cache(ds.images.filename)
    timed("memmap (page faults)", lambda r: np.array(ds.images[r]), rows[0], frame_bytes)
    drop_cache(ds.images.filename)
    timed("pread, FADV_RANDOM", ds._read_row, rows[1], frame_bytes)


if __name__ == "__main__":
    main()
