//! Kinematics of 3-PRP parallel robots behind one interface, [`Kinematics`].
//!
//! Two robots implement it:
//! - [`SpatialPrp3`]: the paper's translational robot (three vertical rails, links of
//!   constant length, a platform that only translates). Pose = platform centre
//!   (x, y, z) in mm.
//! - [`PlanarPrp3`]: the textbook planar 3-PRP (actuated sliders on three base rails, a
//!   revolute joint on each slider, a passive slot in the platform). Pose = (x, y, φ):
//!   x, y in mm, **φ in degrees** (everywhere: poses, Jacobian columns are mm/deg,
//!   rates deg/s and deg/s²).
//!
//! Joint coordinates q are in mm (carriage or slider displacement) for both. The one
//! place where joint displacement becomes a motor angle is [`Transmission`]: every
//! output that carries motor angles names the factor it used.
//!
//! Conventions shared by both robots:
//! - The Jacobian is J = ∂q/∂pose (rows: legs 1, 2, 3; columns: pose coordinates), so
//!   q̇ = J·ẋ. It comes from the constraint form J_x·ẋ = J_q·q̇ as J = J_q⁻¹·J_x.
//! - Two singularity measures, each in [0, 1] and 0 exactly at the singularity
//!   ([`Singularity`]): `serial` (J_q singular: the inverse Jacobian blows up; for the
//!   paper robot a link is horizontal) and `parallel` (J_x singular: the platform gains
//!   a free motion; for the paper robot the three links are parallel to one plane). The
//!   parallel measure is signed: positive in the robot's working assembly mode.
//! - Errors from single-pose calls carry `index = 0` and no time; the batch calls
//!   ([`Kinematics::inverse_rows`], [`Kinematics::joint_rates_rows`]) and
//!   [`LegReference`] fill in the sample index and its time.

// Loops over the three legs index several per-leg arrays at once, and the negated
// comparisons (`!(x > 0.0)`) are deliberate: they also reject NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod batch;
mod planar;
mod reference;
mod spatial;

pub use planar::{AssemblyMode, PlanarParams, PlanarPrp3};
pub use reference::{JointState, LegReference};
pub use spatial::{Branch, SpatialParams, SpatialPrp3};

use crate::error::{Error, Result};

/// Joint → motor mapping: motor angle (deg) = `deg_per_mm` × joint displacement (mm).
///
/// The paper sets "the ratio of the angles of joints and the angles of servo motor" to 1
/// (paper-notes §2), read as 1 mm of carriage ↔ 1° of motor: the default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transmission {
    /// Motor degrees per mm of joint travel (finite, ≠ 0; negative reverses the motor).
    pub deg_per_mm: f64,
}

impl Default for Transmission {
    fn default() -> Self {
        Transmission { deg_per_mm: 1.0 }
    }
}

impl Transmission {
    /// A transmission of `deg_per_mm` motor degrees per mm of joint travel.
    pub fn new(deg_per_mm: f64) -> Result<Self> {
        let t = Transmission { deg_per_mm };
        t.validate()?;
        Ok(t)
    }
    /// Check the factor: finite and non-zero.
    pub fn validate(&self) -> Result<()> {
        if self.deg_per_mm.is_finite() && self.deg_per_mm != 0.0 {
            Ok(())
        } else {
            Err(Error::invalid(
                "transmission (deg_per_mm)",
                self.deg_per_mm,
                "finite and non-zero deg/mm",
            ))
        }
    }
    /// Joint value, rate or acceleration (mm, mm/s, mm/s²) → motor (deg, deg/s, deg/s²).
    #[inline(always)]
    pub fn to_motor(&self, joint: f64) -> f64 {
        self.deg_per_mm * joint
    }
    /// Motor (deg, deg/s, deg/s²) → joint (mm, mm/s, mm/s²).
    #[inline(always)]
    pub fn to_joint(&self, motor: f64) -> f64 {
        motor / self.deg_per_mm
    }
}

/// The two singularity measures of a pose (see the module docs), each 0 at the
/// singularity and at most 1 in magnitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Singularity {
    /// Distance from a serial (inverse-kinematic) singularity, in [0, 1]: the smallest
    /// |J_q| entry after normalisation. Paper robot: min over legs of the link's vertical
    /// extent / link length (sine of the link's elevation); planar robot: min over legs
    /// of |sin| of the angle between rail and slot.
    pub serial: f64,
    /// Signed distance from a parallel (direct-kinematic) singularity, in [−1, 1]:
    /// det(J_x) over the product of its row norms (Hadamard ratio). Positive in the
    /// working assembly mode.
    pub parallel: f64,
}

/// Forward kinematics' two solutions: `assembled` is the working mode the robot was
/// built with, `other` the second assembly mode (equal to `assembled` at a parallel
/// singularity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardSolutions {
    /// The pose in the robot's working assembly mode.
    pub assembled: [f64; 3],
    /// The pose in the other assembly mode.
    pub other: [f64; 3],
}

/// Optional limits checked by every inverse-kinematics call. The defaults check nothing
/// beyond reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Per-leg joint stroke [min, max] in mm (±∞ for none).
    pub stroke: [[f64; 2]; 3],
    /// Smallest allowed [`Singularity::serial`] (0 for none), in [0, 1).
    pub min_serial: f64,
    /// Smallest allowed signed [`Singularity::parallel`], in [0, 1). 0 means no check:
    /// poses beyond a parallel singularity (the other assembly mode, negative measure)
    /// are then accepted too; any value > 0 refuses them and keeps that margin.
    pub min_parallel: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            stroke: [[f64::NEG_INFINITY, f64::INFINITY]; 3],
            min_serial: 0.0,
            min_parallel: 0.0,
        }
    }
}

impl Limits {
    /// Check ranges: stroke min < max (not NaN), measures in [0, 1).
    pub fn validate(&self) -> Result<()> {
        for (i, s) in self.stroke.iter().enumerate() {
            if s[0].is_nan() || s[1].is_nan() || s[0] >= s[1] || s[0] == f64::INFINITY {
                return Err(Error::invalid(
                    format!("stroke[{i}] (leg {})", i + 1),
                    format!("[{}, {}]", s[0], s[1]),
                    "min < max in mm (±inf for no limit)",
                ));
            }
        }
        for (name, v) in [
            ("min_serial", self.min_serial),
            ("min_parallel", self.min_parallel),
        ] {
            if !(v.is_finite() && (0.0..1.0).contains(&v)) {
                return Err(Error::invalid(name, v, "in [0, 1) (0 for no limit)"));
            }
        }
        Ok(())
    }

    /// Check the joint strokes of one pose; `q` in mm.
    pub fn check_stroke(&self, q: [f64; 3]) -> Result<()> {
        for (i, (&qi, s)) in q.iter().zip(self.stroke.iter()).enumerate() {
            if qi < s[0] {
                return Err(unreachable(
                    i,
                    s[0] - qi,
                    format!(
                        "stroke exceeded: q{} = {qi:.6} mm below its minimum {} mm (excess in mm)",
                        i + 1,
                        s[0]
                    ),
                ));
            }
            if qi > s[1] {
                return Err(unreachable(
                    i,
                    qi - s[1],
                    format!(
                        "stroke exceeded: q{} = {qi:.6} mm above its maximum {} mm (excess in mm)",
                        i + 1,
                        s[1]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Check the singularity limits; `worst_serial_leg` is 0-based.
    pub fn check_singularity(&self, s: Singularity, worst_serial_leg: usize) -> Result<()> {
        if s.serial < self.min_serial {
            return Err(unreachable(
                worst_serial_leg,
                self.min_serial - s.serial,
                format!(
                    "too near a serial singularity: measure {:.6} < min_serial {} (excess in measure units)",
                    s.serial, self.min_serial
                ),
            ));
        }
        if self.min_parallel > 0.0 && s.parallel < self.min_parallel {
            return Err(unreachable(
                0,
                self.min_parallel - s.parallel,
                format!(
                    "too near a parallel singularity (all legs): measure {:.6} < min_parallel {} (excess in measure units)",
                    s.parallel, self.min_parallel
                ),
            ));
        }
        Ok(())
    }
}

/// An [`Error::Unreachable`] for 0-based leg `leg` at sample 0 (batch calls re-index it).
pub(crate) fn unreachable(leg: usize, excess: f64, detail: String) -> Error {
    Error::Unreachable {
        leg: leg + 1,
        index: 0,
        time: None,
        excess,
        detail,
    }
}

/// Put a sample index and time into an error from a single-pose call. Unreachable poses
/// get the fields set; an invalid parameter gets the row index after its base name
/// (`pose[2]` → `pose[17][2]`).
pub fn at_sample(err: Error, index: usize, time: Option<f64>) -> Error {
    match err {
        Error::Unreachable {
            leg,
            excess,
            detail,
            ..
        } => Error::Unreachable {
            leg,
            index,
            time,
            excess,
            detail,
        },
        Error::InvalidParameter {
            name,
            value,
            allowed,
        } => Error::InvalidParameter {
            // "pose[2]" (z) of sample 17 becomes "pose[17][2]": row first, as in numpy.
            name: match name.find('[') {
                Some(b) => format!("{}[{index}]{}", &name[..b], &name[b..]),
                None => format!("{name}[{index}]"),
            },
            value: match time {
                Some(t) => format!("{value} (t = {t} s)"),
                None => value,
            },
            allowed,
        },
        other => other,
    }
}

/// Check that every coordinate of a pose or joint vector is finite.
pub(crate) fn check_finite(name: &str, v: [f64; 3]) -> Result<()> {
    for (k, &c) in v.iter().enumerate() {
        if !c.is_finite() {
            return Err(Error::invalid(format!("{name}[{k}]"), c, "a finite number"));
        }
    }
    Ok(())
}

/// Check the lengths of row-major (N, 3) buffers: `n` rows each.
pub(crate) fn check_rows(n: usize, bufs: &[(&str, usize)]) -> Result<()> {
    crate::error::sample_count("poses", n)?;
    for &(name, len) in bufs {
        if len != 3 * n {
            return Err(Error::invalid(
                name,
                format!("{len} values"),
                format!("{} values: (N, 3) row-major with N = {n}", 3 * n),
            ));
        }
    }
    Ok(())
}

/// Check the buffers of a rates call: `pose`, its two derivatives and the three outputs
/// all (N, 3) row-major, and `t` (when given) N times. Returns N.
pub(crate) fn check_rate_rows(
    t: Option<&[f64]>,
    pose: &[f64],
    pose_rates: [&[f64]; 2],
    outputs: [&[f64]; 3],
) -> Result<usize> {
    let n = pose.len() / 3;
    check_rows(
        n,
        &[
            ("pose", pose.len()),
            ("pose_dot", pose_rates[0].len()),
            ("pose_ddot", pose_rates[1].len()),
            ("q", outputs[0].len()),
            ("q_dot", outputs[1].len()),
            ("q_ddot", outputs[2].len()),
        ],
    )?;
    if let Some(t) = t {
        if t.len() != n {
            return Err(Error::invalid(
                "t",
                format!("{} times", t.len()),
                format!("one time per sample ({n})"),
            ));
        }
    }
    Ok(n)
}

#[inline(always)]
pub(crate) fn row(buf: &[f64], i: usize) -> [f64; 3] {
    [buf[3 * i], buf[3 * i + 1], buf[3 * i + 2]]
}

#[inline(always)]
pub(crate) fn put(buf: &mut [f64], i: usize, v: [f64; 3]) {
    buf[3 * i] = v[0];
    buf[3 * i + 1] = v[1];
    buf[3 * i + 2] = v[2];
}

/// 2-norm condition number σ_max/σ_min of a 3×3 matrix (∞ when singular).
pub fn condition_number(m: [[f64; 3]; 3]) -> f64 {
    let a = nalgebra::Matrix3::from_fn(|r, c| m[r][c]);
    let sv = a.singular_values();
    let (mx, mn) = (sv.max(), sv.min());
    if !mx.is_finite() || mn <= mx * f64::EPSILON {
        f64::INFINITY
    } else {
        mx / mn
    }
}

/// The interface both robots implement. Poses and joint vectors are `[f64; 3]`: see the
/// module docs for their units. Every method validates its input (finite numbers) and
/// returns an error instead of NaN.
pub trait Kinematics: Send + Sync {
    /// Joint coordinates q (mm) of `pose`, in the robot's branch, after the reach, stroke
    /// and singularity-limit checks.
    fn inverse(&self, pose: [f64; 3]) -> Result<[f64; 3]>;

    /// Both forward-kinematics solutions of `q` (mm); errors when the legs cannot
    /// assemble. The result is not checked against the limits.
    fn forward_solutions(&self, q: [f64; 3]) -> Result<ForwardSolutions>;

    /// The assembled pose of `q` (mm): [`ForwardSolutions::assembled`].
    fn forward(&self, q: [f64; 3]) -> Result<[f64; 3]> {
        self.forward_solutions(q).map(|s| s.assembled)
    }

    /// J = ∂q/∂pose at `pose` (rows: legs; see the module docs for the units).
    fn jacobian(&self, pose: [f64; 3]) -> Result<[[f64; 3]; 3]>;

    /// q, q̇, q̈ (mm, mm/s, mm/s²) from the pose, its rate and its second derivative, in
    /// closed form.
    fn joint_rates(
        &self,
        pose: [f64; 3],
        pose_dot: [f64; 3],
        pose_ddot: [f64; 3],
    ) -> Result<[[f64; 3]; 3]>;

    /// The two singularity measures at `pose` (not checked against the limits).
    fn singularity(&self, pose: [f64; 3]) -> Result<Singularity>;

    /// Condition number of the Jacobian at `pose` (dimensionless; ∞ at a singularity).
    fn condition(&self, pose: [f64; 3]) -> Result<f64> {
        self.jacobian(pose).map(condition_number)
    }

    /// The joint → motor mapping of this robot.
    fn transmission(&self) -> Transmission;

    /// Names and units of the pose coordinates, e.g. `["x (mm)", "y (mm)", "z (mm)"]`.
    fn pose_labels(&self) -> [&'static str; 3];

    /// Inverse kinematics of N poses, row-major (N, 3) `pose` → `q`. Fails on the first
    /// bad sample, naming its index.
    fn inverse_rows(&self, pose: &[f64], q: &mut [f64]) -> Result<()> {
        let n = pose.len() / 3;
        check_rows(n, &[("pose", pose.len()), ("q", q.len())])?;
        for i in 0..n {
            let qi = self
                .inverse(row(pose, i))
                .map_err(|e| at_sample(e, i, None))?;
            put(q, i, qi);
        }
        Ok(())
    }

    /// q, q̇, q̈ of N samples (row-major (N, 3) each); `t` (N times, s) is only used to
    /// name the time of a failing sample.
    #[allow(clippy::too_many_arguments)]
    fn joint_rates_rows(
        &self,
        t: Option<&[f64]>,
        pose: &[f64],
        pose_dot: &[f64],
        pose_ddot: &[f64],
        q: &mut [f64],
        q_dot: &mut [f64],
        q_ddot: &mut [f64],
    ) -> Result<()> {
        let n = check_rate_rows(t, pose, [pose_dot, pose_ddot], [q, q_dot, q_ddot])?;
        for i in 0..n {
            let r = self
                .joint_rates(row(pose, i), row(pose_dot, i), row(pose_ddot, i))
                .map_err(|e| at_sample(e, i, t.map(|t| t[i])))?;
            put(q, i, r[0]);
            put(q_dot, i, r[1]);
            put(q_ddot, i, r[2]);
        }
        Ok(())
    }
}
