//! The paper's pick-and-place motion (section 2.2).

use crate::planner::{GatePath, Profile};
use crate::Result;

/// Start point P1 (mm): "(305, 0, −450)", section 2.2.
pub const START_MM: [f64; 3] = [305.0, 0.0, -450.0];
/// End point P4 (mm): "(−305, 0, −450)", section 2.2.
pub const END_MM: [f64; 3] = [-305.0, 0.0, -450.0];
/// Lift S1 and lower S3 (mm): "S1 = S3 = 25 mm", section 2.2.
pub const LIFT_MM: f64 = 25.0;
/// Segment durations T1, T2, T3 (s): "T1 = 0.1 s, T2 = 0.2 s, T3 = 0.1 s", section 2.2.
pub const DURATIONS_S: [f64; 3] = [0.1, 0.2, 0.1];
/// Overlaps (s): the printed durations add to 0.4 s but the motion lasts "T = 0.3 s",
/// so the segments overlap; prp3 blends each corner by 0.05 s (paper-notes §1).
pub const OVERLAPS_S: [f64; 2] = [0.05, 0.05];
/// The traverse the text names, S2 = 305 mm (the Adept 25/305/25 mm cycle); the printed
/// start and end points are 610 mm apart instead (paper-notes §1).
pub const ADEPT_TRAVERSE_MM: f64 = 305.0;

/// The paper preset: 610 mm traverse between the printed points, overlapped to 0.3 s.
pub fn gate_path() -> Result<GatePath> {
    GatePath::new(
        Profile::Quintic,
        START_MM,
        END_MM,
        LIFT_MM,
        LIFT_MM,
        DURATIONS_S,
        OVERLAPS_S,
    )
}

/// The Adept 25/305/25 mm variant: the same timing, a 305 mm traverse centred on x = 0.
pub fn adept_gate_path() -> Result<GatePath> {
    let half = ADEPT_TRAVERSE_MM / 2.0;
    GatePath::new(
        Profile::Quintic,
        [half, START_MM[1], START_MM[2]],
        [-half, END_MM[1], END_MM[2]],
        LIFT_MM,
        LIFT_MM,
        DURATIONS_S,
        OVERLAPS_S,
    )
}
