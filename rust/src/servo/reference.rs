//! Joint references: the desired angle q (with q̇, q̈) at any time.

use super::drive::MAX_LANES;
use super::value::Value;
use crate::error::{Error, Result};

/// A joint reference: angle (joint units: mm for a carriage, deg for a revolute joint),
/// rate and acceleration at time t (s). Implementations must be deterministic.
pub trait Reference: Sync {
    /// (q, q̇, q̈) at time `t` s.
    fn eval(&self, t: f64) -> [f64; 3];
    /// q at time `t` s alone (what a loop without feedforward reads); override when it is
    /// cheaper than [`Reference::eval`].
    fn position(&self, t: f64) -> f64 {
        self.eval(t)[0]
    }
    /// [`Reference::eval`] at each of `ts`, into `out` (as long): a run reads its
    /// reference a block of steps at a time, one call a block.
    fn eval_many(&self, ts: &[f64], out: &mut [[f64; 3]]) {
        for (o, &t) in out.iter_mut().zip(ts) {
            *o = self.eval(t);
        }
    }
    /// [`Reference::position`] at each of `ts`, into `out` (as long).
    fn position_many(&self, ts: &[f64], out: &mut [f64]) {
        for (o, &t) in out.iter_mut().zip(ts) {
            *o = self.position(t);
        }
    }
    /// Whether q̈ is the reference's own (false for one interpolated linearly, whose q̈ is
    /// zero): a run with acceleration feedforward needs it.
    fn knows_acceleration(&self) -> bool {
        true
    }
    /// The reference as a [`LegPath`] table, when it is one (a batch then reads its
    /// lanes' tables together instead of calling each through the trait).
    fn leg_path(&self) -> Option<&LegPath> {
        None
    }
    /// First time the reference is defined, s.
    fn start(&self) -> f64;
    /// Last time the reference is defined, s.
    fn end(&self) -> f64;
}

/// A reference from samples (t_i, q_i), interpolated linearly: q̇ is the slope of the
/// segment and q̈ = 0, so acceleration feedforward has nothing to read (a run with it is
/// refused, see [`Reference::knows_acceleration`]). With the rates q̇_i as well
/// ([`Sampled::with_rates`]) the interpolation is cubic Hermite on (q, q̇), and q̈ is the
/// cubic's second derivative, or, given q̈_i too, interpolated linearly between them (as
/// in [`LegPath`]). Times must be strictly increasing. A uniform grid is found in O(1).
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled {
    t: Vec<f64>,
    q: Vec<f64>,
    /// With rates: per segment, the Hermite cubic in powers of s ∈ [0, 1] ([`hermite`]).
    cubics: Option<Vec<[f64; 4]>>,
    qdd: Option<Vec<f64>>,
    uniform: Option<f64>,
}

/// The cubic Hermite segment from (p₀, m₀) to (p₁, m₁), m the rates times the segment's
/// length, as [c₀, c₁, c₂, c₃] of q(s) = c₀ + s(c₁ + s(c₂ + s c₃)), s ∈ [0, 1].
fn hermite(p0: f64, p1: f64, m0: f64, m1: f64) -> [f64; 4] {
    [
        p0,
        m0,
        3.0 * (p1 - p0) - 2.0 * m0 - m1,
        2.0 * (p0 - p1) + m0 + m1,
    ]
}

/// An error unless `v` has `n` finite entries (`name`: the parameter, `what`: its kind).
fn finite_samples(name: &str, v: &[f64], n: usize, what: &str) -> Result<()> {
    if v.len() != n {
        return Err(Error::invalid(
            name,
            format!("{} samples", v.len()),
            format!("as many samples as t ({n})"),
        ));
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(k) => Err(Error::invalid(format!("{name}[{k}]"), v[k], what)),
        None => Ok(()),
    }
}

impl Sampled {
    /// Validate and build: at least 2 samples, finite, `t` strictly increasing.
    pub fn new(t: Vec<f64>, q: Vec<f64>) -> Result<Self> {
        Self::with_rates(t, q, None, None)
    }

    /// As [`Sampled::new`], with the rates `qd` (joint units/s) and accelerations `qdd`
    /// (joint units/s²) at the same times, when known (the planner's, say): q̈ then needs
    /// q̇, since the cubic between the samples is built from (q, q̇).
    pub fn with_rates(
        t: Vec<f64>,
        q: Vec<f64>,
        qd: Option<Vec<f64>>,
        qdd: Option<Vec<f64>>,
    ) -> Result<Self> {
        finite_samples("q_ref", &q, t.len(), "a finite angle")?;
        if t.len() < 2 {
            return Err(Error::invalid(
                "t",
                format!("{} samples", t.len()),
                "at least 2 samples",
            ));
        }
        crate::error::sample_count("t", t.len())?;
        if let Some(v) = &qd {
            finite_samples("q_dot_ref", v, t.len(), "a finite rate")?;
        }
        if let Some(v) = &qdd {
            if qd.is_none() {
                return Err(Error::invalid(
                    "q_ddot_ref",
                    "accelerations without rates",
                    "q_dot_ref given too (the interpolating cubic is built from q and q̇)",
                ));
            }
            finite_samples("q_ddot_ref", v, t.len(), "a finite acceleration")?;
        }
        for (k, &ti) in t.iter().enumerate() {
            if !ti.is_finite() {
                return Err(Error::invalid(format!("t[{k}]"), ti, "a finite time in s"));
            }
            if k > 0 && ti <= t[k - 1] {
                return Err(Error::invalid(
                    format!("t[{k}]"),
                    ti,
                    format!("strictly increasing times (> t[{}] = {})", k - 1, t[k - 1]),
                ));
            }
        }
        let n = t.len();
        let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
        let uniform = t
            .iter()
            .enumerate()
            .all(|(k, &ti)| (ti - (t[0] + k as f64 * dt)).abs() <= 1e-9 * dt)
            .then_some(dt);
        let cubics = qd.map(|qd| {
            (0..n - 1)
                .map(|k| {
                    let h = t[k + 1] - t[k];
                    hermite(q[k], q[k + 1], h * qd[k], h * qd[k + 1])
                })
                .collect()
        });
        Ok(Sampled {
            t,
            q,
            cubics,
            qdd,
            uniform,
        })
    }
    /// One reference per distinct row of the (`rows` × len(t)) arrays of angles `q`, and
    /// of rates `qd` and accelerations `qdd` when given, on the shared times `t`; and the
    /// index of each row's reference. Rows equal bit for bit share one reference (a batch
    /// then reads it once a step for all its lanes); they are matched through a hash of
    /// their bits, one pass for many rows.
    pub fn distinct_rows(
        t: &[f64],
        q: &[f64],
        qd: Option<&[f64]>,
        qdd: Option<&[f64]>,
        rows: usize,
    ) -> Result<(Vec<Sampled>, Vec<usize>)> {
        let cols = t.len();
        crate::error::sample_count("q_ref", rows.saturating_mul(cols))?;
        for (name, a) in [("q_ref", Some(q)), ("q_dot_ref", qd), ("q_ddot_ref", qdd)] {
            if let Some(a) = a.filter(|a| a.len() != rows * cols) {
                return Err(Error::invalid(
                    name,
                    format!("{} values", a.len()),
                    format!("one row per cascade over t: {rows} x {cols}"),
                ));
            }
        }
        let row = |a: &[f64], i: usize| a[i * cols..(i + 1) * cols].to_vec();
        let mut refs: Vec<Sampled> = Vec::new();
        let mut of_row = Vec::with_capacity(rows);
        let mut seen: std::collections::HashMap<Vec<u64>, usize> = Default::default();
        for i in 0..rows {
            let bits: Vec<u64> = [Some(q), qd, qdd]
                .into_iter()
                .flatten()
                .flat_map(|a| a[i * cols..(i + 1) * cols].iter().map(|v| v.to_bits()))
                .collect();
            let k = match seen.get(&bits) {
                Some(&k) => k,
                None => {
                    let r = Sampled::with_rates(
                        t.to_vec(),
                        row(q, i),
                        qd.map(|a| row(a, i)),
                        qdd.map(|a| row(a, i)),
                    )?;
                    refs.push(r);
                    seen.insert(bits, refs.len() - 1);
                    refs.len() - 1
                }
            };
            of_row.push(k);
        }
        Ok((refs, of_row))
    }

    /// The sample times, s.
    pub fn times(&self) -> &[f64] {
        &self.t
    }
    /// The sampled angles.
    pub fn values(&self) -> &[f64] {
        &self.q
    }
    /// The spacing when the grid is uniform.
    pub fn uniform_step(&self) -> Option<f64> {
        self.uniform
    }
    fn segment(&self, t: f64) -> usize {
        let n = self.t.len();
        let k = match self.uniform {
            Some(dt) => ((t - self.t[0]) / dt).floor().max(0.0) as usize,
            None => self.t.partition_point(|&ti| ti <= t).saturating_sub(1),
        };
        k.min(n - 2)
    }
}

impl Reference for Sampled {
    fn eval(&self, t: f64) -> [f64; 3] {
        let n = self.t.len();
        let Some(cubics) = &self.cubics else {
            // Held at rest outside the samples.
            if t <= self.t[0] {
                return [self.q[0], 0.0, 0.0];
            }
            if t >= self.t[n - 1] {
                return [self.q[n - 1], 0.0, 0.0];
            }
            let k = self.segment(t);
            let (t0, t1) = (self.t[k], self.t[k + 1]);
            let slope = (self.q[k + 1] - self.q[k]) / (t1 - t0);
            return [self.q[k] + slope * (t - t0), slope, 0.0];
        };
        // With rates, outside the samples is the end sample (the cubic's q̈ there).
        let t = t.clamp(self.t[0], self.t[n - 1]);
        let k = self.segment(t);
        let (t0, dt) = (self.t[k], self.t[k + 1] - self.t[k]);
        let [c0, c1, c2, c3] = cubics[k];
        let s = (t - t0) / dt;
        let q = c0 + s * (c1 + s * (c2 + s * c3));
        let rate = (c1 + s * (2.0 * c2 + s * (3.0 * c3))) / dt;
        let acc = match &self.qdd {
            Some(a) => a[k] + s * (a[k + 1] - a[k]),
            None => (2.0 * c2 + s * (6.0 * c3)) / (dt * dt),
        };
        [q, rate, acc]
    }
    fn knows_acceleration(&self) -> bool {
        self.cubics.is_some()
    }
    fn start(&self) -> f64 {
        self.t[0]
    }
    fn end(&self) -> f64 {
        self.t[self.t.len() - 1]
    }
}

/// A reference given by a closure over [start, end] (for analytic references from the
/// planner and kinematics, and for tests).
pub struct FnReference<F: Fn(f64) -> [f64; 3] + Sync> {
    /// (q, q̇, q̈) at t.
    pub f: F,
    /// Start, s.
    pub start: f64,
    /// End, s.
    pub end: f64,
}

impl<F: Fn(f64) -> [f64; 3] + Sync> Reference for FnReference<F> {
    fn eval(&self, t: f64) -> [f64; 3] {
        (self.f)(t.clamp(self.start, self.end))
    }
    fn start(&self) -> f64 {
        self.start
    }
    fn end(&self) -> f64 {
        self.end
    }
}

/// The paper's joint-space reference built inside Rust: one axis of the planner's
/// motion, a 0 → `distance` quintic over [t0, t0 + duration], held before and after.
/// Used by the benches, and by Rust callers that need no kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuinticMove {
    /// Start of the move, s.
    pub t0: f64,
    /// Duration of the move, s.
    pub duration: f64,
    /// Initial angle.
    pub from: f64,
    /// Final angle.
    pub to: f64,
    /// Span of the reference, s.
    pub horizon: f64,
}

impl Reference for QuinticMove {
    fn position(&self, t: f64) -> f64 {
        // `eval`'s q alone (the same bits): from + s·h(g).
        let g = ((t - self.t0) / self.duration).clamp(0.0, 1.0);
        self.from + (self.to - self.from) * crate::planner::Profile::Quintic.eval(g)[0]
    }
    fn eval(&self, t: f64) -> [f64; 3] {
        let s = self.to - self.from;
        let g = ((t - self.t0) / self.duration).clamp(0.0, 1.0);
        let inside = t > self.t0 && t < self.t0 + self.duration;
        let [h, v, a, _] = crate::planner::Profile::Quintic.eval(g);
        // Both rates computed and one chosen, not branched on: the loop of `eval_many`
        // then runs without a branch a step.
        let (v, a) = (
            s * v / self.duration,
            s * a / (self.duration * self.duration),
        );
        let held = |x: f64| if inside { x } else { 0.0 };
        [self.from + s * h, held(v), held(a)]
    }
    fn start(&self) -> f64 {
        0.0
    }
    fn end(&self) -> f64 {
        self.horizon
    }
}

/// One leg's joint reference along a planned path through a robot's kinematics.
///
/// Built from the closed form (planner → kinematics) and checked reachable at every node
/// of a 10⁻⁵ s grid; evaluated by cubic Hermite interpolation of (q, q̇) between those
/// nodes (q̈ linear), which costs a few ns instead of a kinematic solve per step. The
/// interpolation error is below h⁴/384 · max|q⁗| ≈ 10⁻¹⁴ mm on the paper's path. Each
/// interval stores its cubic's Taylor coefficients and q̈ at both ends, one 48-byte
/// record, so an evaluation reads one record and runs two short Horner chains.
#[derive(Debug, Clone)]
pub struct LegPath {
    t0: f64,
    h: f64,
    /// Per interval k: q(s) = c₀ + s(c₁ + s(c₂ + s c₃)) for s ∈ [0, 1], q̈ at s = 0, 1.
    cells: Vec<[f64; 6]>,
}

/// Node spacing of [`LegPath`], s.
pub const LEG_PATH_STEP_S: f64 = 1e-5;

impl LegPath {
    /// Tabulate `leg` over its path's duration.
    pub fn new<K: crate::kinematics::Kinematics>(
        leg: &crate::kinematics::LegReference<K>,
    ) -> Result<Self> {
        let [table] = Self::legs(leg, [leg.leg()], leg.duration())?;
        Ok(table)
    }

    /// Legs `which` (1, 2 or 3 each) of `reference`'s robot along its path (its own leg
    /// aside), tabulated over [0, `span_s`] s in one pass: the robot's joint rates are
    /// solved once a node for all of them. Past the path's duration the path holds its
    /// end, so a span longer than the path covers a run that outlasts the motion. Each
    /// table is [`LegPath::new`]'s bit for bit when `span_s` is the path's duration.
    pub fn legs<K: crate::kinematics::Kinematics, const L: usize>(
        reference: &crate::kinematics::LegReference<K>,
        which: [usize; L],
        span_s: f64,
    ) -> Result<[Self; L]> {
        if let Some(&leg) = which.iter().find(|l| !(1..=3).contains(*l)) {
            return Err(Error::invalid("leg", leg, "1, 2 or 3"));
        }
        if !(span_s.is_finite() && span_s > 0.0) {
            return Err(Error::invalid("span", span_s, "a finite duration > 0 s"));
        }
        let n = ((span_s / LEG_PATH_STEP_S).ceil() as usize).max(1);
        crate::error::sample_count("path nodes", n + 1)?;
        let h = span_s / n as f64;
        let mut nodes: [Vec<[f64; 3]>; L] = std::array::from_fn(|_| Vec::with_capacity(n + 1));
        for i in 0..=n {
            let r = reference.all_legs(i as f64 * h)?;
            for (legs, &leg) in nodes.iter_mut().zip(&which) {
                legs.push([r[0][leg - 1], r[1][leg - 1], r[2][leg - 1]]);
            }
        }
        Ok(nodes.map(|legs| Self::from_nodes(0.0, h, &legs)))
    }

    /// From (q, q̇, q̈) at the nodes t₀ + i·h (at least two nodes).
    fn from_nodes(t0: f64, h: f64, nodes: &[[f64; 3]]) -> Self {
        let cells = nodes
            .windows(2)
            .map(|w| {
                let [c0, c1, c2, c3] = hermite(w[0][0], w[1][0], w[0][1] * h, w[1][1] * h);
                [c0, c1, c2, c3, w[0][2], w[1][2]]
            })
            .collect();
        LegPath { t0, h, cells }
    }

    /// The interval k holding `t` and the fraction s ∈ [0, 1] in it; times outside the
    /// table (and NaN) clip to its ends.
    #[inline]
    fn locate(&self, t: f64) -> (&[f64; 6], f64) {
        let n = self.cells.len();
        let x = (t - self.t0) / self.h;
        let x = if x > 0.0 { x } else { 0.0 }; // NaN → 0
        let x = if x < n as f64 { x } else { n as f64 };
        let k = (x as usize).min(n - 1);
        (&self.cells[k], x - k as f64)
    }
}

/// q(s) of a [`LegPath`] cell, the one expression [`interpolate`] and `position` share.
#[inline(always)]
fn cubic<T: Value>(c: &[T; 6], s: T) -> T {
    c[0] + s * (c[1] + s * (c[2] + s * c[3]))
}

/// (q, q̇, q̈) of a [`LegPath`] cell at fraction `s`, the interval `h` s long: one body for a
/// single run (`f64`) and a batch's lanes, so each lane gets the single run's bits.
#[inline(always)]
fn interpolate<T: Value>(c: [T; 6], s: T, h: T) -> [T; 3] {
    let dq = (c[1] + s * (c[2] * 2.0 + s * (c[3] * 3.0))) / h;
    [cubic(&c, s), dq, c[4] + s * (c[5] - c[4])]
}

/// `paths`' (q, q̇, q̈) at `t` s, one path a lane (q alone unless `rates`): each lane
/// located on its own table, then interpolated together; a lane's values are its
/// path's [`Reference::eval`] bit for bit.
#[inline(always)]
pub(crate) fn leg_paths_at<T: Value>(paths: &[&LegPath], t: f64, rates: bool) -> [T; 3] {
    let mut cells = [[0.0; 6]; MAX_LANES];
    let (mut s, mut h) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
    for (l, p) in paths.iter().enumerate().take(T::LANES) {
        let (c, sl) = p.locate(t);
        (cells[l], s[l], h[l]) = (*c, sl, p.h);
    }
    let c: [T; 6] = std::array::from_fn(|i| T::from_fn(|l| cells[l][i]));
    let s = T::from_fn(|l| s[l]);
    if rates {
        interpolate(c, s, T::from_fn(|l| h[l]))
    } else {
        [cubic(&c, s), T::splat(0.0), T::splat(0.0)]
    }
}

impl Reference for LegPath {
    #[inline]
    fn eval(&self, t: f64) -> [f64; 3] {
        let (c, s) = self.locate(t);
        interpolate(*c, s, self.h)
    }
    #[inline]
    fn position(&self, t: f64) -> f64 {
        let (c, s) = self.locate(t);
        cubic(c, s)
    }
    fn leg_path(&self) -> Option<&LegPath> {
        Some(self)
    }
    fn start(&self) -> f64 {
        self.t0
    }
    fn end(&self) -> f64 {
        self.t0 + self.h * self.cells.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::servo::value::Lanes;

    /// A batch reads its lanes' tables together ([`leg_paths_at`]): each lane gets its
    /// table's own `eval` (with rates) or `position` (without) bit for bit, on tables of
    /// different spacings and lengths, inside, outside and at NaN.
    #[test]
    fn lanes_read_their_tables_with_the_single_reads_bits() {
        let table = |l: usize| {
            let (h, n) = (1e-5 * (1.0 + 0.1 * l as f64), 20 + 3 * l);
            let nodes: Vec<[f64; 3]> = (0..=n)
                .map(|i| {
                    let x = i as f64 * 0.37 + l as f64;
                    [x.sin(), 1e3 * x.cos(), -1e5 * x.sin()]
                })
                .collect();
            LegPath::from_nodes(0.0, h, &nodes)
        };
        let paths: Vec<LegPath> = (0..MAX_LANES).map(table).collect();
        let refs: Vec<&LegPath> = paths.iter().collect();
        for k in -3..400 {
            let t = if k == -3 { f64::NAN } else { k as f64 * 7.3e-7 };
            let [q, qd, qdd]: [Lanes<MAX_LANES>; 3] = leg_paths_at(&refs, t, true);
            let [p, ..]: [Lanes<MAX_LANES>; 3] = leg_paths_at(&refs, t, false);
            for (l, path) in paths.iter().enumerate() {
                let want = path.eval(t).map(f64::to_bits);
                assert_eq!(
                    [q[l], qd[l], qdd[l]].map(f64::to_bits),
                    want,
                    "lane {l}, t {t}"
                );
                assert_eq!(
                    p[l].to_bits(),
                    path.position(t).to_bits(),
                    "lane {l}, t {t}"
                );
            }
        }
    }
}
