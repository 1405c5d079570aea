//! Boundary layers: rows of thin quads along wall loops, their heights growing from the wall.
//!
//! Two halves around the rest of the pipeline. [`plan`] offsets each wall loop into the domain
//! by the layer's thickness and builds the domain less the layers (the inner edges in place of
//! the walls), which the pipeline meshes as any domain. [`attach`] then stands a column of
//! nodes on each node that mesh put on an inner edge, down to the wall, and fills the rows
//! between the columns with quads (a fan of them around a reflex corner, as at a trailing
//! edge). The rows are made, not packed: their heights are exact, and the layer's nodes meet
//! the rest of the mesh at the nodes that mesh chose.

mod attach;
mod offset;

use crate::case::{loop_names, Case, LayerRows, LayerSpec, LoopSpec, MAX_LAYERS};
use crate::error::{Error, Result};
use crate::fields::Fields;
use crate::geometry::{Domain, Loop};
use crate::mesh::{LayerColumns, Mesh};
use crate::vec2::dist;
use offset::{offset_loop, Offset};

/// Wall samples for the size along a wall (the first height is checked against its smallest).
const SIZE_SAMPLES: usize = 400;

/// The offset polygon takes a vertex every this much of the smaller of the layer's thickness
/// and the smallest size along the wall: a curved wall's inner edge then lies within 1/32 of
/// that length² over its radius of the true offset, finer than the rows above it.
const OFFSET_SAMPLES_PER_SPACING: f64 = 2.0;

/// No wall gets more offset vertices than this: the inner edge's nodes are found among its
/// sides one by one.
const MAX_OFFSET_VERTICES: f64 = 20_000.0;

/// An inner edge's vertex is one of the offset's corner points within this share of the
/// edge's length: the edge went to the caller's coordinates and back, a few ulps off.
const CORNER_MATCH_REL: f64 = 1e-9;

/// One layer ready to attach: its wall loop, inner edge and row heights, in the local frame.
pub(crate) struct PlannedLayer {
    loop_id: u32,
    offset: Offset,
    heights: Vec<f64>,
    spec: LayerSpec,
    thickness_user: f64,
}

/// The domain less the layers, and each layer's inner edge.
pub(crate) struct Plan {
    /// The domain to mesh before the layers are attached: the walls replaced by their layers'
    /// inner edges.
    pub inner: Domain,
    layers: Vec<PlannedLayer>,
}

/// The plan of `case`'s boundary layers over `domain` (built from `case`) and its fields;
/// `None` for a case without layers. Refuses a first height above the size along its wall, a
/// layer too thick for its wall's corners or sides, and inner edges that cross each other or
/// another loop.
pub(crate) fn plan(case: &Case, domain: &Domain, fields: &Fields) -> Result<Option<Plan>> {
    if case.boundary_layers.is_empty() {
        return Ok(None);
    }
    let frame = domain.frame;
    let names = loop_names(case.domain.holes.len());
    let mut layers = Vec::new();
    let mut spec = case.domain.clone();
    for (i, layer) in case.boundary_layers.iter().enumerate() {
        let place = format!("boundary_layers[{i}] ({})", layer.loop_name);
        let loop_id = names
            .iter()
            .position(|n| *n == layer.loop_name)
            .ok_or_else(|| Error::input(format!("{place}: no such loop")))?;
        let wall = &domain.loops[loop_id];
        let first = frame.length_to_local(layer.first);
        let (d_min, at) = (0..SIZE_SAMPLES)
            .map(|k| {
                let p = wall.point_at(wall.length() * k as f64 / SIZE_SAMPLES as f64);
                (fields.size_at(p), p)
            })
            .fold(
                (f64::INFINITY, [0.0; 2]),
                |a, b| if b.0 < a.0 { b } else { a },
            );
        if first > d_min {
            let message = format!(
                "{place}: the first row's height {} is larger than the size along the wall ({} at ({}, {}))",
                layer.first,
                round_to_digits(frame.length_to_user(d_min), 4),
                at[0],
                at[1]
            );
            return Err(frame.user_error(Error::input(message)));
        }
        let rows = match layer.rows {
            LayerRows::Count(n) => n,
            LayerRows::UntilIsotropic => {
                // The next row would reach the size: ln(d / h0) / ln r rows.
                let n = ((d_min / first).ln() / layer.growth.ln()).ceil().max(1.0) as usize;
                if n > MAX_LAYERS {
                    return Err(Error::input(format!(
                        "{place}: \"until isotropic\" takes {n} rows, more than {MAX_LAYERS}; give a larger first height or growth"
                    )));
                }
                n
            }
        };
        let heights = row_heights(first, layer.growth, rows);
        let thickness = heights[rows];
        let length = wall.length();
        let spacing =
            (thickness.min(d_min) / OFFSET_SAMPLES_PER_SPACING).max(length / MAX_OFFSET_VERTICES);
        let offset = offset_loop(wall, thickness, spacing)
            .map_err(|e| frame.user_error(e).context(&place))?;
        let polygon = offset.points.iter().map(|&p| frame.to_user(p)).collect();
        if loop_id == 0 {
            spec.outer = LoopSpec::Polygon(polygon);
        } else {
            spec.holes[loop_id - 1] = LoopSpec::Polygon(polygon);
        }
        layers.push(PlannedLayer {
            loop_id: loop_id as u32,
            offset,
            heights,
            spec: layer.clone(),
            thickness_user: frame.length_to_user(thickness),
        });
    }
    let mut inner = Domain::build_in(&spec, frame).map_err(|e| {
        Error::input(format!(
            "boundary_layers: the layers' inner edges do not fit in the domain ({e}); give fewer rows, a smaller first height or growth"
        ))
    })?;
    for layer in &layers {
        mark_corners(&mut inner.loops[layer.loop_id as usize], &layer.offset);
    }
    Ok(Some(Plan { inner, layers }))
}

/// An inner edge's corners are the offset's must-be-node vertices (where the wall's corners
/// turn into the domain, and every 30° or less around a fan), and nowhere else: its other
/// vertices sample curves and fans, which the domain's corner rule (a feature angle, or
/// `"all"`) would otherwise make corners wherever they turn enough.
fn mark_corners(edge: &mut Loop, offset: &Offset) {
    let tolerance = CORNER_MATCH_REL * edge.length();
    edge.corner = edge
        .curves
        .iter()
        .map(|c| {
            let p = c.point(0.0);
            offset
                .corner_points
                .iter()
                .any(|&q| dist(p, q) <= tolerance)
        })
        .collect();
}

/// `x` to `digits` significant digits, for a message.
fn round_to_digits(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let k = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * k).round() / k
}

/// Heights of the row lines above the wall: 0, h0, h0 + h0·r, …, n of them after the wall.
fn row_heights(first: f64, growth: f64, rows: usize) -> Vec<f64> {
    let mut heights = Vec::with_capacity(rows + 1);
    let (mut y, mut h) = (0.0, first);
    heights.push(y);
    for _ in 0..rows {
        y += h;
        heights.push(y);
        h *= growth;
    }
    heights
}

/// Stands every layer of `plan` on `mesh`, a mesh of `plan.inner` (in the local frame) whose
/// loops are `domain`'s but for the inner edges: afterwards it is a mesh of `domain`, the
/// wall nodes on the walls. Returns each layer's columns, for its report.
pub(crate) fn attach(mesh: &mut Mesh, domain: &Domain, plan: &Plan) -> Result<Vec<LayerColumns>> {
    plan.layers
        .iter()
        .map(|layer| {
            let rows = attach::Rows {
                loop_id: layer.loop_id,
                wall: &domain.loops[layer.loop_id as usize],
                offset: &layer.offset,
                heights: &layer.heights,
            };
            let columns = attach::attach(mesh, &rows)?;
            Ok(LayerColumns {
                loop_name: layer.spec.loop_name.clone(),
                first: layer.spec.first,
                growth: layer.spec.growth,
                thickness: layer.thickness_user,
                columns,
            })
        })
        .collect()
}
