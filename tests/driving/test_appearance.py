"""Appearance augmentation (driving/appearance.py): torchvision's colour operations folded into one
matrix per frame, its draws, and its place in training (resume stays exact, labels untouched)."""

from __future__ import annotations

import numpy as np
import torch
from torchvision.transforms.v2 import functional as F

from kitti_affordance.driving.appearance import apply_colour, draw_colour, jitter_appearance


def _mid_range_frames(n: int, seed: int = 0) -> torch.Tensor:
    """Frames whose values stay inside [0, 255] through factors ≤ 1.3 (no step clips)."""
    return torch.from_numpy(np.random.default_rng(seed).integers(70, 170, (n, 3, 12, 16), dtype=np.uint8))


def test_one_matrix_equals_torchvisions_steps_in_order():
    """Permute, then brightness, contrast, saturation one after the other with torchvision's own
    functions (in float, ×255 and rounded at the end): equal to the folded matrix to within one
    grey level, frame by frame, for hand-picked factors and orders."""
    x = _mid_range_frames(3)
    perm = torch.tensor([[2, 0, 1], [0, 1, 2], [1, 2, 0]])
    factors = torch.tensor([[1.2, 0.8, 1.25], [0.75, 1.3, 0.7], [1.0, 1.0, 1.0]])
    y = apply_colour(x, perm, factors)
    for i in range(3):
        z = x[i][perm[i]].float() / 255.0
        z = F.adjust_brightness(z, float(factors[i, 0]))
        z = F.adjust_contrast(z, float(factors[i, 1]))
        z = F.adjust_saturation(z, float(factors[i, 2]))
        assert (z * 255.0 - y[i].float()).abs().max() <= 0.51
    assert torch.equal(y[2], x[2][[1, 2, 0]])  # factors of 1: the permutation alone


def test_a_grey_road_and_white_markings_keep_their_colour_under_any_order():
    """Channel orders move car paint, not greys: a grey and a white pixel are the same after each
    of the 6 orders, and a red one becomes the colour its order names."""
    px = torch.tensor([[100, 100, 100], [228, 228, 228], [200, 30, 30]], dtype=torch.uint8)
    img = px.T.reshape(1, 3, 1, 3).expand(6, 3, 1, 3).contiguous()
    orders = torch.tensor([[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]])
    y = apply_colour(img, orders, torch.ones(6, 3))
    assert (y[:, :, 0, 0] == 100).all() and (y[:, :, 0, 1] == 228).all()
    red = y[:, :, 0, 2]
    assert red[4].tolist() == [30, 200, 30] and red[3].tolist() == [30, 30, 200]  # (2, 0, 1): G gets R; (1, 2, 0): B gets R


def test_draws_stay_in_range_and_shuffle_the_share_asked():
    """Factors in [1 − a, 1 + a]; with ``shuffle`` p the identity order comes with probability
    (1 − p) + p/6 (each of the 6 orders equally likely when shuffled): 0.5833 for p = 0.5, 1/6 for 1."""
    g = torch.Generator().manual_seed(0)
    perm, factors = draw_colour(6000, 0.3, 0.5, g)
    assert factors.min() >= 0.7 and factors.max() <= 1.3 and abs(float(factors.mean()) - 1.0) < 0.01
    identity = (perm == torch.arange(3)).all(dim=1).float().mean()
    assert abs(float(identity) - 0.5833) < 0.02
    perm1, _ = draw_colour(6000, 0.0, 1.0, g)
    assert abs(float((perm1 == torch.arange(3)).all(dim=1).float().mean()) - 1 / 6) < 0.02
    assert sorted(set(map(tuple, perm1.tolist()))) == sorted({(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)})
    none, _ = draw_colour(50, 0.0, 0.0, g)
    x = _mid_range_frames(50)
    assert (none == torch.arange(3)).all() and torch.equal(jitter_appearance(x, 0.0, 0.0, g), x)


def test_augmented_training_resumes_exactly_and_reaches_the_net(train_small):
    """A run with the augmentation stopped at 2 iterations and resumed to 4 ends with the very
    weights of one run straight to 4 (constant lr: the two configs differ only in their end; the
    draws depend on seed and iteration only); a run without
    it ends elsewhere (the augmented frames are what the net sees)."""
    train_small("z", "z", iterations=1)  # the common start: built nets draw from the process's RNG
    aug = {"colour_jitter": 0.3, "channel_shuffle": 0.5, "init_from": "z/last.pt"}
    straight = train_small("a", "a", iterations=4, **aug)
    train_small("b", "b", iterations=2, **aug)
    resumed = train_small("b_more", "b", resume=True, iterations=4, **aug)
    plain = train_small("c", "c", iterations=4, init_from="z/last.pt")
    assert all(torch.equal(straight[k], resumed[k]) for k in straight)
    assert any(not torch.equal(straight[k], plain[k]) for k in straight if straight[k].is_floating_point())
