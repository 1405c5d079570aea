//! Steps 1 and 2: fixed cells on the corners, then cells packed along every boundary chain
//! between corners by 1D dynamics of the arc-length parameter. The cells stay on the exact curve.

use super::force::bubble_force;
use crate::error::{Error, Result};
use crate::geometry::{Domain, Loop};
use crate::mesh::{BoundaryPos, Point};

/// Samples per smallest spacing when integrating ∫ ds / s along a chain.
const SAMPLES_PER_SPACING: f64 = 16.0;
/// 1D relaxation steps of eq. (1) along a chain (it starts at the equidistributed positions,
/// which are already close to the equilibrium).
const EDGE_RELAX_ITERATIONS: usize = 60;
/// Step of the 1D relaxation, as a fraction of the local spacing per unit force.
const EDGE_STEP: f64 = 0.2;
/// A closed loop without corners needs at least this many cells to enclose any area.
const MIN_SMOOTH_LOOP_CELLS: usize = 4;

/// The boundary cells of every loop.
#[derive(Clone, Debug, Default)]
pub struct BoundaryCells {
    /// Cell centres.
    pub points: Vec<Point>,
    /// Where each sits along its loop.
    pub pos: Vec<BoundaryPos>,
    /// Cell indices around each loop, in loop order.
    pub loops: Vec<Vec<u32>>,
}

/// Where the cross meets the boundary at an angle δ (to its nearest arm), the rows of a lattice
/// turned by δ cross the boundary s / cos δ apart: edge cells that far apart put one boundary
/// node on each row, so the cells next to the boundary make parallelograms instead of the
/// triangular wedges that cells s apart leave (fewer triangles, a lower ε_t and better
/// alignment next to a boundary the cross meets at an angle). δ ≤ 45°, so boundary edges grow
/// by at most √2.
pub fn crossing_cosine(tangent: Point, cross_angle: f64) -> f64 {
    let delta =
        crate::packing::metrics::arm_deviation_deg(tangent[1].atan2(tangent[0]), cross_angle);
    delta.to_radians().cos()
}

/// Where the arms of a rectangle with sides `sides` (along the arm at `angle`, then across it)
/// meet a boundary of unit tangent t, the rows cross it min(s₁/|cos δ|, s₂/|sin δ|) apart (δ
/// from the first arm): [`crossing_cosine`]'s rule for a square, s / cos δ to the nearest arm.
pub fn rectangle_extent(tangent: Point, angle: f64, sides: [f64; 2]) -> f64 {
    let (s, c) = angle.sin_cos();
    let along = (c * tangent[0] + s * tangent[1]).abs();
    let across = (-s * tangent[0] + c * tangent[1]).abs();
    (sides[0] / along).min(sides[1] / across)
}

/// Vertex cells on the corners (step 1) and edge cells along the chains (step 2), at the packing
/// spacing `along(p, t)` along the boundary of unit tangent t at p.
pub fn pack_boundary_cells(
    domain: &Domain,
    along: &(dyn Fn(Point, Point) -> f64 + Sync),
) -> Result<BoundaryCells> {
    let mut out = BoundaryCells::default();
    for (loop_id, lp) in domain.loops.iter().enumerate() {
        let length = lp.length();
        let corners = lp.corners();
        let at = |u: f64| {
            let s = u.rem_euclid(length);
            let p = lp.point_at(s);
            along(p, lp.tangent_at(s))
        };
        let mut positions: Vec<f64> = Vec::new();
        if corners.is_empty() {
            let chain = Chain::new(0.0, length, &at);
            let mut n = (chain.normalised_length().round() as usize).max(MIN_SMOOTH_LOOP_CELLS);
            // Even, so that every row of quads around a ring can close (issue 3).
            n += n % 2;
            positions.extend(chain.relaxed_positions(n, &at));
        } else {
            for (k, &c0) in corners.iter().enumerate() {
                let c1 = if k + 1 < corners.len() {
                    corners[k + 1]
                } else {
                    corners[0] + length
                };
                let chain = Chain::new(c0, c1, &at);
                let n = (chain.normalised_length().round() as usize).max(1);
                positions.extend(chain.relaxed_positions(n, &at));
            }
        }
        let mut ids = Vec::with_capacity(positions.len());
        for u in positions {
            let s = u.rem_euclid(length);
            ids.push(out.points.len() as u32);
            out.points.push(lp.point_at(s));
            out.pos.push(BoundaryPos {
                loop_id: loop_id as u32,
                s,
            });
        }
        if ids.len() < 3 {
            return Err(Error::mesh(format!(
                "{}: only {} boundary cells fit along it; use a smaller size there",
                lp.name,
                ids.len()
            )));
        }
        out.loops.push(ids);
    }
    Ok(out)
}

/// Cells along one named curve `path` (step 2 for a curve two regions share, packed once for
/// both): arc lengths along it, from 0, at the packing spacing `at(s)` there. An open curve's
/// cells include both its ends and a cell at every corner; a closed one gets an even number
/// of cells (at least four), like a smooth loop.
pub fn pack_curve_positions(path: &Loop, closed: bool, at: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let length = path.length();
    let mut corners = path.corners();
    if closed && corners.is_empty() {
        let chain = Chain::new(0.0, length, at);
        let mut n = (chain.normalised_length().round() as usize).max(MIN_SMOOTH_LOOP_CELLS);
        n += n % 2;
        return chain.relaxed_positions(n, at);
    }
    if !closed {
        corners.push(length);
    } else {
        corners.push(corners[0] + length);
    }
    let mut out = Vec::new();
    for w in corners.windows(2) {
        let chain = Chain::new(w[0], w[1], at);
        let n = (chain.normalised_length().round() as usize).max(1);
        out.extend(chain.relaxed_positions(n, at));
    }
    if !closed {
        out.push(length);
    }
    out
}

/// One boundary chain between two corners (or a whole smooth loop), with the cumulative
/// ∫ ds / s(u) along it, so that a count of cells follows from its normalised length.
struct Chain {
    start: f64,
    end: f64,
    /// Sample arc lengths and the normalised length up to each.
    u: Vec<f64>,
    cumulative: Vec<f64>,
}

impl Chain {
    fn new(start: f64, end: f64, spacing: &dyn Fn(f64) -> f64) -> Chain {
        // Resolve the spacing along the chain; the coarsest estimate uses its ends and middle.
        let s_est = [start, 0.5 * (start + end), end]
            .iter()
            .map(|&u| spacing(u))
            .fold(f64::INFINITY, f64::min);
        let n = (((end - start) / s_est) * SAMPLES_PER_SPACING)
            .ceil()
            .clamp(8.0, 1e6) as usize;
        let mut u = Vec::with_capacity(n + 1);
        let mut cumulative = Vec::with_capacity(n + 1);
        let mut acc = 0.0;
        let mut prev = 1.0 / spacing(start);
        for k in 0..=n {
            let uk = start + (end - start) * k as f64 / n as f64;
            let inv = 1.0 / spacing(uk);
            if k > 0 {
                acc += 0.5 * (prev + inv) * (end - start) / n as f64;
            }
            prev = inv;
            u.push(uk);
            cumulative.push(acc);
        }
        Chain {
            start,
            end,
            u,
            cumulative,
        }
    }

    fn normalised_length(&self) -> f64 {
        *self.cumulative.last().unwrap_or(&0.0)
    }

    /// Arc length where the normalised length reaches `target`.
    fn position_at(&self, target: f64) -> f64 {
        let k = self
            .cumulative
            .partition_point(|&c| c < target)
            .clamp(1, self.u.len() - 1);
        let (c0, c1) = (self.cumulative[k - 1], self.cumulative[k]);
        let t = if c1 > c0 {
            (target - c0) / (c1 - c0)
        } else {
            0.0
        };
        self.u[k - 1] + t * (self.u[k] - self.u[k - 1])
    }

    /// `n` segments: the start cell (the fixed corner, or the fixed first cell of a smooth loop)
    /// and n − 1 cells inside, equidistributed in ∫ ds / s and then relaxed with eq. (1).
    fn relaxed_positions(&self, n: usize, spacing: &dyn Fn(f64) -> f64) -> Vec<f64> {
        let total = self.normalised_length();
        let mut u: Vec<f64> = (0..=n)
            .map(|k| self.position_at(total * k as f64 / n as f64))
            .collect();
        u[0] = self.start;
        u[n] = self.end;
        for _ in 0..EDGE_RELAX_ITERATIONS {
            let s: Vec<f64> = u.iter().map(|&x| spacing(x)).collect();
            let mut moved = 0.0f64;
            for k in 1..n {
                let w_left = (u[k] - u[k - 1]) / (0.5 * (s[k] + s[k - 1]));
                let w_right = (u[k + 1] - u[k]) / (0.5 * (s[k] + s[k + 1]));
                // Eq. (1) from both neighbours along the curve parameter.
                let f = bubble_force(w_left) - bubble_force(w_right);
                let step = (EDGE_STEP * s[k] * f).clamp(-0.2 * s[k], 0.2 * s[k]);
                let lo = u[k - 1] + 0.25 * (u[k] - u[k - 1]);
                let hi = u[k + 1] - 0.25 * (u[k + 1] - u[k]);
                let next = (u[k] + step).clamp(lo, hi);
                moved = moved.max((next - u[k]).abs() / s[k]);
                u[k] = next;
            }
            if moved < 1e-6 {
                break;
            }
        }
        u.pop();
        u
    }
}
