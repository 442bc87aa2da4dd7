//! The distributions a sweep draws parameters from. Each draw consumes exactly one uniform
//! number u ∈ (0, 1) and maps it through the inverse CDF, so a draw is a pure function of
//! its 64-bit word: no rejection loop whose length could differ, and no platform maths
//! (`ln`, `exp`, `erfc` come from the `libm` crate, the same bits on every machine).

use crate::error::{Error, Result};

/// Largest number of values a [`Distribution::Choice`] may hold.
pub const MAX_CHOICES: usize = 10_000;

/// A distribution of one scalar parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Uniform on [low, high].
    Uniform { low: f64, high: f64 },
    /// Normal with `mean` and standard deviation `sd` (≥ 0).
    Normal { mean: f64, sd: f64 },
    /// Normal(`mean`, `sd`) restricted to [low, high] (sampled exactly by the inverse CDF).
    TruncatedNormal {
        mean: f64,
        sd: f64,
        low: f64,
        high: f64,
    },
    /// exp(N(`mu`, `sigma`)): `mu` and `sigma` are those of the logarithm (median e^mu).
    LogNormal { mu: f64, sigma: f64 },
    /// One of `values`, with probabilities proportional to `weights` (equal when empty).
    Choice { values: Vec<f64>, weights: Vec<f64> },
}

fn finite(name: &str, what: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::invalid(
            format!("{name}.{what}"),
            v,
            "a finite number",
        ))
    }
}

fn spread(name: &str, what: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(Error::invalid(
            format!("{name}.{what}"),
            v,
            "a finite spread >= 0 (a negative spread is meaningless)",
        ))
    }
}

impl Distribution {
    /// Build from a family name and its numbers, as Python and the CLI pass them:
    /// `uniform(low, high)`, `normal(mean, sd)`, `truncnormal(mean, sd, low, high)`,
    /// `lognormal(mu, sigma)`, `choice(v1, v2, …)` with optional `weights`. Validated.
    pub fn from_parts(name: &str, family: &str, args: &[f64], weights: &[f64]) -> Result<Self> {
        let want = |n: usize, what: &str| -> Result<()> {
            if args.len() == n {
                Ok(())
            } else {
                Err(Error::invalid(
                    format!("{name}.{family}"),
                    format!("{} numbers", args.len()),
                    format!("{n} numbers ({what})"),
                ))
            }
        };
        let d = match family {
            "uniform" => {
                want(2, "low, high")?;
                Distribution::Uniform {
                    low: args[0],
                    high: args[1],
                }
            }
            "normal" => {
                want(2, "mean, sd")?;
                Distribution::Normal {
                    mean: args[0],
                    sd: args[1],
                }
            }
            "truncnormal" => {
                want(4, "mean, sd, low, high")?;
                Distribution::TruncatedNormal {
                    mean: args[0],
                    sd: args[1],
                    low: args[2],
                    high: args[3],
                }
            }
            "lognormal" => {
                want(2, "mu, sigma of the logarithm")?;
                Distribution::LogNormal {
                    mu: args[0],
                    sigma: args[1],
                }
            }
            "choice" => Distribution::Choice {
                values: args.to_vec(),
                weights: weights.to_vec(),
            },
            _ => {
                return Err(Error::invalid(
                    format!("{name}.distribution"),
                    format!("{family:?}"),
                    "'uniform', 'normal', 'truncnormal', 'lognormal' or 'choice'",
                ))
            }
        };
        if family != "choice" && !weights.is_empty() {
            return Err(Error::invalid(
                format!("{name}.weights"),
                format!("{} weights", weights.len()),
                "weights only for 'choice'",
            ));
        }
        d.validate(name)?;
        Ok(d)
    }

    /// The numbers [`Distribution::from_parts`] takes (and the weights of a choice).
    pub fn parts(&self) -> (Vec<f64>, Vec<f64>) {
        match self {
            Distribution::Uniform { low, high } => (vec![*low, *high], vec![]),
            Distribution::Normal { mean, sd } => (vec![*mean, *sd], vec![]),
            Distribution::TruncatedNormal {
                mean,
                sd,
                low,
                high,
            } => (vec![*mean, *sd, *low, *high], vec![]),
            Distribution::LogNormal { mu, sigma } => (vec![*mu, *sigma], vec![]),
            Distribution::Choice { values, weights } => (values.clone(), weights.clone()),
        }
    }

    /// The family's name as the CLI and Python spell it.
    pub fn family(&self) -> &'static str {
        match self {
            Distribution::Uniform { .. } => "uniform",
            Distribution::Normal { .. } => "normal",
            Distribution::TruncatedNormal { .. } => "truncnormal",
            Distribution::LogNormal { .. } => "lognormal",
            Distribution::Choice { .. } => "choice",
        }
    }

    /// Check the distribution's own parameters; `name` is the swept parameter, used in the
    /// error (e.g. `plant.gain.sd`).
    pub fn validate(&self, name: &str) -> Result<()> {
        match self {
            Distribution::Uniform { low, high } => {
                finite(name, "low", *low)?;
                finite(name, "high", *high)?;
                if high < low {
                    return Err(Error::invalid(
                        format!("{name}.high"),
                        high,
                        format!(">= low = {low} (a negative spread is meaningless)"),
                    ));
                }
            }
            Distribution::Normal { mean, sd } => {
                finite(name, "mean", *mean)?;
                spread(name, "sd", *sd)?;
            }
            Distribution::TruncatedNormal {
                mean,
                sd,
                low,
                high,
            } => {
                finite(name, "mean", *mean)?;
                spread(name, "sd", *sd)?;
                finite(name, "low", *low)?;
                finite(name, "high", *high)?;
                if high <= low {
                    return Err(Error::invalid(
                        format!("{name}.high"),
                        high,
                        format!("> low = {low}"),
                    ));
                }
                if *sd == 0.0 && !(low..=high).contains(&mean) {
                    return Err(Error::invalid(
                        format!("{name}.mean"),
                        mean,
                        format!("within [{low}, {high}] when sd = 0"),
                    ));
                }
            }
            Distribution::LogNormal { mu, sigma } => {
                finite(name, "mu", *mu)?;
                spread(name, "sigma", *sigma)?;
                if mu + 8.0 * sigma > 700.0 {
                    return Err(Error::invalid(
                        format!("{name}.mu"),
                        mu,
                        "mu + 8 sigma <= 700 (beyond, draws overflow to infinity)",
                    ));
                }
            }
            Distribution::Choice { values, weights } => {
                if values.is_empty() || values.len() > MAX_CHOICES {
                    return Err(Error::invalid(
                        format!("{name}.values"),
                        format!("{} values", values.len()),
                        format!("1 to {MAX_CHOICES} values"),
                    ));
                }
                for v in values {
                    finite(name, "values", *v)?;
                }
                if !weights.is_empty() {
                    if weights.len() != values.len() {
                        return Err(Error::invalid(
                            format!("{name}.weights"),
                            format!("{} weights", weights.len()),
                            format!("one weight per value ({})", values.len()),
                        ));
                    }
                    let mut total = 0.0;
                    for w in weights {
                        spread(name, "weights", *w)?;
                        total += w;
                    }
                    if !(total > 0.0 && total.is_finite()) {
                        return Err(Error::invalid(
                            format!("{name}.weights"),
                            total,
                            "a finite positive sum",
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The value at the uniform number `u` ∈ (0, 1) (the inverse CDF at `u`).
    pub fn quantile(&self, u: f64) -> f64 {
        match self {
            Distribution::Uniform { low, high } => low + (high - low) * u,
            Distribution::Normal { mean, sd } => mean + sd * normal_quantile(u),
            Distribution::TruncatedNormal {
                mean,
                sd,
                low,
                high,
            } => {
                if *sd == 0.0 {
                    return *mean;
                }
                let x = truncated_standard_quantile((low - mean) / sd, (high - mean) / sd, u);
                (mean + sd * x).clamp(*low, *high)
            }
            Distribution::LogNormal { mu, sigma } => libm::exp(mu + sigma * normal_quantile(u)),
            Distribution::Choice { values, weights } => {
                let n = values.len();
                let k = if weights.is_empty() {
                    ((u * n as f64) as usize).min(n - 1)
                } else {
                    let total: f64 = weights.iter().sum();
                    let target = u * total;
                    let mut acc = 0.0;
                    let mut pick = n - 1;
                    for (k, w) in weights.iter().enumerate() {
                        acc += w;
                        if target < acc {
                            pick = k;
                            break;
                        }
                    }
                    pick
                };
                values[k]
            }
        }
    }
}

/// Φ(x), the standard normal CDF, through `erfc` (accurate in both tails).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x * std::f64::consts::FRAC_1_SQRT_2)
}

/// Φ⁻¹(p) for p ∈ (0, 1): P. J. Acklam's rational approximation (relative error
/// < 1.2·10⁻⁹) refined by one Halley step on Φ, which brings it to double precision.
/// The lower half is computed directly and the upper half by symmetry (1 − p is exact for
/// p ≥ ½), so both tails keep their relative accuracy.
pub fn normal_quantile(p: f64) -> f64 {
    if p.is_nan() || p <= 0.0 {
        return if p == 0.0 {
            f64::NEG_INFINITY
        } else {
            f64::NAN
        };
    }
    if p >= 1.0 {
        return if p == 1.0 { f64::INFINITY } else { f64::NAN };
    }
    if p > 0.5 {
        return -normal_quantile(1.0 - p);
    }
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let x = if p < 0.024_25 {
        let q = libm::sqrt(-2.0 * libm::log(p));
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    // Halley's step on f(x) = Φ(x) − p.
    let e = normal_cdf(x) - p;
    let u = e * libm::sqrt(2.0 * std::f64::consts::PI) * libm::exp(0.5 * x * x);
    x - u / (1.0 + 0.5 * x * u)
}

/// The standard normal restricted to [a, b] at the uniform number u. Worked in the lower
/// tail (reflecting when the interval lies above 0) so that Φ keeps its relative accuracy.
fn truncated_standard_quantile(a: f64, b: f64, u: f64) -> f64 {
    if a > 0.0 {
        return -truncated_standard_quantile(-b, -a, 1.0 - u);
    }
    let (pa, pb) = (normal_cdf(a), normal_cdf(b));
    let x = normal_quantile(pa + u * (pb - pa));
    if x.is_finite() {
        x.clamp(a, b)
    } else {
        // Both ends so far out that Φ underflows: the mass sits at the end nearer 0.
        if b.abs() < a.abs() {
            b
        } else {
            a
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_known_values() {
        // Φ⁻¹(0.975) = 1.959963984540054 (tables); Φ⁻¹(0.5) = 0.
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-14);
        assert_eq!(normal_quantile(0.5), 0.0);
        assert!((normal_quantile(1e-10) + 6.361_340_902_404_056).abs() < 1e-12);
    }

    #[test]
    fn quantile_inverts_cdf() {
        for k in 1..2000 {
            let p = k as f64 / 2000.0;
            let x = normal_quantile(p);
            let back = normal_cdf(x);
            assert!((back - p).abs() <= 3e-15 * p, "p = {p}: {back}");
        }
    }

    #[test]
    fn truncated_stays_inside() {
        let d = Distribution::TruncatedNormal {
            mean: 0.0,
            sd: 1.0,
            low: 9.0,
            high: 10.0,
        };
        for k in 1..100 {
            let x = d.quantile(k as f64 / 100.0);
            assert!((9.0..=10.0).contains(&x));
        }
    }
}
