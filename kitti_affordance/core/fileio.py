"""Atomic output files and the ``report.json`` every command writes.

Every output is first written to a temporary file in the same folder and then renamed over
its final name (``os.replace``), so a killed run never leaves a half-written file under a
final name; a rerun simply writes it again.
"""

from __future__ import annotations

import contextlib
import glob
import json
import logging
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
import pandas as pd

from kitti_affordance.core.errors import BadInput

log = logging.getLogger(__name__)

_UMASK = os.umask(0o022)
os.umask(_UMASK)


_TEMP_RE = re.compile(r"^\.(?P<name>.+)\.(?P<pid>\d+)\.[A-Za-z0-9_]+\.tmp(\.[A-Za-z0-9]+)?$")


def _pid_alive(pid: int) -> bool:
    """Whether process ``pid`` runs on this machine (a pid we may not signal counts as alive)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def write_error(path: str | Path, err: OSError) -> BadInput:
    """The one-line :class:`BadInput` for a failed write of output ``path`` (full disk, no permission…)."""
    why = (err.strerror or type(err).__name__).lower() if isinstance(err, OSError) else str(err)
    return BadInput(path, f"cannot write ({why})")


def remove_stale_temps(folder: str | Path, name: str | None = None, depth: int = 0) -> int:
    """Remove the temporary files of :func:`atomic_path` in ``folder`` (and its subfolders down to
    ``depth`` levels) whose writer process is gone (killed with -9, power loss); only those of
    output ``name`` when given. Returns how many."""
    folder = Path(folder)
    pattern = f".{glob.escape(name)}.*.tmp*" if name else ".*.tmp*"
    removed = 0
    try:
        found = list(folder.glob(pattern))
        subs = [p for p in folder.iterdir() if p.is_dir() and not p.is_symlink()] if depth > 0 else []
    except OSError:
        return 0
    for p in found:
        m = _TEMP_RE.match(p.name)
        if m is None or (name is not None and m["name"] != name) or _pid_alive(int(m["pid"])):
            continue
        with contextlib.suppress(OSError):
            p.unlink()
            removed += 1
            log.info("removed stale temporary file %s", p)
    return removed + sum(remove_stale_temps(sub, name, depth - 1) for sub in subs)


def _new_temp(path: Path) -> Path:
    """A new empty temporary file for output ``path``, in its folder, with the usual file mode."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; final files get the usual mode
    return Path(tmp)


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    The temporary file is ``.<name>.<pid>.<random>.tmp`` (a writer that needs a suffix may add one:
    ``….tmp.mp4``): stale ones of the same output left by a
    dead process are removed first. Any ``OSError`` while writing (disk full, permission lost, I/O
    error) becomes :class:`BadInput` naming ``path``; the temporary file is always removed.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temps(path.parent, path.name)
        tmp_path = _new_temp(path)
    except OSError as err:
        raise write_error(path, err) from None
    try:
        yield tmp_path
        os.replace(tmp_path, path)
    except OSError as err:
        raise write_error(path, err) from None
    finally:
        with contextlib.suppress(OSError):
            tmp_path.unlink()


def check_output_dir(folder: str | Path) -> None:
    """Raise :class:`BadInput` unless ``folder`` is, or can be made, a writable folder.

    Commands call it before long work so that an unwritable output fails at once, creating nothing.
    """
    folder = Path(folder)
    probe = folder
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        raise BadInput(probe, f"is a file, so the output folder {folder} cannot be made")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise BadInput(probe, "folder is not writable")


@contextlib.contextmanager
def open_input(path: str | Path, what: str) -> Iterator[BinaryIO]:
    """Input file ``path`` opened for binary reading; a missing file, a folder or an unreadable
    path (on opening or reading) is :class:`BadInput` naming it (``what``: e.g. "label file")."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            yield f
    except FileNotFoundError:
        raise BadInput(path, f"{what} not found") from None
    except IsADirectoryError:
        raise BadInput(path, f"expected a {what}, found a folder") from None
    except OSError as err:  # a path under a file, no permission, I/O error
        raise BadInput(path, f"cannot read {what} ({err.strerror})") from None


def read_input_bytes(path: str | Path, what: str) -> bytes:
    """The bytes of input file ``path`` (errors as :func:`open_input`)."""
    with open_input(path, what) as f:
        return f.read()


def read_input_text(path: str | Path, what: str) -> str:
    """The UTF-8 text of input file ``path`` (:func:`read_input_bytes`; bytes that are not
    UTF-8 are :class:`BadInput` too)."""
    from kitti_affordance.core.errors import BadInput

    raw = read_input_bytes(path, what)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise BadInput(path, f"not UTF-8 text (expected a {what})") from None


def read_input_json(path: str | Path, what: str) -> Any:
    """The JSON value in input file ``path`` (:func:`read_input_text`; broken JSON is
    :class:`BadInput` naming the line)."""
    from kitti_affordance.core.errors import BadInput

    text = read_input_text(path, what)
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise BadInput(path, f"not valid JSON ({err.msg}, column {err.colno})", err.lineno) from None


def write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def write_text(path: str | Path, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    write_bytes(path, text.encode("utf-8"))


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def write_json(path: str | Path, obj: Any) -> None:
    """Write ``obj`` as indented JSON atomically (numpy scalars and paths allowed)."""
    write_text(path, json.dumps(obj, indent=2, default=_json_default, allow_nan=False) + "\n")


def write_csv(path: str | Path, df: pd.DataFrame) -> None:
    """Write a DataFrame as CSV (no index) atomically."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False)


def write_parquet(path: str | Path, df: pd.DataFrame) -> None:
    """Write a DataFrame as Parquet atomically."""
    with atomic_path(path) as tmp:
        df.to_parquet(tmp, index=False)


REPORT_KEYS = ("command", "inputs", "outputs", "did", "skipped", "seconds", "versions")
"""The keys every ``report.json`` holds first, in this order (docs/reports.md); a command adds its own after them."""

REPORT_SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "kitti_affordance report.json",
    "type": "object",
    "required": list(REPORT_KEYS),
    "properties": {
        "command": {"type": "string", "minLength": 1, "description": "the command that wrote it"},
        "mode": {"type": "string", "description": "which variant of the command (evaluate's modes)"},
        "inputs": {"type": "object", "description": "what was read, by role: a path, a list of paths or null",
                   "additionalProperties": {"anyOf": [{"type": "string"}, {"type": "null"},
                                                      {"type": "array", "items": {"type": "string"}}]}},
        "outputs": {"type": "array", "items": {"type": "string"}, "description": "the files and folders written"},
        "did": {"type": ["string", "object"], "description": "what was done: one line, or its counts"},
        "skipped": {"type": "array", "description": "what was left out, each with the reason",
                    "items": {"type": "object", "required": ["reason"],
                              "properties": {"reason": {"type": "string", "minLength": 1}}}},
        "seconds": {"type": "number", "minimum": 0, "description": "wall-clock time of the command"},
        "versions": {"type": "object", "required": ["python", "kitti_affordance", "numpy", "torch"],
                     "additionalProperties": {"type": ["string", "null"]},
                     "description": "python and package versions (null: not installed)"},
    },
}
"""JSON Schema (draft 2020-12) of ``report.json``; tests/test_reports.py validates every command's against it."""

_VERSIONED = ("kitti_affordance", "numpy", "pandas", "torch", "opencv-python-headless", "open3d-cpu")


def software_versions() -> dict[str, str | None]:
    """Python's and the main packages' versions (from the installed metadata; None: not installed)."""
    import platform
    from importlib import metadata

    out: dict[str, str | None] = {"python": platform.python_version()}
    for name in _VERSIONED:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    if out["open3d-cpu"] is None:  # the full open3d wheel serves too
        out.pop("open3d-cpu")
        try:
            out["open3d"] = metadata.version("open3d")
        except metadata.PackageNotFoundError:
            out["open3d"] = None
    return out


def write_report(out_dir: str | Path, report: dict[str, Any]) -> Path:
    """Write ``out_dir/report.json``: what a command read, wrote, did and skipped (and why), its
    seconds and the software versions (added here), then the command's own keys (docs/reports.md).

    ``report`` must hold ``command``, ``inputs``, ``outputs``, ``did``, ``skipped`` and ``seconds``
    (a missing one is a programming error: ``ValueError``)."""
    missing = [k for k in REPORT_KEYS if k != "versions" and k not in report]
    if missing:
        raise ValueError(f"report of {report.get('command', '?')!r} lacks {', '.join(missing)}")
    ordered = {k: report[k] for k in REPORT_KEYS if k != "versions"}
    ordered["versions"] = software_versions()
    ordered.update((k, v) for k, v in report.items() if k not in ordered)
    path = Path(out_dir) / "report.json"
    write_json(path, ordered)
    return path
