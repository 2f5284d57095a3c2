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

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import write_report
from kitti_affordance.core.zoo import resolve, sha256_file
from kitti_affordance.driving.ensemble import member_specs
from kitti_affordance.driving.nets import spec_dict
from kitti_affordance.training.checkpoints import CHECKPOINT_FORMAT, load_checkpoint, save_checkpoint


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
    if len(members) < 2:
        raise BadInput(None, f"a soup needs at least two checkpoints, got {len(members)}")
    paths = [resolve(m) for m in members]  # zoo:NAME: its file, checked against its card once
    ckpts = [load_checkpoint(p) for p in paths]
    spec = spec_dict(member_specs(members, paths, ckpts))
    listed = [{"checkpoint": str(m), "sha256": sha256_file(p), "iteration": c.get("iteration"),
               "best_val": c.get("best_val")} for m, p, c in zip(members, paths, ckpts, strict=True)]
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    save_checkpoint(out_dir / "best.pt", {
        "format": CHECKPOINT_FORMAT, "kind": ckpts[0]["kind"], "iteration": None, "best_val": None,
        "model": average_state_dicts([c["model"] for c in ckpts]), "model_spec": spec,
        "meta": {"soup_of": listed}})
    own = {"kind": ckpts[0]["kind"], "members": listed, "model_spec": spec, "iterations_to": None}
    write_report(out_dir, {"command": "zoo soup", "inputs": {"checkpoints": [str(m) for m in members]},
                           "outputs": [str(out_dir / "best.pt")],
                           "did": f"wrote the weight average of {len(members)} nets as one net",
                           "skipped": [], "seconds": round(time.time() - t0, 2), **own})
    return own
