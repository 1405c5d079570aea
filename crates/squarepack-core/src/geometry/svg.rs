//! SVG path data (one closed subpath, y up, every command absolute or relative) into exact
//! curves, through the `svgtypes` parser.
//!
//! `svgtypes::SimplifyingPathParser` would turn arcs into cubic approximations, so the low-level
//! `PathParser` is used and relative coordinates, the S/T reflections and H/V are resolved here.

use svgtypes::{PathParser, PathSegment};

use crate::error::{Error, Result};
use crate::geometry::curve::CurveShape;
use crate::geometry::Curve;
use crate::mesh::Point;
use crate::vec2::{add, dist, rotate, scale, sub};

/// A segment shorter than this fraction of the path's extent is a repeated point, not a piece
/// of boundary: dropped, as the packing cannot place cells on it.
const ZERO_LENGTH_REL: f64 = 1e-12;
/// An unclosed path whose end is this close (relative to the extent) to its start is taken as
/// closed: coordinates written with a few digits less than the start's should not be an error.
const CLOSE_REL: f64 = 1e-9;
/// |area| below this fraction of extent² is no area (a path that runs out and back).
const ZERO_AREA_REL: f64 = 1e-12;

/// The curves of one closed subpath, in path order, enclosing an area. Errors name the command
/// that is wrong.
pub fn parse_svg_loop(data: &str) -> Result<Vec<Curve>> {
    parse(data, true)
}

/// [`parse_svg_loop`] without the area check, for a loop whose zero area the domain explains
/// (a figure 8 encloses none because it crosses itself: that is its error, and where).
pub(crate) fn parse_svg_curves(data: &str) -> Result<Vec<Curve>> {
    parse(data, false)
}

/// The curves of one subpath that need not close (a named curve of format 2: its ends are
/// where it joins the next curve of a loop), in path order.
pub(crate) fn parse_svg_open(data: &str) -> Result<Vec<Curve>> {
    let mut st = read(data)?;
    if !st.moved {
        return Err(Error::input("SVG path is empty"));
    }
    let extent = dist(st.lo, st.hi);
    let curves: Vec<Curve> = std::mem::take(&mut st.shapes)
        .into_iter()
        .map(|(s, _, _)| Curve::new(s))
        .filter(|c| c.length() > ZERO_LENGTH_REL * extent)
        .collect();
    if curves.is_empty() || !extent.is_finite() {
        return Err(Error::input("SVG path has no drawable segment"));
    }
    Ok(curves)
}

fn read(data: &str) -> Result<State> {
    let mut st = State::default();
    for (k, seg) in PathParser::from(data).enumerate() {
        let seg = seg.map_err(|e| Error::input(format!("SVG path data is malformed: {e}")))?;
        st.command(k + 1, seg)?;
    }
    Ok(st)
}

fn parse(data: &str, check_area: bool) -> Result<Vec<Curve>> {
    read(data)?.finish(check_area)
}

#[derive(Default)]
struct State {
    /// (shape, 1-based command number, command letter) for error messages.
    shapes: Vec<(CurveShape, usize, char)>,
    cur: Point,
    start: Point,
    moved: bool,
    closed: bool,
    /// Second control point of the previous C/S, for S's reflection.
    last_cubic: Option<Point>,
    /// Control point of the previous Q/T, for T's reflection.
    last_quad: Option<Point>,
    have_extent: bool,
    lo: Point,
    hi: Point,
}

fn letter(seg: &PathSegment) -> char {
    let (c, abs) = match *seg {
        PathSegment::MoveTo { abs, .. } => ('m', abs),
        PathSegment::LineTo { abs, .. } => ('l', abs),
        PathSegment::HorizontalLineTo { abs, .. } => ('h', abs),
        PathSegment::VerticalLineTo { abs, .. } => ('v', abs),
        PathSegment::CurveTo { abs, .. } => ('c', abs),
        PathSegment::SmoothCurveTo { abs, .. } => ('s', abs),
        PathSegment::Quadratic { abs, .. } => ('q', abs),
        PathSegment::SmoothQuadratic { abs, .. } => ('t', abs),
        PathSegment::EllipticalArc { abs, .. } => ('a', abs),
        PathSegment::ClosePath { abs } => ('z', abs),
    };
    if abs {
        c.to_ascii_uppercase()
    } else {
        c
    }
}

impl State {
    fn command(&mut self, n: usize, seg: PathSegment) -> Result<()> {
        let l = letter(&seg);
        let at = format!("command {n} ({l})");
        if self.closed && matches!(seg, PathSegment::ClosePath { .. }) {
            // A repeated Z draws nothing.
            return Ok(());
        }
        if self.closed {
            return Err(Error::input(format!(
                "SVG path has more than one subpath: {at} follows Z (a loop is one closed subpath)"
            )));
        }
        let base = self.cur;
        let pt = |abs: bool, x: f64, y: f64| if abs { [x, y] } else { add(base, [x, y]) };
        let (mut cubic, mut quad, mut arc_end) = (None, None, None);
        let shape = match seg {
            PathSegment::MoveTo { abs, x, y } => {
                if !self.shapes.is_empty() {
                    return Err(Error::input(format!(
                        "SVG path has more than one subpath: {at} starts a second one"
                    )));
                }
                // The first moveto is absolute even when written `m` (relative to the origin).
                let p = pt(abs, x, y);
                self.check(&at, &[p])?;
                self.cur = p;
                self.start = p;
                self.moved = true;
                self.last_cubic = None;
                self.last_quad = None;
                return Ok(());
            }
            PathSegment::ClosePath { .. } => {
                self.closed = true;
                arc_end = Some(self.start);
                if dist(self.cur, self.start) > 0.0 {
                    Some(CurveShape::Line {
                        a: self.cur,
                        b: self.start,
                    })
                } else {
                    None
                }
            }
            PathSegment::LineTo { abs, x, y } => Some(CurveShape::Line {
                a: base,
                b: pt(abs, x, y),
            }),
            PathSegment::HorizontalLineTo { abs, x } => {
                let x = if abs { x } else { base[0] + x };
                Some(CurveShape::Line {
                    a: base,
                    b: [x, base[1]],
                })
            }
            PathSegment::VerticalLineTo { abs, y } => {
                let y = if abs { y } else { base[1] + y };
                Some(CurveShape::Line {
                    a: base,
                    b: [base[0], y],
                })
            }
            PathSegment::CurveTo {
                abs,
                x1,
                y1,
                x2,
                y2,
                x,
                y,
            } => {
                let (c1, c2) = (pt(abs, x1, y1), pt(abs, x2, y2));
                cubic = Some(c2);
                Some(CurveShape::Cubic {
                    p: [base, c1, c2, pt(abs, x, y)],
                })
            }
            PathSegment::SmoothCurveTo { abs, x2, y2, x, y } => {
                let c1 = self.last_cubic.map_or(base, |c| sub(scale(base, 2.0), c));
                let c2 = pt(abs, x2, y2);
                cubic = Some(c2);
                Some(CurveShape::Cubic {
                    p: [base, c1, c2, pt(abs, x, y)],
                })
            }
            PathSegment::Quadratic { abs, x1, y1, x, y } => {
                let c = pt(abs, x1, y1);
                quad = Some(c);
                Some(CurveShape::Quadratic {
                    p: [base, c, pt(abs, x, y)],
                })
            }
            PathSegment::SmoothQuadratic { abs, x, y } => {
                let c = self.last_quad.map_or(base, |c| sub(scale(base, 2.0), c));
                quad = Some(c);
                Some(CurveShape::Quadratic {
                    p: [base, c, pt(abs, x, y)],
                })
            }
            PathSegment::EllipticalArc {
                abs,
                rx,
                ry,
                x_axis_rotation,
                large_arc,
                sweep,
                x,
                y,
            } => {
                let end = pt(abs, x, y);
                self.check_numbers(&at, &[end, [rx, ry], [x_axis_rotation, 0.0]])?;
                arc_end = Some(end);
                arc_to_center(base, end, rx, ry, x_axis_rotation, large_arc, sweep)
            }
        };
        if !self.moved {
            return Err(Error::input(format!(
                "SVG path must start with M, not {at}"
            )));
        }
        self.last_cubic = cubic;
        self.last_quad = quad;
        if let Some(shape) = shape {
            let pts = extent_points(&shape);
            self.check(&at, &pts)?;
            self.shapes.push((shape, n, l));
        }
        if let Some(end) = self.shapes.last().and_then(|s| end_point(&s.0)).or(arc_end) {
            self.cur = end;
        }
        Ok(())
    }

    /// Every coordinate finite; the extent grows to include the points.
    fn check_numbers(&self, at: &str, pts: &[Point]) -> Result<()> {
        if pts.iter().any(|p| !p[0].is_finite() || !p[1].is_finite()) {
            return Err(Error::input(format!(
                "SVG path: {at} has a non-finite number"
            )));
        }
        Ok(())
    }

    /// Every coordinate finite; the extent grows to include the points.
    fn check(&mut self, at: &str, pts: &[Point]) -> Result<()> {
        self.check_numbers(at, pts)?;
        for p in pts {
            if !self.have_extent {
                self.lo = *p;
                self.hi = *p;
                self.have_extent = true;
            }
            self.lo = [self.lo[0].min(p[0]), self.lo[1].min(p[1])];
            self.hi = [self.hi[0].max(p[0]), self.hi[1].max(p[1])];
        }
        Ok(())
    }

    fn finish(mut self, check_area: bool) -> Result<Vec<Curve>> {
        if !self.moved {
            return Err(Error::input("SVG path is empty"));
        }
        let extent = dist(self.lo, self.hi);
        if !extent.is_finite() {
            return Err(Error::input(
                "SVG path coordinates are too large to compute with",
            ));
        }
        if !self.closed && dist(self.cur, self.start) > CLOSE_REL * extent {
            {
                return Err(Error::input(format!(
                    "SVG path is not closed: it ends at ({}, {}), not at its start ({}, {}); end it with Z",
                    self.cur[0], self.cur[1], self.start[0], self.start[1]
                )));
            }
        }
        // Close the tiny gap exactly: a loop whose last point misses its first by rounding
        // would otherwise carry a sliver segment or a gap into every later step.
        if let Some((last, _, _)) = self.shapes.last_mut() {
            if dist(self.cur, self.start) <= CLOSE_REL * extent {
                set_end(last, self.start);
            }
        }
        let curves: Vec<Curve> = self
            .shapes
            .into_iter()
            .map(|(s, _, _)| Curve::new(s))
            .filter(|c| c.length() > ZERO_LENGTH_REL * extent)
            .collect();
        if curves.len() < 2 {
            return Err(Error::input(format!(
                "SVG path has {} drawable segment(s); a closed loop needs at least 2",
                curves.len()
            )));
        }
        let area: f64 = curves.iter().map(|c| c.area_term()).sum();
        if !area.is_finite() || !extent.is_finite() {
            return Err(Error::input(
                "SVG path coordinates are too large to compute with",
            ));
        }
        if check_area && area.abs() <= ZERO_AREA_REL * extent * extent {
            return Err(Error::input("SVG path encloses no area"));
        }
        Ok(curves)
    }
}

/// Points whose box holds the segment (control points for Béziers, the exact box for arcs).
fn extent_points(s: &CurveShape) -> Vec<Point> {
    match s {
        CurveShape::Line { a, b } => vec![*a, *b],
        CurveShape::Quadratic { p } => p.to_vec(),
        CurveShape::Cubic { p } => p.to_vec(),
        CurveShape::Arc { .. } => {
            let (lo, hi) = Curve::new(s.clone()).bbox();
            vec![lo, hi]
        }
    }
}

fn end_point(s: &CurveShape) -> Option<Point> {
    match s {
        CurveShape::Line { b, .. } => Some(*b),
        CurveShape::Quadratic { p } => Some(p[2]),
        CurveShape::Cubic { p } => Some(p[3]),
        CurveShape::Arc { .. } => None,
    }
}

fn set_end(s: &mut CurveShape, q: Point) {
    match s {
        CurveShape::Line { b, .. } => *b = q,
        CurveShape::Quadratic { p } => p[2] = q,
        CurveShape::Cubic { p } => p[3] = q,
        // The centre form's end is already within round-off of the written end point.
        CurveShape::Arc { .. } => {}
    }
}

/// SVG endpoint arc parameters to centre form (SVG 1.1 implementation notes F.6.5, F.6.6).
/// `None` for identical end points (the spec omits such an arc); a zero radius is a line.
pub(crate) fn arc_to_center(
    p1: Point,
    p2: Point,
    rx: f64,
    ry: f64,
    rotation_deg: f64,
    large_arc: bool,
    sweep: bool,
) -> Option<CurveShape> {
    if p1 == p2 {
        return None;
    }
    let (mut rx, mut ry) = (rx.abs(), ry.abs());
    if rx == 0.0 || ry == 0.0 {
        return Some(CurveShape::Line { a: p1, b: p2 });
    }
    let phi = rotation_deg.to_radians();
    let h = rotate(scale(sub(p1, p2), 0.5), -phi);
    // F.6.6: radii too small to reach between the end points are scaled up just enough.
    let lambda = (h[0] / rx).powi(2) + (h[1] / ry).powi(2);
    if lambda > 1.0 {
        rx *= lambda.sqrt();
        ry *= lambda.sqrt();
    }
    let (rx2, ry2) = (rx * rx, ry * ry);
    let den = rx2 * h[1] * h[1] + ry2 * h[0] * h[0];
    let num = (rx2 * ry2 - den).max(0.0);
    let mut k = if den > 0.0 { (num / den).sqrt() } else { 0.0 };
    if large_arc == sweep {
        k = -k;
    }
    let cp = [k * rx * h[1] / ry, -k * ry * h[0] / rx];
    let center = add(rotate(cp, phi), scale(add(p1, p2), 0.5));
    let u = [(h[0] - cp[0]) / rx, (h[1] - cp[1]) / ry];
    let v = [(-h[0] - cp[0]) / rx, (-h[1] - cp[1]) / ry];
    let start = u[1].atan2(u[0]);
    let mut dtheta = (u[0] * v[1] - u[1] * v[0]).atan2(u[0] * v[0] + u[1] * v[1]);
    let tau = std::f64::consts::TAU;
    if !sweep && dtheta > 0.0 {
        dtheta -= tau;
    } else if sweep && dtheta < 0.0 {
        dtheta += tau;
    }
    Some(CurveShape::Arc {
        center,
        radii: [rx, ry],
        rotation: phi,
        start,
        sweep: dtheta,
    })
}
