"""Input normalisation shared by the wrappers: every array crosses into Rust as a
C-contiguous float64 array, and a bad shape is a ValueError that names the parameter."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidParameterError

FloatArray = NDArray[np.float64]


def _invalid(name: str, value: Any, allowed: str) -> InvalidParameterError:
    err = InvalidParameterError(f"invalid {name} = {value}: allowed {allowed}")
    err.parameter, err.value, err.allowed = name, str(value), allowed
    return err


def vector(name: str, value: ArrayLike) -> tuple[FloatArray, bool]:
    """A 1-D float64 array and whether the input was a scalar."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise _invalid(name, type(value).__name__, "a real number or 1-D array of them") from exc
    if a.ndim > 1:
        raise _invalid(name, f"an array of shape {a.shape}", "a scalar or a 1-D array")
    return np.ascontiguousarray(a.reshape(-1)), a.ndim == 0


def rows(name: str, value: ArrayLike, cols: int) -> tuple[FloatArray, bool]:
    """An (N, cols) float64 array and whether the input was a single row."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise _invalid(name, type(value).__name__, f"an array of shape (N, {cols})") from exc
    single = a.ndim == 1
    if single:
        a = a.reshape(1, -1)
    if a.ndim != 2 or a.shape[1] != cols:
        raise _invalid(name, f"an array of shape {np.shape(value)}", f"shape ({cols},) or (N, {cols})")
    return np.ascontiguousarray(a), single


def point(name: str, value: ArrayLike) -> tuple[float, float, float]:
    """A 3-D point as a tuple of floats (mm)."""
    a, single = rows(name, value, 3)
    if not single:
        raise _invalid(name, f"an array of shape {np.shape(value)}", "a point (x, y, z) in mm")
    return float(a[0, 0]), float(a[0, 1]), float(a[0, 2])


def triple(name: str, value: ArrayLike) -> tuple[float, float, float]:
    """A scalar broadcast to three values, or three values."""
    a = np.asarray(value, dtype=np.float64)
    if a.ndim == 0:
        v = float(a)
        return v, v, v
    return point(name, a)


def integer(name: str, value: Any, low: int, high: int) -> int:
    """``value`` as an int in [low, high] (bool is not an integer here)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise _invalid(name, repr(value), f"an integer in [{low}, {high}]")
    v = int(value)
    if not low <= v <= high:
        raise _invalid(name, v, f"an integer in [{low}, {high}]")
    return v
