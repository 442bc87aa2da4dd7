//! The paper's tracking metrics, computed on a run's recorded samples.
//!
//! With the recorded times t₀ … t_N (T = t_N − t₀), reference r and output y (motor
//! degrees), and the tracking error e = y − r (actual minus desired):
//!
//! - `mean_error_deg` = (1/T) ∫ e dt, `rms_error_deg` = √((1/T) ∫ e² dt), both by the
//!   trapezoidal rule on the recorded samples; `max_abs_error_deg` = maxᵢ |eᵢ|.
//! - `lag_s`: the τ ∈ [0, lag_max] minimising J(τ) = mean over the samples with
//!   tᵢ − τ ≥ t₀ of (y(tᵢ) − r(tᵢ − τ))², on a grid of `lag_resolution` (0.01 ms): a
//!   1 ms scan, then a 0.1 ms scan within ±1 ms of its best, then every candidate within
//!   ±0.1 ms of that (J is smooth in τ: r is C²). `lag_rms_deg` = √J(lag).
//! - `velocity_peak_delay_s`: time of the peak |w| minus time of the peak |ṙ|.
//! - The band is `band` × stroke (stroke = max r − min r; 2 % by default).
//!   `adjustment_time_s` ("starts to track", reading 1): the first time after which |e|
//!   stays within the band until the end of the run, measured from t₀.
//!   `settling_time_s` (reading 2): the same, measured from the end of the reference's
//!   motion (`motion_end_s`, the first sample after the last one with ṙ ≠ 0) and only searched after it.
//!   Either is NaN when the error has not entered the band for good by the end of the run.
//! - `onset_delay_s`: first time |y − y₀| exceeds the band minus the first time
//!   |r − r₀| does (how late the joint starts to move).
//! - `peak_effort` = max |u|; `peak_speed_deg_s` = max |w|; K_P and K_I ranges.
//! - `kp_swings`, `kp_first_swing_s`: passages of K_P from the bottom quarter of the range
//!   its schedule allows to the top quarter or back, counted by the run at every gain
//!   update (not from the recorded samples, which would alias a fast cycle), and the time
//!   of the first.

use super::config::{MetricOptions, ServoConfig};
use super::record::Response;
use super::reference::Reference;
use crate::error::{Error, Result};

/// The metrics of one run (angles in motor degrees, times in s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Metrics {
    /// (1/T) ∫ (y − r) dt.
    pub mean_error_deg: f64,
    /// √((1/T) ∫ (y − r)² dt).
    pub rms_error_deg: f64,
    /// max |y − r| over the samples.
    pub max_abs_error_deg: f64,
    /// Final error y − r at the end of the run.
    pub final_error_deg: f64,
    /// Least-squares lag, s.
    pub lag_s: f64,
    /// RMS of y(t) − r(t − lag) over the overlap.
    pub lag_rms_deg: f64,
    /// Time of peak |w| minus time of peak |ṙ|, s.
    pub velocity_peak_delay_s: f64,
    /// First time after which |e| stays within the band, from the start, s (NaN: never).
    pub adjustment_time_s: f64,
    /// Same, measured from the end of the motion, s (NaN: not settled within the run).
    pub settling_time_s: f64,
    /// Last time the reference changes, from the start, s.
    pub motion_end_s: f64,
    /// How much later the output leaves the band around its start than the reference, s.
    pub onset_delay_s: f64,
    /// Band used, deg.
    pub band_deg: f64,
    /// max r − min r, deg.
    pub stroke_deg: f64,
    /// max |u|.
    pub peak_effort: f64,
    /// max |w|, deg/s.
    pub peak_speed_deg_s: f64,
    /// min K_P over the run.
    pub kp_min: f64,
    /// max K_P over the run.
    pub kp_max: f64,
    /// min K_I over the run.
    pub ki_min: f64,
    /// max K_I over the run.
    pub ki_max: f64,
    /// Swings of K_P across its allowed range, counted at every gain update (the run's
    /// [`Response::kp_swings`]); the fuzzy gains' limit cycle shows as thousands.
    pub kp_swings: f64,
    /// Time of the first swing, s (NaN: none).
    pub kp_first_swing_s: f64,
    /// T, s.
    pub duration_s: f64,
    /// Steps the run took.
    pub steps: u64,
}

fn trapz(t: &[f64], f: impl Fn(usize) -> f64) -> f64 {
    (1..t.len())
        .map(|i| 0.5 * (t[i] - t[i - 1]) * (f(i) + f(i - 1)))
        .sum()
}

fn argmax_abs(v: &[f64]) -> usize {
    let mut best = 0;
    for (i, x) in v.iter().enumerate() {
        if x.abs() > v[best].abs() {
            best = i;
        }
    }
    best
}

fn min_max(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

impl Response {
    /// The paper's metrics of this response against `reference` (joint units; the
    /// transmission converts), as the module defines them.
    pub fn metrics(
        &self,
        reference: &dyn Reference,
        transmission: f64,
        options: &MetricOptions,
    ) -> Result<Metrics> {
        compute(self, reference, transmission, options)
    }
}

/// Compute the metrics of `resp` against `reference` (joint units × `transmission`).
pub fn compute(
    resp: &Response,
    reference: &dyn Reference,
    transmission: f64,
    o: &MetricOptions,
) -> Result<Metrics> {
    let t = &resp.t;
    let n = t.len();
    if n < 2 {
        return Err(Error::invalid(
            "recording",
            format!("{n} samples"),
            "at least 2 recorded samples for metrics",
        ));
    }
    let (e, y, r) = (&resp.error, &resp.output, &resp.reference);
    let t0 = t[0];
    let big_t = t[n - 1] - t0;
    let (rmin, rmax) = min_max(r);
    let stroke = rmax - rmin;
    let band = o.band * stroke;
    let (lag, lag_cost) = lag_search(t, y, reference, transmission, o)?;
    let rdot: Vec<f64> = t
        .iter()
        .map(|&ti| transmission * reference.eval(ti)[1])
        .collect();
    let times = band_times(t, e, y, r, &rdot, band);
    let (_, umax) = min_max(&resp.u.iter().map(|x| x.abs()).collect::<Vec<_>>());
    let (kp_min, kp_max) = min_max(&resp.kp);
    let (ki_min, ki_max) = min_max(&resp.ki);
    let valid = |v: f64| if band > 0.0 { v } else { f64::NAN };
    Ok(Metrics {
        mean_error_deg: trapz(t, |i| e[i]) / big_t,
        rms_error_deg: (trapz(t, |i| e[i] * e[i]) / big_t).sqrt(),
        max_abs_error_deg: e.iter().fold(0.0f64, |m, x| m.max(x.abs())),
        final_error_deg: e[n - 1],
        lag_s: lag,
        lag_rms_deg: lag_cost.sqrt(),
        velocity_peak_delay_s: t[argmax_abs(&resp.speed)] - t[argmax_abs(&rdot)],
        adjustment_time_s: valid(times.adjustment),
        settling_time_s: valid(times.settling),
        motion_end_s: times.motion_end,
        onset_delay_s: times.onset,
        band_deg: band,
        stroke_deg: stroke,
        peak_effort: umax,
        peak_speed_deg_s: resp.speed.iter().fold(0.0f64, |m, x| m.max(x.abs())),
        kp_min,
        kp_max,
        ki_min,
        ki_max,
        kp_swings: resp.kp_swings as f64,
        kp_first_swing_s: resp.kp_first_swing_s.unwrap_or(f64::NAN),
        duration_s: big_t,
        steps: resp.steps,
    })
}

/// The least-squares lag of `y` behind the reference and its cost J(lag): the reference
/// on a uniform grid of the lag resolution, then a scan from coarse to fine.
fn lag_search(
    t: &[f64],
    y: &[f64],
    reference: &dyn Reference,
    transmission: f64,
    o: &MetricOptions,
) -> Result<(f64, f64)> {
    let t0 = t[0];
    let delta = o.lag_resolution_s;
    // (A run ending a rounding error short of a grid point still covers that point.)
    let nf = ((t[t.len() - 1] - t0) / delta + 1e-9).floor() as usize + 1;
    crate::error::sample_count("lag grid", nf)?;
    let rf: Vec<f64> = (0..nf)
        .map(|j| transmission * reference.eval(t0 + j as f64 * delta)[0])
        .collect();
    let pos: Vec<f64> = t.iter().map(|&ti| (ti - t0) / delta).collect();
    // Samples on the lag grid (recorded every k-th multiple of the resolution, the
    // common case) need no interpolation: r(tᵢ − τ) is a table entry.
    let on_grid: Option<Vec<usize>> = pos
        .iter()
        .map(|&p| {
            let k = p.round();
            ((p - k).abs() <= 1e-9 * k.max(1.0) && k >= 0.0 && (k as usize) < nf)
                .then_some(k as usize)
        })
        .collect();
    let contiguous = on_grid
        .as_ref()
        .is_some_and(|idx| idx.windows(2).all(|w| w[1] == w[0] + 1));
    let cost = |j: usize| -> f64 {
        let (s, cnt) = match &on_grid {
            Some(idx) => cost_on_grid(idx, contiguous, y, &rf, j),
            None => cost_between(&pos, y, &rf, j),
        };
        if cnt == 0 {
            f64::INFINITY
        } else {
            s / cnt as f64
        }
    };
    let jmax = ((o.lag_max_s / delta).round() as usize).min(nf.saturating_sub(2));
    // Coarse to fine: 1 ms, 0.1 ms, then the resolution, each around the last best.
    let coarse = ((1e-3 / delta).round() as usize).max(1);
    let mut best = (0usize, cost(0));
    let scan = |lo: usize, hi: usize, stride: usize, best: &mut (usize, f64)| {
        let mut j = lo;
        while j <= hi {
            if j != best.0 {
                let c = cost(j);
                if c < best.1 || (c == best.1 && j < best.0) {
                    *best = (j, c);
                }
            }
            j += stride;
        }
    };
    scan(0, jmax, coarse, &mut best);
    let mut stride = coarse;
    while stride > 1 {
        let next = (stride / 10).max(1);
        let (lo, hi) = (best.0.saturating_sub(stride), (best.0 + stride).min(jmax));
        scan(lo, hi, next, &mut best);
        stride = next;
    }
    Ok((best.0 as f64 * delta, best.1))
}

/// Σ (y − r(t − τ))² and its count over the samples with t − τ ≥ t₀, for samples on the
/// lag grid (`idx`: each one's grid index) at the lag of `j` grid steps. Times increase,
/// so those samples are a suffix; four partial sums break the add chain (the same sums,
/// in the same order, both ways). Recorded at every grid point from some point on (a
/// run recorded at the lag resolution, as the sweep's are), r(tᵢ − τ) is one contiguous
/// run of the table, read as a slice (it vectorises; the indexed read does not).
fn cost_on_grid(idx: &[usize], contiguous: bool, y: &[f64], rf: &[f64], j: usize) -> (f64, usize) {
    let first = idx.partition_point(|&k| k < j);
    let mut acc = [0.0; 4];
    let (ks, ys) = (&idx[first..], &y[first..]);
    if contiguous && !ks.is_empty() {
        let rs = &rf[ks[0] - j..ks[0] - j + ks.len()];
        let (yc, rc) = (ys.chunks_exact(4), rs.chunks_exact(4));
        let (ytail, rtail) = (yc.remainder(), rc.remainder());
        for (yc, rc) in yc.zip(rc) {
            for l in 0..4 {
                let d = yc[l] - rc[l];
                acc[l] += d * d;
            }
        }
        for (a, (&yi, &ri)) in acc.iter_mut().zip(ytail.iter().zip(rtail)) {
            let d = yi - ri;
            *a += d * d;
        }
    } else {
        for (kc, yc) in ks.chunks(4).zip(ys.chunks(4)) {
            for (a, (&k, &yi)) in acc.iter_mut().zip(kc.iter().zip(yc)) {
                let d = yi - rf[k - j];
                *a += d * d;
            }
        }
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3]), ks.len())
}

/// [`cost_on_grid`] for samples between grid points (`pos`: each one's position in grid
/// steps), the table interpolated linearly.
fn cost_between(pos: &[f64], y: &[f64], rf: &[f64], j: usize) -> (f64, usize) {
    let nf = rf.len();
    let (mut s, mut cnt) = (0.0, 0usize);
    for (p, yi) in pos.iter().zip(y) {
        let x = p - j as f64;
        if x < -1e-9 {
            continue;
        }
        let x = x.max(0.0);
        let k = (x.floor() as usize).min(nf - 1);
        let fr = x - k as f64;
        let rv = if k + 1 < nf {
            rf[k] + fr * (rf[k + 1] - rf[k])
        } else {
            rf[nf - 1]
        };
        let d = yi - rv;
        s += d * d;
        cnt += 1;
    }
    (s, cnt)
}

/// The band's times: adjustment (from t₀), settling (from the motion's end), the
/// motion's end and the onset delay.
struct BandTimes {
    adjustment: f64,
    settling: f64,
    motion_end: f64,
    onset: f64,
}

fn band_times(t: &[f64], e: &[f64], y: &[f64], r: &[f64], rdot: &[f64], band: f64) -> BandTimes {
    let n = t.len();
    let t0 = t[0];
    let settle_from = |start: usize| -> f64 {
        // First index after which |e| <= band for good.
        match (start..n).rev().find(|&i| e[i].abs() > band) {
            None => t[start],
            Some(i) if i + 1 < n => t[i + 1],
            Some(_) => f64::NAN,
        }
    };
    // The motion ends after the last recorded sample with a non-zero reference rate.
    let vmax = rdot.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let end_idx = (0..n)
        .rev()
        .find(|&i| rdot[i].abs() > 1e-12 * vmax)
        .map_or(0, |i| i + 1);
    let settling = if end_idx + 1 >= n {
        f64::NAN
    } else {
        settle_from(end_idx) - t[end_idx]
    };
    let first_out = |v: &[f64]| -> Option<f64> {
        let v0 = v[0];
        v.iter().position(|x| (x - v0).abs() > band).map(|i| t[i])
    };
    BandTimes {
        adjustment: settle_from(0) - t0,
        settling,
        motion_end: t[end_idx.min(n - 1)] - t0,
        onset: match (first_out(y), first_out(r)) {
            (Some(a), Some(b)) => a - b,
            _ => f64::NAN,
        },
    }
}

impl Metrics {
    /// Every metric with its name, in one order: the keys the binding hands to Python
    /// (`steps` is the run's, not a metric of the recording, and stays out).
    pub fn named(&self) -> [(&'static str, f64); 22] {
        [
            ("mean_error_deg", self.mean_error_deg),
            ("rms_error_deg", self.rms_error_deg),
            ("max_abs_error_deg", self.max_abs_error_deg),
            ("final_error_deg", self.final_error_deg),
            ("lag_s", self.lag_s),
            ("lag_rms_deg", self.lag_rms_deg),
            ("velocity_peak_delay_s", self.velocity_peak_delay_s),
            ("adjustment_time_s", self.adjustment_time_s),
            ("settling_time_s", self.settling_time_s),
            ("motion_end_s", self.motion_end_s),
            ("onset_delay_s", self.onset_delay_s),
            ("band_deg", self.band_deg),
            ("stroke_deg", self.stroke_deg),
            ("peak_effort", self.peak_effort),
            ("peak_speed_deg_s", self.peak_speed_deg_s),
            ("kp_min", self.kp_min),
            ("kp_max", self.kp_max),
            ("ki_min", self.ki_min),
            ("ki_max", self.ki_max),
            ("kp_swings", self.kp_swings),
            ("kp_first_swing_s", self.kp_first_swing_s),
            ("duration_s", self.duration_s),
        ]
    }
}

/// The metrics of recorded arrays (t, reference, output, speed, u, K_P, K_I, all of one
/// length) against the reference interpolated linearly between its samples.
pub fn of_recording(
    signals: [&[f64]; 7],
    options: &MetricOptions,
    kp_swings: u64,
    kp_first_swing_s: Option<f64>,
) -> Result<Metrics> {
    let names = ["t", "reference", "output", "speed", "u", "kp", "ki"];
    let n = signals[0].len();
    for (name, a) in names.iter().zip(&signals) {
        if a.len() != n {
            return Err(Error::invalid(
                *name,
                format!("{} samples", a.len()),
                format!("{n} samples (as t)"),
            ));
        }
    }
    let probe = ServoConfig {
        metrics: *options,
        ..crate::paper::servo::config(super::Controller::Pi)
    };
    super::options::check_ranges(&probe)?;
    probe.validate_metrics()?;
    let [t, r, y, w, u, kp, ki] = signals;
    let reference = super::Sampled::new(t.to_vec(), r.to_vec())?;
    let resp = Response {
        t: t.to_vec(),
        reference: r.to_vec(),
        output: y.to_vec(),
        speed: w.to_vec(),
        u: u.to_vec(),
        kp: kp.to_vec(),
        ki: ki.to_vec(),
        error: y.iter().zip(r).map(|(a, b)| a - b).collect(),
        kp_swings,
        kp_first_swing_s,
        ..Response::default()
    };
    resp.metrics(&reference, 1.0, options)
}
