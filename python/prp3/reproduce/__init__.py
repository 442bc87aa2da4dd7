"""``prp3 reproduce``: redo the paper's study and report, number beside number, what holds.

Use :func:`run` from Python; the command line is :mod:`prp3.cli.reproduce`."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from .output import OutputError, staged
from .preset import BUILTIN, Preset, PresetError, load
from .report import Written, write
from .study import READINGS, Outcome, Reading, run_preset, run_readings

__all__ = [
    "BUILTIN",
    "READINGS",
    "OutputError",
    "Outcome",
    "Preset",
    "PresetError",
    "Reading",
    "Written",
    "load",
    "run",
    "run_preset",
    "run_readings",
]


def run(
    preset: str | Preset = "paper",
    out: str | Path = "prp3-out",
    fmt: str = "png",
    force: bool = False,
    readings: bool = True,
    plots: bool = True,
    progress: Callable[[str], None] | None = None,
) -> tuple[Outcome, Written]:
    """Run the whole study of ``preset`` and write its files to ``out`` (refused when
    ``out`` is not empty unless ``force``; nothing is left behind on failure)."""
    say = progress or (lambda _: None)
    p = load(preset) if isinstance(preset, str) else preset
    if fmt not in ("png", "svg"):
        raise PresetError(f"format = {fmt!r}: allowed 'png' or 'svg'")
    with staged(Path(out), force) as stage:
        say(f"planning and simulating preset '{p.name}'")
        outcome = run_preset(p, keep=True, progress=say)
        studied = run_readings(p, progress=say) if readings else {}
        say("writing figures and report")
        written = write(outcome, studied, stage, fmt, plots)
    return outcome, written
