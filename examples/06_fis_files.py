"""06 — MATLAB .fis files: save, load, the shipped paper system, and MATLAB's 101-point mode.

prp3 computes the centroid without sampling error; MATLAB's evalfis sums 101 samples of
the output universe by default. `resolution=101` reproduces that discrete sum.
"""

import os
import tempfile
from importlib import resources
from pathlib import Path

import numpy as np

import prp3

out = Path(os.environ.get("PRP3_EXAMPLE_OUT") or tempfile.mkdtemp())
fis = prp3.paper.fis("corrected")
path = out / "paper_corrected.fis"
fis.save(path)
back = prp3.fuzzy.load(path)
print("round trip equal:", back == fis)
print(path.read_text().splitlines()[:14])

shipped = resources.files("prp3") / "data" / "paper_fuzzy_pi.fis"
print("shipped paper system equals prp3.paper.fis():", prp3.fuzzy.load(str(shipped)) == prp3.paper.fis())

x = np.random.default_rng(1).uniform(-6, 6, (20_000, 2))
exact = fis.evaluate(x)
for n in (101, 1001):
    diff = np.abs(fis.with_options(resolution=n).evaluate(x) - exact).max(axis=0)
    print(f"{n:5d} output points: max |Δ| vs exact = {diff.round(3)} (of a 120 range)")

# A malformed file gets the line and what was expected.
bad = out / "bad.fis"
bad.write_text(path.read_text().replace("NumMFs=7", "NumMFs=seven", 1))
try:
    prp3.fuzzy.load(bad)
except prp3.ParseError as err:
    print("ParseError:", err, "(line", err.line, ")")
