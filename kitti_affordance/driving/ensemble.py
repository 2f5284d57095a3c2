"""Output averages of trained affordance nets as one checkpoint (an option beyond the paper).

``zoo average --out W A.pt B.pt …`` writes ``W/best.pt``: a training-format checkpoint whose
``model_spec`` is the members' own spec with ``members = k`` and whose weights are member ``i``'s
under ``members.<i>.`` (:class:`~kitti_affordance.driving.nets.OutputAverage`), and ``W/report.json``
naming the members, so every reader of a checkpoint (``evaluate --affordance``, ``drive
--checkpoint``, ``zoo add``) takes it as one net. The members must be nets of one spec (the same
task, architecture, width, input scale and gating), each a single net.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import write_report
from kitti_affordance.core.zoo import resolve, sha256_file
from kitti_affordance.driving.nets import AffordanceSpec, checkpoint_spec, spec_dict
from kitti_affordance.training.checkpoints import CHECKPOINT_FORMAT, load_checkpoint, save_checkpoint


def _member_spec(path: Path, ckpt: dict[str, Any]) -> AffordanceSpec:
    """The single-net spec of member ``path``; :class:`BadInput` naming it otherwise."""
    spec = checkpoint_spec(path, ckpt)
    if spec.members != 1:
        raise BadInput(path, f"is already an average of {spec.members} nets (average single nets)")
    return spec


def member_specs(members: list[str | Path], paths: list[Path], ckpts: list[dict[str, Any]]) -> AffordanceSpec:
    """The one single-net spec that the checkpoints ``ckpts`` (named ``members``, read from ``paths``)
    share; :class:`BadInput` naming the first that is an average already or of another spec or kind."""
    specs = [_member_spec(p, c) for p, c in zip(paths, ckpts, strict=True)]
    for p, c, s in zip(paths[1:], ckpts[1:], specs[1:], strict=True):
        if s != specs[0] or c.get("kind") != ckpts[0].get("kind"):
            raise BadInput(p, f"is a net of another spec ({spec_dict(s)}) than {members[0]} ({spec_dict(specs[0])})")
    return specs[0]


def read_members(members: list[str | Path], what: str) -> tuple[list[dict[str, Any]], AffordanceSpec, list[dict[str, Any]]]:
    """The checkpoints ``members`` (paths or ``zoo:NAME``, at least two, single nets of one spec) read for
    ``what`` ("an average", "a soup"): ``(ckpts, spec, listed)``, ``listed`` naming each with its sha256,
    iteration and best val; :class:`BadInput` naming the file otherwise."""
    if len(members) < 2:
        raise BadInput(None, f"{what} needs at least two checkpoints, got {len(members)}")
    paths = [resolve(m) for m in members]  # zoo:NAME: its file, checked against its card once
    ckpts = [load_checkpoint(p) for p in paths]
    spec = member_specs(members, paths, ckpts)
    listed = [{"checkpoint": str(m), "sha256": sha256_file(p), "iteration": c.get("iteration"),
               "best_val": c.get("best_val")} for m, p, c in zip(members, paths, ckpts, strict=True)]
    return ckpts, spec, listed


def write_combined(out_dir: Path, kind: str, model: dict[str, Any], spec: AffordanceSpec,
                   listed: list[dict[str, Any]], meta_key: str, report: dict[str, Any]) -> dict[str, Any]:
    """Write one net made of several (``model`` its state dict; the members ``listed`` under
    ``meta.<meta_key>``) as ``out_dir/best.pt`` and ``out_dir/report.json`` (``report``: its ``command``,
    ``inputs``, ``did``, ``seconds``), each atomically; returns the report's own keys
    ``{"kind", "members", "model_spec", "iterations_to"}``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    save_checkpoint(out_dir / "best.pt", {"format": CHECKPOINT_FORMAT, "kind": kind, "iteration": None,
                                          "best_val": None, "model": model, "model_spec": spec_dict(spec),
                                          "meta": {meta_key: listed}})
    own = {"kind": kind, "members": listed, "model_spec": spec_dict(spec), "iterations_to": None}
    write_report(out_dir, {**report, "outputs": [str(out_dir / "best.pt")], "skipped": [], **own})
    return own


def average_checkpoints(members: list[str | Path], out_dir: Path) -> dict[str, Any]:
    """Write the output average of the checkpoints ``members`` (paths or ``zoo:NAME``, at least two)
    to ``out_dir/best.pt`` and ``out_dir/report.json`` (each written atomically).

    Returns:
        The report's own keys: ``{"kind", "members": [{"checkpoint", "sha256", "iteration",
        "best_val"}], "model_spec", "iterations_to"}`` (``iterations_to`` is None: no run of its own),
        beside report.json's common ones (docs/reports.md).
    """
    t0 = time.time()
    ckpts, spec, listed = read_members(members, "an average")
    model = {f"members.{i}.{k}": v for i, c in enumerate(ckpts) for k, v in c["model"].items()}
    return write_combined(out_dir, ckpts[0]["kind"], model, dataclasses.replace(spec, members=len(members)),
                          listed, "members",
                          {"command": "zoo average", "inputs": {"checkpoints": [str(m) for m in members]},
                           "did": f"wrote the output average of {len(members)} nets as one checkpoint",
                           "seconds": round(time.time() - t0, 2)})
