//! The report at 10^6 elements: valid, and the same bits each run and on any number of threads
//! (its speed: benches/quality.rs).

use squarepack_core::Point;
use squarepack_core::{quality_report as report, QualityReference as Reference};

/// A jittered n × n grid on the unit square: interior nodes moved by up to `jitter` cells in
/// each direction with a fixed-seed LCG, so the mesh stays valid but every measure is non-trivial.
fn jittered_grid(n: usize, jitter: f64) -> (Vec<Point>, Vec<[u32; 4]>) {
    let h = 1.0 / n as f64;
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut rand = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut points = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            let inner = i > 0 && i < n && j > 0 && j < n;
            let (dx, dy) = if inner {
                (rand() * jitter * h, rand() * jitter * h)
            } else {
                (0.0, 0.0)
            };
            points.push([i as f64 * h + dx, j as f64 * h + dy]);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let quads = (0..n)
        .flat_map(|j| (0..n).map(move |i| [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]))
        .collect();
    (points, quads)
}

fn square_distance(p: Point) -> f64 {
    p[0].min(1.0 - p[0]).min(p[1]).min(1.0 - p[1]).abs()
}

#[test]
fn jittered_grid_is_valid_and_irregular() {
    let n = 50;
    let (p, q) = jittered_grid(n, 0.2);
    let cross = |_: Point| 0.0;
    let size = move |_: Point| 1.0 / n as f64;
    let reference = Reference {
        cross_angle: &cross,
        size: &size,
        metric: None,
        boundary_distance: &square_distance,
        boundary_distance_near: None,
        area: 1.0,
        holes: 0,
        scale: 2f64.sqrt(),
    };
    let r = report(&p, &q, &[], &reference);
    assert!(r.valid, "{:?}", r.problems);
    assert_eq!(r.eps_t_corners, 0.0);
    assert!(r.eps_g > 0.01 && r.eps_g < 0.3, "{}", r.eps_g);
    assert!(r.alignment_mean_deg > 1.0 && r.alignment_bands[2].mean_deg.unwrap() > 1.0);
    assert!(r.size_ratio_p5 < 1.0 && r.size_ratio_p95 > 1.0);
    assert!(r.scaled_jacobian_min.unwrap() > 0.0 && r.scaled_jacobian_min.unwrap() < 1.0);
}

#[test]
fn million_quads_report_the_same_bits_on_any_thread_count() {
    let n = 1000;
    let (p, q) = jittered_grid(n, 0.2);
    let cross = |p: Point| 0.3 * p[0];
    let size = move |p: Point| (1.0 + 0.1 * p[1]) / n as f64;
    let reference = Reference {
        cross_angle: &cross,
        size: &size,
        metric: None,
        boundary_distance: &square_distance,
        boundary_distance_near: None,
        area: 1.0,
        holes: 0,
        scale: 2f64.sqrt(),
    };
    let a = report(&p, &q, &[], &reference);
    assert!(a.valid, "{:?}", a.problems);
    let b = report(&p, &q, &[], &reference);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    // One thread must give the same bits as many.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let c = pool.install(|| report(&p, &q, &[], &reference));
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&c).unwrap()
    );
}
