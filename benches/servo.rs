//! Criterion: the servo loop. One 0.3 s PI run by the exact closed-loop method (target
//! ≤ 1 ms); one step of the fuzzy-PI cascade on the paper's plant (trapezoidal method,
//! and the sampled method), per step; 8 samples advanced together (structure of arrays),
//! per system-step; and a hand-written tight loop of the same trapezoidal arithmetic for
//! the ratio. Run on an idle machine: the figures are per step, a few dozen ns.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use prp3::interrupt::Never;
use prp3::paper::servo as preset;
use prp3::servo::trapezoid::setup;
use prp3::servo::{
    simulate_batch, Controller, GainSchedule, Method, QuinticMove, Record, Reference, Servo,
};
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
    let sch = cfg.surface.schedule();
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
    // Batched: 8 lanes with different gains, per system-step.
    let mut configs = vec![];
    for i in 0..8 {
        let mut c = cfg.clone();
        c.duration_s = c.step_s * STEPS as f64;
        c.record_step_s = c.duration_s;
        c.speed_kp = 40.0 + i as f64;
        configs.push(c);
    }
    let r = reference(configs[0].duration_s);
    g.throughput(Throughput::Elements(8 * STEPS));
    g.bench_function("fuzzy_pi_batch8_per_system_step", |b| {
        b.iter(|| black_box(simulate_batch(&configs, &r, sch, &Never)))
    });
    // Four configurations take the 4-lane batch.
    g.throughput(Throughput::Elements(4 * STEPS));
    g.bench_function("fuzzy_pi_batch4_per_system_step", |b| {
        b.iter(|| black_box(simulate_batch(&configs[..4], &r, sch, &Never)))
    });
    g.throughput(Throughput::Elements(STEPS));
    g.bench_function("tight_loop_same_arithmetic", |b| {
        let servo = Servo::new(&configs[0]).expect("config");
        b.iter(|| black_box(tight_loop(&servo, sch, &r)))
    });
    g.finish();
}

/// The trapezoidal fuzzy-PI step written out on plain arrays: the same arithmetic as
/// the library's kernel (outputs, analytic ec, lookup, the two-scalar step) without
/// recording, checks or generic plumbing.
fn tight_loop(servo: &Servo, sch: &dyn GainSchedule, r: &QuinticMove) -> f64 {
    const M: usize = 6;
    let st = setup::<4, M>(servo, sch, r).expect("setup");
    let c = servo.config();
    let g = servo.gains();
    let f = c.fuzzy;
    let (hh, iz, dz) = (st.hh, st.iz, st.d[st.iz]);
    let n: [[f64; M]; M] = std::array::from_fn(|i| std::array::from_fn(|j| st.nmat[(i, j)]));
    let v = |x: &nalgebra::SVector<f64, M>| -> [f64; M] { std::array::from_fn(|i| x[i]) };
    let (ce, cth, cw, cwa, cen, wb, wz, wzp) = (
        v(&st.ce),
        v(&st.cth),
        v(&st.cw),
        v(&st.cwa),
        v(&st.cen),
        v(&st.wb),
        v(&st.wz),
        v(&st.wzp),
    );
    let mut x = v(&st.xs);
    let mut uprev = st.u0;
    let h = c.step_s;
    let mut q = r.eval(0.0);
    for k in 0..STEPS {
        let t = k as f64 * h;
        let (mut th, mut w, mut cex, mut wd, mut cenx) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..M {
            th += cth[i] * x[i];
            w += cw[i] * x[i];
            cex += ce[i] * x[i];
            wd += cwa[i] * x[i];
            cenx += cen[i] * x[i];
        }
        let rr = q[0];
        let s_in = g.kpp * rr;
        let e = cex + s_in;
        let ec = g.kpp * (q[1] - w) + g.kpi * (rr - th) - (wd + st.cwb * uprev);
        let (up, ui) = sch.outputs((e * f.k_e).clamp(-6.0, 6.0), (ec * f.k_ec).clamp(-6.0, 6.0));
        let kp = g.kp + (f.k_up / 60.0) * up;
        let ki = g.ki + (f.k_ui / 60.0) * ui;
        uprev = kp * e + ki * dz * x[iz];
        let qn = r.eval(t + h);
        let ss = s_in + g.kpp * qn[0];
        let hg = hh * (rr + qn[0]);
        let mut y0 = [0.0; M];
        for i in 0..M {
            let mut acc = wzp[i] * hg;
            for j in 0..M {
                acc += n[i][j] * x[j];
            }
            y0[i] = acc;
        }
        let cey0 = cenx + st.cewzp * hg;
        let dk = ki * dz;
        let a = hh * (kp * cex + dk * x[iz] + kp * ss);
        let b = hh * ss;
        let qwb = kp * st.cewb + dk * wb[iz];
        let qy = kp * cey0 + dk * y0[iz] + qwb * a + (kp * st.cewz + dk * wz[iz]) * b;
        let t1 = a + hh * qy / (1.0 - hh * qwb);
        for i in 0..M {
            x[i] = y0[i] + wb[i] * t1 + wz[i] * b;
        }
        q = qn;
    }
    x[0]
}

criterion_group!(benches, pi_exact_run, fuzzy_step);
criterion_main!(benches);
