//! What a sweep varies: perturbations of named scenario parameters, checked against the
//! scenario's registry, and the draw of one sample's values from its stream.

use super::distribution::Distribution;
use super::stream::SampleStream;
use super::Scenario;
use crate::error::{Error, Result};

/// How a drawn number becomes the parameter's value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The draw is the value (`name=normal(0.1, 0.01)`).
    Absolute,
    /// The value is nominal × draw (`name*=uniform(0.8, 1.2)`, or the shorthand `name=20%`).
    Factor,
    /// The value is nominal + draw (`name+=normal(0, 0.5)`).
    Offset,
}

impl Mode {
    /// The name Python and the CLI use: `"absolute"`, `"factor"`, `"offset"`.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Absolute => "absolute",
            Mode::Factor => "factor",
            Mode::Offset => "offset",
        }
    }
    /// Parse [`Mode::name`].
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "absolute" => Ok(Mode::Absolute),
            "factor" => Ok(Mode::Factor),
            "offset" => Ok(Mode::Offset),
            _ => Err(Error::invalid(
                "mode",
                format!("{name:?}"),
                "'absolute', 'factor' or 'offset'",
            )),
        }
    }
    fn apply(self, nominal: f64, draw: f64) -> f64 {
        match self {
            Mode::Absolute => draw,
            Mode::Factor => nominal * draw,
            Mode::Offset => nominal + draw,
        }
    }
}

/// One perturbed parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Perturbation {
    /// The parameter's registry name (e.g. `"plant.gain"`).
    pub parameter: String,
    /// What is drawn.
    pub distribution: Distribution,
    /// How the draw becomes the value.
    pub mode: Mode,
}

/// A checked sweep plan: the seed and the perturbations, each resolved to its parameter's
/// position in the scenario's registry.
#[derive(Debug, Clone)]
pub struct Plan {
    seed: u64,
    perturbations: Vec<Perturbation>,
    slots: Vec<usize>,
    nominal: Vec<f64>,
}

/// The values of one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Seed of the simulation's own noise (word 0 of the sample's stream).
    pub noise_seed: u64,
    /// The value of each perturbed parameter, in the plan's order.
    pub drawn: Vec<f64>,
    /// The value of every registry parameter (nominal where not perturbed).
    pub values: Vec<f64>,
}

impl Plan {
    /// Check `perturbations` against `scenario`'s registry: every name must exist (the
    /// error lists the known names), none may repeat, every distribution must be valid.
    pub fn new(
        scenario: &dyn Scenario,
        seed: u64,
        perturbations: Vec<Perturbation>,
    ) -> Result<Self> {
        let registry = scenario.parameters();
        let mut slots = Vec::with_capacity(perturbations.len());
        for (k, p) in perturbations.iter().enumerate() {
            let Some(slot) = registry.iter().position(|r| r.name == p.parameter) else {
                let known: Vec<&str> = registry.iter().map(|r| r.name.as_str()).collect();
                return Err(Error::invalid(
                    "parameter",
                    format!("{:?}", p.parameter),
                    format!("one of the scenario's parameters: {}", known.join(", ")),
                ));
            };
            if perturbations[..k]
                .iter()
                .any(|q| q.parameter == p.parameter)
            {
                return Err(Error::invalid(
                    "parameter",
                    format!("{:?}", p.parameter),
                    "each parameter perturbed at most once",
                ));
            }
            p.distribution.validate(&p.parameter)?;
            slots.push(slot);
        }
        Ok(Plan {
            seed,
            nominal: registry.iter().map(|r| r.nominal).collect(),
            perturbations,
            slots,
        })
    }

    /// The sweep's seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The perturbations, in order.
    pub fn perturbations(&self) -> &[Perturbation] {
        &self.perturbations
    }

    /// Sample `index`'s values: a pure function of (seed, index).
    pub fn draw(&self, index: u64) -> Draw {
        let mut stream = SampleStream::new(self.seed, index);
        let noise_seed = stream.next_u64();
        let mut values = self.nominal.clone();
        let mut drawn = Vec::with_capacity(self.perturbations.len());
        for (p, &slot) in self.perturbations.iter().zip(&self.slots) {
            let u = stream.next_open01();
            let v = p.mode.apply(self.nominal[slot], p.distribution.quantile(u));
            values[slot] = v;
            drawn.push(v);
        }
        Draw {
            noise_seed,
            drawn,
            values,
        }
    }
}
