"""The model zoo: shipped nets with cards, loaded by ``zoo:<name>``, refused when a byte changed."""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import kitti_affordance.core.zoo as zoo
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.resources import package_dir

SHIPPED = ("near", "far", "affordance", "affordance_p2s2", "affordance_t2", "affordance_t4", "affordance_r", "affordance_p", "affordance_n", "affordance_g11", "affordance_g10", "affordance_g9", "affordance_g8", "affordance_g7", "affordance_g6", "affordance_g5", "affordance_g4", "affordance_g3", "affordance_e", "affordance_l1", "affordance_c32", "reflex", "dpm")


def test_the_listed_nets_are_shipped_within_40_mb() -> None:
    assert set(zoo.zoo_names()) == set(SHIPPED)
    total = sum(p.stat().st_size for p in zoo.zoo_dir().iterdir() if p.is_file())
    assert total <= 40 * 1024 * 1024


@pytest.mark.parametrize("name", SHIPPED)
def test_each_file_matches_the_sha256_on_its_card(name: str) -> None:
    card = zoo.read_card(name)
    data = (zoo.zoo_dir() / card["file"]).read_bytes()
    assert hashlib.sha256(data).hexdigest() == card["sha256"]  # computed here, not by the zoo module
    assert card["size_bytes"] == len(data)


@pytest.mark.parametrize("name", SHIPPED)
def test_each_card_says_how_the_net_was_made_and_what_it_reached(name: str) -> None:
    card = zoo.read_card(name)
    assert card["name"] == name
    for key in ("command", "seed"):
        assert card["data"][key] not in (None, ""), key
    for key in ("command", "iterations", "minutes", "machine"):
        assert card["training"][key] not in (None, ""), key
    metrics = card["metrics"]
    assert metrics["split"] in ("val", "test") and metrics["command"]
    assert metrics["values"] and all(isinstance(v, (int, float)) for v in metrics["values"].values())


@pytest.fixture
def copied_zoo(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A writable copy of the shipped zoo that the loaders read instead."""
    dst = tmp_path / "zoo"
    shutil.copytree(zoo.zoo_dir(), dst)
    monkeypatch.setattr(zoo, "zoo_dir", lambda: dst)
    return dst


@pytest.mark.parametrize("name", ("near", "affordance", "dpm"))
def test_a_changed_file_fails_its_checksum(copied_zoo: Path, name: str) -> None:
    from kitti_affordance.ranging.baselines.dpm.model import DPMModel
    from kitti_affordance.training.checkpoints import load_checkpoint

    card = zoo.read_card(name)
    path = copied_zoo / card["file"]
    raw = bytearray(path.read_bytes())
    raw[len(raw) // 2] ^= 0x01  # one bit, in the middle of the weights
    path.write_bytes(bytes(raw))
    load = DPMModel.load if name == "dpm" else load_checkpoint
    with pytest.raises(BadInput, match="sha256"):
        load(f"zoo:{name}")


def test_an_unknown_name_lists_the_shipped_ones() -> None:
    with pytest.raises(BadInput, match="shipped: .*affordance"):
        zoo.zoo_file("zoo:affordnce")


def test_the_shipped_nets_load_by_name() -> None:
    from kitti_affordance.driving.nets import load_affordance_checkpoint
    from kitti_affordance.ranging.baselines.dpm.model import DPMModel
    from kitti_affordance.ranging.evaluate import load_range_net

    for rng in ("near", "far"):
        _, meta = load_range_net(f"zoo:{rng}", expect_range=rng)
        assert meta["range"] == rng
    assert load_affordance_checkpoint("zoo:affordance")[1] == "affordance"
    assert load_affordance_checkpoint("zoo:reflex")[1] == "reflex"
    assert len(DPMModel.load("zoo:dpm").components) >= 1


def test_shipped_checkpoints_carry_no_optimiser_state() -> None:
    import torch

    ck = torch.load(zoo.zoo_file("near"), map_location="cpu", weights_only=True)
    assert "optimizer" not in ck and "model" in ck and ck["config"]["kind"] == "near"


def test_the_zoo_command_lists_verifies_and_refuses_a_bad_file(copied_zoo: Path, capsys) -> None:
    from kitti_affordance.cli.zoo import main

    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert all(f"zoo:{n}" in out for n in SHIPPED)
    assert main(["verify"]) == 0
    (copied_zoo / zoo.read_card("far")["file"]).write_bytes(b"truncated")
    assert main(["verify"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "zoo:far" in err[0] and "sha256" in err[0]


def test_zoo_add_ships_a_run_with_its_card(tmp_path: Path) -> None:
    import json

    import torch
    import yaml
    from tiny_prepared import make_prepared

    from kitti_affordance.cli.zoo import add_to_zoo
    from kitti_affordance.ranging.evaluate import load_range_net
    from kitti_affordance.ranging.train import train_range

    data = tmp_path / "O"
    make_prepared(data, n_train=4, n_val=2, n_test=1)
    cfg = tmp_path / "near.yaml"
    cfg.write_text("kind: near\nmodel: small\nwidth: 0.25\ninput_scale: 0.25\nbatch_size: 4\niterations: 2\n"
                   "val_every: 2\nlog_every: 1\nworkers: 0\nseed: 1\n")
    train_range(cfg, data, tmp_path / "W", progress=False)
    given = tmp_path / "card.yaml"
    given.write_text(yaml.safe_dump({"data": {"command": "tiny", "seed": 1},
                                     "training": {"command": "train near.yaml", "machine": "test"},
                                     "metrics": {"split": "val", "command": "train", "values": {"mae": 1.0}}}))
    card = add_to_zoo("tiny", tmp_path / "W", given, tmp_path / "zoo")
    shipped = tmp_path / "zoo" / "tiny.pt"
    assert card["sha256"] == hashlib.sha256(shipped.read_bytes()).hexdigest()
    assert card["training"]["iterations"] == 2 and card["training"]["minutes"] is not None
    assert card["training"]["best_iteration"] == 2
    assert yaml.safe_load((tmp_path / "zoo" / "tiny.yaml").read_text())["sha256"] == card["sha256"]
    full = torch.load(tmp_path / "W" / "best.pt", map_location="cpu", weights_only=True)
    net, _ = load_range_net(shipped)
    assert all(torch.equal(v, full["model"][k]) for k, v in net.state_dict().items())
    assert shipped.stat().st_size < (tmp_path / "W" / "best.pt").stat().st_size
    # a run that went on past its best (best.pt at 2, the run to 6): the card says both
    report_path = tmp_path / "W" / "report.json"
    report_path.write_text(json.dumps({**json.loads(report_path.read_text()), "iterations_to": 6}))
    card = add_to_zoo("tiny", tmp_path / "W", given, tmp_path / "zoo")
    assert full["iteration"] == 2
    assert (card["training"]["iterations"], card["training"]["best_iteration"]) == (6, 2)


def test_zoo_add_with_a_broken_card_is_one_line_and_ships_nothing(tmp_path: Path, capsys) -> None:
    from kitti_affordance.cli.zoo import main

    run = tmp_path / "W"
    run.mkdir()
    (run / "best.pt").write_bytes(b"never read")  # the card is read first
    card = tmp_path / "card ü.yaml"
    card.write_text("training:\n  machine: 'a developer's tests'\n")  # an apostrophe inside quotes
    rc = main(["add", "tiny", "--from", str(run), "--card", str(card), "--zoo-dir", str(tmp_path / "zoo")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith(f"zoo: error: {card}:2: not valid YAML"), err
    assert not (tmp_path / "zoo").exists() or not any((tmp_path / "zoo").iterdir())


def test_the_zoo_is_package_data() -> None:
    import tomllib

    pyproject = tomllib.loads((package_dir().parent / "pyproject.toml").read_text())
    globs = pyproject["tool"]["setuptools"]["package-data"]["kitti_affordance"]
    shipped = {p.relative_to(package_dir()) for p in zoo.zoo_dir().iterdir()}
    assert all(any(Path(str(s)).match(g) for g in globs) for s in shipped)


def test_drive_defaults_to_the_shipped_affordance_net(tmp_path: Path) -> None:
    out = tmp_path / "drive.json"
    res = subprocess.run([sys.executable, "-m", "kitti_affordance.cli.drive", "--perception", "convnet",
                          "--km", "0.02", "--seed", "0", "--out", str(out), "--no-progress"],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    import json

    report = json.loads((tmp_path / "report.json").read_text())
    assert report["inputs"]["checkpoint"] == "zoo:affordance"


def test_the_default_affordance_net_is_read_with_mirror_tta_unless_told() -> None:
    """zoo:affordance ships read with mirror TTA (eighteenth step): on a rendered frame its default reading of
    the flipped frame is the mirror of its reading of the frame (the averaged pair is symmetric), a plain
    reading is not, and ``mirror_tta=False`` reads plain."""
    import numpy as np

    from kitti_affordance.core.indicators import mirror
    from kitti_affordance.driving.nets import load_affordance_checkpoint
    from kitti_affordance.sim.camera import preset
    from kitti_affordance.sim.render import Renderer
    from kitti_affordance.sim.traffic import TrafficParams
    from kitti_affordance.sim.world import World

    assert zoo.read_card("affordance")["mirror_tta"] is True
    world = World.random(np.random.default_rng(3), n_lanes=3, length=800.0, traffic=TrafficParams())
    frame = Renderer(preset("torcs")).render(world.scene())
    both = np.stack([frame, frame[:, ::-1]])
    shipped, _ = load_affordance_checkpoint("zoo:affordance")
    plain, _ = load_affordance_checkpoint("zoo:affordance", mirror_tta=False)
    assert shipped.mirror_tta and not plain.mirror_tta
    tta = shipped.predict(both)
    np.testing.assert_allclose(tta[1], mirror(tta[0]), atol=1e-3)
    raw = plain.predict(both)
    assert np.abs(raw[1] - mirror(raw[0])).max() > 1e-2  # the flipped frame alone reads otherwise
