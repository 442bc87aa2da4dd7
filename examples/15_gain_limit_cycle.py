"""15 — The fuzzy PI's gain limit cycle: see it, count it, plot it.

Under prp3's readings of the paper the fuzzy PI's speed error starts to oscillate at the
inner speed loop's ≈ 97 kHz in mid-move; EC = K_ec·ec saturates and K_P swings over its
whole range twice a period. Record finely enough to see it (10⁻⁶ s: ten samples a
period) and count the recorded swings with `ServoResponse.gain_swings`; the run counts
them itself at every gain update (`metrics()["kp_swings"]`).
"""

import os
from pathlib import Path

import numpy as np

import prp3

fuzzy = prp3.paper.cascade("fuzzy-pi").simulate_leg(3, record_step_s=1e-6)
sw = fuzzy.gain_swings()
print(f"joint 3: K_P swings {sw['swings']} times between < {sw['low']:.2f} and > {sw['high']:.2f}")
print(f"         the first at t = {sw['first_swing_s']:.4f} s (K_P in [{fuzzy.kp.min():.2f}, {fuzzy.kp.max():.2f}])")

# Before the first swing the gains are smooth; after it, the swings come at the inner
# loop's frequency: count them over one millisecond.
t0 = sw["first_swing_s"] + 0.01
window = (fuzzy.t >= t0) & (fuzzy.t < t0 + 1e-3)
side = np.sign(fuzzy.kp[window] - 0.5 * (sw["low"] + sw["high"]))
crossings = np.count_nonzero(np.diff(side) != 0)
print(f"         {crossings} crossings of mid-range in 1 ms from {t0:.3f} s: ≈ {crossings / 2 / 1e-3 / 1e3:.0f} kHz")

# Recorded every 10⁻⁵ s, the cycle aliases into a slow wobble and looks like far fewer
# swings. The run's own count, made at every gain update, does not depend on the recording.
coarse = prp3.paper.cascade("fuzzy-pi").simulate_leg(3, record_step_s=1e-5)
print(f"recorded every 1e-5 s instead: {coarse.gain_swings()['swings']} swings (aliased)")
m = coarse.metrics()
print(f"the run's count, any recording: {m['kp_swings']:.0f} swings from t = {m['kp_first_swing_s']:.4f} s")

# The joint hardly notices: its mean tracking error is the PI's to within about 10⁻⁵ deg.
mf, mp = fuzzy.metrics()["mean_error_deg"], prp3.paper.cascade("pi").simulate_leg(3).metrics()["mean_error_deg"]
print(f"mean error: fuzzy PI {mf:.4f} deg, PI {mp:.4f} deg, difference {mf - mp:.1e} deg")

try:
    import matplotlib.pyplot as plt
except ImportError:
    pass
else:
    fig, ax = plt.subplots(figsize=(7, 3))
    zoom = (fuzzy.t >= t0) & (fuzzy.t < t0 + 1e-4)
    ax.plot(fuzzy.t[zoom] * 1e3, fuzzy.kp[zoom], ".-", lw=0.8)
    ax.set(xlabel="t (ms)", ylabel="K_P", title="Fuzzy-PI K_P over 0.1 ms of the move, joint 3")
    fig.tight_layout()
    out = Path(os.environ.get("PRP3_EXAMPLE_OUT", "."))
    fig.savefig(out / "gain_limit_cycle.png", dpi=110)
    print(f"wrote {out / 'gain_limit_cycle.png'}")
