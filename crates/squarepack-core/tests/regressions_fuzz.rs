//! Findings of the fuzz targets in fuzz/ (see fuzz/README.md), one test per bug, named after it.

use squarepack_core::{Case, Error};
use squarepack_core::{Domain, DomainSpec, LoopSpec};

fn build(outer: LoopSpec, holes: Vec<LoopSpec>) -> Result<Domain, Error> {
    Domain::build(&DomainSpec {
        outer,
        holes,
        corners: Default::default(),
    })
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

fn build_in_frame(outer: LoopSpec, holes: Vec<LoopSpec>) -> Result<Domain, Error> {
    Domain::build_in_frame(&DomainSpec {
        outer,
        holes,
        corners: Default::default(),
    })
}

/// fuzz target `domain` (fuzz/regressions/domain_tiny_circle_one_point_in_frame): a circle of
/// radius 3.4e-299 at (10.625, 10.625) has bounds that round to one point, which the frame's
/// representability check let through as "one point as written" (for a polygon, the loop's
/// own check says so; a circle never reaches it). The frame then scaled a sound unit circle
/// by the radius, and the caller's area underflowed to 0. Now a circle's extent is its
/// diameter, and the circle is refused as too small for where it is.
#[test]
fn tiny_circle_one_point_in_frame_is_refused_as_too_small() {
    let tiny = |center: [f64; 2], radius: f64| LoopSpec::Circle { center, radius };
    for radius in [3.378803158822691e-299, 1e-200, 1e-20] {
        let m = input_message(build_in_frame(tiny([10.625, 10.625], radius), vec![]));
        assert!(
            m.starts_with("outer loop is too small for where it is"),
            "{radius}: {m}"
        );
    }
    // At the origin nothing rounds away, but the area underflows: refused as below 1e-150.
    let m = input_message(build_in_frame(tiny([0.0, 0.0], 1e-299), vec![]));
    assert!(
        m.starts_with("outer loop is 2.000e-299 across, below"),
        "{m}"
    );
    let square = LoopSpec::Polygon(vec![[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]]);
    let m = input_message(build_in_frame(square, vec![tiny([10.625, 10.625], 1e-299)]));
    assert!(m.starts_with("hole 1 is too small for where it is"), "{m}");
    // A small circle double precision resolves there still builds, with its area.
    let radius = 1e-6;
    let d = build_in_frame(tiny([10.625, 10.625], radius), vec![]).unwrap();
    let exact = std::f64::consts::PI * radius * radius;
    assert!(
        ((d.user_area() - exact) / exact).abs() < 1e-6,
        "{}",
        d.user_area()
    );
}

/// fuzz target `svg_domain` (fuzz/regressions/svg_domain_zero_arc_radius_in_frame): an SVG
/// arc with a zero radius is a straight line (SVG F.6.2), but the local frame snapped the zero
/// to a tiny radius, which F.6.6 then scaled up to a vast ellipse: the local loop was another
/// shape, and the caller's area, taken from the caller's curves in the local loop's direction,
/// came out negative. Now a zero radius stays zero and the loop is the same in both frames.
#[test]
fn svg_zero_arc_radius_in_frame_stays_a_line() {
    for path in [
        // as the fuzzer minimised it (compact flags "10", radius "00")
        "M 0\t 0 A1 1 0 0 1 \t 0 1 1 0 \t00\t 10\t 0 0 Z",
        "M 0 0 A 1 1 0 0 1 0 1 A 1 0 0 0 0 0 0 Z",
        "M 0 0 A 1 1 0 0 1 0 1 A 0 1 0 0 0 0 0 Z",
    ] {
        let spec = DomainSpec {
            outer: LoopSpec::Svg(path.to_string()),
            holes: vec![],
            corners: Default::default(),
        };
        let plain = Domain::build(&spec).unwrap();
        let framed = Domain::build_in_frame(&spec).unwrap();
        let k = framed.frame.scale;
        for (what, area) in [
            ("user_area", framed.user_area()),
            ("local area × k²", framed.area() * k * k),
        ] {
            assert!(
                (area - plain.area()).abs() <= 1e-6 * plain.area(),
                "{path:?}: {what} {area}, as given {}",
                plain.area()
            );
        }
    }
}

/// fuzz target `svg_domain` (fuzz/regressions/svg_domain_tiny_arc_radii_lose_their_ratio_in_frame):
/// an arc of radii 2 × 91 across 7.8e11 is, by F.6.6, a half ellipse scaled up to reach, of
/// proportions 2 : 91. In the local frame both radii are far below the quantum and snapped to
/// the same value, so the reader made a half circle of it: the local loop was another shape,
/// and the caller's area came out negative. Now radii too small to reach are scaled up to reach
/// in the caller's numbers before they are snapped, and keep their proportions.
#[test]
fn svg_tiny_arc_radii_lose_their_ratio_in_frame_keep_it() {
    for path in [
        // as the fuzzer minimised it
        "M1 2 A1 1 0 0 1777777777771 0 2 91 1 0 0 1 7A1 1 0 010 0 Z",
        "M 1 2 A 1 1 0 0 1 777777777771 0 A 2 91 1 0 0 1 7 Z",
        "M 0 0 A 1 1 0 0 1 1000 0 A 1 3 30 0 1 0 0 Z",
    ] {
        let spec = DomainSpec {
            outer: LoopSpec::Svg(path.to_string()),
            holes: vec![],
            corners: Default::default(),
        };
        let plain = Domain::build(&spec).unwrap();
        let framed = Domain::build_in_frame(&spec).unwrap();
        let k = framed.frame.scale;
        // The caller's area comes from the caller's curves; the local loop's is of the same
        // shape, to the local quantum (the rotation's rounding moves a thin ellipse most).
        for (what, area, tolerance) in [
            ("user_area", framed.user_area(), 1e-9),
            ("local area × k²", framed.area() * k * k, 1e-5),
        ] {
            assert!(
                (area - plain.area()).abs() <= tolerance * plain.area(),
                "{path:?}: {what} {area}, as given {}",
                plain.area()
            );
        }
    }
}

/// fuzz target `svg_domain` (fuzz/regressions/svg_domain_extreme_ellipse_arc_length_table_never_ends):
/// in its local frame, `m1 1 l1 5a0.5 5.4e43 0 0 1 0 1 z` has an arc of radii 0.134 × 1.46e43
/// whose chord is no longer exactly along the long axis. Its arc-length table never met the
/// tolerance and halved to the depth limit everywhere (8 · 2³⁰ pieces): `Domain::build_in_frame`
/// never returned, nor did the reader on the local path written out by hand. The table now
/// stops halving at a fixed number of knots; both answer (this test ends).
#[test]
fn svg_extreme_ellipse_arc_length_table_never_ends_is_bounded() {
    let fuzzed = "m1 1 l1 5a0.5 54444444444444444444444444444444444444444444 0 01 0 1 z";
    let local = "M -0.9998461419483646 -0.017541160271503032 L 0.36836436816956847 \
                 -0.017541160271503032 A 0.13416407869663088 1.4608977452998624e43 \
                 -78.69006752588321 0 1 0.6314817739883438 0.035082320752553645 Z";
    let spec = |path: &str| DomainSpec {
        outer: LoopSpec::Svg(path.to_string()),
        holes: vec![],
        corners: Default::default(),
    };
    let plain = Domain::build(&spec(fuzzed)).unwrap();
    assert!((plain.area() - 0.5).abs() < 1e-9, "{}", plain.area());
    for r in [
        Domain::build_in_frame(&spec(fuzzed)),
        Domain::build(&spec(local)),
    ] {
        let m = input_message(r);
        assert!(
            m.starts_with("outer loop: SVG path has 1 drawable segment"),
            "{m}"
        );
    }
}

/// fuzz target `domain` (fuzz/regressions/domain_far_point_flips_local_orientation): a
/// polygon with three points near (0, 10) and two far up the y axis (at 4.4e102 and 1.8e106)
/// is a spike ten units wide and 1.8e106 long: no area for its size, which `Domain::build`
/// refuses. In its local frame the near points round to one and the spike to a sliver whose
/// area (2e-11 of the unit frame) is the rounding's, of either sign: it built, and the caller's
/// area, from the caller's curves in the sliver's direction, came out negative. Now the frame
/// compares each loop's area with the caller's, and a loop of no area as given is refused so.
#[test]
fn domain_far_point_flips_local_orientation_is_refused_as_zero_area() {
    let spike = |far: f64| {
        LoopSpec::Polygon(vec![
            [-43.0 / 8.0, 85.0 / 8.0],
            [87.0 / 8.0, 105.0 / 8.0],
            [10.0 / 8.0, far],
            [0.0, 4.4457686820506226e102],
            [0.0, 0.0],
        ])
    };
    // as the fuzzer found it, and the spike shorter (still of no area for its length)
    for far in [1.834798892792057e106, 1e103] {
        for r in [
            build(spike(far), vec![]),
            build_in_frame(spike(far), vec![]),
        ] {
            let m = input_message(r);
            assert_eq!(m, "outer loop has zero area", "{far}");
        }
    }
    // The same spike as a hole of a square around it.
    let h = 1e107;
    let square = LoopSpec::Polygon(vec![[-h, -h], [h, -h], [h, h], [-h, h]]);
    let m = input_message(build_in_frame(square, vec![spike(1.834798892792057e106)]));
    assert_eq!(m, "hole 1 has zero area");
}

/// fuzz target `svg_domain` (fuzz/regressions/svg_domain_long_thin_arc_flips_local_orientation):
/// `m1 01 l1 0a0.5 444444444444444 0 01 0 1 z` is a triangle of area 0.5 whose third side is an
/// arc of an ellipse 0.5 × 4.4e14 along its long axis, flat to 1e-30. In the local frame the
/// arc's rotation is rounded to 7e-11° (a quantum), which turns the ellipse's far end 730 units
/// across: its arc through the same two points bulges, the local loop had area −11 (the
/// caller's area, in its direction, −0.5). Now a loop whose local area is not the caller's is
/// refused, saying so in the caller's numbers; one of the caller's size still builds.
#[test]
fn svg_long_thin_arc_flips_local_orientation_is_refused_as_too_thin() {
    let spec = |path: &str| DomainSpec {
        outer: LoopSpec::Svg(path.to_string()),
        holes: vec![],
        corners: Default::default(),
    };
    let fuzzed = "m1 01 l1 0a0.5 444444444444444 0 01 0 1 z";
    let plain = Domain::build(&spec(fuzzed)).unwrap();
    assert!((plain.area() - 0.5).abs() < 1e-12, "{}", plain.area());
    let m = input_message(Domain::build_in_frame(&spec(fuzzed)));
    assert!(
        m.starts_with(
            "outer loop has parts thinner than the local frame resolves: its area is 5.000e-1 \
             as given but"
        ),
        "{m}"
    );
    assert!(m.contains("resolution, 1.7e-10;"), "{m}");
    // The same arc drawn as the line it is at that resolution, and a less flat ellipse,
    // build in the frame with the caller's area.
    for path in ["m1 1 l1 0 l0 1 z", "m1 1 l1 0 a0.5 4 0 0 1 0 1 z"] {
        let plain = Domain::build(&spec(path)).unwrap();
        let framed = Domain::build_in_frame(&spec(path)).unwrap();
        assert!(
            (framed.user_area() - plain.area()).abs() <= 1e-12 * plain.area(),
            "{path}: {} as given {}",
            framed.user_area(),
            plain.area()
        );
    }
}

/// fuzz target `domain` (fuzz/regressions/domain_merged_points_lose_the_callers_area): a
/// sliver 46 wide and 8.4e8 long, two of whose points are 0.005 apart, moved, turned and scaled
/// by 2^20.75. In the frame those two points round to one (0.005 is 1e-11 of the frame's
/// unit), so the local polygon has a side fewer than the caller's, the caller's sides were
/// dropped as not matching, and the caller's area came from the rounded local sliver, 1.5e-6
/// off (the fuzz target allows 1e-6). Now a polygon's caller sides are taken between the
/// caller's points at the local sides' ends: the caller's area is that of the caller's polygon
/// less the triangle of the merged side (the second point and the far end, 0.5 · 0.005 ·
/// 5.96e8 · k², 7.7e-8 of the area), which the local mesh cannot tell from a point.
#[test]
fn domain_merged_points_keep_the_callers_area() {
    let sliver = [
        [113.0 / 8.0, -63.0 / 8.0],
        [-595756668.4863206, -595821443.5137254],
        [-595821443.5087585, -595821443.5137254],
        [-595821443.5137254, -595821443.5137254],
        [113.0 / 8.0, 5.0 / 8.0],
        [113.0 / 8.0, 0.0],
    ];
    // The fuzzer's similarity: a turn of 29523/65536, a scale 2^(83/4), a shift (-109/8, 0)·k.
    let (s, c) = (29523.0 / 65536.0 * std::f64::consts::TAU).sin_cos();
    let k = (83.0f64 / 4.0).exp2();
    let moved = |p: [f64; 2]| {
        [
            k * (-109.0 / 8.0) + k * (c * p[0] - s * p[1]),
            k * (s * p[0] + c * p[1]),
        ]
    };
    let plain = build(LoopSpec::Polygon(sliver.to_vec()), vec![]).unwrap();
    let framed = build_in_frame(
        LoopSpec::Polygon(sliver.iter().map(|&p| moved(p)).collect()),
        vec![],
    )
    .unwrap();
    let expected = plain.area() * k * k;
    assert!(
        ((framed.user_area() - expected) / expected).abs() < 1e-7,
        "{} expected {expected}",
        framed.user_area()
    );
    // The two points are one in the frame: the local polygon has one side fewer.
    assert_eq!(framed.loops[0].curves.len(), sliver.len() - 1);
}

/// fuzz target `domain` (fuzz/regressions/domain_repeated_point_hides_the_reversal): a
/// clockwise polygon 6e8 across whose second and last points, (2.125, 1.8e-226) and
/// (2.125, 0), are one point in its local frame. The local build turned the loop round to
/// counter-clockwise, and the caller's sides were matched to it by its first side alone, which
/// the reversed loop shares (it leaves the repeated point the way the loop first enters it):
/// they were kept clockwise and the caller's area came out negative. Now the whole loop is
/// compared.
#[test]
fn domain_repeated_point_hides_the_reversal_keeps_the_callers_area_positive() {
    let poly = vec![
        [17.0 / 8.0, 17.0 / 8.0],
        [17.0 / 8.0, 1.8010757365944223e-226],
        [-595821442.007847, -595821443.5137254],
        [-92.0 / 8.0, 17.0 / 8.0],
        [17.0 / 8.0, 0.0],
    ];
    let framed = build_in_frame(LoopSpec::Polygon(poly.clone()), vec![]).unwrap();
    // The caller's signed area is -4692093868.33 (clockwise); the domain's is positive.
    let area = framed.user_area();
    assert!(
        (area - 4692093868.328404).abs() < 1e-6 * area,
        "caller's area {area}"
    );
    assert!(framed.area() > 0.0);
}
