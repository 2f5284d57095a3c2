"""drive --perception gt: 2 km in traffic without collision, with a lane change, within the comfort limits."""

import json

import numpy as np
import pandas as pd
import pytest

from kitti_affordance.cli.drive import main

SPEC_KEYS = {"km", "collisions", "collisions_per_100km", "lane_changes", "offroad_s",
             "mean_abs_center_offset_m", "p95_abs_center_offset_m", "mean_speed_kmh", "min_gap_m",
             "min_ttc_s", "max_long_accel", "max_lat_accel", "max_jerk", "perception", "seed"}


def test_gt_drive_2km_with_traffic(tmp_path):
    out = tmp_path / "run" / "drive.json"
    assert main(["--perception", "gt", "--km", "2", "--seed", "1", "--out", str(out), "--no-progress"]) == 0
    res = json.loads(out.read_text())
    assert SPEC_KEYS <= set(res)
    assert res["km"] >= 2.0 and res["perception"] == "gt" and res["seed"] == 1
    assert res["traffic_cars"] > 10  # there was traffic
    assert res["collisions"] == 0 and res["collisions_per_100km"] == 0
    assert res["lane_changes"] >= 1
    assert res["offroad_s"] == 0
    assert res["p95_abs_center_offset_m"] < 0.3
    assert 40.0 < res["mean_speed_kmh"] <= 72.5
    assert res["min_gap_m"] > 2.0
    # comfort: no emergency on this drive, so the controller's limits hold (3 m/s² braking,
    # 2.5 m/s² full throttle, 3 m/s³ jerk); lateral ≤ 3 m/s² from the steering clip (+ rate lag)
    assert res["max_long_accel"] <= 3.0 + 1e-6 and res["max_jerk"] <= 3.0 + 1e-6
    assert res["max_lat_accel"] < 3.2
    report = json.loads((out.parent / "report.json").read_text())
    assert report["command"] == "drive" and report["seconds"] > 0
    # the time series: one row per 0.1 s control step; speed × 0.1 s summed is the distance driven
    trace = pd.read_csv(out.parent / "drive_trace.csv")
    assert list(trace.columns) == ["t_s", "speed_kmh", "center_offset_m", "gap_m"]
    assert len(trace) == res["steps"]
    assert trace.t_s.diff().dropna().round(6).eq(0.1).all()
    assert (trace.speed_kmh / 3.6 * 0.1).sum() / 1000 == pytest.approx(res["km"], abs=0.01)
    assert trace.gap_m.min() == pytest.approx(res["min_gap_m"], abs=1e-3)


def test_same_seed_same_drive(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    for p in (a, b):
        assert main(["--perception", "gt", "--km", "0.3", "--seed", "5", "--out", str(p), "--no-progress"]) == 0
    assert a.read_text() == b.read_text()


@pytest.mark.parametrize("argv, needle", [
    (["--perception", "gt", "--km", "-1"], "km must be > 0"),
    # without --checkpoint convnet drives zoo:affordance (tests/core/test_zoo.py); a wrong name or kind:
    (["--perception", "convnet", "--checkpoint", "zoo:nosuch", "--km", "1"], "no such shipped net"),
    (["--perception", "reflex", "--checkpoint", "zoo:affordance", "--km", "1"], "needs reflex"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, needle):
    assert main(argv + ["--out", str(tmp_path / "d.json"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_angle_smoothing_is_an_ema_of_angle_only():
    from kitti_affordance.driving.drive import smooth_angle

    est = np.zeros(13)
    est[1:] = np.arange(1, 13)  # the other indicators pass through untouched
    prev = None
    amps = []
    for k in range(40):  # a ±0.03 rad alternating estimate (frame-to-frame net noise)
        est[0] = 0.03 if k % 2 == 0 else -0.03
        out = smooth_angle(prev, est, 0.5)
        prev = float(out[0])
        amps.append(abs(prev))
        np.testing.assert_array_equal(out[1:], np.arange(1, 13))
    # y = 0.5·y' + 0.5·x with x = ±A settles at ±A·(1 − w)/(1 + w) = ±A/3
    assert amps[-1] == pytest.approx(0.01, abs=1e-9)
    assert smooth_angle(None, est, 0.5)[0] == est[0]  # the first frame is taken as it is
    assert smooth_angle(0.2, est, 0.0)[0] == est[0]  # weight 0: off


def test_seeds_drive_a_set_of_development_roads(tmp_path, capsys):
    from kitti_affordance.driving.drive import road_kind

    out = tmp_path / "set.json"
    assert main(["--perception", "gt", "--km", "0.3", "--seeds", "4-5", "--out", str(out), "--no-progress"]) == 0
    res = json.loads(out.read_text())
    roads = res["per_road"]
    assert [r["seed"] for r in roads] == [4, 5] and {r["road"] for r in roads} == {"development"}
    # each road is the single-seed drive of that seed
    assert main(["--perception", "gt", "--km", "0.3", "--seed", "5", "--out", str(tmp_path / "one.json"),
                 "--no-progress"]) == 0
    assert json.loads((tmp_path / "one.json").read_text()) == roads[1]
    a = res["all"]
    assert a["km"] == pytest.approx(roads[0]["km"] + roads[1]["km"], abs=1e-3) and a["km"] >= 0.6
    assert a["collisions"] == roads[0]["collisions"] + roads[1]["collisions"]
    assert a["lane_changes"] == roads[0]["lane_changes"] + roads[1]["lane_changes"]
    assert a["min_gap_m"] == min(r["min_gap_m"] for r in roads if r["min_gap_m"] is not None)
    if a["collisions"] == 0:  # the exact upper bound: e^-mu = 0.025 → mu = 3.6889 collisions over a["km"] km
        assert a["collisions_per_100km_95ci"] == pytest.approx([0.0, 3.6889 / (a["km"] / 100)], rel=1e-3)
    printed = capsys.readouterr().out
    assert "| all | development |" in printed
    assert road_kind(3) == "development" and road_kind(1000) == "evaluation" and road_kind(1999) == "evaluation"


@pytest.mark.parametrize("seeds", ["5-4", "x", "1-"])
def test_bad_seed_range_is_exit_2(tmp_path, seeds):
    assert main(["--perception", "gt", "--km", "0.1", "--seeds", seeds, "--out", str(tmp_path / "s.json"),
                 "--no-progress"]) == 2


def test_torch_threads_sets_the_nets_cpu_threads(tmp_path):
    import torch

    from kitti_affordance.driving.drive import DriveConfig, drive

    before = torch.get_num_threads()
    try:
        torch.set_num_threads(2)
        res = drive(perception="convnet", checkpoint="zoo:affordance", km=0.01, seed=0, out=tmp_path / "d.json",
                    config=DriveConfig(torch_threads=1), progress=False)
        assert res["steps"] > 0 and torch.get_num_threads() == 1
        torch.set_num_threads(2)
        drive(perception="convnet", checkpoint="zoo:affordance", km=0.01, seed=0, out=tmp_path / "e.json",
              config=DriveConfig(), progress=False)
        assert torch.get_num_threads() == 2  # 0, the default: torch's own setting is left alone
    finally:
        torch.set_num_threads(before)
