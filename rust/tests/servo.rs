//! Servo: the cascade against closed forms and its own invariants (the scipy and
//! python-control references are in tests/test_servo.py).

use prp3::interrupt::Never;
use prp3::paper::servo as preset;
use prp3::servo::{simulate_joint, Controller, Method, QuinticMove, Record, Servo, Zero};

fn quintic(horizon: f64) -> QuinticMove {
    QuinticMove {
        t0: 0.05,
        duration: 0.2,
        from: 0.0,
        to: 100.0,
        horizon,
    }
}

#[test]
fn pi_preset_runs_and_lags_about_33_ms() {
    let cfg = preset::config(Controller::Pi);
    let m = simulate_joint(&cfg, &quintic(0.3), &Never).unwrap();
    eprintln!("{m:#?}");
    assert!((m.lag_s - 0.033).abs() < 0.004, "lag {}", m.lag_s);
}

#[test]
fn sampled_pi_stability_limit_is_about_3_1e_8() {
    let mut cfg = preset::config(Controller::Pi);
    cfg.method = Method::Sampled;
    cfg.discretisation = prp3::servo::Discretisation::Zoh;
    cfg.step_s = 1e-6;
    let servo = Servo::new(&cfg).unwrap();
    let h = servo.max_stable_step(&Zero).unwrap();
    eprintln!("max stable step {h:e}");
    assert!((h - 3.1e-8).abs() < 0.2e-8, "{h}");
    let err = servo
        .run(&quintic(0.3), &Zero, Record::Every(1), &Never)
        .unwrap_err();
    eprintln!("{err}");
}

#[test]
fn fuzzy_with_zero_surface_equals_sampled_pi_bit_for_bit() {
    let mut fz = preset::config(Controller::FuzzyPi);
    fz.duration_s = 0.01;
    let mut pi = fz.clone();
    pi.controller = Controller::Pi;
    let r = quintic(0.01);
    let a = Servo::new(&fz)
        .unwrap()
        .run(&r, &Zero, Record::Every(1000), &Never)
        .unwrap();
    let b = Servo::new(&pi)
        .unwrap()
        .run(&r, &Zero, Record::Every(1000), &Never)
        .unwrap();
    assert_eq!(a, b);
}

#[test]
fn fuzzy_preset_full_run() {
    let cfg = preset::config(Controller::FuzzyPi);
    let t = std::time::Instant::now();
    let m = simulate_joint(&cfg, &quintic(0.3), &Never).unwrap();
    eprintln!("{:?} {m:#?}", t.elapsed());
}

#[test]
fn probe_trapezoid() {
    let r = quintic(0.3);
    let mut pi = preset::config(Controller::Pi);
    let exact = simulate_joint(&pi, &r, &Never).unwrap();
    pi.method = Method::Trapezoidal;
    for h in [1e-6, 1e-7, 1e-8] {
        pi.step_s = h;
        let tz = simulate_joint(&pi, &r, &Never).unwrap();
        eprintln!(
            "h {h:e} dmean {:e} dfinal {:e}",
            tz.mean_error_deg - exact.mean_error_deg,
            tz.final_error_deg - exact.final_error_deg
        );
    }
    let mut sm = preset::config(Controller::Pi);
    sm.method = Method::Sampled;
    sm.step_s = 1e-8;
    sm.discretisation = prp3::servo::Discretisation::Zoh;
    let tz = simulate_joint(&sm, &r, &Never).unwrap();
    eprintln!(
        "sampled 1e-8 dmean {:e} dfinal {:e}",
        tz.mean_error_deg - exact.mean_error_deg,
        tz.final_error_deg - exact.final_error_deg
    );
    let fz = preset::config(Controller::FuzzyPi);
    for h in [2e-7, 1e-7, 5e-8] {
        let mut c = fz.clone();
        c.step_s = h;
        let t = std::time::Instant::now();
        let m = simulate_joint(&c, &r, &Never);
        eprintln!(
            "h {h:e} {:?} {:?}",
            t.elapsed(),
            m.map(|m| (
                m.mean_error_deg,
                m.rms_error_deg,
                m.lag_s,
                m.kp_min,
                m.kp_max,
                m.ki_min,
                m.ki_max
            ))
        );
    }
}

#[test]
fn probe_diff() {
    let r = quintic(0.3);
    let pi = preset::config(Controller::Pi);
    let a = Servo::new(&pi)
        .unwrap()
        .run(&r, &Zero, Record::Every(1000), &Never)
        .unwrap();
    for h in [1e-7, 1.01e-7] {
        let mut c = pi.clone();
        c.method = Method::Trapezoidal;
        c.step_s = h;
        let times = a.t.clone();
        let b = Servo::new(&c)
            .unwrap()
            .run(&r, &Zero, Record::Times(&times), &Never)
            .unwrap();
        for i in (0..a.t.len()).step_by(3) {
            eprintln!("h {h:e} t {:.3} d {:e}", a.t[i], b.output[i] - a.output[i]);
        }
    }
}

#[test]
fn probe_dense_tustin() {
    use nalgebra::{DMatrix, DVector};
    let r = quintic(0.3);
    let pi = preset::config(Controller::Pi);
    let servo = Servo::new(&pi).unwrap();
    let (acl, bcl) = prp3::servo::model::closed_loop(servo.plant(), &servo.gains());
    let m = acl.nrows();
    for h in [1e-6f64, 2e-7, 1e-7, 5e-8] {
        let n = (0.3 / h).round() as usize;
        let eye = DMatrix::<f64>::identity(m, m);
        let lhs = (&eye - &acl * (h / 2.0)).lu();
        let rhs_m = &eye + &acl * (h / 2.0);
        let mut x = DVector::<f64>::zeros(m);
        // rest at 0: plant with integrator, θ0 = 0 → x = 0
        let v = |t: f64| {
            let q = r_eval(&r, t);
            DVector::from_vec(vec![q, 0.0, 0.0, 0.0])
        };
        let mut vk = v(0.0);
        for k in 0..n {
            let vn = v((k + 1) as f64 * h);
            let rhs = &rhs_m * &x + &bcl * ((&vk + &vn) * (h / 2.0));
            x = lhs.solve(&rhs).unwrap();
            vk = vn;
        }
        let theta: f64 = (0..m - 2).map(|j| servo.plant().ss.c[j] * x[j]).sum();
        eprintln!("dense tustin h {h:e} theta(0.3) {theta:.12}");
    }
    let a = servo.run(&r, &Zero, Record::Every(30000), &Never).unwrap();
    eprintln!("exact theta(0.3) {:.12}", a.output[1]);
}

fn r_eval(r: &QuinticMove, t: f64) -> f64 {
    use prp3::servo::Reference;
    r.eval(t)[0]
}

#[test]
fn probe_readings() {
    use prp3::servo::{EcSource as E, InputScaling as I, OutputScaling as O};
    let cfg = preset::config(Controller::FuzzyPi);
    for (inp, out, ec) in [
        (I::Multiply, O::Raw, E::Analytic),
        (I::Multiply, O::Normalised, E::Analytic),
        (I::Divide, O::Raw, E::Analytic),
        (I::Divide, O::Normalised, E::Analytic),
        (I::Multiply, O::Raw, E::Difference),
        (I::Divide, O::Normalised, E::Difference),
    ] {
        let mut c = cfg.clone();
        c.fuzzy.input_scaling = inp;
        c.fuzzy.output_scaling = out;
        c.fuzzy.ec_source = ec;
        let t = std::time::Instant::now();
        let m = simulate_joint(&c, &quintic(0.3), &Never);
        eprintln!(
            "{inp:?} {out:?} {ec:?} {:?}: {:?}",
            t.elapsed(),
            m.map(|m| (
                m.mean_error_deg,
                m.rms_error_deg,
                m.lag_s,
                m.kp_min,
                m.kp_max,
                m.ki_min,
                m.ki_max
            ))
        );
    }
}
