//! A regular background grid and bilinear lookup on it. A leaf: the case specs carry grid
//! values (fields sampled by a caller) and the fields build their own, so both import it here.

use crate::mesh::Point;

/// Node (i, j) of the grid sits at origin + (i·h, j·h), for i < nx, j < ny.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// Node (0, 0).
    pub origin: Point,
    /// Node spacing, > 0.
    pub h: f64,
    /// Nodes along x.
    pub nx: usize,
    /// Nodes along y.
    pub ny: usize,
}

/// Values at the nodes of a grid, row by row (index j·nx + i).
#[derive(Clone, Debug, PartialEq)]
pub struct GridValues {
    /// The grid.
    pub grid: Grid,
    /// One value per node, `grid.len()` of them.
    pub values: Vec<f64>,
}

impl Grid {
    /// Node (i, j): origin + (i·h, j·h).
    pub fn node(&self, i: usize, j: usize) -> Point {
        [
            self.origin[0] + i as f64 * self.h,
            self.origin[1] + j as f64 * self.h,
        ]
    }
    /// How many nodes.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }
    /// No nodes at all.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The cell holding p (clamped to the grid) and the local coordinates in it.
    #[inline]
    pub fn locate(&self, p: Point) -> (usize, usize, f64, f64) {
        let fx = ((p[0] - self.origin[0]) / self.h).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((p[1] - self.origin[1]) / self.h).clamp(0.0, (self.ny - 1) as f64);
        let i = (fx as usize).min(self.nx.saturating_sub(2));
        let j = (fy as usize).min(self.ny.saturating_sub(2));
        (i, j, fx - i as f64, fy - j as f64)
    }
}

impl GridValues {
    /// The value at p, bilinear, clamped to the grid.
    #[inline]
    pub fn at(&self, p: Point) -> f64 {
        bilinear(&self.grid, &self.values, p)
    }
}

/// Bilinear interpolation of node values `v` at p (clamped to the grid).
#[inline]
pub fn bilinear(g: &Grid, v: &[f64], p: Point) -> f64 {
    let (i, j, u, w) = g.locate(p);
    let k = j * g.nx + i;
    let a = v[k];
    let b = v[k + 1];
    let c = v[k + g.nx];
    let d = v[k + g.nx + 1];
    (1.0 - w) * ((1.0 - u) * a + u * b) + w * ((1.0 - u) * c + u * d)
}
