"""Second-order meshes from Python: ``mesh(..., order=2)`` gives ``Result.high_order`` with
quad9 (or quad8 with ``serendipity=True``) and triangle6 arrays in Gmsh/meshio node order,
mid-edge nodes on the exact circles of an annulus, and the report's ``curved`` key."""

from __future__ import annotations

import numpy as np
import pytest

import squarepack

#: An annulus of radii 2 and 0.8 around (3, 2), coarse so the tests stay quick (away from
#: the origin, so the mesh comes back on the caller's exact circles, not the local frame's).
CENTRE = np.array([3.0, 2.0])
ANNULUS = squarepack.Case(
    {"circle": {"center": list(CENTRE), "radius": 2.0}},
    holes=[{"circle": {"center": list(CENTRE), "radius": 0.8}}],
    size=0.2,
    direction="boundary",
)


@pytest.fixture(scope="module")
def quad9() -> squarepack.Result:
    return squarepack.mesh(ANNULUS, order=2)


def test_order_1_has_no_high_order_mesh() -> None:
    r = squarepack.mesh(ANNULUS)
    assert r.order == 1 and r.high_order is None
    assert "curved" not in r.report


def test_quad9_arrays_shapes_and_node_order(quad9: squarepack.Result) -> None:
    h = quad9.high_order
    assert quad9.order == 2 and h is not None
    assert h.quad_type == "quad9" and h.triangle_type == "triangle6"
    n = len(quad9.points)
    assert h.points.shape[1] == 2 and h.points.dtype == np.float64
    assert h.quads.shape == (len(quad9.quads), 9) and h.quads.dtype == np.int64
    assert h.triangles.shape == (0, 6)
    assert h.node_loop.shape == (len(h.points),)
    np.testing.assert_array_equal(h.points[:n], quad9.points)
    # Corners first: the linear quads, same ids and orientation.
    np.testing.assert_array_equal(h.quads[:, :4], quad9.quads)
    # Then one node per unique edge: edge k runs from corner k to corner k+1.
    edges = {tuple(sorted(e)) for q in quad9.quads for e in zip(q, np.roll(q, -1))}
    mids = np.unique(h.quads[:, 4:8])
    assert len(mids) == len(edges) == quad9.report["edges"]
    assert mids.min() == n and mids.max() == n + len(edges) - 1
    # Off the boundary, a mid-edge node is its edge's chord midpoint; the centres follow.
    p = h.points
    for k in range(4):
        a, b, m = h.quads[:, k], h.quads[:, (k + 1) % 4], h.quads[:, 4 + k]
        inside = h.node_loop[m] < 0
        np.testing.assert_allclose(p[m[inside]], 0.5 * (p[a[inside]] + p[b[inside]]), atol=1e-14)
    centre = 0.5 * p[h.quads[:, 4:8]].sum(axis=1) - 0.25 * p[h.quads[:, :4]].sum(axis=1)
    np.testing.assert_allclose(p[h.quads[:, 8]], centre, atol=1e-14)
    assert np.unique(h.quads[:, 8]).size == len(h.quads) and h.quads[:, 8].min() == n + len(edges)


def test_boundary_mid_edge_nodes_are_on_the_circles(quad9: squarepack.Result) -> None:
    h = quad9.high_order
    boundary_mids = np.flatnonzero(h.node_loop >= 0)
    boundary_mids = boundary_mids[boundary_mids >= len(quad9.points)]
    assert len(boundary_mids) == quad9.report["boundary_edges"]
    radius = np.where(h.node_loop[boundary_mids] == 0, 2.0, 0.8)
    r = np.hypot(*(h.points[boundary_mids] - CENTRE).T)
    np.testing.assert_allclose(r, radius, rtol=1e-12)
    assert len(h.straightened) == 0


def test_report_says_how_curved_elements_are_scored(quad9: squarepack.Result) -> None:
    c = quad9.report["curved"]
    assert quad9.report["valid"]
    assert c["order"] == 2 and c["quad_type"] == "quad9"
    assert "Gauss" in c["scoring"] and "linear" in c["scoring"]
    assert c["inverted"] == 0 and c["straightened_edges"] == 0
    assert c["curved_edges"] == quad9.report["boundary_edges"]
    assert 0.3 < c["scaled_jacobian_min"] <= 1.0
    assert c["det_min_rel"] > 0
    assert c["nodes"] == len(quad9.high_order.points)


def test_serendipity_quad_dominant_gives_quad8_and_triangle6() -> None:
    r = squarepack.mesh(ANNULUS, mesh="quad-dominant", order=2, serendipity=True)
    h = r.high_order
    assert h.quad_type == "quad8" and r.report["curved"]["quad_type"] == "quad8"
    assert h.quads.shape == (len(r.quads), 8) and h.triangles.shape == (len(r.triangles), 6)
    assert len(r.triangles) > 0
    np.testing.assert_array_equal(h.triangles[:, :3], r.triangles)
    # No centres: every node beyond the linear ones is a mid-edge node.
    assert len(h.points) == len(r.points) + r.report["edges"]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"order": 3}, "order must be 1 or 2, got 3"),
        ({"order": 0}, "order must be 1 or 2, got 0"),
        ({"order": 1, "serendipity": True}, "serendipity"),
    ],
)
def test_bad_order_is_an_input_error(kwargs: dict, message: str) -> None:
    with pytest.raises(squarepack.InputError, match=message):
        squarepack.mesh(ANNULUS, **kwargs)


def test_interface_nodes_of_regions_are_on_the_inclusion() -> None:
    case = squarepack.load_case("cases/plate_inclusion.json")
    r = squarepack.mesh(case, order=2)
    h = r.high_order
    interface = r.curve_names.index("interface")
    on = np.flatnonzero(h.node_loop == interface)
    on = on[on >= len(r.points)]
    assert len(on) > 0
    np.testing.assert_allclose(np.hypot(h.points[on, 0] - 1, h.points[on, 1] - 0.5), 0.25, rtol=1e-12)
