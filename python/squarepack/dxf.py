"""DXF drawings as domains: the closed outlines of a drawing, as the SVG loops of a case.

A drawing's curves are kept exact: LINEs become ``L``, ARCs, CIRCLEs, ELLIPSEs and the bulged
segments of LWPOLYLINEs and 2D POLYLINEs become elliptical arcs ``A`` (split into pieces of at
most 90°, so no arc needs SVG's large-arc flag), and SPLINEs of degree 1 to 3 without weights
become their own Bézier pieces (ezdxf's ``BSpline.bezier_decomposition``). Other splines (with
weights, of a higher degree, periodic) are approximated by cubic Béziers and said so in the
warning. The entities are chained end to end into closed loops, in any order and direction;
the loop of largest area is the outer one, the others are holes.

ezdxf (https://ezdxf.mozman.at) reads the file; it is an optional dependency, the ``[dxf]``
extra.
"""

from __future__ import annotations

import math
import os
import warnings
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Optional, Sequence, Union

import numpy as np

from ._core import InputError

#: The entities read as curves; INSERTs (block references) are read through their blocks.
CURVE_ENTITIES = ("LINE", "ARC", "CIRCLE", "ELLIPSE", "LWPOLYLINE", "POLYLINE", "SPLINE")

#: Default chaining tolerance, relative to the drawing's bounding-box diagonal: CAD exports
#: write coordinates to ~1e-10 of the part, and real gaps are far larger than 1e-6 of it.
RELATIVE_TOLERANCE = 1e-6

#: Points sampled inside each piece, only to measure a loop's area and the drawing's extent.
_SAMPLES = 8

#: The bit of a POLYLINE vertex's flags marking a spline frame's control point, not a point
#: of the curve.
_SPLINE_FRAME_CONTROL_POINT = 16


class DrawingWarning(UserWarning):
    """Entities of a drawing that squarepack does not read, or reads approximately."""


class DxfDomain(dict):
    """The domain of a case, ``{"outer": LOOP, "holes": [LOOP, ...]}``, with what the drawing
    said besides: ``units`` (the header's $INSUNITS as a name, "mm", or None when unitless;
    lengths are as drawn, never converted) and ``ignored`` (the warning's lines)."""

    units: Optional[str]
    ignored: list


@dataclass(eq=False)
class _Edge:
    """One entity's curve, as points p0..pn and the n pieces between them.

    A piece is ("L",), ("A", rx, ry, rotation_deg, sweep), ("Q", c) or ("C", c1, c2); the
    samples are points inside each piece, in order, for areas and extents only."""

    name: str
    points: list
    pieces: list
    samples: list = field(default_factory=list)
    layer: str = "0"

    @property
    def start(self) -> np.ndarray:
        return self.points[0]

    @property
    def end(self) -> np.ndarray:
        return self.points[-1]

    def reversed(self) -> "_Edge":
        pieces = []
        for piece in reversed(self.pieces):
            if piece[0] == "A":
                pieces.append((*piece[:4], 1 - piece[4]))
            elif piece[0] == "C":
                pieces.append(("C", piece[2], piece[1]))
            else:
                pieces.append(piece)
        return _Edge(self.name, self.points[::-1], pieces, [s[::-1] for s in reversed(self.samples)], self.layer)


def read_dxf(
    path: Union[str, os.PathLike],
    layers: Optional[Sequence[str]] = None,
    tolerance: Optional[float] = None,
) -> DxfDomain:
    """The domain of the closed outlines in a DXF drawing's model space.

    layers: read only the entities on these layers (names compared without case, as CAD
        does); each must hold at least one entity. Default: every layer.
    tolerance: the largest gap, in drawing units, between two ends chained as one point.
        Default: 1e-6 of the drawing's bounding-box diagonal.

    Entities that are not curves (TEXT, DIMENSION, HATCH, POINT, ...) are listed in one
    :class:`DrawingWarning`. An open outline (named by the point where it stops), ends where
    three or more entities meet, no closed loop, or a file that cannot be read raise an
    InputError that starts with the file's path.
    """
    path = os.fspath(path)
    doc, edges, tol, notes = read_edges(path, layers, tolerance, stacklevel=3)
    loops = _chain(edges, tol, path)
    areas = [abs(_area(loop)) for loop in loops]
    order = sorted(range(len(loops)), key=lambda k: -areas[k])
    domain = DxfDomain(
        outer={"svg": _svg(loops[order[0]])},
        holes=[{"svg": _svg(loops[k])} for k in order[1:]],
    )
    domain.units = _units(doc)
    domain.ignored = notes
    return domain


def read_edges(
    path: str, layers: Optional[Sequence[str]], tolerance: Optional[float], stacklevel: int = 2,
    exclude: Sequence[str] = (),
) -> tuple:
    """The drawing's curves as edges (each with its layer), the chaining tolerance and the
    warning's lines (already warned): ``(doc, edges, tol, notes)``; the entities on the layers
    `exclude` are not read. Shared by the domain of :func:`read_dxf` and the regions of
    :mod:`squarepack.dxf_regions`."""
    path = os.fspath(path)
    try:
        import ezdxf
    except ImportError:
        raise InputError(
            f"{path}: reading DXF drawings needs the ezdxf package, which is not installed "
            f"(pip install .[dxf], or pip install ezdxf)"
        ) from None
    try:
        doc = ezdxf.readfile(path)
    except OSError as e:
        raise InputError(f"{path}: cannot read the DXF file: {e.strerror or e}") from None
    except Exception as e:  # ezdxf's DXFStructureError and friends: a damaged or foreign file
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise InputError(f"{path}: cannot read the DXF file: {msg}") from None

    wanted = None if layers is None else {str(name).lower(): str(name) for name in layers}
    left_out = {str(name).lower() for name in exclude}
    seen_layers: set = set()
    edges: list = []
    ignored: Counter = Counter()
    approximated: list = []
    for entity in doc.modelspace():
        layer = entity.dxf.get("layer", "0")
        if (wanted is not None and layer.lower() not in wanted) or layer.lower() in left_out:
            continue
        seen_layers.add(layer.lower())
        _collect(entity, edges, ignored, approximated, path)
    if wanted is not None:
        empty = [name for key, name in wanted.items() if key not in seen_layers]
        if empty:
            present = sorted({e.dxf.get("layer", "0") for e in doc.modelspace()})
            raise InputError(
                f"{path}: no entity on layer {', '.join(repr(n) for n in empty)} "
                f"(the drawing's layers with entities: {', '.join(present) or 'none'})"
            )

    notes = []
    if ignored:
        kinds = ", ".join(f"{n} {kind}" for kind, n in sorted(ignored.items()))
        notes.append(f"{path}: left out the entities that are not curves: {kinds}")
    if approximated:
        notes.append(f"{path}: approximated by cubic Béziers: {', '.join(approximated)}")

    # An entity that draws nothing, or nothing longer than the tolerance, is a point: it joins
    # nothing (and is named).
    points = [e for e in edges if not e.pieces]
    edges = [e for e in edges if e.pieces]
    if not edges:
        for note in notes:
            warnings.warn(note, DrawingWarning, stacklevel=stacklevel)
        where = f" on layers {', '.join(sorted(wanted.values()))}" if wanted else ""
        raise InputError(f"{path}: no curve to mesh{where} (squarepack reads {', '.join(CURVE_ENTITIES)})")
    every = np.array([p for e in edges for p in [*e.points, *(s for ss in e.samples for s in ss)]])
    diagonal = float(np.hypot(*(every.max(axis=0) - every.min(axis=0))))
    tol = RELATIVE_TOLERANCE * diagonal if tolerance is None else float(tolerance)
    if not (tol >= 0 and math.isfinite(tol)):
        raise InputError(f"{path}: the tolerance must be a finite number ≥ 0, got {tolerance}")

    short = [max(np.hypot(*(p - e.start)) for p in e.points[1:]) <= tol and len(e.pieces) <= 2 for e in edges]
    points += [e for e, s in zip(edges, short) if s]
    edges = [e for e, s in zip(edges, short) if not s]
    if points:
        notes.append(f"{path}: left out the curves no longer than the tolerance {tol:.3g}: "
                     f"{', '.join(e.name for e in points)}")
    for note in notes:
        warnings.warn(note, DrawingWarning, stacklevel=stacklevel)
    return doc, edges, tol, notes


def _units(doc: Any) -> Optional[str]:
    from ezdxf import units

    code = doc.header.get("$INSUNITS", 0)
    try:
        return units.decode(code) if code else None
    except (IndexError, ValueError, TypeError):
        return None


def _xy(v: Any) -> np.ndarray:
    return np.array([float(v[0]), float(v[1])])


def _name(entity: Any) -> str:
    return f"{entity.dxftype()} #{entity.dxf.get('handle', '?')} (layer {entity.dxf.get('layer', '0')})"


def _collect(entity: Any, edges: list, ignored: Counter, approximated: list, path: str,
             insert_layer: Optional[str] = None) -> None:
    """Append the entity's curve to `edges`, on its layer; an entity of a block on layer "0"
    is on the layer of the INSERT that places it, as CAD draws it."""
    kind = entity.dxftype()
    layer = entity.dxf.get("layer", "0")
    if insert_layer is not None and layer == "0":
        layer = insert_layer
    if kind == "INSERT":
        try:
            parts = list(entity.virtual_entities())
        except Exception as e:  # a block ezdxf cannot transform (non-uniform scale of a text, ...)
            raise InputError(f"{path}: cannot read the block reference {_name(entity)}: {e}") from None
        for part in parts:
            _collect(part, edges, ignored, approximated, path, layer)
        return
    before = len(edges)
    _collect_curve(entity, kind, edges, ignored, approximated, path)
    for edge in edges[before:]:
        edge.layer = layer


def _collect_curve(entity: Any, kind: str, edges: list, ignored: Counter, approximated: list, path: str) -> None:
    if kind not in CURVE_ENTITIES:
        ignored[kind] += 1
        return
    if entity.dxf.is_supported("extrusion"):
        extrusion = entity.dxf.get("extrusion", (0, 0, 1))
        if abs(abs(float(extrusion[2])) - 1.0) > 1e-9:
            raise InputError(f"{path}: {_name(entity)} is not in the xy plane (extrusion {tuple(extrusion)})")
    name = _name(entity)
    if kind == "LINE":
        edges.append(_Edge(name, [_xy(entity.dxf.start), _xy(entity.dxf.end)], [("L",)], [[]]))
    elif kind in ("ARC", "CIRCLE"):
        ocs = entity.ocs()
        r = float(entity.dxf.radius)
        if kind == "CIRCLE":
            t0, span = 0.0, 2 * math.pi
        else:
            t0 = math.radians(entity.dxf.start_angle)
            span = math.radians(entity.dxf.end_angle) - t0
            span = span % (2 * math.pi) or 2 * math.pi
        edges.append(_elliptic(name, _xy(ocs.to_wcs(entity.dxf.center)), _xy(ocs.to_wcs((r, 0, 0))),
                               _xy(ocs.to_wcs((0, r, 0))), t0, span))
    elif kind == "ELLIPSE":
        e = entity.construction_tool()
        span = (e.end_param - e.start_param) % (2 * math.pi) or 2 * math.pi
        edges.append(_elliptic(name, _xy(e.center), _xy(e.major_axis), _xy(e.minor_axis), e.start_param, span))
    elif kind == "LWPOLYLINE":
        ocs = entity.ocs()
        z = float(entity.dxf.elevation)
        vertices = [(_xy(ocs.to_wcs((x, y, z))), float(b)) for x, y, b in entity.get_points("xyb")]
        edges.append(_polyline(name, vertices, bool(entity.closed), ocs))
    elif kind == "POLYLINE":
        if entity.is_poly_face_mesh or entity.is_polygon_mesh:
            ignored[f"POLYLINE ({'polyface' if entity.is_poly_face_mesh else 'polygon'} mesh)"] += 1
            return
        ocs = entity.ocs() if entity.is_2d_polyline else None
        vertices = []
        for v in entity.vertices:
            if int(v.dxf.get("flags", 0)) & _SPLINE_FRAME_CONTROL_POINT:
                continue
            location = ocs.to_wcs(v.dxf.location) if ocs is not None else v.dxf.location
            vertices.append((_xy(location), float(v.dxf.get("bulge", 0.0)) if ocs is not None else 0.0))
        edges.append(_polyline(name, vertices, bool(entity.is_closed), ocs))
    else:  # SPLINE
        edges.append(_spline(name, entity, approximated, path))


def _elliptic(name: str, center: np.ndarray, major: np.ndarray, minor: np.ndarray, t0: float, span: float,
              start: Optional[np.ndarray] = None, end: Optional[np.ndarray] = None) -> _Edge:
    """The arc c + major·cos t + minor·sin t for t from t0 to t0 + span (span may be < 0),
    in pieces of at most 90°; `start` and `end`, when given, are its exact end points."""
    rx, ry = float(np.hypot(*major)), float(np.hypot(*minor))
    rotation = math.degrees(math.atan2(major[1], major[0]))
    counter_clockwise = (major[0] * minor[1] - major[1] * minor[0] > 0) == (span > 0)
    n = max(1, math.ceil(abs(span) / (math.pi / 2) - 1e-9))

    def at(t: float) -> np.ndarray:
        return center + major * math.cos(t) + minor * math.sin(t)

    points = [at(t0 + span * k / n) for k in range(n + 1)]
    if start is not None:
        points[0] = start
    if end is not None:
        points[-1] = end
    samples = [[at(t0 + span * (k + j / (_SAMPLES + 1)) / n) for j in range(1, _SAMPLES + 1)] for k in range(n)]
    # SVG's sweep flag 1 is the direction of increasing angle: counter-clockwise, y up.
    return _Edge(name, points, [("A", rx, ry, rotation, int(counter_clockwise))] * n, samples)


def _polyline(name: str, vertices: list, closed: bool, ocs: Any) -> _Edge:
    """Straight and bulged segments (a bulge is tan of a quarter of the arc's angle, > 0
    counter-clockwise in the entity's own coordinates)."""
    # In a mirrored OCS (extrusion -z) counter-clockwise turns clockwise.
    flip = -1.0 if ocs is not None and float(ocs.uz[2]) < 0 else 1.0
    if closed and vertices:
        vertices = [*vertices, (vertices[0][0], 0.0)]
    edge = _Edge(name, [vertices[0][0]] if vertices else [], [], [])
    for (p0, bulge), (p1, _) in zip(vertices, vertices[1:]):
        chord = p1 - p0
        length = float(np.hypot(*chord))
        if length == 0.0:
            continue  # a repeated vertex draws nothing
        if bulge == 0.0:
            edge.points.append(p1)
            edge.pieces.append(("L",))
            edge.samples.append([])
            continue
        angle = 4.0 * math.atan(bulge) * flip
        left = np.array([-chord[1], chord[0]]) / length
        center = (p0 + p1) / 2 + left * (length / 2) / math.tan(angle / 2)
        r = length / (2 * abs(math.sin(angle / 2)))
        t0 = math.atan2(*(p0 - center)[::-1])
        arc = _elliptic(name, center, np.array([r, 0.0]), np.array([0.0, r]), t0, angle, start=p0, end=p1)
        edge.points.extend(arc.points[1:])
        edge.pieces.extend(arc.pieces)
        edge.samples.extend(arc.samples)
    return edge


def _bernstein(control: list, t: float) -> np.ndarray:
    pts = [np.asarray(c) for c in control]
    while len(pts) > 1:  # de Casteljau
        pts = [(1 - t) * a + t * b for a, b in zip(pts, pts[1:])]
    return pts[0]


def _spline(name: str, entity: Any, approximated: list, path: str) -> _Edge:
    try:
        spline = entity.construction_tool()
    except Exception as e:  # no control or fit points, bad knots
        raise InputError(f"{path}: cannot read {name}: {e}") from None
    if spline.degree <= 3 and not spline.is_rational and spline.is_clamped:
        beziers = [[_xy(p) for p in control] for control in spline.bezier_decomposition()]
    else:
        approximated.append(name)
        beziers = [[_xy(p) for p in b.control_points] for b in spline.cubic_bezier_approximation(level=5)]
    edge = _Edge(name, [beziers[0][0]], [], [])
    for control in beziers:
        if all(np.array_equal(c, control[0]) for c in control):
            continue  # a knot repeated beyond the degree: an empty piece
        piece: tuple = {2: ("L",), 3: ("Q", control[1]), 4: ("C", control[1], control[2])}[len(control)]
        edge.points.append(control[-1])
        edge.pieces.append(piece)
        edge.samples.append([_bernstein(control, j / (_SAMPLES + 1)) for j in range(1, _SAMPLES + 1)])
    return edge


def _chain(edges: list, tol: float, path: str) -> list:
    """The closed loops the edges make end to end, each a list of edges in order and
    direction; an InputError names where an outline stops or branches."""
    # Row 2k is edge k's start, row 2k + 1 its end, binned on a grid of cells of the
    # tolerance: the ends within tol of a point are in the 3 × 3 cells around it.
    ends = np.array([p for e in edges for p in (e.start, e.end)])
    # (Cells no finer than 1e-12 of the coordinates, so that their indices fit in integers.)
    cell = max(tol, 1e-12 * float(np.abs(ends).max()), 1e-300)
    bins: dict = {}
    for i, key in enumerate(map(tuple, np.floor(ends / cell).astype(np.int64))):
        bins.setdefault(key, []).append(i)
    free = np.ones(len(edges), bool)
    loops = []

    def fmt(p: np.ndarray) -> str:
        return f"({p[0]:.10g}, {p[1]:.10g})"

    def near_ends(p: np.ndarray) -> list:
        cx, cy = (int(c) for c in np.floor(p / cell))
        found = []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for i in bins.get((cx + dx, cy + dy), ()):
                    if free[i // 2] and math.hypot(*(ends[i] - p)) <= tol:
                        found.append(i)
        return found

    for k0 in range(len(edges)):
        if not free[k0]:
            continue
        free[k0] = False
        first = edges[k0]
        loop = [first]
        while np.hypot(*(loop[-1].end - first.start)) > tol:
            end = loop[-1].end
            near = near_ends(end)
            if not near:
                gaps = np.hypot(*(ends - end).T)
                gaps[np.repeat(~free, 2)] = np.inf
                if len(loop) > 1:
                    gaps[2 * k0] = np.hypot(*(first.start - end))  # the chain's own start is free
                detail = ""
                if np.isfinite(gaps).any():
                    i = int(np.argmin(gaps))
                    detail = f"; the nearest free end is {gaps[i]:.3g} away, at {fmt(ends[i])}"
                raise InputError(
                    f"{path}: the outline is open at {fmt(end)}: {loop[-1].name} ends there and no "
                    f"other entity starts or ends within {tol:.3g}{detail}"
                )
            if len(near) > 1:
                names = [loop[-1].name, *(edges[i // 2].name for i in near)]
                raise InputError(
                    f"{path}: {len(names)} entity ends meet at {fmt(end)} ({', '.join(names)}); an "
                    f"outline passes each point once (a duplicate entity, or lines that cross?)"
                )
            k, side = divmod(near[0], 2)
            free[k] = False
            loop.append(edges[k] if side == 0 else edges[k].reversed())
        loops.append(loop)
    return loops


def _outline(loop: list) -> np.ndarray:
    pts = [loop[0].start]
    for edge in loop:
        for samples, point in zip(edge.samples, edge.points[1:]):
            pts.extend(samples)
            pts.append(point)
    return np.array(pts)


def _area(loop: list) -> float:
    x, y = _outline(loop).T
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _svg(loop: list) -> str:
    """The loop as one closed SVG subpath, its last point the first one exactly."""
    steps = [(piece, point) for edge in loop for piece, point in zip(edge.pieces, edge.points[1:])]
    return svg_path(loop[0].start, steps, closed=True)


def svg_path(start: np.ndarray, steps: list, closed: bool) -> str:
    """SVG path data from `start` through the (piece, end point) steps; a closed path ends on
    its first point exactly and with ``Z``."""

    def num(v: float) -> str:
        return repr(float(v))

    def xy(p: np.ndarray) -> str:
        return f"{num(p[0])} {num(p[1])}"

    parts = [f"M {xy(start)}"]
    for i, (piece, point) in enumerate(steps):
        point = start if closed and i == len(steps) - 1 else point
        kind = piece[0]
        if kind == "L":
            parts.append(f"L {xy(point)}")
        elif kind == "A":
            _, rx, ry, rotation, sweep = piece
            parts.append(f"A {num(rx)} {num(ry)} {num(rotation)} 0 {sweep} {xy(point)}")
        elif kind == "Q":
            parts.append(f"Q {xy(piece[1])} {xy(point)}")
        else:
            parts.append(f"C {xy(piece[1])} {xy(piece[2])} {xy(point)}")
    if closed:
        parts.append("Z")
    return " ".join(parts)
