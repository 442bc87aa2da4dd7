//! The paper's fuzzy-PI loop leaves its smooth trajectory in mid-move and settles into a
//! limit cycle at the inner speed loop's frequency (≈ 97 kHz), with K_P swinging over
//! its whole range every period. These tests pin that behaviour down and check the
//! trapezoidal run through it against an independent integrator of the same ODE.
//!
//! Why it matters: a stiff solver with steps much longer than the inner period (SciPy's
//! and python-control's Radau at any rtol) damps the growing oscillation away and follows
//! the unstable smooth trajectory instead, 1.5·10⁻⁵ deg from the resolved solution.

use prp3::interrupt::Never;
use prp3::paper::servo as preset;
use prp3::servo::{Controller, QuinticMove, Record, Reference, Servo};

const MOVE: QuinticMove = QuinticMove {
    t0: 0.05,
    duration: 0.2,
    from: 0.0,
    to: 100.0,
    horizon: 0.3,
};

/// Classical RK4 of the continuous fuzzy-PI loop, written from the model's equations
/// (servo::model's signal list), not from the trapezoidal stepper: X = [x, ∫ε, ∫e],
/// x' = A x + B u, u = K_P(E, EC) e + K_I(E, EC) ∫e, ec = de/dt exactly (C_w B = 0).
/// Returns θ at every `every`-th step from the move's start, where the loop is at rest.
fn rk4_angles(h: f64, every: usize) -> Vec<(f64, f64)> {
    let c = preset::config(Controller::FuzzyPi);
    let servo = Servo::new(&c).unwrap();
    let p = servo.plant();
    assert_eq!(p.order(), 4);
    let a = &p.ss.a;
    let (b, cth, cw) = (&p.ss.b, &p.ss.c, &p.c_w);
    let cwa = a.transpose() * cw;
    assert_eq!(cw.dot(b), 0.0, "ec needs u only through C_w B");
    let g = servo.gains();
    let f = &c.fuzzy;
    let schedule = c.surface.schedule().unwrap();
    let rhs = |t: f64, x: &[f64; 6]| -> [f64; 6] {
        let [r, rd, _] = MOVE.eval(t);
        let dot = |v: &nalgebra::DVector<f64>| (0..4).map(|j| v[j] * x[j]).sum::<f64>();
        let (th, w, wd) = (dot(cth), dot(cw), dot(&cwa));
        let e = g.kpp * (r - th) + g.kpi * x[4] - w;
        let ec = g.kpp * (rd - w) + g.kpi * (r - th) - wd;
        let range = f.input_range;
        let (up, ui) = schedule.outputs(
            (f.k_e * e).clamp(-range, range),
            (f.k_ec * ec).clamp(-range, range),
        );
        let kp = g.kp + f.k_up * up / f.output_range;
        let ki = g.ki + f.k_ui * ui / f.output_range;
        let u = kp * e + ki * x[5];
        let mut d = [0.0; 6];
        for i in 0..4 {
            d[i] = (0..4).map(|j| a[(i, j)] * x[j]).sum::<f64>() + b[i] * u;
        }
        d[4] = r - th;
        d[5] = e;
        d
    };
    let axpy = |x: &[f64; 6], s: f64, k: &[f64; 6]| -> [f64; 6] {
        std::array::from_fn(|i| x[i] + s * k[i])
    };
    let steps = ((MOVE.horizon - MOVE.t0) / h).round() as usize;
    let mut x = [0.0; 6];
    let mut out = Vec::new();
    for k in 0..=steps {
        let t = MOVE.t0 + k as f64 * h;
        if k % every == 0 {
            out.push((t, (0..4).map(|j| cth[j] * x[j]).sum::<f64>()));
        }
        let k1 = rhs(t, &x);
        let k2 = rhs(t + h / 2.0, &axpy(&x, h / 2.0, &k1));
        let k3 = rhs(t + h / 2.0, &axpy(&x, h / 2.0, &k2));
        let k4 = rhs(t + h, &axpy(&x, h, &k3));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
    }
    out
}

/// The preset's trapezoidal run on the recorded times.
fn trapezoidal(times: &[f64]) -> prp3::servo::Response {
    let c = preset::config(Controller::FuzzyPi);
    let servo = Servo::new(&c).unwrap();
    servo
        .run(
            &MOVE,
            c.surface.schedule().unwrap(),
            Record::Times(times),
            &Never,
        )
        .unwrap()
}

/// Through the limit cycle, the preset run (2·10⁻⁷ s) stays within 2·10⁻⁸ of the stroke
/// (2·10⁻⁶ deg) of RK4 at 4·10⁻⁸ s (measured 1.0·10⁻⁶; RK4 itself moves 3·10⁻⁷ deg
/// from 4·10⁻⁸ to 2·10⁻⁸ s). The smooth trajectory is 1.5·10⁻⁵ deg away, so a method
/// that damped the cycle would fail here.
#[test]
fn an_independent_rk4_agrees_with_the_trapezoidal_run_through_the_limit_cycle() {
    let rk = rk4_angles(4e-8, 2500);
    let times: Vec<f64> = rk.iter().map(|&(t, _)| t).collect();
    let tr = trapezoidal(&times);
    let d = rk
        .iter()
        .zip(&tr.output)
        .fold(0.0f64, |m, (&(_, a), b)| m.max((a - b).abs()));
    eprintln!("max |θ_rk4 − θ_trapezoidal| = {d:e} deg");
    assert!(d <= 2e-6, "max |θ_rk4 − θ_trapezoidal| = {d:e} deg");
}

/// K_P moves smoothly until ≈ 0.11 s, then the speed error's fast oscillation grows
/// (EC = K_ec·ec saturates: ec ≈ ω·e at ω ≈ 6·10⁵ rad/s) and K_P reverses between its
/// bounds twice per inner period, for the rest of the move. Every frozen gain in those
/// bounds is stable; the cycle comes from the gains' dependence on ec.
#[test]
fn the_fuzzy_loop_falls_into_a_gain_limit_cycle_in_mid_move() {
    let c = preset::config(Controller::FuzzyPi);
    let servo = Servo::new(&c).unwrap();
    assert!(
        servo
            .stability(c.surface.schedule().unwrap())
            .unwrap()
            .stable
    );
    // 10 samples per inner period (≈ 1.03·10⁻⁵ s), on the 2·10⁻⁷ s step grid.
    let times: Vec<f64> = (0..=250_000).map(|i| 0.05 + i as f64 * 1e-6).collect();
    let r = trapezoidal(&times);
    let [bp, _] = c.surface.schedule().unwrap().output_bounds();
    let scale = c.fuzzy.k_up / c.fuzzy.output_range;
    let (lo, hi) = (c.speed_kp + scale * bp[0], c.speed_kp + scale * bp[1]);
    // Swings of K_P between its bottom and top quarters (a Schmitt trigger, so a gain
    // that merely wanders near a threshold is not counted), and when the first one is.
    let (low, high) = (lo + 0.25 * (hi - lo), hi - 0.25 * (hi - lo));
    let mut state = 0i8;
    let mut swings = 0usize;
    let mut onset = None;
    for (&t, &k) in r.t.iter().zip(&r.kp) {
        let now = if k < low {
            -1
        } else if k > high {
            1
        } else {
            state
        };
        if now != state && state != 0 {
            swings += 1;
            onset.get_or_insert(t);
        }
        state = now;
    }
    let onset = onset.expect("K_P never chatters");
    eprintln!("first swing at {onset} s, {swings} swings");
    // The run counts the same swings at every step, against the same quarters; sampling
    // every 10⁻⁶ s misses at most a few, and the first falls within a sample.
    let first = r.kp_first_swing_s.expect("the run counted no swing");
    eprintln!("the run counted {} from {first} s", r.kp_swings);
    assert!(r.kp_swings >= swings as u64 && (r.kp_swings - swings as u64) * 100 <= r.kp_swings);
    assert!(first <= onset && onset - first <= 1e-6 + 1e-12);
    // Counted in the run, the swings do not depend on what is recorded.
    let coarse: Vec<f64> = (0..=250).map(|i| 0.05 + i as f64 * 1e-3).collect();
    let rc = trapezoidal(&coarse);
    assert_eq!(
        (rc.kp_swings, rc.kp_first_swing_s),
        (r.kp_swings, r.kp_first_swing_s)
    );
    assert!((0.11..0.135).contains(&onset), "onset at {onset} s");
    // Two swings per inner period from the onset to the end of the move at 0.25 s.
    let expected = 2.0 * (0.25 - onset) / 1.03e-5;
    assert!(
        swings as f64 > 0.5 * expected,
        "{swings} swings, ≈ {expected:.0} expected"
    );
    let late = |t: f64| t > 0.14 && t < 0.24;
    let (kmin, kmax) =
        r.t.iter()
            .zip(&r.kp)
            .filter(|(t, _)| late(**t))
            .fold((f64::MAX, f64::MIN), |(a, b), (_, k)| {
                (a.min(*k), b.max(*k))
            });
    // The cycle saturates EC while E stays near 0: K_P reaches its values at (0, ±6).
    let range = c.fuzzy.input_range;
    let at = |ec: f64| c.speed_kp + scale * c.surface.schedule().unwrap().outputs(0.0, ec).0;
    let (a, b) = (at(-range), at(range));
    let (edge_lo, edge_hi) = (a.min(b), a.max(b));
    let tol = 0.01 * (hi - lo);
    assert!(
        (kmin - edge_lo).abs() < tol && (kmax - edge_hi).abs() < tol,
        "K_P in [{kmin}, {kmax}] after 0.14 s; at E = 0, EC = ±{range}: [{edge_lo}, {edge_hi}]"
    );
    // Before the onset the gains are smooth: no step-to-step change beyond 1 % of the range.
    let early =
        r.t.windows(2)
            .zip(r.kp.windows(2))
            .filter(|(t, _)| t[1] < 0.1)
            .fold(0.0f64, |m, (_, k)| m.max((k[1] - k[0]).abs()));
    assert!(
        early < 0.01 * (hi - lo),
        "K_P steps by {early} before 0.1 s"
    );
}
