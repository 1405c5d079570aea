"""Extrusion of a 2D mesh into layers of hexahedra (and wedges), groups and all.

A step after the 2D mesh (and after ``elevate`` at order 2), on the meshio mesh of
:func:`squarepack.io.to_meshio`: its points, cell blocks, physical tags and groups in, the same
things in 3D out, every array vectorised. Each element becomes ``layers`` cells between z = 0
and z = ``height``, layers of equal thickness: quad → hexahedron (8 nodes), quad8 → hexahedron20
(serendipity: a node halfway up each vertical edge, none on the side faces), quad9 →
hexahedron27 (Lagrange: the whole quad9 copied at every half layer); the triangles of a
quad-dominant mesh → wedge (6), wedge15 (beside quad8) or wedge18 (beside quad9: centres on
the side faces). Cells are in meshio's (VTK's) node order; the writers put them into each
format's own (:mod:`.msh`, :mod:`.inp`).

Groups: each 2D boundary group (a loop's lines, or a named curve's) becomes the side faces
above its edges, one face per edge and layer; each 2D element group ("domain", and a region's)
the cells above its elements; ``bottom`` and ``top`` hold the faces at z = 0 (oriented
outward, −z) and z = height; a node set becomes the nodes above its nodes at every level.

No Jacobian is computed here: the map of an extruded element is the 2D element's map times a
linear one in z (x(ξ, η, ζ) = x₂(ξ, η), z = z₀ + (1 + ζ)·h/2, exactly, since the 3D shape
functions reproduce the quad4, quad8, quad9, triangle and triangle6 ones), so det J₃ = det J₂
· h/2 at every point, and the 2D validity check (corner sines at order 1, ``elevate``'s
sampled det J at order 2) already holds every 3D cell positive.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Optional

import meshio
import numpy as np

from ._core import InputError

# meshio 5.3.5 has wedge15 in its file tables but not in the table Mesh() reads a cell type's
# dimension from (a KeyError building a mesh of 15-node wedges): give it its dimension.
_DIMENSIONS = getattr(getattr(meshio, "_mesh", None), "topological_dimension", None)
if isinstance(_DIMENSIONS, dict):
    _DIMENSIONS.setdefault("wedge15", 3)

BOTTOM_GROUP = "bottom"
"""The default name of the faces at z = 0."""
TOP_GROUP = "top"
"""The default name of the faces at z = height."""

#: The hexahedron extruded from each quad type.
HEX_TYPES = {"quad": "hexahedron", "quad8": "hexahedron20", "quad9": "hexahedron27"}
#: The wedge extruded from the triangles of a mesh of each quad type: a triangle6 beside quad8
#: (serendipity) quads becomes a 15-node wedge, beside quad9 (Lagrange) ones an 18-node wedge.
WEDGE_TYPES = {"quad": "wedge", "quad8": "wedge15", "quad9": "wedge18"}
#: The 3D cell types an extrusion makes.
SOLID_TYPES = (*HEX_TYPES.values(), *WEDGE_TYPES.values())
#: The triangle and line types beside each quad type.
_TRIANGLE = {"quad": "triangle", "quad8": "triangle6", "quad9": "triangle6"}
_LINE = {"quad": "line", "quad8": "line3", "quad9": "line3"}

# Each table lists (column of the 2D cell, level above the element's bottom) per 3D node, in
# meshio's (VTK's) order. Levels count half layers at order 2 (0 bottom, 1 middle, 2 top).
_C, _M = range(4), range(4, 8)
_HEX = {
    # corners at the bottom (counter-clockwise seen from +z), then the top
    "quad": [(c, 0) for c in _C] + [(c, 1) for c in _C],
    # + mid-edge nodes of the bottom and top edges (0-1, 1-2, 2-3, 3-0), then the vertical edges
    "quad8": [(c, 0) for c in _C] + [(c, 2) for c in _C] + [(c, 0) for c in _M] + [(c, 2) for c in _M]
    + [(c, 1) for c in _C],
}
# + the face centres, VTK's order: x-min (0-3-7-4: above edge 3-0), x-max (1-2-6-5: edge 1-2),
# y-min (0-1-5-4: edge 0-1), y-max (3-2-6-7: edge 2-3), bottom, top; then the body centre.
_HEX["quad9"] = _HEX["quad8"] + [(7, 1), (5, 1), (4, 1), (6, 1), (8, 0), (8, 2), (8, 1)]
_TC, _TM = range(3), range(3, 6)
_WEDGE = {
    # the bottom triangle (counter-clockwise seen from +z), the top one above it: the order of
    # VTK's parametric coordinates (vtkWedge.cxx) and of Gmsh's reference prism alike
    "quad": [(c, 0) for c in _TC] + [(c, 1) for c in _TC],
    # + mid-edge nodes of the bottom edges (0-1, 1-2, 2-0), the top ones, the vertical edges
    "quad8": [(c, 0) for c in _TC] + [(c, 2) for c in _TC] + [(c, 0) for c in _TM] + [(c, 2) for c in _TM]
    + [(c, 1) for c in _TC],
}
# + the centres of the side faces 0-1-4-3, 1-2-5-4, 2-0-3-5 (VTK's biquadratic wedge)
_WEDGE["quad9"] = _WEDGE["quad8"] + [(3, 1), (4, 1), (5, 1)]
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
    "triangle": [0, 2, 1],
    "triangle6": [0, 2, 1, 5, 4, 3],
}
_NONE = np.zeros(0, dtype=np.int64)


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


def extrude_mesh(
    mesh: meshio.Mesh, height: float, layers: int = 1, bottom: str = BOTTOM_GROUP, top: str = TOP_GROUP
) -> meshio.Mesh:
    """The 3D meshio mesh of a 2D one from :func:`squarepack.io.to_meshio` (see the module
    docstring). Blocks: one 3D block per 2D element block, one side-face block per line block
    (in the 2D order), then the caps: the bottom's quads and triangles, the top's. Physical
    tags and entities: a 2D group of dimension d keeps its tag with dimension d + 1, the caps
    (named ``bottom`` and ``top``) take the next two tags and surface entities of their own;
    cell sets and point sets are carried as described. A 2D group with a cap's name is an
    InputError (a case of regions may well have curves named so)."""
    h, n_layers = check_extrusion(height, layers)
    caps = check_cap_names(bottom, top)
    kinds = {cb.type for cb in mesh.cells}
    quad_kinds = kinds & set(HEX_TYPES)
    if len(quad_kinds) > 1:
        raise ValueError(f"a mesh to extrude has one quad cell type, got {sorted(quad_kinds)}")
    # Without quads, a triangle6 mesh extrudes to 15-node wedges.
    quad = quad_kinds.pop() if quad_kinds else ("quad8" if kinds & {"triangle6", "line3"} else "quad")
    unknown = kinds - {quad, _TRIANGLE[quad], _LINE[quad]}
    if unknown:
        raise ValueError(f"cannot extrude {sorted(unknown)} cells beside {quad}")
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

    made = {quad: (HEX_TYPES[quad], _HEX[quad]), _TRIANGLE[quad]: (WEDGE_TYPES[quad], _WEDGE[quad]),
            _LINE[quad]: (quad, _SIDE[quad])}
    cells: list[tuple[str, np.ndarray]] = []
    physical: list[np.ndarray] = []
    geometrical: list[np.ndarray] = []
    phys2 = mesh.cell_data.get("gmsh:physical")
    geo2 = mesh.cell_data.get("gmsh:geometrical")
    faces2: dict[str, list[np.ndarray]] = {}
    for k, cb in enumerate(mesh.cells):
        data = np.asarray(cb.data, dtype=np.int64)
        kind, table = made[cb.type]
        cells.append((kind, stack(data, table)))
        if cb.type != _LINE[quad]:
            faces2.setdefault(cb.type, []).append(data)
        m = len(data)
        physical.append(np.repeat(np.asarray(phys2[k]) if phys2 else np.ones(m, np.int64), n_layers))
        geometrical.append(np.repeat(np.asarray(geo2[k]) if geo2 else np.ones(m, np.int64), n_layers))
    tags = [int(v[0]) for v in mesh.field_data.values()] or [0]
    bottom_tag, top_tag = max(tags) + 1, max(tags) + 2
    sides = [int(g.max()) for (kind, _), g in zip(cells, geometrical, strict=True) if kind == quad and len(g)]
    first_surface = max(sides, default=0) + 1
    cap_blocks: dict[str, list[int]] = {bottom: [], top: []}
    for k, (name, tag) in enumerate(((bottom, bottom_tag), (top, top_tag))):
        for kind, blocks in faces2.items():
            flat = np.concatenate(blocks)
            faces = flat[:, _BOTTOM[kind]] if name == bottom else flat + (levels - 1) * n
            cap_blocks[name].append(len(cells))
            cells.append((kind, faces))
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
    extra = len(cells) - len(mesh.cells)
    cell_sets: dict[str, list[np.ndarray]] = {}
    for name, per_block in mesh.cell_sets.items():
        if name.startswith("gmsh:") or len(per_block) != len(mesh.cells):
            continue
        cell_sets[name] = [
            (np.asarray(idx, dtype=np.int64)[:, None] * n_layers + stacked).ravel() for idx in per_block
        ] + [_NONE] * extra
    for name, blocks in cap_blocks.items():
        cell_sets[name] = [np.arange(len(cells[k][1])) if k in blocks else _NONE for k in range(len(cells))]
    point_sets: dict[str, np.ndarray] = {}
    for name, nodes in mesh.point_sets.items():
        if name.startswith("gmsh:"):
            continue
        column = (np.asarray(nodes, dtype=np.int64)[:, None] + np.arange(levels)[None, :] * n).ravel()
        column = np.sort(column[used[column]])
        point_sets[name] = new_id[column]
    for name, blocks in cap_blocks.items():
        on = np.zeros(len(points), dtype=bool)  # a mask: np.unique took 2 s a cap for 10⁶ quads
        for k in blocks:
            on[cells[k][1].ravel()] = True
        point_sets[name] = np.flatnonzero(on)
    return meshio.Mesh(
        points,
        cells,
        cell_data={"gmsh:physical": physical, "gmsh:geometrical": geometrical},
        field_data=field_data,
        cell_sets=cell_sets,
        point_sets=point_sets,
    )


class Extruded:
    """A mesh extruded from a 2D mesh (:meth:`squarepack.Result.extrude`): hexahedra, and the
    wedges of a quad-dominant mesh's triangles.

    points: (n, 3); the 2D mesh's nodes keep their ids at z = 0, then level by level. cells:
    ``{type: (m, nodes)}``, of ``"hexahedron"`` (8 nodes), ``"hexahedron20"``,
    ``"hexahedron27"``, ``"wedge"`` (6), ``"wedge15"``, ``"wedge18"``, in meshio's (VTK's) node
    order: the bottom corners counter-clockwise seen from +z, the top corners above them, then
    (order 2) the mid-edge nodes of the bottom edges, of the top edges and of the vertical
    edges, then (hex27, wedge18) the side faces' centres, and a hex27's bottom, top and body
    centres. Cell ``i * layers + k`` of a type stands on the 2D element ``i`` of its type (quads
    for hexahedra, triangles for wedges) in layer ``k`` (from z = 0). groups: ``{name:
    dimension}``: 3 for the element groups ("domain", each region), 2 for the face groups (the
    caps "bottom" and "top", one per boundary loop or named curve); :meth:`elements` and
    :meth:`faces` give their members, ``node_sets`` the nodes of each face group and embedded
    point (its column of nodes).
    """

    def __init__(self, mesh: meshio.Mesh, height: float, layers: int) -> None:
        self._mesh = mesh
        self.height: float = float(height)
        self.layers: int = int(layers)
        self.points: np.ndarray = mesh.points
        self.cells: dict[str, np.ndarray] = {
            cb.type: np.asarray(cb.data) for cb in mesh.cells if cb.type in SOLID_TYPES and len(cb.data)
        }
        self.groups: dict[str, int] = {name: int(v[1]) for name, v in mesh.field_data.items()}
        self.node_sets: dict[str, np.ndarray] = dict(mesh.point_sets)

    def _members(self, name: str, dim: int) -> dict[str, np.ndarray]:
        if self.groups.get(name) != dim:
            have = sorted(g for g, d in self.groups.items() if d == dim)
            raise KeyError(f"no {'face' if dim == 2 else 'element'} group {name!r}; the mesh has {have}")
        out: dict[str, list[np.ndarray]] = {}
        for cb, idx in zip(self._mesh.cells, self._mesh.cell_sets[name], strict=True):
            if cb.dim == dim and len(idx):
                out.setdefault(cb.type, []).append(np.asarray(idx, dtype=np.int64))
        return {kind: np.concatenate(parts) for kind, parts in out.items()}

    def elements(self, name: str) -> dict[str, np.ndarray]:
        """The cells of element group ``name``: cell type → indices into ``cells[type]``."""
        return self._members(name, 3)

    def faces(self, name: str) -> dict[str, np.ndarray]:
        """The faces of face group ``name``: face type (quad, quad8, quad9, triangle,
        triangle6) → their nodes (f, 4 | 8 | 9 | 3 | 6), in the 2D types' node order."""
        self._members(name, 2)  # a KeyError for a name that is no face group
        out: dict[str, list[np.ndarray]] = {}
        for cb, idx in zip(self._mesh.cells, self._mesh.cell_sets[name], strict=True):
            if cb.dim == 2 and len(idx):
                out.setdefault(cb.type, []).append(np.asarray(cb.data)[np.asarray(idx, dtype=np.int64)])
        return {kind: np.concatenate(parts) for kind, parts in out.items()}

    def count(self, name: str) -> int:
        """How many cells (element group) or faces (face group) group ``name`` holds."""
        if name not in self.groups:
            raise KeyError(f"no group {name!r}; the mesh has {sorted(self.groups)}")
        return sum(len(v) for v in self._members(name, self.groups[name]).values())

    def to_meshio(self) -> meshio.Mesh:
        """The meshio mesh: 3D cells and face cells, groups as in :meth:`Result.to_meshio`."""
        return self._mesh

    def write(
        self, path: str, fmt: Optional[str] = None, *, element: Optional[str] = None, binary: bool = False
    ) -> None:
        """Write the mesh: Gmsh .msh (4.1; ``fmt="msh22"`` for 2.2; ``binary=True``), .vtu, or
        Abaqus/CalculiX .inp (``element`` ``"C3D8"``, the default, ``"C3D8R"``, ``"C3D8I"``,
        wedges C3D6; at order 2 ``"C3D20"``, the default, or ``"C3D20R"``, wedges C3D15; a
        hexahedron27 or wedge18 has no CalculiX element). Any other format raises an
        InputError and nothing is written."""
        from .io import write_mesh

        write_mesh(self._mesh, path, fmt, element=element, binary=binary)

    def __repr__(self) -> str:
        kinds = ", ".join(f"{len(c)} {kind}" for kind, c in self.cells.items())
        return f"Extruded({len(self.points)} nodes, {kinds}, {self.layers} layers, height {self.height:g})"
