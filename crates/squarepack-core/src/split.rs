//! Step 7: the all-quad mesh. Each quad is split into 4 and each triangle into 3 at edge
//! midpoints and centroids; a boundary edge's midpoint goes onto the true curve.

use rayon::prelude::*;

use crate::merge::QuadDominant;
use crate::mesh::{BoundaryPos, Mesh, Point};

/// Steps by which a boundary midpoint is pulled back from the curve toward the chord when no
/// centroid position keeps its element's sub-quads valid (a curve too tight for the element).
/// The last step is the chord midpoint itself, where the split of a convex element is valid.
const PULL_BACK_STEPS: usize = 8;

fn cross(a: Point, b: Point) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1]]
}

fn lerp(a: Point, b: Point, t: f64) -> Point {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

fn mean(ps: impl Iterator<Item = Point>) -> Point {
    let (mut s, mut n) = ([0.0, 0.0], 0.0);
    for p in ps {
        s[0] += p[0];
        s[1] += p[1];
        n += 1.0;
    }
    [s[0] / n, s[1] / n]
}

/// Smallest corner sine of a counter-clockwise polygon: 1 for a rectangle, ≤ 0 once a corner
/// is flat or reflex — for a bilinear quad exactly when its Jacobian stops being positive
/// everywhere, which is what "inverted" means for the solver downstream.
pub fn min_corner_sine(poly: &[Point]) -> f64 {
    let n = poly.len();
    if n == 0 {
        return f64::INFINITY;
    }
    if let Ok(quad) = <&[Point; 4]>::try_from(poly) {
        return min_corner_sine_quad(quad);
    }
    let norm2 = |v: Point| v[0] * v[0] + v[1] * v[1];
    // Walked round once, each side's squared length carried to the next corner: |p − c|² is
    // |c − p|² bit for bit, so the values are those of measuring both sides at every corner,
    // with one length and no index division per corner (the inner loop of the smoothing).
    let mut into = norm2(sub(poly[0], poly[n - 1]));
    let mut worst = f64::INFINITY;
    for i in 0..n {
        let (p, c) = (poly[if i == 0 { n - 1 } else { i - 1 }], poly[i]);
        let q = poly[if i + 1 == n { 0 } else { i + 1 }];
        let (a, b) = (sub(q, c), sub(p, c));
        let out = norm2(a);
        // One sqrt, no hypot.
        let s = (out * into).sqrt();
        let sine = if s > 0.0 { cross(a, b) / s } else { -1.0 };
        worst = worst.min(sine);
        into = out;
    }
    worst
}

/// [`min_corner_sine`] of a quad, unrolled: the same operations in the same order, so the same
/// bits, without the index arithmetic and loop of the general polygon (the smoothing evaluates
/// this for every element of every node of every sweep; a warm plate_hole run spent 18% of its
/// instructions smoothing).
#[inline]
fn min_corner_sine_quad(p: &[Point; 4]) -> f64 {
    let norm2 = |v: Point| v[0] * v[0] + v[1] * v[1];
    // Sides p0→p1, p1→p2, p2→p3, p3→p0 and their squared lengths.
    let e = [
        sub(p[1], p[0]),
        sub(p[2], p[1]),
        sub(p[3], p[2]),
        sub(p[0], p[3]),
    ];
    let l = [norm2(e[0]), norm2(e[1]), norm2(e[2]), norm2(e[3])];
    // Corner i: a = p[i+1] − p[i] (side i), b = p[i−1] − p[i] (minus side i−1).
    let corner = |i: usize, j: usize| {
        let a = e[i];
        let b = sub(p[j], p[i]);
        let s = (l[i] * norm2(b)).sqrt();
        if s > 0.0 {
            cross(a, b) / s
        } else {
            -1.0
        }
    };
    f64::INFINITY
        .min(corner(0, 3))
        .min(corner(1, 0))
        .min(corner(2, 1))
        .min(corner(3, 2))
}

/// Element `e` of the quad-dominant mesh: quads first, then triangles.
fn element(qd: &QuadDominant, e: usize) -> &[u32] {
    if e < qd.quads.len() {
        &qd.quads[e]
    } else {
        &qd.triangles[e - qd.quads.len()]
    }
}

fn first_side(qd: &QuadDominant, e: usize) -> usize {
    if e < qd.quads.len() {
        4 * e
    } else {
        4 * qd.quads.len() + 3 * (e - qd.quads.len())
    }
}

/// `boundary[i]` says where node i sits on the boundary (None inside); `midpoint(a, b)` gives
/// the true-curve point between two boundary positions, and its position.
///
/// New nodes follow the input ones: one midpoint per edge (shared by the two elements of an
/// interior edge, so the result conforms), then one centroid per element (quads, then
/// triangles). A boundary edge (used by one element) whose two ends have boundary positions
/// gets its midpoint from `midpoint`, called with the ends in the element's counter-clockwise
/// order; any other edge gets the chord midpoint. Where a tight curve would fold a sub-quad,
/// the element's centroid is moved, and if that is not enough its boundary midpoints are
/// pulled back toward the chord (they then keep their recorded position but leave the curve).
pub fn split_all_quad(
    points: &[Point],
    boundary: &[Option<BoundaryPos>],
    qd: &QuadDominant,
    midpoint: &dyn Fn(BoundaryPos, BoundaryPos) -> (Point, BoundaryPos),
) -> Mesh {
    let n_elem = qd.quads.len() + qd.triangles.len();
    let n_sides = 4 * qd.quads.len() + 3 * qd.triangles.len();
    let side_ends = |s: usize| -> (u32, u32) {
        let (e, j) = if s < 4 * qd.quads.len() {
            (s / 4, s % 4)
        } else {
            let r = s - 4 * qd.quads.len();
            (qd.quads.len() + r / 3, r % 3)
        };
        let el = element(qd, e);
        (el[j], el[(j + 1) % el.len()])
    };

    // Edges by sorting side keys: no hash map, and the edge numbering is reproducible.
    let mut keys: Vec<(u64, u32)> = (0..n_sides)
        .into_par_iter()
        .map(|s| {
            let (a, b) = side_ends(s);
            let (lo, hi) = (a.min(b) as u64, a.max(b) as u64);
            ((lo << 32) | hi, s as u32)
        })
        .collect();
    keys.par_sort_unstable();
    let mut edge_of_side = vec![0u32; n_sides];
    let mut edge_first_side: Vec<u32> = Vec::new();
    let mut edge_uses: Vec<u32> = Vec::new();
    for (i, &(key, s)) in keys.iter().enumerate() {
        if i == 0 || keys[i - 1].0 != key {
            edge_first_side.push(s);
            edge_uses.push(0);
        }
        let e = edge_first_side.len() - 1;
        edge_uses[e] += 1;
        edge_of_side[s as usize] = e as u32;
    }
    drop(keys);

    let n_pts = points.len();
    let n_edges = edge_first_side.len();
    let mut pts = Vec::with_capacity(n_pts + n_edges + n_elem);
    pts.extend_from_slice(points);
    let mut bnd: Vec<Option<BoundaryPos>> = Vec::with_capacity(pts.capacity());
    bnd.extend((0..n_pts).map(|i| boundary.get(i).copied().flatten()));
    pts.par_extend(edge_first_side.par_iter().map(|&s| {
        let (a, b) = side_ends(s as usize);
        lerp(points[a as usize], points[b as usize], 0.5)
    }));
    bnd.resize(n_pts + n_edges, None);
    // Chord midpoint of every curved boundary edge, kept for the pull-back fallback.
    let mut chord: Vec<Option<Point>> = vec![None; n_edges];
    for e in 0..n_edges {
        if edge_uses[e] != 1 {
            continue;
        }
        let (a, b) = side_ends(edge_first_side[e] as usize);
        if let (Some(pa), Some(pb)) = (bnd[a as usize], bnd[b as usize]) {
            let (p, pos) = midpoint(pa, pb);
            chord[e] = Some(pts[n_pts + e]);
            pts[n_pts + e] = p;
            bnd[n_pts + e] = Some(pos);
        }
    }
    pts.par_extend((0..n_elem).into_par_iter().map(|e| {
        let el = element(qd, e);
        mean(el.iter().map(|&v| points[v as usize]))
    }));
    bnd.resize(pts.len(), None);

    let edge_of_side = &edge_of_side;
    let quads: Vec<[u32; 4]> = (0..n_elem)
        .into_par_iter()
        .flat_map_iter(|e| {
            let el = element(qd, e);
            let s0 = first_side(qd, e);
            let n = el.len();
            let c = (n_pts + n_edges + e) as u32;
            let mid = move |j: usize| (n_pts as u32) + edge_of_side[s0 + j];
            // Corner j keeps its vertex, the midpoints of its two sides and the centroid, in
            // the element's own counter-clockwise order.
            (0..n).map(move |j| [el[j], mid(j), c, mid((j + n - 1) % n)])
        })
        .collect();

    for e in 0..n_elem {
        let s0 = first_side(qd, e);
        let n = element(qd, e).len();
        if (0..n).any(|j| chord[edge_of_side[s0 + j] as usize].is_some()) {
            untangle(
                &mut pts,
                &quads[s0..s0 + n],
                &edge_of_side[s0..s0 + n],
                &chord,
                n_pts,
            );
        }
    }

    Mesh {
        points: pts,
        quads,
        triangles: Vec::new(),
        boundary: bnd,
    }
}

/// Make the sub-quads of one element valid after its boundary midpoints went onto the curve.
/// Only nodes private to the element move: its centroid, then its own boundary midpoints.
fn untangle(
    pts: &mut [Point],
    subs: &[[u32; 4]],
    edges: &[u32],
    chord: &[Option<Point>],
    n_pts: usize,
) {
    let quality = |pts: &[Point]| {
        subs.iter()
            .map(|q| min_corner_sine(&q.map(|v| pts[v as usize])))
            .fold(f64::INFINITY, f64::min)
    };
    if quality(pts) > 0.0 {
        return;
    }
    let c = subs[0][2] as usize;
    let corners: Vec<usize> = subs.iter().map(|q| q[0] as usize).collect();
    let mids: Vec<usize> = subs.iter().map(|q| q[1] as usize).collect();
    let curved: Vec<(usize, Point, Point)> = edges
        .iter()
        .filter_map(|&e| {
            chord[e as usize].map(|ch| (n_pts + e as usize, ch, pts[n_pts + e as usize]))
        })
        .collect();
    for step in 0..=PULL_BACK_STEPS {
        let t = 1.0 - step as f64 / PULL_BACK_STEPS as f64;
        for &(m, ch, curve) in &curved {
            pts[m] = lerp(ch, curve, t);
        }
        // The centroid candidates lean toward the midpoints, the nodes a tight curve moved.
        let vc = mean(corners.iter().map(|&v| pts[v]));
        let mc = mean(mids.iter().map(|&v| pts[v]));
        let mut best = (f64::NEG_INFINITY, vc);
        for k in 0..=4 {
            let cand = lerp(vc, mc, 0.5 * k as f64);
            pts[c] = cand;
            let q = quality(pts);
            if q > best.0 {
                best = (q, cand);
            }
        }
        pts[c] = best.1;
        if best.0 > 0.0 {
            return;
        }
    }
}

/// A move carries the new qualities of this many of its node's elements back inline (an
/// interior node of a split mesh is in 2–6); the elements of a node in more are re-measured
/// after their colour's moves instead.
const CARRIED_ELEMENTS: usize = 8;

/// Colours with fewer nodes than this are smoothed on one thread. A node costs about 0.12 µs
/// and a smoothing call fans out once per colour (6 colours × 10 sweeps), each fan-out a few
/// µs. Measured on 2 cores (square_rot30 refined): one thread was faster at colours of 240
/// (plate_hole: 2.0 → 1.5 ms), 460 (lbracket) and 1480 nodes (6k quads: 10.4 → 9.2 ms); at
/// 6000 (25k quads) two threads won when the second core was free (sweeps 36 → 24 ms).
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
    let n = mesh.points.len();
    let elems: Vec<&[u32]> = mesh
        .quads
        .iter()
        .map(|q| &q[..])
        .chain(mesh.triangles.iter().map(|t| &t[..]))
        .collect();
    if elems.iter().any(|el| el.iter().any(|&v| v as usize >= n)) {
        return;
    }
    let (el_start, el_of) = elements_of_nodes(n, &elems);
    let (nb_start, nb) = neighbours_of_nodes(&elems, &el_start, &el_of);
    let movable: Vec<bool> = (0..n)
        .map(|i| mesh.boundary.get(i).is_some_and(Option::is_none))
        .collect();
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
    // Nodes of one colour share no element, so a colour's moves are independent: each colour
    // is a parallel step, and the colours in order make one Gauss–Seidel sweep whose result does
    // not depend on the number of threads.
    let colours = colour_nodes(n, &movable, &el_start, &el_of, &elems);
    let pts = &mut mesh.points;
    // The worst corner sine of every element at the current positions. A node's "before" is
    // the minimum over its elements, so it needs no new evaluation: this halves the work of a
    // sweep. The values are those a fresh evaluation would give, bit for bit: an element
    // changes only when one of its nodes moves, at most one per colour, and that move brings
    // the element's new value, measured with the same positions.
    let mut quality: Vec<f64> = (0..elems.len()).map(|e| element_quality(pts, e)).collect();
    for _ in 0..iterations {
        for colour in &colours {
            let step = |&i: &u32| {
                let i = i as usize;
                let nbs = &nb[nb_start[i]..nb_start[i + 1]];
                if nbs.is_empty() {
                    return None;
                }
                let around = &el_of[el_start[i]..el_start[i + 1]];
                let before = around
                    .iter()
                    .map(|&e| quality[e as usize])
                    .fold(f64::INFINITY, f64::min);
                let to = mean(nbs.iter().map(|&j| pts[j as usize]));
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
            for m in moves {
                pts[m.node] = m.to;
                let around = &el_of[el_start[m.node]..el_start[m.node + 1]];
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
        used.clear();
        for &e in &el_of[el_start[i]..el_start[i + 1]] {
            for &v in elems[e as usize] {
                if colour[v as usize] != u32::MAX {
                    used.push(colour[v as usize]);
                }
            }
        }
        let c = (0..)
            .find(|c| !used.contains(c))
            .expect("a free colour exists");
        colour[i] = c;
        if classes.len() <= c as usize {
            classes.push(Vec::new());
        }
        classes[c as usize].push(i as u32);
    }
    classes
}

/// The elements of each node, ascending, as compressed rows: a counting sort by node. (A sort
/// of all (node, element) and (node, neighbour) pairs, with a parallel sort, was most of the
/// 0.6 ms set-up of smoothing plate_hole.)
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

/// The nodes joined to each node by an element side, ascending and without repeats.
fn neighbours_of_nodes(
    elems: &[&[u32]],
    el_start: &[usize],
    el_of: &[u32],
) -> (Vec<usize>, Vec<u32>) {
    let n = el_start.len() - 1;
    let mut start = vec![0usize; n + 1];
    let mut nb: Vec<u32> = Vec::with_capacity(2 * el_of.len());
    for i in 0..n {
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
        start[i + 1] = w;
    }
    (start, nb)
}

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

    fn pos(s: f64) -> Option<BoundaryPos> {
        Some(BoundaryPos { loop_id: 0, s })
    }

    /// One triangle whose bottom edge lies on a "curve" given by the closure, as a tight hole
    /// would bend it into the element.
    fn split_triangle_with_bottom_midpoint(m: Point) -> Mesh {
        let points = vec![[0.0, 0.0], [1.0, 0.0], [0.5, 1.0]];
        let boundary = vec![pos(0.0), pos(1.0), None];
        let qd = QuadDominant {
            quads: vec![],
            triangles: vec![[0, 1, 2]],
        };
        split_all_quad(&points, &boundary, &qd, &|a, b| {
            (
                m,
                BoundaryPos {
                    loop_id: 0,
                    s: 0.5 * (a.s + b.s),
                },
            )
        })
    }

    fn min_quality(m: &Mesh) -> f64 {
        m.quads
            .iter()
            .map(|q| min_corner_sine(&q.map(|v| m.points[v as usize])))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn tight_curve_is_fixed_by_moving_the_centroid() {
        // The midpoint lands above the centroid (1/3): the chord-centroid split would fold.
        let m = split_triangle_with_bottom_midpoint([0.5, 0.4]);
        assert!(min_quality(&m) > 0.0);
        assert_eq!(m.points[3], [0.5, 0.4], "midpoint must stay on the curve");
    }

    #[test]
    fn curve_through_the_element_falls_back_toward_the_chord() {
        let m = split_triangle_with_bottom_midpoint([0.5, 0.95]);
        assert!(min_quality(&m) > 0.0);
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

    /// The smoothing as first written: every node's elements measured before and after, the
    /// colours' moves found one by one.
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

    /// A k × k grid of unit quads with its interior nodes jittered (some far enough to fold
    /// elements, so moves are also refused), and one quad split into two triangles.
    fn jittered_grid(k: usize) -> Mesh {
        let idx = |i: usize, j: usize| (j * (k + 1) + i) as u32;
        let mut seed = 0x9E37_79B9_7F4A_7C15u64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut points = Vec::new();
        let mut boundary = Vec::new();
        for j in 0..=k {
            for i in 0..=k {
                let edge = i == 0 || j == 0 || i == k || j == k;
                let (dx, dy) = if edge { (0.0, 0.0) } else { (rnd(), rnd()) };
                points.push([i as f64 + 0.9 * dx, j as f64 + 0.9 * dy]);
                boundary.push(edge.then_some(BoundaryPos { loop_id: 0, s: 0.0 }));
            }
        }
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
}
