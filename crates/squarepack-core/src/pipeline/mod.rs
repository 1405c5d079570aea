//! The whole chain, case → fields → cells → nodes → triangles → quads → report, with one
//! [`Params`]. Each step's output is kept in the result, for pictures and for warm starts.

use crate::case::Case;
use crate::elevate::{elevate_mesh, score, CurvedMesh};
use crate::error::{Error, Result};
use crate::fields::direction::fold_angle;
use crate::fields::{CrossField, Fields, SizeField};
use crate::geometry::{Domain, Frame};
use crate::layers;
use crate::merge::{merge_triangles_in_metric, QuadDominant};
use crate::mesh::{BoundaryPos, Mesh, Point};
use crate::packing::{pack, Packing, PackingStats, WarmStart};
use crate::params::{MeshKind, Params};
use crate::progress::Progress;
use crate::quality::{
    layer_report, report, CurvedReport, QualityReport, Reference, CURVED_SCORING,
};
use crate::smooth::smooth_mesh;
use crate::split::split_all_quad;
use crate::triangulate::{flip_to_metric, triangulate, Triangulation};
use std::time::Instant;

mod regions;

/// The domain and fields of a case, validated, with the element estimate checked. Both are in
/// the case's local frame; `domain.frame` carries points to the caller's coordinates, and the
/// `user_*` queries of [`Domain`] and [`Fields`] answer in them.
pub struct Prepared {
    /// The validated domain.
    pub domain: Domain,
    /// Size and direction fields on their grids.
    pub fields: Fields,
    /// The mesh kind in effect (`Params::mesh`, else the case's).
    pub kind: MeshKind,
}

/// Every stage of one run.
pub struct MeshResult {
    /// The case it meshed (a warm start compares the next case with it).
    pub case: Case,
    /// The mesh kind in effect.
    pub kind: MeshKind,
    /// The domain, in the local frame, as in [`Prepared`].
    pub domain: Domain,
    /// The size and direction fields.
    pub fields: Fields,
    /// The packed cells (steps 1–4): the nodes, in the caller's coordinates like `mesh` (what a
    /// warm start is given).
    pub packing: Packing,
    /// What the packing dynamics did.
    pub packing_stats: PackingStats,
    /// The constrained triangulation of the nodes (step 5).
    pub triangulation: Triangulation,
    /// The merged quads and leftover triangles (step 6).
    pub quad_dominant: QuadDominant,
    /// The mesh asked for (quad-dominant or all-quad).
    pub mesh: Mesh,
    /// At `Params::order` 2: `mesh` elevated to second order, in the caller's coordinates
    /// like `mesh` (its first nodes are `mesh`'s).
    pub curved: Option<CurvedMesh>,
    /// The quality of `mesh` (and, at order 2, of `curved` in its `curved` key).
    pub report: QualityReport,
    /// Seconds per stage, in pipeline order.
    pub timings: Vec<(&'static str, f64)>,
    /// For a case of several regions: which region each element is in, the named curves and
    /// the edges along them, each region's quality. `None` for a case of one face.
    pub regions: Option<RegionsOutput>,
}

/// What a mesh of several regions says beyond a mesh of one face.
#[derive(Clone, Debug)]
pub struct RegionsOutput {
    /// The regions' names, in case order.
    pub names: Vec<String>,
    /// The region of each element of the mesh (quads first, then triangles).
    pub element_region: Vec<u32>,
    /// The named curves, by name.
    pub curve_names: Vec<String>,
    /// Every mesh edge along a named curve (on the boundary, between two regions or embedded),
    /// with the curve's index.
    pub curve_edges: Vec<([u32; 2], u32)>,
    /// The quality of each region's elements against its own domain and fields.
    pub reports: Vec<QualityReport>,
    /// The loops of the boundary of all regions together: `outer`, `hole_1`, …
    pub loop_names: Vec<String>,
    /// The loop (index into `loop_names`) each named curve runs along, if it is on the outer
    /// boundary (interfaces and embedded curves are on none).
    pub curve_loop: Vec<Option<u32>>,
    /// The embedded points, by name.
    pub point_names: Vec<String>,
    /// The mesh node at each embedded point.
    pub point_nodes: Vec<u32>,
}

/// Where a warm start comes from.
#[derive(Clone, Copy)]
pub enum Warm<'a> {
    /// A previous run in memory: its face cells, with their sides and crosses, start the
    /// packing, and its domain and fields are reused where the new case leaves them unchanged.
    Result(&'a MeshResult),
    /// Only cells (a packing file, an array of centres).
    Cells(WarmStart<'a>),
}

impl<'a> Warm<'a> {
    fn previous(self) -> Option<&'a MeshResult> {
        match self {
            Warm::Result(r) => Some(r),
            Warm::Cells(_) => None,
        }
    }
}

/// Build the domain and fields and refuse a case that would pass `params.max_elements`.
pub fn prepare(case: &Case, params: &Params) -> Result<Prepared> {
    prepare_from(case, params, None)
}

/// [`prepare`], reusing a previous run's domain and fields where `case` has the same specs.
/// Errors start with the case's source (its file), as the errors of reading it do.
fn prepare_from(case: &Case, params: &Params, previous: Option<&MeshResult>) -> Result<Prepared> {
    params.validate()?;
    if let Some(spec) = &case.regions {
        return regions::prepare_regions(case, spec, params);
    }
    prepare_unlocated(case, params, previous).map_err(|e| case.locate(e))
}

fn prepare_unlocated(
    case: &Case,
    params: &Params,
    previous: Option<&MeshResult>,
) -> Result<Prepared> {
    let same_domain = previous.filter(|p| p.case.domain == case.domain);
    let domain = match same_domain {
        Some(p) => p.domain.clone(),
        None => Domain::build_in_frame(&case.domain)?,
    };
    let kind = params.mesh.unwrap_or(case.mesh);
    let factor = kind.spacing_factor();
    if let Some(spec) = &case.metric {
        if !case.boundary_layers.is_empty() {
            return Err(Error::input(
                "boundary_layers: a case with anisotropic sizes (a metric, or spacings along and across) takes no boundary layers for now",
            ));
        }
        let (metric, size, direction) =
            crate::fields::metric::build_in_frame(&domain, spec, &case.direction, factor)?;
        let fields = Fields {
            size,
            direction,
            metric: Some(metric),
        };
        return checked_estimate(fields, params).map(|fields| Prepared {
            domain,
            fields,
            kind,
        });
    }
    // The size grid's resolution follows the packing spacing, so a field is only the same when
    // its spec, the domain and the mesh kind are.
    let same_grids = same_domain.filter(|p| p.kind == kind);
    let size = match same_grids.filter(|p| p.case.size == case.size) {
        Some(p) => p.fields.size.clone(),
        None => SizeField::build_in_frame(&domain, &case.size, factor)?,
    };
    // The direction grid's follows the smallest size (of either kind).
    let direction = match same_domain
        .filter(|p| p.case.direction == case.direction && p.fields.size.min() == size.min())
    {
        Some(p) => p.fields.direction.clone(),
        None => CrossField::build_in_frame(&domain, &case.direction, size.min())?,
    };
    let fields = Fields {
        size,
        direction,
        metric: None,
    };
    checked_estimate(fields, params).map(|fields| Prepared {
        domain,
        fields,
        kind,
    })
}

/// `fields`, refused when they would pass `params.max_elements`.
fn checked_estimate(fields: Fields, params: &Params) -> Result<Fields> {
    let estimate = fields.size.estimated_elements();
    if estimate > params.max_elements {
        return Err(Error::input(format!(
            "size field: about {estimate:.3e} elements estimated, over the limit of {:.3e}; use a larger size or raise the limit (--max-elements)",
            params.max_elements
        )));
    }
    Ok(fields)
}

/// Run the pipeline; a mesh that fails the validity check is an error, never a result.
pub fn generate(case: &Case, params: &Params, progress: &dyn Progress) -> Result<MeshResult> {
    generate_from(case, params, None, progress)
}

/// [`generate`], starting the packing from the face cells of a previous run (warm remeshing).
pub fn generate_from(
    case: &Case,
    params: &Params,
    warm_start: Option<Warm>,
    progress: &dyn Progress,
) -> Result<MeshResult> {
    let result = generate_unchecked(case, params, warm_start, progress)?;
    if !result.report.valid {
        return Err(Error::mesh(format!(
            "the {} mesh failed the validity check: {}",
            result.kind.name(),
            result.report.problems.join("; ")
        )));
    }
    Ok(result)
}

/// The pipeline without the final verdict (for diagnosing a bad mesh), from an optional warm
/// start (the face cells of a previous packing).
pub fn generate_unchecked(
    case: &Case,
    params: &Params,
    warm_start: Option<Warm>,
    progress: &dyn Progress,
) -> Result<MeshResult> {
    params.validate()?;
    if let Some(spec) = &case.regions {
        if warm_start.is_some() {
            return Err(Error::input(
                "warm remeshing of a case of several regions is not supported; mesh it afresh",
            ));
        }
        return regions::generate_regions(case, spec, params, progress);
    }
    let mut timings = Vec::new();
    let mut lap = stage_clock(progress);
    progress.stage("fields");
    let previous = warm_start.and_then(Warm::previous);
    let Prepared {
        domain,
        fields,
        kind,
    } = prepare_from(case, params, previous)?;
    let plan = layers::plan(case, &domain, &fields).map_err(|e| case.locate(e))?;
    if case.metric.is_some() && warm_start.is_some() {
        return Err(Error::input(
            "warm remeshing of a case with anisotropic sizes is not supported; mesh it afresh",
        ));
    }
    if plan.is_some() && warm_start.is_some() {
        return Err(Error::input(
            "warm remeshing of a case with boundary layers is not supported; mesh it afresh",
        ));
    }
    // With layers, the pipeline meshes the domain less them and stands the rows on it last.
    let meshed = plan.as_ref().map_or(&domain, |p| &p.inner);
    lap("fields", &mut timings)?;
    let frame = domain.frame;
    let face_cells = previous.map(|p| {
        let packing = &p.packing;
        crate::packing::warm::face_cells(&packing.points, &packing.side, &packing.angle, |i| {
            packing.boundary[i].is_some()
        })
    });
    // Warm cells come in the caller's coordinates (a previous result's packing is kept in
    // them too); the packing runs in the local frame.
    let face_cells = match (warm_start, face_cells) {
        (Some(Warm::Cells(w)), _) => Some(local_cells(&frame, w)),
        (_, Some((cells, sides, angles))) => Some(local_cells(
            &frame,
            WarmStart {
                cells: &cells,
                sides: Some(&sides),
                angles: Some(&angles),
            },
        )),
        _ => None,
    };
    let cells = match (warm_start, &face_cells) {
        (Some(Warm::Cells(w)), Some((cells, sides, angles))) => Some(WarmStart {
            cells,
            sides: w.sides.and(Some(sides.as_slice())),
            angles: w.angles.and(Some(angles.as_slice())),
        }),
        (_, Some((cells, sides, angles))) => Some(WarmStart {
            cells,
            sides: Some(sides),
            angles: Some(angles),
        }),
        _ => None,
    };

    progress.stage("packing");
    let (packing, packing_stats) = pack(
        meshed,
        &fields,
        kind.spacing_factor(),
        &params.packing,
        params.seed,
        cells,
        progress,
    )
    .map_err(|e| frame.user_error(e))?;
    lap("packing", &mut timings)?;

    progress.stage("triangulate");
    let mut triangulation =
        triangulate(&packing.points, &packing.loops).map_err(|e| frame.user_error(e))?;
    if let Some(metric) = &fields.metric {
        flip_to_metric(&packing.points, &mut triangulation, &|p| metric.at(p));
    }
    lap("triangulate", &mut timings)?;

    progress.stage("merge");
    let angle = |p: Point| fields.angle_at(p);
    let metric_at = fields.metric.as_ref().map(|m| move |p: Point| m.at(p));
    let quad_dominant = merge_triangles_in_metric(
        &packing.points,
        &triangulation,
        &angle,
        metric_at
            .as_ref()
            .map(|m| m as &(dyn Fn(Point) -> crate::fields::Tensor + Sync)),
        params.merge.resolve(kind),
    );
    lap("merge", &mut timings)?;

    let mut mesh = match kind {
        MeshKind::QuadDominant => Mesh {
            points: packing.points.clone(),
            quads: quad_dominant.quads.clone(),
            triangles: quad_dominant.triangles.clone(),
            boundary: packing.boundary.clone(),
        },
        MeshKind::AllQuad => {
            progress.stage("split");
            let midpoint = |a, b| {
                let m = meshed.midpoint(a, b);
                (meshed.point_at(m), m)
            };
            split_all_quad(
                &packing.points,
                &packing.boundary,
                &quad_dominant,
                &midpoint,
            )
        }
    };
    lap("split", &mut timings)?;
    mesh.renumber_spatially();
    lap("renumber", &mut timings)?;
    if params.smoothing_iterations > 0 {
        progress.stage("smooth");
        smooth_mesh(
            &mut mesh,
            params.smoothing_iterations,
            params.cross_sweeps,
            &angle,
            params.shape_sweeps,
        );
    }
    lap("smooth", &mut timings)?;
    let elements_outside = (mesh.quads.len(), mesh.triangles.len());
    let layer_columns = match &plan {
        Some(plan) => {
            progress.stage("layers");
            let columns =
                layers::attach(&mut mesh, &domain, plan).map_err(|e| frame.user_error(e))?;
            lap("layers", &mut timings)?;
            columns
        }
        None => Vec::new(),
    };

    let mut curved = None;
    if params.order == 2 {
        progress.stage("elevate");
        // A boundary edge's mid-edge node goes where the split puts a boundary midpoint.
        let on_curve = |a: u32, b: u32, boundary_edge: bool| {
            let pa = mesh.boundary[a as usize]?;
            let pb = mesh.boundary[b as usize]?;
            (boundary_edge && pa.loop_id == pb.loop_id).then(|| {
                let m = domain.midpoint(pa, pb);
                (domain.point_at(m), m)
            })
        };
        curved = Some(elevate_mesh(&mesh, params.serendipity, &on_curve));
        lap("elevate", &mut timings)?;
    }

    progress.stage("quality");
    let mut report = local_quality(&mesh, &domain, &fields);
    if plan.is_some() {
        measure_outside_layers(&mut report, &mesh, elements_outside, &domain, &fields);
    }
    if let Some(c) = &curved {
        add_curved_report(&mut report, c);
    }
    let mut report = user_report(&frame, report);
    let mesh = user_mesh(&domain, mesh);
    report.boundary_layers = layer_columns
        .iter()
        .map(|c| layer_report(&mesh.points, c))
        .collect();
    lap("quality", &mut timings)?;
    let curved = curved.map(|c| user_curved(&domain, c));
    let packing = user_packing(meshed, packing);
    Ok(MeshResult {
        case: case.clone(),
        kind,
        domain,
        fields,
        packing,
        packing_stats,
        triangulation,
        quad_dominant,
        mesh,
        curved,
        report,
        timings,
        regions: None,
    })
}

/// The `curved` key of a report: the second-order mesh's score; an element it folds makes the
/// mesh invalid, with a problem saying how many.
pub(crate) fn add_curved_report(report: &mut QualityReport, c: &CurvedMesh) {
    let s = score(c);
    if s.inverted > 0 {
        report.valid = false;
        report.problems.push(format!(
            "{} second-order elements have det J <= 0 at a node or Gauss point",
            s.inverted
        ));
    }
    report.curved = Some(CurvedReport {
        order: 2,
        quad_type: c.quad_type().to_string(),
        scoring: CURVED_SCORING.to_string(),
        nodes: c.points.len(),
        curved_edges: c.curved_edges,
        curved_elements: s.curved_elements,
        straightened_edges: c.straightened.len(),
        inverted: s.inverted,
        scaled_jacobian_min: s.scaled_jacobian_min,
        det_min_rel: s.det_min_rel,
    });
}

/// The end of each stage: `lap(name, timings)` records its time, and a cancellation asked for
/// meanwhile (Ctrl-C, a progress hook returning false) stops the run before the next one.
fn stage_clock(
    progress: &dyn Progress,
) -> impl FnMut(&'static str, &mut Vec<(&'static str, f64)>) -> Result<()> + '_ {
    let mut clock = Instant::now();
    move |name, timings| {
        timings.push((name, clock.elapsed().as_secs_f64()));
        clock = Instant::now();
        if progress.cancelled() {
            Err(Error::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// The quality report of any mesh (in the caller's coordinates) against a case's domain and
/// fields: measured in the domain's frame, reported in the caller's units.
pub fn quality_of(mesh: &Mesh, domain: &Domain, fields: &Fields) -> QualityReport {
    let frame = domain.frame;
    if frame.is_identity() {
        return local_quality(mesh, domain, fields);
    }
    let local = Mesh {
        points: mesh.points.iter().map(|&p| frame.to_local(p)).collect(),
        ..mesh.clone()
    };
    user_report(&frame, local_quality(&local, domain, fields))
}

/// The measures the isotropic size and the cross direct (ε, alignment, size ratios) of the
/// elements outside the boundary layers, the first `outside` quads and triangles of `mesh`:
/// the layers' rows are thin by design, and their own report says how they came out.
fn measure_outside_layers(
    report: &mut QualityReport,
    mesh: &Mesh,
    outside: (usize, usize),
    domain: &Domain,
    fields: &Fields,
) {
    let rest = Mesh {
        points: mesh.points.clone(),
        quads: mesh.quads[..outside.0].to_vec(),
        triangles: mesh.triangles[..outside.1].to_vec(),
        boundary: mesh.boundary.clone(),
    };
    let r = local_quality(&rest, domain, fields);
    report.eps_t = r.eps_t;
    report.eps_t_corners = r.eps_t_corners;
    report.eps_g = r.eps_g;
    report.alignment_mean_deg = r.alignment_mean_deg;
    report.alignment_p95_deg = r.alignment_p95_deg;
    report.alignment_max_deg = r.alignment_max_deg;
    report.alignment_bands = r.alignment_bands;
    report.lambda = r.lambda;
    report.size_ratio_median = r.size_ratio_median;
    report.size_ratio_p5 = r.size_ratio_p5;
    report.size_ratio_p95 = r.size_ratio_p95;
    report.size_ratio_in_range = r.size_ratio_in_range;
}

/// The quality report of a mesh in the domain's own coordinates.
fn local_quality(mesh: &Mesh, domain: &Domain, fields: &Fields) -> QualityReport {
    let angle = |p: Point| fields.angle_at(p);
    let size = |p: Point| fields.size_at(p);
    let metric = fields.metric.as_ref().map(|m| move |p: Point| m.at(p));
    let distance = |p: Point| domain.distance_to_boundary(p);
    let distance_near = |p: Point, r: f64| domain.distance_to_boundary_near(p, r);
    let (lo, hi) = domain.bbox();
    let reference = Reference {
        cross_angle: &angle,
        size: &size,
        metric: metric
            .as_ref()
            .map(|m| m as &(dyn Fn(Point) -> crate::fields::Tensor + Sync)),
        boundary_distance: &distance,
        boundary_distance_near: Some(&distance_near),
        area: domain.area(),
        holes: domain.loops.len() - 1,
        scale: (hi[0] - lo[0]).hypot(hi[1] - lo[1]),
    };
    report(&mesh.points, &mesh.quads, &mesh.triangles, &reference)
}
/// Warm cells of the caller's in the local frame: positions by T⁻¹, sides / k, angles − φ.
fn local_cells(frame: &Frame, w: WarmStart) -> (Vec<Point>, Vec<f64>, Vec<f64>) {
    let cells = w.cells.iter().map(|&p| frame.to_local(p)).collect();
    let sides = w.sides.map_or_else(Vec::new, |s| {
        s.iter().map(|&d| frame.length_to_local(d)).collect()
    });
    let angles = w.angles.map_or_else(Vec::new, |a| {
        a.iter().map(|&t| fold_angle(t - frame.angle)).collect()
    });
    (cells, sides, angles)
}

/// Nodes into the caller's coordinates: those with a boundary position onto the caller's
/// curves, the others by T; arc lengths × k.
fn to_user(domain: &Domain, points: &mut [Point], boundary: &mut [Option<BoundaryPos>]) {
    let frame = domain.frame;
    if frame.is_identity() {
        return;
    }
    for (p, b) in points.iter_mut().zip(boundary) {
        *p = domain.user_point(*p, *b);
        if let Some(b) = b {
            b.s = frame.length_to_user(b.s);
        }
    }
}

/// The mesh in the caller's coordinates ([`to_user`]).
fn user_mesh(domain: &Domain, mut mesh: Mesh) -> Mesh {
    to_user(domain, &mut mesh.points, &mut mesh.boundary);
    mesh
}

/// The second-order mesh in the caller's coordinates, as [`user_mesh`] carries a mesh.
fn user_curved(domain: &Domain, mut c: CurvedMesh) -> CurvedMesh {
    to_user(domain, &mut c.points, &mut c.boundary);
    c
}

/// The packing in the caller's coordinates: centres as [`user_mesh`] carries nodes, sides and
/// arc lengths × k, angles + φ.
fn user_packing(domain: &Domain, mut packing: Packing) -> Packing {
    let frame = domain.frame;
    if frame.is_identity() {
        return packing;
    }
    for (p, b) in packing.points.iter_mut().zip(&packing.boundary) {
        *p = domain.user_point(*p, *b);
    }
    for d in &mut packing.side {
        *d = frame.length_to_user(*d);
    }
    for a in &mut packing.angle {
        *a = fold_angle(frame.angle_to_user(*a));
    }
    for b in packing.boundary.iter_mut().flatten() {
        b.s = frame.length_to_user(b.s);
    }
    packing
}

/// A report measured in the local frame, in the caller's units: its measures are ratios and
/// angles, except the boundary distance (a length) and the area; its problems name points.
fn user_report(frame: &Frame, mut report: QualityReport) -> QualityReport {
    if frame.is_identity() {
        return report;
    }
    report.boundary_distance_max = frame.length_to_user(report.boundary_distance_max);
    report.area *= frame.scale * frame.scale;
    for p in &mut report.problems {
        *p = frame.user_message(p);
    }
    report
}
