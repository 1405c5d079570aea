//! The binding's two exceptions, and core errors and panics turned into them.

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use squarepack_core::{Error, Params};
use std::panic::{catch_unwind, AssertUnwindSafe};

pyo3::create_exception!(
    _core,
    InputError,
    PyValueError,
    "The input is wrong; the message names the place."
);
pyo3::create_exception!(
    _core,
    MeshError,
    PyRuntimeError,
    "No valid mesh could be made."
);

pub(crate) fn to_py(e: Error) -> PyErr {
    match e {
        Error::Input(m) => InputError::new_err(m),
        Error::Mesh(m) => MeshError::new_err(m),
        Error::Cancelled => PyKeyboardInterrupt::new_err("cancelled"),
    }
}

/// Run core code; a panic becomes a MeshError with its message.
pub(crate) fn guarded<T>(f: impl FnOnce() -> squarepack_core::Result<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(to_py),
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            Err(MeshError::new_err(format!(
                "internal error (please report it with the case): {msg}"
            )))
        }
    }
}

pub(crate) fn params_from(json: Option<&str>) -> PyResult<Params> {
    match json {
        None => Ok(Params::default()),
        Some(text) => {
            let params: Params = serde_json::from_str(text)
                .map_err(|e| InputError::new_err(format!("parameters: {e}")))?;
            params.validate().map_err(to_py)?;
            Ok(params)
        }
    }
}
