"""17 — Fuzzy files of other tools: MATLAB .fis, FCL (IEC, jFuzzyLogic, fuzzylite) and FLL.

Reads a system written in fuzzylite's FCL dialect, evaluates it exactly and at fuzzylite's
own convention (200 bin midpoints), writes it as .fis, .fcl and .fll by extension, and
reads each back. On the command line: `prp3 fuzzy info|eval|convert|plot FILE`.
"""

import os
import tempfile
from pathlib import Path

import numpy as np

import prp3

out = Path(os.environ.get("PRP3_EXAMPLE_OUT") or tempfile.mkdtemp())
fcl = out / "dimmer.fcl"
fcl.write_text(
    """FUNCTION_BLOCK dimmer
VAR_INPUT
  ambient: REAL;
END_VAR
VAR_OUTPUT
  power: REAL;
END_VAR
FUZZIFY ambient
  RANGE := (0.000 .. 1.000);
  TERM DARK := ZShape 0.100 0.450;
  TERM DIM := Bell 0.400 0.150 2.500;
  TERM BRIGHT := Sigmoid 0.650 20.000;
END_FUZZIFY
DEFUZZIFY power
  RANGE := (0.000 .. 2.000);
  TERM LOW := Triangle 0.000 0.300 0.800;
  TERM MEDIUM := Bell 1.000 0.250 3.000;
  TERM HIGH := (1.400, 0.000) (1.800, 1.000) (2.000, 1.000);
  METHOD : COG;
  ACCU : MAX;
  DEFAULT := nan;
END_DEFUZZIFY
RULEBLOCK
  ACT : MIN;
  RULE 1 : if ambient is DARK then power is HIGH
  RULE 2 : if ambient is DIM then power is MEDIUM
  RULE 3 : if ambient is BRIGHT then power is LOW with 0.8
END_RULEBLOCK
END_FUNCTION_BLOCK
"""
)
fis = prp3.fuzzy.load(fcl)  # the dialect is read from the file: fuzzylite's
print(fis)
print("DIM is", fis.inputs[0].sets[1])  # fuzzylite's Bell centre width slope -> gbellmf [a b c]
x = np.linspace(0.0, 1.0, 5)[:, None]
exact = fis.evaluate(x)[:, 0]
fuzzylite_way = fis.with_options(resolution=200, sampling="midpoint").evaluate(x)[:, 0]
print("ambient   exact      200 midpoints (fuzzylite)")
for a, e, s in zip(x[:, 0], exact, fuzzylite_way):
    print(f"{a:7.2f} {e:9.5f} {s:12.5f}")
for ext in prp3.fuzzy.FORMATS:
    path = out / f"dimmer.{ext}"
    fis.save(path)
    back = prp3.fuzzy.load(path)
    assert back == fis and np.array_equal(back.evaluate(x)[:, 0], exact)
    print(f"wrote and read back {path.name}")
# When no rule fires the output follows the file (DEFAULT := nan here), or the option.
print("no rule fired:", fis.no_rule_fired, "->", fis.with_options(no_rule_fired="middle").no_rule_fired)
