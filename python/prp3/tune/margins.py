"""Stability margins of a cascade's speed loop and of its position loop with the speed
loop closed (``prp3.tune.margins``). Method and conventions: ``docs/tuning.md``."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .._arrays import FloatArray
from ..servo import Cascade
from .loops import LoopGains, Loops, loops_of

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["LoopMargins", "Margins", "margins"]

Response = Callable[[FloatArray], Any]

#: Grid points per decade of the crossover search (each crossing is then refined).
POINTS_PER_DECADE = 200


@dataclass(frozen=True)
class LoopMargins:
    """Margins of one open loop L(jω).

    Attributes
    ----------
    gain_margin : float
        1/|L| at the phase crossover closest to |L| = 1 (absolute, not dB; ``inf`` where
        the phase never crosses −180°).
    phase_margin_deg : float
        180° + ∠L at the gain crossover with the smallest |margin|, deg (``inf`` when |L|
        never crosses 1).
    crossover_rad_s : float
        That gain crossover, rad/s (NaN when none).
    phase_crossover_rad_s : float
        That phase crossover, rad/s (NaN when none).
    delay_margin_s : float
        The smallest pure delay that destabilises the loop, s: min over gain crossovers
        of (phase margin, rad, in [0, 2π)) / ω; 0 when the closed loop is unstable,
        ``inf`` without a gain crossover.
    bandwidth_rad_s : float
        First ω where the closed loop |T(jω)| falls 3 dB below |T(0)|, rad/s.
    poles : ndarray of complex
        Poles of this loop closed, rad/s.
    stable : bool
        Whether every pole has a negative real part.
    gain_crossovers_rad_s, phase_crossovers_rad_s : tuple of float
        Every crossover found, rad/s.
    """

    gain_margin: float
    phase_margin_deg: float
    crossover_rad_s: float
    phase_crossover_rad_s: float
    delay_margin_s: float
    bandwidth_rad_s: float
    poles: np.ndarray
    stable: bool
    gain_crossovers_rad_s: tuple[float, ...]
    phase_crossovers_rad_s: tuple[float, ...]

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-able; poles as [real, imag] pairs)."""
        d = asdict(self)
        d["poles"] = [[float(p.real), float(p.imag)] for p in self.poles]
        d["gain_crossovers_rad_s"] = list(self.gain_crossovers_rad_s)
        d["phase_crossovers_rad_s"] = list(self.phase_crossovers_rad_s)
        return d


@dataclass(frozen=True)
class Margins:
    """The margins of both loops of a cascade (:func:`margins`).

    Attributes
    ----------
    speed : LoopMargins
        The speed loop L_s = (K_P + K_I/s)·G_w.
    position : LoopMargins
        The position loop with the speed loop closed, L_p = (K_pp + K_pi/s)·T_s/s; its
        ``poles`` are the whole cascade's.
    gains : LoopGains
        The gains analysed; ``gains.linearised`` says the speed gains are a fuzzy PI's
        at rest (e = ec = 0), frozen.
    frequency_range_rad_s : tuple of float
        The span searched, rad/s.
    loops : Loops
        The loops' frequency responses (``speed_open(w)``, ``position_open(w)``, ...).
    """

    speed: LoopMargins
    position: LoopMargins
    gains: LoopGains
    frequency_range_rad_s: tuple[float, float]
    loops: Loops = field(repr=False, compare=False)

    @property
    def linearised(self) -> bool:
        """Whether the speed controller is a fuzzy PI linearised at its gains at rest."""
        return self.gains.linearised

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-able)."""
        return {
            "speed": self.speed.to_dict(),
            "position": self.position.to_dict(),
            "gains": asdict(self.gains),
            "linearised": self.linearised,
        }

    def plot(self, n: int = 2000) -> Figure:
        """Bode plots of both open loops, margins marked. Needs matplotlib.

        Parameters
        ----------
        n : int
            Frequencies plotted over :attr:`frequency_range_rad_s`.

        Returns
        -------
        matplotlib.figure.Figure
            Magnitude (dB) and phase (deg) of L_s and L_p.

        Raises
        ------
        ImportError
            Without matplotlib.
        """
        from .plot import bode_figure

        return bode_figure(self, n)


def _bisect(f: Callable[[float], float], lo: float, hi: float) -> float:
    """A root of f between lo and hi (f changes sign there), by Brent's method in log ω."""
    from scipy.optimize import brentq  # type: ignore[import-untyped, unused-ignore]

    a, b = math.log(lo), math.log(hi)

    def g(u: float) -> float:
        return f(math.exp(u))

    if (g(a) < 0.0) == (g(b) < 0.0):
        return math.sqrt(lo * hi)  # exp(log ω) moved an end across a root sitting on it
    root: float = brentq(g, a, b, xtol=1e-15, rtol=1e-15)
    return float(math.exp(root))


def _crossings(values: FloatArray, w: FloatArray, f: Callable[[float], float]) -> list[float]:
    """Refined roots of f where the sampled ``values`` change sign."""
    idx = np.flatnonzero(np.signbit(values[:-1]) != np.signbit(values[1:]))
    return [_bisect(f, float(w[i]), float(w[i + 1])) for i in idx]


def _one(v: Any) -> complex:
    return complex(np.asarray(v).reshape(-1)[0])


def _gain_crossovers(loop: Response, w: FloatArray, mag: FloatArray) -> list[float]:
    return _crossings(np.log(mag), w, lambda x: math.log(abs(_one(loop(np.array([x]))))))


def _phase_crossovers(loop: Response, w: FloatArray, values: Any) -> list[float]:
    # ∠L = −180° (mod 360°): Im L changes sign where Re L < 0.
    found = _crossings(values.imag, w, lambda x: _one(loop(np.array([x]))).imag)
    return [x for x in found if _one(loop(np.array([x]))).real < 0.0]


def _phase_margin_deg(value: complex) -> float:
    # python-control's convention: PM in [−180°, 180°).
    return float(np.remainder(math.degrees(math.atan2(value.imag, value.real)), 360.0) - 180.0)


#: The bandwidth's drop: 3 dB exactly (10^(−3/20), python-control's ``bandwidth`` too).
DROP = 10.0 ** (-3.0 / 20.0)


def _bandwidth(closed: Response, w: FloatArray) -> float:
    """First ω where |T| falls 3 dB below |T(0)| (T(0) read at the bottom of the span)."""
    mag = np.abs(closed(w))
    level = mag[0] * DROP
    below = np.flatnonzero(mag < level)
    if below.size == 0:
        return math.inf
    i = int(below[0])
    if i == 0:
        return float(w[0])
    return _bisect(lambda x: abs(_one(closed(np.array([x])))) - level, float(w[i - 1]), float(w[i]))


def loop_margins(loop: Response, closed: Response, poles: np.ndarray, w: FloatArray) -> LoopMargins:
    """The margins of the open loop ``loop`` (closed: ``closed``, with ``poles``) on ``w``."""
    values = loop(w)
    wc = _gain_crossovers(loop, w, np.abs(values))
    w180 = _phase_crossovers(loop, w, values)
    stable = bool(np.all(poles.real < 0.0))
    pms = [_phase_margin_deg(_one(loop(np.array([x])))) for x in wc]
    gms = [1.0 / abs(_one(loop(np.array([x])))) for x in w180]
    pm, wgc = (math.inf, math.nan) if not pms else min(zip(pms, wc), key=lambda p: abs(p[0]))
    gm, wpc = (math.inf, math.nan) if not gms else min(zip(gms, w180), key=lambda g: abs(math.log(g[0])))
    if not wc:
        delay = math.inf
    elif not stable:
        delay = 0.0
    else:
        delay = min(math.radians(p % 360.0) / x for p, x in zip(pms, wc))
    return LoopMargins(
        gain_margin=float(gm),
        phase_margin_deg=float(pm),
        crossover_rad_s=float(wgc),
        phase_crossover_rad_s=float(wpc),
        delay_margin_s=float(delay),
        bandwidth_rad_s=float(_bandwidth(closed, w)),
        poles=poles,
        stable=stable,
        gain_crossovers_rad_s=tuple(wc),
        phase_crossovers_rad_s=tuple(w180),
    )


def margins(cascade: Cascade, gains: LoopGains | None = None) -> Margins:
    """Gain and phase margins, crossovers, delay margin and bandwidth of both loops.

    Parameters
    ----------
    cascade : Cascade
        The cascade; a fuzzy PI is linearised at its gains at rest (e = ec = 0), frozen
        (``result.linearised``). A sampled cascade is analysed as the discrete loop it
        runs (hold, forward-Euler integrators, computation delay; ``SampledLoops``), up
        to the Nyquist frequency π/h.
    gains : LoopGains, optional
        Analyse at these gains instead (the plant stays the cascade's).

    Returns
    -------
    Margins
        ``.speed`` (the speed loop) and ``.position`` (the position loop, speed loop
        closed), each a :class:`LoopMargins`.

    Raises
    ------
    InvalidParameterError
        A sampled cascade with ``position_every`` > 1: its multi-rate loop is not
        modelled.

    Notes
    -----
    Feedforward acts outside both loops, so it changes no margin. Crossovers are found
    on a log grid and refined by bisection; the conventions follow python-control's
    ``stability_margins`` (``docs/tuning.md``).
    """
    loops = loops_of(cascade, gains)
    lo, hi = loops.frequency_range()
    w = np.logspace(math.log10(lo), math.log10(hi), int(POINTS_PER_DECADE * math.log10(hi / lo)) + 1)
    speed = loop_margins(loops.speed_open, loops.speed_closed, loops.speed_poles(), w)
    position = loop_margins(loops.position_open, loops.position_closed, loops.cascade_poles(), w)
    return Margins(speed, position, loops.gains, (lo, hi), loops)
