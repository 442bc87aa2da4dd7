//! The PyO3 binding layer: the only code that names Python. Each submodule wraps one
//! concept of the core; every call goes through [`errors::run`], which releases the GIL,
//! turns a core [`crate::Error`] into the matching `prp3.errors` exception and stops any
//! panic from reaching Python.

use pyo3::prelude::*;

pub mod alloc;
pub mod arrays;
pub mod errors;
pub mod fuzzy;
pub mod kinematics;
pub mod planner;
pub mod servo;
pub mod sweep;

/// The extension module `prp3._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_SAMPLES", crate::error::MAX_SAMPLES)?;
    planner::register(m)?;
    fuzzy::register(m)?;
    sweep::register(m)?;
    kinematics::register(m)?;
    servo::register(m)?;
    m.add_function(wrap_pyfunction!(errors::_panic_inside_run, m)?)?;
    Ok(())
}
