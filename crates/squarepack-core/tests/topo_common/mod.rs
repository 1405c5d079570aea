//! Shared by the topo_* tests: node sets shaped like a packing's output, and the one mesh
//! invariant checker every test runs.
#![allow(dead_code)]

use std::collections::HashMap;
use std::f64::consts::PI;

use squarepack_core::NO_TWIN as NONE;
use squarepack_core::{BoundaryPos, Point};

/// splitmix64: deterministic jitter without a dependency.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [-1, 1).
    pub fn sym(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// Nodes, boundary loops and boundary positions, as the packing hands them to step 5.
pub struct Input {
    pub points: Vec<Point>,
    pub loops: Vec<Vec<u32>>,
    pub boundary: Vec<Option<BoundaryPos>>,
    /// Radius of each loop for curved inputs (midpoints go onto the circle).
    pub radii: Vec<f64>,
}

impl Input {
    /// Area of the chord polygon: outer loop minus holes, whatever their orientation.
    pub fn polygon_area(&self) -> f64 {
        let a = |lp: &Vec<u32>| {
            let n = lp.len();
            (0..n)
                .map(|i| {
                    let (p, q) = (
                        self.points[lp[i] as usize],
                        self.points[lp[(i + 1) % n] as usize],
                    );
                    p[0] * q[1] - p[1] * q[0]
                })
                .sum::<f64>()
                .abs()
                * 0.5
        };
        a(&self.loops[0]) - self.loops[1..].iter().map(a).sum::<f64>()
    }
    pub fn holes(&self) -> usize {
        self.loops.len() - 1
    }
    /// Midpoint on the unit-square sides: the chord is the curve.
    pub fn square_midpoint(&self) -> impl Fn(BoundaryPos, BoundaryPos) -> (Point, BoundaryPos) {
        |a: BoundaryPos, b: BoundaryPos| {
            let sb = if b.s < a.s { b.s + 4.0 } else { b.s };
            let s = 0.5 * (a.s + sb) % 4.0;
            (
                square_perimeter(s),
                BoundaryPos {
                    loop_id: a.loop_id,
                    s,
                },
            )
        }
    }
    /// Midpoint on the circle of the loop, at the angle halfway between the ends.
    pub fn circle_midpoint(
        &self,
    ) -> impl Fn(BoundaryPos, BoundaryPos) -> (Point, BoundaryPos) + '_ {
        move |a: BoundaryPos, b: BoundaryPos| {
            let r = self.radii[a.loop_id as usize];
            let (ta, tb) = (a.s / r, b.s / r);
            let mut d = (tb - ta) % (2.0 * PI);
            if d > PI {
                d -= 2.0 * PI;
            } else if d < -PI {
                d += 2.0 * PI;
            }
            let t = (ta + 0.5 * d).rem_euclid(2.0 * PI);
            (
                [r * t.cos(), r * t.sin()],
                BoundaryPos {
                    loop_id: a.loop_id,
                    s: t * r,
                },
            )
        }
    }
}

/// Point at arc length s ∈ [0, 4) along the unit square, counter-clockwise from the origin.
pub fn square_perimeter(s: f64) -> Point {
    let (side, t) = ((s.floor() as i64).rem_euclid(4), s - s.floor());
    match side {
        0 => [t, 0.0],
        1 => [1.0, t],
        2 => [1.0 - t, 1.0],
        _ => [0.0, 1.0 - t],
    }
}

fn square_boundary(m: usize, inp: &mut Input) {
    let mut lp = Vec::new();
    for k in 0..4 * m {
        let s = k as f64 / m as f64;
        lp.push(inp.points.len() as u32);
        inp.points.push(square_perimeter(s));
        inp.boundary.push(Some(BoundaryPos { loop_id: 0, s }));
    }
    inp.loops.push(lp);
}

/// Unit square, m cells a side: boundary nodes exactly on the sides, interior nodes on the
/// lattice moved by up to `jitter`·h in each coordinate.
pub fn square_lattice(m: usize, jitter: f64, seed: u64) -> Input {
    let mut inp = Input {
        points: vec![],
        loops: vec![],
        boundary: vec![],
        radii: vec![],
    };
    square_boundary(m, &mut inp);
    let h = 1.0 / m as f64;
    let mut rng = Rng::new(seed);
    for j in 1..m {
        for i in 1..m {
            inp.points.push([
                i as f64 * h + jitter * h * rng.sym(),
                j as f64 * h + jitter * h * rng.sym(),
            ]);
            inp.boundary.push(None);
        }
    }
    inp
}

/// Unit square with a lattice turned by `angle_deg` inside, kept 0.6·h from the sides (where a
/// packing's face cells stop short of the axis-aligned boundary cells).
pub fn rotated_lattice(m: usize, angle_deg: f64) -> Input {
    let mut inp = Input {
        points: vec![],
        loops: vec![],
        boundary: vec![],
        radii: vec![],
    };
    square_boundary(m, &mut inp);
    let h = 1.0 / m as f64;
    let (c, s) = (angle_deg.to_radians().cos(), angle_deg.to_radians().sin());
    let k = (m as i64) + 2;
    for j in -k..=k {
        for i in -k..=k {
            let (u, v) = (i as f64 * h, j as f64 * h);
            let p = [0.5 + c * u - s * v, 0.5 + s * u + c * v];
            let margin = p[0].min(p[1]).min(1.0 - p[0]).min(1.0 - p[1]);
            if margin > 0.6 * h {
                inp.points.push(p);
                inp.boundary.push(None);
            }
        }
    }
    inp
}

pub const ANNULUS_R: f64 = 1.0;
pub const ANNULUS_HOLE_R: f64 = 0.4;

/// Annulus 0.4 < r < 1: nodes evenly on both circles, the hole as loop 1, interior nodes on a
/// jittered lattice of spacing h kept 0.5·h from the circles.
pub fn annulus(h: f64, jitter: f64, seed: u64) -> Input {
    let mut inp = Input {
        points: vec![],
        loops: vec![],
        boundary: vec![],
        radii: vec![ANNULUS_R, ANNULUS_HOLE_R],
    };
    for (l, &r) in [ANNULUS_R, ANNULUS_HOLE_R].iter().enumerate() {
        let n = (2.0 * PI * r / h).round() as usize;
        let mut lp = Vec::new();
        for k in 0..n {
            let t = 2.0 * PI * k as f64 / n as f64;
            lp.push(inp.points.len() as u32);
            inp.points.push([r * t.cos(), r * t.sin()]);
            inp.boundary.push(Some(BoundaryPos {
                loop_id: l as u32,
                s: t * r,
            }));
        }
        inp.loops.push(lp);
    }
    let mut rng = Rng::new(seed);
    let k = (ANNULUS_R / h).ceil() as i64;
    for j in -k..=k {
        for i in -k..=k {
            let p = [
                i as f64 * h + jitter * h * rng.sym(),
                j as f64 * h + jitter * h * rng.sym(),
            ];
            let r = p[0].hypot(p[1]);
            if r > ANNULUS_HOLE_R + 0.5 * h && r < ANNULUS_R - 0.5 * h {
                inp.points.push(p);
                inp.boundary.push(None);
            }
        }
    }
    inp
}

/// What a mesh must satisfy besides the universal invariants.
pub struct Expect<'a> {
    /// Domain area, checked to 1e-9 relative (polygonal boundaries).
    pub area: Option<f64>,
    pub holes: usize,
    /// Which nodes lie on the domain boundary: every edge used by a single element must join
    /// two of them, and every one of them must sit on exactly one boundary loop.
    pub boundary: &'a [Option<BoundaryPos>],
}

fn corner_sines(poly: &[Point]) -> impl Iterator<Item = f64> + '_ {
    let n = poly.len();
    (0..n).map(move |i| {
        let (p, c, q) = (poly[(i + n - 1) % n], poly[i], poly[(i + 1) % n]);
        let (a, b) = ([q[0] - c[0], q[1] - c[1]], [p[0] - c[0], p[1] - c[1]]);
        (a[0] * b[1] - a[1] * b[0]) / (a[0].hypot(a[1]) * b[0].hypot(b[1]))
    })
}

/// The one invariant checker: every element counter-clockwise with all corners strictly convex
/// (non-degenerate triangles, convex quads); conforming (each directed edge once, each edge
/// in one or two elements, so two elements meet with opposite orientations); no hanging node
/// (single-use edges only between boundary nodes, each boundary node on exactly one boundary
/// edge in and one out); Euler characteristic of a disc with `holes` holes; every node used;
/// area as expected; and, for a triangulation, delaunator half-edges that match all of it.
/// Returns the mesh area.
pub fn check_mesh_invariants(
    points: &[Point],
    quads: &[[u32; 4]],
    triangles: &[[u32; 3]],
    halfedges: Option<&[u32]>,
    expect: &Expect,
) -> f64 {
    let elems: Vec<&[u32]> = quads
        .iter()
        .map(|q| &q[..])
        .chain(triangles.iter().map(|t| &t[..]))
        .collect();
    let mut used = vec![false; points.len()];
    let mut area = 0.0;
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for (e, el) in elems.iter().enumerate() {
        for &v in el.iter() {
            assert!(
                (v as usize) < points.len(),
                "element {e}: node {v} out of range"
            );
            used[v as usize] = true;
        }
        let poly: Vec<Point> = el.iter().map(|&v| points[v as usize]).collect();
        for (k, s) in corner_sines(&poly).enumerate() {
            assert!(
                s > 1e-9,
                "element {e} {el:?}: corner {k} not strictly convex/CCW (sine {s})"
            );
        }
        let n = el.len();
        for j in 0..n {
            let (a, b) = (el[j], el[(j + 1) % n]);
            area += 0.5
                * (points[a as usize][0] * points[b as usize][1]
                    - points[a as usize][1] * points[b as usize][0]);
            let prev = directed.insert((a, b), e);
            assert!(
                prev.is_none(),
                "edge {a}->{b} in elements {prev:?} and {e}: overlap"
            );
        }
    }
    if let Some(i) = used.iter().position(|&u| !u) {
        panic!("node {i} is in no element");
    }
    let mut out_b = vec![0u32; points.len()];
    let mut in_b = vec![0u32; points.len()];
    let mut n_edges = 0usize;
    for &(a, b) in directed.keys() {
        if directed.contains_key(&(b, a)) {
            if a < b {
                n_edges += 1;
            }
            continue;
        }
        n_edges += 1;
        out_b[a as usize] += 1;
        in_b[b as usize] += 1;
        for v in [a, b] {
            assert!(
                expect.boundary.get(v as usize).is_some_and(Option::is_some),
                "edge {a}->{b} is used once but node {v} is not a boundary node (hanging node?)"
            );
        }
    }
    for (i, b) in expect.boundary.iter().enumerate() {
        if b.is_some() {
            assert!(
                out_b[i] == 1 && in_b[i] == 1,
                "boundary node {i}: {} boundary edges out, {} in",
                out_b[i],
                in_b[i]
            );
        }
    }
    let euler = points.len() as i64 - n_edges as i64 + elems.len() as i64;
    assert_eq!(euler, 1 - expect.holes as i64, "Euler characteristic");
    if let Some(a) = expect.area {
        assert!(
            (area - a).abs() <= 1e-9 * a.abs(),
            "area {area}, expected {a}"
        );
    }
    if let Some(he) = halfedges {
        assert!(quads.is_empty());
        assert_eq!(he.len(), 3 * triangles.len());
        for (e, &g) in he.iter().enumerate() {
            let t = &triangles[e / 3];
            let (a, b) = (t[e % 3], t[(e % 3 + 1) % 3]);
            if g == NONE {
                assert!(
                    !directed.contains_key(&(b, a)),
                    "half-edge {e} NONE on an interior edge"
                );
            } else {
                let g = g as usize;
                assert_eq!(he[g] as usize, e, "half-edge {e}: twin not symmetric");
                let u = &triangles[g / 3];
                assert_eq!(
                    (u[g % 3], u[(g % 3 + 1) % 3]),
                    (b, a),
                    "half-edge {e}: twin ends"
                );
            }
        }
    }
    area
}

/// ε_t of the cases README: mean |degree − 4| over interior nodes, |degree − 3| over boundary
/// nodes, the degree counting distinct edge neighbours in the (mixed) mesh.
pub fn topological_irregularity(n: usize, quads: &[[u32; 4]], triangles: &[[u32; 3]]) -> f64 {
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for el in quads
        .iter()
        .map(|q| &q[..])
        .chain(triangles.iter().map(|t| &t[..]))
    {
        for j in 0..el.len() {
            let (a, b) = (el[j], el[(j + 1) % el.len()]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut deg = vec![0i64; n];
    let mut on_boundary = vec![false; n];
    for (&(a, b), &uses) in &edges {
        deg[a as usize] += 1;
        deg[b as usize] += 1;
        if uses == 1 {
            on_boundary[a as usize] = true;
            on_boundary[b as usize] = true;
        }
    }
    let total: i64 = (0..n)
        .map(|i| (deg[i] - if on_boundary[i] { 3 } else { 4 }).abs())
        .sum();
    total as f64 / n as f64
}

/// Unit square filled with a hexagonal lattice of spacing h = 1/m (what isotropic bubbles
/// pack into), kept 0.6·h from the sides: the hard case for the merge.
pub fn hex_lattice(m: usize) -> Input {
    let mut inp = Input {
        points: vec![],
        loops: vec![],
        boundary: vec![],
        radii: vec![],
    };
    square_boundary(m, &mut inp);
    let h = 1.0 / m as f64;
    let dy = h * 3f64.sqrt() / 2.0;
    for j in 0..=((1.0 / dy) as usize + 1) {
        for i in 0..=(m + 1) {
            let p = [(i as f64 + 0.5 * (j % 2) as f64) * h, j as f64 * dy];
            let margin = p[0].min(p[1]).min(1.0 - p[0]).min(1.0 - p[1]);
            if margin > 0.6 * h {
                inp.points.push(p);
                inp.boundary.push(None);
            }
        }
    }
    inp
}
