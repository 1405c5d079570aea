//! Exact geometry of the domain: curves (lines, elliptical arcs, quadratic and cubic Béziers),
//! closed loops of curves with their corners, and the domain (outer loop and holes) with the
//! queries the later steps need. Curves stay curves: boundary nodes lie on them exactly.

pub mod curve;
pub mod domain;
pub mod svg;

pub use curve::Curve;
pub use domain::{BoundaryPoint, Domain, Loop};
