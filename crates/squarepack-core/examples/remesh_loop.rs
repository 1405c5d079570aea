//! Warm remeshing in a loop, for profiling: `cargo run --release --example remesh_loop -- OLD.json NEW.json [warm|cold] [N]`.
use squarepack_core::Silent;
use squarepack_core::{generate, generate_from, Warm};
use squarepack_core::{Case, Params};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let old = Case::from_file(&args[0]).unwrap();
    let new = Case::from_file(&args[1]).unwrap();
    let warm = args.get(2).is_none_or(|a| a == "warm");
    let n: usize = args.get(3).map_or(200, |a| a.parse().unwrap());
    let params = Params::default();
    let previous = generate(&old, &params, &Silent).unwrap();
    let run = || {
        generate_from(
            &new,
            &params,
            warm.then_some(Warm::Result(&previous)),
            &Silent,
        )
        .unwrap()
    };
    let mut times = vec![];
    let mut stages: Vec<Vec<f64>> = vec![];
    let mut r = run();
    for _ in 0..n {
        let t = Instant::now();
        r = run();
        times.push(t.elapsed().as_secs_f64());
        stages.push(r.timings.iter().map(|s| s.1).collect());
    }
    times.sort_by(f64::total_cmp);
    let med = |k: usize| {
        let mut v: Vec<f64> = stages.iter().map(|s| s[k]).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2] * 1e3
    };
    print!("median {:.3} ms:", times[n / 2] * 1e3);
    for (k, (name, _)) in r.timings.iter().enumerate() {
        print!(" {name} {:.3}", med(k));
    }
    println!(
        " | iterations {} eps_t {:.4} eps_g {:.4}",
        r.packing_stats.iterations, r.report.eps_t, r.report.eps_g
    );
}
