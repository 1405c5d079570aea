//! Plane-vector arithmetic on `[f64; 2]`, kept tiny so the hot queries inline it. A leaf: it
//! imports only [`Point`], so topology (triangulate, merge, split, smooth), geometry and quality
//! all share these helpers without importing one another.

use crate::mesh::Point;

#[inline]
pub fn add(a: Point, b: Point) -> Point {
    [a[0] + b[0], a[1] + b[1]]
}
#[inline]
pub fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1]]
}
#[inline]
pub fn scale(a: Point, k: f64) -> Point {
    [a[0] * k, a[1] * k]
}
#[inline]
pub fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
#[inline]
pub fn cross(a: Point, b: Point) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
/// |a|², the squared length.
#[inline]
pub fn norm2(a: Point) -> f64 {
    a[0] * a[0] + a[1] * a[1]
}
/// √(x² + y²) directly: `hypot` guards against overflow and underflow that domain coordinates
/// (validated finite, squared finite) cannot reach, and it costs several times a square root in
/// the hot point queries.
#[inline]
pub fn norm(a: Point) -> f64 {
    dot(a, a).sqrt()
}
#[inline]
pub fn dist(a: Point, b: Point) -> f64 {
    norm(sub(a, b))
}
#[inline]
pub fn lerp(a: Point, b: Point, t: f64) -> Point {
    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
}
/// The centroid of the points (NaN for none).
#[inline]
pub fn mean(ps: impl Iterator<Item = Point>) -> Point {
    let (mut s, mut n) = ([0.0, 0.0], 0.0);
    for p in ps {
        s[0] += p[0];
        s[1] += p[1];
        n += 1.0;
    }
    [s[0] / n, s[1] / n]
}
/// The upper Cholesky factor (l00, l01, l11) of the symmetric tensor m = (xx, yy, xy),
/// M = LᵀL: lengths measured in M are the Euclidean lengths of [`factor_times`]`(L, v)`. l11 is
/// 0 where rounding makes m not positive definite, and l00 is 0 or NaN where m[0] ≤ 0.
#[inline]
pub fn metric_factor(m: [f64; 3]) -> [f64; 3] {
    let l00 = m[0].sqrt();
    let l01 = m[2] / l00;
    let l11 = (m[1] - l01 * l01).max(0.0).sqrt();
    [l00, l01, l11]
}
/// L·v for the upper triangular L = (l00, l01, l11) of [`metric_factor`].
#[inline]
pub fn factor_times(l: [f64; 3], v: Point) -> Point {
    [l[0] * v[0] + l[1] * v[1], l[2] * v[1]]
}
/// `a` rotated by `angle` radians counter-clockwise.
#[inline]
pub fn rotate(a: Point, angle: f64) -> Point {
    let (s, c) = angle.sin_cos();
    [c * a[0] - s * a[1], s * a[0] + c * a[1]]
}

/// Distance from `p` to segment `ab` and the segment parameter of the nearest point.
#[inline]
pub fn point_segment(p: Point, a: Point, b: Point) -> (f64, f64) {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    let u = if l2 > 0.0 {
        (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (dist(p, lerp(a, b, u)), u)
}

/// Whether closed segments `ab` and `cd` share a point (touching counts).
pub fn segments_intersect(a: Point, b: Point, c: Point, d: Point) -> bool {
    let d1 = cross(sub(b, a), sub(c, a));
    let d2 = cross(sub(b, a), sub(d, a));
    let d3 = cross(sub(d, c), sub(a, c));
    let d4 = cross(sub(d, c), sub(b, c));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: Point, q: Point, r: Point, o: f64| {
        o == 0.0
            && r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4)
}

/// Distance between closed segments `ab` and `cd`.
pub fn segment_segment(a: Point, b: Point, c: Point, d: Point) -> f64 {
    if segments_intersect(a, b, c, d) {
        return 0.0;
    }
    point_segment(a, c, d)
        .0
        .min(point_segment(b, c, d).0)
        .min(point_segment(c, a, b).0)
        .min(point_segment(d, a, b).0)
}
