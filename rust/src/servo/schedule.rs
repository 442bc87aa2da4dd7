//! Gain schedules of the fuzzy PI: (E, EC) on the input universe → (u_P, u_I) on the
//! output universe, before the proportionality factors. The fuzzy engine's inference
//! system and its lookup surface implement [`GainSchedule`]; [`Zero`] and [`Grid`] are
//! the servo's own.

use crate::error::{Error, Result};

/// A map from quantised inputs (E, EC) to raw fuzzy outputs (u_P, u_I).
pub trait GainSchedule: Sync {
    /// (u_P, u_I) at (E, EC); inputs are already clamped to the input universe.
    fn outputs(&self, e: f64, ec: f64) -> (f64, f64);
    /// Bounds [min, max] of u_P and u_I over the input universe (for the stability check).
    fn output_bounds(&self) -> [[f64; 2]; 2];
}

/// The identically-zero schedule: the fuzzy PI is then the PI, bit for bit.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Zero;

impl GainSchedule for Zero {
    #[inline]
    fn outputs(&self, _e: f64, _ec: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn output_bounds(&self) -> [[f64; 2]; 2] {
        [[0.0, 0.0], [0.0, 0.0]]
    }
}

/// A lookup surface on a uniform grid over [−range, range]², bilinear between nodes (the
/// form in which Simulink's fuzzy PID block runs). Row-major: `up[i * n + j]` is at
/// E = −range + j·δ, EC = −range + i·δ.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    n: usize,
    range: f64,
    inv_step: f64,
    up: Vec<f64>,
    ui: Vec<f64>,
    bounds: [[f64; 2]; 2],
}

impl Grid {
    /// A surface from `n`×`n` node values (rows EC, columns E).
    pub fn new(n: usize, range: f64, up: Vec<f64>, ui: Vec<f64>) -> Result<Self> {
        if !(2..=4097).contains(&n) {
            return Err(Error::invalid("n", n, "2 to 4097 nodes per axis"));
        }
        crate::error::positive("range", range, "")?;
        for (name, v) in [("up", &up), ("ui", &ui)] {
            if v.len() != n * n {
                return Err(Error::invalid(
                    name,
                    format!("{} values", v.len()),
                    format!("{} values (n × n)", n * n),
                ));
            }
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::invalid(
                    format!("{name}[{k}]"),
                    v[k],
                    "finite values",
                ));
            }
        }
        let mm = |v: &[f64]| {
            [
                v.iter().copied().fold(f64::INFINITY, f64::min),
                v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ]
        };
        let bounds = [mm(&up), mm(&ui)];
        Ok(Grid {
            n,
            range,
            inv_step: (n - 1) as f64 / (2.0 * range),
            up,
            ui,
            bounds,
        })
    }

    /// Tabulate any schedule on an `n`×`n` grid over [−range, range]².
    pub fn tabulate(n: usize, range: f64, f: &dyn Fn(f64, f64) -> (f64, f64)) -> Result<Self> {
        if !(2..=4097).contains(&n) {
            return Err(Error::invalid("n", n, "2 to 4097 nodes per axis"));
        }
        let step = 2.0 * range / (n - 1) as f64;
        let mut up = Vec::with_capacity(n * n);
        let mut ui = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                let (a, b) = f(-range + j as f64 * step, -range + i as f64 * step);
                up.push(a);
                ui.push(b);
            }
        }
        Grid::new(n, range, up, ui)
    }

    /// Nodes per axis.
    pub fn nodes(&self) -> usize {
        self.n
    }
    /// Half-width of the universe.
    pub fn range(&self) -> f64 {
        self.range
    }
    /// The u_P table, row-major (rows EC).
    pub fn up(&self) -> &[f64] {
        &self.up
    }
    /// The u_I table, row-major (rows EC).
    pub fn ui(&self) -> &[f64] {
        &self.ui
    }
}

impl GainSchedule for Grid {
    #[inline]
    fn outputs(&self, e: f64, ec: f64) -> (f64, f64) {
        let last = (self.n - 1) as f64;
        let x = ((e + self.range) * self.inv_step).clamp(0.0, last);
        let y = ((ec + self.range) * self.inv_step).clamp(0.0, last);
        let j = (x as usize).min(self.n - 2);
        let i = (y as usize).min(self.n - 2);
        let (fx, fy) = (x - j as f64, y - i as f64);
        let k = i * self.n + j;
        let n = self.n;
        let lerp2 = |v: &[f64]| {
            let a = v[k] + (v[k + 1] - v[k]) * fx;
            let b = v[k + n] + (v[k + n + 1] - v[k + n]) * fx;
            a + (b - a) * fy
        };
        (lerp2(&self.up), lerp2(&self.ui))
    }
    fn output_bounds(&self) -> [[f64; 2]; 2] {
        self.bounds
    }
}
