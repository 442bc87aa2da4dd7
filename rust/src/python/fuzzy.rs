//! Bindings of the fuzzy engine: `_core.Fis` and `_core.Surface`.

use numpy::{PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use super::arrays::{matrix, slice1};
use super::errors::{run, SignalCheck};
use crate::error::sample_count;
use crate::fuzzy::cache::{Cache, Errors};
use crate::fuzzy::fisfile;
use crate::fuzzy::text::{Dialect, Format, ReadOptions};
use crate::fuzzy::{
    Aggregation, AndMethod, Defuzz, Fis, FisSpec, Implication, Interpolation, Kind, MethodNames,
    Mf, NoRuleFired, OrMethod, OutOfRange, Resolution, Rule, Surface, Term, Variable,
};
use crate::paper::fuzzy::Variant;
use crate::Error;

type Arr2<'py> = Bound<'py, PyArray2<f64>>;
/// (name, (lo, hi), [(set, type, params)])
type VarTuple = (String, (f64, f64), Vec<(String, String, Vec<f64>)>);
/// (antecedent, consequent, weight, and)
type RuleTuple = (Vec<i32>, Vec<i32>, f64, bool);
/// (and, or, implication, aggregation, defuzz)
type Methods = (String, String, String, String, String);
/// The arguments of `build`, as `parts` returns them.
type Parts = (
    String,
    String,
    Methods,
    String,
    String,
    String,
    Vec<String>,
    Vec<VarTuple>,
    Vec<VarTuple>,
    Vec<RuleTuple>,
);

fn bad(name: &str, v: &str, allowed: &str) -> Error {
    Error::invalid(name, format!("{v:?}"), allowed)
}

fn method<T: MethodNames>(name: &str, v: &str) -> crate::Result<T> {
    T::from_name(v).ok_or_else(|| bad(name, v, &T::names()))
}

/// `resolution` ("exact" or a count) and `sampling` ("points": MATLAB's, "midpoint":
/// fuzzylite's).
fn parse_resolution(v: &str, sampling: &str) -> crate::Result<Resolution> {
    let n = match v {
        "exact" => return Ok(Resolution::Exact),
        v => v.parse::<usize>().map_err(|_| {
            bad(
                "resolution",
                v,
                "\"exact\" or a number of output points (2 to 1000000)",
            )
        })?,
    };
    match sampling {
        "points" => Ok(Resolution::Points(n)),
        "midpoint" => Ok(Resolution::Midpoints(n)),
        s => Err(bad(
            "sampling",
            s,
            "\"points\" (MATLAB) or \"midpoint\" (fuzzylite)",
        )),
    }
}

fn resolution_parts(r: Resolution) -> (String, String) {
    match r {
        Resolution::Exact => ("exact".into(), "points".into()),
        Resolution::Points(n) => (n.to_string(), "points".into()),
        Resolution::Midpoints(n) => (n.to_string(), "midpoint".into()),
    }
}

fn parse_out_of_range(v: &str) -> crate::Result<OutOfRange> {
    match v {
        "saturate" => Ok(OutOfRange::Saturate),
        "raw" => Ok(OutOfRange::Raw),
        v => Err(bad("out_of_range", v, "\"saturate\" or \"raw\"")),
    }
}

fn out_of_range_name(o: OutOfRange) -> String {
    match o {
        OutOfRange::Saturate => "saturate".into(),
        OutOfRange::Raw => "raw".into(),
    }
}

/// "middle", "nan" or a number's text.
fn parse_no_rule_fired(v: &str) -> crate::Result<NoRuleFired> {
    match v {
        "middle" => Ok(NoRuleFired::Middle),
        "nan" => Ok(NoRuleFired::Nan),
        v => v
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .map(NoRuleFired::Value)
            .ok_or_else(|| {
                bad(
                    "no_rule_fired",
                    v,
                    "\"middle\" (MATLAB), \"nan\", \"file\" or a finite number",
                )
            }),
    }
}

fn no_rule_fired_name(d: &NoRuleFired) -> String {
    match d {
        NoRuleFired::Middle => "middle".into(),
        NoRuleFired::Nan => "nan".into(),
        NoRuleFired::Value(v) => format!("{v:?}"),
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

fn format_of(format: &str) -> crate::Result<Format> {
    Format::from_name(format).ok_or_else(|| bad("format", format, "\"fis\", \"fcl\" or \"fll\""))
}

/// A validated fuzzy inference system (see `prp3.fuzzy.Fis`).
#[pyclass(name = "Fis", module = "prp3._core", frozen)]
#[derive(Clone)]
pub struct PyFis {
    pub inner: Fis,
}

#[pymethods]
impl PyFis {
    /// Build from plain parts; method strings are prp3's (MATLAB's) names.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn build(
        py: Python<'_>,
        name: String,
        kind: String,
        methods: Methods,
        resolution: String,
        sampling: String,
        out_of_range: String,
        no_rule_fired: Vec<String>,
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
            spec.and_method = method::<AndMethod>("and_method", &and_m)?;
            spec.or_method = method::<OrMethod>("or_method", &or_m)?;
            spec.implication = method::<Implication>("implication", &imp)?;
            spec.aggregation = method::<Aggregation>("aggregation", &agg)?;
            spec.defuzz = method::<Defuzz>("defuzz", &dz)?;
            spec.resolution = parse_resolution(&resolution, &sampling)?;
            spec.out_of_range = parse_out_of_range(&out_of_range)?;
            spec.no_rule_fired = no_rule_fired
                .iter()
                .map(|v| parse_no_rule_fired(v))
                .collect::<crate::Result<_>>()?;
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

    /// Parse `text` in `format` ("fis", "fcl", "fll"); `dialect` for FCL ("auto", "iec",
    /// "jfuzzylogic", "fuzzylite"); `no_rule_fired` replaces the file's policy ("file"
    /// keeps it).
    #[staticmethod]
    fn read(
        py: Python<'_>,
        text: String,
        format: &str,
        dialect: &str,
        no_rule_fired: &str,
    ) -> PyResult<Self> {
        run(py, move || {
            let opts = ReadOptions {
                dialect: Dialect::from_name(dialect)?,
                no_rule_fired: match no_rule_fired {
                    "file" => None,
                    v => Some(parse_no_rule_fired(v)?),
                },
            };
            crate::fuzzy::text::read(&text, format_of(format)?, &opts)
        })
        .map(|inner| PyFis { inner })
    }

    /// The format a text is in, from its content ("fis", "fcl", "fll"), or None.
    #[staticmethod]
    fn sniff(text: &str) -> Option<&'static str> {
        Format::sniff(text).map(|f| match f {
            Format::Fis => "fis",
            Format::Fcl => "fcl",
            Format::Fll => "fll",
        })
    }

    /// The system's text in `format`.
    fn write(&self, py: Python<'_>, format: &str) -> PyResult<String> {
        let fis = &self.inner;
        run(py, || match format_of(format)? {
            Format::Fis => Ok(fisfile::write(fis)),
            Format::Fcl => crate::fuzzy::fcl::write(fis),
            Format::Fll => crate::fuzzy::fll::write(fis),
        })
    }

    /// (name, kind, (and, or, imp, agg, defuzz), resolution, sampling, out_of_range,
    /// no_rule_fired, inputs, outputs, rules) — the arguments of `build`.
    fn parts(&self) -> Parts {
        let s = self.inner.spec();
        let (resolution, sampling) = resolution_parts(s.resolution);
        (
            s.name.clone(),
            match s.kind {
                Kind::Mamdani => "mamdani",
                Kind::Sugeno => "sugeno",
            }
            .into(),
            (
                s.and_method.name().into(),
                s.or_method.name().into(),
                s.implication.name().into(),
                s.aggregation.name().into(),
                s.defuzz.name().into(),
            ),
            resolution,
            sampling,
            out_of_range_name(s.out_of_range),
            s.no_rule_fired.iter().map(no_rule_fired_name).collect(),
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

    /// Evaluate row-major `inputs` (N·n_inputs values) into an (N, n_outputs) array, on
    /// `threads` threads (0: all cores for large batches; the same bits for any count).
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        inputs: PyReadonlyArray1<'py, f64>,
        threads: usize,
    ) -> PyResult<Arr2<'py>> {
        let x = slice1(&inputs, "inputs")?;
        let fis = &self.inner;
        let (ni, no) = (fis.n_inputs(), fis.n_outputs());
        let check = SignalCheck::new();
        let out = run(py, || {
            let n = sample_count("inputs", x.len() / ni.max(1))?;
            let mut out = vec![0.0; n * no];
            fis.evaluate_batch_threads(x, &mut out, threads, &check)?;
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
            sample_count("sets × points", n.saturating_mul(v.terms.len().max(1)))?;
            let mut out = Vec::with_capacity(v.terms.len() * n);
            for t in &v.terms {
                out.extend(x.iter().map(|&xi| t.mf.eval(xi)));
            }
            Ok((out, n))
        })?;
        matrix(py, out, n)
    }

    /// A copy with other options (each as `build` takes it).
    fn with_options(
        &self,
        py: Python<'_>,
        resolution: &str,
        sampling: &str,
        out_of_range: &str,
        no_rule_fired: Vec<String>,
    ) -> PyResult<Self> {
        let fis = self.inner.clone();
        run(py, move || {
            let mut spec = fis.spec().clone();
            spec.resolution = parse_resolution(resolution, sampling)?;
            spec.out_of_range = parse_out_of_range(out_of_range)?;
            spec.no_rule_fired = no_rule_fired
                .iter()
                .map(|v| parse_no_rule_fired(v))
                .collect::<crate::Result<_>>()?;
            Fis::new(spec)
        })
        .map(|inner| PyFis { inner })
    }

    /// Tabulate a two-input system on an nx × ny grid, through the surface cache unless
    /// `cache` is false; also says where the table came from ("memory", "disk" or
    /// "built").
    #[pyo3(signature = (nx, ny, method, measure_error, cache = true))]
    fn surface(
        &self,
        py: Python<'_>,
        nx: usize,
        ny: usize,
        method: &str,
        measure_error: bool,
        cache: bool,
    ) -> PyResult<(PySurface, &'static str)> {
        let m = run(py, || Interpolation::from_name(method))?;
        let errors = if measure_error {
            Errors::Measure
        } else {
            Errors::Skip
        };
        let fis = &self.inner;
        let check = SignalCheck::new();
        let caches = if cache {
            Cache::from_env()
        } else {
            Cache::none()
        };
        run(py, || caches.get(fis, nx, ny, m, errors, &check))
            .map(|(inner, src)| (PySurface { inner }, src.name()))
    }

    #[new]
    fn new(py: Python<'_>, text: String) -> PyResult<Self> {
        run(py, move || fisfile::read(&text)).map(|inner| PyFis { inner })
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
    m.add_function(wrap_pyfunction!(surface_cache_dir, m)?)?;
    m.add_function(wrap_pyfunction!(clear_surface_memory, m)?)?;
    m.add("DEFAULT_SURFACE_SIDE", crate::fuzzy::DEFAULT_SURFACE_SIDE)?;
    Ok(())
}

/// The disk cache directory of lookup surfaces (None: disabled by `PRP3_NO_CACHE`).
#[pyfunction]
fn surface_cache_dir() -> Option<String> {
    crate::fuzzy::cache::cache_dir().map(|p| p.to_string_lossy().into_owned())
}

/// Forget this process's in-memory surfaces (the disk cache stays).
#[pyfunction]
fn clear_surface_memory() {
    crate::fuzzy::cache::clear_memory()
}
