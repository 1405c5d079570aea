//! Anisotropic sizes: the metric M(x) of a case on a background grid, in the domain's local
//! frame. M = R(θ) diag(1/h₁², 1/h₂²) R(θ)ᵀ wants edges of length h₁ along the arm at θ and h₂
//! across it (Viswanath, Shimada & Itoh, IMR 2000: rectangles instead of squares). Its
//! components are interpolated bilinearly: a convex combination of positive definite tensors
//! is positive definite, so every lookup is a metric.

use super::{
    caller_grid, extend_from_known, inside_mask, CrossField, ExprInFrame, Grid, SizeField,
    NODES_PER_SPACING,
};
use crate::case::{positive_definite, DirectionSpec, MetricSpec, SizeSpec};
use crate::error::{Error, Result};
use crate::geometry::{Domain, Frame};
use crate::mesh::Point;
use rayon::prelude::*;

/// A metric tensor (xx, yy, xy).
pub type Tensor = [f64; 3];

/// The metric of a case on a grid over its domain (local frame).
#[derive(Clone, Debug)]
pub struct MetricField {
    grid: Grid,
    /// (xx, yy, xy) at each grid node.
    values: Vec<Tensor>,
}

impl MetricField {
    /// M at p, bilinear between the grid nodes (clamped to the grid).
    #[inline]
    pub fn at(&self, p: Point) -> Tensor {
        let g = &self.grid;
        let (i, j, u, w) = g.locate(p);
        let k = j * g.nx + i;
        let v = &self.values;
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            *o = (1.0 - w) * ((1.0 - u) * v[k][c] + u * v[k + 1][c])
                + w * ((1.0 - u) * v[k + g.nx][c] + u * v[k + g.nx + 1][c]);
        }
        out
    }
}

/// The two spacings and the angle of a metric: (h₁, h₂, θ) with h₁ the spacing along the
/// eigenvector at angle θ (the larger eigenvalue's, so h₁ ≤ h₂); NaNs when `m` is not a
/// positive definite tensor.
pub fn principal(m: Tensor) -> (f64, f64, f64) {
    if !positive_definite(m) {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let (a, b, c) = (m[0], m[1], m[2]);
    let mean = 0.5 * (a + b);
    let r = (0.5 * (a - b)).hypot(c);
    let (big, small) = (mean + r, (mean - r).max(f64::MIN_POSITIVE));
    let theta = 0.5 * (2.0 * c).atan2(a - b);
    (1.0 / big.sqrt(), 1.0 / small.sqrt(), theta)
}

/// The shorter of a positive definite metric's two spacings, 1 / √λ_max (no angle).
#[inline]
pub fn shorter_spacing(m: Tensor) -> f64 {
    let r = (0.5 * (m[0] - m[1])).hypot(m[2]);
    1.0 / (0.5 * (m[0] + m[1]) + r).sqrt()
}

/// The metric of spacing h₁ along the direction at angle θ and h₂ across it.
pub fn compose(h1: f64, h2: f64, theta: f64) -> Tensor {
    let (s, c) = theta.sin_cos();
    let (l1, l2) = (1.0 / (h1 * h1), 1.0 / (h2 * h2));
    [
        l1 * c * c + l2 * s * s,
        l1 * s * s + l2 * c * c,
        (l1 - l2) * s * c,
    ]
}

/// √(vᵀ M v): the length of v measured in the metric (1 = on target).
#[inline]
pub fn metric_length(m: Tensor, v: Point) -> f64 {
    (m[0] * v[0] * v[0] + 2.0 * m[2] * v[0] * v[1] + m[1] * v[1] * v[1])
        .max(0.0)
        .sqrt()
}

/// The spacing the metric asks for along the unit vector u: 1 / √(uᵀ M u).
#[inline]
pub fn spacing_along(m: Tensor, u: Point) -> f64 {
    1.0 / metric_length(m, u)
}

/// The metric of `spec` over `domain` (in its local frame), with the size field the rest of the
/// pipeline reads (the geometric mean √(h₁h₂) of the two spacings: its ∫ dA / d² counts the
/// rectangles) and the direction (the metric's eigenvectors, or the case's direction for
/// spacings along and across it). Sampled fine enough for a packing at `spacing_factor`·d.
pub fn build_in_frame(
    domain: &Domain,
    spec: &MetricSpec,
    direction: &DirectionSpec,
    spacing_factor: f64,
) -> Result<(MetricField, SizeField, CrossField)> {
    let frame = domain.frame;
    let (user, describe) = user_tensor(spec, direction, frame)?;
    let local = |p: Point| to_local(&frame, user(p));
    let mean_spacing = |m: Tensor| {
        let (h1, h2, _) = principal(m);
        (h1 * h2).sqrt()
    };
    let last_grid = std::sync::Mutex::new(None);
    let f = |grid: &Grid| {
        *last_grid.lock().expect("not poisoned") = Some(*grid);
        nodes(grid).map(|p| mean_spacing(local(p))).collect()
    };
    let size = match SizeField::sample(domain, &f, spacing_factor / NODES_PER_SPACING, "metric") {
        Ok(s) => s,
        Err(e) => {
            let grid = last_grid.into_inner().expect("not poisoned");
            return Err(frame.user_error(
                grid.and_then(|g| not_positive_definite(domain, &g, &describe, &local))
                    .unwrap_or(e),
            ));
        }
    };
    let grid = size.grid().expect("a sampled size field has a grid").grid;
    let mut values: Vec<Tensor> = nodes(&grid).map(local).collect();
    let mut known: Vec<bool> = values.iter().map(|&m| positive_definite(m)).collect();
    let inside = inside_mask(domain, &grid);
    if let Some(k) = (0..grid.len()).find(|&k| inside[k] && !known[k]) {
        // The size grid found every inside node good; a node it did not reach is named here.
        let p = grid.node(k % grid.nx, k / grid.nx);
        return Err(frame.user_error(bad_point(p, &describe)));
    }
    let mut components: Vec<Vec<f64>> = (0..3)
        .map(|c| values.iter().map(|m| m[c]).collect())
        .collect();
    for comp in &mut components {
        let mut k = known.clone();
        extend_from_known(&grid, comp, &mut k);
    }
    known.iter_mut().for_each(|k| *k = true);
    for (n, m) in values.iter_mut().enumerate() {
        *m = [components[0][n], components[1][n], components[2][n]];
    }
    let metric = MetricField { grid, values };
    let direction = match spec {
        MetricSpec::AlongAcross { .. } => {
            CrossField::build_in_frame(domain, direction, size.min())?
        }
        _ => {
            let g = caller_grid(domain, size.min());
            let angles = nodes(&g).map(|p| principal(metric.at(p)).2).collect();
            CrossField::from_local_angles(g, angles)
        }
    };
    Ok((metric, size, direction))
}

fn nodes(grid: &Grid) -> impl IndexedParallelIterator<Item = Point> + '_ {
    (0..grid.len())
        .into_par_iter()
        .map(|k| grid.node(k % grid.nx, k / grid.nx))
}

/// The caller's tensor at a local point p (the spec read at T(p)), in the caller's axes.
type UserTensor<'a> = Box<dyn Fn(Point) -> Tensor + Sync + 'a>;
/// What the spec gives at a local point, and what it must be, for a message.
type Describe<'a> = Box<dyn Fn(Point) -> String + 'a>;

fn user_tensor<'a>(
    spec: &'a MetricSpec,
    direction: &'a DirectionSpec,
    frame: Frame,
) -> Result<(UserTensor<'a>, Describe<'a>)> {
    if let MetricSpec::AlongAcross { along, across } = spec {
        let (a, b) = (spacing_of(along, frame)?, spacing_of(across, frame)?);
        let describe = Box::new(move |p: Point| {
            format!(
                "size.along is {} and size.across {}; both must be finite and > 0",
                a(p),
                b(p)
            )
        });
        return Ok((user_tensor_of(spec, direction, frame)?, describe));
    }
    let tensor = user_tensor_of(spec, direction, frame)?;
    let shown = user_tensor_of(spec, direction, frame)?;
    let describe = Box::new(move |p: Point| {
        let m = shown(p);
        format!(
            "[mxx, myy, mxy] = [{}, {}, {}]; it needs mxx > 0 and mxx·myy − mxy² > 0",
            m[0], m[1], m[2]
        )
    });
    Ok((tensor, describe))
}

type Spacing<'a> = Box<dyn Fn(Point) -> f64 + Sync + 'a>;

/// A spacing along or across, at a local point, in the caller's units.
fn spacing_of(s: &SizeSpec, frame: Frame) -> Result<Spacing<'_>> {
    Ok(match s {
        SizeSpec::Constant(d) => {
            let d = *d;
            Box::new(move |_| d)
        }
        SizeSpec::Expr(e) => {
            let e = ExprInFrame::new(e, frame);
            Box::new(move |p| e.at(p))
        }
        _ => {
            return Err(Error::input(
                "size: a spacing along or across is a number or an expression",
            ))
        }
    })
}

fn user_tensor_of<'a>(
    spec: &'a MetricSpec,
    direction: &'a DirectionSpec,
    frame: Frame,
) -> Result<UserTensor<'a>> {
    Ok(match spec {
        MetricSpec::AlongAcross { along, across } => {
            let (h1, h2) = (spacing_of(along, frame)?, spacing_of(across, frame)?);
            let angle: Box<dyn Fn(Point) -> f64 + Sync> = match direction {
                DirectionSpec::Angle(deg) => {
                    let a = deg.to_radians();
                    Box::new(move |_| a)
                }
                DirectionSpec::VectorExpr(ex, ey) => {
                    let (ex, ey) = (ExprInFrame::new(ex, frame), ExprInFrame::new(ey, frame));
                    Box::new(move |p| ey.at(p).atan2(ex.at(p)))
                }
                _ => {
                    return Err(Error::input(
                        "direction: spacings along and across need the direction as an angle or a vector_expr",
                    ))
                }
            };
            Box::new(move |p| {
                let (a, b) = (h1(p), h2(p));
                if a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite() {
                    compose(a, b, angle(p))
                } else {
                    [f64::NAN; 3]
                }
            })
        }
        MetricSpec::Tensor(e) => {
            let e = e.each_ref().map(|e| ExprInFrame::new(e, frame));
            Box::new(move |p| [e[0].at(p), e[1].at(p), e[2].at(p)])
        }
        MetricSpec::Grid(g) => Box::new(move |p| {
            let q = frame.to_user(p);
            [g[0].at(q), g[1].at(q), g[2].at(q)]
        }),
        MetricSpec::File { path, .. } => {
            return Err(Error::input(format!(
                "metric: file '{path}' must be read by the Python layer (squarepack.load_case)"
            )))
        }
    })
}

/// The caller's tensor in the local frame: both spacings ÷ k (rounded like any size), the
/// eigenvectors turned by −φ.
fn to_local(frame: &Frame, m: Tensor) -> Tensor {
    let (h1, h2, theta) = principal(m);
    if !h1.is_finite() {
        return [f64::NAN; 3];
    }
    compose(
        frame.size_to_local(h1),
        frame.size_to_local(h2),
        theta - frame.angle,
    )
}

/// The first node of `grid` inside the domain where the metric is not positive definite.
fn not_positive_definite(
    domain: &Domain,
    grid: &Grid,
    describe: &Describe,
    local: &(dyn Fn(Point) -> Tensor + Sync),
) -> Option<Error> {
    let inside = inside_mask(domain, grid);
    (0..grid.len())
        .map(|k| grid.node(k % grid.nx, k / grid.nx))
        .zip(inside)
        .find(|&(p, inside)| inside && !positive_definite(local(p)))
        .map(|(p, _)| bad_point(p, describe))
}

/// At local point p: the message names p (in the caller's coordinates once the frame rewrites
/// it) and what the spec gives there.
fn bad_point(p: Point, describe: &Describe) -> Error {
    Error::input(format!(
        "metric: not a positive definite tensor at ({:.6}, {:.6}) inside the domain: {}",
        p[0],
        p[1],
        describe(p)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn principal_undoes_compose() {
        for (h1, h2, t) in [(0.1, 0.5, 0.3), (0.2, 0.2, 0.0), (1.0, 4.0, -1.2)] {
            let (a, b, theta) = principal(compose(h1, h2, t));
            assert!((a - h1).abs() < 1e-12 && (b - h2).abs() < 1e-12, "{a} {b}");
            if h1 != h2 {
                let d = (theta - t).rem_euclid(std::f64::consts::PI);
                assert!(
                    d < 1e-9 || std::f64::consts::PI - d < 1e-9,
                    "{theta} vs {t}"
                );
            }
        }
        assert!(principal([1.0, 1.0, 2.0]).0.is_nan());
    }

    #[test]
    fn metric_length_is_one_along_each_spacing() {
        let m = compose(0.1, 0.4, 0.5);
        let (s, c) = 0.5f64.sin_cos();
        assert!((metric_length(m, [0.1 * c, 0.1 * s]) - 1.0).abs() < 1e-12);
        assert!((metric_length(m, [-0.4 * s, 0.4 * c]) - 1.0).abs() < 1e-12);
        assert!((spacing_along(m, [c, s]) - 0.1).abs() < 1e-12);
    }
}
