//! The quality report on a 10⁶-quad mesh (a 1000 × 1000 grid of the unit square, interior
//! nodes jittered by up to 0.2 cells): it runs on every mesh the pipeline makes.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use squarepack_core::Point;
use squarepack_core::{quality_report as report, QualityReference as Reference};
use std::hint::black_box;

const N: usize = 1000;
const JITTER: f64 = 0.2;

/// The grid of tests/quality_scale.rs (same LCG, so the same mesh).
fn jittered_grid(n: usize, jitter: f64) -> (Vec<Point>, Vec<[u32; 4]>) {
    let h = 1.0 / n as f64;
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut rand = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut points = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            let inner = i > 0 && i < n && j > 0 && j < n;
            let (dx, dy) = if inner {
                (rand() * jitter * h, rand() * jitter * h)
            } else {
                (0.0, 0.0)
            };
            points.push([i as f64 * h + dx, j as f64 * h + dy]);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let quads = (0..n)
        .flat_map(|j| (0..n).map(move |i| [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]))
        .collect();
    (points, quads)
}

fn square_distance(p: Point) -> f64 {
    p[0].min(1.0 - p[0]).min(p[1]).min(1.0 - p[1]).abs()
}

fn million_quads(c: &mut Criterion) {
    let (p, q) = jittered_grid(N, JITTER);
    let cross = |p: Point| 0.3 * p[0];
    let size = |p: Point| (1.0 + 0.1 * p[1]) / N as f64;
    let reference = Reference {
        cross_angle: &cross,
        size: &size,
        metric: None,
        boundary_distance: &square_distance,
        boundary_distance_near: None,
        area: 1.0,
        holes: 0,
        scale: 2f64.sqrt(),
    };
    let mut g = c.benchmark_group("quality report");
    g.sample_size(10)
        .throughput(Throughput::Elements(q.len() as u64));
    g.bench_function("1000x1000 jittered grid", |b| {
        b.iter(|| report(black_box(&p), &q, &[], &reference))
    });
    g.finish();
}

criterion_group!(benches, million_quads);
criterion_main!(benches);
