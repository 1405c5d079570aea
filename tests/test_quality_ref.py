"""The numpy reference of the quality measures (tests/quality_ref.py) on meshes whose numbers
are known by hand. Later the Rust report is compared with this reference through the
binding; for now these tests pin the reference itself."""

from __future__ import annotations

import numpy as np
import pytest

from quality_ref import (
    alignment,
    eps_g,
    eps_t,
    paper_lambda,
    quad_r_over_big_r,
    size_ratios,
    unique_edges,
)

NO_TRIANGLES = np.zeros((0, 3), dtype=np.int64)


def grid(nx: int, ny: int, h: float = 1.0, turn_deg: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """nx × ny square cells of side h, counter-clockwise, turned about the origin."""
    x, y = np.meshgrid(np.arange(nx + 1) * h, np.arange(ny + 1) * h)
    t = np.radians(turn_deg)
    pts = np.column_stack([x.ravel(), y.ravel()]) @ np.array(
        [[np.cos(t), np.sin(t)], [-np.sin(t), np.cos(t)]]
    )
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    k = (j * (nx + 1) + i).ravel()
    return pts, np.column_stack([k, k + 1, k + nx + 2, k + nx + 1])


def annulus(n_around: int = 32, n_radial: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """A structured O-grid: no corners anywhere."""
    rho = np.linspace(1.0, 1.5, n_radial + 1)
    t = 2 * np.pi * np.arange(n_around) / n_around
    pts = np.column_stack([(rho[:, None] * np.cos(t)).ravel(), (rho[:, None] * np.sin(t)).ravel()])
    i, j = np.meshgrid(np.arange(n_around), np.arange(n_radial))
    a, b = j * n_around + i, j * n_around + (i + 1) % n_around
    return pts, np.column_stack(
        [a.ravel(), b.ravel(), (b + n_around).ravel(), (a + n_around).ravel()]
    )


def zero_cross(m: np.ndarray) -> np.ndarray:
    return np.zeros(len(m))


def test_structured_grid() -> None:
    pts, quads = grid(10, 10)
    assert eps_g(pts, quads) == pytest.approx(0.0, abs=1e-12)
    # D = 3 on the whole boundary: only the four degree-2 corners are irregular.
    assert eps_t(pts, quads, NO_TRIANGLES) == pytest.approx(4 / 121)
    assert eps_t(pts, quads, NO_TRIANGLES, corner_aware=True) == 0.0


def test_structured_annulus_has_no_irregularity() -> None:
    pts, quads = annulus()
    assert eps_t(pts, quads, NO_TRIANGLES) == 0.0
    polar = lambda m: np.arctan2(m[:, 1], m[:, 0])  # noqa: E731
    assert alignment(pts, quads, NO_TRIANGLES, polar)["alignment_max_deg"] == pytest.approx(
        0.0, abs=1e-9
    )


def test_one_by_two_rectangle() -> None:
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    quads = np.array([[0, 1, 2, 3]])
    assert eps_g(pts, quads) == pytest.approx(1 / np.sqrt(2) - 1 / np.sqrt(5), abs=1e-14)
    assert eps_t(pts, quads, NO_TRIANGLES) == 1.0


def test_rhombus_closed_form() -> None:
    # 60°/120° rhombus of side 1: r = √3/4, R = 1 (the obtuse triple).
    s = np.sqrt(3) / 2
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.5, s], [0.5, s]])
    assert quad_r_over_big_r(pts, np.array([[0, 1, 2, 3]]))[0] == pytest.approx(np.sqrt(3) / 4)


def test_turned_grid_alignment_is_the_turn() -> None:
    pts, quads = grid(8, 8, 0.125, turn_deg=10.0)
    # The 1 × 1 grid turned with it; d = 0.125, so every band holds edges.
    c, s = np.cos(np.radians(10.0)), np.sin(np.radians(10.0))

    def distance(m: np.ndarray) -> np.ndarray:
        u, v = c * m[:, 0] + s * m[:, 1], -s * m[:, 0] + c * m[:, 1]
        return np.minimum(np.minimum(u, 1 - u), np.minimum(v, 1 - v))

    a = alignment(pts, quads, NO_TRIANGLES, zero_cross, lambda m: np.full(len(m), 0.125), distance)
    for key in ("alignment_mean_deg", "alignment_p95_deg", "alignment_max_deg"):
        assert a[key] == pytest.approx(10.0, abs=1e-9), key
    for band in a["alignment_bands"]:
        assert band["edges"] > 0
        assert band["mean_deg"] == pytest.approx(10.0, abs=1e-9)
        assert band["p95_deg"] == pytest.approx(10.0, abs=1e-9)
    assert sum(b["edges"] for b in a["alignment_bands"]) == len(unique_edges(quads, NO_TRIANGLES)[0])
    assert a["lambda"] == pytest.approx(np.cos(np.radians(10.0)))


@pytest.mark.parametrize("turn", [0.0, 10.0, 44.0, 46.0, 90.0, 100.0, -30.0, 135.0])
def test_alignment_folds_into_0_to_45(turn: float) -> None:
    pts, quads = grid(2, 2, turn_deg=turn)
    folded = abs((turn + 45.0) % 90.0 - 45.0)
    assert alignment(pts, quads, NO_TRIANGLES, zero_cross)["alignment_max_deg"] == pytest.approx(
        folded, abs=1e-9
    )


def test_paper_lambda_is_cos_of_the_deviation() -> None:
    rng = np.random.default_rng(1)
    pts, quads = grid(6, 6)
    pts = pts + rng.uniform(-0.2, 0.2, pts.shape)
    edges, _ = unique_edges(quads, NO_TRIANGLES)
    cross = lambda m: 0.4 * m[:, 0]  # noqa: E731
    a = alignment(pts, quads, NO_TRIANGLES, cross)
    from quality_ref import edge_deviation

    assert a["lambda"] == pytest.approx(np.cos(edge_deviation(pts, edges, cross)).mean(), abs=1e-12)
    assert np.all(paper_lambda(pts, edges, cross) >= 1 / np.sqrt(2) - 1e-15)


def test_triangles_count_in_eps_t() -> None:
    # A 3 × 3 grid with the corner cell split by its diagonal: nodes (0,0) and (1,1) gain one.
    pts, quads = grid(3, 3)
    corner = quads[0]
    tris = np.array([[corner[0], corner[1], corner[2]], [corner[0], corner[2], corner[3]]])
    assert eps_t(pts, quads[1:], tris) == pytest.approx(4 / 16)
    assert eps_t(pts, quads[1:], tris, corner_aware=True) == pytest.approx(2 / 16)


def test_uniform_grid_size_ratio() -> None:
    pts, quads = grid(20, 5, 0.05)
    r = size_ratios(pts, quads, NO_TRIANGLES, lambda m: np.full(len(m), 0.05))
    assert r["size_ratio_median"] == pytest.approx(1.0)
    assert r["size_ratio_p5"] == pytest.approx(1.0) and r["size_ratio_p95"] == pytest.approx(1.0)
    assert r["size_ratio_in_range"] == 1.0


def test_jittered_grid_is_irregular_but_bounded() -> None:
    rng = np.random.default_rng(2)
    pts, quads = grid(10, 10, 0.1)
    inner = (
        (pts[:, 0] > 1e-9) & (pts[:, 0] < 1 - 1e-9) & (pts[:, 1] > 1e-9) & (pts[:, 1] < 1 - 1e-9)
    )
    pts[inner] += rng.uniform(-0.02, 0.02, (inner.sum(), 2))
    g = eps_g(pts, quads)
    assert 0 < g < 0.2
    assert eps_t(pts, quads, NO_TRIANGLES, corner_aware=True) == 0.0
