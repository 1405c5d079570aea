//! Loop specs of the case (polygon, circle, SVG path) into curves and corner flags.

use crate::case::LoopSpec;
use crate::error::{Error, Result};
use crate::geometry::curve::CurveShape;
use crate::geometry::{svg, Curve};
use crate::mesh::Point;
use crate::vec2::{cross, dist, dot};

/// An SVG join is a corner where the tangent turns by more than this (radians, = 1°).
///
/// Measured on the airfoil hole of airfoil_channel.json: its 47 smooth Bézier joins kink by at
/// most 0.0086° (the control points are rounded to 6 decimals), its trailing edge turns by
/// 163.6°. A join the author meant to be smooth is within round-off of 0°, and any kink a
/// mesh should keep is degrees wide, so 1° sits two orders of magnitude above the round-off
/// and well below any drawn corner. The lbracket fillet's tangent joins (exactly 0°) stay smooth.
pub const CORNER_ANGLE: f64 = std::f64::consts::PI / 180.0;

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

/// Curves and corner flags of one loop spec, in the input's orientation.
pub(crate) fn loop_curves(spec: &LoopSpec) -> Result<(Vec<Curve>, Vec<bool>)> {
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
            let tol = DUPLICATE_REL * extent(pts);
            let mut clean: Vec<Point> = Vec::with_capacity(pts.len());
            for p in pts {
                if clean.last().is_none_or(|q| dist(*q, *p) > tol) {
                    clean.push(*p);
                }
            }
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
            let curves = (0..n)
                .map(|i| {
                    Curve::new(CurveShape::Line {
                        a: clean[i],
                        b: clean[(i + 1) % n],
                    })
                })
                .collect();
            Ok((curves, vec![true; n]))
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
        LoopSpec::Svg(data) => {
            let curves = svg::parse_svg_curves(data)?;
            if curves.iter().any(|c| !c.is_finite()) {
                return Err(Error::input("SVG path has non-finite coordinates"));
            }
            let n = curves.len();
            let corner = (0..n)
                .map(|i| {
                    let (a, b) = (curves[(i + n - 1) % n].tangent(1.0), curves[i].tangent(0.0));
                    cross(a, b).atan2(dot(a, b)).abs() > CORNER_ANGLE
                })
                .collect();
            Ok((curves, corner))
        }
    }
}
