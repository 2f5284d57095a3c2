"""prepare_kitti end to end: the real frames, augmentation, bad input, kill -9 and rerun."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import SIMPLE_CALIB, car_line

from kitti_affordance.cli.prepare_kitti import main as prepare_main
from kitti_affordance.ranging.prepare import far_input, near_input, prepare_kitti
from kitti_affordance.ranging.samples import SampleSet


def test_real_frames_end_to_end(kitti_sample, tmp_path):
    report = prepare_kitti(kitti_sample, tmp_path / "out", progress=False)
    assert report["frames_read"] == 3 and report["frames_skipped"] == 0
    t = pd.read_csv(tmp_path / "out" / "frame_targets.csv", dtype={"frame_id": str})
    assert len(t) == 9 and list(t.columns[:5]) == ["frame_id", "zone", "present", "x", "y"]
    # 000000: a pedestrian only; 000001: the truck is not a vehicle class, the car is beyond 55 m
    assert t[t.frame_id != "000002"].present.sum() == 0
    row = t[(t.frame_id == "000002") & (t.zone == "right")].iloc[0]
    # label: x=3.18, z=34.38, l=4.36, ry≈-π/2, camera ≈0.33 m ahead of the LiDAR:
    # y ≈ 34.38 - 4.36/2 + 0.33 ≈ 32.5 m, x ≈ 3.18 + 0.02 m
    assert row.present == 1 and row.cls == "Car" and row.fully_visible == 1
    assert row.y == pytest.approx(32.5, abs=0.1)
    assert row.x == pytest.approx(3.2, abs=0.1)
    assert row.num_lidar_points > 20
    planes = pd.read_csv(tmp_path / "out" / "ground_planes.csv", dtype={"frame_id": str})
    assert list(planes.columns) == ["frame_id", "a", "b", "c", "d", "inliers", "source"]
    assert set(planes["source"]) == {"lidar"}  # the sample frames all have a scan
    assert planes.d.between(1.5, 1.8).all()
    # no ImageSets: one unaugmented split "all"
    s = SampleSet(tmp_path / "out", "far", "all")
    assert len(s) == 3 and s.image(0).shape == (150, 497, 3)


def test_net_inputs_shapes_and_crop():
    img = np.zeros((375, 1242, 3), np.uint8)
    img[:, :, 0] = np.arange(1242)[None, :] % 251
    far = far_input(img)
    assert far.shape == (150, 497, 3)
    # centre crop starts at round(621 - 248.5) = 373 (round half to even gives 372)
    assert far[0, 0, 0] == img[0, 372, 0]
    assert near_input(img).shape == (150, 497, 3)


def test_net_inputs_into_a_batch_row_pad_a_small_image_with_zeros():
    # a 100×300 image is smaller than the 150×497 crop: it sits at rows 25..124, columns 98..397
    # (x0 = round(150 − 248.5) = −98, y0 = round(50 − 75) = −25); the rest of the row is 0
    # whatever the batch held before
    img = np.full((100, 300, 3), 200, np.uint8)
    batch = np.full((2, 150, 497, 3), 9, np.uint8)
    far_input(img, batch[0])
    assert (batch[0, 25:125, 98:398] == 200).all()
    assert batch[0].sum() == 100 * 300 * 3 * 200
    assert (batch[1] == 9).all()
    full = np.random.default_rng(0).integers(0, 256, (375, 1242, 3), dtype=np.uint8)
    far_input(full, batch[1])
    np.testing.assert_array_equal(batch[1], full[112:262, 372:869])  # y0 = round(187.5 − 75) = 112
    near_input(full, batch[0])
    np.testing.assert_array_equal(batch[0], near_input(full))


def make_scene_set(root: Path, frames: dict[str, list[str]], splits: dict[str, list[str]] | None = None,
                   image_3: bool = True) -> Path:
    """A KITTI folder with the simple calib, grey images and the given label lines."""
    tr = root / "training"
    for d in ("image_2", "image_3", "label_2", "calib"):
        (tr / d).mkdir(parents=True, exist_ok=True)
    import cv2
    for i, (fid, lines) in enumerate(frames.items()):
        img = np.full((375, 1242, 3), 40 + i, np.uint8)
        img[:, :600] = 200  # left half bright: mirroring is visible
        cv2.imwrite(str(tr / "image_2" / f"{fid}.png"), img)
        if image_3:
            cv2.imwrite(str(tr / "image_3" / f"{fid}.png"), img // 2)
        (tr / "label_2" / f"{fid}.txt").write_text("".join(ln + "\n" for ln in lines))
        (tr / "calib" / f"{fid}.txt").write_text(SIMPLE_CALIB)
    if splits:
        (root / "ImageSets").mkdir(exist_ok=True)
        for name, ids in splits.items():
            (root / "ImageSets" / f"{name}.txt").write_text("\n".join(ids) + "\n")
    return root


def test_augmentation_of_training_split(tmp_path):
    root = make_scene_set(tmp_path / "k", {
        "000000": [car_line(-5.0, 10.0), car_line(4.0, 40.0)],  # left y=8 (near), right y=38 (far)
        "000001": [],                                            # negative
        "000002": [car_line(0.5, 20.0)],                         # central y=18
    }, splits={"train": ["000000", "000001"], "val": ["000002"]})
    rep = prepare_kitti(root, tmp_path / "o", progress=False)
    near = SampleSet(tmp_path / "o", "near", "train")
    idx = near.index
    # 2 frames × 2 cameras × 2 mirror states
    assert len(near) == 8 and sorted(idx.camera.unique()) == [2, 3]
    r = idx[(idx.frame_id == "000000") & (idx.camera == 2) & (idx.mirror == 0)].iloc[0]
    assert (r.x_left, r.y_left, r.present_left) == pytest.approx((-5.0, 8.0, 1))
    assert (r.x_right, r.y_right, r.present_right) == pytest.approx((6.8, 25.0, 0))  # beyond 25 m: absent
    m = idx[(idx.frame_id == "000000") & (idx.camera == 2) & (idx.mirror == 1)].iloc[0]
    # mirrored: the car's rear (x=-5, depth 8) is at u = 600 + 700·(-5)/8 = 162.5; the near input flips
    # the 1242-wide image about its centre 620.5, so it shows it at 1241 - 162.5 = 1078.5, which camera 2
    # (fx 700, cx 600) reads as x = (1078.5 - 600)·8/700 = 5.4686 (not 5: the flip is not about cx)
    assert (m.x_right, m.y_right, m.present_right) == pytest.approx((5.4686, 8.0, 1), abs=1e-4)
    # image_3 (P3[0,3] = -378: camera 3 sits 378/700 = 0.54 m right) shows the car 0.54 m further left
    r3 = idx[(idx.frame_id == "000000") & (idx.camera == 3) & (idx.mirror == 0)].iloc[0]
    assert (r3.x_left, r3.y_left) == pytest.approx((-5.54, 8.0), abs=1e-4)
    assert (m.x_left, m.y_left, m.present_left) == pytest.approx((-6.8, 25.0, 0))
    i_m = int(np.flatnonzero((idx.frame_id == "000000") & (idx.camera == 2) & (idx.mirror == 1))[0])
    i_o = int(np.flatnonzero((idx.frame_id == "000000") & (idx.camera == 2) & (idx.mirror == 0))[0])
    np.testing.assert_array_equal(near.image(i_m), near.image(i_o)[:, ::-1])
    far = SampleSet(tmp_path / "o", "far", "train")
    f = far.index[(far.index.frame_id == "000000") & (far.index.mirror == 0) & (far.index.camera == 2)].iloc[0]
    assert (f.x_right, f.y_right) == pytest.approx((4.0, 38.0))
    # far mirror: the crop starts at round(621 - 248.5) = 372, so it flips about 372 + 248 = 620:
    # u = 600 + 700·4/38 = 673.684 → 1240 - 673.684 = 566.316 → x = (566.316 - 600)·38/700 = -1.8286 (left zone)
    fm = far.index[(far.index.frame_id == "000000") & (far.index.mirror == 1) & (far.index.camera == 2)].iloc[0]
    assert (fm.x_left, fm.y_left, fm.present_left) == pytest.approx((-1.8286, 38.0, 1), abs=1e-4)
    assert idx[idx.frame_id == "000001"].negative.all()
    test = SampleSet(tmp_path / "o", "near", "val")
    assert len(test) == 1 and test.index.camera.iat[0] == 2 and test.index.mirror.iat[0] == 0
    assert rep["frames_per_split"] == {"train": 2, "val": 1}


def test_bad_frames_are_skipped_and_reported(kitti_copy, tmp_path, capsys):
    tr = kitti_copy / "training"
    for i in range(3, 8):  # more good frames (copies of 000002)
        for d, ext in (("image_2", "png"), ("label_2", "txt"), ("calib", "txt"), ("velodyne", "bin")):
            shutil.copy(tr / d / f"000002.{ext}", tr / d / f"00000{i}.{ext}")
    (tr / "image_2" / "000003.png").write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    with open(tr / "label_2" / "000004.txt", "a") as fh:
        fh.write("Car 0.00 0 1.0 1 2 3\n")
    with open(tr / "label_2" / "000005.txt", "a") as fh:
        fh.write("Car 0.00 0 1.0 1 2 3 4 1.5 1.6 3.9 1.0 1.7 x12 0.1\n")
    (tr / "calib" / "000006.txt").write_text("\n".join(
        ln for ln in (tr / "calib" / "000006.txt").read_text().splitlines() if not ln.startswith("R0_rect")))
    raw = (tr / "velodyne" / "000007.bin").read_bytes()
    (tr / "velodyne" / "000007.bin").write_bytes(raw[: len(raw) - 5])
    out = tmp_path / "out ü"
    rc = prepare_main(["--root", str(kitti_copy), "--out", str(out), "--no-progress", "--workers", "2"])
    assert rc == 0
    printed = capsys.readouterr().out
    import json
    rep = json.loads((out / "report.json").read_text())
    skipped = {s["frame_id"]: s for s in rep["skipped"]}
    assert sorted(skipped) == ["000003", "000004", "000005", "000006", "000007"]
    assert skipped["000003"]["file"].endswith("image_2/000003.png")
    assert "expected 15 or 16 fields" in skipped["000004"]["reason"]
    assert "not a number" in skipped["000005"]["reason"]
    assert "missing R0_rect" in skipped["000006"]["reason"]
    assert "not a multiple of 16" in skipped["000007"]["reason"]
    assert "skipped 000007" in printed
    t = pd.read_csv(out / "frame_targets.csv", dtype={"frame_id": str})
    assert sorted(t.frame_id.unique()) == ["000000", "000001", "000002"]


def test_missing_folder_exits_2_with_one_line(tmp_path, capsys):
    (tmp_path / "k" / "training" / "image_2").mkdir(parents=True)
    rc = prepare_main(["--root", str(tmp_path / "k"), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert "missing label_2/, calib/" in err[0] and "training" in err[0]
    rc = prepare_main(["--root", str(tmp_path / "nowhere"), "--out", str(tmp_path / "o")])
    assert rc == 2 and "no such folder" in capsys.readouterr().err


def _outputs(out: Path) -> dict[str, bytes]:
    files = sorted(p for p in out.rglob("*") if p.is_file() and p.name != "report.json")
    return {str(p.relative_to(out)): p.read_bytes() for p in files}


@pytest.mark.slow
def test_kill_and_rerun_gives_identical_outputs(kitti_copy, tmp_path):
    tr = kitti_copy / "training"
    for i in range(3, 14):
        for d, ext in (("image_2", "png"), ("label_2", "txt"), ("calib", "txt"), ("velodyne", "bin")):
            shutil.copy(tr / d / f"00000{i % 3}.{ext}", tr / d / f"{i:06d}.{ext}")
    ref = tmp_path / "ref"
    prepare_kitti(kitti_copy, ref, progress=False)
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "kitti_affordance.cli.prepare_kitti", "--root", str(kitti_copy),
           "--out", str(out), "--no-progress"]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    for kills_after in (2, 6):  # kill -9 twice, at different points
        proc = subprocess.Popen([sys.executable, "-c",
                                 "from kitti_affordance.cli.prepare_kitti import main; raise SystemExit(main())",
                                 *cmd[3:]], env=env)
        deadline = time.time() + 60
        while time.time() < deadline and proc.poll() is None:
            journal = out / ".cache" / "done.jsonl"
            if journal.is_file() and journal.read_bytes().count(b"\n") >= kills_after:
                break
            time.sleep(0.02)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        assert not (out / "meta.json").exists()
        # no half-written file under a final name: the arrays are still partial files in .cache
        assert not (out / "samples").exists() or not list((out / "samples").glob("*.npy"))
        assert len(list((out / ".cache").glob("*.npy.part"))) == 2  # near and far of the one split
    rc = prepare_main(cmd[3:])
    assert rc == 0
    assert _outputs(out) == _outputs(ref)


def test_crash_while_assembling_then_rerun_gives_identical_outputs(kitti_copy, tmp_path, monkeypatch):
    """A run that dies after the near array was moved to its final name (and with frames to
    leave out of the arrays) resumes to the bytes of an uninterrupted run."""
    import kitti_affordance.ranging.prepare as prep

    tr = kitti_copy / "training"
    for i in range(3, 6):
        for d, ext in (("image_2", "png"), ("label_2", "txt"), ("calib", "txt"), ("velodyne", "bin")):
            shutil.copy(tr / d / f"00000{i % 3}.{ext}", tr / d / f"00000{i}.{ext}")
    (tr / "image_2" / "000004.png").write_bytes(b"\x89PNG\r\n\x1a\n garbage")  # skipped: rows dropped
    ref = tmp_path / "ref"
    prepare_kitti(kitti_copy, ref, progress=False)
    assert len(SampleSet(ref, "near", "all")) == 5
    out = tmp_path / "crashed"
    real = prep._finish_array
    calls = []

    def crash_after_first(*args, **kwargs):
        if calls:
            raise OSError("simulated crash")
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(prep, "_finish_array", crash_after_first)
    with pytest.raises(OSError, match="simulated"):
        prepare_kitti(kitti_copy, out, workers=2, progress=False)
    monkeypatch.setattr(prep, "_finish_array", real)
    assert len(list((out / "samples").glob("*.npy"))) == 1 and not (out / "meta.json").exists()
    prepare_kitti(kitti_copy, out, workers=2, progress=False)
    assert _outputs(out) == _outputs(ref)


def test_empty_or_looping_lidar_is_reported_and_the_plane_falls_back_to_the_calibration(kitti_copy, tmp_path):
    import json

    from kitti_affordance.kitti.calib import Calibration

    tr = kitti_copy / "training"
    (tr / "velodyne" / "000000.bin").write_bytes(b"")  # 0 bytes
    (tr / "velodyne" / "000001.bin").unlink()
    (tr / "velodyne" / "000001.bin").symlink_to(tr / "velodyne" / "000001.bin")  # a link to itself: a loop
    out = tmp_path / "out"
    assert prepare_main(["--root", str(kitti_copy), "--out", str(out), "--no-progress"]) == 0
    rep = json.loads((out / "report.json").read_text())
    notes = {n["frame_id"]: n for n in rep["lidar_notes"]}
    assert sorted(notes) == ["000000", "000001"] and rep["frames_skipped"] == 0
    assert "empty" in notes["000000"]["reason"] and "calibration" in notes["000000"]["reason"]
    planes = pd.read_csv(out / "ground_planes.csv", dtype={"frame_id": str}).set_index("frame_id")
    # host z = 0 is 1.73 m below the LiDAR: a rect point on the plane, worked through the calibration
    # by hand: x_velo = (10, 0, -1.73) -> rect via R0_rect * Tr_velo_to_cam must satisfy a x + b y + c z + d = 0
    calib = Calibration.from_file(tr / "calib" / "000000.txt")
    on_ground = calib.velo_to_rect(np.array([[10.0, 0.0, -1.73], [25.0, 3.0, -1.73]]))
    abcd = planes.loc["000000", ["a", "b", "c", "d"]].to_numpy(float)
    np.testing.assert_allclose(on_ground @ abcd[:3] + abcd[3], 0.0, atol=1e-6)
    assert abcd[1] < 0 and planes.loc["000000", "inliers"] == 0
    assert planes.loc["000000", "source"] == "calibration" and planes.loc["000002", "source"] == "lidar"
    assert np.isfinite(planes.loc["000002", ["a", "b", "c", "d"]].to_numpy(float)).all()
    assert planes.loc["000002", "inliers"] > 1000  # the good frame still fits its own plane
    t = pd.read_csv(out / "frame_targets.csv", dtype={"frame_id": str})
    assert t[t.frame_id == "000000"].num_lidar_points.isna().all()


def test_pool_workers_keep_freed_memory_and_the_caller_does_not(kitti_copy, tmp_path, monkeypatch):
    """prepare_kitti's forked workers set malloc to keep freed memory (their image buffers reused
    frame after frame); the caller's own process is left as it was (workers=1 runs here)."""
    import kitti_affordance.ranging.prepare as prep

    marks = tmp_path / "marks"
    marks.mkdir()

    def mark() -> bool:
        (marks / str(os.getpid())).touch()
        return True

    monkeypatch.setattr(prep, "keep_freed_memory", mark)
    prepare_kitti(kitti_copy, tmp_path / "one", workers=1, progress=False)
    assert not list(marks.iterdir())
    prepare_kitti(kitti_copy, tmp_path / "two", workers=2, progress=False)
    pids = {int(p.name) for p in marks.iterdir()}
    assert len(pids) == 2 and os.getpid() not in pids
    assert _outputs(tmp_path / "two") == _outputs(tmp_path / "one")
