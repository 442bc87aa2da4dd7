//! The sampled-data loop: a ZOH plant of order N, the position loop and the fuzzy gains
//! updated every `position_every` / `fuzzy_every` steps, forward-Euler integrators,
//! optional computation delay, saturation with anti-windup, encoder quantisation and
//! seeded noise. What a digital drive computes.

// Index loops over the plant's states read as the matrix algebra they implement.
#![allow(clippy::needless_range_loop)]

use nalgebra::DMatrix;

use super::config::{AntiWindup, EcSource, IntegralForm};
use super::drive::{Inputs, Signals, Step, MAX_LANES};
use super::gains::{ErrorRate, GainLaw};
use super::lti::discretise;
use super::noise::Xoshiro256pp;
use super::reference::Reference;
use super::run::Servo;
use super::schedule::GainSchedule;
use super::value::{dot, Value};
use crate::error::Result;

/// The sampled loop's constants and state, for one run or a batch's lanes.
pub(crate) struct Sampled<'a, T, const N: usize> {
    /// ZOH map by columns (x⁺ = Φ x + Γ u), output rows and the speed's derivative.
    phi_cols: [[T; N]; N],
    gam: [T; N],
    cth: [T; N],
    cw: [T; N],
    cwa: [T; N],
    cwb: T,
    h: f64,
    hp: f64,
    kpp: T,
    kpi: T,
    kv: T,
    ka: T,
    law: GainLaw<'a, T>,
    rate: ErrorRate<T>,
    inside: bool,
    delay: bool,
    quant: T,
    quantised: bool,
    angle_sd: T,
    speed_sd: T,
    rng: Vec<Xoshiro256pp>,
    noisy: bool,
    /// Feedforward and load on (any lane's).
    kv_on: bool,
    ka_on: bool,
    loaded: bool,
    /// Actuator limit (∞: none), scheme and back-calculation gain.
    limit: T,
    limited: bool,
    anti_windup: AntiWindup,
    kb: T,
    position_every: usize,
    fuzzy_every: usize,
    position_left: usize,
    fuzzy_left: usize,
    initial: State<T, N>,
}

/// What one step carries to the next: the plant's states, the integrators, the values
/// held between the loops' updates and the last controller output.
#[derive(Clone, Copy)]
pub(crate) struct State<T, const N: usize> {
    x: [T; N],
    /// ∫ε; ∫e (gain outside) or ∫K_I e (gain inside).
    zp: T,
    zs: T,
    /// The position loop's output and the reference it read, held between updates.
    wr: T,
    held: Inputs<T>,
    kp: T,
    ki: T,
    uprev: T,
}

impl<'a, T: Value, const N: usize> Sampled<'a, T, N> {
    /// The method for `servos` (one per lane, all of plant order N) on `refs`.
    pub(crate) fn new(
        servos: &[&Servo],
        schedule: &'a dyn GainSchedule,
        refs: &[&dyn Reference],
    ) -> Result<Self> {
        let lane = |l: usize| servos[l.min(servos.len() - 1)];
        let c0 = servos[0].config();
        let mut maps = Vec::with_capacity(T::LANES);
        let mut rest = Vec::with_capacity(T::LANES);
        for l in 0..T::LANES {
            let (s, r) = (lane(l), refs[l.min(refs.len() - 1)]);
            let p = s.plant();
            let bmat = DMatrix::from_column_slice(N, 1, p.ss.b.as_slice());
            let d = discretise(&p.ss.a, &bmat, c0.step_s, s.config().discretisation)?;
            maps.push((d.phi, &d.gamma0 + &d.gamma1, p.ss.a.transpose() * &p.c_w));
            let (x0, u0) = s.rest_state(r)?;
            rest.push((x0, u0, s.rest_integral(u0, s.config().integral_form)?));
        }
        let c = |l: usize| lane(l).config();
        let sat = |l: usize| c(l).saturation;
        let hf = c0.step_s * c0.fuzzy_every as f64;
        let row = |f: &dyn Fn(usize, usize) -> f64| -> [T; N] {
            std::array::from_fn(|i| T::from_fn(|l| f(l, i)))
        };
        Ok(Sampled {
            phi_cols: std::array::from_fn(|j| row(&|l, i| maps[l].0[(i, j)])),
            gam: row(&|l, i| maps[l].1[(i, 0)]),
            cth: row(&|l, i| lane(l).plant().ss.c[i]),
            cw: row(&|l, i| lane(l).plant().c_w[i]),
            cwa: row(&|l, i| maps[l].2[i]),
            cwb: T::from_fn(|l| lane(l).plant().c_w.dot(&lane(l).plant().ss.b)),
            h: c0.step_s,
            hp: c0.step_s * c0.position_every as f64,
            kpp: T::from_fn(|l| lane(l).gains().kpp),
            kpi: T::from_fn(|l| lane(l).gains().kpi),
            kv: T::from_fn(|l| lane(l).gains().kv),
            ka: T::from_fn(|l| lane(l).gains().ka),
            law: GainLaw::new(servos, schedule),
            rate: ErrorRate::new(servos, hf),
            inside: c0.integral_form == IntegralForm::GainInside,
            delay: c0.computation_delay,
            quant: T::from_fn(|l| c(l).encoder_resolution_deg),
            quantised: (0..T::LANES).any(|l| c(l).encoder_resolution_deg > 0.0),
            angle_sd: T::from_fn(|l| c(l).angle_noise_deg),
            speed_sd: T::from_fn(|l| c(l).speed_noise_deg_s),
            rng: (0..T::LANES)
                .map(|l| Xoshiro256pp::new(c(l).seed))
                .collect(),
            noisy: (0..T::LANES)
                .any(|l| c(l).angle_noise_deg > 0.0 || c(l).speed_noise_deg_s > 0.0),
            kv_on: (0..T::LANES).any(|l| lane(l).gains().kv != 0.0),
            ka_on: (0..T::LANES).any(|l| lane(l).gains().ka != 0.0),
            loaded: (0..T::LANES).any(|l| c(l).load.is_some()),
            limit: T::from_fn(|l| sat(l).unwrap_or(f64::INFINITY)),
            limited: (0..T::LANES).any(|l| sat(l).is_some()),
            anti_windup: if c0.saturation.is_some() {
                c0.anti_windup
            } else {
                AntiWindup::None
            },
            kb: T::from_fn(|l| c(l).back_calculation_gain),
            position_every: c0.position_every,
            fuzzy_every: c0.fuzzy_every,
            position_left: 0,
            fuzzy_left: 0,
            initial: State {
                x: row(&|l, i| rest[l].0[i]),
                zp: T::splat(0.0),
                zs: T::from_fn(|l| rest[l].2),
                wr: T::splat(0.0),
                held: Inputs {
                    r: T::splat(0.0),
                    rd: T::splat(0.0),
                    rdd: T::splat(0.0),
                    load: T::splat(0.0),
                },
                kp: T::from_fn(|l| lane(l).gains().kp),
                ki: T::from_fn(|l| lane(l).gains().ki),
                uprev: T::from_fn(|l| rest[l].1),
            },
        })
    }

    /// The measured angle and speed: quantised by the encoder, with seeded noise.
    #[inline(always)]
    fn measured(&mut self, theta: T, w: T) -> (T, T) {
        let (mut theta_m, mut w_m) = (theta, w);
        if self.quantised {
            let q = self.quant * (theta_m / self.quant).round();
            theta_m = T::select(self.quant.gt(T::splat(0.0)), q, theta_m);
        }
        if self.noisy {
            let (mut na, mut ns) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
            for (l, r) in self.rng.iter_mut().enumerate() {
                (na[l], ns[l]) = (r.normal(), r.normal());
            }
            theta_m = theta_m + self.angle_sd * T::from_fn(|l| na[l]);
            w_m = w_m + self.speed_sd * T::from_fn(|l| ns[l]);
        }
        (theta_m, w_m)
    }

    /// The position loop, every `position_every` steps: w_r = K_pp ε + K_pi ∫ε + k_v ṙ.
    #[inline(always)]
    fn position_loop(&mut self, s: &mut State<T, N>, theta_m: T, now: &Inputs<T>) {
        if self.position_left == 0 {
            s.held = *now;
            let eps = now.r - theta_m;
            s.wr = self.kpp * eps + self.kpi * s.zp;
            if self.kv_on {
                s.wr = s.wr + self.kv * now.rd;
            }
            s.zp = s.zp + eps * self.hp;
            self.position_left = self.position_every;
        }
        self.position_left -= 1;
    }

    /// The fuzzy gains, every `fuzzy_every` steps, at e and its rate; whether updated.
    #[inline(always)]
    fn gain_update(&mut self, s: &mut State<T, N>, e: T, theta: T, w: T) -> bool {
        if !self.law.fuzzy {
            return false;
        }
        let updated = self.fuzzy_left == 0;
        if updated {
            let ec = match self.rate.source {
                EcSource::Analytic => {
                    // d/dt (w_r − w) of the continuous model at this instant.
                    let wdot = self.cwb * s.uprev + dot(&self.cwa, &s.x);
                    let r = &s.held;
                    let mut rate = self.kpp * (r.rd - w) + self.kpi * (r.r - theta);
                    if self.kv_on {
                        rate = rate + self.kv * r.rdd;
                    }
                    rate - wdot
                }
                EcSource::Difference => self.rate.difference(e),
            };
            (s.kp, s.ki) = self.law.gains(e, ec);
            self.fuzzy_left = self.fuzzy_every;
        }
        self.fuzzy_left -= 1;
        updated
    }

    /// The speed PI's integrator under the anti-windup scheme, after the output u
    /// (saturated) and u_raw.
    #[inline(always)]
    fn integrate(&self, s: &mut State<T, N>, e: T, u: T, u_raw: T) {
        let de = if self.inside { s.ki * e } else { e };
        s.zs = match self.anti_windup {
            AntiWindup::None => s.zs + de * self.h,
            AntiWindup::Clamping => {
                // Conditional integration: hold while saturated and the error pushes
                // further into the limit.
                let free = u.eq(u_raw) + u_raw.gt(u).eq(e.gt(T::splat(0.0))).eq(T::splat(0.0));
                T::select(free, s.zs + de * self.h, s.zs)
            }
            AntiWindup::BackCalculation => {
                let back = self.kb * (u - u_raw);
                let rate = if self.inside {
                    de + back
                } else {
                    T::select(s.ki.eq(T::splat(0.0)), de, de + back / s.ki)
                };
                s.zs + rate * self.h
            }
        };
    }
}

impl<T: Value, const N: usize> Step<T> for Sampled<'_, T, N> {
    type State = State<T, N>;

    fn state(&self) -> State<T, N> {
        self.initial
    }

    #[inline(always)]
    fn step(
        &mut self,
        s: &mut State<T, N>,
        _t: f64,
        now: &Inputs<T>,
        next: Option<&Inputs<T>>,
    ) -> Signals<T> {
        let theta = dot(&self.cth, &s.x);
        let w = dot(&self.cw, &s.x);
        let (theta_m, w_m) = self.measured(theta, w);
        self.position_loop(s, theta_m, now);
        let e = s.wr - w_m;
        let updated = self.gain_update(s, e, theta, w);
        let integral = if self.inside { s.zs } else { s.ki * s.zs };
        let mut u_raw = s.kp * e + integral;
        if self.ka_on {
            u_raw = u_raw + self.ka * s.held.rdd;
        }
        let u = if self.limited {
            let lim = self.limit;
            T::select(u_raw.abs().gt(lim), lim.copysign(u_raw), u_raw)
        } else {
            u_raw
        };
        self.integrate(s, e, u, u_raw);
        let sig = Signals {
            r: s.held.r,
            theta,
            w,
            wr: s.wr,
            e,
            u,
            kp: s.kp,
            ki: s.ki,
            updated,
        };
        if next.is_some() {
            let applied = if self.delay { s.uprev } else { u };
            s.uprev = u;
            let ui = if self.loaded {
                applied + now.load
            } else {
                applied
            };
            let mut xn = [T::splat(0.0); N];
            for i in 0..N {
                xn[i] = self.gam[i] * ui;
            }
            for j in 0..N {
                for i in 0..N {
                    xn[i] = xn[i] + self.phi_cols[j][i] * s.x[j];
                }
            }
            s.x = xn;
        }
        sig
    }

    #[inline(always)]
    fn finite(s: &State<T, N>) -> bool {
        s.x.iter().all(|v| v.finite())
    }
}
