//! From a planned path to the joint references the servo loops track: q, q̇, q̈ of one
//! leg at any time t, in closed form (the path's closed form through the robot's closed
//! form), without allocating, so a servo simulation can call it at every step.

use super::{at_sample, Kinematics};
use crate::error::{Error, Result};
use crate::planner::GatePath;

/// q, q̇, q̈ of one leg: mm, mm/s, mm/s² (joint) or deg, deg/s, deg/s² (motor).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointState {
    /// Position (mm, or deg for a motor state).
    pub q: f64,
    /// Velocity (mm/s, or deg/s).
    pub q_dot: f64,
    /// Acceleration (mm/s², or deg/s²).
    pub q_ddot: f64,
}

/// One leg's reference along a [`GatePath`]: owns the path and the robot (pass `&robot`
/// or an `Arc` to share one; both implement [`Kinematics`]).
///
/// For the planar robot the path's (x, y, z) is read as its pose (x mm, y mm, φ deg).
#[derive(Debug, Clone)]
pub struct LegReference<K: Kinematics> {
    path: GatePath,
    robot: K,
    leg: usize,
}

impl<K: Kinematics> LegReference<K> {
    /// The reference of leg `leg` (1, 2 or 3, the paper's numbering).
    pub fn new(path: GatePath, robot: K, leg: usize) -> Result<Self> {
        if !(1..=3).contains(&leg) {
            return Err(Error::invalid("leg", leg, "1, 2 or 3"));
        }
        Ok(LegReference { path, robot, leg })
    }
    /// The leg (1-based).
    pub fn leg(&self) -> usize {
        self.leg
    }
    /// The path.
    pub fn path(&self) -> &GatePath {
        &self.path
    }
    /// The robot.
    pub fn robot(&self) -> &K {
        &self.robot
    }
    /// The path's duration, s.
    pub fn duration(&self) -> f64 {
        self.path.duration()
    }

    /// q, q̇, q̈ of all three legs at time `t` s (rows: q, q̇, q̈; columns: legs), mm.
    /// An unreachable pose reports this leg set, the time `t` and index 0.
    #[inline]
    pub fn all_legs(&self, t: f64) -> Result<[[f64; 3]; 3]> {
        let [p, v, a] = self.path.eval(t);
        self.robot
            .joint_rates(p, v, a)
            .map_err(|e| at_sample(e, 0, Some(t)))
    }

    /// q, q̇, q̈ of this leg at time `t` s: mm, mm/s, mm/s².
    #[inline]
    pub fn joint(&self, t: f64) -> Result<JointState> {
        let r = self.all_legs(t)?;
        let k = self.leg - 1;
        Ok(JointState {
            q: r[0][k],
            q_dot: r[1][k],
            q_ddot: r[2][k],
        })
    }

    /// The motor angle, rate and acceleration of this leg at time `t` s (deg, deg/s,
    /// deg/s²): [`Self::joint`] through the robot's [`super::Transmission`].
    #[inline]
    pub fn motor(&self, t: f64) -> Result<JointState> {
        let j = self.joint(t)?;
        let tr = self.robot.transmission();
        Ok(JointState {
            q: tr.to_motor(j.q),
            q_dot: tr.to_motor(j.q_dot),
            q_ddot: tr.to_motor(j.q_ddot),
        })
    }
}

macro_rules! forward_kinematics {
    ($($ty:ty),*) => {$(
        impl<K: Kinematics + ?Sized> Kinematics for $ty {
            fn inverse(&self, pose: [f64; 3]) -> Result<[f64; 3]> {
                (**self).inverse(pose)
            }
            fn forward_solutions(&self, q: [f64; 3]) -> Result<super::ForwardSolutions> {
                (**self).forward_solutions(q)
            }
            fn forward(&self, q: [f64; 3]) -> Result<[f64; 3]> {
                (**self).forward(q)
            }
            fn jacobian(&self, pose: [f64; 3]) -> Result<[[f64; 3]; 3]> {
                (**self).jacobian(pose)
            }
            fn joint_rates(
                &self,
                pose: [f64; 3],
                pose_dot: [f64; 3],
                pose_ddot: [f64; 3],
            ) -> Result<[[f64; 3]; 3]> {
                (**self).joint_rates(pose, pose_dot, pose_ddot)
            }
            fn singularity(&self, pose: [f64; 3]) -> Result<super::Singularity> {
                (**self).singularity(pose)
            }
            fn condition(&self, pose: [f64; 3]) -> Result<f64> {
                (**self).condition(pose)
            }
            fn transmission(&self) -> super::Transmission {
                (**self).transmission()
            }
            fn pose_labels(&self) -> [&'static str; 3] {
                (**self).pose_labels()
            }
            fn inverse_rows(&self, pose: &[f64], q: &mut [f64]) -> Result<()> {
                (**self).inverse_rows(pose, q)
            }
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
                (**self).joint_rates_rows(t, pose, pose_dot, pose_ddot, q, q_dot, q_ddot)
            }
        }
    )*};
}

forward_kinematics!(&K, std::sync::Arc<K>, Box<K>);
