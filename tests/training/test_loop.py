"""`train`: checkpoints, log, loss curve, repeatability, --resume, NaN stop, kinds, DDP (gloo)."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from tiny_prepared import TINY_NEAR_CONFIG as TINY

from kitti_affordance.cli.train import main
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.resources import configs_dir
from kitti_affordance.ranging.train import TrainConfig, train_range
from kitti_affordance.training.loop import IterationBatches, LossNotFinite, lr_at


def _cfg(tmp_path: Path, extra: str = "", name: str = "near_tiny.yaml") -> Path:
    path = tmp_path / name
    path.write_text(TINY + extra)
    return path


def _state(work: Path) -> dict:
    return torch.load(work / "last.pt", map_location="cpu", weights_only=True)


def test_train_writes_checkpoints_log_and_curve(tmp_path, prepared):
    work = tmp_path / "W"
    assert main([str(_cfg(tmp_path)), "--data", str(prepared), "--work-dir", str(work)]) == 0
    for name in ("best.pt", "last.pt"):
        ck = torch.load(work / name, map_location="cpu", weights_only=True)
        assert ck["config"]["kind"] == "near" and ck["config"]["width"] == 0.25
        assert ck["model_spec"]["kind"] == "small"
        assert "state" in ck["optimizer"] and "model" in ck
    assert _state(work)["iteration"] == 4
    logdf = pd.read_csv(work / "log.csv")
    assert list(logdf.columns) == ["iteration", "loss", "val_mae", "lr"]
    assert logdf["iteration"].tolist() == [1, 2, 3, 4]
    assert logdf["val_mae"].notna().tolist() == [False, True, False, True]
    assert (logdf["lr"] == 0.01).all()
    speed = pd.read_csv(work / "speed.csv")  # the timings, apart from the reproducible log
    assert speed["iteration"].tolist() == [1, 2, 3, 4] and (speed["images_per_s"] > 0).all()
    assert (work / "loss_curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = json.loads((work / "report.json").read_text())
    assert report["iterations_to"] == 4 and report["train_samples"] == 12 and report["val_samples"] == 3
    # an existing run is not overwritten without --resume
    assert main([str(_cfg(tmp_path)), "--data", str(prepared), "--work-dir", str(work)]) == 2


def test_same_seed_same_weights_and_resume_continues_the_same_run(tmp_path, prepared):
    cfg = _cfg(tmp_path)
    # run c is a second run from scratch (stopped at 2, then resumed): equal to run a means
    # both repeatability of a seeded CPU run and an exact --resume
    train_range(cfg, prepared, tmp_path / "a", progress=False)
    train_range(cfg, prepared, tmp_path / "c", progress=False, iterations=2)
    c_half = _state(tmp_path / "c")
    assert c_half["iteration"] == 2
    train_range(cfg, prepared, tmp_path / "c", resume=True, progress=False)
    a, c = (_state(tmp_path / n)["model"] for n in "ac")
    assert any(not torch.equal(a[k], c_half["model"][k]) for k in a)  # iterations 3-4 did change it
    for k in a:
        assert torch.equal(a[k], c[k]), k
    assert pd.read_csv(tmp_path / "c" / "log.csv")["iteration"].tolist() == [1, 2, 3, 4]
    # run b: the same command again into another folder gives the same bytes (no temp name, no timing)
    train_range(cfg, prepared, tmp_path / "b", progress=False)
    for name in ("last.pt", "best.pt", "log.csv"):
        digest = {n: hashlib.sha256((tmp_path / n / name).read_bytes()).hexdigest() for n in "ab"}
        assert digest["a"] == digest["b"], name
    assert b".tmp" not in (tmp_path / "a" / "last.pt").read_bytes()[:4096]


def test_resume_into_another_kinds_checkpoint_names_file_and_kinds(tmp_path, prepared, capsys):
    work = tmp_path / "W ü"
    assert main([str(_cfg(tmp_path)), "--data", str(prepared), "--work-dir", str(work)]) == 0
    capsys.readouterr()
    far = _cfg(tmp_path, name="far_tiny.yaml")
    far.write_text(TINY.replace("kind: near", "kind: far"))
    before = (work / "last.pt").read_bytes()
    assert main([str(far), "--data", str(prepared), "--work-dir", str(work), "--resume"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(work / "last.pt") in err[0], err
    assert "'near' checkpoint" in err[0] and "trains 'far'" in err[0], err
    wide = _cfg(tmp_path, name="near_wide.yaml")
    wide.write_text(TINY.replace("width: 0.25", "width: 0.5"))
    assert main([str(wide), "--data", str(prepared), "--work-dir", str(work), "--resume"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(work / "last.pt") in err[0] and "another net shape" in err[0], err
    assert (work / "last.pt").read_bytes() == before  # refused before any write


def test_nan_loss_stops_with_a_clear_message(tmp_path, prepared, capsys):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(TINY.replace("lr: 0.01", "lr: 1.0e+30"))
    with pytest.raises(LossNotFinite, match="loss became"):
        train_range(cfg, prepared, tmp_path / "W", progress=False)
    rc = main([str(cfg), "--data", str(prepared), "--work-dir", str(tmp_path / "W2")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and "bad.yaml" in err[-1] and "loss became" in err[-1]


def test_unknown_kind_and_bad_config_are_bad_input(tmp_path, prepared, capsys):
    cfg = tmp_path / "x.yaml"
    cfg.write_text("kind: teleport\n")
    assert main([str(cfg), "--data", str(prepared), "--work-dir", str(tmp_path / "W")]) == 2
    assert "teleport" in capsys.readouterr().err
    cfg.write_text(TINY + "batchsize: 3\n")
    with pytest.raises(BadInput, match="batchsize"):
        train_range(cfg, prepared, tmp_path / "W", progress=False)


def test_lr_schedule_and_batches_by_hand():
    cfg = TrainConfig(lr=0.01, lr_schedule="step", lr_step=10, lr_gamma=0.1, iterations=30)
    assert lr_at(cfg, 9) == pytest.approx(0.01) and lr_at(cfg, 10) == pytest.approx(0.001)
    cos = TrainConfig(lr=0.02, lr_schedule="cosine", iterations=100)
    assert lr_at(cos, 0) == pytest.approx(0.02) and lr_at(cos, 50) == pytest.approx(0.01)
    # 10 samples, batches of 3 on one rank: 3 batches per epoch; iteration 4 = epoch 1, batch 1
    full = IterationBatches(10, 3, seed=5)
    it = iter(full)
    first = [next(it) for _ in range(6)]
    later = next(iter(IterationBatches(10, 3, seed=5, start=4)))
    assert later == first[4]
    assert sorted(sum(first[:3], [])) == sorted(set(sum(first[:3], [])))  # no repeats in an epoch
    # two ranks split each epoch without overlap
    r0 = next(iter(IterationBatches(10, 2, seed=5, rank=0, world=2)))
    r1 = next(iter(IterationBatches(10, 2, seed=5, rank=1, world=2)))
    assert not set(r0) & set(r1)


def test_weighted_batches_draw_in_proportion_and_resume_exactly():
    # 10 samples: sample 0 weighs 3, sample 9 nothing, the rest 1 -> shares 3/11 and 1/11;
    # 2,000 epochs of two batches of 5: 20,000 draws (binomial SD of the share 0.003)
    w = np.array([3.0] + [1.0] * 8 + [0.0])
    it = iter(IterationBatches(10, 5, seed=7, weights=w))
    drawn = np.array([next(it) for _ in range(4000)]).ravel()
    share = np.bincount(drawn, minlength=10) / drawn.size
    assert share[0] == pytest.approx(3 / 11, abs=0.012) and share[9] == 0
    assert share[1:9] == pytest.approx(np.full(8, 1 / 11), abs=0.01)
    assert next(iter(IterationBatches(10, 5, seed=7, start=3, weights=w))) == drawn[15:20].tolist()


@pytest.mark.parametrize("w, why", [(np.ones(9), "9 for 10"), (np.r_[np.ones(9), -1.0], "non-negative"),
                                    (np.zeros(10), "not all zero"), (np.r_[np.ones(9), np.nan], "finite")])
def test_bad_sample_weights_are_refused(w, why):
    with pytest.raises(ValueError, match=why):
        IterationBatches(10, 5, seed=7, weights=w)


def test_torchrun_two_gloo_ranks_end_with_equal_weights(tmp_path, prepared):
    cfg = tmp_path / "ddp.yaml"
    cfg.write_text(TINY.replace("iterations: 4", "iterations: 2"))
    out = tmp_path / "ranks"
    out.mkdir()
    env = {**os.environ, "OMP_NUM_THREADS": "1", "CUDA_VISIBLE_DEVICES": ""}
    worker = Path(__file__).resolve().parent / "ddp_worker.py"
    proc = subprocess.run([sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node=2",
                           str(worker), str(cfg), str(prepared), str(tmp_path / "W"), str(out)],
                          env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    r0 = torch.load(out / "rank0.pt", weights_only=True)
    r1 = torch.load(out / "rank1.pt", weights_only=True)
    assert r0["world_size"] == r1["world_size"] == 2
    start = torch.load(tmp_path / "W" / "last.pt", weights_only=True)
    assert start["iteration"] == 2 and start["world_size"] == 2
    for k, v in r0["params"].items():
        assert torch.equal(v, r1["params"][k]), k


@pytest.mark.parametrize("name", ["near", "far", "near_small", "far_small"])
def test_shipped_configs_load(name):
    from kitti_affordance.core.config import load_config

    path = configs_dir() / f"{name}.yaml"
    cfg = load_config(path, TrainConfig)
    assert cfg.kind == name.split("_")[0]
    if "small" not in name:  # the paper's settings
        assert (cfg.model, cfg.optimizer, cfg.lr, cfg.batch_size, cfg.iterations) == ("paper", "sgd", 0.01, 64, 50000)


def test_weight_average_is_the_moving_mean_of_the_same_runs_weights_and_resumes(tmp_path, prepared):
    d = 0.75
    cfg, ema_cfg = _cfg(tmp_path), _cfg(tmp_path, f"ema_decay: {d}\n", name="ema.yaml")
    # the plain run's weights after each step t: a run of t iterations (validation draws from the
    # global RNG, so a run stopped and resumed at every step would not be the same run)
    w = []
    for it in range(1, 5):
        train_range(cfg, prepared, tmp_path / f"plain{it}", progress=False, iterations=it)
        w.append(_state(tmp_path / f"plain{it}")["model"])
    # the average by hand: e_1 = w_1, e_t = d e_(t-1) + (1 - d) w_t on every float tensor
    e = {k: v.double() for k, v in w[0].items()}
    for wt in w[1:]:
        e = {k: d * e[k] + (1 - d) * wt[k].double() for k in e}
    train_range(ema_cfg, prepared, tmp_path / "ema", progress=False)
    got = _state(tmp_path / "ema")
    assert got["ema_n_averaged"] == 4
    floats = [k for k, v in w[0].items() if v.is_floating_point()]
    assert any(k.endswith("running_mean") for k in floats)  # BatchNorm's statistics are averaged too
    for k in floats:
        assert torch.equal(got["train_model"][k], w[3][k]), k  # training itself is untouched
        assert torch.allclose(got["model"][k].double(), e[k], rtol=1e-5, atol=1e-6), k
    assert any(not torch.allclose(got["model"][k], w[3][k]) for k in floats)
    counts = [k for k in w[0] if k.endswith("num_batches_tracked")]
    assert counts and all(int(got["model"][k]) == int(w[3][k]) == 4 for k in counts)  # copied, not averaged
    # validation scores the average: scoring w_4 (as the plain run does) would give the plain run's figure
    val = {n: pd.read_csv(tmp_path / n / "log.csv")["val_mae"].dropna().tolist() for n in ("plain4", "ema")}
    assert len(val["ema"]) == 2 and val["ema"][1] != val["plain4"][1]
    # stopped at 2 and resumed: the same average and weights as the straight run
    train_range(ema_cfg, prepared, tmp_path / "ema2", progress=False, iterations=2)
    train_range(ema_cfg, prepared, tmp_path / "ema2", resume=True, progress=False)
    again = _state(tmp_path / "ema2")
    for part in ("model", "train_model"):
        for k in got[part]:
            assert torch.equal(got[part][k], again[part][k]), (part, k)
