//! The paper's servo loop (section 4, Table 3) and the readings prp3 takes of section 3
//! (paper-notes §3–§4). Each number names its source or its reason.

use crate::error::{Error, Result};
use crate::servo::{
    AntiWindup, Controller, Discretisation, EcSource, FuzzyFactors, InputScaling, IntegralForm,
    Method, MetricOptions, OutputScaling, PlantSpec, ServoConfig, SurfaceSpec,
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
/// Step of the trapezoidal method for the fuzzy PI: 2·10⁻⁷ s, about 50 samples per period
/// of the inner loop's oscillation (≈ 6·10⁵ rad/s). With the gains read at each step's
/// midpoint the paper's runs agree with 1.25·10⁻⁸ s runs to ≈ 10⁻⁶ deg (10⁻⁸ of the
/// stroke; 10⁻⁷ s gains nothing: 8·10⁻⁷ deg), and halving it changes no metric by more
/// than 0.1 % (tested). A factor of five below 10⁻⁶ s, where the explicit gain update
/// destabilises the loop.
pub const TRAPEZOIDAL_STEP_S: f64 = 2e-7;
/// A *sampled-method* step for the paper's gains: 2·10⁻⁸ s, below the ≈ 3.1·10⁻⁸ s
/// stability limit at K_P = 40 (this constant's meaning since the first servo API; the
/// fuzzy preset itself now uses the trapezoidal method at [`TRAPEZOIDAL_STEP_S`]).
pub const FUZZY_STEP_S: f64 = 2e-8;
/// Default step of the sampled method: 10⁻⁸ s. The paper's loop as a sampled controller
/// (ZOH plant, forward-Euler integrators) is stable only below ≈ 3.1·10⁻⁸ s at K_P = 40
/// (paper-notes §4) and ≈ 1.4·10⁻⁸ s at the fuzzy PI's gains at rest (K_P ≈ 90); prp3's
/// check finds these limits itself.
pub const SAMPLED_STEP_S: f64 = 1e-8;

/// Step and discretisation a method defaults to when chosen explicitly.
pub fn method_defaults(method: Method) -> (f64, Discretisation) {
    match method {
        Method::Exact => (PI_STEP_S, Discretisation::Foh),
        Method::Trapezoidal => (TRAPEZOIDAL_STEP_S, Discretisation::Tustin),
        Method::Sampled => (SAMPLED_STEP_S, Discretisation::Zoh),
    }
}
/// Metrics recorded every 10⁻⁵ s.
pub const RECORD_STEP_S: f64 = 1e-5;

/// The fuzzy factors and prp3's readings of section 3:
/// - E = K_e·e, EC = K_ec·ec ([`InputScaling::Multiply`]): the textbook meaning of a
///   quantisation factor (K_e = n/x_max maps the physical range onto {−n … n}).
/// - ΔK_P = K_up·u/60, ΔK_I = K_ui·u/60 with u on [−60, 60] ([`OutputScaling::Normalised`]).
///   The textbook reading ΔK_P = K_up·u ([`OutputScaling::Raw`]) gives
///   ΔK_P(0, 0) = 23 × 2.18 = 50 at rest and lets K_P reach 40 − 23·50 < 0; prp3 finds that
///   this reading, and both readings with E = e/K_e, make the continuous loop diverge
///   within the motion (a 0 → 100 quintic over [0.05, 0.25] s: raw at ≈ 0.071 s, divide
///   at ≈ 0.050 and 0.064 s; tested at two steps). The paper shows a working loop, so
///   the preset takes the one reading under which it runs.
/// - ec = de/dt from the model ([`EcSource::Analytic`]): the paper defines ec(t) as the
///   error's rate; a backward difference ([`EcSource::Difference`]) amplifies rounding
///   of e by 1/h.
pub fn fuzzy_factors() -> FuzzyFactors {
    FuzzyFactors {
        k_e: K_E,
        k_ec: K_EC,
        k_up: K_UP,
        k_ui: K_UI,
        input_scaling: InputScaling::Multiply,
        output_scaling: OutputScaling::Normalised,
        ec_source: EcSource::Analytic,
        ec_filter_s: 0.0,
        input_range: INPUT_RANGE,
        output_range: OUTPUT_RANGE,
    }
}

/// The paper's cascade for one joint with the given speed controller.
///
/// PI: the exact closed-loop method at [`PI_STEP_S`] with FOH (exact for the linearly
/// interpolated joint reference). Fuzzy PI: the continuous loop by the trapezoidal rule
/// at [`TRAPEZOIDAL_STEP_S`], gains updated every step (the paper simulated the continuous
/// loop in Simulink), integral form
/// u = K_P e + K_I ∫e ([`IntegralForm::GainOutside`], eq. 7 applied to the textbook PI).
/// The fuzzy PI schedules its gains with the printed rule tables (lookup surface).
/// Nothing beyond the paper is on: no feedforward, saturation, load, quantisation, noise
/// or computation delay.
///
/// Under these readings the fuzzy loop leaves its smooth trajectory in mid-move and falls
/// into a limit cycle at the inner loop's ≈ 97 kHz, K_P swinging over its whole range
/// twice a period (`rust/tests/servo_limit_cycle.rs`). A method must resolve the inner
/// period to follow it, as [`TRAPEZOIDAL_STEP_S`] does; a stiff solver with longer steps
/// damps the cycle and follows the unstable smooth trajectory, ≈ 1.5·10⁻⁵ deg away.
pub fn config(controller: Controller) -> ServoConfig {
    let method = match controller {
        Controller::Pi => Method::Exact,
        Controller::FuzzyPi => Method::Trapezoidal,
    };
    let (step, disc) = method_defaults(method);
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
        // The printed tables 1 and 2 on the fuzzy engine's lookup surface, built at
        // the first run that needs them.
        surface: match controller {
            Controller::Pi => SurfaceSpec::Zero,
            Controller::FuzzyPi => SurfaceSpec::Paper {
                corrected: false,
                exact: false,
            },
        },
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
        anti_windup: AntiWindup::None,
        back_calculation_gain: 1.0,
        load: None,
        // Mid-run, so a load set without its time acts on the motion's second half.
        load_time_s: 0.15,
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

/// The paper's fuzzy surface (tables 1 and 2; `corrected` reads table 2's suspected typo
/// as NM): the fuzzy engine's lookup surface on its default grid (bilinear, error ≤ 0.1 %
/// of the output range), or exact inference at every update when `exact`. Built once
/// per process, at first use, and kept (a reference to it lives as long as the process).
pub fn paper_surface(corrected: bool, exact: bool) -> Result<&'static SurfaceSpec> {
    static CACHE: [std::sync::OnceLock<Result<SurfaceSpec>>; 4] = [
        std::sync::OnceLock::new(),
        std::sync::OnceLock::new(),
        std::sync::OnceLock::new(),
        std::sync::OnceLock::new(),
    ];
    CACHE[usize::from(corrected) + 2 * usize::from(exact)]
        .get_or_init(|| build_surface(corrected, exact))
        .as_ref()
        .map_err(Clone::clone)
}

/// The paper's lookup surface as plain tables (for peers): the E and EC nodes and the
/// raw ΔK_P and ΔK_I tables, each len(EC) × len(E) row-major, on the output universe.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceTable {
    /// E nodes.
    pub e: Vec<f64>,
    /// EC nodes.
    pub ec: Vec<f64>,
    /// Raw ΔK_P at (EC row, E column).
    pub up: Vec<f64>,
    /// Raw ΔK_I at (EC row, E column).
    pub ui: Vec<f64>,
}

/// [`paper_surface`]'s lookup table as a [`SurfaceTable`].
pub fn surface_table(corrected: bool) -> Result<SurfaceTable> {
    let SurfaceSpec::Surface { table: s, .. } = paper_surface(corrected, false)? else {
        return Err(Error::Internal(
            "the paper's surface is a lookup table".into(),
        ));
    };
    let (nx, ny, n_out) = s.shape();
    let axis = |r: [f64; 2], n: usize| -> Vec<f64> {
        let w = r[1] - r[0];
        (0..n)
            .map(|i| r[0] + w * i as f64 / (n - 1) as f64)
            .collect()
    };
    let v = s.values();
    let output = |k: usize| {
        (0..nx * ny)
            .map(|i| v[i * n_out + k.min(n_out - 1)])
            .collect()
    };
    Ok(SurfaceTable {
        e: axis(s.x_range(), nx),
        ec: axis(s.y_range(), ny),
        up: output(0),
        ui: output(1),
    })
}

/// The surface named `name` (`servo::options::SURFACES`): the paper's, as printed or
/// corrected, on the lookup surface or by exact inference (built at first use), or
/// "zero".
pub fn surface(name: &str) -> Result<SurfaceSpec> {
    let paper = |corrected, exact| Ok(SurfaceSpec::Paper { corrected, exact });
    match name {
        "paper" => paper(false, false),
        "paper-corrected" => paper(true, false),
        "paper-exact" => paper(false, true),
        "paper-corrected-exact" => paper(true, true),
        "zero" => Ok(SurfaceSpec::Zero),
        _ => Err(Error::invalid(
            "surface",
            format!("{name:?}"),
            format!("one of {:?}", crate::servo::options::SURFACES),
        )),
    }
}

fn build_surface(corrected: bool, exact: bool) -> Result<SurfaceSpec> {
    use crate::paper::fuzzy::{fis, Variant};
    let variant = if corrected {
        Variant::Corrected
    } else {
        Variant::AsPrinted
    };
    let name = |base: &str| {
        let c = if corrected { "-corrected" } else { "" };
        format!("{base}{c}")
    };
    let system = fis(variant)?;
    if exact {
        return Ok(SurfaceSpec::Exact {
            name: name("paper") + "-exact",
            inference: crate::servo::schedule::Exact::new(system)?,
        });
    }
    // Without the interpolation-error survey (three times the table); the fuzzy engine's
    // tests bound that error for this grid. From the surface cache when it holds it.
    let n = crate::fuzzy::DEFAULT_SURFACE_SIDE;
    Ok(SurfaceSpec::Surface {
        name: name("paper"),
        table: crate::fuzzy::cache::surface(&system, n)?,
    })
}

/// Leg `leg`'s joint reference (mm) along the paper's gate path through the paper's
/// robot, from the closed form (legs 1 and 2 are equal on this path; the paper simulates
/// 1 and 3). Tabulated once per process and leg (30 001 inverse-kinematics nodes, a
/// few ms), then copied.
pub fn joint_reference(leg: usize) -> Result<crate::servo::LegPath> {
    static CACHE: [std::sync::OnceLock<Result<crate::servo::LegPath>>; 3] = [
        std::sync::OnceLock::new(),
        std::sync::OnceLock::new(),
        std::sync::OnceLock::new(),
    ];
    let build = || -> Result<crate::servo::LegPath> {
        let r = crate::kinematics::LegReference::new(
            crate::paper::gate_path()?,
            crate::paper::kinematics::robot()?,
            leg,
        )?;
        crate::servo::LegPath::new(&r)
    };
    match leg {
        1..=3 => CACHE[leg - 1].get_or_init(build).clone(),
        // Out of range: let the kinematics name the error.
        _ => build(),
    }
}

/// Leg `leg` (1, 2 or 3) of the paper's robot along the paper's gate path under
/// `config`, recorded every `record_step_s` s over the configuration's duration. The
/// exact method steps in whole fractions of the recording step; the others record the
/// steps nearest.
pub fn simulate_leg(
    config: &ServoConfig,
    leg: usize,
    record_step_s: f64,
    cancel: &dyn crate::interrupt::Cancel,
) -> Result<crate::servo::Response> {
    if !(record_step_s.is_finite() && record_step_s > 0.0) {
        return Err(Error::invalid(
            "record_step_s",
            record_step_s,
            "a finite real > 0 s",
        ));
    }
    let reference = joint_reference(leg)?;
    let mut c = config.clone();
    if c.method == Method::Exact {
        c.step_s = record_step_s / (record_step_s / c.step_s - 1e-9).ceil().max(1.0);
    }
    c.record_step_s = c.step_s;
    let n = (c.duration_s / record_step_s).round();
    crate::error::sample_count("recording", (n + 1.0).min(1e18) as usize)?;
    let t0 = crate::servo::Reference::start(&reference);
    let times: Vec<f64> = (0..=n as usize)
        .map(|i| (t0 + i as f64 * record_step_s).min(t0 + c.duration_s))
        .collect();
    let servo = crate::servo::Servo::new(&c)?;
    servo.run(
        &reference,
        c.surface.schedule()?,
        crate::servo::Record::Times(&times),
        cancel,
    )
}

/// The digital drive's speed PI: K_P (crossover ≈ 2000 rad/s) and K_I (see [`digital_drive`]).
pub const DRIVE_SPEED_KP: f64 = 1.25e-3;
/// See [`DRIVE_SPEED_KP`].
pub const DRIVE_SPEED_KI: f64 = 0.25;
/// The digital drive's quantisation factor for e: 6 / 60 deg/s (see [`digital_drive`]).
pub const DRIVE_K_E: f64 = 0.1;
/// The digital drive's quantisation factor for ec: 6 / 2400 deg/s² (see [`digital_drive`]).
pub const DRIVE_K_EC: f64 = 0.0025;

/// A realistic digital drive for the paper's motor (beyond the paper, prp3's choice): a
/// speed loop sampled at 20 kHz (5·10⁻⁵ s) with a one-sample computation delay, the
/// speed PI retuned for it (K_P = 1.25·10⁻³, a crossover near 2000 rad/s where
/// |G_w| ≈ 800; K_I = 0.25, an integral corner at 200 rad/s), the paper's position PI,
/// |u| ≤ 1 with clamping anti-windup and a 17-bit encoder (360/2¹⁷ deg). The paper's
/// K_P0 = 40 puts the crossover at 6·10⁵ rad/s, which no sampled drive can realise.
/// Set `velocity_feedforward = 1` to cut the lag from ≈ 33 ms to ≈ 0.3 ms.
///
/// The fuzzy PI is retuned with it (the paper's factors would add ΔK_P ≈ 0.83 at rest to
/// K_P = 1.25·10⁻³ and make the sampled loop unstable):
/// - K_e = [`DRIVE_K_E`], K_ec = [`DRIVE_K_EC`]: the textbook quantisation factor n/x_max,
///   mapping the drive PI's peak speed error on joint 3's path (57 deg/s) and the peak of
///   its rate (≈ 2 300 deg/s² before encoder quantisation) onto ≈ ±6.
/// - K_up, K_ui: the paper's, scaled by K_P/K_P0 and K_I/K_I0, so the fuzzy PI moves the
///   gains by the same fractions of the base PI as in the paper (ΔK_P within ±36 %).
/// - ec as a backward difference over the 20 kHz sample: what a drive can compute.
pub fn digital_drive(controller: Controller) -> ServoConfig {
    let mut c = config(controller);
    c.method = Method::Sampled;
    c.step_s = 5e-5;
    c.discretisation = Discretisation::Zoh;
    c.computation_delay = true;
    c.speed_kp = DRIVE_SPEED_KP;
    c.speed_ki = DRIVE_SPEED_KI;
    c.fuzzy.k_e = DRIVE_K_E;
    c.fuzzy.k_ec = DRIVE_K_EC;
    c.fuzzy.k_up = K_UP * DRIVE_SPEED_KP / SPEED_KP0;
    c.fuzzy.k_ui = K_UI * DRIVE_SPEED_KI / SPEED_KI0;
    c.fuzzy.ec_source = EcSource::Difference;
    c.saturation = Some(1.0);
    c.anti_windup = AntiWindup::Clamping;
    c.encoder_resolution_deg = 360.0 / 131_072.0;
    c.record_step_s = 1e-4;
    c
}
