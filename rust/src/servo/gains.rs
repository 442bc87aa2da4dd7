//! The fuzzy PI's gain law (paper eq. 7) as every method reads it: the readings of the
//! quantisation and proportionality factors, the rate ec of the speed error, the lookup
//! of ΔK_P, ΔK_I, and the count of K_P's swings (the metrics' view of a chattering gain).
//! Written once over [`Value`], for a single run and for a batch's lanes.

use super::config::{Controller, EcSource, FuzzyFactors, InputScaling, OutputScaling};
use super::model::Gains;
use super::run::Servo;
use super::schedule::GainSchedule;
use super::value::Value;
use crate::fuzzy::Bilinear;

/// x in the fuzzy universe under the reading of the quantisation factor k, clamped to it.
#[inline(always)]
fn reading_in<T: Value>(scaling: InputScaling, x: T, k: T, range: f64) -> T {
    let q = match scaling {
        InputScaling::Multiply => x * k,
        InputScaling::Divide => x / k,
    };
    q.clamp_sym(range)
}

/// The factor turning a fuzzy output u into ΔK under the output reading: K_u, or
/// K_u / 60 for outputs normalised to [−1, 1] (one division, ahead of any run).
pub(crate) fn output_factor(f: &FuzzyFactors, k: f64) -> f64 {
    match f.output_scaling {
        OutputScaling::Raw => k,
        OutputScaling::Normalised => k / f.output_range,
    }
}

/// What the gains are looked up in: a two-output bilinear surface, read inline, or any
/// schedule through its trait.
#[derive(Clone, Copy)]
pub(crate) enum Lookup<'a> {
    Surface(Bilinear<'a>),
    Any(&'a dyn GainSchedule),
}

impl<'a> Lookup<'a> {
    pub(crate) fn of(schedule: &'a dyn GainSchedule) -> Self {
        match schedule.as_pair_surface() {
            Some(s) => Lookup::Surface(s.bilinear()),
            None => Lookup::Any(schedule),
        }
    }

    #[inline(always)]
    fn at<T: Value>(&self, x: T, y: T) -> (T, T) {
        match self {
            Lookup::Surface(s) => T::pairs(s, x, y),
            Lookup::Any(s) => T::outputs(*s, x, y),
        }
    }
}

/// The fuzzy PI of one run, or of a batch's lanes: its factors (per lane), readings
/// (shared) and schedule.
pub(crate) struct GainLaw<'a, T> {
    pub(crate) fuzzy: bool,
    input_scaling: InputScaling,
    input_range: f64,
    k_e: T,
    k_ec: T,
    up: T,
    ui: T,
    pub(crate) kp0: T,
    pub(crate) ki0: T,
    lookup: Lookup<'a>,
}

impl<'a, T: Value> GainLaw<'a, T> {
    /// The law of `servos` (one per lane; they share readings and controller).
    pub(crate) fn new(servos: &[&Servo], schedule: &'a dyn GainSchedule) -> Self {
        let lane = |l: usize| servos[l.min(servos.len() - 1)];
        let c = servos[0].config();
        let f = |l: usize| lane(l).config().fuzzy;
        GainLaw {
            fuzzy: c.controller == Controller::FuzzyPi,
            input_scaling: c.fuzzy.input_scaling,
            input_range: c.fuzzy.input_range,
            k_e: T::from_fn(|l| f(l).k_e),
            k_ec: T::from_fn(|l| f(l).k_ec),
            up: T::from_fn(|l| output_factor(&f(l), f(l).k_up)),
            ui: T::from_fn(|l| output_factor(&f(l), f(l).k_ui)),
            kp0: T::from_fn(|l| lane(l).gains().kp),
            ki0: T::from_fn(|l| lane(l).gains().ki),
            lookup: Lookup::of(schedule),
        }
    }

    /// K_P, K_I of eq. 7 at the speed error e and its rate ec: the rest gains plus the
    /// schedule's ΔK_P, ΔK_I.
    #[inline(always)]
    pub(crate) fn gains(&self, e: T, ec: T) -> (T, T) {
        let qe = reading_in(self.input_scaling, e, self.k_e, self.input_range);
        let qec = reading_in(self.input_scaling, ec, self.k_ec, self.input_range);
        let (up, ui) = self.lookup.at(qe, qec);
        (self.kp0 + self.up * up, self.ki0 + self.ui * ui)
    }
}

/// The gains at rest of `servo` under `schedule` (e = ec = 0, where every run starts).
pub(crate) fn rest_gains(servo: &Servo, g: Gains, schedule: &dyn GainSchedule) -> Gains {
    let c = servo.config();
    if c.controller != Controller::FuzzyPi {
        return g;
    }
    let f = &c.fuzzy;
    let (up, ui) = schedule.outputs(0.0, 0.0);
    Gains {
        kp: g.kp + output_factor(f, f.k_up) * up,
        ki: g.ki + output_factor(f, f.k_ui) * ui,
        ..g
    }
}

/// The rate ec of the speed error the fuzzy PI reads, when it is not the model's exact
/// d/dt: a backward difference over one fuzzy update interval H (what a drive
/// computes), low-pass filtered when `ec_filter_s` is set. The filter τ·dy/dt = ec − y is
/// discretised exactly for ec held over each interval: y⁺ = e^(−H/τ)·y + (1 − e^(−H/τ))·ec.
pub(crate) struct ErrorRate<T> {
    pub(crate) source: EcSource,
    hf: f64,
    first: bool,
    prev: T,
    filtered: T,
    /// e^(−H/τ) per lane; 0 without a filter.
    keep: T,
    filter: bool,
}

impl<T: Value> ErrorRate<T> {
    /// For `servos` (one per lane) and the fuzzy update interval `hf` s.
    pub(crate) fn new(servos: &[&Servo], hf: f64) -> Self {
        let f = |l: usize| servos[l.min(servos.len() - 1)].config().fuzzy;
        let keep = T::from_fn(|l| {
            let tau = f(l).ec_filter_s;
            if tau > 0.0 {
                (-hf / tau).exp()
            } else {
                0.0
            }
        });
        ErrorRate {
            source: f(0).ec_source,
            hf,
            first: true,
            prev: T::splat(0.0),
            filtered: T::splat(0.0),
            keep,
            filter: (0..T::LANES).any(|l| f(l).ec_filter_s > 0.0),
        }
    }

    /// The differenced (and filtered) ec at this update of e.
    #[inline(always)]
    pub(crate) fn difference(&mut self, e: T) -> T {
        let ec = if self.first {
            T::splat(0.0)
        } else {
            (e - self.prev) / self.hf
        };
        self.first = false;
        self.prev = e;
        if !self.filter {
            return ec;
        }
        self.filtered = self.keep * self.filtered + (T::splat(1.0) - self.keep) * ec;
        self.filtered
    }
}

/// Counts the swings of K_P on every gain update: passages from the bottom quarter of the
/// range the schedule allows, [K_P0 + ΔK_P,min, K_P0 + ΔK_P,max], to the top quarter or
/// back (a Schmitt trigger: a gain that wanders about one threshold is not counted).
/// Why in the run: the paper's fuzzy PI falls into a limit cycle at the inner loop's
/// ≈ 97 kHz, two swings a period, which any recording coarser than ≈ 2.5·10⁻⁶ s aliases.
/// Arithmetic on ±1 and 0 (counts in `f64`, exact to 2⁵³) rather than selects, so a
/// chattering gain costs no mispredictions and the lanes update as vectors; the time of
/// the first swing is kept by a branch taken once.
#[derive(Clone, Copy)]
pub(crate) struct Swings<T> {
    low: T,
    high: T,
    side: T,
    count: T,
    first: T,
    /// Whether every lane has had its first swing.
    seen: bool,
}

impl<T: Value> Swings<T> {
    /// For `servos` (one per lane) under `schedule`; counts nothing when the gains cannot
    /// move.
    pub(crate) fn new(servos: &[&Servo], schedule: &dyn GainSchedule) -> Self {
        let [bp, _] = schedule.output_bounds();
        let band = |l: usize| {
            let s = servos[l.min(servos.len() - 1)];
            let f = &s.config().fuzzy;
            let k = output_factor(f, f.k_up);
            let kp0 = s.gains().kp;
            let (a, b) = (kp0 + k * bp[0], kp0 + k * bp[1]);
            let (lo, hi) = (a.min(b), a.max(b));
            if s.config().controller == Controller::FuzzyPi && hi > lo {
                (lo + 0.25 * (hi - lo), hi - 0.25 * (hi - lo))
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            }
        };
        Swings {
            low: T::from_fn(|l| band(l).0),
            high: T::from_fn(|l| band(l).1),
            side: T::splat(0.0),
            count: T::splat(0.0),
            first: T::splat(f64::NAN),
            seen: false,
        }
    }

    /// The gain `kp` read at time `t` s.
    #[inline(always)]
    pub(crate) fn update(&mut self, kp: T, t: f64) {
        // +1 in the top band, −1 in the bottom one, 0 between.
        let side = kp.gt(self.high) - kp.lt(self.low);
        // A swing: in one band now, in the other one last time.
        let swing = (side * self.side).lt(T::splat(0.0));
        self.count = self.count + swing;
        // The band last visited: this one where there is one (|side| = 1), else the last.
        self.side = self.side + (side - self.side) * side.abs();
        if !self.seen && T::any(swing) {
            self.first_swing(swing, t);
        }
    }

    #[cold]
    #[inline(never)]
    fn first_swing(&mut self, swing: T, t: f64) {
        self.first = T::from_fn(|l| {
            let f = self.first.lane(l);
            if swing.lane(l) != 0.0 && f.is_nan() {
                t
            } else {
                f
            }
        });
        self.seen = (0..T::LANES).all(|l| !self.first.lane(l).is_nan());
    }

    /// Lane `l`'s count and the time of its first swing.
    pub(crate) fn lane(&self, l: usize) -> (u64, Option<f64>) {
        let n = self.count.lane(l) as u64;
        (n, (n > 0).then_some(self.first.lane(l)))
    }
}
