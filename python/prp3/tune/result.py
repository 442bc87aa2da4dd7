"""The result of :func:`prp3.tune.optimise`: best parameters, costs, the history of every
evaluation, and the tuned cascade as a cascade, a preset and a sweep scenario."""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._arrays import _invalid
from ..errors import Prp3Error
from ..servo import Cascade
from .loops import build
from .system import SystemParameters, is_system_parameter

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["Evaluation", "OptimiseResult"]

#: Cascade options and the sweep registry's names for them (``prp3 sweep --scenario``).
SCENARIO_NAMES = {
    "position_kp": "gain.position_kp",
    "position_ki": "gain.position_ki",
    "speed_kp": "gain.speed_kp",
    "speed_ki": "gain.speed_ki",
    "k_e": "fuzzy.k_e",
    "k_ec": "fuzzy.k_ec",
    "k_up": "fuzzy.k_up",
    "k_ui": "fuzzy.k_ui",
}


@dataclass(frozen=True)
class Evaluation:
    """One costed candidate: its index, phase (``baseline``, ``de``, ``polish``), the
    parameter values, cost, whether feasible and, if not, why."""

    index: int
    phase: str
    values: tuple[float, ...]
    cost: float
    feasible: bool
    reason: str = ""


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if math.isfinite(float(v)) else ("inf" if float(v) > 0 else "-inf")
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


@dataclass(frozen=True)
class OptimiseResult:
    """What :func:`prp3.tune.optimise` found.

    Attributes
    ----------
    controller : str
        ``"pi"`` or ``"fuzzy-pi"``.
    best : dict
        Parameter name → best value found.
    cost : float
        Its cost (objective units, ``docs/tuning.md``); the penalty if nothing feasible.
    baseline_cost : float
        The cost at the cascade's own values.
    feasible : bool
        Whether ``best`` meets every constraint.
    history : tuple of Evaluation
        Every evaluation, in order (the baseline first).
    interrupted : bool
        Whether Ctrl-C stopped the search (``best`` is the best so far).
    base_options : dict
        The options every candidate started from.
    settings : dict
        What was asked (objective, constraints, samples, seed, budget, ...).
    system : SystemParameters or None
        The fuzzy system that ``mf:``/``rule:`` parameters tuned, if any.
    """

    controller: str
    best: dict[str, float]
    cost: float
    baseline_cost: float
    feasible: bool
    history: tuple[Evaluation, ...]
    interrupted: bool
    base_options: dict[str, Any]
    settings: dict[str, Any] = field(default_factory=dict)
    system: SystemParameters | None = None

    @property
    def names(self) -> tuple[str, ...]:
        """The tuned parameters, in order."""
        return tuple(self.best)

    @property
    def evaluations(self) -> int:
        """Evaluations made (the baseline included)."""
        return len(self.history)

    def _own(self) -> dict[str, float]:
        return {n: v for n, v in self.best.items() if is_system_parameter(n)}

    def fuzzy_system(self) -> Any:
        """The tuned fuzzy system (a :class:`prp3.fuzzy.Fis`), or None when the search
        tuned cascade options only."""
        return None if self.system is None else self.system.fis(self._own())

    def cascade(self) -> Cascade:
        """The cascade with the best parameters (a tuned system on the surface it was tuned
        on)."""
        from .evaluate import options_of

        return build(self.controller, options_of(self.base_options, self.best, self.system))

    def to_csv(self, path: str | Path) -> Path:
        """Write the history (one row per evaluation, floats exact) and return the path."""
        p = Path(path)
        with p.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["evaluation", "phase", *self.names, "cost", "feasible", "reason"])
            for e in self.history:
                w.writerow([e.index, e.phase, *map(repr, e.values), repr(e.cost), int(e.feasible), e.reason])
        return p

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-able) without the history."""
        return {
            "controller": self.controller,
            "best": dict(self.best),
            "cost": self.cost,
            "baseline_cost": self.baseline_cost,
            "feasible": self.feasible,
            "evaluations": self.evaluations,
            "interrupted": self.interrupted,
            "settings": self.settings,
        }

    def _options_for_files(self) -> dict[str, Any]:
        best = {k: v for k, v in self.best.items() if not is_system_parameter(k)}
        opts = {k: v for k, v in dict(self.base_options, **best).items() if k != "plant"}
        return {k: v for k, v in opts.items() if isinstance(v, (bool, int, float, str, list, tuple))}

    def to_preset(self, path: str | Path) -> Path:
        """Write a TOML preset for ``prp3 reproduce --preset``: the tuned options under
        ``[servo]`` for a PI (they then apply to both controllers, as any ``[servo]`` key)
        or under ``[fuzzy]`` for a fuzzy PI. A tuned fuzzy system goes beside it, as
        ``STEM.fis`` (to read) and ``STEM-surface.npz`` (the table tuned on, which the
        preset's ``surface`` names). Returns the path."""
        p = Path(path)
        section = "fuzzy" if self.controller == "fuzzy-pi" else "servo"
        lines = [f"# prp3 tune: {self.controller} tuned, cost {self.cost!r} (baseline {self.baseline_cost!r})", ""]
        lines.append(f"[{section}]")
        opts = self._options_for_files()
        if self.system is not None and self._own():
            tuned = self.system.fis(self._own())
            tuned.save(p.with_suffix(".fis"))
            table = p.with_name(p.stem + "-surface.npz")
            self.system.tabulate(tuned).save(table)
            opts["surface"] = table.name
        lines += [f"{k} = {_toml_value(v)}" for k, v in opts.items() if k != "preset"]
        p.write_text("\n".join(lines) + "\n")
        return p

    def to_scenario(self, path: str | Path, samples: int = 100, seed: int = 0) -> Path:
        """Write a sweep scenario (``prp3 sweep --scenario``) whose nominal values are the
        tuned gains (those the sweep's registry has); returns the path.

        Raises
        ------
        InvalidParameterError
            For a tuned fuzzy system: the sweep takes its surfaces by name only.
        """
        if self._own():
            raise _invalid(
                "to_scenario",
                "a tuned fuzzy system",
                "a tuning of cascade options (the sweep takes the paper's surfaces by name)",
            )
        lines = ['study = "servo"', f'controllers = ["{self.controller}"]', f"samples = {int(samples)}"]
        lines += [f"seed = {int(seed)}", "", "[nominal]"]
        lines += [f'"{SCENARIO_NAMES[k]}" = {v!r}' for k, v in self.best.items() if k in SCENARIO_NAMES]
        p = Path(path)
        p.write_text("\n".join(lines) + "\n")
        return p

    def baseline(self) -> Cascade:
        """The cascade the search started from."""
        return build(self.controller, self.base_options)

    def compare(self, legs: Sequence[int] = (1, 3)) -> dict[str, dict[str, Any]]:
        """The paper metrics of each leg's ``simulate_leg`` run, before and after.

        Parameters
        ----------
        legs : sequence of int
            Legs of the paper path.

        Returns
        -------
        dict
            ``{"before": {"leg1": metrics, ...}, "after": {...}}``; a run that fails gives
            its error message instead of metrics.
        """
        out: dict[str, dict[str, Any]] = {}
        for label, cascade in (("before", self.baseline()), ("after", self.cascade())):
            out[label] = {}
            for leg in legs:
                try:
                    out[label][f"leg{leg}"] = cascade.simulate_leg(int(leg)).metrics()
                except Prp3Error as exc:
                    out[label][f"leg{leg}"] = str(exc)
        return out

    def plot(self, kind: str = "convergence", leg: int = 3) -> Figure:
        """``"convergence"`` (every evaluation's cost and the best so far) or
        ``"tracking"`` (leg ``leg``'s tracking error before and after). Needs matplotlib."""
        from .plot import convergence_figure, tracking_figure

        if kind == "tracking":
            return tracking_figure(self.baseline(), self.cascade(), leg, (self.baseline_cost, self.cost))
        if kind != "convergence":
            raise _invalid("kind", repr(kind), "'convergence' or 'tracking'")
        costs = np.array([e.cost for e in self.history])
        ok = np.array([e.feasible for e in self.history])
        return convergence_figure(costs, ok, f"prp3 tune: {self.controller}, {self.settings.get('objective')}")
