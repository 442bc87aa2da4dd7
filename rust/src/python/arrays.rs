//! Arrays across the boundary: borrow numpy input as slices (no copy; the Python side
//! passes C-contiguous float64), and move result vectors into numpy arrays (no copy).

use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A contiguous 1-D float64 view; `name` goes into the error.
pub fn slice1<'a>(a: &'a PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a C-contiguous float64 array")))
}

/// Move a row-major vector of `cols` columns into an (N, cols) array.
pub fn matrix<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = data.len().checked_div(cols).unwrap_or(0);
    Array2::from_shape_vec((rows, cols), data)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))
}

/// Move a vector into a 1-D array.
pub fn vector<'py>(py: Python<'py>, data: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, data)
}

/// A C-contiguous 2-D float64 view, row-major; `name` goes into the error.
pub fn slice2<'a>(a: &'a PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a C-contiguous float64 array")))
}

/// A nalgebra matrix as a numpy array of its shape.
pub fn dmatrix<'py>(
    py: Python<'py>,
    m: &nalgebra::DMatrix<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    matrix(py, m.transpose().iter().copied().collect(), m.ncols())
}

/// A nalgebra vector as a 1-D numpy array.
pub fn dvector<'py>(py: Python<'py>, v: &nalgebra::DVector<f64>) -> Bound<'py, PyArray1<f64>> {
    vector(py, v.as_slice().to_vec())
}

/// A C-contiguous (rows, cols) float64 view, row-major; else an error naming `name`.
pub fn rows<'a>(
    py: Python<'_>,
    a: &'a PyReadonlyArray2<'_, f64>,
    name: &str,
    [rows, cols]: [usize; 2],
) -> PyResult<&'a [f64]> {
    match a.as_slice() {
        Ok(s) if a.shape() == [rows, cols] => Ok(s),
        _ => Err(super::errors::to_py(
            py,
            crate::Error::invalid(
                name,
                format!("shape {:?}", a.shape()),
                format!("a C-contiguous ({rows}, {cols}) array: a row per cascade over t"),
            ),
        )),
    }
}
