//! Sampling an expression over a 1000×1000 grid, one point at a time and with `eval_many`
//! (the size expression of airfoil_channel, whose evaluation the packing repeats per cell).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use squarepack_core::Expr;
use std::hint::black_box;

const SIZE_EXPR: &str = "min(0.12, 0.008 + 0.15*sqrt(max(0, max(-x, x - 1))^2 + y^2))";
const N: usize = 1000;

fn grid() -> (Vec<f64>, Vec<f64>) {
    let xs = (0..N * N).map(|k| (k % N) as f64 / N as f64).collect();
    let ys = (0..N * N).map(|k| (k / N) as f64 / N as f64).collect();
    (xs, ys)
}

fn sample_grid(c: &mut Criterion) {
    let e = Expr::parse(SIZE_EXPR).unwrap();
    let (xs, ys) = grid();
    let mut out = vec![0.0; N * N];
    let mut g = c.benchmark_group("expr 1000x1000 grid");
    g.sample_size(10)
        .throughput(Throughput::Elements((N * N) as u64));
    g.bench_function("eval loop", |b| {
        b.iter(|| {
            xs.iter()
                .zip(&ys)
                .map(|(&x, &y)| e.eval(black_box(x), black_box(y)))
                .sum::<f64>()
        })
    });
    // Criterion's warm-up also starts rayon's thread pool before anything is measured.
    g.bench_function("eval_many", |b| {
        b.iter(|| e.eval_many(black_box(&xs), black_box(&ys), &mut out))
    });
    g.finish();
}

criterion_group!(benches, sample_grid);
criterion_main!(benches);
