//! Property tests of the whole pipeline (issue 7): random star-shaped outer polygons with 0–2
//! random circular or polygonal holes, a random uniform size and a random direction field must
//! give a valid mesh whose area is the domain's and which keeps every hole.
//!
//! The seed is fixed and the number of cases bounded so the test is reproducible and stays well
//! under a minute in the test profile (opt-level 2). Set `PROPTEST_CASES` to run more.

use std::f64::consts::TAU;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use squarepack_core::Domain;
use squarepack_core::Silent;
use squarepack_core::{generate, MeshResult};
use squarepack_core::{Case, MeshKind, Params, Point};
use squarepack_core::{
    CornerRule, DirectionSpec, DomainSpec, LayerRows, LayerSpec, LoopSpec, SizeSpec,
};

/// Cases per property in CI; `PROPTEST_CASES` overrides.
const CASES: u32 = 48;
/// The fixed seed of the runner's random generator (32 bytes for ChaCha).
const SEED: [u8; 32] = *b"squarepack property tests seed 7";
/// Relative tolerance on the mesh's area against `Domain::area()`.
const AREA_TOL: f64 = 1e-3;

/// A hole strictly inside the outer polygon, described in the polar frame of the star's centre.
#[derive(Clone, Debug)]
enum HoleShape {
    Circle,
    /// A regular-ish polygon of this many vertices, with per-vertex radius factors in [0.7, 1].
    Polygon(Vec<f64>),
}

#[derive(Clone, Debug)]
struct HoleGen {
    shape: HoleShape,
    /// Angle of the hole's centre around the star's centre.
    angle: f64,
    /// Distance of the hole's centre, as a fraction of the room available (see `build_case`).
    offset: f64,
    /// The hole's radius as a fraction of the room available.
    radius: f64,
    rotation: f64,
}

#[derive(Clone, Debug)]
enum DirGen {
    Angle(f64),
    Boundary,
}

#[derive(Clone, Debug)]
struct CaseGen {
    /// Radius factor (1 ± noise) at each of the star's vertices, at equally spaced angles.
    radii: Vec<f64>,
    scale: f64,
    center: Point,
    holes: Vec<HoleGen>,
    /// Target element count, from which the uniform size follows (before the caps for narrow
    /// features and circular holes in `build_case`, which can only raise it).
    elements: f64,
    direction: DirGen,
    kind: MeshKind,
}

fn hole_gen() -> impl Strategy<Value = HoleGen> {
    // Circles are the costlier kind (see the chord cap in `build_case`), so they come less often.
    let shape = prop_oneof![
        1 => Just(HoleShape::Circle),
        2 => prop::collection::vec(0.7..1.0f64, 3..9).prop_map(HoleShape::Polygon),
    ];
    (shape, 0.0..TAU, 0.0..1.0f64, 0.35..0.9f64, 0.0..TAU).prop_map(
        |(shape, angle, offset, radius, rotation)| HoleGen {
            shape,
            angle,
            offset,
            radius,
            rotation,
        },
    )
}

fn case_gen() -> impl Strategy<Value = CaseGen> {
    (
        (8usize..=40, 0.0..0.35f64)
            .prop_flat_map(|(n, noise)| prop::collection::vec(1.0 - noise..=1.0 + noise, n)),
        prop_oneof![Just(1.0), 0.01..100.0f64],
        [-10.0..10.0f64, -10.0..10.0f64],
        prop::collection::vec(hole_gen(), 0..=2),
        300.0..1800.0f64,
        prop_oneof![
            (-180.0..180.0f64).prop_map(DirGen::Angle),
            Just(DirGen::Boundary)
        ],
        prop_oneof![3 => Just(MeshKind::AllQuad), 1 => Just(MeshKind::QuadDominant)],
    )
        .prop_map(
            |(radii, scale, center, holes, elements, direction, kind)| CaseGen {
                radii,
                scale,
                center,
                holes,
                elements,
                direction,
                kind,
            },
        )
}

/// The radius of a disc about the centre that the star polygon surely contains (relative to
/// its scale): each edge lies beyond the chord of that disc between the edge's two rays.
fn star_min_radius(radii: &[f64]) -> f64 {
    // The chord between two neighbours at radii r1, r2 and angle step δ comes no closer to the
    // centre than min(r1, r2)·cos(δ/2).
    let n = radii.len();
    let half_step = TAU / n as f64 / 2.0;
    (0..n)
        .map(|i| radii[i].min(radii[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
        * half_step.cos()
}

/// Turn the generator's numbers into a case. Holes are laid out in the disc the star surely
/// contains (radius `r_in`): one hole near the centre, or two on opposite sides, strictly inside
/// and apart; the size is capped so a packed cell fits in the narrowest gap and a hole.
fn build_case(g: &CaseGen) -> Case {
    let n = g.radii.len();
    let outer: Vec<Point> = (0..n)
        .map(|i| {
            let a = TAU * i as f64 / n as f64;
            let r = g.scale * g.radii[i];
            [g.center[0] + r * a.cos(), g.center[1] + r * a.sin()]
        })
        .collect();
    let r_in = g.scale * star_min_radius(&g.radii);

    let mut holes = Vec::new();
    // The narrowest feature: a hole's radius, the gap between two holes or between a hole and
    // the outer boundary. The size is capped so that a packed cell (2d in all-quad) fits in it.
    let mut feature = f64::INFINITY;
    let mut placed: Vec<(Point, f64)> = Vec::new();
    let k = g.holes.len();
    for (j, h) in g.holes.iter().enumerate() {
        // With two holes, each gets a half-disc sector: centre at angle `base`, within a disc of
        // radius `room` that fits into its half of the inscribed disc with margin.
        let (center_dist, room) = if k == 1 {
            // One hole: centre anywhere up to 0.3·r_in out, room for the rest.
            let c = 0.3 * r_in * h.offset;
            (c, 0.55 * r_in - c)
        } else {
            // Two holes on opposite sides of the centre, each in a disc of radius 0.35·r_in
            // centred at 0.5·r_in: the discs are 0.3·r_in apart and 0.15·r_in from the outer
            // boundary.
            (0.5 * r_in, 0.35 * r_in)
        };
        let angle = if k == 1 {
            h.angle
        } else {
            g.holes[0].angle + j as f64 * std::f64::consts::PI
        };
        let c = [
            g.center[0] + center_dist * angle.cos(),
            g.center[1] + center_dist * angle.sin(),
        ];
        let radius = room * h.radius;
        feature = feature.min(radius).min(r_in - center_dist - radius);
        for (pc, pr) in &placed {
            let gap = ((c[0] - pc[0]).hypot(c[1] - pc[1])) - radius - pr;
            feature = feature.min(gap);
        }
        placed.push((c, radius));
        holes.push(match &h.shape {
            HoleShape::Circle => LoopSpec::Circle { center: c, radius },
            HoleShape::Polygon(f) => {
                let m = f.len();
                LoopSpec::Polygon(
                    (0..m)
                        .map(|i| {
                            let a = h.rotation + TAU * i as f64 / m as f64;
                            let r = radius * f[i];
                            [c[0] + r * a.cos(), c[1] + r * a.sin()]
                        })
                        .collect(),
                )
            }
        });
    }
    // Every polygon vertex a corner (a node): the area tolerance below counts only the circles'
    // chords as cutting area off.
    let domain = DomainSpec {
        outer: LoopSpec::Polygon(outer),
        holes,
        corners: CornerRule::All,
    };
    let area = Domain::build(&domain)
        .expect("generated domain must be valid")
        .area();
    // All-quad: every packed cell of side 2d ends as about 4 quads of side d, so the element
    // count is about area / d² for both kinds.
    // A circular hole's boundary is meshed by chords of length L ≈ d, which cut off about
    // π·L²/6 of area in all (independent of the radius); the mesh's area must stay within
    // AREA_TOL of the exact area, so with L up to 1.3·d the size is capped to keep that
    // inherent deficit below 80% of the tolerance.
    let circles = g
        .holes
        .iter()
        .filter(|h| matches!(h.shape, HoleShape::Circle))
        .count() as f64;
    let chord_cap = if circles > 0.0 {
        (0.8 * AREA_TOL * area / (circles * std::f64::consts::PI / 6.0 * 1.3 * 1.3)).sqrt()
    } else {
        f64::INFINITY
    };
    let size = (area / g.elements).sqrt().min(0.5 * feature).min(chord_cap);
    Case {
        name: "property".to_string(),
        description: String::new(),
        domain,
        size: SizeSpec::Constant(size),
        direction: match g.direction {
            DirGen::Angle(a) => DirectionSpec::Angle(a),
            DirGen::Boundary => DirectionSpec::Boundary,
        },
        mesh: g.kind,
        source: String::new(),
        regions: None,
        boundary_layers: Vec::new(),
        metric: None,
    }
}

fn runner(cases: u32) -> TestRunner {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(cases);
    let config = Config {
        cases,
        // The whole case is printed on failure; shrinking a pipeline run is slow, so keep it short.
        max_shrink_iters: 64,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &SEED))
}

/// What every generated case must satisfy.
fn check(case: &Case, r: &MeshResult) -> Result<(), TestCaseError> {
    check_within(case, r, 0.0)
}

/// [`check`], with element centroids allowed `outside` beyond the true boundary: a boundary
/// layer thinner than the sagitta of its wall's chords has its first rows' centroids beyond
/// the arc, as any linear element on a curved wall would.
fn check_within(case: &Case, r: &MeshResult, outside: f64) -> Result<(), TestCaseError> {
    let area = r.domain.user_area();
    let rep = &r.report;
    prop_assert!(rep.valid, "invalid mesh: {:?}", rep.problems);
    prop_assert!(
        ((rep.area - area) / area).abs() <= AREA_TOL,
        "mesh area {} vs domain area {area}",
        rep.area
    );
    let mesh_area: f64 = r
        .mesh
        .quads
        .iter()
        .map(|q| polygon_area(q.iter().map(|&v| r.mesh.points[v as usize])))
        .chain(
            r.mesh
                .triangles
                .iter()
                .map(|t| polygon_area(t.iter().map(|&v| r.mesh.points[v as usize]))),
        )
        .sum();
    prop_assert!(
        ((mesh_area - area) / area).abs() <= AREA_TOL,
        "summed element area {mesh_area} vs domain area {area}"
    );
    prop_assert_eq!(rep.holes, case.domain.holes.len(), "holes not preserved");
    prop_assert_eq!(rep.components, 1);
    if r.kind == MeshKind::AllQuad {
        prop_assert!(r.mesh.triangles.is_empty());
    }
    // No element centroid inside a hole or outside the outer loop.
    for q in &r.mesh.quads {
        let c = centroid(q.iter().map(|&v| r.mesh.points[v as usize]));
        prop_assert!(
            r.domain.user_contains(c) || r.domain.user_distance_to_boundary(c) <= outside,
            "quad {:?} has its centroid {:?} outside the domain",
            q,
            c
        );
    }
    Ok(())
}

fn polygon_area(pts: impl Iterator<Item = Point>) -> f64 {
    let pts: Vec<Point> = pts.collect();
    let n = pts.len();
    0.5 * (0..n)
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
}

fn centroid(pts: impl Iterator<Item = Point>) -> Point {
    let pts: Vec<Point> = pts.collect();
    let n = pts.len() as f64;
    let s = pts
        .iter()
        .fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
    [s[0] / n, s[1] / n]
}

#[test]
fn random_domains_give_valid_meshes_of_the_domain_area() {
    let mut runner = runner(CASES);
    let result = runner.run(&case_gen(), |g| {
        let case = build_case(&g);
        let t0 = std::time::Instant::now();
        let r = generate(&case, &Params::default(), &Silent)
            .map_err(|e| TestCaseError::fail(format!("generate failed: {e}\ncase: {case:?}")))?;
        if std::env::var("PROPERTY_VERBOSE").is_ok() {
            eprintln!(
                "{:>5} elements, {} holes, {:?}, {:?}: {:.2} s",
                r.mesh.element_count(),
                case.domain.holes.len(),
                case.mesh,
                case.direction,
                t0.elapsed().as_secs_f64()
            );
        }
        check(&case, &r).map_err(|e| TestCaseError::fail(format!("{e}\ncase: {case:?}")))
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// Mesh `case` inside a rayon pool of `threads` threads.
fn mesh_with_threads(case: &Case, threads: usize) -> MeshResult {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| generate(case, &Params::default(), &Silent))
        .unwrap_or_else(|e| panic!("{}: {e}", case.name))
}

fn point_bits(points: &[Point]) -> Vec<[u64; 2]> {
    points
        .iter()
        .map(|p| [p[0].to_bits(), p[1].to_bits()])
        .collect()
}

/// Same mesh, bit for bit, from pools of 1 and 2 threads.
fn assert_thread_independent(case: &Case) {
    let (a, b) = (mesh_with_threads(case, 1), mesh_with_threads(case, 2));
    let name = &case.name;
    assert!(
        a.mesh.element_count() > 300,
        "{name}: {}",
        a.mesh.element_count()
    );
    assert_eq!(
        point_bits(&a.packing.points),
        point_bits(&b.packing.points),
        "{name}: packed nodes differ"
    );
    assert_eq!(
        point_bits(&a.mesh.points),
        point_bits(&b.mesh.points),
        "{name}: points differ"
    );
    assert_eq!(a.mesh.quads, b.mesh.quads, "{name}: quads differ");
    assert_eq!(
        a.mesh.triangles, b.mesh.triangles,
        "{name}: triangles differ"
    );
    assert_eq!(
        a.mesh.boundary, b.mesh.boundary,
        "{name}: boundary positions differ"
    );
}

fn determinism_case(direction: &str, mesh: &str) -> Case {
    let kind: String = direction
        .chars()
        .filter(|c| c.is_alphabetic() || *c == '_')
        .collect();
    let text = format!(
        r#"{{
            "format": "squarepack-case/1",
            "name": "determinism {kind} {mesh}",
            "domain": {{
                "outer": {{"polygon": [[0, 0], [3, 0], [3.4, 1.2], [2, 2.4], [0.3, 2]]}},
                "holes": [{{"circle": {{"center": [1.2, 1.1], "radius": 0.45}}}},
                          {{"polygon": [[2.2, 0.5], [2.7, 0.6], [2.5, 1.1]]}}]
            }},
            "size": {{"expr": "0.06 + 0.04*sqrt((x-1.2)^2 + (y-1.1)^2)"}},
            "direction": {direction},
            "mesh": "{mesh}"
        }}"#
    );
    Case::from_json(&text, "determinism").unwrap()
}

/// The same case, meshed in rayon pools of 1 and 2 threads, gives the same mesh bit for bit,
/// for every direction field kind the core computes.
#[test]
fn mesh_is_independent_of_the_thread_count() {
    for (direction, mesh) in [
        (r#"{"angle": 20}"#, "all-quad"),
        (r#"{"vector_expr": ["1 + y", "x - 1"]}"#, "all-quad"),
        (
            r#"{"samples": [[0.5, 0.5, 10], [2.8, 1.5, 40]]}"#,
            "all-quad",
        ),
        (r#""boundary""#, "all-quad"),
        (r#""boundary""#, "quad-dominant"),
    ] {
        assert_thread_independent(&determinism_case(direction, mesh));
    }
}

/// Regression: the "boundary" direction field's CG solver once took its dot products with
/// rayon's parallel sum, whose rounding depends on the thread count, so the direction grid and
/// every node moved with it. Minimal case: a plain quadrilateral, uniform size.
#[test]
fn boundary_direction_grid_is_independent_of_the_thread_count() {
    let case = Case::from_json(
        r#"{"format": "squarepack-case/1", "name": "boundary directions",
            "domain": {"outer": {"polygon": [[0, 0], [2, 0], [2.3, 1], [0, 1]]}},
            "size": 0.1, "direction": "boundary"}"#,
        "determinism",
    )
    .unwrap();
    let (a, b) = (mesh_with_threads(&case, 1), mesh_with_threads(&case, 2));
    let grid = |r: &MeshResult| {
        r.fields
            .direction
            .grid()
            .map(|(_, u, v)| u.iter().chain(v).map(|x| x.to_bits()).collect::<Vec<_>>())
    };
    assert!(grid(&a) == grid(&b), "direction grids differ");
    assert_eq!(
        point_bits(&a.mesh.points),
        point_bits(&b.mesh.points),
        "points differ"
    );
}

/// A boundary layer on one loop: the first height as a share of the size, growth, rows.
#[derive(Clone, Debug)]
struct LayerGen {
    loop_pick: usize,
    first: f64,
    growth: f64,
    rows: usize,
}

fn layer_gen() -> impl Strategy<Value = LayerGen> {
    (0usize..3, 0.02..0.4f64, 1.0..1.3f64, 1usize..=8).prop_map(
        |(loop_pick, first, growth, rows)| LayerGen {
            loop_pick,
            first,
            growth,
            rows,
        },
    )
}

/// Random domains with boundary layers on one or two of their loops: a valid mesh of the
/// domain with the rows asked for, or an input error saying why the layers do not fit; never a
/// mesh error or an invalid mesh.
#[test]
fn random_domains_with_boundary_layers_mesh_or_say_why_not() {
    let mut runner = runner(CASES / 3);
    let meshed = std::cell::Cell::new(0);
    let result = runner.run(
        &(case_gen(), prop::collection::vec(layer_gen(), 1..=2)),
        |(g, layers)| {
            let mut case = build_case(&g);
            let SizeSpec::Constant(d) = case.size else {
                unreachable!()
            };
            let loops = 1 + case.domain.holes.len();
            for l in &layers {
                let k = l.loop_pick % loops;
                let name = if k == 0 {
                    "outer".to_string()
                } else {
                    format!("hole_{k}")
                };
                if case.boundary_layers.iter().all(|s| s.loop_name != name) {
                    case.boundary_layers.push(LayerSpec {
                        loop_name: name,
                        first: l.first * d,
                        growth: l.growth,
                        rows: LayerRows::Count(l.rows),
                    });
                }
            }
            match generate(&case, &Params::default(), &Silent) {
                Ok(r) => {
                    meshed.set(meshed.get() + 1);
                    // Wall chords about the size long cut a circle of radius ≥ 1.25·d (the
                    // generator's chord cap) by at most a tenth of d.
                    check_within(&case, &r, 0.1 * d)
                        .map_err(|e| TestCaseError::fail(format!("{e}\ncase: {case:?}")))?;
                    let rows: Vec<usize> =
                        r.report.boundary_layers.iter().map(|l| l.rows).collect();
                    let asked: Vec<usize> = case
                        .boundary_layers
                        .iter()
                        .map(|l| match l.rows {
                            LayerRows::Count(n) => n,
                            LayerRows::UntilIsotropic => unreachable!(),
                        })
                        .collect();
                    prop_assert_eq!(rows, asked);
                    Ok(())
                }
                Err(squarepack_core::Error::Input(m)) if m.contains("boundary_layers") => {
                    if std::env::var("PROPERTY_VERBOSE").is_ok() {
                        eprintln!("refused: {m}");
                    }
                    Ok(())
                }
                Err(e) => Err(TestCaseError::fail(format!("{e:?}\ncase: {case:?}"))),
            }
        },
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(
        meshed.get() >= (CASES / 3) as usize / 3,
        "only {} of the cases meshed",
        meshed.get()
    );
}

/// Random domains with rectangles of a random aspect (1–5) at a random angle, as many
/// elements as the square cells' case: a valid mesh of the domain, most of its elements within
/// the metric's band.
#[test]
fn random_domains_with_anisotropic_sizes_give_valid_meshes() {
    let mut runner = runner(CASES / 3);
    let result = runner.run(
        &(case_gen(), 1.0..5.0f64, -180.0..180.0f64),
        |(g, aspect, angle)| {
            let mut case = build_case(&g);
            let SizeSpec::Constant(d) = case.size else {
                unreachable!()
            };
            let along = SizeSpec::Constant(d * aspect.sqrt());
            case.metric = Some(squarepack_core::MetricSpec::AlongAcross {
                along: along.clone(),
                across: SizeSpec::Constant(d / aspect.sqrt()),
            });
            case.size = along;
            case.direction = DirectionSpec::Angle(angle);
            let r = generate(&case, &Params::default(), &Silent).map_err(|e| {
                TestCaseError::fail(format!("generate failed: {e}\ncase: {case:?}"))
            })?;
            check(&case, &r).map_err(|e| TestCaseError::fail(format!("{e}\ncase: {case:?}")))?;
            let band = r.report.metric_in_band.unwrap();
            if std::env::var("PROPERTY_VERBOSE").is_ok() {
                eprintln!(
                    "{:>5} elements, aspect {aspect:.2}: {band:.3} in band",
                    r.mesh.element_count()
                );
            }
            prop_assert!(band >= 0.6, "{band} in band\ncase: {case:?}");
            Ok(())
        },
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// Rectangles of a metric, meshed in rayon pools of 1 and 2 threads, give the same mesh bit
/// for bit.
#[test]
fn a_metric_mesh_is_independent_of_the_thread_count() {
    let text = r#"{
        "format": "squarepack-case/1", "name": "determinism metric",
        "domain": {"outer": {"polygon": [[0, 0], [3, 0], [3.4, 1.2], [2, 2.4], [0.3, 2]]},
                   "holes": [{"circle": {"center": [1.2, 1.1], "radius": 0.45}}]},
        "metric": ["400 + 300*x", "1500 - 200*y", "150*x - 100"]
    }"#;
    assert_thread_independent(&Case::from_json(text, "determinism").unwrap());
}
