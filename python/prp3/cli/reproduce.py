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
    p.set_defaults(run=run)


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

    outcome, written = reproduce(args.preset, args.out, args.format, args.force, not args.no_readings, draw, say)
    if args.json:
        print((args.out / "metrics.json").read_text(encoding="utf-8"))
    if not args.quiet:
        print(
            f"wrote {len(written.files)} files to {args.out} in {time.perf_counter() - start:.1f} s "
            f"(open {args.out / 'report.html'})",
            file=sys.stderr,
        )
    return 0
