//! Curves and SVG paths against known points and lengths.

/// Named so that `cargo test geometry` selects these tests.
mod geometry {

    use squarepack_core::parse_svg_loop;
    use squarepack_core::Curve;
    use squarepack_core::CurveShape;
    use squarepack_core::Error;
    use std::f64::consts::{FRAC_1_SQRT_2, PI};

    fn close(a: [f64; 2], b: [f64; 2], tol: f64) -> bool {
        (a[0] - b[0]).abs() <= tol && (a[1] - b[1]).abs() <= tol
    }

    fn err(data: &str) -> String {
        match parse_svg_loop(data) {
            Err(Error::Input(m)) => m,
            other => panic!("expected an input error for {data:?}, got {other:?}"),
        }
    }

    #[test]
    fn cubic_point_and_length() {
        let p = [[0.0, 0.0], [1.0, 2.0], [3.0, 3.0], [4.0, 0.0]];
        let c = Curve::new(CurveShape::Cubic { p });
        // B(1/2) = (P0 + 3 P1 + 3 P2 + P3) / 8.
        assert!(close(c.point(0.5), [2.0, 15.0 / 8.0], 1e-15));
        // Reference length by 30-digit quadrature (mpmath).
        let exact = 5.829_927_224_626_644;
        assert!(
            (c.length() - exact).abs() <= 1e-12 * exact,
            "{}",
            c.length()
        );
        for s in [0.0, 0.3, 1.7, 2.9, 5.0, exact] {
            let t = c.param_at_length(s);
            assert!((c.length_at(t) - s).abs() <= 1e-12 * exact, "s {s}");
        }
    }

    #[test]
    fn cusp_cubic_length() {
        // Speed vanishes at t = 1/2 (a cusp); the two halves are straight-ish arcs of total 2√2 − 1.
        let c = Curve::new(CurveShape::Cubic {
            p: [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0], [1.0, 0.0]],
        });
        let exact = 2.0 * 2f64.sqrt() - 1.0;
        assert!(
            (c.length() - exact).abs() <= 1e-11 * exact,
            "{}",
            c.length()
        );
        let t = c.param_at_length(0.5 * exact);
        assert!((t - 0.5).abs() < 1e-6, "{t}");
    }

    #[test]
    fn elliptical_arc_length() {
        // A quarter of the ellipse a = 2, b = 1: 2·E(m = 3/4).
        let c = Curve::new(CurveShape::Arc {
            center: [1.0, 1.0],
            radii: [2.0, 1.0],
            rotation: 0.3,
            start: 0.0,
            sweep: PI / 2.0,
        });
        let exact = 2.422_112_055_136_919;
        assert!(
            (c.length() - exact).abs() <= 1e-12 * exact,
            "{}",
            c.length()
        );
        let r = c.reversed();
        assert_eq!(r.length(), c.length());
        for t in [0.0, 0.2, 0.7, 1.0] {
            assert!(close(r.point(1.0 - t), c.point(t), 1e-14));
            assert!((r.length_at(1.0 - t) - (c.length() - c.length_at(t))).abs() < 1e-13);
        }
    }

    #[test]
    fn closest_matches_brute_force() {
        let c = Curve::new(CurveShape::Cubic {
            p: [[0.0, 0.0], [1.0, 2.0], [3.0, -1.0], [4.0, 1.0]],
        });
        for p in [[2.0, 0.3], [-1.0, -1.0], [5.0, 2.0], [1.0, 1.5], [2.0, 5.0]] {
            let (t, d) = c.closest(p);
            let n = 200_000;
            let brute = (0..=n)
                .map(|i| {
                    let q = c.point(i as f64 / n as f64);
                    (q[0] - p[0]).hypot(q[1] - p[1])
                })
                .fold(f64::INFINITY, f64::min);
            assert!(d <= brute + 1e-12, "p {p:?}: {d} vs {brute}");
            assert!(brute - d < 1e-8, "p {p:?}: {d} vs {brute}");
            let q = c.point(t);
            assert!(((q[0] - p[0]).hypot(q[1] - p[1]) - d).abs() < 1e-14);
        }
    }

    #[test]
    fn circular_arc_closest_and_bbox() {
        let c = Curve::new(CurveShape::Arc {
            center: [0.0, 0.0],
            radii: [1.0, 1.0],
            rotation: 0.0,
            start: 0.0,
            sweep: PI,
        });
        let (t, d) = c.closest([0.0, 3.0]);
        assert!((t - 0.5).abs() < 1e-15 && (d - 2.0).abs() < 1e-15);
        // Below the arc the nearest point is an end.
        let (t, _) = c.closest([0.9, -2.0]);
        assert_eq!(t, 0.0);
        let (lo, hi) = c.bbox();
        assert!(close(lo, [-1.0, 0.0], 1e-15) && close(hi, [1.0, 1.0], 1e-15));
    }

    #[test]
    fn svg_quarter_circle_arc() {
        let curves = parse_svg_loop("M 1 0 A 1 1 0 0 1 0 1 L 0 0 Z").unwrap();
        assert_eq!(curves.len(), 3);
        let arc = &curves[0];
        assert!(matches!(arc.shape, CurveShape::Arc { .. }));
        assert!((arc.length() - PI / 2.0).abs() < 1e-14);
        let mid = arc.point(arc.param_at_length(PI / 4.0));
        assert!(close(mid, [FRAC_1_SQRT_2, FRAC_1_SQRT_2], 1e-14), "{mid:?}");
        assert!(close(arc.point(1.0), [0.0, 1.0], 1e-15));
        // Sweep flag 0 takes the other way round the other centre: (1, 1).
        let other = parse_svg_loop("M 1 0 A 1 1 0 0 0 0 1 L 1 1 Z").unwrap();
        let mid = other[0].point(0.5);
        assert!(
            close(mid, [1.0 - FRAC_1_SQRT_2, 1.0 - FRAC_1_SQRT_2], 1e-14),
            "{mid:?}"
        );
    }

    #[test]
    fn svg_arc_flags_rotation_and_scale_up() {
        // Every flag pair, a rotated ellipse: the centre form must hit both end points, and the
        // large-arc flag must give the longer sweep.
        for (fa, fs) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            let d = format!("M 0.3 0.2 A 2 1 30 {fa} {fs} 1.5 1.1 L 0 2 Z");
            let c = &parse_svg_loop(&d).unwrap()[0];
            assert!(
                close(c.point(0.0), [0.3, 0.2], 1e-13) && close(c.point(1.0), [1.5, 1.1], 1e-13)
            );
            let CurveShape::Arc { sweep, .. } = c.shape else {
                panic!()
            };
            assert_eq!(sweep.abs() > PI, fa == 1, "flags {fa} {fs}");
            assert_eq!(sweep > 0.0, fs == 1, "flags {fa} {fs}");
        }
        // Radius too small: scaled up to the half circle of radius 1 about (1, 0).
        let c = &parse_svg_loop("M 0 0 A 0.1 0.1 0 0 1 2 0 Z").unwrap()[0];
        assert!((c.length() - PI).abs() < 1e-13);
        assert!(
            close(c.point(0.5), [1.0, -1.0], 1e-13),
            "{:?}",
            c.point(0.5)
        );
        // Zero radius: a straight line.
        let c = parse_svg_loop("M 0 0 A 0 1 0 0 1 1 0 L 1 1 Z").unwrap();
        assert!(matches!(c[0].shape, CurveShape::Line { .. }));
    }

    fn shapes(d: &str) -> Vec<CurveShape> {
        parse_svg_loop(d)
            .unwrap()
            .into_iter()
            .map(|c| c.shape)
            .collect()
    }

    fn same(a: &[CurveShape], b: &[CurveShape]) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            let (cx, cy) = (Curve::new(x.clone()), Curve::new(y.clone()));
            for t in [0.0, 0.25, 0.5, 0.9, 1.0] {
                assert!(close(cx.point(t), cy.point(t), 1e-12), "{x:?} vs {y:?}");
            }
        }
    }

    #[test]
    fn relative_absolute_and_shorthand_commands_agree() {
        let abs = shapes("M 0 0 L 2 0 L 2 1 L 0 1 Z");
        same(&abs, &shapes("m 0 0 l 2 0 l 0 1 l -2 0 z"));
        same(&abs, &shapes("M 0 0 H 2 V 1 H 0 Z"));
        same(&abs, &shapes("m0 0h2v1h-2z"));
        same(&abs, &shapes("M 0 0 2 0 2 1 0 1 Z")); // implicit lineto after moveto
                                                    // S reflects the previous cubic's second control point about the current point.
        let s = shapes("M 0 0 C 1 1 2 1 3 0 S 5 -1 6 0 L 6 -2 Z");
        same(&s, &shapes("M 0 0 C 1 1 2 1 3 0 C 4 -1 5 -1 6 0 L 6 -2 Z"));
        same(&s, &shapes("m 0 0 c 1 1 2 1 3 0 s 2 -1 3 0 l 0 -2 z"));
        // T reflects the previous quadratic's control point.
        let t = shapes("M 0 0 Q 1 1 2 0 T 4 0 L 4 -2 Z");
        same(&t, &shapes("M 0 0 Q 1 1 2 0 Q 3 -1 4 0 L 4 -2 Z"));
        same(&t, &shapes("m 0 0 q 1 1 2 0 t 2 0 l 0 -2 z"));
        // S after a non-cubic: the first control point is the current point.
        same(
            &shapes("M 0 0 L 1 0 S 2 1 3 0 L 3 -1 Z"),
            &shapes("M 0 0 L 1 0 C 1 0 2 1 3 0 L 3 -1 Z"),
        );
        // Relative arcs.
        same(
            &shapes("M 1 0 A 1 1 0 0 1 0 1 L 0 0 Z"),
            &shapes("m 1 0 a 1 1 0 0 1 -1 1 l 0 -1 z"),
        );
    }

    #[test]
    fn svg_cleanup() {
        // Zero-length segments are dropped.
        assert_eq!(
            parse_svg_loop("M 0 0 L 1 0 L 1 0 L 1 1 Z").unwrap().len(),
            3
        );
        // A path ending on its start needs no Z; one ending a rounding error away is closed exactly.
        let c = parse_svg_loop("M 0 0 L 1 0 L 1 1 L 0 0").unwrap();
        assert_eq!(c.len(), 3);
        let c = parse_svg_loop("M 0 0 L 1 0 L 1 1 L 1e-13 0").unwrap();
        assert_eq!(c[2].point(1.0), [0.0, 0.0]);
        // A repeated Z draws nothing.
        assert_eq!(parse_svg_loop("M 0 0 L 1 0 L 1 1 Z Z").unwrap().len(), 3);
    }

    #[test]
    fn svg_errors() {
        assert!(err("M 0 0 L 1").contains("malformed"));
        assert!(err("L 1 1 L 0 0 Z").contains("malformed"));
        assert!(err("M 0 0 L 1 0 L 1 1 Z M 2 2 L 3 2 L 3 3 Z").contains("more than one subpath"));
        assert!(err("M 0 0 L 1 0 L 1 1 Z L 5 5").contains("command 5 (L) follows Z"));
        assert!(err("M 0 0 L 1 0 L 1 1").contains("not closed"));
        assert!(err("M 0 0 L 1 0 Z").contains("encloses no area"));
        assert!(err("M 0 0 Z").contains("at least 2"));
        assert!(err("").contains("empty"));
        // svgtypes itself rejects a number that overflows; one that overflows later is ours.
        assert!(err("M 0 0 L 1e400 0 L 1 1 Z").contains("invalid number"));
        assert!(err("M 0 0 L 1e308 0 L 1e308 1e308 Z").contains("too large"));
    }
}
