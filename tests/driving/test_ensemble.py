"""``zoo average``: affordance nets of one spec read as one, their raw outputs averaged."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from tiny_nets import SPEC, member_state

from kitti_affordance.core.errors import BadInput
from kitti_affordance.driving.ensemble import average_checkpoints
from kitti_affordance.driving.gates import decode_gated
from kitti_affordance.driving.nets import AffordanceSpec, load_affordance_checkpoint, spec_dict
from kitti_affordance.training.checkpoints import CHECKPOINT_FORMAT, save_checkpoint


def _checkpoint(path: Path, seed: int, spec: AffordanceSpec = SPEC) -> Path:
    save_checkpoint(path, {"format": CHECKPOINT_FORMAT, "kind": "affordance", "iteration": 10 * seed,
                           "model": member_state(seed, spec), "model_spec": spec_dict(spec), "best_val": 0.5 + seed})
    return path


def _frames(n: int = 3) -> np.ndarray:
    return np.random.default_rng(7).integers(0, 256, (n, 210, 280, 3), dtype=np.uint8)


def test_the_average_reads_as_the_mean_of_its_members_raw_outputs(tmp_path: Path) -> None:
    paths = [_checkpoint(tmp_path / f"{k}.pt", k) for k in (1, 2, 3)]
    report = average_checkpoints(paths, tmp_path / "avg")
    assert [m["iteration"] for m in report["members"]] == [10, 20, 30]
    avg, task = load_affordance_checkpoint(tmp_path / "avg" / "best.pt")
    assert task == "affordance" and avg.spec.members == 3
    x = torch.from_numpy(_frames()).permute(0, 3, 1, 2)
    with torch.no_grad():
        raw = [load_affordance_checkpoint(p)[0].net(x).numpy().astype(np.float64) for p in paths]
        got = avg.net(x).numpy()
    mean = (raw[0] + raw[1] + raw[2]) / 3.0
    assert not np.allclose(raw[0], raw[1], atol=1e-3)  # the members really differ
    np.testing.assert_allclose(got, mean, atol=1e-5)
    # decoded once, from the averaged regressions and logits (not member by member: the members'
    # decoded readings averaged differ here, where they disagree on a state, by metres)
    np.testing.assert_allclose(avg.predict(_frames()), decode_gated(mean), atol=1e-4)
    each = np.mean([decode_gated(r) for r in raw], axis=0)
    assert np.abs(each - decode_gated(mean)).max() > 1.0


def test_zoo_average_then_zoo_add_ships_it_as_one_net(tmp_path: Path, capsys) -> None:
    from kitti_affordance.cli.zoo import main

    a, b = _checkpoint(tmp_path / "a.pt", 1), _checkpoint(tmp_path / "b.pt", 2)
    assert main(["average", "--out", str(tmp_path / "W"), str(a), str(b)]) == 0
    assert "output average of 2 affordance nets" in capsys.readouterr().out
    report = json.loads((tmp_path / "W" / "report.json").read_text())
    assert [Path(m["checkpoint"]).name for m in report["members"]] == ["a.pt", "b.pt"]
    assert report["model_spec"]["members"] == 2 and report["command"] == "zoo average"
    card = tmp_path / "card.yaml"
    card.write_text(yaml.safe_dump({"data": {"command": "tiny"},
                                    "training": {"command": "zoo average", "iterations": "10 + 20", "minutes": 2.5},
                                    "metrics": {"split": "val", "command": "evaluate", "values": {"ratio": 1.0}}}))
    assert main(["add", "tiny", "--from", str(tmp_path / "W"), "--card", str(card), "--zoo-dir", str(tmp_path / "zoo")]) == 0
    shipped_card = yaml.safe_load((tmp_path / "zoo" / "tiny.yaml").read_text())
    assert shipped_card["training"]["best_iteration"] == [10, 20] and shipped_card["training"]["best_val"] == [1.5, 2.5]
    # no run of its own: the hand-written iterations and minutes stay (a training run's own would win)
    assert (shipped_card["training"]["iterations"], shipped_card["training"]["minutes"]) == ("10 + 20", 2.5)
    shipped, _ = load_affordance_checkpoint(tmp_path / "zoo" / "tiny.pt")
    x = torch.from_numpy(_frames(2)).permute(0, 3, 1, 2)
    with torch.no_grad():
        pa, pb = (load_affordance_checkpoint(p)[0].net(x).numpy() for p in (a, b))
        np.testing.assert_allclose(shipped.net(x).numpy(), 0.5 * (pa + pb), atol=1e-5)


def test_members_of_another_spec_or_one_alone_are_refused_naming_the_file(tmp_path: Path) -> None:
    a = _checkpoint(tmp_path / "a.pt", 1)
    wide = _checkpoint(tmp_path / "wide.pt", 2, AffordanceSpec(**{**spec_dict(SPEC), "width": 0.5}))
    with pytest.raises(BadInput, match="wide.pt.*another spec"):
        average_checkpoints([a, wide], tmp_path / "out")
    with pytest.raises(BadInput, match="at least two"):
        average_checkpoints([a], tmp_path / "out")
    average_checkpoints([a, _checkpoint(tmp_path / "b.pt", 2)], tmp_path / "avg")
    with pytest.raises(BadInput, match="already an average of 2"):
        average_checkpoints([tmp_path / "avg" / "best.pt", a], tmp_path / "out")
    assert not (tmp_path / "out").exists()  # nothing written for a refused average


def test_the_layer_views_look_into_the_first_member(tmp_path: Path) -> None:
    from kitti_affordance.viz.response import load_net

    a, b = _checkpoint(tmp_path / "a.pt", 1), _checkpoint(tmp_path / "b.pt", 2)
    average_checkpoints([a, b], tmp_path / "avg")
    net, size, task = load_net(tmp_path / "avg" / "best.pt")
    first = torch.load(a, map_location="cpu", weights_only=True)["model"]
    assert (size, task) == ((210, 280), "affordance") and hasattr(net, "features")
    assert all(torch.equal(v, first[k]) for k, v in net.state_dict().items())
