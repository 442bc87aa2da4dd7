"""``prp3 joints``: the joint trajectories of the paper's robot along a gate path (the
paper's Fig. 6), as CSV and figures."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from .. import paper
from .._files import output_dir
from ..kinematics import SpatialPRP3
from ._options import plots
from .plan import _plain

PRESETS = {"paper": paper.gate_path, "adept": paper.adept_gate_path}


def add_parser(sub: Any) -> None:
    p = sub.add_parser("joints", help="joint trajectories of the paper's robot along a gate path (Fig. 6)")
    p.add_argument("--preset", choices=sorted(PRESETS), default="paper", help="path preset")
    p.add_argument("--out", type=Path, default=Path("prp3-out/joints"), help="output folder")
    p.add_argument("--format", choices=["png", "svg"], default="png", help="figure format")
    p.add_argument("--samples", type=int, default=1201, help="samples over the motion")
    p.add_argument(
        "--transmission",
        type=float,
        default=1.0,
        help="motor degrees per mm of carriage (paper: 1)",
    )
    p.add_argument("--no-plots", action="store_true", help="write only the samples (CSV)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from . import UsageError

    if not 2 <= args.samples <= 10_000_000:
        raise UsageError(f"--samples = {args.samples}: allowed 2 to 10000000")
    out = output_dir("--out", args.out)
    draw = plots("joints", args.no_plots)  # matplotlib imported up front, when drawing
    robot = SpatialPRP3(**{**paper.robot().params, "transmission_deg_per_mm": args.transmission})
    path = PRESETS[args.preset]()
    jt = robot.joint_trajectory(path.sample(n=args.samples))
    out.mkdir(parents=True, exist_ok=True)
    k = jt.transmission_deg_per_mm
    table = np.column_stack([jt.t, jt.q, jt.q_dot, jt.q_ddot, jt.motor_angle])
    header = (
        "t_s,q1_mm,q2_mm,q3_mm,q1_dot_mm_s,q2_dot_mm_s,q3_dot_mm_s,"
        "q1_ddot_mm_s2,q2_ddot_mm_s2,q3_ddot_mm_s2,"
        "motor1_deg,motor2_deg,motor3_deg"
    )
    np.savetxt(out / "joints.csv", table, delimiter=",", header=header, comments="", fmt="%.17g")
    written = ["joints.csv"]
    if draw:
        from ..plot.kinematics import joint_figure, workspace_figure

        joint_figure(jt).savefig(out / f"fig6.{args.format}", dpi=120)
        ws = robot.workspace_slice("xy", at=-450.0, u_range=(-650, 650), v_range=(-650, 650))
        workspace_figure(ws).savefig(out / f"workspace.{args.format}", dpi=120)
        written += [f"fig6.{args.format}", f"workspace.{args.format}"]
    print(f"{robot!r}")
    print(f"strokes (q1, q2, q3) {_plain(np.ptp(jt.q, axis=0))} mm; transmission {k:g} deg/mm")
    print(f"wrote {', '.join(written)} to {out}")
    return 0
