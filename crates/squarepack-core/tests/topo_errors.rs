//! Step 5 on bad input: always an error that names the place, never a panic.

mod topo_common;

use proptest::prelude::*;
use squarepack_core::triangulate;
use squarepack_core::{Error, Point};
use topo_common::*;

fn err(points: &[Point], loops: &[Vec<u32>]) -> String {
    match triangulate(points, loops) {
        Ok(_) => panic!("accepted bad input"),
        Err(e) => {
            assert!(matches!(e, Error::Mesh(_) | Error::Input(_)));
            e.to_string()
        }
    }
}

fn unit_square() -> (Vec<Point>, Vec<Vec<u32>>) {
    (
        vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        vec![vec![0, 1, 2, 3]],
    )
}

#[test]
fn crossing_constraints_name_the_loop_and_segment() {
    let inp = square_lattice(6, 0.1, 1);
    let mut loops = inp.loops.clone();
    // A hole whose square crosses the outer loop's bottom side.
    let n = inp.points.len() as u32;
    let mut points = inp.points.clone();
    points.extend([[0.45, -0.1], [0.55, -0.1], [0.55, 0.05], [0.45, 0.05]]);
    loops.push(vec![n, n + 1, n + 2, n + 3]);
    let e = err(&points, &loops);
    assert!(
        e.contains("loop") && e.contains("segment") && e.contains("crosses"),
        "{e}"
    );
}

#[test]
fn self_crossing_outer_loop() {
    let (p, _) = unit_square();
    let e = err(&p, &[vec![0, 2, 1, 3]]);
    assert!(e.contains("loop 0") && e.contains("segment"), "{e}");
}

#[test]
fn duplicate_points_name_both_nodes() {
    let (mut p, l) = unit_square();
    p.push([0.5, 0.5]);
    p.push([0.5, 0.5]);
    let e = err(&p, &l);
    assert!(e.contains("nodes 4 and 5 coincide"), "{e}");
}

#[test]
fn point_outside_the_boundary_is_named() {
    let (mut p, l) = unit_square();
    p.push([0.5, 0.5]);
    p.push([1.5, 0.5]);
    let e = err(&p, &l);
    assert!(e.contains("node 5") && e.contains("outside"), "{e}");
}

#[test]
fn point_in_a_hole_is_named() {
    let inp = annulus(0.1, 0.0, 0);
    let mut p = inp.points.clone();
    p.push([0.05, 0.02]);
    let e = err(&p, &inp.loops);
    assert!(e.contains(&format!("node {}", p.len() - 1)), "{e}");
}

#[test]
fn node_on_a_boundary_segment_splits_it() {
    let (mut p, l) = unit_square();
    p.push([1.0, 0.5]);
    let e = err(&p, &l);
    assert!(
        e.contains("loop 0 (outer), segment 1") && e.contains("split"),
        "{e}"
    );
}

#[test]
fn malformed_loops_and_coordinates() {
    let (p, _) = unit_square();
    assert!(err(&p, &[]).contains("no boundary loop"));
    assert!(err(&p, &[vec![0, 1]]).contains("at least 3"));
    assert!(err(&p, &[vec![0, 1, 9]]).contains("node 9 does not exist"));
    assert!(err(&p, &[vec![0, 1, 2, 1]]).contains("already on"));
    assert!(err(&p, &[vec![0, 1, 2, 3], vec![0, 1, 2]]).contains("already on"));
    let mut q = p.clone();
    q[2] = [f64::NAN, 1.0];
    assert!(err(&q, &[vec![0, 1, 2, 3]]).contains("node 2"));
    q[2] = [1e-300, 1.0];
    assert!(err(&q, &[vec![0, 1, 2, 3]]).contains("node 2"));
}

#[test]
fn all_nodes_collinear() {
    let p = vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
    err(&p, &[vec![0, 1, 2]]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// Random loops over random (often coincident, grid-snapped) points: any answer but a panic.
    #[test]
    fn random_input_never_panics(
        pts in proptest::collection::vec((0i32..6, 0i32..6), 3..30),
        loop_len in 3usize..10,
        hole_len in 0usize..6,
    ) {
        let points: Vec<Point> = pts.iter().map(|&(x, y)| [x as f64 * 0.2, y as f64 * 0.2]).collect();
        let n = points.len();
        let mut loops = vec![(0..loop_len.min(n) as u32).collect::<Vec<_>>()];
        if hole_len >= 3 && loop_len + hole_len <= n {
            loops.push((loop_len as u32..(loop_len + hole_len) as u32).collect());
        }
        if let Ok(t) = triangulate(&points, &loops) {
            prop_assert_eq!(t.halfedges.len(), 3 * t.triangles.len());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    /// Distinct points, so spade really runs: random loop orders cross themselves, random
    /// interior points fall outside. Success must come with a full, consistent mesh.
    #[test]
    fn random_polygons_never_panic(
        pts in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0), 4..40),
        loop_len in 3usize..12,
    ) {
        let points: Vec<Point> = pts.iter().map(|&(x, y)| [x, y]).collect();
        let loops = vec![(0..loop_len.min(points.len()) as u32).collect::<Vec<_>>()];
        if let Ok(t) = triangulate(&points, &loops) {
            let boundary: Vec<_> = (0..points.len())
                .map(|i| (i < loops[0].len()).then_some(squarepack_core::BoundaryPos { loop_id: 0, s: i as f64 }))
                .collect();
            check_mesh_invariants(&points, &[], &t.triangles, Some(&t.halfedges),
                &Expect { area: None, holes: 0, boundary: &boundary });
        }
    }
}
