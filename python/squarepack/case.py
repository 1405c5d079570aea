"""A meshing problem, read from a `squarepack-case/1` file or built in code."""

from __future__ import annotations

import json
import math
import os
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np

from . import _core
from ._core import InputError

LoopLike = Union[np.ndarray, Sequence[Sequence[float]], dict, str, Any]
SizeLike = Union[float, int, str, dict, Callable[..., Any]]
DirectionLike = Union[str, float, int, dict, Sequence[Any], Callable[..., Any]]

#: Nodes across the domain of the probe that finds the smallest size of a callable.
PROBE_NODES = 256
#: Grid nodes per smallest size when a callable is sampled (as the core does for expressions).
NODES_PER_SIZE = 2.0


class Case:
    """A 2D domain, a node-spacing field d(x) and a direction field v(x).

    outer, holes: loops, each an (n, 2) array of polygon vertices, ``{"circle": {...}}``,
        ``{"svg": "M ... Z"}``, an SVG path string, or a shapely Polygon for ``outer`` (its
        interiors become holes).
    size: the target edge length of the output mesh: a number, an expression string in x and y
        (``"0.01 + 0.05*x"``), a callable ``f(x, y) -> array`` evaluated on numpy arrays,
        ``(meshio_mesh, "array")`` (a point or cell array of a previous analysis), or a grid
        ``(xs, ys, values[ny, nx])``.
    direction: ``"boundary"``, an angle in degrees, a pair of expression strings (a vector
        field), a list of ``(x, y, degrees)`` samples, a callable ``f(x, y)`` returning
        angles in degrees or a pair ``(vx, vy)`` of arrays, ``(meshio_mesh, "array")`` (a
        vector or symmetric-tensor array; see :mod:`squarepack.fields_io`), or a grid
        ``(xs, ys, values)`` of angles in degrees (ny, nx) or vectors/tensors (ny, nx, k).
    mesh: ``"all-quad"`` (default) or ``"quad-dominant"``.
    """

    def __init__(
        self,
        outer: LoopLike,
        holes: Sequence[LoopLike] = (),
        size: SizeLike = 0.05,
        direction: DirectionLike = "boundary",
        mesh: str = "all-quad",
        name: str = "case",
        description: str = "",
    ) -> None:
        holes = list(holes)
        size = _field_object(size, "size")
        direction = _field_object(direction, "direction")
        if _is_shapely_polygon(outer):
            holes = [np.asarray(r.coords)[:-1] for r in outer.interiors] + holes
            outer = np.asarray(outer.exterior.coords)[:-1]
        self._size_fn = size if callable(size) else None
        self._direction_fn = direction if callable(direction) else None
        doc = {
            "format": "squarepack-case/1",
            "name": name,
            "description": description,
            "domain": {"outer": _loop_spec(outer, "outer"), "holes": [_loop_spec(h, f"holes[{k}]") for k, h in enumerate(holes)]},
            "size": 1.0 if self._size_fn else _size_spec(size),
            "direction": {"angle": 0} if self._direction_fn else _direction_spec(direction),
            "mesh": mesh,
        }
        self._core = _core.CoreCase.from_json(json.dumps(doc), name)
        if self._size_fn is not None:
            self._core = _sample_size(self._core, self._size_fn)
        if self._direction_fn is not None:
            self._core = _sample_direction(self._core, self._direction_fn)

    @classmethod
    def _from_core(cls, core: "_core.CoreCase") -> "Case":
        case = cls.__new__(cls)
        case._core = core
        case._size_fn = None
        case._direction_fn = None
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


def load_case(path: Union[str, os.PathLike]) -> Case:
    """Read a `squarepack-case/1` JSON file; errors name the file and the key."""
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise InputError(f"{path}: cannot read the case file: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise InputError(f"{path}: the case file is not UTF-8 text ({e.reason})") from None
    core = _core.CoreCase.from_json(text, path)
    return Case._from_core(_resolve_file_fields(core, path))


def _resolve_file_fields(core: "_core.CoreCase", case_path: str) -> "_core.CoreCase":
    """Read `{"file": ..., "array": ...}` size and direction fields (paths relative to the case
    file) and put them on the core's background grid; errors name the case file."""
    from .fields_io import read_field

    base = os.path.dirname(os.path.abspath(case_path))
    for kind, spec, sample in (
        ("size", core.size_file(), _sample_size),
        ("direction", core.direction_file(), _sample_direction),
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
    """``(meshio.Mesh, "array")`` and ``(xs, ys, values)`` grids become callables (MeshField)."""
    if not isinstance(spec, tuple):
        return spec
    from . import fields_io

    if len(spec) == 2 and isinstance(spec[1], str) and hasattr(spec[0], "points") and hasattr(spec[0], "cells"):
        return fields_io.field_from_mesh(spec[0], spec[1], kind)
    if len(spec) == 3 and not isinstance(spec[2], str) and np.ndim(spec[2]) >= 2:
        return fields_io.field_from_grid(spec[0], spec[1], spec[2], kind)
    return spec


def _is_shapely_polygon(obj: Any) -> bool:
    return type(obj).__name__ == "Polygon" and hasattr(obj, "exterior")


def _loop_spec(loop: LoopLike, where: str) -> Any:
    if isinstance(loop, dict):
        return loop
    if isinstance(loop, str):
        return {"svg": loop}
    pts = np.asarray(loop, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InputError(f"{where}: a polygon loop must be an (n, 2) array of points, got shape {pts.shape}")
    if len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
        pts = pts[:-1]
    # Non-finite numbers are not JSON: send them as strings so the core names them.
    return {"polygon": [[_num(x), _num(y)] for x, y in pts]}


def _num(v: float) -> Any:
    return float(v) if math.isfinite(v) else str(v)


def _size_spec(size: SizeLike) -> Any:
    if isinstance(size, bool):
        raise InputError("size: must be a number, an expression string or a callable")
    if isinstance(size, (int, float)):
        return _num(float(size))
    if isinstance(size, str):
        return {"expr": size}
    if isinstance(size, dict):
        return size
    raise InputError(f"size: must be a number, an expression string or a callable, got {type(size).__name__}")


def _direction_spec(direction: DirectionLike) -> Any:
    if isinstance(direction, str):
        return direction
    if isinstance(direction, bool):
        raise InputError("direction: a boolean is not a direction")
    if isinstance(direction, (int, float)):
        return {"angle": _num(float(direction))}
    if isinstance(direction, dict):
        return direction
    seq = list(direction)
    if len(seq) == 2 and all(isinstance(e, str) for e in seq):
        return {"vector_expr": seq}
    return {"samples": [[_num(float(v)) for v in s] for s in seq]}


def _domain_extent(core: "_core.CoreCase") -> float:
    x0, y0, h, nx, ny = core.field_grid(1e300)
    return max(nx, ny) * h


def _evaluate(fn: Callable[..., Any], grid: tuple, what: str) -> Any:
    x0, y0, h, nx, ny = grid
    xs = x0 + h * np.arange(nx)
    ys = y0 + h * np.arange(ny)
    X, Y = np.meshgrid(xs, ys)
    try:
        return fn(X, Y)
    except Exception as e:  # the user's code: report it as their input's problem
        raise InputError(f"{what}: the callable failed on a grid of points: {type(e).__name__}: {e}") from e


def _as_grid_values(v: Any, shape: tuple, what: str) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(v, dtype=float), shape)
    return np.ascontiguousarray(arr)


def _sample_size(core: "_core.CoreCase", fn: Callable[..., Any]) -> "_core.CoreCase":
    probe = core.field_grid(_domain_extent(core) / PROBE_NODES)
    v = _as_grid_values(_evaluate(fn, probe, "size"), (probe[4], probe[3]), "size")
    good = v[np.isfinite(v) & (v > 0)]
    if good.size == 0:
        raise InputError("size: the callable gives no finite positive value over the domain")
    grid = core.field_grid(float(good.min()) / NODES_PER_SIZE)
    v = _as_grid_values(_evaluate(fn, grid, "size"), (grid[4], grid[3]), "size")
    return core.with_size_grid(grid[0], grid[1], grid[2], v)


#: As the core does for vector expressions: a vector shorter than this fraction of the largest
#: vanishes, and more than this many vanishing grid nodes inside the domain make a region.
VANISHING_FRACTION = 1e-9
VANISHING_REGION_NODES = 4


def _refuse_vanishing(core: "_core.CoreCase", grid: tuple, magnitude: np.ndarray) -> None:
    """A vector callable that vanishes over a region of the domain defines no direction there."""
    x0, y0, h, nx, ny = grid
    if not np.all(np.isfinite(magnitude)):
        return  # the non-finite check below names it
    small = magnitude <= VANISHING_FRACTION * float(magnitude.max(initial=0.0))
    if small.sum() <= VANISHING_REGION_NODES:
        return
    jj, ii = np.nonzero(small)
    xs, ys = x0 + h * ii, y0 + h * jj
    # Only vanishing inside the domain counts: ask the core's domain (a constant direction is
    # enough to build it).
    probe = _core.prepare(core.with_direction_grid(x0, y0, h, np.zeros((ny, nx))), None)
    inside = np.asarray(probe.contains(np.ascontiguousarray(xs, float), np.ascontiguousarray(ys, float)))
    if inside.sum() > VANISHING_REGION_NODES:
        k = int(np.argmax(inside))
        raise InputError(
            f"direction field: the callable's vector vanishes over a region around "
            f"({xs[k]:.6f}, {ys[k]:.6f}) ({int(inside.sum())} grid nodes), where no direction is defined"
        )


def _sample_direction(core: "_core.CoreCase", fn: Callable[..., Any]) -> "_core.CoreCase":
    grid = core.field_grid(_domain_extent(core) / 400)
    out = _evaluate(fn, grid, "direction")
    shape = (grid[4], grid[3])
    if isinstance(out, tuple) and len(out) == 2:
        vx = _as_grid_values(out[0], shape, "direction")
        vy = _as_grid_values(out[1], shape, "direction")
        _refuse_vanishing(core, grid, np.hypot(vx, vy))
        angle = np.arctan2(vy, vx)
    else:
        angle = np.radians(_as_grid_values(out, shape, "direction"))
    if not np.all(np.isfinite(angle)):
        raise InputError("direction: the callable gives non-finite values")
    return core.with_direction_grid(grid[0], grid[1], grid[2], np.ascontiguousarray(angle))
