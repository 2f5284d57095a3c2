"""Weight averages ("model soups") of affordance nets as one net (an option beyond the paper).

``zoo soup --out W A.pt B.pt …`` writes ``W/best.pt``: a training-format checkpoint of **one** net whose
every floating-point tensor (weights, biases, BatchNorm running mean and variance) is the mean of the
members' tensors of that name,

    θ_soup = (1/k) Σ_i θ_i,

and whose integer buffers (BatchNorm's ``num_batches_tracked``) are the members' largest; and
``W/report.json`` naming the members. Unlike an output average (``zoo average``,
:mod:`~kitti_affordance.driving.ensemble`: k nets run, their raw outputs averaged) a soup costs one net's
time per frame. It only means something for nets fine-tuned from one ancestor that stayed in one basin of the
loss (Wortsman et al., ICML 2022, "Model soups"); the members must be single nets of one spec (task,
architecture, width, input scale and gating); nothing here checks the ancestry, the val reading judges it.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import torch

from kitti_affordance.driving.ensemble import read_members, write_combined


def average_state_dicts(states: list[dict[str, torch.Tensor]]) -> dict[str, torch.Tensor]:
    """The tensor-by-tensor mean of state dicts with one set of names and shapes (float tensors, averaged
    in float64 and cast back to their dtype); integer tensors take the members' largest value."""
    names = list(states[0])
    for k, s in enumerate(states[1:], start=1):
        if list(s) != names or any(s[n].shape != states[0][n].shape for n in names):
            raise ValueError(f"member {k} has other tensors than member 0")
    out = {}
    for n in names:
        stack = torch.stack([s[n] for s in states])
        if stack.is_floating_point():
            out[n] = stack.double().mean(dim=0).to(states[0][n].dtype)
        else:
            out[n] = stack.max(dim=0).values
    return out


def soup_checkpoints(members: list[str | Path], out_dir: Path) -> dict[str, Any]:
    """Write the weight average of the checkpoints ``members`` (paths or ``zoo:NAME``, at least two) to
    ``out_dir/best.pt`` and ``out_dir/report.json`` (each written atomically).

    Returns:
        The report's own keys: ``{"kind", "members": [{"checkpoint", "sha256", "iteration",
        "best_val"}], "model_spec", "iterations_to"}`` (``iterations_to`` is None: no run of its own),
        beside report.json's common ones (docs/reports.md).
    """
    t0 = time.time()
    ckpts, spec, listed = read_members(members, "a soup")
    return write_combined(out_dir, ckpts[0]["kind"], average_state_dicts([c["model"] for c in ckpts]), spec,
                          listed, "soup_of",
                          {"command": "zoo soup", "inputs": {"checkpoints": [str(m) for m in members]},
                           "did": f"wrote the weight average of {len(members)} nets as one net",
                           "seconds": round(time.time() - t0, 2)})
