"""Exceptions raised by prp3.

Every error of the Rust core arrives as one of these classes. Those about bad input also
subclass :class:`ValueError`, so ``except ValueError`` keeps working.
"""

from __future__ import annotations

__all__ = [
    "DivergenceError",
    "InternalError",
    "InvalidParameterError",
    "ParseError",
    "Prp3Error",
    "UnreachablePoseError",
    "UnstableLoopError",
]


class Prp3Error(Exception):
    """Base class of every prp3 error."""


class InvalidParameterError(Prp3Error, ValueError):
    """A parameter outside its allowed range.

    Attributes ``parameter`` (its name), ``value`` and ``allowed`` (the range, in words).
    """

    parameter: str
    value: str
    allowed: str


class UnreachablePoseError(Prp3Error, ValueError):
    """A pose the robot cannot reach.

    Attributes ``leg`` (1-based), ``index`` (sample), ``time`` (s or None), ``excess``
    (how far out of reach, mm) and ``detail``.
    """

    leg: int
    index: int
    time: float | None
    excess: float
    detail: str


class UnstableLoopError(Prp3Error, ValueError):
    """A control loop whose linearisation is unstable for the chosen step.

    Attribute ``max_stable_step`` (s, or None when no step is stable).
    """

    max_stable_step: float | None


class DivergenceError(Prp3Error, ArithmeticError):
    """A simulation whose state became non-finite or left its bound; ``time`` in s."""

    time: float


class ParseError(Prp3Error, ValueError):
    """A malformed input file; ``line`` is the 1-based line number."""

    line: int


class InternalError(Prp3Error, RuntimeError):
    """A fault inside prp3 (a bug: please report it), such as a panic caught at the boundary."""
