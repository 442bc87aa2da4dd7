"""`prp3 plan` and `prp3 sweep`: plain numbers in their output, and without matplotlib
(or with --no-plots) their results still written, with one line saying so."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import prp3
from prp3.cli import main

_BLOCKED = "import sys; sys.modules['matplotlib'] = None; from prp3.cli import main; sys.exit(main(sys.argv[1:]))"


def _blocked(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    # matplotlib unimportable, as on an install without the [plot] extra.
    return subprocess.run([sys.executable, "-c", _BLOCKED, *args], cwd=cwd, capture_output=True, text=True, timeout=600)


def test_plan_prints_plain_numbers(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--out", str(tmp_path), "--samples", "101", "--no-plots"]) == 0
    out = capsys.readouterr().out
    assert "np.float64" not in out and "array(" not in out
    peaks = out.split("peak |v| per axis (x, y, z) ")[1].split(" m/s")[0]
    v, _ = prp3.paper.gate_path().peaks()
    np.testing.assert_allclose([float(x) for x in peaks.split(", ")], v / 1000, rtol=1e-3)
    assert "start=(305.0, 0.0, -450.0)" in out


def test_plan_without_matplotlib_writes_the_samples(tmp_path: Path) -> None:
    proc = _blocked("plan", "--out", "o", "--samples", "51", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert [line for line in proc.stderr.splitlines() if "matplotlib" in line] == [
        "prp3 plan: matplotlib is not installed, writing the results without figures "
        "(pip install 'prp3[plot]' for them)"
    ]
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["trajectory.csv"]


def test_sweep_without_matplotlib_writes_its_tables(tmp_path: Path) -> None:
    args = ("sweep", "--study", "gate", "--samples", "3", "--out", "o", "--quiet")
    proc = _blocked(*args, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert sum("matplotlib" in line for line in proc.stderr.splitlines()) == 1
    names = {p.name for p in (tmp_path / "o").iterdir()}
    assert {"results.csv", "failures.csv", "summary.json"} <= names and not any(n.endswith(".png") for n in names)


def test_the_readings_shipped_in_the_package_are_docs_readings() -> None:
    root = Path(__file__).resolve().parent.parent
    shipped = Path(prp3.__file__).parent / "data" / "readings.md"
    assert shipped.read_text(encoding="utf-8") == (root / "docs" / "readings.md").read_text(encoding="utf-8")
