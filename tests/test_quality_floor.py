"""Issue 15's quality floor: the worst element of every benchmark case meshed all-quad."""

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


@pytest.mark.parametrize("path", case_params())
def test_every_element_is_above_the_floor(path) -> None:
    result = squarepack.mesh(squarepack.load_case(path), mesh="all-quad")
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
