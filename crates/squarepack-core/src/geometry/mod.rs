//! Exact geometry of the domain: curves (lines, elliptical arcs, quadratic and cubic Béziers),
//! closed loops of curves with their corners, and the domain (outer loop and holes) with the
//! queries the later steps need. Curves stay curves: boundary nodes lie on them exactly.

pub mod curve;
mod curve_props;
pub mod domain;
pub mod frame;
mod index;
pub mod regions;
pub(crate) mod spec;
pub mod svg;
mod validate;

pub use curve::{Curve, CurveShape};
pub use domain::{BoundaryPoint, Domain, Loop};
pub use frame::Frame;
pub use regions::{CurveOnLoop, EmbeddedPoint, Face, NamedCurve, Regions};
pub use spec::{is_corner, CORNER_ANGLE};
pub use svg::parse_svg_loop;
