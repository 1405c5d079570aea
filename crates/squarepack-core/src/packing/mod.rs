//! Steps 1–4: square cells on the vertices, packed along the boundary curves, then packed in
//! the face by proximity-based dynamics; the nodes are the cell centres.

use crate::mesh::{BoundaryPos, Point};

/// The packed cells: node positions, and for boundary nodes where they sit.
#[derive(Clone, Debug, Default)]
pub struct Packing {
    /// Node positions (cell centres): boundary nodes first, loop by loop, then face nodes.
    pub points: Vec<Point>,
    /// Side of each cell (the packing spacing s at its centre).
    pub side: Vec<f64>,
    /// Angle of each cell's cross (radians).
    pub angle: Vec<f64>,
    /// `Some` for boundary nodes (fixed), `None` for face nodes.
    pub boundary: Vec<Option<BoundaryPos>>,
    /// Node indices around each domain loop, in loop order.
    pub loops: Vec<Vec<u32>>,
}

pub mod boundary;
mod chords;
pub mod face;
pub mod force;
mod levels;
pub mod metrics;
pub mod neighbours;
pub mod seed;
pub mod warm;

pub use boundary::{
    crossing_cosine, pack_boundary_cells, pack_curve_positions, rectangle_extent, BoundaryCells,
};
pub use face::{relax_face_cells, Fieldview, PackingStats};
pub use metrics::{arm_deviation_deg, lattice_stats, LatticeStats};
pub use seed::{seed_lattice, seed_quadtree};
pub use warm::{face_cells, WarmStart};

use crate::error::Result;
use crate::fields::Fields;
use crate::geometry::Domain;
use crate::params::{PackingParams, Seeding};
use crate::progress::Progress;

/// Steps 1–4: pack cells at `spacing_factor`·d (2 for all-quad output, 1 for quad-dominant) and
/// return their centres as nodes, boundary nodes first, loop by loop. A face node left outside
/// the polygon of boundary chords (where the boundary bulges) is dropped, so every node can be
/// kept by the constrained triangulation.
///
/// `warm_start`: face cells of a previous packing (paper §4.3: after a small change of the
/// domain, d or v, a few iterations from the previous cells replace a packing from scratch);
/// see `packing/warm.rs`. The boundary is always packed anew.
pub fn pack(
    domain: &Domain,
    fields: &Fields,
    spacing_factor: f64,
    params: &PackingParams,
    seed: u64,
    warm_start: Option<WarmStart>,
    progress: &dyn Progress,
) -> Result<(Packing, PackingStats)> {
    let boundary = pack_boundary(domain, fields, spacing_factor)?;
    pack_face(
        domain,
        fields,
        spacing_factor,
        params,
        seed,
        warm_start,
        progress,
        boundary,
    )
}

/// Step 2 of [`pack`]: the boundary cells at `spacing_factor`·d.
fn pack_boundary(domain: &Domain, fields: &Fields, spacing_factor: f64) -> Result<BoundaryCells> {
    let spacing = |p: Point| spacing_factor * fields.size_at(p);
    let angle = |p: Point| fields.angle_at(p);
    let boundary = match packing_metric(fields, spacing_factor) {
        None => pack_boundary_cells(domain, &|p, t| spacing(p) / crossing_cosine(t, angle(p)))?,
        Some(metric) => pack_boundary_cells(domain, &|p, t| {
            let (m, a) = (metric(p), angle(p));
            let (s, c) = a.sin_cos();
            let sides = [
                crate::fields::metric::spacing_along(m, [c, s]),
                crate::fields::metric::spacing_along(m, [-s, c]),
            ];
            rectangle_extent(t, a, sides)
        })?,
    };
    Ok(boundary)
}

/// Steps 3–4 of [`pack`] against boundary cells given by the caller (the cells a region shares
/// with its neighbours along their common curves, packed once for both).
#[allow(clippy::too_many_arguments)]
pub fn pack_face(
    domain: &Domain,
    fields: &Fields,
    spacing_factor: f64,
    params: &PackingParams,
    seed: u64,
    warm_start: Option<WarmStart>,
    progress: &dyn Progress,
    boundary: BoundaryCells,
) -> Result<(Packing, PackingStats)> {
    pack_face_above(
        domain,
        fields,
        spacing_factor,
        params,
        seed,
        warm_start,
        progress,
        boundary,
        levels::MULTILEVEL_MIN_CELLS,
    )
}

/// [`pack_face`], from a coarser packing when the face holds more than `refine_above` cells
/// in a turning cross (`packing/levels.rs`).
#[allow(clippy::too_many_arguments)]
fn pack_face_above(
    domain: &Domain,
    fields: &Fields,
    spacing_factor: f64,
    params: &PackingParams,
    seed: u64,
    warm_start: Option<WarmStart>,
    progress: &dyn Progress,
    boundary: BoundaryCells,
    refine_above: f64,
) -> Result<(Packing, PackingStats)> {
    let spacing = |p: Point| spacing_factor * fields.size_at(p);
    let angle = |p: Point| fields.angle_at(p);
    let metric = packing_metric(fields, spacing_factor);
    let view = Fieldview {
        spacing: &spacing,
        angle: &angle,
        metric: metric
            .as_ref()
            .map(|m| m as &(dyn Fn(Point) -> crate::fields::Tensor + Sync)),
    };
    let seeding_started = std::time::Instant::now();
    let mut coarse_levels = 0;
    let (initial, start) = match (warm_start, params.seeding) {
        (Some(previous), _) => (
            warm::warm_population(
                domain,
                &view,
                &boundary.points,
                previous,
                &face::force_model(params),
                seed,
            ),
            face::Start::Warm,
        ),
        (None, Seeding::Lattice)
            if levels::refine_from_coarse(
                domain,
                &view,
                fields.size.estimated_elements() / (spacing_factor * spacing_factor),
                refine_above,
            ) =>
        {
            let factor = levels::COARSENING * spacing_factor;
            let (coarse, coarse_stats) = pack_face_above(
                domain,
                fields,
                factor,
                params,
                seed,
                None,
                &levels::Quiet(progress),
                pack_boundary(domain, fields, factor)?,
                levels::COARSEST_CELLS,
            )?;
            coarse_levels = coarse_stats.coarse_levels + 1;
            let cells: Vec<Point> = (0..coarse.points.len())
                .filter(|&i| coarse.boundary[i].is_none())
                .map(|i| coarse.points[i])
                .collect();
            let model = face::force_model(params);
            let seeded = seed::seed_refined(domain, &view, &boundary.points, &cells, &model, seed);
            (seeded, face::Start::Refined)
        }
        (None, Seeding::Lattice) => (
            seed_lattice(
                domain,
                &view,
                &boundary.points,
                &face::force_model(params),
                seed,
            ),
            face::Start::Fresh,
        ),
        (None, Seeding::Quadtree) => (seed_quadtree(domain, &view, seed), face::Start::Fresh),
    };
    let seconds_seeding = seeding_started.elapsed().as_secs_f64();
    let (free, mut stats) = relax_face_cells(
        domain,
        &view,
        &boundary.points,
        initial,
        params,
        start,
        progress,
    )?;
    stats.seconds_seeding = seconds_seeding;
    stats.coarse_levels = coarse_levels;
    let mut packing = Packing {
        loops: boundary.loops,
        ..Default::default()
    };
    for (p, pos) in boundary.points.iter().zip(&boundary.pos) {
        packing.points.push(*p);
        packing.boundary.push(Some(*pos));
    }
    for p in free {
        packing.points.push(p);
        packing.boundary.push(None);
    }
    packing.side = packing.points.iter().map(|&p| spacing(p)).collect();
    packing.angle = packing.points.iter().map(|&p| angle(p)).collect();
    chords::drop_nodes_outside_chords(&mut packing, domain);
    Ok((packing, stats))
}

/// The metric the cells are packed at, the mesh's over `spacing_factor`² (sides × the factor),
/// or `None` for square cells.
fn packing_metric(
    fields: &Fields,
    spacing_factor: f64,
) -> Option<impl Fn(Point) -> crate::fields::Tensor + Sync + '_> {
    let k = 1.0 / (spacing_factor * spacing_factor);
    fields.metric.as_ref().map(move |m| {
        move |p: Point| {
            let t = m.at(p);
            [k * t[0], k * t[1], k * t[2]]
        }
    })
}
