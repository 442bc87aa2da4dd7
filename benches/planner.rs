//! Criterion: sampling the paper's gate path (position, velocity, acceleration; 3 axes).
//! Target ≥ 50 million samples per second on one core.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use prp3::planner::{Motion, Profile};
use std::hint::black_box;

fn gate_path(c: &mut Criterion) {
    let path = prp3::paper::gate_path().expect("paper preset");
    let mut group = c.benchmark_group("gate_path_sample");
    for &n in &[1_000usize, 1_000_000] {
        let t: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 / (n - 1) as f64).collect();
        let (mut p, mut v, mut a) = (vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; 3 * n]);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &t, |b, t| {
            b.iter(|| {
                path.sample_into(black_box(t), &mut p, &mut v, &mut a);
                black_box(&p);
            })
        });
    }
    group.finish();
}

fn quintic(c: &mut Criterion) {
    let m = Motion::new(Profile::Quintic, 610.0, 0.2).expect("valid motion");
    let n = 1_000_000;
    let t: Vec<f64> = (0..n).map(|i| 0.2 * i as f64 / (n - 1) as f64).collect();
    let (mut s, mut v, mut a, mut j) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut group = c.benchmark_group("quintic_sample");
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("1000000", |b| {
        b.iter(|| {
            m.sample_into(black_box(&t), &mut s, &mut v, &mut a, &mut j);
            black_box(&s);
        })
    });
    group.finish();
}

criterion_group!(benches, gate_path, quintic);
criterion_main!(benches);
