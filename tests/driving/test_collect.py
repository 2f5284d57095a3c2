"""collect_driving output, its held-out test roads, and the affordance net trained and driven on it."""

import json

import numpy as np
import pytest
import torch
import yaml

from kitti_affordance.core.indicators import NAMES, active_mask
from kitti_affordance.driving.collect import CollectConfig, collect_driving
from kitti_affordance.driving.nets import DrivingSamples, read_driving_set


def test_layout_and_labels(collected):
    images, labels = read_driving_set(collected)
    assert images.shape == (24, 210, 280, 3) and images.dtype == np.uint8
    assert set(labels["split"]) == {"train", "val", "test"}
    assert set(labels["n_lanes"]) == {1, 2, 3}
    assert images.reshape(24, -1).std(axis=1).min() > 5  # real pictures, not blank
    ind = labels[list(NAMES)].to_numpy()
    act = active_mask(ind)
    both = act[:, 2] & act[:, 3]  # in-lane: MR − ML is the lane width (3.3–4.0 m)
    width = ind[both, 3] - ind[both, 2]
    assert np.all((width > 3.29) & (width < 4.01))
    # held out: test roads use texture ids ≡ 7 (mod 8), train roads never do
    tex = labels.groupby("split")["texture_id"].apply(lambda s: set(s % 8))
    assert tex["test"] == {7} and 7 not in tex["train"] and 7 not in tex["val"]
    # cycle (train, val, test), 10 frames an episode: episodes 0 / 1 / 2, the last cut at 4 frames
    roads = {n: set(labels[labels.split == n].episode) for n in ("train", "val", "test")}
    assert roads == {"train": {0}, "val": {1}, "test": {2}}
    report = json.loads((collected / "report.json").read_text())
    assert report["did"]["frames"] == 24
    assert report["did"]["roads"] == {"train": [0], "val": [1], "test": [2]}
    assert (report["did"]["train_frames"], report["did"]["val_frames"], report["did"]["test_frames"]) == (10, 10, 4)


def test_an_episode_is_its_own_road(tmp_path):
    """Episode e is drawn from default_rng([seed, e]) alone: a set that starts at another cycle
    position holds the same road (texture, lanes, labels) for the same episode number."""
    cfg = CollectConfig(episode_steps=12, record_every=4, split_cycle=("train", "val", "test"), view_prob=0.0)
    collect_driving(tmp_path / "a", 6, seed=5, config=cfg, progress=False)
    collect_driving(tmp_path / "b", 3, seed=5, config=cfg, progress=False)
    a, b = (read_driving_set(tmp_path / n)[1] for n in ("a", "b"))
    np.testing.assert_array_equal(a[a.episode == 0][list(NAMES)].to_numpy(), b[list(NAMES)].to_numpy())
    assert a[a.episode == 0].texture_id.iloc[0] == b.texture_id.iloc[0]
    assert a[a.episode == 1].split.iloc[0] == "val"


def test_a_bad_split_cycle_is_refused(tmp_path):
    from kitti_affordance.core.errors import BadInput

    with pytest.raises(BadInput, match="split_cycle"):
        collect_driving(tmp_path / "x", 3, seed=0, config=CollectConfig(split_cycle=("train", "dev")), progress=False)


def test_mirrored_samples_are_flipped_frames_with_swapped_targets(collected):
    """``mirror=True``: item n + i is item i flipped left–right; its targets swap left and right.
    By the normalisations' ranges (angle ±0.5 rad, toMarking_ML [−5, 0] and MR [0, 5] m, the
    reflex's ±0.1 rad), a value and its mirror's targets add up to 1.0; gaps are copied."""
    plain = DrivingSamples(collected, "affordance", "train")
    twin = DrivingSamples(collected, "affordance", "train", mirror=True)
    n = len(plain)
    assert len(twin) == 2 * n
    col = {k: NAMES.index(k) for k in ("angle", "toMarking_ML", "toMarking_MR", "dist_LL", "dist_RR", "dist_MM")}
    for i in range(n):
        (x, y), (xm, ym) = plain[i], twin[n + i]
        assert torch.equal(twin[i][0], x) and torch.equal(xm, x.flip(2))
        assert float(y[col["angle"]] + ym[col["angle"]]) == pytest.approx(1.0, abs=1e-6)
        act = active_mask(plain.physical[i])
        if act[col["toMarking_ML"]] and act[col["toMarking_MR"]]:
            assert float(y[col["toMarking_MR"]] + ym[col["toMarking_ML"]]) == pytest.approx(1.0, abs=1e-6)
        assert float(ym[col["dist_LL"]]) == float(y[col["dist_RR"]]) and float(ym[col["dist_MM"]]) == float(y[col["dist_MM"]])
    reflex, reflex_m = DrivingSamples(collected, "reflex", "train"), DrivingSamples(collected, "reflex", "train", mirror=True)
    for i in range(n):
        assert float(reflex[i][1][0] + reflex_m[n + i][1][0]) == pytest.approx(1.0, abs=1e-6)


def test_samples_read_each_frame_as_stored_also_in_forked_workers(collected, tmp_path):
    """Items are read by one ``pread`` a frame (not through the memmap): each equals the frame
    that ``np.load`` gives for its row (flipped for the mirrored half), in this process and in
    forked DataLoader workers; a file cut after the set was opened is one clear error."""
    from torch.utils.data import DataLoader

    from kitti_affordance.core.errors import BadInput

    whole = np.load(collected / "images.npy")  # the plain reader, no memmap
    twin = DrivingSamples(collected, "affordance", "val", mirror=True)
    n = len(twin.rows)
    expected = np.concatenate([whole[twin.rows], whole[twin.rows][:, :, ::-1]])
    got = np.stack([twin[i][0].permute(1, 2, 0).numpy() for i in range(2 * n)])
    np.testing.assert_array_equal(got, expected)
    loader = DataLoader(twin, batch_size=4, num_workers=2, multiprocessing_context="fork")
    batches = torch.cat([x for x, _ in loader]).permute(0, 2, 3, 1).numpy()
    np.testing.assert_array_equal(batches, expected)

    cut = tmp_path / "cut"
    cut.mkdir()
    for name in ("images.npy", "labels.parquet"):
        (cut / name).write_bytes((collected / name).read_bytes())
    ds = DrivingSamples(cut, "affordance", "test")
    with open(cut / "images.npy", "r+b") as f:
        f.truncate(128 + 210 * 280 * 3 * 21)  # the header, then 21 of the 24 frames
    assert ds.rows.max() >= 21
    with pytest.raises(BadInput, match=r"images\.npy.*cut short"):
        ds[int(np.flatnonzero(ds.rows >= 21)[0])]


def test_train_affordance_then_drive_convnet(collected, tmp_path):
    from kitti_affordance.cli.drive import main as drive_main
    from kitti_affordance.cli.train import main as train_main

    ds = DrivingSamples(collected, "affordance", "train")
    x, y = ds[0]
    assert tuple(x.shape) == (3, 210, 280) and tuple(y.shape) == (13,)
    assert float(y.min()) >= 0.1 and float(y.max()) <= 0.9
    cfg = tmp_path / "aff.yaml"
    cfg.write_text(yaml.safe_dump({"kind": "affordance", "model": "small", "width": 0.25, "input_scale": 0.5, "iterations": 3,
                                   "batch_size": 4, "val_every": 3, "log_every": 1, "device": "cpu"}))
    work = tmp_path / "work"
    assert train_main([str(cfg), "--data", str(collected), "--work-dir", str(work)]) == 0
    # best.pt is selected on the val road (10 samples), never on test
    report = json.loads((work / "report.json").read_text())
    assert (report["train_samples"], report["val_samples"]) == (10, 10)
    bad = tmp_path / "bad.yaml"
    bad.write_text(cfg.read_text() + "val_split: test\n")
    assert train_main([str(bad), "--data", str(collected), "--work-dir", str(tmp_path / "w2")]) == 2
    assert (work / "best.pt").exists() and (work / "last.pt").exists()
    out = tmp_path / "d" / "drive.json"
    assert drive_main(["--perception", "convnet", "--checkpoint", str(work / "best.pt"), "--km", "0.03",
                       "--seed", "1", "--out", str(out), "--no-progress"]) == 0
    res = json.loads(out.read_text())
    assert res["perception"] == "convnet" and res["steps"] > 0
    # a reflex drive refuses an affordance checkpoint with one line, exit 2
    assert drive_main(["--perception", "reflex", "--checkpoint", str(work / "best.pt"), "--km", "0.03",
                       "--out", str(out), "--no-progress"]) == 2


def test_fine_tune_with_the_absolute_loss_starts_from_the_given_weights(collected, tmp_path, capsys):
    from kitti_affordance.cli.train import main as train_main
    from kitti_affordance.training.checkpoints import load_checkpoint

    base = {"kind": "affordance", "model": "small", "width": 0.25, "input_scale": 0.5, "batch_size": 4,
            "val_every": 1, "log_every": 1, "device": "cpu"}
    (tmp_path / "a.yaml").write_text(yaml.safe_dump({**base, "iterations": 2}))
    assert train_main([str(tmp_path / "a.yaml"), "--data", str(collected), "--work-dir", str(tmp_path / "a")]) == 0
    start = load_checkpoint(tmp_path / "a" / "last.pt")["model"]
    # lr 0: the fine-tune changes nothing, so its weights are the ones it started from (a path
    # relative to the config's folder), and its first logged loss is the absolute loss
    (tmp_path / "cfg").mkdir()
    (tmp_path / "cfg" / "b.yaml").write_text(yaml.safe_dump({**base, "iterations": 1, "lr": 1e-12, "dropout": 0.0,
                                                             "loss": "l1", "init_from": "../a/last.pt"}))
    assert train_main([str(tmp_path / "cfg" / "b.yaml"), "--data", str(collected), "--work-dir", str(tmp_path / "b")]) == 0
    tuned = load_checkpoint(tmp_path / "b" / "last.pt")
    assert tuned["iteration"] == 1
    weights = [k for k in start if "running_" not in k and "num_batches" not in k]  # BatchNorm's statistics move
    assert len(weights) > 10
    for k in weights:
        assert torch.allclose(start[k].float(), tuned["model"][k].float(), atol=1e-6), k
    # a width that does not fit the weights, or a reflex checkpoint, is one line naming the config
    (tmp_path / "cfg" / "c.yaml").write_text(yaml.safe_dump({**base, "iterations": 1, "width": 0.5,
                                                             "init_from": "../a/last.pt"}))
    assert train_main([str(tmp_path / "cfg" / "c.yaml"), "--data", str(collected), "--work-dir", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert "c.yaml" in err[-1] and "init_from" in err[-1]


def test_l1_loss_by_hand():
    from kitti_affordance.training.loop import euclidean_loss, l1_loss

    pred = torch.tensor([[0.1, 0.5], [0.9, 0.2]])
    target = torch.tensor([[0.3, 0.5], [0.4, 0.6]])
    # |−0.2| + 0 = 0.2 and 0.5 + 0.4 = 0.9: mean 0.55; Euclidean: (0.04 + 0.41) / 2 / 2 = 0.1125
    assert float(l1_loss(pred, target)) == pytest.approx(0.55)
    assert float(euclidean_loss(pred, target)) == pytest.approx(0.1125)


def test_offset_view_labels_the_turned_and_shifted_pose():
    from kitti_affordance.core.indicators import INDEX
    from kitti_affordance.driving.collect import _offset_view
    from kitti_affordance.driving.controller import Controller
    from kitti_affordance.sim.camera import preset
    from kitti_affordance.sim.render import Renderer
    from kitti_affordance.sim.road import Road, Section
    from kitti_affordance.sim.traffic import Traffic, TrafficParams
    from kitti_affordance.sim.vehicle import HostCar, HostState
    from kitti_affordance.sim.world import World

    road = Road(3, 3.6, (Section(3000.0, 0.0),))  # markings at d = 0, 3.6, 7.2, 10.8 m
    host = HostCar(HostState(s=50.0, d=5.4, theta=0.0, v=20.0))  # centre of the middle lane
    world = World(road, Traffic.populate(road, 50.0, 5.4, TrafficParams(density=0.0), np.random.default_rng(0)), host)
    renderer = Renderer(preset("torcs"))
    rng = np.random.default_rng(4)
    plain = renderer.render(world.scene())  # no jitter, no noise: images compare exactly
    cfg = CollectConfig(view_angle=0.3, view_shift=1.2)
    lim = 3.0 * 2.7 / 20.0 ** 2  # the controller's lateral-acceleration clip at 20 m/s
    seen_in_lane = seen_on_marking = 0
    for _ in range(12):
        img, ind, steer, dth, dd = _offset_view(world, Controller(), renderer, None, rng, cfg)
        assert abs(dth) <= 0.3 and abs(dd) <= 1.2
        assert ind[INDEX["angle"]] == pytest.approx(-dth, abs=1e-9)  # angle = road − host heading
        d = 5.4 + dd
        if min(d - 3.6, 7.2 - d) >= 0.6:  # in lane: markings at host-right offsets d − d_marking
            seen_in_lane += 1
            assert ind[INDEX["toMarking_ML"]] == pytest.approx(d - 7.2, abs=1e-6)
            assert ind[INDEX["toMarking_MR"]] == pytest.approx(d - 3.6, abs=1e-6)
            # steerCmd = angle − dist_center/road_width (saturated at 0.08), clipped at lim
            want = np.clip(-dth - np.clip(dd / 3.6, -0.08, 0.08), -lim, lim)
            assert steer == pytest.approx(want, abs=1e-9)
        if min(abs(d - 3.6), abs(d - 7.2)) <= 1.2:  # on a marking: the nearest one
            seen_on_marking += 1
            near = 3.6 if abs(d - 3.6) < abs(d - 7.2) else 7.2
            assert ind[INDEX["toMarking_M"]] == pytest.approx(d - near, abs=1e-6)
        assert world.host.state.d == 5.4 and world.host.state.theta == 0.0  # the drive is untouched
        # the image is the render of the stated pose, and not the host's own view
        world.host.state.theta, world.host.state.d = dth, 5.4 + dd
        np.testing.assert_array_equal(img, renderer.render(world.scene()))
        world.host.state.theta, world.host.state.d = 0.0, 5.4
        assert not np.array_equal(img, plain)
    assert seen_in_lane and seen_on_marking


# every recorded frame's distances fed to the controller read 60 m: it rams the cars ahead, so
# episodes end early by collision and the parallel run's speculative caps must be corrected
RAMMING = CollectConfig(episode_steps=200, record_every=10, split_cycle=("train", "test"), density_max=40.0, close_prob=1.0,
                        close_factor=100.0, close_s=(100.0, 100.0))


def test_workers_do_not_change_the_output(tmp_path):
    reports = [collect_driving(tmp_path / f"w{w}", 50, seed=0, config=RAMMING, progress=False, workers=w)
               for w in (1, 2)]
    assert reports[0]["did"]["episodes_ended_by_collision"] >= 1  # the early-end path ran
    for key in ("episodes", "episodes_ended_by_collision", "train_frames", "test_frames", "roads"):
        assert reports[0]["did"][key] == reports[1]["did"][key]
    assert (tmp_path / "w1" / "images.npy").read_bytes() == (tmp_path / "w2" / "images.npy").read_bytes()
    one, two = (read_driving_set(tmp_path / f"w{w}")[1] for w in (1, 2))
    assert one.equals(two) and len(one) == 50
    # the workers' frames came through spool files: none is left behind
    assert sorted(p.name for p in (tmp_path / "w2").iterdir()) == ["images.npy", "labels.parquet", "report.json"]


def test_spool_files_of_stopped_workers_are_removed(tmp_path):
    import os
    import subprocess

    from kitti_affordance.driving import collect as C

    # a worker killed mid-write leaves .images_spool.<its pid>.….tmp; the run's end removes it
    dead = subprocess.Popen(["true"])
    dead.wait()
    stale = tmp_path / f".{C.SPOOL_NAME}.{dead.pid}.abc123.tmp"
    stale.write_bytes(b"partial")
    mine = tmp_path / f".{C.SPOOL_NAME}.{os.getpid()}.def456.tmp"  # a live writer's: kept
    mine.write_bytes(b"")
    list(C._episodes_in_order(5, 0, CollectConfig(episode_steps=30, record_every=3), 2, tmp_path))
    assert not stale.exists() and mine.exists()


def test_an_episode_cut_at_a_cap_is_a_prefix_of_the_whole_one():
    from kitti_affordance.driving.collect import _record_episode

    cfg = CollectConfig(episode_steps=60, record_every=6)
    short, whole = _record_episode(5, 1, 3, cfg), _record_episode(5, 1, 100, cfg)
    assert len(short.rows) == 3 and len(whole.rows) == 10
    assert np.array_equal(short.images, whole.images[:3]) and short.rows == whole.rows[:3]


def test_frames_copy_without_copy_file_range(tmp_path, monkeypatch):
    import errno
    import os

    from kitti_affordance.driving import collect as C

    def refuse(*args):
        raise OSError(errno.EXDEV, "cross-device")

    monkeypatch.setattr(os, "copy_file_range", refuse)  # a file system that cannot: the buffer path
    src, dst = tmp_path / "a", tmp_path / "b"
    payload = bytes(range(256)) * 1000
    src.write_bytes(payload)
    with open(src, "rb", buffering=0) as s, open(dst, "wb", buffering=0) as d:
        assert C._copy_some(s.fileno(), d.fileno(), 100_000) == 100_000
        assert C._copy_some(s.fileno(), d.fileno(), 500_000) == 156_000
        assert C._copy_some(s.fileno(), d.fileno(), 10) == 0
    assert dst.read_bytes() == payload


def test_val_roads_can_hold_out_an_appearance_of_their_own(tmp_path):
    """``val_held_out``: val roads take texture ids ≡ 6 (mod 8) and two colours of their own, which
    no train road uses; test roads keep ≡ 7 and the last four colours. Off (the default), val
    roads share the train roads' textures: a drawn id ≡ 6 stays, ≡ 7 steps down to 6."""
    from kitti_affordance.driving.collect import _colours_for, _episode_world, _texture_for
    from kitti_affordance.sim.scene import PALETTE

    shared, held = CollectConfig(), CollectConfig(val_held_out=True)
    assert [_texture_for("val", t, shared) for t in (14, 15, 9)] == [14, 14, 9]
    assert [_texture_for("train", t, shared) for t in (14, 15, 9)] == [14, 14, 9]
    assert [_texture_for("val", t, held) for t in (14, 15, 9)] == [14, 14, 14]
    assert [_texture_for("train", t, held) for t in (14, 15, 9)] == [13, 13, 9]
    assert [_texture_for("test", t, held) for t in (14, 15, 9)] == [15, 15, 15]
    # 24 palette colours: test all, val the first 20, train (held out) the first 18
    assert [len(_colours_for(s, held)) for s in ("train", "val", "test")] == [18, 20, 24]
    assert [len(_colours_for(s, shared)) for s in ("train", "val", "test")] == [20, 20, 24]
    dense = CollectConfig(val_held_out=True, density_max=40.0)
    colours = np.concatenate([_episode_world(np.random.default_rng(k), 0, "train", dense, 3000.0).traffic.color
                              for k in range(16)])
    assert len(colours) > 40 and {tuple(c) for c in colours} <= {tuple(c) for c in PALETTE[:18]}
    cfg = CollectConfig(episode_steps=12, record_every=4, split_cycle=("train", "val", "test"), view_prob=0.0,
                        val_held_out=True)
    collect_driving(tmp_path / "h", 27, seed=2, config=cfg, progress=False)
    labels = read_driving_set(tmp_path / "h")[1]
    tex = labels.groupby("split")["texture_id"].apply(lambda s: set(s % 8))
    assert tex["val"] == {6} and tex["test"] == {7} and not tex["train"] & {6, 7}


def test_val_held_out_needs_room_for_it(tmp_path):
    from kitti_affordance.core.errors import BadInput

    with pytest.raises(BadInput, match="val_held_out"):
        collect_driving(tmp_path / "x", 3, seed=0, config=CollectConfig(val_held_out=True, val_colours=20),
                        progress=False)
    assert not (tmp_path / "x").exists()
