//! The proximity force between two square cells (paper §4.2).
//!
//! Two readings of eq. (3) are kept (method README, "which reading of eq. (3) packs squares"):
//! the L^p distance in the pair's cross frame, whose unit ball is a rounded square, so the only
//! stable neighbour positions are side by side; and the paper's central potential plus four
//! corner sub-potentials.

use crate::fields::metric::{principal, shorter_spacing, spacing_along, Tensor};
use crate::mesh::Point;

/// The bubble force of eq. (1) with k0/l0 taken as 1 (only the shape matters for the
/// equilibrium): repelling for w < 1, attracting for 1 < w ≤ 1.5, zero beyond.
#[inline]
pub fn bubble_force(w: f64) -> f64 {
    if w > BUBBLE_RANGE {
        0.0
    } else {
        1.25 * w * w * w - 2.375 * w * w + 1.125
    }
}

/// Eq. (1): the force vanishes beyond w = 1.5.
pub const BUBBLE_RANGE: f64 = 1.5;

/// Eq. (3): weight of each corner sub-potential. The paper's √2 − 1 pulls weakly to the square
/// positions (lattices a few degrees off the cross); 1.0 holds them to it.
pub const CORNER_WEIGHT: f64 = 1.0;

/// How a pair of cells pushes and pulls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ForceModel {
    /// w = ‖R(−φ)(x_j − x_i)‖_p / l0 in the frame of the pair's mean cross φ.
    LpNorm { p: f64 },
    /// Eq. (3): central potential plus four corner sub-potentials of each cell.
    Corners { weight: f64 },
}

/// One cell as the force sees it: centre, side s (the packing spacing there) and cross angle,
/// with one arm of the cross as the unit vector (cos θ, sin θ) ready for the pair frame. A
/// rectangle (anisotropic sizes) also has its metric, and `side` is then its longer side.
#[derive(Clone, Copy, Debug)]
pub struct CellState {
    pub x: Point,
    pub side: f64,
    pub angle: f64,
    pub arm: Point,
    /// The packing metric (xx, yy, xy) of a rectangle, zeros for a square cell: in single
    /// precision, so a cell fills one 64-byte cache line (the neighbour loops stream them, and
    /// square cells must not pay for rectangles). 7 digits of a metric are sides to 4 ppm.
    metric: [f32; 3],
}

impl CellState {
    /// A square cell of side `side`.
    pub fn new(x: Point, side: f64, angle: f64) -> CellState {
        let (s, c) = angle.sin_cos();
        CellState {
            x,
            side,
            angle,
            arm: [c, s],
            metric: [0.0f32; 3],
        }
    }
    /// A rectangle of the packing metric `m` (its spacings are the packing's, not the mesh's).
    pub fn rectangle(x: Point, angle: f64, m: Tensor) -> CellState {
        let metric = m.map(|v| v as f32);
        // The longer side of the metric as stored, so the search radii bound what it gives.
        let (_, longer, _) = principal(metric.map(f64::from));
        CellState {
            metric,
            ..CellState::new(x, longer, angle)
        }
    }
    /// The packing metric of a rectangle (zeros for a square cell).
    #[inline]
    pub fn metric(&self) -> Tensor {
        self.metric.map(f64::from)
    }
    /// Whether this is a rectangle of a metric.
    #[inline]
    pub fn is_rectangle(&self) -> bool {
        self.metric[0] != 0.0
    }
    /// The shorter side: the unit of a step and of the gaps to the boundary.
    #[inline]
    pub fn short_side(&self) -> f64 {
        if self.is_rectangle() {
            shorter_spacing(self.metric())
        } else {
            self.side
        }
    }
    /// What a pair's force is multiplied by to be a move: a square's force is in units of
    /// its side, a rectangle's already a length.
    #[inline]
    pub fn step_scale(&self) -> f64 {
        if self.is_rectangle() {
            1.0
        } else {
            self.side
        }
    }
    /// The side along the unit vector `arm` (one of the cross's arms).
    #[inline]
    pub fn side_along(&self, arm: Point) -> f64 {
        if self.is_rectangle() {
            spacing_along(self.metric(), arm)
        } else {
            self.side
        }
    }
}

/// The L^p ball of radius 1.5 reaches farthest along its diagonal, at 1.5·2^{1/2 − 1/p} ≤
/// 1.5·√2: pairs farther apart than that (in units of l0) feel no force.
const LP_REACH: f64 = BUBBLE_RANGE * std::f64::consts::SQRT_2;

/// (sin φ, cos φ) of the pair frame, the mean of the two crosses, φ = arg(e^{4iθa} + e^{4iθb}) / 4
/// up to a quarter turn, which neither the L^p norm nor a rectangle's pair of sides tells apart:
/// the bisector of a's arm and the arm of b nearest it (at most 45° off), without trigonometry.
/// The two arms' sum is then at least 2·cos 22.5° long. This is the innermost loop.
#[inline]
fn pair_frame(a: &CellState, b: &CellState) -> (f64, f64) {
    let ([ca, sa], [cb, sb]) = (a.arm, b.arm);
    // cos and sin of θb − θa pick the quarter turn of b's arm nearest a's.
    let (cos_d, sin_d) = (ca * cb + sa * sb, ca * sb - sa * cb);
    let nearest = if cos_d.abs() >= sin_d.abs() {
        if cos_d >= 0.0 {
            [cb, sb]
        } else {
            [-cb, -sb]
        }
    } else if sin_d > 0.0 {
        [sb, -cb]
    } else {
        [-sb, cb]
    };
    let v = [ca + nearest[0], sa + nearest[1]];
    let inv = 1.0 / (v[0] * v[0] + v[1] * v[1]).sqrt();
    (v[1] * inv, v[0] * inv)
}

/// The mean of two crosses: arg(e^{4iθa} + e^{4iθb}) / 4.
#[inline]
pub fn mean_cross(a: f64, b: f64) -> f64 {
    let (sa, ca) = (4.0 * a).sin_cos();
    let (sb, cb) = (4.0 * b).sin_cos();
    let (s, c) = (sa + sb, ca + cb);
    if s * s + c * c < 1e-12 {
        a
    } else {
        s.atan2(c) / 4.0
    }
}

impl ForceModel {
    /// The force on cell `a` from cell `b` (the force on b is its negative): what
    /// [`ForceSum`] adds up pair by pair, and what the tests check it and the force against.
    #[cfg(test)]
    pub fn on(&self, a: &CellState, b: &CellState) -> Point {
        if self.within_reach(a, b) {
            self.on_within_reach(a, b)
        } else {
            [0.0, 0.0]
        }
    }
    /// The force on cell `a` from cell `b`, a pair [`within_reach`](Self::within_reach).
    #[inline]
    fn on_within_reach(&self, a: &CellState, b: &CellState) -> Point {
        if a.is_rectangle() {
            return metric_force(a, b, self.exponent());
        }
        match *self {
            ForceModel::LpNorm { p } => lp_force(a, b, p),
            ForceModel::Corners { weight } => corner_force(a, b, weight),
        }
    }
    /// Whether [`ratio`](Self::ratio)(a, b) < w, rejecting most pairs by their Euclidean
    /// distance first (see [`reach`](Self::reach)): the pair frame is then never built
    /// (population control asks this of every cell's neighbours and four candidate places).
    #[inline]
    pub fn closer_than(&self, a: &CellState, b: &CellState, w: f64) -> bool {
        let r = [b.x[0] - a.x[0], b.x[1] - a.x[1]];
        let reach = self.reach(a.side, b.side, w);
        if r[0] * r[0] + r[1] * r[1] >= reach * reach {
            return false;
        }
        self.ratio(a, b) < w
    }
    /// The Euclidean distance at and beyond which two cells of sides `sa` and `sb` are never
    /// [`closer_than`](Self::closer_than) w: an L^p norm (p ≥ 2) is at least the Euclidean one
    /// over 2^{1/2 − 1/p}. A neighbour search for `closer_than` needs no wider radius than this
    /// with `sb` the largest side around.
    #[inline]
    pub fn reach(&self, sa: f64, sb: f64, w: f64) -> f64 {
        let stretch = match *self {
            // 2^{3/8}, the default exponent's, without powf.
            ForceModel::LpNorm { p: 8.0 } => 1.296_839_554_651_009_6,
            ForceModel::LpNorm { p } if p >= 2.0 => 2f64.powf(0.5 - 1.0 / p),
            ForceModel::LpNorm { .. } => f64::INFINITY,
            ForceModel::Corners { .. } => 1.0,
        };
        // A hair wider than the bound, so rounding can never reject a pair `ratio` accepts.
        (1.0 + 1e-9) * w * stretch * 0.5 * (sa + sb)
    }
    /// The plain distance, in units of l0, beyond which two square cells feel no force, where
    /// the model bounds it cheaply (the default L^8 norm); `None` otherwise.
    #[inline]
    pub fn force_reach(&self) -> Option<f64> {
        match *self {
            ForceModel::LpNorm { p: 8.0 } => Some(L8_REACH),
            _ => None,
        }
    }
    /// Whether a pair's [`ratio`](Self::ratio) is never more than their plain distance over
    /// l0 (for square cells): an L^p norm with p ≥ 2 is at most the Euclidean one, and the
    /// corner model's ratio is the Euclidean one.
    #[inline]
    pub fn euclidean_bounds_ratio(&self) -> bool {
        match *self {
            ForceModel::LpNorm { p } => p >= 2.0,
            ForceModel::Corners { .. } => true,
        }
    }
    /// The pair distance in units of the stable distance (w of eq. 1) under this model.
    #[inline]
    pub fn ratio(&self, a: &CellState, b: &CellState) -> f64 {
        let r = [b.x[0] - a.x[0], b.x[1] - a.x[1]];
        if a.is_rectangle() {
            return metric_norm_grad(a, b, r, self.exponent()).0;
        }
        let l0 = 0.5 * (a.side + b.side);
        match *self {
            ForceModel::LpNorm { p } => pair_distance(r, pair_frame(a, b), l0, p).w(),
            ForceModel::Corners { .. } => r[0].hypot(r[1]) / l0,
        }
    }
}

/// Neighbours within reach whose forces [`ForceSum`] computes together.
const FORCE_BATCH: usize = 8;

/// The force on one cell summed over neighbours offered one by one, in the order offered (so
/// the same sum, bit for bit, as adding each pair's force in turn): the pairs beyond the
/// force's reach are dropped without a branch, the others computed in batches. A neighbour
/// search offers about twice as many cells as feel a force, and a mispredicted reach test
/// between two forces kept the processor from overlapping their chains of roots and divisions.
pub struct ForceSum<'a> {
    model: &'a ForceModel,
    a: &'a CellState,
    batch: [&'a CellState; FORCE_BATCH],
    len: usize,
    total: Point,
}

impl<'a> ForceSum<'a> {
    /// An empty sum of the forces on `a`.
    #[inline]
    pub fn new(model: &'a ForceModel, a: &'a CellState) -> Self {
        ForceSum {
            model,
            a,
            batch: [a; FORCE_BATCH],
            len: 0,
            total: [0.0, 0.0],
        }
    }
    /// Add the force from `b`.
    #[inline]
    pub fn offer(&mut self, b: &'a CellState) {
        self.batch[self.len] = b;
        self.len += usize::from(self.model.within_reach(self.a, b));
        if self.len == FORCE_BATCH {
            self.flush();
        }
    }
    #[inline]
    fn flush(&mut self) {
        for b in &self.batch[..self.len] {
            let g = self.model.on_within_reach(self.a, b);
            self.total[0] += g[0];
            self.total[1] += g[1];
        }
        self.len = 0;
    }
    /// The sum.
    #[inline]
    pub fn total(mut self) -> Point {
        self.flush();
        self.total
    }
}

impl ForceModel {
    /// False where the pair feels no force because their plain distance is beyond its reach
    /// (an L^p ball's, or a rectangle pair's), so its force is zero without computing
    /// anything; the corner model has no such cut-off. A NaN distance is within (its force is
    /// computed, and NaN).
    #[inline]
    fn within_reach(&self, a: &CellState, b: &CellState) -> bool {
        let l0 = 0.5 * (a.side + b.side);
        let reach = match *self {
            _ if a.is_rectangle() => LP_REACH * l0,
            ForceModel::LpNorm { p: 8.0 } => L8_REACH * l0,
            ForceModel::LpNorm { .. } => LP_REACH * l0,
            ForceModel::Corners { .. } => return true,
        };
        let r = [b.x[0] - a.x[0], b.x[1] - a.x[1]];
        let beyond = (r[0] * r[0] + r[1] * r[1]).partial_cmp(&(reach * reach));
        beyond != Some(std::cmp::Ordering::Greater)
    }
    /// The L^p exponent rectangles are packed with: the model's, or the default 8 for the
    /// corner model, whose corners are a square's.
    fn exponent(&self) -> f64 {
        match *self {
            ForceModel::LpNorm { p } => p,
            ForceModel::Corners { .. } => 8.0,
        }
    }
}

/// The pair distance w of two rectangles and the pair's sides: in the pair's cross frame φ,
/// each component of r over the side the pair's mean metric gives along that arm, and the
/// L^p norm of the two (a square cell's ‖R(−φ) r‖_p / l0 when both sides are l0). Returns w,
/// its gradient with respect to the scaled components, the frame and the two sides.
#[inline]
fn metric_norm_grad(
    a: &CellState,
    b: &CellState,
    r: Point,
    p: f64,
) -> (f64, Point, (f64, f64), Point) {
    let (ma, mb) = (a.metric(), b.metric());
    let m = [
        0.5 * (ma[0] + mb[0]),
        0.5 * (ma[1] + mb[1]),
        0.5 * (ma[2] + mb[2]),
    ];
    let (s, c) = pair_frame(a, b);
    let sides = [spacing_along(m, [c, s]), spacing_along(m, [-s, c])];
    let scaled = [
        (c * r[0] + s * r[1]) / sides[0],
        (-s * r[0] + c * r[1]) / sides[1],
    ];
    let (w, g) = lp_norm_grad(scaled, (0.0, 1.0), p);
    (w, g, (s, c), sides)
}

/// The force on rectangle `a` from `b`: eq. (1) at the pair distance of [`metric_norm_grad`],
/// as the move it asks for, a length (a square's force is in units of its side, which the
/// dynamics multiply a step by; see [`CellState::step_scale`]).
/// The move follows the gradient in the scaled coordinates, mapped back by each arm's side, so
/// a rectangle settles as fast along its long side as along its short one.
#[inline]
fn metric_force(a: &CellState, b: &CellState, p: f64) -> Point {
    let r = [b.x[0] - a.x[0], b.x[1] - a.x[1]];
    let (w, g, (s, c), sides) = metric_norm_grad(a, b, r, p);
    let f = bubble_force(w);
    let (ga, gb) = (g[0] * sides[0], g[1] * sides[1]);
    // f > 0 repels: a moves against the gradient of the distance to b.
    [-f * (c * ga - s * gb), -f * (s * ga + c * gb)]
}

/// ‖R(−φ) r‖_p and its gradient with respect to r; `frame` is (sin φ, cos φ).
#[inline]
fn lp_norm_grad(r: Point, frame: (f64, f64), p: f64) -> (f64, Point) {
    let (s, c) = frame;
    let a = c * r[0] + s * r[1];
    let b = -s * r[0] + c * r[1];
    let m = a.abs().max(b.abs());
    if m == 0.0 {
        return (0.0, [0.0, 0.0]);
    }
    let (ua, ub) = (a.abs() / m, b.abs() / m);
    let (sum, ga, gb) = if p == 8.0 {
        // The default exponent, without powf: this is the innermost loop of the packing.
        let (a2, b2) = (ua * ua, ub * ub);
        let (a4, b4) = (a2 * a2, b2 * b2);
        (a4 * a4 + b4 * b4, a4 * a2 * ua, b4 * b2 * ub)
    } else {
        (ua.powf(p) + ub.powf(p), ua.powf(p - 1.0), ub.powf(p - 1.0))
    };
    let k = if p == 8.0 {
        sum.sqrt().sqrt().sqrt()
    } else {
        sum.powf(1.0 / p)
    };
    let n = m * k;
    // ∂n/∂a = sign(a) (|a|/n)^{p−1}; scaled by m here, so divide by k^{p−1}.
    let kp = if p == 8.0 { sum / k } else { k.powf(p - 1.0) };
    let (da, db) = (a.signum() * ga / kp, b.signum() * gb / kp);
    (n, [c * da - s * db, s * da + c * db])
}

/// The pair distance at the default exponent, w = ‖R(−φ) r‖_8 / l0, from the components in
/// units of l0 (a pair within the force's reach has them below 2): one division for the
/// distance and one for the gradient, where the general [`lp_norm_grad`], which normalises by
/// the larger component, needs five. `None` where the eighth powers would underflow (cells on
/// top of each other) or overflow (a pair some 10³⁸ spacings apart).
#[inline]
fn l8_scaled(r: Point, frame: (f64, f64), l0: f64) -> Option<L8> {
    let (s, c) = frame;
    let inv = 1.0 / l0;
    let a = (c * r[0] + s * r[1]) * inv;
    let b = (-s * r[0] + c * r[1]) * inv;
    let (a2, b2) = (a * a, b * b);
    let (a4, b4) = (a2 * a2, b2 * b2);
    let sum = a4 * a4 + b4 * b4;
    if !sum.is_finite() || sum <= L8_SMALLEST_SUM {
        return None;
    }
    let w = sum.sqrt().sqrt().sqrt();
    Some(L8 {
        w,
        frame,
        // a^7 and b^7, signed.
        odd: [a4 * a2 * a, b4 * b2 * b],
        sum,
    })
}

/// Below this, a^8 + b^8 of [`l8_scaled`] may have lost digits to subnormals.
const L8_SMALLEST_SUM: f64 = 1e-290;

/// A pair's distance w = ‖R(−φ) r‖_p / l0, by [`l8_scaled`] where it holds, with the
/// gradient of ‖R(−φ) r‖_p with respect to r on demand.
enum PairDistance {
    L8(L8),
    General { w: f64, gradient: Point },
}

#[inline]
fn pair_distance(r: Point, frame: (f64, f64), l0: f64, p: f64) -> PairDistance {
    match (p == 8.0).then(|| l8_scaled(r, frame, l0)).flatten() {
        Some(l8) => PairDistance::L8(l8),
        None => {
            let (n, gradient) = lp_norm_grad(r, frame, p);
            PairDistance::General {
                w: n / l0,
                gradient,
            }
        }
    }
}

impl PairDistance {
    #[inline]
    fn w(&self) -> f64 {
        match self {
            PairDistance::L8(l8) => l8.w,
            PairDistance::General { w, .. } => *w,
        }
    }
    #[inline]
    fn gradient(&self) -> Point {
        match self {
            PairDistance::L8(l8) => l8.gradient(),
            PairDistance::General { gradient, .. } => *gradient,
        }
    }
}

/// What [`l8_scaled`] computed, enough for the gradient.
struct L8 {
    w: f64,
    frame: (f64, f64),
    odd: Point,
    sum: f64,
}

impl L8 {
    /// ∂‖R(−φ) r‖_8 / ∂r = R(φ) (a^7, b^7) / w^7, with w^7 = sum / w.
    #[inline]
    fn gradient(&self) -> Point {
        let (s, c) = self.frame;
        let k = self.w / self.sum;
        let (da, db) = (self.odd[0] * k, self.odd[1] * k);
        [c * da - s * db, s * da + c * db]
    }
}

/// [`LP_REACH`] at the default exponent: the L^8 ball of radius 1.5 reaches 1.5·2^{3/8} along
/// its diagonal, a hair more here so rounding never drops a pair inside it. A lattice's cells
/// two sides apart lie between this and `LP_REACH`: their force is zero, and is not computed.
const L8_REACH: f64 = (1.0 + 1e-9) * BUBBLE_RANGE * 1.296_839_554_651_009_6;

#[inline]
fn lp_force(a: &CellState, b: &CellState, p: f64) -> Point {
    let r = [b.x[0] - a.x[0], b.x[1] - a.x[1]];
    let d = pair_distance(r, pair_frame(a, b), 0.5 * (a.side + b.side), p);
    let (f, g) = (bubble_force(d.w()), d.gradient());
    // f > 0 repels: a moves against the gradient of the distance to b.
    [-f * g[0], -f * g[1]]
}

/// Central bubble between the centres plus the corners of each cell acting on the other's
/// centre with stable distance r_a + (√2 − 1) r_b (r = s/2), antisymmetrised so that the pair
/// force obeys action = reaction.
#[inline]
fn corner_force(a: &CellState, b: &CellState, weight: f64) -> Point {
    let central = radial(a.x, b.x, 0.5 * (a.side + b.side));
    let from_b = corners_on(a, b);
    let from_a = corners_on(b, a);
    [
        central[0] + 0.5 * weight * (from_b[0] - from_a[0]),
        central[1] + 0.5 * weight * (from_b[1] - from_a[1]),
    ]
}

/// The force on `a`'s centre from the four corner sub-potentials of `b`.
#[inline]
fn corners_on(a: &CellState, b: &CellState) -> Point {
    let rb = 0.5 * b.side;
    let l0 = 0.5 * a.side + (std::f64::consts::SQRT_2 - 1.0) * rb;
    let mut f = [0.0, 0.0];
    for k in 0..4 {
        let t = b.angle + std::f64::consts::FRAC_PI_4 + k as f64 * std::f64::consts::FRAC_PI_2;
        let corner = [
            b.x[0] + std::f64::consts::SQRT_2 * rb * t.cos(),
            b.x[1] + std::f64::consts::SQRT_2 * rb * t.sin(),
        ];
        let g = radial(a.x, corner, l0);
        f[0] += g[0];
        f[1] += g[1];
    }
    f
}

/// Eq. (1) between two points: on `a`, along a − b when repelling.
#[inline]
fn radial(a: Point, b: Point, l0: f64) -> Point {
    let d = [a[0] - b[0], a[1] - b[1]];
    let l = d[0].hypot(d[1]);
    if l == 0.0 {
        return [0.0, 0.0];
    }
    let f = bubble_force(l / l0);
    [f * d[0] / l, f * d[1] / l]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(x: f64, y: f64, angle: f64) -> CellState {
        CellState::new([x, y], 1.0, angle)
    }

    #[test]
    fn bubble_force_is_zero_at_the_stable_distance_and_beyond_its_range() {
        assert!(bubble_force(1.0).abs() < 1e-15);
        assert_eq!(bubble_force(1.6), 0.0);
        assert!(bubble_force(0.5) > 0.0 && bubble_force(1.2) < 0.0);
    }

    #[test]
    fn side_by_side_is_in_equilibrium_and_forces_are_opposite() {
        for model in [
            ForceModel::LpNorm { p: 8.0 },
            ForceModel::Corners {
                weight: CORNER_WEIGHT,
            },
        ] {
            let (a, b) = (cell(0.0, 0.0, 0.3), cell(0.3f64.cos(), 0.3f64.sin(), 0.3));
            let f = model.on(&a, &b);
            assert!(f[0].hypot(f[1]) < 1e-9, "{model:?}: {f:?}");
            let (a, b) = (cell(0.0, 0.0, 0.1), cell(0.7, 0.2, -0.2));
            let (fa, fb) = (model.on(&a, &b), model.on(&b, &a));
            assert!(
                (fa[0] + fb[0]).abs() < 1e-12 && (fa[1] + fb[1]).abs() < 1e-12,
                "{model:?}"
            );
        }
    }

    #[test]
    fn rectangles_rest_one_side_apart_along_each_arm_and_push_back_alike() {
        // 0.4 along the arm at 0.3 rad, 0.1 across it.
        let m = crate::fields::metric::compose(0.4, 0.1, 0.3);
        let rect = |x: f64, y: f64| CellState::rectangle([x, y], 0.3, m);
        let (s, c) = 0.3f64.sin_cos();
        let model = ForceModel::LpNorm { p: 8.0 };
        let a = rect(0.0, 0.0);
        for b in [rect(0.4 * c, 0.4 * s), rect(-0.1 * s, 0.1 * c)] {
            let f = model.on(&a, &b);
            assert!(f[0].hypot(f[1]) < 1e-6, "{f:?}");
            assert!((model.ratio(&a, &b) - 1.0).abs() < 1e-6);
        }
        // Half a side apart along the long arm: repelled along it, as hard as its partner.
        let b = rect(0.2 * c, 0.2 * s);
        let (fa, fb) = (model.on(&a, &b), model.on(&b, &a));
        assert!(fa[0] * c + fa[1] * s < 0.0, "{fa:?}");
        assert!((fa[0] + fb[0]).abs() < 1e-12 && (fa[1] + fb[1]).abs() < 1e-12);
        assert!((model.ratio(&a, &b) - 0.5).abs() < 1e-6);
        assert!((a.side - 0.4).abs() < 1e-6 && (a.short_side() - 0.1).abs() < 1e-6);
    }

    #[test]
    fn lp_norm_gradient_matches_finite_differences() {
        let (r, phi, h) = ([0.7, -0.4], 0.35f64.sin_cos(), 1e-7);
        let (_, g) = lp_norm_grad(r, phi, 8.0);
        let gx = (lp_norm_grad([r[0] + h, r[1]], phi, 8.0).0
            - lp_norm_grad([r[0] - h, r[1]], phi, 8.0).0)
            / (2.0 * h);
        let gy = (lp_norm_grad([r[0], r[1] + h], phi, 8.0).0
            - lp_norm_grad([r[0], r[1] - h], phi, 8.0).0)
            / (2.0 * h);
        assert!(
            (g[0] - gx).abs() < 1e-6 && (g[1] - gy).abs() < 1e-6,
            "{g:?} vs {gx} {gy}"
        );
        let (n8, _) = lp_norm_grad(r, phi, 8.0);
        let (n8b, _) = lp_norm_grad(r, phi, 8.000001);
        assert!((n8 - n8b).abs() < 1e-5);
    }

    #[test]
    fn force_sum_is_the_sum_of_the_forces_bit_for_bit() {
        let m = crate::fields::metric::compose(0.4, 0.1, 0.3);
        let mut rng = crate::packing::seed::SplitMix64::new(7);
        let mut r = || rng.next_f64();
        for model in [
            ForceModel::LpNorm { p: 8.0 },
            ForceModel::LpNorm { p: 6.0 },
            ForceModel::Corners { weight: 1.0 },
        ] {
            for rectangles in [false, true] {
                let state = |x: f64, y: f64, t: f64| {
                    if rectangles {
                        CellState::rectangle([x, y], t, m)
                    } else {
                        CellState::new([x, y], 0.8 + 0.4 * t, t - 0.5)
                    }
                };
                let a = state(0.1, -0.2, 0.4);
                // Neighbours near, within reach and beyond it, more than a batch of them.
                let others: Vec<CellState> = (0..30)
                    .map(|_| state(4.0 * r() - 2.0, 4.0 * r() - 2.0, r()))
                    .collect();
                let mut sum = ForceSum::new(&model, &a);
                let mut want = [0.0, 0.0];
                for b in &others {
                    sum.offer(b);
                    let g = model.on(&a, b);
                    want = [want[0] + g[0], want[1] + g[1]];
                }
                let got = sum.total();
                assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{model:?}");
            }
        }
    }

    #[test]
    fn l8_fast_path_matches_the_general_norm() {
        for (k, l0) in [(0, 1.0), (1, 0.01), (2, 3.7e-4), (3, 250.0)] {
            let phi = (0.3 * k as f64 - 0.4).sin_cos();
            for r in [[0.7, -0.4], [1.9, 0.1], [-0.3, -1.2], [1e-3, 2e-3]] {
                let r = [r[0] * l0, r[1] * l0];
                let l8 = l8_scaled(r, phi, l0).unwrap();
                let (n, g) = lp_norm_grad(r, phi, 8.0);
                let want = n / l0;
                assert!((l8.w - want).abs() < 1e-12 * want.max(1.0), "{r:?}");
                let h = l8.gradient();
                assert!((h[0] - g[0]).abs() < 1e-12 && (h[1] - g[1]).abs() < 1e-12);
            }
        }
        // Cells on top of each other, or absurdly far apart: no fast path.
        assert!(l8_scaled([1e-40, 0.0], (0.0, 1.0), 1.0).is_none());
        assert!(l8_scaled([1e40, 0.0], (0.0, 1.0), 1.0).is_none());
        let a = cell(0.0, 0.0, 0.2);
        assert_eq!(ForceModel::LpNorm { p: 8.0 }.on(&a, &a), [0.0, 0.0]);
    }

    #[test]
    fn pair_frame_is_the_mean_cross() {
        for (a, b) in [(0.1, 0.3), (-0.7, 0.7), (0.2, 0.2 + 1.3), (0.0, 0.0)] {
            let (s, c) = pair_frame(&cell(0.0, 0.0, a), &cell(1.0, 0.0, b));
            let want = mean_cross(a, b);
            let d = (s.atan2(c) - want).rem_euclid(std::f64::consts::FRAC_PI_2);
            assert!(
                d < 1e-9 || std::f64::consts::FRAC_PI_2 - d < 1e-9,
                "{a} {b}: {} vs {want}",
                s.atan2(c)
            );
        }
    }

    #[test]
    fn mean_cross_treats_quarter_turns_as_equal() {
        let q = std::f64::consts::FRAC_PI_2;
        assert!((mean_cross(0.2, 0.2 + q) - 0.2).abs() < 1e-12);
    }
}
