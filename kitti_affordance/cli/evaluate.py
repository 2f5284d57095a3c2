"""``evaluate``: score any method's predictions, or run the fused ConvNets or a baseline first.

Modes (SPEC §5):
  evaluate --targets T --predictions P --out E                 score a predictions.csv
  evaluate --data O --near A --far B --out E [--split test]    fused near/far ConvNets
  evaluate --data O --baseline proj|svr [--detections D | --detector hog|oracle]
           [--ground camera|velodyne|lidar] [--model M] [--sweep-threshold] --out E
  evaluate --compare M1 M2 ... [--out E]                       a table of metrics.json files
  evaluate --ap --labels L --results R [--frames F] [--classes C ...] [--out E]
                                                               KITTI 2D AP (official rules) of any results
  evaluate --affordance-baseline gist-whole|gist-half|lane --data D [--out E]
           [--affordance-config Y]                             Table 1 / Table 3 rows
  evaluate --affordance C --data D [--split test] [--out E] [--bootstrap B]
                                                               Table 1 row of an affordance ConvNet
Each mode prints the Table 4 row(s) on stdout and writes ``report.json`` beside its outputs.
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

from kitti_affordance.cli.common import add_examples, add_output_flags, run_command, setup_logging
from kitti_affordance.core.fileio import write_report

log = logging.getLogger(__name__)

EXAMPLES = """
# near/far nets fused, on the test split of a prepared set (Table 4 row printed)
evaluate --data prepared --near runs/near/best.pt --far runs/far/best.pt --out eval/convnet
# the DPM-style detector + ground projection, then both side by side
evaluate --data prepared --baseline proj --detector hog --model runs/dpm/model.npz --out eval/dpm
evaluate --compare eval/convnet eval/dpm --out eval
# the detector's score threshold picked on val (the sweep's lowest d), then test scored with it
evaluate --data prepared --split val --baseline proj --detector hog --model runs/dpm/model.npz --sweep-threshold --out eval/dpm_val
evaluate --data prepared --baseline proj --detector hog --model runs/dpm/model.npz --score-threshold 0.7 --out eval/dpm
# Table 1 row of an affordance net on the test roads of a collect_driving folder
evaluate --affordance runs/affordance/best.pt --data driving --out eval/affordance
"""


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="evaluate", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, help="output folder E (metrics.json, predictions.csv, report.json)")
    ap.add_argument("--method", help="method name written into metrics.json")
    add_output_flags(ap, progress=False)
    g = ap.add_argument_group("score a predictions file")
    g.add_argument("--targets", type=Path, help="frame_targets.csv")
    g.add_argument("--predictions", type=Path, help="predictions.csv")
    g = ap.add_argument_group("ConvNets / baseline on a prepared set")
    g.add_argument("--data", type=Path, help="prepared set O (from prepare_kitti)")
    g.add_argument("--split", default=None, help="split to score (default: test where the prepared set holds a "
                   "labelled one, else val; --affordance: test)")
    g.add_argument("--near", type=Path, help="near-range checkpoint (best.pt, or zoo:near)")
    g.add_argument("--far", type=Path, help="far-range checkpoint (best.pt, or zoo:far)")
    g.add_argument("--fusion", type=Path, help="fusion config YAML (default: built-in, = configs/fusion.yaml)")
    g.add_argument("--batch-size", type=int, default=32)
    g.add_argument("--device", default=None, help="torch device (default: cuda when present, else cpu)")
    g.add_argument("--baseline", choices=["proj", "svr"],
                   help="detector + ground projection (proj), or detector + box → distance SVR fitted on the "
                        "train split's labelled boxes (svr)")
    g.add_argument("--detections", type=Path, help="folder of KITTI results files, one per frame")
    g.add_argument("--detector", choices=["hog", "oracle"], help="built-in detector")
    g.add_argument("--ground", choices=["camera", "velodyne", "lidar", "calib"], default="camera",
                   help="ground model for projection: camera (y_rect = camera height), velodyne (the host's "
                   "z = 0 through the calibration), lidar (the frame's fitted plane); calib = camera (old name)")
    g.add_argument("--model", type=Path, help="detector model file (model.npz, or zoo:dpm)")
    g.add_argument("--sweep-threshold", action="store_true", help="sweep the detector score threshold")
    g.add_argument("--score-threshold", type=float,
                   help="keep detections scoring at least this (default: the baseline config's score_threshold); "
                        "pick it on val with --split val --sweep-threshold, then score test with it")
    g.add_argument("--baseline-config", type=Path,
                   help="baseline config YAML (default configs/baseline.yaml)")
    g = ap.add_argument_group("affordance baselines on a collect_driving set (paper Tables 1 and 3)")
    g.add_argument("--affordance-baseline", choices=["gist-whole", "gist-half", "lane"],
                   help="GIST + SVR on --data (a collect_driving folder), or lane detector + SVR on the "
                        "traffic-free 640x480 lane set in --data (rendered there when absent)")
    g.add_argument("--affordance-config", type=Path,
                   help="baseline config YAML (default configs/gist.yaml or configs/lane_baseline.yaml)")
    g.add_argument("--affordance", type=Path, metavar="CHECKPOINT",
                   help="affordance ConvNet checkpoint: its Table 1 row (per-indicator MAE) on the --split "
                        "of --data (a collect_driving folder)")
    g.add_argument("--mirror-tta", action=argparse.BooleanOptionalAction, default=None,
                   help="--affordance: also read each frame flipped left-right and average the outputs "
                        "mirrored back with its own (beyond the paper; docs/driving.md); default: as the "
                        "checkpoint was shipped (its spec's mirror_tta)")
    g.add_argument("--bootstrap", type=int, default=0, metavar="B",
                   help="--affordance: also B resamples of the split's whole roads (seed 0): each column's 90 %% "
                        "interval and the share at or under the paper (eval/bootstrap.py; 0: off)")
    g = ap.add_argument_group("KITTI 2D average precision of a results folder (the official rules)")
    g.add_argument("--ap", action="store_true", help="AP of --results against --labels, Easy/Moderate/Hard")
    g.add_argument("--labels", type=Path, help="folder of KITTI label files (or a KITTI folder with label_2/)")
    g.add_argument("--results", type=Path, help="folder of KITTI results files <frame>.txt (16 fields)")
    g.add_argument("--frames", type=Path, help="split file of the frame ids to evaluate (default: every label file)")
    g.add_argument("--classes", nargs="+", help="classes (default: those of the official list found in the results)")
    g.add_argument("--iou", type=float, help="minimum IoU for every class (default: official, 0.7 vehicles, 0.5 others)")
    g = ap.add_argument_group("compare methods")
    g.add_argument("--compare", nargs="+", type=Path, metavar="METRICS", help="metrics.json files or their folders")
    add_examples(ap, EXAMPLES)
    return ap


def _mode(ap: argparse.ArgumentParser, args: argparse.Namespace) -> str:
    modes = []
    if args.targets is not None or args.predictions is not None:
        modes.append("score")
    if args.near is not None or args.far is not None:
        modes.append("convnet")
    if args.baseline is not None:
        modes.append("baseline")
    if args.compare is not None:
        modes.append("compare")
    if args.ap:
        modes.append("ap")
        if args.labels is None or args.results is None:
            ap.error("--ap needs --labels and --results")
    if args.affordance_baseline is not None:
        modes.append("affordance-baseline")
        if args.data is None:
            ap.error("--affordance-baseline needs --data")
    if args.affordance is not None:
        modes.append("affordance")
        if args.data is None:
            ap.error("--affordance needs --data (a collect_driving folder)")
    if len(modes) != 1:
        ap.error("choose one mode: --targets/--predictions, --near/--far, --baseline, --ap or --compare")
    mode = modes[0]
    if mode == "score" and (args.targets is None or args.predictions is None or args.out is None):
        ap.error("scoring needs --targets, --predictions and --out")
    if mode == "convnet" and (args.near is None or args.far is None or args.data is None or args.out is None):
        ap.error("the ConvNet mode needs --data, --near, --far and --out")
    if mode == "baseline":
        if args.data is None or args.out is None:
            ap.error("the baseline mode needs --data and --out")
        if args.detections is not None and args.detector is not None:
            ap.error("give --detections or --detector, not both")
    return mode


def _ap(args: argparse.Namespace) -> int:
    from kitti_affordance.core.fileio import write_json
    from kitti_affordance.ranging.baselines.ap import evaluate_folders, format_ap_table

    t0 = time.perf_counter()
    result = evaluate_folders(args.labels, args.results, args.classes, args.frames, args.iou)
    if args.out is not None:
        write_json(args.out / "ap.json", result)
        write_report(args.out, {
            "command": "evaluate", "mode": "ap",
            "inputs": {"labels": str(args.labels), "results": str(args.results),
                     "frames": None if args.frames is None else str(args.frames)},
            "did": f"KITTI 2D AP (official rules) of {result['frames']} frames, classes "
                   f"{', '.join(result['classes'])}",
            "outputs": [str(args.out / "ap.json")],
            "frames_without_results": result["missing_results"], "skipped": [],
            "seconds": round(time.perf_counter() - t0, 3),
        })
    print(format_ap_table(result))
    return 0


def _score(args: argparse.Namespace) -> int:
    """``--targets T --predictions P``: Table 4's row of one predictions file."""
    from kitti_affordance.eval.score import TABLE4_HEADER, format_table4_row, score_files

    t0 = time.perf_counter()
    method = args.method or args.predictions.resolve().parent.name
    metrics = score_files(args.targets, args.predictions, args.out, method)
    write_report(args.out, {
        "command": "evaluate", "mode": "score",
        "inputs": {"targets": str(args.targets), "predictions": str(args.predictions)},
        "outputs": [str(args.out / "metrics.json")],
        "did": f"scored {metrics['n_samples']} frame x zone samples (SPEC 3)",
        "skipped": [], "dropped_not_fully_visible": metrics["dropped_not_fully_visible"],
        "seconds": round(time.perf_counter() - t0, 3),
    })
    print(TABLE4_HEADER)
    print(format_table4_row(metrics))
    return 0


def _ranging_split(args: argparse.Namespace) -> str:
    """The split a ranging evaluation scores (printed with the reason)."""
    from kitti_affordance.ranging.samples import evaluation_split, read_meta

    split, why = evaluation_split(read_meta(args.data), args.split)
    print(f"split: {split} ({why})")
    return split


def _convnet(args: argparse.Namespace) -> int:
    """``--near N --far F --data D``: the fused range nets' Table 4 row."""
    from kitti_affordance.eval.score import TABLE4_HEADER, format_table4_row
    from kitti_affordance.ranging.evaluate import evaluate_convnet

    metrics = evaluate_convnet(args.data, args.near, args.far, args.out, split=_ranging_split(args),
                               fusion_config=args.fusion, batch_size=args.batch_size,
                               device=args.device, method=args.method or "ConvNet")
    print(TABLE4_HEADER)
    print(format_table4_row(metrics))
    return 0


def _baseline(args: argparse.Namespace) -> int:
    """``--baseline proj|…``: the detector + ground-projection baseline's Table 4 row."""
    from kitti_affordance.eval.score import TABLE4_HEADER, format_table4_row
    from kitti_affordance.ranging.baselines.evaluate import evaluate_baseline

    result = evaluate_baseline(args.data, args.out, args.detector, args.detections, args.model,
                               args.ground, _ranging_split(args), args.sweep_threshold,
                               config=args.baseline_config, method=args.method, locate=args.baseline,
                               score_threshold=args.score_threshold)
    if isinstance(result, dict) and "penalized" in result:
        print(TABLE4_HEADER)
        print(format_table4_row(result))
    return 0


def _affordance_baseline(args: argparse.Namespace) -> int:
    """``--affordance-baseline gist|lane``: the baseline's Table 1 / Table 3 row."""
    from kitti_affordance.driving.baselines.evaluate import evaluate_affordance_baseline

    evaluate_affordance_baseline(args.affordance_baseline, args.data, args.out, args.affordance_config)
    return 0


def _affordance(args: argparse.Namespace) -> int:
    """``--affordance C``: the affordance ConvNet's Table 1 row and where its error is."""
    from kitti_affordance.driving.evaluate import evaluate_affordance

    evaluate_affordance(args.affordance, args.data, args.out, split=args.split or "test",
                        batch_size=args.batch_size, device=args.device, method=args.method or "ConvNet",
                        mirror_tta=args.mirror_tta, bootstrap=args.bootstrap)
    return 0


def _compare(args: argparse.Namespace) -> int:
    """``--compare M1 M2 …``: Table 4 side by side."""
    from kitti_affordance.eval.compare import compare

    t0 = time.perf_counter()
    print(compare(args.compare, args.out))
    if args.out is not None:
        write_report(args.out, {
            "command": "evaluate", "mode": "compare", "inputs": {"metrics": [str(p) for p in args.compare]},
            "outputs": [str(args.out / "table4.md")], "did": f"Table 4 of {len(args.compare)} methods",
            "skipped": [], "seconds": round(time.perf_counter() - t0, 3)})
    return 0


MODES = {"score": _score, "convnet": _convnet, "baseline": _baseline, "ap": _ap,
         "affordance-baseline": _affordance_baseline, "affordance": _affordance, "compare": _compare}
"""What each mode of :func:`_mode` runs."""


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``evaluate`` command."""
    ap = build_parser()
    args = ap.parse_args(argv)
    mode = _mode(ap, args)
    setup_logging(args.verbose)
    return run_command("evaluate", lambda: MODES[mode](args), lock=args.out)


if __name__ == "__main__":
    raise SystemExit(main())
