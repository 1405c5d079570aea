//! Mesh one case file and print its report, the packing's statistics and the seconds per stage:
//! `cargo run --release --example mesh_case -- FILE [--history]` (`--history`: the mean movement
//! of every packing iteration).
use squarepack_core::{generate_unchecked, Case, Params, Silent};

fn main() {
    let path = std::env::args().nth(1).expect("a case file");
    let case = Case::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let t = std::time::Instant::now();
    match generate_unchecked(&case, &Params::default(), None, &Silent) {
        Ok(r) => {
            println!(
                "{}: {} quads {} triangles valid {} eps_t {:.3} eps_g {:.3} sj_min {:.3} metric_in_band {:?} aspect {:?} size_ratio p5/med/p95 {:.2}/{:.2}/{:.2} problems {:?} ({:.2} s)",
                case.name,
                r.mesh.quads.len(),
                r.mesh.triangles.len(),
                r.report.valid,
                r.report.eps_t,
                r.report.eps_g,
                r.report.scaled_jacobian_min.unwrap_or(0.0),
                r.report.metric_in_band,
                r.report.aspect_ratio_mean,
                r.report.size_ratio_p5,
                r.report.size_ratio_median,
                r.report.size_ratio_p95,
                r.report.problems,
                t.elapsed().as_secs_f64()
            );
            let bands: Vec<String> = r
                .report
                .alignment_bands
                .iter()
                .map(|b| {
                    format!(
                        "{:.2}/{:.2}",
                        b.mean_deg.unwrap_or(f64::NAN),
                        b.p95_deg.unwrap_or(f64::NAN)
                    )
                })
                .collect();
            println!(
                "  alignment mean/p95 deg by band [0,1)d [1,3)d >=3d: {}",
                bands.join(" ")
            );
            let st = &r.packing_stats;
            println!(
                "  packing: {} -> {} cells, {} iterations, converged {} stagnated {}, +{} -{} in {} rounds, residual {:.2e}, {} cell steps, {} coarse levels; seeding {:.2} s, dynamics {:.2} s",
                st.initial_cells, st.final_cells, st.iterations, st.converged, st.stagnated,
                st.inserted, st.deleted, st.population_rounds, st.residual, st.cell_steps, st.coarse_levels, st.seconds_seeding, st.seconds_dynamics
            );
            if std::env::args().any(|a| a == "--history") {
                let h: Vec<String> = st.history.iter().map(|v| format!("{v:.1e}")).collect();
                println!("  history: {}", h.join(" "));
            }
            let stages: Vec<String> = r
                .timings
                .iter()
                .map(|(k, t)| format!("{k} {t:.2}"))
                .collect();
            println!("  seconds: {}", stages.join(", "));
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
