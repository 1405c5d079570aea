//! Large faces in turning fields are packed level by level: first at twice the spacing (and
//! that one, if still large, from twice its own), then the coarse cells refined to this
//! spacing (`seed::seed_refined`) and relaxed for a few iterations (`face::Start::Refined`).
//!
//! Why: a lattice grown from one point fits a constant cross exactly, but where the cross turns
//! (a hole's boundary field, a vortex) its rows meet the boundary rows out of step, and the
//! dynamics move the resulting defects into place by slow creep across the whole face, with
//! population control adding cells round after round: plate_hole at 2·10⁵ elements took 267
//! iterations over 4.9·10⁴ cells, at 10⁶ the same. A coarse packing settles that long-range
//! order at a quarter of the cost per iteration, and the refined cells then only settle
//! locally (27 iterations, a tenth of the cell steps, ε_g 0.015 as from scratch).

use super::face::Fieldview;
use crate::fields::direction::fold_angle;
use crate::geometry::Domain;
use crate::progress::Progress;

/// Each coarser level packs cells this many times as large: the refinement's side-by-side
/// positions then halve the spacing.
pub(super) const COARSENING: f64 = 2.0;
/// A face is packed from a coarser packing when it holds more than this many cells (about
/// 8·10⁴ all-quad elements): below it the coarse level costs more than it saves, and the
/// refined packing's rows along curved boundaries (annulus at 1.7·10⁴ elements: ε_g 0.037
/// against 0.034 from scratch) weigh more ...
pub(super) const MULTILEVEL_MIN_CELLS: f64 = 20_000.0;
/// ... and each coarser level is itself packed from a coarser one while it holds more than
/// this many (a level of 1.2·10⁴ cells from scratch took as long as the three above it).
pub(super) const COARSEST_CELLS: f64 = 3_000.0;
/// ... and only where the cross turns by more than this over the face (radians, 5°): in a
/// constant cross the lattice seed meets the boundary rows row for row, and a refined coarse
/// packing, whose boundary rows are rounded to whole coarse cells on every curve, would not
/// (the unit square at 10⁶ elements and 15°: 2% fewer cells, ε_g 0.007 against 0.002).
const LATTICE_TURN: f64 = 5.0 * std::f64::consts::PI / 180.0;
/// Samples across each side of the bounding box for the cross's turn.
const SAMPLES: usize = 64;

/// Should the face be packed from a coarser packing? Yes when its cells are squares, it holds
/// more than `above` of them (`cells`: about how many it holds) and its cross turns by more
/// than [`LATTICE_TURN`]. Rectangles (a metric) are packed from scratch: sine_shock at
/// 1.1·10⁵ elements (aspect up to 10 to 1) took 61 s to pack from two coarser levels, 429
/// iterations at the finest, against 34 s from scratch, with the same quality (96.8% against
/// 97.1% of elements in the metric's band).
pub(super) fn refine_from_coarse(
    domain: &Domain,
    view: &Fieldview,
    cells: f64,
    above: f64,
) -> bool {
    if view.metric.is_some() || cells.is_nan() || cells <= above {
        return false;
    }
    let (lo, hi) = domain.bbox();
    let w = (hi[0] - lo[0]) / SAMPLES as f64;
    let h = (hi[1] - lo[1]) / SAMPLES as f64;
    let angles: Vec<f64> = (0..SAMPLES * SAMPLES)
        .map(|k| {
            let (i, j) = (k % SAMPLES, k / SAMPLES);
            [lo[0] + w * (i as f64 + 0.5), lo[1] + h * (j as f64 + 0.5)]
        })
        .filter(|&p| domain.contains(p))
        .map(|p| (view.angle)(p))
        .collect();
    // The mean cross (angles × 4 averaged on the circle), then the largest turn from it.
    let (s, c) = angles.iter().fold((0.0, 0.0), |(s, c), a| {
        let (sa, ca) = (4.0 * a).sin_cos();
        (s + sa, c + ca)
    });
    let mean = 0.25 * s.atan2(c);
    angles
        .iter()
        .any(|a| fold_angle(a - mean).abs() > LATTICE_TURN)
}

/// What a coarse level reports: cancellation reaches it, its iteration reports do not (the
/// progress bar follows the level that makes the mesh).
pub(super) struct Quiet<'a>(pub &'a dyn Progress);

impl Progress for Quiet<'_> {
    fn cancelled(&self) -> bool {
        self.0.cancelled()
    }
}
