//! The numbers a servo step computes with: `f64` for a single run, [`Lanes`] for a batch
//! of runs advanced together. Each method's step is written once over [`Value`]; the
//! batch is the same step over lane arrays, whose every operation is a plain loop over
//! the lanes that the compiler turns into vector instructions. Each lane sees the same
//! operations in the same order as a single run, so it gets the single run's bits.

// Index loops over lanes read as the element-wise operations they are.
#![allow(clippy::needless_range_loop)]

use std::ops::{Add, Div, Index, IndexMut, Mul, Neg, Sub};

use super::schedule::GainSchedule;
use crate::fuzzy::Bilinear;

/// A scalar or a lane array of `f64`, with the operations a servo step needs. Masks are
/// values too: 1.0 where a condition holds, 0.0 where it does not.
pub trait Value:
    Copy
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + 'static
{
    /// Runs carried (1 for `f64`).
    const LANES: usize;
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
    /// Lane `l` is `f(l)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Lane `l`.
    fn lane(&self, l: usize) -> f64;
    /// |x| lane by lane.
    fn abs(self) -> Self;
    /// x rounded half away from zero, lane by lane.
    fn round(self) -> Self;
    /// |x| with the sign of `sign`, lane by lane.
    fn copysign(self, sign: Self) -> Self;
    /// The mask `self > other`.
    fn gt(self, other: Self) -> Self;
    /// The mask `self < other`.
    fn lt(self, other: Self) -> Self;
    /// The mask `self == other`.
    fn eq(self, other: Self) -> Self;
    /// `a` where `mask` is set, `b` elsewhere.
    fn select(mask: Self, a: Self, b: Self) -> Self;
    /// Whether any lane of `mask` is set.
    fn any(mask: Self) -> bool;
    /// Whether any lane is NaN or beyond ±`bound` (the divergence check).
    fn beyond(self, bound: f64) -> bool;
    /// Whether every lane is finite.
    fn finite(self) -> bool;
    /// `self` clamped to [−range, range], NaN kept (as `f64::clamp`).
    fn clamp_sym(self, range: f64) -> Self;
    /// Outputs 0 and 1 of a bilinear `surface` at (x, y).
    fn pairs(surface: &Bilinear<'_>, x: Self, y: Self) -> (Self, Self);
    /// `schedule`'s outputs at (x, y).
    fn outputs(schedule: &dyn GainSchedule, x: Self, y: Self) -> (Self, Self);
}

impl Value for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn lane(&self, _: usize) -> f64 {
        *self
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn round(self) -> Self {
        f64::round(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> Self {
        f64::from(self > other)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> Self {
        f64::from(self < other)
    }
    #[inline(always)]
    fn eq(self, other: Self) -> Self {
        f64::from(self == other)
    }
    #[inline(always)]
    fn select(mask: Self, a: Self, b: Self) -> Self {
        if mask != 0.0 {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn any(mask: Self) -> bool {
        mask != 0.0
    }
    #[inline(always)]
    fn beyond(self, bound: f64) -> bool {
        self.is_nan() || self.abs() > bound
    }
    #[inline(always)]
    fn finite(self) -> bool {
        self.is_finite()
    }
    /// A reading inside the range takes a branch the processor predicts, instead of two
    /// comparisons on the chain from the speed error to the gains; the rest (NaN too)
    /// takes `clamp` itself, out of line. The same value either way.
    #[inline(always)]
    fn clamp_sym(self, range: f64) -> Self {
        #[cold]
        #[inline(never)]
        fn clipped(q: f64, range: f64) -> f64 {
            q.clamp(-range, range)
        }
        if self.abs() <= range {
            self
        } else {
            clipped(self, range)
        }
    }
    #[inline(always)]
    fn pairs(surface: &Bilinear<'_>, x: Self, y: Self) -> (Self, Self) {
        let [a, b] = surface.at(0, 1, x, y);
        (a, b)
    }
    #[inline(always)]
    fn outputs(schedule: &dyn GainSchedule, x: Self, y: Self) -> (Self, Self) {
        schedule.outputs(x, y)
    }
}

/// One `f64` per run of a batch, aligned so that a 256-bit vector never straddles a cache
/// line (unaligned, the same binary's speed depended on where the process's stack began).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Lanes<const L: usize>(pub [f64; L]);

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

/// `Lanes op Lanes` and `Lanes op f64`, each one loop over the lanes.
macro_rules! lane_ops {
    ($($trait:ident $method:ident $op:tt),*) => {$(
        impl<const L: usize> $trait for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                let mut out = [0.0; L];
                for l in 0..L {
                    out[l] = self.0[l] $op o.0[l];
                }
                Lanes(out)
            }
        }
        impl<const L: usize> $trait<f64> for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: f64) -> Self {
                let mut out = [0.0; L];
                for l in 0..L {
                    out[l] = self.0[l] $op o;
                }
                Lanes(out)
            }
        }
    )*};
}
lane_ops!(Add add +, Sub sub -, Mul mul *, Div div /);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Lanes::from_fn(|l| -self.0[l])
    }
}

impl<const L: usize> Value for Lanes<L> {
    const LANES: usize = L;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes([v; L])
    }
    /// A plain loop, not `std::array::from_fn`: its closure, behind a chain of generic
    /// calls, was not always inlined into a loop compiled for wider vectors.
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let mut out = [0.0; L];
        for l in 0..L {
            out[l] = f(l);
        }
        Lanes(out)
    }
    #[inline(always)]
    fn lane(&self, l: usize) -> f64 {
        self.0[l]
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Self::from_fn(|l| self.0[l].abs())
    }
    #[inline(always)]
    fn round(self) -> Self {
        Self::from_fn(|l| self.0[l].round())
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        Self::from_fn(|l| self.0[l].copysign(sign.0[l]))
    }
    #[inline(always)]
    fn gt(self, other: Self) -> Self {
        Self::from_fn(|l| f64::from(self.0[l] > other.0[l]))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> Self {
        Self::from_fn(|l| f64::from(self.0[l] < other.0[l]))
    }
    #[inline(always)]
    fn eq(self, other: Self) -> Self {
        Self::from_fn(|l| f64::from(self.0[l] == other.0[l]))
    }
    #[inline(always)]
    fn select(mask: Self, a: Self, b: Self) -> Self {
        Self::from_fn(|l| if mask.0[l] != 0.0 { a.0[l] } else { b.0[l] })
    }
    #[inline(always)]
    fn any(mask: Self) -> bool {
        mask.0.iter().any(|&m| m != 0.0)
    }
    #[inline(always)]
    fn beyond(self, bound: f64) -> bool {
        self.0.iter().any(|v| v.is_nan() || v.abs() > bound)
    }
    #[inline(always)]
    fn finite(self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
    #[inline(always)]
    fn clamp_sym(self, range: f64) -> Self {
        Self::from_fn(|l| self.0[l].clamp(-range, range))
    }
    #[inline(always)]
    fn pairs(surface: &Bilinear<'_>, x: Self, y: Self) -> (Self, Self) {
        let [a, b] = surface.pairs(&x.0, &y.0);
        (Lanes(a), Lanes(b))
    }
    #[inline(always)]
    fn outputs(schedule: &dyn GainSchedule, x: Self, y: Self) -> (Self, Self) {
        let (mut a, mut b) = ([0.0; L], [0.0; L]);
        for l in 0..L {
            (a[l], b[l]) = schedule.outputs(x.0[l], y.0[l]);
        }
        (Lanes(a), Lanes(b))
    }
}

/// Σᵢ a[i]·x[i], the even and odd terms summed apart (each in index order, from 0.0)
/// and then added: half the dependency chain of one running sum. It starts at 0.0, not
/// at its first terms as [`matvec`] does: that measured slower (`docs/perf-history.md`).
#[inline(always)]
pub fn dot<T: Value, const M: usize>(a: &[T; M], x: &[T; M]) -> T {
    let (mut even, mut odd) = (T::splat(0.0), T::splat(0.0));
    for i in 0..M {
        if i % 2 == 0 {
            even = even + a[i] * x[i];
        } else {
            odd = odd + a[i] * x[i];
        }
    }
    even + odd
}

/// A x for A stored by columns, the even and odd columns summed apart (each in column
/// order) and then added, as [`dot`] sums, but each sum starting at its first column: an
/// add of 0.0 is not free (it turns −0 into +0, so the compiler keeps it), and these are
/// on the trapezoidal step's chain.
#[inline(always)]
pub fn matvec<T: Value, const M: usize>(cols: &[[T; M]; M], x: &[T; M]) -> [T; M] {
    let column = |j: usize| -> [T; M] {
        if j < M {
            std::array::from_fn(|i| cols[j][i] * x[j])
        } else {
            [T::splat(0.0); M]
        }
    };
    let (mut even, mut odd) = (column(0), column(1));
    for j in 2..M {
        let (a, xj) = (&cols[j], x[j]);
        let sum = if j % 2 == 0 { &mut even } else { &mut odd };
        for i in 0..M {
            sum[i] = sum[i] + a[i] * xj;
        }
    }
    let mut out = [T::splat(0.0); M];
    for i in 0..M {
        out[i] = even[i] + odd[i];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The even terms summed in order, the odd ones likewise, then added: the orders
    /// `dot` (from 0.0) and `matvec` (from the first terms) document, written out plainly.
    fn by_parity(terms: &[f64], from_zero: bool) -> f64 {
        let sum = |p: usize| {
            let mut it = terms.iter().skip(p).step_by(2);
            let first = if from_zero {
                0.0
            } else {
                it.next().copied().unwrap_or(0.0)
            };
            it.fold(first, |s, t| s + t)
        };
        sum(0) + sum(1)
    }

    fn check_order<const M: usize>() {
        let a: [f64; M] =
            std::array::from_fn(|i| (i as f64 + 0.37).sin() * 10f64.powi(i as i32 % 5));
        let x: [f64; M] = std::array::from_fn(|i| (1.3 * i as f64 - 2.1).cos() / (i + 1) as f64);
        let terms: Vec<f64> = (0..M).map(|i| a[i] * x[i]).collect();
        assert_eq!(
            dot(&a, &x).to_bits(),
            by_parity(&terms, true).to_bits(),
            "dot, M = {M}"
        );
        // Columns j of A hold a scaled copy of a, so row i of A x is Σⱼ A[i][j] x[j].
        let cols: [[f64; M]; M] =
            std::array::from_fn(|j| std::array::from_fn(|i| a[j] * (i as f64 - 1.5)));
        let y = matvec(&cols, &x);
        for i in 0..M {
            let row: Vec<f64> = (0..M).map(|j| cols[j][i] * x[j]).collect();
            assert_eq!(
                y[i].to_bits(),
                by_parity(&row, false).to_bits(),
                "matvec row {i}, M = {M}"
            );
        }
        // Four lanes, each its own scaled problem: every lane is the scalar form's bits.
        let al: [Lanes<4>; M] =
            std::array::from_fn(|i| Lanes::from_fn(|l| a[i] * (l as f64 + 1.0)));
        let xl: [Lanes<4>; M] = std::array::from_fn(|i| Lanes::from_fn(|l| x[i] - l as f64));
        for l in 0..4 {
            let (a1, x1) = (al.map(|v| v.lane(l)), xl.map(|v| v.lane(l)));
            assert_eq!(dot(&al, &xl).lane(l).to_bits(), dot(&a1, &x1).to_bits());
        }
    }

    #[test]
    fn dot_and_matvec_sum_even_and_odd_terms_apart() {
        check_order::<1>();
        check_order::<2>();
        check_order::<5>();
        check_order::<6>();
        // A product of zeros keeps the sign its terms give it (no hidden 0.0 + …).
        let y = matvec(&[[-1.0, -1.0], [1.0, 1.0]], &[0.0, -0.0]);
        assert!(y[0].is_sign_negative() && y[1].is_sign_negative(), "{y:?}");
    }

    #[test]
    fn the_scalar_clamp_is_f64_clamp_bit_for_bit() {
        // The branching clamp keeps a reading inside the range and clamps the rest; it
        // must be `clamp` (what a lane computes) for readings inside, on and beyond the
        // range, zeros of either sign, NaN and infinities.
        let r = 6.0;
        let xs = [
            0.0,
            -0.0,
            1e-300,
            3.0,
            -5.99,
            r,
            -r,
            r * (1.0 + f64::EPSILON),
            -12.0,
            1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for x in xs {
            let (a, b) = (x.clamp_sym(r), Lanes::<4>::splat(x).clamp_sym(r).0[3]);
            assert_eq!(a.to_bits(), b.to_bits(), "x = {x:e}");
        }
    }
}
