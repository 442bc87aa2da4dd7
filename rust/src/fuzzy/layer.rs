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
    /// evaluation reads them instead of calling exp and erfc.
    table: Vec<[f64; 4]>,
    /// Each set's rank in centre order (ties by index).
    rank: Vec<u8>,
    /// The centres by rank.
    sorted: Vec<f64>,
    /// Per rank: the table entry where its interval reaches `lo` / `hi`.
    lo_at: Vec<u16>,
    hi_at: Vec<u16>,
    /// For ranks a < b, `gap_at[a·n + b]`: the table entry where their intervals meet.
    gap_at: Vec<u16>,
}

/// Largest number of sets the closed form handles (stack buffers); more use quadrature.
pub const MAX_SETS: usize = 64;
/// Up to this many sets the evaluation uses smaller stack buffers.
pub(crate) const SMALL: usize = 16;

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

const SQRT_PI: f64 = 1.772_453_850_905_516;

/// √(π/2)·erfc(r/√2), the erfc term of ∫₀^λ r dλ, at a level `q` = exp(−r²/2) that is
/// known. For x = r/√2 ≥ 1.25 fdlibm's erfc is exp(−x²)·exp(R/S − 0.5625)/x with R/S a
/// rational fit in 1/x²; exp(−x²) is the level itself, which saves one exp (and fdlibm's
/// splitting of x² for accuracy: here x² = r²/2 is the level's own exponent). Below 1.25,
/// fdlibm's erfc as it is.
#[inline]
pub(crate) fn tail(q: f64, r: f64) -> f64 {
    let x = r * std::f64::consts::FRAC_1_SQRT_2;
    if x.is_nan() || x < 1.25 {
        return SQRT_PI_2 * libm::erfc(x);
    }
    if !x.is_finite() {
        return 0.0;
    }
    let s = 1.0 / (x * x);
    let (num, den) = if x < 1.0 / 0.35 {
        (
            fd::RA0
                + s * (fd::RA1
                    + s * (fd::RA2
                        + s * (fd::RA3
                            + s * (fd::RA4 + s * (fd::RA5 + s * (fd::RA6 + s * fd::RA7)))))),
            1.0 + s
                * (fd::SA1
                    + s * (fd::SA2
                        + s * (fd::SA3
                            + s * (fd::SA4
                                + s * (fd::SA5 + s * (fd::SA6 + s * (fd::SA7 + s * fd::SA8))))))),
        )
    } else {
        (
            fd::RB0
                + s * (fd::RB1
                    + s * (fd::RB2 + s * (fd::RB3 + s * (fd::RB4 + s * (fd::RB5 + s * fd::RB6))))),
            1.0 + s
                * (fd::SB1
                    + s * (fd::SB2
                        + s * (fd::SB3
                            + s * (fd::SB4 + s * (fd::SB5 + s * (fd::SB6 + s * fd::SB7)))))),
        )
    };
    // √(π/2)·exp(−x²)·E/x with √(π/2)/x = √π/r.
    q * SQRT_PI * (num / den - 0.5625).exp() / r
}

/// fdlibm's rational fits of erfc on [1.25, 1/0.35) (RA/SA) and [1/0.35, 28) (RB/SB),
/// from FreeBSD `s_erf.c` via the `libm` crate:
///
/// Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
/// Developed at SunPro, a Sun Microsystems, Inc. business.
/// Permission to use, copy, modify, and distribute this
/// software is freely granted, provided that this notice
/// is preserved.
#[allow(clippy::excessive_precision)]
mod fd {
    pub const RA0: f64 = -9.86494403484714822705e-03;
    pub const RA1: f64 = -6.93858572707181764372e-01;
    pub const RA2: f64 = -1.05586262253232909814e+01;
    pub const RA3: f64 = -6.23753324503260060396e+01;
    pub const RA4: f64 = -1.62396669462573470355e+02;
    pub const RA5: f64 = -1.84605092906711035994e+02;
    pub const RA6: f64 = -8.12874355063065934246e+01;
    pub const RA7: f64 = -9.81432934416914548592e+00;
    pub const SA1: f64 = 1.96512716674392571292e+01;
    pub const SA2: f64 = 1.37657754143519042600e+02;
    pub const SA3: f64 = 4.34565877475229228821e+02;
    pub const SA4: f64 = 6.45387271733267880336e+02;
    pub const SA5: f64 = 4.29008140027567833386e+02;
    pub const SA6: f64 = 1.08635005541779435134e+02;
    pub const SA7: f64 = 6.57024977031928170135e+00;
    pub const SA8: f64 = -6.04244152148580987438e-02;
    pub const RB0: f64 = -9.86494292470009928597e-03;
    pub const RB1: f64 = -7.99283237680523006574e-01;
    pub const RB2: f64 = -1.77579549177547519889e+01;
    pub const RB3: f64 = -1.60636384855821916062e+02;
    pub const RB4: f64 = -6.37566443368389627722e+02;
    pub const RB5: f64 = -1.02509513161107724954e+03;
    pub const RB6: f64 = -4.83519191608651397019e+02;
    pub const SB1: f64 = 3.03380607434824582924e+01;
    pub const SB2: f64 = 3.25792512996573918826e+02;
    pub const SB3: f64 = 1.53672958608443695994e+03;
    pub const SB4: f64 = 3.19985821950859553908e+03;
    pub const SB5: f64 = 2.55305040643316442583e+03;
    pub const SB6: f64 = 4.74528541206955367215e+02;
    pub const SB7: f64 = -2.24409524465858183362e+01;
}

/// r = √(−2 ln λ) of a level (∞ at 0, 0 at 1 and above).
#[inline]
pub(crate) fn r_of(level: f64) -> f64 {
    if level <= 0.0 {
        f64::INFINITY
    } else if level >= 1.0 {
        0.0
    } else {
        (-2.0 * level.ln()).sqrt()
    }
}

/// A breakpoint inside a band: its r, its table entry, and what happens there.
#[derive(Clone, Copy)]
struct Event {
    r: f64,
    at: u16,
    /// `LO_EDGE`, `HI_EDGE`, or the lower rank of the gap (between the active sets of
    /// ranks `kind` and `upper`) that closes.
    kind: u16,
    upper: u16,
}
const LO_EDGE: u16 = u16::MAX;

/// Insert an event into `ev[..ne]`, kept sorted by r (a handful of events).
#[inline]
fn insert(ev: &mut [Event], ne: &mut usize, r: f64, at: u16, kind: u16, upper: u16) {
    let mut j = *ne;
    while j > 0 && ev[j - 1].r > r {
        ev[j] = ev[j - 1];
        j -= 1;
    }
    ev[j] = Event { r, at, kind, upper };
    *ne += 1;
}
const HI_EDGE: u16 = u16::MAX - 1;

impl LayerCake {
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
        let n = centres.len();
        let mut by_centre: Vec<usize> = (0..n).collect();
        by_centre.sort_by(|&a, &b| centres[a].total_cmp(&centres[b]).then(a.cmp(&b)));
        let sorted: Vec<f64> = by_centre.iter().map(|&t| centres[t]).collect();
        let mut rank = vec![0u8; n];
        for (i, &t) in by_centre.iter().enumerate() {
            rank[t] = i as u8;
        }
        // The breakpoints, computed exactly as `moments` meets them.
        let edge_lo = |a: f64| (a - lo) / sigma;
        let edge_hi = |a: f64| (hi - a) / sigma;
        let gap = |a: f64, b: f64| (b - a) / (2.0 * sigma);
        let mut rs = Vec::new();
        for (i, &a) in sorted.iter().enumerate() {
            rs.push(edge_lo(a));
            rs.push(edge_hi(a));
            for &b in &sorted[i + 1..] {
                rs.push(gap(a, b));
            }
        }
        rs.sort_by(|a, b| a.total_cmp(b));
        rs.dedup();
        let at = |r: f64| rs.binary_search_by(|e| e.total_cmp(&r)).unwrap_or(0) as u16;
        let lo_at = sorted.iter().map(|&a| at(edge_lo(a))).collect();
        let hi_at = sorted.iter().map(|&a| at(edge_hi(a))).collect();
        let mut gap_at = vec![0u16; n * n];
        for a in 0..n {
            for b in a + 1..n {
                gap_at[a * n + b] = at(gap(sorted[a], sorted[b]));
            }
        }
        let table = rs
            .iter()
            .map(|&r| {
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
            rank,
            sorted,
            lo_at,
            hi_at,
            gap_at,
        })
    }

    /// (∫ f, ∫ y f) over [lo, hi] for the sets clipped at `levels` (entries ≤ 0 are
    /// inactive).
    pub fn moments(&self, levels: &[f64]) -> (f64, f64) {
        let n = self.centres.len().min(levels.len());
        let mut r = [0.0f64; MAX_SETS];
        for (r, &l) in r.iter_mut().zip(&levels[..n]) {
            *r = r_of(l);
        }
        let r = &r[..n];
        self.moments_at(&levels[..n], r, |t| tail(levels[t].min(1.0), r[t]))
    }

    /// [`LayerCake::moments`] with each set's level λ and its r = √(−2 ln λ) given (the
    /// specialised kernel knows r without a logarithm), and `tail_at(t)` =
    /// [`tail`]`(λ[t], r[t])` (so that a caller can share it between outputs).
    #[inline]
    pub(crate) fn moments_at(
        &self,
        levels: &[f64],
        r: &[f64],
        tail_at: impl FnMut(usize) -> f64,
    ) -> (f64, f64) {
        // Stack buffers sized to the sets (their zeroing is part of every call).
        if self.centres.len() <= SMALL {
            self.sweep::<SMALL, { SMALL + 2 }>(levels, r, tail_at)
        } else {
            self.sweep::<MAX_SETS, { MAX_SETS + 2 }>(levels, r, tail_at)
        }
    }

    /// The level sweep with buffers for up to `N` sets (`E` = N + 2 events).
    fn sweep<const N: usize, const E: usize>(
        &self,
        levels: &[f64],
        r: &[f64],
        mut tail_at: impl FnMut(usize) -> f64,
    ) -> (f64, f64) {
        let n = self.centres.len().min(levels.len()).min(r.len()).min(N);
        let (order, qs, k_total) = by_level::<N>(&levels[..n]);
        if k_total == 0 {
            return (0.0, 0.0);
        }
        let width = self.hi - self.lo;
        // (λ, ∫₀^λ r dλ, ∫₀^λ r² dλ) at a set's level: λ is known, no exp.
        let mut at_level = |t: usize, q: f64| -> (f64, f64, f64) {
            let rt = r[t];
            (q, q * rt + tail_at(t), q * (2.0 + rt * rt))
        };
        let mut m = (0.0, 0.0);
        // The ranks of the sets joined so far, as bits (N ≤ 64): ascending bits are
        // ascending centres, and joining is one `or`, no insertion.
        let mut active = 0u64;
        let mut idx = 0;
        let mut ev = [Event {
            r: 0.0,
            at: 0,
            kind: 0,
            upper: 0,
        }; E];
        let mut top = at_level(order[0] as usize, qs[0]);
        while idx < k_total {
            // Join every set at this level (equal levels join together).
            let q = qs[idx];
            let r_top = r[order[idx] as usize];
            while idx < k_total && qs[idx] == q {
                active |= 1u64 << self.rank[order[idx] as usize];
                idx += 1;
            }
            // Below the next level everything left adds at most q_next·w to ∫f and moves
            // the centroid by at most q_next·w²/∫f: once that is under 1e-13·w (w = the
            // universe's width), integrate the rest in one band down to λ = 0 — the sets
            // still to join change the result by less than 1e-13 of the range.
            let last = idx >= k_total || (m.0 > 0.0 && qs[idx] * width <= 1e-13 * m.0);
            // The band λ ∈ (q_next, q]  ↔  r ∈ [r_top, r_bot).
            let r_bot = if last {
                f64::INFINITY
            } else {
                r[order[idx] as usize]
            };
            let mut band = self.band_at(active, r_top, r_bot, &mut ev);
            let bottom = if last {
                (0.0, 0.0, 0.0)
            } else {
                at_level(order[idx] as usize, qs[idx])
            };
            self.integrate(&mut band, &ev, top, bottom, &mut m);
            top = bottom;
            if last {
                break;
            }
        }
        m
    }

    /// The band r ∈ [`r_top`, `r_bot`) of the sets `active` (rank bits): its breakpoints
    /// in r (gaps closing and ends reaching the universe's edges) sorted into `ev`, and
    /// the state just above r_top, which one O(1) update per breakpoint carries down.
    #[inline(always)]
    fn band_at(&self, active: u64, r_top: f64, r_bot: f64, ev: &mut [Event]) -> Band {
        let nc = self.sorted.len();
        let (a1, ak) = (
            active.trailing_zeros() as usize,
            63 - active.leading_zeros() as usize,
        );
        let mut ne = 0;
        let (lo_at, hi_at) = (self.lo_at[a1], self.hi_at[ak]);
        let (r_lo, r_hi) = (self.table[lo_at as usize][0], self.table[hi_at as usize][0]);
        let (lo_clipped, hi_clipped) = (r_lo <= r_top, r_hi <= r_top);
        if !lo_clipped && r_lo < r_bot {
            insert(ev, &mut ne, r_lo, lo_at, LO_EDGE, 0);
        }
        if !hi_clipped && r_hi < r_bot {
            insert(ev, &mut ne, r_hi, hi_at, HI_EDGE, 0);
        }
        let mut gaps = Gaps::default();
        // Neighbouring active ranks (ra, rb), ascending.
        let mut prev = a1;
        let mut rest = active & (active - 1);
        while rest != 0 {
            let (ra, rb) = (prev, rest.trailing_zeros() as usize);
            rest &= rest - 1;
            prev = rb;
            let at = self.gap_at[ra * nc + rb];
            let c = self.table[at as usize][0];
            if c > r_top {
                gaps.open(self.sorted[ra], self.sorted[rb]);
                if c < r_bot {
                    insert(ev, &mut ne, c, at, ra as u16, rb as u16);
                }
            }
        }
        Band {
            x1: self.sorted[a1],
            xk: self.sorted[ak],
            lo_clipped,
            hi_clipped,
            gaps,
            ne,
        }
    }

    /// Add the band's (∫ f, ∫ y f) to `m`, from (λ, ∫r dλ, ∫r² dλ) at its `top` to its
    /// `bottom`, piece by piece between its breakpoints `ev`.
    #[inline(always)]
    fn integrate(
        &self,
        band: &mut Band,
        ev: &[Event],
        top: (f64, f64, f64),
        bottom: (f64, f64, f64),
        m: &mut (f64, f64),
    ) {
        let s = self.sigma;
        let (mut lam_a, mut fa, mut ga) = top;
        let mut e = 0;
        loop {
            let (lam_b, fb, gb) = if e < band.ne {
                let t = &self.table[ev[e].at as usize];
                (t[1], t[2], t[3])
            } else {
                bottom
            };
            // m = a0 + a1 r ; M = b0 + b1 r + b2 r², from the ends and the open gaps.
            let (rl0, rl1) = if band.lo_clipped {
                (self.lo, 0.0)
            } else {
                (band.x1, -s)
            };
            let (rr0, rr1) = if band.hi_clipped {
                (self.hi, 0.0)
            } else {
                (band.xk, s)
            };
            let g = &band.gaps;
            let a0 = rr0 - rl0 - g.sg;
            let a1 = rr1 - rl1 + 2.0 * s * g.n_open;
            let b0 = 0.5 * (rr0 * rr0 - rl0 * rl0) - g.sgm;
            let b1 = rr0 * rr1 - rl0 * rl1 + 2.0 * s * g.sm;
            let b2 = 0.5 * (rr1 * rr1 - rl1 * rl1);
            // λ decreases as r grows: ∫_{λb}^{λa}.
            m.0 += a0 * (lam_a - lam_b) + a1 * (fa - fb);
            m.1 += b0 * (lam_a - lam_b) + b1 * (fa - fb) + b2 * (ga - gb);
            (lam_a, fa, ga) = (lam_b, fb, gb);
            if e >= band.ne {
                break;
            }
            match ev[e].kind {
                LO_EDGE => band.lo_clipped = true,
                HI_EDGE => band.hi_clipped = true,
                lower => band.gaps.close(
                    self.sorted[lower as usize],
                    self.sorted[ev[e].upper as usize],
                ),
            }
            e += 1;
        }
    }
}

/// The sets of positive level among `levels`, by descending level (insertion sort: a
/// handful of sets): their indices, their levels (capped at 1), and how many.
#[inline(always)]
fn by_level<const N: usize>(levels: &[f64]) -> ([u8; N], [f64; N], usize) {
    let mut order = [0u8; N];
    let mut qs = [0.0f64; N];
    let mut k = 0;
    for (t, &l) in levels.iter().enumerate() {
        let q = l.min(1.0);
        if q > 0.0 {
            let mut i = k;
            while i > 0 && qs[i - 1] < q {
                order[i] = order[i - 1];
                qs[i] = qs[i - 1];
                i -= 1;
            }
            order[i] = t as u8;
            qs[i] = q;
            k += 1;
        }
    }
    (order, qs, k)
}

/// The gaps open between neighbouring active sets of centres a < b: Σ (b − a),
/// Σ (b − a)·(a + b)/2, Σ (a + b)/2 and their count.
#[derive(Clone, Copy, Default)]
struct Gaps {
    sg: f64,
    sgm: f64,
    sm: f64,
    n_open: f64,
}

impl Gaps {
    #[inline(always)]
    fn open(&mut self, a: f64, b: f64) {
        let (g, mid) = (b - a, 0.5 * (a + b));
        self.sg += g;
        self.sgm += g * mid;
        self.sm += mid;
        self.n_open += 1.0;
    }

    #[inline(always)]
    fn close(&mut self, a: f64, b: f64) {
        let (g, mid) = (b - a, 0.5 * (a + b));
        self.sg -= g;
        self.sgm -= g * mid;
        self.sm -= mid;
        self.n_open -= 1.0;
    }
}

/// One band of the sweep: the outermost active centres, whether each end is clipped at
/// the universe's edge, the open gaps, and the number of its breakpoints.
struct Band {
    x1: f64,
    xk: f64,
    lo_clipped: bool,
    hi_clipped: bool,
    gaps: Gaps,
    ne: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tail_is_fdlibm_erfc() {
        // Against libm's erfc, relative to the value. The level q = exp(−r²/2) carries the
        // rounding of its exponent r²/2 (relative error ≈ r²·2⁻⁵³, which fdlibm avoids by
        // splitting x²), so the allowance grows with r²; the level itself is no more exact.
        for i in 0..=40_000 {
            let r = i as f64 * 1e-3;
            let q = (-0.5 * r * r).exp();
            let want = SQRT_PI_2 * libm::erfc(r * std::f64::consts::FRAC_1_SQRT_2);
            let got = tail(q, r);
            assert!(
                (got - want).abs() <= (1e-15 + 1e-15 * r * r) * want.abs() + 1e-300,
                "r = {r}: {got:e} vs {want:e}"
            );
        }
        assert_eq!(tail(0.0, f64::INFINITY), 0.0);
        assert_eq!(tail(1.0, 0.0), SQRT_PI_2);
    }
}
