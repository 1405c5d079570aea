//! Per-element shape: ε_g's r/R, scaled Jacobian, corner angles, and the validity class.

use crate::mesh::Point;
use crate::polygon::corner_sine;
use crate::vec2::{cross, dot, mean, norm, sub};
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

/// |area| below this times the longest side squared is no element at all.
pub(super) const DEGENERATE_REL: f64 = 1e-10;
/// A corner whose scaled Jacobian is at most this is not strictly convex (180° or reflex).
const CONVEX_EPS: f64 = 1e-12;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Class {
    Ok,
    Degenerate,
    Inverted,
    Nonconvex,
}

#[derive(Clone, Copy, Debug)]
pub(super) struct QuadShape {
    /// 1/√2 − r/R (eq. 8 of the paper).
    pub g: f64,
    pub scaled_jacobian: f64,
    pub angle_dev_max: f64,
    pub angle_dev_sum: f64,
    /// Signed area, positive for the mesh's orientation.
    pub area: f64,
    /// Interior corner angles in (0, 2π), radians, in the mesh's orientation.
    pub angles: [f64; 4],
    pub class: Class,
}

#[derive(Clone, Copy, Debug)]
pub(super) struct TriShape {
    pub angle_min: f64,
    pub angle_max: f64,
    pub area: f64,
    /// Interior corner angles in (0, 2π), radians, in the mesh's orientation.
    pub angles: [f64; 3],
    pub class: Class,
}

/// Shoelace area of a polygon.
pub(super) fn signed_area(p: &[Point]) -> f64 {
    let n = p.len();
    0.5 * (0..n).map(|k| cross(p[k], p[(k + 1) % n])).sum::<f64>()
}

/// A quad's aspect ratio: the longer of its two mean side lengths (sides 0 and 2, sides 1 and
/// 3) over the shorter; 1 for a square, h/w for a w × h rectangle, infinite for a collapsed one.
pub(crate) fn aspect_ratio(p: &[Point; 4]) -> f64 {
    let side = |k: usize| norm(sub(p[(k + 1) % 4], p[k]));
    let (a, b) = (0.5 * (side(0) + side(2)), 0.5 * (side(1) + side(3)));
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    if lo > 0.0 {
        hi / lo
    } else {
        f64::INFINITY
    }
}

/// The share of elements whose edge lengths in the metric at their centroid are all within
/// [`super::SIZE_RANGE`]: a quad's two mean side lengths (sides 0 and 2, sides 1 and 3, as
/// [`aspect_ratio`] pairs them), a triangle's three edges.
pub(super) fn metric_in_band(
    points: &[Point],
    quads: &[[u32; 4]],
    triangles: &[[u32; 3]],
    metric: &(dyn Fn(Point) -> crate::fields::Tensor + Sync),
) -> f64 {
    use rayon::prelude::*;
    let (lo, hi) = super::SIZE_RANGE;
    let inside = |l: f64| (lo..=hi).contains(&l);
    let centroid = |p: &[Point]| mean(p.iter().copied());
    let length = |m, a: Point, b: Point| crate::fields::metric_length(m, sub(b, a));
    let quads_in = quads
        .par_iter()
        .filter(|q| {
            let p = q.map(|i| points[i as usize]);
            let m = metric(centroid(&p));
            let side = |k: usize| length(m, p[k], p[(k + 1) % 4]);
            inside(0.5 * (side(0) + side(2))) && inside(0.5 * (side(1) + side(3)))
        })
        .count();
    let triangles_in = triangles
        .par_iter()
        .filter(|t| {
            let p = t.map(|i| points[i as usize]);
            let m = metric(centroid(&p));
            (0..3).all(|k| inside(length(m, p[k], p[(k + 1) % 3])))
        })
        .count();
    (quads_in + triangles_in) as f64 / (quads.len() + triangles.len()).max(1) as f64
}

fn circumradius(a: Point, b: Point, c: Point) -> f64 {
    let twice_area = cross(sub(b, a), sub(c, a)).abs();
    if twice_area == 0.0 {
        return f64::INFINITY;
    }
    norm(sub(b, a)) * norm(sub(c, b)) * norm(sub(a, c)) / (2.0 * twice_area)
}

/// NaN coordinates count as degenerate too, not as fine.
fn degenerate_area(area: f64, longest: f64) -> bool {
    area.is_nan() || area.abs() <= DEGENERATE_REL * longest * longest
}

fn has_repeat(v: &[u32]) -> bool {
    (0..v.len()).any(|i| v[i + 1..].contains(&v[i]))
}

/// `orient` is +1 for a counter-clockwise mesh and −1 for a clockwise one, so a mesh written
/// the other way round by another mesher is not reported as entirely inverted.
pub(super) fn quad(points: &[Point], v: &[u32; 4], orient: f64) -> QuadShape {
    let p = v.map(|i| points[i as usize]);
    let area = orient * signed_area(&p);
    let side = |k: usize| sub(p[(k + 1) % 4], p[k]);
    let len: [f64; 4] = std::array::from_fn(|k| norm(side(k)));
    let longest = len.iter().copied().fold(0.0, f64::max);

    // Corner k between the side to the next vertex and the side to the previous one; with the
    // mesh's orientation a convex corner has a positive cross product.
    let mut sj = [0.0f64; 4];
    let mut angle = [0.0f64; 4];
    for k in 0..4 {
        let u = side(k);
        let w = sub(p[(k + 3) % 4], p[k]);
        let c = orient * cross(u, w);
        // The scaled Jacobian at corner k; a corner with a zero-length side counts as flat
        // (the area test then calls the quad degenerate).
        sj[k] = corner_sine(u, w).map_or(0.0, |s| orient * s);
        let a = c.atan2(dot(u, w));
        angle[k] = if a < 0.0 { a + 2.0 * PI } else { a };
    }

    let negative = sj.iter().filter(|&&s| s < -CONVEX_EPS).count();
    let not_convex = sj.iter().filter(|&&s| s <= CONVEX_EPS).count();
    // A simple quad has at most one reflex corner; two or more means it crosses itself (a
    // bowtie can have no net area at all) or runs against the mesh's orientation.
    let class = if has_repeat(v) {
        Class::Degenerate
    } else if negative >= 2 {
        Class::Inverted
    } else if degenerate_area(area, longest) {
        Class::Degenerate
    } else if area < 0.0 {
        Class::Inverted
    } else if not_convex >= 1 {
        Class::Nonconvex
    } else {
        Class::Ok
    };

    // The paper's r_k is only defined for a convex quad; anything else scores the worst g.
    let ratio = if class == Class::Ok {
        let r = (0..4)
            .map(|k| {
                // cot(θ/2) = (1 + cos θ) / sin θ, here from the unscaled cross and dot.
                let cot_half = |j: usize| {
                    let u = side(j);
                    let w = sub(p[(j + 3) % 4], p[j]);
                    (len[j] * len[(j + 3) % 4] + dot(u, w)) / (orient * cross(u, w))
                };
                len[k] / (cot_half(k) + cot_half((k + 1) % 4))
            })
            .fold(f64::INFINITY, f64::min);
        let big_r = (0..4)
            .map(|drop| {
                // The triple without vertex `drop`, in cyclic order.
                let t = |j: usize| p[(drop + j) % 4];
                circumradius(t(1), t(2), t(3))
            })
            .fold(0.0, f64::max);
        r / big_r
    } else {
        0.0
    };

    let dev = angle.map(|a| (a - FRAC_PI_2).abs().to_degrees());
    QuadShape {
        g: FRAC_1_SQRT_2 - ratio,
        scaled_jacobian: sj.iter().copied().fold(f64::INFINITY, f64::min),
        angle_dev_max: dev.iter().copied().fold(0.0, f64::max),
        angle_dev_sum: dev.iter().sum(),
        area,
        angles: angle,
        class,
    }
}

pub(super) fn triangle(points: &[Point], v: &[u32; 3], orient: f64) -> TriShape {
    let p = v.map(|i| points[i as usize]);
    let area = orient * signed_area(&p);
    let longest = (0..3)
        .map(|k| norm(sub(p[(k + 1) % 3], p[k])))
        .fold(0.0, f64::max);
    let class = if has_repeat(v) || degenerate_area(area, longest) {
        Class::Degenerate
    } else if area < 0.0 {
        Class::Inverted
    } else {
        Class::Ok
    };
    let angles: [f64; 3] = std::array::from_fn(|k| {
        let u = sub(p[(k + 1) % 3], p[k]);
        let w = sub(p[(k + 2) % 3], p[k]);
        let a = (orient * cross(u, w)).atan2(dot(u, w));
        if a < 0.0 {
            a + 2.0 * PI
        } else {
            a
        }
    });
    // Shape statistics are for the triangle as drawn, whichever way round it runs.
    let unsigned = angles.map(|a| a.min(2.0 * PI - a).to_degrees());
    TriShape {
        angle_min: unsigned.iter().copied().fold(f64::INFINITY, f64::min),
        angle_max: unsigned.iter().copied().fold(0.0, f64::max),
        area,
        angles,
        class,
    }
}

/// Sum of the element corner angles at each node, radians: 2π inside, π on a straight
/// boundary, the domain's corner angle at a corner.
pub(super) fn corner_angle_sums(
    n_nodes: usize,
    quads: &[[u32; 4]],
    quad_shapes: &[QuadShape],
    triangles: &[[u32; 3]],
    tri_shapes: &[TriShape],
) -> Vec<f64> {
    let mut sums = vec![0.0; n_nodes];
    for (v, s) in quads.iter().zip(quad_shapes) {
        for k in 0..4 {
            sums[v[k] as usize] += s.angles[k];
        }
    }
    for (v, s) in triangles.iter().zip(tri_shapes) {
        for k in 0..3 {
            sums[v[k] as usize] += s.angles[k];
        }
    }
    sums
}

#[cfg(test)]
mod tests {
    use super::*;

    const CCW: f64 = 1.0;

    #[test]
    fn unit_square_is_ideal() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let q = quad(&pts, &[0, 1, 2, 3], CCW);
        assert!(q.g.abs() < 1e-15);
        assert!((q.scaled_jacobian - 1.0).abs() < 1e-15);
        assert!(q.angle_dev_max < 1e-12);
        assert_eq!(q.class, Class::Ok);
        assert!((q.area - 1.0).abs() < 1e-15);
    }

    #[test]
    fn rhombus_has_the_textbook_scaled_jacobian() {
        // 60°/120° rhombus: scaled Jacobian sin 60°, incircle r = h/2, R = circumradius of the
        // equilateral half = 1/√3 (side 1).
        let s = 3f64.sqrt() / 2.0;
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.5, s], [0.5, s]];
        let q = quad(&pts, &[0, 1, 2, 3], CCW);
        assert!((q.scaled_jacobian - s).abs() < 1e-12);
        assert!((q.angle_dev_max - 30.0).abs() < 1e-9);
        // R: the obtuse triple (0,1,2) has the largest circumcircle: sides 1, 1, √3, area s/2.
        let big_r = 3f64.sqrt() / (4.0 * s / 2.0);
        let r = s / 2.0;
        assert!((q.g - (FRAC_1_SQRT_2 - r / big_r)).abs() < 1e-12);
    }

    #[test]
    fn clockwise_mesh_orientation_is_honoured() {
        let pts = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]];
        assert_eq!(quad(&pts, &[0, 1, 2, 3], -1.0).class, Class::Ok);
        assert_eq!(quad(&pts, &[0, 1, 2, 3], 1.0).class, Class::Inverted);
    }

    #[test]
    fn bowtie_is_inverted_and_collapsed_quad_degenerate() {
        let bow = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert_eq!(quad(&bow, &[0, 1, 2, 3], CCW).class, Class::Inverted);
        let flat = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]];
        assert_eq!(quad(&flat, &[0, 1, 2, 3], CCW).class, Class::Degenerate);
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert_eq!(quad(&pts, &[0, 1, 2, 2], CCW).class, Class::Degenerate);
    }

    #[test]
    fn triangle_angles() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        let t = triangle(&pts, &[0, 1, 2], CCW);
        assert!((t.angle_min - 45.0).abs() < 1e-12 && (t.angle_max - 90.0).abs() < 1e-12);
        assert_eq!(triangle(&pts, &[0, 2, 1], CCW).class, Class::Inverted);
    }
}
