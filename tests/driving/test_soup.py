"""``zoo soup``: affordance nets of one spec read as one net whose weights are their mean."""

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
from kitti_affordance.driving.nets import AffordanceSpec, load_affordance_checkpoint, spec_dict
from kitti_affordance.driving.soup import soup_checkpoints
from kitti_affordance.training.checkpoints import CHECKPOINT_FORMAT, save_checkpoint


def _save(path: Path, state: dict[str, torch.Tensor], spec: AffordanceSpec = SPEC, iteration: int = 10) -> Path:
    save_checkpoint(path, {"format": CHECKPOINT_FORMAT, "kind": "affordance", "iteration": iteration,
                           "model": state, "model_spec": spec_dict(spec), "best_val": 0.5})
    return path


def _frames(n: int = 3) -> np.ndarray:
    return np.random.default_rng(7).integers(0, 256, (n, 210, 280, 3), dtype=np.uint8)


def test_every_weight_and_statistic_is_the_members_mean(tmp_path: Path) -> None:
    base = member_state(1)
    # member b is member a with every float tensor shifted by +0.3 (and its batch counts by +50):
    # the soup's tensors are then a's + 0.1 for three members a, a, b, by hand
    a = _save(tmp_path / "a.pt", base)
    shifted = {k: v + 0.3 if v.is_floating_point() else v + 50 for k, v in base.items()}
    b = _save(tmp_path / "b.pt", shifted)
    rep = soup_checkpoints([a, a, b], tmp_path / "soup")
    got = torch.load(tmp_path / "soup" / "best.pt", weights_only=True)["model"]
    assert set(got) == set(base)
    for k, v in base.items():
        if v.is_floating_point():
            torch.testing.assert_close(got[k], v + 0.1, atol=1e-6, rtol=0)
        else:  # integer buffers: the largest
            assert torch.equal(got[k], v + 50)
    assert rep["model_spec"]["members"] == 1 and len(rep["members"]) == 3


def test_the_soup_is_one_net_and_reads_unlike_the_output_average(tmp_path: Path) -> None:
    a, b = _save(tmp_path / "a.pt", member_state(1)), _save(tmp_path / "b.pt", member_state(2))
    soup_checkpoints([a, b], tmp_path / "soup")
    average_checkpoints([a, b], tmp_path / "avg")
    soup, task = load_affordance_checkpoint(tmp_path / "soup" / "best.pt")
    avg, _ = load_affordance_checkpoint(tmp_path / "avg" / "best.pt")
    assert task == "affordance" and soup.spec.members == 1 and avg.spec.members == 2
    n_params = sum(p.numel() for p in soup.net.parameters())
    assert 2 * n_params == sum(p.numel() for p in avg.net.parameters())  # one net's parameters, not two
    x = torch.from_numpy(_frames()).permute(0, 3, 1, 2)
    with torch.no_grad():
        # a soup of a net with itself is that net
        soup_checkpoints([a, a], tmp_path / "self")
        same, _ = load_affordance_checkpoint(tmp_path / "self" / "best.pt")
        np.testing.assert_allclose(same.net(x).numpy(), load_affordance_checkpoint(a)[0].net(x).numpy(), atol=1e-6)
        # the net is not linear in its weights: averaging weights is not averaging outputs
        assert np.abs(soup.net(x).numpy() - avg.net(x).numpy()).max() > 1e-3


def test_zoo_soup_then_zoo_add_ships_it_with_its_members(tmp_path: Path, capsys) -> None:
    from kitti_affordance.cli.zoo import main

    a, b = _save(tmp_path / "a.pt", member_state(1), iteration=10), _save(tmp_path / "b.pt", member_state(2), iteration=20)
    assert main(["soup", "--out", str(tmp_path / "W"), str(a), str(b)]) == 0
    assert "weight average of 2 affordance nets, one net" in capsys.readouterr().out
    report = json.loads((tmp_path / "W" / "report.json").read_text())
    assert report["command"] == "zoo soup" and [Path(m["checkpoint"]).name for m in report["members"]] == ["a.pt", "b.pt"]
    card = tmp_path / "card.yaml"
    card.write_text(yaml.safe_dump({"data": {"command": "tiny"}, "training": {"command": "zoo soup"}}))
    assert main(["add", "tiny", "--from", str(tmp_path / "W"), "--card", str(card), "--zoo-dir", str(tmp_path / "zoo"),
                 "--mirror-tta"]) == 0
    shipped_card = yaml.safe_load((tmp_path / "zoo" / "tiny.yaml").read_text())
    assert shipped_card["training"]["best_iteration"] == [10, 20] and shipped_card["mirror_tta"] is True
    shipped, _ = load_affordance_checkpoint(tmp_path / "zoo" / "tiny.pt")
    assert shipped.spec.members == 1 and shipped.spec.mirror_tta


def test_members_of_another_spec_an_average_or_one_alone_are_refused_naming_the_file(tmp_path: Path) -> None:
    a = _save(tmp_path / "a.pt", member_state(1))
    wide_spec = AffordanceSpec(**{**spec_dict(SPEC), "width": 0.5})
    wide = _save(tmp_path / "wide.pt", member_state(2, wide_spec), wide_spec)
    with pytest.raises(BadInput, match="wide.pt.*another spec"):
        soup_checkpoints([a, wide], tmp_path / "out")
    with pytest.raises(BadInput, match="at least two"):
        soup_checkpoints([a], tmp_path / "out")
    average_checkpoints([a, _save(tmp_path / "b.pt", member_state(2))], tmp_path / "avg")
    with pytest.raises(BadInput, match="avg.*already an average of 2"):
        soup_checkpoints([a, tmp_path / "avg" / "best.pt"], tmp_path / "out")
    assert not (tmp_path / "out").exists()  # nothing written for a refused soup
