//! What the three file readers (`.fis`, FCL, FLL) share: the size cap, the byte-order
//! mark, the reading options (dialect, no-rule-fired override), number formatting, and
//! the format chosen by extension or content.

use super::system::{Fis, NoRuleFired};
use crate::{Error, Result};

/// Largest file the readers accept.
pub const MAX_FILE_BYTES: usize = 16 << 20;

/// The FCL dialect: where two tools give one keyword different parameter orders
/// (`TERM t := Bell …`, `sigm`/`Sigmoid`), which one a file follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Dialect {
    /// Read it from the file (see `docs/fuzzy-files.md`, "How the dialect is told").
    #[default]
    Auto,
    /// IEC 61131-7 as written: point lists and singletons only.
    Iec,
    /// jFuzzyLogic's function terms: `gbell a b c`, `sigm gain centre`, `gauss mean σ`.
    JFuzzyLogic,
    /// fuzzylite's capitalised terms in its orders: `Bell centre width slope`,
    /// `Sigmoid inflection slope`, `Gaussian mean σ`.
    Fuzzylite,
}

impl Dialect {
    /// From `"auto"`, `"iec"`, `"jfuzzylogic"` or `"fuzzylite"`.
    pub fn from_name(name: &str) -> Result<Dialect> {
        match name.to_ascii_lowercase().as_str() {
            "auto" => Ok(Dialect::Auto),
            "iec" | "iec61131-7" | "strict" => Ok(Dialect::Iec),
            "jfuzzylogic" | "jfl" => Ok(Dialect::JFuzzyLogic),
            "fuzzylite" | "fl" => Ok(Dialect::Fuzzylite),
            _ => Err(Error::invalid(
                "dialect",
                format!("{name:?}"),
                "\"auto\", \"iec\", \"jfuzzylogic\" or \"fuzzylite\"",
            )),
        }
    }

    /// The name `from_name` reads.
    pub fn name(self) -> &'static str {
        match self {
            Dialect::Auto => "auto",
            Dialect::Iec => "iec",
            Dialect::JFuzzyLogic => "jfuzzylogic",
            Dialect::Fuzzylite => "fuzzylite",
        }
    }
}

/// How to read a file.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReadOptions {
    /// FCL only.
    pub dialect: Dialect,
    /// Replace every output's no-rule-fired policy (the file's `DEFAULT` included).
    pub no_rule_fired: Option<NoRuleFired>,
}

/// The file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// MATLAB's `.fis`.
    Fis,
    /// IEC 61131-7 FCL (`.fcl`).
    Fcl,
    /// fuzzylite's FLL (`.fll`).
    Fll,
}

impl Format {
    /// From a name or an extension (`"fis"`, `".fcl"`, …).
    pub fn from_name(name: &str) -> Option<Format> {
        match name.trim_start_matches('.').to_ascii_lowercase().as_str() {
            "fis" => Some(Format::Fis),
            "fcl" => Some(Format::Fcl),
            "fll" => Some(Format::Fll),
            _ => None,
        }
    }

    /// From the text itself: a `[System]` section, `FUNCTION_BLOCK`, or `Engine:`.
    pub fn sniff(text: &str) -> Option<Format> {
        for line in strip_bom(text).lines().take(200) {
            let l = line.trim();
            if l.is_empty() || l.starts_with(['%', '#']) || l.starts_with("//") {
                continue;
            }
            let up = l.to_ascii_uppercase();
            if up.starts_with("[SYSTEM]") {
                return Some(Format::Fis);
            }
            if up.starts_with("FUNCTION_BLOCK") {
                return Some(Format::Fcl);
            }
            if l.starts_with("Engine:") {
                return Some(Format::Fll);
            }
            if l.starts_with("(*") {
                continue;
            }
            return None;
        }
        None
    }
}

/// A parse error at a 1-based line (0: the whole file).
pub(crate) fn perr(line: usize, message: impl Into<String>) -> Error {
    Error::Parse {
        line,
        message: message.into(),
    }
}

/// The text without a UTF-8 byte-order mark (Windows editors write one).
pub(crate) fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// The checks every reader starts with: the size cap, then the text without its BOM.
pub(crate) fn checked(text: &str) -> Result<&str> {
    if text.len() > MAX_FILE_BYTES {
        return Err(perr(
            0,
            format!(
                "file of {} bytes: more than the {MAX_FILE_BYTES} a fuzzy file may have",
                text.len()
            ),
        ));
    }
    Ok(strip_bom(text))
}

/// Read `text` in `format` into a validated system, with `opts` (the FCL dialect, the
/// no-rule-fired override).
pub fn read(text: &str, format: Format, opts: &ReadOptions) -> Result<Fis> {
    let mut spec = match format {
        Format::Fis => super::fisfile::parse(text)?,
        Format::Fcl => super::fcl::parse_with(text, opts.dialect)?,
        Format::Fll => super::fll::parse(text)?,
    };
    if let Some(d) = opts.no_rule_fired {
        spec.no_rule_fired = vec![d; spec.outputs.len()];
    }
    Fis::new(spec)
}

/// The shortest text that reads back to the same f64.
pub(crate) fn num(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else {
        format!("{x:?}")
    }
}

/// A count checked against its cap before anything is allocated for it.
pub(crate) fn capped(line: usize, what: &str, n: usize, cap: usize) -> Result<()> {
    if n > cap {
        Err(perr(
            line,
            format!("{what}: {n} requested, more than the cap of {cap}"),
        ))
    } else {
        Ok(())
    }
}
