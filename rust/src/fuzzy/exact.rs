//! Exact defuzzification of an aggregated Mamdani output set, without sampling.
//!
//! The aggregate is cut at every breakpoint: the universe's ends, each active set's
//! kinks and peaks ([`Mf::kinks`]) and, under min implication, the points where it meets
//! its clip level ([`Mf::crossing`], closed forms for the MATLAB sets). Between two
//! breakpoints every implied set is smooth and monotone. Under max aggregation the
//! envelope is then split where the leading set changes (a bracketed root of the
//! difference of two sets, or a closed form where one of them is flat at its clip
//! level), so that each piece is one implied set, integrated in closed form (a constant
//! clip level, a gaussian by erf, a piecewise polynomial by a 3-point Gauss rule, a
//! sigmoid, a difference of two or a product of opposite gains by the dilogarithm) or by
//! an adaptive 15-point Gauss–Kronrod rule. Other aggregations are smooth between
//! breakpoints and go to the Gauss–Kronrod rule directly. Tolerance: each piece's
//! moments to [`REL_TOL`] of (width × height), far below 1e-9 of the range on the
//! centroid (`docs/fuzzy-files.md`). A set is evaluated only where it could lead: never
//! above its level, it is skipped where a higher one is already above that.

use super::methods::{SNorm, TNorm};
use super::mf::{root, Mf};
use super::system::Defuzz;

/// Relative tolerance of a piece's integrals (of its width × its largest value).
pub(crate) const REL_TOL: f64 = 1e-12;
/// The floor of a panel's tolerance scale, as a share of the aggregate's height.
const HEIGHT_SHARE: f64 = 1e-3;
/// Breakpoints closer than this share of the range are merged.
const MERGE: f64 = 1e-15;
/// The least g·(b − a) a sigmoid's closed-form moments are used for: their error grows
/// as the square of its inverse, to 3·10⁻¹³ of width × height at 0.1 (against mpmath,
/// `docs/fuzzy-files.md`).
const SIGMOID_SPAN: f64 = 0.1;
/// Bracket of a level crossing or of a switch of leaders, as a share of the range.
const SWITCH_TOL: f64 = 1e-10;
/// Deepest bisection of one piece (adaptive quadrature) or of one envelope interval.
const MAX_DEPTH: u32 = 30;
/// Most Gauss–Kronrod panels of one defuzzification, and most pieces of its envelope: a
/// near-jump (a sigmoid of enormous gain) could otherwise split without end. Past them
/// a piece keeps its current estimate.
const MAX_PANELS: u32 = 20_000;
const MAX_PIECES: usize = 20_000;
/// A set whose level is below this share of the largest level is left out first; the
/// result is recomputed with it when the bound on what it could add is not negligible.
const DROP: f64 = 1e-13;

/// A set's kinks strictly inside `range`, sorted, without repeats.
pub(crate) fn kinks_in(mf: &Mf, range: [f64; 2]) -> Vec<f64> {
    let mut v = Vec::new();
    mf.kinks(range[0], range[1], &mut v);
    v.retain(|x| x.is_finite() && *x > range[0] && *x < range[1]);
    v.sort_by(|a, b| a.total_cmp(b));
    v.dedup();
    v
}

/// One implied set: the output set (its index) and its level (the firing strength the
/// implication applies).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Implied {
    pub term: u32,
    pub level: f64,
}

/// Reusable buffers (inside the inference `Workspace`).
#[derive(Debug, Default, Clone)]
pub(crate) struct Scratch {
    bp: Vec<f64>,
    vals: Vec<f64>,
    /// (a, b, set) pieces; set `MIXED` means the whole aggregate.
    pieces: Vec<(f64, f64, u32)>,
    areas: Vec<f64>,
    keep: Vec<usize>,
    /// Kept sets (indices into `keep`) by level, highest first.
    order: Vec<usize>,
    /// Per kept set, its largest value on the current breakpoint interval (the larger
    /// end's: each set is monotone between breakpoints).
    bound: Vec<f64>,
    /// The adaptive quadrature's bounds for this defuzzification.
    budget: Budget,
}

const MIXED: u32 = u32::MAX;

/// What bounds the adaptive quadrature of one defuzzification.
#[derive(Debug, Default, Clone)]
pub(crate) struct Budget {
    /// Panels left.
    panels: std::cell::Cell<u32>,
    /// The aggregate's height (its largest level): a panel's tolerance is relative to
    /// its own largest value, but never below this share of the height, so a tail whose
    /// values are rounding noise (a difference of two sigmoids near 1) does not bisect.
    height: f64,
}

impl Budget {
    fn new(height: f64) -> Budget {
        Budget {
            panels: std::cell::Cell::new(MAX_PANELS),
            height,
        }
    }
}

/// The aggregated set over `[lo, hi]`.
pub(crate) struct Aggregate<'a> {
    pub sets: &'a [Implied],
    pub terms: &'a [super::system::Term],
    /// Per set of the output, its kinks (see [`kinks_in`]).
    pub kinks: &'a [Vec<f64>],
    pub imp: TNorm,
    pub agg: SNorm,
    pub lo: f64,
    pub hi: f64,
}

impl Aggregate<'_> {
    #[inline]
    fn mf(&self, t: usize) -> &Mf {
        &self.terms[self.sets[t].term as usize].mf
    }

    #[inline]
    fn phi(&self, t: usize, y: f64) -> f64 {
        self.imp.apply(self.sets[t].level, self.mf(t).eval(y))
    }

    /// The aggregate at `y` over the sets in `keep`.
    fn value(&self, keep: &[usize], y: f64) -> f64 {
        let mut m = 0.0;
        for &t in keep {
            m = self.agg.apply(m, self.phi(t, y));
        }
        m
    }

    /// The aggregate at `y` over every set.
    #[inline]
    pub(crate) fn value_all(&self, y: f64) -> f64 {
        let mut m = 0.0;
        for t in 0..self.sets.len() {
            m = self.agg.apply(m, self.phi(t, y));
        }
        m
    }

    /// The defuzzified value (`None` when the aggregate is empty: no area, or no maximum).
    pub(crate) fn defuzzify(&self, defuzz: Defuzz, s: &mut Scratch) -> Option<f64> {
        let top = self.sets.iter().map(|i| i.level).fold(0.0, f64::max);
        if top.is_nan() || top <= 0.0 {
            return None;
        }
        for pass in 0..2 {
            let floor = if pass == 0 { DROP * top } else { 0.0 };
            s.keep.clear();
            s.keep
                .extend((0..self.sets.len()).filter(|&t| self.sets[t].level > floor));
            let dropped: f64 = (0..self.sets.len())
                .filter(|&t| self.sets[t].level <= floor)
                .map(|t| self.sets[t].level)
                .sum();
            s.budget = Budget::new(top);
            self.pieces(s);
            let (m0, m1) = self.moments(s);
            // What the sets left out could add to ∫f, against what is there.
            if pass == 0 && dropped * (self.hi - self.lo) > 1e-11 * m0 {
                continue;
            }
            if m0.is_nan() || m0 <= 0.0 {
                return None;
            }
            return match defuzz {
                Defuzz::Centroid => Some((m1 / m0).clamp(self.lo, self.hi)),
                Defuzz::Bisector => Some(self.bisector(s, m0)),
                _ => self.maxima(defuzz, s),
            };
        }
        None
    }

    /// Fill `s.bp` with the breakpoints, `s.vals` with every kept set's value at each,
    /// and `s.pieces` with the integration pieces.
    fn pieces(&self, s: &mut Scratch) {
        let (lo, hi) = (self.lo, self.hi);
        s.bp.clear();
        s.bp.extend([lo, hi]);
        for &t in &s.keep {
            let (mf, level) = (self.mf(t), self.sets[t].level);
            let kinks = &self.kinks[self.sets[t].term as usize];
            s.bp.extend_from_slice(kinks);
            if self.imp == TNorm::Min && level < 1.0 {
                let mut a = lo;
                let mut fa = mf.eval(a);
                for &b in kinks.iter().chain([hi].iter()) {
                    let fb = mf.eval(b);
                    if (fa - level) * (fb - level) < 0.0 {
                        s.bp.push(mf.crossing_within(a, b, fa, fb, level, self.switch_tol()));
                    }
                    (a, fa) = (b, fb);
                }
            }
        }
        s.bp.sort_by(|a, b| a.total_cmp(b));
        // Breakpoints a rounding apart (a kink and a crossing computed next to it) are
        // one: the sliver between them holds nothing a quadrature could see.
        let close = MERGE * (hi - lo);
        s.bp.dedup_by(|b, a| *b - *a <= close);
        if let Some(last) = s.bp.last_mut() {
            *last = hi;
        }
        s.pieces.clear();
        if self.agg != SNorm::Max {
            for w in s.bp.windows(2) {
                s.pieces.push((w[0], w[1], MIXED));
            }
            return;
        }
        let nb = s.bp.len();
        self.values_at_breakpoints(s);
        let mut pieces = std::mem::take(&mut s.pieces);
        let mut bound = std::mem::take(&mut s.bound);
        for i in 0..nb - 1 {
            bound.clear();
            bound.extend(
                (0..s.keep.len())
                    .map(|k| s.vals[k * nb + i].abs().max(s.vals[k * nb + i + 1].abs())),
            );
            let lead = |at: usize, other: usize| -> usize {
                let mut best = 0;
                for k in 1..s.keep.len() {
                    let (v, b) = (s.vals[k * nb + at], s.vals[best * nb + at]);
                    if v > b || (v == b && self.val(s, k, other) > self.val(s, best, other)) {
                        best = k;
                    }
                }
                best
            };
            let (ia, jb) = (lead(i, i + 1), lead(i + 1, i));
            let ends = (s.bp[i], s.bp[i + 1]);
            self.split(&s.keep, &bound, ends, (ia, jb), 0, &mut pieces);
        }
        s.pieces = pieces;
        s.bound = bound;
    }

    /// `s.vals`: kept set k's value at breakpoint i in `vals[k·nb + i]`, or −level where
    /// the set's level is below a value already found there (it cannot lead: an implied
    /// set never exceeds its level). The sets go by level, highest first.
    fn values_at_breakpoints(&self, s: &mut Scratch) {
        let nb = s.bp.len();
        s.order.clear();
        s.order.extend(0..s.keep.len());
        let level = |k: usize| self.sets[s.keep[k]].level;
        s.order.sort_by(|&x, &y| level(y).total_cmp(&level(x)));
        s.vals.clear();
        s.vals.resize(s.keep.len() * nb, 0.0);
        for i in 0..nb {
            let mut best = 0.0f64;
            for &k in &s.order {
                let l = level(k);
                s.vals[k * nb + i] = if l < best {
                    -l
                } else {
                    let v = self.phi(s.keep[k], s.bp[i]);
                    best = best.max(v);
                    v
                };
            }
        }
    }

    /// Whether set `t` is at its clip level (min implication) all along `[a, b]`, an
    /// interval inside one between breakpoints: it is clipped all along such an interval
    /// or nowhere on it (its clip points are breakpoints), so its middle tells.
    #[inline]
    fn clipped_on(&self, t: usize, a: f64, b: f64) -> bool {
        self.imp == TNorm::Min && self.mf(t).eval(mid(a, b)) >= self.sets[t].level
    }

    /// How wide a bracket may stay around a level crossing or a switch of leaders: there
    /// the integrand is continuous, so a cut moved by δ moves the moments by about
    /// slope × δ², far below the quadrature's tolerance.
    fn switch_tol(&self) -> f64 {
        SWITCH_TOL * (self.hi - self.lo)
    }

    /// Where unclipped kept set `t` reaches `level` on `[a, b]`.
    fn meets(&self, t: usize, level: f64, a: f64, b: f64) -> f64 {
        let mf = self.mf(t);
        mf.crossing_within(a, b, mf.eval(a), mf.eval(b), level, self.switch_tol())
            .clamp(a, b)
    }

    /// Kept set k's value at breakpoint i (evaluated where `s.vals` holds a bound).
    #[inline]
    fn val(&self, s: &Scratch, k: usize, i: usize) -> f64 {
        let v = s.vals[k * s.bp.len() + i];
        if v < 0.0 {
            self.phi(s.keep[k], s.bp[i])
        } else {
            v
        }
    }

    /// The envelope on `[a, b]` led by kept set `i` at a and `j` at b, as single-set
    /// pieces (or one `MIXED` piece past the depth limit). `bound`: each kept set's
    /// largest value on the breakpoint interval that holds `[a, b]`.
    fn split(
        &self,
        keep: &[usize],
        bound: &[f64],
        (a, b): (f64, f64),
        (i, j): (usize, usize),
        depth: u32,
        out: &mut Vec<(f64, f64, u32)>,
    ) {
        if depth > MAX_DEPTH || out.len() > MAX_PIECES || b - a <= MERGE * (self.hi - self.lo) {
            out.push((a, b, MIXED));
            return;
        }
        let (ti, tj) = (keep[i], keep[j]);
        let flat = |t: usize| self.clipped_on(t, a, b);
        let c = match (i == j, i != j && flat(ti), i != j && flat(tj)) {
            (true, _, _) => 0.5 * (a + b),
            // One leader is flat: where the other meets its level (a closed form).
            (false, true, false) => self.meets(tj, self.sets[ti].level, a, b),
            (false, false, true) => self.meets(ti, self.sets[tj].level, a, b),
            _ => {
                let g = |y: f64| self.phi(ti, y) - self.phi(tj, y);
                root(g, (a, b), (g(a), g(b)), self.switch_tol())
            }
        };
        // Does another set lead at c? (Not one that stays below the leaders there.)
        let at = self.phi(ti, c).max(self.phi(tj, c));
        let mut over = None;
        let mut best = at + 1e-15;
        for (k, &t) in keep.iter().enumerate() {
            if k == i || k == j || bound[k] <= best {
                continue;
            }
            let v = self.phi(t, c);
            if v > best {
                best = v;
                over = Some(k);
            }
        }
        match over {
            Some(k) => {
                self.split(keep, bound, (a, c), (i, k), depth + 1, out);
                self.split(keep, bound, (c, b), (k, j), depth + 1, out);
            }
            None if i == j => out.push((a, b, ti as u32)),
            None => {
                out.push((a, c, ti as u32));
                out.push((c, b, tj as u32));
            }
        }
    }

    /// (∫f, ∫y f) over the pieces; `s.areas` gets each piece's ∫f.
    fn moments(&self, s: &mut Scratch) -> (f64, f64) {
        let (mut m0, mut m1) = (0.0, 0.0);
        s.areas.clear();
        for &(a, b, t) in &s.pieces {
            let (p0, p1) = self.integrate(&s.keep, t, a, b, &s.budget);
            s.areas.push(p0);
            m0 += p0;
            m1 += p1;
        }
        (m0, m1)
    }

    /// (∫f, ∫y f) of piece `t` (a set, or `MIXED`) over `[a, b]`.
    fn integrate(&self, keep: &[usize], t: u32, a: f64, b: f64, budget: &Budget) -> (f64, f64) {
        if b <= a {
            return (0.0, 0.0);
        }
        if t == MIXED {
            if b - a <= MERGE * (self.hi - self.lo) {
                // A sliver: its midpoint rule is exact to far below a rounding of the total.
                let (y, w) = (mid(a, b), b - a);
                let v = self.value(keep, y);
                return (v * w, v * w * y);
            }
            return adaptive(&|y| self.value(keep, y), a, b, 0, budget);
        }
        let (mf, level) = (self.mf(t as usize), self.sets[t as usize].level);
        if self.clipped_on(t as usize, a, b) {
            return (level * (b - a), level * 0.5 * (b - a) * (a + b));
        }
        let scale = match self.imp {
            TNorm::Min => Some(1.0),
            TNorm::Prod => Some(level),
            _ => None,
        };
        match (scale, gaussian_on(mf, a, b)) {
            (Some(k), Some((sigma, c))) => return gauss_moments(k, sigma, c, a, b),
            (Some(k), None) if mf.is_piecewise_polynomial() => {
                let (p0, p1) = gauss3(&|y| mf.eval(y), a, b);
                return (k * p0, k * p1);
            }
            (Some(k), None) => {
                if let Some((p0, p1)) = sigmoid_moments(mf, a, b) {
                    return (k * p0, k * p1);
                }
            }
            _ => {}
        }
        adaptive(&|y| self.phi(t as usize, y), a, b, 0, budget)
    }

    /// The point that halves the area: the piece where the running area passes half,
    /// then Newton's method on that piece's partial integral, guarded by bisection.
    fn bisector(&self, s: &Scratch, m0: f64) -> f64 {
        let half = 0.5 * m0;
        let mut acc = 0.0;
        for (k, &(a, b, t)) in s.pieces.iter().enumerate() {
            let area = s.areas[k];
            if acc + area < half && k + 1 < s.pieces.len() {
                acc += area;
                continue;
            }
            let want = half - acc;
            let f = |y: f64| {
                if t == MIXED {
                    self.value(&s.keep, y)
                } else {
                    self.phi(t as usize, y)
                }
            };
            let (mut l, mut r) = (a, b);
            let mut x = if area > 0.0 {
                a + (b - a) * (want / area).clamp(0.0, 1.0)
            } else {
                mid(a, b)
            };
            for _ in 0..100 {
                let g = self.integrate(&s.keep, t, a, x, &s.budget).0 - want;
                if g.abs() <= 1e-15 * m0 {
                    break;
                }
                if g > 0.0 {
                    r = x;
                } else {
                    l = x;
                }
                if r - l <= 1e-14 * (self.hi - self.lo) {
                    break;
                }
                let d = f(x);
                let newton = if d > 0.0 { x - g / d } else { f64::NAN };
                x = if newton > l && newton < r {
                    newton
                } else {
                    mid(l, r)
                };
            }
            return x;
        }
        mid(self.lo, self.hi)
    }

    /// mom/som/lom under max aggregation: the height H is the largest breakpoint value
    /// (every set is monotone between breakpoints); the maximising set is where a set
    /// reaches H, an interval per piece.
    fn maxima(&self, defuzz: Defuzz, s: &Scratch) -> Option<f64> {
        let nb = s.bp.len();
        let h = s.vals.iter().copied().fold(0.0, f64::max);
        if h.is_nan() || h <= 0.0 || self.agg != SNorm::Max {
            return None;
        }
        let cut = h * (1.0 - 4.0 * f64::EPSILON);
        let (mut smallest, mut largest) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut len, mut mom, mut pts, mut npts) = (0.0, 0.0, 0.0, 0.0);
        let (mut run_a, mut run_b) = (f64::NAN, f64::NAN);
        for i in 0..nb - 1 {
            let (a, b) = (s.bp[i], s.bp[i + 1]);
            // The union over sets of {φ ≥ cut} ∩ [a, b]: each an interval at an end.
            let (mut l, mut r) = (f64::INFINITY, f64::NEG_INFINITY);
            for (k, &t) in s.keep.iter().enumerate() {
                let (fa, fb) = (self.val(s, k, i), self.val(s, k, i + 1));
                let level = self.sets[t].level;
                let clipped = self.clipped_on(t, a, b);
                let (x0, x1) = match (fa >= cut, fb >= cut) {
                    (true, true) => (a, b),
                    (false, false) if clipped && level >= cut => (a, b),
                    (false, false) => continue,
                    (true, false) | (false, true) => {
                        let g = |y: f64| self.phi(t, y) - cut;
                        let x = root(g, (a, b), (fa - cut, fb - cut), 0.0);
                        if fa >= cut {
                            (a, x)
                        } else {
                            (x, b)
                        }
                    }
                };
                l = l.min(x0);
                r = r.max(x1);
            }
            if l > r {
                continue;
            }
            smallest = smallest.min(l);
            largest = largest.max(r);
            if run_b.is_nan() || l > run_b {
                if !run_b.is_nan() {
                    len += run_b - run_a;
                    mom += 0.5 * (run_b * run_b - run_a * run_a);
                    pts += mid(run_a, run_b);
                    npts += 1.0;
                }
                (run_a, run_b) = (l, r);
            } else {
                run_b = run_b.max(r);
            }
        }
        if run_b.is_nan() {
            return None;
        }
        len += run_b - run_a;
        mom += 0.5 * (run_b * run_b - run_a * run_a);
        pts += mid(run_a, run_b);
        npts += 1.0;
        Some(match defuzz {
            Defuzz::Som => smallest,
            Defuzz::Lom => largest,
            _ if len > 1e-12 * (self.hi - self.lo) => mom / len,
            _ => pts / npts,
        })
    }
}

#[inline]
fn mid(a: f64, b: f64) -> f64 {
    0.5 * (a + b)
}

/// The gaussian (σ, c) that `mf` is on `[a, b]`, if it is one there.
fn gaussian_on(mf: &Mf, a: f64, b: f64) -> Option<(f64, f64)> {
    match *mf {
        Mf::Gaussian { sigma, mean } => Some((sigma, mean)),
        Mf::Gauss2 {
            sigma1,
            mean1,
            sigma2,
            mean2,
        } if mean1 <= mean2 => {
            if b <= mean1 {
                Some((sigma1, mean1))
            } else if a >= mean2 {
                Some((sigma2, mean2))
            } else {
                None
            }
        }
        _ => None,
    }
}

/// (∫, ∫y) of k·exp(−(y−c)²/(2σ²)) over [a, b], by erf (erfc in the tails, where the
/// difference of two erf values near ±1 would lose its digits).
fn gauss_moments(k: f64, sigma: f64, c: f64, a: f64, b: f64) -> (f64, f64) {
    let s2 = std::f64::consts::SQRT_2 * sigma;
    let (za, zb) = ((a - c) / s2, (b - c) / s2);
    let diff = if za > 0.0 {
        libm::erfc(za) - libm::erfc(zb)
    } else if zb < 0.0 {
        libm::erfc(-zb) - libm::erfc(-za)
    } else {
        libm::erf(zb) - libm::erf(za)
    };
    let m0 = k * sigma * (std::f64::consts::PI / 2.0).sqrt() * diff;
    let (ea, eb) = ((-za * za).exp(), (-zb * zb).exp());
    (m0, c * m0 + k * sigma * sigma * (ea - eb))
}

/// (∫, ∫y) over [a, b] of a `sigmf`, of a `dsigmf` whose two sigmoids keep their order
/// there (true between its kinks), or of a `psigmf` of opposite gains, in closed form;
/// `None` for other sets, for a piece
/// over which a gain's argument moves by less than [`SIGMOID_SPAN`] (the closed form's
/// differences then cost digits, and the Kronrod rule needs one panel), or for a result
/// that is not finite.
fn sigmoid_moments(mf: &Mf, a: f64, b: f64) -> Option<(f64, f64)> {
    let spans = |g: f64| g.abs() * (b - a) >= SIGMOID_SPAN;
    let (m0, m1) = match *mf {
        Mf::Sigmoid { a: g, c } if spans(g) => sigmoid_on(g, c, a, b),
        Mf::SigmoidDifference { a1, c1, a2, c2 } if spans(a1) && spans(a2) => {
            // The two sigmoids' "1 −" parts cancel exactly where both are past ½.
            let (s1, s2) = (sigmoid_on(a1, c1, a, b), sigmoid_on(a2, c2, a, b));
            let (m0, m1) = (s1.0 - s2.0, s1.1 - s2.1);
            if m0 < 0.0 {
                (-m0, -m1)
            } else {
                (m0, m1)
            }
        }
        Mf::SigmoidProduct { a1, c1, a2, c2 } if a2 == -a1 && spans(a1) => {
            // σ(g(y − c₁))·σ(−g(y − c₂)) = (σ(g(y − c₁)) − σ(g(y − c₂)))/(1 − e^(−g(c₂ − c₁)))
            // (partial fractions in e^(−g(y − c₁))), kept from where 1 − e^… cancels.
            let k = -(-a1 * (c2 - c1)).exp_m1();
            if k.abs() < 1e-3 {
                return None;
            }
            let (s1, s2) = (sigmoid_on(a1, c1, a, b), sigmoid_on(a1, c2, a, b));
            ((s1.0 - s2.0) / k, (s1.1 - s2.1) / k)
        }
        _ => return None,
    };
    (m0.is_finite() && m1.is_finite()).then_some((m0, m1))
}

/// (∫, ∫y) over [a, b] of σ(g(y − c)), split at c: below it by [`sigmoid_tail`], above it
/// as 1 − σ(−g(y − c)), so a sigmoid near 1 keeps its digits.
fn sigmoid_on(g: f64, c: f64, a: f64, b: f64) -> (f64, f64) {
    let side = |p: f64, q: f64| {
        if g * (mid(p, q) - c) <= 0.0 {
            sigmoid_tail(g, c, p, q)
        } else {
            let (r0, r1) = sigmoid_tail(-g, c, p, q);
            ((q - p) - r0, 0.5 * (q - p) * (p + q) - r1)
        }
    };
    if a < c && c < b {
        let (l, r) = (side(a, c), side(c, b));
        (l.0 + r.0, l.1 + r.1)
    } else {
        side(a, b)
    }
}

/// (∫, ∫y) over [p, q] of σ(u), u = g(y − c) ≤ 0 there: with s = ln(1 + eᵘ),
/// ∫σ dy = [s]/g and ∫yσ dy = c∫σ dy + [u s + Li₂(−eᵘ)]/g², where
/// Li₂(−eᵘ) = −Li₂(σ(u)) − s²/2 (Landen) and Li₂(σ(u)) = Σ Bₙ s^(n+1)/(n+1)!, s ≤ ln 2.
fn sigmoid_tail(g: f64, c: f64, p: f64, q: f64) -> (f64, f64) {
    let at = |y: f64| {
        let u = (g * (y - c)).min(0.0);
        let s = u.exp().ln_1p();
        (s, u * s - 0.5 * s * s - li2_of_sigmoid(s))
    };
    let ((sp, gp), (sq, gq)) = (at(p), at(q));
    let m0 = (sq - sp) / g;
    (m0, c * m0 + (gq - gp) / (g * g))
}

/// Li₂(σ(u)) from s = −ln(1 − σ(u)) ∈ [0, ln 2]: the Bernoulli series Σ Bₙ s^(n+1)/(n+1)!
/// to s¹⁷ (the next term is below 10⁻¹⁸ there).
fn li2_of_sigmoid(s: f64) -> f64 {
    const ODD: [f64; 7] = [
        -2.777_777_777_777_778e-4,
        4.724_111_866_969_01e-6,
        -9.185_773_074_661_964e-8,
        1.897_886_998_897_1e-9,
        -4.064_761_645_144_225_6e-11,
        8.921_691_020_456_452e-13,
        -1.993_929_586_072_107_4e-14,
    ];
    let s2 = s * s;
    let tail = ODD.iter().rev().fold(0.0, |acc, &k| acc * s2 + k);
    s + s2 * (-0.25 + s * (1.0 / 36.0 + s2 * tail))
}

/// 3-point Gauss–Legendre (exact for polynomials of degree ≤ 5), about the middle.
fn gauss3(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    const X: f64 = 0.774_596_669_241_483_4;
    let (c, h) = (mid(a, b), 0.5 * (b - a));
    let (y0, y1, y2) = (c - h * X, c, c + h * X);
    let (f0, f1, f2) = (f(y0), f(y1), f(y2));
    let m0 = h * (5.0 * (f0 + f2) + 8.0 * f1) / 9.0;
    let m1 = h * (5.0 * (y0 * f0 + y2 * f2) + 8.0 * y1 * f1) / 9.0;
    (m0, m1)
}

/// Gauss–Kronrod 7/15 nodes and weights on [−1, 1] (Kronrod's extension of Gauss's).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss weights of the nodes XGK[1], XGK[3], XGK[5], XGK[7].
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Adaptive Gauss–Kronrod on (f, y f): bisect until both moments' Kronrod–Gauss
/// differences are under [`REL_TOL`] × width × the largest sample (or the panels of
/// `budget` run out). The scale of a panel's tolerance is its largest sample, floored
/// at [`HEIGHT_SHARE`] of the aggregate's height.
fn adaptive(f: &dyn Fn(f64) -> f64, a: f64, b: f64, depth: u32, budget: &Budget) -> (f64, f64) {
    budget.panels.set(budget.panels.get().saturating_sub(1));
    let (c, h) = (mid(a, b), 0.5 * (b - a));
    let (mut k0, mut k1, mut g0, mut g1, mut top) = (0.0, 0.0, 0.0, 0.0, 0.0f64);
    for (i, (&x, &w)) in XGK.iter().zip(&WGK).enumerate() {
        let ys: &[f64] = if x == 0.0 { &[0.0] } else { &[-x, x] };
        for &u in ys {
            let y = c + h * u;
            let v = f(y);
            top = top.max(v.abs());
            // Moments about the piece's middle: no cancellation in ∫y f.
            k0 += w * v;
            k1 += w * u * v;
            if i % 2 == 1 {
                g0 += WG[i / 2] * v;
                g1 += WG[i / 2] * u * v;
            }
        }
    }
    // QUADPACK's estimate of the Kronrod rule's error from its distance to Gauss's
    // (the raw distance overstates it by orders of magnitude on smooth pieces).
    let scale = top.max(f64::MIN_POSITIVE);
    let err = |d: f64| d * (200.0 * d / scale).powf(1.5).min(1.0);
    let tol = REL_TOL * top.max(HEIGHT_SHARE * budget.height);
    let done = err((k0 - g0).abs()) <= tol && err((k1 - g1).abs()) <= tol;
    if done || depth >= MAX_DEPTH || budget.panels.get() == 0 {
        return (h * k0, h * (c * k0 + h * k1));
    }
    let l = adaptive(f, a, c, depth + 1, budget);
    let r = adaptive(f, c, b, depth + 1, budget);
    (l.0 + r.0, l.1 + r.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadrature_rules_are_exact_where_they_should_be() {
        // ∫₀² y³ = 4, ∫₀² y·y³ = 32/5: Gauss-3 is exact to degree 5, Kronrod-15 beyond.
        let (p0, p1) = gauss3(&|y| y * y * y, 0.0, 2.0);
        assert!((p0 - 4.0).abs() < 1e-14 && (p1 - 6.4).abs() < 1e-14);
        let budget = Budget::new(1.0);
        let (q0, q1) = adaptive(&|y: f64| y.sin(), 0.0, std::f64::consts::PI, 0, &budget);
        assert!((q0 - 2.0).abs() < 1e-13, "{q0}");
        assert!((q1 - std::f64::consts::PI).abs() < 1e-13, "{q1}");
        // The erf moments against Kronrod on a gaussian piece.
        let g = |y: f64| 0.7 * (-0.5 * ((y - 1.0) / 0.3f64).powi(2)).exp();
        let (e0, e1) = gauss_moments(0.7, 0.3, 1.0, 0.2, 2.5);
        let (k0, k1) = adaptive(&g, 0.2, 2.5, 0, &budget);
        assert!(
            (e0 - k0).abs() < 1e-14 && (e1 - k1).abs() < 1e-14,
            "{e0} {k0} {e1} {k1}"
        );
    }

    /// The closed-form moments of sigmoid pieces against adaptive Gauss–Kronrod: both
    /// sides of the centre and across it, steep and shallow gains of either sign, deep
    /// tails (where a sigmoid is near 0 or near 1) and a `dsigmf` whose sigmoids cancel.
    #[test]
    fn sigmoid_moments_agree_with_kronrod() {
        let budget = Budget::new(1.0);
        let cases = [
            (Mf::Sigmoid { a: 0.6, c: 5.0 }, -20.0, 5.0),
            (Mf::Sigmoid { a: 0.6, c: 5.0 }, -3.0, 14.0),
            (Mf::Sigmoid { a: -0.4, c: 2.0 }, 2.0, 30.0),
            (Mf::Sigmoid { a: 3.0, c: 0.0 }, 8.0, 9.0),
            (Mf::Sigmoid { a: 40.0, c: -1.0 }, -1.3, -0.9),
            (Mf::Sigmoid { a: 0.05, c: 7.0 }, -50.0, 60.0),
            (Mf::Sigmoid { a: 0.4, c: 7.0 }, 6.9, 7.2),
            (Mf::Sigmoid { a: -0.6, c: 7.0 }, 1.0, 1.2),
            (
                Mf::SigmoidDifference {
                    a1: 0.6,
                    c1: -10.0,
                    a2: 0.4,
                    c2: 10.0,
                },
                -30.0,
                4.0,
            ),
            (
                Mf::SigmoidDifference {
                    a1: 0.6,
                    c1: -10.0,
                    a2: 0.4,
                    c2: 10.0,
                },
                40.0,
                60.0,
            ),
            (
                Mf::SigmoidDifference {
                    a1: -2.0,
                    c1: 3.0,
                    a2: -0.5,
                    c2: -1.0,
                },
                -8.0,
                -1.0,
            ),
            (
                Mf::SigmoidProduct {
                    a1: 0.5,
                    c1: -10.0,
                    a2: -0.5,
                    c2: 10.0,
                },
                -25.0,
                3.0,
            ),
            (
                Mf::SigmoidProduct {
                    a1: -1.5,
                    c1: 2.0,
                    a2: 1.5,
                    c2: 1.0,
                },
                -4.0,
                9.0,
            ),
        ];
        for (mf, a, b) in cases {
            let (m0, m1) = sigmoid_moments(&mf, a, b).unwrap();
            let (k0, k1) = adaptive(&|y| mf.eval(y), a, b, 0, &budget);
            // REL_TOL of width × height (at most 1), and of that times |y| for ∫y.
            let scale = (b - a) * (1.0 + a.abs().max(b.abs()));
            assert!(
                (m0 - k0).abs() <= REL_TOL * (b - a) && (m1 - k1).abs() <= REL_TOL * scale,
                "{mf:?} on [{a}, {b}]: {m0} {k0}, {m1} {k1}"
            );
        }
        // A zero gain, and a piece too short for the gain, are left to the Kronrod rule.
        assert!(sigmoid_moments(&Mf::Sigmoid { a: 0.0, c: 1.0 }, 0.0, 1.0).is_none());
        assert!(sigmoid_moments(&Mf::Sigmoid { a: 1e-3, c: 7.0 }, -40.0, 50.0).is_none());
        let product = |a2: f64| Mf::SigmoidProduct {
            a1: 0.5,
            c1: 0.0,
            a2,
            c2: 1e-4,
        };
        // Gains that are not opposite, and centres too close for the partial fractions.
        assert!(sigmoid_moments(&product(-0.4), -9.0, 9.0).is_none());
        assert!(sigmoid_moments(&product(-0.5), -9.0, 9.0).is_none());
    }
}
