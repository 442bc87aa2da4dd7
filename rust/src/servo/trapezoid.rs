//! The gain-scheduled continuous loop by the trapezoidal rule (Tustin), for the fuzzy PI.
//!
//! Why: the paper's inner speed loop is a lightly damped oscillator (ζ ≈ 0.005 at
//! ≈ 6·10⁵ rad/s). An explicit scheme adds negative damping of order ωh/2, so the sampled
//! loop needs h ≲ 3·10⁻⁹ s once the fuzzy gains move (K_P ≈ 60…110). The trapezoidal
//! rule is A-stable and adds no artificial damping to an oscillator, so a step of
//! 10⁻⁷ s (60 samples per inner period) is stable and accurate.
//!
//! How: with the gains held over a step, the closed loop is X' = A(K) X + f(t) with
//! X = [x, ∫ε, z] and A(K) = A_f + p qᵀ, a fixed matrix plus a rank-one term
//! (gain outside the integral: p = B, q = K_P c_e + K_I e_z; gain inside: p = K_P B + K_I e_z,
//! q = c_e, where e = c_e·X + s is the speed error). One step solves
//! (I − h/2 A) X⁺ = (I + h/2 A) X + h/2 (f + f⁺) by Sherman–Morrison on the fixed
//! M = I − h/2 A_f, whose inverse is computed once. Written out, the step is
//! X⁺ = y₀ + T₁ M⁻¹B + T₂ M⁻¹e_z with y₀ = N X + (h/2) γ M⁻¹e_∫ε, N = M⁻¹(I + h/2 A_f):
//! the gains enter only the two scalars T₁, T₂. So y₀ (the 6 × 6 product) runs in
//! parallel with the chain X → e → lookup → gains → T, and c_e·y₀ comes from the row
//! c_eᵀN without waiting for y₀: about 80 multiply-adds a step, and a dependency chain
//! from one step to the next of a few dozen operations instead of four dot products in
//! a row.
//!
//! The gains hold over each fuzzy update interval H (one step by default). Read at the
//! interval's start they make the method first order in the gain path (measured: the
//! paper's joint-3 run converges as 4·10² deg/s × h, 3.7·10⁻⁵ deg at 10⁻⁷ s). With the
//! model's exact rate they are read at the midpoint instead, at e + (H/2)·ec and
//! ec + (ec − ec_prev)/2 (the rate extrapolated from the previous update): the same
//! runs then agree with a 1.25·10⁻⁸ s run to 8·10⁻⁷ deg at 10⁻⁷ s, 9.5·10⁻⁷ deg at
//! 2·10⁻⁷ s and 3·10⁻⁶ deg at 5·10⁻⁷ s. (At 10⁻⁶ s the explicit gain update makes the
//! paper's loop diverge.) With ec as a backward difference — what a drive computes — the
//! gains stay at the sample, as in the sampled loop.
//!
//! An actuator limit is read the same way: from u at the step's start, held over the
//! step. A saturated step applies u = ±limit at both ends, so the controller's rank-one
//! term leaves the loop, and the anti-windup scheme changes the integrator's row (see
//! `saturated`; with the gain inside the integral the fixed part's own z → u term leaves
//! too, and the step solves a 2 × 2 system, see `saturated_inside`): first order at the
//! instants the limit switches (measured: 5·10⁻⁸ deg from scipy's Radau on a saturating
//! 0.5 deg PI move at 2·10⁻⁷ s, 6·10⁻⁷ deg with back-calculation, either form,
//! `tests/test_servo.py`). The paper's loop chatters at the limit, so there each
//! saturated step acts alone; the same test on a well-damped motor, held at the limit for
//! 0.17 s, observes every term of the saturated step (a term scaled by 0.9 fails it):
//! 2·10⁻⁸ deg at 2.5·10⁻⁶ s, 5·10⁻⁷ deg with clamping.

#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

use super::config::{AntiWindup, Controller, EcSource, IntegralForm};
use super::reference::Reference;
use super::run::{
    diverged, scheduled_gains, ErrorRate, Response, Sample, Servo, Swings, DIVERGENCE_CHECK, FIELDS,
};
use super::schedule::GainSchedule;
use crate::error::{Error, Result};
use crate::interrupt::Cancel;

/// Everything the trapezoidal step needs, in balanced coordinates (public for the
/// benches' hand-written loop of the same arithmetic).
#[allow(missing_docs)]
pub struct Setup<const N: usize, const M: usize> {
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
    pub iz: usize,
}

/// Build the step's constants and the initial state for `reference`.
pub fn setup<const N: usize, const M: usize>(
    servo: &Servo,
    schedule: &dyn GainSchedule,
    reference: &dyn Reference,
) -> Result<Setup<N, M>> {
    let t0 = reference.start();
    let c = servo.config();
    let g = servo.gains();
    let p = servo.plant();
    let inside = c.integral_form == IntegralForm::GainInside;
    let tr = c.transmission;
    let h = c.step_s;
    let (izp, iz) = (N, N + 1);
    // c_e: e = c_e·X + s, s = K_pp r + k_v ṙ.
    let mut ce = SVector::<f64, M>::zeros();
    let mut bx = SVector::<f64, M>::zeros();
    let mut cth = SVector::<f64, M>::zeros();
    let mut cw = SVector::<f64, M>::zeros();
    let mut cwa = SVector::<f64, M>::zeros();
    let cwa_v = p.ss.a.transpose() * &p.c_w;
    for j in 0..N {
        ce[j] = -(g.kpp * p.ss.c[j] + p.c_w[j]);
        bx[j] = p.ss.b[j];
        cth[j] = p.ss.c[j];
        cw[j] = p.c_w[j];
        cwa[j] = cwa_v[j];
    }
    ce[izp] = g.kpi;
    let cwb = p.c_w.dot(&p.ss.b);
    let mut ez = SVector::<f64, M>::zeros();
    ez[iz] = 1.0;
    let mut ezp = SVector::<f64, M>::zeros();
    ezp[izp] = 1.0;
    // The fixed part A_f.
    let mut af = SMatrix::<f64, M, M>::zeros();
    for i in 0..N {
        for j in 0..N {
            af[(i, j)] = p.ss.a[(i, j)];
        }
    }
    for j in 0..N {
        af[(izp, j)] = -p.ss.c[j];
    }
    if inside {
        // u contains z directly: B e_zᵀ.
        for i in 0..N {
            af[(i, iz)] += p.ss.b[i];
        }
    } else {
        // z' = e: e_z c_eᵀ.
        for j in 0..M {
            af[(iz, j)] += ce[j];
        }
    }
    // Work in balanced coordinates X = D X̃ (D from the closed loop at the gains at
    // rest): the loop mixes states of very different scales, and with M = I − A h/2 and
    // ‖A‖h ≫ 1 the per-step rounding would otherwise accumulate over 10⁶ steps.
    let rest = servo.rest_gains(schedule);
    let mut a_rest = af;
    {
        let (pr, qr) = if inside {
            (bx * rest.kp + ez * rest.ki, ce)
        } else {
            let mut qv = ce * rest.kp;
            qv[iz] += rest.ki;
            (bx, qv)
        };
        a_rest += pr * qr.transpose();
    }
    let mut a_dyn = DMatrix::from_iterator(M, M, a_rest.iter().copied());
    let d = super::lti::balance_in_place(&mut a_dyn);
    for i in 0..M {
        for j in 0..M {
            af[(i, j)] *= d[j] / d[i];
        }
        // Columns (states) scale by 1/d, rows (outputs) by d.
        bx[i] /= d[i];
        ez[i] /= d[i];
        ezp[i] /= d[i];
        ce[i] *= d[i];
        cth[i] *= d[i];
        cw[i] *= d[i];
        cwa[i] *= d[i];
    }
    let hh = h / 2.0;
    let eye = SMatrix::<f64, M, M>::identity();
    let mm = eye - af * hh;
    let dm = DMatrix::from_iterator(M, M, mm.iter().copied());
    let minv_d = dm
        .lu()
        .try_inverse()
        .ok_or_else(|| Error::invalid("step", h, "a step for which I − A·h/2 is invertible"))?;
    let minv = SMatrix::<f64, M, M>::from_iterator(minv_d.iter().copied());
    let nmat = minv * (eye + af * hh);
    let wb = minv * bx;
    let wz = minv * ez;
    let wzp = minv * ezp;
    let cen = nmat.transpose() * ce;
    let (cewb, cewz, cewzp) = (ce.dot(&wb), ce.dot(&wz), ce.dot(&wzp));

    let q0 = reference.eval(t0);
    let (x0, u0) = p.rest(tr * q0[0]).ok_or_else(|| {
        Error::invalid(
            "plant",
            "singular",
            "a plant with a rest state at the initial angle",
        )
    })?;
    let mut xs = SVector::<f64, M>::zeros();
    for j in 0..N {
        xs[j] = x0[j];
    }
    let ki0 = g.ki;
    if u0 != 0.0 {
        if inside {
            xs[iz] = u0;
        } else if ki0 != 0.0 {
            xs[iz] = u0 / ki0;
        } else {
            return Err(Error::invalid(
                "speed_ki",
                0,
                "K_I != 0 for a plant without an integrator",
            ));
        }
    }
    for i in 0..M {
        xs[i] /= d[i];
    }
    Ok(Setup {
        ce,
        cth,
        cw,
        cwa,
        cwb,
        d,
        nmat,
        wb,
        wz,
        wzp,
        cen,
        cewb,
        cewz,
        cewzp,
        hh,
        xs,
        u0,
        iz,
    })
}

/// a·b summed pairwise (half the dependency chain of a running sum).
#[inline(always)]
pub fn dot<const M: usize>(a: &[f64; M], b: &[f64; M]) -> f64 {
    let (mut even, mut odd) = (0.0, 0.0);
    for i in 0..M {
        if i % 2 == 0 {
            even += a[i] * b[i];
        } else {
            odd += a[i] * b[i];
        }
    }
    even + odd
}

/// N x for N stored by columns, with two partial sums (SIMD across rows).
#[inline(always)]
pub fn matvec<const M: usize>(cols: &[[f64; M]; M], x: &[f64; M]) -> [f64; M] {
    let (mut even, mut odd) = ([0.0; M], [0.0; M]);
    for j in 0..M {
        let acc = if j % 2 == 0 { &mut even } else { &mut odd };
        for i in 0..M {
            acc[i] += cols[j][i] * x[j];
        }
    }
    std::array::from_fn(|i| even[i] + odd[i])
}

/// A vector as a plain array.
#[inline]
pub fn arr<const M: usize>(v: &SVector<f64, M>) -> [f64; M] {
    std::array::from_fn(|i| v[i])
}

/// A matrix as plain columns.
#[inline]
pub fn columns<const M: usize>(m: &SMatrix<f64, M, M>) -> [[f64; M]; M] {
    std::array::from_fn(|j| std::array::from_fn(|i| m[(i, j)]))
}

/// The step's gain-free quantities a saturated step reads (balanced coordinates; see the
/// module note): c_e·X, c_e·y₀, c_e·M⁻¹B, c_e·M⁻¹e_z, and the integrator's entries of X,
/// y₀, M⁻¹B and M⁻¹e_z.
struct Step {
    hh: f64,
    dz: f64,
    cex: f64,
    cey0: f64,
    cewb: f64,
    cewz: f64,
    zx: f64,
    zy: f64,
    wbz: f64,
    wzz: f64,
}

/// What a saturated step holds: the applied u = ±limit, the loads at both ends, the sum
/// s + s⁺ of the speed error's input, whether clamping holds the integrator, the gains
/// and k_a (r̈ + r̈⁺).
struct Held {
    u: f64,
    loads: f64,
    ss: f64,
    freeze: bool,
    kp: f64,
    ki: f64,
    ka_rdd: f64,
}

/// (T₁, T₂) of a step with the actuator saturated (gain outside the integral), so that
/// X⁺ = y₀ + T₁ M⁻¹B + T₂ M⁻¹e_z as in the linear step.
///
/// The saturation is read at the step's start and held over it, as the gains are: the
/// plant input is u = ±limit at both ends, so the controller's rank-one term leaves the
/// loop and T₁ = (h/2)(2u + loads). The integrator's row is what changes:
/// - integrating regardless (no anti-windup, or clamping while the error pulls out of the
///   limit): z' = e, the fixed part's own row, so T₂ = (h/2)(s + s⁺);
/// - clamping: z' = 0, the fixed part minus e_z c_eᵀ and without the input s, a rank-one
///   change (p = e_z, q = −c_e) solved by Sherman–Morrison on M as the linear step is;
/// - back-calculation with gain k_b: z' = e + (k_b/K_I)(u − u_raw) with
///   u_raw = K_P e + K_I z + k_a r̈, the fixed part plus p = e_z,
///   q = −(k_b K_P/K_I) c_e − k_b d_z e_z and the input (k_b/K_I)(u − K_P s − k_a r̈).
fn saturated(st: &Step, held: Held, aw: AntiWindup) -> (f64, f64) {
    let hh = st.hh;
    let t1 = hh * (2.0 * held.u + held.loads);
    match aw {
        AntiWindup::Clamping if held.freeze => {
            let t2a = -hh * st.cex;
            let cey = st.cey0 + st.cewb * t1 + st.cewz * t2a;
            (t1, t2a - hh * cey / (1.0 + hh * st.cewz))
        }
        AntiWindup::BackCalculation { gain } if held.ki != 0.0 => {
            let beta = gain * held.kp / held.ki;
            let gz = gain * st.dz;
            let input = -beta * held.ss + gain / held.ki * (2.0 * held.u - held.ka_rdd);
            let t2a = hh * (held.ss + input) - hh * (beta * st.cex + gz * st.zx);
            let qy = -beta * (st.cey0 + st.cewb * t1 + st.cewz * t2a)
                - gz * (st.zy + st.wbz * t1 + st.wzz * t2a);
            let qw = -beta * st.cewz - gz * st.wzz;
            (t1, t2a + hh * qy / (1.0 - hh * qw))
        }
        _ => (t1, hh * held.ss),
    }
}

/// (T₁, T₂) of a saturated step with the gain inside the integral (u = K_P e + z,
/// z' = K_I e), so that X⁺ = y₀ + T₁ M⁻¹B + T₂ M⁻¹e_z as in the linear step.
///
/// Here the fixed part itself feeds z to the plant (B e_zᵀ in A_f), so a saturated step
/// changes two rows: the plant's input is u = ±limit instead of the fixed part's z (p = B,
/// q = −d_z e_z) and the integrator's row is the scheme's (p = e_z). Two rank-one terms: the
/// trapezoidal step's two unknowns then solve a 2 × 2 system from the same M⁻¹B, M⁻¹e_z:
///   T₁ = (h/2)(2u + loads − z − z⁺),
///   T₂ = (h/2)(g + g⁺), g = β e − k_b z + k_b (u − k_a r̈), β = K_I − k_b K_P,
/// with e⁺ and z⁺ linear in (T₁, T₂). Integrating regardless is k_b = 0; clamping, while
/// the error pushes further into the limit, is g = 0 (T₂ = 0); back-calculation with gain
/// k_b is z' = K_I e + k_b (u − u_raw), u_raw = K_P e + z + k_a r̈ (the sampled loop's
/// schemes, continuous).
fn saturated_inside(st: &Step, held: Held, aw: AntiWindup) -> (f64, f64) {
    let hh = st.hh;
    let dz = st.dz;
    // T₁'s row: (1 + (h/2) d_z M⁻¹B_z) T₁ + (h/2) d_z M⁻¹e_z,z T₂ = r₁.
    let a11 = 1.0 + hh * dz * st.wbz;
    let a12 = hh * dz * st.wzz;
    let r1 = hh * (2.0 * held.u + held.loads - dz * (st.zx + st.zy));
    let kb = match aw {
        AntiWindup::Clamping if held.freeze => return (r1 / a11, 0.0),
        AntiWindup::BackCalculation { gain } => gain,
        _ => 0.0,
    };
    let beta = held.ki - kb * held.kp;
    let gz = kb * dz;
    let a21 = -hh * (beta * st.cewb - gz * st.wbz);
    let a22 = 1.0 - hh * (beta * st.cewz - gz * st.wzz);
    let r2 = hh
        * (beta * (st.cex + held.ss + st.cey0) - gz * (st.zx + st.zy)
            + kb * (2.0 * held.u - held.ka_rdd));
    let det = a11 * a22 - a12 * a21;
    ((r1 * a22 - a12 * r2) / det, (a11 * r2 - a21 * r1) / det)
}

/// Run the trapezoidal method for a plant of order N (M = N + 2 loop states); `LEAN`
/// only where `run::options_off` holds (see `run`'s `lean` for why; the batch's
/// conditions imply it), `PAPER` only where `run::paper_path` also holds.
///
/// `PAPER` fixes the paper's reading at compile time: the fuzzy PI on the model's own
/// rate, the gain outside the integral, gains every step from a two-output bilinear
/// surface. Why a copy for it: the step then holds only that path's work, so fewer
/// values stay live across it, and the single run's chain from one state to the next
/// waits less (measured: 5 % of the paper's run, in-process A/B, same bits).
pub(crate) fn trapezoidal<const N: usize, const M: usize, const LEAN: bool, const PAPER: bool>(
    servo: &Servo,
    reference: &dyn Reference,
    schedule: &dyn GainSchedule,
    times: &[f64],
    cancel: &dyn Cancel,
) -> Result<Response> {
    let pair = schedule.as_pair_surface().and_then(|s| s.pair_lookup());
    if PAPER && pair.is_none() {
        // Not the paper's path after all (`run::paper_path` checks this too).
        return trapezoidal::<N, M, LEAN, false>(servo, reference, schedule, times, cancel);
    }
    let c = servo.config();
    let g = servo.gains();
    let f = c.fuzzy;
    let fuzzy = PAPER || c.controller == Controller::FuzzyPi;
    let inside = !PAPER && c.integral_form == IntegralForm::GainInside;
    let tr = c.transmission;
    let h = c.step_s;
    let Setup {
        ce,
        cth,
        cw,
        cwa,
        cwb,
        d,
        nmat,
        wb,
        wz,
        wzp,
        cen,
        cewb,
        cewz,
        cewzp,
        hh,
        xs,
        u0,
        iz: iz_setup,
    } = setup::<N, M>(servo, schedule, reference)?;
    // z is the last state (M = N + 2), a constant index.
    let iz = M - 1;
    debug_assert_eq!(iz, iz_setup);
    let (ce, cth, cw, cwa, wb, wz, wzp, cen) = (
        arr(&ce),
        arr(&cth),
        arr(&cw),
        arr(&cwa),
        arr(&wb),
        arr(&wz),
        arr(&wzp),
        arr(&cen),
    );
    let ncols = columns(&nmat);
    let mut xs = arr(&xs);
    let dz = d[iz];
    let (kp0, ki0) = (g.kp, g.ki);
    let t0 = reference.start();
    let n_steps = ((times.last().copied().unwrap_or(t0) - t0) / h - 1e-9)
        .ceil()
        .max(0.0) as u64;
    let wants = super::run::plan(times, t0, h);
    let load = |t: f64| match c.load {
        Some(l) if t >= l.time_s => l.value,
        _ => 0.0,
    };
    let bound = c.divergence_bound;
    let quant = if LEAN { 0.0 } else { c.encoder_resolution_deg };
    let noisy = !LEAN && (c.angle_noise_deg > 0.0 || c.speed_noise_deg_s > 0.0);
    let mut rng = super::noise::Xoshiro256pp::new(c.seed);
    let mut out = Response::with_capacity(times.len());
    let mut wi = 0usize;
    let mut next_k = wants.first().map(|w| w.0).unwrap_or(u64::MAX);
    let mut snap: Sample = [0.0; FIELDS];
    let mut q = reference.eval(t0);
    let mut uprev = u0;
    let (mut kp, mut ki) = (kp0, ki0);
    let mut fz_count = 0usize;
    let hf = h * c.fuzzy_every as f64;
    let mut ec_state = ErrorRate::new(&f, hf);
    let hf2 = 0.5 * hf;
    let analytic = PAPER || (fuzzy && f.ec_source == EcSource::Analytic);
    // ec from the state: the model's exact rate of the speed error.
    let rate = |xs: &[f64; M], theta: f64, w: f64, uprev: f64, [r, rd, rdd]: [f64; 3]| {
        let wdot = cwb * uprev + dot(&cwa, xs);
        let mut rate = g.kpp * (rd - w) + g.kpi * (r - theta);
        if !LEAN {
            rate += g.kv * rdd;
        }
        rate - wdot
    };
    // The rate at the previous update, for the midpoint's extrapolation: at the first
    // update, that update's own (ec computed here as the loop computes it at k = 0), so
    // that the step needs no test for a first update.
    let mut ec_prev = {
        let r0 = [tr * q[0], tr * q[1], tr * q[2]];
        rate(&xs, dot(&cth, &xs), dot(&cw, &xs), u0, r0)
    };
    let mut swings = Swings::new(servo, schedule);
    let (sat, aw) = match c.saturation {
        Some(s) if !LEAN => (s.limit, s.anti_windup),
        _ => (f64::INFINITY, AntiWindup::None),
    };
    for k in 0..=n_steps {
        let t = t0 + k as f64 * h;
        let tn = t + h;
        // The next reference first, where few values are live: the call saves every
        // live register around it, and in mid-step they are the chain's (≈ 3 %).
        let qn = if k < n_steps { reference.eval(tn) } else { q };
        let (r, rd, rdd) = (tr * q[0], tr * q[1], tr * q[2]);
        let theta = dot(&cth, &xs);
        let w = dot(&cw, &xs);
        if k & (DIVERGENCE_CHECK - 1) == 0 {
            if theta.is_nan() || theta.abs() > bound || !xs.iter().all(|v| v.is_finite()) {
                return Err(diverged(t, theta, bound));
            }
            if k & 0xffff == 0 && cancel.cancelled() {
                return Err(Error::Interrupted);
            }
        }
        // Measurement errors (encoder quantisation, seeded noise), held over the step:
        // they enter e = w_r − w_m as the input δe = −K_pp δθ − δw and ∫ε as −δθ.
        let (mut dth, mut dw) = (0.0, 0.0);
        if quant > 0.0 {
            dth = quant * (theta / quant).round() - theta;
        }
        if noisy {
            dth += c.angle_noise_deg * rng.normal();
            dw += c.speed_noise_deg_s * rng.normal();
        }
        let de = -g.kpp * dth - dw;
        let s_in = g.kpp * r + g.kv * rd + de;
        let cex = dot(&ce, &xs);
        let e = cex + s_in;
        if fuzzy && (PAPER || fz_count == 0) {
            let exact = || rate(&xs, theta, w, uprev, [r, rd, rdd]);
            let ec = if PAPER {
                exact()
            } else {
                ec_state.next(e, exact)
            };
            // The gains hold over the update interval; with the model's own rate they
            // are read at its midpoint, e + (H/2)·ec and ec extrapolated from the last
            // update (see the module note).
            let (eg, ecg) = if analytic {
                let back = ec_prev;
                ec_prev = ec;
                (e + hf2 * ec, ec + 0.5 * (ec - back))
            } else {
                (e, ec)
            };
            (kp, ki) = scheduled_gains(&f, schedule, pair.as_ref(), eg, ecg, kp0, ki0);
            swings.update(kp, t);
            if !PAPER {
                fz_count = c.fuzzy_every;
            }
        }
        if fuzzy && !PAPER {
            fz_count -= 1;
        }
        let z = dz * xs[iz];
        let mut u = kp * e + if inside { z } else { ki * z };
        if !LEAN {
            u += g.ka * rdd;
        }
        // Saturation is read at the step's start and held over it (see `saturated`).
        let u_raw = u;
        if !LEAN && u.abs() > sat {
            u = sat.copysign(u);
        }
        uprev = u;
        if k == next_k {
            let smp: Sample = [t, r, theta, w, e + w, e, u, kp, ki];
            super::run::emit(
                &wants,
                times,
                k,
                &smp,
                &mut snap,
                &mut wi,
                &mut next_k,
                &mut out,
            );
        }
        if k == n_steps {
            break;
        }
        let (rn, rdn, rddn) = (tr * qn[0], tr * qn[1], tr * qn[2]);
        let s_n = g.kpp * rn + g.kv * rdn + de;
        // f = B_x (K_P s + k_a r̈ + d) + e_z (s or K_I s) + e_∫ε r; M⁻¹f by linearity.
        let ss = s_in + s_n;
        // The zero terms left out when lean: each is an addition on the chain from the
        // gains to the next state.
        let mut alpha = kp * ss;
        if !LEAN {
            alpha += g.ka * (rdd + rddn);
            alpha += load(t);
            alpha += load(tn);
        }
        let gamma = r + rn - 2.0 * dth;
        // The gain-free part y₀ = N X + (h/2) γ M⁻¹e_∫ε, and c_e·y₀ straight from X.
        let nx = matvec(&ncols, &xs);
        let hg = hh * gamma;
        let y0: [f64; M] = std::array::from_fn(|i| nx[i] + wzp[i] * hg);
        let cey0 = dot(&cen, &xs) + cewzp * hg;
        // y = y₀ + a M⁻¹B + b M⁻¹e_z, then the Sherman–Morrison correction along M⁻¹p.
        let (t1, t2) = if !LEAN && u != u_raw {
            let step = if inside { saturated_inside } else { saturated };
            step(
                &Step {
                    hh,
                    dz,
                    cex,
                    cey0,
                    cewb,
                    cewz,
                    zx: xs[iz],
                    zy: y0[iz],
                    wbz: wb[iz],
                    wzz: wz[iz],
                },
                Held {
                    u,
                    loads: load(t) + load(tn),
                    ss,
                    // The held-back error pushes further into the limit.
                    freeze: (u_raw > u) == (e > 0.0),
                    kp,
                    ki,
                    ka_rdd: g.ka * (rdd + rddn),
                },
                aw,
            )
        } else if inside {
            // p = K_P B + K_I e_z, q = c_e.
            let a = hh * (alpha + kp * cex);
            let b = hh * (ki * ss + ki * cex);
            let cey = cey0 + cewb * a + cewz * b;
            let fac = hh * cey / (1.0 - hh * (kp * cewb + ki * cewz));
            (a + kp * fac, b + ki * fac)
        } else {
            // p = B, q = K_P c_e + K_I d_z e_z.
            let dk = ki * dz;
            let a = hh * (kp * cex + dk * xs[iz] + alpha);
            let b = hh * ss;
            let qwb = kp * cewb + dk * wb[iz];
            let qy = kp * cey0 + dk * y0[iz] + qwb * a + (kp * cewz + dk * wz[iz]) * b;
            (a + hh * qy / (1.0 - hh * qwb), b)
        };
        for i in 0..M {
            xs[i] = y0[i] + wb[i] * t1 + wz[i] * t2;
        }
        q = qn;
    }
    if out.t.len() != times.len() {
        return Err(Error::invalid(
            "t",
            format!("{} recorded of {}", out.t.len(), times.len()),
            "times inside the run",
        ));
    }
    out.steps = n_steps;
    swings.finish(&mut out);
    Ok(out)
}
