"""Python peer benchmark of the paper's fuzzy system (both outputs per evaluation):
prp3 exact, prp3 lookup surface, scikit-fuzzy (control API, array inputs), pyfuzzylite
(vectorised engine) and simpful, same rule base, same run, printed as evaluations/s and
ratios. The slow peers run on a subset of the points (their rate is per point, the same
work per point). Usage:

    python benches/python/fuzzy.py [--n 100000]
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=100_000)
    args = ap.parse_args()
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
