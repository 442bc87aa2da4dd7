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
