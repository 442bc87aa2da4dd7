"""Python peer benchmark of the servo loop. Same work, same run, printed as ratios:

1. The linear PI cascade, 0.3 s on a 10⁻⁵ s grid: prp3's exact closed-loop method
   against scipy ``lsim`` of the same closed loop (balanced realisation built here).
2. The fuzzy-PI cascade: prp3's trapezoidal method (0.3 s) against python-control
   ``nlsys`` + ``input_output_response`` of the same continuous loop with the same lookup
   surface: Radau (rtol 1e-6), and with ``--rk45`` also RK45 (rtol 1e-6, about 6
   minutes), each with its error against a converged run (prp3 at an eighth of its
   step), and prp3 also at 2.5× its step. Radau's long steps damp the fuzzy gains' limit
   cycle (prp3.servo's docs), so its error stays ≈ 1.5·10⁻⁵ deg at any rtol; RK45
   resolves it. The loop rests until the move starts at 0.05 s, so python-control starts
   there from rest; the default ``--horizon 0.25`` runs it to 0.3 s, the whole run,
   measured (a shorter horizon is extrapolated linearly, and says so).
3. The same loop as python-control's *discrete* nonlinear system at the sampled loop's
   stable step (2·10⁻⁸ s, ZOH plant, rectangle integrators): ``--discrete-steps`` steps
   (default 2000) timed and extrapolated to the 1.5·10⁷ steps of a 0.3 s run (running it
   would take hours; the extrapolation is stated).

Usage::

    python benches/python/servo.py [--repeat 5] [--horizon 0.25] [--discrete-steps 2000] [--rk45]
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

import numpy as np
from scipy import signal
from scipy.linalg import matrix_balance

import prp3
from _timing import best_of
from prp3 import _core

NUM = [13.1345, 5.909]
DEN = [1.421e-9, 8.1821e-6, 3.7e-3, 1.3e-3, 0.0]


def quintic(t: np.ndarray) -> np.ndarray:
    g = np.clip((t - 0.05) / 0.2, 0.0, 1.0)
    return 100.0 * g**3 * (10 - 15 * g + 6 * g**2)


def balanced(a, b, c):  # type: ignore[no-untyped-def]
    _, (sc, _) = matrix_balance(a, separate=True)
    return a * (1.0 / sc)[:, None] * sc[None, :], b / sc[:, None], c * sc[None, :]


def closed_loop_ss():  # type: ignore[no-untyped-def]
    n, d = np.array(NUM), np.array(DEN)
    cs, cp, s2 = np.array([40.0, 3.0]), np.array([28.0, 1.8]), np.array([1.0, 0.0, 0.0])
    num = np.polymul(np.polymul(n, cs), cp)
    den = np.polyadd(np.polymul(d, s2), np.polymul(np.polymul(n, cs), np.polyadd(cp, s2)))
    a, b, c, dd = signal.tf2ss(num, den)
    a, b, c = balanced(a, b, c)
    return a, b, c, dd


def linear(repeat: int) -> None:
    t = np.linspace(0.0, 0.3, 30001)
    r = quintic(t)
    sys = closed_loop_ss()
    cascade = prp3.paper.cascade("pi")
    y_ref = signal.lsim(sys, r, t, interp=True)[1]
    y = cascade.simulate(t, r).output
    t_scipy = best_of(lambda: signal.lsim(sys, r, t, interp=True), repeat)
    t_prp3 = best_of(lambda: cascade.simulate(t, r), repeat)
    print(f"PI loop, 0.3 s on a 1e-5 s grid (30001 samples), max |Δθ| = {np.max(np.abs(y - y_ref)):.2e} deg")
    print(f"  scipy lsim        {t_scipy * 1e3:9.2f} ms")
    print(f"  prp3 exact        {t_prp3 * 1e3:9.2f} ms   ({t_scipy / t_prp3:.0f}x faster)")


def gain_lookup():  # type: ignore[no-untyped-def]
    """ΔK_P, ΔK_I of the paper's surface at (E, EC), bilinear like prp3's table."""
    from scipy.interpolate import RegularGridInterpolator

    e_nodes, ec_nodes, up_tab, ui_tab = _core.paper_surface_table(False)
    up_i = RegularGridInterpolator((ec_nodes, e_nodes), up_tab)
    ui_i = RegularGridInterpolator((ec_nodes, e_nodes), ui_tab)
    return lambda E, EC: (float(up_i((EC, E))), float(ui_i((EC, E))))


def plant_ss():  # type: ignore[no-untyped-def]
    """The paper's motor as a balanced state space (A, B, C)."""
    a, b, c, _ = signal.tf2ss(NUM, DEN)
    return balanced(a, b, c)


def fuzzy_loop_nlsys() -> Any:
    """The paper's fuzzy-PI loop as a python-control nonlinear system (the peer's model)."""
    import control as ct

    lookup = gain_lookup()
    a, b, c = plant_ss()
    b, c = b.ravel(), c.ravel()
    cw = c @ a
    cwa = cw @ a
    kpp, kpi, kp0, ki0 = 28.0, 1.8, 40.0, 3.0
    ke, kec, kup, kui = 0.003, 0.0001, 23.0, 0.8

    def ref(t: float) -> tuple[float, float]:
        g = min(max((t - 0.05) / 0.2, 0.0), 1.0)
        q = 100.0 * g**3 * (10 - 15 * g + 6 * g**2)
        qd = 100.0 * 30 * g**2 * (1 - g) ** 2 / 0.2 if 0 < g < 1 else 0.0
        return q, qd

    def control_law(t: float, x: np.ndarray) -> tuple[float, float, float]:
        xp, zp, zs = x[:4], x[4], x[5]
        q, qd = ref(t)
        th, w = c @ xp, cw @ xp
        e = kpp * (q - th) + kpi * zp - w
        # ec = de/dt of the continuous model (u's direct term C_w·B = 0 for this plant).
        ec = kpp * (qd - w) + kpi * (q - th) - cwa @ xp
        E = np.clip(ke * e, -6, 6)
        EC = np.clip(kec * ec, -6, 6)
        up, ui = lookup(E, EC)
        kp = kp0 + kup * up / 60.0
        ki = ki0 + kui * ui / 60.0
        return kp * e + ki * zs, e, q - th

    def updfcn(t: float, x: np.ndarray, u: np.ndarray, params: dict) -> np.ndarray:
        uu, e, eps = control_law(t, x)
        return np.concatenate([a @ x[:4] + b * uu, [eps, e]])

    def outfcn(t: float, x: np.ndarray, u: np.ndarray, params: dict) -> np.ndarray:
        return np.array([c @ x[:4]])

    return ct.nlsys(updfcn, outfcn, inputs=1, outputs=1, states=6, name="fuzzy_pi_loop")


def fuzzy(repeat: int, horizon: float, methods: list[str]) -> float:
    import control as ct

    sys = fuzzy_loop_nlsys()
    # The loop rests until the move starts at 0.05 s, so python-control starts there from
    # rest (the same state prp3 has at 0.05 s) and runs `horizon` s into the move.
    tt = 0.05 + np.linspace(0.0, horizon, int(round(horizon / 1e-5)) + 1)

    def run_ct(method: str) -> np.ndarray:
        # "Radau@H": Radau with steps no longer than H s, short enough to resolve the
        # inner loop's period (≈ 1.0·10⁻⁵ s) and so the gains' limit cycle.
        name, _, cap = method.partition("@")
        kwargs: dict[str, float] = {"rtol": 1e-6, "atol": 1e-9}
        if cap:
            kwargs["max_step"] = float(cap)
        resp = ct.input_output_response(
            sys,
            tt,
            np.zeros_like(tt),
            np.zeros(6),
            solve_ivp_method=name,
            solve_ivp_kwargs=kwargs,
        )
        return np.asarray(resp.outputs).ravel()

    full = abs(0.05 + horizon - 0.3) < 1e-12
    tfull = np.linspace(0.0, 0.3, 30001)
    k0 = 5000

    def prp3_run(step: float | None = None) -> np.ndarray:
        cascade = prp3.paper.cascade("fuzzy-pi") if step is None else prp3.paper.cascade("fuzzy-pi", step_s=step)
        return np.asarray(cascade.simulate(tfull, quintic(tfull)).output[k0 : k0 + tt.size])

    # Accuracy against a converged run: prp3 at an eighth of its preset step (its own
    # method, converged to ≈ 10⁻⁶ deg; rust/tests/servo_limit_cycle.rs checks it against
    # an independent RK4, and python-control's RK45 lands within 3·10⁻⁶ deg of it).
    preset_step = prp3.paper.cascade("fuzzy-pi").step_s
    converged = prp3_run(preset_step / 8)
    err_prp3 = np.max(np.abs(prp3_run() - converged))
    t_prp3 = best_of(lambda: prp3_run(), repeat)
    coarse = 2.5 * preset_step
    err_coarse = np.max(np.abs(prp3_run(coarse) - converged))
    t_coarse = best_of(lambda: prp3_run(coarse), repeat)
    how = "measured: the whole move, the loop rests before 0.05 s" if full else "extrapolated"
    print(f"fuzzy-PI loop, max |θ − converged| over [0.05, {0.05 + horizon:.3f}] s (converged: prp3 at step/8)")
    print(f"  prp3 trapezoidal  {t_prp3:9.3f} s for 0.3 s at {preset_step:.0e} s, error {err_prp3:.1e} deg")
    print(f"  prp3 trapezoidal  {t_coarse:9.3f} s for 0.3 s at {coarse:.0e} s, error {err_coarse:.1e} deg")
    for method in methods:
        t0 = time.perf_counter()
        y_ct = run_ct(method)
        t_ct = time.perf_counter() - t0
        err_ct = np.max(np.abs(y_ct - converged))
        per_03 = t_ct if full else t_ct * 0.3 / horizon
        print(f"  python-control {method:5s}  {t_ct:7.2f} s for {horizon} s -> {per_03:.2f} s per 0.3 s ({how})")
        better, better_coarse = err_prp3 < err_ct, err_coarse < err_ct
        print(
            f"                    error {err_ct:.1e} deg; prp3 is {per_03 / t_prp3:.0f}x faster at the preset"
            f"{' (more accurate)' if better else ''}, {per_03 / t_coarse:.0f}x at {coarse:.0e} s"
            f"{' (more accurate)' if better_coarse else ''}"
        )
    if "Radau" in methods:
        print(
            "  (Radau's steps are far longer than the inner loop's period: it damps the gains' limit cycle,\n"
            "   which starts near 0.124 s here, and follows the unstable smooth trajectory, so no rtol brings\n"
            "   its error below about 1.5e-5 deg. RK45 (--rk45) resolves the cycle.)"
        )
    return t_prp3


def discrete(steps: int, t_prp3: float) -> None:
    """python-control's discrete nonlinear interconnect of the same loop at 2·10⁻⁸ s."""
    import control as ct

    lookup = gain_lookup()
    a, b, c = plant_ss()
    dt = 2e-8
    ad, bd, *_ = signal.cont2discrete((a, b, c, np.zeros((1, 1))), dt, method="zoh")
    bd, c = bd.ravel(), c.ravel()
    cw = c @ a
    kpp, kpi, kp0, ki0 = 28.0, 1.8, 40.0, 3.0
    ke, kec, kup, kui = 0.003, 0.0001, 23.0, 0.8

    def updfcn(t: float, x: np.ndarray, u: np.ndarray, params: dict) -> np.ndarray:
        xp, zp, zs, e_prev = x[:4], x[4], x[5], x[6]
        q = float(u[0])
        th, w = c @ xp, cw @ xp
        e = kpp * (q - th) + kpi * zp - w
        E = np.clip(ke * e, -6, 6)
        EC = np.clip(kec * (e - e_prev) / dt, -6, 6)
        up, ui = lookup(E, EC)
        kp = kp0 + kup * up / 60.0
        ki = ki0 + kui * ui / 60.0
        uu = kp * e + ki * zs
        return np.concatenate([ad @ xp + bd * uu, [zp + dt * (q - th), zs + dt * e, e]])

    def outfcn(t: float, x: np.ndarray, u: np.ndarray, params: dict) -> np.ndarray:
        return np.array([c @ x[:4]])

    sys = ct.nlsys(updfcn, outfcn, inputs=1, outputs=1, states=7, dt=dt, name="fuzzy_pi_discrete")
    tt = 0.05 + np.arange(steps) * dt
    t0 = time.perf_counter()
    ct.input_output_response(sys, tt, quintic(tt), np.zeros(7))
    t_ct = time.perf_counter() - t0
    per_step = t_ct / steps
    n_run = round(0.3 / dt)
    print(f"fuzzy-PI loop; python-control discrete nlsys at {dt:.0e} s, {steps} steps timed")
    print(f"  python-control    {per_step * 1e3:9.3f} ms per step -> {per_step * n_run:.0f} s per 0.3 s (extrapolated)")
    print(f"  prp3 trapezoidal  {t_prp3:9.3f} s for 0.3 s   ({per_step * n_run / t_prp3:.0f}x faster)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--horizon", type=float, default=0.25)
    ap.add_argument("--discrete-steps", type=int, default=2000)
    ap.add_argument("--rk45", action="store_true", help="also time python-control's RK45 (about 6 minutes)")
    ap.add_argument(
        "--radau-max-step",
        type=float,
        default=None,
        help="also time Radau with steps capped at this many s (1e-6 resolves the limit cycle; slow)",
    )
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    linear(args.repeat)
    methods = ["Radau"] + (["RK45"] if args.rk45 else [])
    if args.radau_max_step is not None:
        methods.append(f"Radau@{args.radau_max_step:g}")
    t_prp3 = fuzzy(args.repeat, args.horizon, methods)
    discrete(args.discrete_steps, t_prp3)


if __name__ == "__main__":
    main()
