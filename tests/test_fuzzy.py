"""Fuzzy inference from Python: agreement with scikit-fuzzy and pyfuzzylite, MATLAB's
discrete mode, files, errors, pickling, surfaces, fuzzed parsers."""

from __future__ import annotations

import pickle
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import prp3
from prp3.errors import InvalidParameterError, ParseError

SETS = ["NB", "NM", "NS", "ZO", "PS", "PM", "PB"]
RNG = np.random.default_rng(20261214)


def skfuzzy_mamdani(fis: prp3.fuzzy.Fis, x: np.ndarray, points: int) -> np.ndarray:
    """The same Mamdani (min AND, min implication, max aggregation, centroid) built from
    scikit-fuzzy's primitives on `points` output samples: an independent implementation."""
    fuzz = pytest.importorskip("skfuzzy")
    out = np.zeros((len(x), len(fis.outputs)))
    mfs = {
        "gaussmf": lambda u, p: fuzz.gaussmf(u, p[1], p[0]),
        "trimf": lambda u, p: fuzz.trimf(u, list(p)),
        "trapmf": lambda u, p: fuzz.trapmf(u, list(p)),
    }
    for j, ov in enumerate(fis.outputs):
        u = np.linspace(ov.range[0], ov.range[1], points)
        sets = [mfs[s.type](u, s.params) for s in ov.sets]
        for n, row in enumerate(x):
            xs = [np.clip(row[i], *iv.range) for i, iv in enumerate(fis.inputs)]
            agg = np.zeros_like(u)
            for ant, con, w, _ in fis.rules:
                strength = min(
                    float(mfs[iv.sets[a - 1].type](np.array([xs[i]]), iv.sets[a - 1].params)[0])
                    for i, (iv, a) in enumerate(zip(fis.inputs, ant, strict=True))
                )
                agg = np.fmax(agg, np.fmin(w * strength, sets[con[j] - 1]))
            # No rule fired: prp3's documented default, the universe's middle.
            out[n, j] = fuzz.defuzz(u, agg, "centroid") if agg.sum() > 0 else u.mean()
    return out


def test_paper_agrees_with_scikit_fuzzy() -> None:
    fis = prp3.paper.fis()
    x = RNG.uniform(-6, 6, (40, 2))
    ref = skfuzzy_mamdani(fis, x, 24001)
    # scikit-fuzzy integrates the sampled set piecewise-linearly: on 24001 points
    # (step 0.005) its error against the converged centroid is below 1e-3.
    np.testing.assert_allclose(fis.evaluate(x), ref, atol=1e-3)


def test_random_systems_agree_with_scikit_fuzzy() -> None:
    for trial in range(4):
        n_sets = int(RNG.integers(2, 6))
        kind = "gaussmf" if trial % 2 == 0 else "trimf"

        def sets(lo: float, hi: float, n: int = n_sets, kind: str = kind) -> list:
            c = np.sort(RNG.uniform(lo, hi, n))
            if kind == "gaussmf":
                s = float(RNG.uniform(0.05, 0.4)) * (hi - lo)
                return [(f"S{k}", "gaussmf", [s, float(ck)]) for k, ck in enumerate(c)]
            w = (hi - lo) / n
            return [(f"S{k}", "trimf", [float(ck - w), float(ck), float(ck + w)]) for k, ck in enumerate(c)]

        rules = [
            ([a, b], [int(RNG.integers(1, n_sets + 1))], float(RNG.uniform(0.3, 1.0)), True)
            for a in range(1, n_sets + 1)
            for b in range(1, n_sets + 1)
        ]
        fis = prp3.fuzzy.Fis.build(
            [("a", (-1.0, 1.0), sets(-1, 1)), ("b", (0.0, 5.0), sets(0, 5))],
            [("y", (-10.0, 10.0), sets(-10, 10))],
            rules,
        )
        x = np.column_stack([RNG.uniform(-1, 1, 25), RNG.uniform(0, 5, 25)])
        ref = skfuzzy_mamdani(fis, x, 40001)
        # Step 5e-4 of the output universe: piecewise-linear integration error < 1e-3.
        np.testing.assert_allclose(fis.evaluate(x), ref, atol=1e-3)


def test_paper_agrees_with_pyfuzzylite() -> None:
    fl = pytest.importorskip("fuzzylite")
    fis = prp3.paper.fis()

    def var(cls: type, v: prp3.fuzzy.Variable, **kw: object) -> object:
        return cls(
            name=v.name,
            minimum=v.range[0],
            maximum=v.range[1],
            terms=[fl.Gaussian(s.name, s.params[1], s.params[0]) for s in v.sets],
            **kw,
        )

    rules = []
    for ant, con, _, _ in fis.rules:
        rules.append(
            fl.Rule.create(
                f"if E is {SETS[ant[0] - 1]} and EC is {SETS[ant[1] - 1]} then "
                f"dKp is {SETS[con[0] - 1]} and dKi is {SETS[con[1] - 1]}"
            )
        )
    engine = fl.Engine(
        name="paper",
        input_variables=[var(fl.InputVariable, v) for v in fis.inputs],
        output_variables=[
            var(
                fl.OutputVariable,
                v,
                aggregation=fl.Maximum(),
                defuzzifier=fl.Centroid(20000),
                default_value=0.0,
            )
            for v in fis.outputs
        ],
        rule_blocks=[
            fl.RuleBlock(
                conjunction=fl.Minimum(),
                disjunction=fl.Maximum(),
                implication=fl.Minimum(),
                activation=fl.General(),
                rules=rules,
            )
        ],
    )
    x = RNG.uniform(-6, 6, (30, 2))
    engine.input_variable("E").value = x[:, 0]
    engine.input_variable("EC").value = x[:, 1]
    engine.process()
    ref = np.column_stack([np.asarray(engine.output_variable(n).value, dtype=float) for n in ("dKp", "dKi")])
    # fuzzylite's centroid: midpoint rule on 20000 panels (step 0.006): error < 1e-3.
    np.testing.assert_allclose(fis.evaluate(x), ref, atol=1e-3)


def test_matlab_101_point_mode() -> None:
    """Resolution 101 is MATLAB's discrete centroid Σ yμ / Σ μ on linspace(-60, 60, 101)."""
    fis = prp3.paper.fis()
    m = fis.with_options(resolution=101)
    x = RNG.uniform(-6, 6, (20, 2))
    ref = np.zeros((20, 2))
    u = np.linspace(-60, 60, 101)
    g = lambda z, c, s: np.exp(-0.5 * ((z - c) / s) ** 2)  # noqa: E731
    si, so = 2 / (2 * np.sqrt(2 * np.log(2))), 20 / (2 * np.sqrt(2 * np.log(2)))
    for n, (e, ec) in enumerate(x):
        for j in range(2):
            agg = np.zeros(101)
            for ant, con, _, _ in fis.rules:
                w = min(g(e, -6 + 2 * (ant[0] - 1), si), g(ec, -6 + 2 * (ant[1] - 1), si))
                agg = np.maximum(agg, np.minimum(w, g(u, -60 + 20 * (con[j] - 1), so)))
            ref[n, j] = (u * agg).sum() / agg.sum()
    np.testing.assert_allclose(m.evaluate(x), ref, atol=1e-9)
    # And the 101-point answer is off the exact one by up to about 1 (issue's ≈ 1.1).
    dense = RNG.uniform(-6, 6, (4000, 2))
    diff = np.abs(m.evaluate(dense) - fis.evaluate(dense)).max()
    assert 0.3 < diff < 1.5


def _mirrored(fis: prp3.fuzzy.Fis) -> prp3.fuzzy.Fis:
    """The point reflection (E, EC) → (−E, −EC): every set k ↦ 8 − k on both sides."""
    rules = [([8 - a for a in ant], [8 - c for c in con], w, conj) for ant, con, w, conj in fis.rules]
    parts = lambda vs: [(v.name, v.range, [(s.name, s.type, list(s.params)) for s in v.sets]) for v in vs]  # noqa: E731
    return prp3.fuzzy.Fis.build(parts(fis.inputs), parts(fis.outputs), rules)


@pytest.mark.parametrize("variant", ["printed", "corrected"])
def test_point_reflection_symmetry(variant: str) -> None:
    """The sets are symmetric about 0, so reflecting the inputs is the same as reflecting
    the rule table and negating the outputs: f_T(−E, −EC) = −f_T'(E, EC) with
    T'(r, c) = −T(6 − r, 6 − c). Tables 1 and 2 are not themselves antisymmetric (T ≠ T'):
    the cells that break it are counted here."""
    fis = prp3.paper.fis(variant)
    mirror = _mirrored(fis)
    x = RNG.uniform(-6, 6, (500, 2))
    np.testing.assert_allclose(fis.evaluate(-x), -mirror.evaluate(x), atol=1e-9)
    table = {tuple(ant): con for ant, con, _, _ in fis.rules}
    breaks = [
        sum(table[(c, r)][j] != 8 - table[(8 - c, 8 - r)][j] for r in range(1, 8) for c in range(1, 8))
        for j in range(2)
    ]
    # ΔK_P: 8 cells; ΔK_I: 2 (corrected) or 4 (printed: the typo cell and its mirror).
    assert breaks == [8, 2 if variant == "corrected" else 4]
    # Where the table is antisymmetric around the centre, so is the output: (0, 0) ↦ 0.
    assert abs(prp3.paper.fis("corrected").evaluate([0.0, 0.0])[1]) < 1e-9


def test_no_rule_fires_middle_and_raw_policy() -> None:
    fis = prp3.paper.fis().with_options(out_of_range="raw")
    np.testing.assert_array_equal(fis.evaluate([1e6, 1e6]), [0.0, 0.0])
    sat = prp3.paper.fis()
    np.testing.assert_array_equal(sat.evaluate([[1e6, -1e6]]), sat.evaluate([[6.0, -6.0]]))


def test_files_round_trip_and_package_data(tmp_path: Path) -> None:
    fis = prp3.paper.fis("corrected").with_options(resolution=1001)
    p = tmp_path / "sys.fis"
    fis.save(p)
    back = prp3.fuzzy.load(p)
    assert back == fis and back.resolution == 1001
    x = RNG.uniform(-6, 6, (50, 2))
    np.testing.assert_array_equal(back.evaluate(x), fis.evaluate(x))
    shipped = resources.files("prp3") / "data" / "paper_fuzzy_pi.fis"
    assert prp3.fuzzy.load(str(shipped)) == prp3.paper.fis()
    # Content sniffing without the extension.
    q = tmp_path / "noext"
    q.write_text(fis.to_fis())
    assert prp3.fuzzy.load(q) == fis


def test_fcl_round_trip(tmp_path: Path) -> None:
    fis = prp3.paper.fis()
    p = tmp_path / "paper.fcl"
    fis.save(p)
    assert "\nFUNCTION_BLOCK" in p.read_text()
    back = prp3.fuzzy.load(p)
    assert back == fis
    bad = tmp_path / "bad.fcl"
    bad.write_text(p.read_text().replace("RANGE := (-6.0 .. 6.0);", "RANGE := (-6.0 6.0);", 1))
    with pytest.raises(ParseError) as err:
        prp3.fuzzy.load(bad)
    assert "'..'" in str(err.value) and err.value.line > 1


def test_load_refuses_a_file_too_big_without_reading_it_all(tmp_path: Path) -> None:
    big = tmp_path / "big.fis"
    with big.open("wb") as f:
        f.truncate(17 << 20)  # sparse: 17 MiB of zeros
    with pytest.raises(InvalidParameterError, match="16 MiB"):
        prp3.fuzzy.load(big)
    # A device without an end is read only up to the limit, not into memory forever.
    if Path("/dev/zero").exists():
        with pytest.raises(InvalidParameterError, match="16 MiB"):
            prp3.fuzzy.load("/dev/zero")


def test_parse_errors_carry_line_numbers(tmp_path: Path) -> None:
    text = prp3.paper.fis().to_fis().splitlines()
    bad = list(text)
    i = next(k for k, line in enumerate(bad) if line.startswith("MF3="))
    bad[i] = "MF3='NS':'gaussmf',[0.8 oops]"
    p = tmp_path / "bad.fis"
    p.write_text("\n".join(bad))
    with pytest.raises(ParseError) as err:
        prp3.fuzzy.load(p)
    assert err.value.line == i + 1
    assert "number" in str(err.value)


def test_bad_input_names_the_item() -> None:
    fis = prp3.paper.fis()
    with pytest.raises(InvalidParameterError, match="input 1 \\(E\\)"):
        fis.evaluate([np.nan, 0.0])
    with pytest.raises(InvalidParameterError, match="inputs"):
        fis.evaluate(np.zeros((3, 3)))
    with pytest.raises(InvalidParameterError, match="sigma"):
        prp3.fuzzy.Fis.build(
            [("x", (0, 1), [("a", "gaussmf", [0.0, 0.5])])],
            [("y", (0, 1), [("b", "gaussmf", [0.1, 0.5])])],
            [([1], [1], 1.0, True)],
        )
    with pytest.raises(InvalidParameterError, match="points"):
        prp3.fuzzy.Fis.build(
            [("x", (0, 1), [("a", "trimf", [0.5, 0.2, 0.9])])],
            [("y", (0, 1), [("b", "gaussmf", [0.1, 0.5])])],
            [([1], [1], 1.0, True)],
        )
    with pytest.raises(InvalidParameterError, match="range"):
        prp3.fuzzy.Fis.build(
            [("x", (1, 1), [("a", "gaussmf", [0.1, 0.5])])],
            [("y", (0, 1), [("b", "gaussmf", [0.1, 0.5])])],
            [([1], [1], 1.0, True)],
        )
    with pytest.raises(InvalidParameterError, match="rule 1"):
        prp3.fuzzy.Fis.build(
            [("x", (0, 1), [("a", "gaussmf", [0.1, 0.5])])],
            [("y", (0, 1), [("b", "gaussmf", [0.1, 0.5])])],
            [([2], [1], 1.0, True)],
        )
    with pytest.raises(InvalidParameterError, match="variant"):
        prp3.paper.fis("typo")


def test_pickle_and_batch_shapes() -> None:
    fis = prp3.paper.fis()
    assert pickle.loads(pickle.dumps(fis)) == fis
    assert fis.evaluate([0.5, 0.5]).shape == (2,)
    assert fis.evaluate(np.zeros((0, 2))).shape == (0, 2)
    s = fis.surface(31)
    s2 = pickle.loads(pickle.dumps(s))
    x = RNG.uniform(-6, 6, (10, 2))
    np.testing.assert_array_equal(s2.evaluate(x), s.evaluate(x))


def test_surface_save_load(tmp_path: Path) -> None:
    s = prp3.paper.fis().surface(41, method="bicubic")
    p = tmp_path / "s.npz"
    s.save(p)
    t = prp3.fuzzy.Surface.load(p)
    assert t.method == "bicubic" and t.shape == (41, 41, 2)
    np.testing.assert_array_equal(t.max_error, s.max_error)
    x = RNG.uniform(-7, 7, (20, 2))
    np.testing.assert_array_equal(t.evaluate(x), s.evaluate(x))


def test_default_surface_error() -> None:
    """The default grid keeps the paper system within 0.1 % of the output range (0.12),
    and the reported error bounds an independent random probe."""
    fis = prp3.paper.fis()
    s = fis.surface()
    assert np.all(s.max_error <= 0.12), s.max_error
    x = RNG.uniform(-6, 6, (20000, 2))
    probe = np.abs(s.evaluate(x) - fis.evaluate(x)).max(axis=0)
    assert np.all(probe <= s.max_error * 1.5 + 1e-9)


def test_sugeno_first_order() -> None:
    fis = prp3.fuzzy.Fis.build(
        [("x", (0.0, 1.0), [("lo", "trimf", [-1, 0, 1]), ("hi", "trimf", [0, 1, 2])])],
        [("z", (0.0, 10.0), [("c", "constant", [2.0]), ("l", "linear", [3.0, 1.0])])],
        [([1], [1], 1.0, True), ([2], [2], 1.0, True)],
        kind="sugeno",
    )
    x = np.linspace(0, 1, 11)
    np.testing.assert_allclose(fis.evaluate(x[:, None])[:, 0], (1 - x) * 2 + x * (1 + 3 * x))


PAPER_TEXT = prp3.paper.fis().to_fis()
PAPER_FCL = prp3.paper.fis().to_fcl()


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(st.integers(0, len(PAPER_TEXT) - 1), st.integers(0, 3), st.text(max_size=6)),
        min_size=1,
        max_size=6,
    )
)
def test_fuzzed_fis_never_crashes(edits: list[tuple[int, int, str]]) -> None:
    text = PAPER_TEXT
    for pos, op, s in edits:
        pos = pos % max(len(text), 1)
        if op == 0:
            text = text[:pos] + text[pos + 1 :]
        elif op == 1:
            text = text[:pos] + s + text[pos:]
        elif op == 2:
            text = text[:pos] + s + text[pos + len(s) :]
        else:
            text = text[:pos] + text[pos:][: len(s)] * 3 + text[pos:]
    try:
        fis = prp3.fuzzy.Fis(text)
    except (ParseError, InvalidParameterError):
        return
    out = fis.evaluate(np.zeros((2, fis.inputs.__len__())))
    assert np.all(np.isfinite(out))


@settings(max_examples=100, deadline=None)
@given(st.text(max_size=400))
def test_random_text_never_crashes(text: str) -> None:
    try:
        prp3.fuzzy.Fis("[System]\n" + text)
    except (ParseError, InvalidParameterError):
        pass


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.integers(0, len(PAPER_FCL) - 1), st.text(max_size=5)), min_size=1, max_size=5))
def test_fuzzed_fcl_never_crashes(edits: list[tuple[int, str]]) -> None:
    text = PAPER_FCL
    for pos, s in edits:
        text = text[:pos] + s + text[pos + 1 :]
    try:
        fis = prp3.fuzzy.Fis._wrap(prp3._core.Fis.read(text, "fcl", "auto", "file"))
    except (ParseError, InvalidParameterError):
        return
    assert np.all(np.isfinite(fis.evaluate(np.zeros((1, len(fis.inputs))))))


def _sig(a: float, c: float, y: float) -> float:
    return 1.0 / (1.0 + np.exp(-a * (y - c)))


@pytest.mark.parametrize(
    ("kind", "params", "mu"),
    [
        ("sigmf", lambda c: [0.3, c], lambda p, y: _sig(p[0], p[1], y)),
        ("dsigmf", lambda c: [0.6, c - 10, 0.4, c + 10], lambda p, y: abs(_sig(p[0], p[1], y) - _sig(p[2], p[3], y))),
        ("psigmf", lambda c: [0.5, c - 10, -0.5, c + 10], lambda p, y: _sig(p[0], p[1], y) * _sig(p[2], p[3], y)),
    ],
)
def test_exact_sigmoid_centroids_agree_with_scipy_quad(kind: str, params: object, mu: object) -> None:
    """The exact centroid of sigmoid output sets (integrated in closed form) against
    scipy's adaptive quadrature of the aggregate written out here from MATLAB's formulas."""
    integrate = pytest.importorskip("scipy.integrate")
    centres = [-40.0, 0.0, 40.0]
    out = [(f"S{k}", kind, params(c)) for k, c in enumerate(centres)]  # type: ignore[operator]
    gauss = [(f"G{k}", "gaussmf", [2.0, c]) for k, c in enumerate([-5.0, 0.0, 5.0])]
    rules = [([i + 1, j + 1], [min(i + j, 2) + 1], 1.0, True) for i in range(3) for j in range(3)]
    fis = prp3.fuzzy.Fis.build([("e", (-6, 6), gauss), ("de", (-6, 6), gauss)], [("u", (-60, 60), out)], rules)
    for x in ([1.3, -2.2], [-4.0, 3.5], [5.5, 5.9]):
        fire = [np.exp(-0.5 * ((x[0] - c) / 2.0) ** 2) for c in (-5.0, 0.0, 5.0)]
        fire2 = [np.exp(-0.5 * ((x[1] - c) / 2.0) ** 2) for c in (-5.0, 0.0, 5.0)]
        level = [0.0, 0.0, 0.0]
        for i in range(3):
            for j in range(3):
                k = min(i + j, 2)
                level[k] = max(level[k], min(fire[i], fire2[j]))

        def agg(y: float, level: list[float] = level) -> float:
            return max(min(level[k], mu(out[k][2], y)) for k in range(3))  # type: ignore[operator]

        pts = np.linspace(-60, 60, 61)
        kw = {"epsabs": 1e-13, "epsrel": 1e-12, "limit": 500}
        m0 = sum(integrate.quad(agg, a, b, **kw)[0] for a, b in zip(pts[:-1], pts[1:]))
        m1 = sum(integrate.quad(lambda y: y * agg(y), a, b, **kw)[0] for a, b in zip(pts[:-1], pts[1:]))
        got = float(fis.evaluate(np.array([x]))[0, 0])
        assert abs(got - m1 / m0) <= 1e-9 * 120, (kind, x, got, m1 / m0)
