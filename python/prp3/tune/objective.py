"""What an optimisation minimises: the objectives (each a functional of one joint's run,
summed over the joints), the reference they run on, and the constraints.
Formulas and units: ``docs/tuning.md``."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._arrays import FloatArray, _invalid, integer, number, real
from ..servo import ServoResponse

__all__ = ["OBJECTIVES", "Constraints", "JointReference", "paper_reference", "parse_objective"]

#: Each objective's unit (per joint; the cost sums the joints).
OBJECTIVES: dict[str, str] = {
    "iae": "deg·s",  # ∫ |θ − r| dt
    "ise": "deg²·s",  # ∫ (θ − r)² dt
    "itae": "deg·s²",  # ∫ t |θ − r| dt
    "lag": "s",  # the metrics' lag_s
    "max_error": "deg",  # max |θ − r|
    "effort": "u²·s",  # ∫ u² dt
}


def parse_objective(objective: str | Mapping[str, float]) -> dict[str, float]:
    """An objective name, or a weighted sum ``{name: weight}``, as weights by name.

    Parameters
    ----------
    objective : str or mapping of str to float
        A name of :data:`OBJECTIVES` or weights of several.

    Returns
    -------
    dict
        Weight by objective name.

    Raises
    ------
    InvalidParameterError
        An unknown name or a weight that is not a finite real ≥ 0 (none > 0).
    """
    allowed = ", ".join(OBJECTIVES)
    if isinstance(objective, str):
        objective = {objective: 1.0}
    if not isinstance(objective, Mapping) or not objective:
        raise _invalid("objective", repr(objective), f"one of {allowed} or a mapping of them to weights")
    weights: dict[str, float] = {}
    for name, w in objective.items():
        if name not in OBJECTIVES:
            raise _invalid("objective", repr(name), f"one of {allowed}")
        value = number(f"objective[{name!r}]", w)
        if not (math.isfinite(value) and value >= 0.0):
            raise _invalid(f"objective[{name!r}]", value, "a finite weight >= 0")
        weights[name] = value
    if not any(w > 0.0 for w in weights.values()):
        raise _invalid("objective", repr(dict(objective)), "at least one weight > 0")
    return weights


def _trapezoid(y: FloatArray, t: FloatArray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def joint_cost(r: ServoResponse, weights: Mapping[str, float]) -> float:
    """The weighted objective of one joint's run.

    Parameters
    ----------
    r : ServoResponse
        The run.
    weights : mapping of str to float
        Weight by objective name (each term in its unit of :data:`OBJECTIVES`).

    Returns
    -------
    float
        Σ weight × term.
    """
    t, e = r.t, np.abs(r.error)
    terms = {
        "iae": lambda: _trapezoid(e, t),
        "ise": lambda: _trapezoid(e * e, t),
        "itae": lambda: _trapezoid((t - t[0]) * e, t),
        "lag": lambda: float(r.metrics()["lag_s"]),
        "max_error": lambda: float(np.max(e)),
        "effort": lambda: _trapezoid(r.u * r.u, t),
    }
    return float(sum(w * terms[name]() for name, w in weights.items() if w > 0.0))


@dataclass(frozen=True)
class JointReference:
    """The joint references an objective runs on, on one time grid.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times, s.
    q, q_dot, q_ddot : ndarray, shape (k, N)
        Motor angle (deg), speed (deg/s) and acceleration (deg/s²) of each joint; the
        rates may be None (the reference is then linear between samples).
    joints : tuple of int
        The joints' labels (1-based legs of the paper path).
    """

    t: FloatArray
    q: FloatArray
    q_dot: FloatArray | None
    q_ddot: FloatArray | None
    joints: tuple[int, ...]

    def digest(self) -> str:
        """A hash of the arrays (checkpoints refuse a different reference)."""
        import hashlib

        h = hashlib.sha256()
        for a in (self.t, self.q, self.q_dot, self.q_ddot):
            h.update(b"-" if a is None else np.ascontiguousarray(a).tobytes())
        return h.hexdigest()


def paper_reference(
    joints: Sequence[int] = (1, 3), duration_s: float = 0.3, record_step_s: float = 1e-4
) -> JointReference:
    """Legs ``joints`` of the paper's gate path through the paper's robot, in motor degrees.

    Parameters
    ----------
    joints : sequence of int
        Legs, each in {1, 2, 3}.
    duration_s : float
        Horizon, s (the path lasts 0.3 s; later, the end pose is held).
    record_step_s : float
        Grid step, s.

    Returns
    -------
    JointReference
        Angles, speeds and accelerations on ``[0, duration_s]``.

    Raises
    ------
    InvalidParameterError
        A leg outside {1, 2, 3}, no leg, a horizon ≤ 0 or a step outside (0, T/4].
    """
    from .. import paper

    legs = tuple(integer("joints", j, 1, 3) for j in joints)
    if not legs:
        raise _invalid("joints", "()", "at least one leg in {1, 2, 3}")
    horizon, step = number("duration_s", duration_s), number("record_step_s", record_step_s)
    if not (math.isfinite(horizon) and horizon > 0.0):
        raise _invalid("duration_s", horizon, "a finite real > 0 s")
    if not (math.isfinite(step) and 0.0 < step <= horizon / 4):
        raise _invalid("record_step_s", step, f"a real in (0, {horizon / 4:g}] s")
    n = int(round(horizon / step)) + 1
    t = np.linspace(0.0, horizon, n)
    path = paper.gate_path()
    traj = path.sample(np.minimum(t, path.duration))
    jt = paper.robot().joint_trajectory(traj)
    cols = [j - 1 for j in legs]
    qd = np.where(t[:, None] <= path.duration, jt.motor_velocity, 0.0)
    qdd = np.where(t[:, None] <= path.duration, jt.motor_acceleration, 0.0)
    return JointReference(
        t,
        np.ascontiguousarray(jt.motor_angle[:, cols].T),
        np.ascontiguousarray(qd[:, cols].T),
        np.ascontiguousarray(qdd[:, cols].T),
        legs,
    )


def user_reference(reference: Sequence[ArrayLike]) -> JointReference:
    """A user's reference as a :class:`JointReference`.

    Parameters
    ----------
    reference : sequence
        ``(t, q_ref[, q_dot_ref[, q_ddot_ref]])``: times (s) and joint values of shape
        (N,) or (N, k), time first (joint units; rates per s and s²).

    Returns
    -------
    JointReference
        One joint per column, labelled 1..k.

    Raises
    ------
    InvalidParameterError
        A tuple of another length, or arrays of mismatched shapes (named).
    """
    if not isinstance(reference, Sequence) or not 2 <= len(reference) <= 4:
        raise _invalid("reference", type(reference).__name__, "(t, q_ref[, q_dot_ref[, q_ddot_ref]])")
    t = real("reference t", reference[0], "strictly increasing times (s)").reshape(-1)
    rows: list[FloatArray | None] = []
    for i, name in enumerate(("q_ref", "q_dot_ref", "q_ddot_ref")):
        if i + 1 >= len(reference) or reference[i + 1] is None:
            rows.append(None)
            continue
        a = real(f"reference {name}", reference[i + 1], "an array of reals")
        a = a.reshape(-1, 1) if a.ndim == 1 else a
        if a.ndim != 2 or a.shape[0] != t.size:
            raise _invalid(f"reference {name}", f"shape {a.shape}", f"({t.size},) or ({t.size}, k), time first")
        rows.append(np.ascontiguousarray(a.T))
    q = rows[0]
    assert q is not None
    return JointReference(t, q, rows[1], rows[2], tuple(range(1, q.shape[0] + 1)))


@dataclass(frozen=True)
class Constraints:
    """Feasibility of a candidate; a violation is a penalty, never an exception.

    Parameters
    ----------
    min_phase_margin_deg : float or None
        Both loops' phase margins at rest (:func:`prp3.tune.margins`) at least this, deg.
    min_gain_margin : float or None
        Both loops' gain margins at rest at least this (absolute).
    max_abs_u : float or None
        |u| ≤ this throughout every run (plant input units), on the recording grid.
    kp_positive : bool
        K_P > 0 throughout every run (the fuzzy PI's gain may cross zero), on the
        recording grid.

    Notes
    -----
    Always: the loop at rest is stable and no run diverges.
    """

    min_phase_margin_deg: float | None = None
    min_gain_margin: float | None = None
    max_abs_u: float | None = None
    kp_positive: bool = True

    @classmethod
    def of(cls, value: Constraints | Mapping[str, Any] | None) -> Constraints:
        """From a :class:`Constraints`, a mapping of its fields, or None (the defaults)."""
        if value is None:
            return cls()
        if isinstance(value, Constraints):
            return value
        if not isinstance(value, Mapping):
            raise _invalid("constraints", type(value).__name__, "a prp3.tune.Constraints or a mapping of its fields")
        known = set(cls.__dataclass_fields__)
        for k in value:
            if k not in known:
                raise _invalid("constraints", repr(k), f"one of {', '.join(sorted(known))}")
        out = cls(**dict(value))
        for name in ("min_phase_margin_deg", "min_gain_margin", "max_abs_u"):
            v = getattr(out, name)
            if v is not None and not math.isfinite(number(f"constraints.{name}", v)):
                raise _invalid(f"constraints.{name}", v, "a finite real or None")
        return out

    @property
    def needs_margins(self) -> bool:
        return self.min_phase_margin_deg is not None or self.min_gain_margin is not None
