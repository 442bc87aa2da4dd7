"""04 — The textbook planar 3-PRP behind the same interface.

Pose (x mm, y mm, phi deg). Inverse and forward kinematics (both assembly modes), the
Jacobian, serial and parallel singularity measures, joint rates along a pose curve, and a
workspace slice. Writes planar_workspace.png when matplotlib is installed.
"""

import os
from pathlib import Path

import numpy as np

import prp3

robot = prp3.paper.planar_robot()
print(robot)
pose = np.array([20.0, -10.0, 15.0])  # x, y in mm; phi in degrees
q = robot.inverse(pose)
print("q at", pose, "=", np.round(q, 4), "mm")
sol = robot.forward_solutions(q)
print("assembly modes:", np.round(sol.assembled, 6), np.round(sol.other, 6))
print("Jacobian dq/d(x, y, phi) [mm/mm, mm/deg]:\n", np.round(robot.jacobian(pose), 4))
s = robot.singularity(pose)
print(f"serial measure {float(s.serial):.4f}, parallel measure {float(s.parallel):.4f}")
print("serial measure near phi = 60 deg:", float(robot.singularity([0.0, 0.0, 59.9]).serial))

# A pose curve with its exact derivatives: a circle of radius 30 mm while turning.
t = np.linspace(0.0, 1.0, 201)
w = 2 * np.pi
position = np.c_[30 * np.cos(w * t), 30 * np.sin(w * t), 20 * np.sin(w * t)]
velocity = np.c_[-30 * w * np.sin(w * t), 30 * w * np.cos(w * t), 20 * w * np.cos(w * t)]
acceleration = -(w**2) * position
jt = robot.joint_rates(position, velocity, acceleration, t=t)
print("slider strokes (mm):", np.round(np.ptp(jt.q, axis=0), 3))

try:
    from prp3.plot.kinematics import workspace_figure
except ImportError:
    workspace_figure = None
if workspace_figure is not None:
    out = Path(os.environ.get("PRP3_EXAMPLE_OUT", "."))
    ws = robot.workspace_slice("xy", at=0.0, u_range=(-200, 200), v_range=(-200, 200), n=121)
    workspace_figure(ws).savefig(out / "planar_workspace.png", dpi=80)
    print("wrote planar_workspace.png to", out)
