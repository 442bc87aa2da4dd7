"""24 — Tuning the fuzzy PI's own system (prp3.tune.optimise with ``mf:`` and ``rule:``
parameters, as MATLAB's ``tunefis``): the centres of E's outer gaussians, the width of
EC's ZO and the consequent ΔK_P of the rule (E, EC) = (ZO, ZO), with K_up, minimising
the IAE over joints 1 and 3 of the paper path.

Each candidate system is tabulated on a 201 × 201 surface that the cascade's ``surface``
option takes; ``result.fuzzy_system()`` is the tuned system and ``to_preset`` writes it
beside the preset. A short budget and a coarse 0.5 ms grid keep this quick.
"""

import os
from pathlib import Path

import prp3

out = Path(os.environ.get("PRP3_EXAMPLE_OUT", "."))
params = {
    "mf:E:NB:1": (-6.5, -5.0),  # centre (MATLAB gaussmf [sigma c]: parameter 1)
    "mf:E:PB:1": (5.0, 6.5),
    "mf:EC:ZO:0": (0.4, 1.5),  # width sigma
    "rule:25:dKp": (1, 7),  # rule 25 is (ZO, ZO); its dKp set, 1 = NB ... 7 = PB
    "k_up": (0.0, 40.0),
}
r = prp3.tune.optimise("fuzzy-pi", params, budget=30, popsize=2, seed=3, record_step_s=5e-4, progress=False)
print(f"IAE {r.cost:.6g} deg·s (the paper's system on the same surface: {r.baseline_cost:.6g}); {r.evaluations} runs")
for name, value in r.best.items():
    print(f"  {name:12} = {value:.4g}")
tuned = r.fuzzy_system()
print("tuned NB of E:", tuned.inputs[0].sets[0])
r.to_preset(out / "24_tuned.toml")
print("wrote", ", ".join(sorted(p.name for p in out.glob("24_tuned*"))))
