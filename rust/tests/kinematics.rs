//! Kinematics: the paper's hand-checked point, round trips (proptest), Jacobians and
//! rates against central finite differences, singularities where the closed forms put
//! them, and bad input.
#![allow(clippy::needless_range_loop)]

use proptest::prelude::*;
use prp3::kinematics::{
    Kinematics, LegReference, Limits, PlanarPrp3, SpatialParams, SpatialPrp3, Transmission,
};
use prp3::Error;

fn paper() -> SpatialPrp3 {
    prp3::paper::robot().unwrap()
}
fn planar() -> PlanarPrp3 {
    prp3::paper::planar_robot().unwrap()
}

/// Independent IK of the paper robot, written out from the geometry (rail foot at
/// R(cos θ, sin θ), platform joint at p + r(cos θ, sin θ)).
fn ik_by_hand(p: [f64; 3]) -> [f64; 3] {
    let big_r = 275.0 / 3f64.sqrt();
    [120.0f64, 240.0, 0.0].map(|deg| {
        let th = deg.to_radians();
        let foot = [big_r * th.cos(), big_r * th.sin()];
        let joint = [p[0] + 38.0 * th.cos(), p[1] + 38.0 * th.sin()];
        let d2 = (foot[0] - joint[0]).powi(2) + (foot[1] - joint[1]).powi(2);
        p[2] + (500.0f64 * 500.0 - d2).sqrt()
    })
}

#[test]
fn paper_point_matches_paper_notes() {
    let q = paper().inverse([305.0, 0.0, -450.0]).unwrap();
    // paper-notes §2: q ≈ (−125.1, −125.1, 14.8) mm.
    assert!((q[0] - -125.1).abs() < 0.05, "{q:?}");
    assert!((q[1] - -125.1).abs() < 0.05, "{q:?}");
    assert!((q[2] - 14.8).abs() < 0.05, "{q:?}");
    let h = ik_by_hand([305.0, 0.0, -450.0]);
    for k in 0..3 {
        assert!((q[k] - h[k]).abs() < 1e-10);
    }
    assert!((paper().params().rail_side() - 275.0).abs() < 1e-12);
}

#[test]
fn q1_equals_q2_on_the_paper_path() {
    let r = paper();
    let path = prp3::paper::gate_path().unwrap();
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for i in 0..=3000 {
        let t = 0.3 * i as f64 / 3000.0;
        let [p, v, a] = path.eval(t);
        let j = r.joint_rates(p, v, a).unwrap();
        for row in j {
            // Mirror legs: equal to rounding (not bit-for-bit: cos 120° ≠ cos 240° in floats).
            assert!(
                (row[0] - row[1]).abs() <= 1e-9 * (1.0 + row[0].abs()),
                "{t}: {row:?}"
            );
        }
        for k in 0..3 {
            lo[k] = lo[k].min(j[0][k]);
            hi[k] = hi[k].max(j[0][k]);
        }
    }
    // paper-notes §2: leg 3 moves most (stroke ≈ 263 mm against ≈ 189 mm).
    assert!((hi[2] - lo[2] - 263.0).abs() < 1.0, "{lo:?} {hi:?}");
    assert!((hi[0] - lo[0] - 189.0).abs() < 1.0, "{lo:?} {hi:?}");
}

fn spatial_pose() -> impl Strategy<Value = [f64; 3]> {
    (-400.0..400.0f64, -400.0..400.0f64, -800.0..200.0f64).prop_map(|(x, y, z)| [x, y, z])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    #[test]
    fn spatial_round_trip(p in spatial_pose()) {
        let r = paper();
        // Only poses the working mode reaches, a little away from the singularities.
        let Ok(s) = r.singularity(p) else { return Ok(()) };
        prop_assume!(s.serial > 0.02 && s.parallel > 0.02);
        let q = r.inverse(p).unwrap();
        let back = r.forward(q).unwrap();
        for k in 0..3 {
            prop_assert!((back[k] - p[k]).abs() < 1e-9, "{:?} -> {:?} -> {:?}", p, q, back);
        }
        let h = ik_by_hand(p);
        for k in 0..3 {
            prop_assert!((q[k] - h[k]).abs() < 1e-9);
        }
        // The other assembly mode maps to the same q.
        let other = r.forward_solutions(q).unwrap().other;
        let q2 = [0, 1, 2].map(|i| {
            let a = r.foot_points()[i];
            let d2 = (a[0] - other[0]).powi(2) + (a[1] - other[1]).powi(2);
            (d2 + (q[i] - other[2]).powi(2)).sqrt()
        });
        for k in 0..3 {
            prop_assert!((q2[k] - 500.0).abs() < 1e-8);
        }
    }

    #[test]
    fn spatial_forward_answers_only_what_inverse_gives_back(
        q in prop::array::uniform3(-600.0..600.0f64)
    ) {
        let r = paper();
        if let Ok(p) = r.forward(q) {
            let back = r.inverse(p).unwrap();
            for k in 0..3 {
                prop_assert!((back[k] - q[k]).abs() < 1e-7, "{:?} -> {:?} -> {:?}", q, p, back);
            }
        }
    }

    #[test]
    fn planar_round_trip(x in -120.0..120.0f64, y in -120.0..120.0f64, phi in -100.0..40.0f64) {
        let r = planar();
        let p = [x, y, phi];
        let s = r.singularity(p).unwrap();
        prop_assume!(s.serial > 0.02 && s.parallel > 0.02);
        let q = r.inverse(p).unwrap();
        let back = r.forward(q).unwrap();
        prop_assert!((back[0] - x).abs() < 1e-9 && (back[1] - y).abs() < 1e-9, "{:?} {:?}", p, back);
        // 1e-9 mm at the lever arm ℓ = 125 mm.
        prop_assert!((back[2] - phi).abs() < 1e-9 / 125.0 * 180.0 / std::f64::consts::PI);
        // Both solutions satisfy the slot constraints; their det J_x signs differ.
        let sol = r.forward_solutions(q).unwrap();
        let q_other = r.inverse(sol.other).unwrap();
        for k in 0..3 {
            prop_assert!((q_other[k] - q[k]).abs() < 1e-7);
        }
        let s_other = r.singularity(sol.other).unwrap();
        prop_assert!(s_other.parallel < 0.0);
    }

    #[test]
    fn spatial_rates_match_finite_differences(p in spatial_pose(),
        v in prop::array::uniform3(-3000.0..3000.0f64), a in prop::array::uniform3(-5e4..5e4f64)) {
        let r = paper();
        let Ok(s) = r.singularity(p) else { return Ok(()) };
        prop_assume!(s.serial > 0.1);
        check_rates(&r, p, v, a, 1e-6)?;
    }

    #[test]
    fn planar_rates_match_finite_differences(x in -120.0..120.0f64, y in -120.0..120.0f64,
        phi in -100.0..40.0f64, v in prop::array::uniform3(-500.0..500.0f64),
        a in prop::array::uniform3(-5e3..5e3f64)) {
        let r = planar();
        let p = [x, y, phi];
        prop_assume!(r.singularity(p).unwrap().serial > 0.3);
        check_rates(&r, p, v, a, 1e-5)?;
    }
}

/// Along the parabola p(t) = p + v t + a t²/2 at t = 0: q̇ and q̈ from the closed forms
/// against central differences of inverse(); J·v against q̇; J against ∂q/∂x.
fn check_rates<K: Kinematics>(
    r: &K,
    p: [f64; 3],
    v: [f64; 3],
    a: [f64; 3],
    rel: f64,
) -> Result<(), TestCaseError> {
    let at = |t: f64| [0, 1, 2].map(|k| p[k] + v[k] * t + 0.5 * a[k] * t * t);
    let q0 = r.inverse(p).unwrap();
    // Central differences at h and h/2, Richardson-extrapolated (error O(h⁴)).
    let diffs = |h: f64| -> Option<([f64; 3], [f64; 3])> {
        let qp = r.inverse(at(h)).ok()?;
        let qm = r.inverse(at(-h)).ok()?;
        Some((
            [0, 1, 2].map(|k| (qp[k] - qm[k]) / (2.0 * h)),
            [0, 1, 2].map(|k| (qp[k] - 2.0 * q0[k] + qm[k]) / (h * h)),
        ))
    };
    // Steps that move the pose about 0.01 mm, so the curvature near a singularity stays
    // small over the stencil.
    let speed: f64 =
        v.iter().map(|x| x.abs()).sum::<f64>() + a.iter().map(|x| x.abs()).sum::<f64>().sqrt();
    let h = 1e-2 / (1.0 + speed);
    let (Some((v1, a1)), Some((v2, a2))) = (diffs(2.0 * h), diffs(h)) else {
        return Ok(());
    };
    let j = r.joint_rates(p, v, a).unwrap();
    let jac = r.jacobian(p).unwrap();
    for k in 0..3 {
        let fd_v = (4.0 * v2[k] - v1[k]) / 3.0;
        let fd_a = (4.0 * a2[k] - a1[k]) / 3.0;
        let scale_v = 1.0 + j[1][k].abs() + v.iter().map(|x| x.abs()).sum::<f64>();
        let scale_a = 1.0 + j[2][k].abs() + a.iter().map(|x| x.abs()).sum::<f64>();
        prop_assert_eq!(j[0][k], q0[k]);
        prop_assert!(
            (fd_v - j[1][k]).abs() < rel * scale_v,
            "qd {} vs {}",
            fd_v,
            j[1][k]
        );
        prop_assert!(
            (fd_a - j[2][k]).abs() < 1e3 * rel * scale_a,
            "qdd {} vs {}",
            fd_a,
            j[2][k]
        );
        let jv: f64 = (0..3).map(|c| jac[k][c] * v[c]).sum();
        prop_assert!((jv - j[1][k]).abs() < 1e-9 * scale_v);
    }
    // Columns of J against central differences along each pose axis.
    let e = 1e-5;
    for c in 0..3 {
        let mut pp = p;
        let mut pm = p;
        pp[c] += e;
        pm[c] -= e;
        let (Ok(qp), Ok(qm)) = (r.inverse(pp), r.inverse(pm)) else {
            continue;
        };
        for k in 0..3 {
            let fd = (qp[k] - qm[k]) / (2.0 * e);
            prop_assert!(
                (fd - jac[k][c]).abs() < 1e-5 * (1.0 + fd.abs()),
                "J[{}][{}]",
                k,
                c
            );
        }
    }
    Ok(())
}

#[test]
fn spatial_serial_singularity_where_a_link_is_horizontal() {
    let r = paper();
    // Leg 3's foot is at x = R − r = 120.77 mm on y = 0: the link is horizontal when the
    // platform centre is L = 500 mm from it.
    let rho = 275.0 / 3f64.sqrt() - 38.0;
    let x_sing = rho - 500.0;
    let near = r.singularity([x_sing + 1e-6, 0.0, 0.0]).unwrap();
    assert!(near.serial < 1e-4, "{near:?}");
    assert!(r.condition([x_sing + 1e-6, 0.0, 0.0]).unwrap() > 1e4);
    let err = r.inverse([x_sing - 1e-3, 0.0, 0.0]).unwrap_err();
    match err {
        Error::Unreachable { leg, excess, .. } => {
            assert_eq!(leg, 3);
            assert!((excess - 1e-3).abs() < 1e-9, "{excess}");
        }
        other => panic!("{other:?}"),
    }
    let home = r.singularity([0.0, 0.0, -450.0]).unwrap();
    assert!(home.serial > 0.9 && home.parallel > 0.0);
}

/// Reachable grid points of z = 0 and their parallel measures.
fn parallel_grid(r: &SpatialPrp3, n: usize) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let x = -700.0 + 1400.0 * i as f64 / (n - 1) as f64;
            let y = -700.0 + 1400.0 * j as f64 / (n - 1) as f64;
            if let Ok(s) = r.singularity([x, y, 0.0]) {
                out.push((x, y, s.parallel));
            }
        }
    }
    out
}

#[test]
fn paper_robot_has_no_reachable_parallel_singularity() {
    // The carriages lie on the upper hemisphere of radius L about the platform centre; for
    // the paper's wide rail triangle their plane never passes through it: the measure
    // stays above 0.147 (an independent numpy scan gives the same minimum at the centre).
    let g = parallel_grid(&paper(), 141);
    let min = g.iter().map(|v| v.2).fold(f64::INFINITY, f64::min);
    assert!(g.len() > 3000 && min > 0.14 && min < 0.15, "{min}");
}

#[test]
fn spatial_parallel_singularity_where_both_forward_solutions_meet() {
    // Rails bunched at 0°, 10°, 20°: the links can become parallel to one plane. Where the
    // measure changes sign between neighbouring reachable points, bisect; there the
    // platform lies in the carriages' plane and the two forward solutions coincide.
    let mut params = prp3::paper::robot_params();
    params.leg_angles_deg = [0.0, 10.0, 20.0];
    let r = SpatialPrp3::new(params).unwrap();
    let meas = |x: f64, y: f64| r.singularity([x, y, 0.0]).map(|s| s.parallel);
    let mut seg = None;
    'outer: for i in 0..200 {
        let x = -600.0 + 6.0 * i as f64;
        for j in 0..200 {
            let y = -600.0 + 6.0 * j as f64;
            if let (Ok(a), Ok(b)) = (meas(x, y), meas(x + 6.0, y)) {
                if a * b < 0.0 && a.abs().min(b.abs()) > 1e-5 {
                    seg = Some((x, y));
                    break 'outer;
                }
            }
        }
    }
    let (x0, y) = seg.expect("a sign change of the parallel measure");
    let (mut lo, mut hi) = (x0, x0 + 6.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if meas(mid, y).unwrap().signum() == meas(lo, y).unwrap().signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let gap = |x: f64| {
        let s = r
            .forward_solutions(r.inverse([x, y, 0.0]).unwrap())
            .unwrap();
        (0..3)
            .map(|k| (s.assembled[k] - s.other[k]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    assert!(gap(lo) < 1e-3, "gap {} at ({lo}, {y})", gap(lo));
    let (pos, neg) = if meas(x0, y).unwrap() > 0.0 {
        (x0, x0 + 6.0)
    } else {
        (x0 + 6.0, x0)
    };
    assert!(gap(pos) > 10.0 * gap(lo), "{} vs {}", gap(pos), gap(lo));
    // Beyond it inverse() still answers (the other mode); a parallel limit refuses it.
    params.limits.min_parallel = 1e-5;
    let lim = SpatialPrp3::new(params).unwrap();
    assert!(lim.inverse([pos, y, 0.0]).is_ok());
    match lim.inverse([neg, y, 0.0]).unwrap_err() {
        Error::Unreachable { excess, detail, .. } => {
            assert!(excess > 1e-5 && detail.contains("parallel"), "{detail}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn planar_singularities_where_the_closed_forms_say() {
    let r = planar();
    // Serial: slots tilted 30° from radial lie along the tangential rails at φ = 60°, −120°.
    for phi in [60.0, -120.0] {
        assert!(matches!(
            r.inverse([0.0, 0.0, phi]).unwrap_err(),
            Error::Unreachable { .. }
        ));
        let near = r.singularity([0.0, 0.0, phi - 1e-6]).unwrap();
        assert!(near.serial < 1e-7, "{near:?}");
    }
    let home = r.singularity([0.0, 0.0, 0.0]).unwrap();
    assert!((home.serial - 30f64.to_radians().cos()).abs() < 1e-15 && home.parallel > 0.0);
    for q in r.inverse([0.0, 0.0, 0.0]).unwrap() {
        assert!(q.abs() < 1e-12);
    }
    // Parallel: the three constraint lines (through S_i along m_i) concurrent. Find a
    // sign change of the measure along x at φ = 30° and check the lines meet there.
    // The preset's 120° symmetry keeps Σ λ_i (sliders' slot offsets) independent of
    // translation, so its parallel measure has one sign per orientation and reaches 0
    // only with a serial singularity. Tilt one slot to break the symmetry, then scan
    // lines y = const at a few orientations for a sign change along x.
    let mut params = prp3::paper::planar_params();
    params.slot_angles_deg[2] += 50.0;
    let r = PlanarPrp3::new(params).unwrap();
    let mut hit = None;
    'scan: for phi in [0.0, 20.0, -40.0, -80.0] {
        for j in 0..41 {
            let y = -400.0 + 20.0 * j as f64;
            for i in 0..400 {
                let a = -400.0 + 2.0 * i as f64;
                let (Ok(sa), Ok(sb)) =
                    (r.singularity([a, y, phi]), r.singularity([a + 2.0, y, phi]))
                else {
                    continue;
                };
                if sa.parallel * sb.parallel < 0.0 && sa.serial > 0.1 && sb.serial > 0.1 {
                    hit = Some((a, y, phi));
                    break 'scan;
                }
            }
        }
    }
    let (x0, y, phi) = hit.expect("a parallel singularity in the scanned region");
    let meas = |x: f64| r.singularity([x, y, phi]).unwrap().parallel;
    let (mut lo, mut hi) = (x0, x0 + 2.0);
    let s_lo = meas(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if meas(mid).signum() == s_lo.signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let pose = [lo, y, phi];
    let q = r.inverse(pose).unwrap();
    let s = r.slider_points(q);
    let (sn, cs) = phi.to_radians().sin_cos();
    let m: Vec<[f64; 2]> = r
        .params()
        .slot_angles_deg
        .iter()
        .map(|a| {
            let n = [-(a.to_radians().sin()), a.to_radians().cos()];
            [cs * n[0] - sn * n[1], sn * n[0] + cs * n[1]]
        })
        .collect();
    // Intersection of lines 1 and 2, then distance of line 3 from it.
    let (d1, d2) = (m[0], m[1]);
    let den = d1[0] * d2[1] - d1[1] * d2[0];
    let w = [s[1][0] - s[0][0], s[1][1] - s[0][1]];
    let t1 = (w[0] * d2[1] - w[1] * d2[0]) / den;
    let x = [s[0][0] + t1 * d1[0], s[0][1] + t1 * d1[1]];
    let off = ((x[0] - s[2][0]) * m[2][1] - (x[1] - s[2][1]) * m[2][0]).abs();
    assert!(off < 1e-6, "lines miss by {off} mm at {pose:?}");
    // And the two forward solutions meet there.
    let sol = r.forward_solutions(q).unwrap();
    assert!((sol.assembled[0] - sol.other[0]).abs() < 1e-3);
}

#[test]
fn batch_calls_match_single_calls_and_name_the_failing_sample() {
    let r = paper();
    let poses: Vec<f64> = (0..300)
        .flat_map(|i| {
            let t = i as f64 / 300.0;
            [300.0 - 600.0 * t, 20.0 * t, -450.0 + 25.0 * t]
        })
        .collect();
    let mut q = vec![0.0; poses.len()];
    r.inverse_rows(&poses, &mut q).unwrap();
    for i in 0..300 {
        let p = [poses[3 * i], poses[3 * i + 1], poses[3 * i + 2]];
        assert_eq!(
            r.inverse(p).unwrap(),
            [q[3 * i], q[3 * i + 1], q[3 * i + 2]]
        );
    }
    let mut bad = poses.clone();
    bad[3 * 17] = 900.0;
    match r.inverse_rows(&bad, &mut q).unwrap_err() {
        Error::Unreachable {
            leg, index, excess, ..
        } => {
            assert_eq!(index, 17);
            assert!((1..=3).contains(&leg) && excess > 0.0);
        }
        other => panic!("{other:?}"),
    }
    bad[3 * 17] = f64::NAN;
    match r.inverse_rows(&bad, &mut q).unwrap_err() {
        Error::InvalidParameter { name, .. } => assert_eq!(name, "pose[17][0]"),
        other => panic!("{other:?}"),
    }
    // Rates: same answer as the per-sample closed form; the failing time is named.
    let vel = vec![100.0; poses.len()];
    let acc = vec![-50.0; poses.len()];
    let t: Vec<f64> = (0..300).map(|i| i as f64 * 0.001).collect();
    let (mut a, mut b, mut c) = (q.clone(), q.clone(), q.clone());
    r.joint_rates_rows(Some(&t), &poses, &vel, &acc, &mut a, &mut b, &mut c)
        .unwrap();
    let one = r
        .joint_rates([poses[30], poses[31], poses[32]], [100.0; 3], [-50.0; 3])
        .unwrap();
    assert_eq!([a[30], a[31], a[32]], one[0]);
    assert_eq!([b[30], b[31], b[32]], one[1]);
    assert_eq!([c[30], c[31], c[32]], one[2]);
    let mut bad = poses.clone();
    bad[3 * 250] = -900.0;
    match r
        .joint_rates_rows(Some(&t), &bad, &vel, &acc, &mut a, &mut b, &mut c)
        .unwrap_err()
    {
        Error::Unreachable { index, time, .. } => {
            assert_eq!(index, 250);
            assert_eq!(time, Some(0.25));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn stroke_limits_are_enforced_with_leg_and_excess() {
    let mut params = prp3::paper::robot_params();
    params.limits = Limits {
        stroke: [[-200.0, 0.0], [-200.0, 0.0], [-200.0, 10.0]],
        ..Limits::default()
    };
    let r = SpatialPrp3::new(params).unwrap();
    // q3 ≈ 14.8 mm at the paper's start point: 4.8 mm above leg 3's maximum.
    match r.inverse([305.0, 0.0, -450.0]).unwrap_err() {
        Error::Unreachable { leg, excess, .. } => {
            assert_eq!(leg, 3);
            let q3 = paper().inverse([305.0, 0.0, -450.0]).unwrap()[2];
            assert!((excess - (q3 - 10.0)).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    let mut q = vec![0.0; 3];
    assert!(r.inverse_rows(&[305.0, 0.0, -450.0], &mut q).is_err());
}

#[test]
fn bad_geometry_names_the_parameter() {
    let name = |e: Error| match e {
        Error::InvalidParameter { name, .. } => name,
        other => panic!("{other:?}"),
    };
    let base = prp3::paper::robot_params();
    let with = |f: &dyn Fn(&mut SpatialParams)| {
        let mut p = base;
        f(&mut p);
        SpatialPrp3::new(p).unwrap_err()
    };
    assert_eq!(name(with(&|p| p.link_length = 0.0)), "link_length");
    assert_eq!(name(with(&|p| p.link_length = f64::NAN)), "link_length");
    assert_eq!(name(with(&|p| p.link_length = 100.0)), "link_length");
    assert_eq!(name(with(&|p| p.rail_radius = -1.0)), "rail_radius");
    assert_eq!(
        name(with(&|p| p.platform_radius = 200.0)),
        "platform_radius"
    );
    assert_eq!(
        name(with(&|p| p.leg_angles_deg = [0.0, 0.0, 90.0])),
        "leg_angles_deg"
    );
    assert_eq!(
        name(with(&|p| p.transmission = Transmission { deg_per_mm: 0.0 })),
        "transmission (deg_per_mm)"
    );
    assert_eq!(
        name(with(&|p| p.limits.stroke[1] = [5.0, 1.0])),
        "stroke[1] (leg 2)"
    );
    assert_eq!(name(with(&|p| p.limits.min_serial = 1.0)), "min_serial");
    let r = paper();
    assert_eq!(
        name(r.inverse([f64::INFINITY, 0.0, 0.0]).unwrap_err()),
        "pose[0]"
    );
    assert_eq!(name(r.forward([0.0, 0.0, f64::NAN]).unwrap_err()), "q[2]");
    // Carriages so far apart in height that no platform point is 500 mm from all three.
    assert_eq!(name(r.forward([0.0, 0.0, 2000.0]).unwrap_err()), "q");
    assert_eq!(
        name(planar().forward(planar_unassemblable()).unwrap_err()),
        "q"
    );
}

#[test]
fn leg_reference_matches_the_batch_and_applies_the_transmission_once() {
    let path = prp3::paper::gate_path().unwrap();
    let mut params = prp3::paper::robot_params();
    params.transmission = Transmission::new(2.5).unwrap();
    let r = SpatialPrp3::new(params).unwrap();
    let leg3 = LegReference::new(path.clone(), &r, 3).unwrap();
    let t = 0.137;
    let [p, v, a] = path.eval(t);
    let all = r.joint_rates(p, v, a).unwrap();
    let j = leg3.joint(t).unwrap();
    assert_eq!((j.q, j.q_dot, j.q_ddot), (all[0][2], all[1][2], all[2][2]));
    let m = leg3.motor(t).unwrap();
    assert_eq!(
        (m.q, m.q_dot, m.q_ddot),
        (2.5 * j.q, 2.5 * j.q_dot, 2.5 * j.q_ddot)
    );
    assert!(LegReference::new(path.clone(), &r, 0).is_err());
    // A path out of reach names the time.
    let far = prp3::planner::GatePath::new(
        prp3::planner::Profile::Quintic,
        [305.0, 0.0, -450.0],
        [905.0, 0.0, -450.0],
        25.0,
        25.0,
        [0.1, 0.2, 0.1],
        [0.0, 0.0],
    )
    .unwrap();
    let leg1 = LegReference::new(far, std::sync::Arc::new(paper()), 1).unwrap();
    match leg1.joint(0.4).unwrap_err() {
        Error::Unreachable { time, .. } => assert_eq!(time, Some(0.4)),
        other => panic!("{other:?}"),
    }
}

/// Slider positions for which no platform orientation fits the three slots: with
/// q3 = 0, q1 and q2 make the φ-dependent part of the forward-kinematics determinant
/// D(φ) = Σ k_i (S_i·m_i(φ) − b_i·n_i) vanish, leaving the constant −Σ k_i b_i·n_i ≠ 0.
fn planar_unassemblable() -> [f64; 3] {
    let p = prp3::paper::planar_params();
    let dir = |deg: f64| [deg.to_radians().cos(), deg.to_radians().sin()];
    let n = p.slot_angles_deg.map(|a| {
        let e = dir(a);
        [-e[1], e[0]]
    });
    let d = p.rail_angles_deg.map(dir);
    let cr = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
    let dt = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    let k = [cr(n[1], n[2]), cr(n[2], n[0]), cr(n[0], n[1])];
    // α = Σ k_i (A_i + q_i d_i)·n_i, β = −Σ k_i (A_i + q_i d_i) × n_i.
    let a0: f64 = (0..3).map(|i| k[i] * dt(p.rail_points[i], n[i])).sum();
    let b0: f64 = (0..3).map(|i| -k[i] * cr(p.rail_points[i], n[i])).sum();
    let (a1, a2) = (k[0] * dt(d[0], n[0]), k[1] * dt(d[1], n[1]));
    let (b1, b2) = (-k[0] * cr(d[0], n[0]), -k[1] * cr(d[1], n[1]));
    let det = a1 * b2 - a2 * b1;
    let q1 = (-a0 * b2 + a2 * b0) / det;
    let q2 = (-a1 * b0 + a0 * b1) / det;
    [q1, q2, 0.0]
}

#[test]
fn chunked_batches_report_global_indices_and_honour_cancel() {
    use prp3::interrupt::{Flag, Never};
    use prp3::kinematics::batch;
    let r = paper();
    let n = 3 * batch::CHUNK + 17;
    let mut pose: Vec<f64> = (0..n)
        .flat_map(|i| [(i % 500) as f64 - 250.0, 0.0, -450.0])
        .collect();
    let mut q = vec![0.0; 3 * n];
    batch::inverse(&r, &pose, &mut q, &Never).unwrap();
    assert_eq!(
        r.inverse([pose[3 * 1234], 0.0, -450.0]).unwrap()[2],
        q[3 * 1234 + 2]
    );
    let bad = 2 * batch::CHUNK + 5;
    pose[3 * bad] = 2000.0;
    match batch::inverse(&r, &pose, &mut q, &Never).unwrap_err() {
        Error::Unreachable { index, .. } => assert_eq!(index, bad),
        other => panic!("{other:?}"),
    }
    pose[3 * bad + 1] = f64::NAN;
    match batch::inverse(&r, &pose, &mut q, &Never).unwrap_err() {
        Error::InvalidParameter { name, .. } => assert_eq!(name, format!("pose[{bad}][1]")),
        other => panic!("{other:?}"),
    }
    // Rates: the time of the failing sample comes from `t` at the global index.
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let z = vec![0.0; 3 * n];
    let (mut a, mut b, mut c) = (z.clone(), z.clone(), z.clone());
    pose[3 * bad + 1] = 0.0;
    match batch::joint_rates(&r, Some(&t), &pose, &z, &z, &mut a, &mut b, &mut c, &Never)
        .unwrap_err()
    {
        Error::Unreachable { index, time, .. } => {
            assert_eq!(index, bad);
            assert_eq!(time, Some(t[bad]));
        }
        other => panic!("{other:?}"),
    }
    let flag = Flag::new();
    flag.raise();
    assert_eq!(
        batch::inverse(&r, &pose, &mut q, &flag).unwrap_err(),
        Error::Interrupted
    );
    // Ragged buffers are refused, not indexed out of bounds.
    assert!(batch::inverse(&r, &pose[..7], &mut q[..6], &Never).is_err());
    assert!(r.inverse_rows(&pose[..6], &mut q[..3]).is_err());
}

#[test]
fn carriages_below_branch_round_trips_and_mirrors_the_paper_robot() {
    let mut params = prp3::paper::robot_params();
    params.branch = prp3::kinematics::Branch::CarriagesBelow;
    let below = SpatialPrp3::new(params).unwrap();
    let above = paper();
    for p in [
        [305.0, 0.0, -450.0],
        [-100.0, 80.0, 20.0],
        [0.0, -300.0, 0.0],
    ] {
        let qa = above.inverse(p).unwrap();
        let qb = below.inverse(p).unwrap();
        for k in 0..3 {
            // Mirror about the platform's height: q_above − z = z − q_below.
            assert!((qa[k] - p[2] - (p[2] - qb[k])).abs() < 1e-12);
        }
        let back = below.forward(qb).unwrap();
        for k in 0..3 {
            assert!((back[k] - p[k]).abs() < 1e-9, "{back:?} vs {p:?}");
        }
        assert!(below.singularity(p).unwrap().parallel > 0.0);
        // The carriages-above joint values are not a carriages-below configuration here.
        if let Ok(x) = below.forward(qa) {
            let q = below.inverse(x).unwrap();
            for k in 0..3 {
                assert!((q[k] - qa[k]).abs() < 1e-7);
            }
        }
    }
}
