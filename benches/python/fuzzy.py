"""Python peer benchmarks of fuzzy inference.

1. The paper's fuzzy system (both outputs per evaluation): prp3 exact, prp3 lookup
   surface, scikit-fuzzy (control API, array inputs), pyfuzzylite (vectorised engine) and
   simpful, same rule base, same run, printed as evaluations/s and ratios. The slow peers
   run on a subset of the points (their rate is per point, the same work per point).
2. ``--systems``: MATLAB-style example systems (written below) against fuzzylite 6's C++
   engine (Debian's ``fuzzylite`` command, ``fuzzylite benchmark``), one thread each, the
   same FLL files and inputs: prp3's exact centroid, and prp3 sampled at fuzzylite's own
   convention (midpoints) at the same resolution, 200 and 1000; with the exact path's
   error against a 10⁶-midpoint reference (fraction of the output range).

3. ``--smooth``: prp3's exact centroid, one thread, on two-input 49-rule systems of every
   smooth MATLAB output set (gaussian and triangular inputs): evaluations/s and the error
   against a 10⁶-midpoint reference (the issue's floor: ≥ 100 k/s).

Usage:

    python benches/python/fuzzy.py [--n 100000]
    python benches/python/fuzzy.py --systems [--rows 4000]
    python benches/python/fuzzy.py --smooth [--rows 4000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

import prp3

SETS = ["NB", "NM", "NS", "ZO", "PS", "PM", "PB"]


def rate(fn: Callable[[np.ndarray], object], x: np.ndarray, repeat: int = 3) -> float:
    fn(x[:10])
    best = min(_time(fn, x) for _ in range(repeat))
    return len(x) / best


def _time(fn: Callable[[np.ndarray], object], x: np.ndarray) -> float:
    t0 = time.perf_counter()
    fn(x)
    return time.perf_counter() - t0


def skfuzzy_system(fis: prp3.fuzzy.Fis) -> Callable[[np.ndarray], object]:
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    ants = []
    for v in fis.inputs:
        a = ctrl.Antecedent(np.linspace(v.range[0], v.range[1], 121), v.name)
        for s in v.sets:
            a[s.name] = fuzz.gaussmf(a.universe, s.params[1], s.params[0])
        ants.append(a)
    cons = []
    for v in fis.outputs:
        c = ctrl.Consequent(np.linspace(v.range[0], v.range[1], 1001), v.name)
        for s in v.sets:
            c[s.name] = fuzz.gaussmf(c.universe, s.params[1], s.params[0])
        cons.append(c)
    rules = [
        ctrl.Rule(
            ants[0][SETS[a[0] - 1]] & ants[1][SETS[a[1] - 1]],
            (cons[0][SETS[c[0] - 1]], cons[1][SETS[c[1] - 1]]),
        )
        for a, c, _, _ in fis.rules
    ]
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), flush_after_run=10**9)

    def run(x: np.ndarray) -> object:
        sim.input["E"] = x[:, 0]
        sim.input["EC"] = x[:, 1]
        sim.compute()
        return sim.output["dKp"], sim.output["dKi"]

    return run


def fuzzylite_system(fis: prp3.fuzzy.Fis) -> Callable[[np.ndarray], object]:
    import fuzzylite as fl

    def var(cls: type, v: prp3.fuzzy.Variable, **kw: object) -> object:
        terms = [fl.Gaussian(s.name, s.params[1], s.params[0]) for s in v.sets]
        return cls(name=v.name, minimum=v.range[0], maximum=v.range[1], terms=terms, **kw)

    rules = [
        fl.Rule.create(
            f"if E is {SETS[a[0] - 1]} and EC is {SETS[a[1] - 1]} then "
            f"dKp is {SETS[c[0] - 1]} and dKi is {SETS[c[1] - 1]}"
        )
        for a, c, _, _ in fis.rules
    ]
    engine = fl.Engine(
        name="paper",
        input_variables=[var(fl.InputVariable, v) for v in fis.inputs],
        output_variables=[
            var(fl.OutputVariable, v, aggregation=fl.Maximum(), defuzzifier=fl.Centroid(1000)) for v in fis.outputs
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

    def run(x: np.ndarray) -> object:
        engine.input_variable("E").value = x[:, 0]
        engine.input_variable("EC").value = x[:, 1]
        engine.process()
        return engine.output_variable("dKp").value, engine.output_variable("dKi").value

    return run


def simpful_system(fis: prp3.fuzzy.Fis) -> Callable[[np.ndarray], object]:
    import simpful as sf

    fs = sf.FuzzySystem(show_banner=False, verbose=False)
    for v in fis.inputs + fis.outputs:
        terms = [sf.FuzzySet(function=sf.Gaussian_MF(s.params[1], s.params[0]), term=s.name) for s in v.sets]
        fs.add_linguistic_variable(v.name, sf.LinguisticVariable(terms, universe_of_discourse=list(v.range)))
    fs.add_rules(
        [
            f"IF (E IS {SETS[a[0] - 1]}) AND (EC IS {SETS[a[1] - 1]}) THEN (dKp IS {SETS[c[0] - 1]})"
            for a, c, _, _ in fis.rules
        ]
        + [
            f"IF (E IS {SETS[a[0] - 1]}) AND (EC IS {SETS[a[1] - 1]}) THEN (dKi IS {SETS[c[1] - 1]})"
            for a, c, _, _ in fis.rules
        ]
    )

    def run(x: np.ndarray) -> object:
        res = []
        for e, ec in x:
            fs.set_variable("E", e)
            fs.set_variable("EC", ec)
            res.append(fs.Mamdani_inference(["dKp", "dKi"]))
        return res

    return run


def _partition(name: str, lo: float, hi: float, n: int, kind: str) -> tuple:
    """n evenly spaced sets of one MATLAB type over [lo, hi] (neighbours cross at ½)."""
    c = np.linspace(lo, hi, n)
    w = (hi - lo) / (n - 1)
    sets = []
    for k, ck in enumerate(c):
        ck = float(ck)
        if kind == "trimf":
            sets.append((f"S{k}", "trimf", [ck - w, ck, ck + w]))
        elif kind == "trapmf":
            sets.append((f"S{k}", "trapmf", [ck - w, ck - 0.25 * w, ck + 0.25 * w, ck + w]))
        elif kind == "gaussmf":
            sets.append((f"S{k}", "gaussmf", [w / 2.3548 * 2, ck]))
        elif kind == "gaussmf_varied":
            sets.append((f"S{k}", "gaussmf", [w * (0.4 + 0.15 * (k % 3)), ck]))
        elif kind == "gbellmf":
            sets.append((f"S{k}", "gbellmf", [w / 2, 2.0, ck]))
        else:
            raise ValueError(kind)
    return (name, (lo, hi), sets)


def benchmark_systems() -> dict[str, prp3.fuzzy.Fis]:
    """MATLAB-style Mamdani and Sugeno systems of 3–49 rules (written for this bench)."""
    b = prp3.fuzzy.Fis.build
    table = [[(r + c) // 2 + 1 for c in range(7)] for r in range(7)]
    grid49 = [([c + 1, r + 1], [table[r][c]], 1.0, True) for r in range(7) for c in range(7)]
    grid25 = [([c + 1, r + 1], [(r + c) // 2 + 1], 1.0, True) for r in range(5) for c in range(5)]
    out: dict[str, prp3.fuzzy.Fis] = {}
    out["tipper (3 rules, gaussmf/trapmf in, trimf out)"] = b(
        [
            (
                "service",
                (0, 10),
                [("poor", "gaussmf", [1.5, 0]), ("good", "gaussmf", [1.5, 5]), ("great", "gaussmf", [1.5, 10])],
            ),
            ("food", (0, 10), [("bad", "trapmf", [0, 0, 1, 3]), ("tasty", "trapmf", [7, 9, 10, 10])]),
        ],
        [
            (
                "tip",
                (0, 30),
                [
                    ("cheap", "trimf", [0, 5, 10]),
                    ("average", "trimf", [10, 15, 20]),
                    ("generous", "trimf", [20, 25, 30]),
                ],
            )
        ],
        [([1, 1], [1], 1.0, False), ([2, 0], [2], 1.0, True), ([3, 2], [3], 1.0, False)],
    )
    out["trimf 7x7 (49 rules)"] = b(
        [_partition("e", -1, 1, 7, "trimf"), _partition("de", -1, 1, 7, "trimf")],
        [_partition("u", -1, 1, 7, "trimf")],
        grid49,
    )
    out["gaussmf in, gbellmf out (49 rules)"] = b(
        [_partition("e", -6, 6, 7, "gaussmf"), _partition("de", -6, 6, 7, "gaussmf")],
        [_partition("u", -60, 60, 7, "gbellmf")],
        grid49,
    )
    out["trapmf in, varied gaussmf out (25 rules)"] = b(
        [_partition("x", 0, 1, 5, "trapmf"), _partition("y", 0, 1, 5, "trapmf")],
        [_partition("z", 0, 10, 5, "gaussmf_varied")],
        grid25,
    )
    out["trimf, prod/sum (25 rules)"] = b(
        [_partition("x", 0, 1, 5, "trimf"), _partition("y", 0, 1, 5, "gaussmf")],
        [_partition("z", 0, 10, 5, "trimf")],
        grid25,
        and_method="prod",
        implication="prod",
        aggregation="sum",
    )
    out["smf/zmf/pimf in, gauss2mf/trapmf out (9 rules)"] = b(
        [
            ("a", (0, 10), [("lo", "zmf", [1, 5]), ("mid", "pimf", [2, 4, 6, 8]), ("hi", "smf", [5, 9])]),
            ("b", (0, 10), [("lo", "sigmf", [-2, 3]), ("mid", "gbellmf", [2, 2, 5]), ("hi", "sigmf", [2, 7])]),
        ],
        [
            (
                "y",
                (0, 1),
                [
                    ("n", "trapmf", [0, 0, 0.2, 0.4]),
                    ("z", "gauss2mf", [0.08, 0.45, 0.08, 0.55]),
                    ("p", "trapmf", [0.6, 0.8, 1, 1]),
                ],
            )
        ],
        [([i + 1, j + 1], [(i + j) // 2 + 1], 1.0, True) for i in range(3) for j in range(3)],
    )
    lin = lambda k: [0.1 * k, -0.05 * k, 0.3]  # noqa: E731
    out["Sugeno linear 7x7 (49 rules)"] = b(
        [_partition("e", -1, 1, 7, "gaussmf"), _partition("de", -1, 1, 7, "gaussmf")],
        [("u", (-1, 1), [(f"L{k}", "linear", lin(k)) for k in range(7)])],
        grid49,
        kind="sugeno",
    )
    out["Sugeno constant (5 rules)"] = b(
        [_partition("x", 0, 1, 5, "trimf")],
        [("y", (0, 1), [(f"C{k}", "constant", [k / 4]) for k in range(5)])],
        [([k + 1], [k + 1], 1.0, True) for k in range(5)],
        kind="sugeno",
    )
    return out


def _per_eval(fis: prp3.fuzzy.Fis, x: np.ndarray, repeat: int = 3) -> float:
    """Seconds per evaluation of `fis` on the rows of `x`, one thread, best of `repeat`."""
    fis.evaluate(x[:10], threads=1)
    return min(_time(lambda a: fis.evaluate(a, threads=1), x) for _ in range(repeat)) / len(x)


def systems_against_fuzzylite(rows: int) -> None:
    import re
    import shutil
    import subprocess
    import tempfile
    from pathlib import Path

    if shutil.which("fuzzylite") is None:
        print("fuzzylite (Debian's fuzzylite / libfuzzylite-dev) is not installed")
        return
    rng = np.random.default_rng(7)
    print(f"{rows} rows, one thread each; times per evaluation; ratio = fuzzylite time / prp3 time")
    cols = ["fl@200", "fl@1000", "exact", "err/range", "x fl@200", "x fl@1000", "mid200", "x", "mid1000", "x"]
    print(f"{'system':50s} " + " ".join(f"{c:>9s}" for c in cols))
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        for name, fis in benchmark_systems().items():
            x = np.column_stack([rng.uniform(*v.range, rows) for v in fis.inputs])
            (d / "in.fld").write_text(
                " ".join(v.name for v in fis.inputs) + "\n" + "\n".join(" ".join(repr(float(a)) for a in r) for r in x)
            )
            fl: dict[int, float] = {}
            for res in (200, 1000):
                f = d / f"s{res}.fll"
                fis.with_options(resolution=res, sampling="midpoint").save(f)
                subprocess.run(
                    ["fuzzylite", "-i", str(f), "-of", "fld", "-d", str(d / "in.fld"), "-o", str(d / "full.fld")],
                    check=True,
                    capture_output=True,
                )
                p = subprocess.run(
                    ["fuzzylite", "benchmark", str(f), str(d / "full.fld"), "3", str(d / "r.tsv")],
                    check=True,
                    capture_output=True,
                    text=True,
                )
                ns = float(re.search(r"Mean\(t\)=([0-9.e+]+) nanoseconds", p.stdout + p.stderr).group(1))
                fl[res] = ns * 1e-9 / rows
            t_exact = _per_eval(fis, x)
            t200 = _per_eval(fis.with_options(resolution=200, sampling="midpoint"), x)
            t1000 = _per_eval(fis.with_options(resolution=1000, sampling="midpoint"), x)
            err = 0.0
            if fis.kind == "mamdani":
                ref = fis.with_options(resolution=1_000_000, sampling="midpoint").evaluate(x[:20])
                span = np.array([v.range[1] - v.range[0] for v in fis.outputs])
                err = float((np.abs(fis.evaluate(x[:20]) - ref) / span).max())
            us = lambda t: f"{t * 1e6:8.2f}u"  # noqa: E731
            print(
                f"{name:50s} {us(fl[200])} {us(fl[1000])} {us(t_exact)} {err:9.1e} {fl[200] / t_exact:9.2f} "
                f"{fl[1000] / t_exact:9.2f} {us(t200)} {fl[200] / t200:9.1f} {us(t1000)} {fl[1000] / t1000:9.1f}"
            )


SMOOTH_OUTPUTS: dict[str, Callable[[float], tuple[str, list[float]]]] = {
    "gbellmf b=2": lambda c: ("gbellmf", [10.0, 2.0, c]),
    "gbellmf b=2.3": lambda c: ("gbellmf", [10.0, 2.3, c]),
    "gaussmf": lambda c: ("gaussmf", [8.0, c]),
    "gauss2mf": lambda c: ("gauss2mf", [5.0, c - 10 / 3, 20 / 3, c + 10 / 3]),
    "sigmf pairs (dsigmf)": lambda c: ("dsigmf", [0.5, c - 10, 0.5, c + 10]),
    "psigmf": lambda c: ("psigmf", [0.5, c - 10, -0.5, c + 10]),
    "dsigmf, unequal gains": lambda c: ("dsigmf", [0.6, c - 10, 0.4, c + 10]),
    "pimf": lambda c: ("pimf", [c - 20, c - 5, c + 5, c + 20]),
}


def smooth_systems(rows: int, repeat: int) -> None:
    table = [[(r + c) // 2 + 1 for c in range(7)] for r in range(7)]
    grid49 = [([c + 1, r + 1], [table[r][c]], 1.0, True) for r in range(7) for c in range(7)]
    x = np.random.default_rng(1).uniform(-6, 6, (rows, 2))
    print(f"{rows} rows, one thread, exact centroid; 7 output sets on [-60, 60], 49 rules")
    print(f"{'inputs':8s} {'output sets':24s} {'k eval/s':>9s} {'err/range':>10s}")
    for inputs in ("gaussmf", "trimf"):
        for name, make in SMOOTH_OUTPUTS.items():
            sets = [(f"S{k}", *make(-60.0 + 20 * k)) for k in range(7)]
            fis = prp3.fuzzy.Fis.build(
                [_partition("e", -6, 6, 7, inputs), _partition("de", -6, 6, 7, inputs)],
                [("u", (-60, 60), sets)],
                grid49,
            )
            t = _per_eval(fis, x, repeat=repeat)
            ref = fis.with_options(resolution=1_000_000, sampling="midpoint").evaluate(x[:20])
            err = float(np.abs(fis.evaluate(x[:20]) - ref).max() / 120)
            print(f"{inputs:8s} {name:24s} {1e-3 / t:9.0f} {err:10.1e}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--systems", action="store_true", help="example systems against fuzzylite's C++ engine")
    ap.add_argument("--smooth", action="store_true", help="prp3's exact centroid on every smooth output set")
    ap.add_argument("--rows", type=int, default=4000)
    ap.add_argument("--repeat", type=int, default=5, help="--smooth: best of this many timings a system")
    args = ap.parse_args()
    if args.smooth:
        smooth_systems(args.rows, args.repeat)
        return
    if args.systems:
        systems_against_fuzzylite(args.rows)
        return
    x = np.random.default_rng(0).uniform(-6, 6, (args.n, 2))
    fis = prp3.paper.fis()
    surf = fis.surface()
    rates: dict[str, float] = {
        "prp3 exact": rate(fis.evaluate, x),
        "prp3 lookup (default grid)": rate(surf.evaluate, x),
    }
    peers: list[tuple[str, Callable[[prp3.fuzzy.Fis], Callable[[np.ndarray], object]], int]] = [
        ("pyfuzzylite 8 (vectorised, resolution 1000)", fuzzylite_system, 5_000),
        ("scikit-fuzzy (control API, arrays, 1001 points)", skfuzzy_system, 500),
        ("simpful (loop)", simpful_system, 40),
    ]
    for name, build, n in peers:
        try:
            fn = build(fis)
        except ImportError:
            print(f"{name}: not installed")
            continue
        rates[name] = rate(fn, x[: min(n, len(x))], repeat=1)
    base = rates["prp3 exact"]
    print(f"paper fuzzy system, both outputs, {args.n} points (slow peers on subsets)")
    for name, r in rates.items():
        print(f"{name:50s} {r:14,.0f} eval/s   prp3 exact is {base / r:10.1f}× faster")


if __name__ == "__main__":
    main()
