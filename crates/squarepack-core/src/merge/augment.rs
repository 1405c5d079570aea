//! [`MergeMode::Matching`](crate::params::MergeMode::Matching): raise the number of quads left
//! by the greedy queue with augmenting alternating paths.
//!
//! The pairing problem is a maximum-weight matching on the triangle adjacency graph (planar,
//! degree ≤ 3). No maintained Rust crate does that at this scale (the ones there are work on a
//! dense weight matrix or in O(n³)), and Edmonds' blossom algorithm is a lot of code for what
//! the greedy start leaves: a few free triangles, each a short walk from another. So this is a
//! bounded search, not a proven optimum: from every free triangle, all alternating paths
//! free – matched pair – … – free that cross at most [`MAX_PATH_PAIRS`] matched pairs are
//! enumerated (depth first, slot order, so the choice is reproducible), and the one with the
//! largest change of total Λ is applied. Each applied path makes one more quad; none can
//! lose one. Triangles are visited in index order, single-threaded: the result must not depend
//! on the number of threads.

use crate::triangulate::{Triangulation, NONE};

/// Longest augmenting path searched, in matched pairs crossed. The search from one free
/// triangle branches at most twice per pair (degree ≤ 3), so its cost is at most 2^this.
pub const MAX_PATH_PAIRS: usize = 8;

/// An augmenting path may only create pairs at least this well aligned (Λ of eq. 6; a
/// rhombus across a lattice edge scores 1/√2, a square on the cross 1). Without it the paths
/// trade well-aligned quads for more, misaligned ones (interior alignment about twice as bad
/// for a few percent fewer triangles).
pub const AUGMENT_MIN_LAMBDA: f64 = 0.85;

/// `score` is indexed by canonical half-edge (see `pair_scores`).
pub(super) fn augment(tri: &Triangulation, score: &[f64], via: &mut [u32]) {
    // One pass: a vertex with no augmenting path keeps having none after augmentations
    // elsewhere (Edmonds), so revisiting triangles passed over finds nothing for an exact
    // search, and further passes of the bounded one find nothing either.
    for f in 0..via.len() as u32 {
        if via[f as usize] != NONE {
            continue;
        }
        let mut s = Search {
            tri,
            score,
            via,
            path: Vec::with_capacity(MAX_PATH_PAIRS + 1),
            visited: vec![f],
            best: None,
            limit: 0,
        };
        while s.best.is_none() && s.limit <= MAX_PATH_PAIRS {
            s.dfs(f, 0.0, 0);
            s.limit += 1;
        }
        if let Some((_, path)) = s.best {
            for h in path {
                let g = tri.halfedges[h as usize];
                via[(h / 3) as usize] = h;
                via[(g / 3) as usize] = g;
            }
        }
    }
}

struct Search<'a> {
    tri: &'a Triangulation,
    score: &'a [f64],
    via: &'a [u32],
    /// Half-edges of the new pairs along the current path, each from the triangle already on
    /// the path to the next one.
    path: Vec<u32>,
    visited: Vec<u32>,
    /// Change of total Λ and the path achieving it.
    best: Option<(f64, Vec<u32>)>,
    limit: usize,
}

impl Search<'_> {
    fn score(&self, h: u32) -> f64 {
        self.score[super::canonical(self.tri, h) as usize]
    }

    fn dfs(&mut self, x: u32, gain: f64, depth: usize) {
        for slot in 0..3 {
            let h = 3 * x + slot;
            let s = self.score(h);
            if s < AUGMENT_MIN_LAMBDA {
                continue;
            }
            let y = self.tri.halfedges[h as usize] / 3;
            if self.visited.contains(&y) {
                continue;
            }
            self.path.push(h);
            let mate_edge = self.via[y as usize];
            if mate_edge == NONE {
                self.consider(gain + s);
            } else if depth < self.limit {
                let b = self.tri.halfedges[mate_edge as usize] / 3;
                if !self.visited.contains(&b) {
                    self.visited.extend([y, b]);
                    self.dfs(b, gain + s - self.score(mate_edge), depth + 1);
                    self.visited.truncate(self.visited.len() - 2);
                }
            }
            self.path.pop();
        }
    }

    /// Best Λ gain wins (all candidates have the same length under iterative deepening), then
    /// the one found first.
    fn consider(&mut self, gain: f64) {
        let better = match &self.best {
            None => true,
            Some((g, _)) => gain > *g,
        };
        if better {
            self.best = Some((gain, self.path.clone()));
        }
    }
}
