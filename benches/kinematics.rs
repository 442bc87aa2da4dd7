//! Criterion: kinematics of the paper's robot on one core. Targets: inverse kinematics
//! ≥ 50 M poses/s; q, q̇, q̈ together ≥ 15 M samples/s.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use prp3::kinematics::{Kinematics, LegReference};
use std::hint::black_box;

const N: usize = 1_000_000;

/// The paper's gate path sampled at N times: poses, velocities, accelerations (N×3).
fn samples() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let path = prp3::paper::gate_path().expect("paper preset");
    let t: Vec<f64> = (0..N).map(|i| 0.3 * i as f64 / (N - 1) as f64).collect();
    let (mut p, mut v, mut a) = (vec![0.0; 3 * N], vec![0.0; 3 * N], vec![0.0; 3 * N]);
    path.sample_into(&t, &mut p, &mut v, &mut a);
    (p, v, a)
}

fn spatial(c: &mut Criterion) {
    let robot = prp3::paper::robot().expect("paper robot");
    let (p, v, a) = samples();
    let (mut q, mut qd, mut qdd) = (vec![0.0; 3 * N], vec![0.0; 3 * N], vec![0.0; 3 * N]);
    let mut g = c.benchmark_group("spatial");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("inverse_rows/1000000", |b| {
        b.iter(|| {
            robot
                .inverse_rows(black_box(&p), &mut q)
                .expect("reachable");
            black_box(&q);
        })
    });
    g.bench_function("joint_rates_rows/1000000", |b| {
        b.iter(|| {
            robot
                .joint_rates_rows(None, black_box(&p), &v, &a, &mut q, &mut qd, &mut qdd)
                .expect("reachable");
            black_box(&qdd);
        })
    });
    g.bench_function("inverse_single/1000000", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for row in p.chunks_exact(3) {
                let qi = robot
                    .inverse(black_box([row[0], row[1], row[2]]))
                    .expect("reachable");
                acc += qi[0];
            }
            black_box(acc)
        })
    });
    g.bench_function("forward/1000000", |b| {
        robot.inverse_rows(&p, &mut q).expect("reachable");
        b.iter(|| {
            let mut acc = 0.0;
            for row in q.chunks_exact(3) {
                let x = robot
                    .forward(black_box([row[0], row[1], row[2]]))
                    .expect("assembles");
                acc += x[0];
            }
            black_box(acc)
        })
    });
    g.finish();

    // The servo loop's per-step call: one leg's q, q̇, q̈ at a time t (path + kinematics).
    let path = prp3::paper::gate_path().expect("paper preset");
    let leg = LegReference::new(path, &robot, 3).expect("leg 3");
    let mut g = c.benchmark_group("leg_reference");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("joint/1000000", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for i in 0..N {
                let s = leg
                    .joint(black_box(0.3 * i as f64 / N as f64))
                    .expect("reachable");
                acc += s.q_ddot;
            }
            black_box(acc)
        })
    });
    g.finish();
}

fn planar(c: &mut Criterion) {
    let robot = prp3::paper::planar_robot().expect("planar preset");
    let n = 100_000;
    let p: Vec<f64> = (0..n)
        .flat_map(|i| {
            let s = i as f64 / n as f64;
            [50.0 * s, -30.0 * s, 20.0 * s]
        })
        .collect();
    let mut q = vec![0.0; 3 * n];
    let mut g = c.benchmark_group("planar");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("inverse_rows/100000", |b| {
        b.iter(|| {
            robot
                .inverse_rows(black_box(&p), &mut q)
                .expect("reachable");
            black_box(&q);
        })
    });
    g.finish();
}

criterion_group!(benches, spatial, planar);
criterion_main!(benches);
