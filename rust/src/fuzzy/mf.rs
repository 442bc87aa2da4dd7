//! Membership functions: every MATLAB built-in, with MATLAB's names and parameter orders
//! (`trimf [a b c]`, `trapmf [a b c d]`, `gaussmf [σ c]`, `gauss2mf [σ1 c1 σ2 c2]`,
//! `gbellmf [a b c]`, `sigmf [a c]`, `dsigmf`/`psigmf [a1 c1 a2 c2]`, `smf`/`zmf [a b]`,
//! `pimf [a b c d]`), fuzzylite's other terms in fuzzylite's orders (`ramp [start end]`,
//! `rectangle [start end]`, `cosine [centre width]`, `spike [centre width]`,
//! `concave [inflection end]`, `discrete [x1 y1 x2 y2 …]`), and the Takagi–Sugeno output
//! "functions" `constant` and `linear`. The formulas are in `docs/fuzzy-files.md`.

use crate::{Error, Result};

/// Most points of one `discrete` set (a point list): a cap on what a file can ask for.
pub const MAX_SET_POINTS: usize = 4096;

/// One membership function (or, for Sugeno outputs, one consequent function).
#[derive(Debug, Clone, PartialEq)]
pub enum Mf {
    /// `exp(−(x−mean)²/(2σ²))`.
    Gaussian { sigma: f64, mean: f64 },
    /// Left half a gaussian (σ1, c1) below c1, right half (σ2, c2) above c2, 1 between.
    Gauss2 {
        sigma1: f64,
        mean1: f64,
        sigma2: f64,
        mean2: f64,
    },
    /// Triangle with feet `a`, `c` and peak `b` (a ≤ b ≤ c).
    Triangle { a: f64, b: f64, c: f64 },
    /// Trapezoid with feet `a`, `d` and shoulders `b`, `c` (a ≤ b ≤ c ≤ d).
    Trapezoid { a: f64, b: f64, c: f64, d: f64 },
    /// Generalised bell `1/(1 + |(x−c)/a|^(2b))`.
    Bell { a: f64, b: f64, c: f64 },
    /// Sigmoid `1/(1 + exp(−a(x−c)))`.
    Sigmoid { a: f64, c: f64 },
    /// `|sig(a1, c1) − sig(a2, c2)|` (MATLAB `dsigmf`, fuzzylite `SigmoidDifference`).
    SigmoidDifference { a1: f64, c1: f64, a2: f64, c2: f64 },
    /// `sig(a1, c1) · sig(a2, c2)` (MATLAB `psigmf`, fuzzylite `SigmoidProduct`).
    SigmoidProduct { a1: f64, c1: f64, a2: f64, c2: f64 },
    /// Spline-based S curve from 0 at `a` to 1 at `b` (MATLAB `smf`, fuzzylite `SShape`).
    SShape { a: f64, b: f64 },
    /// Its mirror, from 1 at `a` to 0 at `b` (MATLAB `zmf`, fuzzylite `ZShape`).
    ZShape { a: f64, b: f64 },
    /// `smf(a, b) · zmf(c, d)` (MATLAB `pimf`, fuzzylite `PiShape`).
    PiShape { a: f64, b: f64, c: f64, d: f64 },
    /// Linear from 0 at `start` to 1 at `end` (either direction), flat beyond.
    Ramp { start: f64, end: f64 },
    /// 1 on [start, end], 0 elsewhere.
    Rectangle { start: f64, end: f64 },
    /// `½(1 + cos(2π(x−centre)/width))` on |x − centre| ≤ width/2, 0 elsewhere.
    Cosine { centre: f64, width: f64 },
    /// `exp(−|10(x−centre)/width|)`.
    Spike { centre: f64, width: f64 },
    /// `(end−i)/(2·end−i−x)` below `end` (rising when i ≤ end; mirrored otherwise), 1 beyond.
    Concave { inflection: f64, end: f64 },
    /// Piecewise linear through `points` (x ascending, y in [0, 1]), flat beyond the ends
    /// (an FCL point list, fuzzylite `Discrete`).
    Discrete { points: Vec<[f64; 2]> },
    /// Sugeno zero-order consequent: the constant `value`.
    Constant { value: f64 },
    /// Sugeno first-order consequent `Σ coefs[i]·x[i] + coefs[n]` (MATLAB's order).
    Linear { coefs: Vec<f64> },
}

/// The names `from_params` accepts, for error messages.
pub const TYPE_NAMES: &str = "trimf, trapmf, gaussmf, gauss2mf, gbellmf, sigmf, dsigmf, psigmf, \
     smf, zmf, pimf, ramp, rectangle, cosine, spike, concave, discrete, constant, linear";

/// t^e for t ≥ 0: by repeated squaring when e is a small whole number (bells are mostly
/// b = 1, 2 or 3; bench `fuzzy -- bell_fis`: 1.4× the fractional path), else as
/// exp(e ln t) (faster than `powf`, within 1e-16 on the bell's value; equivalence test
/// `gbellmf_whole_exponents_agree_with_powf`).
#[inline]
fn bell_power(t: f64, e: f64) -> f64 {
    let k = e as i32; // saturating: NaN → 0, huge → i32::MAX
    if (1..=64).contains(&k) && k as f64 == e {
        t.powi(k)
    } else {
        (e * t.ln()).exp()
    }
}

#[inline]
fn sig(a: f64, c: f64, x: f64) -> f64 {
    1.0 / (1.0 + (-a * (x - c)).exp())
}

/// MATLAB's `smf` (a < b; a step at the midpoint otherwise, as MATLAB).
#[inline]
fn s_curve(a: f64, b: f64, x: f64) -> f64 {
    if a >= b {
        return if x >= 0.5 * (a + b) { 1.0 } else { 0.0 };
    }
    if x <= a {
        0.0
    } else if x <= 0.5 * (a + b) {
        let t = (x - a) / (b - a);
        2.0 * t * t
    } else if x <= b {
        let t = (x - b) / (b - a);
        1.0 - 2.0 * t * t
    } else {
        1.0
    }
}

/// MATLAB's `zmf`.
#[inline]
fn z_curve(a: f64, b: f64, x: f64) -> f64 {
    if a >= b {
        return if x <= 0.5 * (a + b) { 1.0 } else { 0.0 };
    }
    if x <= a {
        1.0
    } else if x <= 0.5 * (a + b) {
        let t = (x - a) / (b - a);
        1.0 - 2.0 * t * t
    } else if x <= b {
        let t = (x - b) / (b - a);
        2.0 * t * t
    } else {
        0.0
    }
}

impl Mf {
    /// MATLAB's type name where MATLAB has the function, fuzzylite's (lower case) otherwise.
    pub fn type_name(&self) -> &'static str {
        match self {
            Mf::Gaussian { .. } => "gaussmf",
            Mf::Gauss2 { .. } => "gauss2mf",
            Mf::Triangle { .. } => "trimf",
            Mf::Trapezoid { .. } => "trapmf",
            Mf::Bell { .. } => "gbellmf",
            Mf::Sigmoid { .. } => "sigmf",
            Mf::SigmoidDifference { .. } => "dsigmf",
            Mf::SigmoidProduct { .. } => "psigmf",
            Mf::SShape { .. } => "smf",
            Mf::ZShape { .. } => "zmf",
            Mf::PiShape { .. } => "pimf",
            Mf::Ramp { .. } => "ramp",
            Mf::Rectangle { .. } => "rectangle",
            Mf::Cosine { .. } => "cosine",
            Mf::Spike { .. } => "spike",
            Mf::Concave { .. } => "concave",
            Mf::Discrete { .. } => "discrete",
            Mf::Constant { .. } => "constant",
            Mf::Linear { .. } => "linear",
        }
    }

    /// True for the functions MATLAB's toolbox has (what a `.fis` file can hold).
    pub fn is_matlab(&self) -> bool {
        !matches!(
            self,
            Mf::Ramp { .. }
                | Mf::Rectangle { .. }
                | Mf::Cosine { .. }
                | Mf::Spike { .. }
                | Mf::Concave { .. }
                | Mf::Discrete { .. }
        )
    }

    /// Parameters in the order of [`Mf::from_params`] (MATLAB's, or fuzzylite's for its
    /// own terms; a point list flattened x1 y1 x2 y2 …).
    pub fn params(&self) -> Vec<f64> {
        match self {
            Mf::Gaussian { sigma, mean } => vec![*sigma, *mean],
            Mf::Gauss2 {
                sigma1,
                mean1,
                sigma2,
                mean2,
            } => vec![*sigma1, *mean1, *sigma2, *mean2],
            Mf::Triangle { a, b, c } => vec![*a, *b, *c],
            Mf::Trapezoid { a, b, c, d } | Mf::PiShape { a, b, c, d } => vec![*a, *b, *c, *d],
            Mf::Bell { a, b, c } => vec![*a, *b, *c],
            Mf::Sigmoid { a, c } => vec![*a, *c],
            Mf::SigmoidDifference { a1, c1, a2, c2 } | Mf::SigmoidProduct { a1, c1, a2, c2 } => {
                vec![*a1, *c1, *a2, *c2]
            }
            Mf::SShape { a, b } | Mf::ZShape { a, b } => vec![*a, *b],
            Mf::Ramp { start, end } | Mf::Rectangle { start, end } => vec![*start, *end],
            Mf::Cosine { centre, width } | Mf::Spike { centre, width } => vec![*centre, *width],
            Mf::Concave { inflection, end } => vec![*inflection, *end],
            Mf::Discrete { points } => points.iter().flat_map(|p| [p[0], p[1]]).collect(),
            Mf::Constant { value } => vec![*value],
            Mf::Linear { coefs } => coefs.clone(),
        }
    }

    /// Build from a type name (MATLAB's, or fuzzylite's in any case) and parameters in
    /// the order of [`Mf::params`]; `item` names the set in errors.
    pub fn from_params(type_name: &str, p: &[f64], item: &str) -> Result<Mf> {
        let name = type_name.to_ascii_lowercase();
        let count = |allowed: String| {
            Error::invalid(
                format!("{item} parameters"),
                format!("{} values", p.len()),
                allowed,
            )
        };
        let mf = match (name.as_str(), arity(&name)) {
            (_, Some(n)) if p.len() != n => {
                return Err(count(format!("exactly {n} values for {type_name}")))
            }
            ("discrete", _) => {
                if p.is_empty() || p.len() % 2 != 0 || p.len() > 2 * MAX_SET_POINTS {
                    return Err(count(format!(
                        "x y pairs, 1 to {MAX_SET_POINTS} points, for discrete"
                    )));
                }
                Mf::Discrete {
                    points: p.chunks_exact(2).map(|q| [q[0], q[1]]).collect(),
                }
            }
            ("linear", _) if p.is_empty() => {
                return Err(count("n_inputs + 1 coefficients for linear".into()))
            }
            ("linear", _) => Mf::Linear { coefs: p.to_vec() },
            (other, _) => fixed(other, p).ok_or_else(|| {
                Error::invalid(
                    format!("{item} type"),
                    format!("{other:?}"),
                    format!("one of {TYPE_NAMES}"),
                )
            })?,
        };
        mf.validate(item)?;
        Ok(mf)
    }

    /// Check the parameters: finite, widths > 0, ordered feet; the error names `item`.
    pub fn validate(&self, item: &str) -> Result<()> {
        for (i, v) in self.params().iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::invalid(
                    format!("{item} parameter {}", i + 1),
                    v,
                    "a finite number",
                ));
            }
        }
        let pos = |name: &str, v: f64| -> Result<()> {
            if v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(format!("{item} {name}"), v, "> 0"))
            }
        };
        let ordered = |pts: &[f64], names: &str| -> Result<()> {
            if pts.windows(2).all(|w| w[0] <= w[1]) {
                Ok(())
            } else {
                Err(Error::invalid(
                    format!("{item} points"),
                    format!("{pts:?}"),
                    format!("ordered {names}"),
                ))
            }
        };
        match self {
            Mf::Gaussian { sigma, .. } => pos("sigma", *sigma),
            Mf::Gauss2 { sigma1, sigma2, .. } => {
                pos("sigma1", *sigma1)?;
                pos("sigma2", *sigma2)
            }
            Mf::Triangle { a, b, c } => ordered(&[*a, *b, *c], "a <= b <= c"),
            Mf::Trapezoid { a, b, c, d } => ordered(&[*a, *b, *c, *d], "a <= b <= c <= d"),
            Mf::Bell { a, b, .. } => {
                pos("a", *a)?;
                pos("b", *b)
            }
            Mf::Rectangle { start, end } => ordered(&[*start, *end], "start <= end"),
            Mf::Cosine { width, .. } | Mf::Spike { width, .. } => pos("width", *width),
            Mf::Discrete { points } => {
                let xs: Vec<f64> = points.iter().map(|p| p[0]).collect();
                ordered(&xs, "x values (ascending)")?;
                match points.iter().find(|p| !(0.0..=1.0).contains(&p[1])) {
                    Some(p) => Err(Error::invalid(
                        format!("{item} membership"),
                        p[1],
                        "a number in [0, 1]",
                    )),
                    None => Ok(()),
                }
            }
            _ => Ok(()),
        }
    }

    /// Membership of `x` (in [0, 1]); 0 for the Sugeno kinds (see [`Mf::consequent`]).
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        match *self {
            Mf::Gaussian { sigma, mean } => {
                let z = (x - mean) / sigma;
                (-0.5 * z * z).exp()
            }
            Mf::Gauss2 {
                sigma1,
                mean1,
                sigma2,
                mean2,
            } => {
                let l = if x < mean1 {
                    let z = (x - mean1) / sigma1;
                    (-0.5 * z * z).exp()
                } else {
                    1.0
                };
                let r = if x > mean2 {
                    let z = (x - mean2) / sigma2;
                    (-0.5 * z * z).exp()
                } else {
                    1.0
                };
                l * r
            }
            Mf::Triangle { a, b, c } => {
                if x < a || x > c {
                    0.0
                } else if x < b {
                    (x - a) / (b - a)
                } else if x > b {
                    (c - x) / (c - b)
                } else {
                    1.0
                }
            }
            Mf::Trapezoid { a, b, c, d } => {
                if x < a || x > d {
                    0.0
                } else if x < b {
                    (x - a) / (b - a)
                } else if x > c {
                    (d - x) / (d - c)
                } else {
                    1.0
                }
            }
            Mf::Bell { a, b, c } => 1.0 / (1.0 + bell_power(((x - c) / a).abs(), 2.0 * b)),
            Mf::Sigmoid { a, c } => sig(a, c, x),
            Mf::SigmoidDifference { a1, c1, a2, c2 } => (sig(a1, c1, x) - sig(a2, c2, x)).abs(),
            Mf::SigmoidProduct { a1, c1, a2, c2 } => sig(a1, c1, x) * sig(a2, c2, x),
            Mf::SShape { a, b } => s_curve(a, b, x),
            Mf::ZShape { a, b } => z_curve(a, b, x),
            Mf::PiShape { a, b, c, d } => s_curve(a, b, x) * z_curve(c, d, x),
            Mf::Ramp { start, end } => {
                if start == end {
                    0.0
                } else if start < end {
                    ((x - start) / (end - start)).clamp(0.0, 1.0)
                } else {
                    ((start - x) / (start - end)).clamp(0.0, 1.0)
                }
            }
            Mf::Rectangle { start, end } => {
                if x >= start && x <= end {
                    1.0
                } else {
                    0.0
                }
            }
            Mf::Cosine { centre, width } => {
                if (x - centre).abs() > 0.5 * width {
                    0.0
                } else {
                    0.5 * (1.0 + (2.0 * std::f64::consts::PI * (x - centre) / width).cos())
                }
            }
            Mf::Spike { centre, width } => (-(10.0 * (x - centre) / width).abs()).exp(),
            Mf::Concave { inflection, end } => {
                if inflection <= end && x < end {
                    (end - inflection) / (2.0 * end - inflection - x)
                } else if inflection > end && x > end {
                    (inflection - end) / (inflection - 2.0 * end + x)
                } else {
                    1.0
                }
            }
            Mf::Discrete { ref points } => discrete(points, x),
            Mf::Constant { .. } | Mf::Linear { .. } => 0.0,
        }
    }

    /// A Sugeno consequent's value at the crisp inputs; 0 for membership functions.
    #[inline]
    pub fn consequent(&self, inputs: &[f64]) -> f64 {
        match self {
            Mf::Constant { value } => *value,
            Mf::Linear { coefs } => {
                let n = inputs.len().min(coefs.len().saturating_sub(1));
                let mut s = coefs.last().copied().unwrap_or(0.0);
                for i in 0..n {
                    s += coefs[i] * inputs[i];
                }
                s
            }
            _ => 0.0,
        }
    }

    /// True for the Sugeno consequent kinds.
    pub fn is_sugeno(&self) -> bool {
        matches!(self, Mf::Constant { .. } | Mf::Linear { .. })
    }

    /// True where the function is a polynomial of degree ≤ 4 between its
    /// [`Mf::kinks`]: a 3-point Gauss rule integrates it (times y) exactly.
    pub fn is_piecewise_polynomial(&self) -> bool {
        matches!(
            self,
            Mf::Triangle { .. }
                | Mf::Trapezoid { .. }
                | Mf::SShape { .. }
                | Mf::ZShape { .. }
                | Mf::PiShape { .. }
                | Mf::Ramp { .. }
                | Mf::Rectangle { .. }
                | Mf::Discrete { .. }
        )
    }

    /// The points where the function has a kink, a jump or a peak, or changes from
    /// rising to falling (in any order, possibly repeated): between two consecutive ones
    /// it is smooth and monotone. Peaks without a closed form (`psigmf`, a `dsigmf`'s
    /// turning point, a `gauss2mf` with c1 > c2) are found numerically on `[lo, hi]`.
    pub fn kinks(&self, lo: f64, hi: f64, out: &mut Vec<f64>) {
        match *self {
            Mf::Gaussian { mean, .. } | Mf::Bell { c: mean, .. } => out.push(mean),
            Mf::Gauss2 {
                sigma1,
                mean1,
                sigma2,
                mean2,
            } => {
                out.extend([mean1, mean2]);
                if mean1 > mean2 {
                    let (w1, w2) = (1.0 / (sigma1 * sigma1), 1.0 / (sigma2 * sigma2));
                    out.push((mean1 * w1 + mean2 * w2) / (w1 + w2));
                }
            }
            Mf::Triangle { a, b, c } => out.extend([a, b, c]),
            Mf::Trapezoid { a, b, c, d } => out.extend([a, b, c, d]),
            Mf::Sigmoid { .. } | Mf::Constant { .. } | Mf::Linear { .. } => {}
            Mf::SigmoidDifference { a1, c1, a2, c2 } => {
                if a1 != a2 {
                    out.push((a1 * c1 - a2 * c2) / (a1 - a2));
                }
                out.extend([c1, c2]);
                out.push(peak(self, lo, hi));
            }
            Mf::SigmoidProduct { c1, c2, .. } => {
                out.extend([c1, c2]);
                out.push(peak(self, lo, hi));
            }
            Mf::SShape { a, b } | Mf::ZShape { a, b } => out.extend([a, 0.5 * (a + b), b]),
            Mf::PiShape { a, b, c, d } => {
                out.extend([a, 0.5 * (a + b), b, c, 0.5 * (c + d), d]);
                if c < b {
                    out.push(peak(self, lo, hi));
                }
            }
            Mf::Ramp { start, end } | Mf::Rectangle { start, end } => out.extend([start, end]),
            Mf::Cosine { centre, width } => {
                out.extend([centre - 0.5 * width, centre, centre + 0.5 * width])
            }
            Mf::Spike { centre, .. } => out.push(centre),
            Mf::Concave { end, .. } => out.push(end),
            Mf::Discrete { ref points } => out.extend(points.iter().map(|p| p[0])),
        }
    }

    /// A point `x` in `[a, b]` with μ(x) = `level`, where μ is monotone on `[a, b]` and
    /// `level` lies between μ(a) = `fa` and μ(b) = `fb`: the closed form where the
    /// function has one, Newton's method for a `dsigmf` of unequal gains, a bracketed
    /// root search otherwise.
    pub fn crossing(&self, a: f64, b: f64, fa: f64, fb: f64, level: f64) -> f64 {
        self.crossing_within(a, b, fa, fb, level, 0.0)
    }

    /// [`Mf::crossing`], a bracketed search stopping once its bracket is `tol` wide (0:
    /// to the last bits).
    pub(crate) fn crossing_within(
        &self,
        a: f64,
        b: f64,
        fa: f64,
        fb: f64,
        level: f64,
        tol: f64,
    ) -> f64 {
        let pick = |cands: [f64; 2]| -> Option<f64> {
            cands
                .into_iter()
                .find(|x| x.is_finite() && *x >= a && *x <= b)
        };
        let t = (-2.0 * level.ln()).max(0.0).sqrt();
        let closed = match *self {
            _ if self.is_piecewise_linear_on_pieces() && fa != fb => {
                Some(a + (level - fa) / (fb - fa) * (b - a))
            }
            Mf::Gaussian { sigma, mean } => pick([mean - sigma * t, mean + sigma * t]),
            Mf::Gauss2 {
                sigma1,
                mean1,
                sigma2,
                mean2,
            } if mean1 <= mean2 => pick([mean1 - sigma1 * t, mean2 + sigma2 * t]),
            Mf::Bell { a: w, b: s, c } => {
                let d = w * (1.0 / level - 1.0).max(0.0).powf(0.5 / s);
                pick([c - d, c + d])
            }
            Mf::Sigmoid { a: g, c } if g != 0.0 => pick([c - (1.0 / level - 1.0).ln() / g; 2]),
            Mf::Cosine { centre, width } => {
                let d = width / (2.0 * std::f64::consts::PI) * (2.0 * level - 1.0).acos();
                pick([centre - d, centre + d])
            }
            Mf::Spike { centre, width } => {
                let d = -level.ln() * width / 10.0;
                pick([centre - d, centre + d])
            }
            Mf::SShape { a: p, b: q } => s_curve_at(p, q, level).and_then(|x| pick([x; 2])),
            Mf::ZShape { a: p, b: q } => s_curve_at(p, q, 1.0 - level).and_then(|x| pick([x; 2])),
            Mf::PiShape {
                a: p,
                b: q,
                c: r,
                d: u,
            } if q <= r => {
                let rise = s_curve_at(p, q, level).unwrap_or(f64::NAN);
                let fall = s_curve_at(r, u, 1.0 - level).unwrap_or(f64::NAN);
                pick([rise, fall])
            }
            Mf::SigmoidDifference { a1, c1, a2, c2 } if a1 == a2 && c1 != c2 => {
                // |σ(a(z + d)) − σ(a(z − d))| = L about the middle m, d = |c2 − c1|/2.
                let (g, d) = (a1.abs(), 0.5 * (c2 - c1).abs());
                let r = (-g * d).exp();
                sigmoid_bump_at(g, 0.5 * (c1 + c2), r, 1.0 + r * r - (1.0 - r * r) / level)
                    .and_then(pick)
            }
            Mf::SigmoidProduct { a1, c1, a2, c2 } if a2 == -a1 && a1 != 0.0 => {
                // σ(a(x − rise)) σ(−a(x − fall)) = L about the middle m, d = (fall − rise)/2.
                let (rise, fall) = if a1 > 0.0 { (c1, c2) } else { (c2, c1) };
                let g = a1.abs();
                let r = (-g * 0.5 * (fall - rise)).exp();
                sigmoid_bump_at(g, 0.5 * (rise + fall), r, 1.0 + r * r - 1.0 / level).and_then(pick)
            }
            Mf::SigmoidDifference { a1, c1, a2, c2 } => {
                let pair = [(a1, c1), (a2, c2)];
                return sigmoid_difference_at(pair, (a, b), (fa - level, fb - level), level, tol);
            }
            _ => None,
        };
        closed.unwrap_or_else(|| {
            root(
                |x| self.eval(x) - level,
                (a, b),
                (fa - level, fb - level),
                tol,
            )
        })
    }

    fn is_piecewise_linear_on_pieces(&self) -> bool {
        matches!(
            self,
            Mf::Triangle { .. } | Mf::Trapezoid { .. } | Mf::Ramp { .. } | Mf::Discrete { .. }
        )
    }
}

/// Where MATLAB's `smf [a b]` is `level` (`None` for a step, a ≥ b).
fn s_curve_at(a: f64, b: f64, level: f64) -> Option<f64> {
    if a >= b {
        return None;
    }
    Some(if level <= 0.5 {
        a + (b - a) * (0.5 * level).sqrt()
    } else {
        b - (b - a) * (0.5 * (1.0 - level)).sqrt()
    })
}

/// Where |σ(a₁(x − c₁)) − σ(a₂(x − c₂))| = `level` on `[a, b]`, the difference monotone
/// there and f = μ − level at a and b on either side: Newton's method, kept in the
/// bracket (bisection where a step would leave it), until a step is below `tol` (or the
/// last bits). It starts where one sigmoid alone makes the level while the other is taken
/// as 0 or 1, which on either flank of a wide bump is off by about the other's value.
fn sigmoid_difference_at(
    pair: [(f64, f64); 2],
    (a, b): (f64, f64),
    (fa, fb): (f64, f64),
    level: f64,
    tol: f64,
) -> f64 {
    if fa == 0.0 || fb == 0.0 || fa.signum() == fb.signum() {
        return if fa == 0.0 { a } else { b };
    }
    let logit = |p: f64| (p / (1.0 - p)).ln();
    let secant = (a * fb - b * fa) / (fb - fa);
    // Of those inside the bracket, the one nearest the secant's point (else that point).
    let (mut x, mut nearest) = (secant, f64::INFINITY);
    for (g, c) in pair {
        for p in [level, 1.0 - level] {
            let guess = c + logit(p) / g;
            if guess > a && guess < b && (guess - secant).abs() < nearest {
                (x, nearest) = (guess, (guess - secant).abs());
            }
        }
    }
    let [(g1, c1), (g2, c2)] = pair;
    let (mut lo, mut hi) = (a, b);
    for _ in 0..200 {
        let (s1, s2) = (sig(g1, c1, x), sig(g2, c2, x));
        let d = s1 - s2;
        let f = d.abs() - level;
        if f == 0.0 {
            return x;
        }
        if f.signum() == fa.signum() {
            lo = x;
        } else {
            hi = x;
        }
        let slope = d.signum() * (g1 * s1 * (1.0 - s1) - g2 * s2 * (1.0 - s2));
        let mut next = x - f / slope;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        let close = tol.max(4.0 * f64::EPSILON * x.abs().max(f64::MIN_POSITIVE));
        if (next - x).abs() <= close || hi - lo <= close {
            return next;
        }
        x = next;
    }
    x
}

/// The two points m ± z of a sigmoid bump of gain `g` about `m` at a level: with
/// u = e^(−g z), both `dsigmf` (equal gains) and `psigmf` (opposite gains) meet it where
/// r u² + `b` u + r = 0, whose roots multiply to 1 (`r` = e^(−g d), d the half distance
/// of the two centres). `None` above the peak or where r is out of range.
fn sigmoid_bump_at(g: f64, m: f64, r: f64, b: f64) -> Option<[f64; 2]> {
    let disc = b * b - 4.0 * r * r;
    if !(b < 0.0 && disc >= 0.0 && r > 0.0 && r.is_finite()) {
        return None;
    }
    // The smaller root without cancellation.
    let small = 2.0 * r / (-b + disc.sqrt());
    let z = -small.ln() / g;
    Some([m - z, m + z])
}

fn discrete(points: &[[f64; 2]], x: f64) -> f64 {
    let (Some(first), Some(last)) = (points.first(), points.last()) else {
        return 0.0;
    };
    if x <= first[0] {
        return first[1];
    }
    if x >= last[0] {
        return last[1];
    }
    // The first point at or beyond x (x is strictly inside, so 1 ≤ k < len).
    let k = points.partition_point(|p| p[0] < x);
    let (p, q) = (points[k - 1], points[k]);
    if q[0] == p[0] {
        return q[1];
    }
    p[1] + (q[1] - p[1]) * (x - p[0]) / (q[0] - p[0])
}

/// The maximiser of a unimodal `mf` on `[lo, hi]` (golden-section search to ~1e-13 of
/// the interval, after a coarse scan that finds the right bracket).
fn peak(mf: &Mf, lo: f64, hi: f64) -> f64 {
    const SCAN: usize = 64;
    let step = (hi - lo) / SCAN as f64;
    let mut best = (0, f64::NEG_INFINITY);
    for i in 0..=SCAN {
        let v = mf.eval(lo + step * i as f64);
        if v > best.1 {
            best = (i, v);
        }
    }
    let (mut a, mut b) = (
        lo + step * best.0.saturating_sub(1) as f64,
        (lo + step * (best.0 + 1) as f64).min(hi),
    );
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (mf.eval(c), mf.eval(d));
    for _ in 0..80 {
        if b - a <= 1e-13 * (hi - lo) {
            break;
        }
        if fc >= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = mf.eval(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = mf.eval(d);
        }
    }
    0.5 * (a + b)
}

/// A root of `f` in `[a, b]` where `f(a) = fa` and `f(b) = fb` have opposite signs (or
/// one is 0): the Illinois variant of regula falsi, with bisection when it stalls, until
/// the bracket is `tol` wide (0: to the last bits of the interval).
pub(crate) fn root(
    f: impl Fn(f64) -> f64,
    (a, b): (f64, f64),
    (fa, fb): (f64, f64),
    tol: f64,
) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 || fa.signum() == fb.signum() {
        return b;
    }
    let mut side = 0i8;
    for i in 0..200 {
        let x = if i % 8 == 7 {
            0.5 * (a + b)
        } else {
            let x = (a * fb - b * fa) / (fb - fa);
            if x > a && x < b {
                x
            } else {
                0.5 * (a + b)
            }
        };
        if x <= a || x >= b {
            break;
        }
        let fx = f(x);
        if fx == 0.0 {
            return x;
        }
        if fx.signum() == fa.signum() {
            a = x;
            fa = fx;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            b = x;
            fb = fx;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
        if b - a <= tol.max(4.0 * f64::EPSILON * a.abs().max(b.abs()).max(f64::MIN_POSITIVE)) {
            break;
        }
    }
    0.5 * (a + b)
}

/// How many parameters a set of the fixed-size type `name` (lower case) takes.
pub(crate) fn arity(name: &str) -> Option<usize> {
    Some(match name {
        "constant" => 1,
        "gaussmf" | "sigmf" | "smf" | "zmf" | "ramp" | "rectangle" | "cosine" | "spike"
        | "concave" => 2,
        "trimf" | "gbellmf" => 3,
        "gauss2mf" | "trapmf" | "dsigmf" | "psigmf" | "pimf" => 4,
        _ => return None,
    })
}

/// The set of the fixed-size type `name` (lower case) from its parameters `p` (as many
/// as [`arity`] says); `None` for any other name.
fn fixed(name: &str, p: &[f64]) -> Option<Mf> {
    if arity(name) != Some(p.len()) {
        return None;
    }
    Some(match name {
        "constant" => Mf::Constant { value: p[0] },
        "gaussmf" => Mf::Gaussian {
            sigma: p[0],
            mean: p[1],
        },
        "sigmf" => Mf::Sigmoid { a: p[0], c: p[1] },
        "smf" => Mf::SShape { a: p[0], b: p[1] },
        "zmf" => Mf::ZShape { a: p[0], b: p[1] },
        "ramp" => Mf::Ramp {
            start: p[0],
            end: p[1],
        },
        "rectangle" => Mf::Rectangle {
            start: p[0],
            end: p[1],
        },
        "cosine" => Mf::Cosine {
            centre: p[0],
            width: p[1],
        },
        "spike" => Mf::Spike {
            centre: p[0],
            width: p[1],
        },
        "concave" => Mf::Concave {
            inflection: p[0],
            end: p[1],
        },
        "trimf" => Mf::Triangle {
            a: p[0],
            b: p[1],
            c: p[2],
        },
        "gbellmf" => Mf::Bell {
            a: p[0],
            b: p[1],
            c: p[2],
        },
        "gauss2mf" => Mf::Gauss2 {
            sigma1: p[0],
            mean1: p[1],
            sigma2: p[2],
            mean2: p[3],
        },
        "trapmf" => Mf::Trapezoid {
            a: p[0],
            b: p[1],
            c: p[2],
            d: p[3],
        },
        "dsigmf" => Mf::SigmoidDifference {
            a1: p[0],
            c1: p[1],
            a2: p[2],
            c2: p[3],
        },
        "psigmf" => Mf::SigmoidProduct {
            a1: p[0],
            c1: p[1],
            a2: p[2],
            c2: p[3],
        },
        "pimf" => Mf::PiShape {
            a: p[0],
            b: p[1],
            c: p[2],
            d: p[3],
        },
        _ => return None,
    })
}
