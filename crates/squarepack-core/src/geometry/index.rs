//! A fine polyline of the boundary in a bounding-volume tree: the coarse half of every
//! distance, nearest-point and inside query (the exact curve refines the answer afterwards),
//! and the pair search of the validation.
//!
//! A tree rather than a uniform grid: the packing asks from deep inside large faces, where a
//! grid search has to walk many empty buckets before it meets the boundary, while the tree's
//! cost depends only on the number of segments.

use crate::geometry::vec2::{point_segment, sub};
use crate::geometry::Curve;
use crate::mesh::Point;

/// Segments per tree leaf: small, since a segment test is barely dearer than a box test.
const LEAF_SIZE: usize = 4;
/// Recursion limit of the flattening: a polyline needs far fewer halvings on any curve, this
/// only stops a pathological curve from running away.
const MAX_FLATTEN_DEPTH: u32 = 24;
/// Every non-straight curve is cut at least 2^this times, so the deviation test at the
/// quarter points cannot be fooled by a symmetric curve (an S or a full half circle).
const MIN_FLATTEN_DEPTH: u32 = 2;

/// One chord of the boundary polyline: curve `curve` of loop `loop_id`, parameters t0..t1.
#[derive(Clone, Copy, Debug)]
pub struct Seg {
    pub a: Point,
    pub b: Point,
    pub loop_id: u32,
    pub curve: u32,
    /// Position in its loop's polyline (0 = the chord leaving the loop's start).
    pub seq: u32,
    pub t0: f64,
    pub t1: f64,
}

#[derive(Clone, Copy, Debug)]
struct Node {
    lo: Point,
    hi: Point,
    /// Leaf: segments `first..first + count`; inner node: the children's indices are `first`
    /// (left) and `count` (right).
    first: u32,
    count: u32,
    leaf: bool,
}

#[derive(Clone, Debug, Default)]
pub struct SegIndex {
    pub segs: Vec<Seg>,
    nodes: Vec<Node>,
}

/// Parameters t (0 = first, 1 = last) of a polyline whose chords stay within `tol` of `c`,
/// judged at the quarter points of each piece.
pub fn flatten(c: &Curve, tol: f64) -> Vec<f64> {
    let mut ts = vec![0.0];
    if !matches!(c.shape, crate::geometry::CurveShape::Line { .. }) {
        flatten_rec(c, 0.0, 1.0, tol, 0, &mut ts);
    } else {
        ts.push(1.0);
    }
    ts
}

fn flatten_rec(c: &Curve, a: f64, b: f64, tol: f64, depth: u32, ts: &mut Vec<f64>) {
    let (pa, pb) = (c.point(a), c.point(b));
    let flat = depth >= MIN_FLATTEN_DEPTH
        && [0.25, 0.5, 0.75].iter().all(|u| {
            let q = c.point(a + u * (b - a));
            // A NaN deviation counts as flat, so a NaN curve does not recurse to the limit.
            let d = point_segment(q, pa, pb).0;
            d <= tol || d.is_nan()
        });
    if flat || depth >= MAX_FLATTEN_DEPTH {
        ts.push(b);
    } else {
        let m = 0.5 * (a + b);
        flatten_rec(c, a, m, tol, depth + 1, ts);
        flatten_rec(c, m, b, tol, depth + 1, ts);
    }
}

fn seg_box(s: &Seg) -> (Point, Point) {
    (
        [s.a[0].min(s.b[0]), s.a[1].min(s.b[1])],
        [s.a[0].max(s.b[0]), s.a[1].max(s.b[1])],
    )
}

/// Distance from `p` to the box [lo, hi] (0 inside).
fn box_dist(p: Point, lo: Point, hi: Point) -> f64 {
    let dx = (lo[0] - p[0]).max(p[0] - hi[0]).max(0.0);
    let dy = (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0);
    // hypot(x, 0) is |x| exactly (C Annex F), so a point level with the box along one axis
    // gets the same value without the call: box_dist's hypot was 11% of the samples of a whole
    // plate_hole run (perf), and most boxes a query meets are level with it along x or y.
    // With the cached distances below: plate_hole seeding 13.3 → 9.7 ms, same answers.
    if dx == 0.0 {
        dy
    } else if dy == 0.0 {
        dx
    } else {
        dx.hypot(dy)
    }
}

/// Traversal stack capacity: deeper than the tree of any boundary (a million segments are 18
/// levels deep), so a query does not grow the stack by reallocation.
const STACK_CAPACITY: usize = 32;
/// Room for the candidates of a typical nearest-point query (those pushed while the bound
/// tightens), so it allocates once.
const CANDIDATE_CAPACITY: usize = 16;

impl SegIndex {
    pub fn new(mut segs: Vec<Seg>) -> SegIndex {
        let mut nodes = Vec::new();
        if !segs.is_empty() {
            let n = segs.len();
            build(&mut segs, 0, n, &mut nodes);
        }
        SegIndex { segs, nodes }
    }

    /// Segments within `slack` of the nearest one to `p`, as (segment index, distance), nearest
    /// first.
    pub fn nearest(&self, p: Point, slack: f64) -> Vec<(usize, f64)> {
        let mut out: Vec<(usize, f64)> = Vec::with_capacity(CANDIDATE_CAPACITY);
        if self.nodes.is_empty() {
            return out;
        }
        let mut best = f64::INFINITY;
        // Each node with its box distance, worked out once when it is pushed.
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(STACK_CAPACITY);
        stack.push((0, box_dist(p, self.nodes[0].lo, self.nodes[0].hi)));
        while let Some((i, d)) = stack.pop() {
            let n = &self.nodes[i as usize];
            if d > best + slack {
                continue;
            }
            if n.leaf {
                for k in n.first as usize..(n.first + n.count) as usize {
                    let s = &self.segs[k];
                    let d = point_segment(p, s.a, s.b).0;
                    if d <= best + slack {
                        out.push((k, d));
                        best = best.min(d);
                    }
                }
            } else {
                // Nearer child last, so it is popped first and tightens the bound early.
                let (l, r) = (n.first, n.count);
                let (nl, nr) = (&self.nodes[l as usize], &self.nodes[r as usize]);
                let (dl, dr) = (box_dist(p, nl.lo, nl.hi), box_dist(p, nr.lo, nr.hi));
                if dl < dr {
                    stack.extend([(r, dr), (l, dl)]);
                } else {
                    stack.extend([(l, dl), (r, dr)]);
                }
            }
        }
        out.retain(|&(_, d)| d <= best + slack);
        out.sort_by(|a, b| a.1.total_cmp(&b.1));
        out
    }

    /// Whether any segment lies within `r` of `p`.
    pub fn any_within(&self, p: Point, r: f64) -> bool {
        let mut found = false;
        self.visit_box([p[0] - r, p[1] - r], [p[0] + r, p[1] + r], |k| {
            let s = &self.segs[k];
            if point_segment(p, s.a, s.b).0 <= r {
                found = true;
            }
            !found
        });
        found
    }

    /// Parity of the crossings of the ray from `p` towards +x with the segments (of loop
    /// `only` if given). Half-open in y so a ray through a vertex counts it once.
    pub fn crossings(&self, p: Point, only: Option<u32>) -> usize {
        let mut count = 0;
        self.visit_box([p[0], p[1]], [f64::INFINITY, p[1]], |k| {
            let s = &self.segs[k];
            if only.is_some_and(|l| l != s.loop_id) {
                return true;
            }
            if (s.a[1] > p[1]) != (s.b[1] > p[1]) {
                let d = sub(s.b, s.a);
                let x = s.a[0] + d[0] * (p[1] - s.a[1]) / d[1];
                if x > p[0] {
                    count += 1;
                }
            }
            true
        });
        count
    }

    /// Calls `f` on every segment whose box meets [lo, hi] until `f` returns false.
    pub fn visit_box(&self, lo: Point, hi: Point, mut f: impl FnMut(usize) -> bool) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = Vec::with_capacity(STACK_CAPACITY);
        stack.push(0u32);
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            if n.lo[0] > hi[0] || n.hi[0] < lo[0] || n.lo[1] > hi[1] || n.hi[1] < lo[1] {
                continue;
            }
            if n.leaf {
                for k in n.first as usize..(n.first + n.count) as usize {
                    let (a, b) = seg_box(&self.segs[k]);
                    if a[0] <= hi[0] && b[0] >= lo[0] && a[1] <= hi[1] && b[1] >= lo[1] && !f(k) {
                        return;
                    }
                }
            } else {
                stack.extend([n.first, n.count]);
            }
        }
    }
}

/// Builds the node for `segs[start..end]` (reordering them) and returns its index.
fn build(segs: &mut [Seg], start: usize, end: usize, nodes: &mut Vec<Node>) -> u32 {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for s in &segs[start..end] {
        let (a, b) = seg_box(s);
        lo = [lo[0].min(a[0]), lo[1].min(a[1])];
        hi = [hi[0].max(b[0]), hi[1].max(b[1])];
    }
    let id = nodes.len() as u32;
    nodes.push(Node {
        lo,
        hi,
        first: start as u32,
        count: (end - start) as u32,
        leaf: true,
    });
    if end - start <= LEAF_SIZE {
        return id;
    }
    let ax = if hi[0] - lo[0] >= hi[1] - lo[1] { 0 } else { 1 };
    let mid = (start + end) / 2;
    let key = |s: &Seg| s.a[ax] + s.b[ax];
    segs[start..end].select_nth_unstable_by(mid - start, |x, y| key(x).total_cmp(&key(y)));
    let l = build(segs, start, mid, nodes);
    let r = build(segs, mid, end, nodes);
    nodes[id as usize] = Node {
        lo,
        hi,
        first: l,
        count: r,
        leaf: false,
    };
    id
}
