"""The one .mp4 writer of the driving half (drive videos, ``perceive``): atomic and checked.

OpenCV's ``VideoWriter`` reports nothing when a write fails (a full disk, an I/O error): its
``write`` returns ``None`` and ``release`` writes whatever it can. So frames go to a temporary
``.<name>.<pid>.video.tmp.mp4`` beside the final path (OpenCV picks the container from the
suffix); :meth:`Mp4Writer.close` reads the finished file back and renames it onto its final name
only when it holds every frame written. Otherwise the temporary file is removed and the error is
one line naming the final path, as for every other output (``core.fileio``). OpenCV's warning per
failed frame and FFmpeg's own messages are kept off the terminal (``OPENCV_FFMPEG_LOGLEVEL`` is set
to quiet unless the user set it, before OpenCV first starts FFmpeg), so that line is the only one.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import weakref
from collections.abc import Iterator
from pathlib import Path
from types import TracebackType

import cv2
import numpy as np

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import remove_stale_temps, write_error

os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")  # AV_LOG_QUIET: read at FFmpeg's first use
FOURCC = "mp4v"


@contextlib.contextmanager
def _quiet_opencv() -> Iterator[None]:
    """OpenCV's log at ERROR inside the block (no "Failed to write frame" warning per frame)."""
    level = cv2.utils.logging.getLogLevel()
    cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_ERROR)
    try:
        yield
    finally:
        cv2.utils.logging.setLogLevel(level)


def video_frame_count(path: str | Path) -> int:
    """Frames in the video at ``path`` according to its container (0 when OpenCV cannot open it)."""
    with _quiet_opencv():
        cap = cv2.VideoCapture(str(path))
        try:
            return int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) if cap.isOpened() else 0
        finally:
            cap.release()


class Mp4Writer:
    """Writes RGB uint8 frames (H×W×3, every frame the size of the first) to ``path`` (mp4v).

    Use as a context manager, or call :meth:`close` (keep the video) / :meth:`discard` (drop it);
    leaving the ``with`` block by an exception (Ctrl-C included) drops it. A writer that is never
    closed leaves no file either: the temporary file goes when the writer is collected.
    """

    def __init__(self, path: str | Path, fps: float) -> None:
        self.path = Path(path)
        self.fps = float(fps)
        self.frames = 0
        self._writer: cv2.VideoWriter | None = None
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise write_error(self.path, err) from None
        remove_stale_temps(self.path.parent, self.path.name)
        self.tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.video.tmp.mp4")
        self._cleanup = weakref.finalize(self, self.tmp.unlink, missing_ok=True)

    def write(self, rgb: np.ndarray) -> None:
        """Append one RGB frame; the first one opens the file with its size."""
        if self._writer is None:
            h, w = rgb.shape[:2]
            self._writer = cv2.VideoWriter(str(self.tmp), cv2.VideoWriter_fourcc(*FOURCC), self.fps, (w, h))
            if not self._writer.isOpened():
                self.discard()
                raise BadInput(self.path, f"cannot write ({FOURCC} video: OpenCV cannot open it here)")
        with _quiet_opencv():
            self._writer.write(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        self.frames += 1

    def close(self) -> None:
        """Finish the video and put it under its final name, after checking that it holds every
        frame (:class:`BadInput` naming ``path`` when not: nothing is left under either name)."""
        if self._writer is None:
            return
        with _quiet_opencv():
            self._writer.release()
        self._writer = None
        found = video_frame_count(self.tmp)
        if found != self.frames:
            free = _free_bytes(self.path.parent)  # before the partial file is removed and frees its space
            self.discard()
            why = "no space left on device" if free is not None and free < (1 << 20) else "i/o error"
            raise BadInput(self.path, f"cannot write ({why}: the video holds {found} of {self.frames} frames)")
        try:
            os.replace(self.tmp, self.path)
        except OSError as err:
            self.discard()
            raise write_error(self.path, err) from None

    def discard(self) -> None:
        """Drop the video: nothing is left under the final or the temporary name."""
        if self._writer is not None:
            self._writer.release()
            self._writer = None
        with contextlib.suppress(OSError):
            self.tmp.unlink()

    def __enter__(self) -> Mp4Writer:
        return self

    def __exit__(self, kind: type[BaseException] | None, err: BaseException | None,
                 tb: TracebackType | None) -> None:
        if kind is None:
            self.close()
        else:
            self.discard()


def _free_bytes(folder: Path) -> int | None:
    try:
        return shutil.disk_usage(folder).free
    except OSError:
        return None
