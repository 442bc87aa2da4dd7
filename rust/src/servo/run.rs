//! Running the cascade: a prepared [`Servo`] (validated, realised, stability-checked) and
//! its two steppers, the exact closed-loop discretisation and the sampled-data loop.
//! Recording is decoupled from stepping: a run stores only the samples it is asked for.

// Index loops over small fixed-size arrays read as the matrix algebra they implement.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, SMatrix, SVector};

use super::config::{
    ratio, AntiWindup, Controller, EcSource, InputScaling, IntegralForm, Method, OutputScaling,
    ServoConfig,
};
use super::lti::discretise;
use super::metrics::{compute, Metrics};
use super::model::{
    closed_loop, continuous_abscissa, max_stable_step, sampled_radius, Gains, Plant, Sampling,
};
use super::noise::Xoshiro256pp;
use super::reference::Reference;
use super::schedule::GainSchedule;
use crate::error::{sample_count, Error, Result};
use crate::interrupt::Cancel;

/// Which samples a run keeps.
#[derive(Debug, Clone, Copy)]
pub enum Record<'a> {
    /// Every k-th step from the start (k ≥ 1), and the final time.
    Every(usize),
    /// These times, s (strictly increasing, inside the run). The exact method steps onto
    /// each; the sampled method interpolates linearly between the two steps around it.
    Times(&'a [f64]),
}

/// What a run recorded, one entry per recorded time. Angles in motor degrees, speeds in
/// deg/s, u in the controller's output units.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Response {
    /// Time, s.
    pub t: Vec<f64>,
    /// Reference r = transmission · q_ref.
    pub reference: Vec<f64>,
    /// Motor angle θ.
    pub output: Vec<f64>,
    /// Tracking error θ − r.
    pub error: Vec<f64>,
    /// Motor speed w = θ'.
    pub speed: Vec<f64>,
    /// Speed reference w_r (position controller output).
    pub speed_reference: Vec<f64>,
    /// Speed error e = w_r − w (the fuzzy PI's input).
    pub speed_error: Vec<f64>,
    /// Controller output u (after saturation).
    pub u: Vec<f64>,
    /// Speed PI gain K_P in use.
    pub kp: Vec<f64>,
    /// Speed PI gain K_I in use.
    pub ki: Vec<f64>,
    /// Steps taken.
    pub steps: u64,
    /// Swings of K_P between the bottom and top quarters of the range its schedule allows,
    /// counted at every gain update (a Schmitt trigger, in the run); 0 for a fixed-gain PI.
    pub kp_swings: u64,
    /// Time of the first swing, s.
    pub kp_first_swing_s: Option<f64>,
}

/// Counts the swings of K_P on every gain update: passages from the bottom quarter of the
/// range the schedule allows, [K_P0 + ΔK_P,min, K_P0 + ΔK_P,max], to the top quarter or
/// back (a Schmitt trigger: a gain that wanders about one threshold is not counted).
/// Why in the run: the paper's fuzzy PI falls into a limit cycle at the inner loop's
/// ≈ 97 kHz, two swings a period, which any recording coarser than ≈ 2.5·10⁻⁶ s aliases.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Swings {
    low: f64,
    high: f64,
    side: i8,
    count: u64,
    first: f64,
}

impl Swings {
    /// For `servo` under `schedule`; counts nothing when the gains cannot move.
    pub(crate) fn new(servo: &Servo, schedule: &dyn GainSchedule) -> Self {
        let c = servo.config();
        let [bp, _] = schedule.output_bounds();
        let kp0 = servo.gains().kp;
        let (a, b) = (
            kp0 + reading_out(&c.fuzzy, bp[0], c.fuzzy.k_up),
            kp0 + reading_out(&c.fuzzy, bp[1], c.fuzzy.k_up),
        );
        let (lo, hi) = (a.min(b), a.max(b));
        let moving = c.controller == Controller::FuzzyPi && hi > lo;
        Swings {
            low: if moving {
                lo + 0.25 * (hi - lo)
            } else {
                f64::NEG_INFINITY
            },
            high: if moving {
                hi - 0.25 * (hi - lo)
            } else {
                f64::INFINITY
            },
            side: 0,
            count: 0,
            first: f64::NAN,
        }
    }
    /// The gain `kp` read at time `t` s. Branch-free but for the first swing, so a
    /// chattering gain costs no mispredictions.
    #[inline(always)]
    pub(crate) fn update(&mut self, kp: f64, t: f64) {
        let side = (kp > self.high) as i8 - (kp < self.low) as i8;
        // A swing: in one band now, in the other one last time (sides are ±1 or 0).
        let swing = side * self.side < 0;
        self.count += swing as u64;
        self.side = if side != 0 { side } else { self.side };
        if swing && self.count == 1 {
            self.first = t;
        }
    }
    /// Thresholds (bottom, top) of the quarters.
    pub(crate) fn thresholds(&self) -> (f64, f64) {
        (self.low, self.high)
    }
    /// From a batch's lane counters (see [`Swings::update`]).
    pub(crate) fn set(&mut self, count: u64, first: f64) {
        self.count = count;
        self.first = first;
    }
    /// Into the response's fields.
    pub(crate) fn finish(&self, r: &mut Response) {
        r.kp_swings = self.count;
        r.kp_first_swing_s = (self.count > 0).then_some(self.first);
    }
}

pub(crate) const FIELDS: usize = 9;
pub(crate) type Sample = [f64; FIELDS]; // t, r, θ, w, w_r, e, u, K_P, K_I

impl Response {
    pub(crate) fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Response {
            t: v(),
            reference: v(),
            output: v(),
            error: v(),
            speed: v(),
            speed_reference: v(),
            speed_error: v(),
            u: v(),
            kp: v(),
            ki: v(),
            steps: 0,
            kp_swings: 0,
            kp_first_swing_s: None,
        }
    }
    pub(crate) fn push(&mut self, s: &Sample) {
        self.t.push(s[0]);
        self.reference.push(s[1]);
        self.output.push(s[2]);
        self.error.push(s[2] - s[1]);
        self.speed.push(s[3]);
        self.speed_reference.push(s[4]);
        self.speed_error.push(s[5]);
        self.u.push(s[6]);
        self.kp.push(s[7]);
        self.ki.push(s[8]);
    }
    /// The paper's metrics of this response against `reference` (joint units; the
    /// transmission converts) — see [`super::metrics`].
    pub fn metrics(
        &self,
        reference: &dyn Reference,
        transmission: f64,
        options: &super::config::MetricOptions,
    ) -> Result<Metrics> {
        compute(self, reference, transmission, options)
    }
}

/// What the stability check found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    /// Largest real part of the continuous closed loop's poles over the checked gain
    /// sets, rad/s.
    pub continuous_abscissa: f64,
    /// Largest spectral radius of the sampled loop over the checked gain sets (sampled
    /// method only).
    pub sampled_radius: Option<f64>,
    /// Whether the run is stable by this check.
    pub stable: bool,
}

/// A validated, realised servo loop ready to run references.
#[derive(Debug, Clone)]
pub struct Servo {
    config: ServoConfig,
    plant: Plant,
    gains: Gains,
}

/// `x` in the fuzzy universe under the reading of the quantisation factor `k`, before
/// clipping.
#[inline(always)]
fn scaled_in(f: &super::config::FuzzyFactors, x: f64, k: f64) -> f64 {
    match f.input_scaling {
        InputScaling::Multiply => x * k,
        InputScaling::Divide => x / k,
    }
}

#[inline(always)]
pub(crate) fn reading_in(f: &super::config::FuzzyFactors, x: f64, k: f64) -> f64 {
    scaled_in(f, x, k).clamp(-f.input_range, f.input_range)
}

/// [`reading_in`] for one point in a single run: a reading inside the range takes a
/// branch instead of the two comparisons of `clamp`, so that (predicted) it does not
/// wait on them on its way to the lookup. The same value: `clamp` keeps such a reading
/// as it is, and the rest (NaN included) takes `clamp` itself.
#[inline(always)]
fn reading_in_one(f: &super::config::FuzzyFactors, x: f64, k: f64) -> f64 {
    #[cold]
    #[inline(never)]
    fn clipped(q: f64, range: f64) -> f64 {
        q.clamp(-range, range)
    }
    let q = scaled_in(f, x, k);
    if q.abs() <= f.input_range {
        q
    } else {
        clipped(q, f.input_range)
    }
}

#[inline(always)]
pub(crate) fn reading_out(f: &super::config::FuzzyFactors, u: f64, k: f64) -> f64 {
    // The factor first: it does not depend on u, so the division is off the chain from
    // one step's speed error to the next step's gains.
    match f.output_scaling {
        OutputScaling::Raw => k * u,
        OutputScaling::Normalised => (k / f.output_range) * u,
    }
}

/// The rate ec of the speed error the fuzzy PI reads: the model's exact d/dt, or a
/// backward difference over one fuzzy update interval (what a drive computes), low-pass
/// filtered when `ec_filter_s` is set.
pub(crate) struct ErrorRate {
    source: EcSource,
    /// The fuzzy update interval H, s.
    hf: f64,
    prev: f64,
    /// The filter's state and its factor e^(−H/τ) over one update interval (0: none).
    filtered: f64,
    keep: f64,
}

impl ErrorRate {
    /// For the factors `f` and the fuzzy update interval `hf` s. The filter
    /// τ·dy/dt = ec − y is discretised exactly for ec held over each interval:
    /// y⁺ = e^(−H/τ)·y + (1 − e^(−H/τ))·ec.
    pub(crate) fn new(f: &super::config::FuzzyFactors, hf: f64) -> Self {
        let keep = if f.ec_filter_s > 0.0 {
            (-hf / f.ec_filter_s).exp()
        } else {
            0.0
        };
        ErrorRate {
            source: f.ec_source,
            hf,
            prev: f64::NAN,
            filtered: 0.0,
            keep,
        }
    }

    /// ec at this update; `analytic` is evaluated only under [`EcSource::Analytic`].
    #[inline(always)]
    pub(crate) fn next(&mut self, e: f64, analytic: impl FnOnce() -> f64) -> f64 {
        match self.source {
            EcSource::Analytic => analytic(),
            EcSource::Difference => {
                let ec = if self.prev.is_nan() {
                    0.0
                } else {
                    (e - self.prev) / self.hf
                };
                self.prev = e;
                if self.keep == 0.0 {
                    return ec;
                }
                self.filtered = self.keep * self.filtered + (1.0 - self.keep) * ec;
                self.filtered
            }
        }
    }
}

/// K_P, K_I of eq. 7: the rest gains plus the schedule's ΔK_P, ΔK_I at (e, ec), under
/// the config's readings of the quantisation and proportionality factors. The lookup
/// is inlined when `pair` (the schedule's `as_pair_surface`, asked once before the loop)
/// is a two-output bilinear surface: the same arithmetic as its `eval`, so the same
/// bits, without a call on the chain from one step's speed error to the next step's
/// gains (≈ 2 % of a trapezoidal run, in-process A/B).
#[inline(always)]
pub(crate) fn scheduled_gains(
    f: &super::config::FuzzyFactors,
    schedule: &dyn GainSchedule,
    pair: Option<&crate::fuzzy::PairLookup>,
    e: f64,
    ec: f64,
    kp0: f64,
    ki0: f64,
) -> (f64, f64) {
    let (qe, qec) = (reading_in_one(f, e, f.k_e), reading_in_one(f, ec, f.k_ec));
    let (up, ui) = match pair {
        Some(s) => {
            let [a, b] = s.eval(qe, qec);
            (a, b)
        }
        None => schedule.outputs(qe, qec),
    };
    (
        kp0 + reading_out(f, up, f.k_up),
        ki0 + reading_out(f, ui, f.k_ui),
    )
}

impl Servo {
    /// Validate `config` and realise its plant.
    pub fn new(config: &ServoConfig) -> Result<Self> {
        config.validate()?;
        let plant = Plant::new(config.plant.realise()?);
        let gains = Gains {
            kpp: config.position_kp,
            kpi: config.position_ki,
            kp: config.speed_kp,
            ki: config.speed_ki,
            kv: config.velocity_feedforward,
            ka: config.acceleration_feedforward,
        };
        Ok(Servo {
            config: config.without_surface(),
            plant,
            gains,
        })
    }

    /// The configuration (without its surface: runs take the schedule as an argument).
    pub fn config(&self) -> &ServoConfig {
        &self.config
    }

    /// The realised plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The fixed gains (K_P0, K_I0 for the speed PI).
    pub fn gains(&self) -> Gains {
        self.gains
    }

    /// The gain sets a check covers: the gains at rest ([`Self::rest_gains`]) and, with `corners`
    /// for the fuzzy PI, the four corners of the schedule's output bounds (frozen-gain
    /// linearisations: necessary, not sufficient, for a time-varying loop).
    fn gain_sets(&self, schedule: &dyn GainSchedule, corners: bool) -> Vec<Gains> {
        let mut sets = vec![self.rest_gains(schedule)];
        if corners && self.config.controller == Controller::FuzzyPi {
            let f = &self.config.fuzzy;
            let [bp, bi] = schedule.output_bounds();
            for up in bp {
                for ui in bi {
                    sets.push(Gains {
                        kp: self.gains.kp + reading_out(f, up, f.k_up),
                        ki: self.gains.ki + reading_out(f, ui, f.k_ui),
                        ..self.gains
                    });
                }
            }
        }
        sets
    }

    /// The gains at rest (e = ec = 0, where every run starts): K_P0, K_I0 for the PI;
    /// K_P0 + ΔK_P(0, 0), K_I0 + ΔK_I(0, 0) for the fuzzy PI (the paper's surface is not
    /// zero at the origin: its ΔK_P(0, 0) = 23 × 2.18 = 50).
    pub fn rest_gains(&self, schedule: &dyn GainSchedule) -> Gains {
        if self.config.controller != Controller::FuzzyPi {
            return self.gains;
        }
        let f = &self.config.fuzzy;
        let (up, ui) = schedule.outputs(0.0, 0.0);
        Gains {
            kp: self.gains.kp + reading_out(f, up, f.k_up),
            ki: self.gains.ki + reading_out(f, ui, f.k_ui),
            ..self.gains
        }
    }

    fn sampling(&self, h: f64) -> Sampling {
        Sampling {
            h,
            position_every: self.config.position_every,
            delay: self.config.computation_delay,
            discretisation: self.config.discretisation,
        }
    }

    /// Check the loop linearised at the gains at rest ([`Self::rest_gains`]; what every
    /// run checks first): the continuous poles (exact method) or the sampled loop's spectral radius
    /// at the configured step (sampled method). The fuzzy gains move during a run; the
    /// run's divergence check catches an excursion that destabilises it.
    pub fn stability(&self, schedule: &dyn GainSchedule) -> Result<Stability> {
        self.stability_of(schedule, false)
    }

    /// As [`Self::stability`], also at the four corners of the fuzzy gain range
    /// (K_P0 + ΔK_P extremes × K_I0 + ΔK_I extremes): a conservative check.
    pub fn stability_over_range(&self, schedule: &dyn GainSchedule) -> Result<Stability> {
        self.stability_of(schedule, true)
    }

    fn stability_of(&self, schedule: &dyn GainSchedule, corners: bool) -> Result<Stability> {
        let sets = self.gain_sets(schedule, corners);
        let abscissa = sets
            .iter()
            .map(|g| continuous_abscissa(&self.plant, g))
            .fold(f64::NEG_INFINITY, f64::max);
        match self.config.method {
            // The trapezoidal rule maps the open left half-plane into the unit disc
            // (A-stable): the frozen-gain discrete loop is stable iff the continuous one is.
            Method::Exact | Method::Trapezoidal => Ok(Stability {
                continuous_abscissa: abscissa,
                sampled_radius: None,
                stable: abscissa < 0.0,
            }),
            Method::Sampled => {
                let s = self.sampling(self.config.step_s);
                let mut radius: f64 = 0.0;
                for g in &sets {
                    radius = radius.max(sampled_radius(&self.plant, g, &s)?);
                }
                Ok(Stability {
                    continuous_abscissa: abscissa,
                    sampled_radius: Some(radius),
                    stable: radius < 1.0,
                })
            }
        }
    }

    /// The largest stable step of the sampled loop at the gains at rest (same rate
    /// ratios, delay and hold), or `None` when the continuous loop itself is unstable.
    pub fn max_stable_step(&self, schedule: &dyn GainSchedule) -> Option<f64> {
        self.max_stable_step_of(schedule, false)
    }

    /// The largest step stable at the gains at rest and at every corner of the fuzzy
    /// gain range, or `None`.
    pub fn max_stable_step_over_range(&self, schedule: &dyn GainSchedule) -> Option<f64> {
        self.max_stable_step_of(schedule, true)
    }

    fn max_stable_step_of(&self, schedule: &dyn GainSchedule, corners: bool) -> Option<f64> {
        max_stable_step(
            &self.plant,
            &self.gain_sets(schedule, corners),
            &self.sampling(self.config.step_s),
        )
    }

    /// The check [`Self::run`] makes first: an [`Error::Unstable`] naming the largest
    /// stable step when the loop linearised at rest is unstable (unless `allow_unstable`).
    pub fn check_stability(&self, schedule: &dyn GainSchedule) -> Result<()> {
        if self.config.allow_unstable {
            return Ok(());
        }
        let st = self.stability(schedule)?;
        if st.stable {
            return Ok(());
        }
        match self.config.method {
            Method::Exact | Method::Trapezoidal => Err(Error::Unstable {
                max_stable_step: None,
                detail: format!(
                    "the continuous closed loop has a pole with real part {:.4e} rad/s >= 0 \
                     (no step makes it stable; pass allow_unstable to run anyway)",
                    st.continuous_abscissa
                ),
            }),
            Method::Sampled => {
                let h = self.max_stable_step(schedule);
                let rg = self.rest_gains(schedule);
                let what = format!("at the gains at rest K_P = {}, K_I = {}", rg.kp, rg.ki);
                Err(Error::Unstable {
                    max_stable_step: h,
                    detail: format!(
                        "the sampled loop at step = {:e} s has spectral radius {:.9} >= 1 {what}{} \
                         (pass allow_unstable to run anyway)",
                        self.config.step_s,
                        st.sampled_radius.unwrap_or(f64::NAN),
                        if h.is_none() {
                            "; the continuous loop is unstable too, so no step is stable"
                        } else {
                            ""
                        }
                    ),
                })
            }
        }
    }

    /// Run `reference` (joint units) from its start for the configured duration,
    /// scheduling the fuzzy PI's gains with `schedule` (ignored by the PI).
    pub fn run(
        &self,
        reference: &dyn Reference,
        schedule: &dyn GainSchedule,
        record: Record<'_>,
        cancel: &dyn Cancel,
    ) -> Result<Response> {
        self.check_stability(schedule)?;
        let c = &self.config;
        let t0 = reference.start();
        covers(c, reference)?;
        let times: Vec<f64> = match record {
            Record::Every(k) => every_times(c, t0, k)?,
            Record::Times(ts) => {
                check_times(c, t0, ts)?;
                ts.to_vec()
            }
        };
        let n = self.plant.order();
        macro_rules! dispatch {
            ($($k:literal),*) => {
                match (c.method, n) {
                    $( (Method::Exact, $k) => exact::<$k, { $k + 2 }>(self, reference, &times, cancel), )*
                    $( (Method::Sampled, $k) if lean(self) => sampled::<$k, true>(self, reference, schedule, &times, cancel), )*
                    $( (Method::Sampled, $k) => sampled::<$k, false>(self, reference, schedule, &times, cancel), )*
                    $( (Method::Trapezoidal, $k) if paper_path(self, schedule) => super::trapezoid::trapezoidal::<$k, { $k + 2 }, true, true>(self, reference, schedule, &times, cancel), )*
                    $( (Method::Trapezoidal, $k) if options_off(self) => super::trapezoid::trapezoidal::<$k, { $k + 2 }, true, false>(self, reference, schedule, &times, cancel), )*
                    $( (Method::Trapezoidal, $k) => super::trapezoid::trapezoidal::<$k, { $k + 2 }, false, false>(self, reference, schedule, &times, cancel), )*
                    _ => Err(Error::invalid("plant", format!("order {n}"), "order 1 to 8")),
                }
            };
        }
        dispatch!(1, 2, 3, 4, 5, 6, 7, 8)
    }
}

/// An error unless `reference` covers the run of `c` from its start, and knows its q̈
/// where acceleration feedforward reads it.
pub(crate) fn covers(c: &ServoConfig, reference: &dyn Reference) -> Result<()> {
    let t0 = reference.start();
    let t_end = t0 + c.duration_s;
    let tol = 1e-9 * c.duration_s.max(c.step_s);
    if reference.end() < t_end - tol {
        return Err(Error::invalid(
            "q_ref",
            format!("a reference ending at {} s", reference.end()),
            format!(
                "a reference covering the run [{t0}, {t_end}] s (duration = {} s)",
                c.duration_s
            ),
        ));
    }
    // The loop starts at rest at the reference's first value: beyond the bound, every
    // run would "diverge" at its first check (a reference in the wrong units, mostly).
    let q0 = c.transmission * reference.eval(t0)[0];
    if q0.is_nan() || q0.abs() > c.divergence_bound {
        return Err(Error::invalid(
            "q_ref",
            format!("a reference starting at {q0} deg"),
            format!(
                "a start within divergence_bound = {} deg (the loop starts at rest there)",
                c.divergence_bound
            ),
        ));
    }
    if c.acceleration_feedforward != 0.0 && !reference.knows_acceleration() {
        return Err(Error::invalid(
            "acceleration_feedforward",
            c.acceleration_feedforward,
            "0 for a reference interpolated linearly (its q̈ is zero): give the reference's \
             rates (qd_ref, and qdd_ref) to interpolate it by cubics",
        ));
    }
    Ok(())
}

/// An error unless `ts` are strictly increasing times inside the run of `c` from `t0`.
pub(crate) fn check_times(c: &ServoConfig, t0: f64, ts: &[f64]) -> Result<()> {
    let t_end = t0 + c.duration_s;
    let tol = 1e-9 * c.duration_s.max(c.step_s);
    sample_count("t", ts.len())?;
    for (i, &ti) in ts.iter().enumerate() {
        if !ti.is_finite() || ti < t0 - tol || ti > t_end + tol {
            return Err(Error::invalid(
                format!("t[{i}]"),
                ti,
                format!("a time inside the run [{t0}, {t_end}] s"),
            ));
        }
        if i > 0 && ti <= ts[i - 1] {
            return Err(Error::invalid(
                format!("t[{i}]"),
                ti,
                "strictly increasing times",
            ));
        }
    }
    Ok(())
}

/// The times `Record::Every(k)` records for a run of `c` from `t0`: every k-th step and
/// the end.
pub(crate) fn every_times(c: &ServoConfig, t0: f64, k: usize) -> Result<Vec<f64>> {
    if k == 0 {
        return Err(Error::invalid("record_every", 0, "an integer >= 1 (steps)"));
    }
    let n = ratio(c.duration_s, c.step_s).ok_or_else(|| {
        Error::invalid(
            "step",
            c.step_s,
            format!("a step dividing duration = {} s", c.duration_s),
        )
    })?;
    let count = n / k + 1 + usize::from(n % k != 0);
    sample_count("recording", count)?;
    let mut ts: Vec<f64> = (0..=n / k)
        .map(|j| t0 + (j * k) as f64 * c.step_s)
        .collect();
    if n % k != 0 {
        ts.push(t0 + c.duration_s);
    }
    Ok(ts)
}

/// Steps between two divergence checks (a power of two): a run that diverges stops at
/// the first check after the angle passes the bound or the state stops being finite, so
/// the reported time is late by less than this many steps (2.6·10⁻⁵ s at the fuzzy
/// preset's 2·10⁻⁷ s).
pub(crate) const DIVERGENCE_CHECK: u64 = 128;

pub(crate) fn diverged(t: f64, theta: f64, bound: f64) -> Error {
    Error::Diverged {
        time: t,
        detail: if theta.is_finite() {
            format!(
                "|angle| = {:e} deg exceeds divergence_bound = {bound} deg",
                theta.abs()
            )
        } else {
            "the state became non-finite".into()
        },
    }
}

/// Φ, Γ₀, Γ₁ of the closed loop over one step.
type Disc<const M: usize> = (SMatrix<f64, M, M>, SMatrix<f64, M, 4>, SMatrix<f64, M, 4>);

/// The inputs (r, ṙ, r̈, load) the closed loop reads: r always; ṙ, r̈ with feedforward;
/// the load when one is set. For the paper's PI that is r alone, which also lets the
/// reference be evaluated for its position only.
fn used_inputs(c: &ServoConfig, g: &Gains) -> Vec<usize> {
    (0..4)
        .filter(|&k| match k {
            0 => true,
            1 => g.kv != 0.0,
            2 => g.ka != 0.0,
            _ => c.load.is_some(),
        })
        .collect()
}

/// One exact step X⁺ = Φ X + Γ₀ v + Γ₁ v⁺ on plain arrays, over the used inputs only.
/// Φ is stored by columns so that Φ X is a sum of scaled columns (SIMD across rows),
/// summed pairwise to halve the dependency chain from X to X⁺.
#[derive(Clone)]
struct ExactStep<const M: usize> {
    phi_cols: [[f64; M]; M],
    g0: [[f64; M]; 4],
    g1: [[f64; M]; 4],
    used: [usize; 4],
    n_used: usize,
}

impl<const M: usize> ExactStep<M> {
    fn new(d: &Disc<M>, used: &[usize]) -> Self {
        let (phi, g0, g1) = d;
        let mut u = [0usize; 4];
        u[..used.len()].copy_from_slice(used);
        ExactStep {
            phi_cols: std::array::from_fn(|j| std::array::from_fn(|i| phi[(i, j)])),
            g0: std::array::from_fn(|k| std::array::from_fn(|i| g0[(i, k)])),
            g1: std::array::from_fn(|k| std::array::from_fn(|i| g1[(i, k)])),
            used: u,
            n_used: used.len(),
        }
    }

    /// Σ_k cols[k] · v[k] over the used inputs (r alone, k = 0, for a loop without
    /// feedforward or load: the common case, written out).
    #[inline(always)]
    fn input_term(&self, cols: &[[f64; M]; 4], v: &[f64; 4]) -> [f64; M] {
        if self.n_used == 1 {
            return std::array::from_fn(|i| cols[0][i] * v[0]);
        }
        let mut acc = [0.0; M];
        for &k in &self.used[..self.n_used] {
            for i in 0..M {
                acc[i] += cols[k][i] * v[k];
            }
        }
        acc
    }

    #[inline(always)]
    fn gamma0_times(&self, v: &[f64; 4]) -> [f64; M] {
        self.input_term(&self.g0, v)
    }

    /// Advance `x` by one step; returns Γ₀ v⁺ for the next step.
    #[inline(always)]
    fn advance(&self, x: &mut [f64; M], g0v: &[f64; M], vn: &[f64; 4]) -> [f64; M] {
        let mut even = *g0v;
        let mut odd = self.input_term(&self.g1, vn);
        for j in 0..M {
            let acc = if j % 2 == 0 { &mut even } else { &mut odd };
            for i in 0..M {
                acc[i] += self.phi_cols[j][i] * x[j];
            }
        }
        for i in 0..M {
            x[i] = even[i] + odd[i];
        }
        self.gamma0_times(vn)
    }
}

/// The exact method: the closed linear loop X' = A X + B v discretised with the chosen
/// hold (FOH: exact for a reference linear between grid points), stepping onto every
/// recorded time in equal substeps no longer than the configured step.
fn exact<const N: usize, const M: usize>(
    servo: &Servo,
    reference: &dyn Reference,
    times: &[f64],
    cancel: &dyn Cancel,
) -> Result<Response> {
    let c = &servo.config;
    let g = servo.gains;
    let p = &servo.plant;
    let tr = c.transmission;
    let (acl, bcl) = closed_loop(p, &g);
    let t0 = reference.start();
    let used = used_inputs(c, &g);
    let mut disc_cache: Vec<(f64, ExactStep<M>)> = Vec::new();
    let mut disc = |h: f64| -> Result<ExactStep<M>> {
        if let Some(hit) = disc_cache
            .iter()
            .find(|(hh, ..)| (hh - h).abs() <= 1e-12 * h)
        {
            return Ok(hit.1.clone());
        }
        let d = discretise(&acl, &bcl, h, c.discretisation)?;
        let phi = SMatrix::<f64, M, M>::from_iterator(d.phi.iter().copied());
        let g0 = SMatrix::<f64, M, 4>::from_iterator(d.gamma0.iter().copied());
        let g1 = SMatrix::<f64, M, 4>::from_iterator(d.gamma1.iter().copied());
        let step = ExactStep::new(&(phi, g0, g1), &used);
        if disc_cache.len() >= 8 {
            disc_cache.remove(0);
        }
        disc_cache.push((h, step.clone()));
        Ok(step)
    };
    let mut cth = SVector::<f64, N>::zeros();
    let mut cw = SVector::<f64, N>::zeros();
    for j in 0..N {
        cth[j] = p.ss.c[j];
        cw[j] = p.c_w[j];
    }
    let q0 = reference.eval(t0);
    let (x0, u0) = p.rest(tr * q0[0]).ok_or_else(|| {
        Error::invalid(
            "plant",
            "singular",
            "a plant with a rest state at the initial angle",
        )
    })?;
    let mut xs = SVector::<f64, M>::zeros();
    for j in 0..N {
        xs[j] = x0[j];
    }
    // Hold the rest input with the speed integrator (0 for a plant with an integrator).
    if u0 != 0.0 {
        if g.ki == 0.0 {
            return Err(Error::invalid(
                "speed_ki",
                0,
                "K_I != 0 for a plant without an integrator (the rest state needs u != 0)",
            ));
        }
        xs[N + 1] = u0 / g.ki;
    }
    let load = |t: f64| match c.load {
        Some(l) if t >= l.time_s => l.value,
        _ => 0.0,
    };
    let rates = used.iter().any(|&k| k == 1 || k == 2);
    let input = |t: f64| -> [f64; 4] {
        if rates {
            let q = reference.eval(t);
            [tr * q[0], tr * q[1], tr * q[2], load(t)]
        } else {
            [tr * reference.position(t), 0.0, 0.0, load(t)]
        }
    };
    let sample = |t: f64, xs: &[f64; M], v: &[f64; 4]| -> Sample {
        let (mut theta, mut w) = (0.0, 0.0);
        for j in 0..N {
            theta += cth[j] * xs[j];
            w += cw[j] * xs[j];
        }
        let wr = g.kpp * (v[0] - theta) + g.kpi * xs[N] + g.kv * v[1];
        let e = wr - w;
        let u = g.kp * e + g.ki * xs[N + 1] + g.ka * v[2];
        [t, v[0], theta, w, wr, e, u, g.kp, g.ki]
    };
    let mut out = Response::with_capacity(times.len());
    let mut t = t0;
    let mut v = input(t0);
    let mut xs: [f64; M] = std::array::from_fn(|i| xs[i]);
    let mut steps: u64 = 0;
    let mut since_check: u64 = 0;
    let inv_step = 1.0 / c.step_s;
    // The step in use (recorded times on the step grid all reuse it).
    let mut current: Option<(f64, ExactStep<M>)> = None;
    let mut g0v = [0.0; M];
    for &target in times {
        let span = target - t;
        if span > 1e-12 * c.step_s.max(target.abs()) {
            let m = (span * inv_step - 1e-9).ceil().max(1.0);
            // On the step grid (within a millionth of a step: the rounding of the
            // recorded times, not a different step) the step is exactly `step_s`, so one
            // discretisation serves the whole run.
            let h = if (span - m * c.step_s).abs() <= 1e-6 * c.step_s {
                c.step_s
            } else {
                span / m
            };
            if current
                .as_ref()
                .map_or(true, |(hc, _)| (hc - h).abs() > 1e-12 * h)
            {
                let step = disc(h)?;
                // Γ₀ v of the step's start, then carried from each step's Γ₀ v⁺.
                g0v = step.gamma0_times(&v);
                current = Some((h, step));
            }
            let m = m as u64;
            if let Some((_, step)) = &current {
                for i in 1..=m {
                    let tn = if i == m { target } else { t + i as f64 * h };
                    let vn = input(tn);
                    g0v = step.advance(&mut xs, &g0v, &vn);
                    v = vn;
                }
            }
            steps += m;
            since_check += m;
            t = target;
        }
        let s = sample(target, &xs, &v);
        if !s[2].is_finite() || s[2].abs() > c.divergence_bound {
            return Err(diverged(target, s[2], c.divergence_bound));
        }
        out.push(&s);
        if since_check >= 1 << 16 {
            since_check = 0;
            if cancel.cancelled() {
                return Err(Error::Interrupted);
            }
        }
    }
    out.steps = steps;
    Ok(out)
}

/// The recording plan on a uniform grid of step h from t0: per time, the step at or
/// below it and the fraction to the next step (0 when it falls on a step).
pub(crate) fn plan(times: &[f64], t0: f64, h: f64) -> Vec<(u64, f64)> {
    times
        .iter()
        .map(|&ti| {
            let r = (ti - t0) / h;
            let k = r.round();
            if (r - k).abs() <= 1e-9 * k.max(1.0) {
                (k as u64, 0.0)
            } else {
                (r.floor() as u64, r - r.floor())
            }
        })
        .collect()
}

/// Record the sample of step k where the plan wants it: directly, or interpolated
/// between the previous step's snapshot and this one.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
pub(crate) fn emit(
    wants: &[(u64, f64)],
    times: &[f64],
    k: u64,
    s: &Sample,
    snap: &mut Sample,
    wi: &mut usize,
    next_k: &mut u64,
    out: &mut Response,
) {
    while *wi < wants.len() && wants[*wi].1 > 0.0 && wants[*wi].0 + 1 == k {
        let fr = wants[*wi].1;
        let mut m = [0.0; FIELDS];
        for (j, mj) in m.iter_mut().enumerate() {
            *mj = snap[j] + fr * (s[j] - snap[j]);
        }
        m[0] = times[*wi];
        out.push(&m);
        *wi += 1;
    }
    while *wi < wants.len() && wants[*wi].0 == k && wants[*wi].1 == 0.0 {
        let mut m = *s;
        m[0] = times[*wi];
        out.push(&m);
        *wi += 1;
    }
    if *wi < wants.len() && wants[*wi].0 == k {
        *snap = *s;
        *next_k = k + 1;
    } else {
        *next_k = wants.get(*wi).map(|w| w.0).unwrap_or(u64::MAX);
    }
}

/// Whether the sampled loop can drop its options: no measurement errors, saturation,
/// load, computation delay or feedforward, and every loop at the step's rate. Why: each
/// option left in costs the loop an operation or two on its chain from one state to the
/// next (the zero feedforward terms alone are three additions), 10 % of its time by the C
/// peer (`cargo bench --bench c_peer`). Dropping a term that is exactly zero changes no
/// bit but the sign of a zero sum.
fn lean(servo: &Servo) -> bool {
    let c = &servo.config;
    options_off(servo) && !c.computation_delay && c.position_every == 1 && c.fuzzy_every == 1
}

/// The paper's fuzzy-PI path: no options ([`options_off`]), the fuzzy PI with the
/// model's own error rate and the gain outside the integral, updated every step from a
/// two-output bilinear surface (the trapezoidal loop's `PAPER` copy).
fn paper_path(servo: &Servo, schedule: &dyn GainSchedule) -> bool {
    let c = &servo.config;
    options_off(servo)
        && c.controller == Controller::FuzzyPi
        && c.fuzzy.ec_source == EcSource::Analytic
        && c.integral_form == IntegralForm::GainOutside
        && c.fuzzy_every == 1
        && schedule
            .as_pair_surface()
            .is_some_and(|s| s.pair_lookup().is_some())
}

/// No measurement errors, saturation, load or feedforward: the options both loops can
/// compile out (the sampled loop's `lean` adds its delay and rates; the trapezoidal
/// loop's lean copy is taken on this alone).
pub(crate) fn options_off(servo: &Servo) -> bool {
    let c = &servo.config;
    c.encoder_resolution_deg == 0.0
        && c.angle_noise_deg == 0.0
        && c.speed_noise_deg_s == 0.0
        && c.saturation.is_none()
        && c.load.is_none()
        && servo.gains.kv == 0.0
        && servo.gains.ka == 0.0
}

/// The sampled-data loop with a ZOH plant of order N; `LEAN` only where [`lean`] holds.
fn sampled<const N: usize, const LEAN: bool>(
    servo: &Servo,
    reference: &dyn Reference,
    schedule: &dyn GainSchedule,
    times: &[f64],
    cancel: &dyn Cancel,
) -> Result<Response> {
    let c = &servo.config;
    let g = servo.gains;
    let p = &servo.plant;
    let f = c.fuzzy;
    let fuzzy = c.controller == Controller::FuzzyPi;
    let tr = c.transmission;
    let h = c.step_s;
    let hp = h * c.position_every as f64;
    let hf = h * c.fuzzy_every as f64;
    let bmat = DMatrix::from_column_slice(N, 1, p.ss.b.as_slice());
    let d = discretise(&p.ss.a, &bmat, h, c.discretisation)?;
    let mut phi = [[0.0; N]; N];
    let mut gam = [0.0; N];
    let mut cth = [0.0; N];
    let mut cw = [0.0; N];
    let mut cwa = [0.0; N];
    let cwa_v = p.ss.a.transpose() * &p.c_w;
    for i in 0..N {
        for j in 0..N {
            phi[i][j] = d.phi[(i, j)];
        }
        gam[i] = d.gamma0[(i, 0)] + d.gamma1[(i, 0)];
        cth[i] = p.ss.c[i];
        cw[i] = p.c_w[i];
        cwa[i] = cwa_v[i];
    }
    let cwb = p.c_w.dot(&p.ss.b);
    let t0 = reference.start();
    let n_steps = ((times.last().copied().unwrap_or(t0) - t0) / h - 1e-9)
        .ceil()
        .max(0.0) as u64;
    let wants = plan(times, t0, h);
    let q0 = reference.eval(t0);
    let (x0, u0) = p.rest(tr * q0[0]).ok_or_else(|| {
        Error::invalid(
            "plant",
            "singular",
            "a plant with a rest state at the initial angle",
        )
    })?;
    let mut x = [0.0; N];
    for j in 0..N {
        x[j] = x0[j];
    }
    let mut zp = 0.0; // ∫ε
    let mut zs = 0.0; // ∫e (gain outside) or ∫K_I e (gain inside)
    if u0 != 0.0 {
        match c.integral_form {
            IntegralForm::GainInside => zs = u0,
            IntegralForm::GainOutside => {
                if g.ki == 0.0 {
                    return Err(Error::invalid(
                        "speed_ki",
                        0,
                        "K_I != 0 for a plant without an integrator",
                    ));
                }
                zs = u0 / g.ki;
            }
        }
    }
    let mut uprev = u0;
    let mut wr = 0.0;
    let (mut r, mut rd, mut rdd) = (tr * q0[0], 0.0, 0.0);
    let (mut kp, mut ki) = (g.kp, g.ki);
    let mut ec_state = ErrorRate::new(&f, hf);
    let mut rng = Xoshiro256pp::new(c.seed);
    let noisy = !LEAN && (c.angle_noise_deg > 0.0 || c.speed_noise_deg_s > 0.0);
    let quant = if LEAN { 0.0 } else { c.encoder_resolution_deg };
    let (sat, aw) = match c.saturation {
        Some(s) => (s.limit, s.anti_windup),
        None => (f64::INFINITY, AntiWindup::None),
    };
    let (load_t, load_v) = match c.load {
        Some(l) => (l.time_s, l.value),
        None => (f64::INFINITY, 0.0),
    };
    let mut out = Response::with_capacity(times.len());
    let mut wi = 0usize;
    let mut next_k = wants.first().map(|w| w.0).unwrap_or(u64::MAX);
    let mut snap: Sample = [0.0; FIELDS];
    let mut pos_count = 0usize;
    let mut fz_count = 0usize;
    let bound = c.divergence_bound;
    let mut swings = Swings::new(servo, schedule);
    let pair = schedule.as_pair_surface().and_then(|s| s.pair_lookup());
    // The lean loop reads the reference every step, a step ahead: the value at step k + 1
    // is asked at the top of step k (at that step's own time, so the same bits), where few
    // values are live (the call saves every live register around it) and where its
    // latency has a whole step to hide in (a leg path's reference reads a table).
    let mut q_lean = if LEAN {
        reference.eval(t0 + 0.0 * h)
    } else {
        [0.0; 3]
    };
    for k in 0..=n_steps {
        let t = t0 + k as f64 * h;
        let q_here = q_lean;
        if LEAN && k < n_steps {
            q_lean = reference.eval(t0 + (k + 1) as f64 * h);
        }
        let mut theta = 0.0;
        let mut w = 0.0;
        for j in 0..N {
            theta += cth[j] * x[j];
            w += cw[j] * x[j];
        }
        if k & (DIVERGENCE_CHECK - 1) == 0 {
            if theta.is_nan() || theta.abs() > bound || !x.iter().all(|v| v.is_finite()) {
                return Err(diverged(t, theta, bound));
            }
            if k & 0xffff == 0 && cancel.cancelled() {
                return Err(Error::Interrupted);
            }
        }
        let (mut theta_m, mut w_m) = (theta, w);
        if quant > 0.0 {
            theta_m = quant * (theta_m / quant).round();
        }
        if noisy {
            theta_m += c.angle_noise_deg * rng.normal();
            w_m += c.speed_noise_deg_s * rng.normal();
        }
        if LEAN || pos_count == 0 {
            let q = if LEAN { q_here } else { reference.eval(t) };
            (r, rd, rdd) = (tr * q[0], tr * q[1], tr * q[2]);
            let eps = r - theta_m;
            wr = g.kpp * eps + g.kpi * zp;
            if !LEAN {
                wr += g.kv * rd;
            }
            zp += hp * eps;
            pos_count = c.position_every;
        }
        pos_count -= 1;
        let e = wr - w_m;
        if fuzzy && (LEAN || fz_count == 0) {
            let ec = ec_state.next(e, || {
                // d/dt (w_r − w) of the continuous model at this instant.
                let mut wdot = cwb * uprev;
                for j in 0..N {
                    wdot += cwa[j] * x[j];
                }
                let mut rate = g.kpp * (rd - w) + g.kpi * (r - theta);
                if !LEAN {
                    rate += g.kv * rdd;
                }
                rate - wdot
            });
            (kp, ki) = scheduled_gains(&f, schedule, pair.as_ref(), e, ec, g.kp, g.ki);
            swings.update(kp, t);
            fz_count = c.fuzzy_every;
        }
        if fuzzy {
            fz_count -= 1;
        }
        let integral = match c.integral_form {
            IntegralForm::GainOutside => ki * zs,
            IntegralForm::GainInside => zs,
        };
        let mut u_raw = kp * e + integral;
        if !LEAN {
            u_raw += g.ka * rdd;
        }
        let u = if LEAN { u_raw } else { u_raw.clamp(-sat, sat) };
        let de = match c.integral_form {
            IntegralForm::GainOutside => e,
            IntegralForm::GainInside => ki * e,
        };
        match aw {
            _ if LEAN => zs += h * de,
            AntiWindup::None => zs += h * de,
            AntiWindup::Clamping => {
                // Conditional integration: hold while saturated and the error pushes
                // further into the limit.
                if u == u_raw || (u_raw > u) != (e > 0.0) {
                    zs += h * de;
                }
            }
            AntiWindup::BackCalculation { gain } => {
                let back = gain * (u - u_raw);
                zs += h * match c.integral_form {
                    IntegralForm::GainOutside if ki != 0.0 => de + back / ki,
                    IntegralForm::GainOutside => de,
                    IntegralForm::GainInside => de + back,
                };
            }
        }
        if k == next_k {
            let smp: Sample = [t, r, theta, w, wr, e, u, kp, ki];
            emit(
                &wants,
                times,
                k,
                &smp,
                &mut snap,
                &mut wi,
                &mut next_k,
                &mut out,
            );
        }
        if k == n_steps {
            break;
        }
        let ua = if !LEAN && c.computation_delay {
            uprev
        } else {
            u
        };
        uprev = u;
        let ui = if LEAN {
            ua
        } else {
            ua + if t >= load_t { load_v } else { 0.0 }
        };
        let mut xn = [0.0; N];
        for i in 0..N {
            let mut acc = gam[i] * ui;
            for j in 0..N {
                acc += phi[i][j] * x[j];
            }
            xn[i] = acc;
        }
        x = xn;
    }
    if out.t.len() != times.len() {
        return Err(Error::invalid(
            "t",
            format!("{} recorded of {}", out.t.len(), times.len()),
            "times inside the run",
        ));
    }
    if let Some(k) = out.output.iter().position(|v| !v.is_finite()) {
        return Err(diverged(out.t[k], out.output[k], bound));
    }
    out.steps = n_steps;
    swings.finish(&mut out);
    Ok(out)
}

/// Simulate one joint under `config` for `reference` (joint units) and return the
/// metrics, recording every `config.record_step_s` only (deterministic; allocates only
/// the recording). The fuzzy PI uses `config.surface`.
pub fn simulate_joint(
    config: &ServoConfig,
    reference: &dyn Reference,
    cancel: &dyn Cancel,
) -> Result<Metrics> {
    simulate_joint_with(config, reference, config.surface.schedule(), cancel)
}

/// [`simulate_joint`] with an explicit gain schedule (the fuzzy surface).
pub fn simulate_joint_with(
    config: &ServoConfig,
    reference: &dyn Reference,
    schedule: &dyn GainSchedule,
    cancel: &dyn Cancel,
) -> Result<Metrics> {
    let servo = Servo::new(config)?;
    let every = ((config.record_step_s / config.step_s).round() as usize).max(1);
    let resp = servo.run(reference, schedule, Record::Every(every), cancel)?;
    resp.metrics(reference, config.transmission, &config.metrics)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ec_filter_is_the_exact_first_order_lag_of_the_difference() {
        // e a ramp of slope 5 (deg/s per s): the difference is 0 at the first update, then
        // 5 at every one, so the filter's output at update k is the sampled step response
        // 5·(1 − e^(−kH/τ)), in closed form; without the filter it is the difference.
        let mut f = crate::paper::servo::fuzzy_factors();
        f.ec_source = EcSource::Difference;
        let (hf, tau) = (5e-5, 1e-3);
        f.ec_filter_s = tau;
        let mut filtered = ErrorRate::new(&f, hf);
        f.ec_filter_s = 0.0;
        let mut raw = ErrorRate::new(&f, hf);
        for k in 0..200 {
            let e = 5.0 * k as f64 * hf;
            let y = filtered.next(e, || unreachable!());
            let d = raw.next(e, || unreachable!());
            assert_eq!(
                d,
                if k == 0 {
                    0.0
                } else {
                    (e - 5.0 * (k - 1) as f64 * hf) / hf
                }
            );
            let want = if k == 0 {
                0.0
            } else {
                5.0 * (1.0 - (-(k as f64) * hf / tau).exp())
            };
            assert!((y - want).abs() < 1e-12, "update {k}: {y} vs {want}");
        }
    }

    #[test]
    fn the_branching_reading_is_the_clamped_one_bit_for_bit() {
        // `reading_in_one` keeps a reading inside the range and clamps the rest; it must
        // be `reading_in` for readings inside, on and beyond the range, zeros of either
        // sign, NaN and infinities, under both scalings.
        let mut f = crate::paper::servo::fuzzy_factors();
        let r = f.input_range;
        let xs = [
            0.0,
            -0.0,
            1e-300,
            0.5 * r,
            -0.999 * r,
            r,
            -r,
            r * (1.0 + f64::EPSILON),
            -2.0 * r,
            1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for scaling in [InputScaling::Multiply, InputScaling::Divide] {
            f.input_scaling = scaling;
            for &x in &xs {
                for k in [1.0, 0.37, 3.0, 1e-9] {
                    let (a, b) = (reading_in_one(&f, x, k), reading_in(&f, x, k));
                    assert_eq!(a.to_bits(), b.to_bits(), "{scaling:?} x = {x:e}, k = {k}");
                }
            }
        }
    }
}
