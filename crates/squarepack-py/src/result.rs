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
    /// Loop index of each node (−1 inside); for a case of regions, the named curve's (an
    /// embedded point's node is inside: −1).
    #[getter]
    fn node_loop<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let curves = self
            .inner
            .regions
            .as_ref()
            .map_or(u32::MAX, |r| r.curve_names.len() as u32);
        PyArray1::from_vec(
            py,
            self.inner
                .mesh
                .boundary
                .iter()
                .map(|b| {
                    b.filter(|b| b.loop_id < curves)
                        .map_or(-1, |b| b.loop_id as i64)
                })
                .collect(),
        )
    }
    /// For a case of regions: the loops of their outer boundary (`outer`, `hole_1`, …).
    #[getter]
    fn union_loop_names(&self) -> Vec<String> {
        self.inner
            .regions
            .as_ref()
            .map_or_else(Vec::new, |r| r.loop_names.clone())
    }
    /// For a case of regions: the outer-boundary loop each named curve runs along (−1 for an
    /// interface or embedded curve).
    #[getter]
    fn curve_loop<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let v = self.inner.regions.as_ref().map_or_else(Vec::new, |r| {
            r.curve_loop
                .iter()
                .map(|l| l.map_or(-1, i64::from))
                .collect()
        });
        PyArray1::from_vec(py, v)
    }
    /// The embedded points' names (empty without any).
    #[getter]
    fn point_names(&self) -> Vec<String> {
        self.inner
            .regions
            .as_ref()
            .map_or_else(Vec::new, |r| r.point_names.clone())
    }
    /// The mesh node at each embedded point.
    #[getter]
    fn point_nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let v = self.inner.regions.as_ref().map_or_else(Vec::new, |r| {
            r.point_nodes.iter().map(|&n| i64::from(n)).collect()
        });
        PyArray1::from_vec(py, v)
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
        let edges = match &self.inner.regions {
            // The outer boundary's edges are the curve edges one element uses.
            Some(r) => {
                let side: std::collections::HashMap<(u32, u32), [u32; 2]> = self
                    .inner
                    .mesh
                    .boundary_edges()
                    .into_iter()
                    .map(|(e, _)| ((e[0].min(e[1]), e[0].max(e[1])), e))
                    .collect();
                r.curve_edges
                    .iter()
                    .filter_map(|(e, c)| {
                        let k = (e[0].min(e[1]), e[0].max(e[1]));
                        side.get(&k).map(|&e| (e, Some(*c)))
                    })
                    .collect()
            }
            None => self.inner.mesh.boundary_edges(),
        };
        let sides: Vec<[u32; 2]> = edges.iter().map(|(e, _)| *e).collect();
        let loops = edges.iter().map(|(_, l)| l.map_or(-1, i64::from)).collect();
        (index_array(py, &sides), PyArray1::from_vec(py, loops))
    }
    /// What `node_loop` indexes: the loops of a case of one face, the named curves of a case
    /// of regions.
    #[getter]
    fn loop_names(&self) -> Vec<String> {
        match &self.inner.regions {
            Some(r) => r.curve_names.clone(),
            None => self
                .inner
                .domain
                .loops
                .iter()
                .map(|l| l.name.clone())
                .collect(),
        }
    }
    /// The regions' names (empty for a case of one face).
    #[getter]
    fn region_names(&self) -> Vec<String> {
        self.inner
            .regions
            .as_ref()
            .map_or_else(Vec::new, |r| r.names.clone())
    }
    /// The region of each element, quads first (zeros for a case of one face).
    #[getter]
    fn element_region<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let n = self.inner.mesh.element_count();
        let v = match &self.inner.regions {
            Some(r) => r.element_region.iter().map(|&x| i64::from(x)).collect(),
            None => vec![0; n],
        };
        PyArray1::from_vec(py, v)
    }
    /// The named curves (empty for a case of one face).
    #[getter]
    fn curve_names(&self) -> Vec<String> {
        self.inner
            .regions
            .as_ref()
            .map_or_else(Vec::new, |r| r.curve_names.clone())
    }
    /// Every mesh edge along a named curve, (e, 2), and the curve of each, (e,).
    fn curve_edges<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray2<i64>>, Bound<'py, PyArray1<i64>>) {
        let edges = self
            .inner
            .regions
            .as_ref()
            .map_or(&[][..], |r| r.curve_edges.as_slice());
        let sides: Vec<[u32; 2]> = edges.iter().map(|(e, _)| *e).collect();
        let curves = edges.iter().map(|(_, c)| i64::from(*c)).collect();
        (index_array(py, &sides), PyArray1::from_vec(py, curves))
    }
    /// Each region's quality report, as JSON (empty for a case of one face).
    #[getter]
    fn region_reports_json(&self) -> Vec<String> {
        self.inner.regions.as_ref().map_or_else(Vec::new, |r| {
            r.reports
                .iter()
                .map(|q| serde_json::to_string(q).expect("report serialises"))
                .collect()
        })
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
    /// The element order: 1, or 2 when the run elevated the mesh.
    #[getter]
    fn order(&self) -> u32 {
        if self.inner.curved.is_some() {
            2
        } else {
            1
        }
    }
    /// At order 2: the second-order mesh's nodes, (n2, 2) — `points` first, then one node per
    /// unique edge, then (quad9) one centre per quad. `None` at order 1.
    #[getter]
    fn points2<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        let c = self.inner.curved.as_ref()?;
        Some(points_array(py, &c.points))
    }
    /// At order 2: the quads as (m, 9) (quad9) or (m, 8) (quad8), Gmsh/meshio node order.
    #[getter]
    fn quads2<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<i64>>> {
        let c = self.inner.curved.as_ref()?;
        Some(if c.centres.is_empty() {
            index_array(py, &c.quads)
        } else {
            let q9: Vec<[u32; 9]> = c
                .quads
                .iter()
                .zip(&c.centres)
                .map(|(q, &m)| [q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], m])
                .collect();
            index_array(py, &q9)
        })
    }
    /// At order 2: the triangles as (t, 6) (tri6).
    #[getter]
    fn triangles2<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<i64>>> {
        let c = self.inner.curved.as_ref()?;
        Some(index_array(py, &c.triangles))
    }
    /// At order 2: the meshio name of the quads' type, `quad9` or `quad8`.
    #[getter]
    fn quad_type2(&self) -> Option<&'static str> {
        self.inner.curved.as_ref().map(|c| c.quad_type())
    }
    /// At order 2: the curve index of each node of `points2`, as `node_loop` (−1 off every
    /// curve, a straightened mid-edge node included).
    #[getter]
    fn node_loop2<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<i64>>> {
        let c = self.inner.curved.as_ref()?;
        let curves = self
            .inner
            .regions
            .as_ref()
            .map_or(u32::MAX, |r| r.curve_names.len() as u32);
        Some(PyArray1::from_vec(
            py,
            c.boundary
                .iter()
                .map(|b| {
                    b.filter(|b| b.loop_id < curves)
                        .map_or(-1, |b| i64::from(b.loop_id))
                })
                .collect(),
        ))
    }
    /// At order 2: the mid-edge nodes put back on their chord because their element folded.
    #[getter]
    fn straightened2<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<i64>>> {
        let c = self.inner.curved.as_ref()?;
        Some(PyArray1::from_vec(
            py,
            c.straightened.iter().map(|&v| i64::from(v)).collect(),
        ))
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
    /// Distance from the points to the domain boundary (every loop; not the interfaces).
    fn boundary_distance_at<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<f64>,
        y: PyReadonlyArray1<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        query(py, x, y, |p| self.inner.domain.user_distance_to_boundary(p))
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
