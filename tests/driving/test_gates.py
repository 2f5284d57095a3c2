"""Gated affordance outputs: targets, decoding, loss (worked by hand) and a gated net trained,
selected on Table 1's ratio and evaluated through the CLI."""

import json

import numpy as np
import pytest
import torch
import yaml

from kitti_affordance.core.indicators import INDEX, inactive_values, mirror
from kitti_affordance.driving.gates import (
    ACT_NAMES,
    CAR_NAMES,
    GATED_OUT_DIM,
    GatedLoss,
    decode_gated,
    gate_flags,
    gated_targets,
    mirror_outputs,
)


def _states() -> np.ndarray:
    """Three hand-made indicator vectors: in lane with no car ahead, on the left marking with a
    car 20 m ahead in the left lane, everything off."""
    v = np.tile(inactive_values(), (3, 1))
    v[:, 0] = [0.01, -0.02, 0.0]
    v[0, [INDEX["toMarking_ML"], INDEX["toMarking_MR"], INDEX["dist_MM"]]] = [-1.8, 1.9, 60.0]
    v[1, [INDEX["toMarking_L"], INDEX["toMarking_M"], INDEX["dist_L"]]] = [-3.0, 1.0, 20.0]
    return v


def test_flags_by_hand():
    f = gate_flags(_states())
    # activity: LL ML MR RR dLL dMM dRR L M R dL dR, then car: dLL dMM dRR dL dR
    assert f[0].tolist() == [0, 1, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0] + [0, 0, 0, 0, 0]  # 60 m: active, no car
    assert f[1].tolist() == [0, 0, 0, 0, 0, 0, 0, 1, 1, 0, 1, 0] + [0, 0, 0, 1, 0]
    assert f[2].tolist() == [0] * 17


def test_targets_decode_to_the_labels():
    v = _states()
    t = gated_targets(v)
    assert t.shape == (3, GATED_OUT_DIM) == (3, 30)
    np.testing.assert_allclose(decode_gated(t), v, atol=1e-9)


def test_decoding_logits_by_hand():
    out = np.zeros((1, 30))
    out[0, :13] = 0.5  # every regression at the middle of its range
    # activity logits: ML +, MR −, dist_MM +, toMarking_L +, dist_L +, the rest −
    act = -np.ones(12)
    act[[1, 4 + 1, 7, 10]] = 3.0
    car = -np.ones(5)
    car[3] = 2.0  # dist_L: a car; dist_MM: active but no car
    out[0, 13:25], out[0, 25:] = act, car
    got = decode_gated(out)[0]
    assert got[INDEX["angle"]] == pytest.approx(0.0)  # middle of [−0.5, 0.5]
    assert got[INDEX["toMarking_ML"]] == pytest.approx(-2.5)  # middle of [−5, 0]
    assert got[INDEX["toMarking_MR"]] == pytest.approx(5.0)  # inactive: its sentinel
    assert got[INDEX["toMarking_L"]] == pytest.approx(-4.25)  # middle of [−7, −1.5]
    assert got[INDEX["dist_MM"]] == pytest.approx(60.0)  # active, no car: the cap
    assert got[INDEX["dist_L"]] == pytest.approx(37.5)  # middle of [0, 75]
    assert got[INDEX["dist_R"]] == pytest.approx(75.0)  # inactive
    out[0, INDEX["dist_L"]] = 0.9  # a car read at 75 m is at most the cap
    assert decode_gated(out)[0, INDEX["dist_L"]] == pytest.approx(60.0)


def test_loss_by_hand():
    target = torch.tensor(gated_targets(_states()[:1]), dtype=torch.float32)
    pred = target.clone()
    pred[0, 13:] = 0.0  # every logit 0: cross-entropy ln 2 each, 17 of them
    pred[0, INDEX["toMarking_ML"]] += 0.2  # a regressed value: counts
    pred[0, INDEX["toMarking_LL"]] += 0.4  # an inactive truth: does not count
    pred[0, INDEX["dist_MM"]] += 0.4  # active, no car (60 m): does not count
    assert float(GatedLoss("euclidean", 0.0)(pred, target)) == pytest.approx(0.5 * 0.04)
    assert float(GatedLoss("l1", 0.0)(pred, target)) == pytest.approx(0.2)
    assert float(GatedLoss("euclidean", 0.5)(pred, target)) == pytest.approx(0.02 + 0.5 * 17 * np.log(2), rel=1e-5)
    with pytest.raises(ValueError):
        GatedLoss("huber")


def test_focus_weighs_its_terms_by_hand():
    """focus × 3 on toMarking_ML: its |0.2| counts 3 times (0.6), its square 3 times (½·3·0.04),
    its activity logit's ln 2 3 times; on dist_MM (active, no car) only its two logits (activity,
    car) count 3 times, its regression not at all; empty focus is the plain loss to the bit."""
    target = torch.tensor(gated_targets(_states()[:1]), dtype=torch.float32)
    pred = target.clone()
    pred[0, 13:] = 0.0
    pred[0, INDEX["toMarking_ML"]] += 0.2
    pred[0, INDEX["dist_MM"]] += 0.4  # active, no car: no regression term
    ln2 = float(np.log(2))
    assert float(GatedLoss("l1", 0.0, focus=("toMarking_ML",), focus_weight=3.0)(pred, target)) == pytest.approx(0.6)
    assert float(GatedLoss("euclidean", 0.0, focus=("toMarking_ML",), focus_weight=3.0)(pred, target)) == \
        pytest.approx(0.5 * 3 * 0.04, rel=1e-5)
    assert float(GatedLoss("l1", 0.5, focus=("toMarking_ML",), focus_weight=3.0)(pred, target)) == \
        pytest.approx(0.6 + 0.5 * (16 + 3) * ln2, rel=1e-5)
    assert float(GatedLoss("l1", 0.5, focus=("dist_MM",), focus_weight=3.0)(pred, target)) == \
        pytest.approx(0.2 + 0.5 * (15 + 2 * 3) * ln2, rel=1e-5)
    rng = torch.Generator().manual_seed(0)
    noisy = pred + 0.1 * torch.randn(pred.shape, generator=rng)
    assert torch.equal(GatedLoss("l1", 0.05, focus=(), focus_weight=3.0)(noisy, target),
                       GatedLoss("l1", 0.05)(noisy, target))
    with pytest.raises(ValueError, match="toMarking_X"):
        GatedLoss("l1", focus=("toMarking_X",), focus_weight=2.0)


def test_gated_fine_tune_from_a_plain_net_selected_on_table1(collected, tmp_path):
    from kitti_affordance.cli.evaluate import main as evaluate_main
    from kitti_affordance.cli.train import main as train_main
    from kitti_affordance.training.checkpoints import load_checkpoint

    base = {"kind": "affordance", "model": "small", "width": 0.25, "input_scale": 0.5, "batch_size": 4,
            "val_every": 1, "log_every": 1, "device": "cpu", "dropout": 0.0}
    (tmp_path / "a.yaml").write_text(yaml.safe_dump({**base, "iterations": 2}))
    assert train_main([str(tmp_path / "a.yaml"), "--data", str(collected), "--work-dir", str(tmp_path / "a")]) == 0
    plain = load_checkpoint(tmp_path / "a" / "last.pt")["model"]
    (tmp_path / "g.yaml").write_text(yaml.safe_dump({**base, "iterations": 2, "lr": 1e-12, "gated": True,
                                                      "select_by": "table1", "init_from": "a/last.pt"}))
    assert train_main([str(tmp_path / "g.yaml"), "--data", str(collected), "--work-dir", str(tmp_path / "g")]) == 0
    gated = load_checkpoint(tmp_path / "g" / "best.pt")
    # the plain net's weights start the gated one (lr ~0: unchanged); its gate is new, 256 → 17
    for k in (k for k in plain if "running_" not in k and "num_batches" not in k):
        assert torch.allclose(plain[k].float(), gated["model"][k].float(), atol=1e-6), k
    assert tuple(gated["model"]["gate.weight"].shape) == (17, 256)
    assert gated["model_spec"]["gated"] is True
    # best.pt's score is Table 1's mean ratio to the paper's row on val, recomputed from evaluate's table
    out = tmp_path / "ev"
    assert evaluate_main(["--affordance", str(tmp_path / "g" / "best.pt"), "--data", str(collected),
                          "--split", "val", "--out", str(out)]) == 0
    table = json.loads((out / "table1.json").read_text())["mae"]
    paper = dict(zip(table, (0.033, 0.188, 0.155, 0.159, 0.183, 5.085, 4.738, 7.983, 0.316, 0.308, 0.294,
                             8.784, 10.740)))
    ratios = [table[n]["mae"] / paper[n] for n in table if table[n]["mae"] is not None]
    assert gated["best_val"] == pytest.approx(np.mean(ratios), rel=1e-4)
    # a gap is estimated as a car within the cap, the cap, or exactly the sentinel: never in between
    pred = np.genfromtxt(out / "predictions.csv", delimiter=",", names=True)
    for n in ("dist_LL", "dist_MM", "dist_RR", "dist_L", "dist_R"):
        assert np.all((pred[n] <= 60.0) | (pred[n] == 75.0)), n
    # --mirror-tta: recorded, and what it reads of a flipped frame is the mirror of what it reads of
    # the frame (the plain net's readings are not); the gaps' cap and sentinel rule still holds
    assert evaluate_main(["--affordance", str(tmp_path / "g" / "best.pt"), "--data", str(collected),
                          "--split", "val", "--mirror-tta", "--out", str(tmp_path / "ev_tta")]) == 0
    assert json.loads((tmp_path / "ev_tta" / "table1.json").read_text())["mirror_tta"] is True
    from kitti_affordance.driving.nets import load_affordance_checkpoint, read_driving_set

    images = np.array(read_driving_set(collected)[0][:6])
    tta, _ = load_affordance_checkpoint(tmp_path / "g" / "best.pt", mirror_tta=True)
    np.testing.assert_allclose(tta.predict(images[:, :, ::-1]), mirror(tta.predict(images)), atol=1e-4)


def test_gated_is_refused_for_the_reflex_net(collected, tmp_path, capsys):
    from kitti_affordance.cli.train import main as train_main

    (tmp_path / "r.yaml").write_text(yaml.safe_dump({"kind": "reflex", "gated": True, "iterations": 1}))
    assert train_main([str(tmp_path / "r.yaml"), "--data", str(collected), "--work-dir", str(tmp_path / "r")]) == 2
    assert "r.yaml" in capsys.readouterr().err.strip().splitlines()[-1]


@pytest.mark.parametrize("model", ["small", "paper"])
def test_both_nets_carry_the_gate_on_their_256_features(model):
    from kitti_affordance.driving.nets import AffordanceSpec, build_affordance_net

    net = build_affordance_net(AffordanceSpec(model=model, width=0.25, gated=True)).eval()
    assert tuple(net.gate.weight.shape) == (17, 256)
    with torch.no_grad():
        out = net(torch.zeros(2, 3, 210, 280, dtype=torch.uint8))
    assert tuple(out.shape) == (2, 30)
    plain = build_affordance_net(AffordanceSpec(model=model, width=0.25))
    assert plain.gate is None and not any(k.startswith("gate.") for k in plain.state_dict())


def test_mirrored_outputs_by_hand():
    """Logits follow their indicators across the mirror: toMarking_LL's activity comes from
    toMarking_RR's, dist_L's car from dist_R's, dist_MM's stays; regressions n → 1 − n where the
    mirror negates, n → n for gaps. Decoding the mirrored targets of a state gives the mirrored state."""
    out = np.zeros((1, GATED_OUT_DIM))
    out[0, INDEX["toMarking_LL"]], out[0, INDEX["dist_L"]] = 0.3, 0.25
    act = 13 + np.array([ACT_NAMES.index(n) for n in ("toMarking_LL", "toMarking_RR", "dist_MM", "toMarking_L")])
    out[0, act] = [2.0, -4.0, 1.5, 0.5]
    car = 13 + len(ACT_NAMES) + np.array([CAR_NAMES.index(n) for n in ("dist_L", "dist_R")])
    out[0, car] = [1.0, -1.0]
    m = mirror_outputs(out)
    assert abs(m[0, INDEX["toMarking_RR"]] - 0.7) < 1e-12 and m[0, INDEX["dist_R"]] == 0.25
    assert m[0, act].tolist() == [-4.0, 2.0, 1.5, 0.0]  # toMarking_L's from toMarking_R's (0)
    assert m[0, 13 + ACT_NAMES.index("toMarking_R")] == 0.5
    assert m[0, car].tolist() == [-1.0, 1.0]
    np.testing.assert_allclose(mirror_outputs(m), out, atol=1e-12)
    targets = gated_targets(_states())
    targets[:, 13:] = np.where(targets[:, 13:] > 0.5, 1.0, -1.0)  # flags as logits
    np.testing.assert_allclose(decode_gated(mirror_outputs(targets)), mirror(decode_gated(targets)), atol=1e-9)
