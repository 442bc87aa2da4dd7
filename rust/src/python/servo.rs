//! Bindings of the servo simulation: `_core.Cascade`, `_core.servo_metrics`,
//! `_core.discretise`, `_core.realise`.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::arrays::{matrix, slice1, vector};
use super::errors::{run, to_py, SignalCheck};
use crate::error::Error;
use crate::paper::servo as preset;
use crate::servo::lti::{discretise as lti_discretise, StateSpace, TransferFunction};
use crate::servo::{
    AntiWindup, Controller, Discretisation, EcSource, InputScaling, IntegralForm, LoadStep, Method,
    Metrics, OutputScaling, PlantSpec, Record, Response, Sampled, Saturation, Servo, ServoConfig,
    SurfaceSpec,
};

type Arr1<'py> = Bound<'py, PyArray1<f64>>;
type Arr2<'py> = Bound<'py, PyArray2<f64>>;

fn bad(py: Python<'_>, name: &str, value: impl std::fmt::Display, allowed: &str) -> PyErr {
    to_py(py, Error::invalid(name, value, allowed))
}

fn controller(py: Python<'_>, name: &str) -> PyResult<Controller> {
    match name {
        "pi" => Ok(Controller::Pi),
        "fuzzy-pi" | "fuzzy_pi" | "fuzzy" => Ok(Controller::FuzzyPi),
        _ => Err(bad(
            py,
            "controller",
            format!("{name:?}"),
            "\"pi\" or \"fuzzy-pi\"",
        )),
    }
}

fn choice<T: Copy>(
    py: Python<'_>,
    key: &str,
    v: &Bound<'_, PyAny>,
    table: &[(&str, T)],
) -> PyResult<T> {
    let s: String = v
        .extract()
        .map_err(|_| bad(py, key, "a non-string", "a string"))?;
    table
        .iter()
        .find(|(n, _)| *n == s)
        .map(|(_, t)| *t)
        .ok_or_else(|| {
            let names: Vec<String> = table.iter().map(|(n, _)| format!("{n:?}")).collect();
            bad(
                py,
                key,
                format!("{s:?}"),
                &format!("one of {}", names.join(", ")),
            )
        })
}

fn float(py: Python<'_>, key: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    v.extract::<f64>()
        .map_err(|_| bad(py, key, "a non-number", "a real number"))
}

fn count(py: Python<'_>, key: &str, v: &Bound<'_, PyAny>) -> PyResult<usize> {
    v.extract::<usize>()
        .map_err(|_| bad(py, key, "a non-integer", "a non-negative integer"))
}

fn floats(py: Python<'_>, key: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    v.extract::<Vec<f64>>()
        .map_err(|_| bad(py, key, "a non-sequence", "a sequence of real numbers"))
}

/// The option names `Cascade` accepts (for Python-side docs and error messages).
pub const OPTIONS: &[&str] = &[
    "preset",
    "plant_num",
    "plant_den",
    "plant_a",
    "plant_b",
    "plant_c",
    "position_kp",
    "position_ki",
    "speed_kp",
    "speed_ki",
    "k_e",
    "k_ec",
    "k_up",
    "k_ui",
    "input_scaling",
    "output_scaling",
    "ec",
    "ec_filter",
    "input_range",
    "output_range",
    "surface",
    "integral_form",
    "method",
    "step",
    "position_every",
    "fuzzy_every",
    "discretisation",
    "computation_delay",
    "velocity_feedforward",
    "acceleration_feedforward",
    "saturation",
    "anti_windup",
    "back_calculation_gain",
    "load",
    "load_time",
    "encoder_resolution",
    "angle_noise",
    "speed_noise",
    "seed",
    "transmission",
    "divergence_bound",
    "allow_unstable",
    "duration",
    "record_step",
    "band",
    "lag_max",
    "lag_resolution",
];

/// Build a config from the preset of `controller` and keyword `options`.
pub fn build_config(
    py: Python<'_>,
    controller_name: &str,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<ServoConfig> {
    let ctl = controller(py, controller_name)?;
    let drive = opts_preset(py, options)?.unwrap_or_default();
    let mut c = if drive {
        preset::digital_drive(ctl)
    } else {
        preset::config(ctl)
    };
    let Some(opts) = options else {
        return Ok(c);
    };
    // Method-dependent defaults: choosing the sampled method for the PI takes the fuzzy
    // preset's step and hold unless they are given.
    if let Some(m) = opts.get_item("method")? {
        let m = choice(
            py,
            "method",
            &m,
            &[
                ("exact", Method::Exact),
                ("sampled", Method::Sampled),
                ("trapezoidal", Method::Trapezoidal),
            ],
        )?;
        if m != c.method {
            (c.step_s, c.discretisation) = preset::method_defaults(m);
        }
        c.method = m;
    }
    let (mut num, mut den) = match &c.plant {
        PlantSpec::TransferFunction { num, den } => (num.clone(), den.clone()),
        PlantSpec::StateSpace { .. } => (vec![], vec![]),
    };
    let mut sa: Option<Vec<f64>> = None;
    let mut sb: Option<Vec<f64>> = None;
    let mut sc: Option<Vec<f64>> = None;
    let mut sat_limit: Option<f64> = None;
    let mut aw_name = "none".to_string();
    let mut kb = 1.0;
    let mut load_v: Option<f64> = None;
    let mut load_t = 0.0;
    for (k, v) in opts.iter() {
        let key: String = k.extract()?;
        let f = |name: &str| float(py, name, &v);
        match key.as_str() {
            "method" | "preset" => {}
            "plant_num" => num = floats(py, "plant_num", &v)?,
            "plant_den" => den = floats(py, "plant_den", &v)?,
            "plant_a" => {
                let rows: Vec<Vec<f64>> = v
                    .extract()
                    .map_err(|_| bad(py, "plant_a", "a non-matrix", "an n×n matrix"))?;
                sa = Some(rows.concat());
                let n = rows.len();
                if rows.iter().any(|r| r.len() != n) {
                    return Err(bad(py, "plant_a", "a ragged matrix", "an n×n matrix"));
                }
            }
            "plant_b" => sb = Some(floats(py, "plant_b", &v)?),
            "plant_c" => sc = Some(floats(py, "plant_c", &v)?),
            "position_kp" => c.position_kp = f("position_kp")?,
            "position_ki" => c.position_ki = f("position_ki")?,
            "speed_kp" => c.speed_kp = f("speed_kp")?,
            "speed_ki" => c.speed_ki = f("speed_ki")?,
            "k_e" => c.fuzzy.k_e = f("k_e")?,
            "k_ec" => c.fuzzy.k_ec = f("k_ec")?,
            "k_up" => c.fuzzy.k_up = f("k_up")?,
            "k_ui" => c.fuzzy.k_ui = f("k_ui")?,
            "input_range" => c.fuzzy.input_range = f("input_range")?,
            "ec_filter" => c.fuzzy.ec_filter_s = f("ec_filter")?,
            "output_range" => c.fuzzy.output_range = f("output_range")?,
            "input_scaling" => {
                c.fuzzy.input_scaling = choice(
                    py,
                    "input_scaling",
                    &v,
                    &[
                        ("multiply", InputScaling::Multiply),
                        ("divide", InputScaling::Divide),
                    ],
                )?
            }
            "output_scaling" => {
                c.fuzzy.output_scaling = choice(
                    py,
                    "output_scaling",
                    &v,
                    &[
                        ("raw", OutputScaling::Raw),
                        ("normalised", OutputScaling::Normalised),
                        ("normalized", OutputScaling::Normalised),
                    ],
                )?
            }
            "ec" => {
                c.fuzzy.ec_source = choice(
                    py,
                    "ec",
                    &v,
                    &[
                        ("analytic", EcSource::Analytic),
                        ("difference", EcSource::Difference),
                    ],
                )?
            }
            "surface" => {
                c.surface = choice(
                    py,
                    "surface",
                    &v,
                    &[
                        ("zero", 0u8),
                        ("paper", 1),
                        ("paper-corrected", 2),
                        ("paper-exact", 3),
                        ("paper-corrected-exact", 4),
                    ],
                )
                .and_then(|s| surface(py, s))?
            }
            "integral_form" => {
                c.integral_form = choice(
                    py,
                    "integral_form",
                    &v,
                    &[
                        ("outside", IntegralForm::GainOutside),
                        ("inside", IntegralForm::GainInside),
                    ],
                )?
            }
            "step" => c.step_s = f("step")?,
            "position_every" => c.position_every = count(py, "position_every", &v)?,
            "fuzzy_every" => c.fuzzy_every = count(py, "fuzzy_every", &v)?,
            "discretisation" => {
                let s: String = v
                    .extract()
                    .map_err(|_| bad(py, "discretisation", "a non-string", "a string"))?;
                c.discretisation = Discretisation::from_name(&s).map_err(|e| to_py(py, e))?;
            }
            "computation_delay" => {
                c.computation_delay = v
                    .extract()
                    .map_err(|_| bad(py, "computation_delay", "a non-bool", "True or False"))?
            }
            "allow_unstable" => {
                c.allow_unstable = v
                    .extract()
                    .map_err(|_| bad(py, "allow_unstable", "a non-bool", "True or False"))?
            }
            "velocity_feedforward" => c.velocity_feedforward = f("velocity_feedforward")?,
            "acceleration_feedforward" => {
                c.acceleration_feedforward = f("acceleration_feedforward")?
            }
            "saturation" => {
                sat_limit = if v.is_none() {
                    None
                } else {
                    Some(f("saturation")?)
                }
            }
            "anti_windup" => {
                aw_name = v
                    .extract()
                    .map_err(|_| bad(py, "anti_windup", "a non-string", "a string"))?
            }
            "back_calculation_gain" => kb = f("back_calculation_gain")?,
            "load" => load_v = if v.is_none() { None } else { Some(f("load")?) },
            "load_time" => load_t = f("load_time")?,
            "encoder_resolution" => c.encoder_resolution_deg = f("encoder_resolution")?,
            "angle_noise" => c.angle_noise_deg = f("angle_noise")?,
            "speed_noise" => c.speed_noise_deg_s = f("speed_noise")?,
            "seed" => {
                c.seed = v
                    .extract()
                    .map_err(|_| bad(py, "seed", "a non-integer", "an integer in [0, 2^64)"))?
            }
            "transmission" => c.transmission = f("transmission")?,
            "divergence_bound" => c.divergence_bound = f("divergence_bound")?,
            "duration" => c.duration_s = f("duration")?,
            "record_step" => c.record_step_s = f("record_step")?,
            "band" => c.metrics.band = f("band")?,
            "lag_max" => c.metrics.lag_max_s = f("lag_max")?,
            "lag_resolution" => c.metrics.lag_resolution_s = f("lag_resolution")?,
            other => {
                return Err(bad(
                    py,
                    other,
                    "an unknown option",
                    &format!("one of {}", OPTIONS.join(", ")),
                ))
            }
        }
    }
    c.plant = match (sa, sb, sc) {
        (None, None, None) => PlantSpec::TransferFunction { num, den },
        (Some(a), Some(b), Some(cc)) => PlantSpec::StateSpace { a, b, c: cc },
        _ => {
            return Err(bad(
                py,
                "plant_a",
                "an incomplete state-space plant",
                "plant_a, plant_b and plant_c together",
            ))
        }
    };
    let anti_windup = match aw_name.as_str() {
        "none" => AntiWindup::None,
        "clamping" => AntiWindup::Clamping,
        "back-calculation" => AntiWindup::BackCalculation { gain: kb },
        other => {
            return Err(bad(
                py,
                "anti_windup",
                format!("{other:?}"),
                "\"none\", \"clamping\" or \"back-calculation\"",
            ))
        }
    };
    c.saturation = sat_limit.map(|limit| Saturation { limit, anti_windup });
    c.load = load_v.map(|value| LoadStep {
        time_s: load_t,
        value,
    });
    Ok(c)
}

/// The `preset` option: "paper" (default) or "digital-drive".
fn opts_preset(py: Python<'_>, options: Option<&Bound<'_, PyDict>>) -> PyResult<Option<bool>> {
    let Some(o) = options else { return Ok(None) };
    match o.get_item("preset")? {
        None => Ok(None),
        Some(v) => choice(
            py,
            "preset",
            &v,
            &[("paper", false), ("digital-drive", true)],
        )
        .map(Some),
    }
}

fn surface(py: Python<'_>, which: u8) -> PyResult<SurfaceSpec> {
    // 1 paper, 2 paper-corrected, 3 paper-exact, 4 paper-corrected-exact.
    match which {
        0 => Ok(SurfaceSpec::Zero),
        _ => run(py, move || {
            crate::paper::servo::paper_surface(which == 2 || which == 4, which >= 3)
        }),
    }
}

/// A configured cascade (see `prp3.servo.Cascade`).
#[pyclass(name = "Cascade", module = "prp3._core", frozen)]
#[derive(Clone)]
pub struct PyCascade {
    pub config: ServoConfig,
    pub controller: String,
}

/// A user's reference arrays as slices (each a C-contiguous float64 array).
type ReferenceSlices<'a> = (&'a [f64], &'a [f64], Option<&'a [f64]>, Option<&'a [f64]>);

fn reference_arrays<'a>(
    t: &'a PyReadonlyArray1<'_, f64>,
    q: &'a PyReadonlyArray1<'_, f64>,
    qd: &'a Option<PyReadonlyArray1<'_, f64>>,
    qdd: &'a Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<ReferenceSlices<'a>> {
    Ok((
        slice1(t, "t")?,
        slice1(q, "q_ref")?,
        qd.as_ref().map(|a| slice1(a, "qd_ref")).transpose()?,
        qdd.as_ref().map(|a| slice1(a, "qdd_ref")).transpose()?,
    ))
}

/// The sampled reference of a user's arrays (copied, so the GIL can be released).
fn sampled(
    t: &[f64],
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
) -> crate::Result<Sampled> {
    Sampled::with_rates(
        t.to_vec(),
        q.to_vec(),
        qd.map(<[f64]>::to_vec),
        qdd.map(<[f64]>::to_vec),
    )
}

/// The configuration `Cascade.simulate` runs on a user reference: the reference's span,
/// every step recorded, and for the sampled loop a step aligned with a uniform grid so
/// that no sample is interpolated.
fn simulation_config(mut cfg: ServoConfig, reference: &Sampled) -> ServoConfig {
    let t = reference.times();
    cfg.duration_s = t[t.len() - 1] - t[0];
    if cfg.method == Method::Sampled {
        if let Some(dt) = reference.uniform_step() {
            let k = (dt / cfg.step_s - 1e-9).ceil().max(1.0);
            cfg.step_s = dt / k;
        }
    }
    cfg.record_step_s = cfg.step_s;
    cfg
}

fn response_dict<'py>(py: Python<'py>, r: Response) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", r.steps)?;
    d.set_item("t", vector(py, r.t))?;
    d.set_item("reference", vector(py, r.reference))?;
    d.set_item("output", vector(py, r.output))?;
    d.set_item("error", vector(py, r.error))?;
    d.set_item("speed", vector(py, r.speed))?;
    d.set_item("speed_reference", vector(py, r.speed_reference))?;
    d.set_item("speed_error", vector(py, r.speed_error))?;
    d.set_item("u", vector(py, r.u))?;
    d.set_item("kp", vector(py, r.kp))?;
    d.set_item("ki", vector(py, r.ki))?;
    d.set_item("kp_swings", r.kp_swings)?;
    d.set_item("kp_first_swing_s", r.kp_first_swing_s.unwrap_or(f64::NAN))?;
    Ok(d)
}

fn metrics_dict<'py>(py: Python<'py>, m: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mean_error_deg", m.mean_error_deg)?;
    d.set_item("rms_error_deg", m.rms_error_deg)?;
    d.set_item("max_abs_error_deg", m.max_abs_error_deg)?;
    d.set_item("final_error_deg", m.final_error_deg)?;
    d.set_item("lag_s", m.lag_s)?;
    d.set_item("lag_rms_deg", m.lag_rms_deg)?;
    d.set_item("velocity_peak_delay_s", m.velocity_peak_delay_s)?;
    d.set_item("adjustment_time_s", m.adjustment_time_s)?;
    d.set_item("settling_time_s", m.settling_time_s)?;
    d.set_item("motion_end_s", m.motion_end_s)?;
    d.set_item("onset_delay_s", m.onset_delay_s)?;
    d.set_item("band_deg", m.band_deg)?;
    d.set_item("stroke_deg", m.stroke_deg)?;
    d.set_item("peak_effort", m.peak_effort)?;
    d.set_item("peak_speed_deg_s", m.peak_speed_deg_s)?;
    d.set_item("kp_min", m.kp_min)?;
    d.set_item("kp_max", m.kp_max)?;
    d.set_item("ki_min", m.ki_min)?;
    d.set_item("ki_max", m.ki_max)?;
    d.set_item("kp_swings", m.kp_swings)?;
    d.set_item("kp_first_swing_s", m.kp_first_swing_s)?;
    d.set_item("duration_s", m.duration_s)?;
    Ok(d)
}

#[pymethods]
impl PyCascade {
    #[new]
    #[pyo3(signature = (controller, **options))]
    fn new(
        py: Python<'_>,
        controller: &str,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let config = build_config(py, controller, options)?;
        let cfg = config.clone();
        run(py, move || cfg.validate())?;
        Ok(PyCascade {
            config,
            controller: controller.to_string(),
        })
    }
    #[getter]
    fn controller(&self) -> &str {
        &self.controller
    }
    #[getter]
    fn method(&self) -> &'static str {
        match self.config.method {
            Method::Exact => "exact",
            Method::Sampled => "sampled",
            Method::Trapezoidal => "trapezoidal",
        }
    }
    #[getter]
    fn step(&self) -> f64 {
        self.config.step_s
    }
    #[getter]
    fn duration(&self) -> f64 {
        self.config.duration_s
    }
    /// The realised plant (A, B, C) with its speed row C·A.
    fn plant<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Arr2<'py>, Arr1<'py>, Arr1<'py>, Arr1<'py>)> {
        let cfg = self.config.clone();
        let servo = run(py, move || Servo::new(&cfg))?;
        let p = servo.plant();
        let n = p.order();
        let a: Vec<f64> = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| p.ss.a[(i, j)])
            .collect();
        Ok((
            matrix(py, a, n)?,
            vector(py, p.ss.b.as_slice().to_vec()),
            vector(py, p.ss.c.as_slice().to_vec()),
            vector(py, p.c_w.as_slice().to_vec()),
        ))
    }
    /// (continuous abscissa rad/s, sampled radius or None, stable).
    fn stability(&self, py: Python<'_>) -> PyResult<(f64, Option<f64>, bool)> {
        let cfg = self.config.clone();
        run(py, move || {
            let s = Servo::new(&cfg)?;
            let st = s.stability(cfg.surface.schedule())?;
            Ok((st.continuous_abscissa, st.sampled_radius, st.stable))
        })
    }
    /// The largest stable step of the sampled loop (s), or None.
    fn max_stable_step(&self, py: Python<'_>) -> PyResult<Option<f64>> {
        let mut cfg = self.config.clone();
        cfg.method = Method::Sampled;
        run(py, move || {
            let s = Servo::new(&cfg)?;
            Ok(s.max_stable_step(cfg.surface.schedule()))
        })
    }
    /// Simulate the reference (t, q_ref), with its rates qd_ref and accelerations qdd_ref
    /// when given, and record on the times t.
    #[pyo3(signature = (t, q_ref, qd_ref = None, qdd_ref = None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        q_ref: PyReadonlyArray1<'py, f64>,
        qd_ref: Option<PyReadonlyArray1<'py, f64>>,
        qdd_ref: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (t, q, qd, qdd) = reference_arrays(&t, &q_ref, &qd_ref, &qdd_ref)?;
        let base = self.config.clone();
        let check = SignalCheck::new();
        let resp = run(py, || {
            let reference = sampled(t, q, qd, qdd)?;
            let cfg = simulation_config(base, &reference);
            let servo = Servo::new(&cfg)?;
            servo.run(&reference, cfg.surface.schedule(), Record::Times(t), &check)
        })?;
        response_dict(py, resp)
    }
    /// Simulate the reference and return only the metrics (recording every
    /// `record_step`).
    #[pyo3(signature = (t, q_ref, qd_ref = None, qdd_ref = None))]
    fn simulate_metrics<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        q_ref: PyReadonlyArray1<'py, f64>,
        qd_ref: Option<PyReadonlyArray1<'py, f64>>,
        qdd_ref: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (t, q, qd, qdd) = reference_arrays(&t, &q_ref, &qd_ref, &qdd_ref)?;
        let base = self.config.clone();
        let check = SignalCheck::new();
        let m = run(py, || {
            let reference = sampled(t, q, qd, qdd)?;
            let mut cfg = base;
            cfg.duration_s = t[t.len() - 1] - t[0];
            crate::servo::simulate_joint(&cfg, &reference, &check)
        })?;
        metrics_dict(py, &m)
    }
    /// Simulate leg `leg` (1, 2 or 3) of the paper's robot along the paper's gate path
    /// (the reference in closed form inside Rust), recording every `record_step` s.
    fn simulate_leg<'py>(
        &self,
        py: Python<'py>,
        leg: i64,
        record_step: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let base = self.config.clone();
        let check = SignalCheck::new();
        let resp = run(py, || {
            // Taken as a signed integer so that a negative leg gets the same clear error.
            let leg = usize::try_from(leg).map_err(|_| Error::invalid("leg", leg, "1, 2 or 3"))?;
            let reference = preset::joint_reference(leg)?;
            let mut cfg = base;
            crate::error::positive("record_step", record_step, "s")?;
            let h = cfg.step_s;
            let k = (record_step / h - 1e-9).ceil().max(1.0);
            if cfg.method == Method::Exact {
                cfg.step_s = record_step / k;
            }
            cfg.record_step_s = cfg.step_s;
            let servo = Servo::new(&cfg)?;
            let t0 = crate::servo::Reference::start(&reference);
            let n = (cfg.duration_s / record_step).round() as usize;
            crate::error::sample_count("recording", n + 1)?;
            let times: Vec<f64> = (0..=n)
                .map(|i| (t0 + i as f64 * record_step).min(t0 + cfg.duration_s))
                .collect();
            servo.run(
                &reference,
                cfg.surface.schedule(),
                Record::Times(&times),
                &check,
            )
        })?;
        response_dict(py, resp)
    }
    fn __repr__(&self) -> String {
        format!(
            "Cascade(controller={:?}, method={:?}, step={:e} s)",
            self.controller,
            self.method(),
            self.config.step_s
        )
    }
}

/// Simulate every cascade on its row of `q_ref` (shape (n, N), on the shared times `t`;
/// `qd_ref` and `qdd_ref` the rows' rates and accelerations, when given), each result
/// what `Cascade.simulate(t, q_ref[i], ...)` gives, bit for bit; compatible fuzzy-PI
/// cascades advance together in the servo batch, and the batches and single runs spread
/// over `threads` threads (0: one per core). Raises the first failure, in cascade order.
#[pyfunction]
#[pyo3(signature = (cascades, t, q_ref, threads = 0, qd_ref = None, qdd_ref = None))]
fn simulate_many<'py>(
    py: Python<'py>,
    cascades: Vec<PyRef<'py, PyCascade>>,
    t: PyReadonlyArray1<'py, f64>,
    q_ref: PyReadonlyArray2<'py, f64>,
    threads: usize,
    qd_ref: Option<PyReadonlyArray2<'py, f64>>,
    qdd_ref: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let t = slice1(&t, "t")?;
    let shape = (cascades.len(), t.len());
    let q = rows_of(py, &q_ref, "q_ref", shape)?;
    let qd = qd_ref
        .as_ref()
        .map(|a| rows_of(py, a, "qd_ref", shape))
        .transpose()?;
    let qdd = qdd_ref
        .as_ref()
        .map(|a| rows_of(py, a, "qdd_ref", shape))
        .transpose()?;
    let (rows, cols) = shape;
    let configs: Vec<ServoConfig> = cascades.iter().map(|c| c.config.clone()).collect();
    let check = SignalCheck::new();
    let responses = run(py, || {
        crate::error::sample_count("q_ref", rows.saturating_mul(cols))?;
        // One reference per distinct row: cascades on the same reference then share it,
        // and the batch evaluates it once a step for all its lanes.
        // Rows are matched by their bits (angles, then any rates) through a hash, so many
        // distinct rows cost one pass, not a comparison of every pair.
        fn row(a: &[f64], i: usize, cols: usize) -> &[f64] {
            &a[i * cols..(i + 1) * cols]
        }
        let mut refs: Vec<Sampled> = Vec::new();
        let mut of_row: Vec<usize> = Vec::with_capacity(rows);
        let mut seen: std::collections::HashMap<Vec<u64>, usize> = Default::default();
        for i in 0..rows {
            let bits: Vec<u64> = [Some(q), qd, qdd]
                .into_iter()
                .flatten()
                .flat_map(|a| row(a, i, cols).iter().map(|v| v.to_bits()))
                .collect();
            let k = match seen.get(&bits) {
                Some(&k) => k,
                None => {
                    refs.push(Sampled::with_rates(
                        t.to_vec(),
                        row(q, i, cols).to_vec(),
                        qd.map(|a| row(a, i, cols).to_vec()),
                        qdd.map(|a| row(a, i, cols).to_vec()),
                    )?);
                    seen.insert(bits, refs.len() - 1);
                    refs.len() - 1
                }
            };
            of_row.push(k);
        }
        let cfgs: Vec<ServoConfig> = configs
            .into_iter()
            .zip(&of_row)
            .map(|(c, &k)| simulation_config(c, &refs[k]))
            .collect();
        let dyn_refs: Vec<&dyn crate::servo::Reference> = of_row
            .iter()
            .map(|&k| &refs[k] as &dyn crate::servo::Reference)
            .collect();
        crate::servo::run_many(&cfgs, &dyn_refs, Record::Times(t), threads, &check)?
            .into_iter()
            .collect::<crate::Result<Vec<_>>>()
    })?;
    responses
        .into_iter()
        .map(|r| response_dict(py, r))
        .collect()
}

/// The rows of an (n, N) array of `shape` = (cascades, times), as one C-contiguous slice.
fn rows_of<'a>(
    py: Python<'_>,
    a: &'a PyReadonlyArray2<'_, f64>,
    name: &str,
    shape: (usize, usize),
) -> PyResult<&'a [f64]> {
    let (rows, cols) = (a.shape()[0], a.shape()[1]);
    if (rows, cols) != shape {
        return Err(bad(
            py,
            name,
            format!("shape ({rows}, {cols})"),
            &format!("one row per cascade over t: ({}, {})", shape.0, shape.1),
        ));
    }
    a.as_slice().map_err(|_| {
        bad(
            py,
            name,
            "a non-contiguous array",
            "a C-contiguous float64 array",
        )
    })
}

/// Metrics of recorded arrays (t, reference, output, speed, u, kp, ki) against the
/// reference interpolated linearly between its samples.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (t, reference, output, speed, u, kp, ki, band, lag_max, lag_resolution, kp_swings = 0, kp_first_swing_s = f64::NAN))]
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
    lag_max: f64,
    lag_resolution: f64,
    kp_swings: u64,
    kp_first_swing_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let arrays = [
        ("t", slice1(&t, "t")?),
        ("reference", slice1(&reference, "reference")?),
        ("output", slice1(&output, "output")?),
        ("speed", slice1(&speed, "speed")?),
        ("u", slice1(&u, "u")?),
        ("kp", slice1(&kp, "kp")?),
        ("ki", slice1(&ki, "ki")?),
    ];
    let m = run(py, || {
        let n = arrays[0].1.len();
        for (name, a) in &arrays {
            if a.len() != n {
                return Err(Error::invalid(
                    *name,
                    format!("{} samples", a.len()),
                    format!("{n} samples (as t)"),
                ));
            }
        }
        let refr = Sampled::new(arrays[0].1.to_vec(), arrays[1].1.to_vec())?;
        let o = crate::servo::MetricOptions {
            band: crate::error::positive("band", band, "")?,
            lag_max_s: crate::error::non_negative("lag_max", lag_max, "s")?,
            lag_resolution_s: crate::error::positive("lag_resolution", lag_resolution, "s")?,
        };
        if o.lag_max_s / o.lag_resolution_s > 1e6 {
            return Err(Error::invalid(
                "lag_resolution",
                lag_resolution,
                "at most 10^6 lag candidates",
            ));
        }
        let resp = Response {
            t: arrays[0].1.to_vec(),
            reference: arrays[1].1.to_vec(),
            output: arrays[2].1.to_vec(),
            error: arrays[2]
                .1
                .iter()
                .zip(arrays[1].1)
                .map(|(y, r)| y - r)
                .collect(),
            speed: arrays[3].1.to_vec(),
            speed_reference: vec![],
            speed_error: vec![],
            u: arrays[4].1.to_vec(),
            kp: arrays[5].1.to_vec(),
            ki: arrays[6].1.to_vec(),
            steps: 0,
            kp_swings,
            kp_first_swing_s: (!kp_first_swing_s.is_nan()).then_some(kp_first_swing_s),
        };
        resp.metrics(&refr, 1.0, &o)
    })?;
    metrics_dict(py, &m)
}

/// Discretise (A, B) over dt with "zoh", "foh" or "tustin"; returns (Φ, Γ₀, Γ₁) with
/// x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1}.
#[pyfunction]
fn discretise<'py>(
    py: Python<'py>,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    dt: f64,
    method: &str,
) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr2<'py>)> {
    let d = run(py, || {
        let method = Discretisation::from_name(method)?;
        let n = a.len();
        if n == 0 || n > 64 || a.iter().any(|r| r.len() != n) {
            return Err(Error::invalid(
                "a",
                format!("{n} rows"),
                "an n×n matrix, 1 <= n <= 64",
            ));
        }
        if b.len() != n || b.iter().any(|r| r.len() != b[0].len()) || b[0].is_empty() {
            return Err(Error::invalid(
                "b",
                format!("{} rows", b.len()),
                format!("an n×m matrix with n = {n}, m >= 1"),
            ));
        }
        let m = b[0].len();
        if a.iter().chain(b.iter()).flatten().any(|x| !x.is_finite()) {
            return Err(Error::invalid("a", "non-finite entries", "finite entries"));
        }
        let am = nalgebra::DMatrix::from_row_iterator(n, n, a.iter().flatten().copied());
        let bm = nalgebra::DMatrix::from_row_iterator(n, m, b.iter().flatten().copied());
        let d = lti_discretise(&am, &bm, dt, method)?;
        let rows = |mm: &nalgebra::DMatrix<f64>| -> Vec<f64> {
            (0..mm.nrows())
                .flat_map(|i| (0..mm.ncols()).map(move |j| (i, j)))
                .map(|(i, j)| mm[(i, j)])
                .collect()
        };
        Ok((rows(&d.phi), rows(&d.gamma0), rows(&d.gamma1), n, m))
    })?;
    Ok((
        matrix(py, d.0, d.3)?,
        matrix(py, d.1, d.4)?,
        matrix(py, d.2, d.4)?,
    ))
}

/// The balanced controllable-canonical realisation of num/den: (A, B, C, D).
#[pyfunction]
fn realise<'py>(
    py: Python<'py>,
    num: Vec<f64>,
    den: Vec<f64>,
) -> PyResult<(Arr2<'py>, Arr1<'py>, Arr1<'py>, f64)> {
    let ss = run(py, || {
        StateSpace::from_tf(&TransferFunction::new(num, den)?)
    })?;
    let n = ss.order();
    let a: Vec<f64> = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| ss.a[(i, j)])
        .collect();
    Ok((
        matrix(py, a, n)?,
        vector(py, ss.b.as_slice().to_vec()),
        vector(py, ss.c.as_slice().to_vec()),
        ss.d,
    ))
}

/// The paper's lookup surface as arrays: (E nodes, EC nodes, ΔK_P-raw table, ΔK_I-raw
/// table), tables (len(EC), len(E)) on the output universe [−60, 60] (for peers).
#[pyfunction]
fn paper_surface_table<'py>(
    py: Python<'py>,
    corrected: bool,
) -> PyResult<(Arr1<'py>, Arr1<'py>, Arr2<'py>, Arr2<'py>)> {
    let spec = run(py, move || {
        crate::paper::servo::paper_surface(corrected, false)
    })?;
    let SurfaceSpec::Surface(s) = spec else {
        return Err(bad(
            py,
            "surface",
            "not a lookup surface",
            "a lookup surface",
        ));
    };
    let (nx, ny, n_out) = s.shape();
    let axis = |r: [f64; 2], n: usize| -> Vec<f64> {
        (0..n)
            .map(|i| r[0] + (r[1] - r[0]) * i as f64 / (n - 1) as f64)
            .collect()
    };
    let v = s.values();
    let up: Vec<f64> = (0..nx * ny).map(|i| v[i * n_out]).collect();
    let ui: Vec<f64> = (0..nx * ny)
        .map(|i| v[i * n_out + 1.min(n_out - 1)])
        .collect();
    Ok((
        vector(py, axis(s.x_range(), nx)),
        vector(py, axis(s.y_range(), ny)),
        matrix(py, up, nx)?,
        matrix(py, ui, nx)?,
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(paper_surface_table, m)?)?;
    m.add_class::<PyCascade>()?;
    m.add_function(wrap_pyfunction!(servo_metrics, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_many, m)?)?;
    m.add_function(wrap_pyfunction!(discretise, m)?)?;
    m.add_function(wrap_pyfunction!(realise, m)?)?;
    Ok(())
}
