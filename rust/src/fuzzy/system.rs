//! The description of a fuzzy inference system ([`FisSpec`], plain data as a file holds
//! it) and its validated, ready-to-evaluate form ([`Fis`]).

use super::kernel::Kernel;
use super::layer::LayerCake;
use super::mf::Mf;
use crate::{Error, Result};

/// Mamdani (fuzzy consequents, defuzzified) or Takagi–Sugeno (crisp consequents).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Mamdani,
    Sugeno,
}

/// The AND of a rule's antecedents (a t-norm).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AndMethod {
    Min,
    Prod,
    /// Łukasiewicz: max(0, a + b − 1).
    BoundedDifference,
    /// ab / (2 − (a + b − ab)).
    EinsteinProduct,
    /// ab / (a + b − ab).
    HamacherProduct,
}

/// The OR of a rule's antecedents (an s-norm).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OrMethod {
    Max,
    /// Probabilistic sum a + b − ab.
    ProbOr,
    /// min(1, a + b).
    BoundedSum,
    /// (a + b) / (1 + ab).
    EinsteinSum,
    /// (a + b − 2ab) / (1 − ab).
    HamacherSum,
}

/// How a rule's firing strength shapes its consequent set (a t-norm of strength and
/// membership).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Implication {
    /// Clip the set at the firing strength.
    Min,
    /// Scale the set by the firing strength.
    Prod,
    BoundedDifference,
    EinsteinProduct,
    HamacherProduct,
}

/// How the implied sets of all rules combine into one output set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Aggregation {
    Max,
    /// The plain (unbounded) sum, MATLAB's `sum`.
    Sum,
    ProbOr,
    /// min(1, a + b) (FCL's `BSUM`).
    BoundedSum,
    EinsteinSum,
    HamacherSum,
}

/// Defuzzification (Mamdani) or output combination (Sugeno).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Defuzz {
    /// Centre of gravity of the aggregated set.
    Centroid,
    /// The point that splits the aggregated set's area in half.
    Bisector,
    /// Mean of the points of maximal membership (centre of the maximising set).
    Mom,
    /// Smallest (most negative) point of maximal membership.
    Som,
    /// Largest point of maximal membership.
    Lom,
    /// Sugeno: firing-strength weighted average of the consequents.
    WtAver,
    /// Sugeno: firing-strength weighted sum of the consequents.
    WtSum,
}

/// How the output universe is integrated (Mamdani only).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resolution {
    /// No sampling error: closed forms where the sets have them, Gauss–Kronrod per smooth
    /// piece of the aggregated set elsewhere (`fuzzy::exact`).
    Exact,
    /// MATLAB's convention: `n` evenly spaced points, ends included, and the defuzzifier
    /// applied to the samples (MATLAB's default is 101).
    Points(usize),
    /// fuzzylite's convention: the midpoints of `n` equal bins of the universe.
    Midpoints(usize),
}

/// The output when no rule fires for it (every firing strength 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NoRuleFired {
    /// The middle of the output's range (MATLAB's choice).
    Middle,
    /// A fixed value (FCL's and FLL's `DEFAULT`).
    Value(f64),
    /// NaN (fuzzylite's `DEFAULT := nan`).
    Nan,
}

/// What happens to an input outside its universe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutOfRange {
    /// Clip it to the universe (what a fuzzy controller's quantiser does; the default).
    Saturate,
    /// Evaluate the membership functions at the raw value (MATLAB after its warning).
    Raw,
}

/// A named set of a variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    pub name: String,
    pub mf: Mf,
}

/// An input or output variable with its universe `[range[0], range[1]]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub range: [f64; 2],
    pub terms: Vec<Term>,
}

/// One rule, in MATLAB's numbering: `antecedent[i]` is the 1-based term of input `i`
/// (0: input not used, −k: NOT term k); `consequent[j]` the 1-based term of output `j`
/// (0: output not set by this rule).
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    pub antecedent: Vec<i32>,
    pub consequent: Vec<i32>,
    /// Weight in [0, 1], multiplies the firing strength.
    pub weight: f64,
    /// True: the antecedents are joined by AND; false: by OR.
    pub and: bool,
}

/// A fuzzy inference system as plain data. Build a [`Fis`] from it with [`Fis::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct FisSpec {
    pub name: String,
    pub kind: Kind,
    pub and_method: AndMethod,
    pub or_method: OrMethod,
    pub implication: Implication,
    pub aggregation: Aggregation,
    pub defuzz: Defuzz,
    pub resolution: Resolution,
    pub out_of_range: OutOfRange,
    /// Per output, what it is when no rule fires (empty: [`NoRuleFired::Middle`] for all).
    pub no_rule_fired: Vec<NoRuleFired>,
    pub inputs: Vec<Variable>,
    pub outputs: Vec<Variable>,
    pub rules: Vec<Rule>,
}

impl FisSpec {
    /// A Mamdani system with MATLAB's defaults (min, max, min, max, centroid), exact
    /// integration and saturated inputs.
    pub fn mamdani(
        name: impl Into<String>,
        inputs: Vec<Variable>,
        outputs: Vec<Variable>,
        rules: Vec<Rule>,
    ) -> FisSpec {
        FisSpec {
            name: name.into(),
            kind: Kind::Mamdani,
            and_method: AndMethod::Min,
            or_method: OrMethod::Max,
            implication: Implication::Min,
            aggregation: Aggregation::Max,
            defuzz: Defuzz::Centroid,
            resolution: Resolution::Exact,
            out_of_range: OutOfRange::Saturate,
            no_rule_fired: Vec::new(),
            inputs,
            outputs,
            rules,
        }
    }

    /// A Takagi–Sugeno system (prod AND, weighted average) with saturated inputs.
    pub fn sugeno(
        name: impl Into<String>,
        inputs: Vec<Variable>,
        outputs: Vec<Variable>,
        rules: Vec<Rule>,
    ) -> FisSpec {
        FisSpec {
            kind: Kind::Sugeno,
            and_method: AndMethod::Prod,
            or_method: OrMethod::ProbOr,
            implication: Implication::Prod,
            aggregation: Aggregation::Sum,
            defuzz: Defuzz::WtAver,
            ..FisSpec::mamdani(name, inputs, outputs, rules)
        }
    }
}

/// Caps that keep a file or a request from exhausting memory.
pub const MAX_VARIABLES: usize = 64;
/// Largest number of sets of one variable.
pub const MAX_TERMS: usize = 256;
/// Largest rule base.
pub const MAX_RULES: usize = 100_000;
/// Largest sampled output resolution.
pub const MAX_POINTS: usize = 1_000_000;

/// A validated fuzzy inference system, ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct Fis {
    pub(crate) spec: FisSpec,
    /// Offset of each input's memberships in the workspace's membership buffer.
    pub(crate) input_offset: Vec<usize>,
    /// Total number of input sets.
    pub(crate) n_input_terms: usize,
    /// Per output: the closed-form centroid, when its sets are gaussians of one σ.
    pub(crate) closed_form: Vec<Option<LayerCake>>,
    /// Every rule's antecedents flattened: (membership index << 1) | negated.
    pub(crate) literals: Vec<u32>,
    /// Rule r's literals are `literals[literal_start[r]..literal_start[r + 1]]`.
    pub(crate) literal_start: Vec<u32>,
    /// Per output, the (rule, 0-based set) pairs that set it.
    pub(crate) consequents: Vec<Vec<(u32, u32)>>,
    /// The specialised exact evaluation, when the system is of its class (boxed: a `Fis`
    /// is embedded by value elsewhere).
    pub(crate) kernel: Option<Box<Kernel>>,
    /// What the general path reads besides (boxed: a `Fis` is embedded by value).
    pub(crate) prep: Box<Prepared>,
}

/// Per-output data of the general evaluation, computed once.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Prepared {
    /// Per output, per set: its kinks inside the universe, sorted (see `exact`).
    pub(crate) kinks: Vec<Vec<Vec<f64>>>,
    /// Sampled resolutions: per output, its sample points and every set's membership at
    /// them, when they fit [`MAX_TABLE`] in all; the sets do not move, only their levels do.
    pub(crate) tables: Vec<Option<SampleTable>>,
}

/// One output's sampled universe (see [`Prepared::tables`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SampleTable {
    /// The sample points, in order.
    pub(crate) points: Vec<f64>,
    /// Every set's membership at every point, set-major.
    pub(crate) members: Vec<f64>,
}

/// Most entries of the sampled-membership tables of one system (32 MiB).
pub const MAX_TABLE: usize = 1 << 22;

fn check_range(item: &str, r: [f64; 2]) -> Result<()> {
    if r[0].is_finite() && r[1].is_finite() && r[0] < r[1] {
        Ok(())
    } else {
        Err(Error::invalid(
            format!("{item} range"),
            format!("[{}, {}]", r[0], r[1]),
            "finite with min < max (a non-empty universe)",
        ))
    }
}

/// The sampled-membership tables (see [`Fis::tables`]).
fn sample_tables(spec: &FisSpec) -> Vec<Option<SampleTable>> {
    let (n, midpoint) = match spec.resolution {
        Resolution::Points(n) => (n, false),
        Resolution::Midpoints(n) => (n, true),
        Resolution::Exact => return vec![None; spec.outputs.len()],
    };
    let total: usize = spec
        .outputs
        .iter()
        .map(|v| v.terms.len().saturating_mul(n))
        .sum();
    spec.outputs
        .iter()
        .map(|v| {
            (spec.kind == Kind::Mamdani && total <= MAX_TABLE).then(|| {
                let [lo, hi] = v.range;
                let points: Vec<f64> = (0..n)
                    .map(|i| super::infer::sample_point(lo, hi, n, midpoint, i))
                    .collect();
                let members = v
                    .terms
                    .iter()
                    .flat_map(|t| points.iter().map(|&y| t.mf.eval(y)))
                    .collect();
                SampleTable { points, members }
            })
        })
        .collect()
}

fn check_sugeno_range(item: &str, r: [f64; 2]) -> Result<()> {
    if r[0].is_finite() && r[1].is_finite() && r[0] <= r[1] {
        Ok(())
    } else {
        Err(Error::invalid(
            format!("{item} range"),
            format!("[{}, {}]", r[0], r[1]),
            "finite with min <= max",
        ))
    }
}

/// Variable names unique over inputs and outputs, set names unique in each variable: a
/// rule (or a file's reader) binds by name.
fn check_names(spec: &FisSpec) -> Result<()> {
    let vars: Vec<&Variable> = spec.inputs.iter().chain(&spec.outputs).collect();
    for (i, v) in vars.iter().enumerate() {
        if vars[..i].iter().any(|w| w.name == v.name) {
            return Err(Error::invalid(
                "variable name",
                format!("{:?}", v.name),
                "a name no other input or output has",
            ));
        }
        for (k, t) in v.terms.iter().enumerate() {
            if v.terms[..k].iter().any(|u| u.name == t.name) {
                return Err(Error::invalid(
                    format!("set name of {}", v.name),
                    format!("{:?}", t.name),
                    "a name no other set of the variable has",
                ));
            }
        }
    }
    Ok(())
}

fn check_count(item: &str, n: usize, max: usize) -> Result<()> {
    if n <= max {
        Ok(())
    } else {
        Err(Error::invalid(item, n, format!("at most {max}")))
    }
}

/// The system-wide checks of `spec` (sizes, resolution, names, the no-rule-fired policy,
/// the defuzzification for its kind); a missing no-rule-fired policy becomes the middle.
fn check_system(spec: &mut FisSpec) -> Result<()> {
    if spec.inputs.is_empty() {
        return Err(Error::invalid("inputs", 0, "at least one input variable"));
    }
    if spec.outputs.is_empty() {
        return Err(Error::invalid("outputs", 0, "at least one output variable"));
    }
    check_count("number of inputs", spec.inputs.len(), MAX_VARIABLES)?;
    check_count("number of outputs", spec.outputs.len(), MAX_VARIABLES)?;
    check_count("number of rules", spec.rules.len(), MAX_RULES)?;
    let n_points = match spec.resolution {
        Resolution::Exact => None,
        Resolution::Points(n) => Some((n, 2)),
        Resolution::Midpoints(n) => Some((n, 1)),
    };
    if let Some((n, least)) = n_points {
        if !(least..=MAX_POINTS).contains(&n) {
            return Err(Error::invalid(
                "resolution",
                n,
                format!("{least} to {MAX_POINTS} output points"),
            ));
        }
    }
    check_names(spec)?;
    match spec.no_rule_fired.len() {
        0 => spec.no_rule_fired = vec![NoRuleFired::Middle; spec.outputs.len()],
        n if n == spec.outputs.len() => {}
        n => {
            return Err(Error::invalid(
                "no_rule_fired",
                format!("{n} entries"),
                format!("one per output ({})", spec.outputs.len()),
            ))
        }
    }
    for (j, d) in spec.no_rule_fired.iter().enumerate() {
        if let NoRuleFired::Value(v) = d {
            if !v.is_finite() {
                return Err(Error::invalid(
                    format!(
                        "output {} ({}) no-rule-fired value",
                        j + 1,
                        spec.outputs[j].name
                    ),
                    v,
                    "a finite number (or NaN as its own policy)",
                ));
            }
        }
    }
    check_defuzz(spec)
}

/// The defuzzification against the system's kind.
fn check_defuzz(spec: &FisSpec) -> Result<()> {
    match (spec.kind == Kind::Sugeno, spec.defuzz) {
        (true, Defuzz::WtAver | Defuzz::WtSum) => Ok(()),
        (true, d) => Err(Error::invalid(
            "defuzzification",
            format!("{d:?}"),
            "wtaver or wtsum for a Sugeno system",
        )),
        (false, Defuzz::WtAver | Defuzz::WtSum) => Err(Error::invalid(
            "defuzzification",
            format!("{:?}", spec.defuzz),
            "centroid, bisector, mom, som or lom for a Mamdani system",
        )),
        _ => Ok(()),
    }
}

/// Check the input variables and their sets; each input's offset in the membership
/// buffer, and the number of input sets.
fn check_inputs(spec: &FisSpec) -> Result<(Vec<usize>, usize)> {
    let mut input_offset = Vec::with_capacity(spec.inputs.len());
    let mut n_input_terms = 0;
    for (i, v) in spec.inputs.iter().enumerate() {
        let item = format!("input {} ({})", i + 1, v.name);
        check_range(&item, v.range)?;
        check_count(&format!("{item} number of sets"), v.terms.len(), MAX_TERMS)?;
        for t in &v.terms {
            let what = format!("{item} set {}", t.name);
            if t.mf.is_sugeno() {
                return Err(Error::invalid(
                    format!("{what} type"),
                    t.mf.type_name(),
                    "a membership function (constant/linear are Sugeno outputs)",
                ));
            }
            t.mf.validate(&what)?;
        }
        input_offset.push(n_input_terms);
        n_input_terms += v.terms.len();
    }
    Ok((input_offset, n_input_terms))
}

/// Check one output set `t` (named `what`) against the system's kind.
fn check_output_set(spec: &FisSpec, what: &str, t: &Term) -> Result<()> {
    match (&t.mf, spec.kind == Kind::Sugeno) {
        (Mf::Linear { coefs }, true) if coefs.len() != spec.inputs.len() + 1 => {
            return Err(Error::invalid(
                format!("{what} parameters"),
                format!("{} coefficients", coefs.len()),
                format!("{} (one per input and a constant)", spec.inputs.len() + 1),
            ))
        }
        (mf, true) if !mf.is_sugeno() => {
            return Err(Error::invalid(
                format!("{what} type"),
                mf.type_name(),
                "constant or linear in a Sugeno system",
            ))
        }
        (mf, false) if mf.is_sugeno() => {
            return Err(Error::invalid(
                format!("{what} type"),
                mf.type_name(),
                "a membership function in a Mamdani system",
            ))
        }
        _ => {}
    }
    t.mf.validate(what)
}

/// Per output: its closed-form centroid (when there is one) and its sets' kinks.
type OutputPrep = (Vec<Option<LayerCake>>, Vec<Vec<Vec<f64>>>);

/// Check the output variables and their sets; what the evaluation precomputes of them.
fn check_outputs(spec: &FisSpec) -> Result<OutputPrep> {
    let mut closed_form = Vec::with_capacity(spec.outputs.len());
    let mut kinks = Vec::with_capacity(spec.outputs.len());
    for (j, v) in spec.outputs.iter().enumerate() {
        let item = format!("output {} ({})", j + 1, v.name);
        if spec.kind == Kind::Sugeno {
            // A Sugeno output's range only places the no-rule-fired middle: MATLAB
            // writes [0 0] (juggler.fis).
            check_sugeno_range(&item, v.range)?;
        } else {
            check_range(&item, v.range)?;
        }
        check_count(&format!("{item} number of sets"), v.terms.len(), MAX_TERMS)?;
        for t in &v.terms {
            check_output_set(spec, &format!("{item} set {}", t.name), t)?;
        }
        closed_form.push(LayerCake::for_output(v));
        kinks.push(
            v.terms
                .iter()
                .map(|t| super::exact::kinks_in(&t.mf, v.range))
                .collect(),
        );
    }
    Ok((closed_form, kinks))
}

/// Check every rule's shape, set indices and weight.
fn check_rules(spec: &FisSpec) -> Result<()> {
    for (r, rule) in spec.rules.iter().enumerate() {
        let item = format!("rule {}", r + 1);
        if rule.antecedent.len() != spec.inputs.len() {
            return Err(Error::invalid(
                format!("{item} antecedent"),
                format!("{} entries", rule.antecedent.len()),
                format!("one per input ({})", spec.inputs.len()),
            ));
        }
        if rule.consequent.len() != spec.outputs.len() {
            return Err(Error::invalid(
                format!("{item} consequent"),
                format!("{} entries", rule.consequent.len()),
                format!("one per output ({})", spec.outputs.len()),
            ));
        }
        for (i, &k) in rule.antecedent.iter().enumerate() {
            let n = spec.inputs[i].terms.len() as i64;
            if (k as i64).abs() > n {
                return Err(Error::invalid(
                    format!("{item} set of input {} ({})", i + 1, spec.inputs[i].name),
                    k,
                    format!("0 (unused) or ±1..={n}"),
                ));
            }
        }
        for (j, &k) in rule.consequent.iter().enumerate() {
            let n = spec.outputs[j].terms.len() as i64;
            if k < 0 || k as i64 > n {
                return Err(Error::invalid(
                    format!("{item} set of output {} ({})", j + 1, spec.outputs[j].name),
                    k,
                    format!("0 (unset) or 1..={n} (negated consequents are not supported)"),
                ));
            }
        }
        if !(rule.weight.is_finite() && (0.0..=1.0).contains(&rule.weight)) {
            return Err(Error::invalid(
                format!("{item} weight"),
                rule.weight,
                "a number in [0, 1]",
            ));
        }
    }
    Ok(())
}

/// The rules flattened: every antecedent literal, where each rule's start, and per output
/// the (rule, 0-based set) pairs that set it.
type CompiledRules = (Vec<u32>, Vec<u32>, Vec<Vec<(u32, u32)>>);

fn compile_rules(spec: &FisSpec, input_offset: &[usize]) -> CompiledRules {
    let total: usize = spec.rules.iter().map(|r| r.antecedent.len()).sum();
    let mut literals = Vec::with_capacity(total);
    let mut literal_start = vec![0u32];
    let mut consequents = vec![Vec::new(); spec.outputs.len()];
    for (r, rule) in spec.rules.iter().enumerate() {
        for (i, &k) in rule.antecedent.iter().enumerate() {
            if k != 0 {
                let m = (input_offset[i] + k.unsigned_abs() as usize - 1) as u32;
                literals.push((m << 1) | u32::from(k < 0));
            }
        }
        literal_start.push(literals.len() as u32);
        for (j, &k) in rule.consequent.iter().enumerate() {
            if k > 0 {
                consequents[j].push((r as u32, k as u32 - 1));
            }
        }
    }
    (literals, literal_start, consequents)
}

impl Fis {
    /// Validate `spec` and build the system. Errors name the offending item (variable,
    /// set, rule number — 1-based, as a file numbers them).
    pub fn new(mut spec: FisSpec) -> Result<Fis> {
        check_system(&mut spec)?;
        let (input_offset, n_input_terms) = check_inputs(&spec)?;
        let (closed_form, kinks) = check_outputs(&spec)?;
        check_rules(&spec)?;
        let (literals, literal_start, consequents) = compile_rules(&spec, &input_offset);
        let kernel = Kernel::for_system(&spec, &closed_form).map(Box::new);
        let tables = sample_tables(&spec);
        Ok(Fis {
            spec,
            input_offset,
            n_input_terms,
            closed_form,
            literals,
            literal_start,
            consequents,
            kernel,
            prep: Box::new(Prepared { kinks, tables }),
        })
    }

    /// The plain description.
    pub fn spec(&self) -> &FisSpec {
        &self.spec
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.spec.inputs.len()
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.spec.outputs.len()
    }

    /// A copy with another output resolution.
    pub fn with_resolution(&self, resolution: Resolution) -> Result<Fis> {
        let mut spec = self.spec.clone();
        spec.resolution = resolution;
        Fis::new(spec)
    }

    /// A copy with another out-of-range policy.
    pub fn with_out_of_range(&self, policy: OutOfRange) -> Result<Fis> {
        let mut spec = self.spec.clone();
        spec.out_of_range = policy;
        Fis::new(spec)
    }

    /// Find a set of a variable by name (case-sensitive), 1-based as rules number them.
    pub fn term_index(var: &Variable, name: &str) -> Option<i32> {
        var.terms
            .iter()
            .position(|t| t.name == name)
            .map(|i| i as i32 + 1)
    }
}

/// Build a rule base from a table for a two-input system: `table[row][col]` names the
/// output set for input 2 (rows) = `row_sets[row]` and input 1 (columns) = `col_sets[col]`,
/// the layout of the paper's tables 1 and 2 (rows EC, columns E). Errors name the cell.
pub fn table_rules(
    input_sets: [&Variable; 2],
    output: &Variable,
    output_index: usize,
    n_outputs: usize,
    table: &[Vec<String>],
) -> Result<Vec<Rule>> {
    let rows = input_sets[1].terms.len();
    let cols = input_sets[0].terms.len();
    if table.len() != rows {
        return Err(Error::invalid(
            format!("rule table of {}", output.name),
            format!("{} rows", table.len()),
            format!("{rows} rows (one per set of {})", input_sets[1].name),
        ));
    }
    let mut rules = Vec::with_capacity(rows * cols);
    for (r, row) in table.iter().enumerate() {
        if row.len() != cols {
            return Err(Error::invalid(
                format!("rule table of {} row {}", output.name, r + 1),
                format!("{} columns", row.len()),
                format!("{cols} columns (one per set of {})", input_sets[0].name),
            ));
        }
        for (c, cell) in row.iter().enumerate() {
            let k = Fis::term_index(output, cell).ok_or_else(|| {
                Error::invalid(
                    format!(
                        "rule table of {} cell ({} = {}, {} = {})",
                        output.name,
                        input_sets[1].name,
                        input_sets[1].terms[r].name,
                        input_sets[0].name,
                        input_sets[0].terms[c].name
                    ),
                    format!("{cell:?}"),
                    format!(
                        "a set of {}: {}",
                        output.name,
                        output
                            .terms
                            .iter()
                            .map(|t| t.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?;
            let mut consequent = vec![0; n_outputs];
            if let Some(slot) = consequent.get_mut(output_index) {
                *slot = k;
            }
            rules.push(Rule {
                antecedent: vec![c as i32 + 1, r as i32 + 1],
                consequent,
                weight: 1.0,
                and: true,
            });
        }
    }
    Ok(rules)
}
