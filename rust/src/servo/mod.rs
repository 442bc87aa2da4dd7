//! Servo-loop simulation (paper section 4): a joint reference drives a cascade of a
//! position PI, a speed PI or fuzzy PI and the motor.
//!
//! The shape: a prepared [`Servo`] (validated configuration, realised plant) is run by
//! one driver (`drive`), which reads the inputs, records, counts the gains' swings,
//! checks for divergence and cancellation; each method is one type with a constructor
//! and a step over its state (`exact`, `sampled`, `trapezoidal`). The step is written
//! once over `value::Value`: `f64` for a single run, lane arrays for a batch
//! ([`run_batch`], [`run_many`]), so a batch lane is its single run bit for bit.
//!
//! - [`config`]: the plain-data [`ServoConfig`] with every reading of section 3 as a field;
//!   [`options`]: the table of the options users set, by name.
//! - [`lti`], [`model`]: transfer functions, realisations, discretisation; the loop as
//!   matrices; `stability` checks it.
//! - [`metrics`]: the paper's tracking metrics, defined there precisely.
//! - [`reference`](mod@reference), [`schedule`]: the joint reference and gain-schedule traits.
//!
//! Units: motor degrees (1 joint unit ↔ `transmission` degrees), seconds.

pub mod batch;
pub mod config;
mod drive;
mod exact;
mod gains;
pub mod lti;
pub mod metrics;
pub mod model;
pub mod noise;
pub mod options;
pub mod record;
pub mod reference;
pub mod run;
mod sampled;
pub mod schedule;
mod stability;
pub mod trapezoidal;
mod value;

pub use batch::{run_batch, run_many, Structure, LANES};
pub use config::{
    AntiWindup, Controller, EcSource, FuzzyFactors, InputScaling, IntegralForm, Method,
    MetricOptions, OutputScaling, PlantSpec, ServoConfig, SurfaceSpec, MAX_STEPS,
};
pub use lti::{Discretisation, StateSpace, TransferFunction};
pub use metrics::Metrics;
pub use record::{Record, Response, SIGNALS};
pub use reference::{FnReference, LegPath, QuinticMove, Reference, Sampled};
pub use run::{simulate_joint, simulate_joint_with, Servo};
pub use schedule::{GainSchedule, Zero};
pub use stability::Stability;
