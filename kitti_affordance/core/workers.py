"""Worker processes that leave Ctrl-C to their parent.

A terminal's Ctrl-C reaches every process of the foreground group; pool workers ignore it (so none
prints a traceback) and the parent, on its ``KeyboardInterrupt``, ends them (``Pool.__exit__``
terminates the pool) and exits 130 (``cli.common.run_command``).
"""

from __future__ import annotations

import ctypes
import signal
from collections.abc import Callable
from typing import Any


def ignore_interrupts() -> None:
    """Ignore SIGINT in this process (a pool worker)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _ignore_then(init: Callable[..., Any] | None, args: tuple) -> None:
    ignore_interrupts()
    if init is not None:
        init(*args)


def worker_initializer(init: Callable[..., Any] | None = None, args: tuple = ()) -> dict[str, Any]:
    """``Pool(**worker_initializer(init, args))`` keywords: the workers ignore SIGINT, then run ``init``."""
    return {"initializer": _ignore_then, "initargs": (init, tuple(args))}


# glibc's mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD, _M_TOP_PAD, _M_MMAP_THRESHOLD = -1, -2, -3


def keep_freed_memory(mmap_threshold: int = 256 << 20, trim_threshold: int = 1 << 30,
                      top_pad: int = 64 << 20) -> bool:
    """Make glibc's malloc in this process keep freed memory for reuse; True where it did.

    A worker that decodes and resizes a 1242×375 image per frame allocates and frees a few
    1.4 MB buffers each time. By default glibc serves those from fresh ``mmap`` pages (and
    returns freed heap tops to the system), so every frame pays page faults and kernel
    zeroing again. With allocations below ``mmap_threshold`` bytes from the heap, a free heap
    top kept up to ``trim_threshold`` bytes, and the heap grown ``top_pad`` bytes at a time,
    the same pages serve frame after frame (measured: benchmarks/README.md). Peak memory is
    the working set, as before; what changes is that it is not given back between frames.
    For forked pool workers, which exit when their job ends. Elsewhere than glibc (no
    ``mallopt``), nothing is changed and False is returned.
    """
    try:
        libc = ctypes.CDLL(None)
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    done = [mallopt(p, v) == 1 for p, v in ((_M_MMAP_THRESHOLD, mmap_threshold),
                                             (_M_TRIM_THRESHOLD, trim_threshold), (_M_TOP_PAD, top_pad))]
    return all(done)  # each one tried: a refused setting does not leave the others unset
