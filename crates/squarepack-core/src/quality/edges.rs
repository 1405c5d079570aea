//! Per-edge measures against the target fields: alignment with the direction cross and
//! length over the target size, both sampled at the edge midpoint.

use super::topology::EdgeUse;
use super::Reference;
use crate::mesh::Point;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

#[derive(Clone, Copy, Debug)]
pub(super) struct EdgeMeasure {
    /// Angle to the nearest arm of the cross, radians in [0, π/4].
    pub deviation: f64,
    pub length: f64,
    pub size_ratio: f64,
    /// Neither end on the boundary.
    pub interior: bool,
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
    on_boundary: &[bool],
    reference: &Reference,
) -> Vec<EdgeMeasure> {
    edges
        .par_iter()
        .map(|e| {
            let (p, q) = (points[e.a as usize], points[e.b as usize]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
            let length = dx.hypot(dy);
            EdgeMeasure {
                deviation: cross_deviation(dy.atan2(dx), (reference.cross_angle)(mid)),
                length,
                size_ratio: length / (reference.size)(mid),
                interior: !on_boundary[e.a as usize] && !on_boundary[e.b as usize],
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
}
