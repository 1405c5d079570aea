//! The geometry of a case of several regions: each region a [`Domain`] of its own, all in the
//! frame of their union, and every named curve located on the loops that use it, so that the
//! regions on its two sides can be given the same nodes along it.

use crate::case::{CornerRule, CurveSpec, LoopSpec, RegionsSpec};
use crate::error::{Error, Result};
use crate::geometry::domain::largest_first;
use crate::geometry::spec::{is_corner, loop_curves, turn, use_pieces};
use crate::geometry::{Curve, Domain, Loop};
use crate::mesh::Point;

/// The regions' areas must add up to the union's to this relative accuracy; more apart, they
/// overlap or leave a gap (the exact areas of the same curves agree to round-off).
const AREA_REL: f64 = 1e-9;

/// An embedded curve or point closer than this to a region's boundary (relative to the union's
/// diagonal) is on it, not inside.
const EMBEDDED_CLEARANCE_REL: f64 = 1e-9;
/// Points per piece at which an embedded curve is checked to lie inside its region.
const EMBEDDED_SAMPLES: usize = 32;

/// One region: its name and its domain (outer loop and holes, in the union's frame).
#[derive(Clone, Debug)]
pub struct Face {
    /// The region's name (its output group).
    pub name: String,
    /// Its loops, in the union's frame.
    pub domain: Domain,
}

/// Where one named curve runs along one loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveOnLoop {
    /// The loop's index in its domain.
    pub loop_id: u32,
    /// Arc length along the loop where the curve's stretch begins (in the loop's direction).
    pub start: f64,
    /// The stretch's length along the loop.
    pub length: f64,
    /// The loop runs the curve as written (from its first point), else backwards.
    pub forward: bool,
}

impl CurveOnLoop {
    /// Arc length along the loop of the point at fraction `f` ∈ [0, 1] of the curve, as
    /// written.
    pub fn loop_s(&self, f: f64, loop_length: f64) -> f64 {
        let along = if self.forward { f } else { 1.0 - f };
        (self.start + along * self.length).rem_euclid(loop_length)
    }
}

/// A named curve and where it lies.
#[derive(Clone, Debug)]
pub struct NamedCurve {
    /// Its name (its output group).
    pub name: String,
    /// The curve as written, in the local frame: its pieces, with corners (where a node must
    /// sit) at the joins that turn.
    pub path: Loop,
    /// A closed curve (a circle) has no ends.
    pub closed: bool,
    /// The regions (face index) whose loops use it, and where.
    pub faces: Vec<(usize, CurveOnLoop)>,
    /// Where it runs along the union's boundary (a curve one region uses), if it does.
    pub union: Option<CurveOnLoop>,
    /// For an embedded curve: the region it lies in.
    pub embedded_in: Option<usize>,
}

impl NamedCurve {
    /// The regions beside it: those whose loops use it, or the one it is embedded in.
    pub fn sides(&self) -> Vec<usize> {
        match self.embedded_in {
            Some(f) => vec![f],
            None => self.faces.iter().map(|&(f, _)| f).collect(),
        }
    }
}

/// A named point that must be a mesh node, in the local frame, and the region it lies in.
#[derive(Clone, Debug)]
pub struct EmbeddedPoint {
    /// Its name (its output group).
    pub name: String,
    /// Where it is, in the local frame.
    pub point: Point,
    /// The region it lies in.
    pub face: usize,
}

/// Every region, the union they make, and the named curves.
#[derive(Clone, Debug)]
pub struct Regions {
    /// The domain of all regions together (its loops are the curves one region uses); its
    /// frame is every region's.
    pub union: Domain,
    /// The regions in case order.
    pub faces: Vec<Face>,
    /// The named curves, by name (as [`RegionsSpec::curves`]).
    pub curves: Vec<NamedCurve>,
    /// The embedded points, by name.
    pub points: Vec<EmbeddedPoint>,
}

impl Regions {
    /// Build every region in the union's frame and check that they tile it: each region a
    /// valid domain, every shared curve with one region on each side, the areas adding up.
    pub fn build(spec: &RegionsSpec, union_spec: &crate::case::DomainSpec) -> Result<Regions> {
        lying_on_each_other(spec)?;
        separate_parts(union_spec)?;
        let union = Domain::build_in_frame(union_spec)
            .map_err(|e| e.context("the boundary of all regions together"))?;
        let frame = union.frame;
        let mut faces = Vec::with_capacity(spec.regions.len());
        for r in &spec.regions {
            let label = format!("region '{}'", r.name);
            let domain = Domain::build_in(&r.domain, frame).map_err(|e| e.context(&label))?;
            faces.push(Face {
                name: r.name.clone(),
                domain,
            });
        }
        let mut curves: Vec<NamedCurve> = Vec::with_capacity(spec.curves.len());
        for (name, c) in &spec.curves {
            curves.push(NamedCurve {
                name: name.clone(),
                path: Loop::new(name.clone(), Vec::new(), Vec::new()),
                closed: c.is_closed(),
                faces: Vec::new(),
                union: None,
                embedded_in: None,
            });
        }
        for (f, r) in spec.regions.iter().enumerate() {
            let label = format!("region '{}'", r.name);
            let local = frame
                .local_domain(&r.domain)
                .map_err(|e| e.context(&label))?;
            for (k, (given, built)) in loops_of(&local).zip(&faces[f].domain.loops).enumerate() {
                for (c, at, pieces) in locate(given, built, k).map_err(|e| e.context(&label))? {
                    if curves[c].path.curves.is_empty() {
                        curves[c].path = stretch(
                            built,
                            &at,
                            pieces,
                            &spec.curves[c].1,
                            &spec.curves[c].0,
                            union_spec.corners,
                        );
                    }
                    curves[c].faces.push((f, at));
                }
            }
        }
        let ordered = frame.local_domain(&largest_first(union_spec)?)?;
        for (k, (given, built)) in loops_of(&ordered).zip(&union.loops).enumerate() {
            for (c, at, _) in locate(given, built, k)? {
                curves[c].union = Some(at);
            }
        }
        for c in &curves {
            if let [(a, ua), (b, ub)] = c.faces.as_slice() {
                if ua.forward == ub.forward {
                    return Err(Error::input(format!(
                        "regions '{}' and '{}' lie on the same side of curve '{}', so they \
                         overlap; regions that share a curve must lie on either side of it",
                        faces[*a].name, faces[*b].name, c.name
                    )));
                }
            }
        }
        let points = embed(spec, &union, &faces, &mut curves, union_spec.corners)?;
        let sum: f64 = faces.iter().map(|f| f.domain.area()).sum();
        let whole = union.area();
        if (sum - whole).abs() > AREA_REL * whole.abs() {
            let k2 = frame.scale * frame.scale;
            return Err(Error::input(format!(
                "the regions {} the domain: their areas add up to {:.6e}, the area inside \
                 their outer boundary is {:.6e}; regions must tile the domain, sharing the \
                 curves where they meet",
                if sum > whole {
                    "overlap within"
                } else {
                    "leave a gap in"
                },
                sum * k2,
                whole * k2
            )));
        }
        Ok(Regions {
            union,
            faces,
            curves,
            points,
        })
    }
}

/// Locate the embedded curves and points: each strictly inside one region and clear of its
/// boundary (a point off every embedded curve too); each embedded curve gets its local path.
fn embed(
    spec: &RegionsSpec,
    union: &Domain,
    faces: &[Face],
    curves: &mut [NamedCurve],
    rule: CornerRule,
) -> Result<Vec<EmbeddedPoint>> {
    let frame = union.frame;
    let (lo, hi) = union.bbox();
    let clearance = EMBEDDED_CLEARANCE_REL * dist2(lo, hi).sqrt();
    // Strictly inside one region, clear of its boundary.
    let region_of = |p: Point| {
        faces
            .iter()
            .position(|f| f.domain.contains(p) && f.domain.distance_to_boundary(p) > clearance)
    };
    for &c in &spec.embedded_curves {
        let (name, cs) = &spec.curves[c];
        let local = frame.local_curve(cs)?;
        let pieces = crate::geometry::spec::named_curve_pieces(&local)
            .map_err(|e| e.context(&format!("curve '{name}'")))?;
        let samples: Vec<Point> = pieces
            .iter()
            .flat_map(|p| {
                (0..=EMBEDDED_SAMPLES).map(move |k| p.point(k as f64 / EMBEDDED_SAMPLES as f64))
            })
            .collect();
        let inside: Vec<Option<usize>> = samples.iter().map(|&p| region_of(p)).collect();
        let f = match inside[0] {
            Some(f) if inside.iter().all(|&g| g == Some(f)) => f,
            _ => {
                return Err(Error::input(format!(
                    "embedded curve '{name}' is not inside one region: it leaves its region, \
                     crosses or touches a curve of the regions"
                )))
            }
        };
        let whole = Loop::new(name.clone(), pieces, Vec::new());
        let at = CurveOnLoop {
            loop_id: 0,
            start: 0.0,
            length: whole.length(),
            forward: true,
        };
        curves[c].path = stretch(&whole, &at, (0, whole.curves.len()), cs, name, rule);
        curves[c].embedded_in = Some(f);
    }
    let mut points = Vec::with_capacity(spec.embedded_points.len());
    for (name, p) in &spec.embedded_points {
        let local = frame.point_to_local(*p);
        let Some(face) = region_of(local) else {
            return Err(Error::input(format!(
                "embedded point '{name}' at ({}, {}) is not inside a region (or lies on a curve)",
                p[0], p[1]
            )));
        };
        if let Some(c) = curves.iter().find(|c| {
            c.embedded_in.is_some()
                && c.path
                    .curves
                    .iter()
                    .any(|piece| piece.closest(local).1 <= clearance)
        }) {
            return Err(Error::input(format!(
                "embedded point '{name}' lies on embedded curve '{}'; a node is there anyway",
                c.name
            )));
        }
        points.push(EmbeddedPoint {
            name: name.clone(),
            point: local,
            face,
        });
    }
    Ok(points)
}

/// Refuse regions that make several separate parts: a loop of the union's boundary outside its
/// largest one is another part, not a hole.
fn separate_parts(union_spec: &crate::case::DomainSpec) -> Result<()> {
    if union_spec.holes.is_empty() {
        return Ok(());
    }
    let ordered = largest_first(union_spec)?;
    let outer = crate::case::DomainSpec {
        outer: ordered.outer.clone(),
        holes: Vec::new(),
        corners: ordered.corners,
    };
    let Ok(outer) = Domain::build_in_frame(&outer) else {
        return Ok(()); // the union's own build says what is wrong with it
    };
    let apart = ordered
        .holes
        .iter()
        .filter(|h| {
            loop_curves(h, CornerRule::All).is_ok_and(|(c, _)| {
                c.first()
                    .is_some_and(|piece| !outer.user_contains(piece.point(0.5)))
            })
        })
        .count();
    if apart > 0 {
        return Err(Error::input(format!(
            "the regions make {} separate parts; one case meshes one connected domain (mesh \
             each part as a case of its own)",
            apart + 1
        )));
    }
    Ok(())
}

/// Points along a curve tested against the others for lying on them.
const OVERLAP_SAMPLES: usize = 8;

/// Refuse two curves that run along each other: two regions that touch must share one curve
/// (else their meshes would not conform, and the union would be a loop that runs out and back).
fn lying_on_each_other(spec: &RegionsSpec) -> Result<()> {
    let mut paths = Vec::with_capacity(spec.curves.len());
    for (name, c) in &spec.curves {
        let pieces = crate::geometry::spec::named_curve_pieces(c)
            .map_err(|e| e.context(&format!("curve '{name}'")))?;
        paths.push(Loop::new(name.clone(), pieces, Vec::new()));
    }
    let ends: Vec<Point> = paths
        .iter()
        .flat_map(|p| p.curves.iter().flat_map(|c| [c.point(0.0), c.point(1.0)]))
        .collect();
    let (lo, hi) = ends.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    );
    let tol = EMBEDDED_CLEARANCE_REL * dist2(lo, hi).sqrt();
    for (i, a) in paths.iter().enumerate() {
        let len = a.length();
        if len.is_nan() || len <= 0.0 {
            continue;
        }
        let samples: Vec<Point> = (1..=OVERLAP_SAMPLES)
            .map(|k| a.point_at(len * k as f64 / (OVERLAP_SAMPLES + 1) as f64))
            .collect();
        for b in paths.iter().skip(i + 1) {
            let on = samples
                .iter()
                .filter(|&&p| b.curves.iter().any(|piece| piece.closest(p).1 <= tol))
                .count();
            if on >= 2 {
                return Err(Error::input(format!(
                    "curves '{}' and '{}' run along each other: regions that touch must share \
                     one curve (use '{}' for both, backwards in one of them)",
                    a.name, b.name, a.name
                )));
            }
        }
    }
    Ok(())
}

fn loops_of(d: &crate::case::DomainSpec) -> impl Iterator<Item = &LoopSpec> {
    std::iter::once(&d.outer).chain(&d.holes)
}

/// A curve's index, where it runs along a loop, and the loop's pieces it covers.
type Located = (usize, CurveOnLoop, (usize, usize));

/// Where each curve of the chain `given` runs along `built` (loop `loop_id` of its domain,
/// in the local frame, perhaps turned around to put the domain on its left), and which of its
/// pieces it covers.
fn locate(given: &LoopSpec, built: &Loop, loop_id: usize) -> Result<Vec<Located>> {
    let LoopSpec::Chain(chain) = given else {
        return Ok(Vec::new());
    };
    let pieces: Vec<Vec<Curve>> = chain.iter().map(use_pieces).collect::<Result<_>>()?;
    let n: usize = pieces.iter().map(Vec::len).sum();
    if n != built.curves.len() {
        return Err(Error::input(format!(
            "a loop of {n} curve pieces was built with {}: a piece is too short to keep \
             beside the others",
            built.curves.len()
        )));
    }
    // Turning a loop around keeps its start; its first piece is then the chain's last one,
    // backwards: tell them apart by the middle of the first piece.
    let mid = |c: &Curve| c.point(0.5);
    let first_mid = mid(&pieces[0][0]);
    let last_mid = pieces[pieces.len() - 1].last().map_or(first_mid, mid);
    let built_mid = built.curves[0].point(0.5);
    let turned = dist2(built_mid, last_mid) < dist2(built_mid, first_mid);
    let len = built.length();
    let s_at = |piece: usize| {
        if piece >= n {
            len
        } else {
            built.arc_length_at(piece, 0.0)
        }
    };
    let mut out = Vec::with_capacity(chain.len());
    let mut offset = 0;
    for (u, p) in chain.iter().zip(&pieces) {
        let m = p.len();
        let (lo, hi) = if turned {
            (n - offset - m, n - offset)
        } else {
            (offset, offset + m)
        };
        offset += m;
        let start = s_at(lo);
        out.push((
            u.curve,
            CurveOnLoop {
                loop_id: loop_id as u32,
                start,
                length: s_at(hi) - start,
                forward: u.reversed == turned,
            },
            (lo, hi),
        ));
    }
    Ok(out)
}

fn dist2(a: Point, b: Point) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// The pieces `lo..hi` of `built` that `at` covers, as the curve is written, with its
/// corners: its ends (unless it is closed), and the joins inside that `rule` makes corners
/// (a polyline's vertices as a polygon's, other joins as a path's).
fn stretch(
    built: &Loop,
    at: &CurveOnLoop,
    (lo, hi): (usize, usize),
    spec: &CurveSpec,
    name: &str,
    rule: CornerRule,
) -> Loop {
    let mut pieces: Vec<Curve> = built.curves[lo..hi].to_vec();
    if !at.forward {
        pieces = pieces.iter().rev().map(Curve::reversed).collect();
    }
    let corner = (0..pieces.len())
        .map(|i| {
            if i == 0 {
                return !spec.is_closed();
            }
            let vertex = matches!(spec, CurveSpec::Polyline(_));
            is_corner(turn(&pieces[i - 1], &pieces[i]), rule, vertex)
        })
        .collect();
    Loop::new(name, pieces, corner)
}
