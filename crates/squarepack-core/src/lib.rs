//! squarepack-core: quadrilateral meshing with directionality control by packing square cells
//! (Shimada, Liao & Itoh, IMR 1998).
//!
//! The modules follow the pipeline, and data flows one way through them:
//!
//! ```text
//! case ──► geometry ──► fields ──► packing ──► triangulate ──► merge ──► split ──► smooth ──► elevate ──► quality
//! (spec)   (Domain)     (d, v)     (cells →    (CDT of the    (quad-    (all-    (interior (order 2)  (report)
//!                                   nodes)      nodes)         dominant) quad)    nodes)
//! ```
//!
//! Below them are leaves every step may import: `mesh` (points, the mesh), `vec2` and `polygon`
//! (vector arithmetic, the corner sine), `grid` (background grids), `params`, `error`,
//! `progress`. The modules are private; this root re-exports what a caller needs.
//!
//! [`generate`] runs the whole chain with one [`Params`]; every step is also public on its own
//! ([`Domain::build`], [`Fields::build`], [`pack`], [`triangulate`], [`merge_triangles`],
//! [`split_all_quad`], [`smooth_interior`], [`elevate`], [`quality_report`]). No global
//! state: options travel in [`Params`], randomness comes from `Params::seed`. The case format is specified in
//! `docs/case-format.md`, the rules between modules in ARCHITECTURE.md, both at the repository
//! root.
//!
//! ```
//! use squarepack_core::{generate, Case, MeshKind, Params, Silent};
//!
//! // A unit square, edges of 0.25 along the axes.
//! let case = Case::from_json(
//!     r#"{
//!         "format": "squarepack-case/1",
//!         "domain": {"outer": {"polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]}},
//!         "size": 0.25,
//!         "direction": {"angle": 0}
//!     }"#,
//!     "square.json",
//! )?;
//! let result = generate(&case, &Params::default(), &Silent)?;
//! let mesh = &result.mesh;
//! assert_eq!(result.kind, MeshKind::AllQuad);
//! assert!(mesh.triangles.is_empty() && !mesh.quads.is_empty());
//! // A valid mesh of the square: it covers the unit area, with no inverted element.
//! assert!(result.report.valid);
//! assert!((result.report.area - 1.0).abs() < 1e-9);
//! assert_eq!(result.report.inverted, 0);
//! // Every boundary node says where it sits on the outer loop (length 4).
//! let on_boundary = mesh.boundary.iter().flatten();
//! assert!(on_boundary.clone().all(|b| b.loop_id == 0 && (0.0..4.0).contains(&b.s)));
//! # Ok::<(), squarepack_core::Error>(())
//! ```

#![warn(missing_docs)]

mod case;
mod elevate;
mod error;
mod expr;
mod fields;
mod geometry;
mod grid;
mod layers;
mod merge;
mod mesh;
mod packing;
mod params;
mod pipeline;
mod polygon;
mod progress;
mod quality;
mod smooth;
mod split;
mod triangulate;
mod vec2;

// Shared by every step: points, the mesh, its boundary positions, errors, options, progress.
pub use error::{Error, Result};
pub use mesh::{BoundaryPos, LayerColumns, Mesh, Point};
pub use params::{ForceKind, Integrator, MergeMode, MeshKind, PackingParams, Params, Seeding};
pub use progress::{Progress, Silent};

// The whole chain.
pub use pipeline::{
    generate, generate_from, generate_unchecked, prepare, quality_of, MeshResult, Prepared,
    RegionsOutput, Warm,
};

// The input: a case and what it is made of.
pub use case::{
    Case, CornerRule, CurveSpec, CurveUse, DirectionSpec, DomainSpec, LayerRows, LayerSpec,
    LoopSpec, MetricSpec, RegionSpec, RegionsSpec, SizeSpec, DEFAULT_FEATURE_ANGLE, FORMAT,
    FORMAT_V2,
};
pub use expr::Expr;
pub use grid::{Grid, GridValues};

// The steps (geometry, fields, packing, triangulate, merge, split, smooth, quality), each usable
// on its own, with the named numbers their documentation cites.
pub use elevate::jacobian::{quad9_centre, sample as sample_jacobian, JacobianSample, Shape};
pub use elevate::{elevate, elevate_mesh, score as score_curved, CurvedMesh, CurvedScore};
pub use fields::{
    angles_from_vectors, caller_grid, fold_angle, grid_over, metric_length, principal,
    sample_by_caller, CrossField, Fields, MetricField, SizeField, Tensor, MAX_GRID_NODES,
    NODES_PER_SPACING,
};
pub use geometry::{
    is_corner, parse_svg_loop, BoundaryPoint, Curve, CurveOnLoop, CurveShape, Domain,
    EmbeddedPoint, Face, Frame, Loop, NamedCurve, Regions, CORNER_ANGLE,
};
pub use merge::{
    is_mergeable_quad, merge_triangles, merge_triangles_in_metric, side_alignment_in_metric,
    QuadDominant, MAX_BOUNDARY_CORNER_ANGLE_DEG, MAX_QUAD_CORNER_ANGLE_DEG,
};
pub use packing::{
    arm_deviation_deg, face_cells, lattice_stats, pack, LatticeStats, Packing, PackingStats,
    WarmStart,
};
pub use polygon::{corner_sine, min_corner_sine};
pub use quality::{
    layer_report, report as quality_report, AlignmentBand, CurvedReport, LayerReport,
    QualityReport, Reference as QualityReference, ALIGNMENT_BANDS, AREA_TOL_REL, BOUNDARY_TOL_REL,
    CHORD_ALLOWANCE_FACTOR, CURVED_SCORING, SIZE_RANGE,
};
pub use smooth::{
    optimise_shape, smooth_along_cross, smooth_interior, smooth_mesh, CROSS_SWEEPS, CROSS_WEIGHT,
    SHAPE_FLOOR,
};
pub use split::{split_all_quad, split_all_quad_along};
pub use triangulate::{triangulate, triangulate_with_chains, Triangulation, NONE as NO_TWIN};
