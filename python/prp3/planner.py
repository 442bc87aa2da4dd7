"""Trajectory planning (paper section 2.2).

:class:`Quintic` is the paper's normalised 3-4-5 profile scaled to a distance and a
duration; :class:`Septic` is the 4-5-6-7 profile (zero jerk at both ends) behind the same
interface. :class:`GatePath` is the gate-shaped pick-and-place path made of three such
motions (lift, traverse, lower) that may overlap at the corners.

Units: mm, s (velocities mm/s, accelerations mm/s², jerks mm/s³).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from . import _core, _interop
from ._arrays import FloatArray, integer, number, point, text, triple, values, vector

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["GatePath", "PointToPoint", "ProfileSample", "Quintic", "Septic", "Trajectory"]


@dataclass(frozen=True)
class ProfileSample:
    """A one-axis motion sampled at times ``t``.

    ``position`` (mm), ``velocity`` (mm/s), ``acceleration`` (mm/s²), ``jerk`` (mm/s³):
    arrays shaped like ``t`` (0-d for a scalar time).
    """

    t: FloatArray
    position: FloatArray
    velocity: FloatArray
    acceleration: FloatArray
    jerk: FloatArray

    def __repr__(self) -> str:
        peak = float(np.max(np.abs(self.velocity))) if np.size(self.velocity) else float("nan")
        return f"ProfileSample({_interop.span(self.t)}, peak |velocity| {peak:.6g} mm/s)"

    def to_dict(self) -> dict[str, FloatArray]:
        """The fields as a dict of arrays (equal lengths: ``pandas.DataFrame`` takes it)."""
        return {k: np.atleast_1d(getattr(self, k)) for k in ("t", "position", "velocity", "acceleration", "jerk")}

    def to_pandas(self) -> Any:
        """A ``pandas.DataFrame`` indexed by ``t`` (s): position (mm), velocity (mm/s),
        acceleration (mm/s²), jerk (mm/s³); units in ``attrs``. Needs pandas."""
        units = {"t": "s", "position": "mm", "velocity": "mm/s", "acceleration": "mm/s²", "jerk": "mm/s³"}
        return _interop.frame("ProfileSample", self.to_dict(), "t", {"units": units})


@dataclass(frozen=True)
class Trajectory:
    """A Cartesian trajectory of the moving platform.

    ``t`` (N,) in s; ``position`` (N, 3) in mm; ``velocity`` (N, 3) in mm/s;
    ``acceleration`` (N, 3) in mm/s². Columns are x, y, z.
    """

    t: FloatArray
    position: FloatArray
    velocity: FloatArray
    acceleration: FloatArray
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def __repr__(self) -> str:
        if not len(self):
            return "Trajectory(no samples)"
        return (
            f"Trajectory({_interop.span(self.t)}, from {_interop.point(self.position[0])} "
            f"to {_interop.point(self.position[-1])} mm)"
        )

    def to_dict(self) -> dict[str, FloatArray]:
        """One column per axis, equal lengths (``pandas.DataFrame`` takes it): ``t`` (s),
        ``x, y, z`` (mm), ``vx, vy, vz`` (mm/s), ``ax, ay, az`` (mm/s²). ``meta`` stays on
        the object."""
        return {
            "t": self.t,
            **_interop.split("", self.position, "xyz"),
            **_interop.split("v", self.velocity, "xyz"),
            **_interop.split("a", self.acceleration, "xyz"),
        }

    def to_pandas(self) -> Any:
        """:meth:`to_dict` as a ``pandas.DataFrame`` indexed by ``t``; ``meta`` and the
        units in ``attrs``. Needs pandas."""
        units = {"t": "s", "x": "mm", "vx": "mm/s", "ax": "mm/s²"}
        return _interop.frame("Trajectory", self.to_dict(), "t", {**self.meta, "units": units})

    def plot(self, kind: str = "axes", ax: Any = None) -> Figure:
        """Plot the trajectory: ``kind="axes"`` (x, y, z against t; paper Fig. 4) or
        ``"path"`` (the path in the x–z plane; paper Fig. 5). Needs matplotlib."""
        from .plot import planner as _plot

        if kind == "axes":
            return _plot.axes_figure(self, ax=ax)
        if kind == "path":
            return _plot.path_figure(self, ax=ax)
        raise ValueError(f"invalid kind = {kind!r}: allowed 'axes' or 'path'")


class PointToPoint:
    """A rest-to-rest motion of signed ``distance`` (mm) in ``duration`` (s).

    Subclasses fix the normalised profile. Times before 0 and after ``duration`` hold the
    end state. Build one from a duration, or with :meth:`from_peak_velocity`,
    :meth:`from_peak_acceleration` or :meth:`from_limits`.
    """

    profile: ClassVar[str]
    _core_motion: _core.Motion

    def __init__(self, distance: float, duration: float) -> None:
        self._core_motion = _core.Motion(self.profile, number("distance", distance), number("duration", duration))

    @classmethod
    def _wrap(cls, core: _core.Motion) -> Any:
        obj = cls.__new__(cls)
        obj._core_motion = core
        return obj

    @classmethod
    def from_peak_velocity(cls, distance: float, v_max: float) -> Any:
        """The shortest motion of ``distance`` mm with peak speed ``v_max`` mm/s
        (T = 1.875·|S|/v_max for the quintic)."""
        d, v = number("distance", distance), number("v_max", v_max)
        return cls._wrap(_core.Motion.from_peak_velocity(cls.profile, d, v))

    @classmethod
    def from_peak_acceleration(cls, distance: float, a_max: float) -> Any:
        """The shortest motion of ``distance`` mm with peak |acceleration| ``a_max`` mm/s²
        (T = √(10/√3·|S|/a_max) for the quintic, paper eq. 6)."""
        d, a = number("distance", distance), number("a_max", a_max)
        return cls._wrap(_core.Motion.from_peak_acceleration(cls.profile, d, a))

    @classmethod
    def from_limits(cls, distance: float, v_max: float, a_max: float) -> Any:
        """The shortest motion within both limits (mm/s, mm/s²): the longer duration wins."""
        return cls._wrap(
            _core.Motion.from_limits(
                cls.profile, number("distance", distance), number("v_max", v_max), number("a_max", a_max)
            )
        )

    @property
    def distance(self) -> float:
        """Signed distance, mm."""
        return self._core_motion.distance

    @property
    def duration(self) -> float:
        """Duration, s."""
        return self._core_motion.duration

    @property
    def peak_velocity(self) -> float:
        """Peak |velocity|, mm/s."""
        return self._core_motion.peak_velocity

    @property
    def peak_acceleration(self) -> float:
        """Peak |acceleration|, mm/s²."""
        return self._core_motion.peak_acceleration

    @property
    def peak_jerk(self) -> float:
        """Peak |jerk|, mm/s³."""
        return self._core_motion.peak_jerk

    def sample(self, t: ArrayLike) -> ProfileSample:
        """Position, velocity, acceleration and jerk at times ``t`` (s), from the closed form.

        Parameters
        ----------
        t : float or array_like, shape (N,)
            Finite times, s; at most ``prp3._core.MAX_SAMPLES`` of them.

        Returns
        -------
        ProfileSample
            Arrays shaped like ``t`` (0-d for a scalar).
        """
        ts, scalar = vector("t", t, finite_only=True)
        s, v, a, j = self._core_motion.sample(ts)
        if scalar:
            return ProfileSample(ts[0], s[0], v[0], a[0], j[0])
        return ProfileSample(ts, s, v, a, j)

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.distance, self.duration))

    def __eq__(self, other: object) -> bool:
        return (
            type(other) is type(self)
            and isinstance(other, PointToPoint)
            and (self.distance, self.duration) == (other.distance, other.duration)
        )

    def __hash__(self) -> int:
        return hash((type(self).__name__, self.distance, self.duration))

    def __repr__(self) -> str:
        return f"{type(self).__name__}(distance={self.distance!r}, duration={self.duration!r})"


class Quintic(PointToPoint):
    """The paper's 3-4-5 quintic: H = 10Γ³ − 15Γ⁴ + 6Γ⁵ with Γ = t/T, H = s/S.

    Peak velocity 1.875·S/T at Γ = ½; peak acceleration (10/√3)·S/T² at Γ = ½ ∓ √3/6;
    peak jerk 60·S/T³ at the ends.

    Parameters
    ----------
    distance : float
        Signed displacement S, mm (0 is a dwell; negative moves backwards).
    duration : float
        Duration T, s (> 0).
    """

    profile = "quintic"


class Septic(PointToPoint):
    """The 4-5-6-7 profile H = 35Γ⁴ − 84Γ⁵ + 70Γ⁶ − 20Γ⁷: zero jerk at both ends.

    Peak velocity 2.1875·S/T, peak acceleration (84/(5√5))·S/T², peak jerk 52.5·S/T³.
    Same parameters as :class:`Quintic`.
    """

    profile = "septic"


_PROFILES = {"quintic": Quintic, "septic": Septic}


class GatePath:
    """The gate-shaped pick-and-place path P1→P2→P3→P4 (paper Fig. 2).

    Lift ``lift`` mm straight up from ``start``, traverse to ``lower`` mm above ``end``,
    lower onto ``end``. Each segment is a rest-to-rest motion of its own duration; segment
    k+1 starts ``overlaps[k]`` s before segment k ends, so the corners are blended while
    position, velocity and acceleration stay continuous.

    Parameters
    ----------
    start, end : array_like, shape (3,)
        P1 and P4, mm.
    lift, lower : float
        S1 and S3, mm (≥ 0).
    durations : array_like, shape (3,)
        T1, T2, T3 of lift, traverse and lower, s (> 0).
    overlaps : array_like, shape (2,)
        Overlap of lift/traverse and traverse/lower, s; each in [0, shorter segment).
    profile : {"quintic", "septic"}
        The normalised motion law of every segment.
    """

    _core_path: _core.GatePath

    def __init__(
        self,
        start: ArrayLike,
        end: ArrayLike,
        lift: float = 25.0,
        lower: float = 25.0,
        durations: ArrayLike = (0.1, 0.2, 0.1),
        overlaps: ArrayLike = (0.0, 0.0),
        profile: str = "quintic",
    ) -> None:
        d = triple("durations", durations)
        o0, o1 = values("overlaps", overlaps, 2, "two overlaps in s")
        self._core_path = _core.GatePath(
            text("profile", profile, tuple(_PROFILES)),
            point("start", start),
            point("end", end),
            number("lift", lift),
            number("lower", lower),
            d,
            (o0, o1),
        )

    @classmethod
    def _wrap(cls, core: _core.GatePath) -> GatePath:
        obj = cls.__new__(cls)
        obj._core_path = core
        return obj

    @classmethod
    def from_limits(
        cls,
        start: ArrayLike,
        end: ArrayLike,
        v_max: ArrayLike,
        a_max: ArrayLike,
        lift: float = 25.0,
        lower: float = 25.0,
        blend: float = 0.5,
        profile: str = "quintic",
    ) -> GatePath:
        """The fastest gate path within per-axis limits.

        ``v_max`` (mm/s) and ``a_max`` (mm/s²) are scalars or per-axis (x, y, z) triples.
        Each segment gets the shortest duration its axes allow; corners overlap by
        ``blend`` (fraction in [0, 1) of the shorter segment), shrunk where overlapping
        segments would add beyond a limit on a shared axis, so the limits hold for the
        whole path.
        """
        return cls._wrap(
            _core.GatePath.from_limits(
                text("profile", profile, tuple(_PROFILES)),
                point("start", start),
                point("end", end),
                number("lift", lift),
                number("lower", lower),
                triple("v_max", v_max),
                triple("a_max", a_max),
                number("blend", blend),
            )
        )

    @property
    def profile(self) -> str:
        """The motion law of the segments."""
        return self._core_path.profile

    @property
    def start(self) -> FloatArray:
        """P1, mm."""
        return np.array(self._core_path.start)

    @property
    def end(self) -> FloatArray:
        """P4, mm."""
        return np.array(self._core_path.end)

    @property
    def lift(self) -> float:
        """S1, mm."""
        return self._core_path.lift

    @property
    def lower(self) -> float:
        """S3, mm."""
        return self._core_path.lower

    @property
    def durations(self) -> FloatArray:
        """T1, T2, T3, s."""
        return np.array(self._core_path.durations)

    @property
    def overlaps(self) -> FloatArray:
        """Overlaps at the two corners, s."""
        return np.array(self._core_path.overlaps)

    @property
    def start_times(self) -> FloatArray:
        """Start time of each segment, s."""
        return np.array(self._core_path.start_times)

    @property
    def duration(self) -> float:
        """Total duration, s."""
        return self._core_path.duration

    @property
    def segments(self) -> list[PointToPoint]:
        """The three segments as one-axis motions along their own lines."""
        cls = _PROFILES[self.profile]
        lengths = [
            self.lift,
            float(np.linalg.norm((self.end + [0, 0, self.lower]) - (self.start + [0, 0, self.lift]))),
            self.lower,
        ]
        return [cls(s, d) for s, d in zip(lengths, self.durations)]

    def peaks(self, n: int = 20001) -> tuple[FloatArray, FloatArray]:
        """Per-axis peak |velocity| (mm/s) and |acceleration| (mm/s²) over ``n`` samples.

        Parameters
        ----------
        n : int
            Evenly spaced samples over the path, in [2, ``prp3._core.MAX_SAMPLES``].

        Returns
        -------
        tuple of ndarray, shape (3,)
            Peak |velocity| and peak |acceleration| per axis (x, y, z).
        """
        v, a = self._core_path.sampled_peaks(integer("n", n, 2, _core.MAX_SAMPLES))
        return np.array(v), np.array(a)

    def sample(self, t: ArrayLike | None = None, n: int = 1001) -> Trajectory:
        """Sample the path at times ``t`` (s); by default ``n`` evenly spaced times over
        [0, duration], n in [1, ``prp3._core.MAX_SAMPLES``]. Times outside [0, duration]
        hold the end state."""
        if t is None:
            t = np.linspace(0.0, self.duration, integer("n", n, 1, _core.MAX_SAMPLES))
        ts, _ = vector("t", t, finite_only=True)
        p, v, a = self._core_path.sample(ts)
        return Trajectory(ts, p, v, a, meta={"source": repr(self)})

    def __reduce__(self) -> tuple[Any, ...]:
        return (
            _rebuild_gate,
            (
                tuple(self.start),
                tuple(self.end),
                self.lift,
                self.lower,
                tuple(self.durations),
                tuple(self.overlaps),
                self.profile,
            ),
        )

    def __eq__(self, other: object) -> bool:
        return isinstance(other, GatePath) and self.__reduce__()[1] == other.__reduce__()[1]

    def __hash__(self) -> int:
        return hash(self.__reduce__()[1])

    def __repr__(self) -> str:
        # Plain floats: numpy 2 would print np.float64(305.0).
        def t(v: Any) -> tuple[float, ...]:
            return tuple(float(x) for x in v)

        return (
            f"GatePath(start={t(self.start)}, end={t(self.end)}, lift={float(self.lift)!r}, "
            f"lower={float(self.lower)!r}, durations={t(self.durations)}, "
            f"overlaps={t(self.overlaps)}, profile={self.profile!r})"
        )


def _rebuild_gate(*args: Any) -> GatePath:
    start, end, lift, lower, durations, overlaps, profile = args
    return GatePath(start, end, lift, lower, durations, overlaps, profile)
