//! Several runs advanced together: the driver over lane arrays, calling the same step as
//! a single run, so each lane gets its single run's bits. Runs share a batch when their
//! structure agrees ([`Structure`]): method, plant order, step, options set or not. Their
//! values (gains, factors, plant coefficients, limits, seeds) may differ lane by lane.

use rayon::prelude::*;

use super::config::ServoConfig;
use super::record::{Record, Response};
use super::reference::Reference;
use super::run::{dispatch, Servo};
use super::schedule::GainSchedule;
use super::value::Lanes;
use crate::error::{Error, Result};
use crate::interrupt::Cancel;

/// Lanes advanced together.
pub const LANES: usize = 8;
/// Width of the batch for a chunk of at most this many runs: one 256-bit vector per
/// operation, so two to four runs do not pay for eight.
const HALF_LANES: usize = 4;
/// The fewest runs worth a batch.
pub const MIN_BATCH: usize = 2;

/// What must agree between the runs of a batch: everything a step branches on, and
/// what fixes its time grid. Floats by their bits.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Structure {
    order: usize,
    choices: String,
    grid: [u64; 3],
    counts: [usize; 2],
    flags: [bool; 8],
    readings: [u64; 2],
}

impl Structure {
    /// The structure of `servo`.
    pub fn of(servo: &Servo) -> Self {
        let c = servo.config();
        let g = servo.gains();
        let aw = c.saturation.map(|_| c.anti_windup);
        Structure {
            order: servo.plant().order(),
            choices: format!(
                "{:?} {:?} {:?} {:?} {:?} {:?} {:?} {aw:?}",
                c.method,
                c.controller,
                c.integral_form,
                c.fuzzy.ec_source,
                c.fuzzy.input_scaling,
                c.fuzzy.output_scaling,
                c.discretisation,
            ),
            grid: [c.step_s, c.duration_s, c.divergence_bound].map(f64::to_bits),
            counts: [c.position_every, c.fuzzy_every],
            flags: [
                c.computation_delay,
                g.kv != 0.0,
                g.ka != 0.0,
                c.load.is_some(),
                c.encoder_resolution_deg > 0.0,
                c.angle_noise_deg > 0.0 || c.speed_noise_deg_s > 0.0,
                c.fuzzy.ec_filter_s > 0.0,
                c.allow_unstable,
            ],
            readings: [c.fuzzy.input_range, c.fuzzy.output_range].map(f64::to_bits),
        }
    }
}

/// The responses of [`Servo::run`] for every servo, each on its own reference (all
/// starting at the same time) under `schedule`, advanced [`LANES`] at a time: the single
/// runs' bits. All servos must share a [`Structure`].
pub fn run_batch(
    servos: &[&Servo],
    references: &[&dyn Reference],
    schedule: &dyn GainSchedule,
    record: Record<'_>,
    cancel: &dyn Cancel,
) -> Result<Vec<Response>> {
    let Some(first) = servos.first() else {
        return Ok(vec![]);
    };
    if references.len() != servos.len() {
        return Err(Error::invalid(
            "references",
            format!("{} for {} configurations", references.len(), servos.len()),
            "one reference per configuration",
        ));
    }
    let key = Structure::of(first);
    let t0 = references[0].start();
    let mut times = Vec::new();
    for (s, r) in servos.iter().zip(references) {
        if Structure::of(s) != key || r.start() != t0 {
            return Err(Error::invalid(
                "configurations",
                "of different structures",
                "the same method, plant order, step, options and start in a batch",
            ));
        }
        s.check_stability(schedule)?;
        times = s.recorded_times(*r, record)?;
    }
    let mut out = Vec::with_capacity(servos.len());
    for (chunk, refs) in servos.chunks(LANES).zip(references.chunks(LANES)) {
        out.extend(if chunk.len() <= HALF_LANES {
            dispatch::<Lanes<HALF_LANES>>(chunk, refs, schedule, &times, cancel)?
        } else {
            dispatch::<Lanes<LANES>>(chunk, refs, schedule, &times, cancel)?
        });
    }
    Ok(out)
}

/// Every configuration on its own reference, recorded by `record`: each result is
/// [`Servo::run`]'s for that configuration with its own schedule, bit for bit. Those of
/// one [`Structure`], schedule and start advance together, from [`MIN_BATCH`] to a group
/// of up to [`LANES`]; the rest, and any group that fails, run one by one, so every
/// failure is the single run's. Batches and single runs are spread over `threads`
/// threads (0: one per core; 1: the calling thread); the results do not depend on the
/// count. `Err` only when interrupted, when the inputs do not pair up, or when the
/// threads cannot start.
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
    let servos: Vec<Result<Servo>> = configs.iter().map(Servo::new).collect();
    let jobs = jobs(configs, references, &servos);
    let job = |members: &Vec<usize>, cancel: &dyn Cancel| -> Vec<(usize, Result<Response>)> {
        if cancel.cancelled() {
            return vec![(members[0], Err(Error::Interrupted))];
        }
        let single = |i: usize| match &servos[i] {
            Ok(s) => s.run(
                references[i],
                configs[i].surface.schedule()?,
                record,
                cancel,
            ),
            Err(e) => Err(e.clone()),
        };
        if members.len() > 1 {
            let ss: Vec<&Servo> = members
                .iter()
                .filter_map(|&i| servos[i].as_ref().ok())
                .collect();
            let rs: Vec<&dyn Reference> = members.iter().map(|&i| references[i]).collect();
            let batch = configs[members[0]]
                .surface
                .schedule()
                .and_then(|sch| run_batch(&ss, &rs, sch, record, cancel));
            match batch {
                Ok(v) => return members.iter().copied().zip(v.into_iter().map(Ok)).collect(),
                Err(Error::Interrupted) => return vec![(members[0], Err(Error::Interrupted))],
                Err(_) => {}
            }
        }
        members.iter().map(|&i| (i, single(i))).collect()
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

/// The jobs of [`run_many`]: groups of one structure, schedule and start cut into
/// batches of at most [`LANES`] (from [`MIN_BATCH`]), then every run no batch took.
fn jobs(
    configs: &[ServoConfig],
    references: &[&dyn Reference],
    servos: &[Result<Servo>],
) -> Vec<Vec<usize>> {
    let mut groups: Vec<(Structure, Vec<usize>)> = Vec::new();
    for (i, s) in servos.iter().enumerate() {
        let Ok(s) = s else { continue };
        let key = Structure::of(s);
        let start = references[i].start();
        let same = |g: &(Structure, Vec<usize>)| {
            let j = g.1[0];
            g.0 == key
                && references[j].start() == start
                && configs[j].surface.same_schedule(&configs[i].surface)
        };
        match groups.iter_mut().find(|g| same(g)) {
            Some(g) => g.1.push(i),
            None => groups.push((key, vec![i])),
        }
    }
    let mut jobs: Vec<Vec<usize>> = Vec::new();
    let mut batched = vec![false; configs.len()];
    for chunk in groups.iter().flat_map(|g| g.1.chunks(LANES)) {
        if chunk.len() >= MIN_BATCH {
            chunk.iter().for_each(|&i| batched[i] = true);
            jobs.push(chunk.to_vec());
        }
    }
    jobs.extend((0..configs.len()).filter(|&i| !batched[i]).map(|i| vec![i]));
    jobs
}
