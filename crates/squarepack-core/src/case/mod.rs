//! The input: a `squarepack-case/1` or `/2` document (format in `docs/case-format.md`), read
//! into plain data. Nothing is built here: geometry turns [`DomainSpec`] into a `Domain`, fields turn the
//! field specs into background grids.

use crate::error::{Error, Result};
use crate::expr::Expr;
use crate::grid::GridValues;
use crate::mesh::Point;
use crate::params::MeshKind;
use std::path::Path;

mod json;
mod layers;
mod metric;
mod parse;
mod parse_v2;
mod regions;

pub use layers::{loop_name, loop_names, LayerRows, LayerSpec, MAX_LAYERS};
pub use metric::{positive_definite, MetricSpec};
pub use regions::{CurveSpec, CurveUse, RegionSpec, RegionsSpec};

/// The `format` of a one-face document (an outer loop and its holes).
pub const FORMAT: &str = "squarepack-case/1";
/// The `format` of a document of named curves and regions built from them.
pub const FORMAT_V2: &str = "squarepack-case/2";

/// One closed boundary curve, as written in the case.
#[derive(Clone, Debug, PartialEq)]
pub enum LoopSpec {
    /// Closed implicitly; a vertex is a corner where the domain's [`CornerRule`] says so.
    Polygon(Vec<Point>),
    /// A circle (one corner-free loop).
    Circle {
        /// Centre.
        center: Point,
        /// Radius, > 0.
        radius: f64,
    },
    /// One closed subpath of SVG path data, y up.
    Svg(String),
    /// Named curves end to end (format 2): each runs as written, or backwards.
    Chain(Vec<CurveUse>),
}

/// The domain as written: an outer loop and the holes inside it, in case order.
#[derive(Clone, Debug, PartialEq)]
pub struct DomainSpec {
    /// The outer boundary (loop 0).
    pub outer: LoopSpec,
    /// The holes (loops 1..), each strictly inside the outer loop and apart from the others.
    pub holes: Vec<LoopSpec>,
    /// Which polygon vertices and path joins are corners (`"corners"` in the case).
    pub corners: CornerRule,
}

/// The feature angle a case gets when it names none (degrees).
///
/// A drawn part's corners turn by 45° or more (an octagon's), while an outline sampled from a
/// smooth curve turns by less at each vertex wherever it is resolved at all: a NACA 0012
/// airfoil of 100 cosine-spaced points turns by about 20° at its nose vertex, a circle of 12
/// points by 30°. 30° keeps both apart.
pub const DEFAULT_FEATURE_ANGLE: f64 = 30.0;

/// Which vertices of a polygon (and joins between path segments, and vertices of a polyline
/// curve) are corners: a corner gets a node of its own, and the boundary between two corners
/// is one smooth stretch whose nodes the size field places along it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CornerRule {
    /// A corner where the boundary turns by more than this many degrees, in (0, 180).
    FeatureAngle(f64),
    /// Every polygon and polyline vertex is a corner (path joins: wherever they turn at all).
    All,
}

impl Default for CornerRule {
    fn default() -> CornerRule {
        CornerRule::FeatureAngle(DEFAULT_FEATURE_ANGLE)
    }
}

impl CornerRule {
    /// The rule of a feature angle in degrees; `what` names the value in the message (e.g.
    /// `"corners"`). Refuses an angle that is not finite or not in (0, 180).
    pub fn feature_angle(degrees: f64, what: &str) -> Result<CornerRule> {
        if degrees.is_finite() && degrees > 0.0 && degrees < 180.0 {
            Ok(CornerRule::FeatureAngle(degrees))
        } else {
            Err(Error::input(format!(
                "\"{what}\" must be a feature angle in degrees, finite and in (0, 180), or \"all\"; got {degrees}"
            )))
        }
    }
}

/// A scalar field: the target edge length d(x) of the output mesh.
#[derive(Clone, Debug, PartialEq)]
pub enum SizeSpec {
    /// The same d everywhere.
    Constant(f64),
    /// d(x, y) as an expression.
    Expr(Expr),
    /// A point/cell array of a mesh file (resolved by the Python layer through meshio into
    /// `Samples`); the path is relative to the case file.
    File {
        /// The mesh file, relative to the case file.
        path: String,
        /// The name of the point or cell array in it.
        array: String,
    },
    /// Values at scattered points (from a file or a Python caller), interpolated.
    Samples {
        /// Where the values are given.
        points: Vec<Point>,
        /// d at each of `points`.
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
    /// An array of a mesh file (resolved by the Python layer into `Grid` values).
    File {
        /// The mesh file, relative to the case file.
        path: String,
        /// The name of the point or cell array in it.
        array: String,
    },
    /// Angles in radians already on the background grid (Python callables, resolved files).
    Grid(GridValues),
}

/// A whole meshing problem.
#[derive(Clone, Debug)]
pub struct Case {
    /// Names the case in messages and output (the file stem when the document has none).
    pub name: String,
    /// Free text from the case, for people.
    pub description: String,
    /// The domain to mesh: for a case of regions, the boundary of their union (its loops as
    /// [`LoopSpec::Chain`]s, the largest taken as the outer one when it is built).
    pub domain: DomainSpec,
    /// The regions of a format-2 case (`None` for one face): the curves, the regions built from
    /// them, each with its own fields or the case's (`size`, `direction` below).
    pub regions: Option<RegionsSpec>,
    /// The target edge length d(x).
    pub size: SizeSpec,
    /// The direction cross v(x).
    pub direction: DirectionSpec,
    /// The mesh kind the case asks for (`Params::mesh` overrides it).
    pub mesh: MeshKind,
    /// Rows of thin quads along wall loops (`boundary_layers`; one-face cases only), in case
    /// order.
    pub boundary_layers: Vec<LayerSpec>,
    /// Anisotropic sizes (`metric`, or `size` along and across; one-face cases only): when
    /// given, the mesh follows it, and `size` and `direction` are what [`MetricSpec`] says.
    pub metric: Option<MetricSpec>,
    /// Where the case came from (its file, or the source name given to [`Case::from_json`]):
    /// the errors found in it later — its geometry, its fields — start with it, as the errors of
    /// reading it do. Empty for no prefix.
    pub source: String,
}

impl Case {
    /// Read a case from JSON text. `source` names the file in error messages; the name
    /// defaults to "case" when the document has none.
    pub fn from_json(text: &str, source: &str) -> Result<Case> {
        let mut case = parse::case_from_json(text, "case").map_err(|e| e.context(source))?;
        case.source = source.to_string();
        Ok(case)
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
        let mut case = parse::case_from_json(&text, &stem).map_err(|e| e.context(&source))?;
        case.source = source;
        Ok(case)
    }

    /// `error`, about this case, prefixed with where the case came from (`plate.json: hole 1
    /// crosses the outer loop`); unchanged when the case has no source.
    pub fn locate(&self, error: Error) -> Error {
        if self.source.is_empty() {
            error
        } else {
            error.context(&self.source)
        }
    }
}
