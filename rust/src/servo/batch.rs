//! Several Monte Carlo samples advanced together: the trapezoidal method on up to
//! [`LANES`] configurations at once, structure-of-arrays (every constant and state is
//! an array over lanes), so the per-step arithmetic runs lane-parallel (SIMD) and only
//! the fuzzy lookup is per lane. Each lane runs the same operations in the same order
//! as [`super::Servo::run`]'s trapezoidal step, so its results are those of a single run
//! bit for bit. The step is compiled twice, for the baseline CPU and with AVX2 chosen at
//! run time (also on AVX-512 machines, where it measured faster); in the AVX2 build the
//! products with the state and the lookup are written with intrinsics (`lanes`,
//! `Surface::pairs_lanes_avx2`), in the plain build as loops. There is no fused
//! multiply-add in either (Rust never contracts a·b + c), so the bits do not depend on
//! the CPU.

#![allow(clippy::needless_range_loop)]

use rayon::prelude::*;

use super::config::{Controller, EcSource, IntegralForm, Method, ServoConfig};
#[cfg(target_arch = "x86_64")]
use super::lanes::Avx2;
use super::lanes::{LaneMath, Lanes, Plain};
use super::metrics::Metrics;
use super::reference::Reference;
use super::run::{
    check_times, diverged, every_times, plan, reading_in, reading_out, Record, Response, Servo,
    Swings, DIVERGENCE_CHECK,
};
use super::schedule::GainSchedule;
use super::trapezoid::setup;
use crate::error::{Error, Result};
use crate::interrupt::Cancel;

/// Lanes advanced together.
pub const LANES: usize = 8;
/// Width of the batch for a chunk of at most this many configurations: one 256-bit vector
/// per operation, so two to four systems do not pay for eight.
pub const HALF_LANES: usize = 4;
/// The fewest configurations worth a batch. Measured (BENCHMARKS.md, servo): two in the
/// 4-lane batch ran at 0.96× a loop of single runs until the batch's step was made
/// faster, and at 1.3× since (30 ms runs of the paper's fuzzy PI on joint 3's path).
pub const MIN_BATCH: usize = 2;

fn same(name: &str, ok: bool) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            "differs between the configurations of a batch",
            "the same value in every configuration of a batch",
        ))
    }
}

/// Whether `c` is a configuration the batch can advance (trapezoidal method, gain outside
/// the integral, analytic ec, no measurement noise or quantisation, no feedforward, load
/// or saturation); the rest of the batch's conditions compare configurations with each other.
pub fn batchable(c: &ServoConfig) -> bool {
    c.method == Method::Trapezoidal
        && c.integral_form == IntegralForm::GainOutside
        && c.fuzzy.ec_source == EcSource::Analytic
        && c.encoder_resolution_deg == 0.0
        && c.angle_noise_deg == 0.0
        && c.speed_noise_deg_s == 0.0
        && c.velocity_feedforward == 0.0
        && c.acceleration_feedforward == 0.0
        && c.load.is_none()
        && c.saturation.is_none()
}

/// Simulate every configuration on `reference` with `schedule` and return each one's
/// metrics (recorded every `record_step`), in order. All configurations must use the
/// trapezoidal method with the same structure: controller, plant order, step, duration,
/// record step, fuzzy rate and readings; gains, factors and plant coefficients may
/// differ. Feedforward, load, noise and quantisation are not batched (use
/// [`super::simulate_joint`]). Each lane's metrics are those of
/// [`super::simulate_joint`] on its configuration, bit for bit.
pub fn simulate_batch(
    configs: &[ServoConfig],
    reference: &dyn Reference,
    schedule: &dyn GainSchedule,
    cancel: &dyn Cancel,
) -> Result<Vec<Metrics>> {
    let Some(first) = configs.first() else {
        return Ok(vec![]);
    };
    let every = ((first.record_step_s / first.step_s).round() as usize).max(1);
    let references = vec![reference; configs.len()];
    let responses =
        simulate_batch_responses(configs, &references, schedule, Record::Every(every), cancel)?;
    configs
        .iter()
        .zip(&responses)
        .map(|(c, r)| r.metrics(reference, c.transmission, &c.metrics))
        .collect()
}

/// The responses of [`Servo::run`] with `record` for every configuration, each on its
/// own reference (all starting at the same time), bit for bit, advanced [`LANES`] at a
/// time. The conditions of [`simulate_batch`] apply, and recorded times must fall on
/// steps (`Record::Every` always does; `Record::Times` between steps is refused).
pub fn simulate_batch_responses(
    configs: &[ServoConfig],
    references: &[&dyn Reference],
    schedule: &dyn GainSchedule,
    record: Record<'_>,
    cancel: &dyn Cancel,
) -> Result<Vec<Response>> {
    let Some(first) = configs.first() else {
        return Ok(vec![]);
    };
    if references.len() != configs.len() {
        return Err(Error::invalid(
            "references",
            format!("{} for {} configurations", references.len(), configs.len()),
            "one reference per configuration",
        ));
    }
    let t0 = references[0].start();
    same(
        "reference start",
        references.iter().all(|r| r.start() == t0),
    )?;
    let servos: Vec<Servo> = configs.iter().map(Servo::new).collect::<Result<_>>()?;
    let n = servos[0].plant().order();
    for (c, s) in configs.iter().zip(&servos) {
        if c.method != Method::Trapezoidal {
            return Err(Error::invalid(
                "method",
                format!("{:?}", c.method),
                "\"trapezoidal\" for a batch",
            ));
        }
        same("plant order", s.plant().order() == n)?;
        same("controller", c.controller == first.controller)?;
        same("step", c.step_s == first.step_s)?;
        same("duration", c.duration_s == first.duration_s)?;
        same("record_step", c.record_step_s == first.record_step_s)?;
        same("fuzzy_every", c.fuzzy_every == first.fuzzy_every)?;
        same(
            "divergence_bound",
            c.divergence_bound == first.divergence_bound,
        )?;
        same(
            "readings",
            c.fuzzy.input_scaling == first.fuzzy.input_scaling
                && c.fuzzy.output_scaling == first.fuzzy.output_scaling,
        )?;
        if c.integral_form != IntegralForm::GainOutside || c.fuzzy.ec_source != EcSource::Analytic {
            return Err(Error::invalid(
                "integral_form",
                "inside or ec = difference",
                "integral_form = outside and ec = analytic in a batch",
            ));
        }
        if c.encoder_resolution_deg != 0.0 || c.angle_noise_deg != 0.0 || c.speed_noise_deg_s != 0.0
        {
            return Err(Error::invalid(
                "angle_noise_deg",
                "measurement noise or encoder quantisation set",
                "none in a batch (use single runs)",
            ));
        }
        if c.saturation.is_some() {
            return Err(Error::invalid(
                "saturation",
                "set",
                "none in a batch (use single runs)",
            ));
        }
        if !batchable(c) {
            return Err(Error::invalid(
                "velocity_feedforward",
                "feedforward or load set",
                "none in a batch",
            ));
        }
    }
    // The recording plan of `Servo::run`, once for every lane.
    let times = match record {
        Record::Every(k) => every_times(first, t0, k)?,
        Record::Times(ts) => {
            check_times(first, t0, ts)?;
            if plan(ts, t0, first.step_s).iter().any(|w| w.1 != 0.0) {
                return Err(Error::invalid(
                    "t",
                    "times between steps",
                    "recorded times on the step grid in a batch",
                ));
            }
            ts.to_vec()
        }
    };
    let mut out = Vec::with_capacity(configs.len());
    for (chunk, refs) in servos.chunks(LANES).zip(references.chunks(LANES)) {
        macro_rules! dispatch {
            ($($k:literal),*) => {
                match (n, chunk.len() <= HALF_LANES) {
                    $( ($k, true) => run_lanes::<$k, { $k + 2 }, HALF_LANES>(chunk, refs, schedule, &times, cancel)?,
                       ($k, false) => run_lanes::<$k, { $k + 2 }, LANES>(chunk, refs, schedule, &times, cancel)?, )*
                    _ => return Err(Error::invalid("plant", format!("order {n}"), "order 1 to 8")),
                }
            };
        }
        out.extend(dispatch!(1, 2, 3, 4, 5, 6, 7, 8));
    }
    Ok(out)
}

/// Whether `a` and `b` may share a batch, as far as their fields tell (the batch checks
/// the realised plants itself).
fn compatible(a: &ServoConfig, b: &ServoConfig) -> bool {
    a.controller == b.controller
        && a.step_s == b.step_s
        && a.duration_s == b.duration_s
        && a.record_step_s == b.record_step_s
        && a.fuzzy_every == b.fuzzy_every
        && a.divergence_bound == b.divergence_bound
        && a.fuzzy.input_scaling == b.fuzzy.input_scaling
        && a.fuzzy.output_scaling == b.fuzzy.output_scaling
        && a.surface.same_schedule(&b.surface)
}

/// Every configuration on its own reference, recorded by `record`: each result is
/// [`Servo::run`]'s for that configuration with its own schedule, bit for bit. Those the
/// batch can take ([`batchable`], compatible with each other, at least [`MIN_BATCH`] to
/// a group of up to [`LANES`]) advance together; the rest, and any group the batch
/// refuses or that fails, run one by one, so every failure is the single run's. The batches and single
/// runs are spread over `threads` threads (0: one per core; 1: the calling thread); the
/// results do not depend on the count. `Err` only when interrupted, when the inputs do
/// not pair up, or when the threads cannot start.
pub fn run_many(
    configs: &[ServoConfig],
    references: &[&dyn Reference],
    record: Record<'_>,
    threads: usize,
    cancel: &dyn Cancel,
) -> Result<Vec<Result<Response>>> {
    if references.len() != configs.len() {
        return Err(Error::invalid(
            "references",
            format!("{} for {} configurations", references.len(), configs.len()),
            "one reference per configuration",
        ));
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, c) in configs.iter().enumerate() {
        if !batchable(c) {
            continue;
        }
        let start = references[i].start();
        match groups
            .iter_mut()
            .find(|g| compatible(&configs[g[0]], c) && references[g[0]].start() == start)
        {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    // Jobs: the batches (from [`MIN_BATCH`] configurations), then every configuration
    // no batch took, one by one.
    let mut jobs: Vec<Vec<usize>> = Vec::new();
    let mut batched = vec![false; configs.len()];
    for chunk in groups.iter().flat_map(|g| g.chunks(LANES)) {
        if chunk.len() >= MIN_BATCH {
            chunk.iter().for_each(|&i| batched[i] = true);
            jobs.push(chunk.to_vec());
        }
    }
    jobs.extend((0..configs.len()).filter(|&i| !batched[i]).map(|i| vec![i]));
    let single = |i: usize, cancel: &dyn Cancel| {
        let c = &configs[i];
        Servo::new(c).and_then(|s| s.run(references[i], c.surface.schedule(), record, cancel))
    };
    let job = |members: &Vec<usize>, cancel: &dyn Cancel| -> Vec<(usize, Result<Response>)> {
        if cancel.cancelled() {
            return vec![(members[0], Err(Error::Interrupted))];
        }
        if members.len() > 1 {
            let cs: Vec<ServoConfig> = members.iter().map(|&i| configs[i].clone()).collect();
            let rs: Vec<&dyn Reference> = members.iter().map(|&i| references[i]).collect();
            match simulate_batch_responses(&cs, &rs, cs[0].surface.schedule(), record, cancel) {
                Ok(v) => return members.iter().copied().zip(v.into_iter().map(Ok)).collect(),
                Err(Error::Interrupted) => return vec![(members[0], Err(Error::Interrupted))],
                Err(_) => {}
            }
        }
        members.iter().map(|&i| (i, single(i, cancel))).collect()
    };
    let done: Vec<Vec<(usize, Result<Response>)>> = if threads == 1 {
        jobs.iter().map(|m| job(m, cancel)).collect()
    } else {
        crate::interrupt::watched(
            threads,
            "servo",
            cancel,
            || true,
            |cancel, _| {
                jobs.par_iter()
                    .with_max_len(1)
                    .map(|m| job(m, cancel))
                    .collect()
            },
        )?
    };
    let mut out: Vec<Option<Result<Response>>> = configs.iter().map(|_| None).collect();
    for (i, r) in done.into_iter().flatten() {
        if matches!(r, Err(Error::Interrupted)) {
            return Err(Error::Interrupted);
        }
        out[i] = Some(r);
    }
    Ok(out
        .into_iter()
        .map(|r| r.unwrap_or(Err(Error::Interrupted)))
        .collect())
}

fn run_lanes<const N: usize, const M: usize, const L: usize>(
    servos: &[Servo],
    references: &[&dyn Reference],
    schedule: &dyn GainSchedule,
    times: &[f64],
    cancel: &dyn Cancel,
) -> Result<Vec<Response>> {
    match crate::isa::Isa::detect() {
        // AVX2 also where AVX-512 is available: on the development machine (an Intel
        // Xeon with AVX-512) the AVX-512 build of this loop ran at 43–54 ns a
        // system-step against 28–29 ns for AVX2 (BENCHMARKS.md, servo): the 512-bit
        // gathers and divisions, and the lower clock of heavy 512-bit code, cost more
        // than the wider registers save.
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Isa::detect` saw AVX2 and FMA (AVX-512 implies both).
        crate::isa::Isa::Avx512 | crate::isa::Isa::Avx2 => unsafe {
            lanes_avx2::<N, M, L>(servos, references, schedule, times, cancel)
        },
        crate::isa::Isa::Baseline => {
            lanes::<N, M, L, Plain>(servos, references, schedule, times, cancel)
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn lanes_avx2<const N: usize, const M: usize, const L: usize>(
    servos: &[Servo],
    references: &[&dyn Reference],
    schedule: &dyn GainSchedule,
    times: &[f64],
    cancel: &dyn Cancel,
) -> Result<Vec<Response>> {
    lanes::<N, M, L, Avx2>(servos, references, schedule, times, cancel)
}

/// Record the wanted samples at step `k`, lane by lane: r, θ, w, e, u, K_P, K_I. Out of
/// line and cold: inlined, the compiler took the lanes apart for it on every step
/// (≈ 100 instructions a step, callgrind), recorded or not.
#[cold]
#[inline(never)]
fn record<const L: usize>(
    resp: &mut [Response],
    times: &[f64],
    wants: &[(u64, f64)],
    wi: &mut usize,
    k: u64,
    [r, theta, w, e, u, kp, ki]: [&Lanes<L>; 7],
) {
    while *wi < wants.len() && wants[*wi].0 == k {
        for (l, rs) in resp.iter_mut().enumerate() {
            rs.push(&[
                times[*wi],
                r[l],
                theta[l],
                w[l],
                e[l] + w[l],
                e[l],
                u[l],
                kp[l],
                ki[l],
            ]);
        }
        *wi += 1;
    }
}

#[inline(always)]
fn lanes<const N: usize, const M: usize, const L: usize, V: LaneMath>(
    servos: &[Servo],
    references: &[&dyn Reference],
    schedule: &dyn GainSchedule,
    times: &[f64],
    cancel: &dyn Cancel,
) -> Result<Vec<Response>> {
    let used = servos.len();
    let c0 = servos[0].config();
    for s in servos {
        s.check_stability(schedule)?;
    }
    // Structure-of-arrays constants; unused lanes copy lane 0 and are ignored.
    let z = Lanes::<L>::splat(0.0);
    // The rows the state is multiplied by each step: c_θ, c_w, c_e, c_ẇ and c_eᵀN.
    let mut rows = [[z; M]; 5];
    let (mut wb, mut wz, mut wzp, mut xs) = ([z; M], [z; M], [z; M], [z; M]);
    // N by rows: nrows[i][j] = N[i][j] (a row is what `LaneMath::dots` reads).
    let mut nrows = [[z; M]; M];
    let (mut cwb, mut dz, mut kpp, mut kpi, mut kp0, mut ki0) = (z, z, z, z, z, z);
    let (mut ke, mut kec, mut kup, mut kui, mut tr, mut uprev) = (z, z, z, z, z, z);
    let (mut cewb, mut cewz, mut cewzp) = (z, z, z);
    let mut hh = 0.0;
    // Unused lanes run lane 0's system on lane 0's reference and are not recorded.
    let refs: [&dyn Reference; L] = std::array::from_fn(|l| references[l.min(used - 1)]);
    for r in &refs {
        super::run::covers(c0, *r)?;
    }
    // One evaluation a step when every lane follows the same reference. The values come
    // back as lane arrays (angle, rate, acceleration), so the step reads each as one
    // vector: read lane by lane out of per-lane triples they cost shuffles every step
    // (≈ 3 % of the batch's time, in-process A/B on joint 3's path).
    let shared = refs.iter().all(|r| std::ptr::addr_eq(*r, refs[0]));
    let eval = |t: f64| -> [Lanes<L>; 3] {
        if shared {
            let v = refs[0].eval(t);
            [Lanes::splat(v[0]), Lanes::splat(v[1]), Lanes::splat(v[2])]
        } else {
            let mut out = [z; 3];
            for l in 0..L {
                let v = refs[l].eval(t);
                (out[0][l], out[1][l], out[2][l]) = (v[0], v[1], v[2]);
            }
            out
        }
    };
    for l in 0..L {
        let s = &servos[l.min(used - 1)];
        let st = setup::<N, M>(s, schedule, refs[l])?;
        let g = s.gains();
        let f = s.config().fuzzy;
        for i in 0..M {
            for (row, v) in rows
                .iter_mut()
                .zip([&st.cth, &st.cw, &st.ce, &st.cwa, &st.cen])
            {
                row[i][l] = v[i];
            }
            wb[i][l] = st.wb[i];
            wz[i][l] = st.wz[i];
            wzp[i][l] = st.wzp[i];
            xs[i][l] = st.xs[i];
            for j in 0..M {
                nrows[i][j][l] = st.nmat[(i, j)];
            }
        }
        (cewb[l], cewz[l], cewzp[l]) = (st.cewb, st.cewz, st.cewzp);
        cwb[l] = st.cwb;
        dz[l] = st.d[st.iz];
        uprev[l] = st.u0;
        (kpp[l], kpi[l], kp0[l], ki0[l]) = (g.kpp, g.kpi, g.kp, g.ki);
        (ke[l], kec[l], kup[l], kui[l]) = (f.k_e, f.k_ec, f.k_up, f.k_ui);
        tr[l] = s.config().transmission;
        hh = st.hh;
    }
    let iz = N + 1;
    let f = c0.fuzzy;
    let fuzzy = c0.controller == Controller::FuzzyPi;
    let h = c0.step_s;
    let t0 = refs[0].start();
    // `Servo::run`'s step count and recording plan (all on the step grid for Every).
    let n_steps = ((times.last().copied().unwrap_or(t0) - t0) / h - 1e-9)
        .ceil()
        .max(0.0) as u64;
    let wants = plan(times, t0, h);
    crate::error::sample_count("recording", times.len() * L)?;
    let mut resp: Vec<Response> = (0..used)
        .map(|_| Response::with_capacity(times.len()))
        .collect();
    let mut wi = 0usize;
    let (mut kp, mut ki) = (kp0, ki0);
    let mut q = eval(t0);
    let bound = c0.divergence_bound;
    let mut fz_count = 0usize;
    let hf2 = 0.5 * (h * c0.fuzzy_every as f64);
    let mut ec_prev = Lanes::<L>::splat(f64::NAN);
    // K_P's swings lane by lane, as `Swings::update` counts them, in plain lane arrays.
    let mut swings: Vec<Swings> = servos.iter().map(|s| Swings::new(s, schedule)).collect();
    let (mut sw_lo, mut sw_hi) = (
        Lanes::<L>::splat(f64::NEG_INFINITY),
        Lanes::<L>::splat(f64::INFINITY),
    );
    for (l, sw) in swings.iter().enumerate() {
        (sw_lo[l], sw_hi[l]) = sw.thresholds();
    }
    // In f64 lane arrays (side ±1 or 0, counts exact to 2⁵³) so the update vectorises.
    let (mut sw_side, mut sw_count, mut sw_first) = (z, z, Lanes::<L>::splat(f64::NAN));
    for k in 0..=n_steps {
        let t = t0 + k as f64 * h;
        // The next step's reference first, while little else is live: the call spills
        // every vector register it finds in use.
        let qn = if k < n_steps { eval(t + h) } else { q };
        // Every product with X at once (X is read once); each in the scalar step's order.
        let [theta, w, cex, cwax, cenx] = V::dots(&rows, &xs);
        let nx = V::dots(&nrows, &xs);
        let r: Lanes<L> = Lanes::of(|l| tr[l] * q[0][l]);
        let s_in: Lanes<L> = Lanes::of(|l| kpp[l] * r[l]);
        let e: Lanes<L> = Lanes::of(|l| cex[l] + s_in[l]);
        if k & (DIVERGENCE_CHECK - 1) == 0 {
            for l in 0..used {
                if theta[l].is_nan() || theta[l].abs() > bound {
                    return Err(diverged(t, theta[l], bound));
                }
            }
            if k & 0xffff == 0 && cancel.cancelled() {
                return Err(Error::Interrupted);
            }
        }
        if fuzzy && fz_count == 0 {
            let (mut qe, mut qec) = (z, z);
            for l in 0..L {
                let rd = tr[l] * q[1][l];
                let wdot = cwb[l] * uprev[l] + cwax[l];
                let ec = kpp[l] * (rd - w[l]) + kpi[l] * (r[l] - theta[l]) - wdot;
                // At the update interval's midpoint, as the scalar step reads them.
                let back = if ec_prev[l].is_nan() { ec } else { ec_prev[l] };
                ec_prev[l] = ec;
                let (eg, ecg) = (e[l] + hf2 * ec, ec + 0.5 * (ec - back));
                (qe[l], qec[l]) = (reading_in(&f, eg, ke[l]), reading_in(&f, ecg, kec[l]));
            }
            let (mut up, mut ui) = (z, z);
            if let Some(surface) = schedule.as_pair_surface() {
                [up, ui] = V::pairs(surface, &qe, &qec);
            } else {
                schedule.outputs_lanes(&qe.0, &qec.0, &mut up.0, &mut ui.0);
            }
            for l in 0..L {
                kp[l] = kp0[l] + reading_out(&f, up[l], kup[l]);
                ki[l] = ki0[l] + reading_out(&f, ui[l], kui[l]);
            }
            // One lane-array operation at a time, as the step's arithmetic is written.
            let above: Lanes<L> = Lanes::of(|l| if kp[l] > sw_hi[l] { 1.0 } else { 0.0 });
            let below: Lanes<L> = Lanes::of(|l| if kp[l] < sw_lo[l] { 1.0 } else { 0.0 });
            let side: Lanes<L> = Lanes::of(|l| above[l] - below[l]);
            let turn: Lanes<L> = Lanes::of(|l| side[l] * sw_side[l]);
            let swing: Lanes<L> = Lanes::of(|l| if turn[l] < 0.0 { 1.0 } else { 0.0 });
            sw_count = Lanes::of(|l| sw_count[l] + swing[l]);
            sw_side = Lanes::of(|l| if side[l] != 0.0 { side[l] } else { sw_side[l] });
            sw_first = Lanes::of(|l| {
                if swing[l] > 0.0 && sw_first[l].is_nan() {
                    t
                } else {
                    sw_first[l]
                }
            });
            fz_count = c0.fuzzy_every;
        }
        if fuzzy {
            fz_count -= 1;
        }
        let u: Lanes<L> = Lanes::of(|l| kp[l] * e[l] + ki[l] * (dz[l] * xs[iz][l]));
        uprev = u;
        // Every wanted time sits on a step (`Record::Every`); it is recorded as planned.
        if wi < wants.len() && wants[wi].0 == k {
            record(
                &mut resp,
                times,
                &wants,
                &mut wi,
                k,
                [&r, &theta, &w, &e, &u, &kp, &ki],
            );
        }
        if k == n_steps {
            break;
        }
        // The scalar step's gain-outside branch (see `trapezoid`), lane by lane; N X is
        // `nx` above, row by row with the scalar `matvec`'s two partial sums (even and
        // odd columns, each in column order). Lane arrays one operation at a time (each
        // loop over lanes is one vector op).
        let rn: Lanes<L> = Lanes::of(|l| tr[l] * qn[0][l]);
        let ss: Lanes<L> = Lanes::of(|l| s_in[l] + kpp[l] * rn[l]);
        let hg: Lanes<L> = Lanes::of(|l| hh * (r[l] + rn[l]));
        let mut y0 = [z; M];
        for i in 0..M {
            for l in 0..L {
                y0[i][l] = nx[i][l] + wzp[i][l] * hg[l];
            }
        }
        let (mut t1, mut t2) = (z, z);
        for l in 0..L {
            let alpha = kp[l] * ss[l];
            let cey0 = cenx[l] + cewzp[l] * hg[l];
            let dk = ki[l] * dz[l];
            let a = hh * (kp[l] * cex[l] + dk * xs[iz][l] + alpha);
            let b = hh * ss[l];
            let qwb = kp[l] * cewb[l] + dk * wb[iz][l];
            let qy =
                kp[l] * cey0 + dk * y0[iz][l] + qwb * a + (kp[l] * cewz[l] + dk * wz[iz][l]) * b;
            t1[l] = a + hh * qy / (1.0 - hh * qwb);
            t2[l] = b;
        }
        for i in 0..M {
            for l in 0..L {
                xs[i][l] = y0[i][l] + wb[i][l] * t1[l] + wz[i][l] * t2[l];
            }
        }
        q = qn;
    }
    for (l, (rs, sw)) in resp.iter_mut().zip(&mut swings).enumerate() {
        rs.steps = n_steps;
        sw.set(sw_count[l] as u64, sw_first[l]);
        sw.finish(rs);
    }
    if resp.first().is_some_and(|r| r.t.len() != times.len()) {
        return Err(Error::invalid(
            "t",
            format!("{} recorded of {}", resp[0].t.len(), times.len()),
            "times inside the run",
        ));
    }
    Ok(resp)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interrupt::Never;

    /// The batch's plain loop (the baseline CPU's) and its AVX2 loop, each against single
    /// runs, bit for bit: the other tests of the batch run only the path this CPU takes.
    #[test]
    fn both_builds_of_the_batch_give_the_single_runs_bits() {
        let configs: Vec<ServoConfig> = (0..6)
            .map(|l| {
                let mut c = crate::paper::servo::config(Controller::FuzzyPi);
                c.duration_s = 0.004;
                c.record_step_s = 1e-4;
                c.speed_kp = 40.0 + 3.0 * l as f64;
                c
            })
            .collect();
        let path = crate::paper::servo::joint_reference(3).expect("joint 3's path");
        let sch = configs[0].surface.schedule();
        let servos: Vec<Servo> = configs
            .iter()
            .map(|c| Servo::new(c).expect("config"))
            .collect();
        let refs: Vec<&dyn Reference> = vec![&path; servos.len()];
        let every = (configs[0].record_step_s / configs[0].step_s).round() as usize;
        let times = every_times(&configs[0], path.start(), every).expect("times");
        let fields = |r: &Response| {
            [
                &r.t,
                &r.output,
                &r.speed,
                &r.speed_error,
                &r.u,
                &r.kp,
                &r.ki,
            ]
            .map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
        };
        let single: Vec<_> = servos
            .iter()
            .map(|s| {
                fields(
                    &s.run(&path, sch, Record::Every(every), &Never)
                        .expect("run"),
                )
            })
            .collect();
        let plain =
            lanes::<4, 6, LANES, Plain>(&servos, &refs, sch, &times, &Never).expect("plain");
        assert_eq!(plain.iter().map(fields).collect::<Vec<_>>(), single);
        #[cfg(target_arch = "x86_64")]
        if crate::isa::Isa::detect() != crate::isa::Isa::Baseline {
            // SAFETY: the CPU has AVX2 (checked above).
            let avx2 = unsafe { lanes_avx2::<4, 6, LANES>(&servos, &refs, sch, &times, &Never) }
                .expect("avx2");
            assert_eq!(avx2.iter().map(fields).collect::<Vec<_>>(), single);
        }
    }
}
