"""The paper's servo loop (section 4, Table 3) and prp3's readings of section 3."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..servo import Cascade, Controller, options_doc

if TYPE_CHECKING:
    from typing_extensions import Unpack

    from .._cascade_options import CascadeOptions


def cascade(controller: Controller = "pi", **options: Unpack[CascadeOptions]) -> Cascade:
    """The paper's cascade for one joint (section 4, Table 3): position PI
    (28s + 1.8)/s → speed reference → speed controller → motor G(s).

    Parameters
    ----------
    controller : {"pi", "fuzzy-pi"}
        The speed controller: PI with K_P0 = 40, K_I0 = 3, or the fuzzy PI of section 3
        (eq. 7, tables 1 and 2, K_e = 0.003, K_ec = 0.0001, K_up = 23, K_ui = 0.8).
    **options
        Any option below overrides the preset (keyword only).

    Returns
    -------
    Cascade
        The configured cascade.

    Raises
    ------
    InvalidParameterError
        An unknown option (the closest name is suggested) or a value out of its range.

    Notes
    -----
    The preset's readings of section 3 (each an option) and why: ``docs/readings.md``.
    The PI preset discretises the closed loop exactly; the fuzzy preset integrates the
    continuous loop by the trapezoidal rule (``docs/servo-methods.md``).
    """
    return Cascade(controller, **options)


def digital_drive(controller: Controller = "pi", **options: Unpack[CascadeOptions]) -> Cascade:
    """A realistic digital drive for the paper's motor (beyond the paper; prp3's choice).

    Parameters
    ----------
    controller : {"pi", "fuzzy-pi"}
        The speed controller.
    **options
        As :func:`cascade`; they override this preset.

    Returns
    -------
    Cascade
        The speed loop sampled at 20 kHz with a one-sample computation delay and the speed
        PI retuned for it (K_P = 1.25·10⁻³, K_I = 0.25: crossover ≈ 2000 rad/s), the
        paper's position PI, |u| ≤ 1 with clamping anti-windup, a 17-bit encoder; the
        fuzzy PI's factors retuned to match.

    Raises
    ------
    InvalidParameterError
        As :func:`cascade`.

    Notes
    -----
    The paper's K_P0 = 40 puts the speed crossover at 6·10⁵ rad/s, which no sampled drive
    realises. The reasons for each number: ``rust/src/paper/servo.rs``; what the drive
    shows (velocity feedforward, the fuzzy gains' own limit cycle, an ec filter):
    ``docs/findings.md``.
    """
    given: dict[str, Any] = {"preset": "digital-drive", **options}
    return Cascade(controller, **given)


for _f in (cascade, digital_drive):
    _f.__doc__ = (_f.__doc__ or "") + "\n    Options\n    -------\n    " + options_doc().replace("\n", "\n    ")
