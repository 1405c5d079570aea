//! The `squarepack-case/2` document: named curves, regions built from them with their own
//! fields, embedded curves and points (`docs/case-format.md`). The JSON helpers are the ones
//! format 1 uses, so messages name JSON paths the same way.

use super::parse::{
    array, at, check_keys, common, corners, describe, direction, join, loop_spec, object, point,
    required, size, string,
};
use super::{Case, CornerRule, CurveSpec, CurveUse, DomainSpec, LoopSpec, RegionSpec, RegionsSpec};
use crate::error::Result;
use serde_json::{Map, Value};

const TOP_KEYS: &[&str] = &[
    "format",
    "name",
    "description",
    "curves",
    "regions",
    "embedded",
    "corners",
    "size",
    "direction",
    "mesh",
];

pub(super) fn case_from_json(top: &Map<String, Value>, default_name: &str) -> Result<Case> {
    if top.contains_key("domain") {
        return Err(at(
            "domain",
            "'domain' belongs to format 1 (squarepack-case/1); a format-2 case gives 'curves' \
             and 'regions' built from them",
        ));
    }
    if top.contains_key("boundary_layers") {
        return Err(at(
            "boundary_layers",
            "boundary layers are for one-face cases (squarepack-case/1) for now",
        ));
    }
    if top.contains_key("metric") {
        return Err(at(
            "metric",
            "a metric is for one-face cases (squarepack-case/1) for now",
        ));
    }
    check_keys(top, "", TOP_KEYS)?;
    let curves = curves(required(top, "", "curves")?)?;
    let regions_v = array(required(top, "", "regions")?, "regions")?;
    if regions_v.is_empty() {
        return Err(at("regions", "needs at least one region"));
    }
    let mut regions = Vec::with_capacity(regions_v.len());
    for (i, r) in regions_v.iter().enumerate() {
        let region = region(r, &format!("regions[{i}]"), &curves)?;
        if let Some(j) = regions
            .iter()
            .position(|q: &RegionSpec| q.name == region.name)
        {
            return Err(at(
                &format!("regions[{i}].name"),
                format!("'{}' is the name of regions[{j}] already", region.name),
            ));
        }
        regions.push(region);
    }
    let (embedded_curves, embedded_points) = match top.get("embedded") {
        None => (Vec::new(), Vec::new()),
        Some(v) => embedded(v, &curves)?,
    };
    let rule = match top.get("corners") {
        None => CornerRule::default(),
        Some(c) => corners(c, "corners")?,
    };
    for r in &mut regions {
        r.domain.corners = rule;
    }
    let spec = RegionsSpec {
        curves,
        regions,
        embedded_curves,
        embedded_points,
    };
    let mut union = spec.union()?;
    union.corners = rule;
    let case = common(top, default_name, union, Some(spec))?;
    if case.metric.is_some() {
        return Err(at(
            "size",
            "spacings along and across are for one-face cases (squarepack-case/1) for now",
        ));
    }
    Ok(case)
}

/// `"curves": {"name": CURVE, ...}`, in the order written.
fn curves(v: &Value) -> Result<Vec<(String, CurveSpec)>> {
    let m = object(v, "curves")?;
    if m.is_empty() {
        return Err(at("curves", "needs at least one curve"));
    }
    m.iter()
        .map(|(name, c)| {
            let path = format!("curves.{name}");
            if name.is_empty() || name.starts_with('-') || name.trim() != name {
                return Err(at(
                    &path,
                    "a curve name must be non-empty, without surrounding spaces, and must \
                     not start with '-' (that marks a curve used backwards)",
                ));
            }
            Ok((name.clone(), curve(c, &path)?))
        })
        .collect()
}

fn curve(v: &Value, path: &str) -> Result<CurveSpec> {
    let m = object(v, path)?;
    if let Some(p) = m.get("polyline") {
        check_keys(m, path, &["polyline"])?;
        let pp = join(path, "polyline");
        let pts = array(p, &pp)?
            .iter()
            .enumerate()
            .map(|(i, q)| point(q, &format!("{pp}[{i}]")))
            .collect::<Result<Vec<_>>>()?;
        if pts.len() < 2 {
            return Err(at(
                &pp,
                format!("needs at least 2 points, got {}", pts.len()),
            ));
        }
        return Ok(CurveSpec::Polyline(pts));
    }
    // A circle and an SVG path read as the loops of format 1 do.
    match loop_spec(v, path).map_err(|e| {
        if m.contains_key("polygon") {
            at(
                path,
                "a curve is a polyline, circle or svg (a closed polygon is a loop: give its \
                 sides as polylines, or as one polyline that ends where it starts)",
            )
        } else {
            e
        }
    })? {
        LoopSpec::Circle { center, radius } => Ok(CurveSpec::Circle { center, radius }),
        LoopSpec::Svg(d) => Ok(CurveSpec::Svg(d)),
        _ => Err(at(path, "a curve is a polyline, circle or svg")),
    }
}

fn region(v: &Value, path: &str, curves: &[(String, CurveSpec)]) -> Result<RegionSpec> {
    let m = object(v, path)?;
    check_keys(m, path, &["name", "outer", "holes", "size", "direction"])?;
    let np = join(path, "name");
    let name = string(required(m, path, "name")?, &np)?;
    if name.trim().is_empty() {
        return Err(at(&np, "must not be empty"));
    }
    let outer = chain(required(m, path, "outer")?, &join(path, "outer"), curves)?;
    let holes = match m.get("holes") {
        None => Vec::new(),
        Some(h) => array(h, &join(path, "holes"))?
            .iter()
            .enumerate()
            .map(|(i, l)| chain(l, &format!("{path}.holes[{i}]"), curves))
            .collect::<Result<_>>()?,
    };
    let size = m
        .get("size")
        .map(|s| size(s, &join(path, "size")))
        .transpose()?;
    let direction = m
        .get("direction")
        .map(|d| direction(d, &join(path, "direction")))
        .transpose()?;
    Ok(RegionSpec {
        name: name.to_string(),
        domain: DomainSpec {
            outer,
            holes,
            corners: CornerRule::default(),
        },
        size,
        direction,
    })
}

/// A loop: `["bottom", "right", "-arc", ...]`, curve names end to end, `-` for backwards.
fn chain(v: &Value, path: &str, curves: &[(String, CurveSpec)]) -> Result<LoopSpec> {
    let items = array(v, path)?;
    if items.is_empty() {
        return Err(at(path, "a loop needs at least one curve"));
    }
    let mut uses = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let ip = format!("{path}[{i}]");
        let written = string(item, &ip)?;
        let use_ = curve_use(written, curves).map_err(|m| at(&ip, m))?;
        if uses.iter().any(|u: &CurveUse| u.curve == use_.curve) {
            return Err(at(
                &ip,
                format!("curve '{}' appears twice in this loop", use_.name),
            ));
        }
        uses.push(use_);
    }
    if uses.len() > 1 {
        if let Some(u) = uses.iter().find(|u| u.spec.is_closed()) {
            return Err(at(
                path,
                format!(
                    "curve '{}' is closed, so it is a loop on its own; it cannot be chained \
                     with others",
                    u.name
                ),
            ));
        }
    } else if !uses[0].spec.is_closed() && !ends_where_it_starts(&uses[0].spec) {
        return Err(at(
            path,
            format!(
                "curve '{}' is open, so it cannot close a loop alone; chain it with the \
                 curves that close it",
                uses[0].name
            ),
        ));
    }
    Ok(LoopSpec::Chain(uses))
}

fn ends_where_it_starts(c: &CurveSpec) -> bool {
    matches!(c, CurveSpec::Polyline(p) if p.len() > 3 && p.first() == p.last())
}

/// `"name"` or `"-name"` (backwards), checked against the curves.
fn curve_use(
    written: &str,
    curves: &[(String, CurveSpec)],
) -> std::result::Result<CurveUse, String> {
    let (name, reversed) = match written.strip_prefix('-') {
        Some(n) => (n, true),
        None => (written, false),
    };
    let Some(curve) = curves.iter().position(|(n, _)| n == name) else {
        let known: Vec<&str> = curves.iter().map(|(n, _)| n.as_str()).collect();
        return Err(format!(
            "unknown curve '{name}'; the curves are: {}",
            known.join(", ")
        ));
    };
    Ok(CurveUse {
        name: name.to_string(),
        curve,
        reversed,
        spec: curves[curve].1.clone(),
    })
}

/// Embedded curves (indices into the curves) and named points.
type Embedded = (Vec<usize>, Vec<(String, crate::mesh::Point)>);

/// `"embedded": {"curves": [names], "points": {"name": [x, y]}}`.
fn embedded(v: &Value, curves: &[(String, CurveSpec)]) -> Result<Embedded> {
    let m = object(v, "embedded")?;
    check_keys(m, "embedded", &["curves", "points"])?;
    let mut ids = Vec::new();
    if let Some(c) = m.get("curves") {
        for (i, item) in array(c, "embedded.curves")?.iter().enumerate() {
            let ip = format!("embedded.curves[{i}]");
            let written = string(item, &ip)?;
            let u = curve_use(written, curves).map_err(|m| at(&ip, m))?;
            if u.reversed {
                return Err(at(&ip, "an embedded curve has no direction; drop the '-'"));
            }
            if ids.contains(&u.curve) {
                return Err(at(&ip, format!("curve '{}' is listed twice", u.name)));
            }
            ids.push(u.curve);
        }
    }
    let mut points = Vec::new();
    if let Some(p) = m.get("points") {
        let pm = object(p, "embedded.points")?;
        for (name, q) in pm {
            let path = format!("embedded.points.{name}");
            if name.trim().is_empty() {
                return Err(at(&path, "a point needs a name"));
            }
            points.push((name.clone(), point(q, &path)?));
        }
    }
    if m.is_empty() {
        return Err(at(
            "embedded",
            format!("expected curves or points, got {}", describe(v)),
        ));
    }
    Ok((ids, points))
}
