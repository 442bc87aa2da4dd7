//! The plain-data description of one joint's servo loop: plant, the cascade's gains, the
//! fuzzy PI's factors and readings, time stepping and the options beyond the paper.
//! [`ServoConfig::validate`] checks every field and names the one at fault.
//!
//! Every ambiguous reading of the paper's section 3 is an explicit field here; the paper
//! preset's choices are in `crate::paper::servo` with their reasons.

use crate::error::{Error, Result};

use super::lti::{Discretisation, StateSpace, TransferFunction, MAX_ORDER};

/// The motor, input u (controller output) to angle θ (motor degrees).
#[derive(Debug, Clone, PartialEq)]
pub enum PlantSpec {
    /// N(s)/D(s), coefficients in descending powers of s.
    TransferFunction {
        /// Numerator.
        num: Vec<f64>,
        /// Denominator.
        den: Vec<f64>,
    },
    /// x' = A x + B u, θ = C x (row-major A).
    StateSpace {
        /// n×n, row-major.
        a: Vec<f64>,
        /// n.
        b: Vec<f64>,
        /// n.
        c: Vec<f64>,
    },
}

impl PlantSpec {
    /// The balanced realisation, with the speed output row C·A. The plant must be strictly
    /// proper with relative degree ≥ 2, so that neither θ nor its rate w = θ' has a direct
    /// path from u (otherwise the speed loop would be an algebraic loop).
    pub fn realise(&self) -> Result<StateSpace> {
        self.realise_named().map_err(|e| {
            e.renamed(&[
                ("num", "plant_num"),
                ("den", "plant_den"),
                ("a", "plant_a"),
                ("b", "plant_b"),
                ("c", "plant_c"),
            ])
        })
    }

    fn realise_named(&self) -> Result<StateSpace> {
        let ss = match self {
            PlantSpec::TransferFunction { num, den } => {
                let tf = TransferFunction::new(num.clone(), den.clone())?;
                if tf.relative_degree() < 2 {
                    return Err(Error::invalid(
                        "plant",
                        format!("relative degree {}", tf.relative_degree()),
                        "a transfer function u -> angle of relative degree >= 2 (deg den - deg num)",
                    ));
                }
                StateSpace::from_tf(&tf)?
            }
            PlantSpec::StateSpace { a, b, c } => {
                let mut ss = StateSpace::new(a, b, c, 0.0)?;
                ss.balance();
                let cb = ss.c.dot(&ss.b);
                let scale = ss.c.norm() * ss.b.norm();
                if cb.abs() > 1e-12 * scale {
                    return Err(Error::invalid(
                        "plant",
                        format!("C·B = {cb}"),
                        "C·B = 0 (relative degree >= 2: the speed must not depend on u directly)",
                    ));
                }
                ss
            }
        };
        if ss.order() > MAX_ORDER {
            return Err(Error::invalid(
                "plant",
                format!("order {}", ss.order()),
                format!("order <= {MAX_ORDER}"),
            ));
        }
        Ok(ss)
    }
}

/// The speed controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Controller {
    /// Fixed-gain PI, K_P0 and K_I0.
    Pi,
    /// Fuzzy gain-scheduled PI (paper eq. 7): K_P = K_P0 + ΔK_P, K_I = K_I0 + ΔK_I.
    FuzzyPi,
}

/// How the speed PI's integral term uses a time-varying K_I.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IntegralForm {
    /// u = K_P e + K_I ∫e dt (textbook form; a change of K_I rescales the stored integral).
    GainOutside,
    /// u = K_P e + ∫K_I e dt (the form of Simulink's PID block with external gains; a
    /// change of K_I does not jump u).
    GainInside,
}

/// How the quantisation factors K_e, K_ec map e, ec to the fuzzy universe {−6 … 6}.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum InputScaling {
    /// E = K_e·e, EC = K_ec·ec (the textbook quantisation factor).
    Multiply,
    /// E = e/K_e, EC = ec/K_ec.
    Divide,
}

/// How the proportionality factors K_up, K_ui scale the fuzzy outputs u ∈ [−60, 60].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OutputScaling {
    /// ΔK_P = K_up·u (u on the printed universe [−60, 60]).
    Raw,
    /// ΔK_P = K_up·u/60 (u normalised to [−1, 1]).
    Normalised,
}

/// How ec, the rate of the speed error, is formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EcSource {
    /// de/dt exactly from the model's state and the reference's derivatives (no noise
    /// amplification at tiny steps).
    Analytic,
    /// Backward difference of e over one fuzzy update interval (what a drive computes).
    Difference,
}

/// The fuzzy PI's factors and readings (paper section 3 and Table 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuzzyFactors {
    /// Quantisation factor of e (Table 3: 0.003).
    pub k_e: f64,
    /// Quantisation factor of ec (Table 3: 0.0001).
    pub k_ec: f64,
    /// Proportionality factor of ΔK_P (Table 3: 23).
    pub k_up: f64,
    /// Proportionality factor of ΔK_I (Table 3: 0.8).
    pub k_ui: f64,
    /// Multiply or divide by K_e, K_ec.
    pub input_scaling: InputScaling,
    /// Raw or normalised fuzzy outputs.
    pub output_scaling: OutputScaling,
    /// How ec is formed.
    pub ec_source: EcSource,
    /// Time constant τ (s) of a first-order low-pass on the differenced ec (0: none), as a
    /// drive filters a derivative; only with [`EcSource::Difference`].
    pub ec_filter_s: f64,
    /// Half-width of the input universe (6: E, EC ∈ [−6, 6]); inputs are clamped to it.
    pub input_range: f64,
    /// Half-width of the output universe (60), used by the normalised reading.
    pub output_range: f64,
}

/// The fuzzy PI's gain surface, as data, with its name (`options::SURFACES`).
#[derive(Debug, Clone, PartialEq)]
pub enum SurfaceSpec {
    /// Identically zero: the fuzzy PI equals the PI bit for bit.
    Zero,
    /// The paper's rule tables (table 2 as printed, or `corrected`), on the default
    /// lookup surface or by `exact` inference: built at first use, once per process.
    Paper {
        /// Table 2's typo read as NM.
        corrected: bool,
        /// Exact inference at every update instead of the lookup surface.
        exact: bool,
    },
    /// The fuzzy engine's lookup surface.
    Surface {
        /// Its name ("paper", "paper-corrected", or "custom").
        name: String,
        /// The table.
        table: crate::fuzzy::Surface,
    },
    /// Exact inference of a fuzzy system at every update.
    Exact {
        /// Its name ("paper-exact", "paper-corrected-exact", or "custom").
        name: String,
        /// The system.
        inference: super::schedule::Exact,
    },
}

impl SurfaceSpec {
    /// Whether both describe the same schedule, known cheaply (shared tables); `false`
    /// when unsure (exact inference).
    pub fn same_schedule(&self, other: &SurfaceSpec) -> bool {
        match (self, other) {
            (SurfaceSpec::Zero, SurfaceSpec::Zero) => true,
            (SurfaceSpec::Paper { .. }, SurfaceSpec::Paper { .. }) => self == other,
            (SurfaceSpec::Surface { table: a, .. }, SurfaceSpec::Surface { table: b, .. }) => {
                a.shares_table(b)
            }
            _ => false,
        }
    }

    /// The schedule this describes (the paper's tables are built here at first use).
    pub fn schedule(&self) -> Result<&dyn super::schedule::GainSchedule> {
        Ok(match self {
            SurfaceSpec::Zero => &super::schedule::Zero,
            SurfaceSpec::Paper { corrected, exact } => {
                crate::paper::servo::paper_surface(*corrected, *exact)?.schedule()?
            }
            SurfaceSpec::Surface { table, .. } => table,
            SurfaceSpec::Exact { inference, .. } => inference,
        })
    }
}

/// Which simulation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// Exact discretisation of the *closed* linear loop (fixed-gain PI, no saturation,
    /// quantisation or noise): exact on any grid for a piecewise-linear reference (FOH).
    Exact,
    /// A sampled-data loop: ZOH plant, controllers updated every step (position and fuzzy
    /// loops every `position_every` / `fuzzy_every` steps), forward-Euler integrators.
    Sampled,
    /// The continuous loop by the trapezoidal rule with the gains held over each step
    /// (fuzzy gains every `fuzzy_every` steps): A-stable, no artificial damping of the
    /// lightly damped inner loop; for the gain-scheduled continuous loop. Encoder
    /// quantisation, noise and saturation are held over each step; no delay.
    Trapezoidal,
}

/// Anti-windup of the speed integrator when the actuator saturates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AntiWindup {
    /// Integrate regardless.
    None,
    /// Stop integrating while saturated in the direction of the error (conditional
    /// integration).
    Clamping,
    /// Feed back (u_sat − u)·k_b into the integrator, k_b the configuration's
    /// `back_calculation_gain` (1/s).
    BackCalculation,
}

/// Options of the metrics (see `super::metrics`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricOptions {
    /// Band for the adjustment and settling times, as a fraction of the stroke (0.02).
    pub band: f64,
    /// Largest lag searched, s (0.1).
    pub lag_max_s: f64,
    /// Resolution of the lag, s (1e-5 = 0.01 ms).
    pub lag_resolution_s: f64,
}

impl Default for MetricOptions {
    fn default() -> Self {
        MetricOptions {
            band: 0.02,
            lag_max_s: 0.1,
            lag_resolution_s: 1e-5,
        }
    }
}

/// One joint's servo loop: everything a run needs besides the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct ServoConfig {
    /// The motor, u → θ (paper Table 3).
    pub plant: PlantSpec,
    /// Position PI (28 s + 1.8)/s: proportional gain (1/s · speed per angle).
    pub position_kp: f64,
    /// Position PI integral gain (1.8).
    pub position_ki: f64,
    /// Speed PI K_P0 (40).
    pub speed_kp: f64,
    /// Speed PI K_I0 (3).
    pub speed_ki: f64,
    /// PI or fuzzy PI.
    pub controller: Controller,
    /// Fuzzy factors and readings (used by [`Controller::FuzzyPi`]).
    pub fuzzy: FuzzyFactors,
    /// The fuzzy gain surface used by [`super::simulate_joint`].
    pub surface: SurfaceSpec,
    /// The integral form under time-varying K_I.
    pub integral_form: IntegralForm,
    /// Simulation method.
    pub method: Method,
    /// Step of the plant and speed loop, s.
    pub step_s: f64,
    /// Position loop update every this many steps (sampled method; ≥ 1).
    pub position_every: usize,
    /// Fuzzy update every this many steps (sampled method; ≥ 1).
    pub fuzzy_every: usize,
    /// Discretisation of the exact closed loop's reference input (FOH is exact for a
    /// linearly interpolated reference) or of the sampled plant (ZOH is exact for the
    /// held controller output; FOH with a held input equals ZOH).
    pub discretisation: Discretisation,
    /// Apply each controller output one step late (sampled method): a drive's
    /// computation delay.
    pub computation_delay: bool,
    /// Velocity feedforward gain (0 off, 1 full): w_r += k·q̇_ref.
    pub velocity_feedforward: f64,
    /// Acceleration feedforward gain: u += k·q̈_ref (controller output units per deg/s²).
    pub acceleration_feedforward: f64,
    /// Actuator limit |u| ≤ this (controller output units; sampled and trapezoidal
    /// methods); `None` for none.
    pub saturation: Option<f64>,
    /// Anti-windup scheme of the speed integrator at the limit.
    pub anti_windup: AntiWindup,
    /// Back-calculation gain k_b, 1/s (with [`AntiWindup::BackCalculation`]).
    pub back_calculation_gain: f64,
    /// A load step at the plant input (controller output units); `None` for none.
    pub load: Option<f64>,
    /// When the load step starts, s.
    pub load_time_s: f64,
    /// Encoder resolution, degrees per count (0: off). The measured angle is quantised.
    pub encoder_resolution_deg: f64,
    /// Standard deviation of white measurement noise on the angle, degrees (0: off).
    pub angle_noise_deg: f64,
    /// Standard deviation of white measurement noise on the speed, deg/s (0: off).
    pub speed_noise_deg_s: f64,
    /// Seed of the noise (xoshiro256++ seeded by SplitMix64).
    pub seed: u64,
    /// Motor degrees per joint unit (the paper: 1, i.e. 1 mm ↔ 1°).
    pub transmission: f64,
    /// A run stops with a divergence error when |θ| exceeds this, degrees.
    pub divergence_bound: f64,
    /// Run even when the stability check fails.
    pub allow_unstable: bool,
    /// Simulated time, s (the paper: 0.3).
    pub duration_s: f64,
    /// Recording step for [`super::simulate_joint`]'s metrics, s (rounded to a whole
    /// number of steps, at least one).
    pub record_step_s: f64,
    /// Metrics options.
    pub metrics: MetricOptions,
}

/// Largest number of steps one run may take (3·10⁸: 6 s at 2·10⁻⁸ s).
pub const MAX_STEPS: u64 = 300_000_000;

/// Whether `a` is an integer multiple of `b` (to 1e-9 relative).
pub fn ratio(a: f64, b: f64) -> Option<usize> {
    let r = a / b;
    let k = r.round();
    if k >= 1.0 && (r - k).abs() <= 1e-9 * k && k < 1e15 {
        Some(k as usize)
    } else {
        None
    }
}

impl ServoConfig {
    /// A copy without the fuzzy surface (which can be megabytes): what a prepared
    /// [`super::Servo`] keeps, since its runs take the schedule as an argument.
    pub fn without_surface(&self) -> ServoConfig {
        ServoConfig {
            plant: self.plant.clone(),
            position_kp: self.position_kp,
            position_ki: self.position_ki,
            speed_kp: self.speed_kp,
            speed_ki: self.speed_ki,
            controller: self.controller,
            fuzzy: self.fuzzy,
            surface: SurfaceSpec::Zero,
            integral_form: self.integral_form,
            method: self.method,
            step_s: self.step_s,
            position_every: self.position_every,
            fuzzy_every: self.fuzzy_every,
            discretisation: self.discretisation,
            computation_delay: self.computation_delay,
            velocity_feedforward: self.velocity_feedforward,
            acceleration_feedforward: self.acceleration_feedforward,
            saturation: self.saturation,
            anti_windup: self.anti_windup,
            back_calculation_gain: self.back_calculation_gain,
            load: self.load,
            load_time_s: self.load_time_s,
            encoder_resolution_deg: self.encoder_resolution_deg,
            angle_noise_deg: self.angle_noise_deg,
            speed_noise_deg_s: self.speed_noise_deg_s,
            seed: self.seed,
            transmission: self.transmission,
            divergence_bound: self.divergence_bound,
            allow_unstable: self.allow_unstable,
            duration_s: self.duration_s,
            record_step_s: self.record_step_s,
            metrics: self.metrics,
        }
    }
    /// Check every field; the error names the first one out of range, as the options
    /// table spells it.
    pub fn validate(&self) -> Result<()> {
        super::options::check_ranges(self)?;
        self.plant.realise()?;
        if self.fuzzy.ec_filter_s > 0.0 && self.fuzzy.ec_source != EcSource::Difference {
            return Err(Error::invalid(
                "ec_filter_s",
                self.fuzzy.ec_filter_s,
                "0 unless ec = \"difference\" (the model's exact rate has no noise to filter)",
            ));
        }
        let steps = self.duration_s / self.step_s;
        if steps > MAX_STEPS as f64 {
            return Err(Error::invalid(
                "step_s",
                self.step_s,
                format!(
                    "a step giving at most {MAX_STEPS} steps over duration_s = {} s",
                    self.duration_s
                ),
            ));
        }
        self.validate_metrics()?;
        self.check_method()
    }

    /// An error when the metrics' lag search would try more than 10⁶ candidates.
    pub(crate) fn validate_metrics(&self) -> Result<()> {
        let m = &self.metrics;
        if m.lag_max_s / m.lag_resolution_s > 1e6 {
            return Err(Error::invalid(
                "lag_resolution_s",
                m.lag_resolution_s,
                "at most 10^6 lag candidates (lag_max_s / lag_resolution_s)",
            ));
        }
        Ok(())
    }

    /// An error when the method cannot simulate what the configuration asks for.
    fn check_method(&self) -> Result<()> {
        let exact = self.method == Method::Exact;
        let nonlinear = if self.method == Method::Sampled {
            None
        } else if exact && self.controller == Controller::FuzzyPi {
            Some("controller = fuzzy-pi")
        } else if exact && self.saturation.is_some() {
            Some("saturation")
        } else if exact && self.encoder_resolution_deg > 0.0 {
            Some("encoder quantisation")
        } else if exact && (self.angle_noise_deg > 0.0 || self.speed_noise_deg_s > 0.0) {
            Some("measurement noise")
        } else if self.computation_delay {
            Some("computation_delay")
        } else {
            None
        };
        let Some(what) = nonlinear else {
            return Ok(());
        };
        let (name, alt) = if exact {
            ("\"exact\"", "\"trapezoidal\" or \"sampled\"")
        } else {
            ("\"trapezoidal\"", "\"sampled\"")
        };
        Err(Error::invalid(
            "method",
            name,
            format!("{alt} with {what} (this method simulates the continuous loop)"),
        ))
    }
}
