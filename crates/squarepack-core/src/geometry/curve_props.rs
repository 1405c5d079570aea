//! Whole-curve properties the domain needs once per curve: the area term of Green's theorem,
//! the exact bounding box, finiteness.

use crate::geometry::curve::{CurveShape, GL_W, GL_X};
use crate::geometry::Curve;
use crate::mesh::Point;
use crate::vec2::{cross, rotate, sub};

impl Curve {
    /// ½∮(x dy − y dx) along this piece: summed over a closed loop, its signed area.
    pub fn area_term(&self) -> f64 {
        match &self.shape {
            CurveShape::Line { a, b } => 0.5 * cross(*a, *b),
            CurveShape::Arc {
                center,
                radii,
                rotation,
                start,
                sweep,
            } => {
                let u = |phi: f64| rotate([radii[0] * phi.cos(), radii[1] * phi.sin()], *rotation);
                let du = sub(u(start + sweep), u(*start));
                0.5 * (cross(*center, du) + radii[0] * radii[1] * sweep)
            }
            // The integrand is a polynomial of degree ≤ 5: the 10-point rule is exact.
            _ => {
                let mut s = 0.0;
                for (x, w) in GL_X.iter().zip(GL_W) {
                    for t in [0.5 - 0.5 * x, 0.5 + 0.5 * x] {
                        s += w * cross(self.point(t), self.derivative(t));
                    }
                }
                0.25 * s
            }
        }
    }

    /// Exact bounding box (min, max), from the end points and the interior extremes.
    pub fn bbox(&self) -> (Point, Point) {
        let mut ts = vec![0.0, 1.0];
        match &self.shape {
            CurveShape::Line { .. } => {}
            CurveShape::Arc {
                radii,
                rotation,
                start,
                sweep,
                ..
            } => {
                let (s, c) = rotation.sin_cos();
                for phi0 in [
                    (-radii[1] * s).atan2(radii[0] * c),
                    (radii[1] * c).atan2(radii[0] * s),
                ] {
                    if *sweep == 0.0 {
                        break;
                    }
                    let (lo, hi) = (start.min(start + sweep), start.max(start + sweep));
                    let pi = std::f64::consts::PI;
                    let mut k = ((lo - phi0) / pi).ceil();
                    while phi0 + k * pi <= hi && k.is_finite() {
                        ts.push((phi0 + k * pi - start) / sweep);
                        k += 1.0;
                    }
                }
            }
            CurveShape::Quadratic { p } => {
                for [a, b, c] in axes(p) {
                    let den = a - 2.0 * b + c;
                    if den != 0.0 {
                        ts.push((a - b) / den);
                    }
                }
            }
            CurveShape::Cubic { p } => {
                for [p0, p1, p2, p3] in axes(p) {
                    let a = -p0 + 3.0 * p1 - 3.0 * p2 + p3;
                    let b = 2.0 * (p0 - 2.0 * p1 + p2);
                    ts.extend(quadratic_roots(a, b, p1 - p0));
                }
            }
        }
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for t in ts.into_iter().filter(|t| (0.0..=1.0).contains(t)) {
            let q = self.point(t);
            for ax in 0..2 {
                lo[ax] = lo[ax].min(q[ax]);
                hi[ax] = hi[ax].max(q[ax]);
            }
        }
        (lo, hi)
    }

    /// Whether every number defining the curve is finite.
    pub fn is_finite(&self) -> bool {
        let pts: Vec<Point> = match &self.shape {
            CurveShape::Line { a, b } => vec![*a, *b],
            CurveShape::Arc {
                center,
                radii,
                rotation,
                start,
                sweep,
            } => {
                vec![*center, *radii, [*rotation, *start], [*sweep, 0.0]]
            }
            CurveShape::Quadratic { p } => p.to_vec(),
            CurveShape::Cubic { p } => p.to_vec(),
        };
        pts.iter().all(|q| q[0].is_finite() && q[1].is_finite()) && self.length().is_finite()
    }
}

/// The x and the y coordinates of control points, each as an array.
fn axes<const N: usize>(p: &[Point; N]) -> [[f64; N]; 2] {
    [p.map(|q| q[0]), p.map(|q| q[1])]
}

/// Real roots of a t² + b t + c, degenerate cases included.
fn quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 {
        return vec![];
    }
    if a.abs() <= 1e-12 * scale {
        return if b != 0.0 { vec![-c / b] } else { vec![] };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return vec![];
    }
    // The stable form avoids cancellation when b² ≫ 4ac.
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let mut r = vec![q / a];
    if q != 0.0 {
        r.push(c / q);
    }
    r
}
