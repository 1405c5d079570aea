"""Extrusion of a 2D quad mesh into layers of hexahedra, groups and all.

A step after the 2D mesh (and after ``elevate`` at order 2), on the meshio mesh of
:func:`squarepack.io.to_meshio`: its points, cell blocks, physical tags and groups in, the same
things in 3D out, every array vectorised. Each quad becomes ``layers`` hexahedra between z = 0
and z = ``height``, layers of equal thickness: quad → hexahedron (8 nodes), quad8 → hexahedron20
(serendipity: a node halfway up each vertical edge, none on the side faces), quad9 →
hexahedron27 (Lagrange: the whole quad9 copied at every half layer). Cells are in meshio's
(VTK's) node order; the writers put them into each format's own (:mod:`.msh`, :mod:`.inp`).

Groups: each 2D boundary group (a loop's lines, or a named curve's) becomes the side faces
above its edges, one face per edge and layer; each 2D element group ("domain", and a region's)
the hexahedra above its elements; ``bottom`` and ``top`` hold the faces at z = 0 (oriented
outward, −z) and z = height; a node set becomes the nodes above its nodes at every level.

No Jacobian is computed here: the map of an extruded element is the 2D element's map times a
linear one in z (x(ξ, η, ζ) = x₂(ξ, η), z = z₀ + (1 + ζ)·h/2, exactly, since the hex8, hex20
and hex27 shape functions reproduce the quad4, quad8 and quad9 ones), so det J₃ = det J₂ · h/2
at every point, and the 2D validity check (corner sines at order 1, ``elevate``'s sampled
det J at order 2) already holds every hexahedron positive.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Optional

import meshio
import numpy as np

from ._core import InputError

BOTTOM_GROUP = "bottom"
"""The default name of the faces at z = 0."""
TOP_GROUP = "top"
"""The default name of the faces at z = height."""

#: The hexahedron extruded from each quad type.
HEX_TYPES = {"quad": "hexahedron", "quad8": "hexahedron20", "quad9": "hexahedron27"}
#: The face (side, bottom, top) type of each quad type: the quad type itself.
_LINE_OF_QUAD = {"quad": "line", "quad8": "line3", "quad9": "line3"}

# Each table lists (column of the 2D cell, level above the element's bottom) per 3D node, in
# meshio's (VTK's) order. Levels count half layers at order 2 (0 bottom, 1 middle, 2 top).
_C, _M = range(4), range(4, 8)
_HEX = {
    # corners at the bottom, then the top
    "quad": [(c, 0) for c in _C] + [(c, 1) for c in _C],
    # + mid-edge nodes of the bottom and top edges (0-1, 1-2, 2-3, 3-0), then the vertical edges
    "quad8": [(c, 0) for c in _C] + [(c, 2) for c in _C] + [(c, 0) for c in _M] + [(c, 2) for c in _M]
    + [(c, 1) for c in _C],
}
# + the face centres, VTK's order: x-min (0-3-7-4: above edge 3-0), x-max (1-2-6-5: edge 1-2),
# y-min (0-1-5-4: edge 0-1), y-max (3-2-6-7: edge 2-3), bottom, top; then the body centre.
_HEX["quad9"] = _HEX["quad8"] + [(7, 1), (5, 1), (4, 1), (6, 1), (8, 0), (8, 2), (8, 1)]
#: The side face above an edge (a, b[, mid]): columns 0, 1, 2 of the line cell.
_SIDE = {
    "quad": [(0, 0), (1, 0), (1, 1), (0, 1)],
    "quad8": [(0, 0), (1, 0), (1, 2), (0, 2), (2, 0), (1, 1), (2, 2), (0, 1)],
}
_SIDE["quad9"] = _SIDE["quad8"] + [(2, 1)]
#: The bottom face, reversed so that its normal points out of the solid (−z).
_BOTTOM = {
    "quad": [0, 3, 2, 1],
    "quad8": [0, 3, 2, 1, 7, 6, 5, 4],
    "quad9": [0, 3, 2, 1, 7, 6, 5, 4, 8],
}

EXTRUDE_TRIANGLES = (
    "extrusion makes hexahedra of quads only, and a quad-dominant mesh has triangles "
    "(wedges are not written); mesh all-quad (mesh='all-quad'; --mesh all-quad)"
)


def check_extrusion(height: Any, layers: Any = 1, height_name: str = "height", layers_name: str = "layers") -> tuple[float, int]:
    """``(height, layers)`` as numbers, or an :class:`InputError` naming the bad one: the height
    must be a finite number > 0, the layers a whole number ≥ 1. The command line passes its
    option names (``--extrude``, ``--layers``), so both say the same words."""
    try:
        h = float(height)
    except (TypeError, ValueError):
        raise InputError(f"{height_name} must be a finite number > 0, got {height!r}") from None
    if not (math.isfinite(h) and h > 0):
        raise InputError(f"{height_name} must be a finite number > 0, got {height}")
    if isinstance(layers, bool) or not isinstance(layers, (int, np.integer)) or layers < 1:
        raise InputError(f"{layers_name} must be a whole number ≥ 1, got {layers!r}")
    return h, int(layers)


def check_cap_names(bottom: Any, top: Any, what: str = "bottom, top") -> tuple[str, str]:
    """The names of the two caps, or an InputError: each a non-empty string without '"' or
    ',' (Gmsh and Abaqus names), and the two distinct."""
    for name in (bottom, top):
        if not isinstance(name, str) or not name or '"' in name or "," in name or name != name.strip():
            raise InputError(f"{what}: a cap's group name must be a non-empty word without '\"' or ',', got {name!r}")
    if bottom == top:
        raise InputError(f"{what}: the bottom and top groups need two names, got {bottom!r} twice")
    return bottom, top


def check_extrudable(mesh_kind: str) -> None:
    """An :class:`InputError` for a mesh kind that cannot be extruded (quad-dominant)."""
    if mesh_kind != "all-quad":
        raise InputError(EXTRUDE_TRIANGLES)


def extrude_mesh(
    mesh: meshio.Mesh, height: float, layers: int = 1, bottom: str = BOTTOM_GROUP, top: str = TOP_GROUP
) -> meshio.Mesh:
    """The 3D meshio mesh of a 2D one from :func:`squarepack.io.to_meshio` (see the module
    docstring). Physical tags and entities: a 2D group of dimension d keeps its tag with
    dimension d + 1, the caps (named ``bottom`` and ``top``) take the next two tags and surface
    entities of their own; cell sets and point sets are carried as described. A 2D group with
    a cap's name is an InputError (a case of regions may well have curves named so)."""
    h, n_layers = check_extrusion(height, layers)
    caps = check_cap_names(bottom, top)
    kinds = [cb.type for cb in mesh.cells]
    if any(k.startswith("triangle") for k in kinds):
        raise InputError(EXTRUDE_TRIANGLES)
    quad_kinds = {k for k in kinds if k in HEX_TYPES}
    if len(quad_kinds) != 1:
        raise ValueError(f"a mesh to extrude has one quad cell type, got {sorted(quad_kinds)}")
    quad = quad_kinds.pop()
    for name, where in zip(caps, ("0", "height"), strict=True):
        if name in mesh.field_data or name in mesh.point_sets or name in mesh.cell_sets:
            raise InputError(
                f"the mesh has a group named {name!r}, the name of the extruded faces at z = {where}; "
                f"name the caps otherwise (bottom=, top=; --cap-names BOTTOM,TOP)"
            )
    pts2 = np.asarray(mesh.points, dtype=np.float64)[:, :2]
    n = len(pts2)
    step = 1 if quad == "quad" else 2  # levels per layer
    levels = n_layers * step + 1
    base = (np.arange(n_layers) * step)[None, :, None]

    def stack(cells2: np.ndarray, table: Sequence[tuple[int, int]]) -> np.ndarray:
        """One 3D cell per 2D cell and layer (element-major), on the full grid of levels."""
        cols = np.array([c for c, _ in table])
        up = np.array([lv for _, lv in table])[None, None, :]
        full = cells2[:, cols][:, None, :] + (base + up) * n
        return full.reshape(-1, len(table))

    cells: list[tuple[str, np.ndarray]] = []
    physical: list[np.ndarray] = []
    geometrical: list[np.ndarray] = []
    phys2 = mesh.cell_data.get("gmsh:physical")
    geo2 = mesh.cell_data.get("gmsh:geometrical")
    quads = []
    for k, cb in enumerate(mesh.cells):
        data = np.asarray(cb.data, dtype=np.int64)
        if cb.type == quad:
            cells.append((HEX_TYPES[quad], stack(data, _HEX[quad])))
            quads.append(data)
        elif cb.type == _LINE_OF_QUAD[quad]:
            cells.append((quad, stack(data, _SIDE[quad])))
        else:
            raise ValueError(f"cannot extrude {cb.type!r} cells")
        m = len(data)
        physical.append(np.repeat(np.asarray(phys2[k]) if phys2 else np.ones(m, np.int64), n_layers))
        geometrical.append(np.repeat(np.asarray(geo2[k]) if geo2 else np.ones(m, np.int64), n_layers))
    q = np.concatenate(quads)
    lower = q[:, _BOTTOM[quad]]
    upper = q[:, : lower.shape[1]] + (levels - 1) * n
    tags = [int(v[0]) for v in mesh.field_data.values()] or [0]
    surfaces = [int(g.max()) for (kind, _), g in zip(cells, geometrical, strict=True) if kind == quad and len(g)]
    bottom_tag, top_tag = max(tags) + 1, max(tags) + 2
    first_surface = max(surfaces, default=0) + 1
    for k, (faces, tag) in enumerate(((lower, bottom_tag), (upper, top_tag))):
        cells.append((quad, faces))
        physical.append(np.full(len(faces), tag, dtype=np.int64))
        geometrical.append(np.full(len(faces), first_surface + k, dtype=np.int64))

    # Keep the nodes some cell uses (at order 2 serendipity, the mid-edge nodes exist only at the
    # element levels), numbered level by level: the 2D node i stays node i at z = 0.
    used = np.zeros(n * levels, dtype=bool)
    for _, data in cells:
        used[data.ravel()] = True
    new_id = np.cumsum(used) - 1
    cells = [(kind, new_id[data]) for kind, data in cells]
    keep = np.flatnonzero(used)
    z = (keep // n) * (h / (levels - 1))
    z[keep // n == levels - 1] = h  # exactly the height, whatever the rounding of the steps
    points = np.column_stack([pts2[keep % n], z])

    field_data = {name: np.array([int(v[0]), int(v[1]) + 1]) for name, v in mesh.field_data.items()}
    field_data[bottom] = np.array([bottom_tag, 2])
    field_data[top] = np.array([top_tag, 2])
    stacked = np.arange(n_layers)[None, :]
    cell_sets: dict[str, list[np.ndarray]] = {}
    for name, per_block in mesh.cell_sets.items():
        if name.startswith("gmsh:") or len(per_block) != len(mesh.cells):
            continue
        cell_sets[name] = [
            (np.asarray(idx, dtype=np.int64)[:, None] * n_layers + stacked).ravel() for idx in per_block
        ] + [np.zeros(0, dtype=np.int64)] * 2
    none = [np.zeros(0, dtype=np.int64)] * len(mesh.cells)
    cell_sets[bottom] = [*none, np.arange(len(lower)), np.zeros(0, dtype=np.int64)]
    cell_sets[top] = [*none, np.zeros(0, dtype=np.int64), np.arange(len(upper))]
    point_sets: dict[str, np.ndarray] = {}
    for name, nodes in mesh.point_sets.items():
        if name.startswith("gmsh:"):
            continue
        column = (np.asarray(nodes, dtype=np.int64)[:, None] + np.arange(levels)[None, :] * n).ravel()
        column = np.sort(column[used[column]])
        point_sets[name] = new_id[column]
    point_sets[bottom] = np.unique(cells[-2][1])
    point_sets[top] = np.unique(cells[-1][1])
    return meshio.Mesh(
        points,
        cells,
        cell_data={"gmsh:physical": physical, "gmsh:geometrical": geometrical},
        field_data=field_data,
        cell_sets=cell_sets,
        point_sets=point_sets,
    )


class Extruded:
    """A mesh of hexahedra extruded from a 2D all-quad mesh (:meth:`squarepack.Result.extrude`).

    points: (n, 3). cells: the hexahedra, ``{"hexahedron" | "hexahedron20" | "hexahedron27":
    (m, 8 | 20 | 27)}``, meshio's (VTK's) node order: the bottom corners counter-clockwise seen
    from +z, the top corners above them, then (order 2) the mid-edge nodes of the bottom edges,
    the top edges and the vertical edges, then (hex27) the face centres and the body centre.
    Hexahedron ``i * layers + k`` stands on 2D element ``i`` in layer ``k`` (from z = 0).
    groups: ``{name: dimension}``: 3 for the element groups ("domain", each region), 2 for the
    face groups ("bottom", "top", one per boundary loop or named curve); :meth:`faces` gives a
    face group's cells, :meth:`elements` an element group's hexahedra, and ``node_sets`` the
    nodes of each group (the face groups' and the embedded points' columns).
    """

    def __init__(self, mesh: meshio.Mesh, height: float, layers: int) -> None:
        self._mesh = mesh
        self.height: float = float(height)
        self.layers: int = int(layers)
        self.points: np.ndarray = mesh.points
        self.cells: dict[str, np.ndarray] = {
            cb.type: np.asarray(cb.data) for cb in mesh.cells if cb.type in HEX_TYPES.values()
        }
        self.groups: dict[str, int] = {name: int(v[1]) for name, v in mesh.field_data.items()}
        self.node_sets: dict[str, np.ndarray] = dict(mesh.point_sets)

    @property
    def cell_type(self) -> str:
        """``"hexahedron"``, ``"hexahedron20"`` or ``"hexahedron27"``."""
        return next(iter(self.cells))

    def _members(self, name: str, dim: int) -> np.ndarray:
        if self.groups.get(name) != dim:
            have = sorted(g for g, d in self.groups.items() if d == dim)
            raise KeyError(f"no {'face' if dim == 2 else 'element'} group {name!r}; the mesh has {have}")
        blocks = [
            np.asarray(cb.data)[np.asarray(idx, dtype=np.int64)]
            for cb, idx in zip(self._mesh.cells, self._mesh.cell_sets[name], strict=True)
            if cb.dim == dim and len(idx)
        ]
        return np.concatenate(blocks) if blocks else np.zeros((0, 4), dtype=np.int64)

    def faces(self, name: str) -> np.ndarray:
        """The face cells (f, 4 | 8 | 9) of face group ``name``, quad node order."""
        return self._members(name, 2)

    def elements(self, name: str) -> np.ndarray:
        """The hexahedra of element group ``name``, as rows of :attr:`cells`."""
        return self._members(name, 3)

    def to_meshio(self) -> meshio.Mesh:
        """The meshio mesh: hexahedra and face cells, groups as in :meth:`Result.to_meshio`."""
        return self._mesh

    def write(
        self, path: str, fmt: Optional[str] = None, *, element: Optional[str] = None, binary: bool = False
    ) -> None:
        """Write the mesh: Gmsh .msh (4.1; ``fmt="msh22"`` for 2.2; ``binary=True``), .vtu, or
        Abaqus/CalculiX .inp (``element`` ``"C3D8"``, the default, ``"C3D8R"``, ``"C3D8I"``; at
        order 2 ``"C3D20"``, the default, or ``"C3D20R"``; hexahedron27 has no .inp element).
        Any other format raises an InputError and nothing is written."""
        from .io import write_mesh

        write_mesh(self._mesh, path, fmt, element=element, binary=binary)

    def __repr__(self) -> str:
        m = sum(len(c) for c in self.cells.values())
        return f"Extruded({len(self.points)} nodes, {m} {self.cell_type}, {self.layers} layers, height {self.height:g})"
