//! `CoreCase`: a case as the core reads it, and its fields given by Python callables.

use crate::callable;
use crate::errors::guarded;
use pyo3::prelude::*;
use squarepack_core::Case;
use squarepack_core::{DirectionSpec, MetricSpec, SizeSpec};

/// A case as the core reads it.
#[pyclass(name = "CoreCase", module = "squarepack._core", frozen)]
#[derive(Clone)]
pub(crate) struct PyCase {
    pub(crate) inner: Case,
}

#[pymethods]
impl PyCase {
    /// Read a case from JSON text; `source` names it in error messages.
    #[staticmethod]
    fn from_json(text: &str, source: &str) -> PyResult<PyCase> {
        guarded(|| Case::from_json(text, source)).map(|inner| PyCase { inner })
    }
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }
    #[getter]
    fn mesh(&self) -> &'static str {
        self.inner.mesh.name()
    }
    /// `(path, array)` of a size given by a file, for the Python layer to resolve.
    fn size_file(&self) -> Option<(String, String)> {
        match &self.inner.size {
            SizeSpec::File { path, array } => Some((path.clone(), array.clone())),
            _ => None,
        }
    }
    /// `(path, array)` of a metric given by a file, for the Python layer to resolve.
    fn metric_file(&self) -> Option<(String, String)> {
        match &self.inner.metric {
            Some(MetricSpec::File { path, array }) => Some((path.clone(), array.clone())),
            _ => None,
        }
    }
    /// This case with its metric from `evaluate(x0, y0, h, nx, ny)`, an (ny, nx, 3) array of
    /// (mxx, myy, mxy) at the nodes of each grid the core asks for (chosen as for a size).
    fn with_metric_callable(&self, py: Python<'_>, evaluate: Py<PyAny>) -> PyResult<PyCase> {
        let mut inner = self.inner.clone();
        inner.metric = Some(MetricSpec::Grid(callable::metric_grid(
            py,
            &self.inner,
            &evaluate,
        )?));
        inner.size = SizeSpec::Constant(1.0);
        inner.direction = DirectionSpec::Boundary;
        Ok(PyCase { inner })
    }
    fn direction_file(&self) -> Option<(String, String)> {
        match &self.inner.direction {
            DirectionSpec::File { path, array } => Some((path.clone(), array.clone())),
            _ => None,
        }
    }
    /// This case with d from `evaluate(x0, y0, h, nx, ny)`, an (ny, nx) array of sizes at the
    /// nodes of each grid the core asks for (chosen as for a size expression).
    fn with_size_callable(&self, py: Python<'_>, evaluate: Py<PyAny>) -> PyResult<PyCase> {
        let mut inner = self.inner.clone();
        inner.size = SizeSpec::Grid(callable::size_grid(py, &self.inner, &evaluate)?);
        Ok(PyCase { inner })
    }
    /// This case with the direction from `evaluate(x0, y0, h, nx, ny)`, an (ny, nx, 2) array of
    /// vectors at the nodes of the grid the core asks for (as for a vector expression).
    fn with_direction_callable(&self, py: Python<'_>, evaluate: Py<PyAny>) -> PyResult<PyCase> {
        let mut inner = self.inner.clone();
        inner.direction =
            DirectionSpec::Grid(callable::direction_grid(py, &self.inner, &evaluate)?);
        Ok(PyCase { inner })
    }
}
