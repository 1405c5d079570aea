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
        fn sides(v: &[u32]) -> impl Iterator<Item = [u32; 2]> + '_ {
            (0..v.len()).map(move |k| [v[k], v[(k + 1) % v.len()]])
        }
        let all = || {
            let quads = self.quads.iter().flat_map(|q| sides(q));
            quads.chain(self.triangles.iter().flat_map(|t| sides(t)))
        };
        let key = |[a, b]: [u32; 2]| (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
        let mut keys: Vec<u64> = all().map(key).collect();
        keys.sort_unstable();
        let used_once = |k: u64| {
            let first = keys.partition_point(|&x| x < k);
            keys.get(first + 1) != Some(&k)
        };
        let loop_of = |n: u32| self.boundary.get(n as usize).copied().flatten();
        all()
            .filter(|&e| used_once(key(e)))
            .map(|e| {
                let l = match (loop_of(e[0]), loop_of(e[1])) {
                    (Some(a), Some(b)) => Some(a.loop_id.max(b.loop_id)),
                    (a, b) => a.or(b).map(|p| p.loop_id),
                };
                (e, l)
            })
            .collect()
    }
}
