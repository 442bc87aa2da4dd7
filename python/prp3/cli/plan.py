"""``prp3 plan``: plan a gate path and write its figures (the paper's Figs. 3–5) and
its samples."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core, paper
from .._files import output_dir
from ..planner import GatePath
from ._options import plots

PRESETS = {"paper": paper.gate_path, "adept": paper.adept_gate_path}


def add_parser(sub: Any) -> None:
    p = sub.add_parser("plan", help="plan the gate path and write Figs. 3-5 and its samples")
    p.add_argument("--preset", choices=sorted(PRESETS), default="paper", help="path preset")
    p.add_argument("--out", type=Path, default=Path("prp3-out/plan"), help="output folder")
    p.add_argument("--format", choices=["png", "svg"], default="png", help="figure format")
    p.add_argument("--samples", type=int, default=1201, help="samples over the motion")
    p.add_argument("--no-plots", action="store_true", help="write only the samples (CSV)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from . import UsageError

    if not 2 <= args.samples <= _core.MAX_SAMPLES:
        raise UsageError(f"--samples = {args.samples}: allowed 2 to {_core.MAX_SAMPLES}")
    out = output_dir("--out", args.out)
    draw = plots("plan", args.no_plots)  # matplotlib imported up front, when drawing
    path: GatePath = PRESETS[args.preset]()
    traj = path.sample(n=args.samples)
    out.mkdir(parents=True, exist_ok=True)
    table = np.column_stack([traj.t, traj.position, traj.velocity, traj.acceleration])
    header = "t_s,x_mm,y_mm,z_mm,vx_mm_s,vy_mm_s,vz_mm_s,ax_mm_s2,ay_mm_s2,az_mm_s2"
    np.savetxt(out / "trajectory.csv", table, delimiter=",", header=header, comments="", fmt="%.17g")
    written = ["trajectory.csv"]
    if draw:
        from ..plot.planner import gate_figures

        for name, fig in gate_figures(path, n=args.samples).items():
            fname = f"{name}.{args.format}"
            fig.savefig(out / fname, dpi=120)
            written.append(fname)
    v, a = path.peaks()
    print(f"{path!r}")
    print(
        f"duration {path.duration:.6g} s; peak |v| per axis (x, y, z) {_plain(v / 1000)} m/s; "
        f"peak |a| per axis {_plain(a / 1000)} m/s^2"
    )
    print(f"wrote {', '.join(written)} to {out}")
    return 0


def _plain(values: Any) -> str:
    """Numbers as a user reads them: '5.72, 0, 1.2' (not numpy's array or np.float64 repr)."""
    return ", ".join(f"{float(x):.4g}" for x in np.asarray(values).ravel())
