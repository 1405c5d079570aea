//! Timing of the "boundary" cross field: `cargo run --release --example bench_fields -- [N] [CASE ...]`.
//! Builds each case's size field (spacing factor 2.0) once and its cross field N times
//! (default 300), prints the median ms of `CrossField::build`, and the largest and mean angle
//! difference, at the grid nodes inside the domain, from a solve stopped at a relative residual
//! of 1e-12. Cases are names of files in the repository's `cases/` or paths to case files.
use squarepack_core::fold_angle;
use squarepack_core::Case;
use squarepack_core::DirectionSpec;
use squarepack_core::Domain;
use squarepack_core::{CrossField, SizeField};
use std::time::Instant;

/// Far below any tolerance the field build would use, so the difference is the build's error.
const REFERENCE_TOLERANCE: f64 = 1e-12;
const CASES: [&str; 4] = ["plate_hole", "annulus", "lbracket", "airfoil_channel"];

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = match args.first().and_then(|a| a.parse().ok()) {
        Some(n) => {
            args.remove(0);
            n
        }
        None => 300,
    };
    let names: Vec<String> = if args.is_empty() {
        CASES.iter().map(|s| s.to_string()).collect()
    } else {
        args
    };
    for name in &names {
        let path = if name.ends_with(".json") {
            name.clone()
        } else {
            format!("{}/../../cases/{name}.json", env!("CARGO_MANIFEST_DIR"))
        };
        let case = Case::from_file(&path).unwrap();
        let domain = Domain::build(&case.domain).unwrap();
        let size = SizeField::build(&domain, &case.size, 2.0).unwrap();
        let spec = DirectionSpec::Boundary;
        let mut times = Vec::with_capacity(n);
        let mut field = None;
        for _ in 0..n {
            let t = Instant::now();
            let f = CrossField::build(&domain, &spec, size.min()).unwrap();
            times.push(t.elapsed().as_secs_f64() * 1e3);
            field = Some(f);
        }
        times.sort_by(f64::total_cmp);
        let field = field.unwrap();
        let reference =
            CrossField::boundary_with_tolerance(&domain, size.min(), REFERENCE_TOLERANCE);
        let (grid, _, _) = reference.grid().unwrap();
        let (mut max, mut sum, mut count) = (0.0f64, 0.0, 0usize);
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let p = grid.node(i, j);
                if !domain.contains(p) {
                    continue;
                }
                let e = fold_angle(field.angle_at(p) - reference.angle_at(p))
                    .abs()
                    .to_degrees();
                max = max.max(e);
                sum += e;
                count += 1;
            }
        }
        println!(
            "{name:16} {:>4}×{:<4} median {:.3} ms (min {:.3}) | angle vs 1e-12 solve: max {:.4}° mean {:.5}° over {count} nodes",
            grid.nx,
            grid.ny,
            times[n / 2],
            times[0],
            max,
            sum / count as f64
        );
    }
}
