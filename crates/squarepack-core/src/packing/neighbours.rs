//! Neighbour search for the dynamics: a uniform bucket grid rebuilt by counting sort every
//! iteration, so one step of the packing is O(n).

use crate::mesh::Point;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Cells by integer bucket, for the searches whose population grows as they go (seeding,
/// accepting insertions). Only looked up, never iterated, so the hash order cannot reach a
/// result.
pub(crate) type BucketMap<V> = HashMap<(i64, i64), V, BuildHasherDefault<BucketHasher>>;

/// A multiply-rotate hash (FxHash's) for bucket keys: the standard SipHash is built to resist
/// chosen keys and costs several times more, and bucket keys are not chosen by anybody.
#[derive(Default)]
pub(crate) struct BucketHasher(u64);

impl Hasher for BucketHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    #[inline]
    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }
    #[inline]
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
}

pub struct CellGrid {
    origin: Point,
    inv_bucket: f64,
    nx: usize,
    ny: usize,
    /// Points of bucket k are `items[start[k]..start[k + 1]]`, in ascending index order.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl CellGrid {
    /// Buckets of side about `bucket` over the points' bounding box (coarser if that would make
    /// far more buckets than points).
    pub fn build(points: &[Point], bucket: f64) -> CellGrid {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if points.is_empty() {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        let budget = (4 * points.len() + 16) as f64;
        let bucket = bucket.max((w * h / budget).sqrt()).max(1e-300);
        let nx = (w / bucket) as usize + 1;
        let ny = (h / bucket) as usize + 1;
        let inv_bucket = 1.0 / bucket;
        let key = |p: &Point| {
            let i = (((p[0] - lo[0]) * inv_bucket) as usize).min(nx - 1);
            let j = (((p[1] - lo[1]) * inv_bucket) as usize).min(ny - 1);
            j * nx + i
        };
        let mut start = vec![0u32; nx * ny + 1];
        for p in points {
            start[key(p) + 1] += 1;
        }
        for k in 0..nx * ny {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; points.len()];
        for (i, p) in points.iter().enumerate() {
            let k = key(p);
            items[fill[k] as usize] = i as u32;
            fill[k] += 1;
        }
        CellGrid {
            origin: lo,
            inv_bucket,
            nx,
            ny,
            start,
            items,
        }
    }

    /// Calls `f` with every point index in the buckets that touch the disc (p, radius): a
    /// superset of the points within `radius`, visited in a fixed order.
    #[inline]
    pub fn for_each_near(&self, p: Point, radius: f64, mut f: impl FnMut(u32)) {
        self.any_near(p, radius, |q| {
            f(q);
            false
        });
    }

    /// Whether `pred` holds for a point index in the buckets that touch the disc (p, radius),
    /// visited as [`for_each_near`](Self::for_each_near) does, stopping at the first that does.
    #[inline]
    pub fn any_near(&self, p: Point, radius: f64, mut pred: impl FnMut(u32) -> bool) -> bool {
        // The bucket range [a, b] along one axis; empty (a > b) when the disc misses the grid.
        let span = |x: f64, o: f64, n: usize| {
            let a = ((x - radius - o) * self.inv_bucket).floor().max(0.0) as usize;
            let b = ((x + radius - o) * self.inv_bucket).floor();
            if b < 0.0 {
                return (1, 0);
            }
            (a, (b as usize).min(n - 1))
        };
        let (i0, i1) = span(p[0], self.origin[0], self.nx);
        let (j0, j1) = span(p[1], self.origin[1], self.ny);
        if i0 > i1 {
            return false;
        }
        (j0..=j1).any(|j| {
            // Buckets i0..=i1 of one row are contiguous in `items`.
            let row = j * self.nx;
            let (a, b) = (
                self.start[row + i0] as usize,
                self.start[row + i1 + 1] as usize,
            );
            self.items[a..b].iter().any(|&q| pred(q))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_every_point_within_the_radius() {
        let pts: Vec<Point> = (0..500)
            .map(|k| {
                [
                    ((k * 37) % 101) as f64 * 0.01,
                    ((k * 53) % 97) as f64 * 0.01,
                ]
            })
            .collect();
        let grid = CellGrid::build(&pts, 0.05);
        for q in [[0.5, 0.5], [0.0, 0.0], [1.2, -0.3]] {
            let mut found = vec![];
            grid.for_each_near(q, 0.13, |i| found.push(i));
            for (i, p) in pts.iter().enumerate() {
                if (p[0] - q[0]).hypot(p[1] - q[1]) <= 0.13 {
                    assert!(found.contains(&(i as u32)));
                }
            }
        }
    }
}
