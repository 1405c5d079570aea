//! Where the face cells start (step 3's initial population). The paper seeds from a quadtree
//! sized by d; we also grow a lattice along the cross field from the deepest point of the
//! domain, which starts the dynamics close to the square packing they look for.

use super::face::Fieldview;
use super::force::{mean_cross, CellState, ForceModel};
use super::neighbours::{BucketMap, CellGrid};
use crate::geometry::Domain;
use crate::mesh::Point;
use rayon::prelude::*;

/// A seed is refused when an existing cell is closer than this fraction of the stable distance
/// (the deletion threshold of population control, so no seed is born to be deleted).
const SEED_RATIO: f64 = 0.8;
/// Seeds keep this many spacings from the boundary (the boundary row sits at 1).
const SEED_BOUNDARY_GAP: f64 = 0.75;
/// Samples across the bounding box when looking for the deepest point of the domain.
const DEEPEST_POINT_SAMPLES: usize = 96;

/// Cells by bucket, for "is anything too close?" while seeding.
struct Occupancy {
    bucket: f64,
    cells: Vec<CellState>,
    index: BucketMap<Vec<u32>>,
    /// The largest side inserted: with it a test knows how far a too-close cell can be.
    max_side: f64,
}

impl Occupancy {
    fn new(bucket: f64) -> Self {
        Occupancy {
            bucket,
            cells: Vec::new(),
            index: BucketMap::default(),
            max_side: 0.0,
        }
    }
    fn key(&self, p: Point) -> (i64, i64) {
        (
            (p[0] / self.bucket).floor() as i64,
            (p[1] / self.bucket).floor() as i64,
        )
    }
    fn insert(&mut self, c: CellState) -> usize {
        let k = self.key(c.x);
        self.index
            .entry(k)
            .or_default()
            .push(self.cells.len() as u32);
        self.max_side = self.max_side.max(c.side);
        self.cells.push(c);
        self.cells.len() - 1
    }
    /// Is some cell within `ratio` (in the force model's metric) of `c`?
    fn crowded(&self, c: &CellState, model: &ForceModel, ratio: f64) -> bool {
        let (ki, kj) = self.key(c.x);
        // Buckets up to 2 sides away, and no farther than a cell could be and still be too
        // close (`ForceModel::reach`): a bucket k rows off holds only points more than k − 1
        // buckets away, so the narrower search finds every cell the wider one would accept
        // (and the largest cells of a graded field search far fewer buckets).
        let wide = (2.0 * c.side / self.bucket).ceil();
        let near = (model.reach(c.side, self.max_side, ratio) / self.bucket).ceil();
        let reach = wide.min(near) as i64;
        let crowds = |a: i64, b: i64| {
            self.index.get(&(a, b)).is_some_and(|ids| {
                ids.iter()
                    .any(|&i| model.closer_than(c, &self.cells[i as usize], ratio))
            })
        };
        // Ring by ring from c's own bucket: most offers of a growing lattice are taken by a
        // cell where they are, found at the first or second ring.
        (0..=reach).any(|ring| {
            if ring == 0 {
                return crowds(ki, kj);
            }
            (-ring..=ring).any(|t| {
                crowds(ki + t, kj - ring)
                    || crowds(ki + t, kj + ring)
                    || (t.abs() < ring && (crowds(ki - ring, kj + t) || crowds(ki + ring, kj + t)))
            })
        })
    }
}

/// Grow a lattice along the cross field from the deepest point of the domain (breadth first,
/// each cell offering its four side-by-side positions), then let the quadtree fill whatever the
/// lattice could not reach.
pub fn seed_lattice(
    domain: &Domain,
    fields: &Fieldview,
    fixed: &[Point],
    model: &ForceModel,
    seed: u64,
) -> Vec<Point> {
    grow_lattice(domain, fields, fixed, &[], model, SEED_RATIO, seed)
}

/// The face cells of a coarser packing (sides twice these, `packing/levels.rs`), refined: each
/// coarse cell stays and the lattice grows from them, so every coarse cell's side-by-side
/// positions at this spacing, and the centres between four of them, get a cell. The coarse
/// packing has settled the rows and defects over the whole face; its cells too near this
/// level's boundary row are dropped, and the band they leave is grown over with the rest.
/// A position is taken at the seeding's ratio: at population control's stricter one, a
/// refinement whose rows meet the boundary a little short of whole cells packed 2–5% fewer
/// cells than from scratch (lbracket and annulus at 1.7–3.5·10⁴ elements).
pub fn seed_refined(
    domain: &Domain,
    fields: &Fieldview,
    fixed: &[Point],
    coarse: &[Point],
    model: &ForceModel,
    seed: u64,
) -> Vec<Point> {
    let kept: Vec<Point> = coarse
        .iter()
        .copied()
        .filter(|&p| {
            let gap = SEED_BOUNDARY_GAP * fields.state(p).short_side();
            domain.contains(p) && domain.distance_to_boundary_near(p, gap) >= gap
        })
        .collect();
    grow_lattice(domain, fields, fixed, &kept, model, SEED_RATIO, seed)
}

/// [`seed_lattice`] grown from `kept` cells (a warm start's survivors) instead of one point, so
/// only the gaps a changed domain or field opened get new cells; without the quadtree fill.
/// A position is taken when no cell is closer than `ratio` of the stable distance.
pub fn grow_lattice(
    domain: &Domain,
    fields: &Fieldview,
    fixed: &[Point],
    kept: &[Point],
    model: &ForceModel,
    ratio: f64,
    seed: u64,
) -> Vec<Point> {
    let fixed_states: Vec<CellState> = fixed.iter().map(|&x| fields.state(x)).collect();
    // A warm start grows from its survivors; from scratch, from the deepest point.
    let start = if kept.is_empty() {
        match deepest_point(domain) {
            Some(deepest) => Some(snapped_to_boundary_lattice(deepest, fixed, fields)),
            None => return Vec::new(),
        }
    } else {
        None
    };
    // Buckets between the smallest and the largest cell (their geometric mean): sized by the
    // smallest, a graded field's largest cells searched 49 × 49 buckets per test (graded_square,
    // sides 0.02–0.25); sized by the largest, its smallest would share a bucket with a hundred.
    let (lo, hi) = fixed_states
        .iter()
        .map(|c| c.side)
        .chain(start.map(|p| (fields.spacing)(p)))
        .chain(kept.iter().map(|&p| (fields.spacing)(p)))
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), s| {
            (lo.min(s), hi.max(s))
        });
    let bucket = (lo * hi).sqrt().max(1e-12);
    let mut occ = Occupancy::new(bucket);
    for c in fixed_states {
        occ.insert(c);
    }
    let first = occ.cells.len();
    // The cheap test first: most offered positions of a growing lattice are taken already.
    let admissible = |c: &CellState, occ: &Occupancy| {
        let gap = SEED_BOUNDARY_GAP * c.short_side();
        !occ.crowded(c, model, ratio)
            && domain.contains(c.x)
            && domain.distance_to_boundary_near(c.x, gap) >= gap
    };
    let mut wave = Vec::new();
    for &p in kept {
        wave.push(occ.insert(fields.state(p)));
    }
    if let Some(start) = start {
        let c0 = fields.state(start);
        if admissible(&c0, &occ) {
            wave.push(occ.insert(c0));
        }
    }
    // Breadth first, a wave at a time: the offers of one wave are tested against the cells
    // before it in parallel (the cross and size at each, the boundary queries, the neighbours),
    // and those left against the wave's own new cells one by one, in the order a queue would
    // take them, so the lattice is the one a queue grows, on any number of threads.
    while !wave.is_empty() {
        let offers: Vec<CellState> = wave
            .par_iter()
            .flat_map_iter(|&i| {
                let a = occ.cells[i];
                (0..4).map(move |k| lattice_step(fields, &a, k))
            })
            .filter(|c| admissible(c, &occ))
            .collect();
        let taken = first_come(&offers, model, ratio);
        wave.clear();
        for (c, taken) in offers.into_iter().zip(taken) {
            if taken {
                wave.push(occ.insert(c));
            }
        }
    }
    let mut out: Vec<Point> = occ.cells[first..].iter().map(|c| c.x).collect();
    if !kept.is_empty() {
        // A warm start's cells reach every part of the face that is still there; population
        // control fills what a changed domain opened beyond them, at a fraction of the cost of
        // a quadtree over the whole face.
        return out;
    }
    // As a wave: against the lattice in parallel, then against each other in order.
    let fill: Vec<CellState> = seed_quadtree(domain, fields, seed)
        .par_iter()
        .map(|&p| fields.state(p))
        .filter(|c| !occ.crowded(c, model, SEED_RATIO))
        .collect();
    let taken = first_come(&fill, model, SEED_RATIO);
    for (c, taken) in fill.into_iter().zip(taken) {
        if taken {
            occ.insert(c);
            out.push(c.x);
        }
    }
    out
}

/// Which of `cells`, taken one by one in order, are not within `ratio` of one taken before
/// (as [`Occupancy::crowded`] would find them, up to 2 sides away): each cell's earlier rivals
/// are found in parallel, and only the pass that takes them runs in order.
fn first_come(cells: &[CellState], model: &ForceModel, ratio: f64) -> Vec<bool> {
    let positions: Vec<Point> = cells.iter().map(|c| c.x).collect();
    let max_side = cells.iter().map(|c| c.side).fold(0.0, f64::max);
    let mean_side = cells.iter().map(|c| c.side).sum::<f64>() / cells.len().max(1) as f64;
    let grid = CellGrid::build(&positions, mean_side);
    let rivals: Vec<Vec<u32>> = (0..cells.len())
        .into_par_iter()
        .map(|k| {
            let c = &cells[k];
            let radius = model.reach(c.side, max_side, ratio).min(2.0 * c.side);
            let mut rivals = Vec::new();
            grid.for_each_near(c.x, radius, |j| {
                if (j as usize) < k && model.closer_than(c, &cells[j as usize], ratio) {
                    rivals.push(j);
                }
            });
            rivals
        })
        .collect();
    let mut taken = vec![false; cells.len()];
    for (k, rivals) in rivals.iter().enumerate() {
        taken[k] = rivals.iter().all(|&j| !taken[j as usize]);
    }
    taken
}

/// The `k`-th side-by-side position of cell `a` (arm k of its cross): a step along the arm,
/// corrected to the pair's mean cross and size, so a turning or graded field bends and
/// stretches the lattice as it grows.
fn lattice_step(fields: &Fieldview, a: &CellState, k: usize) -> CellState {
    let arm = a.angle + k as f64 * std::f64::consts::FRAC_PI_2;
    let e = [arm.cos(), arm.sin()];
    let step = a.side_along(e);
    let guess = [a.x[0] + step * e[0], a.x[1] + step * e[1]];
    let g = fields.state(guess);
    let phi = mean_cross(a.angle, g.angle);
    let turn = phi - a.angle;
    let l = 0.5 * (step + g.side_along([(arm + turn).cos(), (arm + turn).sin()]));
    let q = [
        a.x[0] + l * (arm + turn).cos(),
        a.x[1] + l * (arm + turn).sin(),
    ];
    fields.state(q)
}

/// `p` moved (by less than a cell) onto the lattice through the nearest boundary cell, turned by
/// the cross at p: where the cross runs along a straight boundary, the boundary cells sit whole
/// spacings apart, so the grown lattice then meets them row for row instead of half a cell off
/// (and the dynamics need far fewer iterations to settle).
fn snapped_to_boundary_lattice(p: Point, fixed: &[Point], fields: &Fieldview) -> Point {
    let Some(anchor) = fixed
        .iter()
        .min_by(|a, b| {
            let da = (a[0] - p[0]).powi(2) + (a[1] - p[1]).powi(2);
            let db = (b[0] - p[0]).powi(2) + (b[1] - p[1]).powi(2);
            da.total_cmp(&db)
        })
        .copied()
    else {
        return p;
    };
    let c = fields.state(p);
    let [cs, sn] = c.arm;
    let d = [p[0] - anchor[0], p[1] - anchor[1]];
    // Lattice coordinates of p relative to the anchor, rounded to whole cells.
    let (su, sv) = (c.side_along([cs, sn]), c.side_along([-sn, cs]));
    let u = ((cs * d[0] + sn * d[1]) / su).round() * su;
    let v = ((-sn * d[0] + cs * d[1]) / sv).round() * sv;
    [anchor[0] + cs * u - sn * v, anchor[1] + sn * u + cs * v]
}

/// The inside point farthest from the boundary, on a coarse sample of the bounding box.
fn deepest_point(domain: &Domain) -> Option<Point> {
    let (lo, hi) = domain.bbox();
    let n = DEEPEST_POINT_SAMPLES;
    let mut best: Option<(f64, Point)> = None;
    for j in 0..n {
        for i in 0..n {
            let p = [
                lo[0] + (hi[0] - lo[0]) * (i as f64 + 0.5) / n as f64,
                lo[1] + (hi[1] - lo[1]) * (j as f64 + 0.5) / n as f64,
            ];
            if domain.contains(p) {
                let d = domain.distance_to_boundary(p);
                if best.is_none_or(|(bd, _)| d > bd) {
                    best = Some((d, p));
                }
            }
        }
    }
    best.map(|(_, p)| p)
}

/// A tiny deterministic generator (SplitMix64): the only randomness is the initial jitter.
pub(crate) struct SplitMix64(u64);
impl SplitMix64 {
    pub(crate) fn new(seed: u64) -> Self {
        SplitMix64(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    pub(crate) fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The initial face population (paper §4.3): a quadtree refined until each leaf is no larger
/// than the spacing at its centre; leaves are visited in quadtree (Morton) order and the
/// fractional count (leaf area / s²) is carried from leaf to leaf, so the total and the local
/// density both match ∫ dA / s² over the face.
pub fn seed_quadtree(domain: &Domain, fields: &Fieldview, seed: u64) -> Vec<Point> {
    let (lo, hi) = domain.bbox();
    let root = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::new();
    let mut carry = 0.5;
    let mut stack = vec![(lo[0], lo[1], root)];
    while let Some((x0, y0, l)) = stack.pop() {
        let c = [x0 + 0.5 * l, y0 + 0.5 * l];
        let s = (fields.spacing)(c);
        let dist = domain.distance_to_boundary(c);
        let inside = domain.contains(c);
        if !inside && dist > 0.75 * l {
            continue; // the whole square is outside
        }
        if l > s {
            // Children pushed in reverse so they pop in Morton order.
            let h = 0.5 * l;
            for (dx, dy) in [(1.0, 1.0), (0.0, 1.0), (1.0, 0.0), (0.0, 0.0)] {
                stack.push((x0 + dx * h, y0 + dy * h, h));
            }
            continue;
        }
        if !inside || dist <= 0.5 * s {
            continue; // the boundary cells cover this band
        }
        carry += (l / s) * (l / s);
        while carry >= 1.0 {
            carry -= 1.0;
            let j = [rng.next_f64() - 0.5, rng.next_f64() - 0.5];
            let p = [c[0] + 0.5 * l * j[0], c[1] + 0.5 * l * j[1]];
            out.push(if domain.contains(p) { p } else { c });
        }
    }
    out
}
