//! Steps 1–4: square cells on the vertices, packed along the boundary curves, then packed in
//! the face by proximity-based dynamics; the nodes are the cell centres.

use crate::mesh::{BoundaryPos, Point};

/// The packed cells: node positions, and for boundary nodes where they sit.
#[derive(Clone, Debug, Default)]
pub struct Packing {
    pub points: Vec<Point>,
    /// Side of each cell (the packing spacing s at its centre).
    pub side: Vec<f64>,
    /// Angle of each cell's cross (radians).
    pub angle: Vec<f64>,
    /// `Some` for boundary nodes (fixed), `None` for face nodes.
    pub boundary: Vec<Option<BoundaryPos>>,
    /// Node indices around each domain loop, in loop order.
    pub loops: Vec<Vec<u32>>,
}
