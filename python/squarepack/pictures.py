"""The pictures the CLI draws, composed from the primitives in `plot`: the fields (Figure 1a
of the paper), the mesh, the method's stages side by side (Figure 1), and a quality map."""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
from matplotlib.figure import Figure
from matplotlib.path import Path as MplPath

from . import plot

#: Samples of the fields along the longer side of the bounding box.
FIELD_SAMPLES = 160
#: The longer side of a one-panel picture's drawing, inches.
PICTURE_INCHES = 9.0
#: Room for a title and tick labels, and for a colour bar, inches.
LABELS_INCHES = 0.8
COLOR_BAR_INCHES = 1.3
#: Each measure's range, fixed so the colours mean the same on every mesh: the scaled Jacobian
#: of a valid quad is in (0, 1]; the alignment error is in [0°, 45°], but the colours span
#: [0°, 20°] (worse quads get the end colour, the histogram still shows them) so the figures
#: that matter, issue 17's 2°, 5° and 8°, look different. The aspect ratio is ≥ 1; the colours
#: span [1, 20] on a log scale, so the isotropic mesh's 1–2 and a layer's outer rows' 2–20 look
#: different (a layer's wall rows, 27 on the airfoil's, can reach hundreds: the end colour).
MEASURE_RANGE = {"scaled_jacobian": (0.0, 1.0), "alignment": (0.0, 20.0), "aspect_ratio": (1.0, 20.0)}
#: The measures whose colours go by the value's logarithm.
MEASURE_LOG = frozenset({"aspect_ratio"})
#: The alignment picture outlines the report's distance bands: these distances from the
#: boundary, in units of the local size d (the quality module's ALIGNMENT_BANDS).
BAND_LEVELS = (1.0, 3.0)
#: Which end of each measure is bad.
MEASURE_WORST = {"scaled_jacobian": "min", "alignment": "max", "aspect_ratio": "max"}
#: Below this aspect (height / width) the quality histogram goes under the map, not beside it.
WIDE_ASPECT = 0.75


def _tolerance(bbox: tuple) -> float:
    (x0, y0), (x1, y1) = bbox
    return 2e-4 * float(np.hypot(x1 - x0, y1 - y0))


def _inside(polylines: list, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Even-odd over the loops: inside the outer loop and outside every hole."""
    pts = np.column_stack([x.ravel(), y.ravel()])
    odd = np.zeros(len(pts), dtype=bool)
    for loop in polylines:
        odd ^= MplPath(np.asarray(loop)).contains_points(pts)
    return odd.reshape(x.shape)


def draw_fields(ax: Any, source: Any, bbox: tuple, polylines: list) -> None:
    """Direction crosses over the size colour map. `source` has size_at/angle_at(x, y)."""
    (x0, y0), (x1, y1) = bbox
    step = max(x1 - x0, y1 - y0) / FIELD_SAMPLES
    xs = np.arange(x0 + 0.5 * step, x1, step)
    ys = np.arange(y0 + 0.5 * step, y1, step)
    X, Y = np.meshgrid(xs, ys)
    fx, fy = np.ascontiguousarray(X.ravel()), np.ascontiguousarray(Y.ravel())
    size = np.asarray(source.size_at(fx, fy)).reshape(X.shape)
    angle = np.asarray(source.angle_at(fx, fy)).reshape(X.shape)
    plot.plot_fields(ax, polylines, xs, ys, size, angle, _inside(polylines, X, Y))


def fields_picture(prep: Any, path: str, title: str = "") -> Figure:
    """`squarepack fields --plot`: the method's Figure 1a for a prepared case."""
    bbox = prep.bbox
    polylines = prep.polylines(_tolerance(bbox))
    lo, hi = prep.size_range
    bar = COLOR_BAR_INCHES if hi > lo * (1 + plot.CONSTANT_SIZE_SPREAD) else 0.0
    fig = Figure(figsize=_figsize(bbox, extra_width=bar), layout="constrained")
    ax = fig.subplots()
    draw_fields(ax, prep, bbox, polylines)
    ax.set_aspect("equal")
    ax.set_title(f"{title}: direction crosses over the size d" if title else "direction and size")
    fig.savefig(path, dpi=150)
    return fig


def _aspect(bbox: tuple) -> float:
    """Height over width of the domain (bounded, so a sliver still gets a visible panel)."""
    (x0, y0), (x1, y1) = bbox
    return float(np.clip((y1 - y0) / max(x1 - x0, 1e-300), 0.02, 50.0))


def _figsize(bbox: tuple, longer: float = PICTURE_INCHES, extra_width: float = 0.0) -> tuple[float, float]:
    """A figure whose drawing has the domain's shape, its longer side ``longer`` inches."""
    a = _aspect(bbox)
    w, h = (longer, longer * a) if a <= 1 else (longer / a, longer)
    return (w + extra_width + LABELS_INCHES, h + LABELS_INCHES)


def _bbox(points: np.ndarray) -> tuple:
    lo, hi = points.min(axis=0), points.max(axis=0)
    return (tuple(lo), tuple(hi))


def _regions(result: Any) -> dict:
    """plot_mesh's arguments that colour a case of regions' elements by region (none for one face)."""
    if not result.region_names:
        return {}
    return {"element_region": result.element_region, "region_names": result.region_names}


def mesh_picture(result: Any, path: str) -> Figure:
    bbox = _bbox(result.points)
    fig = Figure(figsize=_figsize(bbox), layout="constrained")
    ax = fig.subplots()
    plot.plot_mesh(ax, result.points, result.quads, result.triangles, result.polylines(), **_regions(result))
    ax.set_aspect("equal")
    ax.set_title(f"{len(result.quads)} quads, {len(result.triangles)} triangles")
    fig.savefig(path, dpi=150)
    return fig


def stages_picture(result: Any, path: str) -> Figure:
    """Figure 1 of the paper: direction field, packed cells, nodes, Delaunay triangles,
    quad-dominant mesh, all-quad mesh."""
    core = result._core
    bbox = _bbox(result.points)
    polylines = result.polylines()
    centres = core.cell_centres
    qd_quads, qd_tris = core.quad_dominant

    def outline(ax: Any) -> None:
        plot.plot_polylines(ax, polylines, color="0.4", linewidth=0.8)
        ax.set_aspect("equal")

    def fields(ax: Any) -> None:
        draw_fields(ax, result, bbox, polylines)
        ax.set_aspect("equal")

    def cells(ax: Any) -> None:
        plot.plot_cells(ax, centres, core.cell_sides, core.cell_angles)
        outline(ax)

    def nodes(ax: Any) -> None:
        plot.plot_points(ax, centres)
        outline(ax)

    def triangles(ax: Any) -> None:
        plot.plot_triangles(ax, centres, core.delaunay_triangles)
        ax.set_aspect("equal")

    def quad_dominant(ax: Any) -> None:
        plot.plot_mesh(ax, centres, qd_quads, qd_tris)
        ax.set_aspect("equal")

    def final(ax: Any) -> None:
        plot.plot_mesh(ax, result.points, result.quads, result.triangles, **_regions(result))
        ax.set_aspect("equal")

    n_cells = len(centres)
    stages = [
        ("(a) direction field and size", fields),
        (f"(b–d) {n_cells} packed square cells", cells),
        ("(e) nodes at the cell centres", nodes),
        (f"(f) Delaunay: {len(core.delaunay_triangles)} triangles", triangles),
        (f"(g) quad-dominant: {len(qd_quads)} quads, {len(qd_tris)} triangles", quad_dominant),
        (f"(h) {result.kind}: {len(result.quads)} quads", final),
    ]
    return plot.plot_stages(path, stages, aspect=_aspect(bbox))


def element_quality(result: Any, measure: str) -> tuple[np.ndarray, str]:
    """Per-quad scaled Jacobian, alignment error (degrees, mean over the quad's sides), or
    aspect ratio: max(a, b) / min(a, b), a the mean length of sides 0 and 2 (corner 0 to 1 and
    2 to 3), b of sides 1 and 3 — the definition of the core's report (``aspect_ratio_max``,
    ``aspect_ratio_mean``; it measures the points in its local frame, these the caller's, so the
    two agree to rounding, about 1e-9); infinite for a quad with a side pair of length 0."""
    p = np.asarray(result.points, dtype=float)
    q = np.asarray(result.quads, dtype=np.int64)
    corners = p[q]
    if measure == "aspect_ratio":
        sides = np.linalg.norm(np.roll(corners, -1, axis=1) - corners, axis=2)
        a = 0.5 * (sides[:, 0] + sides[:, 2])
        b = 0.5 * (sides[:, 1] + sides[:, 3])
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.maximum(a, b) / np.minimum(a, b)
        return np.where(np.maximum(a, b) > 0, ratio, np.inf), "aspect ratio"
    prev = np.roll(corners, 1, axis=1) - corners
    nxt = np.roll(corners, -1, axis=1) - corners
    if measure == "scaled_jacobian":
        cross = nxt[..., 0] * prev[..., 1] - nxt[..., 1] * prev[..., 0]
        norm = np.linalg.norm(nxt, axis=2) * np.linalg.norm(prev, axis=2)
        return (cross / np.maximum(norm, 1e-300)).min(axis=1), "scaled Jacobian"
    mid = 0.5 * (corners + np.roll(corners, -1, axis=1))
    theta = np.asarray(result.angle_at(mid[..., 0].ravel(), mid[..., 1].ravel())).reshape(mid.shape[:2])
    phi = np.arctan2(nxt[..., 1], nxt[..., 0])
    d = np.mod(phi - theta, np.pi / 2)
    dev = np.degrees(np.minimum(d, np.pi / 2 - d))
    return dev.mean(axis=1), "alignment error (deg)"


def _band_lines(ax: Any, result: Any) -> None:
    """Dashed lines where the distance from the boundary is 1·d and 3·d (d the local size),
    interpolated over the quads' nodes: the edges of the report's alignment bands."""
    p = np.asarray(result.points, dtype=float)
    q = np.asarray(result.quads, dtype=np.int64)
    if len(q) == 0:
        return
    ratio = result.boundary_distance_at(p[:, 0], p[:, 1]) / result.size_at(p[:, 0], p[:, 1])
    tris = np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])
    ax.tricontour(p[:, 0], p[:, 1], tris, ratio, levels=list(BAND_LEVELS), colors="white",
                  linestyles="dashed", linewidths=0.8)


def quality_picture(result: Any, path: str, measure: str = "scaled_jacobian") -> Figure:
    """The elements coloured by ``measure`` on its natural range, and the histogram of the
    values with log counts: beside the map, or under it for a wide domain. Returns the figure
    (already saved)."""
    values, label = element_quality(result, measure)
    bbox = _bbox(result.points)
    a = _aspect(bbox)
    w, h = _figsize(bbox, extra_width=COLOR_BAR_INCHES)
    if a < WIDE_ASPECT:
        fig = Figure(figsize=(w, h + 3.0), layout="constrained")
        ax, hist = fig.subplots(2, 1, gridspec_kw={"height_ratios": [h, 3.0]})
    else:
        fig = Figure(figsize=(w + 5.0, h), layout="constrained")
        ax, hist = fig.subplots(1, 2, gridspec_kw={"width_ratios": [w, 5.0]})
    lo, hi = MEASURE_RANGE[measure]
    plot.plot_quality(ax, result.points, result.quads, values, label, vmin=lo, vmax=hi,
                      hist_ax=hist, worst=MEASURE_WORST[measure], log=measure in MEASURE_LOG)
    title = f"{label}: {len(values)} quads"
    if measure == "alignment":
        _band_lines(ax, result)
        bands = result.report.get("alignment_bands") or []
        text = [f"{name}: {b['mean_deg']:.1f}/{b['p95_deg']:.1f}" for name, b in
                zip(("<1d", "1-3d", ">=3d"), bands) if b.get("mean_deg") is not None]
        title += "\nmean/p95 by distance from the boundary (dashed): " + ", ".join(text)
    ax.set_title(title)
    fig.savefig(path, dpi=150)
    return fig
