//! The C peer's shared half: prp3's constants for the paper's preset written for
//! `fuzzy_pi_step.c`, and building and running that file. Used by the bench
//! (`benches/c_peer.rs`, timings) and by the test (`rust/tests/c_peer.rs`, which checks
//! that the C loops do prp3's arithmetic, so the bench compares like with like).

#![allow(dead_code)]

use prp3::paper::servo as preset;
use prp3::servo::lti::discretise;
use prp3::servo::trapezoidal::setup;
use prp3::servo::{
    Controller, Discretisation, Method, QuinticMove, Servo, ServoConfig, SurfaceSpec,
};
use std::path::{Path, PathBuf};
use std::process::Command;

pub const LANES: usize = 8;

pub fn quintic(horizon: f64) -> QuinticMove {
    // The move of `benches/servo.rs`: 100 deg per 0.3 s, over the whole horizon.
    QuinticMove {
        t0: 0.0,
        duration: horizon,
        from: 0.0,
        to: 100.0 * horizon / 0.3,
        horizon,
    }
}

pub fn config(method: Method, lane: usize, steps: u64) -> ServoConfig {
    let mut c = preset::config(Controller::FuzzyPi);
    c.method = method;
    (c.step_s, c.discretisation) = preset::method_defaults(method);
    c.duration_s = c.step_s * steps as f64;
    c.record_step_s = c.duration_s;
    c.speed_kp = 40.0 + lane as f64;
    c
}

/// One lane's constants in the order of the C file's `Lane` struct (all doubles).
pub fn lane_constants(lane: usize, steps: u64) -> Vec<f64> {
    let ct = config(Method::Trapezoidal, lane, steps);
    let servo = Servo::new(&ct).expect("trapezoidal preset");
    let sch = ct.surface.schedule().expect("the paper's surface");
    let st = setup::<6>(&servo, sch, &quintic(ct.duration_s)).expect("setup");
    let g = servo.gains();
    let f = ct.fuzzy;
    let mut v = vec![st.hh, st.d[5], st.cwb, st.cewzp, st.cewb, st.cewz, st.u0];
    for x in [
        &st.ce, &st.cth, &st.cw, &st.cwa, &st.cen, &st.wb, &st.wz, &st.wzp, &st.xs,
    ] {
        v.extend(x.iter().copied());
    }
    for i in 0..6 {
        v.extend((0..6).map(|j| st.nmat[(i, j)]));
    }
    // The sampled method's ZOH plant at its step.
    let cs = config(Method::Sampled, lane, steps);
    let ss = Servo::new(&cs).expect("sampled preset");
    let p = ss.plant();
    let b = nalgebra::DMatrix::from_column_slice(4, 1, p.ss.b.as_slice());
    let d = discretise(&p.ss.a, &b, cs.step_s, Discretisation::Zoh).expect("ZOH");
    for i in 0..4 {
        v.extend((0..4).map(|j| d.phi[(i, j)]));
    }
    v.extend((0..4).map(|i| d.gamma0[(i, 0)] + d.gamma1[(i, 0)]));
    v.extend(p.ss.c.iter().copied());
    v.extend(p.c_w.iter().copied());
    v.extend((p.ss.a.transpose() * &p.c_w).iter().copied());
    v.extend([p.c_w.dot(&p.ss.b), cs.step_s]);
    v.extend([
        g.kpp,
        g.kpi,
        g.kp,
        g.ki,
        f.k_e,
        f.k_ec,
        f.k_up / f.output_range,
        f.k_ui / f.output_range,
        f.input_range,
        ct.step_s,
    ]);
    assert_eq!(v.len(), 141, "the C struct Lane has 141 doubles");
    v
}

pub fn write_constants(path: &Path, steps: u64) {
    let mut v: Vec<f64> = (0..LANES).flat_map(|l| lane_constants(l, steps)).collect();
    let (ht, hs) = (
        config(Method::Trapezoidal, 0, steps).duration_s,
        config(Method::Sampled, 0, steps).duration_s,
    );
    for h in [ht, hs] {
        let m = quintic(h);
        v.extend([m.from, m.to, m.duration]);
    }
    let spec = preset::paper_surface(false, false).expect("the paper's surface");
    let SurfaceSpec::Surface { table: s, .. } = spec else {
        panic!("the preset's schedule is a lookup surface");
    };
    let (nx, ny, n_out) = s.shape();
    assert_eq!(n_out, 2);
    let ([x0, x1], [y0, y1]) = (s.x_range(), s.y_range());
    v.extend([
        nx as f64,
        ny as f64,
        x0,
        y0,
        (nx - 1) as f64 / (x1 - x0),
        (ny - 1) as f64 / (y1 - y0),
    ]);
    v.extend(s.values().iter().copied());
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(path, bytes).expect("write constants");
}

/// The bench's three builds: the flags, the same preferring 512-bit vectors,
/// and the same without fused multiply-adds (prp3's arithmetic rule).
pub const BUILDS: [(&str, &[&str]); 3] = [
    ("gcc -O3 -march=native", &["-O3", "-march=native"]),
    (
        "… -mprefer-vector-width=512",
        &["-O3", "-march=native", "-mprefer-vector-width=512"],
    ),
    (
        "… -ffp-contract=off",
        &["-O3", "-march=native", "-ffp-contract=off"],
    ),
];

/// The same loop through LLVM (clang), when it is installed: with and without fused
/// multiply-adds. Why: prp3 is compiled by LLVM, so these tell a gap that is the
/// compiler's from one that is the code's.
pub const CLANG_BUILDS: [(&str, &[&str]); 2] = [
    ("clang -O3 -march=native", &["-O3", "-march=native"]),
    (
        "clang … -ffp-contract=off",
        &["-O3", "-march=native", "-ffp-contract=off"],
    ),
];

/// Build `fuzzy_pi_step.c` with `compiler` once per flag set into `dir`; the error says
/// which build failed and why.
pub fn compile(dir: &Path, compiler: &str, builds: &[&[&str]]) -> Result<Vec<PathBuf>, String> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/c/fuzzy_pi_step.c");
    let mut out = vec![];
    for (i, flags) in builds.iter().enumerate() {
        // One name per compiler and build, so two compilers' builds can share `dir`.
        let tag: String = compiler
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        let exe = dir.join(format!("fuzzy_pi_step_{tag}_{i}"));
        let res = Command::new(compiler)
            .args(*flags)
            .arg("-o")
            .arg(&exe)
            .arg(&src)
            .arg("-lm")
            .output();
        match res {
            Ok(o) if o.status.success() => out.push(exe),
            Ok(o) => {
                return Err(format!(
                    "{compiler} {} failed: {}",
                    flags.join(" "),
                    String::from_utf8_lossy(&o.stderr)
                ))
            }
            Err(e) => return Err(format!("{compiler} could not start: {e}")),
        }
    }
    Ok(out)
}

/// One line of the C program: a loop's name, its best ns a step (a system-step for the
/// lane loops), and the final angles of lane 0 and of the last lane.
pub struct Row {
    pub name: String,
    pub ns: f64,
    pub theta: f64,
    pub theta_last: f64,
}

/// Run one build of the C program: every loop `reps` times for `steps` steps.
pub fn run_c(exe: &Path, constants: &Path, steps: u64, reps: u32) -> Vec<Row> {
    let out = Command::new(exe)
        .arg(constants)
        .arg(steps.to_string())
        .arg(steps.to_string())
        .arg(reps.to_string())
        .output()
        .expect("run the C loop");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            let num = |i: usize| f[i].parse::<f64>().expect("a number");
            Row {
                name: f[0].to_string(),
                ns: num(1),
                theta: num(2),
                theta_last: num(3),
            }
        })
        .collect()
}
