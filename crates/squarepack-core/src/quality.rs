//! Mesh quality, exactly as `docs/case-format.md` defines the measures: ε_t, ε_g, scaled
//! Jacobian, corner angles, alignment with the direction cross, size conformity, validity.
//! Works on any mesh (ours or another mesher's): boundary nodes are found from the topology,
//! and a mesh written clockwise is measured in its own orientation.
//!
//! Every pass is either per element or per unique edge, run with rayon; reductions use fixed
//! chunks and the edge list has a fixed order, so a report is the same bits on any machine.

mod edges;
mod hanging;
mod layers;
mod measures;
mod problems;
mod shape;
mod stats;
mod topology;
mod verdict;

use crate::mesh::Point;
use serde::Serialize;

pub use layers::{layer_report, LayerReport};

/// What the quality module needs to know of the problem the mesh is for.
pub struct Reference<'a> {
    /// Direction cross at p (radians, any arm).
    pub cross_angle: &'a (dyn Fn(Point) -> f64 + Sync),
    /// Target edge length d at p.
    pub size: &'a (dyn Fn(Point) -> f64 + Sync),
    /// The metric of anisotropic sizes at p (`None` for square cells): edges are then measured
    /// in it instead of against d.
    pub metric: Option<&'a (dyn Fn(Point) -> crate::fields::Tensor + Sync)>,
    /// Distance from p to the true boundary.
    pub boundary_distance: &'a (dyn Fn(Point) -> f64 + Sync),
    /// `boundary_distance` for a caller that only compares it with r: the distance where the
    /// boundary may be within r of p, anything at least r (+∞) where it is not. The distance
    /// bands ask it of every edge, and away from the boundary it can answer without a
    /// nearest-point query (`Domain::distance_to_boundary_near`). `None`: `boundary_distance`.
    pub boundary_distance_near: Option<&'a (dyn Fn(Point, f64) -> f64 + Sync)>,
    /// Exact area of the domain.
    pub area: f64,
    /// Number of holes of the domain.
    pub holes: usize,
    /// A length scale for tolerances (e.g. the bounding box diagonal).
    pub scale: f64,
}

/// Where the distance bands of [`QualityReport::alignment_bands`] part, in units of the local
/// target size d. Within 1·d lie the edges of the cells that touch the boundary, which the
/// boundary's tangent directs rather than the field; by 3·d the packing has rows of its own,
/// so the band beyond measures how well the method follows the field where nothing else
/// constrains it (issue 17's bands).
pub const ALIGNMENT_BANDS: [f64; 2] = [1.0, 3.0];

/// The alignment statistics of one distance band. Angles in degrees; `None` (JSON null) for
/// an empty band.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct AlignmentBand {
    /// Edges whose midpoint lies in the band.
    pub edges: usize,
    /// Mean alignment angle over them.
    pub mean_deg: Option<f64>,
    /// 95th percentile over them.
    pub p95_deg: Option<f64>,
}

/// Edge length over target size counted as conforming (`size_ratio_in_range`).
pub const SIZE_RANGE: (f64, f64) = (0.7, 1.4);
/// Boundary nodes must lie within this times `Reference::scale` of the true boundary.
pub const BOUNDARY_TOL_REL: f64 = 1e-6;
/// Largest relative area error of a valid mesh.
pub const AREA_TOL_REL: f64 = 1e-3;
/// The chordal area allowance is an estimate: this much room above it.
pub const CHORD_ALLOWANCE_FACTOR: f64 = 1.5;

/// The field names are the keys of the JSON quality report. Angles are in degrees. Statistics
/// over a set that can be empty (no quads, no triangles, no interior edges) are `None` (JSON
/// null) then; edge statistics of a mesh with no elements are 0.
#[derive(Clone, Debug, Default, Serialize)]
pub struct QualityReport {
    /// Nodes in the mesh.
    pub nodes: usize,
    /// Quads.
    pub quads: usize,
    /// Triangles.
    pub triangles: usize,
    /// Unique element edges.
    pub edges: usize,
    /// Nodes on a boundary edge.
    pub boundary_nodes: usize,
    /// Edges used by one element.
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

    /// Smallest scaled Jacobian (corner sine) over all quad corners.
    pub scaled_jacobian_min: Option<f64>,
    /// Mean over the quads of each quad's smallest scaled Jacobian.
    pub scaled_jacobian_mean: Option<f64>,
    /// Share of quads whose scaled Jacobian is below 0.5.
    pub scaled_jacobian_below_half: Option<f64>,
    /// |corner angle − 90°| over all quad corners.
    /// Largest |corner angle − 90°| over all quad corners.
    pub angle_deviation_max_deg: Option<f64>,
    /// Mean |corner angle − 90°| over all quad corners.
    pub angle_deviation_mean_deg: Option<f64>,
    /// Largest quad aspect ratio: the longer mean side length over the shorter (sides 0 and
    /// 2 against 1 and 3); 1 for a square.
    pub aspect_ratio_max: Option<f64>,
    /// Mean quad aspect ratio.
    pub aspect_ratio_mean: Option<f64>,
    /// With a metric: the share of elements whose two edge lengths (a quad's mean sides 0 and
    /// 2, and 1 and 3; each edge of a triangle) measured in the metric at the element's
    /// centroid are both within [`SIZE_RANGE`]; `None` without one.
    pub metric_in_band: Option<f64>,
    /// Smallest triangle corner angle.
    pub triangle_angle_min_deg: Option<f64>,
    /// Largest triangle corner angle.
    pub triangle_angle_max_deg: Option<f64>,

    /// Angle of each edge to the nearest arm of the cross at its midpoint, 0..45°.
    pub alignment_mean_deg: f64,
    /// 95th percentile of the alignment angle.
    pub alignment_p95_deg: f64,
    /// Largest alignment angle.
    pub alignment_max_deg: f64,
    /// The alignment angle by distance band: edges by the distance of their midpoint from the
    /// domain boundary (every loop; interfaces between regions and embedded curves are not
    /// boundary) over the target size d there, in `[0, 1)·d`, `[1, 3)·d` and `≥ 3·d`
    /// ([`ALIGNMENT_BANDS`]). The counts sum to `edges`.
    pub alignment_bands: [AlignmentBand; 3],
    /// Mean of cos(alignment angle) over all edges: the paper's λ (eq. 5) averaged.
    pub lambda: f64,

    /// Edge length / d(midpoint); with a metric, the edge's length in the metric there.
    pub size_ratio_median: f64,
    /// 5th percentile of the size ratio.
    pub size_ratio_p5: f64,
    /// 95th percentile of the size ratio.
    pub size_ratio_p95: f64,
    /// Share of edges with size ratio in [`SIZE_RANGE`].
    pub size_ratio_in_range: f64,

    /// Elements running against the mesh's orientation (or crossing themselves).
    pub inverted: usize,
    /// Elements with no area or a repeated node.
    pub degenerate: usize,
    /// Quads with a reflex or straight corner (but not inverted).
    pub nonconvex: usize,
    /// Edges used by more than two elements, or twice in the same direction.
    pub nonconforming_edges: usize,
    /// Nodes lying on another element's edge without being its vertex.
    pub hanging_nodes: usize,
    /// Nodes used by no element.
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
    /// No invalid element or edge, the boundary on the true curve, the area and the holes of the domain: see `problems` otherwise.
    pub valid: bool,
    /// Human-readable: one line per kind of problem with its count and first examples.
    pub problems: Vec<String>,
    /// The rows along each wall loop with a boundary layer (absent from the JSON without). For
    /// a mesh with layers, `eps_t`, `eps_t_corners`, `eps_g`, the alignment figures, `lambda`
    /// and the size ratios are over the elements outside the layers, which the isotropic size
    /// and the cross direct; everything else is over all elements.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub boundary_layers: Vec<LayerReport>,
    /// For a second-order mesh: how its curved elements score (absent from the JSON at order 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub curved: Option<CurvedReport>,
}

/// How a second-order mesh is scored, in [`CurvedReport::scoring`].
pub const CURVED_SCORING: &str = "every measure above is of the linear mesh on the corner nodes; \
the second-order elements are checked by det J > 0 at their nodes and 3x3 Gauss points (3 for a \
triangle), and scored by the smallest scaled Jacobian det J / (|dx/dxi| |dx/deta|) over the \
Gauss points of the elements with a curved side";

/// The second-order elements of a mesh (the `curved` key of the report).
#[derive(Clone, Debug, Default, Serialize)]
pub struct CurvedReport {
    /// 2.
    pub order: u32,
    /// The quads' element kind, `quad9` or `quad8` (triangles are `triangle6`).
    pub quad_type: String,
    /// [`CURVED_SCORING`].
    pub scoring: String,
    /// Nodes of the second-order mesh.
    pub nodes: usize,
    /// Mid-edge nodes on a curve (boundary, interface or embedded curve).
    pub curved_edges: usize,
    /// Elements with a mid-edge node on a curve.
    pub curved_elements: usize,
    /// Curved mid-edge nodes put back on their chord because their element folded: off the
    /// curve by the chord's sagitta.
    pub straightened_edges: usize,
    /// Elements with det J ≤ 0 at a node or Gauss point (an invalid mesh).
    pub inverted: usize,
    /// Smallest scaled Jacobian over the Gauss points of the curved elements (null if none).
    pub scaled_jacobian_min: Option<f64>,
    /// Smallest det J at a node or Gauss point over its element's mean |det J|, all elements.
    pub det_min_rel: Option<f64>,
}

/// Measure a mesh against the problem it is for, judge it, and describe what is wrong with it.
/// An element naming a node beyond `points`, or a mesh with no elements, gets only its counts
/// and that one problem.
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
    if let Some(p) = problems::bad_index(points, quads, triangles) {
        r.problems.push(p);
        return r;
    }
    if quads.is_empty() && triangles.is_empty() {
        r.problems.push("the mesh has no elements".into());
        return r;
    }
    let measured = measures::measure(points, quads, triangles, reference, &mut r);
    let verdict = verdict::judge(points, &r, &measured, reference);
    r.valid = verdict.valid;
    r.problems = problems::describe(points, quads, triangles, reference, &r, &measured, &verdict);
    r
}
