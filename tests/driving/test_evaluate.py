"""evaluate --affordance: Table 1 MAE over active true indicators, checked on a constant net."""

import json

import numpy as np
import pandas as pd
import pytest
import torch

from kitti_affordance.cli.evaluate import main
from kitti_affordance.core.indicators import NAMES, normalise
from kitti_affordance.driving.nets import AffordanceSpec, build_affordance_net, spec_dict
from kitti_affordance.training.checkpoints import CHECKPOINT_FORMAT, save_checkpoint

# the net always says this (physical units, order of NAMES)
PRED = [0.01, -5.4, -1.8, 1.8, 5.4, 30.0, 20.0, 30.0, -4.0, -0.5, 3.0, 15.0, 45.0]
TRUTH = {
    # in lane, everything active; dist_LL 60 (no car) and dist_RR 1.0 fall outside [2, 50] m
    "a": [0.0, -5.5, -1.9, 1.7, 5.3, 60.0, 25.0, 1.0, -7.0, 3.0, 7.0, 75.0, 75.0],
    # in the left lane: no LL marking, dist_LL inactive
    "b": [0.03, -9.0, -1.6, 2.0, 5.6, 75.0, 40.0, 10.0, -7.0, 3.0, 7.0, 75.0, 75.0],
    # on a marking only; dist_R 60 = no car (outside [2, 50])
    "c": [-0.02, -9.0, -5.0, 5.0, 9.0, 75.0, 75.0, 75.0, -4.5, -0.9, 2.7, 12.0, 60.0],
}
# by hand: |PRED − TRUTH| averaged over the rows where the truth counts
EXPECTED = {"angle": (0.02, 3), "toMarking_LL": (0.1, 1), "toMarking_ML": (0.15, 2),
            "toMarking_MR": (0.15, 2), "toMarking_RR": (0.15, 2), "dist_LL": (None, 0),
            "dist_MM": (12.5, 2), "dist_RR": (20.0, 1), "toMarking_L": (0.5, 1),
            "toMarking_M": (0.4, 1), "toMarking_R": (0.3, 1), "dist_L": (3.0, 1), "dist_R": (None, 0)}


@pytest.fixture()
def case(tmp_path):
    data = tmp_path / "drv"
    data.mkdir()
    np.save(data / "images.npy", np.random.default_rng(0).integers(0, 255, (4, 210, 280, 3), dtype=np.uint8))
    rows = [TRUTH["a"], TRUTH["b"], TRUTH["c"], TRUTH["a"]]
    labels = pd.DataFrame(rows, columns=list(NAMES))
    labels["split"] = ["test", "test", "test", "train"]
    labels["steer"] = 0.0
    labels.to_parquet(data / "labels.parquet")
    spec = AffordanceSpec(task="affordance", model="small", width=0.25)
    net = build_affordance_net(spec)
    last = net.head[-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.copy_(torch.tensor(normalise(np.array(PRED)), dtype=torch.float32))
    ckpt = tmp_path / "best.pt"
    save_checkpoint(ckpt, {"format": CHECKPOINT_FORMAT, "model": net.state_dict(), "model_spec": spec_dict(spec)})
    return data, ckpt


def test_table1_row_by_hand(case, tmp_path, capsys):
    data, ckpt = case
    out = tmp_path / "eval"
    assert main(["--affordance", str(ckpt), "--data", str(data), "--out", str(out)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].split(" | ")[1:] == [n.replace("toMarking_", "to_") for n in NAMES]  # paper's columns
    table = json.loads((out / "table1.json").read_text())
    assert table["n_samples"] == 3  # the test split only
    for name, (mae, n) in EXPECTED.items():
        got = table["mae"][name]
        assert got["n"] == n, name
        assert (got["mae"] is None) if mae is None else got["mae"] == pytest.approx(mae, abs=1e-4), name
    row = lines[1].split(" | ")
    assert row[0].strip() == "ConvNet" and row[1] == "0.020" and row[6] == "–" and row[7] == "12.500"
    assert json.loads((out / "report.json").read_text())["mode"] == "affordance"


def test_where_the_error_is_written_beside_table1(case, tmp_path, capsys):
    data, ckpt = case
    out = tmp_path / "eval"
    assert main(["--affordance", str(ckpt), "--data", str(data), "--out", str(out)]) == 0
    assert "where the error is (test" in capsys.readouterr().out
    got = json.loads((out / "error_breakdown.json").read_text())
    assert got["split"] == "test" and got["n_samples"] == 3
    rr = got["indicators"]["dist_RR"]
    # scored on b only (10 m, read 30: +20, a close gap); c's 75 m (no car) is read 30 m: active
    assert rr["n"] == 1 and rr["bias"] == pytest.approx(20.0, abs=1e-3) and rr["missed"] == 0.0
    assert rr["close_n"] == 1 and rr["close_bias"] == pytest.approx(20.0, abs=1e-3)
    assert rr["n_inactive"] == 1 and rr["false_active"] == 1.0
    mm = got["indicators"]["dist_MM"]  # a 25 m and b 40 m, both read 20 m: none close
    assert mm["bias"] == pytest.approx(-12.5, abs=1e-3) and mm["close_n"] == 0 and mm["close_bias"] is None
    state = got["on_marking_state"]  # the curve of eval.table1.on_marking_state, 24 bins over 0.6-1.8 m
    assert [r["lo"] for r in state[:3]] == [0.6, 0.65, 0.7] and state[-1]["hi"] == 1.8 and len(state) == 24


def test_reflex_checkpoint_and_missing_data_are_one_line_errors(case, tmp_path, capsys):
    data, _ = case
    spec = AffordanceSpec(task="reflex", model="small", width=0.25)
    ckpt = tmp_path / "reflex.pt"
    save_checkpoint(ckpt, {"format": CHECKPOINT_FORMAT, "model": build_affordance_net(spec).state_dict(),
                           "model_spec": spec_dict(spec)})
    assert main(["--affordance", str(ckpt), "--data", str(data)]) == 2
    assert main(["--affordance", str(ckpt), "--data", str(tmp_path / "nowhere")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "reflex" in err[0] and "nowhere" in err[1]


def test_bootstrap_resamples_whole_roads(case, tmp_path, capsys):
    data, ckpt = case
    assert main(["--affordance", str(ckpt), "--data", str(data), "--bootstrap", "50"]) == 2
    assert "no episode column" in capsys.readouterr().err  # refused before any frame is read
    labels = pd.read_parquet(data / "labels.parquet")
    labels["episode"] = [0, 1, 2, 0]  # the test rows a, b, c on three roads
    labels.to_parquet(data / "labels.parquet")
    out = tmp_path / "eval"
    assert main(["--affordance", str(ckpt), "--data", str(data), "--out", str(out), "--bootstrap", "3000"]) == 0
    assert "90 % interval over roads (3000 resamples of the split's 3 roads" in capsys.readouterr().out
    boot = json.loads((out / "table1.json").read_text())["bootstrap"]
    assert boot["roads"] == 3
    # to_LL is scored on a alone (0.1 m, under the paper's 0.188): at the aim when road 0 is among the
    # three drawn, 1 - (2/3)^3 = 19/27 of the resamples; dist_MM reads 5 m and 20 m: never at 4.738
    assert boot["indicators"]["toMarking_LL"]["at_or_under_aim"] == pytest.approx(19 / 27, abs=0.03)
    assert boot["indicators"]["dist_MM"]["at_or_under_aim"] == 0.0
    lo, hi = boot["indicators"]["angle"]["lo"], boot["indicators"]["angle"]["hi"]
    assert 0.01 <= lo < 0.02 < hi <= 0.03  # angle errors 0.01, 0.02, 0.03 rad, one a road
