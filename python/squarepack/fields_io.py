"""Size, direction and metric fields from a previous analysis: a mesh file, a meshio mesh, or a
grid.

A field is read from a point or cell array of any mesh meshio reads, interpolated linearly on
the source mesh's triangles (quads and polygons are split), and taken from the nearest node of
the source mesh's boundary where a point lies outside it. The result is a :class:`MeshField`,
a callable ``f(x, y)`` that :class:`squarepack.Case` samples onto the core's background grid like
any other callable.

What an array may hold:

- size: one component per point or cell, finite and > 0.
- direction (a cross: only the direction modulo 90° counts):

  - a vector, 2 components, or 3 whose third (z) is zero everywhere (a 2D vector as VTK writes
    it);
  - a symmetric 2×2 tensor (stress, strain, ...), whose principal direction is used:
    3 components (xx, yy, xy) when the third is not zero everywhere, 4 (a flattened 2×2),
    6 (VTK's symmetric order xx, yy, zz, xy, yz, xz) or 9 (a flattened 3×3); the in-plane
    part is taken. The two principal directions of a symmetric tensor are perpendicular, so
    they are the same cross: the eigenvector of the largest \\|eigenvalue\\| and the other
    one give the same mesh direction.

  ``components="vector"`` or ``"tensor"`` (Python only) settles the 3-component case by hand.

- metric (an anisotropic size: a symmetric positive definite 2×2 tensor M whose eigenvalues are
  1/h², h the edge length wanted along the eigenvector): 3 components (xx, yy, xy), 4, 6 or 9,
  read as the direction's tensors are. Every node's (or cell's) tensor must be finite and
  positive definite (xx > 0 and xx·yy − xy² > 0); the first that is not is named with its index
  and coordinates. Each component is interpolated linearly: a convex combination of positive
  definite tensors is positive definite, so the interpolated metric is too.

Directions are interpolated as the cross's complex number (cos 4θ, sin 4θ), never as θ or as
the raw vector (v and −v, or v and its 90° rotation, would cancel). Points where the direction
is undefined (a zero vector, an isotropic tensor) contribute nothing.
"""

from __future__ import annotations

import os
from typing import Any, Optional, Sequence, Union

import numpy as np

from ._core import InputError

#: meshio cell types with a 2D extent, and how many leading nodes make their corners.
_CORNERS = {
    "triangle": 3,
    "triangle6": 3,
    "triangle7": 3,
    "quad": 4,
    "quad8": 4,
    "quad9": 4,
}
#: Grid and source points handled per block in the nearest-value search (memory bound).
_NEAREST_BLOCK = 4_000_000


#: The kinds of field a file can hold.
KINDS = ("size", "direction", "metric")


class MeshField:
    """A size, direction or metric field known at the nodes of a 2D triangulation.

    Calling it, ``f(x, y)`` on numpy arrays, gives the size (for ``kind="size"``), the cross
    angle in degrees (``kind="direction"``) or the tuple of arrays ``(mxx, myy, mxy)``
    (``kind="metric"``) at those points: linear on the triangles, the nearest boundary node's
    value outside them.
    """

    def __init__(
        self,
        kind: str,
        x: np.ndarray,
        y: np.ndarray,
        triangles: Optional[np.ndarray],
        values: np.ndarray,
        source: str = "field",
    ) -> None:
        _check_kind(kind)
        self.kind = kind
        self.source = source
        #: Node coordinates and the node values: (n,) sizes, (n, 2) (cos 4θ, sin 4θ) or
        #: (n, 3) metrics (xx, yy, xy).
        self.x = np.asarray(x, float)
        self.y = np.asarray(y, float)
        self.values = np.asarray(values, float)
        self._tri = None
        self._interp: list = []
        self._nearest = np.arange(len(self.x))
        if len(self.x) >= 3:
            self._build(triangles)

    def _build(self, triangles: Optional[np.ndarray]) -> None:
        import matplotlib.tri as mtri

        tri = None
        if triangles is not None and len(triangles):
            try:
                tri = mtri.Triangulation(self.x, self.y, triangles)
                tri.get_trifinder()
            except (ValueError, RuntimeError):
                tri = None  # overlapping or otherwise invalid: fall back to a Delaunay
        if tri is None:
            try:
                tri = mtri.Triangulation(self.x, self.y)
                tri.get_trifinder()
            except (ValueError, RuntimeError):
                return  # collinear points: nearest value everywhere
        self._tri = tri
        finder = tri.get_trifinder()
        cols = self.values.reshape(len(self.x), -1)
        self._interp = [
            mtri.LinearTriInterpolator(tri, cols[:, k], trifinder=finder)
            for k in range(cols.shape[1])
        ]
        nb = np.asarray(tri.neighbors)
        # Nodes of the edges that have no neighbouring triangle: the source mesh's boundary.
        t, k = np.nonzero(nb < 0)
        if len(t):
            tris = np.asarray(tri.triangles)
            self._nearest = np.unique(np.concatenate([tris[t, k], tris[t, (k + 1) % 3]]))

    def _representation(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Interpolated node values at the points: (m,) or (m, 2)."""
        shape = np.broadcast(x, y).shape
        px = np.broadcast_to(np.asarray(x, float), shape).ravel()
        py = np.broadcast_to(np.asarray(y, float), shape).ravel()
        cols = self.values.reshape(len(self.x), -1)
        out = np.empty((len(px), cols.shape[1]))
        outside = np.ones(len(px), bool)
        if self._interp:
            for k, f in enumerate(self._interp):
                v = f(px, py)
                out[:, k] = np.ma.getdata(v)
                if k == 0:
                    outside = np.ma.getmaskarray(v).copy()
        if outside.any():
            out[outside] = cols[_nearest(self.x, self.y, self._nearest, px[outside], py[outside])]
        return out.reshape(shape + ((cols.shape[1],) if self.values.ndim > 1 else ()))

    def __call__(self, x: Any, y: Any) -> Any:
        v = self._representation(x, y)
        if self.kind == "size":
            return v
        if self.kind == "metric":
            return v[..., 0], v[..., 1], v[..., 2]
        return np.degrees(np.arctan2(v[..., 1], v[..., 0]) / 4.0)

    def __repr__(self) -> str:
        return f"MeshField({self.kind!r}, {self.source!r}, {len(self.x)} nodes)"


def _nearest(
    x: np.ndarray, y: np.ndarray, candidates: np.ndarray, px: np.ndarray, py: np.ndarray
) -> np.ndarray:
    """Index (into x, y) of the nearest candidate node of each point, in memory-bounded blocks."""
    cx, cy = x[candidates], y[candidates]
    out = np.empty(len(px), np.int64)
    block = max(1, _NEAREST_BLOCK // max(1, len(candidates)))
    for s in range(0, len(px), block):
        dx = px[s : s + block, None] - cx[None, :]
        dy = py[s : s + block, None] - cy[None, :]
        out[s : s + block] = candidates[np.argmin(dx * dx + dy * dy, axis=1)]
    return out


# ---------------------------------------------------------------------------------------------
# Reading


def read_field(
    path: Union[str, os.PathLike],
    array: str,
    kind: str,
    *,
    relative_to: Optional[Union[str, os.PathLike]] = None,
    components: Optional[str] = None,
) -> MeshField:
    """Read a size, direction or metric field from a mesh file (any format meshio reads).

    path: the file; relative paths are taken from the directory ``relative_to`` (the case
        file's directory), else the current one.
    array: the name of a point or cell array in it.
    kind: ``"size"``, ``"direction"`` or ``"metric"``.
    components: for 3-component direction arrays, ``"vector"`` or ``"tensor"`` (default:
        a vector when the third component is zero everywhere, else the tensor xx, yy, xy).
    """
    path = os.fspath(path)
    full = (
        path
        if relative_to is None or os.path.isabs(path)
        else os.path.join(os.fspath(relative_to), path)
    )
    what = f"{kind}: {path}"
    if not os.path.isfile(full):
        raise InputError(f"{what}: no such file ({os.path.abspath(full)})")
    return field_from_mesh(_read_mesh(full, what), array, kind, components=components, source=path)


def _read_mesh(path: str, what: str) -> Any:
    """meshio.read, with its failures (which include printing and sys.exit) as an InputError."""
    import contextlib
    import io

    import meshio

    said = io.StringIO()
    try:
        with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
            return meshio.read(path)
    except (Exception, SystemExit) as e:  # noqa: BLE001 (meshio raises many types, or exits)
        lines = [ln.strip() for ln in said.getvalue().splitlines() if ln.strip()]
        detail = f"{type(e).__name__}: {e}" if not isinstance(e, SystemExit) else ""
        why = "; ".join(x for x in [*lines[-2:], detail] if x) or "unknown reason"
        raise InputError(f"{what}: meshio cannot read it ({why})") from None


def field_from_mesh(
    mesh: Any,
    array: str,
    kind: str,
    *,
    components: Optional[str] = None,
    source: str = "mesh",
) -> MeshField:
    """A :class:`MeshField` from a ``meshio.Mesh`` and the name of a point or cell array.

    A cell array's values are carried to the nodes as the area-weighted mean of the cells
    around each (of the interpolated representation: crosses, or a metric's components)."""
    _check_kind(kind)
    what = f"{kind}: {source}"
    points = np.asarray(mesh.points, float)
    if points.ndim != 2 or points.shape[1] < 2 or len(points) == 0:
        raise InputError(f"{what}: the mesh has no 2D points")
    corners = _corner_blocks(mesh)
    if array in mesh.point_data:
        raw = _as_rows(mesh.point_data[array], len(points), what, array)
        rep, _ = _representation(raw, kind, what, array, components, points)
        tris = np.concatenate(
            [np.zeros((0, 3), np.int64)] + [_split_cells(c, n)[0] for c, n in corners]
        )
        x, y, tris, rep = _dedupe(points[:, 0], points[:, 1], tris, rep)
        return MeshField(kind, x, y, tris, rep, source)
    if array in mesh.cell_data:
        rows, tris, owner, centres, offset = [], [], [], [], 0
        for block, data in zip(mesh.cells, mesh.cell_data[array]):
            if block.type not in _CORNERS and block.type != "polygon":
                continue
            cells = np.asarray(block.data, np.int64)
            rows.append(_as_rows(data, len(cells), what, array))
            t, c = _split_cells(cells, _CORNERS.get(block.type))
            tris.append(t)
            owner.append(c + offset)
            corners = cells[:, : _CORNERS.get(block.type, cells.shape[1])]
            centres.append(points[corners, :2].mean(axis=1))
            offset += len(cells)
        if not rows:
            raise InputError(
                f"{what}: cell array '{array}' is on no 2D cells (triangles, quads, polygons)"
            )
        rep, weight = _representation(
            np.concatenate(rows), kind, what, array, components, np.concatenate(centres), "cell"
        )
        cell_tris, owner = np.concatenate(tris), np.concatenate(owner)
        # Each split triangle carries its cell's value; a node gets the area-weighted mean of the
        # triangles around it (of the representation, so that crosses average correctly).
        tri_w = weight[owner] * _areas(points, cell_tris)
        node = _to_nodes(len(points), cell_tris, rep[owner], tri_w)
        x, y, cell_tris, node = _dedupe(points[:, 0], points[:, 1], cell_tris, node)
        return MeshField(kind, x, y, cell_tris, node, source)
    available = sorted(mesh.point_data) + sorted(f"{k} (cell)" for k in mesh.cell_data)
    listing = ", ".join(f"'{a}'" for a in available) if available else "none"
    raise InputError(f"{what}: no array '{array}'; available arrays: {listing}")


def field_from_grid(
    xs: Sequence[float],
    ys: Sequence[float],
    values: Any,
    kind: str,
    *,
    components: Optional[str] = None,
) -> MeshField:
    """A field given on a rectilinear grid: values (ny, nx) or (ny, nx, k) at ``xs`` × ``ys``.

    For a direction, (ny, nx) values are angles in degrees; (ny, nx, k) are read as a file
    array of k components is (a vector or a symmetric tensor); for a metric, (ny, nx, k) a
    symmetric tensor of k = 3 (xx, yy, xy), 4, 6 or 9 components.
    """
    _check_kind(kind)
    xs = np.asarray(xs, float).ravel()
    ys = np.asarray(ys, float).ravel()
    v = np.asarray(values, float)
    nx, ny = len(xs), len(ys)
    if nx < 2 or ny < 2 or v.shape[:2] != (ny, nx):
        raise InputError(
            f"{kind}: a grid field needs xs (nx ≥ 2), ys (ny ≥ 2) and values of shape (ny, nx[, k]); "
            f"got {nx}, {ny} and {v.shape}"
        )
    if not (np.all(np.diff(xs) > 0) and np.all(np.diff(ys) > 0)):
        raise InputError(f"{kind}: grid coordinates xs and ys must be strictly increasing")
    X, Y = np.meshgrid(xs, ys)
    i = np.arange(ny - 1)[:, None] * nx + np.arange(nx - 1)[None, :]
    quads = np.stack([i, i + 1, i + 1 + nx, i + nx], axis=-1).reshape(-1, 4)
    rows = v.reshape(nx * ny, -1)
    what = f"{kind}: grid"
    if kind == "direction" and rows.shape[1] == 1:
        t = np.radians(rows[:, 0])
        if not np.all(np.isfinite(t)):
            raise InputError(f"{what}: the angles must be finite")
        rep = np.stack([np.cos(4 * t), np.sin(4 * t)], axis=1)
    else:
        rep, _ = _representation(rows, kind, what, "values", components, None)
    return MeshField(kind, X.ravel(), Y.ravel(), _split_cells(quads, 4)[0], rep, "grid")


# ---------------------------------------------------------------------------------------------
# Helpers


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(map(repr, KINDS))}, got {kind!r}")


def _corner_blocks(mesh: Any) -> list:
    out = []
    for b in mesh.cells:
        if b.type in _CORNERS or b.type == "polygon":
            out.append((np.asarray(b.data, np.int64), _CORNERS.get(b.type)))
    return out


def _split_cells(cells: np.ndarray, corners: Optional[int]) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of one block of 2D cells (quads into two, polygons as fans) and the index of
    the cell each comes from."""
    cells = np.asarray(cells, np.int64)
    if cells.ndim != 2 or len(cells) == 0:
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    c = cells[:, : (cells.shape[1] if corners is None else corners)]
    n = c.shape[1]
    tris = [np.stack([c[:, 0], c[:, k], c[:, k + 1]], axis=1) for k in range(1, n - 1)]
    owner = np.tile(np.arange(len(c)), n - 2)
    return np.concatenate(tris), owner


def _as_rows(data: Any, n: int, what: str, array: str) -> np.ndarray:
    a = np.asarray(data)
    if a.dtype.kind not in "fiub":
        raise InputError(f"{what}: array '{array}' is not numeric ({a.dtype})")
    a = a.astype(float)
    if a.ndim == 0 or a.shape[0] != n:
        raise InputError(
            f"{what}: array '{array}' has {a.shape[0] if a.ndim else 0} rows for {n} entities"
        )
    return a.reshape(n, -1)


def _representation(
    raw: np.ndarray,
    kind: str,
    what: str,
    array: str,
    components: Optional[str],
    points: Optional[np.ndarray],
    entity: str = "node",
) -> tuple[np.ndarray, np.ndarray]:
    """Values to interpolate and a weight (0 where undefined): sizes (n,), crosses (n, 2),
    metrics (n, 3). ``points``: where each row is (a node, or a cell's centroid), named in
    errors as ``entity``."""
    k = raw.shape[1]
    if kind == "size":
        if k != 1:
            raise InputError(f"{what}: a size needs a scalar array; '{array}' has {k} components")
        v = raw[:, 0]
        bad = ~(np.isfinite(v) & (v > 0))
        if bad.any():
            i = int(np.argmax(bad))
            at = f" (first at {_point(points, i)})" if points is not None else ""
            raise InputError(
                f"{what}: size array '{array}' must be finite and > 0; {int(bad.sum())} of {len(v)} "
                f"values are not, e.g. {float(v[i]):.6g}{at}"
            )
        return v, np.ones(len(v))
    if kind == "metric":
        return _metric_rows(raw, what, array, points, entity)
    if not np.all(np.isfinite(raw)):
        n = int((~np.isfinite(raw)).any(axis=1).sum())
        raise InputError(f"{what}: direction array '{array}' has {n} rows with non-finite values")
    if components not in (None, "vector", "tensor"):
        raise ValueError(f"components must be None, 'vector' or 'tensor', got {components!r}")
    scale = float(np.abs(raw).max()) if raw.size else 0.0
    if k == 2 or (
        k == 3
        and (
            components == "vector"
            or (components is None and np.all(np.abs(raw[:, 2]) <= 1e-12 * max(scale, 1e-300)))
        )
    ):
        theta4 = 4.0 * np.arctan2(raw[:, 1], raw[:, 0])
        mag = np.hypot(raw[:, 0], raw[:, 1])
        defined = mag > 1e-12 * max(scale, 1e-300)
    elif k in _TENSOR_LAYOUTS:
        xx, yy, xy = _tensor_parts(raw)
        theta4 = _principal_theta4(xx, yy, xy)
        aniso = np.hypot(0.5 * (xx - yy), xy)
        defined = aniso > 1e-12 * max(scale, 1e-300)
    else:
        raise InputError(
            f"{what}: a direction needs a vector (2 or 3 components) or a symmetric tensor "
            f"(3, 4, 6 or 9 components); '{array}' has {k}"
        )
    if not defined.any():
        raise InputError(f"{what}: direction array '{array}' is zero (or isotropic) everywhere")
    rep = np.stack([np.cos(theta4), np.sin(theta4)], axis=1) * defined[:, None]
    return rep, defined.astype(float)


#: Component counts read as a symmetric 2×2 tensor (see `_tensor_parts`).
_TENSOR_LAYOUTS = (3, 4, 6, 9)


def _tensor_parts(raw: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(xx, yy, xy) of rows holding a symmetric tensor: 3 components (xx, yy, xy), 4 (a
    flattened 2×2), 6 (VTK's xx, yy, zz, xy, yz, xz) or 9 (a flattened 3×3, its in-plane part);
    the off-diagonal of a flattened matrix is the mean of its two entries."""
    k = raw.shape[1]
    if k == 3:
        return raw[:, 0], raw[:, 1], raw[:, 2]
    if k == 4:
        return raw[:, 0], raw[:, 3], 0.5 * (raw[:, 1] + raw[:, 2])
    if k == 6:
        return raw[:, 0], raw[:, 1], raw[:, 3]
    if k == 9:
        return raw[:, 0], raw[:, 4], 0.5 * (raw[:, 1] + raw[:, 3])
    raise ValueError(f"a symmetric tensor has 3, 4, 6 or 9 components, not {k}")


def _metric_rows(
    raw: np.ndarray, what: str, array: str, points: Optional[np.ndarray], entity: str
) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3) metrics (xx, yy, xy), each finite and positive definite, or an InputError naming
    the first row that is not (its index and where it is)."""
    k = raw.shape[1]
    if k not in _TENSOR_LAYOUTS:
        raise InputError(
            f"{what}: a metric needs a symmetric tensor (3 components xx, yy, xy, or 4, 6 or 9); "
            f"'{array}' has {k}"
        )
    xx, yy, xy = _tensor_parts(raw)
    m = np.stack([xx, yy, xy], axis=1)
    with np.errstate(invalid="ignore", over="ignore"):
        bad = ~(np.isfinite(m).all(axis=1) & (xx > 0) & (xx * yy - xy * xy > 0))
    if bad.any():
        i = int(np.argmax(bad))
        at = f" {_point(points, i)}" if points is not None else ""
        with np.errstate(invalid="ignore", over="ignore"):
            det = float(xx[i] * yy[i] - xy[i] * xy[i])
        raise InputError(
            f"{what}: array '{array}' is not positive definite at {entity} {i}{at}: "
            f"xx {float(xx[i]):.6g}, yy {float(yy[i]):.6g}, xy {float(xy[i]):.6g}, determinant "
            f"{det:.6g} ({int(bad.sum())} of {len(m)} {entity}s are not; a metric needs xx > 0 "
            f"and xx·yy − xy² > 0, finite)"
        )
    return m, np.ones(len(m))


def _point(points: np.ndarray, i: int) -> str:
    return f"({points[i, 0]:.6g}, {points[i, 1]:.6g})"


def _principal_theta4(xx: np.ndarray, yy: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """4θ of the principal direction of [[xx, xy], [xy, yy]] (eigenvector of the largest
    |eigenvalue|; the other eigenvector is perpendicular, so the cross is the same)."""
    theta = 0.5 * np.arctan2(2.0 * xy, xx - yy)  # eigenvector of the algebraically largest
    mean = 0.5 * (xx + yy)
    # The largest |eigenvalue| is the algebraically smallest one when the mean is negative.
    theta = np.where(mean < 0, theta + 0.5 * np.pi, theta)
    return 4.0 * theta


def _areas(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    a, b, c = points[tris[:, 0], :2], points[tris[:, 1], :2], points[tris[:, 2], :2]
    return 0.5 * np.abs(
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    )


def _to_nodes(
    n: int, tris: np.ndarray, tri_values: np.ndarray, tri_weight: np.ndarray
) -> np.ndarray:
    cols = tri_values.reshape(len(tris), -1)
    acc = np.zeros((n, cols.shape[1]))
    w = np.zeros(n)
    for k in range(3):
        np.add.at(acc, tris[:, k], cols * tri_weight[:, None])
        np.add.at(w, tris[:, k], tri_weight)
    out = acc / np.where(w > 0, w, 1.0)[:, None]
    return out[:, 0] if tri_values.ndim == 1 else out


def _dedupe(
    x: np.ndarray, y: np.ndarray, tris: np.ndarray, values: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Merge coincident nodes (mean of their values), drop nodes no triangle uses (when there are
    triangles) and degenerate triangles."""
    extent = max(float(np.ptp(x)), float(np.ptp(y)), 1e-300)
    if len(tris):
        keep = np.zeros(len(x), bool)
        keep[tris.ravel()] = True
    else:
        keep = np.ones(len(x), bool)
    key = np.round(np.stack([x, y], axis=1) / (1e-12 * extent)).astype(np.int64)
    ids = np.nonzero(keep)[0]
    uniq, inv = np.unique(key[ids], axis=0, return_inverse=True)
    inv = inv.ravel()
    remap = np.full(len(x), -1, np.int64)
    remap[ids] = inv
    m = len(uniq)
    cnt = np.bincount(inv, minlength=m).astype(float)
    cols = values.reshape(len(x), -1)[ids]
    vals = (
        np.stack([np.bincount(inv, cols[:, k], m) for k in range(cols.shape[1])], axis=1)
        / cnt[:, None]
    )
    px = np.bincount(inv, x[ids], m) / cnt
    py = np.bincount(inv, y[ids], m) / cnt
    t = remap[tris] if len(tris) else np.zeros((0, 3), np.int64)
    if len(t):
        t = t[_areas(np.stack([px, py], axis=1), t) > 1e-14 * extent * extent]
    return px, py, t, (vals[:, 0] if values.ndim == 1 else vals)
