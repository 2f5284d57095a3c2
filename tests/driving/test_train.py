"""The driving nets' training options (driving/train.py) as a user sets them in a config."""

from __future__ import annotations

import pytest
import torch
import yaml

from kitti_affordance.cli.train import main as train_main


def test_focus_reaches_the_loss_and_weight_one_is_neutral(train_small):
    """From the same start, two iterations with ``focus`` at weight 3 end on other weights than
    the plain run; at weight 1 on the very weights of the plain run (the loss is the same)."""
    train_small("z", "z", iterations=1)
    plain = train_small("p", "p", iterations=2, init_from="z/last.pt")
    neutral = train_small("n", "n", iterations=2, init_from="z/last.pt", focus=["toMarking_L"], focus_weight=1.0)
    focused = train_small("f", "f", iterations=2, init_from="z/last.pt", focus=["toMarking_L", "toMarking_R"],
                          focus_weight=3.0)
    assert all(torch.equal(plain[k], neutral[k]) for k in plain)
    assert any(not torch.equal(plain[k], focused[k]) for k in plain if plain[k].is_floating_point())


def test_focus_without_gates_is_refused_naming_the_config(collected, tmp_path, capsys):
    cfg = tmp_path / "plain.yaml"
    cfg.write_text(yaml.safe_dump({"kind": "affordance", "model": "small", "width": 0.25, "iterations": 1,
                                   "focus": ["toMarking_L"], "focus_weight": 2.0}))
    assert train_main([str(cfg), "--data", str(collected), "--work-dir", str(tmp_path / "run")]) != 0
    err = capsys.readouterr().err
    assert str(cfg) in err and "focus applies to gated nets only" in err
    assert not (tmp_path / "run" / "last.pt").exists()


@pytest.mark.parametrize("value", [["toMarking_X"], "toMarking_L"])
def test_focus_names_must_be_indicators(collected, tmp_path, capsys, value):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump({"kind": "affordance", "gated": True, "focus": value, "focus_weight": 2.0}))
    assert train_main([str(cfg), "--data", str(collected), "--work-dir", str(tmp_path / "run")]) != 0
    err = capsys.readouterr().err
    assert f"{cfg}: key 'focus'" in err and ("a list of any of angle, toMarking_LL" in err or "expected" in err)
