"""01 — The 3-4-5 quintic: size a move by time, peak velocity or peak acceleration.

The paper sizes its moves by the peak acceleration (eq. 6): T = sqrt(10/sqrt(3) * S / a_max).
"""

import numpy as np

import prp3

# A 610 mm traverse in 0.2 s (the paper preset's S2).
q = prp3.Quintic(distance=610.0, duration=0.2)
print(f"{q}: peak v = {q.peak_velocity / 1000:.3f} m/s, peak a = {q.peak_acceleration / 1000:.1f} m/s^2")

# The same distance sized by limits instead.
by_a = prp3.Quintic.from_peak_acceleration(610.0, a_max=50_000.0)  # 50 m/s^2
by_v = prp3.Quintic.from_peak_velocity(610.0, v_max=3_000.0)  # 3 m/s
both = prp3.Quintic.from_limits(610.0, v_max=3_000.0, a_max=50_000.0)
print(f"T by a_max {by_a.duration:.4f} s, by v_max {by_v.duration:.4f} s, both {both.duration:.4f} s")

# Sampling is vectorised and closed-form; times outside [0, T] hold the end state.
s = q.sample(np.linspace(0.0, 0.25, 6))
print("position (mm):", np.round(s.position, 3))
print("jerk (m/s^3):", np.round(s.jerk / 1000, 1))

# The 4-5-6-7 profile has zero jerk at both ends, at the cost of higher peaks.
sep = prp3.Septic(610.0, 0.2)
print(f"septic: peak a = {sep.peak_acceleration / 1000:.1f} m/s^2, jerk at t=0: {sep.sample(0.0).jerk}")
