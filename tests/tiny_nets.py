"""Small gated affordance nets that differ everywhere, BatchNorm statistics included: members for the
tests of output averages (``zoo average``), soups (``zoo soup``) and routed pairs (``zoo route``)."""

from __future__ import annotations

import torch

from kitti_affordance.driving.nets import AffordanceSpec, build_affordance_net

SPEC = AffordanceSpec(task="affordance", model="small", width=0.25, input_scale=0.25, gated=True)


def member_state(seed: int, spec: AffordanceSpec = SPEC) -> dict[str, torch.Tensor]:
    """The state dict of a net drawn under ``seed``, with BatchNorm running means in ±0.2, variances in
    [0.5, 1.5] and batch counts 100 × ``seed`` of its own (so that members differ there too)."""
    torch.manual_seed(seed)
    net = build_affordance_net(spec).eval()
    with torch.no_grad():
        for m in net.modules():
            if isinstance(m, torch.nn.BatchNorm2d):
                m.running_mean.uniform_(-0.2, 0.2)
                m.running_var.uniform_(0.5, 1.5)
                m.num_batches_tracked.fill_(100 * seed)
    return net.state_dict()
