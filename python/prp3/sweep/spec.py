"""What a sweep runs (:class:`Study`) and what it varies (:class:`Perturbation`), as plain
picklable data, plus the spread syntax of the CLI and scenario files."""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import _core
from .._arrays import _invalid, _what, integer, number, real, text
from .._files import read_toml

__all__ = [
    "FAMILIES",
    "MODES",
    "Parameter",
    "Perturbation",
    "Study",
    "choice",
    "load_scenario",
    "lognormal",
    "normal",
    "parse_spread",
    "truncnormal",
    "uniform",
]

#: Distribution families and the numbers each takes.
FAMILIES: dict[str, str] = {
    "uniform": "low, high",
    "normal": "mean, sd",
    "truncnormal": "mean, sd, low, high",
    "lognormal": "mu, sigma (of the logarithm)",
    "choice": "v1, v2, ... (equal weights unless given)",
}
#: How a draw becomes the value: the draw itself, nominal × draw, nominal + draw.
MODES = ("absolute", "factor", "offset")


@dataclass(frozen=True)
class Parameter:
    """One entry of a study's parameter registry: ``name``, ``unit``, ``nominal`` value
    (in that unit) and a one-line ``description``."""

    name: str
    unit: str
    nominal: float
    description: str


@dataclass(frozen=True)
class Perturbation:
    """A distribution over one named study parameter.

    Parameters
    ----------
    parameter : str
        Registry name (see :attr:`Study.parameters`), e.g. ``"plant.gain"``.
    family : {"uniform", "normal", "truncnormal", "lognormal", "choice"}
        The distribution (see :data:`FAMILIES` for its numbers).
    args : tuple of float
        The distribution's numbers, in the parameter's unit (or unitless for a factor).
    mode : {"absolute", "factor", "offset"}
        The value is the draw, nominal × draw, or nominal + draw.
    weights : tuple of float
        Probabilities (relative) of a ``choice``'s values; empty for equal weights.
    """

    parameter: str
    family: str
    args: tuple[float, ...]
    mode: str = "absolute"
    weights: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        p = text("parameter", self.parameter)
        text(f"{p}.distribution", self.family)
        text(f"{p}.mode", self.mode)
        args = real(f"{p}.args", self.args, "the distribution's numbers (reals)").reshape(-1)
        weights = real(f"{p}.weights", self.weights, "relative probabilities (reals)").reshape(-1)
        object.__setattr__(self, "args", tuple(float(a) for a in args))
        object.__setattr__(self, "weights", tuple(float(w) for w in weights))
        if self.family not in FAMILIES:
            raise _invalid(f"{self.parameter}.distribution", repr(self.family), ", ".join(FAMILIES))
        if self.mode not in MODES:
            raise _invalid(f"{self.parameter}.mode", repr(self.mode), ", ".join(MODES))

    def _core_args(self) -> tuple[str, str, list[float], list[float], str]:
        return (self.parameter, self.family, list(self.args), list(self.weights), self.mode)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-able)."""
        return {
            "parameter": self.parameter,
            "family": self.family,
            "args": [float.hex(a) for a in self.args],
            "mode": self.mode,
            "weights": [float.hex(w) for w in self.weights],
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Perturbation:
        """Inverse of :meth:`to_dict` (a missing key or a malformed number is named)."""
        _keys("d", d, ("parameter", "family", "args", "mode", "weights"))
        return cls(
            d["parameter"],
            d["family"],
            _hex_floats("args", d["args"]),
            d["mode"],
            _hex_floats("weights", d["weights"]),
        )

    def __str__(self) -> str:
        op = {"absolute": "=", "factor": "*=", "offset": "+="}[self.mode]
        return f"{self.parameter}{op}{self.family}({', '.join(repr(a) for a in self.args)})"


def uniform(parameter: str, low: float, high: float, mode: str = "absolute") -> Perturbation:
    """Uniform on [low, high]."""
    return Perturbation(parameter, "uniform", (low, high), mode)


def normal(parameter: str, mean: float, sd: float, mode: str = "absolute") -> Perturbation:
    """Normal(mean, sd); sd ≥ 0."""
    return Perturbation(parameter, "normal", (mean, sd), mode)


def truncnormal(
    parameter: str, mean: float, sd: float, low: float, high: float, mode: str = "absolute"
) -> Perturbation:
    """Normal(mean, sd) restricted to [low, high] (drawn exactly by the inverse CDF)."""
    return Perturbation(parameter, "truncnormal", (mean, sd, low, high), mode)


def lognormal(parameter: str, mu: float, sigma: float, mode: str = "absolute") -> Perturbation:
    """exp(Normal(mu, sigma)); as a factor, ``lognormal(name, 0, s, "factor")``."""
    return Perturbation(parameter, "lognormal", (mu, sigma), mode)


def choice(
    parameter: str,
    values: Iterable[float],
    weights: Iterable[float] = (),
    mode: str = "absolute",
) -> Perturbation:
    """One of ``values`` with probabilities proportional to ``weights``."""
    return Perturbation(parameter, "choice", tuple(values), mode, tuple(weights))


_SPREAD = re.compile(
    r"^\s*(?P<name>[A-Za-z_][\w.]*)\s*(?P<op>\*=|\+=|=)\s*"
    r"(?:(?P<pct>[0-9.eE+-]+)\s*%|(?P<fam>[a-z]+)\s*\((?P<args>[^)]*)\)"
    r"(?:\s*\[(?P<weights>[^\]]*)\])?)\s*$"
)


def parse_spread(spread: str) -> Perturbation:
    """Parse the CLI's spread syntax.

    ``NAME=P%`` (uniform factor in [1 − P/100, 1 + P/100]), ``NAME=family(a, b, ...)``
    (absolute), ``NAME*=family(...)`` (factor on the nominal), ``NAME+=family(...)``
    (offset from the nominal); a choice may carry weights: ``NAME=choice(1, 2)[3, 1]``.
    Examples: ``plant.gain=20%``, ``load.torque=uniform(0, 0.5)``,
    ``geometry.link+=normal(0, 0.2)``, ``plant.a3*=lognormal(0, 0.1)``.
    """
    m = _SPREAD.match(text("spread", spread))
    if m is None:
        raise _invalid(
            "spread",
            repr(spread),
            "NAME=P%, NAME=family(numbers), NAME*=family(...) or NAME+=family(...) with "
            f"family one of {', '.join(FAMILIES)}",
        )
    name = m["name"]
    if m["pct"] is not None:
        try:
            pct = float(m["pct"])
        except ValueError:
            raise _invalid(f"{name}.spread", repr(m["pct"]), "a percentage") from None
        if not (math.isfinite(pct) and pct >= 0.0):
            raise _invalid(f"{name}.spread", f"{pct}%", "a finite percentage >= 0")
        if m["op"] != "=":
            raise _invalid("spread", repr(spread), "NAME=P% (a percentage is already a factor)")
        return uniform(name, 1.0 - pct / 100.0, 1.0 + pct / 100.0, "factor")

    def numbers(s: str | None, what: str) -> tuple[float, ...]:
        if s is None or not s.strip():
            return ()
        try:
            return tuple(float(x) for x in s.split(","))
        except ValueError:
            raise _invalid(f"{name}.{what}", repr(s), "comma-separated numbers") from None

    mode = {"=": "absolute", "*=": "factor", "+=": "offset"}[m["op"]]
    return Perturbation(name, m["fam"], numbers(m["args"], "args"), mode, numbers(m["weights"], "weights"))


def _keys(name: str, d: Any, keys: tuple[str, ...]) -> None:
    """``d`` is a mapping holding every one of ``keys``; else the first missing is named."""
    if not isinstance(d, Mapping):
        raise _invalid(name, _what(d), f"a mapping with keys {', '.join(keys)}")
    for k in keys:
        if k not in d:
            raise _invalid(k, "missing", f"a key of {', '.join(keys)}")


def _hex_floats(name: str, values: Any) -> tuple[float, ...]:
    """Floats written by ``float.hex``, read back exactly; anything else is named."""
    try:
        return tuple(float.fromhex(v) for v in values)
    except (TypeError, ValueError):
        raise _invalid(name, _what(values), "floats as float.hex text") from None


def _option(key: Any, value: Any) -> str:
    """A study option's value as text: a string, a number or a boolean (TOML's
    ``allow_unstable = true``), nothing else."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (str, int, float)):
        return str(value)
    raise _invalid(f"options[{key!r}]", _what(value), "a string, a number or a boolean")


@dataclass(frozen=True)
class Study:
    """A family of simulations a sweep samples.

    Parameters
    ----------
    study : str
        ``"servo"`` (the joint servo loop: every controller on the same perturbed robot,
        plant and path) or ``"gate"`` (the planner's gate path; variants are motion laws).
    controllers : tuple of str
        Run on every sample (a paired comparison), e.g. ``("pi", "fuzzy-pi")``.
    nominal : mapping of str to float
        Nominal values overridden by parameter name (units of the registry).
    options : mapping of str to str
        Study options (for ``"servo"``: ``preset``, ``joint``, ...).
    """

    study: str
    controllers: tuple[str, ...]
    nominal: Mapping[str, float] = field(default_factory=dict)
    options: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        text("study", self.study)
        # A bare string is a sequence of letters: ("p", "i") was never what was meant.
        if isinstance(self.controllers, str) or not isinstance(self.controllers, Iterable):
            raise _invalid("controllers", _what(self.controllers), "a sequence of controller names")
        controllers = tuple(text(f"controllers[{i}]", c) for i, c in enumerate(self.controllers))
        object.__setattr__(self, "controllers", controllers)
        for what in ("nominal", "options"):
            if not isinstance(getattr(self, what), Mapping):
                raise _invalid(what, _what(getattr(self, what)), "a mapping of parameter names")
        nominal = {str(k): number(f"nominal[{k!r}]", v) for k, v in dict(self.nominal).items()}
        object.__setattr__(self, "nominal", nominal)
        object.__setattr__(self, "options", {str(k): _option(k, v) for k, v in dict(self.options).items()})

    def _core_args(self) -> tuple[str, list[str], list[tuple[str, float]], list[tuple[str, str]]]:
        return (
            self.study,
            list(self.controllers),
            sorted(self.nominal.items()),
            sorted(self.options.items()),
        )

    def describe(self) -> tuple[list[Parameter], list[str], list[str]]:
        """(parameters, controllers, metrics), validated by the core."""
        params, controllers, metrics = _core.sweep_describe(self._core_args())
        return [Parameter(*p) for p in params], list(controllers), list(metrics)

    @property
    def parameters(self) -> list[Parameter]:
        """The parameter registry: every name a perturbation may use."""
        return self.describe()[0]

    @property
    def metrics(self) -> list[str]:
        """The metrics each controller run yields (names carry units)."""
        return self.describe()[2]

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-able; floats as hex so they read back exactly)."""
        return {
            "study": self.study,
            "controllers": list(self.controllers),
            "nominal": {k: float.hex(v) for k, v in sorted(self.nominal.items())},
            "options": dict(sorted(self.options.items())),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Study:
        """Inverse of :meth:`to_dict` (a missing key or a malformed number is named)."""
        _keys("d", d, ("study", "controllers", "nominal", "options"))
        if not isinstance(d["nominal"], Mapping):
            raise _invalid("nominal", _what(d["nominal"]), "a mapping of names to hex floats")
        nominal = {k: _hex_floats(f"nominal[{k!r}]", [v])[0] for k, v in d["nominal"].items()}
        return cls(d["study"], d["controllers"], nominal, d["options"])

    def __hash__(self) -> int:
        return hash(json.dumps(self.to_dict(), sort_keys=True))


def fingerprint(study: Study, perturbations: Iterable[Perturbation], seed: int) -> str:
    """SHA-256 of everything that decides a sample's bits (study, perturbations, seed,
    prp3 version): checkpoints carry it so a mismatch is refused, never mixed."""
    blob = json.dumps(
        {
            "study": study.to_dict(),
            "perturbations": [p.to_dict() for p in perturbations],
            "seed": int(seed),
            "prp3": _core.__version__,
        },
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()


def load_scenario(path: str | Path) -> tuple[Study, list[Perturbation], dict[str, Any]]:
    """Read a scenario file (TOML).

    Keys: ``study`` (default ``"servo"``), ``controllers`` (list), ``samples``, ``seed``,
    a table ``[options]`` (strings), a table ``[nominal]`` (name = number) and a table
    ``[spread]`` (name = spread text without the name, e.g. ``"plant.gain" = "20%"`` or
    ``"load.torque" = "uniform(0, 0.5)"``, ``"geometry.link" = "+=normal(0, 0.2)"``).
    Returns (study, perturbations, other settings: samples, seed).
    """
    _, data = read_toml("scenario", path)
    known = {"study", "controllers", "samples", "seed", "options", "nominal", "spread"}
    extra = sorted(set(data) - known)
    if extra:
        raise _invalid("scenario key", ", ".join(extra), ", ".join(sorted(known)))
    from .defaults import DEFAULT_CONTROLLERS

    study_name = text("study", data.get("study", "servo"))
    controllers = data.get("controllers", DEFAULT_CONTROLLERS.get(study_name, ()))
    for key in ("options", "nominal", "spread"):
        if not isinstance(data.get(key, {}), dict):
            raise _invalid(key, _what(data[key]), f"a table [{key}]")
    study = Study(study_name, controllers, data.get("nominal", {}), data.get("options", {}))
    perturbations = []
    for name, spec in data["spread"].items() if "spread" in data else ():
        spread = text(f"spread.{name}", spec)
        sep = "" if spread[:2] in ("*=", "+=") else "="
        perturbations.append(parse_spread(f"{name}{sep}{spread}"))
    settings: dict[str, Any] = {}
    if "samples" in data:
        settings["samples"] = integer("samples", data["samples"], 1, int(_core.MAX_SWEEP_SAMPLES))
    if "seed" in data:
        settings["seed"] = integer("seed", data["seed"], 0, 2**64 - 1)
    return study, perturbations, settings
