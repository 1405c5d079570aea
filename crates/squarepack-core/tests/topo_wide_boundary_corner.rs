//! Issue 15's rotor_stator / plate_inclusion bug: the merge joined the two triangles of a node
//! on a convex arc across its one interior edge, so the quad's corner there spanned both arc
//! sides (163–170°), and the split kept that corner between the node and two arc midpoints,
//! all fixed: a sub-quad of scaled Jacobian 0.09–0.15 that smoothing cannot move.

use squarepack_core::{is_mergeable_quad, merge_triangles, triangulate};
use squarepack_core::{MergeMode, Point};

/// Turn between neighbouring arc nodes, degrees: the quad across the middle node's interior
/// edge then has a 165° corner, mergeable by [`is_mergeable_quad`] (below 170°).
const ARC_STEP_DEG: f64 = 15.0;

/// The widest corner between two boundary sides whose arc split stays at the 0.5 floor: the
/// sub-quad's corner is 90° + half of it, and sin 150° = 0.5.
const FLOOR_CORNER_DEG: f64 = 120.0;

/// A lattice bent under an arc: five columns hanging from nodes of a circle (radius so that
/// they are a unit apart), four rows a unit apart down each column; the outer loop runs round
/// it counter-clockwise. Node (k, j) is `4 * k + j`, row 0 on the arc.
fn bent_lattice() -> (Vec<Point>, Vec<u32>) {
    let step = ARC_STEP_DEG.to_radians();
    let radius = 1.0 / step.sin();
    let mut points = Vec::new();
    for k in 0..5 {
        let a = std::f64::consts::FRAC_PI_2 + (k as f64 - 2.0) * step;
        for j in 0..4 {
            points.push([-radius * a.cos(), radius * a.sin() - j as f64]);
        }
    }
    let id = |k: u32, j: u32| 4 * k + j;
    let mut outer: Vec<u32> = (0..5).map(|k| id(k, 3)).collect();
    outer.extend((0..3).rev().map(|j| id(4, j)));
    outer.extend((0..4).rev().map(|k| id(k, 0)));
    outer.extend((1..3).map(|j| id(0, j)));
    (points, outer)
}

fn corner_deg(a: Point, b: Point, c: Point) -> f64 {
    let (u, w) = ([a[0] - b[0], a[1] - b[1]], [c[0] - b[0], c[1] - b[1]]);
    let dot = u[0] * w[0] + u[1] * w[1];
    let cross = u[0] * w[1] - u[1] * w[0];
    cross.abs().atan2(dot).to_degrees()
}

#[test]
fn merge_keeps_no_wide_corner_between_two_boundary_sides() {
    let (points, outer) = bent_lattice();
    let tri = triangulate(&points, std::slice::from_ref(&outer)).expect("triangulate");
    let n = outer.len();
    let boundary_side = |a: u32, b: u32| {
        (0..n).any(|i| {
            let (p, q) = (outer[i], outer[(i + 1) % n]);
            (p, q) == (a, b) || (p, q) == (b, a)
        })
    };
    // The middle arc node (2, 0) has just two triangles, across its edge to (2, 1), and
    // together they make a quad the merge accepts: the case the rule is for.
    let (left, mid, right, below) = (4, 8, 12, 9);
    let at_mid = tri.triangles.iter().filter(|t| t.contains(&mid)).count();
    assert_eq!(at_mid, 2, "{:?}", tri.triangles);
    let q = [left, below, right, mid].map(|v| points[v as usize]);
    assert!(is_mergeable_quad(q));
    assert!(corner_deg(q[0], q[3], q[2]) > 160.0);

    // A cross turned 45° against the arc, as in a region with its own direction: the sides of
    // that quad follow it better than the lattice's cells, so the queue would take it first.
    for mode in [MergeMode::Greedy, MergeMode::Matching] {
        let qd = merge_triangles(&points, &tri, &|_| std::f64::consts::FRAC_PI_4, mode);
        assert_eq!(2 * qd.quads.len() + qd.triangles.len(), tri.triangles.len());
        for quad in &qd.quads {
            for i in 0..4 {
                let (p, c, nx) = (quad[(i + 3) % 4], quad[i], quad[(i + 1) % 4]);
                if boundary_side(p, c) && boundary_side(c, nx) {
                    let deg =
                        corner_deg(points[p as usize], points[c as usize], points[nx as usize]);
                    assert!(
                        deg <= FLOOR_CORNER_DEG + 1e-9,
                        "{mode:?}: quad {quad:?} has a {deg:.1}° corner at boundary node {c}"
                    );
                }
            }
        }
    }
}
