//! The Jacobian of second-order elements: quad8 (serendipity), quad9 (Lagrange) and tri6,
//! mapped from their reference elements. The one home of their shape functions, used by the
//! elevation's validity check and fallback and by the curved elements' quality figures.
//!
//! Reference elements: the quad is [−1, 1]², corners (−1,−1), (1,−1), (1,1), (−1,1), mid-edge
//! nodes (0,−1), (1,0), (0,1), (−1,0), centre (0,0); the triangle has corners (0,0), (1,0),
//! (0,1) and mid-edge nodes (½,0), (½,½), (0,½). Node order is Gmsh's and meshio's (see
//! [`super::CurvedMesh`]).

use crate::mesh::Point;

/// Gauss abscissa of the 3-point rule on [−1, 1]: √(3/5).
const GAUSS3: f64 = 0.774_596_669_241_483_4;

/// Where a quad's Jacobian is checked: its 9 node positions and the 3×3 Gauss points. The
/// determinant of a curved quad is a polynomial of degree up to 4 in each direction; sampling
/// it there is the check the issue and common practice (Gmsh's `Plugin(AnalyseMeshQuality)`
/// samples likewise) ask for, not a proof of positivity between the samples.
fn quad_samples() -> impl Iterator<Item = ([f64; 2], bool)> {
    let nodes = [-1.0, 0.0, 1.0];
    let gauss = [-GAUSS3, 0.0, GAUSS3];
    let grid = |t: [f64; 3], g: bool| (0..9).map(move |k| ([t[k % 3], t[k / 3]], g));
    grid(nodes, false).chain(grid(gauss, true))
}

/// Where a triangle's Jacobian is checked: its 6 nodes and the 3 points of the degree-2 Gauss
/// rule (1/6, 1/6), (2/3, 1/6), (1/6, 2/3).
const TRI_SAMPLES: [([f64; 2], bool); 9] = [
    ([0.0, 0.0], false),
    ([1.0, 0.0], false),
    ([0.0, 1.0], false),
    ([0.5, 0.0], false),
    ([0.5, 0.5], false),
    ([0.0, 0.5], false),
    ([1.0 / 6.0, 1.0 / 6.0], true),
    ([2.0 / 3.0, 1.0 / 6.0], true),
    ([1.0 / 6.0, 2.0 / 3.0], true),
];

/// Reference coordinates of the quad's 9 nodes, in node order.
const QUAD_NODES: [[f64; 2]; 9] = [
    [-1.0, -1.0],
    [1.0, -1.0],
    [1.0, 1.0],
    [-1.0, 1.0],
    [0.0, -1.0],
    [1.0, 0.0],
    [0.0, 1.0],
    [-1.0, 0.0],
    [0.0, 0.0],
];

/// One-dimensional quadratic Lagrange basis on nodes −1, 0, 1 and its derivative.
fn lagrange(t: f64, node: f64) -> (f64, f64) {
    if node < 0.0 {
        (0.5 * t * (t - 1.0), t - 0.5)
    } else if node > 0.0 {
        (0.5 * t * (t + 1.0), t + 0.5)
    } else {
        (1.0 - t * t, -2.0 * t)
    }
}

/// dN/dξ, dN/dη of quad9 node `i` at (ξ, η).
fn quad9_grad(i: usize, [x, y]: [f64; 2]) -> [f64; 2] {
    let [a, b] = QUAD_NODES[i];
    let (lx, dx) = lagrange(x, a);
    let (ly, dy) = lagrange(y, b);
    [dx * ly, lx * dy]
}

/// dN/dξ, dN/dη of quad8 node `i` at (ξ, η) (serendipity).
fn quad8_grad(i: usize, [x, y]: [f64; 2]) -> [f64; 2] {
    let [a, b] = QUAD_NODES[i];
    if i < 4 {
        [
            0.25 * a * (1.0 + y * b) * (2.0 * x * a + y * b),
            0.25 * b * (1.0 + x * a) * (x * a + 2.0 * y * b),
        ]
    } else if a == 0.0 {
        [-x * (1.0 + y * b), 0.5 * (1.0 - x * x) * b]
    } else {
        [0.5 * a * (1.0 - y * y), -y * (1.0 + x * a)]
    }
}

/// dN/dξ, dN/dη of tri6 node `i` at (ξ, η).
fn tri6_grad(i: usize, [x, y]: [f64; 2]) -> [f64; 2] {
    let l = [1.0 - x - y, x, y];
    let dl = [[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]];
    if i < 3 {
        let k = 4.0 * l[i] - 1.0;
        [k * dl[i][0], k * dl[i][1]]
    } else {
        let (p, q) = (i - 3, (i - 2) % 3);
        [
            4.0 * (l[p] * dl[q][0] + l[q] * dl[p][0]),
            4.0 * (l[p] * dl[q][1] + l[q] * dl[p][1]),
        ]
    }
}

/// A second-order element's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// 8-node serendipity quad.
    Quad8,
    /// 9-node Lagrange quad.
    Quad9,
    /// 6-node triangle.
    Tri6,
}

/// The Jacobian's columns (∂x/∂ξ, ∂x/∂η) at reference point `r`.
fn jacobian(shape: Shape, nodes: &[Point], r: [f64; 2]) -> (Point, Point) {
    let grad = match shape {
        Shape::Quad8 => quad8_grad,
        Shape::Quad9 => quad9_grad,
        Shape::Tri6 => tri6_grad,
    };
    let (mut u, mut v) = ([0.0; 2], [0.0; 2]);
    for (i, p) in nodes.iter().enumerate() {
        let [gx, gy] = grad(i, r);
        u = [u[0] + gx * p[0], u[1] + gx * p[1]];
        v = [v[0] + gy * p[0], v[1] + gy * p[1]];
    }
    (u, v)
}

/// What the samples of one element say.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JacobianSample {
    /// Smallest det J over the nodes and Gauss points, over the mean |det J| of the Gauss
    /// points (scale-free: ≤ 0 means the element folds at a sample).
    pub det_min_rel: f64,
    /// Smallest scaled Jacobian det J / (|∂x/∂ξ| |∂x/∂η|) over the Gauss points (1 for a
    /// square, ≤ 0 where it folds).
    pub scaled_gauss_min: f64,
}

/// Sample the Jacobian of an element with `nodes` in node order (8 or 9 for a quad, 6 for a
/// triangle) at its nodes and Gauss points.
pub fn sample(shape: Shape, nodes: &[Point]) -> JacobianSample {
    let samples: Vec<([f64; 2], bool)> = match shape {
        Shape::Tri6 => TRI_SAMPLES.to_vec(),
        _ => quad_samples().collect(),
    };
    let (mut det_min, mut gauss_sum, mut gauss_n) = (f64::INFINITY, 0.0, 0usize);
    let mut scaled_min = f64::INFINITY;
    for (r, gauss) in samples {
        let (u, v) = jacobian(shape, nodes, r);
        let det = u[0] * v[1] - u[1] * v[0];
        det_min = det_min.min(det);
        if gauss {
            gauss_sum += det.abs();
            gauss_n += 1;
            let lengths = u[0].hypot(u[1]) * v[0].hypot(v[1]);
            scaled_min = scaled_min.min(if lengths > 0.0 { det / lengths } else { -1.0 });
        }
    }
    let mean = gauss_sum / gauss_n as f64;
    JacobianSample {
        det_min_rel: if mean > 0.0 { det_min / mean } else { -1.0 },
        scaled_gauss_min: if scaled_min.is_nan() {
            -1.0
        } else {
            scaled_min
        },
    }
}

/// The centre node of a quad9 from its 8 boundary nodes: the transfinite (Coons) blend at
/// (0, 0), Σ mid-edge / 2 − Σ corner / 4 — the mean of the corners for a straight-sided quad,
/// shifted with the curved sides otherwise (the mean of the corners would leave a curved
/// element's centre off its own interior).
pub fn quad9_centre(nodes: &[Point]) -> Point {
    let mut c = [0.0; 2];
    for (i, p) in nodes.iter().take(8).enumerate() {
        let w = if i < 4 { -0.25 } else { 0.5 };
        c = [c[0] + w * p[0], c[1] + w * p[1]];
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square9(bulge: f64) -> Vec<Point> {
        let mut n: Vec<Point> = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, -bulge],
            [1.0, 0.5],
            [0.5, 1.0],
            [0.0, 0.5],
        ];
        let c = quad9_centre(&n);
        n.push(c);
        n
    }

    #[test]
    fn a_straight_unit_square_has_scaled_jacobian_one_everywhere() {
        for shape in [Shape::Quad8, Shape::Quad9] {
            let n = square9(0.0);
            let s = sample(shape, &n[..if shape == Shape::Quad8 { 8 } else { 9 }]);
            assert!((s.scaled_gauss_min - 1.0).abs() < 1e-12, "{shape:?} {s:?}");
            assert!((s.det_min_rel - 1.0).abs() < 1e-12, "{shape:?} {s:?}");
        }
        assert_eq!(square9(0.0)[8], [0.5, 0.5]);
    }

    #[test]
    fn shape_functions_sum_to_one_so_gradients_sum_to_zero() {
        for r in [[0.3, -0.7], [-0.2, 0.9], [0.0, 0.0]] {
            for (grad, n) in [
                (quad8_grad as fn(usize, [f64; 2]) -> [f64; 2], 8),
                (quad9_grad, 9),
            ] {
                let s = (0..n).fold([0.0, 0.0], |a, i| {
                    let g = grad(i, r);
                    [a[0] + g[0], a[1] + g[1]]
                });
                assert!(s[0].abs() < 1e-12 && s[1].abs() < 1e-12);
            }
            let r = [0.5 * (r[0] + 1.0) * 0.5, 0.5 * (r[1] + 1.0) * 0.5];
            let s = (0..6).fold([0.0, 0.0], |a, i| {
                let g = tri6_grad(i, r);
                [a[0] + g[0], a[1] + g[1]]
            });
            assert!(s[0].abs() < 1e-12 && s[1].abs() < 1e-12);
        }
    }

    #[test]
    fn a_side_bent_through_the_element_folds_it() {
        // The bottom mid-edge node pushed above the top side.
        let n = square9(-1.5);
        assert!(sample(Shape::Quad9, &n).det_min_rel < 0.0);
        assert!(sample(Shape::Quad8, &n[..8]).det_min_rel < 0.0);
        // A mild bulge outward keeps it valid, with a scaled Jacobian below 1.
        let n = square9(0.1);
        let s = sample(Shape::Quad9, &n);
        assert!(s.det_min_rel > 0.0 && s.scaled_gauss_min < 1.0);
    }

    #[test]
    fn a_straight_tri6_is_its_linear_triangle() {
        let n = [
            [0.0, 0.0],
            [2.0, 0.0],
            [0.0, 1.0],
            [1.0, 0.0],
            [1.0, 0.5],
            [0.0, 0.5],
        ];
        let s = sample(Shape::Tri6, &n);
        assert!((s.det_min_rel - 1.0).abs() < 1e-12);
        assert!((s.scaled_gauss_min - 1.0).abs() < 1e-12);
    }
}
