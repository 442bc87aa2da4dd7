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
use crate::isa::Isa;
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

/// Output `k` of the bilinear cell whose lower row starts at index `b` and upper row at
/// `r` (`n` outputs a node), at fractions (fx, fy) within it: the arithmetic every
/// bilinear form here shares, in one order, so that they all give the same bits.
///
/// # Safety
/// `r + n + k` (the largest index read) must be below the table's length.
#[inline(always)]
unsafe fn cell_lerp(
    v: *const f64,
    b: usize,
    r: usize,
    n: usize,
    k: usize,
    fx: f64,
    fy: f64,
) -> f64 {
    let t = *v.add(b + k) + fx * (*v.add(b + n + k) - *v.add(b + k));
    let u = *v.add(r + k) + fx * (*v.add(r + n + k) - *v.add(r + k));
    t + fy * (u - t)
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

    /// `v`'s position in nodes on an `n`-node axis starting at `lo` with `inv` nodes per
    /// unit, clipped to [0, n − 1] by comparisons (NaN goes to 0): the shared first half of
    /// [`Surface::locate`] and `locate32`.
    #[inline(always)]
    fn on_axis(v: f64, lo: f64, inv: f64, n: usize) -> f64 {
        let umax = (n - 1) as f64;
        let u = (v - lo) * inv;
        let u = if u > 0.0 { u } else { 0.0 };
        if u < umax {
            u
        } else {
            umax
        }
    }

    /// Cell and fraction of `v` on an `n`-node axis starting at `lo` with `inv` nodes per
    /// unit. Clipped to the grid; NaN goes to the lower edge instead of
    /// indexing out (the comparisons are false for NaN). The same values as
    /// `clamp(0, n − 1)` followed by NaN → 0, written so that the compiler can vectorise it.
    #[inline(always)]
    fn locate(v: f64, lo: f64, inv: f64, n: usize) -> (usize, f64) {
        let u = Self::on_axis(v, lo, inv, n);
        // SAFETY: u is finite and in [0, umax] with umax = n − 1 ≤ MAX_SURFACE_SIDE − 1, so
        // it truncates to a u32 without overflow.
        let i = unsafe { u.to_int_unchecked::<u32>() } as usize;
        // The last node belongs to the last cell (fraction 1).
        let i = i.min(n - 2);
        (i, u - i as f64)
    }

    /// Bilinear value of outputs `k0` and `k1` (< n_out) at (x, y).
    #[inline(always)]
    fn bilinear2(&self, k0: usize, k1: usize, x: f64, y: f64) -> [f64; 2] {
        let (ix, fx) = Self::locate(x, self.x_range[0], self.inv_dx, self.nx);
        let (iy, fy) = Self::locate(y, self.y_range[0], self.inv_dy, self.ny);
        let n = self.n_out;
        let b = (iy * self.nx + ix) * n;
        let r = b + self.nx * n;
        let v = self.values.as_ptr();
        // SAFETY: ix ≤ nx − 2, iy ≤ ny − 2 and k < n (locate, callers), so the largest
        // index r + n + k < ((ny − 2)·nx + nx − 2)·n + nx·n + 2n = nx·ny·n, which is
        // `values.len()` (checked by `tabulate` and `from_parts`).
        let lerp = |k: usize| unsafe { cell_lerp(v, b, r, n, k, fx, fy) };
        [lerp(k0), lerp(k1)]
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

    /// Every output at the points (`xs[i]`, `ys[i]`) into `out`, row-major
    /// (N × n_outputs): the same bits as [`Surface::eval_into`] point by point. The
    /// bilinear method runs a loop the compiler vectorises, compiled for AVX-512 or AVX2
    /// and chosen at run time when the CPU has them (wheels target baseline x86-64).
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
        let isa = Isa::detect();
        if no == 2 {
            // The paper's case: both outputs stored as pairs straight from the vector loop.
            self.pairs(isa, xs, ys, out);
            return Ok(());
        }
        // Two outputs per pass into cache-resident buffers, then interleaved into `out`.
        const CHUNK: usize = 512;
        let (mut b0, mut b1) = ([0.0; CHUNK], [0.0; CHUNK]);
        for ((xc, yc), oc) in xs
            .chunks(CHUNK)
            .zip(ys.chunks(CHUNK))
            .zip(out.chunks_mut(CHUNK * no))
        {
            let m = xc.len();
            for k0 in (0..no).step_by(2) {
                let k1 = (k0 + 1).min(no - 1);
                self.bilinear_chunk(isa, k0, k1, xc, yc, &mut b0[..m], &mut b1[..m]);
                for ((o, p), q) in oc.chunks_exact_mut(no).zip(&b0[..m]).zip(&b1[..m]) {
                    o[k0] = *p;
                    o[k1] = *q;
                }
            }
        }
        Ok(())
    }

    /// Outputs `k0` and `k1` (< n_out) at the points (xs, ys) into `o0` and `o1` (all of
    /// one length).
    #[allow(clippy::too_many_arguments)]
    fn bilinear_chunk(
        &self,
        isa: Isa,
        k0: usize,
        k1: usize,
        xs: &[f64],
        ys: &[f64],
        o0: &mut [f64],
        o1: &mut [f64],
    ) {
        match isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Isa::detect` saw the CPU features this function is compiled for.
            Isa::Avx512 => unsafe { self.chunk_avx512(k0, k1, xs, ys, o0, o1) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            Isa::Avx2 => unsafe { self.chunk_avx2(k0, k1, xs, ys, o0, o1) },
            Isa::Baseline => self.chunk_plain(k0, k1, xs, ys, o0, o1),
        }
    }

    /// Outputs 0 and 1 at the points (xs, ys) into `out` as pairs (n_out = 2, `out` twice
    /// as long as `xs` and `ys`).
    fn pairs(&self, isa: Isa, xs: &[f64], ys: &[f64], out: &mut [f64]) {
        match isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Isa::detect` saw the CPU features this function is compiled for.
            Isa::Avx512 => unsafe { self.pairs_avx512(xs, ys, out) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            Isa::Avx2 => unsafe { self.pairs_avx2(xs, ys, out) },
            Isa::Baseline => self.pairs_plain(xs, ys, out),
        }
    }

    /// Outputs 0 and 1 (bilinear) at `L` points, for a caller's vectorised loop to
    /// inline: the same arithmetic as [`Surface::eval`] lane by lane, so the same bits.
    /// Outputs beyond the surface's read output 0 (as `eval` does for one output).
    #[inline(always)]
    pub fn pairs_lanes<const L: usize>(&self, x: &[f64; L], y: &[f64; L]) -> [[f64; L]; 2] {
        let k1 = if self.n_out > 1 { 1 } else { 0 };
        let (mut a, mut b) = ([0.0; L], [0.0; L]);
        let Some((base, fx, fy)) = self.cells_lanes(x, y) else {
            for l in 0..L {
                [a[l], b[l]] = self.bilinear2(0, k1, x[l], y[l]);
            }
            return [a, b];
        };
        let v = self.values.as_ptr();
        let row = self.nx * self.n_out;
        let n = self.n_out;
        for l in 0..L {
            let b0 = base[l] as usize;
            let r0 = b0 + row;
            // SAFETY: as in `bilinear2` (the same indices).
            let lerp = |k: usize| unsafe { cell_lerp(v, b0, r0, n, k, fx[l], fy[l]) };
            (a[l], b[l]) = (lerp(0), lerp(k1));
        }
        [a, b]
    }

    /// The two-output bilinear lookup for one point at a time, inside a caller's loop
    /// (see [`PairLookup`]); `None` unless the surface has two outputs, bilinear.
    pub fn pair_lookup(&self) -> Option<PairLookup<'_>> {
        (self.n_out == 2 && self.method == Interpolation::Bilinear).then(|| PairLookup {
            x0: self.x_range[0],
            y0: self.y_range[0],
            inv_dx: self.inv_dx,
            inv_dy: self.inv_dy,
            umax_x: (self.nx - 1) as f64,
            umax_y: (self.ny - 1) as f64,
            nx: self.nx,
            values: &self.values,
            surface: self,
        })
    }

    /// [`Surface::eval`] out of line, for [`PairLookup::eval`]'s points at the edges.
    #[cold]
    #[inline(never)]
    fn eval_cold(&self, x: f64, y: f64) -> [f64; 2] {
        self.eval(x, y)
    }

    /// The cells of `L` points (the index of each one's lower-left node value, output 0)
    /// and the fractions within them, as `bilinear2` locates them. `None` for a table too
    /// large for 32-bit indices.
    #[inline(always)]
    fn cells_lanes<const L: usize>(
        &self,
        x: &[f64; L],
        y: &[f64; L],
    ) -> Option<([u32; L], [f64; L], [f64; L])> {
        if self.values.len() > u32::MAX as usize {
            return None;
        }
        // The cell's index in 32-bit arithmetic: a 64-bit multiply has no AVX2 vector
        // form, so in `usize` the compiler left the cells' location scalar, lane after
        // lane. Same values, same bits.
        let (nx, n) = (self.nx as u32, self.n_out as u32);
        let (mut base, mut fx, mut fy) = ([0u32; L], [0.0; L], [0.0; L]);
        for l in 0..L {
            let (ix, f) = Self::locate32(x[l], self.x_range[0], self.inv_dx, self.nx);
            let (iy, g) = Self::locate32(y[l], self.y_range[0], self.inv_dy, self.ny);
            // ix < nx and iy < ny − 1 (locate), so this is below values.len() ≤ u32::MAX.
            base[l] = (iy * nx + ix) * n;
            (fx[l], fy[l]) = (f, g);
        }
        Some((base, fx, fy))
    }

    /// [`Surface::locate`] in 32-bit integers, the same cell and fraction: a node index
    /// (< [`MAX_SURFACE_SIDE`]) converts to and from `f64` exactly either way, and the
    /// 32-bit conversions have vector forms (the 64-bit `i as f64` went lane by lane).
    #[inline(always)]
    fn locate32(v: f64, lo: f64, inv: f64, n: usize) -> (u32, f64) {
        let u = Self::on_axis(v, lo, inv, n);
        // SAFETY: u is finite and in [0, umax], umax < MAX_SURFACE_SIDE < 2³¹.
        let i = unsafe { u.to_int_unchecked::<i32>() };
        let i = i.min(n as i32 - 2);
        (i as u32, u - i as f64)
    }

    /// [`Surface::pairs_lanes`] with AVX2: outputs 0 and 1 sit side by side in the table,
    /// so one 128-bit load reads both at a node and two lanes' pairs fill a 256-bit
    /// vector. The same operations on the same values as `pairs_lanes`, so the same bits.
    ///
    /// # Safety
    /// The CPU must have AVX2 (`Isa::detect`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub(crate) unsafe fn pairs_lanes_avx2<const L: usize>(
        &self,
        x: &[f64; L],
        y: &[f64; L],
    ) -> [[f64; L]; 2] {
        use std::arch::x86_64::*;
        let cells = (self.n_out >= 2 && L % 4 == 0).then(|| self.cells_lanes(x, y));
        let Some(Some((base, fx, fy))) = cells else {
            return self.pairs_lanes(x, y);
        };
        let v = self.values.as_ptr();
        let (row, n) = (self.nx * self.n_out, self.n_out);
        let (mut a, mut b) = ([0.0; L], [0.0; L]);
        for c in 0..L / 4 {
            // Lanes 4c, 4c + 1 in one vector, 4c + 2, 4c + 3 in the other (a loop, not
            // `array::map`: its closure was left out of line, 10 % more instructions).
            let mut pairs = [_mm256_setzero_pd(); 2];
            #[allow(clippy::needless_range_loop)]
            for h in 0..2 {
                let (l0, l1) = (4 * c + 2 * h, 4 * c + 2 * h + 1);
                let (p0, p1) = (base[l0] as usize, base[l1] as usize);
                // SAFETY: the indices of `pairs_lanes` (outputs 0 and 1 at each node).
                let node = |d: usize| {
                    _mm256_set_m128d(_mm_loadu_pd(v.add(p1 + d)), _mm_loadu_pd(v.add(p0 + d)))
                };
                let f = _mm256_set_pd(fx[l1], fx[l1], fx[l0], fx[l0]);
                let g = _mm256_set_pd(fy[l1], fy[l1], fy[l0], fy[l0]);
                let (b0, b1, r0, r1) = (node(0), node(n), node(row), node(row + n));
                let t = _mm256_add_pd(b0, _mm256_mul_pd(f, _mm256_sub_pd(b1, b0)));
                let u = _mm256_add_pd(r0, _mm256_mul_pd(f, _mm256_sub_pd(r1, r0)));
                pairs[h] = _mm256_add_pd(t, _mm256_mul_pd(g, _mm256_sub_pd(u, t)));
            }
            // [a₀ b₀ a₁ b₁], [a₂ b₂ a₃ b₃] → [a₀ a₁ a₂ a₃], [b₀ b₁ b₂ b₃].
            let lo = _mm256_unpacklo_pd(pairs[0], pairs[1]);
            let hi = _mm256_unpackhi_pd(pairs[0], pairs[1]);
            _mm256_storeu_pd(
                a.as_mut_ptr().add(4 * c),
                _mm256_permute4x64_pd(lo, 0b11_01_10_00),
            );
            _mm256_storeu_pd(
                b.as_mut_ptr().add(4 * c),
                _mm256_permute4x64_pd(hi, 0b11_01_10_00),
            );
        }
        [a, b]
    }

    #[inline(always)]
    fn pairs_plain(&self, xs: &[f64], ys: &[f64], out: &mut [f64]) {
        let n = xs.len().min(ys.len()).min(out.len() / 2);
        let (xs, ys, out) = (&xs[..n], &ys[..n], &mut out[..2 * n]);
        for i in 0..n {
            [out[2 * i], out[2 * i + 1]] = self.bilinear2(0, 1, xs[i], ys[i]);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512vl,avx512dq,fma")]
    unsafe fn pairs_avx512(&self, xs: &[f64], ys: &[f64], out: &mut [f64]) {
        self.pairs_plain(xs, ys, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn pairs_avx2(&self, xs: &[f64], ys: &[f64], out: &mut [f64]) {
        self.pairs_plain(xs, ys, out)
    }

    #[inline(always)]
    fn chunk_plain(
        &self,
        k0: usize,
        k1: usize,
        xs: &[f64],
        ys: &[f64],
        o0: &mut [f64],
        o1: &mut [f64],
    ) {
        for (((x, y), a), b) in xs.iter().zip(ys).zip(o0.iter_mut()).zip(o1.iter_mut()) {
            [*a, *b] = self.bilinear2(k0, k1, *x, *y);
        }
    }

    // No FMA contraction happens in Rust (a·b + c stays two roundings), so these give the
    // scalar path's bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512vl,avx512dq,fma")]
    unsafe fn chunk_avx512(
        &self,
        k0: usize,
        k1: usize,
        xs: &[f64],
        ys: &[f64],
        o0: &mut [f64],
        o1: &mut [f64],
    ) {
        self.chunk_plain(k0, k1, xs, ys, o0, o1)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn chunk_avx2(
        &self,
        k0: usize,
        k1: usize,
        xs: &[f64],
        ys: &[f64],
        o0: &mut [f64],
        o1: &mut [f64],
    ) {
        self.chunk_plain(k0, k1, xs, ys, o0, o1)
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

/// A two-output bilinear [`Surface`]'s lookup at one point, for a caller's loop whose
/// points are nearly always strictly inside the grid: the same arithmetic as
/// [`Surface::eval`], so the same bits. Why a second form:
/// - `eval` clips each axis by two comparisons that sit between the input and the
///   table's loads. Here a point inside takes a branch instead, which the processor
///   predicts and runs beside the loads; a point on or beyond an edge, or NaN, leaves by
///   a cold call to `eval` itself.
/// - The grid's constants are read once, when the lookup is made, instead of through the
///   surface at every point (the compiler did not hoist them out of a servo loop).
#[derive(Debug, Clone, Copy)]
pub struct PairLookup<'a> {
    x0: f64,
    y0: f64,
    inv_dx: f64,
    inv_dy: f64,
    umax_x: f64,
    umax_y: f64,
    nx: usize,
    values: &'a [f64],
    surface: &'a Surface,
}

impl PairLookup<'_> {
    /// Outputs 0 and 1 at (x, y), as [`Surface::eval`].
    #[inline(always)]
    pub fn eval(&self, x: f64, y: f64) -> [f64; 2] {
        let ux = (x - self.x0) * self.inv_dx;
        let uy = (y - self.y0) * self.inv_dy;
        // Strictly inside, `on_axis` leaves u as it is, the cell below u is at most n − 2
        // (so `locate`'s `min` changes nothing), and u > 0 keeps the sign of a zero
        // fraction. False for NaN.
        if !(ux > 0.0 && ux < self.umax_x && uy > 0.0 && uy < self.umax_y) {
            return self.surface.eval_cold(x, y);
        }
        // SAFETY: 0 < u < n − 1 ≤ MAX_SURFACE_SIDE − 1, so u truncates to a u32.
        let (ix, iy) = unsafe {
            (
                ux.to_int_unchecked::<u32>() as usize,
                uy.to_int_unchecked::<u32>() as usize,
            )
        };
        let (fx, fy) = (ux - ix as f64, uy - iy as f64);
        let b = (iy * self.nx + ix) * 2;
        let r = b + self.nx * 2;
        let v = self.values.as_ptr();
        // SAFETY: ix ≤ nx − 2 and iy ≤ ny − 2, the indices of `bilinear2` for two
        // outputs, below `values.len()` = nx·ny·2 (see there).
        let lerp = |k: usize| unsafe { cell_lerp(v, b, r, 2, k, fx, fy) };
        [lerp(0), lerp(1)]
    }
}
