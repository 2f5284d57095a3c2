"""`train` writes its curves as TensorBoard events beside log.csv (read back with TensorBoard)."""

from __future__ import annotations

import time
from pathlib import Path

import pandas as pd
import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from tiny_prepared import TINY_NEAR_CONFIG as TINY

from kitti_affordance.ranging.train import train_range


def _scalars(work: Path) -> dict[str, list[tuple[int, float]]]:
    acc = EventAccumulator(str(work))
    acc.Reload()
    return {tag: [(e.step, e.value) for e in acc.Scalars(tag)] for tag in acc.Tags()["scalars"]}


def test_the_events_hold_the_logged_scalars(tmp_path: Path, prepared: Path) -> None:
    cfg = tmp_path / "near_tiny.yaml"
    cfg.write_text(TINY)
    work = tmp_path / "W"
    train_range(cfg, prepared, work, progress=False)
    assert list(work.glob("events.out.tfevents.*")), "no event file beside log.csv"
    sc = _scalars(work)
    logdf = pd.read_csv(work / "log.csv")
    assert set(sc) == {"train/loss", "train/lr", "train/images_per_s", "val/mae"}
    assert [s for s, _ in sc["train/loss"]] == [1, 2, 3, 4]
    assert [v for _, v in sc["train/loss"]] == pytest.approx(logdf["loss"].tolist(), rel=1e-6)
    assert [v for _, v in sc["train/lr"]] == pytest.approx([0.01] * 4)  # the config's constant lr
    assert [s for s, _ in sc["val/mae"]] == [2, 4]  # val_every 2
    assert [v for _, v in sc["val/mae"]] == pytest.approx(logdf["val_mae"].dropna().tolist(), rel=1e-6)


def test_a_resumed_run_continues_one_curve(tmp_path: Path, prepared: Path) -> None:
    cfg = tmp_path / "near_tiny.yaml"
    cfg.write_text(TINY)
    work = tmp_path / "W"
    train_range(cfg, prepared, work, progress=False, iterations=2)
    # event files are named by the second they were opened in, then host and pid: a resume in
    # the same second could sort before the first run's file (as a reader sees them). Real
    # resumes are seconds apart; so is this one.
    time.sleep(1.05 - time.time() % 1.0)
    train_range(cfg, prepared, work, progress=False, resume=True)
    sc = _scalars(work)
    assert [s for s, _ in sc["train/loss"]] == [1, 2, 3, 4]  # no step twice, none missing
    assert [s for s, _ in sc["val/mae"]] == [2, 4]
