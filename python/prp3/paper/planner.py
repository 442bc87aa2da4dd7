"""The paper's pick-and-place motion (section 2.2)."""

from __future__ import annotations

from .. import _core
from ..planner import GatePath


def gate_path() -> GatePath:
    """The paper's gate path: (305, 0, −450) → (−305, 0, −450) mm, lift and lower 25 mm,
    T1 = 0.1, T2 = 0.2, T3 = 0.1 s, corners overlapped by 0.05 s so the motion lasts the
    printed T = 0.3 s (the printed durations add to 0.4 s; docs/readings.md §1). The traverse
    is 610 mm, the distance between the printed points."""
    return GatePath._wrap(_core.paper_gate_path())


def adept_gate_path() -> GatePath:
    """The Adept 25/305/25 mm cycle the text names: the paper's timing with a 305 mm
    traverse centred on x = 0, (152.5, 0, −450) → (−152.5, 0, −450) mm."""
    return GatePath._wrap(_core.adept_gate_path())
