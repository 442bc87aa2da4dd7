"""13 — Redo the paper's study from Python and read the numbers beside the paper's.

The same as `prp3 reproduce --no-readings`, without the figures: plan the gate path,
compute the joint references, simulate joints 1-3 under PI and fuzzy PI, and compare.
"""

import os
from pathlib import Path

import prp3.reproduce as rp
from prp3.paper.results import RESULTS
from prp3.reproduce.report import ours
from prp3.reproduce.verdict import verdict

preset = rp.load("paper")
outcome = rp.run_preset(preset, legs=(3, 1))
for n in RESULTS:
    if n.key == "adjustment_time_s":
        continue
    v = ours(outcome, n)
    print(f"{n.key:18s} joint {n.joint} {n.controller:8s} paper {n.value:9.4g}  prp3 {v:9.4g}  {verdict(v, n.value)}")

# The whole report, as the command writes it (figures off to keep the example quick).
out = Path(os.environ.get("PRP3_EXAMPLE_OUT", ".")) / "report"
_, written = rp.run("paper", out, readings=False, plots=False)
print("wrote", ", ".join(written.files), "to", out)
