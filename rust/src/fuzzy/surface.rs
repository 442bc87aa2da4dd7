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
    /// Node values, `values[(iy·nx + ix)·n_out + k]`. Shared: a servo configuration
    /// holds its surface by value, and the default table is 19 MB, so a clone (one per
    /// sweep sample and joint) shares it instead of copying it.
    values: std::sync::Arc<[f64]>,
    /// Per output, the largest |surface − exact| on the midpoint grid.
    max_error: Vec<f64>,
    /// Per output, [min, max] over the nodes (a bilinear surface stays within them):
    /// computed once, since a servo run asks for them and the table is large.
    ranges: Vec<[f64; 2]>,
    inv_dx: f64,
    inv_dy: f64,
}

/// `v`'s position in nodes on an axis starting at `lo` with `inv` nodes per unit, whose
/// last node is at `umax` (= n − 1), clipped to [0, umax] (NaN goes to 0 instead of
/// indexing out: the comparisons are false for NaN); and the cell below it, at most
/// `last` (= n − 2: the last node belongs to the last cell, at fraction 1). In 32 bits,
/// because their conversions have vector forms.
#[inline(always)]
fn clip_locate(v: f64, lo: f64, inv: f64, umax: f64, last: i32) -> (i32, f64) {
    let u = (v - lo) * inv;
    let u = if u > 0.0 { u } else { 0.0 };
    let u = if u < umax { u } else { umax };
    // SAFETY: u is in [0, umax] (NaN became 0 above) and umax < MAX_SURFACE_SIDE < 2³¹,
    // so u truncates to an i32 exactly.
    let i = unsafe { u.to_int_unchecked::<i32>() }.min(last);
    (i, u - f64::from(i))
}

/// Per output k, [min, max] of `values[i·n_out + k]`.
fn node_ranges(values: &[f64], n_out: usize) -> Vec<[f64; 2]> {
    let mut r = vec![[f64::INFINITY, f64::NEG_INFINITY]; n_out];
    for node in values.chunks_exact(n_out) {
        for (b, &x) in r.iter_mut().zip(node) {
            *b = [b[0].min(x), b[1].max(x)];
        }
    }
    r
}

impl Surface {
    /// [min, max] of output `k` over the nodes, hence over the whole surface (None: no
    /// such output).
    pub fn output_range(&self, k: usize) -> Option<[f64; 2]> {
        self.ranges.get(k).copied()
    }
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
            ranges: node_ranges(&values, n_out),
            values: values.into(),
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

    /// Rebuild a surface from its parts, as [`Surface::x_range`], [`Surface::y_range`],
    /// [`Surface::shape`], [`Surface::method`], [`Surface::values`] and
    /// [`Surface::max_error`] give them (unpickling). `values` is row-major over
    /// (y, x, output).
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
            ranges: node_ranges(&values, n_out),
            values: values.into(),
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
    /// Whether `other` shares this surface's table (a clone of it): then both give the
    /// same values everywhere without comparing 19 MB.
    pub fn shares_table(&self, other: &Surface) -> bool {
        std::sync::Arc::ptr_eq(&self.values, &other.values) && self.method == other.method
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

    /// `v`'s cell and fraction on an `n`-node axis starting at `lo` with `inv` nodes per
    /// unit, clipped to the grid (see [`clip_locate`]).
    #[inline(always)]
    fn locate(v: f64, lo: f64, inv: f64, n: usize) -> (usize, f64) {
        let (i, f) = clip_locate(v, lo, inv, (n - 1) as f64, n as i32 - 2);
        (i as usize, f)
    }

    /// The bilinear lookup of this surface, its grid's constants read once: what a loop
    /// that looks up many points holds (the compiler does not hoist them out of one).
    #[inline(always)]
    pub(crate) fn bilinear(&self) -> Bilinear<'_> {
        Bilinear {
            x0: self.x_range[0],
            y0: self.y_range[0],
            inv_dx: self.inv_dx,
            inv_dy: self.inv_dy,
            umax_x: (self.nx - 1) as f64,
            umax_y: (self.ny - 1) as f64,
            last_x: self.nx as i32 - 2,
            last_y: self.ny as i32 - 2,
            nx: self.nx,
            row: self.nx * self.n_out,
            n_out: self.n_out,
            values: &self.values,
        }
    }

    /// Outputs `k0` and `k1` (< n_out) at (x, y), bilinear.
    #[inline(always)]
    fn bilinear2(&self, k0: usize, k1: usize, x: f64, y: f64) -> [f64; 2] {
        self.bilinear().at(k0, k1, x, y)
    }

    /// Outputs 0 and 1 at (x, y) — for the paper's system (ΔK_P, ΔK_I) at (E, EC). Inputs
    /// are clipped to the grid. A one-output surface returns its output twice.
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> [f64; 2] {
        let k1 = if self.n_out > 1 { 1 } else { 0 };
        match self.method {
            Interpolation::Bilinear => self.bilinear2(0, k1, x, y),
            Interpolation::Bicubic => [self.cubic(0, x, y), self.cubic(k1, x, y)],
        }
    }

    /// Output `k` at (x, y); `k` is clamped to the outputs.
    #[inline]
    pub fn eval_output(&self, k: usize, x: f64, y: f64) -> f64 {
        let k = k.min(self.n_out - 1);
        match self.method {
            Interpolation::Bilinear => self.bilinear2(k, k, x, y)[0],
            Interpolation::Bicubic => self.cubic(k, x, y),
        }
    }

    /// Every output at (x, y) into `out` (its length is clipped to the outputs).
    pub fn eval_into(&self, x: f64, y: f64, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate().take(self.n_out) {
            *o = self.eval_output(k, x, y);
        }
    }

    /// Outputs 0 and 1 (bilinear; a one-output surface's output twice) at `L` points,
    /// with the one-point lookup's bits lane by lane.
    #[inline(always)]
    pub fn eval_lanes<const L: usize>(&self, x: &[f64; L], y: &[f64; L]) -> [[f64; L]; 2] {
        if self.n_out == 2 && self.method == Interpolation::Bilinear {
            return self.bilinear().pairs(x, y);
        }
        let (mut a, mut b) = ([0.0; L], [0.0; L]);
        for l in 0..L {
            [a[l], b[l]] = self.eval(x[l], y[l]);
        }
        [a, b]
    }

    /// Every output at the points (`xs[i]`, `ys[i]`) into `out`, row-major
    /// (N × n_outputs): the same bits as [`Surface::eval_into`] point by point. The
    /// bilinear lookup runs in lanes of eight points, compiled for AVX2 and chosen at run
    /// time when the CPU has it (wheels target baseline x86-64).
    pub fn eval_batch(&self, xs: &[f64], ys: &[f64], out: &mut [f64]) -> Result<()> {
        let (n, no) = (xs.len(), self.n_out);
        if ys.len() != n || out.len() != n * no {
            return Err(Error::invalid(
                "eval_batch buffers",
                format!("{} x, {} y, {} outputs", n, ys.len(), out.len()),
                format!("as many y as x ({n}) and {} outputs (N × {no})", n * no),
            ));
        }
        if self.method == Interpolation::Bicubic {
            for ((x, y), o) in xs.iter().zip(ys).zip(out.chunks_exact_mut(no)) {
                self.eval_into(*x, *y, o);
            }
            return Ok(());
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            #[target_feature(enable = "avx2")]
            fn avx2(s: &Surface, xs: &[f64], ys: &[f64], out: &mut [f64]) {
                s.batch_lanes(xs, ys, out)
            }
            // SAFETY: the CPU has AVX2 (detected just above), the only feature `avx2` is
            // compiled for.
            unsafe { avx2(self, xs, ys, out) };
            return Ok(());
        }
        self.batch_lanes(xs, ys, out);
        Ok(())
    }

    /// [`Surface::eval_batch`]'s bilinear work: a two-output surface eight points at a
    /// time through the lane form, any other point by point.
    #[inline(always)]
    fn batch_lanes(&self, xs: &[f64], ys: &[f64], out: &mut [f64]) {
        const L: usize = 8;
        let no = self.n_out;
        let full = if no == 2 { xs.len() / L * L } else { 0 };
        let lookup = self.bilinear();
        for (i, (xc, yc)) in xs[..full]
            .chunks_exact(L)
            .zip(ys[..full].chunks_exact(L))
            .enumerate()
        {
            let (x, y): (&[f64; L], &[f64; L]) = match (xc.try_into(), yc.try_into()) {
                (Ok(x), Ok(y)) => (x, y),
                _ => continue,
            };
            let [a, b] = lookup.pairs(x, y);
            for (l, o) in out[i * 2 * L..(i + 1) * 2 * L]
                .chunks_exact_mut(2)
                .enumerate()
            {
                (o[0], o[1]) = (a[l], b[l]);
            }
        }
        for i in full..xs.len() {
            self.eval_into(xs[i], ys[i], &mut out[i * no..(i + 1) * no]);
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

/// A surface's bilinear lookup with its grid's constants at hand (see
/// [`Surface::bilinear`]): the one-point form [`Bilinear::at`] and the lane form
/// [`Bilinear::lanes`], the same arithmetic in the same order, so the same bits. Their
/// outputs `k0`, `k1` must be below the surface's output count (the crate's callers ask
/// for outputs 0 and 1 of a two-output surface, or clamp).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bilinear<'a> {
    x0: f64,
    y0: f64,
    inv_dx: f64,
    inv_dy: f64,
    /// The last node's position on each axis, nx − 1 and ny − 1, and the last cell's.
    umax_x: f64,
    umax_y: f64,
    last_x: i32,
    last_y: i32,
    nx: usize,
    /// Values a row of nodes holds, nx · n_out.
    row: usize,
    n_out: usize,
    values: &'a [f64],
}

impl Bilinear<'_> {
    /// The cell of (x, y): the index of its lower-left node's output 0, and the fractions
    /// within it. A point strictly inside the grid takes a branch the processor predicts
    /// (nearly every point of a servo run), instead of four comparisons between the input
    /// and the table's loads; the rest (edges, beyond, NaN) take [`Surface::locate`] out
    /// of line. The same cell and fractions either way: strictly inside, the clipping
    /// leaves u as it is and the cell below u is at most n − 2.
    #[inline(always)]
    fn cell(&self, x: f64, y: f64) -> (usize, f64, f64) {
        let ux = (x - self.x0) * self.inv_dx;
        let uy = (y - self.y0) * self.inv_dy;
        if !(ux > 0.0 && ux < self.umax_x && uy > 0.0 && uy < self.umax_y) {
            return self.cell_clipped(x, y);
        }
        // SAFETY: 0 < u < n − 1 < MAX_SURFACE_SIDE (just checked; false for NaN), so u
        // truncates to a u32 exactly. (The checked cast costs a clamp on the chain.)
        let (ix, iy) = unsafe { (ux.to_int_unchecked::<u32>(), uy.to_int_unchecked::<u32>()) };
        // Two products side by side, not one after the other: this is on the step's chain.
        let b = iy as usize * self.row + ix as usize * self.n_out;
        (b, ux - f64::from(ix), uy - f64::from(iy))
    }

    #[cold]
    #[inline(never)]
    fn cell_clipped(&self, x: f64, y: f64) -> (usize, f64, f64) {
        let (ix, fx) = clip_locate(x, self.x0, self.inv_dx, self.umax_x, self.last_x);
        let (iy, fy) = clip_locate(y, self.y0, self.inv_dy, self.umax_y, self.last_y);
        (iy as usize * self.row + ix as usize * self.n_out, fx, fy)
    }

    /// Output `k` (< n_out) of the bilinear cell whose lower-left node value (output 0) is
    /// at `b`, at fractions (fx, fy).
    #[inline(always)]
    fn lerp(&self, b: usize, k: usize, fx: f64, fy: f64) -> f64 {
        let (v, n) = (self.values, self.n_out);
        let r = b + self.row;
        // Every `b` here is a cell's (ix ≤ nx − 2, iy ≤ ny − 2: `cell`, `locate`) and
        // k < n, so the largest index r + n + k ≤ ((ny − 2)·nx + nx − 2)·n + nx·n + 2n − 1
        // = nx·ny·n − 1, below values.len() = nx·ny·n (a `Surface`'s invariant).
        debug_assert!(k < n && r + n + k < v.len());
        // SAFETY: in bounds, as just shown.
        let [b0, b1, r0, r1] = unsafe {
            [
                *v.get_unchecked(b + k),
                *v.get_unchecked(b + n + k),
                *v.get_unchecked(r + k),
                *v.get_unchecked(r + n + k),
            ]
        };
        let t = b0 + fx * (b1 - b0);
        let u = r0 + fx * (r1 - r0);
        t + fy * (u - t)
    }

    /// Outputs `k0` and `k1` (< n_out) at (x, y): the one-point form.
    #[inline(always)]
    pub(crate) fn at(&self, k0: usize, k1: usize, x: f64, y: f64) -> [f64; 2] {
        let (b, fx, fy) = self.cell(x, y);
        [self.lerp(b, k0, fx, fy), self.lerp(b, k1, fx, fy)]
    }

    /// Outputs 0 and 1 of a two-output surface at `L` points: the lane form. The two
    /// outputs of a node sit side by side, so each lane reads its cell's lower and upper
    /// rows as four contiguous values each, and runs [`Bilinear::at`]'s arithmetic.
    #[inline(always)]
    pub(crate) fn pairs<const L: usize>(&self, x: &[f64; L], y: &[f64; L]) -> [[f64; L]; 2] {
        debug_assert_eq!(self.n_out, 2);
        let (mut base, mut fx, mut fy) = ([0u32; L], [0.0; L], [0.0; L]);
        let nx = self.nx as u32;
        for l in 0..L {
            let (ix, f) = clip_locate(x[l], self.x0, self.inv_dx, self.umax_x, self.last_x);
            let (iy, g) = clip_locate(y[l], self.y0, self.inv_dy, self.umax_y, self.last_y);
            // Below values.len() ≤ MAX_SURFACE_SIDE² · MAX_VARIABLES < 2³².
            base[l] = (iy as u32 * nx + ix as u32) * 2;
            (fx[l], fy[l]) = (f, g);
        }
        let (v, row) = (self.values, self.row);
        let (mut a, mut b) = ([0.0; L], [0.0; L]);
        for l in 0..L {
            let c = base[l] as usize;
            // As in `lerp` (n = 2, k ≤ 1): c + row + 3 ≤ nx·ny·2 − 1 < values.len().
            debug_assert!(c + row + 3 < v.len());
            // SAFETY: in bounds, as just shown.
            let (lo, hi) = unsafe {
                (
                    [0, 1, 2, 3].map(|i| *v.get_unchecked(c + i)),
                    [0, 1, 2, 3].map(|i| *v.get_unchecked(c + row + i)),
                )
            };
            let t = [
                lo[0] + fx[l] * (lo[2] - lo[0]),
                lo[1] + fx[l] * (lo[3] - lo[1]),
            ];
            let u = [
                hi[0] + fx[l] * (hi[2] - hi[0]),
                hi[1] + fx[l] * (hi[3] - hi[1]),
            ];
            (a[l], b[l]) = (t[0] + fy[l] * (u[0] - t[0]), t[1] + fy[l] * (u[1] - t[1]));
        }
        [a, b]
    }
}
