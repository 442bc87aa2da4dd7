"""Margins of sampled cascades (the digital drive): prp3.tune's discrete loops against the
same loops built independently with python-control (state-space interconnection, its
margins on a dense frequency response), and their stability against the core's."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import prp3
from prp3.errors import InvalidParameterError
from prp3.tune import margins

control = pytest.importorskip("control")


def _reference_loops(c: prp3.Cascade) -> tuple[object, object]:
    """L_s and L_p of a sampled cascade from python-control's c2d and interconnections."""
    s, g = c.settings, margins(c).gains
    h = float(s["step_s"])
    a, b, cc, cw = c.plant()
    plant = control.ss(a, np.reshape(b, (-1, 1)), np.vstack([np.reshape(cw, (1, -1)), np.reshape(cc, (1, -1))]), 0)
    held = control.c2d(plant, h, method="zoh")
    one_late = control.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]], h)
    g_u = held * one_late if s["computation_delay"] else held
    c_s = control.ss([[1.0]], [[h]], [[g.ki]], [[g.kp]], h)  # forward Euler: K_P + K_I h/(z − 1)
    c_p = control.ss([[1.0]], [[h]], [[g.kpi]], [[g.kpp]], h)
    speed = g_u[0, 0] * c_s
    inner = control.feedback(g_u * c_s, control.ss([], [], [], [[1.0, 0.0]], h))
    return speed, c_p * inner[1, 0]


@pytest.mark.parametrize("controller", ["pi", "fuzzy-pi"])
@pytest.mark.parametrize("delay", [True, False])
def test_sampled_margins_match_python_control(controller: str, delay: bool) -> None:
    c = prp3.paper.digital_drive(controller, computation_delay=delay)  # type: ignore[arg-type]
    m = margins(c)
    h = float(c.settings["step_s"])
    for ref, mine in zip(_reference_loops(c), (m.speed, m.position)):
        w = np.logspace(-1, np.log10(np.pi / h * (1 - 1e-6)), 20_000)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            gm, pm, _, wpc, wgc, _ = control.stability_margins(control.frd(ref, w))
        np.testing.assert_allclose(
            [mine.gain_margin, mine.phase_margin_deg, mine.crossover_rad_s, mine.phase_crossover_rad_s],
            [gm, pm, wgc, wpc],
            rtol=1e-5,
        )
        # Its response at the crossover, from python-control's own evaluation: |L| = 1.
        assert abs(abs(ref(np.exp(1j * mine.crossover_rad_s * h))) - 1.0) < 1e-9
    closed = control.feedback(_reference_loops(c)[1], 1)
    z = np.linalg.eigvals(closed.A)
    assert m.position.stable == bool(np.all(np.abs(z) < 1.0))
    np.testing.assert_allclose(np.max(m.position.poles.real), np.log(np.max(np.abs(z))) / h, rtol=1e-6)


@pytest.mark.parametrize("kp", [0.3, 3.0, 30.0, 300.0])
def test_sampled_stability_agrees_with_the_core(kp: float) -> None:
    c = prp3.paper.digital_drive("pi", speed_kp=kp, allow_unstable=True)
    assert margins(c).position.stable == c.stability().stable


def test_a_multi_rate_sampled_cascade_is_refused_by_name() -> None:
    with pytest.raises(InvalidParameterError) as info:
        margins(prp3.paper.digital_drive("pi", position_every=4))
    assert info.value.parameter == "position_every"


def test_design_pi_refuses_a_sampled_cascade_by_name() -> None:
    # Its closed form is the continuous PI's: a sampled cascade is not designed on it.
    with pytest.raises(InvalidParameterError) as info:
        prp3.tune.design_pi(prp3.paper.digital_drive("pi"), "speed", crossover_rad_s=500.0, phase_margin_deg=60.0)
    assert info.value.parameter == "method"
