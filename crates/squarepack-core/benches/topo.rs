//! Steps 5–7 on jittered square lattices: the constrained Delaunay triangulation, the greedy
//! and the matching merge, and the all-quad split.

#[path = "../tests/topo_common/mod.rs"]
mod topo_common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use squarepack_core::merge_triangles;
use squarepack_core::split_all_quad;
use squarepack_core::triangulate;
use squarepack_core::MergeMode;
use std::hint::black_box;
use topo_common::square_lattice;

/// Cells a side (about m² nodes) and jitter, as a fraction of the lattice spacing.
const LATTICES: [(usize, f64); 3] = [(100, 0.15), (316, 0.15), (316, 0.45)];

fn steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("topo");
    g.sample_size(10);
    for (m, jitter) in LATTICES {
        let inp = square_lattice(m, jitter, 42);
        let id = format!("{} nodes, jitter {jitter}", inp.points.len());
        g.throughput(Throughput::Elements(inp.points.len() as u64));
        g.bench_function(BenchmarkId::new("triangulate", &id), |b| {
            b.iter(|| triangulate(black_box(&inp.points), &inp.loops).unwrap())
        });
        let tri = triangulate(&inp.points, &inp.loops).unwrap();
        for mode in [MergeMode::Greedy, MergeMode::Matching] {
            g.bench_function(BenchmarkId::new(format!("merge {mode:?}"), &id), |b| {
                b.iter(|| merge_triangles(&inp.points, black_box(&tri), &|_| 0.0, mode))
            });
        }
        let qd = merge_triangles(&inp.points, &tri, &|_| 0.0, MergeMode::Matching);
        let mid = inp.square_midpoint();
        g.bench_function(BenchmarkId::new("split", &id), |b| {
            b.iter(|| split_all_quad(&inp.points, &inp.boundary, black_box(&qd), &mid))
        });
    }
    g.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
