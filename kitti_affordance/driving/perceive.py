"""``perceive``: the simulator-trained affordance ConvNet on real footage (the paper's
smartphone-video test).

Each frame (a folder of images, e.g. a KITTI ``image_2`` folder, or a video file) is cut to the
net's 4:3 aspect (``fit="crop"``, centred; or ``fit="squash"``: the whole frame), resized to
280×210 and run through an affordance checkpoint; the 13 estimated indicators (physical units)
are drawn over the frame as the lane layout and cars they describe (projected with the
simulator's ``torcs`` camera onto the part of the frame the net saw; a top-down inset in the
corner). Writes ``out/perceive.mp4`` (OpenCV, mp4v), ``out/estimates.csv`` (one row per frame:
``frame, name`` and the 13 indicators) and ``out/report.json``.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pandas as pd

from kitti_affordance.core.config import at_least, one_of, positive
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import check_output_dir, write_csv, write_report
from kitti_affordance.core.indicators import NAMES
from kitti_affordance.core.progress import progress_bar
from kitti_affordance.driving.video import Mp4Writer
from kitti_affordance.kitti.images import read_image
from kitti_affordance.sim.camera import TORCS_SIZE

log = logging.getLogger(__name__)
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp")
FITS = ("crop", "squash")


@dataclass(frozen=True)
class PerceiveConfig:
    """``perceive`` settings (``configs/perceive.yaml``)."""

    fit: str = one_of("crop", "crop", "squash")  # crop: centred 4:3 cut; squash: whole frame resized
    fps: float = positive(10.0)  # video frame rate for image folders (a video keeps its own)
    batch_size: int = at_least(16, 1)
    inset: bool = True  # top-down inset in the lower right corner
    device: str = "cpu"
    max_frames: int = at_least(0, 0)  # 0: all


def net_region(width: int, height: int, fit: str, aspect: float = TORCS_SIZE[0] / TORCS_SIZE[1]) -> tuple[int, int, int, int]:
    """``(x0, y0, w, h)`` of the frame part the net sees: the centred cut of the net's aspect
    (``crop``) or the whole frame (``squash``)."""
    if fit == "squash":
        return 0, 0, width, height
    if fit != "crop":
        raise BadInput(None, f"fit must be one of {', '.join(FITS)}, got {fit!r}")
    if width / height > aspect:
        w = int(round(height * aspect))
        return (width - w) // 2, 0, w, height
    h = int(round(width / aspect))
    return 0, (height - h) // 2, width, h


def net_input(frame: np.ndarray, region: tuple[int, int, int, int], size_wh: tuple[int, int] = TORCS_SIZE) -> np.ndarray:
    """The ``region`` of ``frame`` (RGB) resized to the net's input (area interpolation)."""
    x0, y0, w, h = region
    return cv2.resize(frame[y0:y0 + h, x0:x0 + w], size_wh, interpolation=cv2.INTER_AREA)


def _image_frames(folder: Path) -> tuple[list[Path], Iterator[tuple[str, np.ndarray]]]:
    files = sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES)
    if not files:
        raise BadInput(folder, f"no image files ({', '.join(IMAGE_SUFFIXES)}) in the folder")
    return files, ((p.stem, read_image(p)) for p in files)


def _video_frames(path: Path) -> tuple[int, float, Iterator[tuple[str, np.ndarray]]]:
    if not path.is_file():
        raise BadInput(path, "video file not found")
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise BadInput(path, "cannot open video (not a video OpenCV can read)")
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    fps = float(cap.get(cv2.CAP_PROP_FPS)) or 0.0

    def gen() -> Iterator[tuple[str, np.ndarray]]:
        k = 0
        try:
            while True:
                ok, bgr = cap.read()
                if not ok:
                    break
                yield f"{k:06d}", cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
                k += 1
        finally:
            cap.release()

    return n, fps, gen()


def _caption(img: np.ndarray, text: str) -> None:
    scale = max(0.4, img.shape[0] / 700)
    cv2.putText(img, text, (8, int(22 * scale) + 4), cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(img, text, (8, int(22 * scale) + 4), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1, cv2.LINE_AA)


def annotate(frame: np.ndarray, estimates: np.ndarray, region: tuple[int, int, int, int], inset: bool = True) -> np.ndarray:
    """``frame`` (RGB) with the layout of the 13 ``estimates`` drawn over it, the net's region
    outlined, a top-down inset and a caption."""
    from kitti_affordance.driving.lane_overlay import draw_layout_on_image, layout_from_indicators, topdown_from_layout

    lay = layout_from_indicators(estimates)
    img = draw_layout_on_image(frame, lay, tuple(float(v) for v in region))
    x0, y0, w, h = region
    if (w, h) != (frame.shape[1], frame.shape[0]):
        cv2.rectangle(img, (x0, y0), (x0 + w - 1, y0 + h - 1), (255, 255, 255), 1)
    if inset:
        th = max(60, min(img.shape[0] // 2, 210))
        view = topdown_from_layout(lay)
        view = cv2.resize(view, (round(view.shape[1] * th / view.shape[0]), th), interpolation=cv2.INTER_NEAREST)
        ih, iw = view.shape[:2]
        if ih < img.shape[0] and iw < img.shape[1]:
            img[-ih:, -iw:] = view
    cars = ", ".join(f"{g:.0f} m" for _, g in sorted(lay.cars, key=lambda c: c[1])) or "none"
    _caption(img, f"{lay.system.replace('_', '-')}  angle {lay.angle:+.3f} rad  cars ahead: {cars}")
    return img


Region = tuple[int, int, int, int]
"""``(x0, y0, w, h)`` px of the frame part the net sees."""


class _FrameStream:
    """Frames of a source in batches of ``(name, frame, region)``: unreadable images skipped
    (listed in ``skipped``), every frame brought to the first one's ``size`` (w, h px)."""

    def __init__(self, frames: Iterator[tuple[str, np.ndarray]], cfg: PerceiveConfig) -> None:
        self.frames, self.cfg = frames, cfg
        self.size: tuple[int, int] | None = None
        self.skipped: list[dict[str, str]] = []

    def _next(self, it: Iterator[tuple[str, np.ndarray]]) -> tuple[str, np.ndarray] | None:
        """The next readable frame (None at the end)."""
        while True:
            try:
                return next(it)
            except StopIteration:
                return None
            except BadInput as err:  # one unreadable image: skip it, say so
                log.warning("skipping %s", err)
                self.skipped.append({"file": str(err.path), "reason": err.problem})

    def batches(self) -> Iterator[list[tuple[str, np.ndarray, Region]]]:
        it, batch, taken = iter(self.frames), [], 0
        while self.cfg.max_frames <= 0 or taken < self.cfg.max_frames:
            item = self._next(it)
            if item is None:
                break
            name, frame = item
            if self.size is None:
                self.size = (frame.shape[1], frame.shape[0])
            elif (frame.shape[1], frame.shape[0]) != self.size:  # KITTI sizes vary by a few px
                frame = cv2.resize(frame, self.size, interpolation=cv2.INTER_AREA)
            batch.append((name, frame, net_region(self.size[0], self.size[1], self.cfg.fit)))
            taken += 1
            if len(batch) == self.cfg.batch_size:
                yield batch
                batch = []
        if batch:
            yield batch


def _check_request(images: str | Path | None, video: str | Path | None, cfg: PerceiveConfig) -> None:
    if (images is None) == (video is None):
        raise BadInput(None, "give exactly one of --images DIR or --video FILE")
    if cfg.fit not in FITS:
        raise BadInput(None, f"fit must be one of {', '.join(FITS)}, got {cfg.fit!r}")


def _load_net(checkpoint: str | Path, device: str) -> Any:
    from kitti_affordance.driving.nets import load_affordance_checkpoint

    model, task = load_affordance_checkpoint(checkpoint, device)
    if task != "affordance":
        raise BadInput(checkpoint, f"is a {task} checkpoint; perceive needs an affordance one")
    return model


def _open_source(images: str | Path | None, video: str | Path | None,
                 cfg: PerceiveConfig) -> tuple[Iterator[tuple[str, np.ndarray]], int, float, dict[str, str]]:
    """(frames, expected count or 0, frame rate, the report's source entry) of the input."""
    fps = cfg.fps
    if images is not None:
        folder = Path(images)
        if not folder.is_dir():
            raise BadInput(folder, "image folder not found")
        files, frames = _image_frames(folder)
        total = len(files)
        source = {"images": str(folder)}
    else:
        total, vfps, frames = _video_frames(Path(video))
        fps = vfps if vfps > 0 else fps
        source = {"video": str(video)}
    if cfg.max_frames > 0:
        total = min(total, cfg.max_frames) if total > 0 else cfg.max_frames
    return frames, total, fps, source


def _estimate_batch(model: Any, batch: list[tuple[str, np.ndarray, Region]], cfg: PerceiveConfig,
                    writer: Mp4Writer, first_row: int) -> list[dict[str, Any]]:
    """Run the net on one batch, write the annotated frames; the batch's ``estimates.csv`` rows."""
    from kitti_affordance.driving.nets import IMAGE_H, IMAGE_W

    x = np.stack([net_input(f, r, (IMAGE_W, IMAGE_H)) for _, f, r in batch])
    rows = []
    for (name, f, r), e in zip(batch, model.predict(x)):
        writer.write(annotate(f, e, r, cfg.inset))
        rows.append({"frame": first_row + len(rows), "name": name, **{n: float(v) for n, v in zip(NAMES, e)}})
    return rows


def _annotate_video(model: Any, stream: _FrameStream, total: int, fps: float, cfg: PerceiveConfig,
                    video_path: Path, source_path: Path, progress: bool) -> list[dict[str, Any]]:
    """Estimate every frame of ``stream`` and write ``video_path`` atomically; the CSV rows."""
    rows: list[dict[str, Any]] = []
    bar = progress_bar(total=total or None, unit="frame", desc="perceive", disable=not progress)
    with Mp4Writer(video_path, fps) as writer:  # Ctrl-C, a full disk: no partial video left
        try:
            for batch in stream.batches():
                rows += _estimate_batch(model, batch, cfg, writer, len(rows))
                bar.update(len(batch))
        finally:
            bar.close()
        if not rows:
            writer.discard()
            raise BadInput(source_path, "no frame could be read")
    return rows


def perceive(checkpoint: str | Path, out: str | Path, images: str | Path | None = None,
             video: str | Path | None = None, config: PerceiveConfig | None = None,
             progress: bool = True) -> dict[str, Any]:
    """Run the affordance net of ``checkpoint`` over ``images`` (folder) or ``video`` (file);
    write ``out/perceive.mp4``, ``out/estimates.csv``, ``out/report.json``; return the report."""
    t0 = time.time()
    cfg = config or PerceiveConfig()
    _check_request(images, video, cfg)
    out = Path(out)
    check_output_dir(out)
    model = _load_net(checkpoint, cfg.device)
    frames, total, fps, source = _open_source(images, video, cfg)
    out.mkdir(parents=True, exist_ok=True)
    video_path = out / "perceive.mp4"
    stream = _FrameStream(frames, cfg)
    rows = _annotate_video(model, stream, total, fps, cfg, video_path, Path(images or video), progress)
    write_csv(out / "estimates.csv", pd.DataFrame(rows).round(5))
    size = stream.size
    report = {"command": "perceive", "inputs": {"checkpoint": str(checkpoint), **source},
              "outputs": [str(video_path), str(out / "estimates.csv")],
              "did": f"affordance net on {len(rows)} frames ({cfg.fit}), layout drawn",
              "frames": len(rows), "fps": fps, "frame_size": list(size) if size else None,
              "net_region": list(net_region(*size, cfg.fit)) if size else None, "config": asdict(cfg),
              "skipped": stream.skipped,
              "seconds": round(time.time() - t0, 2)}
    write_report(out, report)
    log.info("perceive: %d frames → %s", len(rows), video_path)
    return report
