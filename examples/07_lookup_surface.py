"""07 — A precomputed lookup surface: the servo loop's O(1) gain schedule.

The surface tabulates both outputs on a grid and reports its own maximum error against
exact inference (measured at every cell centre and edge midpoint).
"""

import os
import time
from pathlib import Path

import numpy as np

import prp3

fis = prp3.paper.fis()
t0 = time.perf_counter()
surf = fis.surface()  # default grid: error ≤ 0.1 % of the 120 output range
print(surf, f"built in {time.perf_counter() - t0:.1f} s")
print("max error (ΔK_P, ΔK_I):", surf.max_error, "<= 0.12:", bool(np.all(surf.max_error <= 0.12)))

coarse = fis.surface(61)
cubic = fis.surface(61, method="bicubic")
print("61×61 bilinear error:", coarse.max_error, " bicubic:", cubic.max_error)

x = np.random.default_rng(2).uniform(-6, 6, (100_000, 2))
print("probe max |surface − exact|:", np.abs(surf.evaluate(x) - fis.evaluate(x)).max(axis=0))

out = os.environ.get("PRP3_EXAMPLE_OUT")
if out:
    p = Path(out) / "paper_surface.npz"
    surf.save(p)
    again = prp3.fuzzy.Surface.load(p)
    print("saved and reloaded:", again.shape, np.array_equal(again.evaluate(x[:5]), surf.evaluate(x[:5])))
