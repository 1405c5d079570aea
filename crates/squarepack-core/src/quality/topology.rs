//! Edges, node degrees and the boundary, found from the element connectivity alone so that
//! meshes from other meshers (which carry no boundary flags) are measured the same way.

use crate::mesh::{element_side, side_edges};

/// An edge `a < b` and how the elements use it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct EdgeUse {
    pub a: u32,
    pub b: u32,
    /// Element sides running a → b.
    pub forward: u32,
    /// Element sides running b → a.
    pub backward: u32,
}

impl EdgeUse {
    pub fn uses(&self) -> u32 {
        self.forward + self.backward
    }

    /// Two elements sharing an edge must traverse it in opposite directions; anything else
    /// is an overlap, a fold or a flipped element.
    pub fn conforming(&self) -> bool {
        self.forward <= 1 && self.backward <= 1
    }
}

pub(super) struct Topology {
    /// Unique edges, sorted by (a, b): the order is fixed so every later pass is deterministic.
    pub edges: Vec<EdgeUse>,
    pub degree: Vec<u32>,
    pub on_boundary: Vec<bool>,
    pub used: Vec<bool>,
    /// Closed chains of boundary edges (connected components of the boundary-edge graph).
    pub boundary_loops: usize,
    /// Connected components of the mesh (nodes joined by element edges).
    pub components: usize,
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // Attach the larger root to the smaller: any fixed rule keeps this deterministic.
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi as usize] = lo;
    }
}

/// Number of distinct union-find roots among the nodes selected by `member`.
fn count_components(n: usize, edges: impl Iterator<Item = (u32, u32)>, member: &[bool]) -> usize {
    let mut parent: Vec<u32> = (0..n as u32).collect();
    for (a, b) in edges {
        union(&mut parent, a, b);
    }
    (0..n as u32)
        .filter(|&i| member[i as usize] && find(&mut parent, i) == i)
        .count()
}

/// Indices must be in range (the caller checks).
pub(super) fn build(n_nodes: usize, quads: &[[u32; 4]], triangles: &[[u32; 3]]) -> Topology {
    // The unique edges in (lower node, higher node) order, each with how many sides run it
    // each way; a side from a repeated vertex has no direction (the element is reported
    // degenerate) and makes no edge.
    let n_sides = 4 * quads.len() + 3 * triangles.len();
    let side_ends = |s: usize| element_side(quads, triangles, s);
    let sides = side_edges(n_sides, side_ends);
    let mut ways = vec![[0u32; 2]; sides.uses.len()];
    for s in 0..n_sides {
        let (a, b) = side_ends(s);
        if a != b {
            ways[sides.edge_of_side[s] as usize][usize::from(a > b)] += 1;
        }
    }
    let edges: Vec<EdgeUse> = sides
        .first_side
        .iter()
        .zip(&ways)
        .filter(|(_, w)| w[0] + w[1] > 0)
        .map(|(&s, w)| {
            let (a, b) = side_ends(s as usize);
            EdgeUse {
                a: a.min(b),
                b: a.max(b),
                forward: w[0],
                backward: w[1],
            }
        })
        .collect();

    let mut degree = vec![0u32; n_nodes];
    let mut on_boundary = vec![false; n_nodes];
    for e in &edges {
        degree[e.a as usize] += 1;
        degree[e.b as usize] += 1;
        if e.uses() == 1 {
            on_boundary[e.a as usize] = true;
            on_boundary[e.b as usize] = true;
        }
    }
    let mut used = vec![false; n_nodes];
    for v in quads.iter().flatten().chain(triangles.iter().flatten()) {
        used[*v as usize] = true;
    }

    let boundary_loops = count_components(
        n_nodes,
        edges.iter().filter(|e| e.uses() == 1).map(|e| (e.a, e.b)),
        &on_boundary,
    );
    let components = count_components(n_nodes, edges.iter().map(|e| (e.a, e.b)), &used);

    Topology {
        edges,
        degree,
        on_boundary,
        used,
        boundary_loops,
        components,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_quads_share_one_edge() {
        // 3---4---5
        // |   |   |
        // 0---1---2
        let quads = [[0, 1, 4, 3], [1, 2, 5, 4]];
        let t = build(6, &quads, &[]);
        assert_eq!(t.edges.len(), 7);
        let shared = t.edges.iter().find(|e| (e.a, e.b) == (1, 4)).unwrap();
        assert_eq!((shared.forward, shared.backward), (1, 1));
        assert!(t.on_boundary.iter().all(|&b| b));
        assert_eq!(t.degree, vec![2, 3, 2, 2, 3, 2]);
        assert_eq!((t.boundary_loops, t.components), (1, 1));
    }

    #[test]
    fn flipped_neighbour_uses_the_shared_edge_twice_forward() {
        let quads = [[0, 1, 4, 3], [1, 4, 5, 2]];
        let t = build(6, &quads, &[]);
        let shared = t.edges.iter().find(|e| (e.a, e.b) == (1, 4)).unwrap();
        assert!(!shared.conforming());
    }
}
