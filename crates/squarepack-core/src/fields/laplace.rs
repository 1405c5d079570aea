//! The 5-point Laplace equation on a background grid, for the nodes without a fixed value:
//! the "from the boundary" cross field's harmonic extension of (cos 4θ, sin 4θ) (paper §4.1's
//! relaxation, solved instead of iterated).
//!
//! Conjugate gradients preconditioned by a modified incomplete Cholesky factor, MIC(0), of the
//! 5-point matrix: it cuts the iterations several-fold against plain CG on the direction grids
//! of the benchmark cases. Both components share the matrix
//! and its factor and run in one loop, each stopping on its own. Serial on purpose: the
//! direction grid is capped at `MAX_DIRECTION_GRID_NODES` (80,000), the triangular solves are
//! sequential by nature, and a serial sum is the same on any number of threads. Stored on the
//! padded grid and swept four rows at a time (see [`wavefront`]), an iteration costs about
//! 5 ns per grid node on plate_hole, against 18 ns per unknown as a row list with neighbour
//! indices.

use super::Grid;

/// Stop: residual over right-hand side, per component. The largest angle error on the grid
/// nodes inside the domain, against a 1e-12 solve (`examples/bench_fields.rs`), stays below
/// 0.2° on the benchmark cases; ten times looser lets it reach degrees near the singular
/// points of airfoil_channel's cross.
pub(super) const CG_TOLERANCE: f64 = 1e-4;
/// Relaxation of the modification (1: MIC(0), 0: IC(0)): slightly below 1 keeps the pivots
/// away from zero where the fixed nodes cut the grid into thin strips.
const MIC_RELAXATION: f64 = 0.97;
/// A pivot below this fraction of its diagonal falls back to the unmodified IC(0) pivot.
const MIN_PIVOT_FRACTION: f64 = 0.1;

/// Rows of the grid whose triangular-solve chains are interleaved (see [`wavefront`]).
const WAVE_ROWS: usize = 4;

/// Two values per node, the two components side by side.
type Pair = [f64; 2];

/// The system on the grid with a ring of padding nodes: node (i, j) of the grid is
/// (j + 1)·`w` + i + 1. Every vector holds zeros at the padding and at fixed nodes, and the
/// per-node factors below are zero there too, so a stencil loop needs no test for a missing or
/// fixed neighbour: it reads a zero.
struct System {
    /// Padded row length, nx + 2.
    w: usize,
    nx: usize,
    ny: usize,
    /// The node's grid degree (the matrix diagonal) at unknowns.
    diag: Vec<f64>,
    /// 1 at unknowns.
    unknown: Vec<f64>,
    /// 1 / pivot of the MIC(0) factor at unknowns.
    inv: Vec<f64>,
}

impl System {
    /// Padded index of the first node of grid row j.
    #[inline]
    fn row(&self, j: usize) -> usize {
        (j + 1) * self.w + 1
    }
}

/// Solve for both components. `fixed[k]`: the values of node k if it is fixed; `start`: an
/// initial guess at every node (a coarser solution, a previous field), or zero; `tolerance`:
/// the stop, residual over right-hand side.
pub fn solve_pair(
    grid: &Grid,
    fixed: &[Option<(f64, f64)>],
    start: Option<(&[f64], &[f64])>,
    tolerance: f64,
) -> (Vec<f64>, Vec<f64>) {
    let (nx, ny) = (grid.nx, grid.ny);
    let w = nx + 2;
    let len = w * (ny + 2);
    let pad = |k: usize| (k / nx + 1) * w + k % nx + 1;
    let mut unknown = vec![0.0; len];
    let mut diag = vec![0.0; len];
    let mut b = vec![[0.0; 2]; len];
    let mut x = vec![[0.0; 2]; len];
    let mut values = vec![[0.0; 2]; len];
    for (k, f) in fixed.iter().enumerate() {
        if let Some((c, s)) = *f {
            values[pad(k)] = [c, s];
        } else {
            unknown[pad(k)] = 1.0;
        }
    }
    for (k, f) in fixed.iter().enumerate() {
        if f.is_some() {
            continue;
        }
        let (i, j, q) = (k % nx, k / nx, pad(k));
        diag[q] = [i > 0, i + 1 < nx, j > 0, j + 1 < ny]
            .iter()
            .filter(|&&e| e)
            .count() as f64;
        // The fixed neighbours' values move to the right-hand side (the padding holds zeros).
        for n in [q - 1, q + 1, q - w, q + w] {
            b[q] = [b[q][0] + values[n][0], b[q][1] + values[n][1]];
        }
        if let Some((c, s)) = start {
            x[q] = [c[k], s[k]];
        }
    }
    let inv = mic_pivots(w, &unknown, &diag)
        .iter()
        .map(|&d| if d == 0.0 { 0.0 } else { 1.0 / d })
        .collect();
    let system = System {
        w,
        nx,
        ny,
        diag,
        unknown,
        inv,
    };
    if unknown_count(&system) > 0 {
        pcg(
            &system,
            &b,
            &mut x,
            tolerance,
            (4 * (nx + ny) + 100).max(100),
        );
    }
    let mut c = vec![0.0; grid.len()];
    let mut s = vec![0.0; grid.len()];
    for k in 0..grid.len() {
        let q = pad(k);
        let v = if fixed[k].is_some() { values[q] } else { x[q] };
        c[k] = v[0];
        s[k] = v[1];
    }
    (c, s)
}

fn unknown_count(system: &System) -> usize {
    system.unknown.iter().filter(|&&u| u != 0.0).count()
}

/// The pivots of the MIC(0) factor L·D⁻¹·Lᵀ in the grid's row-major order, where a node's west
/// and south neighbours come before it (0 at fixed and padding nodes).
fn mic_pivots(w: usize, unknown: &[f64], diag: &[f64]) -> Vec<f64> {
    let mut d = vec![0.0; unknown.len()];
    let is_unknown = |q: usize| unknown[q] != 0.0;
    for k in 0..unknown.len() {
        if !is_unknown(k) {
            continue;
        }
        let (mut ic, mut fill) = (diag[k], 0.0);
        // Each earlier neighbour's coupling −1 removes 1/d from the pivot (IC(0)); the fill-in
        // IC(0) drops (to that neighbour's other later neighbour) is put back on the diagonal
        // (the modification), so the factor keeps the matrix's row sums.
        let (west, south) = (k - 1, k - w);
        if is_unknown(west) {
            ic -= 1.0 / d[west];
            if is_unknown(west + w) {
                fill += 1.0 / d[west];
            }
        }
        if is_unknown(south) {
            ic -= 1.0 / d[south];
            if is_unknown(south + 1) {
                fill += 1.0 / d[south];
            }
        }
        let mic = ic - MIC_RELAXATION * fill;
        d[k] = if mic > MIN_PIVOT_FRACTION * diag[k] {
            mic
        } else {
            ic
        };
    }
    d
}

/// One node's work in a triangular sweep: z at node k from its value `along` the row (west in
/// the forward sweep, east in the backward one) and `across` it (south, north); `acc`: the
/// partial sum of the node's row of the block.
trait Visit {
    fn visit(&mut self, k: usize, along: Pair, across: Pair, acc: &mut Pair) -> Pair;
    /// The across neighbour's z from memory (for the first row of a block).
    fn across(&self, k: usize) -> Pair;
}

/// Visit the grid rows `j0..j0 + K`, each from west to east, row j + 1 one node behind row j:
/// a node is visited after its west and south neighbours, as in row-major order, but the K
/// rows' chains are independent at every step, so the recurrence along the rows keeps K chains
/// in flight instead of waiting on one; the neighbours' values are passed on in registers.
/// `backward`: mirrored (east to west, from row j0 + K − 1 down, after the east and north
/// neighbours).
#[inline(always)]
fn wavefront<const K: usize, V: Visit>(
    sys: &System,
    j0: usize,
    backward: bool,
    v: &mut V,
    acc: &mut [Pair; K],
) {
    let nx = sys.nx;
    let rows: [usize; K] = std::array::from_fn(|r| {
        if backward {
            sys.row(j0 + K - 1 - r) + nx - 1
        } else {
            sys.row(j0 + r)
        }
    });
    // The latest z of each row (0: the padding before its first node).
    let mut last = [[0.0; 2]; K];
    let lead = (K - 1).min(nx + K - 1);
    for t in 0..lead {
        step::<K, V, true>(nx, &rows, backward, t, v, &mut last, acc);
    }
    for t in lead..nx {
        step::<K, V, false>(nx, &rows, backward, t, v, &mut last, acc);
    }
    for t in nx.max(lead)..nx + K - 1 {
        step::<K, V, true>(nx, &rows, backward, t, v, &mut last, acc);
    }
}

/// Step t of a wavefront: node t − r of every row r of the block (`CHECKED`: if it exists).
/// The rows go last to first, so row r still finds row r − 1's previous node, its across
/// neighbour, in `last`.
#[inline(always)]
fn step<const K: usize, V: Visit, const CHECKED: bool>(
    nx: usize,
    rows: &[usize; K],
    backward: bool,
    t: usize,
    v: &mut V,
    last: &mut [Pair; K],
    acc: &mut [Pair; K],
) {
    for r in (0..K).rev() {
        if CHECKED && !(t >= r && t - r < nx) {
            continue;
        }
        let k = if backward {
            rows[r] - (t - r)
        } else {
            rows[r] + (t - r)
        };
        let across = if r == 0 { v.across(k) } else { last[r - 1] };
        last[r] = v.visit(k, last[r], across, &mut acc[r]);
    }
}

/// Run `wavefront` over all rows, in blocks of `WAVE_ROWS` (forward: bottom up, backward: top
/// down), the leftover rows one by one; returns the sum of `visit`'s partial sums (one
/// accumulator per interleaved row keeps the additions off one serial chain).
fn sweep<V: Visit>(sys: &System, backward: bool, v: &mut V) -> Pair {
    let blocks = sys.ny / WAVE_ROWS;
    let mut acc = [[0.0; 2]; WAVE_ROWS];
    let mut single = [[0.0; 2]];
    if !backward {
        for b in 0..blocks {
            wavefront::<WAVE_ROWS, V>(sys, b * WAVE_ROWS, false, v, &mut acc);
        }
        for j in blocks * WAVE_ROWS..sys.ny {
            wavefront::<1, V>(sys, j, false, v, &mut single);
        }
    } else {
        for j in (blocks * WAVE_ROWS..sys.ny).rev() {
            wavefront::<1, V>(sys, j, true, v, &mut single);
        }
        for b in (0..blocks).rev() {
            wavefront::<WAVE_ROWS, V>(sys, b * WAVE_ROWS, true, v, &mut acc);
        }
    }
    add(total(&acc), single[0])
}

#[inline(always)]
fn add(a: Pair, b: Pair) -> Pair {
    [a[0] + b[0], a[1] + b[1]]
}
#[inline(always)]
fn sub(a: Pair, b: Pair) -> Pair {
    [a[0] - b[0], a[1] - b[1]]
}
#[inline(always)]
fn mul(a: Pair, b: Pair) -> Pair {
    [a[0] * b[0], a[1] * b[1]]
}
#[inline(always)]
fn scale(a: Pair, f: f64) -> Pair {
    [a[0] * f, a[1] * f]
}

fn total(parts: &[Pair]) -> Pair {
    parts.iter().fold([0.0; 2], |a, &p| add(a, p))
}

/// The CG update of r by α, then the forward solve of z = M⁻¹ r for M = (D − L) D⁻¹ (D − Lᵀ),
/// L the strictly lower couplings (all −1); sums rᵀr.
struct Forward<'a> {
    w: usize,
    inv: &'a [f64],
    alpha: Pair,
    ap: &'a [Pair],
    r: &'a mut [Pair],
    z: &'a mut [Pair],
}

impl Visit for Forward<'_> {
    #[inline(always)]
    fn visit(&mut self, k: usize, west: Pair, south: Pair, acc: &mut Pair) -> Pair {
        let r = sub(self.r[k], mul(self.alpha, self.ap[k]));
        self.r[k] = r;
        *acc = add(*acc, mul(r, r));
        let z = scale(add(add(r, west), south), self.inv[k]);
        self.z[k] = z;
        z
    }
    #[inline(always)]
    fn across(&self, k: usize) -> Pair {
        self.z[k - self.w]
    }
}

/// The backward solve of M⁻¹ on z in place; sums rᵀz.
struct Backward<'a> {
    w: usize,
    inv: &'a [f64],
    r: &'a [Pair],
    z: &'a mut [Pair],
}

impl Visit for Backward<'_> {
    #[inline(always)]
    fn visit(&mut self, k: usize, east: Pair, north: Pair, acc: &mut Pair) -> Pair {
        let z = add(self.z[k], scale(add(east, north), self.inv[k]));
        self.z[k] = z;
        *acc = add(*acc, mul(self.r[k], z));
        z
    }
    #[inline(always)]
    fn across(&self, k: usize) -> Pair {
        self.z[k + self.w]
    }
}

/// x = x + α p (the previous step's update of x, deferred to here, where it streams), p = z +
/// β p, then ap = A p; returns pᵀAp. Row j + 1 of p is updated before row j of ap reads it.
#[allow(clippy::too_many_arguments)]
fn direction_and_apply(
    sys: &System,
    alpha: Pair,
    beta: Pair,
    z: &[Pair],
    x: &mut [Pair],
    p: &mut [Pair],
    ap: &mut [Pair],
) -> Pair {
    let (w, nx) = (sys.w, sys.nx);
    let update = |x: &mut [Pair], p: &mut [Pair], j: usize| {
        let k0 = sys.row(j);
        let rows = x[k0..k0 + nx].iter_mut().zip(&mut p[k0..k0 + nx]);
        for ((x, p), z) in rows.zip(&z[k0..k0 + nx]) {
            *x = add(*x, mul(alpha, *p));
            *p = add(*z, mul(beta, *p));
        }
    };
    let (mut even, mut odd) = ([0.0; 2], [0.0; 2]);
    update(x, p, 0);
    for j in 0..sys.ny {
        if j + 1 < sys.ny {
            update(x, p, j + 1);
        }
        let k0 = sys.row(j);
        let centre = &p[k0 - 1..k0 + nx + 1];
        let south = &p[k0 - w..k0 - w + nx];
        let north = &p[k0 + w..k0 + w + nx];
        let diag = &sys.diag[k0..k0 + nx];
        let unknown = &sys.unknown[k0..k0 + nx];
        let out = &mut ap[k0..k0 + nx];
        let node = |i: usize| {
            let neighbours = add(add(centre[i], centre[i + 2]), add(south[i], north[i]));
            scale(sub(scale(centre[i + 1], diag[i]), neighbours), unknown[i])
        };
        let mut i = 0;
        while i + 1 < nx {
            let (a, b) = (node(i), node(i + 1));
            out[i] = a;
            out[i + 1] = b;
            even = add(even, mul(centre[i + 1], a));
            odd = add(odd, mul(centre[i + 2], b));
            i += 2;
        }
        if i < nx {
            let a = node(i);
            out[i] = a;
            even = add(even, mul(centre[i + 1], a));
        }
    }
    add(even, odd)
}

fn forward(sys: &System, alpha: Pair, ap: &[Pair], r: &mut [Pair], z: &mut [Pair]) -> Pair {
    let (w, inv) = (sys.w, &sys.inv[..]);
    sweep(
        sys,
        false,
        &mut Forward {
            w,
            inv,
            alpha,
            ap,
            r,
            z,
        },
    )
}

fn backward(sys: &System, r: &[Pair], z: &mut [Pair]) -> Pair {
    let (w, inv) = (sys.w, &sys.inv[..]);
    sweep(sys, true, &mut Backward { w, inv, r, z })
}

/// Two independent preconditioned CG runs in one loop (component 0 and 1 of every vector).
fn pcg(sys: &System, b: &[Pair], x: &mut [Pair], tolerance: f64, max_iterations: usize) {
    let n = b.len();
    let zero = [0.0; 2];
    let mut ap = vec![zero; n];
    let mut z = vec![zero; n];
    // r = b − A x: the direction step with z = 0, β = 1 sets p = x.
    let mut p = x.to_vec();
    direction_and_apply(sys, zero, [1.0; 2], &z, x, &mut p, &mut ap);
    let mut r: Vec<Pair> = b.iter().zip(&ap).map(|(&b, &a)| sub(b, a)).collect();
    p.fill(zero);
    let bb = b.iter().fold(zero, |acc, &v| add(acc, mul(v, v)));
    let limit = [0, 1].map(|c| (tolerance * tolerance * bb[c]).max(1e-300));
    let mut rr = forward(sys, zero, &ap, &mut r, &mut z);
    let mut rz = backward(sys, &r, &mut z);
    let (mut alpha, mut beta) = (zero, zero);
    for _ in 0..max_iterations {
        let active = [rr[0] > limit[0], rr[1] > limit[1]];
        if !active[0] && !active[1] {
            break;
        }
        // num / den per active component (0: a converged component stays as it is).
        let quotient = |num: Pair, den: Pair| {
            [0, 1].map(|c| {
                if active[c] && den[c] > 0.0 {
                    num[c] / den[c]
                } else {
                    0.0
                }
            })
        };
        let pap = direction_and_apply(sys, alpha, beta, &z, x, &mut p, &mut ap);
        alpha = quotient(rz, pap);
        rr = forward(sys, alpha, &ap, &mut r, &mut z);
        let rz_new = backward(sys, &r, &mut z);
        beta = quotient(rz_new, rz);
        rz = rz_new;
        if alpha == [0.0, 0.0] {
            break; // both components stalled (pᵀAp ≤ 0 cannot happen for this matrix)
        }
    }
    // The last step's update of x.
    for (x, p) in x.iter_mut().zip(&p) {
        *x = add(*x, mul(alpha, *p));
    }
}
