//! Loop specs of the case (polygon, circle, SVG path) into curves and corner flags.

use crate::case::{CornerRule, CurveSpec, CurveUse, LoopSpec};
use crate::error::{Error, Result};
use crate::geometry::curve::CurveShape;
use crate::geometry::{svg, Curve};
use crate::mesh::Point;
use crate::vec2::{cross, dist, dot};

/// A join between path segments is never a corner where the tangent turns by less than this
/// (radians, = 1°), whatever the [`CornerRule`].
///
/// Measured on the airfoil hole of airfoil_channel.json: its 47 smooth Bézier joins kink by at
/// most 0.0086° (the control points are rounded to 6 decimals), its trailing edge turns by
/// 163.6°. A join the author meant to be smooth is within round-off of 0°, and any kink a
/// mesh should keep is degrees wide, so 1° sits two orders of magnitude above the round-off
/// and well below any drawn corner. The lbracket fillet's tangent joins (exactly 0°) stay smooth.
pub const CORNER_ANGLE: f64 = std::f64::consts::PI / 180.0;

/// Whether a join where the boundary turns by `turn` (radians, its absolute value) is a corner
/// under `rule`. `vertex`: the join is a vertex the caller wrote (of a polygon or a polyline),
/// which `CornerRule::All` makes a corner whatever its turn; a join between path segments
/// (SVG, a chain of named curves) turns by round-off where it was drawn smooth, so it is a
/// corner only beyond [`CORNER_ANGLE`] and, under a feature angle, beyond that angle too: a
/// polygon written as SVG lines has the corners it has as a polygon.
pub fn is_corner(turn: f64, rule: CornerRule, vertex: bool) -> bool {
    match rule {
        CornerRule::All => vertex || turn > CORNER_ANGLE,
        CornerRule::FeatureAngle(deg) => turn > CORNER_ANGLE.max(deg.to_radians()),
    }
}

/// How far the boundary turns (radians, in [0, π]) from the end of `a` into the start of `b`.
pub(crate) fn turn(a: &Curve, b: &Curve) -> f64 {
    let (ta, tb) = (a.tangent(1.0), b.tangent(0.0));
    cross(ta, tb).atan2(dot(ta, tb)).abs()
}

/// Consecutive polygon points closer than this (relative to the extent) are one point.
const DUPLICATE_REL: f64 = 1e-12;

pub(crate) fn extent(pts: &[Point]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pts {
        lo = [lo[0].min(p[0]), lo[1].min(p[1])];
        hi = [hi[0].max(p[0]), hi[1].max(p[1])];
    }
    dist(lo, hi)
}

/// `pts` without consecutive repeats (points closer than `DUPLICATE_REL` of their extent).
fn without_repeats(pts: &[Point]) -> Vec<Point> {
    let tol = DUPLICATE_REL * extent(pts);
    let mut clean: Vec<Point> = Vec::with_capacity(pts.len());
    for p in pts {
        if clean.last().is_none_or(|q| dist(*q, *p) > tol) {
            clean.push(*p);
        }
    }
    clean
}

/// Curves and corner flags of one loop spec, in the input's orientation, its corners by `rule`.
pub(crate) fn loop_curves(spec: &LoopSpec, rule: CornerRule) -> Result<(Vec<Curve>, Vec<bool>)> {
    match spec {
        LoopSpec::Polygon(pts) => {
            if let Some((i, _)) = pts
                .iter()
                .enumerate()
                .find(|(_, p)| !p[0].is_finite() || !p[1].is_finite())
            {
                return Err(Error::input(format!(
                    "polygon point {} is not finite",
                    i + 1
                )));
            }
            let mut clean = without_repeats(pts);
            let tol = DUPLICATE_REL * extent(pts);
            while clean.len() > 1 && dist(clean[0], clean[clean.len() - 1]) <= tol {
                clean.pop();
            }
            if clean.len() < 3 {
                return Err(Error::input(format!(
                    "polygon has {} distinct point(s); at least 3 are needed",
                    clean.len()
                )));
            }
            let n = clean.len();
            let curves: Vec<Curve> = (0..n)
                .map(|i| {
                    Curve::new(CurveShape::Line {
                        a: clean[i],
                        b: clean[(i + 1) % n],
                    })
                })
                .collect();
            let corner = (0..n)
                .map(|i| is_corner(turn(&curves[(i + n - 1) % n], &curves[i]), rule, true))
                .collect();
            Ok((curves, corner))
        }
        LoopSpec::Circle { center, radius } => {
            if !center[0].is_finite() || !center[1].is_finite() || !radius.is_finite() {
                return Err(Error::input("circle centre and radius must be finite"));
            }
            if *radius <= 0.0 {
                return Err(Error::input(format!(
                    "circle radius must be > 0, not {radius}"
                )));
            }
            let pi = std::f64::consts::PI;
            let half = |start: f64| {
                Curve::new(CurveShape::Arc {
                    center: *center,
                    radii: [*radius; 2],
                    rotation: 0.0,
                    start,
                    sweep: pi,
                })
            };
            Ok((vec![half(0.0), half(pi)], vec![false, false]))
        }
        LoopSpec::Chain(chain) => loop_curves(&LoopSpec::Svg(chain_svg(chain)?), rule),
        LoopSpec::Svg(data) => {
            let curves = svg::parse_svg_curves(data)?;
            if curves.iter().any(|c| !c.is_finite()) {
                return Err(Error::input("SVG path has non-finite coordinates"));
            }
            let n = curves.len();
            let corner = (0..n)
                .map(|i| is_corner(turn(&curves[(i + n - 1) % n], &curves[i]), rule, false))
                .collect();
            Ok((curves, corner))
        }
    }
}

/// Junctions of a chain whose ends miss each other by more than this (relative to the loop's
/// extent) are a gap in the loop; closer ends are one point, snapped together.
const JOIN_REL: f64 = 1e-9;

/// Rounding of the coordinates' magnitude a join may carry besides (in units of the machine
/// epsilon): an arc's end evaluated from its centre is some ulps off the end as written.
const JOIN_ULPS: f64 = 1024.0;

/// The exact pieces of one named curve, as written.
pub(crate) fn named_curve_pieces(spec: &CurveSpec) -> Result<Vec<Curve>> {
    match spec {
        CurveSpec::Polyline(pts) => {
            if let Some(i) = pts
                .iter()
                .position(|p| !(p[0].is_finite() && p[1].is_finite()))
            {
                return Err(Error::input(format!(
                    "polyline point {} is not finite",
                    i + 1
                )));
            }
            let clean = without_repeats(pts);
            if clean.len() < 2 {
                return Err(Error::input("polyline has no length"));
            }
            Ok(clean
                .windows(2)
                .map(|w| Curve::new(CurveShape::Line { a: w[0], b: w[1] }))
                .collect())
        }
        CurveSpec::Circle { center, radius } => {
            loop_curves(
                &LoopSpec::Circle {
                    center: *center,
                    radius: *radius,
                },
                CornerRule::All,
            )?;
            // Quarters, not halves: a chain travels as SVG arcs by their ends, and the centre
            // of a half circle is ill-conditioned in its ends (a square root of nearly zero).
            let quarter = std::f64::consts::FRAC_PI_2;
            Ok((0..4)
                .map(|k| {
                    Curve::new(CurveShape::Arc {
                        center: *center,
                        radii: [*radius; 2],
                        rotation: 0.0,
                        start: k as f64 * quarter,
                        sweep: quarter,
                    })
                })
                .collect())
        }
        CurveSpec::Svg(data) if spec.is_closed() => {
            loop_curves(&LoopSpec::Svg(data.clone()), CornerRule::All).map(|(c, _)| c)
        }
        CurveSpec::Svg(data) => {
            let curves = svg::parse_svg_open(data)?;
            if curves.iter().any(|c| !c.is_finite()) {
                return Err(Error::input("SVG path has non-finite coordinates"));
            }
            Ok(curves)
        }
    }
}

/// The pieces of one use of a named curve: as written, or backwards.
pub(crate) fn use_pieces(u: &CurveUse) -> Result<Vec<Curve>> {
    let pieces =
        named_curve_pieces(&u.spec).map_err(|e| e.context(&format!("curve '{}'", u.name)))?;
    Ok(if u.reversed {
        pieces.iter().rev().map(Curve::reversed).collect()
    } else {
        pieces
    })
}

/// A chain of named curves as one closed SVG path of their exact pieces, so that every later
/// step (the local frame, the loop builder) reads it as it reads a loop of format 1. Each
/// curve must start where the previous one ends.
pub(crate) fn chain_svg(chain: &[CurveUse]) -> Result<String> {
    let mut pieces: Vec<(usize, Curve)> = Vec::new();
    for (k, u) in chain.iter().enumerate() {
        pieces.extend(use_pieces(u)?.into_iter().map(|c| (k, c)));
    }
    let ends: Vec<Point> = pieces
        .iter()
        .flat_map(|(_, c)| [c.point(0.0), c.point(1.0)])
        .collect();
    // Far from the origin an arc's ends, computed from its centre, carry the rounding of the
    // coordinates' magnitude: a join is that far apart too.
    let magnitude = ends
        .iter()
        .fold(0.0f64, |m, p| m.max(p[0].abs()).max(p[1].abs()));
    let tol = JOIN_REL * extent(&ends) + JOIN_ULPS * f64::EPSILON * magnitude;
    let mut path = String::new();
    let start = pieces[0].1.point(0.0);
    path.push_str(&format!("M {} {}", start[0], start[1]));
    for (i, (k, c)) in pieces.iter().enumerate() {
        let (next_k, next) = &pieces[(i + 1) % pieces.len()];
        let (end, next_start) = (c.point(1.0), next.point(0.0));
        if dist(end, next_start) > tol {
            let (a, b) = (&chain[*k], &chain[*next_k]);
            return Err(Error::input(format!(
                "curve '{}'{} ends at ({}, {}) but curve '{}'{} starts at ({}, {}); the curves \
                 of a loop must run end to end (prefix a name with '-' to run it backwards)",
                a.name,
                if a.reversed { " (backwards)" } else { "" },
                end[0],
                end[1],
                b.name,
                if b.reversed { " (backwards)" } else { "" },
                next_start[0],
                next_start[1],
            )));
        }
        // Each piece ends exactly where the next starts: the writer uses the next start.
        push_svg_piece(&mut path, &c.shape, next_start);
    }
    path.push_str(" Z");
    Ok(path)
}

/// One piece as an SVG command ending at `end`; Rust prints every f64 so that it reads back
/// to the same number.
fn push_svg_piece(path: &mut String, shape: &CurveShape, end: Point) {
    let pt = |p: Point| format!("{} {}", p[0], p[1]);
    let cmd = match shape {
        CurveShape::Line { .. } => format!(" L {}", pt(end)),
        CurveShape::Quadratic { p } => format!(" Q {} {}", pt(p[1]), pt(end)),
        CurveShape::Cubic { p } => format!(" C {} {} {}", pt(p[1]), pt(p[2]), pt(end)),
        CurveShape::Arc {
            radii,
            rotation,
            sweep,
            ..
        } => format!(
            " A {} {} {} {} {} {}",
            radii[0],
            radii[1],
            rotation.to_degrees(),
            u8::from(sweep.abs() > std::f64::consts::PI),
            u8::from(*sweep > 0.0),
            pt(end)
        ),
    };
    path.push_str(&cmd);
}
