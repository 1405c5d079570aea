//! The domain: areas of the benchmark cases, orientation, corners, queries, and one error per
//! invalid-input class.

/// Named so that `cargo test geometry` selects these tests.
mod geometry {

    use squarepack_core::Domain;
    use squarepack_core::{BoundaryPos, Error};
    use squarepack_core::{DomainSpec, LoopSpec};
    use std::f64::consts::PI;

    const LBRACKET: &str = "M 0 0 L 2 0 L 2 0.6 L 0.9 0.6 A 0.3 0.3 0 0 0 0.6 0.9 L 0.6 2 L 0 2 Z";

    fn poly(p: &[[f64; 2]]) -> LoopSpec {
        LoopSpec::Polygon(p.to_vec())
    }
    fn circle(c: [f64; 2], r: f64) -> LoopSpec {
        LoopSpec::Circle {
            center: c,
            radius: r,
        }
    }
    fn domain(outer: LoopSpec, holes: Vec<LoopSpec>) -> Domain {
        Domain::build(&DomainSpec {
            outer,
            holes,
            corners: Default::default(),
        })
        .unwrap()
    }
    fn build_err(outer: LoopSpec, holes: Vec<LoopSpec>) -> String {
        match Domain::build(&DomainSpec {
            outer,
            holes,
            corners: Default::default(),
        }) {
            Err(Error::Input(m)) => m,
            other => panic!("expected an input error, got {other:?}"),
        }
    }
    fn unit_square() -> LoopSpec {
        poly(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    }
    fn plate() -> LoopSpec {
        poly(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    }
    fn plate_hole() -> Domain {
        domain(plate(), vec![circle([0.6, 0.5], 0.25)])
    }
    fn lbracket() -> Domain {
        domain(
            LoopSpec::Svg(LBRACKET.into()),
            vec![circle([1.6, 0.3], 0.12), circle([0.3, 1.6], 0.12)],
        )
    }
    fn airfoil_svg() -> String {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../cases/airfoil_channel.json"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["domain"]["holes"][0]["svg"].as_str().unwrap().to_string()
    }
    fn airfoil_channel() -> Domain {
        domain(
            poly(&[[-1.0, -1.0], [3.0, -1.0], [3.0, 1.0], [-1.0, 1.0]]),
            vec![LoopSpec::Svg(airfoil_svg())],
        )
    }

    /// The airfoil's area by a fine shoelace over its Béziers, evaluated here from the path text
    /// (absolute M, C, Z only), independently of the parser and of Green's theorem on curves.
    fn airfoil_area_by_shoelace(svg: &str) -> f64 {
        let toks: Vec<&str> = svg.split_whitespace().collect();
        let num = |s: &str| s.parse::<f64>().unwrap();
        let (mut i, mut cur, mut pts) = (0, [0.0, 0.0], Vec::new());
        while i < toks.len() {
            match toks[i] {
                "M" => {
                    cur = [num(toks[i + 1]), num(toks[i + 2])];
                    i += 3;
                }
                "C" => {
                    let p: Vec<[f64; 2]> = (0..3)
                        .map(|k| [num(toks[i + 1 + 2 * k]), num(toks[i + 2 + 2 * k])])
                        .collect();
                    let n = 20_000;
                    for j in 0..n {
                        let t = j as f64 / n as f64;
                        let s = 1.0 - t;
                        let w = [s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t];
                        let q = [cur, p[0], p[1], p[2]];
                        pts.push([0, 1].map(|a| (0..4).map(|k| w[k] * q[k][a]).sum::<f64>()));
                    }
                    cur = p[2];
                    i += 7;
                }
                _ => i += 1,
            }
        }
        let n = pts.len();
        0.5 * (0..n)
            .map(|k| pts[k][0] * pts[(k + 1) % n][1] - pts[(k + 1) % n][0] * pts[k][1])
            .sum::<f64>()
    }

    #[test]
    fn areas_of_the_benchmark_cases() {
        let check = |d: Domain, exact: f64, what: &str| {
            assert!(
                (d.area() - exact).abs() <= 1e-12 * exact.abs().max(1.0),
                "{what}: {} vs {exact}",
                d.area()
            );
        };
        check(domain(unit_square(), vec![]), 1.0, "square");
        check(domain(plate(), vec![]), 2.0, "partial_directions");
        check(
            domain(
                poly(&[[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]),
                vec![],
            ),
            4.0,
            "vortex",
        );
        check(plate_hole(), 2.0 - PI * 0.25 * 0.25, "plate_hole");
        check(
            domain(circle([0.0, 0.0], 1.0), vec![circle([0.0, 0.0], 0.4)]),
            PI * (1.0 - 0.16),
            "annulus",
        );
        // The L (2·0.6 + 0.6·1.4) plus the fillet, which fills the 0.3 × 0.3 square at the inner
        // corner less the quarter disc about (0.9, 0.9); minus two discs of radius 0.12.
        let fillet = 0.09 - PI * 0.09 / 4.0;
        check(
            lbracket(),
            2.04 + fillet - 2.0 * PI * 0.12 * 0.12,
            "lbracket",
        );
        let foil = airfoil_area_by_shoelace(&airfoil_svg()).abs();
        let d = airfoil_channel();
        assert!(
            (d.area() - (8.0 - foil)).abs() < 1e-9,
            "{} vs {}",
            d.area(),
            8.0 - foil
        );
    }

    #[test]
    fn orientation_is_normalised() {
        // Outer given clockwise, hole given counter-clockwise.
        let cw = poly(&[[0.0, 0.0], [0.0, 1.0], [2.0, 1.0], [2.0, 0.0]]);
        let ccw_hole = poly(&[[0.5, 0.4], [0.7, 0.4], [0.7, 0.6], [0.5, 0.6]]);
        let d = domain(cw, vec![ccw_hole]);
        assert!(d.loops[0].signed_area() > 0.0 && d.loops[1].signed_area() < 0.0);
        assert_eq!(d.loops[0].name, "outer");
        assert_eq!(d.loops[1].name, "hole_1");
        // The start point stays where the input started; every polygon vertex stays a corner.
        assert_eq!(d.loops[0].point_at(0.0), [0.0, 0.0]);
        assert_eq!(d.loops[0].corners(), vec![0.0, 2.0, 3.0, 5.0]);
        assert!((d.area() - (2.0 - 0.04)).abs() < 1e-14);
        // Domain on the left of the tangent: the outer bottom edge runs +x, the hole's bottom -x.
        assert_eq!(d.loops[0].tangent_at(1.0), [1.0, 0.0]);
        let hole_bottom = d.closest_boundary([0.6, 0.3]);
        assert_eq!(hole_bottom.pos.loop_id, 1);
        assert!((hole_bottom.tangent[0] + 1.0).abs() < 1e-15);
        // An SVG loop run backwards keeps its corners at the same points.
        let rev = "M 0 0 L 0 2 L 0.6 2 L 0.6 0.9 A 0.3 0.3 0 0 1 0.9 0.6 L 2 0.6 L 2 0 Z";
        let a = domain(LoopSpec::Svg(LBRACKET.into()), vec![]);
        let b = domain(LoopSpec::Svg(rev.into()), vec![]);
        let pts = |d: &Domain| {
            let mut v: Vec<[f64; 2]> = d.loops[0]
                .corners()
                .iter()
                .map(|&s| d.loops[0].point_at(s))
                .collect();
            v.sort_by(|p, q| p.partial_cmp(q).unwrap());
            v
        };
        assert_eq!(pts(&a), pts(&b));
        assert!((a.area() - b.area()).abs() < 1e-14);
    }

    #[test]
    fn corners() {
        assert_eq!(
            domain(unit_square(), vec![]).loops[0].corners(),
            vec![0.0, 1.0, 2.0, 3.0]
        );
        let ann = domain(circle([0.0, 0.0], 1.0), vec![circle([0.0, 0.0], 0.4)]);
        assert!(ann.loops.iter().all(|l| l.corners().is_empty()));
        // (0,0), (2,0), (2,0.6), (0.6,2), (0,2): the fillet's ends are tangent joins.
        let lb = lbracket();
        let c: Vec<[f64; 2]> = lb.loops[0]
            .corners()
            .iter()
            .map(|&s| lb.loops[0].point_at(s))
            .collect();
        assert_eq!(c.len(), 5, "{c:?}");
        // The airfoil: only the trailing edge, which is the path's start.
        let af = airfoil_channel();
        assert_eq!(af.loops[1].corners().len(), 1);
        let te = af.loops[1].point_at(af.loops[1].corners()[0]);
        assert!((te[0] - 1.0).abs() < 1e-12 && te[1].abs() < 1e-12, "{te:?}");
    }

    #[test]
    fn contains_distance_closest() {
        let d = plate_hole();
        assert!(!d.contains([0.6, 0.5]));
        assert!(d.contains([1.5, 0.5]));
        assert!(d.contains([0.6, 0.75 + 1e-7]));
        assert!(!d.contains([0.6, 0.75 - 1e-7]));
        assert!(
            !d.contains([0.0, 0.5]),
            "on the boundary is not strictly inside"
        );
        assert!(!d.contains([2.0, 1.0]));
        assert!(d.contains([1e-9, 1e-9]));
        assert!(!d.contains([-1e-9, 0.5]));
        assert!(!d.contains([3.0, 3.0]) && !d.contains([f64::NAN, 0.0]));
        assert!((d.distance_to_boundary([0.6, 0.5]) - 0.25).abs() < 1e-14);
        assert!((d.distance_to_boundary([1.5, 0.5]) - 0.5).abs() < 1e-14);
        let b = d.closest_boundary([1.9, 0.5]);
        assert_eq!(b.pos.loop_id, 0);
        assert!((b.pos.s - 2.5).abs() < 1e-14 && (b.distance - 0.1).abs() < 1e-14);
        assert!((b.point[0] - 2.0).abs() < 1e-15 && (b.tangent[1] - 1.0).abs() < 1e-15);
        let b = d.closest_boundary([1.1, 0.5]);
        assert_eq!(b.pos.loop_id, 1);
        assert!((b.point[0] - 0.85).abs() < 1e-14 && (b.distance - 0.25).abs() < 1e-14);
        // The hole runs clockwise: at its rightmost point the tangent points down.
        assert!((b.tangent[1] + 1.0).abs() < 1e-12, "{:?}", b.tangent);
        // A point on the annulus: the arc-length position is the angle on the unit circle.
        let ann = domain(circle([0.0, 0.0], 1.0), vec![circle([0.0, 0.0], 0.4)]);
        let b = ann.closest_boundary([0.8 * 1f64.cos(), 0.8 * 1f64.sin()]);
        assert!(
            (b.distance - 0.2).abs() < 1e-13 && (b.pos.s - 1.0).abs() < 1e-12,
            "{b:?}"
        );
        // Inside the fillet's disc is outside the bracket; between the disc and the corner inside.
        let lb = lbracket();
        assert!(!lb.contains([0.7, 0.7]) && lb.contains([0.65, 0.65]));
        let r = (0.2f64 * 0.2 * 2.0).sqrt();
        assert!((lb.distance_to_boundary([0.7, 0.7]) - (0.3 - r)).abs() < 1e-12);
        assert!(!lb.contains([1.6, 0.3]) && lb.contains([1.6, 0.5]));
    }

    #[test]
    fn closest_on_the_airfoil_matches_brute_force() {
        let d = airfoil_channel();
        let foil = &d.loops[1];
        let n = 400_000;
        let samples: Vec<[f64; 2]> = (0..n)
            .map(|i| foil.point_at(foil.length() * i as f64 / n as f64))
            .collect();
        for p in [
            [0.5, 0.1],
            [-0.05, 0.0],
            [1.05, 0.01],
            [1.2, 0.0],
            [0.3, -0.3],
            [0.99, 0.0],
        ] {
            let b = d.closest_boundary(p);
            let brute = samples
                .iter()
                .map(|q| (q[0] - p[0]).hypot(q[1] - p[1]))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(b.pos.loop_id, 1, "{p:?}");
            assert!(
                b.distance <= brute + 1e-12 && brute - b.distance < 1e-7,
                "{p:?}: {} vs {brute}",
                b.distance
            );
            let q = foil.point_at(b.pos.s);
            assert!(
                (q[0] - b.point[0]).hypot(q[1] - b.point[1]) < 1e-12,
                "{p:?}"
            );
        }
        assert!(!d.contains([0.5, 0.0]) && d.contains([0.5, 0.1]) && d.contains([1.01, 0.0]));
        assert!(!d.contains([0.99, 0.0]));
    }

    #[test]
    fn positions_along_loops() {
        let d = domain(unit_square(), vec![]);
        let at = |s| BoundaryPos { loop_id: 0, s };
        assert!((d.midpoint(at(3.9), at(0.1)).s - 0.0).abs() < 1e-14);
        assert!((d.midpoint(at(0.1), at(0.3)).s - 0.2).abs() < 1e-14);
        assert!((d.midpoint(at(0.3), at(0.1)).s - 0.2).abs() < 1e-14);
        assert_eq!(d.point_at(at(5.5)), [1.0, 0.5]);
        assert_eq!(d.curve_at(at(2.25)), (0, 2, 0.25));
        let lb = lbracket();
        let l = &lb.loops[0];
        for k in 0..50 {
            let s = l.length() * k as f64 / 50.0;
            let b = lb.closest_boundary(l.point_at(s));
            assert!(
                b.distance < 1e-12 && (b.pos.s - s).abs() < 1e-10,
                "s {s}: {b:?}"
            );
        }
        let polys = lb.polylines(1e-4);
        assert_eq!(polys.len(), 3);
        for (pl, lp) in polys.iter().zip(&lb.loops) {
            assert_eq!(pl[0], lp.point_at(0.0));
            assert!(pl.len() > 10);
        }
    }

    #[test]
    fn invalid_inputs_have_their_own_messages() {
        let m = build_err(poly(&[[0.0, 0.0], [f64::NAN, 0.0], [1.0, 1.0]]), vec![]);
        assert_eq!(m, "outer loop: polygon point 2 is not finite");
        let m = build_err(
            poly(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 0.0]]),
            vec![],
        );
        assert!(
            m.starts_with("outer loop: polygon has 2 distinct point(s)"),
            "{m}"
        );
        let m = build_err(poly(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), vec![]);
        assert_eq!(m, "outer loop has zero area");
        let m = build_err(
            poly(&[[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 1.0]]),
            vec![],
        );
        assert!(m.starts_with("outer loop crosses itself at "), "{m}");
        let m = build_err(
            poly(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]),
            vec![],
        );
        assert!(
            m.starts_with("outer loop turns back on itself at "),
            "spike: {m}"
        );
        let fig8 = "M 0 0 C 1 1 2 1 2 0 C 2 -1 1 -1 0 0 C -1 1 -2 1 -2 0 C -2 -1 -3 -1 -1 0.5 Z";
        let m = build_err(plate(), vec![LoopSpec::Svg(fig8.into())]);
        assert!(m.starts_with("hole 1 crosses itself at "), "{m}");
        assert_eq!(
            build_err(plate(), vec![circle([5.0, 5.0], 0.2)]),
            "hole 1 is not inside the outer loop"
        );
        let crossing = build_err(plate(), vec![circle([0.0, 0.5], 0.25)]);
        assert_eq!(crossing, "hole 1 crosses or touches the outer loop");
        let touching = build_err(plate(), vec![circle([0.25, 0.5], 0.25)]);
        assert_eq!(touching, "hole 1 crosses or touches the outer loop");
        let m = build_err(
            plate(),
            vec![circle([0.6, 0.5], 0.2), circle([0.8, 0.5], 0.2)],
        );
        assert_eq!(m, "hole 1 and hole 2 overlap or touch");
        let m = build_err(
            plate(),
            vec![circle([0.5, 0.5], 0.2), circle([0.9, 0.5], 0.2)],
        );
        assert_eq!(
            m, "hole 1 and hole 2 overlap or touch",
            "tangent circles touch"
        );
        let m = build_err(
            plate(),
            vec![
                circle([0.3, 0.3], 0.1),
                circle([1.0, 0.5], 0.4),
                circle([1.0, 0.5], 0.1),
            ],
        );
        assert_eq!(m, "hole 3 lies inside hole 2");
        let m = build_err(
            plate(),
            vec![circle([1.0, 0.5], 0.1), circle([1.0, 0.5], 0.4)],
        );
        assert_eq!(m, "hole 1 lies inside hole 2");
        assert_eq!(
            build_err(plate(), vec![circle([1.0, 0.5], 0.0)]),
            "hole 1: circle radius must be > 0, not 0"
        );
        let m = build_err(circle([0.0, f64::INFINITY], 1.0), vec![]);
        assert_eq!(m, "outer loop: circle centre and radius must be finite");
        let m = build_err(
            plate(),
            vec![
                unit_square(),
                LoopSpec::Svg("M 0.5 0.5 L 0.6 0.5 L 0.6 0.6".into()),
            ],
        );
        assert!(m.starts_with("hole 2: SVG path is not closed"), "{m}");
    }

    #[test]
    fn closest_on_circles_and_arcs_matches_brute_force() {
        // Circle holes and lbracket's fillet arc take the closed-form projection; turned and
        // elliptical arcs (SVG) the Newton path.
        let ellipse = domain(
            LoopSpec::Svg("M 0 0 L 2 0 A 1 0.5 30 0 1 0 0 Z".into()),
            vec![],
        );
        for d in [lbracket(), plate_hole(), ellipse] {
            let samples: Vec<(usize, [f64; 2])> = d
                .loops
                .iter()
                .enumerate()
                .flat_map(|(k, lp)| {
                    let n = 200_000;
                    (0..n).map(move |i| (k, lp.point_at(lp.length() * i as f64 / n as f64)))
                })
                .collect();
            let (lo, hi) = d.bbox();
            for i in 0..60 {
                // Off the bounding box's edges, which lie on the boundary, where the samples'
                // spacing (not the projection) would set the error.
                let u = 0.013 + 0.974 * (i as f64 * 0.618_034).fract();
                let v = 0.013 + 0.974 * (i as f64 * 0.414_214 + 0.1).fract();
                let p = [lo[0] + u * (hi[0] - lo[0]), lo[1] + v * (hi[1] - lo[1])];
                let b = d.closest_boundary(p);
                let brute = samples
                    .iter()
                    .map(|(_, q)| (q[0] - p[0]).hypot(q[1] - p[1]))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    b.distance <= brute + 1e-12 && brute - b.distance < 1e-6,
                    "{p:?}: {} vs {brute}",
                    b.distance
                );
                let q = d.point_at(b.pos);
                assert!((q[0] - b.point[0]).hypot(q[1] - b.point[1]) < 1e-9, "{p:?}");
            }
        }
    }

    /// Domains of every curve kind for the lattice tests.
    fn lattice_domains() -> [Domain; 4] {
        [
            plate_hole(),
            lbracket(),
            airfoil_channel(),
            domain(unit_square(), vec![]),
        ]
    }

    /// A lattice of spacing h over d's box and two spacings beyond, its origin shifted by
    /// `shift`: (origin, nx, ny).
    fn lattice_over(d: &Domain, h: f64, shift: f64) -> ([f64; 2], usize, usize) {
        let (lo, hi) = d.bbox();
        let origin = [lo[0] - 2.0 * h + shift, lo[1] - 2.0 * h + shift];
        let nx = ((hi[0] - lo[0]) / h) as usize + 5;
        let ny = ((hi[1] - lo[1]) / h) as usize + 5;
        (origin, nx, ny)
    }

    #[test]
    fn contains_lattice_agrees_with_contains_node_by_node() {
        // Grids whose rows and columns run exactly along straight edges and through corners,
        // and turned, offset ones, on every curve kind.
        for d in &lattice_domains() {
            for (h, shift) in [(0.05, 0.0), (0.1, 0.0), (0.0371, 0.013), (0.25, -0.5)] {
                let (origin, nx, ny) = lattice_over(d, h, shift);
                let mask = d.contains_lattice(origin, h, nx, ny);
                for j in 0..ny {
                    for i in 0..nx {
                        let p = [origin[0] + i as f64 * h, origin[1] + j as f64 * h];
                        assert_eq!(mask[j * nx + i], d.contains(p), "node {p:?}, h {h}");
                    }
                }
            }
        }
    }

    #[test]
    fn maybe_within_lattice_agrees_with_maybe_within_node_by_node() {
        for d in &lattice_domains() {
            for (h, shift) in [(0.02, 0.0), (0.05, 0.0), (0.0371, 0.013), (0.25, -0.5)] {
                let (origin, nx, ny) = lattice_over(d, h, shift);
                // Two radii, as the cross field asks: one band inside, a wider one outside.
                let inside = d.contains_lattice(origin, h, nx, ny);
                let r = |k: usize| if inside[k] { h } else { 2.0 * h };
                let near = d.maybe_within_lattice(origin, h, (nx, ny), 2.0 * h, r);
                for j in 0..ny {
                    for i in 0..nx {
                        let k = j * nx + i;
                        let p = [origin[0] + i as f64 * h, origin[1] + j as f64 * h];
                        assert_eq!(near[k], d.maybe_within(p, r(k)), "node {p:?}, h {h}");
                    }
                }
            }
        }
    }

    #[test]
    fn domain_is_send_and_sync() {
        fn check<T: Send + Sync + Clone>() {}
        check::<Domain>();
    }
}
