//! Criterion: the servo loop. One 0.3 s PI run by the exact closed-loop method (target
//! ≤ 1 ms); one step of the fuzzy-PI cascade on the paper's plant (trapezoidal and
//! sampled methods), per step; 8 and 4 runs advanced together in the batch, per
//! system-step. The ratios to a C loop of the same arithmetic are `benches/c_peer.rs`'s.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use prp3::interrupt::Never;
use prp3::paper::servo as preset;
use prp3::servo::{run_batch, Controller, Method, QuinticMove, Record, Reference, Servo};
use std::hint::black_box;

fn reference(horizon: f64) -> QuinticMove {
    QuinticMove {
        t0: 0.0,
        duration: horizon.max(1e-3),
        from: 0.0,
        to: 100.0 * horizon / 0.3,
        horizon,
    }
}

fn pi_exact_run(c: &mut Criterion) {
    let cfg = preset::config(Controller::Pi);
    let servo = Servo::new(&cfg).expect("preset");
    let r = reference(0.3);
    let mut g = c.benchmark_group("servo");
    g.bench_function("pi_exact_run_0.3s_30000_steps", |b| {
        b.iter(|| black_box(servo.run(&r, &prp3::servo::Zero, Record::Every(1), &Never)))
    });
    g.finish();
}

const STEPS: u64 = 10_000;

fn fuzzy_step(c: &mut Criterion) {
    let cfg = preset::config(Controller::FuzzyPi);
    let sch = cfg.surface.schedule().expect("the paper's surface");
    let mut g = c.benchmark_group("servo_step");
    g.throughput(Throughput::Elements(STEPS));
    for method in [Method::Trapezoidal, Method::Sampled] {
        let mut c = cfg.clone();
        c.method = method;
        (c.step_s, c.discretisation) = preset::method_defaults(method);
        c.duration_s = c.step_s * STEPS as f64;
        let servo = Servo::new(&c).expect("config");
        let r = reference(c.duration_s);
        g.bench_function(format!("fuzzy_pi_{method:?}"), |b| {
            b.iter(|| black_box(servo.run(&r, sch, Record::Every(STEPS as usize), &Never)))
        });
    }
    // Batched: lanes with different gains, per system-step.
    let servos: Vec<Servo> = (0..8)
        .map(|i| {
            let mut c = cfg.clone();
            c.duration_s = c.step_s * STEPS as f64;
            c.speed_kp = 40.0 + i as f64;
            Servo::new(&c).expect("config")
        })
        .collect();
    let r = reference(servos[0].config().duration_s);
    for n in [8, 4] {
        let ss: Vec<&Servo> = servos[..n].iter().collect();
        let refs: Vec<&dyn Reference> = vec![&r; n];
        g.throughput(Throughput::Elements(n as u64 * STEPS));
        g.bench_function(format!("fuzzy_pi_batch{n}_per_system_step"), |b| {
            b.iter(|| {
                black_box(run_batch(
                    &ss,
                    &refs,
                    sch,
                    Record::Every(STEPS as usize),
                    &Never,
                ))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, pi_exact_run, fuzzy_step);
criterion_main!(benches);
