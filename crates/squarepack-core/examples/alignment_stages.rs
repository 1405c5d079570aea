//! Where the alignment error of a case comes from: the distance bands of the quality report
//! (mean / p95 of the alignment angle, degrees, in `[0,1)·d`, `[1,3)·d`, `≥3·d`) after each
//! stage, as a Markdown table, with ε_g and the smallest scaled Jacobian beside them.
//!
//! `cargo run --release -q --example alignment_stages -- CASE.json ...`
//!
//! Rows: the quad-dominant mesh unsmoothed (packing + merge alone) and as delivered, then the
//! all-quad mesh straight from the split, after the Laplacian smoothing alone, after the
//! smoothing along the cross too (`cross_sweeps`), and after the shape optimisation
//! (`shape_sweeps`: the default pipeline).
use squarepack_core::{generate_unchecked, Case, MeshKind, Params, QualityReport, Silent};

fn band(r: &QualityReport, k: usize) -> String {
    let b = &r.alignment_bands[k];
    match (b.mean_deg, b.p95_deg) {
        (Some(m), Some(p)) => format!("{m:.2} / {p:.1}"),
        _ => "-".into(),
    }
}

fn main() {
    let d = Params::default();
    let (lap, cross, shape) = (d.smoothing_iterations, d.cross_sweeps, d.shape_sweeps);
    let stages: [(&str, MeshKind, usize, usize, usize); 6] = [
        ("quad-dominant, unsmoothed", MeshKind::QuadDominant, 0, 0, 0),
        ("quad-dominant", MeshKind::QuadDominant, lap, cross, shape),
        ("all-quad, split only", MeshKind::AllQuad, 0, 0, 0),
        ("all-quad, + Laplacian", MeshKind::AllQuad, lap, 0, 0),
        (
            "all-quad, + along the cross",
            MeshKind::AllQuad,
            lap,
            cross,
            0,
        ),
        (
            "all-quad, + shape (default)",
            MeshKind::AllQuad,
            lap,
            cross,
            shape,
        ),
    ];
    println!("| case | stage | [0,1)·d | [1,3)·d | ≥3·d | edges per band | ε_g | SJ min | valid |");
    println!("|---|---|---:|---:|---:|---:|---:|---:|---|");
    for path in std::env::args().skip(1) {
        let case = Case::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        for (label, kind, smoothing, cross_sweeps, shape_sweeps) in stages {
            let params = Params {
                mesh: Some(kind),
                smoothing_iterations: smoothing,
                cross_sweeps,
                shape_sweeps,
                ..Params::default()
            };
            let r = generate_unchecked(&case, &params, None, &Silent)
                .unwrap_or_else(|e| panic!("{path}: {e}"))
                .report;
            let counts: Vec<String> = r
                .alignment_bands
                .iter()
                .map(|b| b.edges.to_string())
                .collect();
            println!(
                "| {} | {label} | {} | {} | {} | {} | {:.4} | {:.3} | {} |",
                case.name,
                band(&r, 0),
                band(&r, 1),
                band(&r, 2),
                counts.join(" / "),
                r.eps_g,
                r.scaled_jacobian_min.unwrap_or(f64::NAN),
                if r.valid { "yes" } else { "NO" },
            );
        }
    }
}
