//! Mesh quality, exactly as shared/cases/README.md defines the measures: ε_t, ε_g, scaled
//! Jacobian, corner angles, alignment with the direction cross, size conformity, validity.
//! Works on any mesh (ours or another mesher's): boundary nodes are found from the topology.

use crate::mesh::Point;
use serde::Serialize;

/// What the quality module needs to know of the problem the mesh is for.
pub struct Reference<'a> {
    /// Direction cross at p (radians, any arm).
    pub cross_angle: &'a (dyn Fn(Point) -> f64 + Sync),
    /// Target edge length d at p.
    pub size: &'a (dyn Fn(Point) -> f64 + Sync),
    /// Distance from p to the true boundary.
    pub boundary_distance: &'a (dyn Fn(Point) -> f64 + Sync),
    /// Exact area of the domain.
    pub area: f64,
    /// Number of holes of the domain.
    pub holes: usize,
    /// A length scale for tolerances (e.g. the bounding box diagonal).
    pub scale: f64,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct QualityReport {
    pub nodes: usize,
    pub quads: usize,
    pub triangles: usize,
    pub eps_t: f64,
    pub eps_g: f64,
    pub valid: bool,
    pub problems: Vec<String>,
}

pub fn report(
    points: &[Point],
    quads: &[[u32; 4]],
    triangles: &[[u32; 3]],
    reference: &Reference,
) -> QualityReport {
    let _ = (points, quads, triangles, reference);
    todo!()
}
