//! Bindings of the servo simulation: `_core.Cascade`, `_core.simulate_many`,
//! `_core.servo_metrics`, `_core.cascade_options`, `_core.discretise`, `_core.realise`.
//! Each converts its arguments, calls the core and converts the result.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList};

use super::arrays::{dmatrix, dvector, matrix, rows, slice1, slice2, vector};
use super::errors::{run, to_py, type_name, SignalCheck};
use super::fuzzy::PySurface;
use crate::error::Error;
use crate::paper::servo as preset;
use crate::servo::lti::{discretise_rows as lti_discretise_rows, StateSpace, TransferFunction};
use crate::servo::metrics::of_recording;
use crate::servo::options::{self, Kind, Value, OPTIONS};
use crate::servo::run::{simulate, simulate_metrics, simulate_rows};
use crate::servo::{Metrics, Response, Sampled, Servo, ServoConfig, SIGNALS};

type Arr1<'py> = Bound<'py, PyArray1<f64>>;
type Arr2<'py> = Bound<'py, PyArray2<f64>>;

/// `v` as the value of option `o`, by its kind.
fn value(py: Python<'_>, o: &options::CascadeOption, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    let wrong = || to_py(py, Error::invalid(o.name, type_name(v), o.allowed()));
    let is_bool = v.is_instance_of::<PyBool>();
    Ok(match o.kind {
        Kind::OptionalReal(_) if v.is_none() => Value::Off,
        Kind::Real(_) | Kind::OptionalReal(_) if !is_bool => {
            Value::Real(v.extract().map_err(|_| wrong())?)
        }
        Kind::Count { .. } | Kind::Seed if !is_bool && v.extract::<f64>().is_ok() => {
            Value::Count(v.extract().map_err(|_| wrong())?)
        }
        Kind::Flag if is_bool => Value::Flag(v.extract()?),
        Kind::Choice(_) => Value::Name(v.extract().map_err(|_| wrong())?),
        Kind::Surface(_) => match v.extract::<PyRef<'_, PySurface>>() {
            Ok(s) => Value::Table(s.inner.clone()),
            Err(_) => Value::Name(v.extract().map_err(|_| wrong())?),
        },
        Kind::Reals if v.extract::<String>().is_err() => {
            Value::Reals(v.extract().map_err(|_| wrong())?)
        }
        Kind::Matrix => Value::Matrix(v.extract().map_err(|_| wrong())?),
        _ => return Err(wrong()),
    })
}

/// A configured cascade (see `prp3.servo.Cascade`).
#[pyclass(name = "Cascade", module = "prp3._core", frozen)]
#[derive(Clone)]
pub struct PyCascade {
    pub config: ServoConfig,
}

/// A user's reference arrays as a sampled reference (copied, so the GIL can be released).
fn reference(
    t: &PyReadonlyArray1<'_, f64>,
    q: &PyReadonlyArray1<'_, f64>,
    qd: &Option<PyReadonlyArray1<'_, f64>>,
    qdd: &Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<impl FnOnce() -> crate::Result<Sampled> + Send> {
    let copy = |a: &PyReadonlyArray1<'_, f64>, name| slice1(a, name).map(<[f64]>::to_vec);
    let (t, q) = (copy(t, "t")?, copy(q, "q_ref")?);
    let qd = qd.as_ref().map(|a| copy(a, "q_dot_ref")).transpose()?;
    let qdd = qdd.as_ref().map(|a| copy(a, "q_ddot_ref")).transpose()?;
    Ok(move || Sampled::with_rates(t, q, qd, qdd))
}

fn response_dict<'py>(py: Python<'py>, r: Response) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, s) in SIGNALS.iter().zip(r.signals()) {
        d.set_item(*name, vector(py, s.to_vec()))?;
    }
    d.set_item("error", vector(py, r.error))?;
    d.set_item("steps", r.steps)?;
    d.set_item("kp_swings", r.kp_swings)?;
    d.set_item("kp_first_swing_s", r.kp_first_swing_s.unwrap_or(f64::NAN))?;
    Ok(d)
}

fn metrics_dict<'py>(py: Python<'py>, m: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, v) in m.named() {
        d.set_item(name, v)?;
    }
    Ok(d)
}

fn py_value<'py>(py: Python<'py>, v: Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Real(x) => x.into_pyobject(py)?.into_any(),
        Value::Off => py.None().into_bound(py),
        Value::Count(n) => n.into_pyobject(py)?.into_any(),
        Value::Flag(b) => PyBool::new(py, b).to_owned().into_any(),
        Value::Name(s) => s.into_pyobject(py)?.into_any(),
        Value::Reals(x) => x.into_pyobject(py)?.into_any(),
        Value::Matrix(x) => x.into_pyobject(py)?.into_any(),
        Value::Table(inner) => Bound::new(py, PySurface { inner })?.into_any(),
    })
}

#[pymethods]
impl PyCascade {
    /// The cascade of `controller` from `preset` with `options` (a dict) set.
    #[new]
    #[pyo3(signature = (controller, preset = "paper", options = None))]
    fn new(
        py: Python<'_>,
        controller: &str,
        preset: &str,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let ctl = options::controller(controller).map_err(|e| to_py(py, e))?;
        let mut given = Vec::new();
        for (k, v) in options.into_iter().flat_map(|o| o.iter()) {
            let key: String = k.extract()?;
            // Deprecated names are warned of in Python, at the user's line.
            let (o, _) = options::find(&key).map_err(|e| to_py(py, e))?;
            given.push((key, value(py, o, &v)?));
        }
        let preset = preset.to_string();
        let config = run(py, move || options::build(ctl, &preset, &given))?;
        Ok(PyCascade { config })
    }
    #[getter]
    fn controller(&self) -> &'static str {
        options::controller_name(self.config.controller)
    }
    /// Every option's value, by name.
    fn options<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for o in OPTIONS {
            d.set_item(o.name, py_value(py, (o.get)(&self.config))?)?;
        }
        Ok(d)
    }
    /// The realised plant (A, B, C) with its speed row C·A.
    fn plant<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Arr2<'py>, Arr1<'py>, Arr1<'py>, Arr1<'py>)> {
        let cfg = self.config.clone();
        let servo = run(py, move || Servo::new(&cfg))?;
        let p = servo.plant();
        let (b, c, c_w) = (
            dvector(py, &p.ss.b),
            dvector(py, &p.ss.c),
            dvector(py, &p.c_w),
        );
        Ok((dmatrix(py, &p.ss.a)?, b, c, c_w))
    }
    /// (continuous abscissa rad/s, sampled radius or None, stable), at the gains at rest
    /// or over the fuzzy gains' range.
    #[pyo3(signature = (over_range = false))]
    fn stability(&self, py: Python<'_>, over_range: bool) -> PyResult<(f64, Option<f64>, bool)> {
        let cfg = self.config.clone();
        run(py, move || {
            let s = Servo::new(&cfg)?;
            let sch = cfg.surface.schedule()?;
            let st = s.stability_of(sch, over_range)?;
            Ok((st.continuous_abscissa, st.sampled_radius, st.stable))
        })
    }
    /// The largest stable step of the sampled loop (s), or None.
    fn max_stable_step(&self, py: Python<'_>) -> PyResult<Option<f64>> {
        let mut cfg = self.config.clone();
        cfg.method = crate::servo::Method::Sampled;
        run(py, move || {
            Ok(Servo::new(&cfg)?.max_stable_step(cfg.surface.schedule()?))
        })
    }
    /// Simulate the reference (t, q_ref), with its rates and accelerations when given,
    /// recorded on the times t.
    #[pyo3(signature = (t, q_ref, q_dot_ref = None, q_ddot_ref = None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        q_ref: PyReadonlyArray1<'py, f64>,
        q_dot_ref: Option<PyReadonlyArray1<'py, f64>>,
        q_ddot_ref: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let build = reference(&t, &q_ref, &q_dot_ref, &q_ddot_ref)?;
        let (cfg, check) = (&self.config, SignalCheck::new());
        let resp = run(py, || simulate(cfg, &build()?, &check))?;
        response_dict(py, resp)
    }
    /// The metrics of `simulate` on the same arguments, recorded every `record_step_s`.
    #[pyo3(signature = (t, q_ref, q_dot_ref = None, q_ddot_ref = None))]
    fn simulate_metrics<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        q_ref: PyReadonlyArray1<'py, f64>,
        q_dot_ref: Option<PyReadonlyArray1<'py, f64>>,
        q_ddot_ref: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let build = reference(&t, &q_ref, &q_dot_ref, &q_ddot_ref)?;
        let (cfg, check) = (&self.config, SignalCheck::new());
        let m = run(py, || simulate_metrics(cfg, &build()?, &check))?;
        metrics_dict(py, &m)
    }
    /// Leg `leg` of the paper's robot along the paper's gate path, recorded every
    /// `record_step_s` s.
    fn simulate_leg<'py>(
        &self,
        py: Python<'py>,
        leg: i64,
        record_step_s: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (cfg, check) = (&self.config, SignalCheck::new());
        let resp = run(py, || {
            let leg = usize::try_from(leg).map_err(|_| Error::invalid("leg", leg, "1, 2 or 3"))?;
            preset::simulate_leg(cfg, leg, record_step_s, &check)
        })?;
        response_dict(py, resp)
    }
}

/// Simulate every cascade on its row of `q_ref` (shape (n, N), on the shared times `t`;
/// `q_dot_ref`, `q_ddot_ref` the rows' rates and accelerations, when given): each result
/// `Cascade.simulate`'s on that row, bit for bit. Raises the first failure.
#[pyfunction]
#[pyo3(signature = (cascades, t, q_ref, threads = 0, q_dot_ref = None, q_ddot_ref = None))]
fn simulate_many<'py>(
    py: Python<'py>,
    cascades: Vec<PyRef<'py, PyCascade>>,
    t: PyReadonlyArray1<'py, f64>,
    q_ref: PyReadonlyArray2<'py, f64>,
    threads: usize,
    q_dot_ref: Option<PyReadonlyArray2<'py, f64>>,
    q_ddot_ref: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let t = slice1(&t, "t")?;
    let shape = [cascades.len(), t.len()];
    let q = rows(py, &q_ref, "q_ref", shape)?;
    let qd = q_dot_ref
        .as_ref()
        .map(|a| rows(py, a, "q_dot_ref", shape))
        .transpose()?;
    let qdd = q_ddot_ref
        .as_ref()
        .map(|a| rows(py, a, "q_ddot_ref", shape))
        .transpose()?;
    let configs: Vec<ServoConfig> = cascades.iter().map(|c| c.config.clone()).collect();
    let check = SignalCheck::new();
    let responses = run(py, || {
        simulate_rows(&configs, t, q, qd, qdd, threads, &check)
    })?;
    responses
        .into_iter()
        .map(|r| response_dict(py, r))
        .collect()
}

/// Metrics of recorded arrays (t, reference, output, speed, u, kp, ki) against the
/// reference interpolated linearly between its samples.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (t, reference, output, speed, u, kp, ki, band, lag_max_s, lag_resolution_s, kp_swings = 0, kp_first_swing_s = f64::NAN))]
fn servo_metrics<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'py, f64>,
    reference: PyReadonlyArray1<'py, f64>,
    output: PyReadonlyArray1<'py, f64>,
    speed: PyReadonlyArray1<'py, f64>,
    u: PyReadonlyArray1<'py, f64>,
    kp: PyReadonlyArray1<'py, f64>,
    ki: PyReadonlyArray1<'py, f64>,
    band: f64,
    lag_max_s: f64,
    lag_resolution_s: f64,
    kp_swings: u64,
    kp_first_swing_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let signals = [
        slice1(&t, "t")?,
        slice1(&reference, "reference")?,
        slice1(&output, "output")?,
        slice1(&speed, "speed")?,
        slice1(&u, "u")?,
        slice1(&kp, "kp")?,
        slice1(&ki, "ki")?,
    ];
    let o = crate::servo::MetricOptions {
        band,
        lag_max_s,
        lag_resolution_s,
    };
    let first = (!kp_first_swing_s.is_nan()).then_some(kp_first_swing_s);
    let m = run(py, || of_recording(signals, &o, kp_swings, first))?;
    metrics_dict(py, &m)
}

/// The options table: per option its name, aliases, kind, choices or range, unit, group,
/// doc and its default under each preset and controller.
#[pyfunction]
fn cascade_options(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let presets = run(py, options::defaults)?;
    let out = PyList::empty(py);
    for o in OPTIONS {
        let d = PyDict::new(py);
        let (kind, choices, range) = o.kind.describe();
        let range = range.map(|r| (r.lo, r.hi, r.lo_closed, r.hi_closed));
        d.set_item("name", o.name)?;
        d.set_item("aliases", o.aliases.to_vec())?;
        d.set_item("kind", kind)?;
        d.set_item("choices", choices.to_vec())?;
        d.set_item("range", range)?;
        d.set_item("allowed", o.allowed())?;
        d.set_item("unit", o.unit)?;
        d.set_item("group", o.group)?;
        d.set_item("doc", o.doc)?;
        let defaults = PyDict::new(py);
        for (name, cfg) in &presets {
            defaults.set_item(name, py_value(py, (o.get)(cfg))?)?;
        }
        d.set_item("defaults", defaults)?;
        out.append(d)?;
    }
    Ok(out)
}

/// The metric keys, in order, and the recorded signals' names.
#[pyfunction]
fn servo_names() -> (Vec<&'static str>, Vec<&'static str>) {
    let keys = Metrics::default().named().map(|(k, _)| k).to_vec();
    (keys, SIGNALS.to_vec())
}

/// Discretise (A, B) over dt with "zoh", "foh" or "tustin"; returns (Φ, Γ₀, Γ₁) with
/// x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1}.
#[pyfunction]
fn discretise<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    dt: f64,
    method: &str,
) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr2<'py>)> {
    let (n, m) = (a.shape()[0], b.shape()[1]);
    let (a, b) = (slice2(&a, "a")?, slice2(&b, "b")?);
    let d = run(py, || lti_discretise_rows(a, b, (n, m), dt, method))?;
    Ok((
        dmatrix(py, &d.phi)?,
        dmatrix(py, &d.gamma0)?,
        dmatrix(py, &d.gamma1)?,
    ))
}

/// The balanced controllable-canonical realisation of num/den: (A, B, C, D).
#[pyfunction]
fn realise(
    py: Python<'_>,
    num: Vec<f64>,
    den: Vec<f64>,
) -> PyResult<(Arr2<'_>, Arr1<'_>, Arr1<'_>, f64)> {
    let ss = run(py, || {
        StateSpace::from_tf(&TransferFunction::new(num, den)?)
    })?;
    let (b, c) = (dvector(py, &ss.b), dvector(py, &ss.c));
    Ok((dmatrix(py, &ss.a)?, b, c, ss.d))
}

/// The paper's lookup surface as arrays: (E nodes, EC nodes, ΔK_P-raw table, ΔK_I-raw
/// table), tables (len(EC), len(E)) on the output universe [−60, 60] (for peers).
#[pyfunction]
fn paper_surface_table(
    py: Python<'_>,
    corrected: bool,
) -> PyResult<(Arr1<'_>, Arr1<'_>, Arr2<'_>, Arr2<'_>)> {
    let t = run(py, move || preset::surface_table(corrected))?;
    let nx = t.e.len();
    Ok((
        vector(py, t.e),
        vector(py, t.ec),
        matrix(py, t.up, nx)?,
        matrix(py, t.ui, nx)?,
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCascade>()?;
    m.add("MAX_OPTION_ENTRIES", options::MAX_ENTRIES)?;
    m.add_function(wrap_pyfunction!(simulate_many, m)?)?;
    m.add_function(wrap_pyfunction!(servo_metrics, m)?)?;
    m.add_function(wrap_pyfunction!(cascade_options, m)?)?;
    m.add_function(wrap_pyfunction!(servo_names, m)?)?;
    m.add_function(wrap_pyfunction!(discretise, m)?)?;
    m.add_function(wrap_pyfunction!(realise, m)?)?;
    m.add_function(wrap_pyfunction!(paper_surface_table, m)?)?;
    Ok(())
}
