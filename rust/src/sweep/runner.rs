//! Parallel evaluation of a set of samples with cancellation and progress.
//!
//! The calling thread does no sample work: it waits for the rayon pool, and every 50 ms
//! polls the [`Cancel`] (for Python's `SignalCheck` only that thread may look at Ctrl-C)
//! and reports progress. Workers check the same `Cancel` between samples, and the
//! scenario may check it inside a long simulation, so a cancel stops within one poll plus
//! the time a simulation needs to notice.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::plan::Plan;
use super::Scenario;
use crate::error::{Error, Result};
use crate::interrupt::Cancel;

/// Largest number of samples one call may evaluate (a row costs well under 1 kB).
pub const MAX_SWEEP_SAMPLES: usize = 10_000_000;

/// One failed controller run of one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// Sample index.
    pub sample: u64,
    /// Controller position in [`Scenario::controllers`].
    pub controller: usize,
    /// `"invalid-parameter"`, `"unreachable"`, `"unstable"`, `"diverged"` or `"error"`.
    pub kind: &'static str,
    /// The error's message.
    pub message: String,
}

/// The results of the samples that completed, ordered by sample index.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Sample indices, strictly increasing.
    pub samples: Vec<u64>,
    /// Drawn values, row-major (samples × perturbations).
    pub drawn: Vec<f64>,
    /// Metrics, row-major (samples × controllers × metrics); NaN where the run failed.
    pub metrics: Vec<f64>,
    /// Every failed run, by sample then controller.
    pub failures: Vec<Failure>,
    /// True when the call was cancelled before every requested sample completed.
    pub interrupted: bool,
}

fn kind(err: &Error) -> &'static str {
    match err {
        Error::InvalidParameter { .. } => "invalid-parameter",
        Error::Unreachable { .. } => "unreachable",
        Error::Unstable { .. } => "unstable",
        Error::Diverged { .. } => "diverged",
        _ => "error",
    }
}

struct Row {
    drawn: Vec<f64>,
    metrics: Vec<f64>,
    failures: Vec<Failure>,
}

fn panic_error(panic: Box<dyn std::any::Any + Send>) -> Error {
    Error::Io(format!(
        "internal error (please report): {}",
        panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "panic".into())
    ))
}

/// Evaluate a group of samples on every controller (together, where the scenario can);
/// `None` for a sample cancelled part-way.
fn rows(
    scenario: &dyn Scenario,
    plan: &Plan,
    indices: &[u64],
    cancel: &dyn Cancel,
) -> Vec<Option<Row>> {
    let n_metrics = scenario.metrics().len();
    let n_controllers = scenario.controllers().len();
    // Each draw's values feed the runs; its drawn perturbations move into its row.
    let mut inputs: Vec<(Vec<f64>, u64)> = Vec::with_capacity(indices.len());
    let mut out: Vec<Option<Row>> = Vec::with_capacity(indices.len());
    for &i in indices {
        let d = plan.draw(i);
        inputs.push((d.values, d.noise_seed));
        out.push(Some(Row {
            drawn: d.drawn,
            metrics: Vec::with_capacity(n_controllers * n_metrics),
            failures: Vec::new(),
        }));
    }
    let items: Vec<(&[f64], u64)> = inputs.iter().map(|(v, s)| (&v[..], *s)).collect();
    for c in 0..n_controllers {
        let together = if items.len() > 1 {
            catch_unwind(AssertUnwindSafe(|| {
                scenario.evaluate_many(&items, c, cancel)
            }))
            .ok()
            .filter(|v| v.len() == items.len())
        } else {
            None
        };
        // One by one when not grouped, or when the group panicked (so that the panic is
        // the failure of the sample that raised it).
        let outcomes: Vec<Result<Vec<f64>>> = together.unwrap_or_else(|| {
            items
                .iter()
                .map(|(v, seed)| {
                    catch_unwind(AssertUnwindSafe(|| scenario.evaluate(v, *seed, c, cancel)))
                        .unwrap_or_else(|p| Err(panic_error(p)))
                })
                .collect()
        });
        for ((slot, outcome), &index) in out.iter_mut().zip(outcomes).zip(indices) {
            let Some(row) = slot else { continue };
            let err = match outcome {
                Ok(m) if m.len() == n_metrics => {
                    row.metrics.extend_from_slice(&m);
                    continue;
                }
                Ok(m) => Error::Io(format!(
                    "internal error: the scenario returned {} metrics, expected {n_metrics}",
                    m.len()
                )),
                Err(Error::Interrupted) => {
                    *slot = None;
                    continue;
                }
                Err(e) => e,
            };
            if cancel.cancelled() {
                *slot = None;
                continue;
            }
            row.metrics
                .extend(std::iter::repeat(f64::NAN).take(n_metrics));
            row.failures.push(Failure {
                sample: index,
                controller: c,
                kind: kind(&err),
                message: err.to_string(),
            });
        }
    }
    out
}

/// Evaluate `samples` (strictly increasing indices) on `threads` threads (0: one per
/// core). `progress(done)` is called on the calling thread about every 50 ms and at the
/// end; returning `false` stops the sweep like a cancel. A cancel returns `Ok` with
/// `interrupted` set and every sample completed so far.
pub fn run(
    scenario: &dyn Scenario,
    plan: &Plan,
    samples: &[u64],
    threads: usize,
    cancel: &dyn Cancel,
    progress: &mut dyn FnMut(usize) -> bool,
) -> Result<Table> {
    if samples.len() > MAX_SWEEP_SAMPLES {
        return Err(Error::invalid(
            "samples",
            samples.len(),
            format!("at most {MAX_SWEEP_SAMPLES} samples per call"),
        ));
    }
    if let Some(w) = samples.windows(2).find(|w| w[1] <= w[0]) {
        return Err(Error::invalid(
            "samples",
            format!("{} after {}", w[1], w[0]),
            "strictly increasing sample indices",
        ));
    }
    let done = AtomicUsize::new(0);
    let rows: Vec<Option<Row>> = crate::interrupt::watched(
        threads,
        "sweep",
        cancel,
        || progress(done.load(Ordering::Relaxed)),
        |worker_cancel, threads_used| {
            // Groups of up to the scenario's batch width, but small enough to give every
            // thread work; the grouping does not change a bit of the table
            // (`Scenario::evaluate_many`).
            let width = scenario
                .batch_width()
                .clamp(1, 64)
                .min(samples.len().div_ceil(threads_used.max(1)).max(1));
            // Indexed map then a flatten: an unindexed parallel flat-map collects through a
            // linked list of per-group vectors, seconds for millions of samples after a
            // cancel.
            let groups: Vec<Vec<Option<Row>>> = samples
                .par_chunks(width)
                .with_max_len(1)
                .map(|group| {
                    if worker_cancel.cancelled() {
                        return Vec::new();
                    }
                    let r = rows(scenario, plan, group, worker_cancel);
                    done.fetch_add(r.iter().filter(|x| x.is_some()).count(), Ordering::Relaxed);
                    r
                })
                .collect();
            let mut flat = Vec::with_capacity(samples.len());
            for (group, r) in samples.chunks(width).zip(groups) {
                if r.is_empty() {
                    flat.extend(group.iter().map(|_| None));
                } else {
                    flat.extend(r);
                }
            }
            flat
        },
    )?;

    let n_drawn = plan.perturbations().len();
    let n_out = scenario.controllers().len() * scenario.metrics().len();
    let mut table = Table {
        samples: Vec::with_capacity(rows.len()),
        drawn: Vec::with_capacity(rows.len() * n_drawn),
        metrics: Vec::with_capacity(rows.len() * n_out),
        failures: Vec::new(),
        interrupted: false,
    };
    for (&i, row) in samples.iter().zip(rows) {
        match row {
            Some(r) => {
                table.samples.push(i);
                table.drawn.extend_from_slice(&r.drawn);
                table.metrics.extend_from_slice(&r.metrics);
                table.failures.extend(r.failures);
            }
            None => table.interrupted = true,
        }
    }
    progress(table.samples.len());
    Ok(table)
}
