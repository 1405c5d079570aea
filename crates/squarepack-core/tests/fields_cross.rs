//! The two fields of issue 2: the cross field's symmetry and smoothness, each direction kind on
//! the benchmark cases, and the size field's values, estimate and refusals.

use squarepack_core::arm_deviation_deg;
use squarepack_core::Domain;
use squarepack_core::Expr;
use squarepack_core::Fields;
use squarepack_core::{Case, Error, Params};
use squarepack_core::{DirectionSpec, DomainSpec, LoopSpec, SizeSpec};
use std::f64::consts::PI;
use std::path::PathBuf;

fn square() -> Domain {
    Domain::build(&DomainSpec {
        outer: LoopSpec::Polygon(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
        holes: vec![],
        corners: Default::default(),
    })
    .unwrap()
}

/// The benchmark case `name` from the repository's `cases/`, with its domain and fields.
fn benchmark(name: &str) -> (Case, Domain, Fields) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../cases/{name}.json"));
    let case = Case::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let domain = Domain::build(&case.domain).unwrap();
    let fields = Fields::build(&domain, &case.size, &case.direction).unwrap();
    (case, domain, fields)
}

/// Degrees between the field's cross at p and direction `deg`, modulo the cross's symmetry.
fn off(fields: &Fields, p: [f64; 2], deg: f64) -> f64 {
    arm_deviation_deg(deg.to_radians(), fields.angle_at(p))
}

#[test]
fn a_cross_and_its_quarter_turns_are_the_same_field() {
    let d = square();
    let f = |spec: DirectionSpec| Fields::build(&d, &SizeSpec::Constant(0.1), &spec).unwrap();
    let p = [0.3, 0.6];
    let a = f(DirectionSpec::Angle(10.0)).angle_at(p);
    for deg in [100.0, 190.0, -80.0, 370.0] {
        assert!(
            (f(DirectionSpec::Angle(deg)).angle_at(p) - a).abs() < 1e-12,
            "{deg}"
        );
    }
    let v = |ex: &str, ey: &str| {
        f(DirectionSpec::VectorExpr(
            Expr::parse(ex).unwrap(),
            Expr::parse(ey).unwrap(),
        ))
    };
    let a = v("1", "0").angle_at(p);
    for (ex, ey) in [("0", "1"), ("-1", "0"), ("0", "-2")] {
        assert!(
            arm_deviation_deg(v(ex, ey).angle_at(p), a) < 1e-9,
            "({ex}, {ey})"
        );
    }
}

#[test]
fn square_rot30_is_30_degrees_everywhere() {
    let (_, _, fields) = benchmark("square_rot30");
    for p in [[0.0, 0.0], [0.5, 0.5], [0.99, 0.2]] {
        assert!(off(&fields, p, 30.0) < 1e-9);
    }
}

#[test]
fn vortex_crosses_follow_the_circles() {
    let (_, _, fields) = benchmark("vortex");
    for k in 0..16 {
        let t = 2.0 * PI * k as f64 / 16.0;
        for r in [0.2, 0.5, 0.9] {
            let p = [r * t.cos(), r * t.sin()];
            let tangent = (t + PI / 2.0).to_degrees();
            assert!(
                off(&fields, p, tangent) < 1.5,
                "r {r}, angle {t}: {}°",
                off(&fields, p, tangent)
            );
        }
    }
}

#[test]
fn partial_directions_turn_smoothly_from_0_to_30_degrees() {
    let (_, _, fields) = benchmark("partial_directions");
    assert!(off(&fields, [0.1, 0.5], 0.0) < 0.5);
    assert!(off(&fields, [1.9, 0.2], 30.0) < 0.5 && off(&fields, [1.9, 0.8], 30.0) < 0.5);
    // Along the middle line the angle rises from 0 to 30 without a jump.
    let angles: Vec<f64> = (0..=40)
        .map(|k| {
            fields
                .angle_at([0.1 + 1.8 * k as f64 / 40.0, 0.5])
                .to_degrees()
        })
        .collect();
    for w in angles.windows(2) {
        assert!(w[1] >= w[0] - 0.2, "not monotone: {angles:?}");
        assert!(w[1] - w[0] < 3.0, "a jump: {angles:?}");
    }
}

#[test]
fn boundary_field_follows_the_annulus_and_lbracket_boundaries() {
    let (_, _, annulus) = benchmark("annulus");
    for k in 0..12 {
        let t = 2.0 * PI * k as f64 / 12.0;
        for r in [0.42, 0.7, 0.98] {
            let p = [r * t.cos(), r * t.sin()];
            let dev = off(&annulus, p, (t + PI / 2.0).to_degrees());
            assert!(dev < 2.0, "annulus r {r}, angle {t}: {dev}°");
        }
    }
    let (_, _, lbracket) = benchmark("lbracket");
    // Straight sides: along them; by the fillet (centre (0.9, 0.9), r 0.3): along the arc.
    for p in [[1.2, 0.02], [0.02, 1.2], [1.9, 0.3], [0.3, 1.9]] {
        assert!(
            off(&lbracket, p, 0.0) < 2.0,
            "{p:?}: {}°",
            off(&lbracket, p, 0.0)
        );
    }
    let t = 1.25 * PI; // the middle of the fillet arc
    let p = [0.9 + 0.31 * t.cos(), 0.9 + 0.31 * t.sin()];
    assert!(off(&lbracket, p, (t + PI / 2.0).to_degrees()) < 3.0);
}

/// Largest angle step between neighbouring points 0.01 apart (away from the boundary), and the
/// share of steps above 5°.
fn roughness(domain: &Domain, fields: &Fields) -> (f64, f64) {
    let ((x0, y0), (x1, y1)) = {
        let (lo, hi) = domain.bbox();
        ((lo[0], lo[1]), (hi[0], hi[1]))
    };
    let h = 0.01;
    let (mut worst, mut big, mut n) = (0.0f64, 0usize, 0usize);
    let (nx, ny) = (((x1 - x0) / h) as usize, ((y1 - y0) / h) as usize);
    for i in 0..nx {
        for j in 0..ny {
            let p = [x0 + i as f64 * h, y0 + j as f64 * h];
            let q = [p[0] + h, p[1]];
            let away = |p| domain.contains(p) && domain.distance_to_boundary(p) > 0.05;
            if away(p) && away(q) {
                let step = arm_deviation_deg(fields.angle_at(p), fields.angle_at(q));
                worst = worst.max(step);
                big += (step > 5.0) as usize;
                n += 1;
            }
        }
    }
    (worst, big as f64 / n as f64)
}

#[test]
fn boundary_field_is_smooth_inside() {
    // The annulus has no singular point: the field is smooth everywhere.
    let (_, domain, fields) = benchmark("annulus");
    let (worst, _) = roughness(&domain, &fields);
    assert!(
        worst < 5.0,
        "annulus: largest step between neighbours 0.01 apart: {worst}°"
    );
    // A plate with a hole cannot carry a smooth cross field (the cross turns four times round
    // the hole and not round the plate): it has singular points, where the direction jumps, and
    // is smooth elsewhere.
    let (_, domain, fields) = benchmark("plate_hole");
    let (_, share) = roughness(&domain, &fields);
    assert!(
        share < 0.01, // measured 0.5%: about 25 steps round each of its singular points
        "plate_hole: {:.2}% of neighbour steps above 5°",
        100.0 * share
    );
}

#[test]
fn graded_size_is_the_expression_and_the_estimate_its_integral() {
    let (_, _, fields) = benchmark("graded_square");
    let d = |x: f64, y: f64| 0.012 + 0.08 * (x * x + y * y).sqrt();
    for p in [[0.0, 0.0], [0.5, 0.25], [1.0, 1.0]] {
        let rel = (fields.size_at(p) - d(p[0], p[1])).abs() / d(p[0], p[1]);
        assert!(
            rel < 0.01,
            "{p:?}: {} vs {}",
            fields.size_at(p),
            d(p[0], p[1])
        );
    }
    // ∫ dA / d² by the midpoint rule on a fine grid.
    let n = 1000;
    let mut integral = 0.0;
    for i in 0..n {
        for j in 0..n {
            let (x, y) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
            integral += 1.0 / (d(x, y) * d(x, y)) / (n * n) as f64;
        }
    }
    let est = fields.size.estimated_elements();
    assert!(
        (est - integral).abs() / integral < 0.05,
        "estimate {est}, integral {integral}"
    );
}

#[test]
fn a_size_that_is_not_positive_somewhere_in_the_domain_is_refused_naming_the_place() {
    let d = square();
    let e = Fields::build(
        &d,
        &SizeSpec::Expr(Expr::parse("0.1 - x*y").unwrap()),
        &DirectionSpec::Angle(0.0),
    )
    .unwrap_err();
    let Error::Input(msg) = e else {
        panic!("{e:?}")
    };
    assert!(
        msg.contains("size field") && msg.contains("inside the domain") && msg.contains('('),
        "{msg}"
    );
}

#[test]
fn the_element_estimate_is_refused_past_the_limit() {
    let spec = DomainSpec {
        outer: LoopSpec::Polygon(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
        holes: vec![],
        corners: Default::default(),
    };
    let case = Case {
        name: "tiny".into(),
        description: String::new(),
        domain: spec,
        size: SizeSpec::Constant(1e-5),
        direction: DirectionSpec::Angle(0.0),
        mesh: Default::default(),
        source: String::new(),
        regions: None,
        boundary_layers: Vec::new(),
        metric: None,
    };
    let Err(Error::Input(msg)) = squarepack_core::prepare(&case, &Params::default()) else {
        panic!()
    };
    assert!(
        msg.contains("elements estimated") && msg.contains("--max-elements"),
        "{msg}"
    );
}
