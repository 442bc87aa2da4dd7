//! The servo study: the paper's robot following the paper's gate path, each joint under
//! the paper's cascade, with every parameter of plant, controller, robot, path and
//! disturbances open to perturbation by name. Every controller of a sample sees the same
//! perturbed robot, plant, path, load and noise realisation (a paired comparison).
//!
//! Per sample and controller:
//! 1. the commanded path is the (perturbed) gate path; the joint references (q, q̇, q̈)
//!    come from the *nominal* robot's kinematics (the controller plans with the nominal
//!    geometry), tabulated as `Cascade.simulate_leg` tabulates them ([`LegPath`]: cubic
//!    segments carrying the rates, 10⁻⁵ s apart), so the nominal sample is that run and
//!    velocity and acceleration feedforward read the planner's rates;
//! 2. joints 3 and 1 (leg 2 ≡ leg 1 on the paper's y = 0 path, so leg 2 is simulated
//!    only when measurement noise gives it its own realisation) are simulated with the
//!    perturbed plant, gains, fuzzy factors, load and noise (`paper::servo::config`
//!    otherwise: the exact closed-loop method for the PI and the trapezoidal continuous
//!    loop for the fuzzy PI with the paper's rule base on its lookup surface; measurement
//!    noise, encoder quantisation or an actuator limit take the PI to the trapezoidal
//!    loop too, as the exact method cannot model them);
//! 3. the platform error: the *perturbed* robot's forward kinematics of the joints'
//!    actual positions against the commanded path.

use std::sync::{Arc, OnceLock};

use super::gate::{path_from, path_parameters};
use super::{override_nominal, Parameter, Scenario};
use crate::error::{Error, Result};
use crate::interrupt::Cancel;
use crate::kinematics::{Kinematics, LegReference, SpatialParams, SpatialPrp3};
use crate::paper;
use crate::planner::{GatePath, Profile};
use crate::servo::{
    AntiWindup, Controller, GainSchedule, InputScaling, LegPath, Method, OutputScaling, PlantSpec,
    Record, Servo, ServoConfig,
};

/// Index of the first parameter of each group in the registry.
const PATH: usize = 0;
const GEOMETRY: usize = 10;
const PLANT: usize = 16;
const GAIN: usize = 23;
const FUZZY: usize = 27;
const LOAD: usize = 31;
const NOISE: usize = 33;
const ACTUATOR: usize = 36;
const FEEDFORWARD: usize = 37;

/// The servo study's parameter registry, nominal values from the paper presets.
pub fn servo_parameters() -> Vec<Parameter> {
    let mut p = path_parameters();
    p.extend(geometry_parameters());
    p.extend(plant_parameters());
    p.extend(gain_parameters());
    p.extend(disturbance_parameters());
    p
}

/// The robot's geometry, at the paper's values.
fn geometry_parameters() -> [Parameter; 6] {
    let r = paper::kinematics::robot_params();
    [
        Parameter::new(
            "geometry.link_length",
            "mm",
            r.link_length,
            "link length L of the robot (all legs)",
        ),
        Parameter::new(
            "geometry.rail_radius",
            "mm",
            r.rail_radius,
            "circumradius R of the rails",
        ),
        Parameter::new(
            "geometry.platform_radius",
            "mm",
            r.platform_radius,
            "platform circumradius r",
        ),
        Parameter::new(
            "geometry.leg1_angle_deg",
            "deg",
            r.leg_angles_deg[0],
            "rail angle of leg 1",
        ),
        Parameter::new(
            "geometry.leg2_angle_deg",
            "deg",
            r.leg_angles_deg[1],
            "rail angle of leg 2",
        ),
        Parameter::new(
            "geometry.leg3_angle_deg",
            "deg",
            r.leg_angles_deg[2],
            "rail angle of leg 3",
        ),
    ]
}

/// The motor's transfer function, at the paper's values.
fn plant_parameters() -> [Parameter; 7] {
    let (b, a) = (paper::servo::PLANT_NUM, paper::servo::PLANT_DEN);
    [
        Parameter::new("plant.gain", "1", 1.0, "factor on the motor's numerator"),
        Parameter::new("plant.b1", "1", b[0], "numerator coefficient of s"),
        Parameter::new("plant.b0", "1", b[1], "numerator constant"),
        Parameter::new("plant.a4", "1", a[0], "denominator coefficient of s^4"),
        Parameter::new("plant.a3", "1", a[1], "denominator coefficient of s^3"),
        Parameter::new("plant.a2", "1", a[2], "denominator coefficient of s^2"),
        Parameter::new("plant.a1", "1", a[3], "denominator coefficient of s"),
    ]
}

/// The controllers' gains and the fuzzy PI's factors, at the paper's values.
fn gain_parameters() -> [Parameter; 8] {
    let sv = paper::servo::config(Controller::Pi);
    [
        Parameter::new(
            "gain.position_kp",
            "1/s",
            sv.position_kp,
            "position PI proportional gain",
        ),
        Parameter::new(
            "gain.position_ki",
            "1/s^2",
            sv.position_ki,
            "position PI integral gain",
        ),
        Parameter::new("gain.speed_kp", "1", sv.speed_kp, "speed PI K_P0"),
        Parameter::new("gain.speed_ki", "1/s", sv.speed_ki, "speed PI K_I0"),
        Parameter::new("fuzzy.k_e", "1", sv.fuzzy.k_e, "quantisation factor of e"),
        Parameter::new(
            "fuzzy.k_ec",
            "1",
            sv.fuzzy.k_ec,
            "quantisation factor of ec",
        ),
        Parameter::new(
            "fuzzy.k_up",
            "1",
            sv.fuzzy.k_up,
            "proportionality factor of dK_P",
        ),
        Parameter::new(
            "fuzzy.k_ui",
            "1",
            sv.fuzzy.k_ui,
            "proportionality factor of dK_I",
        ),
    ]
}

/// Loads, noise, encoder, actuator and feedforward: off at the paper's values.
fn disturbance_parameters() -> [Parameter; 8] {
    [
        Parameter::new(
            "load.value",
            "u",
            0.0,
            "load step at the plant input (controller output units)",
        ),
        Parameter::new("load.time_s", "s", 0.15, "time of the load step"),
        Parameter::new(
            "noise.angle_deg",
            "deg",
            0.0,
            "sd of white noise on the measured angle, drawn each 2e-7 s step",
        ),
        Parameter::new(
            "noise.speed_deg_s",
            "deg/s",
            0.0,
            "sd of white noise on the measured speed, drawn each 2e-7 s step",
        ),
        Parameter::new(
            "encoder.resolution_deg",
            "deg",
            0.0,
            "encoder resolution (0: ideal)",
        ),
        Parameter::new(
            "actuator.limit",
            "u",
            0.0,
            "actuator limit |u| <= value, clamping anti-windup (0: none)",
        ),
        Parameter::new(
            "feedforward.velocity",
            "1",
            0.0,
            "velocity feedforward: the planner's rate added to the speed reference (0: none, 1: full)",
        ),
        Parameter::new(
            "feedforward.acceleration",
            "u s^2/deg",
            0.0,
            "acceleration feedforward: the planner's acceleration times this at the plant input",
        ),
    ]
}

/// Legs 1 and 3's reference tables (mm), shared between samples.
type LegTables = Arc<[LegPath; 2]>;

/// The study (controllers `"pi"`, `"fuzzy-pi"`).
pub struct ServoStudy {
    parameters: Vec<Parameter>,
    names: Vec<String>,
    controllers: Vec<Controller>,
    joints: Vec<usize>,
    metrics: Vec<String>,
    nominal_robot: SpatialPrp3,
    /// The references of the study's nominal path, built at first use and shared by every
    /// sample that leaves the path alone (most studies perturb the plant or the gains,
    /// and the references are most of a PI sample's cost): its path values and tables.
    nominal_refs: OnceLock<Option<(Vec<f64>, LegTables)>>,
    corrected_rules: bool,
    input_scaling: Option<InputScaling>,
    output_scaling: Option<OutputScaling>,
    allow_unstable: bool,
    /// The trapezoidal method's step, s, when the study sets one (option `step_s`).
    trapezoidal_step_s: Option<f64>,
}

/// Metrics of one joint, in order.
const JOINT_METRICS: [&str; 8] = [
    "mean_error_deg",
    "rms_error_deg",
    "max_abs_error_deg",
    "lag_s",
    "adjustment_time_s",
    "settling_time_s",
    "peak_effort",
    "kp_swings",
];

/// The servo study's own options (see [`ServoStudy::new`]).
struct StudyOptions {
    joints: Vec<usize>,
    rules: paper::fuzzy::Variant,
    input_scaling: Option<InputScaling>,
    output_scaling: Option<OutputScaling>,
    allow_unstable: bool,
    step_s: Option<f64>,
}

impl StudyOptions {
    fn parse(options: &[(String, String)]) -> Result<Self> {
        let mut o = StudyOptions {
            joints: vec![1, 3],
            rules: paper::fuzzy::Variant::AsPrinted,
            input_scaling: None,
            output_scaling: None,
            allow_unstable: false,
            step_s: None,
        };
        for (k, v) in options {
            match k.as_str() {
                "joints" => {
                    o.joints = match v.replace(' ', "").as_str() {
                        "1,3" | "3,1" => vec![1, 3],
                        "3" => vec![3],
                        "1" => vec![1],
                        _ => {
                            return Err(Error::invalid(
                                "joints",
                                format!("{v:?}"),
                                "'1,3', '3' or '1'",
                            ))
                        }
                    }
                }
                "rules" => o.rules = paper::fuzzy::Variant::from_name(v)?,
                "input_scaling" => {
                    o.input_scaling = Some(match v.as_str() {
                        "multiply" => InputScaling::Multiply,
                        "divide" => InputScaling::Divide,
                        _ => {
                            return Err(Error::invalid(
                                k,
                                format!("{v:?}"),
                                "'multiply' or 'divide'",
                            ))
                        }
                    })
                }
                "output_scaling" => {
                    o.output_scaling = Some(match v.as_str() {
                        "raw" => OutputScaling::Raw,
                        "normalised" | "normalized" => OutputScaling::Normalised,
                        _ => {
                            return Err(Error::invalid(
                                k,
                                format!("{v:?}"),
                                "'raw' or 'normalised'",
                            ))
                        }
                    })
                }
                "allow_unstable" => {
                    o.allow_unstable = match v.as_str() {
                        "true" => true,
                        "false" => false,
                        _ => return Err(Error::invalid(k, format!("{v:?}"), "'true' or 'false'")),
                    }
                }
                "step_s" => {
                    let h: f64 = v.parse().map_err(|_| {
                        Error::invalid(k, format!("{v:?}"), "a step in seconds, e.g. 4e-7")
                    })?;
                    if !(h.is_finite() && h > 0.0) {
                        return Err(Error::invalid(k, v, "a finite step > 0 s"));
                    }
                    o.step_s = Some(h);
                }
                _ => {
                    return Err(Error::invalid(
                        "option",
                        format!("{k:?}"),
                        "'joints', 'rules', 'input_scaling', 'output_scaling', \
                     'allow_unstable' or 'step_s' for the servo study",
                    ))
                }
            }
        }
        Ok(o)
    }
}

impl ServoStudy {
    /// Options: `joints` (`"1,3"`, the default, or `"3"` or `"1"`; the platform error
    /// needs both), `rules` (`"printed"`, the default, or `"corrected"`: table 2's typo),
    /// the readings of the paper's section 3 `input_scaling` (`"multiply"` or `"divide"`)
    /// and `output_scaling` (`"raw"` or `"normalised"`) where the servo preset's choice
    /// is the default, `allow_unstable` (`"false"` by default; `"true"` runs loops the
    /// stability check rejects, stopping only on actual divergence), and `step_s` (the
    /// trapezoidal method's step, s; the preset's 2e-7 by default: see
    /// `docs/servo-methods.md` for the error a longer one implies).
    pub fn new(
        controllers: &[String],
        nominal: &[(String, f64)],
        options: &[(String, String)],
    ) -> Result<Self> {
        let mut parameters = servo_parameters();
        override_nominal(&mut parameters, nominal)?;
        let o = StudyOptions::parse(options)?;
        if controllers.is_empty() || controllers.len() > 8 {
            return Err(Error::invalid(
                "controllers",
                controllers.len(),
                "1 to 8 of 'pi', 'fuzzy-pi'",
            ));
        }
        let parsed = controllers
            .iter()
            .map(|c| crate::servo::options::controller(c))
            .collect::<Result<Vec<_>>>()?;
        let joints = o.joints;
        let mut metrics: Vec<String> = Vec::new();
        for j in &joints {
            metrics.extend(JOINT_METRICS.iter().map(|m| format!("j{j}.{m}")));
        }
        if joints.len() == 2 {
            metrics.push("platform.max_error_mm".into());
            metrics.push("platform.rms_error_mm".into());
        }
        Ok(ServoStudy {
            parameters,
            names: controllers.to_vec(),
            controllers: parsed,
            joints,
            metrics,
            nominal_robot: paper::kinematics::robot()?,
            nominal_refs: OnceLock::new(),
            corrected_rules: o.rules == paper::fuzzy::Variant::Corrected,
            input_scaling: o.input_scaling,
            output_scaling: o.output_scaling,
            allow_unstable: o.allow_unstable,
            trapezoidal_step_s: o.step_s,
        })
    }

    fn config(&self, v: &[f64], controller: Controller, seed: u64) -> Result<ServoConfig> {
        let mut c = paper::servo::config(controller);
        let g = v[PLANT];
        c.plant = PlantSpec::TransferFunction {
            num: vec![g * v[PLANT + 1], g * v[PLANT + 2]],
            den: vec![v[PLANT + 3], v[PLANT + 4], v[PLANT + 5], v[PLANT + 6], 0.0],
        };
        c.position_kp = v[GAIN];
        c.position_ki = v[GAIN + 1];
        c.speed_kp = v[GAIN + 2];
        c.speed_ki = v[GAIN + 3];
        c.fuzzy.k_e = v[FUZZY];
        c.fuzzy.k_ec = v[FUZZY + 1];
        c.fuzzy.k_up = v[FUZZY + 2];
        c.fuzzy.k_ui = v[FUZZY + 3];
        if v[LOAD] != 0.0 {
            c.load = Some(v[LOAD]);
            c.load_time_s = v[LOAD + 1];
        }
        c.angle_noise_deg = v[NOISE];
        c.speed_noise_deg_s = v[NOISE + 1];
        c.encoder_resolution_deg = v[NOISE + 2];
        if v[ACTUATOR] != 0.0 {
            c.saturation = Some(v[ACTUATOR]);
            c.anti_windup = AntiWindup::Clamping;
        }
        c.velocity_feedforward = v[FEEDFORWARD];
        c.acceleration_feedforward = v[FEEDFORWARD + 1];
        c.seed = seed;
        if let Some(x) = self.input_scaling {
            c.fuzzy.input_scaling = x;
        }
        if let Some(x) = self.output_scaling {
            c.fuzzy.output_scaling = x;
        }
        c.allow_unstable = self.allow_unstable;
        let nonlinear_sensing = c.angle_noise_deg != 0.0
            || c.speed_noise_deg_s != 0.0
            || c.encoder_resolution_deg != 0.0;
        if (nonlinear_sensing || c.saturation.is_some()) && c.method == Method::Exact {
            // The exact method is the linear loop's; the trapezoidal one (the fuzzy
            // preset's) draws noise, quantises and saturates at each step's start and holds
            // them over the step. Not the sampled loop: at its 10⁻⁸ s it is 20× slower a
            // run and misreads the fuzzy PI's limit cycle (joint 3: 14 622 swings and peak
            // |u| 17.6 against the converged 11 588 and 12.0).
            c.method = Method::Trapezoidal;
            (c.step_s, c.discretisation) = paper::servo::method_defaults(Method::Trapezoidal);
        }
        if let (Method::Trapezoidal, Some(h)) = (c.method, self.trapezoidal_step_s) {
            c.step_s = h;
        }
        if controller == Controller::FuzzyPi && self.corrected_rules {
            c.surface = paper::servo::surface("paper-corrected")?;
        }
        Ok(c)
    }

    fn actual_robot(&self, v: &[f64]) -> Result<SpatialPrp3> {
        let nominal = paper::kinematics::robot_params();
        SpatialPrp3::new(SpatialParams {
            link_length: v[GEOMETRY],
            rail_radius: v[GEOMETRY + 1],
            platform_radius: v[GEOMETRY + 2],
            leg_angles_deg: [v[GEOMETRY + 3], v[GEOMETRY + 4], v[GEOMETRY + 5]],
            ..nominal
        })
    }

    /// Joint references (mm) of legs 1 and 3, from the nominal robot: over the run, or
    /// over the path when it lasts longer (so the nominal path gives `simulate_leg`'s
    /// tables bit for bit).
    fn references(&self, path: &GatePath) -> Result<[LegPath; 2]> {
        let reference = LegReference::new(path.clone(), &self.nominal_robot, 1)?;
        let span = path.duration().max(paper::servo::DURATION_S);
        LegPath::legs(&reference, [1, 3], span)
    }

    /// [`Self::references`] of the sample whose path values are `pv`: the shared tables
    /// when they are the nominal path's (bit for bit), else its own.
    fn references_of(&self, pv: &[f64], path: &GatePath) -> Result<LegTables> {
        let nominal = self.nominal_refs.get_or_init(|| {
            let nv: Vec<f64> = self.parameters[PATH..GEOMETRY]
                .iter()
                .map(|p| p.nominal)
                .collect();
            // A nominal path that fails fails again, and is reported, per sample.
            let path = path_from(&nv, Profile::Quintic).ok()?;
            Some((nv, Arc::new(self.references(&path).ok()?)))
        });
        let same = |nv: &[f64]| {
            nv.len() == pv.len() && nv.iter().zip(pv).all(|(a, b)| a.to_bits() == b.to_bits())
        };
        match nominal {
            Some((nv, refs)) if same(nv) => Ok(Arc::clone(refs)),
            _ => Ok(Arc::new(self.references(path)?)),
        }
    }
}

fn norm3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// One sample's joint runs, ready to simulate.
struct Prepared {
    path: GatePath,
    actual: SpatialPrp3,
    /// Legs 1 and 3's references (mm), shared with other samples on the same path.
    refs: LegTables,
    /// Per simulated joint (in `joints` order): joint and configuration.
    runs: Vec<(usize, ServoConfig)>,
}

impl Prepared {
    /// Joint `j`'s reference (leg 2 follows leg 1's on the paper's y = 0 path).
    fn reference(&self, j: usize) -> &LegPath {
        if j == 3 {
            &self.refs[1]
        } else {
            &self.refs[0]
        }
    }
}

impl ServoStudy {
    fn kind(&self, controller: usize) -> Result<Controller> {
        self.controllers
            .get(controller)
            .copied()
            .ok_or_else(|| Error::invalid("controller", controller, "a listed controller"))
    }

    /// Each joint its own noise stream; both controllers the same one (paired).
    fn seed_of(noise_seed: u64, joint: usize) -> u64 {
        noise_seed.wrapping_add((joint as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
    }

    fn prepare(&self, v: &[f64], noise_seed: u64, kind: Controller) -> Result<Prepared> {
        let path = path_from(&v[PATH..GEOMETRY], Profile::Quintic)?;
        let actual = self.actual_robot(v)?;
        let refs = self.references_of(&v[PATH..GEOMETRY], &path)?;
        let mut runs = Vec::with_capacity(self.joints.len());
        for &j in &self.joints {
            runs.push((j, self.config(v, kind, Self::seed_of(noise_seed, j))?));
        }
        Ok(Prepared {
            path,
            actual,
            refs,
            runs,
        })
    }

    /// One joint's run on its own (what the batch reproduces bit for bit).
    fn simulate(
        cfg: &ServoConfig,
        reference: &LegPath,
        cancel: &dyn Cancel,
    ) -> Result<crate::servo::Response> {
        let servo = Servo::new(cfg)?;
        let schedule: &dyn GainSchedule = cfg.surface.schedule()?;
        servo.run(reference, schedule, Record::Config, cancel)
    }

    /// The sample's metrics from its joints' responses (in `runs` order).
    fn finish(
        &self,
        v: &[f64],
        noise_seed: u64,
        kind: Controller,
        p: &Prepared,
        responses: Vec<crate::servo::Response>,
        cancel: &dyn Cancel,
    ) -> Result<Vec<f64>> {
        let mut out = Vec::with_capacity(self.metrics.len());
        let mut outputs: Vec<(usize, Vec<f64>, Vec<f64>)> = Vec::new();
        for ((j, cfg), resp) in p.runs.iter().zip(responses) {
            let m = resp.metrics(p.reference(*j), cfg.transmission, &cfg.metrics)?;
            out.extend([
                m.mean_error_deg,
                m.rms_error_deg,
                m.max_abs_error_deg,
                m.lag_s,
                m.adjustment_time_s,
                m.settling_time_s,
                m.peak_effort,
                m.kp_swings,
            ]);
            let joint: Vec<f64> = resp.output.iter().map(|th| th / cfg.transmission).collect();
            outputs.push((*j, resp.t, joint));
        }
        if let [(1, t1, q1), (3, t3, q3)] = outputs.as_slice() {
            // Leg 2 follows leg 1's reference with leg 1's plant, so its response is leg
            // 1's, unless measurement noise gives it its own realisation: then simulate it.
            let noisy = &p.runs[0].1;
            let q2 = if noisy.angle_noise_deg > 0.0 || noisy.speed_noise_deg_s > 0.0 {
                let cfg = self.config(v, kind, Self::seed_of(noise_seed, 2))?;
                let resp = Self::simulate(&cfg, p.reference(2), cancel)?;
                resp.output.iter().map(|th| th / cfg.transmission).collect()
            } else {
                q1.clone()
            };
            if t1.len() != t3.len() || q2.len() != t1.len() {
                return Err(Error::Internal("joints recorded on different grids".into()));
            }
            let (mut worst, mut sq) = (0.0f64, 0.0f64);
            for k in 0..t1.len() {
                let q = [q1[k], q2[k], q3[k]];
                let pos = p
                    .actual
                    .forward(q)
                    .map_err(|e| crate::kinematics::at_sample(e, k, Some(t1[k])))?;
                let e = norm3(pos, p.path.eval(t1[k])[0]);
                worst = worst.max(e);
                sq += e * e;
            }
            out.push(worst);
            out.push((sq / t1.len().max(1) as f64).sqrt());
        }
        Ok(out)
    }
}

impl Scenario for ServoStudy {
    fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }
    fn controllers(&self) -> &[String] {
        &self.names
    }
    fn metrics(&self) -> &[String] {
        &self.metrics
    }
    fn evaluate(
        &self,
        v: &[f64],
        noise_seed: u64,
        controller: usize,
        cancel: &dyn Cancel,
    ) -> Result<Vec<f64>> {
        let kind = self.kind(controller)?;
        let p = self.prepare(v, noise_seed, kind)?;
        let mut responses = Vec::with_capacity(p.runs.len());
        for (j, cfg) in &p.runs {
            responses.push(Self::simulate(cfg, p.reference(*j), cancel)?);
        }
        self.finish(v, noise_seed, kind, &p, responses, cancel)
    }

    fn batch_width(&self) -> usize {
        crate::servo::LANES
    }

    /// The runs of several samples advance together, a batch per structure
    /// ([`crate::servo::run_many`]: the single runs' bits); a run no batch takes, and any
    /// group that fails, runs alone, so every error is the single run's.
    fn evaluate_many(
        &self,
        samples: &[(&[f64], u64)],
        controller: usize,
        cancel: &dyn Cancel,
    ) -> Vec<Result<Vec<f64>>> {
        let kind = match self.kind(controller) {
            Ok(k) => k,
            Err(e) => return samples.iter().map(|_| Err(e.clone())).collect(),
        };
        let prepared: Vec<Result<Prepared>> = samples
            .iter()
            .map(|(v, seed)| self.prepare(v, *seed, kind))
            .collect();
        // Every run of every prepared sample, in order; samples on the nominal path share
        // one table, which a batch then reads once a step for all its lanes.
        let mut configs = Vec::new();
        let mut refs: Vec<&dyn crate::servo::Reference> = Vec::new();
        for p in prepared.iter().flatten() {
            for (j, cfg) in &p.runs {
                configs.push(cfg.clone());
                refs.push(p.reference(*j));
            }
        }
        let mut responses = match crate::servo::run_many(&configs, &refs, Record::Config, 1, cancel)
        {
            Ok(r) => r.into_iter(),
            Err(e) => return samples.iter().map(|_| Err(e.clone())).collect(),
        };
        samples
            .iter()
            .zip(prepared)
            .map(|((v, seed), p)| {
                let p = p?;
                let done: Vec<Result<crate::servo::Response>> =
                    responses.by_ref().take(p.runs.len()).collect();
                let done = done.into_iter().collect::<Result<Vec<_>>>()?;
                self.finish(v, *seed, kind, &p, done, cancel)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn group_indices_point_at_their_groups() {
        let p = servo_parameters();
        let name = |i: usize| p[i].name.as_str();
        assert_eq!(name(PATH), "path.start_x");
        assert_eq!(name(GEOMETRY), "geometry.link_length");
        assert_eq!(name(PLANT), "plant.gain");
        assert_eq!(name(GAIN), "gain.position_kp");
        assert_eq!(name(FUZZY), "fuzzy.k_e");
        assert_eq!(name(LOAD), "load.value");
        assert_eq!(name(NOISE), "noise.angle_deg");
        assert_eq!(name(NOISE + 2), "encoder.resolution_deg");
        assert_eq!(name(ACTUATOR), "actuator.limit");
        assert_eq!(name(FEEDFORWARD), "feedforward.velocity");
        assert_eq!(p.len(), FEEDFORWARD + 2);
    }

    /// The platform error of legs 1, 2, 3 at the actuals `q` (the sample's robot and
    /// path), as `finish` computes it: (max, rms) in mm.
    fn platform(p: &Prepared, t: &[f64], q: [&[f64]; 3]) -> (f64, f64) {
        let (mut worst, mut sq) = (0.0f64, 0.0);
        for k in 0..t.len() {
            let pos = p.actual.forward([q[0][k], q[1][k], q[2][k]]).unwrap();
            let e = norm3(pos, p.path.eval(t[k])[0]);
            worst = worst.max(e);
            sq += e * e;
        }
        (worst, (sq / t.len() as f64).sqrt())
    }

    /// Under measurement noise leg 2 is simulated with its own realisation (it is leg 1's
    /// mirror on the paper's path, so without noise its response is leg 1's): the
    /// platform error is that of three independently noisy legs, not of leg 1 twice.
    #[test]
    fn leg_2_has_its_own_noise() {
        use crate::interrupt::Never;
        let study = ServoStudy::new(&["pi".into()], &[], &[]).unwrap();
        let seed = 17;
        // The study's (max, rms) platform error; the sample's runs; t and legs 1, 2, 3,
        // each simulated here on its own (leg 2 on leg 1's reference, its own seed).
        let legs = |noise: f64| {
            let mut v: Vec<f64> = study.parameters().iter().map(|p| p.nominal).collect();
            v[NOISE] = noise;
            let m = study.evaluate(&v, seed, 0, &Never).unwrap();
            let p = study.prepare(&v, seed, Controller::Pi).unwrap();
            let run = |cfg: &ServoConfig, r: &LegPath| {
                let resp = ServoStudy::simulate(cfg, r, &Never).unwrap();
                let q: Vec<f64> = resp.output.iter().map(|th| th / cfg.transmission).collect();
                (resp.t, q)
            };
            let (t, q1) = run(&p.runs[0].1, p.reference(1));
            let (_, q3) = run(&p.runs[1].1, p.reference(3));
            let leg2 = study
                .config(&v, Controller::Pi, ServoStudy::seed_of(seed, 2))
                .unwrap();
            let (_, q2) = run(&leg2, p.reference(2));
            ((m[m.len() - 2], m[m.len() - 1]), p, t, [q1, q2, q3])
        };
        let ((max_mm, rms_mm), p, t, [q1, q2, q3]) = legs(1e-3);
        assert_ne!(q1, q2, "leg 2 drew leg 1's noise");
        let (w, r) = platform(&p, &t, [&q1, &q2, &q3]);
        assert_eq!(
            (w.to_bits(), r.to_bits()),
            (max_mm.to_bits(), rms_mm.to_bits())
        );
        // Leg 1's response twice would be another platform error.
        let (w1, _) = platform(&p, &t, [&q1, &q1, &q3]);
        assert_ne!(w1, max_mm);
        // Without noise leg 2 is leg 1 (one simulation fewer), and q2 = q1 exactly.
        let ((max0, _), p0, t0, [a, b, c]) = legs(0.0);
        assert_eq!(a, b);
        assert_eq!(platform(&p0, &t0, [&a, &b, &c]).0.to_bits(), max0.to_bits());
    }
}
