"""SVR/SVC indicator models, the Table 1 MAE, and the baselines end to end on a small set."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from kitti_affordance.core.indicators import INDEX, NAMES, inactive_values
from kitti_affordance.driving.baselines.evaluate import (
    GistBaselineConfig,
    LaneBaselineConfig,
    evaluate_affordance_baseline,
    gist_subset,
)
from kitti_affordance.driving.baselines.svr import AffordanceSVR, SVRParams
from kitti_affordance.eval.table1 import table_mae
from kitti_affordance.sim.ground_truth import compute_indicators


def test_table_mae_by_hand() -> None:
    truth = np.tile(inactive_values(), (3, 1))
    pred = truth.copy()
    j, k = INDEX["toMarking_ML"], INDEX["dist_MM"]
    truth[:2, j] = [-1.0, -2.0]  # sample 2 inactive: not scored
    pred[:, j] = [-1.5, -2.0, -3.0]
    truth[:, k] = [10.0, 55.0, 75.0]  # 55 m is beyond 50 m: not scored; 75 = inactive
    pred[:, k] = [14.0, 0.0, 0.0]
    pred[:, 0], truth[:, 0] = [0.1, -0.1, 0.0], [0.0, 0.0, 0.0]
    mae = table_mae(pred, truth)
    assert mae["toMarking_ML"] == {"mae": pytest.approx(0.25), "n": 2}
    assert mae["dist_MM"] == {"mae": pytest.approx(4.0), "n": 1}
    assert mae["angle"] == {"mae": pytest.approx(0.2 / 3), "n": 3}
    assert mae["toMarking_LL"] == {"mae": None, "n": 0}


def test_svr_recovers_lane_indicators_from_informative_features() -> None:
    # hosts anywhere across a 2-lane road: the features (d, θ) determine the indicators
    # exactly, so the SVR/SVC stack must learn them; a constant guess scores ≈ 0.6 m and 68 %
    rng = np.random.default_rng(0)
    n, w = 900, 3.6
    d = rng.uniform(0.1, 2 * w - 0.1, n)
    th = rng.uniform(-0.1, 0.1, n)
    none = np.zeros(0)
    truth = np.array([compute_indicators(2, w, 0.0, d[i], th[i], 4.5, none, none, none, none) for i in range(n)])
    feats = np.column_stack([d, th])
    names = ("angle", "toMarking_ML", "toMarking_MR", "toMarking_M")
    model = AffordanceSVR(names, SVRParams(svr_c=10.0, svc_c=10.0, gamma=2.0)).fit(feats[:600], truth[:600])
    pred = model.predict(feats[600:])
    mae = table_mae(pred, truth[600:], names)
    assert mae["angle"]["mae"] < 0.02  # θ ∈ ±0.1 rad: a constant guess scores 0.05
    assert mae["toMarking_ML"]["mae"] < 0.25 and mae["toMarking_MR"]["mae"] < 0.25
    assert mae["toMarking_M"]["mae"] < 0.35
    states = model.states(feats[600:])
    true_in_lane = truth[600:, INDEX["toMarking_ML"]] > -4.2
    assert (states["in_lane"] == true_in_lane).mean() > 0.93
    # dist_* are not estimated: their sentinel, 75 m
    np.testing.assert_array_equal(pred[:, INDEX["dist_MM"]], 75.0)


@pytest.fixture(scope="module")
def small_drive_set(tmp_path_factory) -> Path:
    from kitti_affordance.driving.collect import CollectConfig, collect_driving

    out = tmp_path_factory.mktemp("drive")
    # 6 episodes of 10 frames: episodes 1, 3, 5 are test roads; 1, 4 have two lanes
    collect_driving(out, 60, 3, CollectConfig(episode_steps=30, record_every=3, split_cycle=("train", "test")), progress=False)
    return out


def test_gist_subset_is_two_lane_train_rows(small_drive_set) -> None:
    labels = pd.read_parquet(small_drive_set / "labels.parquet")
    idx = gist_subset(labels, GistBaselineConfig(max_train=6))
    assert len(idx) == 6
    assert set(labels["split"].iloc[idx]) == {"train"} and set(labels["n_lanes"].iloc[idx]) == {2}


def test_gist_baseline_end_to_end(small_drive_set, tmp_path, capsys) -> None:
    from kitti_affordance.cli.evaluate import main

    cfg = tmp_path / "gist.yaml"
    cfg.write_text("train_lanes: 0\nmax_train: 50\n")
    out = tmp_path / "e"
    rc = main(["--affordance-baseline", "gist-whole", "--data", str(small_drive_set), "--out", str(out),
               "--affordance-config", str(cfg)])
    assert rc == 0
    table = json.loads((out / "table.json").read_text())
    labels = pd.read_parquet(small_drive_set / "labels.parquet")
    n_test = int((labels["split"] == "test").sum())
    assert table["n_test"] == n_test == 30 and table["n_train"] == 30 and table["features"] == 512
    assert list(table["mae"]) == list(NAMES)
    assert table["mae"]["angle"]["n"] == n_test
    pred = pd.read_csv(out / "predictions.csv")
    assert len(pred) == n_test
    assert (out / "report.json").exists()
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[-1].startswith("GIST whole")


def test_lane_baseline_renders_its_set_and_scores(tmp_path) -> None:
    data = tmp_path / "lane"
    cfg = LaneBaselineConfig(train_frames=12, test_frames=12, episode_steps=40, road_length=1500.0)
    table = evaluate_affordance_baseline("lane", data, tmp_path / "e", cfg, progress=False)
    feats = np.load(data / "lane_features.npy")
    assert feats.shape == (24, 8)
    assert np.load(data / "images.npy", mmap_mode="r").shape == (24, 210, 280, 3)
    assert table["n_train"] == 12 and table["n_test"] == 12
    assert list(table["mae"]) == ["angle", "toMarking_LL", "toMarking_ML", "toMarking_MR", "toMarking_RR",
                                  "toMarking_L", "toMarking_M", "toMarking_R"]
    # traffic-free road with markings on both sides: the detector sees both current-lane lines
    assert (feats[:, 3] == 1).mean() > 0.8 and (feats[:, 7] == 1).mean() > 0.8


def test_the_lane_baseline_never_renders_over_a_collected_set(small_drive_set, tmp_path, capsys) -> None:
    """``--affordance-baseline lane --data D`` renders its lane set into D when D has none; a D that
    holds a collect_driving set is refused in one line and left byte for byte as it was."""
    import hashlib

    from kitti_affordance.cli.evaluate import main

    def digests() -> dict[str, str]:
        return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(small_drive_set.iterdir())
                if p.is_file()}

    before = digests()
    rc = main(["--affordance-baseline", "lane", "--data", str(small_drive_set), "--out", str(tmp_path / "e")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, err
    assert err[0].startswith(f"evaluate: error: {small_drive_set}: holds a data set (images.npy, labels.parquet)"), err
    assert digests() == before and not (small_drive_set / "lane_features.npy").exists()


def test_unknown_data_folder_is_one_line_and_exit_2(tmp_path, capsys) -> None:
    from kitti_affordance.cli.evaluate import main

    rc = main(["--affordance-baseline", "gist-half", "--data", str(tmp_path / "nope"), "--out", str(tmp_path / "e")])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nope" in err[0]


def test_gist_descriptors_cached_once_for_whole_and_half(small_drive_set, tmp_path) -> None:
    from kitti_affordance.driving.baselines.gist import GistParams, gist

    cfg = GistBaselineConfig(train_lanes=0, max_train=50)
    cache = small_drive_set / ".cache"
    evaluate_affordance_baseline("gist-whole", small_drive_set, tmp_path / "w", cfg, progress=False)
    files = sorted(cache.glob("gist_*.npy"))
    assert len(files) == 2  # the train subset and the test split
    labels = pd.read_parquet(small_drive_set / "labels.parquet")
    te = np.flatnonzero(labels["split"].to_numpy() == "test")
    images = np.load(small_drive_set / "images.npy")
    direct = gist(images[te], GistParams())  # the defaults of configs/gist.yaml
    cached = [np.load(f) for f in files]
    assert any(c.shape == direct.shape and np.allclose(c, direct, atol=1e-6) for c in cached)
    mtimes = {f: f.stat().st_mtime_ns for f in files}
    half = evaluate_affordance_baseline("gist-half", small_drive_set, tmp_path / "h", cfg, progress=False)
    assert {f: f.stat().st_mtime_ns for f in files} == mtimes  # read, not recomputed
    assert half["features"] == 256
    for f in files:  # a damaged cache file is computed again, not trusted
        f.write_bytes(b"not an npy file")
    again = evaluate_affordance_baseline("gist-half", small_drive_set, tmp_path / "h2", cfg, progress=False)
    assert again["mae"] == half["mae"]
