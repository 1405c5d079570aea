//! Anisotropic sizes (issue 18): rectangles of two spacings, from spacings along and across a
//! direction or from a metric tensor; their edges measured in the metric; bad metrics refused
//! with one clear message.

use squarepack_core::{generate, Case, Error, MeshKind, MeshResult, Params, Silent};

fn case(text: &str) -> Case {
    Case::from_json(text, "metric.json").expect("the case reads")
}

fn mesh(case: &Case, kind: MeshKind) -> MeshResult {
    let params = Params {
        mesh: Some(kind),
        ..Params::default()
    };
    generate(case, &params, &Silent).expect("a valid mesh")
}

const SQUARE: &str = r#"{"format": "squarepack-case/1", "name": "square",
 "domain": {"outer": {"polygon": [[0,0],[1,0],[1,1],[0,1]]}, "holes": []}, FIELDS}"#;

fn square(fields: &str) -> Case {
    case(&SQUARE.replace("FIELDS", fields))
}

/// The share in band, the mean aspect ratio and the element count of a valid mesh.
fn figures(r: &MeshResult) -> (f64, f64, usize) {
    let rep = &r.report;
    assert!(rep.valid, "{:?}", rep.problems);
    (
        rep.metric_in_band.expect("a metric case reports its band"),
        rep.aspect_ratio_mean.unwrap(),
        rep.quads + rep.triangles,
    )
}

#[test]
fn spacings_along_the_axes_give_rectangles_of_that_aspect() {
    // 0.04 along x, 0.01 across: 2500 rectangles of aspect 4.
    let c = square(r#""size": {"along": 0.04, "across": 0.01}, "direction": {"angle": 0}"#);
    for kind in [MeshKind::AllQuad, MeshKind::QuadDominant] {
        let r = mesh(&c, kind);
        let (band, aspect, n) = figures(&r);
        eprintln!("{kind:?}: {n} elements, {band:.3} in band, aspect {aspect:.2}");
        assert!(band >= 0.95, "{band}");
        assert!((3.5..=4.2).contains(&aspect), "{aspect}");
        assert!((2300..=2800).contains(&n), "{n}");
        assert!((0.9..=1.1).contains(&r.report.size_ratio_median));
    }
}

#[test]
fn a_metric_tensor_is_the_same_as_its_two_spacings() {
    // compose(0.04, 0.01, 30°): λ₁ = 625 along 30°, λ₂ = 10⁴ across.
    let (s, c) = 30f64.to_radians().sin_cos();
    let (l1, l2) = (625.0, 10_000.0);
    let m = [
        l1 * c * c + l2 * s * s,
        l1 * s * s + l2 * c * c,
        (l1 - l2) * s * c,
    ];
    let tensor = square(&format!(r#""metric": [{}, {}, {}]"#, m[0], m[1], m[2]));
    let spacings = square(r#""size": {"along": 0.04, "across": 0.01}, "direction": {"angle": 30}"#);
    let (a, b) = (
        mesh(&tensor, MeshKind::QuadDominant),
        mesh(&spacings, MeshKind::QuadDominant),
    );
    let (band_a, aspect_a, n_a) = figures(&a);
    let (band_b, aspect_b, n_b) = figures(&b);
    eprintln!("tensor {n_a} {band_a:.3} {aspect_a:.2}; spacings {n_b} {band_b:.3} {aspect_b:.2}");
    assert!(band_a >= 0.9 && band_b >= 0.9, "{band_a} {band_b}");
    assert!((n_a as f64 / n_b as f64 - 1.0).abs() < 0.03, "{n_a} {n_b}");
    assert!((band_a - band_b).abs() < 0.03);
}

#[test]
fn varying_spacings_and_a_turning_direction_stay_in_band() {
    let c = square(
        r#""size": {"along": 0.03, "across": {"expr": "0.006 + 0.015*y"}},
           "direction": {"vector_expr": ["cos(0.5236 + 0.698*x)", "sin(0.5236 + 0.698*x)"]}"#,
    );
    for (kind, floor) in [(MeshKind::QuadDominant, 0.9), (MeshKind::AllQuad, 0.88)] {
        let r = mesh(&c, kind);
        let (band, aspect, n) = figures(&r);
        eprintln!("{kind:?}: {n} elements, {band:.3} in band, aspect {aspect:.2}");
        assert!(band >= floor, "{kind:?}: {band}");
        assert!((1.8..=3.2).contains(&aspect), "{aspect}");
    }
}

#[test]
fn a_part_turned_and_far_from_the_origin_meshes_as_at_the_origin() {
    // The square turned by 30° about (1000, 2000), its rectangles along its sides.
    let (s, c) = 30f64.to_radians().sin_cos();
    let corner = |u: f64, v: f64| [1000.0 + c * u - s * v, 2000.0 + s * u + c * v];
    let pts: Vec<String> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
        .iter()
        .map(|&(u, v)| {
            let p = corner(u, v);
            format!("[{}, {}]", p[0], p[1])
        })
        .collect();
    let turned = case(&format!(
        r#"{{"format": "squarepack-case/1", "name": "turned",
            "domain": {{"outer": {{"polygon": [{}]}}, "holes": []}},
            "size": {{"along": 0.04, "across": 0.01}}, "direction": {{"angle": 30}}}}"#,
        pts.join(", ")
    ));
    let at_origin = square(r#""size": {"along": 0.04, "across": 0.01}, "direction": {"angle": 0}"#);
    let (a, b) = (
        mesh(&turned, MeshKind::AllQuad),
        mesh(&at_origin, MeshKind::AllQuad),
    );
    let (band_a, aspect_a, n_a) = figures(&a);
    let (band_b, _, n_b) = figures(&b);
    eprintln!("turned {n_a} {band_a:.3} {aspect_a:.2}; at the origin {n_b} {band_b:.3}");
    assert!(band_a >= 0.95, "{band_a}");
    assert!((3.5..=4.2).contains(&aspect_a), "{aspect_a}");
    assert!((n_a as f64 / n_b as f64 - 1.0).abs() < 0.03, "{n_a} {n_b}");
    assert!((a.report.area - 1.0).abs() < 1e-9);
}

fn refusal(text: &str) -> String {
    let c = match Case::from_json(text, "metric.json") {
        Err(Error::Input(m)) => return m,
        Err(e) => panic!("not an input error: {e}"),
        Ok(c) => c,
    };
    match generate(&c, &Params::default(), &Silent) {
        Err(Error::Input(m)) => m,
        Err(e) => panic!("not an input error: {e}"),
        Ok(_) => panic!("meshed a bad metric"),
    }
}

#[test]
fn bad_metrics_are_refused_with_one_line_naming_the_problem() {
    let bad = |fields: &str, want: &[&str]| {
        let m = refusal(&SQUARE.replace("FIELDS", fields));
        eprintln!("{m}");
        assert!(!m.contains('\n'), "{m}");
        for w in want {
            assert!(m.contains(w), "{m:?} lacks {w:?}");
        }
    };
    bad(
        r#""metric": [1, 1, 2]"#,
        &["metric.json", "metric", "positive definite"],
    );
    bad(
        r#""metric": ["100", "100", "200*x"]"#,
        &[
            "metric.json",
            "metric: not a positive definite tensor at (",
            "inside the domain",
        ],
    );
    bad(
        r#""size": {"along": {"expr": "0.02 - 0.04*x"}, "across": 0.01}, "direction": {"angle": 0}"#,
        &[
            "metric.json",
            "positive definite",
            "size.along is -",
            "must be finite and > 0",
        ],
    );
    bad(r#""metric": [1, 1]"#, &["metric", "three components"]);
    bad(
        r#""metric": [400, 400, 0], "size": 0.1"#,
        &["size", "'metric'"],
    );
    bad(
        r#""size": {"along": 0.04, "across": 0.01}, "direction": "boundary""#,
        &["direction", "along and across"],
    );
    bad(
        r#""size": {"along": 0.04, "acros": 0.01}, "direction": {"angle": 0}"#,
        &["acros", "across"],
    );
    bad(
        r#""metric": [400, 2500, 0], "boundary_layers": [{"loop": "outer", "first": 0.001, "growth": 1.2, "layers": 3}]"#,
        &["boundary_layers", "anisotropic"],
    );
    let m = refusal(
        r#"{"format": "squarepack-case/2", "name": "two",
            "curves": {"c": {"polyline": [[0,0],[1,0],[1,1],[0,1],[0,0]]}},
            "regions": [{"name": "r", "outer": ["c"]}],
            "metric": [400, 2500, 0]}"#,
    );
    assert!(m.contains("metric") && m.contains("one-face"), "{m}");
}
