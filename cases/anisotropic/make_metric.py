"""Write metric.vtu: an analytic anisotropic metric sampled on a triangle mesh of the unit square.

The metric asks for rectangles H_ALONG = 0.03 long in the direction at θ(x) = 30° + 40°·x and
h_across(y) = 0.006 + 0.015·y across it (aspect ratio 5 at y = 0 down to 1.4 at y = 1), so it
turns along x and grades along y: about 2.8·10³ quads. M = R diag(1/h_along², 1/h_across²) Rᵀ with R the rotation by
θ: its eigenvalues are 1/h², an edge e is on target when √(eᵀ M e) = 1 (Gmsh's and MMG's
convention). The point array ``M`` holds (xx, yy, xy) per node.

    python cases/anisotropic/make_metric.py      # rewrites cases/anisotropic/metric.vtu

Only numpy and meshio; tests import :func:`metric` from here as the analytic truth.
"""

from __future__ import annotations

import os

import numpy as np

#: The length wanted along the direction: 33 lengths across the square, so that most elements
#: lie more than two of them from the boundary, whose nodes hold the rectangles near it (the
#: share in band measures the metric's rectangles, not the boundary's rows).
H_ALONG = 0.03
#: h_across = ACROSS_0 + ACROSS_SLOPE · y: 0.006 at the bottom, 0.021 at the top.
ACROSS_0, ACROSS_SLOPE = 0.006, 0.015
#: θ = ANGLE_0 + ANGLE_SLOPE · x, degrees: the direction turns by 40° across the square.
ANGLE_0, ANGLE_SLOPE = 30.0, 40.0
#: Nodes per side of the sampling grid: spacing 1/40 = 0.025, where θ moves 1° and h_across
#: 0.000375; the components interpolated linearly give metric lengths within 0.3% of the
#: analytic metric's (measured over 20 000 random points and directions).
NODES = 41


def lengths(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(h_along, h_across, θ in radians) at the points."""
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    theta = np.radians(ANGLE_0 + ANGLE_SLOPE * x)
    return np.full(x.shape, H_ALONG), ACROSS_0 + ACROSS_SLOPE * y, theta


def metric(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mxx, myy, mxy) of the analytic metric at the points."""
    along, across, theta = lengths(x, y)
    c, s = np.cos(theta), np.sin(theta)
    a, b = 1.0 / along**2, 1.0 / across**2
    return a * c * c + b * s * s, a * s * s + b * c * c, (a - b) * c * s


def sample_mesh() -> tuple[np.ndarray, np.ndarray]:
    """A triangle mesh of the unit square: (NODES², 3) points and its triangles."""
    xs = np.linspace(0.0, 1.0, NODES)
    X, Y = np.meshgrid(xs, xs)
    points = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], axis=1)
    i = (np.arange(NODES - 1)[:, None] * NODES + np.arange(NODES - 1)[None, :]).ravel()
    triangles = np.concatenate([np.stack([i, i + 1, i + 1 + NODES], 1), np.stack([i, i + 1 + NODES, i + NODES], 1)])
    return points, triangles


def main() -> None:
    import meshio

    points, triangles = sample_mesh()
    m = np.stack(metric(points[:, 0], points[:, 1]), axis=1)
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "metric.vtu")
    meshio.write(out, meshio.Mesh(points, [("triangle", triangles)], point_data={"M": m}))
    print(f"{out}: {len(points)} nodes, {len(triangles)} triangles")


if __name__ == "__main__":
    main()
