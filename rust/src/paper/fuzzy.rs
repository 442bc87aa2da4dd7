//! The paper's fuzzy PI rule base (section 3, tables 1 and 2, Fig. 8).

use crate::fuzzy::{Fis, FisSpec, Mf, Rule, Term, Variable};
use crate::{Error, Result};

/// The seven sets of every variable, section 3: "NB, NM, NS, ZO, PS, PM, PB".
pub const SETS: [&str; 7] = ["NB", "NM", "NS", "ZO", "PS", "PM", "PB"];
/// Universe of E and EC: "{−6, −5, …, 6}", section 3.
pub const INPUT_RANGE: [f64; 2] = [-6.0, 6.0];
/// Universe of ΔK_P and ΔK_I: "{−60, −50, …, 60}", section 3.
pub const OUTPUT_RANGE: [f64; 2] = [-60.0, 60.0];
/// σ of the gaussians. The paper prints only "Gaussian" and Fig. 8 (missing from the text);
/// prp3 spaces the seven centres evenly and lets neighbours cross at membership ½:
/// σ = spacing / (2√(2 ln 2)) (paper-notes §3). Inputs: spacing 2.
pub const INPUT_SIGMA: f64 = 2.0 / (2.0 * 1.177_410_022_515_474_6);
/// Outputs: spacing 20, σ = 20 / (2√(2 ln 2)) = 8.4932.
pub const OUTPUT_SIGMA: f64 = 20.0 / (2.0 * 1.177_410_022_515_474_6);

/// Table 1, "Fuzzy rules of ΔK_P": rows EC = NB … PB, columns E = NB … PB, as printed.
pub const TABLE_KP: [[&str; 7]; 7] = [
    ["PB", "PB", "PM", "PM", "PS", "PS", "ZO"],
    ["PB", "PB", "PM", "PM", "PS", "ZO", "ZO"],
    ["PM", "PM", "PM", "PS", "ZO", "NS", "NM"],
    ["PM", "PS", "PS", "ZO", "NS", "NM", "NM"],
    ["PS", "PS", "ZO", "NS", "NS", "NM", "NM"],
    ["ZO", "ZO", "NS", "NM", "NM", "NM", "NB"],
    ["ZO", "NS", "NS", "NM", "NM", "NB", "NB"],
];

/// Table 2, "Fuzzy rules of ΔK_I": rows EC, columns E, as printed. Row NM, column NS reads
/// "PM" among NB/NM/NS neighbours — almost surely a typo for NM (paper-notes §3); see
/// [`Variant::Corrected`].
pub const TABLE_KI: [[&str; 7]; 7] = [
    ["NB", "NB", "NB", "NM", "NM", "ZO", "ZO"],
    ["NB", "NB", "PM", "NM", "NS", "ZO", "ZO"],
    ["NM", "NM", "NS", "NS", "ZO", "PS", "PS"],
    ["NM", "NS", "NS", "ZO", "PS", "PS", "PM"],
    ["NS", "NS", "ZO", "PS", "PS", "PM", "PM"],
    ["ZO", "ZO", "PS", "PM", "PM", "PB", "PB"],
    ["ZO", "ZO", "PS", "PM", "PB", "PB", "PB"],
];

/// The suspected typo: (row EC, column E) of table 2, printed and corrected set.
pub const TYPO_CELL: (usize, usize) = (1, 2);
/// As printed.
pub const TYPO_PRINTED: &str = "PM";
/// The reading prp3 offers as the correction.
pub const TYPO_CORRECTED: &str = "NM";

/// Which table 2 to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Variant {
    /// Table 2 exactly as printed (the default).
    #[default]
    AsPrinted,
    /// Table 2 with row NM, column NS read as NM instead of the printed PM.
    Corrected,
}

impl Variant {
    /// From `"printed"` / `"as_printed"` or `"corrected"`.
    pub fn from_name(name: &str) -> Result<Variant> {
        match name {
            "printed" | "as_printed" | "as-printed" => Ok(Variant::AsPrinted),
            "corrected" => Ok(Variant::Corrected),
            _ => Err(Error::invalid(
                "variant",
                format!("{name:?}"),
                "\"printed\" or \"corrected\"",
            )),
        }
    }
    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            Variant::AsPrinted => "printed",
            Variant::Corrected => "corrected",
        }
    }
}

fn variable(name: &str, range: [f64; 2], sigma: f64) -> Variable {
    let step = (range[1] - range[0]) / 6.0;
    Variable {
        name: name.into(),
        range,
        terms: SETS
            .iter()
            .enumerate()
            .map(|(i, s)| Term {
                name: (*s).into(),
                mf: Mf::Gaussian {
                    sigma,
                    mean: range[0] + step * i as f64,
                },
            })
            .collect(),
    }
}

fn index(set: &str) -> i32 {
    SETS.iter()
        .position(|s| *s == set)
        .map_or(0, |i| i as i32 + 1)
}

/// The plain description of the paper's system: inputs E, EC; outputs dKp, dKi; one rule
/// per table cell (49) setting both outputs; Mamdani min/max/min/max, centroid, exact.
pub fn spec(variant: Variant) -> FisSpec {
    let inputs = vec![
        variable("E", INPUT_RANGE, INPUT_SIGMA),
        variable("EC", INPUT_RANGE, INPUT_SIGMA),
    ];
    let outputs = vec![
        variable("dKp", OUTPUT_RANGE, OUTPUT_SIGMA),
        variable("dKi", OUTPUT_RANGE, OUTPUT_SIGMA),
    ];
    let mut rules = Vec::with_capacity(49);
    for row in 0..7 {
        for col in 0..7 {
            let ki = if variant == Variant::Corrected && (row, col) == TYPO_CELL {
                TYPO_CORRECTED
            } else {
                TABLE_KI[row][col]
            };
            rules.push(Rule {
                antecedent: vec![col as i32 + 1, row as i32 + 1],
                consequent: vec![index(TABLE_KP[row][col]), index(ki)],
                weight: 1.0,
                and: true,
            });
        }
    }
    let name = match variant {
        Variant::AsPrinted => "prp3_paper_fuzzy_pi",
        Variant::Corrected => "prp3_paper_fuzzy_pi_corrected",
    };
    FisSpec::mamdani(name, inputs, outputs, rules)
}

/// The paper's fuzzy PI system (inputs (E, EC), outputs (ΔK_P, ΔK_I) on [−60, 60]).
pub fn fis(variant: Variant) -> Result<Fis> {
    Fis::new(spec(variant))
}
