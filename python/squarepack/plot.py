"""Pictures of meshes, fields and the method's stages (Figure 1 of the paper).

Works on plain numpy arrays. Every function draws into an Axes it is given (or a Figure),
with one collection per kind of item rather than a plot call per element, so a 10^6-element
mesh draws in seconds. Polygons go into compound paths of many polygons each (a
PathCollection of a few paths) rather than a PolyCollection: matplotlib builds one Path
object per polygon in Python, which alone takes seconds at 10^6. Per-element colours are
quantised to the colour map's levels, one compound path per level.

Figures are made with ``matplotlib.figure.Figure`` directly, not pyplot, so nothing here
touches pyplot's global figure state or the process's backend; png output is rendered by Agg.
"""

from __future__ import annotations

import functools
import io
import os
import textwrap
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.axis import Axis
from matplotlib import colormaps
from matplotlib.collections import Collection, LineCollection, PathCollection
from matplotlib.colors import ListedColormap, LogNorm, Normalize
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure, SubFigure
from matplotlib.path import Path as MplPath
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

RASTERIZE_ABOVE = 20_000
"""Collections with more items than this are rasterized in vector output, where 10^6
polygons would make an svg/pdf of hundreds of megabytes."""

Polylines = Sequence[np.ndarray]


def _xy(points: np.ndarray) -> np.ndarray:
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] < 2:
        raise ValueError(f"points must have shape (n, 2), got {pts.shape}")
    return pts[:, :2]


def _indices(cells: np.ndarray | None, width: int) -> np.ndarray:
    if cells is None:
        return np.zeros((0, width), dtype=np.int64)
    arr = np.asarray(cells, dtype=np.int64)
    return arr.reshape(-1, width) if arr.size else np.zeros((0, width), dtype=np.int64)


POLYGONS_PER_PATH = 20_000
"""Polygons per compound path: long enough to be cheap, short enough for Agg's limits."""

COLOR_LEVELS = 256

HISTOGRAM_FLOOR = 0.5
"""The bottom of a quality histogram's log count axis: under one element, so a bin of one is a
visible bar (left to matplotlib, the axis starts near the smallest bar)."""

CONSTANT_SIZE_SPREAD = 1e-6
"""A size field whose spread is below this fraction of its largest value is drawn as constant."""
CONSTANT_SIZE_COLOR = "#cfe3cf"

FRAME_MARGIN = 0.03
"""Margin around the domain in field pictures, as a fraction of its longer side."""


def _compound_paths(verts: np.ndarray) -> list[MplPath]:
    """(m, k, 2) polygons as closed subpaths of a few compound paths."""
    m, k = verts.shape[:2]
    codes_one = np.full(k + 1, MplPath.LINETO, dtype=MplPath.code_type)
    codes_one[0], codes_one[-1] = MplPath.MOVETO, MplPath.CLOSEPOLY
    closed = np.concatenate([verts, verts[:, :1]], axis=1)
    paths = []
    for start in range(0, m, POLYGONS_PER_PATH):
        chunk = closed[start : start + POLYGONS_PER_PATH]
        paths.append(MplPath(chunk.reshape(-1, 2), np.tile(codes_one, len(chunk))))
    return paths


def _polygons(verts: np.ndarray, **style: object) -> PathCollection:
    """Polygons of one style, in data coordinates (no offsets, so not drawn as markers)."""
    return PathCollection(_compound_paths(verts), **style)


def _add(ax: Axes, collection: Collection, count: int) -> None:
    if count > RASTERIZE_ABOVE:
        collection.set_rasterized(True)
    ax.add_collection(collection, autolim=True)


def _finish(ax: Axes) -> None:
    ax.set_aspect("equal")
    ax.autoscale_view()


def _edge_width(count: int) -> float:
    # Thin lines for big meshes, or the edges paint the elements over entirely.
    return float(np.clip(2.0 / np.sqrt(max(count, 1)) * 10, 0.05, 0.8))


def plot_mesh(
    ax: Axes,
    points: np.ndarray,
    quads: np.ndarray | None,
    triangles: np.ndarray | None,
    boundary_polylines: Polylines | None = None,
    *,
    quad_color: str = "#dce9f5",
    triangle_color: str = "#f5d9c4",
    edge_color: str = "k",
    element_region: np.ndarray | None = None,
    region_names: Sequence[str] = (),
) -> None:
    """Elements filled (triangles in a second colour, so a quad-dominant mesh shows them),
    edges drawn, and optionally the true boundary on top.

    With ``region_names`` (a case of regions) and ``element_region`` (the region index of each
    element, quads first), each region is filled in a colour of its own, its triangles in a
    lighter tint of it, and a legend names the regions."""
    xy = _xy(points)
    q, t = _indices(quads, 4), _indices(triangles, 3)
    width = _edge_width(len(q) + len(t))
    if region_names:
        _plot_regions(ax, xy, q, t, np.asarray(element_region, dtype=np.int64).reshape(-1), region_names, edge_color, width)
    else:
        for cells, color in ((q, quad_color), (t, triangle_color)):
            if len(cells):
                pc = _polygons(xy[cells], facecolors=color, edgecolors=edge_color, linewidths=width)
                _add(ax, pc, len(cells))
    if boundary_polylines is not None:
        plot_polylines(ax, boundary_polylines, color="C3", linewidth=1.2)
    _finish(ax)


REGION_COLORS = "tab10"
"""Colour map of the regions' fills (cycled when there are more regions than colours)."""
TRIANGLE_TINT = 0.5
"""A region's triangles are its colour mixed this much with white."""


def _plot_regions(
    ax: Axes, xy: np.ndarray, q: np.ndarray, t: np.ndarray, region: np.ndarray,
    names: Sequence[str], edge_color: str, width: float,
) -> None:
    from matplotlib.patches import Patch

    if len(region) != len(q) + len(t):
        raise ValueError(f"element_region has {len(region)} entries for {len(q) + len(t)} elements")
    cmap = colormaps[REGION_COLORS]
    count = getattr(cmap, "N", 10)
    handles = []
    for j, name in enumerate(names):
        color = np.asarray(cmap(j % count))
        tint = color + (1.0 - color) * TRIANGLE_TINT
        for cells, of_cells, fill in ((q, region[: len(q)], color), (t, region[len(q) :], tint)):
            mine = cells[of_cells == j]
            if len(mine):
                pc = _polygons(xy[mine], facecolors=[fill], edgecolors=edge_color, linewidths=width)
                _add(ax, pc, len(mine))
        handles.append(Patch(facecolor=color, edgecolor=edge_color, label=name))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)


def plot_polylines(
    ax: Axes, polylines: Polylines, *, color: str = "k", linewidth: float = 1.0
) -> None:
    """Open or closed curves, each an (k, 2) array of vertices (close a loop by repeating
    its first vertex)."""
    lines = [np.asarray(p, dtype=np.float64)[:, :2] for p in polylines if len(p) > 1]
    if lines:
        ax.add_collection(LineCollection(lines, colors=color, linewidths=linewidth), autolim=True)
    _finish(ax)


def plot_quality(
    target: Figure | SubFigure | Axes,
    points: np.ndarray,
    quads: np.ndarray,
    values: np.ndarray,
    label: str,
    *,
    cmap: str = "viridis",
    vmin: float | None = None,
    vmax: float | None = None,
    bins: int = 50,
    hist_ax: Axes | None = None,
    worst: str | None = None,
    log: bool = False,
) -> tuple[Axes, Axes | None]:
    """Quads coloured by one value each, with a colour bar, and a histogram of the values with
    log counts (so the few bad elements show beside the thousands of good ones). Non-finite
    values are left blank. ``vmin``/``vmax`` fix the colour scale and the histogram's range
    (a measure's natural range, so a mesh of good elements does not look bad); values past them
    get the end colours and widen the histogram. ``worst`` ("min" or "max") marks the worst
    value on the histogram. ``log``: colours, colour bar and the histogram's bins and value axis
    go by the value's logarithm (for a measure spanning decades, such as the aspect ratio);
    values ≤ 0 are then left blank.

    Given a Figure, the map and the histogram get one panel each; given an Axes, the map goes
    there and the histogram into ``hist_ax`` if one is passed. Returns (map, histogram).
    """
    xy = _xy(points)
    q = _indices(quads, 4)
    vals = np.asarray(values, dtype=np.float64).reshape(-1)
    if len(vals) != len(q):
        raise ValueError(f"{len(vals)} values for {len(q)} quads")
    if isinstance(target, Axes):
        ax, fig = target, target.figure
    else:
        fig = target
        ax, hist_ax = fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 2]})
    ok = np.isfinite(vals) & (vals > 0 if log else True)
    finite = vals[ok]
    lo = vmin if vmin is not None else (float(finite.min()) if len(finite) else 1.0 if log else 0.0)
    hi = vmax if vmax is not None else (float(finite.max()) if len(finite) else 10.0 if log else 1.0)
    scale = np.log if log else (lambda x: x)
    span = scale(hi) - scale(lo) if hi > lo else 1.0
    level = np.clip(((scale(vals[ok]) - scale(lo)) / span * COLOR_LEVELS).astype(np.int64), 0, COLOR_LEVELS - 1)
    cells = q[ok]
    order = np.argsort(level, kind="stable")
    counts = np.bincount(level, minlength=COLOR_LEVELS)
    colors = colormaps[cmap]((np.arange(COLOR_LEVELS) + 0.5) / COLOR_LEVELS)
    paths, facecolors = [], []
    for lev, group in enumerate(np.split(order, np.cumsum(counts)[:-1])):
        if len(group):
            chunk = _compound_paths(xy[cells[group]])
            paths += chunk
            facecolors += [colors[lev]] * len(chunk)
    pc = PathCollection(paths, facecolors=facecolors, edgecolors="none")
    _add(ax, pc, len(q))
    _finish(ax)
    mappable = ScalarMappable(norm=(LogNorm if log else Normalize)(lo, hi), cmap=cmap)
    bar = fig.colorbar(mappable, ax=ax, label=label, shrink=0.8)
    if log:
        _log_ticks(bar.ax.yaxis)
    if hist_ax is not None and len(finite):
        h_lo, h_hi = min(lo, float(finite.min())), max(hi, float(finite.max()))
        if h_hi <= h_lo:
            h_lo, h_hi = (h_lo / 1.5, h_hi * 1.5) if log else (h_lo - 0.5, h_hi + 0.5)
        if log:
            hist_ax.hist(finite, bins=np.geomspace(h_lo, h_hi, bins + 1), color="C0", log=True)
            hist_ax.set_xscale("log")
            _log_ticks(hist_ax.xaxis)
        else:
            hist_ax.hist(finite, bins=bins, range=(h_lo, h_hi), color="C0", log=True)
        hist_ax.set_xlim(h_lo, h_hi)
        # Below 1 on the log count axis, whatever the smallest bar: a bin of one element shows.
        hist_ax.set_ylim(bottom=HISTOGRAM_FLOOR)
        hist_ax.set_xlabel(label)
        hist_ax.set_ylabel("elements (log scale)")
        if worst in ("min", "max"):
            w = float(finite.min() if worst == "min" else finite.max())
            hist_ax.axvline(w, color="C3", linewidth=1.0, linestyle="--")
            hist_ax.annotate(f"{worst} {w:.3g}", (w, 1), xycoords=("data", "axes fraction"),
                             xytext=(3 if worst == "min" else -3, -12), textcoords="offset points",
                             ha="left" if worst == "min" else "right", color="C3")
    return ax, hist_ax


def _log_ticks(axis: Axis) -> None:
    """Ticks at 1, 2 and 5 of each decade, labelled as plain numbers: a range such as [1, 20]
    would otherwise show only 1 and 10."""
    axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(NullFormatter())


def _cross_segments(cx: np.ndarray, cy: np.ndarray, theta: np.ndarray, arm: float) -> np.ndarray:
    """Two perpendicular segments through each centre: (2n, 2, 2)."""
    segs = []
    for a in (theta, theta + np.pi / 2):
        dx, dy = arm * np.cos(a), arm * np.sin(a)
        segs.append(
            np.stack([np.stack([cx - dx, cy - dy], -1), np.stack([cx + dx, cy + dy], -1)], 1)
        )
    return np.concatenate(segs)


def plot_fields(
    ax: Axes,
    polylines: Polylines,
    xs: np.ndarray,
    ys: np.ndarray,
    size_values: np.ndarray,
    angles: np.ndarray,
    inside_mask: np.ndarray,
    *,
    crosses_across: int = 30,
    cmap: str = "viridis",
) -> None:
    """The problem's fields as in Figure 1a: the size d as a colour map inside the domain,
    direction crosses on a subsampled grid, and the domain outline.

    ``size_values``, ``angles`` (radians) and ``inside_mask`` have shape (len(ys), len(xs)):
    entry [j, i] belongs to (xs[i], ys[j]). About ``crosses_across`` crosses are drawn along
    the longer side.
    """
    x = np.asarray(xs, dtype=np.float64).reshape(-1)
    y = np.asarray(ys, dtype=np.float64).reshape(-1)
    shape = (len(y), len(x))
    size = np.asarray(size_values, dtype=np.float64)
    ang = np.asarray(angles, dtype=np.float64)
    inside = np.asarray(inside_mask, dtype=bool)
    for arr, name in ((size, "size_values"), (ang, "angles"), (inside, "inside_mask")):
        if arr.shape != shape:
            raise ValueError(
                f"{name} must have shape (len(ys), len(xs)) = {shape}, got {arr.shape}"
            )
    d = size[inside & np.isfinite(size)]
    constant = len(d) == 0 or float(d.max() - d.min()) <= CONSTANT_SIZE_SPREAD * float(abs(d).max())
    if constant:
        # One size everywhere: a colour bar would stretch rounding noise over its whole scale.
        fill = np.ma.masked_where(~inside, np.zeros_like(size))
        ax.pcolormesh(x, y, fill, cmap=ListedColormap([CONSTANT_SIZE_COLOR]), shading="nearest")
        if len(d):
            ax.set_xlabel(f"size d = {float(d.mean()):.4g} everywhere")
    else:
        mesh = ax.pcolormesh(x, y, np.ma.masked_where(~inside, size), cmap=cmap, shading="nearest")
        ax.figure.colorbar(mesh, ax=ax, label="target size d", shrink=0.8)

    step = max(1, int(np.ceil(max(shape) / max(crosses_across, 1))))
    jj, ii = np.meshgrid(np.arange(0, shape[0], step), np.arange(0, shape[1], step), indexing="ij")
    keep = inside[jj, ii]
    jj, ii = jj[keep], ii[keep]
    if len(jj):
        spacing = step * min(np.ptp(x) / max(len(x) - 1, 1), np.ptp(y) / max(len(y) - 1, 1))
        segs = _cross_segments(x[ii], y[jj], ang[jj, ii], 0.35 * spacing)
        ax.add_collection(LineCollection(segs, colors="k", linewidths=0.8), autolim=True)
    plot_polylines(ax, polylines, color="k", linewidth=1.2)
    frame(ax, polylines)


def frame(ax: Axes, polylines: Polylines, margin: float = FRAME_MARGIN) -> None:
    """Axes limits: the loops' bounding box and ``margin`` of its longer side all round. (The
    size map's sticky edges would otherwise stop autoscaling at the domain on some sides and
    cut its boundary line in half.)"""
    pts = [np.asarray(p, dtype=np.float64)[:, :2] for p in polylines if len(p)]
    if not pts:
        return
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = margin * float(max(hi - lo)) or 1.0
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)


def plot_cells(
    ax: Axes,
    centres: np.ndarray,
    sides: np.ndarray,
    angles: np.ndarray,
    *,
    facecolor: str = "#9ecae1",
    edgecolor: str = "#08519c",
    alpha: float = 0.6,
) -> None:
    """Square cells of side s turned by their angle (radians) about their centres."""
    c = _xy(centres)
    s = np.broadcast_to(np.asarray(sides, dtype=np.float64), (len(c),))
    a = np.broadcast_to(np.asarray(angles, dtype=np.float64), (len(c),))
    corners = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    cos, sin = np.cos(a)[:, None], np.sin(a)[:, None]
    lx, ly = corners[None, :, 0] * s[:, None], corners[None, :, 1] * s[:, None]
    verts = np.stack([c[:, :1] + cos * lx - sin * ly, c[:, 1:2] + sin * lx + cos * ly], axis=-1)
    pc = _polygons(
        verts,
        facecolors=facecolor,
        edgecolors=edgecolor,
        alpha=alpha,
        linewidths=_edge_width(len(c)),
    )
    _add(ax, pc, len(c))
    _finish(ax)


def plot_points(
    ax: Axes, points: np.ndarray, *, color: str = "k", markersize: float | None = None
) -> None:
    """Nodes as dots: one Line2D without a line, far cheaper than a scatter per point."""
    xy = _xy(points)
    ms = (
        markersize
        if markersize is not None
        else float(np.clip(60 / np.sqrt(max(len(xy), 1)), 0.3, 4))
    )
    (line,) = ax.plot(xy[:, 0], xy[:, 1], linestyle="none", marker=".", markersize=ms, color=color)
    if len(xy) > RASTERIZE_ABOVE:
        line.set_rasterized(True)
    _finish(ax)


def plot_triangles(ax: Axes, points: np.ndarray, triangles: np.ndarray) -> None:
    """A triangulation (the Delaunay stage)."""
    plot_mesh(ax, points, None, triangles, triangle_color="#f5d9c4")


def picture_format(path: str | os.PathLike[str]) -> str:
    """The format a picture at ``path`` is saved in, by its extension (``"png"``, ``"svg"``,
    ...); ValueError naming the formats that work here if matplotlib cannot save that one."""
    ext = Path(path).suffix.lower().lstrip(".")
    if not ext or not _can_save(ext):
        shown = f"'.{ext}'" if ext else "no extension"
        usable = ", ".join(f".{f}" for f in sorted(Figure().canvas.get_supported_filetypes()) if _can_save(f))
        raise ValueError(f"cannot save a picture with {shown}; use one of {usable}")
    return ext


@functools.cache
def _can_save(fmt: str) -> bool:
    """Whether matplotlib saves ``fmt`` on this machine: it is in matplotlib's list and an empty
    figure saves in it (pgf needs LaTeX, some raster formats a Pillow codec)."""
    fig = Figure(figsize=(0.5, 0.5))
    fig.text(0.5, 0.5, "x")  # text is what pgf sends through LaTeX
    if fmt not in fig.canvas.get_supported_filetypes():
        return False
    try:
        fig.savefig(io.BytesIO(), format=fmt, dpi=10)
    except Exception:  # whatever the backend's helper raises when it is missing
        return False
    return True


STAGES_INCHES = 14.0
"""The longer side of the stages figure."""
STAGES_SHAPE = 0.7
"""Height over width the stages figure is laid out nearest to."""
TITLE_INCHES = 0.45
"""Room for one panel's title."""
TITLE_CHARS_PER_INCH = 8
"""Characters of a title (matplotlib's default 12 pt) that fit in an inch."""


def stage_layout(count: int, aspect: float) -> tuple[int, int, tuple[float, float]]:
    """(columns, rows, figure size in inches) for ``count`` panels of a domain ``aspect`` high
    per unit wide: the grid whose figure is nearest to :data:`STAGES_SHAPE`, with no empty
    row, each panel as wide as the domain needs so no band of it is empty."""
    aspect = float(np.clip(aspect, 0.02, 50.0))
    best = None
    for cols in range(1, count + 1):
        rows = -(-count // cols)
        if rows * cols - count >= cols:
            continue
        shape = rows * aspect / cols
        score = abs(np.log(shape / STAGES_SHAPE))
        if best is None or score < best[0]:
            best = (score, cols, rows)
    assert best is not None
    _, cols, rows = best
    panel_w = min(STAGES_INCHES / cols, (STAGES_INCHES / rows - TITLE_INCHES) / aspect)
    return cols, rows, (panel_w * cols, (panel_w * aspect + TITLE_INCHES) * rows)


def plot_stages(
    path: str | os.PathLike[str],
    stages: Sequence[tuple[str, Callable[[Axes], object]]],
    *,
    ncols: int = 3,
    panel_size: float = 4.0,
    aspect: float | None = None,
    dpi: int = 150,
) -> Figure:
    """The method's stages side by side (Figure 1: direction field, cells, nodes, triangles,
    quad-dominant, all-quad), one panel per (title, draw function), saved in the format the
    extension of ``path`` names (see :func:`picture_format`). Returns the figure (already saved).

    With the domain's ``aspect`` (height / width) the grid and the panels follow it
    (:func:`stage_layout`); without, ``ncols`` square panels of ``panel_size`` inches."""
    p = Path(path)
    picture_format(p)
    if not stages:
        raise ValueError("no stages to draw")
    if aspect is not None:
        cols, rows, figsize = stage_layout(len(stages), aspect)
    else:
        cols = min(ncols, len(stages))
        rows = -(-len(stages) // cols)
        figsize = (panel_size * cols, panel_size * rows)
    fig = Figure(figsize=figsize, layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    # Narrow panels (a tall domain) get their titles on several lines rather than overlapping.
    title_chars = max(12, int(figsize[0] / cols * TITLE_CHARS_PER_INCH))
    for ax, (title, draw) in zip(axes[: len(stages)], stages, strict=True):
        draw(ax)
        ax.set_title(textwrap.fill(title, title_chars))
        ax.set_xticks([])
        ax.set_yticks([])
    for ax in axes[len(stages) :]:
        ax.set_visible(False)
    fig.savefig(p, dpi=dpi)
    return fig
