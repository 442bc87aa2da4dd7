//! fuzzylite's own language, FLL (what pyfuzzylite and fuzzylite 6 read and write):
//! `Engine:`, `InputVariable:`, `OutputVariable:` and `RuleBlock:` sections of `key: value`
//! lines, terms by fuzzylite's class names in its parameter orders (see
//! [`fuzzylite_term`]), rules in fuzzylite's rule language (read by the FCL reader's rule
//! parser). prp3's own options ride in a comment `# prp3: resolution = exact; …`.
//!
//! How FLL's keys map: `lock-range` of the inputs is the out-of-range policy (all true:
//! saturate; all false: raw); `default` is the no-rule-fired value; the defuzzifier's
//! resolution is kept only through the prp3 comment (prp3's exact centroid is the
//! default). `lock-previous` is read and ignored: prp3's evaluation has no memory.

use super::fcl::{self, RuleSrc};
use super::methods::MethodNames;
use super::mf::{Mf, MAX_SET_POINTS};
use super::system::{
    Aggregation, AndMethod, Defuzz, Fis, FisSpec, Implication, Kind, NoRuleFired, OrMethod,
    OutOfRange, Resolution, Term, Variable, MAX_RULES, MAX_TERMS, MAX_VARIABLES,
};
use super::text::{capped, num, perr};
use crate::Result;

/// A term in fuzzylite's class name and parameter order (its optional trailing height
/// must be 1); `name` is the term's, for errors.
pub(crate) fn fuzzylite_term(class: &str, p: &[f64], name: &str, line: usize) -> Result<Mf> {
    let fixed = |n: usize| -> Result<&[f64]> {
        match p.len() {
            k if k == n => Ok(p),
            k if k == n + 1 && p[n] == 1.0 => Ok(&p[..n]),
            k if k == n + 1 => Err(perr(
                line,
                format!(
                    "term {name}: a height of {} (prp3 reads terms of height 1)",
                    p[n]
                ),
            )),
            k => Err(perr(
                line,
                format!("term {name}: {class} takes {n} parameters, found {k}"),
            )),
        }
    };
    let (ty, q): (&str, Vec<f64>) = match class.to_ascii_lowercase().as_str() {
        "triangle" => ("trimf", fixed(3)?.to_vec()),
        "trapezoid" => ("trapmf", fixed(4)?.to_vec()),
        "gaussian" => {
            let q = fixed(2)?;
            ("gaussmf", vec![q[1], q[0]])
        }
        "gaussianproduct" => {
            let q = fixed(4)?;
            ("gauss2mf", vec![q[1], q[0], q[3], q[2]])
        }
        "bell" => {
            let q = fixed(3)?;
            ("gbellmf", vec![q[1], q[2], q[0]])
        }
        "sigmoid" => {
            let q = fixed(2)?;
            ("sigmf", vec![q[1], q[0]])
        }
        "sigmoiddifference" | "sigmoidproduct" => {
            let q = fixed(4)?;
            let ty = if class.eq_ignore_ascii_case("sigmoiddifference") {
                "dsigmf"
            } else {
                "psigmf"
            };
            (ty, vec![q[1], q[0], q[2], q[3]])
        }
        "sshape" => ("smf", fixed(2)?.to_vec()),
        "zshape" => ("zmf", fixed(2)?.to_vec()),
        "pishape" => ("pimf", fixed(4)?.to_vec()),
        "ramp" => ("ramp", fixed(2)?.to_vec()),
        "rectangle" => ("rectangle", fixed(2)?.to_vec()),
        "cosine" => ("cosine", fixed(2)?.to_vec()),
        "spike" => ("spike", fixed(2)?.to_vec()),
        "concave" => ("concave", fixed(2)?.to_vec()),
        "constant" => ("constant", fixed(1)?.to_vec()),
        "discrete" => {
            capped(line, "discrete points", p.len() / 2, MAX_SET_POINTS)?;
            ("discrete", p.to_vec())
        }
        "linear" => ("linear", p.to_vec()),
        _ => {
            return Err(perr(
                line,
                format!(
                    "term {name}: {class} is not supported; prp3 reads Triangle, Trapezoid, \
                     Gaussian, GaussianProduct, Bell, Sigmoid, SigmoidDifference, \
                     SigmoidProduct, SShape, ZShape, PiShape, Ramp, Rectangle, Cosine, Spike, \
                     Concave, Discrete, Constant and Linear"
                ),
            ))
        }
    };
    Mf::from_params(ty, &q, &format!("term {name}")).map_err(|e| perr(line, e.to_string()))
}

/// A term as fuzzylite writes it: its class name and parameters.
pub(crate) fn fuzzylite_term_text(mf: &Mf) -> (&'static str, Vec<f64>) {
    let p = mf.params();
    match mf {
        Mf::Triangle { .. } => ("Triangle", p),
        Mf::Trapezoid { .. } => ("Trapezoid", p),
        Mf::Gaussian { sigma, mean } => ("Gaussian", vec![*mean, *sigma]),
        Mf::Gauss2 {
            sigma1,
            mean1,
            sigma2,
            mean2,
        } => ("GaussianProduct", vec![*mean1, *sigma1, *mean2, *sigma2]),
        Mf::Bell { a, b, c } => ("Bell", vec![*c, *a, *b]),
        Mf::Sigmoid { a, c } => ("Sigmoid", vec![*c, *a]),
        Mf::SigmoidDifference { a1, c1, a2, c2 } => ("SigmoidDifference", vec![*c1, *a1, *a2, *c2]),
        Mf::SigmoidProduct { a1, c1, a2, c2 } => ("SigmoidProduct", vec![*c1, *a1, *a2, *c2]),
        Mf::SShape { .. } => ("SShape", p),
        Mf::ZShape { .. } => ("ZShape", p),
        Mf::PiShape { .. } => ("PiShape", p),
        Mf::Ramp { .. } => ("Ramp", p),
        Mf::Rectangle { .. } => ("Rectangle", p),
        Mf::Cosine { .. } => ("Cosine", p),
        Mf::Spike { .. } => ("Spike", p),
        Mf::Concave { .. } => ("Concave", p),
        Mf::Discrete { .. } => ("Discrete", p),
        Mf::Constant { .. } => ("Constant", p),
        Mf::Linear { .. } => ("Linear", p),
    }
}

#[derive(Default)]
struct Draft {
    name: String,
    line: usize,
    range: Option<[f64; 2]>,
    lock_range: Option<bool>,
    terms: Vec<Term>,
    aggregation: Option<Aggregation>,
    defuzz: Option<(Defuzz, Option<usize>)>,
    default: Option<NoRuleFired>,
}

#[derive(Default)]
struct Block {
    and: Option<AndMethod>,
    or: Option<OrMethod>,
    imp: Option<Implication>,
    rules: Vec<RuleSrc>,
}

enum Section {
    None,
    Engine,
    Input,
    Output,
    Rules,
}

fn number(line: usize, what: &str, v: &str) -> Result<f64> {
    match v.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(perr(
            line,
            format!("expected a finite number for {what}, found {v:?}"),
        )),
    }
}

fn boolean(line: usize, key: &str, v: &str) -> Result<bool> {
    match v {
        "true" => Ok(true),
        "false" => Ok(false),
        _ => Err(perr(
            line,
            format!("{key} must be true or false, found {v:?}"),
        )),
    }
}

/// A method by FLL class name (`none`: the default stays).
fn method<T: MethodNames>(line: usize, key: &str, v: &str) -> Result<Option<T>> {
    if v == "none" || v.is_empty() {
        return Ok(None);
    }
    T::from_fll(v).map(Some).ok_or_else(|| {
        perr(
            line,
            format!(
                "{key} {v} is not supported: one of none, {}",
                T::fll_names()
            ),
        )
    })
}

/// Parse FLL text.
pub fn parse(text: &str) -> Result<FisSpec> {
    let text = super::text::checked(text)?;
    let mut name = "fis".to_string();
    let (mut inputs, mut outputs) = (Vec::<Draft>::new(), Vec::<Draft>::new());
    let mut block = Block::default();
    let mut section = Section::None;
    let mut options = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let ln = i + 1;
        let line = raw.trim();
        if let Some(c) = line.strip_prefix('#') {
            if let Some(rest) = c.trim().strip_prefix("prp3:") {
                options.push((ln, rest.to_string()));
            }
            continue;
        }
        if line.is_empty() {
            continue;
        }
        let (key, value) = line
            .split_once(':')
            .ok_or_else(|| perr(ln, format!("expected 'key: value', found {line:?}")))?;
        let (key, value) = (key.trim(), value.trim());
        let new_var = |list: &mut Vec<Draft>| -> Result<()> {
            capped(ln, "variables", list.len() + 1, MAX_VARIABLES)?;
            list.push(Draft {
                name: value.to_string(),
                line: ln,
                ..Draft::default()
            });
            Ok(())
        };
        match key {
            "Engine" => {
                name = value.to_string();
                section = Section::Engine;
            }
            "InputVariable" => {
                new_var(&mut inputs)?;
                section = Section::Input;
            }
            "OutputVariable" => {
                new_var(&mut outputs)?;
                section = Section::Output;
            }
            "RuleBlock" => {
                if !matches!(section, Section::None) && !block.rules.is_empty() {
                    return Err(perr(ln, "prp3 reads one RuleBlock"));
                }
                section = Section::Rules;
            }
            _ => match section {
                Section::None => {
                    return Err(perr(ln, format!("expected Engine: first, found {key}")))
                }
                Section::Engine => {
                    if key != "description" {
                        return Err(perr(ln, format!("unknown Engine key {key}")));
                    }
                }
                Section::Input | Section::Output => {
                    let output = matches!(section, Section::Output);
                    let list = if output { &mut outputs } else { &mut inputs };
                    let d = list.last_mut().ok_or_else(|| perr(ln, "no variable"))?;
                    variable_key(d, output, key, value, ln)?;
                }
                Section::Rules => block_key(&mut block, key, value, ln)?,
            },
        }
    }
    finish(name, inputs, outputs, block, &options)
}

fn variable_key(d: &mut Draft, output: bool, key: &str, v: &str, ln: usize) -> Result<()> {
    match key {
        "description" => {}
        "enabled" => {
            if !boolean(ln, key, v)? {
                return Err(perr(
                    ln,
                    format!("{}: prp3 reads enabled variables only", d.name),
                ));
            }
        }
        "range" => {
            let p: Vec<&str> = v.split_whitespace().take(3).collect();
            if p.len() != 2 {
                return Err(perr(ln, format!("range needs two numbers, found {v:?}")));
            }
            d.range = Some([number(ln, "range", p[0])?, number(ln, "range", p[1])?]);
        }
        "lock-range" => d.lock_range = Some(boolean(ln, key, v)?),
        "lock-previous" => {
            boolean(ln, key, v)?;
        }
        "term" => {
            capped(
                ln,
                &format!("terms of {}", d.name),
                d.terms.len() + 1,
                MAX_TERMS,
            )?;
            let mut words = v.split_whitespace();
            let (Some(t), Some(class)) = (words.next(), words.next()) else {
                return Err(perr(
                    ln,
                    format!("expected 'term: NAME Class parameters', found {v:?}"),
                ));
            };
            if class == "Function" {
                return Err(perr(
                    ln,
                    format!("term {t}: Function terms are not supported"),
                ));
            }
            let p = words
                .take(2 * MAX_SET_POINTS + 1)
                .map(|w| number(ln, "a term parameter", w))
                .collect::<Result<Vec<f64>>>()?;
            if d.terms.iter().any(|u| u.name == t) {
                return Err(perr(ln, format!("{} has two terms named {t:?}", d.name)));
            }
            let mf = fuzzylite_term(class, &p, t, ln)?;
            d.terms.push(Term {
                name: t.to_string(),
                mf,
            });
        }
        "aggregation" if output => d.aggregation = method(ln, key, v)?,
        "defuzzifier" if output => {
            let mut w = v.split_whitespace();
            let class = w.next().unwrap_or("none");
            if class == "none" {
                return Ok(());
            }
            let dz = method::<Defuzz>(ln, key, class)?.unwrap_or(Defuzz::Centroid);
            let n = match w.next() {
                Some(x) if x.bytes().all(|b| b.is_ascii_digit()) => {
                    let n: usize = x.parse().unwrap_or(usize::MAX);
                    capped(ln, "defuzzifier resolution", n, super::system::MAX_POINTS)?;
                    Some(n)
                }
                _ => None,
            };
            d.defuzz = Some((dz, n));
        }
        "default" if output => {
            d.default = Some(match v {
                "nan" | "-nan" => NoRuleFired::Nan,
                x => NoRuleFired::Value(number(ln, "default", x)?),
            })
        }
        _ => return Err(perr(ln, format!("unknown key {key} of {}", d.name))),
    }
    Ok(())
}

fn block_key(b: &mut Block, key: &str, v: &str, ln: usize) -> Result<()> {
    match key {
        "description" => {}
        "enabled" => {
            if !boolean(ln, key, v)? {
                return Err(perr(ln, "prp3 reads an enabled RuleBlock only"));
            }
        }
        "conjunction" => b.and = method(ln, key, v)?,
        "disjunction" => b.or = method(ln, key, v)?,
        "implication" => b.imp = method(ln, key, v)?,
        "activation" => {
            if !(v == "General" || v == "none" || v.is_empty()) {
                return Err(perr(ln, format!("activation {v}: prp3 reads General only")));
            }
        }
        "rule" => {
            capped(ln, "rules", b.rules.len() + 1, MAX_RULES)?;
            b.rules.push(fcl::rule_text(ln, v)?);
        }
        _ => return Err(perr(ln, format!("unknown RuleBlock key {key}"))),
    }
    Ok(())
}

fn finish(
    name: String,
    inputs: Vec<Draft>,
    outputs: Vec<Draft>,
    block: Block,
    options: &[(usize, String)],
) -> Result<FisSpec> {
    let one = |what: &str, vals: Vec<(usize, Option<String>)>| -> Result<Option<String>> {
        let mut seen: Option<(usize, String)> = None;
        for (l, v) in vals {
            if let Some(v) = v {
                match &seen {
                    Some((_, s)) if *s != v => {
                        return Err(perr(
                            l,
                            format!(
                                "outputs with different {what} ({s}, {v}): prp3 has one per system"
                            ),
                        ))
                    }
                    _ => seen = Some((l, v)),
                }
            }
        }
        Ok(seen.map(|s| s.1))
    };
    let defuzz = one(
        "defuzzifiers",
        outputs
            .iter()
            .map(|d| (d.line, d.defuzz.map(|x| x.0.name().to_string())))
            .collect(),
    )?
    .and_then(|n| Defuzz::from_name(&n));
    let sugeno = matches!(defuzz, Some(Defuzz::WtAver | Defuzz::WtSum));
    let mut spec = if sugeno {
        FisSpec::sugeno(name, vec![], vec![], vec![])
    } else {
        FisSpec::mamdani(name, vec![], vec![], vec![])
    };
    if let Some(d) = defuzz {
        spec.defuzz = d;
    }
    if let Some(a) = one(
        "aggregations",
        outputs
            .iter()
            .map(|d| (d.line, d.aggregation.map(|a| a.name().to_string())))
            .collect(),
    )? {
        spec.aggregation = Aggregation::from_name(&a).unwrap_or(spec.aggregation);
    }
    spec.and_method = block.and.unwrap_or(spec.and_method);
    spec.or_method = block.or.unwrap_or(spec.or_method);
    spec.implication = block.imp.unwrap_or(spec.implication);
    let locks: Vec<bool> = inputs.iter().filter_map(|d| d.lock_range).collect();
    if locks.iter().all(|&l| l) {
        spec.out_of_range = OutOfRange::Saturate;
    } else if locks.iter().all(|&l| !l) {
        spec.out_of_range = OutOfRange::Raw;
    } else {
        return Err(perr(
            inputs[0].line,
            "inputs with and without lock-range: prp3's out-of-range policy is one for all inputs",
        ));
    }
    for d in &outputs {
        if sugeno && d.lock_range == Some(true) {
            return Err(perr(
                d.line,
                format!(
                    "{}: lock-range on a Takagi–Sugeno output (prp3 does not bound them)",
                    d.name
                ),
            ));
        }
    }
    spec.no_rule_fired = outputs
        .iter()
        .map(|d| d.default.unwrap_or(NoRuleFired::Nan))
        .collect();
    let var = |d: Draft| -> Result<Variable> {
        let range = d
            .range
            .ok_or_else(|| perr(d.line, format!("{} has no range", d.name)))?;
        Ok(Variable {
            name: d.name,
            range,
            terms: d.terms,
        })
    };
    spec.inputs = inputs.into_iter().map(var).collect::<Result<_>>()?;
    spec.outputs = outputs.into_iter().map(var).collect::<Result<_>>()?;
    fcl::prp3_options(&mut spec, options)?;
    spec.rules = fcl::resolve_rules(&spec, block.rules)?;
    Ok(spec)
}

/// Read FLL text into a validated system (options: [`super::text::read`]).
pub fn read(text: &str) -> Result<Fis> {
    super::text::read(text, super::text::Format::Fll, &Default::default())
}

/// Write `fis` as FLL. Refused: names fuzzylite cannot read (spaces, `#`, `:`), and rules
/// FLL cannot state (an OR of no condition, no conclusion).
pub fn write(fis: &Fis) -> Result<String> {
    let s = fis.spec();
    let ident = fcl::identifier;
    let mut o = format!("# {}\n", fcl::options_comment(s));
    o += &format!("Engine: {}\n", fcl::block_name(&s.name));
    let lock = s.out_of_range == OutOfRange::Saturate;
    let terms = |o: &mut String, v: &Variable| -> Result<()> {
        for t in &v.terms {
            let (class, p) = fuzzylite_term_text(&t.mf);
            let p: Vec<String> = p.iter().map(|&x| num(x)).collect();
            *o += &format!("  term: {} {class} {}\n", ident(&t.name)?, p.join(" "));
        }
        Ok(())
    };
    for v in &s.inputs {
        o += &format!("InputVariable: {}\n  enabled: true\n", ident(&v.name)?);
        o += &format!(
            "  range: {} {}\n  lock-range: {lock}\n",
            num(v.range[0]),
            num(v.range[1])
        );
        terms(&mut o, v)?;
    }
    let resolution = match s.resolution {
        Resolution::Points(n) | Resolution::Midpoints(n) => n,
        Resolution::Exact => 1000,
    };
    for (j, v) in s.outputs.iter().enumerate() {
        o += &format!("OutputVariable: {}\n  enabled: true\n", ident(&v.name)?);
        o += &format!(
            "  range: {} {}\n  lock-range: false\n",
            num(v.range[0]),
            num(v.range[1])
        );
        if s.kind == Kind::Sugeno {
            o += &format!(
                "  aggregation: none\n  defuzzifier: {} TakagiSugeno\n",
                s.defuzz.fll()
            );
        } else {
            o += &format!("  aggregation: {}\n", s.aggregation.fll());
            o += &format!("  defuzzifier: {} {resolution}\n", s.defuzz.fll());
        }
        o += &format!(
            "  default: {}\n  lock-previous: false\n",
            num(fis.no_rule_value(j))
        );
        terms(&mut o, v)?;
    }
    o += "RuleBlock: rules\n  enabled: true\n";
    o += &format!(
        "  conjunction: {}\n  disjunction: {}\n  implication: {}\n  activation: General\n",
        s.and_method.fll(),
        s.or_method.fll(),
        s.implication.fll()
    );
    for (n, r) in s.rules.iter().enumerate() {
        o += &format!("  rule: {}\n", fcl::rule_sentence(s, n, r, false)?);
    }
    Ok(o)
}
