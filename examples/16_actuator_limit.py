"""16 — An actuator limit on the paper's loop: does the fuzzy PI's limit cycle survive it?

The paper's loop has no actuator limit; under prp3's readings its fuzzy PI falls into a
limit cycle at the inner loop's ≈ 97 kHz in mid-move and asks for |u| up to ≈ 12 (the PI
needs 0.73). Limit |u| with anti-windup and see, at the preset's method (trapezoidal,
2·10⁻⁷ s): the limit is read at each step's start and held over it, as the gains are, so
it is first order where it switches. Each run is repeated at half the step to show how
far from converged it is.
"""

import numpy as np

import prp3

pi = prp3.paper.cascade("pi").simulate_leg(3).metrics()
print(f"{'PI, no limit':<38} peak |u| {pi['peak_effort']:5.2f}, rms error {pi['rms_error_deg']:.4f} deg")
for limit, anti_windup in [(None, "none"), (3.0, "clamping"), (1.0, "clamping"), (1.0, "back-calculation")]:
    options = {} if limit is None else dict(saturation=limit, anti_windup=anti_windup, back_calculation_gain=2000.0)
    run = prp3.paper.cascade("fuzzy-pi", **options).simulate_leg(3)
    half = prp3.paper.cascade("fuzzy-pi", step_s=1e-7, **options).simulate_leg(3)
    m = run.metrics()
    label = "fuzzy PI, " + ("no limit" if limit is None else f"|u| <= {limit:g}, {anti_windup}")
    first = f" from {m['kp_first_swing_s']:.4f} s" if m["kp_swings"] else ""
    print(
        f"{label:<38} peak |u| {m['peak_effort']:5.2f}, rms error {m['rms_error_deg']:.4f} deg, "
        f"K_P swings {m['kp_swings']:5.0f}{first}; "
        f"half the step moves the angle by {np.max(np.abs(half.output - run.output)):.1e} deg"
    )
# With clamping, |u| <= 1 keeps the cycle from starting and |u| <= 3 does not; the
# sampled loop at 2e-9 s agrees to 4e-6 deg. Back-calculation (k_b = 2000 /s) inside
# the cycle needs a finer step: its angle still moves by tenths of a degree.
