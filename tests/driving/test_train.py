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


def test_widen_starts_a_wider_run_from_a_narrow_nets_function(train_small, collected, tmp_path):
    """``widen: true`` loads a width-0.25 run into a width-0.5 net that computes what the narrow
    net computes (driving/widen.py); the wide run then trains and saves the wide shapes."""
    from kitti_affordance.driving.nets import AffordanceSpec, build_affordance_net
    from kitti_affordance.driving.train import AffordanceTrainConfig, _init_weights

    narrow = train_small("n", "n", iterations=1)
    small_net = build_affordance_net(AffordanceSpec(width=0.25, dropout=0.0, input_scale=0.5, gated=True)).eval()
    small_net.load_state_dict(narrow)
    cfg = AffordanceTrainConfig(model="small", width=0.5, input_scale=0.5, dropout=0.0, gated=True,
                                init_from="n/last.pt", widen=True)
    wide_net = build_affordance_net(AffordanceSpec(width=0.5, dropout=0.0, input_scale=0.5, gated=True)).eval()
    _init_weights(wide_net, cfg, tmp_path / "w.yaml")
    x = torch.rand(2, 3, 210, 280, generator=torch.Generator().manual_seed(0)) * 255
    with torch.no_grad():
        assert torch.allclose(wide_net(x), small_net(x), atol=1e-4)
    wide = train_small("w", "w", iterations=2, width=0.5, init_from="n/last.pt", widen=True)
    assert (narrow["features.1.weight"].shape[0], wide["features.1.weight"].shape[0]) == (8, 12)  # max(8, 24 w)


def test_widen_refuses_a_wider_checkpoint_naming_it(train_small, collected, tmp_path, capsys):
    train_small("n", "n", iterations=1, width=0.5)
    cfg = tmp_path / "w.yaml"
    cfg.write_text(yaml.safe_dump({"kind": "affordance", "model": "small", "width": 0.25, "input_scale": 0.5,
                                   "gated": True, "iterations": 1, "init_from": "n/last.pt", "widen": True}))
    assert train_main([str(cfg), "--data", str(collected), "--work-dir", str(tmp_path / "run")]) != 0
    err = capsys.readouterr().err
    assert "n/last.pt" in err and "widen needs a small net no wider than this run's (0.25)" in err
    assert not (tmp_path / "run" / "last.pt").exists()


def test_widen_without_init_from_is_refused_naming_the_config(collected, tmp_path, capsys):
    cfg = tmp_path / "w.yaml"
    cfg.write_text(yaml.safe_dump({"kind": "affordance", "gated": True, "iterations": 1, "widen": True}))
    assert train_main([str(cfg), "--data", str(collected), "--work-dir", str(tmp_path / "run")]) != 0
    assert f"{cfg}: widen needs init_from" in capsys.readouterr().err


def test_boundary_weight_changes_the_draws_and_weight_one_is_neutral(train_small, collected):
    """From the same start, two iterations with the frames near a state step drawn 3× as often
    (a band of 0.32 m, which 4 of the tiny set's 10 training frames lie in) end on other weights than the
    same weighted draw with a band no frame lies in (every weight 1); at ``boundary_weight`` 1 on
    the very weights of the plain run (the permutation draw is kept)."""
    from kitti_affordance.driving.nets import DrivingSamples
    from kitti_affordance.driving.sampling import boundary_weights

    physical = DrivingSamples(collected, "affordance", "train").physical
    assert 0 < (boundary_weights(physical, 3.0, 0.32) == 3.0).sum() < len(physical)
    assert (boundary_weights(physical, 3.0, 1e-6) == 1.0).all()
    train_small("z", "z", iterations=1)
    plain = train_small("p", "p", iterations=2, init_from="z/last.pt")
    neutral = train_small("n", "n", iterations=2, init_from="z/last.pt", boundary_weight=1.0)
    uniform = train_small("u", "u", iterations=2, init_from="z/last.pt", boundary_weight=3.0, boundary_band_m=1e-6)
    weighted = train_small("b", "b", iterations=2, init_from="z/last.pt", boundary_weight=3.0, boundary_band_m=0.32)
    assert all(torch.equal(plain[k], neutral[k]) for k in plain)
    assert any(not torch.equal(uniform[k], weighted[k]) for k in plain if plain[k].is_floating_point())


def test_boundary_weight_of_the_reflex_net_is_refused_naming_the_config(collected, tmp_path, capsys):
    cfg = tmp_path / "reflex.yaml"
    cfg.write_text(yaml.safe_dump({"kind": "reflex", "model": "small", "width": 0.25, "iterations": 1,
                                   "boundary_weight": 2.0}))
    assert train_main([str(cfg), "--data", str(collected), "--work-dir", str(tmp_path / "run")]) != 0
    err = capsys.readouterr().err
    assert str(cfg) in err and "boundary_weight applies to kind affordance only" in err
