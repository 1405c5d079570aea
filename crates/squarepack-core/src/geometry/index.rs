//! A fine polyline of the boundary in a bounding-volume tree: the coarse half of every
//! distance, nearest-point and inside query (the exact curve refines the answer afterwards),
//! and the pair search of the validation.
//!
//! A tree rather than a uniform grid: the packing asks from deep inside large faces, where a
//! grid search has to walk many empty buckets before it meets the boundary, while the tree's
//! cost depends only on the number of segments.

use crate::geometry::Curve;
use crate::mesh::Point;
use crate::vec2::{point_segment, sub};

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
    (dx * dx + dy * dy).sqrt()
}

impl SegIndex {
    pub fn new(mut segs: Vec<Seg>) -> SegIndex {
        let mut nodes = Vec::new();
        if !segs.is_empty() {
            let n = segs.len();
            build(&mut segs, 0, n, &mut nodes);
        }
        SegIndex { segs, nodes }
    }

    /// The (at most `N`) segments nearest to `p` among those within `slack` of the nearest one,
    /// as (segment index, distance), nearest first (ties in tree order).
    pub fn nearest<const N: usize>(&self, p: Point, slack: f64) -> Nearest<N> {
        let mut out = Nearest {
            items: [(0, f64::INFINITY); N],
            len: 0,
        };
        if self.nodes.is_empty() {
            return out;
        }
        let mut best = f64::INFINITY;
        // Each node with its box distance, worked out once when it is pushed (and without
        // `hypot`, which the hot queries cannot afford).
        let root = &self.nodes[0];
        let mut stack = Stack::new((0u32, box_dist(p, root.lo, root.hi)));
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
                        out.insert(k, d);
                        best = best.min(d);
                    }
                }
            } else {
                // Nearer child last, so it is popped first and tightens the bound early.
                let (l, r) = (n.first, n.count);
                let (nl, nr) = (&self.nodes[l as usize], &self.nodes[r as usize]);
                let (dl, dr) = (box_dist(p, nl.lo, nl.hi), box_dist(p, nr.lo, nr.hi));
                if dl < dr {
                    stack.push((r, dr));
                    stack.push((l, dl));
                } else {
                    stack.push((l, dl));
                    stack.push((r, dr));
                }
            }
        }
        out.len = out.items[..out.len]
            .iter()
            .take_while(|&&(_, d)| d <= best + slack)
            .count();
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

    /// Where the horizontal line at height `y` crosses the segments, by the rule of
    /// [`crossings`](Self::crossings) (half-open in y, the same arithmetic), sorted by x; and the
    /// x-extents, widened by `margin`, of the segments that come within `margin` of the line.
    pub fn row(&self, y: f64, margin: f64) -> (Vec<f64>, Vec<(f64, f64)>) {
        let mut xs = Vec::new();
        let mut near = Vec::new();
        self.visit_box(
            [f64::NEG_INFINITY, y - margin],
            [f64::INFINITY, y + margin],
            |k| {
                let s = &self.segs[k];
                if (s.a[1] > y) != (s.b[1] > y) {
                    let d = sub(s.b, s.a);
                    xs.push(s.a[0] + d[0] * (y - s.a[1]) / d[1]);
                }
                near.push((s.a[0].min(s.b[0]) - margin, s.a[0].max(s.b[0]) + margin));
                true
            },
        );
        xs.sort_by(f64::total_cmp);
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        (xs, near)
    }

    /// Calls `f` on every segment whose box meets [lo, hi] until `f` returns false.
    pub fn visit_box(&self, lo: Point, hi: Point, mut f: impl FnMut(usize) -> bool) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = Stack::new(0u32);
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
                stack.push(n.first);
                stack.push(n.count);
            }
        }
    }
}

/// The nearest segments of one query, kept sorted in place: a query allocates nothing (the
/// packing asks hundreds of thousands of them; their vectors were a tenth of a field build).
pub struct Nearest<const N: usize> {
    items: [(usize, f64); N],
    len: usize,
}

impl<const N: usize> Nearest<N> {
    fn insert(&mut self, k: usize, d: f64) {
        // After the equal ones, so ties keep the order they were found in.
        let at = self.items[..self.len].partition_point(|&(_, e)| e <= d);
        if at == N {
            return;
        }
        let end = self.len.min(N - 1);
        self.items.copy_within(at..end, at + 1);
        self.items[at] = (k, d);
        self.len = (self.len + 1).min(N);
    }
    pub fn as_slice(&self) -> &[(usize, f64)] {
        &self.items[..self.len]
    }
}

/// The tree walk's stack, on the stack: the tree is balanced (median splits), so a walk never
/// holds more than its depth plus one nodes, at most 65 for any index that fits in memory.
struct Stack<T> {
    items: [T; 72],
    len: usize,
}

impl<T: Copy> Stack<T> {
    fn new(root: T) -> Stack<T> {
        Stack {
            items: [root; 72],
            len: 1,
        }
    }
    #[inline]
    fn push(&mut self, item: T) {
        self.items[self.len] = item;
        self.len += 1;
    }
    #[inline]
    fn pop(&mut self) -> Option<T> {
        self.len = self.len.checked_sub(1)?;
        Some(self.items[self.len])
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
