//! Boundary layers (issue 18): rows of thin quads along a wall, their first height and growth
//! as asked, a fan around a trailing edge, the rest of the mesh as without them; bad layer
//! input refused with one clear message.

use squarepack_core::{generate, Case, Error, LayerReport, MeshKind, MeshResult, Params, Silent};

fn read(path: &str) -> Case {
    let path = format!("{}/../../cases/{path}.json", env!("CARGO_MANIFEST_DIR"));
    Case::from_file(path).expect("the case reads")
}

fn mesh(case: &Case, kind: MeshKind) -> MeshResult {
    let params = Params {
        mesh: Some(kind),
        ..Params::default()
    };
    generate(case, &params, &Silent).expect("a valid mesh")
}

fn layer(r: &MeshResult) -> &LayerReport {
    assert_eq!(r.report.boundary_layers.len(), 1);
    &r.report.boundary_layers[0]
}

#[test]
fn airfoil_with_fifteen_rows_meshes_all_quad_with_the_first_height_asked() {
    let r = mesh(&read("boundary_layers/airfoil_channel"), MeshKind::AllQuad);
    let rep = &r.report;
    eprintln!("{}", serde_json::to_string_pretty(rep).unwrap());
    assert!(rep.valid, "{:?}", rep.problems);
    assert_eq!(rep.triangles, 0);
    let l = layer(&r);
    assert_eq!(l.rows, 15);
    assert!(l.first_height_error_max.unwrap() <= 0.1, "{l:?}");
    assert!(l.wall_alignment_mean_deg.unwrap() <= 2.0, "{l:?}");
}

fn case(text: &str) -> Case {
    Case::from_json(text, "bl.json").expect("the case reads")
}

const CHANNEL: &str = r#"{"format": "squarepack-case/1", "name": "channel_walls",
 "domain": {"outer": {"polygon": [[0,0],[4,0],[4,1],[0,1]]}, "holes": [{"circle": {"center": [1.5, 0.5], "radius": 0.2}}]},
 "size": 0.05, "direction": "boundary",
 "boundary_layers": [LAYERS]}"#;

fn channel(layers: &str) -> Case {
    case(&CHANNEL.replace("LAYERS", layers))
}

#[test]
fn channel_walls_and_a_cylinder_get_rows_at_right_angle_corners_too() {
    let c = channel(
        r#"{"loop": "outer", "first": 0.004, "growth": 1.25, "layers": 6},
           {"loop": "hole_1", "first": 0.002, "growth": 1.3, "layers": "until isotropic"}"#,
    );
    for kind in [MeshKind::AllQuad, MeshKind::QuadDominant] {
        let r = mesh(&c, kind);
        let rep = &r.report;
        eprintln!(
            "{kind:?} {}",
            serde_json::to_string_pretty(&rep.boundary_layers).unwrap()
        );
        assert!(rep.valid, "{:?}", rep.problems);
        assert_eq!(rep.boundary_layers.len(), 2);
        let (walls, cylinder) = (&rep.boundary_layers[0], &rep.boundary_layers[1]);
        // Straight walls: the rows exact, also where they meet at the channel's corners.
        assert!(walls.first_height_error_max.unwrap() < 1e-6, "{walls:?}");
        assert!(
            (walls.growth_mean.unwrap() - 1.25).abs() < 1e-6,
            "{walls:?}"
        );
        // Until isotropic: 0.002·1.3^13 ≥ 0.05 > 0.002·1.3^12.
        assert_eq!(cylinder.rows, 13);
        assert!(
            cylinder.first_height_error_max.unwrap() < 0.02,
            "{cylinder:?}"
        );
    }
}

#[test]
fn a_mesh_with_layers_is_the_same_on_one_thread_and_two() {
    let c = read("boundary_layers/airfoil_channel");
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| mesh(&c, MeshKind::AllQuad))
    };
    let (a, b) = (run(1), run(2));
    let bits = |r: &MeshResult| -> Vec<[u64; 2]> {
        r.mesh
            .points
            .iter()
            .map(|p| [p[0].to_bits(), p[1].to_bits()])
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.mesh.quads, b.mesh.quads);
    assert_eq!(a.mesh.boundary, b.mesh.boundary);
}

/// The input error `case` gives, with the message it must contain.
fn refused(c: std::result::Result<Case, Error>, expected: &str) {
    let err = c
        .and_then(|c| generate(&c, &Params::default(), &Silent))
        .err()
        .expect("refused");
    match &err {
        Error::Input(m) => assert!(m.contains(expected), "{m:?} lacks {expected:?}"),
        other => panic!("{other:?} is not an input error"),
    }
}

fn channel_text(layers: &str) -> std::result::Result<Case, Error> {
    Case::from_json(&CHANNEL.replace("LAYERS", layers), "bl.json")
}

#[test]
fn bad_layers_are_refused_naming_the_layer_and_the_problem() {
    let cases = [
        (r#"{"loop": "outer", "first": 0.004, "growth": 0.9, "layers": 3}"#, "boundary_layers[0].growth: the growth ratio must be >= 1"),
        (r#"{"loop": "outer", "first": 0, "growth": 1.2, "layers": 3}"#, "boundary_layers[0].first: the first row's height must be > 0"),
        (r#"{"loop": "outer", "first": 0.004, "growth": 1.2, "layers": 0}"#, "boundary_layers[0].layers: the number of rows must be a whole number in 1..=100"),
        (r#"{"loop": "outer", "first": 0.004, "growth": 1.2, "layers": 2.5}"#, "a whole number"),
        (r#"{"loop": "outer", "first": 0.004, "growth": 1.2, "layers": "many"}"#, "expected a number of rows or \"until isotropic\""),
        (r#"{"loop": "outer", "first": 0.004, "growth": 1, "layers": "until isotropic"}"#, "needs a growth ratio > 1"),
        (r#"{"loop": "hole_3", "first": 0.004, "growth": 1.2, "layers": 3}"#, "boundary_layers[0].loop: no loop named 'hole_3'; this case's loops are outer, hole_1"),
        (r#"{"loop": "outer", "first": 0.004, "growth": 1.2, "layers": 3}, {"loop": "outer", "first": 0.004, "growth": 1.2, "layers": 3}"#, "boundary_layers[1].loop: 'outer' has a boundary layer already"),
        (r#"{"loop": "outer", "first": 0.004, "growth": 1.2, "rows": 3}"#, "unknown key 'rows' in boundary_layers[0]"),
        (r#"{"loop": "outer", "first": 0.08, "growth": 1.2, "layers": 3}"#, "bl.json: boundary_layers[0] (outer): the first row's height 0.08 is larger than the size along the wall (0.05 at"),
        (r#"{"loop": "hole_1", "first": 0.01, "growth": 1.3, "layers": 12}"#, "bl.json: boundary_layers: the layers' inner edges do not fit in the domain (hole 1 crosses or touches the outer loop)"),
    ];
    for (layers, expected) in cases {
        refused(channel_text(layers), expected);
    }
}

#[test]
fn layers_a_wall_cannot_hold_are_refused_at_its_corner_or_side() {
    let sharp = r#"{"format": "squarepack-case/1", "domain": {"outer": {"polygon": [[0,0],[2,0],[0,0.5]]}},
        "size": 0.05, "direction": "boundary", "boundary_layers": [{"loop": "outer", "first": 0.005, "growth": 1.2, "layers": 3}]}"#;
    refused(
        Case::from_json(sharp, "sharp.json"),
        "sharp.json: boundary_layers[0] (outer): the corner at (2, 0) is too sharp for a boundary layer: its interior angle is 14.0°, under 30°",
    );
    let thin = r#"{"format": "squarepack-case/1", "domain": {"outer": {"polygon": [[0,0],[2,0],[2,0.05],[0,0.05]]}},
        "size": 0.05, "direction": "boundary", "boundary_layers": [{"loop": "outer", "first": 0.01, "growth": 1.0, "layers": 3}]}"#;
    refused(
        Case::from_json(thin, "thin.json"),
        "thin.json: boundary_layers[0] (outer): the side ending near",
    );
    let regions = r#"{"format": "squarepack-case/2", "curves": {"c": {"circle": {"center": [0, 0], "radius": 1}}},
        "regions": [{"name": "a", "outer": ["c"]}], "size": 0.1, "direction": "boundary",
        "boundary_layers": [{"loop": "outer", "first": 0.005, "growth": 1.2, "layers": 3}]}"#;
    refused(
        Case::from_json(regions, "regions.json"),
        "regions.json: boundary_layers: boundary layers are for one-face cases (squarepack-case/1) for now",
    );
}

#[test]
fn warm_remeshing_a_case_with_layers_is_refused() {
    let c = channel(r#"{"loop": "hole_1", "first": 0.002, "growth": 1.2, "layers": 4}"#);
    let first = mesh(&c, MeshKind::AllQuad);
    let err = squarepack_core::generate_from(
        &c,
        &Params::default(),
        Some(squarepack_core::Warm::Result(&first)),
        &Silent,
    )
    .err()
    .expect("refused");
    assert!(
        matches!(&err, Error::Input(m) if m.contains("boundary layers is not supported")),
        "{err:?}"
    );
}

#[test]
fn every_vertex_a_corner_puts_a_wall_node_on_each_and_samples_nowhere_else() {
    // An octagon-ish polygon whose shallow vertices are corners only by "all", and a circle.
    let text = r#"{"format": "squarepack-case/1", "domain": {"outer": {"polygon": [[0,0],[1,-0.05],[2,0],[2,1],[1,1.05],[0,1]]},
        "holes": [{"circle": {"center": [1, 0.5], "radius": 0.2}}], "corners": "all"},
        "size": 0.05, "direction": "boundary",
        "boundary_layers": [{"loop": "outer", "first": 0.004, "growth": 1.2, "layers": 4}, {"loop": "hole_1", "first": 0.004, "growth": 1.2, "layers": 4}]}"#;
    let c = case(text);
    let r = mesh(&c, MeshKind::AllQuad);
    assert!(r.report.valid, "{:?}", r.report.problems);
    let m = &r.mesh;
    for v in [
        [0.0, 0.0],
        [1.0, -0.05],
        [2.0, 0.0],
        [2.0, 1.0],
        [1.0, 1.05],
        [0.0, 1.0],
    ] {
        assert!(
            m.points
                .iter()
                .any(|p| (p[0] - v[0]).hypot(p[1] - v[1]) < 1e-9),
            "no node at {v:?}"
        );
    }
    // The hole's rows stand on as many wall nodes as the circle's inner edge has nodes: no
    // corner at every sample of it.
    let hole = &r.report.boundary_layers[1];
    assert!(hole.columns < 60, "{hole:?}");
}
