//! The gain-scheduled continuous loop by the trapezoidal rule (Tustin), with the gains
//! held over each step. The method and its accuracy are described in
//! `docs/servo-methods.md`; in short: with the gains held, the closed loop is
//! X' = A(K) X + f(t) with X = [x, ∫ε, z] and A(K) = A_f + p qᵀ, a fixed matrix plus a
//! rank-one term, so a step solves (I − h/2 A) X⁺ = (I + h/2 A) X + h/2 (f + f⁺) by
//! Sherman–Morrison on the fixed M = I − h/2 A_f: X⁺ = y₀ + T₁ M⁻¹B + T₂ M⁻¹e_z with
//! y₀ = N X + (h/2) γ M⁻¹e_∫ε, N = M⁻¹(I + h/2 A_f), and only the two scalars T₁, T₂
//! depend on the gains. A saturated step (the limit read at the step's start and held)
//! changes the integrator's row by the anti-windup scheme, solved the same way.

// Index loops over the loop's states read as the matrix algebra they implement.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

use super::config::{AntiWindup, EcSource, IntegralForm};
use super::drive::{Inputs, Signals, Step, MAX_LANES};
use super::gains::{rest_gains, ErrorRate, GainLaw};
use super::noise::Xoshiro256pp;
use super::reference::Reference;
use super::run::Servo;
use super::schedule::GainSchedule;
use super::value::{dot, matvec, Value};
use crate::error::{Error, Result};

/// Everything the trapezoidal step needs for one run, in balanced coordinates (public for
/// the benches' hand-written loop of the same arithmetic).
#[allow(missing_docs)]
pub struct Setup<const M: usize> {
    pub ce: SVector<f64, M>,
    pub cth: SVector<f64, M>,
    pub cw: SVector<f64, M>,
    pub cwa: SVector<f64, M>,
    pub cwb: f64,
    pub d: DVector<f64>,
    pub nmat: SMatrix<f64, M, M>,
    pub wb: SVector<f64, M>,
    pub wz: SVector<f64, M>,
    pub wzp: SVector<f64, M>,
    /// c_eᵀ N, and c_e·M⁻¹B, c_e·M⁻¹e_z, c_e·M⁻¹e_∫ε.
    pub cen: SVector<f64, M>,
    pub cewb: f64,
    pub cewz: f64,
    pub cewzp: f64,
    pub hh: f64,
    pub xs: SVector<f64, M>,
    pub u0: f64,
}

/// The fixed part A_f of the loop, the speed error's row c_e and the columns B, e_z of
/// the rank-one terms, in the loop's own coordinates.
fn fixed_part<const M: usize>(
    servo: &Servo,
) -> (SMatrix<f64, M, M>, SVector<f64, M>, SVector<f64, M>) {
    let (n, g, p) = (M - 2, servo.gains(), servo.plant());
    let (izp, iz) = (n, n + 1);
    let mut ce = SVector::<f64, M>::zeros();
    let mut bx = SVector::<f64, M>::zeros();
    let mut af = SMatrix::<f64, M, M>::zeros();
    for j in 0..n {
        ce[j] = -(g.kpp * p.ss.c[j] + p.c_w[j]);
        bx[j] = p.ss.b[j];
        af[(izp, j)] = -p.ss.c[j];
        for i in 0..n {
            af[(i, j)] = p.ss.a[(i, j)];
        }
    }
    ce[izp] = g.kpi;
    if servo.config().integral_form == IntegralForm::GainInside {
        // u contains z directly: B e_zᵀ.
        for i in 0..n {
            af[(i, iz)] += p.ss.b[i];
        }
    } else {
        // z' = e: e_z c_eᵀ.
        for j in 0..M {
            af[(iz, j)] += ce[j];
        }
    }
    (af, ce, bx)
}

/// Build the step's constants and the initial state of one run on `reference`.
pub fn setup<const M: usize>(
    servo: &Servo,
    schedule: &dyn GainSchedule,
    reference: &dyn Reference,
) -> Result<Setup<M>> {
    let c = servo.config();
    let (g, p) = (servo.gains(), servo.plant());
    let inside = c.integral_form == IntegralForm::GainInside;
    let (n, h) = (M - 2, c.step_s);
    let (izp, iz) = (n, n + 1);
    let (mut af, mut ce, mut bx) = fixed_part::<M>(servo);
    let (mut cth, mut cw, mut cwa) = (SVector::zeros(), SVector::zeros(), SVector::zeros());
    let cwa_v = p.ss.a.transpose() * &p.c_w;
    for j in 0..n {
        (cth[j], cw[j], cwa[j]) = (p.ss.c[j], p.c_w[j], cwa_v[j]);
    }
    let (mut ez, mut ezp) = (SVector::<f64, M>::zeros(), SVector::<f64, M>::zeros());
    (ez[iz], ezp[izp]) = (1.0, 1.0);
    // Work in balanced coordinates X = D X̃ (D from the closed loop at the gains at
    // rest): the loop mixes states of very different scales, and with M = I − A h/2 and
    // ‖A‖h ≫ 1 the per-step rounding would otherwise accumulate over 10⁶ steps.
    let rest = rest_gains(servo, g, schedule);
    let (pr, qr) = if inside {
        (bx * rest.kp + ez * rest.ki, ce)
    } else {
        let mut qv = ce * rest.kp;
        qv[iz] += rest.ki;
        (bx, qv)
    };
    let a_rest = af + pr * qr.transpose();
    let mut a_dyn = DMatrix::from_iterator(M, M, a_rest.iter().copied());
    let d = super::lti::balance_in_place(&mut a_dyn);
    for i in 0..M {
        for j in 0..M {
            af[(i, j)] *= d[j] / d[i];
        }
        // Columns (states) scale by 1/d, rows (outputs) by d.
        (bx[i], ez[i], ezp[i]) = (bx[i] / d[i], ez[i] / d[i], ezp[i] / d[i]);
        (ce[i], cth[i], cw[i], cwa[i]) = (ce[i] * d[i], cth[i] * d[i], cw[i] * d[i], cwa[i] * d[i]);
    }
    let hh = h / 2.0;
    let eye = SMatrix::<f64, M, M>::identity();
    let dm = DMatrix::from_iterator(M, M, (eye - af * hh).iter().copied());
    let minv_d = dm
        .lu()
        .try_inverse()
        .ok_or_else(|| Error::invalid("step_s", h, "a step for which I − A·h/2 is invertible"))?;
    let minv = SMatrix::<f64, M, M>::from_iterator(minv_d.iter().copied());
    let nmat = minv * (eye + af * hh);
    let (wb, wz, wzp) = (minv * bx, minv * ez, minv * ezp);
    let cen = nmat.transpose() * ce;
    let (x0, u0) = servo.rest_state(reference)?;
    let mut xs = SVector::<f64, M>::zeros();
    for j in 0..n {
        xs[j] = x0[j];
    }
    xs[iz] = servo.rest_integral(u0, c.integral_form)?;
    for i in 0..M {
        xs[i] /= d[i];
    }
    Ok(Setup {
        ce,
        cth,
        cw,
        cwa,
        cwb: p.c_w.dot(&p.ss.b),
        d,
        nmat,
        wb,
        wz,
        wzp,
        cen,
        cewb: ce.dot(&wb),
        cewz: ce.dot(&wz),
        cewzp: ce.dot(&wzp),
        hh,
        xs,
        u0,
    })
}

/// The options a step reads, off unless set (each a well-predicted branch).
struct Options<T> {
    inside: bool,
    /// Encoder resolution, deg (`quantised`: any lane's > 0).
    quant: T,
    quantised: bool,
    /// Noise sds (deg, deg/s) and each lane's stream (`noisy`: any sd > 0).
    angle_sd: T,
    speed_sd: T,
    rng: Vec<Xoshiro256pp>,
    noisy: bool,
    /// Feedforward gains (`kv_on`, `ka_on`: any lane's ≠ 0).
    kv: T,
    ka: T,
    kv_on: bool,
    ka_on: bool,
    /// Measurement errors (quantisation or noise) on; acceleration feedforward or a load.
    measured: bool,
    extra: bool,
    /// Actuator limit (∞: none), its anti-windup scheme and back-calculation gain.
    limit: T,
    limited: bool,
    anti_windup: AntiWindup,
    kb: T,
}

/// The trapezoidal method's constants and state, for one run or a batch's lanes.
pub(crate) struct Trapezoidal<'a, T, const M: usize> {
    ce: [T; M],
    cth: [T; M],
    cw: [T; M],
    cwa: [T; M],
    cen: [T; M],
    wb: [T; M],
    wz: [T; M],
    wzp: [T; M],
    ncols: [[T; M]; M],
    cwb: T,
    cewb: T,
    cewz: T,
    cewzp: T,
    dz: T,
    hh: f64,
    kpp: T,
    kpi: T,
    law: GainLaw<'a, T>,
    rate: ErrorRate<T>,
    opts: Options<T>,
    /// Steps between fuzzy updates.
    every: usize,
    /// Half the fuzzy update interval, s.
    hf2: f64,
    /// The state at the start.
    initial: State<T, M>,
}

/// What one step carries to the next: the loop's states X (balanced coordinates), the
/// gains in use, the last controller output, the rate at the last update and the steps
/// left to the next. A plain value the driver keeps in registers.
#[derive(Clone, Copy)]
pub(crate) struct State<T, const M: usize> {
    xs: [T; M],
    kp: T,
    ki: T,
    uprev: T,
    ec_prev: T,
    countdown: usize,
}

/// The step's values at its start that the advance reads.
struct Start<T> {
    cex: T,
    s_in: T,
    de: T,
    dth: T,
    u: T,
    clipped: T,
    freeze: T,
}

impl<'a, T: Value, const M: usize> Trapezoidal<'a, T, M> {
    /// The method for `servos` (one per lane, all of plant order M − 2) on `refs`, whose
    /// inputs at the start are `now`.
    pub(crate) fn new(
        servos: &[&Servo],
        schedule: &'a dyn GainSchedule,
        refs: &[&dyn Reference],
        now: &Inputs<T>,
    ) -> Result<Self> {
        let mut st = Vec::with_capacity(T::LANES);
        for l in 0..T::LANES {
            let i = l.min(servos.len() - 1);
            st.push(setup::<M>(servos[i], schedule, refs[i])?);
        }
        let s = &st;
        let lane = |l: usize| servos[l.min(servos.len() - 1)];
        let v = |f: &dyn Fn(&Setup<M>) -> f64| T::from_fn(|l| f(&s[l]));
        let col = |f: &dyn Fn(&Setup<M>, usize) -> f64| -> [T; M] {
            std::array::from_fn(|i| T::from_fn(|l| f(&s[l], i)))
        };
        let c = servos[0].config();
        let hf = c.step_s * c.fuzzy_every as f64;
        let mut m = Trapezoidal {
            ce: col(&|s, i| s.ce[i]),
            cth: col(&|s, i| s.cth[i]),
            cw: col(&|s, i| s.cw[i]),
            cwa: col(&|s, i| s.cwa[i]),
            cen: col(&|s, i| s.cen[i]),
            wb: col(&|s, i| s.wb[i]),
            wz: col(&|s, i| s.wz[i]),
            wzp: col(&|s, i| s.wzp[i]),
            ncols: std::array::from_fn(|j| {
                std::array::from_fn(|i| T::from_fn(|l| s[l].nmat[(i, j)]))
            }),
            cwb: v(&|s| s.cwb),
            cewb: v(&|s| s.cewb),
            cewz: v(&|s| s.cewz),
            cewzp: v(&|s| s.cewzp),
            dz: v(&|s| s.d[M - 1]),
            hh: s[0].hh,
            kpp: T::from_fn(|l| lane(l).gains().kpp),
            kpi: T::from_fn(|l| lane(l).gains().kpi),
            law: GainLaw::new(servos, schedule),
            rate: ErrorRate::new(servos, hf),
            opts: options(servos),
            every: c.fuzzy_every,
            hf2: 0.5 * hf,
            initial: State {
                xs: col(&|s, i| s.xs[i]),
                kp: T::from_fn(|l| lane(l).gains().kp),
                ki: T::from_fn(|l| lane(l).gains().ki),
                uprev: v(&|s| s.u0),
                ec_prev: T::splat(0.0),
                countdown: 0,
            },
        };
        // The rate at the first update, for the midpoint's extrapolation: that update's
        // own, so that the step needs no test for a first update.
        let x = m.initial;
        let (theta, w) = (dot(&m.cth, &x.xs), dot(&m.cw, &x.xs));
        m.initial.ec_prev = m.exact_rate(&x, theta, w, now);
        Ok(m)
    }

    /// The model's exact d/dt of the speed error at the step's start.
    #[inline(always)]
    fn exact_rate(&self, x: &State<T, M>, theta: T, w: T, now: &Inputs<T>) -> T {
        let wdot = self.cwb * x.uprev + dot(&self.cwa, &x.xs);
        let mut rate = self.kpp * (now.rd - w) + self.kpi * (now.r - theta);
        if self.opts.kv_on {
            rate = rate + self.opts.kv * now.rdd;
        }
        rate - wdot
    }

    /// Encoder quantisation and seeded noise, held over the step: (δθ, δw).
    #[inline(always)]
    fn measurement(&mut self, theta: T) -> (T, T) {
        let o = &mut self.opts;
        let (mut dth, mut dw) = (T::splat(0.0), T::splat(0.0));
        if o.quantised {
            dth = o.quant * (theta / o.quant).round() - theta;
            dth = T::select(o.quant.gt(T::splat(0.0)), dth, T::splat(0.0));
        }
        if o.noisy {
            let (mut na, mut ns) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
            for (l, r) in o.rng.iter_mut().enumerate() {
                (na[l], ns[l]) = (r.normal(), r.normal());
            }
            dth = dth + o.angle_sd * T::from_fn(|l| na[l]);
            dw = dw + o.speed_sd * T::from_fn(|l| ns[l]);
        }
        (dth, dw)
    }

    /// [`Self::measurement`] out of line, for one lane: inline, it made the step 3 % slower
    /// with the option off (`c_peer`). A batch keeps it inline, for its vector forms.
    #[inline(never)]
    fn measurement_apart(&mut self, theta: T) -> (T, T) {
        self.measurement(theta)
    }

    /// The step's start: outputs, measurement, gains, controller output.
    #[inline(always)]
    fn start(&mut self, x: &mut State<T, M>, now: &Inputs<T>) -> (Start<T>, Signals<T>) {
        let theta = dot(&self.cth, &x.xs);
        let w = dot(&self.cw, &x.xs);
        let measured = self.opts.measured;
        let (dth, dw) = if measured {
            if T::LANES == 1 {
                self.measurement_apart(theta)
            } else {
                self.measurement(theta)
            }
        } else {
            (T::splat(0.0), T::splat(0.0))
        };
        // Measurement errors enter e = w_r − w_m as δe = −K_pp δθ − δw, and ∫ε as −δθ.
        let de = -(self.kpp * dth) - dw;
        // Off the chain from one state to the next: a zero gain adds nothing, no branch.
        let mut s_in = self.kpp * now.r + self.opts.kv * now.rd;
        if measured {
            s_in = s_in + de;
        }
        let cex = dot(&self.ce, &x.xs);
        let e = cex + s_in;
        let updated = self.law.fuzzy && x.countdown == 0;
        if updated {
            self.update_gains(x, e, theta, w, now);
        }
        if self.law.fuzzy {
            x.countdown -= 1;
        }
        let z = self.dz * x.xs[M - 1];
        let mut u = x.kp * e + if self.opts.inside { z } else { x.ki * z };
        if self.opts.ka_on {
            u = u + self.opts.ka * now.rdd;
        }
        // Saturation is read at the step's start and held over it (see `saturated`).
        let (mut clipped, mut freeze) = (T::splat(0.0), T::splat(0.0));
        if self.opts.limited {
            let lim = self.opts.limit;
            clipped = u.abs().gt(lim);
            let held = T::select(clipped, lim.copysign(u), u);
            // The held-back error pushes further into the limit.
            freeze = u.gt(held).eq(e.gt(T::splat(0.0)));
            u = held;
        }
        x.uprev = u;
        let sig = Signals {
            r: now.r,
            theta,
            w,
            wr: e + w,
            e,
            u,
            kp: x.kp,
            ki: x.ki,
            updated,
        };
        let st = Start {
            cex,
            s_in,
            de,
            dth,
            u,
            clipped,
            freeze,
        };
        (st, sig)
    }

    /// New gains at an update: held over the update interval; with the model's own rate
    /// read at its midpoint, e + (H/2)·ec and ec extrapolated from the last update.
    #[inline(always)]
    fn update_gains(&mut self, x: &mut State<T, M>, e: T, theta: T, w: T, now: &Inputs<T>) {
        let (eg, ecg) = match self.rate.source {
            EcSource::Analytic => {
                let ec = self.exact_rate(x, theta, w, now);
                let back = x.ec_prev;
                x.ec_prev = ec;
                (e + ec * self.hf2, ec + (ec - back) * 0.5)
            }
            EcSource::Difference => (e, self.rate.difference(e)),
        };
        (x.kp, x.ki) = self.law.gains(eg, ecg);
        x.countdown = self.every;
    }

    /// X⁺ from X, the step's start and the next inputs.
    #[inline(always)]
    fn advance(&self, x: &mut State<T, M>, st: &Start<T>, now: &Inputs<T>, next: &Inputs<T>) {
        let (hh, iz, o) = (self.hh, M - 1, &self.opts);
        let mut s_n = self.kpp * next.r + o.kv * next.rd;
        if o.measured {
            s_n = s_n + st.de;
        }
        // f = B_x (K_P s + k_a r̈ + d) + e_z (s or K_I s) + e_∫ε r; M⁻¹f by linearity.
        let ss = st.s_in + s_n;
        let mut alpha = x.kp * ss;
        let ka_rdd = o.ka * (now.rdd + next.rdd);
        let loads = now.load + next.load;
        if o.extra {
            alpha = alpha + ka_rdd;
            alpha = alpha + now.load;
            alpha = alpha + next.load;
        }
        let gamma = now.r + next.r - st.dth * 2.0;
        // The gain-free part y₀ = N X + (h/2) γ M⁻¹e_∫ε, and c_e·y₀ straight from X.
        let nx = matvec(&self.ncols, &x.xs);
        let hg = gamma * hh;
        let y0: [T; M] = std::array::from_fn(|i| nx[i] + self.wzp[i] * hg);
        let cey0 = dot(&self.cen, &x.xs) + self.cewzp * hg;
        let (kp, ki, cex) = (x.kp, x.ki, st.cex);
        let (mut t1, mut t2) = if o.inside {
            // p = K_P B + K_I e_z, q = c_e.
            let a = (alpha + kp * cex) * hh;
            let b = (ki * ss + ki * cex) * hh;
            let cey = cey0 + self.cewb * a + self.cewz * b;
            let fac = cey * hh / (T::splat(1.0) - (kp * self.cewb + ki * self.cewz) * hh);
            (a + kp * fac, b + ki * fac)
        } else {
            // p = B, q = K_P c_e + K_I d_z e_z.
            let dk = ki * self.dz;
            let a = (kp * cex + dk * x.xs[iz] + alpha) * hh;
            let b = ss * hh;
            let qwb = kp * self.cewb + dk * self.wb[iz];
            let qy = kp * cey0 + dk * y0[iz] + qwb * a + (kp * self.cewz + dk * self.wz[iz]) * b;
            (a + qy * hh / (T::splat(1.0) - qwb * hh), b)
        };
        if o.limited && T::any(st.clipped) {
            let step = Held {
                kp,
                ki,
                cex,
                cey0,
                zx: x.xs[iz],
                zy: y0[iz],
                u: st.u,
                loads,
                ss,
                freeze: st.freeze,
                ka_rdd,
            };
            let (s1, s2) = self.saturated(&step);
            t1 = T::select(st.clipped, s1, t1);
            t2 = T::select(st.clipped, s2, t2);
        }
        for i in 0..M {
            x.xs[i] = y0[i] + self.wb[i] * t1 + self.wz[i] * t2;
        }
    }
}

/// The options of `servos` (one per lane), as the step reads them.
fn options<T: Value>(servos: &[&Servo]) -> Options<T> {
    let lane = |l: usize| servos[l.min(servos.len() - 1)];
    let c = |l: usize| lane(l).config();
    let any = |f: &dyn Fn(usize) -> bool| (0..T::LANES).any(f);
    let sat = |l: usize| c(l).saturation;
    Options {
        inside: c(0).integral_form == IntegralForm::GainInside,
        quant: T::from_fn(|l| c(l).encoder_resolution_deg),
        quantised: any(&|l| c(l).encoder_resolution_deg > 0.0),
        angle_sd: T::from_fn(|l| c(l).angle_noise_deg),
        speed_sd: T::from_fn(|l| c(l).speed_noise_deg_s),
        rng: (0..T::LANES)
            .map(|l| Xoshiro256pp::new(c(l).seed))
            .collect(),
        noisy: any(&|l| c(l).angle_noise_deg > 0.0 || c(l).speed_noise_deg_s > 0.0),
        kv: T::from_fn(|l| lane(l).gains().kv),
        ka: T::from_fn(|l| lane(l).gains().ka),
        kv_on: any(&|l| lane(l).gains().kv != 0.0),
        ka_on: any(&|l| lane(l).gains().ka != 0.0),
        measured: any(&|l| {
            c(l).encoder_resolution_deg > 0.0
                || c(l).angle_noise_deg > 0.0
                || c(l).speed_noise_deg_s > 0.0
        }),
        extra: any(&|l| lane(l).gains().ka != 0.0 || c(l).load.is_some()),
        limit: T::from_fn(|l| sat(l).unwrap_or(f64::INFINITY)),
        limited: any(&|l| sat(l).is_some()),
        anti_windup: c(0).anti_windup,
        kb: T::from_fn(|l| c(l).back_calculation_gain),
    }
}

/// What a saturated step holds besides the method's constants: c_e·X, c_e·y₀, the
/// integrator's entries of X and y₀, the applied u = ±limit, the loads at both ends, the
/// sum s + s⁺ of the speed error's input, whether clamping holds the integrator, and
/// k_a (r̈ + r̈⁺).
struct Held<T> {
    kp: T,
    ki: T,
    cex: T,
    cey0: T,
    zx: T,
    zy: T,
    u: T,
    loads: T,
    ss: T,
    freeze: T,
    ka_rdd: T,
}

impl<T: Value, const M: usize> Trapezoidal<'_, T, M> {
    /// (T₁, T₂) of a saturated step, so that X⁺ = y₀ + T₁ M⁻¹B + T₂ M⁻¹e_z as in the
    /// linear step (the derivation is in `docs/servo-methods.md`).
    #[inline(never)]
    fn saturated(&self, st: &Held<T>) -> (T, T) {
        if self.opts.inside {
            return self.saturated_inside(st);
        }
        let (hh, iz) = (self.hh, M - 1);
        let (kp, ki) = (st.kp, st.ki);
        // The plant input is ±limit at both ends: the controller's rank-one term leaves.
        let t1 = (st.u * 2.0 + st.loads) * hh;
        let free = st.ss * hh;
        match self.opts.anti_windup {
            AntiWindup::Clamping => {
                // z' = 0: the fixed part minus e_z c_eᵀ, a rank-one change (p = e_z, q = −c_e).
                let t2a = -(st.cex * hh);
                let cey = st.cey0 + self.cewb * t1 + self.cewz * t2a;
                let held = t2a - cey * hh / (T::splat(1.0) + self.cewz * hh);
                (t1, T::select(st.freeze, held, free))
            }
            AntiWindup::BackCalculation => {
                // z' = e + (k_b/K_I)(u − u_raw): p = e_z, q = −(k_b K_P/K_I) c_e − k_b d_z e_z.
                let kb = self.opts.kb;
                let beta = kb * kp / ki;
                let gz = kb * self.dz;
                let input = -(beta * st.ss) + kb / ki * (st.u * 2.0 - st.ka_rdd);
                let t2a = (st.ss + input) * hh - (beta * st.cex + gz * st.zx) * hh;
                let qy = -(beta * (st.cey0 + self.cewb * t1 + self.cewz * t2a))
                    - gz * (st.zy + self.wb[iz] * t1 + self.wz[iz] * t2a);
                let qw = -(beta * self.cewz) - gz * self.wz[iz];
                let back = t2a + qy * hh / (T::splat(1.0) - qw * hh);
                (t1, T::select(ki.eq(T::splat(0.0)), free, back))
            }
            AntiWindup::None => (t1, free),
        }
    }

    /// [`Self::saturated`] with the gain inside the integral (u = K_P e + z, z' = K_I e):
    /// the fixed part itself feeds z to the plant, so a saturated step changes two rows
    /// and its two unknowns solve a 2 × 2 system.
    fn saturated_inside(&self, st: &Held<T>) -> (T, T) {
        let (hh, iz, dz) = (self.hh, M - 1, self.dz);
        let (wbz, wzz) = (self.wb[iz], self.wz[iz]);
        // T₁'s row: (1 + (h/2) d_z M⁻¹B_z) T₁ + (h/2) d_z M⁻¹e_z,z T₂ = r₁.
        let a11 = T::splat(1.0) + dz * hh * wbz;
        let a12 = dz * hh * wzz;
        let r1 = (st.u * 2.0 + st.loads - dz * (st.zx + st.zy)) * hh;
        let kb = match self.opts.anti_windup {
            AntiWindup::BackCalculation => self.opts.kb,
            _ => T::splat(0.0),
        };
        let beta = st.ki - kb * st.kp;
        let gz = kb * dz;
        let a21 = -((beta * self.cewb - gz * wbz) * hh);
        let a22 = T::splat(1.0) - (beta * self.cewz - gz * wzz) * hh;
        let r2 = (beta * (st.cex + st.ss + st.cey0) - gz * (st.zx + st.zy)
            + kb * (st.u * 2.0 - st.ka_rdd))
            * hh;
        let det = a11 * a22 - a12 * a21;
        let solved = ((r1 * a22 - a12 * r2) / det, (a11 * r2 - a21 * r1) / det);
        if self.opts.anti_windup == AntiWindup::Clamping {
            // Clamping, while the error pushes further into the limit: z' = 0.
            let frozen = (r1 / a11, T::splat(0.0));
            return (
                T::select(st.freeze, frozen.0, solved.0),
                T::select(st.freeze, frozen.1, solved.1),
            );
        }
        solved
    }
}

impl<T: Value, const M: usize> Step<T> for Trapezoidal<'_, T, M> {
    type State = State<T, M>;

    fn state(&self) -> State<T, M> {
        self.initial
    }

    #[inline(always)]
    fn step(
        &mut self,
        x: &mut State<T, M>,
        _t: f64,
        now: &Inputs<T>,
        next: Option<&Inputs<T>>,
    ) -> Signals<T> {
        let (st, sig) = self.start(x, now);
        if let Some(next) = next {
            self.advance(x, &st, now, next);
        }
        sig
    }

    #[inline(always)]
    fn finite(x: &State<T, M>) -> bool {
        x.xs.iter().all(|v| v.finite())
    }
}
