"""squarepack.plot on synthetic arrays: every drawing lands in a real, non-empty file of the
right type, a 10^6-element mesh included (never timed here)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from squarepack.plot import (
    plot_cells,
    plot_fields,
    plot_mesh,
    plot_points,
    plot_quality,
    plot_stages,
    plot_triangles,
)

MAGIC = {".png": b"\x89PNG\r\n\x1a\n", ".pdf": b"%PDF", ".svg": b"<?xml"}


def grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    x, y = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    points = np.column_stack([x.ravel(), y.ravel()])
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    k = (j * (n + 1) + i).ravel()
    return points, np.column_stack([k, k + 1, k + n + 2, k + n + 1])


def split(quads: np.ndarray) -> np.ndarray:
    return np.vstack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])


SQUARE = [np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], dtype=float)]


def assert_file(path: Path) -> None:
    data = path.read_bytes()
    assert len(data) > 1000, f"{path} is nearly empty"
    assert data.startswith(MAGIC[path.suffix]), f"{path} is not a {path.suffix} file"


def save(fig: Figure, path: Path) -> Path:
    fig.savefig(path, dpi=60)
    assert_file(path)
    return path


def test_mesh_with_triangles_and_boundary(tmp_path: Path) -> None:
    points, quads = grid(6)
    fig = Figure()
    ax = fig.subplots()
    plot_mesh(ax, points, quads[2:], split(quads[:2]), SQUARE)
    assert len(ax.collections) == 3  # quads, triangles, boundary
    x0, x1 = ax.get_xlim()
    assert x0 <= 0 and x1 >= 1
    save(fig, tmp_path / "mesh.png")


def test_quality_map_with_colour_bar_and_histogram(tmp_path: Path) -> None:
    points, quads = grid(10)
    values = points[quads[:, 0], 0]
    values[3] = np.nan  # left blank, not an error
    fig = Figure(figsize=(8, 4), layout="constrained")
    ax, hist = plot_quality(fig, points, quads, values, "scaled Jacobian")
    assert hist is not None and len(hist.patches) > 0
    assert len(fig.axes) == 3  # map, histogram, colour bar
    save(fig, tmp_path / "quality.svg")

    fig = Figure()
    ax, hist = plot_quality(fig.subplots(), points, quads, values, "x")
    assert hist is None
    with pytest.raises(ValueError, match="values for"):
        plot_quality(fig.subplots(), points, quads, values[:-1], "x")


def test_fields_draw_size_map_crosses_and_outline(tmp_path: Path) -> None:
    xs, ys = np.linspace(-1, 1, 81), np.linspace(-1, 1, 61)
    x, y = np.meshgrid(xs, ys)
    inside = x**2 + y**2 <= 1
    t = np.linspace(0, 2 * np.pi, 100)
    outline = [np.column_stack([np.cos(t), np.sin(t)])]
    fig = Figure()
    ax = fig.subplots()
    plot_fields(
        ax,
        outline,
        xs,
        ys,
        0.05 + 0.1 * np.hypot(x, y),
        np.arctan2(y, x),
        inside,
        crosses_across=20,
    )
    crosses = ax.collections[1].get_segments()
    assert len(crosses) % 2 == 0 and 0 < len(crosses) // 2 <= 21 * 16
    # Each cross is two segments at right angles.
    a, b = crosses[0], crosses[len(crosses) // 2]
    assert abs(np.dot(a[1] - a[0], b[1] - b[0])) < 1e-12
    save(fig, tmp_path / "fields.pdf")
    with pytest.raises(ValueError, match="inside_mask"):
        plot_fields(ax, outline, xs, ys, x, x, inside[:-1])


def test_cells_are_turned_squares(tmp_path: Path) -> None:
    fig = Figure()
    ax = fig.subplots()
    centres = np.array([[0.0, 0.0], [2.0, 0.0]])
    plot_cells(ax, centres, np.array([1.0, 2.0]), np.array([0.0, np.pi / 4]))
    verts = ax.collections[0].get_paths()[0].vertices
    first, second = verts[:5], verts[5:10]
    np.testing.assert_allclose(first[:4], [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    r = np.sqrt(2.0)
    np.testing.assert_allclose(second[:4], [[2, -r], [2 + r, 0], [2, r], [2 - r, 0]], atol=1e-12)
    save(fig, tmp_path / "cells.png")


def test_points_and_triangles(tmp_path: Path) -> None:
    points, quads = grid(5)
    fig = Figure()
    a, b = fig.subplots(1, 2)
    plot_points(a, points)
    plot_triangles(b, points, split(quads))
    assert len(a.lines[0].get_xdata()) == len(points)
    save(fig, tmp_path / "points.png")


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_stages_side_by_side(tmp_path: Path, suffix: str) -> None:
    points, quads = grid(4)
    rng = np.random.default_rng(0)
    centres = rng.random((30, 2))

    def fields(ax: Axes) -> None:
        xs = ys = np.linspace(0, 1, 21)
        x, y = np.meshgrid(xs, ys)
        plot_fields(ax, SQUARE, xs, ys, 0.1 + 0 * x, 0.3 + 0 * x, np.ones_like(x, dtype=bool))

    stages = [
        ("direction field", fields),
        ("cells", lambda ax: plot_cells(ax, centres, 0.15, rng.random(30))),
        ("nodes", lambda ax: plot_points(ax, centres)),
        ("triangles", lambda ax: plot_triangles(ax, points, split(quads))),
        ("quad-dominant", lambda ax: plot_mesh(ax, points, quads[1:], split(quads[:1]))),
        ("all-quad", lambda ax: plot_mesh(ax, points, quads, None, SQUARE)),
    ]
    fig = plot_stages(tmp_path / f"stages{suffix}", stages, ncols=3, panel_size=2.0, dpi=50)
    assert [ax.get_title() for ax in fig.axes if ax.get_title()] == [t for t, _ in stages]
    assert_file(tmp_path / f"stages{suffix}")


def test_stages_reject_unknown_extension(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"'\.xyz'.*\.png"):
        plot_stages(tmp_path / "x.xyz", [("a", lambda ax: None)])


def test_million_elements_draw_to_files(tmp_path: Path) -> None:
    points, quads = grid(1000)
    fig = Figure(figsize=(8, 8))
    plot_mesh(fig.subplots(), points, quads, None, SQUARE)
    fig.savefig(tmp_path / "big.png", dpi=100)
    fig = Figure(figsize=(10, 5))
    plot_quality(fig, points, quads, points[quads[:, 0], 0], "x")
    fig.savefig(tmp_path / "big_quality.png", dpi=100)
    assert_file(tmp_path / "big.png")
