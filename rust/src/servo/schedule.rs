//! Gain schedules of the fuzzy PI: (E, EC) on the input universe → (u_P, u_I) on the
//! output universe, before the proportionality factors. The fuzzy engine's lookup
//! surface and exact inference implement [`GainSchedule`]; [`Zero`] is the servo's own.

use crate::error::{Error, Result};

/// A map from quantised inputs (E, EC) to raw fuzzy outputs (u_P, u_I).
pub trait GainSchedule: Sync {
    /// (u_P, u_I) at (E, EC); inputs are already clamped to the input universe.
    fn outputs(&self, e: f64, ec: f64) -> (f64, f64);
    /// Bounds [min, max] of u_P and u_I over the input universe (for the stability check).
    fn output_bounds(&self) -> [[f64; 2]; 2];
    /// This schedule as a two-output bilinear lookup surface, if it is one: the step then
    /// reads it inline (the same bits as [`GainSchedule::outputs`]) instead of calling
    /// through the trait.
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
