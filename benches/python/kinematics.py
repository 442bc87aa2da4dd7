"""Python peer benchmark of the kinematics: inverse kinematics and q, q̇, q̈ of the paper's
robot at 10^6 poses of the paper's gate path, with prp3 and with a plain vectorised numpy
implementation of the same closed form. Same work, same run; printed as ratios. Usage:

    python benches/python/kinematics.py [--n 1000000] [--repeat 7]
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import prp3
from _timing import best_of

RHO = 275.0 / math.sqrt(3.0) - 38.0
ANG = np.radians([120.0, 240.0, 0.0])
FOOT = RHO * np.c_[np.cos(ANG), np.sin(ANG)]  # (3, 2): rail foot moved in by r


def numpy_inverse(p: np.ndarray) -> np.ndarray:
    """q_i = z + √(L² − |a_i − p_xy|²), with the same reach check as prp3."""
    dx = FOOT[:, 0] - p[:, :1]
    dy = FOOT[:, 1] - p[:, 1:2]
    w2 = 500.0**2 - dx * dx - dy * dy
    if not (w2 > 0).all():
        raise ValueError("unreachable")
    return p[:, 2:3] + np.sqrt(w2)


def numpy_rates(p: np.ndarray, v: np.ndarray, a: np.ndarray) -> tuple[np.ndarray, ...]:
    """q̇ = ż + g/s, q̈ = z̈ + (ġ − (g/s)²)/s with g = d·ṗ_xy, ġ = d·p̈_xy − |ṗ_xy|²."""
    dx = FOOT[:, 0] - p[:, :1]
    dy = FOOT[:, 1] - p[:, 1:2]
    w2 = 500.0**2 - dx * dx - dy * dy
    if not (w2 > 0).all():
        raise ValueError("unreachable")
    s = np.sqrt(w2)
    sd = (dx * v[:, :1] + dy * v[:, 1:2]) / s
    gd = dx * a[:, :1] + dy * a[:, 1:2] - (v[:, :1] ** 2 + v[:, 1:2] ** 2)
    return p[:, 2:3] + s, v[:, 2:3] + sd, a[:, 2:3] + (gd - sd * sd) / s


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    robot = prp3.paper.robot()
    traj = prp3.paper.gate_path().sample(n=args.n)
    p, v, a = traj.position, traj.velocity, traj.acceleration

    np.testing.assert_allclose(robot.inverse(p), numpy_inverse(p), rtol=1e-12, atol=1e-9)
    jt = robot.joint_trajectory(traj)
    for x, y in zip((jt.q, jt.q_dot, jt.q_ddot), numpy_rates(p, v, a)):
        np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-6)

    t_inv = best_of(lambda: robot.inverse(p), args.repeat)
    t_inv_np = best_of(lambda: numpy_inverse(p), args.repeat)
    t_rate = best_of(lambda: robot.joint_trajectory(traj), args.repeat)
    t_rate_np = best_of(lambda: numpy_rates(p, v, a), args.repeat)
    print(f"paper robot, {args.n} poses of the gate path, best of {args.repeat}")
    print(
        f"  inverse          prp3 {t_inv * 1e3:8.2f} ms ({args.n / t_inv / 1e6:6.1f} M/s)"
        f"  numpy {t_inv_np * 1e3:8.2f} ms  ratio numpy/prp3 = {t_inv_np / t_inv:.1f}x"
    )
    print(
        f"  q, q_dot, q_ddot prp3 {t_rate * 1e3:6.2f} ms ({args.n / t_rate / 1e6:6.1f} M/s)"
        f"  numpy {t_rate_np * 1e3:8.2f} ms  ratio numpy/prp3 = {t_rate_np / t_rate:.1f}x"
    )


if __name__ == "__main__":
    main()
