//! One test per class of bad input: the message must start with the source, name the JSON
//! path and say what is wrong.

use proptest::prelude::*;
use serde_json::{json, Value};
use squarepack_core::Error;
use squarepack_core::{Case, DirectionSpec, SizeSpec};

const SRC: &str = "cases/x.json";

fn base() -> Value {
    json!({
        "format": "squarepack-case/1",
        "name": "t",
        "domain": {
            "outer": {"polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]},
            "holes": [{"circle": {"center": [0.5, 0.5], "radius": 0.1}}]
        },
        "size": 0.1,
        "direction": "boundary"
    })
}

/// `base()` with the value at the JSON pointer `ptr` replaced (or removed when `v` is None).
fn with(ptr: &str, v: Option<Value>) -> String {
    let mut doc = base();
    let (parent, key) = ptr.rsplit_once('/').unwrap();
    let target = doc.pointer_mut(parent).unwrap();
    match (target, v) {
        (Value::Object(m), Some(v)) => {
            m.insert(key.to_string(), v);
        }
        (Value::Object(m), None) => {
            m.remove(key);
        }
        (Value::Array(a), Some(v)) => a[key.parse::<usize>().unwrap()] = v,
        _ => panic!("bad pointer {ptr}"),
    }
    doc.to_string()
}

#[track_caller]
fn refused(text: &str, needles: &[&str]) -> String {
    let msg = match Case::from_json(text, SRC) {
        Ok(c) => panic!("should be refused: {text}\nparsed as {c:?}"),
        Err(Error::Input(m)) => m,
        Err(e) => panic!("wrong error kind {e:?}"),
    };
    assert!(msg.starts_with("cases/x.json: "), "{msg}");
    for n in needles {
        assert!(msg.contains(n), "{msg:?} should contain {n:?}");
    }
    msg
}

#[test]
fn the_base_case_is_valid() {
    Case::from_json(&base().to_string(), SRC).unwrap();
}

#[test]
fn malformed_json_names_line_and_column() {
    refused(
        "{\n  \"format\": \"squarepack-case/1\",\n  oops\n}",
        &["invalid JSON at line 3, column 3"],
    );
    refused("", &["invalid JSON at line 1"]);
    refused("{\"size\": NaN}", &["invalid JSON"]);
    let deep = "[".repeat(100_000);
    refused(&deep, &["invalid JSON"]);
}

#[test]
fn non_finite_numbers() {
    // serde_json refuses 1e999 while tokenising; either way the user learns why.
    let text = base().to_string().replace("0.1}", "1e999}");
    refused(&text, &["number out of range", "finite"]);
    let text = base()
        .to_string()
        .replace("\"size\":0.1", "\"size\":-1e999");
    refused(&text, &["number out of range"]);
}

#[test]
fn top_level_must_be_an_object() {
    refused(
        "[1, 2, 3]",
        &["expected a JSON object at the top level, got [1,2,3]"],
    );
    refused("\"squarepack-case/1\"", &["top level", "string"]);
}

#[test]
fn format_missing_wrong_or_unsupported() {
    refused(
        &with("/format", None),
        &["missing key 'format'", "squarepack-case/1"],
    );
    let msg = refused(&with("/format", Some(json!("squarepack-case/3"))), &[]);
    assert_eq!(
        msg,
        "cases/x.json: unsupported format 'squarepack-case/3'; this version reads squarepack-case/1 and squarepack-case/2"
    );
    // A format-1 document marked as format 2 is told what format 2 has instead of a domain.
    refused(
        &with("/format", Some(json!("squarepack-case/2"))),
        &["'domain' belongs to format 1", "'curves' and 'regions'"],
    );
    refused(
        &with("/format", Some(json!(1))),
        &["format: expected a string, got the number 1"],
    );
}

#[test]
fn missing_keys() {
    refused(&with("/domain", None), &["missing key 'domain' in case"]);
    refused(&with("/size", None), &["missing key 'size' in case"]);
    refused(
        &with("/direction", None),
        &["missing key 'direction' in case"],
    );
    refused(
        &with("/domain/outer", None),
        &["missing key 'outer' in domain"],
    );
    refused(
        &with(
            "/domain/holes/0",
            Some(json!({"circle": {"center": [0, 0]}})),
        ),
        &["missing key 'radius' in domain.holes[0].circle"],
    );
    refused(
        &with("/size", Some(json!({"array": "h"}))),
        &["missing key 'file' in size"],
    );
}

#[test]
fn unknown_keys_anywhere() {
    let mut doc = base();
    doc.as_object_mut().unwrap().insert("sise".into(), json!(1));
    let msg = refused(&doc.to_string(), &[]);
    assert_eq!(
        msg,
        "cases/x.json: unknown key 'sise' in case (did you mean 'size'?); expected one of: \
         format, name, description, domain, size, direction, mesh, boundary_layers, metric"
    );
    refused(
        &with("/domain/hole", Some(json!([]))),
        &["unknown key 'hole' in domain", "did you mean 'holes'"],
    );
    refused(
        &with(
            "/domain/holes/0",
            Some(json!({"circle": {"center": [0, 0], "radus": 1}})),
        ),
        &[
            "unknown key 'radus' in domain.holes[0].circle",
            "expected one of: center, radius",
        ],
    );
    refused(
        &with("/direction", Some(json!({"angle": 3, "unit": "deg"}))),
        &["unknown key 'unit' in direction"],
    );
}

#[test]
fn wrong_types() {
    refused(
        &with("/name", Some(json!(3))),
        &["name: expected a string, got the number 3"],
    );
    refused(
        &with("/description", Some(json!(null))),
        &["description: expected a string, got null"],
    );
    refused(
        &with("/domain", Some(json!([]))),
        &["domain: expected an object"],
    );
    refused(
        &with("/domain/holes", Some(json!({}))),
        &["domain.holes: expected an array"],
    );
    refused(
        &with("/size", Some(json!("0.1"))),
        &["size: expected a number, {\"expr\": ...}"],
    );
    refused(
        &with("/direction", Some(json!(30))),
        &["direction: expected \"boundary\""],
    );
    refused(
        &with("/direction", Some(json!({"angle": "30"}))),
        &["direction.angle: expected a number, got the string \"30\""],
    );
    refused(
        &with("/mesh", Some(json!(true))),
        &["mesh: expected a string, got true"],
    );
}

#[test]
fn loops_need_exactly_one_kind() {
    refused(
        &with("/domain/outer", Some(json!({}))),
        &["domain.outer: a loop needs one of: polygon, circle, svg"],
    );
    refused(
        &with(
            "/domain/outer",
            Some(json!({"polygon": [], "svg": "M 0 0 Z"})),
        ),
        &["domain.outer: 'polygon' and 'svg' cannot be combined"],
    );
    refused(
        &with("/domain/outer", Some(json!({"square": 1}))),
        &["unknown key 'square' in domain.outer; expected one of: polygon, circle, svg"],
    );
}

#[test]
fn polygon_points_must_be_pairs() {
    refused(
        &with(
            "/domain/outer",
            Some(json!({"polygon": [[0, 0], [1, 0, 2], [1, 1]]})),
        ),
        &["domain.outer.polygon[1]: a point must be [x, y], got [1,0,2]"],
    );
    refused(
        &with(
            "/domain/outer",
            Some(json!({"polygon": [[0, 0], "1 0", [1, 1]]})),
        ),
        &["domain.outer.polygon[1]: a point must be [x, y], got the string \"1 0\""],
    );
    refused(
        &with(
            "/domain/outer",
            Some(json!({"polygon": [[0, 0], [1, null], [1, 1]]})),
        ),
        &["domain.outer.polygon[1][1]: expected a number, got null"],
    );
    refused(
        &with("/domain/outer", Some(json!({"polygon": [[0, 0], [1, 0]]}))),
        &["domain.outer: a polygon needs at least 3 points, got 2"],
    );
    refused(
        &with("/domain/outer", Some(json!({"polygon": {"x": 1}}))),
        &["domain.outer.polygon: expected an array, got an object"],
    );
}

#[test]
fn circle_radius_must_be_positive() {
    let msg = refused(
        &with(
            "/domain/holes",
            Some(json!([
                {"circle": {"center": [0.5, 0.5], "radius": 0.1}},
                {"circle": {"center": [0.2, 0.2], "radius": -0.1}}
            ])),
        ),
        &[],
    );
    assert_eq!(
        msg,
        "cases/x.json: domain.holes[1]: circle radius must be > 0, got -0.1"
    );
    refused(
        &with(
            "/domain/outer",
            Some(json!({"circle": {"center": [0, 0], "radius": 0}})),
        ),
        &["domain.outer: circle radius must be > 0, got 0"],
    );
    refused(
        &with(
            "/domain/outer",
            Some(json!({"circle": {"center": 0, "radius": 1}})),
        ),
        &["domain.outer.circle.center: a point must be [x, y]"],
    );
}

#[test]
fn svg_must_be_a_nonempty_string() {
    refused(
        &with("/domain/outer", Some(json!({"svg": ["M", 0, 0]}))),
        &["domain.outer.svg: expected a string, got [\"M\",0,0]"],
    );
    refused(
        &with("/domain/outer", Some(json!({"svg": "  "}))),
        &["domain.outer.svg: the SVG path data is empty"],
    );
}

#[test]
fn size_numbers_must_be_positive() {
    refused(
        &with("/size", Some(json!(0))),
        &["size: must be > 0, got 0"],
    );
    refused(
        &with("/size", Some(json!(-0.5))),
        &["size: must be > 0, got -0.5"],
    );
    refused(
        &with("/size", Some(json!({"expr": "-0.1"}))),
        &["size: the expression is the constant -0.1; a size must be > 0"],
    );
}

#[test]
fn size_expression_errors_are_reported_at_read_time() {
    let msg = refused(&with("/size", Some(json!({"expr": "0.1 + foo(x)"}))), &[]);
    assert_eq!(
        msg,
        "cases/x.json: size: expression error at column 7: unknown function 'foo'; \
         allowed: sqrt exp log sin cos tan atan2 abs min max"
    );
    refused(
        &with("/size", Some(json!({"expr": 0.1}))),
        &["size: expected a string, got the number 0.1"],
    );
}

#[test]
fn file_fields_keep_the_path_as_written() {
    let text = with(
        "/size",
        Some(json!({"file": "../prev/result.vtu", "array": "h"})),
    );
    let c = Case::from_json(&text, SRC).unwrap();
    assert!(
        matches!(&c.size, SizeSpec::File { path, array } if path == "../prev/result.vtu" && array == "h")
    );
    let text = with(
        "/direction",
        Some(json!({"file": "r.vtu", "array": "stress"})),
    );
    let c = Case::from_json(&text, SRC).unwrap();
    assert!(
        matches!(&c.direction, DirectionSpec::File { path, array } if path == "r.vtu" && array == "stress")
    );
    refused(
        &with("/size", Some(json!({"file": "r.vtu", "array": ""}))),
        &["size.array: must not be empty"],
    );
    refused(
        &with("/direction", Some(json!({"file": 3, "array": "v"}))),
        &["direction.file: expected a string"],
    );
    refused(
        &with(
            "/size",
            Some(json!({"file": "r.vtu", "array": "h", "expr": "1"})),
        ),
        &["size: 'expr' and 'file' cannot be combined"],
    );
}

#[test]
fn direction_variants() {
    refused(
        &with("/direction", Some(json!("bondary"))),
        &["direction: unknown direction 'bondary'; expected \"boundary\""],
    );
    let text = with("/direction", Some(json!({"angle": 12.5})));
    let c = Case::from_json(&text, SRC).unwrap();
    assert!(matches!(c.direction, DirectionSpec::Angle(a) if a == 12.5));
    refused(
        &with("/direction", Some(json!({"vector_expr": ["1"]}))),
        &["direction.vector_expr: expected two expressions [\"EX\", \"EY\"], got 1 items"],
    );
    refused(
        &with("/direction", Some(json!({"vector_expr": ["x", "y +"]}))),
        &["direction.vector_expr[1]: expression error at column 4: expected a number"],
    );
    refused(
        &with("/direction", Some(json!({"vector_expr": ["0", "0*1"]}))),
        &["direction.vector_expr: the vector is (0, 0) everywhere"],
    );
}

#[test]
fn direction_samples() {
    refused(
        &with("/direction", Some(json!({"samples": []}))),
        &["direction.samples: needs at least one sample"],
    );
    refused(
        &with("/direction", Some(json!({"samples": [[0, 0, 10], [1, 1]]}))),
        &["direction.samples[1]: a sample must be [x, y, degrees], got [1,1]"],
    );
    refused(
        &with("/direction", Some(json!({"samples": [[0, 0, "10"]]}))),
        &["direction.samples[0][2]: expected a number"],
    );
}

#[test]
fn mesh_kind() {
    refused(
        &with("/mesh", Some(json!("quads"))),
        &["mesh: unknown mesh kind 'quads'; expected \"all-quad\" or \"quad-dominant\""],
    );
    let c = Case::from_json(&with("/mesh", Some(json!("quad-dominant"))), SRC).unwrap();
    assert_eq!(c.mesh, squarepack_core::MeshKind::QuadDominant);
}

#[test]
fn name_must_not_be_empty() {
    refused(
        &with("/name", Some(json!(""))),
        &["name: must not be empty"],
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn from_json_never_panics_on_bytes(b in proptest::collection::vec(any::<u8>(), 0..200)) {
        let _ = Case::from_json(&String::from_utf8_lossy(&b), SRC);
    }

    /// Small corruptions of a valid case: every one is either accepted or refused cleanly.
    #[test]
    fn from_json_never_panics_on_mutations(pos in 0usize..400, byte in any::<u8>(), cut in any::<bool>()) {
        let mut text = base().to_string().into_bytes();
        let pos = pos % text.len();
        if cut {
            text.truncate(pos);
        } else {
            text[pos] = byte;
        }
        let _ = Case::from_json(&String::from_utf8_lossy(&text), SRC);
    }
}

#[test]
fn duplicate_keys_are_refused() {
    let text = "{\"format\": \"squarepack-case/1\",\n \"size\": 0.1,\n \"size\": 0.2}";
    refused(text, &["invalid JSON at line 3", "duplicate key 'size'"]);
}
