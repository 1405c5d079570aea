//! One exact curve piece, parametrised by t ∈ [0, 1], with an arc-length table so that
//! positions along it can be given by length.

use crate::mesh::Point;
use crate::vec2::{add, dist, dot, lerp, norm, rotate, scale, sub};

/// The shape of one boundary piece.
#[derive(Clone, Debug, PartialEq)]
pub enum CurveShape {
    /// The segment from `a` to `b`.
    Line {
        /// Start.
        a: Point,
        /// End.
        b: Point,
    },
    /// Elliptical arc in centre form: point(φ) = c + R(rotation)·(rx cos φ, ry sin φ),
    /// φ = start + t·sweep (sweep signed).
    Arc {
        /// Centre of the ellipse.
        center: Point,
        /// Semi-axes (rx, ry), > 0.
        radii: [f64; 2],
        /// Turn of the x semi-axis from the x axis, radians.
        rotation: f64,
        /// φ at t = 0, radians.
        start: f64,
        /// φ(1) − φ(0), radians, signed (positive counter-clockwise).
        sweep: f64,
    },
    /// Quadratic Bézier with control points `p`.
    Quadratic {
        /// Start, control point, end.
        p: [Point; 3],
    },
    /// Cubic Bézier with control points `p`.
    Cubic {
        /// Start, two control points, end.
        p: [Point; 4],
    },
}

/// Positive abscissae and weights of 10-point Gauss–Legendre on [-1, 1]: exact for degree 19,
/// so the area integrand of a cubic (degree 5) is exact and the smooth speed |B'| of a Bézier
/// piece converges to round-off on a handful of subintervals.
pub(crate) const GL_X: [f64; 5] = [
    0.14887433898163122,
    0.4333953941292472,
    0.6794095682990244,
    0.8650633666889845,
    0.9739065285171717,
];
pub(crate) const GL_W: [f64; 5] = [
    0.2955242247147528,
    0.2692667193099965,
    0.219086362515982,
    0.1494513491505804,
    0.06667134430868814,
];
/// Uniform pieces the adaptive length table starts from: enough that a gentle Bézier never
/// fools the halving test by agreeing with itself by chance.
const INITIAL_PIECES: usize = 8;
/// A table piece is accepted when halving it changes its length by less than this (relative
/// to the whole curve's length): the arc-length accuracy the brief asks for with margin.
const LENGTH_REL_TOL: f64 = 1e-14;
/// Halving depth limit: only reached at a cusp (speed zero with a kink), where the table is
/// already far below the tolerance.
const MAX_DEPTH: u32 = 30;
/// Halving stops everywhere once the length table has this many knots: far more than a smooth
/// curve needs, but an arc of an ellipse 10⁴³ times taller than wide (an SVG arc as written)
/// never meets the tolerance and would otherwise halve to `MAX_DEPTH` everywhere.
const MAX_KNOTS: usize = 1 << 15;
/// Two radii this close (relative) make a circular arc, whose length is closed-form.
const CIRCLE_REL_TOL: f64 = 1e-14;
/// Samples for the global part of `closest` on curves without a closed form.
const CLOSEST_SAMPLES: usize = 32;
/// Newton iterations for the nearest point, from a start already near the answer.
const NEWTON_ITERS: usize = 12;

/// How `length_at` / `param_at_length` are computed.
#[derive(Clone, Debug)]
enum Metric {
    /// Speed is constant in t (lines, circular arcs).
    Uniform,
    /// Breakpoints `knots[i]` in t with cumulative lengths `cum[i]`; each piece is short enough
    /// that one Gauss–Legendre rule on any part of it is exact to round-off.
    Table { knots: Vec<f64>, cum: Vec<f64> },
}

/// A curve piece with its arc-length table.
///
/// The table is built by [`Curve::new`]; `shape` is public for reading, but a changed shape
/// needs a new `Curve` (the cached length would be stale).
#[derive(Clone, Debug)]
pub struct Curve {
    /// What the curve is (read-only in effect: see above).
    pub shape: CurveShape,
    len: f64,
    metric: Metric,
}

impl Curve {
    /// The curve of `shape`, with its arc-length table built.
    pub fn new(shape: CurveShape) -> Curve {
        let mut c = Curve {
            shape,
            len: 0.0,
            metric: Metric::Uniform,
        };
        let uniform = match &c.shape {
            CurveShape::Line { .. } => true,
            CurveShape::Arc { radii, .. } => {
                (radii[0] - radii[1]).abs() <= CIRCLE_REL_TOL * radii[0].abs().max(radii[1].abs())
            }
            _ => false,
        };
        if uniform {
            c.len = c.speed(0.5);
        } else {
            let (knots, cum) = c.build_table();
            c.len = *cum.last().unwrap_or(&0.0);
            c.metric = Metric::Table { knots, cum };
        }
        c
    }

    /// Point at parameter t ∈ [0, 1].
    pub fn point(&self, t: f64) -> Point {
        match &self.shape {
            CurveShape::Line { a, b } => lerp(*a, *b, t),
            CurveShape::Arc {
                center,
                radii,
                rotation,
                start,
                sweep,
            } => {
                let phi = start + t * sweep;
                add(
                    *center,
                    rotate([radii[0] * phi.cos(), radii[1] * phi.sin()], *rotation),
                )
            }
            CurveShape::Quadratic { p } => {
                let s = 1.0 - t;
                let w = [s * s, 2.0 * s * t, t * t];
                combine(p, &w)
            }
            CurveShape::Cubic { p } => {
                let s = 1.0 - t;
                let w = [s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t];
                combine(p, &w)
            }
        }
    }

    /// d point / dt.
    pub fn derivative(&self, t: f64) -> Point {
        match &self.shape {
            CurveShape::Line { a, b } => sub(*b, *a),
            CurveShape::Arc {
                radii,
                rotation,
                start,
                sweep,
                ..
            } => {
                let phi = start + t * sweep;
                scale(
                    rotate([-radii[0] * phi.sin(), radii[1] * phi.cos()], *rotation),
                    *sweep,
                )
            }
            CurveShape::Quadratic { p } => {
                let d = [scale(sub(p[1], p[0]), 2.0), scale(sub(p[2], p[1]), 2.0)];
                lerp(d[0], d[1], t)
            }
            CurveShape::Cubic { p } => {
                let d = [sub(p[1], p[0]), sub(p[2], p[1]), sub(p[3], p[2])];
                let s = 1.0 - t;
                scale(combine(&d, &[s * s, 2.0 * s * t, t * t]), 3.0)
            }
        }
    }

    /// d² point / dt².
    pub fn second_derivative(&self, t: f64) -> Point {
        match &self.shape {
            CurveShape::Line { .. } => [0.0, 0.0],
            CurveShape::Arc {
                radii,
                rotation,
                start,
                sweep,
                ..
            } => {
                let phi = start + t * sweep;
                let u = rotate([radii[0] * phi.cos(), radii[1] * phi.sin()], *rotation);
                scale(u, -sweep * sweep)
            }
            CurveShape::Quadratic { p } => scale(add(sub(p[2], scale(p[1], 2.0)), p[0]), 2.0),
            CurveShape::Cubic { p } => {
                let a = add(sub(p[2], scale(p[1], 2.0)), p[0]);
                let b = add(sub(p[3], scale(p[2], 2.0)), p[1]);
                scale(lerp(a, b, t), 6.0)
            }
        }
    }

    /// Unit tangent at t, in the direction of increasing t. Where the derivative vanishes (a
    /// Bézier whose end control point repeats its end point) the chord to a nearby point gives
    /// the direction the curve actually leaves in.
    pub fn tangent(&self, t: f64) -> Point {
        let d = self.derivative(t);
        let n = norm(d);
        if n > 1e-12 * self.len.max(f64::MIN_POSITIVE) {
            return scale(d, 1.0 / n);
        }
        let h = 1e-6;
        let (a, b) = (self.point((t - h).max(0.0)), self.point((t + h).min(1.0)));
        let c = sub(b, a);
        let n = norm(c);
        if n > 0.0 {
            scale(c, 1.0 / n)
        } else {
            [1.0, 0.0]
        }
    }

    fn speed(&self, t: f64) -> f64 {
        norm(self.derivative(t))
    }

    /// ∫ speed over [a, b] by one 10-point Gauss–Legendre rule.
    fn gauss_length(&self, a: f64, b: f64) -> f64 {
        let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
        let mut s = 0.0;
        for (x, w) in GL_X.iter().zip(GL_W) {
            s += w * (self.speed(m - h * x) + self.speed(m + h * x));
        }
        s * h
    }

    fn build_table(&self) -> (Vec<f64>, Vec<f64>) {
        let n = INITIAL_PIECES;
        let pieces: Vec<f64> = (0..n)
            .map(|i| self.gauss_length(i as f64 / n as f64, (i + 1) as f64 / n as f64))
            .collect();
        let rough: f64 = pieces.iter().sum();
        let tol = (LENGTH_REL_TOL * rough).max(f64::MIN_POSITIVE);
        let mut knots = vec![0.0];
        let mut cum = vec![0.0];
        for (i, whole) in pieces.into_iter().enumerate() {
            let (a, b) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
            self.adapt(a, b, whole, tol, 0, &mut knots, &mut cum);
        }
        (knots, cum)
    }

    #[allow(clippy::too_many_arguments)]
    fn adapt(
        &self,
        a: f64,
        b: f64,
        whole: f64,
        tol: f64,
        depth: u32,
        knots: &mut Vec<f64>,
        cum: &mut Vec<f64>,
    ) {
        let m = 0.5 * (a + b);
        let (l, r) = (self.gauss_length(a, m), self.gauss_length(m, b));
        let diff = (l + r - whole).abs();
        // A NaN (non-finite input, rejected later by the domain) must stop the halving too.
        let full = knots.len() >= MAX_KNOTS;
        if depth >= MAX_DEPTH || diff <= tol || diff.is_nan() || full {
            let base = *cum.last().unwrap_or(&0.0);
            knots.push(m);
            cum.push(base + l);
            knots.push(b);
            cum.push(base + l + r);
        } else {
            let sub_tol = (0.5 * tol).max(f64::MIN_POSITIVE);
            self.adapt(a, m, l, sub_tol, depth + 1, knots, cum);
            self.adapt(m, b, r, sub_tol, depth + 1, knots, cum);
        }
    }

    /// Arc length.
    pub fn length(&self) -> f64 {
        self.len
    }

    /// Arc length from t = 0 to t.
    pub fn length_at(&self, t: f64) -> f64 {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        match &self.metric {
            Metric::Uniform => t * self.len,
            Metric::Table { knots, cum } => {
                let i = piece_index(knots, t);
                cum[i] + self.gauss_length(knots[i], t)
            }
        }
    }

    /// The parameter at arc length `s` from the start (clamped to [0, length]).
    pub fn param_at_length(&self, s: f64) -> f64 {
        if self.len <= 0.0 || s.is_nan() || s <= 0.0 {
            return 0.0;
        }
        if s >= self.len {
            return 1.0;
        }
        match &self.metric {
            Metric::Uniform => s / self.len,
            Metric::Table { knots, cum } => {
                let i = piece_index(cum, s);
                let (mut lo, mut hi) = (knots[i], knots[i + 1]);
                let (s0, s1) = (cum[i], cum[i + 1]);
                let mut t = if s1 > s0 {
                    lo + (hi - lo) * (s - s0) / (s1 - s0)
                } else {
                    lo
                };
                // Newton on length(t) = s, kept inside a shrinking bracket so a near-zero speed
                // (a cusp) falls back to bisection instead of jumping out of the piece.
                for _ in 0..50 {
                    let f = s0 + self.gauss_length(knots[i], t) - s;
                    if f.abs() <= 1e-15 * self.len {
                        break;
                    }
                    if f > 0.0 {
                        hi = t;
                    } else {
                        lo = t;
                    }
                    let v = self.speed(t);
                    let next = if v > 0.0 { t - f / v } else { f64::NAN };
                    t = if next > lo && next < hi {
                        next
                    } else {
                        0.5 * (lo + hi)
                    };
                    if hi - lo <= 1e-16 {
                        break;
                    }
                }
                t
            }
        }
    }

    /// Nearest point of the curve to `p`: (t, distance).
    pub fn closest(&self, p: Point) -> (f64, f64) {
        match &self.shape {
            CurveShape::Line { a, b } => {
                let (d, u) = crate::vec2::point_segment(p, *a, *b);
                (u, d)
            }
            CurveShape::Arc {
                center,
                rotation,
                start,
                sweep,
                ..
            } if matches!(self.metric, Metric::Uniform) => {
                let q = rotate(sub(p, *center), -rotation);
                let mut best = self.end_candidate(p);
                if (q[0] != 0.0 || q[1] != 0.0) && *sweep != 0.0 {
                    let psi = q[1].atan2(q[0]);
                    let tau = std::f64::consts::TAU;
                    let delta = ((psi - start) * sweep.signum()).rem_euclid(tau);
                    if delta <= sweep.abs() {
                        let t = delta / sweep.abs();
                        let d = dist(p, self.point(t));
                        if d < best.1 {
                            best = (t, d);
                        }
                    }
                }
                best
            }
            _ => {
                let n = CLOSEST_SAMPLES;
                let ds: Vec<f64> = (0..=n)
                    .map(|i| dist(p, self.point(i as f64 / n as f64)))
                    .collect();
                let mut best = self.end_candidate(p);
                // Refine from every local minimum of the samples: a Bézier can have two
                // competing nearest points, and the coarse best is not always the true one.
                for i in 0..=n {
                    let left = if i > 0 { ds[i - 1] } else { f64::INFINITY };
                    let right = if i < n { ds[i + 1] } else { f64::INFINITY };
                    if ds[i] <= left && ds[i] <= right {
                        let lo = i.saturating_sub(1) as f64 / n as f64;
                        let hi = (i + 1).min(n) as f64 / n as f64;
                        let c = self.refine_closest(p, i as f64 / n as f64, lo, hi);
                        if c.1 < best.1 {
                            best = c;
                        }
                    }
                }
                best
            }
        }
    }

    fn end_candidate(&self, p: Point) -> (f64, f64) {
        let (d0, d1) = (dist(p, self.point(0.0)), dist(p, self.point(1.0)));
        if d0 <= d1 {
            (0.0, d0)
        } else {
            (1.0, d1)
        }
    }

    /// Local nearest point near `t0`, searched within [lo, hi] ⊂ [0, 1]: Newton on
    /// (B(t) − p)·B'(t) = 0, falling back to a Gauss–Newton step where the curve is locally
    /// concave towards p. Returns (t, distance), never worse than the start.
    pub fn refine_closest(&self, p: Point, t0: f64, lo: f64, hi: f64) -> (f64, f64) {
        let (lo, hi) = (lo.clamp(0.0, 1.0), hi.clamp(0.0, 1.0));
        if let Some(t) = self.circle_closest(p, t0) {
            // The angle of p from the centre, clamped to the piece: distance to a circle
            // point grows with the angle away from p's, so this is the exact answer.
            let t = t.clamp(lo, hi);
            let best = (t, dist(p, self.point(t)));
            return [lo, hi].iter().fold(best, |b, &c| {
                let d = dist(p, self.point(c));
                if d < b.1 {
                    (c, d)
                } else {
                    b
                }
            });
        }
        let mut t = t0.clamp(lo, hi);
        for _ in 0..NEWTON_ITERS {
            let r = sub(self.point(t), p);
            let d1 = self.derivative(t);
            let d2 = self.second_derivative(t);
            let f = dot(r, d1);
            let g = dot(d1, d1);
            let fp = g + dot(r, d2);
            let step = if fp > 0.0 {
                f / fp
            } else if g > 0.0 {
                f / g
            } else {
                break;
            };
            let next = (t - step).clamp(lo, hi);
            let done = (next - t).abs() <= 1e-15;
            t = next;
            if done || !t.is_finite() {
                break;
            }
        }
        if !t.is_finite() {
            t = t0.clamp(lo, hi);
        }
        let mut best = (t, dist(p, self.point(t)));
        for c in [t0.clamp(lo, hi), lo, hi] {
            let d = dist(p, self.point(c));
            if d < best.1 {
                best = (c, d);
            }
        }
        best
    }

    /// On a circular arc, the parameter (unclamped, on the turn nearest `t0`) where the ray
    /// from the centre through p meets it: the nearest point, in closed form instead of
    /// Newton's twelve steps of three sines and cosines (a tenth of a plate_hole field build).
    /// `None` for any other curve, or p at the centre.
    fn circle_closest(&self, p: Point, t0: f64) -> Option<f64> {
        let CurveShape::Arc {
            center,
            radii,
            rotation,
            start,
            sweep,
        } = &self.shape
        else {
            return None;
        };
        let r = radii[0].abs().max(radii[1].abs());
        if (radii[0] - radii[1]).abs() > CIRCLE_REL_TOL * r || *sweep == 0.0 {
            return None;
        }
        let (s, c) = rotation.sin_cos();
        let d = sub(p, *center);
        let local = [c * d[0] + s * d[1], -s * d[0] + c * d[1]];
        if local[0] == 0.0 && local[1] == 0.0 {
            return None;
        }
        // phi = start + t·sweep with (r0 cos phi, r1 sin phi) along `local`.
        let phi = (local[1] * radii[0]).atan2(local[0] * radii[1]);
        let near = start + t0 * sweep;
        let turn = std::f64::consts::TAU;
        let phi = phi + ((near - phi) / turn).round() * turn;
        Some((phi - start) / sweep)
    }

    /// The same curve run backwards.
    pub fn reversed(&self) -> Curve {
        let shape = match &self.shape {
            CurveShape::Line { a, b } => CurveShape::Line { a: *b, b: *a },
            CurveShape::Arc {
                center,
                radii,
                rotation,
                start,
                sweep,
            } => CurveShape::Arc {
                center: *center,
                radii: *radii,
                rotation: *rotation,
                start: start + sweep,
                sweep: -sweep,
            },
            CurveShape::Quadratic { p } => CurveShape::Quadratic {
                p: [p[2], p[1], p[0]],
            },
            CurveShape::Cubic { p } => CurveShape::Cubic {
                p: [p[3], p[2], p[1], p[0]],
            },
        };
        // Mirror the table rather than rebuilding it, so a loop and its reverse agree on
        // every length to the last bit.
        let metric = match &self.metric {
            Metric::Uniform => Metric::Uniform,
            Metric::Table { knots, cum } => Metric::Table {
                knots: knots.iter().rev().map(|k| 1.0 - k).collect(),
                cum: cum.iter().rev().map(|c| self.len - c).collect(),
            },
        };
        Curve {
            shape,
            len: self.len,
            metric,
        }
    }
}

fn combine(p: &[Point], w: &[f64]) -> Point {
    let mut r = [0.0, 0.0];
    for (q, k) in p.iter().zip(w) {
        r[0] += q[0] * k;
        r[1] += q[1] * k;
    }
    r
}

/// Index i with `v[i] <= x < v[i+1]` (clamped to a valid piece) in an ascending table.
fn piece_index(v: &[f64], x: f64) -> usize {
    let n = v.len();
    if n < 2 {
        return 0;
    }
    v.partition_point(|&k| k <= x).saturating_sub(1).min(n - 2)
}
