//! The studies a sweep can run, built by name from plain data (what Python pickles and
//! ships to workers): `"servo"` (the paper's robot under the paper's cascade,
//! [`super::servo::ServoStudy`]) and `"gate"` (the planner's gate path,
//! [`super::gate::GateStudy`]).

use super::gate::GateStudy;
use super::Scenario;
use crate::error::{Error, Result};

/// Plain description of a study.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StudySpec {
    /// `"gate"` or `"servo"`.
    pub study: String,
    /// Controllers (variants) every sample runs.
    pub controllers: Vec<String>,
    /// Nominal values overridden by parameter name.
    pub nominal: Vec<(String, f64)>,
    /// Study options by name (e.g. `("preset", "paper")`, `("joint", "3")`).
    pub options: Vec<(String, String)>,
}

/// The names of the studies [`build`] knows.
pub const STUDIES: &[&str] = &["servo", "gate"];

/// Build the study `spec` names.
pub fn build(spec: &StudySpec) -> Result<Box<dyn Scenario + Send>> {
    match spec.study.as_str() {
        "gate" => {
            if let Some((k, _)) = spec.options.first() {
                return Err(Error::invalid(
                    "option",
                    format!("{k:?}"),
                    "no options for the 'gate' study",
                ));
            }
            Ok(Box::new(GateStudy::new(&spec.controllers, &spec.nominal)?))
        }
        "servo" => Ok(Box::new(super::servo::ServoStudy::new(
            &spec.controllers,
            &spec.nominal,
            &spec.options,
        )?)),
        other => Err(Error::invalid(
            "study",
            format!("{other:?}"),
            format!("one of {}", STUDIES.join(", ")),
        )),
    }
}
