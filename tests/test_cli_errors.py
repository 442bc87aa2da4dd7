"""The command line's one error layer: every named error (a prp3 error, an OSError, a
ValueError) is one line on stderr with exit status 2, an unexpected one is one line that
points at ``--debug``; a refused run creates nothing; every JSON file prp3 writes is JSON
a strict reader takes."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pytest

from prp3 import cli
from prp3.cli import main


def run(args: list[str], cwd: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    old = os.getcwd()
    os.chdir(cwd)
    try:
        code = main(args)
    finally:
        os.chdir(old)
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(code: int, err: str, *words: str) -> None:
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])


@pytest.mark.parametrize("command", ["sweep", "plan", "joints"])
def test_out_that_is_a_file_is_one_line(command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "taken").write_text("x")
    extra = ["--study", "gate", "--samples", "2"] if command == "sweep" else []
    code, _, err = run([command, *extra, "--out", "taken"], tmp_path, capsys)
    one_line_error(code, err, "--out", "taken", "existing file")
    code, _, err = run([command, *extra, "--out", "taken/sub"], tmp_path, capsys)
    one_line_error(code, err, "--out", "is a file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_out_under_a_read_only_folder_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        code, _, err = run(["plan", "--out", "ro/plan"], tmp_path, capsys)
    finally:
        ro.chmod(0o755)
    one_line_error(code, err, "--out", "not writable")


@pytest.mark.parametrize(
    ("body", "words"),
    [
        ('samples = "abc"\n', ("samples", "'abc'")),
        ('seed = "x"\n', ("seed",)),
        ("samples = 2.7\n", ("samples", "2.7")),
        ("samples = 0\n", ("samples",)),
        ('controllers = "pi"\n', ("controllers",)),
        ("[options]\njoints = [1, 3]\n", ("options['joints']",)),
        ("samples = [\n", ("s.toml", "not valid TOML")),
        ("x = " + "[" * 5000 + "]" * 5000 + "\n", ("s.toml",)),
    ],
)
def test_a_bad_scenario_key_is_one_line_naming_it(
    body: str, words: tuple[str, ...], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "s.toml").write_text(f'study = "gate"\n{body}')
    code, _, err = run(["sweep", "--scenario", "s.toml", "--out", "o"], tmp_path, capsys)
    one_line_error(code, err, *words)
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("args", "word"),
    [
        (["--samples", "1000000000000"], "samples"),
        (["--spread", "path.nope=10%"], "path.nope"),
        (["--spread", "path.t2=normal(0.2, -1)"], "path.t2.sd"),
        (["--controllers", "quintic,cubic"], "cubic"),
        (["--option", "nonsense=1"], "nonsense"),
        (["--option", "novalue"], "--option"),
        (["--chunk-size", "0"], "chunk_size"),
        (["--threads", "0"], "--threads"),
        (["--seed", "-1"], "--seed"),
    ],
)
def test_a_refused_sweep_creates_nothing(
    args: list[str], word: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = run(["sweep", "--study", "gate", "--samples", "3", *args, "--out", "o"], tmp_path, capsys)
    one_line_error(code, err, word)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", ["plan", "joints"])
def test_a_refused_plan_creates_nothing(command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run([command, "--samples", "1", "--out", "o"], tmp_path, capsys)
    one_line_error(code, err, "--samples")
    assert list(tmp_path.iterdir()) == []


def test_a_refused_reproduce_creates_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "p.toml").write_text("[path]\nlift = -1\n")
    code, _, err = run(["reproduce", "--preset", "p.toml", "--out", "o", "--quiet"], tmp_path, capsys)
    one_line_error(code, err, "lift")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]
    (tmp_path / "deep.toml").write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    code, _, err = run(["reproduce", "--preset", "deep.toml", "--out", "o", "--quiet"], tmp_path, capsys)
    one_line_error(code, err, "deep.toml", "nested too deeply")


def test_debug_shows_the_traceback(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(["--debug", "plan", "--samples", "1", "--out", "o"], tmp_path, capsys)
    assert code == 2 and "Traceback" in err and err.strip().splitlines()[-1].startswith("prp3 plan: error:")
    code, _, err = run(["plan", "--samples", "1", "--out", "o", "--debug"], tmp_path, capsys)
    assert code == 2 and "Traceback" in err


def test_an_unexpected_error_is_one_line_pointing_at_debug(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(args: Any) -> int:
        raise RuntimeError("something prp3 did not foresee")

    monkeypatch.setattr(cli.plan, "run", broken)
    code, _, err = run(["plan"], tmp_path, capsys)
    assert code == 1
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "RuntimeError: something prp3 did not foresee" in err and "--debug" in err
    code, _, err = run(["plan", "--debug"], tmp_path, capsys)
    assert code == 1 and "Traceback" in err


def _strict(text: str) -> Any:
    def refuse(constant: str) -> Any:
        raise ValueError(f"not JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


def test_every_json_file_a_sweep_writes_is_strict_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # The default servo study: some of its metrics are undefined (NaN) over the samples,
    # which summary.json used to write as NaN literals.
    args = ["sweep", "--samples", "8", "--seed", "3", "--no-plots", "--quiet", "--out", "o"]
    code, _, err = run(args, tmp_path, capsys)
    assert code == 0, err
    files = sorted((tmp_path / "o").rglob("*.json"))
    assert any(f.name == "summary.json" for f in files) and any(f.name.startswith("chunk-") for f in files)
    for f in files:
        _strict(f.read_text())
    text = (tmp_path / "o" / "summary.json").read_text()
    assert _strict(text)["completed"] == 8
    assert "null" in text  # the undefined metrics are there, as null


def test_strict_json_writes_null_for_an_undefined_number() -> None:
    from prp3 import _json

    text = _json.dumps({"mean": float("nan"), "p": [1.0, float("inf")], "n": 3})
    assert _strict(text) == {"mean": None, "p": [1.0, None], "n": 3}
