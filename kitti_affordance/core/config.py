"""Flat YAML configs read into frozen dataclasses.

Defaults live in the dataclass, so a missing key is never a crash; an unknown key, a value of
the wrong type or out of its field's allowed range, or a file that is not a YAML mapping is
:class:`BadInput` naming the file (and the key, the value and what is allowed).

Allowed ranges are declared once, on the field: ``lr: float = positive(0.01)``,
``workers: int = at_least(2, 0)``, ``optimizer: str = one_of("sgd", "sgd", "adam")`` (the first
argument is always the default); :func:`config_from_mapping` checks them for file values and
overrides alike.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import yaml

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import read_input_text

T = TypeVar("T")


# ----------------------------------------------------------------------------- allowed ranges
@dataclasses.dataclass(frozen=True)
class Allowed:
    """The values a config field accepts (a tuple field: each of its values), kept in the field's
    metadata under ``"allowed"`` and checked by :func:`config_from_mapping`."""

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[Any, ...] | None = None
    increasing: bool = False  # a tuple field: its values in non-decreasing order (a lo, hi pair)
    nonempty: bool = False  # a tuple field: at least one value
    subset: bool = False  # a tuple field that may be empty, each value one of ``choices``

    def admits(self, value: Any) -> bool:
        """Whether ``value`` (already of the field's type) is allowed."""
        if isinstance(value, (tuple, list)):
            if self.nonempty and not value:
                return False
            ordered = not self.increasing or all(a <= b for a, b in zip(value, value[1:]))
            return ordered and all(self.admits(v) for v in value)
        if self.choices is not None:
            return value in self.choices
        if value is None or isinstance(value, (str, bool)):
            return True
        if self.lo is not None and (value < self.lo or (self.lo_open and value == self.lo)):
            return False
        return not (self.hi is not None and (value > self.hi or (self.hi_open and value == self.hi)))

    def describe(self) -> str:
        """E.g. ``> 0``, ``0 ≤ value ≤ 1``, ``one of sgd, adam``, ``any finite number``."""
        if self.choices is not None:
            lead = "a non-empty list of " if self.nonempty else "a list of any of " if self.subset else "one of "
            return lead + ", ".join(map(str, self.choices))
        lo = None if self.lo is None else f"{self.lo:g} {'<' if self.lo_open else '≤'}"
        hi = None if self.hi is None else f"{'<' if self.hi_open else '≤'} {self.hi:g}"
        text = (f"{lo} value {hi}" if lo and hi else f"value {hi}" if hi
                else f"value {'>' if self.lo_open else '≥'} {self.lo:g}" if lo else "any finite number")
        return text + (", in increasing order" if self.increasing else "")


def ranged(default: Any, lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
           hi_open: bool = False, increasing: bool = False, not_above: str | None = None,
           below: str | None = None) -> Any:
    """A dataclass field with ``default`` that accepts ``lo ≤ value ≤ hi`` (``<`` where open).

    ``not_above`` / ``below`` name another field of the same config that this one must not exceed
    (``≤``) / must stay under (``<``): a cross-field rule such as ``speed_min ≤ speed_max``.
    """
    metadata: dict[str, Any] = {"allowed": Allowed(lo, hi, lo_open, hi_open, increasing=increasing)}
    if not_above is not None or below is not None:
        metadata["ordered"] = (below, True) if below is not None else (not_above, False)
    return dataclasses.field(default=default, metadata=metadata)


def positive(default: Any, **kw: Any) -> Any:
    """A field that accepts values > 0."""
    return ranged(default, 0, lo_open=True, **kw)


def at_least(default: Any, lo: float, **kw: Any) -> Any:
    """A field that accepts values ≥ ``lo``."""
    return ranged(default, lo, **kw)


def fraction(default: Any, **kw: Any) -> Any:
    """A field that accepts 0 ≤ value ≤ 1 (a probability, a share, an overlap)."""
    return ranged(default, 0, 1, **kw)


def any_number(default: Any) -> Any:
    """A number field where any finite value is meaningful (a threshold on a score, a seed)."""
    return ranged(default)


def one_of(default: Any, *choices: Any) -> Any:
    """A field that accepts one of ``choices`` (a tuple field: a non-empty list of them)."""
    allowed = Allowed(choices=tuple(choices), nonempty=isinstance(default, tuple))
    return dataclasses.field(default=default, metadata={"allowed": allowed})


def subset_of(default: tuple[Any, ...], *choices: Any) -> Any:
    """A tuple field whose values are each one of ``choices``; the empty list is allowed."""
    return dataclasses.field(default=default, metadata={"allowed": Allowed(choices=tuple(choices), subset=True)})


def allowed_of(cls: type, name: str) -> Allowed | None:
    """The :class:`Allowed` of field ``name`` of config dataclass ``cls`` (None: only its type is checked)."""
    return next((f.metadata.get("allowed") for f in dataclasses.fields(cls) if f.name == name), None)


def _check_allowed(src: Path, cls: type, values: dict[str, Any]) -> None:
    for key, value in values.items():
        allowed = allowed_of(cls, key)
        if allowed is not None and not allowed.admits(value):
            raise BadInput(src, f"key {key!r}: {value!r} is out of range (allowed: {allowed.describe()})")


def _check_ordered(src: Path, config: Any) -> None:
    """The cross-field rules of :func:`ranged` (``not_above`` / ``below``) on a built config."""
    for f in dataclasses.fields(config):
        if "ordered" not in f.metadata:
            continue
        other, strict = f.metadata["ordered"]
        value, limit = getattr(config, f.name), getattr(config, other)
        if value > limit or (strict and value == limit):
            raise BadInput(src, f"key {f.name!r}: {value!r} is {'not below' if strict else 'above'} key "
                                f"{other!r} ({limit!r}) (allowed: {f.name} {'<' if strict else '≤'} {other})")


# ----------------------------------------------------------------------------- reading
def read_yaml_mapping(path: str | Path) -> dict[str, Any]:
    """Read a YAML file that must hold a flat mapping (empty file → ``{}``)."""
    path = Path(path)
    text = read_input_text(path, "config file")
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        line = getattr(getattr(err, "problem_mark", None), "line", None)
        raise BadInput(path, f"not valid YAML ({getattr(err, 'problem', err)})",
                       None if line is None else line + 1) from None
    except RecursionError:  # "[[[[…" thousands deep
        raise BadInput(path, "not valid YAML (nested too deeply)") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise BadInput(path, f"expected a mapping of keys to values, found {type(data).__name__}")
    return data


def _coerce(path: Path, key: str, value: Any, hint: Any) -> Any:
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(path, key, value, arg)
            except BadInput as err:
                errors.append(err)
        raise errors[0] if errors else BadInput(path, f"key {key!r}: bad value {value!r}")
    if origin in (tuple, list):
        if not isinstance(value, (list, tuple)):
            raise BadInput(path, f"key {key!r}: expected a list, got {value!r}")
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise BadInput(path, f"key {key!r}: expected {len(args)} values, got {len(value)}")
            return tuple(_coerce(path, key, v, a) for v, a in zip(value, args))
        inner = args[0] if args else Any
        out = [_coerce(path, key, v, inner) for v in value]
        return tuple(out) if origin is tuple else out
    if hint is Any:
        return value
    if hint is bool:
        if isinstance(value, bool):
            return value
        raise BadInput(path, f"key {key!r}: expected true/false, got {value!r}")
    if hint is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise BadInput(path, f"key {key!r}: expected an integer, got {value!r}")
    if hint is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            fv = float(value) if not isinstance(value, int) or abs(value) < 2**1023 else float("inf")
            if fv != fv or fv in (float("inf"), float("-inf")):
                raise BadInput(path, f"key {key!r}: expected a finite number, got {value!r}")
            return fv
        raise BadInput(path, f"key {key!r}: expected a number, got {value!r}")
    if hint is str:
        if isinstance(value, str):
            return value
        raise BadInput(path, f"key {key!r}: expected a string, got {value!r}")
    return value


def load_config(path: str | Path, cls: type[T], **overrides: Any) -> T:
    """Read the flat YAML file ``path`` into the frozen dataclass ``cls``.

    ``overrides`` (e.g. from command-line flags) win over the file; ``None`` values are ignored.
    """
    path = Path(path)
    data = read_yaml_mapping(path)
    return config_from_mapping(data, cls, path, **overrides)


def config_from_mapping(data: dict[str, Any], cls: type[T], path: str | Path | None = None,
                        **overrides: Any) -> T:
    """Build ``cls`` from a mapping, checking keys and types (``path`` names the source)."""
    src = Path(path) if path is not None else Path("<config>")
    hints = typing.get_type_hints(cls)
    fields = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(map(str, data)) - fields)
    if unknown:
        raise BadInput(src, f"unknown key(s) {', '.join(unknown)}; known: {', '.join(sorted(fields))}")
    values = {}
    for k, v in data.items():
        try:
            values[k] = _coerce(src, k, v, hints[k])
        except BadInput as err:
            allowed = allowed_of(cls, k)
            raise err if allowed is None else BadInput(src, f"{err.problem} (allowed: {allowed.describe()})") from None
    for k, v in overrides.items():
        if v is not None:
            if k not in fields:
                raise TypeError(f"{cls.__name__} has no field {k!r}")
            values[k] = v
    _check_allowed(src, cls, values)
    try:
        config = cls(**values)
    except (TypeError, ValueError) as err:
        raise BadInput(src, str(err)) from None
    _check_ordered(src, config)
    return config
