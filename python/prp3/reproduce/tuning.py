"""The report's tuning section: the rows of ``prp3 tune --study paper`` (each controller
tuned under the same objective and budget, nominally and robustly), run into a folder or
read back from its ``study.json``, and what they say about the paper's question."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from .._files import read_text
from ..errors import Prp3Error
from .document import Section, Table

#: The study's cases (``prp3.cli.tune_study.cases``) by kind of speed controller.
PI_CASES = ("pi",)
FUZZY_CASES = ("fuzzy-pi", "fuzzy-pi-both-loops")
FEEDFORWARD_CASES = ("pi-feedforward",)
_KEYS = ("case", "mode", "what", "cost_deg_s", "baseline_cost_deg_s", "best")


class TuningStudyError(Prp3Error, ValueError):
    """A ``study.json`` that is not the output of ``prp3 tune --study paper``."""


def run_study(folder: Path, budget: int, samples: int, threads: int | None, quiet: bool) -> list[dict[str, Any]]:
    """Run ``prp3 tune --study paper`` into ``folder`` (it resumes from its checkpoints)
    and return its rows."""
    from ..cli import tune
    from ..cli.tune_study import run_study as study

    parser = argparse.ArgumentParser()
    tune.add_parser(parser.add_subparsers())
    argv = ["tune", "--study", "paper", "--budget", str(budget), "--samples", str(samples)]
    argv += ["--out", str(folder), "--no-plots"] + (["--quiet"] if quiet else [])
    argv += [] if threads is None else ["--threads", str(threads)]
    if study(parser.parse_args(argv)) != 0:
        raise KeyboardInterrupt
    return load_study(folder)


def load_study(folder: Path) -> list[dict[str, Any]]:
    """The rows of ``folder/study.json``.

    Raises
    ------
    TuningStudyError
        When the file is missing or its rows lack the study's keys.
    """
    path = Path(folder) / "study.json"
    if not path.is_file():
        raise TuningStudyError(f"--tune-study {folder}: no study.json (run prp3 tune --study paper --out {folder})")
    _, text = read_text("--tune-study", path)
    try:
        rows = json.loads(text)
    except json.JSONDecodeError as exc:
        raise TuningStudyError(f"{path}: not JSON ({exc.msg}, line {exc.lineno})") from None
    if not isinstance(rows, list) or not rows or not all(isinstance(r, dict) and set(_KEYS) <= set(r) for r in rows):
        raise TuningStudyError(f"{path}: not the rows of prp3 tune --study paper (each needs {', '.join(_KEYS)})")
    return rows


def _cost(r: dict[str, Any]) -> float:
    c = r.get("cost_deg_s")
    return float(c) if isinstance(c, (int, float)) and r.get("feasible", True) else math.inf


def _best(rows: list[dict[str, Any]], cases: tuple[str, ...], robust: bool) -> dict[str, Any] | None:
    mine = [r for r in rows if r["case"] in cases and str(r["mode"]).startswith("robust") == robust]
    return min(mine, key=_cost, default=None)


def verdict(rows: list[dict[str, Any]]) -> list[str]:
    """Plain sentences: whether the best fuzzy PI beats the best PI, by how much, and why."""
    out = []
    for robust in (False, True):
        pi, fz, ff = (_best(rows, c, robust) for c in (PI_CASES, FUZZY_CASES, FEEDFORWARD_CASES))
        if pi is None or fz is None or not math.isfinite(_cost(pi)) or not math.isfinite(_cost(fz)):
            continue
        mode = "robustly" if robust else "nominally"
        rel = (_cost(fz) - _cost(pi)) / _cost(pi)
        beats = "beats" if rel < 0 else "does not beat"
        line = (
            f"Tuned {mode}, the best fuzzy PI — {fz['what']} — {beats} the best PI: IAE {_cost(fz):.6g} against "
            f"{_cost(pi):.6g} deg·s ({100 * rel:+.3g} %)."
        )
        if ff is not None and math.isfinite(_cost(ff)):
            line += f" Velocity feedforward reaches {_cost(ff):.3g} deg·s."
        out.append(line)
    if out:
        out.append(
            "Why: the tracking lag is set by the position loop (its pole near −28 rad/s with the paper's "
            "gains), four decades slower than the speed loop the fuzzy PI adapts; only a controller that "
            "changes the position loop, or feeds the reference's rate forward, moves it (docs/tuning.md)."
        )
    return out


def _g(x: Any, digits: int = 5) -> str:
    return f"{float(x):.{digits}g}" if isinstance(x, (int, float)) else "—"


def section(rows: list[dict[str, Any]]) -> Section:
    """The report's section: the study's table and its verdict."""
    table = Table(
        "Each controller tuned by prp3 tune --study paper (objective: IAE over joints 1 and 3)",
        ["case", "mode", "IAE (deg·s)", "baseline", "lag leg 3 (ms)", "speed PM (deg)", "evaluations", "best"],
        [
            [
                str(r["what"]),
                str(r["mode"]),
                _g(r["cost_deg_s"]),
                _g(r["baseline_cost_deg_s"]),
                _g(1e3 * float(r["lag_leg3_s"]) if isinstance(r.get("lag_leg3_s"), (int, float)) else None, 3),
                _g(r.get("speed_pm_deg"), 3),
                str(r.get("evaluations", "—")),
                ", ".join(f"{k} = {_g(v, 4)}" for k, v in dict(r["best"]).items()),
            ]
            for r in rows
        ],
    )
    return Section("Does any fuzzy PI beat the best PI?", verdict(rows), [table])
