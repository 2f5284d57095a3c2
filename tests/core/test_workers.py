"""Pool-worker helpers: Ctrl-C left to the parent, malloc keeping freed memory."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

# In a fresh interpreter (the setting is process-wide): how much of a buffer glibc serves from
# fresh mmap pages (mallinfo2's hblkhd) and from the heap (uordblks), before and after
# keep_freed_memory(). glibc's default mmap threshold starts at 128 KiB and rises to the size
# of a freed mmapped chunk (here 1.5 MB), so the 4 MB buffers after it would still be mmapped.
_PROBE = r"""
import ctypes, json
import numpy as np
from kitti_affordance.core.workers import keep_freed_memory

class MallInfo2(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in ("arena", "ordblks", "smblks", "hblks", "hblkhd",
                                               "usmblks", "fsmblks", "uordblks", "fordblks", "keepcost")]

libc = ctypes.CDLL(None)
libc.mallinfo2.restype = MallInfo2

def grow(n):
    a = libc.mallinfo2()
    buf = np.empty(n, np.uint8)
    b = libc.mallinfo2()
    del buf
    return {"mmapped": b.hblkhd - a.hblkhd, "heap": b.uordblks - a.uordblks}

out = {"before": grow(1_500_000), "kept": keep_freed_memory()}
out["after"] = grow(4_000_000)
arena = libc.mallinfo2().arena
out["again"] = grow(4_000_000)
out["arena_kept"] = libc.mallinfo2().arena >= arena
print(json.dumps(out))
"""


def _has_mallinfo2() -> bool:
    import ctypes

    try:
        ctypes.CDLL(None).mallinfo2  # noqa: B018  (glibc >= 2.33)
    except (OSError, AttributeError):
        return False
    return True


@pytest.mark.skipif(not sys.platform.startswith("linux") or not _has_mallinfo2(), reason="glibc only")
def test_keep_freed_memory_serves_image_sized_buffers_from_the_heap():
    res = json.loads(subprocess.run([sys.executable, "-c", _PROBE], check=True, capture_output=True,
                                    text=True).stdout)
    assert res["before"]["mmapped"] >= 1_500_000 and res["before"]["heap"] < 1_500_000  # glibc's default
    assert res["kept"] is True
    assert res["after"]["mmapped"] == 0 and res["after"]["heap"] >= 4_000_000  # now from the heap
    assert res["again"]["mmapped"] == 0 and res["arena_kept"]  # the freed top was kept, not trimmed
