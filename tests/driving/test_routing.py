"""``zoo route``: two affordance nets read by system as one checkpoint (in-lane from one, the rest from the other)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from tiny_nets import SPEC, member_state

from kitti_affordance.core.errors import BadInput
from kitti_affordance.driving.nets import (
    AffordanceSpec,
    RoutedOutputs,
    build_affordance_net,
    load_affordance_checkpoint,
    spec_dict,
)
from kitti_affordance.driving.routing import route_checkpoints
from kitti_affordance.training.checkpoints import CHECKPOINT_FORMAT, save_checkpoint

# The gated net's 30 raw outputs: 13 regressions (angle, to_LL, to_ML, to_MR, to_RR, dist_LL, dist_MM, dist_RR,
# to_L, to_M, to_R, dist_L, dist_R), 12 activity logits (the same names but angle: 13-24), 5 car logits
# (dist_LL, dist_MM, dist_RR, dist_L, dist_R: 25-29). The in-lane system's, counted by hand:
IN_LANE_RAW = [1, 2, 3, 4, 5, 6, 7, 13, 14, 15, 16, 17, 18, 19, 25, 26, 27]
IN_LANE_PHYSICAL = [1, 2, 3, 4, 5, 6, 7]


class _Constant(torch.nn.Module):
    def __init__(self, value: float) -> None:
        super().__init__()
        self.value = value

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.full((x.shape[0], 30), self.value)


def _save(path: Path, state: dict[str, torch.Tensor], spec: AffordanceSpec = SPEC) -> Path:
    save_checkpoint(path, {"format": CHECKPOINT_FORMAT, "kind": "affordance", "iteration": 10,
                           "model": state, "model_spec": spec_dict(spec), "best_val": 0.5})
    return path


def _frames(n: int = 3) -> np.ndarray:
    return np.random.default_rng(7).integers(0, 256, (n, 210, 280, 3), dtype=np.uint8)


def test_the_in_lane_columns_come_from_the_second_member() -> None:
    net = RoutedOutputs([_Constant(1.0), _Constant(2.0)], 30)
    out = net(torch.zeros(2, 3, 4, 4))
    expected = np.ones((2, 30))
    expected[:, IN_LANE_RAW] = 2.0
    np.testing.assert_array_equal(out.numpy(), expected)


@pytest.mark.parametrize("tta", [False, True])
def test_a_routed_pair_reads_each_system_as_its_own_net(tmp_path: Path, tta: bool) -> None:
    # a: width 0.25, b: width 0.5; each keeps its width inside the pair
    wide = dataclasses.replace(SPEC, width=0.5)
    a, b = _save(tmp_path / "a.pt", member_state(1)), _save(tmp_path / "b.pt", member_state(2, wide), wide)
    rep = route_checkpoints(a, b, tmp_path / "W")
    assert rep["model_spec"]["members"] == 2 and rep["model_spec"]["routed"]
    assert tuple(rep["model_spec"]["member_widths"]) == (0.25, 0.5)
    frames = _frames()
    pair = load_affordance_checkpoint(tmp_path / "W" / "best.pt", mirror_tta=tta)[0]
    assert sum(p.numel() for p in pair.net.members[0].parameters()) < sum(p.numel() for p in pair.net.members[1].parameters())
    got = pair.predict(frames)
    alone_a = load_affordance_checkpoint(a, mirror_tta=tta)[0].predict(frames)
    alone_b = load_affordance_checkpoint(b, mirror_tta=tta)[0].predict(frames)
    others = [j for j in range(13) if j not in IN_LANE_PHYSICAL]
    np.testing.assert_allclose(got[:, IN_LANE_PHYSICAL], alone_b[:, IN_LANE_PHYSICAL], atol=1e-9)
    np.testing.assert_allclose(got[:, others], alone_a[:, others], atol=1e-9)
    assert np.abs(alone_a - alone_b).max() > 1e-2  # the two nets do read differently


def test_member_widths_apply_to_a_routed_pair_only() -> None:
    with pytest.raises(ValueError, match="member_widths"):
        build_affordance_net(dataclasses.replace(SPEC, members=2, member_widths=(0.25, 0.5)))


def test_zoo_route_writes_a_checkpoint_that_names_both_nets(tmp_path: Path, capsys) -> None:
    from kitti_affordance.cli.zoo import main

    wide = dataclasses.replace(SPEC, width=0.5)
    a, b = _save(tmp_path / "a.pt", member_state(1)), _save(tmp_path / "b.pt", member_state(2, wide), wide)
    assert main(["route", "--out", str(tmp_path / "W"), "--on-marking", str(a), "--in-lane", str(b)]) == 0
    assert "the in-lane system" in capsys.readouterr().out
    report = json.loads((tmp_path / "W" / "report.json").read_text())
    assert report["command"] == "zoo route"
    assert [Path(m["checkpoint"]).name for m in report["members"]] == ["a.pt", "b.pt"]
    # shipped, it reads as the pair it was, each member at its own width
    card = tmp_path / "card.yaml"
    card.write_text(yaml.safe_dump({"data": {"command": "tiny"}, "training": {"command": "zoo route"}}))
    assert main(["add", "pair", "--from", str(tmp_path / "W"), "--card", str(card), "--zoo-dir", str(tmp_path / "zoo"),
                 "--mirror-tta"]) == 0
    shipped = load_affordance_checkpoint(tmp_path / "zoo" / "pair.pt")[0]
    assert shipped.mirror_tta and shipped.spec.routed and shipped.spec.member_widths == (0.25, 0.5)
    frames = _frames()
    np.testing.assert_array_equal(shipped.predict(frames),
                                  load_affordance_checkpoint(tmp_path / "W" / "best.pt", mirror_tta=True)[0].predict(frames))


@pytest.mark.parametrize("other", [dataclasses.replace(SPEC, input_scale=0.5), dataclasses.replace(SPEC, gated=False)])
def test_nets_that_differ_in_more_than_width_are_refused_naming_the_file(tmp_path: Path, other: AffordanceSpec) -> None:
    a = _save(tmp_path / "a.pt", member_state(1))
    b = _save(tmp_path / "b.pt", member_state(2, other), other)
    with pytest.raises(BadInput, match="b.pt.*more than width"):
        route_checkpoints(a, b, tmp_path / "W")
    assert not (tmp_path / "W").exists()


def test_the_pictures_look_into_the_first_member(tmp_path: Path) -> None:
    from kitti_affordance.driving.nets import SmallAffordanceNet
    from kitti_affordance.viz.response import load_net

    wide = dataclasses.replace(SPEC, width=0.5)
    a, b = _save(tmp_path / "a.pt", member_state(1)), _save(tmp_path / "b.pt", member_state(2, wide), wide)
    route_checkpoints(a, b, tmp_path / "W")
    net, size, task = load_net(tmp_path / "W" / "best.pt")
    assert isinstance(net, SmallAffordanceNet) and task == "affordance" and size == (210, 280)
    torch.testing.assert_close(net.state_dict()["head.1.weight"], member_state(1)["head.1.weight"])
