//! The chain for a case of several regions. The curves the regions share are packed once, so
//! that both sides get the same boundary nodes; each region is then packed, triangulated and
//! merged with its own fields against those nodes; the quad-dominant pieces are joined into one
//! mesh, split (midpoints of every curve's edges on the curve, shared by the regions on its two
//! sides) and smoothed as one, and measured as a whole and region by region.

use super::{add_curved_report, user_report, MeshResult, RegionsOutput};
use crate::case::{Case, RegionsSpec};
use crate::case::{DirectionSpec, SizeSpec};
use crate::elevate::elevate_mesh;
use crate::error::{Error, Result};
use crate::fields::{caller_grid, sample_by_caller, CrossField, Fields, SizeField};
use crate::geometry::{Loop, NamedCurve, Regions};
use crate::grid::GridValues;
use crate::merge::{merge_triangles, QuadDominant};
use crate::mesh::{BoundaryPos, Mesh, Point};
use crate::packing::{
    crossing_cosine, pack_curve_positions, pack_face, BoundaryCells, Packing, PackingStats,
};
use crate::params::{MeshKind, Params};
use crate::progress::Progress;
use crate::quality::{report, QualityReport, Reference};
use crate::smooth::smooth_mesh;
use crate::split::split_all_quad_along;
use crate::triangulate::{triangulate_with_chains, Triangulation, NONE};
use crate::vec2::dist;
use std::collections::HashMap;

/// A node this close to an open curve's end (as a fraction of its length) is at the end: the
/// frame rounds lengths by far less, and no two nodes are this close.
const END_REL: f64 = 1e-7;
/// Curve ends closer than this (relative to the union's diagonal) are one vertex.
const VERTEX_REL: f64 = 1e-9;

/// A mesh node on a named curve: which curve, and its arc length along it as written.
#[derive(Clone, Copy)]
struct OnCurve {
    curve: u32,
    u: f64,
}

/// One region's packing, and how its nodes are numbered among all.
struct PackedFace {
    packing: Packing,
    stats: PackingStats,
    /// The id among all nodes of each of the region's nodes.
    global: Vec<u32>,
    /// Its embedded curves, as chains of its own node ids.
    chains: Vec<Vec<u32>>,
}

/// The nodes along every named curve, shared by the regions on its sides.
struct CurveNodes {
    points: Vec<Point>,
    at: Vec<OnCurve>,
    /// Per curve: its nodes in order along it (for an open curve, both ends included).
    chains: Vec<Vec<u32>>,
}

pub(super) fn generate_regions(
    case: &Case,
    spec: &RegionsSpec,
    params: &Params,
    progress: &dyn Progress,
) -> Result<MeshResult> {
    let mut timings = Vec::new();
    let mut lap = super::stage_clock(progress);
    progress.stage("fields");
    let regions = Regions::build(spec, &case.domain).map_err(|e| case.locate(e))?;
    let kind = params.mesh.unwrap_or(case.mesh);
    let factor = kind.spacing_factor();
    let fields = face_fields(case, spec, &regions, factor, params).map_err(|e| case.locate(e))?;
    let union_fields = union_fields(&regions, &fields, factor)?;
    lap("fields", &mut timings)?;

    progress.stage("packing");
    let nodes = pack_curves(&regions, &fields, factor)?;
    let mut points = nodes.points.clone();
    let mut boundary: Vec<Option<BoundaryPos>> = nodes
        .at
        .iter()
        .map(|a| {
            Some(BoundaryPos {
                loop_id: a.curve,
                s: a.u,
            })
        })
        .collect();
    // Each region packed against the curve nodes; its own nodes follow them, region by region.
    let mut packed = Vec::with_capacity(regions.faces.len());
    for (f, face) in regions.faces.iter().enumerate() {
        let label = format!("region '{}'", face.name);
        let (cells, mut global, chains) =
            face_boundary(&regions, f, &nodes).map_err(|e| e.context(&label))?;
        let (p, s) = pack_face(
            &face.domain,
            &fields[f],
            factor,
            &params.packing,
            params.seed,
            None,
            progress,
            cells,
        )
        .map_err(|e| regions.union.frame.user_error(e.context(&label)))?;
        for q in &p.points[global.len()..] {
            global.push(points.len() as u32);
            points.push(*q);
            boundary.push(None);
        }
        packed.push(PackedFace {
            packing: p,
            stats: s,
            global,
            chains,
        });
    }
    let mut packing = joined_packing(&packed, &boundary);
    let packing_stats = combined_stats(packed.iter().map(|x| &x.stats));
    lap("packing", &mut timings)?;

    progress.stage("triangulate");
    let mut triangulations = Vec::with_capacity(packed.len());
    for (f, face) in packed.iter().enumerate() {
        let label = format!("region '{}'", regions.faces[f].name);
        triangulations.push(
            triangulate_with_chains(&face.packing.points, &face.packing.loops, &face.chains)
                .map_err(|e| regions.union.frame.user_error(e.context(&label)))?,
        );
    }
    let mut triangulation = Triangulation::default();
    for (tri, face) in triangulations.iter().zip(&packed) {
        let offset = 3 * triangulation.triangles.len() as u32;
        triangulation.triangles.extend(
            tri.triangles
                .iter()
                .map(|t| t.map(|v| face.global[v as usize])),
        );
        triangulation
            .halfedges
            .extend(
                tri.halfedges
                    .iter()
                    .map(|&h| if h == NONE { NONE } else { h + offset }),
            );
    }
    lap("triangulate", &mut timings)?;

    progress.stage("merge");
    let mut quads: Vec<([u32; 4], u32)> = Vec::new();
    let mut triangles: Vec<([u32; 3], u32)> = Vec::new();
    for (f, (tri, face)) in triangulations.iter().zip(&packed).enumerate() {
        let angle = |q: Point| fields[f].angle_at(q);
        // The merge never joins two triangles across an embedded curve: it sees its
        // segments as boundary.
        let qd = merge_triangles(
            &face.packing.points,
            &cut_along(tri, &face.chains),
            &angle,
            params.merge.resolve(kind),
        );
        let g = |v: u32| face.global[v as usize];
        quads.extend(qd.quads.iter().map(|q| (q.map(g), f as u32)));
        triangles.extend(qd.triangles.iter().map(|t| (t.map(g), f as u32)));
    }
    let quad_dominant = QuadDominant {
        quads: quads.iter().map(|q| q.0).collect(),
        triangles: triangles.iter().map(|t| t.0).collect(),
    };
    let qd_region: Vec<u32> = quads
        .iter()
        .map(|q| q.1)
        .chain(triangles.iter().map(|t| t.1))
        .collect();
    lap("merge", &mut timings)?;

    let segments = curve_segments(&regions, &nodes);
    let (mut mesh, element_region) = match kind {
        MeshKind::QuadDominant => (
            Mesh {
                points: points.clone(),
                quads: quad_dominant.quads.clone(),
                triangles: quad_dominant.triangles.clone(),
                boundary: boundary.clone(),
            },
            qd_region.clone(),
        ),
        MeshKind::AllQuad => {
            progress.stage("split");
            let on_curve = |a: u32, b: u32, _boundary_edge: bool| {
                let &(c, ua, ub) = segments.get(&edge_key(a, b))?;
                let curve = &regions.curves[c as usize];
                let u = curve_midpoint(curve, ua, ub);
                Some((curve_point(curve, u), BoundaryPos { loop_id: c, s: u }))
            };
            let mesh = split_all_quad_along(&points, &boundary, &quad_dominant, &on_curve);
            let per_element = quad_dominant
                .quads
                .iter()
                .map(|_| 4)
                .chain(quad_dominant.triangles.iter().map(|_| 3));
            let region = qd_region
                .iter()
                .zip(per_element)
                .flat_map(|(&r, n)| std::iter::repeat_n(r, n))
                .collect();
            (mesh, region)
        }
    };
    lap("split", &mut timings)?;
    if params.smoothing_iterations > 0 {
        progress.stage("smooth");
        // A free node lies inside one region (the curves' nodes are fixed): its cross.
        let angle = |p: Point| fields[face_at(&regions, p)].angle_at(p);
        smooth_mesh(
            &mut mesh,
            params.smoothing_iterations,
            params.cross_sweeps,
            &angle,
            params.shape_sweeps,
        );
    }
    lap("smooth", &mut timings)?;

    let runs = curve_runs(&mesh, &regions, &nodes);
    let mut curved = None;
    if params.order == 2 {
        progress.stage("elevate");
        // Every mesh edge along a named curve (boundary, interface, embedded) gets its mid-edge
        // node on the curve, halfway along it, as the split's midpoints.
        let along: HashMap<u64, (u32, u32, f64, f64)> = runs
            .iter()
            .map(|&([a, b], c, ua, ub)| (edge_key(a, b), (c, a, ua, ub)))
            .collect();
        let on_curve = |a: u32, b: u32, _boundary_edge: bool| {
            let &(c, first, ua, ub) = along.get(&edge_key(a, b))?;
            let (ua, ub) = if first == a { (ua, ub) } else { (ub, ua) };
            let curve = &regions.curves[c as usize];
            let u = curve_midpoint(curve, ua, ub);
            Some((curve_point(curve, u), BoundaryPos { loop_id: c, s: u }))
        };
        curved = Some(elevate_mesh(&mesh, params.serendipity, &on_curve));
        lap("elevate", &mut timings)?;
    }

    progress.stage("quality");
    let frame = regions.union.frame;
    let face_of = |p: Point| face_at(&regions, p);
    let angle = |p: Point| fields[face_of(p)].angle_at(p);
    let size = |p: Point| fields[face_of(p)].size_at(p);
    let mut whole = measure(&mesh, &regions.union, &angle, &size, None);
    if let Some(c) = &curved {
        add_curved_report(&mut whole, c);
    }
    let report = user_report(&frame, whole);
    let reports = (0..regions.faces.len())
        .map(|f| {
            let d = &regions.faces[f].domain;
            let angle = |p: Point| fields[f].angle_at(p);
            let size = |p: Point| fields[f].size_at(p);
            user_report(
                &frame,
                measure(&mesh, d, &angle, &size, Some((&element_region, f as u32))),
            )
        })
        .collect();
    lap("quality", &mut timings)?;

    let curve_edges = runs.iter().map(|&(e, c, _, _)| (e, c)).collect();
    // Into the caller's coordinates: every node by the frame (boundary nodes then lie on the
    // caller's curves to the frame's quantum, 2^-32 of the part's size), arc lengths × k.
    for p in mesh.points.iter_mut().chain(packing.points.iter_mut()) {
        *p = frame.to_user(*p);
    }
    for b in mesh
        .boundary
        .iter_mut()
        .chain(packing.boundary.iter_mut())
        .flatten()
    {
        b.s = frame.length_to_user(b.s);
    }
    onto_written_curves(spec, &regions, &mut mesh.points, &mesh.boundary);
    onto_written_curves(spec, &regions, &mut packing.points, &packing.boundary);
    if let Some(c) = &mut curved {
        for p in &mut c.points {
            *p = frame.to_user(*p);
        }
        for b in c.boundary.iter_mut().flatten() {
            b.s = frame.length_to_user(b.s);
        }
        onto_written_curves(spec, &regions, &mut c.points, &c.boundary);
    }
    for d in &mut packing.side {
        *d = frame.length_to_user(*d);
    }
    for a in &mut packing.angle {
        *a = crate::fields::direction::fold_angle(frame.angle_to_user(*a));
    }
    Ok(MeshResult {
        case: case.clone(),
        kind,
        domain: regions.union.clone(),
        fields: union_fields,
        packing,
        packing_stats,
        triangulation,
        quad_dominant,
        mesh,
        curved,
        report,
        timings,
        regions: Some(RegionsOutput {
            names: regions.faces.iter().map(|f| f.name.clone()).collect(),
            element_region,
            curve_names: regions.curves.iter().map(|c| c.name.clone()).collect(),
            curve_edges,
            reports,
            loop_names: regions.union.loops.iter().map(|l| l.name.clone()).collect(),
            curve_loop: regions
                .curves
                .iter()
                .map(|c| c.union.map(|at| at.loop_id))
                .collect(),
            point_names: regions.points.iter().map(|p| p.name.clone()).collect(),
            point_nodes: (0..regions.points.len())
                .map(|k| (nodes.points.len() - regions.points.len() + k) as u32)
                .collect(),
        }),
    })
}

/// The union of a case's regions and their fields sampled onto it, for `prepare`: what the
/// field pictures, the estimate and the quality of a given mesh are measured against.
pub(super) fn prepare_regions(
    case: &Case,
    spec: &RegionsSpec,
    params: &Params,
) -> Result<super::Prepared> {
    let regions = Regions::build(spec, &case.domain).map_err(|e| case.locate(e))?;
    let kind = params.mesh.unwrap_or(case.mesh);
    let factor = kind.spacing_factor();
    let fields = face_fields(case, spec, &regions, factor, params).map_err(|e| case.locate(e))?;
    let fields = union_fields(&regions, &fields, factor)?;
    Ok(super::Prepared {
        domain: regions.union,
        fields,
        kind,
    })
}

/// The regions' packings as one, over all nodes: each node's cell from the region that packed
/// it (a curve node's from the first region beside it).
fn joined_packing(packed: &[PackedFace], boundary: &[Option<BoundaryPos>]) -> Packing {
    let n = boundary.len();
    let mut out = Packing {
        points: vec![[f64::NAN; 2]; n],
        side: vec![f64::NAN; n],
        angle: vec![f64::NAN; n],
        boundary: boundary.to_vec(),
        loops: Vec::new(),
    };
    for face in packed.iter().rev() {
        let p = &face.packing;
        for (i, &g) in face.global.iter().enumerate() {
            out.points[g as usize] = p.points[i];
            out.side[g as usize] = p.side[i];
            out.angle[g as usize] = p.angle[i];
        }
    }
    for face in packed {
        let global = &face.global;
        out.loops.extend(
            face.packing
                .loops
                .iter()
                .map(|l| l.iter().map(|&v| global[v as usize]).collect()),
        );
    }
    out
}

/// The regions' packing statistics as one: counts and seconds added up (coarse levels: the
/// most any region had), the story (iterations,
/// converged or stagnated, the residual and its history) the longest packing's.
fn combined_stats<'a>(stats: impl Iterator<Item = &'a PackingStats>) -> PackingStats {
    let mut acc: Option<PackingStats> = None;
    for s in stats {
        let Some(a) = acc.as_mut() else {
            acc = Some(s.clone());
            continue;
        };
        a.initial_cells += s.initial_cells;
        a.final_cells += s.final_cells;
        a.boundary_cells += s.boundary_cells;
        a.inserted += s.inserted;
        a.deleted += s.deleted;
        a.population_rounds += s.population_rounds;
        a.cell_steps += s.cell_steps;
        a.coarse_levels = a.coarse_levels.max(s.coarse_levels);
        a.seconds_seeding += s.seconds_seeding;
        a.seconds_dynamics += s.seconds_dynamics;
        if s.iterations > a.iterations {
            a.iterations = s.iterations;
            a.converged = s.converged;
            a.stagnated = s.stagnated;
            a.residual = s.residual;
            a.history = s.history.clone();
        }
    }
    acc.unwrap_or_default()
}

/// Each region's size and direction fields (its own, else the case's), on grids over it; the
/// direction grids all resolve the smallest size of any region.
fn face_fields(
    case: &Case,
    spec: &RegionsSpec,
    regions: &Regions,
    factor: f64,
    params: &Params,
) -> Result<Vec<Fields>> {
    let mut sizes = Vec::with_capacity(regions.faces.len());
    for (r, face) in spec.regions.iter().zip(&regions.faces) {
        let label = format!("region '{}'", r.name);
        let s = r.size.as_ref().unwrap_or(&case.size);
        sizes.push(
            SizeField::build_in_frame(&face.domain, s, factor).map_err(|e| e.context(&label))?,
        );
    }
    let d_min = sizes
        .iter()
        .map(SizeField::min)
        .fold(f64::INFINITY, f64::min);
    let estimate: f64 = sizes.iter().map(SizeField::estimated_elements).sum();
    if estimate > params.max_elements {
        return Err(Error::input(format!(
            "size field: about {estimate:.3e} elements estimated, over the limit of {:.3e}; use a larger size or raise the limit (--max-elements)",
            params.max_elements
        )));
    }
    let mut out = Vec::with_capacity(sizes.len());
    for ((r, face), size) in spec.regions.iter().zip(&regions.faces).zip(sizes) {
        let label = format!("region '{}'", r.name);
        let d = r.direction.as_ref().unwrap_or(&case.direction);
        let direction =
            CrossField::build_in_frame(&face.domain, d, d_min).map_err(|e| e.context(&label))?;
        out.push(Fields {
            size,
            direction,
            metric: None,
        });
    }
    Ok(out)
}

/// The regions' fields as one pair over the union (for pictures and queries): each grid node
/// takes the value of the region it lies in.
fn union_fields(regions: &Regions, fields: &[Fields], factor: f64) -> Result<Fields> {
    let union = &regions.union;
    let face_of = |p: Point| face_at(regions, p);
    let at_nodes = |grid: &crate::grid::Grid, f: &dyn Fn(usize, Point) -> f64| -> Vec<f64> {
        let mut v = Vec::with_capacity(grid.len());
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let p = grid.node(i, j);
                v.push(f(face_of(p), p));
            }
        }
        v
    };
    let sizes = sample_by_caller(
        union,
        &|g: &crate::grid::Grid| at_nodes(g, &|f, p| fields[f].size_at(p)),
        "size field",
    )?;
    let size = SizeField::build(union, &SizeSpec::Grid(sizes), factor)?;
    let grid = caller_grid(union, size.min());
    let angles = at_nodes(&grid, &|f, p| fields[f].angle_at(p));
    let direction = CrossField::build(
        union,
        &DirectionSpec::Grid(GridValues {
            grid,
            values: angles,
        }),
        size.min(),
    )?;
    Ok(Fields {
        size,
        direction,
        metric: None,
    })
}

/// The region a point lies in; one on a curve between regions (or just outside, by
/// round-off) takes the region nearest to it.
fn face_at(regions: &Regions, p: Point) -> usize {
    regions
        .faces
        .iter()
        .position(|f| f.domain.contains(p))
        .unwrap_or_else(|| nearest_face(regions, p))
}

fn nearest_face(regions: &Regions, p: Point) -> usize {
    (0..regions.faces.len())
        .min_by(|&a, &b| {
            let d = |f: usize| regions.faces[f].domain.distance_to_boundary(p);
            d(a).total_cmp(&d(b))
        })
        .unwrap_or(0)
}

/// Step 2 once per named curve: cells at the smallest spacing any region beside it asks for.
fn pack_curves(regions: &Regions, fields: &[Fields], factor: f64) -> Result<CurveNodes> {
    let (lo, hi) = regions.union.bbox();
    let tol = VERTEX_REL * dist(lo, hi);
    let mut nodes = CurveNodes {
        points: Vec::new(),
        at: Vec::new(),
        chains: Vec::with_capacity(regions.curves.len()),
    };
    let vertex = |p: Point, at: OnCurve, nodes: &mut CurveNodes| -> u32 {
        if let Some(i) = (0..nodes.points.len())
            .find(|&i| nodes.at[i].u.is_nan() && dist(nodes.points[i], p) <= tol)
        {
            return i as u32;
        }
        nodes.points.push(p);
        // A vertex is marked by a NaN arc length until every curve is packed.
        nodes.at.push(OnCurve {
            curve: at.curve,
            u: f64::NAN,
        });
        (nodes.points.len() - 1) as u32
    };
    let mut vertex_at: Vec<Option<OnCurve>> = Vec::new();
    for (c, curve) in regions.curves.iter().enumerate() {
        let sides = curve.sides();
        if sides.is_empty() {
            nodes.chains.push(Vec::new());
            continue;
        }
        let path = &curve.path;
        let spacing = |u: f64| {
            let p = curve_point(curve, u);
            let t = path.tangent_at(u.min(path.length() * (1.0 - 1e-12)));
            sides
                .iter()
                .map(|&f| factor * fields[f].size_at(p) / crossing_cosine(t, fields[f].angle_at(p)))
                .fold(f64::INFINITY, f64::min)
        };
        let positions = pack_curve_positions(path, curve.closed, &spacing);
        let last = positions.len().saturating_sub(1);
        let mut chain = Vec::with_capacity(positions.len());
        for (k, &u) in positions.iter().enumerate() {
            let here = OnCurve { curve: c as u32, u };
            let is_end = !curve.closed && (k == 0 || k == last);
            let id = if is_end {
                let id = vertex(curve_point(curve, u), here, &mut nodes);
                if vertex_at.len() <= id as usize {
                    vertex_at.resize(id as usize + 1, None);
                }
                vertex_at[id as usize].get_or_insert(here);
                id
            } else {
                nodes.points.push(curve_point(curve, u));
                nodes.at.push(here);
                (nodes.points.len() - 1) as u32
            };
            chain.push(id);
        }
        nodes.chains.push(chain);
    }
    for (i, v) in vertex_at.iter().enumerate() {
        if let Some(v) = v {
            nodes.at[i] = *v;
        }
    }
    // Embedded points: nodes of their own, marked past the curves.
    for (k, p) in regions.points.iter().enumerate() {
        if let Some(i) = (0..nodes.points.len()).find(|&i| dist(nodes.points[i], p.point) <= tol) {
            return Err(Error::input(format!(
                "embedded point '{}' lies on curve '{}'",
                p.name, regions.curves[nodes.at[i].curve as usize].name
            )));
        }
        nodes.points.push(p.point);
        nodes.at.push(OnCurve {
            curve: (regions.curves.len() + k) as u32,
            u: 0.0,
        });
    }
    Ok(nodes)
}

/// Nodes on a named curve onto the caller's own curve, at the same arc length (a node on a
/// straight side then has that side's coordinates, not the frame's round-off: a side along
/// y = 0 keeps y = 0), curve ends at the points the caller wrote, and embedded points where
/// the caller put them. The rest is within the frame's quantum of it already.
fn onto_written_curves(
    spec: &RegionsSpec,
    regions: &Regions,
    points: &mut [Point],
    at: &[Option<BoundaryPos>],
) {
    let written: Vec<Option<Loop>> = spec
        .curves
        .iter()
        .map(|(n, c)| {
            crate::geometry::spec::named_curve_pieces(c)
                .ok()
                .map(|pieces| Loop::new(n.clone(), pieces, Vec::new()))
        })
        .collect();
    let n_curves = spec.curves.len();
    for (p, b) in points.iter_mut().zip(at) {
        let Some(b) = b else { continue };
        let k = b.loop_id as usize;
        if k >= n_curves {
            if let Some((_, q)) = spec.embedded_points.get(k - n_curves) {
                *p = *q;
            }
            continue;
        }
        let Some(path) = &written[k] else { continue };
        // The same fraction of the caller's curve as of the local one (their lengths differ by
        // the frame's rounding).
        let local = regions
            .union
            .frame
            .length_to_user(regions.curves[k].path.length());
        let fraction = (b.s / local).clamp(0.0, 1.0);
        *p = if !regions.curves[k].closed && fraction >= 1.0 - END_REL {
            path.curves.last().map_or(*p, |c| c.point(1.0))
        } else {
            path.point_at(fraction * path.length())
        };
    }
}

/// The point at arc length `u` along a named curve as written (its last point at its length).
fn curve_point(curve: &NamedCurve, u: f64) -> Point {
    let path = &curve.path;
    if !curve.closed && u >= path.length() {
        return path.curves.last().map_or([f64::NAN; 2], |c| c.point(1.0));
    }
    path.point_at(u)
}

/// The arc length halfway between two nodes of a curve (the short way round a closed one).
fn curve_midpoint(curve: &NamedCurve, ua: f64, ub: f64) -> f64 {
    let len = curve.path.length();
    if curve.closed && (ub - ua).abs() > 0.5 * len {
        (0.5 * (ua + ub + len)).rem_euclid(len)
    } else {
        0.5 * (ua + ub)
    }
}

/// `tri` with the twins across the chains' segments cut, as if they were boundary.
fn cut_along(tri: &Triangulation, chains: &[Vec<u32>]) -> Triangulation {
    if chains.is_empty() {
        return tri.clone();
    }
    let on_chain: std::collections::HashSet<u64> = chains
        .iter()
        .flat_map(|c| c.windows(2).map(|w| edge_key(w[0], w[1])))
        .collect();
    let mut cut = tri.clone();
    for (t, tr) in tri.triangles.iter().enumerate() {
        for k in 0..3 {
            if on_chain.contains(&edge_key(tr[k], tr[(k + 1) % 3])) {
                cut.halfedges[3 * t + k] = NONE;
            }
        }
    }
    cut
}

fn edge_key(a: u32, b: u32) -> u64 {
    (u64::from(a.min(b)) << 32) | u64::from(a.max(b))
}

/// Every pair of neighbours along a curve, with the curve and their arc lengths along it.
fn curve_segments(regions: &Regions, nodes: &CurveNodes) -> HashMap<u64, (u32, f64, f64)> {
    let mut out = HashMap::new();
    for (c, chain) in nodes.chains.iter().enumerate() {
        let curve = &regions.curves[c];
        let len = curve.path.length();
        let u = |k: usize| chain_u(nodes, chain, k, c, len);
        for k in 1..chain.len() {
            out.insert(edge_key(chain[k - 1], chain[k]), (c as u32, u(k - 1), u(k)));
        }
        if curve.closed && chain.len() > 2 {
            let last = chain.len() - 1;
            out.insert(edge_key(chain[last], chain[0]), (c as u32, u(last), len));
        }
    }
    out
}

/// A region's fixed cells, their ids among all nodes, and its embedded curves as chains of
/// those cells.
type FaceCells = (BoundaryCells, Vec<u32>, Vec<Vec<u32>>);

/// The fixed cells of region `f`: the curve nodes around each of its loops, in loop order,
/// then the nodes of the curves and points embedded in it.
fn face_boundary(regions: &Regions, f: usize, nodes: &CurveNodes) -> Result<FaceCells> {
    let face = &regions.faces[f];
    let mut cells = BoundaryCells::default();
    let mut ids = Vec::new();
    for (k, lp) in face.domain.loops.iter().enumerate() {
        let len = lp.length();
        let mut around: Vec<(f64, u32)> = Vec::new();
        for (c, curve) in regions.curves.iter().enumerate() {
            for &(cf, at) in &curve.faces {
                if cf != f || at.loop_id as usize != k {
                    continue;
                }
                let cl = curve.path.length();
                for &id in &nodes.chains[c] {
                    let u = node_u(nodes, id, c, cl);
                    around.push((at.loop_s(u / cl, len), id));
                }
            }
        }
        around.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut seen = std::collections::HashSet::new();
        let mut loop_ids = Vec::new();
        for (s, id) in around {
            if !seen.insert(id) {
                continue;
            }
            loop_ids.push(cells.points.len() as u32);
            cells.points.push(nodes.points[id as usize]);
            cells.pos.push(BoundaryPos {
                loop_id: k as u32,
                s,
            });
            ids.push(id);
        }
        if loop_ids.len() < 3 {
            return Err(Error::mesh(format!(
                "{}: only {} boundary cells fit along it; use a smaller size there",
                lp.name,
                loop_ids.len()
            )));
        }
        cells.loops.push(loop_ids);
    }
    // Embedded curves and points of this region: fixed cells inside it, not on a loop.
    let mut chains = Vec::new();
    let extra = face.domain.loops.len() as u32;
    let mut local_of = HashMap::new();
    let mut fix = |id: u32, cells: &mut BoundaryCells, ids: &mut Vec<u32>| -> u32 {
        *local_of.entry(id).or_insert_with(|| {
            cells.points.push(nodes.points[id as usize]);
            cells.pos.push(BoundaryPos {
                loop_id: extra + nodes.at[id as usize].curve,
                s: 0.0,
            });
            ids.push(id);
            (cells.points.len() - 1) as u32
        })
    };
    for (c, curve) in regions.curves.iter().enumerate() {
        if curve.embedded_in != Some(f) {
            continue;
        }
        let mut chain: Vec<u32> = nodes.chains[c]
            .iter()
            .map(|&id| fix(id, &mut cells, &mut ids))
            .collect();
        if curve.closed {
            chain.push(chain[0]);
        }
        chains.push(chain);
    }
    for (k, p) in regions.points.iter().enumerate() {
        if p.face == f {
            let id = (nodes.points.len() - regions.points.len() + k) as u32;
            fix(id, &mut cells, &mut ids);
        }
    }
    Ok((cells, ids, chains))
}

/// Arc length along curve `c` of the k-th node of its chain: an open curve that ends where it
/// starts has its first node at both ends, at 0 and at its length.
fn chain_u(nodes: &CurveNodes, chain: &[u32], k: usize, c: usize, length: f64) -> f64 {
    if k > 0 && k + 1 == chain.len() && chain[k] == chain[0] {
        return length;
    }
    node_u(nodes, chain[k], c, length)
}

/// Arc length along curve `c` of node `id` of its chain (a vertex may belong to another curve).
fn node_u(nodes: &CurveNodes, id: u32, c: usize, length: f64) -> f64 {
    let at = nodes.at[id as usize];
    if at.curve as usize == c {
        return at.u;
    }
    // A vertex recorded on another curve: this curve's first or last node.
    let chain = &nodes.chains[c];
    if chain.first() == Some(&id) {
        0.0
    } else {
        length
    }
}

/// A mesh edge along a named curve: its ends, the curve, and the ends' arc lengths along it.
type CurveRun = ([u32; 2], u32, f64, f64);

/// Every mesh edge along a named curve, with the curve and its ends' arc lengths: the curve's
/// nodes (its own and the midpoints the split put on it) in order along it, neighbour to
/// neighbour.
fn curve_runs(mesh: &Mesh, regions: &Regions, nodes: &CurveNodes) -> Vec<CurveRun> {
    let mut on: Vec<Vec<(f64, u32)>> = vec![Vec::new(); nodes.chains.len()];
    for (c, chain) in nodes.chains.iter().enumerate() {
        let len = regions.curves[c].path.length();
        on[c].extend((0..chain.len()).map(|k| (chain_u(nodes, chain, k, c, len), chain[k])));
    }
    // The split's midpoints follow the input nodes; a midpoint on a curve knows which.
    for (i, b) in mesh.boundary.iter().enumerate().skip(nodes.points.len()) {
        if let Some(b) = b {
            if let Some(list) = on.get_mut(b.loop_id as usize) {
                list.push((b.s, i as u32));
            }
        }
    }
    let mut out = Vec::new();
    for (c, list) in on.iter_mut().enumerate() {
        list.sort_by(|a, b| a.0.total_cmp(&b.0));
        list.dedup_by_key(|x| x.1);
        for w in list.windows(2) {
            out.push(([w[0].1, w[1].1], c as u32, w[0].0, w[1].0));
        }
        if regions.curves[c].closed && list.len() > 2 {
            let (last, first) = (list[list.len() - 1], list[0]);
            out.push(([last.1, first.1], c as u32, last.0, first.0));
        }
    }
    out
}

/// The quality of `mesh` (or of the elements of one region) against a domain and fields.
fn measure(
    mesh: &Mesh,
    domain: &crate::geometry::Domain,
    angle: &(dyn Fn(Point) -> f64 + Sync),
    size: &(dyn Fn(Point) -> f64 + Sync),
    only: Option<(&[u32], u32)>,
) -> QualityReport {
    let distance = |p: Point| domain.distance_to_boundary(p);
    let distance_near = |p: Point, r: f64| domain.distance_to_boundary_near(p, r);
    let (lo, hi) = domain.bbox();
    let reference = Reference {
        cross_angle: angle,
        size,
        metric: None,
        boundary_distance: &distance,
        boundary_distance_near: Some(&distance_near),
        area: domain.area(),
        holes: domain.loops.len() - 1,
        scale: (hi[0] - lo[0]).hypot(hi[1] - lo[1]),
    };
    match only {
        None => report(&mesh.points, &mesh.quads, &mesh.triangles, &reference),
        Some((region, f)) => {
            // The region's elements over its own nodes, renumbered.
            let nq = mesh.quads.len();
            let mut id = vec![u32::MAX; mesh.points.len()];
            let mut points = Vec::new();
            let mut take = |v: u32| {
                if id[v as usize] == u32::MAX {
                    id[v as usize] = points.len() as u32;
                    points.push(mesh.points[v as usize]);
                }
                id[v as usize]
            };
            let quads: Vec<[u32; 4]> = (0..nq)
                .filter(|&e| region[e] == f)
                .map(|e| mesh.quads[e].map(&mut take))
                .collect();
            let triangles: Vec<[u32; 3]> = (0..mesh.triangles.len())
                .filter(|&e| region[nq + e] == f)
                .map(|e| mesh.triangles[e].map(&mut take))
                .collect();
            report(&points, &quads, &triangles, &reference)
        }
    }
}
