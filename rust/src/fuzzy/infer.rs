//! Evaluation: fuzzification, rule strengths, implication, aggregation, defuzzification.
//!
//! One evaluation writes into a caller's output slice and uses a [`Workspace`] of buffers
//! sized once per system, so the steady state allocates nothing. Policies:
//! - inputs outside their universe are clipped to it ([`OutOfRange::Saturate`], default)
//!   or evaluated raw ([`OutOfRange::Raw`], MATLAB);
//! - when no rule fires for an output (every firing strength 0, or an empty aggregated
//!   set) the output is the middle of its universe — never NaN (MATLAB's choice too).

use std::cell::RefCell;

use super::mf::Mf;
use super::system::{
    Aggregation, AndMethod, Defuzz, Fis, Implication, Kind, OrMethod, OutOfRange, Resolution,
};
use crate::interrupt::Cancel;
use crate::{Error, Result};

/// Reusable buffers for [`Fis::evaluate_with`]; one per thread.
#[derive(Debug, Default, Clone)]
pub struct Workspace {
    x: Vec<f64>,
    mu: Vec<f64>,
    w: Vec<f64>,
    level: Vec<f64>,
    kernel: super::kernel::Scratch,
    samples: Vec<f64>,
    panels: Vec<f64>,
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
        if let Resolution::Points(n) = fis.spec.resolution {
            grow(&mut self.samples, n);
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

/// Tolerance of the adaptive quadrature, relative to the universe's width (and height 1).
const ADAPTIVE_TOL: f64 = 1e-10;
/// Samples used by mom/som/lom when the aggregation is not max (no closed form).
const FALLBACK_POINTS: usize = 10_001;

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
    /// `cancel` every 4096 rows.
    pub fn evaluate_batch(
        &self,
        inputs: &[f64],
        out: &mut [f64],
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
        let mut ws = Workspace::new(self);
        for (i, (x, o)) in inputs
            .chunks_exact(ni)
            .zip(out.chunks_exact_mut(no))
            .enumerate()
        {
            if i % 4096 == 4095 && cancel.cancelled() {
                return Err(Error::Interrupted);
            }
            self.evaluate_with(&mut ws, x, o).map_err(|e| match e {
                Error::InvalidParameter {
                    name,
                    value,
                    allowed,
                } => Error::InvalidParameter {
                    name: format!("{name} (row {i})"),
                    value,
                    allowed,
                },
                e => e,
            })?;
        }
        Ok(())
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
                        match spec.and_method {
                            AndMethod::Min => s.min(m),
                            AndMethod::Prod => s * m,
                        }
                    } else {
                        match spec.or_method {
                            OrMethod::Max => s.max(m),
                            OrMethod::ProbOr => s + m - s * m,
                        }
                    };
                }
            }
            ws.w[r] = rule.weight * s;
        }
        for (j, o) in out.iter_mut().enumerate() {
            *o = match spec.kind {
                Kind::Sugeno => self.sugeno_output(ws, j),
                Kind::Mamdani => self.mamdani_output(ws, j),
            };
        }
        Ok(())
    }

    fn sugeno_output(&self, ws: &Workspace, j: usize) -> f64 {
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
            return middle(var.range);
        }
        match self.spec.defuzz {
            Defuzz::WtSum => num,
            _ => num / den,
        }
    }

    fn mamdani_output(&self, ws: &mut Workspace, j: usize) -> f64 {
        let spec = &self.spec;
        let var = &spec.outputs[j];
        let [lo, hi] = var.range;
        let nt = var.terms.len();
        // Per-set levels: with max aggregation, max_r imp(w_r, μ_t) = imp(max_r w_r, μ_t).
        let max_agg = spec.aggregation == Aggregation::Max;
        for l in ws.level[..nt].iter_mut() {
            *l = 0.0;
        }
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
            return middle(var.range);
        }
        let levels = &ws.level[..nt];
        let w = &ws.w[..spec.rules.len()];
        let agg = |y: f64| -> f64 {
            if max_agg {
                let mut m = 0.0f64;
                for (t, &h) in levels.iter().enumerate() {
                    if h > 0.0 {
                        m = m.max(imply(spec.implication, h, var.terms[t].mf.eval(y)));
                    }
                }
                m
            } else {
                let mut m = 0.0f64;
                for (r, rule) in spec.rules.iter().enumerate() {
                    let k = rule.consequent[j];
                    if k > 0 && w[r] > 0.0 {
                        let v = imply(spec.implication, w[r], var.terms[k as usize - 1].mf.eval(y));
                        m = match spec.aggregation {
                            Aggregation::Sum => m + v,
                            Aggregation::ProbOr => m + v - m * v,
                            Aggregation::Max => m.max(v),
                        };
                    }
                }
                m
            }
        };
        let value = match spec.resolution {
            Resolution::Points(n) => sampled(&agg, lo, hi, n, spec.defuzz, &mut ws.samples),
            Resolution::Exact => match spec.defuzz {
                Defuzz::Centroid => {
                    let closed = max_agg && spec.implication == Implication::Min;
                    let (m0, m1) = match (closed, &self.closed_form[j]) {
                        (true, Some(lc)) => lc.moments(levels),
                        _ => {
                            panels(var, &mut ws.panels);
                            adaptive_moments(&agg, &ws.panels)
                        }
                    };
                    if m0 > 0.0 && m1.is_finite() {
                        (m1 / m0).clamp(lo, hi)
                    } else {
                        middle(var.range)
                    }
                }
                Defuzz::Bisector => {
                    panels(var, &mut ws.panels);
                    adaptive_bisector(&agg, &ws.panels)
                }
                Defuzz::Mom | Defuzz::Som | Defuzz::Lom => {
                    if max_agg {
                        maxima(var, levels, spec.implication, spec.defuzz, &mut ws.panels)
                    } else {
                        grow(&mut ws.samples, FALLBACK_POINTS);
                        sampled(&agg, lo, hi, FALLBACK_POINTS, spec.defuzz, &mut ws.samples)
                    }
                }
                Defuzz::WtAver | Defuzz::WtSum => middle(var.range),
            },
        };
        if value.is_finite() {
            value
        } else {
            middle(var.range)
        }
    }
}

#[inline]
fn imply(imp: Implication, w: f64, mu: f64) -> f64 {
    match imp {
        Implication::Min => w.min(mu),
        Implication::Prod => w * mu,
    }
}

#[inline]
fn middle(r: [f64; 2]) -> f64 {
    0.5 * (r[0] + r[1])
}

/// MATLAB's sampled defuzzification on `n` points of [lo, hi], ends included.
fn sampled(
    agg: &dyn Fn(f64) -> f64,
    lo: f64,
    hi: f64,
    n: usize,
    defuzz: Defuzz,
    buf: &mut [f64],
) -> f64 {
    let step = (hi - lo) / (n - 1) as f64;
    let y = |i: usize| if i + 1 == n { hi } else { lo + i as f64 * step };
    let mut total = 0.0;
    let mut peak = 0.0f64;
    for (i, b) in buf[..n].iter_mut().enumerate() {
        *b = agg(y(i));
        total += *b;
        peak = peak.max(*b);
    }
    if total <= 0.0 {
        return 0.5 * (lo + hi);
    }
    let mu = &buf[..n];
    match defuzz {
        Defuzz::Centroid => mu.iter().enumerate().map(|(i, m)| y(i) * m).sum::<f64>() / total,
        Defuzz::Bisector => {
            let mut acc = 0.0;
            for (i, m) in mu.iter().enumerate() {
                acc += m;
                if acc >= 0.5 * total {
                    return y(i);
                }
            }
            hi
        }
        Defuzz::Mom => {
            let (mut s, mut c) = (0.0, 0.0);
            for (i, &m) in mu.iter().enumerate() {
                if m == peak {
                    s += y(i);
                    c += 1.0;
                }
            }
            s / c
        }
        Defuzz::Som => mu.iter().position(|&m| m == peak).map_or(lo, y),
        Defuzz::Lom => mu.iter().rposition(|&m| m == peak).map_or(hi, y),
        Defuzz::WtAver | Defuzz::WtSum => 0.5 * (lo + hi),
    }
}

/// Panel boundaries for the adaptive quadrature: the universe's ends and every kink,
/// peak and shoulder of the output sets inside it, sorted, so narrow sets are never
/// stepped over.
fn panels(var: &super::system::Variable, out: &mut Vec<f64>) {
    let [lo, hi] = var.range;
    out.clear();
    out.push(lo);
    out.push(hi);
    for t in &var.terms {
        let pts: [f64; 5] = match t.mf {
            Mf::Gaussian { sigma, mean } => [
                mean,
                mean - sigma,
                mean + sigma,
                mean - 3.0 * sigma,
                mean + 3.0 * sigma,
            ],
            Mf::Gauss2 {
                sigma1,
                mean1,
                sigma2,
                mean2,
            } => [
                mean1,
                mean2,
                mean1 - sigma1,
                mean2 + sigma2,
                mean1 - 3.0 * sigma1,
            ],
            Mf::Triangle { a, b, c } => [a, b, c, b, b],
            Mf::Trapezoid { a, b, c, d } => [a, b, c, d, d],
            Mf::Bell { a, c, .. } => [c, c - a, c + a, c - 3.0 * a, c + 3.0 * a],
            Mf::Sigmoid { a, c } => [
                c,
                c - 2.0 / a.abs().max(1e-300),
                c + 2.0 / a.abs().max(1e-300),
                c,
                c,
            ],
            Mf::Constant { .. } | Mf::Linear { .. } => [lo, lo, lo, lo, lo],
        };
        for p in pts {
            if p > lo && p < hi {
                out.push(p);
            }
        }
    }
    out.sort_by(|a, b| a.total_cmp(b));
    out.dedup();
}

/// Adaptive Simpson on (μ, y μ) over each panel; tolerance [`ADAPTIVE_TOL`]·width.
fn adaptive_moments(f: &dyn Fn(f64) -> f64, panels: &[f64]) -> (f64, f64) {
    let (lo, hi) = (panels[0], panels[panels.len() - 1]);
    let tol = ADAPTIVE_TOL * (hi - lo);
    let mut budget = 2_000_000usize;
    let (mut m0, mut m1) = (0.0, 0.0);
    for w in panels.windows(2) {
        let (a, b) = (w[0], w[1]);
        let c = 0.5 * (a + b);
        let (fa, fb, fc) = (f(a), f(b), f(c));
        let whole = simpson(a, b, fa, fc, fb);
        let (s0, s1) = simpson_rec(f, a, b, fa, fc, fb, whole, tol, 48, &mut budget);
        m0 += s0;
        m1 += s1;
    }
    (m0, m1)
}

fn simpson(a: f64, b: f64, fa: f64, fc: f64, fb: f64) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let h = (b - a) / 6.0;
    (
        h * (fa + 4.0 * fc + fb),
        h * (a * fa + 4.0 * c * fc + b * fb),
    )
}

#[allow(clippy::too_many_arguments)]
fn simpson_rec(
    f: &dyn Fn(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fc: f64,
    fb: f64,
    whole: (f64, f64),
    tol: f64,
    depth: u32,
    budget: &mut usize,
) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let (d, e) = (0.5 * (a + c), 0.5 * (c + b));
    let (fd, fe) = (f(d), f(e));
    let left = simpson(a, c, fa, fd, fc);
    let right = simpson(c, b, fc, fe, fb);
    let err = (left.0 + right.0 - whole.0).abs();
    let scale = a.abs().max(b.abs()).max(1.0);
    let err1 = (left.1 + right.1 - whole.1).abs() / scale;
    *budget = budget.saturating_sub(2);
    // At least 4 levels of splitting: Simpson's error estimate can be fooled by a kink
    // that the first samples straddle symmetrically.
    if depth == 0 || *budget == 0 || (depth <= 44 && err <= 15.0 * tol && err1 <= 15.0 * tol) {
        return (
            left.0 + right.0 + (left.0 + right.0 - whole.0) / 15.0,
            left.1 + right.1 + (left.1 + right.1 - whole.1) / 15.0,
        );
    }
    let l = simpson_rec(f, a, c, fa, fd, fc, left, 0.5 * tol, depth - 1, budget);
    let r = simpson_rec(f, c, b, fc, fe, fb, right, 0.5 * tol, depth - 1, budget);
    (l.0 + r.0, l.1 + r.1)
}

/// The bisector of the converged area: bisection on the adaptive integral from lo.
fn adaptive_bisector(f: &dyn Fn(f64) -> f64, panels: &[f64]) -> f64 {
    let (lo, hi) = (panels[0], panels[panels.len() - 1]);
    let total = adaptive_moments(f, panels).0;
    if total <= 0.0 {
        return 0.5 * (lo + hi);
    }
    let area_to = |y: f64| -> f64 {
        let mut acc = 0.0;
        for w in panels.windows(2) {
            if w[0] >= y {
                break;
            }
            let b = w[1].min(y);
            acc += adaptive_moments(f, &[w[0], b]).0;
        }
        acc
    };
    let (mut a, mut b) = (lo, hi);
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if area_to(m) < 0.5 * total {
            a = m;
        } else {
            b = m;
        }
        if b - a <= 1e-12 * (hi - lo) {
            break;
        }
    }
    0.5 * (a + b)
}

/// mom/som/lom from α-cuts (max aggregation): the height M of the aggregated set is the
/// largest clipped peak; the maximising set is the union of the cuts at M of the sets
/// that reach it.
fn maxima(
    var: &super::system::Variable,
    levels: &[f64],
    imp: Implication,
    defuzz: Defuzz,
    buf: &mut Vec<f64>,
) -> f64 {
    let [lo, hi] = var.range;
    // Each set's peak inside the universe.
    let peak_in = |mf: &Mf| -> f64 {
        let x = match *mf {
            Mf::Gaussian { mean, .. } => mean,
            Mf::Gauss2 { mean1, mean2, .. } => 0.5 * (mean1 + mean2),
            Mf::Triangle { b, .. } => b,
            Mf::Trapezoid { b, c, .. } => 0.5 * (b + c),
            Mf::Bell { c, .. } => c,
            Mf::Sigmoid { .. } => return mf.eval(lo).max(mf.eval(hi)),
            _ => return 0.0,
        };
        mf.eval(x.clamp(lo, hi))
    };
    let value = |t: usize| imply(imp, levels[t], peak_in(&var.terms[t].mf));
    let mut m = 0.0f64;
    for (t, &h) in levels.iter().enumerate() {
        if h > 0.0 {
            m = m.max(value(t));
        }
    }
    if m <= 0.0 {
        return 0.5 * (lo + hi);
    }
    buf.clear();
    for (t, &h) in levels.iter().enumerate() {
        if h > 0.0 && value(t) >= m * (1.0 - 1e-12) {
            let cut_level = match imp {
                Implication::Min => m,
                Implication::Prod => m / h,
            };
            let cut = var.terms[t]
                .mf
                .alpha_cut((cut_level * (1.0 - 1e-12)).min(1.0))
                .map(|(a, b)| (a.max(lo), b.min(hi)));
            if let Some((a, b)) = cut {
                if a <= b {
                    buf.push(a);
                    buf.push(b);
                }
            }
        }
    }
    if buf.is_empty() {
        return 0.5 * (lo + hi);
    }
    let pairs = buf.len() / 2;
    let (mut smallest, mut largest) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in 0..pairs {
        smallest = smallest.min(buf[2 * p]);
        largest = largest.max(buf[2 * p + 1]);
    }
    match defuzz {
        Defuzz::Som => smallest,
        Defuzz::Lom => largest,
        _ => {
            // Centre of the union of the intervals (or the mean of the points if it has no
            // length), as the mean of MATLAB's maximising samples converges to.
            sort_pairs(buf);
            let (mut len, mut mom, mut pts, mut npts) = (0.0, 0.0, 0.0, 0.0);
            let (mut a, mut b) = (buf[0], buf[1]);
            let mut flush = |a: f64, b: f64| {
                len += b - a;
                mom += 0.5 * (b * b - a * a);
                pts += 0.5 * (a + b);
                npts += 1.0;
            };
            for p in 1..pairs {
                let (c, d) = (buf[2 * p], buf[2 * p + 1]);
                if c <= b {
                    b = b.max(d);
                } else {
                    flush(a, b);
                    a = c;
                    b = d;
                }
            }
            flush(a, b);
            if len > 1e-12 * (hi - lo) {
                mom / len
            } else {
                pts / npts
            }
        }
    }
}

fn sort_pairs(buf: &mut [f64]) {
    // Insertion sort of (a, b) pairs by a: a handful of sets.
    let n = buf.len() / 2;
    for i in 1..n {
        let mut k = i;
        while k > 0 && buf[2 * (k - 1)] > buf[2 * k] {
            buf.swap(2 * (k - 1), 2 * k);
            buf.swap(2 * (k - 1) + 1, 2 * k + 1);
            k -= 1;
        }
    }
}
