"""Checkpoints of the training loop: one file format for every net of both halves.

A checkpoint is a plain dict saved with ``torch.save`` and read with ``weights_only=True``:
``format`` (:data:`CHECKPOINT_FORMAT`), ``kind`` (near | far | affordance | reflex), ``iteration``,
``model`` (state dict), ``optimizer``, ``scaler``, ``torch_rng``, ``config`` (plain dict),
``model_spec``, ``meta``, ``best_val``, ``val``, ``world_size``; a run with ``ema_decay`` > 0 adds
``train_model`` (the trained weights; ``model`` is then their moving average) and ``ema_n_averaged``.

The bytes are a function of the state alone: ``torch.save`` writes into memory (its zip names
its records after the file, so saving straight to a temporary file would put that random name
inside), then the bytes go to disk atomically (a full disk is :class:`BadInput` naming the file).
"""

from __future__ import annotations

import io
import pickle
from pathlib import Path
from typing import Any

import torch

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import read_input_bytes, write_bytes
from kitti_affordance.core.zoo import resolve

CHECKPOINT_FORMAT = 1

FOREIGN = ("refused: holds Python objects other than tensors and plain data "
           "(not a file this tool wrote; it is never unpickled)")


def checkpoint_bytes(state: dict[str, Any]) -> bytes:
    """The bytes ``torch.save`` writes for ``state`` (its zip's record folder is ``archive``)."""
    buf = io.BytesIO()
    torch.save(state, buf)
    return buf.getvalue()


def save_checkpoint(path: Path, state: dict[str, Any]) -> None:
    """``torch.save`` ``state`` to ``path`` atomically, the same bytes for the same state."""
    write_bytes(path, checkpoint_bytes(state))


def _short(err: BaseException) -> str:
    first = (str(err).strip().splitlines() or [""])[0]
    return f"{type(err).__name__}: {first[:120]}" if first else type(err).__name__


def torch_load_plain(path: str | Path, what: str = "checkpoint") -> Any:
    """``torch.load(path, weights_only=True)`` onto the CPU; a missing, unreadable or foreign file
    (a pickle of arbitrary objects) is one short :class:`BadInput` line naming it."""
    path = Path(path)
    raw = read_input_bytes(path, what)  # missing, a folder, no permission: BadInput naming it
    if not raw.startswith((b"PK", b"\x80")):  # neither torch.save's zip nor a pickle: empty or cut
        raise BadInput(path, f"not a readable {what} (empty, cut, or not a torch.save file)")
    try:
        return torch.load(io.BytesIO(raw), map_location="cpu", weights_only=True)
    except pickle.UnpicklingError:
        raise BadInput(path, f"{what} {FOREIGN}") from None
    except Exception as err:  # noqa: BLE001 - any unreadable file is bad input
        raise BadInput(path, f"not a readable {what} ({_short(err)})") from None


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    """A checkpoint written by :func:`fit`, loaded with ``weights_only=True`` onto the CPU."""
    path = resolve(path)  # zoo:<name>: the shipped file, its sha256 checked
    ckpt = torch_load_plain(path)
    if not isinstance(ckpt, dict) or "format" not in ckpt or "model" not in ckpt:
        raise BadInput(path, "not a kitti_affordance training checkpoint (a foreign file or bare state dict)")
    if ckpt["format"] != CHECKPOINT_FORMAT:
        raise BadInput(path, f"checkpoint format {ckpt['format']!r}, this version reads format {CHECKPOINT_FORMAT}")
    return ckpt


def mismatched_tensors(own: dict[str, torch.Tensor], theirs: dict[str, torch.Tensor]) -> list[str]:
    """Names of the tensors in which two state dicts differ: those only one has (sorted), else those
    of another shape; empty when they fit name for name and shape for shape."""
    return sorted(set(own) ^ set(theirs)) or [k for k in own if tuple(own[k].shape) != tuple(theirs[k].shape)]


def check_resumable(path: Path, ckpt: dict[str, Any], kind: str, model: torch.nn.Module,
                    advice: str = "choose another --work-dir", fresh: str = "") -> None:
    """:class:`BadInput` unless checkpoint ``ckpt`` (read from ``path``) is of ``kind`` and fits
    ``model``'s tensors name for name and shape for shape (``advice`` ends the message).
    ``fresh``: a name prefix (e.g. ``"gate."``) of the model's tensors that the checkpoint may
    lack (new layers, initialised afresh); load with ``strict=False`` then."""
    if ckpt.get("kind") != kind:
        raise BadInput(path, f"is a {ckpt.get('kind')!r} checkpoint; this run trains {kind!r} ({advice})")
    theirs = ckpt["model"]
    own = {k: v for k, v in model.state_dict().items() if not (fresh and k.startswith(fresh) and k not in theirs)}
    wrong = mismatched_tensors(own, theirs)
    if wrong:
        raise BadInput(path, f"is a {kind!r} checkpoint of another net shape ({len(wrong)} tensor(s) differ, "
                             f"e.g. {wrong[0]}); this run's config builds a different net ({advice})")


# what a shipped (zoo) checkpoint keeps: enough to rebuild and run the net, no optimiser state
WEIGHT_KEYS = ("format", "kind", "iteration", "model", "config", "model_spec", "meta", "best_val", "val",
               "world_size")


def export_weights(src: str | Path, dst: Path, spec_updates: dict[str, Any] | None = None) -> dict[str, Any]:
    """Write ``src``'s checkpoint to ``dst`` without the optimiser, scaler and RNG state (about a
    third of the size, still readable by :func:`load_checkpoint`), its ``model_spec`` updated by
    ``spec_updates`` (e.g. ``{"mirror_tta": True}``: the reading it ships with); returns what was kept."""
    ckpt = load_checkpoint(src)
    kept = {k: ckpt[k] for k in WEIGHT_KEYS if k in ckpt}
    if spec_updates:
        if not isinstance(kept.get("model_spec"), dict) or "task" not in kept["model_spec"]:
            raise BadInput(src, f"has no affordance / reflex model_spec to set {', '.join(spec_updates)} in")
        kept["model_spec"] = {**kept["model_spec"], **spec_updates}
    save_checkpoint(dst, kept)
    return kept
