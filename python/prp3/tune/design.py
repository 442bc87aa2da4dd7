"""PI design from a crossover frequency and a phase margin (``prp3.tune.design_pi``),
like MATLAB's ``pidtune``: the one K_P, K_I with L(jω_c) = e^{j(−180° + PM)}."""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np

from .._arrays import _invalid, number
from ..errors import InvalidParameterError
from ..servo import Cascade
from .loops import Loops, build, rest_gains

__all__ = ["PIDesign", "design_pi"]

#: The loop each name designs and the cascade options its gains are.
LOOPS = {"speed": ("speed_kp", "speed_ki"), "position": ("position_kp", "position_ki")}


@dataclass(frozen=True)
class PIDesign:
    """A PI that meets a crossover and a phase margin (:func:`design_pi`).

    Attributes
    ----------
    loop : {"speed", "position"}
        The loop designed.
    kp, ki : float
        The gains (speed: u per deg/s and u per deg; position: 1/s and 1/s²).
    crossover_rad_s, phase_margin_deg : float
        The targets met.
    plant_phase_deg : float
        The phase of what the PI drives at the crossover, deg (G_w for the speed loop,
        T_s/s for the position loop).
    base : Cascade
        The cascade designed for.
    options : dict
        The cascade options that realise ``kp``, ``ki`` (a fuzzy PI's K_P0, K_I0 are the
        gains less the surface's ΔK_P, ΔK_I at rest).
    """

    loop: str
    kp: float
    ki: float
    crossover_rad_s: float
    phase_margin_deg: float
    plant_phase_deg: float
    base: Cascade
    options: dict[str, float]

    def cascade(self) -> Cascade:
        """The input cascade with these gains."""
        return build(self.base.controller, dict(self.base.options, **self.options))


def _error(loop: str, wc: float, pm: float, phase: float) -> InvalidParameterError:
    """Why no PI with K_P, K_I > 0 gives this margin: a PI adds a phase in (−90°, 0°)."""
    lo, hi = phase + 180.0 - 90.0, phase + 180.0
    err = _invalid(
        "phase_margin_deg",
        pm,
        f"a margin in ({lo:.6g}, {hi:.6g}) deg at crossover_rad_s = {wc:g}: the {loop} loop's plant "
        f"has phase {phase:.6g} deg there and a PI with K_P, K_I > 0 adds between -90 and 0 deg",
    )
    return err


def design_pi(
    cascade: Cascade,
    loop: str = "speed",
    crossover_rad_s: float = 1.0,
    phase_margin_deg: float = 60.0,
) -> PIDesign:
    """The PI gains that put a loop's gain crossover at ``crossover_rad_s`` with a phase
    margin of ``phase_margin_deg``.

    Parameters
    ----------
    cascade : Cascade
        The cascade (exact or trapezoidal method). For ``loop="position"`` its speed loop
        is closed at its own speed gains (design the speed loop first); a fuzzy PI is
        taken at its gains at rest.
    loop : {"speed", "position"}
        The loop to design.
    crossover_rad_s : float
        Gain crossover ω_c, rad/s (> 0).
    phase_margin_deg : float
        Phase margin at ω_c, deg, in (0, 180).

    Returns
    -------
    PIDesign
        ``kp``, ``ki`` and ``cascade()``.

    Raises
    ------
    InvalidParameterError
        An unknown loop, a crossover ≤ 0, a margin outside (0, 180), a margin no PI with
        K_P, K_I > 0 reaches at ω_c (the message gives the range that is reachable), or
        gains that meet both targets yet leave the closed loop unstable (another
        crossover), named ``crossover_rad_s``.

    Notes
    -----
    With P(jω_c) what the PI drives, K_P − jK_I/ω_c = e^{j(−π + PM)} / P(jω_c): one
    complex equation, two real unknowns, so the solution is unique (``docs/tuning.md``).
    """
    if loop not in LOOPS:
        raise _invalid("loop", repr(loop), "'speed' or 'position'")
    if cascade.settings["method"] == "sampled":
        # The closed form below is the continuous PI's; margins() analyses sampled loops.
        raise _invalid("method", "'sampled'", "'exact' or 'trapezoidal' (design_pi solves the continuous PI)")
    wc = number("crossover_rad_s", crossover_rad_s)
    pm = number("phase_margin_deg", phase_margin_deg)
    if not (math.isfinite(wc) and wc > 0.0):
        raise _invalid("crossover_rad_s", wc, "a finite real > 0 rad/s")
    if not 0.0 < pm < 180.0:
        raise _invalid("phase_margin_deg", pm, "a real in (0, 180) deg")
    loops = Loops(cascade)
    w = np.array([wc])
    plant = complex((loops.plant_speed(w) if loop == "speed" else loops.position_plant(w))[0])
    phase = math.degrees(cmath.phase(plant))
    controller = cmath.exp(1j * math.radians(pm - 180.0)) / plant
    kp, ki = controller.real, -wc * controller.imag
    if not (kp > 0.0 and ki > 0.0):
        raise _error(loop, wc, pm, phase)
    kp_name, ki_name = LOOPS[loop]
    # A fuzzy PI at rest runs K_P0 + ΔK_P(0, 0): set K_P0 so the sum is the design.
    dkp, dki = (loops.gains.kp - cascade.settings["speed_kp"], loops.gains.ki - cascade.settings["speed_ki"])
    offsets = (dkp, dki) if loop == "speed" else (0.0, 0.0)
    options = {kp_name: kp - offsets[0], ki_name: ki - offsets[1]}
    design = PIDesign(loop, kp, ki, wc, pm, phase, cascade, options)
    _check_stable(design)
    return design


def _check_stable(design: PIDesign) -> None:
    """Refuse gains whose closed loop is unstable (a crossover elsewhere breaks it)."""
    g = rest_gains(design.cascade())
    loops = Loops(design.cascade(), g)
    poles = loops.speed_poles() if design.loop == "speed" else loops.cascade_poles()
    worst = float(np.max(poles.real))
    if worst >= 0.0:
        raise _invalid(
            "crossover_rad_s",
            design.crossover_rad_s,
            f"a crossover whose design is stable: K_P = {design.kp:.6g}, K_I = {design.ki:.6g} meet the targets "
            f"but the closed {design.loop} loop has a pole with real part {worst:.4g} rad/s",
        )
