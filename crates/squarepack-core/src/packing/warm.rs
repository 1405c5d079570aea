//! Where the face cells start when a previous packing is at hand (paper §4.3: after a small
//! change of the domain, d or v, a few iterations from the previous cells replace a packing
//! from scratch).
//!
//! A moved boundary only invalidates the cells near it; the survivors keep their places and a
//! lattice grown from them fills the gaps. A changed d leaves every cell the wrong size, which
//! population control could only fix gap by gap, round after round (measured on graded_square
//! with d × 0.9: 14 cells added over 4 rounds, 85 iterations). Instead the previous cells are
//! first moved towards the finest point so that the lattice has the new spacing at once (see
//! [`rescaled`]) and only the band this leaves along the boundary is grown.

use super::face::Fieldview;
use super::force::ForceModel;
use super::seed::grow_lattice;
use crate::geometry::Domain;
use crate::mesh::Point;

/// The previous packing's face cells and, when known, their sides (the spacing they were
/// packed at): without sides a size change cannot be seen, and the cells are taken as they are.
#[derive(Clone, Copy, Debug)]
pub struct WarmStart<'a> {
    pub cells: &'a [Point],
    pub sides: Option<&'a [f64]>,
}

/// Below this median relative change of the spacing the previous cells are not moved: the
/// dynamics absorb it (a 2% strain is a fraction of the 20% a cell may move in one step).
const SIZE_CHANGE_THRESHOLD: f64 = 0.02;
/// A cell whose spacing changed by more than this fraction relative to the median change is
/// dropped and the lattice regrown there (a local refinement or coarsening).
const LOCAL_CHANGE: f64 = 0.1;
/// The lattice grows from the kept cells only where population control would insert a cell
/// (its insertion threshold): with the seeding's looser 0.8 it put 5 cells into the gaps of an
/// equilibrium packing of graded_square, and 30 iterations went into absorbing them.
const GROW_RATIO: f64 = 0.9;
/// Heun steps of the ray equation per cell (the spacing is smooth along a ray; the error is a
/// small fraction of a cell at the far end of graded_square's rays).
const RAY_STEPS: usize = 16;
/// Previous cells closer to the new boundary than this many spacings are dropped (the boundary
/// is packed anew, its row one spacing in). Measured on plate_hole with the hole moved by 0.05:
/// 0.5 keeps ε_t/ε_g within 2%/5% of a packing from scratch, the seeding's own 0.75 lost a
/// row of good cells to the lattice grown in their place (+16%/+12%).
const KEEP_BOUNDARY_GAP: f64 = 0.5;

/// The initial face population from a previous packing: mapped to a changed spacing, cut to
/// the new face, and the gaps grown over by the lattice.
pub fn warm_population(
    domain: &Domain,
    fields: &Fieldview,
    fixed: &[Point],
    warm: WarmStart,
    model: &ForceModel,
    seed: u64,
) -> Vec<Point> {
    let mut cells = warm.cells.to_vec();
    if let Some(sides) = warm.sides.filter(|s| s.len() == cells.len()) {
        cells = rescaled(fields, fixed, &cells, sides);
    }
    let kept: Vec<Point> = cells
        .into_iter()
        .filter(|&p| {
            domain.contains(p)
                && domain.distance_to_boundary(p) > KEEP_BOUNDARY_GAP * (fields.spacing)(p)
        })
        .collect();
    grow_lattice(domain, fields, fixed, &kept, model, GROW_RATIO, seed)
}

/// The previous cells moved to where a packing at the new spacing wants them, and without those
/// whose spacing changed unlike the rest.
///
/// The ratio m of new to old spacing (the median over the cells) is the change everywhere;
/// when it is more than `SIZE_CHANGE_THRESHOLD`, each cell moves along the ray from the finest
/// cell c (face or boundary) so that the lattice there has the new spacing: at distance t along the ray its image
/// ρ(t) grows as dρ/dt = m · s(c + ρe) / s(c + te) (s the new spacing), the spacing the old
/// lattice had at t scaled by m and carried to where the cell lands. A uniform d is scaled
/// about c; a d graded away from c (graded_square, d × 0.9) keeps its rows, where scaling by m
/// put the far corner's cells 1.5 rows out. Cells whose own ratio differs from m by more than
/// `LOCAL_CHANGE` are dropped: the lattice is grown into their place at the new size.
fn rescaled(fields: &Fieldview, fixed: &[Point], cells: &[Point], sides: &[f64]) -> Vec<Point> {
    let new: Vec<f64> = cells.iter().map(|&p| (fields.spacing)(p)).collect();
    let ratio: Vec<f64> = new.iter().zip(sides).map(|(n, old)| n / old).collect();
    let mut sorted: Vec<f64> = ratio.iter().copied().filter(|r| r.is_finite()).collect();
    if sorted.is_empty() {
        return cells.to_vec();
    }
    sorted.sort_by(f64::total_cmp);
    let m = sorted[sorted.len() / 2];
    let local = |k: usize| (ratio[k] / m - 1.0).abs() <= LOCAL_CHANGE;
    if (m - 1.0).abs() < SIZE_CHANGE_THRESHOLD {
        return (0..cells.len())
            .filter(|&k| local(k))
            .map(|k| cells[k])
            .collect();
    }
    // The finest point may be a boundary cell (graded_square's is its corner).
    let Some(c) = cells
        .iter()
        .chain(fixed)
        .copied()
        .min_by(|&a, &b| (fields.spacing)(a).total_cmp(&(fields.spacing)(b)))
    else {
        return Vec::new();
    };
    (0..cells.len())
        .filter(|&k| local(k))
        .map(|k| along_ray(fields, c, cells[k], m))
        .collect()
}

/// Where the cell at x lands: ρ(|x − c|) of [`rescaled`]'s ray equation, by Heun's method.
fn along_ray(fields: &Fieldview, c: Point, x: Point, m: f64) -> Point {
    let d = [x[0] - c[0], x[1] - c[1]];
    let t_end = d[0].hypot(d[1]);
    if t_end == 0.0 {
        return c;
    }
    let e = [d[0] / t_end, d[1] / t_end];
    let at = |r: f64| (fields.spacing)([c[0] + r * e[0], c[1] + r * e[1]]);
    let slope = |t: f64, rho: f64| m * at(rho) / at(t);
    let dt = t_end / RAY_STEPS as f64;
    let mut rho = 0.0;
    for i in 0..RAY_STEPS {
        let t = i as f64 * dt;
        let k1 = slope(t, rho);
        let k2 = slope(t + dt, rho + dt * k1);
        rho += 0.5 * dt * (k1 + k2);
    }
    [c[0] + rho * e[0], c[1] + rho * e[1]]
}
