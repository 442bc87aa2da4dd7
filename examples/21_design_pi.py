"""19 — PI design from specifications (prp3.tune.design_pi), like MATLAB's pidtune.

Design the speed loop of the paper's motor for a 2000 rad/s crossover with 60° of phase
margin, then the position loop, speed loop closed, for 200 rad/s and 70°; the margins of
the result are the targets. A margin the plant's phase leaves out of reach is refused
with the range that is reachable.
"""

import prp3
from prp3.errors import InvalidParameterError

speed = prp3.tune.design_pi(prp3.paper.cascade("pi"), loop="speed", crossover_rad_s=2000.0, phase_margin_deg=60.0)
print(
    f"speed PI: K_P = {speed.kp:.5g} u per deg/s, K_I = {speed.ki:.5g} u per deg "
    f"(plant phase {speed.plant_phase_deg:.2f} deg)"
)
position = prp3.tune.design_pi(speed.cascade(), loop="position", crossover_rad_s=200.0, phase_margin_deg=70.0)
print(f"position PI: K_pp = {position.kp:.5g} 1/s, K_pi = {position.ki:.5g} 1/s^2")
tuned = position.cascade()
m = prp3.tune.margins(tuned)
print(
    f"margins: speed PM {m.speed.phase_margin_deg:.6f} deg at {m.speed.crossover_rad_s:.6f} rad/s; "
    f"position PM {m.position.phase_margin_deg:.6f} deg at {m.position.crossover_rad_s:.6f} rad/s"
)
for label, c in (("paper", prp3.paper.cascade("pi")), ("designed", tuned)):
    print(f"{label:9} lag on leg 3: {1e3 * c.simulate_leg(3).metrics()['lag_s']:.2f} ms")
try:
    prp3.tune.design_pi(prp3.paper.cascade("pi"), loop="speed", crossover_rad_s=2000.0, phase_margin_deg=170.0)
except InvalidParameterError as exc:
    print("refused:", exc)
