"""Fixtures of the driving tests: a small collected set (three roads: train, val, test)."""

import pytest

from kitti_affordance.driving.collect import CollectConfig, collect_driving


@pytest.fixture(scope="module")
def collected(tmp_path_factory):
    out = tmp_path_factory.mktemp("drv")
    cfg = CollectConfig(episode_steps=40, record_every=4, split_cycle=("train", "val", "test"), drift_prob=0.2)
    collect_driving(out, 24, seed=3, config=cfg, progress=False)
    return out
