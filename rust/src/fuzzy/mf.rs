//! Membership functions, with MATLAB's names and parameter orders (`gaussmf [σ c]`,
//! `gauss2mf [σ1 c1 σ2 c2]`, `trimf [a b c]`, `trapmf [a b c d]`, `gbellmf [a b c]`,
//! `sigmf [a c]`), and the Takagi–Sugeno output "functions" `constant` and `linear`.

use crate::{Error, Result};

/// One membership function (or, for Sugeno outputs, one consequent function).
#[derive(Debug, Clone, PartialEq)]
pub enum Mf {
    /// `exp(−(x−mean)²/(2σ²))` (with the factor 2 that scikit-fuzzy#146 once missed).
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
    /// Sugeno zero-order consequent: the constant `value`.
    Constant { value: f64 },
    /// Sugeno first-order consequent `Σ coefs[i]·x[i] + coefs[n]` (MATLAB's order).
    Linear { coefs: Vec<f64> },
}

impl Mf {
    /// MATLAB's type name (`gaussmf`, ..., `constant`, `linear`).
    pub fn type_name(&self) -> &'static str {
        match self {
            Mf::Gaussian { .. } => "gaussmf",
            Mf::Gauss2 { .. } => "gauss2mf",
            Mf::Triangle { .. } => "trimf",
            Mf::Trapezoid { .. } => "trapmf",
            Mf::Bell { .. } => "gbellmf",
            Mf::Sigmoid { .. } => "sigmf",
            Mf::Constant { .. } => "constant",
            Mf::Linear { .. } => "linear",
        }
    }

    /// Parameters in MATLAB's order.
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
            Mf::Trapezoid { a, b, c, d } => vec![*a, *b, *c, *d],
            Mf::Bell { a, b, c } => vec![*a, *b, *c],
            Mf::Sigmoid { a, c } => vec![*a, *c],
            Mf::Constant { value } => vec![*value],
            Mf::Linear { coefs } => coefs.clone(),
        }
    }

    /// Build from MATLAB's type name and parameters; `item` names the set in errors.
    pub fn from_params(type_name: &str, p: &[f64], item: &str) -> Result<Mf> {
        let want = |n: usize| -> Result<()> {
            if p.len() == n {
                Ok(())
            } else {
                Err(Error::invalid(
                    format!("{item} parameters"),
                    format!("{} values", p.len()),
                    format!("exactly {n} values for {type_name}"),
                ))
            }
        };
        let mf = match type_name.to_ascii_lowercase().as_str() {
            "gaussmf" | "gaussian" => {
                want(2)?;
                Mf::Gaussian {
                    sigma: p[0],
                    mean: p[1],
                }
            }
            "gauss2mf" => {
                want(4)?;
                Mf::Gauss2 {
                    sigma1: p[0],
                    mean1: p[1],
                    sigma2: p[2],
                    mean2: p[3],
                }
            }
            "trimf" | "triangle" => {
                want(3)?;
                Mf::Triangle {
                    a: p[0],
                    b: p[1],
                    c: p[2],
                }
            }
            "trapmf" | "trapezoid" => {
                want(4)?;
                Mf::Trapezoid {
                    a: p[0],
                    b: p[1],
                    c: p[2],
                    d: p[3],
                }
            }
            "gbellmf" | "bell" => {
                want(3)?;
                Mf::Bell {
                    a: p[0],
                    b: p[1],
                    c: p[2],
                }
            }
            "sigmf" | "sigmoid" => {
                want(2)?;
                Mf::Sigmoid { a: p[0], c: p[1] }
            }
            "constant" => {
                want(1)?;
                Mf::Constant { value: p[0] }
            }
            "linear" => {
                if p.is_empty() {
                    return Err(Error::invalid(
                        format!("{item} parameters"),
                        "0 values",
                        "n_inputs + 1 coefficients for linear",
                    ));
                }
                Mf::Linear { coefs: p.to_vec() }
            }
            other => {
                return Err(Error::invalid(
                    format!("{item} type"),
                    format!("{other:?}"),
                    "one of gaussmf, gauss2mf, trimf, trapmf, gbellmf, sigmf, constant, linear",
                ))
            }
        };
        mf.validate(item)?;
        Ok(mf)
    }

    /// Check the parameters: finite, σ > 0, ordered feet; the error names `item`.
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
            Mf::Sigmoid { .. } | Mf::Constant { .. } | Mf::Linear { .. } => Ok(()),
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
            Mf::Bell { a, b, c } => 1.0 / (1.0 + ((x - c) / a).abs().powf(2.0 * b)),
            Mf::Sigmoid { a, c } => 1.0 / (1.0 + (-a * (x - c)).exp()),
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

    /// The α-cut `{x : μ(x) ≥ level}` for 0 < level ≤ 1 as an interval (these functions are
    /// all unimodal or monotone); `None` when empty. Half-lines use ±∞.
    pub fn alpha_cut(&self, level: f64) -> Option<(f64, f64)> {
        if level.is_nan() || level <= 0.0 || level > 1.0 {
            return None;
        }
        match *self {
            Mf::Gaussian { sigma, mean } => {
                let w = sigma * (-2.0 * level.ln()).max(0.0).sqrt();
                Some((mean - w, mean + w))
            }
            Mf::Gauss2 {
                sigma1,
                mean1,
                sigma2,
                mean2,
            } => {
                if mean1 <= mean2 {
                    let r = (-2.0 * level.ln()).max(0.0).sqrt();
                    Some((mean1 - sigma1 * r, mean2 + sigma2 * r))
                } else {
                    None // a degenerate shape whose peak is below 1: left to sampling
                }
            }
            Mf::Triangle { a, b, c } => Some((a + level * (b - a), c - level * (c - b))),
            Mf::Trapezoid { a, b, c, d } => Some((a + level * (b - a), d - level * (d - c))),
            Mf::Bell { a, b, c } => {
                let w = a * ((1.0 / level - 1.0).max(0.0)).powf(0.5 / b);
                Some((c - w, c + w))
            }
            Mf::Sigmoid { a, c } => {
                if level >= 1.0 {
                    return None;
                }
                let x = c - (1.0 / level - 1.0).ln() / a;
                if a > 0.0 {
                    Some((x, f64::INFINITY))
                } else if a < 0.0 {
                    Some((f64::NEG_INFINITY, x))
                } else if level <= 0.5 {
                    Some((f64::NEG_INFINITY, f64::INFINITY))
                } else {
                    None
                }
            }
            Mf::Constant { .. } | Mf::Linear { .. } => None,
        }
    }
}
