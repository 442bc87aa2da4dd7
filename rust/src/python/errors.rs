//! Mapping of core errors to the exception classes of `prp3.errors`, and the one guard
//! every binding runs its work through.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::thread::{self, ThreadId};
use std::time::{Duration, Instant};

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::interrupt::Cancel;
use crate::Error;

/// Build the Python exception for a core error: an instance of the class of `prp3.errors`
/// named for the variant, with the variant's fields as attributes.
pub fn to_py(py: Python<'_>, err: Error) -> PyErr {
    let msg = err.to_string();
    let attrs = PyDict::new(py);
    let class = match &err {
        Error::InvalidParameter {
            name,
            value,
            allowed,
        } => {
            let _ = attrs.set_item("parameter", name);
            let _ = attrs.set_item("value", value);
            let _ = attrs.set_item("allowed", allowed);
            "InvalidParameterError"
        }
        Error::Unreachable {
            leg,
            index,
            time,
            excess,
            detail,
        } => {
            let _ = attrs.set_item("leg", leg);
            let _ = attrs.set_item("index", index);
            let _ = attrs.set_item("time", time);
            let _ = attrs.set_item("excess", excess);
            let _ = attrs.set_item("detail", detail);
            "UnreachablePoseError"
        }
        Error::Unstable {
            max_stable_step, ..
        } => {
            let _ = attrs.set_item("max_stable_step", max_stable_step);
            "UnstableLoopError"
        }
        Error::Diverged { time, .. } => {
            let _ = attrs.set_item("time", time);
            "DivergenceError"
        }
        Error::Parse { line, .. } => {
            let _ = attrs.set_item("line", line);
            "ParseError"
        }
        Error::Interrupted => return PyKeyboardInterrupt::new_err(msg),
        Error::Io(_) => "Prp3Error",
        Error::Internal(_) => "InternalError",
    };
    let built = (|| -> PyResult<PyErr> {
        let cls = py.import("prp3.errors")?.getattr(class)?;
        let exc = cls.call1((msg.clone(),))?;
        for (k, v) in attrs.iter() {
            exc.setattr(k.extract::<String>()?.as_str(), v)?;
        }
        Ok(PyErr::from_value(exc))
    })();
    built.unwrap_or_else(|_| PyRuntimeError::new_err(msg))
}

/// Run `work` without the GIL, map its error, and turn a panic into a `Prp3Error` (a
/// panic reaching Python would be a `BaseException` that `except Exception` misses).
pub fn run<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> crate::Result<T> + Send,
{
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(work)));
    match outcome {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(err)) => Err(to_py(py, err)),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(to_py(py, Error::Internal(format!("a panic: {what}"))))
        }
    }
}

/// A [`Cancel`] that checks Python's signal handlers (Ctrl-C) from the thread that made it,
/// at most every 50 ms, while the GIL is released. Other threads (rayon workers) only read
/// the flag.
pub struct SignalCheck {
    origin: ThreadId,
    last: Mutex<Instant>,
    raised: AtomicBool,
}

impl SignalCheck {
    /// A check bound to the calling thread (call it on the thread holding the GIL).
    pub fn new() -> Self {
        SignalCheck {
            origin: thread::current().id(),
            last: Mutex::new(Instant::now()),
            raised: AtomicBool::new(false),
        }
    }
}

impl Default for SignalCheck {
    fn default() -> Self {
        Self::new()
    }
}

impl Cancel for SignalCheck {
    fn cancelled(&self) -> bool {
        if self.raised.load(Ordering::Relaxed) {
            return true;
        }
        if thread::current().id() != self.origin {
            return false;
        }
        let due = match self.last.lock() {
            Ok(mut last) if last.elapsed() >= Duration::from_millis(50) => {
                *last = Instant::now();
                true
            }
            _ => false,
        };
        if due && Python::attach(|py| py.check_signals().is_err()) {
            self.raised.store(true, Ordering::Relaxed);
            return true;
        }
        false
    }
}

/// `v` for a message: its repr when short, and its type.
pub fn type_name(v: &Bound<'_, PyAny>) -> String {
    let shown = v.repr().map(|r| r.to_string()).unwrap_or_default();
    let ty = v.get_type();
    let t = ty.name().map(|n| n.to_string()).unwrap_or_default();
    if shown.len() > 40 {
        format!("a {t}")
    } else {
        format!("{shown} (a {t})")
    }
}

/// A panic inside `run`, for the test that none reaches Python (`prp3.errors.InternalError`).
#[pyfunction]
pub fn _panic_inside_run(py: Python<'_>, message: String) -> PyResult<()> {
    run(py, move || -> crate::Result<()> { panic!("{message}") })
}
