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
    /// (u_P, u_I) at every (`e[i]`, `ec[i]`) into `up[i]`, `ui[i]`: the batch's lanes in one
    /// call, so a schedule can vectorise across them. The same values as
    /// [`GainSchedule::outputs`] point by point.
    fn outputs_lanes(&self, e: &[f64], ec: &[f64], up: &mut [f64], ui: &mut [f64]) {
        for (((e, ec), p), i) in e.iter().zip(ec).zip(up.iter_mut()).zip(ui.iter_mut()) {
            (*p, *i) = self.outputs(*e, *ec);
        }
    }
    /// This schedule as a two-output bilinear lookup surface, if it is one: the servo
    /// batch then inlines the lookup into its vectorised step (the same bits as
    /// [`GainSchedule::outputs`]) instead of calling through the trait.
    fn as_pair_surface(&self) -> Option<&crate::fuzzy::Surface> {
        None
    }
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

/// The fuzzy engine's lookup surface as a schedule (outputs 0 and 1 = u_P, u_I).
impl GainSchedule for crate::fuzzy::Surface {
    #[inline]
    fn outputs(&self, e: f64, ec: f64) -> (f64, f64) {
        let [a, b] = self.eval(e, ec);
        (a, b)
    }
    fn as_pair_surface(&self) -> Option<&crate::fuzzy::Surface> {
        let pairs = self.shape().2 == 2 && self.method() == crate::fuzzy::Interpolation::Bilinear;
        pairs.then_some(self)
    }
    fn outputs_lanes(&self, e: &[f64], ec: &[f64], up: &mut [f64], ui: &mut [f64]) {
        // The vectorised batch lookup (the same bits as `eval`) for the paper's two-output
        // bilinear surface, in chunks on the stack.
        const CHUNK: usize = 16;
        let two = self.shape().2 == 2 && self.method() == crate::fuzzy::Interpolation::Bilinear;
        let n = e.len().min(ec.len()).min(up.len()).min(ui.len());
        if !two || n > CHUNK {
            for i in 0..n {
                (up[i], ui[i]) = self.outputs(e[i], ec[i]);
            }
            return;
        }
        let mut out = [0.0; 2 * CHUNK];
        if self
            .eval_batch(&e[..n], &ec[..n], &mut out[..2 * n])
            .is_err()
        {
            for i in 0..n {
                (up[i], ui[i]) = self.outputs(e[i], ec[i]);
            }
            return;
        }
        for i in 0..n {
            (up[i], ui[i]) = (out[2 * i], out[2 * i + 1]);
        }
    }
    fn output_bounds(&self) -> [[f64; 2]; 2] {
        // u_I is output 1 when there is one, else the single output again.
        let up = self.output_range(0).unwrap_or([0.0, 0.0]);
        [up, self.output_range(1).unwrap_or(up)]
    }
}

/// Exact inference of a two-input, two-output fuzzy system as a schedule. An inference
/// failure (none for a validated system on its universe) yields zero outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Exact {
    fis: crate::fuzzy::Fis,
    bounds: [[f64; 2]; 2],
}

impl Exact {
    /// Wrap `fis` (2 inputs, ≥ 2 outputs); the bounds for the stability check are the
    /// extremes of a 201 × 201 tabulation.
    pub fn new(fis: crate::fuzzy::Fis) -> Result<Self> {
        if fis.n_inputs() != 2 || fis.n_outputs() < 2 {
            return Err(Error::invalid(
                "fis",
                format!("{} inputs, {} outputs", fis.n_inputs(), fis.n_outputs()),
                "2 inputs (E, EC) and 2 outputs (dKp, dKi)",
            ));
        }
        let xr = fis.spec().inputs[0].range;
        let yr = fis.spec().inputs[1].range;
        let mut bounds = [[f64::INFINITY, f64::NEG_INFINITY]; 2];
        let mut out = vec![0.0; fis.n_outputs()];
        for i in 0..=200 {
            for j in 0..=200 {
                let x = xr[0] + (xr[1] - xr[0]) * j as f64 / 200.0;
                let y = yr[0] + (yr[1] - yr[0]) * i as f64 / 200.0;
                fis.evaluate_into(&[x, y], &mut out)?;
                for k in 0..2 {
                    bounds[k][0] = bounds[k][0].min(out[k]);
                    bounds[k][1] = bounds[k][1].max(out[k]);
                }
            }
        }
        Ok(Exact { fis, bounds })
    }
}

impl GainSchedule for Exact {
    fn outputs(&self, e: f64, ec: f64) -> (f64, f64) {
        let mut out = [0.0; 4];
        let n = self.fis.n_outputs().min(4);
        match self.fis.evaluate_into(&[e, ec], &mut out[..n]) {
            Ok(()) => (out[0], out[1]),
            Err(_) => (0.0, 0.0),
        }
    }
    fn output_bounds(&self) -> [[f64; 2]; 2] {
        self.bounds
    }
}
