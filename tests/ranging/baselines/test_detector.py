"""The DPM trained on a small synthetic set finds its cars (`train configs/dpm_car.yaml`)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from synthetic_cars import make_set

from kitti_affordance.core.errors import BadInput
from kitti_affordance.kitti.images import read_image
from kitti_affordance.kitti.labels import read_labels, read_results
from kitti_affordance.ranging.baselines.ap import average_precision
from kitti_affordance.ranging.baselines.dpm.detect import GroundBand, band_rows, detect, to_objects
from kitti_affordance.ranging.baselines.dpm.model import Component, DPMModel
from kitti_affordance.ranging.baselines.dpm.train import train_dpm

CONFIG = """kind: dpm
n_components: 2
root_height_cells: 4
n_parts: 6
part_size_cells: 3
min_scale: 0.3
random_negatives_per_frame: 30
latent_rounds: 2
mirror: false
"""


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    root = make_set(tmp_path_factory.mktemp("synthetic"), 40, seed=1)
    cfg = tmp_path_factory.mktemp("cfg") / "dpm.yaml"
    cfg.write_text(CONFIG)
    work = tmp_path_factory.mktemp("work")
    report = train_dpm(cfg, root, work)
    return root, work, report


def test_training_report_and_val_ap(trained):
    root, work, report = trained
    assert report["train_frames"] == 28 and report["val_frames"] == 12
    on_disk = json.loads((work / "report.json").read_text())
    assert on_disk["val"]["ap_moderate"] == pytest.approx(report["val"]["ap_moderate"])
    # random boxes score ~0; the drawn cars are found (the exact R40: the official one samples
    # at most one threshold per true positive, so with 12 frames it stays low whatever the model)
    assert report["val"]["ap_moderate_exact"] > 0.6
    assert set(report["val"]) >= {"ap_easy", "ap_hard_r11", "ap_moderate_r11", "ap_easy_exact"}
    assert report["seconds"] > 0


def test_model_file_and_results_files(trained):
    root, work, _ = trained
    model = DPMModel.load(work / "model.npz")
    assert len(model.components) == 2
    widths = sorted(c.root_shape[1] for c in model.components)
    assert widths[0] <= 6 and widths[1] >= 9  # rear views ~1.25:1, side views ~2.5:1 at 4 cells high
    results = sorted((work / "val_results").glob("*.txt"))
    assert len(results) == 12
    gts, dets = {}, {}
    for path in results:
        dets[path.stem] = read_results(path)  # the results round-trip through the label reader
        gts[path.stem] = read_labels(root / "training" / "label_2" / path.name)
    assert average_precision(gts, dets)["ap"] == pytest.approx(
        json.loads((work / "report.json").read_text())["val"]["ap_moderate"])


def test_detections_hit_a_drawn_car(trained):
    root, work, _ = trained
    model = DPMModel.load(work / "model.npz")
    fid = "000030"
    gt = np.array([o.bbox for o in read_labels(root / "training" / "label_2" / f"{fid}.txt")])
    d = detect(model, read_image(root / "training" / "image_2" / f"{fid}.png"), threshold=0.0)
    assert len(d) >= 1
    best = d.boxes[0]
    iw = np.minimum(best[2], gt[:, 2]) - np.maximum(best[0], gt[:, 0])
    ih = np.minimum(best[3], gt[:, 3]) - np.maximum(best[1], gt[:, 1])
    inter = np.clip(iw, 0, None) * np.clip(ih, 0, None)
    union = (best[2] - best[0]) * (best[3] - best[1]) + (gt[:, 2] - gt[:, 0]) * (gt[:, 3] - gt[:, 1]) - inter
    assert (inter / union).max() > 0.5


def test_wrong_kind_is_bad_input(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("kind: near\n")
    with pytest.raises(BadInput, match="kind"):
        train_dpm(cfg, tmp_path, tmp_path / "w")


def test_fast_detections_match_the_reference_path(trained):
    # the compiled features and scoring (default) against today's numpy path on the same model
    root, work, _ = trained
    model = DPMModel.load(work / "model.npz")
    gts, fast, ref = {}, {}, {}
    same = total = 0
    for fid in [f"{i:06d}" for i in range(28, 40)]:
        rgb = read_image(root / "training" / "image_2" / f"{fid}.png")
        gts[fid] = read_labels(root / "training" / "label_2" / f"{fid}.txt")
        a, b = detect(model, rgb, reference=True), detect(model, rgb)
        ref[fid], fast[fid] = to_objects(a), to_objects(b)
        for box in a.boxes:
            total += 1
            same += bool(len(b) and (np.abs(b.boxes - box).max(axis=1) < 1e-3).any())
    assert same >= 0.95 * total
    ap_ref, ap_fast = average_precision(gts, ref), average_precision(gts, fast)
    assert abs(ap_ref["ap_r40_exact"] - ap_fast["ap_r40_exact"]) <= 0.005
    assert abs(ap_ref["ap"] - ap_fast["ap"]) <= 0.005


def test_band_rows_by_hand():
    # one component 4 cells high, no box offsets, sbin 8, scale 1: boxes 32 px high; horizon at
    # row 100; margin 20 + 0.15·32 = 24.8 px; bottom edge between 100 + 32·1.65/3.5 − 24.8 = 90.29
    # and 100 + 32·1.65/1.2 + 24.8 = 168.8 → top-left rows y = bottom/8 − 4 in [7.29, 17.1]
    comp = Component(np.zeros((4, 5, 31), np.float32), np.zeros((0, 3, 3, 31), np.float32),
                     np.zeros((0, 2), np.int64), np.zeros((0, 4), np.float32))
    model = DPMModel([comp], sbin=8)
    band = GroundBand(1.65, 1.2, 3.5, 20.0, 0.15)
    assert band_rows(model, [1.0], 100.0, band) == [(7, 19)]
    # at scale 0.5 the boxes are 64 px: bottom in [100 + 30.17 − 29.6, 100 + 88 + 29.6] = [100.57, 217.6]
    # → cells of 16 px: y in [2.29, 9.6]
    assert band_rows(model, [0.5], 100.0, band) == [(2, 11)]


def test_training_frames_of_both_cameras_read_lazily(tmp_path):
    from kitti_affordance.core.config import load_config
    from kitti_affordance.kitti.frames import KittiFolder
    from kitti_affordance.kitti.images import write_image
    from kitti_affordance.ranging.baselines.dpm.train import DPMTrainConfig, _load_frames
    root = make_set(tmp_path / "set", 4, seed=4)
    tr = root / "training"
    for fid in ("000000", "000001", "000002", "000003"):  # a right camera 0.5 m to the right: P3[0,3] = -700·0.5
        calib = (tr / "calib" / f"{fid}.txt").read_text().replace("P3: 700 0 240 0 ", "P3: 700 0 240 -350 ")
        (tr / "calib" / f"{fid}.txt").write_text(calib)
        img = read_image(tr / "image_2" / f"{fid}.png")
        write_image(tr / "image_3" / f"{fid}.png", np.ascontiguousarray(img[:, ::-1]))
    (tr / "image_3" / "000002.png").write_bytes(b"not a png")
    calib3 = tr / "calib" / "000003.txt"  # image_3 but no P3 to move its boxes with
    calib3.write_text("".join(line + "\n" for line in calib3.read_text().splitlines() if not line.startswith("P3")))
    cfg_path = tmp_path / "dpm.yaml"
    cfg_path.write_text(CONFIG)
    cfg = load_config(cfg_path, DPMTrainConfig)
    frames, skipped = _load_frames(KittiFolder.find(root), ["000000", "000001", "000002", "000003"], "train", cfg, True)
    assert [f.frame_id for f in frames] == ["000000", "000000_3", "000001", "000001_3"]
    assert [s["frame_id"] for s in skipped] == ["000002", "000003"]
    assert "image_3" in skipped[0]["file"]
    assert skipped[1]["file"] == str(calib3) and "P3" in skipped[1]["reason"]
    left, right = frames[0], frames[1]
    # every label's 3D box (1.6 m deep along z at 20 m, 3.9 m wide): its extreme corners stand at
    # z = 19.2 m, so both edges move by -350 / 19.2 = -18.229 px in image_3; rows stay
    for a, b in zip(left.objects, right.objects):
        np.testing.assert_allclose(np.array(b.bbox) - np.array(a.bbox), [-350 / 19.2, 0, -350 / 19.2, 0], atol=1e-6)
    assert left.horizon_row == right.horizon_row == 88.0
    np.testing.assert_array_equal(right.rgb, read_image(tr / "image_3" / "000000.png"))  # read when asked
    m = left.mirrored()
    np.testing.assert_array_equal(m.rgb, left.rgb[:, ::-1])
    x1, y1, x2, y2 = left.objects[0].bbox
    assert m.objects[0].bbox == (480 - x2, y1, 480 - x1, y2)


def test_dontcare_regions_widen_to_the_left_in_image_3():
    from kitti_affordance.kitti.calib import Calibration
    from kitti_affordance.kitti.labels import Object3D
    from kitti_affordance.ranging.baselines.dpm.train import _camera_3_labels
    calib = Calibration.from_text("P0: 700 0 600 0 0 700 180 0 0 0 1 0\nP1: 700 0 600 0 0 700 180 0 0 0 1 0\n"
                                  "P2: 700 0 600 0 0 700 180 0 0 0 1 0\nP3: 700 0 600 -350 0 700 180 0 0 0 1 0\n"
                                  "R0_rect: 1 0 0 0 1 0 0 0 1\nTr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n")
    dc = Object3D("DontCare", -1, -1, -10, (300.0, 190.0, 340.0, 215.0), -1, -1, -1, -1000, -1000, -1000, -10)
    (got,) = _camera_3_labels([dc], calib, 1.65)
    # bottom edge 35 px below the horizon: flat ground at z = 700·1.65 / 35 = 33 m, disparity 350 / 33 px
    assert got.bbox == pytest.approx((300.0 - 350 / 33.0, 190.0, 340.0, 215.0))
