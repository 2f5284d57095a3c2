"""The checked, atomic .mp4 writer (drive videos, perceive): complete videos only, full disk = one line."""

from __future__ import annotations

from pathlib import Path

import cv2  # imported before the writer's module, as in the commands
import numpy as np
import pytest
from full_disk import tiny_disk

from kitti_affordance.core.errors import BadInput
from kitti_affordance.driving.video import Mp4Writer


def _frames(n: int, size: tuple[int, int] = (240, 320)) -> list[np.ndarray]:
    rng = np.random.default_rng(0)
    return [rng.integers(0, 256, (*size, 3), dtype=np.uint8) for _ in range(n)]


def _decoded_frames(path: Path) -> int:
    """Frames that OpenCV decodes from ``path`` one by one (not the container's count)."""
    cap = cv2.VideoCapture(str(path))
    n = 0
    while cap.read()[0]:
        n += 1
    cap.release()
    return n


def test_a_closed_video_holds_every_frame_and_no_temporary_file(tmp_path):
    out = tmp_path / "v ü" / "drive.mp4"
    with Mp4Writer(out, fps=10) as w:
        for f in _frames(7, (48, 64)):
            w.write(f)
        assert not out.exists()  # nothing under the final name while writing
    assert _decoded_frames(out) == 7
    assert sorted(p.name for p in out.parent.iterdir()) == ["drive.mp4"]


def test_an_exception_inside_the_block_leaves_no_video(tmp_path):
    out = tmp_path / "drive.mp4"
    with pytest.raises(KeyboardInterrupt), Mp4Writer(out, fps=10) as w:
        for f in _frames(3, (48, 64)):
            w.write(f)
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def test_a_full_disk_is_one_line_naming_the_video_and_leaves_nothing(tmp_path, capfd):
    disk = tmp_path / "disk"
    with tiny_disk(disk, "256k"):
        out = disk / "drive.mp4"
        w = Mp4Writer(out, fps=10)
        for f in _frames(60):  # ~60 × 20 kB of noise: far over 256 kB
            w.write(f)
        with pytest.raises(BadInput) as ei:
            w.close()
        line = str(ei.value)
        assert line.startswith(f"{out}: cannot write (no space left on device") and "of 60 frames" in line, line
        assert list(disk.iterdir()) == []
    err = capfd.readouterr().err
    assert "Failed to write frame" not in err and "moov atom" not in err, err


def test_drive_into_a_full_disk_exits_2_with_one_line(tmp_path, capfd):
    from kitti_affordance.cli import drive

    disk = tmp_path / "disk"
    with tiny_disk(disk, "64k"):
        video = disk / "drive.mp4"
        rc = drive.main(["--perception", "gt", "--km", "0.3", "--seed", "1", "--out", str(tmp_path / "d.json"),
                         "--video", str(video), "--no-progress"])
        err = [ln for ln in capfd.readouterr().err.splitlines() if ln.strip()]
        assert rc == 2 and len(err) == 1, err
        assert err[0].startswith(f"drive: error: {video}: cannot write (no space left on device"), err
        assert list(disk.iterdir()) == []
    assert (tmp_path / "d.json").is_file()  # the drive itself is kept


def test_the_disk_is_judged_full_while_the_partial_video_still_fills_it(tmp_path, monkeypatch):
    """On a big disk the partial video is what filled it: its space is measured before the file is
    removed (after removal the disk has room again and the error would read as an I/O error)."""
    import shutil
    from collections import namedtuple

    from kitti_affordance.driving import video

    out = tmp_path / "drive.mp4"
    w = Mp4Writer(out, fps=10)
    for f in _frames(3, (48, 64)):
        w.write(f)
    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage",
                        lambda _: usage(10**12, 10**12, 0) if w.tmp.exists() else usage(10**12, 0, 10**12))
    monkeypatch.setattr(video, "video_frame_count", lambda _: 1)  # the muxer could not write the rest
    with pytest.raises(BadInput, match=r"cannot write \(no space left on device: the video holds 1 of 3 frames\)"):
        w.close()
    assert list(tmp_path.iterdir()) == []


def test_a_clip_holds_only_the_steps_of_its_window(tmp_path, monkeypatch):
    """``video_from_s: 2.0``, ``video_to_s: 3.5`` at 10 Hz: the control steps at t = 2.0, 2.1, …,
    3.5 s, 16 frames, of a drive of ≈ 6.7 s (100 m from 54 km/h); a gt drive renders those 16
    frames only."""
    import yaml

    from kitti_affordance.cli import drive
    from kitti_affordance.sim.render import Renderer

    renders = []
    real_render = Renderer.render
    monkeypatch.setattr(Renderer, "render", lambda self, *a, **k: renders.append(1) or real_render(self, *a, **k))
    cfg = tmp_path / "clip.yaml"
    cfg.write_text(yaml.safe_dump({"video_from_s": 2.0, "video_to_s": 3.5}))
    video = tmp_path / "clip.mp4"
    assert drive.main(["--perception", "gt", "--km", "0.1", "--seed", "1", "--out", str(tmp_path / "d.json"),
                       "--video", str(video), "--config", str(cfg), "--no-progress"]) == 0
    assert _decoded_frames(video) == 16
    assert len(renders) == 16
