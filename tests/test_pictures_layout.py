"""The CLI's pictures are laid out by the domain: the panels fill the figure on wide, square and
tall domains, a constant size has no colour bar, the quality histogram counts on a log scale
over the measure's fixed range, and the fields picture frames the whole domain."""

from __future__ import annotations

import struct
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.colors import LogNorm

import squarepack
from conftest import REPO
from squarepack import pictures

#: Below this share of the figure covered by the panels' drawings, bands of it are empty (the
#: square 3 × 2 grid left 18% on airfoil_channel).
MIN_COVERED = 0.5


def _case(name: str) -> squarepack.Case:
    return squarepack.load_case(REPO / "cases" / f"{name}.json")


@pytest.fixture(scope="module")
def results() -> dict:
    tall = squarepack.Case(outer=[[0, 0], [1, 0], [1, 3], [0, 3]], size=0.15, name="tall")
    cases = {n: _case(n) for n in ("plate_hole", "airfoil_channel", "graded_square")}
    return {n: squarepack.mesh(c) for n, c in {**cases, "tall": tall}.items()}


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def _colour_bars(fig) -> list:
    return [ax for ax in fig.axes if hasattr(ax, "_colorbar")]


def _covered(fig) -> float:
    """Share of the figure inside the panels' axes boxes, as drawn (equal aspect applied)."""
    fig.canvas.draw()
    panels = [ax for ax in fig.axes if ax.get_visible() and not hasattr(ax, "_colorbar")]
    return sum(ax.get_position().width * ax.get_position().height for ax in panels)


@pytest.mark.parametrize("name", ["plate_hole", "airfoil_channel", "graded_square", "tall"])
def test_stage_panels_fill_the_figure(results: dict, name: str, tmp_path: Path) -> None:
    path = tmp_path / "stages.png"
    fig = pictures.stages_picture(results[name], str(path))
    assert _covered(fig) >= MIN_COVERED, f"{name}: panels cover {_covered(fig):.0%} of the figure"
    w, h = fig.get_size_inches()
    assert max(w, h) <= 14.5
    pw, ph = _png_size(path)
    assert abs(pw - w * 150) <= 1 and abs(ph - h * 150) <= 1


def test_wide_domain_stages_are_not_a_square_grid(results: dict, tmp_path: Path) -> None:
    fig = pictures.stages_picture(results["airfoil_channel"], str(tmp_path / "s.png"))
    panels = [ax for ax in fig.axes if ax.get_visible() and not hasattr(ax, "_colorbar")]
    cols = len({round(ax.get_position().x0, 2) for ax in panels})
    assert cols == 2, "a 2:1 domain is drawn two panels wide"


def test_constant_size_has_no_colour_bar(results: dict, tmp_path: Path) -> None:
    stages = pictures.stages_picture(results["plate_hole"], str(tmp_path / "s.png"))
    assert _colour_bars(stages) == []
    assert "0.04" in stages.axes[0].get_xlabel()
    prep = squarepack.prepare(_case("plate_hole"))
    fields = pictures.fields_picture(prep, str(tmp_path / "f.png"), title="plate_hole")
    assert _colour_bars(fields) == []


def test_varying_size_has_one_colour_bar(results: dict, tmp_path: Path) -> None:
    stages = pictures.stages_picture(results["graded_square"], str(tmp_path / "s.png"))
    assert len(_colour_bars(stages)) == 1
    prep = squarepack.prepare(_case("airfoil_channel"))
    assert len(_colour_bars(pictures.fields_picture(prep, str(tmp_path / "f.png")))) == 1


@pytest.mark.parametrize("name", ["plate_hole", "airfoil_channel", "graded_square"])
def test_fields_picture_frames_the_whole_domain(name: str, tmp_path: Path) -> None:
    prep = squarepack.prepare(_case(name))
    fig = pictures.fields_picture(prep, str(tmp_path / "f.png"))
    ax = fig.axes[0]
    (x0, y0), (x1, y1) = prep.bbox
    margin = 0.01 * max(x1 - x0, y1 - y0)
    (lx0, lx1), (ly0, ly1) = ax.get_xlim(), ax.get_ylim()
    assert lx0 < x0 - margin and lx1 > x1 + margin and ly0 < y0 - margin and ly1 > y1 + margin
    fig.canvas.draw()
    pos = ax.get_position()
    assert 0 <= pos.x0 and pos.x1 <= 1 and 0 <= pos.y0 and pos.y1 <= 1


@pytest.mark.parametrize("measure, lo, hi", [("scaled_jacobian", 0.0, 1.0), ("alignment", 0.0, 20.0),
                                             ("aspect_ratio", 1.0, 20.0)])
def test_quality_picture_fixed_scale_and_log_histogram(results: dict, tmp_path: Path, measure: str,
                                                       lo: float, hi: float) -> None:
    result = results["plate_hole"]
    fig = pictures.quality_picture(result, str(tmp_path / "q.png"), measure)
    (bar,) = _colour_bars(fig)
    assert bar._colorbar.mappable.norm.vmin == lo and bar._colorbar.mappable.norm.vmax == hi
    assert isinstance(bar._colorbar.mappable.norm, LogNorm) == (measure == "aspect_ratio")
    hist = [ax for ax in fig.axes if ax.get_yscale() == "log" and not hasattr(ax, "_colorbar")]
    assert len(hist) == 1, "one histogram, with log counts"
    hist = hist[0]
    assert hist.get_xlim()[0] <= lo and hist.get_xlim()[1] >= hi
    heights = np.array([p.get_height() for p in hist.patches])
    assert heights.sum() == len(result.quads)
    # A bar of one element is visible: the log axis reaches below 1.
    assert heights[heights > 0].min() >= 1 and hist.get_ylim()[0] < 1
    values, _ = pictures.element_quality(result, measure)
    worst = values.min() if measure == "scaled_jacobian" else values.max()
    assert any(abs(line.get_xdata()[0] - worst) < 1e-12 for line in hist.get_lines())
    assert hist.get_xscale() == ("log" if measure == "aspect_ratio" else "linear")


def _grid(nx: int, ny: int, dx: float, dy: float, angle_deg: float = 0.0) -> SimpleNamespace:
    """A structured nx × ny mesh of dx × dy rectangles, turned by angle_deg: what element_quality
    and quality_picture read of a result (points, quads, report)."""
    x, y = np.meshgrid(dx * np.arange(nx + 1), dy * np.arange(ny + 1))
    t = np.radians(angle_deg)
    points = np.column_stack([x.ravel() * np.cos(t) - y.ravel() * np.sin(t),
                              x.ravel() * np.sin(t) + y.ravel() * np.cos(t)])
    node = np.arange((nx + 1) * (ny + 1)).reshape(ny + 1, nx + 1)
    quads = np.column_stack([node[:-1, :-1].ravel(), node[:-1, 1:].ravel(), node[1:, 1:].ravel(),
                             node[1:, :-1].ravel()])
    return SimpleNamespace(points=points, quads=quads, report={})


def test_aspect_ratio_of_structured_rectangles_and_of_a_trapezoid(tmp_path: Path) -> None:
    # The ratio of the longer mean side pair to the shorter, whichever pair is longer, turned or not.
    for dx, dy, angle, expect in ((0.3, 0.1, 0.0, 3.0), (0.1, 0.3, 0.0, 3.0), (0.05, 0.05, 0.0, 1.0),
                                  (0.2, 0.001, 37.0, 200.0)):
        values, label = pictures.element_quality(_grid(6, 4, dx, dy, angle), "aspect_ratio")
        assert label == "aspect ratio" and values.shape == (24,)
        assert values == pytest.approx(np.full(24, expect), rel=1e-12)
    # A trapezoid: sides 0 and 2 of lengths 4 and 2 (mean 3), sides 1 and 3 of √2 each.
    trapezoid = SimpleNamespace(points=np.array([[0.0, 0.0], [4.0, 0.0], [3.0, 1.0], [1.0, 1.0]]),
                                quads=np.array([[0, 1, 2, 3], [1, 2, 3, 0]]), report={})
    values, _ = pictures.element_quality(trapezoid, "aspect_ratio")
    assert values == pytest.approx([3.0 / np.sqrt(2.0)] * 2, rel=1e-12)
    # The picture of a graded layer: rows of 1, 2, 4, ..., 512 times the wall height under
    # columns 0.2 wide: aspect ratios 200 at the wall down to 1.28, then 2.56 (past 20: the end colour).
    heights = 0.001 * 2.0 ** np.arange(10)
    ys = np.concatenate([[0.0], np.cumsum(heights)])
    layer = _grid(5, 10, 0.2, 1.0)
    layer.points[:, 1] = np.repeat(ys, 6)
    values, _ = pictures.element_quality(layer, "aspect_ratio")
    row_aspect = np.maximum(0.2 / heights, heights / 0.2)
    assert values == pytest.approx(np.repeat(row_aspect, 5), rel=1e-9)
    fig = pictures.quality_picture(layer, str(tmp_path / "a.png"), "aspect_ratio")
    (bar,) = _colour_bars(fig)
    assert isinstance(bar._colorbar.mappable.norm, LogNorm)
    (hist,) = [ax for ax in fig.axes if ax.get_xscale() == "log" and not hasattr(ax, "_colorbar")]
    assert sum(p.get_height() for p in hist.patches) == 50
    assert hist.get_xlim()[1] >= values.max()


def test_aspect_ratio_is_the_reports(results: dict) -> None:
    """element_quality's aspect ratio is the one the core's report sums up, on a mesh without
    layers and on one with a layer (rows 10 times thinner than the size at the wall)."""
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    layered = squarepack.mesh(squarepack.Case(
        square, holes=[square * 0.2 + 0.4], size=0.05,
        boundary_layers=[{"loop": "hole_1", "first": 0.005, "growth": 1.2, "layers": 4}]))
    # The report measures the core's local-frame points, these are the caller's: they agree to
    # about 1e-9 (1.1e-9 measured on plate_hole's max), not bit for bit; another definition (the
    # longest side over the shortest, say) is off by percents.
    for result in (results["plate_hole"], layered):
        values, _ = pictures.element_quality(result, "aspect_ratio")
        assert values.mean() == pytest.approx(result.report["aspect_ratio_mean"], rel=1e-7)
        assert values.max() == pytest.approx(result.report["aspect_ratio_max"], rel=1e-7)
    assert layered.report["aspect_ratio_max"] > 5.0 > results["plate_hole"].report["aspect_ratio_max"]


def test_quality_histogram_sits_under_a_wide_map_and_beside_a_square_one(results: dict, tmp_path: Path) -> None:
    wide = pictures.quality_picture(results["airfoil_channel"], str(tmp_path / "w.png"))
    square = pictures.quality_picture(results["graded_square"], str(tmp_path / "s.png"))
    for fig, stacked in ((wide, True), (square, False)):
        fig.canvas.draw()
        m, h = [ax for ax in fig.axes if not hasattr(ax, "_colorbar")]
        if stacked:
            assert h.get_position().y1 <= m.get_position().y0 + 1e-6
        else:
            assert h.get_position().x0 >= m.get_position().x1 - 1e-6
        assert _covered(fig) >= MIN_COVERED * 0.8


def test_mesh_picture_has_the_domain_shape(results: dict, tmp_path: Path) -> None:
    for name, expect in (("airfoil_channel", 0.5), ("graded_square", 1.0), ("tall", 3.0)):
        fig = pictures.mesh_picture(results[name], str(tmp_path / f"{name}.png"))
        fig.canvas.draw()
        pos = fig.axes[0].get_position()
        w, h = fig.get_size_inches()
        assert (pos.height * h) / (pos.width * w) == pytest.approx(expect, rel=0.1), name
        assert max(w, h) <= 10
