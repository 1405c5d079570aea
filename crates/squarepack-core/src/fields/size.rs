//! The node-spacing field d(x): the target edge length of the output mesh.

use super::{
    extend_from_known, grid_over, inside_mask, sample_expr, Grid, GridValues, MAX_GRID_NODES,
    NODES_PER_SPACING,
};
use crate::case::SizeSpec;
use crate::error::{Error, Result};
use crate::geometry::Domain;
use crate::mesh::Point;
use rayon::prelude::*;

/// Nodes across the bounding box of the probe that finds the smallest size of an expression
/// before the real grid is chosen. Coarse on purpose: the real grid is checked against it
/// (`PROBE_MISS`), and a finer probe would cost more than the grid it helps to choose.
const PROBE_NODES: usize = 65;
/// When the real grid finds a size below this fraction of the probe's smallest (a narrow dip
/// the probe stepped over), the grid is rebuilt for the smaller size, once.
const PROBE_MISS: f64 = 0.9;

/// The target edge length d(x) of a case on a background grid (exact, without a grid, when constant), with its extremes and the element estimate.
#[derive(Clone, Debug)]
pub struct SizeField {
    /// `None` for a constant size: no grid, exact everywhere.
    values: Option<GridValues>,
    constant: f64,
    min: f64,
    max: f64,
    /// ∫ dA / d² over the domain: the element count of a mesh with edges of length d.
    estimated_elements: f64,
}

impl SizeField {
    /// Sample `spec` on a grid fine enough for a packing at `spacing_factor`·d (see
    /// [`NODES_PER_SPACING`]).
    pub fn build(domain: &Domain, spec: &SizeSpec, spacing_factor: f64) -> Result<SizeField> {
        let step = spacing_factor / NODES_PER_SPACING;
        match spec {
            SizeSpec::Constant(d) => {
                if !(d.is_finite() && *d > 0.0) {
                    return Err(Error::input(format!("size field: must be > 0, got {d}")));
                }
                Ok(SizeField {
                    values: None,
                    constant: *d,
                    min: *d,
                    max: *d,
                    estimated_elements: domain.area() / (d * d),
                })
            }
            SizeSpec::Expr(e) => {
                let f = |grid: &Grid| sample_expr(grid, e);
                Self::sample(domain, &f, step, &format!("size expression '{}'", e.source()))
            }
            SizeSpec::Grid(g) => {
                let f = |grid: &Grid| sample_on(grid, &|p| g.at(p));
                Self::sample(domain, &f, step, "size grid")
            }
            SizeSpec::Samples { .. } => Err(Error::input(
                "size field: scattered samples are not supported yet (use an expression or a callable)",
            )),
            SizeSpec::File { path, .. } => Err(Error::input(format!(
                "size field: file '{path}' must be read by the Python layer (squarepack.load_case)"
            ))),
        }
    }

    /// [`build`](Self::build) for a domain in a local frame (`domain.frame`): `spec` is in the
    /// caller's coordinates and units, so an expression or a caller's grid is evaluated at
    /// T(p) and its sizes divided by the scale k (rounded, see [`crate::geometry::Frame::size_to_local`]).
    pub fn build_in_frame(
        domain: &Domain,
        spec: &SizeSpec,
        spacing_factor: f64,
    ) -> Result<SizeField> {
        // Rounded as in any other frame, the identity included: a case at the origin and
        // the same case moved must see the same numbers.
        let frame = domain.frame;
        let step = spacing_factor / NODES_PER_SPACING;
        let local = |v: f64| {
            if v.is_finite() && v > 0.0 {
                frame.size_to_local(v)
            } else {
                v
            }
        };
        let built = match spec {
            SizeSpec::Constant(d) if d.is_finite() && *d > 0.0 => Self::build(
                domain,
                &SizeSpec::Constant(frame.size_to_local(*d)),
                spacing_factor,
            ),
            SizeSpec::Expr(e) => {
                let e_local = super::ExprInFrame::new(e, frame);
                let f = |grid: &Grid| sample_on(grid, &|p| local(e_local.at(p)));
                Self::sample(
                    domain,
                    &f,
                    step,
                    &format!("size expression '{}'", e.source()),
                )
            }
            SizeSpec::Grid(g) => {
                let f = |grid: &Grid| sample_on(grid, &|p| local(g.at(frame.to_user(p))));
                Self::sample(domain, &f, step, "size grid")
            }
            _ => Self::build(domain, spec, spacing_factor),
        };
        built.map_err(|e| frame.user_error(e))
    }

    /// Sample a field on a grid of spacing `step` times its smallest value inside the domain;
    /// `f` gives the field's values at the nodes of a grid.
    pub(crate) fn sample(
        domain: &Domain,
        f: &(dyn Fn(&Grid) -> Vec<f64> + Sync),
        step: f64,
        what: &str,
    ) -> Result<SizeField> {
        let (lo, hi) = domain.bbox();
        let probe_h = (hi[0] - lo[0]).max(hi[1] - lo[1]) / (PROBE_NODES - 1) as f64;
        let probe = grid_over(domain, probe_h, PROBE_NODES * PROBE_NODES * 2);
        let (probe_inside, probe_values) =
            rayon::join(|| inside_mask(domain, &probe), || f(&probe));
        let (probe_min, _) = checked_range(&probe, &probe_values, &probe_inside, what)?;
        let mut grid = grid_over(domain, probe_min * step, MAX_GRID_NODES);
        // The cell centres' mask for the estimate depends on the grid alone: computing it with
        // the nodes' saves a fork-join, and is wasted only when the grid is rebuilt (rarely).
        let ((mut inside, mut values), mut centres) = rayon::join(
            || rayon::join(|| inside_mask(domain, &grid), || f(&grid)),
            || centre_mask(domain, &grid),
        );
        let (mut min, mut max) = checked_range(&grid, &values, &inside, what)?;
        if min < PROBE_MISS * probe_min {
            let finer = grid_over(domain, min * step, MAX_GRID_NODES);
            if finer.h < grid.h {
                grid = finer;
                ((inside, values), centres) = rayon::join(
                    || rayon::join(|| inside_mask(domain, &grid), || f(&grid)),
                    || centre_mask(domain, &grid),
                );
                (min, max) = checked_range(&grid, &values, &inside, what)?;
            }
        }
        // Outside the domain the expression may be anything (even NaN); lookups near the
        // boundary blend outside nodes, so they take the values of their inside neighbours.
        let mut known: Vec<bool> = (0..grid.len())
            .map(|k| {
                inside[k]
                    || near_inside(&grid, &inside, k) && values[k].is_finite() && values[k] > 0.0
            })
            .collect();
        extend_from_known(&grid, &mut values, &mut known);
        let estimated_elements = integral_of_inverse_square(&grid, &values, &centres);
        Ok(SizeField {
            values: Some(GridValues { grid, values }),
            constant: 0.0,
            min,
            max,
            estimated_elements,
        })
    }

    /// d at p (bilinear between grid nodes, clamped to the grid).
    #[inline]
    pub fn at(&self, p: Point) -> f64 {
        match &self.values {
            None => self.constant,
            Some(g) => g.at(p),
        }
    }
    /// The smallest d over the grid.
    pub fn min(&self) -> f64 {
        self.min
    }
    /// The largest d over the grid.
    pub fn max(&self) -> f64 {
        self.max
    }
    /// About how many elements a mesh at this size has: ∫ dA / d² over the domain (midpoint rule).
    pub fn estimated_elements(&self) -> f64 {
        self.estimated_elements
    }
    /// The grid values, or `None` for a constant size.
    pub fn grid(&self) -> Option<&GridValues> {
        self.values.as_ref()
    }
}

/// ∫ dA / d² over the domain by the midpoint rule on the grid's cells (a cell counts when its
/// centre is inside): summing node values instead lost the half cells along the boundary, 5%
/// of the count on a unit square with d = 0.02 + 0.08·x at the all-quad grid spacing.
fn integral_of_inverse_square(grid: &Grid, values: &[f64], inside: &[bool]) -> f64 {
    let h = grid.h;
    let (cx, cy) = (grid.nx - 1, grid.ny - 1);
    (0..cx * cy)
        .filter(|&k| inside[k])
        .map(|k| {
            let (i, j) = (k % cx, k / cx);
            let n = j * grid.nx + i;
            // The bilinear value at the centre: the mean of the cell's four nodes.
            let d =
                0.25 * (values[n] + values[n + 1] + values[n + grid.nx] + values[n + grid.nx + 1]);
            h * h / (d * d)
        })
        .sum()
}

/// Which cells of `grid` have their centre inside the domain, cell (i, j) at index j·(nx−1) + i.
fn centre_mask(domain: &Domain, grid: &Grid) -> Vec<bool> {
    let h = grid.h;
    let centre = [grid.origin[0] + 0.5 * h, grid.origin[1] + 0.5 * h];
    domain.contains_lattice(centre, h, grid.nx - 1, grid.ny - 1)
}

fn near_inside(grid: &Grid, inside: &[bool], k: usize) -> bool {
    let (i, j) = (k % grid.nx, k / grid.nx);
    let lo_i = i.saturating_sub(1);
    let lo_j = j.saturating_sub(1);
    (lo_j..=(j + 1).min(grid.ny - 1))
        .any(|b| (lo_i..=(i + 1).min(grid.nx - 1)).any(|a| inside[b * grid.nx + a]))
}

fn sample_on(grid: &Grid, f: &(dyn Fn(Point) -> f64 + Sync)) -> Vec<f64> {
    (0..grid.len())
        .into_par_iter()
        .map(|k| f(grid.node(k % grid.nx, k / grid.nx)))
        .collect()
}

/// Smallest and largest value at the grid nodes inside the domain; an error naming the first
/// place where it is not a finite positive number.
fn checked_range(grid: &Grid, values: &[f64], inside: &[bool], what: &str) -> Result<(f64, f64)> {
    // One pass over the nodes, finding a bad value and the range together.
    // Over finite positive values `<` and `>` pick what `f64::min`/`max` pick.
    let (mut min, mut max) = (f64::INFINITY, 0.0f64);
    for (k, (&v, _)) in values
        .iter()
        .zip(inside)
        .enumerate()
        .filter(|(_, (_, &i))| i)
    {
        if !(v.is_finite() && v > 0.0) {
            let p = grid.node(k % grid.nx, k / grid.nx);
            return Err(Error::input(format!(
                "size field: {what} is {v} at ({:.6}, {:.6}) inside the domain; it must be finite and > 0",
                p[0], p[1]
            )));
        }
        min = if v < min { v } else { min };
        max = if v > max { v } else { max };
    }
    if !min.is_finite() {
        return Err(Error::input(format!(
            "size field: {what}: no grid node falls inside the domain"
        )));
    }
    Ok((min, max))
}

/// The size field of a function only the caller can evaluate (a Python callable): `f` gives
/// its values at the nodes of each grid asked for, and the grids are chosen and the values
/// checked as for an expression, fine enough for a packing at d. Returns the caller's values on
/// the grid the field ends on, as they came (outside the domain too: `SizeSpec::Grid` fills
/// what it cannot use, as for any grid).
pub fn sample_by_caller(
    domain: &Domain,
    f: &(dyn Fn(&Grid) -> Vec<f64> + Sync),
    what: &str,
) -> Result<GridValues> {
    // `sample` asks for one grid at a time, the one it ends on last.
    let last = std::sync::Mutex::new(None);
    let recorded = |grid: &Grid| {
        let values = f(grid);
        *last.lock().expect("not poisoned") = Some(GridValues {
            grid: *grid,
            values: values.clone(),
        });
        values
    };
    SizeField::sample(domain, &recorded, 1.0 / NODES_PER_SPACING, what)?;
    Ok(last
        .into_inner()
        .expect("not poisoned")
        .expect("a sampled size field asked for a grid"))
}
