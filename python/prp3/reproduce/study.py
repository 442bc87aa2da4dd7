"""The reproduction study: plan the preset's path, compute the joint references, simulate
every joint under PI and fuzzy PI, and redo the same for each reading of the paper's
ambiguous passages.

Everything here goes through prp3's public Python API, so a user can redo any number
with a few lines (the report prints them).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from .. import paper
from .._arrays import FloatArray, integer, text
from ..errors import DivergenceError, Prp3Error
from ..kinematics import JointTrajectory, SpatialPRP3
from ..planner import GatePath, Trajectory
from ..servo import Cascade, Controller, ServoResponse
from .preset import Preset, PresetError

Progress = Callable[[str], None]


def _quiet(_: str) -> None:
    pass


def _spelling(controller: Any) -> Any:
    """``"fuzzy_pi"``, the old spelling, as ``"fuzzy-pi"`` for one release, with a warning."""
    if controller == "fuzzy_pi":
        warnings.warn("'fuzzy_pi' is deprecated: use 'fuzzy-pi'", DeprecationWarning, stacklevel=3)
        return "fuzzy-pi"
    return controller


def build_path(preset: Preset) -> GatePath:
    try:
        return GatePath(**preset.path)
    except TypeError as exc:
        raise PresetError(f"[path]: {exc}") from exc


def build_robot(preset: Preset) -> SpatialPRP3:
    if not preset.robot:
        return paper.robot()
    try:
        return SpatialPRP3(**preset.robot)
    except TypeError as exc:
        raise PresetError(f"[robot]: {exc}") from exc


def cascade_options(preset: Preset, controller: str) -> dict[str, Any]:
    """The cascade keywords of ``controller`` ("pi" or "fuzzy-pi") in ``preset``."""
    opts = dict(preset.servo)
    if controller == "fuzzy-pi":
        opts.update(preset.fuzzy)
    return opts


def build_cascade(preset: Preset, controller: str) -> Cascade:
    try:
        return paper.cascade(cast(Controller, controller), **cascade_options(preset, controller))
    except TypeError as exc:
        section = "fuzzy" if controller == "fuzzy-pi" else "servo"
        raise PresetError(f"[{section}]: {exc}") from exc


@dataclass(frozen=True)
class Reference:
    """The preset's references: Cartesian trajectory and joint trajectory on one grid."""

    path: GatePath
    robot: SpatialPRP3
    trajectory: Trajectory
    joints: JointTrajectory

    def leg(self, leg: int) -> FloatArray:
        """Joint ``leg``'s reference in motor degrees (transmission applied)."""
        return np.ascontiguousarray(self.joints.motor_angle[:, leg - 1])


def reference(preset: Preset) -> Reference:
    """Plan and invert the preset's motion on its simulation grid (``record_step_s``),
    holding the end pose for ``hold_s`` after the motion (0 in the paper: it simulates
    exactly the 0.3 s motion)."""
    path = build_path(preset)
    robot = build_robot(preset)
    step = float(preset.simulation.get("record_step_s", 1e-4))
    if not (math.isfinite(step) and 1e-6 <= step <= 1e-2):
        raise PresetError(f"simulation.record_step_s = {step}: allowed in [1e-6, 1e-2] s")
    hold = float(preset.simulation.get("hold_s", 0.0))
    if not (math.isfinite(hold) and 0.0 <= hold <= 10.0):
        raise PresetError(f"simulation.hold_s = {hold}: allowed in [0, 10] s")
    horizon = path.duration + hold
    n = int(round(horizon / step)) + 1
    t = np.linspace(0.0, horizon, n)
    traj = path.sample(t)
    return Reference(path, robot, traj, robot.joint_trajectory(traj))


@dataclass(frozen=True)
class Run:
    """One simulated joint under one controller, or why it failed."""

    leg: int
    controller: str
    metrics: dict[str, float]
    response: ServoResponse | None = None
    failure: str | None = None
    failure_time_s: float | None = None

    @property
    def ok(self) -> bool:
        return self.failure is None

    def __repr__(self) -> str:
        mean = self.metrics.get("mean_error_deg", math.nan)
        what = f"failed: {self.failure}" if not self.ok else f"mean error {mean:.4g} deg"
        return f"Run(joint {self.leg}, {self.controller}, {what})"


def simulate(ref: Reference, cascade: Cascade, leg: int, controller: str, keep: bool) -> Run:
    """Simulate one leg; a diverging loop is a result (with its time), not an abort."""
    try:
        resp = cascade.simulate(ref.joints.t, ref.leg(leg))
    except DivergenceError as exc:
        return Run(leg, controller, {}, None, f"diverged: {exc}", getattr(exc, "time", None))
    except Prp3Error as exc:
        return Run(leg, controller, {}, None, f"{type(exc).__name__}: {exc}")
    return Run(leg, controller, resp.metrics(), resp if keep else None)


def improvement_pct(pi: Run, fuzzy: Run) -> float:
    """The paper's "tracking precision enhanced by": reduction of |mean error|, %."""
    if not (pi.ok and fuzzy.ok):
        return math.nan
    a, b = abs(pi.metrics["mean_error_deg"]), abs(fuzzy.metrics["mean_error_deg"])
    return math.nan if a == 0 else 100.0 * (a - b) / a


@dataclass
class Outcome:
    """All runs of one preset: ``runs[(leg, controller)]``."""

    preset: Preset
    ref: Reference
    runs: dict[tuple[int, str], Run] = field(default_factory=dict)

    def __repr__(self) -> str:
        failed = sum(not r.ok for r in self.runs.values())
        return f"Outcome(preset {self.preset.name!r}, {len(self.runs)} runs, {failed} failed)"

    def to_dict(self) -> dict[str, list[Any]]:
        """One row per run, as columns of equal length (``pandas.DataFrame`` takes it):
        ``joint``, ``controller``, ``failure`` and every metric (NaN where absent)."""
        keys = sorted({k for r in self.runs.values() for k in r.metrics})
        runs = [self.runs[k] for k in sorted(self.runs)]
        cols: dict[str, list[Any]] = {
            "joint": [r.leg for r in runs],
            "controller": [r.controller for r in runs],
            "failure": [r.failure or "" for r in runs],
        }
        for k in keys:
            cols[k] = [float(r.metrics.get(k, math.nan)) for r in runs]
        return cols

    def to_pandas(self) -> Any:
        """:meth:`to_dict` as a ``pandas.DataFrame`` indexed by (joint, controller). Needs
        pandas."""
        from .._interop import pandas

        return pandas("Outcome").DataFrame(self.to_dict()).set_index(["joint", "controller"])

    def metric(self, leg: int, controller: str, key: str) -> float:
        """Metric ``key`` of ``leg`` (1–3) under ``controller`` ("pi", "fuzzy-pi"), or
        NaN where that run failed or was not made; ``"improvement_pct"`` compares the two.

        Parameters
        ----------
        leg : int
            1, 2 or 3.
        controller : str
            ``"pi"`` or ``"fuzzy-pi"``.
        key : str
            A key of ``ServoResponse.metrics()`` or ``"improvement_pct"``.

        Returns
        -------
        float
        """
        integer("leg", leg, 1, 3)
        controller = text("controller", _spelling(controller), ("pi", "fuzzy-pi"))
        text("key", key)
        run = self.runs.get((leg, controller))
        if run is None or not run.ok:
            return math.nan
        if key == "improvement_pct":
            return improvement_pct(self.runs[(leg, "pi")], self.runs[(leg, "fuzzy-pi")])
        return float(run.metrics.get(key, math.nan))


def _preset(name: str, value: Any) -> Preset:
    if not isinstance(value, Preset):
        raise PresetError(f"{name} = a {type(value).__name__}: allowed a prp3.reproduce.Preset (see load)")
    return value


def _sequence(name: str, value: Any) -> tuple[Any, ...]:
    if isinstance(value, (str, bytes)) or not isinstance(value, (tuple, list)):
        raise PresetError(f"{name} = {value!r}: allowed a tuple or list")
    return tuple(value)


def run_preset(
    preset: Preset,
    legs: tuple[int, ...] | None = None,
    controllers: tuple[str, ...] = ("pi", "fuzzy-pi"),
    keep: bool = False,
    progress: Progress = _quiet,
    workers: int = 2,
) -> Outcome:
    """Simulate ``legs`` (default the preset's ``simulation.joints``) under ``controllers``.

    The simulations release the GIL, so ``workers`` threads run them in parallel."""
    _preset("preset", preset)
    legs = tuple(preset.simulation.get("joints", (1, 2, 3)) if legs is None else _sequence("legs", legs))
    for leg in legs:
        if isinstance(leg, bool) or leg not in (1, 2, 3):
            raise PresetError(f"simulation.joints: {leg!r}: allowed 1, 2, 3")
    controllers = tuple(_spelling(c) for c in _sequence("controllers", controllers))
    for c in controllers:
        if c not in ("pi", "fuzzy-pi"):
            raise PresetError(f"controllers: {c!r}: allowed 'pi', 'fuzzy-pi'")
    workers = integer("workers", workers, 1, 64)
    ref = reference(preset)
    cascades = {c: build_cascade(preset, c) for c in controllers}
    outcome = Outcome(preset, ref)
    jobs = [(leg, c) for c in controllers for leg in legs]

    def one(job: tuple[int, str]) -> Run:
        leg, c = job
        return simulate(ref, cascades[c], leg, c, keep)

    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        for (leg, c), run in zip(jobs, pool.map(one, jobs)):
            progress(f"{preset.name}: leg {leg}, {c.replace('_', ' ')}" + ("" if run.ok else " (failed)"))
            outcome.runs[(leg, c)] = run
    return outcome


@dataclass(frozen=True)
class Reading:
    """One alternative reading of the paper: a name, what it changes, and the overrides."""

    key: str
    title: str
    overrides: dict[str, dict[str, Any]]
    controllers: tuple[str, ...] = ("pi", "fuzzy-pi")
    beyond: bool = False  # beyond the paper (not a reading of it)


#: The readings the report compares with the preset (docs/readings.md §1, §3).
READINGS: tuple[Reading, ...] = (
    Reading(
        "raw_outputs",
        "ΔK = K_u·u with u on [−60, 60] (outputs not normalised)",
        {"fuzzy": {"output_scaling": "raw"}},
        ("fuzzy-pi",),
    ),
    Reading(
        "divide_inputs",
        "E = e/K_e, EC = ec/K_ec (divide by the quantisation factors)",
        {"fuzzy": {"input_scaling": "divide"}},
        ("fuzzy-pi",),
    ),
    Reading(
        "divide_raw",
        "divide inputs and raw outputs",
        {"fuzzy": {"input_scaling": "divide", "output_scaling": "raw"}},
        ("fuzzy-pi",),
    ),
    Reading(
        "table2_corrected",
        "table 2 with the row NM / column NS typo corrected (PM → NM)",
        {"fuzzy": {"surface": "paper-corrected"}},
        ("fuzzy-pi",),
    ),
    Reading(
        "exact_inference",
        "exact Mamdani inference instead of the lookup surface",
        {"fuzzy": {"surface": "paper-exact"}},
        ("fuzzy-pi",),
    ),
    Reading(
        "ec_difference",
        "ec as a backward difference of e (as a drive computes it)",
        {"fuzzy": {"ec": "difference"}},
        ("fuzzy-pi",),
    ),
    Reading(
        "integral_inside",
        "u = K_P e + ∫K_I e dt (Simulink-style integral of the gain)",
        {"fuzzy": {"integral_form": "inside"}},
        ("fuzzy-pi",),
    ),
    Reading(
        "traverse_305",
        "305 mm traverse (the text's S2) instead of the 610 mm between the printed points",
        {"path": {"start": [152.5, 0.0, -450.0], "end": [-152.5, 0.0, -450.0]}},
    ),
    Reading(
        "no_overlap",
        "segments back to back (no overlap): the move lasts 0.4 s",
        {"path": {"overlaps": [0.0, 0.0]}},
    ),
    Reading(
        "settle",
        "reference held 0.2 s after the motion (measures the settling time after the move)",
        {"simulation": {"hold_s": 0.2}},
    ),
    Reading(
        "digital_drive",
        "beyond the paper: a realistic digital drive (20 kHz speed loop, retuned PI, |u| ≤ 1, 17-bit encoder)",
        {"servo": {"preset": "digital-drive"}},
        ("pi",),
        beyond=True,
    ),
    Reading(
        "digital_drive_feedforward",
        "beyond the paper: the digital drive with velocity feedforward (k_v = 1)",
        {"servo": {"preset": "digital-drive", "velocity_feedforward": 1.0}},
        ("pi",),
        beyond=True,
    ),
    Reading(
        "pi_velocity_feedforward",
        "beyond the paper: PI with velocity feedforward (k_v = 1)",
        {"servo": {"velocity_feedforward": 1.0}},
        ("pi",),
        beyond=True,
    ),
)


def run_readings(
    base: Preset, readings: tuple[Reading, ...] = READINGS, progress: Progress = _quiet, workers: int = 2
) -> dict[str, Outcome | str]:
    """Each reading on legs 3 and 1 (the paper's simulated joints). A reading whose
    parameters the installed prp3 refuses is reported with the reason."""
    _preset("base", base)
    workers = integer("workers", workers, 1, 64)
    out: dict[str, Outcome | str] = {}
    for r in _sequence("readings", readings):
        if not isinstance(r, Reading):
            raise PresetError(f"readings: a {type(r).__name__}: allowed prp3.reproduce.Reading entries")
        try:
            preset = base.with_overrides(f"{base.name}+{r.key}", r.overrides)
            out[r.key] = run_preset(preset, (3, 1), r.controllers, progress=progress, workers=workers)
        except (PresetError, Prp3Error, ValueError) as exc:
            out[r.key] = f"{type(exc).__name__}: {exc}"
    return out
