//! The cascade as matrices: the continuous closed loop (for the exact method), the
//! sampled loop's one-step map (for the stability check), and the search for the
//! largest stable step.
//!
//! Signals (all in motor degrees and seconds): reference r, angle θ = C_θ x, speed
//! w = C_w x with C_w = C_θ A (the plant has relative degree ≥ 2), position error
//! ε = r − θ, speed reference w_r = K_pp ε + K_pi ∫ε + k_v ṙ, speed error e = w_r − w,
//! controller output u = K_P e + K_I ∫e, plant input u + d (load).

use nalgebra::{DMatrix, DVector};

use super::lti::{discretise, spectral_abscissa, spectral_radius, Discretisation, StateSpace};
use crate::error::Result;

/// The plant realisation with its two output rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    /// Balanced realisation u → θ.
    pub ss: StateSpace,
    /// Speed row C_θ A.
    pub c_w: DVector<f64>,
}

impl Plant {
    /// From a realisation (which must have C·B = 0).
    pub fn new(ss: StateSpace) -> Self {
        let c_w = ss.a.transpose() * &ss.c;
        Plant { ss, c_w }
    }
    /// Number of states.
    pub fn order(&self) -> usize {
        self.ss.order()
    }
    /// The rest state with angle θ₀ and the input u₀ holding it there: solves
    /// A x + B u₀ = 0, C x = θ₀ (u₀ = 0 when the plant has an integrator).
    pub fn rest(&self, theta0: f64) -> Option<(DVector<f64>, f64)> {
        let n = self.order();
        let mut m = DMatrix::zeros(n + 1, n + 1);
        m.view_mut((0, 0), (n, n)).copy_from(&self.ss.a);
        m.view_mut((0, n), (n, 1)).copy_from(&self.ss.b);
        for j in 0..n {
            m[(n, j)] = self.ss.c[j];
        }
        let mut rhs = DVector::zeros(n + 1);
        rhs[n] = theta0;
        let sol = m.lu().solve(&rhs)?;
        if !sol.iter().all(|v| v.is_finite()) {
            return None;
        }
        Some((sol.rows(0, n).into_owned(), sol[n]))
    }
}

/// Fixed gains of the cascade.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Position PI proportional gain.
    pub kpp: f64,
    /// Position PI integral gain.
    pub kpi: f64,
    /// Speed PI proportional gain.
    pub kp: f64,
    /// Speed PI integral gain.
    pub ki: f64,
    /// Velocity feedforward gain.
    pub kv: f64,
    /// Acceleration feedforward gain.
    pub ka: f64,
}

/// The continuous closed loop X' = A X + B v with X = [x, ∫ε, ∫e] and inputs
/// v = [r, ṙ, r̈, d].
pub fn closed_loop(p: &Plant, g: &Gains) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = p.order();
    let a = &p.ss.a;
    let b = &p.ss.b;
    let c = &p.ss.c;
    let cw = &p.c_w;
    let m = n + 2;
    let mut acl = DMatrix::zeros(m, m);
    let mut bcl = DMatrix::zeros(m, 4);
    // e = −(K_pp C + C_w) x + K_pi z_p + K_pp r + k_v ṙ ; u = K_P e + K_I z_s + k_a r̈
    let e_x: DVector<f64> = -(c * g.kpp + cw);
    for i in 0..n {
        for j in 0..n {
            acl[(i, j)] = a[(i, j)] + b[i] * g.kp * e_x[j];
        }
        acl[(i, n)] = b[i] * g.kp * g.kpi;
        acl[(i, n + 1)] = b[i] * g.ki;
        bcl[(i, 0)] = b[i] * g.kp * g.kpp;
        bcl[(i, 1)] = b[i] * g.kp * g.kv;
        bcl[(i, 2)] = b[i] * g.ka;
        bcl[(i, 3)] = b[i];
    }
    for j in 0..n {
        acl[(n, j)] = -c[j];
        acl[(n + 1, j)] = e_x[j];
    }
    acl[(n + 1, n)] = g.kpi;
    bcl[(n, 0)] = 1.0;
    bcl[(n + 1, 0)] = g.kpp;
    bcl[(n + 1, 1)] = g.kv;
    (acl, bcl)
}

/// Largest real part of the continuous closed loop's poles, rad/s.
pub fn continuous_abscissa(p: &Plant, g: &Gains) -> f64 {
    spectral_abscissa(&closed_loop(p, g).0)
}

/// Structure of the sampled loop (for its one-step maps).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Plant and speed-loop step, s.
    pub h: f64,
    /// Position update every this many steps.
    pub position_every: usize,
    /// One-step computation delay.
    pub delay: bool,
    /// Discretisation of the plant under a held input.
    pub discretisation: Discretisation,
}

/// Spectral radius of the sampled loop with frozen gains over one position period
/// (the monodromy matrix), state [x, ∫ε, ∫e, w_r held, u previous].
pub fn sampled_radius(p: &Plant, g: &Gains, s: &Sampling) -> Result<f64> {
    let n = p.order();
    let bmat = DMatrix::from_column_slice(n, 1, p.ss.b.as_slice());
    let d = discretise(&p.ss.a, &bmat, s.h, s.discretisation)?;
    let gam = &d.gamma0 + &d.gamma1;
    let m = n + 4;
    let (izp, izs, iwr, iup) = (n, n + 1, n + 2, n + 3);
    let hp = s.h * s.position_every as f64;
    let step = |update: bool| -> DMatrix<f64> {
        let mut t = DMatrix::zeros(m, m);
        // The speed reference used this step, as a row over the old state.
        let mut wr = DVector::zeros(m);
        if update {
            for j in 0..n {
                wr[j] = -g.kpp * p.ss.c[j];
            }
            wr[izp] = g.kpi;
        } else {
            wr[iwr] = 1.0;
        }
        let mut e = wr.clone();
        for j in 0..n {
            e[j] -= p.c_w[j];
        }
        let mut u = &e * g.kp;
        u[izs] += g.ki;
        let mut ua = DVector::zeros(m);
        if s.delay {
            ua[iup] = 1.0;
        } else {
            ua.copy_from(&u);
        }
        for i in 0..n {
            for j in 0..n {
                t[(i, j)] = d.phi[(i, j)];
            }
            for j in 0..m {
                t[(i, j)] += gam[(i, 0)] * ua[j];
            }
        }
        // ∫ε
        t[(izp, izp)] = 1.0;
        if update {
            for j in 0..n {
                t[(izp, j)] = -hp * p.ss.c[j];
            }
        }
        // ∫e
        for j in 0..m {
            t[(izs, j)] = s.h * e[j];
        }
        t[(izs, izs)] += 1.0;
        for j in 0..m {
            t[(iwr, j)] = wr[j];
            t[(iup, j)] = u[j];
        }
        t
    };
    let hold = step(false);
    let mut mono = step(true);
    for _ in 1..s.position_every.min(100_000) {
        mono = &hold * &mono;
    }
    Ok(spectral_radius(&mono))
}

/// The largest h (to 0.1 %) at which every gain set in `gains` is stable, searched down
/// from `s.h` (halving) or up from it (doubling, at most 2⁴⁰ times), or `None` when none
/// is stable down to 2⁻⁶⁰ times `s.h`.
pub fn max_stable_step(p: &Plant, gains: &[Gains], s: &Sampling) -> Option<f64> {
    let stable = |h: f64| -> bool {
        let si = Sampling { h, ..*s };
        gains
            .iter()
            .all(|g| sampled_radius(p, g, &si).map(|r| r < 1.0).unwrap_or(false))
    };
    if gains
        .iter()
        .any(|g| continuous_abscissa(p, g).partial_cmp(&0.0) != Some(std::cmp::Ordering::Less))
    {
        return None;
    }
    let (mut lo, mut hi);
    if stable(s.h) {
        // Stable at the configured step: double until unstable.
        lo = s.h;
        hi = s.h * 2.0;
        let mut found = false;
        for _ in 0..40 {
            if !stable(hi) {
                found = true;
                break;
            }
            lo = hi;
            hi *= 2.0;
        }
        if !found {
            return Some(lo);
        }
    } else {
        hi = s.h;
        lo = s.h;
        let mut found = false;
        for _ in 0..60 {
            lo /= 2.0;
            if stable(lo) {
                found = true;
                break;
            }
            hi = lo;
        }
        if !found {
            return None;
        }
    }
    while hi / lo > 1.001 {
        let mid = (lo * hi).sqrt();
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}
