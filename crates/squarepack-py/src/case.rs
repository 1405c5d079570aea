//! `CoreCase`: a case as the core reads it, and its fields given on grids.

use crate::errors::{guarded, InputError};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use squarepack_core::case::{DirectionSpec, SizeSpec};
use squarepack_core::fields::{grid_over, Grid, GridValues, MAX_GRID_NODES};
use squarepack_core::geometry::Domain;
use squarepack_core::Case;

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
    fn direction_file(&self) -> Option<(String, String)> {
        match &self.inner.direction {
            DirectionSpec::File { path, array } => Some((path.clone(), array.clone())),
            _ => None,
        }
    }
    /// A grid over the domain with spacing near `h`: (x0, y0, h, nx, ny), for sampling callables.
    fn field_grid(&self, h: f64) -> PyResult<(f64, f64, f64, usize, usize)> {
        if !(h.is_finite() && h > 0.0) {
            return Err(InputError::new_err(format!(
                "grid spacing must be > 0, got {h}"
            )));
        }
        let domain = guarded(|| Domain::build(&self.inner.domain))?;
        let g = grid_over(&domain, h, MAX_GRID_NODES);
        Ok((g.origin[0], g.origin[1], g.h, g.nx, g.ny))
    }
    /// This case with d given as values (ny, nx) on the grid (x0, y0, h).
    fn with_size_grid(
        &self,
        x0: f64,
        y0: f64,
        h: f64,
        values: PyReadonlyArray2<f64>,
    ) -> PyResult<PyCase> {
        let g = grid_values(x0, y0, h, values)?;
        let mut inner = self.inner.clone();
        inner.size = SizeSpec::Grid(g);
        Ok(PyCase { inner })
    }
    /// This case with the cross angle (radians) given on the grid (x0, y0, h).
    fn with_direction_grid(
        &self,
        x0: f64,
        y0: f64,
        h: f64,
        values: PyReadonlyArray2<f64>,
    ) -> PyResult<PyCase> {
        let g = grid_values(x0, y0, h, values)?;
        let mut inner = self.inner.clone();
        inner.direction = DirectionSpec::Grid(g);
        Ok(PyCase { inner })
    }
}

fn grid_values(x0: f64, y0: f64, h: f64, values: PyReadonlyArray2<f64>) -> PyResult<GridValues> {
    let view = values.as_array();
    let (ny, nx) = view.dim();
    if nx < 2 || ny < 2 || h.is_nan() || h <= 0.0 {
        return Err(InputError::new_err(
            "a field grid needs at least 2×2 nodes and a spacing > 0",
        ));
    }
    let values: Vec<f64> = view.iter().copied().collect();
    Ok(GridValues {
        grid: Grid {
            origin: [x0, y0],
            h,
            nx,
            ny,
        },
        values,
    })
}
