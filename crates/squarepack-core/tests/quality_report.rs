//! The quality report on meshes whose measures are known by hand.

use squarepack_core::Point;
use squarepack_core::{quality_report as report, QualityReference as Reference, QualityReport};
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// A structured grid of `nx` × `ny` square cells of side `h`, counter-clockwise, turned by
/// `turn` radians about the origin.
fn grid(nx: usize, ny: usize, h: f64, turn: f64) -> (Vec<Point>, Vec<[u32; 4]>) {
    let (s, c) = turn.sin_cos();
    let mut points = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let (x, y) = (i as f64 * h, j as f64 * h);
            points.push([c * x - s * y, s * x + c * y]);
        }
    }
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut quads = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            quads.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (points, quads)
}

/// Distance to the boundary of the axis-aligned rectangle [x0, x1] × [y0, y1].
fn rect_distance(p: Point, x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
    let inside = p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1;
    if inside {
        (p[0] - x0).min(x1 - p[0]).min(p[1] - y0).min(y1 - p[1])
    } else {
        let dx = (x0 - p[0]).max(p[0] - x1).max(0.0);
        let dy = (y0 - p[1]).max(p[1] - y1).max(0.0);
        dx.hypot(dy)
    }
}

/// Report against a uniform cross at `angle`, uniform size `d`, and the rectangle
/// [0, w] × [0, hgt] turned by `turn` as the true domain.
#[allow(clippy::too_many_arguments)]
fn measure_rect(
    points: &[Point],
    quads: &[[u32; 4]],
    triangles: &[[u32; 3]],
    angle: f64,
    d: f64,
    (w, hgt, turn): (f64, f64, f64),
    holes: usize,
) -> QualityReport {
    let cross = move |_: Point| angle;
    let size = move |_: Point| d;
    let (s, c) = turn.sin_cos();
    let dist = move |p: Point| {
        let local = [c * p[0] + s * p[1], -s * p[0] + c * p[1]];
        rect_distance(local, 0.0, 0.0, w, hgt)
    };
    let reference = Reference {
        cross_angle: &cross,
        size: &size,
        metric: None,
        boundary_distance: &dist,
        boundary_distance_near: None,
        area: w * hgt,
        holes,
        scale: w.hypot(hgt),
    };
    report(points, quads, triangles, &reference)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn structured_grid_is_perfectly_regular() {
    let (p, q) = grid(10, 10, 0.1, 0.0);
    let r = measure_rect(&p, &q, &[], 0.0, 0.1, (1.0, 1.0, 0.0), 0);
    // With the README's D = 3 on the whole boundary only the four degree-2 corners count.
    assert!(close(r.eps_t, 4.0 / 121.0), "{}", r.eps_t);
    assert_eq!(r.eps_t_corners, 0.0);
    assert!(r.eps_g.abs() < 1e-12, "{}", r.eps_g);
    assert!(close(r.scaled_jacobian_min.unwrap(), 1.0));
    assert!(close(r.scaled_jacobian_mean.unwrap(), 1.0));
    assert_eq!(r.scaled_jacobian_below_half, Some(0.0));
    assert!(r.angle_deviation_max_deg.unwrap() < 1e-9);
    assert!(r.alignment_max_deg < 1e-9 && close(r.lambda, 1.0));
    assert_eq!((r.edges, r.boundary_edges, r.boundary_nodes), (220, 40, 40));
    assert_eq!((r.holes, r.components, r.unused_nodes), (0, 1, 0));
    assert!(close(r.area, 1.0) && r.area_error < 1e-12);
    assert!(!r.clockwise);
    assert_eq!(r.triangle_angle_min_deg, None);
    assert!(r.valid, "{:?}", r.problems);
    assert!(r.problems.is_empty());
}

#[test]
fn structured_annulus_grid_has_zero_eps_t() {
    // An O-grid has no corners: every boundary node has degree 3, every inner one 4.
    let (n_around, n_radial, r0, r1) = (48usize, 4usize, 1.0f64, 1.5f64);
    let mut points = Vec::new();
    for j in 0..=n_radial {
        let rho = r0 + (r1 - r0) * j as f64 / n_radial as f64;
        for i in 0..n_around {
            let t = 2.0 * PI * i as f64 / n_around as f64;
            points.push([rho * t.cos(), rho * t.sin()]);
        }
    }
    let id = |i: usize, j: usize| (j * n_around + i % n_around) as u32;
    let mut quads = Vec::new();
    for j in 0..n_radial {
        for i in 0..n_around {
            quads.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let polygon_area = |r: f64| 0.5 * n_around as f64 * r * r * (2.0 * PI / n_around as f64).sin();
    let cross = |p: Point| p[1].atan2(p[0]);
    let size = |_: Point| 0.1;
    let dist = |p: Point| {
        let rho = p[0].hypot(p[1]);
        (rho - r0).abs().min((rho - r1).abs())
    };
    let reference = Reference {
        cross_angle: &cross,
        size: &size,
        metric: None,
        boundary_distance: &dist,
        boundary_distance_near: None,
        area: polygon_area(r1) - polygon_area(r0),
        holes: 1,
        scale: 2.0 * r1,
    };
    let r = report(&points, &quads, &[], &reference);
    assert_eq!((r.eps_t, r.eps_t_corners), (0.0, 0.0));
    assert_eq!((r.holes, r.boundary_nodes), (1, 2 * n_around));
    // Radial edges follow the polar cross exactly; the ring chords are off by half a step.
    assert!(r.alignment_max_deg < 360.0 / n_around as f64 / 2.0 + 1e-9);
    assert!(r.valid, "{:?}", r.problems);
}

#[test]
fn one_by_two_rectangle_has_the_papers_eps_g() {
    let p = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]];
    let r = measure_rect(&p, &[[0, 1, 2, 3]], &[], 0.0, 1.0, (2.0, 1.0, 0.0), 0);
    let expected = FRAC_1_SQRT_2 - 1.0 / 5f64.sqrt();
    assert!(
        (r.eps_g - expected).abs() < 1e-12,
        "{} vs {expected}",
        r.eps_g
    );
    // All four nodes on the boundary with degree 2: |2 − 3| each.
    assert_eq!(r.eps_t, 1.0);
    assert!(r.valid, "{:?}", r.problems);
}

#[test]
fn turned_grid_is_misaligned_by_the_turn() {
    let turn = 10f64.to_radians();
    let (p, q) = grid(8, 8, 0.125, turn);
    let r = measure_rect(&p, &q, &[], 0.0, 0.125, (1.0, 1.0, turn), 0);
    for a in [
        r.alignment_mean_deg,
        r.alignment_p95_deg,
        r.alignment_max_deg,
    ] {
        assert!(close(a, 10.0), "{a}");
    }
    // Every distance band holds edges, all turned by the same 10°.
    for b in r.alignment_bands {
        assert!(b.edges > 0, "{b:?}");
        assert!(
            close(b.mean_deg.unwrap(), 10.0) && close(b.p95_deg.unwrap(), 10.0),
            "{b:?}"
        );
    }
    let counts: usize = r.alignment_bands.iter().map(|b| b.edges).sum();
    assert_eq!(counts, r.edges);
    assert!(close(r.lambda, 10f64.to_radians().cos()));
    assert!(r.valid, "{:?}", r.problems);
    // Against a cross turned with it (or by 90° more) it is aligned again.
    let r = measure_rect(&p, &q, &[], turn + PI / 2.0, 0.125, (1.0, 1.0, turn), 0);
    assert!(r.alignment_max_deg < 1e-9);
}

#[test]
fn uniform_grid_matches_its_size() {
    let (p, q) = grid(20, 5, 0.05, 0.0);
    let r = measure_rect(&p, &q, &[], 0.0, 0.05, (1.0, 0.25, 0.0), 0);
    for s in [r.size_ratio_median, r.size_ratio_p5, r.size_ratio_p95] {
        assert!(close(s, 1.0), "{s}");
    }
    assert_eq!(r.size_ratio_in_range, 1.0);
    let r = measure_rect(&p, &q, &[], 0.0, 0.025, (1.0, 0.25, 0.0), 0);
    assert!(close(r.size_ratio_median, 2.0));
    assert_eq!(r.size_ratio_in_range, 0.0);
}

#[test]
fn interior_nodes_are_degree_four_and_irregular_ones_count() {
    // Two triangles instead of one corner quad: the diagonal adds one degree at two nodes.
    let (p, mut q) = grid(3, 3, 1.0, 0.0);
    let corner = q.remove(0);
    let tris = [
        [corner[0], corner[1], corner[2]],
        [corner[0], corner[2], corner[3]],
    ];
    let r = measure_rect(&p, &q, &tris, 0.0, 1.0, (3.0, 3.0, 0.0), 0);
    // Corner (0, 0) now has degree 3 (= D), the other three corners 2, node (1, 1) degree 5.
    assert!(close(r.eps_t, 4.0 / 16.0), "{}", r.eps_t);
    // Against the corner-aware D: (0, 0) is one too many, (1, 1) one too many.
    assert!(close(r.eps_t_corners, 2.0 / 16.0), "{}", r.eps_t_corners);
    assert!(close(r.triangle_angle_min_deg.unwrap(), 45.0));
    assert!(close(r.triangle_angle_max_deg.unwrap(), 90.0));
    assert!(r.valid, "{:?}", r.problems);
}

#[test]
fn inverted_quad_is_detected() {
    // The middle node of a 2×2 grid pushed past the far corner folds the elements round it.
    let (mut p, q) = grid(2, 2, 1.0, 0.0);
    p[4] = [2.5, 2.5];
    let r = measure_rect(&p, &q, &[], 0.0, 1.0, (2.0, 2.0, 0.0), 0);
    assert!(r.inverted >= 1, "{r:?}");
    assert!(!r.valid);
    assert!(r.problems.iter().any(|s| s.contains("inverted")));
}

#[test]
fn clockwise_element_in_a_counter_clockwise_mesh_is_inverted_and_nonconforming() {
    let (p, mut q) = grid(3, 1, 1.0, 0.0);
    q[1].reverse();
    let r = measure_rect(&p, &q, &[], 0.0, 1.0, (3.0, 1.0, 0.0), 0);
    assert_eq!(r.inverted, 1);
    assert_eq!(r.nonconforming_edges, 2);
    assert!(!r.valid);
}

#[test]
fn clockwise_mesh_is_measured_in_its_own_orientation() {
    let (p, mut q) = grid(4, 4, 0.25, 0.0);
    q.iter_mut().for_each(|v| v.reverse());
    let r = measure_rect(&p, &q, &[], 0.0, 0.25, (1.0, 1.0, 0.0), 0);
    assert!(r.clockwise);
    assert_eq!((r.inverted, r.nonconforming_edges), (0, 0));
    assert!(close(r.scaled_jacobian_min.unwrap(), 1.0) && close(r.area, 1.0));
    assert!(r.valid, "{:?}", r.problems);
}

#[test]
fn nonconvex_quad_is_detected() {
    let (mut p, q) = grid(2, 2, 1.0, 0.0);
    p[4] = [1.9, 1.9];
    let r = measure_rect(&p, &q, &[], 0.0, 1.0, (2.0, 2.0, 0.0), 0);
    assert_eq!((r.nonconvex, r.inverted, r.degenerate), (1, 0, 0));
    assert!(close(r.area, 4.0));
    assert!(!r.valid);
    assert!(r.problems[0].starts_with("1 nonconvex quads, e.g. quad 3"));
}

#[test]
fn hanging_node_is_detected() {
    // A 2×2 quad beside two 1×1 quads: node (2, 1) sits on the big quad's right side.
    let p = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 2.0],
        [0.0, 2.0],
        [3.0, 0.0],
        [3.0, 1.0],
        [2.0, 1.0],
        [3.0, 2.0],
    ];
    let q = [[0, 1, 2, 3], [1, 4, 5, 6], [6, 5, 7, 2]];
    let r = measure_rect(&p, &q, &[], 0.0, 1.0, (3.0, 2.0, 0.0), 0);
    assert_eq!(r.hanging_nodes, 1);
    assert_eq!((r.holes, r.nonconforming_edges), (0, 0));
    assert!(!r.valid);
    assert!(r
        .problems
        .iter()
        .any(|s| s.contains("node 6 at (2.000000, 1.000000) on edge 1-2")));
}

#[test]
fn missing_element_is_a_hole() {
    let (p, mut q) = grid(3, 3, 1.0, 0.0);
    q.remove(4);
    let r = measure_rect(&p, &q, &[], 0.0, 1.0, (3.0, 3.0, 0.0), 0);
    assert_eq!(r.holes, 1);
    assert!(close(r.area_error, 1.0 / 9.0));
    assert!(!r.valid);
    assert!(r.problems.iter().any(|s| s.contains("1 holes")));

    // Against a domain that has that hole, the same mesh is valid.
    let cross = |_: Point| 0.0;
    let size = |_: Point| 1.0;
    let dist =
        |p: Point| rect_distance(p, 0.0, 0.0, 3.0, 3.0).min(rect_distance(p, 1.0, 1.0, 2.0, 2.0));
    let reference = Reference {
        cross_angle: &cross,
        size: &size,
        metric: None,
        boundary_distance: &dist,
        boundary_distance_near: None,
        area: 8.0,
        holes: 1,
        scale: 3.0,
    };
    let r = report(&p, &q, &[], &reference);
    assert!(r.valid, "{:?}", r.problems);
    // d = 1 and every edge midpoint within ½ of a boundary: only the first band has edges.
    assert_eq!(r.alignment_bands[0].edges, r.edges);
    for b in &r.alignment_bands[1..] {
        assert_eq!((b.edges, b.mean_deg, b.p95_deg), (0, None, None));
    }
}

#[test]
fn boundary_node_off_the_boundary_is_named() {
    let (mut p, q) = grid(2, 2, 1.0, 0.0);
    p[1][1] = -0.01;
    let r = measure_rect(&p, &q, &[], 0.0, 1.0, (2.0, 2.0, 0.0), 0);
    assert!(close(r.boundary_distance_max, 0.01));
    assert!(!r.valid);
    assert!(r.problems.iter().any(|s| s.starts_with("boundary node 1 ")));
}

#[test]
fn bad_indices_and_empty_meshes_are_reported_not_panicked() {
    let (p, mut q) = grid(1, 1, 1.0, 0.0);
    q[0][2] = 99;
    let r = measure_rect(&p, &q, &[], 0.0, 1.0, (1.0, 1.0, 0.0), 0);
    assert!(!r.valid && r.problems[0].contains("refers to node 99 of 4"));
    let r = measure_rect(&p, &[], &[], 0.0, 1.0, (1.0, 1.0, 0.0), 0);
    assert!(!r.valid && r.problems[0].contains("no elements"));
}

#[test]
fn unused_nodes_are_counted() {
    let (mut p, q) = grid(2, 2, 1.0, 0.0);
    p.push([5.0, 5.0]);
    let r = measure_rect(&p, &q, &[], 0.0, 1.0, (2.0, 2.0, 0.0), 0);
    assert_eq!(r.unused_nodes, 1);
    let (p, q) = grid(2, 2, 1.0, 0.0);
    let without = measure_rect(&p, &q, &[], 0.0, 1.0, (2.0, 2.0, 0.0), 0);
    assert_eq!(r.eps_t, without.eps_t);
    assert!(r.valid, "unused nodes alone do not make a mesh invalid");
}

#[test]
fn json_keys_are_the_field_names() {
    let (p, q) = grid(2, 2, 1.0, 0.0);
    let r = measure_rect(&p, &q, &[], 0.0, 1.0, (2.0, 2.0, 0.0), 0);
    let v = serde_json::to_value(&r).unwrap();
    for key in [
        "eps_t",
        "eps_g",
        "alignment_p95_deg",
        "size_ratio_in_range",
        "valid",
    ] {
        assert!(v.get(key).is_some(), "{key}");
    }
    assert!(v["triangle_angle_min_deg"].is_null());
}
