//! The data model shared by the topology steps: flat arrays, as in meshio's `Mesh(points, cells)`
//! and delaunator's `triangles`. Nothing here knows how the nodes were placed.

/// A point in the plane.
pub type Point = [f64; 2];

/// Where a boundary node sits: loop `loop_id` of the domain (0 = outer, 1.. = holes, in case
/// order) at arc length `s` from that loop's start. The loop turns this into a curve and that
/// curve's own parameter ([`crate::Domain::curve_at`]), so output groups can be named
/// by loop or by curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryPos {
    /// The loop: 0 = outer, 1.. = holes in case order.
    pub loop_id: u32,
    /// Arc length from the loop's start, in [0, loop length).
    pub s: f64,
}

/// A 2D mesh of quadrilaterals and (in quad-dominant mode) triangles, counter-clockwise.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Node coordinates.
    pub points: Vec<Point>,
    /// Node ids of each quad.
    pub quads: Vec<[u32; 4]>,
    /// Node ids of each triangle (empty for an all-quad mesh).
    pub triangles: Vec<[u32; 3]>,
    /// `Some` for every node on the domain boundary, `None` inside.
    pub boundary: Vec<Option<BoundaryPos>>,
}

impl Mesh {
    /// Quads plus triangles.
    pub fn element_count(&self) -> usize {
        self.quads.len() + self.triangles.len()
    }
}
