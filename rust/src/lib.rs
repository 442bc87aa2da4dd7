//! prp3: planning, kinematics and servo-loop simulation of 3-PRP parallel robots
//! with PI and fuzzy-PI control.
//!
//! The core is pure Rust and knows nothing of Python. The PyO3 binding layer lives in
//! `python` behind the `python` cargo feature, so `cargo test` and `cargo bench` build
//! without an interpreter.
//!
//! Units: lengths in mm, times in s, angles in degrees unless a name says otherwise.

pub mod error;
pub mod fuzzy;
pub mod interrupt;
pub mod kinematics;
pub mod paper;
pub mod planner;
pub mod servo;
pub mod sweep;

#[cfg(feature = "python")]
pub mod python;

pub use error::{Error, Result};
