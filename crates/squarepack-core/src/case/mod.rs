//! The input: a `squarepack-case/1` document (format in shared/cases/README.md), read into plain
//! data. Nothing is built here: geometry turns [`DomainSpec`] into a `Domain`, fields turn the
//! field specs into background grids.

use crate::error::{Error, Result};
use crate::expr::Expr;
use crate::mesh::Point;
use crate::params::MeshKind;

pub const FORMAT: &str = "squarepack-case/1";

/// One closed boundary curve, as written in the case.
#[derive(Clone, Debug, PartialEq)]
pub enum LoopSpec {
    /// Closed implicitly; every vertex is a corner.
    Polygon(Vec<Point>),
    Circle { center: Point, radius: f64 },
    /// One closed subpath of SVG path data, y up.
    Svg(String),
}

#[derive(Clone, Debug, PartialEq)]
pub struct DomainSpec {
    pub outer: LoopSpec,
    pub holes: Vec<LoopSpec>,
}

/// A scalar field: the target edge length d(x) of the output mesh.
#[derive(Clone, Debug)]
pub enum SizeSpec {
    Constant(f64),
    Expr(Expr),
    /// A point/cell array of a mesh file (resolved by the Python layer through meshio into
    /// `Samples`); the path is relative to the case file.
    File { path: String, array: String },
    /// Values at scattered points (from a file or a Python caller), interpolated.
    Samples { points: Vec<Point>, values: Vec<f64> },
    /// Values already on the background grid the fields module chose (Python callables).
    Grid(crate::fields::GridValues),
}

/// The desired mesh directionality, a cross (v and its 90° turns are the same).
#[derive(Clone, Debug)]
pub enum DirectionSpec {
    /// From the boundary tangents, smoothed inside.
    Boundary,
    /// Uniform, in degrees from the x axis.
    Angle(f64),
    /// A vector field; only its direction counts.
    VectorExpr(Expr, Expr),
    /// Directions (degrees) at a few points; smooth in between.
    Samples(Vec<(Point, f64)>),
    File { path: String, array: String },
    /// Angles in radians already on the background grid (Python callables, resolved files).
    Grid(crate::fields::GridValues),
}

/// A whole meshing problem.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    pub description: String,
    pub domain: DomainSpec,
    pub size: SizeSpec,
    pub direction: DirectionSpec,
    pub mesh: MeshKind,
}

impl Case {
    /// Read a case from JSON text. `source` names the file in error messages.
    pub fn from_json(text: &str, source: &str) -> Result<Case> {
        parse::case_from_json(text).map_err(|e| e.context(source))
    }
}

mod parse {
    use super::*;

    pub fn case_from_json(_text: &str) -> Result<Case> {
        Err(Error::input("case reader not written yet"))
    }
}
