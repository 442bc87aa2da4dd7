//! The paper's robot read as a spatial translational 3-PRP (paper-notes §2): three
//! vertical rails at the vertices of an equilateral triangle, a carriage on each (the
//! actuated prismatic joint), joined to the platform by a link of constant length. The
//! platform only translates, so each leg reduces to one sphere constraint
//!
//! (a_i,x − x)² + (a_i,y − y)² + (q_i − z)² = L²,
//!
//! with a_i = (R − r)(cos θ_i, sin θ_i) the rail moved inwards by the platform radius.
//! Everything below (inverse, Jacobian, rates, forward as three-sphere intersection)
//! follows from this equation in closed form.

use super::{
    at_sample, check_finite, check_rows, put, row, unreachable, ForwardSolutions, Kinematics,
    Limits, Singularity, Transmission,
};
use crate::error::{finite, non_negative, positive, Error, Result};

/// Which side of the platform the carriages stand on. The paper's robot hangs its
/// platform below the carriages: [`Branch::CarriagesAbove`] (q_i = z + w_i).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Branch {
    /// q_i = z + √(L² − d_i²): carriages above the platform (the paper's robot).
    #[default]
    CarriagesAbove,
    /// q_i = z − √(L² − d_i²): carriages below the platform.
    CarriagesBelow,
}

impl Branch {
    /// +1 for carriages above, −1 below.
    pub fn sign(self) -> f64 {
        match self {
            Branch::CarriagesAbove => 1.0,
            Branch::CarriagesBelow => -1.0,
        }
    }
    /// `"carriages_above"` or `"carriages_below"`.
    pub fn name(self) -> &'static str {
        match self {
            Branch::CarriagesAbove => "carriages_above",
            Branch::CarriagesBelow => "carriages_below",
        }
    }
    /// Parse [`Branch::name`].
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "carriages_above" => Ok(Branch::CarriagesAbove),
            "carriages_below" => Ok(Branch::CarriagesBelow),
            other => Err(Error::invalid(
                "branch",
                other,
                "'carriages_above' or 'carriages_below'",
            )),
        }
    }
}

/// Geometry and options of a [`SpatialPrp3`], plain data so a Monte Carlo sweep can
/// perturb any field; [`SpatialPrp3::new`] validates it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialParams {
    /// Circumradius R of the triangle of rails, mm (the paper's side BC = 275 mm gives
    /// R = 275/√3 = 158.77 mm; see [`SpatialParams::rail_radius_from_side`]).
    pub rail_radius: f64,
    /// Link length L, mm (> 0).
    pub link_length: f64,
    /// Circumradius r of the platform's joint triangle, mm (≥ 0, < R).
    pub platform_radius: f64,
    /// Angle of each leg's rail about +z from +x, deg, in leg order 1, 2, 3.
    pub leg_angles_deg: [f64; 3],
    /// The inverse-kinematics branch (which side the carriages stand on).
    pub branch: Branch,
    /// Stroke and singularity limits checked by inverse kinematics.
    pub limits: Limits,
    /// Joint → motor mapping.
    pub transmission: Transmission,
}

impl SpatialParams {
    /// Circumradius of an equilateral triangle of side `side`: side/√3 (mm).
    pub fn rail_radius_from_side(side: f64) -> f64 {
        side / 3f64.sqrt()
    }
    /// Side of the rail triangle when it is equilateral: R·√3 (mm).
    pub fn rail_side(&self) -> f64 {
        self.rail_radius * 3f64.sqrt()
    }
}

/// The spatial translational 3-PRP (see the module docs). Pose = platform centre
/// (x, y, z) mm; q = carriage heights, mm.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialPrp3 {
    params: SpatialParams,
    /// Rail foot points moved inwards by the platform radius, mm.
    ax: [f64; 3],
    ay: [f64; 3],
    l2: f64,
    sigma: f64,
    /// Sign that makes the parallel measure positive in the working mode.
    mode_sign: f64,
    /// (min_serial·L)²: the smallest w² inverse kinematics accepts (0 without a limit).
    w2_min: f64,
}

impl SpatialPrp3 {
    /// Validate `params` and build the robot.
    ///
    /// Refused: non-finite or non-positive lengths, a platform radius not below the rail
    /// radius, rail angles whose feet are (nearly) collinear (two equal angles included:
    /// the platform would be free to move), and a geometry that cannot assemble (link no
    /// longer than R − r, so no pose reaches all three rails).
    pub fn new(params: SpatialParams) -> Result<Self> {
        let p = params;
        positive("rail_radius", p.rail_radius, "mm")?;
        positive("link_length", p.link_length, "mm")?;
        non_negative("platform_radius", p.platform_radius, "mm")?;
        if p.platform_radius >= p.rail_radius {
            return Err(Error::invalid(
                "platform_radius",
                p.platform_radius,
                format!("in [0, rail_radius = {} mm)", p.rail_radius),
            ));
        }
        let rho = p.rail_radius - p.platform_radius;
        if p.link_length <= rho {
            return Err(Error::invalid(
                "link_length",
                p.link_length,
                format!("> rail_radius − platform_radius = {rho} mm, or the legs cannot assemble"),
            ));
        }
        for (i, &a) in p.leg_angles_deg.iter().enumerate() {
            finite(&format!("leg_angles_deg[{i}]"), a)?;
        }
        p.limits.validate()?;
        p.transmission.validate()?;
        let (mut ax, mut ay) = ([0.0; 3], [0.0; 3]);
        for i in 0..3 {
            let th = p.leg_angles_deg[i].to_radians();
            ax[i] = rho * th.cos();
            ay[i] = rho * th.sin();
        }
        // Twice the signed area of the rail triangle over its largest possible value
        // (3√3/2·ρ² for an equilateral one): near 0 when the rails are (nearly) collinear,
        // and the legs then leave the platform free to move (a parallel singularity
        // everywhere).
        let area2 = (ax[1] - ax[0]) * (ay[2] - ay[0]) - (ax[2] - ax[0]) * (ay[1] - ay[0]);
        let rel = area2 / (1.5 * 3f64.sqrt() * rho * rho);
        if rel.abs() < 1e-3 {
            return Err(Error::invalid(
                "leg_angles_deg",
                format!("{:?}", p.leg_angles_deg),
                "three distinct angles whose rails are not collinear (a triangle of non-zero area)",
            ));
        }
        let sigma = p.branch.sign();
        let w2_min = (p.limits.min_serial * p.link_length).powi(2);
        Ok(SpatialPrp3 {
            params,
            ax,
            ay,
            l2: p.link_length * p.link_length,
            sigma,
            mode_sign: rel.signum() * sigma,
            w2_min,
        })
    }

    /// The parameters the robot was built from.
    pub fn params(&self) -> &SpatialParams {
        &self.params
    }

    /// The effective rail foot points a_i (mm): rails moved inwards by the platform radius.
    pub fn foot_points(&self) -> [[f64; 2]; 3] {
        [0, 1, 2].map(|i| [self.ax[i], self.ay[i]])
    }

    /// The constraint Jacobians of J_x·ẋ = J_q·q̇ at `pose`: J_x (rows (a_i − p)_xy and
    /// s_i = q_i − z, mm) and the diagonal of J_q (s_i, mm). J = J_q⁻¹·J_x.
    pub fn constraint_jacobians(&self, pose: [f64; 3]) -> Result<([[f64; 3]; 3], [f64; 3])> {
        let (dx, dy, s) = self.extents(pose)?;
        Ok(([0, 1, 2].map(|i| [dx[i], dy[i], s[i]]), s))
    }

    /// w_i² = L² − d_i² of each leg (mm²): d_i is the horizontal distance from rail to
    /// platform joint; w_i the link's vertical extent.
    #[inline(always)]
    fn w2(&self, p: [f64; 3]) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let mut dx = [0.0; 3];
        let mut dy = [0.0; 3];
        let mut w2 = [0.0; 3];
        for i in 0..3 {
            dx[i] = self.ax[i] - p[0];
            dy[i] = self.ay[i] - p[1];
            w2[i] = self.l2 - dx[i] * dx[i] - dy[i] * dy[i];
        }
        (dx, dy, w2)
    }

    /// Signed vertical extents s_i = q_i − z (mm) after the reach check.
    fn extents(&self, p: [f64; 3]) -> Result<([f64; 3], [f64; 3], [f64; 3])> {
        check_finite("pose", p)?;
        let (dx, dy, w2) = self.w2(p);
        let mut s = [0.0; 3];
        for i in 0..3 {
            if !(w2[i] > 0.0) {
                let d = (dx[i] * dx[i] + dy[i] * dy[i]).sqrt();
                return Err(unreachable(
                    i,
                    d - self.params.link_length,
                    format!(
                        "link {} too short: horizontal distance from its rail to the platform \
                         joint {} mm ≥ link length {} mm (excess in mm)",
                        i + 1,
                        crate::error::num(d, 6),
                        self.params.link_length
                    ),
                ));
            }
            s[i] = self.sigma * w2[i].sqrt();
        }
        Ok((dx, dy, s))
    }

    fn measures(&self, dx: [f64; 3], dy: [f64; 3], s: [f64; 3]) -> (Singularity, usize) {
        let l = self.params.link_length;
        let mut worst = 0;
        for i in 1..3 {
            if s[i].abs() < s[worst].abs() {
                worst = i;
            }
        }
        // Rows (dx, dy, s)_i are the constraint gradients (the links), each of length L.
        let det = dx[0] * (dy[1] * s[2] - s[1] * dy[2]) - dy[0] * (dx[1] * s[2] - s[1] * dx[2])
            + s[0] * (dx[1] * dy[2] - dy[1] * dx[2]);
        (
            Singularity {
                serial: s[worst].abs() / l,
                parallel: self.mode_sign * det / (l * l * l),
            },
            worst,
        )
    }

    fn checked(&self, p: [f64; 3]) -> Result<([f64; 3], [f64; 3], [f64; 3])> {
        let (dx, dy, s) = self.extents(p)?;
        let q = [p[2] + s[0], p[2] + s[1], p[2] + s[2]];
        self.params.limits.check_stroke(q)?;
        let lim = &self.params.limits;
        if lim.min_serial > 0.0 || lim.min_parallel > 0.0 {
            let (m, worst) = self.measures(dx, dy, s);
            lim.check_singularity(m, worst)?;
        }
        Ok((dx, dy, s))
    }

    /// The error of a forward solution with carriage `i` on the wrong side (kept out of
    /// line: formatting in the hot path slows forward kinematics twofold).
    #[cold]
    #[inline(never)]
    fn wrong_side(&self, q: [f64; 3], p: [f64; 3], i: usize) -> Error {
        Error::invalid(
            "q",
            crate::error::triple_mm(q),
            format!(
                "joint positions of the {} branch: carriage {} would stand {} mm on the \
                 wrong side of the platform",
                self.params.branch.name(),
                i + 1,
                crate::error::num((q[i] - p[2]).abs(), 6)
            ),
        )
    }

    /// True when the branch-free kernels may be trusted without the per-pose checks: no
    /// parallel limit (the kernels test reach, stroke and the serial limit themselves).
    fn fast_ok(&self) -> bool {
        self.params.limits.min_parallel == 0.0
    }
}

impl Kinematics for SpatialPrp3 {
    fn inverse(&self, pose: [f64; 3]) -> Result<[f64; 3]> {
        let (_, _, s) = self.checked(pose)?;
        Ok([pose[2] + s[0], pose[2] + s[1], pose[2] + s[2]])
    }

    fn forward_solutions(&self, q: [f64; 3]) -> Result<ForwardSolutions> {
        check_finite("q", q)?;
        // Three-sphere intersection: the platform centre lies at distance L from each
        // c_i = (a_i, q_i). All radii are equal, so the solutions sit on the normal of the
        // plane of the c_i through their circumcentre, at ±h with h² = L² − ρ².
        let c = [0, 1, 2].map(|i| [self.ax[i], self.ay[i], q[i]]);
        let u = sub(c[1], c[0]);
        let v = sub(c[2], c[0]);
        let n = cross(u, v);
        let n2 = dot(n, n);
        // The rails are not collinear (checked at construction), so n ≠ 0.
        let uu = dot(u, u);
        let vv = dot(v, v);
        let w = add(scale(cross(v, n), uu), scale(cross(n, u), vv));
        let off = scale(w, 0.5 / n2);
        let cc = add(c[0], off);
        let rho2 = dot(off, off);
        // At a parallel singularity h = 0 and rounding can make h² a hair negative.
        let h2 = self.l2 - rho2;
        if !(h2 >= -1e-12 * self.l2) {
            let excess = rho2.sqrt() - self.params.link_length;
            return Err(Error::invalid(
                "q",
                crate::error::triple_mm(q),
                format!(
                    "joint positions the legs can assemble at: the carriages' circumradius \
                     exceeds the link length {} mm by {excess:.6} mm",
                    self.params.link_length
                ),
            ));
        }
        let h = h2.max(0.0).sqrt();
        let nh = scale(n, h / n2.sqrt());
        // det[c_i − p] = (c_1 − p)·n = ∓h|n| at p = cc ± h n̂: cc − h n̂ has det > 0.
        let minus = sub(cc, nh);
        let plus = add(cc, nh);
        let (assembled, other) = if self.mode_sign > 0.0 {
            (minus, plus)
        } else {
            (plus, minus)
        };
        Ok(ForwardSolutions { assembled, other })
    }

    /// The assembled solution, refused when it does not belong to the robot's branch (a
    /// carriage on the wrong side of the platform): then no pose of this robot has these
    /// joint values, and inverse(forward(q)) would not give q back.
    fn forward(&self, q: [f64; 3]) -> Result<[f64; 3]> {
        let p = self.forward_solutions(q)?.assembled;
        for i in 0..3 {
            if !(self.sigma * (q[i] - p[2]) > 0.0) {
                return Err(self.wrong_side(q, p, i));
            }
        }
        Ok(p)
    }

    fn jacobian(&self, pose: [f64; 3]) -> Result<[[f64; 3]; 3]> {
        let (dx, dy, s) = self.extents(pose)?;
        Ok([0, 1, 2].map(|i| [dx[i] / s[i], dy[i] / s[i], 1.0]))
    }

    #[inline]
    fn joint_rates(
        &self,
        pose: [f64; 3],
        pose_dot: [f64; 3],
        pose_ddot: [f64; 3],
    ) -> Result<[[f64; 3]; 3]> {
        check_finite("pose_dot", pose_dot)?;
        check_finite("pose_ddot", pose_ddot)?;
        let (dx, dy, s) = self.checked(pose)?;
        Ok(rates(pose, pose_dot, pose_ddot, dx, dy, s))
    }

    fn singularity(&self, pose: [f64; 3]) -> Result<Singularity> {
        let (dx, dy, s) = self.extents(pose)?;
        Ok(self.measures(dx, dy, s).0)
    }

    fn transmission(&self) -> Transmission {
        self.params.transmission
    }

    fn pose_labels(&self) -> [&'static str; 3] {
        ["x (mm)", "y (mm)", "z (mm)"]
    }

    fn inverse_rows(&self, pose: &[f64], q: &mut [f64]) -> Result<()> {
        let n = pose.len() / 3;
        check_rows(n, &[("pose", pose.len()), ("q", q.len())])?;
        if self.fast_ok() && self.inverse_kernel(pose, q) {
            return Ok(());
        }
        // Something failed (or a limit needs the full check): redo pose by pose so the
        // first failure is reported with its index.
        for i in 0..n {
            let qi = self
                .inverse(row(pose, i))
                .map_err(|e| at_sample(e, i, None))?;
            put(q, i, qi);
        }
        Ok(())
    }

    fn joint_rates_rows(
        &self,
        t: Option<&[f64]>,
        pose: &[f64],
        pose_dot: &[f64],
        pose_ddot: &[f64],
        q: &mut [f64],
        q_dot: &mut [f64],
        q_ddot: &mut [f64],
    ) -> Result<()> {
        let n = super::check_rate_rows(t, pose, [pose_dot, pose_ddot], [q, q_dot, q_ddot])?;
        if self.fast_ok() && self.rates_kernel(pose, pose_dot, pose_ddot, q, q_dot, q_ddot) {
            return Ok(());
        }
        for i in 0..n {
            let r = self
                .joint_rates(row(pose, i), row(pose_dot, i), row(pose_ddot, i))
                .map_err(|e| at_sample(e, i, t.map(|t| t[i])))?;
            put(q, i, r[0]);
            put(q_dot, i, r[1]);
            put(q_ddot, i, r[2]);
        }
        Ok(())
    }
}

impl SpatialPrp3 {
    /// Branch-free inverse kinematics over rows; false if any pose failed a check (the
    /// output is then to be recomputed pose by pose).
    fn inverse_kernel(&self, pose: &[f64], q: &mut [f64]) -> bool {
        let st = self.params.limits.stroke;
        let mut ok = true;
        for (p, qo) in pose.chunks_exact(3).zip(q.chunks_exact_mut(3)) {
            for i in 0..3 {
                let dx = self.ax[i] - p[0];
                let dy = self.ay[i] - p[1];
                let w2 = self.l2 - dx * dx - dy * dy;
                let qi = p[2] + self.sigma * w2.max(0.0).sqrt();
                ok &= (w2 > self.w2_min) & (qi >= st[i][0]) & (qi <= st[i][1]);
                ok &= qi.abs() < f64::INFINITY;
                qo[i] = qi;
            }
        }
        ok
    }

    /// Branch-free q, q̇, q̈ over rows; false if any sample failed a check.
    fn rates_kernel(
        &self,
        pose: &[f64],
        pose_dot: &[f64],
        pose_ddot: &[f64],
        q: &mut [f64],
        q_dot: &mut [f64],
        q_ddot: &mut [f64],
    ) -> bool {
        let st = self.params.limits.stroke;
        let mut ok = true;
        let rows = pose
            .chunks_exact(3)
            .zip(pose_dot.chunks_exact(3))
            .zip(pose_ddot.chunks_exact(3))
            .zip(q.chunks_exact_mut(3))
            .zip(q_dot.chunks_exact_mut(3))
            .zip(q_ddot.chunks_exact_mut(3));
        for (((((p, pd), pdd), qo), qdo), qddo) in rows {
            for i in 0..3 {
                let dx = self.ax[i] - p[0];
                let dy = self.ay[i] - p[1];
                let w2 = self.l2 - dx * dx - dy * dy;
                let s = self.sigma * w2.max(0.0).sqrt();
                let inv = 1.0 / s;
                let g = dx * pd[0] + dy * pd[1];
                let sd = g * inv;
                let gd = dx * pdd[0] + dy * pdd[1] - pd[0] * pd[0] - pd[1] * pd[1];
                let qi = p[2] + s;
                let qd = pd[2] + sd;
                let qdd = pdd[2] + (gd - sd * sd) * inv;
                ok &= (w2 > self.w2_min) & (qi >= st[i][0]) & (qi <= st[i][1]);
                ok &= (qi.abs() < f64::INFINITY)
                    & (qd.abs() < f64::INFINITY)
                    & (qdd.abs() < f64::INFINITY);
                qo[i] = qi;
                qdo[i] = qd;
                qddo[i] = qdd;
            }
        }
        ok
    }
}

/// q, q̇, q̈ of the three legs from the signed extents s_i = q_i − z (all non-zero):
/// with g = d·ṗ_h (d = a_i − p_h), ṡ = g/s, q̇ = ż + ṡ, and from ġ = d·p̈_h − |ṗ_h|²,
/// q̈ = z̈ + (ġ − ṡ²)/s.
#[inline(always)]
fn rates(
    p: [f64; 3],
    pd: [f64; 3],
    pdd: [f64; 3],
    dx: [f64; 3],
    dy: [f64; 3],
    s: [f64; 3],
) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        // Same operations as `rates_kernel`, so batch and single calls agree bit for bit.
        let inv = 1.0 / s[i];
        let g = dx[i] * pd[0] + dy[i] * pd[1];
        let sd = g * inv;
        let gd = dx[i] * pdd[0] + dy[i] * pdd[1] - pd[0] * pd[0] - pd[1] * pd[1];
        out[0][i] = p[2] + s[i];
        out[1][i] = pd[2] + sd;
        out[2][i] = pdd[2] + (gd - sd * sd) * inv;
    }
    out
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
