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

    /// Renumbers the nodes: the boundary nodes first, loop by loop along each loop, then the
    /// others in Z order (Morton order) of their positions; and puts the quads, then the
    /// triangles, in the order of their lowest new node id. The same mesh, each element's
    /// nodes in the same cyclic order; ties keep their old order, so the numbering is a
    /// function of the mesh alone, on any number of threads.
    ///
    /// Why: every later pass (smoothing, the quality report, the files) visits the elements in
    /// order and reads their nodes. Numbered as the packing grew its rows and the split
    /// appended its nodes, one element's nodes lay megabytes apart once the mesh outgrew the
    /// caches. The boundary nodes in loop order keep a file's node blocks one per curve.
    pub fn renumber_spatially(&mut self) {
        use rayon::prelude::*;
        let n = self.points.len();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &self.points {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let scale = |k: usize| {
            let extent = hi[k] - lo[k];
            if extent > 0.0 && extent.is_finite() {
                f64::from(u32::MAX) / extent
            } else {
                0.0
            }
        };
        let (sx, sy) = (scale(0), scale(1));
        // `as` saturates: a NaN coordinate gets key 0, still a fixed order.
        let quantised = |x: f64, o: f64, k: f64| ((x - o) * k) as u32;
        let on_boundary = |i: usize| self.boundary.get(i).copied().flatten();
        let mut along: Vec<(u32, f64, u32)> = (0..n)
            .filter_map(|i| on_boundary(i).map(|b| (b.loop_id, b.s, i as u32)))
            .collect();
        along.par_sort_unstable_by(|a, b| {
            a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2))
        });
        let mut inside: Vec<(u64, u32)> = self
            .points
            .par_iter()
            .enumerate()
            .filter(|&(i, _)| on_boundary(i).is_none())
            .map(|(i, p)| {
                let key = spread_bits(quantised(p[0], lo[0], sx))
                    | (spread_bits(quantised(p[1], lo[1], sy)) << 1);
                (key, i as u32)
            })
            .collect();
        inside.par_sort_unstable();
        let order: Vec<u32> = along
            .iter()
            .map(|a| a.2)
            .chain(inside.iter().map(|a| a.1))
            .collect();
        let mut new_id = vec![0u32; n];
        for (k, &old) in order.iter().enumerate() {
            new_id[old as usize] = k as u32;
        }
        self.points = order
            .par_iter()
            .map(|&old| self.points[old as usize])
            .collect();
        if self.boundary.len() == n {
            self.boundary = order
                .par_iter()
                .map(|&old| self.boundary[old as usize])
                .collect();
        }
        // An id past the nodes (a broken mesh, which the quality report names) is kept as it is.
        let renamed = |v: u32| new_id.get(v as usize).copied().unwrap_or(v);
        self.quads = in_node_order(&self.quads, renamed);
        self.triangles = in_node_order(&self.triangles, renamed);
    }
}

/// The bits of `v` spread to the even bits of a u64 (Z-order interleaving).
fn spread_bits(v: u32) -> u64 {
    let mut v = u64::from(v);
    v = (v | (v << 16)) & 0x0000_ffff_0000_ffff;
    v = (v | (v << 8)) & 0x00ff_00ff_00ff_00ff;
    v = (v | (v << 4)) & 0x0f0f_0f0f_0f0f_0f0f;
    v = (v | (v << 2)) & 0x3333_3333_3333_3333;
    (v | (v << 1)) & 0x5555_5555_5555_5555
}

/// `elements` with their nodes renamed, in the order of their lowest new id (ties in their
/// old order).
fn in_node_order<const N: usize>(
    elements: &[[u32; N]],
    renamed: impl Fn(u32) -> u32 + Sync,
) -> Vec<[u32; N]> {
    use rayon::prelude::*;
    let renamed: Vec<[u32; N]> = elements.par_iter().map(|e| e.map(&renamed)).collect();
    let mut order: Vec<(u32, u32)> = renamed
        .par_iter()
        .enumerate()
        .map(|(k, e)| (e.iter().copied().min().unwrap_or(0), k as u32))
        .collect();
    order.par_sort_unstable();
    order
        .par_iter()
        .map(|&(_, k)| renamed[k as usize])
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A k × k grid of unit quads, its nodes numbered in a scrambled order, the boundary nodes
    /// on loop 0 at their arc length from (0, 0) anticlockwise.
    fn scrambled_grid(k: u32) -> Mesh {
        let side = k + 1;
        let n = side * side;
        // A bijection of 0..n: multiplication by a number prime to n.
        let stride = (1..).map(|m| 7 + m).find(|m| gcd(*m, n) == 1).unwrap();
        let id = |i: u32, j: u32| ((j * side + i) * stride) % n;
        let mut mesh = Mesh {
            points: vec![[0.0; 2]; n as usize],
            boundary: vec![None; n as usize],
            ..Default::default()
        };
        let k = k as f64;
        for j in 0..side {
            for i in 0..side {
                let (x, y) = (i as f64, j as f64);
                mesh.points[id(i, j) as usize] = [x, y];
                let s = if y == 0.0 {
                    Some(x)
                } else if x == k {
                    Some(k + y)
                } else if y == k {
                    Some(3.0 * k - x)
                } else if x == 0.0 {
                    Some(4.0 * k - y)
                } else {
                    None
                };
                mesh.boundary[id(i, j) as usize] = s.map(|s| BoundaryPos { loop_id: 0, s });
            }
        }
        for j in 0..side - 1 {
            for i in 0..side - 1 {
                mesh.quads
                    .push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        mesh
    }

    fn gcd(a: u32, b: u32) -> u32 {
        if b == 0 {
            a
        } else {
            gcd(b, a % b)
        }
    }

    /// Each quad as its corner positions, starting from its lowest corner (x, then y), sorted.
    fn quads_by_position(m: &Mesh) -> Vec<[[u64; 2]; 4]> {
        let mut out: Vec<[[u64; 2]; 4]> = m
            .quads
            .iter()
            .map(|q| {
                let c = q.map(|v| m.points[v as usize].map(f64::to_bits));
                let first = (0..4).min_by_key(|&k| c[k]).unwrap();
                [0, 1, 2, 3].map(|k| c[(first + k) % 4])
            })
            .collect();
        out.sort();
        out
    }

    #[test]
    fn renumbering_keeps_the_mesh_and_puts_the_boundary_first_in_loop_order() {
        let before = scrambled_grid(12);
        let mut after = before.clone();
        after.renumber_spatially();
        assert_eq!(quads_by_position(&before), quads_by_position(&after));
        let on_boundary = after.boundary.iter().filter(|b| b.is_some()).count();
        assert_eq!(on_boundary, 48);
        // The boundary nodes first, by arc length; every node keeps its boundary position.
        let s: Vec<f64> = after.boundary[..on_boundary]
            .iter()
            .map(|b| b.unwrap().s)
            .collect();
        assert!(s.windows(2).all(|w| w[0] < w[1]), "{s:?}");
        assert!(after.boundary[on_boundary..].iter().all(Option::is_none));
        for (p, b) in after.points.iter().zip(&after.boundary) {
            let i = before.points.iter().position(|q| q == p).unwrap();
            assert_eq!(before.boundary[i], *b);
        }
        // The elements in the order of their lowest node, and the numbering a function of
        // the mesh: renumbering again changes nothing.
        let lowest: Vec<u32> = after
            .quads
            .iter()
            .map(|q| *q.iter().min().unwrap())
            .collect();
        assert!(lowest.windows(2).all(|w| w[0] <= w[1]));
        let mut again = after.clone();
        again.renumber_spatially();
        assert_eq!(again.points, after.points);
        assert_eq!(again.quads, after.quads);
    }

    #[test]
    fn interior_nodes_follow_the_z_order() {
        let mut m = scrambled_grid(8);
        m.renumber_spatially();
        let first = m.boundary.iter().filter(|b| b.is_some()).count();
        // The first four interior nodes of a Z order are a 2 × 2 block in the lowest corner.
        let mut block: Vec<Point> = m.points[first..first + 4].to_vec();
        block.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(block, vec![[1.0, 1.0], [1.0, 2.0], [2.0, 1.0], [2.0, 2.0]]);
    }
}
