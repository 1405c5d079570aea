//! How square a packing is, judged on the nodes alone (method README: a low triangle count
//! proves nothing; judge a packing by edge deviation). Used by tests and benchmarks.

use super::neighbours::CellGrid;
use super::Packing;
use crate::mesh::Point;
use serde::Serialize;

/// Neighbours count when their distance is within this fraction of the spacing s (issue 3:
/// s·(1 ± 0.1)) ...
pub const DISTANCE_TOLERANCE: f64 = 0.1;
/// ... and their direction within this many degrees of an arm of the cross (issue 3: 5°).
pub const ANGLE_TOLERANCE_DEG: f64 = 5.0;

/// How square a packing is, over the face nodes away from the boundary ([`lattice_stats`]).
#[derive(Clone, Debug, Default, Serialize)]
pub struct LatticeStats {
    /// Face nodes farther than `margin`·s from the boundary: the ones judged.
    pub judged: usize,
    /// Share of judged nodes with exactly four neighbours at s(1 ± 0.1) within 5° of the cross
    /// and no other node closer than 1.1·s.
    pub regular_share: f64,
    /// Mean angle (degrees) between a judged node's neighbour directions and the nearest arm.
    pub mean_deviation_deg: f64,
    /// Nearest-neighbour distance over s, per judged node.
    pub nearest_ratio: Vec<f64>,
}

/// Judge the face nodes at least `margin`·s away from the boundary (`boundary_distance`). A
/// neighbour's direction is compared with the cross at the midpoint of the pair (`cross_angle`),
/// where the chord of a curved row is tangent to it.
pub fn lattice_stats(
    packing: &Packing,
    boundary_distance: &(dyn Fn(Point) -> f64 + Sync),
    cross_angle: &(dyn Fn(Point) -> f64 + Sync),
    margin: f64,
) -> LatticeStats {
    let pts = &packing.points;
    let mean_side = packing.side.iter().sum::<f64>() / packing.side.len().max(1) as f64;
    let grid = CellGrid::build(pts, mean_side);
    let mut stats = LatticeStats::default();
    let mut regular = 0;
    let mut deviation_sum = 0.0;
    let mut deviation_n = 0;
    for i in 0..pts.len() {
        let s = packing.side[i];
        if packing.boundary[i].is_some() || boundary_distance(pts[i]) < margin * s {
            continue;
        }
        stats.judged += 1;
        let mut near = 0;
        let mut good = 0;
        let mut nearest = f64::INFINITY;
        grid.for_each_near(pts[i], 1.5 * s, |j| {
            let j = j as usize;
            if j == i {
                return;
            }
            let d = [pts[j][0] - pts[i][0], pts[j][1] - pts[i][1]];
            let l = d[0].hypot(d[1]);
            nearest = nearest.min(l / s);
            if l < (1.0 + DISTANCE_TOLERANCE) * s {
                near += 1;
                let mid = [0.5 * (pts[i][0] + pts[j][0]), 0.5 * (pts[i][1] + pts[j][1])];
                let dev = arm_deviation_deg(d[1].atan2(d[0]), cross_angle(mid));
                deviation_sum += dev;
                deviation_n += 1;
                if l > (1.0 - DISTANCE_TOLERANCE) * s && dev <= ANGLE_TOLERANCE_DEG {
                    good += 1;
                }
            }
        });
        stats.nearest_ratio.push(nearest);
        if near == 4 && good == 4 {
            regular += 1;
        }
    }
    stats.regular_share = regular as f64 / stats.judged.max(1) as f64;
    stats.mean_deviation_deg = deviation_sum / deviation_n.max(1) as f64;
    stats
}

/// Angle in degrees (0..45) between direction `phi` and the nearest arm of the cross `theta`.
pub fn arm_deviation_deg(phi: f64, theta: f64) -> f64 {
    let q = std::f64::consts::FRAC_PI_2;
    let d = (phi - theta).rem_euclid(q);
    d.min(q - d).to_degrees()
}
