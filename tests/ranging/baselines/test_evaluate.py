"""The projection baseline on the bundled real frames: oracle boxes, results files, sweeps."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.resources import kitti_sample_root
from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.labels import read_results
from kitti_affordance.ranging.baselines.dpm.detect import Detections, write_results
from kitti_affordance.ranging.baselines.evaluate import evaluate_baseline
from kitti_affordance.ranging.prepare import prepare_kitti

SAMPLE = kitti_sample_root()
CAR_2 = (657.39, 190.13, 700.07, 223.39)  # frame 000002's car (label_2), ~34 m ahead on the right


@pytest.fixture(scope="module")
def prepared(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("prepared")
    prepare_kitti(SAMPLE, out, progress=False)
    return out


def _pred(out: Path, frame: str, zone: str) -> pd.Series:
    df = pd.read_csv(out / "predictions.csv", dtype={"frame_id": str})
    return df[(df.frame_id == frame) & (df.zone == zone)].iloc[0]


def _target(prepared: Path, frame: str, zone: str) -> pd.Series:
    df = pd.read_csv(prepared / "frame_targets.csv", dtype={"frame_id": str})
    return df[(df.frame_id == frame) & (df.zone == zone)].iloc[0]


def test_oracle_flat_ground_shows_the_hill(prepared, tmp_path):
    m = evaluate_baseline(prepared, tmp_path, detector="oracle", ground="calib", split="all", progress=False)
    row = _pred(tmp_path, "000002", "right")
    assert row.present == 1
    # flat ground 1.65 m below the camera: z ≈ f·1.65 / (v − c_v), host y ≈ z + 0.27 (LiDAR ahead of cam 0)
    p2 = Calibration.from_file(SAMPLE / "training" / "calib" / "000002.txt").P2
    z = p2[1, 1] * 1.65 / (CAR_2[3] - p2[1, 2])
    assert row.y == pytest.approx(z + 0.27, abs=0.5)
    # ... far short of the true 32.5 m, because the road there lies 2.27 m below the camera
    assert _target(prepared, "000002", "right").y - row.y > 7
    # frame 000001's car at 58 m projects inside 50 m: a false positive on the left
    assert _pred(tmp_path, "000001", "left").present == 1
    assert m["no_fp"]["n"] == 1 and m["penalized"]["n"] == 9
    assert json.loads((tmp_path / "metrics.json").read_text())["method"].startswith("Oracle")
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["frames_scored"] == 3 and "seconds" in report


def test_oracle_lidar_ground_is_close(prepared, tmp_path):
    m = evaluate_baseline(prepared, tmp_path, detector="oracle", ground="lidar", split="all", progress=False)
    row = _pred(tmp_path, "000002", "right")
    target = _target(prepared, "000002", "right")
    # the box's lower edge centre is the visible face's bottom centre: within ~1 m of the target
    assert abs(row.y - target.y) < 1.0 and abs(row.x - target.x) < 0.5
    assert m["no_fp"]["d"] < 1.0
    assert _pred(tmp_path, "000001", "left").present == 0  # the 58 m car stays beyond 55 m


def test_results_files_threshold_sweep_and_errors(prepared, tmp_path):
    det = tmp_path / "dets"
    write_results(det / "000000.txt", Detections(pd.DataFrame().to_numpy().reshape(0, 4), [], []))
    write_results(det / "000001.txt", Detections([[600.0, 200.0, 660.0, 260.0]], [-1.0], [0]))
    write_results(det / "000002.txt", Detections([list(CAR_2)], [0.9], [0]))
    back = read_results(det / "000002.txt")  # round trip through the label reader
    assert back[0].type == "Car" and back[0].score == pytest.approx(0.9)
    assert back[0].bbox == pytest.approx(CAR_2, abs=0.01)
    cfg = tmp_path / "baseline.yaml"
    cfg.write_text("score_threshold: 0.0\nsweep_min: -1.5\nsweep_max: 1.0\nsweep_step: 0.5\n")
    out = tmp_path / "eval"
    m = evaluate_baseline(prepared, out, detector=None, detections=det, ground="lidar", split="all",
                          sweep_threshold=True, config=cfg, progress=False)
    assert _pred(out, "000001", "central").present == 0  # score −1 < threshold 0
    assert _pred(out, "000002", "right").present == 1
    sweep = pd.read_csv(out / "sweep.csv")
    assert list(sweep.threshold) == [-1.5, -1.0, -0.5, 0.0, 0.5, 1.0]
    # at −1.5 the spurious box (~14 m ahead, central) counts: a false positive worth ~36 m over 9 samples
    assert sweep.d[0] > sweep.d[3] + 3
    assert sweep.d[5] > sweep.d[3]  # at 1.0 the true car is lost as well
    assert m["penalized"]["d"] == pytest.approx(sweep.d[3])
    # the command line's --score-threshold overrides the config: at −1.5 the −1.0 box is kept,
    # and the table equals the sweep's −1.5 row
    from kitti_affordance.cli.evaluate import main as evaluate_main

    low = tmp_path / "eval low"
    assert evaluate_main(["--data", str(prepared), "--baseline", "proj", "--detections", str(det), "--ground", "lidar",
                          "--split", "all", "--baseline-config", str(cfg), "--score-threshold", "-1.5",
                          "--out", str(low)]) == 0
    assert _pred(low, "000001", "central").present == 1
    assert json.loads((low / "metrics.json").read_text())["penalized"]["d"] == pytest.approx(sweep.d[0])
    (det / "000001.txt").unlink()
    with pytest.raises(BadInput, match="000001.txt"):
        evaluate_baseline(prepared, tmp_path / "e2", detections=det, split="all", config=cfg, progress=False)
    with pytest.raises(BadInput, match="no split 'test'"):
        evaluate_baseline(prepared, tmp_path / "e3", detector="oracle", split="test", progress=False)


def test_method_name_can_be_given(prepared, tmp_path):
    m = evaluate_baseline(prepared, tmp_path, detector="oracle", ground="lidar", split="all", progress=False,
                          method="my oracle")
    assert m["method"] == "my oracle"
    assert json.loads((tmp_path / "metrics.json").read_text())["method"] == "my oracle"


def test_dpm_model_of_another_version_is_one_line_exit_2(prepared, tmp_path, capsys):
    from kitti_affordance.cli.evaluate import main

    old = tmp_path / "old_model.npz"
    np.savez(old, header=np.array(json.dumps({"format": "kitti_affordance.dpm/0", "n_components": 0})))
    rc = main(["--data", str(prepared), "--baseline", "proj", "--detector", "hog", "--model", str(old),
               "--split", "all", "--out", str(tmp_path / "e")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "old_model.npz" in err[0] and "dpm/0" in err[0]


def test_every_labelled_object_of_the_real_frames_stands_in_the_ground_band():
    # the band's recall ceiling on real KITTI frames: every labelled object 1.2–3.5 m tall (the
    # band's heights) and over 25 px high — cars, a truck, a cyclist, a pedestrian — is inside it
    from kitti_affordance.kitti.labels import read_labels
    from kitti_affordance.ranging.baselines.dpm.detect import GroundBand

    band, n = GroundBand(), 0
    for lab in sorted((SAMPLE / "training" / "label_2").glob("*.txt")):
        cy = float(Calibration.from_file(SAMPLE / "training" / "calib" / lab.name).P2[1, 2])
        boxes = [o.bbox for o in read_labels(lab) if not o.is_dontcare and 1.2 <= o.h <= 3.5
                 and o.bbox[3] - o.bbox[1] > 25]
        n += len(boxes)
        assert band.contains(np.array(boxes).reshape(-1, 4), cy).all(), lab.name
    assert n >= 5
