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

/// Largest number of sets the closed form handles (stack buffers); more use quadrature.
pub const MAX_SETS: usize = 64;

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
        if var.terms.len() > MAX_SETS {
            return None;
        }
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
        {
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
        let mut ev_buf = [(0.0f64, 0u16); MAX_SETS + 2];
        while idx < k_total {
            let ev = &mut ev_buf;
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
            // Breakpoints in r: gaps closing and ends reaching the universe's edges. The
            // state just above r_top, then one O(1) update per breakpoint, in order.
            let r_lo = (x1 - self.lo) / s;
            let r_hi = (self.hi - xk) / s;
            let mut ne = 0;
            let (mut lo_clipped, mut hi_clipped) = (r_lo <= r_top, r_hi <= r_top);
            if !lo_clipped && r_lo < r_bot {
                ev[ne] = (r_lo, u16::MAX);
                ne += 1;
            }
            if !hi_clipped && r_hi < r_bot {
                ev[ne] = (r_hi, u16::MAX - 1);
                ne += 1;
            }
            let (mut sg, mut sgm, mut sm, mut n_open) = (0.0, 0.0, 0.0, 0.0);
            for i in 0..k - 1 {
                let (a, b) = (active[i], active[i + 1]);
                let c = (b - a) / (2.0 * s);
                if c > r_top {
                    let (g, mid) = (b - a, 0.5 * (a + b));
                    sg += g;
                    sgm += g * mid;
                    sm += mid;
                    n_open += 1.0;
                    if c < r_bot {
                        ev[ne] = (c, i as u16);
                        ne += 1;
                    }
                }
            }
            let ev = &mut ev[..ne];
            ev.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            let (lam_top, f_top, g_top) = match carry {
                Some((r, v)) if r == r_top => v,
                _ => self.fg_at(r_top),
            };
            let (mut lam_a, mut fa, mut ga) = (lam_top, f_top, g_top);
            let mut e = 0;
            loop {
                let (rb, kind) = if e < ev.len() { ev[e] } else { (r_bot, 0) };
                // m = a0 + a1 r ; M = b0 + b1 r + b2 r², from the ends and the open gaps.
                let (rl0, rl1) = if lo_clipped { (self.lo, 0.0) } else { (x1, -s) };
                let (rr0, rr1) = if hi_clipped { (self.hi, 0.0) } else { (xk, s) };
                let a0 = rr0 - rl0 - sg;
                let a1 = rr1 - rl1 + 2.0 * s * n_open;
                let b0 = 0.5 * (rr0 * rr0 - rl0 * rl0) - sgm;
                let b1 = rr0 * rr1 - rl0 * rl1 + 2.0 * s * sm;
                let b2 = 0.5 * (rr1 * rr1 - rl1 * rl1);
                let (lam_b, fb, gb) = self.fg_at(rb);
                // λ decreases as r grows: ∫_{λb}^{λa}.
                m0 += a0 * (lam_a - lam_b) + a1 * (fa - fb);
                m1 += b0 * (lam_a - lam_b) + b1 * (fa - fb) + b2 * (ga - gb);
                (lam_a, fa, ga) = (lam_b, fb, gb);
                if e >= ev.len() {
                    carry = Some((rb, (lam_b, fb, gb)));
                    break;
                }
                match kind {
                    u16::MAX => lo_clipped = true,
                    k if k == u16::MAX - 1 => hi_clipped = true,
                    i => {
                        let (a, b) = (active[i as usize], active[i as usize + 1]);
                        let (g, mid) = (b - a, 0.5 * (a + b));
                        sg -= g;
                        sgm -= g * mid;
                        sm -= mid;
                        n_open -= 1.0;
                    }
                }
                e += 1;
            }
        }
        (m0, m1)
    }
}
