//! The exact method: the closed linear loop X' = A X + B v (X = [x, ∫ε, ∫e], inputs
//! v = [r, ṙ, r̈, d]) discretised with the chosen hold (FOH: exact for a reference linear
//! between grid points), X⁺ = Φ X + Γ₀ v + Γ₁ v⁺, stepping onto every recorded time.

// Index loops over the loop's states read as the matrix algebra they implement.
#![allow(clippy::needless_range_loop)]

use super::drive::{Inputs, Signals, Step};
use super::lti::discretise;
use super::lti::Discretisation;
use super::model::closed_loop;
use super::reference::Reference;
use super::run::Servo;
use super::value::Value;
use crate::error::Result;
use nalgebra::DMatrix;

/// One step's maps for every lane: Φ by columns (Φ X is a sum of scaled columns), and
/// the columns of Γ₀, Γ₁ for the inputs the loop reads.
#[derive(Clone)]
struct Maps<T, const M: usize> {
    phi_cols: [[T; M]; M],
    g0: [[T; M]; 4],
    g1: [[T; M]; 4],
}

/// The exact method's constants and state, for one run or a batch's lanes.
pub(crate) struct Exact<T, const M: usize> {
    /// Each lane's closed loop (A, B).
    loops: Vec<(DMatrix<f64>, DMatrix<f64>)>,
    discretisation: Discretisation,
    /// The inputs the loop reads (r always; ṙ, r̈ with feedforward; the load when set).
    used: [usize; 4],
    n_used: usize,
    /// The maps of the steps met so far (the last 8), and the current one.
    cache: Vec<(f64, Maps<T, M>)>,
    /// The cache entry `maps` holds (so a run of equal steps keeps them, and its carried
    /// input term).
    current: Option<usize>,
    maps: Maps<T, M>,
    /// Whether the step just changed (then Γ₀ v is not yet carried).
    fresh: bool,
    cth: [T; M],
    cw: [T; M],
    kpp: T,
    kpi: T,
    kp: T,
    ki: T,
    kv: T,
    ka: T,
    initial: State<T, M>,
}

/// What one step carries to the next: the loop's states X = [x, ∫ε, ∫e] and Γ₀ v of the
/// step's start (carried from the last step's Γ₀ v⁺).
#[derive(Clone, Copy)]
pub(crate) struct State<T, const M: usize> {
    xs: [T; M],
    g0v: [T; M],
}

impl<T: Value, const M: usize> Exact<T, M> {
    /// The method for `servos` (one per lane, all of plant order M − 2) on `refs`.
    pub(crate) fn new(servos: &[&Servo], refs: &[&dyn Reference]) -> Result<Self> {
        let n = M - 2;
        let lane = |l: usize| servos[l.min(servos.len() - 1)];
        let c = servos[0].config();
        let mut rest = Vec::with_capacity(T::LANES);
        for l in 0..T::LANES {
            let (x0, u0) = lane(l).rest_state(refs[l.min(refs.len() - 1)])?;
            // The closed loop holds u₀ with the gain outside its integral, K_I ∫e.
            rest.push((
                x0,
                lane(l).rest_integral(u0, super::IntegralForm::GainOutside)?,
            ));
        }
        let any = |f: &dyn Fn(&Servo) -> bool| servos.iter().any(|s| f(s));
        let used: Vec<usize> = (0..4)
            .filter(|&k| match k {
                0 => true,
                1 => any(&|s| s.gains().kv != 0.0),
                2 => any(&|s| s.gains().ka != 0.0),
                _ => any(&|s| s.config().load.is_some()),
            })
            .collect();
        let mut u = [0usize; 4];
        u[..used.len()].copy_from_slice(&used);
        let g = |l: usize| lane(l).gains();
        let row = |f: &dyn Fn(usize, usize) -> f64| -> [T; M] {
            std::array::from_fn(|i| T::from_fn(|l| if i < n { f(l, i) } else { 0.0 }))
        };
        Ok(Exact {
            loops: (0..T::LANES)
                .map(|l| closed_loop(lane(l).plant(), &g(l)))
                .collect(),
            discretisation: c.discretisation,
            used: u,
            n_used: used.len(),
            cache: Vec::new(),
            current: None,
            maps: Maps {
                phi_cols: [[T::splat(0.0); M]; M],
                g0: [[T::splat(0.0); M]; 4],
                g1: [[T::splat(0.0); M]; 4],
            },
            fresh: true,
            cth: row(&|l, i| lane(l).plant().ss.c[i]),
            cw: row(&|l, i| lane(l).plant().c_w[i]),
            kpp: T::from_fn(|l| g(l).kpp),
            kpi: T::from_fn(|l| g(l).kpi),
            kp: T::from_fn(|l| g(l).kp),
            ki: T::from_fn(|l| g(l).ki),
            kv: T::from_fn(|l| g(l).kv),
            ka: T::from_fn(|l| g(l).ka),
            initial: State {
                g0v: [T::splat(0.0); M],
                xs: std::array::from_fn(|i| {
                    T::from_fn(|l| match i {
                        _ if i < n => rest[l].0[i],
                        _ if i == n + 1 => rest[l].1,
                        _ => 0.0,
                    })
                }),
            },
        })
    }

    /// The maps over a step of `h` s, from the cache or discretised.
    fn maps_for(&mut self, h: f64) -> Result<Option<Maps<T, M>>> {
        if let Some(i) = self
            .cache
            .iter()
            .position(|(hc, _)| (hc - h).abs() <= 1e-12 * h)
        {
            if self.current == Some(i) {
                return Ok(None);
            }
            self.current = Some(i);
            return Ok(Some(self.cache[i].1.clone()));
        }
        let mut lanes = Vec::with_capacity(T::LANES);
        for (a, b) in &self.loops {
            lanes.push(discretise(a, b, h, self.discretisation)?);
        }
        let cols = |m: &[&DMatrix<f64>], j: usize| -> [T; M] {
            std::array::from_fn(|i| T::from_fn(|l| m[l][(i, j)]))
        };
        let phi: Vec<&DMatrix<f64>> = lanes.iter().map(|d| &d.phi).collect();
        let g0: Vec<&DMatrix<f64>> = lanes.iter().map(|d| &d.gamma0).collect();
        let g1: Vec<&DMatrix<f64>> = lanes.iter().map(|d| &d.gamma1).collect();
        let maps = Maps {
            phi_cols: std::array::from_fn(|j| cols(&phi, j)),
            g0: std::array::from_fn(|k| cols(&g0, k)),
            g1: std::array::from_fn(|k| cols(&g1, k)),
        };
        if self.cache.len() >= 8 {
            self.cache.remove(0);
        }
        self.cache.push((h, maps.clone()));
        self.current = Some(self.cache.len() - 1);
        Ok(Some(maps))
    }

    /// Σ_k cols[k] · v[k] over the inputs the loop reads.
    #[inline(always)]
    fn input_term(&self, cols: &[[T; M]; 4], v: &[T; 4]) -> [T; M] {
        if self.n_used == 1 {
            return std::array::from_fn(|i| cols[0][i] * v[0]);
        }
        let mut acc = [T::splat(0.0); M];
        for &k in &self.used[..self.n_used] {
            for i in 0..M {
                acc[i] = acc[i] + cols[k][i] * v[k];
            }
        }
        acc
    }
}

fn vector<T: Value>(v: &Inputs<T>) -> [T; 4] {
    [v.r, v.rd, v.rdd, v.load]
}

impl<T: Value, const M: usize> Step<T> for Exact<T, M> {
    type State = State<T, M>;

    fn state(&self) -> State<T, M> {
        self.initial
    }

    fn set_step(&mut self, h: f64) -> Result<()> {
        if let Some(maps) = self.maps_for(h)? {
            self.maps = maps;
            self.fresh = true;
        }
        Ok(())
    }

    #[inline(always)]
    fn step(
        &mut self,
        s: &mut State<T, M>,
        _t: f64,
        now: &Inputs<T>,
        next: Option<&Inputs<T>>,
    ) -> Signals<T> {
        let n = M - 2;
        let theta = super::value::dot(&self.cth, &s.xs);
        let w = super::value::dot(&self.cw, &s.xs);
        let wr = self.kpp * (now.r - theta) + self.kpi * s.xs[n] + self.kv * now.rd;
        let e = wr - w;
        let u = self.kp * e + self.ki * s.xs[n + 1] + self.ka * now.rdd;
        if let Some(next) = next {
            let (v, vn) = (vector(now), vector(next));
            let maps = &self.maps;
            let mut even = if self.fresh {
                self.input_term(&maps.g0, &v)
            } else {
                s.g0v
            };
            let mut odd = self.input_term(&maps.g1, &vn);
            for j in 0..M {
                for i in 0..M {
                    if j % 2 == 0 {
                        even[i] = even[i] + maps.phi_cols[j][i] * s.xs[j];
                    } else {
                        odd[i] = odd[i] + maps.phi_cols[j][i] * s.xs[j];
                    }
                }
            }
            for i in 0..M {
                s.xs[i] = even[i] + odd[i];
            }
            s.g0v = self.input_term(&maps.g0, &vn);
            self.fresh = false;
        }
        Signals {
            r: now.r,
            theta,
            w,
            wr,
            e,
            u,
            kp: self.kp,
            ki: self.ki,
            updated: false,
        }
    }

    #[inline(always)]
    fn finite(s: &State<T, M>) -> bool {
        s.xs.iter().all(|v| v.finite())
    }
}
