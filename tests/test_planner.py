"""Planner: closed forms against numpy, finite differences, properties and bad input."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import prp3

finite = st.floats(-1e3, 1e3, allow_nan=False)
durations = st.floats(1e-3, 10.0)


def quintic_ref(s: float, T: float, t: np.ndarray) -> tuple[np.ndarray, ...]:
    g = np.clip(t / T, 0.0, 1.0)
    return (
        s * (10 * g**3 - 15 * g**4 + 6 * g**5),
        s / T * (30 * g**2 - 60 * g**3 + 30 * g**4),
        s / T**2 * (60 * g - 180 * g**2 + 120 * g**3),
    )


def test_quintic_public_names_and_peaks() -> None:
    q = prp3.Quintic(610.0, 0.2)
    assert q.duration == 0.2 and q.distance == 610.0
    assert q.peak_velocity == pytest.approx(1.875 * 610 / 0.2, rel=1e-15)
    assert q.peak_acceleration == pytest.approx(10 / math.sqrt(3) * 610 / 0.04, rel=1e-15)
    assert q.peak_jerk == pytest.approx(60 * 610 / 0.2**3, rel=1e-15)
    s = q.sample(np.linspace(-0.1, 0.3, 9))
    assert s.position[0] == 0 and s.position[-1] == 610.0
    assert s.velocity[-1] == 0 and s.acceleration[0] == 0 and s.jerk[-1] == 0


@given(finite, durations)
@settings(max_examples=200, deadline=None)
def test_quintic_matches_numpy_closed_form(s: float, T: float) -> None:
    t = np.linspace(-0.1 * T, 1.1 * T, 257)
    got = prp3.Quintic(s, T).sample(t)
    for a, b in zip((got.position, got.velocity, got.acceleration), quintic_ref(s, T, t)):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * (1 + abs(s)) / min(T, 1) ** 2)


def test_sizing_constructors() -> None:
    q = prp3.Quintic.from_peak_acceleration(610.0, 88_000.0)
    assert q.duration == pytest.approx(math.sqrt(5.773502691896258 * 610 / 88_000), rel=1e-14)
    assert q.peak_acceleration == pytest.approx(88_000.0, rel=1e-13)
    q = prp3.Quintic.from_peak_velocity(-305.0, 3000.0)
    assert q.duration == pytest.approx(1.875 * 305 / 3000, rel=1e-14)
    assert q.sample(q.duration).position == -305.0
    q = prp3.Quintic.from_limits(100.0, 1000.0, 1e9)
    assert q.peak_velocity == pytest.approx(1000.0, rel=1e-13)
    sep = prp3.Septic.from_peak_velocity(100.0, 1000.0)
    assert sep.peak_velocity == pytest.approx(1000.0, rel=1e-13)
    assert sep.sample(0.0).jerk == 0.0 and sep.sample(sep.duration).jerk == 0.0


def test_finite_differences_of_the_gate_path() -> None:
    path = prp3.paper.gate_path()
    t = np.linspace(0.001, 0.299, 500)
    h = 1e-7
    tr, tp, tm = path.sample(t), path.sample(t + h), path.sample(t - h)
    np.testing.assert_allclose((tp.position - tm.position) / (2 * h), tr.velocity, atol=1e-4)
    np.testing.assert_allclose((tp.velocity - tm.velocity) / (2 * h), tr.acceleration, atol=1e-1)


def test_paper_preset() -> None:
    path = prp3.paper.gate_path()
    assert path.duration == pytest.approx(0.3, abs=1e-12)
    np.testing.assert_allclose(path.start_times, [0.0, 0.05, 0.2], atol=1e-15)
    tr = path.sample(np.array([0.0, 0.3]))
    np.testing.assert_array_equal(tr.position, [[305, 0, -450], [-305, 0, -450]])
    assert tr.position.shape == (2, 3) and tr.velocity.shape == (2, 3)
    v, a = path.peaks()
    assert v[0] == pytest.approx(5718.75, rel=1e-6)  # paper-notes §1: 5.72 m/s
    assert a[0] / 1000 == pytest.approx(88.0, rel=1e-3)  # about 9 g
    assert a[2] / 1000 == pytest.approx(14.4, rel=1e-2)
    assert np.all(path.sample(n=101).position[:, 1] == 0.0)
    adept = prp3.paper.adept_gate_path()
    assert np.linalg.norm(adept.end - adept.start) == pytest.approx(305.0)


def test_overlap_free_path_lasts_the_sum_of_durations() -> None:
    path = prp3.GatePath((305, 0, -450), (-305, 0, -450), durations=(0.1, 0.2, 0.1))
    assert path.duration == pytest.approx(0.4)


def test_from_limits_holds_the_limits() -> None:
    path = prp3.GatePath.from_limits(
        (300, 0, -450), (-300, 40, -420), v_max=(2000, 2000, 400), a_max=(3e4, 3e4, 8e3), blend=0.8
    )
    v, a = path.peaks(200_001)
    assert np.all(v <= np.array([2000, 2000, 400]) * (1 + 1e-6))
    assert np.all(a <= np.array([3e4, 3e4, 8e3]) * (1 + 1e-6))


def test_pickle_roundtrip() -> None:
    for obj in (prp3.Quintic(1.0, 2.0), prp3.Septic(-3.0, 1.0), prp3.paper.gate_path()):
        back = pickle.loads(pickle.dumps(obj))
        assert back == obj
    tr = prp3.paper.gate_path().sample(n=11)
    back = pickle.loads(pickle.dumps(tr))
    np.testing.assert_array_equal(back.position, tr.position)


@pytest.mark.parametrize(
    ("call", "parameter"),
    [
        (lambda: prp3.Quintic(1.0, 0.0), "duration"),
        (lambda: prp3.Quintic(1.0, -1.0), "duration"),
        (lambda: prp3.Quintic(1.0, math.nan), "duration"),
        (lambda: prp3.Quintic(math.inf, 1.0), "distance"),
        (lambda: prp3.Quintic.from_peak_velocity(1.0, 0.0), "v_max"),
        (lambda: prp3.Quintic.from_peak_acceleration(1.0, -2.0), "a_max"),
        (lambda: prp3.GatePath((0, 0, 0), (1, 0, 0), overlaps=(0.1, 0.0)), "overlaps[0]"),
        (lambda: prp3.GatePath((math.nan, 0, 0), (1, 0, 0)), "start[0]"),
        (lambda: prp3.GatePath((0, 0, 0), (1, 0, 0), lift=-1), "lift"),
        (lambda: prp3.GatePath((0, 0), (1, 0, 0)), "start"),
        (lambda: prp3.GatePath((0, 0, 0), (1, 0, 0), durations=(0.1, 0.0, 0.1)), "durations[1] (traverse)"),
        (lambda: prp3.Quintic(1, 1).sample([[0.0, 1.0]]), "t"),
        # Refused before the times are allocated (10¹² of them would be 8 TB).
        (lambda: prp3.paper.gate_path().sample(n=10**12), "n"),
        (lambda: prp3.paper.gate_path().sample(n=0), "n"),
        (lambda: prp3.paper.gate_path().sample(n=2.5), "n"),
    ],
)
def test_bad_input_names_the_parameter(call, parameter) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError) as info:
        call()
    assert isinstance(info.value, prp3.InvalidParameterError)
    assert info.value.parameter == parameter


def test_oversized_request_is_refused() -> None:
    big = np.broadcast_to(np.float64(0.0), (prp3._core.MAX_SAMPLES + 1,))
    with pytest.raises(prp3.InvalidParameterError, match="at most"):
        prp3.paper.gate_path().sample(big)
