"""Fixtures of the driving tests: a small collected set (three roads: train, val, test) and a
small gated affordance net trained on it."""

import pytest
import yaml

from kitti_affordance.cli.train import main as train_main
from kitti_affordance.driving.collect import CollectConfig, collect_driving
from kitti_affordance.training.checkpoints import load_checkpoint


@pytest.fixture(scope="module")
def collected(tmp_path_factory):
    out = tmp_path_factory.mktemp("drv")
    cfg = CollectConfig(episode_steps=40, record_every=4, split_cycle=("train", "val", "test"), drift_prob=0.2)
    collect_driving(out, 24, seed=3, config=cfg, progress=False)
    return out


@pytest.fixture
def train_small(collected, tmp_path):
    """``train_small(config, run, resume=False, **extra)``: train a tiny gated affordance net on
    ``collected`` from config ``<config>.yaml`` (``extra`` over its defaults) into work dir
    ``<run>``; the weights of its last.pt."""
    def train(config: str, run: str, resume: bool = False, **extra) -> dict:
        cfg = tmp_path / f"{config}.yaml"
        cfg.write_text(yaml.safe_dump({"kind": "affordance", "model": "small", "width": 0.25, "input_scale": 0.5,
                                       "batch_size": 4, "val_every": 2, "log_every": 1, "dropout": 0.0,
                                       "gated": True, "loss": "l1", "lr_schedule": "constant", **extra}))
        args = [str(cfg), "--data", str(collected), "--work-dir", str(tmp_path / run)]
        assert train_main(args + (["--resume"] if resume else [])) == 0
        return load_checkpoint(tmp_path / run / "last.pt")["model"]
    return train
