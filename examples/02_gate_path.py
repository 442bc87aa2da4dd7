"""02 — The paper's gate-shaped pick-and-place path, with overlapping segments.

Lift 25 mm, traverse 610 mm, lower 25 mm; T1 = 0.1, T2 = 0.2, T3 = 0.1 s overlapped by 0.05 s
at each corner so the whole move takes the paper's 0.3 s. Writes Figs. 3-5 when matplotlib
is installed.
"""

import os
from pathlib import Path

import numpy as np

import prp3

path = prp3.paper.gate_path()
print(path)
print(f"duration {path.duration:.3f} s, segments start at {path.start_times} s")
v, a = path.peaks()
print(f"peak |v| per axis: {np.round(v / 1000, 3)} m/s; peak |a|: {np.round(a / 1000, 1)} m/s^2")

traj = path.sample(n=601)  # a prp3.Trajectory: t (N,), position/velocity/acceleration (N, 3)
print("apex of the path (max z):", traj.position[:, 2].max(), "mm")

# The same path without overlaps stops at each corner and lasts 0.4 s.
stop = prp3.GatePath(path.start, path.end, durations=(0.1, 0.2, 0.1), overlaps=(0.0, 0.0))
print(f"without overlaps: {stop.duration:.3f} s")

# A path sized from per-axis limits instead of durations.
fast = prp3.GatePath.from_limits(path.start, path.end, v_max=3000.0, a_max=30_000.0, blend=0.5)
print(f"from limits (3 m/s, 30 m/s^2): durations {np.round(fast.durations, 4)} s, total {fast.duration:.4f} s")

try:
    from prp3.plot.planner import gate_figures
except ImportError:
    gate_figures = None
if gate_figures is not None:
    out = Path(os.environ.get("PRP3_EXAMPLE_OUT", "."))
    for name, fig in gate_figures(path).items():
        fig.savefig(out / f"{name}.png", dpi=80)
    print("wrote fig3.png, fig4.png, fig5.png to", out)
