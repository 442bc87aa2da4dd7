//! IEC 61131-7 Fuzzy Control Language (FCL) in three dialects ([`Dialect`]): the
//! standard's point lists and singletons, jFuzzyLogic's function terms (`trian`, `trape`,
//! `gauss mean σ`, `gauss2`, `gbell a b c`, `sigm gain centre`, `dsigm`), and fuzzylite's
//! (its class names in its parameter orders, `ACCU` inside `DEFUZZIFY`, `DEFAULT := nan`,
//! `LOCK`, rules with or without `;`). How a file's dialect is told: `docs/fuzzy-files.md`.
//!
//! Methods: `COG` centroid, `COA` bisector, `LM` / `RM` / `MM` smallest / largest / mean
//! of maximum, `COGS` / `COGSS` a Sugeno weighted average / sum. prp3's own options ride in
//! a comment `// prp3: resolution = exact; out_of_range = saturate` (or `(* prp3: … *)`). The reader is a
//! bounded tokenizer and a recursive-descent parser: errors carry the line and what was
//! expected, nothing panics, every list is capped before it grows.

use super::fll::{fuzzylite_term, fuzzylite_term_text};
use super::methods::MethodNames;
use super::mf::{Mf, MAX_SET_POINTS};
use super::system::{
    Aggregation, AndMethod, Defuzz, Fis, FisSpec, Implication, Kind, NoRuleFired, OrMethod,
    OutOfRange, Resolution, Rule, Term, Variable, MAX_RULES, MAX_TERMS, MAX_VARIABLES,
};
pub use super::text::Dialect;
use super::text::{capped, num, perr, ReadOptions};
use crate::{Error, Result};

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Word(String),
    Num(f64),
    Sym(&'static str),
}

/// Most tokens of one file (a cap on the lexer's list).
const MAX_TOKENS: usize = 4_000_000;

/// Tokens with their lines.
type Tokens = Vec<(Tok, usize)>;
/// `prp3:` comments with their lines.
type Options = Vec<(usize, String)>;

/// Tokens with their lines, and the `prp3:` comments.
fn lex(text: &str) -> Result<(Tokens, Options)> {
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
            while j + 1 < b.len() && !(b[j] == '*' && b[j + 1] == ')') {
                if b[j] == '\n' {
                    line += 1;
                }
                j += 1;
            }
            if j + 1 >= b.len() {
                return Err(perr(start_line, "unterminated comment: expected '*)'"));
            }
            let body: String = b[i + 2..j].iter().collect();
            if let Some(rest) = body.trim().strip_prefix("prp3:") {
                options.push((start_line, rest.to_string()));
            }
            i = j + 2;
        } else if (c == '/' && b.get(i + 1) == Some(&'/')) || c == '#' {
            let start = i;
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
            let body: String = b[start..i].iter().collect();
            let body = body.trim_start_matches(['/', '#']).trim();
            if let Some(rest) = body.strip_prefix("prp3:") {
                options.push((line, rest.to_string()));
            }
        } else if c.is_ascii_digit()
            || (c == '.' && b.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
            || ((c == '-' || c == '+')
                && b.get(i + 1)
                    .is_some_and(|d| d.is_ascii_digit() || *d == '.'))
        {
            let mut j = i + 1;
            while j < b.len() {
                let (d, prev) = (b[j], b[j - 1]);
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
            // Identifiers may hold inner hyphens (fuzzylite's `simple-dimmer`).
            let mut j = i;
            while j < b.len()
                && (b[j].is_alphanumeric()
                    || b[j] == '_'
                    || (b[j] == '-' && b.get(j + 1).is_some_and(|d| d.is_alphanumeric())))
            {
                j += 1;
            }
            toks.push((Tok::Word(b[i..j].iter().collect()), line));
            i = j;
        } else {
            let two: String = b[i..(i + 2).min(b.len())].iter().collect();
            if let Some(s) = [":=", ".."].into_iter().find(|s| *s == two) {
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
                '|' => "|",
                _ => return Err(perr(line, format!("unexpected character {c:?}"))),
            };
            toks.push((Tok::Sym(s), line));
            i += 1;
        }
        if toks.len() > MAX_TOKENS {
            return Err(perr(
                line,
                format!("more than {MAX_TOKENS} tokens (the cap)"),
            ));
        }
    }
    Ok((toks, options))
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
    fn at_end(&self) -> bool {
        self.pos >= self.toks.len()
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
            t => Err(perr(line, format!("expected {what}, found {}", show(&t)))),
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
            t => Err(perr(line, format!("expected '{s}', found {}", show(&t)))),
        }
    }
    fn num(&mut self, what: &str) -> Result<f64> {
        let line = self.line();
        match self.next(what)? {
            Tok::Num(v) => Ok(v),
            t => Err(perr(
                line,
                format!("expected a number for {what}, found {}", show(&t)),
            )),
        }
    }
    fn is_sym(&self, s: &str) -> bool {
        matches!(self.peek(), Some(Tok::Sym(x)) if *x == s)
    }
    /// Skip an optional `;`.
    fn semi(&mut self) {
        if self.is_sym(";") {
            self.pos += 1;
        }
    }
}

fn show(t: &Tok) -> String {
    match t {
        Tok::Word(w) => w.clone(),
        Tok::Num(v) => v.to_string(),
        Tok::Sym(s) => format!("'{s}'"),
    }
}

/// A parsed rule before names are resolved.
#[derive(Debug, Clone)]
pub(crate) struct RuleSrc {
    line: usize,
    /// (input, NOT, set); set `None` for fuzzylite's `any`.
    ants: Vec<(String, bool, Option<String>)>,
    and: bool,
    cons: Vec<(String, String)>,
    weight: f64,
}

/// A term as the file gave it, before the dialect is known.
struct TermSrc {
    line: usize,
    name: String,
    /// A function word and its numbers, a point list, or a singleton.
    shape: Shape,
}

enum Shape {
    Function(String, Vec<f64>),
    Points(Vec<[f64; 2]>),
    Singleton(f64),
}

struct VarDraft {
    name: String,
    line: usize,
    range: Option<[f64; 2]>,
    terms: Vec<TermSrc>,
    method: Option<(usize, Defuzz)>,
    default: Option<NoRuleFired>,
    accu: Option<(usize, Aggregation)>,
}

impl VarDraft {
    fn new(name: String, line: usize) -> VarDraft {
        VarDraft {
            name,
            line,
            range: None,
            terms: Vec::new(),
            method: None,
            default: None,
            accu: None,
        }
    }
}

#[derive(Default)]
struct Methods {
    and: Option<AndMethod>,
    or: Option<OrMethod>,
    act: Option<Implication>,
    accu: Option<(usize, Aggregation)>,
    /// Where fuzzylite puts it: inside `DEFUZZIFY`.
    accu_in_defuzzify: bool,
    rules_without_semicolon: bool,
}

/// Parse FCL text (dialect told from the file).
pub fn parse(text: &str) -> Result<FisSpec> {
    parse_with(text, Dialect::Auto)
}

/// Parse FCL text in `dialect`.
pub fn parse_with(text: &str, dialect: Dialect) -> Result<FisSpec> {
    let text = super::text::checked(text)?;
    let (toks, options) = lex(text)?;
    let mut p = P { toks, pos: 0 };
    p.keyword("FUNCTION_BLOCK")?;
    let name = match p.peek() {
        Some(Tok::Word(w)) if !is_section(w) => p.word("name")?,
        _ => "fis".into(),
    };
    let (mut inputs, mut outputs) = (Vec::<VarDraft>::new(), Vec::<VarDraft>::new());
    let mut rules = Vec::<RuleSrc>::new();
    let mut m = Methods::default();
    loop {
        let line = p.line();
        let kw = p
            .peek_word()
            .ok_or_else(|| perr(line, "expected a section or END_FUNCTION_BLOCK"))?;
        p.pos += 1;
        match kw.as_str() {
            "END_FUNCTION_BLOCK" => break,
            "VAR_INPUT" => declare(&mut p, &mut inputs, &outputs)?,
            "VAR_OUTPUT" => declare(&mut p, &mut outputs, &inputs)?,
            "FUZZIFY" => block(&mut p, &mut inputs, "FUZZIFY", &mut m)?,
            "DEFUZZIFY" => block(&mut p, &mut outputs, "DEFUZZIFY", &mut m)?,
            "RULEBLOCK" => ruleblock(&mut p, &mut rules, &mut m)?,
            other => {
                return Err(perr(
                    line,
                    format!("expected VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY, RULEBLOCK or END_FUNCTION_BLOCK, found {other}"),
                ))
            }
        }
    }
    let dialect = match dialect {
        Dialect::Auto => detect(&inputs, &outputs, &m)?,
        d => d,
    };
    finish(name, inputs, outputs, rules, m, dialect, &options)
}

fn is_section(w: &str) -> bool {
    matches!(
        w.to_ascii_uppercase().as_str(),
        "VAR_INPUT" | "VAR_OUTPUT" | "FUZZIFY" | "DEFUZZIFY" | "RULEBLOCK" | "END_FUNCTION_BLOCK"
    )
}

/// `VAR_INPUT`/`VAR_OUTPUT` … `END_VAR`: `name : REAL [:= value];`.
fn declare(p: &mut P, list: &mut Vec<VarDraft>, other: &[VarDraft]) -> Result<()> {
    while p.peek_word().as_deref() != Some("END_VAR") {
        let line = p.line();
        let n = p.word("a variable name or END_VAR")?;
        p.sym(":")?;
        p.word("a type (REAL)")?;
        if p.is_sym(":=") {
            p.pos += 1;
            p.num("an initial value")?;
        }
        p.sym(";")?;
        if list.iter().chain(other).any(|v| v.name == n) {
            return Err(perr(line, format!("variable {n} is declared twice")));
        }
        capped(line, "variables", list.len() + 1, MAX_VARIABLES)?;
        list.push(VarDraft::new(n, line));
    }
    p.pos += 1;
    Ok(())
}

/// `FUZZIFY`/`DEFUZZIFY name` … `END_…`.
fn block(p: &mut P, list: &mut [VarDraft], kw: &str, m: &mut Methods) -> Result<()> {
    let vline = p.line();
    let n = p.word("a variable name")?;
    let side = if kw == "FUZZIFY" { "INPUT" } else { "OUTPUT" };
    let v = list.iter_mut().find(|v| v.name == n).ok_or_else(|| {
        perr(
            vline,
            format!("{kw} {n}: the variable is not declared in VAR_{side}"),
        )
    })?;
    let end = format!("END_{kw}");
    let out = kw == "DEFUZZIFY";
    loop {
        let line = p.line();
        let expected = || format!("expected TERM, RANGE, METHOD, DEFAULT, ACCU, LOCK or {end}");
        let w = p.peek_word().ok_or_else(|| perr(line, expected()))?;
        p.pos += 1;
        match w.as_str() {
            _ if w == end => return Ok(()),
            "RANGE" => {
                p.sym(":=")?;
                p.sym("(")?;
                let a = p.num("the range's minimum")?;
                p.sym("..")?;
                let b = p.num("the range's maximum")?;
                p.sym(")")?;
                p.sym(";")?;
                v.range = Some([a, b]);
            }
            "TERM" => {
                let tline = p.line();
                let t = p.word("a term name")?;
                p.sym(":=")?;
                let shape = term(p)?;
                p.semi();
                if v.terms.iter().any(|u| u.name == t) {
                    return Err(perr(tline, format!("{n} has two terms named {t:?}")));
                }
                capped(
                    tline,
                    &format!("terms of {n}"),
                    v.terms.len() + 1,
                    MAX_TERMS,
                )?;
                v.terms.push(TermSrc {
                    line: tline,
                    name: t,
                    shape,
                });
            }
            "METHOD" if out => {
                p.sym(":")?;
                let mline = p.line();
                let code = p.word("a method")?;
                let d = Defuzz::from_fcl(&code).ok_or_else(|| {
                    perr(
                        mline,
                        format!(
                            "METHOD {code} is not supported: one of {}",
                            Defuzz::fcl_names()
                        ),
                    )
                })?;
                v.method = Some((mline, d));
                p.semi();
            }
            "DEFAULT" if out => {
                p.sym(":=")?;
                v.default = Some(default_value(p)?);
                p.semi();
            }
            "ACCU" if out => {
                let a = accu(p)?;
                v.accu = Some((line, a));
                m.accu_in_defuzzify = true;
            }
            "LOCK" => {
                // fuzzylite's LOCK : PREVIOUS | RANGE: no memory in prp3; ranges as its policy.
                p.sym(":")?;
                while !p.at_end() && !p.is_sym(";") && p.peek_word().is_some_and(|w| w != end) {
                    p.pos += 1;
                    if p.is_sym(",") || p.is_sym("|") {
                        p.pos += 1;
                    }
                }
                p.semi();
            }
            other => return Err(perr(line, format!("{}, found {other}", expected()))),
        }
    }
}

/// `DEFAULT := value [| NC]`, `nan`, or `NC`.
fn default_value(p: &mut P) -> Result<NoRuleFired> {
    let line = p.line();
    let d = match p.next("a default value")? {
        Tok::Num(v) => NoRuleFired::Value(v),
        Tok::Word(w) if w.eq_ignore_ascii_case("nan") => NoRuleFired::Nan,
        // IEC's "no change" needs memory: read as MATLAB's middle (docs/fuzzy-files.md).
        Tok::Word(w) if w.eq_ignore_ascii_case("nc") => NoRuleFired::Middle,
        t => {
            return Err(perr(
                line,
                format!(
                    "expected a default value (a number, nan or NC), found {}",
                    show(&t)
                ),
            ))
        }
    };
    if p.is_sym("|") {
        p.pos += 1;
        p.keyword("NC")?;
    }
    Ok(d)
}

fn accu(p: &mut P) -> Result<Aggregation> {
    p.sym(":")?;
    let line = p.line();
    let code = p.word("an accumulation method")?;
    p.semi();
    Aggregation::from_fcl(&code).ok_or_else(|| {
        perr(
            line,
            format!(
                "ACCU {code} is not supported: one of {}",
                Aggregation::fcl_names()
            ),
        )
    })
}

/// A term's right-hand side: a singleton, a point list, or a function word and numbers.
fn term(p: &mut P) -> Result<Shape> {
    let line = p.line();
    match p.peek().cloned() {
        Some(Tok::Num(v)) => {
            p.pos += 1;
            Ok(Shape::Singleton(v))
        }
        Some(Tok::Sym("(")) => {
            let mut pts = Vec::new();
            while p.is_sym("(") {
                p.pos += 1;
                let x = p.num("a point's x")?;
                p.sym(",")?;
                let y = p.num("a point's membership")?;
                p.sym(")")?;
                capped(line, "points of a term", pts.len() + 1, MAX_SET_POINTS)?;
                pts.push([x, y]);
            }
            Ok(Shape::Points(pts))
        }
        Some(Tok::Word(w)) => {
            p.pos += 1;
            let mut nums = Vec::new();
            while let Some(Tok::Num(v)) = p.peek() {
                capped(
                    line,
                    "parameters of a term",
                    nums.len() + 1,
                    2 * MAX_SET_POINTS,
                )?;
                nums.push(*v);
                p.pos += 1;
            }
            Ok(Shape::Function(w, nums))
        }
        _ => Err(perr(line, "expected a function, points or a singleton")),
    }
}

fn ruleblock(p: &mut P, rules: &mut Vec<RuleSrc>, m: &mut Methods) -> Result<()> {
    if let Some(Tok::Word(w)) = p.peek() {
        let up = w.to_ascii_uppercase();
        if !matches!(
            up.as_str(),
            "AND" | "OR" | "ACT" | "ACCU" | "RULE" | "END_RULEBLOCK"
        ) {
            p.pos += 1;
        }
    }
    loop {
        let line = p.line();
        let expected = "expected AND, OR, ACT, ACCU, RULE or END_RULEBLOCK";
        let w = p.peek_word().ok_or_else(|| perr(line, expected))?;
        p.pos += 1;
        match w.as_str() {
            "END_RULEBLOCK" => return Ok(()),
            "AND" => m.and = op(p, &w)?,
            "OR" => m.or = op(p, &w)?,
            "ACT" => m.act = op(p, &w)?,
            "ACCU" => m.accu = Some((line, accu(p)?)),
            "RULE" => {
                capped(line, "rules", rules.len() + 1, MAX_RULES)?;
                match p.next("a rule number")? {
                    Tok::Num(_) | Tok::Word(_) => {}
                    t => {
                        return Err(perr(
                            line,
                            format!("expected a rule number, found {}", show(&t)),
                        ))
                    }
                }
                p.sym(":")?;
                let r = rule(p, line)?;
                if p.is_sym(";") {
                    p.pos += 1;
                } else {
                    m.rules_without_semicolon = true;
                }
                rules.push(r);
            }
            other => return Err(perr(line, format!("{expected}, found {other}"))),
        }
    }
}

/// `AND : MIN;`, … (`NONE`: the default stays).
fn op<T: MethodNames>(p: &mut P, kw: &str) -> Result<Option<T>> {
    p.sym(":")?;
    let l = p.line();
    let code = p.word("a method")?;
    p.semi();
    if code.eq_ignore_ascii_case("NONE") {
        return Ok(None);
    }
    T::from_fcl(&code).map(Some).ok_or_else(|| {
        perr(
            l,
            format!(
                "{kw} {code} is not supported: one of NONE, {}",
                T::fcl_names()
            ),
        )
    })
}

/// `IF a IS [NOT] x AND|OR … THEN o IS y [, | AND o2 IS z] [WITH w]` (no `;`).
fn rule(p: &mut P, line: usize) -> Result<RuleSrc> {
    p.keyword("IF")?;
    let mut ants = Vec::new();
    let mut conn: Option<bool> = None;
    loop {
        while p.is_sym("(") || p.is_sym(")") {
            p.pos += 1;
        }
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
        let set = match set.to_ascii_lowercase().as_str() {
            "any"
                if !matches!(p.peek(), Some(Tok::Word(_)))
                    || matches!(p.peek_word().as_deref(), Some("AND" | "OR" | "THEN")) =>
            {
                None
            }
            "very" | "somewhat" | "extremely" | "seldom" => {
                return Err(perr(
                    line,
                    format!("hedge {set}: prp3 reads NOT and any only"),
                ))
            }
            _ => Some(set),
        };
        capped(line, "conditions of a rule", ants.len() + 1, MAX_VARIABLES)?;
        ants.push((var, not, set));
        while p.is_sym(")") {
            p.pos += 1;
        }
        match p.peek_word().as_deref() {
            Some(c @ ("AND" | "OR")) => {
                let is_and = c == "AND";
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
        capped(line, "conclusions of a rule", cons.len() + 1, MAX_VARIABLES)?;
        cons.push((var, set));
        if p.is_sym(",") || p.peek_word().as_deref() == Some("AND") {
            p.pos += 1;
            continue;
        }
        if p.peek_word().as_deref() == Some("WITH") {
            p.pos += 1;
            weight = p.num("a weight")?;
        }
        break;
    }
    let and = conn.unwrap_or(true);
    if !and && ants.iter().any(|a| a.2.is_none()) {
        return Err(perr(
            line,
            "'any' in an OR rule (it would always fire fully)",
        ));
    }
    Ok(RuleSrc {
        line,
        ants,
        and,
        cons,
        weight,
    })
}

/// One rule in fuzzylite's rule language (FLL's `rule:` lines), on line `ln`.
pub(crate) fn rule_text(ln: usize, text: &str) -> Result<RuleSrc> {
    let (toks, _) = lex(text).map_err(|e| relined(e, ln))?;
    let toks = toks.into_iter().map(|(t, _)| (t, ln)).collect();
    let mut p = P { toks, pos: 0 };
    let r = rule(&mut p, ln)?;
    p.semi();
    if !p.at_end() {
        return Err(perr(
            ln,
            format!("unexpected {} after the rule", show(&p.toks[p.pos].0)),
        ));
    }
    Ok(r)
}

fn relined(e: Error, ln: usize) -> Error {
    match e {
        Error::Parse { message, .. } => perr(ln, message),
        e => e,
    }
}

/// The dialect a file is in, from its term names and where it puts things: jFuzzyLogic's
/// function words (any case) or fuzzylite's class names (as fuzzylite spells them) decide;
/// a fuzzylite name in another case whose parameter order differs between the two tools
/// (`bell`, `sigmoid`, …) decides only with fuzzylite's layout (`ACCU` in `DEFUZZIFY`,
/// `DEFAULT := nan`, rules without `;`); no function terms at all is IEC 61131-7.
fn detect(inputs: &[VarDraft], outputs: &[VarDraft], m: &Methods) -> Result<Dialect> {
    let (mut jfl, mut fl, mut unsure) = (None, None, None);
    for t in inputs.iter().chain(outputs).flat_map(|v| &v.terms) {
        if let Shape::Function(w, _) = &t.shape {
            let lw = w.to_ascii_lowercase();
            if JFL_WORDS.contains(&lw.as_str()) {
                jfl.get_or_insert(t.line);
            } else if FL_WORDS.contains(&w.as_str())
                || (FL_WORDS.iter().any(|f| f.eq_ignore_ascii_case(w))
                    && !ORDER_DIFFERS.contains(&lw.as_str()))
            {
                fl.get_or_insert(t.line);
            } else if ORDER_DIFFERS.contains(&lw.as_str()) {
                unsure.get_or_insert((t.line, w.clone()));
            }
        }
    }
    let fl_layout = m.accu_in_defuzzify
        || m.rules_without_semicolon
        || outputs.iter().any(|v| v.default == Some(NoRuleFired::Nan));
    let ask = "pass dialect=\"jfuzzylogic\" or dialect=\"fuzzylite\"";
    match (jfl, fl, unsure) {
        (Some(a), Some(b), _) => Err(perr(
            a.max(b),
            format!("the terms mix jFuzzyLogic's names (line {a}) and fuzzylite's (line {b}): {ask}"),
        )),
        (Some(_), None, None) => Ok(Dialect::JFuzzyLogic),
        (None, Some(_), None) => Ok(Dialect::Fuzzylite),
        (None, None, None) if !fl_layout => Ok(Dialect::Iec),
        (None, _, _) if fl_layout => Ok(Dialect::Fuzzylite),
        (_, _, Some((l, w))) => Err(perr(
            l,
            format!("term function {w}: its parameter order differs between jFuzzyLogic and fuzzylite and nothing else in the file tells which: {ask}"),
        )),
        (None, None, None) => Ok(Dialect::Fuzzylite),
    }
}

/// fuzzylite names (lower case) whose jFuzzyLogic-style reading has another order.
const ORDER_DIFFERS: &[&str] = &["bell", "sigmoid", "sigmoiddifference", "sigmoidproduct"];

/// jFuzzyLogic's function words.
const JFL_WORDS: &[&str] = &[
    "trian", "trape", "gauss", "gauss2", "gbell", "sigm", "dsigm",
];
/// fuzzylite's class names, as it writes them.
const FL_WORDS: &[&str] = &[
    "Triangle",
    "Trapezoid",
    "Gaussian",
    "GaussianProduct",
    "Bell",
    "Sigmoid",
    "SigmoidDifference",
    "SigmoidProduct",
    "SShape",
    "ZShape",
    "PiShape",
    "Ramp",
    "Rectangle",
    "Cosine",
    "Spike",
    "Concave",
    "Discrete",
    "Constant",
    "Linear",
    "Function",
    "Binary",
];

/// A term's membership function in `dialect`.
fn resolve_term(t: &TermSrc, dialect: Dialect) -> Result<Mf> {
    let item = format!("term {}", t.name);
    let bad = |e: Error| perr(t.line, e.to_string());
    match &t.shape {
        Shape::Singleton(v) => Ok(Mf::Constant { value: *v }),
        Shape::Points(pts) => {
            let flat: Vec<f64> = pts.iter().flat_map(|q| [q[0], q[1]]).collect();
            Mf::from_params("discrete", &flat, &item).map_err(bad)
        }
        Shape::Function(w, p) => match dialect {
            Dialect::Fuzzylite => fuzzylite_term(w, p, &t.name, t.line),
            Dialect::JFuzzyLogic => {
                let (ty, q): (&str, Vec<f64>) = match (w.to_ascii_lowercase().as_str(), p.as_slice()) {
                    ("trian" | "triangle", [a, b, c]) => ("trimf", vec![*a, *b, *c]),
                    ("trape" | "trapezoid", [a, b, c, d]) => ("trapmf", vec![*a, *b, *c, *d]),
                    ("gauss" | "gaussian", [m, s]) => ("gaussmf", vec![*s, *m]),
                    ("gauss2", [m1, s1, m2, s2]) => ("gauss2mf", vec![*s1, *m1, *s2, *m2]),
                    ("gbell" | "bell", [a, b, c]) => ("gbellmf", vec![*a, *b, *c]),
                    ("sigm" | "sigmoid", [g, c]) => ("sigmf", vec![*g, *c]),
                    ("dsigm", [g1, c1, g2, c2]) => ("dsigmf", vec![*g1, *c1, *g2, *c2]),
                    (other, n) => {
                        return Err(perr(
                            t.line,
                            format!(
                                "term {}: jFuzzyLogic's trian a b c, trape a b c d, gauss m s, gauss2 m1 s1 m2 s2, gbell a b c, sigm g c or dsigm g1 c1 g2 c2 expected, found {other} with {} numbers",
                                t.name,
                                n.len()
                            ),
                        ))
                    }
                };
                Mf::from_params(ty, &q, &item).map_err(bad)
            }
            Dialect::Iec | Dialect::Auto => Err(perr(
                t.line,
                format!("term {}: function {w} is not IEC 61131-7 (point lists and singletons): pass dialect=\"jfuzzylogic\" or \"fuzzylite\"", t.name),
            )),
        },
    }
}

/// Every output's value of a per-output setting, which prp3 holds once per system.
fn one_of<T: Copy + PartialEq + std::fmt::Debug>(
    what: &str,
    vals: impl Iterator<Item = (usize, T)>,
) -> Result<Option<T>> {
    let mut seen: Option<T> = None;
    for (l, v) in vals {
        match seen {
            Some(s) if s != v => {
                return Err(perr(
                    l,
                    format!(
                        "outputs with different {what} ({s:?}, {v:?}): prp3 has one per system"
                    ),
                ))
            }
            _ => seen = Some(v),
        }
    }
    Ok(seen)
}

#[allow(clippy::too_many_arguments)]
fn finish(
    name: String,
    inputs: Vec<VarDraft>,
    outputs: Vec<VarDraft>,
    rules: Vec<RuleSrc>,
    m: Methods,
    dialect: Dialect,
    options: &[(usize, String)],
) -> Result<FisSpec> {
    let defuzz = one_of("METHODs", outputs.iter().filter_map(|v| v.method))?;
    let singletons = !outputs.is_empty()
        && outputs.iter().flat_map(|v| &v.terms).all(|t| {
            matches!(&t.shape, Shape::Singleton(_))
                || matches!(&t.shape, Shape::Function(w, _) if w.eq_ignore_ascii_case("linear") || w.eq_ignore_ascii_case("constant"))
        });
    let sugeno = matches!(defuzz, Some(Defuzz::WtAver | Defuzz::WtSum))
        || (singletons && outputs.iter().any(|v| !v.terms.is_empty()));
    let mut spec = if sugeno {
        FisSpec::sugeno(name, vec![], vec![], vec![])
    } else {
        FisSpec::mamdani(name, vec![], vec![], vec![])
    };
    spec.defuzz = match defuzz {
        // IEC's COG over singletons is their weighted average.
        Some(Defuzz::Centroid) | None if sugeno => Defuzz::WtAver,
        Some(d) => d,
        None => spec.defuzz,
    };
    let accus = outputs.iter().filter_map(|v| v.accu).chain(m.accu);
    if let Some(a) = one_of("ACCUs", accus)? {
        spec.aggregation = a;
    }
    spec.and_method = m.and.unwrap_or(spec.and_method);
    spec.or_method = m.or.unwrap_or(spec.or_method);
    spec.implication = m.act.unwrap_or(spec.implication);
    spec.no_rule_fired = outputs
        .iter()
        .map(|v| v.default.unwrap_or(NoRuleFired::Middle))
        .collect();
    let var = |v: VarDraft| -> Result<Variable> {
        let terms = v
            .terms
            .iter()
            .map(|t| {
                Ok(Term {
                    name: t.name.clone(),
                    mf: resolve_term(t, dialect)?,
                })
            })
            .collect::<Result<Vec<Term>>>()?;
        let range = match v.range {
            Some(r) => r,
            None => estimated_range(&terms).ok_or_else(|| {
                perr(
                    v.line,
                    format!("{} has no RANGE and no set to estimate one from", v.name),
                )
            })?,
        };
        Ok(Variable {
            name: v.name,
            range,
            terms,
        })
    };
    spec.inputs = inputs.into_iter().map(var).collect::<Result<_>>()?;
    spec.outputs = outputs.into_iter().map(var).collect::<Result<_>>()?;
    prp3_options(&mut spec, options)?;
    spec.rules = resolve_rules(&spec, rules)?;
    Ok(spec)
}

/// A universe for a variable without `RANGE` (jFuzzyLogic's convention: the span of its
/// sets; a gaussian or a bell spans its centre ± 4 widths).
fn estimated_range(terms: &[Term]) -> Option<[f64; 2]> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for t in terms {
        let (a, b) = match &t.mf {
            Mf::Gaussian { sigma, mean } => (mean - 4.0 * sigma, mean + 4.0 * sigma),
            Mf::Gauss2 {
                sigma1,
                mean1,
                sigma2,
                mean2,
            } => (mean1 - 4.0 * sigma1, mean2 + 4.0 * sigma2),
            Mf::Bell { a, c, .. } => (c - 4.0 * a, c + 4.0 * a),
            Mf::Constant { value } => (*value, *value),
            Mf::Linear { .. } => continue,
            mf => {
                let xs = match mf {
                    Mf::Discrete { points } => points.iter().map(|p| p[0]).collect(),
                    Mf::Sigmoid { c, .. } => vec![*c],
                    m => m.params(),
                };
                let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                (lo, hi)
            }
        };
        lo = lo.min(a);
        hi = hi.max(b);
    }
    (lo.is_finite() && hi.is_finite()).then_some([lo, hi])
}

/// prp3's options from `prp3:` comments: `resolution = exact | N | midpoint N`,
/// `out_of_range = saturate | raw`, `no_rule_fired = middle|nan|value …` (one per output).
pub(crate) fn prp3_options(spec: &mut FisSpec, options: &[(usize, String)]) -> Result<()> {
    let max = super::system::MAX_POINTS;
    for (l, body) in options {
        for kv in body.split(';') {
            let Some((k, v)) = kv.split_once('=') else {
                continue;
            };
            let (k, v) = (k.trim(), v.trim());
            let count = |n: &str| -> Result<usize> {
                let n: usize = n.trim().parse().map_err(|_| {
                    perr(
                        *l,
                        format!("prp3 resolution must be exact, N or midpoint N, found {v:?}"),
                    )
                })?;
                capped(*l, "prp3 resolution", n, max)?;
                Ok(n)
            };
            match (k, v) {
                ("resolution", "exact") => spec.resolution = Resolution::Exact,
                ("resolution", n) => {
                    spec.resolution = match n.strip_prefix("midpoint") {
                        Some(n) => Resolution::Midpoints(count(n)?),
                        None => Resolution::Points(count(n)?),
                    }
                }
                ("out_of_range", "saturate") => spec.out_of_range = OutOfRange::Saturate,
                ("out_of_range", "raw") => spec.out_of_range = OutOfRange::Raw,
                ("no_rule_fired", list) => {
                    spec.no_rule_fired = list
                        .split_whitespace()
                        .take(MAX_VARIABLES + 1)
                        .map(|w| match w {
                            "middle" => Ok(NoRuleFired::Middle),
                            "nan" => Ok(NoRuleFired::Nan),
                            x => x
                                .parse::<f64>()
                                .ok()
                                .filter(|v| v.is_finite())
                                .map(NoRuleFired::Value)
                                .ok_or_else(|| perr(*l, format!("prp3 no_rule_fired {x:?}"))),
                        })
                        .collect::<Result<_>>()?
                }
                _ => return Err(perr(*l, format!("unknown prp3 option {k} = {v}"))),
            }
        }
    }
    Ok(())
}

/// The comment `prp3_options` reads back.
pub(crate) fn options_comment(s: &FisSpec) -> String {
    let res = match s.resolution {
        Resolution::Exact => "exact".to_string(),
        Resolution::Points(n) => n.to_string(),
        Resolution::Midpoints(n) => format!("midpoint {n}"),
    };
    let oor = match s.out_of_range {
        OutOfRange::Saturate => "saturate",
        OutOfRange::Raw => "raw",
    };
    let d: Vec<String> = s
        .no_rule_fired
        .iter()
        .map(|d| match d {
            NoRuleFired::Middle => "middle".into(),
            NoRuleFired::Nan => "nan".into(),
            NoRuleFired::Value(v) => num(*v),
        })
        .collect();
    let mut c = format!("prp3: resolution = {res}; out_of_range = {oor}");
    if !d.is_empty() {
        c += &format!("; no_rule_fired = {}", d.join(" "));
    }
    c
}

/// Rules with names resolved to MATLAB's numbering.
pub(crate) fn resolve_rules(spec: &FisSpec, rules: Vec<RuleSrc>) -> Result<Vec<Rule>> {
    let mut out = Vec::with_capacity(rules.len());
    for r in rules {
        let line = r.line;
        let mut antecedent = vec![0; spec.inputs.len()];
        let mut seen = vec![false; spec.inputs.len()];
        for (var, not, set) in r.ants {
            let i = spec
                .inputs
                .iter()
                .position(|v| v.name == var)
                .ok_or_else(|| perr(line, format!("unknown input {var}")))?;
            if seen[i] {
                return Err(perr(
                    line,
                    format!("input {var} appears twice (prp3 reads one condition per input)"),
                ));
            }
            seen[i] = true;
            let Some(set) = set else { continue };
            let k = Fis::term_index(&spec.inputs[i], &set)
                .ok_or_else(|| perr(line, format!("unknown term {set} of input {var}")))?;
            antecedent[i] = if not { -k } else { k };
        }
        let mut consequent = vec![0; spec.outputs.len()];
        for (var, set) in r.cons {
            let j = spec
                .outputs
                .iter()
                .position(|v| v.name == var)
                .ok_or_else(|| perr(line, format!("unknown output {var}")))?;
            consequent[j] = Fis::term_index(&spec.outputs[j], &set)
                .ok_or_else(|| perr(line, format!("unknown term {set} of output {var}")))?;
        }
        out.push(Rule {
            antecedent,
            consequent,
            weight: r.weight,
            and: r.and,
        });
    }
    Ok(out)
}

/// Read FCL text into a validated system, its dialect told from the file.
pub fn read(text: &str) -> Result<Fis> {
    read_with(text, &ReadOptions::default())
}

/// [`read`] with options (dialect, no-rule-fired override).
pub fn read_with(text: &str, opts: &ReadOptions) -> Result<Fis> {
    super::text::read(text, super::text::Format::Fcl, opts)
}

/// A system's name as FCL and FLL hold it (identifiers with inner hyphens), else `fis`.
pub(crate) fn block_name(n: &str) -> String {
    let plain: String = n.replace('-', "_");
    let inner = !n.starts_with('-') && !n.ends_with('-') && !n.contains("--");
    if inner && identifier(&plain).is_ok() {
        n.to_string()
    } else {
        "fis".into()
    }
}

/// `n` as an identifier FCL and FLL read back.
pub(crate) fn identifier(n: &str) -> Result<String> {
    let ok = !n.is_empty()
        && n.chars().all(|c| c.is_alphanumeric() || c == '_')
        && !n.chars().next().is_some_and(|c| c.is_ascii_digit())
        && !matches!(
            n.to_ascii_uppercase().as_str(),
            "IS" | "NOT" | "AND" | "OR" | "THEN" | "WITH" | "IF" | "RULE" | "TERM" | "ANY" | "NAN"
        );
    if ok {
        Ok(n.to_string())
    } else {
        Err(Error::invalid(
            "name",
            format!("{n:?}"),
            "an identifier (letters, digits, _) for FCL and FLL",
        ))
    }
}

/// Rule `n` as a sentence, keywords in upper case (FCL) or lower case (FLL).
pub(crate) fn rule_sentence(s: &FisSpec, n: usize, r: &Rule, upper: bool) -> Result<String> {
    let kw = |w: &str| {
        if upper {
            w.to_ascii_uppercase()
        } else {
            w.to_string()
        }
    };
    let (kw_if, kw_is, kw_then, kw_with) = (kw("if"), kw("is"), kw("then"), kw("with"));
    let (kw_not, kw_and, kw_or, kw_any) = (kw("not "), kw(" and "), kw(" or "), kw("any"));
    let conds: Vec<String> = r
        .antecedent
        .iter()
        .enumerate()
        .filter(|(_, &k)| k != 0)
        .map(|(i, &k)| {
            let v = &s.inputs[i];
            let t = &v.terms[k.unsigned_abs() as usize - 1].name;
            format!(
                "{} {kw_is} {}{t}",
                v.name,
                if k < 0 { kw_not.as_str() } else { "" }
            )
        })
        .collect();
    let outs: Vec<String> = r
        .consequent
        .iter()
        .enumerate()
        .filter(|(_, &k)| k > 0)
        .map(|(j, &k)| {
            let v = &s.outputs[j];
            format!("{} {kw_is} {}", v.name, v.terms[k as usize - 1].name)
        })
        .collect();
    let conds = match (conds.is_empty(), r.and, s.inputs.first()) {
        // An AND of no condition always fires: fuzzylite's `any`.
        (true, true, Some(v)) => vec![format!("{} {kw_is} {kw_any}", v.name)],
        (false, _, _) => conds,
        _ => {
            return Err(Error::invalid(
                format!("rule {}", n + 1),
                "an OR of no condition",
                "at least one condition for FCL and FLL",
            ))
        }
    };
    if outs.is_empty() {
        return Err(Error::invalid(
            format!("rule {}", n + 1),
            "no conclusion",
            "at least one conclusion for FCL and FLL",
        ));
    }
    let joined = conds.join(if r.and {
        kw_and.as_str()
    } else {
        kw_or.as_str()
    });
    let w = if r.weight != 1.0 {
        format!(" {kw_with} {}", num(r.weight))
    } else {
        String::new()
    };
    Ok(format!(
        "{kw_if} {joined} {kw_then} {}{w}",
        outs.join(&kw_and)
    ))
}

/// Write `fis` as FCL in fuzzylite's dialect (the one that can hold every prp3 set), laid
/// out as IEC 61131-7 (`ACCU` in the rule block, rules ending in `;`), which fuzzylite
/// also reads. Not expressible: names that are not identifiers, an OR rule of no
/// condition, a rule of no conclusion.
pub fn write(fis: &Fis) -> Result<String> {
    let s = fis.spec();
    // A `//` comment: fuzzylite's reader refuses `(* *)` before the block.
    let mut o = format!("// {}\n", options_comment(s));
    o += &format!("FUNCTION_BLOCK {}\n\nVAR_INPUT\n", block_name(&s.name));
    for v in &s.inputs {
        o += &format!("    {} : REAL;\n", identifier(&v.name)?);
    }
    o += "END_VAR\n\nVAR_OUTPUT\n";
    for v in &s.outputs {
        o += &format!("    {} : REAL;\n", identifier(&v.name)?);
    }
    o += "END_VAR\n\n";
    for (kw, vars) in [("FUZZIFY", &s.inputs), ("DEFUZZIFY", &s.outputs)] {
        for (j, v) in vars.iter().enumerate() {
            o += &format!(
                "{kw} {}\n    RANGE := ({} .. {});\n",
                v.name,
                num(v.range[0]),
                num(v.range[1])
            );
            for t in &v.terms {
                let text = match &t.mf {
                    Mf::Discrete { points } => points
                        .iter()
                        .map(|p| format!("({}, {})", num(p[0]), num(p[1])))
                        .collect::<Vec<_>>()
                        .join(" "),
                    Mf::Constant { value } => num(*value),
                    mf => {
                        let (class, p) = fuzzylite_term_text(mf);
                        let p: Vec<String> = p.iter().map(|&x| num(x)).collect();
                        format!("{class} {}", p.join(" "))
                    }
                };
                o += &format!("    TERM {} := {text};\n", identifier(&t.name)?);
            }
            if kw == "DEFUZZIFY" {
                o += &format!(
                    "    METHOD : {};\n    DEFAULT := {};\n",
                    s.defuzz.fcl(),
                    num(fis.no_rule_value(j))
                );
            }
            o += &format!("END_{kw}\n\n");
        }
    }
    o += "RULEBLOCK rules\n";
    o += &format!(
        "    AND : {};\n    OR : {};\n    ACT : {};\n",
        s.and_method.fcl(),
        s.or_method.fcl(),
        s.implication.fcl()
    );
    if s.kind == Kind::Mamdani {
        o += &format!("    ACCU : {};\n", s.aggregation.fcl());
    }
    for (n, r) in s.rules.iter().enumerate() {
        let text = rule_sentence(s, n, r, true)?;
        o += &format!("    RULE {} : {};\n", n + 1, text);
    }
    o += "END_RULEBLOCK\n\nEND_FUNCTION_BLOCK\n";
    Ok(o)
}
