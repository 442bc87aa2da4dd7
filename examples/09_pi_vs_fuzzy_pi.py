"""09 — PI against fuzzy PI on joints 3 and 1 of the paper's robot (Figs. 12–14).

The joint references come from the paper's gate path through the robot's inverse
kinematics, inside Rust. Prints each run's metrics beside the paper's numbers and writes
the figures under $PRP3_EXAMPLE_OUT (or the current directory) when matplotlib is there.
"""

import os
from pathlib import Path

import prp3

PAPER = {  # section 4: (mean error deg, lag s) per (controller, joint)
    ("pi", 3): (-1.4139, 0.040),
    ("pi", 1): (9.9592, 0.037),
    ("fuzzy-pi", 3): (-0.8503, 0.010),
    ("fuzzy-pi", 1): (2.2869, 0.005),
}

runs = {}
for leg in (3, 1):
    for controller in ("pi", "fuzzy-pi"):
        res = prp3.paper.cascade(controller).simulate_leg(leg)
        runs[(controller, leg)] = res
        m = res.metrics()
        pm, pl = PAPER[(controller, leg)]
        print(
            f"joint {leg} {controller:8s}: mean {m['mean_error_deg']:+9.4f} deg (paper {pm:+.4f}), "
            f"lag {m['lag_s'] * 1e3:5.2f} ms (paper {pl * 1e3:.0f}), "
            f"K_P in [{m['kp_min']:.1f}, {m['kp_max']:.1f}]"
        )

try:
    from prp3.plot import servo as splot
except ImportError:  # pragma: no cover
    splot = None
if splot is not None:
    try:
        out = Path(os.environ.get("PRP3_EXAMPLE_OUT", "."))
        for leg, name in ((3, "fig12.png"), (1, "fig13.png")):
            fig = splot.tracking_figure({c: runs[(c, leg)] for c in ("pi", "fuzzy-pi")}, leg=leg)
            fig.savefig(out / name)
        fig = splot.error_figure({f"{c}, joint {j}": r for (c, j), r in runs.items()})
        fig.savefig(out / "fig14.png")
        print("wrote fig12.png, fig13.png, fig14.png to", out)
    except ImportError:
        print("matplotlib not installed: no figures")
