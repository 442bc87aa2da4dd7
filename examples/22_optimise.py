"""20 — Numerical tuning (prp3.tune.optimise): the PI cascade's four gains by scipy's
differential evolution, minimising the IAE over joints 1 and 3 of the paper path, with a
30° phase-margin floor on both loops, nominally and over 3 perturbed plants (±20 % on
every motor coefficient, the same plants for every candidate, worst case).

A short budget and a coarse 0.5 ms grid keep this quick; ``prp3 tune`` runs bigger ones.
"""

import os
from pathlib import Path

import prp3

out = Path(os.environ.get("PRP3_EXAMPLE_OUT", "."))
bounds = {"speed_kp": (0.01, 100.0), "speed_ki": (0.1, 100.0), "position_kp": (1.0, 300.0), "position_ki": (0.0, 50.0)}
floor = {"min_phase_margin_deg": 30.0}
common = dict(constraints=floor, budget=120, seed=1, record_step_s=5e-4, progress=False)
nominal = prp3.tune.optimise("pi", bounds, **common)
robust = prp3.tune.optimise("pi", bounds, samples=3, statistic="worst", **common)
for label, r in (("nominal", nominal), ("robust, worst of 3", robust)):
    gains = ", ".join(f"{k} = {v:.4g}" for k, v in r.best.items())
    m = prp3.tune.margins(r.cascade())
    print(
        f"{label:19}: IAE {r.cost:.4g} deg·s (paper gains {r.baseline_cost:.4g}; infeasible there: PM 0.54 deg), "
        f"{r.evaluations} evaluations; {gains}; "
        f"PM speed {m.speed.phase_margin_deg:.1f} deg, position {m.position.phase_margin_deg:.1f} deg"
    )
nominal.to_csv(out / "20_history.csv")
nominal.to_preset(out / "20_tuned.toml")
print("lag on leg 3 of the nominal best:", f"{1e3 * nominal.cascade().simulate_leg(3).metrics()['lag_s']:.2f} ms")
