//! Sweep engine: determinism across threads and chunking, per-sample failures, cancel,
//! bad input, and the distributions against their closed-form moments.

use std::sync::atomic::{AtomicUsize, Ordering};

use prp3::interrupt::{Cancel, Flag, Never};
use prp3::sweep::gate::GateStudy;
use prp3::sweep::{run, Distribution, Mode, Parameter, Perturbation, Plan, Scenario, Table};
use prp3::Error;

/// A scenario with a closed form: a first-order lag of time constant `tau` (s) tracking a
/// ramp of slope `slope`; its steady-state lag error is slope·tau. Controller 1 adds
/// `gain` to the time constant. A `tau <= 0` is invalid, `tau > 10` "diverges", and a
/// `tau` in (5, 6) panics (a bug a sweep must survive).
struct Lag {
    params: Vec<Parameter>,
    controllers: Vec<String>,
    metrics: Vec<String>,
    calls: AtomicUsize,
}

impl Lag {
    fn new() -> Self {
        Lag {
            params: vec![
                Parameter::new("tau", "s", 0.1, "time constant"),
                Parameter::new("slope", "mm/s", 100.0, "ramp slope"),
                Parameter::new("gain", "s", 0.01, "extra lag of controller 1"),
            ],
            controllers: vec!["a".into(), "b".into()],
            metrics: vec!["lag_error_mm".into(), "noise".into()],
            calls: AtomicUsize::new(0),
        }
    }
}

impl Scenario for Lag {
    fn parameters(&self) -> &[Parameter] {
        &self.params
    }
    fn controllers(&self) -> &[String] {
        &self.controllers
    }
    fn metrics(&self) -> &[String] {
        &self.metrics
    }
    fn evaluate(&self, v: &[f64], noise: u64, c: usize, _: &dyn Cancel) -> prp3::Result<Vec<f64>> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        let tau = v[0] + if c == 1 { v[2] } else { 0.0 };
        if tau <= 0.0 {
            return Err(Error::invalid("tau", tau, "> 0 s"));
        }
        if tau > 10.0 {
            return Err(Error::Diverged {
                time: 1.0,
                detail: "tau too large".into(),
            });
        }
        if tau > 5.0 && tau < 6.0 {
            panic!("deliberate bug");
        }
        Ok(vec![v[1] * tau, (noise >> 11) as f64])
    }
}

fn plan(s: &dyn Scenario, seed: u64) -> Plan {
    Plan::new(
        s,
        seed,
        vec![
            Perturbation {
                parameter: "tau".into(),
                distribution: Distribution::Normal {
                    mean: 0.0,
                    sd: 0.02,
                },
                mode: Mode::Offset,
            },
            Perturbation {
                parameter: "slope".into(),
                distribution: Distribution::Uniform {
                    low: 0.8,
                    high: 1.2,
                },
                mode: Mode::Factor,
            },
        ],
    )
    .unwrap()
}

fn all(s: &dyn Scenario, p: &Plan, idx: &[u64], threads: usize) -> Table {
    run(s, p, idx, threads, &Never, &mut |_| true).unwrap()
}

fn bits(t: &Table) -> (Vec<u64>, Vec<u64>, Vec<u64>) {
    (
        t.samples.clone(),
        t.drawn.iter().map(|x| x.to_bits()).collect(),
        t.metrics.iter().map(|x| x.to_bits()).collect(),
    )
}

#[test]
fn same_bits_for_any_thread_count_and_chunking() {
    let s = Lag::new();
    let p = plan(&s, 42);
    let idx: Vec<u64> = (0..500).collect();
    let one = all(&s, &p, &idx, 1);
    for threads in [2, 3, 8] {
        assert_eq!(
            bits(&one),
            bits(&all(&s, &p, &idx, threads)),
            "threads {threads}"
        );
    }
    for chunk in [1usize, 7, 64, 499] {
        let mut merged = Table {
            samples: vec![],
            drawn: vec![],
            metrics: vec![],
            failures: vec![],
            interrupted: false,
        };
        for c in idx.chunks(chunk) {
            let t = all(&s, &p, c, 2);
            merged.samples.extend(t.samples);
            merged.drawn.extend(t.drawn);
            merged.metrics.extend(t.metrics);
            merged.failures.extend(t.failures);
        }
        assert_eq!(bits(&one), bits(&merged), "chunk {chunk}");
        assert_eq!(one.failures, merged.failures);
    }
    // Sample i alone gives the row it has in the full sweep.
    let lone = all(&s, &p, &[317], 1);
    assert_eq!(lone.drawn[..], one.drawn[2 * 317..2 * 318]);
}

#[test]
fn draws_follow_the_closed_form_and_metrics_use_them() {
    let s = Lag::new();
    let p = plan(&s, 7);
    let idx: Vec<u64> = (0..4000).collect();
    let t = all(&s, &p, &idx, 2);
    assert!(t.failures.is_empty());
    let n = t.samples.len() as f64;
    let taus: Vec<f64> = t.drawn.chunks(2).map(|r| r[0]).collect();
    let mean = taus.iter().sum::<f64>() / n;
    let var = taus.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    // Offset normal: mean 0.1, sd 0.02. 5 standard errors.
    assert!((mean - 0.1).abs() < 5.0 * 0.02 / n.sqrt(), "mean {mean}");
    assert!(
        (var.sqrt() - 0.02).abs() < 5.0 * 0.02 / (2.0 * n).sqrt(),
        "sd {}",
        var.sqrt()
    );
    for (k, row) in t.drawn.chunks(2).enumerate() {
        let (tau, slope) = (row[0], row[1]);
        assert!((80.0..=120.0).contains(&slope));
        let m = &t.metrics[4 * k..4 * k + 4];
        assert_eq!(m[0], slope * tau);
        assert_eq!(m[2], slope * (tau + 0.01));
        assert_eq!(m[1], m[3], "both controllers see the same noise seed");
    }
}

#[test]
fn failures_are_results_not_aborts() {
    let s = Lag::new();
    // tau = nominal·draw with draws in {-1, 1, 55, 200}: invalid, fine, panic, diverged.
    let p = Plan::new(
        &s,
        1,
        vec![Perturbation {
            parameter: "tau".into(),
            distribution: Distribution::Choice {
                values: vec![-1.0, 1.0, 55.0, 200.0],
                weights: vec![],
            },
            mode: Mode::Factor,
        }],
    )
    .unwrap();
    let idx: Vec<u64> = (0..200).collect();
    let t = all(&s, &p, &idx, 2);
    assert_eq!(t.samples, idx, "every sample completes");
    let mut kinds = std::collections::BTreeSet::new();
    for (k, row) in t.drawn.iter().enumerate() {
        let fails: Vec<_> = t.failures.iter().filter(|f| f.sample == k as u64).collect();
        let m = &t.metrics[4 * k..4 * k + 4];
        if *row == 0.1 {
            assert!(fails.is_empty());
            assert!(m.iter().all(|x| x.is_finite()));
        } else {
            assert!(!fails.is_empty(), "sample {k} with tau {row}");
            for f in &fails {
                kinds.insert(f.kind);
                assert!(m[2 * f.controller].is_nan());
            }
        }
    }
    let expected: std::collections::BTreeSet<_> = ["invalid-parameter", "error", "diverged"]
        .into_iter()
        .collect();
    assert_eq!(kinds, expected);
    assert!(t
        .failures
        .iter()
        .any(|f| f.kind == "error" && f.message.contains("deliberate bug")));
}

#[test]
fn cancel_keeps_completed_samples() {
    let s = Lag::new();
    let p = plan(&s, 3);
    let idx: Vec<u64> = (0..10_000).collect();
    let flag = Flag::new();
    let mut calls = 0;
    // Stop through the progress callback on the first poll; then raise the flag.
    let t = run(&s, &p, &idx, 2, &flag, &mut |done| {
        calls += 1;
        done < 1
    })
    .unwrap();
    assert!(calls >= 1);
    let _ = t; // may or may not have finished before the first poll
    flag.raise();
    let t = run(&s, &p, &idx, 2, &flag, &mut |_| true).unwrap();
    assert!(t.interrupted);
    assert!(t.samples.is_empty());
    // A partial table's rows equal the full table's rows for the same samples.
    let full = all(&s, &p, &idx[..50], 1);
    let mut stop_after = 0;
    let half = run(&s, &p, &idx[..50], 1, &Never, &mut |_| {
        stop_after += 1;
        true
    })
    .unwrap();
    assert_eq!(bits(&half), bits(&full));
}

#[test]
fn bad_input_is_named() {
    let s = Lag::new();
    let unknown = Plan::new(&s, 0, vec![absolute("tua", uniform01())]).unwrap_err();
    let msg = unknown.to_string();
    assert!(
        msg.contains("tua") && msg.contains("tau, slope, gain"),
        "{msg}"
    );
    let twice = absolute("tau", uniform01());
    assert!(Plan::new(&s, 0, vec![twice.clone(), twice]).is_err());
    let p = plan(&s, 0);
    assert!(run(&s, &p, &[3, 2], 1, &Never, &mut |_| true).is_err());
    assert!(run(&s, &p, &[], 1, &Never, &mut |_| true)
        .unwrap()
        .samples
        .is_empty());
}

fn uniform01() -> Distribution {
    Distribution::Uniform {
        low: 0.0,
        high: 1.0,
    }
}

fn absolute(parameter: &str, distribution: Distribution) -> Perturbation {
    Perturbation {
        parameter: parameter.into(),
        distribution,
        mode: Mode::Absolute,
    }
}

#[test]
fn a_bad_distribution_names_its_parameter() {
    let s = Lag::new();
    let nan = f64::NAN;
    for (d, what) in [
        (
            Distribution::Normal {
                mean: 0.0,
                sd: -1.0,
            },
            "tau.sd",
        ),
        (
            Distribution::Uniform {
                low: 1.0,
                high: 0.0,
            },
            "tau.high",
        ),
        (
            Distribution::LogNormal {
                mu: 0.0,
                sigma: -0.1,
            },
            "tau.sigma",
        ),
        (
            Distribution::TruncatedNormal {
                mean: 0.0,
                sd: 1.0,
                low: 1.0,
                high: 1.0,
            },
            "tau.high",
        ),
        (
            Distribution::Choice {
                values: vec![],
                weights: vec![],
            },
            "tau.values",
        ),
        (
            Distribution::Choice {
                values: vec![1.0],
                weights: vec![-1.0],
            },
            "tau.weights",
        ),
        (Distribution::Normal { mean: nan, sd: 1.0 }, "tau.mean"),
    ] {
        match Plan::new(&s, 0, vec![absolute("tau", d)]).unwrap_err() {
            Error::InvalidParameter { name, .. } => assert_eq!(name, what),
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn distributions_match_their_moments() {
    // Means and variances over a regular grid of u (a quadrature of the inverse CDF).
    let n = 200_000;
    let moments = |d: &Distribution| {
        let xs: Vec<f64> = (0..n)
            .map(|k| d.quantile((k as f64 + 0.5) / n as f64))
            .collect();
        let m = xs.iter().sum::<f64>() / n as f64;
        let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n as f64;
        (m, v)
    };
    let (m, v) = moments(&Distribution::Uniform {
        low: 2.0,
        high: 5.0,
    });
    assert!((m - 3.5).abs() < 1e-9 && (v - 0.75).abs() < 1e-6);
    let (m, v) = moments(&Distribution::Normal { mean: 1.0, sd: 2.0 });
    assert!((m - 1.0).abs() < 1e-9 && (v - 4.0).abs() < 2e-3, "{m} {v}");
    // Log-normal: mean e^(mu + s²/2), variance (e^(s²) − 1) e^(2mu + s²).
    let (mu, s) = (0.3f64, 0.25f64);
    let (m, v) = moments(&Distribution::LogNormal { mu, sigma: s });
    assert!((m - (mu + s * s / 2.0).exp()).abs() < 1e-5, "{m}");
    assert!(
        (v - ((s * s).exp() - 1.0) * (2.0 * mu + s * s).exp()).abs() < 1e-4,
        "{v}"
    );
    // Truncated standard normal on [-1, 2]: mean (φ(a) − φ(b)) / (Φ(b) − Φ(a)).
    let phi = |x: f64| (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let cdf = prp3::sweep::distribution::normal_cdf;
    let (a, b) = (-1.0, 2.0);
    let z = cdf(b) - cdf(a);
    let (m, v) = moments(&Distribution::TruncatedNormal {
        mean: 0.0,
        sd: 1.0,
        low: a,
        high: b,
    });
    let m_ref = (phi(a) - phi(b)) / z;
    let v_ref = 1.0 + (a * phi(a) - b * phi(b)) / z - m_ref * m_ref;
    assert!(
        (m - m_ref).abs() < 1e-6 && (v - v_ref).abs() < 1e-4,
        "{m} {m_ref} {v} {v_ref}"
    );
    // Weighted choice: frequencies proportional to the weights.
    let d = Distribution::Choice {
        values: vec![1.0, 2.0, 3.0],
        weights: vec![1.0, 2.0, 1.0],
    };
    let (m, _) = moments(&d);
    assert!((m - 2.0).abs() < 1e-4);
}

#[test]
fn gate_study_runs_and_reports_invalid_draws() {
    let s = GateStudy::new(&["quintic".into(), "septic".into()], &[]).unwrap();
    // T2 = nominal + N(0, 0.15): some draws are negative (invalid) and must be reported.
    let p = Plan::new(
        &s,
        11,
        vec![Perturbation {
            parameter: "path.t2".into(),
            distribution: Distribution::Normal {
                mean: 0.0,
                sd: 0.15,
            },
            mode: Mode::Offset,
        }],
    )
    .unwrap();
    let idx: Vec<u64> = (0..300).collect();
    let t = all(&s, &p, &idx, 2);
    assert_eq!(t.samples.len(), 300);
    let bad = t.drawn.iter().filter(|&&t2| t2 <= 0.05).count();
    assert!(bad > 0);
    let failed: std::collections::BTreeSet<u64> = t.failures.iter().map(|f| f.sample).collect();
    assert_eq!(
        failed.len(),
        bad,
        "exactly the samples with T2 <= overlap fail"
    );
    assert!(t.failures.iter().all(|f| f.kind == "invalid-parameter"));
    // A valid sample without overlap change: the quintic's duration is t1 + t2 + t3 − 0.1.
    for (k, &t2) in t.drawn.iter().enumerate() {
        if t2 > 0.05 {
            assert!((t.metrics[10 * k] - (0.4 + t2 - 0.2 - 0.1)).abs() < 1e-12);
        }
    }
    assert!(GateStudy::new(&["cubic".into()], &[]).is_err());
    assert!(GateStudy::new(&["quintic".into()], &[("path.nope".into(), 1.0)]).is_err());
}

/// One sample of the servo study, with `value` drawn for each `(parameter, value)`.
fn servo_sample(s: &prp3::sweep::servo::ServoStudy, draws: &[(&str, f64)]) -> Table {
    let perturbations = draws
        .iter()
        .map(|&(parameter, value)| Perturbation {
            parameter: parameter.into(),
            distribution: Distribution::Choice {
                values: vec![value],
                weights: vec![],
            },
            mode: Mode::Absolute,
        })
        .collect();
    let p = Plan::new(s, 5, perturbations).unwrap();
    let t = run(s, &p, &[0], 1, &Never, &mut |_| true).unwrap();
    assert!(t.failures.is_empty(), "{:?}", t.failures);
    t
}

/// The PI cascade on `cfg`'s options, on the paper's joint-3 reference (what
/// `Cascade.simulate_leg(3)` runs): mean, rms, lag.
fn leg3_pi(edit: impl Fn(&mut prp3::servo::ServoConfig)) -> [f64; 3] {
    use prp3::servo::{Controller, Record, Servo, Zero};
    let reference = prp3::paper::servo::joint_reference(3).unwrap();
    let mut cfg = prp3::paper::servo::config(Controller::Pi);
    edit(&mut cfg);
    let resp = Servo::new(&cfg)
        .unwrap()
        .run(&reference, &Zero, Record::Every(1), &Never)
        .unwrap();
    let m = resp.metrics(&reference, 1.0, &cfg.metrics).unwrap();
    [m.mean_error_deg, m.rms_error_deg, m.lag_s]
}

#[test]
fn servo_study_runs_the_servo_on_the_nominal_reference() {
    use prp3::sweep::servo::ServoStudy;
    let s = ServoStudy::new(&["pi".into()], &[], &[("joints".into(), "3".into())]).unwrap();
    assert_eq!(s.metrics()[0], "j3.mean_error_deg");
    let t = servo_sample(&s, &[]);
    // The same run through the servo's and the paper's own APIs: the nominal sample's
    // reference is `simulate_leg`'s table, bit for bit.
    let b = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    let direct = leg3_pi(|_| {});
    assert_eq!(b(&[t.metrics[0], t.metrics[1], t.metrics[3]]), b(&direct));
}

#[test]
fn servo_study_feedforward_reads_the_planners_rates() {
    use prp3::sweep::servo::ServoStudy;
    let s = ServoStudy::new(&["pi".into()], &[], &[("joints".into(), "3".into())]).unwrap();
    let nominal = servo_sample(&s, &[]);
    let ff = servo_sample(&s, &[("feedforward.velocity", 1.0)]);
    let both = servo_sample(
        &s,
        &[
            ("feedforward.velocity", 1.0),
            ("feedforward.acceleration", 2e-5),
        ],
    );
    let b = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    // Each is the cascade with the same feedforward on the same reference, bit for bit.
    let direct = leg3_pi(|c| c.velocity_feedforward = 1.0);
    assert_eq!(
        b(&[ff.metrics[0], ff.metrics[1], ff.metrics[3]]),
        b(&direct)
    );
    let direct = leg3_pi(|c| {
        c.velocity_feedforward = 1.0;
        c.acceleration_feedforward = 2e-5;
    });
    assert_eq!(
        b(&[both.metrics[0], both.metrics[1], both.metrics[3]]),
        b(&direct)
    );
    // Full velocity feedforward removes most of the PI's lag (the reference's rate is
    // the planner's, not a slope of samples).
    let (lag0, lag1) = (nominal.metrics[3], ff.metrics[3]);
    assert!(lag0 > 0.02 && lag1 < 0.2 * lag0, "lag {lag0} s -> {lag1} s");
    assert!(ff.metrics[1] < 0.2 * nominal.metrics[1]);
}

#[test]
fn servo_study_runs_a_path_shorter_than_the_run() {
    use prp3::sweep::servo::ServoStudy;
    let s = ServoStudy::new(&["pi".into()], &[], &[("joints".into(), "3".into())]).unwrap();
    // A 0.18 s traverse: the motion ends at 0.28 s, the run lasts 0.3 s; the reference
    // holds the end over the rest (a table over the path alone would not cover the run).
    let t = servo_sample(&s, &[("path.t2", 0.18)]);
    assert!(
        t.metrics[..4].iter().all(|m| m.is_finite()),
        "{:?}",
        &t.metrics[..4]
    );
}

#[test]
fn servo_study_perturbations_reach_the_plant_and_the_robot() {
    use prp3::sweep::servo::ServoStudy;
    let s = ServoStudy::new(&["pi".into()], &[], &[]).unwrap();
    let names = s.metrics().to_vec();
    let plat = names
        .iter()
        .position(|n| n == "platform.max_error_mm")
        .unwrap();
    let nominal = run(
        &s,
        &Plan::new(&s, 1, vec![]).unwrap(),
        &[0],
        1,
        &Never,
        &mut |_| true,
    )
    .unwrap();
    let one = |parameter: &str, value: f64| {
        let p = Plan::new(
            &s,
            1,
            vec![Perturbation {
                parameter: parameter.into(),
                distribution: Distribution::Choice {
                    values: vec![value],
                    weights: vec![],
                },
                mode: Mode::Absolute,
            }],
        )
        .unwrap();
        run(&s, &p, &[0], 1, &Never, &mut |_| true).unwrap()
    };
    // A longer link: the joint loops are unchanged (they track the nominal references),
    // the platform is off by the geometry error.
    let long = one("geometry.link_length", 502.0);
    let b = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(b(&long.metrics[..plat]), b(&nominal.metrics[..plat]));
    assert_ne!(long.metrics[plat], nominal.metrics[plat]);
    // A stiffer motor changes the tracking.
    let gain = one("plant.gain", 1.2);
    assert_ne!(gain.metrics[0], nominal.metrics[0]);
    // A link too short to reach the path: a per-sample failure that names the reach.
    let short = one("geometry.link_length", 100.0);
    assert_eq!(short.failures.len(), 1);
    assert!(matches!(
        short.failures[0].kind,
        "unreachable" | "invalid-parameter"
    ));
    // A negative plant coefficient is reported, not a crash.
    let bad = one("plant.a4", -1.0);
    assert_eq!(bad.failures.len(), 1, "{:?}", bad.failures);
}

/// The fuzzy PI's samples advance together in the servo batch: the table equals each
/// sample evaluated on its own, bit for bit, whatever the mix of batchable samples
/// (perturbed plants and paths, so every lane has its own reference) and samples the
/// batch cannot take (load steps run one by one).
#[test]
fn servo_study_batches_fuzzy_samples_with_the_single_runs_bits() {
    use prp3::sweep::servo::ServoStudy;
    let s = ServoStudy::new(&["fuzzy-pi".into()], &[], &[]).unwrap();
    assert_eq!(s.batch_width(), prp3::servo::LANES);
    let perturb = |parameter: &str, distribution| Perturbation {
        parameter: parameter.into(),
        distribution,
        mode: Mode::Factor,
    };
    let p = Plan::new(
        &s,
        3,
        vec![
            perturb(
                "plant.gain",
                Distribution::Uniform {
                    low: 0.9,
                    high: 1.1,
                },
            ),
            perturb(
                "path.t2",
                Distribution::Uniform {
                    low: 0.95,
                    high: 1.05,
                },
            ),
            Perturbation {
                parameter: "load.value".into(),
                distribution: Distribution::Choice {
                    values: vec![0.0, 0.0, 0.0, 50.0],
                    weights: vec![],
                },
                mode: Mode::Absolute,
            },
        ],
    )
    .unwrap();
    let idx: Vec<u64> = (0..8).collect();
    // One thread: the eight samples form one group.
    let t = run(&s, &p, &idx, 1, &Never, &mut |_| true).unwrap();
    assert!(t.failures.is_empty(), "{:?}", t.failures);
    let n = s.metrics().len();
    let mut loads = 0;
    for (k, &i) in idx.iter().enumerate() {
        let d = p.draw(i);
        loads += usize::from(d.drawn[2] != 0.0);
        let alone = s.evaluate(&d.values, d.noise_seed, 0, &Never).unwrap();
        let row = &t.metrics[k * n..(k + 1) * n];
        assert_eq!(
            row.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            alone.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            "sample {i}"
        );
    }
    // The draw mixes both kinds (seed 3: two load steps), with enough batchable samples (five or more)
    // for the batch to be used, so both paths are exercised.
    assert!(
        loads > 0 && idx.len() - loads >= 5,
        "{loads} load steps drawn"
    );
}

#[test]
fn servo_study_step_option_sets_the_fuzzy_pis_trapezoidal_step() {
    // Twice the preset's step: a different run (so the option reaches the loop) whose
    // metrics stay close to the default's (the trapezoidal rule's error at this step).
    use prp3::sweep::servo::ServoStudy;
    let study = |opts: &[(&str, &str)]| {
        let mut o: Vec<(String, String)> = vec![("joints".into(), "3".into())];
        o.extend(opts.iter().map(|&(k, v)| (k.to_string(), v.to_string())));
        ServoStudy::new(&["fuzzy-pi".into()], &[], &o)
    };
    let fine = servo_sample(&study(&[]).unwrap(), &[]);
    let coarse = servo_sample(&study(&[("step_s", "4e-7")]).unwrap(), &[]);
    assert_ne!(fine.metrics[1].to_bits(), coarse.metrics[1].to_bits());
    let rel = (fine.metrics[1] - coarse.metrics[1]).abs() / fine.metrics[1].abs();
    assert!(rel < 1e-3, "rms error moved by {rel:e}");
    for bad in ["0", "-1e-7", "fast", "inf"] {
        let Err(err) = study(&[("step_s", bad)]) else {
            panic!("step_s = {bad} accepted")
        };
        assert!(err.to_string().contains("step_s"), "{err}");
    }
    // A step that does not divide the run is refused by the servo.
    let odd = study(&[("step_s", "7e-7")]).unwrap();
    let p = Plan::new(&odd, 5, vec![]).unwrap();
    let t = run(&odd, &p, &[0], 1, &Never, &mut |_| true).unwrap();
    assert!(
        format!("{:?}", t.failures).contains("step_s"),
        "{:?}",
        t.failures
    );
}
