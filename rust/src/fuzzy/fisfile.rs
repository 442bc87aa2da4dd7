//! MATLAB Fuzzy Logic Toolbox `.fis` files (the text format of `writefis`/`readfis`).
//!
//! Reading is line-based and bounded: at most [`MAX_FILE_BYTES`] of text, every count
//! checked against the caps of [`super::system`] before anything is allocated for it, so a
//! broken or hostile file gets a [`Error::Parse`] with its line number, never a panic,
//! a hang or a large allocation. It reads every MATLAB built-in, the names fuzzylite
//! writes for its own terms (`rampmf`, `rectmf`, `cosinemf`, `spikemf`, `concavemf`,
//! `discretemf`) and methods (`einstein_sum`, …), the zero padding of old files'
//! parameter vectors, and a UTF-8 byte-order mark. prp3's own settings (resolution,
//! out-of-range and no-rule-fired policies) are not part of the format; they ride in
//! optional keys `Prp3Resolution`, `Prp3OutOfRange` and `Prp3NoRuleFired` of `[System]`
//! that MATLAB ignores.

use super::methods::MethodNames;
use super::mf::{arity, Mf, MAX_SET_POINTS};
use super::system::{
    Aggregation, AndMethod, Defuzz, Fis, FisSpec, Implication, Kind, NoRuleFired, OrMethod,
    OutOfRange, Resolution, Rule, Term, Variable, MAX_RULES, MAX_TERMS, MAX_VARIABLES,
};
pub use super::text::MAX_FILE_BYTES;
use super::text::{num, perr};
use crate::Result;

fn unquote(v: &str) -> &str {
    let v = v.trim();
    v.strip_prefix('\'')
        .and_then(|s| s.strip_suffix('\''))
        .unwrap_or(v)
}

fn number(line: usize, what: &str, v: &str) -> Result<f64> {
    let x: f64 = v.trim().parse().map_err(|_| {
        perr(
            line,
            format!("expected a number for {what}, found {:?}", v.trim()),
        )
    })?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(perr(line, format!("{what} must be finite, found {v}")))
    }
}

fn count(line: usize, what: &str, v: &str, max: usize) -> Result<usize> {
    let n: usize = v.trim().parse().map_err(|_| {
        perr(
            line,
            format!("expected a count for {what}, found {:?}", v.trim()),
        )
    })?;
    if n > max {
        return Err(perr(line, format!("{what} = {n} exceeds the limit {max}")));
    }
    Ok(n)
}

fn vector(line: usize, what: &str, v: &str) -> Result<Vec<f64>> {
    let v = v.trim();
    let inner = v
        .strip_prefix('[')
        .and_then(|s| s.strip_suffix(']'))
        .ok_or_else(|| perr(line, format!("expected [numbers] for {what}, found {v:?}")))?;
    let parts: Vec<&str> = inner
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .take(MAX_NUMBERS + 1)
        .collect();
    if parts.len() > MAX_NUMBERS {
        return Err(perr(
            line,
            format!("more than {MAX_NUMBERS} numbers for {what} (the cap)"),
        ));
    }
    parts.iter().map(|p| number(line, what, p)).collect()
}

/// Most numbers in one `[…]` vector: a point list of [`MAX_SET_POINTS`] points.
const MAX_NUMBERS: usize = 2 * MAX_SET_POINTS;

#[derive(Default)]
struct VarDraft {
    name: Option<String>,
    range: Option<[f64; 2]>,
    num_mfs: Option<usize>,
    mfs: Vec<(usize, String, Mf)>,
    line: usize,
}

/// Parse the text of a `.fis` file.
pub fn parse(text: &str) -> Result<FisSpec> {
    let text = super::text::checked(text)?;
    enum Section {
        None,
        System,
        Input(usize),
        Output(usize),
        Rules,
    }
    let mut section = Section::None;
    let mut sys: Vec<(String, String, usize)> = Vec::new();
    let mut inputs: Vec<VarDraft> = Vec::new();
    let mut outputs: Vec<VarDraft> = Vec::new();
    let mut rules: Vec<(usize, String)> = Vec::new();
    let mut seen_system = false;
    for (i, raw) in text.lines().enumerate() {
        let ln = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('%') || line.starts_with('#') {
            continue;
        }
        if line.starts_with('[') && line.ends_with(']') && !line.contains('=') {
            let name = &line[1..line.len() - 1];
            let idx = |prefix: &str| -> Result<Option<usize>> {
                match name.strip_prefix(prefix) {
                    Some(n) => {
                        let k = count(ln, "section number", n, MAX_VARIABLES)?;
                        if k == 0 {
                            return Err(perr(ln, "section numbers start at 1"));
                        }
                        Ok(Some(k))
                    }
                    None => Ok(None),
                }
            };
            section = if name == "System" {
                seen_system = true;
                Section::System
            } else if name == "Rules" {
                Section::Rules
            } else if let Some(k) = idx("Input")? {
                while inputs.len() < k {
                    inputs.push(VarDraft::default());
                }
                inputs[k - 1].line = ln;
                Section::Input(k - 1)
            } else if let Some(k) = idx("Output")? {
                while outputs.len() < k {
                    outputs.push(VarDraft::default());
                }
                outputs[k - 1].line = ln;
                Section::Output(k - 1)
            } else {
                return Err(perr(
                    ln,
                    format!("unknown section [{name}]: expected [System], [InputN], [OutputN] or [Rules]"),
                ));
            };
            continue;
        }
        match section {
            Section::None => {
                return Err(perr(ln, "expected the [System] section first"));
            }
            Section::Rules => {
                if rules.len() >= MAX_RULES {
                    return Err(perr(ln, format!("more than {MAX_RULES} rules")));
                }
                rules.push((ln, line.to_string()));
            }
            Section::System | Section::Input(_) | Section::Output(_) => {
                let (k, v) = line
                    .split_once('=')
                    .ok_or_else(|| perr(ln, format!("expected Key=value, found {line:?}")))?;
                let (k, v) = (k.trim(), v.trim());
                match section {
                    Section::System => sys.push((k.to_string(), v.to_string(), ln)),
                    Section::Input(idx) | Section::Output(idx) => {
                        let d = match section {
                            Section::Input(_) => &mut inputs[idx],
                            _ => &mut outputs[idx],
                        };
                        var_key(d, k, v, ln)?;
                    }
                    _ => {}
                }
            }
        }
    }
    if !seen_system {
        return Err(perr(1, "missing [System] section"));
    }
    let get = |key: &str| {
        sys.iter()
            .find(|(k, _, _)| k == key)
            .map(|(_, v, l)| (unquote(v), *l))
    };
    let name = get("Name").map_or("fis".to_string(), |(v, _)| v.to_string());
    let kind = match get("Type") {
        Some((v, l)) => match v.to_ascii_lowercase().as_str() {
            "mamdani" => Kind::Mamdani,
            "sugeno" => Kind::Sugeno,
            other => {
                return Err(perr(
                    l,
                    format!("Type must be 'mamdani' or 'sugeno' (type-1 systems), found {other:?}"),
                ))
            }
        },
        None => Kind::Mamdani,
    };
    let mut spec = match kind {
        Kind::Mamdani => FisSpec::mamdani(name, vec![], vec![], vec![]),
        Kind::Sugeno => FisSpec::sugeno(name, vec![], vec![], vec![]),
    };
    for (key, val, l) in &sys {
        let v = unquote(val).to_ascii_lowercase();
        let bad =
            |allowed: String| perr(*l, format!("{key} must be one of {allowed}, found {v:?}"));
        match key.as_str() {
            "AndMethod" => {
                spec.and_method = AndMethod::from_name(&v).ok_or_else(|| bad(AndMethod::names()))?
            }
            "OrMethod" => {
                spec.or_method = OrMethod::from_name(&v).ok_or_else(|| bad(OrMethod::names()))?
            }
            "ImpMethod" => {
                spec.implication =
                    Implication::from_name(&v).ok_or_else(|| bad(Implication::names()))?
            }
            "AggMethod" => {
                spec.aggregation =
                    Aggregation::from_name(&v).ok_or_else(|| bad(Aggregation::names()))?
            }
            "DefuzzMethod" => {
                spec.defuzz = Defuzz::from_name(&v).ok_or_else(|| bad(Defuzz::names()))?
            }
            "Prp3Resolution" => spec.resolution = resolution(*l, &v)?,
            "Prp3OutOfRange" => {
                spec.out_of_range = match v.as_str() {
                    "saturate" => OutOfRange::Saturate,
                    "raw" => OutOfRange::Raw,
                    _ => return Err(bad("'saturate', 'raw'".into())),
                }
            }
            "Prp3NoRuleFired" => {
                spec.no_rule_fired = v
                    .split_whitespace()
                    .take(MAX_VARIABLES + 1)
                    .map(|w| no_rule_fired(*l, w))
                    .collect::<Result<_>>()?
            }
            _ => {}
        }
    }
    let expect_count = |key: &str, have: usize| -> Result<()> {
        if let Some((v, l)) = get(key) {
            let n = count(l, key, v, MAX_RULES)?;
            if n != have {
                return Err(perr(l, format!("{key}={n} but the file defines {have}")));
            }
        }
        Ok(())
    };
    expect_count("NumInputs", inputs.len())?;
    expect_count("NumOutputs", outputs.len())?;
    let n_inputs = inputs.len();
    let finish = |d: VarDraft, what: &str, k: usize| -> Result<Variable> {
        let name = d
            .name
            .ok_or_else(|| perr(d.line, format!("[{what}{k}] has no Name")))?;
        for (i, m) in d.mfs.iter().enumerate() {
            if d.mfs[..i].iter().any(|n| n.1 == m.1) {
                return Err(perr(
                    d.line,
                    format!("[{what}{k}] ({name}) has two sets named {:?}", m.1),
                ));
            }
        }
        let range = d
            .range
            .ok_or_else(|| perr(d.line, format!("[{what}{k}] has no Range")))?;
        let mut mfs = d.mfs;
        mfs.sort_by_key(|m| m.0);
        for (i, m) in mfs.iter().enumerate() {
            if m.0 != i + 1 {
                return Err(perr(d.line, format!("[{what}{k}] lacks MF{}", i + 1)));
            }
        }
        if let Some(n) = d.num_mfs {
            if n != mfs.len() {
                return Err(perr(
                    d.line,
                    format!("[{what}{k}] NumMFs={n} but defines {}", mfs.len()),
                ));
            }
        }
        let terms = mfs
            .into_iter()
            .map(|(_, name, mf)| Term {
                name,
                mf: unpad_linear(mf, n_inputs),
            })
            .collect();
        Ok(Variable { name, range, terms })
    };
    for (k, d) in inputs.into_iter().enumerate() {
        spec.inputs.push(finish(d, "Input", k + 1)?);
    }
    for (k, d) in outputs.into_iter().enumerate() {
        spec.outputs.push(finish(d, "Output", k + 1)?);
    }
    let vars: Vec<&Variable> = spec.inputs.iter().chain(&spec.outputs).collect();
    for (i, v) in vars.iter().enumerate() {
        if vars[..i].iter().any(|w| w.name == v.name) {
            let l = get("Name").map_or(1, |(_, l)| l);
            return Err(perr(l, format!("two variables are named {:?}", v.name)));
        }
    }
    expect_count("NumRules", rules.len())?;
    let (ni, no) = (spec.inputs.len(), spec.outputs.len());
    for (ln, text) in rules {
        spec.rules.push(parse_rule(ln, &text, ni, no)?);
    }
    Ok(spec)
}

fn var_key(d: &mut VarDraft, k: &str, v: &str, ln: usize) -> Result<()> {
    match k {
        "Name" => d.name = Some(unquote(v).to_string()),
        "Range" => {
            let r = vector(ln, "Range", v)?;
            if r.len() != 2 {
                return Err(perr(
                    ln,
                    format!("Range needs 2 numbers, found {}", r.len()),
                ));
            }
            d.range = Some([r[0], r[1]]);
        }
        "NumMFs" => d.num_mfs = Some(count(ln, "NumMFs", v, MAX_TERMS)?),
        _ if k.starts_with("MF") => {
            let idx = count(ln, "MF number", &k[2..], MAX_TERMS)?;
            if idx == 0 {
                return Err(perr(ln, "MF numbers start at 1"));
            }
            if d.mfs.iter().any(|m| m.0 == idx) {
                return Err(perr(ln, format!("MF{idx} defined twice")));
            }
            // 'name':'type',[params]
            let (name, rest) = v
                .split_once(':')
                .ok_or_else(|| perr(ln, "expected MFk='name':'type',[params]"))?;
            let (ty, params) = rest
                .split_once(',')
                .ok_or_else(|| perr(ln, "expected 'type',[params] after the set's name"))?;
            let p = vector(ln, "MF parameters", params)?;
            let name = unquote(name).to_string();
            let ty = mf_type(unquote(ty));
            let p = unpad(&ty, p);
            let mf = Mf::from_params(&ty, &p, &format!("set {name}"))
                .map_err(|e| perr(ln, e.to_string()))?;
            d.mfs.push((idx, name, mf));
        }
        _ => {}
    }
    Ok(())
}

/// A type name of MATLAB's, or of fuzzylite's `.fis` export, as `Mf::from_params` names it.
fn mf_type(ty: &str) -> String {
    let t = ty.to_ascii_lowercase();
    match t.as_str() {
        "rampmf" => "ramp",
        "rectmf" => "rectangle",
        "cosinemf" => "cosine",
        "spikemf" => "spike",
        "concavemf" => "concave",
        "discretemf" => "discrete",
        other => other,
    }
    .to_string()
}

/// Old MATLAB files pad every parameter vector with zeros to the longest one's length.
fn unpad(ty: &str, mut p: Vec<f64>) -> Vec<f64> {
    if let Some(n) = arity(ty) {
        if p.len() > n && p[n..].iter().all(|&x| x == 0.0) {
            p.truncate(n);
        }
    }
    p
}

/// A linear consequent padded past its n_inputs + 1 coefficients.
fn unpad_linear(mf: Mf, n_inputs: usize) -> Mf {
    match mf {
        Mf::Linear { mut coefs } if coefs.len() > n_inputs + 1 => {
            if coefs[n_inputs + 1..].iter().all(|&x| x == 0.0) {
                coefs.truncate(n_inputs + 1);
            }
            Mf::Linear { coefs }
        }
        mf => mf,
    }
}

/// `Prp3Resolution`: `exact`, a point count (MATLAB's points) or `midpoint N`.
fn resolution(l: usize, v: &str) -> Result<Resolution> {
    let max = super::system::MAX_POINTS;
    if v == "exact" {
        return Ok(Resolution::Exact);
    }
    if let Some(n) = v.strip_prefix("midpoint") {
        return Ok(Resolution::Midpoints(count(l, "Prp3Resolution", n, max)?));
    }
    Ok(Resolution::Points(count(l, "Prp3Resolution", v, max)?))
}

fn no_rule_fired(l: usize, w: &str) -> Result<NoRuleFired> {
    match w {
        "middle" => Ok(NoRuleFired::Middle),
        "nan" => Ok(NoRuleFired::Nan),
        v => Ok(NoRuleFired::Value(number(l, "Prp3NoRuleFired", v)?)),
    }
}

fn no_rule_name(d: &NoRuleFired) -> String {
    match d {
        NoRuleFired::Middle => "middle".into(),
        NoRuleFired::Nan => "nan".into(),
        NoRuleFired::Value(v) => num(*v),
    }
}

/// The resolution as `Prp3Resolution` writes it.
pub fn resolution_name(r: Resolution) -> String {
    match r {
        Resolution::Exact => "exact".into(),
        Resolution::Points(n) => n.to_string(),
        Resolution::Midpoints(n) => format!("midpoint {n}"),
    }
}

fn parse_rule(ln: usize, text: &str, ni: usize, no: usize) -> Result<Rule> {
    // "a1 a2 ..., c1 c2 ... (w) : k", or the oldest form "a1 a2 ... c1 c2 ... w k".
    if !text.contains(',') {
        return parse_plain_rule(ln, text, ni, no);
    }
    let (lhs, rest) = text.split_once(',').ok_or_else(|| {
        perr(
            ln,
            "expected 'antecedents, consequents (weight) : connective'",
        )
    })?;
    let (cons, tail) = rest
        .split_once('(')
        .ok_or_else(|| perr(ln, "expected '(weight)' after the consequents"))?;
    let (w, conn) = tail
        .split_once(')')
        .ok_or_else(|| perr(ln, "expected ')' after the weight"))?;
    let conn = conn
        .trim()
        .strip_prefix(':')
        .ok_or_else(|| perr(ln, "expected ': 1' (AND) or ': 2' (OR) after the weight"))?;
    let ints = |s: &str, n: usize, what: &str| -> Result<Vec<i32>> {
        let parts: Vec<&str> = s.split_whitespace().take(n + 1).collect();
        if parts.len() != n {
            return Err(perr(ln, format!("expected {n} {what} indices")));
        }
        parts.iter().map(|p| index(ln, p, what)).collect()
    };
    let antecedent = ints(lhs, ni, "antecedent")?;
    let consequent = ints(cons, no, "consequent")?;
    let weight = number(ln, "rule weight", w)?;
    let and = connective(ln, conn)?;
    Ok(Rule {
        antecedent,
        consequent,
        weight,
        and,
    })
}

fn index(ln: usize, p: &str, what: &str) -> Result<i32> {
    let v: f64 = p
        .parse()
        .map_err(|_| perr(ln, format!("expected an integer {what} index, found {p:?}")))?;
    if v.fract() != 0.0 || v.abs() > MAX_TERMS as f64 {
        return Err(perr(
            ln,
            format!("{what} index {p} out of range (integers, |k| <= {MAX_TERMS})"),
        ));
    }
    Ok(v as i32)
}

/// The oldest rule form: ni + no indices, the weight, the connective, space separated.
fn parse_plain_rule(ln: usize, text: &str, ni: usize, no: usize) -> Result<Rule> {
    let parts: Vec<&str> = text
        .split(|c: char| c.is_whitespace() || c == '(' || c == ')' || c == ':')
        .filter(|s| !s.is_empty())
        .take(ni + no + 3)
        .collect();
    if parts.len() != ni + no + 2 {
        return Err(perr(
            ln,
            format!(
                "expected 'antecedents, consequents (weight) : connective' or {} numbers",
                ni + no + 2
            ),
        ));
    }
    let antecedent = parts[..ni]
        .iter()
        .map(|p| index(ln, p, "antecedent"))
        .collect::<Result<_>>()?;
    let consequent = parts[ni..ni + no]
        .iter()
        .map(|p| index(ln, p, "consequent"))
        .collect::<Result<_>>()?;
    let weight = number(ln, "rule weight", parts[ni + no])?;
    let and = connective(ln, parts[ni + no + 1])?;
    Ok(Rule {
        antecedent,
        consequent,
        weight,
        and,
    })
}

fn connective(ln: usize, c: &str) -> Result<bool> {
    match c.trim() {
        "1" => Ok(true),
        "2" => Ok(false),
        other => Err(perr(
            ln,
            format!("connective must be 1 (AND) or 2 (OR), found {other:?}"),
        )),
    }
}

/// Read a `.fis` text into a validated system (validation errors keep their item names;
/// options: [`super::text::read`]).
pub fn read(text: &str) -> Result<Fis> {
    super::text::read(text, super::text::Format::Fis, &Default::default())
}

/// Write `fis` as `.fis` text (MATLAB's layout; numbers round-trip exactly).
pub fn write(fis: &Fis) -> String {
    let s = fis.spec();
    let mut o = String::new();
    let q = |v: &str| format!("'{}'", v.replace('\'', ""));
    o += "[System]\n";
    o += &format!("Name={}\n", q(&s.name));
    o += &format!(
        "Type={}\n",
        q(match s.kind {
            Kind::Mamdani => "mamdani",
            Kind::Sugeno => "sugeno",
        })
    );
    o += "Version=2.0\n";
    o += &format!(
        "NumInputs={}\nNumOutputs={}\nNumRules={}\n",
        s.inputs.len(),
        s.outputs.len(),
        s.rules.len()
    );
    o += &format!("AndMethod={}\n", q(s.and_method.name()));
    o += &format!("OrMethod={}\n", q(s.or_method.name()));
    o += &format!("ImpMethod={}\n", q(s.implication.name()));
    o += &format!("AggMethod={}\n", q(s.aggregation.name()));
    o += &format!("DefuzzMethod={}\n", q(s.defuzz.name()));
    o += &format!("Prp3Resolution={}\n", q(&resolution_name(s.resolution)));
    o += &format!(
        "Prp3OutOfRange={}\n",
        q(match s.out_of_range {
            OutOfRange::Saturate => "saturate",
            OutOfRange::Raw => "raw",
        })
    );
    if s.no_rule_fired.iter().any(|d| *d != NoRuleFired::Middle) {
        let d: Vec<String> = s.no_rule_fired.iter().map(no_rule_name).collect();
        o += &format!("Prp3NoRuleFired={}\n", q(&d.join(" ")));
    }
    for (what, vars) in [("Input", &s.inputs), ("Output", &s.outputs)] {
        for (k, v) in vars.iter().enumerate() {
            o += &format!("\n[{what}{}]\nName={}\n", k + 1, q(&v.name));
            o += &format!(
                "Range=[{} {}]\nNumMFs={}\n",
                num(v.range[0]),
                num(v.range[1]),
                v.terms.len()
            );
            for (i, t) in v.terms.iter().enumerate() {
                let p: Vec<String> = t.mf.params().iter().map(|&x| num(x)).collect();
                o += &format!(
                    "MF{}={}:{},[{}]\n",
                    i + 1,
                    q(&t.name),
                    q(fis_type_name(&t.mf)),
                    p.join(" ")
                );
            }
        }
    }
    o += "\n[Rules]\n";
    for r in &s.rules {
        let a: Vec<String> = r.antecedent.iter().map(|k| k.to_string()).collect();
        let c: Vec<String> = r.consequent.iter().map(|k| k.to_string()).collect();
        o += &format!(
            "{}, {} ({}) : {}\n",
            a.join(" "),
            c.join(" "),
            num(r.weight),
            if r.and { 1 } else { 2 }
        );
    }
    o
}

/// MATLAB's name of a defuzzification method.
pub fn defuzz_name(d: Defuzz) -> &'static str {
    d.name()
}

/// The type name a `.fis` file holds: MATLAB's, or fuzzylite's for its own terms.
fn fis_type_name(mf: &Mf) -> &'static str {
    match mf {
        Mf::Ramp { .. } => "rampmf",
        Mf::Rectangle { .. } => "rectmf",
        Mf::Cosine { .. } => "cosinemf",
        Mf::Spike { .. } => "spikemf",
        Mf::Concave { .. } => "concavemf",
        Mf::Discrete { .. } => "discretemf",
        mf => mf.type_name(),
    }
}
