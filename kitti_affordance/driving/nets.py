"""Affordance and reflex ConvNets at 280×210, their data sets over ``collect_driving`` output,
and a predictor for the closed loop.

- ``affordance`` task: image → the 13 indicators normalised to [0.1, 0.9]
  (:func:`kitti_affordance.core.indicators.normalise`); ``gated``: followed by 17 state logits
  (``driving/gates.py``, an option beyond the paper);
- ``reflex`` task (the paper's behaviour-reflex baseline): image → the steering angle, mapped
  from [−``REFLEX_STEER_RANGE``, +``REFLEX_STEER_RANGE``] rad onto [0.1, 0.9].

Nets (``B×3×210×280`` RGB, uint8 scale): ``paper`` = AlexNet's 5 conv layers, then FC 4096,
4096, 256, out (the paper's net); ``small`` = a light CPU net (5 strided BatchNorm conv layers,
FC 256, out; ``input_scale`` resizes the image inside it first). A collected set
(``collect_driving``) holds ``images.npy`` (N×210×280×3 uint8) and ``labels.parquet``
(``split``, the 13 indicators in physical units, ``steer``).
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch
from torch import nn
from torch.utils.data import Dataset

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.indicators import IN_LANE, NAMES, denormalise, normalise
from kitti_affordance.core.indicators import mirror as mirror_indicators
from kitti_affordance.driving.gates import ACT_NAMES, CAR_NAMES, N_GATES, decode_gated, gated_targets, mirror_outputs
from kitti_affordance.sim.camera import TORCS_SIZE
from kitti_affordance.training.layers import resize_antialiased

IMAGE_W, IMAGE_H = TORCS_SIZE
TASKS = ("affordance", "reflex")
REFLEX_STEER_RANGE = 0.1  # rad: |steer| of highway driving stays well inside this


def steer_to_unit(steer: np.ndarray) -> np.ndarray:
    """Steering (rad) → [0.1, 0.9] (clipped)."""
    return np.clip(0.5 + 0.4 * np.asarray(steer, dtype=np.float64) / REFLEX_STEER_RANGE, 0.1, 0.9)


def unit_to_steer(u: np.ndarray) -> np.ndarray:
    """[0.1, 0.9] → steering (rad)."""
    return (np.asarray(u, dtype=np.float64) - 0.5) / 0.4 * REFLEX_STEER_RANGE


@dataclass(frozen=True)
class AffordanceSpec:
    """What a checkpoint needs to rebuild the net, and the reading it ships with (``mirror_tta``)."""

    task: str = "affordance"
    model: str = "small"  # paper | small
    width: float = 1.0
    dropout: float = 0.5
    input_scale: float = 1.0  # the 280×210 image is resized by this inside the net (small only)
    gated: bool = False  # affordance: activity and car-present logits beside the 13 (driving/gates.py)
    members: int = 1  # > 1: the output average of that many nets of this spec (OutputAverage, beyond the paper)
    routed: bool = False  # members = 2 read by system instead of averaged (RoutedOutputs, beyond the paper)
    member_widths: tuple[float, ...] = ()  # routed: each member's width (empty: every member is ``width`` wide)
    mirror_tta: bool = False  # the reading it ships with: each frame also read flipped (AffordancePredictor); readers may override

    def __post_init__(self) -> None:  # a list read back from a checkpoint or card compares equal to the tuple
        object.__setattr__(self, "member_widths", tuple(float(w) for w in self.member_widths))

    @property
    def out_dim(self) -> int:
        """Outputs of the regression layer (the gated net's logits come from a layer of their own)."""
        return len(NAMES) if self.task == "affordance" else 1

    @property
    def n_gates(self) -> int:
        return N_GATES if self.gated else 0


class _Norm(nn.Module):
    """uint8-scale RGB → [−1, 1], optionally resized by ``input_scale`` (antialiased bilinear)."""

    def __init__(self, input_scale: float = 1.0) -> None:
        super().__init__()
        self.size = (max(1, round(IMAGE_H * input_scale)), max(1, round(IMAGE_W * input_scale)))
        self.resize = input_scale != 1.0

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = x.float()
        if self.resize:
            x = resize_antialiased(x, self.size)
        return x / 127.5 - 1.0


def _heads_forward(net: nn.Module, x: torch.Tensor) -> torch.Tensor:
    """``head(features(x))``; with a ``gate`` layer, its logits on the same 256 features follow
    the regressions (``B×(out_dim + n_gates)``)."""
    if net.gate is None:
        return net.head(net.features(x))
    h = net.head[:-1](net.features(x))
    return torch.cat([net.head[-1](h), net.gate(h)], dim=1)


class PaperAffordanceNet(nn.Module):
    """AlexNet's 5 conv layers on 280×210, FC 4096, 4096, 256, ``out_dim`` (the paper's net)."""

    def __init__(self, out_dim: int = 13, dropout: float = 0.5, n_gates: int = 0) -> None:
        super().__init__()
        self.features = nn.Sequential(
            _Norm(),
            nn.Conv2d(3, 96, 11, stride=4), nn.ReLU(inplace=True), nn.MaxPool2d(3, 2),
            nn.Conv2d(96, 256, 5, padding=2), nn.ReLU(inplace=True), nn.MaxPool2d(3, 2),
            nn.Conv2d(256, 384, 3, padding=1), nn.ReLU(inplace=True),
            nn.Conv2d(384, 384, 3, padding=1), nn.ReLU(inplace=True),
            nn.Conv2d(384, 256, 3, padding=1), nn.ReLU(inplace=True), nn.MaxPool2d(3, 2),
        )
        with torch.no_grad():
            n = self.features(torch.zeros(1, 3, IMAGE_H, IMAGE_W)).numel()
        self.head = nn.Sequential(
            nn.Flatten(), nn.Linear(n, 4096), nn.ReLU(inplace=True), nn.Dropout(dropout),
            nn.Linear(4096, 4096), nn.ReLU(inplace=True), nn.Dropout(dropout),
            nn.Linear(4096, 256), nn.ReLU(inplace=True), nn.Linear(256, out_dim),
        )
        self.gate = nn.Linear(256, n_gates) if n_gates else None

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return _heads_forward(self, x)


class SmallAffordanceNet(nn.Module):
    """A light CPU net: 5 strided conv–BN–ReLU layers, FC 256, ``out_dim``."""

    def __init__(self, out_dim: int = 13, width: float = 1.0, dropout: float = 0.3,
                 input_scale: float = 1.0, n_gates: int = 0) -> None:
        super().__init__()
        c = [max(8, int(round(k * width))) for k in (24, 32, 48, 64, 64)]
        layers: list[nn.Module] = [_Norm(input_scale)]
        cin = 3
        for cout in c:
            layers += [nn.Conv2d(cin, cout, 3, stride=2, padding=1, bias=False),
                       nn.BatchNorm2d(cout), nn.ReLU(inplace=True)]
            cin = cout
        self.features = nn.Sequential(*layers)
        with torch.no_grad():
            n = self.features(torch.zeros(1, 3, IMAGE_H, IMAGE_W)).numel()
        self.head = nn.Sequential(nn.Flatten(), nn.Linear(n, 256), nn.ReLU(inplace=True),
                                  nn.Dropout(dropout), nn.Linear(256, out_dim))
        self.gate = nn.Linear(256, n_gates) if n_gates else None

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return _heads_forward(self, x)


class OutputAverage(nn.Module):
    """Nets of one spec read as one (an option beyond the paper): ``B×D`` = the mean of the members'
    raw ``B×D`` outputs, so the gated net's normalised regressions are averaged as regressions and its
    state logits as logits before :func:`~kitti_affordance.driving.gates.decode_gated` decodes them
    once. Its state dict holds member ``k``'s tensors under ``members.<k>.``; each member costs its
    own forward pass (k nets: about k times one net's time)."""

    def __init__(self, members: list[nn.Module]) -> None:
        super().__init__()
        self.members = nn.ModuleList(members)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.stack([m(x) for m in self.members]).mean(dim=0)


def in_lane_columns(n_outputs: int) -> torch.Tensor:
    """Which of an affordance net's ``n_outputs`` raw outputs (13, or gated 13 + 12 + 5) belong to the
    in-lane system (:data:`~kitti_affordance.core.indicators.IN_LANE`): bool, shape (n_outputs,)."""
    names = NAMES + (ACT_NAMES + CAR_NAMES if n_outputs > len(NAMES) else ())
    if len(names) != n_outputs:
        raise ValueError(f"an affordance net has {len(NAMES)} or {len(NAMES) + N_GATES} outputs, not {n_outputs}")
    return torch.tensor([n in IN_LANE for n in names])


class RoutedOutputs(nn.Module):
    """Two nets alike but perhaps in width, read by system (an option beyond the paper): ``B×D`` = member 1's raw outputs
    on the in-lane system's columns (to_LL, to_ML, to_MR, to_RR, dist_LL, dist_MM, dist_RR: regressions,
    activity and car logits) and member 0's on the rest (angle and the on-marking system)::

        out[:, j] = member_1(x)[:, j]  if column j is in-lane  else  member_0(x)[:, j]

    Mirroring maps each system onto itself, so mirror TTA of the routed outputs equals routing the
    members' mirror-averaged outputs. Two forward passes a frame; state dict as :class:`OutputAverage`'s."""

    def __init__(self, members: list[nn.Module], n_outputs: int) -> None:
        super().__init__()
        if len(members) != 2:
            raise ValueError(f"a routed net has 2 members (on-marking, in-lane), got {len(members)}")
        self.members = nn.ModuleList(members)
        self.register_buffer("in_lane", in_lane_columns(n_outputs), persistent=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.where(self.in_lane, self.members[1](x), self.members[0](x))


def build_affordance_net(spec: AffordanceSpec | dict[str, Any]) -> nn.Module:
    """The net of ``spec`` (``paper`` or ``small``; an :class:`OutputAverage` of ``members`` of them
    when ``members > 1``, a :class:`RoutedOutputs` of two when ``routed``, each ``member_widths`` wide
    where given)."""
    if isinstance(spec, dict):
        spec = AffordanceSpec(**spec)
    if spec.members < 1:
        raise ValueError(f"members must be at least 1, got {spec.members}")
    if spec.routed and (spec.task != "affordance" or spec.members != 2):
        raise ValueError(f"routed applies to 2 affordance nets, got {spec.members} {spec.task} nets")
    if spec.member_widths and (not spec.routed or len(spec.member_widths) != spec.members):
        raise ValueError(f"member_widths applies to the {spec.members} members of a routed pair, got {spec.member_widths}")
    if spec.members > 1:
        one = dataclasses.replace(spec, members=1, routed=False, member_widths=())
        widths = spec.member_widths or (spec.width,) * spec.members
        nets = [build_affordance_net(dataclasses.replace(one, width=w)) for w in widths]
        return RoutedOutputs(nets, spec.out_dim + spec.n_gates) if spec.routed else OutputAverage(nets)
    if spec.task not in TASKS:
        raise ValueError(f"unknown task {spec.task!r}; known: {', '.join(TASKS)}")
    if spec.gated and spec.task != "affordance":
        raise ValueError("gated applies to the affordance task only")
    if spec.model == "paper":
        if spec.input_scale != 1.0:
            raise ValueError("input_scale applies to the small net only (the paper's net is 280×210)")
        return PaperAffordanceNet(spec.out_dim, spec.dropout, spec.n_gates)
    if spec.model == "small":
        return SmallAffordanceNet(spec.out_dim, spec.width, spec.dropout, spec.input_scale, spec.n_gates)
    raise ValueError(f"unknown affordance model {spec.model!r}; known: paper, small")


def read_driving_set(root: str | Path) -> tuple[np.ndarray, pd.DataFrame]:
    """(images N×210×280×3 uint8 memmap, labels DataFrame) of a ``collect_driving`` folder."""
    root = Path(root)
    img_path, lab_path = root / "images.npy", root / "labels.parquet"
    for p in (img_path, lab_path):
        if not p.exists():
            raise BadInput(p, "missing: not a collect_driving output folder")
    images = np.load(img_path, mmap_mode="r")
    labels = pd.read_parquet(lab_path)
    if images.ndim != 4 or images.shape[1:] != (IMAGE_H, IMAGE_W, 3) or len(images) != len(labels):
        raise BadInput(img_path, f"expected N×{IMAGE_H}×{IMAGE_W}×3 matching labels.parquet, "
                                 f"got {images.shape} for {len(labels)} labels")
    missing = [c for c in (*NAMES, "steer", "split") if c not in labels.columns]
    if missing:
        raise BadInput(lab_path, f"missing columns {', '.join(missing)}")
    return images, labels


class DrivingSamples(Dataset):
    """Torch items ``(image 3×210×280 uint8, target float32)`` of one split of a collected set.

    ``mirror``: twice the items; item ``n + i`` is item ``i`` flipped left–right, its target
    :func:`kitti_affordance.core.indicators.mirror` of the indicators (affordance) or the
    negated steering (reflex). ``gated``: affordance targets of 30 values
    (:func:`kitti_affordance.driving.gates.gated_targets`) in place of 13: exact for the ``torcs`` camera, whose principal point is the
    image's middle column and which sits on the host's centreline.
    """

    def __init__(self, root: str | Path, task: str, split: str, mirror: bool = False, gated: bool = False) -> None:
        self.images, labels = read_driving_set(root)
        self._fd: int | None = None
        self._fd_pid: int | None = None
        self.rows = np.flatnonzero(labels["split"].to_numpy() == split)
        lab = labels.iloc[self.rows]
        self.physical = lab[list(NAMES)].to_numpy()
        if task == "affordance":
            encode = gated_targets if gated else normalise
            targets = [encode(self.physical)] + ([encode(mirror_indicators(self.physical))] if mirror else [])
        elif task == "reflex":
            steer = lab["steer"].to_numpy()
            targets = [steer_to_unit(steer)[:, None]] + ([steer_to_unit(-steer)[:, None]] if mirror else [])
        else:
            raise ValueError(f"unknown task {task!r}")
        self.targets = np.concatenate(targets).astype(np.float32)

    def __len__(self) -> int:
        return len(self.targets)

    def __getitem__(self, i: int) -> tuple[torch.Tensor, torch.Tensor]:
        n = len(self.rows)
        row = int(self.rows[i % n])
        img = self._read_row(row) if self.images.flags.c_contiguous else np.array(self.images[row])
        if i >= n:
            img = np.ascontiguousarray(img[:, ::-1])
        return torch.from_numpy(img).permute(2, 0, 1), torch.from_numpy(self.targets[i])

    def _read_row(self, row: int) -> np.ndarray:
        """Frame ``row`` (210×280×3 uint8, a fresh array) by one ``pread`` of its bytes from
        ``images.npy``, with the kernel's readahead off for the file (``POSIX_FADV_RANDOM``).

        A page fault on the memmap instead reads the device's whole readahead window around the
        page (``read_ahead_kb``, 8 MB on this project's machines: ~47 frames for the one asked),
        which is what bounded training on a set larger than the page cache (drv200, 35 GB; the
        figures in benchmarks/README.md "Training reads"). The file is opened once per process
        (``pread`` takes no file position, so forked loader workers could share it; a spawned one
        opens its own)."""
        if self._fd is None or self._fd_pid != os.getpid():
            self._fd, self._fd_pid = os.open(self.images.filename, os.O_RDONLY), os.getpid()
            os.posix_fadvise(self._fd, 0, 0, os.POSIX_FADV_RANDOM)
        out = np.empty(self.images.shape[1:], dtype=np.uint8)
        offset = self.images.offset + row * out.nbytes
        if os.preadv(self._fd, [out], offset) != out.nbytes:
            raise BadInput(self.images.filename, f"frame {row} is cut short (the file changed after it was opened)")
        return out

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "_fd": None, "_fd_pid": None}

    def __del__(self) -> None:
        if getattr(self, "_fd", None) is not None and self._fd_pid == os.getpid():
            os.close(self._fd)


class AffordancePredictor:
    """A trained net for the closed loop: ``predict(images N×210×280×3 uint8)`` → physical
    indicators N×13 (affordance) or steering N×1 in rad (reflex).

    ``mirror_tta`` (an option beyond the paper): the net also reads each frame flipped left–right
    and its outputs there, mirrored back (:func:`kitti_affordance.driving.gates.mirror_outputs`;
    reflex: the steering negated), are averaged with the frame's own before decoding — the
    regressions in normalised units, the state logits as logits. Twice the net's time; exact for
    the ``torcs`` camera (docs/driving.md "Mirror augmentation")."""

    def __init__(self, net: nn.Module, spec: AffordanceSpec, device: str = "cpu", mirror_tta: bool = False) -> None:
        self.net = net.eval().to(device)
        self.spec = spec
        self.device = device
        self.mirror_tta = mirror_tta

    @torch.no_grad()
    def predict(self, images: np.ndarray) -> np.ndarray:
        x = torch.from_numpy(np.ascontiguousarray(images)).permute(0, 3, 1, 2).to(self.device)
        out = self.net(x).float().cpu().numpy()
        if self.spec.task == "reflex":
            steer = unit_to_steer(out)
            if self.mirror_tta:
                steer = 0.5 * (steer - unit_to_steer(self.net(torch.flip(x, dims=[3])).float().cpu().numpy()))
            return steer
        if self.mirror_tta:
            out = 0.5 * (out + mirror_outputs(self.net(torch.flip(x, dims=[3])).float().cpu().numpy()))
        return decode_gated(out) if self.spec.gated else denormalise(out)


def load_affordance_checkpoint(path: str | Path, device: str = "cpu",
                               mirror_tta: bool | None = None) -> tuple[AffordancePredictor, str]:
    """(predictor, task) from a checkpoint written by ``train`` with kind affordance/reflex
    (``mirror_tta``: see :class:`AffordancePredictor`; None reads the net as its spec's
    ``mirror_tta`` says, the reading it was shipped with)."""
    from kitti_affordance.training.checkpoints import load_checkpoint

    return affordance_predictor(path, load_checkpoint(path), device, mirror_tta)


def affordance_predictor(path: str | Path, ckpt: dict[str, Any], device: str = "cpu",
                         mirror_tta: bool | None = None) -> tuple[AffordancePredictor, str]:
    """:func:`load_affordance_checkpoint` of a checkpoint already read (``ckpt``, from ``path``)."""
    spec = checkpoint_spec(path, ckpt)
    try:
        net = build_affordance_net(spec)
        net.load_state_dict(ckpt["model"])
    except (ValueError, RuntimeError) as err:  # shape/key mismatch
        raise _misfit(path, err) from None
    return AffordancePredictor(net, spec, device, spec.mirror_tta if mirror_tta is None else mirror_tta), spec.task


def checkpoint_spec(path: str | Path, ckpt: dict[str, Any]) -> AffordanceSpec:
    """The :class:`AffordanceSpec` that checkpoint ``ckpt`` (read from ``path``) stores;
    :class:`BadInput` naming ``path`` when it is not an affordance / reflex checkpoint or its spec
    has keys this version does not know."""
    spec_d = ckpt.get("model_spec") or {}
    if spec_d.get("task") not in TASKS:
        raise BadInput(path, "not an affordance or reflex checkpoint")
    try:
        return AffordanceSpec(**spec_d)
    except TypeError as err:  # unknown spec keys
        raise _misfit(path, err) from None


def _misfit(path: str | Path, err: Exception) -> BadInput:
    return BadInput(path, f"weights do not fit the net its model_spec describes (a different model "
                          f"or config): {str(err)[:300]}")


def spec_dict(spec: AffordanceSpec) -> dict[str, Any]:
    """The plain dict stored in checkpoints."""
    return asdict(spec)
