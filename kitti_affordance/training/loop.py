"""The training loop shared by both halves: :func:`fit` over a model + dataset + loss.

``fit`` runs a fixed number of iterations of mini-batch SGD/Adam, on CUDA with mixed precision
when present, under ``torchrun`` with DistributedDataParallel (NCCL on GPUs, gloo on CPU),
validates every ``val_every`` iterations, and writes into the work folder (rank 0 only):
``last.pt`` / ``best.pt`` (atomic; model, optimiser and RNG state, the config as a plain dict:
loadable with ``torch.load(..., weights_only=True)``), ``log.csv`` (iteration, loss, val_mae,
lr), ``speed.csv`` (iteration, images_per_s: the only timings, kept apart so that the same seed,
data and command give the same bytes of the checkpoints and ``log.csv``), the same scalars as
TensorBoard events beside them (``events.out.tfevents.*``: ``tensorboard --logdir W``; wall
times inside, so not part of the byte check), ``loss_curve.png`` and ``report.json``. Data order
is a function of ``(seed, iteration)`` only, so ``--resume`` continues the very run that was stopped.

With ``ema_decay`` d > 0 the loop also keeps an exponential moving average of the weights
(``torch.optim.swa_utils.AveragedModel``, buffers such as BatchNorm's running statistics
included; integer buffers, its batch counts, are copied): ``e_1 = w_1``,
``e_t = d·e_{t−1} + (1 − d)·w_t`` over the weights ``w_t`` after step ``t``. Validation scores ``e`` and the checkpoints' ``model`` holds ``e`` (what ``evaluate``,
``drive`` and ``init_from`` load); the trained weights ``w`` are kept as ``train_model`` with
``ema_n_averaged``, so ``--resume`` continues both. The average never feeds back into training:
the ``w_t`` are those of the same run without it.
"""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch
import torch.distributed as dist
from torch import nn
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn
from torch.utils.data import DataLoader, Dataset, Sampler, Subset

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import atomic_path, write_csv, write_report
from kitti_affordance.training.checkpoints import CHECKPOINT_FORMAT, check_resumable, load_checkpoint, save_checkpoint

log = logging.getLogger(__name__)

LOG_COLUMNS = ("iteration", "loss", "val_mae", "lr")
SPEED_COLUMNS = ("iteration", "images_per_s")


class LossNotFinite(BadInput):
    """The training loss became NaN or infinite: the run stops (last good checkpoint kept)."""


# ----------------------------------------------------------------------------- pieces
def euclidean_loss(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Caffe's Euclidean loss: ``1/(2N) Σ_n ||pred_n − target_n||²``."""
    return 0.5 * (pred.float() - target.float()).pow(2).sum(dim=1).mean()


def l1_loss(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Absolute loss ``1/N Σ_n ||pred_n − target_n||₁``: its minimiser is each output's
    conditional median, where the Euclidean loss's is the mean (which mixes an uncertain
    indicator's active values with its sentinel)."""
    return nn.functional.l1_loss(pred.float(), target.float(), reduction="none").sum(dim=1).mean()


def lr_at(cfg: Any, iteration: int) -> float:
    """Learning rate of ``iteration`` (0-based) under ``cfg``'s schedule and warm-up."""
    if cfg.lr_schedule == "constant":
        lr = cfg.lr
    elif cfg.lr_schedule == "step":
        lr = cfg.lr * cfg.lr_gamma ** (iteration // max(1, cfg.lr_step))
    elif cfg.lr_schedule == "cosine":
        lr = 0.5 * cfg.lr * (1.0 + math.cos(math.pi * min(iteration, cfg.iterations) / max(1, cfg.iterations)))
    else:
        raise ValueError(f"unknown lr_schedule {cfg.lr_schedule!r}")
    if iteration < cfg.warmup_iterations:
        lr *= 0.1 + 0.9 * iteration / cfg.warmup_iterations
    return lr


def _probabilities(weights: np.ndarray, n: int) -> np.ndarray:
    """Sampling weights (``n``,) → probabilities; refuses a wrong length, a negative or non-finite
    weight, or an all-zero vector."""
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (n,):
        raise ValueError(f"sample weights: {w.shape[0] if w.ndim == 1 else w.shape} for {n} samples")
    if not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
        raise ValueError("sample weights must be finite, non-negative and not all zero")
    return w / w.sum()


class IterationBatches(Sampler[list[int]]):
    """Endless mini-batches of sample indices from iteration ``start`` on.

    Epoch ``e`` is the permutation drawn with seed ``seed + e``; rank ``r`` of ``world`` takes
    every ``world``-th index of it, in batches of ``batch`` (the incomplete tail is dropped).
    With ``weights`` (``n`` non-negative floats) an epoch is instead ``n`` indices drawn with
    replacement, index ``j`` with probability ``weights[j] / Σ weights``, from the same seed.
    The batch of iteration ``i`` depends only on ``(seed, i, rank, world, n, weights)``.
    """

    def __init__(self, n: int, batch: int, seed: int, start: int = 0, rank: int = 0, world: int = 1,
                 weights: np.ndarray | None = None) -> None:
        if n <= 0:
            raise ValueError("empty dataset")
        self.n, self.batch, self.seed, self.start, self.rank, self.world = n, batch, seed, start, rank, world
        self.p = None if weights is None else _probabilities(weights, n)
        shard = len(range(rank, n, world))
        self.per_epoch = max(1, shard // batch)

    def _epoch(self, e: int) -> np.ndarray:
        rng = np.random.default_rng(self.seed + e)
        drawn = rng.permutation(self.n) if self.p is None else rng.choice(self.n, size=self.n, p=self.p)
        perm = drawn[self.rank::self.world]
        if len(perm) < self.batch:  # tiny sets: repeat the shard to fill one batch
            perm = np.resize(perm, self.batch)
        return perm

    def __iter__(self) -> Iterator[list[int]]:
        e, k = divmod(self.start, self.per_epoch)
        while True:
            perm = self._epoch(e)
            for j in range(k, self.per_epoch):
                yield perm[j * self.batch:(j + 1) * self.batch].tolist()
            e, k = e + 1, 0

    def __len__(self) -> int:  # endless; DataLoader only needs it for len(), never called in fit
        return 2**62


@dataclass
class _Dist:
    rank: int = 0
    world: int = 1
    local_rank: int = 0

    @property
    def main(self) -> bool:
        return self.rank == 0


def _init_distributed(device_pref: str) -> tuple[_Dist, torch.device]:
    world = int(os.environ.get("WORLD_SIZE", "1"))
    cuda = torch.cuda.is_available() and device_pref in ("auto", "cuda")
    if device_pref == "cuda" and not torch.cuda.is_available():
        log.warning("device cuda requested but CUDA is not available: using the CPU")
    if world > 1:
        d = _Dist(int(os.environ["RANK"]), world, int(os.environ.get("LOCAL_RANK", "0")))
        if not dist.is_initialized():
            dist.init_process_group(backend="nccl" if cuda else "gloo")
        device = torch.device("cuda", d.local_rank) if cuda else torch.device("cpu")
        if cuda:
            torch.cuda.set_device(device)
        return d, device
    return _Dist(), torch.device("cuda") if cuda else torch.device("cpu")


def _plot_curve(path: Path, rows: list[dict[str, Any]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    df = pd.DataFrame(rows, columns=list(LOG_COLUMNS))
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(df["iteration"], df["loss"], color="tab:blue", label="train loss")
    ax.set_xlabel("iteration")
    ax.set_ylabel("train loss (Euclidean, normalised units)")
    if (df["loss"] > 0).all():
        ax.set_yscale("log")
    val = df.dropna(subset=["val_mae"])
    if len(val):
        ax2 = ax.twinx()
        ax2.plot(val["iteration"], val["val_mae"], "o-", color="tab:orange", label="val MAE")
        ax2.set_ylabel("validation MAE")
    ax.set_title("training")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=90)
    plt.close(fig)


def _tensorboard(work: Path, start: int) -> Any:
    """A SummaryWriter into ``work`` (beside log.csv); on --resume from ``start``, the stopped
    run's steps after ``start`` are dropped (as from log.csv) so the curve continues without a fold."""
    from torch.utils.tensorboard import SummaryWriter

    return SummaryWriter(log_dir=str(work), purge_step=start + 1 if start > 0 else None)


def _log_scalars(writer: Any, row: dict[str, Any]) -> None:
    """One log.csv row as TensorBoard scalars ``train/loss``, ``train/lr``, ``train/images_per_s``,
    ``val/mae`` (when validated), at step ``iteration``."""
    for tag, key in (("train/loss", "loss"), ("train/lr", "lr"), ("train/images_per_s", "images_per_s"),
                     ("val/mae", "val_mae")):
        if row.get(key) is not None:
            writer.add_scalar(tag, float(row[key]), int(row["iteration"]))
    writer.flush()


def _evaluate(model: nn.Module, ds: Dataset, batch: int, device: torch.device, amp: bool,
              metric: Callable[[torch.Tensor, torch.Tensor], float]) -> float:
    model.eval()
    outs, tgts = [], []
    loader = DataLoader(ds, batch_size=batch, shuffle=False, num_workers=0)
    with torch.inference_mode(), torch.autocast(device.type, enabled=amp):
        for x, y in loader:
            outs.append(model(x.to(device, non_blocking=True)).float().cpu())
            tgts.append(y.float())
    model.train()
    return float(metric(torch.cat(outs), torch.cat(tgts)))


def mean_abs_error(outputs: torch.Tensor, targets: torch.Tensor) -> float:
    """Mean absolute error over all outputs (the units of the targets)."""
    return float((outputs - targets).abs().mean())


# ----------------------------------------------------------------------------- the loop's steps
@dataclass
class _Run:
    """What one :func:`fit` call carries from step to step."""

    cfg: Any
    model: nn.Module
    net: nn.Module  # ``model``, or its DistributedDataParallel wrapper
    opt: torch.optim.Optimizer
    scaler: torch.amp.GradScaler
    d: _Dist
    device: torch.device
    use_amp: bool
    work: Path
    config_path: str | Path | None
    model_spec: dict[str, Any]
    meta: dict[str, Any]
    start: int = 0
    it: int = 0
    best_val: float = math.inf
    rows: list[dict[str, Any]] = field(default_factory=list)
    speed: list[dict[str, Any]] = field(default_factory=list)
    per_rank: int = 1
    tb: Any = None  # rank 0's TensorBoard SummaryWriter while training
    ema: AveragedModel | None = None  # the weights' moving average (cfg.ema_decay > 0)
    sample_weights: np.ndarray | None = None  # per training sample: drawn in proportion (IterationBatches)

    @property
    def scored(self) -> nn.Module:
        """The net that validation scores and ``model`` in the checkpoints holds: the average if kept."""
        return self.model if self.ema is None else self.ema.module

    @property
    def last_path(self) -> Path:
        return self.work / "last.pt"

    @property
    def best_path(self) -> Path:
        return self.work / "best.pt"


def _check_work_dir(work: Path, d: _Dist, resume: bool) -> None:
    """Make the work folder; refuse to overwrite a run there without ``--resume``."""
    if d.main:
        work.mkdir(parents=True, exist_ok=True)
    if (work / "last.pt").exists() and not resume:
        raise BadInput(work, "already holds a training run (last.pt): pass --resume to continue it "
                             "or choose another --work-dir")


def _make_optimizer(cfg: Any, model: nn.Module, config_path: str | Path | None) -> torch.optim.Optimizer:
    """SGD with momentum or AdamW over ``model``'s parameters, at ``cfg.lr``."""
    if cfg.optimizer == "sgd":
        return torch.optim.SGD(model.parameters(), lr=cfg.lr, momentum=cfg.momentum, weight_decay=cfg.weight_decay)
    if cfg.optimizer == "adam":
        return torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    raise BadInput(config_path, f"optimizer must be sgd or adam, got {cfg.optimizer!r}")


def _read_rows(path: Path, upto: int) -> list[dict[str, Any]]:
    """The rows of a CSV log up to iteration ``upto`` (none when the file is absent)."""
    if not path.exists():
        return []
    old = pd.read_csv(path)
    return [dict(r) for r in old[old["iteration"] <= upto].to_dict("records")]


def _resume_state(run: _Run, resume: bool) -> None:
    """Load ``last.pt`` into ``run`` (weights, optimiser, scaler, RNG, position, logs) when resuming
    and it exists; otherwise seed dropout per rank for a fresh run."""
    cfg, d = run.cfg, run.d
    if not (resume and run.last_path.exists()):
        if resume:
            log.info("--resume: no %s yet, starting afresh", run.last_path)
        else:
            torch.manual_seed(cfg.seed + d.rank)  # dropout differs per rank; weights come from rank 0
        return
    ckpt = load_checkpoint(run.last_path)
    check_resumable(run.last_path, ckpt, cfg.kind, run.model)
    _load_weights(run, ckpt)
    run.opt.load_state_dict(ckpt["optimizer"])
    if ckpt.get("scaler"):
        run.scaler.load_state_dict(ckpt["scaler"])
    run.start = run.it = int(ckpt["iteration"])
    run.best_val = float(ckpt["best_val"]) if ckpt.get("best_val") is not None else math.inf
    torch.set_rng_state(ckpt["torch_rng"][d.rank % len(ckpt["torch_rng"])])
    run.rows = _read_rows(run.work / "log.csv", run.start)
    run.speed = _read_rows(run.work / "speed.csv", run.start)
    if ckpt.get("config") != asdict(cfg):
        log.warning("the config differs from the checkpoint's; continuing with the new one")
    log.info("resuming from %s at iteration %d", run.last_path, run.start)


def _make_ema(cfg: Any, model: nn.Module) -> AveragedModel | None:
    """The moving average of ``model``'s weights and buffers at decay ``cfg.ema_decay`` (None when 0)."""
    decay = float(cfg.ema_decay)
    if decay <= 0:
        return None
    return AveragedModel(model, multi_avg_fn=get_ema_multi_avg_fn(decay), use_buffers=True)


def _update_average(ema: AveragedModel, model: nn.Module) -> None:
    """One step of the moving average; integer buffers (BatchNorm's batch counts) are copied, not averaged."""
    ema.update_parameters(model)
    with torch.no_grad():
        for avg, now in zip(ema.module.buffers(), model.buffers()):
            if not avg.is_floating_point():
                avg.copy_(now)


def _load_weights(run: _Run, ckpt: dict[str, Any]) -> None:
    """Resume's weights: the trained ones (``train_model`` when the run kept an average, else
    ``model``) into ``run.model``, and the average into ``run.ema`` (when the checkpoint has none,
    a warning, and the average starts afresh from the next step's weights)."""
    trained = ckpt.get("train_model", ckpt["model"])
    run.model.load_state_dict(trained)
    if run.ema is None:
        if "train_model" in ckpt:
            log.warning("ema_decay is 0 now: the checkpoint's weight average is dropped, training goes on from "
                        "its trained weights")
        return
    if "train_model" not in ckpt:
        log.warning("ema_decay > 0 now but the checkpoint kept no average: it starts from the next step")
        return
    run.ema.module.load_state_dict(ckpt["model"])
    run.ema.n_averaged.fill_(int(ckpt["ema_n_averaged"]))


def _train_loader(run: _Run, train_ds: Dataset) -> DataLoader:
    """Endless loader of this rank's batches from iteration ``run.start`` on (see :class:`IterationBatches`)."""
    cfg, d = run.cfg, run.d
    run.per_rank = max(1, cfg.batch_size // d.world)
    sampler = IterationBatches(len(train_ds), run.per_rank, cfg.seed, start=run.start, rank=d.rank, world=d.world,
                               weights=run.sample_weights)
    # the loader's own generator keeps worker seeding off the global RNG (exact --resume)
    return DataLoader(train_ds, batch_sampler=sampler, num_workers=cfg.workers,
                      generator=torch.Generator().manual_seed(cfg.seed + 1000 * d.rank + run.start),
                      pin_memory=run.device.type == "cuda", persistent_workers=cfg.workers > 0,
                      prefetch_factor=4 if cfg.workers > 0 else None)


def _val_subset(cfg: Any, val_ds: Dataset | None) -> Dataset | None:
    """At most ``cfg.val_max_samples`` evenly spaced validation samples (0: all)."""
    if val_ds is not None and cfg.val_max_samples and len(val_ds) > cfg.val_max_samples:
        return Subset(val_ds, np.linspace(0, len(val_ds) - 1, cfg.val_max_samples).astype(int).tolist())
    return val_ds


def batch_generator(seed: int, iteration: int, rank: int = 0) -> torch.Generator:
    """The CPU generator of the augmentation draws of ``iteration``'s batch on ``rank``: a function
    of the three only."""
    return torch.Generator().manual_seed(int(np.random.SeedSequence([seed, iteration, rank]).generate_state(1)[0]))


def _train_step(run: _Run, x: torch.Tensor, y: torch.Tensor,
                loss_fn: Callable[[torch.Tensor, torch.Tensor], torch.Tensor]) -> tuple[float, float]:
    """One optimiser step on batch ``(x, y)`` at iteration ``run.it``; returns (mean loss over ranks, lr)."""
    cfg = run.cfg
    x, y = x.to(run.device, non_blocking=True), y.to(run.device, non_blocking=True)
    lr = lr_at(cfg, run.it)
    for g in run.opt.param_groups:
        g["lr"] = lr
    with torch.autocast(run.device.type, enabled=run.use_amp):
        out = run.net(x)
    loss = loss_fn(out.float(), y)
    run.opt.zero_grad(set_to_none=True)
    run.scaler.scale(loss).backward()
    if cfg.grad_clip > 0:
        run.scaler.unscale_(run.opt)
        nn.utils.clip_grad_norm_(run.model.parameters(), cfg.grad_clip)
    run.scaler.step(run.opt)
    run.scaler.update()
    if run.ema is not None:
        _update_average(run.ema, run.model)
    loss_val = loss.detach()
    if run.d.world > 1:
        dist.all_reduce(loss_val)
        loss_val = loss_val / run.d.world
    loss_f = float(loss_val)
    if not math.isfinite(loss_f):
        raise LossNotFinite(run.config_path, f"training loss became {loss_f} at iteration {run.it + 1} "
                                             f"(lr {lr:g}); stopped; last good checkpoint: "
                                             f"{run.last_path if run.last_path.exists() else 'none'}. "
                                             "Try a lower lr or grad_clip")
    return loss_f, lr


def _checkpoint_state(run: _Run, val: float | None) -> dict[str, Any]:
    """The checkpoint dict of iteration ``run.it`` (every rank takes part in the RNG gather)."""
    rng = [torch.get_rng_state()]
    if run.d.world > 1:
        gathered: list[Any] = [None] * run.d.world
        dist.all_gather_object(gathered, rng[0])
        rng = gathered
    state = {"format": CHECKPOINT_FORMAT, "kind": run.cfg.kind, "iteration": run.it,
            "model": _cpu_state(run.scored),
            "optimizer": run.opt.state_dict(), "scaler": run.scaler.state_dict() if run.use_amp else {},
            "torch_rng": rng, "config": asdict(run.cfg), "model_spec": dict(run.model_spec),
            "meta": dict(run.meta), "best_val": None if math.isinf(run.best_val) else run.best_val,
            "val": val, "world_size": run.d.world}
    if run.ema is not None:
        state["train_model"] = _cpu_state(run.model)
        state["ema_n_averaged"] = int(run.ema.n_averaged)
    return state


def _cpu_state(model: nn.Module) -> dict[str, torch.Tensor]:
    """``model``'s state dict, detached, on the CPU."""
    return {k: v.detach().cpu() for k, v in model.state_dict().items()}


def _validate_and_checkpoint(run: _Run, val_ds: Dataset | None,
                             val_metric: Callable[[torch.Tensor, torch.Tensor], float]) -> float | None:
    """Score the validation set (rank 0), write ``last.pt`` and, when it improved, ``best.pt``."""
    val = None
    if val_ds is not None and len(val_ds) > 0 and run.d.main:
        val = _evaluate(run.scored, val_ds, run.per_rank, run.device, run.use_amp, val_metric)
    improved = val is None or val < run.best_val
    if val is not None and improved:
        run.best_val = val
    state = _checkpoint_state(run, val)
    if run.d.main:
        save_checkpoint(run.last_path, state)
        if improved:
            save_checkpoint(run.best_path, state)
    return val


def _write_logs(run: _Run, loss: float, val: float | None, lr: float, images_per_s: float | None,
                plot: bool) -> None:
    """Append one row to ``log.csv`` and ``speed.csv`` (rank 0 writes them, and the curve when ``plot``)."""
    run.rows.append({"iteration": run.it, "loss": loss, "val_mae": val, "lr": lr})
    run.speed.append({"iteration": run.it, "images_per_s": images_per_s})
    if not run.d.main:
        return
    write_csv(run.work / "log.csv", pd.DataFrame(run.rows, columns=list(LOG_COLUMNS)))
    write_csv(run.work / "speed.csv", pd.DataFrame(run.speed, columns=list(SPEED_COLUMNS)))
    _log_scalars(run.tb, {**run.rows[-1], "images_per_s": images_per_s})
    if plot:
        _plot_curve(run.work / "loss_curve.png", run.rows)
    log.debug("it %d loss %.5g val %s lr %g %.1f img/s", run.it, loss, val, lr, images_per_s or 0)


def _any_rank(run: _Run, flag: bool) -> bool:
    """Whether ``flag`` holds on any rank."""
    if run.d.world == 1:
        return flag
    t = torch.tensor([1.0 if flag else 0.0])
    dist.all_reduce(t)
    return bool(t.item() > 0)


def _summary(run: _Run, stop_reason: str, train_ds: Dataset, val_ds: Dataset | None,
             t_start: float) -> dict[str, Any]:
    """The ``report.json`` of a :func:`fit` call."""
    cfg, work = run.cfg, run.work
    has_val = val_ds is not None and len(val_ds) > 0
    return {
        "command": "train",
        "inputs": {"config": None if run.config_path is None else str(run.config_path),
                   "data": None if run.meta.get("data") is None else str(run.meta["data"]),
                   "resumed_from": str(work / "last.pt") if run.start > 0 else None},
        "outputs": [str(work / n) for n in ("last.pt", "best.pt", "log.csv", "speed.csv", "loss_curve.png")],
        "did": f"iterations {run.start} → {run.it} ({stop_reason})",
        "kind": cfg.kind, "config": asdict(cfg),
        "config_path": None if run.config_path is None else str(run.config_path), "iterations_from": run.start,
        "iterations_to": run.it, "stopped": stop_reason,
        "best_val_mae": None if math.isinf(run.best_val) else run.best_val,
        "train_samples": len(train_ds), "val_samples": len(val_ds) if val_ds is not None else 0,
        "device": str(run.device), "world_size": run.d.world, "amp": run.use_amp,
        "skipped": [] if has_val else [{"what": "validation", "reason": "no validation samples: best.pt = last"}],
        "meta": dict(run.meta), "seconds": round(time.time() - t_start, 3),
    }


# ----------------------------------------------------------------------------- the loop
def fit(cfg: Any, model: nn.Module, train_ds: Dataset, val_ds: Dataset | None,
        loss_fn: Callable[[torch.Tensor, torch.Tensor], torch.Tensor], work_dir: str | Path, *,
        resume: bool = False, val_metric: Callable[[torch.Tensor, torch.Tensor], float] = mean_abs_error,
        model_spec: dict[str, Any] | None = None, meta: dict[str, Any] | None = None,
        config_path: str | Path | None = None, progress: bool = True,
        augment: Callable[[torch.Tensor, torch.Generator], torch.Tensor] | None = None,
        sample_weights: np.ndarray | None = None) -> dict[str, Any]:
    """Train ``model`` on ``train_ds`` (items ``(input, target)``) for ``cfg.iterations``.

    ``val_metric(outputs, targets)`` scores the whole ``val_ds`` (lower is better) and picks
    ``best.pt``; ``model_spec`` and ``meta`` (plain dicts) are stored in the checkpoints so the
    net can be rebuilt. ``augment(inputs, generator)``, when given, transforms each training batch
    before the step, drawing from a generator seeded by ``(seed, iteration, rank)`` only (so
    ``--resume`` stays exact and the global RNG, dropout's, is untouched). ``sample_weights``
    (one per training sample), when given, draws each epoch's samples in proportion to them, with
    replacement (:class:`IterationBatches`). Returns the summary also written to ``report.json``.
    """
    t_start = time.time()
    work = Path(work_dir)
    d, device = _init_distributed(cfg.device)
    _check_work_dir(work, d, resume)
    torch.manual_seed(cfg.seed)
    model.to(device)
    use_amp = bool(cfg.amp) and device.type == "cuda"
    run = _Run(cfg, model, model, _make_optimizer(cfg, model, config_path),
               torch.amp.GradScaler("cuda", enabled=use_amp), d, device, use_amp, work, config_path,
               dict(model_spec or {}), dict(meta or {}), ema=_make_ema(cfg, model), sample_weights=sample_weights)
    _resume_state(run, resume)
    if d.world > 1:
        run.net = nn.parallel.DistributedDataParallel(model, device_ids=[device.index] if device.type == "cuda" else None)
    loader = _train_loader(run, train_ds)
    val_ds = _val_subset(cfg, val_ds)
    stop_reason = _train(run, loader, loss_fn, val_ds, val_metric, t_start, progress, augment)
    summary = _summary(run, stop_reason, train_ds, val_ds, t_start)
    if d.main:
        write_report(work, summary)
    if d.world > 1:
        dist.barrier()
    return summary


def _train(run: _Run, loader: DataLoader, loss_fn: Callable[[torch.Tensor, torch.Tensor], torch.Tensor],
           val_ds: Dataset | None, val_metric: Callable[[torch.Tensor, torch.Tensor], float],
           t_start: float, progress: bool,
           augment: Callable[[torch.Tensor, torch.Generator], torch.Tensor] | None = None) -> str:
    """Iterate from ``run.it`` to ``cfg.iterations`` (or the time limit); log, validate and
    checkpoint on the way; return why it stopped."""
    cfg = run.cfg
    run.net.train()
    t_log, n_log, loss_sum, loss_n = time.perf_counter(), 0, 0.0, 0
    bar = None
    if run.d.main and progress:
        from kitti_affordance.core.progress import progress_bar

        bar = progress_bar(total=cfg.iterations, initial=run.start, desc=f"train {cfg.kind}", unit="it")
    data_iter = iter(loader)
    run.tb = _tensorboard(run.work, run.start) if run.d.main else None
    deadline = t_start + cfg.max_minutes * 60 if cfg.max_minutes > 0 else math.inf
    try:
        while run.it < cfg.iterations:
            x, y = next(data_iter)
            if augment is not None:
                x = augment(x, batch_generator(cfg.seed, run.it, run.d.rank))
            loss_f, lr = _train_step(run, x, y, loss_fn)
            run.it += 1
            loss_sum, loss_n, n_log = loss_sum + loss_f, loss_n + 1, n_log + run.per_rank * run.d.world
            if bar is not None:
                bar.update()
            is_val = run.it % cfg.val_every == 0 or run.it == cfg.iterations
            out_of_time = time.time() > deadline
            if not (run.it % cfg.log_every == 0 or is_val or out_of_time):
                continue
            dt = time.perf_counter() - t_log
            val = _validate_and_checkpoint(run, val_ds, val_metric) if is_val or out_of_time else None
            _write_logs(run, loss_sum / max(1, loss_n), val, lr, n_log / dt if dt > 0 else None,
                        plot=is_val or out_of_time)
            if bar is not None:
                bar.set_postfix(loss=f"{run.rows[-1]['loss']:.4g}", val="-" if val is None else f"{val:.3g}")
            t_log, n_log, loss_sum, loss_n = time.perf_counter(), 0, 0.0, 0
            if _any_rank(run, out_of_time):
                return f"max_minutes {cfg.max_minutes:g} reached"
    finally:
        if bar is not None:
            bar.close()
        if run.tb is not None:
            run.tb.close()
        del data_iter
    return "iterations done"
