//! Loops and the domain: validation at the edge (closed, simple, non-zero area, finite, holes
//! strictly inside the outer loop and apart from each other), then the queries the pipeline
//! asks: area, point-in-domain, distance and nearest point on the boundary, positions by arc
//! length along a loop.

use crate::case::{loop_name, CornerRule, DomainSpec, LoopSpec};
use crate::error::{Error, Result};
use crate::geometry::index::{flatten, Seg, SegIndex};
use crate::geometry::spec::{extent, loop_curves};
use crate::geometry::validate::{self, loop_label, SelfCrossing};
use crate::geometry::{Curve, Frame};
use crate::mesh::{BoundaryPos, Point};
use crate::vec2::{cross, dist, sub};

/// Chord error of the indexing polyline, relative to the bounding-box diagonal: far below
/// any mesh size, so the coarse answers of the index are already nearly exact.
const CHORD_REL: f64 = 1e-5;
/// Loops closer than this (relative to the diagonal) touch: a few chord errors, the finest
/// gap the polyline can tell from contact (inscribed chords of two tangent circles part by
/// up to two chord errors).
const TOUCH_REL: f64 = 4.0 * CHORD_REL;
/// |area| below this fraction of extent² is no area.
const ZERO_AREA_REL: f64 = 1e-12;
/// A loop whose extent is below this fraction of its coordinates' magnitude is finer than the
/// coordinates can resolve: its chord error (CHORD_REL of the extent) would be below one ulp of
/// the coordinates, so the indexing polyline degenerates (a circle of radius 1e-300 centred at
/// x = 6 flattens to points that all round to x = 6). 1e-9 keeps the chord error about 40
/// ulps above round-off, and still admits e.g. a 1 mm feature at 1000 km from the origin.
const MIN_EXTENT_REL: f64 = 1e-9;
/// A point this close (relative to the diagonal) to the boundary is on it: not strictly inside.
const ON_BOUNDARY_REL: f64 = 1e-12;
/// Most candidate chords refined on the exact curves per nearest-point query: beyond this the
/// candidates are all within two chord errors of each other (a point at a circle's centre).
const MAX_REFINE: usize = 8;
/// A nearest point this close (relative to the diagonal) to a curve's end is at the join with
/// the neighbouring curve, where the side of the boundary depends on both curves.
const JOIN_REL: f64 = 1e-9;
/// [`Domain::query_margin`] in chord errors: the nearest point may be missed by about two
/// (the candidate chords are those within two chord errors of the nearest chord, refined on
/// at most `MAX_REFINE` of them), and `contains` trusts the polyline's parity only beyond
/// four chord errors from it (five from the curve). 16 covers both with room to spare and is
/// still 1.6e-4 of the diagonal, far below any cell (a plate_hole cell is about 0.04 of it).
const QUERY_MARGIN_CHORDS: f64 = 16.0;

/// A closed chain of curves, oriented with the domain on its left (outer loop counter-clockwise,
/// holes clockwise, whatever the input's orientation).
///
/// Build it with [`Loop::new`] (it caches the arc length at every join); the fields are public
/// for reading, a changed loop needs a new `Loop`.
/// One closed boundary loop: a chain of exact curves, each starting where the previous ends, with its corners and arc-length positions.
#[derive(Clone, Debug)]
pub struct Loop {
    /// `"outer"`, `"hole_1"`, ...: the name output groups get.
    pub name: String,
    /// The curves in loop order (the domain on the left once built into a [`Domain`]).
    pub curves: Vec<Curve>,
    /// `corner[i]`: the join at the start of `curves[i]` is a corner, by the domain's
    /// [`CornerRule`](crate::CornerRule) (`geometry::is_corner`). Corners get fixed vertex
    /// cells; the other joins are inside a smooth stretch packed by arc length.
    pub corner: Vec<bool>,
    /// `cum[i]`: arc length at the start of `curves[i]`; `cum[n]` is the loop's length.
    cum: Vec<f64>,
}

impl Loop {
    /// A loop of `curves` with its `corner` flags, named `name`.
    pub fn new(name: impl Into<String>, curves: Vec<Curve>, corner: Vec<bool>) -> Loop {
        let mut cum = Vec::with_capacity(curves.len() + 1);
        let mut s = 0.0;
        cum.push(s);
        for c in &curves {
            s += c.length();
            cum.push(s);
        }
        Loop {
            name: name.into(),
            curves,
            corner,
            cum,
        }
    }

    /// Total arc length.
    pub fn length(&self) -> f64 {
        *self.cum.last().unwrap_or(&0.0)
    }
    /// Point at arc length `s` from the loop's start (taken modulo the length).
    pub fn point_at(&self, s: f64) -> Point {
        let (i, t) = self.curve_at(s);
        self.curves.get(i).map_or([f64::NAN; 2], |c| c.point(t))
    }
    /// Unit tangent at arc length `s`, in the loop's direction (domain on the left). At a
    /// corner (s exactly at a join) it is the tangent of the curve that starts there.
    pub fn tangent_at(&self, s: f64) -> Point {
        let (i, t) = self.curve_at(s);
        self.curves.get(i).map_or([1.0, 0.0], |c| c.tangent(t))
    }
    /// Unit tangent at arc length `s` of the outline smoothed over `±w`, where that differs from
    /// the exact tangent (`None` elsewhere, so callers keep the tangent they have): where a kinked smooth
    /// join lies within `w` of `s` — a join that turns by more than round-off
    /// ([`CORNER_ANGLE`](super::spec::CORNER_ANGLE)) but is not a corner, as at the vertices of
    /// a sampled outline under a feature angle — the exact tangent is that of one short side,
    /// so the chord from `s − w` to `s + w` (stopped at the nearest corners) is the outline's
    /// direction. Elsewhere, and on tangent-continuous chains, `None`.
    pub fn smoothed_tangent(&self, s: f64, w: f64) -> Option<Point> {
        let (n, len) = (self.curves.len(), self.length());
        if n < 2 || w.is_nan() || w <= 0.0 || !s.is_finite() || len.is_nan() || len <= 2.0 * w {
            return None;
        }
        let s = s.rem_euclid(len);
        // The joins within w of s, on either side of the loop's start: (arc length, corner).
        let mut joins = Vec::new();
        for shift in [-len, 0.0, len] {
            let first = self.cum[..n].partition_point(|&c| c + shift < s - w);
            for j in first..n {
                let at = self.cum[j] + shift;
                if at > s + w {
                    break;
                }
                joins.push((at, j));
            }
        }
        let (mut lo, mut hi) = (s - w, s + w);
        for &(at, j) in &joins {
            if self.corner.get(j) == Some(&true) {
                if at <= s {
                    lo = lo.max(at);
                } else {
                    hi = hi.min(at);
                }
            }
        }
        let kinked = joins.iter().any(|&(at, j)| {
            at > lo
                && at < hi
                && self.corner.get(j) != Some(&true)
                && super::spec::turn(&self.curves[(j + n - 1) % n], &self.curves[j])
                    > super::spec::CORNER_ANGLE
        });
        let chord = sub(self.point_at(hi), self.point_at(lo));
        let norm = chord[0].hypot(chord[1]);
        (kinked && norm > 0.0).then(|| [chord[0] / norm, chord[1] / norm])
    }
    /// Arc lengths of the corners, ascending. Empty for a smooth loop (a circle).
    pub fn corners(&self) -> Vec<f64> {
        (0..self.curves.len())
            .filter(|&i| self.corner.get(i) == Some(&true))
            .map(|i| self.cum[i])
            .collect()
    }
    /// Which curve (index into `curves`) holds arc length `s`, and the parameter there.
    pub fn curve_at(&self, s: f64) -> (usize, f64) {
        let len = self.length();
        if self.curves.is_empty() || len <= 0.0 || !s.is_finite() {
            return (0, 0.0);
        }
        let s = s.rem_euclid(len);
        let n = self.curves.len();
        let i = self
            .cum
            .partition_point(|&c| c <= s)
            .saturating_sub(1)
            .min(n - 1);
        (i, self.curves[i].param_at_length(s - self.cum[i]))
    }
    /// Exact signed area (positive for counter-clockwise).
    pub fn signed_area(&self) -> f64 {
        self.curves.iter().map(|c| c.area_term()).sum()
    }
    /// Arc length from the loop start to parameter `t` of curve `i`, in [0, length).
    pub fn arc_length_at(&self, i: usize, t: f64) -> f64 {
        let s = self.cum[i] + self.curves[i].length_at(t);
        if s >= self.length() {
            s - self.length()
        } else {
            s
        }
    }
    /// The same loop run the other way, starting at the same point.
    fn reversed(&self) -> Loop {
        let n = self.curves.len();
        let curves = self.curves.iter().rev().map(|c| c.reversed()).collect();
        // New curve j is old curve n-1-j backwards; it starts where old curve n-j started.
        let corner = (0..n).map(|j| self.corner[(n - j) % n]).collect();
        Loop::new(self.name.clone(), curves, corner)
    }
}

/// The nearest boundary point to a query point.
#[derive(Clone, Copy, Debug)]
pub struct BoundaryPoint {
    /// Where it is along the boundary (loop and arc length).
    pub pos: BoundaryPos,
    /// The point itself.
    pub point: Point,
    /// Unit tangent there (domain on the left).
    pub tangent: Point,
    /// Distance from the query point.
    pub distance: f64,
}

/// The domain to mesh: loop 0 is the outer loop, loops 1.. the holes in case order.
#[derive(Clone, Debug)]
pub struct Domain {
    /// Loop 0 is the outer loop (counter-clockwise), loops 1.. the holes (clockwise).
    pub loops: Vec<Loop>,
    index: SegIndex,
    /// Chord error of the indexing polyline (absolute).
    chord: f64,
    bbox: (Point, Point),
    /// From this domain's coordinates to the caller's: the identity for [`Domain::build`],
    /// the local frame for [`Domain::build_in_frame`]. Queries stay in the domain's own
    /// coordinates; the frame only says how to carry their answers to the caller.
    pub frame: Frame,
    /// Each loop's curves in the caller's coordinates, built from the caller's numbers, piece
    /// for piece and in the same direction as `loops` (empty in the identity frame, or where
    /// the pieces do not match): boundary nodes are carried back onto them exactly.
    user_curves: Vec<Vec<Curve>>,
}

/// What the query code needs of a nearest point: where, and which curve and parameter.
struct Nearest {
    loop_id: usize,
    curve: usize,
    t: f64,
    point: Point,
    distance: f64,
}

impl Domain {
    /// [`build`](Self::build) in the local frame of `spec` (see [`Frame`]): the loops moved to
    /// the origin, scaled to unit size and turned to a canonical orientation, so the result
    /// does not depend on where the caller's axes are. Errors speak the caller's coordinates.
    pub fn build_in_frame(spec: &DomainSpec) -> Result<Domain> {
        let spec = &largest_first(spec)?;
        Domain::build_in(spec, Frame::of_domain(spec)?)
    }

    /// [`build_in_frame`](Self::build_in_frame) in a given frame: the regions of one case are
    /// each built in the frame of the whole, so that the curves they share are the same local
    /// curves.
    pub fn build_in(spec: &DomainSpec, frame: Frame) -> Result<Domain> {
        let local = frame.local_domain(spec)?;
        let user_specs = std::iter::once(&spec.outer).chain(&spec.holes);
        let local_specs = std::iter::once(&local.outer).chain(&local.holes);
        // Each loop's curves in the caller's numbers and in the local ones, in the input's
        // order (None where either cannot be made: the build below says why, or the caller's
        // numbers alone cannot make them).
        let pairs: Vec<Option<(Vec<Curve>, Vec<Curve>)>> = user_specs
            .zip(local_specs)
            .map(|(user, local)| {
                let (curves, _) = user_loop_curves(user, &frame).ok()?;
                let (as_given, _) = loop_curves(local, CornerRule::All).ok()?;
                Some((curves, as_given))
            })
            .collect();
        for (k, pair) in pairs.iter().enumerate() {
            if let Some((curves, as_given)) = pair {
                frame.check_loop_kept(&loop_label(k), curves, as_given, ZERO_AREA_REL)?;
            }
        }
        // A polygon's sides between the caller's points at the local sides' ends: where
        // rounding merged neighbouring points in the frame (a side shorter than the quantum),
        // the caller's polygon keeps them and would not match the local sides piece for piece
        // (fuzz/regressions/domain_merged_points_lose_the_callers_area). The local ends are
        // the local points themselves, in order, so each is found by equality.
        let matched_sides = |user: &[Point], local: &[Point], as_given: &[Curve]| {
            use crate::geometry::CurveShape;
            let mut from = 0;
            let mut ends = Vec::with_capacity(as_given.len());
            for c in as_given {
                let CurveShape::Line { a, .. } = c.shape else {
                    return None;
                };
                from += local[from..].iter().position(|&p| p == a)?;
                ends.push(user[from]);
            }
            let n = ends.len();
            let sides = (0..n).map(|i| {
                Curve::new(CurveShape::Line {
                    a: ends[i],
                    b: ends[(i + 1) % n],
                })
            });
            Some(sides.collect::<Vec<_>>())
        };
        let mut domain = Domain::build(&local).map_err(|e| frame.user_error(e))?;
        domain.frame = frame;
        let user_specs = std::iter::once(&spec.outer).chain(&spec.holes);
        let local_specs = std::iter::once(&local.outer).chain(&local.holes);
        domain.user_curves = pairs
            .into_iter()
            .zip(user_specs.zip(local_specs))
            .zip(&domain.loops)
            .map(|((pair, specs), lp)| {
                let Some((curves, as_given)) = pair else {
                    return Vec::new();
                };
                let curves = match specs {
                    (LoopSpec::Polygon(user), LoopSpec::Polygon(local)) => {
                        matched_sides(user, local, &as_given).unwrap_or(curves)
                    }
                    _ => curves,
                };
                if curves.len() != lp.curves.len() || as_given.len() != lp.curves.len() {
                    return Vec::new();
                }
                let n = curves.len();
                // The whole loop, not its first curve: a loop through one point twice has a
                // reversed copy that starts as it does
                // (fuzz/regressions/domain_repeated_point_hides_the_reversal).
                let kept = as_given
                    .iter()
                    .zip(&lp.curves)
                    .all(|(a, b)| a.shape == b.shape);
                if kept {
                    curves
                } else {
                    Loop::new("", curves, vec![false; n]).reversed().curves
                }
            })
            .collect();
        Ok(domain)
    }

    /// [`area`](Self::area) in the caller's units: of the caller's own curves where known
    /// (as exact as their numbers; the local loops are rounded to the frame's quantum), taken
    /// about the frame's centre so that far from the origin no large products cancel.
    pub fn user_area(&self) -> f64 {
        let known = self.user_curves.len() == self.loops.len()
            && self.user_curves.iter().all(|c| !c.is_empty());
        if !known {
            return self.area() * self.frame.scale * self.frame.scale;
        }
        self.user_curves
            .iter()
            .map(|curves| self.frame.area_about_centre(curves))
            .sum()
    }
    /// [`polylines`](Self::polylines) in the caller's coordinates, `tolerance` in their units.
    pub fn user_polylines(&self, tolerance: f64) -> Vec<Vec<Point>> {
        let mut lines = self.polylines(self.frame.length_to_local(tolerance));
        for p in lines.iter_mut().flatten() {
            *p = self.frame.to_user(*p);
        }
        lines
    }
    /// [`bbox`](Self::bbox) in the caller's coordinates: of the caller's curves where known,
    /// else of the polylines at the indexing chord error.
    pub fn user_bbox(&self) -> (Point, Point) {
        if self.frame.is_identity() {
            return self.bbox;
        }
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut grow = |a: Point, b: Point| {
            lo = [lo[0].min(a[0]), lo[1].min(a[1])];
            hi = [hi[0].max(b[0]), hi[1].max(b[1])];
        };
        for k in 0..self.loops.len() {
            match self.user_curves.get(k).filter(|c| !c.is_empty()) {
                Some(curves) => curves.iter().for_each(|c| {
                    let (a, b) = c.bbox();
                    grow(a, b)
                }),
                None => {
                    let chord = self.frame.length_to_user(self.chord);
                    for p in &self.user_polylines(chord)[k] {
                        grow(*p, *p)
                    }
                }
            }
        }
        (lo, hi)
    }
    /// [`contains`](Self::contains) of a point in the caller's coordinates.
    pub fn user_contains(&self, p: Point) -> bool {
        self.contains(self.frame.to_local(p))
    }
    /// [`distance_to_boundary`](Self::distance_to_boundary) of a point in the caller's
    /// coordinates, in the caller's units.
    pub fn user_distance_to_boundary(&self, p: Point) -> f64 {
        self.frame
            .length_to_user(self.distance_to_boundary(self.frame.to_local(p)))
    }
    /// A point of this domain in the caller's coordinates: a boundary point (`pos`) on the
    /// caller's own curves where they are known, any other by the frame.
    pub fn user_point(&self, p: Point, pos: Option<BoundaryPos>) -> Point {
        if let Some(pos) = pos {
            let (l, c, t) = self.curve_at(pos);
            if let Some(curve) = self.user_curves.get(l).and_then(|cs| cs.get(c)) {
                return curve.point(t);
            }
        }
        self.frame.to_user(p)
    }

    /// Build and validate. Errors name the loop (`outer loop`, `hole 2`) and the problem.
    pub fn build(spec: &DomainSpec) -> Result<Domain> {
        let spec = &largest_first(spec)?;
        let mut loops = Vec::with_capacity(1 + spec.holes.len());
        for (k, ls) in std::iter::once(&spec.outer).chain(&spec.holes).enumerate() {
            let label = loop_label(k);
            let (curves, corner) = loop_curves(ls, spec.corners).map_err(|e| e.context(&label))?;
            let mut lp = Loop::new(loop_name(k), curves, corner);
            let pts: Vec<Point> = lp
                .curves
                .iter()
                .flat_map(|c| {
                    let (a, b) = c.bbox();
                    [a, b]
                })
                .collect();
            let size = extent(&pts);
            let area = lp.signed_area();
            if !area.is_finite() || !size.is_finite() {
                return Err(Error::input(format!(
                    "{label}: coordinates are too large to be finite"
                )));
            }
            let magnitude = pts
                .iter()
                .fold(0.0f64, |m, p| m.max(p[0].abs()).max(p[1].abs()));
            if size < MIN_EXTENT_REL * magnitude {
                return Err(Error::input(format!(
                    "{label} is too small for its coordinates: {size:.3e} across at coordinates \
                     of size {magnitude:.3e}, finer than double precision can resolve \
                     (move the domain nearer the origin or scale it up)"
                )));
            }
            if area.abs() <= ZERO_AREA_REL * size * size {
                // A loop that crosses itself can enclose no net area (a symmetric bow-tie, a
                // figure 8): then the crossing is what is wrong with it, and where.
                let (segs, per_loop) = polyline(std::slice::from_ref(&lp), CHORD_REL * size);
                let index = SegIndex::new(segs);
                let crossing = |c: &SelfCrossing| matches!(c, SelfCrossing::Crosses(_));
                if let Some(c) = validate::self_crossing(&index, 0, &per_loop[0], crossing) {
                    return Err(validate::self_crossing_error(&label, c));
                }
                return Err(Error::input(format!("{label} has zero area")));
            }
            // Domain on the left: the outer loop runs counter-clockwise, holes clockwise.
            if (k == 0) != (area > 0.0) {
                lp = lp.reversed();
            }
            loops.push(lp);
        }
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for c in loops.iter().flat_map(|l| &l.curves) {
            let (a, b) = c.bbox();
            lo = [lo[0].min(a[0]), lo[1].min(a[1])];
            hi = [hi[0].max(b[0]), hi[1].max(b[1])];
        }
        let diag = dist(lo, hi);
        let chord = CHORD_REL * diag;
        let (segs, per_loop) = polyline(&loops, chord);
        let index = SegIndex::new(segs);
        validate::check(&index, &per_loop, TOUCH_REL * diag)?;
        Ok(Domain {
            loops,
            index,
            chord,
            bbox: (lo, hi),
            frame: Frame::identity(),
            user_curves: Vec::new(),
        })
    }

    /// (min, max) corners of the bounding box.
    pub fn bbox(&self) -> (Point, Point) {
        self.bbox
    }
    /// Exact area: outer minus holes.
    pub fn area(&self) -> f64 {
        // Holes are clockwise, so their signed areas already subtract.
        self.loops.iter().map(|l| l.signed_area()).sum()
    }
    /// Strictly inside the outer loop and outside every hole.
    pub fn contains(&self, p: Point) -> bool {
        if !p[0].is_finite() || !p[1].is_finite() {
            return false;
        }
        // Farther than a few chord errors from the polyline, the polyline and the curves agree.
        if !self.index.any_within(p, 4.0 * self.chord) {
            return self.index.crossings(p, None) % 2 == 1;
        }
        let Some(n) = self.nearest(p) else {
            return false;
        };
        if n.distance <= ON_BOUNDARY_REL * self.diag() {
            return false;
        }
        let lp = &self.loops[n.loop_id];
        let m = lp.curves.len();
        let c = &lp.curves[n.curve];
        let (v0, v1) = (c.point(0.0), c.point(1.0));
        let near = JOIN_REL * self.diag();
        let (v, inc, out) = if dist(n.point, v0) <= near {
            (
                v0,
                lp.curves[(n.curve + m - 1) % m].tangent(1.0),
                c.tangent(0.0),
            )
        } else if dist(n.point, v1) <= near {
            (
                v1,
                c.tangent(1.0),
                lp.curves[(n.curve + 1) % m].tangent(0.0),
            )
        } else {
            return cross(c.tangent(n.t), sub(p, n.point)) > 0.0;
        };
        // Nearest at a join: one side's half-plane is wrong for a point off a sharp corner, so
        // inside a convex corner means left of both sides, at a reflex corner left of either.
        let d = sub(p, v);
        let (l_in, l_out) = (cross(inc, d) > 0.0, cross(out, d) > 0.0);
        if cross(inc, out) >= 0.0 {
            l_in && l_out
        } else {
            l_in || l_out
        }
    }
    /// [`contains`](Self::contains) at the nodes origin + (i·h, j·h), i < nx, j < ny, row by
    /// row (index j·nx + i): one scanline per row instead of a tree walk per node, and the exact
    /// test only for nodes near the polyline. The same answer as `contains` node by node (the
    /// crossings are computed by the same arithmetic), in a fraction of the time.
    pub fn contains_lattice(&self, origin: Point, h: f64, nx: usize, ny: usize) -> Vec<bool> {
        use rayon::prelude::*;
        let margin = 4.0 * self.chord;
        let mut mask = vec![false; nx * ny];
        if nx == 0 {
            return mask;
        }
        // Rows written in place: collecting a flat_map of per-node closures cost more than
        // the scanline itself (a fifth of graded_square's size-field build).
        mask.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
            let y = origin[1] + j as f64 * h;
            let (xs, near) = self.index.row(y, margin);
            let (mut after, mut next_near) = (0, 0);
            let mut open: Vec<(f64, f64)> = Vec::new();
            for (i, m) in row.iter_mut().enumerate() {
                let p = [origin[0] + i as f64 * h, y];
                // Crossings strictly right of p, as `crossings` counts them.
                while after < xs.len() && xs[after] <= p[0] {
                    after += 1;
                }
                while next_near < near.len() && near[next_near].0 <= p[0] {
                    open.push(near[next_near]);
                    next_near += 1;
                }
                open.retain(|iv| iv.1 >= p[0]);
                *m = if !open.is_empty() || !p[0].is_finite() || !y.is_finite() {
                    self.contains(p)
                } else {
                    (xs.len() - after) % 2 == 1
                };
            }
        });
        mask
    }
    /// Whether the boundary may come within `r` of `p`: never false when it does (a cheap
    /// box-tree test on the indexing polyline, which stays within a chord error of the curves),
    /// so callers skip the exact query only where it cannot matter.
    pub fn maybe_within(&self, p: Point, r: f64) -> bool {
        self.index.any_within(p, r + 2.0 * self.chord)
    }
    /// [`maybe_within`](Self::maybe_within) at the nodes origin + (i·h, j·h), i < nx, j < ny
    /// (index j·nx + i), node k with radius `r(k)` ≤ `r_max`: the same test against the same
    /// chords (the nearest chord's distance, within r(k) + 2 chord errors), but each chord visits
    /// the few nodes near it instead of every node walking the tree; most nodes of a background
    /// grid are far from the boundary (the per-node walks were a sixth of plate_hole's cross
    /// field build).
    pub fn maybe_within_lattice(
        &self,
        origin: Point,
        h: f64,
        (nx, ny): (usize, usize),
        r_max: f64,
        r: impl Fn(usize) -> f64,
    ) -> Vec<bool> {
        let reach = r_max + 2.0 * self.chord;
        let mut nearest = vec![f64::INFINITY; nx * ny];
        // A node range one node wider than the chord's box grown by `reach` on each side, so
        // rounding in the node positions cannot leave out a node the tree walk would find.
        let span = |lo: f64, hi: f64, o: f64, n: usize| {
            let first = ((lo - reach - o) / h).floor() - 1.0;
            let last = ((hi + reach - o) / h).ceil() + 1.0;
            let top = n as f64 - 1.0;
            if !(first <= top && last >= 0.0) {
                return 0..0;
            }
            first.max(0.0) as usize..last.min(top) as usize + 1
        };
        for s in &self.index.segs {
            let xs = span(s.a[0].min(s.b[0]), s.a[0].max(s.b[0]), origin[0], nx);
            for j in span(s.a[1].min(s.b[1]), s.a[1].max(s.b[1]), origin[1], ny) {
                let y = origin[1] + j as f64 * h;
                for i in xs.clone() {
                    let p = [origin[0] + i as f64 * h, y];
                    let d = crate::vec2::point_segment(p, s.a, s.b).0;
                    let k = j * nx + i;
                    nearest[k] = nearest[k].min(d);
                }
            }
        }
        nearest
            .iter()
            .enumerate()
            .map(|(k, &d)| d <= r(k) + 2.0 * self.chord)
            .collect()
    }
    /// A bound on how far the computed boundary distance may exceed the exact one, which also
    /// clears the band near the boundary where `contains` consults the curves. A caller that
    /// knew the computed distance d at some point p (inside) may conclude, for any q reached
    /// from p along a path of length L with d − L − margin ≥ t > 0, that q is inside with a
    /// computed distance ≥ t, without asking: the exact distance is 1-Lipschitz.
    pub fn query_margin(&self) -> f64 {
        QUERY_MARGIN_CHORDS * self.chord
    }
    /// Distance from `p` to the nearest boundary point (any loop).
    pub fn distance_to_boundary(&self, p: Point) -> f64 {
        self.nearest(p).map_or(f64::INFINITY, |n| n.distance)
    }
    /// [`distance_to_boundary`](Self::distance_to_boundary) where the boundary may be within
    /// `r` of `p`, +∞ where the box tree shows it is not ([`maybe_within`](Self::maybe_within)).
    /// For a caller that only compares the distance with `r` the answer is the same, and away
    /// from the boundary it costs no nearest-point query.
    pub fn distance_to_boundary_near(&self, p: Point, r: f64) -> f64 {
        if self.maybe_within(p, r) {
            self.distance_to_boundary(p)
        } else {
            f64::INFINITY
        }
    }
    /// The nearest point on the boundary to p, with its position and tangent.
    pub fn closest_boundary(&self, p: Point) -> BoundaryPoint {
        match self.nearest(p) {
            Some(n) => {
                let lp = &self.loops[n.loop_id];
                BoundaryPoint {
                    pos: BoundaryPos {
                        loop_id: n.loop_id as u32,
                        s: lp.arc_length_at(n.curve, n.t),
                    },
                    point: n.point,
                    tangent: lp.curves[n.curve].tangent(n.t),
                    distance: n.distance,
                }
            }
            None => BoundaryPoint {
                pos: BoundaryPos { loop_id: 0, s: 0.0 },
                point: self.loops[0].point_at(0.0),
                tangent: self.loops[0].tangent_at(0.0),
                distance: f64::INFINITY,
            },
        }
    }
    /// Candidate chords from the index, each refined on its exact curve.
    fn nearest(&self, p: Point) -> Option<Nearest> {
        if !p[0].is_finite() || !p[1].is_finite() {
            return None;
        }
        // A curve point lies within one chord error of its chord, so the true nearest point is
        // on a chord at most two chord errors farther than the nearest chord.
        let cands = self.index.nearest::<MAX_REFINE>(p, 2.0 * self.chord);
        let mut best: Option<Nearest> = None;
        for &(k, _) in cands.as_slice() {
            let s = &self.index.segs[k];
            let c = &self.loops[s.loop_id as usize].curves[s.curve as usize];
            let (_, u) = crate::vec2::point_segment(p, s.a, s.b);
            let (t, d) = c.refine_closest(p, s.t0 + u * (s.t1 - s.t0), s.t0, s.t1);
            if best.as_ref().is_none_or(|b| d < b.distance) {
                best = Some(Nearest {
                    loop_id: s.loop_id as usize,
                    curve: s.curve as usize,
                    t,
                    point: c.point(t),
                    distance: d,
                });
            }
        }
        best
    }
    fn diag(&self) -> f64 {
        dist(self.bbox.0, self.bbox.1)
    }
    /// The point on the exact curve at a boundary position.
    pub fn point_at(&self, pos: BoundaryPos) -> Point {
        self.loops[pos.loop_id as usize].point_at(pos.s)
    }
    /// The point halfway along the boundary between two positions on the same loop (the
    /// shorter way round): where the all-quad split puts a boundary edge's midpoint. Positions
    /// on different loops have no path between them: `a` is returned.
    pub fn midpoint(&self, a: BoundaryPos, b: BoundaryPos) -> BoundaryPos {
        let Some(lp) = self.loops.get(a.loop_id as usize) else {
            return a;
        };
        let len = lp.length();
        if a.loop_id != b.loop_id || len <= 0.0 || !a.s.is_finite() || !b.s.is_finite() {
            return a;
        }
        let d = (b.s - a.s).rem_euclid(len);
        let mid = if d <= 0.5 * len {
            a.s + 0.5 * d
        } else {
            a.s - 0.5 * (len - d)
        };
        BoundaryPos {
            loop_id: a.loop_id,
            s: mid.rem_euclid(len),
        }
    }
    /// Loop index, curve index within the loop, and that curve's parameter, at `pos`.
    pub fn curve_at(&self, pos: BoundaryPos) -> (usize, usize, f64) {
        let (c, t) = self.loops[pos.loop_id as usize].curve_at(pos.s);
        (pos.loop_id as usize, c, t)
    }
    /// Each loop as a closed polyline whose chords stay within `tolerance` of the curves
    /// (for drawing and for coarse spatial indexes). The first point is not repeated at the
    /// end; it starts at the loop's start and runs in the loop's direction. A tolerance that
    /// is not positive or too fine to be meaningful is raised to 1e-12 of the diagonal.
    pub fn polylines(&self, tolerance: f64) -> Vec<Vec<Point>> {
        let floor = 1e-12 * self.diag();
        let tol = if tolerance.is_finite() && tolerance > floor {
            tolerance
        } else {
            floor
        };
        self.loops
            .iter()
            .map(|lp| {
                let mut pts = Vec::new();
                for c in &lp.curves {
                    let ts = flatten(c, tol);
                    pts.extend(ts[..ts.len() - 1].iter().map(|&t| c.point(t)));
                }
                pts
            })
            .collect()
    }
}

/// The loops' chords (each curve flattened to within `chord`), all together and loop by loop.
/// Chords share their end points bit for bit, so each loop's polyline is closed exactly.
fn polyline(loops: &[Loop], chord: f64) -> (Vec<Seg>, Vec<Vec<Seg>>) {
    let mut segs: Vec<Seg> = Vec::new();
    let mut per_loop = Vec::with_capacity(loops.len());
    for (k, lp) in loops.iter().enumerate() {
        let first = segs.len();
        let mut seq = 0;
        for (i, c) in lp.curves.iter().enumerate() {
            let ts = flatten(c, chord);
            for w in ts.windows(2) {
                // Chords share their end points bit for bit, so the polyline is closed
                // exactly even where a curve's computed end misses the next curve's start
                // by round-off (sin 2π ≠ 0): a ray through such a gap would miscount.
                let a = if segs.len() > first {
                    segs[segs.len() - 1].b
                } else {
                    c.point(w[0])
                };
                segs.push(Seg {
                    a,
                    b: c.point(w[1]),
                    loop_id: k as u32,
                    curve: i as u32,
                    seq,
                    t0: w[0],
                    t1: w[1],
                });
                seq += 1;
            }
        }
        if segs.len() > first {
            let start = segs[first].a;
            let last = segs.len() - 1;
            segs[last].b = start;
        }
        per_loop.push(segs[first..].to_vec());
    }
    (segs, per_loop)
}

/// The curves of a loop spec in the caller's coordinates. A circle starts where its local
/// copy does, at local angle 0, which is the caller's angle φ.
fn user_loop_curves(spec: &LoopSpec, frame: &Frame) -> Result<(Vec<Curve>, Vec<bool>)> {
    match spec {
        LoopSpec::Circle { center, radius } => {
            let pi = std::f64::consts::PI;
            let half = |start: f64| {
                Curve::new(crate::geometry::CurveShape::Arc {
                    center: *center,
                    radii: [*radius; 2],
                    rotation: 0.0,
                    start,
                    sweep: pi,
                })
            };
            Ok((
                vec![half(frame.angle), half(frame.angle + pi)],
                vec![false; 2],
            ))
        }
        _ => loop_curves(spec, CornerRule::All),
    }
}

/// The union of a case's regions comes as loops in no particular order (`Case::domain`): the
/// one of largest area is its outer loop. Loops of format 1 stay as written.
pub(crate) fn largest_first(spec: &DomainSpec) -> Result<DomainSpec> {
    let loops: Vec<&LoopSpec> = std::iter::once(&spec.outer).chain(&spec.holes).collect();
    if !loops.iter().any(|l| matches!(l, LoopSpec::Chain(_))) || loops.len() == 1 {
        return Ok(spec.clone());
    }
    let mut areas = Vec::with_capacity(loops.len());
    for (k, l) in loops.iter().enumerate() {
        let (curves, corner) =
            loop_curves(l, spec.corners).map_err(|e| e.context(&loop_label(k)))?;
        areas.push(Loop::new("", curves, corner).signed_area().abs());
    }
    let outer = (0..loops.len())
        .max_by(|&a, &b| areas[a].total_cmp(&areas[b]))
        .unwrap_or(0);
    Ok(DomainSpec {
        outer: loops[outer].clone(),
        holes: (0..loops.len())
            .filter(|&k| k != outer)
            .map(|k| loops[k].clone())
            .collect(),
        corners: spec.corners,
    })
}
