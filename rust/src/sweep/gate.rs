//! The gate-path study: the paper's pick-and-place path (section 2.2) with perturbed
//! dimensions and timing, each variant a motion law. A cheap scenario (microseconds per
//! sample) that exercises the whole sweep machinery with real planner code; its metrics are
//! the platform's peak speeds and accelerations, which sizing the drives depends on.

use super::{override_nominal, Parameter, Scenario};
use crate::error::{Error, Result};
use crate::interrupt::Cancel;
use crate::paper::planner as preset;
use crate::planner::{GatePath, Profile};

/// Samples over the path for the sampled peaks (every 0.15 ms of the 0.3 s preset).
pub const PEAK_SAMPLES: usize = 2001;

/// The registry of the gate-path parameters (paper preset values, paper section 2.2).
pub fn path_parameters() -> Vec<Parameter> {
    vec![
        Parameter::new(
            "path.start_x",
            "mm",
            preset::START_MM[0],
            "x of the start point P1",
        ),
        Parameter::new(
            "path.end_x",
            "mm",
            preset::END_MM[0],
            "x of the end point P4",
        ),
        Parameter::new("path.z", "mm", preset::START_MM[2], "height z of P1 and P4"),
        Parameter::new("path.lift", "mm", preset::LIFT_MM, "lift S1"),
        Parameter::new("path.lower", "mm", preset::LIFT_MM, "lower S3"),
        Parameter::new(
            "path.t1",
            "s",
            preset::DURATIONS_S[0],
            "duration T1 of the lift",
        ),
        Parameter::new(
            "path.t2",
            "s",
            preset::DURATIONS_S[1],
            "duration T2 of the traverse",
        ),
        Parameter::new(
            "path.t3",
            "s",
            preset::DURATIONS_S[2],
            "duration T3 of the lower",
        ),
        Parameter::new(
            "path.overlap1",
            "s",
            preset::OVERLAPS_S[0],
            "lift/traverse overlap",
        ),
        Parameter::new(
            "path.overlap2",
            "s",
            preset::OVERLAPS_S[1],
            "traverse/lower overlap",
        ),
    ]
}

/// Build the gate path from the first ten values (in [`path_parameters`] order).
pub fn path_from(values: &[f64], profile: Profile) -> Result<GatePath> {
    let v = |k: usize| values.get(k).copied().unwrap_or(f64::NAN);
    GatePath::new(
        profile,
        [v(0), 0.0, v(2)],
        [v(1), 0.0, v(2)],
        v(3),
        v(4),
        [v(5), v(6), v(7)],
        [v(8), v(9)],
    )
}

/// The study: variants are motion laws (`"quintic"`, `"septic"`).
pub struct GateStudy {
    parameters: Vec<Parameter>,
    profiles: Vec<Profile>,
    names: Vec<String>,
    metrics: Vec<String>,
}

impl GateStudy {
    /// A study of the given motion laws with nominal values overridden by name.
    pub fn new(profiles: &[String], nominal: &[(String, f64)]) -> Result<Self> {
        let mut parameters = path_parameters();
        override_nominal(&mut parameters, nominal)?;
        if profiles.is_empty() || profiles.len() > 16 {
            return Err(Error::invalid(
                "controllers",
                profiles.len(),
                "1 to 16 motion laws ('quintic', 'septic')",
            ));
        }
        let parsed = profiles
            .iter()
            .map(|p| Profile::from_name(p))
            .collect::<Result<Vec<_>>>()?;
        Ok(GateStudy {
            parameters,
            profiles: parsed,
            names: profiles.to_vec(),
            metrics: [
                "duration_s",
                "peak_vx_mm_s",
                "peak_vz_mm_s",
                "peak_ax_mm_s2",
                "peak_az_mm_s2",
            ]
            .map(String::from)
            .to_vec(),
        })
    }
}

impl Scenario for GateStudy {
    fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }
    fn controllers(&self) -> &[String] {
        &self.names
    }
    fn metrics(&self) -> &[String] {
        &self.metrics
    }
    fn evaluate(
        &self,
        values: &[f64],
        _noise_seed: u64,
        controller: usize,
        _cancel: &dyn Cancel,
    ) -> Result<Vec<f64>> {
        let profile = *self
            .profiles
            .get(controller)
            .ok_or_else(|| Error::invalid("controller", controller, "a listed controller"))?;
        let path = path_from(values, profile)?;
        let (v, a) = path.sampled_peaks(PEAK_SAMPLES);
        Ok(vec![path.duration(), v[0], v[2], a[0], a[2]])
    }
}
