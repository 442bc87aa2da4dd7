//! Evaluation: fuzzification, rule strengths, implication, aggregation, defuzzification.
//!
//! One evaluation writes into a caller's output slice and uses a [`Workspace`] of buffers
//! sized once per system, so the steady state allocates nothing. Policies:
//! - inputs outside their universe are clipped to it ([`OutOfRange::Saturate`], default)
//!   or evaluated raw ([`OutOfRange::Raw`], MATLAB);
//! - when no rule fires for an output (every firing strength 0, or an empty aggregated
//!   set) the output follows its [`NoRuleFired`] policy (the middle of the range unless
//!   the file or the caller says otherwise).

use std::cell::RefCell;

use rayon::prelude::*;

use super::exact::{self, Aggregate, Implied};
use super::methods::{SNorm, TNorm};
use super::system::{
    Aggregation, AndMethod, Defuzz, Fis, Kind, NoRuleFired, OutOfRange, Resolution, SampleTable,
};
use crate::interrupt::Cancel;
use crate::{Error, Result};

/// The aggregate at the sample points, and the points when the system has no table.
#[derive(Debug, Default, Clone)]
struct SampleBuffers {
    mu: Vec<f64>,
    points: Vec<f64>,
}

impl SampleBuffers {
    fn fit(&mut self, n: usize) {
        grow(&mut self.mu, n);
        grow(&mut self.points, n);
    }
}

/// Reusable buffers for [`Fis::evaluate_with`]; one per thread.
#[derive(Debug, Default, Clone)]
pub struct Workspace {
    x: Vec<f64>,
    mu: Vec<f64>,
    w: Vec<f64>,
    level: Vec<f64>,
    kernel: super::kernel::Scratch,
    samples: SampleBuffers,
    exact: exact::Scratch,
    sets: Vec<Implied>,
}

impl Workspace {
    /// Buffers for `fis` (they grow on demand for a larger system).
    pub fn new(fis: &Fis) -> Workspace {
        let mut ws = Workspace::default();
        ws.fit(fis);
        ws
    }

    fn fit(&mut self, fis: &Fis) {
        let max_terms = fis
            .spec
            .outputs
            .iter()
            .map(|v| v.terms.len())
            .max()
            .unwrap_or(0);
        grow(&mut self.x, fis.n_inputs());
        grow(&mut self.mu, fis.n_input_terms);
        grow(&mut self.w, fis.spec.rules.len());
        grow(&mut self.level, max_terms);
        if let Resolution::Points(n) | Resolution::Midpoints(n) = fis.spec.resolution {
            self.samples.fit(n);
        }
    }
}

fn grow(v: &mut Vec<f64>, n: usize) {
    if v.len() < n {
        v.resize(n, 0.0);
    }
}

thread_local! {
    static WORKSPACE: RefCell<Workspace> = RefCell::new(Workspace::default());
}

/// Samples used by mom/som/lom when the aggregation is not max (no closed form).
const FALLBACK_POINTS: usize = 10_001;
/// Batches of at least this many rows run on all cores.
pub const PARALLEL_ROWS: usize = 10_000;
/// Rows per parallel chunk (also the cancel poll interval).
const CHUNK_ROWS: usize = 1024;

impl Fis {
    /// Evaluate one input vector `x` (one value per input, in its universe's units) into
    /// `out` (one value per output). Uses a thread-local [`Workspace`]: allocation-free
    /// once the thread has evaluated a system this large.
    pub fn evaluate_into(&self, x: &[f64], out: &mut [f64]) -> Result<()> {
        WORKSPACE.with(|ws| match ws.try_borrow_mut() {
            Ok(mut ws) => self.evaluate_with(&mut ws, x, out),
            Err(_) => self.evaluate_with(&mut Workspace::new(self), x, out),
        })
    }

    /// Evaluate row-major `inputs` (N × n_inputs) into `out` (N × n_outputs), polling
    /// `cancel` every 1024 rows; batches of [`PARALLEL_ROWS`] or more run on all cores.
    pub fn evaluate_batch(
        &self,
        inputs: &[f64],
        out: &mut [f64],
        cancel: &dyn Cancel,
    ) -> Result<()> {
        self.evaluate_batch_threads(inputs, out, 0, cancel)
    }

    /// [`Fis::evaluate_batch`] on `threads` threads (0: all cores; 1: this thread). Every
    /// row is evaluated alone, so the result has the same bits for any thread count.
    pub fn evaluate_batch_threads(
        &self,
        inputs: &[f64],
        out: &mut [f64],
        threads: usize,
        cancel: &dyn Cancel,
    ) -> Result<()> {
        let (ni, no) = (self.n_inputs(), self.n_outputs());
        if inputs.len() % ni != 0 || out.len() != inputs.len() / ni * no {
            return Err(Error::invalid(
                "inputs",
                format!("{} values", inputs.len()),
                format!("rows of {ni} inputs with {no} outputs each"),
            ));
        }
        let rows = inputs.len() / ni;
        let chunk = |k: usize, x: &[f64], o: &mut [f64], c: &dyn Cancel| -> Result<()> {
            if c.cancelled() {
                return Err(Error::Interrupted);
            }
            let mut ws = Workspace::new(self);
            for (i, (x, o)) in x.chunks_exact(ni).zip(o.chunks_exact_mut(no)).enumerate() {
                self.evaluate_with(&mut ws, x, o)
                    .map_err(|e| at_row(e, k * CHUNK_ROWS + i))?;
            }
            Ok(())
        };
        let parts = inputs
            .chunks(CHUNK_ROWS * ni)
            .zip(out.chunks_mut(CHUNK_ROWS * no));
        if threads == 1 || rows < PARALLEL_ROWS {
            return parts
                .enumerate()
                .try_for_each(|(k, (x, o))| chunk(k, x, o, cancel));
        }
        let results: Vec<Result<()>> = crate::interrupt::watched(
            threads,
            "fuzzy",
            cancel,
            || true,
            |c, _| {
                inputs
                    .par_chunks(CHUNK_ROWS * ni)
                    .zip(out.par_chunks_mut(CHUNK_ROWS * no))
                    .enumerate()
                    .map(|(k, (x, o))| chunk(k, x, o, c))
                    .collect()
            },
        )?;
        // The first failing row in row order, whichever thread met it first.
        results.into_iter().collect()
    }

    /// Evaluate with explicit buffers (see [`Fis::evaluate_into`]).
    pub fn evaluate_with(&self, ws: &mut Workspace, x: &[f64], out: &mut [f64]) -> Result<()> {
        let spec = &self.spec;
        if x.len() != spec.inputs.len() {
            return Err(Error::invalid(
                "inputs",
                format!("{} values", x.len()),
                format!("{} (one per input)", spec.inputs.len()),
            ));
        }
        if out.len() != spec.outputs.len() {
            return Err(Error::invalid(
                "outputs",
                format!("{} slots", out.len()),
                format!("{} (one per output)", spec.outputs.len()),
            ));
        }
        if let Some(k) = &self.kernel {
            return k.evaluate(self, &mut ws.kernel, x, out);
        }
        self.evaluate_generic(ws, x, out)
    }

    /// Output `j` when no rule fires for it.
    pub(crate) fn no_rule_value(&self, j: usize) -> f64 {
        let r = self.spec.outputs[j].range;
        match self.spec.no_rule_fired.get(j) {
            Some(NoRuleFired::Value(v)) => *v,
            Some(NoRuleFired::Nan) => f64::NAN,
            _ => middle(r),
        }
    }

    /// The general evaluation (every system; the kernel's reference in its tests).
    pub(crate) fn evaluate_generic(
        &self,
        ws: &mut Workspace,
        x: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let spec = &self.spec;
        ws.fit(self);
        // Fuzzify.
        for (i, var) in spec.inputs.iter().enumerate() {
            let mut v = x[i];
            if !v.is_finite() {
                return Err(Error::invalid(
                    format!("input {} ({})", i + 1, var.name),
                    v,
                    "a finite number",
                ));
            }
            if spec.out_of_range == OutOfRange::Saturate {
                v = v.clamp(var.range[0], var.range[1]);
            }
            ws.x[i] = v;
            let off = self.input_offset[i];
            for (k, t) in var.terms.iter().enumerate() {
                ws.mu[off + k] = t.mf.eval(v);
            }
        }
        // Firing strengths, from the flattened antecedents (see `Fis::new`).
        let (and, or) = (spec.and_method.norm(), spec.or_method.norm());
        let all_min_and = spec.and_method == AndMethod::Min;
        for (r, rule) in spec.rules.iter().enumerate() {
            let lits =
                &self.literals[self.literal_start[r] as usize..self.literal_start[r + 1] as usize];
            let mut s: f64 = if rule.and { 1.0 } else { 0.0 };
            if rule.and && all_min_and {
                for &l in lits {
                    let m = ws.mu[(l >> 1) as usize];
                    s = s.min(if l & 1 == 1 { 1.0 - m } else { m });
                }
            } else {
                for &l in lits {
                    let m = ws.mu[(l >> 1) as usize];
                    let m = if l & 1 == 1 { 1.0 - m } else { m };
                    s = if rule.and {
                        and.apply(s, m)
                    } else {
                        or.apply(s, m)
                    };
                }
            }
            ws.w[r] = rule.weight * s;
        }
        for (j, o) in out.iter_mut().enumerate() {
            let v = match spec.kind {
                Kind::Sugeno => self.sugeno_output(ws, j),
                Kind::Mamdani => self.mamdani_output(ws, j),
            };
            *o = v.unwrap_or_else(|| self.no_rule_value(j));
        }
        Ok(())
    }

    fn sugeno_output(&self, ws: &Workspace, j: usize) -> Option<f64> {
        let var = &self.spec.outputs[j];
        let (mut num, mut den) = (0.0, 0.0);
        for (r, rule) in self.spec.rules.iter().enumerate() {
            let k = rule.consequent[j];
            if k <= 0 || ws.w[r] <= 0.0 {
                continue;
            }
            let z = var.terms[k as usize - 1]
                .mf
                .consequent(&ws.x[..self.n_inputs()]);
            num += ws.w[r] * z;
            den += ws.w[r];
        }
        if den <= 0.0 {
            return None;
        }
        let v = match self.spec.defuzz {
            Defuzz::WtSum => num,
            _ => num / den,
        };
        v.is_finite().then_some(v)
    }

    fn mamdani_output(&self, ws: &mut Workspace, j: usize) -> Option<f64> {
        let spec = &self.spec;
        let var = &spec.outputs[j];
        let [lo, hi] = var.range;
        let nt = var.terms.len();
        // Per-set levels: with max aggregation, max_r T(w_r, μ_t) = T(max_r w_r, μ_t).
        let max_agg = spec.aggregation == Aggregation::Max;
        ws.level[..nt].fill(0.0);
        let mut any = false;
        for &(r, t) in &self.consequents[j] {
            let w = ws.w[r as usize];
            if w > 0.0 {
                any = true;
                let l = &mut ws.level[t as usize];
                *l = l.max(w);
            }
        }
        if !any {
            return None;
        }
        if let (Resolution::Exact, Defuzz::Centroid, Some(lc)) =
            (spec.resolution, spec.defuzz, &self.closed_form[j])
        {
            if max_agg && spec.implication == super::system::Implication::Min {
                let (m0, m1) = lc.moments(&ws.level[..nt]);
                return (m0 > 0.0 && m1.is_finite()).then(|| (m1 / m0).clamp(lo, hi));
            }
        }
        // The implied sets: one per set (max) or one per rule (other aggregations).
        let mut sets = std::mem::take(&mut ws.sets);
        sets.clear();
        if max_agg {
            for t in 0..nt {
                if ws.level[t] > 0.0 {
                    sets.push(Implied {
                        term: t as u32,
                        level: ws.level[t],
                    });
                }
            }
        } else {
            for &(r, t) in &self.consequents[j] {
                if ws.w[r as usize] > 0.0 {
                    sets.push(Implied {
                        term: t,
                        level: ws.w[r as usize],
                    });
                }
            }
        }
        let agg = Aggregate {
            sets: &sets,
            terms: &var.terms,
            kinks: &self.prep.kinks[j],
            imp: spec.implication.norm(),
            agg: spec.aggregation.norm(),
            lo,
            hi,
        };
        let value = match spec.resolution {
            Resolution::Points(n) | Resolution::Midpoints(n) => sampled(
                &agg,
                self.prep.tables[j].as_ref(),
                n,
                matches!(spec.resolution, Resolution::Midpoints(_)),
                spec.defuzz,
                &mut ws.samples,
            ),
            Resolution::Exact => {
                let maxima = matches!(spec.defuzz, Defuzz::Mom | Defuzz::Som | Defuzz::Lom);
                if maxima && agg.agg != SNorm::Max {
                    ws.samples.fit(FALLBACK_POINTS);
                    sampled(
                        &agg,
                        None,
                        FALLBACK_POINTS,
                        false,
                        spec.defuzz,
                        &mut ws.samples,
                    )
                } else {
                    agg.defuzzify(spec.defuzz, &mut ws.exact)
                }
            }
        };
        ws.sets = sets;
        value.filter(|v| v.is_finite())
    }
}

fn at_row(e: Error, row: usize) -> Error {
    match e {
        Error::InvalidParameter {
            name,
            value,
            allowed,
        } => Error::InvalidParameter {
            name: format!("{name} (row {row})"),
            value,
            allowed,
        },
        e => e,
    }
}

#[inline]
fn middle(r: [f64; 2]) -> f64 {
    0.5 * (r[0] + r[1])
}

/// Sampled defuzzification on `n` points: MATLAB's (ends included, `midpoint` false) or
/// fuzzylite's (bin midpoints, with its bisector and maximum conventions). `None` when
/// every sample is 0.
/// Sample `i` of `n` on [lo, hi]: MATLAB's points (ends included) or bin midpoints.
#[inline]
pub(crate) fn sample_point(lo: f64, hi: f64, n: usize, midpoint: bool, i: usize) -> f64 {
    if midpoint {
        lo + (i as f64 + 0.5) * ((hi - lo) / n as f64)
    } else if i + 1 == n {
        hi
    } else {
        lo + i as f64 * ((hi - lo) / (n - 1) as f64)
    }
}

/// The aggregate at the `n` sample points into `mu` and the points into `y`: from the
/// system's table when it has one (set by set, a loop the compiler vectorises), else
/// point by point. Both fold the sets in the same order with the same operations: the
/// same bits.
fn aggregate_samples<'a>(
    agg: &Aggregate,
    table: Option<&'a SampleTable>,
    n: usize,
    midpoint: bool,
    mu: &mut [f64],
    y: &'a mut [f64],
) -> &'a [f64] {
    let mu = &mut mu[..n];
    let Some(tab) = table else {
        let y = &mut y[..n];
        for (i, (b, y)) in mu.iter_mut().zip(y.iter_mut()).enumerate() {
            *y = sample_point(agg.lo, agg.hi, n, midpoint, i);
            *b = agg.value_all(*y);
        }
        return y;
    };
    mu.fill(0.0);
    for set in agg.sets {
        let row = &tab.members[set.term as usize * n..(set.term as usize + 1) * n];
        let l = set.level;
        // Compare-and-select min and max (memberships are never NaN): one instruction
        // each, where f64::min/max add NaN handling to every sample.
        match (agg.imp, agg.agg) {
            (TNorm::Min, SNorm::Max) => {
                for (b, &m) in mu.iter_mut().zip(row) {
                    *b = larger(*b, smaller(l, m));
                }
            }
            (TNorm::Prod, SNorm::Max) => {
                for (b, &m) in mu.iter_mut().zip(row) {
                    *b = larger(*b, l * m);
                }
            }
            (TNorm::Min, SNorm::Sum) => {
                for (b, &m) in mu.iter_mut().zip(row) {
                    *b += smaller(l, m);
                }
            }
            (TNorm::Prod, SNorm::Sum) => {
                for (b, &m) in mu.iter_mut().zip(row) {
                    *b += l * m;
                }
            }
            (imp, s) => {
                for (b, &m) in mu.iter_mut().zip(row) {
                    *b = s.apply(*b, imp.apply(l, m));
                }
            }
        }
    }
    &tab.points
}

#[inline]
fn larger(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline]
fn smaller(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// Σ μ_i and Σ y_i μ_i, in four interleaved partial sums (a loop the compiler vectorises;
/// a sequential sum differs only by rounding).
fn centroid_sums(mu: &[f64], y: &[f64]) -> (f64, f64) {
    let (mut area, mut moment) = ([0.0f64; 4], [0.0f64; 4]);
    let (mc, yc) = (mu.chunks_exact(4), y.chunks_exact(4));
    let (mr, yr) = (mc.remainder(), yc.remainder());
    for (m, y) in mc.zip(yc) {
        for k in 0..4 {
            area[k] += m[k];
            moment[k] += y[k] * m[k];
        }
    }
    for (k, (&m, &y)) in mr.iter().zip(yr).enumerate() {
        area[k] += m;
        moment[k] += y * m;
    }
    let sum = |a: [f64; 4]| (a[0] + a[1]) + (a[2] + a[3]);
    (sum(area), sum(moment))
}

fn sampled(
    agg: &Aggregate,
    table: Option<&SampleTable>,
    n: usize,
    midpoint: bool,
    defuzz: Defuzz,
    ws: &mut SampleBuffers,
) -> Option<f64> {
    let (lo, hi) = (agg.lo, agg.hi);
    let ys = aggregate_samples(agg, table, n, midpoint, &mut ws.mu, &mut ws.points);
    let y = |i: usize| ys[i];
    let mu = &ws.mu[..n];
    let peak = || mu.iter().fold(0.0, |p, &m| larger(p, m));
    Some(match defuzz {
        Defuzz::Centroid => {
            let (total, moment) = centroid_sums(mu, ys);
            moment / total
        }
        Defuzz::Bisector if midpoint => {
            // fuzzylite: fill the two ends' areas towards each other, then weigh.
            let (mut left, mut right, mut la, mut ra) = (0usize, 0usize, 0.0, 0.0);
            let (mut xl, mut xr) = (lo, hi);
            for _ in 0..n {
                if la <= ra {
                    xl = y(left);
                    la += mu[left];
                    left += 1;
                } else {
                    xr = y(n - 1 - right);
                    ra += mu[n - 1 - right];
                    right += 1;
                }
            }
            (la * xr + ra * xl) / (la + ra)
        }
        Defuzz::Bisector => {
            let total: f64 = mu.iter().sum();
            let mut acc = 0.0;
            for (i, m) in mu.iter().enumerate() {
                acc += m;
                if acc >= 0.5 * total {
                    return Some(y(i));
                }
            }
            hi
        }
        Defuzz::Mom if midpoint => {
            // fuzzylite: the middle of the first plateau at the maximum.
            let peak = peak();
            let first = mu.iter().position(|&m| m == peak).unwrap_or(0);
            let run = mu[first..].iter().take_while(|&&m| m == peak).count();
            0.5 * (y(first) + y(first + run - 1))
        }
        Defuzz::Mom => {
            let peak = peak();
            let (mut s, mut c) = (0.0, 0.0);
            for (i, &m) in mu.iter().enumerate() {
                if m == peak {
                    s += y(i);
                    c += 1.0;
                }
            }
            s / c
        }
        Defuzz::Som => {
            let peak = peak();
            mu.iter().position(|&m| m == peak).map_or(lo, y)
        }
        Defuzz::Lom => {
            let peak = peak();
            mu.iter().rposition(|&m| m == peak).map_or(hi, y)
        }
        Defuzz::WtAver | Defuzz::WtSum => return None,
    })
}
