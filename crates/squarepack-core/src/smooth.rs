//! Step 8: Laplacian smoothing of the interior nodes of a mesh, in colour classes so that the
//! moves of one class run in parallel and the result does not depend on the thread count. A
//! move that would lower the worst corner sine of the elements around its node is refused.
//! Then a few sweeps that pull each node toward where its neighbours predict it along the
//! direction cross ([`smooth_along_cross`]), under the same guard.
//! Then a local shape optimisation around the elements still below [`SHAPE_FLOOR`]: each free
//! node of such an element is moved by a pattern search to raise the worst corner sine of its
//! elements, in the same colour classes.

use rayon::prelude::*;

use crate::mesh::{Mesh, Point};
use crate::polygon::min_corner_sine;
use crate::vec2::{mean, norm2, sub};

/// A move carries the new qualities of this many of its node's elements back inline (an
/// interior node of a split mesh is in 2–6); the elements of a node in more are re-measured
/// after their colour's moves instead.
const CARRIED_ELEMENTS: usize = 8;

/// Colours with fewer nodes than this are smoothed on one thread: a smoothing call fans out
/// once per colour and sweep, and a fan-out costs as much as moving a few thousand nodes, so
/// only colours of many thousands of nodes gain from a second thread.
const SMOOTH_SERIAL_BELOW: usize = 4096;

/// One accepted smoothing move: node, new position, and the new worst corner sine of its first
/// `CARRIED_ELEMENTS` elements (in `el_of` order).
struct Move {
    node: usize,
    to: Point,
    quality: [f64; CARRIED_ELEMENTS],
}

/// Laplacian smoothing of the interior nodes (boundary `None`), Gauss–Seidel in node order so
/// the result is reproducible. A move is taken only when the smallest corner sine of the
/// elements around the node does not drop and stays positive: smoothing may never invert or
/// worsen the worst element it touches.
pub fn smooth_interior(mesh: &mut Mesh, iterations: usize) {
    if let Some((pts, topology)) = Incidence::of(mesh) {
        relax(pts, &topology, iterations, &laplacian);
    }
}

/// The Laplacian target: the centroid of the node's neighbours.
fn laplacian(pts: &[Point], _: usize, nbs: &[u32]) -> Point {
    mean(nbs.iter().map(|&j| pts[j as usize]))
}

/// The whole step 8 on one mesh: `laplacian` sweeps of [`smooth_interior`], `cross_sweeps`
/// of [`smooth_along_cross`], then `shape_sweeps` of [`optimise_shape`], each as alone, with the
/// node–element incidence built once for the three (at 10⁶ elements building it costs as much
/// as several sweeps).
pub fn smooth_mesh(
    mesh: &mut Mesh,
    laplacian_sweeps: usize,
    cross_sweeps: usize,
    cross: &(dyn Fn(Point) -> f64 + Sync),
    shape_sweeps: usize,
) {
    if let Some((pts, topology)) = Incidence::of(mesh) {
        relax(pts, &topology, laplacian_sweeps, &laplacian);
        relax(pts, &topology, cross_sweeps, &along_cross(cross));
        optimise(pts, &topology, shape_sweeps);
    }
}

/// Sweeps of [`smooth_along_cross`] after the Laplacian smoothing, by default. Measured on the
/// directed cases (all-quad): 5 sweeps lower the mean alignment 1–3·d from the boundary by
/// 5–11% and beyond 3·d by 1–4% (vortex 10.23° → 9.59° and 7.20° → 7.09°, square_rot30
/// 5.41° → 4.79° and 1.21° → 1.16°), lower ε_g by up to 2% and leave the smallest scaled
/// Jacobian as it was; 20 sweeps gain little more.
pub const CROSS_SWEEPS: usize = 5;

/// How far a [`smooth_along_cross`] move goes from the Laplacian centroid toward the cross
/// prediction. Measured: 0.5 helps alignment and ε_g on every directed case; 1.0 aligns
/// square_rot30 a little better but raises ε_g by up to 30% (vortex), since the prediction
/// alone does not even out the spacing along a row.
pub const CROSS_WEIGHT: f64 = 0.5;

/// Smoothing that keeps edges on the direction cross: each free node moves to the point
/// [`CROSS_WEIGHT`] of the way from the centroid of its neighbours to the mean of the
/// positions they predict for it, each neighbour q predicting q plus the node's offset from q
/// projected on the arm of the cross (at the node) nearest that offset. An edge on an arm
/// predicts the node where it is; an edge off the arms predicts it turned onto them. Moves
/// are guarded as in [`smooth_interior`], so the worst corner sine around a node never drops.
pub fn smooth_along_cross(mesh: &mut Mesh, sweeps: usize, cross: &(dyn Fn(Point) -> f64 + Sync)) {
    if let Some((pts, topology)) = Incidence::of(mesh) {
        relax(pts, &topology, sweeps, &along_cross(cross));
    }
}

/// The target of [`smooth_along_cross`].
fn along_cross<'a>(
    cross: &'a (dyn Fn(Point) -> f64 + Sync),
) -> impl Fn(&[Point], usize, &[u32]) -> Point + Sync + 'a {
    move |pts, i, nbs| {
        let x = pts[i];
        let (s, c) = cross(x).sin_cos();
        let centroid = mean(nbs.iter().map(|&j| pts[j as usize]));
        let predicted = mean(nbs.iter().map(|&j| {
            let q = pts[j as usize];
            let v = sub(x, q);
            // v in the cross's own axes; keep its larger component, on that arm.
            let (a, b) = (v[0] * c + v[1] * s, -v[0] * s + v[1] * c);
            if a.abs() >= b.abs() {
                [q[0] + a * c, q[1] + a * s]
            } else {
                [q[0] - b * s, q[1] + b * c]
            }
        }));
        [
            centroid[0] + CROSS_WEIGHT * (predicted[0] - centroid[0]),
            centroid[1] + CROSS_WEIGHT * (predicted[1] - centroid[1]),
        ]
    }
}

/// Which elements and neighbours each node has, which nodes may move, and the colour classes:
/// what every smoothing pass reads and none changes (they move nodes, not the topology).
struct Incidence<'m> {
    /// Quads, then triangles.
    elems: Vec<&'m [u32]>,
    /// How many of `elems` are quads.
    quads: usize,
    el_start: Vec<usize>,
    el_of: Vec<u32>,
    nb_start: Vec<usize>,
    nb: Vec<u32>,
    movable: Vec<bool>,
    /// Nodes of one colour share no element, so a colour's moves are independent: each
    /// colour is a parallel step, and the colours in order make one Gauss–Seidel sweep whose
    /// result does not depend on the number of threads.
    colours: Vec<Vec<u32>>,
}

impl<'m> Incidence<'m> {
    /// The mesh's positions, to move, and its incidence; `None` when an element names a node
    /// the mesh does not have (nothing is moved then).
    fn of(mesh: &'m mut Mesh) -> Option<(&'m mut Vec<Point>, Incidence<'m>)> {
        let Mesh {
            points,
            quads,
            triangles,
            boundary,
        } = mesh;
        let n = points.len();
        let elems: Vec<&[u32]> = quads
            .iter()
            .map(|q| &q[..])
            .chain(triangles.iter().map(|t| &t[..]))
            .collect();
        if elems.iter().any(|el| el.iter().any(|&v| v as usize >= n)) {
            return None;
        }
        let (el_start, el_of) = elements_of_nodes(n, &elems);
        let (nb_start, nb) = neighbours_of_nodes(&elems, &el_start, &el_of);
        let movable: Vec<bool> = (0..n)
            .map(|i| boundary.get(i).is_some_and(Option::is_none))
            .collect();
        let colours = colour_nodes(n, &movable, &el_start, &el_of, &elems);
        let incidence = Incidence {
            elems,
            quads: quads.len(),
            el_start,
            el_of,
            nb_start,
            nb,
            movable,
            colours,
        };
        Some((points, incidence))
    }
    fn elements_of(&self, i: usize) -> &[u32] {
        &self.el_of[self.el_start[i]..self.el_start[i + 1]]
    }
    fn neighbours_of(&self, i: usize) -> &[u32] {
        &self.nb[self.nb_start[i]..self.nb_start[i + 1]]
    }
}

/// A smoothing move shorter than this fraction of the node's shortest side is not taken: the
/// node has settled. Every move makes the nodes around it be tried again, and the centroid of
/// a node already at its neighbours' centroid differs from it in the last bits: taking such
/// moves kept half the nodes of a 10⁶-element mesh moving in every sweep. Measured on the 14 benchmark cases: at 10⁻³ ε_t, ε_g, the smallest scaled
/// Jacobian and the alignment are those of 10⁻⁶ within 0.0003, 0.001 and 0.01°, while on
/// plate_hole at 2·10⁵ elements, where the curved field keeps most nodes moving by a little,
/// the smoothing takes a quarter of the time (the unit square at 10⁶: 0.7); at 10⁻² it takes
/// a third of that again, but ε_g moves by up to 3% and the smallest scaled Jacobian by 0.012.
const SETTLED_MOVE: f64 = 1e-3;

/// Where a free node should go: from the positions, the node and its neighbours.
type Target<'a> = dyn Fn(&[Point], usize, &[u32]) -> Point + Sync + 'a;

/// Guarded Gauss–Seidel sweeps of the interior nodes toward `target`, in colour classes.
fn relax(pts: &mut [Point], topology: &Incidence, iterations: usize, target: &Target) {
    if iterations == 0 {
        return;
    }
    let Incidence {
        elems,
        movable,
        colours,
        ..
    } = topology;
    // The worst corner sine of element e, with node i at `p` (on the stack: this runs for every
    // element of every node of every sweep).
    let moved_quality = |pts: &[Point], e: u32, i: usize, p: Point| {
        let el = elems[e as usize];
        let mut poly = [[0.0; 2]; 4];
        for (k, &v) in el.iter().enumerate() {
            poly[k] = if v as usize == i { p } else { pts[v as usize] };
        }
        min_corner_sine(&poly[..el.len()])
    };
    let element_quality = |pts: &[Point], e: usize| {
        let el = elems[e];
        let mut poly = [[0.0; 2]; 4];
        for (k, &v) in el.iter().enumerate() {
            poly[k] = pts[v as usize];
        }
        min_corner_sine(&poly[..el.len()])
    };
    // The worst corner sine of every element at the current positions. A node's "before" is
    // the minimum over its elements, so it needs no new evaluation: this halves the work of a
    // sweep. The values are those a fresh evaluation would give, bit for bit: an element
    // changes only when one of its nodes moves, at most one per colour, and that move brings
    // the element's new value, measured with the same positions.
    let mut quality: Vec<f64> = (0..elems.len()).map(|e| element_quality(pts, e)).collect();
    // A node is tried again only once a node of one of its elements (or the node itself) has
    // moved since its last try: otherwise the try would read the same positions and qualities
    // and end where the last one did, so skipping it changes no bit. In a split mesh most
    // interior nodes already sit where their neighbours put them (at 10⁶ elements of a uniform
    // field a sweep moves under a tenth of the nodes by more than `SETTLED_MOVE`), so after
    // the first sweep most of the work is skipped.
    let mut to_try = movable.clone();
    for _ in 0..iterations {
        for colour in colours {
            let step = |&i: &u32| {
                let i = i as usize;
                if !to_try[i] {
                    return None;
                }
                let nbs = topology.neighbours_of(i);
                if nbs.is_empty() {
                    return None;
                }
                let around = topology.elements_of(i);
                let before = around
                    .iter()
                    .map(|&e| quality[e as usize])
                    .fold(f64::INFINITY, f64::min);
                let to = target(pts, i, nbs);
                if is_settled(pts, i, nbs, to) {
                    return None;
                }
                let mut carried = [0.0; CARRIED_ELEMENTS];
                let mut after = f64::INFINITY;
                for (k, &e) in around.iter().enumerate() {
                    let q = moved_quality(pts, e, i, to);
                    // One element worse than before (or flat) already refuses the move: a fifth
                    // of the nodes of a sweep are refused, usually the same ones each sweep.
                    // (A NaN passes on, as `min` ignores it below.)
                    if q < before || q <= 0.0 {
                        return None;
                    }
                    if k < CARRIED_ELEMENTS {
                        carried[k] = q;
                    }
                    after = after.min(q);
                }
                (after >= before && after > 0.0).then_some(Move {
                    node: i,
                    to,
                    quality: carried,
                })
            };
            // Serial or parallel, the same moves in the same order.
            let moves: Vec<Move> = if colour.len() < SMOOTH_SERIAL_BELOW {
                colour.iter().filter_map(step).collect()
            } else {
                colour.par_iter().filter_map(step).collect()
            };
            for &i in colour {
                to_try[i as usize] = false;
            }
            for m in moves {
                let around = topology.elements_of(m.node);
                for &e in around {
                    for &v in elems[e as usize] {
                        let v = v as usize;
                        to_try[v] = to_try[v] || movable[v];
                    }
                }
                pts[m.node] = m.to;
                for (k, &e) in around.iter().enumerate() {
                    quality[e as usize] = if k < CARRIED_ELEMENTS {
                        m.quality[k]
                    } else {
                        element_quality(pts, e as usize)
                    };
                }
            }
        }
    }
}

/// Whether moving node `i` to `to` is shorter than [`SETTLED_MOVE`] of its shortest side.
fn is_settled(pts: &[Point], i: usize, nbs: &[u32], to: Point) -> bool {
    let shortest = nbs
        .iter()
        .map(|&j| norm2(sub(pts[j as usize], pts[i])))
        .fold(f64::INFINITY, f64::min);
    norm2(sub(to, pts[i])) < SETTLED_MOVE * SETTLED_MOVE * shortest
}

/// Elements whose worst corner sine (scaled Jacobian) is below this have their free nodes
/// optimised by [`optimise_shape`]: issue 15's floor for all-quad meshes. Elements above it,
/// and the nodes of no such element, are left exactly where the smoothing put them.
pub const SHAPE_FLOOR: f64 = 0.5;

/// Halvings of the pattern step before a node's search stops: the last step is 2⁻¹⁰ of the
/// node's sides, well below any gain in a corner sine worth having.
const PATTERN_HALVINGS: usize = 10;

/// Steps a node's search takes at most (helpful steps and halvings together), a bound on the
/// work of a node whose every step helps a little.
const PATTERN_STEPS: usize = 64;

/// A shape move may not make a side of an element shorter than this fraction of the element's
/// longest side (nor, where one already is, shorter still). The corner sine cannot see a side
/// shrink to nothing — a quad whose side has vanished is a triangle, whose corners may well be
/// better than the bad quad's — so without this the pattern search collapses bad quads onto
/// their neighbours: 104 non-convex quads (coincident nodes) in a rectangle with shapely's
/// 256-gon hole. The sides of a split mesh's quads are within a factor 3 of each other but at
/// sharp corners; 0.2 leaves the search that room and stops it well before a side collapses.
const MIN_SIDE_RATIO: f64 = 0.2;

/// Squared ratio of the shortest side of a polygon to its longest (0 for a collapsed side).
fn side_ratio2(poly: &[Point]) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for k in 0..poly.len() {
        let l = norm2(sub(poly[(k + 1) % poly.len()], poly[k]));
        lo = lo.min(l);
        hi = hi.max(l);
    }
    if hi > 0.0 {
        lo / hi
    } else {
        0.0
    }
}

/// Local shape optimisation: for every free node (boundary `None`) of a quad whose worst
/// corner sine is below [`SHAPE_FLOOR`], a deterministic pattern search moves the node to raise
/// the worst corner sine of the elements around it, never lowering it. The search steps along
/// the node's sides (towards and away from each neighbour, a fraction of the side), so it is
/// invariant under similarity transforms as the Laplacian move is; a step that helps is taken
/// and tried again, one that does not halves. Nodes of one colour share no element, so a
/// colour's searches are independent and the result does not depend on the thread count.
/// `sweeps` passes over the colours (0 = none).
pub fn optimise_shape(mesh: &mut Mesh, sweeps: usize) {
    if let Some((pts, topology)) = Incidence::of(mesh) {
        optimise(pts, &topology, sweeps);
    }
}

/// [`optimise_shape`] over a built incidence.
fn optimise(pts: &mut [Point], topology: &Incidence, sweeps: usize) {
    let elems = &topology.elems;
    if sweeps == 0 {
        return;
    }
    // (worst corner sine, squared ratio of shortest to longest side) of element e with node
    // i at p.
    let element_shape = |pts: &[Point], e: usize, i: usize, p: Point| {
        let el = elems[e];
        let mut poly = [[0.0; 2]; 4];
        for (k, &v) in el.iter().enumerate() {
            poly[k] = if v as usize == i { p } else { pts[v as usize] };
        }
        let poly = &poly[..el.len()];
        (min_corner_sine(poly), side_ratio2(poly))
    };
    let (mut quality, mut ratio2): (Vec<f64>, Vec<f64>) = (0..elems.len())
        .map(|e| element_shape(pts, e, usize::MAX, [0.0; 2]))
        .unzip();
    let quads = topology.quads;
    if !quality[..quads].iter().any(|&q| q < SHAPE_FLOOR) {
        return;
    }
    for _ in 0..sweeps {
        let mut moved = false;
        for colour in &topology.colours {
            // Few nodes are near a bad element, so one thread does them (the same moves in
            // the same order whatever the thread count).
            let moves: Vec<(usize, Point)> = colour
                .iter()
                .filter_map(|&i| {
                    let i = i as usize;
                    let around = topology.elements_of(i);
                    let nbs = topology.neighbours_of(i);
                    let before = around
                        .iter()
                        .map(|&e| quality[e as usize])
                        .fold(f64::INFINITY, f64::min);
                    // The floor is on quads; a triangle's best corner sine is 0.87 (and 0.5
                    // is its 30° corner), so triangles only bound the moves.
                    let near_bad_quad = around
                        .iter()
                        .any(|&e| (e as usize) < quads && quality[e as usize] < SHAPE_FLOOR);
                    if nbs.is_empty() || !near_bad_quad {
                        return None;
                    }
                    let start = pts[i];
                    let worst_at = |p: Point, floor: f64| {
                        let mut worst = f64::INFINITY;
                        for &e in around {
                            let e = e as usize;
                            let (sine, r2) = element_shape(pts, e, i, p);
                            if r2 < ratio2[e].min(MIN_SIDE_RATIO * MIN_SIDE_RATIO) {
                                return f64::NEG_INFINITY;
                            }
                            worst = worst.min(sine);
                            // Already no better than the best so far: no need to finish.
                            if worst <= floor {
                                return worst;
                            }
                        }
                        worst
                    };
                    let (mut at, mut best) = (start, before);
                    let mut step = 0.5;
                    let mut halvings = 0;
                    for _ in 0..PATTERN_STEPS {
                        if halvings > PATTERN_HALVINGS {
                            break;
                        }
                        let mut found: Option<(Point, f64)> = None;
                        for &j in nbs {
                            let side = sub(pts[j as usize], start);
                            for sign in [1.0, -1.0] {
                                let t = sign * step;
                                let p = [at[0] + t * side[0], at[1] + t * side[1]];
                                let floor = found.map_or(best, |f| f.1);
                                let q = worst_at(p, floor);
                                if q > floor {
                                    found = Some((p, q));
                                }
                            }
                        }
                        match found {
                            Some((p, q)) => (at, best) = (p, q),
                            None => {
                                step *= 0.5;
                                halvings += 1;
                            }
                        }
                    }
                    (best > before && best > 0.0).then_some((i, at))
                })
                .collect();
            for (i, p) in moves {
                moved = true;
                pts[i] = p;
                for &e in topology.elements_of(i) {
                    let e = e as usize;
                    (quality[e], ratio2[e]) = element_shape(pts, e, usize::MAX, [0.0; 2]);
                }
            }
        }
        if !moved {
            break;
        }
    }
}

/// Greedy colouring of the movable nodes: no two nodes of one colour share an element.
fn colour_nodes(
    n: usize,
    movable: &[bool],
    el_start: &[usize],
    el_of: &[u32],
    elems: &[&[u32]],
) -> Vec<Vec<u32>> {
    let mut colour = vec![u32::MAX; n];
    let mut classes: Vec<Vec<u32>> = Vec::new();
    let mut used: Vec<u32> = Vec::new();
    for i in 0..n {
        if !movable[i] {
            continue;
        }
        // The colours of the first 64 as bits (a mesh's nodes take a handful), any others
        // listed.
        let mut low = 0u64;
        used.clear();
        for &e in &el_of[el_start[i]..el_start[i + 1]] {
            for &v in elems[e as usize] {
                match colour[v as usize] {
                    u32::MAX => {}
                    c if c < 64 => low |= 1 << c,
                    c => used.push(c),
                }
            }
        }
        // The smallest colour not used.
        let c = if low != u64::MAX {
            low.trailing_ones()
        } else {
            (64..)
                .find(|c| !used.contains(c))
                .expect("a free colour exists")
        };
        colour[i] = c;
        if classes.len() <= c as usize {
            classes.push(Vec::new());
        }
        classes[c as usize].push(i as u32);
    }
    classes
}

/// The elements of each node, ascending, as compressed rows: a counting sort by node, linear
/// in the mesh, where sorting all (node, element) pairs would dominate the set-up.
fn elements_of_nodes(n: usize, elems: &[&[u32]]) -> (Vec<usize>, Vec<u32>) {
    let mut start = vec![0usize; n + 1];
    for el in elems {
        for &v in *el {
            start[v as usize + 1] += 1;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut of = vec![0u32; start[n]];
    for (e, el) in elems.iter().enumerate() {
        for &v in *el {
            of[fill[v as usize]] = e as u32;
            fill[v as usize] += 1;
        }
    }
    // An element naming a node twice lists it twice in a row: keep one (rows are ascending).
    compact_rows(&mut start, &mut of);
    (start, of)
}

/// The nodes joined to each node by an element side, ascending and without repeats: rows of
/// blocks of nodes built in parallel and joined in order.
fn neighbours_of_nodes(
    elems: &[&[u32]],
    el_start: &[usize],
    el_of: &[u32],
) -> (Vec<usize>, Vec<u32>) {
    let n = el_start.len() - 1;
    let blocks: Vec<(Vec<usize>, Vec<u32>)> = (0..n.div_ceil(NEIGHBOUR_BLOCK))
        .into_par_iter()
        .map(|b| {
            let nodes = b * NEIGHBOUR_BLOCK..((b + 1) * NEIGHBOUR_BLOCK).min(n);
            let mut ends = Vec::with_capacity(nodes.len());
            let rows = el_start[nodes.start]..el_start[nodes.end];
            let mut nb: Vec<u32> = Vec::with_capacity(2 * rows.len());
            for i in nodes {
                let row = nb.len();
                for &e in &el_of[el_start[i]..el_start[i + 1]] {
                    let el = elems[e as usize];
                    let m = el.len();
                    for j in 0..m {
                        if el[j] as usize == i {
                            nb.push(el[if j == 0 { m - 1 } else { j - 1 }]);
                            nb.push(el[if j + 1 == m { 0 } else { j + 1 }]);
                        }
                    }
                }
                nb[row..].sort_unstable();
                let mut w = row;
                for k in row..nb.len() {
                    if w == row || nb[w - 1] != nb[k] {
                        nb[w] = nb[k];
                        w += 1;
                    }
                }
                nb.truncate(w);
                ends.push(w);
            }
            (ends, nb)
        })
        .collect();
    let mut start = Vec::with_capacity(n + 1);
    start.push(0);
    let mut nb = Vec::with_capacity(blocks.iter().map(|b| b.1.len()).sum());
    for (ends, values) in blocks {
        let offset = nb.len();
        start.extend(ends.iter().map(|&e| offset + e));
        nb.extend(values);
    }
    (start, nb)
}

/// Nodes per block of [`neighbours_of_nodes`].
const NEIGHBOUR_BLOCK: usize = 1 << 14;

/// Drops repeats within each (sorted) row of compressed rows, in place.
fn compact_rows(start: &mut [usize], values: &mut Vec<u32>) {
    let mut w = 0;
    let mut begin = 0;
    for r in 0..start.len() - 1 {
        let end = start[r + 1];
        let row = w;
        for k in begin..end {
            if w == row || values[w - 1] != values[k] {
                values[w] = values[k];
                w += 1;
            }
        }
        begin = end;
        start[r + 1] = w;
    }
    values.truncate(w);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::merge::QuadDominant;
    use crate::mesh::BoundaryPos;
    use crate::split::{split_all_quad, split_all_quad_along};
    use crate::vec2::{cross, sub};

    fn pos(s: f64) -> Option<BoundaryPos> {
        Some(BoundaryPos { loop_id: 0, s })
    }

    fn min_quality(m: &Mesh) -> f64 {
        m.quads
            .iter()
            .map(|q| min_corner_sine(&q.map(|v| m.points[v as usize])))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn smoothing_never_lowers_the_worst_element() {
        let points = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let boundary = vec![pos(0.0), pos(1.0), pos(2.0), pos(3.0)];
        let qd = QuadDominant {
            quads: vec![[0, 1, 2, 3]],
            triangles: vec![],
        };
        let mut m = split_all_quad(&points, &boundary, &qd, &|a, b| {
            let sb = if b.s < a.s { b.s + 4.0 } else { b.s };
            let s = 0.5 * (a.s + sb);
            let p = [[0.5, 0.0], [1.0, 0.5], [0.5, 1.0], [0.0, 0.5]][s as usize];
            (p, BoundaryPos { loop_id: 0, s })
        });
        let c = m.points.len() - 1;
        m.points[c] = [0.8, 0.7];
        let q0 = min_quality(&m);
        smooth_interior(&mut m, 3);
        assert!(min_quality(&m) >= q0);
        assert!((m.points[c][0] - 0.5).abs() < 1e-12 && (m.points[c][1] - 0.5).abs() < 1e-12);
    }

    /// The plain algorithm, as a reference: every node's elements measured before and after
    /// with a corner sine spelled out here, the colours' moves found one by one.
    fn smooth_reference(mesh: &mut Mesh, iterations: usize) {
        let n = mesh.points.len();
        let elems: Vec<Vec<u32>> = mesh
            .quads
            .iter()
            .map(|q| q.to_vec())
            .chain(mesh.triangles.iter().map(|t| t.to_vec()))
            .collect();
        let mut nb: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut el_of: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (e, el) in elems.iter().enumerate() {
            for j in 0..el.len() {
                let (a, b) = (el[j], el[(j + 1) % el.len()]);
                nb[a as usize].push(b);
                nb[b as usize].push(a);
                el_of[el[j] as usize].push(e as u32);
            }
        }
        for row in nb.iter_mut().chain(el_of.iter_mut()) {
            row.sort_unstable();
            row.dedup();
        }
        let movable: Vec<bool> = mesh.boundary.iter().map(Option::is_none).collect();
        let refs: Vec<&[u32]> = elems.iter().map(|e| &e[..]).collect();
        let el_start: Vec<usize> = std::iter::once(0)
            .chain(el_of.iter().scan(0, |s, r| {
                *s += r.len();
                Some(*s)
            }))
            .collect();
        let flat: Vec<u32> = el_of.concat();
        let colours = colour_nodes(n, &movable, &el_start, &flat, &refs);
        let local = |pts: &[Point], i: usize, at: Option<Point>| {
            el_of[i]
                .iter()
                .map(|&e| {
                    let poly: Vec<Point> = elems[e as usize]
                        .iter()
                        .map(|&v| match at {
                            Some(p) if v as usize == i => p,
                            _ => pts[v as usize],
                        })
                        .collect();
                    let m = poly.len();
                    (0..m)
                        .map(|k| {
                            let (p, c, q) = (poly[(k + m - 1) % m], poly[k], poly[(k + 1) % m]);
                            let (a, b) = (sub(q, c), sub(p, c));
                            let s =
                                ((a[0] * a[0] + a[1] * a[1]) * (b[0] * b[0] + b[1] * b[1])).sqrt();
                            if s > 0.0 {
                                cross(a, b) / s
                            } else {
                                -1.0
                            }
                        })
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(f64::INFINITY, f64::min)
        };
        let pts = &mut mesh.points;
        for _ in 0..iterations {
            for colour in &colours {
                let moves: Vec<(usize, Point)> = colour
                    .iter()
                    .filter_map(|&i| {
                        let i = i as usize;
                        let before = local(pts, i, None);
                        let to = mean(nb[i].iter().map(|&j| pts[j as usize]));
                        if is_settled(pts, i, &nb[i], to) {
                            return None;
                        }
                        let after = local(pts, i, Some(to));
                        (after >= before && after > 0.0).then_some((i, to))
                    })
                    .collect();
                for (i, p) in moves {
                    pts[i] = p;
                }
            }
        }
    }

    /// Uniform numbers in [-0.5, 0.5) from a xorshift generator (`seed` must not be 0).
    fn xorshift(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// The nodes of a (k+1) × (k+1) unit lattice, each interior one moved by `amp` times two
    /// numbers of `rnd`, the edge ones on the boundary.
    fn jittered_lattice(
        k: usize,
        amp: f64,
        rnd: &mut impl FnMut() -> f64,
    ) -> (Vec<Point>, Vec<Option<BoundaryPos>>) {
        let mut points = Vec::new();
        let mut boundary = Vec::new();
        for j in 0..=k {
            for i in 0..=k {
                let edge = i == 0 || j == 0 || i == k || j == k;
                let (dx, dy) = if edge { (0.0, 0.0) } else { (rnd(), rnd()) };
                points.push([i as f64 + amp * dx, j as f64 + amp * dy]);
                boundary.push(edge.then_some(BoundaryPos { loop_id: 0, s: 0.0 }));
            }
        }
        (points, boundary)
    }

    /// A k × k grid of unit quads with its interior nodes jittered (some far enough to fold
    /// elements, so moves are also refused), and one quad split into two triangles.
    fn jittered_grid(k: usize) -> Mesh {
        let idx = |i: usize, j: usize| (j * (k + 1) + i) as u32;
        let mut rnd = xorshift(0x9E37_79B9_7F4A_7C15);
        let (points, boundary) = jittered_lattice(k, 0.9, &mut rnd);
        let mut quads = Vec::new();
        let mut triangles = Vec::new();
        for j in 0..k {
            for i in 0..k {
                let q = [idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)];
                if (i, j) == (1, 1) {
                    triangles.push([q[0], q[1], q[2]]);
                    triangles.push([q[0], q[2], q[3]]);
                } else {
                    quads.push(q);
                }
            }
        }
        Mesh {
            points,
            quads,
            triangles,
            boundary,
        }
    }

    #[test]
    fn smoothing_gives_the_bits_of_the_plain_algorithm() {
        // 12 × 12 stays on one thread; 160 × 160 has colours past SMOOTH_SERIAL_BELOW.
        for k in [12, 160] {
            let mut fast = jittered_grid(k);
            let mut plain = fast.clone();
            smooth_interior(&mut fast, 10);
            smooth_reference(&mut plain, 10);
            assert_ne!(fast.points, jittered_grid(k).points, "nothing moved");
            let bits = |m: &Mesh| -> Vec<[u64; 2]> {
                m.points
                    .iter()
                    .map(|p| [p[0].to_bits(), p[1].to_bits()])
                    .collect()
            };
            assert_eq!(bits(&fast), bits(&plain), "k = {k}");
        }
    }

    /// Mean angle of the quads' sides to the nearest axis, degrees.
    fn axis_deviation(m: &Mesh) -> f64 {
        let mut sum = 0.0;
        let mut n = 0.0;
        for q in &m.quads {
            for k in 0..4 {
                let (a, b) = (m.points[q[k] as usize], m.points[q[(k + 1) % 4] as usize]);
                let t = (b[1] - a[1])
                    .atan2(b[0] - a[0])
                    .rem_euclid(std::f64::consts::FRAC_PI_2);
                sum += t.min(std::f64::consts::FRAC_PI_2 - t).to_degrees();
                n += 1.0;
            }
        }
        sum / n
    }

    #[test]
    fn smoothing_along_the_cross_aligns_more_and_keeps_the_worst_element() {
        let mut lap = jittered_grid(20);
        lap.triangles.clear();
        lap.quads.push([22, 23, 44, 43]); // the (1, 1) cell back as a quad: k = 20, idx = j·21 + i
        smooth_interior(&mut lap, 10);
        let mut along = lap.clone();
        smooth_along_cross(&mut along, CROSS_SWEEPS, &|_| 0.0);
        let (before, after) = (axis_deviation(&lap), axis_deviation(&along));
        assert!(after < 0.95 * before, "{before}° -> {after}°");
        assert!(min_quality(&along) >= min_quality(&lap));
        // An aligned unit lattice is where every neighbour predicts its node: nothing moves.
        let mut grid = unit_grid();
        let still = grid.points.clone();
        smooth_along_cross(&mut grid, CROSS_SWEEPS, &|_| 0.0);
        assert_eq!(grid.points, still);
    }

    /// Quads per side of [`unit_grid`].
    const UNIT_GRID: usize = 6;

    /// A 6 × 6 grid of unit quads, all quads (the jittered grid's nodes put back on the lattice
    /// and its one split cell made a quad again).
    fn unit_grid() -> Mesh {
        let k = UNIT_GRID;
        let mut m = jittered_grid(k);
        for j in 0..=k {
            for i in 0..=k {
                m.points[j * (k + 1) + i] = [i as f64, j as f64];
            }
        }
        m.triangles.clear();
        m.quads.push([8, 9, 16, 15]);
        m
    }

    /// A 6 × 6 grid of unit quads with one interior node pulled far enough that its four quads
    /// drop below the floor (but stay valid).
    fn grid_with_a_bad_node() -> (Mesh, usize) {
        let mut m = unit_grid();
        let bad = 3 * (UNIT_GRID + 1) + 3;
        m.points[bad] = [3.7, 3.6];
        (m, bad)
    }

    #[test]
    fn shape_optimisation_lifts_the_worst_quad_and_leaves_the_rest() {
        let (mut m, bad) = grid_with_a_bad_node();
        let q0 = min_quality(&m);
        assert!(q0 < SHAPE_FLOOR, "the set-up has a bad quad: {q0}");
        let before = m.points.clone();
        optimise_shape(&mut m, 4);
        let q1 = min_quality(&m);
        assert!(q1 > 0.9, "worst quad {q0} -> {q1}");
        for (i, (a, b)) in before.iter().zip(&m.points).enumerate() {
            // Only the free nodes of the bad quads may move: the bad node, and its neighbours
            // (they share a quad with it), all within one side of it.
            let near = (a[0] - before[bad][0]).abs() <= 1.0 && (a[1] - before[bad][1]).abs() <= 1.0;
            assert!(near || a == b, "node {i} away from the bad quads moved");
        }
        // A mesh with no quad below the floor is left bit for bit.
        let good = m.points.clone();
        optimise_shape(&mut m, 4);
        assert!(min_quality(&m) >= SHAPE_FLOOR);
        let (mut fine, _) = grid_with_a_bad_node();
        fine.points = good.clone();
        optimise_shape(&mut fine, 4);
        assert_eq!(fine.points, good);
    }

    #[test]
    fn shape_optimisation_commutes_with_a_similarity_transform() {
        let (mut m, _) = grid_with_a_bad_node();
        let (c, s, scale, shift) = (0.6_f64, 0.8_f64, 3.5, [10.0, -4.0]);
        let map = |p: Point| {
            [
                scale * (c * p[0] - s * p[1]) + shift[0],
                scale * (s * p[0] + c * p[1]) + shift[1],
            ]
        };
        let mut moved = m.clone();
        moved.points = m.points.iter().map(|&p| map(p)).collect();
        optimise_shape(&mut m, 4);
        optimise_shape(&mut moved, 4);
        for (a, b) in m.points.iter().zip(&moved.points) {
            let a = map(*a);
            assert!(
                (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9,
                "{a:?} vs {b:?}"
            );
        }
    }

    /// A jittered k × k grid, each cell cut into two triangles along a random diagonal, split
    /// all-quad: the structure of a real mesh (three quads round a triangle's centroid).
    fn split_grid(k: usize, seed0: u64, amp: f64) -> Mesh {
        let idx = |i: usize, j: usize| (j * (k + 1) + i) as u32;
        let mut rnd = xorshift(seed0);
        let (points, boundary) = jittered_lattice(k, amp, &mut rnd);
        let mut triangles = Vec::new();
        for j in 0..k {
            for i in 0..k {
                let q = [idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)];
                if rnd() > 0.0 {
                    triangles.push([q[0], q[1], q[2]]);
                    triangles.push([q[0], q[2], q[3]]);
                } else {
                    triangles.push([q[0], q[1], q[3]]);
                    triangles.push([q[1], q[2], q[3]]);
                }
            }
        }
        let qd = QuadDominant {
            quads: vec![],
            triangles,
        };
        split_all_quad_along(&points, &boundary, &qd, &|_, _, _| None)
    }

    /// Quads with a corner that is not strictly convex, as the Python validity check counts
    /// them (the cross product of its sides at most 1e-12 of the longest side squared).
    fn not_convex(m: &Mesh) -> usize {
        m.quads
            .iter()
            .filter(|q| {
                let p = q.map(|v| m.points[v as usize]);
                let h2 = (0..4)
                    .map(|i| crate::vec2::norm2(sub(p[(i + 1) % 4], p[i])))
                    .fold(0.0, f64::max);
                (0..4).any(|i| {
                    let e0 = sub(p[i], p[(i + 3) % 4]);
                    let e1 = sub(p[(i + 1) % 4], p[i]);
                    cross(e0, e1) <= 1e-12 * h2
                })
            })
            .count()
    }

    /// The bug of the first shape optimisation: a bad quad collapsed onto a triangle (a node
    /// moved onto its neighbour) has good corner sines, so the search made such quads and the
    /// mesh was refused as non-convex. These seeds made 2–4 each before the side-ratio guard.
    #[test]
    fn shape_optimisation_never_collapses_a_quad_onto_a_triangle() {
        let mut lifted = 0;
        for seed in 290..340u64 {
            for amp in [0.5, 0.7, 0.9] {
                let mut m = split_grid(4, seed.wrapping_mul(0x9E37_79B9_7F4A_7C15), amp);
                if not_convex(&m) > 0 {
                    continue; // random jitter folded a triangle: no valid mesh to start from
                }
                let q0 = min_quality(&m);
                optimise_shape(&mut m, 4);
                assert_eq!(not_convex(&m), 0, "seed {seed} amp {amp}");
                let q1 = min_quality(&m);
                assert!(q1 >= q0, "seed {seed} amp {amp}: {q0} -> {q1}");
                lifted += usize::from(q0 < SHAPE_FLOOR && q1 > q0);
            }
        }
        assert!(lifted > 50, "the search still lifts bad quads: {lifted}");
    }
}
