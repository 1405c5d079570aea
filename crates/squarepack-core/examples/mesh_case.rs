//! Mesh one case file and print its report: `cargo run --release --example mesh_case -- FILE
//! [--no-smoothing] [--no-shape] [--no-cross]`.
use squarepack_core::{generate_unchecked, Case, Params, Silent};

fn main() {
    let path = std::env::args().nth(1).expect("a case file");
    let case = Case::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let t = std::time::Instant::now();
    let mut params = Params::default();
    if std::env::args().any(|a| a == "--no-smoothing") {
        params.smoothing_iterations = 0;
    }
    if std::env::args().any(|a| a == "--no-shape") {
        params.shape_sweeps = 0;
    }
    if std::env::args().any(|a| a == "--no-cross") {
        params.cross_sweeps = 0;
    }
    match generate_unchecked(&case, &params, None, &Silent) {
        Ok(r) => {
            println!(
                "{}: {} quads {} triangles valid {} eps_t {:.3} eps_g {:.3} sj_min {:.3} metric_in_band {:?} sj<0.5 {:?} aspect {:?} size_ratio p5/med/p95 {:.2}/{:.2}/{:.2} problems {:?} ({:.2} s)",
                case.name,
                r.mesh.quads.len(),
                r.mesh.triangles.len(),
                r.report.valid,
                r.report.eps_t,
                r.report.eps_g,
                r.report.scaled_jacobian_min.unwrap_or(0.0),
                r.report.metric_in_band,
                r.report.scaled_jacobian_below_half,
                r.report.aspect_ratio_mean,
                r.report.size_ratio_p5,
                r.report.size_ratio_median,
                r.report.size_ratio_p95,
                r.report.problems,
                t.elapsed().as_secs_f64()
            );
            let st = &r.packing_stats;
            println!(
                "  packing: {} -> {} cells, {} iterations, converged {} stagnated {}, +{} -{} in {} rounds, residual {:.2e}",
                st.initial_cells, st.final_cells, st.iterations, st.converged, st.stagnated,
                st.inserted, st.deleted, st.population_rounds, st.residual
            );
            if let Some(reg) = &r.regions {
                for (n, rep) in reg.names.iter().zip(&reg.reports) {
                    println!(
                        "  {n}: {} elements valid {} area {:.6} align >=3d {:?} problems {:?}",
                        rep.quads + rep.triangles,
                        rep.valid,
                        rep.area,
                        rep.alignment_bands[2].mean_deg,
                        rep.problems
                    );
                }
                println!("  curve edges {}", reg.curve_edges.len());
            }
        }
        Err(e) => println!("error: {e}"),
    }
}
