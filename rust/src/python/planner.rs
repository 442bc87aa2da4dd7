//! Bindings of the planner: `_core.Motion` and `_core.GatePath`.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use super::arrays::{matrix, slice1, vector};
use super::errors::run;
use crate::error::sample_count;
use crate::planner::{GatePath, Motion, Profile};

type Arr1<'py> = Bound<'py, PyArray1<f64>>;
type Arr2<'py> = Bound<'py, PyArray2<f64>>;
/// The constructor arguments of a gate path, for pickling.
type GateArgs = (
    &'static str,
    [f64; 3],
    [f64; 3],
    f64,
    f64,
    [f64; 3],
    [f64; 2],
);

/// A rest-to-rest motion of a normalised profile (see `prp3.Quintic`).
#[pyclass(name = "Motion", module = "prp3._core", frozen)]
#[derive(Clone)]
pub struct PyMotion {
    pub inner: Motion,
}

fn profile(py: Python<'_>, name: &str) -> PyResult<Profile> {
    run(py, || Profile::from_name(name))
}

#[pymethods]
impl PyMotion {
    #[new]
    fn new(py: Python<'_>, profile_name: &str, distance: f64, duration: f64) -> PyResult<Self> {
        let p = profile(py, profile_name)?;
        run(py, || Motion::new(p, distance, duration)).map(|inner| PyMotion { inner })
    }
    #[staticmethod]
    fn from_peak_velocity(
        py: Python<'_>,
        profile_name: &str,
        distance: f64,
        v_max: f64,
    ) -> PyResult<Self> {
        let p = profile(py, profile_name)?;
        run(py, || Motion::from_peak_velocity(p, distance, v_max)).map(|inner| PyMotion { inner })
    }
    #[staticmethod]
    fn from_peak_acceleration(
        py: Python<'_>,
        profile_name: &str,
        distance: f64,
        a_max: f64,
    ) -> PyResult<Self> {
        let p = profile(py, profile_name)?;
        run(py, || Motion::from_peak_acceleration(p, distance, a_max))
            .map(|inner| PyMotion { inner })
    }
    #[staticmethod]
    fn from_limits(
        py: Python<'_>,
        profile_name: &str,
        distance: f64,
        v_max: f64,
        a_max: f64,
    ) -> PyResult<Self> {
        let p = profile(py, profile_name)?;
        run(py, || Motion::from_limits(p, distance, v_max, a_max)).map(|inner| PyMotion { inner })
    }
    #[getter]
    fn profile(&self) -> &'static str {
        self.inner.profile().name()
    }
    #[getter]
    fn distance(&self) -> f64 {
        self.inner.distance()
    }
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    #[getter]
    fn peak_velocity(&self) -> f64 {
        self.inner.peak_velocity()
    }
    #[getter]
    fn peak_acceleration(&self) -> f64 {
        self.inner.peak_acceleration()
    }
    #[getter]
    fn peak_jerk(&self) -> f64 {
        self.inner.peak_jerk()
    }
    /// (s, v, a, j) at the times `t` (s), each a 1-D array: mm, mm/s, mm/s², mm/s³.
    fn sample<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Arr1<'py>, Arr1<'py>, Arr1<'py>, Arr1<'py>)> {
        let t = slice1(&t, "t")?;
        let m = self.inner;
        let (s, v, a, j) = run(py, || {
            let n = sample_count("t", t.len())?;
            let (mut s, mut v, mut a, mut j) =
                (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            m.sample_into(t, &mut s, &mut v, &mut a, &mut j);
            Ok((s, v, a, j))
        })?;
        Ok((vector(py, s), vector(py, v), vector(py, a), vector(py, j)))
    }
    fn __getnewargs__(&self) -> (&'static str, f64, f64) {
        (
            self.inner.profile().name(),
            self.inner.distance(),
            self.inner.duration(),
        )
    }
    fn __repr__(&self) -> String {
        format!(
            "Motion(profile={:?}, distance={} mm, duration={} s)",
            self.inner.profile().name(),
            self.inner.distance(),
            self.inner.duration()
        )
    }
}

/// The gate-shaped pick-and-place path (see `prp3.GatePath`).
#[pyclass(name = "GatePath", module = "prp3._core", frozen)]
#[derive(Clone)]
pub struct PyGatePath {
    pub inner: GatePath,
}

#[pymethods]
impl PyGatePath {
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        profile_name: &str,
        start: [f64; 3],
        end: [f64; 3],
        lift: f64,
        lower: f64,
        durations: [f64; 3],
        overlaps: [f64; 2],
    ) -> PyResult<Self> {
        let p = profile(py, profile_name)?;
        run(py, || {
            GatePath::new(p, start, end, lift, lower, durations, overlaps)
        })
        .map(|inner| PyGatePath { inner })
    }
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn from_limits(
        py: Python<'_>,
        profile_name: &str,
        start: [f64; 3],
        end: [f64; 3],
        lift: f64,
        lower: f64,
        v_max: [f64; 3],
        a_max: [f64; 3],
        blend: f64,
    ) -> PyResult<Self> {
        let p = profile(py, profile_name)?;
        run(py, || {
            GatePath::from_limits(p, start, end, lift, lower, v_max, a_max, blend)
        })
        .map(|inner| PyGatePath { inner })
    }
    #[getter]
    fn profile(&self) -> &'static str {
        self.inner.profile().name()
    }
    #[getter]
    fn start(&self) -> [f64; 3] {
        self.inner.start()
    }
    #[getter]
    fn end(&self) -> [f64; 3] {
        self.inner.end()
    }
    #[getter]
    fn lift(&self) -> f64 {
        self.inner.lift()
    }
    #[getter]
    fn lower(&self) -> f64 {
        self.inner.lower()
    }
    #[getter]
    fn durations(&self) -> [f64; 3] {
        self.inner.durations()
    }
    #[getter]
    fn overlaps(&self) -> [f64; 2] {
        self.inner.overlaps()
    }
    #[getter]
    fn start_times(&self) -> [f64; 3] {
        self.inner.segments().map(|s| s.start_time)
    }
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    /// Per-axis peak |v| (mm/s) and |a| (mm/s²) over `n` evenly spaced samples.
    fn sampled_peaks(&self, py: Python<'_>, n: usize) -> PyResult<([f64; 3], [f64; 3])> {
        let path = self.inner.clone();
        run(py, || Ok(path.sampled_peaks(sample_count("n", n)?)))
    }
    /// (position, velocity, acceleration) at the times `t` (s), each (N, 3): mm, mm/s, mm/s².
    fn sample<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr2<'py>)> {
        let t = slice1(&t, "t")?;
        let path = &self.inner;
        let (p, v, a) = run(py, || {
            let n = sample_count("t", t.len())?;
            let (mut p, mut v, mut a) = (vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; 3 * n]);
            path.sample_into(t, &mut p, &mut v, &mut a);
            Ok((p, v, a))
        })?;
        Ok((matrix(py, p, 3)?, matrix(py, v, 3)?, matrix(py, a, 3)?))
    }
    fn __getnewargs__(&self) -> GateArgs {
        let g = &self.inner;
        (
            g.profile().name(),
            g.start(),
            g.end(),
            g.lift(),
            g.lower(),
            g.durations(),
            g.overlaps(),
        )
    }
}

/// The paper preset path (610 mm traverse, 0.3 s).
#[pyfunction]
fn paper_gate_path(py: Python<'_>) -> PyResult<PyGatePath> {
    run(py, crate::paper::gate_path).map(|inner| PyGatePath { inner })
}

/// The Adept 25/305/25 mm variant.
#[pyfunction]
fn adept_gate_path(py: Python<'_>) -> PyResult<PyGatePath> {
    run(py, crate::paper::adept_gate_path).map(|inner| PyGatePath { inner })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMotion>()?;
    m.add_class::<PyGatePath>()?;
    m.add_function(wrap_pyfunction!(paper_gate_path, m)?)?;
    m.add_function(wrap_pyfunction!(adept_gate_path, m)?)?;
    Ok(())
}
