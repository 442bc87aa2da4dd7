//! The options of a cascade, declared once: each one's name, kind, unit, allowed values
//! and one-line doc, and the [`ServoConfig`] field it reads and writes. The binding
//! parses users' options by this table, the Python types and docs are generated from it
//! (their defaults read off the presets), and [`ServoConfig::validate`] checks every
//! range with it, naming the option as the user spells it.

use super::config::{
    AntiWindup, Controller, EcSource, InputScaling, IntegralForm, Method, OutputScaling, PlantSpec,
    ServoConfig, SurfaceSpec,
};
use super::lti::Discretisation;
use crate::error::{Error, Result};

/// An interval of allowed reals, with its ends open or closed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Whether `lo` itself is allowed.
    pub lo_closed: bool,
    /// Whether `hi` itself is allowed.
    pub hi_closed: bool,
}

/// Any finite real.
const FINITE: Range = Range {
    lo: f64::NEG_INFINITY,
    hi: f64::INFINITY,
    lo_closed: false,
    hi_closed: false,
};
/// A real > 0, finite.
const POSITIVE: Range = Range {
    lo: 0.0,
    hi: f64::INFINITY,
    lo_closed: false,
    hi_closed: false,
};
/// A real ≥ 0, finite.
const NON_NEGATIVE: Range = Range {
    lo: 0.0,
    hi: f64::INFINITY,
    lo_closed: true,
    hi_closed: false,
};
/// A real > 0, ∞ allowed (an actuator limit that never acts).
const LIMIT: Range = Range {
    lo: 0.0,
    hi: f64::INFINITY,
    lo_closed: false,
    hi_closed: true,
};

impl Range {
    /// Whether `v` is inside.
    pub fn contains(&self, v: f64) -> bool {
        let above = v > self.lo || (self.lo_closed && v == self.lo);
        let below = v < self.hi || (self.hi_closed && v == self.hi);
        above && below
    }

    /// The range in words, with `unit` after each number.
    pub fn describe(&self, unit: &str) -> String {
        let u = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        let (lo, hi) = (self.lo.is_finite(), self.hi.is_finite());
        match (lo, hi) {
            (false, false) => "a finite real".into(),
            (true, false) if self.hi_closed => format!("a real > {}{u} (or inf)", self.lo),
            (true, false) if self.lo_closed => format!("a finite real >= {}{u}", self.lo),
            (true, false) => format!("a finite real > {}{u}", self.lo),
            _ => format!(
                "a real in {}{}, {}{}{u}",
                if self.lo_closed { "[" } else { "(" },
                self.lo,
                self.hi,
                if self.hi_closed { "]" } else { ")" }
            ),
        }
    }
}

/// The most entries a sequence option (a polynomial, a matrix's rows) takes: far above
/// any plant order the servo runs (1 to 8), and a cap checked before a copy.
pub const MAX_ENTRIES: usize = 64;

/// What an option takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A real in the range.
    Real(Range),
    /// A real in the range, or None (off).
    OptionalReal(Range),
    /// An integer in [min, max].
    Count {
        /// Smallest.
        min: u64,
        /// Largest.
        max: u64,
    },
    /// An integer in [0, 2⁶⁴).
    Seed,
    /// True or False.
    Flag,
    /// One of these names.
    Choice(&'static [&'static str]),
    /// One of these names, or a lookup surface of the gains (two inputs E, EC; outputs
    /// 0 and 1 are ΔK_P, ΔK_I).
    Surface(&'static [&'static str]),
    /// A sequence of reals (coefficients, a vector).
    Reals,
    /// A square matrix of reals, by rows.
    Matrix,
}

impl Kind {
    /// The kind's name, its choices and its range (a count's as a closed range), for
    /// the table's readers.
    pub fn describe(self) -> (&'static str, &'static [&'static str], Option<Range>) {
        match self {
            Kind::Real(r) => ("real", &[], Some(r)),
            Kind::OptionalReal(r) => ("optional-real", &[], Some(r)),
            Kind::Count { min, max } => {
                let (lo, hi) = (min as f64, max as f64);
                let r = Range {
                    lo,
                    hi,
                    lo_closed: true,
                    hi_closed: true,
                };
                ("count", &[], Some(r))
            }
            Kind::Seed => ("seed", &[], None),
            Kind::Flag => ("flag", &[], None),
            Kind::Choice(c) => ("choice", c, None),
            Kind::Surface(c) => ("surface", c, None),
            Kind::Reals => ("reals", &[], None),
            Kind::Matrix => ("matrix", &[], None),
        }
    }
}

/// An option's value, as the binding converts it from Python.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A real.
    Real(f64),
    /// None: off.
    Off,
    /// An integer.
    Count(u64),
    /// True or False.
    Flag(bool),
    /// A name.
    Name(String),
    /// Reals.
    Reals(Vec<f64>),
    /// A matrix by rows.
    Matrix(Vec<Vec<f64>>),
    /// A lookup surface.
    Table(crate::fuzzy::Surface),
}

/// One option of a cascade.
pub struct CascadeOption {
    /// Its name (units as suffixes: `_s`, `_deg`, `_deg_s`; gains and factors carry none).
    pub name: &'static str,
    /// Older names it still answers to, deprecated.
    pub aliases: &'static [&'static str],
    /// What it takes.
    pub kind: Kind,
    /// Its unit, in words ("" for none).
    pub unit: &'static str,
    /// Its group in the docs.
    pub group: &'static str,
    /// One line of doc.
    pub doc: &'static str,
    /// Its value in a configuration.
    pub get: fn(&ServoConfig) -> Value,
    /// Set it in a configuration (the value already of its kind).
    set: fn(&mut ServoConfig, Value) -> Result<()>,
}

fn real(v: Value) -> f64 {
    match v {
        Value::Real(x) => x,
        Value::Count(n) => n as f64,
        _ => f64::NAN,
    }
}

fn count(v: Value) -> usize {
    match v {
        Value::Count(n) => usize::try_from(n).unwrap_or(usize::MAX),
        _ => 0,
    }
}

fn name(v: &Value) -> &str {
    match v {
        Value::Name(s) => s,
        _ => "",
    }
}

fn reals(v: Value) -> Vec<f64> {
    match v {
        Value::Reals(x) => x,
        _ => vec![],
    }
}

/// The transfer function of `c`'s plant ([] for a state-space plant).
fn tf(c: &ServoConfig) -> (Vec<f64>, Vec<f64>) {
    match &c.plant {
        PlantSpec::TransferFunction { num, den } => (num.clone(), den.clone()),
        PlantSpec::StateSpace { .. } => (vec![], vec![]),
    }
}

/// The state-space matrices of `c`'s plant ([] for a transfer function).
fn ss(c: &ServoConfig) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    match &c.plant {
        PlantSpec::StateSpace { a, b, c } => (a.clone(), b.clone(), c.clone()),
        PlantSpec::TransferFunction { .. } => (vec![], vec![], vec![]),
    }
}

fn set_ss(c: &mut ServoConfig, part: usize, v: Vec<f64>) {
    let (mut a, mut b, mut cc) = ss(c);
    *[&mut a, &mut b, &mut cc][part] = v;
    c.plant = PlantSpec::StateSpace { a, b, c: cc };
}

/// The choice among `names` that `value` names, as its index.
fn pick<T: Copy>(value: &Value, table: &[(&str, T)]) -> T {
    let n = name(value);
    table
        .iter()
        .find(|(k, _)| *k == n)
        .map_or(table[0].1, |(_, t)| *t)
}

fn pick_name<T: PartialEq>(value: T, table: &[(&'static str, T)]) -> Value {
    let n = table
        .iter()
        .find(|(_, t)| *t == value)
        .map_or("", |(k, _)| k);
    Value::Name(n.into())
}

const METHODS: [(&str, Method); 3] = [
    ("exact", Method::Exact),
    ("trapezoidal", Method::Trapezoidal),
    ("sampled", Method::Sampled),
];
const INPUT_SCALINGS: [(&str, InputScaling); 2] = [
    ("multiply", InputScaling::Multiply),
    ("divide", InputScaling::Divide),
];
const OUTPUT_SCALINGS: [(&str, OutputScaling); 2] = [
    ("normalised", OutputScaling::Normalised),
    ("raw", OutputScaling::Raw),
];
const EC_SOURCES: [(&str, EcSource); 2] = [
    ("analytic", EcSource::Analytic),
    ("difference", EcSource::Difference),
];
const INTEGRAL_FORMS: [(&str, IntegralForm); 2] = [
    ("outside", IntegralForm::GainOutside),
    ("inside", IntegralForm::GainInside),
];
const ANTI_WINDUPS: [(&str, AntiWindup); 3] = [
    ("none", AntiWindup::None),
    ("clamping", AntiWindup::Clamping),
    ("back-calculation", AntiWindup::BackCalculation),
];
const DISCRETISATIONS: [(&str, Discretisation); 3] = [
    ("zoh", Discretisation::Zoh),
    ("foh", Discretisation::Foh),
    ("tustin", Discretisation::Tustin),
];
/// The fuzzy PI's gain surfaces (`crate::paper::servo::surface`).
pub const SURFACES: [&str; 5] = [
    "paper",
    "paper-corrected",
    "paper-exact",
    "paper-corrected-exact",
    "zero",
];

/// Names of a choice table.
macro_rules! names {
    ($t:expr) => {{
        const N: usize = $t.len();
        const fn names(t: &[(&'static str, impl Copy); N]) -> [&'static str; N] {
            let mut out = [""; N];
            let mut i = 0;
            while i < N {
                out[i] = t[i].0;
                i += 1;
            }
            out
        }
        &names(&$t)
    }};
}

/// A real option on a field.
macro_rules! real_option {
    ($name:literal, [$($alias:literal),*], $range:expr, $unit:literal, $group:expr, $doc:literal, $($field:ident).+) => {
        CascadeOption {
            name: $name,
            aliases: &[$($alias),*],
            kind: Kind::Real($range),
            unit: $unit,
            group: $group,
            doc: $doc,
            get: |c| Value::Real(c.$($field).+),
            set: |c, v| {
                c.$($field).+ = real(v);
                Ok(())
            },
        }
    };
}

/// A choice option on a field, through a table of names.
macro_rules! choice_option {
    ($name:literal, $table:ident, $group:expr, $doc:literal, $($field:ident).+) => {
        CascadeOption {
            name: $name,
            aliases: &[],
            kind: Kind::Choice(names!($table)),
            unit: "",
            group: $group,
            doc: $doc,
            get: |c| pick_name(c.$($field).+, &$table),
            set: |c, v| {
                c.$($field).+ = pick(&v, &$table);
                Ok(())
            },
        }
    };
}

const PLANT: &str = "plant";
const LOOPS: &str = "cascade gains";
const FUZZY: &str = "fuzzy PI (paper section 3)";
const METHOD: &str = "method";
const BEYOND: &str = "beyond the paper";
const RUN: &str = "run and metrics";

/// Every option, in the order they are applied: a method's defaults (step,
/// discretisation) come before the step and discretisation a user gives.
pub static OPTIONS: &[CascadeOption] = &[
    CascadeOption {
        name: "method",
        aliases: &[],
        kind: Kind::Choice(names!(METHODS)),
        unit: "",
        group: METHOD,
        doc: "exact closed loop (the PI preset), trapezoidal continuous loop (the fuzzy preset) or sampled drive; choosing one sets its default step_s and discretisation",
        get: |c| pick_name(c.method, &METHODS),
        set: |c, v| {
            let m = pick(&v, &METHODS);
            if m != c.method {
                (c.step_s, c.discretisation) = crate::paper::servo::method_defaults(m);
            }
            c.method = m;
            Ok(())
        },
    },
    CascadeOption {
        name: "plant_num",
        aliases: &[],
        kind: Kind::Reals,
        unit: "",
        group: PLANT,
        doc: "motor u -> angle numerator, descending powers of s (Table 3: 13.1345 s + 5.909)",
        get: |c| Value::Reals(tf(c).0),
        set: |c, v| {
            c.plant = PlantSpec::TransferFunction { num: reals(v), den: tf(c).1 };
            Ok(())
        },
    },
    CascadeOption {
        name: "plant_den",
        aliases: &[],
        kind: Kind::Reals,
        unit: "",
        group: PLANT,
        doc: "motor denominator, descending powers of s (Table 3: 1.421e-9 s^4 + 8.1821e-6 s^3 + 3.7e-3 s^2 + 1.3e-3 s)",
        get: |c| Value::Reals(tf(c).1),
        set: |c, v| {
            c.plant = PlantSpec::TransferFunction { num: tf(c).0, den: reals(v) };
            Ok(())
        },
    },
    CascadeOption {
        name: "plant_a",
        aliases: &[],
        kind: Kind::Matrix,
        unit: "",
        group: PLANT,
        doc: "state-space motor x' = A x + B u, angle = C x: A (n x n), with plant_b and plant_c",
        get: |c| {
            let (a, _, _) = ss(c);
            let n = (a.len() as f64).sqrt() as usize;
            Value::Matrix(a.chunks(n.max(1)).map(<[f64]>::to_vec).collect())
        },
        set: |c, v| {
            let Value::Matrix(rows) = v else { return Ok(()) };
            let n = rows.len();
            if rows.iter().any(|r| r.len() != n) {
                return Err(Error::invalid("plant_a", "a ragged matrix", "an n x n matrix"));
            }
            set_ss(c, 0, rows.concat());
            Ok(())
        },
    },
    CascadeOption {
        name: "plant_b",
        aliases: &[],
        kind: Kind::Reals,
        unit: "",
        group: PLANT,
        doc: "state-space input vector B (n), with plant_a and plant_c",
        get: |c| Value::Reals(ss(c).1),
        set: |c, v| {
            set_ss(c, 1, reals(v));
            Ok(())
        },
    },
    CascadeOption {
        name: "plant_c",
        aliases: &[],
        kind: Kind::Reals,
        unit: "",
        group: PLANT,
        doc: "state-space output row C (n), with plant_a and plant_b",
        get: |c| Value::Reals(ss(c).2),
        set: |c, v| {
            set_ss(c, 2, reals(v));
            Ok(())
        },
    },
    real_option!("position_kp", [], FINITE, "1/s", LOOPS, "position PI (28 s + 1.8)/s: proportional gain (Table 3: 28)", position_kp),
    real_option!("position_ki", [], FINITE, "1/s^2", LOOPS, "position PI integral gain (Table 3: 1.8)", position_ki),
    real_option!("speed_kp", [], FINITE, "u per deg/s", LOOPS, "speed PI K_P0 (Table 3: 40)", speed_kp),
    real_option!("speed_ki", [], FINITE, "u per deg", LOOPS, "speed PI K_I0 (Table 3: 3)", speed_ki),
    real_option!("k_e", [], POSITIVE, "", FUZZY, "quantisation factor of the speed error e (Table 3: 0.003)", fuzzy.k_e),
    real_option!("k_ec", [], POSITIVE, "", FUZZY, "quantisation factor of its rate ec (Table 3: 0.0001)", fuzzy.k_ec),
    real_option!("k_up", [], FINITE, "", FUZZY, "proportionality factor of dK_P (Table 3: 23)", fuzzy.k_up),
    real_option!("k_ui", [], FINITE, "", FUZZY, "proportionality factor of dK_I (Table 3: 0.8)", fuzzy.k_ui),
    choice_option!("input_scaling", INPUT_SCALINGS, FUZZY, "E = K_e e, EC = K_ec ec (the preset) or E = e / K_e, EC = ec / K_ec; clamped to the input universe", fuzzy.input_scaling),
    choice_option!("output_scaling", OUTPUT_SCALINGS, FUZZY, "dK = K_u u / 60 with u on [-60, 60] (the preset) or dK = K_u u", fuzzy.output_scaling),
    choice_option!("ec", EC_SOURCES, FUZZY, "ec = de/dt from the model (the preset) or a backward difference over a fuzzy update", fuzzy.ec_source),
    real_option!("ec_filter_s", ["ec_filter"], NON_NEGATIVE, "s", FUZZY, "time constant of a first-order low-pass on the differenced ec (0: off; only with ec = \"difference\")", fuzzy.ec_filter_s),
    real_option!("input_range", [], POSITIVE, "", FUZZY, "half-width of the input universe (section 3: 6)", fuzzy.input_range),
    real_option!("output_range", [], POSITIVE, "", FUZZY, "half-width of the output universe (section 3: 60)", fuzzy.output_range),
    CascadeOption {
        name: "surface",
        aliases: &[],
        kind: Kind::Surface(&SURFACES),
        unit: "",
        group: FUZZY,
        doc: "rule tables as printed or with table 2's typo corrected, on the lookup surface or by exact inference; \"zero\" makes the fuzzy PI the PI; or a user's system, tabulated (its settings name it \"custom\")",
        get: |c| Value::Name(c.surface.name().into()),
        set: |c, v| {
            c.surface = match v {
                Value::Table(table) => SurfaceSpec::Surface {
                    name: "custom".into(),
                    table,
                },
                v => crate::paper::servo::surface(name(&v))?,
            };
            Ok(())
        },
    },
    choice_option!("integral_form", INTEGRAL_FORMS, FUZZY, "u = K_P e + K_I int(e) (the preset) or u = K_P e + int(K_I e)", integral_form),
    real_option!("step_s", ["step"], POSITIVE, "s", METHOD, "integration step", step_s),
    CascadeOption {
        name: "position_every",
        aliases: &[],
        kind: Kind::Count { min: 1, max: 1_000_000 },
        unit: "steps",
        group: METHOD,
        doc: "update the position loop every this many steps (sampled method)",
        get: |c| Value::Count(c.position_every as u64),
        set: |c, v| {
            c.position_every = count(v);
            Ok(())
        },
    },
    CascadeOption {
        name: "fuzzy_every",
        aliases: &[],
        kind: Kind::Count { min: 1, max: 1_000_000 },
        unit: "steps",
        group: METHOD,
        doc: "update the fuzzy gains every this many steps",
        get: |c| Value::Count(c.fuzzy_every as u64),
        set: |c, v| {
            c.fuzzy_every = count(v);
            Ok(())
        },
    },
    choice_option!("discretisation", DISCRETISATIONS, METHOD, "hold of the exact method's reference or of the sampled plant's input", discretisation),
    CascadeOption {
        name: "computation_delay",
        aliases: &[],
        kind: Kind::Flag,
        unit: "",
        group: METHOD,
        doc: "apply each controller output one step late (sampled method): a drive's computation delay",
        get: |c| Value::Flag(c.computation_delay),
        set: |c, v| {
            c.computation_delay = v == Value::Flag(true);
            Ok(())
        },
    },
    real_option!("velocity_feedforward", [], FINITE, "", BEYOND, "w_r += k_v q_dot_ref (0: off, 1: full)", velocity_feedforward),
    real_option!("acceleration_feedforward", [], FINITE, "u per deg/s^2", BEYOND, "u += k_a q_ddot_ref (0: off)", acceleration_feedforward),
    CascadeOption {
        name: "saturation",
        aliases: &[],
        kind: Kind::OptionalReal(LIMIT),
        unit: "u",
        group: BEYOND,
        doc: "actuator limit |u| <= this (None: none; sampled and trapezoidal methods)",
        get: |c| c.saturation.map_or(Value::Off, Value::Real),
        set: |c, v| {
            c.saturation = (v != Value::Off).then(|| real(v));
            Ok(())
        },
    },
    choice_option!("anti_windup", ANTI_WINDUPS, BEYOND, "the speed integrator at the limit: integrate regardless, clamp (conditional integration) or back-calculate", anti_windup),
    real_option!("back_calculation_gain", [], NON_NEGATIVE, "1/s", BEYOND, "back-calculation gain k_b (anti_windup = \"back-calculation\")", back_calculation_gain),
    CascadeOption {
        name: "load",
        aliases: &[],
        kind: Kind::OptionalReal(FINITE),
        unit: "u",
        group: BEYOND,
        doc: "a load step at the plant input from load_time_s on (None: none)",
        get: |c| c.load.map_or(Value::Off, Value::Real),
        set: |c, v| {
            c.load = (v != Value::Off).then(|| real(v));
            Ok(())
        },
    },
    real_option!("load_time_s", ["load_time"], FINITE, "s", BEYOND, "when the load step starts", load_time_s),
    real_option!("encoder_resolution_deg", ["encoder_resolution"], NON_NEGATIVE, "deg", BEYOND, "encoder resolution per count (0: ideal)", encoder_resolution_deg),
    real_option!("angle_noise_deg", ["angle_noise"], NON_NEGATIVE, "deg", BEYOND, "standard deviation of white noise on the measured angle, drawn each step", angle_noise_deg),
    real_option!("speed_noise_deg_s", ["speed_noise"], NON_NEGATIVE, "deg/s", BEYOND, "standard deviation of white noise on the measured speed, drawn each step", speed_noise_deg_s),
    CascadeOption {
        name: "seed",
        aliases: &[],
        kind: Kind::Seed,
        unit: "",
        group: BEYOND,
        doc: "seed of the noise (xoshiro256++ seeded by SplitMix64)",
        get: |c| Value::Count(c.seed),
        set: |c, v| {
            c.seed = match v {
                Value::Count(n) => n,
                _ => 0,
            };
            Ok(())
        },
    },
    real_option!("transmission", [], POSITIVE, "deg per joint unit", RUN, "motor degrees per joint unit (section 4: 1, i.e. 1 mm <-> 1 deg)", transmission),
    real_option!("divergence_bound_deg", ["divergence_bound"], POSITIVE, "deg", RUN, "a run stops with a DivergenceError when |angle| exceeds this", divergence_bound),
    CascadeOption {
        name: "allow_unstable",
        aliases: &[],
        kind: Kind::Flag,
        unit: "",
        group: RUN,
        doc: "run even when the stability check at the gains at rest fails",
        get: |c| Value::Flag(c.allow_unstable),
        set: |c, v| {
            c.allow_unstable = v == Value::Flag(true);
            Ok(())
        },
    },
    real_option!("duration_s", ["duration"], POSITIVE, "s", RUN, "simulated time of simulate_leg and the metrics-only runs (Table 3: 0.3)", duration_s),
    real_option!("record_step_s", ["record_step"], POSITIVE, "s", RUN, "recording step of the metrics-only runs (rounded to whole steps)", record_step_s),
    real_option!("band", [], POSITIVE, "of the stroke", RUN, "band of the adjustment and settling times, a fraction of the stroke", metrics.band),
    real_option!("lag_max_s", ["lag_max"], NON_NEGATIVE, "s", RUN, "largest lag the lag search tries", metrics.lag_max_s),
    real_option!("lag_resolution_s", ["lag_resolution"], POSITIVE, "s", RUN, "resolution of the lag search", metrics.lag_resolution_s),
];

/// The presets a cascade starts from.
pub const PRESETS: [&str; 2] = ["paper", "digital-drive"];

/// The option `name`, and whether `name` is a deprecated alias of it. An unknown name is
/// an error that suggests the closest one.
pub fn find(name: &str) -> Result<(&'static CascadeOption, bool)> {
    if let Some(o) = OPTIONS.iter().find(|o| o.name == name) {
        return Ok((o, false));
    }
    if let Some(o) = OPTIONS.iter().find(|o| o.aliases.contains(&name)) {
        return Ok((o, true));
    }
    let near = OPTIONS
        .iter()
        .flat_map(|o| std::iter::once(o.name).chain(o.aliases.iter().copied()))
        .min_by_key(|n| edit_distance(name, n))
        .unwrap_or("");
    Err(Error::invalid(
        name,
        "an unknown option",
        format!("an option of prp3.paper.cascade (did you mean {near:?}?)"),
    ))
}

/// Levenshtein distance between `a` and `b`.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (prev + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            prev = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

impl CascadeOption {
    /// An error unless `value` is of this option's kind and in its range.
    pub fn check(&self, value: &Value) -> Result<()> {
        let allowed = self.allowed();
        let bad = |shown: String| Err(Error::invalid(self.name, shown, allowed.clone()));
        match (&self.kind, value) {
            (Kind::Real(r) | Kind::OptionalReal(r), Value::Real(x)) if !r.contains(*x) => {
                bad(x.to_string())
            }
            (Kind::Real(_) | Kind::OptionalReal(_), Value::Real(_)) => Ok(()),
            (Kind::OptionalReal(_), Value::Off) => Ok(()),
            (Kind::Count { min, max }, Value::Count(n)) if n < min || n > max => bad(n.to_string()),
            (Kind::Count { .. } | Kind::Seed, Value::Count(_)) => Ok(()),
            (Kind::Flag, Value::Flag(_)) | (Kind::Reals, Value::Reals(_)) => Ok(()),
            (Kind::Matrix, Value::Matrix(_)) => Ok(()),
            (Kind::Choice(names) | Kind::Surface(names), Value::Name(n))
                if names.contains(&n.as_str()) =>
            {
                Ok(())
            }
            (Kind::Choice(_) | Kind::Surface(_), Value::Name(n)) => bad(format!("{n:?}")),
            (Kind::Surface(_), Value::Table(t)) if t.shape().2 >= 2 => Ok(()),
            (_, Value::Table(t)) => bad(format!("a surface with {} output(s)", t.shape().2)),
            (_, v) => bad(format!("{v:?}")),
        }
    }

    /// The allowed values, in words.
    pub fn allowed(&self) -> String {
        match self.kind {
            Kind::Real(r) => r.describe(self.unit),
            Kind::OptionalReal(r) => format!("{} or None", r.describe(self.unit)),
            Kind::Count { min, max } => format!("an integer in [{min}, {max}]"),
            Kind::Seed => "an integer in [0, 2^64)".into(),
            Kind::Flag => "True or False".into(),
            Kind::Choice(names) => {
                let quoted: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
                format!("one of {}", quoted.join(", "))
            }
            Kind::Surface(names) => {
                let quoted: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
                format!(
                    "one of {}, or a lookup surface whose outputs 0 and 1 are dKp and dKi",
                    quoted.join(", ")
                )
            }
            Kind::Reals => "a sequence of finite reals".into(),
            Kind::Matrix => "a square matrix of finite reals".into(),
        }
    }
}

/// The preset configuration `preset` ("paper" or "digital-drive") of `controller`.
pub fn preset(preset: &str, controller: Controller) -> Result<ServoConfig> {
    match preset {
        "paper" => Ok(crate::paper::servo::config(controller)),
        "digital-drive" => Ok(crate::paper::servo::digital_drive(controller)),
        _ => Err(Error::invalid(
            "preset",
            format!("{preset:?}"),
            "\"paper\" or \"digital-drive\"",
        )),
    }
}

/// Every preset's configuration of each controller, named "preset/controller": where the
/// table's defaults come from.
pub fn defaults() -> Result<Vec<(String, ServoConfig)>> {
    let mut out = Vec::new();
    for p in PRESETS {
        for c in [Controller::Pi, Controller::FuzzyPi] {
            out.push((format!("{p}/{}", controller_name(c)), preset(p, c)?));
        }
    }
    Ok(out)
}

/// The configuration of `controller` from `preset` with `options` (name, value) set, in
/// the table's order; each value checked against its option. The result is validated.
pub fn build(
    controller: Controller,
    preset_name: &str,
    options: &[(String, Value)],
) -> Result<ServoConfig> {
    let mut c = preset(preset_name, controller)?;
    let mut given = Vec::with_capacity(options.len());
    for (name, value) in options {
        let (o, _) = find(name)?;
        if given
            .iter()
            .any(|(g, _): &(&CascadeOption, _)| g.name == o.name)
        {
            return Err(Error::invalid(
                o.name,
                "given twice (by name and by an older alias)",
                "one value per option",
            ));
        }
        o.check(value)?;
        given.push((o, value));
    }
    let tf_given = given
        .iter()
        .any(|(o, _)| matches!(o.name, "plant_num" | "plant_den"));
    let ss_given = given
        .iter()
        .any(|(o, _)| matches!(o.name, "plant_a" | "plant_b" | "plant_c"));
    if tf_given && ss_given {
        return Err(Error::invalid(
            "plant_a",
            "given with plant_num or plant_den",
            "a transfer function (plant_num, plant_den) or a state-space plant (plant_a, plant_b, plant_c), not both",
        ));
    }
    for o in OPTIONS {
        if let Some((_, v)) = given.iter().find(|(g, _)| g.name == o.name) {
            (o.set)(&mut c, (*v).clone())?;
        }
    }
    c.validate()?;
    Ok(c)
}

/// An error naming the first option of `c` out of its range (what
/// [`ServoConfig::validate`] checks first).
pub(crate) fn check_ranges(c: &ServoConfig) -> Result<()> {
    for o in OPTIONS {
        if matches!(
            o.kind,
            Kind::Real(_) | Kind::OptionalReal(_) | Kind::Count { .. }
        ) {
            o.check(&(o.get)(c))?;
        }
    }
    Ok(())
}

/// The controller named `name`: "pi" or "fuzzy-pi".
pub fn controller(name: &str) -> Result<Controller> {
    match name {
        "pi" => Ok(Controller::Pi),
        "fuzzy-pi" => Ok(Controller::FuzzyPi),
        _ => Err(Error::invalid(
            "controller",
            format!("{name:?}"),
            "\"pi\" or \"fuzzy-pi\"",
        )),
    }
}

/// The name of `controller`.
pub fn controller_name(controller: Controller) -> &'static str {
    match controller {
        Controller::Pi => "pi",
        Controller::FuzzyPi => "fuzzy-pi",
    }
}

impl SurfaceSpec {
    /// Its name among [`SURFACES`] ("custom" for one given by other means).
    pub fn name(&self) -> &str {
        match self {
            SurfaceSpec::Zero => "zero",
            SurfaceSpec::Paper { corrected, exact } => {
                SURFACES[usize::from(*corrected) + 2 * usize::from(*exact)]
            }
            SurfaceSpec::Surface { name, .. } | SurfaceSpec::Exact { name, .. } => name,
        }
    }
}
