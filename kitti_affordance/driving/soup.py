"""Weight averages ("model soups") of affordance nets as one net (an option beyond the paper).

``zoo soup --out W A.pt B.pt …`` writes ``W/best.pt``: a training-format checkpoint of **one** net whose
every floating-point tensor (weights, biases, BatchNorm running mean and variance) is the mean of the
members' tensors of that name (``torch.optim.swa_utils.AveragedModel`` with equal weights),

    θ_soup = (1/k) Σ_i θ_i,

and whose integer buffers (BatchNorm's ``num_batches_tracked``) are the members' largest; and
``W/report.json`` naming the members. Unlike an output average (``zoo average``,
:mod:`~kitti_affordance.driving.ensemble`: k nets run, their raw outputs averaged) a soup costs one net's
time per frame. It only means something for nets fine-tuned from one ancestor that stayed in one basin of the
loss (Wortsman et al., ICML 2022, "Model soups"); the members must be single nets of one spec (task,
architecture, width, input scale and gating); nothing here checks the ancestry, the val reading judges it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch
from torch.optim.swa_utils import AveragedModel

from kitti_affordance.driving.ensemble import combine_checkpoints
from kitti_affordance.driving.nets import AffordanceSpec, build_affordance_net


def average_state_dicts(states: list[dict[str, torch.Tensor]], spec: AffordanceSpec) -> dict[str, torch.Tensor]:
    """The equal-weight average of the nets of ``spec`` whose state dicts are ``states``, by
    ``torch.optim.swa_utils.AveragedModel`` (parameters and floating-point buffers; the same averager as
    the training loop's ``ema_decay``, here with equal weights); integer buffers take the members' largest."""
    nets = []
    for state in states:
        net = build_affordance_net(spec)
        net.load_state_dict(state)  # a member with other tensors: RuntimeError naming them
        nets.append(net)
    avg = AveragedModel(nets[0], use_buffers=True)
    for net in nets:
        avg.update_parameters(net)
    out = avg.module.state_dict()
    for name, value in out.items():
        if not value.is_floating_point():
            out[name] = torch.stack([s[name] for s in states]).max(dim=0).values
    return out


def _weight_average(ckpts: list[dict[str, Any]], spec: AffordanceSpec) -> tuple[dict[str, Any], AffordanceSpec]:
    """The members' weight average under their own (single-net) spec."""
    return average_state_dicts([c["model"] for c in ckpts], spec), spec


def soup_checkpoints(members: list[str | Path], out_dir: Path) -> dict[str, Any]:
    """Write the weight average of the checkpoints ``members`` (paths or ``zoo:NAME``, at least two) to
    ``out_dir/best.pt`` and ``out_dir/report.json``:
    :func:`~kitti_affordance.driving.ensemble.combine_checkpoints` (its returns; members under ``meta.soup_of``)."""
    return combine_checkpoints(members, out_dir, _weight_average, command="zoo soup", meta_key="soup_of",
                               did=f"wrote the weight average of {len(members)} nets as one net")
