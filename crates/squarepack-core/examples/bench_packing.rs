//! Packing speed: cells, iterations to converge and seconds per iteration for about 10^4,
//! 10^5 and 10^6 cells in the unit square, with a 30° cross field (so the dynamics have work).
//!
//! `cargo run --release -p squarepack-core --example bench_packing [-- --max 1000000]`
//! Prints a table; asserts nothing. Repeats each size and reports the median.
use squarepack_core::pack;
use squarepack_core::Domain;
use squarepack_core::Fields;
use squarepack_core::Params;
use squarepack_core::Silent;
use squarepack_core::{DirectionSpec, DomainSpec, LoopSpec, SizeSpec};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let max: f64 = args
        .iter()
        .position(|a| a == "--max")
        .map(|i| args[i + 1].parse().unwrap())
        .unwrap_or(1e6);
    let repeats: usize = args
        .iter()
        .position(|a| a == "--repeats")
        .map(|i| args[i + 1].parse().unwrap())
        .unwrap_or(3);
    let spec = DomainSpec {
        outer: LoopSpec::Polygon(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
        holes: vec![],
        corners: Default::default(),
    };
    let domain = Domain::build(&spec).unwrap();
    println!("threads: {}", rayon::current_num_threads());
    println!(
        "{:>9} {:>6} {:>10} {:>10} {:>12} {:>14}",
        "cells", "iters", "seed s", "dyn s", "s/iteration", "µs/cell/iter"
    );
    for target in [1e4, 1e5, 1e6] {
        if target > max {
            break;
        }
        let s = 1.0 / target.sqrt();
        let fields =
            Fields::build(&domain, &SizeSpec::Constant(s), &DirectionSpec::Angle(30.0)).unwrap();
        let mut params = Params::default();
        // A fixed budget of iterations keeps the 10^6 run affordable; per-iteration time is
        // what must scale linearly.
        params.packing.max_iterations = if target >= 1e6 { 60 } else { 300 };
        let (mut seed_t, mut dyn_t, mut per_it) = (vec![], vec![], vec![]);
        let (mut cells, mut iters) = (0, 0);
        for _ in 0..repeats {
            let (p, st) = pack(&domain, &fields, 1.0, &params.packing, 0, None, &Silent).unwrap();
            cells = p.points.len();
            iters = st.iterations;
            seed_t.push(st.seconds_seeding);
            dyn_t.push(st.seconds_dynamics);
            per_it.push(st.seconds_dynamics / st.iterations.max(1) as f64);
        }
        let pi = median(per_it);
        println!(
            "{:>9} {:>6} {:>10.3} {:>10.3} {:>12.5} {:>14.3}",
            cells,
            iters,
            median(seed_t),
            median(dyn_t),
            pi,
            pi / cells as f64 * 1e6
        );
    }
}
