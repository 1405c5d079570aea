"""A meshing problem, read from a `squarepack-case/1` file or built in code."""

from __future__ import annotations

import json
import math
import numbers
import os
import re
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np

from . import _core
from ._core import InputError

LoopLike = Union[np.ndarray, Sequence[Sequence[float]], dict, str, Any]
SizeLike = Union[float, int, str, dict, Callable[..., Any]]
DirectionLike = Union[str, float, int, dict, Sequence[Any], Callable[..., Any]]
MetricLike = Union[Sequence[Union[float, str]], dict, tuple, Callable[..., Any]]

#: The size and direction a case has when it gives neither (nor a metric).
DEFAULT_SIZE = 0.05
DEFAULT_DIRECTION = "boundary"


class _Unset:
    """The default of ``Case``'s size and direction: not given (None is a value, refused)."""

    def __repr__(self) -> str:
        return "unset"


_UNSET: Any = _Unset()

class Case:
    """A 2D domain, a node-spacing field d(x) and a direction field v(x).

    outer, holes: loops, each an (n, 2) array of polygon vertices, ``{"circle": {...}}``,
        ``{"svg": "M ... Z"}``, an SVG path string, or a shapely geometry: a Polygon (for
        ``outer`` its interiors become holes; for a hole its exterior is used), a
        MultiPolygon (for ``outer``: of one part, that part; of several, one region per part,
        named ``region_1``, ``region_2``, ..., sharing the curves where they touch; for a hole:
        one hole per part), or a LinearRing.
    size: the target edge length of the output mesh: a number, an expression string in x and y
        (``"0.01 + 0.05*x"``), a callable ``f(x, y) -> array`` evaluated on numpy arrays,
        ``(meshio_mesh, "array")`` (a point or cell array of a previous analysis), or a grid
        ``(xs, ys, values[ny, nx])``; default 0.05. Or two lengths, ``{"along": A, "across":
        B}`` (each a number > 0 or an expression string): rectangles A long in the direction
        and B across it; the direction must then be an angle or a pair of expressions (a
        vector, taken as given, not folded into a cross).
    direction: ``"boundary"`` (default), an angle in degrees, a pair of expression strings (a vector
        field), a list of ``(x, y, degrees)`` samples, a callable ``f(x, y)`` returning
        angles in degrees or a pair ``(vx, vy)`` of arrays, ``(meshio_mesh, "array")`` (a
        vector or symmetric-tensor array; see :mod:`squarepack.fields_io`), or a grid
        ``(xs, ys, values)`` of angles in degrees (ny, nx) or vectors/tensors (ny, nx, k).
    metric: an anisotropic size instead of ``size`` and ``direction`` (leave both out): the
        symmetric positive definite tensor M = [[mxx, mxy], [mxy, myy]] whose eigenvalues are
        1/h², h the edge length wanted along each eigenvector (an edge e is on target when
        √(eᵀ M e) = 1; Gmsh's and MMG's convention), in the case's coordinates and units. A
        callable ``f(x, y) -> (mxx, myy, mxy)`` on numpy arrays, ``(meshio_mesh, "array")``
        (a 3, 4, 6 or 9-component tensor array, see :mod:`squarepack.fields_io`), a grid
        ``(xs, ys, values[ny, nx, k])``, or a list of three numbers or expression strings.
        Not with ``boundary_layers`` or several regions (the core refuses them).
    mesh: ``"all-quad"`` (default) or ``"quad-dominant"``.
    corners: which polygon vertices (and joins of SVG path segments) are corners, each with
        a node of its own: a feature angle in degrees, in (0, 180) — a corner where the
        boundary turns by more than it; ``None`` for the default, 30 — or ``"all"`` (every
        polygon vertex). Between corners a polygon is one smooth boundary curve, its nodes
        placed by the size field, so a finely sampled outline meshes as the curve it samples.
    boundary_layers: structured rows of quads along walls (a case of one face), a list of dicts
        as the case file's ``"boundary_layers"`` holds them, e.g. ``[{"loop": "hole_1",
        "first": 0.001, "growth": 1.2, "layers": 15}]``: ``loop`` ``"outer"`` or
        ``"hole_N"``, ``first`` the first row's height, ``growth`` the ratio of successive
        heights (≥ 1), ``layers`` a count ≥ 1 or ``"until isotropic"``. The core checks each
        entry and names it; ``None`` (default) for none.
    """

    def __init__(
        self,
        outer: LoopLike,
        holes: Sequence[LoopLike] = (),
        size: SizeLike = _UNSET,
        direction: DirectionLike = _UNSET,
        mesh: str = "all-quad",
        name: str = "case",
        description: str = "",
        corners: Union[float, str, None] = None,
        boundary_layers: Optional[Sequence[dict]] = None,
        metric: Optional[MetricLike] = None,
    ) -> None:
        rule = None if corners is None else corners_override(corners)
        layers = None if boundary_layers is None else _boundary_layers_spec(boundary_layers)
        doc: dict = {"name": name, "description": description, "mesh": mesh}
        self._size_fn = self._direction_fn = self._metric_fn = None
        if metric is not None:
            for key, given in (("size", size), ("direction", direction)):
                if given is not _UNSET:
                    raise InputError(
                        f"metric: a metric gives both the size and the direction; leave {key} out "
                        f"(got {key}={given!r})"
                    )
            metric = _field_object(metric, "metric")
            self._metric_fn = metric if callable(metric) else None
            doc["metric"] = [1.0, 1.0, 0.0] if self._metric_fn else _metric_spec(metric)
        else:
            size = _field_object(DEFAULT_SIZE if size is _UNSET else size, "size")
            direction = _field_object(DEFAULT_DIRECTION if direction is _UNSET else direction, "direction")
            self._size_fn = size if callable(size) else None
            self._direction_fn = direction if callable(direction) else None
            doc["size"] = 1.0 if self._size_fn else _size_spec(size)
            doc["direction"] = {"angle": 0} if self._direction_fn else _direction_spec(direction)
        if _geom_type(outer) == "MultiPolygon" and len(outer.geoms) > 1:
            # Several parts are several regions, sharing the curves where they touch.
            if len(list(holes)):
                raise InputError("holes: a MultiPolygon of several regions carries its holes as interiors")
            from .regions import regions_document

            doc["format"] = "squarepack-case/2"
            doc["curves"], doc["regions"] = regions_document(outer)
        else:
            outer_spec, hole_specs = _domain_loops(outer, holes)
            doc["format"] = "squarepack-case/1"
            doc["domain"] = {"outer": outer_spec, "holes": hole_specs}
        if rule is not None:
            _set_corners(doc, rule)
        if layers is not None:
            doc["boundary_layers"] = layers
        self._core = _core.CoreCase.from_json(json.dumps(doc), name)
        if self._size_fn is not None:
            self._core = _sample_size(self._core, self._size_fn)
        if self._direction_fn is not None:
            self._core = _sample_direction(self._core, self._direction_fn)
        if self._metric_fn is not None:
            self._core = _sample_metric(self._core, self._metric_fn)

    @classmethod
    def _from_core(cls, core: "_core.CoreCase") -> "Case":
        case = cls.__new__(cls)
        case._core = core
        case._size_fn = None
        case._direction_fn = None
        case._metric_fn = None
        return case

    @property
    def name(self) -> str:
        return self._core.name

    @property
    def description(self) -> str:
        return self._core.description

    @property
    def mesh_kind(self) -> str:
        return self._core.mesh

    def __repr__(self) -> str:
        return f"Case({self.name!r}, mesh={self.mesh_kind!r})"


def load_case(
    path: Union[str, os.PathLike],
    size: Union[float, str, dict, None] = None,
    direction: Union[float, str, Sequence[str], dict, None] = None,
    regions: Optional[str] = None,
    corners: Union[float, str, None] = None,
) -> Case:
    """Read a case file (`squarepack-case/1` or `/2`, or a DXF drawing); errors name the file and the key.

    A path ending in ``.dxf`` is a drawing (see :func:`squarepack.dxf.read_dxf`): its closed
    outlines are the domain, ``size`` is then required and ``direction`` defaults to
    ``"boundary"``. With ``regions="layers"`` the drawing is a case of several regions instead,
    each area its curves enclose a region named by its layer (see
    :func:`squarepack.dxf_regions.read_dxf_regions`). A case file's domain may name a drawing,
    ``{"dxf": "part.dxf", "layers": [...], "tolerance": t}``, relative to the case file, and a
    format-2 case its regions, ``"regions": {"dxf": "part.dxf", "layers": {"PLY": {"size": ...}}}``.

    size, direction: when given, replace the file's fields, to try other fields without
        editing the file, in the syntax of the command line's ``--size`` and ``--direction``:
        ``size`` a number > 0 or a string holding a number or an expression in x and y
        (``"0.01 + 0.05*x"``); ``direction`` ``"boundary"``, an angle in degrees (a number or
        a string holding one), ``"VX, VY"`` (a string of two expressions in x and y, split at
        the comma outside parentheses) or a pair of such strings. A dict is taken as the case
        file would hold the field. A bad value raises an InputError naming ``size`` or
        ``direction``. The file is still read and checked whole, its own fields included.
        (For a callable or a mesh field, build a :class:`Case`.)
    corners: when given, replaces the file's ``"corners"`` (as ``--corners``): a feature angle
        in degrees in (0, 180) (a number or a string holding one) or ``"all"``.
    """
    path = os.fspath(path)
    overrides = {}
    if size is not None:
        overrides["size"] = size_override(size)
    if direction is not None:
        overrides["direction"] = direction_override(direction)
    if regions not in (None, "layers"):
        raise InputError(f"regions: must be 'layers' (one region per area, named by its layer) or None, got {regions!r}")
    rule = None if corners is None else corners_override(corners)
    if path.lower().endswith(".dxf"):
        if rule is not None:
            overrides["corners"] = rule
        return _drawing_case(path, overrides, regions)
    if regions is not None:
        raise InputError(f"{path}: regions='layers' is for a DXF drawing; a case file says what its regions are")
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise InputError(f"{path}: cannot read the case file: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise InputError(f"{path}: the case file is not UTF-8 text ({e.reason})") from None
    text = _resolve_drawing_domain(text, path)
    core = _core.CoreCase.from_json(text, path)
    if overrides or rule is not None:
        # The core has read the file strictly (one object, no key twice), so Python's reader
        # sees the same document.
        doc = json.loads(text.lstrip("\ufeff"))
        doc.update(overrides)
        if rule is not None:
            _set_corners(doc, rule)
        core = _core.CoreCase.from_json(json.dumps(doc), path)
    return Case._from_core(_resolve_file_fields(core, path))


def _drawing_case(path: str, overrides: dict, regions: Optional[str] = None) -> Case:
    """A DXF drawing meshed as it is: its outlines (or, with regions="layers", its areas as
    regions named by their layers), the size given (a drawing has none) and the direction
    given or "boundary"."""
    if "size" not in overrides:
        raise InputError(f"{path}: a drawing has no size field; give the edge length (size=, or --size)")
    if regions == "layers":
        from .dxf_regions import read_dxf_regions

        drawn: Any = read_dxf_regions(path)
        shape = {"format": "squarepack-case/2", **drawn}
    else:
        from .dxf import read_dxf

        drawn = read_dxf(path)
        shape = {"format": "squarepack-case/1", "domain": dict(drawn)}
    units = f"lengths in {drawn.units} as drawn" if drawn.units else "no units in its header"
    doc = {
        **shape,
        "name": os.path.splitext(os.path.basename(path))[0] or "drawing",
        "description": f"the drawing {path} ({units})",
        "size": overrides["size"],
        "direction": overrides.get("direction", "boundary"),
    }
    if "corners" in overrides:
        _set_corners(doc, overrides["corners"])
    return Case._from_core(_core.CoreCase.from_json(json.dumps(doc), path))


#: The keys of a domain drawn in a DXF file, `{"dxf": "part.dxf", "layers": [...]}`.
_DRAWING_KEYS = ("dxf", "layers", "tolerance", "corners")


def _resolve_drawing_domain(text: str, case_path: str) -> str:
    """A case whose domain names a drawing, with the drawing's loops put in its place (the
    file relative to the case file's folder); any other text is returned as it is, for the
    core to read (and to name its errors, malformed JSON included, by line and column)."""
    try:
        doc = json.loads(text.lstrip("\ufeff"), object_pairs_hook=_refuse_duplicate_keys)
    except (ValueError, _DuplicateKey):
        return text
    if isinstance(doc, dict) and isinstance(doc.get("regions"), dict) and "dxf" in doc["regions"]:
        return _resolve_drawing_regions(doc, case_path)
    domain = doc.get("domain") if isinstance(doc, dict) else None
    if not (isinstance(domain, dict) and "dxf" in domain):
        return text
    unknown = [k for k in domain if k not in _DRAWING_KEYS]
    if unknown:
        raise InputError(
            f"{case_path}: domain: unknown key {unknown[0]!r} beside 'dxf' (a drawn domain has "
            f"the keys {', '.join(_DRAWING_KEYS)})"
        )
    file, layers, tolerance = domain["dxf"], domain.get("layers"), domain.get("tolerance")
    if not isinstance(file, str) or not file.strip():
        raise InputError(f"{case_path}: domain.dxf: must be the path of a DXF file, got {file!r}")
    if layers is not None and not (isinstance(layers, list) and all(isinstance(n, str) for n in layers) and layers):
        raise InputError(f"{case_path}: domain.layers: must be a non-empty list of layer names, got {layers!r}")
    if tolerance is not None and (isinstance(tolerance, bool) or not isinstance(tolerance, numbers.Real)
                                  or not tolerance >= 0):
        raise InputError(f"{case_path}: domain.tolerance: must be a number ≥ 0, got {tolerance!r}")
    from .dxf import read_dxf

    drawing = os.path.join(os.path.dirname(os.path.abspath(case_path)), file)
    try:
        doc["domain"] = dict(read_dxf(drawing, layers=layers, tolerance=tolerance))
    except InputError as e:
        raise InputError(f"{case_path}: domain.dxf: {e}") from None
    if "corners" in domain:
        doc["domain"]["corners"] = domain["corners"]  # the core checks it, naming domain.corners
    return json.dumps(doc)


#: The keys of regions drawn in a DXF file, `"regions": {"dxf": "part.dxf", "layers": ...}`.
_DRAWN_REGIONS_KEYS = ("dxf", "layers", "tolerance", "embedded")

#: What a layer of drawn regions may set for its regions.
_LAYER_KEYS = ("size", "direction")


def _resolve_drawing_regions(doc: dict, case_path: str) -> str:
    """A format-2 case whose regions are a drawing's areas, with the drawing's curves and
    regions in place, each region given the size and direction its layer sets."""
    where = f"{case_path}: regions"
    spec = doc["regions"]
    unknown = [k for k in spec if k not in _DRAWN_REGIONS_KEYS]
    if unknown:
        raise InputError(f"{where}: unknown key {unknown[0]!r} beside 'dxf' (drawn regions have the "
                         f"keys {', '.join(_DRAWN_REGIONS_KEYS)})")
    if "curves" in doc:
        raise InputError(f"{case_path}: curves: regions drawn in a DXF file bring their own curves")
    file, layers, tolerance = spec["dxf"], spec.get("layers"), spec.get("tolerance")
    embedded = spec.get("embedded", [])
    if not isinstance(file, str) or not file.strip():
        raise InputError(f"{where}.dxf: must be the path of a DXF file, got {file!r}")
    if not (isinstance(embedded, list) and all(isinstance(n, str) for n in embedded)):
        raise InputError(f"{where}.embedded: must be a list of layer names, got {embedded!r}")
    fields: dict = {}
    if isinstance(layers, dict) and layers:
        for layer, own in layers.items():
            if not isinstance(own, dict) or any(k not in _LAYER_KEYS for k in own):
                raise InputError(f"{where}.layers.{layer}: must be an object of {' and '.join(_LAYER_KEYS)} "
                                 f"(the fields of the layer's regions), got {own!r}")
            fields[layer.lower()] = own
        names = list(layers)
    elif layers is None or (isinstance(layers, list) and layers and all(isinstance(n, str) for n in layers)):
        names = layers
    else:
        raise InputError(f"{where}.layers: must be a non-empty list of layer names, or an object of "
                         f"layer name → {{size, direction}}, got {layers!r}")
    if tolerance is not None and (isinstance(tolerance, bool) or not isinstance(tolerance, numbers.Real)
                                  or not tolerance >= 0):
        raise InputError(f"{where}.tolerance: must be a number ≥ 0, got {tolerance!r}")
    from .dxf_regions import read_dxf_regions

    drawing = os.path.join(os.path.dirname(os.path.abspath(case_path)), file)
    try:
        drawn = read_dxf_regions(drawing, layers=names, tolerance=tolerance, embedded=embedded)
    except InputError as e:
        raise InputError(f"{where}.dxf: {e}") from None
    for region in drawn["regions"]:
        region.update(fields.get(drawn.layer_of[region["name"]].lower(), {}))
    doc["curves"], doc["regions"] = drawn["curves"], drawn["regions"]
    if "embedded" in drawn:
        own = doc.setdefault("embedded", {})
        if isinstance(own, dict):  # (anything else the core refuses, naming it)
            own["curves"] = [*own.get("curves", []), *drawn["embedded"]["curves"]]
    return json.dumps(doc)


class _DuplicateKey(Exception):
    pass


def _refuse_duplicate_keys(pairs: list) -> dict:
    keys = [k for k, _ in pairs]
    if len(set(keys)) != len(keys):
        raise _DuplicateKey  # the core names it, with its line and column
    return dict(pairs)


_CORNERS_FORM = '"corners" must be a feature angle in degrees, finite and in (0, 180), or "all"'


def corners_override(value: Union[float, str]) -> Union[float, str]:
    """The case's "corners" for a ``corners`` given to :class:`Case` or :func:`load_case` (or
    ``--corners``): ``"all"`` or a feature angle in degrees (a number or a string holding
    one), checked here so that a bad value is named as ``corners``."""
    if isinstance(value, str):
        if value.strip() == "all":
            return "all"
        try:
            angle = float(value)
        except ValueError:
            raise InputError(f"corners: {_CORNERS_FORM}; got {value!r}") from None
    elif isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):
        angle = float(value)
    else:
        raise InputError(f"corners: {_CORNERS_FORM}; got {value!r}")
    if not (math.isfinite(angle) and 0.0 < angle < 180.0):
        raise InputError(f"corners: {_CORNERS_FORM}; got {value!r}")
    return angle


def _set_corners(doc: dict, rule: Union[float, str]) -> None:
    """Put a corner rule where the document's format keeps it: in the domain of format 1, at
    the top of format 2 (whose curves are its domain)."""
    if doc.get("format") == "squarepack-case/2":
        doc["corners"] = rule
    elif isinstance(doc.get("domain"), dict):
        doc["domain"]["corners"] = rule


def size_override(value: Union[float, str, dict]) -> Any:
    """The case file's "size" for a ``size`` given to :func:`load_case` (or ``--size``):
    checked, so a typo is named as ``size``, not as the file's."""
    if isinstance(value, str):
        try:
            number = float(value)
        except ValueError:
            spec: Any = {"expr": value}
        else:
            spec = _positive_size(number, value)
    elif isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):
        spec = _positive_size(float(value), value)
    elif isinstance(value, dict):
        spec = _anisotropic_size(value) if _is_along_across(value) else value
    else:
        raise InputError(f"size: must be a number > 0 or an expression string, got {value!r}")
    _compile_on_unit_square("size", spec)
    return spec


def _positive_size(number: float, given: Any) -> float:
    if not (number > 0 and math.isfinite(number)):
        raise InputError(f"size: must be > 0, got {given}")
    return number


def direction_override(value: Union[float, str, Sequence[str], dict]) -> Any:
    """The case file's "direction" for a ``direction`` given to :func:`load_case` (or
    ``--direction``): checked, so a typo is named as ``direction``, not as the file's."""
    if isinstance(value, str):
        spec = _direction_text(value)
    elif isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):
        spec = _angle(float(value), value)
    elif isinstance(value, dict):
        spec = value
    elif isinstance(value, (list, tuple)) and len(value) == 2 and all(isinstance(e, str) for e in value):
        spec = {"vector_expr": [e.strip() for e in value]}
    else:
        raise InputError(f"direction: {_DIRECTION_FORMS}, got {value!r}")
    _compile_on_unit_square("direction", spec)
    return spec


_DIRECTION_FORMS = (
    "must be 'boundary', an angle in degrees or a vector 'VX, VY' of two expressions in x and y"
)


def _direction_text(text: str) -> Any:
    if text.strip() == "boundary":
        return "boundary"
    try:
        degrees = float(text)
    except ValueError:
        parts = [p.strip() for p in _split_top_level(text)]
        if len(parts) != 2 or not all(parts):
            raise InputError(f"direction: {_DIRECTION_FORMS}, got {text!r}") from None
        return {"vector_expr": parts}
    return _angle(degrees, text)


def _angle(degrees: float, given: Any) -> dict:
    if not math.isfinite(degrees):
        raise InputError(f"direction: must be a finite angle in degrees, got {given}")
    return {"angle": degrees}


def _split_top_level(text: str) -> list[str]:
    """Split at the commas outside parentheses: "atan2(y, x), 1" is two expressions."""
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    return [*parts, text[start:]]


def _compile_on_unit_square(field: str, spec: Any) -> None:
    """Build a case of a unit square with this size or direction, so that an expression that
    does not parse is named by ``field`` before any file is read."""
    two_lengths = field == "size" and isinstance(spec, dict) and _is_along_across(spec)
    doc = {
        "format": "squarepack-case/1",
        "name": "probe",
        "domain": {"outer": {"polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]}, "holes": []},
        "size": spec if field == "size" else 1.0,
        # Two lengths need a direction that is given, not the boundary's.
        "direction": spec if field == "direction" else ({"angle": 0} if two_lengths else "boundary"),
    }
    try:
        _core.CoreCase.from_json(json.dumps(doc), "probe")
    except InputError as e:
        msg = re.sub(rf"^probe: {field}[^:]*: ", "", str(e))
        raise InputError(f"{field}: is not a valid {field}: {msg}") from None


def _resolve_file_fields(core: "_core.CoreCase", case_path: str) -> "_core.CoreCase":
    """Read `{"file": ..., "array": ...}` size, direction and metric fields (paths relative to
    the case file) and put them on the core's background grid; errors name the case file."""
    from .fields_io import read_field

    base = os.path.dirname(os.path.abspath(case_path))
    for kind, spec, sample in (
        ("size", core.size_file(), _sample_size),
        ("direction", core.direction_file(), _sample_direction),
        ("metric", core.metric_file(), _sample_metric),
    ):
        if spec is None:
            continue
        file, array = spec
        try:
            field = read_field(file, array, kind, relative_to=base)
        except InputError as e:
            raise InputError(f"{case_path}: {e}") from None
        core = sample(core, field)
    return core


def _field_object(spec: Any, kind: str) -> Any:
    """``(meshio.Mesh, "array")`` and ``(xs, ys, values)`` grids become callables (MeshField);
    ``kind``: "size", "direction" or "metric"."""
    if not isinstance(spec, tuple):
        return spec
    from . import fields_io

    if len(spec) == 2 and isinstance(spec[1], str) and hasattr(spec[0], "points") and hasattr(spec[0], "cells"):
        return fields_io.field_from_mesh(spec[0], spec[1], kind)
    if len(spec) == 3 and not isinstance(spec[2], str) and np.ndim(spec[2]) >= 2:
        return fields_io.field_from_grid(spec[0], spec[1], spec[2], kind)
    return spec


def _geom_type(obj: Any) -> Optional[str]:
    """A shapely geometry's type name ("Polygon", ...), None for anything else."""
    kind = getattr(obj, "geom_type", None)
    return kind if isinstance(kind, str) and hasattr(obj, "is_empty") else None


def _ring(coords: Any, where: str) -> np.ndarray:
    pts = np.asarray(coords, dtype=float)
    if pts.ndim != 2 or len(pts) < 3:
        raise InputError(f"{where}: the shapely ring is empty or has fewer than 3 points")
    return pts[:, :2]


def _domain_loops(outer: LoopLike, holes: Any) -> tuple[Any, list]:
    """The JSON loop specs of ``outer`` and ``holes``, shapely geometries unpacked."""
    kind = _geom_type(outer)
    outer_holes: list = []
    if kind == "MultiPolygon":
        parts = list(outer.geoms)
        if len(parts) != 1:
            raise InputError(
                f"outer: a MultiPolygon of {len(parts)} parts; several regions are not supported "
                f"yet (mesh each part as its own case, e.g. Case(multi.geoms[k], ...))"
            )
        outer, kind = parts[0], "Polygon"
    if kind == "Polygon":
        if outer.is_empty:
            raise InputError("outer: the shapely Polygon is empty")
        outer_holes = [_ring(r.coords, f"outer: interior {k}") for k, r in enumerate(outer.interiors)]
        outer = _ring(outer.exterior.coords, "outer: exterior")
    elif kind is not None and kind not in ("LinearRing", "LineString"):
        raise InputError(f"outer: a shapely {kind} is not a loop (give a Polygon)")
    if isinstance(holes, (str, dict)) or _geom_type(holes) is not None:
        raise InputError(f"holes: must be a list of loops, got one {type(holes).__name__} (wrap it in a list)")
    if isinstance(holes, np.ndarray) and holes.ndim == 2:
        raise InputError(f"holes: must be a list of loops, got one array of shape {holes.shape} (wrap it in a list)")
    try:
        given = list(holes)
    except TypeError:
        raise InputError(f"holes: must be a list of loops, got {type(holes).__name__}") from None
    specs = [_loop_spec(h, f"outer: interior {k}") for k, h in enumerate(outer_holes)]
    for k, hole in enumerate(given):
        where = f"holes[{k}]"
        kind = _geom_type(hole)
        if kind == "MultiPolygon":
            # Several parts are several holes.
            for m, part in enumerate(hole.geoms):
                specs.append(_loop_spec(_hole_exterior(part, f"{where}: part {m}"), f"{where}: part {m}"))
            continue
        if kind == "Polygon":
            hole = _hole_exterior(hole, where)
        elif kind is not None and kind not in ("LinearRing", "LineString"):
            raise InputError(f"{where}: a shapely {kind} is not a loop (give a Polygon)")
        specs.append(_loop_spec(hole, where))
    return _loop_spec(outer, "outer"), specs


def _hole_exterior(polygon: Any, where: str) -> np.ndarray:
    if polygon.is_empty:
        raise InputError(f"{where}: the shapely Polygon is empty")
    if len(polygon.interiors):
        raise InputError(
            f"{where}: the shapely Polygon has {len(polygon.interiors)} interiors; an island "
            f"inside a hole is not supported yet"
        )
    return _ring(polygon.exterior.coords, where)


def _loop_spec(loop: LoopLike, where: str) -> Any:
    if isinstance(loop, dict):
        return loop
    if isinstance(loop, str):
        return {"svg": loop}
    if _geom_type(loop) in ("LinearRing", "LineString"):
        loop = _ring(loop.coords, where)
    if loop is None or isinstance(loop, (bool, int, float)):
        raise InputError(f"{where}: a loop must be an (n, 2) array of points, a dict or an SVG path, got {loop!r}")
    try:
        pts = np.asarray(loop, dtype=float)
    except (TypeError, ValueError):
        raise InputError(
            f"{where}: a polygon loop must be an (n, 2) array of numbers; this "
            f"{type(loop).__name__} cannot be read as one"
        ) from None
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InputError(f"{where}: a polygon loop must be an (n, 2) array of points, got shape {pts.shape}")
    if len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
        pts = pts[:-1]
    # Non-finite numbers are not JSON: send them as strings so the core names them.
    return {"polygon": [[_num(x), _num(y)] for x, y in pts]}


def _num(v: float) -> Any:
    return float(v) if math.isfinite(v) else str(v)


def _boundary_layers_spec(given: Any) -> list:
    """The case file's "boundary_layers" for ``Case(boundary_layers=...)``: a list (or tuple)
    of entries, numpy scalars made plain so that they are JSON; what the entries hold is the
    core's to check, as it checks a case file's."""
    if not isinstance(given, (list, tuple)):
        raise InputError(
            f"boundary_layers: must be a list of dicts such as {{'loop': 'hole_1', 'first': 0.001, "
            f"'growth': 1.2, 'layers': 15}}, got {type(given).__name__}"
        )
    return [_json_value(entry, f"boundary_layers[{k}]") for k, entry in enumerate(given)]


def _json_value(value: Any, where: str) -> Any:
    """``value`` with numpy scalars and arrays as Python numbers and lists; anything JSON has no
    form for is an InputError naming ``where``."""
    if isinstance(value, np.generic):
        value = value.item()
    elif isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, dict):
        return {str(k): _json_value(v, f"{where}.{k}") for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_value(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, float):
        return _num(value)  # non-finite as a string, for the core to name
    if value is None or isinstance(value, (str, bool, int)):
        return value
    raise InputError(f"{where}: a {type(value).__name__} has no JSON form (give numbers and strings)")


def _size_spec(size: SizeLike) -> Any:
    if isinstance(size, (bool, np.bool_)):
        raise InputError("size: must be a number, an expression string or a callable")
    if isinstance(size, numbers.Real):
        return _num(float(size))
    if isinstance(size, str):
        return {"expr": size}
    if isinstance(size, dict):
        return _anisotropic_size(size) if _is_along_across(size) else size
    raise InputError(f"size: must be a number, an expression string or a callable, got {type(size).__name__}")


#: The keys of a size of two lengths, along and across the direction.
_ALONG_ACROSS = ("along", "across")


def _is_along_across(spec: dict) -> bool:
    return any(k in spec for k in _ALONG_ACROSS)


def _anisotropic_size(spec: dict) -> dict:
    """``{"along": A, "across": B}`` as the case file holds it: each length a number or an
    expression (a string, or ``{"expr": ...}`` as in the file), numpy numbers made plain; what
    they hold, and which keys, is the core's to check, naming ``size.along`` or ``size.across``."""
    out = dict(spec)
    for key in _ALONG_ACROSS:
        if callable(out.get(key)):
            raise InputError(
                f"size.{key}: a callable is not a length here (give a number or an expression "
                f"string, or metric=f(x, y) -> (mxx, myy, mxy) for lengths from code)"
            )
        if isinstance(out.get(key), str):
            out[key] = {"expr": out[key]}
    return _json_value(out, "size")


_METRIC_FORMS = (
    "must be a callable f(x, y) -> (mxx, myy, mxy), a (meshio.Mesh, 'array') pair, a grid "
    "(xs, ys, values[ny, nx, 3]) or a list of three numbers or expression strings [mxx, myy, mxy]"
)


def _metric_spec(metric: Any) -> Any:
    """The case file's "metric" for ``Case(metric=...)`` given as data: three numbers or
    expression strings (xx, yy, xy), or a dict as the case file holds it."""
    if isinstance(metric, dict):
        return _json_value(metric, "metric")
    if isinstance(metric, (str, bytes)) or not isinstance(metric, (list, tuple, np.ndarray)):
        raise InputError(f"metric: {_METRIC_FORMS}, got {type(metric).__name__}")
    parts = list(metric)
    if len(parts) != 3:
        raise InputError(f"metric: {_METRIC_FORMS}, got {len(parts)} items")
    out = []
    for name, part in zip(("mxx", "myy", "mxy"), parts):
        if isinstance(part, np.generic):
            part = part.item()
        if isinstance(part, str):
            out.append(part)
        elif isinstance(part, numbers.Real) and not isinstance(part, bool):
            out.append(_num(float(part)))  # non-finite as a string, for the core to name
        else:
            raise InputError(f"metric: {name} must be a number or an expression string, got {part!r}")
    return out


def _direction_spec(direction: DirectionLike) -> Any:
    if isinstance(direction, str):
        return direction
    if isinstance(direction, (bool, np.bool_)):
        raise InputError("direction: a boolean is not a direction")
    if isinstance(direction, numbers.Real):
        return {"angle": _num(float(direction))}
    if isinstance(direction, dict):
        return direction
    try:
        seq = list(direction)
    except TypeError:
        raise InputError(
            f"direction: must be 'boundary', an angle, a pair of expressions, a list of "
            f"(x, y, degrees) samples or a callable, got {type(direction).__name__}"
        ) from None
    if len(seq) == 2 and all(isinstance(e, str) for e in seq):
        return {"vector_expr": seq}
    return {"samples": [_sample(s, k) for k, s in enumerate(seq)]}


def _sample(s: Any, k: int) -> list:
    try:
        row = [float(v) for v in s]
    except (TypeError, ValueError):
        row = []
    if len(row) != 3:
        raise InputError(f"direction: samples[{k}] must be (x, y, degrees) numbers, got {s!r}")
    return [_num(v) for v in row]


def _grid_points(x0: float, y0: float, h: float, nx: int, ny: int) -> tuple[np.ndarray, np.ndarray]:
    xs = x0 + h * np.arange(nx)
    ys = y0 + h * np.arange(ny)
    return np.meshgrid(xs, ys)


def _call(fn: Callable[..., Any], X: np.ndarray, Y: np.ndarray, what: str) -> Any:
    try:
        return fn(X, Y)
    except Exception as e:  # the user's code: report it as their input's problem
        raise InputError(f"{what}: the callable failed on a grid of points: {type(e).__name__}: {e}") from e


def _as_grid_values(v: Any, shape: tuple, what: str) -> np.ndarray:
    """The callable's answer as float64 node values of `shape`; an InputError names `what`."""
    try:
        arr = np.asarray(v)
    except ValueError:  # ragged nested lists
        arr = np.asarray(None)
    if arr.dtype.kind not in "biuf":
        kind = "complex numbers" if arr.dtype.kind == "c" else f"{type(v).__name__} (dtype {arr.dtype})"
        raise InputError(
            f"{what}: the callable must return real numbers (an array like its x and y), got {kind}"
        )
    arr = arr.astype(float, copy=False)
    try:
        return np.ascontiguousarray(np.broadcast_to(arr, shape))
    except ValueError:
        raise InputError(
            f"{what}: the callable returned an array of shape {arr.shape} for points of shape {shape}"
        ) from None


def _sample_size(core: "_core.CoreCase", fn: Callable[..., Any]) -> "_core.CoreCase":
    """The core picks the grids (as for a size expression) and checks the values."""

    def evaluate(x0: float, y0: float, h: float, nx: int, ny: int) -> np.ndarray:
        X, Y = _grid_points(x0, y0, h, nx, ny)
        return _as_grid_values(_call(fn, X, Y, "size"), X.shape, "size")

    return core.with_size_callable(evaluate)


def _sample_metric(core: "_core.CoreCase", fn: Callable[..., Any]) -> "_core.CoreCase":
    """(mxx, myy, mxy) at the nodes of the grid the core picks, as an (ny, nx, 3) array; the
    core checks that each is finite and positive definite inside the domain."""

    def evaluate(x0: float, y0: float, h: float, nx: int, ny: int) -> np.ndarray:
        X, Y = _grid_points(x0, y0, h, nx, ny)
        out = _call(fn, X, Y, "metric")
        if isinstance(out, np.ndarray) and out.shape == X.shape + (3,):
            parts = [out[..., k] for k in range(3)]
        elif isinstance(out, (tuple, list, np.ndarray)) and len(out) == 3:
            parts = list(out)
        else:
            got = f"an array of shape {out.shape}" if isinstance(out, np.ndarray) else type(out).__name__
            raise InputError(
                f"metric: the callable must return (mxx, myy, mxy), three arrays like its x and y, "
                f"got {got}"
            )
        comps = [_as_grid_values(v, X.shape, f"metric ({n})") for v, n in zip(parts, ("mxx", "myy", "mxy"))]
        return np.ascontiguousarray(np.stack(comps, axis=-1))

    return core.with_metric_callable(evaluate)


def _sample_direction(core: "_core.CoreCase", fn: Callable[..., Any]) -> "_core.CoreCase":
    """Angles (degrees) or a pair (vx, vy) become vectors at the nodes of the grid the core
    picks (as for a vector expression); the core refuses non-finite and vanishing vectors."""

    def evaluate(x0: float, y0: float, h: float, nx: int, ny: int) -> np.ndarray:
        X, Y = _grid_points(x0, y0, h, nx, ny)
        out = _call(fn, X, Y, "direction")
        if isinstance(out, (tuple, list)) and len(out) == 2:
            vx = _as_grid_values(out[0], X.shape, "direction (vx)")
            vy = _as_grid_values(out[1], X.shape, "direction (vy)")
        elif isinstance(out, (tuple, list)):
            raise InputError(
                f"direction: the callable must return angles in degrees or a pair (vx, vy), "
                f"got a {type(out).__name__} of {len(out)} items"
            )
        else:
            theta = np.radians(_as_grid_values(out, X.shape, "direction"))
            vx, vy = np.cos(theta), np.sin(theta)
        return np.ascontiguousarray(np.stack([vx, vy], axis=-1))

    return core.with_direction_callable(evaluate)
