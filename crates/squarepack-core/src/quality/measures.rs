//! The measures of a quality report: topology (ε_t, counts), element shape (ε_g, scaled
//! Jacobian, angles), edges against the fields (alignment, size), boundary placement, area, and
//! the count of each kind of invalid element. What the verdict and the problem messages need
//! besides the numbers is kept in [`Measured`].

use super::hanging::{self, HangingNode};
use super::shape::{self, Class, QuadShape, TriShape};
use super::topology::{self, Topology};
use super::{edges, stats, AlignmentBand, QualityReport, Reference, SIZE_RANGE};
use crate::mesh::Point;
use rayon::prelude::*;

/// The per-element and per-edge results behind the report's numbers.
pub(super) struct Measured {
    pub topo: Topology,
    pub quad_shapes: Vec<QuadShape>,
    pub tri_shapes: Vec<TriShape>,
    /// Indices into `topo.edges` of the nonconforming edges.
    pub nonconforming: Vec<usize>,
    pub hanging: Vec<HangingNode>,
    /// The boundary nodes, ascending.
    pub boundary: Vec<usize>,
    /// The boundary node (index into `boundary`) farthest from the true boundary, and how far.
    pub worst: Option<(usize, f64)>,
}

/// Fill every measure of `r` (all but `valid` and `problems`) for a mesh with at least one
/// element and no out-of-range node index.
pub(super) fn measure(
    points: &[Point],
    quads: &[[u32; 4]],
    triangles: &[[u32; 3]],
    reference: &Reference,
    r: &mut QualityReport,
) -> Measured {
    // Orientation from the total signed area, so only a minority against it counts inverted.
    let raw_areas: Vec<f64> = quads
        .par_iter()
        .map(|q| shape::signed_area(&q.map(|i| points[i as usize])))
        .chain(
            triangles
                .par_iter()
                .map(|t| shape::signed_area(&t.map(|i| points[i as usize]))),
        )
        .collect();
    r.clockwise = stats::sum(&raw_areas) < 0.0;
    let orient = if r.clockwise { -1.0 } else { 1.0 };

    let ((topo, quad_shapes), tri_shapes) = rayon::join(
        || {
            rayon::join(
                || topology::build(points.len(), quads, triangles),
                || -> Vec<QuadShape> {
                    quads
                        .par_iter()
                        .map(|q| shape::quad(points, q, orient))
                        .collect()
                },
            )
        },
        || -> Vec<TriShape> {
            triangles
                .par_iter()
                .map(|t| shape::triangle(points, t, orient))
                .collect()
        },
    );

    // Topology: ε_t and counts.
    r.edges = topo.edges.len();
    r.boundary_edges = topo.edges.iter().filter(|e| e.uses() == 1).count();
    r.boundary_nodes = topo.on_boundary.iter().filter(|&&b| b).count();
    r.unused_nodes = topo.used.iter().filter(|&&u| !u).count();
    let used_nodes: Vec<usize> = (0..points.len()).filter(|&i| topo.used[i]).collect();
    let irregularity = |ideal: &(dyn Fn(usize) -> f64 + Sync)| -> f64 {
        let dev: Vec<f64> = used_nodes
            .par_iter()
            .map(|&i| (f64::from(topo.degree[i]) - ideal(i)).abs())
            .collect();
        stats::mean(&dev).unwrap_or(0.0)
    };
    r.eps_t = irregularity(&|i| if topo.on_boundary[i] { 3.0 } else { 4.0 });
    let angle_sums =
        shape::corner_angle_sums(points.len(), quads, &quad_shapes, triangles, &tri_shapes);
    r.eps_t_corners = irregularity(&|i| {
        if topo.on_boundary[i] {
            (1.0 + (angle_sums[i] / std::f64::consts::FRAC_PI_2).round()).max(2.0)
        } else {
            4.0
        }
    });
    r.holes = topo.boundary_loops.saturating_sub(1);
    r.components = topo.components;

    // Quad shape.
    let g: Vec<f64> = quad_shapes.iter().map(|q| q.g).collect();
    r.eps_g = stats::mean(&g).unwrap_or(0.0);
    let sj: Vec<f64> = quad_shapes.iter().map(|q| q.scaled_jacobian).collect();
    r.scaled_jacobian_min = stats::min(&sj);
    r.scaled_jacobian_mean = stats::mean(&sj);
    if !sj.is_empty() {
        r.scaled_jacobian_below_half =
            Some(sj.iter().filter(|&&s| s < 0.5).count() as f64 / sj.len() as f64);
    }
    let aspect: Vec<f64> = quads
        .par_iter()
        .map(|q| shape::aspect_ratio(&q.map(|i| points[i as usize])))
        .collect();
    r.aspect_ratio_max = stats::max(&aspect);
    r.aspect_ratio_mean = stats::mean(&aspect);
    if let Some(metric) = reference.metric {
        r.metric_in_band = Some(shape::metric_in_band(points, quads, triangles, metric));
    }
    let dev_max: Vec<f64> = quad_shapes.iter().map(|q| q.angle_dev_max).collect();
    let dev_sum: Vec<f64> = quad_shapes.iter().map(|q| q.angle_dev_sum).collect();
    r.angle_deviation_max_deg = stats::max(&dev_max);
    r.angle_deviation_mean_deg = stats::mean(&dev_sum).map(|m| m / 4.0);
    let tri_min: Vec<f64> = tri_shapes.iter().map(|t| t.angle_min).collect();
    let tri_max: Vec<f64> = tri_shapes.iter().map(|t| t.angle_max).collect();
    r.triangle_angle_min_deg = stats::min(&tri_min);
    r.triangle_angle_max_deg = stats::max(&tri_max);

    // Edges against the fields.
    let em = edges::measure(points, &topo.edges, reference);
    let mut dev_all: Vec<f64> = em.iter().map(|e| e.deviation.to_degrees()).collect();
    let mut banded: [Vec<f64>; 3] = Default::default();
    for e in &em {
        banded[e.band].push(e.deviation.to_degrees());
    }
    for (k, dev) in banded.iter_mut().enumerate() {
        r.alignment_bands[k] = AlignmentBand {
            edges: dev.len(),
            mean_deg: stats::mean(dev),
            p95_deg: stats::percentile(dev, 0.95),
        };
    }
    let cosines: Vec<f64> = em.iter().map(|e| e.deviation.cos()).collect();
    let mut ratios: Vec<f64> = em.iter().map(|e| e.size_ratio).collect();
    r.alignment_mean_deg = stats::mean(&dev_all).unwrap_or(0.0);
    r.lambda = stats::mean(&cosines).unwrap_or(0.0);
    r.size_ratio_in_range = ratios
        .iter()
        .filter(|&&s| (SIZE_RANGE.0..=SIZE_RANGE.1).contains(&s))
        .count() as f64
        / ratios.len().max(1) as f64;
    r.alignment_p95_deg = stats::percentile(&mut dev_all, 0.95).unwrap_or(0.0);
    r.alignment_max_deg = stats::max(&dev_all).unwrap_or(0.0);
    r.size_ratio_median = stats::percentile(&mut ratios, 0.5).unwrap_or(0.0);
    r.size_ratio_p5 = stats::percentile(&mut ratios, 0.05).unwrap_or(0.0);
    r.size_ratio_p95 = stats::percentile(&mut ratios, 0.95).unwrap_or(0.0);

    let lengths: Vec<f64> = em.iter().map(|e| e.length).collect();
    let hanging = hanging::find(points, &topo.edges, &lengths, &topo.used);

    // Boundary placement and area.
    let boundary: Vec<usize> = (0..points.len()).filter(|&i| topo.on_boundary[i]).collect();
    let bdist: Vec<f64> = boundary
        .par_iter()
        .map(|&i| {
            let d = (reference.boundary_distance)(points[i]).abs();
            // An unknown distance must fail the check, not slip past every comparison.
            if d.is_nan() {
                f64::INFINITY
            } else {
                d
            }
        })
        .collect();
    // First index on ties keeps the named node stable.
    let worst =
        bdist
            .iter()
            .enumerate()
            .fold(None, |best: Option<(usize, f64)>, (k, &d)| match best {
                Some((_, bd)) if d <= bd => best,
                _ => Some((k, d)),
            });
    r.boundary_distance_max = worst.map_or(0.0, |(_, d)| d);
    r.boundary_distance_max_rel = r.boundary_distance_max / reference.scale;
    let areas: Vec<f64> = quad_shapes
        .iter()
        .map(|q| q.area)
        .chain(tri_shapes.iter().map(|t| t.area))
        .collect();
    r.area = stats::sum(&areas);
    r.area_error = if reference.area != 0.0 {
        (r.area - reference.area).abs() / reference.area.abs()
    } else {
        r.area.abs()
    };

    // Validity, one count per class; each element is in at most one.
    let class_of = |c: Class| {
        let q = quad_shapes.iter().filter(|s| s.class == c).count();
        let t = tri_shapes.iter().filter(|s| s.class == c).count();
        q + t
    };
    r.inverted = class_of(Class::Inverted);
    r.degenerate = class_of(Class::Degenerate);
    r.nonconvex = class_of(Class::Nonconvex);
    let nonconforming: Vec<usize> = (0..topo.edges.len())
        .filter(|&k| topo.edges[k].uses() > 2 || !topo.edges[k].conforming())
        .collect();
    r.nonconforming_edges = nonconforming.len();
    let mut hanging_nodes: Vec<u32> = hanging.iter().map(|h| h.node).collect();
    hanging_nodes.dedup();
    r.hanging_nodes = hanging_nodes.len();

    Measured {
        topo,
        quad_shapes,
        tri_shapes,
        nonconforming,
        hanging,
        boundary,
        worst,
    }
}
