"""Hostile YAML configs: any dataclass read by ``load_config`` parses to the hinted types or is
BadInput naming the file; every bundled config survives damage the same way."""

from __future__ import annotations

import dataclasses
import importlib
import math
import typing
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml
from hostile import FUZZ, SUITE, check_outcome, hostile_text
from hypothesis import given
from hypothesis import strategies as st

from kitti_affordance.core.config import load_config
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.resources import configs_dir

CONFIGS = configs_dir()


@dataclass(frozen=True)
class Knobs:
    """A config of every field type the project's configs use."""

    name: str = "run"
    count: int = 3
    rate: float = 0.5
    enabled: bool = True
    size: tuple[int, int] = (497, 150)
    classes: tuple[str, ...] = ("Car", "Van")
    ranges: list[float] = dataclasses.field(default_factory=lambda: [2.0, 25.0])
    limit: float | None = None
    tag: int | str = 0

    def __post_init__(self) -> None:
        if self.count < 0:
            raise ValueError(f"count must be ≥ 0, got {self.count}")


def _hint_ok(value, hint) -> bool:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, __import__("types").UnionType):
        return any(_hint_ok(value, a) for a in args)
    if hint is type(None):
        return value is None
    if origin is tuple:
        if not isinstance(value, tuple):
            return False
        if args and args[-1] is Ellipsis:
            return all(_hint_ok(v, args[0]) for v in value)
        return len(value) == len(args) and all(_hint_ok(v, a) for v, a in zip(value, args))
    if origin is list:
        return isinstance(value, list) and all(_hint_ok(v, args[0]) for v in value)
    if hint is float:
        return isinstance(value, float) and math.isfinite(value)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if hint in (bool, str):
        return type(value) is hint
    return True


def _assert_typed(cfg) -> None:
    hints = typing.get_type_hints(type(cfg))
    for f in dataclasses.fields(cfg):
        assert _hint_ok(getattr(cfg, f.name), hints[f.name]), (f.name, getattr(cfg, f.name))


_scalars = (st.none() | st.booleans() | st.integers(-10**400, 10**400) | st.integers(-5, 5)
            | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=10)
            | st.dates() | st.binary(max_size=6))
_values = st.recursive(_scalars, lambda inner: st.lists(inner, max_size=3)
                       | st.dictionaries(st.text(max_size=4), inner, max_size=2), max_leaves=6)
_keys = st.sampled_from([f.name for f in dataclasses.fields(Knobs)]) | st.text(max_size=8)


@pytest.fixture(scope="module")
def hostile_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("robust") / "configs ü 東"
    d.mkdir()
    return d


def _knobs_property(hostile_dir: Path, data: st.DataObject) -> None:
    mapping = data.draw(st.dictionaries(_keys, _values, max_size=6))
    text = yaml.safe_dump(mapping, allow_unicode=True, sort_keys=False)
    raw = data.draw(st.just(text.encode()) | hostile_text(text, sep=": "))
    path = hostile_dir / "knobs ü.yaml"
    path.write_bytes(raw)
    cfg, _ = check_outcome(lambda p: load_config(p, Knobs), path, raw)
    if cfg is not None:
        _assert_typed(cfg)
        assert cfg.count >= 0


test_any_dataclass_hostile = SUITE(given(data=st.data())(_knobs_property))
test_any_dataclass_hostile_long = pytest.mark.fuzz(FUZZ(given(data=st.data())(_knobs_property)))


def test_worked_config_examples(hostile_dir):
    path = hostile_dir / "worked ü.yaml"
    path.write_text("count: 7\r\nrate: 2\r\nsize: [640, 480]\r\nlimit: null\r\ntag: abc\r\n")
    cfg = load_config(path, Knobs)
    assert (cfg.count, cfg.rate, cfg.size, cfg.limit, cfg.tag) == (7, 2.0, (640, 480), None, "abc")
    assert isinstance(cfg.rate, float)
    for text, problem in [("rate: .inf\n", "finite"), ("count: -1\n", "count must be"),
                          ("rate: 1.0e+999999\n", "finite"), (f"rate: {10**400}\n", "rate"),
                          ("bogus: 1\n", "unknown key"), ("- 1\n- 2\n", "mapping"),
                          ("count: [1\n", "YAML"), ("enabled: yes please\n", "true/false"), ("enabled: 1\n", "true/false"),
                          ("size: [1, 2, 3]\n", "expected 2 values")]:
        path.write_text(text)
        with pytest.raises(BadInput, match=problem) as ei:
            load_config(path, Knobs)
        assert str(ei.value).startswith(str(path))
    path.write_bytes("count: 1\n".encode("utf-16"))
    with pytest.raises(BadInput, match="UTF-8"):
        load_config(path, Knobs)
    with pytest.raises(BadInput, match="not found"):
        load_config(hostile_dir / "missing ü.yaml", Knobs)
    with pytest.raises(BadInput, match="folder"):
        load_config(hostile_dir, Knobs)
    with pytest.raises(BadInput) as ei:
        load_config(path / "under a file.yaml", Knobs)
    assert str(path) in str(ei.value)
    path.write_text("[" * 5000)  # deep nesting: YAML must not blow the stack
    with pytest.raises(BadInput):
        load_config(path, Knobs)


# Every shipped config and the dataclass it is read into: a missing module or class fails.
_RANGE = ("kitti_affordance.ranging.train", "TrainConfig")
_AFF = ("kitti_affordance.driving.train", "AffordanceTrainConfig")
_DPM = ("kitti_affordance.ranging.baselines.dpm.train", "DPMTrainConfig")
BUNDLED_BY_FILE = {
    "prepare.yaml": ("kitti_affordance.ranging.prepare", "PrepareConfig"),
    "drive.yaml": ("kitti_affordance.driving.drive", "DriveConfig"),
    "drive_blind_spot.yaml": ("kitti_affordance.driving.drive", "DriveConfig"),
    "drive_mirror_tta.yaml": ("kitti_affordance.driving.drive", "DriveConfig"),
    "perceive.yaml": ("kitti_affordance.driving.perceive", "PerceiveConfig"),
    "fusion.yaml": ("kitti_affordance.ranging.fusion", "FusionConfig"),
    "synthetic.yaml": ("kitti_affordance.sim.export", "SyntheticConfig"),
    "baseline.yaml": ("kitti_affordance.ranging.baselines.evaluate", "BaselineConfig"),
    "gist.yaml": ("kitti_affordance.driving.baselines.evaluate", "GistBaselineConfig"),
    "lane_baseline.yaml": ("kitti_affordance.driving.baselines.evaluate", "LaneBaselineConfig"),
    "collect_driving.yaml": ("kitti_affordance.driving.collect", "CollectConfig"),
    "demo.yaml": ("kitti_affordance.demo.run", "DemoConfig"),
    "dpm_car.yaml": _DPM, "dpm_demo.yaml": _DPM, "dpm_light.yaml": _DPM, "dpm_full.yaml": _DPM,
    "near.yaml": _RANGE, "near_small.yaml": _RANGE, "near_demo.yaml": _RANGE, "near_light.yaml": _RANGE,
    "far.yaml": _RANGE, "far_small.yaml": _RANGE, "far_demo.yaml": _RANGE, "far_light.yaml": _RANGE,
    "affordance.yaml": _AFF, "affordance_small.yaml": _AFF, "affordance_light.yaml": _AFF,
    "affordance_mirror.yaml": _AFF, "affordance_mirror_32k.yaml": _AFF, "affordance_l1_finetune.yaml": _AFF,
    "affordance_2x_data_finetune.yaml": _AFF, "affordance_3x_data_finetune.yaml": _AFF,
    "affordance_gated_finetune.yaml": _AFF, "affordance_gated_w02_finetune.yaml": _AFF,
    "affordance_gated_l1_finetune.yaml": _AFF, "affordance_gated_l1_continue.yaml": _AFF,
    "affordance_gated_l1_200k.yaml": _AFF, "affordance_appearance.yaml": _AFF, "affordance_appearance_control.yaml": _AFF,
    "affordance_ema.yaml": _AFF, "affordance_ema_200k.yaml": _AFF, "affordance_ema_200k_continue.yaml": _AFF,
    "affordance_ema_200k_continue2.yaml": _AFF, "affordance_focus_200k.yaml": _AFF,
    "affordance_focus_200k_continue.yaml": _AFF,
    "affordance_widen_200k.yaml": _AFF,
    "affordance_gate_200k.yaml": _AFF, "affordance_gate_200k_control.yaml": _AFF,
    "affordance_width1_continue.yaml": _AFF, "affordance_width1_focus4.yaml": _AFF,
    "affordance_width1_focus4_seed1.yaml": _AFF, "affordance_width1_focus4_seed2.yaml": _AFF,
    "affordance_width1_focus4_boundary3_seed1.yaml": _AFF, "affordance_width1_focus4_boundary3_seed2.yaml": _AFF,
    "affordance_width1_focus4_boundary3_seed3.yaml": _AFF, "affordance_width1_focus4_boundary3_seed4.yaml": _AFF,
    "affordance_width1_focus4_boundary3_continue_t2.yaml": _AFF,
    "affordance_width1_focus4_boundary3_continue_t4.yaml": _AFF,
    "affordance_width1_focus4_boundary3_short_seed7.yaml": _AFF,
    "affordance_width1_focus4_boundary3_short_seed8.yaml": _AFF,
    "reflex.yaml": _AFF, "reflex_light.yaml": _AFF,
}
BUNDLED = [(name, *mc) for name, mc in sorted(BUNDLED_BY_FILE.items())]


def test_every_shipped_config_has_its_dataclass():
    shipped = sorted(p.name for p in CONFIGS.glob("*.yaml"))
    assert shipped == sorted(BUNDLED_BY_FILE), "a shipped config without its dataclass here (or one gone)"


def _bundled(name: str, module: str, cls_name: str):
    return getattr(importlib.import_module(module), cls_name)  # ImportError / AttributeError fail the test


@pytest.mark.parametrize("name, module, cls_name", BUNDLED, ids=[b[0] for b in BUNDLED])
def test_bundled_config_parses_and_survives_damage(hostile_dir, name, module, cls_name):
    cls = _bundled(name, module, cls_name)
    text = (CONFIGS / name).read_text(encoding="utf-8")
    cfg = load_config(CONFIGS / name, cls)
    _assert_typed(cfg)
    path = hostile_dir / f"damaged {name}"

    @SUITE.__class__(parent=SUITE, max_examples=40)
    @given(raw=hostile_text(text, sep=": "))
    def damaged(raw: bytes) -> None:
        path.write_bytes(raw)
        got, _ = check_outcome(lambda p: load_config(p, cls), path, raw)
        if got is not None:
            _assert_typed(got)

    damaged()


# ----------------------------------------------------------------------------- allowed ranges
def _numeric(hint) -> bool:
    """int/float fields, and tuples of them (ranges apply to each value)."""
    args = typing.get_args(hint)
    return hint in (int, float) or (typing.get_origin(hint) is tuple and bool(args) and args[0] in (int, float))


def _wrong_type(hint):
    return "not a number" if _numeric(hint) else [[1, 2]] if hint is not bool else "maybe"


@pytest.mark.parametrize("name, module, cls_name", BUNDLED, ids=[b[0] for b in BUNDLED])
def test_every_field_of_every_shipped_config_given_zero_negative_and_wrong_type(hostile_dir, name, module, cls_name):
    """Each value is either allowed by the range its field declares (every number field declares
    one), or refused in one line naming the file, the key, the value and what is allowed."""
    from kitti_affordance.core.config import allowed_of

    cls = _bundled(name, module, cls_name)
    base = yaml.safe_load((CONFIGS / name).read_text(encoding="utf-8")) or {}
    hints = typing.get_type_hints(cls)
    path = hostile_dir / f"ranged {name}"
    for f in dataclasses.fields(cls):
        hint = hints[f.name]
        allowed = allowed_of(cls, f.name)
        if _numeric(hint):
            assert allowed is not None, f"{cls_name}.{f.name}: a number field without a declared range"
        n = len(f.default) if isinstance(f.default, tuple) else None
        for value in (0, -1, -2.5, _wrong_type(hint)):
            given = [value] * n if n and not isinstance(value, (str, list)) else value
            path.write_text(yaml.safe_dump({**base, f.name: given}), encoding="utf-8")
            try:
                cfg = load_config(path, cls)
            except BadInput as err:
                line = str(err)
                assert line.startswith(f"{path}: key {f.name!r}: ") and "\n" not in line, line
                shown = {repr(given), repr(value), str(value), *(repr(v) for v in (value if isinstance(value, list) else []))}
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    shown |= {repr(float(value)), str(float(value))}
                assert any(s in line for s in shown), line
                assert "allowed: " in line or "expected" in line, line
                continue
            got = getattr(cfg, f.name)
            assert allowed is not None and allowed.admits(got), f"{cls_name}.{f.name}={given!r} taken unchecked"


def test_range_messages_name_key_value_and_range(hostile_dir):
    from kitti_affordance.ranging.train import TrainConfig

    path = hostile_dir / "ranges ü.yaml"
    for text, message in [
        ("val_every: 0\n", "key 'val_every': 0 is out of range (allowed: value ≥ 1)"),
        ("lr: -1\n", "key 'lr': -1.0 is out of range (allowed: value > 0)"),
        ("dropout: 1\n", "key 'dropout': 1.0 is out of range (allowed: 0 ≤ value < 1)"),
        ("optimizer: rmsprop\n", "key 'optimizer': 'rmsprop' is out of range (allowed: one of sgd, adam)"),
        ("workers: many\n", "key 'workers': expected an integer, got 'many' (allowed: value ≥ 0)"),
    ]:
        path.write_text(text)
        with pytest.raises(BadInput) as ei:
            load_config(path, TrainConfig)
        assert str(ei.value) == f"{path}: {message}"
    # overrides (command-line flags) are held to the same ranges
    path.write_text("")
    with pytest.raises(BadInput, match="key 'iterations': -5 is out of range"):
        load_config(path, TrainConfig, iterations=-5)


def test_cross_field_rules_name_both_keys(hostile_dir):
    """A pair of fields that must stay ordered (min ≤ max) is refused in one line naming both
    keys and both values; an equal pair is allowed where the rule is ≤ and refused where it is <."""
    from kitti_affordance.driving.drive import DriveConfig
    from kitti_affordance.sim.export import SyntheticConfig

    path = hostile_dir / "pairs ü.yaml"
    path.write_text("traffic_speed_min_kmh: 70\n")  # the default max is 62 km/h
    with pytest.raises(BadInput) as ei:
        load_config(path, DriveConfig)
    assert str(ei.value) == (f"{path}: key 'traffic_speed_min_kmh': 70.0 is above key 'traffic_speed_max_kmh' "
                             "(62.0) (allowed: traffic_speed_min_kmh ≤ traffic_speed_max_kmh)")
    path.write_text("traffic_speed_min_kmh: 50\ntraffic_speed_max_kmh: 50\n")
    assert load_config(path, DriveConfig).traffic_speed_min_kmh == 50.0
    # an override (a flag) is held to the rule too
    path.write_text("")
    with pytest.raises(BadInput) as ei:
        load_config(path, DriveConfig, traffic_speed_max_kmh=30.0)
    assert str(ei.value) == (f"{path}: key 'traffic_speed_min_kmh': 40.0 is above key 'traffic_speed_max_kmh' "
                             "(30.0) (allowed: traffic_speed_min_kmh ≤ traffic_speed_max_kmh)")
    path.write_text("min_range: 60\nmax_range: 60\n")
    with pytest.raises(BadInput) as ei:
        load_config(path, SyntheticConfig)
    assert str(ei.value) == (f"{path}: key 'min_range': 60.0 is not below key 'max_range' (60.0) "
                             "(allowed: min_range < max_range)")


@pytest.mark.parametrize("command, config, key", [
    ("collect_driving", "episode_steps: -5\n", "episode_steps"),  # looped forever
    ("collect_driving", "record_every: 0\n", "record_every"),  # divided by zero
    ("collect_driving", "split_cycle: []\n", "split_cycle"),  # episode % 0
    ("train", "kind: near\niterations: -5\n", "iterations"),  # exited 0 without a checkpoint
    ("train", "kind: near\nbatch_size: -4\n", "batch_size"),  # trained with batch 1
    ("train", "kind: near\nval_every: 0\n", "val_every"),
    ("train", "kind: affordance\nlog_every: 0\n", "log_every"),
    ("train", "kind: near\nlr: -1\n", "lr"),
    ("train", "kind: near\nworkers: -1\n", "workers"),
    ("make_synthetic_kitti", "road_length: -100\n", "road_length"),
    ("prepare_kitti", "plane_iterations: 0\n", "plane_iterations"),  # wrote NaN ground planes
    ("prepare_kitti", "plane_iterations: -3\n", "plane_iterations"),
])
def test_nonsense_settings_stop_the_command_at_once(tmp_path, capsys, command, config, key):
    cfg = tmp_path / "settings ü.yaml"
    cfg.write_text(config)
    out = tmp_path / "out ü"
    argv = {
        "collect_driving": ["--out", str(out), "--frames", "3", "--config", str(cfg), "--no-progress"],
        "train": [str(cfg), "--data", str(tmp_path / "no data"), "--work-dir", str(out)],
        "make_synthetic_kitti": ["--out", str(out), "--frames", "1", "--seed", "0", "--config", str(cfg),
                                 "--no-progress"],
        "prepare_kitti": ["--root", str(tmp_path / "no root"), "--out", str(out), "--config", str(cfg),
                          "--no-progress"],
    }[command]
    if command == "prepare_kitti":
        argv[1] = str(__import__("kitti_affordance.core.resources", fromlist=["x"]).kitti_sample_root())
    rc = importlib.import_module(f"kitti_affordance.cli.{command}").main(argv)
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert rc == 2 and len(err) == 1, err
    assert err[0].startswith(f"{command}: error: {cfg}: key {key!r}: ") and "allowed: " in err[0], err[0]
    assert not out.exists() or not any(out.rglob("*"))
