//! Step 7: the all-quad mesh. Each quad is split into 4 and each triangle into 3 at edge
//! midpoints and centroids; a boundary edge's midpoint goes onto the true curve.

use crate::merge::QuadDominant;
use crate::mesh::{BoundaryPos, Mesh, Point};

/// `boundary[i]` says where node i sits on the boundary (None inside); `midpoint(a, b)` gives
/// the true-curve point between two boundary positions, and its position.
pub fn split_all_quad(
    points: &[Point],
    boundary: &[Option<BoundaryPos>],
    qd: &QuadDominant,
    midpoint: &dyn Fn(BoundaryPos, BoundaryPos) -> (Point, BoundaryPos),
) -> Mesh {
    let _ = (points, boundary, qd, midpoint);
    todo!()
}
