//! The paper's presets: every number here traces to the paper (section and equation
//! named) or to a stated reason (see `shared/docs/paper-notes.md`).

pub mod fuzzy;
pub mod kinematics;
pub mod planner;

pub use kinematics::{planar_params, planar_robot, robot, robot_params};
pub use planner::{adept_gate_path, gate_path};
pub mod servo;
