"""``prp3 reproduce``: redo the paper's study and report, number beside number, what holds.

Use :func:`run` from Python; the command line is :mod:`prp3.cli.reproduce`."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from .._files import output_dir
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
    tuning: list[dict[str, Any]] | None = None,
) -> tuple[Outcome, Written]:
    """Run the whole study of ``preset`` and write its files to ``out``.

    Parameters
    ----------
    preset : str or Preset
        A built-in preset name (``"paper"``, ``"adept"``), a TOML file, or a Preset.
    out : str or path-like
        The output folder: refused when it is a file, or not empty unless ``force``.
        Files are staged beside it and moved in at the end: nothing is left half-written.
    fmt : {"png", "svg"}
        Figure format.
    force : bool
        Replace a non-empty ``out``.
    readings : bool
        Also run the study of the paper's ambiguous readings.
    plots : bool
        Write the figures (needs matplotlib, imported before any work).
    progress : callable, optional
        Called with a line of text at each phase.
    tuning : list of dict, optional
        The rows of ``prp3 tune --study paper`` (:func:`prp3.reproduce.tuning.load_study`):
        the report then answers whether any fuzzy PI beats the best PI, and
        ``metrics.json`` holds them under ``"tuning"``.

    Returns
    -------
    tuple
        (Outcome, Written).

    Raises
    ------
    PresetError, OutputError, InvalidParameterError, ParseError
        Naming the preset key, the folder or the parameter.
    """
    say = progress or (lambda _: None)
    p = preset if isinstance(preset, Preset) else load(preset)
    if not isinstance(fmt, str) or fmt not in ("png", "svg"):
        raise PresetError(f"format = {fmt!r}: allowed 'png' or 'svg'")
    target = output_dir("out", out)
    if plots:
        from ..plot import require_matplotlib

        require_matplotlib()  # up front: Ctrl-C during a late import could abort Python
    with staged(target, bool(force)) as stage:
        say(f"planning and simulating preset '{p.name}'")
        outcome = run_preset(p, keep=True, progress=say)
        studied = run_readings(p, progress=say) if readings else {}
        say("writing figures and report")
        written = write(outcome, studied, stage, fmt, plots, tuning)
    return outcome, written
