//! Second-order meshes (`Params::order` 2): mid-edge nodes on the exact curves (boundary and
//! interface), shared by the two elements of an edge, quad9 centres by the transfinite blend,
//! a positive Jacobian at every node and Gauss point, a folding curved side straightened and
//! counted, and order 3 refused.

use std::collections::HashMap;

use squarepack_core::{
    elevate, generate, quad9_centre, sample_jacobian, score_curved, BoundaryPos, Case, CurvedMesh,
    Error, MeshKind, MeshResult, Params, Point, Shape, Silent,
};

/// An annulus of radii 1 and 0.4 around `centre`, scaled by `k` (size 0.1·k).
fn annulus(centre: Point, k: f64) -> Case {
    let json = format!(
        r#"{{"format": "squarepack-case/1", "name": "annulus",
            "domain": {{"outer": {{"circle": {{"center": [{x}, {y}], "radius": {r1}}}}},
                        "holes": [{{"circle": {{"center": [{x}, {y}], "radius": {r2}}}}}]}},
            "size": {d}, "direction": "boundary"}}"#,
        x = centre[0],
        y = centre[1],
        r1 = k,
        r2 = 0.4 * k,
        d = 0.1 * k
    );
    Case::from_json(&json, "annulus.json").expect("the case reads")
}

fn order2(case: &Case, kind: MeshKind, serendipity: bool) -> MeshResult {
    let params = Params {
        mesh: Some(kind),
        order: 2,
        serendipity,
        ..Params::default()
    };
    generate(case, &params, &Silent).expect("a valid second-order mesh")
}

fn curved(r: &MeshResult) -> &CurvedMesh {
    r.curved.as_ref().expect("order 2 gives a curved mesh")
}

/// How many element sides use each mid-edge node.
fn mid_uses(c: &CurvedMesh) -> HashMap<u32, usize> {
    let mut uses = HashMap::new();
    let mids = c.quads.iter().flat_map(|q| q[4..].to_vec());
    for v in mids.chain(c.triangles.iter().flat_map(|t| t[3..].to_vec())) {
        *uses.entry(v).or_insert(0) += 1;
    }
    uses
}

/// Every mid-edge node of a boundary edge lies on its circle to `tol` relative; returns how
/// many there were.
fn boundary_mids_on_circles(r: &MeshResult, centre: Point, radii: [f64; 2], tol: f64) -> usize {
    let c = curved(r);
    let uses = mid_uses(c);
    let mut on = 0;
    for (&v, &n) in &uses {
        if n != 1 {
            continue;
        }
        let p = c.points[v as usize];
        let b = c.boundary[v as usize].expect("a boundary mid-edge node is on its loop");
        let radius = radii[b.loop_id as usize];
        let d = (p[0] - centre[0]).hypot(p[1] - centre[1]);
        assert!(
            ((d - radius) / radius).abs() < tol,
            "node {v} at {p:?}: distance {d} from the centre, radius {radius}"
        );
        on += 1;
    }
    on
}

#[test]
fn annulus_quad9_boundary_nodes_are_on_the_circles() {
    // A part at the origin of unit size is meshed in its own coordinates, on curves rounded
    // to the frame's quantum (2^-32 of its size), as its linear boundary nodes are; a part
    // elsewhere comes back on the caller's exact curves.
    for (centre, k, tol) in [([0.0, 0.0], 1.0, 1e-9), ([1000.0, -50.0], 7.0, 1e-12)] {
        let r = order2(&annulus(centre, k), MeshKind::AllQuad, false);
        let c = curved(&r);
        assert_eq!(c.quad_type(), "quad9");
        assert_eq!(c.centres.len(), c.quads.len());
        assert!(
            c.straightened.is_empty(),
            "no curved side folds on the annulus"
        );
        let on = boundary_mids_on_circles(&r, centre, [k, 0.4 * k], tol);
        assert_eq!(
            on, r.report.boundary_edges,
            "every boundary edge has its node"
        );
        assert_eq!(c.curved_edges, on);
        let report = r
            .report
            .curved
            .as_ref()
            .expect("the report scores the curved mesh");
        assert_eq!(
            (report.order, report.inverted, report.straightened_edges),
            (2, 0, 0)
        );
        assert_eq!(report.quad_type, "quad9");
        assert_eq!(report.nodes, c.points.len());
        // The linear mesh is the same as at order 1.
        let linear = generate(&annulus(centre, k), &Params::default(), &Silent).unwrap();
        assert_eq!(linear.mesh.points, r.mesh.points);
        assert_eq!(linear.mesh.quads, r.mesh.quads);
        assert!(linear.curved.is_none() && linear.report.curved.is_none());
        assert_eq!(c.points[..c.linear_nodes], r.mesh.points[..]);
    }
}

#[test]
fn quad9_centres_blend_the_eight_nodes() {
    let r = order2(&annulus([0.0, 0.0], 1.0), MeshKind::AllQuad, false);
    let c = curved(&r);
    let mut bent = 0;
    for (e, q) in c.quads.iter().enumerate() {
        let nodes: Vec<Point> = q.iter().map(|&v| c.points[v as usize]).collect();
        let centre = c.points[c.centres[e] as usize];
        assert_eq!(centre, quad9_centre(&nodes));
        let corners = [0, 1, 2, 3].map(|i| nodes[i]);
        let mean = [
            corners.iter().map(|p| p[0]).sum::<f64>() / 4.0,
            corners.iter().map(|p| p[1]).sum::<f64>() / 4.0,
        ];
        let shift = (centre[0] - mean[0]).hypot(centre[1] - mean[1]);
        if q[4..].iter().any(|&v| c.boundary[v as usize].is_some()) {
            // A curved side moves the centre by half its sagitta, toward the bulge.
            bent += usize::from(shift > 1e-9);
        } else {
            assert!(
                shift < 1e-12,
                "a straight quad's centre is its corners' mean"
            );
        }
    }
    assert!(bent > 0);
}

#[test]
fn mid_edge_nodes_are_shared_by_the_two_elements_of_an_edge() {
    for kind in [MeshKind::AllQuad, MeshKind::QuadDominant] {
        let r = order2(
            &annulus([0.0, 0.0], 1.0),
            kind,
            kind == MeshKind::QuadDominant,
        );
        let c = curved(&r);
        let uses = mid_uses(c);
        assert_eq!(uses.len(), r.report.edges, "one node per unique edge");
        let once = uses.values().filter(|&&n| n == 1).count();
        assert_eq!(once, r.report.boundary_edges);
        assert!(uses.values().all(|&n| n == 1 || n == 2), "{kind:?}");
        // The node of an edge is the same for both elements: the elements' own edge ends
        // agree with the node's edge.
        let mut ends: HashMap<u32, (u32, u32)> = HashMap::new();
        let sides = c
            .quads
            .iter()
            .flat_map(|q| (0..4).map(move |k| (q[4 + k], q[k], q[(k + 1) % 4])));
        let tsides = c
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[3 + k], t[k], t[(k + 1) % 3])));
        for (m, a, b) in sides.chain(tsides) {
            let e = (a.min(b), a.max(b));
            assert_eq!(*ends.entry(m).or_insert(e), e);
        }
        if kind == MeshKind::QuadDominant {
            assert_eq!(c.quad_type(), "quad8");
            assert!(c.centres.is_empty());
            assert_eq!(c.triangles.len(), r.mesh.triangles.len());
            assert!(
                !c.triangles.is_empty(),
                "the quad-dominant annulus keeps triangles"
            );
        }
    }
}

#[test]
fn jacobian_is_positive_at_every_node_and_gauss_point() {
    for serendipity in [false, true] {
        let r = order2(&annulus([0.0, 0.0], 1.0), MeshKind::AllQuad, serendipity);
        let c = curved(&r);
        let shape = if serendipity {
            Shape::Quad8
        } else {
            Shape::Quad9
        };
        for e in 0..c.quads.len() {
            let nodes: Vec<Point> = c
                .quad_nodes(e)
                .iter()
                .map(|&v| c.points[v as usize])
                .collect();
            let s = sample_jacobian(shape, &nodes);
            assert!(
                s.det_min_rel > 0.0 && s.scaled_gauss_min > 0.0,
                "quad {e}: {s:?}"
            );
        }
        let s = score_curved(c);
        assert_eq!(s.inverted, 0);
        let sj = s.scaled_jacobian_min.expect("curved elements exist");
        assert!(sj > 0.3 && sj <= 1.0, "{sj}");
        assert_eq!(
            r.report.curved.as_ref().unwrap().scaled_jacobian_min,
            Some(sj)
        );
    }
}

#[test]
fn interface_nodes_are_on_the_inclusion_circle() {
    let path = format!(
        "{}/../../cases/plate_inclusion.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let case = Case::from_file(path).unwrap();
    let r = order2(&case, MeshKind::AllQuad, false);
    let c = curved(&r);
    let regions = r.regions.as_ref().unwrap();
    let interface = regions
        .curve_names
        .iter()
        .position(|n| n == "interface")
        .unwrap() as u32;
    let uses = mid_uses(c);
    let mut on_interface = 0;
    for (&v, &n) in &uses {
        let Some(b) = c.boundary[v as usize] else {
            continue;
        };
        let p = c.points[v as usize];
        if b.loop_id == interface {
            assert_eq!(
                n, 2,
                "an interface node is shared by its two regions' elements"
            );
            let d = (p[0] - 1.0).hypot(p[1] - 0.5);
            assert!(((d - 0.25) / 0.25).abs() < 1e-12, "{p:?} at {d}");
            on_interface += 1;
        } else {
            // The outer sides are straight: x or y on the plate's edge.
            let on_side = [p[0], 2.0 - p[0], p[1], 1.0 - p[1]]
                .iter()
                .any(|t| t.abs() < 1e-12);
            assert!(on_side, "{p:?}");
        }
    }
    let interface_edges = regions
        .curve_edges
        .iter()
        .filter(|e| e.1 == interface)
        .count();
    assert_eq!(on_interface, interface_edges);
    assert_eq!(r.report.curved.as_ref().unwrap().inverted, 0);
}

#[test]
fn a_curved_side_through_its_element_is_straightened_and_counted() {
    // Two thin quads side by side; the closure bends the bottom edge of the first far through
    // its top and the second's only a little.
    let points = vec![
        [0.0, 0.0],
        [1.0, 0.0],
        [2.0, 0.0],
        [2.0, 0.2],
        [1.0, 0.2],
        [0.0, 0.2],
    ];
    let at = |s| Some(BoundaryPos { loop_id: 0, s });
    let boundary = vec![at(0.0), at(1.0), at(2.0), None, None, None];
    let quads = [[0, 1, 4, 5], [1, 2, 3, 4]];
    let on_curve = |a: u32, b: u32, edge: bool| {
        let pos = BoundaryPos { loop_id: 0, s: 0.5 };
        match (a.min(b), a.max(b), edge) {
            (0, 1, true) => Some(([0.5, 0.5], pos)),
            (1, 2, true) => Some(([1.5, -0.02], pos)),
            _ => None,
        }
    };
    let c = elevate(&points, &boundary, &quads, &[], false, &on_curve);
    assert_eq!(c.straightened.len(), 1);
    assert_eq!(c.curved_edges, 1);
    let v = c.straightened[0] as usize;
    assert_eq!(c.points[v], [0.5, 0.0]);
    assert_eq!(c.boundary[v], None);
    assert_eq!(c.points[c.quads[1][4] as usize], [1.5, -0.02]);
    let s = score_curved(&c);
    assert_eq!((s.inverted, s.curved_elements), (0, 1));
}

#[test]
fn order_other_than_1_or_2_is_refused() {
    let case = annulus([0.0, 0.0], 1.0);
    let params = Params {
        order: 3,
        ..Params::default()
    };
    match generate(&case, &params, &Silent) {
        Err(Error::Input(m)) => assert_eq!(m, "order must be 1 or 2, got 3"),
        Err(e) => panic!("wrong error: {e:?}"),
        Ok(_) => panic!("order 3 was accepted"),
    }
    let params = Params {
        serendipity: true,
        ..Params::default()
    };
    assert!(matches!(
        generate(&case, &params, &Silent),
        Err(Error::Input(_))
    ));
}
