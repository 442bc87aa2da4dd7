//! Fuzzy inference: the closed-form centroid against independent dense quadrature,
//! hand-computed cases of every defuzzifier, policies, bad input, the paper preset and
//! its lookup surface.

use proptest::prelude::*;
use prp3::fuzzy::{
    Aggregation, AndMethod, Defuzz, Fis, FisSpec, Implication, Interpolation, Mf, OutOfRange,
    Resolution, Rule, Surface, Term, Variable,
};
use prp3::interrupt::Never;
use prp3::paper::fuzzy::{self as paper, Variant};
use prp3::Error;

fn gauss(y: f64, c: f64, s: f64) -> f64 {
    (-0.5 * ((y - c) / s).powi(2)).exp()
}

/// Independent reference: composite Simpson on 2·10⁵ panels of max_t min(h_t, g_t).
fn dense_centroid(centres: &[f64], sigma: f64, levels: &[f64], lo: f64, hi: f64) -> f64 {
    let n = 200_000;
    let h = (hi - lo) / n as f64;
    let f = |y: f64| {
        centres
            .iter()
            .zip(levels)
            .map(|(&c, &l)| l.min(gauss(y, c, sigma)))
            .fold(0.0f64, f64::max)
    };
    let (mut a, mut m) = (0.0, 0.0);
    for i in 0..=n {
        let y = lo + i as f64 * h;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        a += w * f(y);
        m += w * y * f(y);
    }
    m / a
}

fn var(name: &str, range: [f64; 2], mfs: Vec<Mf>) -> Variable {
    Variable {
        name: name.into(),
        range,
        terms: mfs
            .into_iter()
            .enumerate()
            .map(|(i, mf)| Term {
                name: format!("T{}", i + 1),
                mf,
            })
            .collect(),
    }
}

/// One input on [0, 1] with "one" = constant-ish sets: a single-input system whose rule k
/// fires output set k with strength levels[k] exactly (triangles peaking at x = 0.5 are
/// avoided: each rule's antecedent is a wide trapezoid scaled by the rule weight).
fn levels_system(outputs: Variable, levels: &[f64], spec_edit: impl Fn(&mut FisSpec)) -> Fis {
    let input = var(
        "x",
        [0.0, 1.0],
        vec![Mf::Trapezoid {
            a: -1.0,
            b: 0.0,
            c: 1.0,
            d: 2.0,
        }],
    );
    let rules = levels
        .iter()
        .enumerate()
        .map(|(k, &w)| Rule {
            antecedent: vec![1],
            consequent: vec![k as i32 + 1],
            weight: w,
            and: true,
        })
        .collect();
    let mut spec = FisSpec::mamdani("levels", vec![input], vec![outputs], rules);
    spec_edit(&mut spec);
    Fis::new(spec).expect("valid system")
}

fn eval1(fis: &Fis, x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; fis.n_outputs()];
    fis.evaluate_into(x, &mut out).expect("evaluates");
    out
}

#[test]
fn paper_closed_form_matches_dense_quadrature() {
    let fis = paper::fis(Variant::AsPrinted).unwrap();
    let spec = fis.spec().clone();
    let centres: Vec<f64> = (0..7).map(|i| -60.0 + 20.0 * i as f64).collect();
    let mut worst = 0.0f64;
    for (e, ec) in [
        (0.3, -0.7),
        (-2.0, -4.0),
        (5.5, 1.2),
        (-6.0, 6.0),
        (0.0, 0.0),
        (1.7, 3.3),
    ] {
        let out = eval1(&fis, &[e, ec]);
        // Levels computed here, independently of the engine: min of the two gaussians.
        for (j, o) in out.iter().enumerate() {
            let mut lv = [0.0f64; 7];
            for r in &spec.rules {
                let w = gauss(
                    e,
                    -6.0 + 2.0 * (r.antecedent[0] - 1) as f64,
                    paper::INPUT_SIGMA,
                )
                .min(gauss(
                    ec,
                    -6.0 + 2.0 * (r.antecedent[1] - 1) as f64,
                    paper::INPUT_SIGMA,
                ));
                let k = r.consequent[j] as usize - 1;
                lv[k] = lv[k].max(w);
            }
            let reference = dense_centroid(&centres, paper::OUTPUT_SIGMA, &lv, -60.0, 60.0);
            worst = worst.max((o - reference).abs());
        }
    }
    assert!(worst < 1e-6, "closed form vs dense quadrature: {worst}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Random equal-σ gaussian output sets (centres anywhere in the universe, random
    /// levels, some zero): the closed form equals dense quadrature.
    #[test]
    fn layer_cake_matches_dense_quadrature(
        centres in prop::collection::vec(-10.0f64..10.0, 1..7),
        sigma in 0.3f64..6.0,
        raw_levels in prop::collection::vec(prop_oneof![Just(0.0), 0.0f64..1.0, Just(1.0)], 7),
    ) {
        let n = centres.len();
        let levels = &raw_levels[..n];
        prop_assume!(levels.iter().any(|&l| l > 0.0));
        let out = var("y", [-10.0, 10.0], centres.iter().map(|&c| Mf::Gaussian { sigma, mean: c }).collect());
        let fis = levels_system(out, levels, |_| {});
        let got = eval1(&fis, &[0.5])[0];
        let reference = dense_centroid(&centres, sigma, levels, -10.0, 10.0);
        prop_assert!((got - reference).abs() < 1e-6, "{got} vs {reference}");
    }

    /// The adaptive quadrature (used for non-gaussian or unequal σ) agrees with the
    /// closed form where both apply (forced by perturbing one σ by 1e-9).
    #[test]
    fn adaptive_matches_closed_form(
        e in prop_oneof![Just(-1.475267748917976), -6.0f64..6.0],
        ec in prop_oneof![Just(-5.87436565041508), -6.0f64..6.0],
    ) {
        let fis = paper::fis(Variant::Corrected).unwrap();
        let mut spec = fis.spec().clone();
        if let Mf::Gaussian { sigma, .. } = &mut spec.outputs[0].terms[3].mf { *sigma *= 1.0 + 1e-9; }
        if let Mf::Gaussian { sigma, .. } = &mut spec.outputs[1].terms[3].mf { *sigma *= 1.0 + 1e-9; }
        let adaptive = Fis::new(spec).unwrap();
        let a = eval1(&fis, &[e, ec]);
        let b = eval1(&adaptive, &[e, ec]);
        prop_assert!((a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6, "{a:?} vs {b:?}");
    }
}

fn triangles() -> Variable {
    // Two triangles on [0, 10]: A = (0, 2, 4), B = (4, 7, 10).
    var(
        "y",
        [0.0, 10.0],
        vec![
            Mf::Triangle {
                a: 0.0,
                b: 2.0,
                c: 4.0,
            },
            Mf::Triangle {
                a: 4.0,
                b: 7.0,
                c: 10.0,
            },
        ],
    )
}

#[test]
fn hand_computed_centroid_bisector_and_maxima() {
    // Levels 1 (A) and 0.5 (B), min implication, max aggregation.
    // A: area 2, moment 4. B clipped at ½: trapezoid 4–5.5–8.5–10 of height ½,
    //   area ½·(6 + 3)/2 = 2.25, centred at 7 by symmetry → moment 15.75.
    let centroid = (4.0 + 15.75) / 4.25;
    let f = levels_system(triangles(), &[1.0, 0.5], |_| {});
    assert!((eval1(&f, &[0.5])[0] - centroid).abs() < 1e-9);
    // Bisector: half area 2.125 > A's 2, so it lies in B's part: 0.125 of B from 4:
    // B rises as (y−4)/3 until 5.5 (area of the ramp 0.375 > 0.125): (y−4)²/6 = 0.125
    // → y = 4 + √0.75.
    let f = levels_system(triangles(), &[1.0, 0.5], |s| s.defuzz = Defuzz::Bisector);
    assert!((eval1(&f, &[0.5])[0] - (4.0 + 0.75f64.sqrt())).abs() < 1e-7);
    // Maxima: height 1 reached only at y = 2.
    for d in [Defuzz::Mom, Defuzz::Som, Defuzz::Lom] {
        let f = levels_system(triangles(), &[1.0, 0.5], |s| s.defuzz = d);
        assert!((eval1(&f, &[0.5])[0] - 2.0).abs() < 1e-9, "{d:?}");
    }
    // Levels 0.5 and 0.5: the maximising set is [1, 3] ∪ [5.5, 8.5].
    let expect = [
        (Defuzz::Som, 1.0),
        (Defuzz::Lom, 8.5),
        // Centre of the union: (2·2 + 3·7)/5 = 5.
        (Defuzz::Mom, 5.0),
    ];
    for (d, want) in expect {
        let f = levels_system(triangles(), &[0.5, 0.5], |s| s.defuzz = d);
        assert!((eval1(&f, &[0.5])[0] - want).abs() < 1e-9, "{d:?}");
    }
}

#[test]
fn hand_computed_product_implication_and_sum_aggregation() {
    // Product implication scales: A·1 + B·0.5 with sum aggregation = the same as max here
    // (supports touch only at y = 4). Areas 2 and 1.5·... B area 3 scaled 0.5 → 1.5,
    // moment 7·1.5 = 10.5. Centroid = (4 + 10.5)/3.5.
    let f = levels_system(triangles(), &[1.0, 0.5], |s| {
        s.implication = Implication::Prod;
        s.aggregation = Aggregation::Sum;
    });
    assert!((eval1(&f, &[0.5])[0] - 14.5 / 3.5).abs() < 1e-8);
}

#[test]
fn sampled_mode_is_matlab_discrete_centroid() {
    // 101 points: Σ y μ / Σ μ on linspace, computed here directly.
    let f = levels_system(triangles(), &[1.0, 0.5], |s| {
        s.resolution = Resolution::Points(101)
    });
    let (mut a, mut m) = (0.0, 0.0);
    for i in 0..101 {
        let y = i as f64 * 0.1;
        let mu = Mf::Triangle {
            a: 0.0,
            b: 2.0,
            c: 4.0,
        }
        .eval(y)
        .max(
            Mf::Triangle {
                a: 4.0,
                b: 7.0,
                c: 10.0,
            }
            .eval(y)
            .min(0.5),
        );
        a += mu;
        m += y * mu;
    }
    assert!((eval1(&f, &[0.5])[0] - m / a).abs() < 1e-12);
}

#[test]
fn no_rule_fires_gives_the_middle() {
    let f = levels_system(triangles(), &[0.0, 0.0], |_| {});
    assert_eq!(eval1(&f, &[0.5])[0], 5.0);
    let f = levels_system(triangles(), &[0.0, 0.0], |s| {
        s.resolution = Resolution::Points(101)
    });
    assert_eq!(eval1(&f, &[0.5])[0], 5.0);
}

#[test]
fn sugeno_zero_and_first_order() {
    // Two rules on x ∈ [0, 1]: "x is low" (1 − x) → 2, "x is high" (x) → 1 + 3x.
    let input = var(
        "x",
        [0.0, 1.0],
        vec![
            Mf::Triangle {
                a: -1.0,
                b: 0.0,
                c: 1.0,
            },
            Mf::Triangle {
                a: 0.0,
                b: 1.0,
                c: 2.0,
            },
        ],
    );
    let output = var(
        "z",
        [0.0, 10.0],
        vec![
            Mf::Constant { value: 2.0 },
            Mf::Linear {
                coefs: vec![3.0, 1.0],
            },
        ],
    );
    let rules = vec![
        Rule {
            antecedent: vec![1],
            consequent: vec![1],
            weight: 1.0,
            and: true,
        },
        Rule {
            antecedent: vec![2],
            consequent: vec![2],
            weight: 1.0,
            and: true,
        },
    ];
    let f = Fis::new(FisSpec::sugeno("s", vec![input], vec![output], rules)).unwrap();
    for x in [0.0, 0.25, 0.8, 1.0] {
        let want = (1.0 - x) * 2.0 + x * (1.0 + 3.0 * x);
        assert!((eval1(&f, &[x])[0] - want).abs() < 1e-12);
    }
}

#[test]
fn saturation_and_raw_inputs() {
    let fis = paper::fis(Variant::AsPrinted).unwrap();
    assert_eq!(eval1(&fis, &[9.0, -20.0]), eval1(&fis, &[6.0, -6.0]));
    let raw = fis.with_out_of_range(OutOfRange::Raw).unwrap();
    assert_ne!(eval1(&raw, &[9.0, -20.0]), eval1(&raw, &[6.0, -6.0]));
    // Far outside, every membership underflows to 0: the documented middle, not NaN.
    assert_eq!(eval1(&raw, &[1e6, 1e6]), vec![0.0, 0.0]);
}

#[test]
fn typo_changes_dki_near_e_minus2_ec_minus4() {
    let p = paper::fis(Variant::AsPrinted).unwrap();
    let c = paper::fis(Variant::Corrected).unwrap();
    let a = eval1(&p, &[-2.0, -4.0]);
    let b = eval1(&c, &[-2.0, -4.0]);
    assert_eq!(a[0], b[0]);
    assert!(a[1] - b[1] > 50.0, "{a:?} {b:?}");
}

#[test]
fn engine_mirror_symmetry() {
    // Reflecting both inputs and every set, with the table point-mirrored and the output
    // sets negated, must give exactly the negated output (an engine symmetry).
    let fis = paper::fis(Variant::AsPrinted).unwrap();
    let mut spec = fis.spec().clone();
    for r in spec.rules.iter_mut() {
        r.antecedent = r.antecedent.iter().map(|&k| 8 - k).collect();
        r.consequent = r.consequent.iter().map(|&k| 8 - k).collect();
    }
    let mirrored = Fis::new(spec).unwrap();
    for (e, ec) in [(0.3, -0.7), (-2.0, -4.0), (5.5, 1.2), (1.1, 2.9)] {
        let a = eval1(&fis, &[e, ec]);
        let b = eval1(&mirrored, &[-e, -ec]);
        assert!((a[0] + b[0]).abs() < 1e-9 && (a[1] + b[1]).abs() < 1e-9);
    }
}

#[test]
fn bad_input_names_the_item() {
    let spec = paper::spec(Variant::AsPrinted);
    let name_of = |e: Error| match e {
        Error::InvalidParameter { name, .. } => name,
        other => panic!("{other:?}"),
    };
    let mut s = spec.clone();
    s.inputs[0].terms[2].mf = Mf::Gaussian {
        sigma: 0.0,
        mean: 0.0,
    };
    assert!(name_of(Fis::new(s).unwrap_err()).contains("input 1 (E) set NS sigma"));
    let mut s = spec.clone();
    s.rules[4].consequent[1] = 9;
    assert!(name_of(Fis::new(s).unwrap_err()).contains("rule 5 set of output 2 (dKi)"));
    let mut s = spec.clone();
    s.outputs[0].range = [1.0, 1.0];
    assert!(name_of(Fis::new(s).unwrap_err()).contains("output 1 (dKp) range"));
    let mut s = spec.clone();
    s.inputs[1].terms[0].mf = Mf::Triangle {
        a: 1.0,
        b: 0.0,
        c: 2.0,
    };
    assert!(name_of(Fis::new(s).unwrap_err()).contains("input 2 (EC) set NB points"));
    let fis = Fis::new(spec).unwrap();
    let mut out = [0.0; 2];
    let e = fis.evaluate_into(&[f64::NAN, 0.0], &mut out).unwrap_err();
    assert!(name_of(e).contains("input 1 (E)"));
    assert!(fis.evaluate_into(&[0.0], &mut out).is_err());
}

#[test]
fn table_rules_reject_wrong_shapes_and_names() {
    let spec = paper::spec(Variant::AsPrinted);
    let t: Vec<Vec<String>> = vec![vec!["ZO".to_string(); 7]; 6];
    assert!(prp3::fuzzy::table_rules(
        [&spec.inputs[0], &spec.inputs[1]],
        &spec.outputs[0],
        0,
        2,
        &t
    )
    .is_err());
    let mut t: Vec<Vec<String>> = vec![vec!["ZO".to_string(); 7]; 7];
    t[2][3] = "XX".into();
    let e = prp3::fuzzy::table_rules(
        [&spec.inputs[0], &spec.inputs[1]],
        &spec.outputs[0],
        0,
        2,
        &t,
    )
    .unwrap_err();
    assert!(e.to_string().contains("EC = NS, E = ZO"), "{e}");
}

#[test]
fn paper_surface_default_error() {
    // The corrected table at 301 points (the default 1101 points, needed by the printed
    // table's steep ΔK_I ridge, is checked in tests/test_fuzzy.py on a release build).
    for v in [Variant::Corrected] {
        let fis = paper::fis(v).unwrap();
        let n = 301;
        let s = Surface::from_fis(&fis, n, n, Interpolation::Bilinear, &Never).unwrap();
        for &e in s.max_error() {
            assert!(e <= 0.12, "{v:?}: {e}");
        }
        // The reported error is a real maximum: an independent off-grid probe stays below
        // it (up to the probe's own sampling of the same function).
        let mut worst = 0.0f64;
        for i in 0..97 {
            for j in 0..89 {
                let (x, y) = (-6.0 + 12.0 * i as f64 / 96.0, -6.0 + 12.0 * j as f64 / 88.0);
                let exact = eval1(&fis, &[x, y]);
                let approx = s.eval(x, y);
                worst = worst
                    .max((exact[0] - approx[0]).abs())
                    .max((exact[1] - approx[1]).abs());
            }
        }
        let reported = s.max_error().iter().cloned().fold(0.0, f64::max);
        assert!(worst <= 1.5 * reported + 1e-9, "{worst} vs {reported}");
        // Saturation to the grid.
        assert_eq!(s.eval(100.0, -100.0), s.eval(6.0, -6.0));
    }
}

#[test]
fn surface_is_exact_at_nodes_and_bicubic_is_more_accurate() {
    let fis = paper::fis(Variant::AsPrinted).unwrap();
    let lin = Surface::from_fis(&fis, 61, 61, Interpolation::Bilinear, &Never).unwrap();
    let cub = Surface::from_fis(&fis, 61, 61, Interpolation::Bicubic, &Never).unwrap();
    let node = eval1(&fis, &[-6.0 + 0.2 * 13.0, -6.0 + 0.2 * 40.0]);
    let got = lin.eval(-6.0 + 0.2 * 13.0, -6.0 + 0.2 * 40.0);
    assert!((node[0] - got[0]).abs() < 1e-9 && (node[1] - got[1]).abs() < 1e-9);
    assert!(cub.max_error()[0] < lin.max_error()[0]);
}

#[test]
fn spec_accessors_and_ops() {
    let mut spec = paper::spec(Variant::AsPrinted);
    spec.and_method = AndMethod::Prod;
    let f = Fis::new(spec).unwrap();
    assert_eq!(f.n_inputs(), 2);
    assert_eq!(f.n_outputs(), 2);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    /// Mutated `.fis` files (deletions, insertions, repeats) never panic: they parse to a
    /// valid system or give an error.
    #[test]
    fn fis_parser_survives_mutations(
        edits in prop::collection::vec((0usize..4000, 0u8..3, "[ -~\n]{0,8}"), 1..8),
    ) {
        let fis = paper::fis(Variant::AsPrinted).unwrap();
        let mut text = prp3::fuzzy::fisfile::write(&fis).into_bytes();
        for (pos, op, s) in edits {
            let p = pos % text.len().max(1);
            match op {
                0 => { text.remove(p.min(text.len().saturating_sub(1))); }
                1 => { for (k, b) in s.bytes().enumerate() { let at = (p + k).min(text.len()); text.insert(at, b); } }
                _ => { let chunk: Vec<u8> = text[p..(p + 12).min(text.len())].to_vec(); for _ in 0..3 { text.splice(p..p, chunk.iter().cloned()); } }
            }
        }
        let text = String::from_utf8_lossy(&text);
        if let Ok(f) = prp3::fuzzy::fisfile::read(&text) {
            let mut out = vec![0.0; f.n_outputs()];
            let x = vec![0.0; f.n_inputs()];
            prop_assert!(f.evaluate_into(&x, &mut out).is_ok());
            prop_assert!(out.iter().all(|v| v.is_finite()));
        }
    }
}

#[test]
fn fis_and_fcl_round_trips() {
    use prp3::fuzzy::{fcl, fisfile};
    for v in [Variant::AsPrinted, Variant::Corrected] {
        let fis = paper::fis(v).unwrap();
        let back = fisfile::read(&fisfile::write(&fis)).unwrap();
        assert_eq!(back, fis);
        let text = fcl::write(&fis).unwrap();
        let back = fcl::read(&text).unwrap();
        assert_eq!(back.spec().inputs, fis.spec().inputs);
        assert_eq!(back.spec().outputs, fis.spec().outputs);
        assert_eq!(back.spec().rules, fis.spec().rules);
        assert_eq!(eval1(&back, &[1.3, -2.2]), eval1(&fis, &[1.3, -2.2]));
    }
    // Every set type, weights, negation, OR rules, other methods.
    let mut spec = FisSpec::mamdani(
        "mixed",
        vec![var(
            "x",
            [0.0, 1.0],
            vec![
                Mf::Triangle {
                    a: 0.0,
                    b: 0.2,
                    c: 0.5,
                },
                Mf::Trapezoid {
                    a: 0.1,
                    b: 0.3,
                    c: 0.6,
                    d: 0.9,
                },
                Mf::Bell {
                    a: 0.2,
                    b: 2.0,
                    c: 0.5,
                },
                Mf::Sigmoid { a: 10.0, c: 0.5 },
                Mf::Gauss2 {
                    sigma1: 0.1,
                    mean1: 0.4,
                    sigma2: 0.2,
                    mean2: 0.6,
                },
            ],
        )],
        vec![var(
            "y",
            [-1.0, 1.0],
            vec![
                Mf::Gaussian {
                    sigma: 0.3,
                    mean: -0.5,
                },
                Mf::Triangle {
                    a: 0.0,
                    b: 0.5,
                    c: 1.0,
                },
            ],
        )],
        vec![
            Rule {
                antecedent: vec![-1],
                consequent: vec![1],
                weight: 0.5,
                and: true,
            },
            Rule {
                antecedent: vec![4],
                consequent: vec![2],
                weight: 1.0,
                and: false,
            },
        ],
    );
    spec.and_method = AndMethod::Prod;
    spec.implication = Implication::Prod;
    spec.aggregation = Aggregation::Sum;
    spec.defuzz = Defuzz::Bisector;
    spec.resolution = Resolution::Points(333);
    spec.out_of_range = OutOfRange::Raw;
    let fis = Fis::new(spec).unwrap();
    assert_eq!(
        prp3::fuzzy::fisfile::read(&prp3::fuzzy::fisfile::write(&fis)).unwrap(),
        fis
    );
    let back = prp3::fuzzy::fcl::read(&prp3::fuzzy::fcl::write(&fis).unwrap()).unwrap();
    // A one-condition rule has no connective in FCL (AND and OR give the same strength).
    assert_eq!(back.spec().rules[0], fis.spec().rules[0]);
    assert_eq!(
        back.spec().rules[1].antecedent,
        fis.spec().rules[1].antecedent
    );
    assert_eq!(eval1(&back, &[0.37]), eval1(&fis, &[0.37]));
    assert_eq!(back.spec().inputs, fis.spec().inputs);
    assert_eq!(back.spec().resolution, Resolution::Points(333));
    assert_eq!(back.spec().defuzz, Defuzz::Bisector);
    assert_eq!(back.spec().aggregation, Aggregation::Sum);
}

#[test]
fn fcl_reads_standard_points_and_reports_lines() {
    let text = "FUNCTION_BLOCK t\nVAR_INPUT\n x : REAL;\nEND_VAR\nVAR_OUTPUT\n y : REAL;\nEND_VAR\n\
FUZZIFY x\n RANGE := (0 .. 10);\n TERM lo := (0, 0) (2, 1) (5, 0);\n TERM hi := (3,0) (6,1) (8,1) (10,0);\nEND_FUZZIFY\n\
DEFUZZIFY y\n RANGE := (0 .. 1);\n TERM a := trian 0 0.2 0.4;\n TERM b := trian 0.5 0.8 1;\n METHOD : COG;\n DEFAULT := 0;\nEND_DEFUZZIFY\n\
RULEBLOCK r\n AND : MIN;\n ACT : MIN;\n ACCU : MAX;\n RULE 1 : IF x IS lo THEN y IS a;\n RULE 2 : IF x IS hi THEN y IS b;\nEND_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
    let fis = prp3::fuzzy::fcl::read(text).unwrap();
    // A point list of any length is a piecewise-linear set: this one is a trapezoid.
    let trapezoid = Mf::Trapezoid {
        a: 3.0,
        b: 6.0,
        c: 8.0,
        d: 10.0,
    };
    let set = &fis.spec().inputs[0].terms[1].mf;
    assert!(matches!(set, Mf::Discrete { points } if points.len() == 4));
    for i in 0..=1000 {
        let x = -1.0 + 12.0 * i as f64 / 1000.0;
        assert!((set.eval(x) - trapezoid.eval(x)).abs() < 1e-15, "x = {x}");
    }
    let bad = text.replace("RULE 2 : IF x IS hi", "RULE 2 : IF x IS middle");
    match prp3::fuzzy::fcl::read(&bad).unwrap_err() {
        Error::Parse { line, message } => {
            assert_eq!(line, 25);
            assert!(message.contains("middle"), "{message}");
        }
        e => panic!("{e:?}"),
    }
    let bad = text.replace("RANGE := (0 .. 10);", "RANGE := (0 10);");
    match prp3::fuzzy::fcl::read(&bad).unwrap_err() {
        Error::Parse { line, message } => {
            assert_eq!(line, 9);
            assert!(message.contains("'..'"), "{message}");
        }
        e => panic!("{e:?}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    /// Mutated FCL files never panic.
    #[test]
    fn fcl_parser_survives_mutations(
        edits in prop::collection::vec((0usize..6000, 0u8..3, "[ -~\n]{0,8}"), 1..8),
    ) {
        let fis = paper::fis(Variant::AsPrinted).unwrap();
        let mut text = prp3::fuzzy::fcl::write(&fis).unwrap().into_bytes();
        for (pos, op, s) in edits {
            let p = pos % text.len().max(1);
            match op {
                0 => { text.remove(p.min(text.len().saturating_sub(1))); }
                1 => { for b in s.bytes().rev() { text.insert(p, b); } }
                _ => { let chunk: Vec<u8> = text[p..(p + 12).min(text.len())].to_vec(); for _ in 0..3 { text.splice(p..p, chunk.iter().cloned()); } }
            }
        }
        let text = String::from_utf8_lossy(&text);
        if let Ok(f) = prp3::fuzzy::fcl::read(&text) {
            let mut out = vec![0.0; f.n_outputs()];
            let x = vec![0.0; f.n_inputs()];
            prop_assert!(f.evaluate_into(&x, &mut out).is_ok());
            prop_assert!(out.iter().all(|v| v.is_finite()));
        }
    }
}

/// A deterministic xorshift stream in [0, 1) (no RNG dependency).
struct Stream(u64);
impl Stream {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A synthetic surface: arbitrary node values, so every output and cell differs.
fn synthetic_surface(nx: usize, ny: usize, no: usize, m: Interpolation) -> Surface {
    let mut st = Stream(0x9e37_79b9_7f4a_7c15 ^ (nx * 31 + ny * 7 + no) as u64);
    let values: Vec<f64> = (0..nx * ny * no)
        .map(|_| 200.0 * st.next() - 100.0)
        .collect();
    Surface::from_parts(
        [-6.0, 6.0],
        [-2.5, 4.0],
        nx,
        ny,
        no,
        m,
        values,
        vec![0.0; no],
    )
    .unwrap()
}

/// Points: random inside and around the universes, the edges and nodes, ±∞, NaN.
fn probe_points(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut st = Stream(12345);
    let special = [
        -6.0,
        6.0,
        -2.5,
        4.0,
        0.0,
        -6.000_000_000_000_001,
        5.999_999_999_999_999,
        1e300,
        -1e300,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        -0.0,
        f64::MIN_POSITIVE,
    ];
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for &a in &special {
        for &b in &special {
            xs.push(a);
            ys.push(b);
        }
    }
    while xs.len() < n {
        xs.push(-9.0 + 18.0 * st.next());
        ys.push(-5.0 + 12.0 * st.next());
    }
    (xs, ys)
}

#[test]
fn bilinear_eval_is_the_documented_arithmetic() {
    // Independent reference: clamp to the grid (NaN to the lower edge), the cell, then
    // t = v00 + fx (v10 − v00), u = v01 + fx (v11 − v01), t + fy (u − t): bit for bit.
    let (nx, ny, no) = (37, 23, 2);
    let s = synthetic_surface(nx, ny, no, Interpolation::Bilinear);
    let v = s.values();
    let axis = |p: f64, lo: f64, hi: f64, n: usize| {
        let u = ((p - lo) * ((n - 1) as f64 / (hi - lo))).clamp(0.0, (n - 1) as f64);
        let u = if u.is_nan() { 0.0 } else { u };
        let i = (u.floor() as usize).min(n - 2);
        (i, u - i as f64)
    };
    let (xs, ys) = probe_points(5000);
    for (&x, &y) in xs.iter().zip(&ys) {
        let (ix, fx) = axis(x, -6.0, 6.0, nx);
        let (iy, fy) = axis(y, -2.5, 4.0, ny);
        let at = |i: usize, j: usize, k: usize| v[(j * nx + i) * no + k];
        let want = |k: usize| {
            let t = at(ix, iy, k) + fx * (at(ix + 1, iy, k) - at(ix, iy, k));
            let u = at(ix, iy + 1, k) + fx * (at(ix + 1, iy + 1, k) - at(ix, iy + 1, k));
            t + fy * (u - t)
        };
        let got = s.eval(x, y);
        for (k, g) in got.iter().enumerate() {
            assert_eq!(g.to_bits(), want(k).to_bits(), "({x}, {y}) output {k}");
            assert_eq!(s.eval_output(k, x, y).to_bits(), want(k).to_bits());
        }
    }
}

#[test]
fn eval_batch_gives_the_bits_of_eval() {
    let (xs, ys) = probe_points(3001); // not a multiple of the batch's chunk
    for (nx, ny, no, m) in [
        (41, 29, 2, Interpolation::Bilinear),
        (5, 2, 1, Interpolation::Bilinear),
        (17, 19, 3, Interpolation::Bilinear),
        (2, 2, 4, Interpolation::Bilinear),
        (13, 11, 2, Interpolation::Bicubic),
    ] {
        let s = synthetic_surface(nx, ny, no, m);
        let mut out = vec![f64::NAN; xs.len() * no];
        s.eval_batch(&xs, &ys, &mut out).unwrap();
        let mut one = vec![0.0; no];
        for (i, (&x, &y)) in xs.iter().zip(&ys).enumerate() {
            s.eval_into(x, y, &mut one);
            for k in 0..no {
                assert_eq!(
                    out[i * no + k].to_bits(),
                    one[k].to_bits(),
                    "{nx}×{ny}×{no} {m:?} at ({x}, {y}) output {k}"
                );
            }
        }
        // The fixed-width form the servo batch inlines: the bits of `eval` lane by lane.
        if m == Interpolation::Bilinear {
            for (xc, yc) in xs.chunks_exact(8).zip(ys.chunks_exact(8)) {
                let (x8, y8): ([f64; 8], [f64; 8]) =
                    (xc.try_into().unwrap(), yc.try_into().unwrap());
                let [a, b] = s.eval_lanes(&x8, &y8);
                for l in 0..8 {
                    let e = s.eval(x8[l], y8[l]);
                    assert_eq!(
                        [a[l].to_bits(), b[l].to_bits()],
                        [e[0].to_bits(), e[1].to_bits()]
                    );
                }
            }
        }
        // Mismatched buffers are an error, not a panic.
        assert!(s.eval_batch(&xs, &ys[1..], &mut out).is_err());
        assert!(s.eval_batch(&xs, &ys, &mut out[1..]).is_err());
        assert!(s.eval_batch(&[], &[], &mut []).is_ok());
    }
}

#[test]
fn the_lane_lookup_is_eval_bit_for_bit_at_every_kind_of_point() {
    // The scalar lookup branches on "strictly inside" and clips elsewhere; the lane form
    // clips every lane. Both must give the same bits at the edges, the nodes, zeros of
    // either sign, NaN and infinities included. An asymmetric grid (nx ≠ ny, ranges not centred)
    // catches a swapped axis.
    let (nx, ny) = (7, 5);
    let (xr, yr) = ([-3.0, 5.0], [-1.0, 2.5]);
    let values: Vec<f64> = (0..nx * ny * 2)
        .map(|i| ((i * 37 % 101) as f64 - 50.0) * 0.173 + (i % 3) as f64 * 1e-3)
        .collect();
    let s = Surface::from_parts(
        xr,
        yr,
        nx,
        ny,
        2,
        Interpolation::Bilinear,
        values.clone(),
        vec![0.0, 0.0],
    )
    .unwrap();
    let axis = |r: [f64; 2], n: usize| -> Vec<f64> {
        let step = (r[1] - r[0]) / (n - 1) as f64;
        let mut v = vec![
            r[0],
            r[1],
            r[0] - 1.0,
            r[1] + 1.0,
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE * 0.5,
            r[0] + 1e-300,
            r[1] - 1e-15,
        ];
        v.extend((0..n).map(|i| r[0] + i as f64 * step));
        v.extend((0..40).map(|i| r[0] + (r[1] - r[0]) * ((i as f64 * 0.618_034) % 1.0)));
        v
    };
    let mut inside = 0;
    for &x in &axis(xr, nx) {
        for &y in &axis(yr, ny) {
            let [a0, a1] = s.eval_lanes(&[x, x], &[y, y]);
            let (a, b) = ([a0[1], a1[1]], s.eval(x, y));
            assert_eq!(
                [a[0].to_bits(), a[1].to_bits()],
                [b[0].to_bits(), b[1].to_bits()],
                "at ({x:e}, {y:e}): {a:?} against eval's {b:?}"
            );
            inside += (x > xr[0] && x < xr[1] && y > yr[0] && y < yr[1]) as usize;
        }
    }
    assert!(
        inside > 1000,
        "most points take the inside branch ({inside})"
    );
    // Other surfaces take the general lookup lane by lane, with the same bits.
    let cubic = Surface::from_parts(
        xr,
        yr,
        nx,
        ny,
        2,
        Interpolation::Bicubic,
        values,
        vec![0.0, 0.0],
    )
    .unwrap();
    let [a, b] = cubic.eval_lanes(&[0.3, -2.0], &[1.1, 0.2]);
    assert_eq!([a[1], b[1]], cubic.eval(-2.0, 0.2));
}
