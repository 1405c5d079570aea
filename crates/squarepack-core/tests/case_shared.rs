//! Every benchmark case in cases/ reads, into the spec variants it was written with.

use squarepack_core::MeshKind;
use squarepack_core::{Case, DirectionSpec, LoopSpec, SizeSpec};
use std::path::PathBuf;

fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../cases")
}

fn read(name: &str) -> Case {
    let path = cases_dir().join(format!("{name}.json"));
    Case::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_shared_case_parses() {
    let mut n = 0;
    for entry in std::fs::read_dir(cases_dir()).expect("cases/ directory") {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let case = Case::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(
                case.name,
                path.file_stem().unwrap().to_str().unwrap(),
                "{}",
                path.display()
            );
            assert_eq!(case.mesh, MeshKind::AllQuad);
            n += 1;
        }
    }
    assert!(n >= 9, "expected the 9 benchmark cases, found {n}");
}

#[test]
fn graded_square_has_an_expression_size() {
    let c = read("graded_square");
    let SizeSpec::Expr(e) = &c.size else {
        panic!("size: {:?}", c.size)
    };
    assert_eq!(e.source(), "0.012 + 0.08*sqrt(x^2 + y^2)");
    assert!((e.eval(0.3, 0.4) - (0.012 + 0.08 * 0.5)).abs() < 1e-15);
    assert!(matches!(c.direction, DirectionSpec::Angle(a) if a == 0.0));
    assert_eq!(
        c.domain.outer,
        LoopSpec::Polygon(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    );
    assert!(c.domain.holes.is_empty());
}

#[test]
fn vortex_has_a_vector_expression_direction() {
    let c = read("vortex");
    let DirectionSpec::VectorExpr(ex, ey) = &c.direction else {
        panic!("direction: {:?}", c.direction)
    };
    assert_eq!((ex.eval(0.5, 2.0), ey.eval(0.5, 2.0)), (-2.0, 0.5));
    assert!(matches!(c.size, SizeSpec::Constant(d) if d == 0.05));
}

#[test]
fn lbracket_has_an_svg_outer_and_two_circle_holes() {
    let c = read("lbracket");
    assert!(matches!(&c.domain.outer, LoopSpec::Svg(s) if s.starts_with("M 0 0 L 2 0")));
    assert_eq!(
        c.domain.holes,
        vec![
            LoopSpec::Circle {
                center: [1.6, 0.3],
                radius: 0.12
            },
            LoopSpec::Circle {
                center: [0.3, 1.6],
                radius: 0.12
            },
        ]
    );
    assert!(matches!(c.direction, DirectionSpec::Boundary));
    assert!(c.description.starts_with("L-bracket"));
}

#[test]
fn the_other_cases() {
    let c = read("annulus");
    assert!(matches!(c.domain.outer, LoopSpec::Circle { radius, .. } if radius == 1.0));
    assert_eq!(c.domain.holes.len(), 1);

    let c = read("airfoil_channel");
    assert!(matches!(&c.domain.holes[..], [LoopSpec::Svg(_)]));
    let SizeSpec::Expr(e) = &c.size else {
        panic!("size: {:?}", c.size)
    };
    assert!((e.eval(0.5, 0.0) - 0.008).abs() < 1e-15);

    let c = read("partial_directions");
    let DirectionSpec::Samples(s) = &c.direction else {
        panic!("direction: {:?}", c.direction)
    };
    assert_eq!(
        s,
        &vec![([0.1, 0.5], 0.0), ([1.9, 0.2], 30.0), ([1.9, 0.8], 30.0)]
    );

    assert!(matches!(read("square_rot30").direction, DirectionSpec::Angle(a) if a == 30.0));
    assert!(matches!(read("plate_hole").size, SizeSpec::Constant(d) if d == 0.04));
    assert!(matches!(read("square_aligned").direction, DirectionSpec::Angle(a) if a == 0.0));
}

#[test]
fn from_json_defaults_the_name_to_case_and_from_file_names_the_file() {
    let text = r#"{"format": "squarepack-case/1",
        "domain": {"outer": {"circle": {"center": [0, 0], "radius": 1}}},
        "size": 0.1, "direction": "boundary", "mesh": "quad-dominant"}"#;
    let c = Case::from_json(text, "inline").unwrap();
    assert_eq!(c.name, "case");
    assert_eq!(c.description, "");
    assert_eq!(c.mesh, MeshKind::QuadDominant);

    let err = Case::from_file("/nonexistent/dir/thing.json").unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.starts_with("/nonexistent/dir/thing.json: cannot read"),
        "{msg}"
    );
}
