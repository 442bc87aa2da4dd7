"""Servo-loop simulation (paper section 4): a joint reference drives a cascade of a
position PI (28s + 1.8)/s, a speed PI (K_P0 = 40, K_I0 = 3) or fuzzy PI, and the motor
G(s) of Table 3.

:class:`Cascade` holds one configuration; :meth:`Cascade.simulate` runs a user
reference sampled on times ``t`` and returns a :class:`ServoResponse` on those same
times. Build the paper's cascade with :func:`prp3.paper.cascade`. A reference given by
its angles alone is interpolated linearly (its rate the segments' slopes, its
acceleration zero); given its rates too (``qd_ref``, and ``qdd_ref``, e.g. a
:class:`~prp3.kinematics.JointTrajectory`'s), by cubic Hermite segments, which is what
feedforward should read. :meth:`Cascade.simulate_leg` takes the paper's path from the
planner and the kinematics in closed form inside Rust.

Units: the motor angle θ in degrees (the paper's 1:1 transmission maps 1 mm of carriage
to 1°), speeds in deg/s, times in s; the controller output u in the plant's input units.

Methods (``method=``)
---------------------
``"exact"``
    The fixed-gain PI loop is linear: its *closed* loop is discretised exactly (matrix
    exponential, first-order hold on the reference, so exact for a reference linear
    between its samples) on any grid. The PI preset, at 10⁻⁵ s.
``"trapezoidal"``
    The continuous loop by the trapezoidal rule with the gains held over each step
    (fuzzy gains read at the step's midpoint, e + (h/2)·ec, when ec is the model's rate;
    at the step's start for ``ec="difference"``). A-stable, it adds no artificial damping
    to the lightly damped inner speed loop (≈ 6·10⁵ rad/s, ζ ≈ 0.005). The fuzzy preset,
    at 2·10⁻⁷ s (≈ 10⁻⁶ deg from a converged run). Saturation with anti-windup (the
    gain outside or inside the integral) is read at each step's start and held over it,
    like the gains: first order where it switches (≈ 5·10⁻⁸ deg from scipy's Radau on a
    saturating 0.5 deg PI move, 6·10⁻⁷ deg with back-calculation, either form; on a
    well-damped motor that stays at the limit for 0.17 s, 2·10⁻⁸ deg at 2.5·10⁻⁶ s,
    5·10⁻⁷ deg with clamping).
``"sampled"``
    A sampled-data drive: ZOH plant, forward-Euler integrators, position and fuzzy
    updates every ``position_every`` / ``fuzzy_every`` steps, optional computation delay,
    saturation with anti-windup, encoder quantisation and seeded noise. The paper's loop
    is stable this way only below ≈ 3.1·10⁻⁸ s (K_P = 40): every run first checks the
    linearised loop and raises :class:`~prp3.errors.UnstableLoopError` naming the
    largest stable step (``allow_unstable=True`` runs anyway; a run whose state leaves
    ``divergence_bound`` raises :class:`~prp3.errors.DivergenceError` with the time).

Metrics (:meth:`ServoResponse.metrics`)
---------------------------------------
With the recorded times t₀ … t_N (T = t_N − t₀) and the tracking error
e = output − reference (actual minus desired, deg):

``mean_error_deg``
    (1/T) ∫ e dt (trapezoidal rule on the samples).
``rms_error_deg``
    √((1/T) ∫ e² dt).
``max_abs_error_deg``
    max |e| over the samples.
``lag_s``
    The τ ∈ [0, ``lag_max``] minimising the mean of (output(t) − reference(t − τ))² over
    the samples with t − τ ≥ t₀, resolved to ``lag_resolution`` (0.01 ms).
``velocity_peak_delay_s``
    Time of the peak |speed| minus time of the peak |reference rate|.
``adjustment_time_s``
    Reading 1 of the paper's "adjustment time": the first time (from t₀) after which
    |e| stays within ``band`` × stroke (2 %) to the end of the run; NaN if never.
``settling_time_s``
    Reading 2: the same, searched after and measured from the end of the reference's
    motion (``motion_end_s``); NaN if not settled within the run. The paper's PI value
    0.06 s is close to this reading (≈ 0.055 s on a 0 → 100 quintic).
``onset_delay_s``
    How much later the output than the reference first leaves the band around its start.
``peak_effort``, ``peak_speed_deg_s``, ``kp_min`` … ``ki_max``
    max |u|, max |speed|, and the ranges of the speed PI's gains.
``kp_swings``, ``kp_first_swing_s``
    Passages of K_P from the bottom quarter of the range its schedule allows
    (K_P0 + K_up·[min, max] of the surface, under the output reading) to the top quarter
    or back, counted by the run at *every* gain update, so no recording aliases them; and
    the time of the first (NaN: none). 0 for the PI. The fuzzy PI's limit cycle (below)
    shows as thousands.

The fuzzy PI's gain limit cycle
-------------------------------
Under the preset's readings the paper's fuzzy-PI loop leaves its smooth trajectory in
mid-move: the speed error's oscillation at the inner loop's ≈ 97 kHz grows, EC = K_ec·ec
saturates (ec ≈ ω·e with ω ≈ 6·10⁵ rad/s) and K_P swings over its whole range twice per
inner period (from ≈ 0.078 s on joint 3's path, ≈ 0.124 s on a 0 → 100 quintic over
[0.05, 0.25] s). Every frozen gain in that range is stable; the cycle comes from the
gains' dependence on ec, and it appears with exact inference, the corrected table,
``ec="difference"``, ``integral_form="inside"`` and the sampled loop alike. It barely
reaches the joint angle (≈ 10⁻⁵ deg), but it is why a stiff solver with steps much
longer than the inner period (Radau) lands 1.5·10⁻⁵ deg off: it damps the growing
oscillation and follows the unstable smooth trajectory. Record every 10⁻⁶ s to see it
(coarser records alias it) and count it with :meth:`ServoResponse.gain_swings`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from . import _core
from ._arrays import FloatArray, _invalid, integer, number, real, vector

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["Cascade", "ServoResponse", "discretise", "realise", "simulate_many"]

_FIELDS = (
    "t",
    "reference",
    "output",
    "error",
    "speed",
    "speed_reference",
    "speed_error",
    "u",
    "kp",
    "ki",
)


@dataclass(frozen=True)
class ServoResponse:
    """One simulated joint, sampled on ``t``.

    Attributes
    ----------
    t : ndarray
        Times, s.
    reference, output, error : ndarray
        Reference r, motor angle θ and tracking error θ − r, deg.
    speed, speed_reference, speed_error : ndarray
        Motor speed w, speed reference w_r (position controller output) and speed error
        e = w_r − w (the fuzzy PI's input), deg/s.
    u : ndarray
        Controller output (plant input units).
    kp, ki : ndarray
        Speed PI gains in use (constant for the PI).
    meta : dict
        ``controller``, ``method``, ``step`` (s), ``steps``, the metric options, and
        ``kp_swings``, ``kp_first_swing_s``: K_P's swings as the run counted them at every
        gain update (see :meth:`gain_swings`; the metrics report them too).
    """

    t: FloatArray
    reference: FloatArray
    output: FloatArray
    error: FloatArray
    speed: FloatArray
    speed_reference: FloatArray
    speed_error: FloatArray
    u: FloatArray
    kp: FloatArray
    ki: FloatArray
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def metrics(
        self,
        band: float | None = None,
        lag_max: float | None = None,
        lag_resolution: float | None = None,
    ) -> dict[str, float]:
        """The paper's tracking metrics (defined in :mod:`prp3.servo`), computed in Rust.

        Parameters
        ----------
        band : float, optional
            Band of the adjustment and settling times as a fraction of the stroke
            (default the cascade's, 0.02).
        lag_max : float, optional
            Largest lag searched, s (default 0.1).
        lag_resolution : float, optional
            Resolution of the lag, s (default 1e-5).
        """
        o = self.meta.get("metric_options", {})
        return dict(
            _core.servo_metrics(
                self.t,
                self.reference,
                self.output,
                self.speed,
                self.u,
                self.kp,
                self.ki,
                number("band", o.get("band", 0.02) if band is None else band),
                number("lag_max", o.get("lag_max", 0.1) if lag_max is None else lag_max),
                number("lag_resolution", o.get("lag_resolution", 1e-5) if lag_resolution is None else lag_resolution),
                int(self.meta.get("kp_swings", 0)),
                float(self.meta.get("kp_first_swing_s", math.nan)),
            )
        )

    def gain_swings(self, gain: str = "kp", fraction: float = 0.25) -> dict[str, float]:
        """Count the swings of a fuzzy gain across its recorded range: how a chattering
        gain shows.

        A swing is a passage of the gain from the bottom ``fraction`` of its recorded range
        [min, max] to the top ``fraction``, or back (a Schmitt trigger, so a gain that
        wanders near one threshold is not counted). A smooth schedule swings a few times
        at most; the paper's fuzzy PI, whose speed error oscillates at the inner loop's
        ≈ 97 kHz from mid-move, swings twice per inner period (see
        ``rust/tests/servo_limit_cycle.rs``). The count is only as good as the recording:
        sample at least ≈ 4 times per oscillation period (10⁻⁶ s for the paper's loop), or
        the oscillation aliases into a slow one. The run itself also counts K_P's swings,
        at every gain update and against the range its schedule allows, so no recording
        aliases them: ``metrics()["kp_swings"]``.

        Parameters
        ----------
        gain : {"kp", "ki"}
            Which gain.
        fraction : float
            Width of the bottom and top bands as a fraction of the range, in (0, 0.5).

        Returns
        -------
        dict
            ``swings`` (count), ``first_swing_s`` (time of the first, NaN if none),
            ``low``, ``high`` (the thresholds).
        """
        if gain not in ("kp", "ki"):
            raise _invalid("gain", repr(gain), "'kp' or 'ki'")
        if not 0.0 < fraction < 0.5:
            raise _invalid("fraction", fraction, "a fraction in (0, 0.5)")
        k = np.asarray(self.kp if gain == "kp" else self.ki, dtype=np.float64)
        if k.shape != np.shape(self.t):
            raise _invalid(gain, f"{k.size} samples", f"one per time ({np.size(self.t)})")
        if not np.all(np.isfinite(k)):
            raise _invalid(gain, "non-finite values", "finite gains")
        lo, hi = (float(k.min()), float(k.max())) if k.size else (0.0, 0.0)
        low, high = lo + fraction * (hi - lo), hi - fraction * (hi - lo)
        if not hi > lo:
            return {"swings": 0, "first_swing_s": math.nan, "low": low, "high": high}
        # +1 above the top band, −1 below the bottom one, 0 between: carry the last band.
        side = np.where(k > high, 1, np.where(k < low, -1, 0))
        at = np.flatnonzero(side)
        changes = at[1:][np.diff(side[at]) != 0]
        first = float(self.t[changes[0]]) if changes.size else math.nan
        return {"swings": int(changes.size), "first_swing_s": first, "low": low, "high": high}

    def to_dict(self) -> dict[str, Any]:
        """The arrays and ``meta`` as a dict."""
        d: dict[str, Any] = {k: getattr(self, k) for k in _FIELDS}
        d["meta"] = dict(self.meta)
        return d

    def plot(self, kind: str = "tracking", ax: Any = None) -> Figure:
        """Plot: ``"tracking"`` (reference and output against t, paper Figs. 12–13),
        ``"error"`` (tracking error, Fig. 14), ``"speed"`` or ``"gains"`` (K_P, K_I).
        Needs matplotlib."""
        from .plot import servo as _plot

        return _plot.response_figure(self, kind=kind, ax=ax)


def _response(d: dict[str, Any], meta: dict[str, Any]) -> ServoResponse:
    swings = {"kp_swings": int(d["kp_swings"]), "kp_first_swing_s": float(d["kp_first_swing_s"])}
    meta = dict(meta, steps=int(d["steps"]), **swings)
    arrays: dict[str, FloatArray] = {k: np.asarray(d[k], dtype=np.float64) for k in _FIELDS}
    return ServoResponse(**arrays, meta=meta)


class Cascade:
    """A configured cascade for one joint: position PI → speed (fuzzy) PI → motor.

    Build it with :func:`prp3.paper.cascade`, which starts from the paper's preset and
    takes every option as a keyword (names, units and defaults in its docstring).
    """

    _core_cascade: _core.Cascade
    _options: dict[str, Any]

    def __init__(self, controller: str = "pi", **options: Any) -> None:
        self._options = dict(options)
        self._core_cascade = _core.Cascade(str(controller), **options)

    @property
    def controller(self) -> str:
        """``"pi"`` or ``"fuzzy-pi"``."""
        return self._core_cascade.controller

    @property
    def method(self) -> str:
        """``"exact"``, ``"trapezoidal"`` or ``"sampled"``."""
        return self._core_cascade.method

    @property
    def step(self) -> float:
        """Integration step, s."""
        return self._core_cascade.step

    @property
    def options(self) -> dict[str, Any]:
        """The keyword options given (the rest are the preset's)."""
        return dict(self._options)

    def _meta(self) -> dict[str, Any]:
        o = self._options
        return {
            "controller": self.controller,
            "method": self.method,
            "step": self.step,
            "options": dict(o),
            "metric_options": {
                "band": o.get("band", 0.02),
                "lag_max": o.get("lag_max", 0.1),
                "lag_resolution": o.get("lag_resolution", 1e-5),
            },
        }

    def simulate(
        self, t: ArrayLike, q_ref: ArrayLike, qd_ref: ArrayLike | None = None, qdd_ref: ArrayLike | None = None
    ) -> ServoResponse:
        """Simulate the joint reference ``q_ref`` (joint units: mm under the paper's 1:1
        transmission ↔ deg) sampled at the strictly increasing times ``t`` (s). The loop
        starts at rest at ``q_ref[0]`` and runs from ``t[0]`` to ``t[-1]``; the result is
        sampled on ``t``.

        Between the samples the reference is interpolated linearly, so its rate is the
        segment's slope and its acceleration zero. Give the rates ``qd_ref`` (joint
        units/s) at the same times, and the accelerations ``qdd_ref`` (joint units/s²)
        if known, to interpolate it by cubic Hermite segments instead: the velocity
        feedforward and the fuzzy PI's analytic ec then read the true rate, and the
        acceleration feedforward its acceleration (linear between the ``qdd_ref``
        samples, or the cubic's). ``acceleration_feedforward`` needs them: on the linear
        interpolant it would read zero, and the run is refused.

        Raises
        ------
        InvalidParameterError
            Bad times or values (names the entry), or an option out of range.
        UnstableLoopError
            The linearised loop is unstable at this step (``max_stable_step`` attribute).
        DivergenceError
            The state left ``divergence_bound`` (``time`` attribute, s).
        """
        return _response(self._core_cascade.simulate(*_reference(t, q_ref, qd_ref, qdd_ref)), self._meta())

    def simulate_leg(self, leg: int = 3, record_step: float = 1e-4) -> ServoResponse:
        """Simulate leg ``leg`` (1, 2 or 3) of the paper's robot along the paper's gate
        path for the cascade's duration (0.3 s); the reference comes from the planner and
        the kinematics in closed form inside Rust. Recorded every ``record_step`` s."""
        leg = integer("leg", leg, 1, 3)
        d = self._core_cascade.simulate_leg(leg, number("record_step", record_step))
        return _response(d, dict(self._meta(), leg=leg))

    def metrics_only(
        self, t: ArrayLike, q_ref: ArrayLike, qd_ref: ArrayLike | None = None, qdd_ref: ArrayLike | None = None
    ) -> dict[str, float]:
        """The metrics of :meth:`simulate` (same arguments) without returning the arrays
        (records every ``record_step``, default 10⁻⁵ s)."""
        return dict(self._core_cascade.simulate_metrics(*_reference(t, q_ref, qd_ref, qdd_ref)))

    def stability(self) -> dict[str, Any]:
        """The check every run makes first, at the gains at rest: ``abscissa`` (largest
        real part of the continuous closed loop's poles, rad/s), ``radius`` (spectral
        radius of the sampled loop, or None), ``stable``."""
        a, r, s = self._core_cascade.stability()
        return {"abscissa": a, "radius": r, "stable": s}

    def max_stable_step(self) -> float | None:
        """The largest step (s) at which this cascade as a *sampled* loop is stable at
        its gains at rest, or None when the continuous loop is unstable."""
        return self._core_cascade.max_stable_step()

    def plant(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """The balanced realisation (A, B, C) of the motor and its speed row C·A."""
        return self._core_cascade.plant()

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (self.controller, self._options))

    def __repr__(self) -> str:
        opts = "".join(f", {k}={v!r}" for k, v in self._options.items())
        return f"Cascade({self.controller!r}{opts})"


def _reference(
    t: ArrayLike, q_ref: ArrayLike, qd_ref: ArrayLike | None, qdd_ref: ArrayLike | None
) -> tuple[FloatArray, FloatArray, FloatArray | None, FloatArray | None]:
    """A user reference's arrays as C-contiguous float64 vectors (the rates when given)."""
    ts, _ = vector("t", t)
    qs, _ = vector("q_ref", q_ref)
    qd = None if qd_ref is None else vector("qd_ref", qd_ref)[0]
    qdd = None if qdd_ref is None else vector("qdd_ref", qdd_ref)[0]
    return ts, qs, qd, qdd


def _per_cascade(name: str, value: ArrayLike, n: int, size: int) -> FloatArray:
    """``value`` as one row per cascade: shape ``(size,)`` is shared by all ``n``."""
    a = real(name, value, "an array of reals")
    if a.ndim == 1 and a.size == size:
        a = np.broadcast_to(a, (n, size))
    if a.ndim != 2 or a.shape != (n, size):
        raise _invalid(name, f"an array of shape {np.shape(value)}", f"shape ({size},) or ({n}, {size})")
    return np.ascontiguousarray(a)


def simulate_many(
    cascades: Sequence[Cascade],
    t: ArrayLike,
    q_ref: ArrayLike,
    threads: int | None = None,
    qd_ref: ArrayLike | None = None,
    qdd_ref: ArrayLike | None = None,
) -> list[ServoResponse]:
    """Simulate several cascades in one call: ``q_ref`` is one reference for all (shape
    ``(N,)``) or one row per cascade (``(len(cascades), N)``), on the shared times ``t``
    (s); ``qd_ref`` and ``qdd_ref``, when given, its rates and accelerations of the same
    shape (see :meth:`Cascade.simulate`). Each result is what
    ``cascades[i].simulate(t, q_ref[i], ...)`` gives, bit for bit.

    Cascades that share a structure (trapezoidal fuzzy PI, the same step, readings and
    surface, no noise, quantisation, load or feedforward — for instance a gain study)
    advance together, up to eight at a time, in the servo's vectorised batch (a 4-lane
    batch for groups of two to four; cascades on the same reference share it): 1.3× a
    loop of :meth:`Cascade.simulate` for two, 1.9× for three, 2.3× for four, 3.6× for
    eight, on one thread (``benches/python/many.py``). Every other cascade runs alone. The
    batches and single runs spread over ``threads`` threads (default: one per core; ``1``
    runs in the calling thread); the results do not depend on the count. The call
    releases the GIL, and Ctrl-C stops it.

    Raises
    ------
    InvalidParameterError
        Mismatched shapes, or what :meth:`Cascade.simulate` raises for a cascade.
    UnstableLoopError, DivergenceError
        The first cascade (in order) whose run fails, as :meth:`Cascade.simulate` would.
    """
    cs = list(cascades)
    bad = [type(c).__name__ for c in cs if not isinstance(c, Cascade)]
    if bad:
        raise _invalid("cascades", f"a {bad[0]} among them", "prp3.Cascade objects")
    ts, _ = vector("t", t)
    qs = _per_cascade("q_ref", q_ref, len(cs), ts.size)
    qd = None if qd_ref is None else _per_cascade("qd_ref", qd_ref, len(cs), ts.size)
    qdd = None if qdd_ref is None else _per_cascade("qdd_ref", qdd_ref, len(cs), ts.size)
    if not cs:
        return []
    n_threads = 0 if threads is None else integer("threads", threads, 1, 1024)
    dicts = _core.simulate_many([c._core_cascade for c in cs], ts, qs, n_threads, qd, qdd)
    return [_response(d, c._meta()) for d, c in zip(dicts, cs, strict=True)]


def _rebuild(controller: str, options: dict[str, Any]) -> Cascade:
    return Cascade(controller, **options)


def discretise(a: ArrayLike, b: ArrayLike, dt: float, method: str = "zoh") -> tuple[FloatArray, FloatArray, FloatArray]:
    """Discretise x' = A x + B u over ``dt`` s: returns (Φ, Γ₀, Γ₁) with
    x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1}. ``method`` is ``"zoh"`` (Γ₁ = 0), ``"foh"``
    (input linear over the step) or ``"tustin"``. Exponentials are taken of the balanced
    matrix."""
    am = np.atleast_2d(real("a", a, "a square matrix of reals"))
    bm = real("b", b, "a matrix of reals with as many rows as a")
    if bm.ndim == 1:
        bm = bm.reshape(-1, 1)
    return _core.discretise(am.tolist(), bm.tolist(), number("dt", dt), str(method))


def realise(num: ArrayLike, den: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """The balanced controllable-canonical realisation (A, B, C, D) of num/den
    (coefficients in descending powers of s)."""
    n = [float(x) for x in real("num", num, "coefficients (reals)").reshape(-1)]
    d = [float(x) for x in real("den", den, "coefficients (reals)").reshape(-1)]
    return _core.realise(n, d)
