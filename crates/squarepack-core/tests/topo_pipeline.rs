//! Steps 5–7 on node sets shaped like a packing's output: triangulate, merge, split, and the
//! invariants after each step.

mod topo_common;

use std::f64::consts::PI;

use squarepack_core::min_corner_sine;
use squarepack_core::smooth_interior;
use squarepack_core::split_all_quad;
use squarepack_core::{is_mergeable_quad, merge_triangles, QuadDominant};
use squarepack_core::{triangulate, Triangulation};
use squarepack_core::{BoundaryPos, MergeMode, Mesh, Point};
use topo_common::*;

const MODES: [MergeMode; 2] = [MergeMode::Greedy, MergeMode::Matching];

fn expect(inp: &Input, area: Option<f64>) -> Expect<'_> {
    Expect {
        area,
        holes: inp.holes(),
        boundary: &inp.boundary,
    }
}

fn triangulated(inp: &Input) -> Triangulation {
    let tri = triangulate(&inp.points, &inp.loops).expect("triangulate");
    check_mesh_invariants(
        &inp.points,
        &[],
        &tri.triangles,
        Some(&tri.halfedges),
        &expect(inp, Some(inp.polygon_area())),
    );
    tri
}

/// Merge, check, and return the mesh with the fraction of triangles left.
fn merged(inp: &Input, tri: &Triangulation, angle: f64, mode: MergeMode) -> (QuadDominant, f64) {
    let qd = merge_triangles(&inp.points, tri, &|_| angle, mode);
    check_mesh_invariants(
        &inp.points,
        &qd.quads,
        &qd.triangles,
        None,
        &expect(inp, Some(inp.polygon_area())),
    );
    for q in &qd.quads {
        assert!(
            is_mergeable_quad(q.map(|v| inp.points[v as usize])),
            "quad {q:?}"
        );
    }
    assert_eq!(2 * qd.quads.len() + qd.triangles.len(), tri.triangles.len());
    let frac = qd.triangles.len() as f64 / (qd.quads.len() + qd.triangles.len()) as f64;
    (qd, frac)
}

fn split_checked(
    inp: &Input,
    qd: &QuadDominant,
    mid: &dyn Fn(BoundaryPos, BoundaryPos) -> (Point, BoundaryPos),
    area: Option<f64>,
) -> Mesh {
    let m = split_all_quad(&inp.points, &inp.boundary, qd, mid);
    assert!(m.triangles.is_empty());
    assert_eq!(m.quads.len(), 4 * qd.quads.len() + 3 * qd.triangles.len());
    assert_eq!(m.boundary.len(), m.points.len());
    let a = check_mesh_invariants(
        &m.points,
        &m.quads,
        &[],
        None,
        &Expect {
            area,
            holes: inp.holes(),
            boundary: &m.boundary,
        },
    );
    assert!(a > 0.0);
    m
}

#[test]
fn jittered_square_lattice_goes_through_all_three_steps() {
    let inp = square_lattice(30, 0.15, 1);
    let tri = triangulated(&inp);
    for mode in MODES {
        let (qd, frac) = merged(&inp, &tri, 0.0, mode);
        assert!(frac <= 0.10, "{mode:?}: {:.1}% triangles", 100.0 * frac);
        let mid = inp.square_midpoint();
        let m = split_checked(&inp, &qd, &mid, Some(1.0));
        for (p, b) in m.points.iter().zip(&m.boundary) {
            if let Some(b) = b {
                let q = square_perimeter(b.s);
                assert!((p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn exact_cocircular_lattice_does_not_fail() {
    // Every lattice cell has four cocircular corners: the Delaunay diagonal is arbitrary and
    // every pair is a perfect square.
    let inp = square_lattice(40, 0.0, 0);
    let tri = triangulated(&inp);
    assert_eq!(tri.triangles.len(), 2 * 40 * 40);
    for mode in MODES {
        let (qd, frac) = merged(&inp, &tri, 0.0, mode);
        assert!(frac <= 0.10, "{mode:?}: {:.1}% triangles", 100.0 * frac);
        split_checked(&inp, &qd, &inp.square_midpoint(), Some(1.0));
    }
}

#[test]
fn lattice_turned_30_degrees_merges_along_its_own_directions() {
    let inp = rotated_lattice(30, 30.0);
    let tri = triangulated(&inp);
    let angle = 30f64.to_radians();
    for mode in MODES {
        let (qd, frac) = merged(&inp, &tri, angle, mode);
        assert!(frac <= 0.10, "{mode:?}: {:.1}% triangles", 100.0 * frac);
        // Away from the boundary strip the quads are the lattice's squares: their sides follow
        // the 30° cross (λ = 1).
        let mut aligned = 0;
        for q in &qd.quads {
            let p = q.map(|v| inp.points[v as usize]);
            let inner = p.iter().all(|x| x.iter().all(|&c| c > 0.15 && c < 0.85));
            if inner {
                let e = [p[1][0] - p[0][0], p[1][1] - p[0][1]];
                let t = e[1].atan2(e[0]) - angle;
                let dev = (t.rem_euclid(PI / 2.0)).min(PI / 2.0 - t.rem_euclid(PI / 2.0));
                assert!(dev < 1e-9, "inner quad {q:?} off the cross by {dev}");
                aligned += 1;
            }
        }
        assert!(aligned > 100);
        split_checked(&inp, &qd, &inp.square_midpoint(), Some(1.0));
    }
}

#[test]
fn annulus_keeps_its_hole_and_puts_midpoints_on_the_circles() {
    let inp = annulus(0.05, 0.15, 7);
    let tri = triangulated(&inp);
    for t in &tri.triangles {
        let c = t.iter().fold([0.0, 0.0], |s, &v| {
            let p = inp.points[v as usize];
            [s[0] + p[0] / 3.0, s[1] + p[1] / 3.0]
        });
        assert!(
            c[0].hypot(c[1]) > ANNULUS_HOLE_R * 0.99,
            "triangle {t:?} in the hole"
        );
    }
    let true_area = PI * (ANNULUS_R.powi(2) - ANNULUS_HOLE_R.powi(2));
    let chord_area = inp.polygon_area();
    for mode in MODES {
        let (qd, frac) = merged(&inp, &tri, 0.0, mode);
        assert!(frac <= 0.10, "{mode:?}: {:.1}% triangles", 100.0 * frac);
        let mid = inp.circle_midpoint();
        let m = split_checked(&inp, &qd, &mid, None);
        let area = mesh_area(&m);
        assert!(
            (area - true_area).abs() < (chord_area - true_area).abs(),
            "split area {area} not closer to {true_area} than the chord polygon's {chord_area}"
        );
        for (p, b) in m.points.iter().zip(&m.boundary) {
            if let Some(b) = b {
                let r = inp.radii[b.loop_id as usize];
                assert!(
                    (p[0].hypot(p[1]) - r).abs() < 1e-12,
                    "node {p:?} off circle {r}"
                );
            }
        }
    }
}

fn mesh_area(m: &Mesh) -> f64 {
    m.quads
        .iter()
        .map(|q| {
            (0..4)
                .map(|j| {
                    let (a, b) = (m.points[q[j] as usize], m.points[q[(j + 1) % 4] as usize]);
                    0.5 * (a[0] * b[1] - a[1] * b[0])
                })
                .sum::<f64>()
        })
        .sum()
}

#[test]
fn matching_never_leaves_more_triangles_than_greedy() {
    for (name, inp) in [
        ("jittered", square_lattice(40, 0.3, 3)),
        ("rotated", rotated_lattice(40, 30.0)),
        ("annulus", annulus(0.04, 0.3, 5)),
    ] {
        let tri = triangulated(&inp);
        let (g, _) = merged(&inp, &tri, 0.0, MergeMode::Greedy);
        let (m, _) = merged(&inp, &tri, 0.0, MergeMode::Matching);
        assert!(m.triangles.len() <= g.triangles.len(), "{name}");
    }
}

#[test]
fn merge_does_not_depend_on_the_number_of_threads() {
    let inp = square_lattice(60, 0.3, 11);
    let tri = triangulated(&inp);
    let field = |p: Point| 0.3 * p[0] + 0.1 * p[1];
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let qd = merge_triangles(&inp.points, &tri, &field, MergeMode::Matching);
            let m = split_all_quad(&inp.points, &inp.boundary, &qd, &inp.square_midpoint());
            (qd.quads, qd.triangles, m.quads, m.points)
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn smoothing_keeps_the_mesh_valid_and_its_worst_element() {
    let inp = square_lattice(20, 0.3, 2);
    let tri = triangulated(&inp);
    let (qd, _) = merged(&inp, &tri, 0.0, MergeMode::Matching);
    let mut m = split_all_quad(&inp.points, &inp.boundary, &qd, &inp.square_midpoint());
    let worst = |m: &Mesh| {
        m.quads
            .iter()
            .map(|q| min_corner_sine(&q.map(|v| m.points[v as usize])))
            .fold(f64::INFINITY, f64::min)
    };
    let before = worst(&m);
    let boundary_before: Vec<Point> = (0..m.points.len())
        .filter(|&i| m.boundary[i].is_some())
        .map(|i| m.points[i])
        .collect();
    smooth_interior(&mut m, 5);
    assert!(worst(&m) >= before);
    let boundary_after: Vec<Point> = (0..m.points.len())
        .filter(|&i| m.boundary[i].is_some())
        .map(|i| m.points[i])
        .collect();
    assert_eq!(boundary_before, boundary_after);
    check_mesh_invariants(
        &m.points,
        &m.quads,
        &[],
        None,
        &Expect {
            area: Some(1.0),
            holes: 0,
            boundary: &m.boundary,
        },
    );
}
