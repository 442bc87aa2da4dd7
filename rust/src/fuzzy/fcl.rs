//! IEC 61131-7 Fuzzy Control Language (FCL), with the function terms of jFuzzyLogic and
//! fuzzylite (`gauss mean σ`, `gauss2 mean1 σ1 mean2 σ2`, `trian a b c`, `trape a b c d`,
//! `gbell a b c`, `sigm gain centre`) besides the standard's point lists and singletons.
//!
//! Methods: `COG` centroid, `COA` bisector, `LM` / `RM` / `MM` smallest / largest / mean
//! of maximum, `COGS` a Sugeno weighted average of singletons (`TERM t := 5;`). prp3's own
//! options ride in a comment `(* prp3: resolution = exact; out_of_range = saturate *)`.
//! The reader is a bounded tokenizer and a recursive-descent parser: errors carry the line
//! and what was expected, nothing panics, every list is capped.

use super::fisfile::MAX_FILE_BYTES;
use super::mf::Mf;
use super::system::{
    Aggregation, AndMethod, Defuzz, Fis, FisSpec, Implication, OrMethod, OutOfRange, Resolution,
    Rule, Term, Variable, MAX_POINTS, MAX_RULES, MAX_TERMS, MAX_VARIABLES,
};
use crate::{Error, Result};

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Word(String),
    Num(f64),
    Sym(&'static str),
}

struct Lexer {
    toks: Vec<(Tok, usize)>,
    options: Vec<(String, String, usize)>,
}

fn perr(line: usize, message: impl Into<String>) -> Error {
    Error::Parse {
        line,
        message: message.into(),
    }
}

fn lex(text: &str) -> Result<Lexer> {
    if text.len() > MAX_FILE_BYTES {
        return Err(perr(0, format!("file larger than {MAX_FILE_BYTES} bytes")));
    }
    let b: Vec<char> = text.chars().collect();
    let mut toks = Vec::new();
    let mut options = Vec::new();
    let (mut i, mut line) = (0usize, 1usize);
    while i < b.len() {
        let c = b[i];
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c == '(' && b.get(i + 1) == Some(&'*') {
            let start_line = line;
            let mut j = i + 2;
            let mut body = String::new();
            while j + 1 < b.len() && !(b[j] == '*' && b[j + 1] == ')') {
                if b[j] == '\n' {
                    line += 1;
                }
                body.push(b[j]);
                j += 1;
            }
            if j + 1 >= b.len() {
                return Err(perr(start_line, "unterminated comment: expected '*)'"));
            }
            if let Some(rest) = body.trim().strip_prefix("prp3:") {
                for kv in rest.split(';') {
                    if let Some((k, v)) = kv.split_once('=') {
                        options.push((k.trim().to_string(), v.trim().to_string(), start_line));
                    }
                }
            }
            i = j + 2;
        } else if c == '/' && b.get(i + 1) == Some(&'/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c.is_ascii_digit()
            || (c == '.' && b.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
            || ((c == '-' || c == '+')
                && b.get(i + 1)
                    .is_some_and(|d| d.is_ascii_digit() || *d == '.'))
        {
            let mut j = i + 1;
            while j < b.len() {
                let d = b[j];
                let prev = b[j - 1];
                let ok = d.is_ascii_digit()
                    || (d == '.' && b.get(j + 1) != Some(&'.') && prev != '.')
                    || d == 'e'
                    || d == 'E'
                    || ((d == '-' || d == '+') && (prev == 'e' || prev == 'E'));
                if !ok {
                    break;
                }
                j += 1;
            }
            let s: String = b[i..j].iter().collect();
            let v: f64 = s
                .parse()
                .map_err(|_| perr(line, format!("expected a number, found {s:?}")))?;
            if !v.is_finite() {
                return Err(perr(line, format!("number {s} is not finite")));
            }
            toks.push((Tok::Num(v), line));
            i = j;
        } else if c.is_alphabetic() || c == '_' {
            let mut j = i;
            while j < b.len() && (b[j].is_alphanumeric() || b[j] == '_') {
                j += 1;
            }
            toks.push((Tok::Word(b[i..j].iter().collect()), line));
            i = j;
        } else {
            let two: String = b[i..(i + 2).min(b.len())].iter().collect();
            let sym = match two.as_str() {
                ":=" => Some(":="),
                ".." => Some(".."),
                _ => None,
            };
            if let Some(s) = sym {
                toks.push((Tok::Sym(s), line));
                i += 2;
                continue;
            }
            let s = match c {
                ':' => ":",
                ';' => ";",
                '(' => "(",
                ')' => ")",
                ',' => ",",
                _ => return Err(perr(line, format!("unexpected character {c:?}"))),
            };
            toks.push((Tok::Sym(s), line));
            i += 1;
        }
        if toks.len() > 4 * MAX_RULES + 100_000 {
            return Err(perr(line, "too many tokens"));
        }
    }
    Ok(Lexer { toks, options })
}

struct P {
    toks: Vec<(Tok, usize)>,
    pos: usize,
}

impl P {
    fn line(&self) -> usize {
        self.toks
            .get(self.pos)
            .or(self.toks.last())
            .map_or(1, |t| t.1)
    }
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos).map(|t| &t.0)
    }
    fn peek_word(&self) -> Option<String> {
        match self.peek() {
            Some(Tok::Word(w)) => Some(w.to_ascii_uppercase()),
            _ => None,
        }
    }
    fn next(&mut self, what: &str) -> Result<Tok> {
        match self.toks.get(self.pos) {
            Some(t) => {
                self.pos += 1;
                Ok(t.0.clone())
            }
            None => Err(perr(
                self.line(),
                format!("unexpected end of file: expected {what}"),
            )),
        }
    }
    fn word(&mut self, what: &str) -> Result<String> {
        let line = self.line();
        match self.next(what)? {
            Tok::Word(w) => Ok(w),
            t => Err(perr(line, format!("expected {what}, found {t:?}"))),
        }
    }
    fn keyword(&mut self, kw: &str) -> Result<()> {
        let line = self.line();
        let w = self.word(kw)?;
        if w.eq_ignore_ascii_case(kw) {
            Ok(())
        } else {
            Err(perr(line, format!("expected {kw}, found {w}")))
        }
    }
    fn sym(&mut self, s: &str) -> Result<()> {
        let line = self.line();
        match self.next(&format!("'{s}'"))? {
            Tok::Sym(x) if x == s => Ok(()),
            t => Err(perr(line, format!("expected '{s}', found {t:?}"))),
        }
    }
    fn num(&mut self, what: &str) -> Result<f64> {
        let line = self.line();
        match self.next(what)? {
            Tok::Num(v) => Ok(v),
            t => Err(perr(
                line,
                format!("expected a number for {what}, found {t:?}"),
            )),
        }
    }
    fn is_sym(&self, s: &str) -> bool {
        matches!(self.peek(), Some(Tok::Sym(x)) if *x == s)
    }
}

/// A parsed rule before names are resolved: (line, [(input, NOT, set)], AND, [(output,
/// set)], weight).
type RuleSrc = (
    usize,
    Vec<(String, bool, String)>,
    bool,
    Vec<(String, String)>,
    f64,
);

struct VarDraft {
    name: String,
    range: Option<[f64; 2]>,
    terms: Vec<Term>,
    method: Option<Defuzz>,
    declared: bool,
}

/// Parse FCL text.
pub fn parse(text: &str) -> Result<FisSpec> {
    let lx = lex(text)?;
    let mut p = P {
        toks: lx.toks,
        pos: 0,
    };
    p.keyword("FUNCTION_BLOCK")?;
    let name = match p.peek() {
        Some(Tok::Word(w)) if !is_section(w) => p.word("name")?,
        _ => "fis".into(),
    };
    let mut inputs: Vec<VarDraft> = Vec::new();
    let mut outputs: Vec<VarDraft> = Vec::new();
    let mut rules_src: Vec<RuleSrc> = Vec::new();
    let (mut and_m, mut or_m, mut act, mut accu) = (None, None, None, None);
    loop {
        let line = p.line();
        let kw = p
            .peek_word()
            .ok_or_else(|| perr(line, "expected a section or END_FUNCTION_BLOCK"))?;
        p.pos += 1;
        match kw.as_str() {
            "END_FUNCTION_BLOCK" => break,
            "VAR_INPUT" | "VAR_OUTPUT" => {
                let list = if kw == "VAR_INPUT" { &mut inputs } else { &mut outputs };
                while p.peek_word().as_deref() != Some("END_VAR") {
                    let n = p.word("a variable name or END_VAR")?;
                    p.sym(":")?;
                    p.word("a type (REAL)")?;
                    if p.is_sym(":=") {
                        p.pos += 1;
                        p.num("an initial value")?;
                    }
                    p.sym(";")?;
                    if list.len() >= MAX_VARIABLES {
                        return Err(perr(p.line(), format!("more than {MAX_VARIABLES} variables")));
                    }
                    list.push(VarDraft {
                        name: n,
                        range: None,
                        terms: vec![],
                        method: None,
                        declared: true,
                    });
                }
                p.pos += 1;
            }
            "FUZZIFY" | "DEFUZZIFY" => {
                let vline = p.line();
                let n = p.word("a variable name")?;
                let list = if kw == "FUZZIFY" { &mut inputs } else { &mut outputs };
                let Some(idx) = list.iter().position(|v| v.name == n) else {
                    return Err(perr(
                        vline,
                        format!("{kw} {n}: the variable is not declared in VAR_{}", if kw == "FUZZIFY" { "INPUT" } else { "OUTPUT" }),
                    ));
                };
                let end = format!("END_{kw}");
                loop {
                    let line = p.line();
                    let w = p
                        .peek_word()
                        .ok_or_else(|| perr(line, format!("expected TERM, RANGE, METHOD, DEFAULT or {end}")))?;
                    p.pos += 1;
                    match w.as_str() {
                        _ if w == end => break,
                        "RANGE" => {
                            p.sym(":=")?;
                            p.sym("(")?;
                            let a = p.num("the range's minimum")?;
                            p.sym("..")?;
                            let b = p.num("the range's maximum")?;
                            p.sym(")")?;
                            p.sym(";")?;
                            list[idx].range = Some([a, b]);
                        }
                        "TERM" => {
                            let tline = p.line();
                            let t = p.word("a term name")?;
                            p.sym(":=")?;
                            let mf = term(&mut p, &t)?;
                            p.sym(";")?;
                            if list[idx].terms.len() >= MAX_TERMS {
                                return Err(perr(tline, format!("more than {MAX_TERMS} terms")));
                            }
                            list[idx].terms.push(Term { name: t, mf });
                        }
                        "METHOD" => {
                            p.sym(":")?;
                            let mline = p.line();
                            let m = p.word("a method")?.to_ascii_uppercase();
                            list[idx].method = Some(match m.as_str() {
                                "COG" => Defuzz::Centroid,
                                "COA" => Defuzz::Bisector,
                                "LM" => Defuzz::Som,
                                "RM" => Defuzz::Lom,
                                "MM" | "MOM" => Defuzz::Mom,
                                "COGS" => Defuzz::WtAver,
                                _ => return Err(perr(mline, format!("METHOD must be COG, COA, LM, RM, MM or COGS, found {m}"))),
                            });
                            p.sym(";")?;
                        }
                        "DEFAULT" => {
                            p.sym(":=")?;
                            if p.peek_word().as_deref() == Some("NC") {
                                p.pos += 1;
                            } else {
                                p.num("a default value")?;
                            }
                            p.sym(";")?;
                        }
                        "LOCK" | "ACCU" => {
                            while !p.is_sym(";") {
                                p.next("';'")?;
                            }
                            p.pos += 1;
                        }
                        other => return Err(perr(line, format!("expected TERM, RANGE, METHOD, DEFAULT or {end}, found {other}"))),
                    }
                }
            }
            "RULEBLOCK" => {
                if let Some(Tok::Word(w)) = p.peek() {
                    if !is_rule_kw(w) {
                        p.pos += 1;
                    }
                }
                loop {
                    let line = p.line();
                    let w = p
                        .peek_word()
                        .ok_or_else(|| perr(line, "expected AND, OR, ACT, ACCU, RULE or END_RULEBLOCK"))?;
                    p.pos += 1;
                    let op = |p: &mut P, allowed: &[&str]| -> Result<String> {
                        p.sym(":")?;
                        let l = p.line();
                        let m = p.word("a method")?.to_ascii_uppercase();
                        p.sym(";")?;
                        if allowed.contains(&m.as_str()) {
                            Ok(m)
                        } else {
                            Err(perr(l, format!("{w} must be one of {allowed:?}, found {m}")))
                        }
                    };
                    match w.as_str() {
                        "END_RULEBLOCK" => break,
                        "AND" => and_m = Some(op(&mut p, &["MIN", "PROD"])?),
                        "OR" => or_m = Some(op(&mut p, &["MAX", "ASUM"])?),
                        "ACT" => act = Some(op(&mut p, &["MIN", "PROD"])?),
                        "ACCU" => accu = Some(op(&mut p, &["MAX", "BSUM", "NSUM", "ASUM"])?),
                        "RULE" => {
                            if rules_src.len() >= MAX_RULES {
                                return Err(perr(line, format!("more than {MAX_RULES} rules")));
                            }
                            rules_src.push(rule(&mut p, line)?);
                        }
                        other => return Err(perr(line, format!("expected AND, OR, ACT, ACCU, RULE or END_RULEBLOCK, found {other}"))),
                    }
                }
            }
            other => {
                return Err(perr(
                    line,
                    format!("expected VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY, RULEBLOCK or END_FUNCTION_BLOCK, found {other}"),
                ))
            }
        }
    }
    let sugeno = outputs.iter().any(|v| v.method == Some(Defuzz::WtAver));
    let mut spec = if sugeno {
        FisSpec::sugeno(name, vec![], vec![], vec![])
    } else {
        FisSpec::mamdani(name, vec![], vec![], vec![])
    };
    if let Some(m) = and_m {
        spec.and_method = if m == "PROD" {
            AndMethod::Prod
        } else {
            AndMethod::Min
        };
    }
    if let Some(m) = or_m {
        spec.or_method = if m == "ASUM" {
            OrMethod::ProbOr
        } else {
            OrMethod::Max
        };
    }
    if let Some(m) = act {
        spec.implication = if m == "PROD" {
            Implication::Prod
        } else {
            Implication::Min
        };
    }
    if let Some(m) = accu {
        spec.aggregation = match m.as_str() {
            "MAX" => Aggregation::Max,
            "ASUM" => Aggregation::ProbOr,
            _ => Aggregation::Sum,
        };
    }
    if let Some(d) = outputs.iter().find_map(|v| v.method) {
        spec.defuzz = d;
    }
    for (k, v, l) in &lx.options {
        match (k.as_str(), v.as_str()) {
            ("resolution", "exact") => spec.resolution = Resolution::Exact,
            ("resolution", n) => {
                let n: usize = n.parse().map_err(|_| {
                    perr(
                        *l,
                        format!("prp3 resolution must be exact or a count, found {n:?}"),
                    )
                })?;
                if n > MAX_POINTS {
                    return Err(perr(*l, format!("prp3 resolution above {MAX_POINTS}")));
                }
                spec.resolution = Resolution::Points(n);
            }
            ("out_of_range", "saturate") => spec.out_of_range = OutOfRange::Saturate,
            ("out_of_range", "raw") => spec.out_of_range = OutOfRange::Raw,
            _ => return Err(perr(*l, format!("unknown prp3 option {k} = {v}"))),
        }
    }
    let finish = |list: Vec<VarDraft>, what: &str| -> Result<Vec<Variable>> {
        list.into_iter()
            .map(|v| {
                let _ = v.declared;
                let range = match v.range {
                    Some(r) => r,
                    None => return Err(perr(1, format!("{what} {} has no RANGE", v.name))),
                };
                Ok(Variable {
                    name: v.name,
                    range,
                    terms: v.terms,
                })
            })
            .collect()
    };
    spec.inputs = finish(inputs, "input")?;
    spec.outputs = finish(outputs, "output")?;
    for (line, ants, and, cons, weight) in rules_src {
        let mut antecedent = vec![0; spec.inputs.len()];
        for (var, not, set) in ants {
            let i = spec
                .inputs
                .iter()
                .position(|v| v.name == var)
                .ok_or_else(|| perr(line, format!("unknown input {var}")))?;
            let k = Fis::term_index(&spec.inputs[i], &set)
                .ok_or_else(|| perr(line, format!("unknown term {set} of input {var}")))?;
            if antecedent[i] != 0 {
                return Err(perr(
                    line,
                    format!("input {var} appears twice (prp3 reads one condition per input)"),
                ));
            }
            antecedent[i] = if not { -k } else { k };
        }
        let mut consequent = vec![0; spec.outputs.len()];
        for (var, set) in cons {
            let j = spec
                .outputs
                .iter()
                .position(|v| v.name == var)
                .ok_or_else(|| perr(line, format!("unknown output {var}")))?;
            consequent[j] = Fis::term_index(&spec.outputs[j], &set)
                .ok_or_else(|| perr(line, format!("unknown term {set} of output {var}")))?;
        }
        spec.rules.push(Rule {
            antecedent,
            consequent,
            weight,
            and,
        });
    }
    Ok(spec)
}

fn is_section(w: &str) -> bool {
    matches!(
        w.to_ascii_uppercase().as_str(),
        "VAR_INPUT" | "VAR_OUTPUT" | "FUZZIFY" | "DEFUZZIFY" | "RULEBLOCK" | "END_FUNCTION_BLOCK"
    )
}

fn is_rule_kw(w: &str) -> bool {
    matches!(
        w.to_ascii_uppercase().as_str(),
        "AND" | "OR" | "ACT" | "ACCU" | "RULE" | "END_RULEBLOCK"
    )
}

fn term(p: &mut P, name: &str) -> Result<Mf> {
    let line = p.line();
    let item = format!("term {name}");
    match p.peek().cloned() {
        Some(Tok::Num(v)) => {
            p.pos += 1;
            Ok(Mf::Constant { value: v })
        }
        Some(Tok::Sym("(")) => {
            let mut pts = Vec::new();
            while p.is_sym("(") {
                p.pos += 1;
                let x = p.num("a point's x")?;
                p.sym(",")?;
                let y = p.num("a point's membership")?;
                p.sym(")")?;
                if pts.len() >= 8 {
                    return Err(perr(line, "prp3 reads point lists of at most 4 points"));
                }
                pts.push((x, y));
            }
            let ys: Vec<f64> = pts.iter().map(|q| q.1).collect();
            let xs: Vec<f64> = pts.iter().map(|q| q.0).collect();
            let mf = match ys.as_slice() {
                [a, b, c] if *a == 0.0 && *b == 1.0 && *c == 0.0 => Mf::Triangle { a: xs[0], b: xs[1], c: xs[2] },
                [a, b, c, d] if *a == 0.0 && *b == 1.0 && *c == 1.0 && *d == 0.0 => {
                    Mf::Trapezoid { a: xs[0], b: xs[1], c: xs[2], d: xs[3] }
                }
                _ => {
                    return Err(perr(
                        line,
                        "point lists must be a triangle (x,0)(x,1)(x,0) or a trapezoid (x,0)(x,1)(x,1)(x,0)",
                    ))
                }
            };
            mf.validate(&item).map_err(|e| perr(line, e.to_string()))?;
            Ok(mf)
        }
        Some(Tok::Word(w)) => {
            p.pos += 1;
            let mut nums = Vec::new();
            while let Some(Tok::Num(v)) = p.peek() {
                if nums.len() >= 8 {
                    return Err(perr(line, "too many parameters"));
                }
                nums.push(*v);
                p.pos += 1;
            }
            let (ty, params) = match (w.to_ascii_lowercase().as_str(), nums.as_slice()) {
                ("gauss" | "gaussian", [m, s]) => ("gaussmf", vec![*s, *m]),
                ("gauss2", [m1, s1, m2, s2]) => ("gauss2mf", vec![*s1, *m1, *s2, *m2]),
                ("trian" | "triangle", [a, b, c]) => ("trimf", vec![*a, *b, *c]),
                ("trape" | "trapezoid", [a, b, c, d]) => ("trapmf", vec![*a, *b, *c, *d]),
                ("gbell" | "bell", [a, b, c]) => ("gbellmf", vec![*a, *b, *c]),
                ("sigm" | "sigmoid", [g, c]) => ("sigmf", vec![*g, *c]),
                ("linear", coefs) if !coefs.is_empty() => ("linear", coefs.to_vec()),
                (other, n) => {
                    return Err(perr(
                        line,
                        format!(
                            "term {name}: expected gauss m s, gauss2 m1 s1 m2 s2, trian a b c, trape a b c d, gbell a b c, sigm g c or linear …, found {other} with {} numbers",
                            n.len()
                        ),
                    ))
                }
            };
            Mf::from_params(ty, &params, &item).map_err(|e| perr(line, e.to_string()))
        }
        _ => Err(perr(
            line,
            format!("term {name}: expected a function, points or a singleton"),
        )),
    }
}

fn rule(p: &mut P, line: usize) -> Result<RuleSrc> {
    // RULE n : IF a IS [NOT] x AND|OR ... THEN o IS y [, o2 IS z | AND o2 IS z] [WITH w] ;
    match p.next("a rule number")? {
        Tok::Num(_) | Tok::Word(_) => {}
        t => return Err(perr(line, format!("expected a rule number, found {t:?}"))),
    }
    p.sym(":")?;
    p.keyword("IF")?;
    let mut ants = Vec::new();
    let mut conn: Option<bool> = None;
    loop {
        let mut not = false;
        if p.peek_word().as_deref() == Some("NOT") {
            p.pos += 1;
            not = true;
        }
        let var = p.word("an input name")?;
        p.keyword("IS")?;
        if p.peek_word().as_deref() == Some("NOT") {
            p.pos += 1;
            not = !not;
        }
        let set = p.word("a term name")?;
        if ants.len() >= MAX_VARIABLES {
            return Err(perr(line, "too many conditions"));
        }
        ants.push((var, not, set));
        match p.peek_word().as_deref() {
            Some("AND") | Some("OR") => {
                let is_and = p.peek_word().as_deref() == Some("AND");
                if conn.is_some_and(|c| c != is_and) {
                    return Err(perr(
                        p.line(),
                        "prp3 reads rules joined by AND or by OR, not both",
                    ));
                }
                conn = Some(is_and);
                p.pos += 1;
            }
            Some("THEN") => {
                p.pos += 1;
                break;
            }
            _ => return Err(perr(p.line(), "expected AND, OR or THEN")),
        }
    }
    let mut cons = Vec::new();
    let mut weight = 1.0;
    loop {
        let var = p.word("an output name")?;
        p.keyword("IS")?;
        let set = p.word("a term name")?;
        if cons.len() >= MAX_VARIABLES {
            return Err(perr(line, "too many consequents"));
        }
        cons.push((var, set));
        if p.is_sym(",") || p.peek_word().as_deref() == Some("AND") {
            p.pos += 1;
            continue;
        }
        if p.peek_word().as_deref() == Some("WITH") {
            p.pos += 1;
            weight = p.num("a weight")?;
        }
        p.sym(";")?;
        break;
    }
    Ok((line, ants, conn.unwrap_or(true), cons, weight))
}

/// Read FCL text into a validated system.
pub fn read(text: &str) -> Result<Fis> {
    Fis::new(parse(text)?)
}

fn num(x: f64) -> String {
    format!("{x:?}")
}

fn term_text(mf: &Mf) -> String {
    match mf {
        Mf::Gaussian { sigma, mean } => format!("gauss {} {}", num(*mean), num(*sigma)),
        Mf::Gauss2 {
            sigma1,
            mean1,
            sigma2,
            mean2,
        } => {
            format!(
                "gauss2 {} {} {} {}",
                num(*mean1),
                num(*sigma1),
                num(*mean2),
                num(*sigma2)
            )
        }
        Mf::Triangle { a, b, c } => format!("trian {} {} {}", num(*a), num(*b), num(*c)),
        Mf::Trapezoid { a, b, c, d } => {
            format!("trape {} {} {} {}", num(*a), num(*b), num(*c), num(*d))
        }
        Mf::Bell { a, b, c } => format!("gbell {} {} {}", num(*a), num(*b), num(*c)),
        Mf::Sigmoid { a, c } => format!("sigm {} {}", num(*a), num(*c)),
        Mf::Constant { value } => num(*value),
        Mf::Linear { coefs } => format!(
            "linear {}",
            coefs.iter().map(|c| num(*c)).collect::<Vec<_>>().join(" ")
        ),
    }
}

/// Write `fis` as FCL. A Sugeno system's `WtSum` and negated-free OR/AND mixtures are not
/// expressible; everything prp3 builds from `.fis` files otherwise round-trips.
pub fn write(fis: &Fis) -> Result<String> {
    let s = fis.spec();
    if s.defuzz == Defuzz::WtSum {
        return Err(Error::invalid(
            "defuzz",
            "wtsum",
            "a method FCL can express (not wtsum)",
        ));
    }
    let ident = |n: &str| -> Result<String> {
        let ok = !n.is_empty()
            && n.chars().all(|c| c.is_alphanumeric() || c == '_')
            && !n.chars().next().is_some_and(|c| c.is_ascii_digit())
            && !matches!(
                n.to_ascii_uppercase().as_str(),
                "IS" | "NOT" | "AND" | "OR" | "THEN" | "WITH" | "IF" | "RULE" | "TERM"
            );
        if ok {
            Ok(n.to_string())
        } else {
            Err(Error::invalid(
                "name",
                format!("{n:?}"),
                "an FCL identifier (letters, digits, _)",
            ))
        }
    };
    let mut o = String::new();
    o += &format!(
        "FUNCTION_BLOCK {}\n",
        ident(&s.name).unwrap_or_else(|_| "fis".into())
    );
    o += &format!(
        "(* prp3: resolution = {}; out_of_range = {} *)\n\n",
        match s.resolution {
            Resolution::Exact => "exact".to_string(),
            Resolution::Points(n) => n.to_string(),
        },
        match s.out_of_range {
            OutOfRange::Saturate => "saturate",
            OutOfRange::Raw => "raw",
        }
    );
    o += "VAR_INPUT\n";
    for v in &s.inputs {
        o += &format!("    {} : REAL;\n", ident(&v.name)?);
    }
    o += "END_VAR\n\nVAR_OUTPUT\n";
    for v in &s.outputs {
        o += &format!("    {} : REAL;\n", ident(&v.name)?);
    }
    o += "END_VAR\n\n";
    let method = match s.defuzz {
        Defuzz::Centroid => "COG",
        Defuzz::Bisector => "COA",
        Defuzz::Som => "LM",
        Defuzz::Lom => "RM",
        Defuzz::Mom => "MM",
        Defuzz::WtAver | Defuzz::WtSum => "COGS",
    };
    for (kw, vars) in [("FUZZIFY", &s.inputs), ("DEFUZZIFY", &s.outputs)] {
        for v in vars {
            o += &format!(
                "{kw} {}\n    RANGE := ({} .. {});\n",
                v.name,
                num(v.range[0]),
                num(v.range[1])
            );
            for t in &v.terms {
                o += &format!("    TERM {} := {};\n", ident(&t.name)?, term_text(&t.mf));
            }
            if kw == "DEFUZZIFY" {
                o += &format!(
                    "    METHOD : {method};\n    DEFAULT := {};\n",
                    num(0.5 * (v.range[0] + v.range[1]))
                );
            }
            o += &format!("END_{kw}\n\n");
        }
    }
    o += "RULEBLOCK rules\n";
    o += &format!(
        "    AND : {};\n",
        if s.and_method == AndMethod::Prod {
            "PROD"
        } else {
            "MIN"
        }
    );
    o += &format!(
        "    OR : {};\n",
        if s.or_method == OrMethod::ProbOr {
            "ASUM"
        } else {
            "MAX"
        }
    );
    o += &format!(
        "    ACT : {};\n",
        if s.implication == Implication::Prod {
            "PROD"
        } else {
            "MIN"
        }
    );
    o += &format!(
        "    ACCU : {};\n",
        match s.aggregation {
            Aggregation::Max => "MAX",
            Aggregation::Sum => "BSUM",
            Aggregation::ProbOr => "ASUM",
        }
    );
    for (n, r) in s.rules.iter().enumerate() {
        let conds: Vec<String> = r
            .antecedent
            .iter()
            .enumerate()
            .filter(|(_, &k)| k != 0)
            .map(|(i, &k)| {
                let v = &s.inputs[i];
                let t = &v.terms[k.unsigned_abs() as usize - 1].name;
                format!("{} IS {}{}", v.name, if k < 0 { "NOT " } else { "" }, t)
            })
            .collect();
        let outs: Vec<String> = r
            .consequent
            .iter()
            .enumerate()
            .filter(|(_, &k)| k > 0)
            .map(|(j, &k)| {
                format!(
                    "{} IS {}",
                    s.outputs[j].name,
                    s.outputs[j].terms[k as usize - 1].name
                )
            })
            .collect();
        if conds.is_empty() || outs.is_empty() {
            return Err(Error::invalid(
                format!("rule {}", n + 1),
                "no condition or no conclusion",
                "at least one of each for FCL",
            ));
        }
        let joined = conds.join(if r.and { " AND " } else { " OR " });
        let w = if r.weight != 1.0 {
            format!(" WITH {}", num(r.weight))
        } else {
            String::new()
        };
        o += &format!(
            "    RULE {} : IF {} THEN {}{};\n",
            n + 1,
            joined,
            outs.join(", "),
            w
        );
    }
    o += "END_RULEBLOCK\n\nEND_FUNCTION_BLOCK\n";
    Ok(o)
}
