//! Criterion: the paper's fuzzy system (both outputs per evaluation). Targets, one core:
//! exact Mamdani ≥ 1 million evaluations/s; lookup surface ≥ 100 million/s.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use prp3::fuzzy::{Interpolation, Resolution, Surface, Workspace};
use prp3::interrupt::Never;
use prp3::paper::fuzzy::{fis, Variant};
use std::hint::black_box;

fn points(n: usize) -> Vec<[f64; 2]> {
    // A fixed low-discrepancy spread over [−6, 6]² (no RNG dependency).
    (0..n)
        .map(|i| {
            let a = (i as f64 * 0.754_877_666_246_692_7).fract();
            let b = (i as f64 * 0.569_840_290_998_053_2).fract();
            [-6.0 + 12.0 * a, -6.0 + 12.0 * b]
        })
        .collect()
}

fn exact(c: &mut Criterion) {
    let f = fis(Variant::AsPrinted).expect("paper preset");
    let xs = points(1000);
    let mut g = c.benchmark_group("paper_fis");
    g.throughput(Throughput::Elements(xs.len() as u64));
    for (name, sys) in [
        ("exact", f.clone()),
        (
            "points_101",
            f.with_resolution(Resolution::Points(101)).unwrap(),
        ),
        (
            "points_1001",
            f.with_resolution(Resolution::Points(1001)).unwrap(),
        ),
    ] {
        let mut ws = Workspace::new(&sys);
        let mut out = [0.0; 2];
        g.bench_function(name, |b| {
            b.iter(|| {
                for x in &xs {
                    sys.evaluate_with(&mut ws, black_box(x), &mut out).unwrap();
                    black_box(&out);
                }
            })
        });
    }
    g.finish();
}

fn lookup(c: &mut Criterion) {
    let f = fis(Variant::AsPrinted).expect("paper preset");
    let xs = points(100_000);
    // The servo loop's access pattern: successive (E, EC) move little between updates, so
    // the table rows it reads stay in cache. A smooth Lissajous path over the universes.
    let path: Vec<[f64; 2]> = (0..100_000)
        .map(|i| {
            let t = i as f64 * 1e-4;
            [6.0 * (7.0 * t).sin(), 6.0 * (11.0 * t).cos()]
        })
        .collect();
    // The table alone (no error survey): the lookup's speed does not depend on it. Each
    // is tabulated when the first bench that reads it runs (criterion calls a bench's
    // closure only when its filter matches), so a filtered run does not pay for the rest.
    let table = |n: usize, m: Interpolation| {
        let f = &f;
        let cell = std::cell::OnceCell::new();
        move || -> Surface {
            cell.get_or_init(|| Surface::tabulate(f, n, n, m, &Never).unwrap())
                .clone()
        }
    };
    let side = prp3::fuzzy::DEFAULT_SURFACE_SIDE;
    let default = table(side, Interpolation::Bilinear);
    let s301 = table(301, Interpolation::Bilinear);
    let c301 = table(301, Interpolation::Bicubic);
    let mut g = c.benchmark_group("paper_surface");
    g.throughput(Throughput::Elements(xs.len() as u64));
    // One point at a time (`Surface::eval`, both outputs).
    for (name, s, pts) in [
        ("bilinear_default", &default, &xs),
        ("bilinear_301", &s301, &xs),
        ("bicubic_301", &c301, &xs),
        ("bilinear_default_smooth_path", &default, &path),
    ] {
        g.bench_function(name, |b| {
            let s = s();
            b.iter(|| {
                let mut acc = 0.0;
                for x in pts {
                    let [p, i] = s.eval(black_box(x[0]), black_box(x[1]));
                    acc += p + i;
                }
                black_box(acc)
            })
        });
    }
    // Arrays of points (`Surface::eval_batch`, both outputs interleaved).
    for (name, s, pts) in [
        ("bilinear_default_batch", &default, &xs),
        ("bilinear_301_batch", &s301, &xs),
        ("bilinear_default_smooth_path_batch", &default, &path),
        ("bilinear_301_smooth_path_batch", &s301, &path),
    ] {
        let (px, py): (Vec<f64>, Vec<f64>) = pts.iter().map(|p| (p[0], p[1])).unzip();
        let mut out = vec![0.0; 2 * px.len()];
        g.bench_function(name, |b| {
            let s = s();
            b.iter(|| {
                s.eval_batch(black_box(&px), black_box(&py), &mut out)
                    .unwrap();
                black_box(&out);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, exact, lookup);
criterion_main!(benches);
