"""10 — Why the paper's loop needs a continuous simulation, and a drive you could deploy.

As a sampled controller (ZOH plant, forward-Euler PI) the paper's speed loop is stable
only for steps below ≈ 3.1·10⁻⁸ s: prp3 checks before it runs and names that step. A
realistic 20 kHz drive with a retuned speed PI, a computation delay, saturation with
anti-windup and a 17-bit encoder tracks the same reference.
"""

import numpy as np

import prp3

t = np.linspace(0.0, 0.3, 3001)
g = np.clip((t - 0.05) / 0.2, 0.0, 1.0)
q_ref = 100.0 * g**3 * (10 - 15 * g + 6 * g**2)

sampled = prp3.paper.cascade("pi", method="sampled", step_s=1e-6)
try:
    sampled.simulate(t, q_ref)
except prp3.UnstableLoopError as err:
    print("refused:", err)
    print(f"largest stable step {err.max_stable_step:.3e} s")

try:
    prp3.paper.cascade("pi", method="sampled", step_s=5e-8, allow_unstable=True).simulate(t, q_ref)
except prp3.DivergenceError as err:
    print(f"forced run diverged at t = {err.time:.5f} s")

drive = prp3.paper.digital_drive("pi", seed=1, speed_noise_deg_s=0.5)
m = drive.simulate(t, q_ref).metrics()
print(
    f"digital drive (20 kHz): lag {m['lag_s'] * 1e3:.2f} ms, rms {m['rms_error_deg']:.3f} deg, "
    f"peak |u| {m['peak_effort']:.3f}"
)
# Feedforward reads the reference's rate: pass the planner's (the same quintic's).
q_dot_ref = prp3.Quintic(100.0, 0.2).sample(t - 0.05).velocity
m = prp3.paper.digital_drive("pi", velocity_feedforward=1.0).simulate(t, q_ref, q_dot_ref).metrics()
print(f"  with velocity feedforward: lag {m['lag_s'] * 1e3:.2f} ms, rms {m['rms_error_deg']:.3f} deg")

# The drive's fuzzy PI, its factors retuned with the speed PI (see digital_drive's docs).
m = prp3.paper.digital_drive("fuzzy-pi", velocity_feedforward=1.0).simulate(t, q_ref, q_dot_ref).metrics()
print(
    f"  fuzzy PI, with feedforward: lag {m['lag_s'] * 1e3:.2f} ms, rms {m['rms_error_deg']:.3f} deg, "
    f"K_P in [{m['kp_min']:.2e}, {m['kp_max']:.2e}], {m['kp_swings']:.0f} swings"
)
# Its differenced ec makes the gains chatter; a 1 ms low-pass on ec, as a drive filters a
# derivative, calms them without changing the tracking.
m = (
    prp3.paper.digital_drive("fuzzy-pi", velocity_feedforward=1.0, ec_filter_s=1e-3)
    .simulate(t, q_ref, q_dot_ref)
    .metrics()
)
print(f"  the same with ec_filter_s = 1 ms: rms {m['rms_error_deg']:.3f} deg, {m['kp_swings']:.0f} swings")
