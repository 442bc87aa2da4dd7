"""prp3.tune: margins and PI design checked against python-control built independently
from the plant's own coefficients; the optimiser on short, coarse runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

import prp3
from prp3.errors import InvalidParameterError
from prp3.tune import design_pi, margins

control = pytest.importorskip("control")

PAPER_NUM = [13.1345, 5.909]
PAPER_DEN = [1.421e-9, 8.1821e-6, 3.7e-3, 1.3e-3, 0.0]
# A resonant third-order motor as a state-space plant (three speed-loop gain crossovers).
WN, ZETA, K = 300.0, 0.05, 40.0
RESONANT = {
    "plant_a": [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -(WN**2), -2.0 * ZETA * WN]],
    "plant_b": [0.0, 0.0, K * WN**2],
    "plant_c": [1.0, 0.0, 0.0],
}

CASES = {
    "paper": (dict(), (PAPER_NUM, PAPER_DEN), (40.0, 3.0, 28.0, 1.8)),
    "first-order": (
        dict(
            plant_num=[50.0], plant_den=[0.01, 1.0, 0.0], speed_kp=0.5, speed_ki=20.0, position_kp=10.0, position_ki=2.0
        ),
        ([50.0], [0.01, 1.0, 0.0]),
        (0.5, 20.0, 10.0, 2.0),
    ),
    "resonant": (
        dict(RESONANT, speed_kp=0.002, speed_ki=0.5, position_kp=5.0, position_ki=1.0),
        None,
        (0.002, 0.5, 5.0, 1.0),
    ),
}


def _reference_loops(name: str) -> tuple[object, object]:
    """(L_s, L_p) by python-control from the plant as given (not the core's realisation)."""
    _, tf, (kp, ki, kpp, kpi) = CASES[name]
    if tf is None:
        g = control.ss2tf(
            control.ss(RESONANT["plant_a"], np.reshape(RESONANT["plant_b"], (3, 1)), [RESONANT["plant_c"]], 0)
        )
    else:
        g = control.tf(*tf)
    g_w = control.minreal(g * control.tf([1.0, 0.0], [1.0]), verbose=False)
    l_s = control.tf([kp, ki], [1.0, 0.0]) * g_w
    l_p = control.tf([kpp, kpi], [1.0, 0.0]) * control.feedback(l_s, 1) * control.tf([1.0], [1.0, 0.0])
    return l_s, l_p


def _delay_margin(loop: object) -> float:
    """Closed form: min over gain crossovers of PM (rad, in [0, 2π)) / ω."""
    _, pm, _, _, wc, _ = control.stability_margins(loop, returnall=True)
    return min(math.radians(p % 360.0) / w for p, w in zip(pm, wc))


@pytest.mark.filterwarnings("ignore::scipy.signal.BadCoefficients")
@pytest.mark.parametrize("name", list(CASES))
def test_margins_match_python_control(name: str) -> None:
    m = margins(prp3.paper.cascade("pi", **CASES[name][0]))
    for ours, loop in zip((m.speed, m.position), _reference_loops(name)):
        gm, pm, _, wpc, wgc, _ = control.stability_margins(loop)
        assert ours.phase_margin_deg == pytest.approx(pm, rel=1e-7, abs=1e-9)
        assert ours.crossover_rad_s == pytest.approx(wgc, rel=1e-7)
        if math.isinf(gm):
            assert math.isinf(ours.gain_margin) and math.isnan(ours.phase_crossover_rad_s)
        else:
            assert ours.gain_margin == pytest.approx(gm, rel=1e-6)
            assert ours.phase_crossover_rad_s == pytest.approx(wpc, rel=1e-7)
        assert ours.delay_margin_s == pytest.approx(_delay_margin(loop), rel=1e-6)
        closed = control.feedback(loop, 1)
        assert ours.bandwidth_rad_s == pytest.approx(control.bandwidth(closed), rel=1e-5)
        assert sorted(ours.poles.real) == pytest.approx(sorted(control.poles(closed).real), rel=1e-6, abs=1e-6)
        assert ours.stable


@pytest.mark.filterwarnings("ignore::scipy.signal.BadCoefficients")
@pytest.mark.parametrize("name", list(CASES))
def test_bode_matches_python_control(name: str) -> None:
    m = margins(prp3.paper.cascade("pi", **CASES[name][0]))
    w = np.logspace(-2, 6, 50)
    for ours, loop in zip((m.loops.speed_open, m.loops.position_open), _reference_loops(name)):
        mag, phase, _ = control.frequency_response(loop, w)
        np.testing.assert_allclose(np.abs(ours(w)), mag, rtol=1e-7)
        np.testing.assert_allclose(np.angle(ours(w)), np.angle(np.exp(1j * phase)), atol=1e-7)


def test_paper_claims() -> None:
    """The issue's claims: the speed loop's 0.54° margin, a position-loop pole near −28 rad/s."""
    m = margins(prp3.paper.cascade("pi"))
    assert m.speed.phase_margin_deg == pytest.approx(0.54, abs=0.005)
    assert m.speed.crossover_rad_s == pytest.approx(6.08e5, rel=1e-3)
    real = sorted(p.real for p in m.position.poles if abs(p.imag) < 1e-9)
    assert any(abs(r + 28.0) < 0.1 for r in real)
    assert not m.linearised


def test_fuzzy_pi_is_linearised_at_its_gains_at_rest() -> None:
    fz = prp3.paper.cascade("fuzzy-pi")
    m = margins(fz)
    assert m.linearised and m.gains.linearised
    r = fz.simulate(np.array([0.0, 1e-6]), np.zeros(2))
    assert (m.gains.kp, m.gains.ki) == (r.kp[0], r.ki[0])
    # Its rest K_P differs from K_P0 = 40 (ΔK_P(0, 0) ≠ 0): the margins are the PI's at that K_P.
    same = margins(prp3.paper.cascade("pi", speed_kp=m.gains.kp, speed_ki=m.gains.ki))
    assert m.speed.phase_margin_deg == pytest.approx(same.speed.phase_margin_deg, rel=1e-12)


def test_feedforward_changes_no_margin() -> None:
    a = margins(prp3.paper.cascade("pi"))
    b = margins(prp3.paper.cascade("pi", velocity_feedforward=1.0))
    assert a.speed.phase_margin_deg == b.speed.phase_margin_deg
    assert a.position.phase_margin_deg == b.position.phase_margin_deg


def test_unstable_loop_reports_zero_delay_margin() -> None:
    m = margins(prp3.paper.cascade("pi", speed_kp=-1.0, allow_unstable=True))
    assert not m.speed.stable and m.speed.delay_margin_s == 0.0


def test_margins_plot(tmp_path: object) -> None:
    pytest.importorskip("matplotlib")
    fig = margins(prp3.paper.cascade("pi")).plot()
    assert len(fig.axes) == 4


def test_design_speed_then_position_meets_targets() -> None:
    """Design the first-order plant's speed loop, then its position loop: the margins are the targets."""
    base = prp3.paper.cascade("pi", plant_num=[50.0], plant_den=[0.01, 1.0, 0.0])
    speed = design_pi(base, loop="speed", crossover_rad_s=500.0, phase_margin_deg=60.0)
    pos = design_pi(speed.cascade(), loop="position", crossover_rad_s=50.0, phase_margin_deg=70.0)
    tuned = pos.cascade()
    assert tuned.settings["speed_kp"] == speed.kp and tuned.settings["position_ki"] == pos.ki
    m = margins(tuned)
    assert m.speed.crossover_rad_s == pytest.approx(500.0, rel=1e-9)
    assert m.speed.phase_margin_deg == pytest.approx(60.0, rel=1e-9)
    assert m.position.crossover_rad_s == pytest.approx(50.0, rel=1e-9)
    assert m.position.phase_margin_deg == pytest.approx(70.0, rel=1e-9)
    # python-control on the designed gains, from the plant's coefficients.
    g_w = control.tf([50.0], [0.01, 1.0])
    l_s = control.tf([speed.kp, speed.ki], [1.0, 0.0]) * g_w
    l_p = control.tf([pos.kp, pos.ki], [1.0, 0.0]) * control.feedback(l_s, 1) * control.tf([1.0], [1.0, 0.0])
    for loop, (wc, pm) in ((l_s, (500.0, 60.0)), (l_p, (50.0, 70.0))):
        _, pm_ref, _, _, wc_ref, _ = control.stability_margins(loop)
        assert (wc_ref, pm_ref) == pytest.approx((wc, pm), rel=1e-8)


def test_design_on_the_paper_plant() -> None:
    speed = design_pi(prp3.paper.cascade("pi"), "speed", crossover_rad_s=2000.0, phase_margin_deg=60.0)
    m = margins(speed.cascade())
    assert (m.speed.crossover_rad_s, m.speed.phase_margin_deg) == pytest.approx((2000.0, 60.0), rel=1e-9)
    assert m.speed.stable and m.position.stable


def test_design_refuses_an_unreachable_margin() -> None:
    # G_w = 50/(0.01 s + 1) has phase −atan(10) ≈ −84.29° at 1000 rad/s; a PI adds
    # (−90°, 0°), so the margin must lie in (5.7°, 95.7°).
    base = prp3.paper.cascade("pi", plant_num=[50.0], plant_den=[0.01, 1.0, 0.0])
    with pytest.raises(InvalidParameterError) as err:
        design_pi(base, "speed", crossover_rad_s=1000.0, phase_margin_deg=120.0)
    assert err.value.parameter == "phase_margin_deg" and "-84.2" in str(err.value)
    ok = design_pi(base, "speed", crossover_rad_s=1000.0, phase_margin_deg=95.0)
    assert ok.kp > 0 and ok.ki > 0


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(loop="torque"), "loop"),
        (dict(crossover_rad_s=0.0), "crossover_rad_s"),
        (dict(crossover_rad_s=math.nan), "crossover_rad_s"),
        (dict(phase_margin_deg=180.0), "phase_margin_deg"),
        (dict(phase_margin_deg="60"), "phase_margin_deg"),
    ],
)
def test_design_bad_input(kwargs: dict[str, object], name: str) -> None:
    with pytest.raises(InvalidParameterError) as err:
        design_pi(prp3.paper.cascade("pi"), **kwargs)  # type: ignore[arg-type]
    assert err.value.parameter == name


# --- optimise: short, coarse runs of the PI (exact method, cheap) ---

from prp3.tune import Constraints, optimise, paper_reference  # noqa: E402
from prp3.tune.objective import joint_cost  # noqa: E402

COARSE = dict(record_step_s=5e-4, progress=False)
PI_BOUNDS = {"speed_kp": (1.0, 100.0), "position_kp": (5.0, 200.0)}


def test_iae_is_the_simulate_leg_integral() -> None:
    """The objective "iae" is Σ over the joints of ∫|θ − r| dt of each joint's simulate_leg run."""
    c = prp3.paper.cascade("pi")
    legs = sum(joint_cost(c.simulate_leg(j, record_step_s=1e-4), {"iae": 1.0}) for j in (1, 3))
    r = optimise(c, {"speed_kp": (39.0, 41.0)}, budget=1, polish=False, record_step_s=1e-4, progress=False)
    assert r.baseline_cost == pytest.approx(legs, rel=1e-9)
    # An independent IAE: trapezoid of the recorded error by numpy.
    resp = c.simulate_leg(3, record_step_s=1e-4)
    assert joint_cost(resp, {"iae": 1.0}) == pytest.approx(np.trapezoid(np.abs(resp.error), resp.t), rel=1e-12)


def test_optimise_improves_and_is_deterministic() -> None:
    a = optimise("pi", PI_BOUNDS, budget=60, seed=3, threads=1, **COARSE)
    b = optimise("pi", PI_BOUNDS, budget=60, seed=3, threads=2, **COARSE)
    assert a.best == b.best and a.cost == b.cost and [e.cost for e in a.history] == [e.cost for e in b.history]
    assert a.feasible and a.cost < a.baseline_cost
    assert a.evaluations - 1 <= 60
    # The reported cost is the cost of the returned cascade, recomputed.
    again = optimise(a.cascade(), {"speed_kp": (1.0, 100.0)}, budget=1, polish=False, **COARSE)
    assert again.baseline_cost == a.cost
    assert {"baseline", "de", "polish"} == {e.phase for e in a.history}


def test_infeasible_candidates_are_recorded_not_raised() -> None:
    # Negative speed gains are unstable; a margin floor rules out part of the rest.
    r = optimise(
        "pi",
        {"speed_kp": (-50.0, 100.0)},
        constraints={"min_phase_margin_deg": 0.5},
        budget=30,
        polish=False,
        **COARSE,
    )
    reasons = {e.reason for e in r.history if not e.feasible}
    assert "unstable at rest" in reasons
    assert r.feasible and prp3.tune.margins(r.cascade()).speed.phase_margin_deg >= 0.5


def test_u_limit_constraint() -> None:
    free = optimise("pi", PI_BOUNDS, budget=20, polish=False, **COARSE)
    peak = max(float(np.max(np.abs(free.cascade().simulate_leg(j, record_step_s=5e-4).u))) for j in (1, 3))
    r = optimise("pi", PI_BOUNDS, constraints=Constraints(max_abs_u=peak / 2), budget=20, polish=False, **COARSE)
    assert any(e.reason == "|u| limit" for e in r.history)


def test_robust_mode_uses_common_plants() -> None:
    from prp3.tune.plants import perturbed_plants

    plants = perturbed_plants(prp3.paper.cascade("pi"), 4, seed=7)
    assert plants == perturbed_plants(prp3.paper.cascade("pi"), 4, seed=7)
    assert len({tuple(p["plant_den"]) for p in plants}) == 4
    # Every factor within the spread: ±20 %.
    for p in plants:
        ratios = np.array(p["plant_den"][:4]) / np.array(PAPER_DEN[:4])
        assert np.all((ratios >= 0.8) & (ratios <= 1.2))
    worst = optimise(
        "pi", {"speed_kp": (20.0, 60.0)}, samples=4, seed=7, statistic="worst", budget=10, polish=False, **COARSE
    )
    mean = optimise(
        "pi", {"speed_kp": (20.0, 60.0)}, samples=4, seed=7, statistic="mean", budget=10, polish=False, **COARSE
    )
    assert worst.baseline_cost > mean.baseline_cost


def test_checkpoint_resumes_to_the_same_result(tmp_path: object) -> None:
    from pathlib import Path

    path = Path(str(tmp_path)) / "ck.jsonl"
    first = optimise("pi", PI_BOUNDS, budget=40, checkpoint=path, **COARSE)
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[: len(lines) // 2]) + "\n")  # as if interrupted half-way
    second = optimise("pi", PI_BOUNDS, budget=40, checkpoint=path, **COARSE)
    assert second.best == first.best and second.cost == first.cost
    with pytest.raises(prp3.sweep.CheckpointError):
        optimise("pi", PI_BOUNDS, budget=41, checkpoint=path, **COARSE)


def test_result_files(tmp_path: object) -> None:
    import csv
    from pathlib import Path

    from prp3.reproduce.preset import load as load_preset

    out = Path(str(tmp_path))
    r = optimise("pi", PI_BOUNDS, budget=20, polish=False, **COARSE)
    rows = list(csv.reader(r.to_csv(out / "h.csv").open()))
    assert rows[0][:4] == ["evaluation", "phase", "speed_kp", "position_kp"] and len(rows) == r.evaluations + 1
    preset = load_preset(str(r.to_preset(out / "tuned.toml")))
    assert preset.servo["speed_kp"] == r.best["speed_kp"]
    from prp3.reproduce.study import build_cascade

    assert build_cascade(preset, "pi").settings["position_kp"] == r.best["position_kp"]
    study, _, settings = prp3.sweep.load_scenario(r.to_scenario(out / "scenario.toml", samples=3))
    assert study.nominal["gain.speed_kp"] == r.best["speed_kp"] and settings["samples"] == 3


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(parameters={"speed_kq": (1.0, 2.0)}), "parameters"),
        (dict(parameters={"speed_kp": (2.0, 1.0)}), "parameters['speed_kp']"),
        (dict(parameters={"k_e": (-1.0, 1.0)}), "parameters['k_e']"),
        (dict(parameters={"method": (0.0, 1.0)}), "parameters"),
        (dict(budget=0), "budget"),
        (dict(objective="iaee"), "objective"),
        (dict(statistic="median"), "statistic"),
        (dict(constraints={"max_u": 1.0}), "constraints"),
    ],
)
def test_optimise_bad_input(kwargs: dict[str, object], name: str) -> None:
    args: dict[str, object] = dict(parameters={"speed_kp": (1.0, 2.0)}, budget=5, progress=False)
    args.update(kwargs)
    with pytest.raises(InvalidParameterError) as err:
        optimise("pi", **args)  # type: ignore[arg-type]
    assert err.value.parameter == name


def test_paper_reference_shapes() -> None:
    ref = paper_reference((1, 3), duration_s=0.3, record_step_s=1e-3)
    assert ref.q.shape == (2, 301) and ref.joints == (1, 3)


def test_ctrl_c_returns_the_best_so_far(monkeypatch: pytest.MonkeyPatch) -> None:
    from prp3.tune.evaluate import Evaluator

    real = Evaluator.costs
    calls = {"n": 0}

    def interrupted(self: Evaluator, xs: object) -> object:
        calls["n"] += 1
        if calls["n"] == 3:  # baseline, initial population, then Ctrl-C in generation 1
            raise KeyboardInterrupt
        return real(self, xs)  # type: ignore[arg-type]

    monkeypatch.setattr(Evaluator, "costs", interrupted)
    r = optimise("pi", PI_BOUNDS, budget=200, **COARSE)
    assert r.interrupted and r.evaluations == 1 + 20
    assert r.cost == min(e.cost for e in r.history if e.phase == "de")


def test_a_diverging_candidate_leaves_the_others_their_batch_costs() -> None:
    """A batch with diverging runs (a small divergence bound) is split and rerun: every
    candidate's cost equals its cost evaluated alone."""
    from prp3.tune.evaluate import Aggregate, Evaluator

    ref = paper_reference((1, 3), duration_s=0.3, record_step_s=5e-4)
    ev = Evaluator("pi", {}, ["divergence_bound_deg"], [{}], ref, {"iae": 1.0}, Constraints(), Aggregate("mean"))
    # Leg 3 reaches -187.9 deg: a bound of 130 to 160 deg is left mid-move (leg 1 starts at -125).
    xs = [(b,) for b in (1e4, 130.0, 2e4, 3e4, 150.0, 4e4, 5e4, 6e4, 7e4, 8e4, 9e4, 160.0)]
    together = ev.costs(xs)
    alone = [ev.costs([x])[0] for x in xs]
    assert together == alone
    assert [o.feasible for o in together] == [b > 1000 for (b,) in xs]
    assert all(o.reason.startswith("diverged at") for o in together if not o.feasible)


def test_each_objective_is_its_formula() -> None:
    r = prp3.paper.cascade("pi").simulate_leg(3, record_step_s=1e-4)
    e, t, u = r.output - r.reference, r.t, r.u
    expected = {
        "iae": np.trapezoid(np.abs(e), t),
        "ise": np.trapezoid(e**2, t),
        "itae": np.trapezoid(t * np.abs(e), t),
        "max_error": np.max(np.abs(e)),
        "effort": np.trapezoid(u**2, t),
        "lag": r.metrics()["lag_s"],
    }
    for name, value in expected.items():
        assert joint_cost(r, {name: 1.0}) == pytest.approx(value, rel=1e-12)
    assert joint_cost(r, {"iae": 2.0, "lag": 100.0}) == pytest.approx(2 * expected["iae"] + 100 * expected["lag"])


def test_quantile_statistic_lies_between_mean_and_worst() -> None:
    args = dict(samples=5, seed=2, budget=1, polish=False, **COARSE)
    costs = {
        s: optimise("pi", {"speed_kp": (20.0, 60.0)}, statistic=s, **args).baseline_cost for s in ("mean", 0.9, "worst")
    }
    assert costs["mean"] < costs[0.9] <= costs["worst"]


def test_result_compares_before_and_after() -> None:
    r = optimise("pi", {"position_kp": (20.0, 100.0)}, budget=10, polish=False, **COARSE)
    m = r.compare(legs=(3,))
    assert set(m) == {"before", "after"} and m["before"]["leg3"]["lag_s"] > m["after"]["leg3"]["lag_s"]
    again = r.cascade().simulate_leg(3).metrics()
    np.testing.assert_array_equal([m["after"]["leg3"][k] for k in again], list(again.values()))  # NaN-aware
    pytest.importorskip("matplotlib")
    assert len(r.plot("tracking").axes[0].lines) == 2
    with pytest.raises(InvalidParameterError):
        r.plot("bode")
