//! Thin PyO3 binding over squarepack-core: cases in, numpy arrays out. No meshing logic lives
//! here; errors become `InputError` (a `ValueError`) or `MeshError`, and a panic in the core
//! becomes a `MeshError` instead of crossing into Python.

mod arrays;
mod callable;
mod case;
mod errors;
mod prepared;
mod progress;
mod result;
mod run;
mod text;

use pyo3::prelude::*;

use case::PyCase;
use errors::{InputError, MeshError};
use prepared::PyPrepared;
use result::PyResult_;
use run::{face_cells, generate, prepare};

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("MeshError", m.py().get_type::<MeshError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyCase>()?;
    m.add_class::<PyPrepared>()?;
    m.add_class::<PyResult_>()?;
    m.add_function(wrap_pyfunction!(prepare, m)?)?;
    m.add_function(wrap_pyfunction!(generate, m)?)?;
    m.add_function(wrap_pyfunction!(face_cells, m)?)?;
    m.add_function(wrap_pyfunction!(text::format_rows, m)?)?;
    Ok(())
}
