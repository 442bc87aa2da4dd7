"""Fuzzy inference systems (paper section 3): Mamdani and Takagi–Sugeno, evaluated in the
Rust core over whole arrays, a precomputed lookup :class:`Surface`, MATLAB ``.fis`` and
IEC 61131-7 FCL files.

Numerics: the default resolution ``"exact"`` computes the Mamdani centroid of gaussian
output sets of one σ in closed form (erf) and every other centroid or bisector by adaptive
quadrature to 1e-10 of the output universe — no sampling error. ``resolution=101`` is
MATLAB's discrete defuzzification on 101 points (its default), for comparisons. Inputs
outside their universe are clipped to it (``out_of_range="saturate"``) unless
``out_of_range="raw"`` (MATLAB after its warning). When no rule fires an output is the
middle of its universe, never NaN.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from .._arrays import FloatArray, _invalid, _what, number, real
from .._files import MAX_TEXT_BYTES, read_at_most
from ..errors import InvalidParameterError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["Fis", "Set", "Surface", "Variable", "load"]


@dataclass(frozen=True)
class Set:
    """A named fuzzy set: MATLAB type (``"gaussmf"``, ``"trimf"``, ...) and parameters in
    MATLAB's order, in the variable's units."""

    name: str
    type: str
    params: tuple[float, ...]


@dataclass(frozen=True)
class Variable:
    """An input or output variable: ``name``, universe ``range`` (lo, hi) in its units,
    and its ``sets``."""

    name: str
    range: tuple[float, float]
    sets: tuple[Set, ...]


def _rows(name: str, value: ArrayLike, cols: int) -> tuple[FloatArray, bool]:
    a = real(name, value, f"an array of shape (N, {cols})")
    single = a.ndim <= 1
    if a.ndim == 0 and cols == 1:
        a = a.reshape(1, 1)
    elif single:
        a = a.reshape(1, -1)
    if a.ndim != 2 or a.shape[1] != cols:
        raise _invalid(name, f"an array of shape {np.shape(value)}", f"shape ({cols},) or (N, {cols})")
    return np.ascontiguousarray(a).reshape(-1), single


_VARIABLE = "(name, (lo, hi), [(set, type, params), ...])"
_RULE = "(antecedent, consequent, weight, and)"


def _variables(name: str, variables: Any) -> list[tuple[str, tuple[float, float], list[Any]]]:
    """``Fis.build``'s variables as the core takes them; a malformed one is named by its
    index (``inputs[1]``), a bad number by its place in it."""
    out = []
    for i, v in enumerate(variables):
        at = f"{name}[{i}]"
        try:
            var, (lo, hi), sets = v
            parts = []
            for j, (set_name, kind, params) in enumerate(sets):
                ps = real(f"{at} set {j} params", params, "a list of reals").reshape(-1)
                parts.append((str(set_name), str(kind), [float(p) for p in ps]))
            out.append((str(var), (number(f"{at} range", lo), number(f"{at} range", hi)), parts))
        except InvalidParameterError:
            raise
        except (TypeError, ValueError) as exc:
            raise _invalid(at, _what(v), _VARIABLE) from exc
    return out


def _rules(rules: Any) -> list[tuple[list[int], list[int], float, bool]]:
    """``Fis.build``'s rules as the core takes them; a malformed one is named by its index."""
    out = []
    for i, rule in enumerate(rules):
        try:
            ant, con, weight, conj = rule
            ints = [real(f"rules[{i}]", x, "integers").reshape(-1) for x in (ant, con)]
            if any(np.any(x != np.round(x)) for x in ints):
                raise ValueError("set numbers are integers")
            ants, cons = ([int(a) for a in x] for x in ints)
            out.append((ants, cons, number(f"rules[{i}] weight", weight), bool(conj)))
        except InvalidParameterError:
            raise
        except (TypeError, ValueError) as exc:
            raise _invalid(f"rules[{i}]", _what(rule), _RULE) from exc
    return out


class Fis:
    """A validated fuzzy inference system.

    Build one with :meth:`Fis.build` (plain Python parts), :func:`load` (a ``.fis`` file)
    or :func:`prp3.paper.fis` (the paper's system). Immutable; :meth:`with_options` makes
    a copy with another resolution or input policy.
    """

    _core_fis: _core.Fis

    def __init__(self, fis_text: str) -> None:
        self._core_fis = _core.Fis(fis_text)

    @classmethod
    def _wrap(cls, core: _core.Fis) -> Fis:
        obj = cls.__new__(cls)
        obj._core_fis = core
        return obj

    @classmethod
    def build(
        cls,
        inputs: list[tuple[str, tuple[float, float], list[tuple[str, str, list[float]]]]],
        outputs: list[tuple[str, tuple[float, float], list[tuple[str, str, list[float]]]]],
        rules: list[tuple[list[int], list[int], float, bool]],
        *,
        name: str = "fis",
        kind: str = "mamdani",
        and_method: str | None = None,
        or_method: str | None = None,
        implication: str = "min",
        aggregation: str = "max",
        defuzz: str | None = None,
        resolution: str | int = "exact",
        out_of_range: str = "saturate",
    ) -> Fis:
        """Build a system from plain parts.

        Parameters
        ----------
        inputs, outputs : list of (name, (lo, hi), [(set, type, params), ...])
            Variables with their universe (in their own units) and sets; ``type`` is
            MATLAB's (``gaussmf [σ c]``, ``gauss2mf [σ1 c1 σ2 c2]``, ``trimf [a b c]``,
            ``trapmf [a b c d]``, ``gbellmf [a b c]``, ``sigmf [a c]``; Sugeno outputs
            ``constant [z]`` or ``linear [a1 … an c]``).
        rules : list of (antecedent, consequent, weight, and)
            MATLAB numbering: ``antecedent[i]`` is the 1-based set of input i (0 unused,
            −k NOT set k); ``consequent[j]`` the 1-based set of output j (0 unset);
            weight in [0, 1]; ``and`` True joins antecedents by AND, False by OR.
        kind : {"mamdani", "sugeno"}
        and_method : {"min", "prod"}, default "min" (Mamdani) / "prod" (Sugeno)
        or_method : {"max", "probor"}, default "max" / "probor"
        implication : {"min", "prod"}
        aggregation : {"max", "sum", "probor"}
        defuzz : {"centroid", "bisector", "mom", "som", "lom"} or {"wtaver", "wtsum"}
        resolution : "exact" or int
            Output integration: exact, or MATLAB's discrete sum on that many points.
        out_of_range : {"saturate", "raw"}
        """
        sugeno = kind == "sugeno"
        methods = (
            and_method or ("prod" if sugeno else "min"),
            or_method or ("probor" if sugeno else "max"),
            implication,
            aggregation,
            defuzz or ("wtaver" if sugeno else "centroid"),
        )
        return cls._wrap(
            _core.Fis.build(
                name,
                kind,
                methods,
                str(resolution),
                out_of_range,
                _variables("inputs", inputs),
                _variables("outputs", outputs),
                _rules(rules),
            )
        )

    def _parts(self) -> tuple[Any, ...]:
        return self._core_fis.parts()

    @property
    def name(self) -> str:
        """The system's name."""
        return str(self._parts()[0])

    @property
    def kind(self) -> str:
        """``"mamdani"`` or ``"sugeno"``."""
        return str(self._parts()[1])

    @property
    def methods(self) -> dict[str, str]:
        """AND, OR, implication, aggregation and defuzzification method names."""
        keys = ("and_method", "or_method", "implication", "aggregation", "defuzz")
        return dict(zip(keys, self._parts()[2], strict=True))

    @property
    def resolution(self) -> str | int:
        """``"exact"`` or the number of output points."""
        r = self._parts()[3]
        return "exact" if r == "exact" else int(r)

    @property
    def out_of_range(self) -> str:
        """``"saturate"`` or ``"raw"``."""
        return str(self._parts()[4])

    @staticmethod
    def _vars(vs: list[Any]) -> tuple[Variable, ...]:
        return tuple(Variable(n, (r[0], r[1]), tuple(Set(s, t, tuple(p)) for s, t, p in sets)) for n, r, sets in vs)

    @property
    def inputs(self) -> tuple[Variable, ...]:
        """The input variables."""
        return self._vars(self._parts()[5])

    @property
    def outputs(self) -> tuple[Variable, ...]:
        """The output variables."""
        return self._vars(self._parts()[6])

    @property
    def rules(self) -> list[tuple[list[int], list[int], float, bool]]:
        """The rules as (antecedent, consequent, weight, and), MATLAB numbering."""
        return list(self._parts()[7])

    def evaluate(self, inputs: ArrayLike) -> FloatArray:
        """Crisp outputs at crisp inputs.

        Parameters
        ----------
        inputs : array_like, shape (N, n_inputs) or (n_inputs,)
            One row per evaluation, each input in its universe's units (for the paper's
            system the columns are E and EC, dimensionless on [−6, 6]).

        Returns
        -------
        ndarray, shape (N, n_outputs) (or (n_outputs,) for one row)
            For the paper's system (ΔK_P, ΔK_I) on [−60, 60].
        """
        flat, single = _rows("inputs", inputs, self._core_fis.n_inputs)
        out = self._core_fis.evaluate(flat)
        return out[0] if single else out

    def membership(self, variable: str, x: ArrayLike) -> FloatArray:
        """Memberships of every set of the variable named ``variable`` at ``x`` (its
        units): shape (n_sets, N)."""
        xs = np.ascontiguousarray(real("x", x, "a real number or an array of them").reshape(-1))
        for output, vs in ((False, self.inputs), (True, self.outputs)):
            for i, v in enumerate(vs):
                if v.name == variable:
                    return self._core_fis.membership(output, i, xs)
        names = [v.name for v in self.inputs + self.outputs]
        raise _invalid("variable", repr(variable), f"one of {names}")

    def with_options(self, *, resolution: str | int | None = None, out_of_range: str | None = None) -> Fis:
        """A copy with another ``resolution`` (``"exact"`` or output points) and/or
        ``out_of_range`` policy (``"saturate"`` or ``"raw"``)."""
        r = self.resolution if resolution is None else resolution
        o = self.out_of_range if out_of_range is None else out_of_range
        return Fis._wrap(self._core_fis.with_options(str(r), o))

    def surface(self, resolution: int | tuple[int, int] | None = None, method: str = "bilinear") -> Surface:
        """Tabulate a two-input system for O(1) lookup.

        Parameters
        ----------
        resolution : int or (nx, ny), optional
            Grid points per input (default ``prp3._core.DEFAULT_SURFACE_SIDE``).
        method : {"bilinear", "bicubic"}

        Returns
        -------
        Surface
            With ``max_error`` measured against this system's exact inference.
        """
        if resolution is None:
            resolution = int(_core.DEFAULT_SURFACE_SIDE)
        nx, ny = (resolution, resolution) if isinstance(resolution, int) else resolution
        return Surface._wrap(self._core_fis.surface(int(nx), int(ny), method))

    def to_fis(self) -> str:
        """MATLAB ``.fis`` text."""
        return self._core_fis.to_fis_text()

    def to_fcl(self) -> str:
        """IEC 61131-7 FCL text (function terms as in jFuzzyLogic/fuzzylite)."""
        return self._core_fis.to_fcl_text()

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the system to ``path``: FCL for a ``.fcl`` extension, MATLAB ``.fis``
        text otherwise."""
        p = Path(path)
        text = self.to_fcl() if p.suffix.lower() == ".fcl" else self.to_fis()
        p.write_text(text, encoding="utf-8")

    def plot(self, kind: str = "membership", **kwargs: Any) -> Figure:
        """``kind="membership"`` (paper Fig. 8) or ``"surface"`` (Fig. 9). Needs matplotlib."""
        from ..plot.fuzzy import membership_figure, surface_figure

        if kind == "membership":
            return membership_figure(self, **kwargs)
        if kind == "surface":
            return surface_figure(self, **kwargs)
        raise _invalid("kind", repr(kind), "'membership' or 'surface'")

    def __reduce__(self) -> tuple[Any, ...]:
        return (Fis, (self.to_fis(),))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Fis) and self._parts() == other._parts()

    def __hash__(self) -> int:
        return hash(self.to_fis())

    def __repr__(self) -> str:
        return (
            f"Fis(name={self.name!r}, kind={self.kind!r}, inputs={[v.name for v in self.inputs]},"
            f" outputs={[v.name for v in self.outputs]}, rules={len(self.rules)},"
            f" resolution={self.resolution!r})"
        )


class Surface:
    """A two-input system tabulated on a grid, evaluated by interpolation in O(1).

    Inputs are clipped to the grid. ``max_error`` is, per output, the largest
    |surface − exact inference| measured at every cell centre and edge midpoint of the grid
    and on a finer 8 × 8 grid in the cells around each output's 32 worst midpoints, in the
    output's units. It is a measured maximum, not a proven bound: on the paper's system a
    random probe of 4·10⁵ points found at most 1.05× the reported value.
    """

    _core_surface: _core.Surface

    @classmethod
    def _wrap(cls, core: _core.Surface) -> Surface:
        obj = cls.__new__(cls)
        obj._core_surface = core
        return obj

    @property
    def max_error(self) -> FloatArray:
        """Per output, the measured maximum interpolation error (output units)."""
        return np.array(self._core_surface.max_error)

    @property
    def shape(self) -> tuple[int, int, int]:
        """(nx, ny, n_outputs)."""
        return self._core_surface.shape

    @property
    def method(self) -> str:
        """``"bilinear"`` or ``"bicubic"``."""
        return self._core_surface.method

    @property
    def x_range(self) -> tuple[float, float]:
        """Universe of input 1."""
        return self._core_surface.x_range

    @property
    def y_range(self) -> tuple[float, float]:
        """Universe of input 2."""
        return self._core_surface.y_range

    @property
    def values(self) -> FloatArray:
        """Node values, shape (ny, nx, n_outputs)."""
        nx, ny, no = self.shape
        return np.array(self._core_surface.values).reshape(ny, nx, no)

    def evaluate(self, inputs: ArrayLike) -> FloatArray:
        """Interpolated outputs at ``inputs`` of shape (N, 2) (or (2,)): (N, n_outputs)."""
        flat, single = _rows("inputs", inputs, 2)
        out = self._core_surface.evaluate(flat)
        return out[0] if single else out

    def to_dict(self) -> dict[str, Any]:
        """Plain parts (arrays and numbers) that :meth:`from_dict` rebuilds."""
        nx, ny, no = self.shape
        return {
            "x_range": np.array(self.x_range),
            "y_range": np.array(self.y_range),
            "method": self.method,
            "values": self.values,
            "max_error": self.max_error,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Surface:
        """Rebuild from :meth:`to_dict` parts."""
        v = real("values", d["values"], "an array of shape (ny, nx, n_outputs)")
        if v.ndim != 3:
            raise _invalid("values", f"an array of shape {v.shape}", "shape (ny, nx, n_outputs)")
        ny, nx, no = v.shape
        xr, yr = d["x_range"], d["y_range"]
        return cls._wrap(
            _core.Surface(
                (number("x_range[0]", xr[0]), number("x_range[1]", xr[1])),
                (number("y_range[0]", yr[0]), number("y_range[1]", yr[1])),
                nx,
                ny,
                no,
                str(d["method"]),
                [float(x) for x in v.reshape(-1)],
                [float(e) for e in real("max_error", d["max_error"], "one error per output").reshape(-1)],
            )
        )

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write to ``path`` as a numpy ``.npz`` archive."""
        with open(path, "wb") as fh:
            np.savez(fh, **self.to_dict())

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Surface:
        """Read a surface written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as z:
            return cls.from_dict({k: z[k] for k in z.files} | {"method": str(z["method"])})

    def __reduce__(self) -> tuple[Any, ...]:
        return (_surface_from_dict, (self.to_dict(),))

    def __repr__(self) -> str:
        nx, ny, no = self.shape
        return f"Surface({nx}×{ny}, outputs={no}, method={self.method!r}, max_error={list(self.max_error)})"


def _surface_from_dict(d: dict[str, Any]) -> Surface:
    return Surface.from_dict(d)


def load(path: str | os.PathLike[str]) -> Fis:
    """Read a fuzzy system from ``path``: MATLAB ``.fis`` (extension ``.fis`` or a
    ``[System]`` section) or IEC 61131-7 FCL (extension ``.fcl`` or ``FUNCTION_BLOCK``).
    Errors are :class:`prp3.errors.ParseError` with ``line``."""
    p = Path(path)
    data = read_at_most(p)
    if len(data) > MAX_TEXT_BYTES:
        raise _invalid("path", str(p), "a file of at most 16 MiB")
    text = data.decode("utf-8", errors="replace")
    ext = p.suffix.lower()
    head = text.lstrip()[:200].upper()
    if ext == ".fis" or "[SYSTEM]" in head:
        return Fis._wrap(_core.Fis.from_fis_text(text))
    if ext == ".fcl" or "FUNCTION_BLOCK" in head:
        return Fis._wrap(_core.Fis.from_fcl_text(text))
    raise _invalid("path", str(p), "a .fis or .fcl file (by extension, a [System] section or FUNCTION_BLOCK)")
