"""``evaluate --affordance C --data D``: the affordance ConvNet's per-indicator error in the
layout of the paper's Table 1.

The checkpoint (``train`` kind ``affordance``) estimates the 13 indicators on the images of one
split of a ``collect_driving`` set (default ``test``: held-out roads, textures and car bodies).
Scoring is :func:`kitti_affordance.eval.table1.table_mae`, the same as the GIST and
lane baselines' rows: mean absolute error per indicator (rad for ``angle``, m else) over the
samples whose *true* indicator is active, the ``dist_*`` columns only where the true gap lies in
[2, 50] m (the paper's rule); an estimate that decodes as inactive is scored at its value (the
sentinel side), so a missed state costs its full error.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import write_csv, write_json, write_report
from kitti_affordance.core.indicators import NAMES
from kitti_affordance.core.progress import progress_bar
from kitti_affordance.driving.nets import load_affordance_checkpoint, read_driving_set
from kitti_affordance.eval.bootstrap import format_bootstrap, road_bootstrap
from kitti_affordance.eval.table1 import (
    CLOSE_GAP_M,
    error_breakdown,
    format_breakdown,
    format_header,
    format_row,
    on_marking_state,
    table_mae,
)

log = logging.getLogger(__name__)


def predict_indicators(predictor: Any, images: np.ndarray, rows: np.ndarray, batch_size: int = 64,
                       progress: bool = True) -> np.ndarray:
    """Physical indicator estimates (len(rows)×13) of ``images[rows]`` (N×210×280×3 uint8)."""
    out = np.zeros((len(rows), len(NAMES)))
    with torch.inference_mode():
        for a in progress_bar(range(0, len(rows), batch_size), desc="affordance", unit="batch",
                      disable=not progress):
            out[a:a + batch_size] = predictor.predict(np.asarray(images[rows[a:a + batch_size]]))
    return out


def _write_outputs(out: Path, result: dict[str, Any], pred: np.ndarray, truth: np.ndarray, rows: np.ndarray,
                   seconds: float) -> None:
    """``table1.json``, ``error_breakdown.json``, ``predictions.csv`` (``row`` + the 13 estimates) and
    ``report.json`` of one :func:`evaluate_affordance` reading, each written atomically into ``out``."""
    split, checkpoint, data = result["split"], result["checkpoint"], result["data"]
    write_json(out / "table1.json", {k: v for k, v in result.items() if k != "breakdown"})
    write_json(out / "error_breakdown.json", {"split": split, "n_samples": int(len(rows)),
                                               "close_gap_m": CLOSE_GAP_M, "indicators": result["breakdown"],
                                               "on_marking_state": on_marking_state(pred, truth)})
    pred_df = pd.DataFrame(pred, columns=list(NAMES))
    pred_df.insert(0, "row", rows)
    write_csv(out / "predictions.csv", pred_df)
    write_report(out, {"command": "evaluate", "mode": "affordance",
                       "inputs": {"checkpoint": checkpoint, "data": data},
                       "outputs": [str(out / n) for n in ("table1.json", "error_breakdown.json", "predictions.csv")],
                       "did": f"estimated the 13 indicators on {len(rows)} {split} samples; "
                              f"MAE over active true values (dist_*: true gap in [2, 50] m)"
                              + ("; each frame also read flipped, outputs averaged (mirror_tta)" if result["mirror_tta"] else ""),
                       "skipped": [], "seconds": round(seconds, 2)})


def evaluate_affordance(checkpoint: str | Path, data: str | Path, out: str | Path | None = None,
                        split: str = "test", batch_size: int = 64, device: str | None = None,
                        method: str = "ConvNet", progress: bool = True, mirror_tta: bool | None = None,
                        bootstrap: int = 0) -> dict[str, Any]:
    """Table 1 row of ``checkpoint`` (averaged with its mirrored reading when ``mirror_tta``:
    :class:`~kitti_affordance.driving.nets.AffordancePredictor`; None: as the checkpoint's spec says) on split ``split`` of ``data``; prints header + row and where
    the error is (:func:`~kitti_affordance.eval.table1.error_breakdown`), writes ``table1.json``,
    ``error_breakdown.json`` (with :func:`~kitti_affordance.eval.table1.on_marking_state` under
    ``on_marking_state``), ``predictions.csv`` and ``report.json`` into ``out`` when given.

    ``bootstrap`` > 0: that many resamples of the split's whole roads
    (:func:`~kitti_affordance.eval.bootstrap.road_bootstrap`, seed 0), printed and kept in ``table1.json``.

    Returns ``{"method", "split", "n_samples", "mae", "breakdown", "table", "checkpoint", "data", "mirror_tta",
    "bootstrap"}``: ``mae`` per indicator ``{"mae", "n"}``, ``breakdown`` per indicator the keys of
    :func:`~kitti_affordance.eval.table1.error_breakdown`, ``table`` the printed Table 1 lines,
    ``bootstrap`` None or the keys of :func:`~kitti_affordance.eval.bootstrap.road_bootstrap`."""
    t0 = time.time()
    images, labels = read_driving_set(data)
    rows = np.flatnonzero(labels["split"].to_numpy() == split)
    if len(rows) == 0:
        raise BadInput(Path(data) / "labels.parquet", f"no samples in split {split!r}")
    if bootstrap > 0 and "episode" not in labels.columns:
        raise BadInput(Path(data) / "labels.parquet", "has no episode column: --bootstrap resamples whole roads")
    dev = device or ("cuda" if torch.cuda.is_available() else "cpu")
    predictor, task = load_affordance_checkpoint(checkpoint, dev, mirror_tta=mirror_tta)
    if task != "affordance":
        raise BadInput(checkpoint, f"is a {task} checkpoint; --affordance needs an affordance one")
    pred = predict_indicators(predictor, images, rows, batch_size, progress)
    truth = labels[list(NAMES)].to_numpy(np.float64)[rows]
    mae, breakdown = table_mae(pred, truth), error_breakdown(pred, truth)
    lines = [format_header(NAMES), format_row(method, mae)]
    boot = road_bootstrap(pred, truth, labels["episode"].to_numpy()[rows], bootstrap) if bootstrap > 0 else None
    if boot is not None:
        lines += [""] + format_bootstrap(boot)
    result = {"method": method, "split": split, "n_samples": int(len(rows)), "mae": mae, "breakdown": breakdown,
              "table": lines, "checkpoint": str(checkpoint), "data": str(data),
              "mirror_tta": predictor.mirror_tta, "bootstrap": boot}
    if out is not None:
        _write_outputs(Path(out), result, pred, truth, rows, time.time() - t0)
    for line in lines + ["", f"where the error is ({split}; missed: active truth read as inactive, "
                                 f"close_bias: true gap <= {CLOSE_GAP_M:g} m)"] + format_breakdown(breakdown):
        print(line)
    log.info("affordance Table 1 on %d %s samples in %.1f s", len(rows), split, time.time() - t0)
    return result
