//! The closed-form centroid of a max of clipped gaussians with one σ ("layer cake").
//!
//! With min implication and max aggregation the output set is f(y) = max_t min(h_t, g_t(y)),
//! g_t(y) = exp(−(y−c_t)²/(2σ²)). Its super-level set {f ≥ λ} ∩ [lo, hi] is the union of the
//! intervals [c_t − σ r, c_t + σ r], r = √(−2 ln λ), over the sets with h_t ≥ λ. So
//!
//!   ∫ f dy = ∫₀¹ |{f ≥ λ}| dλ,   ∫ y f dy = ∫₀¹ ∫_{f ≥ λ} y dy dλ,
//!
//! and between the levels where a set joins, two neighbouring intervals meet or an end
//! reaches the universe's edge, both inner integrals are polynomials of degree ≤ 2 in r.
//! Their λ-integrals are closed forms: ∫₀^λ r dλ = λ r + √(π/2) erfc(r/√2) and
//! ∫₀^λ r² dλ = λ (2 + r²). The result has no sampling error: only rounding, and sets
//! whose level is below 1e-13·∫f / width are left out, which moves the centroid by less
//! than 1e-13 of the range.

use super::mf::Mf;
use super::system::Variable;

/// Precomputed per output: one σ and every centre inside the universe.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerCake {
    pub sigma: f64,
    pub lo: f64,
    pub hi: f64,
    /// The sets' centres, in the variable's order.
    pub centres: Vec<f64>,
    /// (r, λ, ∫r dλ, ∫r² dλ) at every breakpoint that depends on the sets alone (ends
    /// reaching the universe's edges, pairs of intervals meeting), sorted by r: the
    /// evaluation looks them up instead of calling exp and erfc.
    table: Vec<[f64; 4]>,
}

const SQRT_PI_2: f64 = 1.253_314_137_315_500_3;

/// ∫₀^λ r dλ and ∫₀^λ r² dλ at the level λ whose r = √(−2 ln λ) is given (r = ∞ ↔ λ = 0).
#[inline]
fn fg(r: f64) -> (f64, f64, f64) {
    if !r.is_finite() {
        return (0.0, 0.0, 0.0);
    }
    let lam = (-0.5 * r * r).exp();
    let f = lam * r + SQRT_PI_2 * libm::erfc(r * std::f64::consts::FRAC_1_SQRT_2);
    let g = lam * (2.0 + r * r);
    (lam, f, g)
}

#[inline]
fn r_of(level: f64) -> f64 {
    if level <= 0.0 {
        f64::INFINITY
    } else if level >= 1.0 {
        0.0
    } else {
        (-2.0 * level.ln()).sqrt()
    }
}

impl LayerCake {
    #[inline]
    fn fg_at(&self, r: f64) -> (f64, f64, f64) {
        match self.table.binary_search_by(|e| e[0].total_cmp(&r)) {
            Ok(i) => {
                let e = self.table[i];
                (e[1], e[2], e[3])
            }
            Err(_) => fg(r),
        }
    }

    /// The integrator for `var`, when its sets are gaussians of one σ (to 1e-12 relative)
    /// centred inside its universe; `None` otherwise.
    pub fn for_output(var: &Variable) -> Option<LayerCake> {
        let [lo, hi] = var.range;
        let mut sigma = None;
        let mut centres = Vec::with_capacity(var.terms.len());
        for t in &var.terms {
            if let Mf::Gaussian { mean, .. } = t.mf {
                centres.push(mean);
            }
            match t.mf {
                Mf::Gaussian { sigma: s, mean } if mean >= lo && mean <= hi => match sigma {
                    None => sigma = Some(s),
                    Some(s0) if (s - s0).abs() <= 1e-12 * s0 => {}
                    _ => return None,
                },
                _ => return None,
            }
        }
        let sigma = sigma?;
        let mut table = Vec::new();
        if centres.len() <= 64 {
            for (i, &a) in centres.iter().enumerate() {
                table.push((a - lo) / sigma);
                table.push((hi - a) / sigma);
                for &b in &centres[i + 1..] {
                    table.push((a.max(b) - a.min(b)) / (2.0 * sigma));
                }
            }
        }
        table.sort_by(|a, b| a.total_cmp(b));
        table.dedup();
        let table = table
            .into_iter()
            .map(|r| {
                let (l, f, g) = fg(r);
                [r, l, f, g]
            })
            .collect();
        Some(LayerCake {
            sigma,
            lo,
            hi,
            centres,
            table,
        })
    }

    /// (∫ f, ∫ y f) over [lo, hi] for the sets clipped at `levels` (entries ≤ 0 are
    /// inactive). `order` and `active` are scratch of the sets' count.
    pub fn moments(&self, levels: &[f64], order: &mut [usize], active: &mut [f64]) -> (f64, f64) {
        let centres = &self.centres;
        let n = centres.len().min(levels.len());
        // Sets by descending level (insertion sort: a handful of sets).
        let mut k_total = 0;
        for t in 0..n {
            let q = levels[t].min(1.0);
            if q > 0.0 {
                let mut i = k_total;
                while i > 0 && levels[order[i - 1]].min(1.0) < q {
                    order[i] = order[i - 1];
                    i -= 1;
                }
                order[i] = t;
                k_total += 1;
            }
        }
        let s = self.sigma;
        let (mut m0, mut m1) = (0.0, 0.0);
        // `active` holds the centres of the sets joined so far, sorted ascending.
        let mut k = 0;
        let mut idx = 0;
        let mut carry: Option<(f64, (f64, f64, f64))> = None;
        while idx < k_total {
            // Join every set at this level (equal levels join together).
            let q = levels[order[idx]].min(1.0);
            while idx < k_total && levels[order[idx]].min(1.0) == q {
                let c = centres[order[idx]];
                let mut i = k;
                while i > 0 && active[i - 1] > c {
                    active[i] = active[i - 1];
                    i -= 1;
                }
                active[i] = c;
                k += 1;
                idx += 1;
            }
            let mut q_next = if idx < k_total {
                levels[order[idx]].min(1.0)
            } else {
                0.0
            };
            // Below the level q_next everything left adds at most q_next·w to ∫f and moves
            // the centroid by at most q_next·w²/∫f: once that is under 1e-13·w (w = the
            // universe's width), integrate the rest in one band down to λ = 0 — the sets
            // still to join change the result by less than 1e-13 of the range.
            let width = self.hi - self.lo;
            if q_next > 0.0 && m0 > 0.0 && q_next * width <= 1e-13 * m0 {
                q_next = 0.0;
                idx = k_total;
            }
            // The band λ ∈ (q_next, q]  ↔  r ∈ [r_top, r_bot).
            let r_top = r_of(q);
            let r_bot = r_of(q_next);
            let x1 = active[0];
            let xk = active[k - 1];
            // Breakpoints in r: gaps closing and ends reaching the universe's edges.
            let r_lo = (x1 - self.lo) / s;
            let r_hi = (self.hi - xk) / s;
            // Walk the band in sub-intervals between breakpoints, in increasing r.
            let mut ra = r_top;
            let (mut lam_a, mut fa, mut ga) = match carry {
                Some((r, v)) if r == r_top => v,
                _ => self.fg_at(ra),
            };
            loop {
                // Next breakpoint above ra.
                let mut rb = r_bot;
                for &c in &[r_lo, r_hi] {
                    if c > ra && c < rb {
                        rb = c;
                    }
                }
                for w in active[..k].windows(2) {
                    let c = (w[1] - w[0]) / (2.0 * s);
                    if c > ra && c < rb {
                        rb = c;
                    }
                }
                // Coefficients at the middle of [ra, rb].
                let rm = if rb.is_finite() {
                    0.5 * (ra + rb)
                } else {
                    ra + 1.0
                };
                // m = a0 + a1 r ; M = b0 + b1 r + b2 r²
                let (mut a0, mut a1, mut b0, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
                // Outer ends.
                let (rl0, rl1) = if x1 - s * rm < self.lo {
                    (self.lo, 0.0)
                } else {
                    (x1, -s)
                };
                let (rr0, rr1) = if xk + s * rm > self.hi {
                    (self.hi, 0.0)
                } else {
                    (xk, s)
                };
                a0 += rr0 - rl0;
                a1 += rr1 - rl1;
                // (R² − L²)/2 with R = rr0 + rr1 r, L = rl0 + rl1 r.
                b0 += 0.5 * (rr0 * rr0 - rl0 * rl0);
                b1 += rr0 * rr1 - rl0 * rl1;
                b2 += 0.5 * (rr1 * rr1 - rl1 * rl1);
                // Open gaps (x_i + σr, x_{i+1} − σr): measure g − 2σr, moment (g − 2σr)·mid.
                for w in active[..k].windows(2) {
                    let g = w[1] - w[0];
                    if g > 2.0 * s * rm {
                        let mid = 0.5 * (w[0] + w[1]);
                        a0 -= g;
                        a1 += 2.0 * s;
                        b0 -= g * mid;
                        b1 += 2.0 * s * mid;
                    }
                }
                let (lam_b, fb, gb) = self.fg_at(rb);
                carry = Some((rb, (lam_b, fb, gb)));
                // λ decreases as r grows: ∫_{λb}^{λa}.
                let d0 = lam_a - lam_b;
                let d1 = fa - fb;
                let d2 = ga - gb;
                m0 += a0 * d0 + a1 * d1;
                m1 += b0 * d0 + b1 * d1 + b2 * d2;
                if rb >= r_bot || !rb.is_finite() {
                    break;
                }
                ra = rb;
                lam_a = lam_b;
                fa = fb;
                ga = gb;
            }
        }
        (m0, m1)
    }
}
