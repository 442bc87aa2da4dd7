"""Fuzzy files from Python: every format and dialect read, written by extension and read
back, checked against fuzzylite's C++ engine (its ``fuzzylite`` command, where
installed), scikit-fuzzy's membership functions and pyfuzzylite (where installed); the
no-rule-fired and sampling options; the ``prp3 fuzzy`` command."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import prp3
from prp3.errors import InvalidParameterError, ParseError

DATA = Path(__file__).parent / "data" / "fuzzy"
FILES = sorted(DATA.iterdir())
RNG = np.random.default_rng(20261221)


def inside(fis: prp3.fuzzy.Fis, n: int) -> np.ndarray:
    """n points strictly inside the inputs' universes."""
    cols = []
    for v in fis.inputs:
        lo, hi = v.range
        pad = 1e-3 * (hi - lo)
        cols.append(RNG.uniform(lo + pad, hi - pad, n) if hi > lo else np.full(n, lo))
    return np.column_stack(cols)


@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_every_file_round_trips_by_extension(path: Path, tmp_path: Path) -> None:
    fis = prp3.fuzzy.load(path)
    x = inside(fis, 40)
    want = fis.evaluate(x)
    for ext in prp3.fuzzy.FORMATS:
        out = tmp_path / f"back.{ext}"
        fis.save(out)
        back = prp3.fuzzy.load(out)
        assert back == fis, ext
        np.testing.assert_array_equal(back.evaluate(x), want)


def test_save_refuses_an_unknown_extension(tmp_path: Path) -> None:
    with pytest.raises(InvalidParameterError, match=r"\.fis, \.fcl or \.fll"):
        prp3.paper.fis().save(tmp_path / "x.txt")


def test_parse_errors_name_the_file_and_the_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.fll"
    bad.write_text((DATA / "fuzzylite_tank.fll").read_text().replace("Gaussian -1.000 0.300", "Gaussian x 1"))
    with pytest.raises(ParseError) as err:
        prp3.fuzzy.load(bad)
    assert "bad.fll" in str(err.value) and err.value.line == 7


def test_a_byte_order_mark_is_skipped() -> None:
    assert prp3.fuzzy.load(DATA / "matlab_bom.fis").rules == prp3.fuzzy.load(DATA / "matlab_old_padded.fis").rules


def test_dialect_and_no_rule_fired_options(tmp_path: Path) -> None:
    text = (
        "FUNCTION_BLOCK s\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\n"
        "FUZZIFY x\n RANGE := (0 .. 10);\n TERM lo := (0, 1) (2, 1) (3, 0);\n TERM hi := BELL 8 1 2;\nEND_FUZZIFY\n"
        "DEFUZZIFY y\n RANGE := (0 .. 1);\n TERM a := (0, 0) (0.5, 1) (1, 0);\n METHOD : COG;\n DEFAULT := 3;\n"
        "END_DEFUZZIFY\nRULEBLOCK r\n ACT : MIN;\n ACCU : MAX;\n RULE 1 : IF x IS lo THEN y IS a;\n"
        "END_RULEBLOCK\nEND_FUNCTION_BLOCK\n"
    )
    p = tmp_path / "s.fcl"
    p.write_text(text)
    with pytest.raises(ParseError, match="dialect"):
        prp3.fuzzy.load(p)
    fl = prp3.fuzzy.load(p, dialect="fuzzylite")
    assert fl.inputs[0].sets[1].params == (1.0, 2.0, 8.0)
    jfl = prp3.fuzzy.load(p, dialect="jfuzzylogic")
    assert jfl.inputs[0].sets[1].params == (8.0, 1.0, 2.0)
    # x = 5: no rule fires.
    assert fl.evaluate([5.0])[0] == 3.0
    assert fl.no_rule_fired == [3.0]
    assert prp3.fuzzy.load(p, dialect="fuzzylite", no_rule_fired="middle").evaluate([5.0])[0] == 0.5
    assert np.isnan(prp3.fuzzy.load(p, dialect="fuzzylite", no_rule_fired="nan").evaluate([5.0])[0])
    assert fl.with_options(no_rule_fired=-2.0).evaluate([5.0])[0] == -2.0
    with pytest.raises(InvalidParameterError, match="dialect"):
        prp3.fuzzy.load(p, dialect="matlab")


def test_duplicate_names_are_refused_by_build() -> None:
    sets = [("a", "trimf", [0, 0.5, 1]), ("a", "trimf", [0.5, 1, 1.5])]
    with pytest.raises(InvalidParameterError, match="set name"):
        prp3.fuzzy.Fis.build([("x", (0, 1), sets)], [("y", (0, 1), sets[:1])], [([1], [1], 1.0, True)])
    with pytest.raises(InvalidParameterError, match="variable name"):
        prp3.fuzzy.Fis.build([("x", (0, 1), sets[:1])], [("x", (0, 1), sets[:1])], [([1], [1], 1.0, True)])


def test_surface_files_are_checked(tmp_path: Path) -> None:
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"\x80\x04 not a surface" * 10)
    with pytest.raises(ParseError, match="junk.npz"):
        prp3.fuzzy.Surface.load(junk)
    d = prp3.paper.fis().surface(21).to_dict()
    del d["max_error"]
    with pytest.raises(InvalidParameterError, match="max_error"):
        prp3.fuzzy.Surface.from_dict(d)


def test_all_cores_give_the_bits_of_one_thread() -> None:
    fis = prp3.fuzzy.load(DATA / "fuzzylite_tank.fll")
    x = inside(fis, 20_000)
    one = fis.evaluate(x, threads=1)
    np.testing.assert_array_equal(fis.evaluate(x, threads=2), one)
    np.testing.assert_array_equal(fis.evaluate(x), one)


def test_huge_requests_are_refused_on_the_shape() -> None:
    fis = prp3.paper.fis()
    with pytest.raises(InvalidParameterError, match="rows"):
        fis.evaluate(np.broadcast_to(0.5, (10**12, 2)))


def test_sampling_conventions() -> None:
    """MATLAB's points include the ends; fuzzylite's midpoints are those of n bins."""
    fis = prp3.fuzzy.Fis.build(
        [("x", (0, 1), [("a", "trimf", [0, 0, 1])])],
        [("y", (0, 10), [("b", "trapmf", [0, 0, 4, 10])])],
        [([1], [1], 1.0, True)],
    )
    x = np.array([[0.3]])
    for n in (5, 101):
        u = np.linspace(0, 10, n)
        mu = np.minimum(0.7, np.clip((10 - u) / 6, 0, 1))
        got = fis.with_options(resolution=n).evaluate(x)[0, 0]
        assert abs(got - (u * mu).sum() / mu.sum()) < 1e-12
        m = (np.arange(n) + 0.5) * 10 / n
        mu = np.minimum(0.7, np.clip((10 - m) / 6, 0, 1))
        got = fis.with_options(resolution=n, sampling="midpoint").evaluate(x)[0, 0]
        assert abs(got - (m * mu).sum() / mu.sum()) < 1e-12
    assert fis.with_options(resolution=7, sampling="midpoint").sampling == "midpoint"


SKFUZZY = {
    "trimf": lambda u, p: ("trimf", (u, list(p))),
    "trapmf": lambda u, p: ("trapmf", (u, list(p))),
    "gaussmf": lambda u, p: ("gaussmf", (u, p[1], p[0])),
    "gauss2mf": lambda u, p: ("gauss2mf", (u, p[1], p[0], p[3], p[2])),
    "gbellmf": lambda u, p: ("gbellmf", (u, p[0], p[1], p[2])),
    "sigmf": lambda u, p: ("sigmf", (u, p[1], p[0])),
    "dsigmf": lambda u, p: ("dsigmf", (u, p[1], p[0], p[3], p[2])),
    "psigmf": lambda u, p: ("psigmf", (u, p[1], p[0], p[3], p[2])),
    "smf": lambda u, p: ("smf", (u, p[0], p[1])),
    "zmf": lambda u, p: ("zmf", (u, p[0], p[1])),
    "pimf": lambda u, p: ("pimf", (u, p[0], p[1], p[2], p[3])),
}


def test_matlab_sets_agree_with_scikit_fuzzy() -> None:
    fuzz = pytest.importorskip("skfuzzy")
    fis = prp3.fuzzy.load(DATA / "matlab_builtins.fis")
    u = np.linspace(0, 40, 4001)
    v = fis.inputs[0]
    mine = fis.membership(v.name, u)
    for s, m in zip(v.sets, mine):
        fn, args = SKFUZZY[s.type](u, s.params)
        ref = getattr(fuzz, fn)(*args)
        if s.type == "dsigmf":
            ref = np.abs(ref)  # MATLAB's and fuzzylite's |difference|
        np.testing.assert_allclose(m, ref, atol=1e-12, err_msg=s.type)


def test_a_mixed_system_agrees_with_scikit_fuzzy() -> None:
    """matlab_builtins.fis, exact, against scikit-fuzzy's primitives on 2·10⁵ points."""
    fuzz = pytest.importorskip("skfuzzy")
    fis = prp3.fuzzy.load(DATA / "matlab_builtins.fis")
    out = fis.outputs[0]
    u = np.linspace(*out.range, 200_001)
    sets = [getattr(fuzz, SKFUZZY[s.type](u, s.params)[0])(*SKFUZZY[s.type](u, s.params)[1]) for s in out.sets]
    x = inside(fis, 25)
    ref = np.zeros(len(x))
    for n, row in enumerate(x):
        mu = [fis.membership(v.name, [row[i]])[:, 0] for i, v in enumerate(fis.inputs)]
        agg = np.zeros_like(u)
        for ant, con, w, conj in fis.rules:
            terms = [mu[i][abs(a) - 1] if a > 0 else 1 - mu[i][abs(a) - 1] for i, a in enumerate(ant) if a != 0]
            s = min(terms) if conj else max(terms)
            agg = np.fmax(agg, np.fmin(w * s, sets[con[0] - 1]))
        ref[n] = fuzz.defuzz(u, agg, "centroid")
    np.testing.assert_allclose(fis.evaluate(x)[:, 0], ref, atol=1e-4)


FUZZYLITE = shutil.which("fuzzylite")
# fuzzylite 6 cannot read the oldest .fis rules, a byte-order mark, jFuzzyLogic's terms or
# a leading (* *) comment: those files go to it as prp3's FLL only.
NATIVE = {
    p for p in FILES if p.name not in ("matlab_old_padded.fis", "matlab_bom.fis", "jfl_washer.fcl", "iec_heater.fcl")
}


def _fuzzylite_outputs(path: Path, fis: prp3.fuzzy.Fis, x: np.ndarray, tmp: Path) -> tuple[np.ndarray, int | None]:
    (tmp / "in.fld").write_text(
        " ".join(v.name for v in fis.inputs) + "\n" + "\n".join(" ".join(repr(float(a)) for a in r) for r in x)
    )
    assert FUZZYLITE is not None
    fll = subprocess.run([FUZZYLITE, "-i", str(path), "-of", "fll"], capture_output=True, text=True, check=True)
    m = re.search(r"defuzzifier: \w+ (\d+)", fll.stdout)
    subprocess.run(
        [FUZZYLITE, "-i", str(path), "-of", "fld", "-d", str(tmp / "in.fld"), "-o", str(tmp / "out.fld")]
        + ["-decimals", "15"],
        check=True,
        capture_output=True,
    )
    ref = np.loadtxt(tmp / "out.fld", skiprows=1, ndmin=2)[:, len(fis.inputs) :]
    return ref, int(m.group(1)) if m else None


@pytest.mark.skipif(FUZZYLITE is None, reason="fuzzylite's command (Debian: fuzzylite) is not installed")
@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_agrees_with_fuzzylite_at_its_own_convention(path: Path, tmp_path: Path) -> None:
    """fuzzylite 6 reads the file (or prp3's FLL of it) and evaluates it; prp3 sampled
    at fuzzylite's midpoints and resolution gives its outputs. fuzzylite treats
    activations below its 1e-6 tolerance as 0, which moves results by up to ~1e-5 of
    the range on these systems."""
    fis = prp3.fuzzy.load(path)
    x = inside(fis, 150)
    fis.save(tmp_path / "prp3.fll")
    for source in ([path] if path in NATIVE else []) + [tmp_path / "prp3.fll"]:
        ref, res = _fuzzylite_outputs(source, fis, x, tmp_path)
        mine = fis.with_options(resolution=res, sampling="midpoint") if res and fis.kind == "mamdani" else fis
        span = np.array([max(v.range[1] - v.range[0], 1.0) for v in fis.outputs])
        got = mine.evaluate(x)
        assert np.array_equal(np.isnan(got), np.isnan(ref))
        ok = ~np.isnan(ref)
        assert np.all(np.abs(got - ref)[ok] <= 2e-5 * np.broadcast_to(span, got.shape)[ok]), source.name


def test_agrees_with_pyfuzzylite() -> None:
    fl = pytest.importorskip("fuzzylite")
    text = (DATA / "fuzzylite_tank.fll").read_text()
    engine = fl.FllImporter().from_string(text)
    fis = prp3.fuzzy.load(DATA / "fuzzylite_tank.fll").with_options(resolution=200, sampling="midpoint")
    x = inside(fis, 50)
    ref = []
    for row in x:
        for v, a in zip(engine.input_variables, row):
            v.value = a
        engine.process()
        ref.append(float(np.asarray(engine.output_variables[0].value, dtype=float).reshape(-1)[0]))
    np.testing.assert_allclose(fis.evaluate(x)[:, 0], ref, atol=2e-5 * 2.0)


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "prp3", "fuzzy", *args], capture_output=True, text=True, timeout=120)


def test_cli_info_eval_convert_plot(tmp_path: Path) -> None:
    src = DATA / "fuzzylite_dimmer.fcl"
    info = run_cli("info", str(src))
    assert info.returncode == 0, info.stderr
    assert "lamp-dimmer: mamdani" in info.stdout and "DIM: gbellmf" in info.stdout and "rules:" in info.stdout
    ev = run_cli("eval", str(src), "--grid", "4")
    assert ev.returncode == 0, ev.stderr
    rows = ev.stdout.strip().splitlines()
    assert rows[0] == "ambient,motion,power" and len(rows) == 17
    fis = prp3.fuzzy.load(src)
    table = np.loadtxt(rows[1:], delimiter=",")
    np.testing.assert_array_equal(table[:, 2], fis.evaluate(table[:, :2])[:, 0])
    csv = tmp_path / "in.csv"
    csv.write_text("ambient,motion\n0.2,5\n0.7,1\n")
    out = tmp_path / "out.csv"
    ev = run_cli("eval", str(src), "--input", str(csv), "--out", str(out))
    assert ev.returncode == 0, ev.stderr
    np.testing.assert_array_equal(
        np.loadtxt(out, delimiter=",", skiprows=1)[:, 2], fis.evaluate([[0.2, 5], [0.7, 1]])[:, 0]
    )
    conv = run_cli("convert", str(src), str(tmp_path / "d.fis"))
    assert conv.returncode == 0, conv.stderr
    assert prp3.fuzzy.load(tmp_path / "d.fis") == fis
    pytest.importorskip("matplotlib")
    pl = run_cli("plot", str(src), "--out", str(tmp_path / "fig"))
    assert pl.returncode == 0, pl.stderr
    assert (tmp_path / "fig" / "membership.png").exists() and (tmp_path / "fig" / "surface.png").exists()


def test_cli_errors_are_one_line_with_status_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.fis"
    bad.write_text((DATA / "matlab_builtins.fis").read_text().replace("[0 8]", "[0 oops]"))
    cases = [
        ("info", str(tmp_path / "missing.fis")),
        ("info", str(bad)),
        ("eval", str(DATA / "iec_heater.fcl"), "--grid", "0"),
        ("eval", str(DATA / "iec_heater.fcl"), "--grid", "100000"),
        ("convert", str(DATA / "iec_heater.fcl"), str(tmp_path / "x.txt")),
    ]
    for args in cases:
        r = run_cli(*args)
        assert r.returncode == 2, (args, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in r.stderr, (args, r.stderr)
    r = run_cli("info", str(bad))
    assert "bad.fis" in r.stderr and "line 18" in r.stderr, r.stderr
    r = run_cli("eval", str(DATA / "iec_heater.fcl"), "--grid", "0")
    assert "--grid" in r.stderr
