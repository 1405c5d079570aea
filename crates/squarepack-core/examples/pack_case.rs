//! Pack one case and print how square the packing is: `cargo run --release --example pack_case -- CASE.json`.
use squarepack_core::Silent;
use squarepack_core::{lattice_stats, pack};
use squarepack_core::{prepare, Prepared};
use squarepack_core::{Case, Params};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut params = Params::default();
    let mut paths = vec![];
    for a in &args {
        if let Some(v) = a.strip_prefix("--p=") {
            params.packing.norm_exponent = v.parse().unwrap();
        } else if a == "--first-order" {
            params.packing.integrator = squarepack_core::Integrator::FirstOrder;
        } else if let Some(v) = a.strip_prefix("--iters=") {
            params.packing.max_iterations = v.parse().unwrap();
        } else if let Some(v) = a.strip_prefix("--seed=") {
            params.seed = v.parse().unwrap();
        } else {
            paths.push(a.clone());
        }
    }
    for path in paths {
        let case = Case::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let t = Instant::now();
        // The fields as the pipeline builds them (size grid at the packing spacing).
        let Prepared {
            domain,
            fields,
            kind,
        } = match prepare(&case, &params) {
            Ok(p) => p,
            Err(e) => {
                println!("{:<20} {e}", case.name);
                continue;
            }
        };
        let tf = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let (packing, stats) = pack(
            &domain,
            &fields,
            kind.spacing_factor(),
            &params.packing,
            params.seed,
            None,
            &Silent,
        )
        .unwrap();
        let tp = t.elapsed().as_secs_f64();
        let dist = |p| domain.distance_to_boundary(p);
        let margin: f64 = std::env::var("MARGIN")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(1.5);
        let ang = |p| fields.angle_at(p);
        let lat = lattice_stats(&packing, &dist, &ang, margin);
        let mut nr = lat.nearest_ratio.clone();
        nr.sort_by(f64::total_cmp);
        let within = nr.iter().filter(|&&r| (0.8..=1.25).contains(&r)).count() as f64
            / nr.len().max(1) as f64;
        println!(
            "{:<20} nodes {:>6} (bnd {:>4}, init {:>5}) it {:>4} conv {} ins {:>4} del {:>4} rounds {:>2} | regular {:.3} dev {:.2}° nn∈[.8,1.25] {:.3} | fields {:.3}s pack {:.3}s",
            case.name, packing.points.len(), stats.boundary_cells, stats.initial_cells, stats.iterations, stats.converged,
            stats.inserted, stats.deleted, stats.population_rounds, lat.regular_share, lat.mean_deviation_deg, within, tf, tp
        );
    }
}
