//! The domain queries the packing asks for up to 10⁶ points, on airfoil_channel (a channel
//! around a Bézier airfoil, the case with the most curves): building the domain, `contains`
//! and `closest_boundary`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use squarepack_core::Case;
use squarepack_core::Domain;
use std::hint::black_box;

const POINTS: usize = 100_000;

fn airfoil_channel() -> Case {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../cases/airfoil_channel.json"
    );
    Case::from_file(path).unwrap_or_else(|e| panic!("{e}"))
}

/// Points spread evenly over the channel's box [-1, 3] × [-1, 1] (two golden-ratio sequences).
fn points() -> Vec<[f64; 2]> {
    (0..POINTS)
        .map(|i| {
            let u = (i as f64 * 0.618_033_988_749_895).fract();
            let w = (i as f64 * 0.754_877_666_246_693).fract();
            [-1.0 + 4.0 * u, -1.0 + 2.0 * w]
        })
        .collect()
}

fn queries(c: &mut Criterion) {
    let case = airfoil_channel();
    c.bench_function("domain build (airfoil_channel)", |b| {
        b.iter(|| Domain::build(black_box(&case.domain)).unwrap())
    });
    let domain = Domain::build(&case.domain).unwrap();
    let pts = points();
    let mut g = c.benchmark_group("domain queries (airfoil_channel)");
    g.sample_size(10)
        .throughput(Throughput::Elements(POINTS as u64));
    g.bench_function("contains", |b| {
        b.iter(|| {
            pts.iter()
                .filter(|&&p| domain.contains(black_box(p)))
                .count()
        })
    });
    g.bench_function("closest_boundary", |b| {
        b.iter(|| {
            pts.iter()
                .map(|&p| domain.closest_boundary(black_box(p)).distance)
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, queries);
criterion_main!(benches);
