"""The boundary-layer measures of benchmarks/compare_gmsh_bl.py on hand-made structured strips
of quads whose row heights are known: the first-row height of every wall edge, the wall edges
near a corner, and the rows counted along a ray. No Gmsh needed.

    pytest tests/test_bl_measure.py
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import pytest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, os.path.join(ROOT, "benchmarks"))

import compare_gmsh_bl as B  # noqa: E402


def strip(heights: list[float], columns: int = 10, width: float = 1.0, angle: float = 0.0,
          shift: tuple[float, float] = (0.0, 0.0)):
    """A strip of `columns` x len(heights) quads over the wall y = 0, 0 <= x <= width, the row
    k of height heights[k], counter-clockwise, rotated by `angle` and moved by `shift`; the
    wall edges (node pairs along y = 0) and the rotation."""
    ys = np.concatenate([[0.0], np.cumsum(heights)])
    xs = np.linspace(0.0, width, columns + 1)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    pts = pts @ rot.T + np.asarray(shift)
    nx = columns + 1
    quads = [[j * nx + i, j * nx + i + 1, (j + 1) * nx + i + 1, (j + 1) * nx + i]
             for j in range(len(heights)) for i in range(columns)]
    walls = np.array([[i, i + 1] for i in range(columns)], np.int64)
    return pts, np.array(quads, np.int64), np.zeros((0, 3), np.int64), walls, rot


H0, R, N = 0.001, 1.2, 8
LAYER = [H0 * R ** k for k in range(N)]
T = B.layer_thickness(H0, R, N)


@pytest.mark.parametrize("angle", [0.0, 0.7, -2.0])
def test_first_row_heights_of_a_strip_are_its_first_row(angle: float) -> None:
    pts, quads, tris, walls, _ = strip(LAYER, angle=angle, shift=(3.0, -1.0))
    h = B.first_row_heights(pts, quads, tris, walls)
    np.testing.assert_allclose(h, H0, rtol=1e-9)
    s = B.height_summary(h, H0)
    assert s["edges"] == 10 and s["within"] == 1.0 and s["error_max"] < 1e-9


def test_a_sheared_first_row_is_measured_at_its_two_off_wall_nodes() -> None:
    pts, quads, tris, walls, _ = strip(LAYER, columns=4)
    # lift the first row's top node of column 2 by half a row: the two edges on it are 1.25 h0
    pts[1 * 5 + 2, 1] += 0.5 * H0
    h = B.first_row_heights(pts, quads, tris, walls)
    np.testing.assert_allclose(h, [H0, 1.25 * H0, 1.25 * H0, H0], rtol=1e-9)
    s = B.height_summary(h, H0)
    assert s["within"] == 0.5
    assert s["error_max"] == pytest.approx(0.25)
    assert s["max"] == pytest.approx(1.25 * H0)


def test_a_triangle_on_the_wall_is_measured_at_its_one_off_wall_node() -> None:
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.3, 0.002]])
    h = B.first_row_heights(pts, np.zeros((0, 4), np.int64), np.array([[0, 1, 2]]), np.array([[0, 1]]))
    assert h[0] == pytest.approx(0.002)


def test_wall_edges_are_the_boundary_edges_on_the_named_loop() -> None:
    pts, quads, tris, walls, _ = strip(LAYER)
    loops = {"wall": [("line", (0.0, 0.0), (1.0, 0.0))],
             "rest": [("line", (1.0, 0.0), (1.0, T)), ("line", (1.0, T), (0.0, T)), ("line", (0.0, T), (0.0, 0.0))]}
    found = B.wall_edges(pts, quads, tris, loops, "wall")
    assert sorted(map(tuple, np.sort(found, axis=1))) == sorted(map(tuple, walls))


def test_the_wall_edges_near_a_corner_are_two_on_each_side() -> None:
    pts, quads, tris, walls, _ = strip(LAYER, columns=10)
    near = B.near_points(walls, pts, [(0.5, 0.0)])  # node 5: edges 3, 4 | 5, 6
    assert np.flatnonzero(near).tolist() == [3, 4, 5, 6]
    near = B.near_points(walls, pts, [(0.0, 0.0)])  # the strip's end: one side only
    assert np.flatnonzero(near).tolist() == [0, 1]
    h = B.first_row_heights(pts, quads, tris, walls)
    assert B.height_summary(h[~near], H0)["edges"] == 8


def test_rows_along_a_ray_stop_at_the_jump_to_the_isotropic_mesh() -> None:
    # the layer, then two isotropic rows 5 times the last layer row
    pts, quads, tris, _, rot = strip(LAYER + [5 * LAYER[-1]] * 2, columns=6, angle=0.4)
    mid = rot @ np.array([0.5, 0.0])
    up = rot @ np.array([0.0, 1.0])
    rows = B.rows_along_ray(pts, quads, tris, mid, up, 10 * T)  # the thickness does not stop it
    assert rows["rows"] == N
    np.testing.assert_allclose(rows["heights"], LAYER, rtol=1e-6)
    assert rows["growth_mean"] == pytest.approx(R, rel=1e-6)
    assert rows["reached"] == pytest.approx(T, rel=1e-6)


def test_rows_along_a_ray_stop_at_the_layer_thickness() -> None:
    # twice as many rows of half the height: all within T, then a row that leaves it
    halved = [h / 2 for h in LAYER for _ in range(2)]
    pts, quads, tris, _, _ = strip(halved + [1.5 * LAYER[-1]] * 3, columns=5)
    rows = B.rows_along_ray(pts, quads, tris, (0.3, 0.0), (0.0, 1.0), T)
    assert rows["rows"] == 2 * N
    assert rows["heights"][0] == pytest.approx(H0 / 2)
    assert rows["growth_min"] == pytest.approx(1.0) and rows["growth_max"] == pytest.approx(R)


def test_layer_thickness_and_rows_for_are_inverse() -> None:
    for n in (1, 5, 15):
        assert B.rows_for(H0, R, B.layer_thickness(H0, R, n)) == n
        assert B.rows_for(H0, 1.0, B.layer_thickness(H0, 1.0, n)) == n
    # the doubled first height reaches the same thickness in fewer rows
    assert B.rows_for(2 * H0, R, B.layer_thickness(H0, R, 15)) == 12
