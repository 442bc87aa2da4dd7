"""05 — The paper's fuzzy PI rule base (section 3): evaluate, compare the typo variants,
and draw Figs. 8 and 9.

Inputs E, EC on [−6, 6], outputs ΔK_P, ΔK_I on [−60, 60], seven gaussian sets each,
tables 1 and 2, Mamdani min inference, centroid computed exactly.
"""

import os
from pathlib import Path

import numpy as np

import prp3

fis = prp3.paper.fis()  # table 2 as printed
print(fis)
grid = np.array([[0.0, 0.0], [3.0, -1.5], [-2.0, -4.0], [6.0, 6.0]])
for (e, ec), (dkp, dki) in zip(grid, fis.evaluate(grid)):
    print(f"E = {e:+.1f}, EC = {ec:+.1f}:  ΔK_P = {dkp:+8.3f}, ΔK_I = {dki:+8.3f}")

# The suspected typo of table 2 (row NM, column NS printed "PM"): the corrected variant.
fixed = prp3.paper.fis("corrected")
print("typo cell:", prp3.paper.fuzzy.TYPO)
printed, corrected = fis.evaluate([-2, -4])[1], fixed.evaluate([-2, -4])[1]
print("ΔK_I at (E, EC) = (−2, −4): printed", printed, "corrected", corrected)

# Inputs outside the universe are saturated (a quantiser); raw evaluation is MATLAB's.
print("E = 20 saturates to E = 6:", fis.evaluate([20, 0]), fis.evaluate([6, 0]))

out = os.environ.get("PRP3_EXAMPLE_OUT")
try:
    import matplotlib

    matplotlib.use("Agg")
except ImportError:
    matplotlib = None
if out and matplotlib is not None:
    fis.plot("membership").savefig(Path(out) / "fig8_membership.png", dpi=90)
    fis.plot("surface").savefig(Path(out) / "fig9_surfaces.png", dpi=90)
    print("wrote Figs. 8 and 9 to", out)
