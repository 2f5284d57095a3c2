"""Routed pairs of affordance nets: each indicator system read by its own net (an option beyond the paper).

``zoo route --out W --on-marking A.pt --in-lane B.pt`` writes ``W/best.pt``: a training-format checkpoint
of a :class:`~kitti_affordance.driving.nets.RoutedOutputs` (``model_spec.members = 2``, ``routed: true``)
whose in-lane outputs (to_LL, to_ML, to_MR, to_RR, dist_LL, dist_MM, dist_RR, with their activity and car
logits) are B's and whose angle and on-marking outputs (to_L, to_M, to_R, dist_L, dist_R) are A's, and
``W/report.json`` naming both. Why: a net trained longer can gain on one system and lose on the other
(docs/results.md, twentieth step); val decides which net reads which system. Both members must be single
small nets alike in all but width; each keeps its own (``model_spec.member_widths``, ``width`` the wider's),
so each runs at its own cost and computes exactly what it did alone. Two forward passes a frame.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from kitti_affordance.core.errors import BadInput
from kitti_affordance.driving.ensemble import combine_checkpoints, stacked_weights
from kitti_affordance.driving.nets import AffordanceSpec, checkpoint_spec, spec_dict


def _pair_spec(members: list[str | Path], paths: list[Path], ckpts: list[dict[str, Any]]) -> AffordanceSpec:
    """The routed pair's spec (``member_widths`` each member's, ``width`` the wider's), both members being
    single small affordance nets alike but in width; :class:`BadInput` naming the first member that is not."""
    specs = [checkpoint_spec(p, c) for p, c in zip(paths, ckpts, strict=True)]
    for p, s in zip(paths, specs, strict=True):
        if s.task != "affordance" or s.model != "small" or s.members != 1:
            raise BadInput(p, f"a routed pair needs single small affordance nets; it holds {spec_dict(s)}")
    first = specs[0]
    for p, s in zip(paths[1:], specs[1:], strict=True):
        if dataclasses.replace(s, width=first.width) != first:
            raise BadInput(p, f"differs from {members[0]} in more than width ({spec_dict(s)} against {spec_dict(first)})")
    widths = tuple(s.width for s in specs)
    return dataclasses.replace(first, width=max(widths), members=2, routed=True, member_widths=widths)


def _side_by_side(ckpts: list[dict[str, Any]], spec: AffordanceSpec) -> tuple[dict[str, Any], AffordanceSpec]:
    """The members' weights side by side; ``spec`` is the pair's already (:func:`_pair_spec`)."""
    return stacked_weights(ckpts), spec


def route_checkpoints(on_marking: str | Path, in_lane: str | Path, out_dir: Path) -> dict[str, Any]:
    """Write the routed pair (``on_marking`` reads angle and the on-marking system, ``in_lane`` the in-lane
    system; paths or ``zoo:NAME``) to ``out_dir/best.pt`` and ``out_dir/report.json``:
    :func:`~kitti_affordance.driving.ensemble.combine_checkpoints` (its returns; member 0 is ``on_marking``)."""
    return combine_checkpoints([on_marking, in_lane], out_dir, _side_by_side, command="zoo route", meta_key="members",
                               did="wrote a routed pair: angle and the on-marking system from the first net, "
                                   "the in-lane system from the second", common_spec=_pair_spec)
