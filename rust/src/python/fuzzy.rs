//! Bindings of the fuzzy engine: `_core.Fis` and `_core.Surface`.

use numpy::{PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use super::arrays::{matrix, slice1};
use super::errors::{run, SignalCheck};
use crate::error::sample_count;
use crate::fuzzy::fisfile::{self, defuzz_name};
use crate::fuzzy::{
    Aggregation, AndMethod, Defuzz, Fis, FisSpec, Implication, Interpolation, Kind, Mf, OrMethod,
    OutOfRange, Resolution, Rule, Surface, Term, Variable,
};
use crate::paper::fuzzy::Variant;
use crate::Error;

type Arr2<'py> = Bound<'py, PyArray2<f64>>;
/// (name, (lo, hi), [(set, type, params)])
type VarTuple = (String, (f64, f64), Vec<(String, String, Vec<f64>)>);
/// (antecedent, consequent, weight, and)
type RuleTuple = (Vec<i32>, Vec<i32>, f64, bool);

fn bad(name: &str, v: &str, allowed: &str) -> Error {
    Error::invalid(name, format!("{v:?}"), allowed)
}

fn parse_resolution(v: &str) -> crate::Result<Resolution> {
    if v == "exact" {
        return Ok(Resolution::Exact);
    }
    v.parse::<usize>().map(Resolution::Points).map_err(|_| {
        bad(
            "resolution",
            v,
            "\"exact\" or a number of output points (2 to 1000000)",
        )
    })
}

fn resolution_name(r: Resolution) -> String {
    match r {
        Resolution::Exact => "exact".into(),
        Resolution::Points(n) => n.to_string(),
    }
}

fn to_var(v: VarTuple, what: &str) -> crate::Result<Variable> {
    let (name, (lo, hi), terms) = v;
    let mut out = Vec::with_capacity(terms.len());
    for (t, ty, p) in terms {
        let mf = Mf::from_params(&ty, &p, &format!("{what} {name} set {t}"))?;
        out.push(Term { name: t, mf });
    }
    Ok(Variable {
        name,
        range: [lo, hi],
        terms: out,
    })
}

fn from_var(v: &Variable) -> VarTuple {
    (
        v.name.clone(),
        (v.range[0], v.range[1]),
        v.terms
            .iter()
            .map(|t| (t.name.clone(), t.mf.type_name().to_string(), t.mf.params()))
            .collect(),
    )
}

/// A validated fuzzy inference system (see `prp3.fuzzy.Fis`).
#[pyclass(name = "Fis", module = "prp3._core", frozen)]
#[derive(Clone)]
pub struct PyFis {
    pub inner: Fis,
}

#[pymethods]
impl PyFis {
    /// Build from plain parts; every string is MATLAB's method name.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn build(
        py: Python<'_>,
        name: String,
        kind: String,
        methods: (String, String, String, String, String),
        resolution: String,
        out_of_range: String,
        inputs: Vec<VarTuple>,
        outputs: Vec<VarTuple>,
        rules: Vec<RuleTuple>,
    ) -> PyResult<Self> {
        run(py, move || {
            let kind = match kind.as_str() {
                "mamdani" => Kind::Mamdani,
                "sugeno" => Kind::Sugeno,
                k => return Err(bad("kind", k, "\"mamdani\" or \"sugeno\"")),
            };
            let (and_m, or_m, imp, agg, dz) = methods;
            let mut spec = match kind {
                Kind::Mamdani => FisSpec::mamdani(name, vec![], vec![], vec![]),
                Kind::Sugeno => FisSpec::sugeno(name, vec![], vec![], vec![]),
            };
            spec.and_method = match and_m.as_str() {
                "min" => AndMethod::Min,
                "prod" => AndMethod::Prod,
                v => return Err(bad("and_method", v, "\"min\" or \"prod\"")),
            };
            spec.or_method = match or_m.as_str() {
                "max" => OrMethod::Max,
                "probor" => OrMethod::ProbOr,
                v => return Err(bad("or_method", v, "\"max\" or \"probor\"")),
            };
            spec.implication = match imp.as_str() {
                "min" => Implication::Min,
                "prod" => Implication::Prod,
                v => return Err(bad("implication", v, "\"min\" or \"prod\"")),
            };
            spec.aggregation = match agg.as_str() {
                "max" => Aggregation::Max,
                "sum" => Aggregation::Sum,
                "probor" => Aggregation::ProbOr,
                v => return Err(bad("aggregation", v, "\"max\", \"sum\" or \"probor\"")),
            };
            spec.defuzz = match dz.as_str() {
                "centroid" => Defuzz::Centroid,
                "bisector" => Defuzz::Bisector,
                "mom" => Defuzz::Mom,
                "som" => Defuzz::Som,
                "lom" => Defuzz::Lom,
                "wtaver" => Defuzz::WtAver,
                "wtsum" => Defuzz::WtSum,
                v => {
                    return Err(bad(
                        "defuzz",
                        v,
                        "centroid, bisector, mom, som, lom (Mamdani) or wtaver, wtsum (Sugeno)",
                    ))
                }
            };
            spec.resolution = parse_resolution(&resolution)?;
            spec.out_of_range = match out_of_range.as_str() {
                "saturate" => OutOfRange::Saturate,
                "raw" => OutOfRange::Raw,
                v => return Err(bad("out_of_range", v, "\"saturate\" or \"raw\"")),
            };
            for v in inputs {
                spec.inputs.push(to_var(v, "input")?);
            }
            for v in outputs {
                spec.outputs.push(to_var(v, "output")?);
            }
            spec.rules = rules
                .into_iter()
                .map(|(antecedent, consequent, weight, and)| Rule {
                    antecedent,
                    consequent,
                    weight,
                    and,
                })
                .collect();
            Fis::new(spec)
        })
        .map(|inner| PyFis { inner })
    }

    /// The paper's system; `variant` is "printed" or "corrected".
    #[staticmethod]
    fn paper(py: Python<'_>, variant: &str) -> PyResult<Self> {
        let v = run(py, || Variant::from_name(variant))?;
        run(py, || crate::paper::fuzzy::fis(v)).map(|inner| PyFis { inner })
    }

    /// Parse MATLAB `.fis` text.
    #[staticmethod]
    fn from_fis_text(py: Python<'_>, text: String) -> PyResult<Self> {
        run(py, move || fisfile::read(&text)).map(|inner| PyFis { inner })
    }

    /// MATLAB `.fis` text.
    fn to_fis_text(&self) -> String {
        fisfile::write(&self.inner)
    }

    /// Parse IEC 61131-7 FCL text.
    #[staticmethod]
    fn from_fcl_text(py: Python<'_>, text: String) -> PyResult<Self> {
        run(py, move || crate::fuzzy::fcl::read(&text)).map(|inner| PyFis { inner })
    }

    /// IEC 61131-7 FCL text.
    fn to_fcl_text(&self, py: Python<'_>) -> PyResult<String> {
        let fis = &self.inner;
        run(py, || crate::fuzzy::fcl::write(fis))
    }

    /// (name, kind, (and, or, imp, agg, defuzz), resolution, out_of_range, inputs,
    /// outputs, rules) — the arguments of `build`.
    #[allow(clippy::type_complexity)]
    fn parts(
        &self,
    ) -> (
        String,
        String,
        (String, String, String, String, String),
        String,
        String,
        Vec<VarTuple>,
        Vec<VarTuple>,
        Vec<RuleTuple>,
    ) {
        let s = self.inner.spec();
        (
            s.name.clone(),
            match s.kind {
                Kind::Mamdani => "mamdani",
                Kind::Sugeno => "sugeno",
            }
            .into(),
            (
                match s.and_method {
                    AndMethod::Min => "min",
                    AndMethod::Prod => "prod",
                }
                .into(),
                match s.or_method {
                    OrMethod::Max => "max",
                    OrMethod::ProbOr => "probor",
                }
                .into(),
                match s.implication {
                    Implication::Min => "min",
                    Implication::Prod => "prod",
                }
                .into(),
                match s.aggregation {
                    Aggregation::Max => "max",
                    Aggregation::Sum => "sum",
                    Aggregation::ProbOr => "probor",
                }
                .into(),
                defuzz_name(s.defuzz).into(),
            ),
            resolution_name(s.resolution),
            match s.out_of_range {
                OutOfRange::Saturate => "saturate",
                OutOfRange::Raw => "raw",
            }
            .into(),
            s.inputs.iter().map(from_var).collect(),
            s.outputs.iter().map(from_var).collect(),
            s.rules
                .iter()
                .map(|r| (r.antecedent.clone(), r.consequent.clone(), r.weight, r.and))
                .collect(),
        )
    }

    #[getter]
    fn n_inputs(&self) -> usize {
        self.inner.n_inputs()
    }
    #[getter]
    fn n_outputs(&self) -> usize {
        self.inner.n_outputs()
    }

    /// Evaluate row-major `inputs` (N·n_inputs values) into an (N, n_outputs) array.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        inputs: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Arr2<'py>> {
        let x = slice1(&inputs, "inputs")?;
        let fis = &self.inner;
        let (ni, no) = (fis.n_inputs(), fis.n_outputs());
        let check = SignalCheck::new();
        let out = run(py, || {
            let n = sample_count("inputs", x.len() / ni.max(1))?;
            let mut out = vec![0.0; n * no];
            fis.evaluate_batch(x, &mut out, &check)?;
            Ok(out)
        })?;
        matrix(py, out, no)
    }

    /// Memberships of the sets of input (`output=False`) or output `index` at `x`:
    /// an (n_sets, N) array.
    fn membership<'py>(
        &self,
        py: Python<'py>,
        output: bool,
        index: usize,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Arr2<'py>> {
        let x = slice1(&x, "x")?;
        let s = self.inner.spec();
        let vars = if output { &s.outputs } else { &s.inputs };
        let (out, n) = run(py, || {
            let v = vars.get(index).ok_or_else(|| {
                Error::invalid(
                    "index",
                    index,
                    format!("0 to {}", vars.len().saturating_sub(1)),
                )
            })?;
            let n = sample_count("x", x.len())?;
            let mut out = Vec::with_capacity(v.terms.len() * n);
            for t in &v.terms {
                out.extend(x.iter().map(|&xi| t.mf.eval(xi)));
            }
            Ok((out, n))
        })?;
        matrix(py, out, n)
    }

    /// A copy with another resolution ("exact" or a point count) and out-of-range policy.
    fn with_options(&self, py: Python<'_>, resolution: &str, out_of_range: &str) -> PyResult<Self> {
        let r = run(py, || parse_resolution(resolution))?;
        let o = match out_of_range {
            "saturate" => OutOfRange::Saturate,
            "raw" => OutOfRange::Raw,
            v => {
                return Err(super::errors::to_py(
                    py,
                    bad("out_of_range", v, "\"saturate\" or \"raw\""),
                ))
            }
        };
        let fis = self.inner.clone();
        run(py, move || {
            let mut spec = fis.spec().clone();
            spec.resolution = r;
            spec.out_of_range = o;
            Fis::new(spec)
        })
        .map(|inner| PyFis { inner })
    }

    /// Tabulate a two-input system on an nx × ny grid.
    fn surface(&self, py: Python<'_>, nx: usize, ny: usize, method: &str) -> PyResult<PySurface> {
        let m = run(py, || Interpolation::from_name(method))?;
        let fis = &self.inner;
        let check = SignalCheck::new();
        run(py, || Surface::from_fis(fis, nx, ny, m, &check)).map(|inner| PySurface { inner })
    }

    fn __getnewargs__(&self) -> (String,) {
        (fisfile::write(&self.inner),)
    }

    #[new]
    fn new(py: Python<'_>, text: String) -> PyResult<Self> {
        Self::from_fis_text(py, text)
    }
}

/// A precomputed lookup surface (see `prp3.fuzzy.Surface`).
#[pyclass(name = "Surface", module = "prp3._core", frozen)]
#[derive(Clone)]
pub struct PySurface {
    pub inner: Surface,
}

#[pymethods]
impl PySurface {
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        x_range: (f64, f64),
        y_range: (f64, f64),
        nx: usize,
        ny: usize,
        n_outputs: usize,
        method: &str,
        values: Vec<f64>,
        max_error: Vec<f64>,
    ) -> PyResult<Self> {
        let m = run(py, || Interpolation::from_name(method))?;
        run(py, move || {
            Surface::from_parts(
                [x_range.0, x_range.1],
                [y_range.0, y_range.1],
                nx,
                ny,
                n_outputs,
                m,
                values,
                max_error,
            )
        })
        .map(|inner| PySurface { inner })
    }

    /// Interpolate at row-major (x, y) pairs: an (N, n_outputs) array.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        inputs: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Arr2<'py>> {
        let x = slice1(&inputs, "inputs")?;
        let s = &self.inner;
        let no = s.shape().2;
        let out = run(py, || {
            let n = sample_count("inputs", x.len() / 2)?;
            // Split into x and y (checking them) for the vectorised batch lookup.
            let (mut xs, mut ys) = (Vec::with_capacity(n), Vec::with_capacity(n));
            for p in x.chunks_exact(2) {
                if !(p[0].is_finite() && p[1].is_finite()) {
                    return Err(Error::invalid(
                        "inputs",
                        format!("({}, {})", p[0], p[1]),
                        "finite numbers",
                    ));
                }
                xs.push(p[0]);
                ys.push(p[1]);
            }
            let mut out = vec![0.0; n * no];
            s.eval_batch(&xs, &ys, &mut out)?;
            Ok(out)
        })?;
        matrix(py, out, no)
    }

    #[getter]
    fn max_error(&self) -> Vec<f64> {
        self.inner.max_error().to_vec()
    }
    #[getter]
    fn shape(&self) -> (usize, usize, usize) {
        self.inner.shape()
    }
    #[getter]
    fn x_range(&self) -> (f64, f64) {
        let r = self.inner.x_range();
        (r[0], r[1])
    }
    #[getter]
    fn y_range(&self) -> (f64, f64) {
        let r = self.inner.y_range();
        (r[0], r[1])
    }
    #[getter]
    fn method(&self) -> &'static str {
        self.inner.method().name()
    }
    /// Node values, row-major over (y, x, output).
    #[getter]
    fn values(&self) -> Vec<f64> {
        self.inner.values().to_vec()
    }
    #[allow(clippy::type_complexity)]
    fn __getnewargs__(
        &self,
    ) -> (
        (f64, f64),
        (f64, f64),
        usize,
        usize,
        usize,
        &'static str,
        Vec<f64>,
        Vec<f64>,
    ) {
        let s = &self.inner;
        let (nx, ny, no) = s.shape();
        let (x, y) = (s.x_range(), s.y_range());
        (
            (x[0], x[1]),
            (y[0], y[1]),
            nx,
            ny,
            no,
            s.method().name(),
            s.values().to_vec(),
            s.max_error().to_vec(),
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFis>()?;
    m.add_class::<PySurface>()?;
    m.add("DEFAULT_SURFACE_SIDE", crate::fuzzy::DEFAULT_SURFACE_SIDE)?;
    Ok(())
}
