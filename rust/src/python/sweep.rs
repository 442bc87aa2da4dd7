//! Bindings of the sweep engine: `_core.sweep_describe` and `_core.sweep_run`. Studies and
//! perturbations cross as plain data (strings, floats, lists) so that the Python side can
//! pickle them and ship them to any executor.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use super::alloc::{headroom, SWEEP_WORKING_BYTES};
use super::errors::{run, SignalCheck};
use crate::sweep::{self, Distribution, Mode, Perturbation, Plan, StudySpec};

type StudyArgs = (
    String,
    Vec<String>,
    Vec<(String, f64)>,
    Vec<(String, String)>,
);
/// (parameter, family, numbers, weights, mode)
type PerturbationArgs = (String, String, Vec<f64>, Vec<f64>, String);
type Described = (Vec<(String, String, f64, String)>, Vec<String>, Vec<String>);

fn spec(study: StudyArgs) -> StudySpec {
    StudySpec {
        study: study.0,
        controllers: study.1,
        nominal: study.2,
        options: study.3,
    }
}

/// The study's parameter registry [(name, unit, nominal, description)], controllers and
/// metrics.
#[pyfunction]
fn sweep_describe(py: Python<'_>, study: StudyArgs) -> PyResult<Described> {
    let spec = spec(study);
    run(py, || {
        let s = sweep::build(&spec)?;
        Ok((
            s.parameters()
                .iter()
                .map(|p| {
                    (
                        p.name.clone(),
                        p.unit.to_string(),
                        p.nominal,
                        p.description.to_string(),
                    )
                })
                .collect(),
            s.controllers().to_vec(),
            s.metrics().to_vec(),
        ))
    })
}

type RunOut<'py> = (
    Bound<'py, PyArray1<u64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Vec<(u64, usize, &'static str, String)>,
    bool,
);

/// Evaluate `samples` (strictly increasing) of the study under the perturbations on
/// `threads` threads (0: all cores). Returns (samples, drawn (n, p), metrics
/// (n, controllers·metrics), failures [(sample, controller, kind, message)], interrupted).
/// `progress(done)` is called about every 50 ms; a Ctrl-C returns the completed samples
/// with `interrupted` true.
#[pyfunction]
#[pyo3(signature = (study, perturbations, seed, samples, threads=0, progress=None))]
fn sweep_run<'py>(
    py: Python<'py>,
    study: StudyArgs,
    perturbations: Vec<PerturbationArgs>,
    seed: u64,
    samples: Vec<u64>,
    threads: usize,
    progress: Option<Py<PyAny>>,
) -> PyResult<RunOut<'py>> {
    let spec = spec(study);
    let check = SignalCheck::new();
    // An exception raised by the progress callback (a KeyboardInterrupt from tqdm or the
    // user's code) stops the sweep and is re-raised after it, never swallowed.
    let raised: std::sync::Mutex<Option<PyErr>> = std::sync::Mutex::new(None);
    let mut table = run(py, || {
        let scenario = sweep::build(&spec)?;
        let perturbations = perturbations
            .iter()
            .map(|(name, family, args, weights, mode)| {
                Ok(Perturbation {
                    parameter: name.clone(),
                    distribution: Distribution::from_parts(name, family, args, weights)?,
                    mode: Mode::from_name(mode)?,
                })
            })
            .collect::<crate::Result<Vec<_>>>()?;
        let plan = Plan::new(scenario.as_ref(), seed, perturbations)?;
        // Room for the results (drawn values and metrics, a few copies) and the threads'
        // work, asked for first: a failed allocation later would abort the process.
        let per_sample = 8 * (plan.perturbations().len() + 64);
        let results = samples.len().saturating_mul(per_sample).saturating_mul(4);
        headroom(
            "this sweep call",
            results.saturating_add(SWEEP_WORKING_BYTES),
        )?;
        let mut report = |done: usize| -> bool {
            match &progress {
                None => true,
                Some(cb) => Python::attach(|py| match cb.call1(py, (done,)) {
                    Ok(_) => true,
                    Err(e) => {
                        if let Ok(mut slot) = raised.lock() {
                            slot.get_or_insert(e);
                        }
                        false
                    }
                }),
            }
        };
        sweep::run(
            scenario.as_ref(),
            &plan,
            &samples,
            threads,
            &check,
            &mut report,
        )
    })?;
    if let Some(err) = raised.into_inner().ok().flatten() {
        if err.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) {
            table.interrupted = true;
        } else {
            return Err(err);
        }
    }
    let n = table.samples.len();
    let cols = |len: usize| len.checked_div(n).unwrap_or(0);
    let (dc, mc) = (cols(table.drawn.len()), cols(table.metrics.len()));
    let shape_err =
        |e: numpy::ndarray::ShapeError| pyo3::exceptions::PyValueError::new_err(e.to_string());
    let drawn = Array2::from_shape_vec((n, dc), table.drawn).map_err(shape_err)?;
    let metrics = Array2::from_shape_vec((n, mc), table.metrics).map_err(shape_err)?;
    Ok((
        PyArray1::from_vec(py, table.samples),
        drawn.into_pyarray(py),
        metrics.into_pyarray(py),
        table
            .failures
            .into_iter()
            .map(|f| (f.sample, f.controller, f.kind, f.message))
            .collect(),
        table.interrupted,
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sweep_describe, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_run, m)?)?;
    m.add("SWEEP_STUDIES", sweep::study::STUDIES.to_vec())?;
    m.add("MAX_SWEEP_SAMPLES", sweep::MAX_SWEEP_SAMPLES)?;
    Ok(())
}
