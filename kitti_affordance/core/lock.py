"""One command per output folder: an advisory lock file ``<folder>/.kitti_affordance.lock``.

The lock is an ``flock`` on that file, which the kernel drops when its process ends in any way
(kill -9 included), so a lock left by a dead process is simply taken over; the file holds the
holder's pid and command for the message a second command prints. A process may take the same
folder's lock again (nested use, e.g. the demo running the commands in-process).
"""

from __future__ import annotations

import contextlib
import fcntl
import logging
import os
from collections.abc import Iterator
from pathlib import Path

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import remove_stale_temps

log = logging.getLogger(__name__)

LOCK_NAME = ".kitti_affordance.lock"
STALE_DEPTH = 2  # the outputs' own subfolders (training/label_2, samples, .cache); never a whole home folder

_held: dict[Path, int] = {}  # folder (resolved) → nesting depth, for this process


def _holder(lock: Path) -> str:
    try:
        text = lock.read_text(encoding="utf-8").split()
    except (OSError, UnicodeDecodeError):
        return "another process"
    return f"{text[1]} (pid {text[0]})" if len(text) >= 2 else "another process"


def _made_folders(folder: Path) -> list[Path]:
    """Create ``folder`` (and missing parents); return the ones created, deepest first."""
    made = []
    probe = folder
    while not probe.exists() and probe != probe.parent:
        made.append(probe)
        probe = probe.parent
    folder.mkdir(parents=True, exist_ok=True)
    return made


def _acquire(folder: Path, command: str) -> int:
    """Open and ``flock`` the lock file; retry when a releasing holder unlinked it meanwhile."""
    lock = folder / LOCK_NAME
    while True:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise BadInput(folder, f"output folder in use by {_holder(lock)}; wait for it to end "
                                   "or choose another output folder") from None
        try:
            same = os.fstat(fd).st_ino == os.stat(lock).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)  # the old holder removed the file between our open and flock: try again
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()} {command}\n".encode())
    except OSError:
        with contextlib.suppress(OSError):
            os.unlink(lock)
        os.close(fd)
        raise
    return fd


@contextlib.contextmanager
def folder_lock(folder: str | Path, command: str) -> Iterator[None]:
    """Hold the lock of output ``folder`` for ``command`` (exit 2 via :class:`BadInput` when another
    live process holds it). Stale temporary files of dead writers in the folder (and its subfolders,
:data:`STALE_DEPTH` deep) are removed when the lock is taken and again when it is released
    (by then the command's pool workers are ended: a worker killed mid-write leaves no file).

    When the folder cannot be made (under a file, no permission) no lock is taken: the command's
    own checks report the problem. A folder this call created is removed again if left empty.
    """
    folder = Path(folder)
    key = folder.resolve()
    if key in _held:
        _held[key] += 1
        try:
            yield
        finally:
            _held[key] -= 1
        return
    made: list[Path] = []
    try:
        made = _made_folders(folder)
        fd = _acquire(folder, command)
    except OSError as err:
        log.debug("no lock on %s (%s)", folder, err)
        _remove_empty(made)
        yield
        return
    _held[key] = 1
    try:
        remove_stale_temps(folder, depth=STALE_DEPTH)
        yield
    finally:
        del _held[key]
        # a pool worker ended mid-write (Ctrl-C: the parent terminates its workers) leaves its
        # temporary file; the workers are reaped by now, so their files are stale: remove them
        remove_stale_temps(folder, depth=STALE_DEPTH)
        with contextlib.suppress(OSError):
            os.unlink(folder / LOCK_NAME)
        os.close(fd)
        _remove_empty(made)


def _remove_empty(made: list[Path]) -> None:
    """Remove the folders a lock created (deepest first) where nothing was written into them."""
    for d in made:
        with contextlib.suppress(OSError):
            d.rmdir()
