//! The textbook planar 3-PRP: three actuated sliders on fixed base rails (the P), a
//! revolute joint on each slider (the R), and a passive prismatic joint (a slot) fixed in
//! the platform through which each revolute joint slides (the second P).
//!
//! Leg i: rail through A_i with unit direction d_i, slider at S_i = A_i + q_i·d_i; slot i
//! through the platform point b_i with unit direction e_i (platform frame), normal
//! n_i = e_i rotated by +90°. With the pose (x, y, φ) and m_i = R(φ)·n_i, the leg's one
//! constraint is that S_i lies on the slot line:
//!
//! (S_i − P − R(φ) b_i) · m_i = 0  ⇔  q_i = (P + R(φ) b_i − A_i)·m_i / (d_i·m_i).
//!
//! **Units**: x, y, q in mm; φ in degrees (poses, Jacobian columns in mm/deg, rates in
//! deg/s, deg/s²). Forward kinematics returns φ wrapped to (−180°, 180°].
//!
//! Forward kinematics in closed form: for fixed φ the three slot conditions are linear in
//! P, and they are consistent only where a 3×3 determinant vanishes; its 2×2 minors of
//! the rotated slot normals are rotation invariant, so it reduces to
//! α cos φ + β sin φ + γ = 0: at most two assembly modes, distinguished by the sign of
//! det J_x (the determinant's φ-derivative is −det J_x at each root).

use super::{check_finite, unreachable, ForwardSolutions, Kinematics, Limits, Singularity};
use super::{condition_number, Transmission};
use crate::error::{finite, positive, Error, Result};

/// The working assembly mode: the sign of det J_x (J_x rows
/// [m_i, ((S_i − P) × m_i)/ℓ]). The two forward solutions always have opposite signs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AssemblyMode {
    /// det J_x > 0.
    #[default]
    Positive,
    /// det J_x < 0.
    Negative,
}

impl AssemblyMode {
    /// +1 or −1.
    pub fn sign(self) -> f64 {
        match self {
            AssemblyMode::Positive => 1.0,
            AssemblyMode::Negative => -1.0,
        }
    }
    /// `"positive"` or `"negative"`.
    pub fn name(self) -> &'static str {
        match self {
            AssemblyMode::Positive => "positive",
            AssemblyMode::Negative => "negative",
        }
    }
    /// Parse [`AssemblyMode::name`].
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "positive" => Ok(AssemblyMode::Positive),
            "negative" => Ok(AssemblyMode::Negative),
            other => Err(Error::invalid("mode", other, "'positive' or 'negative'")),
        }
    }
}

/// Geometry and options of a [`PlanarPrp3`] (plain data; [`PlanarPrp3::new`] validates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarParams {
    /// Point A_i of each rail where q_i = 0, base frame, mm.
    pub rail_points: [[f64; 2]; 3],
    /// Direction of each rail (angle of d_i from +x), deg.
    pub rail_angles_deg: [f64; 3],
    /// A point b_i of each slot line, platform frame, mm.
    pub slot_points: [[f64; 2]; 3],
    /// Direction of each slot (angle of e_i from the platform's x axis), deg.
    pub slot_angles_deg: [f64; 3],
    /// Characteristic length ℓ (mm, > 0) that makes rotation commensurate with
    /// translation in the condition number and the parallel measure (φ in rad × ℓ).
    pub length_scale: f64,
    /// The working assembly mode chosen by forward kinematics.
    pub mode: AssemblyMode,
    /// Stroke and singularity limits checked by inverse kinematics.
    pub limits: Limits,
    /// Joint → motor mapping.
    pub transmission: Transmission,
}

/// The planar 3-PRP (see the module docs). Pose = (x mm, y mm, φ deg); q = slider
/// positions along the rails, mm.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarPrp3 {
    params: PlanarParams,
    a: [[f64; 2]; 3],
    d: [[f64; 2]; 3],
    b: [[f64; 2]; 3],
    n: [[f64; 2]; 3],
    /// c_i = b_i·n_i: the slot line's offset from the platform origin.
    c: [f64; 3],
    /// k_i = n_j × n_k (cyclic): cofactors of the forward-kinematics determinant.
    k: [f64; 3],
}

fn unit(deg: f64) -> [f64; 2] {
    let r = deg.to_radians();
    [r.cos(), r.sin()]
}
fn rot(c: f64, s: f64, v: [f64; 2]) -> [f64; 2] {
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}
fn dot2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
fn cross2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
/// a rotated by +90°.
fn perp(a: [f64; 2]) -> [f64; 2] {
    [-a[1], a[0]]
}
fn det3(r: [[f64; 3]; 3]) -> f64 {
    r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0])
}

/// Per-pose quantities shared by the inverse, the Jacobian and the rates.
struct Leg {
    m: [f64; 2],
    /// d_i·m_i: zero at a serial singularity.
    dm: f64,
    /// q_i, mm.
    q: f64,
    /// Slider position S_i − P, mm.
    sp: [f64; 2],
}

impl PlanarPrp3 {
    /// Validate `params` and build the robot. Refused: non-finite numbers, a
    /// non-positive length scale, and slot directions that leave the forward kinematics
    /// undetermined (all three slots parallel).
    pub fn new(params: PlanarParams) -> Result<Self> {
        let p = params;
        for i in 0..3 {
            for k in 0..2 {
                finite(&format!("rail_points[{i}][{k}]"), p.rail_points[i][k])?;
                finite(&format!("slot_points[{i}][{k}]"), p.slot_points[i][k])?;
            }
            finite(&format!("rail_angles_deg[{i}]"), p.rail_angles_deg[i])?;
            finite(&format!("slot_angles_deg[{i}]"), p.slot_angles_deg[i])?;
        }
        positive("length_scale", p.length_scale, "mm")?;
        p.limits.validate()?;
        p.transmission.validate()?;
        let d = p.rail_angles_deg.map(unit);
        let n = p.slot_angles_deg.map(|a| perp(unit(a)));
        let k = [cross2(n[1], n[2]), cross2(n[2], n[0]), cross2(n[0], n[1])];
        if k.iter().all(|v| v.abs() < 1e-6) {
            return Err(Error::invalid(
                "slot_angles_deg",
                format!("{:?}", p.slot_angles_deg),
                "slot directions not all parallel (the platform would be free to slide)",
            ));
        }
        let c = [0, 1, 2].map(|i| dot2(p.slot_points[i], n[i]));
        Ok(PlanarPrp3 {
            params,
            a: p.rail_points,
            d,
            b: p.slot_points,
            n,
            c,
            k,
        })
    }

    /// The parameters the robot was built from.
    pub fn params(&self) -> &PlanarParams {
        &self.params
    }

    /// Slider positions S_i (mm, base frame) for joint values `q` (mm).
    pub fn slider_points(&self, q: [f64; 3]) -> [[f64; 2]; 3] {
        [0, 1, 2].map(|i| {
            [
                self.a[i][0] + q[i] * self.d[i][0],
                self.a[i][1] + q[i] * self.d[i][1],
            ]
        })
    }

    fn legs(&self, pose: [f64; 3]) -> Result<[Leg; 3]> {
        check_finite("pose", pose)?;
        let (s, c) = pose[2].to_radians().sin_cos();
        let p = [pose[0], pose[1]];
        let mut out = [0, 1, 2].map(|_| Leg {
            m: [0.0; 2],
            dm: 0.0,
            q: 0.0,
            sp: [0.0; 2],
        });
        for i in 0..3 {
            let m = rot(c, s, self.n[i]);
            let dm = dot2(self.d[i], m);
            if dm.abs() < 1e-12 {
                return Err(unreachable(
                    i,
                    0.0,
                    format!(
                        "serial singularity: rail {} is parallel to its slot (|sin| of the angle \
                         between them {:.3e}); no finite slider position",
                        i + 1,
                        dm.abs()
                    ),
                ));
            }
            let rb = rot(c, s, self.b[i]);
            let r = [p[0] + rb[0] - self.a[i][0], p[1] + rb[1] - self.a[i][1]];
            let q = dot2(r, m) / dm;
            let sp = [
                self.a[i][0] + q * self.d[i][0] - p[0],
                self.a[i][1] + q * self.d[i][1] - p[1],
            ];
            out[i] = Leg { m, dm, q, sp };
        }
        Ok(out)
    }

    /// The constraint Jacobians of J_x·ẋ = J_q·q̇ at `pose`: J_x rows
    /// [m_i, (S_i − P) × m_i · π/180] (φ column per degree, mm/deg) and the diagonal of
    /// J_q (d_i·m_i, dimensionless). J = J_q⁻¹·J_x; J_q singular = serial singularity,
    /// J_x singular = parallel singularity.
    pub fn constraint_jacobians(&self, pose: [f64; 3]) -> Result<([[f64; 3]; 3], [f64; 3])> {
        let legs = self.legs(pose)?;
        Ok((
            Self::jx(&legs, std::f64::consts::PI / 180.0),
            [legs[0].dm, legs[1].dm, legs[2].dm],
        ))
    }

    /// J_x rows [m_i, ((S_i − P) × m_i) · scale] for a φ column scaled by `scale`.
    fn jx(legs: &[Leg; 3], scale: f64) -> [[f64; 3]; 3] {
        [0, 1, 2].map(|i| {
            let l = &legs[i];
            [l.m[0], l.m[1], cross2(l.sp, l.m) * scale]
        })
    }

    fn measures(&self, legs: &[Leg; 3]) -> (Singularity, usize) {
        let mut worst = 0;
        for i in 1..3 {
            if legs[i].dm.abs() < legs[worst].dm.abs() {
                worst = i;
            }
        }
        let jx = Self::jx(legs, 1.0 / self.params.length_scale);
        let norms: f64 = jx
            .iter()
            .map(|r| (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt())
            .product();
        (
            Singularity {
                serial: legs[worst].dm.abs(),
                parallel: self.params.mode.sign() * det3(jx) / norms,
            },
            worst,
        )
    }

    fn checked(&self, pose: [f64; 3]) -> Result<[Leg; 3]> {
        let legs = self.legs(pose)?;
        let q = [legs[0].q, legs[1].q, legs[2].q];
        let lim = &self.params.limits;
        lim.check_stroke(q)?;
        if lim.min_serial > 0.0 || lim.min_parallel > 0.0 {
            let (m, worst) = self.measures(&legs);
            lim.check_singularity(m, worst)?;
        }
        Ok(legs)
    }

    /// Wrap an angle in degrees to (−180, 180].
    fn wrap_deg(a: f64) -> f64 {
        let w = a.rem_euclid(360.0);
        if w > 180.0 {
            w - 360.0
        } else {
            w
        }
    }
}

impl Kinematics for PlanarPrp3 {
    fn inverse(&self, pose: [f64; 3]) -> Result<[f64; 3]> {
        let l = self.checked(pose)?;
        Ok([l[0].q, l[1].q, l[2].q])
    }

    fn forward_solutions(&self, q: [f64; 3]) -> Result<ForwardSolutions> {
        check_finite("q", q)?;
        let s = self.slider_points(q);
        // (S_i − P)·m_i(φ) = c_i for all i is consistent in P only where
        // D(φ) = Σ k_i (S_i·m_i(φ) − c_i) = α cos φ + β sin φ + γ vanishes (the 2×2
        // minors of the m_i are rotation invariant): at most two solutions.
        let (mut al, mut be, mut ga) = (0.0, 0.0, 0.0);
        for i in 0..3 {
            al += self.k[i] * dot2(s[i], self.n[i]);
            be -= self.k[i] * cross2(s[i], self.n[i]);
            ga -= self.k[i] * self.c[i];
        }
        let amp = al.hypot(be);
        let scale = s
            .iter()
            .map(|p| p[0].abs().max(p[1].abs()))
            .fold(self.params.length_scale, f64::max);
        if amp <= 1e-12 * scale {
            return Err(Error::invalid(
                "q",
                crate::error::triple_mm(q),
                "joint positions with a determined platform orientation (here every or no \
                 orientation satisfies the three slots)",
            ));
        }
        // At a parallel singularity the two roots merge and rounding can put |ratio| a
        // hair above 1: accept that much and clamp.
        let ratio = -ga / amp;
        if !(ratio.abs() <= 1.0 + 1e-10) {
            return Err(Error::invalid(
                "q",
                crate::error::triple_mm(q),
                format!(
                    "joint positions the legs can assemble at: the three slot conditions need \
                     |cos(φ − ψ)| = {:.6} > 1",
                    ratio.abs()
                ),
            ));
        }
        let psi = be.atan2(al);
        let delta = ratio.clamp(-1.0, 1.0).acos();
        let mut sols = [[0.0; 3]; 2];
        let mut dets = [0.0; 2];
        for (j, phi) in [psi + delta, psi - delta].into_iter().enumerate() {
            let (sn, cs) = phi.sin_cos();
            // Least squares over the three consistent equations m_i·P = S_i·m_i − c_i.
            let (mut a11, mut a12, mut a22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for i in 0..3 {
                let m = rot(cs, sn, self.n[i]);
                let r = dot2(s[i], m) - self.c[i];
                a11 += m[0] * m[0];
                a12 += m[0] * m[1];
                a22 += m[1] * m[1];
                r1 += m[0] * r;
                r2 += m[1] * r;
            }
            let det = a11 * a22 - a12 * a12;
            let x = (a22 * r1 - a12 * r2) / det;
            let y = (a11 * r2 - a12 * r1) / det;
            sols[j] = [x, y, Self::wrap_deg(phi.to_degrees())];
            // det J_x (unscaled rows [m_i, (S_i − P) × m_i]) decides the assembly mode.
            let rows = [0, 1, 2].map(|i| {
                let m = rot(cs, sn, self.n[i]);
                [m[0], m[1], cross2([s[i][0] - x, s[i][1] - y], m)]
            });
            dets[j] = det3(rows);
        }
        let first = dets[0] * self.params.mode.sign() >= dets[1] * self.params.mode.sign();
        let (assembled, other) = if first {
            (sols[0], sols[1])
        } else {
            (sols[1], sols[0])
        };
        Ok(ForwardSolutions { assembled, other })
    }

    fn jacobian(&self, pose: [f64; 3]) -> Result<[[f64; 3]; 3]> {
        let legs = self.legs(pose)?;
        let jx = Self::jx(&legs, std::f64::consts::PI / 180.0);
        Ok([0, 1, 2].map(|i| jx[i].map(|v| v / legs[i].dm)))
    }

    fn joint_rates(
        &self,
        pose: [f64; 3],
        pose_dot: [f64; 3],
        pose_ddot: [f64; 3],
    ) -> Result<[[f64; 3]; 3]> {
        check_finite("pose_dot", pose_dot)?;
        check_finite("pose_ddot", pose_ddot)?;
        let legs = self.checked(pose)?;
        let (sn, cs) = pose[2].to_radians().sin_cos();
        let w = pose_dot[2].to_radians();
        let wd = pose_ddot[2].to_radians();
        let mut out = [[0.0; 3]; 3];
        for i in 0..3 {
            // q = N/D with N = r·m, D = d·m, r = P + R b − A; dm/dφ = E m, d²m/dφ² = −m.
            let l = &legs[i];
            let m = l.m;
            let em = perp(m);
            let rb = rot(cs, sn, self.b[i]);
            let erb = perp(rb);
            let r = [
                pose[0] + rb[0] - self.a[i][0],
                pose[1] + rb[1] - self.a[i][1],
            ];
            let rd = [pose_dot[0] + w * erb[0], pose_dot[1] + w * erb[1]];
            let rdd = [
                pose_ddot[0] + wd * erb[0] - w * w * rb[0],
                pose_ddot[1] + wd * erb[1] - w * w * rb[1],
            ];
            let nd = dot2(rd, m) + w * dot2(r, em);
            let ndd = dot2(rdd, m) + 2.0 * w * dot2(rd, em) + wd * dot2(r, em) - w * w * dot2(r, m);
            let dd = w * dot2(self.d[i], em);
            let ddd = wd * dot2(self.d[i], em) - w * w * l.dm;
            let q = l.q;
            let qd = (nd - q * dd) / l.dm;
            let qdd = (ndd - 2.0 * qd * dd - q * ddd) / l.dm;
            out[0][i] = q;
            out[1][i] = qd;
            out[2][i] = qdd;
        }
        Ok(out)
    }

    fn singularity(&self, pose: [f64; 3]) -> Result<Singularity> {
        let legs = self.legs(pose)?;
        Ok(self.measures(&legs).0)
    }

    /// Condition number of J_q⁻¹·J_x with the φ column taken per (rad × ℓ), so that it is
    /// dimensionless (the raw Jacobian mixes mm/mm and mm/deg).
    fn condition(&self, pose: [f64; 3]) -> Result<f64> {
        let legs = self.legs(pose)?;
        let jx = Self::jx(&legs, 1.0 / self.params.length_scale);
        Ok(condition_number(
            [0, 1, 2].map(|i| jx[i].map(|v| v / legs[i].dm)),
        ))
    }

    fn transmission(&self) -> Transmission {
        self.params.transmission
    }

    fn pose_labels(&self) -> [&'static str; 3] {
        ["x (mm)", "y (mm)", "phi (deg)"]
    }
}
