//! The triangulation of rectangles: Delaunay in the metric. The Euclidean Delaunay
//! triangulation of cells that are h₁ × h₂ rectangles joins them across their short sides
//! wherever the lattice shears (near a boundary the cross meets at an angle), and the merge
//! then pairs triangles into quads that are no rectangle. Flipping every interior edge whose
//! quad fails the in-circle test in the local metric gives the triangulation the cells would
//! have if the metric were the plane's own (the anisotropic Delaunay criterion).

use super::{Triangulation, NONE};
use crate::mesh::Point;
use crate::vec2::{cross, factor_times, metric_factor, sub};

/// A metric tensor (xx, yy, xy), as the caller's closure gives it.
type Tensor = [f64; 3];

/// Sweeps over the edges at most: a metric that varies from point to point has no global
/// Delaunay triangulation, and flips driven by it could in principle cycle.
const MAX_SWEEPS: usize = 50;
/// An edge flips only when the opposite node lies inside the circumcircle by more than this
/// share of the fourth power of the quad's size: the four corners of a rectangle are exactly
/// cocircular, and rounding must not flip its diagonal back and forth.
const INCIRCLE_SLACK: f64 = 1e-6;

/// Flip the interior edges of `tri` until every quad of two triangles passes the in-circle
/// test in `metric` at the shared edge's midpoint (or [`MAX_SWEEPS`] is reached); returns the
/// number of flips. Boundary half-edges (no twin) are never flipped.
pub fn flip_to_metric(
    points: &[Point],
    tri: &mut Triangulation,
    metric: &(dyn Fn(Point) -> Tensor + Sync),
) -> usize {
    let mut flips = 0;
    for _ in 0..MAX_SWEEPS {
        let mut flipped = 0;
        for e in 0..tri.halfedges.len() {
            let g = tri.halfedges[e];
            if g == NONE || (g as usize) < e {
                continue;
            }
            if should_flip(points, tri, e, g as usize, metric) {
                flip(tri, e, g as usize);
                flipped += 1;
            }
        }
        flips += flipped;
        if flipped == 0 {
            break;
        }
    }
    flips
}

/// The nodes of the two triangles of interior half-edge e (a → b) and its twin g: (a, b, c, d)
/// with c opposite e and d opposite g.
fn quad(tri: &Triangulation, e: usize, g: usize) -> [u32; 4] {
    let (t0, k0) = (e / 3, e % 3);
    let (t1, k1) = (g / 3, g % 3);
    let a = tri.triangles[t0][k0];
    let b = tri.triangles[t0][(k0 + 1) % 3];
    let c = tri.triangles[t0][(k0 + 2) % 3];
    let d = tri.triangles[t1][(k1 + 2) % 3];
    [a, b, c, d]
}

fn should_flip(
    points: &[Point],
    tri: &Triangulation,
    e: usize,
    g: usize,
    metric: &(dyn Fn(Point) -> Tensor + Sync),
) -> bool {
    let [a, b, c, d] = quad(tri, e, g).map(|v| points[v as usize]);
    // The new triangles (a, d, c) and (d, b, c) must both turn counter-clockwise.
    if orient(a, d, c) <= 0.0 || orient(d, b, c) <= 0.0 {
        return false;
    }
    let m = metric([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]);
    // Lengths measured in M are Euclidean lengths of L·v.
    let l = metric_factor(m);
    if !(l[0] > 0.0 && l[2] > 0.0) {
        return false;
    }
    let map = |p: Point| factor_times(l, sub(p, c));
    let (a, b, c, d) = (map(a), map(b), map(c), map(d));
    let scale = [a, b, d]
        .iter()
        .map(|p| p[0] * p[0] + p[1] * p[1])
        .fold(0.0, f64::max);
    incircle(a, b, c, d) > INCIRCLE_SLACK * scale * scale
}

/// Twice the signed area of (a, b, c): > 0 counter-clockwise.
fn orient(a: Point, b: Point, c: Point) -> f64 {
    cross(sub(b, a), sub(c, a))
}

/// > 0 when d lies inside the circle through the counter-clockwise a, b, c.
fn incircle(a: Point, b: Point, c: Point, d: Point) -> f64 {
    let row = |p: Point| {
        let (x, y) = (p[0] - d[0], p[1] - d[1]);
        [x, y, x * x + y * y]
    };
    let (a, b, c) = (row(a), row(b), row(c));
    a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
}

/// Replace the diagonal a–b of the quad (a, d, b, c) by c–d: triangle e/3 becomes (a, d, c),
/// triangle g/3 becomes (d, b, c), and the four outer twins are rewired.
fn flip(tri: &mut Triangulation, e: usize, g: usize) {
    let [a, b, c, d] = quad(tri, e, g);
    let (t0, k0) = (e / 3, e % 3);
    let (t1, k1) = (g / 3, g % 3);
    let twin_bc = tri.halfedges[3 * t0 + (k0 + 1) % 3];
    let twin_ca = tri.halfedges[3 * t0 + (k0 + 2) % 3];
    let twin_ad = tri.halfedges[3 * t1 + (k1 + 1) % 3];
    let twin_db = tri.halfedges[3 * t1 + (k1 + 2) % 3];
    tri.triangles[t0] = [a, d, c];
    tri.triangles[t1] = [d, b, c];
    let mut link = |h: usize, twin: u32| {
        tri.halfedges[h] = twin;
        if twin != NONE {
            tri.halfedges[twin as usize] = h as u32;
        }
    };
    link(3 * t0, twin_ad);
    link(3 * t0 + 1, (3 * t1 + 2) as u32);
    link(3 * t0 + 2, twin_ca);
    link(3 * t1, twin_db);
    link(3 * t1 + 1, twin_bc);
    link(3 * t1 + 2, (3 * t0 + 1) as u32);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles of the unit square split by the diagonal 0–2.
    fn square() -> (Vec<Point>, Triangulation) {
        let points = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let tri = Triangulation {
            triangles: vec![[0, 1, 2], [2, 3, 0]],
            halfedges: vec![NONE, NONE, 5, NONE, NONE, 2],
        };
        (points, tri)
    }

    fn interior_edges(tri: &Triangulation) -> Vec<[u32; 2]> {
        let mut edges: Vec<[u32; 2]> = (0..tri.halfedges.len())
            .filter(|&h| tri.halfedges[h] != NONE)
            .map(|h| {
                let (t, k) = (h / 3, h % 3);
                let (a, b) = (tri.triangles[t][k], tri.triangles[t][(k + 1) % 3]);
                [a.min(b), a.max(b)]
            })
            .collect();
        edges.dedup();
        edges
    }

    #[test]
    fn a_metric_short_along_one_diagonal_flips_to_it() {
        let (points, mut tri) = square();
        // Spacing 0.2 along (1, 1) and 1 across: 25 and 1 the eigenvalues, so the diagonal
        // 0–2 is five times longer in the metric than 1–3, and the metric joins 1 and 3.
        let m = [13.0, 13.0, 12.0];
        assert_eq!(flip_to_metric(&points, &mut tri, &|_| m), 1);
        assert_eq!(interior_edges(&tri), vec![[1, 3]]);
        for (h, &g) in tri.halfedges.iter().enumerate() {
            if g != NONE {
                assert_eq!(tri.halfedges[g as usize] as usize, h);
            }
        }
        for t in &tri.triangles {
            let [a, b, c] = t.map(|v| points[v as usize]);
            assert!(orient(a, b, c) > 0.0);
        }
        assert_eq!(flip_to_metric(&points, &mut tri, &|_| m), 0);
    }

    #[test]
    fn an_isotropic_metric_keeps_a_square_as_it_is() {
        let (points, mut tri) = square();
        assert_eq!(flip_to_metric(&points, &mut tri, &|_| [1.0, 1.0, 0.0]), 0);
        assert_eq!(interior_edges(&tri), vec![[0, 2]]);
    }
}
