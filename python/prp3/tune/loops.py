"""The cascade's two loops as frequency responses and state matrices, built from the
core's own plant realisation (:meth:`prp3.Cascade.plant`) and gains, in the structure of
``rust/src/servo/model.rs``: speed error e = w_r − w, u = K_P e + K_I ∫e, speed
w = C_w x; position error ε = r − θ, w_r = K_pp ε + K_pi ∫ε (+ k_v ṙ, outside both loops).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from .._arrays import FloatArray, _invalid
from ..servo import Cascade

ComplexArray = Any


def build(controller: str, options: Mapping[str, Any]) -> Cascade:
    """``Cascade(controller, **options)`` for names and options known only at run time."""
    opts: dict[str, Any] = dict(options)
    return Cascade(cast(Any, controller), **opts)


@dataclass(frozen=True)
class LoopGains:
    """The gains the loops are analysed at.

    Attributes
    ----------
    kp, ki : float
        Speed PI, u per deg/s and u per deg (the fuzzy PI's gains at rest).
    kpp, kpi : float
        Position PI, 1/s and 1/s².
    linearised : bool
        Whether ``kp``, ``ki`` are a fuzzy PI's gains at rest rather than a PI's.
    """

    kp: float
    ki: float
    kpp: float
    kpi: float
    linearised: bool


def rest_gains(cascade: Cascade) -> LoopGains:
    """The speed gains every run starts from: the PI's, or the fuzzy PI's at e = ec = 0.

    Parameters
    ----------
    cascade : Cascade
        The cascade.

    Returns
    -------
    LoopGains
        The gains of both loops.

    Raises
    ------
    InvalidParameterError
        A sampled cascade whose position loop runs at another rate than its speed loop
        (``position_every`` > 1: a multi-rate loop, not modelled).
    """
    s = cascade.settings
    if s["method"] == "sampled" and int(s["position_every"]) != 1:
        raise _invalid(
            "position_every",
            str(s["position_every"]),
            "1 for margins of a sampled cascade (a multi-rate loop is not modelled)",
        )
    kpp, kpi = float(s["position_kp"]), float(s["position_ki"])
    if cascade.controller != "fuzzy-pi":
        return LoopGains(float(s["speed_kp"]), float(s["speed_ki"]), kpp, kpi, False)
    # The run's first gains are the rest gains (e = ec = 0): read them off a two-step run
    # on a constant reference, so the surface and the factor readings are the core's own.
    # allow_unstable: an unstable loop still has margins to report.
    probe = build(cascade.controller, dict(cascade.options, allow_unstable=True))
    h = float(s["step_s"])
    r = probe.simulate(np.array([0.0, 2.0 * h]), np.zeros(2))
    return LoopGains(float(r.kp[0]), float(r.ki[0]), kpp, kpi, True)


def _seen(poles: np.ndarray, plant: FloatArray, c_w: FloatArray) -> np.ndarray:
    """``poles`` less the one nearest each mode of ``plant`` that the speed row ``c_w``
    does not see (PBH test): such a mode stays where it is and is no pole of w_r → w."""
    left = list(poles)
    lam, vec = np.linalg.eig(plant)
    scale = np.linalg.norm(c_w)
    for i, mode in enumerate(lam):
        v = vec[:, i]
        if abs(c_w @ v) <= 1e-9 * scale * np.linalg.norm(v) and left:
            left.pop(int(np.argmin([abs(p - mode) for p in left])))
    return np.array(left)


class Loops:
    """Frequency responses and closed-loop matrices of a cascade's speed and position loops.

    Parameters
    ----------
    cascade : Cascade
        The cascade (exact or trapezoidal method).
    gains : LoopGains, optional
        Gains to analyse at (default: :func:`rest_gains`).
    """

    def __init__(self, cascade: Cascade, gains: LoopGains | None = None) -> None:
        self.gains = rest_gains(cascade) if gains is None else gains
        a, b, c, c_w = cascade.plant()
        self.a = np.asarray(a, dtype=float)
        self.b = np.asarray(b, dtype=float).reshape(-1)
        self.c = np.asarray(c, dtype=float).reshape(-1)
        self.c_w = np.asarray(c_w, dtype=float).reshape(-1)
        self._grid: dict[tuple[int, float, float, int], ComplexArray] = {}

    def _resolvent_b(self, w: FloatArray) -> ComplexArray:
        """(jωI − A)⁻¹ B for each ω, shape (len(w), n)."""
        n = self.a.shape[0]
        m = 1j * np.asarray(w, dtype=float)[:, None, None] * np.eye(n) - self.a
        rhs = np.broadcast_to(self.b[:, None], (len(w), n, 1))
        return np.linalg.solve(m, rhs)[:, :, 0]

    def plant_speed(self, w: FloatArray) -> ComplexArray:
        """G_w(jω) = C_w (jωI − A)⁻¹ B: u → motor speed, deg/s per u."""
        w = np.asarray(w, dtype=float)
        if w.size > 8:
            # The grids are evaluated by several loops: compute each once.
            key = (w.size, float(w[0]), float(w[-1]), hash(w.tobytes()))
            if key not in self._grid:
                self._grid[key] = self._resolvent_b(w) @ self.c_w
            return self._grid[key]
        return self._resolvent_b(w) @ self.c_w

    def speed_open(self, w: FloatArray) -> ComplexArray:
        """L_s(jω) = (K_P + K_I/jω) G_w(jω), the speed loop broken at e."""
        s = 1j * np.asarray(w, dtype=float)
        return (self.gains.kp + self.gains.ki / s) * self.plant_speed(w)

    def speed_closed(self, w: FloatArray) -> ComplexArray:
        """T_s(jω) = L_s / (1 + L_s): w_r → w."""
        loop = self.speed_open(w)
        return loop / (1.0 + loop)

    def position_plant(self, w: FloatArray) -> ComplexArray:
        """T_s(jω)/jω: w_r → θ with the speed loop closed (what the position PI drives)."""
        return self.speed_closed(w) / (1j * np.asarray(w, dtype=float))

    def position_open(self, w: FloatArray) -> ComplexArray:
        """L_p(jω) = (K_pp + K_pi/jω) T_s(jω)/jω, the position loop broken at ε."""
        s = 1j * np.asarray(w, dtype=float)
        return (self.gains.kpp + self.gains.kpi / s) * self.position_plant(w)

    def position_closed(self, w: FloatArray) -> ComplexArray:
        """r → θ without feedforward: L_p / (1 + L_p)."""
        loop = self.position_open(w)
        return loop / (1.0 + loop)

    def speed_matrix(self) -> FloatArray:
        """The speed loop closed, state [x, ∫e], input w_r: its A matrix."""
        n = self.a.shape[0]
        g = self.gains
        m = np.zeros((n + 1, n + 1))
        m[:n, :n] = self.a - g.kp * np.outer(self.b, self.c_w)
        m[:n, n] = g.ki * self.b
        m[n, :n] = -self.c_w
        return m

    def speed_poles(self) -> np.ndarray:
        """Poles of the speed loop closed: the speed matrix's, less each plant mode the speed
        does not see (the angle's integrator, PBH test), which stays fixed and is no pole
        of w_r → w."""
        return _seen(np.linalg.eigvals(self.speed_matrix()), self.a, self.c_w)

    def cascade_matrix(self) -> FloatArray:
        """The whole cascade closed, state [x, ∫ε, ∫e] (``model::closed_loop``): its A matrix."""
        n = self.a.shape[0]
        g = self.gains
        e_x = -(g.kpp * self.c + self.c_w)
        m = np.zeros((n + 2, n + 2))
        m[:n, :n] = self.a + g.kp * np.outer(self.b, e_x)
        m[:n, n] = g.kp * g.kpi * self.b
        m[:n, n + 1] = g.ki * self.b
        m[n, :n] = -self.c
        m[n + 1, :n] = e_x
        m[n + 1, n] = g.kpi
        return m

    def cascade_poles(self) -> np.ndarray:
        """Poles of the whole cascade closed, rad/s."""
        return np.linalg.eigvals(self.cascade_matrix())

    def frequency_range(self) -> tuple[float, float]:
        """A span of ω (rad/s) wide enough to hold every crossover of both loops."""
        marks = [abs(p) for p in np.linalg.eigvals(self.a) if abs(p) > 0.0]
        marks += [abs(p) for p in np.linalg.eigvals(self.speed_matrix()) if abs(p) > 0.0]
        marks += [abs(p) for p in np.linalg.eigvals(self.cascade_matrix()) if abs(p) > 0.0]
        g = self.gains
        for num, den in ((g.ki, g.kp), (g.kpi, g.kpp)):
            if num != 0.0 and den != 0.0:
                marks.append(abs(num / den))
        finite = [m for m in marks if math.isfinite(m)] or [1.0]
        return min(finite) * 1e-4, max(finite) * 1e4


class SampledLoops(Loops):
    """The loops of a sampled cascade: the plant held over each step of h s (the cascade's
    ``discretisation``), both PIs every step with forward-Euler integrators
    K·h/(z − 1), and with ``computation_delay`` each output applied a step late; responses
    at z = e^{jωh}, ω below π/h.

    Parameters
    ----------
    cascade : Cascade
        A sampled cascade (``position_every`` = 1).
    gains : LoopGains, optional
        Gains to analyse at (default: :func:`rest_gains`).
    """

    def __init__(self, cascade: Cascade, gains: LoopGains | None = None) -> None:
        super().__init__(cascade, gains)
        s = cascade.settings
        self.h = float(s["step_s"])
        self.delay = bool(s["computation_delay"])
        from ..servo import discretise

        phi, g0, g1 = discretise(self.a, self.b, self.h, str(s["discretisation"]))
        self.phi, self.gam = phi, (g0 + g1).reshape(-1)

    def _z(self, w: FloatArray) -> ComplexArray:
        return np.exp(1j * np.asarray(w, dtype=float) * self.h)

    def _held(self, w: FloatArray, row: FloatArray) -> ComplexArray:
        """row (zI − Φ)⁻¹ Γ (z⁻¹ with the computation delay) for each ω."""
        z, n = self._z(w), self.phi.shape[0]
        m = z[:, None, None] * np.eye(n) - self.phi
        x = np.linalg.solve(m, np.broadcast_to(self.gam[:, None], (len(z), n, 1)))[:, :, 0] @ row
        return x / z if self.delay else x

    def _pi(self, w: FloatArray, kp: float, ki: float) -> ComplexArray:
        return kp + ki * self.h / (self._z(w) - 1.0)

    def plant_speed(self, w: FloatArray) -> ComplexArray:
        """G_w(z): u → motor speed, deg/s per u."""
        return self._held(w, self.c_w)

    def speed_open(self, w: FloatArray) -> ComplexArray:
        """L_s(z) = (K_P + K_I h/(z − 1)) G_w(z), the speed loop broken at e."""
        return self._pi(w, self.gains.kp, self.gains.ki) * self.plant_speed(w)

    def position_plant(self, w: FloatArray) -> ComplexArray:
        """w_r → θ with the speed loop closed: C_s G_θ / (1 + L_s)."""
        c_s = self._pi(w, self.gains.kp, self.gains.ki)
        return c_s * self._held(w, self.c) / (1.0 + self.speed_open(w))

    def position_open(self, w: FloatArray) -> ComplexArray:
        """L_p(z) = (K_pp + K_pi h/(z − 1)) · (w_r → θ), the position loop broken at ε."""
        return self._pi(w, self.gains.kpp, self.gains.kpi) * self.position_plant(w)

    def _closed(self, outer: bool) -> FloatArray:
        """The speed loop (or the whole cascade) closed: state [x, (u_prev,) (∫ε,) ∫e]."""
        n, g, h = self.phi.shape[0], self.gains, self.h
        d = 1 if self.delay else 0
        size = n + d + (2 if outer else 1)
        iz, ip = size - 1, size - 2
        m = np.zeros((size, size))
        # e = w_r − C_w x with w_r = K_pp(−C x) + K_pi ∫ε in the cascade (r = 0).
        e_row = np.zeros(size)
        e_row[:n] = -self.c_w - (g.kpp * self.c if outer else 0.0)
        if outer:
            e_row[ip] = g.kpi
        u_row = g.kp * e_row
        u_row[iz] += g.ki
        m[:n, :n] = self.phi
        if self.delay:
            m[:n, n] = self.gam
            m[n] = u_row
        else:
            m[:n] += np.outer(self.gam, u_row)
        m[iz] = h * e_row
        m[iz, iz] += 1.0
        if outer:
            m[ip, :n] = -h * self.c
            m[ip, ip] = 1.0
        return m

    def _as_s(self, z: np.ndarray) -> np.ndarray:
        """z-plane poles as rad/s: ln z / h (a pole at 0, a pure delay, maps to −inf)."""
        with np.errstate(divide="ignore"):
            s: np.ndarray = np.log(z.astype(complex)) / self.h
        return s

    def speed_poles(self) -> np.ndarray:
        """Poles of the speed loop closed, as s = ln z / h, less each plant mode the speed
        does not see (PBH test on Φ)."""
        return self._as_s(_seen(np.linalg.eigvals(self._closed(False)), self.phi, self.c_w))

    def cascade_poles(self) -> np.ndarray:
        """Poles of the whole cascade closed, as s = ln z / h."""
        return self._as_s(np.linalg.eigvals(self._closed(True)))

    def frequency_range(self) -> tuple[float, float]:
        """The continuous loop's span, cut just below the Nyquist frequency π/h."""
        lo, hi = super().frequency_range()
        top = math.pi / self.h * (1.0 - 1e-9)
        return min(lo, top * 1e-6), min(hi, top)


def loops_of(cascade: Cascade, gains: LoopGains | None = None) -> Loops:
    """The loops a cascade runs: :class:`SampledLoops` for the sampled method, else the
    continuous :class:`Loops`."""
    sampled = cascade.settings["method"] == "sampled"
    return SampledLoops(cascade, gains) if sampled else Loops(cascade, gains)
