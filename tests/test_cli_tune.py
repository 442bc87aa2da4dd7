"""``prp3 tune``: files written, a rerun resumes to the same result, bad input exits 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import prp3
from prp3.cli import main

FAST = ["--budget", "12", "--record-step", "5e-4", "--quiet", "--no-plots"]


def test_tune_writes_its_files_and_resumes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["tune", "--param", "speed_kp=1:100", "--param", "position_kp=5:200", "--out", str(tmp_path), *FAST]
    assert main(args) == 0
    for name in ("tuned.toml", "tuned-scenario.toml", "history.csv", "summary.json", "checkpoint.jsonl"):
        assert (tmp_path / name).stat().st_size > 0
    first = json.loads((tmp_path / "summary.json").read_text())
    assert first["cost"] < first["baseline_cost"]
    assert first["margins"]["before"]["speed"]["phase_margin_deg"] == pytest.approx(0.5425, abs=1e-4)
    # The rerun replays the checkpoint: same best, same cost.
    assert main(args) == 0
    again = json.loads((tmp_path / "summary.json").read_text())
    assert again["best"] == first["best"] and again["cost"] == first["cost"]
    # The preset reproduces the cost.
    tuned = prp3.paper.cascade("pi", **first["best"])
    r = prp3.tune.optimise(
        tuned, {"speed_kp": (1.0, 100.0)}, budget=1, polish=False, record_step_s=5e-4, progress=False
    )
    assert r.baseline_cost == first["cost"]
    assert "best:" in capsys.readouterr().out
    # The scenario runs as a sweep, with the tuned gains as its nominal values.
    sweep_out = tmp_path / "sweep"
    code = main(
        [
            "sweep",
            "--scenario",
            str(tmp_path / "tuned-scenario.toml"),
            "--samples",
            "2",
            "--out",
            str(sweep_out),
            "--no-plots",
            "--quiet",
        ]
    )
    assert code == 0 and (sweep_out / "summary.json").exists()


def test_tune_figures(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    args = [
        "tune",
        "--param",
        "speed_kp=10:60",
        "--out",
        str(tmp_path),
        "--budget",
        "6",
        "--record-step",
        "5e-4",
        "--quiet",
    ]
    assert main(args) == 0
    for name in ("convergence.png", "bode.png", "tracking.png"):
        assert (tmp_path / name).stat().st_size > 0


@pytest.mark.parametrize(
    "bad",
    [
        ["--param", "speed_kq=1:2"],
        ["--param", "speed_kp=2:1"],
        ["--param", "speed_kp=1-2"],
        ["--budget", "0"],
        ["--objective", "iaee"],
        ["--statistic", "median"],
    ],
)
def test_tune_bad_input_exits_2(tmp_path: Path, bad: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tune", "--out", str(tmp_path), "--quiet", "--no-plots", "--budget", "5", *bad]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("prp3 tune: error:")


def test_tune_set_fixes_an_option(tmp_path: Path) -> None:
    args = ["tune", "--param", "speed_kp=10:60", "--set", "position_kp=300", "--out", str(tmp_path), *FAST]
    assert main(args) == 0
    assert "position_kp = 300.0" in (tmp_path / "tuned.toml").read_text()
    assert main(["tune", "--set", "position_kp", "--out", str(tmp_path / "b"), *FAST]) == 2


def test_study_writes_its_table(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The study's plumbing on one cheap case (the full study takes minutes: docs/tuning.md)."""
    from prp3.cli import tune_study

    monkeypatch.setattr(tune_study, "cases", lambda: {"pi": ("pi", {"speed_kp": (10.0, 60.0)}, "(a) PI")})
    args = ["tune", "--study", "paper", "--samples", "2", "--out", str(tmp_path), *FAST]
    assert main(args) == 0
    rows = json.loads((tmp_path / "study.json").read_text())
    assert [r["mode"] for r in rows] == ["nominal", "robust (2 plants, mean)"]
    assert all(r["cost_deg_s"] <= r["baseline_cost_deg_s"] for r in rows)  # the preset is in the population
    assert "| (a) PI | nominal |" in (tmp_path / "study.md").read_text()
    assert (tmp_path / "pi-robust" / "tuned.toml").exists()
