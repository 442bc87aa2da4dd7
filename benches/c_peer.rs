//! prp3's fuzzy-PI step against the same loop in C, same machine, same run.
//!
//! The per-step targets come from a hand-written C loop (gcc -O3 -march=native)
//! on another machine. This bench writes prp3's constants for the paper's preset (eight
//! lanes with K_P0 = 40 … 47, as `benches/servo.rs`), compiles `benches/c/fuzzy_pi_step.c`
//! three ways with gcc and, when clang is installed, two ways with clang (LLVM, prp3's
//! own back end), and alternates rounds of the C loops and of prp3's runs so that both
//! see the same clock. It prints the best ns a step of each, their ratio, and how far the
//! final angles of the two are apart (the C loops are checked to do prp3's arithmetic).
//!
//! `cargo bench --bench c_peer` (needs gcc; prints why and stops without it).
//! Options after `--`: `--rounds R` (default 5), `--steps S` trapezoidal steps a run
//! (default 100 000; the sampled loop runs the same count). A `cargo bench` filter that
//! `c_peer` does not contain skips it.

use prp3::interrupt::Never;
use prp3::paper::servo as preset;
use prp3::servo::{run_batch, Method, Record, Reference, Servo, ServoConfig};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

#[path = "c/peer.rs"]
mod peer;
use peer::{compile, config, quintic, run_c, write_constants, BUILDS, CLANG_BUILDS, LANES};

fn best<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut t_best = f64::INFINITY;
    let mut last = None;
    for _ in 0..reps {
        let t = Instant::now();
        let r = f();
        t_best = t_best.min(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    (t_best, last.expect("reps > 0"))
}

/// `c` with options set that change nothing (an infinite saturation limit, a load
/// after the run), so the run takes their branches (same bits).
fn general(mut c: ServoConfig) -> ServoConfig {
    c.saturation = Some(f64::INFINITY);
    c.load = Some(0.0);
    c.load_time_s = 2.0 * c.duration_s;
    c
}

/// One row of prp3's: a loop's name, ns a step (a system-step for the batch), final angle,
/// and ns a step of the loop with every option compiled in (single runs).
type Row = (String, f64, f64, Option<f64>);

/// prp3's runs: the trapezoidal single run, the 8-lane batch, the sampled single run.
fn run_prp3(steps: u64) -> Vec<Row> {
    let mut rows = vec![];
    let rec = Record::Every(steps as usize);
    let last = |o: &[f64]| *o.last().expect("recorded");
    // One single run of `method`, lean and general alternated.
    let single = |method: Method| -> Row {
        let c = config(method, 0, steps);
        let r = quintic(c.duration_s);
        let sch = c.surface.schedule().expect("the paper's surface");
        let (lean, full) = (
            Servo::new(&c).expect("config"),
            Servo::new(&general(c.clone())).expect("config"),
        );
        let (mut t, mut tg, mut th) = (f64::INFINITY, f64::INFINITY, f64::NAN);
        for _ in 0..3 {
            let (a, resp) = best(1, || lean.run(&r, sch, rec, &Never).expect("run"));
            let (b, _) = best(1, || full.run(&r, sch, rec, &Never).expect("run"));
            (t, tg, th) = (t.min(a), tg.min(b), last(&resp.output));
        }
        let name = match method {
            Method::Sampled => "sampled",
            _ => "trapezoidal",
        };
        let per = |x: f64| x * 1e9 / steps as f64;
        (name.into(), per(t), th, Some(per(tg)))
    };
    rows.push(single(Method::Trapezoidal));
    let ct = config(Method::Trapezoidal, 0, steps);
    let sch = ct.surface.schedule().expect("the paper's surface");
    let r = quintic(ct.duration_s);
    let servos: Vec<Servo> = (0..LANES)
        .map(|l| Servo::new(&config(Method::Trapezoidal, l, steps)).expect("config"))
        .collect();
    let ss: Vec<&Servo> = servos.iter().collect();
    let refs: Vec<&dyn Reference> = vec![&r; LANES];
    let (t, resp) = best(3, || {
        run_batch(&ss, &refs, sch, rec, &Never).expect("batch")
    });
    rows.push((
        "trapezoidal_lanes8".into(),
        t * 1e9 / (steps * LANES as u64) as f64,
        last(&resp[0].output),
        None,
    ));
    rows.push(single(Method::Sampled));
    rows
}

/// The value after `name` on the command line, `default` without it; a value that is not
/// a whole number from `min` up stops the bench with a message naming the option.
fn arg(name: &str, default: u64, min: u64) -> u64 {
    let a: Vec<String> = std::env::args().collect();
    let Some(i) = a.iter().position(|s| s == name) else {
        return default;
    };
    match a.get(i + 1).and_then(|s| s.parse::<u64>().ok()) {
        Some(v) if v >= min => v,
        _ => {
            eprintln!(
                "c_peer: {name} takes a whole number >= {min}, got {:?}",
                a.get(i + 1)
            );
            std::process::exit(2);
        }
    }
}

/// Whether `cargo bench` was given a filter this bench does not match (criterion's rule:
/// a filter is a substring of the bench's name), so `cargo bench --bench servo fuzzy`-style
/// runs of the other benches do not pay for this one.
fn filtered_out() -> bool {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let mut filters = vec![];
    let mut i = 0;
    while i < a.len() {
        match a[i].as_str() {
            "--rounds" | "--steps" => i += 1,
            s if s.starts_with('-') => {}
            s => filters.push(s.to_string()),
        }
        i += 1;
    }
    !filters.is_empty() && !filters.iter().any(|f| "c_peer".contains(f.as_str()))
}

fn main() {
    if filtered_out() {
        return;
    }
    let rounds = arg("--rounds", 5, 1) as usize;
    let steps = arg("--steps", 100_000, 1_000);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("c_peer");
    std::fs::create_dir_all(&dir).expect("bench directory");
    let constants = dir.join("constants.bin");
    write_constants(&constants, steps);
    let flags: Vec<&[&str]> = BUILDS.iter().map(|b| b.1).collect();
    let mut exes = match compile(&dir, "gcc", &flags) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("c_peer: {e}; stopping");
            return;
        }
    };
    let clang_flags: Vec<&[&str]> = CLANG_BUILDS.iter().map(|b| b.1).collect();
    let clang = match compile(&dir, "clang", &clang_flags) {
        Ok(e) => {
            exes.extend(e);
            true
        }
        Err(e) => {
            eprintln!("c_peer: {e}; the clang columns stay empty");
            false
        }
    };
    // Per loop: the best C ns of each build and the first build's final angle; prp3's.
    let names = [
        "trapezoidal",
        "trapezoidal_lanes8",
        "sampled",
        "sampled_lanes8",
    ];
    let n = names.len();
    let mut res = Results {
        c_ns: vec![[f64::INFINITY; BUILDS.len() + CLANG_BUILDS.len()]; n],
        c_theta: vec![f64::NAN; n],
        p_ns: vec![f64::INFINITY; n],
        p_theta: vec![f64::NAN; n],
        p_general: vec![f64::INFINITY; n],
        by_round: vec![vec![]; n],
    };
    let idx = |n: &str| names.iter().position(|m| *m == n).expect("known loop");
    for round in 0..rounds {
        let mut gcc_now = vec![f64::NAN; n];
        for (b, exe) in exes.iter().enumerate() {
            for row in run_c(exe, &constants, steps, 3) {
                let i = idx(&row.name);
                res.c_ns[i][b] = res.c_ns[i][b].min(row.ns);
                if b == 0 {
                    gcc_now[i] = row.ns;
                }
                if b == 0 {
                    res.c_theta[i] = row.theta;
                }
            }
        }
        for (n, ns, th, g) in run_prp3(steps) {
            let i = idx(&n);
            res.p_ns[i] = res.p_ns[i].min(ns);
            res.p_theta[i] = th;
            res.p_general[i] = res.p_general[i].min(g.unwrap_or(f64::INFINITY));
            res.by_round[i].push(ns / gcc_now[i]);
        }
        eprint!("\rc_peer: round {}/{rounds}", round + 1);
    }
    eprintln!();
    report(&names, &res, steps, rounds, clang);
}

/// The best ns a step of each loop: per C build, prp3's (lean and with every option
/// compiled in), and the final angles.
struct Results {
    c_ns: Vec<[f64; BUILDS.len() + CLANG_BUILDS.len()]>,
    c_theta: Vec<f64>,
    p_ns: Vec<f64>,
    p_theta: Vec<f64>,
    p_general: Vec<f64>,
    /// prp3 over gcc within each round (a round's loops run within seconds of each other).
    by_round: Vec<Vec<f64>>,
}

/// Print the table of `res` for the loops `names`.
fn report(names: &[&str], res: &Results, steps: u64, rounds: usize, clang: bool) {
    let Results {
        c_ns,
        c_theta,
        p_ns,
        p_theta,
        p_general,
        by_round,
    } = res;
    let mut o = std::io::stdout().lock();
    writeln!(
        o,
        "{steps} steps a run (trapezoidal {:.0e} s, sampled {:.0e} s), best of {rounds} rounds × 3",
        preset::TRAPEZOIDAL_STEP_S,
        preset::SAMPLED_STEP_S
    )
    .ok();
    writeln!(
        o,
        "{:<20} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>10} {:>8}",
        "loop (ns a step)",
        "gcc",
        "512-bit",
        "no FMA",
        "clang",
        "cl. noFMA",
        "prp3",
        "prp3/C",
        "/no FMA",
        "|Δθ| deg",
        "general"
    )
    .ok();
    for (i, n) in names.iter().enumerate() {
        let (pn, dth) = if p_ns[i].is_finite() {
            (
                format!("{:.2}", p_ns[i]),
                format!("{:.1e}", (p_theta[i] - c_theta[i]).abs()),
            )
        } else {
            ("—".into(), "—".into())
        };
        let show = |v: f64| {
            if v.is_finite() {
                format!("{v:.2}")
            } else {
                "—".into()
            }
        };
        let ratio = show(p_ns[i] / c_ns[i][0]);
        let ratio_plain = show(p_ns[i] / c_ns[i][2]);
        let gen = show(p_general[i]);
        let (cl, cl_plain) = (show(c_ns[i][3]), show(c_ns[i][4]));
        writeln!(
            o,
            "{n:<20} {:>8.2} {:>8.2} {:>8.2} {cl:>8} {cl_plain:>9} {pn:>8} {ratio:>8} {ratio_plain:>8} {dth:>10} {gen:>8}",
            c_ns[i][0], c_ns[i][1], c_ns[i][2]
        )
        .ok();
    }
    for (n, r) in names.iter().zip(by_round) {
        let mut r = r.clone();
        r.sort_by(f64::total_cmp);
        if let (Some(lo), Some(hi)) = (r.first(), r.last()) {
            let median = r[r.len() / 2];
            writeln!(
                o,
                "{n}: prp3/gcc round by round: median {median:.2}, range {lo:.2}–{hi:.2}"
            )
            .ok();
        }
    }
    writeln!(
        o,
        "columns: C built with {}; {}; {} (prp3's arithmetic: no fused multiply-add); {}; {}{}; \
         prp3; prp3 over the first C build; over the gcc build without fused multiply-adds (the \
         same arithmetic); final angle of lane 0, prp3 against the first C build; prp3's loop \
         with every option compiled in (an inert option set), same bits",
        BUILDS[0].0,
        BUILDS[1].0,
        BUILDS[2].0,
        CLANG_BUILDS[0].0,
        CLANG_BUILDS[1].0,
        if clang { "" } else { " (clang not installed)" }
    )
    .ok();
}
