"""The affordance net's input resize and its checkpoint round trip."""

import numpy as np
import torch

from kitti_affordance.driving.nets import AffordanceSpec, build_affordance_net, load_affordance_checkpoint, spec_dict
from kitti_affordance.training.checkpoints import CHECKPOINT_FORMAT, save_checkpoint


def _halve(a: np.ndarray, axis: int) -> np.ndarray:
    """Antialiased bilinear halving along ``axis``: the triangle filter scaled by 2 gives each
    output pixel the inputs 2i−1, 2i, 2i+1, 2i+2 with weights 1, 3, 3, 1 (renormalised where
    the image ends)."""
    a = np.moveaxis(a, axis, 0).astype(np.float64)
    n = a.shape[0] // 2
    pad = np.concatenate([np.zeros_like(a[:1]), a, np.zeros_like(a[:1])])
    ones = np.concatenate([[0.0], np.ones(a.shape[0]), [0.0]])
    w = np.array([1.0, 3.0, 3.0, 1.0])
    idx = 2 * np.arange(n)[:, None] + np.arange(4)  # padded indices of 2i−1 … 2i+2
    num = (pad[idx] * w[None, :, None, None]).sum(1)
    den = (ones[idx] * w).sum(1)
    return np.moveaxis(num / den[:, None, None], 0, axis)


def test_input_scale_half_is_antialiased_bilinear():
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (210, 280, 3), dtype=np.uint8)
    net = build_affordance_net(AffordanceSpec(model="small", width=0.25, input_scale=0.5))
    norm = net.features[0]
    got = norm(torch.from_numpy(img).permute(2, 0, 1)[None])[0].permute(1, 2, 0).numpy()
    want = _halve(_halve(img, 0), 1) / 127.5 - 1.0
    assert got.shape == (105, 140, 3)
    np.testing.assert_allclose(got, want, atol=1e-4)


def test_checkpoint_keeps_input_scale(tmp_path):
    spec = AffordanceSpec(task="affordance", model="small", width=0.25, input_scale=0.5)
    net = build_affordance_net(spec)
    ckpt = tmp_path / "a.pt"
    save_checkpoint(ckpt, {"format": CHECKPOINT_FORMAT, "model": net.state_dict(), "model_spec": spec_dict(spec)})
    pred, task = load_affordance_checkpoint(ckpt)
    assert task == "affordance" and pred.spec.input_scale == 0.5
    img = np.random.default_rng(1).integers(0, 256, (2, 210, 280, 3), dtype=np.uint8)
    out = pred.predict(img)
    with torch.no_grad():  # the saved net's own outputs, denormalised by hand (dist_*: [0.1, 0.9] ↔ [0, 75] m)
        raw = net.eval()(torch.from_numpy(img).permute(0, 3, 1, 2)).numpy()
    assert out.shape == (2, 13)
    np.testing.assert_allclose(out[:, 5], (raw[:, 5] - 0.1) / 0.8 * 75.0, rtol=1e-5, atol=1e-4)


class _LeftOrRight(torch.nn.Module):
    """A stand-in net: output row ``a`` for a frame whose left half is the brighter, ``b`` otherwise."""

    def __init__(self, a: np.ndarray, b: np.ndarray) -> None:
        super().__init__()
        self.a, self.b = torch.tensor(a, dtype=torch.float32), torch.tensor(b, dtype=torch.float32)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        left = x[..., :140].float().mean(dim=(1, 2, 3)) > x[..., 140:].float().mean(dim=(1, 2, 3))
        return torch.where(left[:, None], self.a, self.b)


def test_mirror_tta_averages_the_frame_and_its_flip_by_hand():
    """A frame bright on the left reads row A, its flip row B. With ``mirror_tta`` toMarking_LL is
    the mean of A's −5.0 m and B's toMarking_RR +5.4 m mirrored (−5.4): −5.2 m, active because the
    logits average to (2 + (−1))/2 > 0; toMarking_ML is off: (1 + (−3))/2 < 0 (its sentinel −5 m)."""
    from kitti_affordance.core.indicators import INDEX, normalise
    from kitti_affordance.driving.gates import ACT_NAMES, GATED_OUT_DIM
    from kitti_affordance.driving.nets import AffordancePredictor

    phys_a, phys_b = np.zeros(13), np.zeros(13)
    phys_a[INDEX["toMarking_LL"]], phys_b[INDEX["toMarking_RR"]] = -5.0, 5.4
    phys_a[INDEX["toMarking_ML"]], phys_b[INDEX["toMarking_MR"]] = -1.0, 2.0
    a, b = np.zeros(GATED_OUT_DIM), np.zeros(GATED_OUT_DIM)
    a[:13], b[:13] = normalise(phys_a), normalise(phys_b)
    for row, name, logit in ((a, "toMarking_LL", 2.0), (b, "toMarking_RR", -1.0),
                             (a, "toMarking_ML", 1.0), (b, "toMarking_MR", -3.0)):
        row[13 + ACT_NAMES.index(name)] = logit
    spec = AffordanceSpec(task="affordance", model="small", gated=True)
    frame = np.zeros((1, 210, 280, 3), np.uint8)
    frame[:, :, :140] = 200
    plain = AffordancePredictor(_LeftOrRight(a, b), spec).predict(frame)[0]
    tta = AffordancePredictor(_LeftOrRight(a, b), spec, mirror_tta=True).predict(frame)[0]
    assert abs(plain[INDEX["toMarking_LL"]] + 5.0) < 1e-5 and abs(plain[INDEX["toMarking_ML"]] + 1.0) < 1e-5
    assert abs(tta[INDEX["toMarking_LL"]] + 5.2) < 1e-5
    assert tta[INDEX["toMarking_ML"]] == -5.0


def test_mirror_tta_of_the_reflex_net_negates_the_flipped_steering():
    """Reflex: the frame reads +0.1 rad, its flip −0.04 rad (a stand-in net); with ``mirror_tta``
    the steering is the mean of +0.1 and +0.04 (the flip's negated): +0.07 rad."""
    from kitti_affordance.driving.nets import AffordancePredictor, steer_to_unit

    spec = AffordanceSpec(task="reflex", model="small")
    net = _LeftOrRight(steer_to_unit(np.array([0.1])), steer_to_unit(np.array([-0.04])))
    frame = np.zeros((1, 210, 280, 3), np.uint8)
    frame[:, :, :140] = 200
    assert abs(AffordancePredictor(net, spec).predict(frame)[0, 0] - 0.1) < 1e-6
    assert abs(AffordancePredictor(net, spec, mirror_tta=True).predict(frame)[0, 0] - 0.07) < 1e-6


def test_a_net_shipped_read_with_mirror_tta_is_read_so_unless_a_reader_says_otherwise(tmp_path):
    """``zoo add --mirror-tta`` writes ``mirror_tta: true`` into the shipped spec (and card); loading
    it then reads each frame flipped too, as an explicit ``mirror_tta=True`` predictor does, while
    ``mirror_tta=False`` reads it plain and a checkpoint without the key (every earlier one) stays plain."""
    import json

    import yaml

    from kitti_affordance.cli.zoo import main as zoo_main
    from kitti_affordance.driving.nets import AffordancePredictor
    from kitti_affordance.training.checkpoints import load_checkpoint

    spec = AffordanceSpec(task="affordance", model="small", width=0.25, input_scale=0.25, gated=True)
    torch.manual_seed(3)
    net = build_affordance_net(spec).eval()
    run = tmp_path / "W"
    run.mkdir()
    plain_spec = {k: v for k, v in spec_dict(spec).items() if k != "mirror_tta"}  # as written before the key
    save_checkpoint(run / "best.pt", {"format": CHECKPOINT_FORMAT, "kind": "affordance", "iteration": 5,
                                      "model": net.state_dict(), "model_spec": plain_spec, "best_val": 0.7})
    (run / "report.json").write_text(json.dumps({"iterations_to": 5, "seconds": 60.0}))
    card = tmp_path / "card.yaml"
    card.write_text(yaml.safe_dump({"data": {"command": "tiny"}, "training": {"command": "train"},
                                    "metrics": {"split": "val", "command": "evaluate", "values": {"ratio": 1.0}}}))
    assert zoo_main(["add", "t", "--from", str(run), "--card", str(card), "--zoo-dir", str(tmp_path / "zoo"),
                     "--mirror-tta"]) == 0
    shipped = tmp_path / "zoo" / "t.pt"
    assert load_checkpoint(shipped)["model_spec"]["mirror_tta"] is True
    assert yaml.safe_load((tmp_path / "zoo" / "t.yaml").read_text())["mirror_tta"] is True
    frames = np.random.default_rng(5).integers(0, 256, (3, 210, 280, 3), dtype=np.uint8)
    as_shipped, _ = load_affordance_checkpoint(shipped)
    told_plain, _ = load_affordance_checkpoint(shipped, mirror_tta=False)
    old, _ = load_affordance_checkpoint(run / "best.pt")
    tta = AffordancePredictor(net, spec, mirror_tta=True).predict(frames)
    plain = AffordancePredictor(net, spec).predict(frames)
    assert (as_shipped.mirror_tta, told_plain.mirror_tta, old.mirror_tta) == (True, False, False)
    np.testing.assert_allclose(as_shipped.predict(frames), tta, atol=1e-9)
    np.testing.assert_allclose(told_plain.predict(frames), plain, atol=1e-9)
    np.testing.assert_allclose(old.predict(frames), plain, atol=1e-9)
    assert np.abs(tta - plain).max() > 1e-3  # the two readings differ, so the asserts above discriminate


def test_the_drive_configs_and_evaluate_leave_the_reading_to_the_net_unless_told():
    from kitti_affordance.cli.evaluate import build_parser
    from kitti_affordance.core.config import load_config
    from kitti_affordance.core.resources import configs_dir
    from kitti_affordance.driving.drive import DriveConfig

    assert load_config(configs_dir() / "drive.yaml", DriveConfig).mirror_tta is None
    assert load_config(configs_dir() / "drive_mirror_tta.yaml", DriveConfig).mirror_tta is True
    base = ["--affordance", "x.pt", "--data", "d"]
    assert [build_parser().parse_args(base + extra).mirror_tta for extra in ([], ["--mirror-tta"], ["--no-mirror-tta"])] \
        == [None, True, False]
