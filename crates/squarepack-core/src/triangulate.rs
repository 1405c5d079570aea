//! Step 5: constrained Delaunay triangulation of the nodes (spade, exact predicates), the
//! boundary segments between consecutive boundary nodes as constraints, triangles outside the
//! domain and in holes removed.

use crate::error::Result;
use crate::mesh::Point;

/// Triangles over `points`, counter-clockwise, with delaunator-style half-edges: half-edge
/// `3*t + k` runs from `triangles[t][k]` to `triangles[t][(k+1)%3]`, and `halfedges[e]` is the
/// opposite half-edge in the neighbouring triangle, or `NONE` on the domain boundary.
#[derive(Clone, Debug, Default)]
pub struct Triangulation {
    pub triangles: Vec<[u32; 3]>,
    pub halfedges: Vec<u32>,
}

pub const NONE: u32 = u32::MAX;

/// Triangulate `points`; `loops[k]` lists the node indices around boundary loop k in order
/// (closed implicitly), whose consecutive pairs are the constraint segments.
pub fn triangulate(points: &[Point], loops: &[Vec<u32>]) -> Result<Triangulation> {
    let _ = (points, loops);
    todo!()
}
