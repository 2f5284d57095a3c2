"""The README's main job on the embedded default data (``make demo``).

1. ``prepare_kitti`` on the three bundled real KITTI frames (their targets are printed);
2. ``make_synthetic_kitti``: a small KITTI-layout set from the simulator;
3. ``prepare_kitti`` on it; 4. ``train`` small near and far nets and a DPM-style detector;
5. ``evaluate``: the fused ConvNet and the DPM-style detector + ground projection trained here,
   the shipped nets of the model zoo (``zoo:near``, ``zoo:far``, ``zoo:dpm``) on the same test
   frames, and the oracle boxes + projection, side by side in the paper's Table 4 layout;
6. ``drive``: the same road driven on ground-truth indicators and by the shipped affordance
   ConvNet (``zoo:affordance``), each with a video;
7. ``report.md``: the table, the plots and a clip of each drive (where it is gets printed).
Everything goes under ``--out`` (default ``demo_out/``); a rerun resumes finished stages.
"""

from __future__ import annotations

import argparse
import json
import logging
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from kitti_affordance.cli.common import add_examples, run_command, setup_logging
from kitti_affordance.core.config import any_number, at_least, load_config, positive
from kitti_affordance.core.fileio import write_json
from kitti_affordance.core.resources import configs_dir, kitti_sample_root

log = logging.getLogger(__name__)

SAMPLE_ROOT = kitti_sample_root()
CONFIGS = configs_dir()


@dataclass(frozen=True)
class DemoConfig:
    """Sizes of the demo (``configs/demo.yaml``); config paths are relative to that folder."""

    frames: int = at_least(200, 1)
    seed: int = at_least(0, 0)
    workers: int = at_least(2, 1)
    near_config: str = "near_demo.yaml"
    far_config: str = "far_demo.yaml"
    dpm_config: str = "dpm_demo.yaml"
    drive_km: float = positive(1.0)
    zoo_near: str = "zoo:near"          # shipped nets evaluated beside the ones trained here ("" = skip)
    zoo_far: str = "zoo:far"
    zoo_dpm: str = "zoo:dpm"
    zoo_dpm_score_threshold: float = any_number(0.0)  # the shipped detector's threshold, picked on its own val split (its card)
    drive_checkpoint: str = "zoo:affordance"   # the ConvNet drive beside the gt drive ("" = skip)


def _stage(name: str, timings: dict[str, float], done: Path, fn, *args, **kwargs) -> Any:
    """Run one stage unless its ``done`` file exists (so a rerun resumes); time it."""
    if done.exists():
        print(f"[demo] {name}: already done ({done})")
        return None
    print(f"[demo] {name} …", flush=True)
    t0 = time.time()
    result = fn(*args, **kwargs)
    timings[name] = round(time.time() - t0, 1)
    print(f"[demo] {name}: {timings[name]:.1f} s", flush=True)
    return result


def _evaluate_trained_here(out: Path, cfg: DemoConfig, config_dir: Path, timings: dict[str, float]) -> list[str]:
    """Stages 2–5 on the demo's own data: synthetic set, prepare, train near/far and the DPM,
    evaluate them and the oracle; returns the eval folder names, in table order."""
    from kitti_affordance.ranging.baselines.dpm.train import train_dpm
    from kitti_affordance.ranging.baselines.evaluate import evaluate_baseline
    from kitti_affordance.ranging.evaluate import evaluate_convnet
    from kitti_affordance.ranging.prepare import prepare_kitti
    from kitti_affordance.ranging.train import train_range
    from kitti_affordance.sim.export import make_synthetic_kitti

    synth, prepared, runs, ev = out / "synthetic", out / "prepared", out / "runs", out / "eval"
    _stage(f"make_synthetic_kitti ({cfg.frames} frames)", timings, synth / "report.json",
           make_synthetic_kitti, synth, cfg.frames, cfg.seed, workers=cfg.workers)
    _stage("prepare_kitti (synthetic)", timings, prepared / "meta.json",
           prepare_kitti, synth, prepared, workers=cfg.workers)
    for rname, cfile in (("near", cfg.near_config), ("far", cfg.far_config)):
        _stage(f"train {rname}", timings, runs / rname / "best.pt", train_range, config_dir / cfile,
               prepared, runs / rname)
    _stage("evaluate ConvNet", timings, ev / "convnet" / "metrics.json", evaluate_convnet,
           prepared, runs / "near" / "best.pt", runs / "far" / "best.pt", ev / "convnet",
           method="ConvNet (trained here)")
    _stage("train DPM-style detector", timings, runs / "dpm" / "model.npz", train_dpm,
           config_dir / cfg.dpm_config, synth, runs / "dpm")
    _stage("evaluate DPM + projection", timings, ev / "dpm_proj" / "metrics.json", evaluate_baseline,
           prepared, ev / "dpm_proj", detector="hog", model=runs / "dpm" / "model.npz", ground="camera",
           method="DPM + Proj. (trained here, camera ground)")
    _stage("evaluate DPM + projection (LiDAR ground)", timings, ev / "dpm_proj_lidar" / "metrics.json",
           evaluate_baseline, prepared, ev / "dpm_proj_lidar", detector=None,
           detections=ev / "dpm_proj" / "detections", ground="lidar",  # the same boxes, LiDAR ground
           method="DPM + Proj. (trained here, lidar ground)")
    _stage("evaluate oracle boxes + projection", timings, ev / "oracle_proj" / "metrics.json", evaluate_baseline,
           prepared, ev / "oracle_proj", detector="oracle", ground="camera")
    return ["convnet", "dpm_proj", "dpm_proj_lidar", "oracle_proj"]


def _evaluate_shipped(out: Path, cfg: DemoConfig, timings: dict[str, float]) -> list[str]:
    """The shipped nets (``cfg.zoo_near``/``zoo_far``/``zoo_dpm``, kitti_affordance/zoo/) on the
    same test frames; never trained on the demo's data. Returns the eval folder names."""
    from kitti_affordance.ranging.baselines.evaluate import evaluate_baseline
    from kitti_affordance.ranging.evaluate import evaluate_convnet

    prepared, ev = out / "prepared", out / "eval"
    names = []
    if cfg.zoo_near and cfg.zoo_far:
        _stage(f"evaluate ConvNet ({cfg.zoo_near} + {cfg.zoo_far}, shipped)", timings,
               ev / "convnet_zoo" / "metrics.json", evaluate_convnet, prepared, cfg.zoo_near, cfg.zoo_far,
               ev / "convnet_zoo", method="ConvNet (shipped zoo nets)")
        names.append("convnet_zoo")
    if cfg.zoo_dpm:
        _stage(f"evaluate DPM ({cfg.zoo_dpm}, shipped) + projection", timings, ev / "dpm_proj_zoo" / "metrics.json",
               evaluate_baseline, prepared, ev / "dpm_proj_zoo", detector="hog", model=cfg.zoo_dpm,
               ground="camera", method="DPM + Proj. (shipped zoo model, camera ground)",
               score_threshold=cfg.zoo_dpm_score_threshold)
        names.append("dpm_proj_zoo")
    return names


def _drives(out: Path, cfg: DemoConfig, timings: dict[str, float]) -> list[Path]:
    """The same road (``cfg.seed``) driven on true indicators and by the affordance ConvNet
    (``cfg.drive_checkpoint``), each with its video; returns the drive JSON paths."""
    from kitti_affordance.driving.drive import drive

    runs = [("gt", None, out / "drive_gt.json")]
    if cfg.drive_checkpoint:
        runs.append(("convnet", cfg.drive_checkpoint, out / "drive_convnet.json"))
    for perception, ckpt, path in runs:
        what = f"drive {perception}" + (f" ({ckpt})" if ckpt else "")
        _stage(f"{what}, {cfg.drive_km} km, with video", timings, path, drive, perception, ckpt, cfg.drive_km,
               cfg.seed, path, video=path.with_suffix(".mp4"), progress=True)
        d = json.loads(path.read_text())
        print(f"[demo] {what}: " + ", ".join(f"{k}={d.get(k)}" for k in
                                           ("km", "collisions", "lane_changes", "mean_speed_kmh", "offroad_s")))
    return [p for _, _, p in runs]


def run_demo(out: Path, cfg: DemoConfig, config_dir: Path = CONFIGS) -> dict[str, Any]:
    """Run every demo stage into ``out``; returns the summary written to ``out/summary.json``."""
    from kitti_affordance.demo.report import write_demo_report
    from kitti_affordance.eval.compare import compare
    from kitti_affordance.ranging.prepare import prepare_kitti

    out.mkdir(parents=True, exist_ok=True)
    t_start = time.time()
    timings: dict[str, float] = {}
    sample = out / "kitti_sample_prepared"
    _stage("prepare_kitti (bundled real KITTI frames)", timings, sample / "meta.json",
           prepare_kitti, SAMPLE_ROOT, sample, progress=False)
    print((sample / "frame_targets.csv").read_text())
    methods = _evaluate_trained_here(out, cfg, config_dir, timings) + _evaluate_shipped(out, cfg, timings)
    table = compare([out / "eval" / m / "metrics.json" for m in _table_order(methods)], out)
    print(table)
    drives = _drives(out, cfg, timings)
    report_md = write_demo_report(out)
    print(f"[demo] report: {report_md}")
    summary = {"config": asdict(cfg), "seconds": timings, "total_seconds": round(time.time() - t_start, 1),
               "table4": str(out / "table4.md"), "drives": [str(p) for p in drives], "report": str(report_md)}
    write_json(out / "summary.json", summary)
    print(f"[demo] done in {summary['total_seconds']:.0f} s; outputs in {out}")
    return summary


def _table_order(methods: list[str]) -> list[str]:
    """ConvNets first, then detector rows, the oracle last (each group in the given order)."""
    rank = {"convnet": 0, "convnet_zoo": 0, "oracle_proj": 2}
    return sorted(methods, key=lambda m: rank.get(m, 1))


EXAMPLES = """
# the main job (make demo runs this): everything under demo_out/, ending with demo_out/report.md
python -m kitti_affordance.demo
# a rerun resumes finished stages; another folder or sizes (see configs/demo.yaml)
python -m kitti_affordance.demo --out /tmp/demo --config my_demo.yaml
"""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m kitti_affordance.demo", description=__doc__)
    p.add_argument("--out", type=Path, default=Path.cwd() / "demo_out", help="output folder (default ./demo_out)")
    p.add_argument("--config", type=Path, default=CONFIGS / "demo.yaml",
                   help="demo sizes (default: the shipped configs/demo.yaml)")
    add_examples(p, EXAMPLES)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    setup_logging()

    def body() -> int:
        cfg = load_config(args.config, DemoConfig)
        run_demo(args.out.resolve(), cfg, args.config.resolve().parent)
        return 0

    return run_command("demo", body)


if __name__ == "__main__":
    raise SystemExit(main())
