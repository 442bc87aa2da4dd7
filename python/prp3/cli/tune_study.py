"""``prp3 tune --study paper``: does any fuzzy PI beat the best PI on this robot? Each
case tuned under the same objective and budget, nominally and over perturbed plants;
a table in ``study.md`` and every number in ``study.json``."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

#: Robust plants when ``--samples`` is not given.
STUDY_SAMPLES = 32


def cases() -> dict[str, tuple[str, dict[str, tuple[float, float]], str]]:
    """The study's cases: controller, parameters, what is tuned."""
    from .tune import DEFAULT_PARAMS

    pi, fz = DEFAULT_PARAMS["pi"], DEFAULT_PARAMS["fuzzy-pi"]
    position = {k: pi[k] for k in ("position_kp", "position_ki")}
    return {
        "pi": ("pi", dict(pi), "(a) PI: both loops' gains"),
        "fuzzy-pi": ("fuzzy-pi", dict(fz), "(b) fuzzy PI: K_e, K_ec, K_up, K_ui, K_P0, K_I0"),
        "pi-feedforward": ("pi", dict(pi, velocity_feedforward=(0.0, 1.5)), "(c) PI + velocity feedforward"),
        "fuzzy-pi-both-loops": ("fuzzy-pi", dict(fz, **position), "(b') fuzzy PI and the position PI"),
    }


def _row(name: str, mode: str, what: str, result: Any, summary: dict[str, Any]) -> dict[str, Any]:
    after = summary["metrics"]["after"]
    margins = summary["margins"]["after"]
    leg3 = after.get("leg3", {}) if isinstance(after.get("leg3"), dict) else {}
    pm = margins if isinstance(margins, dict) else {}
    return {
        "case": name,
        "mode": mode,
        "what": what,
        "cost_deg_s": result.cost,
        "baseline_cost_deg_s": result.baseline_cost,
        "feasible": result.feasible,
        "evaluations": result.evaluations,
        "lag_leg3_s": leg3.get("lag_s", math.nan),
        "mean_error_leg3_deg": leg3.get("mean_error_deg", math.nan),
        "speed_pm_deg": pm.get("speed", {}).get("phase_margin_deg", math.nan),
        "position_pm_deg": pm.get("position", {}).get("phase_margin_deg", math.nan),
        "best": result.best,
    }


def _table(rows: list[dict[str, Any]]) -> str:
    head = (
        "| case | mode | IAE (deg·s) | baseline | lag leg 3 (ms) | mean error leg 3 (deg) "
        "| speed PM (deg) | position PM (deg) | best |"
    )
    lines = [head, "|" + "---|" * 9]
    for r in rows:
        best = ", ".join(f"{k} = {v:.4g}" for k, v in r["best"].items())
        lines.append(
            f"| {r['what']} | {r['mode']} | {r['cost_deg_s']:.5g} | {r['baseline_cost_deg_s']:.5g} | "
            f"{1e3 * float(r['lag_leg3_s']):.3g} | {float(r['mean_error_leg3_deg']):.4g} | "
            f"{float(r['speed_pm_deg']):.3g} | {float(r['position_pm_deg']):.3g} | {best} |"
        )
    return "\n".join(lines)


def run_study(args: argparse.Namespace) -> int:
    """Tune every case nominally and robustly into ``OUT/<case>-<mode>/``; write the tables."""
    from .tune import _json_safe, _params, summary, tune_one

    samples = args.samples or STUDY_SAMPLES
    # --param overrides a range in every case that tunes that option.
    overrides = _params(args.param, "pi") if args.param else {}
    rows = []
    for name, (controller, params, what) in cases().items():
        params = {k: overrides.get(k, v) for k, v in params.items()}
        for mode, n in (("nominal", 0), (f"robust ({samples} plants, {args.statistic})", samples)):
            out = args.out / f"{name}-{'nominal' if n == 0 else 'robust'}"
            result = tune_one(args, controller, params, out, n)
            rows.append(_row(name, mode, what, result, summary(result, [3])))
            print(f"{what}, {mode}: IAE {result.cost:.6g} deg·s (baseline {result.baseline_cost:.6g})", flush=True)
            if result.interrupted:
                return 130
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "study.json").write_text(json.dumps(_json_safe(rows), indent=2, default=str) + "\n")
    (args.out / "study.md").write_text(_table(rows) + "\n")
    print(_table(rows))
    return 0
