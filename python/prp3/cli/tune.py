"""``prp3 tune``: tune a cascade's float options by differential evolution on joints 1 and 3
of the paper path, nominally or over perturbed plants, and write ``tuned.toml`` (a
preset for ``prp3 reproduce --preset``), ``tuned-scenario.toml`` (for ``prp3 sweep
--scenario``), ``history.csv``, ``summary.json`` and figures to ``--out``.

``--study paper`` answers the paper's question instead: the PI (both loops), the fuzzy PI
(its four factors and K_P0, K_I0), the PI with velocity feedforward and the fuzzy PI with
the position PI, each tuned under the same objective, constraints and budget, nominally
and over ``--samples`` (default 32) perturbed plants; ``--param`` there overrides a range
in every case that tunes it (``docs/tuning.md``).

Rerunning the same command resumes from ``OUT/checkpoint.jsonl``."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

#: Default search ranges per controller (each option's unit: see ``prp3.servo.OPTIONS``).
DEFAULT_PARAMS: dict[str, dict[str, tuple[float, float]]] = {
    "pi": {
        "speed_kp": (1.0, 200.0),
        "speed_ki": (0.1, 100.0),
        "position_kp": (1.0, 300.0),
        "position_ki": (0.0, 50.0),
    },
    "fuzzy-pi": {
        "k_e": (1e-4, 0.1),
        "k_ec": (1e-6, 1e-2),
        "k_up": (0.0, 100.0),
        "k_ui": (0.0, 10.0),
        "speed_kp": (1.0, 200.0),
        "speed_ki": (0.1, 100.0),
    },
}


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "tune",
        help="tune PI / fuzzy-PI gains by differential evolution (nominal or robust)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--controller", choices=["pi", "fuzzy-pi"], default="pi", help="speed controller (default pi)")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=LOW:HIGH",
        help="a float option and its range (repeatable; default: both PI loops' gains, "
        "or the fuzzy factors and K_P0, K_I0); for a fuzzy PI also mf:VARIABLE:SET:K "
        "(a membership parameter) and rule:N:OUTPUT (a rule's consequent set)",
    )
    p.add_argument(
        "--fuzzy-system",
        type=Path,
        default=None,
        metavar="FILE",
        help="the .fis/.fcl/.fll system that mf: and rule: parameters tune (default: the paper's)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="fix a float option of the starting cascade (repeatable), e.g. position_kp=300",
    )
    p.add_argument("--objective", default="iae", help="iae|ise|itae|lag|max_error|effort, or weights: iae=1,lag=100")
    p.add_argument("--samples", type=int, default=0, help="perturbed plants (0: nominal)")
    p.add_argument("--statistic", default="mean", help="robust fold: mean, worst or a quantile in (0, 1)")
    p.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    p.add_argument("--budget", type=int, default=300, help="evaluations (default 300)")
    p.add_argument("--threads", type=int, default=None, help="threads (default: all cores)")
    p.add_argument(
        "--min-phase-margin", type=float, default=None, metavar="DEG", help="both loops' phase margin at rest"
    )
    p.add_argument("--max-u", type=float, default=None, help="|u| limit over the runs")
    p.add_argument("--record-step", type=float, default=1e-4, help="grid of the runs, s (default 1e-4)")
    p.add_argument("--out", type=Path, default=Path("prp3-out/tune"), help="output folder")
    p.add_argument("--study", choices=["paper"], default=None, help="the paper's question (see above)")
    p.add_argument("--format", choices=["png", "svg"], default="png", help="figure format")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def _params(texts: list[str], controller: str) -> dict[str, tuple[float, float]]:
    from . import UsageError

    if not texts:
        return dict(DEFAULT_PARAMS[controller])
    out: dict[str, tuple[float, float]] = {}
    for text in texts:
        name, sep, rng = text.partition("=")
        low, colon, high = rng.partition(":")
        try:
            if not (sep and colon):
                raise ValueError
            out[name.strip()] = (float(low), float(high))
        except ValueError:
            raise UsageError(f"--param {text!r}: expected NAME=LOW:HIGH") from None
    return out


def _fixed(texts: list[str]) -> dict[str, float]:
    from . import UsageError

    out: dict[str, float] = {}
    for text in texts:
        name, sep, value = text.partition("=")
        try:
            if not sep:
                raise ValueError
            out[name.strip()] = float(value)
        except ValueError:
            raise UsageError(f"--set {text!r}: expected NAME=VALUE (a number)") from None
    return out


def _objective(text: str) -> str | dict[str, float]:
    from . import UsageError

    if "=" not in text:
        return text
    try:
        return {k.strip(): float(v) for k, v in (part.split("=") for part in text.split(","))}
    except ValueError:
        raise UsageError(f"--objective {text!r}: expected NAME or NAME=WEIGHT,...") from None


def _statistic(text: str) -> str | float:
    try:
        return float(text)
    except ValueError:
        return text


def _margins(cascade: Any) -> dict[str, Any] | str:
    from .. import tune
    from ..errors import InvalidParameterError

    try:
        m = tune.margins(cascade)
    except InvalidParameterError as exc:
        return str(exc)
    keep = ("gain_margin", "phase_margin_deg", "crossover_rad_s", "delay_margin_s", "bandwidth_rad_s", "stable")
    return {loop: {k: getattr(getattr(m, loop), k) for k in keep} for loop in ("speed", "position")} | {
        "linearised": m.linearised
    }


def _json_safe(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if isinstance(x, dict):
        return {str(k): _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    return x


def summary(result: Any, legs: list[int]) -> dict[str, Any]:
    """summary.json's content: the result, and margins and metrics before and after."""
    keep = ("lag_s", "mean_error_deg", "max_abs_error_deg", "peak_effort")
    d = result.to_dict()
    d["margins"] = {"before": _margins(result.baseline()), "after": _margins(result.cascade())}
    metrics = result.compare(legs)
    d["metrics"] = {
        label: {leg: ({k: m[k] for k in keep} if isinstance(m, dict) else m) for leg, m in runs.items()}
        for label, runs in metrics.items()
    }
    return dict(_json_safe(d))


def _figures(result: Any, out: Path, fmt: str) -> None:
    import matplotlib.pyplot as plt

    from .. import tune

    fig = result.plot()
    fig.savefig(out / f"convergence.{fmt}")
    plt.close(fig)
    try:
        fig = tune.margins(result.cascade()).plot()
        fig.savefig(out / f"bode.{fmt}")
        plt.close(fig)
    except ValueError:
        pass  # a sampled cascade has no margins to plot
    fig = result.plot("tracking")
    fig.savefig(out / f"tracking.{fmt}")
    plt.close(fig)


def tune_one(args: argparse.Namespace, controller: str, params: dict[str, Any], out: Path, samples: int) -> Any:
    """One optimisation of ``samples`` plants (0: nominal) into ``out`` (resumable), with its files."""
    from .. import fuzzy, paper, tune

    system = getattr(args, "fuzzy_system", None)
    out.mkdir(parents=True, exist_ok=True)
    constraints = {"min_phase_margin_deg": args.min_phase_margin, "max_abs_u": args.max_u}
    result = tune.optimise(
        paper.cascade(controller, **_fixed(args.set)),  # type: ignore[arg-type]
        params,
        objective=_objective(args.objective),
        constraints=constraints,
        samples=samples,
        seed=args.seed,
        budget=args.budget,
        statistic=_statistic(args.statistic),
        record_step_s=args.record_step,
        threads=args.threads,
        progress=False if args.quiet else None,
        checkpoint=out / "checkpoint.jsonl",
        fuzzy_system=None if system is None else fuzzy.load(system),
    )
    result.to_csv(out / "history.csv")
    result.to_preset(out / "tuned.toml")
    if result.fuzzy_system() is None:
        result.to_scenario(out / "tuned-scenario.toml")  # a sweep takes surfaces by name only
    (out / "summary.json").write_text(json.dumps(summary(result, [1, 3]), indent=2) + "\n")
    if not args.no_plots:
        _figures(result, out, args.format)
    return result


def run(args: argparse.Namespace) -> int:
    from . import UsageError

    if args.budget < 1:
        raise UsageError(f"--budget = {args.budget}: allowed an integer >= 1")
    if args.study == "paper":
        from .tune_study import run_study

        return run_study(args)
    result = tune_one(args, args.controller, _params(args.param, args.controller), args.out, args.samples)
    state = "interrupted; best so far" if result.interrupted else "best"
    print(f"{state}: {result.best} cost {result.cost:.6g} (baseline {result.baseline_cost:.6g}); wrote {args.out}")
    return 130 if result.interrupted else 0
