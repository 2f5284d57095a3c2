"""A trained small affordance net made wider with its function kept (Net2WiderNet, Chen, Goodfellow
& Shlens, ICLR 2016; beyond the DeepDriving paper): more capacity without starting again.

Each of the five conv–BN–ReLU layers of :class:`~kitti_affordance.driving.nets.SmallAffordanceNet`
grows from ``c`` to ``c' ≥ c`` channels by a map ``g: {0..c'−1} → {0..c−1}`` (``g(j) = j`` for
``j < c``, then the narrow channels in turn, so width 0.5 → 1.0 copies each channel once)::

    conv l, output side:   W'_l[j, :, :, :] = W_l[g(j), :, :, :]        BN'_l[j] = BN_l[g(j)]
    next layer, input side: W'_{l+1}[:, j] = W_{l+1}[:, g(j)] / n(g(j)) + ε_j,   Σ_{j: g(j)=i} ε_j = 0

``n(i)`` is the number of copies of channel ``i``. Copies carry equal activations, so the next layer
sums ``Σ_j (W/n + ε_j) a = W a``: the wide net computes the narrow net's outputs (to float rounding),
in training mode too (a copy's batch statistics equal its source's). The zero-sum noise ``ε``
(``noise`` × the std of the layer's weights) gives copies different outgoing weights, hence
different gradients, so they part during training. The FC layer after the last conv takes the
flattened (C, H, W) map, so its input columns are spread channel by channel the same way; the FC,
output and gate layers keep their sizes.
"""

from __future__ import annotations

import torch
from torch import nn

from kitti_affordance.training.checkpoints import mismatched_tensors

Tensor = torch.Tensor


def channel_map(narrow: int, wide: int) -> Tensor:
    """``g`` (shape (wide,), int64): wide channel j → narrow channel, j itself first, then 0, 1, … again."""
    if wide < narrow:
        raise ValueError(f"cannot widen {narrow} channels to {wide}")
    return torch.arange(wide) % narrow


def _spread_inputs(w: Tensor, g: Tensor, noise: float, generator: torch.Generator) -> Tensor:
    """``w`` (out, c, …) → (out, len(g), …): input column i shared by its n(i) copies (÷ n) plus zero-sum noise."""
    counts = torch.bincount(g, minlength=w.shape[1]).to(w.dtype)
    shape = (1, -1) + (1,) * (w.dim() - 2)
    wide = w.index_select(1, g) / counts[g].view(shape)
    eps = torch.randn(wide.shape, generator=generator, dtype=w.dtype) * (noise * float(w.std()))
    group_mean = torch.zeros_like(w).index_add_(1, g, eps) / counts.view(shape)
    return wide + eps - group_mean.index_select(1, g)  # a channel with one copy gets ε = 0


def _conv_bn_names(net: nn.Module) -> list[tuple[str, str]]:
    """``(conv, bn)`` state-dict prefixes of ``net.features``' layers, in order."""
    mods = list(net.features.named_children())
    return [(f"features.{a}", f"features.{b}") for (a, m), (b, n) in zip(mods, mods[1:])
            if isinstance(m, nn.Conv2d) and isinstance(n, nn.BatchNorm2d)]


def widen_state(state: dict[str, Tensor], wide_net: nn.Module, noise: float = 0.1,
                seed: int = 0) -> dict[str, Tensor]:
    """The state dict of ``wide_net`` (a wider ``SmallAffordanceNet``, otherwise alike) that computes
    what the narrow net of ``state`` computes.

    Args:
        state: a narrower ``SmallAffordanceNet``'s state dict (same out_dim, input_scale, gates).
        wide_net: the net to fill; only its shapes are read.
        noise: std of the zero-sum split of the copies' outgoing weights, × each layer's weight std.
        seed: seeds that noise.

    Returns:
        ``wide_net``'s state dict (every key of ``wide_net.state_dict()``).
    """
    target = wide_net.state_dict()
    out = {k: v.clone() for k, v in state.items()}
    generator = torch.Generator().manual_seed(seed)
    g_prev: Tensor | None = None
    for conv, bn in _conv_bn_names(wide_net):
        w = state[f"{conv}.weight"]
        if g_prev is not None:
            w = _spread_inputs(w, g_prev, noise, generator)
        g = channel_map(w.shape[0], target[f"{conv}.weight"].shape[0])
        out[f"{conv}.weight"] = w.index_select(0, g)
        for name in ("weight", "bias", "running_mean", "running_var"):
            out[f"{bn}.{name}"] = state[f"{bn}.{name}"].index_select(0, g)
        g_prev = g
    out["head.1.weight"] = _spread_fc(state["head.1.weight"], g_prev, noise, generator)
    _check_shapes(out, target)
    return out


def _spread_fc(w: Tensor, g: Tensor, noise: float, generator: torch.Generator) -> Tensor:
    """The FC layer's (256, C·H·W) weights → (256, C'·H·W), its input spread channel by channel."""
    c = int(g.max()) + 1
    per_channel = w.view(w.shape[0], c, -1)  # (256, C, H·W): Flatten's (C, H, W) order
    return _spread_inputs(per_channel, g, noise, generator).reshape(w.shape[0], -1)


def _check_shapes(out: dict[str, Tensor], target: dict[str, Tensor]) -> None:
    """ValueError unless ``out`` has ``target``'s keys and shapes (the nets differ in more than width)."""
    wrong = mismatched_tensors(target, out)
    if wrong:
        raise ValueError(f"the nets differ in more than width ({len(wrong)} tensor(s), e.g. {wrong[0]})")
