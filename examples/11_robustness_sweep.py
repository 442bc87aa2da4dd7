"""11 — Is the fuzzy PI "more adaptive to the unstable factors" than the PI? A paired
Monte Carlo sweep: every sample perturbs the motor's coefficients (±20 %) and the robot's
geometry, and runs both controllers on that same perturbation.

Joint 3 only, 4 samples, so that the example runs in seconds; ``prp3 sweep`` runs the full
default study (joints 1 and 3, the platform error, 100 samples). The servo preset's readings
of section 3 apply (``options={"output_scaling": "raw"}`` tries the literal one); a sample
whose loop is unstable or diverges is a failure record, not an abort.
"""

import os
from pathlib import Path

import prp3
from prp3 import sweep

study = sweep.Study("servo", ("pi", "fuzzy-pi"), options={"joints": "3"})
spreads = [sweep.parse_spread(s) for s in ("plant.b1=20%", "plant.a3=20%", "plant.a2=20%")]
spreads.append(sweep.normal("geometry.link_length", 0.0, 0.5, mode="offset"))

result = sweep.run(study, spreads, samples=4, seed=2026, progress=True)
print(result.summary())
print(f"prp3 {result.version}, seed {result.seed}: rerun for the same bits on any machine")

out = Path(os.environ.get("PRP3_EXAMPLE_OUT", "."))
result.to_csv(out / "results.csv")
try:
    fig = result.plot("paired")
except ImportError:
    fig = None
if fig is not None:
    fig.savefig(out / "sweep_paired.png", dpi=100)
    print("wrote", out / "results.csv", "and", out / "sweep_paired.png")
assert isinstance(result, prp3.sweep.SweepResult)

# Beyond the paper: velocity feedforward on the planner's rates, under the same spread
# (the PI alone, a few ms a sample). Does it keep removing the lag on a perturbed motor?
ff = sweep.run(
    sweep.Study("servo", ("pi",), options={"joints": "3"}),
    [*spreads, sweep.choice("feedforward.velocity", (0.0, 1.0))],
    samples=8,
    seed=2026,
)
k = ff.drawn[:, list(ff.parameters).index("feedforward.velocity")]
lag = ff.metric("pi", "j3.lag_s")
for on in (0.0, 1.0):
    print(f"feedforward {on:.0f}: lag {1e3 * lag[k == on].min():.2f}-{1e3 * lag[k == on].max():.2f} ms")
