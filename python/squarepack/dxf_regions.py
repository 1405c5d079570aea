"""DXF drawings as cases of several regions: every area the drawing's curves enclose is a region,
named by the layer its outline is drawn on.

The curves of all the layers read are one planar drawing: their ends are joined within the
tolerance, a line end lying on another line splits it there (a T-junction), and a curve drawn
twice (a shared edge on both layers) is one curve. The areas (faces) that drawing bounds are
found by walking its curves, turning at each junction. A face belongs to the layer that draws
its whole outer outline, where a stretch of outline it shares with a neighbour already known
to be on that neighbour's layer counts for either side (so an edge two regions share may be
drawn once, on either layer, or twice). A face whose whole outline is drawn by the region
around it, on that region's own layer, is a hole of it (as in a one-layer drawing); a face of
another layer inside a region is a region inside it, filling a hole of the outer one. The
shared curves are the format-2 curves both regions use, so the mesh conforms across them.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Optional, Sequence, Union

import numpy as np

from ._core import InputError
from .dxf import _units, read_edges, svg_path

#: Parameters closer than this to a segment's ends are its ends: a crossing is only counted
#: strictly inside both segments (curves that meet at a junction touch at their ends).
_CROSSING_EPS = 1e-9


class DxfRegions(dict):
    """The ``curves`` and ``regions`` of a `squarepack-case/2` document, with ``units`` (as
    :class:`squarepack.dxf.DxfDomain`), ``ignored`` (the warning's lines) and ``layer_of``
    (region name → the layer it was drawn on, as the drawing spells it)."""

    units: Optional[str]
    ignored: list
    layer_of: dict


@dataclass(eq=False)
class _Piece:
    """One piece of a drawn curve from node a to node b; `samples` lie inside it, a to b."""

    a: int
    b: int
    piece: tuple
    samples: list
    layers: set
    names: list = field(default_factory=list)


def read_dxf_regions(
    path: Union[str, os.PathLike],
    layers: Optional[Sequence[str]] = None,
    tolerance: Optional[float] = None,
    embedded: Sequence[str] = (),
) -> DxfRegions:
    """The regions of a DXF drawing: each area its curves enclose, named by its layer.

    A layer drawing one area names its region (``"MATRIX"``); a layer drawing several names
    them ``MATRIX_1``, ``MATRIX_2``, ... by decreasing area. The regions come in the order of
    their layers' names (without case). The curves are named by the regions beside them:
    ``"A-B"`` (sorted; a name Abaqus takes) between two regions, ``"A_boundary"`` on the
    boundary of one; several such runs get ``_2``, ``_3``, ... ``layers`` and ``tolerance`` are as for
    :func:`squarepack.dxf.read_dxf`. Refused, with an InputError naming the file and the
    entities or layers: curves that cross, an outline that stops, an area no one layer
    outlines (regions that overlap) or that two layers outline alike.

    embedded: layers whose curves, open or closed, are embedded curves of the case (a weld
        line, a ply drop): not region outlines, but followed by the mesh inside a region. The
        curves of such a layer chained end to end are one curve, named by the layer (several:
        ``WELD_1``, ``WELD_2``, ...). They are not read as outlines, even when ``layers`` is
        left out.
    """
    path = os.fspath(path)
    embedded = [str(name) for name in embedded]
    both = sorted({n.lower() for n in embedded} & {str(n).lower() for n in layers or ()})
    if both:
        raise InputError(f"{path}: layer {', '.join(both)} is named both as a region layer and as embedded")
    doc, edges, tol, notes = read_edges(path, layers, tolerance, stacklevel=3, exclude=embedded)
    every = np.array([p for e in edges for p in e.points])
    scale = float(np.hypot(*(every.max(axis=0) - every.min(axis=0)))) or 1.0
    nodes, pieces = _pieces(edges, tol)
    pieces = _split_lines_at_nodes(pieces, nodes, tol)
    pieces = _merge_duplicates(pieces, nodes, max(10 * tol, 1e-9 * scale))
    _refuse_crossings(pieces, nodes, path)
    _refuse_open_ends(pieces, nodes, tol, path)
    graph = _Faces(pieces, nodes)
    owner = _owners(graph, path)
    doc_out = _document(graph, owner)
    if embedded:
        _, lines, _, more = read_edges(path, embedded, tol, stacklevel=3)
        names = _embedded_curves(lines, tol, doc_out["curves"])
        doc_out["embedded"] = {"curves": names}
        notes = notes + more
    doc_out.units = _units(doc)
    doc_out.ignored = notes
    return doc_out


def _embedded_curves(edges: list, tol: float, curves: dict) -> list:
    """The edges chained end to end (a run ends where it stops or branches) into curves named
    by their layer, added to `curves`; their names."""
    nodes, pieces = _pieces(edges, tol)
    at_node: dict = {}
    for i, p in enumerate(pieces):
        at_node.setdefault(p.a, []).append(i)
        at_node.setdefault(p.b, []).append(i)
    used = [False] * len(pieces)
    runs: list = []  # (layer, start node, steps, closed)

    def walk(i: int, start: int) -> None:
        steps, n = [], start
        while not used[i]:
            used[i] = True
            p = pieces[i]
            forward = p.a == n
            n = p.b if forward else p.a
            steps.append((p.piece if forward else _reversed_piece(p.piece), nodes[n]))
            if len(at_node[n]) != 2:
                break
            i = next(j for j in at_node[n] if j != i)
        runs.append((next(iter(pieces[i].layers)), start, steps, n == start))

    for n, here in sorted(at_node.items()):
        if len(here) != 2:
            for i in here:
                if not used[i]:
                    walk(i, n)
    for i, p in enumerate(pieces):
        if not used[i]:
            walk(i, p.a)
    count: dict = {}
    for layer, *_ in runs:
        count[layer] = count.get(layer, 0) + 1
    seen: dict = {}
    names = []
    for layer, start, steps, closed in runs:
        seen[layer] = seen.get(layer, 0) + 1
        name = layer if count[layer] == 1 else f"{layer}_{seen[layer]}"
        curves[name] = {"svg": svg_path(nodes[start], steps, closed)}
        names.append(name)
    return names


def _fmt(p: np.ndarray) -> str:
    return f"({p[0]:.10g}, {p[1]:.10g})"


def _pieces(edges: list, tol: float) -> tuple:
    """Every piece of every edge between nodes: ends within `tol` of each other are one node
    (at the first end seen)."""
    ends = np.array([p for e in edges for p in e.points])
    cell = max(tol, 1e-12 * float(np.abs(ends).max()), 1e-300)
    bins: dict = {}
    nodes: list = []

    def node(p: np.ndarray) -> int:
        cx, cy = (int(c) for c in np.floor(p / cell))
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for k in bins.get((cx + dx, cy + dy), ()):
                    if math.hypot(*(nodes[k] - p)) <= tol:
                        return k
        nodes.append(np.asarray(p, float))
        bins.setdefault((cx, cy), []).append(len(nodes) - 1)
        return len(nodes) - 1

    pieces = []
    for e in edges:
        ids = [node(p) for p in e.points]
        for k, piece in enumerate(e.pieces):
            if ids[k] == ids[k + 1] and piece[0] == "L":
                continue  # a side shorter than the tolerance
            pieces.append(_Piece(ids[k], ids[k + 1], piece, list(e.samples[k]), {e.layer}, [e.name]))
    return np.array(nodes), pieces


def _split_lines_at_nodes(pieces: list, nodes: np.ndarray, tol: float) -> list:
    """Straight pieces split at the nodes lying inside them (a T-junction, or a line drawn
    whole on one layer and in parts on another)."""
    out = []
    for p in pieces:
        if p.piece[0] != "L":
            out.append(p)
            continue
        a, b = nodes[p.a], nodes[p.b]
        d = b - a
        t = ((nodes - a) @ d) / float(d @ d)
        off = np.hypot(*(nodes - (a + t[:, None] * d)).T)
        inside = np.flatnonzero((off <= tol) & (t > 0) & (t < 1))
        inside = [k for k in inside[np.argsort(t[inside])] if k not in (p.a, p.b)]
        chain = [p.a, *inside, p.b]
        out.extend(_Piece(u, v, p.piece, [], set(p.layers), list(p.names)) for u, v in zip(chain, chain[1:]))
    return out


def _merge_duplicates(pieces: list, nodes: np.ndarray, close: float) -> list:
    """A piece drawn twice (the same ends and the same course, either way round) is one piece
    on both layers."""
    out: list = []
    by_ends: dict = {}
    for p in pieces:
        mid = np.mean([nodes[p.a], nodes[p.b], *p.samples], axis=0)
        key = (min(p.a, p.b), max(p.a, p.b))
        for q, q_mid in by_ends.get(key, ()):
            if q.piece[0] == p.piece[0] and math.hypot(*(q_mid - mid)) <= close:
                q.layers |= p.layers
                q.names.extend(p.names)
                break
        else:
            by_ends.setdefault(key, []).append((p, mid))
            out.append(p)
    return out


def _course(p: _Piece, nodes: np.ndarray) -> np.ndarray:
    return np.array([nodes[p.a], *p.samples, nodes[p.b]])


def _refuse_crossings(pieces: list, nodes: np.ndarray, path: str) -> None:
    """Curves may meet at their ends only: a crossing would leave the areas undefined."""
    seg_a, seg_b, owner = [], [], []
    for i, p in enumerate(pieces):
        c = _course(p, nodes)
        seg_a.extend(c[:-1])
        seg_b.extend(c[1:])
        owner.extend([i] * (len(c) - 1))
    a, b, owner = np.array(seg_a), np.array(seg_b), np.array(owner)
    lo_x, hi_x = np.minimum(a[:, 0], b[:, 0]), np.maximum(a[:, 0], b[:, 0])
    order = np.argsort(lo_x)
    a, b, owner, lo_x, hi_x = a[order], b[order], owner[order], lo_x[order], hi_x[order]
    r = b - a
    for i in range(len(a)):
        stop = int(np.searchsorted(lo_x, hi_x[i], side="right"))
        j = np.arange(i + 1, stop)
        j = j[owner[j] != owner[i]]
        if not len(j):
            continue
        s = r[j]
        denom = r[i][0] * s[:, 1] - r[i][1] * s[:, 0]
        qp = a[j] - a[i]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / denom
            u = (qp[:, 0] * r[i][1] - qp[:, 1] * r[i][0]) / denom
        hit = (denom != 0) & (t > _CROSSING_EPS) & (t < 1 - _CROSSING_EPS) & (u > _CROSSING_EPS) & (u < 1 - _CROSSING_EPS)
        if hit.any():
            k = int(np.flatnonzero(hit)[0])
            p, q = pieces[owner[i]], pieces[owner[j[k]]]
            at = a[i] + t[k] * r[i]
            raise InputError(
                f"{path}: {p.names[0]} crosses {q.names[0]} at {_fmt(at)}; regions on different "
                f"layers may share curves and meet at their ends, never cross"
            )


def _refuse_open_ends(pieces: list, nodes: np.ndarray, tol: float, path: str) -> None:
    degree = np.zeros(len(nodes), int)
    for p in pieces:
        degree[p.a] += 1
        degree[p.b] += 1
    loose = np.flatnonzero(degree == 1)
    if not len(loose):
        return
    k = int(loose[0])
    name = next(p.names[0] for p in pieces if k in (p.a, p.b))
    # The nearest other free end, else (the gap is at a junction) the nearest end of any curve.
    others = loose[1:] if len(loose) > 1 else np.delete(np.arange(len(nodes)), k)
    detail = ""
    if len(others):
        gaps = np.hypot(*(nodes[others] - nodes[k]).T)
        m = int(np.argmin(gaps))
        what = "free end" if len(loose) > 1 else "curve end"
        detail = f"; the nearest {what} is {gaps[m]:.3g} away, at {_fmt(nodes[others[m]])}"
    raise InputError(
        f"{path}: the outline is open at {_fmt(nodes[k])}: {name} ends there and no other "
        f"entity starts or ends within {tol:.3g}{detail}"
    )


class _Faces:
    """The areas the pieces bound. Half-edge 2i runs along piece i from a to b, 2i + 1 back;
    each ring is a list of half-edges with its area on the left. Rings of positive area are the
    faces; each negative ring is the outer side of one connected part of the drawing, an inner
    ring of the smallest face of another part around it (or of the outside, face -1)."""

    def __init__(self, pieces: list, nodes: np.ndarray) -> None:
        self.pieces, self.nodes = pieces, nodes
        out: dict = {}
        for h in range(2 * len(pieces)):
            out.setdefault(self.tail(h), []).append((self._angle(h), h))
        position = {}
        for n, hs in out.items():
            hs.sort()
            out[n] = [h for _, h in hs]
            for k, h in enumerate(out[n]):
                position[h] = k
        seen = np.zeros(2 * len(pieces), bool)
        rings = []
        for h0 in range(2 * len(pieces)):
            if seen[h0]:
                continue
            ring, h = [], h0
            while not seen[h]:
                seen[h] = True
                ring.append(h)
                twin, at = h ^ 1, out[self.head(h)]
                h = at[(position[twin] - 1) % len(at)]
            rings.append(ring)
        polys = [self.polygon(r) for r in rings]
        areas = [_signed_area(p) for p in polys]
        self.faces = [r for r, a in zip(rings, areas) if a > 0]
        self.area = [a for a in areas if a > 0]
        face_polys = [p for p, a in zip(polys, areas) if a > 0]
        self.inner: list = [[] for _ in self.faces]
        self.face_of = np.full(2 * len(pieces), -1)
        for f, ring in enumerate(self.faces):
            self.face_of[ring] = f
        self.enclosing = [-1] * len(self.faces)  # the face around each face's connected part
        part = _parts(pieces, len(nodes))
        face_part = [part[pieces[r[0] // 2].a] for r in self.faces]
        for ring, poly, a in zip(rings, polys, areas):
            if a > 0:
                continue
            here = part[self.tail(ring[0])]
            around = [f for f in range(len(self.faces)) if face_part[f] != here
                      and _inside(self.nodes[self.tail(ring[0])], face_polys[f])]
            f = min(around, key=lambda f: self.area[f], default=-1)
            self.face_of[ring] = f
            if f >= 0:
                self.inner[f].append(ring)
            for g in range(len(self.faces)):
                if face_part[g] == here:
                    self.enclosing[g] = f

    def tail(self, h: int) -> int:
        p = self.pieces[h // 2]
        return p.a if h % 2 == 0 else p.b

    def head(self, h: int) -> int:
        return self.tail(h ^ 1)

    def course(self, h: int) -> np.ndarray:
        c = _course(self.pieces[h // 2], self.nodes)
        return c if h % 2 == 0 else c[::-1]

    def polygon(self, ring: list) -> np.ndarray:
        return np.concatenate([self.course(h)[:-1] for h in ring])

    def _angle(self, h: int) -> float:
        """The direction the half-edge leaves its tail in: for a curve, from its first two
        samples (equally spaced), exact to second order in their spacing."""
        c = self.course(h)
        if len(c) == 2:
            d = c[1] - c[0]
        else:
            d = 4 * (c[1] - c[0]) - (c[2] - c[0])
        return math.atan2(d[1], d[0])

    def inside_point(self, f: int) -> np.ndarray:
        """A point inside face f, off its inner rings: the middle of the first run inside it
        along the horizontal line through the middle of its height."""
        polys = [self.polygon(r) for r in [self.faces[f], *self.inner[f]]]
        everything = np.concatenate(polys)
        y = 0.5 * (everything[:, 1].min() + everything[:, 1].max())
        xs = []
        for poly in polys:
            p, q = poly, np.roll(poly, -1, axis=0)
            across = (p[:, 1] > y) != (q[:, 1] > y)
            xs.extend(p[across, 0] + (y - p[across, 1]) * (q[across, 0] - p[across, 0]) / (q[across, 1] - p[across, 1]))
        xs.sort()
        x = 0.5 * (xs[0] + xs[1]) if len(xs) >= 2 else float(everything[:, 0].mean())
        return np.array([x, y])


def _signed_area(poly: np.ndarray) -> float:
    x, y = poly.T
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _inside(p: np.ndarray, poly: np.ndarray) -> bool:
    q = np.roll(poly, -1, axis=0)
    across = (poly[:, 1] > p[1]) != (q[:, 1] > p[1])
    x = poly[across, 0] + (p[1] - poly[across, 1]) * (q[across, 0] - poly[across, 0]) / (q[across, 1] - poly[across, 1])
    return bool(np.count_nonzero(x > p[0]) % 2)


def _parts(pieces: list, n: int) -> list:
    """The connected part of each node (union-find)."""
    parent = list(range(n))

    def find(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for p in pieces:
        parent[find(p.a)] = find(p.b)
    return [find(k) for k in range(n)]


def _owners(g: _Faces, path: str) -> list:
    """The layer of each face, None for a hole (the rule is the module's docstring)."""
    n = len(g.faces)
    owner: list = [None] * n
    decided = [False] * n

    def candidates(f: int) -> tuple:
        """The layers that draw all of f's outline not explained by a known neighbour, and
        whether a neighbour is still unknown; None when no stretch of it constrains f."""
        common, waiting = None, False
        for h in g.faces[f]:
            layers = set(g.pieces[h // 2].layers)
            other = g.face_of[h ^ 1]
            if other >= 0 and not decided[other]:
                waiting = True
            elif other >= 0 and owner[other] is not None:
                layers.discard(owner[other])
            if layers:
                common = layers if common is None else common & layers
        return common, waiting

    changed = True
    while changed:
        changed = False
        for f in sorted(range(n), key=lambda f: -g.area[f]):
            if decided[f] or (g.enclosing[f] >= 0 and not decided[g.enclosing[f]]):
                continue
            common, waiting = candidates(f)
            if common is None and not waiting:
                decided[f], changed = True, True  # outlined by its neighbours alone: a hole
            elif common is not None and len(common) == 1:
                owner[f], decided[f], changed = next(iter(common)), True, True
    left = [f for f in range(n) if not decided[f]]
    if left:
        f = max(left, key=lambda f: g.area[f])
        drawn = sorted({layer for h in g.faces[f] for layer in g.pieces[h // 2].layers})
        common, _ = candidates(f)
        where = f"the area around {_fmt(g.inside_point(f))}"
        if common:
            raise InputError(
                f"{path}: {where} is outlined on the layers {', '.join(sorted(common))} alike; "
                f"draw each region's outline on its own layer (or read one of them only)"
            )
        raise InputError(
            f"{path}: {where} is bounded by curves on the layers {', '.join(drawn)}, and no one "
            f"of them draws its whole outline: regions of these layers overlap there (or a curve "
            f"is on the wrong layer)"
        )
    return owner


def _document(g: _Faces, owner: list) -> DxfRegions:
    """The format-2 curves and regions of the faces that have a layer."""
    by_layer: dict = {}
    for f in sorted(range(len(g.faces)), key=lambda f: -g.area[f]):
        if owner[f] is not None:
            by_layer.setdefault(owner[f], []).append(f)
    by_layer = dict(sorted(by_layer.items(), key=lambda item: (item[0].lower(), item[0])))
    name: dict = {}
    layer_of: dict = {}
    for layer, faces in by_layer.items():
        for k, f in enumerate(faces):
            name[f] = layer if len(faces) == 1 else f"{layer}_{k + 1}"
            layer_of[name[f]] = layer

    def side(h: int) -> Optional[str]:
        return name.get(int(g.face_of[h]))

    kept = [i for i in range(len(g.pieces)) if side(2 * i) is not None or side(2 * i + 1) is not None]
    key = {i: tuple(sorted({side(2 * i), side(2 * i + 1)} - {None})) for i in kept}
    at_node: dict = {}
    for i in kept:
        for n in (g.pieces[i].a, g.pieces[i].b):
            at_node.setdefault(n, []).append(i)

    def breaks(n: int) -> bool:
        here = at_node[n]
        return len(here) != 2 or key[here[0]] != key[here[1]]

    curves: dict = {}
    used: dict = {}  # piece -> (curve name, piece runs along the curve)
    counts: dict = {}

    def walk(i: int, start: int) -> None:
        steps, n, closed = [], start, False
        while True:
            p = g.pieces[i]
            forward = p.a == n
            used[i] = None
            steps.append((i, forward))
            n = p.b if forward else p.a
            if breaks(n):
                break
            nxt = [j for j in at_node[n] if j != i]
            if nxt[0] in used:
                closed = True
                break
            i = nxt[0]
        k = key[steps[0][0]]
        counts[k] = counts.get(k, 0) + 1
        label = "-".join(k) if len(k) == 2 else f"{k[0]}_boundary"
        label = label if counts[k] == 1 else f"{label}_{counts[k]}"
        for j, forward in steps:
            used[j] = (label, forward)
        svg_steps = []
        for j, forward in steps:
            p = g.pieces[j]
            piece = p.piece if forward else _reversed_piece(p.piece)
            svg_steps.append((piece, g.nodes[p.b if forward else p.a]))
        curves[label] = {"svg": svg_path(g.nodes[start], svg_steps, closed)}

    for n in sorted(at_node):
        if breaks(n):
            for i in at_node[n]:
                if i not in used:
                    walk(i, n)
    for i in kept:
        if i not in used:
            walk(i, g.pieces[i].a)

    def loop(ring: list) -> list:
        marks = []
        for h in ring:
            label, forward = used[h // 2]
            marks.append(label if forward == (h % 2 == 0) else f"-{label}")
        starts = [k for k in range(len(marks)) if marks[k] != marks[k - 1]]
        if not starts:
            return marks[:1]
        return [marks[k] for k in starts]

    regions = []
    for layer, faces in by_layer.items():
        for f in faces:
            regions.append({"name": name[f], "outer": loop(g.faces[f]), "holes": [loop(r) for r in g.inner[f]]})
    out = DxfRegions(curves=curves, regions=regions)
    out.layer_of = layer_of
    return out


def _reversed_piece(piece: tuple) -> tuple:
    if piece[0] == "A":
        return (*piece[:4], 1 - piece[4])
    if piece[0] == "C":
        return ("C", piece[2], piece[1])
    return piece
