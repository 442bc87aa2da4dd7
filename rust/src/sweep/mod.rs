//! Monte Carlo robustness sweeps: many perturbed scenarios, every controller run on the
//! same perturbation (a paired comparison), on all cores, bit-deterministic.
//!
//! - A [`Scenario`] names its parameters (a registry of [`Parameter`]s with units and
//!   nominal values), its controllers and its metrics, and evaluates one sample.
//! - A [`Plan`] lists the [`Perturbation`]s (a [`Distribution`] over a named parameter, as
//!   an absolute value, a factor on the nominal or an offset from it) and the seed.
//! - [`run`] evaluates any set of sample indices across a rayon pool and returns a
//!   [`Table`] ordered by sample index. Sample i's values depend only on (seed, i) (see
//!   [`stream`]), and no result depends on another sample, so the table has the same bits
//!   for any thread count, chunking or executor. A sample that fails (invalid drawn
//!   parameter, unreachable pose, divergence, even a panic) is a [`Failure`] record in
//!   the table, not an abort. Cancellation keeps every sample completed before it.

pub mod distribution;
pub mod gate;
pub mod plan;
pub mod runner;
pub mod servo;
pub mod stream;
pub mod study;

pub use distribution::Distribution;
pub use plan::{Draw, Mode, Perturbation, Plan};
pub use runner::{run, Failure, Table, MAX_SWEEP_SAMPLES};
pub use study::{build, StudySpec};

use crate::interrupt::Cancel;
use crate::Result;

/// One named scenario parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Registry name, dotted by group (e.g. `"plant.gain"`, `"path.t2"`).
    pub name: String,
    /// Unit in words (`"mm"`, `"s"`, `"1"` for a factor).
    pub unit: &'static str,
    /// Value used when the parameter is not perturbed.
    pub nominal: f64,
    /// What it is, in a sentence.
    pub description: &'static str,
}

impl Parameter {
    /// Shorthand constructor.
    pub fn new(name: &str, unit: &'static str, nominal: f64, description: &'static str) -> Self {
        Parameter {
            name: name.to_string(),
            unit,
            nominal,
            description,
        }
    }
}

/// A family of simulations indexed by parameter values.
pub trait Scenario: Sync {
    /// The parameter registry; `evaluate` receives values in this order.
    fn parameters(&self) -> &[Parameter];
    /// The controllers (variants) every sample runs, in order.
    fn controllers(&self) -> &[String];
    /// The metrics each controller run yields, in order (names carry units).
    fn metrics(&self) -> &[String];
    /// Run `controller` on the sample whose parameters are `values` (one per registry
    /// entry); `noise_seed` seeds any noise of the simulation itself. An invalid value is
    /// an `Err` (recorded as the sample's failure), never a panic.
    fn evaluate(
        &self,
        values: &[f64],
        noise_seed: u64,
        controller: usize,
        cancel: &dyn Cancel,
    ) -> Result<Vec<f64>>;
    /// How many samples [`Scenario::evaluate_many`] advances together at best (the
    /// runner hands it up to this many at once); 1 when samples run one by one.
    fn batch_width(&self) -> usize {
        1
    }
    /// [`Scenario::evaluate`] on each `(values, noise_seed)` of `samples`, in order. A
    /// scenario may advance several samples together (SIMD lanes); the results must be
    /// `evaluate`'s, bit for bit, so a table does not depend on how samples were grouped.
    fn evaluate_many(
        &self,
        samples: &[(&[f64], u64)],
        controller: usize,
        cancel: &dyn Cancel,
    ) -> Vec<Result<Vec<f64>>> {
        evaluate_each(self, samples, controller, cancel)
    }
}

/// [`Scenario::evaluate`] on each sample in turn (the default `evaluate_many`, and the
/// fallback of scenarios that batch only some of their work).
pub fn evaluate_each<S: Scenario + ?Sized>(
    scenario: &S,
    samples: &[(&[f64], u64)],
    controller: usize,
    cancel: &dyn Cancel,
) -> Vec<Result<Vec<f64>>> {
    samples
        .iter()
        .map(|(v, seed)| scenario.evaluate(v, *seed, controller, cancel))
        .collect()
}

/// Set the nominal value of registry entries by name (an unknown name is an error that
/// lists the known ones). For scenario constructors that accept overrides.
pub fn override_nominal(registry: &mut [Parameter], overrides: &[(String, f64)]) -> Result<()> {
    for (name, value) in overrides {
        let known: Vec<String> = registry.iter().map(|r| r.name.clone()).collect();
        let Some(p) = registry.iter_mut().find(|r| &r.name == name) else {
            return Err(crate::Error::invalid(
                "nominal",
                format!("{name:?}"),
                format!("one of the scenario's parameters: {}", known.join(", ")),
            ));
        };
        p.nominal = crate::error::finite(name, *value)?;
    }
    Ok(())
}
