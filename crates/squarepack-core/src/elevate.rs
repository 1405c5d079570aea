//! Step 9 (optional): second-order elements. The final mesh's quads become quad9 (Lagrange) or
//! quad8 (serendipity) and its triangles tri6: one mid-edge node per unique edge, shared by the
//! edge's two elements so the mesh stays conforming, on the exact curve for the edges the
//! caller's closure puts there and on the chord elsewhere; a quad9 adds its centre, the
//! transfinite blend of its 8 nodes. Topology only: points, elements and a closure, like the
//! split.
//!
//! Every element is then checked: det J > 0 at its nodes and Gauss points
//! ([`jacobian::sample`]). An element a curved edge folds gets that element's curved mid-edge
//! nodes put back on their chords (what Gmsh's high-order optimiser starts from too; the
//! straight element is the linear one, valid when the linear mesh is), and the count of such
//! nodes is kept: a straightened boundary mid-edge node is off the curve.

pub mod jacobian;

use rayon::prelude::*;

use crate::mesh::{element_side, side_edges, BoundaryPos, Mesh, Point, SideEdges};
use crate::vec2::lerp;
use jacobian::{quad9_centre, sample, Shape};

/// A second-order mesh. Node order follows Gmsh's and meshio's (`quad8`, `quad9`, `triangle6`;
/// VTK's quadratic and biquadratic quad and quadratic triangle; Abaqus CPS8/CPS6): the
/// corners counter-clockwise, then the mid-edge nodes of edges 0–1, 1–2, 2–3, 3–0 (a
/// triangle's 0–1, 1–2, 2–0), then (quad9) the centre.
#[derive(Clone, Debug, Default)]
pub struct CurvedMesh {
    /// Nodes of the linear mesh: the first `linear_nodes` points, the same ids.
    pub linear_nodes: usize,
    /// Node coordinates: the linear mesh's nodes first (same ids), then one mid-edge node per
    /// unique edge, then (quad9) one centre per quad.
    pub points: Vec<Point>,
    /// Where each node sits on a curve: the linear mesh's positions, then the position of each
    /// mid-edge node on the curve (`None` for straight ones and straightened ones).
    pub boundary: Vec<Option<BoundaryPos>>,
    /// Each quad's 4 corners and 4 mid-edge nodes.
    pub quads: Vec<[u32; 8]>,
    /// Each quad's centre node (quad9); empty for quad8.
    pub centres: Vec<u32>,
    /// Each triangle's 3 corners and 3 mid-edge nodes.
    pub triangles: Vec<[u32; 6]>,
    /// Mid-edge nodes the closure put on a curve (and that stayed there).
    pub curved_edges: usize,
    /// Mid-edge nodes the closure put on a curve that were put back on the chord because an
    /// element they bound folded.
    pub straightened: Vec<u32>,
}

impl CurvedMesh {
    /// The element kind of the quads: `quad9` or `quad8` (meshio's names).
    pub fn quad_type(&self) -> &'static str {
        if self.centres.is_empty() && !self.quads.is_empty() {
            "quad8"
        } else {
            "quad9"
        }
    }
    /// Node ids of quad `e` in node order: 8 for quad8, 9 for quad9.
    pub fn quad_nodes(&self, e: usize) -> Vec<u32> {
        let mut v = self.quads[e].to_vec();
        if let Some(&c) = self.centres.get(e) {
            v.push(c);
        }
        v
    }
}

/// How the elements of a [`CurvedMesh`] score, over its quads and triangles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CurvedScore {
    /// Elements with at least one mid-edge node on a curve.
    pub curved_elements: usize,
    /// Elements whose det J is ≤ 0 at a node or Gauss point.
    pub inverted: usize,
    /// Smallest scaled Jacobian over the Gauss points of the curved elements (`None` if none).
    pub scaled_jacobian_min: Option<f64>,
    /// Smallest det J at a node or Gauss point over that element's mean |det J|, over all
    /// elements.
    pub det_min_rel: Option<f64>,
}

/// Elevate a linear mesh (its `points`, `boundary` positions, `quads`, `triangles`) to second
/// order; quad8 when `serendipity`, else quad9. `on_curve(a, b, boundary_edge)` is asked for
/// every edge whose two ends have boundary positions, with the ends in the order of the first
/// element that runs the edge (`boundary_edge`: one element uses it), and gives the mid-edge
/// node on the curve, or `None` for the chord midpoint — the closure [`crate::split_all_quad_along`]
/// takes.
pub fn elevate(
    points: &[Point],
    boundary: &[Option<BoundaryPos>],
    quads: &[[u32; 4]],
    triangles: &[[u32; 3]],
    serendipity: bool,
    on_curve: &dyn Fn(u32, u32, bool) -> Option<(Point, BoundaryPos)>,
) -> CurvedMesh {
    let nq = quads.len();
    let n_sides = 4 * nq + 3 * triangles.len();
    let side_ends = |s: usize| element_side(quads, triangles, s);
    let SideEdges {
        edge_of_side,
        first_side,
        uses,
    } = side_edges(n_sides, side_ends);

    let n_pts = points.len();
    let n_edges = first_side.len();
    let mut pts: Vec<Point> = Vec::with_capacity(n_pts + n_edges + nq);
    pts.extend_from_slice(points);
    pts.par_extend(first_side.par_iter().map(|&s| {
        let (a, b) = side_ends(s as usize);
        lerp(points[a as usize], points[b as usize], 0.5)
    }));
    let mut bnd: Vec<Option<BoundaryPos>> = (0..n_pts)
        .map(|i| boundary.get(i).copied().flatten())
        .collect();
    bnd.resize(n_pts + n_edges, None);
    let mut curved = vec![false; n_edges];
    for e in 0..n_edges {
        let (a, b) = side_ends(first_side[e] as usize);
        if bnd[a as usize].is_none() || bnd[b as usize].is_none() {
            continue;
        }
        if let Some((p, pos)) = on_curve(a, b, uses[e] == 1) {
            pts[n_pts + e] = p;
            bnd[n_pts + e] = Some(pos);
            curved[e] = true;
        }
    }

    let mid = |s: usize| (n_pts as u32) + edge_of_side[s];
    let quads8: Vec<[u32; 8]> = (0..nq)
        .map(|e| {
            let q = quads[e];
            let s = 4 * e;
            [
                q[0],
                q[1],
                q[2],
                q[3],
                mid(s),
                mid(s + 1),
                mid(s + 2),
                mid(s + 3),
            ]
        })
        .collect();
    let tris6: Vec<[u32; 6]> = (0..triangles.len())
        .map(|e| {
            let t = triangles[e];
            let s = 4 * nq + 3 * e;
            [t[0], t[1], t[2], mid(s), mid(s + 1), mid(s + 2)]
        })
        .collect();
    let quad_shape = if serendipity {
        Shape::Quad8
    } else {
        Shape::Quad9
    };

    // Straighten, element by element, until no curved element folds. Each round puts at least
    // one curved node back on its chord, so it ends; a straight element is the linear one.
    let mut straightened = Vec::new();
    loop {
        let folded: Vec<usize> = (0..quads8.len() + tris6.len())
            .into_par_iter()
            .filter(|&e| {
                let (ids, shape) = element(&quads8, &tris6, e, quad_shape);
                ids.iter()
                    .any(|&v| v as usize >= n_pts && curved[v as usize - n_pts])
                    && element_sample(&pts, &ids, shape).det_min_rel <= 0.0
            })
            .collect();
        if folded.is_empty() {
            break;
        }
        for e in folded {
            let (ids, _) = element(&quads8, &tris6, e, quad_shape);
            for &v in ids.iter().filter(|&&v| v as usize >= n_pts) {
                let k = v as usize - n_pts;
                if curved[k] {
                    curved[k] = false;
                    let (a, b) = side_ends(first_side[k] as usize);
                    pts[v as usize] = lerp(points[a as usize], points[b as usize], 0.5);
                    bnd[v as usize] = None;
                    straightened.push(v);
                }
            }
        }
    }
    straightened.sort_unstable();

    let centres = if serendipity {
        Vec::new()
    } else {
        let first = pts.len() as u32;
        let c: Vec<Point> = quads8
            .par_iter()
            .map(|q| quad9_centre(&q.map(|v| pts[v as usize])))
            .collect();
        pts.extend(c);
        bnd.resize(pts.len(), None);
        (0..nq as u32).map(|e| first + e).collect()
    };
    CurvedMesh {
        linear_nodes: n_pts,
        points: pts,
        boundary: bnd,
        quads: quads8,
        centres,
        triangles: tris6,
        curved_edges: curved.iter().filter(|&&c| c).count(),
        straightened,
    }
}

/// Element `e` (quads first) as its mid-edge-carrying node ids and its shape; a quad9's centre
/// is derived from the others wherever it is sampled.
fn element(q: &[[u32; 8]], t: &[[u32; 6]], e: usize, quad: Shape) -> (Vec<u32>, Shape) {
    if e < q.len() {
        (q[e].to_vec(), quad)
    } else {
        (t[e - q.len()].to_vec(), Shape::Tri6)
    }
}

fn element_sample(pts: &[Point], ids: &[u32], shape: Shape) -> jacobian::JacobianSample {
    let mut nodes: Vec<Point> = ids.iter().map(|&v| pts[v as usize]).collect();
    if shape == Shape::Quad9 {
        nodes.truncate(8);
        nodes.push(quad9_centre(&nodes));
    }
    sample(shape, &nodes)
}

/// Score every element of `m` by its Jacobian at its nodes and Gauss points.
pub fn score(m: &CurvedMesh) -> CurvedScore {
    let is_curved = |v: u32| (v as usize) >= m.linear_nodes && m.boundary[v as usize].is_some();
    let quad = if m.centres.is_empty() {
        Shape::Quad8
    } else {
        Shape::Quad9
    };
    let per: Vec<(bool, jacobian::JacobianSample)> = (0..m.quads.len() + m.triangles.len())
        .into_par_iter()
        .map(|e| {
            let (ids, shape) = if e < m.quads.len() {
                (m.quad_nodes(e), quad)
            } else {
                (m.triangles[e - m.quads.len()].to_vec(), Shape::Tri6)
            };
            let nodes: Vec<Point> = ids.iter().map(|&v| m.points[v as usize]).collect();
            let curved = ids.iter().any(|&v| is_curved(v));
            (curved, sample(shape, &nodes))
        })
        .collect();
    let min = |it: &mut dyn Iterator<Item = f64>| it.reduce(f64::min);
    CurvedScore {
        curved_elements: per.iter().filter(|p| p.0).count(),
        inverted: per.iter().filter(|p| p.1.det_min_rel <= 0.0).count(),
        scaled_jacobian_min: min(&mut per.iter().filter(|p| p.0).map(|p| p.1.scaled_gauss_min)),
        det_min_rel: min(&mut per.iter().map(|p| p.1.det_min_rel)),
    }
}

/// [`elevate`] of a [`Mesh`].
pub fn elevate_mesh(
    mesh: &Mesh,
    serendipity: bool,
    on_curve: &dyn Fn(u32, u32, bool) -> Option<(Point, BoundaryPos)>,
) -> CurvedMesh {
    elevate(
        &mesh.points,
        &mesh.boundary,
        &mesh.quads,
        &mesh.triangles,
        serendipity,
        on_curve,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pos(s: f64) -> Option<BoundaryPos> {
        Some(BoundaryPos { loop_id: 0, s })
    }

    /// A flat quad whose bottom edge is a boundary edge; the "curve" puts its mid-edge node at
    /// `m`.
    fn flat_quad(m: Point, serendipity: bool) -> CurvedMesh {
        let points = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.2], [0.0, 0.2]];
        let boundary = vec![pos(0.0), pos(1.0), None, None];
        elevate(
            &points,
            &boundary,
            &[[0, 1, 2, 3]],
            &[],
            serendipity,
            &|a, b, edge| {
                (edge && a == 0 && b == 1).then_some((m, BoundaryPos { loop_id: 0, s: 0.5 }))
            },
        )
    }

    #[test]
    fn a_mild_curve_keeps_its_node_on_the_curve() {
        let m = flat_quad([0.5, -0.05], false);
        assert_eq!(m.straightened, Vec::<u32>::new());
        assert_eq!(m.curved_edges, 1);
        assert_eq!(m.quads[0][4], 4, "edge 0-1 is numbered first");
        assert_eq!(m.points[4], [0.5, -0.05]);
        // The centre follows the bent side: Σ mid / 2 − Σ corner / 4.
        let c = m.points[m.centres[0] as usize];
        assert!(
            (c[0] - 0.5).abs() < 1e-15 && (c[1] - 0.075).abs() < 1e-15,
            "{c:?}"
        );
        assert_eq!(score(&m).inverted, 0);
        assert_eq!(score(&m).curved_elements, 1);
    }

    #[test]
    fn a_curve_through_the_element_is_straightened_and_counted() {
        for serendipity in [false, true] {
            let m = flat_quad([0.5, 0.35], serendipity);
            assert_eq!(m.straightened, vec![4]);
            assert_eq!(m.curved_edges, 0);
            assert_eq!(m.points[4], [0.5, 0.0]);
            assert_eq!(m.boundary[4], None, "off the curve: no position");
            let s = score(&m);
            assert_eq!((s.inverted, s.curved_elements), (0, 0));
            assert!(s.det_min_rel.unwrap() > 0.0);
        }
    }

    #[test]
    fn two_quads_share_their_edge_node() {
        let points = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [0.0, 1.0],
        ];
        let quads = [[0, 1, 4, 5], [1, 2, 3, 4]];
        let m = elevate(&points, &[], &quads, &[], true, &|_, _, _| None);
        // 7 unique edges, no centres.
        assert_eq!(m.points.len(), 6 + 7);
        assert!(m.centres.is_empty());
        assert_eq!(m.quad_type(), "quad8");
        // Quad 0's edge 1-2 (nodes 1-4) is quad 1's edge 3-0 (nodes 4-1).
        assert_eq!(m.quads[0][5], m.quads[1][7]);
        let p = m.points[m.quads[0][5] as usize];
        assert_eq!(p, [1.0, 0.5]);
    }
}
