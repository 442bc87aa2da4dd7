"""Servo-loop simulation (paper section 4): a joint reference drives a cascade of a
position PI (28s + 1.8)/s, a speed PI (K_P0 = 40, K_I0 = 3) or fuzzy PI, and the motor
G(s) of Table 3.

:class:`Cascade` holds one configuration; :meth:`Cascade.simulate` runs a user
reference sampled on times ``t`` and returns a :class:`ServoResponse` on those times;
:meth:`Cascade.simulate_leg` runs the paper's path from the planner and the kinematics
inside Rust. :func:`simulate_many` runs many cascades at once (batched, on all cores).
Build the paper's cascade with :func:`prp3.paper.cascade`.

Units: the motor angle in degrees (the paper's 1:1 transmission maps 1 mm of carriage
to 1 deg), speeds in deg/s, times in s; the controller output u in the plant's input
units. The methods, their accuracy and the metrics' definitions are in
``docs/servo-methods.md``; what the simulations found, the fuzzy PI's gain limit cycle
among it, in ``docs/findings.md``.
"""

from __future__ import annotations

import math
import os
import sys
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from . import _core, _interop
from ._arrays import FloatArray, _invalid, integer, number, real, vector
from ._cascade_options import CascadeOptions

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from typing_extensions import Unpack

__all__ = ["Cascade", "CascadeOptions", "ServoResponse", "Stability", "discretise", "realise", "simulate_many"]

Controller = Literal["pi", "fuzzy-pi"]

#: The metric keys of :meth:`ServoResponse.metrics` and the recorded signals, in order,
#: as the core declares them.
METRIC_KEYS, SIGNALS = (tuple(x) for x in _core.servo_names())
_FIELDS = (*SIGNALS, "error")

#: The core's options table: one dict per option (name, kind, choices, allowed, unit,
#: group, doc, defaults per preset and controller).
OPTIONS: tuple[dict[str, Any], ...] = tuple(_core.cascade_options())
#: Keywords :class:`Cascade` takes besides the table's options.
EXTRAS = {
    "preset": (
        "{'paper', 'digital-drive'}",
        "the starting point: the paper's loop (default) or a 20 kHz digital drive",
    ),
    "plant": (
        "control.TransferFunction or control.StateSpace",
        "the motor u -> angle as a python-control system (SISO, continuous); sets plant_num/plant_den or plant_a/b/c",
    ),
}


#: Options that take a sequence (coefficients, a matrix), by every name they go by.
_SEQUENCES = {n for o in OPTIONS if o["kind"] in ("reals", "matrix") for n in (o["name"], *o["aliases"])}
#: Deprecated option names and the option each now is, from the table.
_ALIASES = {alias: o["name"] for o in OPTIONS for alias in o.get("aliases", ())}
_PACKAGE = os.path.dirname(os.path.abspath(__file__))


def _deprecated(old: str, new: str) -> None:
    # Point at the user's line: the first frame outside the prp3 package.
    frame, level = sys._getframe(1), 2
    while frame.f_back is not None and os.path.abspath(frame.f_code.co_filename).startswith(_PACKAGE):
        frame, level = frame.f_back, level + 1
    warnings.warn(f"{old!r} is deprecated: use {new!r}", DeprecationWarning, stacklevel=level)


@dataclass(frozen=True)
class Stability:
    """The stability check every run makes first (:meth:`Cascade.stability`).

    Attributes
    ----------
    continuous_abscissa : float
        Largest real part of the continuous closed loop's poles over the checked gain
        sets, rad/s.
    sampled_radius : float or None
        Largest spectral radius of the sampled loop (sampled method only).
    stable : bool
        Whether the run is stable by this check.
    """

    continuous_abscissa: float
    sampled_radius: float | None
    stable: bool

    def __getitem__(self, key: str) -> Any:
        # The dict this used to be ("abscissa", "radius", "stable"), for one release.
        name = {"abscissa": "continuous_abscissa", "radius": "sampled_radius"}.get(key, key)
        _deprecated(f"stability()[{key!r}]", f"stability().{name}")
        return getattr(self, name)


@dataclass(frozen=True, repr=False)
class ServoResponse:
    """One simulated joint, sampled on ``t``.

    Attributes
    ----------
    t : ndarray
        Times, s.
    reference, output, error : ndarray
        Reference r, motor angle θ and tracking error θ − r, deg.
    speed, speed_reference, speed_error : ndarray
        Motor speed w, speed reference w_r and speed error e = w_r − w (the fuzzy PI's
        input), deg/s.
    u : ndarray
        Controller output (plant input units).
    kp, ki : ndarray
        Speed PI gains in use (constant for the PI).
    meta : dict
        ``controller``, ``method``, ``step_s``, ``steps``, the effective options, and
        ``kp_swings``, ``kp_first_swing_s`` as the run counted them at every gain update.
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

    def __post_init__(self) -> None:
        n = np.shape(self.t)
        for name in _FIELDS[1:]:
            if np.shape(getattr(self, name)) != n:
                raise _invalid(name, f"shape {np.shape(getattr(self, name))}", f"one value per time, shape {n}")

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def __repr__(self) -> str:
        worst = float(np.max(np.abs(self.error))) if len(self) else math.nan
        return (
            f"ServoResponse({_interop.span(self.t)}, controller={self.meta.get('controller')!r}, "
            f"method={self.meta.get('method')!r}, max |error| = {worst:.4g} deg)"
        )

    def metrics(
        self,
        band: float | None = None,
        lag_max_s: float | None = None,
        lag_resolution_s: float | None = None,
        **deprecated: float,
    ) -> dict[str, float]:
        """The paper's tracking metrics, computed in Rust (defined in ``docs/servo-methods.md``).

        Parameters
        ----------
        band : float, optional
            Band of the adjustment and settling times, a fraction of the stroke (default
            the cascade's, 0.02).
        lag_max_s : float, optional
            Largest lag searched, s (default 0.1).
        lag_resolution_s : float, optional
            Resolution of the lag, s (default 1e-5).

        Returns
        -------
        dict
            The metrics by name (``METRIC_KEYS``), each in the unit its name carries.

        Raises
        ------
        InvalidParameterError
            An option out of range.
        """
        for old, new in (("lag_max", "lag_max_s"), ("lag_resolution", "lag_resolution_s")):
            if old in deprecated:
                _deprecated(old, new)
                lag_max_s = deprecated.pop(old) if new == "lag_max_s" else lag_max_s
                lag_resolution_s = deprecated.pop(old) if new == "lag_resolution_s" else lag_resolution_s
        if deprecated:
            raise TypeError(f"metrics() got unexpected keyword arguments {sorted(deprecated)}")
        o = self.meta.get("options", {})

        def pick(name: str, value: float | None) -> float:
            return number(name, o.get(name, 0.0) if value is None else value)

        return dict(
            _core.servo_metrics(
                self.t,
                self.reference,
                self.output,
                self.speed,
                self.u,
                self.kp,
                self.ki,
                pick("band", band),
                pick("lag_max_s", lag_max_s),
                pick("lag_resolution_s", lag_resolution_s),
                int(self.meta.get("kp_swings", 0)),
                float(self.meta.get("kp_first_swing_s", math.nan)),
            )
        )

    def gain_swings(self, gain: str = "kp", fraction: float = 0.25) -> dict[str, float]:
        """Count the swings of a fuzzy gain across its recorded range.

        A swing is a passage of the gain from the bottom ``fraction`` of its recorded range
        [min, max] to the top ``fraction``, or back (a Schmitt trigger). The count is only
        as good as the recording: sample at least ≈ 4 times per oscillation period (10⁻⁶ s
        for the paper's loop), or it aliases. ``metrics()["kp_swings"]`` counts K_P's swings
        in the run itself, at every gain update.

        Parameters
        ----------
        gain : {"kp", "ki"}
            Which gain.
        fraction : float
            Width of the bottom and top bands as a fraction of the range, in (0, 0.5).

        Returns
        -------
        dict
            ``swings`` (count), ``first_swing_s`` (time of the first, NaN if none), ``low``
            and ``high`` (the thresholds).

        Raises
        ------
        InvalidParameterError
            A gain other than "kp" or "ki", or a fraction outside (0, 0.5).
        """
        if gain not in ("kp", "ki"):
            raise _invalid("gain", repr(gain), "'kp' or 'ki'")
        fraction = number("fraction", fraction)
        if not 0.0 < fraction < 0.5:
            raise _invalid("fraction", fraction, "a fraction in (0, 0.5)")
        k = np.asarray(self.kp if gain == "kp" else self.ki, dtype=np.float64)
        if k.shape != np.shape(self.t):
            raise _invalid(gain, f"shape {k.shape}", f"one gain per time, shape {np.shape(self.t)}")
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

    def to_dict(self) -> dict[str, FloatArray]:
        """The recorded arrays by name (equal lengths, so ``pandas.DataFrame`` takes it);
        ``meta`` stays on the object."""
        return {k: getattr(self, k) for k in _FIELDS}

    def to_pandas(self) -> Any:
        """The recorded arrays as a ``pandas.DataFrame`` indexed by ``t`` (s); ``meta`` in
        its ``attrs``. Needs pandas."""
        return _interop.frame("ServoResponse", self.to_dict(), index="t", attrs=self.meta)

    def to_control(self) -> Any:
        """The response as a python-control ``TimeResponseData``: the motor angle as output
        and the reference as input, on ``t``. Needs python-control."""
        try:
            import control
        except ImportError as exc:
            raise ImportError("ServoResponse.to_control needs python-control: pip install control") from exc
        return control.TimeResponseData(
            self.t,
            self.output,
            inputs=self.reference,
            output_labels=["output"],
            input_labels=["reference"],
            title=f"prp3 {self.meta.get('controller', '')} cascade",
        )

    def plot(self, kind: str = "tracking", ax: Any = None) -> Figure:
        """Plot ``"tracking"`` (reference and output against t, paper Figs. 12–13),
        ``"error"`` (Fig. 14), ``"speed"`` or ``"gains"`` (K_P, K_I). Needs matplotlib."""
        from .plot import servo as _plot

        return _plot.response_figure(self, kind=kind, ax=ax)


def _response(d: dict[str, Any], meta: dict[str, Any]) -> ServoResponse:
    swings = {"kp_swings": int(d["kp_swings"]), "kp_first_swing_s": float(d["kp_first_swing_s"])}
    meta = dict(meta, steps=int(d["steps"]), **swings)
    arrays: dict[str, FloatArray] = {k: np.asarray(d[k], dtype=np.float64) for k in _FIELDS}
    return ServoResponse(**arrays, meta=meta)


#: File suffixes the ``surface`` option reads: fuzzy systems, and a saved surface.
SURFACE_SUFFIXES = (".fis", ".fcl", ".fll", ".npz")


def _check_schedule_system(name: str, system: Any) -> None:
    """Refuse (as parameter ``name``) a fuzzy system that cannot schedule a PI's gains:
    it needs 2 inputs (E, EC) and at least 2 outputs (dKp, dKi)."""
    n_in, n_out = len(system.inputs), len(system.outputs)
    if n_in != 2 or n_out < 2:
        raise _invalid(
            name,
            f"a system of {n_in} input(s) and {n_out} output(s)",
            "a system of 2 inputs (E, EC) and at least 2 outputs (dKp, dKi)",
        )


def _surface_option(value: Any) -> Any:
    """The ``surface`` option as the core takes it: a name, or a lookup surface's table (a
    fuzzy system is tabulated, a file read first)."""
    from . import fuzzy

    if isinstance(value, (str, os.PathLike)) and str(value).lower().endswith(SURFACE_SUFFIXES):
        value = fuzzy.Surface.load(value) if str(value).lower().endswith(".npz") else fuzzy.load(value)
    if isinstance(value, fuzzy.Fis):
        _check_schedule_system("surface", value)
        value = value.surface(measure_error=False)
    return value._core_surface if isinstance(value, fuzzy.Surface) else value


def _check_entries(name: str, value: Any) -> None:
    """Refuse a sequence (an option's coefficients, a matrix) longer on any axis than the
    core takes, before anything copies it: a broadcast view can claim terabytes, even one
    of zero entries, (10¹², 0)."""
    try:
        shape = np.shape(value)
    except ValueError:  # ragged: the core names what is wrong with it
        return
    cap = int(_core.MAX_OPTION_ENTRIES)
    if any(n > cap for n in shape):
        raise _invalid(name, f"shape {shape}", f"at most {cap} entries a row")


def _plant_options(plant: Any) -> dict[str, Any]:
    """A python-control SISO continuous system as the table's plant options."""
    try:
        import control
    except ImportError as exc:
        raise ImportError("plant= takes a python-control system: pip install control") from exc
    if not isinstance(plant, (control.TransferFunction, control.StateSpace)):
        raise _invalid("plant", f"a {type(plant).__name__}", "a control.TransferFunction or control.StateSpace")
    if plant.ninputs != 1 or plant.noutputs != 1 or not plant.isctime(strict=True):
        raise _invalid("plant", str(plant).splitlines()[0], "a continuous-time SISO system")
    if isinstance(plant, control.TransferFunction):
        return {"plant_num": [float(x) for x in plant.num[0][0]], "plant_den": [float(x) for x in plant.den[0][0]]}
    if np.any(np.asarray(plant.D) != 0):
        raise _invalid("plant", "a direct feedthrough D != 0", "D = 0 (the angle must not jump with u)")
    return {
        "plant_a": np.asarray(plant.A, dtype=float).tolist(),
        "plant_b": np.asarray(plant.B, dtype=float).reshape(-1).tolist(),
        "plant_c": np.asarray(plant.C, dtype=float).reshape(-1).tolist(),
    }


class Cascade:
    """A configured cascade for one joint: position PI → speed (fuzzy) PI → motor.

    Parameters
    ----------
    controller : {"pi", "fuzzy-pi"}
        The speed controller: the paper's PI or its fuzzy PI.
    **options
        ``preset``, ``plant`` and any option of the core's table (below), each keyword
        only; the rest stay the preset's.

    Raises
    ------
    InvalidParameterError
        An unknown option (the message suggests the closest), a value of the wrong type
        or out of its range, or an inconsistent configuration.

    Notes
    -----
    :func:`prp3.paper.cascade` and :func:`prp3.paper.digital_drive` build the presets.
    Every option is declared once, in the Rust core's table; the list below is generated
    from it.
    """

    _core_cascade: _core.Cascade
    _options: dict[str, Any]

    def __init__(self, controller: Controller = "pi", **options: Unpack[CascadeOptions]) -> None:
        opts: dict[str, Any] = dict(options)
        self._options = dict(opts)
        preset = opts.pop("preset", "paper")
        if not isinstance(preset, str):
            raise _invalid("preset", repr(preset), "'paper' or 'digital-drive'")
        if opts.get("plant") is not None:
            opts.update(_plant_options(opts.pop("plant")))
        opts.pop("plant", None)
        for key in [k for k in opts if k in _SEQUENCES]:
            _check_entries(key, opts[key])
        for key in [k for k in opts if k in _ALIASES]:
            if _ALIASES[key] in opts:
                raise _invalid(key, "given with its new name", f"one of {key!r} and {_ALIASES[key]!r}")
            _deprecated(key, _ALIASES[key])
            opts[_ALIASES[key]] = opts.pop(key)
        if not isinstance(controller, str):
            raise _invalid("controller", repr(controller), "'pi' or 'fuzzy-pi'")
        if "surface" in opts:
            opts["surface"] = _surface_option(opts["surface"])
        self._core_cascade = _core.Cascade(controller, preset, opts)

    @property
    def controller(self) -> str:
        """``"pi"`` or ``"fuzzy-pi"``."""
        return self._core_cascade.controller

    @property
    def settings(self) -> dict[str, Any]:
        """Every option's value in effect (the preset's where not given), by name."""
        return dict(self._core_cascade.options())

    @property
    def method(self) -> str:
        """``"exact"``, ``"trapezoidal"`` or ``"sampled"``."""
        return str(self.settings["method"])

    @property
    def step_s(self) -> float:
        """Integration step, s."""
        return float(self.settings["step_s"])

    @property
    def duration_s(self) -> float:
        """Simulated time of :meth:`simulate_leg` and :meth:`metrics_only`, s."""
        return float(self.settings["duration_s"])

    @property
    def step(self) -> float:
        """Deprecated: :attr:`step_s`."""
        _deprecated("step", "step_s")
        return self.step_s

    @property
    def options(self) -> dict[str, Any]:
        """The keyword options given (the rest are the preset's)."""
        return dict(self._options)

    def _meta(self) -> dict[str, Any]:
        s = self.settings
        return {"controller": self.controller, "method": s["method"], "step_s": s["step_s"], "options": s}

    def simulate(
        self,
        t: ArrayLike,
        q_ref: ArrayLike,
        q_dot_ref: ArrayLike | None = None,
        q_ddot_ref: ArrayLike | None = None,
        **deprecated: ArrayLike,
    ) -> ServoResponse:
        """Simulate the joint reference ``q_ref`` sampled at the times ``t``.

        Parameters
        ----------
        t : array_like
            Strictly increasing times, s. The loop starts at rest at ``q_ref[0]`` and runs
            from ``t[0]`` to ``t[-1]``.
        q_ref : array_like
            Joint angles (joint units: mm under the paper's 1:1 transmission ↔ deg).
        q_dot_ref, q_ddot_ref : array_like, optional
            The rates (joint units/s) and accelerations (joint units/s²) at ``t``. Without
            them the reference is linear between samples (zero acceleration); with them,
            cubic Hermite segments, which is what feedforward should read
            (``acceleration_feedforward`` needs them).

        Returns
        -------
        ServoResponse
            The signals on ``t``.

        Raises
        ------
        InvalidParameterError
            Bad times or values (the entry is named), or an option out of range.
        UnstableLoopError
            The linearised loop is unstable at this step (``max_stable_step``, s).
        DivergenceError
            The state left ``divergence_bound_deg`` (``time``, s).
        """
        q_dot_ref, q_ddot_ref = _rates(q_dot_ref, q_ddot_ref, deprecated)
        arrays = _reference(t, q_ref, q_dot_ref, q_ddot_ref)
        return _response(self._core_cascade.simulate(*arrays), self._meta())

    def simulate_leg(self, leg: int = 3, record_step_s: float = 1e-4, **deprecated: float) -> ServoResponse:
        """Simulate leg ``leg`` of the paper's robot along the paper's gate path.

        Parameters
        ----------
        leg : {1, 2, 3}
            The leg (legs 1 and 2 move alike on the paper's path).
        record_step_s : float
            Recording step, s.

        Returns
        -------
        ServoResponse
            The signals every ``record_step_s`` over the cascade's ``duration_s``.

        Raises
        ------
        InvalidParameterError, UnstableLoopError, DivergenceError
            As :meth:`simulate`.
        """
        if "record_step" in deprecated:
            _deprecated("record_step", "record_step_s")
            record_step_s = deprecated.pop("record_step")
        if deprecated:
            raise TypeError(f"simulate_leg() got unexpected keyword arguments {sorted(deprecated)}")
        leg = integer("leg", leg, 1, 3)
        d = self._core_cascade.simulate_leg(leg, number("record_step_s", record_step_s))
        return _response(d, dict(self._meta(), leg=leg))

    def metrics_only(
        self,
        t: ArrayLike,
        q_ref: ArrayLike,
        q_dot_ref: ArrayLike | None = None,
        q_ddot_ref: ArrayLike | None = None,
        **deprecated: ArrayLike,
    ) -> dict[str, float]:
        """The metrics of :meth:`simulate` on the same arguments without the arrays,
        recorded every ``record_step_s`` (default 10⁻⁵ s).

        Returns
        -------
        dict
            As :meth:`ServoResponse.metrics`.
        """
        q_dot_ref, q_ddot_ref = _rates(q_dot_ref, q_ddot_ref, deprecated)
        return dict(self._core_cascade.simulate_metrics(*_reference(t, q_ref, q_dot_ref, q_ddot_ref)))

    def stability(self, over_range: bool = False) -> Stability:
        """The check every run makes first: the loop linearised at its gains at rest, or
        with ``over_range`` also at the corners of the fuzzy gains' range (a conservative
        check). Continuous poles for the exact and trapezoidal methods, the sampled
        loop's spectral radius for the sampled one."""
        if not isinstance(over_range, (bool, np.bool_)):
            raise _invalid("over_range", repr(over_range), "True or False")
        return Stability(*self._core_cascade.stability(bool(over_range)))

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
        opts = "".join(f", {k}={v!r}" for k, v in self._options.items() if k != "plant")
        return f"Cascade({self.controller!r}{opts})"


def _rates(
    q_dot_ref: ArrayLike | None, q_ddot_ref: ArrayLike | None, deprecated: dict[str, ArrayLike]
) -> tuple[ArrayLike | None, ArrayLike | None]:
    """The rates, from their deprecated names ``qd_ref``/``qdd_ref`` too."""
    if "qd_ref" in deprecated:
        _deprecated("qd_ref", "q_dot_ref")
        q_dot_ref = deprecated.pop("qd_ref")
    if "qdd_ref" in deprecated:
        _deprecated("qdd_ref", "q_ddot_ref")
        q_ddot_ref = deprecated.pop("qdd_ref")
    if deprecated:
        raise TypeError(f"unexpected keyword arguments {sorted(deprecated)}")
    return q_dot_ref, q_ddot_ref


def _reference(
    t: ArrayLike, q_ref: ArrayLike, q_dot_ref: ArrayLike | None, q_ddot_ref: ArrayLike | None
) -> tuple[FloatArray, FloatArray, FloatArray | None, FloatArray | None]:
    """A user reference's arrays as C-contiguous float64 vectors (the rates when given)."""
    ts, _ = vector("t", t)
    qs, _ = vector("q_ref", q_ref)
    qd = None if q_dot_ref is None else vector("q_dot_ref", q_dot_ref)[0]
    qdd = None if q_ddot_ref is None else vector("q_ddot_ref", q_ddot_ref)[0]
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
    q_dot_ref: ArrayLike | None = None,
    q_ddot_ref: ArrayLike | None = None,
    **deprecated: ArrayLike,
) -> list[ServoResponse]:
    """Simulate several cascades in one call, each as :meth:`Cascade.simulate` would.

    Parameters
    ----------
    cascades : sequence of Cascade
        The cascades.
    t : array_like
        Shared times, s.
    q_ref : array_like
        One reference for all (shape ``(N,)``) or one row per cascade (``(len(cascades), N)``).
    threads : int, optional
        Threads (default: one per core; 1 runs in the calling thread). The results do not
        depend on it.
    q_dot_ref, q_ddot_ref : array_like, optional
        Rates and accelerations, shaped as ``q_ref``.

    Returns
    -------
    list of ServoResponse
        Each ``cascades[i].simulate(t, q_ref[i], ...)``'s result, bit for bit.

    Raises
    ------
    InvalidParameterError
        Mismatched shapes, or what :meth:`Cascade.simulate` raises for a cascade.
    UnstableLoopError, DivergenceError
        The first cascade (in order) whose run fails, as :meth:`Cascade.simulate` would.

    Notes
    -----
    Cascades of one structure (method, plant order, step, the options set or not; their
    values may differ, as in a gain study) advance together, up to eight at a time, in
    the servo's batch; the rest run alone. The call releases the GIL, and Ctrl-C stops
    it. Speed figures: ``BENCHMARKS.md``, servo.
    """
    q_dot_ref, q_ddot_ref = _rates(q_dot_ref, q_ddot_ref, deprecated)
    if isinstance(cascades, (str, bytes, Cascade)) or not isinstance(cascades, Sequence):
        raise _invalid("cascades", f"a {type(cascades).__name__}", "a sequence of prp3.Cascade objects")
    cs = list(cascades)
    bad = [type(c).__name__ for c in cs if not isinstance(c, Cascade)]
    if bad:
        raise _invalid("cascades", f"a {bad[0]} among them", "prp3.Cascade objects")
    ts, _ = vector("t", t)
    qs = _per_cascade("q_ref", q_ref, len(cs), ts.size)
    qd = None if q_dot_ref is None else _per_cascade("q_dot_ref", q_dot_ref, len(cs), ts.size)
    qdd = None if q_ddot_ref is None else _per_cascade("q_ddot_ref", q_ddot_ref, len(cs), ts.size)
    if not cs:
        return []
    n_threads = 0 if threads is None else integer("threads", threads, 1, 1024)
    dicts = _core.simulate_many([c._core_cascade for c in cs], ts, qs, n_threads, qd, qdd)
    return [_response(d, c._meta()) for d, c in zip(dicts, cs, strict=True)]


def _rebuild(controller: Controller, options: dict[str, Any]) -> Cascade:
    return Cascade(controller, **options)


def discretise(a: ArrayLike, b: ArrayLike, dt: float, method: str = "zoh") -> tuple[FloatArray, FloatArray, FloatArray]:
    """Discretise x' = A x + B u over ``dt`` s.

    Parameters
    ----------
    a : array_like
        A, n × n (1 ≤ n ≤ 64).
    b : array_like
        B, n × m (a vector is one column).
    dt : float
        Step, s (> 0).
    method : {"zoh", "foh", "tustin"}
        Zero-order hold (Γ₁ = 0), first-order hold (input linear over the step) or Tustin.

    Returns
    -------
    (Φ, Γ₀, Γ₁) : tuple of ndarray
        x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1}; exponentials are taken of the balanced matrix.

    Raises
    ------
    InvalidParameterError
        Names ``a``, ``b``, ``dt`` or ``method``.
    """
    for name, value in (("a", a), ("b", b)):
        _check_entries(name, value)
    am = np.ascontiguousarray(np.atleast_2d(real("a", a, "a square matrix of reals")))
    bm = real("b", b, "a matrix of reals with as many rows as a")
    if bm.ndim == 1:
        bm = bm.reshape(-1, 1)
    if am.ndim != 2 or bm.ndim != 2:
        raise _invalid("a", f"an array of shape {am.shape}", "a square matrix of reals")
    if not isinstance(method, str):
        raise _invalid("method", repr(method), "'zoh', 'foh' or 'tustin'")
    return _core.discretise(am, np.ascontiguousarray(bm), number("dt", dt), method)


def realise(num: ArrayLike, den: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """The balanced controllable-canonical realisation of num/den.

    Parameters
    ----------
    num, den : array_like
        Coefficients in descending powers of s.

    Returns
    -------
    (A, B, C, D) : tuple
        The realisation, balanced by powers of two.

    Raises
    ------
    InvalidParameterError
        An empty, non-finite or improper polynomial (names ``num`` or ``den``).
    """
    n = [float(x) for x in real("num", num, "coefficients (reals)").reshape(-1)]
    d = [float(x) for x in real("den", den, "coefficients (reals)").reshape(-1)]
    return _core.realise(n, d)


def _default_text(defaults: Mapping[str, Any]) -> str:
    """An option's defaults across the presets, compactly."""
    values = {k: repr(v) for k, v in defaults.items()}
    if len(set(values.values())) == 1:
        return next(iter(values.values()))
    return "; ".join(f"{k}: {v}" for k, v in values.items())


_PY_TYPES = {
    "real": "float",
    "optional-real": "float or None",
    "count": "int",
    "seed": "int",
    "flag": "bool",
    "reals": "sequence of float",
    "matrix": "sequence of sequence of float",
}


def options_doc() -> str:
    """The options of :class:`Cascade` in numpydoc form, generated from the core's table."""
    lines = []
    for name, (kind, doc) in EXTRAS.items():
        lines += [f"{name} : {kind}", f"    {doc[0].upper()}{doc[1:]}."]
    for o in OPTIONS:
        if o["kind"] == "choice":
            kind = "{" + ", ".join(repr(c) for c in o["choices"]) + "}"
        elif o["kind"] == "surface":
            names = "{" + ", ".join(repr(c) for c in o["choices"]) + "}"
            kind = f"{names}, prp3.fuzzy.Fis, prp3.fuzzy.Surface or a .fis/.fcl/.fll/.npz path"
        else:
            kind = _PY_TYPES[o["kind"]]
        unit = f", {o['unit']}" if o["unit"] else ""
        doc = o["doc"][0].upper() + o["doc"][1:]
        lines += [
            f"{o['name']} : {kind}",
            f"    {doc}{unit}. Allowed: {o['allowed']}. Default: {_default_text(o['defaults'])}.",
        ]
        if o["aliases"]:
            lines.append(f"    (Deprecated names: {', '.join(o['aliases'])}.)")
    return "\n".join(lines)


_PY_ANNOTATIONS = {
    "real": "float",
    "optional-real": "float | None",
    "count": "int",
    "seed": "int",
    "flag": "bool",
    "reals": "Sequence[float]",
    "matrix": "Sequence[Sequence[float]]",
}


def typed_dict_source() -> str:
    """The source of ``prp3._cascade_options``: the typed options, from the core's table
    (``scripts/gen-cascade-options`` writes it; a test checks it is current)."""
    lines = [
        '"""The typed keyword options of :class:`prp3.Cascade`, generated from the core\'s',
        'options table by ``scripts/gen-cascade-options``: do not edit by hand."""',
        "",
        "from __future__ import annotations",
        "",
        "from collections.abc import Sequence",
        "from os import PathLike",
        "from typing import Any, Literal, TypedDict",
        "",
        "from .fuzzy import Fis, Surface",
        "",
        "",
        "class CascadeOptions(TypedDict, total=False):",
        '    """Every keyword option of :class:`prp3.Cascade`."""',
        "",
        '    preset: Literal["paper", "digital-drive"]',
        "    plant: Any",
    ]
    for o in OPTIONS:
        if o["kind"] == "choice":
            ann = "Literal[" + ", ".join(f'"{c}"' for c in o["choices"]) + "]"
        elif o["kind"] == "surface":
            # The names as an alias, so that the annotation fits a line.
            names = "Literal[" + ", ".join(f'"{c}"' for c in o["choices"]) + "]"
            at = lines.index("class CascadeOptions(TypedDict, total=False):") - 1
            lines[at:at] = [f"SurfaceNames = {names}", ""]
            ann = "SurfaceNames | Fis | Surface | PathLike[str]"
        else:
            ann = _PY_ANNOTATIONS[o["kind"]]
        lines.append(f"    {o['name']}: {ann}")
        lines.extend(f"    {a}: {ann}" for a in o["aliases"])
    return "\n".join(lines) + "\n"


Cascade.__doc__ = (Cascade.__doc__ or "") + "\n    Options\n    -------\n    " + options_doc().replace("\n", "\n    ")
