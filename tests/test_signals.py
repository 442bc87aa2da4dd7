"""Ctrl-C (SIGINT) and SIGTERM at random moments of ``prp3 reproduce`` and ``prp3 sweep``:
exit 130 or 143, one line and no traceback or interpreter abort, nothing half-written (no
staging folder left, ``--out`` complete or absent), and a sweep that resumes to the same
result. Seeded and bounded: a fixed number of runs, each under a timeout; no timing is
asserted. The signal is sent once the command has printed its first line (the
interpreter's own start-up, before prp3 runs, is not prp3's to handle)."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from prp3.reproduce.output import MARKER, sweep_stale

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")

ROUNDS = 6
STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}


def _start(args: list[str], cwd: Path) -> subprocess.Popen[str]:
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        [sys.executable, "-m", "prp3", *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        # A suite run in the background starts with Ctrl-C ignored, which a child inherits.
        preexec_fn=_default_signals,
    )


def _default_signals() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _interrupt(args: list[str], cwd: Path, sig: signal.Signals, delay: float) -> tuple[int, str]:
    proc = _start(args, cwd)
    assert proc.stdout is not None
    first = proc.stdout.readline()  # prp3 is running (its handlers are in place)
    time.sleep(delay)
    proc.send_signal(sig)
    try:
        rest, _ = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    return proc.returncode, first + rest


def _clean(output: str) -> None:
    for bad in ("Traceback", "Fatal Python error", "Aborted", "PanicException"):
        assert bad not in output, output


def _strict_json(path: Path) -> None:
    def refuse(constant: str) -> None:
        raise ValueError(constant)

    json.loads(path.read_text(), parse_constant=refuse)


def test_signals_during_reproduce_end_cleanly(tmp_path: Path) -> None:
    rng = random.Random(23)
    stopped = 0
    for k in range(ROUNDS):
        sig = rng.choice([signal.SIGINT, signal.SIGTERM])
        cwd = tmp_path / f"r{k}"
        cwd.mkdir()
        code, output = _interrupt(["reproduce", "--no-readings", "--out", "o"], cwd, sig, rng.uniform(0.0, 3.0))
        _clean(output)
        assert code in (0, STATUS[sig]), (k, sig, code, output)
        stopped += code != 0
        assert not list(cwd.glob(".o.*")), f"staging folder left after {sig.name}"
        # Absent, or complete (the signal came after the files were moved into place).
        if code == 0 or (cwd / "o").exists():
            _strict_json(cwd / "o" / "metrics.json")
            assert (cwd / "o" / "report.html").is_file()
    assert stopped, "no signal arrived before the run ended: the test tried nothing"


def test_signals_during_a_sweep_keep_a_resumable_checkpoint(tmp_path: Path) -> None:
    rng = random.Random(24)
    stopped = 0
    args = ["sweep", "--samples", "48", "--chunk-size", "4", "--seed", "5", "--no-plots", "--quiet", "--out", "o"]
    reference = tmp_path / "ref"
    reference.mkdir()
    start = time.monotonic()
    done = subprocess.run([sys.executable, "-m", "prp3", *args], cwd=reference, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    # Signals land in the first half of the uninterrupted run's time, however fast this
    # machine runs the sweep (a few seconds).
    within = 0.5 * (time.monotonic() - start)
    for k in range(ROUNDS // 3):
        sig = rng.choice([signal.SIGINT, signal.SIGTERM])
        cwd = tmp_path / f"s{k}"
        cwd.mkdir()
        code, output = _interrupt(args, cwd, sig, rng.uniform(0.0, within))
        _clean(output)
        assert code in (0, STATUS[sig]), (k, sig, code, output)
        stopped += code != 0
        assert not list((cwd / "o" / "checkpoint").glob("*.tmp")), "half-written chunk"
        resumed = subprocess.run([sys.executable, "-m", "prp3", *args], cwd=cwd, capture_output=True, text=True)
        assert resumed.returncode == 0, resumed.stderr
        # Every sample, bit for bit as the uninterrupted run (results.csv holds repr floats).
        assert (cwd / "o" / "results.csv").read_text() == (reference / "o" / "results.csv").read_text()
    assert stopped, "no signal arrived before the sweep ended: the test tried nothing"


def test_stale_staging_folders_are_swept_only_when_marked_and_dead(tmp_path: Path) -> None:
    out = tmp_path / "o"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    stale = tmp_path / ".o.killed01"
    stale.mkdir()
    (stale / MARKER).write_text(dead.stdout.strip())  # its process has exited
    live = tmp_path / ".o.running1"
    live.mkdir()
    (live / MARKER).write_text(str(os.getppid()))  # a live process: a concurrent run
    foreign = tmp_path / ".o.someones"
    foreign.mkdir()  # no marker: not prp3's
    assert sweep_stale(out) == [stale]
    assert not stale.exists() and live.exists() and foreign.exists()


def test_a_run_killed_by_sigkill_leaves_a_folder_the_next_run_removes(tmp_path: Path) -> None:
    proc = _start(["reproduce", "--no-readings", "--out", "o"], tmp_path)
    assert proc.stdout is not None
    proc.stdout.readline()
    for _ in range(200):  # the staging folder appears once the study starts
        if list(tmp_path.glob(".o.*")):
            break
        time.sleep(0.05)
    proc.kill()
    proc.wait(timeout=60)
    left = list(tmp_path.glob(".o.*"))
    assert left and (left[0] / MARKER).is_file()
    again = subprocess.run(
        [sys.executable, "-m", "prp3", "reproduce", "--no-readings", "--quiet", "--out", "o"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=dict(os.environ, MPLBACKEND="Agg"),
    )
    assert again.returncode == 0, again.stderr
    assert not list(tmp_path.glob(".o.*"))


def test_the_move_into_place_holds_a_signal_until_it_is_done(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from prp3.reproduce import output

    out = tmp_path / "o"
    real_replace = os.replace

    def replace_after_a_signal(src: Any, dst: Any) -> None:
        signal.raise_signal(signal.SIGINT)  # Ctrl-C in mid-move: held, then raised
        real_replace(src, dst)

    # Python's own Ctrl-C handler, even where the suite was started with Ctrl-C ignored.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            with output.staged(out, force=False) as stage:
                (stage / "report.html").write_text("done")
                monkeypatch.setattr(os, "replace", replace_after_a_signal)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert (out / "report.html").read_text() == "done"  # the move finished first
    assert not list(tmp_path.glob(".o.*")) and not (out / MARKER).exists()
