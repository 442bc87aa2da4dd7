"""18 — Stability margins of the paper's cascade: the speed loop and the position loop
with the speed loop closed (prp3.tune.margins), with a Bode plot.

The paper's speed PI (K_P = 40, K_I = 3) crosses over at ≈ 6·10⁵ rad/s with a phase
margin of ≈ 0.54°; the position loop crosses at ≈ 28 rad/s, which sets the lag. The
fuzzy PI is analysed at its gains at rest (flagged ``linearised``). python-control's
``stability_margins`` gives the same numbers (tests/test_tune.py).
"""

import os
from pathlib import Path

import prp3

out = Path(os.environ.get("PRP3_EXAMPLE_OUT", "."))
for controller in ("pi", "fuzzy-pi"):
    m = prp3.tune.margins(prp3.paper.cascade(controller))
    print(
        f"{controller}: speed gains analysed K_P = {m.gains.kp:.4g}, K_I = {m.gains.ki:.4g}, "
        f"linearised = {m.linearised}"
    )
    for name, loop in (("speed", m.speed), ("position", m.position)):
        print(
            f"  {name:8} loop: PM {loop.phase_margin_deg:7.3f} deg at {loop.crossover_rad_s:10.4g} rad/s, "
            f"GM {loop.gain_margin:8.4g}, delay margin {loop.delay_margin_s:.3g} s, "
            f"bandwidth {loop.bandwidth_rad_s:.4g} rad/s"
        )
slow = [p for p in prp3.tune.margins(prp3.paper.cascade("pi")).position.poles if abs(p.imag) < 1e-9]
print("real cascade poles, rad/s:", ", ".join(f"{p.real:.4g}" for p in sorted(slow, key=lambda p: p.real)))
try:
    fig = prp3.tune.margins(prp3.paper.cascade("pi")).plot()
    fig.savefig(out / "18_bode.png")
    print("wrote", out / "18_bode.png")
except ImportError as exc:
    print(exc)
