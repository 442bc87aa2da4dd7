"""`prp3 reproduce` end to end: files, JSON shape, q1 ≡ q2, equality with the Python API,
and bad input (exit code 2, nothing half-written)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import prp3

FIGS = ["fig3", "fig4", "fig5", "fig6", "fig8", "fig9", "fig12", "fig13", "fig14"]


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(
        [sys.executable, "-m", "prp3", "reproduce", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )


@pytest.fixture(scope="module")
def run(reproduced: Path) -> tuple[Path, dict[str, Any]]:
    # Strict: NaN or Infinity literals are not JSON (jq and JSON.parse refuse them).
    return reproduced, json.loads((reproduced / "metrics.json").read_text(), parse_constant=_refuse)


def _refuse(constant: str) -> Any:
    raise ValueError(f"metrics.json holds {constant}, which is not JSON")


def test_files_exist(run: tuple[Path, dict[str, Any]]) -> None:
    out, _ = run
    for name in ["report.html", "report.md", "metrics.json"]:
        assert (out / name).stat().st_size > 0
    for fig in FIGS:
        assert (out / "figures" / f"{fig}.png").stat().st_size > 1000
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= len(FIGS)  # self-contained
    md = (out / "report.md").read_text()
    for word in ("reproduced", "Reading study", "-1.414", "9.959"):
        assert word in md
    assert not list(out.parent.glob(".out.*")), "staging folder left behind"


def test_reading_study_counts_each_readings_gain_swings(run: tuple[Path, dict[str, Any]]) -> None:
    out, data = run
    md = (out / "report.md").read_text()
    swings = int(data["joints"]["3"]["fuzzy-pi"]["kp_swings"])
    assert swings > 1000
    # The preset's row of the reading study carries the run's own count.
    assert f"K_P swings {swings}" in md


def test_json_shape(run: tuple[Path, dict[str, Any]]) -> None:
    _, data = run
    assert data["prp3_version"] == prp3.__version__
    assert data["preset"]["name"] == "paper"
    for leg in ("1", "2", "3"):
        for c in ("pi", "fuzzy-pi"):
            m = data["joints"][leg][c]
            for key in ("mean_error_deg", "rms_error_deg", "max_abs_error_deg", "lag_s", "adjustment_time_s"):
                assert key in m
    assert {p["key"] for p in data["paper"]} >= {"mean_error_deg", "lag_s", "adjustment_time_s"}
    assert len(data["comparison"]) >= 12
    assert all(row["verdict"] in ("reproduced", "close", "not reproduced") for row in data["comparison"])
    assert "table2_corrected" in data["readings"]


def test_legs_one_and_two_agree(run: tuple[Path, dict[str, Any]]) -> None:
    _, data = run
    for c in ("pi", "fuzzy-pi"):
        a, b = data["joints"]["1"][c], data["joints"]["2"][c]
        for key in ("mean_error_deg", "rms_error_deg", "lag_s"):
            assert a[key] == pytest.approx(b[key], rel=1e-9, abs=1e-9)


def test_numbers_equal_the_python_api(run: tuple[Path, dict[str, Any]]) -> None:
    _, data = run
    path = prp3.paper.gate_path()
    t = np.linspace(0.0, path.duration, int(round(path.duration / 1e-4)) + 1)
    jt = prp3.paper.robot().joint_trajectory(path.sample(t))
    for c, name in (("pi", "pi"), ("fuzzy-pi", "fuzzy-pi")):
        m = prp3.paper.cascade(name).simulate(jt.t, jt.motor_angle[:, 2]).metrics()
        got = data["joints"]["3"][c]
        for key in ("mean_error_deg", "rms_error_deg", "max_abs_error_deg", "lag_s"):
            assert got[key] == m[key], key


def test_non_empty_out_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "busy"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    proc = cli("--out", str(out), "--no-readings", cwd=tmp_path)
    assert proc.returncode == 2 and "not empty" in proc.stderr
    assert [p.name for p in out.iterdir()] == ["keep.txt"]


def test_unknown_preset(tmp_path: Path) -> None:
    proc = cli("--out", "o", "--preset", "nope", cwd=tmp_path)
    assert proc.returncode == 2 and "nope" in proc.stderr
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("toml", "needle"),
    [
        ("[path]\nlfit = 3\n", "path.lfit"),
        ("[paths]\nlift = 3\n", "paths"),
        ("[path]\nlift = -1.0\n", "lift"),
        ("[simulation]\nrecord_step_s = 0.0\n", "record_step_s"),
        ("[servo]\nspeed_kpp = 1.0\n", "speed_kpp"),
        ("not toml at all [", "TOML"),
    ],
)
def test_bad_preset_file(tmp_path: Path, toml: str, needle: str) -> None:
    f = tmp_path / "bad.toml"
    f.write_text(toml)
    proc = cli("--out", "o", "--preset", str(f), "--no-readings", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr
    assert not (tmp_path / "o").exists()
    assert not list(tmp_path.glob(".o.*"))


def test_oversized_preset_file_is_refused_unread(tmp_path: Path) -> None:
    f = tmp_path / "big.toml"
    with f.open("wb") as fh:
        fh.truncate(17 << 20)  # sparse
    proc = cli("--out", "o", "--preset", str(f), "--no-readings", cwd=tmp_path)
    assert proc.returncode == 2 and "16 MiB" in proc.stderr, proc.stderr


def test_unwritable_out(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    proc = cli("--out", str(blocker / "sub"), "--no-readings", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr


def test_a_toml_preset_runs(tmp_path: Path) -> None:
    f = tmp_path / "short.toml"
    f.write_text('base = "adept"\n[simulation]\njoints = [3]\n')
    proc = cli("--out", "o", "--preset", str(f), "--no-readings", "--json", "--quiet", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert set(data["joints"]) == {"3"}
    assert data["preset"]["path"]["start"] == [152.5, 0.0, -450.0]


def test_the_old_controller_spelling_still_works_for_one_release() -> None:
    from prp3.reproduce import preset, study

    with pytest.warns(DeprecationWarning, match="fuzzy-pi"):
        out = study.run_preset(preset.load("paper"), (3,), ("fuzzy_pi",), workers=1)
    assert set(out.runs) == {(3, "fuzzy-pi")}
    with pytest.warns(DeprecationWarning):
        assert out.metric(3, "fuzzy_pi", "lag_s") == out.metric(3, "fuzzy-pi", "lag_s")
