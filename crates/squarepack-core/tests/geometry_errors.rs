//! Geometry errors name the place: the file the case came from, the loop, and for a loop that
//! crosses itself the point where it does.

use squarepack_core::{prepare, Case, Domain, DomainSpec, Error, LoopSpec, Params};
use std::path::PathBuf;

fn poly(pts: &[[f64; 2]]) -> LoopSpec {
    LoopSpec::Polygon(pts.to_vec())
}

fn build_err(outer: LoopSpec, holes: Vec<LoopSpec>) -> String {
    match Domain::build(&DomainSpec {
        outer,
        holes,
        corners: Default::default(),
    }) {
        Err(Error::Input(m)) => m,
        other => panic!("expected an input error, got {:?}", other.map(|_| ())),
    }
}

const SQUARE: [[f64; 2]; 4] = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];

/// A case document with these loops (JSON text for the outer loop and the holes).
fn case_text(outer: &str, holes: &[&str]) -> String {
    format!(
        r#"{{"format": "squarepack-case/1", "domain": {{"outer": {outer}, "holes": [{}]}},
            "size": 0.2, "direction": {{"angle": 0}}}}"#,
        holes.join(", ")
    )
}

fn prepare_err(case: &Case) -> String {
    match prepare(case, &Params::default()) {
        Err(Error::Input(m)) => m,
        Err(e) => panic!("expected an input error, got {e}"),
        Ok(_) => panic!("expected an input error, got a prepared case"),
    }
}

#[test]
fn a_bow_tie_crosses_itself_where_its_sides_cross() {
    // Symmetric: its signed area is exactly zero, yet what is wrong is the crossing.
    let m = build_err(
        poly(&[[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]]),
        vec![],
    );
    assert_eq!(m, "outer loop crosses itself at (1, 1)");
    // Lopsided, so it has an area: the same message, at its own crossing.
    let m = build_err(
        poly(&[[0.0, 0.0], [3.0, 1.0], [3.0, 0.0], [0.0, 1.0]]),
        vec![],
    );
    assert_eq!(m, "outer loop crosses itself at (1.5, 0.5)");
}

#[test]
fn a_figure_eight_svg_hole_crosses_itself_at_its_waist() {
    // Two lobes of opposite turn meeting at the origin: no net area.
    let fig8 = "M 2 2 C 3 3 4 3 4 2 C 4 1 3 1 2 2 C 1 3 0 3 0 2 C 0 1 1 1 2 2 Z";
    let m = build_err(poly(&SQUARE), vec![LoopSpec::Svg(fig8.into())]);
    assert_eq!(m, "hole 1 crosses itself at (2, 2)");
}

#[test]
fn a_flat_loop_that_does_not_cross_itself_has_zero_area() {
    let m = build_err(poly(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), vec![]);
    assert_eq!(m, "outer loop has zero area");
}

#[test]
fn a_spike_turns_back_on_itself_at_its_tip() {
    // Out to (2, 0) and back along the same line.
    let m = build_err(
        poly(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]),
        vec![],
    );
    assert_eq!(m, "outer loop turns back on itself at (2, 0)");
}

#[test]
fn errors_of_a_case_read_from_json_start_with_its_source() {
    let square = r#"{"polygon": [[0, 0], [4, 0], [4, 4], [0, 4]]}"#;
    let crossing = r#"{"circle": {"center": [4, 2], "radius": 0.5}}"#;
    let case = Case::from_json(&case_text(square, &[crossing]), "plate.json").unwrap();
    assert_eq!(
        prepare_err(&case),
        "plate.json: hole 1 crosses or touches the outer loop"
    );
    let bow = r#"{"polygon": [[0, 0], [2, 2], [2, 0], [0, 2]]}"#;
    let case = Case::from_json(&case_text(bow, &[]), "bow.json").unwrap();
    assert_eq!(
        prepare_err(&case),
        "bow.json: outer loop crosses itself at (1, 1)"
    );
}

#[test]
fn errors_of_a_case_read_from_a_file_start_with_its_path() {
    let dir =
        std::env::temp_dir().join(format!("squarepack-geometry-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path: PathBuf = dir.join("plate.json");
    let square = r#"{"polygon": [[0, 0], [4, 0], [4, 4], [0, 4]]}"#;
    let outside = r#"{"circle": {"center": [9, 9], "radius": 0.5}}"#;
    std::fs::write(&path, case_text(square, &[outside])).unwrap();
    let case = Case::from_file(&path).unwrap();
    let msg = prepare_err(&case);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(
        msg,
        format!("{}: hole 1 is not inside the outer loop", path.display())
    );
}

#[test]
fn field_errors_start_with_the_source_too() {
    let square = r#"{"polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]}"#;
    let text = case_text(square, &[]).replace(r#""size": 0.2"#, r#""size": {"expr": "x - 2"}"#);
    let case = Case::from_json(&text, "neg.json").unwrap();
    let msg = prepare_err(&case);
    assert!(msg.starts_with("neg.json: size"), "{msg}");
}

#[test]
fn a_case_without_a_source_keeps_the_bare_message() {
    let square = r#"{"polygon": [[0, 0], [4, 0], [4, 4], [0, 4]]}"#;
    let outside = r#"{"circle": {"center": [9, 9], "radius": 0.5}}"#;
    let mut case = Case::from_json(&case_text(square, &[outside]), "x.json").unwrap();
    case.source.clear();
    assert_eq!(prepare_err(&case), "hole 1 is not inside the outer loop");
}
