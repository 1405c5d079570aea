//! The inner edge of a boundary layer: the wall loop offset into the domain by the layer's
//! thickness, as a polygon whose every vertex knows the wall position beneath it.

use crate::error::{Error, Result};
use crate::geometry::{CurveShape, Loop};
use crate::mesh::Point;
use crate::vec2::{add, cross, dot, rotate, scale, sub};

/// The fan around a reflex corner turns by at most this much per polygon side (radians): at
/// 10° the arc's chords lie within 0.4% of the thickness of the true arc, finer than any
/// packing spacing puts nodes on it.
const FAN_STEP: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// The fan around a reflex corner has a node of the inner edge at least every this much turn
/// (radians), and an even number of such stretches: its first row is made of pairs of wedges on
/// the corner, so each first-row quad there has at most twice this angle at the corner.
const FAN_NODE_STEP: f64 = 30.0 * std::f64::consts::PI / 180.0;

/// A reflex corner turning by less than this (radians) gets no fan: its column is the bisector,
/// where the two sides' offsets, extended, meet; the quads beside it lean by at most half this.
const FAN_MIN_TURN: f64 = 40.0 * std::f64::consts::PI / 180.0;

/// A corner where the domain's interior angle is below this (radians) has no room for rows: the
/// two sides' offsets meet further out than three thicknesses.
const MIN_INTERIOR_ANGLE: f64 = 30.0 * std::f64::consts::PI / 180.0;

/// The offset polygon, in the wall loop's direction (the domain on its left too).
#[derive(Clone, Debug)]
pub(crate) struct Offset {
    /// The polygon's vertices.
    pub points: Vec<Point>,
    /// The wall's arc length beneath each vertex: non-decreasing along the polygon, in [0, L).
    pub foot: Vec<f64>,
    /// The arc lengths of the wall's corners: each must be a wall node of the layer.
    pub corners: Vec<f64>,
    /// The arc lengths of the corners the offset fans around (reflex for the domain).
    pub fans: Vec<f64>,
    /// The vertices that must be nodes of the inner edge: where the two sides' offsets meet
    /// at a wall corner the domain turns into, and every [`FAN_NODE_STEP`] around a fan. They
    /// are its corners, whatever the domain's corner rule says of its other vertices.
    pub corner_points: Vec<Point>,
    /// The wall loop's length.
    pub length: f64,
}

/// `wall` offset by `thickness` to its left, sampled every `spacing` along its curves (a line
/// once). A corner the domain turns into (interior angle < 180°) gets the two offsets' meeting
/// point, the samples beyond it dropped; a corner the domain turns around (interior angle >
/// 180° + [`FAN_MIN_TURN`]) a fan of arcs about it, a shallower one the meeting point of the
/// two offsets extended. `corner[i]` of the loop says which joins are corners; the
/// others are smooth and get the meeting point of their (nearly parallel) offsets.
pub(crate) fn offset_loop(wall: &Loop, thickness: f64, spacing: f64) -> Result<Offset> {
    let n = wall.curves.len();
    let mut out = Offset {
        points: Vec::new(),
        foot: Vec::new(),
        corners: Vec::new(),
        fans: Vec::new(),
        corner_points: Vec::new(),
        length: wall.length(),
    };
    // Points a join put there; a side too short for the layer would have to drop one.
    let mut fixed: Vec<bool> = Vec::new();
    let mut first_join = None;
    let mut s0 = 0.0;
    for i in 0..n {
        let curve = &wall.curves[i];
        let c = curve.point(0.0);
        let t_in = wall.curves[(i + n - 1) % n].tangent(1.0);
        let t_out = curve.tangent(0.0);
        let (n_in, n_out) = (left(t_in), left(t_out));
        let turn = cross(t_in, t_out).atan2(dot(t_in, t_out));
        let is_corner = wall.corner.get(i).copied().unwrap_or(false);
        if is_corner {
            out.corners.push(s0);
        }
        if turn > std::f64::consts::PI - MIN_INTERIOR_ANGLE {
            return Err(Error::input(format!(
                "the corner at ({}, {}) is too sharp for a boundary layer: its interior angle is {:.1}°, under {:.0}°",
                c[0],
                c[1],
                (std::f64::consts::PI - turn).to_degrees(),
                MIN_INTERIOR_ANGLE.to_degrees()
            )));
        }
        let mut skip_until_past: Option<(Point, Point)> = None;
        if is_corner && turn < -FAN_MIN_TURN {
            out.fans.push(s0);
            let stretches = 2 * ((-turn) / (2.0 * FAN_NODE_STEP)).ceil().max(1.0) as usize;
            let per_stretch = ((-turn) / stretches as f64 / FAN_STEP).ceil().max(1.0) as usize;
            let steps = stretches * per_stretch;
            for j in 0..=steps {
                let nj = rotate(n_in, turn * j as f64 / steps as f64);
                let q = add(c, scale(nj, thickness));
                push(&mut out, &mut fixed, q, s0, true);
                if j % per_stretch == 0 {
                    out.corner_points.push(q);
                }
            }
        } else {
            let m = add(
                c,
                scale(add(n_in, n_out), thickness / (1.0 + dot(n_in, n_out))),
            );
            if i > 0 {
                swallow(&mut out, &mut fixed, m, t_in, thickness)?;
            } else {
                first_join = Some((m, t_in));
            }
            push(&mut out, &mut fixed, m, s0, true);
            if is_corner {
                out.corner_points.push(m);
            }
            skip_until_past = Some((m, t_out));
        }
        let len = curve.length();
        let samples = match curve.shape {
            CurveShape::Line { .. } => 1,
            _ => ((len / spacing).ceil() as usize).max(2),
        };
        for k in 1..samples {
            let s = len * k as f64 / samples as f64;
            let t = curve.param_at_length(s);
            let q = add(curve.point(t), scale(left(curve.tangent(t)), thickness));
            if let Some((m, dir)) = skip_until_past {
                if dot(sub(q, m), dir) <= 1e-9 * thickness {
                    continue;
                }
                skip_until_past = None;
            }
            push(&mut out, &mut fixed, q, s0 + s, false);
        }
        s0 += len;
    }
    if let Some((m, t_in)) = first_join {
        // The samples at the end of the loop come before the first join.
        let first = (out.points.remove(0), out.foot.remove(0), fixed.remove(0));
        swallow(&mut out, &mut fixed, m, t_in, thickness)?;
        out.points.insert(0, first.0);
        out.foot.insert(0, first.1);
        fixed.insert(0, first.2);
    }
    Ok(out)
}

/// The unit normal to the left of a unit tangent: into the domain.
fn left(t: Point) -> Point {
    [-t[1], t[0]]
}

fn push(out: &mut Offset, fixed: &mut Vec<bool>, p: Point, foot: f64, is_fixed: bool) {
    out.points.push(p);
    out.foot.push(foot);
    fixed.push(is_fixed);
}

/// Drops the last samples lying beyond `m` along `dir` (the incoming side's offset runs past
/// the point where it meets the next side's); a join's point among them means the side between
/// two corners is too short for the layer.
fn swallow(
    out: &mut Offset,
    fixed: &mut Vec<bool>,
    m: Point,
    dir: Point,
    thickness: f64,
) -> Result<()> {
    while let Some(&q) = out.points.last() {
        if dot(sub(q, m), dir) < -1e-9 * thickness {
            break;
        }
        if fixed.last().copied().unwrap_or(false) {
            return Err(Error::input(format!(
                "the side ending near ({}, {}) is too short for a boundary layer this thick: the rows from its two ends would cross",
                m[0], m[1]
            )));
        }
        out.points.pop();
        out.foot.pop();
        fixed.pop();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::{CornerRule, DomainSpec, LoopSpec};
    use crate::geometry::Domain;

    fn outer(points: &[Point]) -> Loop {
        let spec = DomainSpec {
            outer: LoopSpec::Polygon(points.to_vec()),
            holes: Vec::new(),
            corners: CornerRule::default(),
        };
        Domain::build(&spec).expect("a domain").loops.remove(0)
    }

    #[test]
    fn a_square_offsets_to_the_square_inside_its_corners_at_the_corners() {
        let wall = outer(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]);
        let o = offset_loop(&wall, 0.25, 0.1).expect("an offset");
        assert_eq!(o.points.len(), 4);
        for (p, f) in o.points.iter().zip(&o.foot) {
            let c = wall.point_at(*f);
            assert!(
                (p[0] - c[0]).abs() == 0.25 && (p[1] - c[1]).abs() == 0.25,
                "{p:?} over {c:?}"
            );
        }
        assert_eq!(o.corner_points.len(), 4);
        assert!(o.fans.is_empty());
    }

    #[test]
    fn a_reentrant_corner_fans_in_an_even_number_of_stretches_of_at_most_30_degrees() {
        // An L: the corner at (1, 1) turns the wall away from the domain by 90°.
        let wall = outer(&[
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ]);
        let o = offset_loop(&wall, 0.1, 0.05).expect("an offset");
        assert_eq!(o.fans.len(), 1);
        let around: Vec<&Point> = o
            .points
            .iter()
            .zip(&o.foot)
            .filter(|(_, &f)| f == o.fans[0])
            .map(|(p, _)| p)
            .collect();
        for p in &around {
            assert!(((p[0] - 1.0).hypot(p[1] - 1.0) - 0.1).abs() < 1e-12);
        }
        // Nodes at both ends and every 30° or less, an even number of stretches: 90° in 4.
        let nodes = o
            .corner_points
            .iter()
            .filter(|q| around.contains(q))
            .count();
        assert_eq!(nodes, 5);
    }

    #[test]
    fn a_corner_sharper_than_30_degrees_is_refused() {
        let wall = outer(&[[0.0, 0.0], [2.0, 0.0], [0.0, 0.4]]);
        let e = offset_loop(&wall, 0.01, 0.01).expect_err("refused");
        assert!(e.to_string().contains("too sharp"), "{e}");
    }
}
