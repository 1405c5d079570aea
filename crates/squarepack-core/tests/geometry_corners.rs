//! Corners by angle: which polygon vertices, SVG joins and polyline vertices are corners under
//! the case's `"corners"` (a feature angle, default 30°, or `"all"`), and how bad values are
//! refused.

use squarepack_core::{is_corner, Case, CornerRule, Domain, Regions, CORNER_ANGLE};

/// A box whose top side has vertices turning by 45°, 35° and 10°.
const MIXED: &str = "[[0, 0], [4, 0], [4, 2], [3, 3], [2, 3.176327], [0, 3.176327]]";

fn case(domain_extra: &str, outer: &str) -> String {
    format!(
        r#"{{"format": "squarepack-case/1", "domain": {{"outer": {outer}{domain_extra}}},
            "size": 0.1, "direction": "boundary"}}"#
    )
}

fn corner_flags(json: &str) -> Vec<bool> {
    let case = Case::from_json(json, "t.json").unwrap();
    // Built as given (no local frame): the flags are in the input's order.
    Domain::build(&case.domain).unwrap().loops[0].corner.clone()
}

fn turns(pts: &[[f64; 2]]) -> Vec<f64> {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let (a, b, c) = (pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]);
            let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
            (u[0] * v[1] - u[1] * v[0])
                .atan2(u[0] * v[0] + u[1] * v[1])
                .abs()
                .to_degrees()
        })
        .collect()
}

#[test]
fn the_mixed_polygon_turns_as_described() {
    let pts: Vec<[f64; 2]> = serde_json::from_str(MIXED).unwrap();
    let t = turns(&pts);
    let expected = [90.0, 90.0, 45.0, 35.0, 10.0, 90.0];
    assert!(
        t.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-4),
        "{t:?}"
    );
}

#[test]
fn polygon_corners_at_the_default_feature_angle_and_all() {
    let polygon = format!(r#"{{"polygon": {MIXED}}}"#);
    let pts: Vec<[f64; 2]> = serde_json::from_str(MIXED).unwrap();
    let t = turns(&pts);
    let by = |deg: f64| t.iter().map(|&x| x > deg).collect::<Vec<_>>();
    assert_eq!(corner_flags(&case("", &polygon)), by(30.0));
    assert_eq!(
        corner_flags(&case("", &polygon)),
        vec![true, true, true, true, false, true]
    );
    assert_eq!(
        corner_flags(&case(r#", "corners": 40"#, &polygon)),
        vec![true, true, true, false, false, true]
    );
    assert_eq!(
        corner_flags(&case(r#", "corners": 50"#, &polygon)),
        by(50.0)
    );
    assert_eq!(corner_flags(&case(r#", "corners": 5"#, &polygon)), by(5.0));
    assert_eq!(
        corner_flags(&case(r#", "corners": "all""#, &polygon)),
        vec![true; 6]
    );
}

#[test]
fn a_collinear_vertex_is_a_corner_only_when_all_are() {
    let polygon = r#"{"polygon": [[0, 0], [1, 0], [2, 0], [2, 1], [0, 1]]}"#;
    assert_eq!(
        corner_flags(&case("", polygon)),
        vec![true, false, true, true, true]
    );
    assert_eq!(
        corner_flags(&case(r#", "corners": "all""#, polygon)),
        vec![true; 5]
    );
}

#[test]
fn svg_lines_have_the_corners_of_the_same_polygon() {
    let svg = r#"{"svg": "M 0 0 L 4 0 L 4 2 L 3 3 L 2 3.176327 L 0 3.176327 Z"}"#;
    let polygon = format!(r#"{{"polygon": {MIXED}}}"#);
    for extra in ["", r#", "corners": 50"#, r#", "corners": 5"#] {
        assert_eq!(
            corner_flags(&case(extra, svg)),
            corner_flags(&case(extra, &polygon)),
            "{extra}"
        );
    }
}

#[test]
fn smooth_bezier_joins_stay_smooth_under_every_rule() {
    // Two cubics meeting tangentially at (2, 1) and (0, 1): a rounded slot, kinks at the
    // straight sides' ends of 0°, so only the rule's round-off floor matters.
    let svg = r#"{"svg": "M 0 0 L 2 0 C 2.6667 0 2.6667 1 2 1 L 0 1 C -0.6667 1 -0.6667 0 0 0 Z"}"#;
    for extra in ["", r#", "corners": 0.1"#, r#", "corners": "all""#] {
        assert_eq!(corner_flags(&case(extra, svg)), vec![false; 4], "{extra}");
    }
}

#[test]
fn is_corner_is_the_one_rule() {
    let deg = |d: f64| d.to_radians();
    let default = CornerRule::default();
    assert!(!is_corner(deg(29.9), default, true) && is_corner(deg(30.1), default, true));
    assert!(!is_corner(deg(29.9), default, false) && is_corner(deg(30.1), default, false));
    assert!(is_corner(0.0, CornerRule::All, true));
    assert!(!is_corner(0.5 * CORNER_ANGLE, CornerRule::All, false));
    assert!(is_corner(2.0 * CORNER_ANGLE, CornerRule::All, false));
    // Below the round-off floor nothing drawn is a corner, whatever the feature angle.
    let fine = CornerRule::FeatureAngle(0.01);
    assert!(!is_corner(0.5 * CORNER_ANGLE, fine, true));
}

fn error_of(json: &str) -> String {
    match Case::from_json(json, "t.json") {
        Ok(_) => panic!("accepted: {json}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_corners_are_refused_naming_the_key() {
    let polygon = r#"{"polygon": [[0, 0], [1, 0], [1, 1]]}"#;
    for bad in [
        "0",
        "180",
        "-5",
        "200",
        "1e300",
        "\"sharp\"",
        "\"ALL\"",
        "true",
        "null",
        "[30]",
        "{}",
    ] {
        let msg = error_of(&case(&format!(r#", "corners": {bad}"#), polygon));
        assert!(
            msg.starts_with("t.json: domain.corners: \"corners\" must be a feature angle"),
            "{bad}: {msg}"
        );
        assert!(msg.contains("(0, 180)") && msg.contains("\"all\""), "{msg}");
    }
}

const TWO_PLIES: &str = r#"
    "curves": {
        "bottom": {"polyline": [[0, 0], [2, 0], [4, 0.1]]},
        "right_1": {"polyline": [[4, 0.1], [4, 0.5]]},
        "ply": {"polyline": [[4, 0.5], [2, 0.5], [0, 0.5]]},
        "left_1": {"polyline": [[0, 0.5], [0, 0]]},
        "right_2": {"polyline": [[4, 0.5], [4, 1]]},
        "top": {"polyline": [[4, 1], [0, 1]]},
        "left_2": {"polyline": [[0, 1], [0, 0.5]]}
    },
    "regions": [
        {"name": "a", "outer": ["bottom", "right_1", "ply", "left_1"]},
        {"name": "b", "outer": ["-ply", "right_2", "top", "left_2"]}
    ],
    "size": 0.1, "direction": "boundary""#;

fn curve_corners(extra: &str, curve: &str) -> Vec<bool> {
    let json = format!(r#"{{"format": "squarepack-case/2", {extra}{TWO_PLIES}}}"#);
    let case = Case::from_json(&json, "t.json").unwrap();
    let regions = Regions::build(case.regions.as_ref().unwrap(), &case.domain).unwrap();
    let c = regions.curves.iter().find(|c| c.name == curve).unwrap();
    c.path.corner.clone()
}

#[test]
fn polyline_vertices_of_named_curves_follow_the_rule() {
    // "bottom" turns by 2.9° at (2, 0), "ply" not at all at (2, 0.5): both smooth by default,
    // both corners (nodes) with "all"; a curve's ends are corners either way.
    assert_eq!(curve_corners("", "bottom"), vec![true, false]);
    assert_eq!(curve_corners("", "ply"), vec![true, false]);
    assert_eq!(
        curve_corners(r#""corners": "all", "#, "bottom"),
        vec![true, true]
    );
    assert_eq!(
        curve_corners(r#""corners": "all", "#, "ply"),
        vec![true, true]
    );
    assert_eq!(
        curve_corners(r#""corners": 2, "#, "bottom"),
        vec![true, true]
    );
}

#[test]
fn bad_corners_of_format_2_are_refused_naming_the_key() {
    for bad in ["0", "-1", "\"none\""] {
        let json = format!(r#"{{"format": "squarepack-case/2", "corners": {bad}, {TWO_PLIES}}}"#);
        let msg = error_of(&json);
        assert!(
            msg.starts_with("t.json: corners: \"corners\" must be a feature angle"),
            "{bad}: {msg}"
        );
    }
}

/// A 64-gon on the unit circle (every vertex turns by 5.625°, none a corner by default).
fn polygon_circle(extra: &str) -> Domain {
    let pts: Vec<[f64; 2]> = (0..64)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 64.0;
            [a.cos(), a.sin()]
        })
        .collect();
    let json = case(
        extra,
        &format!(r#"{{"polygon": {}}}"#, serde_json::to_string(&pts).unwrap()),
    );
    Domain::build(&Case::from_json(&json, "t.json").unwrap().domain).unwrap()
}

/// Angle (degrees) between `t` and the circle's tangent at arc length `s` of the 64-gon.
fn off_circle_tangent(lp: &squarepack_core::Loop, s: f64, t: [f64; 2]) -> f64 {
    let p = lp.point_at(s);
    let exact = [-p[1], p[0]];
    let c = (t[0] * exact[0] + t[1] * exact[1]) / (t[0].hypot(t[1]) * exact[0].hypot(exact[1]));
    c.clamp(-1.0, 1.0).acos().to_degrees()
}

#[test]
fn a_sampled_outline_gives_the_direction_field_its_smoothed_tangent() {
    let domain = polygon_circle("");
    let lp = &domain.loops[0];
    let side = lp.length() / 64.0;
    for s in [0.0, 0.25 * side, 5.0 * side, 5.4 * side] {
        // The side's own tangent is up to half the vertex turn (2.8°) off the circle's; over a
        // window of two sides the chord is within a fraction of a degree.
        let side_off = off_circle_tangent(lp, s, lp.tangent_at(s));
        let smoothed = lp
            .smoothed_tangent(s, 2.0 * side)
            .expect("kinked smooth joins nearby");
        let off = off_circle_tangent(lp, s, smoothed);
        assert!(
            off < 0.5 && off <= side_off + 1e-9,
            "s {s}: {off}° smoothed, {side_off}° the side"
        );
    }
    // With every vertex a corner, and on a circle, the exact tangent stands (None).
    let corners = polygon_circle(r#", "corners": "all""#);
    assert_eq!(
        corners.loops[0].smoothed_tangent(0.3 * side, 2.0 * side),
        None
    );
    let circle = Domain::build(
        &Case::from_json(
            &case("", r#"{"circle": {"center": [0, 0], "radius": 1}}"#),
            "t.json",
        )
        .unwrap()
        .domain,
    )
    .unwrap();
    assert_eq!(circle.loops[0].smoothed_tangent(0.3, 0.2), None);
}
