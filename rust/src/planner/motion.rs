//! One rest-to-rest motion along a line: a [`Profile`] scaled to a signed distance and a
//! duration, sized from the duration, a peak velocity, a peak acceleration, or both limits.

use super::profile::Profile;
use crate::error::{finite, positive, Error, Result};

/// A rest-to-rest motion of signed `distance` (mm) in `duration` (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    profile: Profile,
    distance: f64,
    duration: f64,
}

impl Motion {
    /// A motion of `distance` mm (signed; 0 is a valid dwell) in `duration` s (> 0).
    pub fn new(profile: Profile, distance: f64, duration: f64) -> Result<Self> {
        finite("distance", distance)?;
        positive("duration", duration, "s")?;
        let motion = Motion {
            profile,
            distance,
            duration,
        };
        // S/T³ overflows long before S or T does (1e308 mm, or T = 1e-300 s).
        if motion.peaks_finite() {
            return Ok(motion);
        }
        let allowed = "a value whose peak velocity, acceleration and jerk are finite";
        let at_one_second = Motion {
            duration: 1.0,
            ..motion
        };
        if at_one_second.peaks_finite() {
            Err(Error::invalid(
                "duration",
                duration,
                format!("{allowed} (s)"),
            ))
        } else {
            Err(Error::invalid(
                "distance",
                distance,
                format!("{allowed} (mm)"),
            ))
        }
    }

    fn peaks_finite(&self) -> bool {
        let peaks = [
            self.peak_velocity(),
            self.peak_acceleration(),
            self.peak_jerk(),
        ];
        peaks.iter().all(|p| p.is_finite())
    }

    /// The shortest motion whose peak speed is `v_max` (mm/s): T = V̂·|S|/v_max
    /// (T = 1.875·|S|/v_max for the quintic). A zero distance is refused: its duration
    /// would be zero.
    pub fn from_peak_velocity(profile: Profile, distance: f64, v_max: f64) -> Result<Self> {
        finite("distance", distance)?;
        positive("v_max", v_max, "mm/s")?;
        nonzero_distance(distance)?;
        let duration = profile.peak_velocity() * distance.abs() / v_max;
        sized_by("v_max", v_max, "mm/s", duration)?;
        Self::new(profile, distance, duration)
    }

    /// The shortest motion whose peak |acceleration| is `a_max` (mm/s²):
    /// T = √(Â·|S|/a_max) (paper eq. 6, Â = 10/√3 for the quintic).
    pub fn from_peak_acceleration(profile: Profile, distance: f64, a_max: f64) -> Result<Self> {
        finite("distance", distance)?;
        positive("a_max", a_max, "mm/s^2")?;
        nonzero_distance(distance)?;
        let duration = (profile.peak_acceleration() * distance.abs() / a_max).sqrt();
        sized_by("a_max", a_max, "mm/s^2", duration)?;
        Self::new(profile, distance, duration)
    }

    /// The shortest motion that respects both limits: the longer of the two durations.
    pub fn from_limits(profile: Profile, distance: f64, v_max: f64, a_max: f64) -> Result<Self> {
        let by_v = Self::from_peak_velocity(profile, distance, v_max)?;
        let by_a = Self::from_peak_acceleration(profile, distance, a_max)?;
        Self::new(profile, distance, by_v.duration.max(by_a.duration))
    }

    /// The motion law.
    pub fn profile(&self) -> Profile {
        self.profile
    }
    /// Signed distance, mm.
    pub fn distance(&self) -> f64 {
        self.distance
    }
    /// Duration, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// Peak |velocity|, mm/s.
    pub fn peak_velocity(&self) -> f64 {
        self.profile.peak_velocity() * self.distance.abs() / self.duration
    }
    /// Peak |acceleration|, mm/s².
    pub fn peak_acceleration(&self) -> f64 {
        self.profile.peak_acceleration() * self.distance.abs() / (self.duration * self.duration)
    }
    /// Peak |jerk|, mm/s³.
    pub fn peak_jerk(&self) -> f64 {
        self.profile.peak_jerk() * self.distance.abs() / self.duration.powi(3)
    }

    /// (s, v, a, j) at time `t` s, from the closed form. Before 0 and after the duration
    /// the end state is held (zero rates).
    #[inline(always)]
    pub fn eval(&self, t: f64) -> [f64; 4] {
        let inv_t = 1.0 / self.duration;
        let [h, v, a, j] = self.profile.eval(t * inv_t);
        let s = self.distance;
        [
            s * h,
            s * v * inv_t,
            s * a * inv_t * inv_t,
            s * j * inv_t * inv_t * inv_t,
        ]
    }

    /// Sample at every time of `t` into the four output slices (each as long as `t`).
    pub fn sample_into(
        &self,
        t: &[f64],
        s: &mut [f64],
        v: &mut [f64],
        a: &mut [f64],
        j: &mut [f64],
    ) {
        for (i, &ti) in t.iter().enumerate() {
            let [si, vi, ai, ji] = self.eval(ti);
            s[i] = si;
            v[i] = vi;
            a[i] = ai;
            j[i] = ji;
        }
    }
}

fn nonzero_distance(distance: f64) -> Result<()> {
    if distance == 0.0 {
        return Err(crate::Error::invalid(
            "distance",
            distance,
            "non-zero when sizing by a limit (give a duration for a dwell)",
        ));
    }
    Ok(())
}

/// A duration computed from a limit must be finite and > 0: when it is not, the limit
/// (1e-320 mm/s, or 1e308 for a tiny distance) is what the user must change.
fn sized_by(name: &str, limit: f64, unit: &str, duration: f64) -> Result<()> {
    if duration.is_finite() && duration > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            limit,
            format!("a limit giving a finite duration > 0 s for this distance ({unit})"),
        ))
    }
}
