"""Training of the near- and far-range nets (SPEC §2 targets) through the shared loop.

:class:`TrainConfig` is ``configs/near*.yaml`` / ``configs/far*.yaml``; :func:`train_range` builds
the net of its ``model`` field and runs :func:`kitti_affordance.training.loop.fit` on the
prepared set's ``train_split``, selecting ``best.pt`` on ``val_split`` by the decoded MAE (m).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch

from kitti_affordance.core.config import at_least, load_config, one_of, positive, ranged
from kitti_affordance.core.errors import BadInput
from kitti_affordance.training.loop import euclidean_loss, fit

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TrainConfig:
    """Settings of ``train`` for the range nets (``configs/near.yaml``, ``configs/far.yaml``).

    ``fit`` reads only the loop fields (optimizer … val_split); another kind of net may pass any
    frozen dataclass that has them.
    """

    kind: str = one_of("near", "near", "far")  # near | far here; other kinds are dispatched by cli/train.py
    model: str = one_of("small", "paper", "small", "resnet18")  # paper | small | resnet18 (kitti_affordance.ranging.nets)
    width: float = positive(1.0)  # channel multiplier of the small net
    input_scale: float = positive(1.0)  # resize factor applied to the 497×150 input inside the net
    dropout: float = ranged(0.5, 0, 1, hi_open=True)
    weights: str | None = None     # optional state dict on disk to start from
    optimizer: str = one_of("sgd", "sgd", "adam")  # sgd | adam
    lr: float = positive(0.01)
    momentum: float = ranged(0.9, 0, 1, hi_open=True)
    weight_decay: float = at_least(0.0005, 0)
    lr_schedule: str = one_of("step", "constant", "step", "cosine")  # constant | step | cosine
    lr_step: int = at_least(20000, 1)  # step schedule: multiply by lr_gamma every lr_step iterations
    lr_gamma: float = ranged(0.1, 0, 1, lo_open=True)
    warmup_iterations: int = at_least(0, 0)  # linear warm-up from lr/10
    batch_size: int = at_least(64, 1)  # global batch (split over the DDP ranks)
    iterations: int = at_least(50000, 1)
    val_every: int = at_least(1000, 1)
    log_every: int = at_least(100, 1)
    val_max_samples: int = at_least(0, 0)  # 0: the whole validation split
    workers: int = at_least(2, 0)  # DataLoader worker processes (0: in the main process)
    seed: int = at_least(0, 0)
    amp: bool = True               # mixed precision, used only on CUDA
    device: str = one_of("auto", "auto", "cpu", "cuda")  # auto | cpu | cuda
    grad_clip: float = at_least(0.0, 0)  # 0: off
    max_minutes: float = at_least(0.0, 0)  # 0: no wall-clock limit; else stop (and save) after it
    ema_decay: float = ranged(0.0, 0, 1, hi_open=True)  # > 0: validate and save the weights' moving average (training/loop.py)
    train_split: str = "train"
    val_split: str = "val"



def range_val_metric(range_name: str) -> Callable[[torch.Tensor, torch.Tensor], float]:
    """Validation metric of a range net: MAE over the 6 outputs in metres (decoded)."""
    from kitti_affordance.ranging.normalise import decode

    def metric(outputs: torch.Tensor, targets: torch.Tensor) -> float:
        return float((decode(outputs, range_name) - decode(targets, range_name)).abs().mean())

    return metric


def train_range(config_path: str | Path, data_root: str | Path, work_dir: str | Path,
                resume: bool = False, progress: bool = True, **overrides: Any) -> dict[str, Any]:
    """Train the near- or far-range net (``kind`` of the config) on prepared set ``data_root``."""
    from kitti_affordance.ranging.datasets import RangeSamples
    from kitti_affordance.ranging.nets import MODEL_KINDS, ModelSpec, build_model
    from kitti_affordance.ranging.samples import read_meta, selection_split
    from kitti_affordance.ranging.targets import RANGES

    cfg = load_config(config_path, TrainConfig, **overrides)
    if cfg.kind not in RANGES:
        raise BadInput(config_path, f"kind must be one of {', '.join(RANGES)} here, got {cfg.kind!r}")
    if cfg.model not in MODEL_KINDS:
        raise BadInput(config_path, f"model must be one of {', '.join(MODEL_KINDS)}, got {cfg.model!r}")
    meta = read_meta(data_root)
    train_ds = RangeSamples(data_root, cfg.kind, cfg.train_split)
    if "test" in (cfg.train_split, cfg.val_split):
        raise BadInput(config_path, "train_split / val_split may not be 'test': only evaluate reads the test split")
    val_ds = None
    sel = selection_split(meta, cfg.val_split)
    if sel is not None:
        val_ds = RangeSamples(data_root, cfg.kind, sel, unaugmented=True)
        log.warning("training on split %s, selecting best.pt on split %s (test is the evaluation split)",
                    cfg.train_split, sel)
    else:
        log.warning("training on split %s; no selection split (%r is missing or is the evaluation split "
                    "of this set): best.pt = last.pt", cfg.train_split, cfg.val_split)
    spec = ModelSpec(kind=cfg.model, width=cfg.width, input_scale=cfg.input_scale, dropout=cfg.dropout)
    torch.manual_seed(cfg.seed)  # the initial weights are a function of the seed
    model = build_model(spec, weights=cfg.weights)
    log.info("%s net (%s, %.2fM parameters): %d training samples, %d validation samples", cfg.kind, cfg.model,
             sum(p.numel() for p in model.parameters()) / 1e6, len(train_ds), 0 if val_ds is None else len(val_ds))
    return fit(cfg, model, train_ds, val_ds, euclidean_loss, work_dir, resume=resume,
               val_metric=range_val_metric(cfg.kind), model_spec=spec.to_dict(),
               meta={"range": cfg.kind, "data": str(Path(data_root).resolve())},
               config_path=config_path, progress=progress)

