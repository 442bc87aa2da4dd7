"""``prp3 reproduce --tune-study``: the tuning study's section in the report and its rows in
metrics.json, the verdict read off the rows, and bad study files refused."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from prp3.cli import main
from prp3.reproduce.tuning import TuningStudyError, load_study, verdict

pytest.importorskip("scipy")


def _row(case: str, mode: str, cost: float) -> dict[str, object]:
    return {
        "case": case,
        "mode": mode,
        "what": f"({case})",
        "cost_deg_s": cost,
        "baseline_cost_deg_s": 17.7,
        "feasible": True,
        "evaluations": 10,
        "lag_leg3_s": 3e-3,
        "speed_pm_deg": 1.0,
        "best": {"speed_kp": 5.0},
    }


@pytest.mark.parametrize("fuzzy, word", [(1.0, "beats"), (3.0, "does not beat")])
def test_the_verdict_compares_the_best_of_each_kind(fuzzy: float, word: str) -> None:
    rows = [
        _row("pi", "nominal", 2.0),
        _row("fuzzy-pi", "nominal", 9.0),
        _row("fuzzy-pi-both-loops", "nominal", fuzzy),
        _row("pi-feedforward", "nominal", 1e-4),
    ]
    (line, why) = verdict(rows)
    assert f"(fuzzy-pi-both-loops) — {word} the best PI" in line
    assert f"{100 * (fuzzy - 2.0) / 2.0:+.3g} %" in line and "reaches 0.0001 deg·s" in line
    assert "position loop" in why


def test_an_infeasible_fuzzy_row_does_not_win() -> None:
    rows = [_row("pi", "nominal", 2.0), dict(_row("fuzzy-pi", "nominal", 1.0), feasible=False)]
    assert verdict(rows) == []


def test_reproduce_runs_the_study_into_a_folder_and_reports_it(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from prp3.cli import tune_study

    # Two cheap cases under the study's names (the real study takes minutes: docs/tuning.md).
    cheap = {"speed_kp": (10.0, 60.0)}
    monkeypatch.setattr(
        tune_study, "cases", lambda: {"pi": ("pi", cheap, "(a) PI"), "fuzzy-pi": ("pi", cheap, "(b) stand-in")}
    )
    study = tmp_path / "study"
    args = ["reproduce", "--no-readings", "--no-plots", "--quiet", "--tune-study", str(study)]
    assert main([*args, "--tune-budget", "6", "--tune-samples", "2", "--out", str(tmp_path / "a")]) == 0
    rows = load_study(study)
    assert [r["mode"] for r in rows] == ["nominal", "robust (2 plants, mean)"] * 2
    data = json.loads((tmp_path / "a" / "metrics.json").read_text())
    assert data["tuning"] == json.loads((study / "study.json").read_text())
    report = (tmp_path / "a" / "report.md").read_text()
    assert "## Does any fuzzy PI beat the best PI?" in report and "| (b) stand-in | nominal |" in report
    # A second run reads the study back instead of tuning again.
    (study / "pi-nominal" / "checkpoint.jsonl").unlink()
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    assert json.loads((tmp_path / "b" / "metrics.json").read_text())["tuning"] == data["tuning"]


def test_a_bad_study_file_is_one_line_and_status_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "study.json").write_text('[{"case": "pi"}]')
    with pytest.raises(TuningStudyError):
        load_study(tmp_path)
    args = ["reproduce", "--no-readings", "--no-plots", "--tune-study", str(tmp_path)]
    code = main([*args, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and "study.json" in err[-1] and len([ln for ln in err if "error" in ln]) == 1
