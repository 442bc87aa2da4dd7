//! Planner: closed forms against hand values, finite differences and properties.

use proptest::prelude::*;
use prp3::planner::{GatePath, Motion, Profile};

const PROFILES: [Profile; 2] = [Profile::Quintic, Profile::Septic];

/// Peak |h|, |v|, |a|, |j| of a normalised profile (sampled on 10⁴ points).
fn peaks(p: Profile) -> [f64; 4] {
    let mut pk = [0.0f64; 4];
    for i in 0..=10_000 {
        let e = p.eval(i as f64 / 10_000.0);
        for k in 0..4 {
            pk[k] = pk[k].max(e[k].abs());
        }
    }
    pk
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn quintic_boundary_values_and_peaks() {
    let p = Profile::Quintic;
    assert_eq!(p.eval(0.0), [0.0, 0.0, 0.0, 60.0]);
    let [h, v, a, _] = p.eval(1.0);
    assert_eq!((h, v, a), (1.0, 0.0, 0.0));
    assert!(close(p.eval(0.5)[1], 1.875, 1e-15));
    let g = 0.5 - 3f64.sqrt() / 6.0;
    assert!(close(p.eval(g)[2], 10.0 / 3f64.sqrt(), 1e-14));
    assert!(close(p.peak_acceleration(), 5.773502691896258, 1e-15));
}

#[test]
fn septic_boundary_values_and_peaks() {
    let p = Profile::Septic;
    assert_eq!(p.eval(0.0), [0.0, 0.0, 0.0, 0.0]);
    assert_eq!(p.eval(1.0), [1.0, 0.0, 0.0, 0.0]);
    assert!(close(p.eval(0.5)[1], 2.1875, 1e-15));
    let g = 0.5 - 1.0 / (2.0 * 5f64.sqrt());
    assert!(close(p.eval(g)[2], p.peak_acceleration(), 1e-14));
    assert!(close(p.eval(0.5)[3].abs(), 52.5, 1e-14));
}

#[test]
fn peaks_are_the_maxima_of_dense_samples() {
    for p in PROFILES {
        let (mut v, mut a, mut j) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..=200_000 {
            let [_, vi, ai, ji] = p.eval(i as f64 / 200_000.0);
            v = v.max(vi.abs());
            a = a.max(ai.abs());
            j = j.max(ji.abs());
        }
        assert!(close(v, p.peak_velocity(), 1e-9), "{p:?} v {v}");
        assert!(close(a, p.peak_acceleration(), 1e-9), "{p:?} a {a}");
        assert!(close(j, p.peak_jerk(), 1e-9), "{p:?} j {j}");
    }
}

#[test]
fn sizing_by_limits_matches_eq6() {
    let m = Motion::from_peak_acceleration(Profile::Quintic, 610.0, 88_000.0).unwrap();
    assert!(close(
        m.duration(),
        (5.773502691896258 * 610.0 / 88_000.0f64).sqrt(),
        1e-15
    ));
    assert!(close(m.peak_acceleration(), 88_000.0, 1e-13));
    let m = Motion::from_peak_velocity(Profile::Quintic, -305.0, 3000.0).unwrap();
    assert!(close(m.duration(), 1.875 * 305.0 / 3000.0, 1e-15));
    assert!(close(m.peak_velocity(), 3000.0, 1e-13));
    let m = Motion::from_limits(Profile::Quintic, 610.0, 1e9, 88_000.0).unwrap();
    assert!(close(m.peak_acceleration(), 88_000.0, 1e-13));
    let m = Motion::from_limits(Profile::Quintic, 610.0, 3000.0, 1e12).unwrap();
    assert!(close(m.peak_velocity(), 3000.0, 1e-13));
}

#[test]
fn bad_input_is_refused_with_the_parameter_named() {
    use prp3::Error;
    let name = |e: Error| match e {
        Error::InvalidParameter { name, .. } => name,
        other => panic!("unexpected {other:?}"),
    };
    for d in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(
            name(Motion::new(Profile::Quintic, 1.0, d).unwrap_err()),
            "duration"
        );
    }
    assert_eq!(
        name(Motion::new(Profile::Quintic, f64::NAN, 1.0).unwrap_err()),
        "distance"
    );
    assert_eq!(
        name(Motion::from_peak_velocity(Profile::Quintic, 1.0, 0.0).unwrap_err()),
        "v_max"
    );
    assert_eq!(
        name(Motion::from_peak_acceleration(Profile::Quintic, 0.0, 1.0).unwrap_err()),
        "distance"
    );
    let p0 = [0.0; 3];
    let e = GatePath::new(
        Profile::Quintic,
        p0,
        [1.0, 0.0, 0.0],
        1.0,
        1.0,
        [0.1, 0.2, 0.1],
        [0.1, 0.0],
    );
    assert_eq!(name(e.unwrap_err()), "overlaps[0]");
    let e = GatePath::new(
        Profile::Quintic,
        [f64::NAN, 0.0, 0.0],
        p0,
        1.0,
        1.0,
        [0.1; 3],
        [0.0; 2],
    );
    assert_eq!(name(e.unwrap_err()), "start[0]");
    let e = GatePath::new(Profile::Quintic, p0, p0, -1.0, 1.0, [0.1; 3], [0.0; 2]);
    assert_eq!(name(e.unwrap_err()), "lift");
}

#[test]
fn a_motion_whose_peaks_overflow_is_refused_naming_the_culprit() {
    use prp3::Error;
    let name = |e: Error| match e {
        Error::InvalidParameter { name, .. } => name,
        other => panic!("unexpected {other:?}"),
    };
    // S/T³ is infinite though S and T are finite: the duration is at fault...
    for p in [Profile::Quintic, Profile::Septic] {
        assert_eq!(name(Motion::new(p, 10.0, 1e-300).unwrap_err()), "duration");
        assert_eq!(name(Motion::new(p, 10.0, 1e-103).unwrap_err()), "duration");
        // ...or the distance, whose peak speed overflows in any duration of 1 s or more.
        assert_eq!(name(Motion::new(p, 1e308, 1.0).unwrap_err()), "distance");
        assert_eq!(name(Motion::new(p, -1e308, 2.0).unwrap_err()), "distance");
    }
    // Just inside: every peak finite, and the motion is kept.
    let m = Motion::new(Profile::Quintic, 10.0, 1e-100).unwrap();
    assert!(m.peak_jerk().is_finite() && m.peak_jerk() > 1e300);
    // A gate path names its segment's duration.
    let e = GatePath::new(
        Profile::Quintic,
        [0.0; 3],
        [1.0, 0.0, 0.0],
        1.0,
        1.0,
        [0.1, 1e-300, 0.1],
        [0.0; 2],
    );
    assert_eq!(name(e.unwrap_err()), "durations[1] (traverse)");
    // Sized by a limit, the limit is named, not the duration it gave.
    let v = Motion::from_peak_velocity(Profile::Quintic, 10.0, 1e-320).unwrap_err();
    assert_eq!(name(v), "v_max");
    let a = Motion::from_peak_acceleration(Profile::Septic, 10.0, 1e-320).unwrap_err();
    assert_eq!(name(a), "a_max");
    let tiny = Motion::from_peak_velocity(Profile::Quintic, 1e-320, 1e308).unwrap_err();
    assert_eq!(name(tiny), "v_max");
    let e = GatePath::from_limits(
        Profile::Quintic,
        [0.0; 3],
        [1.0, 0.0, 0.0],
        1.0,
        1.0,
        [1e-320; 3],
        [1.0; 3],
        0.5,
    );
    assert_eq!(name(e.unwrap_err()), "v_max, a_max");
}

#[test]
fn paper_preset_timing_and_implied_peaks() {
    let g = prp3::paper::gate_path().unwrap();
    assert!(close(g.duration(), 0.3, 1e-14));
    let starts = g.segments().map(|s| s.start_time);
    assert!(close(starts[1], 0.05, 1e-14) && close(starts[2], 0.2, 1e-14));
    let (v, a) = g.sampled_peaks(300_001);
    // Traverse 610 mm in 0.2 s: v = 1.875·610/0.2 = 5718.75 mm/s, a = 5.7735·610/0.04.
    assert!(close(v[0], 5718.75, 1e-9));
    assert!(close(a[0], 5.773502691896258 * 610.0 / 0.04, 1e-6));
    assert!(close(a[2], 5.773502691896258 * 25.0 / 0.01, 1e-6));
    assert_eq!(g.eval(0.3)[0], [-305.0, 0.0, -450.0]);
    assert_eq!(g.eval(10.0)[1], [0.0; 3]);
}

#[test]
fn from_limits_respects_the_limits() {
    let v = [2000.0, 2000.0, 500.0];
    let a = [30_000.0, 30_000.0, 10_000.0];
    // The traverse climbs too, so lift and traverse share z during the overlap.
    let g = GatePath::from_limits(
        Profile::Quintic,
        [300.0, 0.0, -450.0],
        [-300.0, 50.0, -400.0],
        25.0,
        25.0,
        v,
        a,
        0.9,
    )
    .unwrap();
    let (pv, pa) = g.sampled_peaks(200_001);
    for k in 0..3 {
        assert!(pv[k] <= v[k] * (1.0 + 1e-6), "axis {k} v {}", pv[k]);
        assert!(pa[k] <= a[k] * (1.0 + 1e-6), "axis {k} a {}", pa[k]);
    }
}

fn fd_check(p: Profile, s: f64, t_total: f64, t: f64) {
    let m = Motion::new(p, s, t_total).unwrap();
    let h = 1e-6 * t_total;
    let [_, v, a, j] = m.eval(t);
    let d = |k: usize| (m.eval(t + h)[k] - m.eval(t - h)[k]) / (2.0 * h);
    let scale = s.abs().max(1e-12);
    assert!(
        (d(0) - v).abs() <= 1e-5 * scale / t_total,
        "v {} vs {}",
        d(0),
        v
    );
    assert!(
        (d(1) - a).abs() <= 1e-5 * scale / t_total.powi(2),
        "a {} vs {}",
        d(1),
        a
    );
    assert!(
        (d(2) - j).abs() <= 1e-4 * scale / t_total.powi(3),
        "j {} vs {}",
        d(2),
        j
    );
}

proptest! {
    #[test]
    fn derivatives_match_finite_differences(s in -1e3f64..1e3, t in 0.01f64..10.0, g in 0.01f64..0.99) {
        for p in PROFILES {
            fd_check(p, s, t, g * t);
        }
    }

    #[test]
    fn scaling_with_distance_and_duration(s in -1e3f64..1e3, t in 1e-3f64..10.0, g in 0.0f64..1.0) {
        for p in PROFILES {
            let m = Motion::new(p, s, t).unwrap();
            let [h, v, a, j] = p.eval(g);
            let [ms, mv, ma, mj] = m.eval(g * t);
            // Relative to each quantity's peak over the motion: m.eval reads the profile
            // at (g·t)/t, an ulp from g, and near a zero of the septic's jerk (whose
            // polynomial's terms reach 10³) that ulp is a 10⁻¹² change of a small value.
            let pk = peaks(p);
            let near = |x: f64, y: f64, scale: f64| (x - y).abs() <= 1e-12 * (1.0 + scale);
            prop_assert!(near(ms, s * h, s.abs() * pk[0]));
            prop_assert!(near(mv, s * v / t, s.abs() * pk[1] / t));
            prop_assert!(near(ma, s * a / (t * t), s.abs() * pk[2] / (t * t)));
            prop_assert!(near(mj, s * j / (t * t * t), s.abs() * pk[3] / (t * t * t)));
        }
    }

    #[test]
    fn gate_path_is_continuous_through_overlaps(
        d1 in 0.01f64..1.0, d2 in 0.01f64..1.0, d3 in 0.01f64..1.0,
        f1 in 0.0f64..0.99, f2 in 0.0f64..0.99,
        lift in 0.0f64..100.0, x in -500f64..500.0,
    ) {
        let o = [f1 * d1.min(d2), f2 * d2.min(d3)];
        let g = GatePath::new(Profile::Quintic, [0.0, 0.0, -400.0], [x, 10.0, -420.0], lift, 30.0, [d1, d2, d3], o).unwrap();
        // Around every segment boundary the state changes by O(eps · next derivative):
        // continuity of p, v, a (a jump would be O(1), far above these bounds).
        let eps = 1e-9;
        let peak = |f: fn(&Motion) -> f64| g.segments().iter().map(|s| f(&s.motion)).sum::<f64>();
        let (vp, ap, jp) = (peak(Motion::peak_velocity), peak(Motion::peak_acceleration), peak(Motion::peak_jerk));
        for seg in g.segments() {
            for tb in [seg.start_time, seg.start_time + seg.motion.duration()] {
                let [p0, v0, a0] = g.eval(tb - eps);
                let [p1, v1, a1] = g.eval(tb + eps);
                for k in 0..3 {
                    prop_assert!((p0[k] - p1[k]).abs() <= 3.0 * eps * vp + 1e-9);
                    prop_assert!((v0[k] - v1[k]).abs() <= 3.0 * eps * ap + 1e-6 * vp);
                    prop_assert!((a0[k] - a1[k]).abs() <= 3.0 * eps * jp + 1e-6 * ap);
                }
            }
        }
        let end = g.eval(g.duration());
        for k in 0..3 {
            prop_assert!((end[0][k] - [x, 10.0, -420.0][k]).abs() < 1e-9);
        }
    }
}
