//! Lane arrays for the batch (`batch`): one value per Monte Carlo sample, aligned so that
//! a 256-bit vector never straddles a cache line, and the products with the state that
//! the step needs, written once for plain code and once with AVX2 intrinsics.
//!
//! Why aligned: as plain `[f64; L]` the arrays lived on the stack at 8-byte alignment, so
//! whether a 4-lane load split across two cache lines depended on where the process's
//! stack began. Under address-space randomisation the same binary then ran 0.91–1.08×
//! as fast as another build from one process to the next (the same pair with
//! randomisation off: 1.06–1.08, every run).
//!
//! Why intrinsics: left to the compiler, the fully unrolled products were vectorised
//! across the wrong dimension (two products of one lane packed into a 128-bit register,
//! callgrind), not across lanes.

#![allow(clippy::needless_range_loop)]

use std::ops::{Index, IndexMut};

use crate::fuzzy::Surface;

/// One `f64` per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct Lanes<const L: usize>(pub [f64; L]);

impl<const L: usize> Lanes<L> {
    /// Every lane `v`.
    #[inline(always)]
    pub(crate) const fn splat(v: f64) -> Self {
        Lanes([v; L])
    }

    /// `f(0) … f(L − 1)`. Not `std::array::from_fn`: its closure, reached through a chain
    /// of generic calls, is not always inlined, and then runs compiled for the baseline
    /// CPU (outside the AVX2 build's features) behind a call each step.
    #[inline(always)]
    pub(crate) fn of(mut f: impl FnMut(usize) -> f64) -> Self {
        let mut out = [0.0; L];
        for l in 0..L {
            out[l] = f(l);
        }
        Lanes(out)
    }
}

impl<const L: usize> Index<usize> for Lanes<L> {
    type Output = f64;
    #[inline(always)]
    fn index(&self, l: usize) -> &f64 {
        &self.0[l]
    }
}

impl<const L: usize> IndexMut<usize> for Lanes<L> {
    #[inline(always)]
    fn index_mut(&mut self, l: usize) -> &mut f64 {
        &mut self.0[l]
    }
}

/// The products a step takes with the state X: for each row a of `rows`, Σᵢ a[i]·X[i]
/// lane by lane, in the scalar step's order (`trapezoid::dot`: even and odd terms summed
/// apart, each in index order, then added), so every lane gets a single run's bits.
pub(crate) trait LaneMath {
    fn dots<const M: usize, const L: usize, const K: usize>(
        rows: &[[Lanes<L>; M]; K],
        x: &[Lanes<L>; M],
    ) -> [Lanes<L>; K];

    /// Outputs 0 and 1 of `surface` at (x, y) lane by lane ([`Surface::pairs_lanes`]).
    fn pairs<const L: usize>(surface: &Surface, x: &Lanes<L>, y: &Lanes<L>) -> [Lanes<L>; 2];
}

/// Plain loops (the baseline CPU).
pub(crate) struct Plain;

impl LaneMath for Plain {
    #[inline(always)]
    fn dots<const M: usize, const L: usize, const K: usize>(
        rows: &[[Lanes<L>; M]; K],
        x: &[Lanes<L>; M],
    ) -> [Lanes<L>; K] {
        let mut out = [Lanes::splat(0.0); K];
        for k in 0..K {
            let (mut even, mut odd) = ([0.0; L], [0.0; L]);
            for i in 0..M {
                // Two loops rather than a reference to the accumulator: the compiler then
                // keeps both in vector registers.
                if i % 2 == 0 {
                    for l in 0..L {
                        even[l] += rows[k][i][l] * x[i][l];
                    }
                } else {
                    for l in 0..L {
                        odd[l] += rows[k][i][l] * x[i][l];
                    }
                }
            }
            out[k] = Lanes::of(|l| even[l] + odd[l]);
        }
        out
    }

    #[inline(always)]
    fn pairs<const L: usize>(surface: &Surface, x: &Lanes<L>, y: &Lanes<L>) -> [Lanes<L>; 2] {
        surface.pairs_lanes(&x.0, &y.0).map(Lanes)
    }
}

/// AVX2 intrinsics, four lanes a vector; only for code compiled with AVX2 (the batch's
/// `lanes_avx2`).
#[cfg(target_arch = "x86_64")]
pub(crate) struct Avx2;

#[cfg(target_arch = "x86_64")]
impl LaneMath for Avx2 {
    #[inline(always)]
    fn dots<const M: usize, const L: usize, const K: usize>(
        rows: &[[Lanes<L>; M]; K],
        x: &[Lanes<L>; M],
    ) -> [Lanes<L>; K] {
        if L % 4 != 0 {
            return Plain::dots(rows, x);
        }
        // SAFETY: `Avx2` is used only inside functions compiled with AVX2, run after
        // `Isa::detect` saw it.
        unsafe { dots_avx2(rows, x) }
    }

    #[inline(always)]
    fn pairs<const L: usize>(surface: &Surface, x: &Lanes<L>, y: &Lanes<L>) -> [Lanes<L>; 2] {
        // SAFETY: as in `dots`.
        unsafe { surface.pairs_lanes_avx2(&x.0, &y.0) }.map(Lanes)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn dots_avx2<const M: usize, const L: usize, const K: usize>(
    rows: &[[Lanes<L>; M]; K],
    x: &[Lanes<L>; M],
) -> [Lanes<L>; K] {
    use std::arch::x86_64::*;
    let mut out = [Lanes::splat(0.0); K];
    for c in 0..L / 4 {
        // SAFETY (every load and store): lane 4c + 3 < L, and a `Lanes` is 32-byte
        // aligned, so each 4-lane slice at 4c is too.
        let mut xv = [_mm256_setzero_pd(); M];
        for i in 0..M {
            xv[i] = _mm256_load_pd(x[i].0.as_ptr().add(4 * c));
        }
        // Two rows a turn of a loop the compiler cannot unroll (its count is opaque to
        // it): fully unrolled, every product was computed up front and spilled to the
        // stack, to be added later (≈ 260 extra loads and stores a step, callgrind); one
        // row a turn, the loop's own counting was a third of the work.
        let row = |k: usize, out: &mut [Lanes<L>; K]| {
            let (mut even, mut odd) = (_mm256_setzero_pd(), _mm256_setzero_pd());
            for i in 0..M {
                let p = _mm256_mul_pd(_mm256_load_pd(rows[k][i].0.as_ptr().add(4 * c)), xv[i]);
                if i % 2 == 0 {
                    even = _mm256_add_pd(even, p);
                } else {
                    odd = _mm256_add_pd(odd, p);
                }
            }
            _mm256_store_pd(out[k].0.as_mut_ptr().add(4 * c), _mm256_add_pd(even, odd));
        };
        for kk in 0..std::hint::black_box(K / 2) {
            row(2 * kk, &mut out);
            row(2 * kk + 1, &mut out);
        }
        if K % 2 == 1 {
            row(K - 1, &mut out);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::servo::noise::Xoshiro256pp;

    /// Values of every sign and scale (zeros included), as a run's states reach.
    fn values<const L: usize, const M: usize>(rng: &mut Xoshiro256pp) -> [Lanes<L>; M] {
        std::array::from_fn(|_| {
            Lanes::of(|_| {
                let u = rng.uniform();
                if u < 0.05 {
                    0.0
                } else {
                    (rng.normal() * 10f64.powi((30.0 * rng.uniform()) as i32 - 15))
                        .copysign(u - 0.5)
                }
            })
        })
    }

    #[test]
    fn each_lane_of_the_products_is_the_scalar_steps_dot_bit_for_bit() {
        let mut rng = Xoshiro256pp::new(7);
        for _ in 0..200 {
            let (a, b, x) = (
                values::<8, 6>(&mut rng),
                values::<8, 6>(&mut rng),
                values::<8, 6>(&mut rng),
            );
            let [pa, pb] = Plain::dots(&[a, b], &x);
            for l in 0..8 {
                let lane = |v: &[Lanes<8>; 6]| std::array::from_fn::<f64, 6, _>(|i| v[i][l]);
                let xl = lane(&x);
                assert_eq!(
                    pa[l].to_bits(),
                    crate::servo::trapezoid::dot(&lane(&a), &xl).to_bits()
                );
                assert_eq!(
                    pb[l].to_bits(),
                    crate::servo::trapezoid::dot(&lane(&b), &xl).to_bits()
                );
            }
            #[cfg(target_arch = "x86_64")]
            if crate::isa::Isa::detect() != crate::isa::Isa::Baseline {
                let [va, vb] = Avx2::dots(&[a, b], &x);
                for l in 0..8 {
                    assert_eq!(va[l].to_bits(), pa[l].to_bits());
                    assert_eq!(vb[l].to_bits(), pb[l].to_bits());
                }
                // Four lanes (one vector) and a width that is not a multiple of four.
                let (a4, x4) = (values::<4, 6>(&mut rng), values::<4, 6>(&mut rng));
                assert_eq!(Avx2::dots(&[a4], &x4), Plain::dots(&[a4], &x4));
                let (a3, x3) = (values::<3, 5>(&mut rng), values::<3, 5>(&mut rng));
                assert_eq!(Avx2::dots(&[a3], &x3), Plain::dots(&[a3], &x3));
            }
        }
    }

    #[test]
    fn the_vector_lookup_is_the_surfaces_own_bit_for_bit() {
        let spec = crate::paper::servo::paper_surface(false, false).expect("paper surface");
        let crate::servo::SurfaceSpec::Surface(s) = spec else {
            panic!("the paper's surface is a table");
        };
        let mut rng = Xoshiro256pp::new(11);
        // Inside, on and beyond the edges, and NaN (read as the lower edge).
        let point = |rng: &mut Xoshiro256pp| match (rng.uniform() * 20.0) as u32 {
            0 => f64::NAN,
            1 => 1.0,
            2 => -1.0,
            3 => 1e9,
            _ => 2.4 * rng.uniform() - 1.2,
        };
        for _ in 0..500 {
            let x = Lanes::<8>::of(|_| point(&mut rng));
            let y = Lanes::<8>::of(|_| point(&mut rng));
            let plain = Plain::pairs(&s, &x, &y);
            for l in 0..8 {
                let [a, b] = s.eval(x[l], y[l]);
                assert_eq!(
                    (plain[0][l].to_bits(), plain[1][l].to_bits()),
                    (a.to_bits(), b.to_bits())
                );
            }
            #[cfg(target_arch = "x86_64")]
            if crate::isa::Isa::detect() != crate::isa::Isa::Baseline {
                let v = Avx2::pairs(&s, &x, &y);
                for k in 0..2 {
                    for l in 0..8 {
                        assert_eq!(
                            v[k][l].to_bits(),
                            plain[k][l].to_bits(),
                            "output {k}, lane {l}"
                        );
                    }
                }
            }
        }
    }
}
