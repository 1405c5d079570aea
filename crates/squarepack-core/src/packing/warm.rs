//! Where the face cells start when a previous packing is at hand (paper §4.3: after a small
//! change of the domain, d or v, a few iterations from the previous cells replace a packing
//! from scratch).
//!
//! A moved boundary only invalidates the cells near it; the survivors keep their places and a
//! lattice grown from them fills the gaps. A changed d leaves every cell the wrong size, which
//! population control could only fix gap by gap, round after round (measured on graded_square
//! with d × 0.9: 14 cells added over 4 rounds, 85 iterations). Instead the previous cells are
//! first scaled towards the finest point by the median ratio of new to old spacing, so the
//! lattice has the new density at once and only the band it leaves along the boundary is grown.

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

/// Below this median relative change of the spacing the previous cells are not scaled: the
/// dynamics absorb it (a 2% strain is a fraction of the 20% a cell may move in one step).
const SIZE_CHANGE_THRESHOLD: f64 = 0.02;
/// Previous cells closer to the new boundary than this many spacings are dropped (the boundary
/// is packed anew, its row one spacing in). Measured on plate_hole with the hole moved by 0.05:
/// 0.5 keeps ε_t/ε_g within 2%/5% of a packing from scratch, the seeding's own 0.75 lost a
/// row of good cells to the lattice grown in their place (+16%/+12%).
const KEEP_BOUNDARY_GAP: f64 = 0.5;

/// The initial face population from a previous packing: scaled to a changed spacing, cut to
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
    if let Some((centre, ratio)) = warm.sides.and_then(|s| size_change(fields, warm.cells, s)) {
        for p in &mut cells {
            *p = [
                centre[0] + ratio * (p[0] - centre[0]),
                centre[1] + ratio * (p[1] - centre[1]),
            ];
        }
    }
    let kept: Vec<Point> = cells
        .into_iter()
        .filter(|&p| {
            domain.contains(p)
                && domain.distance_to_boundary(p) > KEEP_BOUNDARY_GAP * (fields.spacing)(p)
        })
        .collect();
    grow_lattice(domain, fields, fixed, &kept, model, seed)
}

/// The scaling that takes the previous cells to the new spacing: the median of new over old
/// spacing at the cells, about the cell where the new spacing is smallest (the finest part of
/// the lattice, where a misplaced row costs most, stays where it was). `None` when the
/// spacing changed by less than `SIZE_CHANGE_THRESHOLD`.
fn size_change(fields: &Fieldview, cells: &[Point], sides: &[f64]) -> Option<(Point, f64)> {
    if cells.is_empty() || sides.len() != cells.len() {
        return None;
    }
    let new: Vec<f64> = cells.iter().map(|&p| (fields.spacing)(p)).collect();
    let mut ratios: Vec<f64> = new
        .iter()
        .zip(sides)
        .filter(|(_, &old)| old > 0.0)
        .map(|(n, old)| n / old)
        .collect();
    if ratios.is_empty() {
        return None;
    }
    ratios.sort_by(f64::total_cmp);
    let ratio = ratios[ratios.len() / 2];
    if (ratio - 1.0).abs() < SIZE_CHANGE_THRESHOLD || !ratio.is_finite() {
        return None;
    }
    let finest = (0..cells.len()).min_by(|&a, &b| new[a].total_cmp(&new[b]))?;
    Some((cells[finest], ratio))
}
