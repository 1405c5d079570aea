//! `MeshResult`: every stage of one run, as arrays.

use crate::arrays::{index_array, points_array, query};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;
use squarepack_core::MeshResult;

/// Every stage of one run, as arrays.
#[pyclass(name = "MeshResult", module = "squarepack._core", frozen)]
pub(crate) struct PyResult_ {
    pub(crate) inner: MeshResult,
}

#[pymethods]
impl PyResult_ {
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind.name()
    }
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_array(py, &self.inner.mesh.points)
    }
    #[getter]
    fn quads<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        index_array(py, &self.inner.mesh.quads)
    }
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        index_array(py, &self.inner.mesh.triangles)
    }
    /// Loop index of each node (−1 inside).
    #[getter]
    fn node_loop<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(
            py,
            self.inner
                .mesh
                .boundary
                .iter()
                .map(|b| b.map_or(-1, |b| b.loop_id as i64))
                .collect(),
        )
    }
    /// Arc length along its loop of each boundary node (NaN inside).
    #[getter]
    fn node_arclength<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(
            py,
            self.inner
                .mesh
                .boundary
                .iter()
                .map(|b| b.map_or(f64::NAN, |b| b.s))
                .collect(),
        )
    }
    /// Element sides no other element shares, (e, 2) as their element runs them, and the loop
    /// index of each, (e,) (−1 for none).
    fn boundary_edges<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray2<i64>>, Bound<'py, PyArray1<i64>>) {
        let edges = self.inner.mesh.boundary_edges();
        let sides: Vec<[u32; 2]> = edges.iter().map(|(e, _)| *e).collect();
        let loops = edges.iter().map(|(_, l)| l.map_or(-1, i64::from)).collect();
        (index_array(py, &sides), PyArray1::from_vec(py, loops))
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
    #[getter]
    fn cell_centres<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_array(py, &self.inner.packing.points)
    }
    #[getter]
    fn cell_sides<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.packing.side.clone())
    }
    #[getter]
    fn cell_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.packing.angle.clone())
    }
    #[getter]
    fn cell_is_boundary<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_vec(
            py,
            self.inner
                .packing
                .boundary
                .iter()
                .map(|b| b.is_some())
                .collect(),
        )
    }
    /// Step 5: the triangles over the cell centres.
    #[getter]
    fn delaunay_triangles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        index_array(py, &self.inner.triangulation.triangles)
    }
    /// Step 6: quads and triangles over the cell centres.
    #[getter]
    fn quad_dominant<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray2<i64>>, Bound<'py, PyArray2<i64>>) {
        (
            index_array(py, &self.inner.quad_dominant.quads),
            index_array(py, &self.inner.quad_dominant.triangles),
        )
    }
    #[getter]
    fn report_json(&self) -> String {
        serde_json::to_string(&self.inner.report).expect("report serialises")
    }
    #[getter]
    fn packing_json(&self) -> String {
        serde_json::to_string(&self.inner.packing_stats).expect("stats serialise")
    }
    #[getter]
    fn timings(&self) -> Vec<(&'static str, f64)> {
        self.inner.timings.clone()
    }
    fn polylines<'py>(&self, py: Python<'py>, tolerance: f64) -> Vec<Bound<'py, PyArray2<f64>>> {
        self.inner
            .domain
            .user_polylines(tolerance)
            .iter()
            .map(|p| points_array(py, p))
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
}
