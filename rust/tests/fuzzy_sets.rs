//! Every membership function against its closed form at points where the value is known
//! (MATLAB's and fuzzylite's documented formulas: centre = 1, crossover = ½, feet = 0),
//! the closed-form level crossings against the functions, and the exact defuzzification
//! against dense sampling on systems of every set type and method.

use prp3::fuzzy::{
    Aggregation, Defuzz, Fis, FisSpec, Implication, Mf, Resolution, Rule, Term, Variable,
};

fn mf(ty: &str, p: &[f64]) -> Mf {
    Mf::from_params(ty, p, "test").unwrap()
}

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= 1e-12, "{what}: {a} vs {b}");
}

/// The bell's whole-exponent path (repeated squaring) against its formula through
/// `powf`, for every whole b/2 it takes and for fractional ones, over the set's tails.
#[test]
fn gbellmf_whole_exponents_agree_with_powf() {
    for half_e in (1..=64)
        .map(|k| k as f64 / 2.0)
        .chain([0.3, 1.25, 2.0 + 1e-9, 40.0])
    {
        let (a, c) = (1.5, -0.7);
        let m = mf("gbellmf", &[a, half_e, c]);
        for i in -400..=400 {
            let x = c + i as f64 * 0.013;
            let want = 1.0 / (1.0 + ((x - c) / a).abs().powf(2.0 * half_e));
            let got = m.eval(x);
            assert!(
                (got - want).abs() <= 1e-14,
                "b = {half_e}, x = {x}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn matlab_sets_at_known_points() {
    let t = mf("trimf", &[1.0, 3.0, 7.0]);
    for (x, v) in [
        (1.0, 0.0),
        (2.0, 0.5),
        (3.0, 1.0),
        (5.0, 0.5),
        (7.0, 0.0),
        (8.0, 0.0),
    ] {
        close(t.eval(x), v, "trimf");
    }
    let t = mf("trapmf", &[0.0, 2.0, 4.0, 8.0]);
    for (x, v) in [(1.0, 0.5), (2.0, 1.0), (3.0, 1.0), (6.0, 0.5), (8.0, 0.0)] {
        close(t.eval(x), v, "trapmf");
    }
    let g = mf("gaussmf", &[2.0, 5.0]);
    close(g.eval(5.0), 1.0, "gaussmf centre");
    close(g.eval(7.0), (-0.5f64).exp(), "gaussmf at c + σ");
    close(
        g.eval(5.0 - 2.0 * (2.0 * 2f64.ln()).sqrt()),
        0.5,
        "gaussmf crossover",
    );
    let g2 = mf("gauss2mf", &[1.0, 2.0, 3.0, 4.0]);
    close(g2.eval(3.0), 1.0, "gauss2mf plateau");
    close(g2.eval(1.0), (-0.5f64).exp(), "gauss2mf left");
    close(g2.eval(7.0), (-0.5f64).exp(), "gauss2mf right");
    // gbellmf [a b c]: centre 1, crossovers at c ± a; slope −b/(2a) there.
    let b = mf("gbellmf", &[2.0, 4.0, 6.0]);
    close(b.eval(6.0), 1.0, "gbellmf centre");
    close(b.eval(4.0), 0.5, "gbellmf crossover");
    close(b.eval(8.0), 0.5, "gbellmf crossover");
    let s = mf("sigmf", &[2.0, 4.0]);
    close(s.eval(4.0), 0.5, "sigmf crossover");
    close(s.eval(4.0 + 3f64.ln() / 2.0), 0.75, "sigmf at ln 3 / a");
    let d = mf("dsigmf", &[5.0, 2.0, 5.0, 7.0]);
    close(
        d.eval(4.5),
        (1.0 / (1.0 + (-12.5f64).exp())) - 1.0 / (1.0 + 12.5f64.exp()),
        "dsigmf middle",
    );
    close(
        d.eval(2.0),
        (0.5 - 1.0 / (1.0 + 25f64.exp())).abs(),
        "dsigmf left crossover",
    );
    let p = mf("psigmf", &[5.0, 2.0, -5.0, 7.0]);
    close(
        p.eval(2.0),
        0.5 / (1.0 + (-25f64).exp()),
        "psigmf left crossover",
    );
    close(
        p.eval(7.0),
        0.5 / (1.0 + (-25f64).exp()),
        "psigmf right crossover",
    );
    // smf [a b]: 0 at a, ½ at the middle, 1 at b, 2((x−a)/(b−a))² in the first half.
    let sm = mf("smf", &[1.0, 5.0]);
    for (x, v) in [
        (1.0, 0.0),
        (2.0, 0.125),
        (3.0, 0.5),
        (4.0, 0.875),
        (5.0, 1.0),
        (9.0, 1.0),
    ] {
        close(sm.eval(x), v, "smf");
    }
    let z = mf("zmf", &[1.0, 5.0]);
    for (x, v) in [
        (0.0, 1.0),
        (2.0, 0.875),
        (3.0, 0.5),
        (4.0, 0.125),
        (5.0, 0.0),
    ] {
        close(z.eval(x), v, "zmf");
    }
    // MATLAB's step when a >= b.
    close(mf("smf", &[3.0, 3.0]).eval(2.9), 0.0, "smf step");
    close(mf("zmf", &[3.0, 3.0]).eval(3.0), 1.0, "zmf step");
    let pi = mf("pimf", &[0.0, 4.0, 6.0, 10.0]);
    for (x, v) in [(0.0, 0.0), (2.0, 0.5), (5.0, 1.0), (8.0, 0.5), (10.0, 0.0)] {
        close(pi.eval(x), v, "pimf");
    }
    close(
        mf("constant", &[4.5]).consequent(&[1.0, 2.0]),
        4.5,
        "constant",
    );
    close(
        mf("linear", &[2.0, -1.0, 0.5]).consequent(&[3.0, 4.0]),
        2.5,
        "linear",
    );
}

#[test]
fn fuzzylite_sets_at_known_points() {
    let r = mf("ramp", &[2.0, 6.0]);
    for (x, v) in [(1.0, 0.0), (3.0, 0.25), (4.0, 0.5), (6.0, 1.0), (9.0, 1.0)] {
        close(r.eval(x), v, "ramp up");
    }
    let r = mf("ramp", &[6.0, 2.0]);
    close(r.eval(4.0), 0.5, "ramp down");
    close(r.eval(1.0), 1.0, "ramp down");
    let rect = mf("rectangle", &[2.0, 6.0]);
    for (x, v) in [(1.9, 0.0), (2.0, 1.0), (6.0, 1.0), (6.1, 0.0)] {
        close(rect.eval(x), v, "rectangle");
    }
    let c = mf("cosine", &[5.0, 4.0]);
    for (x, v) in [
        (5.0, 1.0),
        (4.0, 0.5),
        (6.0, 0.5),
        (3.0, 0.0),
        (7.0, 0.0),
        (8.0, 0.0),
    ] {
        close(c.eval(x), v, "cosine");
    }
    let sp = mf("spike", &[5.0, 4.0]);
    close(sp.eval(5.0), 1.0, "spike centre");
    close(sp.eval(5.0 + 0.4 * 2f64.ln()), 0.5, "spike half");
    let cc = mf("concave", &[5.0, 8.0]);
    close(cc.eval(5.0), 0.5, "concave at its inflection");
    close(cc.eval(8.0), 1.0, "concave at its end");
    close(cc.eval(2.0), 1.0 / 3.0, "concave");
    let cd = mf("concave", &[8.0, 5.0]);
    close(cd.eval(8.0), 0.5, "concave (decreasing) at its inflection");
    close(cd.eval(4.0), 1.0, "concave (decreasing) past its end");
    let d = mf("discrete", &[0.0, 0.2, 2.0, 1.0, 4.0, 0.0]);
    for (x, v) in [(-1.0, 0.2), (1.0, 0.6), (2.0, 1.0), (3.0, 0.5), (5.0, 0.0)] {
        close(d.eval(x), v, "discrete");
    }
}

#[test]
fn fuzzylite_orders_give_the_documented_sets() {
    // The case: fuzzylite's `Bell 5 2 3` (centre width slope) is 1 at 5.
    let text = "FUNCTION_BLOCK b\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\n\
FUZZIFY x\n RANGE := (0 .. 10);\n TERM t := Bell 5 2 3;\n TERM s := Sigmoid 4 2;\nEND_FUZZIFY\n\
DEFUZZIFY y\n RANGE := (0 .. 1);\n TERM a := Triangle 0 0.5 1;\n METHOD : COG;\n ACCU : MAX;\n DEFAULT := nan;\nEND_DEFUZZIFY\n\
RULEBLOCK \n ACT : MIN;\n RULE 1 : if x is t then y is a\nEND_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
    let fis = prp3::fuzzy::fcl::read(text).unwrap();
    let sets = &fis.spec().inputs[0].terms;
    close(sets[0].mf.eval(5.0), 1.0, "Bell 5 2 3 at 5");
    close(sets[0].mf.eval(3.0), 0.5, "Bell 5 2 3 crossover");
    close(sets[1].mf.eval(4.0), 0.5, "Sigmoid 4 2 at its inflection");
    assert!(
        sets[1].mf.eval(5.0) > 0.85,
        "Sigmoid 4 2 rises with slope 2"
    );
    // A negative centre is read, not refused.
    let neg = text
        .replace("Bell 5 2 3", "Bell -5 2 3")
        .replace("(0 .. 10)", "(-10 .. 10)");
    let fis = prp3::fuzzy::fcl::read(&neg).unwrap();
    close(
        fis.spec().inputs[0].terms[0].mf.eval(-5.0),
        1.0,
        "Bell -5 2 3 at -5",
    );
}

/// Every set type the library has, with parameters that fit [0, 10].
fn every_set() -> Vec<Mf> {
    vec![
        mf("trimf", &[1.0, 3.0, 7.0]),
        mf("trapmf", &[0.0, 2.0, 4.0, 8.0]),
        mf("gaussmf", &[1.5, 5.0]),
        mf("gauss2mf", &[1.0, 3.0, 2.0, 6.0]),
        mf("gauss2mf", &[1.0, 6.0, 2.0, 3.0]),
        mf("gbellmf", &[2.0, 3.0, 6.0]),
        mf("sigmf", &[2.0, 4.0]),
        mf("sigmf", &[-1.5, 6.0]),
        mf("dsigmf", &[3.0, 2.0, 3.0, 7.0]),
        mf("psigmf", &[3.0, 2.0, -2.0, 8.0]),
        // Equal and opposite gains (the closed-form crossings), either order.
        mf("dsigmf", &[-2.0, 6.0, -2.0, 3.0]),
        // Unequal gains (Newton's crossings).
        mf("dsigmf", &[2.0, 3.0, 1.0, 7.0]),
        mf("dsigmf", &[0.6, 2.0, 4.0, 8.5]),
        mf("psigmf", &[3.0, 2.0, -3.0, 8.0]),
        mf("psigmf", &[-2.0, 8.0, 2.0, 3.0]),
        mf("smf", &[1.0, 9.0]),
        mf("zmf", &[2.0, 6.0]),
        mf("pimf", &[1.0, 4.0, 6.0, 9.0]),
        mf("pimf", &[1.0, 6.0, 4.0, 9.0]),
        mf("ramp", &[2.0, 8.0]),
        mf("ramp", &[8.0, 3.0]),
        mf("rectangle", &[3.0, 6.5]),
        mf("cosine", &[5.0, 6.0]),
        mf("spike", &[4.0, 8.0]),
        mf("concave", &[4.0, 9.0]),
        mf("concave", &[7.0, 2.0]),
        mf(
            "discrete",
            &[0.0, 0.0, 2.0, 0.7, 3.0, 0.2, 6.0, 1.0, 9.0, 0.0],
        ),
    ]
}

#[test]
fn closed_form_crossings_meet_the_level() {
    for m in every_set() {
        if matches!(m, Mf::Rectangle { .. }) {
            continue; // a jump, not a crossing
        }
        let mut k = Vec::new();
        m.kinks(0.0, 10.0, &mut k);
        k.retain(|x| *x > 0.0 && *x < 10.0);
        k.extend([0.0, 10.0]);
        k.sort_by(|a, b| a.total_cmp(b));
        k.dedup();
        for w in k.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (fa, fb) = (m.eval(a), m.eval(b));
            for q in 1..10 {
                let level = fa + (fb - fa) * q as f64 / 10.0;
                if fa == fb {
                    continue;
                }
                let x = m.crossing(a, b, fa, fb, level);
                assert!(x >= a && x <= b, "{m:?} on [{a}, {b}]: {x}");
                assert!(
                    (m.eval(x) - level).abs() <= 1e-12,
                    "{m:?} on [{a}, {b}] at level {level}: μ({x}) = {}",
                    m.eval(x)
                );
            }
            // Monotone between kinks: no sample leaves [min, max] of the ends.
            for q in 1..50 {
                let y = a + (b - a) * q as f64 / 50.0;
                let v = m.eval(y);
                assert!(
                    v >= fa.min(fb) - 1e-12 && v <= fa.max(fb) + 1e-12,
                    "{m:?} not monotone on [{a}, {b}] at {y}"
                );
            }
        }
    }
}

fn one_input_system(out: Vec<Mf>, edit: impl Fn(&mut FisSpec)) -> Fis {
    let n = out.len();
    let inputs = vec![Variable {
        name: "x".into(),
        range: [0.0, 1.0],
        terms: (0..n)
            .map(|k| Term {
                name: format!("i{k}"),
                mf: Mf::Gaussian {
                    sigma: 0.15,
                    mean: k as f64 / (n - 1).max(1) as f64,
                },
            })
            .collect(),
    }];
    let outputs = vec![Variable {
        name: "y".into(),
        range: [0.0, 10.0],
        terms: out
            .into_iter()
            .enumerate()
            .map(|(k, mf)| Term {
                name: format!("o{k}"),
                mf,
            })
            .collect(),
    }];
    let rules = (0..n)
        .map(|k| Rule {
            antecedent: vec![k as i32 + 1],
            consequent: vec![((k * 7) % n) as i32 + 1],
            weight: 1.0 - 0.03 * k as f64,
            and: true,
        })
        .collect();
    let mut spec = FisSpec::mamdani("t", inputs, outputs, rules);
    edit(&mut spec);
    Fis::new(spec).unwrap()
}

#[test]
fn exact_defuzzification_matches_dense_midpoint_sampling() {
    // Midpoint sampling on n bins converges to the exact value as 1/n² where the set is
    // continuous and as 1/n at a jump (the rectangle): 4·10⁵ bins put both under 2e-5 of
    // the range, far above the exact path's own error.
    let sets = every_set();
    let methods: [(Implication, Aggregation); 5] = [
        (Implication::Min, Aggregation::Max),
        (Implication::Prod, Aggregation::Max),
        (Implication::Min, Aggregation::Sum),
        (Implication::Prod, Aggregation::ProbOr),
        (Implication::HamacherProduct, Aggregation::EinsteinSum),
    ];
    for (imp, agg) in methods {
        for defuzz in [Defuzz::Centroid, Defuzz::Bisector] {
            let exact = one_input_system(sets.clone(), |s| {
                s.implication = imp;
                s.aggregation = agg;
                s.defuzz = defuzz;
            });
            let dense = exact
                .with_resolution(Resolution::Midpoints(400_000))
                .unwrap();
            for i in 0..6 {
                let x = [0.05 + i as f64 / 5.5];
                let (mut a, mut b) = ([0.0], [0.0]);
                exact.evaluate_into(&x, &mut a).unwrap();
                dense.evaluate_into(&x, &mut b).unwrap();
                let tol = if defuzz == Defuzz::Bisector {
                    4e-5
                } else {
                    2e-5
                } * 10.0;
                assert!(
                    (a[0] - b[0]).abs() <= tol,
                    "{imp:?}/{agg:?}/{defuzz:?} at {x:?}: exact {} vs sampled {}",
                    a[0],
                    b[0]
                );
            }
        }
    }
}

#[test]
fn exact_maxima_match_dense_sampling() {
    // Not the flat-topped bell (b = 3): its peak rounds to one value over ±(2⁻⁵²)^(1/6)·a,
    // so where its maximum "starts" is ill-conditioned for any method.
    let sets: Vec<Mf> = every_set()
        .into_iter()
        .filter(|m| !matches!(m, Mf::Bell { .. }))
        .collect();
    for defuzz in [Defuzz::Mom, Defuzz::Som, Defuzz::Lom] {
        for imp in [Implication::Min, Implication::Prod] {
            let exact = one_input_system(sets.clone(), |s| {
                s.implication = imp;
                s.defuzz = defuzz;
            });
            let dense = exact.with_resolution(Resolution::Points(300_001)).unwrap();
            for i in 0..6 {
                let x = [0.05 + i as f64 / 5.5];
                let (mut a, mut b) = ([0.0], [0.0]);
                exact.evaluate_into(&x, &mut a).unwrap();
                dense.evaluate_into(&x, &mut b).unwrap();
                assert!(
                    (a[0] - b[0]).abs() <= 1e-4,
                    "{imp:?}/{defuzz:?} at {x:?}: exact {} vs sampled {}",
                    a[0],
                    b[0]
                );
            }
        }
    }
}
