"""What a trained net looks at: conv response maps (Figure 16) and first-FC activation
patterns (Figure 15) of the paper.

- Response map of layer ``convK``: the output of the K-th convolution's activation (the first
  ReLU after it in ``net.features``); per pixel the largest response over the filters, upsampled
  to the input size and scaled to [0, 1] per image.
- Activation pattern of a first-FC neuron: the mean of the ``top`` input images (default 100)
  that excite it most (its post-ReLU output), as in the paper. Shown for the neurons whose
  activation varies most over the images (dead or constant neurons show nothing).

Works for the affordance/reflex nets (280×210 input) and the range nets (497×150 input); input
images of another size are resized to the net's input (whole image, no crop).
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import torch
from torch import nn

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import write_csv, write_report
from kitti_affordance.kitti.images import read_image, write_image

log = logging.getLogger(__name__)
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp")


def load_net(checkpoint: str | Path) -> tuple[nn.Module, tuple[int, int], str]:
    """(net in eval mode, input (H, W) px, kind) of an affordance/reflex or range checkpoint (of an
    output average, ``zoo average``, or a routed pair, ``zoo route``: its first member, the one whose layers
    are looked into)."""
    from kitti_affordance.training.checkpoints import load_checkpoint

    ckpt = load_checkpoint(checkpoint)
    spec = ckpt.get("model_spec") or {}
    if "task" in spec:
        from kitti_affordance.driving.nets import IMAGE_H, IMAGE_W, OutputAverage, RoutedOutputs, affordance_predictor

        pred, task = affordance_predictor(checkpoint, ckpt)  # the file is read once
        net = pred.net
        if isinstance(net, (OutputAverage, RoutedOutputs)):
            log.info("%s reads %d nets; showing the first one's layers", checkpoint, len(net.members))
            net = net.members[0]
        return net.eval(), (IMAGE_H, IMAGE_W), task
    from kitti_affordance.ranging.evaluate import load_range_net
    from kitti_affordance.ranging.nets import INPUT_H, INPUT_W

    net, meta = load_range_net(checkpoint)
    return net.eval(), (INPUT_H, INPUT_W), str(meta.get("range"))


def _after_activation(seq: nn.Module, index: int) -> nn.Module:
    """The first ReLU at or after position ``index`` of the Sequential ``seq`` (else the module
    at ``index``)."""
    mods = list(seq.children())
    for m in mods[index:]:
        if isinstance(m, nn.ReLU):
            return m
    return mods[index]


def conv_layers(net: nn.Module) -> list[str]:
    """Names ``conv1``, ``conv2``, … of the net's convolutions in ``net.features``."""
    feats = getattr(net, "features", None)
    if not isinstance(feats, nn.Sequential):
        return []
    return [f"conv{k + 1}" for k in range(sum(isinstance(m, nn.Conv2d) for m in feats))]


def layer_module(net: nn.Module, layer: str) -> nn.Module:
    """The module whose output is ``layer``: ``convK`` (activation after the K-th conv of
    ``net.features``) or ``fc1`` (activation after the first Linear of ``net.head``)."""
    if layer.startswith("conv") and layer[4:].isdigit():
        feats = getattr(net, "features", None)
        if not isinstance(feats, nn.Sequential):
            raise BadInput(None, "this net has no conv feature stack (net.features) to look into")
        pos = [i for i, m in enumerate(feats) if isinstance(m, nn.Conv2d)]
        k = int(layer[4:])
        if not 1 <= k <= len(pos):
            raise BadInput(None, f"layer {layer!r}: this net has conv1..conv{len(pos)}")
        return _after_activation(feats, pos[k - 1])
    if layer == "fc1":
        head = getattr(net, "head", None)
        if not isinstance(head, nn.Sequential):
            raise BadInput(None, "this net has no fully connected head (net.head) to look into")
        pos = [i for i, m in enumerate(head) if isinstance(m, nn.Linear)]
        return _after_activation(head, pos[0])
    raise BadInput(None, f"unknown layer {layer!r}: use conv1..convN or fc1")


@torch.no_grad()
def layer_outputs(net: nn.Module, images: np.ndarray, layer: str, batch: int = 16,
                  reduce: str | None = None) -> np.ndarray:
    """Outputs of ``layer`` for ``images`` (N×H×W×3 uint8 RGB, at the net's input size).

    ``reduce="max_channels"`` keeps per pixel the largest response over the filters (N×h×w);
    otherwise the full output (N×C×h×w, or N×F for ``fc1``). float32.
    """
    mod = layer_module(net, layer)
    got: list[torch.Tensor] = []

    def hook(_m: nn.Module, _inp: Any, out: torch.Tensor) -> None:
        o = out.detach().float()
        got.append(o.amax(dim=1) if reduce == "max_channels" else o.clone())

    handle = mod.register_forward_hook(hook)
    outs = []
    try:
        device = next(net.parameters()).device
        for s in range(0, len(images), batch):
            x = torch.from_numpy(np.ascontiguousarray(images[s:s + batch])).permute(0, 3, 1, 2).to(device)
            got.clear()
            net(x)
            outs.append(got[0].cpu().numpy())
    finally:
        handle.remove()
    return np.concatenate(outs) if outs else np.zeros((0,), np.float32)


def response_maps(net: nn.Module, images: np.ndarray, layer: str) -> np.ndarray:
    """N×H×W float32 in [0, 1]: per pixel the largest filter response of ``layer`` (Figure 16),
    upsampled (bilinear) to the input size and divided by each image's maximum."""
    h, w = images.shape[1:3]
    raw = layer_outputs(net, images, layer, reduce="max_channels")
    up = np.stack([cv2.resize(m, (w, h), interpolation=cv2.INTER_LINEAR) for m in raw]) if len(raw) else raw
    peak = up.reshape(len(up), -1).max(axis=1) if len(up) else np.zeros(0)
    return (up / np.where(peak > 0, peak, 1.0)[:, None, None]).clip(0, 1).astype(np.float32)


def top_image_means(acts: np.ndarray, images: np.ndarray, neurons: np.ndarray, top: int) -> np.ndarray:
    """K×H×W×3 uint8: per neuron of ``neurons`` the mean of the ``top`` images of largest
    activation (``acts`` N×F); ties keep the earlier image."""
    top = min(top, len(images))
    order = np.argsort(-acts[:, neurons], axis=0, kind="stable")[:top]  # top×K image indices
    means = np.stack([images[order[:, k]].astype(np.float64).mean(axis=0) for k in range(len(neurons))])
    return np.round(means).clip(0, 255).astype(np.uint8)


def activation_patterns(net: nn.Module, images: np.ndarray, n_neurons: int = 16,
                        top: int = 100) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(K×H×W×3 mean images, K neuron indices, K activation std) of the first FC layer: the
    ``n_neurons`` neurons of largest activation spread, each shown as the mean of its ``top``
    most exciting images (Figure 15)."""
    acts = layer_outputs(net, images, "fc1").reshape(len(images), -1)
    spread = acts.std(axis=0)
    neurons = np.argsort(-spread, kind="stable")[:n_neurons]
    return top_image_means(acts, images, neurons, top), neurons, spread[neurons]


def heat_rgb(m: np.ndarray) -> np.ndarray:
    """H×W in [0, 1] → RGB uint8 (OpenCV's JET colour map)."""
    bgr = cv2.applyColorMap(np.round(m * 255).astype(np.uint8), cv2.COLORMAP_JET)
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def tile(images: list[np.ndarray], columns: int, gap: int = 4) -> np.ndarray:
    """Same-size RGB images in a grid, white gaps."""
    h, w = images[0].shape[:2]
    rows = -(-len(images) // columns)
    out = np.full((rows * (h + gap) - gap, columns * (w + gap) - gap, 3), 255, np.uint8)
    for k, im in enumerate(images):
        r, c = divmod(k, columns)
        out[r * (h + gap): r * (h + gap) + h, c * (w + gap): c * (w + gap) + w] = im
    return out


def read_image_folder(path: str | Path, size_hw: tuple[int, int], limit: int | None = None) -> tuple[np.ndarray, list[str]]:
    """(N×H×W×3 uint8 RGB resized to ``size_hw``, names) from a folder of images, a
    ``collect_driving`` folder (``images.npy``) or an ``.npy`` of N×H×W×3 images."""
    path = Path(path)
    h, w = size_hw
    if path.is_dir() and (path / "images.npy").is_file():
        path = path / "images.npy"
    if path.suffix == ".npy" and path.is_file():
        arr = np.load(path, mmap_mode="r")
        if arr.ndim != 4 or arr.shape[3] != 3 or arr.dtype != np.uint8:
            raise BadInput(path, f"expected N×H×W×3 uint8 images, got {arr.shape} {arr.dtype}")
        idx = np.arange(len(arr)) if limit is None else np.linspace(0, len(arr) - 1, min(limit, len(arr))).astype(int)
        imgs = np.asarray(arr[idx])
        if imgs.shape[1:3] != (h, w):
            imgs = np.stack([cv2.resize(im, (w, h), interpolation=cv2.INTER_AREA) for im in imgs])
        return imgs, [f"{i:06d}" for i in idx]
    if not path.is_dir():
        raise BadInput(path, "image folder not found")
    files = sorted(p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    if not files:
        raise BadInput(path, f"no image files ({', '.join(IMAGE_SUFFIXES)}) in the folder")
    if limit is not None:
        files = files[:limit]
    imgs = [cv2.resize(read_image(p), (w, h), interpolation=cv2.INTER_AREA) for p in files]
    return np.stack(imgs), [p.stem for p in files]


def write_response_maps(checkpoint: str | Path, images: str | Path, layer: str, out: str | Path,
                        limit: int | None = 32) -> dict[str, Any]:
    """``out/<image>_<layer>.png`` (input | response map) per image and ``out/<layer>_grid.png``
    (the first 8 side by side); returns the report written to ``out/report.json``."""
    t0 = time.time()
    out = Path(out)
    net, size, kind = load_net(checkpoint)
    layer_module(net, layer)  # a bad layer name fails before reading images
    imgs, names = read_image_folder(images, size, limit)
    maps = response_maps(net, imgs, layer)
    pairs = []
    for im, m, name in zip(imgs, maps, names):
        pair = np.concatenate([im, np.full((im.shape[0], 4, 3), 255, np.uint8), heat_rgb(m)], axis=1)
        write_image(out / f"{name}_{layer}.png", pair)
        pairs.append(pair)
    write_image(out / f"{layer}_grid.png", tile(pairs[:8], 2))
    report = {"command": "viz_response", "inputs": {"checkpoint": str(checkpoint), "images": str(images)},
              "outputs": [str(out / f"{name}_{layer}.png") for name in names] + [str(out / f"{layer}_grid.png")],
              "did": f"{layer} response maps (max over filters) of {len(imgs)} images, {kind} net",
              "net_input_hw": list(size), "skipped": [], "seconds": round(time.time() - t0, 2)}
    write_report(out, report)
    return report


def write_activation_patterns(checkpoint: str | Path, images: str | Path, out: str | Path,
                              neurons: int = 16, top: int = 100, limit: int | None = 2000) -> dict[str, Any]:
    """``out/fc1_patterns.png`` (a grid of the neurons' mean top images) and
    ``out/fc1_neurons.csv`` (neuron, activation std, images averaged); returns the report."""
    import pandas as pd

    t0 = time.time()
    out = Path(out)
    net, size, kind = load_net(checkpoint)
    imgs, _ = read_image_folder(images, size, limit)
    if len(imgs) < top:
        log.warning("only %d images: each pattern averages all of them ranked, not the top %d", len(imgs), top)
    means, idx, spread = activation_patterns(net, imgs, neurons, top)
    write_image(out / "fc1_patterns.png", tile(list(means), min(4, len(means))))
    write_csv(out / "fc1_neurons.csv", pd.DataFrame({"neuron": idx, "activation_std": spread.round(6),
                                                     "images_averaged": min(top, len(imgs))}))
    report = {"command": "viz_activations", "inputs": {"checkpoint": str(checkpoint), "images": str(images)},
              "outputs": [str(out / "fc1_patterns.png"), str(out / "fc1_neurons.csv")],
              "did": f"first-FC patterns of {len(idx)} neurons, mean of top {min(top, len(imgs))} of "
                     f"{len(imgs)} images, {kind} net",
              "net_input_hw": list(size), "skipped": [], "seconds": round(time.time() - t0, 2)}
    write_report(out, report)
    return report
