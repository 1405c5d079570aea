//! Not a timing: the greedy and the matching merge side by side on lattices shaped like a
//! packing's output — triangles left, ε_t of the quad-dominant mesh, and ε_t of the all-quad
//! mesh after the split. `cargo bench -p squarepack-core --bench merge_modes` prints the table.
//! (That matching never leaves more triangles than greedy is asserted in tests/topo_pipeline.)

#[path = "../tests/topo_common/mod.rs"]
mod topo_common;

use squarepack_core::merge_triangles;
use squarepack_core::split_all_quad;
use squarepack_core::triangulate;
use squarepack_core::{MergeMode, Point};
use topo_common::*;

type Field<'a> = &'a (dyn Fn(Point) -> f64 + Sync);

fn main() {
    let field_30 = |_: Point| 30f64.to_radians();
    let flat = |_: Point| 0.0;
    let cases: Vec<(&str, Input, Field)> = vec![
        ("square jitter 0.15", square_lattice(100, 0.15, 1), &flat),
        ("square jitter 0.30", square_lattice(100, 0.30, 2), &flat),
        ("square jitter 0.45", square_lattice(100, 0.45, 3), &flat),
        ("exact lattice", square_lattice(100, 0.0, 0), &flat),
        ("rotated 30°", rotated_lattice(100, 30.0), &field_30),
        ("hexagonal", hex_lattice(100), &flat),
        ("annulus jitter 0.15", annulus(0.02, 0.15, 4), &flat),
        ("annulus jitter 0.40", annulus(0.02, 0.40, 5), &flat),
    ];
    println!(
        "{:<20} {:>6} | {:>6} {:>6} {:>6} {:>6} | {:>6} {:>6} {:>6} {:>6}",
        "case", "tris", "G tris", "G %", "G ε_t", "G ε_t4", "M tris", "M %", "M ε_t", "M ε_t4"
    );
    println!("(ε_t of the quad-dominant mesh, ε_t4 of the all-quad mesh after the split)");
    for (name, inp, field) in &cases {
        let tri = triangulate(&inp.points, &inp.loops).unwrap();
        let mut row = format!("{name:<20} {:>6} |", tri.triangles.len());
        for mode in [MergeMode::Greedy, MergeMode::Matching] {
            let qd = merge_triangles(&inp.points, &tri, field, mode);
            let frac = qd.triangles.len() as f64 / (qd.quads.len() + qd.triangles.len()) as f64;
            let et = topological_irregularity(inp.points.len(), &qd.quads, &qd.triangles);
            let mid = |a, b| {
                if inp.radii.is_empty() {
                    inp.square_midpoint()(a, b)
                } else {
                    inp.circle_midpoint()(a, b)
                }
            };
            let m = split_all_quad(&inp.points, &inp.boundary, &qd, &mid);
            let et4 = topological_irregularity(m.points.len(), &m.quads, &[]);
            row += &format!(
                " {:>6} {:>5.2}% {:>6.3} {:>6.3} |",
                qd.triangles.len(),
                100.0 * frac,
                et,
                et4
            );
        }
        println!("{row}");
    }
}
