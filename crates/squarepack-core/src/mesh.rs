//! The data model shared by the topology steps: flat arrays, as in meshio's `Mesh(points, cells)`
//! and delaunator's `triangles`. Nothing here knows how the nodes were placed.

/// A point in the plane.
pub type Point = [f64; 2];

/// Where a boundary node sits: loop `loop_id` of the domain (0 = outer, 1.. = holes, in case
/// order) at arc length `s` from that loop's start. The loop turns this into a curve and that
/// curve's own parameter ([`crate::Domain::curve_at`]), so output groups can be named
/// by loop or by curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryPos {
    /// The loop: 0 = outer, 1.. = holes in case order.
    pub loop_id: u32,
    /// Arc length from the loop's start, in [0, loop length).
    pub s: f64,
}

/// A 2D mesh of quadrilaterals and (in quad-dominant mode) triangles, counter-clockwise.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Node coordinates.
    pub points: Vec<Point>,
    /// Node ids of each quad.
    pub quads: Vec<[u32; 4]>,
    /// Node ids of each triangle (empty for an all-quad mesh).
    pub triangles: Vec<[u32; 3]>,
    /// `Some` for every node on the domain boundary, `None` inside.
    pub boundary: Vec<Option<BoundaryPos>>,
}

/// The rows of a boundary layer in a mesh: which nodes stand in a column from the wall up, and
/// what the rows were asked to be (lengths in the mesh's units).
#[derive(Clone, Debug, Default)]
pub struct LayerColumns {
    /// The wall loop (`outer`, `hole_1`, …).
    pub loop_name: String,
    /// The first row's target height.
    pub first: f64,
    /// The target growth ratio.
    pub growth: f64,
    /// The layer's thickness.
    pub thickness: f64,
    /// Each column's node ids from the wall to the layer's inner edge, in wall order;
    /// neighbouring columns of a fan share their wall node.
    pub columns: Vec<Vec<u32>>,
}

impl Mesh {
    /// Quads plus triangles.
    pub fn element_count(&self) -> usize {
        self.quads.len() + self.triangles.len()
    }
}

impl Mesh {
    /// The element sides no other element shares (each as its element runs it, quads' before
    /// triangles', in element order), and the loop each lies on: the larger loop index of its
    /// two nodes, `None` when neither is on the boundary. Output files name their boundary
    /// groups by it.
    pub fn boundary_edges(&self) -> Vec<([u32; 2], Option<u32>)> {
        let n_sides = 4 * self.quads.len() + 3 * self.triangles.len();
        let side_ends = |s: usize| element_side(&self.quads, &self.triangles, s);
        let edges = side_edges(n_sides, side_ends);
        let loop_of = |n: u32| self.boundary.get(n as usize).copied().flatten();
        (0..n_sides)
            .filter(|&s| edges.uses[edges.edge_of_side[s] as usize] == 1)
            .map(|s| {
                let (a, b) = side_ends(s);
                let l = match (loop_of(a), loop_of(b)) {
                    (Some(p), Some(q)) => Some(p.loop_id.max(q.loop_id)),
                    (p, q) => p.or(q).map(|p| p.loop_id),
                };
                ([a, b], l)
            })
            .collect()
    }
}

/// Side `s` of the elements, numbered quads' first (4 a quad, in element order), then
/// triangles' (3 each): its two ends as the element runs it.
#[inline]
pub(crate) fn element_side(quads: &[[u32; 4]], triangles: &[[u32; 3]], s: usize) -> (u32, u32) {
    let nq = 4 * quads.len();
    if s < nq {
        let q = &quads[s / 4];
        (q[s % 4], q[(s + 1) % 4])
    } else {
        let t = &triangles[(s - nq) / 3];
        let k = (s - nq) % 3;
        (t[k], t[(k + 1) % 3])
    }
}

/// The unique edges of a mesh's element sides (side `s` runs `side_ends(s)`), numbered by
/// sorting the sides' (lower, higher) node keys: no hash map, and a numbering that does not
/// depend on the thread count. The split and the order-2 elevation both put one node on every
/// edge through it.
pub(crate) struct SideEdges {
    /// The edge each side runs along.
    pub edge_of_side: Vec<u32>,
    /// Each edge's first side in key order (its ends in that side's direction).
    pub first_side: Vec<u32>,
    /// How many sides run along each edge (1 on the mesh's boundary).
    pub uses: Vec<u32>,
}

pub(crate) fn side_edges<F>(n_sides: usize, side_ends: F) -> SideEdges
where
    F: Fn(usize) -> (u32, u32) + Sync,
{
    use rayon::prelude::*;
    let ends: Vec<(u32, u32)> = (0..n_sides)
        .into_par_iter()
        .map(|s| {
            let (a, b) = side_ends(s);
            (a.min(b), a.max(b))
        })
        .collect();
    // A counting sort by the lower node, then each node's few sides sorted by (higher node,
    // side): the order of sorting every side's (key, side), in linear time (sorting the keys
    // took most of the conversion of a 10⁶-element mesh for its files).
    let nodes = ends
        .iter()
        .map(|&(_, hi)| hi as usize + 1)
        .max()
        .unwrap_or(0);
    let mut start = vec![0u32; nodes + 1];
    for &(lo, _) in &ends {
        start[lo as usize + 1] += 1;
    }
    for k in 0..nodes {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut sorted = vec![(0u32, 0u32); n_sides];
    for (s, &(lo, hi)) in ends.iter().enumerate() {
        sorted[fill[lo as usize] as usize] = (hi, s as u32);
        fill[lo as usize] += 1;
    }
    let mut edges = SideEdges {
        edge_of_side: vec![0u32; n_sides],
        first_side: Vec::new(),
        uses: Vec::new(),
    };
    for k in 0..nodes {
        let bucket = &mut sorted[start[k] as usize..start[k + 1] as usize];
        bucket.sort_unstable();
        for i in 0..bucket.len() {
            let (hi, s) = bucket[i];
            if i == 0 || bucket[i - 1].0 != hi {
                edges.first_side.push(s);
                edges.uses.push(0);
            }
            let e = edges.first_side.len() - 1;
            edges.uses[e] += 1;
            edges.edge_of_side[s as usize] = e as u32;
        }
    }
    edges
}
