//! Running the cascade: a prepared [`Servo`] (validated, realised) and the entry points
//! that run one configuration, or several advanced together in lanes, under the driver.

use nalgebra::DVector;

use super::config::{ratio, IntegralForm, Method, ServoConfig};
use super::drive::{drive, Source, Step, Timeline, Watch};
use super::exact::Exact;
use super::gains::Swings;
use super::metrics::Metrics;
use super::model::{Gains, Plant};
use super::record::{every_times, Record, Recorder, Response};
use super::reference::Reference;
use super::sampled::Sampled;
use super::schedule::GainSchedule;
use super::trapezoidal::Trapezoidal;
use super::value::Value;
use crate::error::{sample_count, Error, Result};
use crate::interrupt::Cancel;

/// A validated, realised servo loop ready to run references.
#[derive(Debug, Clone)]
pub struct Servo {
    config: ServoConfig,
    plant: Plant,
    gains: Gains,
}

impl Servo {
    /// Validate `config` and realise its plant.
    pub fn new(config: &ServoConfig) -> Result<Self> {
        config.validate()?;
        let plant = Plant::new(config.plant.realise()?);
        let gains = Gains {
            kpp: config.position_kp,
            kpi: config.position_ki,
            kp: config.speed_kp,
            ki: config.speed_ki,
            kv: config.velocity_feedforward,
            ka: config.acceleration_feedforward,
        };
        Ok(Servo {
            config: config.without_surface(),
            plant,
            gains,
        })
    }

    /// The configuration (without its surface: runs take the schedule as an argument).
    pub fn config(&self) -> &ServoConfig {
        &self.config
    }

    /// The realised plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The fixed gains (K_P0, K_I0 for the speed PI).
    pub fn gains(&self) -> Gains {
        self.gains
    }

    /// The gains at rest (e = ec = 0, where every run starts): K_P0, K_I0 for the PI;
    /// K_P0 + ΔK_P(0, 0), K_I0 + ΔK_I(0, 0) for the fuzzy PI (the paper's surface is not
    /// zero at the origin: its ΔK_P(0, 0) = 23 × 2.18 = 50 under the raw reading).
    pub fn rest_gains(&self, schedule: &dyn GainSchedule) -> Gains {
        super::gains::rest_gains(self, self.gains, schedule)
    }

    /// The plant's rest state at the reference's first angle and the input holding it.
    pub(crate) fn rest_state(&self, reference: &dyn Reference) -> Result<(DVector<f64>, f64)> {
        let theta0 = self.config.transmission * reference.eval(reference.start())[0];
        self.plant.rest(theta0).ok_or_else(|| {
            Error::invalid(
                "plant",
                "singular",
                "a plant with a rest state at the initial angle",
            )
        })
    }

    /// The speed integrator's initial value holding the rest input `u0` (0 for a plant
    /// with an integrator): u0 itself with the gain inside the integral, u0 / K_I outside.
    pub(crate) fn rest_integral(&self, u0: f64, form: IntegralForm) -> Result<f64> {
        match form {
            _ if u0 == 0.0 => Ok(0.0),
            IntegralForm::GainInside => Ok(u0),
            IntegralForm::GainOutside if self.gains.ki != 0.0 => Ok(u0 / self.gains.ki),
            IntegralForm::GainOutside => Err(Error::invalid(
                "speed_ki",
                0,
                "K_I != 0 for a plant without an integrator (the rest state needs u != 0)",
            )),
        }
    }

    /// The times a run of `reference` records under `record`, checked against the run.
    pub(crate) fn recorded_times(
        &self,
        reference: &dyn Reference,
        record: Record<'_>,
    ) -> Result<Vec<f64>> {
        let c = &self.config;
        covers(c, reference)?;
        let t0 = reference.start();
        let k = match record {
            Record::Times(ts) => {
                check_times(c, t0, ts)?;
                return Ok(ts.to_vec());
            }
            Record::Every(k) => k,
            Record::Config => ((c.record_step_s / c.step_s).round() as usize).max(1),
        };
        let n = ratio(c.duration_s, c.step_s).ok_or_else(|| {
            Error::invalid(
                "step_s",
                c.step_s,
                format!("a step dividing duration_s = {} s", c.duration_s),
            )
        })?;
        every_times(t0, c.step_s, n, k)
    }

    /// Run `reference` (joint units) from its start for the configured duration,
    /// scheduling the fuzzy PI's gains with `schedule` (ignored by the PI).
    pub fn run(
        &self,
        reference: &dyn Reference,
        schedule: &dyn GainSchedule,
        record: Record<'_>,
        cancel: &dyn Cancel,
    ) -> Result<Response> {
        self.check_stability(schedule)?;
        let times = self.recorded_times(reference, record)?;
        let mut out = dispatch::<f64>(&[self], &[reference], schedule, &times, cancel)?;
        Ok(out.remove(0))
    }
}

/// An error unless `reference` covers the run of `c` from its start, and knows its q̈
/// where acceleration feedforward reads it.
pub(crate) fn covers(c: &ServoConfig, reference: &dyn Reference) -> Result<()> {
    let t0 = reference.start();
    let t_end = t0 + c.duration_s;
    let tol = 1e-9 * c.duration_s.max(c.step_s);
    if reference.end() < t_end - tol {
        return Err(Error::invalid(
            "q_ref",
            format!("a reference ending at {} s", reference.end()),
            format!(
                "a reference covering the run [{t0}, {t_end}] s (duration_s = {} s)",
                c.duration_s
            ),
        ));
    }
    // The loop starts at rest at the reference's first value: beyond the bound, every
    // run would "diverge" at its first check (a reference in the wrong units, mostly).
    let q0 = c.transmission * reference.eval(t0)[0];
    if q0.is_nan() || q0.abs() > c.divergence_bound {
        return Err(Error::invalid(
            "q_ref",
            format!("a reference starting at {q0} deg"),
            format!(
                "a start within divergence_bound_deg = {} deg (the loop starts at rest there)",
                c.divergence_bound
            ),
        ));
    }
    if c.acceleration_feedforward != 0.0 && !reference.knows_acceleration() {
        return Err(Error::invalid(
            "acceleration_feedforward",
            c.acceleration_feedforward,
            "0 for a reference interpolated linearly (its q̈ is zero): give the reference's \
             rates (q_dot_ref, and q_ddot_ref) to interpolate it by cubics",
        ));
    }
    Ok(())
}

/// An error unless `ts` are strictly increasing times inside the run of `c` from `t0`.
pub(crate) fn check_times(c: &ServoConfig, t0: f64, ts: &[f64]) -> Result<()> {
    let t_end = t0 + c.duration_s;
    let tol = 1e-9 * c.duration_s.max(c.step_s);
    sample_count("t", ts.len())?;
    for (i, &ti) in ts.iter().enumerate() {
        if !ti.is_finite() || ti < t0 - tol || ti > t_end + tol {
            return Err(Error::invalid(
                format!("t[{i}]"),
                ti,
                format!("a time inside the run [{t0}, {t_end}] s"),
            ));
        }
        if i > 0 && ti <= ts[i - 1] {
            return Err(Error::invalid(
                format!("t[{i}]"),
                ti,
                "strictly increasing times",
            ));
        }
    }
    Ok(())
}

/// `servos` (at most `T::LANES`, of one structure) on `refs` under the driver, recording
/// `times`: one response per servo.
fn simulate_lanes<T: Value, S: Step<T>>(
    mut method: S,
    source: &Source<'_, T>,
    servos: &[&Servo],
    schedule: &dyn GainSchedule,
    times: &[f64],
    cancel: &dyn Cancel,
) -> Result<Vec<Response>> {
    let c = servos[0].config();
    let t0 = source.start();
    let timeline = match c.method {
        Method::Exact => Timeline::onto(t0, c.step_s, times),
        Method::Trapezoidal => Timeline::uniform(t0, c.step_s, times, true),
        Method::Sampled => Timeline::uniform(t0, c.step_s, times, false),
    };
    let mut rec = Recorder::<T>::new(times, timeline.wants.clone(), servos.len());
    let mut swings = Swings::<T>::new(servos, schedule);
    let watch = Watch {
        bound: c.divergence_bound,
        cancel,
    };
    let steps = drive(
        &mut method,
        source,
        &timeline,
        &mut rec,
        &mut swings,
        &watch,
    )?;
    let mut out = rec.finish()?;
    for (l, r) in out.iter_mut().enumerate() {
        r.steps = steps;
        (r.kp_swings, r.kp_first_swing_s) = swings.lane(l);
    }
    Ok(out)
}

/// Build the method of `servos`' structure for plant order N (M = N + 2) and run it.
fn method<T: Value, const N: usize, const M: usize>(
    servos: &[&Servo],
    refs: &[&dyn Reference],
    schedule: &dyn GainSchedule,
    times: &[f64],
    cancel: &dyn Cancel,
) -> Result<Vec<Response>> {
    let c = servos[0].config();
    let rates = c.method != Method::Exact
        || servos
            .iter()
            .any(|s| s.gains().kv != 0.0 || s.gains().ka != 0.0);
    let source = Source::<T>::new(servos, refs, rates);
    match c.method {
        Method::Exact => {
            let m = Exact::<T, M>::new(servos, refs)?;
            simulate_lanes(m, &source, servos, schedule, times, cancel)
        }
        Method::Sampled => {
            let m = Sampled::<T, N>::new(servos, schedule, refs)?;
            simulate_lanes(m, &source, servos, schedule, times, cancel)
        }
        Method::Trapezoidal => {
            let now = source.read(source.start());
            let m = Trapezoidal::<T, M>::new(servos, schedule, refs, &now)?;
            simulate_lanes(m, &source, servos, schedule, times, cancel)
        }
    }
}

/// [`method`] for the plant order of `servos` (1 to 8).
pub(crate) fn dispatch<T: Value>(
    servos: &[&Servo],
    refs: &[&dyn Reference],
    schedule: &dyn GainSchedule,
    times: &[f64],
    cancel: &dyn Cancel,
) -> Result<Vec<Response>> {
    let n = servos[0].plant().order();
    macro_rules! orders {
        ($($k:literal),*) => {
            match n {
                $( $k => method::<T, $k, { $k + 2 }>(servos, refs, schedule, times, cancel), )*
                _ => Err(Error::invalid("plant", format!("order {n}"), "order 1 to 8")),
            }
        };
    }
    orders!(1, 2, 3, 4, 5, 6, 7, 8)
}

/// The configuration a run of `config` on a user's `reference` takes: the reference's
/// span, every step recorded, and for the sampled method a step dividing a uniform
/// grid's, so that no sample is interpolated.
pub fn for_reference(config: &ServoConfig, reference: &super::Sampled) -> ServoConfig {
    let mut c = config.clone();
    let t = reference.times();
    c.duration_s = t[t.len() - 1] - t[0];
    if c.method == Method::Sampled {
        if let Some(dt) = reference.uniform_step() {
            let k = (dt / c.step_s - 1e-9).ceil().max(1.0);
            c.step_s = dt / k;
        }
    }
    c.record_step_s = c.step_s;
    c
}

/// Run `config` on a user's sampled `reference`, recorded at its own times (see
/// [`for_reference`]).
pub fn simulate(
    config: &ServoConfig,
    reference: &super::Sampled,
    cancel: &dyn Cancel,
) -> Result<Response> {
    let c = for_reference(config, reference);
    let servo = Servo::new(&c)?;
    servo.run(
        reference,
        c.surface.schedule()?,
        Record::Times(reference.times()),
        cancel,
    )
}

/// The metrics of [`simulate`] on the same arguments, recorded every
/// `config.record_step_s` only.
pub fn simulate_metrics(
    config: &ServoConfig,
    reference: &super::Sampled,
    cancel: &dyn Cancel,
) -> Result<Metrics> {
    let mut c = config.clone();
    c.duration_s = for_reference(config, reference).duration_s;
    simulate_joint(&c, reference, cancel)
}

/// Every configuration on its row of the (configs × len(t)) arrays `q` (angles), `qd`
/// (rates) and `qdd` (accelerations) on the shared times `t`: each response
/// [`simulate`]'s on that row, bit for bit; rows equal bit for bit share one reference.
/// Spread over `threads` (as [`super::run_many`]); the first failure is returned.
pub fn simulate_rows(
    configs: &[ServoConfig],
    t: &[f64],
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    threads: usize,
    cancel: &dyn Cancel,
) -> Result<Vec<Response>> {
    let (refs, of_row) = super::Sampled::distinct_rows(t, q, qd, qdd, configs.len())?;
    let cfgs: Vec<ServoConfig> = configs
        .iter()
        .zip(&of_row)
        .map(|(c, &k)| for_reference(c, &refs[k]))
        .collect();
    let rows: Vec<&dyn Reference> = of_row.iter().map(|&k| &refs[k] as &dyn Reference).collect();
    super::run_many(&cfgs, &rows, Record::Times(t), threads, cancel)?
        .into_iter()
        .collect()
}

/// Simulate one joint under `config` for `reference` (joint units) and return the
/// metrics, recording every `config.record_step_s` only. The fuzzy PI uses
/// `config.surface`.
pub fn simulate_joint(
    config: &ServoConfig,
    reference: &dyn Reference,
    cancel: &dyn Cancel,
) -> Result<Metrics> {
    simulate_joint_with(config, reference, config.surface.schedule()?, cancel)
}

/// [`simulate_joint`] with an explicit gain schedule (the fuzzy surface).
pub fn simulate_joint_with(
    config: &ServoConfig,
    reference: &dyn Reference,
    schedule: &dyn GainSchedule,
    cancel: &dyn Cancel,
) -> Result<Metrics> {
    let servo = Servo::new(config)?;
    let resp = servo.run(reference, schedule, Record::Config, cancel)?;
    resp.metrics(reference, config.transmission, &config.metrics)
}
