"""21 — The paper's question in miniature: does a tuned fuzzy PI beat a tuned PI?

Both tuned under the same objective (IAE on leg 3 here, to stay quick) and the same tiny
budget: the PI over both loops' gains, the fuzzy PI over its four factors and K_P0, K_I0
(its position PI is the paper's). ``prp3 tune --study paper`` is the full study
(docs/tuning.md has its numbers).
"""

import prp3
from prp3.cli.tune import DEFAULT_PARAMS

common = dict(joints=(3,), budget=12, popsize=1, seed=0, record_step_s=5e-4, polish=False, progress=False)
pi = prp3.tune.optimise("pi", DEFAULT_PARAMS["pi"], **common)
fuzzy = prp3.tune.optimise("fuzzy-pi", DEFAULT_PARAMS["fuzzy-pi"], **common)
for label, r in (("PI", pi), ("fuzzy PI", fuzzy)):
    infeasible = sum(not e.feasible for e in r.history)
    print(
        f"{label:8}: IAE {r.cost:.5g} deg·s (paper preset {r.baseline_cost:.5g}), "
        f"{infeasible} of {r.evaluations} infeasible"
    )
print("the fuzzy PI tunes the speed loop only; the lag is the position loop's, so it cannot close the gap")
