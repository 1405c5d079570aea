//! No input may panic the geometry: random polygons, circles, SVG text and query points either
//! build or give an input error, and every query on a built domain answers.

/// Named so that `cargo test geometry` selects these tests.
mod geometry {
    use proptest::prelude::*;
    use squarepack_core::parse_svg_loop;
    use squarepack_core::Domain;
    use squarepack_core::{BoundaryPos, Error};
    use squarepack_core::{DomainSpec, LoopSpec};

    fn coord() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -10.0..10.0f64,
            1 => Just(0.0),
            1 => prop::sample::select(vec![f64::NAN, f64::INFINITY, 1e300, -1e-300, 1e308]),
        ]
    }

    fn loop_spec() -> impl Strategy<Value = LoopSpec> {
        prop_oneof![
            prop::collection::vec([coord(), coord()], 0..12).prop_map(LoopSpec::Polygon),
            ([coord(), coord()], coord())
                .prop_map(|(center, radius)| LoopSpec::Circle { center, radius }),
            "[MmLlHhVvCcSsQqTtAaZz0-9 .,e-]{0,60}".prop_map(LoopSpec::Svg),
        ]
    }

    fn exercise(d: &Domain, p: [f64; 2]) {
        let _ = d.contains(p);
        let _ = d.distance_to_boundary(p);
        let b = d.closest_boundary(p);
        for (k, l) in d.loops.iter().enumerate() {
            let pos = BoundaryPos {
                loop_id: k as u32,
                s: p[0],
            };
            let _ = (
                l.point_at(p[0]),
                l.tangent_at(p[1]),
                l.corners(),
                d.curve_at(pos),
            );
            let _ = d.midpoint(
                pos,
                BoundaryPos {
                    loop_id: k as u32,
                    s: p[1],
                },
            );
        }
        let _ = (d.area(), d.bbox(), d.polylines(p[0].abs()), b);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        #[test]
        fn build_and_query_never_panic(
            outer in loop_spec(),
            holes in prop::collection::vec(loop_spec(), 0..3),
            p in [coord(), coord()],
        ) {
            match Domain::build(&DomainSpec { outer, holes, corners: Default::default() }) {
                Ok(d) => exercise(&d, p),
                Err(e) => prop_assert!(matches!(e, Error::Input(_))),
            }
        }

        #[test]
        fn svg_text_never_panics(s in "[MmLlHhVvCcSsQqTtAaZz0-9 .,e+-]{0,80}") {
            let _ = parse_svg_loop(&s);
        }
    }

    #[test]
    fn random_star_polygons_build() {
        // Star-shaped polygons are simple, so they must always build, whatever their size.
        for n in [3usize, 10, 1000, 20_000] {
            let pts: Vec<[f64; 2]> = (0..n)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / n as f64;
                    let r = 1.0 + 0.3 * ((i * 7919) % 13) as f64 / 13.0;
                    [r * a.cos(), r * a.sin()]
                })
                .collect();
            let d = Domain::build(&DomainSpec {
                outer: LoopSpec::Polygon(pts),
                holes: vec![],
                corners: Default::default(),
            })
            .unwrap_or_else(|e| panic!("n {n}: {e}"));
            assert!(d.contains([0.0, 0.0]) && d.area() > 0.0);
        }
    }
}
