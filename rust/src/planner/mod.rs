//! Trajectory planning (paper section 2.2): normalised polynomial motion profiles, single
//! point-to-point motions sized by time, peak velocity or peak acceleration, and the
//! gate-shaped pick-and-place path built from three overlapping motions.

pub mod gate;
pub mod motion;
pub mod profile;

pub use gate::{GatePath, GateSegment};
pub use motion::Motion;
pub use profile::Profile;
