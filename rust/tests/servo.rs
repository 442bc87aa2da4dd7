//! Servo: discretisation against closed forms, the methods against each other, the
//! paper-notes' analysis (stability limit, lag), invariants and bad input. The scipy and
//! python-control references are in tests/test_servo.py.

use nalgebra::{Complex, DMatrix};
use prp3::interrupt::{Flag, Never};
use prp3::paper::servo as preset;
use prp3::servo::lti::{discretise, StateSpace, TransferFunction};
use prp3::servo::{
    simulate_joint, AntiWindup, Controller, Discretisation, InputScaling, IntegralForm, Method,
    OutputScaling, PlantSpec, QuinticMove, Record, Reference, Sampled, Servo, ServoConfig, Zero,
};
use prp3::Error;

fn quintic(horizon: f64) -> QuinticMove {
    QuinticMove {
        t0: 0.05,
        duration: 0.2,
        from: 0.0,
        to: 100.0,
        horizon,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn zoh_foh_tustin_match_closed_forms_for_a_scalar_system() {
    let (a, b, h) = (-3.0f64, 2.0, 0.1);
    let am = DMatrix::from_element(1, 1, a);
    let bm = DMatrix::from_element(1, 1, b);
    let e = (a * h).exp();
    let z = discretise(&am, &bm, h, Discretisation::Zoh).unwrap();
    assert!(rel(z.phi[(0, 0)], e) < 1e-14);
    assert!(rel(z.gamma0[(0, 0)], (e - 1.0) * b / a) < 1e-13);
    assert_eq!(z.gamma1[(0, 0)], 0.0);
    // FOH: M1 = (1/h)∫₀ʰ e^{a(h−s)} s ds · b = b (e − 1 − a h)/(a² h).
    let f = discretise(&am, &bm, h, Discretisation::Foh).unwrap();
    let m1 = b * (e - 1.0 - a * h) / (a * a * h);
    assert!(rel(f.gamma1[(0, 0)], m1) < 1e-12);
    assert!(rel(f.gamma0[(0, 0)], (e - 1.0) * b / a - m1) < 1e-12);
    let t = discretise(&am, &bm, h, Discretisation::Tustin).unwrap();
    assert!(rel(t.phi[(0, 0)], (1.0 + a * h / 2.0) / (1.0 - a * h / 2.0)) < 1e-15);
    assert!(rel(t.gamma0[(0, 0)], b * h / 2.0 / (1.0 - a * h / 2.0)) < 1e-15);
}

#[test]
fn balanced_realisation_of_the_paper_motor_has_its_frequency_response() {
    let tf = TransferFunction::new(preset::PLANT_NUM.to_vec(), preset::PLANT_DEN.to_vec()).unwrap();
    let ss = StateSpace::from_tf(&tf).unwrap();
    for w in [0.1, 1.0, 30.0, 500.0, 5e3, 6e5, 1e7] {
        let s = Complex::new(0.0, w);
        let a = tf.eval(s);
        let b = ss.eval(s).unwrap();
        assert!((a - b).norm() <= 1e-11 * a.norm(), "w = {w}: {a} vs {b}");
    }
    // Balancing brought the companion matrix's 2.6e6 entries down.
    let max = ss.a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(max < 2e4, "max |A| = {max}");
}

#[test]
fn exact_pi_lags_about_33_ms_and_settles_in_about_55_ms() {
    // paper-notes §4: on a 0 → 100 quintic over [0.05, 0.25] s the least-squares lag is
    // ≈ 33 ms and the ±2 % settling time after the move ≈ 0.055 s.
    let mut cfg = preset::config(Controller::Pi);
    cfg.duration_s = 0.45;
    let m = simulate_joint(&cfg, &quintic(0.45), &Never).unwrap();
    assert!((m.lag_s - 0.033).abs() < 0.002, "lag {}", m.lag_s);
    assert!(
        (m.settling_time_s - 0.055).abs() < 0.005,
        "settling {}",
        m.settling_time_s
    );
    assert!((m.motion_end_s - 0.25).abs() < 1e-4);
    assert_eq!(m.steps, 45_000);
}

#[test]
fn sampled_pi_is_stable_only_below_3_1e_8_s() {
    // paper-notes §4: ZOH plant + forward-Euler PI, K_P = 40: h < 3.1e-8 s; with a
    // one-sample computation delay ≈ 1.0e-8 s.
    let mut cfg = preset::config(Controller::Pi);
    cfg.method = Method::Sampled;
    cfg.discretisation = Discretisation::Zoh;
    cfg.step_s = 1e-6;
    let servo = Servo::new(&cfg).unwrap();
    let h = servo.max_stable_step(&Zero).unwrap();
    assert!((h - 3.1e-8).abs() < 0.1e-8, "{h}");
    match servo.run(&quintic(0.3), &Zero, Record::Every(1), &Never) {
        Err(Error::Unstable {
            max_stable_step: Some(hm),
            ..
        }) => assert!((hm - h).abs() < 1e-12),
        other => panic!("expected Unstable, got {other:?}"),
    }
    cfg.computation_delay = true;
    let hd = Servo::new(&cfg).unwrap().max_stable_step(&Zero).unwrap();
    assert!((hd - 1.0e-8).abs() < 0.15e-8, "{hd}");
}

#[test]
fn a_forced_unstable_run_stops_with_the_time_it_diverged() {
    let mut cfg = preset::config(Controller::Pi);
    cfg.method = Method::Sampled;
    cfg.step_s = 5e-8;
    cfg.allow_unstable = true;
    match simulate_joint(&cfg, &quintic(0.3), &Never) {
        Err(Error::Diverged { time, .. }) => assert!(time > 0.0 && time < 0.3, "{time}"),
        other => panic!("expected Diverged, got {other:?}"),
    }
}

#[test]
fn the_three_methods_agree_on_the_pi_loop() {
    let r = quintic(0.1);
    let mut cfg = preset::config(Controller::Pi);
    cfg.duration_s = 0.1;
    let times: Vec<f64> = (0..=100).map(|i| i as f64 * 1e-3).collect();
    let exact = Servo::new(&cfg)
        .unwrap()
        .run(&r, &Zero, Record::Times(&times), &Never)
        .unwrap();
    for (method, h, tol) in [
        (Method::Trapezoidal, 1e-7, 1e-6),
        (Method::Sampled, 1e-8, 1e-4),
    ] {
        let mut c = cfg.clone();
        c.method = method;
        c.step_s = h;
        c.discretisation = if method == Method::Sampled {
            Discretisation::Zoh
        } else {
            Discretisation::Tustin
        };
        let o = Servo::new(&c)
            .unwrap()
            .run(&r, &Zero, Record::Times(&times), &Never)
            .unwrap();
        let d = exact
            .output
            .iter()
            .zip(&o.output)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(d <= tol * 100.0, "{method:?}: max |Δθ| = {d}");
    }
}

#[test]
fn halving_the_step_changes_no_metric_by_more_than_0_1_percent() {
    let r = quintic(0.3);
    for controller in [Controller::Pi, Controller::FuzzyPi] {
        let mut a = preset::config(controller);
        let mut b = a.clone();
        b.step_s = a.step_s / 2.0;
        a.record_step_s = 1e-5;
        b.record_step_s = 1e-5;
        let ma = simulate_joint(&a, &r, &Never).unwrap();
        let mb = simulate_joint(&b, &r, &Never).unwrap();
        for (name, x, y) in [
            ("mean", ma.mean_error_deg, mb.mean_error_deg),
            ("rms", ma.rms_error_deg, mb.rms_error_deg),
            ("max", ma.max_abs_error_deg, mb.max_abs_error_deg),
            ("lag", ma.lag_s, mb.lag_s),
            ("peak speed", ma.peak_speed_deg_s, mb.peak_speed_deg_s),
        ] {
            assert!(rel(x, y) <= 1e-3, "{controller:?} {name}: {x} vs {y}");
        }
    }
}

#[test]
fn fuzzy_with_a_zero_surface_is_the_pi_bit_for_bit() {
    let r = quintic(0.02);
    for method in [Method::Sampled, Method::Trapezoidal] {
        let mut fz = preset::config(Controller::FuzzyPi);
        fz.method = method;
        (fz.step_s, fz.discretisation) = preset::method_defaults(method);
        fz.duration_s = 0.02;
        let mut pi = fz.clone();
        pi.controller = Controller::Pi;
        let a = Servo::new(&fz)
            .unwrap()
            .run(&r, &Zero, Record::Every(100), &Never)
            .unwrap();
        let b = Servo::new(&pi)
            .unwrap()
            .run(&r, &Zero, Record::Every(100), &Never)
            .unwrap();
        assert_eq!(a, b, "{method:?}");
    }
}

/// Every recorded field of two responses, bit for bit.
fn same_bits(a: &prp3::servo::Response, b: &prp3::servo::Response) -> bool {
    let fields = |r: &prp3::servo::Response| {
        [
            &r.t,
            &r.reference,
            &r.output,
            &r.error,
            &r.speed,
            &r.speed_reference,
            &r.speed_error,
            &r.u,
            &r.kp,
            &r.ki,
        ]
        .map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>())
    };
    fields(a) == fields(b) && a.kp_swings == b.kp_swings && a.steps == b.steps
}

/// The paper's fuzzy PI by `method` at its default step, for 10⁵ steps of a 10 deg move
/// over the whole run (its gains move), and that move.
fn moving_fuzzy(method: Method) -> (ServoConfig, QuinticMove) {
    let mut c = preset::config(Controller::FuzzyPi);
    c.method = method;
    (c.step_s, c.discretisation) = preset::method_defaults(method);
    c.duration_s = 1e5 * c.step_s;
    let r = QuinticMove {
        t0: 0.0,
        duration: c.duration_s,
        from: 0.0,
        to: 10.0,
        horizon: c.duration_s,
    };
    (c, r)
}

#[test]
fn the_lean_loops_are_the_general_loops_bit_for_bit() {
    // Configurations without options run a loop compiled without them; an option that
    // is set but inert (an infinite saturation limit, a load after the run) takes the
    // general loop, which must give the same bits.
    for method in [Method::Sampled, Method::Trapezoidal] {
        let (lean, r) = moving_fuzzy(method);
        let mut general = lean.clone();
        match method {
            Method::Sampled => {
                general.saturation = Some(f64::INFINITY);
                general.anti_windup = AntiWindup::None;
            }
            _ => {
                general.load = Some(0.0);
                general.load_time_s = 1.0;
            }
        }
        let run = |c: &ServoConfig| {
            Servo::new(c)
                .unwrap()
                .run(&r, c.surface.schedule().unwrap(), Record::Every(10), &Never)
                .unwrap()
        };
        let (a, b) = (run(&lean), run(&general));
        assert!(a.kp.iter().any(|&k| k != a.kp[0]), "{method:?}: gains move");
        assert!(same_bits(&a, &b), "{method:?}");
    }
}

/// The paper's surface behind the trait alone: `as_pair_surface` is `None`, so the loops
/// call its `outputs` instead of inlining its lookup.
struct Hidden<'a>(&'a dyn prp3::servo::GainSchedule);

impl prp3::servo::GainSchedule for Hidden<'_> {
    fn outputs(&self, e: f64, ec: f64) -> (f64, f64) {
        self.0.outputs(e, ec)
    }
    fn output_bounds(&self) -> [[f64; 2]; 2] {
        self.0.output_bounds()
    }
}

#[test]
fn the_inlined_lookup_is_the_surfaces_own_bit_for_bit() {
    for method in [Method::Sampled, Method::Trapezoidal] {
        let (c, r) = moving_fuzzy(method);
        let servo = Servo::new(&c).unwrap();
        let sch = c.surface.schedule().unwrap();
        assert!(
            sch.as_pair_surface().is_some(),
            "the paper's surface is inlined"
        );
        let run = |s: &dyn prp3::servo::GainSchedule| {
            servo.run(&r, s, Record::Every(10), &Never).unwrap()
        };
        let (inlined, called) = (run(sch), run(&Hidden(sch)));
        assert!(
            inlined.kp.iter().any(|&k| k != inlined.kp[0]),
            "{method:?}: gains move"
        );
        assert!(same_bits(&inlined, &called), "{method:?}");
    }
}

/// The PI loop saturating on a short move (0.5 deg in 2 ms, |u| ≤ 0.004): saturated from
/// ≈ 0.3 ms to ≈ 7 ms, so every anti-windup scheme acts and the loop comes out of the limit.
fn saturating(method: Method, step: f64, anti_windup: AntiWindup) -> prp3::servo::Response {
    let mut c = preset::config(Controller::Pi);
    c.method = method;
    c.step_s = step;
    c.discretisation = Discretisation::Zoh;
    c.duration_s = 0.012;
    c.saturation = Some(0.004);
    c.anti_windup = anti_windup;
    c.back_calculation_gain = 2000.0;
    let r = QuinticMove {
        t0: 0.0,
        duration: 0.002,
        from: 0.0,
        to: 0.5,
        horizon: 0.012,
    };
    Servo::new(&c)
        .unwrap()
        .run(
            &r,
            &Zero,
            Record::Every((1e-5 / step).round() as usize),
            &Never,
        )
        .unwrap()
}

#[test]
fn trapezoidal_saturation_agrees_with_the_fine_sampled_loop() {
    // The sampled loop at 5·10⁻⁹ s is first order, ≈ 10⁻⁸ deg from converged here; the
    // trapezoidal method reads the saturation at each step's start, first order at the
    // instants it switches (scipy's Radau on the same loop in tests/test_servo.py).
    let schemes = [
        (AntiWindup::None, 2e-7),
        (AntiWindup::Clamping, 2e-7),
        (AntiWindup::BackCalculation, 5e-6),
    ];
    let mut outputs = vec![];
    for (aw, tol) in schemes {
        let a = saturating(Method::Trapezoidal, 2e-7, aw);
        let b = saturating(Method::Sampled, 5e-9, aw);
        assert_eq!(a.t.len(), b.t.len());
        let d = a
            .output
            .iter()
            .zip(&b.output)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(d < tol, "{aw:?}: {d:e} deg");
        // The limit holds and is reached.
        assert!(a.u.iter().all(|u| u.abs() <= 0.004), "{aw:?}");
        let held = a.u.iter().filter(|u| u.abs() == 0.004).count();
        assert!(held > 100, "{aw:?}: {held} samples at the limit");
        assert!(
            a.u.last().unwrap().abs() < 0.004,
            "{aw:?}: out of the limit"
        );
        outputs.push(a.output);
    }
    // The schemes differ by far more than the tolerance, so each is tested.
    let gap = |i: usize, j: usize| {
        outputs[i]
            .iter()
            .zip(&outputs[j])
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    assert!(gap(0, 1) > 3e-6, "clamping against none: {:e}", gap(0, 1));
    assert!(
        gap(0, 2) > 1e-2,
        "back-calculation against none: {:e}",
        gap(0, 2)
    );
}

/// The fuzzy PI with the gain inside the integral (u = K_P e + z, z' = K_I e) saturating
/// on a 2 deg move in 4 ms, |u| ≤ 0.02, recorded every 10⁻⁵ s.
fn saturating_inside(method: Method, step: f64, aw: AntiWindup, form: IntegralForm) -> Vec<f64> {
    let mut c = preset::config(Controller::FuzzyPi);
    c.method = method;
    c.step_s = step;
    c.discretisation = Discretisation::Zoh;
    c.integral_form = form;
    c.duration_s = 0.012;
    c.saturation = Some(0.02);
    c.anti_windup = aw;
    c.back_calculation_gain = 2000.0;
    let r = QuinticMove {
        t0: 0.0,
        duration: 0.004,
        from: 0.0,
        to: 2.0,
        horizon: 0.012,
    };
    let sch = c.surface.schedule().unwrap();
    let every = Record::Every((1e-5 / step).round() as usize);
    let resp = Servo::new(&c).unwrap().run(&r, sch, every, &Never).unwrap();
    assert!(resp.u.iter().filter(|u| u.abs() == 0.02).count() > 100);
    resp.output
}

#[test]
fn trapezoidal_saturation_with_the_gain_inside_agrees_with_the_fine_sampled_loop() {
    // Measured: 1.7·10⁻⁶ (none), 2.2·10⁻⁵ (clamping) and 5.5·10⁻⁵ deg (back-calculation)
    // between the trapezoidal method at its 2·10⁻⁷ s and the sampled loop at 5·10⁻⁹ s,
    // both first order where the limit switches. With back-calculation the gain's place
    // matters here (the scheduled K_I moves): inside and outside differ by 0.036 deg.
    let max_gap = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let back = AntiWindup::BackCalculation;
    for (aw, tol) in [
        (AntiWindup::None, 5e-6),
        (AntiWindup::Clamping, 5e-5),
        (back, 1.5e-4),
    ] {
        let a = saturating_inside(Method::Trapezoidal, 2e-7, aw, IntegralForm::GainInside);
        let b = saturating_inside(Method::Sampled, 5e-9, aw, IntegralForm::GainInside);
        let d = max_gap(&a, &b);
        assert!(d < tol, "{aw:?}: {d:e} deg");
    }
    let inside = saturating_inside(Method::Trapezoidal, 2e-7, back, IntegralForm::GainInside);
    let outside = saturating_inside(Method::Trapezoidal, 2e-7, back, IntegralForm::GainOutside);
    assert!(max_gap(&inside, &outside) > 0.01);
}

#[test]
fn a_limit_the_loop_never_reaches_changes_no_bit() {
    let lim = |limit: f64| {
        let mut c = preset::config(Controller::FuzzyPi);
        c.duration_s = 0.01;
        c.saturation = (limit > 0.0).then_some(limit);
        c.anti_windup = AntiWindup::Clamping;
        let r = QuinticMove {
            t0: 0.0,
            duration: 0.01,
            from: 0.0,
            to: 10.0,
            horizon: 0.01,
        };
        Servo::new(&c)
            .unwrap()
            .run(&r, c.surface.schedule().unwrap(), Record::Every(10), &Never)
            .unwrap()
    };
    let free = lim(0.0);
    let peak = free.u.iter().fold(0.0f64, |m, u| m.max(u.abs()));
    assert!(same_bits(&free, &lim(1.5 * peak)));
    // And one it does reach changes the run.
    assert!(!same_bits(&free, &lim(0.5 * peak)));
}

#[test]
fn the_literal_reading_of_section_3_diverges_near_0_071_s() {
    // E = K_e·e with raw outputs: ΔK_P(0, 0) = 23 × 2.18 = 50, the inner oscillation
    // drives EC to its limits, K_P swings and turns negative; the divergence time is the
    // same at two steps, so it belongs to the model, not to the integration.
    let mut times = vec![];
    for h in [2e-7, 1e-7] {
        let mut c = preset::config(Controller::FuzzyPi);
        c.fuzzy.input_scaling = InputScaling::Multiply;
        c.fuzzy.output_scaling = OutputScaling::Raw;
        c.step_s = h;
        match simulate_joint(&c, &quintic(0.3), &Never) {
            Err(Error::Diverged { time, .. }) => times.push(time),
            other => panic!("expected Diverged, got {other:?}"),
        }
    }
    assert!((times[0] - times[1]).abs() < 1e-3, "{times:?}");
    assert!((times[0] - 0.071).abs() < 2e-3, "{times:?}");
}

#[test]
fn fuzzy_preset_gains_move_and_stay_positive() {
    let cfg = preset::config(Controller::FuzzyPi);
    let m = simulate_joint(&cfg, &quintic(0.3), &Never).unwrap();
    assert!(m.kp_min > 0.0 && m.kp_max > m.kp_min, "{m:?}");
    assert!(m.ki_max > m.ki_min);
}

#[test]
fn the_paper_joint_references_run_under_both_controllers() {
    for leg in [1, 3] {
        let r = preset::joint_reference(leg).unwrap();
        let q0 = r.eval(0.0)[0];
        for controller in [Controller::Pi, Controller::FuzzyPi] {
            let cfg = preset::config(controller);
            let m = simulate_joint(&cfg, &r, &Never).unwrap();
            assert!(m.stroke_deg > 150.0, "leg {leg}: stroke {}", m.stroke_deg);
            assert!(m.max_abs_error_deg < m.stroke_deg, "leg {leg}");
            assert!(q0.is_finite());
        }
    }
}

#[test]
fn a_plant_without_an_integrator_starts_at_rest() {
    let mut cfg = preset::config(Controller::Pi);
    cfg.plant = PlantSpec::TransferFunction {
        num: vec![100.0],
        den: vec![1e-4, 0.03, 1.0],
    };
    cfg.speed_kp = 0.05;
    cfg.speed_ki = 5.0;
    cfg.position_kp = 5.0;
    cfg.position_ki = 1.0;
    cfg.duration_s = 0.05;
    let hold = QuinticMove {
        t0: 1.0,
        duration: 1.0,
        from: 7.0,
        to: 7.0,
        horizon: 0.05,
    };
    let r = Servo::new(&cfg)
        .unwrap()
        .run(&hold, &Zero, Record::Every(100), &Never)
        .unwrap();
    for y in &r.output {
        assert!((y - 7.0).abs() < 1e-9, "{y}");
    }
}

#[test]
fn noise_is_seeded_and_saturation_holds() {
    let mut cfg = preset::config(Controller::Pi);
    cfg.method = Method::Sampled;
    (cfg.step_s, cfg.discretisation) = preset::method_defaults(Method::Sampled);
    cfg.duration_s = 0.01;
    cfg.angle_noise_deg = 1e-3;
    cfg.speed_noise_deg_s = 1e-2;
    cfg.seed = 7;
    let r = quintic(0.01);
    let run = |c: &ServoConfig| {
        Servo::new(c)
            .unwrap()
            .run(&r, &Zero, Record::Every(1000), &Never)
            .unwrap()
    };
    let a = run(&cfg);
    assert_eq!(a, run(&cfg));
    let mut other = cfg.clone();
    other.seed = 8;
    assert_ne!(a.output, run(&other).output);
    let mut sat = cfg.clone();
    sat.saturation = Some(0.05);
    sat.anti_windup = AntiWindup::Clamping;
    let s = run(&sat);
    assert!(s.u.iter().all(|u| u.abs() <= 0.05));
}

#[test]
fn cancel_interrupts_a_run() {
    let flag = Flag::new();
    flag.raise();
    let cfg = preset::config(Controller::FuzzyPi);
    assert_eq!(
        simulate_joint(&cfg, &quintic(0.3), &flag).unwrap_err(),
        Error::Interrupted
    );
}

fn invalid_name(e: Error) -> String {
    match e {
        Error::InvalidParameter { name, .. } => name,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

#[test]
fn bad_input_names_the_parameter() {
    let base = preset::config(Controller::Pi);
    let bad = |f: &dyn Fn(&mut ServoConfig)| {
        let mut c = base.clone();
        f(&mut c);
        invalid_name(Servo::new(&c).unwrap_err())
    };
    let tf = |num: Vec<f64>, den: Vec<f64>| {
        move |c: &mut ServoConfig| {
            c.plant = PlantSpec::TransferFunction {
                num: num.clone(),
                den: den.clone(),
            }
        }
    };
    assert_eq!(bad(&tf(vec![1.0, 0.0, 0.0], vec![1.0, 1.0])), "plant_num");
    assert_eq!(bad(&tf(vec![1.0], vec![0.0, 1.0, 1.0])), "plant_den[0]");
    assert_eq!(
        bad(&tf(vec![f64::NAN], vec![1.0, 1.0, 1.0])),
        "plant_num[0]"
    );
    assert_eq!(bad(&tf(vec![1.0, 1.0], vec![1.0, 1.0])), "plant");
    assert_eq!(bad(&|c| c.step_s = 0.0), "step_s");
    assert_eq!(bad(&|c| c.step_s = -1e-5), "step_s");
    assert_eq!(bad(&|c| c.duration_s = f64::INFINITY), "duration_s");
    assert_eq!(bad(&|c| c.record_step_s = 0.0), "record_step_s");
    assert_eq!(bad(&|c| c.fuzzy_every = 0), "fuzzy_every");
    assert_eq!(bad(&|c| c.speed_kp = f64::NAN), "speed_kp");
    assert_eq!(bad(&|c| c.step_s = 1e-12), "step_s");
    assert_eq!(bad(&|c| c.controller = Controller::FuzzyPi), "method");
    assert_eq!(
        bad(&|c| {
            c.saturation = Some(1.0);
            c.anti_windup = AntiWindup::None;
        }),
        "method"
    );
    // The trapezoidal method saturates with the gain on either side of the integral; the
    // exact (linear) one with neither.
    let mut inside = base.clone();
    inside.integral_form = IntegralForm::GainInside;
    inside.saturation = Some(1.0);
    inside.anti_windup = AntiWindup::Clamping;
    assert_eq!(invalid_name(Servo::new(&inside).unwrap_err()), "method");
    inside.method = Method::Trapezoidal;
    assert!(Servo::new(&inside).is_ok());
    // A reference shorter than the run.
    let s = Servo::new(&base).unwrap();
    let short = Sampled::new(vec![0.0, 0.1], vec![0.0, 1.0]).unwrap();
    assert_eq!(
        invalid_name(s.run(&short, &Zero, Record::Every(1), &Never).unwrap_err()),
        "q_ref"
    );
    assert_eq!(
        invalid_name(Sampled::new(vec![0.0, 0.0], vec![0.0, 1.0]).unwrap_err()),
        "t[1]"
    );
    assert_eq!(
        invalid_name(
            s.run(&quintic(0.3), &Zero, Record::Times(&[0.0, 0.5]), &Never)
                .unwrap_err()
        ),
        "t[1]"
    );
}

#[test]
fn a_sampled_reference_with_rates_reproduces_a_cubic() {
    // q = 0.3 − 2t + 50t² − 90t³: Hermite cubics through its samples and rates are the
    // polynomial itself, and its q̈ is linear, so the q̈ samples reproduce it too; on a
    // uniform grid (found in O(1)) and on an uneven one (searched).
    let q = |t: f64| 0.3 + t * (-2.0 + t * (50.0 - 90.0 * t));
    let qd = |t: f64| -2.0 + t * (100.0 - 270.0 * t);
    let qdd = |t: f64| 100.0 - 540.0 * t;
    let grids = [
        (0..=30).map(|k| k as f64 * 0.01).collect::<Vec<_>>(),
        (0..=30).map(|k| 0.3 * (k as f64 / 30.0).powi(2)).collect(),
    ];
    for t in grids {
        let at = |f: &dyn Fn(f64) -> f64| t.iter().map(|&x| f(x)).collect::<Vec<_>>();
        let with_qdd =
            Sampled::with_rates(t.clone(), at(&q), Some(at(&qd)), Some(at(&qdd))).unwrap();
        let cubic = Sampled::with_rates(t.clone(), at(&q), Some(at(&qd)), None).unwrap();
        let linear = Sampled::new(t.clone(), at(&q)).unwrap();
        assert!(with_qdd.knows_acceleration() && !linear.knows_acceleration());
        for i in 0..=997 {
            let x = 0.3 * i as f64 / 997.0;
            for r in [&with_qdd, &cubic] {
                let [a, b, c] = r.eval(x);
                assert!((a - q(x)).abs() < 1e-12, "q at {x}: {a} vs {}", q(x));
                assert!((b - qd(x)).abs() < 1e-9, "q̇ at {x}: {b} vs {}", qd(x));
                assert!((c - qdd(x)).abs() < 1e-6, "q̈ at {x}: {c} vs {}", qdd(x));
            }
        }
        // The linear interpolant's slope is off by up to half a segment's q̈.
        let [_, slope, acc] = linear.eval(0.155);
        assert!((slope - qd(0.155)).abs() > 1e-3 && acc == 0.0);
    }
    // Bad rates are named, entry by entry.
    let t = vec![0.0, 0.1, 0.2];
    let bad = |qd: Option<Vec<f64>>, qdd: Option<Vec<f64>>| {
        invalid_name(Sampled::with_rates(t.clone(), vec![0.0; 3], qd, qdd).unwrap_err())
    };
    assert_eq!(bad(Some(vec![0.0; 2]), None), "q_dot_ref");
    assert_eq!(bad(Some(vec![0.0, f64::NAN, 0.0]), None), "q_dot_ref[1]");
    assert_eq!(bad(None, Some(vec![0.0; 3])), "q_ddot_ref");
    assert_eq!(
        bad(Some(vec![0.0; 3]), Some(vec![0.0, 0.0, f64::INFINITY])),
        "q_ddot_ref[2]"
    );
    // Acceleration feedforward on a linear interpolant is refused, naming the option.
    let mut c = preset::config(Controller::Pi);
    c.acceleration_feedforward = 1e-3;
    c.duration_s = 0.2;
    let s = Servo::new(&c).unwrap();
    let linear = Sampled::new(t.clone(), vec![0.0, 1.0, 2.0]).unwrap();
    assert_eq!(
        invalid_name(s.run(&linear, &Zero, Record::Every(1), &Never).unwrap_err()),
        "acceleration_feedforward"
    );
    let rates = Sampled::with_rates(t, vec![0.0, 1.0, 2.0], Some(vec![10.0; 3]), None).unwrap();
    assert!(s.run(&rates, &Zero, Record::Every(1), &Never).is_ok());
}

#[test]
fn the_tabulated_leg_reference_matches_the_closed_form() {
    let path = prp3::kinematics::LegReference::new(
        prp3::paper::gate_path().unwrap(),
        prp3::paper::kinematics::robot().unwrap(),
        3,
    )
    .unwrap();
    let tab = preset::joint_reference(3).unwrap();
    for i in 0..=3000 {
        let t = i as f64 * 1e-4 + 3.3e-6;
        let j = path.joint(t.min(0.3)).unwrap();
        let [q, qd, qdd] = tab.eval(t);
        assert!((q - j.q).abs() < 1e-9, "t {t}: {q} vs {}", j.q);
        assert!(
            (qd - j.q_dot).abs() < 1e-7 * 3e3,
            "t {t}: {qd} vs {}",
            j.q_dot
        );
        // q̈ is interpolated linearly: within 10⁻⁴ of its peak (≈ 10⁵ mm/s²).
        assert!(
            (qdd - j.q_ddot).abs() < 1e-4 * 1e5,
            "t {t}: {qdd} vs {}",
            j.q_ddot
        );
    }
}

#[test]
fn a_batch_gives_each_lane_the_single_run_metrics_bit_for_bit() {
    let base = preset::config(Controller::FuzzyPi);
    let mut configs = vec![];
    for i in 0..10 {
        let mut c = base.clone();
        c.duration_s = 0.1;
        c.speed_kp = 40.0 + i as f64;
        c.fuzzy.k_up = 20.0 + i as f64;
        configs.push(c);
    }
    let r = quintic(0.1);
    let sch = base.surface.schedule().unwrap();
    let servos: Vec<Servo> = configs.iter().map(|c| Servo::new(c).unwrap()).collect();
    let one: Vec<&Servo> = servos.iter().collect();
    let refs: Vec<&dyn Reference> = configs.iter().map(|_| &r as &dyn Reference).collect();
    let batch = prp3::servo::run_batch(&one, &refs, sch, Record::Config, &Never).unwrap();
    assert_eq!(batch.len(), 10);
    for ((c, resp), s) in configs.iter().zip(&batch).zip(&one) {
        let b = resp.metrics(&r, c.transmission, &c.metrics).unwrap();
        let single = simulate_joint(c, &r, &Never).unwrap();
        // The same operations in the same order: the same bits, whatever SIMD the CPU
        // gives the batch. (Debug prints every f64 exactly, and NaN as NaN.)
        assert_eq!(format!("{single:?}"), format!("{b:?}"));
        assert_eq!(
            resp.steps,
            s.run(&r, sch, Record::Config, &Never).unwrap().steps
        );
    }
    // Runs that branch differently do not share a batch: refused, not silently mixed.
    for set in [
        (|c: &mut ServoConfig| c.angle_noise_deg = 1e-3) as fn(&mut ServoConfig),
        |c: &mut ServoConfig| c.encoder_resolution_deg = 1e-3,
        |c: &mut ServoConfig| c.velocity_feedforward = 1.0,
        |c: &mut ServoConfig| c.step_s = 5e-7,
    ] {
        let mut cs = configs[..2].to_vec();
        set(&mut cs[1]);
        let servos: Vec<Servo> = cs.iter().map(|c| Servo::new(c).unwrap()).collect();
        let two: Vec<&Servo> = servos.iter().collect();
        let err =
            prp3::servo::run_batch(&two, &refs[..2], sch, Record::Config, &Never).unwrap_err();
        assert!(err.to_string().contains("configurations"), "{err}");
    }
}

/// Each lane of a batch on its own reference records exactly what `Servo::run` records
/// with `Record::Every` for that configuration and reference (the sweep relies on it).
/// A batch of `n` fuzzy-PI configurations (each its own gain) on one reference gives each
/// the single run's response, bit for bit.
fn batch_of(n: usize) {
    let q = quintic(0.02);
    let configs: Vec<ServoConfig> = (0..n)
        .map(|i| {
            let mut c = preset::config(Controller::FuzzyPi);
            c.duration_s = 0.02;
            c.speed_kp = 35.0 + 2.0 * i as f64;
            c
        })
        .collect();
    let refs: Vec<&dyn Reference> = configs.iter().map(|_| &q as &dyn Reference).collect();
    let sch = configs[0].surface.schedule().unwrap();
    let batch = prp3::servo::run_many(&configs, &refs, Record::Every(40), 1, &Never).unwrap();
    let batch: Vec<_> = batch.into_iter().map(Result::unwrap).collect();
    for (c, b) in configs.iter().zip(&batch) {
        let single = Servo::new(c)
            .unwrap()
            .run(&q, sch, Record::Every(40), &Never)
            .unwrap();
        assert_eq!(format!("{single:?}"), format!("{b:?}"), "{n} lanes");
    }
}

/// `run_many` spreads batches and single runs over threads: the same results (bits and
/// failures, in order) on one thread and on three, and a raised flag interrupts it.
#[test]
fn run_many_gives_the_same_results_on_any_thread_count() {
    let base = preset::config(Controller::FuzzyPi);
    let mut configs = vec![];
    for i in 0..7 {
        let mut c = base.clone();
        c.duration_s = 0.02;
        c.speed_kp = 36.0 + i as f64;
        configs.push(c);
    }
    // A single run (PI) and one that fails (a step that is not a multiple).
    let mut pi = preset::config(Controller::Pi);
    pi.duration_s = 0.02;
    configs.push(pi);
    let mut bad = base.clone();
    bad.duration_s = 0.02;
    bad.step_s = -1.0;
    configs.push(bad);
    let q = quintic(0.02);
    let refs: Vec<&dyn Reference> = configs.iter().map(|_| &q as &dyn Reference).collect();
    let run = |threads| {
        prp3::servo::run_many(&configs, &refs, Record::Every(50), threads, &Never).unwrap()
    };
    let (one, three) = (run(1), run(3));
    assert_eq!(format!("{one:?}"), format!("{three:?}"));
    assert!(one[..8].iter().all(|r| r.is_ok()) && one[8].is_err());
    let flag = Flag::new();
    flag.raise();
    let err = prp3::servo::run_many(&configs, &refs, Record::Every(50), 2, &flag).unwrap_err();
    assert!(matches!(err, Error::Interrupted), "{err}");
    let err = prp3::servo::run_many(&configs, &refs, Record::Every(50), 2000, &Never).unwrap_err();
    assert!(err.to_string().contains("threads"), "{err}");
}

#[test]
fn batch_responses_on_their_own_references_are_the_single_runs() {
    // Three lanes run in the 4-lane batch; the 8-lane one is checked below and in
    // `a_batch_gives_each_lane_the_single_run_metrics_bit_for_bit`.
    for n in [2, 4, 5] {
        batch_of(n);
    }
    let base = preset::config(Controller::FuzzyPi);
    let (mut configs, mut refs) = (vec![], vec![]);
    for i in 0..3 {
        let mut c = base.clone();
        c.duration_s = 0.03;
        c.speed_ki = 3.0 + i as f64;
        configs.push(c);
        refs.push(QuinticMove {
            t0: 0.0,
            duration: 0.02,
            from: 5.0 * i as f64,
            to: 10.0 + 7.0 * i as f64,
            horizon: 0.03,
        });
    }
    let sch = base.surface.schedule().unwrap();
    let every = 37; // the end falls between recorded steps
    let dyn_refs: Vec<&dyn Reference> = refs.iter().map(|r| r as &dyn Reference).collect();
    let servos: Vec<Servo> = configs.iter().map(|c| Servo::new(c).unwrap()).collect();
    let lanes: Vec<&Servo> = servos.iter().collect();
    let batch =
        prp3::servo::run_batch(&lanes, &dyn_refs, sch, Record::Every(every), &Never).unwrap();
    for ((c, r), b) in configs.iter().zip(&refs).zip(&batch) {
        let single = Servo::new(c)
            .unwrap()
            .run(r, sch, Record::Every(every), &Never)
            .unwrap();
        assert_eq!(format!("{single:?}"), format!("{b:?}"));
    }
    // A reference shorter than the run is refused as in a single run.
    let mut short = refs[0];
    short.horizon = 0.01;
    let err = prp3::servo::run_batch(&lanes[..1], &[&short], sch, Record::Every(every), &Never)
        .unwrap_err();
    assert!(err.to_string().contains("q_ref"), "{err}");
}

#[test]
fn trapezoidal_noise_is_seeded_and_quantisation_is_bounded() {
    let mut cfg = preset::config(Controller::FuzzyPi);
    cfg.duration_s = 0.02;
    cfg.encoder_resolution_deg = 360.0 / 131_072.0;
    cfg.angle_noise_deg = 1e-3;
    cfg.seed = 11;
    let r = QuinticMove {
        t0: 0.0,
        duration: 0.02,
        from: 0.0,
        to: 10.0,
        horizon: 0.02,
    };
    let run = |c: &ServoConfig| simulate_joint(c, &r, &Never).unwrap();
    let a = run(&cfg);
    let b = run(&cfg);
    assert_eq!(a.mean_error_deg.to_bits(), b.mean_error_deg.to_bits());
    assert_eq!(a.rms_error_deg.to_bits(), b.rms_error_deg.to_bits());
    let mut other = cfg.clone();
    other.seed = 12;
    assert_ne!(a.mean_error_deg, run(&other).mean_error_deg);
    // Tiny measurement errors barely move the tracking.
    let mut clean = cfg.clone();
    clean.encoder_resolution_deg = 0.0;
    clean.angle_noise_deg = 0.0;
    assert!((a.mean_error_deg - run(&clean).mean_error_deg).abs() < 1e-2);
}

/// `Reference::position` is `eval(t)[0]` to the bit for the paper's leg paths, inside
/// the table, at its nodes and clipped outside it (the exact PI reads only positions).
#[test]
fn leg_path_position_is_eval_q() {
    use prp3::servo::Reference;
    for leg in 1..=3 {
        let path = prp3::paper::servo::joint_reference(leg).unwrap();
        let (a, b) = (path.start(), path.end());
        for i in 0..=20_000 {
            let t = a - 0.01 + (b - a + 0.02) * i as f64 / 20_000.0;
            assert_eq!(
                path.position(t).to_bits(),
                path.eval(t)[0].to_bits(),
                "t = {t}"
            );
        }
        for k in 0..=100 {
            let t = a + (b - a) * k as f64 / 100.0;
            assert_eq!(path.position(t).to_bits(), path.eval(t)[0].to_bits());
        }
    }
}

/// The lag search finds a known delay y(t) = r(t − τ₀) to the resolution, whether the
/// samples sit on the lag grid (table lookups) or between its points (interpolation),
/// and wherever τ₀ falls between the coarse scan's points.
#[test]
fn lag_search_recovers_a_known_delay_on_and_off_the_grid() {
    use prp3::servo::{FnReference, MetricOptions, Response};
    let r = |t: f64| {
        let s = (t / 0.2).clamp(0.0, 1.0);
        100.0 * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
    };
    let reference = FnReference {
        f: move |t| [r(t), 0.0, 0.0],
        start: 0.0,
        end: 0.3,
    };
    for tau0 in [0.0, 0.00731, 0.01234, 0.03099, 0.0555] {
        for offset in [0.0, 0.37e-5] {
            let n = 3001;
            let t: Vec<f64> = (0..n)
                .map(|i| (i as f64 * 1e-4 + offset).min(0.3))
                .collect();
            let mut resp = Response::default();
            resp.reference = t.iter().map(|&ti| r(ti)).collect();
            resp.output = t.iter().map(|&ti| r(ti - tau0)).collect();
            resp.error = resp
                .output
                .iter()
                .zip(&resp.reference)
                .map(|(y, r)| y - r)
                .collect();
            resp.speed = vec![0.0; n];
            resp.u = vec![0.0; n];
            resp.kp = vec![0.0; n];
            resp.ki = vec![0.0; n];
            resp.t = t;
            let m = resp
                .metrics(&reference, 1.0, &MetricOptions::default())
                .unwrap();
            assert!(
                (m.lag_s - tau0).abs() <= 0.5e-5 + 1e-12,
                "τ₀ = {tau0}, offset = {offset}: lag {}",
                m.lag_s
            );
        }
    }
}

/// The fuzzy PI's trapezoidal run reads its gains at each step's midpoint, which makes it
/// second order: the paper's joint-3 run at the preset step agrees with a run at a quarter
/// of it to 10⁻⁸ of the stroke. (Gains read at the step's start were first order:
/// 8·10⁻⁵ deg apart at this step.)
#[test]
fn trapezoidal_fuzzy_run_converges_at_the_preset_step() {
    let leg = preset::joint_reference(3).unwrap();
    let times: Vec<f64> = (0..=3000).map(|i| (i as f64 * 1e-4).min(0.3)).collect();
    let base = preset::config(Controller::FuzzyPi);
    assert_eq!(base.step_s, preset::TRAPEZOIDAL_STEP_S);
    let run = |h: f64| {
        let mut c = base.clone();
        c.step_s = h;
        let s = Servo::new(&c).unwrap();
        s.run(
            &leg,
            c.surface.schedule().unwrap(),
            Record::Times(&times),
            &Never,
        )
        .unwrap()
    };
    let (a, b) = (run(base.step_s), run(base.step_s / 4.0));
    let (lo, hi) = b
        .reference
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), r| (l.min(*r), h.max(*r)));
    let stroke = hi - lo;
    let d = a
        .output
        .iter()
        .zip(&b.output)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        d <= 1e-8 * stroke,
        "max |Δθ| = {d:e} deg, stroke {stroke} deg"
    );
}

/// A sampled loop at a very small step is stable (its one-step map is I + O(h), whose
/// clustered eigenvalues once made the eigenvalue iteration give up and the check call
/// the loop unstable).
#[test]
fn sampled_check_accepts_very_small_steps() {
    let mut c = preset::config(Controller::FuzzyPi);
    c.method = Method::Sampled;
    for h in [4e-9, 2e-9, 1e-9] {
        c.step_s = h;
        let s = Servo::new(&c).unwrap();
        let st = s.stability(c.surface.schedule().unwrap()).unwrap();
        assert!(st.stable, "step {h}: {st:?}");
        assert!(st.sampled_radius.unwrap() < 1.0, "step {h}: {st:?}");
    }
}
