"""The demo's last step: ``demo_out/report.md`` with the Table 4 comparison, the analysis plots
(PNG files beside it) and a short clip of the drive.

Reads what the demo wrote (``eval/*/metrics.json`` + ``predictions.csv``, the prepared set
they name, ``drive*.json``) through :mod:`kitti_affordance.viz.results`; the clip is cut from
``drive.mp4`` (written by ``drive(..., video=demo_out / "drive.mp4")``) into ``drive.gif``
(every ``CLIP_STEP``-th frame, at most ``CLIP_FRAMES`` frames, ``CLIP_WIDTH`` px wide). A part
that cannot be drawn is named in the report with the reason, never a crash.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import atomic_path, write_text

log = logging.getLogger(__name__)
CLIP_FRAMES, CLIP_STEP, CLIP_WIDTH = 60, 2, 480
FRAMES_SHOWN = 3


def video_to_gif(video: Path, gif: Path, frames: int = CLIP_FRAMES, step: int = CLIP_STEP,
                 width: int = CLIP_WIDTH, fps: float = 10.0) -> int:
    """Every ``step``-th frame of ``video`` (up to ``frames`` of them), resized to ``width`` px,
    as a looping GIF at ``fps / step`` frames per second (real time); returns the frame count."""
    from PIL import Image

    cap = cv2.VideoCapture(str(video))
    if not cap.isOpened():
        raise BadInput(video, "cannot open video")
    src_fps = float(cap.get(cv2.CAP_PROP_FPS)) or fps
    shots: list[Image.Image] = []
    k = 0
    try:
        while len(shots) < frames:
            ok, bgr = cap.read()
            if not ok:
                break
            if k % step == 0:
                h = max(1, round(bgr.shape[0] * width / bgr.shape[1]))
                rgb = cv2.cvtColor(cv2.resize(bgr, (width, h), interpolation=cv2.INTER_AREA), cv2.COLOR_BGR2RGB)
                shots.append(Image.fromarray(rgb))
            k += 1
    finally:
        cap.release()
    if not shots:
        raise BadInput(video, "video has no readable frame")
    with atomic_path(gif) as tmp:
        shots[0].save(tmp, format="GIF", save_all=True, append_images=shots[1:], loop=0,
                      duration=int(round(1000 * step / src_fps)))
    return len(shots)


def _md_table(df: pd.DataFrame) -> str:
    """A DataFrame as a Markdown table (floats with 3 decimals, missing as n/a)."""
    def cell(v: object) -> str:
        if v is None or (isinstance(v, float) and not np.isfinite(v)):
            return "n/a"
        return f"{v:.3f}" if isinstance(v, float) else str(v)

    head = "| " + " | ".join(str(c) for c in df.columns) + " |"
    sep = "|" + "|".join("---" for _ in df.columns) + "|"
    body = ["| " + " | ".join(cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join([head, sep, *body])


def _clips(demo_out: Path, drives: list[Path]) -> list[str]:
    """Markdown for a GIF clip of each drive that has a video (``<drive>.mp4`` beside its JSON,
    or the single ``drive.mp4`` of older demo folders), side by side when there are several."""
    videos = [(p.stem, p.with_suffix(".mp4")) for p in drives if p.with_suffix(".mp4").is_file()]
    if not videos and (demo_out / "drive.mp4").is_file():
        videos = [("drive", demo_out / "drive.mp4")]
    if not videos:
        return ["_No clip: no drive video found (write it with `drive(..., video=<drive>.mp4)`)._"]
    cells, names = [], []
    for stem, mp4 in videos:
        n = video_to_gif(mp4, demo_out / f"{stem}.gif")
        names.append(f"[{mp4.name}]({mp4.name}) ({n} frames)")
        cells.append(f"![{stem} clip]({stem}.gif)")
    head = "| " + " | ".join(stem for stem, _ in videos) + " |"
    return ["Clips: ego camera | top-down view (true cars solid, estimated empty); full videos: "
            + ", ".join(names) + ".", "", head, "|" + "---|" * len(videos), "| " + " | ".join(cells) + " |"]


@dataclass(frozen=True)
class _Found:
    """What the report draws from: the demo folder, its evaluation folder and the runs in it."""

    demo_out: Path
    eval_dir: Path
    runs: list
    scored: list  # the runs with predictions.csv and targets

    def need_scored(self) -> None:
        if not self.scored:
            raise BadInput(self.eval_dir, "no method with predictions.csv and targets")


def _table4(f: _Found) -> list[str]:
    from kitti_affordance.eval.compare import compare
    from kitti_affordance.viz import results

    if not f.runs:
        raise BadInput(f.eval_dir, "no metrics.json found")
    text = compare([r.folder / "metrics.json" for r in f.runs])
    counts = _md_table(results.table4(f.runs)[["method", "n", "n\\FP"]])
    return ["Mean absolute error (m), the paper's Table 4 layout; `\\FP`: only samples with a car "
            "present (false positives cost nothing there). *trained here*: the nets this demo trained "
            "in its minutes on its own synthetic set; *shipped zoo*: the nets shipped in "
            "`kitti_affordance/zoo/` (trained longer on another synthetic set; `zoo show NAME` prints "
            "how), never trained on these frames. All rows score the same test frames.", "",
            text.rstrip(), "",
            "Samples scored:", "", counts]


def _zones(f: _Found) -> list[str]:
    from kitti_affordance.viz import plots, results

    z = results.zone_table(f.runs)
    plots.save_figure(plots.plot_zone_errors(z), f.demo_out / "zone_errors.png")
    return ["![errors per zone](zone_errors.png)", "", _md_table(z)]


def _distance(f: _Found) -> list[str]:
    from kitti_affordance.viz import plots, results

    f.need_scored()
    df = pd.concat([results.error_by_distance(r) for r in f.scored], ignore_index=True)
    plots.save_figure(plots.plot_error_by_distance(df), f.demo_out / "error_by_distance.png")
    return ["![error against distance](error_by_distance.png)"]


def _false_positives(f: _Found) -> list[str]:
    from kitti_affordance.viz import plots, results

    f.need_scored()
    plots.save_figure(plots.plot_false_positives({r.name: results.outcomes(r) for r in f.scored}),
                      f.demo_out / "false_positives.png")
    return ["![false positives](false_positives.png)", "", _md_table(results.outcome_counts(f.scored))]


def _frames(f: _Found) -> list[str]:
    from kitti_affordance.kitti.images import write_image
    from kitti_affordance.viz.frames import results_grid

    by_folder = {r.folder.name: r for r in f.runs}
    grid, shown = results_grid(by_folder.get("convnet"), by_folder.get("dpm_proj"), FRAMES_SHOWN)
    write_image(f.demo_out / "frames.png", grid)
    return ["Ground truth black, ConvNet green, detector boxes and their ground projections red; "
            "each frame beside its LiDAR bird's-eye view (the paper's Figure 14b). Frames: "
            + ", ".join(shown) + ".", "", "![frames](frames.png)"]


def _driving(f: _Found) -> list[str]:
    from kitti_affordance.viz import plots, results

    drives = [p for p in results.find_drives(f.demo_out) if f.eval_dir == f.demo_out or f.eval_dir not in p.parents]
    if not drives:
        raise BadInput(f.demo_out, "no drive JSON found")
    tab = results.drive_table(drives)
    keep = [c for c in ("name", "km", "collisions", "lane_changes", "offroad_s", "mean_speed_kmh",
                        "mean_abs_center_offset_m", "min_gap_m", "perception") if c in tab.columns]
    lines = [_md_table(tab[keep]), ""]
    traces = [(p, results.read_trace(p)) for p in drives]
    for p, trace in traces:
        if trace is not None:
            plots.save_figure(plots.plot_drive_trace(trace, p.stem), f.demo_out / f"{p.stem}_trace.png")
            lines += [f"![{p.stem} over time]({p.stem}_trace.png)", ""]
    if all(trace is None for _, trace in traces):
        plots.save_figure(plots.plot_drive_summary(tab), f.demo_out / "drive_summary.png")
        lines += ["![drive summary](drive_summary.png)", ""]
    return lines + _clips(f.demo_out, drives)


SECTIONS = (("Table 4: ConvNet against the detector baselines", _table4), ("Errors per zone", _zones),
            ("Error against the true distance", _distance), ("Where the false positives are", _false_positives),
            ("Frames", _frames), ("Driving", _driving))
"""The report's sections in order: title, and what writes its Markdown lines (and PNGs)."""


def write_demo_report(demo_out: Path) -> Path:
    """Write ``demo_out/report.md`` (+ PNGs and ``drive.gif`` beside it); returns its path. A
    section that cannot be drawn says why in its place and is named at the end."""
    from kitti_affordance.viz import results

    demo_out = Path(demo_out)
    if not demo_out.is_dir():
        raise BadInput(demo_out, "demo output folder not found")
    eval_dir = demo_out / "eval" if (demo_out / "eval").is_dir() else demo_out
    runs = results.find_methods(eval_dir)
    found = _Found(demo_out, eval_dir, runs, [r for r in runs if r.predictions is not None and r.targets is not None])
    md: list[str] = ["# kitti_affordance demo report", "",
                     f"Results under `{demo_out}`; distances in metres, host frame (x right, y ahead).", ""]
    notes: list[str] = []
    for title, write in SECTIONS:
        md.extend([f"## {title}", ""])
        try:
            md.extend(write(found))
        except (BadInput, OSError, ValueError, KeyError) as err:
            log.warning("report: %s not drawn: %s", title, err)
            md.append(f"_Not drawn: {err}_")
            notes.append(title)
        md.append("")
    if notes:
        md.append(f"Parts not drawn: {', '.join(notes)}.")
    path = demo_out / "report.md"
    write_text(path, "\n".join(md).rstrip() + "\n")
    log.info("report written to %s", path)
    return path
