//! Servo-loop simulation (paper section 4): a joint reference drives a cascade of a
//! position PI, a speed PI or fuzzy PI and the motor.
//!
//! - [`lti`]: transfer functions, balanced realisations, exact discretisation.
//! - [`config`]: the plain-data [`ServoConfig`] with every reading of section 3 as a field.
//! - [`model`]: the loop as matrices, stability checks, the largest stable step.
//! - [`run`]: [`Servo`] and its two methods (exact closed loop; sampled-data loop).
//! - [`metrics`]: the paper's tracking metrics, defined there precisely.
//! - [`batch`]: several configurations advanced together in lane arrays (`lanes`).
//! - [`reference`](mod@reference), [`schedule`]: the joint reference and gain-schedule traits.
//!
//! Units: motor degrees (1 joint unit ↔ `transmission` degrees), seconds.

pub mod batch;
pub mod config;
mod lanes;
pub mod lti;
pub mod metrics;
pub mod model;
pub mod noise;
pub mod reference;
pub mod run;
pub mod schedule;
pub mod trapezoid;

pub use batch::{batchable, run_many, simulate_batch, simulate_batch_responses, LANES};
pub use config::{
    AntiWindup, Controller, EcSource, FuzzyFactors, InputScaling, IntegralForm, LoadStep, Method,
    MetricOptions, OutputScaling, PlantSpec, Saturation, ServoConfig, SurfaceSpec, MAX_STEPS,
};
pub use lti::{Discretisation, StateSpace, TransferFunction};
pub use metrics::Metrics;
pub use reference::{FnReference, LegPath, QuinticMove, Reference, Sampled};
pub use run::{simulate_joint, simulate_joint_with, Record, Response, Servo, Stability};
pub use schedule::{GainSchedule, Grid, Zero};
