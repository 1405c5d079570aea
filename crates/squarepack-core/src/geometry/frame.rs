//! The local frame the pipeline meshes in (issue 20): a similarity T(p) = c + k·R(φ)·p from
//! local to the caller's coordinates, chosen from the outer loop alone so that a case and the
//! same case moved, scaled or rotated have the same local problem.
//!
//! - c is the mean of the outer loop's vertices, k their largest distance from c, φ the
//!   direction from the loop's start to its first other vertex. A circle has no orientation:
//!   for a circular outer loop φ points to the first hole off its centre, or is 0, and in the
//!   local frame every circle starts at local angle 0. All three turn, scale and move with the
//!   loops, so the local problem is the same whatever the caller's axes.
//! - c is kept as an anchor a, one of the caller's own points (the outer loop's first vertex,
//!   or its circle's centre), and the offset c − a computed from differences with it. Every
//!   local number comes from p − a, and the caller's expressions are evaluated at the offset
//!   w = T(p) − a ([`crate::Expr::anchored`]). A part moved by a translation its numbers hold
//!   exactly (as the numbers of a part far from the origin moved back to it do) then gives
//!   the same local problem bit for bit, and its fields the same values.
//! - The local numbers are rounded to a fixed quantum (`GEOMETRY_QUANTUM`, `SIZE_BITS`,
//!   `ANGLE_BITS`):
//!   the round-off of the caller's transform (a point rotated by 30° is not exactly
//!   representable) would otherwise reach the packing, whose outcome depends on every bit of
//!   its input. Only values within round-off of a rounding boundary still tell the frames apart.
//! - What cannot be represented in double precision is refused here, in the caller's units:
//!   a loop finer than [`MIN_EXTENT_REL`] of its distance from the origin, coordinates beyond
//!   [`MAX_COORDINATE`], or a loop smaller than [`MIN_EXTENT`]; and, once rounded, a loop whose
//!   local copy is not the caller's shape (`Frame::check_loop_kept`: the area of the
//!   caller's curves is the judge of the loop's area and orientation).

use crate::case::{CurveSpec, CurveUse, DomainSpec, LoopSpec};
use crate::error::{Error, Result};
use crate::geometry::spec::chain_svg;
use crate::geometry::validate::loop_label;
use crate::geometry::{Curve, CurveShape};
use crate::mesh::Point;
use crate::vec2::{dist, rotate, scale, sub};
use svgtypes::{PathParser, PathSegment};

/// Local coordinates are multiples of this (the local domain spans about [−1, 1]): far below
/// the geometry's chord error (1e-5 of the diagonal) and any mesh size, far above the
/// round-off (1e-16) of a caller's rotation or scaling.
pub const GEOMETRY_QUANTUM: f64 = 1.0 / (1u64 << 32) as f64;
/// Sizes keep this many significant bits in the local frame (3e-8 relative: the caller who
/// asks for d = 0.1 reads back 0.1 to seven digits).
pub const SIZE_BITS: i32 = 24;
/// Directions are multiples of 2^-ANGLE_BITS radians (1.5e-5, a thousandth of a degree), and
/// vector lengths keep as many bits. Coarser than sizes because a direction field amplifies
/// the round-off of the point it is evaluated at: a vector field's angle near its zero (the
/// vortex's centre) turns as 1/r.
pub const ANGLE_BITS: i32 = 16;
/// A loop whose extent is below this fraction of its distance from the origin cannot be
/// represented: its points differ from each other in the last few bits of their coordinates
/// only (a unit square at 10¹⁰⁰ is one point). 1e-9 keeps ten million ulps across the loop.
pub const MIN_EXTENT_REL: f64 = 1e-9;
/// Coordinates beyond this overflow when squared (10³⁰⁸ is the largest double): distances,
/// areas and the quality measures of the caller's units could not be computed.
pub const MAX_COORDINATE: f64 = 1e150;

/// Where the quarter turn of [`Frame::angle_to_local`] starts (radians, about −28°): far from
/// every angle a case is likely to give exactly (0°, ±30°, ±45°, ±60°).
const FOLD_START: f64 = -0.4853981633974483;

/// Beyond this (2⁵³) not every integer is a double: a loop whose points are all one point
/// there has most likely collapsed in the caller's numbers, and is refused as too small.
const COLLAPSE_MAGNITUDE: f64 = 9007199254740992.0;
/// A hole orients a circular outer loop when it lies this far (relative to the radius) off
/// its centre: nearer, round-off of the caller's numbers would turn the frame visibly.
const ANCHOR_REL: f64 = 1e-3;
/// A loop smaller than this across has areas below the smallest double (scale² underflows).
pub const MIN_EXTENT: f64 = 1e-150;
/// A local loop whose area (× k²) differs from the caller's by more than this fraction is
/// another shape: rounding every number to the quantum moves a loop by less than a quantum
/// (its area by its length × 2^-32 of the domain's size, ~1e-9 of a unit loop's), so only a
/// part thinner than the quantum (a spike, a sliver, a very flat ellipse arc, whose shape its
/// rotation rounded by 4e-12 rad already turns) changes it by a hundredth, or flips its
/// orientation (fuzz/regressions/svg_domain_long_thin_arc_flips_local_orientation).
const KEPT_AREA_REL: f64 = 1e-2;

/// The similarity from local to the caller's coordinates, T(p) = c + k·R(φ)·p, with
/// c = anchor + offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// a: one of the caller's own points, which every local number is a difference with.
    pub anchor: Point,
    /// c − a: where the local origin sits, from the anchor.
    pub offset: Point,
    /// k: one local unit in the caller's units.
    pub scale: f64,
    /// φ, radians.
    pub angle: f64,
}

impl Default for Frame {
    fn default() -> Self {
        Frame::identity()
    }
}

impl Frame {
    /// T = identity.
    pub fn identity() -> Frame {
        Frame {
            anchor: [0.0, 0.0],
            offset: [0.0, 0.0],
            scale: 1.0,
            angle: 0.0,
        }
    }
    /// The frame of a part already at the origin and of unit size: nothing to map.
    pub fn is_identity(&self) -> bool {
        *self == Frame::identity()
    }

    /// The frame of a domain spec, after checking that every loop can be represented.
    pub fn of_domain(spec: &DomainSpec) -> Result<Frame> {
        let mut outlines = Vec::with_capacity(1 + spec.holes.len());
        for (k, ls) in std::iter::once(&spec.outer).chain(&spec.holes).enumerate() {
            let label = loop_label(k);
            let shape = Outline::of(ls).map_err(|e| e.context(&label))?;
            shape.check_representable(&label)?;
            outlines.push(shape);
        }
        let outer = &outlines[0];
        let (anchor, relative) = (outer.anchor, &outer.relative);
        let n = relative.len() as f64;
        let sum = relative
            .iter()
            .fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
        let offset = match outer.radius {
            Some(_) => [0.0, 0.0],
            None => [sum[0] / n, sum[1] / n],
        };
        let scale = outer.radius.unwrap_or_else(|| {
            relative
                .iter()
                .map(|&p| dist(p, offset))
                .fold(0.0, f64::max)
        });
        let start = relative[0];
        let angle = match outer.radius {
            // A circle has no direction of its own: the first hole clearly off its centre
            // gives one (its centre, or its first vertex), else there is none to follow.
            Some(r) => outlines[1..]
                .iter()
                .map(|h| sub(h.anchor, anchor))
                .find(|&a| a[0].hypot(a[1]) > ANCHOR_REL * r)
                .map_or(0.0, |a| a[1].atan2(a[0])),
            None => relative
                .iter()
                .find(|&&p| p != start)
                .map_or(0.0, |p| (p[1] - start[1]).atan2(p[0] - start[0])),
        };
        if !(scale > 0.0 && scale.is_finite()) {
            return Err(Error::input("outer loop has no extent"));
        }
        Ok(Frame {
            anchor,
            offset,
            scale,
            angle,
        })
    }

    /// T(p): local to the caller's coordinates.
    #[inline]
    pub fn to_user(self, p: Point) -> Point {
        if self.is_identity() {
            return p;
        }
        let w = self.from_anchor(p);
        [self.anchor[0] + w[0], self.anchor[1] + w[1]]
    }
    /// T(p) − a: a point as the caller's offset from the anchor, where anchored expressions
    /// ([`Expr::anchored`](crate::Expr::anchored)) take it (T(p) itself for the identity).
    #[inline]
    pub fn from_anchor(self, p: Point) -> Point {
        if self.is_identity() {
            return p;
        }
        let q = rotate(scale(p, self.scale), self.angle);
        [self.offset[0] + q[0], self.offset[1] + q[1]]
    }
    /// T⁻¹(p), not rounded.
    #[inline]
    pub fn to_local(self, p: Point) -> Point {
        if self.is_identity() {
            return p;
        }
        scale(
            rotate(sub(sub(p, self.anchor), self.offset), -self.angle),
            1.0 / self.scale,
        )
    }
    /// T⁻¹(p) rounded to `GEOMETRY_QUANTUM`.
    pub fn point_to_local(&self, p: Point) -> Point {
        let q = self.to_local(p);
        [snap(q[0], GEOMETRY_QUANTUM), snap(q[1], GEOMETRY_QUANTUM)]
    }
    /// A length of the frame in the caller's units (× k).
    pub fn length_to_user(&self, l: f64) -> f64 {
        l * self.scale
    }
    /// A caller's length in the frame (÷ k).
    pub fn length_to_local(&self, l: f64) -> f64 {
        l / self.scale
    }
    /// A cross angle (radians) of the caller's axes in the local frame: turned by −φ, folded
    /// into one quarter turn (a cross repeats every quarter turn) and rounded. The quarter
    /// turn starts at `FOLD_START`, not at a round angle: a field that points exactly along
    /// a fold (the vortex's diagonals are at 45°) would fold to either end by round-off.
    pub fn angle_to_local(&self, a: f64) -> f64 {
        let q = std::f64::consts::FRAC_PI_2;
        let folded = (a - self.angle - FOLD_START).rem_euclid(q) + FOLD_START;
        snap(folded, (-ANGLE_BITS as f64).exp2())
    }
    /// A cross angle of the frame as the caller's (+ φ).
    pub fn angle_to_user(&self, a: f64) -> f64 {
        a + self.angle
    }
    /// A size of the caller's (a length) in the local frame, rounded to `SIZE_BITS`.
    pub fn size_to_local(&self, d: f64) -> f64 {
        snap_relative(d / self.scale, SIZE_BITS)
    }
    /// A vector of the caller's axes in the local frame, its length and angle rounded.
    pub fn vector_to_local(&self, v: Point) -> Point {
        let (m, a) = (v[0].hypot(v[1]), v[1].atan2(v[0]));
        if !(m.is_finite() && a.is_finite()) || m == 0.0 {
            return v;
        }
        let (m, a) = (snap_relative(m, ANGLE_BITS), self.angle_to_local(a));
        [m * a.cos(), m * a.sin()]
    }

    /// The domain spec in the local frame, every number rounded (`GEOMETRY_QUANTUM`).
    pub fn local_domain(&self, spec: &DomainSpec) -> Result<DomainSpec> {
        let map = |k: usize, ls: &LoopSpec| -> Result<LoopSpec> {
            Ok(match ls {
                // Curve by curve, so that a circle is cut into its quarter arcs in the local
                // frame, where a turned part's circle is cut at the same places.
                LoopSpec::Chain(chain) => LoopSpec::Chain(
                    chain
                        .iter()
                        .map(|u| {
                            Ok(CurveUse {
                                spec: self.local_curve(&u.spec)?,
                                ..u.clone()
                            })
                        })
                        .collect::<Result<_>>()
                        .map_err(|e| e.context(&loop_label(k)))?,
                ),
                LoopSpec::Polygon(pts) => {
                    LoopSpec::Polygon(pts.iter().map(|&p| self.point_to_local(p)).collect())
                }
                LoopSpec::Circle { center, radius } => LoopSpec::Circle {
                    center: self.point_to_local(*center),
                    radius: snap(self.length_to_local(*radius), GEOMETRY_QUANTUM),
                },
                LoopSpec::Svg(data) => LoopSpec::Svg(
                    self.local_svg(data)
                        .map_err(|e| e.context(&loop_label(k)))?,
                ),
            })
        };
        Ok(DomainSpec {
            outer: map(0, &spec.outer)?,
            holes: spec
                .holes
                .iter()
                .enumerate()
                .map(|(i, h)| map(i + 1, h))
                .collect::<Result<_>>()?,
            corners: spec.corners,
        })
    }

    /// A named curve in the local frame, every number rounded as a loop's are.
    pub fn local_curve(&self, c: &CurveSpec) -> Result<CurveSpec> {
        Ok(match c {
            CurveSpec::Polyline(pts) => {
                CurveSpec::Polyline(pts.iter().map(|&p| self.point_to_local(p)).collect())
            }
            CurveSpec::Circle { center, radius } => CurveSpec::Circle {
                center: self.point_to_local(*center),
                radius: snap(self.length_to_local(*radius), GEOMETRY_QUANTUM),
            },
            CurveSpec::Svg(data) => CurveSpec::Svg(self.local_svg(data)?),
        })
    }

    /// SVG path data with every point in the local frame, all commands absolute (H and V
    /// become L: they are not horizontal or vertical once turned), one command for each
    /// command of `data`, so messages still count commands as the caller wrote them.
    fn local_svg(&self, data: &str) -> Result<String> {
        map_svg(
            data,
            |p| self.point_to_local(p),
            |from, end, radii, rotation_deg| {
                let radii = reaching_radii(from, end, radii, rotation_deg);
                // A zero radius makes the arc a straight line (SVG F.6.2), and stays zero:
                // snapped it would become a tiny radius that F.6.6 scales up to a vast
                // ellipse. Snapping never sends a radius that is not zero to zero.
                let r = radii.map(|r| {
                    if r == 0.0 {
                        0.0
                    } else {
                        snap(self.length_to_local(r), GEOMETRY_QUANTUM)
                    }
                });
                // Folded to [−180°, 180°) before rounding, so that a turn by a whole
                // revolution more or less gives the same number.
                let turned = rotation_deg - self.angle.to_degrees();
                let rot = snap((turned + 180.0).rem_euclid(360.0) - 180.0, GEOMETRY_QUANTUM);
                (r, rot)
            },
        )
    }

    /// Refuse a loop whose local copy is not the caller's shape: `user` are its curves in the
    /// caller's numbers, `local` in the frame's (both in the input's order), `zero_area_rel`
    /// the domain's "no area" threshold (|area| over extent²). Orientation and area are the
    /// caller's to decide: a loop of no area by the caller's numbers has none, whatever area
    /// the rounding gave its local copy (fuzz/regressions/domain_far_point_flips_local_orientation),
    /// and a local copy whose area differs by more than [`KEPT_AREA_REL`] is another loop.
    /// Called before the local build, which would otherwise refuse, if at all, for what the
    /// rounding did (a crossing it made) rather than for what the caller gave.
    pub(crate) fn check_loop_kept(
        &self,
        label: &str,
        user: &[Curve],
        local: &[Curve],
        zero_area_rel: f64,
    ) -> Result<()> {
        let user_area = self.area_about_centre(user);
        let local_area: f64 =
            local.iter().map(|c| c.area_term()).sum::<f64>() * self.scale * self.scale;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for (a, b) in user.iter().map(|c| c.bbox()) {
            lo = [lo[0].min(a[0]), lo[1].min(a[1])];
            hi = [hi[0].max(b[0]), hi[1].max(b[1])];
        }
        let size = dist(lo, hi);
        if !(user_area.is_finite() && local_area.is_finite() && size.is_finite()) {
            // The loop's own checks say what is not finite.
            return Ok(());
        }
        let no_area = zero_area_rel * size * size;
        if user_area.abs() <= no_area {
            // Of no area as given: the local build says so, or why (a figure 8 crosses
            // itself), if the local copy has none either.
            return if local_area.abs() <= no_area {
                Ok(())
            } else {
                Err(Error::input(format!("{label} has zero area")))
            };
        }
        if (local_area - user_area).abs() > KEPT_AREA_REL * user_area.abs() {
            let quantum = self.length_to_user(GEOMETRY_QUANTUM);
            return Err(Error::input(format!(
                "{label} has parts thinner than the local frame resolves: its area is \
                 {user_area:.3e} as given but {local_area:.3e} with its numbers rounded to the \
                 frame's resolution, {quantum:.1e}; a spike, sliver or very flat ellipse arc \
                 that thin cannot be represented (widen it, or draw a flat arc as a line)"
            )));
        }
        Ok(())
    }

    /// The signed area of a loop of the caller's `curves`, taken about the frame's centre so
    /// that far from the origin no large products cancel.
    pub(crate) fn area_about_centre(&self, curves: &[Curve]) -> f64 {
        let about = |p: Point| sub(sub(p, self.anchor), self.offset);
        curves
            .iter()
            .map(|curve| {
                let shape = match &curve.shape {
                    CurveShape::Line { a, b } => CurveShape::Line {
                        a: about(*a),
                        b: about(*b),
                    },
                    CurveShape::Arc {
                        center,
                        radii,
                        rotation,
                        start,
                        sweep,
                    } => CurveShape::Arc {
                        center: about(*center),
                        radii: *radii,
                        rotation: *rotation,
                        start: *start,
                        sweep: *sweep,
                    },
                    CurveShape::Quadratic { p } => CurveShape::Quadratic { p: p.map(about) },
                    CurveShape::Cubic { p } => CurveShape::Cubic { p: p.map(about) },
                };
                Curve::new(shape).area_term()
            })
            .sum()
    }

    /// A message of the local pipeline with every point "(x, y)" in the caller's coordinates.
    pub fn user_message(&self, msg: &str) -> String {
        if self.is_identity() {
            return msg.to_string();
        }
        rewrite_points(msg, self.scale, |p| self.to_user(p))
    }
    /// `e` with the points and lengths its message gives in local numbers in the caller's.
    pub fn user_error(&self, e: Error) -> Error {
        match e {
            Error::Input(m) => Error::Input(self.user_message(&m)),
            Error::Mesh(m) => Error::Mesh(self.user_message(&m)),
            Error::Cancelled => Error::Cancelled,
        }
    }
}

/// Rounding grids sit this fraction of a step off the multiples of the step (and relative
/// rounding changes step this factor off the powers of two): a round number, which has few
/// binary digits, never lies on a rounding boundary then, where round-off would send it to
/// either side (the vortex's vector length at a diagonal node is such a number).
const GRID_OFFSET: f64 = 0.3;
const STEP_OFFSET: f64 = 1.3;

/// An SVG arc's radii scaled up as F.6.6 does when they are too small to reach from `from` to
/// `to`, in the caller's numbers: radii far below the local quantum would otherwise all snap
/// to the same value, and the ellipse the reader scales them up to would lose its proportions.
/// Radii that reach, are zero, or cannot be scaled in double precision are kept as given.
fn reaching_radii(from: Point, to: Point, radii: [f64; 2], rotation_deg: f64) -> [f64; 2] {
    let [rx, ry] = radii.map(f64::abs);
    if rx == 0.0 || ry == 0.0 {
        return radii;
    }
    let h = rotate(scale(sub(from, to), 0.5), -rotation_deg.to_radians());
    let reach = (h[0] / rx).hypot(h[1] / ry);
    let scaled = [rx * reach, ry * reach];
    if reach > 1.0 && scaled.iter().all(|r| r.is_finite()) {
        scaled
    } else {
        radii
    }
}

/// `x` rounded to the grid (N + [`GRID_OFFSET`])·q, q a power of two.
fn snap(x: f64, q: f64) -> f64 {
    ((x / q - GRID_OFFSET).round() + GRID_OFFSET) * q
}

/// `x` rounded to about `bits` significant bits.
fn snap_relative(x: f64, bits: i32) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    let q = ((STEP_OFFSET * x.abs()).log2().floor() - bits as f64 + 1.0).exp2();
    snap(x, q)
}

/// What the frame needs of one loop spec: an anchor (one of the caller's own points: the
/// loop's first, or a circle's centre), its vertices as differences with the anchor (and for
/// a circle its radius), and every point that bounds it, in the caller's coordinates.
struct Outline {
    anchor: Point,
    relative: Vec<Point>,
    bounds: Vec<Point>,
    radius: Option<f64>,
}

impl Outline {
    fn of(ls: &LoopSpec) -> Result<Outline> {
        let absolute = Outline::of_written(ls)?;
        let LoopSpec::Chain(chain) = ls else {
            return Ok(absolute);
        };
        // A chain's vertices are the ends of its pieces, which for an arc are computed from
        // its centre and would carry the round-off of the caller's magnitudes: they are
        // computed from the curves moved to the anchor instead.
        let first = chain
            .first()
            .ok_or_else(|| Error::input("loop has no curves"))?;
        let anchor = written_start(&first.spec, first.reversed)?;
        let moved = chain
            .iter()
            .map(|u| {
                Ok(CurveUse {
                    spec: curve_from(&u.spec, anchor)?,
                    ..u.clone()
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let near = Outline::of_written(&LoopSpec::Svg(chain_svg(&moved)?))?;
        Ok(Outline {
            anchor,
            relative: near
                .relative
                .iter()
                .map(|p| [near.anchor[0] + p[0], near.anchor[1] + p[1]])
                .collect(),
            ..absolute
        })
    }

    /// [`of`](Self::of) of the loop as written: a chain as the path of its pieces.
    fn of_written(ls: &LoopSpec) -> Result<Outline> {
        match ls {
            LoopSpec::Chain(chain) => Outline::of_written(&LoopSpec::Svg(chain_svg(chain)?)),
            LoopSpec::Polygon(pts) => {
                if let Some(i) = pts
                    .iter()
                    .position(|p| !(p[0].is_finite() && p[1].is_finite()))
                {
                    return Err(Error::input(format!(
                        "polygon point {} is not finite",
                        i + 1
                    )));
                }
                let anchor = *pts
                    .first()
                    .ok_or_else(|| Error::input("polygon has no points"))?;
                Ok(Outline {
                    anchor,
                    relative: pts.iter().map(|&p| sub(p, anchor)).collect(),
                    bounds: pts.clone(),
                    radius: None,
                })
            }
            LoopSpec::Circle { center, radius } => {
                if !(center[0].is_finite() && center[1].is_finite() && radius.is_finite()) {
                    return Err(Error::input("circle centre and radius must be finite"));
                }
                if *radius <= 0.0 {
                    return Err(Error::input(format!(
                        "circle radius must be > 0, not {radius}"
                    )));
                }
                let r = *radius;
                Ok(Outline {
                    anchor: *center,
                    relative: vec![[r, 0.0]],
                    bounds: vec![
                        [center[0] - r, center[1] - r],
                        [center[0] + r, center[1] + r],
                    ],
                    radius: Some(r),
                })
            }
            LoopSpec::Svg(data) => {
                let (mut vertices, mut bounds) = (Vec::new(), Vec::new());
                walk_svg(data, |seg| {
                    let (end, controls): (Option<Point>, Vec<Point>) = match seg {
                        Segment::Move(p) | Segment::Line(p) | Segment::SmoothQuadratic(p) => {
                            (Some(p), vec![])
                        }
                        Segment::Cubic(a, b, p) => (Some(p), vec![a, b]),
                        Segment::SmoothCubic(b, p) => (Some(p), vec![b]),
                        Segment::Quadratic(a, p) => (Some(p), vec![a]),
                        Segment::Arc { radii, end, .. } => {
                            (Some(end), vec![[end[0] + radii[0], end[1] + radii[1]]])
                        }
                        Segment::Close => (None, vec![]),
                    };
                    for p in end.iter().chain(&controls) {
                        if !(p[0].is_finite() && p[1].is_finite()) {
                            return Err(Error::input("SVG path has a non-finite number"));
                        }
                    }
                    vertices.extend(end);
                    bounds.extend(end);
                    bounds.extend(controls);
                    Ok(())
                })?;
                let Some(&anchor) = vertices.first() else {
                    return Err(Error::input("SVG path is empty"));
                };
                Ok(Outline {
                    anchor,
                    relative: vertices.iter().map(|&p| sub(p, anchor)).collect(),
                    bounds,
                    radius: None,
                })
            }
        }
    }

    /// Refuse a loop double precision cannot hold: coordinates so large that their squares
    /// overflow, or a loop so small for its distance from the origin that its points are
    /// a few ulps apart.
    fn check_representable(&self, label: &str) -> Result<()> {
        let magnitude = self
            .bounds
            .iter()
            .fold(0.0f64, |m, p| m.max(p[0].abs()).max(p[1].abs()));
        if magnitude > MAX_COORDINATE {
            return Err(Error::input(format!(
                "{label}: coordinates up to {magnitude:.3e} are beyond {MAX_COORDINATE:.0e}, \
                 where squared lengths overflow double precision (scale the case down)"
            )));
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &self.bounds {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        // A circle's extent is its diameter as given: below the centre's ulp its bounds round
        // to one point, which for a polygon the loop's own check reports, but a circle has no
        // points to count and its local copy is sound.
        let extent = self
            .radius
            .map_or((hi[0] - lo[0]).max(hi[1] - lo[1]), |r| 2.0 * r);
        if extent == 0.0 && magnitude < COLLAPSE_MAGNITUDE {
            // One point as written: the loop's own check says so ("polygon has 1 distinct
            // point(s)").
            return Ok(());
        }
        if extent <= MIN_EXTENT_REL * magnitude {
            return Err(Error::input(format!(
                "{label} is too small for where it is: {extent:.3e} across at {magnitude:.3e} \
                 from the origin, finer than double precision can resolve there (its size \
                 must be at least {MIN_EXTENT_REL:.0e} of its distance from the origin; \
                 move the case nearer the origin)"
            )));
        }
        if extent < MIN_EXTENT {
            return Err(Error::input(format!(
                "{label} is {extent:.3e} across, below {MIN_EXTENT:.0e}, where squared lengths \
                 underflow double precision (scale the case up)"
            )));
        }
        Ok(())
    }
}

/// SVG path data with every point mapped by `point` and every arc's radii and rotation by
/// `arc(from, end, radii, rotation_deg)`, all commands absolute (H and V become L), one
/// command for each command of `data`.
fn map_svg(
    data: &str,
    point: impl Fn(Point) -> Point,
    arc: impl Fn(Point, Point, [f64; 2], f64) -> ([f64; 2], f64),
) -> Result<String> {
    use std::fmt::Write;
    let mut out = String::new();
    let pt = |out: &mut String, p: Point| {
        let q = point(p);
        let _ = write!(out, " {:?} {:?}", q[0], q[1]);
    };
    walk_svg(data, |seg| {
        match seg {
            Segment::Move(p) => {
                out.push_str(" M");
                pt(&mut out, p);
            }
            Segment::Line(p) => {
                out.push_str(" L");
                pt(&mut out, p);
            }
            Segment::Cubic(c1, c2, p) => {
                out.push_str(" C");
                pt(&mut out, c1);
                pt(&mut out, c2);
                pt(&mut out, p);
            }
            Segment::SmoothCubic(c2, p) => {
                out.push_str(" S");
                pt(&mut out, c2);
                pt(&mut out, p);
            }
            Segment::Quadratic(c, p) => {
                out.push_str(" Q");
                pt(&mut out, c);
                pt(&mut out, p);
            }
            Segment::SmoothQuadratic(p) => {
                out.push_str(" T");
                pt(&mut out, p);
            }
            Segment::Arc {
                from,
                radii,
                rotation_deg,
                large_arc,
                sweep,
                end,
            } => {
                let (r, rot) = arc(from, end, radii, rotation_deg);
                let _ = write!(
                    out,
                    " A {:?} {:?} {:?} {} {}",
                    r[0], r[1], rot, large_arc as u8, sweep as u8
                );
                pt(&mut out, end);
            }
            Segment::Close => out.push_str(" Z"),
        }
        Ok(())
    })?;
    Ok(out)
}

/// The point a named curve is written from (its last point if `reversed`; a circle's centre),
/// in the caller's own numbers.
fn written_start(spec: &CurveSpec, reversed: bool) -> Result<Point> {
    let pick = |pts: &[Point]| -> Option<Point> {
        if reversed {
            pts.last().copied()
        } else {
            pts.first().copied()
        }
    };
    let start = match spec {
        CurveSpec::Polyline(pts) => pick(pts),
        CurveSpec::Circle { center, .. } => Some(*center),
        CurveSpec::Svg(data) => {
            let mut ends = Vec::new();
            walk_svg(data, |seg| {
                ends.extend(seg.end());
                Ok(())
            })?;
            pick(&ends)
        }
    };
    start.ok_or_else(|| Error::input("a curve of the loop has no points"))
}

/// A named curve moved by −`a`, its numbers otherwise as written: a part and the same part
/// moved by a translation its numbers hold exactly give the same differences.
fn curve_from(spec: &CurveSpec, a: Point) -> Result<CurveSpec> {
    Ok(match spec {
        CurveSpec::Polyline(pts) => CurveSpec::Polyline(pts.iter().map(|&p| sub(p, a)).collect()),
        CurveSpec::Circle { center, radius } => CurveSpec::Circle {
            center: sub(*center, a),
            radius: *radius,
        },
        CurveSpec::Svg(data) => {
            CurveSpec::Svg(map_svg(data, |p| sub(p, a), |_, _, r, rot| (r, rot))?)
        }
    })
}

/// One SVG command with its points absolute, in the caller's coordinates.
enum Segment {
    Move(Point),
    Line(Point),
    Cubic(Point, Point, Point),
    SmoothCubic(Point, Point),
    Quadratic(Point, Point),
    SmoothQuadratic(Point),
    Arc {
        /// The current point, where the arc starts.
        from: Point,
        radii: [f64; 2],
        rotation_deg: f64,
        large_arc: bool,
        sweep: bool,
        end: Point,
    },
    Close,
}

impl Segment {
    /// Where the command ends (None for a close, which ends where its subpath starts).
    fn end(&self) -> Option<Point> {
        match self {
            Segment::Move(p)
            | Segment::Line(p)
            | Segment::Cubic(_, _, p)
            | Segment::SmoothCubic(_, p)
            | Segment::Quadratic(_, p)
            | Segment::SmoothQuadratic(p)
            | Segment::Arc { end: p, .. } => Some(*p),
            Segment::Close => None,
        }
    }
}

/// The commands of SVG path data with relative coordinates resolved as `geometry::svg` does
/// (the first moveto is absolute; Z returns to the subpath's start).
fn walk_svg(data: &str, mut f: impl FnMut(Segment) -> Result<()>) -> Result<()> {
    let (mut cur, mut start) = ([0.0, 0.0], [0.0, 0.0]);
    for seg in PathParser::from(data) {
        let seg = seg.map_err(|e| Error::input(format!("SVG path data is malformed: {e}")))?;
        let base = cur;
        let pt = |abs: bool, x: f64, y: f64| {
            if abs {
                [x, y]
            } else {
                [base[0] + x, base[1] + y]
            }
        };
        let s = match seg {
            PathSegment::MoveTo { abs, x, y } => {
                start = pt(abs, x, y);
                Segment::Move(start)
            }
            PathSegment::LineTo { abs, x, y } => Segment::Line(pt(abs, x, y)),
            PathSegment::HorizontalLineTo { abs, x } => {
                Segment::Line([if abs { x } else { base[0] + x }, base[1]])
            }
            PathSegment::VerticalLineTo { abs, y } => {
                Segment::Line([base[0], if abs { y } else { base[1] + y }])
            }
            PathSegment::CurveTo {
                abs,
                x1,
                y1,
                x2,
                y2,
                x,
                y,
            } => Segment::Cubic(pt(abs, x1, y1), pt(abs, x2, y2), pt(abs, x, y)),
            PathSegment::SmoothCurveTo { abs, x2, y2, x, y } => {
                Segment::SmoothCubic(pt(abs, x2, y2), pt(abs, x, y))
            }
            PathSegment::Quadratic { abs, x1, y1, x, y } => {
                Segment::Quadratic(pt(abs, x1, y1), pt(abs, x, y))
            }
            PathSegment::SmoothQuadratic { abs, x, y } => Segment::SmoothQuadratic(pt(abs, x, y)),
            PathSegment::EllipticalArc {
                abs,
                rx,
                ry,
                x_axis_rotation,
                large_arc,
                sweep,
                x,
                y,
            } => Segment::Arc {
                from: base,
                radii: [rx, ry],
                rotation_deg: x_axis_rotation,
                large_arc,
                sweep,
                end: pt(abs, x, y),
            },
            PathSegment::ClosePath { .. } => Segment::Close,
        };
        cur = s.end().unwrap_or(start);
        f(s)?;
    }
    Ok(())
}

/// `msg` with every "(x, y)" of two numbers replaced by `map`'s point, printed for a scale `k`.
fn rewrite_points(msg: &str, k: f64, map: impl Fn(Point) -> Point) -> String {
    let mut out = String::with_capacity(msg.len());
    let mut rest = msg;
    while let Some(open) = rest.find('(') {
        out.push_str(&rest[..open]);
        let after = &rest[open + 1..];
        let parsed = after.find(')').and_then(|close| {
            let (a, b) = after[..close].split_once(", ")?;
            let p = [a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?];
            Some((p, close))
        });
        match parsed {
            Some((p, close)) => {
                let q = map(p);
                out.push_str(&format!("({}, {})", number(q[0], k), number(q[1], k)));
                rest = &after[close + 1..];
            }
            None => {
                out.push('(');
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// A coordinate to the resolution of the local messages (six decimals of the unit-size local
/// domain): six decimals of the scale `k`, or every digit where fixed notation would be long;
/// trailing zeros dropped, so a point reads as the caller wrote it (`(1, 1)`, `(1.5, 0.5)`).
fn number(x: f64, k: f64) -> String {
    if x.abs() >= 1e15 {
        return format!("{x:e}");
    }
    let decimals = (6.0 - k.log10().floor()).clamp(0.0, 20.0) as usize;
    let fixed = format!("{x:.decimals$}");
    let trimmed = if fixed.contains('.') {
        fixed.trim_end_matches('0').trim_end_matches('.')
    } else {
        &fixed
    };
    match trimmed {
        "-0" => "0".to_string(),
        t => t.to_string(),
    }
}
