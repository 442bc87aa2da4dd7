//! The one driver every method runs under: it reads the loop's inputs (the reference and
//! the load) a block of steps ahead, asks the method for a step, records, counts K_P's
//! swings, checks for divergence and for cancellation. A method only steps its state.

use super::gains::Swings;
use super::record::{plan, Recorder, Want, FIELDS};
use super::reference::{leg_paths_at, LegPath, Reference};
use super::run::Servo;
use super::value::Value;
use crate::error::{Error, Result};
use crate::interrupt::Cancel;

/// The loop's inputs at one instant, in motor degrees: the reference r, its rate ṙ and
/// acceleration r̈, and the load at the plant input (controller output units).
#[derive(Clone, Copy)]
pub(crate) struct Inputs<T> {
    pub(crate) r: T,
    pub(crate) rd: T,
    pub(crate) rdd: T,
    pub(crate) load: T,
}

/// What a method reports of the instant its step starts at.
#[derive(Clone, Copy)]
pub(crate) struct Signals<T> {
    /// The reference the position loop read (the sampled loop holds it between updates).
    pub(crate) r: T,
    pub(crate) theta: T,
    pub(crate) w: T,
    pub(crate) wr: T,
    pub(crate) e: T,
    pub(crate) u: T,
    pub(crate) kp: T,
    pub(crate) ki: T,
    /// Whether the gains were updated at this instant.
    pub(crate) updated: bool,
}

/// One simulation method: its constants, the state one step carries to the next, and
/// the step.
pub(crate) trait Step<T: Value> {
    /// What a step carries to the next (a plain value the loop keeps in registers; the
    /// method's own fields hold constants and state off the step's chain).
    type State: Copy;
    /// The state at the run's start.
    fn state(&self) -> Self::State;
    /// The steps ahead are `h` s long (the exact method's vary between recorded times;
    /// the others' do not).
    fn set_step(&mut self, _h: f64) -> Result<()> {
        Ok(())
    }
    /// The signals at time `t` s, where the inputs are `now`, and `state` advanced to the
    /// next instant, where they are `next` (`None` at the run's last instant).
    fn step(
        &mut self,
        state: &mut Self::State,
        t: f64,
        now: &Inputs<T>,
        next: Option<&Inputs<T>>,
    ) -> Signals<T>;
    /// Whether every state is finite.
    fn finite(state: &Self::State) -> bool;
}

/// Steps between two divergence checks (a power of two): a run that diverges stops at
/// the first check after the angle passes the bound or the state stops being finite, so
/// the reported time is late by less than this many steps (2.6·10⁻⁵ s at the fuzzy
/// preset's 2·10⁻⁷ s). Recorded samples are checked too. Cancellation is polled every
/// [`CANCEL_CHECK`] steps, at a divergence check.
pub(crate) const DIVERGENCE_CHECK: u64 = 128;

/// Steps between two polls of the cancel (a multiple of [`DIVERGENCE_CHECK`]).
const CANCEL_CHECK: u64 = 1 << 16;

pub(crate) fn diverged(t: f64, theta: f64, bound: f64) -> Error {
    Error::Diverged {
        time: t,
        detail: if theta.is_finite() {
            format!(
                "|angle| = {:e} deg exceeds divergence_bound_deg = {bound} deg",
                theta.abs()
            )
        } else {
            "the state became non-finite".into()
        },
    }
}

/// The most lanes a batch advances together.
pub(crate) const MAX_LANES: usize = 8;

/// Steps whose inputs the driver reads in one call.
pub(crate) const BLOCK: usize = 32;

/// Where the inputs come from: one reference per lane (or one shared by all), the
/// transmission and the load step of each lane.
pub(crate) struct Source<'a, T> {
    t0: f64,
    refs: Vec<&'a dyn Reference>,
    /// The lanes' own references as tables, when there are several and every one is a
    /// [`LegPath`] (read lane-wise; a single reference is called through the trait).
    paths: Option<Vec<&'a LegPath>>,
    shared: bool,
    rates: bool,
    tr: T,
    load_time: T,
    load: T,
    loaded: bool,
}

impl<'a, T: Value> Source<'a, T> {
    /// For `servos` on `refs` (one each); `rates`: whether the method reads ṙ and r̈.
    pub(crate) fn new(servos: &[&Servo], refs: &[&'a dyn Reference], rates: bool) -> Self {
        let lane = |l: usize| servos[l.min(servos.len() - 1)].config();
        let shared = refs.iter().all(|r| std::ptr::addr_eq(*r, refs[0]));
        let refs: Vec<&'a dyn Reference> =
            (0..T::LANES).map(|l| refs[l.min(refs.len() - 1)]).collect();
        Source {
            t0: refs[0].start(),
            paths: (T::LANES > 1 && !shared)
                .then(|| refs.iter().map(|r| r.leg_path()).collect())
                .flatten(),
            refs,
            shared,
            rates,
            tr: T::from_fn(|l| lane(l).transmission),
            load_time: T::from_fn(|l| lane(l).load.map_or(f64::INFINITY, |_| lane(l).load_time_s)),
            load: T::from_fn(|l| lane(l).load.unwrap_or(0.0)),
            loaded: servos.iter().any(|s| s.config().load.is_some()),
        }
    }

    /// The references' start, s (every lane's).
    pub(crate) fn start(&self) -> f64 {
        self.t0
    }

    /// The inputs at `t` s.
    pub(crate) fn read(&self, t: f64) -> Inputs<T> {
        let zero = T::splat(0.0);
        let mut out = [Inputs {
            r: zero,
            rd: zero,
            rdd: zero,
            load: zero,
        }];
        self.read_many(&[t], &mut out);
        out[0]
    }

    /// The inputs at each of `ts` s (at most [`BLOCK`] times), into `out` (as long; the
    /// shorter of the two is read).
    #[inline(always)]
    pub(crate) fn read_many(&self, ts: &[f64], out: &mut [Inputs<T>]) {
        let n = ts.len().min(out.len()).min(BLOCK);
        match &self.paths {
            _ if T::LANES == 1 || self.shared => {
                let mut q = [[0.0; 3]; BLOCK];
                self.eval_many(self.refs[0], &ts[..n], &mut q[..n]);
                for j in 0..n {
                    out[j] = self.inputs(ts[j], q[j].map(T::splat));
                }
            }
            Some(p) => {
                for j in 0..n {
                    out[j] = self.inputs(ts[j], leg_paths_at(p, ts[j], self.rates));
                }
            }
            None => {
                let mut q = [[[0.0; 3]; BLOCK]; MAX_LANES];
                for (ql, r) in q.iter_mut().zip(&self.refs) {
                    self.eval_many(*r, &ts[..n], &mut ql[..n]);
                }
                for j in 0..n {
                    out[j] = self.inputs(ts[j], [0, 1, 2].map(|i| T::from_fn(|l| q[l][j][i])));
                }
            }
        }
    }

    /// The inputs at `t` s from the references' (q, q̇, q̈) there.
    #[inline(always)]
    fn inputs(&self, t: f64, q: [T; 3]) -> Inputs<T> {
        let load = if self.loaded {
            T::select(T::splat(t).lt(self.load_time), T::splat(0.0), self.load)
        } else {
            T::splat(0.0)
        };
        Inputs {
            r: self.tr * q[0],
            rd: self.tr * q[1],
            rdd: self.tr * q[2],
            load,
        }
    }

    /// `r` at each of `ts` (at most [`BLOCK`]): (q, q̇, q̈), or q alone when the method
    /// reads no rates. One call through the trait a block: the reference's own loop is
    /// compiled with its `eval` inlined, and the step's loop holds its state in registers
    /// instead of saving it around a call a step.
    #[inline(always)]
    fn eval_many(&self, r: &dyn Reference, ts: &[f64], out: &mut [[f64; 3]]) {
        if self.rates {
            r.eval_many(ts, out);
        } else {
            let mut p = [0.0; BLOCK];
            let n = ts.len().min(BLOCK);
            r.position_many(&ts[..n], &mut p[..n]);
            for (o, &q) in out.iter_mut().zip(&p[..n]) {
                *o = [q, 0.0, 0.0];
            }
        }
    }
}

/// A run of `steps` steps of `h` s from `start`, the last one ending at `end`. With
/// `added`, a step's end is its start plus h (the trapezoidal method's reading); without,
/// the grid point start + (i + 1)·h. The two differ by a rounding, which the fuzzy PI's
/// limit cycle amplifies, so each method keeps the reading its results were made with.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Segment {
    start: f64,
    h: f64,
    steps: u64,
    end: f64,
    added: bool,
}

/// The steps of a run and where its recorded times fall on them.
pub(crate) struct Timeline {
    t0: f64,
    segments: Vec<Segment>,
    pub(crate) wants: Vec<Want>,
}

impl Timeline {
    /// Steps of `h` s from `t0` until the last recorded time is covered; times between
    /// steps are interpolated.
    pub(crate) fn uniform(t0: f64, h: f64, times: &[f64], added: bool) -> Self {
        let steps = ((times.last().copied().unwrap_or(t0) - t0) / h - 1e-9)
            .ceil()
            .max(0.0) as u64;
        Timeline {
            t0,
            segments: vec![Segment {
                start: t0,
                h,
                steps,
                end: t0 + steps as f64 * h,
                added,
            }],
            wants: plan(times, t0, h),
        }
    }

    /// Steps onto every recorded time, in equal steps no longer than `h` s between two of
    /// them (exactly `h` on the step grid, within a millionth of a step: the rounding of
    /// the recorded times, not a different step).
    pub(crate) fn onto(t0: f64, h: f64, times: &[f64]) -> Self {
        let (mut t, mut k) = (t0, 0u64);
        let mut segments = Vec::new();
        let mut wants = Vec::with_capacity(times.len());
        for &target in times {
            let span = target - t;
            if span > 1e-12 * h.max(target.abs()) {
                let m = (span / h - 1e-9).ceil().max(1.0);
                let hs = if (span - m * h).abs() <= 1e-6 * h {
                    h
                } else {
                    span / m
                };
                segments.push(Segment {
                    start: t,
                    h: hs,
                    steps: m as u64,
                    end: target,
                    added: false,
                });
                k += m as u64;
                t = target;
            }
            wants.push((k, 0.0));
        }
        Timeline {
            t0,
            segments,
            wants,
        }
    }

    fn end(&self) -> f64 {
        self.segments.last().map_or(self.t0, |s| s.end)
    }
}

/// What the driver checks as it goes: the divergence bound and the cancel.
pub(crate) struct Watch<'a> {
    pub(crate) bound: f64,
    pub(crate) cancel: &'a dyn Cancel,
}

/// Run `method` along `timeline` on the inputs of `source`, recording into `rec` and
/// counting swings into `swings`; the number of steps taken. The loop also runs compiled
/// for AVX2 where the CPU has it (wheels target baseline x86-64): the same arithmetic (no
/// fused multiply-adds) in three-operand instructions, which drop the baseline build's
/// register copies (`docs/perf-history.md`). A `target_feature` reaches only the code
/// inlined into it, so the loop is inlined.
#[inline(never)]
pub(crate) fn drive<T: Value, S: Step<T>>(
    method: &mut S,
    source: &Source<'_, T>,
    timeline: &Timeline,
    rec: &mut Recorder<'_, T>,
    swings: &mut Swings<T>,
    watch: &Watch<'_>,
) -> Result<u64> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[target_feature(enable = "avx2")]
        fn avx2<T: Value, S: Step<T>>(
            method: &mut S,
            source: &Source<'_, T>,
            timeline: &Timeline,
            rec: &mut Recorder<'_, T>,
            swings: &mut Swings<T>,
            watch: &Watch<'_>,
        ) -> Result<u64> {
            steps(method, source, timeline, rec, swings, watch)
        }
        // SAFETY: the CPU has AVX2 (detected just above), the only feature `avx2` is
        // compiled for.
        return unsafe { avx2(method, source, timeline, rec, swings, watch) };
    }
    steps(method, source, timeline, rec, swings, watch)
}

/// [`drive`]'s loop.
#[inline(always)]
fn steps<T: Value, S: Step<T>>(
    method: &mut S,
    source: &Source<'_, T>,
    timeline: &Timeline,
    rec: &mut Recorder<'_, T>,
    swings: &mut Swings<T>,
    watch: &Watch<'_>,
) -> Result<u64> {
    let mut k = 0u64;
    let mut state = method.state();
    // Held here rather than behind `swings`, so the step keeps them in registers.
    let mut sw = *swings;
    // The next step at which the driver looks up from the loop (to record, or check).
    let mut due = 0u64;
    // A block's step times and the times of their ends; the inputs at the block's start
    // and then at each step's end, read where they lie.
    let (mut ts, mut tn) = ([0.0; BLOCK], [0.0; BLOCK]);
    let mut inputs = [source.read(timeline.t0); BLOCK + 1];
    let mut held = inputs[0];
    for seg in &timeline.segments {
        method.set_step(seg.h)?;
        // The step count as a float, counted (a 64-bit integer's conversion is long).
        let mut fi = 0.0;
        let mut i = 0;
        while i < seg.steps {
            let n = (seg.steps - i).min(BLOCK as u64) as usize;
            for j in 0..n {
                ts[j] = seg.start + fi * seg.h;
                fi += 1.0;
                tn[j] = if seg.added {
                    ts[j] + seg.h
                } else if i + j as u64 + 1 == seg.steps {
                    seg.end
                } else {
                    seg.start + fi * seg.h
                };
            }
            source.read_many(&tn[..n], &mut inputs[1..=n]);
            for j in 0..n {
                let t = ts[j];
                // One lane's inputs are copied (the loop keeps them in registers); a batch's
                // do not fit there and are read where they lie.
                let now = if T::LANES == 1 { &held } else { &inputs[j] };
                let s = method.step(&mut state, t, now, Some(&inputs[j + 1]));
                if s.updated {
                    sw.update(s.kp, t);
                }
                if k == due {
                    due = look(S::finite(&state), k, t, &s, rec, watch)?;
                }
                if T::LANES == 1 {
                    held = inputs[j + 1];
                }
                k += 1;
            }
            inputs[0] = inputs[n];
            i += n as u64;
        }
    }
    let t = timeline.end();
    let s = method.step(&mut state, t, &inputs[0], None);
    if s.updated {
        sw.update(s.kp, t);
    }
    look(S::finite(&state), k, t, &s, rec, watch)?;
    *swings = sw;
    Ok(k)
}

/// The driver's look at step `k` (time `t`): record what is wanted there, check for
/// divergence and, now and then, for cancellation; the next step it must look at. Out of
/// line: most steps do not come here.
#[inline(never)]
fn look<T: Value>(
    finite: bool,
    k: u64,
    t: f64,
    s: &Signals<T>,
    rec: &mut Recorder<'_, T>,
    watch: &Watch<'_>,
) -> Result<u64> {
    if s.theta.beyond(watch.bound) || !finite {
        return Err(failed(t, s.theta, watch.bound));
    }
    if k & (CANCEL_CHECK - 1) == 0 && watch.cancel.cancelled() {
        return Err(Error::Interrupted);
    }
    if k == rec.next {
        let sample: [T; FIELDS] = [T::splat(t), s.r, s.theta, s.w, s.wr, s.e, s.u, s.kp, s.ki];
        rec.at(k, &sample);
    }
    let check = (k | (DIVERGENCE_CHECK - 1)) + 1;
    Ok(rec.next.min(check))
}

/// An error when the angle of any lane is beyond the bound or the state is not finite.
#[cold]
#[inline(never)]
fn failed<T: Value>(t: f64, theta: T, bound: f64) -> Error {
    let l = (0..T::LANES)
        .find(|&l| theta.lane(l).beyond(bound))
        .unwrap_or(0);
    diverged(t, theta.lane(l), bound)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::servo::{config, joint_reference};
    use crate::servo::config::Controller;
    use crate::servo::reference::{QuinticMove, Sampled};
    use crate::servo::value::Lanes;

    /// The inputs a block read gives, bit for bit the references' own (q, q̇, q̈) times
    /// the transmission, in every lane: one reference shared, the lanes' own tables, and
    /// references of different kinds.
    #[test]
    fn a_block_read_is_each_references_own_value() {
        let mut c = config(Controller::Pi);
        c.transmission = 3.0;
        let servo = Servo::new(&c).unwrap();
        let servos = [&servo; 4];
        let (leg1, leg3) = (joint_reference(1).unwrap(), joint_reference(3).unwrap());
        let quintic = QuinticMove {
            t0: 0.05,
            duration: 0.2,
            from: 1.0,
            to: -4.0,
            horizon: 0.3,
        };
        let t: Vec<f64> = (0..31).map(|i| i as f64 * 0.01).collect();
        let q: Vec<f64> = t.iter().map(|t| t * t).collect();
        let sampled = Sampled::new(t, q).unwrap();
        let sets: [[&dyn Reference; 4]; 3] = [
            [&leg3; 4],
            [&leg1, &leg3, &leg3, &leg1],
            [&leg1, &quintic, &sampled, &leg3],
        ];
        let ts: Vec<f64> = (0..BLOCK).map(|i| 0.013 * i as f64 - 0.01).collect();
        for refs in &sets {
            for rates in [true, false] {
                let source = Source::<Lanes<4>>::new(&servos, refs, rates);
                let mut out = [source.read(0.0); BLOCK];
                source.read_many(&ts, &mut out);
                for (j, &t) in ts.iter().enumerate() {
                    for (l, r) in refs.iter().enumerate() {
                        let want = if rates {
                            r.eval(t)
                        } else {
                            [r.position(t), 0.0, 0.0]
                        };
                        let got = [out[j].r, out[j].rd, out[j].rdd].map(|v| v.lane(l));
                        assert_eq!(got.map(f64::to_bits), want.map(|v| (3.0 * v).to_bits()));
                    }
                }
            }
        }
    }
}
