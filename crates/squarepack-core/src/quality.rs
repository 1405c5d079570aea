//! Mesh quality, exactly as shared/cases/README.md defines the measures: ε_t, ε_g, scaled
//! Jacobian, corner angles, alignment with the direction cross, size conformity, validity.
//! Works on any mesh (ours or another mesher's): boundary nodes are found from the topology,
//! and a mesh written clockwise is measured in its own orientation.
//!
//! Every pass is either per element or per unique edge, run with rayon; reductions use fixed
//! chunks and the edge list has a fixed order, so a report is the same bits on any machine.

mod edges;
mod hanging;
mod shape;
mod stats;
mod topology;

use crate::mesh::Point;
use rayon::prelude::*;
use serde::Serialize;
use shape::Class;

/// What the quality module needs to know of the problem the mesh is for.
pub struct Reference<'a> {
    /// Direction cross at p (radians, any arm).
    pub cross_angle: &'a (dyn Fn(Point) -> f64 + Sync),
    /// Target edge length d at p.
    pub size: &'a (dyn Fn(Point) -> f64 + Sync),
    /// Distance from p to the true boundary.
    pub boundary_distance: &'a (dyn Fn(Point) -> f64 + Sync),
    /// Exact area of the domain.
    pub area: f64,
    /// Number of holes of the domain.
    pub holes: usize,
    /// A length scale for tolerances (e.g. the bounding box diagonal).
    pub scale: f64,
}

/// Edge length over target size counted as conforming (`size_ratio_in_range`).
pub const SIZE_RANGE: (f64, f64) = (0.7, 1.4);
/// Boundary nodes must lie within this times `Reference::scale` of the true boundary.
pub const BOUNDARY_TOL_REL: f64 = 1e-6;
/// Largest relative area error of a valid mesh.
pub const AREA_TOL_REL: f64 = 1e-3;
/// The chordal area allowance is an estimate: this much room above it.
pub const CHORD_ALLOWANCE_FACTOR: f64 = 1.5;
/// Examples named per kind of problem in `QualityReport::problems`.
const EXAMPLES: usize = 3;

/// The field names are the keys of the JSON quality report. Angles are in degrees. Statistics
/// over a set that can be empty (no quads, no triangles, no interior edges) are `None` (JSON
/// null) then; edge statistics of a mesh with no elements are 0.
#[derive(Clone, Debug, Default, Serialize)]
pub struct QualityReport {
    pub nodes: usize,
    pub quads: usize,
    pub triangles: usize,
    /// Unique element edges.
    pub edges: usize,
    pub boundary_nodes: usize,
    pub boundary_edges: usize,

    /// ε_t (eq. 7) over the nodes used by elements, D = 4 inside and 3 on the boundary as the
    /// paper and the cases README define it. Corners of a structured grid count (degree 2).
    pub eps_t: f64,
    /// ε_t with each boundary node's D from the boundary angle θ there (sum of its element
    /// angles): D = max(2, 1 + round(θ / 90°)), the valence a structured grid has (2 at a
    /// right-angle corner, 3 on a straight side, 4 at a re-entrant corner). 0 for a structured
    /// grid of a polygon, where `eps_t` is not.
    pub eps_t_corners: f64,
    /// ε_g (eq. 8) over the quads; quads that are not strictly convex count 1/√2. 0 if none.
    pub eps_g: f64,

    pub scaled_jacobian_min: Option<f64>,
    pub scaled_jacobian_mean: Option<f64>,
    /// Share of quads whose scaled Jacobian is below 0.5.
    pub scaled_jacobian_below_half: Option<f64>,
    /// |corner angle − 90°| over all quad corners.
    pub angle_deviation_max_deg: Option<f64>,
    pub angle_deviation_mean_deg: Option<f64>,
    pub triangle_angle_min_deg: Option<f64>,
    pub triangle_angle_max_deg: Option<f64>,

    /// Angle of each edge to the nearest arm of the cross at its midpoint, 0..45°.
    pub alignment_mean_deg: f64,
    pub alignment_p95_deg: f64,
    pub alignment_max_deg: f64,
    /// The same over edges with neither end on the boundary.
    pub alignment_interior_mean_deg: Option<f64>,
    pub alignment_interior_p95_deg: Option<f64>,
    /// Mean of cos(alignment angle) over all edges: the paper's λ (eq. 5) averaged.
    pub lambda: f64,

    /// Edge length / d(midpoint).
    pub size_ratio_median: f64,
    pub size_ratio_p5: f64,
    pub size_ratio_p95: f64,
    /// Share of edges with size ratio in [`SIZE_RANGE`].
    pub size_ratio_in_range: f64,

    pub inverted: usize,
    pub degenerate: usize,
    /// Quads with a reflex or straight corner (but not inverted).
    pub nonconvex: usize,
    /// Edges used by more than two elements, or twice in the same direction.
    pub nonconforming_edges: usize,
    pub hanging_nodes: usize,
    pub unused_nodes: usize,
    /// Largest `Reference::boundary_distance` over the boundary nodes.
    pub boundary_distance_max: f64,
    /// The same over `Reference::scale`.
    pub boundary_distance_max_rel: f64,
    /// Sum of the element areas, in the mesh's orientation.
    pub area: f64,
    /// |area − reference area| / reference area.
    pub area_error: f64,
    /// Boundary edge loops − 1.
    pub holes: usize,
    /// Connected pieces of the mesh.
    pub components: usize,
    /// The elements run clockwise (by total signed area); measures use that orientation.
    pub clockwise: bool,
    pub valid: bool,
    /// Human-readable: one line per kind of problem with its count and first examples.
    pub problems: Vec<String>,
}

fn fmt_point(p: Point) -> String {
    format!("({:.6}, {:.6})", p[0], p[1])
}

fn centroid(points: &[Point], v: &[u32]) -> Point {
    let n = v.len() as f64;
    let (sx, sy) = v.iter().fold((0.0, 0.0), |(sx, sy), &i| {
        (sx + points[i as usize][0], sy + points[i as usize][1])
    });
    [sx / n, sy / n]
}

/// "N <what>, e.g. a; b; c" from the first few examples.
fn summary(count: usize, what: &str, examples: impl Iterator<Item = String>) -> String {
    let ex: Vec<String> = examples.take(EXAMPLES).collect();
    format!("{count} {what}, e.g. {}", ex.join("; "))
}

/// An element naming `points` beyond the array: nothing else can be measured safely.
fn bad_index(points: &[Point], quads: &[[u32; 4]], triangles: &[[u32; 3]]) -> Option<String> {
    let n = points.len();
    let bad = |v: &[u32]| v.iter().copied().find(|&i| i as usize >= n);
    quads
        .iter()
        .enumerate()
        .find_map(|(k, q)| bad(q).map(|i| format!("quad {k} {q:?} refers to node {i} of {n}")))
        .or_else(|| {
            triangles.iter().enumerate().find_map(|(k, t)| {
                bad(t).map(|i| format!("triangle {k} {t:?} refers to node {i} of {n}"))
            })
        })
}

pub fn report(
    points: &[Point],
    quads: &[[u32; 4]],
    triangles: &[[u32; 3]],
    reference: &Reference,
) -> QualityReport {
    let mut r = QualityReport {
        nodes: points.len(),
        quads: quads.len(),
        triangles: triangles.len(),
        ..Default::default()
    };
    if let Some(p) = bad_index(points, quads, triangles) {
        r.problems.push(p);
        return r;
    }
    if quads.is_empty() && triangles.is_empty() {
        r.problems.push("the mesh has no elements".into());
        return r;
    }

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
                || -> Vec<shape::QuadShape> {
                    quads
                        .par_iter()
                        .map(|q| shape::quad(points, q, orient))
                        .collect()
                },
            )
        },
        || -> Vec<shape::TriShape> {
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
    let dev_max: Vec<f64> = quad_shapes.iter().map(|q| q.angle_dev_max).collect();
    let dev_sum: Vec<f64> = quad_shapes.iter().map(|q| q.angle_dev_sum).collect();
    r.angle_deviation_max_deg = stats::max(&dev_max);
    r.angle_deviation_mean_deg = stats::mean(&dev_sum).map(|m| m / 4.0);
    let tri_min: Vec<f64> = tri_shapes.iter().map(|t| t.angle_min).collect();
    let tri_max: Vec<f64> = tri_shapes.iter().map(|t| t.angle_max).collect();
    r.triangle_angle_min_deg = stats::min(&tri_min);
    r.triangle_angle_max_deg = stats::max(&tri_max);

    // Edges against the fields.
    let em = edges::measure(points, &topo.edges, &topo.on_boundary, reference);
    let mut dev_all: Vec<f64> = em.iter().map(|e| e.deviation.to_degrees()).collect();
    let mut dev_inner: Vec<f64> = em
        .iter()
        .filter(|e| e.interior)
        .map(|e| e.deviation.to_degrees())
        .collect();
    let cosines: Vec<f64> = em.iter().map(|e| e.deviation.cos()).collect();
    let mut ratios: Vec<f64> = em.iter().map(|e| e.size_ratio).collect();
    r.alignment_mean_deg = stats::mean(&dev_all).unwrap_or(0.0);
    r.alignment_interior_mean_deg = stats::mean(&dev_inner);
    r.lambda = stats::mean(&cosines).unwrap_or(0.0);
    r.size_ratio_in_range = ratios
        .iter()
        .filter(|&&s| (SIZE_RANGE.0..=SIZE_RANGE.1).contains(&s))
        .count() as f64
        / ratios.len().max(1) as f64;
    r.alignment_p95_deg = stats::percentile(&mut dev_all, 0.95).unwrap_or(0.0);
    r.alignment_max_deg = stats::max(&dev_all).unwrap_or(0.0);
    r.alignment_interior_p95_deg = stats::percentile(&mut dev_inner, 0.95);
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
    let nonconforming: Vec<&topology::EdgeUse> = topo
        .edges
        .iter()
        .filter(|e| e.uses() > 2 || !e.conforming())
        .collect();
    r.nonconforming_edges = nonconforming.len();
    let mut hanging_nodes: Vec<u32> = hanging.iter().map(|h| h.node).collect();
    hanging_nodes.dedup();
    r.hanging_nodes = hanging_nodes.len();

    let boundary_ok = r.boundary_distance_max <= BOUNDARY_TOL_REL * reference.scale;
    // A straight boundary edge cuts the area between its chord and a curved boundary (about
    // 2/3 · length · sagitta, the sagitta read as the distance of the edge's midpoint from the
    // true boundary): a coarse mesh of a circle differs from π r² by that much, and is not
    // invalid for it. On polygons the allowance is zero.
    let chord_allowance: f64 = topo
        .edges
        .iter()
        .filter(|e| e.uses() == 1)
        .filter_map(|e| {
            let (p, q) = (points.get(e.a as usize)?, points.get(e.b as usize)?);
            let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
            let sagitta = (reference.boundary_distance)(mid);
            Some(2.0 / 3.0 * (q[0] - p[0]).hypot(q[1] - p[1]) * sagitta)
        })
        .sum();
    let area_tolerance =
        AREA_TOL_REL + CHORD_ALLOWANCE_FACTOR * chord_allowance / reference.area.abs().max(1e-300);
    let area_ok = r.area_error <= area_tolerance;
    r.valid = r.inverted == 0
        && r.degenerate == 0
        && r.nonconvex == 0
        && r.nonconforming_edges == 0
        && r.hanging_nodes == 0
        && boundary_ok
        && area_ok
        && r.holes == reference.holes;

    // Problems, in a fixed order of kinds.
    let elements_of = |c: Class| {
        let q = quad_shapes
            .iter()
            .zip(quads)
            .enumerate()
            .filter(move |(_, (s, _))| s.class == c)
            .map(|(k, (s, v))| {
                format!(
                    "quad {k} {v:?} at {} (area {:.3e})",
                    fmt_point(centroid(points, v)),
                    s.area
                )
            });
        let t = tri_shapes
            .iter()
            .zip(triangles)
            .enumerate()
            .filter(move |(_, (s, _))| s.class == c)
            .map(|(k, (s, v))| {
                format!(
                    "triangle {k} {v:?} at {} (area {:.3e})",
                    fmt_point(centroid(points, v)),
                    s.area
                )
            });
        q.chain(t)
    };
    let p = &mut r.problems;
    for (count, class, what) in [
        (r.inverted, Class::Inverted, "inverted elements"),
        (r.degenerate, Class::Degenerate, "degenerate elements"),
        (r.nonconvex, Class::Nonconvex, "nonconvex quads"),
    ] {
        if count > 0 {
            p.push(summary(count, what, elements_of(class)));
        }
    }
    if !nonconforming.is_empty() {
        p.push(summary(
            nonconforming.len(),
            "nonconforming edges",
            nonconforming.iter().map(|e| {
                format!(
                    "edge {}-{} used {}x forward, {}x backward",
                    e.a, e.b, e.forward, e.backward
                )
            }),
        ));
    }
    if !hanging.is_empty() {
        let mut seen = None;
        let first_per_node = hanging.iter().filter(move |h| {
            let new = seen != Some(h.node);
            seen = Some(h.node);
            new
        });
        p.push(summary(
            r.hanging_nodes,
            "hanging nodes",
            first_per_node.map(|h| {
                format!(
                    "node {} at {} on edge {}-{}",
                    h.node,
                    fmt_point(points[h.node as usize]),
                    h.a,
                    h.b
                )
            }),
        ));
    }
    if let (false, Some((k, d))) = (boundary_ok, worst) {
        let i = boundary[k];
        p.push(format!(
            "boundary node {i} at {} is {d:.3e} from the boundary (tolerance {:.3e})",
            fmt_point(points[i]),
            BOUNDARY_TOL_REL * reference.scale
        ));
    }
    if !area_ok {
        p.push(format!(
            "area {:.9} differs from the domain's {:.9} by {:.3e} (relative; allowed {:.3e} with the chords of curved boundaries)",
            r.area, reference.area, r.area_error, area_tolerance
        ));
    }
    if r.holes != reference.holes {
        p.push(format!(
            "{} holes in the mesh ({} boundary loops), the domain has {}",
            r.holes, topo.boundary_loops, reference.holes
        ));
    }
    if r.components > 1 {
        p.push(format!("the mesh falls into {} pieces", r.components));
    }
    if r.unused_nodes > 0 {
        let unused = (0..points.len()).filter(|&i| !topo.used[i]);
        p.push(summary(
            r.unused_nodes,
            "nodes used by no element",
            unused.map(|i| format!("node {i} at {}", fmt_point(points[i]))),
        ));
    }
    r
}
