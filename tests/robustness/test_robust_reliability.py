"""Reliability of the long commands: a full disk, Ctrl-C, a second command into a folder in use,
stale temporary files of killed runs.

Full disk: on a real small tmpfs where one can be mounted (skipped, saying why, elsewhere) and
with every atomic write going to /dev/full (see ``full_disk.py``). Either way: exit 2, one line
naming the file being written and "no space left on device", no temporary file left, no
traceback. Ctrl-C: exit 130, the one line "interrupted; rerun to resume", no traceback from any
process, and a rerun finishes the job.
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from full_disk import disk_full_writes, leftovers, tiny_disk
from tiny_prepared import make_prepared

from kitti_affordance.core.lock import LOCK_NAME, folder_lock
from kitti_affordance.core.resources import kitti_sample_root

SAMPLE_ROOT = kitti_sample_root()
TINY_TRAIN = ("kind: near\nmodel: small\nwidth: 0.25\ninput_scale: 0.25\nbatch_size: 2\niterations: 2\n"
              "val_every: 1\nlog_every: 1\nworkers: 0\n")


def _main(name: str):
    return importlib.import_module(f"kitti_affordance.cli.{name}").main


def _error_lines(err: str, name: str) -> list[str]:
    return [ln for ln in err.splitlines() if ln.startswith(f"{name}:")]


def _regular_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.is_file() or p.is_symlink())


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


@pytest.fixture(scope="module")
def prepared(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("prep") / "O"
    make_prepared(out, n_train=4, n_val=2, n_test=1)
    return out


def _commands(tmp: Path, prepared: Path) -> dict[str, tuple[list[str], Path]]:
    """Each long command with small valid inputs: (argv, output folder)."""
    cfg = tmp / "near tiny.yaml"
    cfg.write_text(TINY_TRAIN)
    o = tmp / "out ü"
    return {
        "make_synthetic_kitti": (["--out", str(o), "--frames", "1", "--seed", "0", "--no-progress"], o),
        "prepare_kitti": (["--root", str(SAMPLE_ROOT), "--out", str(o), "--no-progress"], o),
        "train": ([str(cfg), "--data", str(prepared), "--work-dir", str(o)], o),
        "collect_driving": (["--out", str(o), "--frames", "3", "--seed", "0", "--no-progress"], o),
    }


# ----------------------------------------------------------------------------- full disk
@pytest.mark.parametrize("name", ["make_synthetic_kitti", "prepare_kitti", "train", "collect_driving"])
def test_full_disk_is_one_line_naming_the_file(tmp_path, prepared, monkeypatch, capsys, name):
    argv, out = _commands(tmp_path, prepared)[name]
    disk_full_writes(monkeypatch)
    rc = _main(name)(argv)
    err = capsys.readouterr().err
    lines = _error_lines(err, name)
    assert rc == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    line = lines[0]
    assert line.startswith(f"{name}: error: {out}") and "cannot write (no space left on device)" in line, line
    assert ": None:" not in line and "<output>" not in line
    assert leftovers(tmp_path) == []
    # no half file under a final name (TensorBoard's event log is an append-only log that its
    # reader takes as far as it goes: the one output not written atomically)
    # prepare_kitti's .cache/ holds its resumable partial arrays and journal (a rerun continues them)
    assert [p for p in _regular_files(out) if not p.name.startswith("events.out.tfevents.")
            and ".cache" not in p.relative_to(out).parts] == []


@pytest.mark.parametrize("size", ["1m"])  # full while reserving the sample arrays
def test_prepare_kitti_on_a_small_tmpfs_exits_2_not_sigbus(tmp_path, size):
    with tiny_disk(tmp_path / "disk", size) as disk:
        out = disk / "prepared ü"
        proc = subprocess.run([sys.executable, "-m", "kitti_affordance.cli.prepare_kitti", "--root",
                               str(SAMPLE_ROOT), "--out", str(out), "--no-progress"],
                              capture_output=True, text=True, timeout=300)
        lines = _error_lines(proc.stderr, "prepare_kitti")
        assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])  # not 135 (SIGBUS)
        assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr[-2000:]
        assert lines[0].startswith(f"prepare_kitti: error: {out}"), lines[0]
        assert "no space left on device" in lines[0].lower(), lines[0]
        assert leftovers(disk) == []
        assert not (out / "meta.json").exists()


# ----------------------------------------------------------------------------- one command per folder
_HOLD = """
import sys, time
from kitti_affordance.core.lock import folder_lock
with folder_lock(sys.argv[1], "holder"):
    print("held", flush=True)
    time.sleep(60)
"""


def test_second_command_into_a_folder_in_use_exits_2_naming_folder_and_pid(tmp_path, prepared, capsys):
    argv, out = _commands(tmp_path, prepared)["train"]
    holder = subprocess.Popen([sys.executable, "-c", _HOLD, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        t0 = time.monotonic()
        rc = _main("train")(argv)
        took = time.monotonic() - t0
        lines = _error_lines(capsys.readouterr().err, "train")
    finally:
        holder.kill()
        holder.wait()
    assert rc == 2 and len(lines) == 1, lines
    assert lines[0].startswith(f"train: error: {out}: output folder in use by holder (pid {holder.pid})"), lines[0]
    assert took < 5  # at once, not after loading the data
    assert not (out / "last.pt").exists()
    # the holder was killed: its lock is stale and the next command takes it over
    assert _main("train")(argv) == 0
    assert (out / "last.pt").is_file() and not (out / LOCK_NAME).exists()  # released at the end


def test_stale_lock_file_of_a_dead_pid_is_taken_over_and_released_on_errors(tmp_path, capsys):
    out = tmp_path / "syn ü"
    out.mkdir()
    (out / LOCK_NAME).write_text(f"{_dead_pid()} make_synthetic_kitti\n")
    assert _main("make_synthetic_kitti")(["--out", str(out), "--frames", "1", "--seed", "0", "--no-progress"]) == 0
    assert not (out / LOCK_NAME).exists()
    # a failing command releases it too, and leaves no folder it created
    rc = _main("make_synthetic_kitti")(["--out", str(tmp_path / "new ü"), "--frames", "0", "--seed", "0"])
    assert rc == 2 and not (tmp_path / "new ü").exists()
    capsys.readouterr()


def test_lock_is_reentrant_within_one_process(tmp_path):
    with folder_lock(tmp_path, "outer"), folder_lock(tmp_path, "inner"):
        assert (tmp_path / LOCK_NAME).read_text().split()[1] == "outer"
    assert not (tmp_path / LOCK_NAME).exists()


def test_a_worker_killed_mid_write_leaves_no_temporary_file_once_the_lock_is_released(tmp_path):
    """What a Ctrl-C does to a pool worker inside an atomic write: killed before its clean-up. The
    worker is reaped before the command's lock is released, which then removes its file."""
    out = tmp_path / "out"
    with folder_lock(out, "make_synthetic_kitti"):
        worker = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
        half = out / "training" / "calib" / f".000001.txt.{worker.pid}.abc.tmp"
        half.parent.mkdir(parents=True)
        half.write_bytes(b"half")
        worker.kill()
        worker.wait()  # the pool's terminate() reaps its workers before the command unwinds
    assert not half.exists() and not (out / LOCK_NAME).exists()
    assert (out / "training" / "calib").is_dir()  # folders and other files are not touched


# ----------------------------------------------------------------------------- stale temporary files
def test_stale_temporary_files_of_killed_runs_are_removed_by_a_rerun(tmp_path, capsys):
    out = tmp_path / "syn ü"
    dead = _dead_pid()
    stale = [out / f".report.json.{dead}.abc123_x.tmp", out / "training" / "label_2" / f".000000.txt.{dead}.q.tmp",
             out / f".perceive.mp4.{dead}.zz.tmp.mp4"]
    alive = out / f".report.json.{os.getppid()}.live.tmp"  # a live writer's: kept
    user = out / ".notes.tmp"  # not ours: kept
    for p in (*stale, alive, user):
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(b"half")
    assert _main("make_synthetic_kitti")(["--out", str(out), "--frames", "1", "--seed", "0", "--no-progress"]) == 0
    assert [p for p in stale if p.exists()] == []
    assert alive.exists() and user.exists()
    capsys.readouterr()


# ----------------------------------------------------------------------------- Ctrl-C
def _interrupt_when(proc: subprocess.Popen, ready, timeout: float = 120) -> None:
    t0 = time.monotonic()
    while not ready():
        if proc.poll() is not None or time.monotonic() - t0 > timeout:
            raise AssertionError(f"command ended before it could be interrupted: {proc.communicate()}")
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group


def _run_interrupted(cmd: list[str], ready) -> tuple[int, str]:
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        _interrupt_when(proc, ready)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    return proc.returncode, err


@pytest.mark.parametrize("name", ["make_synthetic_kitti", "collect_driving"])  # prepare_kitti: below
def test_ctrl_c_with_pool_workers_is_one_line_and_exit_130(tmp_path, name):
    out = tmp_path / "out ü"
    cmd = None  # the command interrupted: the CLI module itself unless a slowed wrapper is needed
    if name == "collect_driving":
        argv = ["kitti_affordance.cli.collect_driving", "--out", str(out), "--frames", "400", "--seed", "0",
                "--workers", "2", "--no-progress"]
        cmd = [sys.executable, "-c", _SLOW_COLLECT, *argv[1:]]  # 400 frames can end within a second

        def ready() -> bool:  # images.npy's temporary file is open: the workers are in their episodes
            if not leftovers(out):
                return False
            time.sleep(0.5)
            return True
    elif name == "make_synthetic_kitti":
        argv = ["kitti_affordance.cli.make_synthetic_kitti", "--out", str(out), "--frames", "40", "--seed", "0",
                "--workers", "2", "--no-progress"]
        ready = lambda: any((out / "training" / "label_2").glob("*.txt"))  # noqa: E731
    else:
        root = tmp_path / "kitti"
        rc = _main("make_synthetic_kitti")(["--out", str(root), "--frames", "24", "--seed", "1", "--no-progress"])
        assert rc == 0
        argv = ["kitti_affordance.cli.prepare_kitti", "--root", str(root), "--out", str(out), "--workers", "2",
                "--no-progress"]
        ready = lambda: any((out / ".cache").glob("*.npz"))  # noqa: E731
    rc, err = _run_interrupted(cmd or [sys.executable, "-m", *argv], ready)
    assert rc == 130, err[-3000:]
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err[-3000:]
    assert _error_lines(err, name) == [f"{name}: interrupted; rerun to resume"], err[-3000:]
    assert leftovers(out) == [] and not (out / LOCK_NAME).exists()
    rerun = subprocess.run([sys.executable, "-m", *argv], capture_output=True, text=True, timeout=600)
    assert rerun.returncode == 0, rerun.stderr[-3000:]


def _slowed(module: str, function: str, seconds: float, command: str) -> str:
    """A ``python -c`` script that runs ``command``'s CLI with ``module.function`` made ``seconds`` late
    on each call; pool workers are forked, so they inherit it."""
    return f"""
import importlib, sys, time
mod = importlib.import_module("kitti_affordance.{module}")
real = mod.{function}
def slow(*args, **kwargs):
    time.sleep({seconds})
    return real(*args, **kwargs)
mod.{function} = slow
from kitti_affordance.cli.{command} import main
sys.exit(main(sys.argv[1:]))
"""


# collect_driving's 400 frames take about a second on a fast machine, so the Ctrl-C could land after
# the run: each episode starts 3 s late, so that it lands while both workers are inside their episodes.
_SLOW_COLLECT = _slowed("driving.collect", "_record_episode", 3.0, "collect_driving")
# prepare_kitti runs through 24 frames in about a second: each frame takes 0.3 s more, so that the
# terminal's Ctrl-C lands while both workers are inside frames.
_SLOW_PREPARE = _slowed("ranging.prepare", "process_frame", 0.3, "prepare_kitti")


def test_ctrl_c_in_prepare_kitti_with_pool_workers_is_one_line_and_resumes(tmp_path):
    root, out = tmp_path / "kitti", tmp_path / "prep ü"
    assert _main("make_synthetic_kitti")(["--out", str(root), "--frames", "24", "--seed", "1", "--workers", "1",
                                         "--no-progress"]) == 0
    argv = ["--root", str(root), "--out", str(out), "--workers", "2", "--no-progress"]
    proc = subprocess.Popen([sys.executable, "-c", _SLOW_PREPARE, *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        journal = out / ".cache" / "done.jsonl"  # a line per finished frame
        _interrupt_when(proc, lambda: journal.is_file() and journal.read_bytes().count(b"\n") >= 2)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, err[-3000:]
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err[-3000:]
    assert _error_lines(err, "prepare_kitti") == ["prepare_kitti: interrupted; rerun to resume"], err[-3000:]
    assert leftovers(out) == [] and not (out / LOCK_NAME).exists()
    assert not (out / "report.json").exists()  # the run did not finish: no final report
    assert journal.read_bytes().count(b"\n") >= 2  # what was done is kept for the rerun
    rerun = subprocess.run([sys.executable, "-m", "kitti_affordance.cli.prepare_kitti", *argv], capture_output=True,
                           text=True, timeout=600)
    assert rerun.returncode == 0, rerun.stderr[-3000:]
    report = json.loads((out / "report.json").read_text())
    assert report["frames_read"] + report["frames_skipped"] == report["frames_listed"] > 0


def test_ctrl_c_while_train_draws_its_curve(tmp_path, prepared, monkeypatch, capsys):
    from kitti_affordance.training import loop

    argv, out = _commands(tmp_path, prepared)["train"]

    def plot_interrupted(path, rows):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = plt.figure()
        try:
            raise KeyboardInterrupt
        finally:
            plt.close(fig)

    monkeypatch.setattr(loop, "_plot_curve", plot_interrupted)
    rc = _main("train")(argv)
    err = capsys.readouterr().err
    assert rc == 130 and _error_lines(err, "train") == ["train: interrupted; rerun to resume"], err
    assert leftovers(out) == [] and not (out / LOCK_NAME).exists()
    monkeypatch.undo()
    assert _main("train")([*argv, "--resume"]) == 0


def test_an_error_raised_while_unwinding_an_interrupt_is_still_an_interrupt(capsys):
    from kitti_affordance.cli.common import run_command

    def body():
        try:
            raise KeyboardInterrupt
        finally:
            raise ValueError("I/O operation on closed file")  # what a library may do while unwinding

    assert run_command("x", body) == 130
    assert capsys.readouterr().err.strip() == "x: interrupted; rerun to resume"


def test_ctrl_c_in_perceive_leaves_no_partial_video(tmp_path, monkeypatch, capsys):
    from tiny_demo import save_affordance_checkpoint

    from kitti_affordance.driving import perceive as perceive_mod

    ckpt = save_affordance_checkpoint(tmp_path / "a.pt")
    out = tmp_path / "p ü"
    real, calls = perceive_mod.annotate, []

    def annotate_then_interrupt(*args, **kwargs):
        calls.append(1)
        if len(calls) == 3:  # two frames are in the video already
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(perceive_mod, "annotate", annotate_then_interrupt)
    argv = ["--images", str(SAMPLE_ROOT / "training" / "image_2"), "--checkpoint", str(ckpt), "--out", str(out),
            "--no-progress"]
    rc = _main("perceive")(argv)
    err = capsys.readouterr().err
    assert rc == 130 and _error_lines(err, "perceive") == ["perceive: interrupted; rerun to resume"], err
    assert _regular_files(out) == []  # no partial perceive.mp4, no temporary video
    monkeypatch.undo()
    assert _main("perceive")(argv) == 0 and (out / "perceive.mp4").stat().st_size > 0
