"""Every public entry point refuses a value that is not a real number (a string, a complex
number, a boolean, a ragged list) with an InvalidParameterError naming the parameter,
instead of numpy's bare ValueError, or a silent cast that drops an imaginary part."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import prp3
from prp3.errors import InvalidParameterError
from prp3.sweep import spec

GATE = {"start": (305.0, 0.0, -450.0), "end": (-305.0, 0.0, -450.0)}
T = np.linspace(0.0, 0.01, 11)
TRIMF = ("a", "trimf", [0.0, 0.5, 1.0])


def _fis(inputs: Any = None, rules: Any = None) -> prp3.fuzzy.Fis:
    return prp3.fuzzy.Fis.build(
        [("e", (0.0, 1.0), [TRIMF])] if inputs is None else inputs,
        [("u", (0.0, 1.0), [TRIMF])],
        [([1], [1], 1.0, True)] if rules is None else rules,
    )


CASES: list[tuple[str, Callable[[Any], Any], str]] = [
    ("quintic distance", lambda v: prp3.Quintic(v, 1.0), "distance"),
    ("quintic duration", lambda v: prp3.Quintic(10.0, v), "duration"),
    ("quintic v_max", lambda v: prp3.Quintic.from_peak_velocity(10.0, v), "v_max"),
    ("quintic a_max", lambda v: prp3.Quintic.from_peak_acceleration(10.0, v), "a_max"),
    ("septic limits", lambda v: prp3.Septic.from_limits(v, 1.0, 1.0), "distance"),
    ("gate lift", lambda v: prp3.GatePath(**GATE, lift=v), "lift"),
    ("gate lower", lambda v: prp3.GatePath(**GATE, lower=v), "lower"),
    ("gate durations", lambda v: prp3.GatePath(**GATE, durations=[0.1, v, 0.1]), "durations"),
    ("gate overlaps", lambda v: prp3.GatePath(**GATE, overlaps=[v, 0.0]), "overlaps"),
    ("gate start", lambda v: prp3.GatePath(start=(v, 0.0, -450.0), end=GATE["end"]), "start"),
    ("gate blend", lambda v: prp3.GatePath.from_limits(**GATE, v_max=100.0, a_max=1e3, blend=v), "blend"),
    ("gate sample t", lambda v: prp3.paper.gate_path().sample(t=[0.0, v]), "t"),
    ("robot link_length", lambda v: prp3.SpatialPRP3(link_length=v), "link_length"),
    ("robot stroke", lambda v: prp3.SpatialPRP3(stroke=(0.0, v)), "stroke"),
    ("robot leg angles", lambda v: prp3.SpatialPRP3(leg_angles_deg=(120.0, v, 0.0)), "leg_angles_deg"),
    ("robot from_side", lambda v: prp3.SpatialPRP3.from_side(v), "side"),
    ("inverse", lambda v: prp3.paper.robot().inverse([[v, 0.0, -450.0]]), "position"),
    ("slice at", lambda v: prp3.paper.robot().workspace_slice("xz", v, (-1.0, 1.0), (-1.0, 1.0), n=3), "at"),
    ("slice range", lambda v: prp3.paper.robot().workspace_slice("xz", 0.0, (v, 1.0), (-1.0, 1.0), n=3), "u_range"),
    ("fis evaluate", lambda v: prp3.paper.fis().evaluate([[v, 0.0]]), "inputs"),
    ("fis membership", lambda v: prp3.paper.fis().membership(prp3.paper.fis().inputs[0].name, [v]), "x"),
    ("fis range", lambda v: _fis(inputs=[("e", (0.0, v), [TRIMF])]), "inputs[0] range"),
    ("fis params", lambda v: _fis(inputs=[("e", (0.0, 1.0), [("a", "trimf", [0, v, 1])])]), "inputs[0] set 0 params"),
    ("fis weight", lambda v: _fis(rules=[([1], [1], v, True)]), "rules[0] weight"),
    ("simulate q_ref", lambda v: prp3.paper.cascade("pi").simulate(T, np.full(T.size, v)), "q_ref"),
    ("simulate t", lambda v: prp3.paper.cascade("pi").simulate([0.0, v], [0.0, 0.0]), "t"),
    (
        "simulate_leg record_step_s",
        lambda v: prp3.paper.cascade("pi").simulate_leg(3, record_step_s=v),
        "record_step_s",
    ),
    ("metrics band", lambda v: prp3.paper.cascade("pi").simulate(T, T).metrics(band=v), "band"),
    ("simulate_many q_ref", lambda v: prp3.servo.simulate_many([prp3.paper.cascade("pi")] * 2, T, [v] * 11), "q_ref"),
    ("realise num", lambda v: prp3.servo.realise([v], [1.0, 1.0]), "num"),
    ("discretise a", lambda v: prp3.servo.discretise([[v]], [1.0], 0.1), "a"),
    ("discretise dt", lambda v: prp3.servo.discretise([[0.0]], [1.0], v), "dt"),
    ("perturbation args", lambda v: spec.Perturbation("plant.gain", "uniform", (v, 1.0)), "plant.gain.args"),
    ("study nominal", lambda v: spec.Study("servo", ("pi",), nominal={"plant.gain": v}), "nominal['plant.gain']"),
]

BAD = {"string": "x", "complex": 1 + 2j, "boolean": True}
# Cases whose value is the whole argument, not an entry of an array.
WHOLE = {
    "quintic distance",
    "quintic duration",
    "quintic v_max",
    "quintic a_max",
    "septic limits",
    "gate lift",
    "gate lower",
    "gate blend",
    "robot link_length",
    "robot from_side",
    "slice at",
    "simulate_leg record_step_s",
    "metrics band",
    "discretise dt",
    "study nominal",
}


# A boolean inside a list of numbers is numpy's 0 or 1, so it is tried as a whole argument only.
PARAMS = [(*case, bad) for case in CASES for bad in BAD if bad != "boolean" or case[0] in WHOLE]


@pytest.mark.parametrize(("what", "call", "parameter", "bad"), PARAMS, ids=[f"{p[0]}-{p[3]}" for p in PARAMS])
def test_a_value_that_is_not_a_real_number_is_named(
    what: str, call: Callable[[Any], Any], parameter: str, bad: str
) -> None:
    value = BAD[bad]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's ComplexWarning would mean a silent cast
        with pytest.raises(InvalidParameterError) as err:
            call(value)
    assert err.value.parameter == parameter, str(err.value)
    assert parameter in str(err.value)


def test_a_complex_array_is_refused_not_cast() -> None:
    q = np.linspace(0.0, 1.0, T.size) + 0j  # imaginary parts all zero: numpy casts with a warning only
    with pytest.raises(InvalidParameterError, match=r"q_ref = an array of complex numbers"):
        prp3.paper.cascade("pi").simulate(T, q)


def test_malformed_parts_are_named_by_index() -> None:
    with pytest.raises(InvalidParameterError, match=r"inputs\[0\] = a tuple") as err:
        _fis(inputs=[("e", 5.0, [TRIMF])])
    assert "(name, (lo, hi)" in err.value.allowed
    with pytest.raises(InvalidParameterError, match=r"rules\[0\]"):
        _fis(rules=[([1.5], [1], 1.0, True)])  # a set number that is not an integer
    with pytest.raises(InvalidParameterError, match=r"position = a list numpy cannot read"):
        prp3.paper.robot().inverse([[1.0, 0.0], [1.0]])


def test_slice_points_are_an_integer() -> None:
    with pytest.raises(InvalidParameterError, match=r"invalid n = 2\.5"):
        prp3.paper.robot().workspace_slice("xz", -450.0, (-1.0, 1.0), (-1.0, 1.0), n=2.5)  # type: ignore[arg-type]


def test_numbers_of_other_types_still_pass() -> None:
    # numpy scalars, 0-d arrays, integers and decimal-like objects are real numbers.
    a = prp3.Quintic(np.float32(10.0), np.array(1.0))
    b = prp3.Quintic(10, 1)
    assert a.duration == b.duration == 1.0
    assert prp3.paper.cascade("pi").simulate(list(T), T.astype(object)).output.shape == T.shape
