//! The input: a `squarepack-case/1` document (format in shared/cases/README.md), read into plain
//! data. Nothing is built here: geometry turns [`DomainSpec`] into a `Domain`, fields turn the
//! field specs into background grids.

use crate::error::{Error, Result};
use crate::expr::Expr;
use crate::grid::GridValues;
use crate::mesh::Point;
use crate::params::MeshKind;
use std::path::Path;

mod json;
mod parse;

pub const FORMAT: &str = "squarepack-case/1";

/// One closed boundary curve, as written in the case.
#[derive(Clone, Debug, PartialEq)]
pub enum LoopSpec {
    /// Closed implicitly; every vertex is a corner.
    Polygon(Vec<Point>),
    Circle {
        center: Point,
        radius: f64,
    },
    /// One closed subpath of SVG path data, y up.
    Svg(String),
}

#[derive(Clone, Debug, PartialEq)]
pub struct DomainSpec {
    pub outer: LoopSpec,
    pub holes: Vec<LoopSpec>,
}

/// A scalar field: the target edge length d(x) of the output mesh.
#[derive(Clone, Debug, PartialEq)]
pub enum SizeSpec {
    Constant(f64),
    Expr(Expr),
    /// A point/cell array of a mesh file (resolved by the Python layer through meshio into
    /// `Samples`); the path is relative to the case file.
    File {
        path: String,
        array: String,
    },
    /// Values at scattered points (from a file or a Python caller), interpolated.
    Samples {
        points: Vec<Point>,
        values: Vec<f64>,
    },
    /// Values already on the background grid the fields module chose (Python callables).
    Grid(GridValues),
}

/// The desired mesh directionality, a cross (v and its 90° turns are the same).
#[derive(Clone, Debug, PartialEq)]
pub enum DirectionSpec {
    /// From the boundary tangents, smoothed inside.
    Boundary,
    /// Uniform, in degrees from the x axis.
    Angle(f64),
    /// A vector field; only its direction counts.
    VectorExpr(Expr, Expr),
    /// Directions (degrees) at a few points; smooth in between.
    Samples(Vec<(Point, f64)>),
    File {
        path: String,
        array: String,
    },
    /// Angles in radians already on the background grid (Python callables, resolved files).
    Grid(GridValues),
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
    /// Read a case from JSON text. `source` names the file in error messages; the name
    /// defaults to "case" when the document has none.
    pub fn from_json(text: &str, source: &str) -> Result<Case> {
        parse::case_from_json(text, "case").map_err(|e| e.context(source))
    }

    /// Read a case file. Errors start with the path; the name defaults to the file stem.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Case> {
        let path = path.as_ref();
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::input(format!("{source}: cannot read the case file: {e}")))?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| "case".to_string());
        parse::case_from_json(&text, &stem).map_err(|e| e.context(&source))
    }
}
