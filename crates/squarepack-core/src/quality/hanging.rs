//! Hanging nodes: a node inside another element's side without being one of its vertices.
//! A uniform bucket grid of the nodes with cells about one typical (median) edge long keeps
//! this O(n): each edge visits only the cells along itself, so the long edges of a graded
//! mesh cost in proportion to their length, not to their bounding box.

use super::topology::EdgeUse;
use crate::mesh::Point;
use rayon::prelude::*;

/// How close to the side's line a node must be, relative to the side's length: a hanging
/// node produced by splitting a side sits on it up to rounding.
const ON_EDGE_REL: f64 = 1e-9;
/// Nodes this close (in side parameter) to an end are duplicates of it, not hanging.
const END_EPS: f64 = 1e-9;
/// Upper bound on grid cells per node, so a bounding box much larger than the mesh (or a
/// strongly graded mesh) cannot make the grid itself the cost.
const CELLS_PER_NODE: f64 = 8.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct HangingNode {
    pub node: u32,
    /// The side it hangs on.
    pub a: u32,
    pub b: u32,
}

struct Grid {
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    /// CSR: nodes of cell c are `nodes[start[c]..start[c + 1]]`, in increasing index.
    start: Vec<u32>,
    nodes: Vec<u32>,
}

impl Grid {
    fn new(points: &[Point], used: &[bool], typical_length: f64) -> Option<Grid> {
        let members: Vec<u32> = (0..points.len() as u32)
            .filter(|&i| used[i as usize])
            .collect();
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for &i in &members {
            let p = points[i as usize];
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
        if members.is_empty()
            || typical_length.is_nan()
            || typical_length <= 0.0
            || !(x1 - x0).is_finite()
        {
            return None;
        }
        let budget = CELLS_PER_NODE * members.len() as f64 + 1024.0;
        let mut cell = typical_length;
        let cells = |c: f64| ((x1 - x0) / c + 1.0).floor() * ((y1 - y0) / c + 1.0).floor();
        while cells(cell) > budget {
            cell *= (cells(cell) / budget).sqrt().max(1.1);
        }
        let nx = ((x1 - x0) / cell) as usize + 1;
        let ny = ((y1 - y0) / cell) as usize + 1;
        let mut grid = Grid {
            x0,
            y0,
            cell,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            nodes: vec![0; members.len()],
        };
        let cell_of: Vec<usize> = members
            .iter()
            .map(|&i| grid.cell_index(points[i as usize]))
            .collect();
        for &c in &cell_of {
            grid.start[c + 1] += 1;
        }
        for c in 0..nx * ny {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (&i, &c) in members.iter().zip(&cell_of) {
            grid.nodes[fill[c] as usize] = i;
            fill[c] += 1;
        }
        Some(grid)
    }

    fn coords(&self, p: Point) -> (usize, usize) {
        let ix = ((p[0] - self.x0) / self.cell)
            .floor()
            .clamp(0.0, (self.nx - 1) as f64);
        let iy = ((p[1] - self.y0) / self.cell)
            .floor()
            .clamp(0.0, (self.ny - 1) as f64);
        (ix as usize, iy as usize)
    }

    fn cell_index(&self, p: Point) -> usize {
        let (ix, iy) = self.coords(p);
        iy * self.nx + ix
    }

    /// Cells that may hold a node within `tol` of the segment: the segment cut into pieces
    /// at most one cell long, each piece's box widened by `tol` (so at most 2 × 2 cells each).
    /// Neighbouring pieces can repeat a cell; the caller dedups the hits, which are rare,
    /// rather than the cells, which are not.
    fn cells_along(&self, p: Point, q: Point, tol: f64, out: &mut Vec<usize>) {
        out.clear();
        let len = (q[0] - p[0]).hypot(q[1] - p[1]);
        let pieces = (len / self.cell).ceil().max(1.0) as usize;
        let at = |t: f64| [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
        for s in 0..pieces {
            let (u, v) = (
                at(s as f64 / pieces as f64),
                at((s + 1) as f64 / pieces as f64),
            );
            let (ix0, iy0) = self.coords([u[0].min(v[0]) - tol, u[1].min(v[1]) - tol]);
            let (ix1, iy1) = self.coords([u[0].max(v[0]) + tol, u[1].max(v[1]) + tol]);
            for jy in iy0..=iy1 {
                for jx in ix0..=ix1 {
                    let c = jy * self.nx + jx;
                    // Consecutive pieces share cells; skipping the immediate repeats is cheap.
                    if !out.contains(&c) || out.len() > 16 {
                        out.push(c);
                    }
                }
            }
        }
    }
}

/// Sorted by node, then side; one entry per (node, side).
pub(super) fn find(
    points: &[Point],
    edges: &[EdgeUse],
    lengths: &[f64],
    used: &[bool],
) -> Vec<HangingNode> {
    let mut positive: Vec<f64> = lengths.iter().copied().filter(|&l| l > 0.0).collect();
    if positive.is_empty() {
        return Vec::new();
    }
    let mid = positive.len() / 2;
    let (_, median, _) = positive.select_nth_unstable_by(mid, f64::total_cmp);
    let Some(grid) = Grid::new(points, used, *median) else {
        return Vec::new();
    };

    let mut hits: Vec<HangingNode> = edges
        .par_iter()
        .zip(lengths)
        .map_init(Vec::new, |cells, (e, &len)| {
            let mut found = Vec::new();
            if len.is_nan() || len <= 0.0 {
                return found;
            }
            let (p, q) = (points[e.a as usize], points[e.b as usize]);
            let ab = [q[0] - p[0], q[1] - p[1]];
            grid.cells_along(p, q, ON_EDGE_REL * len, cells);
            for &c in cells.iter() {
                let range = grid.start[c] as usize..grid.start[c + 1] as usize;
                for &n in &grid.nodes[range] {
                    if n == e.a || n == e.b {
                        continue;
                    }
                    let r = points[n as usize];
                    let d = [r[0] - p[0], r[1] - p[1]];
                    let t = (d[0] * ab[0] + d[1] * ab[1]) / (len * len);
                    let dist = (ab[0] * d[1] - ab[1] * d[0]).abs() / len;
                    if t > END_EPS && t < 1.0 - END_EPS && dist <= ON_EDGE_REL * len {
                        found.push(HangingNode {
                            node: n,
                            a: e.a,
                            b: e.b,
                        });
                    }
                }
            }
            found
        })
        .flatten()
        .collect();
    hits.par_sort_unstable();
    hits.dedup();
    hits
}
