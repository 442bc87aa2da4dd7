//! The gate-shaped ("door") pick-and-place path P1→P2→P3→P4 (paper Fig. 2): lift from the
//! start, traverse, lower onto the end point. Each segment is a rest-to-rest [`Motion`]
//! along its own straight line, started at its own time. Consecutive segments may overlap
//! (the next starts before the previous ends): the position is the sum of the segments'
//! displacements, so position, velocity and acceleration stay continuous through any
//! overlap, and the corner is rounded instead of stopped at.

use super::motion::Motion;
use super::profile::Profile;
use crate::error::{finite, non_negative, positive, Error, Result};

/// One segment: a motion along `direction` (unit vector, or zero for a zero-length
/// segment) starting at `start_time` s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GateSegment {
    /// The rest-to-rest motion; its distance is the segment's length in mm (≥ 0).
    pub motion: Motion,
    /// Unit direction of travel (zero for a zero-length segment).
    pub direction: [f64; 3],
    /// Time the segment starts, s.
    pub start_time: f64,
}

/// The three-segment gate path (lift, traverse, lower).
#[derive(Debug, Clone, PartialEq)]
pub struct GatePath {
    start: [f64; 3],
    end: [f64; 3],
    lift: f64,
    lower: f64,
    overlaps: [f64; 2],
    segments: [GateSegment; 3],
}

fn check_point(name: &str, p: [f64; 3]) -> Result<[f64; 3]> {
    for (k, &c) in p.iter().enumerate() {
        if !c.is_finite() {
            return Err(Error::invalid(
                format!("{name}[{k}]"),
                c,
                "a finite coordinate in mm",
            ));
        }
    }
    Ok(p)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    if n == 0.0 {
        [0.0; 3]
    } else {
        [a[0] / n, a[1] / n, a[2] / n]
    }
}

impl GatePath {
    /// A gate path from `start` to `end` (mm), lifting `lift` mm (+z) first and lowering
    /// `lower` mm onto the end, the three segments taking `durations` s, consecutive
    /// segments overlapping by `overlaps` s (0 for a stop at each corner).
    ///
    /// An overlap must be shorter than both segments it joins.
    pub fn new(
        profile: Profile,
        start: [f64; 3],
        end: [f64; 3],
        lift: f64,
        lower: f64,
        durations: [f64; 3],
        overlaps: [f64; 2],
    ) -> Result<Self> {
        check_point("start", start)?;
        check_point("end", end)?;
        non_negative("lift", lift, "mm")?;
        non_negative("lower", lower, "mm")?;
        let names = [
            "durations[0] (lift)",
            "durations[1] (traverse)",
            "durations[2] (lower)",
        ];
        for (name, &d) in names.iter().zip(durations.iter()) {
            positive(name, d, "s")?;
        }
        for (k, &o) in overlaps.iter().enumerate() {
            non_negative(&format!("overlaps[{k}]"), o, "s")?;
            let limit = durations[k].min(durations[k + 1]);
            if o >= limit {
                return Err(Error::invalid(
                    format!("overlaps[{k}]"),
                    o,
                    format!("in [0, {limit}) s: shorter than both segments it joins"),
                ));
            }
        }
        let p2 = [start[0], start[1], start[2] + lift];
        let p3 = [end[0], end[1], end[2] + lower];
        let legs = [sub(p2, start), sub(p3, p2), sub(end, p3)];
        let t1 = 0.0;
        let t2 = durations[0] - overlaps[0];
        let t3 = t2 + durations[1] - overlaps[1];
        let starts = [t1, t2, t3];
        let mut segments = [GateSegment {
            motion: Motion::new(profile, 0.0, 1.0)?,
            direction: [0.0; 3],
            start_time: 0.0,
        }; 3];
        for k in 0..3 {
            let length = finite("segment length", norm(legs[k]))?;
            segments[k] = GateSegment {
                motion: Motion::new(profile, length, durations[k])
                    .map_err(|e| e.renamed(&[("duration", names[k])]))?,
                direction: unit(legs[k]),
                start_time: starts[k],
            };
        }
        Ok(GatePath {
            start,
            end,
            lift,
            lower,
            overlaps,
            segments,
        })
    }

    /// A gate path whose segment durations are the shortest that keep every axis within
    /// `v_max` (mm/s) and `a_max` (mm/s²) per axis, blended at the corners by `blend`
    /// (a fraction in [0, 1) of the shorter segment at each corner).
    ///
    /// Overlapping segments add on any axis they share; the blend is shrunk (by bisection)
    /// until the sampled per-axis peaks of the whole path respect the limits, so the
    /// limits hold for the returned path, not just for its segments.
    #[allow(clippy::too_many_arguments)] // the arguments of `new`, with limits for durations
    pub fn from_limits(
        profile: Profile,
        start: [f64; 3],
        end: [f64; 3],
        lift: f64,
        lower: f64,
        v_max: [f64; 3],
        a_max: [f64; 3],
        blend: f64,
    ) -> Result<Self> {
        check_point("start", start)?;
        check_point("end", end)?;
        non_negative("lift", lift, "mm")?;
        non_negative("lower", lower, "mm")?;
        for k in 0..3 {
            positive(&format!("v_max[{k}]"), v_max[k], "mm/s")?;
            positive(&format!("a_max[{k}]"), a_max[k], "mm/s^2")?;
        }
        if !(blend.is_finite() && (0.0..1.0).contains(&blend)) {
            return Err(Error::invalid(
                "blend",
                blend,
                "in [0, 1): a fraction of the shorter segment",
            ));
        }
        let p2 = [start[0], start[1], start[2] + lift];
        let p3 = [end[0], end[1], end[2] + lower];
        let legs = [sub(p2, start), sub(p3, p2), sub(end, p3)];
        // A segment's duration: the longest any axis needs. A zero-length segment still
        // gets a small positive duration so the path stays well formed.
        let mut durations = [0.0; 3];
        for (k, leg) in legs.iter().enumerate() {
            let mut t: f64 = 0.0;
            for ax in 0..3 {
                let d = leg[ax].abs();
                if d > 0.0 {
                    t = t.max(profile.peak_velocity() * d / v_max[ax]);
                    t = t.max((profile.peak_acceleration() * d / a_max[ax]).sqrt());
                }
            }
            if !t.is_finite() {
                // A limit so small the time overflows: name the limits, not a duration.
                return Err(Error::invalid(
                    "v_max, a_max",
                    format!("{v_max:?} mm/s, {a_max:?} mm/s^2"),
                    format!("limits that move segment {k} in a finite time"),
                ));
            }
            durations[k] = if t > 0.0 { t } else { 1e-3 };
        }
        let build = |scale: f64| {
            let o = [
                scale * blend * durations[0].min(durations[1]),
                scale * blend * durations[1].min(durations[2]),
            ];
            GatePath::new(profile, start, end, lift, lower, durations, o)
        };
        // Sampled peaks can miss a sum's true peak by the grid's curvature error (< 1e-5
        // relative at 20 001 samples), hence the 1e-4 margin. Scale 0 needs no check: each
        // segment alone meets its limits exactly, by construction.
        let within = |path: &GatePath| {
            let (v, a) = path.sampled_peaks(20_001);
            (0..3).all(|k| v[k] <= v_max[k] * (1.0 - 1e-4) && a[k] <= a_max[k] * (1.0 - 1e-4))
        };
        let full = build(1.0)?;
        if within(&full) {
            return Ok(full);
        }
        // Bisection on the overlap scale: 0 always satisfies the limits (segments alone do).
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if within(&build(mid)?) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        build(lo)
    }

    /// Start point P1, mm.
    pub fn start(&self) -> [f64; 3] {
        self.start
    }
    /// End point P4, mm.
    pub fn end(&self) -> [f64; 3] {
        self.end
    }
    /// Lift height S1, mm.
    pub fn lift(&self) -> f64 {
        self.lift
    }
    /// Lowering height S3, mm.
    pub fn lower(&self) -> f64 {
        self.lower
    }
    /// Overlaps between segments 1–2 and 2–3, s.
    pub fn overlaps(&self) -> [f64; 2] {
        self.overlaps
    }
    /// The three segments (lift, traverse, lower).
    pub fn segments(&self) -> &[GateSegment; 3] {
        &self.segments
    }
    /// The motion law shared by the segments.
    pub fn profile(&self) -> Profile {
        self.segments[0].motion.profile()
    }
    /// Segment durations, s.
    pub fn durations(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| self.segments[k].motion.duration())
    }
    /// Total duration: the end of the last segment to finish, s.
    pub fn duration(&self) -> f64 {
        self.segments
            .iter()
            .map(|s| s.start_time + s.motion.duration())
            .fold(0.0, f64::max)
    }

    /// Position, velocity and acceleration (mm, mm/s, mm/s²) at time `t` s.
    #[inline(always)]
    pub fn eval(&self, t: f64) -> [[f64; 3]; 3] {
        let mut p = self.start;
        let mut v = [0.0; 3];
        let mut a = [0.0; 3];
        for seg in &self.segments {
            let [s, sd, sdd, _] = seg.motion.eval(t - seg.start_time);
            for k in 0..3 {
                let d = seg.direction[k];
                p[k] += d * s;
                v[k] += d * sd;
                a[k] += d * sdd;
            }
        }
        [p, v, a]
    }

    /// Sample at every time of `t` into row-major (N, 3) slices `p`, `v`, `a`.
    pub fn sample_into(&self, t: &[f64], p: &mut [f64], v: &mut [f64], a: &mut [f64]) {
        let rows = p
            .chunks_exact_mut(3)
            .zip(v.chunks_exact_mut(3))
            .zip(a.chunks_exact_mut(3));
        for (&ti, ((pr, vr), ar)) in t.iter().zip(rows) {
            let [pi, vi, ai] = self.eval(ti);
            pr.copy_from_slice(&pi);
            vr.copy_from_slice(&vi);
            ar.copy_from_slice(&ai);
        }
    }

    /// Per-axis peaks of |velocity| and |acceleration| over `n` evenly spaced samples of
    /// the whole path (n ≥ 2).
    pub fn sampled_peaks(&self, n: usize) -> ([f64; 3], [f64; 3]) {
        let n = n.max(2);
        let total = self.duration();
        let mut vmax = [0.0f64; 3];
        let mut amax = [0.0f64; 3];
        for i in 0..n {
            let t = total * i as f64 / (n - 1) as f64;
            let [_, v, a] = self.eval(t);
            for k in 0..3 {
                vmax[k] = vmax[k].max(v[k].abs());
                amax[k] = amax[k].max(a[k].abs());
            }
        }
        (vmax, amax)
    }
}
