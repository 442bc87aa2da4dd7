//! What a run keeps: the recorded signals at the times asked for, decoupled from the
//! stepping (a run stores only the samples it is asked for).

use super::value::Value;
use crate::error::{sample_count, Error, Result};

/// Which samples a run keeps.
#[derive(Debug, Clone, Copy)]
pub enum Record<'a> {
    /// Every k-th step from the start (k ≥ 1), and the final time.
    Every(usize),
    /// These times, s (strictly increasing, inside the run). The exact method steps onto
    /// each; the other methods interpolate linearly between the two steps around it.
    Times(&'a [f64]),
    /// Every `record_step_s` of the configuration, rounded to a whole number of steps
    /// (at least one), and the final time.
    Config,
}

/// The recorded signals, in the order of [`Response`]'s fields and of [`SIGNALS`].
pub(crate) const FIELDS: usize = 9;

/// The names of a response's recorded signals, in order (t, r, θ, w, w_r, e, u, K_P,
/// K_I), as the binding hands them to Python; `error` = output − reference follows them.
pub const SIGNALS: [&str; FIELDS] = [
    "t",
    "reference",
    "output",
    "speed",
    "speed_reference",
    "speed_error",
    "u",
    "kp",
    "ki",
];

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
    /// Speed w = θ', deg/s.
    pub speed: Vec<f64>,
    /// Speed reference w_r (the position controller's output), deg/s.
    pub speed_reference: Vec<f64>,
    /// Speed error e = w_r − w (the fuzzy PI's input), deg/s.
    pub speed_error: Vec<f64>,
    /// Controller output u (after saturation).
    pub u: Vec<f64>,
    /// Speed PI gain K_P in use.
    pub kp: Vec<f64>,
    /// Speed PI gain K_I in use.
    pub ki: Vec<f64>,
    /// Tracking error θ − r.
    pub error: Vec<f64>,
    /// Steps taken.
    pub steps: u64,
    /// Swings of K_P between the bottom and top quarters of the range its schedule allows,
    /// counted at every gain update (a Schmitt trigger, in the run); 0 for a fixed-gain PI.
    pub kp_swings: u64,
    /// Time of the first swing, s.
    pub kp_first_swing_s: Option<f64>,
}

impl Response {
    pub(crate) fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Response {
            t: v(),
            reference: v(),
            output: v(),
            speed: v(),
            speed_reference: v(),
            speed_error: v(),
            u: v(),
            kp: v(),
            ki: v(),
            error: v(),
            ..Response::default()
        }
    }

    /// The recorded signals of [`SIGNALS`], in that order.
    pub fn signals(&self) -> [&[f64]; FIELDS] {
        [
            &self.t,
            &self.reference,
            &self.output,
            &self.speed,
            &self.speed_reference,
            &self.speed_error,
            &self.u,
            &self.kp,
            &self.ki,
        ]
    }

    fn signals_mut(&mut self) -> [&mut Vec<f64>; FIELDS] {
        [
            &mut self.t,
            &mut self.reference,
            &mut self.output,
            &mut self.speed,
            &mut self.speed_reference,
            &mut self.speed_error,
            &mut self.u,
            &mut self.kp,
            &mut self.ki,
        ]
    }

    fn push(&mut self, s: &[f64; FIELDS]) {
        for (v, x) in self.signals_mut().into_iter().zip(s) {
            v.push(*x);
        }
        self.error.push(s[2] - s[1]);
    }
}

/// The times `Record::Every(k)` records for a run of `n` steps of `h` s from `t0`: every
/// k-th step and the end.
pub(crate) fn every_times(t0: f64, h: f64, n: usize, k: usize) -> Result<Vec<f64>> {
    if k == 0 {
        return Err(Error::invalid("record_every", 0, "an integer >= 1 (steps)"));
    }
    let count = n / k + 1 + usize::from(n % k != 0);
    sample_count("recording", count)?;
    let mut ts: Vec<f64> = (0..=n / k).map(|j| t0 + (j * k) as f64 * h).collect();
    if n % k != 0 {
        ts.push(t0 + n as f64 * h);
    }
    Ok(ts)
}

/// Where a recorded time falls: the step at or below it and the fraction to the next
/// step (0 on the step).
pub(crate) type Want = (u64, f64);

/// The recording plan on a uniform grid of step h from t0.
pub(crate) fn plan(times: &[f64], t0: f64, h: f64) -> Vec<Want> {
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

/// Records the wanted samples of one run, or of every lane of a batch, as the driver
/// passes the steps: a sample on a step is kept as it is, one between two steps is
/// interpolated linearly between them.
pub(crate) struct Recorder<'a, T> {
    times: &'a [f64],
    wants: Vec<Want>,
    wi: usize,
    /// The next step to look at.
    pub(crate) next: u64,
    snap: [T; FIELDS],
    pub(crate) out: Vec<Response>,
}

impl<'a, T: Value> Recorder<'a, T> {
    /// For `lanes` runs recording `times`, planned at `wants`.
    pub(crate) fn new(times: &'a [f64], wants: Vec<Want>, lanes: usize) -> Self {
        Recorder {
            times,
            next: wants.first().map_or(u64::MAX, |w| w.0),
            wants,
            wi: 0,
            snap: [T::splat(0.0); FIELDS],
            out: (0..lanes)
                .map(|_| Response::with_capacity(times.len()))
                .collect(),
        }
    }

    /// The signals `s` of step `k` (the driver calls this when `k == self.next`). Out of
    /// line and cold: inlined, the step would prepare it every time.
    #[cold]
    #[inline(never)]
    pub(crate) fn at(&mut self, k: u64, s: &[T; FIELDS]) {
        let want = |r: &Self| r.wants.get(r.wi).copied();
        while let Some((kw, fr)) = want(self).filter(|&(kw, fr)| fr > 0.0 && kw + 1 == k) {
            debug_assert_eq!(kw + 1, k);
            let mut m = [T::splat(0.0); FIELDS];
            for (j, mj) in m.iter_mut().enumerate() {
                *mj = self.snap[j] + (s[j] - self.snap[j]) * fr;
            }
            m[0] = T::splat(self.times[self.wi]);
            self.push(&m);
            self.wi += 1;
        }
        while want(self).is_some_and(|(kw, fr)| kw == k && fr == 0.0) {
            let mut m = *s;
            m[0] = T::splat(self.times[self.wi]);
            self.push(&m);
            self.wi += 1;
        }
        match want(self) {
            Some((kw, _)) if kw == k => {
                self.snap = *s;
                self.next = k + 1;
            }
            w => self.next = w.map_or(u64::MAX, |w| w.0),
        }
    }

    fn push(&mut self, m: &[T; FIELDS]) {
        for (l, r) in self.out.iter_mut().enumerate() {
            r.push(&m.map(|v| v.lane(l)));
        }
    }

    /// The responses, once every wanted time is recorded.
    pub(crate) fn finish(self) -> Result<Vec<Response>> {
        if self.wi != self.wants.len() {
            return Err(Error::invalid(
                "t",
                format!("{} recorded of {}", self.wi, self.wants.len()),
                "times inside the run",
            ));
        }
        Ok(self.out)
    }
}
