"""An independent pure-numpy reference for the quality measures of docs/case-format.md,
to check the Rust quality module against through the binding.

Written deliberately differently from the Rust code so the two do not share mistakes:
edges by ``np.unique`` instead of sorted side lists, circumradii by the law of sines
instead of abc/4K, the alignment angle by the four-fold angle ``atan2(sin 4d, cos 4d) / 4``
instead of a remainder, and λ straight from the paper's eq. 5. Slow but plain; meant for
small meshes.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

CrossField = Callable[[np.ndarray], np.ndarray]
"""Maps midpoints (k, 2) to cross angles (k,), radians."""


def element_sides(quads: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Every element side as a directed (from, to) pair, (s, 2)."""
    sides = []
    for cells in (np.asarray(quads).reshape(-1, 4), np.asarray(triangles).reshape(-1, 3)):
        if len(cells):
            sides.append(np.stack([cells, np.roll(cells, -1, axis=1)], axis=-1).reshape(-1, 2))
    return np.concatenate(sides) if sides else np.zeros((0, 2), dtype=np.int64)


def unique_edges(quads: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Undirected edges (e, 2) with (low, high) ends, and how many elements use each."""
    sides = np.sort(element_sides(quads, triangles), axis=1)
    edges, uses = np.unique(sides, axis=0, return_counts=True)
    return edges, uses


def boundary_mask(n_nodes: int, quads: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Nodes at the end of an edge that only one element uses."""
    edges, uses = unique_edges(quads, triangles)
    mask = np.zeros(n_nodes, dtype=bool)
    mask[edges[uses == 1].ravel()] = True
    return mask


def corner_angles(points: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """Interior angle at each corner of convex counter-clockwise cells, (m, k), radians."""
    p = np.asarray(points, dtype=float)[np.asarray(cells)]
    to_next = np.roll(p, -1, axis=1) - p
    to_prev = np.roll(p, 1, axis=1) - p
    cos = np.sum(to_next * to_prev, axis=-1) / (
        np.linalg.norm(to_next, axis=-1) * np.linalg.norm(to_prev, axis=-1)
    )
    return np.arccos(np.clip(cos, -1.0, 1.0))


def eps_t(
    points: np.ndarray, quads: np.ndarray, triangles: np.ndarray, corner_aware: bool = False
) -> float:
    """Topological irregularity (eq. 7) over the nodes the elements use. D = 4 inside, 3 on
    the boundary (the README); with ``corner_aware`` a boundary node's D is
    max(2, 1 + round(θ / 90°)) for its boundary angle θ (the Rust ``eps_t_corners``)."""
    n = len(points)
    edges, _ = unique_edges(quads, triangles)
    degree = np.bincount(edges.ravel(), minlength=n)
    on_boundary = boundary_mask(n, quads, triangles)
    used = np.zeros(n, dtype=bool)
    for cells in (quads, triangles):
        used[np.asarray(cells, dtype=np.int64).ravel()] = True
    ideal = np.where(on_boundary, 3.0, 4.0)
    if corner_aware:
        theta = np.zeros(n)
        for cells in (np.asarray(quads).reshape(-1, 4), np.asarray(triangles).reshape(-1, 3)):
            if len(cells):
                np.add.at(theta, cells.ravel(), corner_angles(points, cells).ravel())
        ideal = np.where(on_boundary, np.maximum(2.0, 1.0 + np.round(theta / (np.pi / 2))), 4.0)
    return float(np.mean(np.abs(degree[used] - ideal[used])))


def quad_r_over_big_r(points: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """r/R of each convex quad: r the smallest r_k = L_k / (cot(α/2) + cot(β/2)), R the
    largest circumradius of the four vertex triples."""
    p = np.asarray(points, dtype=float)[np.asarray(quads).reshape(-1, 4)]
    angles = corner_angles(points, np.asarray(quads).reshape(-1, 4))
    side = np.linalg.norm(np.roll(p, -1, axis=1) - p, axis=-1)  # side k joins corners k, k+1
    cot_half = 1.0 / np.tan(angles / 2)
    r = np.min(side / (cot_half + np.roll(cot_half, -1, axis=1)), axis=1)
    radii = []
    for drop in range(4):
        a, b, c = (p[:, (drop + j) % 4] for j in (1, 2, 3))
        # Law of sines: R = |bc| / (2 sin A), A the angle at a.
        u, v = b - a, c - a
        sin_a = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]) / (
            np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1)
        )
        radii.append(np.linalg.norm(c - b, axis=1) / (2 * sin_a))
    return r / np.max(radii, axis=0)


def eps_g(points: np.ndarray, quads: np.ndarray) -> float:
    """Geometric irregularity (eq. 8): mean over quads of 1/√2 − r/R."""
    return float(np.mean(1 / np.sqrt(2) - quad_r_over_big_r(points, quads)))


def edge_deviation(points: np.ndarray, edges: np.ndarray, cross: CrossField) -> np.ndarray:
    """Angle of each edge to the nearest arm of the cross at its midpoint, radians in
    [0, π/4]: the cross is four-fold symmetric, so the four-fold angle identifies the arms."""
    p = np.asarray(points, dtype=float)
    a, b = p[edges[:, 0]], p[edges[:, 1]]
    d = np.arctan2(b[:, 1] - a[:, 1], b[:, 0] - a[:, 0]) - cross(0.5 * (a + b))
    return np.abs(np.arctan2(np.sin(4 * d), np.cos(4 * d))) / 4


def paper_lambda(points: np.ndarray, edges: np.ndarray, cross: CrossField) -> np.ndarray:
    """λ of each edge as eq. 5 defines it: |u·v| or √(1 − (u·v)²), whichever is ≥ 1/√2."""
    p = np.asarray(points, dtype=float)
    a, b = p[edges[:, 0]], p[edges[:, 1]]
    u = (b - a) / np.linalg.norm(b - a, axis=1)[:, None]
    phi = cross(0.5 * (a + b))
    dot = np.abs(u[:, 0] * np.cos(phi) + u[:, 1] * np.sin(phi))
    return np.where(dot >= 1 / np.sqrt(2), dot, np.sqrt(np.clip(1 - dot**2, 0, 1)))


#: Where the distance bands part, in units of the local size d (the Rust ALIGNMENT_BANDS).
BANDS = (1.0, 3.0)


def alignment(
    points: np.ndarray,
    quads: np.ndarray,
    triangles: np.ndarray,
    cross: CrossField,
    size: Callable[[np.ndarray], np.ndarray] | None = None,
    distance: Callable[[np.ndarray], np.ndarray] | None = None,
) -> dict[str, object]:
    """The README's alignment statistics in degrees (percentiles linear, as numpy's default)
    over all edges, and λ's mean; given the size and the boundary distance (both of midpoints
    (k, 2)), also ``alignment_bands``: per band of midpoint distance over size, [0, 1), [1, 3)
    and ≥ 3, the edge count and the mean and p95 (None for an empty band)."""
    edges, _ = unique_edges(quads, triangles)
    dev = np.degrees(edge_deviation(points, edges, cross))
    out: dict[str, object] = {
        "alignment_mean_deg": float(dev.mean()),
        "alignment_p95_deg": float(np.percentile(dev, 95)),
        "alignment_max_deg": float(dev.max()),
        "lambda": float(paper_lambda(points, edges, cross).mean()),
    }
    if size is not None and distance is not None:
        p = np.asarray(points, dtype=float)
        mid = 0.5 * (p[edges[:, 0]] + p[edges[:, 1]])
        ratio = np.abs(distance(mid)) / size(mid)
        which = np.digitize(ratio, BANDS)  # 0 below 1, 1 in [1, 3), 2 from 3 on
        bands = []
        for k in range(3):
            d = dev[which == k]
            bands.append({
                "edges": int(len(d)),
                "mean_deg": float(d.mean()) if len(d) else None,
                "p95_deg": float(np.percentile(d, 95)) if len(d) else None,
            })
        out["alignment_bands"] = bands
    return out


def size_ratios(
    points: np.ndarray,
    quads: np.ndarray,
    triangles: np.ndarray,
    size: Callable[[np.ndarray], np.ndarray],
) -> dict[str, float]:
    """Edge length over the target size at the midpoint: median, p5, p95, share in [0.7, 1.4]."""
    edges, _ = unique_edges(quads, triangles)
    p = np.asarray(points, dtype=float)
    a, b = p[edges[:, 0]], p[edges[:, 1]]
    ratio = np.linalg.norm(b - a, axis=1) / size(0.5 * (a + b))
    return {
        "size_ratio_median": float(np.median(ratio)),
        "size_ratio_p5": float(np.percentile(ratio, 5)),
        "size_ratio_p95": float(np.percentile(ratio, 95)),
        "size_ratio_in_range": float(np.mean((ratio >= 0.7) & (ratio <= 1.4))),
    }
