//! The paper's servo loop (section 4, Table 3) and the readings prp3 takes of section 3
//! (paper-notes §3–§4). Each number names its source or its reason.

use crate::servo::{
    Controller, Discretisation, EcSource, FuzzyFactors, InputScaling, IntegralForm, Method,
    MetricOptions, OutputScaling, PlantSpec, ServoConfig, SurfaceSpec,
};

/// Motor numerator, u → angle: "13.1345 s + 5.909" (Table 3).
pub const PLANT_NUM: [f64; 2] = [13.1345, 5.909];
/// Motor denominator: "1.421·10⁻⁹ s⁴ + 8.1821·10⁻⁶ s³ + 3.7·10⁻³ s² + 1.3·10⁻³ s" (Table 3).
pub const PLANT_DEN: [f64; 5] = [1.421e-9, 8.1821e-6, 3.7e-3, 1.3e-3, 0.0];
/// Position controller (28 s + 1.8)/s: K_pp = 28, K_pi = 1.8 (Table 3).
pub const POSITION_KP: f64 = 28.0;
/// See [`POSITION_KP`].
pub const POSITION_KI: f64 = 1.8;
/// Speed PI initial gains K_P0 = 40, K_I0 = 3 (Table 3, eq. 7).
pub const SPEED_KP0: f64 = 40.0;
/// See [`SPEED_KP0`].
pub const SPEED_KI0: f64 = 3.0;
/// Quantisation factors K_e = 0.003, K_ec = 0.0001 (Table 3).
pub const K_E: f64 = 0.003;
/// See [`K_E`].
pub const K_EC: f64 = 0.0001;
/// Proportionality factors K_up = 23, K_ui = 0.8 (Table 3).
pub const K_UP: f64 = 23.0;
/// See [`K_UP`].
pub const K_UI: f64 = 0.8;
/// Input universe {−6 … 6} and output universe {−60 … 60} (section 3).
pub const INPUT_RANGE: f64 = 6.0;
/// See [`INPUT_RANGE`].
pub const OUTPUT_RANGE: f64 = 60.0;
/// "The simulation time t: 0.3 s" (Table 3).
pub const DURATION_S: f64 = 0.3;
/// Joint-to-motor ratio 1 (section 4: "the ratio ... is set as 1").
pub const TRANSMISSION: f64 = 1.0;

/// Step of the exact closed-loop method for the PI: 10⁻⁵ s (exact on any grid; this one
/// resolves the 0.01 ms lag and the metrics' integrals).
pub const PI_STEP_S: f64 = 1e-5;
/// Step of the sampled loop for the fuzzy PI: 2·10⁻⁸ s. The paper's loop as a sampled
/// controller (ZOH plant, forward-Euler integrators) is stable only below ≈ 3.1·10⁻⁸ s
/// (paper-notes §4; prp3's check finds the limit itself); 2·10⁻⁸ s keeps a margin and
/// emulates the paper's continuous-time simulation (halving it changes no metric by
/// more than 0.1 %, tested).
pub const FUZZY_STEP_S: f64 = 2e-8;
/// Metrics recorded every 10⁻⁵ s.
pub const RECORD_STEP_S: f64 = 1e-5;

/// The fuzzy factors and prp3's readings of section 3:
/// - E = K_e·e, EC = K_ec·ec ([`InputScaling::Multiply`]): the textbook meaning of a
///   quantisation factor (K_e = n/x_max maps the physical range onto {−n … n}).
/// - ΔK_P = K_up·u with u on [−60, 60] ([`OutputScaling::Raw`]): the textbook
///   proportionality factor. (Note K_up·60 = 1380 ≫ K_P0; the normalised reading is the
///   option.)
/// - ec = de/dt from the model ([`EcSource::Analytic`]): the paper defines ec(t) as the
///   error's rate; a backward difference at a 2·10⁻⁸ s step would amplify rounding noise
///   of e by 5·10⁷ (the option [`EcSource::Difference`] does that over `fuzzy_every`).
pub fn fuzzy_factors() -> FuzzyFactors {
    FuzzyFactors {
        k_e: K_E,
        k_ec: K_EC,
        k_up: K_UP,
        k_ui: K_UI,
        input_scaling: InputScaling::Multiply,
        output_scaling: OutputScaling::Raw,
        ec_source: EcSource::Analytic,
        input_range: INPUT_RANGE,
        output_range: OUTPUT_RANGE,
    }
}

/// The paper's cascade for one joint with the given speed controller.
///
/// PI: the exact closed-loop method at [`PI_STEP_S`] with FOH (exact for the linearly
/// interpolated joint reference). Fuzzy PI: the sampled loop at [`FUZZY_STEP_S`], every
/// part updated every step (emulating the continuous simulation), integral form
/// u = K_P e + K_I ∫e ([`IntegralForm::GainOutside`], eq. 7 applied to the textbook PI).
/// Nothing beyond the paper is on: no feedforward, saturation, load, quantisation, noise
/// or computation delay.
pub fn config(controller: Controller) -> ServoConfig {
    let (method, step, disc) = match controller {
        Controller::Pi => (Method::Exact, PI_STEP_S, Discretisation::Foh),
        Controller::FuzzyPi => (Method::Sampled, FUZZY_STEP_S, Discretisation::Zoh),
    };
    ServoConfig {
        plant: PlantSpec::TransferFunction {
            num: PLANT_NUM.to_vec(),
            den: PLANT_DEN.to_vec(),
        },
        position_kp: POSITION_KP,
        position_ki: POSITION_KI,
        speed_kp: SPEED_KP0,
        speed_ki: SPEED_KI0,
        controller,
        fuzzy: fuzzy_factors(),
        surface: SurfaceSpec::Zero,
        integral_form: IntegralForm::GainOutside,
        method,
        step_s: step,
        position_every: 1,
        fuzzy_every: 1,
        discretisation: disc,
        computation_delay: false,
        velocity_feedforward: 0.0,
        acceleration_feedforward: 0.0,
        saturation: None,
        load: None,
        encoder_resolution_deg: 0.0,
        angle_noise_deg: 0.0,
        speed_noise_deg_s: 0.0,
        seed: 0,
        transmission: TRANSMISSION,
        // Far beyond any joint stroke (≈ 263 mm ↔ 263°) yet finite: a diverging run stops
        // long before overflow.
        divergence_bound: 1e6,
        allow_unstable: false,
        duration_s: DURATION_S,
        record_step_s: RECORD_STEP_S,
        metrics: MetricOptions::default(),
    }
}
