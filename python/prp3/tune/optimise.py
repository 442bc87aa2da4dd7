"""Numerical tuning of a cascade's float options by scipy's differential evolution, then
an L-BFGS-B polish, every generation costed in one batch (``prp3.tune.optimise``).
Why this optimiser, and what each objective means: ``docs/tuning.md``."""

from __future__ import annotations

import difflib
import inspect
import math
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._arrays import _invalid, integer, number
from ..errors import InvalidParameterError
from ..fuzzy import Fis
from ..servo import OPTIONS, Cascade
from .checkpoint import Cache
from .evaluate import Aggregate, Evaluator, Outcome
from .loops import build
from .objective import Constraints, JointReference, paper_reference, parse_objective, user_reference
from .plants import PLANT_SPREADS, perturbed_plants
from .result import Evaluation, OptimiseResult
from .system import SURFACE_SIDE, SystemParameters, is_system_parameter

__all__ = ["optimise"]

_REALS = {o["name"] for o in OPTIONS if o["kind"] == "real"}


class _Stop(Exception):
    """The budget is spent (raised inside the polish, caught by :func:`optimise`)."""


def _base(controller: str | Cascade) -> Cascade:
    if isinstance(controller, Cascade):
        return controller
    if controller not in ("pi", "fuzzy-pi"):
        raise _invalid("controller", repr(controller), "'pi', 'fuzzy-pi' or a prp3.Cascade")
    return build(controller, {})


def _base_options(cascade: Cascade) -> dict[str, Any]:
    """The cascade's options with a python-control plant replaced by its coefficients."""
    opts = dict(cascade.options)
    if opts.pop("plant", None) is not None:
        s = cascade.settings
        keys = ("plant_num", "plant_den") if s["plant_num"] else ("plant_a", "plant_b", "plant_c")
        opts.update({k: s[k] for k in keys})
    return opts


def _system(cascade: Cascade, names: Sequence[str], fuzzy_system: Fis | None, side: int) -> SystemParameters | None:
    """The fuzzy system the ``mf:``/``rule:`` parameters tune (None without any): the one
    given, else the paper's system the cascade's ``surface`` names."""
    if not any(is_system_parameter(n) for n in names):
        return None
    if cascade.controller != "fuzzy-pi":
        raise _invalid("parameters", "membership or rule parameters of a PI", "a fuzzy-PI cascade to tune them on")
    if fuzzy_system is None:
        from ..paper import fis

        surface = str(cascade.settings["surface"])
        if surface not in ("paper", "paper-corrected"):
            raise _invalid("fuzzy_system", None, f"the system to tune (the cascade's surface {surface!r} has none)")
        fuzzy_system = fis("corrected" if surface == "paper-corrected" else "printed")
    return SystemParameters(fuzzy_system, integer("surface_side", side, 2, 2001))


def _bounds(
    cascade: Cascade, parameters: Mapping[str, Sequence[float]], system: SystemParameters | None
) -> tuple[list[str], list[tuple[float, float]]]:
    """Validated names and bounds: known float options (or parameters of the system), low
    < high, both in the option's range."""
    if not isinstance(parameters, Mapping) or not parameters:
        raise _invalid("parameters", repr(parameters), "a non-empty mapping of option name to (low, high)")
    names, bounds = [], []
    for name, b in parameters.items():
        if system is not None and is_system_parameter(name):
            lo, hi = _pair(name, b)
            system.check(str(name), (lo, hi))
            names.append(str(name))
            bounds.append((lo, hi))
            continue
        if name not in _REALS:
            near = difflib.get_close_matches(str(name), sorted(_REALS), n=3) or ["speed_kp", "position_kp", "k_up"]
            raise _invalid("parameters", repr(name), f"a float option of the cascade (closest: {', '.join(near)})")
        lo, hi = _pair(name, b)
        for end in (lo, hi):
            try:
                build(cascade.controller, dict(_base_options(cascade), **{name: end}))
            except InvalidParameterError as exc:
                raise _invalid(
                    f"parameters[{name!r}]", f"({lo}, {hi})", f"bounds inside the option's range ({exc})"
                ) from None
        names.append(str(name))
        bounds.append((lo, hi))
    return names, bounds


def _pair(name: str, b: Any) -> tuple[float, float]:
    """A parameter's (low, high): finite, low < high."""
    if not isinstance(b, Sequence) or isinstance(b, str) or len(b) != 2:
        raise _invalid(f"parameters[{name!r}]", repr(b), "a pair (low, high)")
    lo, hi = number(f"parameters[{name!r}] low", b[0]), number(f"parameters[{name!r}] high", b[1])
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise _invalid(f"parameters[{name!r}]", f"({lo}, {hi})", "finite bounds with low < high")
    return lo, hi


def _statistic(value: str | float) -> Aggregate:
    if value in ("mean", "worst"):
        return Aggregate(str(value))
    q = number("statistic", value) if not isinstance(value, str) else math.nan
    if not 0.0 < q < 1.0:
        raise _invalid("statistic", repr(value), "'mean', 'worst' or a quantile in (0, 1)")
    return Aggregate(q)


def _reference(
    reference: Sequence[ArrayLike] | None,
    joints: Sequence[int],
    cascade: Cascade,
    record_step_s: float,
    duration_s: float | None,
) -> JointReference:
    if reference is not None:
        return user_reference(reference)
    return paper_reference(joints, cascade.duration_s if duration_s is None else duration_s, record_step_s)


class _Search:
    """The objective DE and the polish call: caches, counts, records and reports progress."""

    def __init__(self, evaluator: Evaluator, budget: int, cache: Cache, bar: Any) -> None:
        self.evaluator, self.budget, self.cache, self.bar = evaluator, budget, cache, bar
        self.history: list[Evaluation] = []
        self.phase = "baseline"

    def _record(self, xs: list[tuple[float, ...]], outs: list[Outcome]) -> None:
        for x, o in zip(xs, outs):
            self.history.append(Evaluation(len(self.history), self.phase, x, o.cost, o.feasible, o.reason))
        if self.bar is not None:
            self.bar.update(len(xs))

    def costs(self, xs: list[tuple[float, ...]]) -> list[Outcome]:
        """Costs of the candidates, those not in the cache in one batch."""
        todo = [x for x in xs if self.cache.get(x) is None]
        fresh = dict(zip(todo, self.evaluator.costs(todo))) if todo else {}
        self.cache.put(fresh)
        outs = [fresh[x] if x in fresh else self.cache.get(x) for x in xs]
        done = [o for o in outs if o is not None]
        self._record(xs, done)
        return done

    def spent(self) -> int:
        return sum(1 for e in self.history if e.phase != "baseline")

    def generation(self, x: np.ndarray) -> np.ndarray:
        """DE's vectorised objective: x of shape (P, S) → S costs."""
        cols = [tuple(float(v) for v in col) for col in np.atleast_2d(x.T if x.ndim == 2 else x)]
        return np.array([o.cost for o in self.costs(cols)])

    def one(self, x: np.ndarray) -> float:
        """The polish's objective: one candidate, within the budget."""
        if self.spent() >= self.budget:
            raise _Stop
        return float(self.costs([tuple(float(v) for v in x)])[0].cost)


def _de_kwargs(seed: int) -> dict[str, Any]:
    from scipy.optimize import differential_evolution

    # scipy >= 1.15 seeds by rng=, older ones by seed= (the draws differ between them).
    key = "rng" if "rng" in inspect.signature(differential_evolution).parameters else "seed"
    return {key: seed}


def _run_de(
    search: _Search,
    bounds: list[tuple[float, float]],
    x0: list[float] | None,
    seed: int,
    popsize: int,
    de_budget: int,
    integral: list[bool],
) -> np.ndarray:
    """DE, every generation one batch; returns its best vector."""
    from scipy.optimize import differential_evolution

    n = len(bounds)
    members = max(5, popsize * n)
    maxiter = max(0, de_budget // members - 1)
    search.phase = "de"
    out = differential_evolution(
        search.generation,
        bounds,
        maxiter=maxiter,
        popsize=popsize,
        polish=False,
        init="latinhypercube",
        x0=x0,
        updating="deferred",
        vectorized=True,
        tol=0.0,
        **({"integrality": integral} if any(integral) else {}),
        **_de_kwargs(seed),
    )
    return np.asarray(out.x, dtype=float)


def _polish(search: _Search, start: np.ndarray, bounds: list[tuple[float, float]]) -> None:
    """L-BFGS-B from DE's best within what is left of the budget (box-bounded)."""
    from scipy.optimize import minimize

    left = search.budget - search.spent()
    if left < 2 * len(bounds) + 2:
        return
    search.phase = "polish"
    try:
        minimize(search.one, start, method="L-BFGS-B", bounds=bounds, options={"maxfun": left})
    except _Stop:
        pass


def _progress(progress: bool | None, total: int) -> Any:
    if progress is False or (progress is None and not sys.stderr.isatty()):
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, desc="prp3 tune", unit="eval", file=sys.stderr)


def optimise(
    controller: str | Cascade,
    parameters: Mapping[str, Sequence[float]],
    objective: str | Mapping[str, float] = "iae",
    constraints: Constraints | Mapping[str, Any] | None = None,
    samples: int = 0,
    seed: int = 0,
    budget: int = 300,
    *,
    statistic: str | float = "mean",
    spreads: Sequence[str] = PLANT_SPREADS,
    joints: Sequence[int] = (1, 3),
    reference: Sequence[ArrayLike] | None = None,
    duration_s: float | None = None,
    record_step_s: float = 1e-4,
    popsize: int = 10,
    polish: bool = True,
    threads: int | None = None,
    progress: bool | None = None,
    checkpoint: str | Path | None = None,
    fuzzy_system: Fis | None = None,
    surface_side: int = SURFACE_SIDE,
) -> OptimiseResult:
    """Tune float options of a cascade to minimise an objective, nominally or robustly.

    Parameters
    ----------
    controller : {"pi", "fuzzy-pi"} or Cascade
        The paper's cascade of that controller, or a cascade to start from.
    parameters : mapping of str to (float, float)
        Option name → (low, high), each a float option (``prp3.servo.OPTIONS``), e.g.
        ``speed_kp``, ``position_ki``, ``k_up``, ``velocity_feedforward``; for a fuzzy
        PI also ``mf:VARIABLE:SET:K`` (parameter K, from 0, of a membership function) and
        ``rule:N:OUTPUT`` (rule N's consequent, a set number from 1), as MATLAB's
        ``tunefis`` tunes them.
    objective : str or mapping of str to float
        One of ``prp3.tune.OBJECTIVES`` (``iae``, ``ise``, ``itae``, ``lag``,
        ``max_error``, ``effort``) or weights of several; summed over the joints.
    constraints : Constraints or mapping, optional
        Margins at rest, |u| limit, K_P > 0 (default); stability and no divergence always.
    samples : int
        0: the nominal plant. N > 0: N perturbed plants (``spreads``), the same for every
        candidate, their costs folded by ``statistic``.
    seed : int
        Seeds DE and the plants' draws.
    budget : int
        Evaluations (≥ 1), the baseline not counted; DE's initial population (≥ 5
        members) is always evaluated whole.
    statistic : {"mean", "worst"} or float
        The robust fold: mean, worst case or that quantile.
    spreads : sequence of str
        Sweep spreads on ``plant.*`` (robust mode).
    joints : sequence of int
        Legs of the paper path (ignored with ``reference``).
    reference : tuple, optional
        ``(t, q_ref[, q_dot_ref[, q_ddot_ref]])``, ``q_ref`` of shape (N,) or (N, k) in
        joint units, instead of the paper path.
    duration_s, record_step_s : float
        Horizon (default the cascade's ``duration_s``) and grid of the paper path, s.
    popsize : int
        DE's population per parameter (scipy's ``popsize``).
    polish : bool
        Polish DE's best by L-BFGS-B within the budget.
    threads : int, optional
        For the simulations (results do not depend on it).
    progress : bool, optional
        A tqdm bar (default: when stderr is a terminal and tqdm is installed).
    checkpoint : path, optional
        A file of costed candidates: rerunning the same call replays them, so an
        interrupted run resumes where it stopped.
    fuzzy_system : Fis, optional
        The system the ``mf:``/``rule:`` parameters tune (default: the paper's, as the
        cascade's ``surface`` names it).
    surface_side : int
        Grid points per input of each candidate system's lookup surface (2 to 2001).

    Returns
    -------
    OptimiseResult
        ``best``, ``cost``, ``baseline_cost``, ``history``, ``cascade()``, ``to_preset(path)``.

    Raises
    ------
    InvalidParameterError
        Unknown parameter names, bounds with low ≥ high or outside the option's range, a
        budget < 1, an unknown objective or statistic; each names the parameter.
    CheckpointError
        A checkpoint written by a different call.
    ImportError
        Without scipy.

    Notes
    -----
    Ctrl-C returns the best so far (``result.interrupted``). Deterministic for a seed
    (and scipy version) whatever ``threads``.
    """
    cascade = _base(controller)
    base = _base_options(cascade)
    system = _system(cascade, list(parameters) if isinstance(parameters, Mapping) else [], fuzzy_system, surface_side)
    names, bounds = _bounds(cascade, parameters, system)
    weights = parse_objective(objective)
    cons = Constraints.of(constraints)
    n_samples = integer("samples", samples, 0, 100_000)
    budget = integer("budget", budget, 1, 10_000_000)
    popsize = integer("popsize", popsize, 1, 10_000)
    seed = integer("seed", seed, 0, 2**32 - 1)
    agg = _statistic(statistic)
    ref = _reference(reference, joints, cascade, number("record_step_s", record_step_s), duration_s)
    plants = perturbed_plants(cascade, n_samples, seed, spreads) if n_samples else [{}]
    evaluator = Evaluator(cascade.controller, base, names, plants, ref, weights, cons, agg, threads, system)
    settings = {
        "parameters": {n: list(b) for n, b in zip(names, bounds)},
        "objective": weights,
        "constraints": {k: getattr(cons, k) for k in cons.__dataclass_fields__},
        "samples": n_samples,
        "statistic": agg.statistic,
        "spreads": list(spreads) if n_samples else [],
        "seed": seed,
        "budget": budget,
        "popsize": popsize,
        "polish": bool(polish),
        "joints": list(ref.joints),
        "duration_s": float(ref.t[-1]),
        "record_step_s": float(ref.t[1] - ref.t[0]),
    }
    if system is not None:
        settings["fuzzy_system"] = system.system.name
        settings["surface_side"] = system.side
    digest = dict(settings, base=repr(sorted(base.items())), reference=ref.digest())
    if system is not None:
        digest["system"] = system.system.to_fis()
    cache = Cache.open(checkpoint, digest)
    return _search(cascade.controller, base, names, bounds, evaluator, cache, settings, progress)


def _search(
    controller: str,
    base: dict[str, Any],
    names: list[str],
    bounds: list[tuple[float, float]],
    evaluator: Evaluator,
    cache: Cache,
    settings: dict[str, Any],
    progress: bool | None,
) -> OptimiseResult:
    """Baseline, DE, polish; the best so far on Ctrl-C."""
    budget, seed, popsize = settings["budget"], settings["seed"], settings["popsize"]
    x_base = evaluator.start()
    inside = all(lo <= v <= hi for v, (lo, hi) in zip(x_base, bounds))
    bar = _progress(progress, budget)
    search = _Search(evaluator, budget, cache, bar)
    interrupted = False
    try:
        baseline = search.costs([x_base])[0]
        polish_budget = budget // 10 if settings["polish"] else 0
        integral = [evaluator.system is not None and evaluator.system.sets_of(n) > 0 for n in names]
        de_budget = budget - polish_budget
        best = _run_de(search, bounds, list(x_base) if inside else None, seed, popsize, de_budget, integral)
        if settings["polish"]:
            _polish(search, best, bounds)
    except KeyboardInterrupt:
        interrupted = True
        if not search.history:
            raise
        baseline = Outcome(search.history[0].cost, search.history[0].feasible, search.history[0].reason)
    finally:
        cache.close()
        if bar is not None:
            bar.close()
    tried = [e for e in search.history if e.phase != "baseline"] or search.history
    top = min(tried, key=lambda e: (not e.feasible, e.cost, e.index))
    return OptimiseResult(
        controller=controller,
        best=dict(zip(names, top.values)),
        cost=top.cost,
        baseline_cost=baseline.cost,
        feasible=top.feasible,
        history=tuple(search.history),
        interrupted=interrupted,
        base_options=base,
        settings=settings,
        system=evaluator.system,
    )
