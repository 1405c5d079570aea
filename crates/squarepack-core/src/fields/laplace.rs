//! The 5-point Laplace equation on a background grid, for the nodes without a fixed value:
//! the "from the boundary" cross field's harmonic extension of (cos 4θ, sin 4θ) (paper §4.1's
//! relaxation, solved instead of iterated).
//!
//! Conjugate gradients preconditioned by a modified incomplete Cholesky factor, MIC(0), of the
//! 5-point matrix: on plate_hole's 5,800-node grid plain CG took 125 and 112 iterations for the
//! two components, MIC(0)-CG takes 19 (the field build 11 → 3.5 ms). Both components share the matrix
//! and its factor and run in one loop, each stopping on its own. Serial on purpose: the
//! direction grid is capped at `MAX_DIRECTION_GRID_NODES` (80,000), the triangular solves are
//! sequential by nature, and a serial sum is the same on any number of threads.

use super::Grid;

/// Stop: residual over right-hand side, per component. Largest angle error on the grid nodes
/// inside the domain against a 1e-12 solve (examples/bench_fields): plate_hole 0.021°, annulus
/// 0.010°, lbracket 0.039°, airfoil_channel 0.18°; 1e-3 was too loose (0.46°, 0.8°, and 14.7°
/// near airfoil_channel's singular points).
pub(super) const CG_TOLERANCE: f64 = 1e-4;
/// Relaxation of the modification (1: MIC(0), 0: IC(0)): slightly below 1 keeps the pivots
/// away from zero where the fixed nodes cut the grid into thin strips.
const MIC_RELAXATION: f64 = 0.97;
/// A pivot below this fraction of its diagonal falls back to the unmodified IC(0) pivot.
const MIN_PIVOT_FRACTION: f64 = 0.1;

const NONE: u32 = u32::MAX;

/// One unknown of the system: its diagonal (the node's grid degree) and its unknown
/// neighbours, west, east, south, north (`NONE`: absent or fixed).
#[derive(Clone, Copy)]
struct Row {
    diag: f64,
    nb: [u32; 4],
}
const WEST: usize = 0;
const EAST: usize = 1;
const SOUTH: usize = 2;
const NORTH: usize = 3;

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
    let unknown: Vec<usize> = (0..grid.len()).filter(|&k| fixed[k].is_none()).collect();
    let mut index = vec![NONE; grid.len()];
    for (u, &k) in unknown.iter().enumerate() {
        index[k] = u as u32;
    }
    let grid_nb = |k: usize| {
        let (i, j) = (k % nx, k / nx);
        [
            (i > 0).then(|| k - 1),
            (i + 1 < nx).then(|| k + 1),
            (j > 0).then(|| k - nx),
            (j + 1 < ny).then(|| k + nx),
        ]
    };
    let mut rows = Vec::with_capacity(unknown.len());
    let mut b = Vec::with_capacity(unknown.len());
    for &k in &unknown {
        let nb = grid_nb(k);
        let mut rhs = [0.0, 0.0];
        for q in nb.iter().flatten() {
            if let Some((c, s)) = fixed[*q] {
                rhs[0] += c;
                rhs[1] += s;
            }
        }
        rows.push(Row {
            diag: nb.iter().flatten().count() as f64,
            nb: nb.map(|q| q.map_or(NONE, |q| index[q])),
        });
        b.push(rhs);
    }
    let x = match start {
        Some((c, s)) => unknown.iter().map(|&k| [c[k], s[k]]).collect(),
        None => vec![[0.0, 0.0]; unknown.len()],
    };
    let x = pcg(&rows, &b, x, tolerance, (4 * (nx + ny) + 100).max(100));
    let mut c: Vec<f64> = fixed.iter().map(|f| f.map_or(0.0, |v| v.0)).collect();
    let mut s: Vec<f64> = fixed.iter().map(|f| f.map_or(0.0, |v| v.1)).collect();
    for (u, &k) in unknown.iter().enumerate() {
        c[k] = x[u][0];
        s[k] = x[u][1];
    }
    (c, s)
}

/// The pivots of the MIC(0) factor L·D⁻¹·Lᵀ, in the unknowns' (row-major) order, where a
/// node's west and south neighbours come before it.
fn mic_pivots(rows: &[Row]) -> Vec<f64> {
    let mut d = vec![0.0; rows.len()];
    for (u, row) in rows.iter().enumerate() {
        let (mut ic, mut fill) = (row.diag, 0.0);
        // Each earlier neighbour's coupling −1 removes 1/d from the pivot (IC(0)); the fill-in
        // IC(0) drops (to that neighbour's other later neighbour) is put back on the diagonal
        // (the modification), so the factor keeps the matrix's row sums.
        if let Some(w) = earlier(row.nb[WEST]) {
            ic -= 1.0 / d[w];
            if rows[w].nb[NORTH] != NONE {
                fill += 1.0 / d[w];
            }
        }
        if let Some(s) = earlier(row.nb[SOUTH]) {
            ic -= 1.0 / d[s];
            if rows[s].nb[EAST] != NONE {
                fill += 1.0 / d[s];
            }
        }
        let mic = ic - MIC_RELAXATION * fill;
        d[u] = if mic > MIN_PIVOT_FRACTION * row.diag {
            mic
        } else {
            ic
        };
    }
    d
}

#[inline]
fn earlier(q: u32) -> Option<usize> {
    (q != NONE).then_some(q as usize)
}

/// z = M⁻¹ r for M = (D − L) D⁻¹ (D − Lᵀ), L the strictly lower couplings (all −1); `inv`
/// holds 1/D (each step waits for the previous one, so a multiply, not a division).
fn precondition(rows: &[Row], inv: &[f64], r: &[[f64; 2]], z: &mut [[f64; 2]]) {
    for u in 0..rows.len() {
        let mut y = r[u];
        for q in [rows[u].nb[WEST], rows[u].nb[SOUTH]] {
            if q != NONE {
                y[0] += z[q as usize][0];
                y[1] += z[q as usize][1];
            }
        }
        z[u] = [y[0] * inv[u], y[1] * inv[u]];
    }
    for u in (0..rows.len()).rev() {
        let mut t = [0.0, 0.0];
        for q in [rows[u].nb[EAST], rows[u].nb[NORTH]] {
            if q != NONE {
                t[0] += z[q as usize][0];
                t[1] += z[q as usize][1];
            }
        }
        z[u] = [z[u][0] + t[0] * inv[u], z[u][1] + t[1] * inv[u]];
    }
}

fn apply(rows: &[Row], x: &[[f64; 2]], out: &mut [[f64; 2]]) {
    for (u, row) in rows.iter().enumerate() {
        let mut acc = [row.diag * x[u][0], row.diag * x[u][1]];
        for &q in &row.nb {
            if q != NONE {
                acc[0] -= x[q as usize][0];
                acc[1] -= x[q as usize][1];
            }
        }
        out[u] = acc;
    }
}

fn dot(a: &[[f64; 2]], b: &[[f64; 2]]) -> [f64; 2] {
    a.iter().zip(b).fold([0.0, 0.0], |acc, (x, y)| {
        [acc[0] + x[0] * y[0], acc[1] + x[1] * y[1]]
    })
}

/// Two independent preconditioned CG runs in one loop (component 0 and 1 of every vector).
fn pcg(
    rows: &[Row],
    b: &[[f64; 2]],
    mut x: Vec<[f64; 2]>,
    tolerance: f64,
    max_iterations: usize,
) -> Vec<[f64; 2]> {
    let n = rows.len();
    if n == 0 {
        return x;
    }
    let inv: Vec<f64> = mic_pivots(rows).iter().map(|d| 1.0 / d).collect();
    let mut r = vec![[0.0, 0.0]; n];
    apply(rows, &x, &mut r);
    for (r, b) in r.iter_mut().zip(b) {
        *r = [b[0] - r[0], b[1] - r[1]];
    }
    let bb = dot(b, b);
    let limit = [0, 1].map(|c| (tolerance * tolerance * bb[c]).max(1e-300));
    let mut z = vec![[0.0, 0.0]; n];
    precondition(rows, &inv, &r, &mut z);
    let mut p = z.clone();
    let mut ap = vec![[0.0, 0.0]; n];
    let mut rz = dot(&r, &z);
    let mut rr = dot(&r, &r);
    for _ in 0..max_iterations {
        let active = [rr[0] > limit[0], rr[1] > limit[1]];
        if !active[0] && !active[1] {
            break;
        }
        // num / den per active component (0: a converged component stays as it is).
        let quotient = |num: [f64; 2], den: [f64; 2]| {
            [0, 1].map(|c| {
                if active[c] && den[c] > 0.0 {
                    num[c] / den[c]
                } else {
                    0.0
                }
            })
        };
        apply(rows, &p, &mut ap);
        let alpha = quotient(rz, dot(&p, &ap));
        for u in 0..n {
            for c in 0..2 {
                x[u][c] += alpha[c] * p[u][c];
                r[u][c] -= alpha[c] * ap[u][c];
            }
        }
        precondition(rows, &inv, &r, &mut z);
        let rz_new = dot(&r, &z);
        rr = dot(&r, &r);
        let beta = quotient(rz_new, rz);
        for u in 0..n {
            for c in 0..2 {
                p[u][c] = z[u][c] + beta[c] * p[u][c];
            }
        }
        rz = rz_new;
        if alpha == [0.0, 0.0] {
            break; // both components stalled (pᵀAp ≤ 0 cannot happen for this matrix)
        }
    }
    x
}
