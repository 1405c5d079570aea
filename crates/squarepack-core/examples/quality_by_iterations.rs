//! The final mesh's quality against the packing's iteration cap: is a packing stopped earlier
//! good enough for the mesh? `cargo run --release -p squarepack-core --example
//! quality_by_iterations -- CASE 25,40,60,100,600` prints, per cap, the iterations run, the
//! all-quad mesh's ε_t, ε_g, smallest scaled Jacobian and alignment (mean, the three distance
//! bands, p95), and the seconds.
use squarepack_core::{generate_unchecked, Case, Params, Silent};
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let caps: Vec<usize> = std::env::args()
        .nth(2)
        .unwrap()
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    let case = Case::from_file(&path).unwrap();
    for cap in caps {
        let mut params = Params::default();
        params.packing.max_iterations = cap;
        let t = std::time::Instant::now();
        let r = generate_unchecked(&case, &params, None, &Silent).unwrap();
        let b = &r.report.alignment_bands;
        println!("cap {cap:4}: it {:4} quads {:7} valid {} eps_t {:.4} eps_g {:.4} sj_min {:.3} align {:.2} [{:.2} {:.2} {:.2}] p95 {:.2} ({:.2} s)",
            r.packing_stats.iterations, r.mesh.quads.len(), r.report.valid, r.report.eps_t, r.report.eps_g,
            r.report.scaled_jacobian_min.unwrap_or(0.0), r.report.alignment_mean_deg, b[0].mean_deg.unwrap_or(f64::NAN), b[1].mean_deg.unwrap_or(f64::NAN), b[2].mean_deg.unwrap_or(f64::NAN), r.report.alignment_p95_deg, t.elapsed().as_secs_f64());
    }
}
