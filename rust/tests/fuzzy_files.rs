//! The readers on files written the way each tool writes them (`tests/data/fuzzy/`), the
//! dialects and their detection, the no-rule-fired policies, duplicate names, the size
//! caps, and round trips through every format that can hold a system.

use prp3::fuzzy::text::{Dialect, ReadOptions};
use prp3::fuzzy::{fcl, fisfile, fll, Aggregation, Defuzz, Fis, Kind, Mf, NoRuleFired, OutOfRange};
use prp3::Error;

fn data(name: &str) -> String {
    let p = format!("{}/tests/data/fuzzy/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

fn read(name: &str) -> Fis {
    let text = data(name);
    let r = if name.ends_with(".fis") {
        fisfile::read(&text)
    } else if name.ends_with(".fcl") {
        fcl::read(&text)
    } else {
        fll::read(&text)
    };
    r.unwrap_or_else(|e| panic!("{name}: {e}"))
}

const FILES: [&str; 9] = [
    "matlab_builtins.fis",
    "matlab_old_padded.fis",
    "matlab_bom.fis",
    "matlab_sugeno.fis",
    "iec_heater.fcl",
    "jfl_washer.fcl",
    "fuzzylite_dimmer.fcl",
    "fuzzylite_tank.fll",
    "fuzzylite_sugeno.fll",
];

/// Points spread over the inputs' universes (a fixed low-discrepancy sequence).
fn points(fis: &Fis, n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| {
            fis.spec()
                .inputs
                .iter()
                .enumerate()
                .map(|(k, v)| {
                    let u = ((i + 1) as f64 * (0.618_033_988_749_894_9 + 0.1 * k as f64)).fract();
                    v.range[0] + u * (v.range[1] - v.range[0])
                })
                .collect()
        })
        .collect()
}

fn outputs(fis: &Fis, xs: &[Vec<f64>]) -> Vec<f64> {
    let mut out = Vec::new();
    for x in xs {
        let mut o = vec![0.0; fis.n_outputs()];
        fis.evaluate_into(x, &mut o).unwrap();
        out.extend(o);
    }
    out
}

fn parse_error(r: prp3::Result<Fis>) -> (usize, String) {
    match r {
        Err(Error::Parse { line, message }) => (line, message),
        Err(e) => panic!("expected a parse error, got {e:?}"),
        Ok(_) => panic!("expected a parse error, got a system"),
    }
}

#[test]
fn every_file_reads_and_round_trips_through_every_format() {
    for name in FILES {
        let fis = read(name);
        let xs = points(&fis, 60);
        let want = outputs(&fis, &xs);
        let fis_text = fisfile::write(&fis);
        let fcl_text = fcl::write(&fis).unwrap();
        let fll_text = fll::write(&fis).unwrap();
        for (format, back) in [
            ("fis", fisfile::read(&fis_text)),
            ("fcl", fcl::read(&fcl_text)),
            ("fll", fll::read(&fll_text)),
        ] {
            let back = back.unwrap_or_else(|e| panic!("{name} through {format}: {e}"));
            assert_eq!(back.spec(), fis.spec(), "{name} through {format}");
            let got = outputs(&back, &xs);
            for (a, b) in got.iter().zip(&want) {
                assert!(
                    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                    "{name} through {format}: {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn matlab_files_as_matlab_writes_them() {
    let f = read("matlab_builtins.fis");
    let types: Vec<&str> = f.spec().inputs[0]
        .terms
        .iter()
        .map(|t| t.mf.type_name())
        .collect();
    assert_eq!(
        types,
        [
            "zmf", "trimf", "trapmf", "gaussmf", "gauss2mf", "gbellmf", "sigmf", "smf", "pimf",
            "dsigmf", "psigmf"
        ]
    );
    // Negated antecedents and OR rules.
    assert_eq!(f.spec().rules[1].antecedent, vec![2, -3]);
    assert!(!f.spec().rules[4].and);
    // Zero-padded parameters and the oldest rule form read as the modern file.
    let old = read("matlab_old_padded.fis");
    assert_eq!(
        old.spec().inputs[0].terms[1].mf,
        Mf::Triangle {
            a: -5.0,
            b: 0.0,
            c: 5.0
        }
    );
    assert_eq!(old.spec().rules[0].consequent, vec![3]);
    assert_eq!(old.spec().aggregation, Aggregation::Sum);
    assert_eq!(old.spec().defuzz, Defuzz::Bisector);
    // A byte-order mark changes nothing but the name.
    let bom = read("matlab_bom.fis");
    assert_eq!(bom.spec().inputs, old.spec().inputs);
    assert_eq!(bom.spec().rules, old.spec().rules);
    // Sugeno: Range=[0 0] output, an input of no sets, linear and constant consequents.
    let s = read("matlab_sugeno.fis");
    assert_eq!(s.spec().kind, Kind::Sugeno);
    assert_eq!(s.spec().outputs[0].range, [0.0, 0.0]);
    assert!(s.spec().inputs[2].terms.is_empty());
}

#[test]
fn fcl_dialects_as_each_tool_writes_them() {
    let heater = read("iec_heater.fcl");
    assert!(matches!(
        heater.spec().inputs[0].terms[0].mf,
        Mf::Discrete { .. }
    ));
    assert_eq!(heater.spec().aggregation, Aggregation::BoundedSum);
    assert_eq!(heater.spec().no_rule_fired, vec![NoRuleFired::Value(3.0)]);
    assert_eq!(heater.spec().rules[0].antecedent, vec![1, -3]);
    assert_eq!(heater.spec().rules[1].weight, 0.8);
    let washer = read("jfl_washer.fcl");
    // jFuzzyLogic: gbell a b mean, sigm gain centre, gauss mean σ.
    let grease = &washer.spec().inputs[1].terms;
    assert_eq!(
        grease[1].mf,
        Mf::Bell {
            a: 20.0,
            b: 2.0,
            c: 50.0
        }
    );
    assert_eq!(
        washer.spec().inputs[0].terms[2].mf,
        Mf::Sigmoid { a: 0.2, c: 70.0 }
    );
    assert_eq!(
        washer.spec().inputs[0].terms[1].mf,
        Mf::Gaussian {
            sigma: 12.0,
            mean: 50.0
        }
    );
    let dimmer = read("fuzzylite_dimmer.fcl");
    // fuzzylite: Bell centre width slope; ACCU inside DEFUZZIFY; DEFAULT := nan; no `;`.
    assert_eq!(
        dimmer.spec().inputs[0].terms[1].mf,
        Mf::Bell {
            a: 0.15,
            b: 2.5,
            c: 0.4
        }
    );
    assert_eq!(dimmer.spec().aggregation, Aggregation::ProbOr);
    assert_eq!(dimmer.spec().no_rule_fired, vec![NoRuleFired::Nan]);
    assert_eq!(dimmer.spec().rules.len(), 5);
    assert_eq!(dimmer.spec().rules[2].weight, 0.75);
}

#[test]
fn fll_as_fuzzylite_writes_it() {
    let tank = read("fuzzylite_tank.fll");
    assert_eq!(tank.spec().out_of_range, OutOfRange::Raw);
    assert_eq!(tank.spec().no_rule_fired, vec![NoRuleFired::Value(0.0)]);
    assert_eq!(
        tank.spec().inputs[0].terms[1].mf,
        Mf::Gauss2 {
            sigma1: 0.2,
            mean1: -0.2,
            sigma2: 0.2,
            mean2: 0.2
        }
    );
    let s = read("fuzzylite_sugeno.fll");
    assert_eq!(s.spec().kind, Kind::Sugeno);
    assert_eq!(s.spec().out_of_range, OutOfRange::Saturate);
    let (l, m) = parse_error(fll::read(
        &data("fuzzylite_tank.fll").replace("Gaussian -1.000 0.300", "Function 2*level"),
    ));
    assert_eq!(l, 7);
    assert!(m.contains("Function"), "{m}");
}

const SMALL: &str = "FUNCTION_BLOCK s\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\n\
FUZZIFY x\n RANGE := (0 .. 10);\n TERM lo := (0, 1) (2, 1) (3, 0);\n TERM hi := BELL 8 1 2;\nEND_FUZZIFY\n\
DEFUZZIFY y\n RANGE := (0 .. 1);\n TERM a := (0, 0) (0.5, 1) (1, 0);\n METHOD : COG;\n DEFAULT := 3;\nEND_DEFUZZIFY\n\
RULEBLOCK r\n ACT : MIN;\n ACCU : MAX;\n RULE 1 : IF x IS lo THEN y IS a;\nEND_RULEBLOCK\nEND_FUNCTION_BLOCK\n";

#[test]
fn an_ambiguous_file_asks_for_a_dialect_and_the_option_decides() {
    let (line, msg) = parse_error(fcl::read(SMALL));
    assert_eq!(line, 7);
    assert!(msg.contains("dialect"), "{msg}");
    let opts = |d| ReadOptions {
        dialect: d,
        no_rule_fired: None,
    };
    let fl = fcl::read_with(SMALL, &opts(Dialect::Fuzzylite)).unwrap();
    assert_eq!(
        fl.spec().inputs[0].terms[1].mf,
        Mf::Bell {
            a: 1.0,
            b: 2.0,
            c: 8.0
        }
    );
    let jfl = fcl::read_with(SMALL, &opts(Dialect::JFuzzyLogic)).unwrap();
    assert_eq!(
        jfl.spec().inputs[0].terms[1].mf,
        Mf::Bell {
            a: 8.0,
            b: 1.0,
            c: 2.0
        }
    );
    let (_, msg) = parse_error(fcl::read_with(SMALL, &opts(Dialect::Iec)));
    assert!(msg.contains("IEC"), "{msg}");
}

#[test]
fn no_rule_fired_follows_the_file_or_the_option() {
    let fis = fcl::read_with(
        SMALL,
        &ReadOptions {
            dialect: Dialect::Fuzzylite,
            no_rule_fired: None,
        },
    )
    .unwrap();
    // At x = 5 no rule fires (lo is 0 past 3): the file's DEFAULT.
    let mut y = [0.0];
    fis.evaluate_into(&[5.0], &mut y).unwrap();
    assert_eq!(y[0], 3.0);
    for (opt, want) in [(NoRuleFired::Middle, 0.5), (NoRuleFired::Value(-1.0), -1.0)] {
        let f = fcl::read_with(
            SMALL,
            &ReadOptions {
                dialect: Dialect::Fuzzylite,
                no_rule_fired: Some(opt),
            },
        )
        .unwrap();
        f.evaluate_into(&[5.0], &mut y).unwrap();
        assert_eq!(y[0], want);
    }
    let nan = SMALL.replace("DEFAULT := 3;", "DEFAULT := nan;");
    let f = fcl::read_with(
        &nan,
        &ReadOptions {
            dialect: Dialect::Fuzzylite,
            no_rule_fired: None,
        },
    )
    .unwrap();
    f.evaluate_into(&[5.0], &mut y).unwrap();
    assert!(y[0].is_nan());
    // A .fis file keeps MATLAB's middle.
    let m = read("matlab_builtins.fis");
    assert_eq!(m.spec().no_rule_fired, vec![NoRuleFired::Middle]);
}

#[test]
fn duplicate_names_are_refused_by_every_reader() {
    let fis = data("matlab_builtins.fis").replace("MF2='cold'", "MF2='freezing'");
    let (l, m) = parse_error(fisfile::read(&fis));
    assert!(m.contains("freezing") && l > 0, "{m}");
    let fis = data("matlab_builtins.fis").replace("Name='humidity'", "Name='temperature'");
    let (_, m) = parse_error(fisfile::read(&fis));
    assert!(m.contains("temperature"), "{m}");
    let fclt = data("iec_heater.fcl").replace("TERM hot :=", "TERM cold :=");
    let (l, m) = parse_error(fcl::read(&fclt));
    assert_eq!(l, 16);
    assert!(m.contains("cold"), "{m}");
    let fclv = data("iec_heater.fcl").replace("    rate : REAL;", "    temp : REAL;");
    let (_, m) = parse_error(fcl::read(&fclv));
    assert!(m.contains("twice"), "{m}");
    let fllt = data("fuzzylite_tank.fll").replace("term: okay", "term: low");
    let (l, m) = parse_error(fll::read(&fllt));
    assert_eq!(l, 8);
    assert!(m.contains("low"), "{m}");
    // And the system itself (what `Fis.build` reaches).
    let mut spec = read("matlab_builtins.fis").spec().clone();
    spec.outputs[0].terms[1].name = "closed".into();
    match Fis::new(spec) {
        Err(Error::InvalidParameter { name, value, .. }) => {
            assert!(
                name.contains("set name") && value.contains("closed"),
                "{name} {value}"
            )
        }
        r => panic!("{r:?}"),
    }
}

#[test]
fn sizes_from_a_file_hit_their_caps_before_any_allocation() {
    let cases: [(&str, String, &str); 5] = [
        (
            "fis",
            data("matlab_builtins.fis").replace("NumRules=8", "NumRules=1000000000"),
            "NumRules",
        ),
        (
            "fis",
            data("matlab_builtins.fis").replace("NumMFs=3", "NumMFs=100000"),
            "NumMFs",
        ),
        (
            "fis",
            data("matlab_builtins.fis").replace("Version=2.0", "Prp3Resolution=1000000000"),
            "Prp3Resolution",
        ),
        (
            "fll",
            data("fuzzylite_tank.fll").replace("Centroid 200", "Centroid 99999999999"),
            "resolution",
        ),
        (
            "fcl",
            data("iec_heater.fcl").replace(
                "TERM rising := (0, 0) (2, 1);",
                &format!("TERM rising := {};", "(0, 0) ".repeat(5000)),
            ),
            "points",
        ),
    ];
    for (format, text, what) in cases {
        let r = match format {
            "fis" => fisfile::read(&text),
            "fcl" => fcl::read(&text),
            _ => fll::read(&text),
        };
        let (_, m) = parse_error(r);
        assert!(
            m.contains(what) && (m.contains("cap") || m.contains("limit")),
            "{format}: {m}"
        );
    }
}

#[test]
fn unsupported_terms_name_the_line_the_term_and_what_is_supported() {
    let text = data("fuzzylite_dimmer.fcl").replace("Cosine 0.700 0.800", "Binary 0.5 1");
    let (l, m) = parse_error(fcl::read(&text));
    assert_eq!(l, 30);
    assert!(
        m.contains("LOW") && m.contains("Binary") && m.contains("Triangle"),
        "{m}"
    );
    let text = data("jfl_washer.fcl").replace("trian 0 10 25", "freeform 1 2");
    let (l, m) = parse_error(fcl::read(&text));
    assert_eq!(l, 28);
    assert!(
        m.contains("short") && m.contains("freeform") && m.contains("trian"),
        "{m}"
    );
}
