"""Issue 15's quality floor: the worst element of every benchmark case, and of sampled outlines
of random shapes, meshed all-quad."""

from __future__ import annotations

import math

import numpy as np
import pytest

import squarepack
from conftest import case_params

#: The floor on every element's smallest corner scaled Jacobian.
FLOOR = 0.5
#: Domain corners sharper than this (radians) only ask 0.9·sin(angle) of their elements.
SHARP = math.radians(60)



def corner_sines(points: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """(m, 4) corner sines (scaled Jacobians) of counter-clockwise quads."""
    v = points[quads]
    a, b = np.roll(v, -1, axis=1) - v, np.roll(v, 1, axis=1) - v
    cross = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return cross / (np.hypot(a[..., 0], a[..., 1]) * np.hypot(b[..., 0], b[..., 1]))


def boundary_angles(points: np.ndarray, quads: np.ndarray) -> dict[int, float]:
    """Interior angle of the meshed domain at each boundary node (from its boundary edges: the
    domain's corner angle at a corner node, about π elsewhere)."""
    directed = {(int(a), int(b)) for q in quads for a, b in zip(q, np.roll(q, -1))}
    out: dict[int, int] = {}
    into: dict[int, int] = {}
    for a, b in directed:
        if (b, a) not in directed:
            out[a], into[b] = b, a
    angles = {}
    for p, n in out.items():
        u, w = points[n] - points[p], points[into[p]] - points[p]
        angles[p] = math.atan2(u[0] * w[1] - u[1] * w[0], u @ w) % (2 * math.pi)
    return angles


def assert_above_the_floor(result) -> None:
    """Valid, all-quad, and every quad at or above the floor (0.9·sin θ at a corner θ < 60°)."""
    assert result.report["valid"], result.report["problems"]
    points, quads = np.asarray(result.points), np.asarray(result.quads)
    assert len(quads) and not len(result.triangles)
    allowed = np.full(len(quads), FLOOR)
    for node, angle in boundary_angles(points, quads).items():
        if angle < SHARP:
            touching = (quads == node).any(axis=1)
            allowed[touching] = np.minimum(allowed[touching], 0.9 * math.sin(angle))
    worst = corner_sines(points, quads).min(axis=1)
    low = np.flatnonzero(worst < allowed)
    assert not len(low), f"{len(low)} elements below the floor, e.g. {low[:5]}: {worst[low[:5]]}"


@pytest.mark.parametrize("path", case_params())
def test_every_element_is_above_the_floor(path) -> None:
    assert_above_the_floor(squarepack.mesh(squarepack.load_case(path), mesh="all-quad"))


def sampled_outline(rng: np.random.Generator) -> np.ndarray:
    """A smooth star-shaped outline (five random harmonics of the radius) given as 60–160
    sampled points, as a contour from an image or a GIS layer reaches the mesher: no vertex is
    a corner under the default feature angle."""
    n = int(rng.integers(60, 160))
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = 1.0 + sum(rng.uniform(-0.25, 0.25) / m * np.cos(m * t + rng.uniform(0.0, 2.0 * np.pi))
                  for m in range(1, 6))
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


@pytest.mark.parametrize("seed", range(6))
def test_sampled_outlines_mesh_above_the_floor(seed: int) -> None:
    rng = np.random.default_rng(seed)
    outline = sampled_outline(rng)
    holes = [{"circle": {"center": [0.0, 0.0], "radius": 0.2}}] if seed % 2 else []
    direction = "boundary" if seed % 3 == 0 else float(rng.uniform(0.0, 90.0))
    case = squarepack.Case(outline, holes=holes, size=float(rng.uniform(0.04, 0.08)),
                           direction=direction, name=f"sampled_{seed}")
    assert_above_the_floor(squarepack.mesh(case, mesh="all-quad"))
