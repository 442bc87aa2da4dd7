"""Kinematics of 3-PRP parallel robots (paper section 2.1), behind one interface.

:class:`SpatialPRP3` is the paper's robot read as a spatial translational 3-PRP
(``prp3.paper.robot()``): three vertical rails at the vertices of an equilateral
triangle, a carriage on each joined to the platform by a link of constant length. Pose =
platform centre (x, y, z) in mm; q = carriage heights in mm.

:class:`PlanarPRP3` is the textbook planar 3-PRP (``prp3.paper.planar_robot()``):
sliders on three base rails, a revolute joint on each, a slot in the platform. Pose =
(x mm, y mm, φ **degrees**); q = slider positions in mm. Jacobian columns of φ are in
mm/deg, rates of φ in deg/s and deg/s².

Both share :class:`Robot`'s methods. Conventions:

- The Jacobian is J = ∂q/∂pose, shape (N, 3, 3), rows = legs 1, 2, 3, so q̇ = J·ẋ.
- Singularity measures are in [0, 1] (the parallel one signed, > 0 in the working
  assembly mode), 0 at the singularity: ``serial`` (for the paper robot: a link
  horizontal) and ``parallel`` (the three links parallel to one plane).
- Joint → motor: ``transmission_deg_per_mm`` (default 1: 1 mm ↔ 1°, paper section 4) is
  applied in one place, :attr:`JointTrajectory.motor_angle` and friends, and every
  result carries it.
- An unreachable pose raises :class:`prp3.UnreachablePoseError` naming the leg, the
  sample index (and time) and the excess; bad numbers raise
  :class:`prp3.InvalidParameterError`. Nothing returns NaN silently.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from . import _core, _interop
from ._arrays import FloatArray, _invalid, _what, finite, integer, number, real, rows, text, values, vector

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .planner import Trajectory

__all__ = [
    "ForwardSolutions",
    "JointTrajectory",
    "PlanarPRP3",
    "Robot",
    "SingularityMeasures",
    "SpatialPRP3",
    "WorkspaceSlice",
]

_NO_STROKE = ((-math.inf, math.inf), (-math.inf, math.inf), (-math.inf, math.inf))


_Pairs = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]


def _stroke(value: ArrayLike | None) -> _Pairs:
    if value is None:
        return _NO_STROKE
    a = real("stroke", value, "(min, max) mm or three of them")
    if a.shape == (2,):
        a = np.tile(a, (3, 1))
    if a.shape != (3, 2):
        raise _invalid("stroke", f"an array of shape {a.shape}", "(min, max) mm or three of them")
    return _pairs(a)


def _pairs(a: np.ndarray) -> _Pairs:
    return (
        (float(a[0, 0]), float(a[0, 1])),
        (float(a[1, 0]), float(a[1, 1])),
        (float(a[2, 0]), float(a[2, 1])),
    )


def _triple(name: str, value: ArrayLike) -> tuple[float, float, float]:
    a, b, c = values(name, value, 3, "three values")
    return a, b, c


def _points(name: str, value: ArrayLike) -> _Pairs:
    a = real(name, value, "three (x, y) points in mm")
    if a.shape != (3, 2):
        raise _invalid(name, f"an array of shape {a.shape}", "three (x, y) points in mm")
    return _pairs(a)


@dataclass(frozen=True)
class JointTrajectory:
    """Joint references of all three legs along a trajectory.

    ``t`` (N,) s; ``q`` (N, 3) mm; ``q_dot`` (N, 3) mm/s; ``q_ddot`` (N, 3) mm/s².
    Columns are legs 1, 2, 3. ``transmission_deg_per_mm`` is the joint → motor factor
    used by :attr:`motor_angle`, :attr:`motor_velocity` and :attr:`motor_acceleration`
    (deg, deg/s, deg/s²).
    """

    t: FloatArray
    q: FloatArray
    q_dot: FloatArray
    q_ddot: FloatArray
    transmission_deg_per_mm: float = 1.0
    robot: str = ""

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def motor_angle(self) -> FloatArray:
        """Motor angles, deg: ``transmission_deg_per_mm · q``."""
        return self.transmission_deg_per_mm * self.q

    @property
    def motor_velocity(self) -> FloatArray:
        """Motor speeds, deg/s."""
        return self.transmission_deg_per_mm * self.q_dot

    @property
    def motor_acceleration(self) -> FloatArray:
        """Motor accelerations, deg/s²."""
        return self.transmission_deg_per_mm * self.q_ddot

    def __repr__(self) -> str:
        strokes = ", ".join(f"{float(x):.4g}" for x in np.ptp(self.q, axis=0)) if len(self) else "—"
        return (
            f"JointTrajectory({_interop.span(self.t)}, strokes ({strokes}) mm, "
            f"transmission {self.transmission_deg_per_mm:g} deg/mm)"
        )

    def to_dict(self) -> dict[str, FloatArray]:
        """One column per leg, equal lengths (``pandas.DataFrame`` takes it): ``t`` (s),
        ``q1..q3`` (mm), ``q1_dot..`` (mm/s), ``q1_ddot..`` (mm/s²), ``motor1_angle..``
        (deg), ``motor1_velocity..`` (deg/s), ``motor1_acceleration..`` (deg/s²)."""
        legs = "123"
        return {
            "t": self.t,
            **_interop.split("q{}", self.q, legs),
            **_interop.split("q{}_dot", self.q_dot, legs),
            **_interop.split("q{}_ddot", self.q_ddot, legs),
            **_interop.split("motor{}_angle", self.motor_angle, legs),
            **_interop.split("motor{}_velocity", self.motor_velocity, legs),
            **_interop.split("motor{}_acceleration", self.motor_acceleration, legs),
        }

    def to_pandas(self) -> Any:
        """:meth:`to_dict` as a ``pandas.DataFrame`` indexed by ``t``; the transmission,
        the robot and the units in ``attrs``. Needs pandas."""
        attrs = {
            "transmission_deg_per_mm": self.transmission_deg_per_mm,
            "robot": self.robot,
            "units": {"q": "mm", "q_dot": "mm/s", "q_ddot": "mm/s²", "motor_angle": "deg"},
        }
        return _interop.frame("JointTrajectory", self.to_dict(), "t", attrs)

    def plot(self, axes: Any = None, motor: bool = False) -> Figure:
        """The paper's Fig. 6: joint displacement (and rates) against time. Needs
        matplotlib; ``motor=True`` plots motor angles (deg) instead of mm."""
        from .plot import kinematics as _plot

        return _plot.joint_figure(self, axes=axes, motor=motor)


@dataclass(frozen=True)
class SingularityMeasures:
    """``serial`` and ``parallel`` (N,) measures: 0 at a singularity, |·| ≤ 1; the parallel
    one is positive in the working assembly mode."""

    serial: FloatArray
    parallel: FloatArray

    def serial_singular(self, tol: float = 1e-6) -> Any:
        """True where the serial measure is below ``tol`` (J_q singular)."""
        return np.asarray(self.serial) < number("tol", tol)

    def parallel_singular(self, tol: float = 1e-6) -> Any:
        """True where |parallel measure| is below ``tol`` (J_x singular)."""
        return np.abs(self.parallel) < number("tol", tol)

    def __repr__(self) -> str:
        n = int(np.size(self.serial))
        low = float(np.min(np.abs(self.parallel))) if n else float("nan")
        return f"SingularityMeasures({n} poses, min |parallel| {low:.4g})"

    def to_dict(self) -> dict[str, FloatArray]:
        """The measures by name (equal lengths: ``pandas.DataFrame`` takes it)."""
        return {"serial": np.atleast_1d(self.serial), "parallel": np.atleast_1d(self.parallel)}

    def to_pandas(self) -> Any:
        """:meth:`to_dict` as a ``pandas.DataFrame``, one row per pose. Needs pandas."""
        return _interop.frame("SingularityMeasures", self.to_dict())


@dataclass(frozen=True)
class ForwardSolutions:
    """Both forward-kinematics solutions, (N, 3) each: ``assembled`` (the working mode, what
    :meth:`Robot.forward` returns) and ``other`` (equal at a parallel singularity)."""

    assembled: FloatArray
    other: FloatArray

    def __repr__(self) -> str:
        n = int(np.atleast_2d(self.assembled).shape[0])
        return f"ForwardSolutions({n} poses; assembled and other, mm)"

    def to_dict(self) -> dict[str, FloatArray]:
        """One column per solution and axis (equal lengths: ``pandas.DataFrame`` takes it):
        ``assembled_x, assembled_y, assembled_z, other_x, other_y, other_z`` (mm)."""
        return {
            **_interop.split("assembled_{}", np.atleast_2d(self.assembled), "xyz"),
            **_interop.split("other_{}", np.atleast_2d(self.other), "xyz"),
        }

    def to_pandas(self) -> Any:
        """:meth:`to_dict` as a ``pandas.DataFrame``, one row per pose. Needs pandas."""
        return _interop.frame("ForwardSolutions", self.to_dict(), attrs={"units": "mm"})


@dataclass(frozen=True)
class WorkspaceSlice:
    """A plane through the workspace sampled on a grid.

    ``u`` (nu,), ``v`` (nv,) are the grid coordinates along the plane's axes
    ``axes`` (pose labels with units); ``reachable`` (nv, nu) bool; ``condition``,
    ``serial``, ``parallel`` (nv, nu) with NaN where the legs cannot reach.
    ``fixed`` is the pose coordinate held constant (label, value).
    """

    u: FloatArray
    v: FloatArray
    reachable: Any
    condition: FloatArray
    serial: FloatArray
    parallel: FloatArray
    axes: tuple[str, str]
    fixed: tuple[str, float]
    robot: str = ""

    def __repr__(self) -> str:
        share = float(np.mean(self.reachable)) if np.size(self.reachable) else 0.0
        return (
            f"WorkspaceSlice({self.v.size} × {self.u.size} grid of {self.axes[0]} × {self.axes[1]} "
            f"at {self.fixed[0]} = {self.fixed[1]:g}, {share:.0%} reachable)"
        )

    def to_dict(self) -> dict[str, Any]:
        """The grid in long form, one entry per point (equal lengths: ``pandas.DataFrame``
        takes it): ``u``, ``v`` (the plane's coordinates, units in :attr:`axes`),
        ``reachable``, ``condition``, ``serial``, ``parallel``."""
        uu, vv = np.meshgrid(self.u, self.v)
        return {
            "u": uu.reshape(-1),
            "v": vv.reshape(-1),
            **{k: np.asarray(getattr(self, k)).reshape(-1) for k in ("reachable", "condition", "serial", "parallel")},
        }

    def to_pandas(self) -> Any:
        """:meth:`to_dict` as a ``pandas.DataFrame``; ``axes``, ``fixed`` and ``robot`` in
        ``attrs``. Needs pandas."""
        attrs = {"axes": self.axes, "fixed": self.fixed, "robot": self.robot}
        return _interop.frame("WorkspaceSlice", self.to_dict(), attrs=attrs)

    def plot(self, ax: Any = None, max_condition: float = 20.0) -> Figure:
        """Reachable region coloured by condition number. Needs matplotlib."""
        from .plot import kinematics as _plot

        return _plot.workspace_figure(self, ax=ax, max_condition=max_condition)


class Robot:
    """The interface both robots share (see the module docs for units and conventions).

    Every method takes a single pose/joint vector (shape (3,)) or N of them ((N, 3)) and
    answers in the same shape.
    """

    _core_robot: _core.Robot

    @classmethod
    def _wrap(cls, core: _core.Robot) -> Any:
        obj = cls.__new__(cls)
        obj._core_robot = core
        return obj

    @property
    def params(self) -> dict[str, Any]:
        """The constructor's arguments (lengths mm, angles deg)."""
        return dict(self._core_robot.params)

    @property
    def transmission_deg_per_mm(self) -> float:
        """Joint → motor factor: motor degrees per mm of joint travel."""
        return self._core_robot.transmission_deg_per_mm

    @property
    def pose_labels(self) -> tuple[str, str, str]:
        """Names and units of the pose coordinates."""
        a, b, c = self._core_robot.pose_labels
        return a, b, c

    def inverse(self, position: ArrayLike) -> FloatArray:
        """Inverse kinematics in closed form.

        Parameters
        ----------
        position : array_like, shape (3,) or (N, 3)
            Poses: (x, y, z) mm for the spatial robot, (x mm, y mm, φ deg) for the planar.

        Returns
        -------
        ndarray, shape like ``position``
            Joint values q, mm (columns: legs 1, 2, 3).

        Raises
        ------
        UnreachablePoseError
            A pose out of reach, beyond a stroke or a singularity limit: ``leg``, ``index``
            (row), ``excess`` (mm, or measure units for a singularity limit).
        InvalidParameterError
            A NaN or infinite coordinate (``parameter`` = ``"pose[row][column]"``).
        """
        p, single = rows("position", position, 3)
        q = self._core_robot.inverse(p)
        return q[0] if single else q

    def forward(self, q: ArrayLike) -> FloatArray:
        """Forward kinematics: the pose in the working assembly mode.

        Parameters
        ----------
        q : array_like, shape (3,) or (N, 3)
            Joint values, mm.

        Returns
        -------
        ndarray, shape like ``q``
            Poses (pose units, see :attr:`pose_labels`).
        """
        return self.forward_solutions(q).assembled

    def forward_solutions(self, q: ArrayLike) -> ForwardSolutions:
        """Forward kinematics in closed form, both assembly modes.

        Parameters
        ----------
        q : array_like, shape (3,) or (N, 3)
            Joint values, mm.

        Returns
        -------
        ForwardSolutions
            ``assembled`` (the working mode) and ``other``, shaped like ``q``.

        Raises
        ------
        InvalidParameterError
            When the legs cannot assemble at ``q`` (``parameter`` = ``"q[row]"``).
        """
        a, single = rows("q", q, 3)
        s, o = self._core_robot.forward_solutions(a)
        return ForwardSolutions(s[0], o[0]) if single else ForwardSolutions(s, o)

    def jacobian(self, position: ArrayLike) -> FloatArray:
        """The Jacobian J = ∂q/∂pose, so that q̇ = J·ẋ.

        Parameters
        ----------
        position : array_like, shape (3,) or (N, 3)
            Poses (pose units).

        Returns
        -------
        ndarray, shape (3, 3) or (N, 3, 3)
            Rows: legs; columns: pose coordinates (mm/mm; mm/deg for φ).
        """
        p, single = rows("position", position, 3)
        j = self._core_robot.jacobian(p).reshape(-1, 3, 3)
        return j[0] if single else j

    def constraint_jacobians(self, position: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """The two Jacobians of the constraint form J_x·ẋ = J_q·q̇ (J = J_q⁻¹·J_x).

        Parameters
        ----------
        position : array_like, shape (3,) or (N, 3)
            Poses (pose units).

        Returns
        -------
        jx : ndarray, shape (3, 3) or (N, 3, 3)
            J_x; singular at a parallel singularity. Spatial robot: rows
            ((a_i − p)_x, (a_i − p)_y, q_i − z) in mm; planar: rows
            (m_i, (S_i − P) × m_i) with the φ column in mm/deg.
        jq : ndarray, shape (3,) or (N, 3)
            The diagonal of J_q; zero at a serial singularity (spatial: q_i − z, mm;
            planar: d_i·m_i).
        """
        p, single = rows("position", position, 3)
        jx, jq = self._core_robot.constraint_jacobians(p)
        jx = jx.reshape(-1, 3, 3)
        return (jx[0], jq[0]) if single else (jx, jq)

    def condition(self, position: ArrayLike) -> FloatArray:
        """2-norm condition number of the Jacobian (σ_max/σ_min, inf when singular).

        For the planar robot φ is taken as rad × ``length_scale`` so the number is
        dimensionless.

        Parameters
        ----------
        position : array_like, shape (3,) or (N, 3)
            Poses (pose units).

        Returns
        -------
        float or ndarray, shape (N,)
        """
        p, single = rows("position", position, 3)
        c = self._core_robot.condition(p)
        return c[0] if single else c

    def singularity(self, position: ArrayLike) -> SingularityMeasures:
        """The serial and parallel singularity measures.

        Parameters
        ----------
        position : array_like, shape (3,) or (N, 3)
            Poses (pose units).

        Returns
        -------
        SingularityMeasures
            ``serial`` in [0, 1] (spatial: smallest link elevation sine; planar: smallest
            |sin| of a rail-slot angle) and ``parallel`` in [−1, 1] (Hadamard ratio of
            J_x, > 0 in the working mode); 0 at the singularity.
        """
        p, single = rows("position", position, 3)
        s, par = self._core_robot.singularity(p)
        return SingularityMeasures(s[0], par[0]) if single else SingularityMeasures(s, par)

    def joint_rates(
        self,
        position: ArrayLike,
        velocity: ArrayLike,
        acceleration: ArrayLike,
        t: ArrayLike | None = None,
    ) -> JointTrajectory:
        """q, q̇, q̈ from poses and their time derivatives, in closed form.

        Parameters
        ----------
        position : array_like, shape (N, 3)
            Poses (mm; φ in deg).
        velocity : array_like, shape (N, 3)
            Their rates (mm/s; φ̇ in deg/s).
        acceleration : array_like, shape (N, 3)
            Their second derivatives (mm/s²; φ̈ in deg/s²).
        t : array_like, shape (N,), optional
            Sample times, s: kept in the result and named in errors (NaN when omitted).

        Returns
        -------
        JointTrajectory
            ``q`` mm, ``q_dot`` mm/s, ``q_ddot`` mm/s², each (N, 3).

        Raises
        ------
        UnreachablePoseError
            Naming ``leg``, ``index``, ``time`` and ``excess`` of the first bad sample.
        """
        p, _ = rows("position", position, 3)
        v, _ = rows("velocity", velocity, 3)
        a, _ = rows("acceleration", acceleration, 3)
        ts = None if t is None else vector("t", t)[0]
        q, qd, qdd = self._core_robot.joint_rates(ts, p, v, a)
        if ts is None:
            ts = np.full(q.shape[0], np.nan)
        return JointTrajectory(ts, q, qd, qdd, self.transmission_deg_per_mm, repr(self))

    def joint_trajectory(self, trajectory: Trajectory) -> JointTrajectory:
        """The joint trajectories of all legs along a Cartesian trajectory.

        Parameters
        ----------
        trajectory : prp3.Trajectory
            For instance ``GatePath.sample(...)``: ``t`` s, ``position`` mm, ``velocity``
            mm/s, ``acceleration`` mm/s² (for the planar robot the columns are read as
            x, y, φ with φ in deg).

        Returns
        -------
        JointTrajectory
            q, q̇, q̈ at the trajectory's times (closed form, no finite differences).
        """
        parts = ("t", "position", "velocity", "acceleration")
        if not all(hasattr(trajectory, k) for k in parts):
            raise _invalid("trajectory", _what(trajectory), "a prp3.Trajectory (t, position, velocity, acceleration)")
        return self.joint_rates(trajectory.position, trajectory.velocity, trajectory.acceleration, t=trajectory.t)

    def workspace_slice(
        self,
        plane: str = "xz",
        at: float = 0.0,
        u_range: tuple[float, float] = (-500.0, 500.0),
        v_range: tuple[float, float] = (-700.0, 100.0),
        n: int = 201,
    ) -> WorkspaceSlice:
        """Sample a plane of the workspace: reachability, condition number, measures.

        Parameters
        ----------
        plane : str
            Two pose letters, e.g. ``"xz"`` or ``"xy"`` (``"p"`` is φ of the planar robot).
        at : float
            The third pose coordinate, held fixed (mm, or deg for φ).
        u_range, v_range : tuple of float
            Grid extent along the plane's first and second axis (pose units).
        n : int
            Grid points per axis, in [2, 2001].

        Returns
        -------
        WorkspaceSlice
            Arrays (n, n), rows along ``v``; NaN measures where out of reach.
        """
        letters = self._letters
        plane = text("plane", plane)
        if len(plane) != 2 or plane[0] == plane[1] or any(c not in letters for c in plane):
            raise _invalid("plane", repr(plane), f"two different letters of {letters!r}")
        n = integer("n", n, 2, 2001)
        iu, iv = letters.index(plane[0]), letters.index(plane[1])
        fixed = 3 - iu - iv
        extent = "(first, last) in pose units"
        u0, u1 = finite("u_range", np.array(values("u_range", u_range, 2, extent)))
        v0, v1 = finite("v_range", np.array(values("v_range", v_range, 2, extent)))
        u, v = np.linspace(u0, u1, n), np.linspace(v0, v1, n)
        at = float(finite("at", np.array(number("at", at))))
        uu, vv = np.meshgrid(u, v)
        pose = np.empty((uu.size, 3))
        pose[:, iu], pose[:, iv], pose[:, fixed] = uu.ravel(), vv.ravel(), at
        out = self._core_robot.survey(np.ascontiguousarray(pose)).reshape(n, n, 4)
        labels = self.pose_labels
        return WorkspaceSlice(
            u,
            v,
            out[..., 0] > 0.5,
            out[..., 1],
            out[..., 2],
            out[..., 3],
            (labels[iu], labels[iv]),
            (labels[fixed], at),
            repr(self),
        )

    _letters = "xyz"

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (type(self), self.params))

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and isinstance(other, Robot) and self.params == other.params

    def __hash__(self) -> int:
        return hash((type(self).__name__, repr(sorted(self.params.items()))))

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"


def _rebuild(cls: type[Robot], params: dict[str, Any]) -> Robot:
    return cls(**params)


class SpatialPRP3(Robot):
    """The spatial translational 3-PRP (the paper's robot with the defaults).

    Parameters
    ----------
    rail_radius : float
        Circumradius R of the triangle of vertical rails, mm (paper: side BC = 275 mm,
        R = 275/√3 = 158.77 mm). See :meth:`from_side`.
    link_length : float
        Link length L, mm (paper: 500).
    platform_radius : float
        Platform joint circumradius r, mm, in [0, R) (paper: 38).
    leg_angles_deg : array_like, shape (3,)
        Rail angle of legs 1, 2, 3 about +z from +x, deg (paper reading: 120, 240, 0).
    branch : {"carriages_above", "carriages_below"}
        Side of the platform the carriages stand on (paper: above).
    stroke : array_like, shape (2,) or (3, 2), optional
        Joint limits [min, max] per leg, mm (default: none).
    min_serial, min_parallel : float
        Smallest allowed singularity measures in [0, 1) (default 0: no limit).
    transmission_deg_per_mm : float
        Motor degrees per mm of carriage travel (paper: 1).
    """

    def __init__(
        self,
        rail_radius: float = 275.0 / math.sqrt(3.0),
        link_length: float = 500.0,
        platform_radius: float = 38.0,
        leg_angles_deg: ArrayLike = (120.0, 240.0, 0.0),
        branch: str = "carriages_above",
        stroke: ArrayLike | None = None,
        min_serial: float = 0.0,
        min_parallel: float = 0.0,
        transmission_deg_per_mm: float = 1.0,
    ) -> None:
        self._core_robot = _core.Robot.spatial(
            number("rail_radius", rail_radius),
            number("link_length", link_length),
            number("platform_radius", platform_radius),
            _triple("leg_angles_deg", leg_angles_deg),
            text("branch", branch, ("carriages_above", "carriages_below")),
            _stroke(stroke),
            number("min_serial", min_serial),
            number("min_parallel", min_parallel),
            number("transmission_deg_per_mm", transmission_deg_per_mm),
        )

    @classmethod
    def from_side(cls, side: float, **kwargs: Any) -> SpatialPRP3:
        """A robot whose rail triangle has side ``side`` mm (R = side/√3)."""
        return cls(rail_radius=number("side", side) / math.sqrt(3.0), **kwargs)


class PlanarPRP3(Robot):
    """The planar 3-PRP: pose (x mm, y mm, φ deg).

    Parameters
    ----------
    rail_points : array_like, shape (3, 2)
        Point of each rail where q_i = 0, mm.
    rail_angles_deg : array_like, shape (3,)
        Rail directions, deg from +x.
    slot_points : array_like, shape (3, 2)
        A point of each platform slot, platform frame, mm.
    slot_angles_deg : array_like, shape (3,)
        Slot directions in the platform frame, deg.
    length_scale : float
        ℓ, mm (> 0): φ is measured as rad × ℓ in the condition number and the parallel
        measure, so both are dimensionless.
    mode : {"positive", "negative"}
        Working assembly mode: the sign of det J_x.
    stroke, min_serial, min_parallel, transmission_deg_per_mm
        As for :class:`SpatialPRP3`.
    """

    _letters = "xyp"

    def __init__(
        self,
        rail_points: ArrayLike,
        rail_angles_deg: ArrayLike,
        slot_points: ArrayLike,
        slot_angles_deg: ArrayLike,
        length_scale: float,
        mode: str = "positive",
        stroke: ArrayLike | None = None,
        min_serial: float = 0.0,
        min_parallel: float = 0.0,
        transmission_deg_per_mm: float = 1.0,
    ) -> None:
        self._core_robot = _core.Robot.planar(
            _points("rail_points", rail_points),
            _triple("rail_angles_deg", rail_angles_deg),
            _points("slot_points", slot_points),
            _triple("slot_angles_deg", slot_angles_deg),
            number("length_scale", length_scale),
            text("mode", mode, ("positive", "negative")),
            _stroke(stroke),
            number("min_serial", min_serial),
            number("min_parallel", min_parallel),
            number("transmission_deg_per_mm", transmission_deg_per_mm),
        )
