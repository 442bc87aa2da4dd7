"""14 — A gain study in one call: many fuzzy-PI cascades on one reference.

`prp3.servo.simulate_many` runs a list of cascades; those sharing a structure advance
together in the servo's vectorised batch, eight at a time, each result the one
`Cascade.simulate` gives, bit for bit.
"""

import time

import numpy as np

import prp3

# The paper's joint-3 reference, 0.3 s on the metrics' 10⁻⁵ s grid.
robot, path = prp3.paper.robot(), prp3.paper.gate_path()
jt = robot.joint_trajectory(path.sample(n=30001))
t, q = jt.t, jt.motor_angle[:, 2]

# The speed PI's rest gain K_P0 from 30 to 50 (the paper: 40), everything else the preset.
gains = np.linspace(30.0, 50.0, 8)
cascades = [prp3.paper.cascade("fuzzy-pi", speed_kp=float(k)) for k in gains]
t0 = time.perf_counter()
results = prp3.servo.simulate_many(cascades, t, q)
print(f"{len(cascades)} fuzzy-PI runs of 0.3 s in {time.perf_counter() - t0:.2f} s")
for k, r in zip(gains, results, strict=True):
    m = r.metrics()
    lag, rms = m["lag_s"] * 1e3, m["rms_error_deg"]
    print(f"K_P0 = {k:5.2f}: lag {lag:6.2f} ms, rms error {rms:.4f} deg, K_P in [{r.kp.min():.1f}, {r.kp.max():.1f}]")

# The same numbers, to the bit, as running them one by one.
assert np.array_equal(results[3].output, cascades[3].simulate(t, q).output)
