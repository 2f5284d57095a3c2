"""Training of the affordance (13 indicators) and reflex (steering) nets on a ``collect_driving``
set, through the generic loop :func:`kitti_affordance.training.loop.fit` (Euclidean loss on targets in
[0.1, 0.9], as the paper; ``loss: l1`` the absolute loss). Configs: ``configs/affordance.yaml``,
``configs/affordance_small.yaml``, ``configs/reflex.yaml``; ``init_from`` starts a run from the
weights of another checkpoint (docs/driving.md "Loss and fine-tuning")."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from kitti_affordance.core.config import at_least, fraction, load_config, one_of, positive, ranged, subset_of
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.indicators import NAMES, denormalise
from kitti_affordance.core.zoo import is_zoo_name
from kitti_affordance.driving.appearance import jitter_appearance
from kitti_affordance.driving.gates import GatedLoss, decode_gated
from kitti_affordance.driving.nets import AffordanceSpec, DrivingSamples, build_affordance_net, spec_dict, unit_to_steer
from kitti_affordance.driving.sampling import boundary_weights
from kitti_affordance.driving.widen import widen_state
from kitti_affordance.eval.table1 import paper_ratio
from kitti_affordance.training.checkpoints import check_resumable, load_checkpoint
from kitti_affordance.training.loop import euclidean_loss, fit, l1_loss

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class AffordanceTrainConfig:
    """``train`` settings for kind ``affordance`` or ``reflex`` (loop fields as ``TrainConfig``)."""

    kind: str = one_of("affordance", "affordance", "reflex")  # affordance | reflex
    model: str = one_of("small", "paper", "small")  # paper | small
    width: float = positive(1.0)
    input_scale: float = positive(1.0)  # small net: the 280×210 image is resized by this inside the net
    dropout: float = ranged(0.3, 0, 1, hi_open=True)
    optimizer: str = one_of("adam", "sgd", "adam")
    lr: float = positive(0.001)
    momentum: float = ranged(0.9, 0, 1, hi_open=True)
    weight_decay: float = at_least(0.0001, 0)
    lr_schedule: str = one_of("cosine", "constant", "step", "cosine")
    lr_step: int = at_least(20000, 1)
    lr_gamma: float = ranged(0.1, 0, 1, lo_open=True)
    warmup_iterations: int = at_least(0, 0)
    mirror: bool = False  # train split only: each frame also flipped left-right, its targets mirrored
    batch_size: int = at_least(64, 1)
    iterations: int = at_least(3000, 1)
    val_every: int = at_least(500, 1)
    log_every: int = at_least(100, 1)
    val_max_samples: int = at_least(2000, 0)
    workers: int = at_least(0, 0)
    seed: int = at_least(0, 0)
    amp: bool = True
    device: str = one_of("auto", "auto", "cpu", "cuda")
    grad_clip: float = at_least(0.0, 0)
    max_minutes: float = at_least(0.0, 0)
    ema_decay: float = ranged(0.0, 0, 1, hi_open=True)  # > 0: validate and save the weights' moving average (training/loop.py)
    train_split: str = "train"
    val_split: str = "val"  # best.pt is selected here; never "test" (only evaluate reads test)
    loss: str = one_of("euclidean", "euclidean", "l1")  # euclidean (the paper's) | l1
    gated: bool = False  # affordance: state logits beside the 13 regressions (driving/gates.py; beyond the paper)
    gate_weight: float = at_least(0.1, 0)  # gated: weight of the logits' cross-entropy in the loss
    focus: tuple[str, ...] = subset_of((), *NAMES)  # gated: indicators whose terms weigh focus_weight (driving/gates.py)
    focus_weight: float = at_least(1.0, 0)  # gated: weight of the focus indicators' regression and state terms
    select_by: str = one_of("mae", "mae", "table1")  # best.pt: val MAE over all outputs | Table 1's mean ratio to the paper
    colour_jitter: float = ranged(0.0, 0, 1, hi_open=True)  # train: brightness, contrast, saturation ×U[1 − a, 1 + a] per frame (driving/appearance.py)
    channel_shuffle: float = fraction(0.0)  # train: probability of a random RGB permutation per frame
    init_from: str = ""  # a checkpoint (zoo:NAME, or a path relative to this config's folder) whose weights start the run
    widen: bool = False  # init_from is a narrower small net: its channels copied up to this width, its function kept (driving/widen.py)
    boundary_weight: float = positive(1.0)  # affordance: frames near a state step (driving/sampling.py) drawn this many times as often
    boundary_band_m: float = positive(0.15)  # ... within this distance (m) of the 0.6 / 1.2 m steps


LOSSES = {"euclidean": euclidean_loss, "l1": l1_loss}


def _init_weights(net: torch.nn.Module, cfg: AffordanceTrainConfig, config_path: str | Path) -> None:
    """Load ``cfg.init_from``'s weights into ``net`` (same kind and tensors, else :class:`BadInput`;
    with ``widen`` a narrower small net's, widened first); the run itself starts at iteration 0 with a
    fresh optimiser."""
    src = cfg.init_from if is_zoo_name(cfg.init_from) else Path(config_path).resolve().parent / cfg.init_from
    ckpt = load_checkpoint(src)
    fresh = "gate." if cfg.gated else ""  # a plain net's weights start a gated one; its gate starts afresh
    try:
        state = _widened(ckpt, net, cfg) if cfg.widen else ckpt["model"]
        check_resumable(Path(str(src)), {**ckpt, "model": state}, cfg.kind, net,
                        advice="model, width, input_scale, gated", fresh=fresh)
    except BadInput as err:  # named by the config that asked for it
        raise BadInput(config_path, f"init_from {err}") from None
    missing = net.load_state_dict(state, strict=not fresh).missing_keys
    log.info("weights from %s (its iteration %s)%s", cfg.init_from, ckpt.get("iteration"),
             f"; new: {', '.join(missing)}" if missing else "")


def _widened(ckpt: dict[str, Any], net: torch.nn.Module, cfg: AffordanceTrainConfig) -> dict[str, torch.Tensor]:
    """``ckpt``'s narrower small net widened to ``net`` (:func:`~kitti_affordance.driving.widen.widen_state`,
    noise seeded by ``cfg.seed``); :class:`BadInput` naming the checkpoint when it is not such a net."""
    theirs = ckpt.get("model_spec") or {}
    if cfg.model != "small" or theirs.get("model") != "small" or theirs.get("width", 1.0) > cfg.width:
        raise BadInput(cfg.init_from, f"widen needs a small net no wider than this run's ({cfg.width}); "
                                      f"it holds {theirs.get('model')!r} of width {theirs.get('width')}")
    try:
        return widen_state(ckpt["model"], net, seed=cfg.seed)
    except (KeyError, ValueError) as err:
        raise BadInput(cfg.init_from, f"widen: {err}") from None


def _metric(cfg: AffordanceTrainConfig):
    """The validation score that selects ``best.pt`` (lower is better): reflex — steering MAE (rad);
    affordance — the MAE over all samples and all but ``angle`` (m), or with ``select_by: table1``
    :func:`~kitti_affordance.eval.table1.paper_ratio` (Table 1's scoring, ÷ the paper's row)."""
    decode = decode_gated if cfg.gated else denormalise

    def metric(outputs: torch.Tensor, targets: torch.Tensor) -> float:
        o, t = outputs.float().cpu().numpy(), targets.float().cpu().numpy()
        if cfg.kind == "reflex":
            return float(np.abs(unit_to_steer(o) - unit_to_steer(t)).mean())
        if cfg.select_by == "table1":
            return paper_ratio(decode(o), decode(t))
        return float(np.abs(decode(o) - decode(t))[:, 1:].mean())  # m, all but angle
    return metric


def _loss(cfg: AffordanceTrainConfig):
    """The training loss of ``cfg``: the paper's Euclidean or the absolute one, gated or not."""
    if cfg.gated:
        return GatedLoss(cfg.loss, cfg.gate_weight, focus=cfg.focus, focus_weight=cfg.focus_weight)
    return LOSSES[cfg.loss]


def _augment(cfg: AffordanceTrainConfig):
    """The training batches' appearance augmentation of ``cfg`` (None when both knobs are 0)."""
    if cfg.colour_jitter == 0 and cfg.channel_shuffle == 0:
        return None

    def augment(images: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        return jitter_appearance(images, cfg.colour_jitter, cfg.channel_shuffle, generator)
    return augment


def train_affordance(config_path: str | Path, data_root: str | Path, work_dir: str | Path,
                     resume: bool = False) -> dict[str, Any]:
    """Train the net of the config's ``kind`` (affordance or reflex) on collected set ``data_root``."""
    cfg = load_config(config_path, AffordanceTrainConfig)
    if cfg.kind not in ("affordance", "reflex"):
        raise BadInput(config_path, f"kind must be affordance or reflex here, got {cfg.kind!r}")
    if "test" in (cfg.train_split, cfg.val_split):
        raise BadInput(config_path, "train_split / val_split may not be 'test': only evaluate reads the test roads")
    if cfg.gated and cfg.kind != "affordance":
        raise BadInput(config_path, "gated applies to kind affordance only")
    if cfg.focus and cfg.focus_weight != 1.0 and not cfg.gated:
        raise BadInput(config_path, "focus applies to gated nets only (gated: true)")
    if cfg.boundary_weight != 1.0 and cfg.kind != "affordance":
        raise BadInput(config_path, "boundary_weight applies to kind affordance only")
    if cfg.widen and not cfg.init_from:
        raise BadInput(config_path, "widen needs init_from (the narrower net to widen)")
    train_ds = DrivingSamples(data_root, cfg.kind, cfg.train_split, mirror=cfg.mirror, gated=cfg.gated)
    val_ds = DrivingSamples(data_root, cfg.kind, cfg.val_split, gated=cfg.gated)
    if len(train_ds) == 0:
        raise BadInput(data_root, f"no samples in split {cfg.train_split!r}")
    spec = AffordanceSpec(task=cfg.kind, model=cfg.model, width=cfg.width, dropout=cfg.dropout,
                          input_scale=cfg.input_scale, gated=cfg.gated)
    try:
        net = build_affordance_net(spec)
    except ValueError as err:
        raise BadInput(config_path, str(err)) from None
    if cfg.init_from:
        _init_weights(net, cfg, config_path)
    log.info("%s net (%s, %.2fM parameters): %d training (split %s), %d validation samples (split %s, "
             "selects best.pt)", cfg.kind, cfg.model, sum(p.numel() for p in net.parameters()) / 1e6,
             len(train_ds), cfg.train_split, len(val_ds), cfg.val_split)
    return fit(cfg, net, train_ds, val_ds if len(val_ds) else None, _loss(cfg), work_dir,
               resume=resume, val_metric=_metric(cfg), model_spec=spec_dict(spec),
               meta={"task": cfg.kind, "data": str(Path(data_root).resolve())}, config_path=config_path,
               augment=_augment(cfg), sample_weights=_sample_weights(cfg, train_ds))


def _sample_weights(cfg: AffordanceTrainConfig, train_ds: DrivingSamples) -> np.ndarray | None:
    """Each training item's draw weight (a mirrored item weighs as its frame: the nearest marking's
    distance is the same in the flipped image), or None at ``boundary_weight`` 1."""
    if cfg.boundary_weight == 1.0:
        return None
    w = boundary_weights(train_ds.physical, cfg.boundary_weight, cfg.boundary_band_m)
    log.info("boundary_weight %.1f: %.1f %% of the training frames lie within %.2f m of a state step",
             cfg.boundary_weight, 100 * np.mean(w != 1.0), cfg.boundary_band_m)
    return np.tile(w, len(train_ds) // len(w))
