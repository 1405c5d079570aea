//! Invariance under similarity (issue 20): the pipeline meshes in a local frame, so a case and
//! the same case moved, scaled and turned (with its direction field turned with it) give the
//! same mesh up to that transform: the same element count, ε_t and ε_g, and a valid mesh. What
//! double precision cannot represent is refused in the caller's units.
//!
//! The properties transform every benchmark case in `cases/` (polygon points, circle centres
//! and radii, SVG path coordinates; the size expression with x, y replaced by the inverse map
//! and multiplied by the scale; angles, vector expressions and samples turned): any rotation,
//! scales 10⁻⁶ to 10⁶, and shifts up to 10³ of the case's size must give the same mesh; shifts
//! of 10³ to 10⁷ of its size the mesh of the moved numbers moved back to the origin, and a
//! valid one of about the count of the case itself (see
//! `every_benchmark_case_far_away_meshes_as_its_numbers_moved_back` for why no more). Seeds are fixed
//! and the number of cases small, so CI is deterministic and quick; set `PROPTEST_CASES=500`
//! (say) for a longer run of each property.

use std::f64::consts::TAU;
use std::sync::OnceLock;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use squarepack_core::{generate, generate_from, MeshResult, Silent, Warm, WarmStart};
use squarepack_core::{Case, Error, MeshKind, Params, Point};
use squarepack_core::{CurveSpec, CurveUse, RegionSpec, RegionsSpec};
use squarepack_core::{DirectionSpec, DomainSpec, Expr, LoopSpec, SizeSpec};
use svgtypes::{PathParser, PathSegment};

/// Cases of the property in CI; `PROPTEST_CASES` overrides.
const CASES: u32 = 24;
/// The fixed seed of the runner's random generator (32 bytes for ChaCha).
const SEED: [u8; 32] = *b"squarepack similarity tests seed";
/// The fixed seed of the far-shift property.
const FAR_SEED: [u8; 32] = *b"squarepack similarity far  seed!";
/// Relative tolerance on ε_t and ε_g.
const REL_TOL: f64 = 1e-6;
/// Relative tolerance on the element count far from the origin (see the far property).
const FAR_COUNT_TOL: f64 = 0.05;

/// T(p) = t + s·R(α)·p.
#[derive(Clone, Copy, Debug)]
struct Similarity {
    shift: Point,
    scale: f64,
    angle: f64,
}

impl Similarity {
    fn point(&self, p: Point) -> Point {
        let (s, c) = self.angle.sin_cos();
        [
            self.shift[0] + self.scale * (c * p[0] - s * p[1]),
            self.shift[1] + self.scale * (s * p[0] + c * p[1]),
        ]
    }
    fn degrees(&self) -> f64 {
        self.angle.to_degrees()
    }

    fn case(&self, case: &Case) -> Case {
        Case {
            domain: self.domain(&case.domain),
            size: self.size(&case.size),
            direction: self.direction(&case.direction),
            regions: case.regions.as_ref().map(|r| RegionsSpec {
                curves: r
                    .curves
                    .iter()
                    .map(|(n, c)| (n.clone(), self.curve_spec(c)))
                    .collect(),
                regions: r
                    .regions
                    .iter()
                    .map(|g| RegionSpec {
                        name: g.name.clone(),
                        domain: self.domain(&g.domain),
                        size: g.size.as_ref().map(|x| self.size(x)),
                        direction: g.direction.as_ref().map(|x| self.direction(x)),
                    })
                    .collect(),
                embedded_curves: r.embedded_curves.clone(),
                embedded_points: r
                    .embedded_points
                    .iter()
                    .map(|(n, p)| (n.clone(), self.point(*p)))
                    .collect(),
            }),
            ..case.clone()
        }
    }

    /// `moved` (this similarity's [`case`](Self::case) of `case`) moved back by the shift:
    /// its geometry is `moved`'s own numbers minus the shift (the same part, moved back
    /// exactly wherever its numbers allow, as far from the origin they do), its fields those
    /// of `case` turned and scaled only.
    fn moved_back(&self, case: &Case, moved: &Case) -> Case {
        let back = Similarity {
            shift: [-self.shift[0], -self.shift[1]],
            scale: 1.0,
            angle: 0.0,
        };
        let turned = Similarity {
            shift: [0.0, 0.0],
            ..*self
        };
        let direction = |moved: &DirectionSpec, original: &DirectionSpec| match moved {
            DirectionSpec::Samples(_) => back.direction(moved),
            _ => turned.direction(original),
        };
        let mut out = turned.case(case);
        out.domain = back.domain(&moved.domain);
        out.direction = direction(&moved.direction, &case.direction);
        if let (Some(r), Some(m), Some(c)) = (&mut out.regions, &moved.regions, &case.regions) {
            r.curves = m
                .curves
                .iter()
                .map(|(n, c)| (n.clone(), back.curve_spec(c)))
                .collect();
            r.embedded_points = m
                .embedded_points
                .iter()
                .map(|(n, p)| (n.clone(), back.point(*p)))
                .collect();
            for ((g, m), c) in r.regions.iter_mut().zip(&m.regions).zip(&c.regions) {
                g.domain = back.domain(&m.domain);
                if let (Some(d), Some(o)) = (&m.direction, &c.direction) {
                    g.direction = Some(direction(d, o));
                }
            }
        }
        out
    }

    fn domain(&self, d: &DomainSpec) -> DomainSpec {
        DomainSpec {
            outer: self.loop_spec(&d.outer),
            holes: d.holes.iter().map(|h| self.loop_spec(h)).collect(),
            corners: d.corners,
        }
    }

    fn size(&self, size: &SizeSpec) -> SizeSpec {
        match size {
            SizeSpec::Constant(d) => SizeSpec::Constant(self.scale * d),
            SizeSpec::Expr(e) => {
                SizeSpec::Expr(self.expr(&format!("{}*({})", num(self.scale), self.substituted(e))))
            }
            other => panic!("no transform for the size {other:?}"),
        }
    }

    fn direction(&self, direction: &DirectionSpec) -> DirectionSpec {
        match direction {
            DirectionSpec::Boundary => DirectionSpec::Boundary,
            DirectionSpec::Angle(a) => DirectionSpec::Angle(a + self.degrees()),
            DirectionSpec::VectorExpr(ex, ey) => {
                let (s, c) = self.angle.sin_cos();
                let (x, y) = (self.substituted(ex), self.substituted(ey));
                DirectionSpec::VectorExpr(
                    self.expr(&format!("{}*({x}) - {}*({y})", num(c), num(s))),
                    self.expr(&format!("{}*({x}) + {}*({y})", num(s), num(c))),
                )
            }
            DirectionSpec::Samples(samples) => DirectionSpec::Samples(
                samples
                    .iter()
                    .map(|(p, deg)| (self.point(*p), deg + self.degrees()))
                    .collect(),
            ),
            other => panic!("no transform for the direction {other:?}"),
        }
    }

    fn curve_spec(&self, c: &CurveSpec) -> CurveSpec {
        match c {
            CurveSpec::Polyline(pts) => {
                CurveSpec::Polyline(pts.iter().map(|&p| self.point(p)).collect())
            }
            CurveSpec::Circle { center, radius } => CurveSpec::Circle {
                center: self.point(*center),
                radius: self.scale * radius,
            },
            CurveSpec::Svg(data) => CurveSpec::Svg(self.svg(data)),
        }
    }

    fn loop_spec(&self, l: &LoopSpec) -> LoopSpec {
        match l {
            LoopSpec::Polygon(pts) => {
                LoopSpec::Polygon(pts.iter().map(|&p| self.point(p)).collect())
            }
            LoopSpec::Circle { center, radius } => LoopSpec::Circle {
                center: self.point(*center),
                radius: self.scale * radius,
            },
            LoopSpec::Svg(data) => LoopSpec::Svg(self.svg(data)),
            LoopSpec::Chain(uses) => LoopSpec::Chain(
                uses.iter()
                    .map(|u| CurveUse {
                        spec: self.curve_spec(&u.spec),
                        ..u.clone()
                    })
                    .collect(),
            ),
        }
    }

    /// The path with every command made absolute and its points transformed (H and V become L).
    fn svg(&self, data: &str) -> String {
        let (mut cur, mut start) = ([0.0, 0.0], [0.0, 0.0]);
        let mut out = String::new();
        let put = |out: &mut String, p: Point| {
            let q = self.point(p);
            out.push_str(&format!(" {:?} {:?}", q[0], q[1]));
        };
        for seg in PathParser::from(data) {
            let seg = seg.expect("benchmark SVG parses");
            let base = cur;
            let pt = |abs: bool, x: f64, y: f64| {
                if abs {
                    [x, y]
                } else {
                    [base[0] + x, base[1] + y]
                }
            };
            let end = match seg {
                PathSegment::MoveTo { abs, x, y } => {
                    start = pt(abs, x, y);
                    out.push_str(" M");
                    put(&mut out, start);
                    start
                }
                PathSegment::LineTo { abs, x, y } => {
                    out.push_str(" L");
                    put(&mut out, pt(abs, x, y));
                    pt(abs, x, y)
                }
                PathSegment::HorizontalLineTo { abs, x } => {
                    let p = [if abs { x } else { base[0] + x }, base[1]];
                    out.push_str(" L");
                    put(&mut out, p);
                    p
                }
                PathSegment::VerticalLineTo { abs, y } => {
                    let p = [base[0], if abs { y } else { base[1] + y }];
                    out.push_str(" L");
                    put(&mut out, p);
                    p
                }
                PathSegment::CurveTo {
                    abs,
                    x1,
                    y1,
                    x2,
                    y2,
                    x,
                    y,
                } => {
                    out.push_str(" C");
                    put(&mut out, pt(abs, x1, y1));
                    put(&mut out, pt(abs, x2, y2));
                    put(&mut out, pt(abs, x, y));
                    pt(abs, x, y)
                }
                PathSegment::SmoothCurveTo { abs, x2, y2, x, y } => {
                    out.push_str(" S");
                    put(&mut out, pt(abs, x2, y2));
                    put(&mut out, pt(abs, x, y));
                    pt(abs, x, y)
                }
                PathSegment::Quadratic { abs, x1, y1, x, y } => {
                    out.push_str(" Q");
                    put(&mut out, pt(abs, x1, y1));
                    put(&mut out, pt(abs, x, y));
                    pt(abs, x, y)
                }
                PathSegment::SmoothQuadratic { abs, x, y } => {
                    out.push_str(" T");
                    put(&mut out, pt(abs, x, y));
                    pt(abs, x, y)
                }
                PathSegment::EllipticalArc {
                    abs,
                    rx,
                    ry,
                    x_axis_rotation,
                    large_arc,
                    sweep,
                    x,
                    y,
                } => {
                    out.push_str(&format!(
                        " A {:?} {:?} {:?} {} {}",
                        self.scale * rx,
                        self.scale * ry,
                        x_axis_rotation + self.degrees(),
                        large_arc as u8,
                        sweep as u8
                    ));
                    put(&mut out, pt(abs, x, y));
                    pt(abs, x, y)
                }
                PathSegment::ClosePath { .. } => {
                    out.push_str(" Z");
                    start
                }
            };
            cur = end;
        }
        out
    }

    /// The expression's source with x and y replaced by the inverse map's coordinates.
    fn substituted(&self, e: &Expr) -> String {
        let (s, c) = self.angle.sin_cos();
        let (dx, dy) = (
            format!("(x - {})", num(self.shift[0])),
            format!("(y - {})", num(self.shift[1])),
        );
        let inv = 1.0 / self.scale;
        let x = format!("({}*({}*{dx} + {}*{dy}))", num(inv), num(c), num(s));
        let y = format!("({}*({}*{dx} + {}*{dy}))", num(inv), num(-s), num(c));
        let src: Vec<char> = e.source().chars().collect();
        let mut out = String::new();
        let mut i = 0;
        while i < src.len() {
            let ch = src[i];
            if ch.is_ascii_alphabetic() || ch == '_' {
                let start = i;
                while i < src.len() && (src[i].is_ascii_alphanumeric() || src[i] == '_') {
                    i += 1;
                }
                let name: String = src[start..i].iter().collect();
                out.push_str(match name.as_str() {
                    "x" => &x,
                    "y" => &y,
                    _ => &name,
                });
            } else if ch.is_ascii_digit() || ch == '.' {
                // A number, with its exponent: its 'e' is not a name.
                let start = i;
                while i < src.len() && (src[i].is_ascii_digit() || src[i] == '.') {
                    i += 1;
                }
                if i < src.len() && (src[i] == 'e' || src[i] == 'E') {
                    i += 1;
                    if i < src.len() && (src[i] == '+' || src[i] == '-') {
                        i += 1;
                    }
                    while i < src.len() && src[i].is_ascii_digit() {
                        i += 1;
                    }
                }
                out.extend(&src[start..i]);
            } else {
                out.push(ch);
                i += 1;
            }
        }
        out
    }

    fn expr(&self, text: &str) -> Expr {
        Expr::parse(text).unwrap_or_else(|e| panic!("{text}: {e}"))
    }
}

/// A number as the expression language reads it, negative ones in parentheses.
fn num(x: f64) -> String {
    if x < 0.0 {
        format!("({x:e})")
    } else {
        format!("{x:e}")
    }
}

fn cases() -> Vec<Case> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 9, "the benchmark cases are in cases/");
    paths
        .iter()
        .map(|p| Case::from_file(p).unwrap_or_else(|e| panic!("{e}")))
        .collect()
}

fn mesh(case: &Case, kind: MeshKind) -> Result<MeshResult, Error> {
    let params = Params {
        mesh: Some(kind),
        ..Params::default()
    };
    generate(case, &params, &Silent)
}

/// `moved` is `reference` up to the transform: valid, the same element count, ε_t and ε_g to
/// [`REL_TOL`]; `names` say which mesh is which in a failure.
fn check_same(
    reference: &MeshResult,
    moved: &MeshResult,
    what: &str,
    names: (&str, &str),
) -> Result<(), TestCaseError> {
    let (a, b) = (&reference.report, &moved.report);
    prop_assert!(b.valid, "{}: not valid: {:?}", what, b.problems);
    prop_assert_eq!(
        reference.mesh.element_count(),
        moved.mesh.element_count(),
        "{}: element count, {} and {}",
        what,
        names.0,
        names.1
    );
    for (name, x, y) in [("ε_t", a.eps_t, b.eps_t), ("ε_g", a.eps_g, b.eps_g)] {
        prop_assert!(
            (x - y).abs() <= REL_TOL * x.abs().max(y.abs()),
            "{}: {} {} {}, {} {}",
            what,
            name,
            x,
            names.0,
            y,
            names.1
        );
    }
    Ok(())
}

/// [`check_same`] of a mesh at the origin and moved, panicking.
fn assert_same(reference: &MeshResult, moved: &MeshResult, what: &str) {
    if let Err(e) = check_same(reference, moved, what, ("at the origin", "moved")) {
        panic!("{e}");
    }
}

/// A unit square with corner `at`, side `side`, and a uniform size of side/20.
fn square(at: f64, side: f64) -> Case {
    Case {
        name: format!("square at {at:e}"),
        description: String::new(),
        source: String::new(),
        regions: None,
        boundary_layers: Vec::new(),
        metric: None,
        domain: DomainSpec {
            outer: LoopSpec::Polygon(vec![
                [at, at],
                [at + side, at],
                [at + side, at + side],
                [at, at + side],
            ]),
            holes: vec![],
            corners: Default::default(),
        },
        size: SizeSpec::Constant(0.05 * side),
        direction: DirectionSpec::Angle(0.0),
        mesh: MeshKind::AllQuad,
    }
}

fn input_error(case: &Case) -> String {
    match mesh(case, MeshKind::AllQuad) {
        Err(Error::Input(m)) => m,
        Err(e) => panic!("{}: a mesh error, not an input error: {e}", case.name),
        Ok(_) => panic!("{}: meshed", case.name),
    }
}

#[test]
fn a_square_far_from_the_origin_meshes_as_at_the_origin() {
    let reference = mesh(&square(0.0, 1.0), MeshKind::AllQuad).unwrap();
    for at in [5e6, 1e7, 1e8] {
        let case = square(at, 1.0);
        let moved = mesh(&case, MeshKind::AllQuad).unwrap_or_else(|e| panic!("{at:e}: {e}"));
        assert_same(&reference, &moved, &case.name);
        // Boundary nodes come back onto the caller's own edges, corners exactly.
        let pts = &moved.mesh.points;
        for corner in [
            [at, at],
            [at + 1.0, at],
            [at + 1.0, at + 1.0],
            [at, at + 1.0],
        ] {
            assert!(
                pts.contains(&corner),
                "{at:e}: corner {corner:?} is not a node"
            );
        }
        let on_left = pts.iter().filter(|p| p[0] == at).count();
        assert_eq!(on_left, 21, "{at:e}: nodes exactly on the edge x = {at:e}");
    }
}

#[test]
fn fields_written_about_a_far_part_mesh_as_at_the_origin() {
    // A part in global coordinates whose fields are written about its own points: moved by
    // 5·10⁶ to 3·10⁷ (exactly, in its numbers), a graded size and a vortex give the origin's
    // mesh (evaluated at the rounded caller's point instead, ε_g moved by 1.5e-5 at 10⁷ and
    // 0.5% at 3·10⁷).
    let at = |c: f64| {
        let mut case = square(c, 1.0);
        let e = |t: &str| Expr::parse(t).unwrap_or_else(|e| panic!("{t}: {e}"));
        case.size = SizeSpec::Expr(e(&format!("0.02 + 0.06*sqrt((x - {c})^2 + (y - {c})^2)")));
        case.direction = DirectionSpec::VectorExpr(
            e(&format!("-(y - {})", c + 0.5)),
            e(&format!("x - {}", c + 0.5)),
        );
        case
    };
    for kind in KINDS {
        let reference = mesh(&at(0.0), kind).unwrap();
        for c in [5e6, 1e7, 12345678.0, -7e6, 3e7] {
            let moved = mesh(&at(c), kind).unwrap();
            assert_same(&reference, &moved, &format!("at {c:e} ({})", kind.name()));
        }
    }
}

#[test]
fn a_large_square_far_away_meshes_as_a_unit_square() {
    let reference = mesh(&square(0.0, 1.0), MeshKind::AllQuad).unwrap();
    for at in [1e100, -1e140] {
        let moved = mesh(&square(at, at.abs()), MeshKind::AllQuad).unwrap();
        assert_same(&reference, &moved, &format!("side {at:e} at {at:e}"));
    }
}

#[test]
fn what_double_precision_cannot_hold_is_refused_in_the_callers_units() {
    // A unit square at 1e100 is one point in double precision.
    let m = input_error(&square(1e100, 1.0));
    assert!(
        m.starts_with("outer loop is too small for where it is") && m.contains("1.000e100"),
        "{m}"
    );
    // Squares of coordinates near 1e154 overflow.
    let m = input_error(&square(1e154, 1e154));
    assert!(
        m.starts_with("outer loop: coordinates up to 2.000e154 are beyond 1e150"),
        "{m}"
    );
    // Areas of a part 1e-160 across underflow.
    let m = input_error(&square(0.0, 1e-160));
    assert!(
        m.starts_with("outer loop is 1.000e-160 across, below 1e-150"),
        "{m}"
    );
    // A hole of a micrometre in a part at 1e7 (ten orders of magnitude) is named.
    let mut case = square(1e7, 1.0);
    case.domain.holes.push(LoopSpec::Circle {
        center: [1e7 + 0.5, 1e7 + 0.5],
        radius: 1e-6,
    });
    let m = input_error(&case);
    assert!(m.starts_with("hole 1 is too small for where it is"), "{m}");
}

#[test]
fn problems_found_in_the_local_frame_name_the_callers_points() {
    // Two holes that overlap, far from the origin: the message names the pair, and a point in
    // it (if any) is in the caller's coordinates.
    let mut case = square(1e7, 1.0);
    let bow_tie = [[0.2, 0.2], [0.8, 0.8], [0.8, 0.2], [0.2, 0.7]];
    case.domain.holes = vec![LoopSpec::Polygon(
        bow_tie.iter().map(|p| [1e7 + p[0], 1e7 + p[1]]).collect(),
    )];
    let m = input_error(&case);
    let point = m
        .strip_prefix("hole 1 crosses itself at (")
        .and_then(|rest| rest.split_once(')'))
        .and_then(|(p, _)| p.split_once(", "))
        .map(|(x, y)| [x.parse::<f64>().unwrap(), y.parse::<f64>().unwrap()]);
    let Some(p) = point else {
        panic!("{m}");
    };
    let inside = |v: f64| (1e7 + 0.2..=1e7 + 0.8).contains(&v);
    assert!(inside(p[0]) && inside(p[1]), "{m}");
}

#[test]
fn the_callers_area_and_box_come_from_the_callers_numbers() {
    let refs = references();
    let case = &refs
        .iter()
        .find(|r| r.0.name == "plate_hole")
        .expect("plate_hole is a benchmark case")
        .0;
    let prepared = squarepack_core::prepare(case, &Params::default()).unwrap();
    let d = &prepared.domain;
    let exact = 2.0 - std::f64::consts::PI / 16.0;
    assert!(
        (d.user_area() - exact).abs() <= 1e-14 * exact,
        "{}",
        d.user_area()
    );
    let (lo, hi) = d.user_bbox();
    assert!(lo == [0.0, 0.0] && (hi[0] - 2.0).abs() < 1e-15 && (hi[1] - 1.0).abs() < 1e-15);
}

#[test]
fn a_disc_turns_with_its_first_hole() {
    // A circular outer loop has no direction of its own; its off-centre hole gives one, so a
    // uniform direction field turned with the case gives the same mesh.
    let case = Case {
        name: "disc".into(),
        description: String::new(),
        source: String::new(),
        regions: None,
        boundary_layers: Vec::new(),
        metric: None,
        domain: DomainSpec {
            outer: LoopSpec::Circle {
                center: [0.3, -0.2],
                radius: 1.0,
            },
            holes: vec![
                LoopSpec::Circle {
                    center: [0.7, 0.1],
                    radius: 0.2,
                },
                LoopSpec::Polygon(vec![[-0.4, -0.5], [-0.1, -0.6], [-0.2, -0.3]]),
            ],
            corners: Default::default(),
        },
        size: SizeSpec::Constant(0.08),
        direction: DirectionSpec::Angle(20.0),
        mesh: MeshKind::AllQuad,
    };
    let reference = mesh(&case, MeshKind::AllQuad).unwrap();
    for (angle, scale, shift) in [
        (0.7, 3.0, [10.0, -4.0]),
        (2.9, 1e-4, [2e-4, 1e-4]),
        (4.4, 250.0, [-1e4, 3e4]),
    ] {
        let t = Similarity {
            shift,
            scale,
            angle,
        };
        let moved = mesh(&t.case(&case), MeshKind::AllQuad).unwrap();
        assert_same(&reference, &moved, &format!("disc under {t:?}"));
    }
}

#[test]
fn warm_starts_far_from_the_origin_come_and_go_in_the_callers_coordinates() {
    let case = square(1e7, 1.0);
    let first = mesh(&case, MeshKind::AllQuad).unwrap();
    let packing = &first.packing;
    let inside = |v: f64| (1e7..=1e7 + 1.0).contains(&v);
    assert!(packing.points.iter().all(|p| inside(p[0]) && inside(p[1])));
    assert!(
        packing.side.iter().all(|&s| (s - 0.1).abs() < 1e-3),
        "sides in the caller's units"
    );
    let face: Vec<usize> = (0..packing.points.len())
        .filter(|&i| packing.boundary[i].is_none())
        .collect();
    let cells: Vec<Point> = face.iter().map(|&i| packing.points[i]).collect();
    let sides: Vec<f64> = face.iter().map(|&i| packing.side[i]).collect();
    let angles: Vec<f64> = face.iter().map(|&i| packing.angle[i]).collect();
    let params = Params::default();
    let warm = [
        Warm::Result(&first),
        Warm::Cells(WarmStart {
            cells: &cells,
            sides: Some(&sides),
            angles: Some(&angles),
        }),
    ];
    for w in warm {
        let again = generate_from(&case, &params, Some(w), &Silent).unwrap();
        assert!(again.report.valid, "{:?}", again.report.problems);
        assert_eq!(again.mesh.element_count(), first.mesh.element_count());
        // Started from an equilibrium, the packing stays near it.
        assert!(again.packing_stats.iterations < first.packing_stats.iterations);
    }
}

/// Every benchmark case meshed at the origin, in both kinds (shared by the properties).
fn references() -> &'static [(Case, [MeshResult; 2])] {
    static REFERENCES: OnceLock<Vec<(Case, [MeshResult; 2])>> = OnceLock::new();
    REFERENCES.get_or_init(|| {
        cases()
            .into_iter()
            .map(|c| {
                let m = KINDS.map(|k| mesh(&c, k).unwrap_or_else(|e| panic!("{}: {e}", c.name)));
                (c, m)
            })
            .collect()
    })
}

const KINDS: [MeshKind; 2] = [MeshKind::AllQuad, MeshKind::QuadDominant];

/// Run `check(case, kind, t, reference, moved, what)` on random (benchmark case, kind,
/// similarity t) triples, the shift between 10^`shift.0` and 10^`shift.1` of the case's scale
/// in a random direction; `reference` is the case's mesh at the origin, `moved` the moved
/// case's.
fn for_random_similarities(
    seed: &[u8; 32],
    shift: (f64, f64),
    check: impl Fn(
        &Case,
        MeshKind,
        &Similarity,
        &MeshResult,
        &MeshResult,
        &str,
    ) -> Result<(), TestCaseError>,
) {
    let refs = references();
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CASES);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, seed));
    let strategy = (
        0..refs.len(),
        0..KINDS.len(),
        0.0..TAU,
        -6.0..6.0f64,
        (shift.0..shift.1, 0.0..TAU),
    );
    runner
        .run(
            &strategy,
            |(c, k, angle, log_scale, (log_shift, towards))| {
                let scale = 10f64.powf(log_scale);
                let r = scale * 10f64.powf(log_shift);
                let t = Similarity {
                    shift: [r * towards.cos(), r * towards.sin()],
                    scale,
                    angle,
                };
                let (case, reference) = (&refs[c].0, &refs[c].1[k]);
                let what = format!("{} ({}) under {t:?}", case.name, KINDS[k].name());
                let moved = mesh(&t.case(case), KINDS[k])
                    .map_err(|e| TestCaseError::fail(format!("{what}: {e}")))?;
                check(case, KINDS[k], &t, reference, &moved, &what)
            },
        )
        .unwrap();
}

/// Any rotation, scales 10⁻⁶ to 10⁶, shifts up to 10³ of the case's size: the same mesh.
#[test]
fn every_benchmark_case_meshes_alike_after_a_random_similarity() {
    for_random_similarities(&SEED, (-1.0, 3.0), |_, _, _, reference, moved, what| {
        check_same(reference, moved, what, ("at the origin", "moved"))
    });
}

/// Shifts of 10³ to 10⁷ of the case's size. The moved case's numbers are rounded there to
/// 10⁻¹³–10⁻⁹ of its size: it is the case at the origin perturbed in its last bits, and the
/// packing's outcome depends on every bit (at the origin, moving plate_hole by 1e-15 changes
/// its mesh from 1138 to 1109 elements). So against the case at the origin only a valid mesh
/// with the element count within [`FAR_COUNT_TOL`] is asserted; the same mesh (count, ε_t and
/// ε_g to [`REL_TOL`]) is asserted against the moved case's own numbers moved back to the
/// origin, which is the same part.
#[test]
fn every_benchmark_case_far_away_meshes_as_its_numbers_moved_back() {
    for_random_similarities(
        &FAR_SEED,
        (3.0, 7.0),
        |case, kind, t, reference, moved, what| {
            prop_assert!(
                moved.report.valid,
                "{}: not valid: {:?}",
                what,
                moved.report.problems
            );
            let (a, b) = (
                reference.mesh.element_count() as f64,
                moved.mesh.element_count() as f64,
            );
            prop_assert!(
                (a - b).abs() <= FAR_COUNT_TOL * a,
                "{}: {} elements, {} at the origin",
                what,
                b,
                a
            );
            let back = mesh(&t.moved_back(case, &t.case(case)), kind)
                .map_err(|e| TestCaseError::fail(format!("{what}, moved back: {e}")))?;
            check_same(&back, moved, what, ("moved back", "far"))
        },
    );
}
