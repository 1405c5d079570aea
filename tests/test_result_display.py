"""What a Result shows and gives: its notebook picture, Result.plot, the progress bar, and the
boundary edges and warm-start cells the core hands over (issues 13 and 20)."""

from __future__ import annotations

import io
import struct

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.image import imread  # noqa: E402

import squarepack  # noqa: E402
from squarepack.remesh import warm_cells  # noqa: E402

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
HOLE = [[0.5 + 0.2 * np.cos(t), 0.5 + 0.2 * np.sin(t)] for t in np.linspace(0, 2 * np.pi, 40, endpoint=False)]


@pytest.fixture(scope="module")
def plate() -> squarepack.Result:
    return squarepack.mesh(squarepack.Case(SQUARE, holes=[HOLE], size=0.05))


@pytest.fixture(scope="module")
def quad_dominant() -> squarepack.Result:
    return squarepack.mesh(squarepack.Case(SQUARE, holes=[HOLE], size=0.05, mesh="quad-dominant"))


def test_repr_png_is_a_png_of_the_mesh(plate) -> None:
    png = plate._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", png[16:24])  # the IHDR chunk
    assert 200 <= width <= 1000 and 200 <= height <= 1000, (width, height)
    image = imread(io.BytesIO(png))
    assert image.shape[:2] == (height, width)
    # The quads' fill colour (#dce9f5) covers a good part of the picture, the hole does not.
    rgb = image[..., :3]
    fill = np.all(np.abs(rgb - np.array([0xDC, 0xE9, 0xF5]) / 255) < 0.03, axis=-1)
    assert 0.15 < fill.mean() < 0.9
    centre = rgb[height // 2 - 5 : height // 2 + 5, width // 2 - 5 : width // 2 + 5]
    assert np.all(centre > 0.97), "the hole is drawn white"


def test_plot_returns_the_axes_with_the_mesh_drawn(plate, quad_dominant) -> None:
    ax = plate.plot()
    try:
        assert isinstance(ax, matplotlib.axes.Axes)
        # One collection of quads and the boundary polylines; the view spans the domain.
        paths = sum(len(c.get_paths()) for c in ax.collections)
        assert len(ax.collections) == 2 and paths > 0
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        assert x0 <= 0.0 and x1 >= 1.0 and y0 <= 0.0 and y1 >= 1.0
        assert ax.get_aspect() == 1.0
    finally:
        plt.close(ax.figure)
    fig, given = plt.subplots()
    try:
        assert quad_dominant.plot(given, boundary=False, triangle_color="red") is given
        # Quads and triangles, each a collection of their own, and no boundary.
        assert len(given.collections) == 2
        colours = [tuple(c.get_facecolor()[0]) for c in given.collections]
        assert (1.0, 0.0, 0.0, 1.0) in colours
    finally:
        plt.close(fig)


def test_progress_true_draws_a_bar_on_stderr(capfd) -> None:
    case = squarepack.Case(SQUARE, size=0.05, direction=0)
    result = squarepack.mesh(case, progress=True)
    assert result.report["valid"]
    out, err = capfd.readouterr()
    assert out == ""
    assert "packing" in err and "cells=" in err and "%" in err, err[-500:]
    # The same for a warm remesh, which takes the same progress option.
    squarepack.remesh(result, case, progress=True)
    assert "packing" in capfd.readouterr().err


def _numpy_boundary_edges(quads: np.ndarray, triangles: np.ndarray, node_loop: np.ndarray):
    """The numpy computation Result.boundary_edges used before the core gave them."""
    parts = [
        np.stack([c, np.roll(c, -1, axis=1)], axis=2).reshape(-1, 2)
        for c in (quads.reshape(-1, 4), triangles.reshape(-1, 3))
        if len(c)
    ]
    e = np.concatenate(parts)
    _, inv, counts = np.unique(np.sort(e, axis=1), axis=0, return_inverse=True, return_counts=True)
    edges = e[counts[inv.ravel()] == 1]
    return edges, np.maximum(node_loop[edges[:, 0]], node_loop[edges[:, 1]])


@pytest.mark.parametrize("which", ["plate", "quad_dominant"])
def test_boundary_edges_from_the_core(which, request) -> None:
    result = request.getfixturevalue(which)
    edges, loop = result.boundary_edges()
    want_edges, want_loop = _numpy_boundary_edges(result.quads, result.triangles, result.node_loop)
    np.testing.assert_array_equal(edges, want_edges)
    np.testing.assert_array_equal(loop, want_loop)
    assert len(edges) == result.report["boundary_edges"]
    assert set(loop) == {0, 1}


def test_warm_cells_are_the_core_face_cells(plate, tmp_path) -> None:
    core = plate._core
    face = ~np.asarray(core.cell_is_boundary)
    for source in (plate, tmp_path / "p.npz"):
        if not isinstance(source, squarepack.Result):
            squarepack.save_packing(plate, source)
        centres, sides, angles = warm_cells(source)
        np.testing.assert_array_equal(centres, np.asarray(core.cell_centres)[face])
        np.testing.assert_array_equal(sides, np.asarray(core.cell_sides)[face])
        np.testing.assert_array_equal(angles, np.asarray(core.cell_angles)[face])
    np.testing.assert_array_equal(squarepack.load_packing(tmp_path / "p.npz"), centres)
    assert 0 < len(centres) < len(face)
