//! The direction field v(x) as a cross: v, −v and the 90° turns are one direction. It is stored
//! as the complex number (cos 4θ, sin 4θ) on a grid (method README: averaging raw vectors is wrong
//! for a cross), interpolated bilinearly and read back as θ = arg / 4.

use super::{
    extend_from_known, grid_over, inside_mask, sample_expr, Grid, MAX_DIRECTION_GRID_NODES,
    NODES_PER_SPACING,
};
use crate::case::DirectionSpec;
use crate::error::{Error, Result};
use crate::geometry::Domain;
use crate::mesh::Point;
use rayon::prelude::*;

/// A vector shorter than this fraction of the field's largest is taken as vanishing.
const VANISHING_FRACTION: f64 = 1e-9;
/// More vanishing grid nodes than this inside the domain make a region where the direction is
/// undefined (isolated zeros, like a vortex centre, are filled from their neighbours).
const VANISHING_REGION_NODES: usize = 4;
/// Grid nodes closer to the boundary than this many spacings take the boundary tangent as a
/// fixed value of the "boundary" field.
const BOUNDARY_BAND: f64 = 1.0;
/// Half-width, in grid spacings, of the window over which the boundary tangent is smoothed
/// where a sampled outline's vertices are not corners (`Loop::smoothed_tangent`): the tangent
/// of one short side is the outline's direction only to within half its turn (up to 15° under
/// the default feature angle), and two spacings is the scale the grid resolves the field at.
/// Tangent-continuous boundaries keep their exact tangent.
const TANGENT_WINDOW: f64 = 2.0;
/// Grid nodes outside the domain and farther than this many grid spacings from the boundary
/// are solved for with the inside ones instead of each asking for its nearest boundary point:
/// a lookup inside the domain reads only nodes within √2 spacings of it, so their values
/// never reach the packing. Not cut to 1.5 (√2 and a little): the outside band would then be a
/// third cheaper, but a lookup only 0.09 spacings outside the domain would already blend in
/// solved rather than boundary values; 2 keeps that true up to 0.6 spacings out.
const OUTSIDE_FIXED: f64 = 2.0;
/// Most samples the thin-plate spline solves densely.
const MAX_SPLINE_SAMPLES: usize = 3000;

/// The direction cross v(x) of a case, stored as (cos 4θ, sin 4θ) on a background grid (or one angle when uniform), so the four arms of a cross interpolate as one.
#[derive(Clone, Debug)]
pub struct CrossField {
    repr: Repr,
}

#[derive(Clone, Debug)]
enum Repr {
    Uniform {
        angle: f64,
    },
    Grid {
        grid: Grid,
        c: Vec<f64>,
        s: Vec<f64>,
    },
}

/// The angle of a cross arm, folded to (−π/4, π/4].
pub fn fold_angle(theta: f64) -> f64 {
    let q = std::f64::consts::FRAC_PI_2;
    let mut t = theta.rem_euclid(q);
    if t > q / 2.0 {
        t -= q;
    }
    t
}

impl CrossField {
    /// The same cross everywhere, `angle` radians from the x axis.
    pub fn uniform(angle: f64) -> CrossField {
        CrossField {
            repr: Repr::Uniform {
                angle: fold_angle(angle),
            },
        }
    }

    /// Build the cross field of `spec` on a grid of spacing d_min / 2 (see [`NODES_PER_SPACING`]).
    pub fn build(domain: &Domain, spec: &DirectionSpec, d_min: f64) -> Result<CrossField> {
        let grid = || grid_over(domain, d_min / NODES_PER_SPACING, MAX_DIRECTION_GRID_NODES);
        match spec {
            DirectionSpec::Angle(deg) => {
                if !deg.is_finite() {
                    return Err(Error::input(format!("direction field: angle must be finite, got {deg}")));
                }
                Ok(CrossField::uniform(deg.to_radians()))
            }
            DirectionSpec::Boundary => Ok(from_boundary(domain, grid())),
            DirectionSpec::VectorExpr(ex, ey) => {
                let g = grid();
                // Both components by the batch interpreter: eval's values, node by node.
                let (vx, vy) = rayon::join(|| sample_expr(&g, ex), || sample_expr(&g, ey));
                let v = vx.into_iter().zip(vy).map(|(x, y)| [x, y]).collect();
                from_vectors(domain, g, v, &format!("vector_expr ['{}', '{}']", ex.source(), ey.source()))
            }
            DirectionSpec::Samples(samples) => from_samples(domain, grid(), samples),
            DirectionSpec::Grid(values) => {
                // Interpolating angles directly would tear at the ±π/4 fold: resample the
                // caller's node values as (cos 4θ, sin 4θ) instead.
                Ok(GridPair::from_angles(values).resample(&grid()))
            }
            DirectionSpec::File { path, .. } => Err(Error::input(format!(
                "direction field: file '{path}' must be read by the Python layer (squarepack.load_case)"
            ))),
        }
    }

    /// [`build`](Self::build) for a domain in a local frame (`domain.frame`): `spec` is in the
    /// caller's coordinates and axes, so angles are turned by −φ, vectors by R(−φ), and an
    /// expression or a caller's grid is evaluated at T(p) (all rounded, see [`crate::Frame`]).
    pub fn build_in_frame(domain: &Domain, spec: &DirectionSpec, d_min: f64) -> Result<CrossField> {
        // Rounded as in any other frame, the identity included: a case at the origin and
        // the same case moved must see the same numbers.
        let frame = domain.frame;
        let grid = || grid_over(domain, d_min / NODES_PER_SPACING, MAX_DIRECTION_GRID_NODES);
        let built = match spec {
            DirectionSpec::Angle(deg) if deg.is_finite() => {
                Ok(CrossField::uniform(frame.angle_to_local(deg.to_radians())))
            }
            DirectionSpec::VectorExpr(ex, ey) => {
                let g = grid();
                let (ex_local, ey_local) = (
                    super::ExprInFrame::new(ex, frame),
                    super::ExprInFrame::new(ey, frame),
                );
                let v = (0..g.len())
                    .into_par_iter()
                    .map(|k| {
                        let p = g.node(k % g.nx, k / g.nx);
                        frame.vector_to_local([ex_local.at(p), ey_local.at(p)])
                    })
                    .collect();
                from_vectors(
                    domain,
                    g,
                    v,
                    &format!("vector_expr ['{}', '{}']", ex.source(), ey.source()),
                )
            }
            DirectionSpec::Samples(samples) => {
                let local: Vec<(Point, f64)> = samples
                    .iter()
                    .map(|(p, deg)| {
                        let a = frame.angle_to_local(deg.to_radians());
                        (frame.point_to_local(*p), a.to_degrees())
                    })
                    .collect();
                from_samples(domain, grid(), &local)
            }
            DirectionSpec::Grid(values) => {
                let pair = GridPair::from_angles(values);
                let g = grid();
                let angles: Vec<f64> = (0..g.len())
                    .into_par_iter()
                    .map(|k| {
                        let q = frame.to_user(g.node(k % g.nx, k / g.nx));
                        let c = crate::grid::bilinear(&pair.grid, &pair.c, q);
                        let s = crate::grid::bilinear(&pair.grid, &pair.s, q);
                        frame.angle_to_local(s.atan2(c) / 4.0)
                    })
                    .collect();
                let c = angles.iter().map(|a| (4.0 * a).cos()).collect();
                let s = angles.iter().map(|a| (4.0 * a).sin()).collect();
                Ok(finish(g, c, s))
            }
            _ => Self::build(domain, spec, d_min),
        };
        built.map_err(|e| frame.user_error(e))
    }

    /// The cross of local angles (radians) at the nodes of `grid` (a metric's eigenvectors).
    pub(crate) fn from_local_angles(grid: Grid, angles: Vec<f64>) -> CrossField {
        let c = angles.iter().map(|a| (4.0 * a).cos()).collect();
        let s = angles.iter().map(|a| (4.0 * a).sin()).collect();
        finish(grid, c, s)
    }

    /// The "boundary" field with its Laplace solve stopped at `tolerance` (relative residual)
    /// instead of the built-in one: a tight solve is the reference the looser one is measured
    /// against (examples/bench_fields).
    #[doc(hidden)]
    pub fn boundary_with_tolerance(domain: &Domain, d_min: f64, tolerance: f64) -> CrossField {
        let grid = grid_over(domain, d_min / NODES_PER_SPACING, MAX_DIRECTION_GRID_NODES);
        let (c, s) = boundary_solve(domain, grid, tolerance);
        finish(grid, c, s)
    }

    /// Angle of the cross at p, radians, in (−π/4, π/4].
    #[inline]
    pub fn angle_at(&self, p: Point) -> f64 {
        match &self.repr {
            Repr::Uniform { angle } => *angle,
            Repr::Grid { grid, c, s } => {
                let (i, j, u, w) = grid.locate(p);
                let k = j * grid.nx + i;
                let lerp = |v: &[f64]| {
                    (1.0 - w) * ((1.0 - u) * v[k] + u * v[k + 1])
                        + w * ((1.0 - u) * v[k + grid.nx] + u * v[k + grid.nx + 1])
                };
                lerp(s).atan2(lerp(c)) / 4.0
            }
        }
    }

    /// The grid and its (cos 4θ, sin 4θ) node values, for pictures; `None` when uniform.
    pub fn grid(&self) -> Option<(&Grid, &[f64], &[f64])> {
        match &self.repr {
            Repr::Uniform { .. } => None,
            Repr::Grid { grid, c, s } => Some((grid, c, s)),
        }
    }
}

struct GridPair {
    grid: Grid,
    c: Vec<f64>,
    s: Vec<f64>,
}

impl GridPair {
    fn from_angles(values: &super::GridValues) -> GridPair {
        let c = values.values.iter().map(|t| (4.0 * t).cos()).collect();
        let s = values.values.iter().map(|t| (4.0 * t).sin()).collect();
        GridPair {
            grid: values.grid,
            c,
            s,
        }
    }
    fn resample(&self, target: &Grid) -> CrossField {
        let (c, s): (Vec<f64>, Vec<f64>) = (0..target.len())
            .into_par_iter()
            .map(|k| {
                let p = target.node(k % target.nx, k / target.nx);
                (
                    crate::grid::bilinear(&self.grid, &self.c, p),
                    crate::grid::bilinear(&self.grid, &self.s, p),
                )
            })
            .unzip();
        finish(*target, c, s)
    }
}

/// Normalise every node to a unit complex number (where it is not zero) and wrap up.
fn finish(grid: Grid, mut c: Vec<f64>, mut s: Vec<f64>) -> CrossField {
    for k in 0..c.len() {
        let m = c[k].hypot(s[k]);
        if m > 1e-300 {
            c[k] /= m;
            s[k] /= m;
        }
    }
    CrossField {
        repr: Repr::Grid { grid, c, s },
    }
}

/// "From the boundary": tangents fixed on and outside the boundary, a harmonic (Laplace)
/// extension of (cos 4θ, sin 4θ) inside — the paper's relaxation, solved by CG started from the
/// solution on a grid twice as coarse (so the iterations only remove the fine-scale error).
fn from_boundary(domain: &Domain, grid: Grid) -> CrossField {
    let (c, s) = boundary_solve(domain, grid, super::laplace::CG_TOLERANCE);
    finish(grid, c, s)
}

/// Below this many nodes the Laplace solve starts from zero instead of a coarser solution.
const CASCADE_MIN_NODES: usize = 20_000;

fn boundary_solve(domain: &Domain, grid: Grid, tolerance: f64) -> (Vec<f64>, Vec<f64>) {
    let inside = inside_mask(domain, &grid);
    let band = BOUNDARY_BAND * grid.h;
    let outside = OUTSIDE_FIXED * grid.h;
    let near = domain.maybe_within_lattice(
        grid.origin,
        grid.h,
        (grid.nx, grid.ny),
        band.max(outside),
        |k| if inside[k] { band } else { outside },
    );
    let fixed: Vec<Option<(f64, f64)>> = (0..grid.len())
        .into_par_iter()
        .map(|k| {
            if !near[k] {
                return None;
            }
            let p = grid.node(k % grid.nx, k / grid.nx);
            let b = domain.closest_boundary(p);
            if inside[k] && b.distance > band {
                return None;
            }
            // (cos 4α, sin 4α) of the tangent's angle α, as the fourth power of the unit
            // tangent taken as a complex number.
            let tangent = domain.loops[b.pos.loop_id as usize]
                .smoothed_tangent(b.pos.s, TANGENT_WINDOW * grid.h)
                .unwrap_or(b.tangent);
            let n = tangent[0].hypot(tangent[1]).max(1e-300);
            let (x, y) = (tangent[0] / n, tangent[1] / n);
            let (x2, y2) = (x * x - y * y, 2.0 * x * y);
            Some((x2 * x2 - y2 * y2, 2.0 * x2 * y2))
        })
        .collect();
    // A solve started from the previous field of a slightly moved domain took as many
    // iterations (plate_hole, hole moved by 0.05: 19 and 19), so only the cascade guesses.
    let start = if grid.len() > CASCADE_MIN_NODES {
        let coarse = Grid {
            origin: grid.origin,
            h: 2.0 * grid.h,
            nx: grid.nx.div_ceil(2) + 1,
            ny: grid.ny.div_ceil(2) + 1,
        };
        let (cc, cs) = boundary_solve(domain, coarse, tolerance);
        let guess = |v: &[f64]| -> Vec<f64> {
            (0..grid.len())
                .into_par_iter()
                .map(|k| crate::grid::bilinear(&coarse, v, grid.node(k % grid.nx, k / grid.nx)))
                .collect()
        };
        Some((guess(&cc), guess(&cs)))
    } else {
        None
    };
    super::laplace::solve_pair(
        &grid,
        &fixed,
        start.as_ref().map(|(c, s)| (c.as_slice(), s.as_slice())),
        tolerance,
    )
}

/// A vector field: only its direction counts. Isolated zeros are filled from their neighbours;
/// a region where it vanishes is refused.
fn from_vectors(domain: &Domain, grid: Grid, v: Vec<[f64; 2]>, what: &str) -> Result<CrossField> {
    let inside = inside_mask(domain, &grid);
    if let Some(k) =
        (0..grid.len()).find(|&k| inside[k] && !(v[k][0].is_finite() && v[k][1].is_finite()))
    {
        let p = grid.node(k % grid.nx, k / grid.nx);
        return Err(Error::input(format!(
            "direction field: {what} is non-finite at ({:.6}, {:.6}) inside the domain",
            p[0], p[1]
        )));
    }
    let vmax = v
        .iter()
        .zip(&inside)
        .filter(|(_, &i)| i)
        .map(|(v, _)| v[0].hypot(v[1]))
        .fold(0.0, f64::max);
    let vanishing: Vec<usize> = (0..grid.len())
        .filter(|&k| inside[k] && v[k][0].hypot(v[k][1]) <= VANISHING_FRACTION * vmax)
        .collect();
    if vmax == 0.0 || vanishing.len() > VANISHING_REGION_NODES {
        let k = vanishing.first().copied().unwrap_or(0);
        let p = grid.node(k % grid.nx, k / grid.nx);
        return Err(Error::input(format!(
            "direction field: {what} vanishes over a region around ({:.6}, {:.6}) ({} grid nodes), where no direction is defined",
            p[0],
            p[1],
            vanishing.len()
        )));
    }
    let mut known: Vec<bool> = v
        .iter()
        .map(|v| {
            v[0].is_finite() && v[1].is_finite() && v[0].hypot(v[1]) > VANISHING_FRACTION * vmax
        })
        .collect();
    let mut c: Vec<f64> = v.iter().map(|v| (4.0 * v[1].atan2(v[0])).cos()).collect();
    let mut s: Vec<f64> = v.iter().map(|v| (4.0 * v[1].atan2(v[0])).sin()).collect();
    let mut known_s = known.clone();
    extend_from_known(&grid, &mut c, &mut known);
    extend_from_known(&grid, &mut s, &mut known_s);
    Ok(finish(grid, c, s))
}

/// Directions at a few points, smooth in between: a thin-plate spline (the smoothest
/// interpolant, r² log r) of (cos 4θ, sin 4θ) through the samples.
fn from_samples(domain: &Domain, grid: Grid, samples: &[(Point, f64)]) -> Result<CrossField> {
    if samples.is_empty() {
        return Err(Error::input(
            "direction field: samples: at least one sample is needed",
        ));
    }
    if samples.len() > MAX_SPLINE_SAMPLES {
        return Err(Error::input(format!(
            "direction field: samples: at most {MAX_SPLINE_SAMPLES} samples are supported, got {}",
            samples.len()
        )));
    }
    for (k, (p, deg)) in samples.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite() && deg.is_finite()) {
            return Err(Error::input(format!(
                "direction field: samples[{k}] is not finite"
            )));
        }
        if !domain.contains(*p) {
            return Err(Error::input(format!(
                "direction field: samples[{k}] at ({}, {}) is outside the domain",
                p[0], p[1]
            )));
        }
    }
    let pts: Vec<Point> = samples.iter().map(|s| s.0).collect();
    let vc: Vec<f64> = samples
        .iter()
        .map(|s| (4.0 * s.1.to_radians()).cos())
        .collect();
    let vs: Vec<f64> = samples
        .iter()
        .map(|s| (4.0 * s.1.to_radians()).sin())
        .collect();
    let tc = ThinPlate::fit(&pts, &vc);
    let ts = ThinPlate::fit(&pts, &vs);
    let (c, s): (Vec<f64>, Vec<f64>) = (0..grid.len())
        .into_par_iter()
        .map(|k| {
            let p = grid.node(k % grid.nx, k / grid.nx);
            (tc.eval(p), ts.eval(p))
        })
        .unzip();
    Ok(finish(grid, c, s))
}

/// f(p) = Σ w_i φ(|p − p_i|) + a0 + a1 x + a2 y, φ(r) = r² log r.
struct ThinPlate {
    centres: Vec<Point>,
    weights: Vec<f64>,
    affine: [f64; 3],
}

impl ThinPlate {
    fn kernel(r2: f64) -> f64 {
        if r2 <= 0.0 {
            0.0
        } else {
            0.5 * r2 * r2.ln()
        }
    }
    /// Fit through the samples with a plane as the polynomial part; with fewer than three
    /// samples, or collinear ones, the plane is not fixed and a constant is used instead.
    fn fit(p: &[Point], v: &[f64]) -> ThinPlate {
        let n = p.len();
        let with_plane = if n >= 3 { Self::solve(p, v, 3) } else { None };
        with_plane
            .or_else(|| Self::solve(p, v, 1))
            .unwrap_or_else(|| ThinPlate {
                centres: vec![],
                weights: vec![],
                affine: [v.iter().sum::<f64>() / n as f64, 0.0, 0.0],
            })
    }
    fn solve(p: &[Point], v: &[f64], terms: usize) -> Option<ThinPlate> {
        let n = p.len();
        let m = n + terms;
        let mut a = vec![0.0; m * m];
        let mut b = vec![0.0; m];
        for i in 0..n {
            for j in 0..n {
                let d = [p[i][0] - p[j][0], p[i][1] - p[j][1]];
                a[i * m + j] = Self::kernel(d[0] * d[0] + d[1] * d[1]);
            }
            let poly = [1.0, p[i][0], p[i][1]];
            for t in 0..terms {
                a[i * m + n + t] = poly[t];
                a[(n + t) * m + i] = poly[t];
            }
            b[i] = v[i];
        }
        let x = solve_dense(&mut a, &mut b, m)?;
        let mut affine = [0.0; 3];
        affine[..terms].copy_from_slice(&x[n..]);
        Some(ThinPlate {
            centres: p.to_vec(),
            weights: x[..n].to_vec(),
            affine,
        })
    }
    fn eval(&self, q: Point) -> f64 {
        let mut f = self.affine[0] + self.affine[1] * q[0] + self.affine[2] * q[1];
        for (c, w) in self.centres.iter().zip(&self.weights) {
            let d = [q[0] - c[0], q[1] - c[1]];
            f += w * Self::kernel(d[0] * d[0] + d[1] * d[1]);
        }
        f
    }
}

/// Gaussian elimination with partial pivoting; `None` if singular.
fn solve_dense(a: &mut [f64], b: &mut [f64], m: usize) -> Option<Vec<f64>> {
    let scale = a.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-300);
    for col in 0..m {
        let piv =
            (col..m).max_by(|&i, &j| a[i * m + col].abs().total_cmp(&a[j * m + col].abs()))?;
        if a[piv * m + col].abs() <= 1e-12 * scale {
            return None;
        }
        if piv != col {
            for k in 0..m {
                a.swap(piv * m + k, col * m + k);
            }
            b.swap(piv, col);
        }
        for row in col + 1..m {
            let f = a[row * m + col] / a[col * m + col];
            if f != 0.0 {
                for k in col..m {
                    a[row * m + k] -= f * a[col * m + k];
                }
                b[row] -= f * b[col];
            }
        }
    }
    let mut x = vec![0.0; m];
    for row in (0..m).rev() {
        let mut acc = b[row];
        for k in row + 1..m {
            acc -= a[row * m + k] * x[k];
        }
        x[row] = acc / a[row * m + row];
    }
    Some(x)
}

/// The grid a direction field given by the caller (a Python callable) is sampled on: a vector
/// expression's grid over a domain whose smallest size is `d_min`.
pub fn caller_grid(domain: &Domain, d_min: f64) -> Grid {
    grid_over(domain, d_min / NODES_PER_SPACING, MAX_DIRECTION_GRID_NODES)
}

/// Cross angles (radians) at the nodes of `grid` from the caller's vectors there, by a vector
/// expression's rules: a non-finite vector inside the domain or a region where the vectors
/// vanish is refused, isolated zeros and the outside are filled from their neighbours.
pub fn angles_from_vectors(
    domain: &Domain,
    grid: Grid,
    v: Vec<[f64; 2]>,
    what: &str,
) -> Result<super::GridValues> {
    let Repr::Grid { grid, c, s } = from_vectors(domain, grid, v, what)?.repr else {
        unreachable!("a vector field is stored on its grid")
    };
    let values = c.iter().zip(&s).map(|(c, s)| s.atan2(*c) / 4.0).collect();
    Ok(super::GridValues { grid, values })
}
