"""Costing candidates: each candidate's cascades (one per plant, one run per joint) built,
checked and simulated together with :func:`prp3.servo.simulate_many`, and every failure
turned into a recorded penalty."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import DivergenceError, InvalidParameterError, UnstableLoopError
from ..servo import Cascade, ServoResponse, simulate_many
from .loops import build
from .margins import margins
from .objective import Constraints, JointReference, joint_cost
from .system import SystemParameters, is_system_parameter

#: The cost of an infeasible candidate, plus how far it is from feasible (so DE still
#: ranks infeasible points, toward feasibility).
PENALTY = 1e9


@dataclass(frozen=True)
class Outcome:
    """One plant's run of one candidate: its cost, or why it is infeasible."""

    cost: float
    feasible: bool
    reason: str = ""


@dataclass(frozen=True)
class Aggregate:
    """How a robust cost folds the plants: ``"mean"``, ``"worst"`` or a quantile in (0, 1)."""

    statistic: str | float

    def __call__(self, costs: Sequence[float]) -> float:
        c = np.asarray(costs, dtype=float)
        if self.statistic == "mean":
            return float(np.mean(c))
        if self.statistic == "worst":
            return float(np.max(c))
        return float(np.quantile(c, float(self.statistic)))


def options_of(
    base: Mapping[str, Any], values: Mapping[str, float], system: SystemParameters | None, memo: Any = None
) -> dict[str, Any]:
    """Cascade options of ``base`` with ``values`` set: the system's parameters go into the
    ``surface`` option, as the surface of the system they make."""
    opts = dict(base, **{n: float(v) for n, v in values.items() if not is_system_parameter(n)})
    own = {n: float(v) for n, v in values.items() if is_system_parameter(n)}
    if system is not None and own:
        opts["surface"] = memo.surface_of(own) if memo is not None else system.surface(own)
    return opts


def _infeasible(reason: str, excess: float = 0.0) -> Outcome:
    excess = excess if math.isfinite(excess) and excess > 0.0 else 0.0
    return Outcome(PENALTY * (1.0 + min(excess, 1e3)), False, reason)


class Evaluator:
    """Costs of candidate parameter vectors on fixed plants, joints and reference.

    Parameters
    ----------
    controller : {"pi", "fuzzy-pi"}
        The speed controller.
    base : dict
        The cascade options every candidate starts from.
    names : sequence of str
        The options the vector sets, in order.
    plants : sequence of dict
        Plant options of each plant ({} for the base's own).
    reference : JointReference
        What each joint runs.
    weights : mapping of str to float
        The objective.
    constraints : Constraints
        Feasibility.
    aggregate : Aggregate
        Folds the plants' costs.
    threads : int or None
        For :func:`simulate_many` (the result does not depend on it).
    system : SystemParameters, optional
        The fuzzy system that names of ``mf:``/``rule:`` parameters tune.
    """

    def __init__(
        self,
        controller: str,
        base: Mapping[str, Any],
        names: Sequence[str],
        plants: Sequence[Mapping[str, Any]],
        reference: JointReference,
        weights: Mapping[str, float],
        constraints: Constraints,
        aggregate: Aggregate,
        threads: int | None = None,
        system: SystemParameters | None = None,
    ) -> None:
        self.controller, self.base, self.names = controller, dict(base), tuple(names)
        self.plants = [dict(p) for p in plants] or [{}]
        self.reference, self.weights = reference, dict(weights)
        self.constraints, self.aggregate, self.threads = constraints, aggregate, threads
        self.system = system
        self._surface: tuple[Any, Any] | None = None

    def start(self) -> tuple[float, ...]:
        """The parameters' values in the starting cascade (and system)."""
        settings = build(self.controller, self.base).settings
        sys = self.system
        return tuple(
            sys.value(n) if sys is not None and is_system_parameter(n) else float(settings[n]) for n in self.names
        )

    def options(self, x: Sequence[float]) -> dict[str, Any]:
        """The cascade options of the vector ``x`` (with the surface of its system, when it
        tunes one: tabulated once per vector)."""
        return options_of(self.base, dict(zip(self.names, map(float, x))), self.system, self)

    def surface_of(self, values: dict[str, float]) -> Any:
        """The candidate system's surface, the last one kept (every plant of a candidate
        shares it)."""
        key = tuple(sorted(values.items()))
        if self._surface is None or self._surface[0] != key:
            assert self.system is not None
            self._surface = (key, self.system.surface(values))
        return self._surface[1]

    def _check(self, cascade: Cascade) -> Outcome | None:
        """The pre-run checks: stable at rest, and the margins asked for."""
        st = cascade.stability()
        if not st.stable:
            return _infeasible("unstable at rest", st.continuous_abscissa)
        c = self.constraints
        if not c.needs_margins:
            return None
        m = margins(cascade)
        for loop in (m.speed, m.position):
            if c.min_phase_margin_deg is not None and loop.phase_margin_deg < c.min_phase_margin_deg:
                return _infeasible("phase margin", c.min_phase_margin_deg - loop.phase_margin_deg)
            if c.min_gain_margin is not None and loop.gain_margin < c.min_gain_margin:
                return _infeasible("gain margin", c.min_gain_margin - loop.gain_margin)
        return None

    def _run(self, cascades: list[Cascade], threads: int | None) -> list[list[ServoResponse] | Outcome]:
        """Every joint of every cascade, batched; a failing batch is rerun one by one."""
        ref, k = self.reference, self.reference.q.shape[0]
        many = [c for c in cascades for _ in range(k)]

        def tile(a: Any) -> Any:
            return None if a is None else np.tile(a, (len(cascades), 1))

        try:
            rs = simulate_many(many, ref.t, tile(ref.q), threads, tile(ref.q_dot), tile(ref.q_ddot))
        except DivergenceError as exc:
            if len(cascades) == 1:
                return [_infeasible(f"diverged at {getattr(exc, 'time', math.nan):.4g} s")]
        except (UnstableLoopError, InvalidParameterError) as exc:
            if len(cascades) == 1:
                return [_infeasible(f"run refused: {exc}")]
        else:
            return [rs[i * k : (i + 1) * k] for i in range(len(cascades))]
        # The batch raises for its first failing cascade: halve it down to the batch's
        # width, then run each alone side by side (every run gives its batch bits).
        if len(cascades) > 8:
            mid = len(cascades) // 2
            return self._run(cascades[:mid], threads) + self._run(cascades[mid:], threads)
        workers = self.threads or os.cpu_count() or 1
        pool = ThreadPoolExecutor(max_workers=min(workers, len(cascades)))
        try:
            return list(pool.map(lambda c: self._run([c], 1)[0], cascades))
        finally:
            # On Ctrl-C the queued runs are dropped (the running ones end within a run).
            pool.shutdown(wait=False, cancel_futures=True)

    def _score(self, runs: list[ServoResponse]) -> Outcome:
        c = self.constraints
        peak_u = max(float(np.max(np.abs(r.u))) for r in runs)
        if c.max_abs_u is not None and not peak_u <= c.max_abs_u:
            return _infeasible("|u| limit", (peak_u - c.max_abs_u) / max(c.max_abs_u, 1e-300))
        if c.kp_positive:
            low = min(float(np.min(r.kp)) for r in runs)
            if not low > 0.0:
                return _infeasible("K_P <= 0 in the run", -low)
        cost = sum(joint_cost(r, self.weights) for r in runs)
        if not math.isfinite(cost):
            return _infeasible("non-finite cost")
        return Outcome(cost, True)

    def outcomes(self, xs: Sequence[Sequence[float]]) -> list[list[Outcome]]:
        """Per candidate, per plant: the outcome (all runs of the batch in one call)."""
        table: list[list[Outcome | None]] = [[None] * len(self.plants) for _ in xs]
        todo: list[tuple[int, int, Cascade]] = []
        for i, x in enumerate(xs):
            for j, plant in enumerate(self.plants):
                try:
                    cascade = build(self.controller, dict(self.options(x), **plant))
                except InvalidParameterError as exc:
                    table[i][j] = _infeasible(f"invalid option: {exc}")
                    continue
                table[i][j] = self._check(cascade)
                if table[i][j] is None:
                    todo.append((i, j, cascade))
        if todo:
            runs = self._run([c for _, _, c in todo], self.threads)
            for (i, j, _), run in zip(todo, runs):
                table[i][j] = run if isinstance(run, Outcome) else self._score(run)
        return [[o if o is not None else _infeasible("not run") for o in row] for row in table]

    def costs(self, xs: Sequence[Sequence[float]]) -> list[Outcome]:
        """Each candidate's cost folded over the plants (infeasible on any plant: infeasible)."""
        out = []
        for row in self.outcomes(xs):
            bad = [o for o in row if not o.feasible]
            if bad:
                out.append(Outcome(max(o.cost for o in bad), False, bad[0].reason))
            else:
                out.append(Outcome(self.aggregate([o.cost for o in row]), True))
        return out
