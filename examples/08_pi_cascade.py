"""08 — The paper's PI cascade on a joint reference you supply.

Position PI (28s + 1.8)/s → speed PI (K_P0 = 40, K_I0 = 3) → motor G(s) of Table 3. The
fixed-gain loop is linear, so prp3 discretises the *closed* loop exactly: a 0.3 s run on
a 10⁻⁵ s grid takes about a millisecond and matches a continuous-time reference to
~10⁻¹¹ deg. Prints the paper's metrics (both readings of its "adjustment time").
"""

import numpy as np

import prp3

t = np.linspace(0.0, 0.45, 4501)  # s
g = np.clip((t - 0.05) / 0.2, 0.0, 1.0)
q_ref = 100.0 * g**3 * (10 - 15 * g + 6 * g**2)  # a 0 → 100 deg quintic over [0.05, 0.25] s

pi = prp3.paper.cascade("pi")
res = pi.simulate(t, q_ref)  # a prp3.ServoResponse on the same times
m = res.metrics()
print(pi)
print(f"mean error {m['mean_error_deg']:+.4f} deg, rms {m['rms_error_deg']:.4f}, max {m['max_abs_error_deg']:.4f}")
print(f"lag {m['lag_s'] * 1e3:.2f} ms (least squares), velocity-peak delay {m['velocity_peak_delay_s'] * 1e3:.2f} ms")
print(
    f"adjustment time: reading 1 (from t=0) {m['adjustment_time_s']:.4f} s, "
    f"reading 2 (±2 % settling after the move) {m['settling_time_s']:.4f} s  (paper: 0.06 s)"
)

# Velocity feedforward (beyond the paper) removes most of the lag. It reads the
# reference's rate: give the planner's rates and accelerations with the samples, and the
# reference is interpolated by cubics that carry them (on the samples alone it is linear,
# its rate the segments' slopes and its acceleration zero).
move = prp3.Quintic(100.0, 0.2).sample(t - 0.05)  # the same quintic, from the planner
ff = prp3.paper.cascade("pi", velocity_feedforward=1.0)
m_ff = ff.simulate(t, q_ref, move.velocity, move.acceleration).metrics()
print(f"with velocity feedforward: lag {m_ff['lag_s'] * 1e3:.2f} ms, rms {m_ff['rms_error_deg']:.4f} deg")
