//! MATLAB Fuzzy Logic Toolbox `.fis` files (the text format of `writefis`/`readfis`).
//!
//! Reading is line-based and bounded: at most [`MAX_FILE_BYTES`] of text, every count
//! checked against the caps of [`super::system`] before anything is allocated for it, so a
//! broken or hostile file gets a [`Error::Parse`] with its line number, never a panic,
//! a hang or a large allocation. prp3's own settings (resolution, out-of-range policy)
//! are not part of the format; they ride in optional keys `Prp3Resolution` and
//! `Prp3OutOfRange` of `[System]` that MATLAB ignores.

use super::mf::Mf;
use super::system::{
    Aggregation, AndMethod, Defuzz, Fis, FisSpec, Implication, Kind, OrMethod, OutOfRange,
    Resolution, Rule, Term, Variable, MAX_RULES, MAX_TERMS, MAX_VARIABLES,
};
use crate::{Error, Result};

/// Largest file the readers accept.
pub const MAX_FILE_BYTES: usize = 16 << 20;

fn perr(line: usize, message: impl Into<String>) -> Error {
    Error::Parse {
        line,
        message: message.into(),
    }
}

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
        .take(MAX_VARIABLES + 2)
        .collect();
    if parts.len() > MAX_VARIABLES + 1 {
        return Err(perr(line, format!("too many numbers for {what}")));
    }
    parts.iter().map(|p| number(line, what, p)).collect()
}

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
    if text.len() > MAX_FILE_BYTES {
        return Err(perr(0, format!("file larger than {MAX_FILE_BYTES} bytes")));
    }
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
                    format!("Type must be 'mamdani' or 'sugeno', found {other:?}"),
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
        let bad = |allowed: &str| perr(*l, format!("{key} must be {allowed}, found {v:?}"));
        match key.as_str() {
            "AndMethod" => {
                spec.and_method = match v.as_str() {
                    "min" => AndMethod::Min,
                    "prod" => AndMethod::Prod,
                    _ => return Err(bad("'min' or 'prod'")),
                }
            }
            "OrMethod" => {
                spec.or_method = match v.as_str() {
                    "max" => OrMethod::Max,
                    "probor" => OrMethod::ProbOr,
                    _ => return Err(bad("'max' or 'probor'")),
                }
            }
            "ImpMethod" => {
                spec.implication = match v.as_str() {
                    "min" => Implication::Min,
                    "prod" => Implication::Prod,
                    _ => return Err(bad("'min' or 'prod'")),
                }
            }
            "AggMethod" => {
                spec.aggregation = match v.as_str() {
                    "max" => Aggregation::Max,
                    "sum" => Aggregation::Sum,
                    "probor" => Aggregation::ProbOr,
                    _ => return Err(bad("'max', 'sum' or 'probor'")),
                }
            }
            "DefuzzMethod" => {
                spec.defuzz = match v.as_str() {
                    "centroid" => Defuzz::Centroid,
                    "bisector" => Defuzz::Bisector,
                    "mom" => Defuzz::Mom,
                    "som" => Defuzz::Som,
                    "lom" => Defuzz::Lom,
                    "wtaver" => Defuzz::WtAver,
                    "wtsum" => Defuzz::WtSum,
                    _ => return Err(bad("centroid, bisector, mom, som, lom, wtaver or wtsum")),
                }
            }
            "Prp3Resolution" => {
                spec.resolution = if v == "exact" {
                    Resolution::Exact
                } else {
                    Resolution::Points(count(*l, "Prp3Resolution", &v, super::system::MAX_POINTS)?)
                }
            }
            "Prp3OutOfRange" => {
                spec.out_of_range = match v.as_str() {
                    "saturate" => OutOfRange::Saturate,
                    "raw" => OutOfRange::Raw,
                    _ => return Err(bad("'saturate' or 'raw'")),
                }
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
    let finish = |d: VarDraft, what: &str, k: usize| -> Result<Variable> {
        let name = d
            .name
            .ok_or_else(|| perr(d.line, format!("[{what}{k}] has no Name")))?;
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
        Ok(Variable {
            name,
            range,
            terms: mfs
                .into_iter()
                .map(|(_, name, mf)| Term { name, mf })
                .collect(),
        })
    };
    for (k, d) in inputs.into_iter().enumerate() {
        spec.inputs.push(finish(d, "Input", k + 1)?);
    }
    for (k, d) in outputs.into_iter().enumerate() {
        spec.outputs.push(finish(d, "Output", k + 1)?);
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
            let mf = Mf::from_params(unquote(ty), &p, &format!("set {name}"))
                .map_err(|e| perr(ln, e.to_string()))?;
            d.mfs.push((idx, name, mf));
        }
        _ => {}
    }
    Ok(())
}

fn parse_rule(ln: usize, text: &str, ni: usize, no: usize) -> Result<Rule> {
    // "a1 a2 ..., c1 c2 ... (w) : k"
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
        parts
            .iter()
            .map(|p| {
                let v: f64 = p.parse().map_err(|_| {
                    perr(ln, format!("expected an integer {what} index, found {p:?}"))
                })?;
                if v.fract() != 0.0 || v.abs() > MAX_TERMS as f64 {
                    return Err(perr(ln, format!("{what} index {p} out of range")));
                }
                Ok(v as i32)
            })
            .collect()
    };
    let antecedent = ints(lhs, ni, "antecedent")?;
    let consequent = ints(cons, no, "consequent")?;
    let weight = number(ln, "rule weight", w)?;
    let and = match conn.trim() {
        "1" => true,
        "2" => false,
        other => {
            return Err(perr(
                ln,
                format!("connective must be 1 (AND) or 2 (OR), found {other:?}"),
            ))
        }
    };
    Ok(Rule {
        antecedent,
        consequent,
        weight,
        and,
    })
}

/// Read a `.fis` text into a validated system (validation errors keep their item names).
pub fn read(text: &str) -> Result<Fis> {
    Fis::new(parse(text)?)
}

fn num(x: f64) -> String {
    // Shortest text that reads back to the same f64.
    format!("{x:?}")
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
    o += &format!(
        "AndMethod={}\n",
        q(match s.and_method {
            AndMethod::Min => "min",
            AndMethod::Prod => "prod",
        })
    );
    o += &format!(
        "OrMethod={}\n",
        q(match s.or_method {
            OrMethod::Max => "max",
            OrMethod::ProbOr => "probor",
        })
    );
    o += &format!(
        "ImpMethod={}\n",
        q(match s.implication {
            Implication::Min => "min",
            Implication::Prod => "prod",
        })
    );
    o += &format!(
        "AggMethod={}\n",
        q(match s.aggregation {
            Aggregation::Max => "max",
            Aggregation::Sum => "sum",
            Aggregation::ProbOr => "probor",
        })
    );
    o += &format!("DefuzzMethod={}\n", q(defuzz_name(s.defuzz)));
    o += &format!(
        "Prp3Resolution={}\n",
        q(&match s.resolution {
            Resolution::Exact => "exact".to_string(),
            Resolution::Points(n) => n.to_string(),
        })
    );
    o += &format!(
        "Prp3OutOfRange={}\n",
        q(match s.out_of_range {
            OutOfRange::Saturate => "saturate",
            OutOfRange::Raw => "raw",
        })
    );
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
                    q(t.mf.type_name()),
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
    match d {
        Defuzz::Centroid => "centroid",
        Defuzz::Bisector => "bisector",
        Defuzz::Mom => "mom",
        Defuzz::Som => "som",
        Defuzz::Lom => "lom",
        Defuzz::WtAver => "wtaver",
        Defuzz::WtSum => "wtsum",
    }
}
