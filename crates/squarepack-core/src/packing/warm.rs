//! Where the face cells start when a previous packing is at hand (paper §4.3: after a small
//! change of the domain, d or v, a few iterations from the previous cells replace a packing
//! from scratch).
//!
//! A moved boundary only invalidates the cells near it; the survivors keep their places and a
//! lattice grown from them fills the gaps. A changed d leaves every cell the wrong size, which
//! population control could only fix gap by gap, round after round; a turned v leaves the
//! lattice turned against the new cross, which the dynamics undo only slowly (a far worse ε_g
//! than a packing from scratch). Instead the previous cells are
//! first carried to the new spacing and the new cross at once (see [`carried`]), and only the
//! band this leaves along the boundary is grown.

use super::face::Fieldview;
use super::force::ForceModel;
use super::seed::grow_lattice;
use crate::fields::direction::fold_angle;
use crate::geometry::Domain;
use crate::mesh::Point;

/// The previous packing's face cells and, when known, their sides (the spacing they were
/// packed at) and cross angles: without them a changed d or v cannot be seen, and the cells
/// are taken as they are.
#[derive(Clone, Copy, Debug)]
pub struct WarmStart<'a> {
    /// Centres of the previous face cells.
    pub cells: &'a [Point],
    /// Side of each previous cell, when known.
    pub sides: Option<&'a [f64]>,
    /// Cross angle of each previous cell (radians), when known.
    pub angles: Option<&'a [f64]>,
}

/// Below this median relative change of the spacing the previous cells are not moved: the
/// dynamics absorb it (a 2% strain is a fraction of the 20% a cell may move in one step).
const SIZE_CHANGE_THRESHOLD: f64 = 0.02;
/// A cell whose spacing changed by more than this fraction relative to the median change is
/// dropped and the lattice regrown there (a local refinement or coarsening).
const LOCAL_CHANGE: f64 = 0.1;
/// Below this median turn of the cross (radians, 1°) the cells are not turned.
const TURN_THRESHOLD: f64 = 1.0 * std::f64::consts::PI / 180.0;
/// A cell whose cross turned by more than this (radians, 15°) against the median turn is
/// dropped and the lattice regrown there. At 5° the cells round plate_hole's moved hole, whose
/// boundary cross turned with it, were regrown: ε_t +16%; the dynamics turn them better.
const LOCAL_TURN: f64 = 15.0 * std::f64::consts::PI / 180.0;
/// The lattice grows from the kept cells only where population control would insert a cell
/// (its insertion threshold): with the seeding's looser 0.8 it put 5 cells into the gaps of an
/// equilibrium packing of graded_square, and 30 iterations went into absorbing them.
const GROW_RATIO: f64 = 0.9;
/// Heun steps of the ray equation per cell (the spacing is smooth along a ray; the error is a
/// small fraction of a cell at the far end of graded_square's rays).
const RAY_STEPS: usize = 16;
/// Previous cells closer to the new boundary than this many spacings are dropped (the boundary
/// is packed anew, its row one spacing in). Half a spacing keeps every good cell next to the
/// new boundary row; the seeding's own margin would lose a row of them to the lattice grown in
/// their place, and with it some of ε_t and ε_g.
const KEEP_BOUNDARY_GAP: f64 = 0.5;

/// The initial face population from a previous packing: carried to a changed spacing and
/// cross, cut to the new face, and the gaps grown over by the lattice.
pub fn warm_population(
    domain: &Domain,
    fields: &Fieldview,
    fixed: &[Point],
    warm: WarmStart,
    model: &ForceModel,
    seed: u64,
) -> Vec<Point> {
    let kept: Vec<Point> = carried(fields, fixed, warm)
        .into_iter()
        .filter(|&p| {
            let gap = KEEP_BOUNDARY_GAP * (fields.spacing)(p);
            domain.contains(p) && domain.distance_to_boundary_near(p, gap) > gap
        })
        .collect();
    grow_lattice(domain, fields, fixed, &kept, model, GROW_RATIO, seed)
}

/// The previous cells moved to where a packing at the new spacing and cross wants them, and
/// without those whose spacing or cross changed unlike the rest.
///
/// The ratio m of new to old spacing and the turn φ of new to old cross (medians over the
/// cells) are the change everywhere. Beyond `SIZE_CHANGE_THRESHOLD`, each cell moves along the
/// ray from the finest cell c (boundary cells first: a corner keeps its rows on both edges)
/// so that the lattice has the new spacing there: at distance t along the ray its image ρ(t)
/// grows as dρ/dt = m · s(c + ρe) / s(c + te) (s the new spacing), the spacing the old lattice
/// had at t scaled by m and carried to where the cell lands. A uniform d is scaled about c; a
/// d graded away from c (graded_square, d × 0.9) keeps its rows, where scaling by m put the far
/// corner's cells 1.5 rows out. Beyond `TURN_THRESHOLD`, the cells are then turned by φ about
/// c. Cells whose own ratio or turn differs from the median by more than `LOCAL_CHANGE` or
/// `LOCAL_TURN` are dropped: the lattice is grown into their place.
fn carried(fields: &Fieldview, fixed: &[Point], warm: WarmStart) -> Vec<Point> {
    let cells = warm.cells;
    let n = cells.len();
    let ratio: Option<Vec<f64>> = warm.sides.filter(|s| s.len() == n).map(|sides| {
        (0..n)
            .map(|k| (fields.spacing)(cells[k]) / sides[k])
            .collect()
    });
    let turn: Option<Vec<f64>> = warm.angles.filter(|a| a.len() == n).map(|angles| {
        (0..n)
            .map(|k| fold_angle((fields.angle)(cells[k]) - angles[k]))
            .collect()
    });
    let m = ratio.as_deref().and_then(median).unwrap_or(1.0);
    let phi = turn.as_deref().and_then(median).unwrap_or(0.0);
    let keep = |k: usize| {
        ratio
            .as_ref()
            .is_none_or(|r| (r[k] / m - 1.0).abs() <= LOCAL_CHANGE)
            && turn
                .as_ref()
                .is_none_or(|t| fold_angle(t[k] - phi).abs() <= LOCAL_TURN)
    };
    let scale = (m - 1.0).abs() >= SIZE_CHANGE_THRESHOLD;
    let rotate = phi.abs() >= TURN_THRESHOLD;
    // The finest point may be a boundary cell (graded_square's is its corner).
    let centre = fixed
        .iter()
        .chain(cells)
        .map(|&p| ((fields.spacing)(p), p))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, p)| p);
    let Some(c) = centre.filter(|_| scale || rotate) else {
        return (0..n).filter(|&k| keep(k)).map(|k| cells[k]).collect();
    };
    let (sin, cos) = if rotate { phi.sin_cos() } else { (0.0, 1.0) };
    (0..n)
        .filter(|&k| keep(k))
        .map(|k| {
            let p = if scale {
                along_ray(fields, c, cells[k], m)
            } else {
                cells[k]
            };
            let d = [p[0] - c[0], p[1] - c[1]];
            [
                c[0] + cos * d[0] - sin * d[1],
                c[1] + sin * d[0] + cos * d[1],
            ]
        })
        .collect()
}

/// The median of the finite values, if any.
fn median(values: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

/// Where the cell at x lands: ρ(|x − c|) of [`carried`]'s ray equation, by Heun's method.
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

/// The face cells of a packing, boundary cells left out, with their sides and cross angles:
/// what a warm start starts from (the boundary is packed anew). `is_boundary(i)` tells cell i.
pub fn face_cells(
    points: &[Point],
    sides: &[f64],
    angles: &[f64],
    is_boundary: impl Fn(usize) -> bool,
) -> (Vec<Point>, Vec<f64>, Vec<f64>) {
    let face: Vec<usize> = (0..points.len()).filter(|&i| !is_boundary(i)).collect();
    let pick = |v: &[f64]| face.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    (
        face.iter().map(|&i| points[i]).collect(),
        pick(sides),
        pick(angles),
    )
}
