"""Every public callable has bad-input cases, and each ends in a clear error.

The public API is enumerated (``prp3.__all__`` and each submodule's ``__all__``; for a
class, its constructor and every public method taking an argument). Each entry must be in
:data:`CASES` (calls with one bad argument, and the parameter the error must name) or in
:data:`EXEMPT` (with the reason). A new
public callable without cases fails :func:`test_every_public_callable_has_bad_input_cases`.

Every case must raise a prp3 error, a ``TypeError`` or a ``ValueError`` — never numpy's
``MemoryError``, an ``AttributeError``, ``OverflowError`` or ``KeyError`` — whose message
names the parameter (and ``parameter`` equals it on an ``InvalidParameterError``).
"""

from __future__ import annotations

import functools
import importlib
import inspect
import io
import tempfile
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import prp3
from prp3 import reproduce, sweep
from prp3.errors import InvalidParameterError, Prp3Error

MODULES = [
    "prp3",
    "prp3.errors",
    "prp3.planner",
    "prp3.kinematics",
    "prp3.fuzzy",
    "prp3.paper",
    "prp3.servo",
    "prp3.sweep",
    "prp3.reproduce",
]

HUGE = 10**12  # rows: terabytes if anything copied them
GATE = {"start": (305.0, 0.0, -450.0), "end": (-305.0, 0.0, -450.0)}
TRI = ("a", "trimf", [0.0, 0.5, 1.0])
RULE = [([1], [1], 1.0, True)]
U = [("u", (0, 1), [TRI])]
ALLOWED = (Prp3Error, TypeError, ValueError)


def huge(*row: float) -> np.ndarray:
    """A broadcast view of HUGE rows: no memory until something copies it."""
    return np.broadcast_to(np.array(row if row else 0.0), (HUGE, *np.shape(row if len(row) > 1 else ())))


@functools.cache
def _scratch() -> Path:
    return Path(tempfile.mkdtemp(prefix="prp3-bad-inputs-"))


def a_file(name: str, data: bytes) -> Path:
    """``data`` in a scratch file named ``name`` (outside the test's working folder)."""
    path = _scratch() / name
    path.write_bytes(data)
    return path


PAPER_FIS = (Path(prp3.__file__).parent / "data" / "paper_fuzzy_pi.fis").read_text()


def duplicate_set(text: str, fmt: str) -> str:
    """The paper's system in ``fmt`` with its first input's set NM renamed NB."""
    marks = {"fis": ("'NM'", "'NB'"), "fcl": ("TERM NM", "TERM NB"), "fll": ("term: NM", "term: NB")}
    old, new = marks[fmt]
    return text.replace(old, new, 1)


def public_callables() -> dict[str, Callable[..., Any]]:
    """Canonical name → callable for everything public (methods by their defining class)."""
    out: dict[str, Callable[..., Any]] = {}
    for name in MODULES:
        module = importlib.import_module(name)
        for attr in module.__all__:
            obj = getattr(module, attr)
            if inspect.ismodule(obj) or not callable(obj):
                continue
            if inspect.isclass(obj) and issubclass(obj, BaseException):
                continue  # raised, not called with input
            if typing.is_typeddict(obj):
                continue  # a type for annotations (the cascade's keywords), never called
            out[f"{obj.__module__}.{obj.__qualname__}"] = obj
            if inspect.isclass(obj):
                out.update(_methods(obj))
    return out


def _methods(cls: type) -> dict[str, Callable[..., Any]]:
    out = {}
    for attr in dir(cls):
        static = inspect.getattr_static(cls, attr)
        if attr.startswith("_") or isinstance(static, property):
            continue
        f = getattr(cls, attr)
        func = getattr(f, "__func__", f)
        if not callable(f) or not hasattr(func, "__qualname__"):
            continue
        params = [p for p in inspect.signature(f).parameters if p not in ("self", "cls")]
        if params:  # a method taking no input has nothing to refuse
            out[f"{func.__module__}.{func.__qualname__}"] = f
    return out


@functools.cache
def pi() -> prp3.servo.Cascade:
    return prp3.paper.cascade("pi")


@functools.cache
def response() -> prp3.servo.ServoResponse:
    t = np.linspace(0.0, 0.01, 11)
    return pi().simulate(t, 10.0 * t)


@functools.cache
def fis() -> prp3.fuzzy.Fis:
    return prp3.paper.fis()


@functools.cache
def surface() -> prp3.fuzzy.Surface:
    return fis().surface(11)


@functools.cache
def trajectory() -> prp3.Trajectory:
    return prp3.paper.gate_path().sample(n=5)


@functools.cache
def joints() -> prp3.JointTrajectory:
    return prp3.paper.robot().joint_trajectory(trajectory())


@functools.cache
def ws() -> prp3.WorkspaceSlice:
    return prp3.paper.robot().workspace_slice(n=3)


@functools.cache
def result() -> sweep.SweepResult:
    return sweep.run(sweep.default_study("gate"), sweep.default_spreads("gate"), 2, 0)


@functools.cache
def outcome() -> reproduce.Outcome:
    return reproduce.run_preset(reproduce.load("paper"), (3,), ("pi",))


def _pickled_npz() -> bytes:
    buf = io.BytesIO()
    np.savez(buf, values=np.array([{"not": "numbers"}], dtype=object))
    return buf.getvalue()


def measures() -> prp3.SingularityMeasures:
    return prp3.paper.robot().singularity([0, 0, -450])


def planar() -> prp3.PlanarPRP3:
    return prp3.paper.planar_robot()


Case = tuple[Callable[[], Any], str]
P = "prp3.planner."
K = "prp3.kinematics."
F = "prp3.fuzzy."
S = "prp3.sweep."
SV = "prp3.servo."
R = "prp3.reproduce."

CASES: dict[str, list[Case]] = {
    # planner
    P + "PointToPoint": [
        (lambda: prp3.Quintic(None, 1.0), "distance"),
        (lambda: prp3.Quintic(1e308, 1.0), "distance"),
        (lambda: prp3.Quintic(10.0, 1e-300), "duration"),
        (lambda: prp3.Septic(10.0, "1"), "duration"),
    ],
    P + "PointToPoint.from_peak_velocity": [
        (lambda: prp3.Quintic.from_peak_velocity(10.0, [1, 2]), "v_max"),
        (lambda: prp3.Quintic.from_peak_velocity(10.0, 1e-320), "v_max"),  # its duration overflows
    ],
    P + "PointToPoint.from_peak_acceleration": [
        (lambda: prp3.Quintic.from_peak_acceleration(10.0, -1.0), "a_max"),
        (lambda: prp3.Septic.from_peak_acceleration(10.0, 1e-320), "a_max"),
    ],
    P + "PointToPoint.from_limits": [(lambda: prp3.Septic.from_limits(10.0, 1.0, None), "a_max")],
    P + "PointToPoint.sample": [
        (lambda: prp3.Quintic(10, 1).sample(np.broadcast_to(0.1, HUGE)), "t"),
        (lambda: prp3.Quintic(10, 1).sample([0.0, np.nan]), "t[1]"),
        (lambda: prp3.Quintic(10, 1).sample(None), "t"),
        (lambda: prp3.Quintic(10, 1).sample([[0.0]]), "t"),
    ],
    P + "GatePath": [
        (lambda: prp3.GatePath(**GATE, durations=(1e-300, 0.2, 0.1)), "durations[0]"),
        (lambda: prp3.GatePath(**GATE, profile=5), "profile"),
        (lambda: prp3.GatePath(None, GATE["end"]), "start"),
        (lambda: prp3.GatePath(**GATE, overlaps=(0.0,)), "overlaps"),
    ],
    P + "GatePath.from_limits": [
        (lambda: prp3.GatePath.from_limits(**GATE, v_max="fast", a_max=1e3), "v_max"),
        (lambda: prp3.GatePath.from_limits(**GATE, v_max=1e-320, a_max=1e3), "v_max"),
        (lambda: prp3.GatePath.from_limits(**GATE, v_max=100.0, a_max=1e3, profile="cubic"), "profile"),
    ],
    P + "GatePath.peaks": [
        (lambda: prp3.paper.gate_path().peaks(n=-1), "n"),
        (lambda: prp3.paper.gate_path().peaks(n=2.5), "n"),
        (lambda: prp3.paper.gate_path().peaks(n=HUGE), "n"),
    ],
    P + "GatePath.sample": [
        (lambda: prp3.paper.gate_path().sample([np.nan]), "t[0]"),
        (lambda: prp3.paper.gate_path().sample(n="many"), "n"),
        (lambda: prp3.paper.gate_path().sample(np.broadcast_to(0.0, HUGE)), "t"),
    ],
    P + "Trajectory.plot": [
        (lambda: trajectory().plot(kind="3d"), "kind"),
        (lambda: trajectory().plot(ax="left"), "ax"),
    ],
    # kinematics
    K + "SpatialPRP3": [
        (lambda: prp3.SpatialPRP3(link_length=None), "link_length"),
        (lambda: prp3.SpatialPRP3(branch=1), "branch"),
        (lambda: prp3.SpatialPRP3(stroke=[[0, 1]] * 4), "stroke"),
    ],
    K + "SpatialPRP3.from_side": [(lambda: prp3.SpatialPRP3.from_side("275"), "side")],
    K + "PlanarPRP3": [
        (lambda: prp3.PlanarPRP3(None, (0, 120, 240), [[0, 0]] * 3, (0, 0, 0), 100.0), "rail_points"),
        (lambda: prp3.PlanarPRP3([[0, 0]] * 3, (0, 120, 240), [[0, 0]] * 3, (0, 0, 0), 100.0, mode=0), "mode"),
    ],
    K + "Robot.inverse": [
        (lambda: prp3.paper.robot().inverse(huge(0.0, 0.0, -450.0)), "position"),
        (lambda: prp3.paper.robot().inverse(np.broadcast_to(np.int64(1), (10**10, 3))), "position"),
        (lambda: prp3.paper.robot().inverse([[np.nan, 0.0, -450.0]]), "position[0][0]"),
        (lambda: prp3.paper.robot().inverse(None), "position"),
    ],
    K + "Robot.forward": [(lambda: prp3.paper.robot().forward(huge(0.0, 0.0, 0.0)), "q")],
    K + "Robot.forward_solutions": [(lambda: prp3.paper.robot().forward_solutions([[1.0, 2.0]]), "q")],
    K + "Robot.jacobian": [(lambda: prp3.paper.robot().jacobian([[np.inf, 0.0, -450.0]]), "position[0][0]")],
    K + "Robot.constraint_jacobians": [(lambda: prp3.paper.robot().constraint_jacobians("x"), "position")],
    K + "Robot.condition": [(lambda: prp3.paper.robot().condition(huge(0.0, 0.0, -450.0)), "position")],
    K + "Robot.singularity": [(lambda: planar().singularity([[0.0, np.nan, 0.0]]), "position[0][1]")],
    K + "Robot.joint_rates": [
        (lambda: prp3.paper.robot().joint_rates([[0, 0, -450]], [[np.nan, 0, 0]], [[0, 0, 0]]), "velocity[0][0]"),
        (lambda: prp3.paper.robot().joint_rates([[0, 0, -450]], [[0, 0, 0]] * 2, [[0, 0, 0]]), "velocity"),
        (lambda: prp3.paper.robot().joint_rates([[0, 0, -450]], [[0, 0, 0]], [[0, 0, np.inf]]), "acceleration[0][2]"),
        (lambda: prp3.paper.robot().joint_rates([[0, 0, -450]], [[0, 0, 0]], [[0, 0, 0]], t=[0, 1]), "t"),
    ],
    K + "Robot.joint_trajectory": [
        (lambda: prp3.paper.robot().joint_trajectory(None), "trajectory"),
        (lambda: prp3.paper.robot().joint_trajectory(np.zeros((3, 3))), "trajectory"),
    ],
    K + "Robot.workspace_slice": [
        (lambda: prp3.paper.robot().workspace_slice(plane=None), "plane"),
        (lambda: prp3.paper.robot().workspace_slice(n=10**6), "n"),
        (lambda: prp3.paper.robot().workspace_slice(u_range=5.0), "u_range"),
    ],
    K + "SingularityMeasures.serial_singular": [(lambda: measures().serial_singular("x"), "tol")],
    K + "SingularityMeasures.parallel_singular": [(lambda: measures().parallel_singular(None), "tol")],
    K + "JointTrajectory.plot": [(lambda: joints().plot(axes=[1, 2, 3]), "axes")],
    K + "WorkspaceSlice.plot": [
        (lambda: ws().plot(ax="here"), "ax"),
        (lambda: ws().plot(max_condition="high"), "max_condition"),
    ],
    # fuzzy
    F + "Fis": [(lambda: prp3.fuzzy.Fis(None), "fis_text"), (lambda: prp3.fuzzy.Fis(b"[System]"), "fis_text")],
    F + "Fis.build": [
        (
            lambda: prp3.fuzzy.Fis.build([("e", (0, 1), [TRI, TRI])], U, RULE),
            "set name",
        ),
        (
            lambda: prp3.fuzzy.Fis.build([("e", (0, 1), [TRI])], [("e", (0, 1), [TRI])], RULE),
            "variable name",
        ),
        (lambda: prp3.fuzzy.Fis.build(None, [], []), "inputs"),
        (
            lambda: prp3.fuzzy.Fis.build([("e", (0, 1), [TRI])], U, RULE, resolution=-1),
            "resolution",
        ),
    ],
    F + "Fis.evaluate": [
        (lambda: fis().evaluate(huge(0.0, 0.0)), "inputs"),
        (lambda: fis().evaluate([[0.0, np.nan]]), "input 2 (EC) (row 0)"),
        (lambda: fis().evaluate([0.0, 0.0], threads=-1), "threads"),
        (lambda: fis().evaluate(None), "inputs"),
    ],
    F + "Fis.membership": [
        (lambda: fis().membership(None, [0.0]), "variable"),
        (lambda: fis().membership("E", np.broadcast_to(0.0, HUGE)), "x"),
        (lambda: fis().membership("nope", [0.0]), "variable"),
    ],
    F + "Fis.with_options": [
        (lambda: fis().with_options(resolution=-5), "resolution"),
        (lambda: fis().with_options(sampling=5), "sampling"),
        (lambda: fis().with_options(out_of_range="clip"), "out_of_range"),
    ],
    F + "Fis.surface": [
        (lambda: fis().surface(resolution=-1), "resolution"),
        (lambda: fis().surface(resolution=2.5), "resolution"),
        (lambda: fis().surface(resolution="abc"), "resolution"),
        (lambda: fis().surface(resolution=(11, 10**6)), "resolution[1]"),
        (lambda: fis().surface(11, method=None), "method"),
    ],
    F + "Fis.save": [
        (lambda: fis().save(None), "path"),
        (lambda: fis().save("/nonexistent-prp3/x.fis"), "path"),
        (lambda: fis().save("x.txt"), "path"),
    ],
    F + "Fis.plot": [(lambda: fis().plot(kind="3d"), "kind"), (lambda: fis().plot(axes="one"), "axes")],
    F + "Surface.evaluate": [
        (lambda: surface().evaluate(huge(0.0, 0.0)), "inputs"),
        (lambda: surface().evaluate([1.0]), "inputs"),
    ],
    F + "Surface.from_dict": [
        (lambda: prp3.fuzzy.Surface.from_dict({}), "x_range"),
        (lambda: prp3.fuzzy.Surface.from_dict(None), "d"),
        (lambda: prp3.fuzzy.Surface.from_dict({**surface().to_dict(), "x_range": 3.0}), "x_range"),
        (lambda: prp3.fuzzy.Surface.from_dict({**surface().to_dict(), "values": np.zeros(4)}), "values"),
    ],
    F + "Surface.save": [
        (lambda: surface().save("/nonexistent-prp3/s.npz"), "path"),
        (lambda: surface().save(3), "path"),
    ],
    F + "Surface.load": [
        (lambda: prp3.fuzzy.Surface.load(a_file("junk.npz", bytes(range(256)) * 8)), "junk.npz"),
        (lambda: prp3.fuzzy.Surface.load(a_file("pickled.npz", _pickled_npz())), "pickled objects"),
        (lambda: prp3.fuzzy.Surface.load("/nonexistent-prp3.npz"), "path"),
        (lambda: prp3.fuzzy.Surface.load(None), "path"),
    ],
    F + "load": [
        (lambda: prp3.fuzzy.load(None), "path"),
        (lambda: prp3.fuzzy.load("/"), "path"),
        (lambda: prp3.fuzzy.load("/nonexistent-prp3.fis"), "path"),
        (lambda: prp3.fuzzy.load(prp3.fuzzy.__file__, format="xls"), "format"),
        # Duplicate set names: every reader refuses them (a binding would be silently lost).
        (lambda: prp3.fuzzy.load(a_file("dup.fis", duplicate_set(PAPER_FIS, "fis").encode())), "two sets named"),
        (lambda: prp3.fuzzy.load(a_file("dup.fcl", duplicate_set(fis().to_fcl(), "fcl").encode())), "two terms"),
        (lambda: prp3.fuzzy.load(a_file("dup.fll", duplicate_set(fis().to_fll(), "fll").encode())), "two terms"),
        (lambda: prp3.fuzzy.load(a_file("bin.fis", bytes(range(256)) * 4)), "bin.fis"),
    ],
    # servo (names from the core's options table and the user's arguments)
    SV + "Cascade": [
        (lambda: prp3.servo.Cascade("pd"), "controller"),
        (lambda: prp3.servo.Cascade(None), "controller"),  # type: ignore[arg-type]
        (lambda: prp3.servo.Cascade("pi", speed_pk=40.0), "speed_pk"),  # type: ignore[call-arg]
        (lambda: prp3.servo.Cascade("pi", step_s=-1e-5), "step_s"),
        (lambda: prp3.servo.Cascade("pi", step_s="1e-5"), "step_s"),  # type: ignore[typeddict-item]
        (lambda: prp3.servo.Cascade("pi", fuzzy_every=2.5), "fuzzy_every"),  # type: ignore[typeddict-item]
        (lambda: prp3.servo.Cascade("pi", allow_unstable="yes"), "allow_unstable"),  # type: ignore[typeddict-item]
        (lambda: prp3.servo.Cascade("pi", preset="matlab"), "preset"),  # type: ignore[typeddict-item]
        (lambda: prp3.servo.Cascade("pi", plant=(1.0, 2.0)), "plant"),
        (lambda: prp3.servo.Cascade("pi", plant_den=[float("nan"), 1.0, 0.0]), "plant_den"),
        (lambda: prp3.servo.Cascade("pi", plant_num=huge()), "plant_num"),
        (lambda: prp3.servo.Cascade("pi", plant_a=np.broadcast_to(0.0, (3, HUGE))), "plant_a"),
    ],
    SV + "Cascade.simulate": [
        (lambda: pi().simulate(None, [0.0, 1.0]), "t"),  # type: ignore[arg-type]
        (lambda: pi().simulate(huge(), huge()), "t"),
        (lambda: pi().simulate([0.0, 0.01], [0.0, float("nan")]), "q_ref"),
        (lambda: pi().simulate([0.0, 0.01], [0.0]), "q_ref"),
        (lambda: pi().simulate([0.0, 0.01], [0.0, 1.0], q_dot_ref=[0.0]), "q_dot_ref"),
        (lambda: pi().simulate([0.0, 0.01], [0.0, 1.0], [0.0, 0.0], q_ddot_ref="x"), "q_ddot_ref"),
    ],
    SV + "Cascade.simulate_leg": [
        (lambda: pi().simulate_leg(4), "leg"),
        (lambda: pi().simulate_leg("3"), "leg"),  # type: ignore[arg-type]
        (lambda: pi().simulate_leg(3, record_step_s=0.0), "record_step_s"),
        (lambda: pi().simulate_leg(3, record_step_s=float("inf")), "record_step_s"),
    ],
    SV + "Cascade.metrics_only": [
        (lambda: pi().metrics_only([0.0, 0.01], [0.0]), "q_ref"),
        (lambda: pi().metrics_only(None, [0.0, 1.0]), "t"),  # type: ignore[arg-type]
    ],
    SV + "Cascade.stability": [(lambda: pi().stability(over_range="no"), "over_range")],  # type: ignore[arg-type]
    SV + "ServoResponse": [
        (lambda: prp3.servo.ServoResponse(*[np.zeros(3)] * 9, np.zeros(2)), "ki"),
    ],
    SV + "ServoResponse.metrics": [
        (lambda: response().metrics(band=0.0), "band"),
        (lambda: response().metrics(band="wide"), "band"),  # type: ignore[arg-type]
        (lambda: response().metrics(lag_max_s=-1.0), "lag_max_s"),
        (lambda: response().metrics(lag_resolution_s=0.0), "lag_resolution_s"),
    ],
    SV + "ServoResponse.gain_swings": [
        (lambda: response().gain_swings("kd"), "gain"),
        (lambda: response().gain_swings(fraction=0.5), "fraction"),
    ],
    SV + "ServoResponse.plot": [(lambda: response().plot(kind="bode"), "kind")],
    SV + "simulate_many": [
        (lambda: prp3.servo.simulate_many(None, [0.0, 0.01], np.zeros((0, 2))), "cascades"),  # type: ignore[arg-type]
        (lambda: prp3.servo.simulate_many([pi()] * 2, [0.0, 0.01], np.zeros((3, 2))), "q_ref"),
        (lambda: prp3.servo.simulate_many([pi()] * 2, [0.0, 0.01], huge(0.0, 0.0)), "q_ref"),
        (lambda: prp3.servo.simulate_many([pi(), "pi"], [0.0, 0.01], np.zeros((2, 2))), "cascades"),  # type: ignore[list-item]
        (lambda: prp3.servo.simulate_many([pi()] * 2, [0.0, 0.01], np.zeros((2, 2)), threads=-1), "threads"),
    ],
    SV + "discretise": [
        (lambda: prp3.servo.discretise([[0.0]], [[1.0]], 0.0), "dt"),
        (lambda: prp3.servo.discretise([[0.0]], [[1.0]], 1e-3, method="euler"), "method"),
        (lambda: prp3.servo.discretise([[0.0, 1.0]], [[1.0]], 1e-3), "a"),
        (lambda: prp3.servo.discretise(huge(0.0, 0.0), [[1.0]], 1e-3), "a"),
    ],
    SV + "realise": [
        (lambda: prp3.servo.realise([1.0], [0.0, 1.0]), "den[0]"),
        (lambda: prp3.servo.realise([float("nan")], [1.0, 1.0]), "num[0]"),
        (lambda: prp3.servo.realise(None, [1.0]), "num"),  # type: ignore[arg-type]
    ],
    "prp3.paper.servo.cascade": [(lambda: prp3.paper.cascade("fuzzy-pi", k_up=float("nan")), "k_up")],
    "prp3.paper.servo.digital_drive": [(lambda: prp3.paper.digital_drive("pi", seed=-1), "seed")],
    # paper presets
    "prp3.paper.fuzzy.fis": [(lambda: prp3.paper.fis(None), "variant"), (lambda: prp3.paper.fis("typo"), "variant")],
    # sweep
    S + "spec.Study": [
        (lambda: sweep.Study("servo", "pi"), "controllers"),
        (lambda: sweep.Study("servo", None), "controllers"),
        (lambda: sweep.Study("servo", ("pi",), nominal=None), "nominal"),
        (lambda: sweep.Study(None, ("pi",)), "study"),
        (lambda: sweep.Study("servo", ("pi",), options={"joints": [1, 3]}), "options['joints']"),
    ],
    S + "spec.Study.from_dict": [
        (lambda: sweep.Study.from_dict({"study": "servo"}), "controllers"),
        (lambda: sweep.Study.from_dict(3), "d"),
    ],
    S + "spec.Perturbation": [
        (lambda: sweep.Perturbation(None, "uniform", (0, 1)), "parameter"),
        (lambda: sweep.Perturbation("plant.gain", "uniform", "ab"), "plant.gain.args"),
        (lambda: sweep.Perturbation("plant.gain", 3, (0, 1)), "plant.gain.distribution"),
    ],
    S + "spec.Perturbation.from_dict": [
        (lambda: sweep.Perturbation.from_dict({"parameter": "x"}), "family"),
        (lambda: sweep.Perturbation.from_dict({**sweep.uniform("plant.gain", 0, 1).to_dict(), "args": ["x1"]}), "args"),
    ],
    S + "spec.uniform": [(lambda: sweep.uniform("plant.gain", "a", 1.0), "plant.gain.args")],
    S + "spec.normal": [(lambda: sweep.normal("plant.gain", 0.0, None), "plant.gain.args")],
    S + "spec.truncnormal": [(lambda: sweep.truncnormal("plant.gain", 0.0, 1.0, 0.0, 1j), "plant.gain.args")],
    S + "spec.lognormal": [(lambda: sweep.lognormal("plant.gain", 0.0, 0.1, mode="times"), "plant.gain.mode")],
    S + "spec.choice": [(lambda: sweep.choice("plant.gain", [1.0, 2.0], weights="ab"), "plant.gain.weights")],
    S + "spec.parse_spread": [
        (lambda: sweep.parse_spread(None), "spread"),
        (lambda: sweep.parse_spread(5), "spread"),
        (lambda: sweep.parse_spread("plant.gain=wide(1)"), "plant.gain.distribution"),
    ],
    S + "spec.load_scenario": [
        (lambda: sweep.load_scenario(None), "scenario"),
        (lambda: sweep.load_scenario("/nonexistent-prp3.toml"), "scenario"),
    ],
    S + "defaults.default_study": [(lambda: sweep.default_study("robot"), "name")],
    S + "defaults.default_spreads": [(lambda: sweep.default_spreads(None), "name")],
    S + "dask.dask_executor": [
        (lambda: sweep.dask_executor(None).__enter__(), "address"),
        (lambda: sweep.dask_executor("tcp://127.0.0.1:9", timeout=-1).__enter__(), "timeout"),
    ],
    S + "execute.run": [
        (lambda: sweep.run(None), "study"),
        (lambda: sweep.run(sweep.default_study("gate"), ["path.t2=5%"], 2), "perturbations[0]"),
        (lambda: sweep.run(sweep.default_study("gate"), None, 2), "perturbations"),
        (lambda: sweep.run(sweep.default_study("gate"), [], 10**15), "samples"),
        (lambda: sweep.run(sweep.default_study("gate"), [], 2.7), "samples"),
        (lambda: sweep.run(sweep.default_study("gate"), [], 2, seed="x"), "seed"),
        (lambda: sweep.run(sweep.default_study("gate"), [], 2, chunk_size=0), "chunk_size"),
        (lambda: sweep.run(sweep.default_study("gate"), [], 2, checkpoint=__file__), "checkpoint"),
        (lambda: sweep.run(sweep.Study("gate", ("quintic",), options={"x": "1"}), [], 2), "x"),
    ],
    S + "result.read_csv": [
        (lambda: sweep.read_csv(a_file("binary.csv", b"sample,x\n0,\x89PNG\xff\n")), "binary.csv"),
        (lambda: sweep.read_csv(a_file("ragged.csv", b"sample,x\n0,1.5\n1\n")), "line 3"),
        (lambda: sweep.read_csv(a_file("index.csv", b"sample,x\n99999999999999999999,1.5\n")), "line 2"),
        (lambda: sweep.read_csv(None), "path"),
        (lambda: sweep.read_csv("/"), "path"),
        (lambda: sweep.read_csv(Path(prp3.__file__).parent / "_core.pyi"), "_core.pyi"),
    ],
    S + "result.PairedStats.of": [
        (lambda: sweep.PairedStats.of(None, [1.0]), "baseline"),
        (lambda: sweep.PairedStats.of([1.0, 2.0], [1.0]), "contender"),
    ],
    S + "result.SweepResult.metric": [(lambda: result().metric("pid", result().metric_names[0]), "controller")],
    S + "result.SweepResult.failed": [(lambda: result().failed(3), "controller")],
    S + "result.SweepResult.summary": [(lambda: result().summary(baseline="pid"), "controller")],
    S + "result.SweepResult.to_csv": [(lambda: result().to_csv("/nonexistent-prp3/r.csv"), "path")],
    S + "result.SweepResult.failures_csv": [(lambda: result().failures_csv(None), "path")],
    S + "result.SweepResult.plot": [(lambda: result().plot("pie"), "kind"), (lambda: result().plot(ax=5), "ax")],
    # reproduce
    R + "preset.load": [
        (lambda: reproduce.load(None), "--preset"),
        (lambda: reproduce.load("nope"), "--preset"),
    ],
    R + "preset.Preset.with_overrides": [
        (lambda: reproduce.load("paper").with_overrides("x", {"robots": {}}), "robots"),
        (lambda: reproduce.load("paper").with_overrides("x", None), "overrides"),
        (lambda: reproduce.load("paper").with_overrides("x", {"path": 3}), "overrides['path']"),
    ],
    R + "run": [
        (lambda: reproduce.run("paper", __file__), "out"),
        (lambda: reproduce.run("paper", "o", fmt="jpg"), "format"),
        (lambda: reproduce.run(3), "--preset"),
    ],
    R + "study.run_preset": [
        (lambda: reproduce.run_preset("paper"), "preset"),
        (lambda: reproduce.run_preset(reproduce.load("paper"), (4,)), "simulation.joints"),
        (lambda: reproduce.run_preset(reproduce.load("paper"), (3,), ("pid",)), "controllers"),
        (lambda: reproduce.run_preset(reproduce.load("paper"), 3), "legs"),
    ],
    R + "study.run_readings": [
        (lambda: reproduce.run_readings(None), "base"),
        (lambda: reproduce.run_readings(reproduce.load("paper"), ("x",)), "readings"),
    ],
    R + "study.Outcome.metric": [
        (lambda: outcome().metric(0, "pi", "lag_s"), "leg"),
        (lambda: outcome().metric(3, "PI", "lag_s"), "controller"),
        (lambda: outcome().metric(3, "pi", None), "key"),
    ],
}

#: Public callables with nothing to refuse, and why.
EXEMPT: dict[str, str] = {
    "prp3.planner.Quintic": "the constructor is PointToPoint's (its cases)",
    "prp3.planner.Septic": "the constructor is PointToPoint's (its cases)",
    "prp3.kinematics.Robot": "abstract base: built only through SpatialPRP3 or PlanarPRP3",
    "prp3.paper.planner.gate_path": "takes no argument",
    "prp3.paper.planner.adept_gate_path": "takes no argument",
    "prp3.paper.kinematics.robot": "takes no argument",
    "prp3.paper.kinematics.planar_robot": "takes no argument",
    "prp3.fuzzy.surface_cache_dir": "takes no argument",
}
#: Result records prp3 builds and returns (frozen dataclasses, no input of the user's).
RECORDS = [
    "prp3.planner.ProfileSample",
    "prp3.planner.Trajectory",
    "prp3.kinematics.JointTrajectory",
    "prp3.kinematics.SingularityMeasures",
    "prp3.kinematics.ForwardSolutions",
    "prp3.kinematics.WorkspaceSlice",
    "prp3.fuzzy.Set",
    "prp3.fuzzy.Variable",
    "prp3.fuzzy.Surface",
    "prp3.servo.Stability",
    "prp3.sweep.spec.Parameter",
    "prp3.sweep.result.Failure",
    "prp3.sweep.result.PairedStats",
    "prp3.sweep.result.Summary",
    "prp3.sweep.result.SweepResult",
    "prp3.reproduce.preset.Preset",
    "prp3.reproduce.report.Written",
    "prp3.reproduce.study.Outcome",
    "prp3.reproduce.study.Reading",
]
EXEMPT.update({name: "a result record prp3 builds; its methods have their own cases" for name in RECORDS})


def test_every_public_callable_has_bad_input_cases() -> None:
    found = public_callables()
    missing = sorted(n for n in found if n not in CASES and n not in EXEMPT)
    assert not missing, f"public callables without bad-input cases: {missing}"
    # The tables name only what exists: a renamed callable must move its cases along.
    stale = sorted(n for n in (*CASES, *EXEMPT) if n not in found)
    assert not stale, f"cases for callables that are not public: {stale}"


ALL_CASES = [(name, k, call, param) for name, cases in CASES.items() for k, (call, param) in enumerate(cases)]


@pytest.mark.parametrize(("name", "k", "call", "parameter"), ALL_CASES, ids=[f"{c[0]}-{c[1]}" for c in ALL_CASES])
def test_a_bad_input_is_a_clear_error_naming_the_parameter(
    name: str, k: int, call: Callable[[], Any], parameter: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # a case that wrongly succeeded must write nothing in the tree
    with pytest.raises(ALLOWED) as err:
        call()
    assert parameter in str(err.value), f"{name}: {type(err.value).__name__}: {err.value}"
    if isinstance(err.value, InvalidParameterError):
        assert parameter in err.value.parameter or parameter in err.value.value, str(err.value)
    assert not list(tmp_path.iterdir()), f"{name} left {list(tmp_path.iterdir())}"
