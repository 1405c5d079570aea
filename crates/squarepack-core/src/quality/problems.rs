//! The problem messages of a quality report: one line per kind of problem, in a fixed order of
//! kinds, with its count and first examples (element, node or edge, and where it is).

use super::measures::Measured;
use super::shape::Class;
use super::verdict::Verdict;
use super::{QualityReport, Reference, BOUNDARY_TOL_REL};
use crate::mesh::Point;
use crate::vec2::mean;

/// Examples named per kind of problem.
const EXAMPLES: usize = 3;

fn fmt_point(p: Point) -> String {
    format!("({:.6}, {:.6})", p[0], p[1])
}

fn centroid(points: &[Point], v: &[u32]) -> Point {
    mean(v.iter().map(|&i| points[i as usize]))
}

/// "N <what>, e.g. a; b; c" from the first few examples.
fn summary(count: usize, what: &str, examples: impl Iterator<Item = String>) -> String {
    let ex: Vec<String> = examples.take(EXAMPLES).collect();
    format!("{count} {what}, e.g. {}", ex.join("; "))
}

/// An element naming `points` beyond the array: nothing else can be measured safely.
pub(super) fn bad_index(
    points: &[Point],
    quads: &[[u32; 4]],
    triangles: &[[u32; 3]],
) -> Option<String> {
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

/// The problems of the measured and judged report `r`.
pub(super) fn describe(
    points: &[Point],
    quads: &[[u32; 4]],
    triangles: &[[u32; 3]],
    reference: &Reference,
    r: &QualityReport,
    m: &Measured,
    verdict: &Verdict,
) -> Vec<String> {
    let elements_of = |c: Class| {
        let q = m
            .quad_shapes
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
        let t = m
            .tri_shapes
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
    let mut p = Vec::new();
    for (count, class, what) in [
        (r.inverted, Class::Inverted, "inverted elements"),
        (r.degenerate, Class::Degenerate, "degenerate elements"),
        (r.nonconvex, Class::Nonconvex, "nonconvex quads"),
    ] {
        if count > 0 {
            p.push(summary(count, what, elements_of(class)));
        }
    }
    if !m.nonconforming.is_empty() {
        p.push(summary(
            m.nonconforming.len(),
            "nonconforming edges",
            m.nonconforming.iter().map(|&k| {
                let e = &m.topo.edges[k];
                format!(
                    "edge {}-{} used {}x forward, {}x backward",
                    e.a, e.b, e.forward, e.backward
                )
            }),
        ));
    }
    if !m.hanging.is_empty() {
        let mut seen = None;
        let first_per_node = m.hanging.iter().filter(move |h| {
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
    if let (false, Some((k, d))) = (verdict.boundary_ok, m.worst) {
        let i = m.boundary[k];
        p.push(format!(
            "boundary node {i} at {} is {d:.3e} from the boundary (tolerance {:.3e})",
            fmt_point(points[i]),
            BOUNDARY_TOL_REL * reference.scale
        ));
    }
    if !verdict.area_ok {
        p.push(format!(
            "area {:.9} differs from the domain's {:.9} by {:.3e} (relative; allowed {:.3e} with the chords of curved boundaries)",
            r.area, reference.area, r.area_error, verdict.area_tolerance
        ));
    }
    if r.holes != reference.holes {
        p.push(format!(
            "{} holes in the mesh ({} boundary loops), the domain has {}",
            r.holes, m.topo.boundary_loops, reference.holes
        ));
    }
    if r.components > 1 {
        p.push(format!("the mesh falls into {} pieces", r.components));
    }
    if r.unused_nodes > 0 {
        let unused = (0..points.len()).filter(|&i| !m.topo.used[i]);
        p.push(summary(
            r.unused_nodes,
            "nodes used by no element",
            unused.map(|i| format!("node {i} at {}", fmt_point(points[i]))),
        ));
    }
    p
}
