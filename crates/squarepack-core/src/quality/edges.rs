//! Per-edge measures against the target fields: alignment with the direction cross, length
//! over the target size, and the distance band, all sampled at the edge midpoint.

use super::topology::EdgeUse;
use super::{Reference, ALIGNMENT_BANDS};
use crate::mesh::Point;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

#[derive(Clone, Copy, Debug)]
pub(super) struct EdgeMeasure {
    /// Angle to the nearest arm of the cross, radians in [0, π/4].
    pub deviation: f64,
    pub length: f64,
    pub size_ratio: f64,
    /// Which of the [`ALIGNMENT_BANDS`] bands the midpoint lies in (0, 1 or 2).
    pub band: usize,
}

/// The band of a midpoint at `distance` from the boundary where the target size is `size`:
/// 0 below `ALIGNMENT_BANDS[0]`·d, 1 below `ALIGNMENT_BANDS[1]`·d, 2 beyond. A distance or
/// size that is not a number (a field that failed there) counts in band 0, with the edges the
/// boundary bends, so it cannot flatter the bands away from the boundary.
pub(super) fn band(distance: f64, size: f64) -> usize {
    let r = distance.abs() / size;
    if r.is_nan() || r < ALIGNMENT_BANDS[0] {
        0
    } else if r < ALIGNMENT_BANDS[1] {
        1
    } else {
        2
    }
}

/// The cross has four arms 90° apart, so only the angle modulo 90° matters.
pub(super) fn cross_deviation(edge_angle: f64, cross_angle: f64) -> f64 {
    let d = (edge_angle - cross_angle).rem_euclid(FRAC_PI_2);
    if d > FRAC_PI_4 {
        FRAC_PI_2 - d
    } else {
        d
    }
}

pub(super) fn measure(
    points: &[Point],
    edges: &[EdgeUse],
    reference: &Reference,
) -> Vec<EdgeMeasure> {
    edges
        .par_iter()
        .map(|e| {
            let (p, q) = (points[e.a as usize], points[e.b as usize]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
            let length = dx.hypot(dy);
            let size = (reference.size)(mid);
            let size_ratio = match reference.metric {
                None => length / size,
                Some(m) => crate::fields::metric_length(m(mid), [dx, dy]),
            };
            EdgeMeasure {
                deviation: cross_deviation(dy.atan2(dx), (reference.cross_angle)(mid)),
                length,
                size_ratio,
                band: band(
                    match reference.boundary_distance_near {
                        // Only whether it is below the outer band's edge matters.
                        Some(near) => near(mid, ALIGNMENT_BANDS[1] * size),
                        None => (reference.boundary_distance)(mid),
                    },
                    size,
                ),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deviation_folds_into_zero_to_45_degrees() {
        let deg = |a: f64, c: f64| {
            cross_deviation(a.to_radians(), c.to_radians())
                .to_degrees()
                .abs()
        };
        assert!((deg(10.0, 0.0) - 10.0).abs() < 1e-12);
        assert!((deg(100.0, 0.0) - 10.0).abs() < 1e-12);
        assert!((deg(-10.0, 0.0) - 10.0).abs() < 1e-12);
        assert!((deg(80.0, 0.0) - 10.0).abs() < 1e-12);
        assert!((deg(45.0, 0.0) - 45.0).abs() < 1e-12);
        assert!((deg(190.0, 270.0) - 10.0).abs() < 1e-12);
        assert!(deg(30.0, 120.0) < 1e-12);
    }

    #[test]
    fn bands_split_at_one_and_three_sizes() {
        assert_eq!(band(0.0, 0.1), 0);
        assert_eq!(band(0.099, 0.1), 0);
        assert_eq!(band(0.1, 0.1), 1);
        assert_eq!(band(-0.2, 0.1), 1);
        assert_eq!(band(3.0, 1.0), 2);
        assert_eq!(band(0.4, 0.1), 2);
        assert_eq!(band(f64::INFINITY, 0.1), 2);
        assert_eq!(band(f64::NAN, 0.1), 0);
        assert_eq!(band(0.5, f64::NAN), 0);
    }
}
