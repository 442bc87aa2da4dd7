//! Criterion: sweep throughput (samples per second) on 1 and 2 threads, for the gate-path
//! study (the sweep machinery's own overhead plus a cheap planner evaluation), the servo
//! study's PI, and its fuzzy PI batched against one by one.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use prp3::interrupt::Never;
use prp3::sweep::gate::GateStudy;
use prp3::sweep::{run, Distribution, Mode, Perturbation, Plan};
use std::hint::black_box;

fn gate_sweep(c: &mut Criterion) {
    let study = GateStudy::new(&["quintic".into(), "septic".into()], &[]).expect("study");
    let plan = Plan::new(
        &study,
        1,
        vec![
            Perturbation {
                parameter: "path.t2".into(),
                distribution: Distribution::Uniform {
                    low: 0.9,
                    high: 1.1,
                },
                mode: Mode::Factor,
            },
            Perturbation {
                parameter: "path.lift".into(),
                distribution: Distribution::Normal { mean: 0.0, sd: 1.0 },
                mode: Mode::Offset,
            },
        ],
    )
    .expect("plan");
    let samples: Vec<u64> = (0..2000).collect();
    let mut group = c.benchmark_group("gate_sweep_2000");
    group.throughput(Throughput::Elements(samples.len() as u64));
    for threads in [1usize, 2] {
        group.bench_with_input(BenchmarkId::new("threads", threads), &threads, |b, &t| {
            b.iter(|| black_box(run(&study, &plan, &samples, t, &Never, &mut |_| true)))
        });
    }
    group.finish();
}

/// One sample of the servo study (PI on joints 1 and 3, the platform error), 1 and 2
/// threads over 8 samples.
fn servo_pi_sweep(c: &mut Criterion) {
    use prp3::sweep::servo::ServoStudy;
    let study = ServoStudy::new(&["pi".into()], &[], &[]).expect("study");
    let plan = Plan::new(&study, 1, vec![]).expect("plan");
    let samples: Vec<u64> = (0..8).collect();
    let mut group = c.benchmark_group("servo_pi_sweep_8");
    group.sample_size(10);
    group.throughput(Throughput::Elements(samples.len() as u64));
    for threads in [1usize, 2] {
        group.bench_with_input(BenchmarkId::new("threads", threads), &threads, |b, &t| {
            b.iter(|| black_box(run(&study, &plan, &samples, t, &Never, &mut |_| true)))
        });
    }
    group.finish();
}

/// The fuzzy PI's servo study on one thread, 8 samples with perturbed plants: grouped
/// into the servo batch (the default) against the same samples evaluated one by one
/// (`Scenario::evaluate`, what the runner did before), same bits.
fn servo_fuzzy_sweep(c: &mut Criterion) {
    use prp3::sweep::servo::ServoStudy;
    use prp3::sweep::Scenario;
    let study = ServoStudy::new(&["fuzzy-pi".into()], &[], &[]).expect("study");
    let plan = Plan::new(
        &study,
        1,
        vec![Perturbation {
            parameter: "plant.gain".into(),
            distribution: Distribution::Uniform {
                low: 0.9,
                high: 1.1,
            },
            mode: Mode::Factor,
        }],
    )
    .expect("plan");
    let samples: Vec<u64> = (0..8).collect();
    let mut group = c.benchmark_group("servo_fuzzy_sweep_8");
    group.sample_size(10);
    group.throughput(Throughput::Elements(samples.len() as u64));
    group.bench_function("batched_1_thread", |b| {
        b.iter(|| black_box(run(&study, &plan, &samples, 1, &Never, &mut |_| true)))
    });
    group.bench_function("one_by_one_1_thread", |b| {
        b.iter(|| {
            for &i in &samples {
                let d = plan.draw(i);
                black_box(study.evaluate(&d.values, d.noise_seed, 0, &Never).ok());
            }
        })
    });
    group.finish();
}

criterion_group!(benches, gate_sweep, servo_pi_sweep, servo_fuzzy_sweep);
criterion_main!(benches);
