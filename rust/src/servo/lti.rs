//! Continuous linear time-invariant models: transfer functions, their well-scaled
//! state-space realisation, and exact discretisation (zero-order hold through the matrix
//! exponential; first-order hold and Tustin as options).
//!
//! The paper's motor (Table 3) has coefficients spanning ten orders of magnitude
//! (1.421·10⁻⁹ … 5.909). Its companion matrix has entries up to 2.6·10⁶ next to ones, so
//! every realisation here is *balanced*: a diagonal similarity by powers of two (exact in
//! floating point, the LAPACK `dgebal` scaling) makes row and column norms comparable
//! before any matrix exponential is taken.

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::{Error, Result};

/// How a continuous model is turned into a discrete one over a step h.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Discretisation {
    /// Zero-order hold: the input is held over each step (exact for a held input).
    Zoh,
    /// First-order hold: the input is linear between samples (exact for a piecewise-linear
    /// input, such as a reference interpolated linearly between its samples).
    Foh,
    /// Tustin (bilinear, trapezoidal rule): an approximation, A-stable.
    Tustin,
}

impl Discretisation {
    /// Parse `"zoh"`, `"foh"` or `"tustin"` (also `"bilinear"`).
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "zoh" => Ok(Self::Zoh),
            "foh" => Ok(Self::Foh),
            "tustin" | "bilinear" => Ok(Self::Tustin),
            _ => Err(Error::invalid(
                "discretisation",
                format!("{name:?}"),
                "\"zoh\", \"foh\" or \"tustin\"",
            )),
        }
    }
    /// The name [`Self::from_name`] accepts.
    pub fn name(self) -> &'static str {
        match self {
            Self::Zoh => "zoh",
            Self::Foh => "foh",
            Self::Tustin => "tustin",
        }
    }
}

/// A SISO transfer function N(s)/D(s), coefficients in descending powers of s.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    num: Vec<f64>,
    den: Vec<f64>,
}

fn check_poly(name: &str, p: &[f64]) -> Result<()> {
    if p.is_empty() {
        return Err(Error::invalid(
            name,
            "[]",
            "at least one coefficient (descending powers of s)",
        ));
    }
    if p.len() > MAX_ORDER + 1 {
        return Err(Error::invalid(
            name,
            format!("{} coefficients", p.len()),
            format!(
                "at most {} coefficients (order <= {MAX_ORDER})",
                MAX_ORDER + 1
            ),
        ));
    }
    for (k, &c) in p.iter().enumerate() {
        if !c.is_finite() {
            return Err(Error::invalid(format!("{name}[{k}]"), c, "a finite number"));
        }
    }
    if p[0] == 0.0 && p.len() > 1 {
        return Err(Error::invalid(
            format!("{name}[0]"),
            p[0],
            "a non-zero leading coefficient (drop leading zeros)",
        ));
    }
    Ok(())
}

/// Largest model order prp3 realises (plant states; the closed loop adds two).
pub const MAX_ORDER: usize = 8;

impl TransferFunction {
    /// N(s)/D(s) from coefficients in descending powers. Rejects non-finite coefficients,
    /// zero leading coefficients, a zero denominator and improper models (deg N > deg D).
    pub fn new(num: Vec<f64>, den: Vec<f64>) -> Result<Self> {
        check_poly("num", &num)?;
        check_poly("den", &den)?;
        if den.len() == 1 && den[0] == 0.0 {
            return Err(Error::invalid("den", "[0]", "a non-zero denominator"));
        }
        if num.len() > den.len() {
            return Err(Error::invalid(
                "num",
                format!("degree {}", num.len() - 1),
                format!(
                    "degree <= {} (the denominator's): an improper transfer function has no state-space realisation",
                    den.len() - 1
                ),
            ));
        }
        Ok(TransferFunction { num, den })
    }
    /// Numerator coefficients, descending powers.
    pub fn num(&self) -> &[f64] {
        &self.num
    }
    /// Denominator coefficients, descending powers.
    pub fn den(&self) -> &[f64] {
        &self.den
    }
    /// Relative degree deg D − deg N (0 for a zero numerator of degree 0 is reported as
    /// the order of D).
    pub fn relative_degree(&self) -> usize {
        if self.num.iter().all(|&c| c == 0.0) {
            return self.den.len() - 1;
        }
        self.den.len() - self.num.len()
    }
    /// N(s)/D(s) at a complex frequency s.
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        let horner = |p: &[f64]| {
            p.iter().fold(Complex::new(0.0, 0.0), |acc, &c| {
                acc * s + Complex::new(c, 0.0)
            })
        };
        horner(&self.num) / horner(&self.den)
    }
}

/// A continuous SISO state-space model x' = A x + B u, y = C x + D u.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// n×n dynamics.
    pub a: DMatrix<f64>,
    /// n input column.
    pub b: DVector<f64>,
    /// n output row (stored as a column vector).
    pub c: DVector<f64>,
    /// Feedthrough.
    pub d: f64,
}

impl StateSpace {
    /// A model from row-major A (n·n), B (n) and C (n); D = 0 unless given.
    pub fn new(a: &[f64], b: &[f64], c: &[f64], d: f64) -> Result<Self> {
        let n = b.len();
        if n == 0 || n > MAX_ORDER {
            return Err(Error::invalid(
                "b",
                format!("{n} states"),
                format!("1 to {MAX_ORDER} states"),
            ));
        }
        if a.len() != n * n {
            return Err(Error::invalid(
                "a",
                format!("{} entries", a.len()),
                format!("{} entries (n×n row-major, n = len(b) = {n})", n * n),
            ));
        }
        if c.len() != n {
            return Err(Error::invalid(
                "c",
                format!("{} entries", c.len()),
                format!("{n} entries (n = len(b))"),
            ));
        }
        for (name, v) in [("a", a), ("b", b), ("c", c)] {
            for (k, &x) in v.iter().enumerate() {
                if !x.is_finite() {
                    return Err(Error::invalid(format!("{name}[{k}]"), x, "a finite number"));
                }
            }
        }
        crate::error::finite("d", d)?;
        Ok(StateSpace {
            a: DMatrix::from_row_slice(n, n, a),
            b: DVector::from_column_slice(b),
            c: DVector::from_column_slice(c),
            d,
        })
    }

    /// The controllable canonical realisation of `tf` (the form of scipy's `tf2ss`),
    /// balanced.
    pub fn from_tf(tf: &TransferFunction) -> Result<Self> {
        let lead = tf.den[0];
        let den: Vec<f64> = tf.den.iter().map(|c| c / lead).collect();
        let n = den.len() - 1;
        if n == 0 {
            return Err(Error::invalid(
                "den",
                "degree 0",
                "degree >= 1 (a static gain has no states)",
            ));
        }
        // Pad the numerator to n + 1 coefficients and split off the feedthrough.
        let mut num = vec![0.0; n + 1 - tf.num.len()];
        num.extend(tf.num.iter().map(|c| c / lead));
        let d = num[0];
        let mut a = DMatrix::zeros(n, n);
        for j in 0..n {
            a[(0, j)] = -den[j + 1];
        }
        for i in 1..n {
            a[(i, i - 1)] = 1.0;
        }
        let mut b = DVector::zeros(n);
        b[0] = 1.0;
        let c = DVector::from_iterator(n, (0..n).map(|j| num[j + 1] - d * den[j + 1]));
        let mut ss = StateSpace { a, b, c, d };
        ss.balance();
        Ok(ss)
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.b.len()
    }

    /// Balance in place: a diagonal similarity by powers of two (exact), returned as the
    /// scaling d with x_new = diag(d)⁻¹ x_old.
    pub fn balance(&mut self) -> DVector<f64> {
        let d = balance_in_place(&mut self.a);
        for i in 0..self.order() {
            self.b[i] /= d[i];
            self.c[i] *= d[i];
        }
        d
    }

    /// C (sI − A)⁻¹ B + D at a complex frequency s.
    pub fn eval(&self, s: Complex<f64>) -> Option<Complex<f64>> {
        let n = self.order();
        let m = DMatrix::from_fn(n, n, |i, j| {
            let a = Complex::new(-self.a[(i, j)], 0.0);
            if i == j {
                a + s
            } else {
                a
            }
        });
        let b = self.b.map(|x| Complex::new(x, 0.0));
        let x = m.lu().solve(&b)?;
        let y = (0..n).fold(Complex::new(self.d, 0.0), |acc, i| acc + x[i] * self.c[i]);
        Some(y)
    }
}

/// Balance a square matrix in place (Parlett–Reinsch, radix 2, as LAPACK `dgebal` without
/// permutation) and return the diagonal d of the similarity: A_new = D⁻¹ A_old D.
pub fn balance_in_place(a: &mut DMatrix<f64>) -> DVector<f64> {
    let n = a.nrows();
    let mut d = DVector::from_element(n, 1.0);
    for _sweep in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / 2.0;
            while c < g && f < 1e150 {
                f *= 2.0;
                c *= 4.0;
                g /= 2.0;
            }
            g = r * 2.0;
            while c >= g && f > 1e-150 {
                f /= 2.0;
                c /= 4.0;
                g *= 2.0;
            }
            if (c + r) / f < 0.95 * s {
                converged = false;
                d[i] *= f;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    d
}

/// e^M, computed on the balanced matrix (Padé scaling and squaring of nalgebra) and
/// scaled back: e^M = D e^(D⁻¹ M D) D⁻¹.
pub fn expm(m: &DMatrix<f64>) -> DMatrix<f64> {
    let mut b = m.clone();
    let d = balance_in_place(&mut b);
    let mut e = b.exp();
    let n = m.nrows();
    for i in 0..n {
        for j in 0..n {
            e[(i, j)] *= d[i] / d[j];
        }
    }
    e
}

/// A discretised model: x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1}.
///
/// ZOH has Γ₁ = 0; FOH (input linear between samples) and Tustin use both. With a held
/// input (u_{k+1} = u_k) the step is x_{k+1} = Φ x_k + (Γ₀ + Γ₁) u_k.
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete {
    /// State transition e^(A h) (or its Tustin approximation).
    pub phi: DMatrix<f64>,
    /// Weight of the input at the start of the step (n × m).
    pub gamma0: DMatrix<f64>,
    /// Weight of the input at the end of the step (n × m).
    pub gamma1: DMatrix<f64>,
}

/// Discretise x' = A x + B u (B n×m) over the step `h` s.
///
/// ZOH: Φ = e^(Ah), Γ₀ = ∫₀ʰ e^(Aσ) dσ B, from one exponential of [[A, B], [0, 0]]·h.
/// FOH: from e^([[A, B, 0], [0, 0, I], [0, 0, 0]]·h) = [[Φ, M₀, M₁], …]:
/// x_{k+1} = Φ x_k + (M₀ − M₁) u_k + M₁ u_{k+1}, exact when u is linear over the step.
/// Tustin: Φ = (I − Ah/2)⁻¹(I + Ah/2), Γ₀ = Γ₁ = (I − Ah/2)⁻¹ B h/2.
pub fn discretise(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    h: f64,
    method: Discretisation,
) -> Result<Discrete> {
    crate::error::positive("step", h, "s")?;
    let n = a.nrows();
    let m = b.ncols();
    match method {
        Discretisation::Zoh => {
            let mut big = DMatrix::zeros(n + m, n + m);
            big.view_mut((0, 0), (n, n)).copy_from(&(a * h));
            big.view_mut((0, n), (n, m)).copy_from(&(b * h));
            let e = expm(&big);
            check_finite(&e)?;
            Ok(Discrete {
                phi: e.view((0, 0), (n, n)).into_owned(),
                gamma0: e.view((0, n), (n, m)).into_owned(),
                gamma1: DMatrix::zeros(n, m),
            })
        }
        Discretisation::Foh => {
            let mut big = DMatrix::zeros(n + 2 * m, n + 2 * m);
            big.view_mut((0, 0), (n, n)).copy_from(&(a * h));
            big.view_mut((0, n), (n, m)).copy_from(&(b * h));
            for k in 0..m {
                big[(n + k, n + m + k)] = 1.0;
            }
            let e = expm(&big);
            check_finite(&e)?;
            let m0 = e.view((0, n), (n, m)).into_owned();
            let m1 = e.view((0, n + m), (n, m)).into_owned();
            Ok(Discrete {
                phi: e.view((0, 0), (n, n)).into_owned(),
                gamma0: &m0 - &m1,
                gamma1: m1,
            })
        }
        Discretisation::Tustin => {
            let eye = DMatrix::<f64>::identity(n, n);
            let ima = &eye - a * (h / 2.0);
            let lu = ima.lu();
            let phi = lu.solve(&(&eye + a * (h / 2.0))).ok_or_else(|| {
                Error::invalid(
                    "step",
                    h,
                    "a step for which I − A·h/2 is invertible (Tustin)",
                )
            })?;
            let g = lu.solve(&(b * (h / 2.0))).ok_or_else(|| {
                Error::invalid("step", h, "a step for which I − A·h/2 is invertible")
            })?;
            check_finite(&phi)?;
            Ok(Discrete {
                phi,
                gamma0: g.clone(),
                gamma1: g,
            })
        }
    }
}

/// [`discretise`] for a caller's row-major `a` (n × n) and `b` (n × m), checked: n from 1
/// to 64, m ≥ 1, finite entries; errors name `a`, `b`, `dt` and `method`.
pub fn discretise_rows(
    a: &[f64],
    b: &[f64],
    (n, m): (usize, usize),
    dt: f64,
    method: &str,
) -> Result<Discrete> {
    if n == 0 || n > 64 || a.len() != n * n {
        return Err(Error::invalid(
            "a",
            format!("{} entries for {n} rows", a.len()),
            "a square n x n matrix, 1 <= n <= 64",
        ));
    }
    if m == 0 || b.len() != n * m {
        return Err(Error::invalid(
            "b",
            format!("{} entries", b.len()),
            format!("an n x m matrix with n = {n} rows and m >= 1"),
        ));
    }
    for (name, v) in [("a", a), ("b", b)] {
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(Error::invalid(
                format!("{name}[{k}]"),
                v[k],
                "a finite number",
            ));
        }
    }
    let method = Discretisation::from_name(method)
        .map_err(|e| e.renamed(&[("discretisation", "method")]))?;
    let am = DMatrix::from_row_slice(n, n, a);
    let bm = DMatrix::from_row_slice(n, m, b);
    discretise(&am, &bm, dt, method).map_err(|e| e.renamed(&[("step", "dt")]))
}

fn check_finite(m: &DMatrix<f64>) -> Result<()> {
    if m.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(
            "step",
            "too large",
            "a step for which e^(A·h) is finite",
        ))
    }
}

/// Eigenvalues of a real square matrix, or `None` when the Schur iteration fails.
pub fn eigenvalues(m: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    let mut b = m.clone();
    balance_in_place(&mut b);
    // A tight tolerance first; the QR iteration can stall on it when the eigenvalues
    // cluster (a sampled loop's one-step map at a very small step is I + O(h)), so looser
    // ones follow, each still far below what a stability verdict needs.
    for eps in [1e-15, 1e-13, 1e-11] {
        if let Some(schur) = nalgebra::linalg::Schur::try_new(b.clone(), eps, 10_000) {
            return Some(schur.complex_eigenvalues().iter().copied().collect());
        }
    }
    None
}

/// Largest modulus of the eigenvalues (∞ when they cannot be computed).
pub fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    eigenvalues(m)
        .map(|ev| ev.iter().map(|z| z.norm()).fold(0.0, f64::max))
        .unwrap_or(f64::INFINITY)
}

/// Largest real part of the eigenvalues (∞ when they cannot be computed).
pub fn spectral_abscissa(m: &DMatrix<f64>) -> f64 {
    eigenvalues(m)
        .map(|ev| ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max))
        .unwrap_or(f64::INFINITY)
}
