"""Servo simulation against independent references: the closed loop built here from the
paper's transfer functions by polynomial algebra and simulated by scipy, metrics
recomputed here with numpy, and scipy's cont2discrete."""

from __future__ import annotations

import pickle
from typing import Any

import numpy as np
import pytest
from scipy import signal
from scipy.linalg import matrix_balance

import prp3
from prp3.errors import DivergenceError, InvalidParameterError, UnstableLoopError

NUM = [13.1345, 5.909]
DEN = [1.421e-9, 8.1821e-6, 3.7e-3, 1.3e-3, 0.0]


def quintic(t: np.ndarray, t0: float = 0.05, dur: float = 0.2, s: float = 100.0) -> np.ndarray:
    g = np.clip((t - t0) / dur, 0.0, 1.0)
    return s * g**3 * (10 - 15 * g + 6 * g**2)


def closed_loop_tf() -> tuple[np.ndarray, np.ndarray]:
    """θ/r of the cascade: T = G·C_s·C_p / (1 + G·C_s·(C_p + s)) with G = N/D,
    C_s = (40s + 3)/s, C_p = (28s + 1.8)/s, the speed w = sθ."""
    n, d = np.array(NUM), np.array(DEN)
    cs, cp = np.array([40.0, 3.0]), np.array([28.0, 1.8])
    num = np.polymul(np.polymul(n, cs), cp)
    s2 = np.array([1.0, 0.0, 0.0])
    den = np.polyadd(np.polymul(d, s2), np.polymul(np.polymul(n, cs), np.polyadd(cp, s2)))
    return num, den


def reference_response(t: np.ndarray, r: np.ndarray) -> np.ndarray:
    """scipy lsim (FOH input) of the balanced companion realisation of T(s)."""
    num, den = closed_loop_tf()
    a, b, c, d = signal.tf2ss(num, den)
    _, (sc, _) = matrix_balance(a, separate=True)
    a = a * (1.0 / sc)[:, None] * sc[None, :]
    b = b / sc[:, None]
    c = c * sc[None, :]
    _, y, _ = signal.lsim((a, b, c, d), r, t, interp=True)
    return np.asarray(y)


def np_metrics(t: np.ndarray, y: np.ndarray, r: np.ndarray) -> dict[str, float]:
    e = y - r
    T = t[-1] - t[0]
    out = {
        "mean_error_deg": np.trapezoid(e, t) / T,
        "rms_error_deg": np.sqrt(np.trapezoid(e * e, t) / T),
        "max_abs_error_deg": np.max(np.abs(e)),
    }
    taus = np.round(np.arange(0, 10001) * 1e-5, 10)
    best, cost = 0.0, np.inf
    for tau in taus[::100]:
        m = t - t[0] >= tau - 1e-12
        c = np.mean((y[m] - np.interp(t[m] - tau, t, r)) ** 2)
        if c < cost:
            best, cost = tau, c
    # Every candidate within ±3 ms of the coarse best: wider than any search step of
    # prp3's coarse-to-fine scan, so this checks that the scan finds the fine minimum.
    for tau in taus[(taus >= best - 3e-3 - 1e-12) & (taus <= best + 3e-3 + 1e-12)]:
        m = t - t[0] >= tau - 1e-12
        c = np.mean((y[m] - np.interp(t[m] - tau, t, r)) ** 2)
        if c < cost:
            best, cost = tau, c
    out["lag_s"] = best
    band = 0.02 * (r.max() - r.min())
    outside = np.nonzero(np.abs(e) > band)[0]
    out["adjustment_time_s"] = (
        np.nan if outside.size and outside[-1] == len(t) - 1 else (t[outside[-1] + 1] - t[0] if outside.size else 0.0)
    )
    return out


@pytest.fixture(scope="module")
def pi_run() -> tuple[np.ndarray, np.ndarray, prp3.ServoResponse]:
    t = np.linspace(0.0, 0.45, 45001)
    r = quintic(t)
    return t, r, prp3.paper.cascade("pi").simulate(t, r)


def test_pi_cascade_matches_scipy_on_the_closed_loop(pi_run) -> None:
    t, r, res = pi_run
    y = reference_response(t, r)
    stroke = 100.0
    assert np.array_equal(res.t, t)
    assert np.max(np.abs(res.output - y)) <= 1e-6 * stroke
    np.testing.assert_allclose(res.error, res.output - res.reference, rtol=0, atol=1e-12)


def test_pi_metrics_match_numpy_metrics_of_the_scipy_response(pi_run) -> None:
    t, r, res = pi_run
    mine = res.metrics()
    ref = np_metrics(t, reference_response(t, r), r)
    for k in ("mean_error_deg", "rms_error_deg", "max_abs_error_deg"):
        assert abs(mine[k] - ref[k]) <= 1e-6 * 100.0, (k, mine[k], ref[k])
    assert mine["lag_s"] == pytest.approx(ref["lag_s"], abs=1e-9)
    assert mine["adjustment_time_s"] == pytest.approx(ref["adjustment_time_s"], abs=1e-9)
    # The paper-notes' first analysis: lag ≈ 33 ms, settling after the move ≈ 0.055 s.
    assert 0.031 <= mine["lag_s"] <= 0.035
    assert mine["settling_time_s"] == pytest.approx(0.055, abs=0.005)


def test_speed_error_is_accurate_relative_to_the_speed(pi_run) -> None:
    # e = w_r − w cancels two speeds near 800 deg/s: check it against the scipy response
    # with a tolerance scaled by |w| (paper-notes §4).
    t, r, res = pi_run
    y = reference_response(t, r)
    w_ref = np.gradient(y, t)
    scale = np.max(np.abs(res.speed))
    inner = slice(100, -100)
    assert np.max(np.abs(res.speed[inner] - w_ref[inner])) <= 1e-3 * scale
    assert np.max(np.abs(res.speed_error)) < 1e-4 * scale


def test_halving_the_step_changes_no_metric_by_more_than_0_1_percent() -> None:
    t = np.linspace(0.0, 0.3, 3001)
    r = quintic(t)
    for controller, step in (("pi", 1e-5), ("fuzzy-pi", 2e-7)):
        a = prp3.paper.cascade(controller, step_s=step).simulate(t, r).metrics()
        b = prp3.paper.cascade(controller, step_s=step / 2).simulate(t, r).metrics()
        for k in ("mean_error_deg", "rms_error_deg", "max_abs_error_deg", "lag_s"):
            assert abs(a[k] - b[k]) <= 1e-3 * abs(b[k]), (controller, k, a[k], b[k])


@pytest.mark.parametrize("method", ["zoh", "foh", "tustin"])
def test_discretisation_matches_scipy_cont2discrete(method: str) -> None:
    a, b, c, d = prp3.servo.realise(NUM, DEN)
    dt = 1e-5
    phi, g0, g1 = prp3.servo.discretise(a, b, dt, method)
    sc_method = {"zoh": "zoh", "foh": "foh", "tustin": "bilinear"}[method]
    ad, bd, cd, dd, _ = signal.cont2discrete((a, b.reshape(-1, 1), c.reshape(1, -1), [[d]]), dt, method=sc_method)
    # Convert prp3's (Φ, Γ₀, Γ₁) to scipy's state convention.
    if method == "zoh":
        bd_mine, dd_mine = g0, np.zeros((1, 1))
    elif method == "foh":
        bd_mine, dd_mine = g0 + phi @ g1, c.reshape(1, -1) @ g1
    else:
        bd_mine = 2 * g0
        dd_mine = c.reshape(1, -1) @ bd_mine / 2
    np.testing.assert_allclose(phi, ad, rtol=1e-9, atol=1e-12 * np.abs(ad).max())
    np.testing.assert_allclose(bd_mine, bd, rtol=1e-8, atol=1e-12 * np.abs(bd).max())
    np.testing.assert_allclose(dd_mine, dd, rtol=1e-8, atol=1e-15)


def test_realisation_has_the_motor_frequency_response() -> None:
    a, b, c, d = prp3.servo.realise(NUM, DEN)
    w = np.logspace(-1, 7, 17)
    _, h = signal.freqs(NUM, DEN, worN=w)
    mine = np.array([c @ np.linalg.solve(1j * wi * np.eye(4) - a, b) + d for wi in w])
    np.testing.assert_allclose(mine, h, rtol=1e-9)


def test_fuzzy_with_zero_surface_equals_pi_bit_for_bit() -> None:
    t = np.linspace(0.0, 0.05, 501)
    r = quintic(t, t0=0.01, dur=0.04, s=10.0)
    fz = prp3.paper.cascade("fuzzy-pi", surface="zero").simulate(t, r)
    pi = prp3.paper.cascade("pi", method="trapezoidal").simulate(t, r)
    for k in ("output", "speed", "speed_error", "u", "kp", "ki"):
        assert np.array_equal(getattr(fz, k), getattr(pi, k)), k


def test_fuzzy_pi_schedules_its_gains() -> None:
    t = np.linspace(0.0, 0.3, 3001)
    res = prp3.paper.cascade("fuzzy-pi").simulate(t, quintic(t))
    m = res.metrics()
    assert m["kp_max"] > m["kp_min"] > 0
    assert res.kp.shape == t.shape and not np.all(res.kp == res.kp[0])


def test_gain_swings_count_a_square_wave_and_nothing_on_a_smooth_gain() -> None:
    t = np.arange(200_001) * 1e-6
    # Two periods in 0.2 s: up, down, up, down is three swings (reaching a band first is none).
    smooth = 40.0 + 5.0 * np.sin(2 * np.pi * 10.0 * t)
    # A 50 kHz square wave between 30 and 50 from 0.1 s: two swings a period.
    square = np.where(t > 0.1, 40.0 + 10.0 * np.sign(np.sin(2 * np.pi * 5e4 * t + 0.1)), 40.0)
    z = np.zeros_like(t)

    def response(kp: np.ndarray) -> prp3.servo.ServoResponse:
        return prp3.servo.ServoResponse(t, z, z, z, z, z, z, z, kp, kp)

    assert response(smooth).gain_swings()["swings"] == 3
    sq = response(square).gain_swings("ki")
    assert sq["swings"] == pytest.approx(2 * 5e4 * 0.1, abs=2)
    assert sq["first_swing_s"] == pytest.approx(0.1, abs=2e-5)
    assert (sq["low"], sq["high"]) == (35.0, 45.0)
    assert response(np.full_like(t, 40.0)).gain_swings()["swings"] == 0
    for kwargs, name in (({"gain": "kd"}, "gain"), ({"fraction": 0.5}, "fraction")):
        with pytest.raises(InvalidParameterError) as info:
            response(smooth).gain_swings(**kwargs)
        assert info.value.parameter == name
    # Gains that cannot be counted: non-finite, or not one per time.
    bad = smooth.copy()
    bad[7] = np.nan
    with pytest.raises(InvalidParameterError) as info:
        response(bad).gain_swings()
    assert info.value.parameter == "kp"
    # Not one gain per time: refused when the response is made.
    with pytest.raises(InvalidParameterError) as info:
        prp3.servo.ServoResponse(t, z, z, z, z, z, z, z, smooth[:-1], smooth)
    assert info.value.parameter == "kp"


def test_fuzzy_gains_chatter_at_the_inner_loop_frequency_from_mid_move() -> None:
    # Recorded every 10⁻⁶ s: ten samples per inner period (≈ 1.03·10⁻⁵ s).
    res = prp3.paper.cascade("fuzzy-pi").simulate_leg(3, record_step_s=1e-6)
    sw = res.gain_swings()
    assert 0.05 < sw["first_swing_s"] < 0.2
    # Two swings per inner period for at least 0.05 s in all.
    assert sw["swings"] > 2 * 0.05 / 1.03e-5
    assert prp3.paper.cascade("pi").simulate_leg(3, record_step_s=1e-6).gain_swings()["swings"] == 0
    # The run's own count (every gain update, the schedule's range) does not depend on the
    # recording; the recorded range is a little narrower, so it counts about as many.
    m, coarse = res.metrics(), prp3.paper.cascade("fuzzy-pi").simulate_leg(3, record_step_s=1e-4).metrics()
    assert (m["kp_swings"], m["kp_first_swing_s"]) == (coarse["kp_swings"], coarse["kp_first_swing_s"])
    assert m["kp_swings"] == pytest.approx(sw["swings"], rel=0.02)
    assert abs(m["kp_first_swing_s"] - sw["first_swing_s"]) < 1e-3
    pm = prp3.paper.cascade("pi").simulate_leg(3).metrics()
    assert pm["kp_swings"] == 0 and np.isnan(pm["kp_first_swing_s"])


def test_digital_drive_retunes_the_fuzzy_pi_and_runs() -> None:
    kp, ki = 1.25e-3, 0.25
    drive = prp3.paper.digital_drive("fuzzy-pi")
    assert drive.stability().stable
    m = drive.simulate_leg(3).metrics()
    # The gains move by the paper's fractions of the base PI (its K_P spans 20.7…60.4 on 40).
    assert 0.5 < m["kp_min"] / kp < 0.8 and 1.3 < m["kp_max"] / kp < 1.52
    assert 0.5 < m["ki_min"] / ki < 1.0 < m["ki_max"] / ki < 1.52
    pi = prp3.paper.digital_drive("pi").simulate_leg(3).metrics()
    assert abs(m["rms_error_deg"] - pi["rms_error_deg"]) < 0.01 * pi["rms_error_deg"]


def test_ec_filter_calms_the_drives_fuzzy_gains() -> None:
    # The drive differences e at 20 kHz, and its ec-dependent gains chatter: hundreds of
    # K_P swings on leg 3, with or without the encoder's quantisation. A 1 ms low-pass on
    # ec cuts them to about a fifth and leaves the tracking within 0.1 %.
    base = prp3.paper.digital_drive("fuzzy-pi").simulate_leg(3).metrics()
    calm = prp3.paper.digital_drive("fuzzy-pi", ec_filter_s=1e-3).simulate_leg(3).metrics()
    assert base["kp_swings"] > 300 and calm["kp_swings"] < 0.3 * base["kp_swings"]
    assert abs(calm["rms_error_deg"] / base["rms_error_deg"] - 1.0) < 1e-3
    # Off (0) is no filter, bit for bit; the model's exact rate has nothing to filter.
    off = prp3.paper.digital_drive("fuzzy-pi", ec_filter_s=0.0).simulate_leg(3)
    assert np.array_equal(off.kp, prp3.paper.digital_drive("fuzzy-pi").simulate_leg(3).kp)
    for kw in ({"ec_filter_s": -1e-3}, {"ec_filter_s": np.nan}, {"ec_filter_s": 1e-3, "ec": "analytic"}):
        with pytest.raises(InvalidParameterError) as info:
            prp3.paper.digital_drive("fuzzy-pi", **kw)
        assert info.value.parameter == "ec_filter_s"


def test_literal_reading_diverges_with_the_time() -> None:
    t = np.linspace(0.0, 0.3, 3001)
    with pytest.raises(DivergenceError) as info:
        prp3.paper.cascade("fuzzy-pi", output_scaling="raw").simulate(t, quintic(t))
    assert 0.069 < info.value.time < 0.073


def test_sampled_loop_is_checked_before_it_runs() -> None:
    t = np.linspace(0.0, 0.01, 101)
    with pytest.raises(UnstableLoopError) as info:
        prp3.paper.cascade("pi", method="sampled", step_s=1e-6).simulate(t, quintic(t))
    assert info.value.max_stable_step == pytest.approx(3.1e-8, rel=0.03)
    assert prp3.paper.cascade("pi").max_stable_step() == pytest.approx(3.1e-8, rel=0.03)
    with pytest.raises(DivergenceError) as div:
        prp3.paper.cascade("pi", method="sampled", step_s=5e-8, allow_unstable=True).simulate(
            np.linspace(0.0, 0.3, 301), quintic(np.linspace(0.0, 0.3, 301))
        )
    assert 0.0 < div.value.time < 0.3


def test_paper_legs_run_with_the_reference_inside_rust() -> None:
    for leg in (1, 3):
        pi = prp3.paper.cascade("pi").simulate_leg(leg)
        fz = prp3.paper.cascade("fuzzy-pi").simulate_leg(leg)
        assert pi.t[-1] == pytest.approx(0.3)
        np.testing.assert_allclose(pi.reference, fz.reference, atol=1e-12)
        stroke = np.ptp(pi.reference)
        assert stroke > 150
        assert abs(pi.metrics()["mean_error_deg"]) < stroke


def test_options_beyond_the_paper() -> None:
    t = np.linspace(0.0, 0.01, 101)
    r = quintic(t, t0=0.0, dur=0.01, s=1.0)
    kw = dict(method="sampled", angle_noise_deg=1e-3, seed=3)
    a = prp3.paper.cascade("pi", **kw).simulate(t, r)
    b = prp3.paper.cascade("pi", **kw).simulate(t, r)
    assert np.array_equal(a.output, b.output)
    c = prp3.paper.cascade("pi", **dict(kw, seed=4)).simulate(t, r)
    assert not np.array_equal(a.output, c.output)
    s = prp3.paper.cascade("pi", method="sampled", saturation=0.01, anti_windup="clamping")
    assert np.all(np.abs(s.simulate(t, r).u) <= 0.01)
    ff = prp3.paper.cascade("pi", velocity_feedforward=1.0).simulate(t, r).metrics()
    nf = prp3.paper.cascade("pi").simulate(t, r).metrics()
    assert ff["rms_error_deg"] < nf["rms_error_deg"]


def saturating_pi_reference(
    anti_windup: str,
    t: np.ndarray,
    limit: float,
    kb: float,
    inside: bool = False,
    plant: tuple[list[float], list[float]] = (NUM, DEN),
    speed_pi: tuple[float, float] = (40.0, 3.0),
    move: tuple[float, float] = (0.5, 0.002),
    ka: float = 0.0,
    kv: float = 0.0,
) -> np.ndarray:
    """θ(t) of the PI cascade with |u| ≤ limit, by scipy's Radau on the continuous loop
    built here: the motor's balanced companion realisation (the paper's by default), the
    position PI 28 + 1.8/s, the speed PI (K_P, K_I) = `speed_pi`, velocity and acceleration
    feedforward k_v ṙ, k_a r̈ on a quintic of `move` = (stroke deg, duration s) and the anti-windup scheme
    written out (clamping: hold the integrator while saturated with the error pushing
    further; back-calculation: ż = e + (k_b/K_I)(u − u_raw), or with the gain inside the
    integral, u = K_P e + z, ż = K_I e + k_b (u − u_raw))."""
    from scipy.integrate import solve_ivp

    a, b, c, _ = signal.tf2ss(*plant)
    _, (sc, _) = matrix_balance(a, separate=True)
    a = a * (1.0 / sc)[:, None] * sc[None, :]
    b, c = (b / sc[:, None]).ravel(), (c * sc[None, :]).ravel()
    cw = c @ a  # w = θ' (c·b = 0: relative degree ≥ 2)
    n = a.shape[0]
    kp, ki = speed_pi
    stroke, dur = move

    def rhs(tt: float, state: np.ndarray) -> np.ndarray:
        x, z_eps, z = state[:n], state[n], state[n + 1]
        g = min(max(tt / dur, 0.0), 1.0)
        r = stroke * g**3 * (10 - 15 * g + 6 * g**2)
        rd = stroke * 30.0 * g**2 * (1 - g) ** 2 / dur
        rdd = stroke * 60.0 * g * (1 - g) * (1 - 2 * g) / dur**2
        eps = r - c @ x
        e = 28.0 * eps + 1.8 * z_eps + kv * rd - cw @ x
        u_raw = kp * e + (z if inside else ki * z) + ka * rdd
        u = min(max(u_raw, -limit), limit)
        dz = ki * e if inside else e
        if anti_windup == "clamping" and u != u_raw and (u_raw > u) == (e > 0):
            dz = 0.0
        elif anti_windup == "back-calculation":
            dz += (kb if inside else kb / ki) * (u - u_raw)
        return np.concatenate([a @ x + b * u, [eps, dz]])

    sol = solve_ivp(rhs, (t[0], t[-1]), np.zeros(n + 2), method="Radau", t_eval=t, rtol=1e-10, atol=1e-12)
    assert sol.status == 0
    return np.asarray(c @ sol.y[:n])


@pytest.mark.parametrize("integral_form", ["outside", "inside"])
@pytest.mark.parametrize(("anti_windup", "tol"), [("none", 2e-7), ("clamping", 2e-7), ("back-calculation", 5e-6)])
def test_trapezoidal_saturation_matches_scipy_on_the_saturating_pi_loop(
    anti_windup: str, tol: float, integral_form: str
) -> None:
    # 0.5 deg in 2 ms with |u| ≤ 0.004: saturated from ≈ 0.3 ms to ≈ 7 ms. The trapezoidal
    # method reads the saturation at each step's start (first order where it switches).
    # With the gain inside the integral the saturated step is another algebra (a 2 × 2
    # solve, see trapezoid.rs), though with fixed gains the same loop.
    t = np.linspace(0.0, 0.012, 12001)
    g = np.clip(t / 0.002, 0.0, 1.0)
    q = 0.5 * g**3 * (10 - 15 * g + 6 * g**2)
    limit, kb = 0.004, 2000.0
    kw = dict(
        method="trapezoidal",
        saturation=limit,
        anti_windup=anti_windup,
        back_calculation_gain=kb,
        integral_form=integral_form,
    )
    r = prp3.paper.cascade("pi", **kw).simulate(t, q)
    ref = saturating_pi_reference(anti_windup, t, limit, kb, inside=integral_form == "inside")
    assert np.max(np.abs(r.output - ref)) < tol
    assert np.max(np.abs(r.u)) == limit
    # Each scheme is told apart from integrating regardless by far more than the tolerance.
    if anti_windup != "none":
        free = prp3.paper.cascade("pi", **dict(kw, anti_windup="none")).simulate(t, q)
        assert np.max(np.abs(free.output - r.output)) > 10 * tol


# A well-damped motor (100/(s(0.01 s + 1)), speed PI 0.1 + 2/s): the loop saturates once,
# on the way up, and stays there for ≈ 0.17 s, where the paper's lightly damped loop
# chatters at the limit (≈ 150 switches in 12 ms). So each term of the saturated step acts
# for thousands of steps: with back-calculation the integrator settles at z ≈ u − K_P e,
# and where it settles decides when the loop leaves the limit (scaling the k_b·u term of
# the reference by 0.9 moves θ by 0.01 deg, 10⁵ times the tolerance). One case adds
# acceleration feedforward, whose k_a r̈ enters u_raw and the back-calculation.
DAMPED = dict(plant=([100.0], [0.01, 1.0, 0.0]), speed_pi=(0.1, 2.0), move=(10.0, 0.05))
# The same motor and speed PI as cascade options.
DAMPED_MOTOR = dict(plant_num=[100.0], plant_den=[0.01, 1.0, 0.0], speed_kp=0.1, speed_ki=2.0)


def damped_move(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q̇, q̈ of DAMPED's move (10 deg in 0.05 s, a 3-4-5 quintic) at the times t."""
    stroke, dur = DAMPED["move"]
    g = np.clip(t / dur, 0.0, 1.0)
    inside = (t > 0) & (t < dur)
    return (
        stroke * g**3 * (10 - 15 * g + 6 * g**2),
        np.where(inside, stroke * 30.0 * g**2 * (1 - g) ** 2 / dur, 0.0),
        np.where(inside, stroke * 60.0 * g * (1 - g) * (1 - 2 * g) / dur**2, 0.0),
    )


@pytest.mark.parametrize("integral_form", ["outside", "inside"])
@pytest.mark.parametrize(
    ("anti_windup", "ka"), [("none", 0.0), ("clamping", 0.0), ("back-calculation", 0.0), ("back-calculation", 1e-3)]
)
def test_trapezoidal_saturation_matches_scipy_on_a_well_damped_motor(
    anti_windup: str, ka: float, integral_form: str
) -> None:
    t = np.linspace(0.0, 0.3, 30001)
    q, qd, qdd = damped_move(t)
    limit, kb = 0.5, 20.0
    kw = dict(
        DAMPED_MOTOR,
        method="trapezoidal",
        step_s=2.5e-6,
        saturation=limit,
        anti_windup=anti_windup,
        back_calculation_gain=kb,
        integral_form=integral_form,
        acceleration_feedforward=ka,
    )
    r = prp3.paper.cascade("pi", **kw).simulate(t, q, qd, qdd)
    ref = saturating_pi_reference(anti_windup, t, limit, kb, integral_form == "inside", ka=ka, **DAMPED)
    # First order where the limit switches (clamping: 5·10⁻⁷ deg, the others 2·10⁻⁸).
    assert np.max(np.abs(r.output - ref)) < 1e-6
    on = np.abs(r.u) == limit
    assert on.mean() > 0.1 and 1 <= np.count_nonzero(np.diff(on)) <= 8
    if anti_windup != "none":
        free = prp3.paper.cascade("pi", **dict(kw, anti_windup="none")).simulate(t, q, qd, qdd)
        assert np.max(np.abs(free.output - r.output)) > 1e-3


def test_sampled_references_with_rates_interpolate_by_cubics() -> None:
    # DAMPED's move through the exact method, against scipy's Radau on the analytic
    # reference. Velocity feedforward on the move sampled every 1 ms (50 samples over it):
    # with the rates the samples' cubics follow the quintic, where the linear interpolant's
    # slopes lag it by half a sample.
    vff = prp3.paper.cascade("pi", velocity_feedforward=1.0, **DAMPED_MOTOR)
    t = np.linspace(0.0, 0.1, 101)
    q, qd, _ = damped_move(t)
    ref = saturating_pi_reference("none", t, np.inf, 0.0, kv=1.0, **DAMPED)
    cubic = np.max(np.abs(vff.simulate(t, q, qd).output - ref))
    linear = np.max(np.abs(vff.simulate(t, q).output - ref))
    assert cubic < 1e-5 < 1e-3 < linear
    # Acceleration feedforward reads q̈ linear between the q_ddot_ref samples, or without them
    # the cubics' second derivative: both converge to the quintic's (here every 10 µs).
    aff = prp3.paper.cascade("pi", velocity_feedforward=1.0, acceleration_feedforward=1e-3, **DAMPED_MOTOR)
    t = np.linspace(0.0, 0.1, 10001)
    q, qd, qdd = damped_move(t)
    ref = saturating_pi_reference("none", t, np.inf, 0.0, kv=1.0, ka=1e-3, **DAMPED)
    assert np.max(np.abs(aff.simulate(t, q, qd, qdd).output - ref)) < 1e-6
    assert np.max(np.abs(aff.simulate(t, q, qd).output - ref)) < 1e-5
    # The feedforward is seen: without it the same run is ≫ the tolerance away.
    assert np.max(np.abs(vff.simulate(t, q, qd).output - ref)) > 1e-2
    # On a linear interpolant q̈ is zero: acceleration feedforward is refused, not ignored.
    with pytest.raises(InvalidParameterError, match="acceleration_feedforward"):
        aff.simulate(t, q)


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"q_dot_ref": np.zeros(5)}, "q_dot_ref"),
        ({"q_dot_ref": np.r_[np.zeros(10), np.nan]}, r"q_dot_ref\[10\]"),
        ({"q_dot_ref": np.zeros(11), "q_ddot_ref": np.r_[np.inf, np.zeros(10)]}, r"q_ddot_ref\[0\]"),
        ({"q_ddot_ref": np.zeros(11)}, "q_ddot_ref"),
        ({"q_dot_ref": np.zeros((2, 11))}, "q_dot_ref"),
    ],
)
def test_bad_reference_rates_are_named(kw: dict[str, Any], name: str) -> None:
    t = np.linspace(0.0, 0.01, 11)
    with pytest.raises(InvalidParameterError, match=name):
        prp3.paper.cascade("pi").simulate(t, t, **kw)


def test_results_and_cascades_pickle() -> None:
    t = np.linspace(0.0, 0.02, 21)
    c = prp3.paper.cascade("fuzzy-pi", surface="paper-corrected", k_up=10.0)
    c2 = pickle.loads(pickle.dumps(c))
    assert repr(c2) == repr(c)
    res = prp3.paper.cascade("pi").simulate(t, quintic(t))
    res2 = pickle.loads(pickle.dumps(res))
    assert np.array_equal(res2.output, res.output)
    d = res.to_dict()
    assert set(d) >= {"t", "reference", "output", "error"}
    # Columns only, one length: what pd.DataFrame and np.rec.fromarrays accept.
    assert {np.asarray(v).shape for v in d.values()} == {t.shape}


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"plant_num": [1.0, 0.0, 0.0], "plant_den": [1.0, 1.0]}, "plant_num"),
        ({"plant_num": [1.0], "plant_den": [0.0, 1.0, 1.0]}, "plant_den[0]"),
        ({"plant_num": [float("nan")], "plant_den": [1.0, 1.0, 1.0]}, "plant_num[0]"),
        ({"step_s": 0.0}, "step_s"),
        ({"step_s": -1e-5}, "step_s"),
        ({"fuzzy_every": 0}, "fuzzy_every"),
        ({"speed_kp": float("inf")}, "speed_kp"),
        ({"anti_windup": "sometimes"}, "anti_windup"),
        ({"no_such_option": 1}, "no_such_option"),
        ({"method": "euler"}, "method"),
        ({"saturation": 1.0}, "method"),
        ({"saturation": 0.0, "method": "trapezoidal"}, "saturation"),
    ],
)
def test_bad_options_name_the_parameter(kwargs: dict, name: str) -> None:
    with pytest.raises(InvalidParameterError) as info:
        prp3.paper.cascade("pi", **kwargs)
    assert info.value.parameter == name


def test_bad_references_name_the_parameter() -> None:
    c = prp3.paper.cascade("pi")
    with pytest.raises(InvalidParameterError) as info:
        c.simulate([0.0, 0.1, 0.1], [0.0, 1.0, 2.0])
    assert info.value.parameter == "t[2]"
    with pytest.raises(InvalidParameterError) as info:
        c.simulate([0.0, 0.1], [0.0, float("nan")])
    assert info.value.parameter == "q_ref[1]"
    with pytest.raises(InvalidParameterError) as info:
        c.simulate([0.0, 0.1], [0.0])
    assert info.value.parameter == "q_ref"
    with pytest.raises(InvalidParameterError):
        prp3.paper.cascade("servo")
    with pytest.raises(InvalidParameterError) as info:
        c.simulate_leg(3, record_step_s=1e-9)
    assert info.value.parameter == "recording"
    for leg in (4, 0, -1):
        with pytest.raises(InvalidParameterError) as info:
            c.simulate_leg(leg)
        assert info.value.parameter == "leg"
    # A reference starting beyond the divergence bound (1e6 deg by default): refused, not
    # a run that "diverges" at its first check; inside the bound it runs.
    with pytest.raises(InvalidParameterError, match="divergence_bound") as info:
        c.simulate([0.0, 0.1], [2e6, 2e6])
    assert info.value.parameter == "q_ref"
    assert "2e6" in str(info.value) or "2000000" in str(info.value)
    held = prp3.paper.cascade("pi", divergence_bound_deg=1e7).simulate([0.0, 0.1], [2e6, 2e6])
    assert held.output[-1] == pytest.approx(2e6, rel=1e-9)


def test_simulate_many_gives_each_cascade_its_single_run_bits() -> None:
    t = np.linspace(0.0, 0.05, 501)
    q = quintic(t, t0=0.0, dur=0.05, s=10.0)  # peak |u| ≈ 0.05
    # Six batchable fuzzy-PI cascades (one group), one with a load step, one saturating
    # and a PI (one by one), each on its own reference.
    cascades = [prp3.paper.cascade("fuzzy-pi", speed_kp=35.0 + i) for i in range(6)]
    cascades.append(prp3.paper.cascade("fuzzy-pi", load=10.0, load_time_s=0.02))
    cascades.append(prp3.paper.cascade("fuzzy-pi", saturation=0.03, anti_windup="clamping"))
    cascades.append(prp3.paper.cascade("pi"))
    refs = np.array([q * (1.0 + 0.1 * i) for i in range(len(cascades))])
    many = prp3.servo.simulate_many(cascades, t, refs)
    assert len(many) == len(cascades)
    for c, r, res in zip(cascades, refs, many, strict=True):
        alone = c.simulate(t, r)
        for f in ("t", "reference", "output", "speed", "u", "kp", "ki"):
            assert np.array_equal(getattr(res, f), getattr(alone, f)), f
        np.testing.assert_equal(res.metrics(), alone.metrics())  # NaN where undefined, in both
    # The same bits whatever the thread count (the batch and the single runs are jobs).
    for threads in (1, 3):
        for a, b in zip(prp3.servo.simulate_many(cascades, t, refs, threads=threads), many, strict=True):
            assert np.array_equal(a.output, b.output) and np.array_equal(a.kp, b.kp)
    # One reference for all broadcasts (the batch then shares it across its lanes);
    # nothing to run is an empty list.
    # A pair is a batch too (two lanes of four).
    for n in (4, 2):
        shared = prp3.servo.simulate_many(cascades[:n], t, q)
        for c, res in zip(cascades[:n], shared, strict=True):
            alone = c.simulate(t, q)
            assert np.array_equal(res.output, alone.output) and np.array_equal(res.kp, alone.kp)
    assert prp3.servo.simulate_many([], t, q) == []


def test_simulate_many_passes_each_row_its_rates() -> None:
    # The same angles with different rates are different references: rows are shared only
    # when angles and rates agree. Each result is its single run's, bit for bit.
    t = np.linspace(0.0, 0.05, 501)
    q = quintic(t, t0=0.0, dur=0.05, s=10.0)
    qd = np.gradient(q, t)
    rates = np.array([qd, 0.5 * qd, qd, qd])
    qdd = np.array([np.gradient(r, t) for r in rates])
    cascades = [prp3.paper.cascade("fuzzy-pi", velocity_feedforward=1.0) for _ in range(3)]
    cascades.append(prp3.paper.cascade("pi", acceleration_feedforward=1e-4))
    many = prp3.servo.simulate_many(cascades, t, q, q_dot_ref=rates, q_ddot_ref=qdd)
    for c, r, a, res in zip(cascades, rates, qdd, many, strict=True):
        alone = c.simulate(t, q, r, a)
        assert np.array_equal(res.output, alone.output) and np.array_equal(res.kp, alone.kp)
    assert not np.array_equal(many[0].output, many[1].output)
    assert np.array_equal(many[0].output, many[2].output)
    # Rates shared by every row broadcast; a bad shape is named.
    shared = prp3.servo.simulate_many(cascades[:2], t, q, q_dot_ref=qd)
    assert np.array_equal(shared[1].output, cascades[1].simulate(t, q, qd).output)
    with pytest.raises(prp3.InvalidParameterError) as e:
        prp3.servo.simulate_many(cascades, t, q, q_dot_ref=np.zeros((2, t.size)))
    assert e.value.parameter == "q_dot_ref"
    with pytest.raises(prp3.InvalidParameterError) as e:
        prp3.servo.simulate_many(cascades[3:], t, q)
    assert e.value.parameter == "acceleration_feedforward"


def test_simulate_many_names_bad_input() -> None:
    t = np.linspace(0.0, 0.01, 101)
    c = prp3.paper.cascade("pi")
    with pytest.raises(prp3.InvalidParameterError) as e:
        prp3.servo.simulate_many([c, c], t, np.zeros((3, t.size)))
    assert e.value.parameter == "q_ref"
    with pytest.raises(prp3.InvalidParameterError) as e:
        prp3.servo.simulate_many([c, "pi"], t, np.zeros(t.size))  # type: ignore[list-item]
    assert e.value.parameter == "cascades"
    with pytest.raises(prp3.InvalidParameterError):
        prp3.servo.simulate_many([c], t, np.full(t.size, np.nan))
    for threads in (0, 1025, 2.0, True):
        with pytest.raises(prp3.InvalidParameterError) as e:
            prp3.servo.simulate_many([c], t, np.zeros(t.size), threads=threads)  # type: ignore[arg-type]
        assert e.value.parameter == "threads"


def test_sigint_stops_simulate_many_on_its_threads() -> None:
    import signal
    import subprocess
    import sys
    import time

    script = (
        "import numpy as np, prp3\n"
        "t = np.linspace(0.0, 0.3, 3001)\n"
        "cs = [prp3.paper.cascade('fuzzy-pi', step_s=2e-8, speed_kp=35.0 + i) for i in range(24)]\n"
        "print('start', flush=True)\n"
        "prp3.servo.simulate_many(cs, t, np.zeros_like(t), threads=2)\n"
        "print('finished', flush=True)\n"
    )

    def deliverable() -> None:  # see test_sweep's SIGINT test
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})

    pipe = subprocess.PIPE
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=pipe, stderr=pipe, text=True, preexec_fn=deliverable)
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "start"
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    sent = time.monotonic()
    stdout, stderr = proc.communicate(timeout=60)
    # 24 runs of 1.5·10⁷ steps would take minutes; the cancel lands within a batch's poll.
    assert time.monotonic() - sent < 10
    assert "KeyboardInterrupt" in stderr and "finished" not in stdout


def test_a_python_control_plant_is_the_same_cascade() -> None:
    control = pytest.importorskip("control")
    t = np.linspace(0.0, 0.05, 501)
    r = quintic(t, t0=0.01, dur=0.03, s=5.0)
    num, den = [13.1345, 5.909], [1.421e-9, 8.1821e-6, 3.7e-3, 1.3e-3, 0.0]
    by_tf = prp3.paper.cascade("pi", plant=control.tf(num, den))
    by_coeffs = prp3.paper.cascade("pi", plant_num=num, plant_den=den)
    assert by_tf.settings == by_coeffs.settings
    a = by_tf.simulate(t, r)
    assert np.array_equal(a.output, by_coeffs.simulate(t, r).output)
    # A state-space realisation of the same motor: another basis, the same loop.
    ss = control.tf2ss(control.tf(num, den))
    b = prp3.paper.cascade("pi", plant=ss).simulate(t, r)
    assert np.max(np.abs(b.output - a.output)) < 1e-9 * np.max(np.abs(r))
    for bad in (control.tf(num, den, 1e-3), control.tf([[num, num]], [[den, den]]), (num, den)):
        with pytest.raises(InvalidParameterError) as info:
            prp3.paper.cascade("pi", plant=bad)
        assert info.value.parameter == "plant"


def test_a_response_goes_to_python_control_and_pandas() -> None:
    control = pytest.importorskip("control")
    pd = pytest.importorskip("pandas")
    t = np.linspace(0.0, 0.02, 201)
    res = prp3.paper.cascade("pi").simulate(t, quintic(t, t0=0.0, dur=0.02, s=1.0))
    tr = res.to_control()
    assert isinstance(tr, control.TimeResponseData)
    assert np.array_equal(tr.time, t) and np.array_equal(np.ravel(tr.outputs), res.output)
    assert np.array_equal(np.ravel(tr.inputs), res.reference)
    df = res.to_pandas()
    assert df.index.name == "t" and np.array_equal(df.index.to_numpy(), t)
    assert np.array_equal(df["error"].to_numpy(), res.error)
    assert df.attrs["controller"] == "pi"
    assert pd.DataFrame(res.to_dict()).shape == (t.size, len(prp3.servo.SIGNALS) + 1)
    assert len(repr(res)) < 200
