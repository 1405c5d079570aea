//! Cases of several regions (format 2): every region meshed, the mesh conforming across the
//! curves they share, the regions' areas adding up, each region's own direction followed, and
//! bad region input refused with one clear message.

use std::collections::HashMap;

use squarepack_core::{
    generate, Case, DirectionSpec, MeshKind, MeshResult, Params, Silent, SizeSpec,
};

fn read(name: &str) -> Case {
    let path = format!("{}/../../cases/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Case::from_file(path).expect("the case reads")
}

fn mesh(case: &Case, kind: MeshKind) -> MeshResult {
    let params = Params {
        mesh: Some(kind),
        ..Params::default()
    };
    generate(case, &params, &Silent).expect("a valid mesh")
}

fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// The elements (index, region) on each side of every edge.
fn edge_users(r: &MeshResult) -> HashMap<(u32, u32), Vec<(usize, u32)>> {
    let m = &r.mesh;
    let region = &r.regions.as_ref().expect("regions").element_region;
    let mut users: HashMap<(u32, u32), Vec<(usize, u32)>> = HashMap::new();
    let elements = m
        .quads
        .iter()
        .map(|q| q.to_vec())
        .chain(m.triangles.iter().map(|t| t.to_vec()));
    for (e, el) in elements.enumerate() {
        for k in 0..el.len() {
            let (a, b) = (el[k], el[(k + 1) % el.len()]);
            users.entry(key(a, b)).or_default().push((e, region[e]));
        }
    }
    users
}

fn element_area(r: &MeshResult, e: usize) -> f64 {
    let m = &r.mesh;
    let el: Vec<u32> = if e < m.quads.len() {
        m.quads[e].to_vec()
    } else {
        m.triangles[e - m.quads.len()].to_vec()
    };
    let p: Vec<[f64; 2]> = el.iter().map(|&v| m.points[v as usize]).collect();
    0.5 * (0..p.len())
        .map(|k| {
            let (a, b) = (p[k], p[(k + 1) % p.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
}

/// Valid as a whole and region by region; each region's elements cover its area, and together
/// the domain's; along every curve two regions share, each mesh edge has one element of each.
fn check_regions(name: &str, kind: MeshKind) -> MeshResult {
    let case = read(name);
    let spec = case.regions.clone().expect("a case of regions");
    let r = mesh(&case, kind);
    assert!(r.report.valid, "{name}: {:?}", r.report.problems);
    let out = r.regions.as_ref().expect("regions");
    assert_eq!(out.names.len(), spec.regions.len());
    assert_eq!(out.element_region.len(), r.mesh.element_count());
    let mut area = vec![0.0; out.names.len()];
    for e in 0..r.mesh.element_count() {
        let a = element_area(&r, e);
        assert!(a > 0.0, "{name}: element {e} is inverted or degenerate");
        area[out.element_region[e] as usize] += a;
    }
    for (f, rep) in out.reports.iter().enumerate() {
        assert!(
            rep.valid,
            "{name}: region {}: {:?}",
            out.names[f], rep.problems
        );
        assert!(
            (area[f] - rep.area).abs() <= 1e-9 * rep.area,
            "{name}: region {} elements cover {}, its area is {}",
            out.names[f],
            area[f],
            rep.area
        );
    }
    let total: f64 = area.iter().sum();
    assert!((total - r.report.area).abs() <= 1e-9 * r.report.area);
    // The regions on either side of each curve, from the case.
    let mut sides: Vec<Vec<u32>> = vec![Vec::new(); spec.curves.len()];
    for (f, g) in spec.regions.iter().enumerate() {
        for lp in std::iter::once(&g.domain.outer).chain(&g.domain.holes) {
            if let squarepack_core::LoopSpec::Chain(uses) = lp {
                for u in uses {
                    sides[u.curve].push(f as u32);
                }
            }
        }
    }
    let users = edge_users(&r);
    let mut shared_edges = 0;
    for &([a, b], c) in &out.curve_edges {
        let by = &users[&key(a, b)];
        let mut regions: Vec<u32> = by.iter().map(|x| x.1).collect();
        regions.sort_unstable();
        let mut expected = sides[c as usize].clone();
        if spec.embedded_curves.contains(&(c as usize)) {
            // Inside one region: an element of it on each side.
            expected = vec![by[0].1; 2];
        }
        expected.sort_unstable();
        assert_eq!(
            regions, expected,
            "{name}: edge {a}-{b} on curve '{}' has elements of regions {regions:?}",
            spec.curves[c as usize].0
        );
        shared_edges += usize::from(expected.len() == 2);
    }
    assert!(shared_edges > 0, "{name}: no shared curve was meshed");
    // No edge is used by more than two elements, and only curve edges by one.
    let on_curve: std::collections::HashSet<(u32, u32)> = out
        .curve_edges
        .iter()
        .map(|(e, _)| key(e[0], e[1]))
        .collect();
    for (e, by) in &users {
        assert!(
            by.len() <= 2,
            "{name}: edge {e:?} is used {} times",
            by.len()
        );
        if by.len() == 1 {
            assert!(
                on_curve.contains(e),
                "{name}: edge {e:?} is a free edge off every curve"
            );
        }
    }
    r
}

#[test]
fn laminate_plies_conform_in_both_kinds() {
    for kind in [MeshKind::AllQuad, MeshKind::QuadDominant] {
        check_regions("laminate_3ply", kind);
    }
}

#[test]
fn plate_with_an_inclusion_conforms_along_the_circle() {
    for kind in [MeshKind::AllQuad, MeshKind::QuadDominant] {
        let r = check_regions("plate_inclusion", kind);
        // The circle's nodes lie on it, from both sides.
        let out = r.regions.as_ref().unwrap();
        let c = out
            .curve_names
            .iter()
            .position(|n| n == "interface")
            .unwrap() as u32;
        let mut n = 0;
        for &([a, b], curve) in &out.curve_edges {
            if curve != c {
                continue;
            }
            for v in [a, b] {
                let p = r.mesh.points[v as usize];
                let d = ((p[0] - 1.0).hypot(p[1] - 0.5) - 0.25).abs();
                // The packed nodes sit on the circle; a split midpoint is pulled toward the
                // chord where the curve would fold its sub-quad (less than its sagitta).
                let packed = (v as usize) < r.packing.points.len();
                let tol = if packed { 1e-9 } else { 1e-3 };
                assert!(d <= tol, "node {v} is {d} off the interface circle");
                n += 1;
            }
        }
        assert!(n > 20);
    }
}

#[test]
fn six_regions_sharing_arcs_conform() {
    for kind in [MeshKind::AllQuad, MeshKind::QuadDominant] {
        check_regions("rotor_stator", kind);
    }
}

#[test]
fn embedded_curves_are_edges_and_embedded_points_nodes() {
    for kind in [MeshKind::AllQuad, MeshKind::QuadDominant] {
        let r = check_regions("plate_weld", kind);
        let out = r.regions.as_ref().unwrap();
        // The weld runs from (0.3, 0.3) to (1.1, 0.55): its edges' nodes lie on it, and its
        // edges add up to its length.
        let weld = out.curve_names.iter().position(|n| n == "weld").unwrap() as u32;
        let (a, b) = ([0.3f64, 0.3f64], [1.1f64, 0.55f64]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let mut total = 0.0;
        for &([p, q], c) in &out.curve_edges {
            if c != weld {
                continue;
            }
            let (p, q) = (r.mesh.points[p as usize], r.mesh.points[q as usize]);
            for v in [p, q] {
                let off =
                    ((b[0] - a[0]) * (v[1] - a[1]) - (b[1] - a[1]) * (v[0] - a[0])).abs() / len;
                assert!(
                    off <= 2e-9,
                    "{kind:?}: weld node {v:?} is {off} off the weld"
                );
            }
            total += (q[0] - p[0]).hypot(q[1] - p[1]);
        }
        assert!(
            (total - len).abs() <= 1e-9,
            "{kind:?}: weld edges add up to {total}, not {len}"
        );
        // The ply drop is the arc of radius 0.5 from (1.3, 0.2) to (1.6, 0.8), counter-clockwise:
        // its centre lies left of the chord, sqrt(r² − (c/2)²) from its middle.
        let arc = out
            .curve_names
            .iter()
            .position(|n| n == "ply_drop")
            .unwrap() as u32;
        let (p0, p1, radius) = ([1.3f64, 0.2f64], [1.6f64, 0.8f64], 0.5f64);
        let (dx, dy) = (p1[0] - p0[0], p1[1] - p0[1]);
        let chord = dx.hypot(dy);
        let h = (radius * radius - 0.25 * chord * chord).sqrt();
        let centre = [
            0.5 * (p0[0] + p1[0]) - h * dy / chord,
            0.5 * (p0[1] + p1[1]) + h * dx / chord,
        ];
        let mut on_arc = 0;
        for &([p, q], c) in &out.curve_edges {
            if c != arc {
                continue;
            }
            for v in [p, q] {
                let x = r.mesh.points[v as usize];
                let off = ((x[0] - centre[0]).hypot(x[1] - centre[1]) - radius).abs();
                assert!(
                    off <= 1e-9,
                    "{kind:?}: ply-drop node {x:?} is {off} off the arc"
                );
                on_arc += 1;
            }
        }
        assert!(on_arc >= 16, "{kind:?}: {on_arc} node ends on the ply drop");
        // The sensors are nodes of elements, where they were asked for.
        let used: std::collections::HashSet<u32> = r
            .mesh
            .quads
            .iter()
            .flatten()
            .chain(r.mesh.triangles.iter().flatten())
            .copied()
            .collect();
        let given = [("sensor_a", [0.5, 0.8]), ("sensor_b", [1.75, 0.15])];
        assert_eq!(out.point_names.len(), 2);
        for (name, at) in given {
            let k = out.point_names.iter().position(|n| n == name).unwrap();
            let v = out.point_nodes[k];
            let p = r.mesh.points[v as usize];
            assert!(
                (p[0] - at[0]).abs() <= 1e-9 && (p[1] - at[1]).abs() <= 1e-9,
                "{name} at {p:?}"
            );
            assert!(used.contains(&v), "{name} is not a node of any element");
        }
    }
}

#[test]
fn each_ply_follows_its_own_angle_away_from_its_edges() {
    let mut case = read("laminate_3ply");
    let d = 0.02;
    case.size = SizeSpec::Constant(d);
    let r = mesh(&case, MeshKind::AllQuad);
    assert!(r.report.valid, "{:?}", r.report.problems);
    let out = r.regions.as_ref().unwrap();
    let spec = case.regions.as_ref().unwrap();
    for (f, g) in spec.regions.iter().enumerate() {
        let Some(DirectionSpec::Angle(angle)) = g.direction else {
            panic!("each ply has an angle")
        };
        let (y0, y1) = (0.5 * f as f64, 0.5 * (f + 1) as f64);
        let far = |p: [f64; 2]| {
            let dist = (p[1] - y0).min(y1 - p[1]).min(p[0]).min(4.0 - p[0]);
            dist > 3.0 * d
        };
        let (mut sum, mut n) = (0.0, 0);
        for (e, q) in r.mesh.quads.iter().enumerate() {
            if out.element_region[e] != f as u32 {
                continue;
            }
            for k in 0..4 {
                let (a, b) = (
                    r.mesh.points[q[k] as usize],
                    r.mesh.points[q[(k + 1) % 4] as usize],
                );
                if !(far(a) && far(b)) {
                    continue;
                }
                let theta = (b[1] - a[1]).atan2(b[0] - a[0]).to_degrees() - angle;
                let dev = (theta.rem_euclid(90.0)).min(90.0 - theta.rem_euclid(90.0));
                sum += dev;
                n += 1;
            }
        }
        assert!(n > 50, "ply {}: only {n} edges far from its edges", g.name);
        let mean = sum / n as f64;
        eprintln!(
            "ply {}: mean deviation {mean:.2} deg over {n} edges",
            g.name
        );
        // Issue 14's bound. Measured at d = 0.02 (a ply 25 d thick): 0.32, 0.82 and 1.38
        // degrees; at d = 0.03 the third ply is at 2.2, its middle band then only 11 d wide.
        assert!(mean <= 2.0, "ply {}: mean deviation {mean:.2} deg", g.name);
    }
}

fn error_of(json: &str) -> String {
    match Case::from_json(json, "bad.json") {
        Err(e) => e.to_string(),
        Ok(case) => match generate(&case, &Params::default(), &Silent) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("meshed: {json}"),
        },
    }
}

const ONE_SQUARE: &str = r#""a": {"polyline": [[0,0],[1,0]]}, "b": {"polyline": [[1,0],[1,1]]},
    "c": {"polyline": [[1,1],[0,1]]}, "d": {"polyline": [[0,1],[0,0]]}"#;
const SECOND_SQUARE: &str = r#", "e": {"polyline": [[1,0],[2,0]]},
    "f": {"polyline": [[2,0],[2,1]]}, "g": {"polyline": [[2,1],[1,1]]}"#;

fn case_of(curves: &str, regions: &str) -> String {
    format!(
        r#"{{"format": "squarepack-case/2", "curves": {{{curves}}}, "regions": [{regions}],
            "size": 0.1, "direction": {{"angle": 0}}}}"#
    )
}

fn one_square(regions: &str) -> String {
    case_of(ONE_SQUARE, regions)
}

fn two_squares(regions: &str) -> String {
    case_of(&format!("{ONE_SQUARE}{SECOND_SQUARE}"), regions)
}

#[test]
fn two_squares_sharing_a_side_mesh() {
    let json = two_squares(
        r#"{"name": "left", "outer": ["a", "b", "c", "d"]},
           {"name": "right", "outer": ["e", "f", "g", "-b"], "direction": {"angle": 30}}"#,
    );
    let case = Case::from_json(&json, "two.json").unwrap();
    let r = generate(&case, &Params::default(), &Silent).unwrap();
    assert!(r.report.valid);
    assert!((r.report.area - 2.0).abs() < 1e-9);
}

#[test]
fn bad_regions_are_refused_with_one_clear_line() {
    let cases = [
        (
            one_square(r#"{"name": "left", "outer": ["a", "b", "c", "x"]}"#),
            "regions[0].outer[3]: unknown curve 'x'",
        ),
        (
            one_square(
                r#"{"name": "left", "outer": ["a", "b", "c", "d"]},
                   {"name": "again", "outer": ["a", "b", "c", "d"]}"#,
            ),
            "so the regions have no outer boundary",
        ),
        (
            two_squares(
                r#"{"name": "left", "outer": ["a", "b", "c", "d"]},
                   {"name": "left", "outer": ["e", "f", "g", "-b"]}"#,
            ),
            "regions[1].name: 'left' is the name of regions[0] already",
        ),
        (
            one_square(r#"{"name": "left", "outer": ["a", "c", "b", "d"]}"#),
            "must run end to end",
        ),
        (
            one_square(r#"{"name": "left", "outer": ["a", "b", "c", "d"], "size": -1}"#),
            "regions[0].size: must be > 0",
        ),
        (
            two_squares(r#"{"name": "left", "outer": ["a", "b", "c", "d"]}"#),
            "curve 'e' is used by no region",
        ),
        (
            // A triangle inside the square, on the same side of the square's side b.
            case_of(
                &format!(
                    "{ONE_SQUARE}, {}",
                    r#""c2": {"polyline": [[1,1],[0.5,0.5]]}, "d2": {"polyline": [[0.5,0.5],[1,0]]}"#
                ),
                r#"{"name": "square", "outer": ["a", "b", "c", "d"]},
                   {"name": "inside", "outer": ["b", "c2", "d2"]}"#,
            ),
            "regions 'square' and 'inside' lie on the same side of curve 'b', so they overlap",
        ),
        (
            one_square(
                r#"{"name": "left", "outer": ["a", "b", "c", "d"], "size": {"expr": "x - 0.5"}}"#,
            ),
            "region 'left': size",
        ),
        (
            // The right square has a side of its own where it touches the left one.
            case_of(
                &format!(
                    "{ONE_SQUARE}{SECOND_SQUARE}, {}",
                    r#""b2": {"polyline": [[1,1],[1,0]]}"#
                ),
                r#"{"name": "left", "outer": ["a", "b", "c", "d"]},
                   {"name": "right", "outer": ["e", "f", "g", "b2"]}"#,
            ),
            "curves 'b' and 'b2' run along each other",
        ),
        (
            one_square(
                r#"{"name": "left", "outer": ["a", "b", "c", "d"], "direction": {"vector_expr": ["0", "0"]}}"#,
            ),
            "regions[0].direction.vector_expr: the vector is (0, 0) everywhere",
        ),
        (
            case_of(
                &format!(
                    "{ONE_SQUARE}, {}",
                    r#""e": {"polyline": [[3,0],[4,0],[4,1],[3,1],[3,0]]}"#
                ),
                r#"{"name": "left", "outer": ["a", "b", "c", "d"]}, {"name": "far", "outer": ["e"]}"#,
            ),
            "the regions make 2 separate parts",
        ),
        (
            embedded(r#""curves": ["weld"]"#, r#"[[0.5,0.5],[1.5,0.5]]"#),
            "embedded curve 'weld' is not inside one region",
        ),
        (
            embedded(r#""points": {"probe": [2, 2]}"#, r#"[[0.2,0.5],[0.8,0.5]]"#),
            "embedded point 'probe' at (2, 2) is not inside a region",
        ),
        (
            embedded(
                r#""points": {"probe": [1, 0.5]}"#,
                r#"[[0.2,0.5],[0.8,0.5]]"#,
            ),
            "embedded point 'probe' at (1, 0.5) is not inside a region (or lies on a curve)",
        ),
        (
            embedded(
                r#""points": {"probe": [0.5, 0.5]}"#,
                r#"[[0.2,0.5],[0.8,0.5]]"#,
            ),
            "embedded point 'probe' lies on embedded curve 'weld'",
        ),
        (
            embedded(r#""curves": ["-weld"]"#, r#"[[0.2,0.5],[0.8,0.5]]"#),
            "an embedded curve has no direction",
        ),
    ];
    for (json, expected) in cases {
        let msg = error_of(&json);
        assert!(msg.contains(expected), "expected '{expected}' in: {msg}");
        assert!(msg.starts_with("bad.json: "), "names the file: {msg}");
        assert!(!msg.contains('\n'), "one line: {msg}");
    }
}

/// The unit square with a curve "weld" through the points `weld`, and `embedded` as the
/// inside of the case's "embedded" object (the weld is embedded unless that says otherwise).
fn embedded(embedded: &str, weld: &str) -> String {
    let embedded = if embedded.contains("curves") {
        embedded.to_string()
    } else {
        format!(r#""curves": ["weld"], {embedded}"#)
    };
    format!(
        r#"{{"format": "squarepack-case/2",
            "curves": {{{ONE_SQUARE}, "weld": {{"polyline": {weld}}}}},
            "regions": [{{"name": "plate", "outer": ["a", "b", "c", "d"]}}],
            "embedded": {{{embedded}}},
            "size": 0.1, "direction": {{"angle": 0}}}}"#
    )
}

/// The same mesh of a case of regions, bit for bit, from pools of 1 and 2 threads.
#[test]
fn regions_mesh_alike_on_any_number_of_threads() {
    for name in ["rotor_stator", "plate_weld"] {
        let case = read(name);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| generate(&case, &Params::default(), &Silent))
                .unwrap()
        };
        let (a, b) = (run(1), run(2));
        let bits = |r: &MeshResult| -> Vec<u64> {
            r.mesh
                .points
                .iter()
                .flat_map(|p| [p[0].to_bits(), p[1].to_bits()])
                .collect()
        };
        assert_eq!(bits(&a), bits(&b), "{name}: points differ");
        assert_eq!(a.mesh.quads, b.mesh.quads, "{name}: quads differ");
        assert_eq!(
            a.regions.as_ref().unwrap().element_region,
            b.regions.as_ref().unwrap().element_region
        );
    }
}

/// Warm remeshing is refused for a case of regions, in one line, rather than done wrong.
#[test]
fn warm_remeshing_of_regions_is_refused_clearly() {
    let case = read("laminate_3ply");
    let first = generate(&case, &Params::default(), &Silent).unwrap();
    let again = squarepack_core::generate_from(
        &case,
        &Params::default(),
        Some(squarepack_core::Warm::Result(&first)),
        &Silent,
    );
    let msg = match again {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a warm start of regions meshed"),
    };
    assert!(
        msg.contains("warm remeshing of a case of several regions is not supported"),
        "{msg}"
    );
}
