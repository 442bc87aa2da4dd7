"""03 — The paper's robot: joint trajectories of the gate path (the paper's Fig. 6).

Inverse kinematics of the spatial translational 3-PRP along the paper's pick-and-place
path; q, q̇, q̈ of the three carriages in closed form; forward kinematics back; the joint →
motor factor; what an unreachable path reports. Writes fig6.png and a workspace slice when
matplotlib is installed.
"""

import os
from pathlib import Path

import numpy as np

import prp3

robot = prp3.paper.robot()
print(robot)
print("q at the start point (305, 0, -450) mm:", np.round(robot.inverse([305.0, 0.0, -450.0]), 3), "mm")

traj = prp3.paper.gate_path().sample(n=601)
jt = robot.joint_trajectory(traj)  # t (N,), q, q_dot, q_ddot (N, 3): legs 1, 2, 3
print("strokes (mm):", np.round(np.ptp(jt.q, axis=0), 2))
print("peak |q_dot| (m/s):", np.round(np.abs(jt.q_dot).max(axis=0) / 1000, 3))
print("peak |q_ddot| (m/s^2):", np.round(np.abs(jt.q_ddot).max(axis=0) / 1000, 1))
print("legs 1 and 2 equal on y = 0:", np.allclose(jt.q[:, 0], jt.q[:, 1], atol=1e-9))
print(f"motor angles use {jt.transmission_deg_per_mm} deg/mm; leg 3 spans {np.ptp(jt.motor_angle[:, 2]):.2f} deg")

back = robot.forward(jt.q)
print("forward(inverse(p)) - p, max |error|:", float(np.abs(back - traj.position).max()), "mm")
print("condition number along the path:", np.round(robot.condition(traj.position)[[0, 300, 600]], 3))

try:
    robot.joint_trajectory(prp3.GatePath([305, 0, -450], [1005, 0, -450]).sample(n=401))
except prp3.UnreachablePoseError as err:
    print("unreachable:", err)

try:
    from prp3.plot.kinematics import joint_figure, workspace_figure
except ImportError:
    joint_figure = None
if joint_figure is not None:
    out = Path(os.environ.get("PRP3_EXAMPLE_OUT", "."))
    joint_figure(jt).savefig(out / "fig6.png", dpi=80)
    # The rails are vertical, so the reachable region is the same at every height.
    ws = robot.workspace_slice("xy", at=-450.0, u_range=(-650, 650), v_range=(-650, 650), n=121)
    workspace_figure(ws).savefig(out / "workspace_xy.png", dpi=80)
    print("wrote fig6.png, workspace_xy.png to", out)
