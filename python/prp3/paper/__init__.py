"""The paper's presets ("Trajectory Tracking Control of 3-PRP Parallel Robot Based on
Fuzzy PI"). Every number traces to the paper or to a reason stated in its docstring; the
readings of ambiguous passages follow ``docs/readings.md``."""

from __future__ import annotations

from .fuzzy import fis
from .kinematics import planar_robot, robot
from .planner import adept_gate_path, gate_path
from .servo import cascade, digital_drive

__all__ = [
    "adept_gate_path",
    "cascade",
    "digital_drive",
    "fis",
    "gate_path",
    "planar_robot",
    "robot",
]
