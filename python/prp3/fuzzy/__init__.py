"""Fuzzy inference systems (paper section 3): Mamdani and Takagi–Sugeno, evaluated in the
Rust core over whole arrays (all cores for large batches), a precomputed lookup
:class:`Surface`, and the files of MATLAB (``.fis``), FCL (IEC 61131-7, jFuzzyLogic's and
fuzzylite's dialects) and fuzzylite's FLL, read by :func:`load` and written by
:meth:`Fis.save` by extension (``docs/fuzzy-files.md`` says what each format can hold).

Numerics: the default resolution ``"exact"`` defuzzifies without sampling (closed forms
per piece of the aggregated set, Gauss–Kronrod where there is none, to ~1e-12 of the
range). ``resolution=101`` is MATLAB's discrete defuzzification on 101 points, ends
included (its default); ``resolution=200, sampling="midpoint"`` is fuzzylite's, on the
midpoints of 200 bins. Inputs outside their universe are clipped to it
(``out_of_range="saturate"``) unless ``out_of_range="raw"`` (MATLAB after its warning).
When no rule fires an output follows ``no_rule_fired``: ``"middle"`` of its range
(MATLAB's, the default for ``.fis`` and for systems built here), a value (a file's
``DEFAULT``), or ``"nan"``.
"""

from __future__ import annotations

import math
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from .._arrays import (
    MAX_ROWS,
    FloatArray,
    _invalid,
    _what,
    capped,
    integer,
    number,
    real,
    shape_of,
    text,
    values,
    vector,
)
from .._files import input_file, output_file, read_text
from ..errors import InvalidParameterError, ParseError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["FORMATS", "Fis", "Set", "Surface", "Variable", "load", "surface_cache_dir"]

#: The file formats, by extension.
FORMATS = ("fis", "fcl", "fll")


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


def surface_cache_dir() -> Path | None:
    """The directory of the lookup surfaces' disk cache.

    Returns
    -------
    pathlib.Path or None
        ``PRP3_CACHE_DIR`` when set, else the user cache directory (``platformdirs``'s
        ``user_cache_dir("prp3")``: ``~/.cache/prp3`` on Linux); None under
        ``PRP3_NO_CACHE``.
    """
    d = _core.surface_cache_dir()
    return None if d is None else Path(d)


def _rows(name: str, value: ArrayLike, cols: int) -> tuple[FloatArray, bool]:
    # The size cap on the shape, before numpy copies anything (a broadcast view can
    # stand for terabytes).
    shape = capped(name, value, lead=max(len(shape_of(name, value)) - 1, 1))
    if math.prod(shape) > MAX_ROWS * cols:
        raise _invalid(name, f"an array of shape {shape}", f"at most {MAX_ROWS} rows of {cols} per call")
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
    if not isinstance(variables, (list, tuple)):
        raise _invalid(name, _what(variables), f"a list of {_VARIABLE}")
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
    if not isinstance(rules, (list, tuple)):
        raise _invalid("rules", _what(rules), f"a list of {_RULE}")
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


def _resolution(value: Any) -> str:
    """``resolution`` as the core takes it: "exact" or a point count."""
    if isinstance(value, str):
        return text("resolution", value, ("exact",))
    return str(integer("resolution", value, 1, 1_000_000))


def _no_rule_fired(value: Any, n_outputs: int) -> list[str]:
    """``no_rule_fired`` (one policy, or one per output) as the core's strings."""
    values = list(value) if isinstance(value, (list, tuple)) else [value] * n_outputs
    out = []
    for v in values:
        if isinstance(v, str):
            out.append(v)
        else:
            out.append(repr(number("no_rule_fired", v)))
    return out


#: The core's largest surface side (``fuzzy::MAX_SURFACE_SIDE``), grid points per input.
MAX_SURFACE_SIDE = 4001


def _grid(resolution: Any) -> tuple[int, int]:
    """``Fis.surface``'s ``resolution`` (None, an int, or (nx, ny)) as two point counts;
    the core checks them against its cap."""
    if resolution is None:
        side = int(_core.DEFAULT_SURFACE_SIDE)
        return side, side
    if isinstance(resolution, (tuple, list)) and len(resolution) == 2:
        nx = integer("resolution[0]", resolution[0], 2, MAX_SURFACE_SIDE)
        return nx, integer("resolution[1]", resolution[1], 2, MAX_SURFACE_SIDE)
    if isinstance(resolution, (tuple, list)):
        raise _invalid("resolution", _what(resolution), "an int or (nx, ny)")
    side = integer("resolution", resolution, 2, MAX_SURFACE_SIDE)
    return side, side


def _fis_from_parts(parts: tuple[Any, ...]) -> Fis:
    return Fis._wrap(_core.Fis.build(*parts))


class Fis:
    """A validated fuzzy inference system.

    Build one with :meth:`Fis.build` (plain Python parts), :func:`load` (a ``.fis`` file)
    or :func:`prp3.paper.fis` (the paper's system). Immutable; :meth:`with_options` makes
    a copy with another resolution or input policy.
    """

    _core_fis: _core.Fis

    def __init__(self, fis_text: str) -> None:
        self._core_fis = _core.Fis(text("fis_text", fis_text))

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
        sampling: str = "points",
        out_of_range: str = "saturate",
        no_rule_fired: str | float | list[str | float] = "middle",
    ) -> Fis:
        """Build a system from plain parts.

        Parameters
        ----------
        inputs, outputs : list of (name, (lo, hi), [(set, type, params), ...])
            Variables with their universe (in their own units) and sets; ``type`` is
            MATLAB's with MATLAB's parameter order (``trimf [a b c]``, ``trapmf [a b c d]``,
            ``gaussmf [σ c]``, ``gauss2mf [σ1 c1 σ2 c2]``, ``gbellmf [a b c]``,
            ``sigmf [a c]``, ``dsigmf``/``psigmf [a1 c1 a2 c2]``, ``smf``/``zmf [a b]``,
            ``pimf [a b c d]``), or fuzzylite's in its order (``ramp``/``rectangle
            [start end]``, ``cosine``/``spike [centre width]``, ``concave [inflection
            end]``, ``discrete [x1 y1 x2 y2 …]``); Sugeno outputs ``constant [z]`` or
            ``linear [a1 … an c]``. Names must be unique (variables overall, sets per
            variable).
        rules : list of (antecedent, consequent, weight, and)
            MATLAB numbering: ``antecedent[i]`` is the 1-based set of input i (0 unused,
            −k NOT set k); ``consequent[j]`` the 1-based set of output j (0 unset);
            weight in [0, 1]; ``and`` True joins antecedents by AND, False by OR.
        kind : {"mamdani", "sugeno"}
        and_method : {"min", "prod", "bounded_difference", "einstein_product", "hamacher_product"}
            Default "min" (Mamdani) / "prod" (Sugeno).
        or_method : {"max", "probor", "bounded_sum", "einstein_sum", "hamacher_sum"}
            Default "max" / "probor".
        implication : {"min", "prod", "bounded_difference", "einstein_product", "hamacher_product"}
        aggregation : {"max", "sum", "probor", "bounded_sum", "einstein_sum", "hamacher_sum"}
        defuzz : {"centroid", "bisector", "mom", "som", "lom"} or {"wtaver", "wtsum"}
        resolution : "exact" or int
            Output integration: exact, or sampled on that many points.
        sampling : {"points", "midpoint"}
            With an integer resolution: MATLAB's points (ends included) or fuzzylite's
            bin midpoints.
        out_of_range : {"saturate", "raw"}
        no_rule_fired : "middle", "nan", a number, or one of these per output
            An output's value when no rule fires for it.

        Raises
        ------
        InvalidParameterError
            Naming the item (variable, set, rule) and what is allowed.
        """
        sugeno = kind == "sugeno"
        methods = (
            and_method or ("prod" if sugeno else "min"),
            or_method or ("probor" if sugeno else "max"),
            implication,
            aggregation,
            defuzz or ("wtaver" if sugeno else "centroid"),
        )
        outs = _variables("outputs", outputs)
        return cls._wrap(
            _core.Fis.build(
                str(name),
                str(kind),
                tuple(str(m) for m in methods),  # type: ignore[arg-type]
                _resolution(resolution),
                str(sampling),
                str(out_of_range),
                _no_rule_fired(no_rule_fired, len(outs)),
                _variables("inputs", inputs),
                outs,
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
    def sampling(self) -> str:
        """``"points"`` (MATLAB's) or ``"midpoint"`` (fuzzylite's), for an integer resolution."""
        return str(self._parts()[4])

    @property
    def out_of_range(self) -> str:
        """``"saturate"`` or ``"raw"``."""
        return str(self._parts()[5])

    @property
    def no_rule_fired(self) -> list[str | float]:
        """Per output, its value when no rule fires: ``"middle"``, ``"nan"`` or a number."""
        return [v if v in ("middle", "nan") else float(v) for v in self._parts()[6]]

    @staticmethod
    def _vars(vs: list[Any]) -> tuple[Variable, ...]:
        return tuple(Variable(n, (r[0], r[1]), tuple(Set(s, t, tuple(p)) for s, t, p in sets)) for n, r, sets in vs)

    @property
    def inputs(self) -> tuple[Variable, ...]:
        """The input variables."""
        return self._vars(self._parts()[7])

    @property
    def outputs(self) -> tuple[Variable, ...]:
        """The output variables."""
        return self._vars(self._parts()[8])

    @property
    def rules(self) -> list[tuple[list[int], list[int], float, bool]]:
        """The rules as (antecedent, consequent, weight, and), MATLAB numbering."""
        return list(self._parts()[9])

    def evaluate(self, inputs: ArrayLike, *, threads: int = 0) -> FloatArray:
        """Crisp outputs at crisp inputs.

        Parameters
        ----------
        inputs : array_like, shape (N, n_inputs) or (n_inputs,)
            One row per evaluation, each input in its universe's units (for the paper's
            system the columns are E and EC, dimensionless on [−6, 6]).

        threads : int, default 0
            Threads for batches of 10⁴ rows or more (0: all cores). Every row is
            evaluated alone: the result has the same bits for any thread count.

        Returns
        -------
        ndarray, shape (N, n_outputs) (or (n_outputs,) for one row)
            For the paper's system (ΔK_P, ΔK_I) on [−60, 60].

        Raises
        ------
        InvalidParameterError
            A non-finite input (naming the input and the row), a wrong shape, more than
            ``prp3._core.MAX_SAMPLES`` rows.
        """
        n = integer("threads", threads, 0, 1024)
        flat, single = _rows("inputs", inputs, self._core_fis.n_inputs)
        out = self._core_fis.evaluate(flat, n)
        return out[0] if single else out

    def membership(self, variable: str, x: ArrayLike) -> FloatArray:
        """Memberships of every set of the variable named ``variable`` at ``x`` (its
        units): shape (n_sets, N)."""
        variable = text("variable", variable)
        xs = vector("x", np.reshape(x, -1) if np.ndim(x) > 1 else x, finite_only=True)[0]
        for output, vs in ((False, self.inputs), (True, self.outputs)):
            for i, v in enumerate(vs):
                if v.name == variable:
                    return self._core_fis.membership(output, i, xs)
        names = [v.name for v in self.inputs + self.outputs]
        raise _invalid("variable", repr(variable), f"one of {names}")

    def with_options(
        self,
        *,
        resolution: str | int | None = None,
        sampling: str | None = None,
        out_of_range: str | None = None,
        no_rule_fired: str | float | list[str | float] | None = None,
    ) -> Fis:
        """A copy with other options, each as :meth:`build` takes it (``None`` keeps it).

        Parameters
        ----------
        resolution : "exact" or int, optional
        sampling : {"points", "midpoint"}, optional
        out_of_range : {"saturate", "raw"}, optional
        no_rule_fired : "middle", "nan", a number, or one per output, optional

        Returns
        -------
        Fis
        """
        r = self.resolution if resolution is None else resolution
        p = self._parts()
        d = p[6] if no_rule_fired is None else _no_rule_fired(no_rule_fired, len(p[8]))
        return Fis._wrap(
            self._core_fis.with_options(
                _resolution(r),
                self.sampling if sampling is None else text("sampling", sampling, ("points", "midpoint")),
                self.out_of_range if out_of_range is None else text("out_of_range", out_of_range, ("saturate", "raw")),
                list(d),
            )
        )

    def surface(
        self,
        resolution: int | tuple[int, int] | None = None,
        method: str = "bilinear",
        *,
        measure_error: bool = True,
        cache: bool = True,
    ) -> Surface:
        """Tabulate a two-input system for O(1) lookup, through the surface cache.

        A surface is cached per (system content, resolution, method, ``measure_error``):
        in memory for the process and on disk in the user cache directory
        (:func:`surface_cache_dir`; ``PRP3_CACHE_DIR`` moves it, ``PRP3_NO_CACHE=1`` turns
        both off). A cache file that does not match its key and checksum is rebuilt.

        Parameters
        ----------
        resolution : int or (nx, ny), optional
            Grid points per input (default ``prp3._core.DEFAULT_SURFACE_SIDE``).
        method : {"bilinear", "bicubic"}
            Interpolation between the nodes.
        measure_error : bool, default True
            Measure ``max_error`` against exact inference (three times the table's work
            on a cold cache); False leaves it NaN.
        cache : bool, default True
            False tabulates without reading or filling either cache (one-off systems,
            such as a tuner's candidates).

        Returns
        -------
        Surface
            With ``max_error`` measured against this system's exact inference, or NaN.
        """
        nx, ny = _grid(resolution)
        if not isinstance(measure_error, bool):
            raise _invalid("measure_error", _what(measure_error), "True or False")
        method = text("method", method, ("bilinear", "bicubic"))
        if not isinstance(cache, bool):
            raise _invalid("cache", _what(cache), "True or False")
        core, _source = self._core_fis.surface(nx, ny, method, measure_error, cache)
        return Surface._wrap(core)

    def to_fis(self) -> str:
        """MATLAB ``.fis`` text (fuzzylite's names for the sets and methods MATLAB lacks)."""
        return self._core_fis.write("fis")

    def to_fcl(self) -> str:
        """FCL text in fuzzylite's dialect, laid out as IEC 61131-7.

        Raises
        ------
        InvalidParameterError
            A name that is not an identifier, or a rule FCL cannot state.
        """
        return self._core_fis.write("fcl")

    def to_fll(self) -> str:
        """fuzzylite's FLL text.

        Raises
        ------
        InvalidParameterError
            A name that is not an identifier, or a rule FLL cannot state.
        """
        return self._core_fis.write("fll")

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the system to ``path`` in the format its extension names.

        Parameters
        ----------
        path : str or path-like
            Ending in ``.fis`` (MATLAB), ``.fcl`` (FCL) or ``.fll`` (fuzzylite).

        Raises
        ------
        InvalidParameterError
            Another extension, or what the format cannot express (a name, a rule).
        """
        p = output_file("path", path)
        ext = p.suffix.lower().lstrip(".")
        if ext not in FORMATS:
            raise _invalid("path", str(p), "a file name ending in .fis, .fcl or .fll")
        text = self._core_fis.write(ext)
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
        return (_fis_from_parts, (self._parts(),))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Fis) and self._parts() == other._parts()

    def __hash__(self) -> int:
        return hash(repr(self._parts()))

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
        """Rebuild from :meth:`to_dict` parts.

        Raises
        ------
        InvalidParameterError
            A missing key (named) or a malformed part.
        """
        if not isinstance(d, dict):
            raise _invalid("d", _what(d), "a dict of x_range, y_range, method, values, max_error")
        for key in ("x_range", "y_range", "method", "values", "max_error"):
            if key not in d:
                raise _invalid(key, "missing", "a key of Surface.to_dict()")
        v = real("values", d["values"], "an array of shape (ny, nx, n_outputs)")
        if v.ndim != 3:
            raise _invalid("values", f"an array of shape {v.shape}", "shape (ny, nx, n_outputs)")
        ny, nx, no = v.shape
        x0, x1 = values("x_range", d["x_range"], 2, "(lo, hi)")
        y0, y1 = values("y_range", d["y_range"], 2, "(lo, hi)")
        return cls._wrap(
            _core.Surface(
                (x0, x1),
                (y0, y1),
                nx,
                ny,
                no,
                text("method", str(d["method"]) if isinstance(d["method"], np.ndarray) else d["method"]),
                [float(x) for x in v.reshape(-1)],
                [float(e) for e in real("max_error", d["max_error"], "one error per output").reshape(-1)],
            )
        )

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write to ``path`` as a numpy ``.npz`` archive.

        Parameters
        ----------
        path : str or path-like
            A file in an existing, writable folder.
        """
        with open(output_file("path", path), "wb") as fh:
            np.savez(fh, **self.to_dict())

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Surface:
        """Read a surface written by :meth:`save`.

        Raises
        ------
        ParseError
            A file that is not such an archive (named, with what is wrong).
        InvalidParameterError
            An archive without a part :meth:`from_dict` needs.
        """
        p = input_file("path", path)
        try:
            parts = _npz_parts(p)
        except Exception as exc:  # noqa: BLE001 - zipfile and numpy raise a dozen kinds on a bad file
            if isinstance(exc, (FileNotFoundError, PermissionError)):
                raise
            # numpy's own message would suggest allow_pickle=True, unsafe on a user's file.
            why = "it holds pickled objects" if "pickle" in str(exc) else type(exc).__name__
            err = ParseError(f"{p}: not a surface archive written by Surface.save ({why})")
            err.line = 0
            raise err from None
        if "method" in parts:
            parts["method"] = str(parts["method"])
        return cls.from_dict(parts)

    def __reduce__(self) -> tuple[Any, ...]:
        return (_surface_from_dict, (self.to_dict(),))

    def __repr__(self) -> str:
        nx, ny, no = self.shape
        err = "[" + ", ".join(f"{float(e):.4g}" for e in self.max_error) + "]"
        return f"Surface({nx}×{ny}, outputs={no}, method={self.method!r}, max_error={err})"

    def to_pandas(self) -> Any:
        """The nodes in long form as a ``pandas.DataFrame``: columns ``x``, ``y`` (the two
        inputs) and ``output1, output2, ...``, one row per node; ``max_error``, ``method``
        and the ranges in ``attrs``. (:meth:`to_dict` gives the parts :meth:`from_dict`
        rebuilds.) Needs pandas."""
        from .._interop import frame

        nx, ny, no = self.shape
        xs = np.linspace(*self.x_range, nx)
        ys = np.linspace(*self.y_range, ny)
        xx, yy = np.meshgrid(xs, ys)
        v = self.values.reshape(ny * nx, no)
        cols = {"x": xx.reshape(-1), "y": yy.reshape(-1), **{f"output{k + 1}": v[:, k] for k in range(no)}}
        attrs = {"method": self.method, "max_error": [float(e) for e in self.max_error]}
        return frame("Surface", cols, attrs={**attrs, "x_range": self.x_range, "y_range": self.y_range})


#: The most bytes one part of a surface archive may declare (a 4001² grid of 8 outputs).
MAX_SURFACE_PART_BYTES = MAX_SURFACE_SIDE**2 * 8 * 8


def _npz_parts(path: Path) -> dict[str, Any]:
    """The arrays of an ``.npz`` archive, each header read first: a part that declares
    more than :data:`MAX_SURFACE_PART_BYTES` is refused before numpy allocates for it
    (a header is a few bytes; the shape it states is not checked against the data)."""
    with zipfile.ZipFile(path) as zf:
        for name in zf.namelist():
            with zf.open(name) as fh:
                fmt = np.lib.format
                version = fmt.read_magic(fh)
                header = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
                shape, _, dtype = header(fh)
            if math.prod(shape) * dtype.itemsize > MAX_SURFACE_PART_BYTES:
                raise ValueError(f"part {name} declares {shape} of {dtype}, over the size of any surface")
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _surface_from_dict(d: dict[str, Any]) -> Surface:
    return Surface.from_dict(d)


def load(
    path: str | os.PathLike[str],
    *,
    dialect: str = "auto",
    no_rule_fired: str | float = "file",
    format: str | None = None,
) -> Fis:
    """Read a fuzzy system from a file.

    Parameters
    ----------
    path : str or path-like
        A MATLAB ``.fis``, an FCL ``.fcl`` or a fuzzylite ``.fll`` file (by extension, or
        by content: a ``[System]`` section, ``FUNCTION_BLOCK``, ``Engine:``). A UTF-8
        byte-order mark is skipped.
    dialect : {"auto", "iec", "jfuzzylogic", "fuzzylite"}
        FCL only: whose parameter orders the terms follow; ``"auto"`` reads it from the
        file (``docs/fuzzy-files.md``).
    no_rule_fired : "file", "middle", "nan" or a number
        ``"file"`` keeps the file's (FCL/FLL ``DEFAULT``, MATLAB's middle for ``.fis``).
    format : {"fis", "fcl", "fll"}, optional
        Overrides the extension and the content.

    Returns
    -------
    Fis

    Raises
    ------
    ParseError
        A malformed file, with ``line`` (and the file named in the message).
    InvalidParameterError
        A file over 16 MiB, an unknown format, or a system that does not validate.
    """
    p, body = read_text("path", path, lenient=True)
    if format is not None:
        text("format", format, FORMATS)
    fmt = format or (p.suffix.lower().lstrip(".") if p.suffix.lower().lstrip(".") in FORMATS else None)
    fmt = fmt or _core.Fis.sniff(body)
    if fmt not in FORMATS:
        raise _invalid("path", str(p), "a .fis, .fcl or .fll file (by extension or content)")
    d = no_rule_fired if isinstance(no_rule_fired, str) else repr(number("no_rule_fired", no_rule_fired))
    try:
        return Fis._wrap(_core.Fis.read(body, str(fmt), text("dialect", dialect), d))
    except ParseError as exc:
        err = ParseError(f"{p}: {exc}")
        err.line = getattr(exc, "line", 0)
        raise err from None
