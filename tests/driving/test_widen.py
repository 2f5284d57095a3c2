"""Widening a trained small net (Net2WiderNet): the wide net computes the narrow one's outputs,
its copies start equal and part under training."""

import pytest
import torch

from kitti_affordance.driving.nets import AffordanceSpec, build_affordance_net
from kitti_affordance.driving.widen import channel_map, widen_state


def _narrow(width: float = 0.5) -> torch.nn.Module:
    """A gated width-``width`` net with non-trivial BN statistics and affine terms."""
    torch.manual_seed(3)
    net = build_affordance_net(AffordanceSpec(width=width, dropout=0.0, input_scale=0.5, gated=True))
    for m in net.modules():
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
            m.weight.data.uniform_(0.5, 1.5)
            m.bias.data.uniform_(-0.2, 0.2)
    return net


def _wide(width: float) -> torch.nn.Module:
    return build_affordance_net(AffordanceSpec(width=width, dropout=0.0, input_scale=0.5, gated=True))


def _images(n: int = 4) -> torch.Tensor:
    return torch.rand(n, 3, 210, 280, generator=torch.Generator().manual_seed(5)) * 255


def test_channel_map_by_hand():
    assert channel_map(3, 7).tolist() == [0, 1, 2, 0, 1, 2, 0]
    assert channel_map(4, 4).tolist() == [0, 1, 2, 3]
    with pytest.raises(ValueError):
        channel_map(5, 4)


@pytest.mark.parametrize("width", [1.0, 0.75])  # every channel copied once; some copied, some not
@pytest.mark.parametrize("mode", ["eval", "train"])  # running statistics; batch statistics
def test_wide_net_computes_the_narrow_nets_outputs(width, mode):
    narrow, wide = _narrow(), _wide(width)
    wide.load_state_dict(widen_state(narrow.state_dict(), wide, noise=0.5, seed=1))
    assert sum(p.numel() for p in wide.parameters()) > 1.5 * sum(p.numel() for p in narrow.parameters())
    getattr(narrow, mode)(), getattr(wide, mode)()
    x = _images()
    with torch.no_grad():
        want, got = narrow(x), wide(x)
    assert got.shape == want.shape == (4, 13 + 17)
    assert torch.allclose(got, want, atol=1e-4, rtol=1e-4)
    assert want.abs().max() > 0.1  # not a vacuous comparison


def test_copies_start_equal_and_part_under_training():
    narrow, wide = _narrow(), _wide(1.0)
    state = widen_state(narrow.state_dict(), wide, noise=0.1, seed=1)
    w1, w2 = state["features.1.weight"], state["features.4.weight"]  # conv 1 (12 → 24), conv 2 (16 → 32)
    assert torch.equal(w1[:12], w1[12:])  # incoming weights of a channel and its copy
    assert torch.equal(w1[:12], narrow.state_dict()["features.1.weight"])
    halves = w2[:, :12] + w2[:, 12:]  # outgoing weights of the copies sum to the narrow column
    assert torch.allclose(halves[:16], narrow.state_dict()["features.4.weight"], atol=1e-6)
    assert not torch.allclose(w2[:, :12], w2[:, 12:])  # but differ (the zero-sum noise)
    wide.load_state_dict(state)
    wide.train()
    opt = torch.optim.SGD(wide.parameters(), lr=0.1)
    wide(_images()).square().mean().backward()
    opt.step()
    w1 = wide.features[1].weight.detach()
    assert (w1[:12] - w1[12:]).abs().max() > 1e-6  # different gradients: the copies part


def test_a_net_of_another_shape_is_refused():
    narrow = _narrow()
    other = build_affordance_net(AffordanceSpec(width=1.0, dropout=0.0, input_scale=0.5, gated=False))
    with pytest.raises(ValueError, match="more than width"):
        widen_state(narrow.state_dict(), other)
