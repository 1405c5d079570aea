//! `Prepared`: a case's validated domain and fields, and the quality of any mesh against it.

use crate::arrays::{points_array, query};
use crate::errors::{guarded, InputError};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use squarepack_core::Mesh;
use squarepack_core::Prepared;

/// The validated domain and fields of a case.
#[pyclass(name = "Prepared", module = "squarepack._core", frozen)]
pub(crate) struct PyPrepared {
    pub(crate) inner: Prepared,
}

#[pymethods]
impl PyPrepared {
    #[getter]
    fn estimated_elements(&self) -> f64 {
        self.inner.fields.size.estimated_elements()
    }
    #[getter]
    fn size_range(&self) -> (f64, f64) {
        self.inner.fields.user_size_range(&self.inner.domain.frame)
    }
    #[getter]
    fn area(&self) -> f64 {
        self.inner.domain.user_area()
    }
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind.name()
    }
    #[getter]
    fn bbox(&self) -> ([f64; 2], [f64; 2]) {
        self.inner.domain.user_bbox()
    }
    #[getter]
    fn loop_names(&self) -> Vec<String> {
        self.inner
            .domain
            .loops
            .iter()
            .map(|l| l.name.clone())
            .collect()
    }
    fn size_at<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<f64>,
        y: PyReadonlyArray1<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let frame = self.inner.domain.frame;
        query(py, x, y, |p| self.inner.fields.user_size_at(&frame, p))
    }
    /// Cross angle (radians, in (−π/4, π/4]) at the points.
    fn angle_at<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<f64>,
        y: PyReadonlyArray1<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let frame = self.inner.domain.frame;
        query(py, x, y, |p| self.inner.fields.user_angle_at(&frame, p))
    }
    fn contains<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<f64>,
        y: PyReadonlyArray1<f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        query(py, x, y, |p| self.inner.domain.user_contains(p))
    }
    /// Each loop as a closed polyline within `tolerance` of the true curves.
    fn polylines<'py>(&self, py: Python<'py>, tolerance: f64) -> Vec<Bound<'py, PyArray2<f64>>> {
        self.inner
            .domain
            .user_polylines(tolerance)
            .iter()
            .map(|p| points_array(py, p))
            .collect()
    }
    /// The quality report (JSON) of any mesh against this case.
    fn quality(
        &self,
        points: PyReadonlyArray2<f64>,
        quads: PyReadonlyArray2<i64>,
        triangles: PyReadonlyArray2<i64>,
    ) -> PyResult<String> {
        let mesh = mesh_from_arrays(points, quads, triangles)?;
        let report = guarded(|| {
            Ok(squarepack_core::quality_of(
                &mesh,
                &self.inner.domain,
                &self.inner.fields,
            ))
        })?;
        Ok(serde_json::to_string(&report).expect("report serialises"))
    }
}

fn mesh_from_arrays(
    points: PyReadonlyArray2<f64>,
    quads: PyReadonlyArray2<i64>,
    triangles: PyReadonlyArray2<i64>,
) -> PyResult<Mesh> {
    let p = points.as_array();
    if p.ncols() != 2 && p.ncols() != 3 {
        return Err(InputError::new_err("points must have 2 (or 3) columns"));
    }
    let n = p.nrows() as i64;
    let pts: Vec<[f64; 2]> = p.rows().into_iter().map(|r| [r[0], r[1]]).collect();
    fn cells<const N: usize>(
        a: PyReadonlyArray2<i64>,
        n: i64,
        what: &str,
    ) -> PyResult<Vec<[u32; N]>> {
        let a = a.as_array();
        if a.nrows() > 0 && a.ncols() != N {
            return Err(InputError::new_err(format!("{what} must have {N} columns")));
        }
        a.rows()
            .into_iter()
            .map(|r| {
                let mut c = [0u32; N];
                for k in 0..N {
                    if r[k] < 0 || r[k] >= n {
                        return Err(InputError::new_err(format!(
                            "{what}: node index {} out of range",
                            r[k]
                        )));
                    }
                    c[k] = r[k] as u32;
                }
                Ok(c)
            })
            .collect()
    }
    Ok(Mesh {
        quads: cells(quads, n, "quads")?,
        triangles: cells(triangles, n, "triangles")?,
        boundary: vec![None; pts.len()],
        points: pts,
    })
}
