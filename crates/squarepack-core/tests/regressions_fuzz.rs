//! Findings of the fuzz targets in fuzz/ (see fuzz/README.md), one test per bug, named after it.

use squarepack_core::{Case, Error};
use squarepack_core::{Domain, DomainSpec, LoopSpec};

fn build(outer: LoopSpec, holes: Vec<LoopSpec>) -> Result<Domain, Error> {
    Domain::build(&DomainSpec { outer, holes })
}

fn input_message(r: Result<Domain, Error>) -> String {
    match r {
        Err(Error::Input(m)) => m,
        Err(e) => panic!("not an input error: {e:?}"),
        Ok(d) => panic!("built a domain of area {}", d.area()),
    }
}

/// fuzz target `domain`: a circle whose radius is below the precision of its centre's
/// coordinates (radius 1.28e-308 at x = -6.125) took ~0.4 s per build, its polyline collapsing
/// to one point, and was refused as "intersects itself". Now the size check before any sampling
/// refuses it, saying why (its message, not a time, tells which check answered).
#[test]
fn tiny_circle_far_from_origin_is_refused_as_too_small() {
    for radius in [1.284197900759527e-308, 1e-300, 1e-20, 1e-12] {
        let r = build(
            LoopSpec::Circle {
                center: [-6.125, 0.0],
                radius,
            },
            vec![],
        );
        let m = input_message(r);
        assert!(
            m.starts_with("outer loop is too small for its coordinates"),
            "{radius}: {m}"
        );
    }
    // The same through the case reader, as a hole, and as a polygon.
    let r = build(
        LoopSpec::Polygon(vec![[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]]),
        vec![LoopSpec::Polygon(vec![
            [3.0, 3.0],
            [3.0 + 1e-12, 3.0],
            [3.0, 3.0 + 1e-12],
        ])],
    );
    assert!(input_message(r).starts_with("hole 1 is too small for its coordinates"));
    let case = r#"{"format": "squarepack-case/1",
        "domain": {"outer": {"circle": {"center": [-6.125, 0], "radius": 1e-300}}},
        "size": 1e-302, "direction": {"angle": 0}}"#;
    let case = Case::from_json(case, "tiny.json").unwrap();
    let m = input_message(Domain::build(&case.domain));
    assert!(m.contains("too small for its coordinates"), "{m}");
}

/// The limit is relative: the same small shapes near the origin, or a 1 mm feature at 1000 km
/// from it, still build.
#[test]
fn small_loops_that_double_precision_resolves_still_build() {
    for (center, radius) in [
        ([0.0, 0.0], 1e-150),
        ([1e6, 1e6], 1e-3),
        ([-6.125, 0.0], 1e-6),
    ] {
        let r = build(LoopSpec::Circle { center, radius }, vec![]);
        let d = r.unwrap_or_else(|e| panic!("{center:?} {radius}: {e}"));
        let exact = std::f64::consts::PI * radius * radius;
        // Far from the origin the area terms cancel to ~1e-8 relative; the shape is still sound.
        assert!(((d.area() - exact) / exact).abs() < 1e-6, "{}", d.area());
    }
}
