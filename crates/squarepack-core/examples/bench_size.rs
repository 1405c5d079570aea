//! Size-field build times: `cargo run --release --example bench_size -- [N] CASE.json...`.
//! Builds `SizeField::build` at the all-quad spacing factor N times per case and prints the
//! median, plus a fingerprint of the result (grid values, min, max, estimate, bit for bit) so
//! that a speed-up can be checked not to change any value.
use squarepack_core::Case;
use squarepack_core::Domain;
use squarepack_core::SizeField;
use squarepack_core::SizeSpec;
use std::time::Instant;

/// The spacing factor of the all-quad pipeline (it packs at 2·d).
const ALL_QUAD_SPACING_FACTOR: f64 = 2.0;

fn fingerprint(f: &SizeField) -> u64 {
    // FNV-1a over the bit patterns: any change in any value changes the print.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |v: u64| {
        h ^= v;
        h = h.wrapping_mul(0x0100_0000_01b3);
    };
    if let Some(g) = f.grid() {
        mix(g.grid.nx as u64);
        mix(g.grid.ny as u64);
        mix(g.grid.h.to_bits());
        for v in &g.values {
            mix(v.to_bits());
        }
    }
    mix(f.min().to_bits());
    mix(f.max().to_bits());
    mix(f.estimated_elements().to_bits());
    h
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = match args.first().and_then(|a| a.parse().ok()) {
        Some(n) => {
            args.remove(0);
            n
        }
        None => 2000,
    };
    for path in &args {
        let case = Case::from_file(path).unwrap();
        let domain = Domain::build(&case.domain).unwrap();
        let size: &SizeSpec = &case.size;
        let f = SizeField::build(&domain, size, ALL_QUAD_SPACING_FACTOR).unwrap();
        let nodes = f.grid().map_or(0, |g| g.grid.len());
        let mut times = Vec::with_capacity(n);
        for _ in 0..n {
            let t = Instant::now();
            let f = SizeField::build(&domain, size, ALL_QUAD_SPACING_FACTOR).unwrap();
            times.push(t.elapsed().as_secs_f64());
            std::hint::black_box(f);
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{:<24} median {:.4} ms  p10 {:.4}  p90 {:.4}  nodes {nodes}  fingerprint {:016x}",
            case.name,
            times[n / 2] * 1e3,
            times[n / 10] * 1e3,
            times[n * 9 / 10] * 1e3,
            fingerprint(&f)
        );
    }
}
