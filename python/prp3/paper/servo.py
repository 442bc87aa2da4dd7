"""The paper's servo loop (section 4, Table 3) and prp3's readings of section 3."""

from __future__ import annotations

from typing import Any

from ..servo import Cascade

#: Option names ``cascade`` accepts, with units and the preset's values.
OPTIONS_DOC = """
preset : {"paper", "digital-drive"}
    The starting point: the paper's loop (default) or a realistic 20 kHz digital drive
    (see :func:`digital_drive`).
plant_num, plant_den : sequence of float
    Motor u → angle, descending powers of s (Table 3: [13.1345, 5.909] and
    [1.421e-9, 8.1821e-6, 3.7e-3, 1.3e-3, 0]). Or plant_a, plant_b, plant_c (state space).
position_kp, position_ki : float
    Position PI (28 s + 1.8)/s: 28 (1/s), 1.8 (1/s²).
speed_kp, speed_ki : float
    Speed PI K_P0 = 40, K_I0 = 3 (plant input units per deg/s, per deg).
k_e, k_ec, k_up, k_ui : float
    Quantisation factors 0.003, 0.0001; proportionality factors 23, 0.8.
input_scaling : {"multiply", "divide"}
    E = K_e·e (preset) or E = e/K_e; inputs clamped to [−6, 6].
output_scaling : {"normalised", "raw"}
    ΔK_P = K_up·u/60 (preset) or K_up·u, u on [−60, 60]. Under "raw" (and under
    "divide") the paper's loop diverges within the motion (see prp3.paper.servo docs).
ec : {"analytic", "difference"}
    ec = de/dt from the model (preset) or a backward difference over a fuzzy update.
ec_filter : float
    τ, s, of a first-order low-pass on the differenced ec, as a drive filters a derivative
    (0: off, the presets; only with ec="difference"). Discretised exactly over the update.
surface : {"paper", "paper-corrected", "paper-exact", "paper-corrected-exact", "zero"}
    Rule tables as printed / with table 2's typo corrected, on the fuzzy engine's lookup
    surface or by exact inference; "zero" makes the fuzzy PI the PI.
integral_form : {"outside", "inside"}
    u = K_P e + K_I ∫e (preset) or u = K_P e + ∫K_I e.
method : {"exact", "trapezoidal", "sampled"}
    PI preset "exact" (step 1e-5 s); fuzzy preset "trapezoidal" (2e-7 s); "sampled"
    defaults to 1e-8 s.
step : float
    Integration step, s.
position_every, fuzzy_every : int
    Update the position loop / fuzzy gains every this many steps (1).
discretisation : {"zoh", "foh", "tustin"}
computation_delay : bool
    Sampled method: apply u one step late.
velocity_feedforward, acceleration_feedforward : float
    w_r += k_v·q̇_ref; u += k_a·q̈_ref (0: off).
saturation : float or None
    |u| limit (sampled and trapezoidal methods; the trapezoidal one reads it at each
    step's start and holds it over the step); anti_windup "none", "clamping" or
    "back-calculation" (back_calculation_gain, 1/s).
load, load_time : float
    Step load at the plant input (plant input units) at load_time s.
encoder_resolution : float
    deg per count (0: off). angle_noise (deg), speed_noise (deg/s), seed (int).
transmission : float
    Motor deg per joint unit (1).
divergence_bound : float
    |θ| bound, deg (1e6). allow_unstable : bool (False).
duration, record_step : float
    s (0.3, 1e-5): used by ``simulate_leg`` and ``metrics_only``.
band, lag_max, lag_resolution : float
    Metric options: 0.02 (fraction of stroke), 0.1 s, 1e-5 s.
"""


def cascade(controller: str = "pi", **options: Any) -> Cascade:
    """The paper's cascade for one joint (section 4, Table 3): position PI
    (28s + 1.8)/s → speed reference → speed controller → motor G(s).

    Parameters
    ----------
    controller : {"pi", "fuzzy-pi"}
        The speed controller: PI with K_P0 = 40, K_I0 = 3, or the fuzzy PI of section 3
        (eq. 7, tables 1 and 2, K_e = 0.003, K_ec = 0.0001, K_up = 23, K_ui = 0.8).
    **options
        Any option below overrides the preset (units in brackets).

    Notes
    -----
    Readings of section 3 taken by the preset (each an option): E = K_e·e and
    EC = K_ec·ec clamped to [−6, 6]; ΔK = K_u·u/60 (normalised outputs); ec = de/dt
    exactly; u = K_P e + K_I ∫e; the printed tables on a 1101 × 1101 lookup surface. The
    textbook output reading ΔK = K_u·u makes ΔK_P(0, 0) = 50 at rest and the loop diverge
    near 0.071 s on a 0 → 100 quintic; both readings with E = e/K_e diverge too. The
    paper's curves come from a continuous simulation: the PI preset discretises the
    closed loop exactly, the fuzzy preset integrates the continuous loop by the
    trapezoidal rule; a sampled controller would need steps below ≈ 3.1·10⁻⁸ s.
    Under these readings the fuzzy PI's gains fall into a ≈ 97 kHz limit cycle in
    mid-move (see :mod:`prp3.servo`); the preset step resolves it.
    """
    return Cascade(controller, **options)


def digital_drive(controller: str = "pi", **options: Any) -> Cascade:
    """A realistic digital drive for the paper's motor (beyond the paper; prp3's choice):
    the speed loop sampled at 20 kHz with a one-sample computation delay and the speed PI
    retuned for it (K_P = 1.25·10⁻³, K_I = 0.25: crossover ≈ 2000 rad/s), the paper's
    position PI, |u| ≤ 1 with clamping anti-windup, a 17-bit encoder. The paper's
    K_P0 = 40 puts the speed crossover at 6·10⁵ rad/s, which no sampled drive realises.
    ``velocity_feedforward=1.0`` cuts the lag from ≈ 33 ms to ≈ 0.3 ms. Options as
    :func:`cascade`.

    With ``"fuzzy-pi"`` the fuzzy factors are retuned too (the paper's would add
    ΔK_P ≈ 0.83 at rest to K_P = 1.25·10⁻³ and make the loop unstable): K_e = 0.1 and
    K_ec = 0.0025 map the drive PI's peak speed error on joint 3's path (57 deg/s) and its
    rate (≈ 2 300 deg/s²) onto ≈ ±6; K_up, K_ui are the paper's scaled by K_P/40 and
    K_I/3, so the gains move by the same fractions as in the paper (K_P within
    0.52…1.51 × K_P); ec is a backward difference over the 20 kHz sample. Its gains still
    swing a few hundred times a run (``metrics()["kp_swings"]``): the ec-dependent gain
    has a limit cycle of its own. A lower ``k_ec`` (e.g. 2.5·10⁻⁴) trades it for less
    scheduling; a low-pass on ec, as a drive filters a derivative, calms it
    (``ec_filter=1e-3``: 613 → 119 swings on leg 3, tracking unchanged within 0.1 %)."""
    return Cascade(controller, **dict({"preset": "digital-drive"}, **options))


cascade.__doc__ = (cascade.__doc__ or "") + "\n    Options\n    -------" + OPTIONS_DOC.replace("\n", "\n    ")
