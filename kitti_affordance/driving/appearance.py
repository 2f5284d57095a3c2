"""Appearance augmentation of training frames (``colour_jitter`` / ``channel_shuffle`` in the
affordance config; an option beyond the paper).

The test roads of a ``collect_driving`` set hold out asphalt textures, a body shape and four paint
colours (docs/driving.md), so a net that learned the training roads' colours and contrasts meets
new ones there. Per frame of a batch this draws, in order:

1. with probability ``shuffle``, a random permutation ``P`` of the RGB channels (else ``P = I``):
   a grey road and white markings stay as they are, a red car may turn blue;
2. a brightness ``b``, a contrast ``c`` and a saturation ``s``, each uniform in ``[1 − a, 1 + a]``,
   applied as torchvision's ``adjust_brightness`` / ``adjust_contrast`` / ``adjust_saturation`` do,
   one after the other.

All four steps are affine in RGB, so they fold into one 3×3 matrix and one offset per frame::

    x' = b·P·x                                     brightness (after the permutation)
    x'' = c·x' + (1 − c)·m·1                       contrast, m = mean grey of x' = b·w·(P·x̄)
    y = s·x'' + (1 − s)·(w·x'')·1 = S·x''          saturation, S = s·I + (1 − s)·1·wᵀ
    ⇒ y = (b·c)·S·P·x + (1 − c)·m·1                (S·1 = 1 as w sums to 1)

with ``w = (0.2989, 0.587, 0.114)`` (ITU-R 601 luma, torchvision's grey) and ``x̄`` the frame's mean
colour. One clamp to [0, 255] ends it (torchvision clamps after each step; the two agree wherever
no step leaves the range). Labels are unchanged: the augmentation moves no pixel.
"""

from __future__ import annotations

import torch

GREY_WEIGHTS = torch.tensor([0.2989, 0.587, 0.114])
"""RGB weights of grey (torchvision's ``rgb_to_grayscale``)."""


def draw_colour(batch: int, strength: float, shuffle: float,
                generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """Per frame: ``(perm B×3 int64, factors B×3)``: the channel order (the identity with
    probability ``1 − shuffle``, else uniform over the 6 orders) and ``(b, c, s)``, each uniform
    in ``[1 − strength, 1 + strength]``."""
    factors = (1.0 + strength * (2.0 * torch.rand(3, batch, generator=generator) - 1.0)).T
    perm = torch.rand(batch, 3, generator=generator).argsort(dim=1)
    keep = torch.rand(batch, generator=generator) >= shuffle
    perm[keep] = torch.arange(3)
    return perm, factors


def apply_colour(images: torch.Tensor, perm: torch.Tensor, factors: torch.Tensor) -> torch.Tensor:
    """``images`` B×3×H×W uint8 RGB, ``perm`` B×3 (output channel i is input channel ``perm[i]``),
    ``factors`` B×3 ``(b, c, s)`` → B×3×H×W uint8: the module docstring's ``y = b·c·S·P·x + (1 − c)·m·1``."""
    B = images.shape[0]
    b, c, s = factors.float().unbind(dim=1)
    P = torch.eye(3)[perm]  # row i picks channel perm[i]
    S = s[:, None, None] * torch.eye(3) + (1.0 - s)[:, None, None] * GREY_WEIGHTS.expand(3, 3)
    A = S @ P
    x = images.reshape(B, 3, -1).float()
    mean_grey = (A @ x.mean(dim=2, keepdim=True))[:, :, 0] @ GREY_WEIGHTS  # w·S·P·x̄ = w·P·x̄ (w·S = w)
    offset = ((1.0 - c) * b * mean_grey)[:, None, None].expand(B, 3, 1)
    y = torch.baddbmm(offset, (b * c)[:, None, None] * A, x)
    return y.clamp_(0.0, 255.0).round_().to(torch.uint8).reshape(images.shape)


def jitter_appearance(images: torch.Tensor, strength: float, shuffle: float,
                      generator: torch.Generator) -> torch.Tensor:
    """``images`` B×3×H×W uint8 (RGB) → the same shape and dtype with each frame's colours
    permuted (probability ``shuffle``) and its brightness, contrast and saturation scaled by
    factors uniform in ``[1 − strength, 1 + strength]`` (module docstring), drawn from ``generator``."""
    perm, factors = draw_colour(images.shape[0], strength, shuffle, generator)
    return apply_colour(images, perm, factors)
