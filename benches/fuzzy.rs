//! Criterion: the paper's fuzzy system (both outputs per evaluation). Targets, one core:
//! exact Mamdani ≥ 1 million evaluations/s; lookup surface ≥ 100 million/s. And a
//! MATLAB-style system of bell output sets (exact centroid, ≥ 100 k evaluations/s), with
//! whole and fractional bell exponents side by side (`mf.rs`'s `bell_power`).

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
        evaluations(&mut g, name, &sys, &xs);
    }
    g.finish();
}

/// One bench: `sys` evaluated at every point of `xs`, one at a time.
fn evaluations(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    sys: &prp3::fuzzy::Fis,
    xs: &[[f64; 2]],
) {
    let mut ws = Workspace::new(sys);
    let mut out = vec![0.0; sys.n_outputs()];
    g.bench_function(name, |b| {
        b.iter(|| {
            for x in xs {
                sys.evaluate_with(&mut ws, black_box(x), &mut out).unwrap();
                black_box(&out);
            }
        })
    });
}

/// 7 × 7 gaussian input sets on [−6, 6], 7 bell output sets `[10 b c]` on [−60, 60], the
/// paper's 49-rule diagonal table (the Python bench's "gaussmf in, gbellmf out").
fn bell_system(b: f64) -> prp3::fuzzy::Fis {
    let sets = |name: &str, lo: f64, hi: f64, mf: &dyn Fn(f64, f64) -> String| {
        let w = (hi - lo) / 6.0;
        let mut v = format!("Name='{name}'\nRange=[{lo} {hi}]\nNumMFs=7\n");
        for k in 0..7 {
            let c = lo + w * k as f64;
            v += &format!("MF{}='S{k}':{}\n", k + 1, mf(w, c));
        }
        v
    };
    let gauss = |w: f64, c: f64| format!("'gaussmf',[{} {c}]", w / 2.3548 * 2.0);
    let bell = |w: f64, c: f64| format!("'gbellmf',[{} {b} {c}]", w / 2.0);
    let mut text = String::from(
        "[System]\nName='bells'\nType='mamdani'\nNumInputs=2\nNumOutputs=1\nNumRules=49\n\
         AndMethod='min'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\n\
         DefuzzMethod='centroid'\n\n[Input1]\n",
    );
    text += &sets("e", -6.0, 6.0, &gauss);
    text += "\n[Input2]\n";
    text += &sets("de", -6.0, 6.0, &gauss);
    text += "\n[Output1]\n";
    text += &sets("u", -60.0, 60.0, &bell);
    text += "\n[Rules]\n";
    for r in 0..7 {
        for c in 0..7 {
            text += &format!("{} {}, {} (1) : 1\n", c + 1, r + 1, (r + c) / 2 + 1);
        }
    }
    prp3::fuzzy::fisfile::read(&text).expect("bell system")
}

fn bells(c: &mut Criterion) {
    let xs = points(1000);
    let mut g = c.benchmark_group("bell_fis");
    g.throughput(Throughput::Elements(xs.len() as u64));
    // b = 2: t⁴ by squaring; b = 2 + 1e-9: the same sets to 1e-8, through powf.
    for (name, b) in [("exact_b2", 2.0), ("exact_b2_fractional", 2.0 + 1e-9)] {
        evaluations(&mut g, name, &bell_system(b), &xs);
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

criterion_group!(benches, exact, bells, lookup);
criterion_main!(benches);
