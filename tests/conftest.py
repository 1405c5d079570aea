"""Shared helpers for the Python tests.

`check_mesh` is the one invariant checker every test uses on a mesh (like delaunator's
`validate`): it recomputes everything from the arrays, independently of the core's own
quality report. `reference_geometry` reads a case's loops from its JSON with a small
independent reader (polygons, circles and SVG path data sampled finely) so that boundary
distances and exact areas do not come from the code under test.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
#: The benchmark cases, in the repository (their format: docs/case-format.md).
CASES = REPO / "cases"


def case_paths() -> list[Path]:
    """Every benchmark case; the directory holding none is a failure, never a skip."""
    paths = sorted(CASES.glob("*.json"))
    assert paths, f"no benchmark cases in {CASES}"
    return paths


def case_params() -> list:
    """pytest parameters, one per benchmark case."""
    return [pytest.param(p, id=p.stem) for p in case_paths()]


def case_file(name: str) -> Path:
    """The benchmark case `name` (cases/NAME.json), which must exist."""
    path = CASES / f"{name}.json"
    assert path.is_file(), f"missing benchmark case {path}"
    return path


# ---------------------------------------------------------------------------------------------
# Exact areas, written out by hand from each case's description.

EXACT_AREAS = {
    "square_aligned": 1.0,
    "square_rot30": 1.0,
    "graded_square": 1.0,
    "vortex": 4.0,
    "partial_directions": 2.0,
    "plate_hole": 2.0 - math.pi * 0.25**2,
    "annulus": math.pi * (1.0 - 0.4**2),
    # L of 2×2 minus the 1.4×1.4 notch, plus the fillet (a 0.3 square less a quarter disc of
    # radius 0.3 centred at (0.9, 0.9)), minus two bolt holes of radius 0.12.
    "lbracket": 4.0 - 1.96 + (0.09 - math.pi * 0.09 / 4.0) - 2.0 * math.pi * 0.12**2,
    # airfoil_channel: 8 minus the NACA outline's area, from the fine sampling below.
}


# ---------------------------------------------------------------------------------------------
# An independent loop reader: every loop becomes a fine polyline plus, where the loop is a
# circle, its exact centre and radius.


def _arc_points(p0, rx, ry, phi_deg, large, sweep, p1, n):
    """SVG elliptical arc (endpoint parametrisation, SVG 1.1 F.6.5) sampled at n points."""
    x1, y1 = p0
    x2, y2 = p1
    if rx == 0 or ry == 0 or (x1 == x2 and y1 == y2):
        return np.linspace(p0, p1, n)
    rx, ry = abs(rx), abs(ry)
    phi = math.radians(phi_deg)
    c, s = math.cos(phi), math.sin(phi)
    dx, dy = (x1 - x2) / 2, (y1 - y2) / 2
    xp, yp = c * dx + s * dy, -s * dx + c * dy
    lam = xp**2 / rx**2 + yp**2 / ry**2
    if lam > 1:
        rx, ry = rx * math.sqrt(lam), ry * math.sqrt(lam)
    num = rx**2 * ry**2 - rx**2 * yp**2 - ry**2 * xp**2
    den = rx**2 * yp**2 + ry**2 * xp**2
    coef = math.sqrt(max(0.0, num / den)) * (-1 if large == sweep else 1)
    cxp, cyp = coef * rx * yp / ry, -coef * ry * xp / rx
    cx = c * cxp - s * cyp + (x1 + x2) / 2
    cy = s * cxp + c * cyp + (y1 + y2) / 2

    def ang(ux, uy, vx, vy):
        return math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)

    t1 = ang(1, 0, (xp - cxp) / rx, (yp - cyp) / ry)
    dt = ang((xp - cxp) / rx, (yp - cyp) / ry, (-xp - cxp) / rx, (-yp - cyp) / ry)
    if not sweep and dt > 0:
        dt -= 2 * math.pi
    elif sweep and dt < 0:
        dt += 2 * math.pi
    t = t1 + dt * np.linspace(0, 1, n)
    ex, ey = rx * np.cos(t), ry * np.sin(t)
    return np.column_stack([c * ex - s * ey + cx, s * ex + c * ey + cy])


def svg_polyline(d: str, n: int = 400) -> tuple[np.ndarray, float]:
    """Sample one closed SVG subpath (M L H V C S Q T A Z, absolute or relative), y up.

    Returns the polyline and the longest step between samples of a curved segment."""
    tokens = re.findall(r"[MmLlHhVvCcSsQqTtAaZz]|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", d)
    pts: list[np.ndarray] = []
    curve_step = 0.0
    cur = np.zeros(2)
    start = np.zeros(2)
    last_ctrl = None
    cmd = None
    i = 0

    def num():
        nonlocal i
        v = float(tokens[i])
        i += 1
        return v

    def add(seg, curved=True):
        nonlocal curve_step
        if curved:
            curve_step = max(curve_step, float(np.hypot(*np.diff(seg, axis=0).T).max()))
        pts.extend(seg[1:] if pts else seg)

    t = np.linspace(0, 1, n)[:, None]
    while i < len(tokens):
        if tokens[i].isalpha():
            cmd = tokens[i]
            i += 1
            if cmd in "Zz":
                cur = start.copy()
                continue
        rel = cmd.islower()
        base = cur if rel else np.zeros(2)
        C = cmd.upper()
        ctrl = None
        if C == "M":
            cur = base + [num(), num()]
            start = cur.copy()
            pts.append(cur.copy())
            cmd = "l" if rel else "L"
        elif C in "LHV":
            if C == "L":
                nxt = base + [num(), num()]
            elif C == "H":
                nxt = np.array([(cur[0] if rel else 0) + num(), cur[1]])
            else:
                nxt = np.array([cur[0], (cur[1] if rel else 0) + num()])
            add(np.array([cur, nxt]), curved=False)
            cur = nxt
        elif C in "CS":
            if C == "C":
                c1 = base + [num(), num()]
            else:
                c1 = 2 * cur - last_ctrl if last_ctrl is not None else cur.copy()
            c2 = base + [num(), num()]
            p = base + [num(), num()]
            add((1 - t) ** 3 * cur + 3 * (1 - t) ** 2 * t * c1 + 3 * (1 - t) * t**2 * c2 + t**3 * p)
            cur, ctrl = p, c2
        elif C in "QT":
            if C == "Q":
                c1 = base + [num(), num()]
            else:
                c1 = 2 * cur - last_ctrl if last_ctrl is not None else cur.copy()
            p = base + [num(), num()]
            add((1 - t) ** 2 * cur + 2 * (1 - t) * t * c1 + t**2 * p)
            cur, ctrl = p, c1
        elif C == "A":
            rx, ry, phi, large, sweep = num(), num(), num(), num(), num()
            p = base + [num(), num()]
            add(_arc_points(cur, rx, ry, phi, bool(large), bool(sweep), p, n))
            cur = p
        else:  # pragma: no cover - the reader only needs the vocabulary above
            raise ValueError(f"unknown SVG command {cmd}")
        last_ctrl = ctrl if C in "CSQT" else None
    poly = np.array(pts)
    if np.allclose(poly[0], poly[-1]):
        poly = poly[:-1]
    return poly, curve_step


@dataclass
class RefLoop:
    polyline: np.ndarray  # (n, 2), closed implicitly
    circle: Optional[tuple[float, float, float]] = None  # (cx, cy, r) when exactly a circle
    exact: bool = False  # the polyline *is* the loop (a polygon)
    sag: float = 0.0  # how far the sampled polyline may be from the true curve

    def distance(self, p: np.ndarray) -> np.ndarray:
        if self.circle is not None:
            cx, cy, r = self.circle
            return np.abs(np.hypot(p[:, 0] - cx, p[:, 1] - cy) - r)
        return segments_distance(p, self.polyline)


def segments_distance(p: np.ndarray, poly: np.ndarray, chunk: int = 256) -> np.ndarray:
    """Distance of each point to the closed polyline `poly` (vectorised, chunked)."""
    a = poly
    b = np.roll(poly, -1, axis=0)
    ab = b - a
    ab2 = np.maximum((ab**2).sum(1), 1e-300)
    out = np.empty(len(p))
    for k in range(0, len(p), chunk):
        q = p[k : k + chunk, None, :]
        t = np.clip(((q - a) * ab).sum(2) / ab2, 0.0, 1.0)
        d = np.hypot(*np.moveaxis(q - (a + t[..., None] * ab), 2, 0))
        out[k : k + chunk] = d.min(1)
    return out


def shoelace(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def ref_loop(spec: dict, n: int = 400) -> RefLoop:
    if "polygon" in spec:
        return RefLoop(np.asarray(spec["polygon"], float), exact=True)
    if "circle" in spec:
        (cx, cy), r = spec["circle"]["center"], spec["circle"]["radius"]
        t = np.linspace(0, 2 * np.pi, 20 * n, endpoint=False)
        return RefLoop(np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)]), circle=(cx, cy, r))
    if "svg" in spec:
        poly, step = svg_polyline(spec["svg"], n)
        return RefLoop(poly, sag=step**2)  # generous bound on the chord's distance to the curve
    raise ValueError(f"reference reader: unknown loop {spec}")


@dataclass
class RefGeometry:
    loops: list[RefLoop]
    area: float
    holes: int
    diameter: float
    name: str = ""
    exact_area: Optional[float] = None  # from EXACT_AREAS, when written out by hand
    extra: dict = field(default_factory=dict)

    def distance(self, p: np.ndarray) -> np.ndarray:
        p = np.asarray(p, float)[:, :2]
        return np.min([lp.distance(p) for lp in self.loops], axis=0)

    @property
    def sag(self) -> float:
        return max(lp.sag for lp in self.loops)


def _curve_points(spec: dict, reverse: bool, n: int) -> tuple[np.ndarray, float]:
    """A named curve of format 2 sampled as written (or backwards), and its sag bound."""
    if "polyline" in spec:
        pts, sag = np.asarray(spec["polyline"], float), 0.0
    elif "circle" in spec:
        loop = ref_loop(spec, n)
        pts, sag = np.vstack([loop.polyline, loop.polyline[:1]]), 0.0
        (cx, cy), r = spec["circle"]["center"], spec["circle"]["radius"]
        sag = r * (1 - math.cos(math.pi / len(loop.polyline)))
    else:
        pts, step = svg_polyline(spec["svg"], n)
        sag = step**2
    return (pts[::-1] if reverse else pts), sag


def _regions_geometry(doc: dict, n: int = 400) -> tuple[list[RefLoop], float]:
    """The loops of the union of a format-2 document's regions (shapely's union of the
    regions' sampled polygons) and the exact sum of the regions' sampled areas."""
    from shapely.geometry import Polygon
    from shapely.ops import unary_union

    sag = 0.0

    def ring(names: list[str]) -> np.ndarray:
        nonlocal sag
        parts = []
        for name in names:
            pts, s = _curve_points(doc["curves"][name.lstrip("-")], name.startswith("-"), n)
            sag = max(sag, s)
            parts.append(pts[:-1] if len(names) > 1 or np.allclose(pts[0], pts[-1]) else pts)
        return np.vstack(parts)

    polygons = [Polygon(ring(r["outer"]), [ring(h) for h in r.get("holes", [])]) for r in doc["regions"]]
    # Shared curves sampled from both sides can leave slivers between the regions' polygons:
    # close them (far below any mesh size).
    eps = 1e-7 * max(max(p.bounds[2] - p.bounds[0], p.bounds[3] - p.bounds[1]) for p in polygons)
    union = unary_union(polygons).buffer(eps, join_style="mitre").buffer(-eps, join_style="mitre")
    rings = [union.exterior, *union.interiors]
    loops = [RefLoop(np.asarray(r.coords)[:-1], sag=sag) for r in rings]
    return loops, float(sum(p.area for p in polygons))


def reference_geometry(doc: dict) -> RefGeometry:
    """Independent geometry of a case document (the parsed JSON)."""
    if doc.get("format") == "squarepack-case/2":
        loops, area = _regions_geometry(doc)
        allp = np.vstack([lp.polyline for lp in loops])
        diameter = float(np.hypot(*(allp.max(0) - allp.min(0))))
        name = doc.get("name", "")
        return RefGeometry(loops, area, len(loops) - 1, diameter, name, EXACT_AREAS.get(name))
    dom = doc["domain"]
    loops = [ref_loop(dom["outer"])] + [ref_loop(h) for h in dom.get("holes", [])]
    areas = [abs(shoelace(lp.polyline)) if lp.circle is None else math.pi * lp.circle[2] ** 2 for lp in loops]
    area = areas[0] - sum(areas[1:])
    allp = np.vstack([lp.polyline for lp in loops])
    diameter = float(np.hypot(*(allp.max(0) - allp.min(0))))
    name = doc.get("name", "")
    return RefGeometry(loops, area, len(loops) - 1, diameter, name, EXACT_AREAS.get(name))


def reference_for(path: Path) -> RefGeometry:
    return reference_geometry(json.loads(Path(path).read_text()))


# ---------------------------------------------------------------------------------------------
# The invariant checker.


@dataclass
class MeshSummary:
    nodes: int
    quads: int
    triangles: int
    area: float
    boundary_loops: int
    boundary_nodes: np.ndarray  # indices
    max_boundary_distance: Optional[float]


def check_mesh(
    points: np.ndarray,
    quads: np.ndarray,
    triangles: np.ndarray = np.zeros((0, 3), np.int64),
    *,
    geometry: Optional[RefGeometry] = None,
    distance: Optional[Callable[[np.ndarray], np.ndarray]] = None,
    area: Optional[float] = None,
    holes: Optional[int] = None,
    all_quad: bool = False,
    area_rtol: float = 1e-3,
    boundary_atol: Optional[float] = None,
) -> MeshSummary:
    """Assert that a mesh is valid; return what was measured.

    Always: finite points, indices in range, every element counter-clockwise with positive
    area (quads strictly convex), no degenerate element (repeated node or near-zero area),
    conforming (each directed edge once; an undirected edge used by one element — the
    boundary — or by two in opposite directions), no hanging node (no node on the inside of a
    boundary edge), no unused node, the boundary edges forming closed simple loops, one
    connected piece with Euler characteristic 1 − holes.
    With `geometry` (or `distance`/`area`/`holes`): every boundary node on the true curve,
    the mesh area equal to the domain's within `area_rtol`, the number of holes kept.
    `all_quad`: no triangle at all.
    """
    pts = np.asarray(points, dtype=float)
    q = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    n = len(pts)
    assert pts.ndim == 2 and pts.shape[1] in (2, 3), f"points shape {pts.shape}"
    pts = pts[:, :2]
    assert np.isfinite(pts).all(), "non-finite coordinates"
    assert len(q) + len(t) > 0, "no elements"
    if all_quad:
        assert len(t) == 0, f"all-quad mesh has {len(t)} triangles"
    for cells, what in ((q, "quad"), (t, "triangle")):
        if len(cells):
            assert cells.min() >= 0 and cells.max() < n, f"{what} node index out of range"

    if geometry is not None:
        distance = distance or geometry.distance
        area = geometry.exact_area if (area is None and geometry.exact_area is not None) else (area if area is not None else geometry.area)
        holes = geometry.holes if holes is None else holes

    lo, hi = pts.min(0), pts.max(0)
    scale = float(np.hypot(*(hi - lo)))
    # Shape: signed area and corner turns.
    edge_lengths = []
    total_area = 0.0
    for cells, k, what in ((q, 4, "quad"), (t, 3, "triangle")):
        if not len(cells):
            continue
        srt = np.sort(cells, axis=1)
        repeated = (srt[:, 1:] == srt[:, :-1]).any(1)
        assert not repeated.any(), f"{repeated.sum()} degenerate {what}s (repeated node), e.g. {cells[repeated][0]}"
        v = pts[cells]  # (m, k, 2)
        nxt = np.roll(v, -1, axis=1)
        signed = 0.5 * (v[..., 0] * nxt[..., 1] - v[..., 1] * nxt[..., 0]).sum(1)
        el = np.hypot(*np.moveaxis(nxt - v, 2, 0))
        edge_lengths.append(el.ravel())
        h2 = el.max(1) ** 2
        bad = signed <= 1e-10 * h2
        assert not bad.any(), (
            f"{bad.sum()} {what}s clockwise, inverted or degenerate (signed area ≤ 0), "
            f"e.g. element {np.flatnonzero(bad)[0]} area {signed[bad][0]:.3e}"
        )
        if k == 4:
            e1 = nxt - v
            e0 = v - np.roll(v, 1, axis=1)
            turn = e0[..., 0] * e1[..., 1] - e0[..., 1] * e1[..., 0]
            nonconvex = (turn <= 1e-12 * h2[:, None]).any(1)
            assert not nonconvex.any(), f"{nonconvex.sum()} non-convex quads, e.g. {np.flatnonzero(nonconvex)[:5]}"
        total_area += float(signed.sum())

    # Conformity: directed edges.
    parts = [np.stack([c, np.roll(c, -1, axis=1)], axis=2).reshape(-1, 2) for c in (q, t) if len(c)]
    directed = np.concatenate(parts)
    dkey = directed[:, 0] * n + directed[:, 1]
    uniq, counts = np.unique(dkey, return_counts=True)
    assert (counts == 1).all(), f"{(counts > 1).sum()} directed edges used twice (overlap or flipped element)"
    reverse = directed[:, 1] * n + directed[:, 0]
    has_twin = np.isin(reverse, uniq)
    bnd = directed[~has_twin]  # used once: the boundary, oriented with the domain on its left
    ukey = np.sort(directed, axis=1)
    _, ucounts = np.unique(ukey[:, 0] * n + ukey[:, 1], return_counts=True)
    assert ucounts.max() <= 2, "an edge is shared by more than two elements"

    # Unused nodes.
    used = np.zeros(n, bool)
    used[directed.ravel()] = True
    assert used.all(), f"{(~used).sum()} unused nodes, e.g. {np.flatnonzero(~used)[:5]}"

    # Boundary: closed simple loops (one edge out and one in at each boundary node).
    assert len(bnd) >= 3, "no boundary"
    out_deg = np.bincount(bnd[:, 0], minlength=n)
    in_deg = np.bincount(bnd[:, 1], minlength=n)
    assert (out_deg == in_deg).all() and out_deg.max() == 1, (
        "boundary not made of simple closed loops (a node with several boundary edges: "
        "pinched domain or non-conforming elements)"
    )
    succ = np.full(n, -1)
    succ[bnd[:, 0]] = bnd[:, 1]
    seen = np.zeros(n, bool)
    loops = 0
    for s in bnd[:, 0]:
        if seen[s]:
            continue
        loops += 1
        v = s
        while not seen[v]:
            seen[v] = True
            v = succ[v]
        assert v == s, "a boundary walk did not close"
    bnodes = np.flatnonzero(out_deg > 0)

    # Hanging nodes: a boundary node strictly inside another boundary edge.
    a, b = pts[bnd[:, 0]], pts[bnd[:, 1]]
    ab = b - a
    L2 = (ab**2).sum(1)
    P = pts[bnodes]
    for k in range(0, len(P), 256):
        p = P[k : k + 256, None, :]
        tt = ((p - a) * ab).sum(2) / L2
        cross = ab[..., 0] * (p - a)[..., 1] - ab[..., 1] * (p - a)[..., 0]
        dist = np.abs(cross) / np.sqrt(L2)
        on = (tt > 1e-6) & (tt < 1 - 1e-6) & (dist < 1e-6 * np.sqrt(L2))
        assert not on.any(), "hanging node: a node lies on another element's boundary edge"

    # Topology: one piece, V − E + F = 1 − holes.
    parent = np.arange(n)

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for u, w in directed:
        ru, rw = find(u), find(w)
        if ru != rw:
            parent[ru] = rw
    roots = {find(i) for i in range(n)}
    assert len(roots) == 1, f"mesh in {len(roots)} disconnected pieces"
    n_edges = len(np.unique(ukey[:, 0] * n + ukey[:, 1]))
    euler = n - n_edges + len(q) + len(t)
    assert euler == 2 - loops, f"Euler characteristic {euler} for {loops} boundary loops"
    if holes is not None:
        assert loops == holes + 1, f"{loops - 1} holes in the mesh, the domain has {holes}"

    # Geometry.
    maxdist = None
    if distance is not None:
        d = np.asarray(distance(pts[bnodes]))
        maxdist = float(d.max())
        tol = boundary_atol if boundary_atol is not None else 1e-7 * scale + (geometry.sag if geometry else 0.0)
        assert maxdist <= tol, f"boundary node {maxdist:.3e} off the true curve (tolerance {tol:.1e})"
    if area is not None:
        err = abs(total_area - area) / area
        assert err <= area_rtol, f"mesh area {total_area:.8f} vs domain {area:.8f}: relative error {err:.2e}"
    return MeshSummary(n, len(q), len(t), total_area, loops, bnodes, maxdist)


def check_result(result, geometry: Optional[RefGeometry] = None, **kw) -> MeshSummary:
    """check_mesh on a squarepack.Result, plus agreement with its own report."""
    s = check_mesh(
        result.points,
        result.quads,
        result.triangles,
        geometry=geometry,
        all_quad=(result.kind == "all-quad"),
        **kw,
    )
    r = result.report
    assert r["valid"] is True, r.get("problems")
    assert r["nodes"] == s.nodes and r["quads"] == s.quads and r["triangles"] == s.triangles
    assert abs(r["area"] - s.area) <= 1e-9 * max(1.0, abs(s.area))
    if geometry is not None:
        assert r["holes"] == geometry.holes
    return s


# ---------------------------------------------------------------------------------------------
# Running the CLI.


@dataclass
class Run:
    returncode: int
    stdout: str
    stderr: str


def run_cli(*args: str, env: Optional[dict] = None, cwd: Optional[Path] = None, timeout: float = 600) -> Run:
    """`python -m squarepack.cli ARGS` in a subprocess, from a directory outside the source tree."""
    full_env = dict(os.environ)
    full_env.pop("PYTHONPATH", None)
    if env:
        full_env.update(env)
    p = subprocess.run(
        [sys.executable, "-m", "squarepack.cli", *map(str, args)],
        capture_output=True,
        text=True,
        env=full_env,
        cwd=str(cwd) if cwd else None,
        timeout=timeout,
        stdin=subprocess.DEVNULL,
    )
    return Run(p.returncode, p.stdout, p.stderr)
