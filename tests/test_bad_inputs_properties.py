"""Property-based bad inputs over the entry points that take numbers and arrays.

Hypothesis generates wrong types (None, strings, dicts, objects), non-finite values, wrong
shapes, huge requests (as broadcast views, so nothing is allocated), empty arrays,
non-contiguous and float32 arrays, and integer parameters that are negative, floats,
booleans or strings. Only a prp3 error, a ``TypeError`` or a ``ValueError`` may arise, its
message naming the parameter; a value that cannot be right (a wrong type, a huge request,
a non-finite value where finite ones are required) must be refused, while a value that
can be (float32, non-contiguous) must give the same result as its float64 copy.

Seeded (``derandomize``) so CI sees the same cases every run.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import prp3
from prp3 import sweep
from prp3.errors import InvalidParameterError, Prp3Error
from test_bad_inputs import fis, surface  # the registry's fixtures, shared

ALLOWED = (Prp3Error, TypeError, ValueError)
HUGE = 10**12
SETTINGS = settings(
    max_examples=60, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None
)


@functools.cache
def robot() -> prp3.SpatialPRP3:
    return prp3.paper.robot()


def _poses_like(v: Any) -> np.ndarray:
    """Reachable poses, one per row of ``v`` (one only when ``v`` is over the cap, so the
    error is about ``v``)."""
    shape = getattr(v, "shape", None)
    n = shape[0] if isinstance(shape, tuple) and len(shape) == 2 else 1
    n = n if n <= prp3._core.MAX_SAMPLES else 1
    return np.broadcast_to(np.array([0.0, 0.0, -450.0]), (n, 3))


@dataclass(frozen=True)
class Entry:
    """An entry point taking one array of rows of ``cols`` values (0: a 1-D array)."""

    name: str
    call: Callable[[Any], Any]
    parameter: str
    cols: int
    good: tuple[float, ...]  # a valid row (or value)
    finite: bool = True  # non-finite entries must be refused
    none_ok: bool = False  # None is the default (GatePath.sample's n evenly spaced times)


ARRAYS = [
    Entry("Quintic.sample", lambda v: prp3.Quintic(10.0, 1.0).sample(v), "t", 0, (0.5,)),
    Entry("GatePath.sample", lambda v: prp3.paper.gate_path().sample(v), "t", 0, (0.1,), none_ok=True),
    Entry("Robot.inverse", lambda v: robot().inverse(v), "position", 3, (0.0, 0.0, -450.0)),
    Entry("Robot.forward", lambda v: robot().forward(v), "q", 3, (-30.0, -30.0, -30.0)),
    Entry("Robot.jacobian", lambda v: robot().jacobian(v), "position", 3, (0.0, 0.0, -450.0)),
    Entry("Robot.condition", lambda v: robot().condition(v), "position", 3, (0.0, 0.0, -450.0)),
    Entry("Robot.singularity", lambda v: robot().singularity(v), "position", 3, (0.0, 0.0, -450.0)),
    Entry(
        "Robot.joint_rates velocity",
        lambda v: robot().joint_rates(_poses_like(v), v, v),
        "velocity",
        3,
        (1.0, 0.0, 0.0),
    ),
    Entry("Fis.evaluate", lambda v: fis().evaluate(v), "input", 2, (1.0, -2.0)),
    Entry("Fis.membership", lambda v: fis().membership("E", v), "x", 0, (1.0,)),
    Entry("Surface.evaluate", lambda v: surface().evaluate(v), "inputs", 2, (1.0, -2.0), finite=False),
]


def wrong_types() -> st.SearchStrategy[Any]:
    return st.one_of(
        st.none(),
        st.text(max_size=5),
        st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
        st.just(object()),
        st.complex_numbers(allow_nan=False, allow_infinity=False).filter(lambda z: z.imag != 0),
        st.lists(st.text(min_size=1, max_size=2), min_size=1, max_size=3),
    )


def rows_of(entry: Entry, value: float, n: int) -> np.ndarray:
    good = np.array(entry.good)
    if entry.cols == 0:
        a = np.full(n, good[0])
        a[n // 2] = value
        return a
    a = np.tile(good, (n, 1))
    a[n // 2, n % entry.cols] = value
    return a


def _named(entry: Entry, exc: BaseException) -> None:
    assert isinstance(exc, ALLOWED), f"{entry.name}: {type(exc).__name__}: {exc}"
    assert entry.parameter in str(exc), f"{entry.name}: {exc}"
    if isinstance(exc, InvalidParameterError):
        assert entry.parameter in exc.parameter, f"{entry.name}: {exc.parameter!r}"


def refused(entry: Entry, value: Any) -> None:
    with pytest.raises(ALLOWED) as err:
        entry.call(value)
    _named(entry, err.value)


@pytest.mark.parametrize("entry", ARRAYS, ids=[e.name for e in ARRAYS])
@SETTINGS
@given(value=wrong_types())
def test_a_wrong_type_is_refused_by_name(entry: Entry, value: Any) -> None:
    assume(not (value is None and entry.none_ok))
    refused(entry, value)


@pytest.mark.parametrize("entry", ARRAYS, ids=[e.name for e in ARRAYS])
@SETTINGS
@given(bad=st.sampled_from([np.nan, np.inf, -np.inf]), n=st.integers(1, 7))
def test_a_non_finite_value_is_refused_where_finite_ones_are_required(entry: Entry, bad: float, n: int) -> None:
    value = rows_of(entry, bad, n)
    if entry.finite:
        refused(entry, value)
        return
    try:
        entry.call(value)
    except BaseException as exc:  # noqa: BLE001 - the property is about which errors arise
        _named(entry, exc)


@pytest.mark.parametrize("entry", ARRAYS, ids=[e.name for e in ARRAYS])
@SETTINGS
@given(rows=st.integers(prp3._core.MAX_SAMPLES + 1, HUGE), int_dtype=st.booleans())
def test_a_huge_request_is_refused_on_its_shape_before_any_copy(entry: Entry, rows: int, int_dtype: bool) -> None:
    row = np.array(entry.good, dtype=np.int64 if int_dtype else np.float64)  # int64 would need a float copy
    value = np.broadcast_to(row[0], (rows,)) if entry.cols == 0 else np.broadcast_to(row, (rows, entry.cols))
    refused(entry, value)


@pytest.mark.parametrize("entry", ARRAYS, ids=[e.name for e in ARRAYS])
@SETTINGS
@given(shape=st.lists(st.integers(0, 3), min_size=1, max_size=4))
def test_a_wrong_or_empty_shape_is_refused_or_answered_empty(entry: Entry, shape: list[int]) -> None:
    value = np.zeros(shape) + (entry.good[0] if entry.cols == 0 else 0.0)
    try:
        out = entry.call(value)
    except BaseException as exc:  # noqa: BLE001 - the property is about which errors arise
        _named(entry, exc)
        return
    if value.size == 0:  # an empty request is answered with nothing
        parts = out if isinstance(out, np.ndarray) else getattr(out, "q", getattr(out, "t", None))
        assert parts is None or np.size(parts) == 0 or entry.cols == 0


@pytest.mark.parametrize("entry", ARRAYS, ids=[e.name for e in ARRAYS])
@SETTINGS
@given(n=st.integers(1, 6), step=st.integers(2, 3), f32=st.booleans())
def test_float32_and_non_contiguous_arrays_give_the_float64_answer(entry: Entry, n: int, step: int, f32: bool) -> None:
    dense = rows_of(entry, entry.good[0], n * step)
    view = dense[::step].astype(np.float32) if f32 else dense[::step]
    assert not view.flags.c_contiguous or f32 or n == 1
    expect = entry.call(np.ascontiguousarray(view, dtype=np.float64))
    got = entry.call(view)
    for a, b in zip(_arrays(expect), _arrays(got), strict=True):
        np.testing.assert_array_equal(a, b)


def _arrays(out: Any) -> list[np.ndarray]:
    if isinstance(out, np.ndarray):
        return [out]
    return [np.asarray(v) for v in vars(out).values() if isinstance(v, np.ndarray)]


INTEGERS: list[tuple[str, Callable[[Any], Any], str]] = [
    ("GatePath.peaks n", lambda v: prp3.paper.gate_path().peaks(n=v), "n"),
    ("GatePath.sample n", lambda v: prp3.paper.gate_path().sample(n=v), "n"),
    ("Fis.surface resolution", lambda v: fis().surface(resolution=v), "resolution"),
    ("Fis.evaluate threads", lambda v: fis().evaluate([0.0, 0.0], threads=v), "threads"),
    ("workspace_slice n", lambda v: robot().workspace_slice(n=v), "n"),
    ("sweep.run samples", lambda v: sweep.run(sweep.default_study("gate"), [], v), "samples"),
    ("sweep.run seed", lambda v: sweep.run(sweep.default_study("gate"), [], 1, seed=v), "seed"),
]


def bad_integers() -> st.SearchStrategy[Any]:
    return st.one_of(
        st.integers(max_value=-1),
        st.integers(min_value=2**64, max_value=2**80),
        st.floats(allow_nan=True).filter(lambda x: not float(x).is_integer()),
        st.booleans(),
        st.text(max_size=4),
        st.just([3]),  # None is some of these parameters' default: the registry tries it
    )


@pytest.mark.parametrize(("what", "call", "parameter"), INTEGERS, ids=[c[0] for c in INTEGERS])
@SETTINGS
@given(value=bad_integers())
def test_a_bad_integer_is_refused_by_name(what: str, call: Callable[[Any], Any], parameter: str, value: Any) -> None:
    with pytest.raises(ALLOWED) as err:
        call(value)
    assert parameter in str(err.value), f"{what}: {err.value}"


SCALARS: list[tuple[str, Callable[[Any], Any], str]] = [
    ("Quintic distance", lambda v: prp3.Quintic(v, 1.0), "distance"),
    ("Quintic duration", lambda v: prp3.Quintic(10.0, v), "duration"),
    ("Septic.from_peak_velocity v_max", lambda v: prp3.Septic.from_peak_velocity(10.0, v), "v_max"),
    ("GatePath lift", lambda v: prp3.GatePath((305, 0, -450), (-305, 0, -450), lift=v), "lift"),
    ("SpatialPRP3 link_length", lambda v: prp3.SpatialPRP3(link_length=v), "link_length"),
    ("workspace_slice at", lambda v: robot().workspace_slice(at=v, n=2), "at"),
]


@pytest.mark.parametrize(("what", "call", "parameter"), SCALARS, ids=[c[0] for c in SCALARS])
@SETTINGS
@given(value=st.one_of(wrong_types(), st.sampled_from([np.nan, np.inf, -np.inf]), st.just(np.zeros(2))))
def test_a_bad_scalar_is_refused_by_name(what: str, call: Callable[[Any], Any], parameter: str, value: Any) -> None:
    with pytest.raises(ALLOWED) as err:
        call(value)
    assert parameter in str(err.value), f"{what}: {err.value}"
