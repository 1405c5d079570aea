//! The corner sine of a polygon: sin of the angle at a corner, which is also the corner's scaled
//! Jacobian (the Jacobian of the bilinear map there over the product of its two side lengths).
//! One formula for the split's untangling, the smoothing's acceptance test and the quality
//! report's scaled Jacobian. A leaf like [`crate::vec2`], so topology and quality share it.

use crate::mesh::Point;
use crate::vec2::{cross, norm2, sub};

/// The sine of the corner between side `a` (to the next vertex) and side `b` (to the previous
/// one), positive when the corner turns counter-clockwise: `a × b / (|a| |b|)`. `None` when a
/// side has no length (or a coordinate is NaN); each caller says what such a corner counts as.
#[inline]
pub fn corner_sine(a: Point, b: Point) -> Option<f64> {
    corner_sine_of_lengths(a, b, norm2(a), norm2(b))
}

/// [`corner_sine`] with the squared side lengths `a2 = |a|²` and `b2 = |b|²` already known (a
/// walk round a polygon measures each side once for its two corners). Given the same `a2` and
/// `b2`, the same bits as [`corner_sine`]: one square root of their product, no `hypot`.
#[inline]
pub fn corner_sine_of_lengths(a: Point, b: Point, a2: f64, b2: f64) -> Option<f64> {
    let s = (a2 * b2).sqrt();
    if s > 0.0 {
        Some(cross(a, b) / s)
    } else {
        None
    }
}

/// What a corner with a zero-length side counts as in [`min_corner_sine`]: worse than any real
/// corner, since the element has collapsed there.
const COLLAPSED_CORNER: f64 = -1.0;

/// Smallest corner sine of a counter-clockwise polygon: 1 for a rectangle, ≤ 0 once a corner
/// is flat or reflex — for a bilinear quad exactly when its Jacobian stops being positive
/// everywhere, which is what "inverted" means for the solver downstream. +∞ for no corners.
pub fn min_corner_sine(poly: &[Point]) -> f64 {
    let n = poly.len();
    if n == 0 {
        return f64::INFINITY;
    }
    if let Ok(quad) = <&[Point; 4]>::try_from(poly) {
        return min_corner_sine_quad(quad);
    }
    // Walked round once, each side's squared length carried to the next corner: |p − c|² is
    // |c − p|² bit for bit, so the values are those of measuring both sides at every corner,
    // with one length and no index division per corner (the inner loop of the smoothing).
    let mut into = norm2(sub(poly[0], poly[n - 1]));
    let mut worst = f64::INFINITY;
    for i in 0..n {
        let (p, c) = (poly[if i == 0 { n - 1 } else { i - 1 }], poly[i]);
        let q = poly[if i + 1 == n { 0 } else { i + 1 }];
        let (a, b) = (sub(q, c), sub(p, c));
        let out = norm2(a);
        let sine = corner_sine_of_lengths(a, b, out, into).unwrap_or(COLLAPSED_CORNER);
        worst = worst.min(sine);
        into = out;
    }
    worst
}

/// [`min_corner_sine`] of a quad, unrolled: the same operations in the same order, so the same
/// bits, without the index arithmetic and loop of the general polygon (the smoothing evaluates
/// this for every element of every node of every sweep, which makes it a visible share of a
/// whole run).
#[inline]
fn min_corner_sine_quad(p: &[Point; 4]) -> f64 {
    // Sides p0→p1, p1→p2, p2→p3, p3→p0 and their squared lengths.
    let e = [
        sub(p[1], p[0]),
        sub(p[2], p[1]),
        sub(p[3], p[2]),
        sub(p[0], p[3]),
    ];
    let l = [norm2(e[0]), norm2(e[1]), norm2(e[2]), norm2(e[3])];
    // Corner i: a = p[i+1] − p[i] (side i), b = p[i−1] − p[i] (minus side i−1).
    let corner = |i: usize, j: usize| {
        let b = sub(p[j], p[i]);
        corner_sine_of_lengths(e[i], b, l[i], norm2(b)).unwrap_or(COLLAPSED_CORNER)
    };
    f64::INFINITY
        .min(corner(0, 3))
        .min(corner(1, 0))
        .min(corner(2, 1))
        .min(corner(3, 2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_is_one_and_bowtie_negative() {
        let rect = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]];
        assert_eq!(min_corner_sine(&rect), 1.0);
        let bow = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(min_corner_sine(&bow) < 0.0);
        let collapsed = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert_eq!(min_corner_sine(&collapsed), COLLAPSED_CORNER);
    }

    #[test]
    fn quad_and_general_walk_agree_bit_for_bit() {
        let q = [[0.1, -0.2], [1.3, 0.05], [1.1, 0.9], [-0.07, 1.21]];
        // The unrolled quad against a plain walk over its four corners.
        let looped = (0..4)
            .map(|i| {
                let (p, c, n) = (q[(i + 3) % 4], q[i], q[(i + 1) % 4]);
                corner_sine(sub(n, c), sub(p, c)).unwrap()
            })
            .fold(f64::INFINITY, f64::min);
        assert_eq!(min_corner_sine(&q).to_bits(), looped.to_bits());
        let tri = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert!((min_corner_sine(&tri) - 0.5f64.sqrt()).abs() < 1e-15);
    }
}
