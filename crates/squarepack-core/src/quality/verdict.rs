//! The verdict of a quality report: a mesh is valid when no element is inverted, degenerate or
//! nonconvex, every edge conforms, no node hangs, the boundary nodes lie on the true boundary,
//! the area matches the domain's (allowing for the chords of curved boundaries) and the mesh
//! has the domain's holes.

use super::measures::Measured;
use super::{QualityReport, Reference, AREA_TOL_REL, BOUNDARY_TOL_REL, CHORD_ALLOWANCE_FACTOR};
use crate::mesh::Point;

/// Which checks passed, with the area tolerance the problem message quotes.
pub(super) struct Verdict {
    pub valid: bool,
    pub boundary_ok: bool,
    pub area_ok: bool,
    pub area_tolerance: f64,
}

/// Judge the measured report `r`.
pub(super) fn judge(
    points: &[Point],
    r: &QualityReport,
    m: &Measured,
    reference: &Reference,
) -> Verdict {
    let boundary_ok = r.boundary_distance_max <= BOUNDARY_TOL_REL * reference.scale;
    // A straight boundary edge cuts the area between its chord and a curved boundary (about
    // 2/3 · length · sagitta, the sagitta read as the distance of the edge's midpoint from the
    // true boundary): a coarse mesh of a circle differs from π r² by that much, and is not
    // invalid for it. On polygons the allowance is zero.
    let chord_allowance: f64 = m
        .topo
        .edges
        .iter()
        .filter(|e| e.uses() == 1)
        .filter_map(|e| {
            let (p, q) = (points.get(e.a as usize)?, points.get(e.b as usize)?);
            let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
            let sagitta = (reference.boundary_distance)(mid);
            Some(2.0 / 3.0 * (q[0] - p[0]).hypot(q[1] - p[1]) * sagitta)
        })
        .sum();
    let area_tolerance =
        AREA_TOL_REL + CHORD_ALLOWANCE_FACTOR * chord_allowance / reference.area.abs().max(1e-300);
    let area_ok = r.area_error <= area_tolerance;
    let valid = r.inverted == 0
        && r.degenerate == 0
        && r.nonconvex == 0
        && r.nonconforming_edges == 0
        && r.hanging_nodes == 0
        && boundary_ok
        && area_ok
        && r.holes == reference.holes;

    Verdict {
        valid,
        boundary_ok,
        area_ok,
        area_tolerance,
    }
}
