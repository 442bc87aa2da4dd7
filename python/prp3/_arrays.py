"""Input normalisation shared by the wrappers: every array crosses into Rust as a
C-contiguous float64 array, and a bad shape is a ValueError that names the parameter."""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from .errors import InvalidParameterError

FloatArray = NDArray[np.float64]

#: The most rows (samples, poses, evaluations) one call takes: the core's cap.
MAX_ROWS = int(_core.MAX_SAMPLES)


def _invalid(name: str, value: Any, allowed: str) -> InvalidParameterError:
    err = InvalidParameterError(f"invalid {name} = {value}: allowed {allowed}")
    err.parameter, err.value, err.allowed = name, str(value), allowed
    return err


def _what(value: Any) -> str:
    """A short description of a value that is not what was asked for."""
    if value is None or isinstance(value, (int, float, np.integer, np.floating)):
        return repr(value)
    if isinstance(value, (str, bytes)):
        text = repr(value)
        return text if len(text) <= 40 else text[:37] + "..."
    if isinstance(value, (bool, np.bool_, complex, np.complexfloating)):
        return repr(value)
    noun = "an array" if isinstance(value, np.ndarray) else f"a {type(value).__name__}"
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):
        return f"{noun} numpy cannot read as an array"
    kind = {"c": "complex numbers", "U": "strings", "S": "bytes", "b": "booleans", "O": "objects"}
    if a.dtype.kind in kind:
        return f"{noun} of {kind[a.dtype.kind]}"
    return f"{noun} of shape {a.shape}"


# numpy kinds read as real numbers: floats, integers, and objects that convert to float.
_REAL_KINDS = "fiuO"


def shape_of(name: str, value: Any) -> tuple[int, ...]:
    """``value``'s shape without copying it (an array's, or numpy's reading of a list)."""
    shape = getattr(value, "shape", None)
    if isinstance(shape, tuple) and all(isinstance(n, (int, np.integer)) for n in shape):
        return tuple(int(n) for n in shape)
    try:
        return tuple(np.shape(value))
    except (TypeError, ValueError) as exc:
        raise _invalid(name, _what(value), "a real number or an array of them") from exc


def capped(name: str, value: Any, lead: int = 1, cap: int = MAX_ROWS) -> tuple[int, ...]:
    """``value``'s shape, refused when its first ``lead`` axes hold more than ``cap`` rows:
    checked on the shape, before any copy (a broadcast view can stand for terabytes)."""
    shape = shape_of(name, value)
    count = math.prod(shape[:lead])
    if count > cap:
        raise _invalid(name, f"an array of shape {shape} ({count} rows)", f"at most {cap} rows per call")
    return shape


def finite(name: str, a: FloatArray) -> FloatArray:
    """``a`` unchanged when every entry is finite; else the first bad entry is named."""
    bad = ~np.isfinite(a)
    if bad.any():
        at = np.unravel_index(int(np.argmax(bad)), a.shape)
        where = "".join(f"[{i}]" for i in at)
        raise _invalid(f"{name}{where}", float(a[at]), "a finite number")
    return a


def text(name: str, value: Any, choices: tuple[str, ...] | None = None) -> str:
    """``value`` as a str (one of ``choices`` when given); anything else is named."""
    allowed = "a string" if choices is None else " or ".join(repr(c) for c in choices)
    if not isinstance(value, str) or (choices is not None and value not in choices):
        raise _invalid(name, _what(value) if not isinstance(value, str) else repr(value), allowed)
    return value


def real(name: str, value: Any, allowed: str) -> FloatArray:
    """``value`` as a float64 array of any shape. Strings, booleans, complex numbers and
    anything else numpy does not read as reals raise :class:`InvalidParameterError`
    naming ``name`` (numpy would cast a complex array with only a warning, dropping the
    imaginary part). Values are not range-checked here: the core does that."""
    if value is None:
        raise _invalid(name, "None", allowed)
    try:
        raw = np.asarray(value)
        if raw.dtype.kind not in _REAL_KINDS:
            raise TypeError(raw.dtype)
        # numpy reads None inside a list of numbers as NaN, silently.
        if raw.dtype.kind == "O" and any(x is None for x in raw.flat):
            raise TypeError("None")
        return np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise _invalid(name, _what(value), allowed) from exc


def number(name: str, value: Any) -> float:
    """``value`` as a float: a real scalar (NaN and ±inf pass; the core checks ranges)."""
    a = real(name, value, "a real number")
    if a.ndim != 0:
        raise _invalid(name, f"an array of shape {a.shape}", "a real number")
    return float(a)


def values(name: str, value: ArrayLike, count: int, allowed: str) -> tuple[float, ...]:
    """Exactly ``count`` real numbers (any array shape holding that many), as floats."""
    a = real(name, value, allowed).reshape(-1)
    if a.shape != (count,):
        raise _invalid(name, f"an array of shape {np.shape(value)}", allowed)
    return tuple(float(x) for x in a)


def vector(name: str, value: ArrayLike, finite_only: bool = False) -> tuple[FloatArray, bool]:
    """A 1-D float64 array and whether the input was a scalar; at most :data:`MAX_ROWS`
    entries (checked on the shape first), all finite when ``finite_only``."""
    capped(name, value)
    a = real(name, value, "a real number or 1-D array of them")
    if a.ndim > 1:
        raise _invalid(name, f"an array of shape {a.shape}", "a scalar or a 1-D array")
    out = np.ascontiguousarray(a.reshape(-1))
    return (finite(name, out) if finite_only else out), a.ndim == 0


def rows(name: str, value: ArrayLike, cols: int) -> tuple[FloatArray, bool]:
    """An (N, cols) float64 array and whether the input was a single row (at most
    :data:`MAX_ROWS` rows, checked on the shape before any copy)."""
    shape = shape_of(name, value)
    capped(name, value, lead=max(len(shape) - 1, 0))
    if math.prod(shape) > MAX_ROWS * cols:  # one long row would be copied too
        raise _invalid(name, f"an array of shape {shape}", f"at most {MAX_ROWS} rows of {cols} per call")
    a = real(name, value, f"an array of shape (N, {cols})")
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
    a = real(name, value, "a real number or three of them")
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
