//! Issue 3's acceptance: how square the packings of the benchmark cases are.
//!
//! "Interior" nodes are face nodes at least two spacings from the boundary: the first face row
//! is where a turned lattice meets the axis-aligned boundary cells, and there the misfit is
//! inherent (method README, "where defects are inherent").

use squarepack_core::Silent;
use squarepack_core::{lattice_stats, LatticeStats};
use squarepack_core::{pack, Packing, PackingStats};
use squarepack_core::{prepare, Prepared};
use squarepack_core::{Case, Params};
use std::path::PathBuf;

const INTERIOR_MARGIN: f64 = 2.0;

/// The benchmark case `name` from the repository's `cases/`.
fn benchmark_case(name: &str) -> Case {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../cases/{name}.json"));
    Case::from_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The packing the pipeline makes of `case` (its fields as `prepare` builds them), how square
/// it is beyond `margin` spacings from the boundary, and what the dynamics did.
fn packed_with_stats(case: &Case, margin: f64) -> (Packing, LatticeStats, PackingStats) {
    let params = Params::default();
    let Prepared {
        domain,
        fields,
        kind,
    } = prepare(case, &params).unwrap();
    let (packing, dynamics) = pack(
        &domain,
        &fields,
        kind.spacing_factor(),
        &params.packing,
        params.seed,
        None,
        &Silent,
    )
    .unwrap();
    let dist = |p| domain.distance_to_boundary(p);
    let angle = |p| fields.angle_at(p);
    let stats = lattice_stats(&packing, &dist, &angle, margin);
    (packing, stats, dynamics)
}

/// [`packed_with_stats`] without the dynamics' statistics.
fn packed(case: &Case, margin: f64) -> (Packing, LatticeStats) {
    let (packing, stats, _) = packed_with_stats(case, margin);
    (packing, stats)
}

/// At least 95% of interior nodes with four neighbours at s(1 ± 0.1) within 5° of the cross.
fn assert_square_lattice(name: &str, max_mean_deviation_deg: f64) {
    let case = benchmark_case(name);
    let (_, s) = packed(&case, INTERIOR_MARGIN);
    assert!(s.judged > 20, "{s:?}");
    assert!(
        s.regular_share >= 0.95,
        "{name}: regular share {:.3}",
        s.regular_share
    );
    assert!(
        s.mean_deviation_deg < max_mean_deviation_deg,
        "{name}: deviation {:.2}°",
        s.mean_deviation_deg
    );
}

#[test]
fn square_aligned_packs_a_square_lattice() {
    assert_square_lattice("square_aligned", 1.0);
}

#[test]
fn square_rot30_packs_a_lattice_turned_by_30_degrees() {
    assert_square_lattice("square_rot30", 2.0);
}

#[test]
fn graded_square_spacing_follows_the_size_field() {
    let case = benchmark_case("graded_square");
    // Every face node is judged here: the grading is what is tested, not the lattice.
    let (_, s) = packed(&case, 0.0);
    let within = s
        .nearest_ratio
        .iter()
        .filter(|&&r| (0.8..=1.25).contains(&r))
        .count();
    let share = within as f64 / s.nearest_ratio.len() as f64;
    assert!(
        share >= 0.9,
        "nearest-neighbour ratio in [0.8, 1.25] for {share:.3} of nodes"
    );
}

#[test]
fn vortex_neighbours_follow_the_circles() {
    let case = benchmark_case("vortex");
    let (_, s) = packed(&case, INTERIOR_MARGIN);
    // Compared with the cross at each pair's midpoint, where a ring's chord is tangent to it.
    assert!(
        s.mean_deviation_deg < 5.0,
        "deviation {:.2}°",
        s.mean_deviation_deg
    );
}

#[test]
fn the_packing_does_not_depend_on_the_number_of_threads() {
    let case = benchmark_case("plate_hole");
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| packed(&case, 2.0).0)
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.points.len(), b.points.len());
    assert!(a
        .points
        .iter()
        .zip(&b.points)
        .all(|(p, q)| p[0].to_bits() == q[0].to_bits() && p[1].to_bits() == q[1].to_bits()));
}

/// Cells at rest sleep (their force is not computed while nothing near them moves), and the
/// packing is as square as ever: on a turned square of 4·10⁴ cells, where the lattice inside
/// is at rest from the start and only the rows along the boundary settle, the dynamics compute
/// under half of iterations × cells (36% measured; at 10⁴ cells, where the boundary rows are a
/// larger share, 72%).
#[test]
fn cells_at_rest_sleep_and_the_lattice_stays_square() {
    let case = Case::from_json(
        r#"{"format": "squarepack-case/1",
            "domain": {"outer": {"polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]}},
            "size": 0.0025, "direction": {"angle": 15}}"#,
        "turned square",
    )
    .unwrap();
    let (_, s, stats) = packed_with_stats(&case, INTERIOR_MARGIN);
    assert!(stats.final_cells > 39000, "{} cells", stats.final_cells);
    let every = stats.iterations * stats.final_cells;
    assert!(
        stats.cell_steps > 0 && 2 * stats.cell_steps < every,
        "{} cell steps of {every}",
        stats.cell_steps
    );
    assert_lattice_at_least(&s, 0.98, 1.0);
}

/// The plate with a hole at 2.2·10⁴ cells (9·10⁴ all-quad elements): large enough to be packed
/// from coarser packings.
fn large_plate() -> Case {
    let mut case = benchmark_case("plate_hole");
    case.size = squarepack_core::SizeSpec::Constant(0.0045);
    case
}

/// A large face in a turning field is packed from coarser packings (`packing/levels.rs`): the
/// plate with a hole, its cross from the boundary, at 2.2·10⁴ cells (9·10⁴ all-quad
/// elements). From scratch its dynamics stagnate after 267 iterations, population control
/// adding 632 cells; refined from two coarser levels they converge in 27, and the lattice is
/// as square (regular share 0.939 and deviation 0.80° beyond two spacings; from scratch 0.932
/// and 0.76°) with as many cells (21 961; from scratch 21 614).
#[test]
fn a_large_face_in_a_turning_field_is_packed_from_coarser_levels() {
    let (_, s, stats) = packed_with_stats(&large_plate(), INTERIOR_MARGIN);
    assert!(
        stats.coarse_levels >= 1,
        "{} coarse levels",
        stats.coarse_levels
    );
    assert!(
        stats.converged && stats.iterations < 100,
        "{} iterations",
        stats.iterations
    );
    assert!(
        (21_300..=22_300).contains(&stats.final_cells),
        "{} cells",
        stats.final_cells
    );
    assert_lattice_at_least(&s, 0.92, 1.0);
}

/// At least `share` of the judged nodes regular, and their mean deviation from the cross
/// under `deviation_deg`.
fn assert_lattice_at_least(s: &LatticeStats, share: f64, deviation_deg: f64) {
    assert!(
        s.regular_share >= share,
        "regular share {:.3}",
        s.regular_share
    );
    assert!(
        s.mean_deviation_deg < deviation_deg,
        "deviation {:.2}°",
        s.mean_deviation_deg
    );
}

/// The mesh made from a packing refined from coarser levels is as good as from scratch: the
/// plate of the test above, all-quad, valid (conforming, no inverted or degenerate element,
/// the domain's area), with ε_g 0.014 and the smallest scaled Jacobian 0.70 (from scratch
/// 0.015 and 0.71).
#[test]
fn a_mesh_from_coarser_levels_is_valid_and_as_good() {
    let r = squarepack_core::generate(&large_plate(), &Params::default(), &Silent).unwrap();
    assert!(r.packing_stats.coarse_levels >= 1);
    assert!(r.report.valid, "{:?}", r.report.problems);
    assert!(
        r.report.area_error.abs() < 1e-3,
        "area error {}",
        r.report.area_error
    );
    assert!(r.mesh.triangles.is_empty());
    assert!(
        (88_000..=91_000).contains(&r.mesh.quads.len()),
        "{} quads",
        r.mesh.quads.len()
    );
    assert!(r.report.eps_g < 0.017, "ε_g {}", r.report.eps_g);
    let sj = r.report.scaled_jacobian_min.unwrap();
    assert!(sj > 0.6, "scaled Jacobian {sj}");
}
