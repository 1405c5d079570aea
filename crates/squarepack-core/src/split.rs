//! Step 7: the all-quad mesh. Each quad is split into 4 and each triangle into 3 at edge
//! midpoints and centroids; a boundary edge's midpoint goes onto the true curve.

use rayon::prelude::*;

use crate::merge::QuadDominant;
use crate::mesh::{side_edges, BoundaryPos, Mesh, Point, SideEdges};
use crate::polygon::min_corner_sine;
use crate::vec2::{lerp, mean};

/// Steps by which a boundary midpoint is pulled back from the curve toward the chord when no
/// centroid position keeps its element's sub-quads valid (a curve too tight for the element).
/// The last step is the chord midpoint itself, where the split of a convex element is valid.
const PULL_BACK_STEPS: usize = 8;

/// Element `e` of the quad-dominant mesh: quads first, then triangles.
fn element(qd: &QuadDominant, e: usize) -> &[u32] {
    if e < qd.quads.len() {
        &qd.quads[e]
    } else {
        &qd.triangles[e - qd.quads.len()]
    }
}

fn first_side(qd: &QuadDominant, e: usize) -> usize {
    if e < qd.quads.len() {
        4 * e
    } else {
        4 * qd.quads.len() + 3 * (e - qd.quads.len())
    }
}

/// `boundary[i]` says where node i sits on the boundary (None inside); `midpoint(a, b)` gives
/// the true-curve point between two boundary positions, and its position.
///
/// New nodes follow the input ones: one midpoint per edge (shared by the two elements of an
/// interior edge, so the result conforms), then one centroid per element (quads, then
/// triangles). A boundary edge (used by one element) whose two ends have boundary positions
/// gets its midpoint from `midpoint`, called with the ends in the element's counter-clockwise
/// order; any other edge gets the chord midpoint. Where a tight curve would fold a sub-quad,
/// the element's centroid is moved, and if that is not enough its boundary midpoints are
/// pulled back toward the chord (they then keep their recorded position but leave the curve).
pub fn split_all_quad(
    points: &[Point],
    boundary: &[Option<BoundaryPos>],
    qd: &QuadDominant,
    midpoint: &dyn Fn(BoundaryPos, BoundaryPos) -> (Point, BoundaryPos),
) -> Mesh {
    let on_curve = |a: u32, b: u32, boundary_edge: bool| {
        let (pa, pb) = (boundary[a as usize]?, boundary[b as usize]?);
        boundary_edge.then(|| midpoint(pa, pb))
    };
    split_all_quad_along(points, boundary, qd, &on_curve)
}

/// [`split_all_quad`] where the caller says which edges run along a curve:
/// `on_curve(a, b, boundary_edge)` is asked for every edge whose two ends have boundary
/// positions (`boundary_edge`: one element uses it) and gives its midpoint on the curve, or
/// `None` for the chord midpoint. A mesh of several regions puts the midpoints of the edges
/// along a curve they share (used by two elements) on that curve this way.
pub fn split_all_quad_along(
    points: &[Point],
    boundary: &[Option<BoundaryPos>],
    qd: &QuadDominant,
    on_curve: &dyn Fn(u32, u32, bool) -> Option<(Point, BoundaryPos)>,
) -> Mesh {
    let n_elem = qd.quads.len() + qd.triangles.len();
    let n_sides = 4 * qd.quads.len() + 3 * qd.triangles.len();
    let side_ends = |s: usize| -> (u32, u32) {
        let (e, j) = if s < 4 * qd.quads.len() {
            (s / 4, s % 4)
        } else {
            let r = s - 4 * qd.quads.len();
            (qd.quads.len() + r / 3, r % 3)
        };
        let el = element(qd, e);
        (el[j], el[(j + 1) % el.len()])
    };

    let SideEdges {
        edge_of_side,
        first_side: edge_first_side,
        uses: edge_uses,
    } = side_edges(n_sides, side_ends);

    let n_pts = points.len();
    let n_edges = edge_first_side.len();
    let mut pts = Vec::with_capacity(n_pts + n_edges + n_elem);
    pts.extend_from_slice(points);
    let mut bnd: Vec<Option<BoundaryPos>> = Vec::with_capacity(pts.capacity());
    bnd.extend((0..n_pts).map(|i| boundary.get(i).copied().flatten()));
    pts.par_extend(edge_first_side.par_iter().map(|&s| {
        let (a, b) = side_ends(s as usize);
        lerp(points[a as usize], points[b as usize], 0.5)
    }));
    bnd.resize(n_pts + n_edges, None);
    // Chord midpoint of every curved boundary edge, kept for the pull-back fallback.
    let mut chord: Vec<Option<Point>> = vec![None; n_edges];
    for e in 0..n_edges {
        let (a, b) = side_ends(edge_first_side[e] as usize);
        if bnd[a as usize].is_none() || bnd[b as usize].is_none() {
            continue;
        }
        if let Some((p, pos)) = on_curve(a, b, edge_uses[e] == 1) {
            chord[e] = Some(pts[n_pts + e]);
            pts[n_pts + e] = p;
            bnd[n_pts + e] = Some(pos);
        }
    }
    pts.par_extend((0..n_elem).into_par_iter().map(|e| {
        let el = element(qd, e);
        mean(el.iter().map(|&v| points[v as usize]))
    }));
    bnd.resize(pts.len(), None);

    let edge_of_side = &edge_of_side;
    let quads: Vec<[u32; 4]> = (0..n_elem)
        .into_par_iter()
        .flat_map_iter(|e| {
            let el = element(qd, e);
            let s0 = first_side(qd, e);
            let n = el.len();
            let c = (n_pts + n_edges + e) as u32;
            let mid = move |j: usize| (n_pts as u32) + edge_of_side[s0 + j];
            // Corner j keeps its vertex, the midpoints of its two sides and the centroid, in
            // the element's own counter-clockwise order.
            (0..n).map(move |j| [el[j], mid(j), c, mid((j + n - 1) % n)])
        })
        .collect();

    for e in 0..n_elem {
        let s0 = first_side(qd, e);
        let n = element(qd, e).len();
        if (0..n).any(|j| chord[edge_of_side[s0 + j] as usize].is_some()) {
            untangle(
                &mut pts,
                &quads[s0..s0 + n],
                &edge_of_side[s0..s0 + n],
                &chord,
                n_pts,
            );
        }
    }

    Mesh {
        points: pts,
        quads,
        triangles: Vec::new(),
        boundary: bnd,
    }
}

/// Make the sub-quads of one element valid after its boundary midpoints went onto the curve.
/// Only nodes private to the element move: its centroid, then its own boundary midpoints.
fn untangle(
    pts: &mut [Point],
    subs: &[[u32; 4]],
    edges: &[u32],
    chord: &[Option<Point>],
    n_pts: usize,
) {
    let quality = |pts: &[Point]| {
        subs.iter()
            .map(|q| min_corner_sine(&q.map(|v| pts[v as usize])))
            .fold(f64::INFINITY, f64::min)
    };
    if quality(pts) > 0.0 {
        return;
    }
    let c = subs[0][2] as usize;
    let corners: Vec<usize> = subs.iter().map(|q| q[0] as usize).collect();
    let mids: Vec<usize> = subs.iter().map(|q| q[1] as usize).collect();
    let curved: Vec<(usize, Point, Point)> = edges
        .iter()
        .filter_map(|&e| {
            chord[e as usize].map(|ch| (n_pts + e as usize, ch, pts[n_pts + e as usize]))
        })
        .collect();
    for step in 0..=PULL_BACK_STEPS {
        let t = 1.0 - step as f64 / PULL_BACK_STEPS as f64;
        for &(m, ch, curve) in &curved {
            pts[m] = lerp(ch, curve, t);
        }
        // The centroid candidates lean toward the midpoints, the nodes a tight curve moved.
        let vc = mean(corners.iter().map(|&v| pts[v]));
        let mc = mean(mids.iter().map(|&v| pts[v]));
        let mut best = (f64::NEG_INFINITY, vc);
        for k in 0..=4 {
            let cand = lerp(vc, mc, 0.5 * k as f64);
            pts[c] = cand;
            let q = quality(pts);
            if q > best.0 {
                best = (q, cand);
            }
        }
        pts[c] = best.1;
        if best.0 > 0.0 {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pos(s: f64) -> Option<BoundaryPos> {
        Some(BoundaryPos { loop_id: 0, s })
    }

    /// One triangle whose bottom edge lies on a "curve" given by the closure, as a tight hole
    /// would bend it into the element.
    fn split_triangle_with_bottom_midpoint(m: Point) -> Mesh {
        let points = vec![[0.0, 0.0], [1.0, 0.0], [0.5, 1.0]];
        let boundary = vec![pos(0.0), pos(1.0), None];
        let qd = QuadDominant {
            quads: vec![],
            triangles: vec![[0, 1, 2]],
        };
        split_all_quad(&points, &boundary, &qd, &|a, b| {
            (
                m,
                BoundaryPos {
                    loop_id: 0,
                    s: 0.5 * (a.s + b.s),
                },
            )
        })
    }

    fn min_quality(m: &Mesh) -> f64 {
        m.quads
            .iter()
            .map(|q| min_corner_sine(&q.map(|v| m.points[v as usize])))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn tight_curve_is_fixed_by_moving_the_centroid() {
        // The midpoint lands above the centroid (1/3): the chord-centroid split would fold.
        let m = split_triangle_with_bottom_midpoint([0.5, 0.4]);
        assert!(min_quality(&m) > 0.0);
        assert_eq!(m.points[3], [0.5, 0.4], "midpoint must stay on the curve");
    }

    #[test]
    fn curve_through_the_element_falls_back_toward_the_chord() {
        let m = split_triangle_with_bottom_midpoint([0.5, 0.95]);
        assert!(min_quality(&m) > 0.0);
    }
}
