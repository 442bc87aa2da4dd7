"""The study's data as CSV files beside the report (written with or without figures), and
the readings of the paper the report links to."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

from .study import Outcome


def _save(path: Path, columns: list[tuple[str, np.ndarray]]) -> None:
    header = ",".join(name for name, _ in columns)
    table = np.column_stack([np.asarray(c, dtype=float) for _, c in columns])
    np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.17g")


def write_csvs(outcome: Outcome, out: Path) -> list[str]:
    """``trajectory.csv`` (platform), ``joints.csv`` (joints and motors) and ``servo.csv``
    (reference, angle and error of every simulated joint and controller) into ``out``."""
    traj, jt = outcome.ref.trajectory, outcome.ref.joints
    axes = "xyz"
    _save(
        out / "trajectory.csv",
        [("t_s", traj.t)]
        + [(f"{a}_mm", traj.position[:, i]) for i, a in enumerate(axes)]
        + [(f"v{a}_mm_s", traj.velocity[:, i]) for i, a in enumerate(axes)]
        + [(f"a{a}_mm_s2", traj.acceleration[:, i]) for i, a in enumerate(axes)],
    )
    _save(
        out / "joints.csv",
        [("t_s", jt.t)]
        + [(f"q{j + 1}_mm", jt.q[:, j]) for j in range(3)]
        + [(f"q{j + 1}_dot_mm_s", jt.q_dot[:, j]) for j in range(3)]
        + [(f"q{j + 1}_ddot_mm_s2", jt.q_ddot[:, j]) for j in range(3)]
        + [(f"motor{j + 1}_deg", jt.motor_angle[:, j]) for j in range(3)],
    )
    cols: list[tuple[str, np.ndarray]] = []
    for (leg, ctrl), run in sorted(outcome.runs.items()):
        r = run.response
        if r is None or len(r) != len(jt.t):
            continue  # a diverged run keeps no response (its metrics.json entry says why)
        name = f"joint{leg}_{ctrl.replace('-', '_')}"  # a CSV column is an identifier
        cols += [(f"{name}_reference_deg", r.reference), (f"{name}_angle_deg", r.output)]
        cols.append((f"{name}_error_deg", r.error))
    written = ["trajectory.csv", "joints.csv"]
    if cols:
        _save(out / "servo.csv", [("t_s", jt.t), *cols])
        written.append("servo.csv")
    return written


def write_readings(out: Path) -> str:
    """Copy the readings of the paper (docs/readings.md, shipped in the package) to ``out``."""
    text = resources.files("prp3").joinpath("data/readings.md").read_text(encoding="utf-8")
    (out / "readings.md").write_text(text, encoding="utf-8")
    return "readings.md"
