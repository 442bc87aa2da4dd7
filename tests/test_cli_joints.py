"""``prp3 joints``: the CSV matches the library, bad input exits with code 2."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import prp3
from prp3.cli import main


def test_joints_csv_matches_the_library(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["joints", "--out", str(tmp_path), "--samples", "101", "--transmission", "2"])
    assert code == 0
    data = np.loadtxt(tmp_path / "joints.csv", delimiter=",", skiprows=1)
    assert data.shape == (101, 13)
    jt = prp3.paper.robot().joint_trajectory(prp3.paper.gate_path().sample(n=101))
    np.testing.assert_array_equal(data[:, 1:4], jt.q)
    np.testing.assert_array_equal(data[:, 7:10], jt.q_ddot)
    np.testing.assert_array_equal(data[:, 10:13], 2.0 * jt.q)
    header = (tmp_path / "joints.csv").read_text().splitlines()[0].split(",")
    # A clean header: one identifier per column, nothing else (pandas reads it as is).
    assert len(header) == 13 and all(h.isidentifier() for h in header), header
    assert header[0] == "t_s" and header[-1] == "motor3_deg"
    assert (tmp_path / "fig6.png").stat().st_size > 0
    out = capsys.readouterr().out
    assert "strokes" in out and "transmission 2 deg/mm" in out
    assert "np." not in out and "[" not in out.split("strokes")[1].splitlines()[0]


def test_joints_bad_input_exits_2(tmp_path: Path) -> None:
    assert main(["joints", "--out", str(tmp_path), "--samples", "1"]) == 2
    assert main(["joints", "--out", str(tmp_path), "--transmission", "0", "--no-plots"]) == 2
