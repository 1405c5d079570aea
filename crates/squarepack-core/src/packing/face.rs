//! Step 3: cells packed in the face. An initial population from a quadtree sized by the
//! spacing (paper §4.3), then the dynamics of eq. (4) with the square-cell force, with
//! population control: cells added where the lattice has a gap, removed where they overlap.
//! The boundary cells are fixed and keep the face cells inside.

use super::force::{CellState, ForceModel, ForceSum};
use super::neighbours::{BucketMap, CellGrid};
use crate::error::{Error, Result};
use crate::fields::Tensor;
use crate::geometry::Domain;
use crate::mesh::Point;
use crate::params::{ForceKind, Integrator, PackingParams};
use crate::progress::Progress;
use rayon::prelude::*;

/// First-order step (method README: η ≈ 0.1–0.2; η ≥ 0.3 oscillated): displacement per unit
/// force, as a fraction of the local spacing.
const STEP: f64 = 0.15;
/// Largest move of one cell in one step, as a fraction of its spacing (method README: 0.2·s).
const MAX_STEP: f64 = 0.2;
/// Second-order variant of eq. (4), semi-implicit Euler with m = 1: the velocity kept from one
/// step to the next, 1 − c·dt/m.
const MOMENTUM: f64 = 0.6;
/// Neighbours are searched within this many spacings (the L^8 ball of radius 1.5·l0 reaches
/// 1.95·l0 along a diagonal, with room for neighbours up to 15% larger).
const SEARCH_RADIUS: f64 = 2.3;
/// Population control deletes a cell whose nearest neighbour is closer than this fraction of
/// the stable distance (method README: 0.8; 0.5–0.7 left squeezed pairs).
const DELETE_RATIO: f64 = 0.8;
/// ... and inserts a cell at a free side-by-side position only if its nearest neighbour there
/// would be farther than this (hysteresis against insert/delete cycles).
const INSERT_RATIO: f64 = 0.9;
/// A new cell must be at least this many spacings from the boundary (the boundary row sits at 1).
const INSERT_BOUNDARY_GAP: f64 = 0.75;
/// Face cells may not come closer to the boundary than this many spacings; closer ones are put
/// back inside (overlap with the boundary cells is then resolved by population control).
const MIN_BOUNDARY_GAP: f64 = 0.4;
/// The dynamics settle for this many iterations before population control first acts ...
const WARMUP_ITERATIONS: usize = 20;
/// ... or this many when they start from a previous packing, already near equilibrium.
const WARM_WARMUP_ITERATIONS: usize = 5;
/// Iterations between two population-control rounds ...
const POPULATION_INTERVAL: usize = 15;
/// ... or this many from a previous packing, whose few new cells settle within a few steps.
/// Chosen with `WARM_TOLERANCE_FACTOR` on small changes of the benchmark cases (a hole moved,
/// d scaled by 0.9–1.1, the cross turned by 5°; `benchmarks/remesh_warm.py --wide`): the
/// fewest warm iterations that keep ε_t and ε_g of a packing from scratch; a shorter interval
/// lets ε_t rise.
const WARM_POPULATION_INTERVAL: usize = 4;
/// Population control acts only near equilibrium: mean movement below this fraction of s ...
const POPULATION_RESIDUAL: f64 = 0.01;
/// ... or after this many intervals without reaching it.
const POPULATION_PATIENCE: usize = 3;
/// Hard stop of population control (method README: without one, insert/delete cycled
/// hundreds of times where the lattice cannot fit).
const MAX_POPULATION_ROUNDS: usize = 12;
/// ... or this many from a refined coarser packing, whose rounds insert ever fewer cells
/// (plate_hole at 2·10⁵ elements, the 12 rounds: 81 cells of 49 000). Measured at 0.9–2·10⁵
/// elements (plate_hole, lbracket): 6 rounds, 27 iterations against 51, ε_g and the smallest
/// scaled Jacobian within 0.001 and 0.007 of 12's; at 3 the dynamics ran on to the tolerance
/// as long as with 12, and the smallest scaled Jacobian fell by 0.04–0.08.
const REFINED_POPULATION_ROUNDS: usize = 6;
/// After the dynamics, a cell this close to another (fraction of l0) is a duplicate.
const DUPLICATE_RATIO: f64 = 0.5;
/// After population control has settled, the run stops when the mean movement has not fallen
/// below `STAGNATION_GAIN` times its lowest value for this many iterations.
const STAGNATION_WINDOW: usize = 80;
const STAGNATION_GAIN: f64 = 0.9;
/// A warm start begins near equilibrium: its last iterations change nothing measurable, so it
/// stops at this multiple of the tolerance (see `WARM_POPULATION_INTERVAL`); much looser, ε_g
/// falls behind a packing from scratch.
const WARM_TOLERANCE_FACTOR: f64 = 15.0;
/// A refined coarser packing has its rows and defects in place, but its cells are a quarter
/// of a cell off where the coarse cells were split: it stops at this multiple of the
/// tolerance. Measured on plate_hole at 9·10⁴ elements: ε_g 0.014 and the smallest scaled
/// Jacobian 0.70 (from scratch 0.015 and 0.71) for 16% more cell steps than at 5 (0.015,
/// 0.60), whose looser packing the smoothing then took longer over; 15 left plate_hole's ε_g
/// at 0.016 at 2·10⁵ elements.
const REFINED_TOLERANCE_FACTOR: f64 = 2.0;
/// A cell whose last move was shorter than this many tolerances (in spacings), and near which
/// no cell moved farther, sleeps: the next iteration keeps it where it is without computing
/// its force, which changes only when a cell within its reach moves. The stopping rule calls a
/// packing done when its cells move less than the tolerance on average; a sleeping cell and
/// its neighbours are done locally. Measured on the benchmark cases: ε_t, ε_g and alignment
/// as without sleeping within 0.0003 and 0.03° but on lbracket, whose mesh gains two quads
/// (ε_t 0.0188 → 0.0205, ε_g 0.0398 → 0.0395), while at 10⁶ elements of a uniform field (rows
/// settling along the boundary, the lattice inside at rest) the dynamics compute an eighth of
/// the cell steps; at 3 tolerances more cases move, and by more.
const SLEEP_TOLERANCES: f64 = 1.0;
/// A cell that moves wakes the cells within this many of its spacings: the neighbour search
/// radius, plus a step, with room for neighbours 15% larger (see `SEARCH_RADIUS`).
const WAKE_RADIUS: f64 = 1.15 * (SEARCH_RADIUS + MAX_STEP);
/// A plain distance this far inside a ratio's bound is inside it whatever the rounding of the
/// pair frame's norm (which is at most the plain distance; see `control_population`).
const QUICK_MARGIN: f64 = 1.0 - 1e-9;
/// Progress is reported every this many iterations.
const REPORT_EVERY: usize = 5;

/// What the dynamics did.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct PackingStats {
    /// Face cells at the start of the dynamics.
    pub initial_cells: usize,
    /// Face cells at the end.
    pub final_cells: usize,
    /// Vertex and edge cells (fixed on the boundary).
    pub boundary_cells: usize,
    /// Iterations of the dynamics run.
    pub iterations: usize,
    /// The mean movement fell below the tolerance.
    pub converged: bool,
    /// Stopped because the movement no longer fell (see `STAGNATION_WINDOW`).
    pub stagnated: bool,
    /// Mean movement / spacing of the last iteration.
    pub residual: f64,
    /// Cells added by population control.
    pub inserted: usize,
    /// Cells removed by population control.
    pub deleted: usize,
    /// Rounds of population control.
    pub population_rounds: usize,
    /// Cell steps computed (a sleeping cell's iterations are not counted), on this level.
    pub cell_steps: usize,
    /// Coarser packings this one was refined from (0: seeded directly; `packing/levels.rs`).
    pub coarse_levels: usize,
    /// Mean movement / spacing after each iteration (the convergence history).
    pub history: Vec<f64>,
    /// Seconds spent seeding the face cells (with the coarser packings, if any).
    pub seconds_seeding: f64,
    /// Seconds spent in the dynamics.
    pub seconds_dynamics: f64,
}

/// Where the face cells came from, which sets how soon population control acts and when the
/// dynamics stop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// A fresh seeding (lattice or quadtree): the dynamics settle first.
    Fresh,
    /// A previous packing carried to the new case: near equilibrium from the first step.
    Warm,
    /// A coarser packing of the same face, refined (`packing/levels.rs`): its long-range
    /// order is settled, its cells not yet.
    Refined,
}

/// When population control acts and when the dynamics stop.
struct Schedule {
    /// Iterations before population control first acts.
    warmup: usize,
    /// Iterations between two population-control rounds.
    interval: usize,
    /// The tolerance, as a multiple of `PackingParams::tolerance`.
    tolerance_factor: f64,
    /// Population-control rounds at most.
    max_rounds: usize,
}

impl Start {
    fn schedule(self) -> Schedule {
        match self {
            Start::Fresh => Schedule {
                warmup: WARMUP_ITERATIONS,
                interval: POPULATION_INTERVAL,
                tolerance_factor: 1.0,
                max_rounds: MAX_POPULATION_ROUNDS,
            },
            Start::Warm => Schedule {
                warmup: WARM_WARMUP_ITERATIONS,
                interval: WARM_POPULATION_INTERVAL,
                tolerance_factor: WARM_TOLERANCE_FACTOR,
                max_rounds: MAX_POPULATION_ROUNDS,
            },
            // A refined packing's gaps are few and local, as a warm start's (plate_hole at
            // 2·10⁵ elements: 57 cells inserted into 49 000 in its rounds).
            Start::Refined => Schedule {
                warmup: WARM_WARMUP_ITERATIONS,
                interval: WARM_POPULATION_INTERVAL,
                tolerance_factor: REFINED_TOLERANCE_FACTOR,
                max_rounds: REFINED_POPULATION_ROUNDS,
            },
        }
    }
}

/// The fields the dynamics read: spacing s(p) and cross angle θ(p), and for rectangles the
/// packing metric M(p) (the mesh's metric over the spacing factor squared).
pub struct Fieldview<'a> {
    pub spacing: &'a (dyn Fn(Point) -> f64 + Sync),
    pub angle: &'a (dyn Fn(Point) -> f64 + Sync),
    pub metric: Option<&'a (dyn Fn(Point) -> Tensor + Sync)>,
}

impl Fieldview<'_> {
    #[inline]
    pub(crate) fn state(&self, x: Point) -> CellState {
        match self.metric {
            None => CellState::new(x, (self.spacing)(x), (self.angle)(x)),
            Some(m) => CellState::rectangle(x, (self.angle)(x), m(x)),
        }
    }
}

/// The force the parameters ask for.
pub fn force_model(params: &PackingParams) -> ForceModel {
    match params.force {
        ForceKind::LpNorm => ForceModel::LpNorm {
            p: params.norm_exponent,
        },
        ForceKind::Corners => ForceModel::Corners {
            weight: super::force::CORNER_WEIGHT,
        },
    }
}

/// Run the dynamics of the face cells among the fixed boundary cells until equilibrium.
pub fn relax_face_cells(
    domain: &Domain,
    fields: &Fieldview,
    fixed: &[Point],
    mut free: Vec<Point>,
    params: &PackingParams,
    start: Start,
    progress: &dyn Progress,
) -> Result<(Vec<Point>, PackingStats)> {
    let started = std::time::Instant::now();
    let model = force_model(params);
    let fixed_states: Vec<CellState> = fixed.par_iter().map(|&x| fields.state(x)).collect();
    let mut stats = PackingStats {
        initial_cells: free.len(),
        boundary_cells: fixed.len(),
        ..Default::default()
    };
    let nfixed = fixed.len();
    // The states of the fixed cells, then those of the free cells (refilled every iteration),
    // and their centres: buffers kept across iterations. The free cells' states come from the
    // previous iteration's step, except at the start and after population control.
    let mut all: Vec<CellState> = fixed_states;
    let mut positions: Vec<Point> = Vec::with_capacity(nfixed + free.len());
    let mut states_known = false;
    let mut velocity = vec![[0.0; 2]; free.len()];
    // Which free cells this iteration steps (see `SLEEP_TOLERANCES`).
    let mut awake = vec![true; free.len()];
    // Per cell, a lower bound on its distance to the boundary: the computed distance at its
    // last boundary query less the path it has moved since (the distance is 1-Lipschitz).
    // A step asks the domain only when this bound could fall below the put-back threshold: on
    // small domains nearly every cell is near the boundary, and the query would be most of the
    // cost of a step. NEG_INFINITY means unknown: ask at the next step.
    let mut clearance = vec![f64::NEG_INFINITY; free.len()];
    let margin = domain.query_margin();
    let mut last_round = 0;
    let mut settled = free.is_empty();
    let mut residual = f64::INFINITY;
    let (mut best_residual, mut best_at) = (f64::INFINITY, 0);
    let Schedule {
        warmup,
        interval,
        tolerance_factor,
        max_rounds,
    } = start.schedule();
    let tolerance = tolerance_factor * params.tolerance;
    for it in 0..params.max_iterations {
        if progress.cancelled() {
            return Err(Error::Cancelled);
        }
        if !states_known {
            all.truncate(nfixed);
            all.par_extend(free.par_iter().map(|&x| fields.state(x)));
            positions.clear();
            positions.extend(all.iter().map(|c| c.x));
        }
        // No pair of square cells farther apart than the force's reach with the largest side
        // around feels a force: the search needs no wider radius (on a uniform field it
        // visits two thirds of the buckets SEARCH_RADIUS does).
        let max_side = all.iter().map(|c| c.side).fold(0.0, f64::max);
        let force_reach = model
            .force_reach()
            .map(|k| move |side: f64| k * 0.5 * (side + max_side));
        let bucket = mean_side(&all);
        let grid = CellGrid::build(&positions, bucket);

        if !settled && it >= warmup && (stats.population_rounds == 0 || it >= last_round + interval)
        {
            let waited = it >= last_round + POPULATION_PATIENCE * interval;
            if residual < POPULATION_RESIDUAL || waited {
                let changed = control_population(
                    domain,
                    fields,
                    &model,
                    &mut all,
                    nfixed,
                    &grid,
                    &mut free,
                    &mut clearance,
                    &mut stats,
                );
                last_round = it;
                stats.population_rounds += 1;
                if changed == 0 || stats.population_rounds >= max_rounds {
                    settled = true;
                }
                if changed > 0 {
                    velocity = vec![[0.0; 2]; free.len()];
                    awake = vec![true; free.len()];
                    positions.clear();
                    positions.extend(all.iter().map(|c| c.x));
                    continue; // the grid is stale
                }
            }
        }
        let states = &all[nfixed..];

        // One cell's step: the force on it, then its move. Each reads only the states of
        // this iteration, so the cells are independent and any order or thread count gives
        // the same numbers.
        let step = |i: usize| -> (Point, Point, f64, f64, CellState) {
            let a = &states[i];
            let me = (nfixed + i) as u32;
            let radius = match force_reach {
                Some(reach) if !a.is_rectangle() => (SEARCH_RADIUS * a.side).min(reach(a.side)),
                _ => SEARCH_RADIUS * a.side,
            };
            let mut sum = ForceSum::new(&model, a);
            grid.for_each_near(a.x, radius, |j| {
                if j != me {
                    sum.offer(&all[j as usize]);
                }
            });
            let force = sum.total();
            let s = a.short_side();
            let k = STEP * a.step_scale();
            let mut v = [k * force[0], k * force[1]];
            if params.integrator == Integrator::SecondOrder {
                v = [
                    MOMENTUM * velocity[i][0] + v[0],
                    MOMENTUM * velocity[i][1] + v[1],
                ];
            }
            let len = v[0].hypot(v[1]);
            if len > MAX_STEP * s {
                v = [v[0] * MAX_STEP * s / len, v[1] * MAX_STEP * s / len];
            }
            let mut q = [free[i][0] + v[0], free[i][1] + v[1]];
            let step = (q[0] - free[i][0]).hypot(q[1] - free[i][1]);
            let mut moved = step / s;
            let mut left = clearance[i] - step;
            // The query puts the cell back only if q is outside or closer than
            // MIN_BOUNDARY_GAP·s, with s of this step (known here, so a varying spacing
            // needs no slack). When the bound less the domain's margin clears that, the
            // query would find q inside and farther (`Domain::query_margin`): skipping it
            // cannot change a put-back, and every cell not cleared is asked.
            // A NaN bound (a NaN force) is not clear, so it asks.
            let clear = left - margin >= MIN_BOUNDARY_GAP * s;
            if !clear {
                let b = domain.closest_boundary(q);
                if !domain.contains(q) || b.distance < MIN_BOUNDARY_GAP * s {
                    // Put it back inside, half a cell off the boundary (domain on the left).
                    let n = [-b.tangent[1], b.tangent[0]];
                    q = [b.point[0] + 0.5 * s * n[0], b.point[1] + 0.5 * s * n[1]];
                    v = [0.0, 0.0];
                    moved = (q[0] - free[i][0]).hypot(q[1] - free[i][1]) / s;
                    // The new position was not asked about.
                    left = f64::NEG_INFINITY;
                } else {
                    left = b.distance;
                }
            }
            // The state at the new position, for the next iteration: computed here, the
            // states cost no fan-out of their own.
            (q, v, left, moved, fields.state(q))
        };
        // One fan-out per iteration, even for a few dozen cells: a cell's step costs enough
        // that a second core pays for the fan-out whenever it is free. Only the awake cells
        // step; the others keep their place, state and clearance, and lose their velocity.
        let active: Vec<u32> = (0..free.len() as u32)
            .filter(|&i| awake[i as usize])
            .collect();
        let moves: Vec<(Point, Point, f64, f64, CellState)> =
            active.par_iter().map(|&i| step(i as usize)).collect();
        stats.cell_steps += active.len();
        // Wake the cells near every cell that moved more than a sleeper may (the grid holds
        // this iteration's positions, where the neighbours felt it).
        let sleep_move = SLEEP_TOLERANCES * tolerance;
        awake.iter_mut().for_each(|a| *a = false);
        for (&i, m) in active.iter().zip(&moves) {
            if m.3 >= sleep_move || m.3.is_nan() {
                let a = &states[i as usize];
                grid.for_each_near(a.x, WAKE_RADIUS * a.side, |j| {
                    if let Some(k) = (j as usize).checked_sub(nfixed) {
                        awake[k] = true;
                    }
                });
            }
        }
        velocity.iter_mut().for_each(|v| *v = [0.0, 0.0]);
        // The sleepers moved 0: summed in index order, the total is the same as over all cells.
        let mut total = 0.0;
        for (&i, (q, v, left, moved, state)) in active.iter().zip(moves) {
            let i = i as usize;
            free[i] = q;
            velocity[i] = v;
            clearance[i] = left;
            all[nfixed + i] = state;
            positions[nfixed + i] = q;
            total += moved;
        }
        states_known = true;
        residual = if free.is_empty() {
            0.0
        } else {
            total / free.len() as f64
        };
        stats.iterations = it + 1;
        stats.history.push(residual);
        if it % REPORT_EVERY == 0 {
            progress.packing(
                it,
                params.max_iterations,
                fixed.len() + free.len(),
                residual,
            );
        }
        if settled && residual < tolerance {
            stats.converged = true;
            break;
        }
        // Some packings never get below the tolerance: a few cells trade places with the
        // boundary for ever. Once the population has settled, stop when the movement has not
        // reached a new low for a while (reported as stagnated, not converged).
        if settled {
            if residual < best_residual * STAGNATION_GAIN {
                best_residual = residual;
                best_at = it;
            } else if it >= best_at + STAGNATION_WINDOW {
                stats.stagnated = true;
                break;
            }
        }
    }
    remove_duplicates(fields, &model, fixed, &mut free, &mut stats);
    stats.residual = residual;
    stats.final_cells = free.len();
    stats.seconds_dynamics = started.elapsed().as_secs_f64();
    Ok((free, stats))
}

fn mean_side(all: &[CellState]) -> f64 {
    if all.is_empty() {
        return 1.0;
    }
    all.iter().map(|c| c.side).sum::<f64>() / all.len() as f64
}

/// One round of population control; returns how many cells were added or removed. `all`
/// holds the fixed cells' states, then the face cells': the survivors' and the new cells'
/// after the round, in the order of `free`.
#[allow(clippy::too_many_arguments)]
fn control_population(
    domain: &Domain,
    fields: &Fieldview,
    model: &ForceModel,
    all: &mut Vec<CellState>,
    nfixed: usize,
    grid: &CellGrid,
    free: &mut Vec<Point>,
    clearance: &mut Vec<f64>,
    stats: &mut PackingStats,
) -> usize {
    // Overlaps: the partners closer than DELETE_RATIO, found in parallel, resolved in index
    // order so the result is the same on any number of threads.
    // A too-close cell is never farther than `ForceModel::reach` with the largest side: the
    // searches need no wider radius than that (nor than SEARCH_RADIUS, which the dynamics use),
    // and find the same cells in a quarter of the buckets on a uniform field.
    let max_side = all.iter().map(|c| c.side).fold(0.0, f64::max);
    let radius =
        |side: f64, ratio: f64| (SEARCH_RADIUS * side).min(model.reach(side, max_side, ratio));
    let crowded: Vec<Vec<u32>> = (nfixed..all.len())
        .into_par_iter()
        .map(|i| {
            let a = &all[i];
            let mut partners = Vec::new();
            grid.for_each_near(a.x, radius(a.side, DELETE_RATIO), |j| {
                if j as usize != i && model.closer_than(a, &all[j as usize], DELETE_RATIO) {
                    partners.push(j);
                }
            });
            partners
        })
        .collect();
    let mut alive = vec![true; all.len()];
    let mut deleted = 0;
    for (k, partners) in crowded.iter().enumerate() {
        let i = nfixed + k;
        if partners.iter().any(|&j| alive[j as usize]) {
            alive[i] = false;
            deleted += 1;
        }
    }
    // Gaps: a side-by-side position of a cell (x ± s·arm) with no cell near it.
    // `held(q)`: a live cell is closer to q than INSERT_RATIO of the stable distance in plain
    // distance, a hair inside (`ForceModel::euclidean_bounds_ratio`), so the pair's own
    // ratio is too.
    let quick_bound = fields.metric.is_none() && model.euclidean_bounds_ratio();
    let held = |q: Point| {
        let side = (fields.spacing)(q);
        grid.any_near(q, radius(side, INSERT_RATIO), |j| {
            let b = &all[j as usize];
            let r = [b.x[0] - q[0], b.x[1] - q[1]];
            let l = QUICK_MARGIN * INSERT_RATIO * 0.5 * (side + b.side);
            alive[j as usize] && r[0] * r[0] + r[1] * r[1] < l * l
        })
    };
    let candidates: Vec<CellState> = (0..all.len())
        .into_par_iter()
        .flat_map_iter(|i| {
            let a = all[i];
            let [cs, sn] = a.arm;
            [[cs, sn], [-sn, cs], [-cs, -sn], [sn, -cs]]
                .into_iter()
                .map(move |arm| {
                    let s = a.side_along(arm);
                    [a.x[0] + s * arm[0], a.x[1] + s * arm[1]]
                })
        })
        .filter_map(|q| {
            // In a packed lattice most side-by-side positions hold a cell: one near enough in
            // plain distance is too near in any pair frame, found before the cross there is
            // computed (the cost of most candidates).
            if quick_bound && held(q) {
                return None;
            }
            let c = fields.state(q);
            // The neighbour test first: it is far cheaper than the two boundary queries (the
            // same conditions, so the same candidates).
            let free_here = !grid.any_near(q, radius(c.side, INSERT_RATIO), |j| {
                alive[j as usize] && model.closer_than(&c, &all[j as usize], INSERT_RATIO)
            });
            let gap = INSERT_BOUNDARY_GAP * c.short_side();
            if !free_here || !domain.contains(q) || domain.distance_to_boundary_near(q, gap) < gap {
                return None;
            }
            Some(c)
        })
        .collect();
    // Candidates may crowd each other: accept them one by one, in a fixed order, checking each
    // against those already accepted through a hash of buckets.
    let bucket = mean_side(all);
    let key = |p: Point| {
        (
            (p[0] / bucket).floor() as i64,
            (p[1] / bucket).floor() as i64,
        )
    };
    let mut taken: BucketMap<Vec<usize>> = Default::default();
    let mut accepted: Vec<CellState> = Vec::new();
    let max_candidate = candidates.iter().map(|c| c.side).fold(0.0, f64::max);
    for c in candidates {
        let (ki, kj) = key(c.x);
        // As in the searches above, with the largest candidate's side (a bucket k rows off
        // holds only points more than k − 1 buckets away).
        let reach = ((SEARCH_RADIUS * c.side).min(model.reach(c.side, max_candidate, INSERT_RATIO))
            / bucket)
            .ceil() as i64;
        let clear = (ki - reach..=ki + reach).all(|a| {
            (kj - reach..=kj + reach).all(|b| {
                taken.get(&(a, b)).is_none_or(|ids| {
                    ids.iter()
                        .all(|&k| !model.closer_than(&c, &accepted[k], INSERT_RATIO))
                })
            })
        });
        if clear {
            taken.entry((ki, kj)).or_default().push(accepted.len());
            accepted.push(c);
        }
    }
    let inserted = accepted.len();
    let survivors = || (0..free.len()).filter(|&k| alive[nfixed + k]);
    if inserted + deleted > 0 {
        // The survivors' states are where they are; the new cells' were computed at theirs.
        let kept: Vec<CellState> = survivors().map(|k| all[nfixed + k]).collect();
        all.truncate(nfixed);
        all.extend(kept);
        all.extend_from_slice(&accepted);
    }
    let mut next: Vec<Point> = survivors().map(|k| free[k]).collect();
    next.extend(accepted.iter().map(|c| c.x));
    // The survivors have not moved: their clearance bounds still hold; new cells have none.
    let mut bounds: Vec<f64> = survivors().map(|k| clearance[k]).collect();
    bounds.resize(next.len(), f64::NEG_INFINITY);
    *free = next;
    *clearance = bounds;
    stats.inserted += inserted;
    stats.deleted += deleted;
    inserted + deleted
}

/// Drop face cells that ended on top of another cell.
fn remove_duplicates(
    fields: &Fieldview,
    model: &ForceModel,
    fixed: &[Point],
    free: &mut Vec<Point>,
    stats: &mut PackingStats,
) {
    let all: Vec<CellState> = fixed
        .iter()
        .chain(free.iter())
        .map(|&x| fields.state(x))
        .collect();
    let positions: Vec<Point> = all.iter().map(|c| c.x).collect();
    let grid = CellGrid::build(&positions, mean_side(&all));
    let mut alive = vec![true; all.len()];
    for i in fixed.len()..all.len() {
        let a = &all[i];
        let mut dup = false;
        grid.for_each_near(a.x, a.side, |j| {
            if j as usize != i
                && alive[j as usize]
                && model.closer_than(a, &all[j as usize], DUPLICATE_RATIO)
            {
                dup = true;
            }
        });
        if dup {
            alive[i] = false;
            stats.deleted += 1;
        }
    }
    let n = fixed.len();
    *free = (0..free.len())
        .filter(|&k| alive[n + k])
        .map(|k| free[k])
        .collect();
}
