//! Several Monte Carlo samples advanced together: the trapezoidal method on up to
//! [`LANES`] configurations at once, structure-of-arrays (every constant and state is
//! an array over lanes), so the per-step arithmetic runs lane-parallel (SIMD) and only
//! the fuzzy lookup is per lane. Same results as [`super::Servo::run`] lane by lane, to
//! rounding (the operations are the same, the order of a few sums differs).

#![allow(clippy::needless_range_loop)]

use super::config::{Controller, EcSource, IntegralForm, Method, ServoConfig};
use super::metrics::Metrics;
use super::reference::Reference;
use super::run::{diverged, reading_in, reading_out, Response, Servo};
use super::schedule::GainSchedule;
use super::trapezoid::setup;
use crate::error::{Error, Result};
use crate::interrupt::Cancel;

/// Lanes advanced together.
pub const LANES: usize = 8;

fn same(name: &str, ok: bool) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            "differs between the configurations of a batch",
            "the same value in every configuration of a batch",
        ))
    }
}

/// Simulate every configuration on `reference` with `schedule` and return each one's
/// metrics (recorded every `record_step`), in order. All configurations must use the
/// trapezoidal method with the same structure: controller, plant order, step, duration,
/// record step, fuzzy rate and readings; gains, factors and plant coefficients may
/// differ. Feedforward and load are not batched (use [`super::simulate_joint`]).
pub fn simulate_batch(
    configs: &[ServoConfig],
    reference: &dyn Reference,
    schedule: &dyn GainSchedule,
    cancel: &dyn Cancel,
) -> Result<Vec<Metrics>> {
    let Some(first) = configs.first() else {
        return Ok(vec![]);
    };
    let servos: Vec<Servo> = configs.iter().map(Servo::new).collect::<Result<_>>()?;
    let n = servos[0].plant().order();
    for (c, s) in configs.iter().zip(&servos) {
        if c.method != Method::Trapezoidal {
            return Err(Error::invalid(
                "method",
                format!("{:?}", c.method),
                "\"trapezoidal\" for a batch",
            ));
        }
        same("plant order", s.plant().order() == n)?;
        same("controller", c.controller == first.controller)?;
        same("step", c.step_s == first.step_s)?;
        same("duration", c.duration_s == first.duration_s)?;
        same("record_step", c.record_step_s == first.record_step_s)?;
        same("fuzzy_every", c.fuzzy_every == first.fuzzy_every)?;
        same(
            "readings",
            c.fuzzy.input_scaling == first.fuzzy.input_scaling
                && c.fuzzy.output_scaling == first.fuzzy.output_scaling,
        )?;
        if c.integral_form != IntegralForm::GainOutside || c.fuzzy.ec_source != EcSource::Analytic {
            return Err(Error::invalid(
                "integral_form",
                "inside or ec = difference",
                "integral_form = outside and ec = analytic in a batch",
            ));
        }
        if c.velocity_feedforward != 0.0 || c.acceleration_feedforward != 0.0 || c.load.is_some() {
            return Err(Error::invalid(
                "velocity_feedforward",
                "feedforward or load set",
                "none in a batch",
            ));
        }
    }
    let mut out = Vec::with_capacity(configs.len());
    for chunk in servos.chunks(LANES) {
        macro_rules! dispatch {
            ($($k:literal),*) => {
                match n {
                    $( $k => run_lanes::<$k, { $k + 2 }>(chunk, reference, schedule, cancel)?, )*
                    _ => return Err(Error::invalid("plant", format!("order {n}"), "order 1 to 8")),
                }
            };
        }
        out.extend(dispatch!(1, 2, 3, 4, 5, 6, 7, 8));
    }
    Ok(out)
}

fn run_lanes<const N: usize, const M: usize>(
    servos: &[Servo],
    reference: &dyn Reference,
    schedule: &dyn GainSchedule,
    cancel: &dyn Cancel,
) -> Result<Vec<Metrics>> {
    let used = servos.len();
    let c0 = servos[0].config();
    for s in servos {
        s.check_stability(schedule)?;
    }
    // Structure-of-arrays constants; unused lanes copy lane 0 and are ignored.
    let z = [0.0; LANES];
    let (mut ce, mut cth, mut cw, mut cwa) = ([z; M], [z; M], [z; M], [z; M]);
    let (mut wb, mut wz, mut wzp, mut xs) = ([z; M], [z; M], [z; M], [z; M]);
    let mut nmat = [[z; M]; M];
    let (mut cwb, mut dz, mut kpp, mut kpi, mut kp0, mut ki0) = (z, z, z, z, z, z);
    let (mut ke, mut kec, mut kup, mut kui, mut tr, mut uprev) = (z, z, z, z, z, z);
    let mut hh = 0.0;
    for l in 0..LANES {
        let s = &servos[l.min(used - 1)];
        let st = setup::<N, M>(s, schedule, reference)?;
        let g = s.gains();
        let f = s.config().fuzzy;
        for i in 0..M {
            ce[i][l] = st.ce[i];
            cth[i][l] = st.cth[i];
            cw[i][l] = st.cw[i];
            cwa[i][l] = st.cwa[i];
            wb[i][l] = st.wb[i];
            wz[i][l] = st.wz[i];
            wzp[i][l] = st.wzp[i];
            xs[i][l] = st.xs[i];
            for j in 0..M {
                nmat[i][j][l] = st.nmat[(i, j)];
            }
        }
        cwb[l] = st.cwb;
        dz[l] = st.d[st.iz];
        uprev[l] = st.u0;
        (kpp[l], kpi[l], kp0[l], ki0[l]) = (g.kpp, g.kpi, g.kp, g.ki);
        (ke[l], kec[l], kup[l], kui[l]) = (f.k_e, f.k_ec, f.k_up, f.k_ui);
        tr[l] = s.config().transmission;
        hh = st.hh;
    }
    let iz = N + 1;
    let f = c0.fuzzy;
    let fuzzy = c0.controller == Controller::FuzzyPi;
    let h = c0.step_s;
    let t0 = reference.start();
    let n_steps = ((c0.duration_s / h) - 1e-9).ceil().max(1.0) as u64;
    let every = ((c0.record_step_s / h).round() as u64).max(1);
    let records = (n_steps / every + 2) as usize;
    crate::error::sample_count("recording", records * LANES)?;
    let mut resp: Vec<Response> = (0..used)
        .map(|_| Response::with_capacity(records))
        .collect();
    let (mut kp, mut ki) = (kp0, ki0);
    let mut q = reference.eval(t0);
    let bound = c0.divergence_bound;
    let mut fz_count = 0usize;
    for k in 0..=n_steps {
        let t = t0 + k as f64 * h;
        let (mut theta, mut w, mut e, mut wdot) = (z, z, z, z);
        for i in 0..M {
            for l in 0..LANES {
                theta[l] += cth[i][l] * xs[i][l];
                w[l] += cw[i][l] * xs[i][l];
                e[l] += ce[i][l] * xs[i][l];
                wdot[l] += cwa[i][l] * xs[i][l];
            }
        }
        let mut r = z;
        let mut s_in = z;
        for l in 0..LANES {
            r[l] = tr[l] * q[0];
            s_in[l] = kpp[l] * r[l];
            e[l] += s_in[l];
        }
        if k & 1023 == 0 {
            for l in 0..used {
                if theta[l].is_nan() || theta[l].abs() > bound {
                    return Err(diverged(t, theta[l], bound));
                }
            }
            if k & 0xffff == 0 && cancel.cancelled() {
                return Err(Error::Interrupted);
            }
        }
        if fuzzy && fz_count == 0 {
            for l in 0..LANES {
                let rd = tr[l] * q[1];
                let ec = kpp[l] * (rd - w[l]) + kpi[l] * (r[l] - theta[l])
                    - (wdot[l] + cwb[l] * uprev[l]);
                let (up, ui) =
                    schedule.outputs(reading_in(&f, e[l], ke[l]), reading_in(&f, ec, kec[l]));
                kp[l] = kp0[l] + reading_out(&f, up, kup[l]);
                ki[l] = ki0[l] + reading_out(&f, ui, kui[l]);
            }
            fz_count = c0.fuzzy_every;
        }
        if fuzzy {
            fz_count -= 1;
        }
        let mut u = z;
        for l in 0..LANES {
            u[l] = kp[l] * e[l] + ki[l] * dz[l] * xs[iz][l];
        }
        uprev = u;
        if k % every == 0 || k == n_steps {
            for (l, rs) in resp.iter_mut().enumerate() {
                rs.push(&[
                    t,
                    r[l],
                    theta[l],
                    w[l],
                    e[l] + w[l],
                    e[l],
                    u[l],
                    kp[l],
                    ki[l],
                ]);
            }
        }
        if k == n_steps {
            break;
        }
        let qn = reference.eval(t + h);
        // Rank-one term: p = B (wb = M⁻¹B), q = K_P c_e + K_I e_z.
        let (mut qx, mut qmp) = (z, z);
        let mut alpha = z;
        let mut beta = z;
        let mut gamma = z;
        for l in 0..LANES {
            let rn = tr[l] * qn[0];
            let s_n = kpp[l] * rn;
            alpha[l] = kp[l] * (s_in[l] + s_n);
            beta[l] = s_in[l] + s_n;
            gamma[l] = r[l] + rn;
        }
        for i in 0..M {
            for l in 0..LANES {
                let qi = kp[l] * ce[i][l] + if i == iz { ki[l] * dz[l] } else { 0.0 };
                qx[l] += qi * xs[i][l];
                qmp[l] += qi * wb[i][l];
            }
        }
        let mut y = [z; M];
        for i in 0..M {
            for l in 0..LANES {
                let mut acc = wb[i][l] * (hh * (qx[l] + alpha[l]))
                    + hh * (wz[i][l] * beta[l] + wzp[i][l] * gamma[l]);
                for j in 0..M {
                    acc += nmat[i][j][l] * xs[j][l];
                }
                y[i][l] = acc;
            }
        }
        let mut qy = z;
        for i in 0..M {
            for l in 0..LANES {
                let qi = kp[l] * ce[i][l] + if i == iz { ki[l] * dz[l] } else { 0.0 };
                qy[l] += qi * y[i][l];
            }
        }
        let mut fac = z;
        for l in 0..LANES {
            fac[l] = hh * qy[l] / (1.0 - hh * qmp[l]);
        }
        for i in 0..M {
            for l in 0..LANES {
                xs[i][l] = y[i][l] + wb[i][l] * fac[l];
            }
        }
        q = qn;
    }
    let mut metrics = Vec::with_capacity(used);
    for (l, mut rs) in resp.into_iter().enumerate() {
        rs.steps = n_steps;
        let s = &servos[l];
        metrics.push(rs.metrics(reference, s.config().transmission, &s.config().metrics)?);
    }
    Ok(metrics)
}
