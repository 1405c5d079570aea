//! The two input fields of the method on background grids (paper §4.1): node spacing d(x) and
//! the direction cross v(x). Every field kind (number, expression, samples, Python callables)
//! is sampled once onto a grid here, so the later steps only do bilinear lookups and never call
//! back into the caller.

pub mod direction;
mod laplace;
pub mod metric;
pub mod size;

pub use crate::grid::{Grid, GridValues};
pub use direction::{angles_from_vectors, caller_grid, fold_angle, CrossField};
pub use metric::{metric_length, principal, MetricField, Tensor};
pub use size::{sample_by_caller, SizeField};

use crate::case::{DirectionSpec, SizeSpec};
use crate::error::Result;
use crate::expr::Expr;
use crate::geometry::Domain;
use crate::mesh::Point;
use rayon::prelude::*;

/// Most nodes of one background grid: the grid resolves the smallest size, but never costs
/// more than a few tens of MB.
pub const MAX_GRID_NODES: usize = 4_000_000;
/// Grid nodes per smallest packing spacing s_min = spacing factor · d_min (paper §4.1: "fine
/// enough for the smallest d", the node spacing of its packing). All-quad output packs at 2·d,
/// so its size grid is half as fine as a quad-dominant mesh's: a quarter of the nodes, with
/// ε_t, ε_g and alignment within run-to-run noise. The direction grid stays at d_min / 2 for
/// both kinds: coarsened the same way, it blurs the cross around small holes and tight arcs
/// and the smallest scaled Jacobian there drops.
pub const NODES_PER_SPACING: f64 = 2.0;
/// The direction field is smooth away from the boundary; it needs fewer nodes than the size.
pub const MAX_DIRECTION_GRID_NODES: usize = 80_000;
/// Grid nodes per parallel task when sampling an expression: about 10 µs of work, enough to
/// pay for a task, so small grids cost what a serial loop costs and large ones use every core.
const EXPR_CHUNK: usize = 4096;

/// A caller's expression at the points of a local frame: evaluated at the offset from the
/// frame's anchor ([`Expr::anchored`]), so that far from the origin a field written about a
/// point of the part keeps the precision of the caller's numbers; at T(p) where the anchored
/// program would not fit the evaluation stack.
pub(crate) struct ExprInFrame {
    expr: Expr,
    anchored: bool,
    frame: crate::geometry::Frame,
}

impl ExprInFrame {
    pub(crate) fn new(e: &Expr, frame: crate::geometry::Frame) -> ExprInFrame {
        match e.anchored(frame.anchor) {
            Some(expr) => ExprInFrame {
                expr,
                anchored: true,
                frame,
            },
            None => ExprInFrame {
                expr: e.clone(),
                anchored: false,
                frame,
            },
        }
    }
    /// The value at the local point p.
    #[inline]
    pub(crate) fn at(&self, p: Point) -> f64 {
        let q = if self.anchored {
            self.frame.from_anchor(p)
        } else {
            self.frame.to_user(p)
        };
        self.expr.eval(q[0], q[1])
    }
}

/// Both fields of one case.
#[derive(Clone, Debug)]
pub struct Fields {
    /// The target edge length d(x).
    pub size: SizeField,
    /// The direction cross v(x).
    pub direction: CrossField,
    /// The metric of anisotropic sizes, `None` for square cells (then `size` is the only
    /// spacing); with it, `size` is the geometric mean of its two spacings.
    pub metric: Option<MetricField>,
}

impl Fields {
    /// Sample both specs onto grids over `domain`, fine enough for a packing at d (the
    /// quad-dominant spacing; `pipeline::prepare` builds them for the case's mesh kind).
    pub fn build(domain: &Domain, size: &SizeSpec, direction: &DirectionSpec) -> Result<Fields> {
        let size = SizeField::build(domain, size, 1.0)?;
        let direction = CrossField::build(domain, direction, size.min())?;
        Ok(Fields {
            size,
            direction,
            metric: None,
        })
    }
    /// Target edge length d at p.
    #[inline]
    pub fn size_at(&self, p: Point) -> f64 {
        self.size.at(p)
    }
    /// The metric at p, `None` for square cells.
    #[inline]
    pub fn metric_at(&self, p: Point) -> Option<Tensor> {
        self.metric.as_ref().map(|m| m.at(p))
    }
    /// Angle of the direction cross at p, in radians (one of its four arms, in (−π/4, π/4]).
    #[inline]
    pub fn angle_at(&self, p: Point) -> f64 {
        self.direction.angle_at(p)
    }
}

impl Fields {
    /// [`size_at`](Self::size_at) of the fields of a domain in the local frame `frame`, at a
    /// point and in the units of the caller.
    pub fn user_size_at(&self, frame: &crate::geometry::Frame, p: Point) -> f64 {
        frame.length_to_user(self.size_at(frame.to_local(p)))
    }
    /// [`angle_at`](Self::angle_at) of the fields of a domain in the local frame `frame`, at
    /// a point and on the axes of the caller.
    pub fn user_angle_at(&self, frame: &crate::geometry::Frame, p: Point) -> f64 {
        direction::fold_angle(frame.angle_to_user(self.angle_at(frame.to_local(p))))
    }
    /// The smallest and largest size, in the caller's units.
    pub fn user_size_range(&self, frame: &crate::geometry::Frame) -> (f64, f64) {
        (
            frame.length_to_user(self.size.min()),
            frame.length_to_user(self.size.max()),
        )
    }
}

/// A grid of spacing close to `h` over the domain's bounding box with a margin of two nodes, so
/// that lookups on the boundary are interior to the grid, and at most `max_nodes` nodes.
pub fn grid_over(domain: &Domain, h: f64, max_nodes: usize) -> Grid {
    grid_over_box(domain.bbox(), h, max_nodes)
}

fn grid_over_box((lo, hi): (Point, Point), h: f64, max_nodes: usize) -> Grid {
    let (w, ht) = (hi[0] - lo[0], hi[1] - lo[1]);
    // Cells across the larger side: at least 16 so tiny cases still smooth, at most the budget.
    let h_budget = ((w + 4.0 * h) * (ht + 4.0 * h) / max_nodes as f64).sqrt();
    let h = h.max(h_budget).min(w.max(ht) / 16.0);
    let nx = ((w / h).ceil() as usize + 5).max(2);
    let ny = ((ht / h).ceil() as usize + 5).max(2);
    Grid {
        origin: [lo[0] - 2.0 * h, lo[1] - 2.0 * h],
        h,
        nx,
        ny,
    }
}

/// An expression at the nodes of `grid`, by the batch interpreter: the same values as
/// `Expr::eval` node by node, several times faster.
pub(crate) fn sample_expr(grid: &Grid, e: &Expr) -> Vec<f64> {
    let mut values = vec![0.0; grid.len()];
    values
        .par_chunks_mut(EXPR_CHUNK)
        .enumerate()
        .for_each(|(c, out)| e.eval_lattice(grid.origin, grid.h, grid.nx, c * EXPR_CHUNK, out));
    values
}

/// Nodes of `grid` that lie inside the domain.
pub fn inside_mask(domain: &Domain, grid: &Grid) -> Vec<bool> {
    domain.contains_lattice(grid.origin, grid.h, grid.nx, grid.ny)
}

/// Give every node that is not `known` the mean of its known neighbours, front by front, so
/// that bilinear lookups just inside the boundary never blend in a value from outside.
pub fn extend_from_known(grid: &Grid, values: &mut [f64], known: &mut [bool]) {
    let (nx, ny) = (grid.nx, grid.ny);
    let neighbours = |k: usize| {
        let (i, j) = (k % nx, k / nx);
        [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)]
            .into_iter()
            .filter_map(move |(di, dj)| {
                let (a, b) = (i as i64 + di, j as i64 + dj);
                (a >= 0 && b >= 0 && (a as usize) < nx && (b as usize) < ny)
                    .then(|| b as usize * nx + a as usize)
            })
    };
    // Only nodes next to a known one can be filled in a round, and after the first round those
    // are the unknown neighbours of the nodes just filled (rescanning every unknown node each
    // round would be quadratic in the outside region).
    let mut queued = known.to_vec();
    let mut front: Vec<usize> = (0..grid.len())
        .filter(|&k| !known[k] && neighbours(k).any(|q| known[q]))
        .collect();
    for &k in &front {
        queued[k] = true;
    }
    let mut filled = Vec::new();
    while !front.is_empty() {
        // Means over the neighbours known before the round, in a fixed neighbour order.
        filled.clear();
        filled.extend(front.iter().map(|&k| {
            let (mut sum, mut n) = (0.0, 0);
            for q in neighbours(k) {
                if known[q] {
                    sum += values[q];
                    n += 1;
                }
            }
            (k, sum / n as f64)
        }));
        front.clear();
        for &(k, v) in &filled {
            values[k] = v;
            known[k] = true;
            for q in neighbours(k) {
                if !queued[q] {
                    queued[q] = true;
                    front.push(q);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The round-by-round rescan `extend_from_known` replaced: every unknown node, every round.
    fn extend_by_rescan(grid: &Grid, values: &mut [f64], known: &mut [bool]) {
        let (nx, ny) = (grid.nx, grid.ny);
        let mut front: Vec<usize> = (0..grid.len()).filter(|&k| !known[k]).collect();
        while !front.is_empty() {
            let mut next = Vec::new();
            let mut filled = Vec::new();
            for &k in &front {
                let (i, j) = (k % nx, k / nx);
                let (mut sum, mut n) = (0.0, 0);
                for (di, dj) in [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)] {
                    let (a, b) = (i as i64 + di, j as i64 + dj);
                    if a >= 0 && b >= 0 && (a as usize) < nx && (b as usize) < ny {
                        let q = b as usize * nx + a as usize;
                        if known[q] {
                            sum += values[q];
                            n += 1;
                        }
                    }
                }
                if n > 0 {
                    filled.push((k, sum / n as f64));
                } else {
                    next.push(k);
                }
            }
            if filled.is_empty() {
                break;
            }
            for (k, v) in filled {
                values[k] = v;
                known[k] = true;
            }
            front = next;
        }
    }

    #[test]
    fn extend_from_known_gives_the_rescan_values_bit_for_bit() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for case in 0..300 {
            let (nx, ny) = (1 + (next() % 40) as usize, 1 + (next() % 40) as usize);
            let grid = Grid {
                origin: [0.0, 0.0],
                h: 1.0,
                nx,
                ny,
            };
            // Sparse to dense known sets, some empty, some with walled-off unknown pockets.
            let density = next() % 100;
            let known: Vec<bool> = (0..grid.len()).map(|_| next() % 100 < density).collect();
            let values: Vec<f64> = (0..grid.len())
                .map(|_| (next() % 1_000_000) as f64 * 1e-4 + 0.01)
                .collect();
            let (mut va, mut ka) = (values.clone(), known.clone());
            let (mut vb, mut kb) = (values, known);
            extend_from_known(&grid, &mut va, &mut ka);
            extend_by_rescan(&grid, &mut vb, &mut kb);
            assert_eq!(ka, kb, "case {case}: {nx}×{ny}, density {density}");
            assert!(
                va.iter().zip(&vb).all(|(a, b)| a.to_bits() == b.to_bits()),
                "case {case}: {nx}×{ny}, density {density}"
            );
        }
    }
}
