"""``prp3 reproduce``: redo the paper's study and write the report, figures and
metrics.json (prp3's main job)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from .. import __version__
from ._options import plots, progress


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "reproduce",
        help="redo the paper's study: figures, report.html/md, metrics.json",
        description="Plan the paper's gate path, compute the joint trajectories, simulate joints 1-3 "
        "under PI and fuzzy PI, run the reading study, and write the report.",
    )
    p.add_argument("--out", type=Path, default=Path("prp3-out"), help="output folder (default ./prp3-out)")
    p.add_argument("--preset", default="paper", help="built-in preset (paper, adept) or a TOML file")
    p.add_argument("--format", choices=["png", "svg"], default="png", help="figure format")
    p.add_argument("--json", action="store_true", help="also print metrics.json to stdout")
    p.add_argument("--force", action="store_true", help="replace the contents of a non-empty --out")
    p.add_argument("--no-readings", action="store_true", help="skip the reading study")
    p.add_argument("--no-plots", action="store_true", help="no figures (the report, metrics.json and CSVs still)")
    p.add_argument("--quiet", action="store_true", help="no progress display (there is none in pipes either)")
    p.add_argument(
        "--tune-study",
        type=Path,
        default=None,
        metavar="DIR",
        help="add the tuning study (does any fuzzy PI beat the best PI?): read DIR/study.json, "
        "or run prp3 tune --study paper into DIR first (resumable; see --tune-budget, --tune-samples)",
    )
    p.add_argument("--tune-budget", type=int, default=300, help="evaluations per tuning case (default 300)")
    p.add_argument("--tune-samples", type=int, default=32, help="perturbed plants of the robust cases (default 32)")
    p.set_defaults(run=run)


def _tuning(args: argparse.Namespace, say: Any) -> list[dict[str, Any]] | None:
    """The tuning study's rows: read, or run first (None without ``--tune-study``)."""
    from ..reproduce.tuning import load_study, run_study
    from . import UsageError

    if args.tune_study is None:
        return None
    if (args.tune_study / "study.json").is_file():
        return load_study(args.tune_study)
    if args.tune_budget < 1 or args.tune_samples < 1:
        got = f"{args.tune_budget}, {args.tune_samples}"
        raise UsageError(f"--tune-budget and --tune-samples: allowed integers >= 1 (got {got})")
    say(f"tuning study into {args.tune_study} ({args.tune_budget} evaluations a case)")
    return run_study(args.tune_study, args.tune_budget, args.tune_samples, None, args.quiet)


def run(args: argparse.Namespace) -> int:
    from ..reproduce import run as reproduce

    start = time.perf_counter()
    draw = plots("reproduce", args.no_plots)
    show = progress(args.quiet)
    if not args.quiet:
        print(f"prp3 {__version__} reproduce: preset {args.preset!r} into {args.out}", file=sys.stderr, flush=True)

    def say(msg: str) -> None:
        if show:
            print(f"[{time.perf_counter() - start:6.1f} s] {msg}", file=sys.stderr, flush=True)

    rows = _tuning(args, say)
    outcome, written = reproduce(args.preset, args.out, args.format, args.force, not args.no_readings, draw, say, rows)
    if args.json:
        print((args.out / "metrics.json").read_text(encoding="utf-8"))
    if not args.quiet:
        print(
            f"wrote {len(written.files)} files to {args.out} in {time.perf_counter() - start:.1f} s "
            f"(open {args.out / 'report.html'})",
            file=sys.stderr,
        )
    return 0
