//! Loops and the domain: validation at the edge (closed, simple, non-zero area, finite, holes
//! strictly inside the outer loop and apart from each other), then the queries the pipeline
//! asks: area, point-in-domain, distance and nearest point on the boundary, positions by arc
//! length along a loop.

use crate::case::{DomainSpec, LoopSpec};
use crate::error::Result;
use crate::geometry::Curve;
use crate::mesh::{BoundaryPos, Point};

/// A closed chain of curves, oriented with the domain on its left (outer loop counter-clockwise,
/// holes clockwise, whatever the input's orientation).
#[derive(Clone, Debug)]
pub struct Loop {
    /// `"outer"`, `"hole_1"`, ...: the name output groups get.
    pub name: String,
    pub curves: Vec<Curve>,
    /// `corner[i]`: the join at the start of `curves[i]` is a corner (every polygon vertex; an
    /// SVG or circle join only where the tangent turns). Corners get fixed vertex cells.
    pub corner: Vec<bool>,
}

impl Loop {
    /// Total arc length.
    pub fn length(&self) -> f64 {
        todo!()
    }
    /// Point at arc length `s` from the loop's start (taken modulo the length).
    pub fn point_at(&self, s: f64) -> Point {
        let _ = s;
        todo!()
    }
    /// Unit tangent at arc length `s`, in the loop's direction (domain on the left).
    pub fn tangent_at(&self, s: f64) -> Point {
        let _ = s;
        todo!()
    }
    /// Arc lengths of the corners, ascending. Empty for a smooth loop (a circle).
    pub fn corners(&self) -> Vec<f64> {
        todo!()
    }
    /// Which curve (index into `curves`) holds arc length `s`, and the parameter there.
    pub fn curve_at(&self, s: f64) -> (usize, f64) {
        let _ = s;
        todo!()
    }
    /// Exact signed area (positive for counter-clockwise).
    pub fn signed_area(&self) -> f64 {
        todo!()
    }
}

/// The nearest boundary point to a query point.
#[derive(Clone, Copy, Debug)]
pub struct BoundaryPoint {
    pub pos: BoundaryPos,
    pub point: Point,
    /// Unit tangent there (domain on the left).
    pub tangent: Point,
    pub distance: f64,
}

/// The domain to mesh: loop 0 is the outer loop, loops 1.. the holes in case order.
#[derive(Clone, Debug)]
pub struct Domain {
    pub loops: Vec<Loop>,
}

impl Domain {
    /// Build and validate. Errors name the loop (`outer loop`, `hole 2`) and the problem.
    pub fn build(spec: &DomainSpec) -> Result<Domain> {
        let _ = (spec, LoopSpec::Polygon(vec![]));
        todo!()
    }
    /// (min, max) corners of the bounding box.
    pub fn bbox(&self) -> (Point, Point) {
        todo!()
    }
    /// Exact area: outer minus holes.
    pub fn area(&self) -> f64 {
        todo!()
    }
    /// Strictly inside the outer loop and outside every hole.
    pub fn contains(&self, p: Point) -> bool {
        let _ = p;
        todo!()
    }
    /// Distance from `p` to the nearest boundary point (any loop).
    pub fn distance_to_boundary(&self, p: Point) -> f64 {
        let _ = p;
        todo!()
    }
    pub fn closest_boundary(&self, p: Point) -> BoundaryPoint {
        let _ = p;
        todo!()
    }
    pub fn point_at(&self, pos: BoundaryPos) -> Point {
        self.loops[pos.loop_id as usize].point_at(pos.s)
    }
    /// The point halfway along the boundary between two positions on the same loop (the
    /// shorter way round): where the all-quad split puts a boundary edge's midpoint.
    pub fn midpoint(&self, a: BoundaryPos, b: BoundaryPos) -> BoundaryPos {
        let _ = b;
        todo!("{a:?}")
    }
    /// Loop index, curve index within the loop, and that curve's parameter, at `pos`.
    pub fn curve_at(&self, pos: BoundaryPos) -> (usize, usize, f64) {
        let (c, t) = self.loops[pos.loop_id as usize].curve_at(pos.s);
        (pos.loop_id as usize, c, t)
    }
    /// Each loop as a closed polyline whose chords stay within `tolerance` of the curves
    /// (for drawing and for coarse spatial indexes).
    pub fn polylines(&self, tolerance: f64) -> Vec<Vec<Point>> {
        let _ = tolerance;
        todo!()
    }
}
