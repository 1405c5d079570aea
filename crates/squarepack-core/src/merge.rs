//! Step 6: the quad-dominant mesh. Every interior edge is scored by Λ (eq. 5–6) of the quad its
//! removal makes; pairs are taken best first (the paper's queue) or by a matching that raises
//! the number of quads. Topology only: coordinates come in, no geometry queries go out.

use crate::mesh::Point;
use crate::params::MergeMode;
use crate::triangulate::Triangulation;

/// Quads (counter-clockwise) made of merged triangle pairs, and the triangles left over.
#[derive(Clone, Debug, Default)]
pub struct QuadDominant {
    pub quads: Vec<[u32; 4]>,
    pub triangles: Vec<[u32; 3]>,
}

/// `cross_angle(p)` is the direction cross at p, as an angle in radians (any of its four arms).
pub fn merge_triangles(
    points: &[Point],
    tri: &Triangulation,
    cross_angle: &(dyn Fn(Point) -> f64 + Sync),
    mode: MergeMode,
) -> QuadDominant {
    let _ = (points, tri, cross_angle, mode);
    todo!()
}
