#!/usr/bin/env python3
"""squarepack's boundary layers next to Gmsh's BoundaryLayer field (issue 18), on one case with
`boundary_layers` (default cases/boundary_layers/airfoil_channel.json), in one table.

Both meshes are measured by the same functions: squarepack's own quality module scores both
(validity, scaled Jacobian, quads below 0.5, as compare_gmsh.py scores a Gmsh mesh), and the
first row along the wall is measured here by `first_row_heights` (for every mesh edge on the
wall loop, the element on it; its height is the mean distance of its off-wall nodes from the
wall edge's line), summarised over all wall edges and without the wall edges within
`NEAR_FAN_COLUMNS` of each fan corner (the trailing edge). The rows are counted along a ray
from the wall into the domain (--ray; default from the leading edge (0, 0) towards -x, the
wall's normal there) by `rows_along_ray`: the elements crossed until one is more than
`ROW_JUMP` times as tall as the one before it, or the layer thickness T is left. Seconds are case -> .msh on disk (squarepack: `mesh()` + `write`;
Gmsh: geometry + generate + write), medians of --repeats runs, the meshers interleaved.

Gmsh gets the geometry of gmsh_cases.py (exact curves through OpenCASCADE), the case's size as
a MathEval background field, and a BoundaryLayer field on the wall loop's curves: Size = the
first height h0, Ratio = r, Quads = 1, a fan (FanPointsList) at every convex corner of the wall
sharper than `FAN_CORNER_DEG` (the trailing edge). Gmsh's BoundaryLayer field has no layer
count for a geometric progression (NbLayers belongs to its beta law): a column gets a node at
every height h0 (1 + r + ... + r^(k-1)) that does not exceed Thickness, so Thickness is set
halfway between the n-th and the (n+1)-th node's heights, which gives n rows. A case that asks
for layers "until isotropic" gives Gmsh as many rows as squarepack made. Gmsh runs single-
threaded, each run in a forked child process (a setting on which Gmsh aborts is reported and the
run goes on).

Gmsh's best layered mesh here is quad-dominant: algorithm 8 (Frontal-Delaunay for quads) with
blossom recombination (Mesh.RecombinationAlgorithm 1) keeps the field's rows as they are (first
row at h0, growth r, n rows) and is valid; the full-quad recombination (2 or 3) splits every
element after recombining, which halves each row (the first row at h0/2, 2n rows) and, on the
airfoil, inverts elements at the leading edge whatever the algorithm (5, 6, 8) and whether the
field's Size is h0 or 2·h0 (the doubled height that would bring the split first row back to
h0). Both are in the table (GMSH_BL_VARIANTS says what was measured), the full-quad runs marked
invalid by the quality module rather than left out. Fans take Gmsh's default element count
(Mesh.BoundaryLayerFanElements, 5 per half turn).

    python benchmarks/compare_gmsh_bl.py                      # the default case, 3 repeats
    python benchmarks/compare_gmsh_bl.py CASE.json --repeats 1 --keep out/   # the .msh files kept
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import sys
import tempfile
import time
from collections import deque
from typing import Sequence

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import gmsh_cases as G  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_CASE = os.path.join(HERE, "..", "cases", "boundary_layers", "airfoil_channel.json")

#: The wall edges left out of the "without the fan" figures: those within this many edges of a
#: fan corner along the wall, on each side (the issue's "within 2 columns" of the trailing edge).
NEAR_FAN_COLUMNS = 2

#: A first-row height within this share of h0 counts as on target (the issue's 10%).
WITHIN = 0.10

#: The row count stops at an element more than this many times as tall as the one before it
#: along the ray: the step from the last layer row to the isotropic mesh (a layer grows by r <= 2
#: per row; the brief's "say, 3x").
ROW_JUMP = 3.0

#: The row count stops where the ray leaves the layer thickness T, with this much slack for
#: rounding (a row's top node is placed at T itself).
THICKNESS_SLACK = 0.02

#: A convex corner of the wall (the body's outline turning by more than this) gets a fan in Gmsh:
#: the airfoil's trailing edge, not the joints of its smooth Bézier pieces.
FAN_CORNER_DEG = 30.0


# ----------------------------------------------------------------------------------------------
# Measuring a layered mesh (the same functions for both meshers)


def mesh_edges(quads: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every edge of the mesh once, as sorted node pairs (k, 2), and how many elements use it."""
    sides = [np.stack([c, np.roll(c, -1, axis=1)], axis=2).reshape(-1, 2)
             for c in (np.asarray(quads, np.int64).reshape(-1, 4), np.asarray(triangles, np.int64).reshape(-1, 3))]
    e = np.sort(np.concatenate(sides), axis=1)
    uniq, count = np.unique(e, axis=0, return_counts=True)
    return uniq, count


def wall_edges(points: np.ndarray, quads: np.ndarray, triangles: np.ndarray,
               loops: dict[str, list[tuple]], loop: str) -> np.ndarray:
    """The mesh's boundary edges (used by one element) on the named loop, as node pairs: those
    whose two nodes are no farther from `loop` than from any other loop of `loops` (name ->
    segments, `gmsh_cases.named_curves`)."""
    edges, count = mesh_edges(quads, triangles)
    bnd = edges[count == 1]
    nodes = np.unique(bnd)
    dist = {name: G._distance_to(segs, points[nodes]) for name, segs in loops.items()}
    others = [d for name, d in dist.items() if name != loop]
    nearest = np.all([dist[loop] <= d for d in others], axis=0) if others else np.ones(len(nodes), bool)
    on = np.zeros(len(points), bool)
    on[nodes[nearest]] = True
    return bnd[on[bnd[:, 0]] & on[bnd[:, 1]]]


def first_row_heights(points: np.ndarray, quads: np.ndarray, triangles: np.ndarray,
                      walls: np.ndarray) -> np.ndarray:
    """The height of the element on each wall edge (a, b): the mean distance of its nodes other
    than a and b (two for a quad, one for a triangle) from the line through a and b. NaN for a
    wall edge no element uses."""
    points = np.asarray(points, float)
    owner: dict[tuple[int, int], np.ndarray] = {}
    for cells in (np.asarray(quads, np.int64).reshape(-1, 4), np.asarray(triangles, np.int64).reshape(-1, 3)):
        for i in range(cells.shape[1]):
            a, b = cells[:, i], cells[:, (i + 1) % cells.shape[1]]
            for row, (u, v) in enumerate(zip(np.minimum(a, b), np.maximum(a, b))):
                owner.setdefault((int(u), int(v)), cells[row])
    out = np.full(len(walls), np.nan)
    for k, (a, b) in enumerate(np.asarray(walls, np.int64)):
        cell = owner.get((int(min(a, b)), int(max(a, b))))
        if cell is None:
            continue
        pa, pb = points[a], points[b]
        t = pb - pa
        t = t / np.hypot(*t)
        off = [n for n in cell if n != a and n != b]
        d = points[off] - pa
        out[k] = float(np.mean(np.abs(d[:, 0] * t[1] - d[:, 1] * t[0])))
    return out


def near_points(walls: np.ndarray, points: np.ndarray, corners: Sequence[Sequence[float]],
                columns: int = NEAR_FAN_COLUMNS) -> np.ndarray:
    """A mask of the wall edges within `columns` edges (along the wall) of the wall node
    nearest each of `corners`: the edges at the corner node are 1 edge away, their neighbours
    2, and so on."""
    walls = np.asarray(walls, np.int64)
    mask = np.zeros(len(walls), bool)
    if len(walls) == 0:
        return mask
    nodes = np.unique(walls)
    around: dict[int, list[int]] = {int(n): [] for n in nodes}
    for k, (a, b) in enumerate(walls):
        around[int(a)].append(k)
        around[int(b)].append(k)
    for c in corners:
        start = int(nodes[np.argmin(np.hypot(*(points[nodes] - np.asarray(c, float)).T))])
        hops = {start: 0}
        todo = deque([start])
        while todo:
            n = todo.popleft()
            for k in around[n]:
                m = int(walls[k, 0] if walls[k, 1] == n else walls[k, 1])
                if hops[n] + 1 <= columns:
                    mask[k] = True
                if m not in hops and hops[n] + 1 < columns:
                    hops[m] = hops[n] + 1
                    todo.append(m)
    return mask


def height_summary(h: np.ndarray, h0: float) -> dict:
    """Mean, min, max of the first-row heights, max |h/h0 - 1| and the share within WITHIN of
    h0 (NaN heights, of wall edges without an element, left out)."""
    h = np.asarray(h, float)
    h = h[np.isfinite(h)]
    if len(h) == 0:
        return {"edges": 0, "mean": None, "min": None, "max": None, "error_max": None, "within": None}
    err = np.abs(h / h0 - 1.0)
    return {"edges": int(len(h)), "mean": float(h.mean()), "min": float(h.min()), "max": float(h.max()),
            "error_max": float(err.max()), "within": float(np.mean(err <= WITHIN))}


def ray_crossings(points: np.ndarray, quads: np.ndarray, triangles: np.ndarray,
                  origin: Sequence[float], direction: Sequence[float], reach: float) -> np.ndarray:
    """The distances from `origin` along the ray `direction` (to `reach`) at which it crosses
    a mesh edge or passes through a mesh node, sorted, the origin itself (0) first, crossings
    closer than 10⁻⁹·reach merged."""
    points = np.asarray(points, float)
    o = np.asarray(origin, float)
    d = np.asarray(direction, float)
    d = d / np.hypot(*d)
    n = np.array([-d[1], d[0]])
    edges, _ = mesh_edges(quads, triangles)
    p, q = points[edges[:, 0]], points[edges[:, 1]]
    sp, sq = (p - o) @ n, (q - o) @ n  # signed distances from the ray's line
    tol = 1e-9 * reach
    ts = []
    # an edge along the ray crosses it nowhere inside: its nodes on the ray are counted below
    cross = (sp * sq < 0) & (np.abs(sp) > tol) & (np.abs(sq) > tol)
    w = sp[cross] / (sp[cross] - sq[cross])
    hit = p[cross] + w[:, None] * (q[cross] - p[cross])
    ts.append((hit - o) @ d)
    on = np.abs((points - o) @ n) <= tol
    ts.append((points[on] - o) @ d)
    t = np.concatenate(ts)
    t = np.sort(t[(t >= -tol) & (t <= reach)])
    merged = [0.0]
    for x in t:
        if x - merged[-1] > tol:
            merged.append(float(x))
    return np.asarray(merged)


def rows_along_ray(points: np.ndarray, quads: np.ndarray, triangles: np.ndarray,
                   origin: Sequence[float], direction: Sequence[float], thickness: float) -> dict:
    """The layer rows along the ray from the wall node `origin` in `direction` (into the
    domain): the heights of the elements it crosses, counted until one is more than ROW_JUMP
    times as tall as the one before or the ray leaves the thickness (with THICKNESS_SLACK);
    rows, their heights and the mean growth between successive rows."""
    t = ray_crossings(points, quads, triangles, origin, direction, 3.0 * thickness)
    steps = np.diff(t)
    rows: list[float] = []
    for k, h in enumerate(steps):
        if t[k + 1] > thickness * (1.0 + THICKNESS_SLACK):
            break
        if rows and h > ROW_JUMP * rows[-1]:
            break
        rows.append(float(h))
    g = [b / a for a, b in zip(rows[:-1], rows[1:])]
    return {"rows": len(rows), "heights": rows, "reached": float(sum(rows)),
            "growth_mean": float(np.mean(g)) if g else None,
            "growth_min": float(np.min(g)) if g else None, "growth_max": float(np.max(g)) if g else None}


def loop_corners(doc: dict, loop: str) -> list[tuple[tuple[float, float], float]]:
    """The corners of a loop of a one-face case ("outer" or "hole_N"): (point, the domain's
    interior angle there in degrees), the loop oriented with the domain on its left, at every
    joint where it turns by more than 0.01° (as `gmsh_cases.corners`)."""
    (_, loops), = G.region_loops(doc)
    k = 0 if loop == "outer" else int(loop.split("_")[1])
    segs = loops[k]
    out = []
    for a, b in zip(segs, segs[1:] + segs[:1]):
        if a[0] == "circle":
            continue
        _, t_in = G._tangents(a)
        t_out, _ = G._tangents(b)
        turn = math.degrees(math.atan2(t_in[0] * t_out[1] - t_in[1] * t_out[0], float(t_in @ t_out)))
        if abs(turn) > 0.01:
            out.append(((float(b[1][0]), float(b[1][1])), 180.0 - turn))
    return out


def fan_corners(doc: dict, loop: str) -> list[tuple[float, float]]:
    """The wall's convex corners (the domain's angle there over 180° + FAN_CORNER_DEG): where
    a layer needs a fan (an airfoil's trailing edge)."""
    return [p for p, a in loop_corners(doc, loop) if a > 180.0 + FAN_CORNER_DEG]


def layer_thickness(h0: float, r: float, n: int) -> float:
    """T = h0 (1 + r + ... + r^(n-1)), the top of n rows."""
    return h0 * n if r == 1.0 else h0 * (r ** n - 1.0) / (r - 1.0)


def rows_for(h0: float, r: float, thickness: float) -> int:
    """The whole number of rows of first height h0 and growth r whose top is nearest to
    `thickness` (at least 1)."""
    if r == 1.0:
        return max(1, round(thickness / h0))
    return max(1, round(math.log(1.0 + thickness * (r - 1.0) / h0) / math.log(r)))


# ----------------------------------------------------------------------------------------------
# Gmsh with a BoundaryLayer field

#: The Gmsh variants, label -> (Mesh.Algorithm, Mesh.RecombinationAlgorithm, factor on the
#: first height given to the BoundaryLayer field), Gmsh's best first. RecombinationAlgorithm 1
#: (blossom) is quad-dominant: the layer stays as the field built it (quads, Quads = 1) and the
#: rest is quads and a few triangles. RecombinationAlgorithm 3 (blossom full-quad) recombines
#: and then splits every element (quads in 4, triangles in 3), so each layer row becomes two of
#: half its height; "Size 2·h0" gives the field the doubled first height so that the final
#: first row is h0 again. Measured on airfoil_channel (h0 = 0.001, r = 1.2, 15 rows), Gmsh
#: 4.15.2: both quad-dominant variants are valid with the first row at h0 (within 0.02%) and
#: 15 rows growing by 1.2; algorithm 8 has the fewest quads below 0.5 (3; algorithm 5: 4,
#: 6: 6, 1: 7; 5 leaves the fewest triangles, 62 to 8's 94). Every full-quad variant
#: (recombination 2 or 3, algorithms 5, 6 and 8, Size h0 or 2·h0) is invalid: the split
#: inverts elements at the leading edge (scaled Jacobian -0.98) and leaves triangles in the
#: layer, and Size h0 halves the rows (first row 0.47·h0).
GMSH_BL_VARIANTS = {
    "Gmsh 8 quad-dominant": (8, 1, 1.0),
    "Gmsh 5 quad-dominant": (5, 1, 1.0),
    "Gmsh 8 full-quad, Size h0": (8, 3, 1.0),
    "Gmsh 8 full-quad, Size 2·h0": (8, 3, 2.0),
}


def wall_curve_tags(gmsh, doc: dict, surf: int, loop: str) -> list[int]:
    """The model curves of the surface's boundary that lie on the named loop: each curve goes to
    the loop nearest to its parametric midpoint."""
    curves = [abs(c) for _, c in gmsh.model.getBoundary([(2, surf)], combined=False, oriented=False)]
    mids = []
    for c in curves:
        lo, hi = gmsh.model.getParametrizationBounds(1, c)
        mids.append(gmsh.model.getValue(1, c, [0.5 * (lo[0] + hi[0])])[:2])
    mids = np.asarray(mids, float)
    dist = {name: G._distance_to(segs, mids) for name, segs in G.named_curves(doc).items()}
    mine = np.all([dist[loop] <= d for d in dist.values()], axis=0)
    return [c for c, m in zip(curves, mine) if m]


def point_tag_at(gmsh, xy: Sequence[float]) -> int:
    """The model point nearest to xy."""
    best, tag = math.inf, -1
    for _, t in gmsh.model.getEntities(0):
        x, y, _ = gmsh.model.getValue(0, t, [])
        d = math.hypot(x - xy[0], y - xy[1])
        if d < best:
            best, tag = d, t
    return tag


def gmsh_bl_mesh(gmsh, doc: dict, layer: dict, rows: int, variant: str, path: str) -> dict:
    """Mesh the case with Gmsh and a BoundaryLayer field for `layer` (the case's entry: loop,
    first, growth), `rows` rows of the case's first height, with the settings of
    GMSH_BL_VARIANTS[variant], and write it to `path` (.msh). Returns the mesh (`read_mesh`),
    seconds (geometry + generate + write), and the field's Size, Thickness and the rows it makes
    (field_size, field_thickness, field_rows)."""
    alg, recombination, factor = GMSH_BL_VARIANTS[variant]
    h0, r = float(layer["first"]), float(layer.get("growth", 1.0))
    target = layer_thickness(h0, r, rows)
    size = factor * h0
    n = rows if factor == 1.0 else rows_for(size, r, target)
    # halfway between the n-th and the (n+1)-th node: exactly n nodes per column, whatever the
    # rounding of Gmsh's running sum
    thickness = layer_thickness(size, r, n) + 0.5 * size * r ** n
    t0 = time.perf_counter()
    gmsh.clear()
    gmsh.model.add(doc.get("name", "case"))
    gmsh.option.setNumber("General.NumThreads", 1)
    gmsh.option.setNumber("Mesh.MaxNumThreads2D", 1)
    model = G.build_model(gmsh, doc)
    (surf,) = model.regions["domain"]
    t1 = time.perf_counter()  # the benchmark's own look-up of the wall's curves is not timed
    walls = wall_curve_tags(gmsh, doc, surf, layer["loop"])
    fans = [point_tag_at(gmsh, p) for p in fan_corners(doc, layer["loop"])]
    t0 += time.perf_counter() - t1
    field = gmsh.model.mesh.field
    background = field.add("MathEval")
    field.setString(background, "F", G.size_expr(doc, 1.0))
    field.setAsBackgroundMesh(background)
    bl = field.add("BoundaryLayer")
    field.setNumbers(bl, "CurvesList", walls)
    field.setNumber(bl, "Size", size)
    field.setNumber(bl, "Ratio", r)
    field.setNumber(bl, "Thickness", thickness)
    field.setNumber(bl, "Quads", 1)
    if fans:
        field.setNumbers(bl, "FanPointsList", fans)
    field.setAsBoundaryLayer(bl)
    for o in ("Mesh.MeshSizeFromPoints", "Mesh.MeshSizeFromCurvature", "Mesh.MeshSizeExtendFromBoundary"):
        gmsh.option.setNumber(o, 0)
    gmsh.option.setNumber("Mesh.Algorithm", alg)
    gmsh.option.setNumber("Mesh.RecombineAll", 1)
    gmsh.option.setNumber("Mesh.RecombinationAlgorithm", recombination)
    gmsh.model.mesh.generate(2)
    gmsh.write(path)
    seconds = time.perf_counter() - t0
    out = G.read_mesh(gmsh, model)
    out.update(seconds=seconds, field_size=size, field_thickness=thickness, field_rows=n)
    return out


def _gmsh_bl_child(doc: dict, layer: dict, rows: int, variant: str, path: str) -> dict:
    return gmsh_bl_mesh(G.gmsh_session(threads=1), doc, layer, rows, variant, path)


# ----------------------------------------------------------------------------------------------
# The table


def measure(doc: dict, prepared, layer: dict, thickness: float, ray: tuple, points, quads, triangles) -> dict:
    """Everything the table shows of one mesh: squarepack's quality report of it, its worst
    quad (`gmsh_cases.worst_element`), the first row along the wall (all wall edges, and
    without those near a fan) and the rows along the ray."""
    points = np.asarray(points, float)
    quads = np.asarray(quads, np.int64).reshape(-1, 4)
    triangles = np.asarray(triangles, np.int64).reshape(-1, 3)
    h0 = float(layer["first"])
    walls = wall_edges(points, quads, triangles, G.named_curves(doc), layer["loop"])
    h = first_row_heights(points, quads, triangles, walls)
    near = near_points(walls, points, fan_corners(doc, layer["loop"]))
    return {
        "report": G.score(prepared, points, quads, triangles),
        "worst": G.worst_element(doc, points, quads),
        "first_all": height_summary(h, h0),
        "first_away": height_summary(h[~near], h0),
        "ray": rows_along_ray(points, quads, triangles, ray[0], ray[1], thickness),
    }


def _f(v, n: int) -> str:
    return "-" if v is None else f"{v:.{n}f}"


def _h(s: dict, key: str, h0: float) -> str:
    """A first-row figure in units of h0."""
    return "-" if s[key] is None else f"{s[key] / h0:.3f}·h0"


def table_rows(h0: float) -> list:
    """The table's rows: label, function of a column's measures."""
    rows = [
        ("elements (quads + triangles)", lambda m: f"{m['report']['quads']} + {m['report']['triangles']}"),
        ("valid (squarepack's quality module)", lambda m: "yes" if m["report"]["valid"] else "NO"),
        ("scaled Jacobian min", lambda m: _f(m["report"]["scaled_jacobian_min"], 3)),
        ("  the worst quad (centroid, corner)", lambda m: G.where_text(m["worst"])),
        ("quads below 0.5", lambda m: str(m["worst"]["below_half"])),
        ("aspect ratio max / mean (quads)", lambda m: f"{_f(m['report'].get('aspect_ratio_max'), 1)} / "
                                                     f"{_f(m['report'].get('aspect_ratio_mean'), 2)}"),
    ]
    for key, what in (("first_all", "all wall edges"), ("first_away", f"without {NEAR_FAN_COLUMNS} columns at the fan")):
        rows += [
            (f"first row, {what}: wall edges", lambda m, k=key: str(m[k]["edges"])),
            (f"  mean / min / max", lambda m, k=key: " / ".join(_h(m[k], q, h0) for q in ("mean", "min", "max"))),
            (f"  max abs(h/h0 - 1)", lambda m, k=key: _f(m[k]["error_max"], 3)),
            (f"  share within {WITHIN:.0%} of h0", lambda m, k=key: _f(m[k]["within"], 3)),
        ]
    rows += [
        ("rows at the leading edge (thickness reached)",
         lambda m: f"{m['ray']['rows']} ({m['ray']['reached'] / m['thickness']:.2f}·T)"),
        ("  growth mean (min / max)",
         lambda m: "-" if m["ray"]["growth_mean"] is None else
         f"{m['ray']['growth_mean']:.3f} ({m['ray']['growth_min']:.2f} / {m['ray']['growth_max']:.2f})"),
        ("seconds, case -> .msh (median)", lambda m: f"{m['seconds']:.3f}"),
    ]
    return rows


def print_table(columns: list[tuple[str, dict]], h0: float, out=sys.stdout) -> None:
    rows = table_rows(h0)
    labels = [c[0] for c in columns]
    cells = [[fn(m) for _, m in columns] for _, fn in rows]
    w0 = max(len(r[0]) for r in rows)
    widths = [max(len(labels[j]), *(len(row[j]) for row in cells)) for j in range(len(columns))]
    print("| " + "measure".ljust(w0) + " | " + " | ".join(l.rjust(w) for l, w in zip(labels, widths)) + " |", file=out)
    print("|" + "-" * (w0 + 2) + "|" + "|".join("-" * (w + 1) + ":" for w in widths) + "|", file=out)
    for (label, _), row in zip(rows, cells):
        print("| " + label.ljust(w0) + " | " + " | ".join(c.rjust(w) for c, w in zip(row, widths)) + " |", file=out)




def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("case", nargs="?", default=os.path.normpath(DEFAULT_CASE),
                   help="a one-face case with boundary_layers (default: %(default)s)")
    p.add_argument("--layer", type=int, default=0, help="which entry of boundary_layers (default 0)")
    p.add_argument("--repeats", type=int, default=3, help="runs per mesher; seconds are medians (default 3)")
    p.add_argument("--seed", type=int, default=0, help="squarepack seed (default 0)")
    p.add_argument("--ray", type=float, nargs=4, metavar=("X", "Y", "DX", "DY"), default=[0.0, 0.0, -1.0, 0.0],
                   help="the wall point and the direction into the domain along which rows are counted"
                        " (default: the leading edge (0, 0), towards -x)")
    p.add_argument("--variants", nargs="*", default=list(GMSH_BL_VARIANTS),
                   help="the Gmsh variants to run (default: all of GMSH_BL_VARIANTS)")
    p.add_argument("--no-squarepack", action="store_true",
                   help="Gmsh alone (the case must then give an integer number of layers)")
    p.add_argument("--keep", metavar="DIR", help="leave the last .msh of each mesher in DIR"
                   " (squarepack.msh, gmsh-K.msh for the K-th variant)")
    p.add_argument("--json", metavar="FILE", help="write every measure as JSON")
    args = p.parse_args(argv)

    doc = G.load_doc(args.case)
    if doc.get("format") == "squarepack-case/2" or not doc.get("boundary_layers"):
        print(f"{args.case}: not a one-face case with boundary_layers", file=sys.stderr)
        return 2
    layer = doc["boundary_layers"][args.layer]
    h0, r = float(layer["first"]), float(layer.get("growth", 1.0))
    rows = layer.get("layers")
    rows = rows if isinstance(rows, int) else None
    if rows is None and args.no_squarepack:
        print("layers 'until isotropic' takes squarepack's row count: run it too", file=sys.stderr)
        return 2
    gmsh = G.warm_session()
    if gmsh is None:
        return 2
    import squarepack  # scores both meshes, whether or not it meshes
    ray = ((args.ray[0], args.ray[1]), (args.ray[2], args.ray[3]))
    workdir = args.keep or tempfile.mkdtemp(prefix="compare_gmsh_bl_")
    os.makedirs(workdir, exist_ok=True)

    times: dict[str, list[float]] = {}
    quality: list[float] = []  # squarepack's own quality stage, part of its seconds
    last: dict[str, tuple] = {}
    failed: dict[str, str] = {}
    extra: dict[str, dict] = {}
    for _ in range(args.repeats):
        if not args.no_squarepack:
            path = os.path.join(workdir, "squarepack.msh")
            t = time.perf_counter()
            res = squarepack.mesh(squarepack.load_case(args.case), seed=args.seed, check=False)
            res.write(path)
            times.setdefault("squarepack", []).append(time.perf_counter() - t)
            quality.append(dict(res.timings).get("quality", 0.0))
            last["squarepack"] = (res.points, res.quads, res.triangles)
            layers_report = res.report.get("boundary_layers") or []
            extra["squarepack"] = {"report_layers": layers_report, "timings": dict(res.timings)}
            if rows is None:
                rows = int(next(b["rows"] for b in layers_report if b["loop"] == layer["loop"]))
        for k, variant in enumerate(args.variants):
            if variant in failed:
                continue
            path = os.path.join(workdir, f"gmsh-{k}.msh")
            try:
                out = G.isolated(_gmsh_bl_child, doc, layer, rows, variant, path)
            except Exception as e:  # Gmsh failing on a setting is a result, not a crash
                failed[variant] = str(e)
                continue
            times.setdefault(variant, []).append(out["seconds"])
            last[variant] = (out["points"], out["quads"], out["triangles"])
            extra[variant] = {k: out[k] for k in ("field_size", "field_thickness", "field_rows")}
        sys.stdout.flush()

    thickness = layer_thickness(h0, r, rows)
    prepared = squarepack.prepare(squarepack.load_case(args.case))
    columns = []
    for label in [lab for lab in ["squarepack", *args.variants] if lab in last]:
        m = measure(doc, prepared, layer, thickness, ray, *last[label])
        m.update(seconds=G.median(times[label]), thickness=thickness, **extra.get(label, {}))
        columns.append((label, m))

    print(f"# squarepack {squarepack.__version__} vs Gmsh {gmsh.__version__}, "
          f"{os.path.basename(args.case)}: loop {layer['loop']}, h0 = {h0:g}, r = {r:g}, "
          f"{rows} rows, T = {thickness:.5g}")
    print(f"# machine: {G.machine_description()}")
    print(f"# seconds: case -> .msh on disk, medians of {args.repeats} runs, interleaved; Gmsh single-threaded,"
          " each run in a forked child"
          + (f"; squarepack's include its quality report ({G.median(quality):.3f} s)" if quality else ""))
    for label, m in columns:
        if "field_rows" in m:
            print(f"# {label}: BoundaryLayer Size = {m['field_size']:g}, Ratio = {r:g},"
                  f" Thickness = {m['field_thickness']:.6g}"
                  f" ({m['field_rows']} rows before any split)")
    print()
    print_table(columns, h0)
    for label, m in columns:
        for b in m.get("report_layers", []):
            if b.get("loop") == layer["loop"]:
                keys = ("rows", "columns", "elements", "fan_elements", "first_height_error_max",
                        "first_height_within_10pct", "growth_mean", "aspect_ratio_max")
                print(f"\n{label}'s own report of the layer: "
                      + ", ".join(f"{k} {b[k]:.4g}" if isinstance(b.get(k), float) else f"{k} {b.get(k)}" for k in keys))
    for label, why in failed.items():
        print(f"\n{label} failed: {why}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({label: m for label, m in columns} | {"failed": failed}, f, indent=1, default=str)
    if not args.keep:
        shutil.rmtree(workdir, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
