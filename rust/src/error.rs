//! The one error type of the core. The binding layer maps each variant to a Python
//! exception class of `prp3.errors`; nothing here panics on user input.

use std::fmt;

/// Every failure the core reports. Variants carry what a user needs to fix the input.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// A parameter outside its allowed range (maps to `InvalidParameterError`, a `ValueError`).
    InvalidParameter {
        /// The parameter's name as the user spelled it (e.g. `"duration"`).
        name: String,
        /// The offending value, formatted.
        value: String,
        /// The allowed range or set, in words (e.g. `"finite and > 0 s"`).
        allowed: String,
    },
    /// A pose the robot cannot reach (maps to `UnreachablePoseError`).
    Unreachable {
        /// Leg number (1-based, the paper's numbering).
        leg: usize,
        /// Sample index in the request.
        index: usize,
        /// Time of that sample in s, when the request has times.
        time: Option<f64>,
        /// How far out of reach, in mm (or the limit's own unit, named in `detail`).
        excess: f64,
        /// What limit was hit.
        detail: String,
    },
    /// A loop whose linearisation is unstable for the chosen step (maps to `UnstableLoopError`).
    Unstable {
        /// The largest step that would be stable, in s, when one exists.
        max_stable_step: Option<f64>,
        /// Why, in words.
        detail: String,
    },
    /// A simulation whose state became non-finite or left its bound (maps to `DivergenceError`).
    Diverged {
        /// Simulated time at which the divergence was detected, in s.
        time: f64,
        /// Which state and which bound.
        detail: String,
    },
    /// A malformed input file (maps to `ParseError`, a `ValueError`).
    Parse {
        /// 1-based line number.
        line: usize,
        /// What was expected there.
        message: String,
    },
    /// The user interrupted a long call (maps to `KeyboardInterrupt`).
    Interrupted,
    /// A file could not be read or written.
    Io(String),
    /// A fault inside prp3 (a bug to report), such as a panic caught at the boundary.
    Internal(String),
}

/// Result with the core's error type.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn invalid(
        name: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Error::InvalidParameter {
            name: name.into(),
            value: compact(value.to_string()),
            allowed: allowed.into(),
        }
    }

    /// The same error with a parameter's name replaced by the caller's: `pairs` maps a
    /// core name (alone or followed by an index, `pose_dot[0][1]`) to the user's.
    pub fn renamed(self, pairs: &[(&str, &str)]) -> Self {
        match self {
            Error::InvalidParameter {
                name,
                value,
                allowed,
            } => {
                let name = pairs
                    .iter()
                    .find_map(|(core, user)| {
                        let rest = name.strip_prefix(core)?;
                        (rest.is_empty() || rest.starts_with('[')).then(|| format!("{user}{rest}"))
                    })
                    .unwrap_or(name);
                Error::InvalidParameter {
                    name,
                    value,
                    allowed,
                }
            }
            other => other,
        }
    }
}

/// A number's text in scientific notation when its plain form is long: Rust prints an
/// f64 in full, so 1e300 came out as 301 digits in the message.
fn compact(text: String) -> String {
    match text.parse::<f64>() {
        Ok(v) if text.len() > 24 && v.is_finite() => format!("{v:e}"),
        _ => text,
    }
}

/// `v` for a message: `decimals` places, or scientific notation where that would be long
/// or show nothing (|v| ≥ 10¹⁵, or below the last place).
pub(crate) fn num(v: f64, decimals: usize) -> String {
    let small = v != 0.0 && v.abs() < 0.5 * 10f64.powi(-(decimals as i32));
    if v.is_finite() && (v.abs() >= 1e15 || small) {
        format!("{v:e}")
    } else {
        format!("{v:.decimals$}")
    }
}

/// A joint or pose triple for a message, "(a, b, c) mm", each number as Rust prints it,
/// in scientific notation when that is long.
pub(crate) fn triple_mm(q: [f64; 3]) -> String {
    let f = |v: f64| compact(v.to_string());
    format!("({}, {}, {}) mm", f(q[0]), f(q[1]), f(q[2]))
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidParameter {
                name,
                value,
                allowed,
            } => {
                write!(f, "invalid {name} = {value}: allowed {allowed}")
            }
            Error::Unreachable {
                leg,
                index,
                time,
                excess,
                detail,
            } => {
                write!(f, "leg {leg} cannot reach sample {index}")?;
                if let Some(t) = time {
                    write!(f, " (t = {t} s)")?;
                }
                write!(f, ": {detail}, out of reach by {excess:.6}")
            }
            Error::Unstable {
                max_stable_step,
                detail,
            } => {
                write!(f, "unstable loop: {detail}")?;
                if let Some(h) = max_stable_step {
                    write!(f, "; the largest stable step is about {h:.4e} s")?;
                }
                Ok(())
            }
            Error::Diverged { time, detail } => {
                write!(f, "simulation diverged at t = {time} s: {detail}")
            }
            Error::Parse { line, message } => write!(f, "line {line}: {message}"),
            Error::Interrupted => write!(f, "interrupted"),
            Error::Io(msg) => write!(f, "{msg}"),
            Error::Internal(msg) => write!(f, "internal error in prp3 (please report): {msg}"),
        }
    }
}

impl std::error::Error for Error {}

/// Check that `value` is finite; the error names `name`.
pub fn finite(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::invalid(name, value, "a finite number"))
    }
}

/// Check that `value` is finite and strictly positive; `unit` is appended to the range.
pub fn positive(name: &str, value: f64, unit: &str) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(
            name,
            value,
            format!("finite and > 0 {unit}").trim_end().to_string(),
        ))
    }
}

/// Check that `value` is finite and not negative.
pub fn non_negative(name: &str, value: f64, unit: &str) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(
            name,
            value,
            format!("finite and >= 0 {unit}").trim_end().to_string(),
        ))
    }
}

/// Largest number of samples one request may produce. A sampled trajectory costs about
/// 80 bytes a sample (t, three 3-vectors), so this caps one request near 2 GB on a
/// 24 GiB machine instead of letting a typo exhaust memory.
pub const MAX_SAMPLES: usize = 25_000_000;

/// Check a requested sample count against [`MAX_SAMPLES`].
pub fn sample_count(name: &str, n: usize) -> Result<usize> {
    if n <= MAX_SAMPLES {
        Ok(n)
    } else {
        Err(Error::invalid(
            name,
            format!("{n} samples"),
            format!("at most {MAX_SAMPLES} samples per call"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_numbers_are_named_in_scientific_notation() {
        let msg = |v: f64| Error::invalid("step", v, "finite and > 0 s").to_string();
        assert_eq!(msg(1e300), "invalid step = 1e300: allowed finite and > 0 s");
        assert_eq!(
            msg(-1e-300),
            "invalid step = -1e-300: allowed finite and > 0 s"
        );
        assert_eq!(
            msg(2.5e-7),
            "invalid step = 0.00000025: allowed finite and > 0 s"
        );
        assert_eq!(
            msg(f64::NAN),
            "invalid step = NaN: allowed finite and > 0 s"
        );
        // Text that is not a number is left as it is, however long.
        let long = "a".repeat(40);
        assert!(Error::invalid("x", &long, "y").to_string().contains(&long));
        assert_eq!(
            Error::invalid("n", 123456789012345678901234567890u128, "y").to_string(),
            "invalid n = 1.2345678901234568e29: allowed y"
        );
    }

    #[test]
    fn a_renamed_error_carries_the_callers_name_and_its_index() {
        let names = [("pose", "position"), ("pose_dot", "velocity")];
        let e = Error::invalid("pose_dot[2][0]", f64::NAN, "a finite number").renamed(&names);
        assert_eq!(
            e.to_string(),
            "invalid velocity[2][0] = NaN: allowed a finite number"
        );
        let e = Error::invalid("pose", "6 values", "3 values").renamed(&names);
        assert_eq!(
            e.to_string(),
            "invalid position = 6 values: allowed 3 values"
        );
        // A longer name that only begins like a core name is left alone.
        let e = Error::invalid("poses", 1, "x").renamed(&names);
        assert_eq!(e.to_string(), "invalid poses = 1: allowed x");
    }
}
