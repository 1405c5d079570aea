//! Step 6: the quad-dominant mesh. Every interior edge is scored by Λ (eq. 5–6) of the quad its
//! removal makes; pairs are taken best first (the paper's queue) or by a matching that raises
//! the number of quads. Topology only: coordinates come in, no geometry queries go out.

mod augment;

use rayon::prelude::*;

use crate::mesh::Point;
use crate::params::MergeMode;
use crate::triangulate::{Triangulation, NONE};
use crate::vec2::{factor_times, metric_factor};

/// Quads (counter-clockwise) made of merged triangle pairs, and the triangles left over.
#[derive(Clone, Debug, Default)]
pub struct QuadDominant {
    /// Node ids of each quad, counter-clockwise.
    pub quads: Vec<[u32; 4]>,
    /// Node ids of each triangle left unmerged, counter-clockwise.
    pub triangles: Vec<[u32; 3]>,
}

/// A corner whose sine (cross product over the product of the side lengths) is at most this is
/// taken as flat or folded: the pair does not make a strictly convex quad.
pub const CONVEX_SINE_TOLERANCE: f64 = 1e-9;

/// Largest interior angle allowed in a merged quad, degrees. A corner near 180° is a triangle
/// with a node on one side: it scores well on eq. (6) but is useless as a quad, and its
/// split (step 7) makes near-degenerate sub-quads.
pub const MAX_QUAD_CORNER_ANGLE_DEG: f64 = 170.0;

/// Largest corner (degrees) a merged quad may have between two boundary sides. The split
/// (step 7) keeps that corner in one sub-quad, between the node and its two boundary
/// midpoints, all three fixed: no smoothing changes it. On a circular arc the midpoints sit on
/// the arc, where the chords to them turn by half the arc's turn, so the sub-quad's corner is
/// 90° + half the quad's; 120° here keeps it at 150°, a scaled Jacobian of sin 150° = 0.5, the
/// floor of the all-quad meshes (issue 15). Beyond it the node keeps its two triangles, whose
/// sub-quads there have a side inside, which smoothing moves. Measured: rotor_stator and
/// plate_inclusion had quads of 163–170° at interface nodes, split into corners of 0.09/0.15.
pub const MAX_BOUNDARY_CORNER_ANGLE_DEG: f64 = 120.0;

/// λ of eq. (5) for a side with unit direction `u` against the cross arm at angle `theta`:
/// |u·v| or |u·v⊥|, whichever is larger — so λ ∈ [1/√2, 1], 1 when the side follows an arm.
pub fn side_alignment(u: [f64; 2], theta: f64) -> f64 {
    let c = (u[0] * theta.cos() + u[1] * theta.sin()).abs();
    if c >= std::f64::consts::FRAC_1_SQRT_2 {
        c
    } else {
        (1.0 - c * c).max(0.0).sqrt()
    }
}

/// True when the corners `q` (counter-clockwise) make a strictly convex quad with no corner
/// above [`MAX_QUAD_CORNER_ANGLE_DEG`].
pub fn is_mergeable_quad(q: [Point; 4]) -> bool {
    // Turning angle at a corner = 180° − interior angle, so the corner limit is a lower bound
    // on the turn: tan(turn) = cross/dot must stay above tan(180° − max angle) when dot > 0.
    let min_turn_tan = (180.0 - MAX_QUAD_CORNER_ANGLE_DEG).to_radians().tan();
    (0..4).all(|i| {
        let (p, c, n) = (q[(i + 3) % 4], q[i], q[(i + 1) % 4]);
        let a = [c[0] - p[0], c[1] - p[1]];
        let b = [n[0] - c[0], n[1] - c[1]];
        let cross = a[0] * b[1] - a[1] * b[0];
        let dot = a[0] * b[0] + a[1] * b[1];
        let scale = ((a[0] * a[0] + a[1] * a[1]) * (b[0] * b[0] + b[1] * b[1])).sqrt();
        cross > CONVEX_SINE_TOLERANCE * scale && !(dot > 0.0 && cross < min_turn_tan * dot)
    })
}

/// The quad left when the edge of half-edge `h` is removed, counter-clockwise: `h` runs a→b
/// in a triangle (a, b, c), its twin b→a in (b, a, d), so the quad is (a, d, b, c).
fn quad_of(tri: &Triangulation, h: u32) -> [u32; 4] {
    let g = tri.halfedges[h as usize];
    let (t, k) = ((h / 3) as usize, (h % 3) as usize);
    let (t2, k2) = ((g / 3) as usize, (g % 3) as usize);
    let a = tri.triangles[t][k];
    let b = tri.triangles[t][(k + 1) % 3];
    let c = tri.triangles[t][(k + 2) % 3];
    let d = tri.triangles[t2][(k2 + 2) % 3];
    [a, d, b, c]
}

fn next(h: u32) -> u32 {
    if h % 3 == 2 {
        h - 2
    } else {
        h + 1
    }
}

/// The half-edge that stands for an edge in per-edge arrays: the smaller of the pair.
fn canonical(tri: &Triangulation, h: u32) -> u32 {
    let g = tri.halfedges[h as usize];
    if g != NONE && g < h {
        g
    } else {
        h
    }
}

/// Λ (eq. 6) of every mergeable pair, stored at its [`canonical`] half-edge;
/// `f64::NEG_INFINITY` at boundary edges, at pairs that do not make a valid quad, and at the
/// non-canonical half-edge of every pair.
///
/// λ of a side depends on that edge alone, so it is computed once per triangulation edge (the
/// cross field is sampled at each edge midpoint once, not four times per candidate).
fn pair_scores(
    points: &[Point],
    tri: &Triangulation,
    cross_angle: &(dyn Fn(Point) -> f64 + Sync),
    metric: Option<&(dyn Fn(Point) -> [f64; 3] + Sync)>,
) -> Vec<f64> {
    let nh = tri.halfedges.len() as u32;
    let origin = |h: u32| points[tri.triangles[(h / 3) as usize][(h % 3) as usize] as usize];
    let lambda: Vec<f64> = (0..nh)
        .into_par_iter()
        .map(|h| {
            if canonical(tri, h) != h {
                return f64::NAN;
            }
            let (p, q) = (origin(h), origin(next(h)));
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let len = (dx * dx + dy * dy).sqrt();
            let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
            match metric {
                None => side_alignment([dx / len, dy / len], cross_angle(mid)),
                Some(m) => side_alignment_in_metric([dx, dy], cross_angle(mid), m(mid)),
            }
        })
        .collect();
    (0..nh)
        .into_par_iter()
        .map(|h| {
            let g = tri.halfedges[h as usize];
            if g == NONE || g < h {
                return f64::NEG_INFINITY;
            }
            let q = quad_of(tri, h).map(|v| points[v as usize]);
            if !is_mergeable_quad(q) {
                return f64::NEG_INFINITY;
            }
            // The quad's sides are the two triangles' other edges (see quad_of), side i
            // starting at corner i. Fixed summation order: the score, hence the merge, must
            // not depend on threads.
            let sides = [next(g), next(next(g)), next(h), next(next(h))];
            let cos_max = MAX_BOUNDARY_CORNER_ANGLE_DEG.to_radians().cos();
            let wide_fixed_corner = (0..4).any(|i| {
                let on_boundary = |e: u32| tri.halfedges[e as usize] == NONE;
                on_boundary(sides[i])
                    && on_boundary(sides[(i + 3) % 4])
                    && corner_cosine(q[(i + 3) % 4], q[i], q[(i + 1) % 4]) < cos_max
            });
            if wide_fixed_corner {
                return f64::NEG_INFINITY;
            }
            let s = sides
                .iter()
                .fold(0.0, |acc, &e| acc + lambda[canonical(tri, e) as usize]);
            let score = 0.25 * s;
            if score.is_finite() {
                score
            } else {
                f64::NEG_INFINITY
            }
        })
        .collect()
}

/// [`side_alignment`] of the side `d` measured in the metric `m` (xx, yy, xy) whose eigenvectors
/// are the cross's arms at `theta`: the side and the arms mapped by L (M = LᵀL), where the
/// metric's rectangles are squares. A rectangle's diagonal is 14° off its long side at aspect
/// 4 but 45° in the metric, so a pair merged across a side (a parallelogram with two diagonal
/// sides) scores well below the rectangle across the diagonal, as it does for squares.
pub fn side_alignment_in_metric(d: [f64; 2], theta: f64, m: [f64; 3]) -> f64 {
    let l = metric_factor(m);
    let map = |v: [f64; 2]| factor_times(l, v);
    let (u, arm) = (map(d), map([theta.cos(), theta.sin()]));
    let len = u[0].hypot(u[1]);
    side_alignment([u[0] / len, u[1] / len], arm[1].atan2(arm[0]))
}

/// The cosine of the corner a–b–c at b.
fn corner_cosine(a: Point, b: Point, c: Point) -> f64 {
    let (u, w) = ([a[0] - b[0], a[1] - b[1]], [c[0] - b[0], c[1] - b[1]]);
    let norms = ((u[0] * u[0] + u[1] * u[1]) * (w[0] * w[0] + w[1] * w[1])).sqrt();
    (u[0] * w[0] + u[1] * w[1]) / norms
}

/// Merge triangle pairs into quads. `cross_angle(p)` is the direction cross at p, as an angle
/// in radians (any of its four arms).
///
/// [`MergeMode::Greedy`] is the paper's priority queue: candidates sorted once by Λ (best
/// first, ties by half-edge id so the result is reproducible), each merged when both triangles
/// are still free. [`MergeMode::Matching`] starts from that and adds augmenting paths (see
/// `merge/augment.rs`) that each make one more quad; it is a heuristic, not a proven optimum.
/// [`MergeMode::Auto`] depends on the output kind (`MergeMode::resolve`); passed here
/// unresolved it runs the greedy queue.
pub fn merge_triangles(
    points: &[Point],
    tri: &Triangulation,
    cross_angle: &(dyn Fn(Point) -> f64 + Sync),
    mode: MergeMode,
) -> QuadDominant {
    merge_triangles_in_metric(points, tri, cross_angle, None, mode)
}

/// [`merge_triangles`] with Λ's sides measured in `metric(p)` (xx, yy, xy) where it is given
/// ([`side_alignment_in_metric`]): the merge of a metric's rectangles.
pub fn merge_triangles_in_metric(
    points: &[Point],
    tri: &Triangulation,
    cross_angle: &(dyn Fn(Point) -> f64 + Sync),
    metric: Option<&(dyn Fn(Point) -> [f64; 3] + Sync)>,
    mode: MergeMode,
) -> QuadDominant {
    let score = pair_scores(points, tri, cross_angle, metric);
    let mut via = greedy(tri, &score);
    if mode == MergeMode::Matching {
        augment::augment(tri, &score, &mut via);
    }
    collect(tri, &via)
}

/// `via[t]` is the half-edge of triangle t shared with its partner, or `NONE` when t is free.
fn greedy(tri: &Triangulation, score: &[f64]) -> Vec<u32> {
    // Scores are finite and positive (Λ ≥ 1/√2), where the IEEE bit pattern orders like the
    // value: sorting the inverted bits ascending is best-first, and integer keys sort faster.
    let mut cand: Vec<(u64, u32)> = (0..score.len() as u32)
        .into_par_iter()
        .filter(|&h| score[h as usize] > 0.0)
        .map(|h| (!score[h as usize].to_bits(), h))
        .collect();
    cand.par_sort_unstable();
    let mut via = vec![NONE; tri.triangles.len()];
    for (_, h) in cand {
        let g = tri.halfedges[h as usize];
        let (t, u) = ((h / 3) as usize, (g / 3) as usize);
        if via[t] == NONE && via[u] == NONE {
            via[t] = h;
            via[u] = g;
        }
    }
    via
}

fn collect(tri: &Triangulation, via: &[u32]) -> QuadDominant {
    let mut qd = QuadDominant::default();
    for (t, &h) in via.iter().enumerate() {
        if h == NONE {
            qd.triangles.push(tri.triangles[t]);
        } else if (tri.halfedges[h as usize] / 3) as usize > t {
            qd.quads.push(quad_of(tri, h));
        }
    }
    qd
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::triangulate::triangulate;

    #[test]
    fn alignment_is_one_on_an_arm_and_min_at_45_degrees() {
        assert!((side_alignment([1.0, 0.0], 0.0) - 1.0).abs() < 1e-15);
        assert!((side_alignment([0.0, 1.0], 0.0) - 1.0).abs() < 1e-15);
        let d = std::f64::consts::FRAC_1_SQRT_2;
        assert!((side_alignment([d, d], 0.0) - d).abs() < 1e-15);
    }

    #[test]
    fn flat_corner_is_rejected() {
        // The corner at (1, 0) is 175°.
        let y = 5f64.to_radians().tan();
        assert!(!is_mergeable_quad([
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, y],
            [1.0, 1.0]
        ]));
        assert!(is_mergeable_quad([
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0]
        ]));
        assert!(!is_mergeable_quad([
            [0.0, 0.0],
            [1.0, 1.0],
            [1.0, 0.0],
            [0.0, 1.0]
        ]));
    }

    #[test]
    fn unit_square_merges_into_one_quad() {
        let p = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let t = triangulate(&p, &[vec![0, 1, 2, 3]]).unwrap();
        for mode in [MergeMode::Greedy, MergeMode::Matching] {
            let qd = merge_triangles(&p, &t, &|_| 0.0, mode);
            assert_eq!((qd.quads.len(), qd.triangles.len()), (1, 0));
        }
    }
}
