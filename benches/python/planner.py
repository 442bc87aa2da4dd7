"""Python peer benchmark of the planner: sample the paper's gate path (position, velocity,
acceleration; 3 axes) at 10^6 times with prp3, with a plain vectorised numpy implementation
of the same closed form, and with the Robotics Toolbox for Python's ``quintic`` (if
installed). Same work, same run; printed as ratios. Usage:

    python benches/python/planner.py [--n 1000000] [--repeat 7]
"""

from __future__ import annotations

import argparse

import numpy as np

import prp3
from _timing import best_of


def numpy_gate(path: prp3.GatePath, t: np.ndarray) -> tuple[np.ndarray, ...]:
    """The same closed form in vectorised numpy: three quintic segments superposed."""
    p = np.tile(path.start, (t.size, 1))
    v = np.zeros_like(p)
    a = np.zeros_like(p)
    lengths = [seg.distance for seg in path.segments]
    p2 = path.start + [0, 0, path.lift]
    p3 = path.end + [0, 0, path.lower]
    dirs = [p2 - path.start, p3 - p2, path.end - p3]
    for k in range(3):
        T, S, t0 = path.durations[k], lengths[k], path.start_times[k]
        d = dirs[k] / np.linalg.norm(dirs[k])
        g = np.clip((t - t0) / T, 0.0, 1.0)
        h = g**3 * (10 - 15 * g + 6 * g**2)
        hd = 30 * g**2 * (1 - g) ** 2 / T
        hdd = 60 * g * (1 - g) * (1 - 2 * g) / T**2
        p += np.outer(S * h, d)
        v += np.outer(S * hd, d)
        a += np.outer(S * hdd, d)
    return p, v, a


def rtb_gate(path: prp3.GatePath, t: np.ndarray) -> tuple[np.ndarray, ...] | None:
    try:
        from roboticstoolbox.tools.trajectory import quintic
    except Exception:  # noqa: BLE001 - any import failure means "not available"
        return None
    p = np.tile(path.start, (t.size, 1))
    v = np.zeros_like(p)
    a = np.zeros_like(p)
    p2 = path.start + [0, 0, path.lift]
    p3 = path.end + [0, 0, path.lower]
    legs = [(path.start, p2), (p2, p3), (p3, path.end)]
    for k, (q0, qf) in enumerate(legs):
        T, t0 = path.durations[k], path.start_times[k]
        local = np.clip(t - t0, 0.0, T)
        local[-1] = T  # rtb takes the duration from max(t)
        for ax in range(3):
            if q0[ax] == qf[ax]:
                continue
            tr = quintic(0.0, qf[ax] - q0[ax], local)
            p[:, ax] += tr.q
            v[:, ax] += tr.qd
            a[:, ax] += tr.qdd
    return p, v, a


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    path = prp3.paper.gate_path()
    t = np.linspace(0.0, path.duration, args.n)

    tr = path.sample(t)
    ref = numpy_gate(path, t)
    for x, y in zip((tr.position, tr.velocity, tr.acceleration), ref):
        np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-6)
    t_prp3 = best_of(lambda: path.sample(t), args.repeat)
    t_numpy = best_of(lambda: numpy_gate(path, t), args.repeat)
    print(f"gate path, {args.n} samples (p, v, a; 3 axes), best of {args.repeat}")
    print(f"  prp3   {t_prp3 * 1e3:9.2f} ms  {args.n / t_prp3 / 1e6:8.1f} M samples/s")
    print(f"  numpy  {t_numpy * 1e3:9.2f} ms  ratio numpy/prp3 = {t_numpy / t_prp3:.1f}x")
    rtb = rtb_gate(path, t)
    if rtb is None:
        print("  roboticstoolbox-python not installed: skipped")
        return
    for x, y in zip((tr.position, tr.velocity, tr.acceleration), rtb):
        np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-5)
    t_rtb = best_of(lambda: rtb_gate(path, t), max(1, args.repeat // 2))
    print(f"  rtb    {t_rtb * 1e3:9.2f} ms  ratio rtb/prp3 = {t_rtb / t_prp3:.1f}x")


if __name__ == "__main__":
    main()
