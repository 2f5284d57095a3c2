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
from collections.abc import Callable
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


def _common_spec(members: list[str | Path], paths: list[Path], ckpts: list[dict[str, Any]]) -> AffordanceSpec:
    """The one single-net spec that the checkpoints ``ckpts`` (named ``members``, read from ``paths``)
    share; :class:`BadInput` naming the first that is an average already or of another spec or kind."""
    specs = [_member_spec(p, c) for p, c in zip(paths, ckpts, strict=True)]
    for p, c, s in zip(paths[1:], ckpts[1:], specs[1:], strict=True):
        if s != specs[0] or c.get("kind") != ckpts[0].get("kind"):
            raise BadInput(p, f"is a net of another spec ({spec_dict(s)}) than {members[0]} ({spec_dict(specs[0])})")
    return specs[0]


Combine = Callable[[list[dict[str, Any]], AffordanceSpec], tuple[dict[str, Any], AffordanceSpec]]
"""(members' checkpoints, their common spec) → (the combined net's state dict, its spec)."""
CommonSpec = Callable[[list[str | Path], list[Path], list[dict[str, Any]]], AffordanceSpec]
"""(members as named, their files, their checkpoints) → the spec they are combined under, or BadInput."""


def combine_checkpoints(members: list[str | Path], out_dir: Path, combine: Combine, *, command: str,
                        meta_key: str, did: str, common_spec: CommonSpec = _common_spec) -> dict[str, Any]:
    """Read the checkpoints ``members`` (paths or ``zoo:NAME``, at least two single nets of one spec, or of
    the one spec ``common_spec`` finds), make one net of them with ``combine`` and write it as
    ``out_dir/best.pt`` (its ``meta.<meta_key>`` naming each member with its sha256, iteration and best
    val) and ``out_dir/report.json`` (``command``, ``did``), each atomically. Nothing is written when a member is refused (:class:`BadInput` naming it).

    Returns:
        The report's own keys: ``{"kind", "members": [{"checkpoint", "sha256", "iteration",
        "best_val"}], "model_spec", "iterations_to"}`` (``iterations_to`` is None: no run of its own),
        beside report.json's common ones (docs/reports.md).
    """
    t0 = time.time()
    if len(members) < 2:
        raise BadInput(None, f"{command} needs at least two checkpoints, got {len(members)}")
    paths = [resolve(m) for m in members]  # zoo:NAME: its file, checked against its card once
    ckpts = [load_checkpoint(p) for p in paths]
    model, spec = combine(ckpts, common_spec(members, paths, ckpts))
    listed = [{"checkpoint": str(m), "sha256": sha256_file(p), "iteration": c.get("iteration"),
               "best_val": c.get("best_val")} for m, p, c in zip(members, paths, ckpts, strict=True)]
    kind = ckpts[0]["kind"]
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    save_checkpoint(out_dir / "best.pt", {"format": CHECKPOINT_FORMAT, "kind": kind, "iteration": None,
                                          "best_val": None, "model": model, "model_spec": spec_dict(spec),
                                          "meta": {meta_key: listed}})
    own = {"kind": kind, "members": listed, "model_spec": spec_dict(spec), "iterations_to": None}
    write_report(out_dir, {"command": command, "inputs": {"checkpoints": [str(m) for m in members]},
                           "outputs": [str(out_dir / "best.pt")], "did": did, "skipped": [],
                           "seconds": round(time.time() - t0, 2), **own})
    return own


def stacked_weights(ckpts: list[dict[str, Any]]) -> dict[str, Any]:
    """The state dict of the members' nets side by side: member ``i``'s weights under ``members.<i>.``."""
    return {f"members.{i}.{k}": v for i, c in enumerate(ckpts) for k, v in c["model"].items()}


def _stacked(ckpts: list[dict[str, Any]], spec: AffordanceSpec) -> tuple[dict[str, Any], AffordanceSpec]:
    """:func:`stacked_weights`, the spec with ``members = k``."""
    return stacked_weights(ckpts), dataclasses.replace(spec, members=len(ckpts))


def average_checkpoints(members: list[str | Path], out_dir: Path) -> dict[str, Any]:
    """Write the output average of the checkpoints ``members`` (paths or ``zoo:NAME``, at least two)
    to ``out_dir/best.pt`` and ``out_dir/report.json``: :func:`combine_checkpoints` (its returns)."""
    return combine_checkpoints(members, out_dir, _stacked, command="zoo average", meta_key="members",
                               did=f"wrote the output average of {len(members)} nets as one checkpoint")
