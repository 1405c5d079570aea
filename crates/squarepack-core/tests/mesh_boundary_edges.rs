//! `Mesh::boundary_edges`: the sides no other element shares, in element order, with the loop
//! of their nodes (the groups output files name).

use squarepack_core::{BoundaryPos, Mesh};

fn on(loop_id: u32) -> Option<BoundaryPos> {
    Some(BoundaryPos { loop_id, s: 0.0 })
}

#[test]
fn two_quads_and_a_triangle_have_their_outline_as_boundary() {
    // 3---4---5
    // | A | B |\
    // 0---1---2-6   A, B quads; C the triangle 2-6-5; node 4 sits on loop 1 (a hole's node).
    let mesh = Mesh {
        points: vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0],
            [2.0, 1.0],
            [3.0, 0.0],
        ],
        quads: vec![[0, 1, 4, 3], [1, 2, 5, 4]],
        triangles: vec![[2, 6, 5]],
        boundary: vec![on(0), on(0), None, on(0), on(1), on(0), on(0)],
    };
    let edges = mesh.boundary_edges();
    let want: Vec<([u32; 2], Option<u32>)> = vec![
        ([0, 1], Some(0)),
        ([4, 3], Some(1)),
        ([3, 0], Some(0)),
        ([1, 2], Some(0)),
        ([5, 4], Some(1)),
        ([2, 6], Some(0)),
        ([6, 5], Some(0)),
    ];
    assert_eq!(edges, want);
}

#[test]
fn an_edge_with_no_boundary_node_has_no_loop() {
    let mesh = Mesh {
        points: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        quads: vec![],
        triangles: vec![[0, 1, 2]],
        boundary: vec![None; 3],
    };
    assert!(mesh.boundary_edges().iter().all(|(_, l)| l.is_none()));
    assert_eq!(mesh.boundary_edges().len(), 3);
}

#[test]
fn face_cells_leave_the_boundary_cells_out_in_order() {
    let points = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]];
    let (cells, sides, angles) =
        squarepack_core::face_cells(&points, &[0.1, 0.2, 0.3, 0.4], &[1.0, 2.0, 3.0, 4.0], |i| {
            i % 2 == 0
        });
    assert_eq!(cells, vec![[1.0, 0.0], [3.0, 0.0]]);
    assert_eq!(sides, vec![0.2, 0.4]);
    assert_eq!(angles, vec![2.0, 4.0]);
}
