//! Step 5: constrained Delaunay triangulation of the nodes (spade, exact predicates), the
//! boundary segments between consecutive boundary nodes as constraints, triangles outside the
//! domain and in holes removed.
//!
//! The nodes are bulk-loaded: packed cells end close to a lattice, and cocircular points are
//! the slow path of incremental insertion (method README, spade timing notes).

mod metric;

pub use metric::flip_to_metric;

use spade::handles::FixedVertexHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation as _};

use crate::error::{Error, Result};
use crate::mesh::Point;

/// Triangles over `points`, counter-clockwise, with delaunator-style half-edges: half-edge
/// `3*t + k` runs from `triangles[t][k]` to `triangles[t][(k+1)%3]`, and `halfedges[e]` is the
/// opposite half-edge in the neighbouring triangle, or `NONE` on the domain boundary.
#[derive(Clone, Debug, Default)]
pub struct Triangulation {
    /// Node ids of each triangle, counter-clockwise.
    pub triangles: Vec<[u32; 3]>,
    /// The twin of each half-edge, or [`NONE`] on the boundary.
    pub halfedges: Vec<u32>,
}

/// The twin of a boundary half-edge: there is none (`Triangulation::halfedges`).
pub const NONE: u32 = u32::MAX;

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

/// Triangulate `points`; `loops[k]` lists the node indices around boundary loop k in order
/// (closed implicitly), whose consecutive pairs are the constraint segments.
///
/// Fails (never panics) when the loops are not a valid boundary of the nodes: duplicate
/// points, crossing segments, a node lying on a segment, a node outside the domain or in a
/// hole. Every message names the loop and segment or the node, so the caller can fix the
/// placement upstream.
pub fn triangulate(points: &[Point], loops: &[Vec<u32>]) -> Result<Triangulation> {
    triangulate_with_chains(points, loops, &[])
}

/// [`triangulate`] with `chains` too: node paths inside the domain (an embedded curve; a
/// closed one repeats its first node at its end) whose consecutive pairs are constraint
/// segments as well, so they become edges of the triangulation. Unlike the loops, crossing
/// one does not leave the domain.
pub fn triangulate_with_chains(
    points: &[Point],
    loops: &[Vec<u32>],
    chains: &[Vec<u32>],
) -> Result<Triangulation> {
    validate_input(points, loops)?;
    let mut segments: Vec<[usize; 2]> = loops
        .iter()
        .flat_map(|lp| (0..lp.len()).map(|j| [lp[j] as usize, lp[(j + 1) % lp.len()] as usize]))
        .collect();
    let loop_segments: std::collections::HashSet<(usize, usize)> = segments
        .iter()
        .map(|&[a, b]| (a.min(b), a.max(b)))
        .collect();
    for c in chains {
        if let Some(&v) = c.iter().find(|&&v| v as usize >= points.len()) {
            return Err(Error::input(format!(
                "embedded chain: node {v} does not exist ({} nodes)",
                points.len()
            )));
        }
        segments.extend(c.windows(2).map(|w| [w[0] as usize, w[1] as usize]));
    }
    let vertices: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p[0], p[1])).collect();

    // Duplicates were rejected above, so spade keeps every vertex at its input index and
    // reports conflicts in input numbering. The unwind guard is belt and braces: spade is a
    // third-party crate and this step must turn any failure into an error, not an abort of
    // the caller's process.
    let mut conflicts: Vec<[usize; 2]> = Vec::new();
    let loaded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        Cdt::try_bulk_load_cdt(vertices, segments, |e| conflicts.push(e))
    }));
    let cdt = match loaded {
        Ok(Ok(cdt)) => cdt,
        Ok(Err(e)) => {
            return Err(Error::mesh(format!(
                "constrained triangulation failed: {e}"
            )))
        }
        Err(_) => {
            return Err(Error::mesh(
                "constrained triangulation failed inside spade (near-degenerate input?)",
            ))
        }
    };
    if let Some(&[a, b]) = conflicts.first() {
        return Err(Error::mesh(format!(
            "{} crosses another boundary segment",
            describe_segment(loops, a as u32, b as u32)
        )));
    }
    if cdt.num_vertices() != points.len() {
        return Err(Error::mesh(format!(
            "triangulation kept {} of {} nodes (coincident points)",
            cdt.num_vertices(),
            points.len()
        )));
    }
    check_segments_present(&cdt, loops)?;
    for c in chains {
        for w in c.windows(2) {
            let edge = cdt.get_edge_from_neighbors(
                FixedVertexHandle::from_index(w[0] as usize),
                FixedVertexHandle::from_index(w[1] as usize),
            );
            if !edge.is_some_and(|e| e.is_constraint_edge()) {
                return Err(Error::mesh(format!(
                    "embedded chain segment (nodes {}–{}) is split: another node lies on it",
                    w[0], w[1]
                )));
            }
        }
    }
    // Without chains every constraint is a loop's (and the lookup is skipped).
    let on_loop =
        |a: usize, b: usize| chains.is_empty() || loop_segments.contains(&(a.min(b), a.max(b)));
    let inside = classify_faces(&cdt, &on_loop);
    let tri = extract(&cdt, &inside);
    check_all_nodes_used(points, &tri)?;
    Ok(tri)
}

fn loop_name(k: usize) -> String {
    if k == 0 {
        "loop 0 (outer)".to_string()
    } else {
        format!("loop {k} (hole {k})")
    }
}

/// Name the segment a–b by its loop and position in the loop, for error messages.
fn describe_segment(loops: &[Vec<u32>], a: u32, b: u32) -> String {
    for (k, lp) in loops.iter().enumerate() {
        for j in 0..lp.len() {
            let (p, q) = (lp[j], lp[(j + 1) % lp.len()]);
            if (p, q) == (a, b) || (p, q) == (b, a) {
                return format!("{}, segment {j} (nodes {p}–{q})", loop_name(k));
            }
        }
    }
    format!("segment {a}–{b}")
}

fn validate_input(points: &[Point], loops: &[Vec<u32>]) -> Result<()> {
    if points.len() >= NONE as usize {
        return Err(Error::input(format!(
            "{} nodes: too many for u32 ids",
            points.len()
        )));
    }
    for (i, p) in points.iter().enumerate() {
        for &c in p {
            if spade::validate_coordinate(c).is_err() {
                return Err(Error::input(format!(
                    "node {i} at ({}, {}): coordinate not finite or outside spade's exact range",
                    p[0], p[1]
                )));
            }
        }
    }
    if loops.is_empty() {
        return Err(Error::input("no boundary loop given"));
    }
    // A node on two loops (or twice on one) makes the boundary non-manifold: the inside/outside
    // parity of the flood fill is then not defined.
    let mut owner: Vec<Option<(usize, usize)>> = vec![None; points.len()];
    for (k, lp) in loops.iter().enumerate() {
        if lp.len() < 3 {
            return Err(Error::input(format!(
                "{} has {} nodes, needs at least 3",
                loop_name(k),
                lp.len()
            )));
        }
        for (j, &v) in lp.iter().enumerate() {
            let Some(slot) = owner.get_mut(v as usize) else {
                return Err(Error::input(format!(
                    "{}, position {j}: node {v} does not exist ({} nodes)",
                    loop_name(k),
                    points.len()
                )));
            };
            if let Some((k0, j0)) = *slot {
                return Err(Error::mesh(format!(
                    "{}, position {j}: node {v} is already on {}, position {j0}",
                    loop_name(k),
                    loop_name(k0)
                )));
            }
            *slot = Some((k, j));
        }
    }
    // Coincident points: spade would silently merge them, and a merged node would vanish
    // from the mesh.
    let mut order: Vec<u32> = (0..points.len() as u32).collect();
    order.sort_unstable_by(|&i, &j| {
        let (p, q) = (points[i as usize], points[j as usize]);
        p[0].total_cmp(&q[0])
            .then(p[1].total_cmp(&q[1]))
            .then(i.cmp(&j))
    });
    for w in order.windows(2) {
        let (p, q) = (points[w[0] as usize], points[w[1] as usize]);
        if p == q {
            return Err(Error::mesh(format!(
                "nodes {} and {} coincide at ({}, {})",
                w[0], w[1], p[0], p[1]
            )));
        }
    }
    Ok(())
}

/// spade splits a constraint at any node lying exactly on it; the result would have a boundary
/// node the caller does not know about in its loop, so it is refused.
fn check_segments_present(cdt: &Cdt, loops: &[Vec<u32>]) -> Result<()> {
    for (k, lp) in loops.iter().enumerate() {
        for j in 0..lp.len() {
            let (a, b) = (lp[j], lp[(j + 1) % lp.len()]);
            let edge = cdt.get_edge_from_neighbors(
                FixedVertexHandle::from_index(a as usize),
                FixedVertexHandle::from_index(b as usize),
            );
            if !edge.is_some_and(|e| e.is_constraint_edge()) {
                return Err(Error::mesh(format!(
                    "{}, segment {j} (nodes {a}–{b}) is split: another node lies on it",
                    loop_name(k)
                )));
            }
        }
    }
    Ok(())
}

/// Inside/outside of every face (indexed like spade's faces, 0 = outer face): a flood fill from
/// the outer face whose parity flips across each constraint, so nested loops alternate between
/// domain and hole whatever their orientation.
fn classify_faces(cdt: &Cdt, on_loop: &dyn Fn(usize, usize) -> bool) -> Vec<bool> {
    const UNSEEN: u8 = 2;
    let outer = cdt.outer_face().fix().index();
    // Neighbours as plain indices: spade hands out inner-face handles only by iteration.
    let mut nbr = vec![[(outer, false); 3]; cdt.num_all_faces()];
    let mut stack: Vec<(usize, u8)> = Vec::new();
    for face in cdt.inner_faces() {
        let f = face.fix().index();
        for (k, e) in face.adjacent_edges().iter().enumerate() {
            let other = e.rev().face().fix().index();
            let boundary =
                e.is_constraint_edge() && on_loop(e.from().fix().index(), e.to().fix().index());
            nbr[f][k] = (other, boundary);
            if other == outer {
                stack.push((f, boundary as u8));
            }
        }
    }
    let mut state = vec![UNSEEN; cdt.num_all_faces()];
    state[outer] = 0;
    while let Some((f, parity)) = stack.pop() {
        if state[f] != UNSEEN {
            continue;
        }
        state[f] = parity;
        for &(g, constraint) in &nbr[f] {
            if state[g] == UNSEEN {
                stack.push((g, parity ^ constraint as u8));
            }
        }
    }
    state.into_iter().map(|s| s == 1).collect()
}

fn extract(cdt: &Cdt, inside: &[bool]) -> Triangulation {
    let mut he_of_edge = vec![NONE; cdt.num_directed_edges()];
    let mut triangles = Vec::new();
    let mut edges = Vec::new();
    for face in cdt.inner_faces() {
        if !inside[face.fix().index()] {
            continue;
        }
        let es = face.adjacent_edges();
        let t = triangles.len() as u32;
        triangles.push(es.map(|e| e.from().fix().index() as u32));
        for (k, e) in es.iter().enumerate() {
            he_of_edge[e.fix().index()] = 3 * t + k as u32;
            edges.push(e.fix());
        }
    }
    let halfedges = edges.iter().map(|e| he_of_edge[e.rev().index()]).collect();
    Triangulation {
        triangles,
        halfedges,
    }
}

fn check_all_nodes_used(points: &[Point], tri: &Triangulation) -> Result<()> {
    let mut used = vec![false; points.len()];
    for t in &tri.triangles {
        for &v in t {
            used[v as usize] = true;
        }
    }
    if let Some(i) = used.iter().position(|&u| !u) {
        let p = points[i];
        return Err(Error::mesh(format!(
            "node {i} at ({}, {}) lies outside the domain (outside the outer loop or in a hole)",
            p[0], p[1]
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> (Vec<Point>, Vec<Vec<u32>>) {
        (
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]],
            vec![vec![0, 1, 2, 3]],
        )
    }

    #[test]
    fn square_with_centre_node_gives_four_triangles() {
        let (p, l) = square();
        let t = triangulate(&p, &l).unwrap();
        assert_eq!(t.triangles.len(), 4);
        assert_eq!(t.halfedges.iter().filter(|&&h| h == NONE).count(), 4);
    }

    #[test]
    fn node_on_a_segment_is_an_error_naming_it() {
        let (mut p, l) = square();
        p[4] = [0.5, 0.0];
        let e = triangulate(&p, &l).unwrap_err().to_string();
        assert!(e.contains("segment 0"), "{e}");
    }

    #[test]
    fn bow_tie_loop_is_an_error() {
        let p = vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        let e = triangulate(&p, &[vec![0, 1, 2, 3]])
            .unwrap_err()
            .to_string();
        assert!(e.contains("crosses"), "{e}");
    }
}
