//! A precomputed lookup surface of a two-input system: the outputs on a regular grid of the
//! two universes, evaluated in O(1) by bilinear (default) or bicubic (Keys, a = −½)
//! interpolation. Inputs are clipped to the grid (the saturating quantiser of a fuzzy
//! controller). The surface measures its own error against exact inference at the
//! midpoints of the grid (cell centres and edge midpoints, where interpolation errs most
//! for a smooth surface), then on a finer 8 × 8 grid in the cells around the 32 worst
//! midpoints of each output (near the surface's kinks the maximum can sit elsewhere). The result is a
//! measured maximum, not a proven bound.

use rayon::prelude::*;

use super::system::Fis;
use crate::interrupt::Cancel;
use crate::{Error, Result};

/// Interpolation between grid nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    Bilinear,
    /// Cubic convolution (Keys, a = −½), C¹, exact for quadratics.
    Bicubic,
}

impl Interpolation {
    /// From `"bilinear"` or `"bicubic"`.
    pub fn from_name(name: &str) -> Result<Interpolation> {
        match name {
            "bilinear" | "linear" => Ok(Interpolation::Bilinear),
            "bicubic" | "cubic" => Ok(Interpolation::Bicubic),
            _ => Err(Error::invalid(
                "method",
                format!("{name:?}"),
                "\"bilinear\" or \"bicubic\"",
            )),
        }
    }
    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Bilinear => "bilinear",
            Interpolation::Bicubic => "bicubic",
        }
    }
}

/// Largest grid side of a surface (the error check evaluates (2n−1)² points).
pub const MAX_SURFACE_SIDE: usize = 4001;
/// The default grid side: keeps the paper system's bilinear error ≤ 0.1 % of the output
/// range (0.12). The surface has kinks (min/max switching), so the error falls only as
/// 1/n: measured 0.031 (ΔK_P) and 0.081 (ΔK_I, table 2 as printed, whose typo makes a
/// steep ridge near E = −2, EC = −4); the corrected table reaches 0.115 already at 301
/// (`tests/test_fuzzy.py::test_default_surface_error`, `rust/tests/fuzzy.rs`).
pub const DEFAULT_SURFACE_SIDE: usize = 1101;

/// Rows of a surface computed between two polls of the cancel flag.
const ROW_BLOCK: usize = 64;
/// Cells kept per output for the fine error search.
const WORST: usize = 32;
/// (error, cell x, cell y), worst first.
type Worst = Vec<(f64, usize, usize)>;

/// Node coordinate `i` of an `n`-point grid over `r` (the last node exactly at `r[1]`).
fn grid(n: usize, r: [f64; 2], i: usize) -> f64 {
    if i + 1 == n {
        r[1]
    } else {
        r[0] + (r[1] - r[0]) * i as f64 / (n - 1) as f64
    }
}

/// Insert `item` into `list` (sorted by error descending, then by cell) keeping `WORST`.
fn keep_worst(list: &mut Worst, item: (f64, usize, usize)) {
    let key = |v: &(f64, usize, usize)| (std::cmp::Reverse(OrdF64(v.0)), v.2, v.1);
    let pos = list.partition_point(|v| key(v) < key(&item));
    if pos < WORST {
        list.insert(pos, item);
        list.truncate(WORST);
    }
}

/// Total order on the errors (IEEE total order), for sorting.
struct OrdF64(f64);
impl PartialEq for OrdF64 {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other).is_eq()
    }
}
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Outputs of a two-input system on an `nx × ny` grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    x_range: [f64; 2],
    y_range: [f64; 2],
    nx: usize,
    ny: usize,
    n_out: usize,
    method: Interpolation,
    /// Node values, `values[(iy·nx + ix)·n_out + k]`.
    values: Vec<f64>,
    /// Per output, the largest |surface − exact| on the midpoint grid.
    max_error: Vec<f64>,
    inv_dx: f64,
    inv_dy: f64,
}

impl Surface {
    /// Tabulate `fis` (two inputs) on an `nx × ny` grid spanning the input universes and
    /// measure the interpolation error. Exact inference uses `fis`'s own resolution.
    pub fn from_fis(
        fis: &Fis,
        nx: usize,
        ny: usize,
        method: Interpolation,
        cancel: &dyn Cancel,
    ) -> Result<Surface> {
        let mut s = Self::tabulate(fis, nx, ny, method, cancel)?;
        s.max_error = s.measure_error(fis, cancel)?;
        Ok(s)
    }

    /// Tabulate `fis` without measuring the error (`max_error` is NaN): a quarter of the
    /// work of [`Surface::from_fis`], for callers that only need the table (the servo
    /// loop builds its surface once per process).
    pub fn tabulate(
        fis: &Fis,
        nx: usize,
        ny: usize,
        method: Interpolation,
        cancel: &dyn Cancel,
    ) -> Result<Surface> {
        if fis.n_inputs() != 2 {
            return Err(Error::invalid(
                "fis",
                format!("{} inputs", fis.n_inputs()),
                "exactly 2 inputs for a lookup surface",
            ));
        }
        for (name, n) in [("resolution x", nx), ("resolution y", ny)] {
            if !(2..=MAX_SURFACE_SIDE).contains(&n) {
                return Err(Error::invalid(
                    name,
                    n,
                    format!("2 to {MAX_SURFACE_SIDE} grid points"),
                ));
            }
        }
        let x_range = fis.spec().inputs[0].range;
        let y_range = fis.spec().inputs[1].range;
        let n_out = fis.n_outputs();
        let row_len = nx * n_out;
        let mut values = vec![0.0; ny * row_len];
        // Rows are independent: tabulate them in parallel, a block at a time so that the
        // calling thread can poll `cancel` (Ctrl-C) between blocks. Each node is computed
        // alone, so the table is the same bits for any thread count.
        let mut first_row = 0;
        for block in values.chunks_mut(ROW_BLOCK * row_len) {
            if cancel.cancelled() {
                return Err(Error::Interrupted);
            }
            block
                .par_chunks_mut(row_len)
                .enumerate()
                .try_for_each_init(
                    || super::infer::Workspace::new(fis),
                    |ws, (k, row)| -> Result<()> {
                        let y = grid(ny, y_range, first_row + k);
                        for (ix, out) in row.chunks_exact_mut(n_out).enumerate() {
                            fis.evaluate_with(ws, &[grid(nx, x_range, ix), y], out)?;
                        }
                        Ok(())
                    },
                )?;
            first_row += ROW_BLOCK;
        }
        Ok(Surface {
            x_range,
            y_range,
            nx,
            ny,
            n_out,
            method,
            values,
            max_error: vec![f64::NAN; n_out],
            inv_dx: (nx - 1) as f64 / (x_range[1] - x_range[0]),
            inv_dy: (ny - 1) as f64 / (y_range[1] - y_range[0]),
        })
    }

    /// The largest |surface − exact| per output: on the midpoint grid (every cell centre
    /// and edge midpoint), then on a finer 8 × 8 grid in the cells around the worst
    /// midpoints, since near a kink of the exact surface the largest error need not sit
    /// at a midpoint.
    fn measure_error(&self, fis: &Fis, cancel: &dyn Cancel) -> Result<Vec<f64>> {
        let (nx, ny, n_out) = (self.nx, self.ny, self.n_out);
        let (x_range, y_range) = (self.x_range, self.y_range);
        let (mx, my) = (2 * nx - 1, 2 * ny - 1);
        // Per midpoint row: the row's largest errors and its WORST worst cells. Merged in
        // row order with ties broken by position, so the result does not depend on the
        // thread count.
        let mut err = vec![0.0f64; n_out];
        let mut worst: Vec<Worst> = vec![Vec::new(); n_out];
        let rows: Vec<usize> = (0..my).collect();
        for block in rows.chunks(ROW_BLOCK) {
            if cancel.cancelled() {
                return Err(Error::Interrupted);
            }
            let found: Vec<Result<(Vec<f64>, Vec<Worst>)>> = block
                .par_iter()
                .map_init(
                    || {
                        (
                            super::infer::Workspace::new(fis),
                            vec![0.0; n_out],
                            vec![0.0; n_out],
                        )
                    },
                    |(ws, exact, approx), &iy| {
                        let y = grid(my, y_range, iy);
                        let mut row_err = vec![0.0f64; n_out];
                        let mut row_worst: Vec<Worst> = vec![Vec::new(); n_out];
                        for ix in 0..mx {
                            if ix % 2 == 0 && iy % 2 == 0 {
                                continue; // nodes are exact by construction
                            }
                            let x = grid(mx, x_range, ix);
                            fis.evaluate_with(ws, &[x, y], exact)?;
                            self.eval_into(x, y, approx);
                            for k in 0..n_out {
                                let e = (exact[k] - approx[k]).abs();
                                row_err[k] = row_err[k].max(e);
                                keep_worst(&mut row_worst[k], (e, ix / 2, iy / 2));
                            }
                        }
                        Ok((row_err, row_worst))
                    },
                )
                .collect();
            for r in found {
                let (row_err, row_worst) = r?;
                for k in 0..n_out {
                    err[k] = err[k].max(row_err[k]);
                    for &w in &row_worst[k] {
                        keep_worst(&mut worst[k], w);
                    }
                }
            }
        }
        let mut ws = super::infer::Workspace::new(fis);
        let (mut exact, mut approx) = (vec![0.0; n_out], vec![0.0; n_out]);
        for &(_, cx, cy) in worst.iter().flatten() {
            if cancel.cancelled() {
                return Err(Error::Interrupted);
            }
            // The cell and its neighbours, 8 × 8 interior points each.
            for gy in cy.saturating_sub(1)..(cy + 2).min(ny - 1) {
                for gx in cx.saturating_sub(1)..(cx + 2).min(nx - 1) {
                    let (x0, y0) = (grid(nx, x_range, gx), grid(ny, y_range, gy));
                    let (x1, y1) = (grid(nx, x_range, gx + 1), grid(ny, y_range, gy + 1));
                    for a in 1..9 {
                        for b in 1..9 {
                            let x = x0 + (x1 - x0) * a as f64 / 9.0;
                            let y = y0 + (y1 - y0) * b as f64 / 9.0;
                            fis.evaluate_with(&mut ws, &[x, y], &mut exact)?;
                            self.eval_into(x, y, &mut approx);
                            for k in 0..n_out {
                                err[k] = err[k].max((exact[k] - approx[k]).abs());
                            }
                        }
                    }
                }
            }
        }
        Ok(err)
    }

    /// Rebuild a surface from its parts (as [`Surface::to_parts`] gives them). `values`
    /// is row-major over (y, x, output).
    #[allow(clippy::too_many_arguments)]
    pub fn from_parts(
        x_range: [f64; 2],
        y_range: [f64; 2],
        nx: usize,
        ny: usize,
        n_out: usize,
        method: Interpolation,
        values: Vec<f64>,
        max_error: Vec<f64>,
    ) -> Result<Surface> {
        for (name, r) in [("x_range", x_range), ("y_range", y_range)] {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] < r[1]) {
                return Err(Error::invalid(
                    name,
                    format!("[{}, {}]", r[0], r[1]),
                    "finite with min < max",
                ));
            }
        }
        for (name, n) in [("nx", nx), ("ny", ny)] {
            if !(2..=MAX_SURFACE_SIDE).contains(&n) {
                return Err(Error::invalid(name, n, format!("2 to {MAX_SURFACE_SIDE}")));
            }
        }
        if n_out == 0 || n_out > super::system::MAX_VARIABLES {
            return Err(Error::invalid("n_outputs", n_out, "1 to 64"));
        }
        if values.len() != nx * ny * n_out || values.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid(
                "values",
                format!("{} values", values.len()),
                format!("{} finite values (ny × nx × n_outputs)", nx * ny * n_out),
            ));
        }
        if max_error.len() != n_out {
            return Err(Error::invalid(
                "max_error",
                format!("{} values", max_error.len()),
                format!("{n_out} (one per output)"),
            ));
        }
        Ok(Surface {
            x_range,
            y_range,
            nx,
            ny,
            n_out,
            method,
            values,
            max_error,
            inv_dx: (nx - 1) as f64 / (x_range[1] - x_range[0]),
            inv_dy: (ny - 1) as f64 / (y_range[1] - y_range[0]),
        })
    }

    /// Grid side lengths (nx, ny), input ranges, output count, method.
    pub fn shape(&self) -> (usize, usize, usize) {
        (self.nx, self.ny, self.n_out)
    }
    /// Universe of input 1 (x).
    pub fn x_range(&self) -> [f64; 2] {
        self.x_range
    }
    /// Universe of input 2 (y).
    pub fn y_range(&self) -> [f64; 2] {
        self.y_range
    }
    /// Interpolation method.
    pub fn method(&self) -> Interpolation {
        self.method
    }
    /// Node values, row-major over (y, x, output).
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Per output, the largest |surface − exact inference| on the midpoint grid, in the
    /// output's units.
    pub fn max_error(&self) -> &[f64] {
        &self.max_error
    }

    #[inline]
    fn locate(v: f64, lo: f64, inv: f64, n: usize) -> (usize, f64) {
        // Clipped to the grid; NaN goes to the lower edge instead of indexing out.
        let u = ((v - lo) * inv).clamp(0.0, (n - 1) as f64);
        let u = if u.is_nan() { 0.0 } else { u };
        let i = (u as usize).min(n - 2);
        (i, u - i as f64)
    }

    /// Outputs 0 and 1 at (x, y) — for the paper's system (ΔK_P, ΔK_I) at (E, EC). Inputs
    /// are clipped to the grid. A one-output surface returns its output twice.
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> [f64; 2] {
        let k1 = if self.n_out > 1 { 1 } else { 0 };
        match self.method {
            Interpolation::Bilinear => {
                let (ix, fx) = Self::locate(x, self.x_range[0], self.inv_dx, self.nx);
                let (iy, fy) = Self::locate(y, self.y_range[0], self.inv_dy, self.ny);
                let n = self.n_out;
                let b = (iy * self.nx + ix) * n;
                let r = b + self.nx * n;
                // One bounds check per row: both nodes of a row in one slice.
                let top = &self.values[b..b + 2 * n];
                let bot = &self.values[r..r + 2 * n];
                let lerp = |k: usize| {
                    let t = top[k] + fx * (top[n + k] - top[k]);
                    let u = bot[k] + fx * (bot[n + k] - bot[k]);
                    t + fy * (u - t)
                };
                [lerp(0), lerp(k1)]
            }
            Interpolation::Bicubic => [self.cubic(0, x, y), self.cubic(k1, x, y)],
        }
    }

    /// Output `k` at (x, y); `k` is clamped to the outputs.
    #[inline]
    pub fn eval_output(&self, k: usize, x: f64, y: f64) -> f64 {
        let k = k.min(self.n_out - 1);
        match self.method {
            Interpolation::Bilinear => {
                let (ix, fx) = Self::locate(x, self.x_range[0], self.inv_dx, self.nx);
                let (iy, fy) = Self::locate(y, self.y_range[0], self.inv_dy, self.ny);
                let n = self.n_out;
                let b = (iy * self.nx + ix) * n + k;
                let r = b + self.nx * n;
                let v = &self.values;
                let top = v[b] + fx * (v[b + n] - v[b]);
                let bot = v[r] + fx * (v[r + n] - v[r]);
                top + fy * (bot - top)
            }
            Interpolation::Bicubic => self.cubic(k, x, y),
        }
    }

    /// Every output at (x, y) into `out` (its length is clipped to the outputs).
    pub fn eval_into(&self, x: f64, y: f64, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate().take(self.n_out) {
            *o = self.eval_output(k, x, y);
        }
    }

    fn cubic(&self, k: usize, x: f64, y: f64) -> f64 {
        let (ix, fx) = Self::locate(x, self.x_range[0], self.inv_dx, self.nx);
        let (iy, fy) = Self::locate(y, self.y_range[0], self.inv_dy, self.ny);
        let wx = keys(fx);
        let wy = keys(fy);
        let n = self.n_out;
        let mut acc = 0.0;
        for (dj, wyj) in wy.iter().enumerate() {
            // Rows iy−1 … iy+2, clamped at the edges (constant extension).
            let j = (iy as isize + dj as isize - 1).clamp(0, self.ny as isize - 1) as usize;
            let mut row = 0.0;
            for (di, wxi) in wx.iter().enumerate() {
                let i = (ix as isize + di as isize - 1).clamp(0, self.nx as isize - 1) as usize;
                row += wxi * self.values[(j * self.nx + i) * n + k];
            }
            acc += wyj * row;
        }
        acc
    }
}

/// Keys cubic-convolution weights (a = −½) of the four nodes around fraction `t`.
#[inline]
fn keys(t: f64) -> [f64; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    [
        -0.5 * t3 + t2 - 0.5 * t,
        1.5 * t3 - 2.5 * t2 + 1.0,
        -1.5 * t3 + 2.0 * t2 + 0.5 * t,
        0.5 * t3 - 0.5 * t2,
    ]
}
