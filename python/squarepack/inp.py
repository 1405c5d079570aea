"""Abaqus / CalculiX .inp writer, from a mesh of :func:`squarepack.io.to_meshio` (or its
extrusion, :mod:`squarepack.extrude`).

meshio names the elements CAX4P / R3D3 (axisymmetric pore pressure, rigid) and writes boundary
lines as beam elements; here the plane elements of the analysis' family are written (plane
stress CPS, plane strain CPE, axisymmetric CAX), boundary lines are left out (they would add
stiffness), and each group is what a solver addresses: an element set per 2D group, a node set
per point set and an element-face surface (``*SURFACE, TYPE=ELEMENT``) per group of boundary
lines. Everything is formatted a chunk of rows at a time (:mod:`._text`).
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import meshio
import numpy as np

from ._core import InputError
from ._text import CHUNK_ROWS, write_id_lines, write_rows, write_table

#: The element families, by their 4-node name: what each is for.
ELEMENT_FAMILIES: dict[str, str] = {
    "CPS4": "plane stress", "CPE4": "plane strain", "CAX4": "axisymmetric (x is the radius)",
}
#: The 8-node (serendipity) names of the same families, for second-order meshes (quad8, whose
#: triangles are 6-node: CPS6, CPE6, CAX6). Abaqus has no 9-node plane element, so a quad9
#: mesh is refused rather than written as CPS8 without its centres: that would be another
#: element than the one meshed (see :data:`QUAD9_REFUSED`).
ELEMENT_FAMILIES_ORDER2: dict[str, str] = {
    "CPS8": "plane stress", "CPE8": "plane strain", "CAX8": "axisymmetric (x is the radius)",
}
#: The brick families of an extruded mesh (:mod:`squarepack.extrude`), 8-node and 20-node.
SOLID_FAMILIES: dict[str, str] = {
    "C3D8": "full integration", "C3D8R": "reduced integration", "C3D8I": "incompatible modes",
}
SOLID_FAMILIES_ORDER2: dict[str, str] = {"C3D20": "full integration", "C3D20R": "reduced integration"}
HEX27_REFUSED = (
    "CalculiX has no 27-node brick nor 18-node wedge (C3D27 is not one of its elements); extrude "
    "a serendipity mesh (order=2, serendipity=True; --order 2 --serendipity) for 20-node C3D20 "
    "elements (wedges C3D15)"
)
#: The wedge written beside each brick family (CalculiX has no reduced or incompatible-mode wedge).
WEDGE_OF_FAMILY = {"C3D8": "C3D6", "C3D8R": "C3D6", "C3D8I": "C3D6", "C3D20": "C3D15", "C3D20R": "C3D15"}
DEFAULT_ELEMENT = "CPS4"
"""Plane stress, the usual 2D default (CPS8 for a second-order mesh)."""
QUAD9_REFUSED = (
    "Abaqus and CalculiX have no 9-node plane element; mesh with serendipity "
    "(order=2, serendipity=True; --order 2 --serendipity) for 8-node CPS8/CPE8/CAX8 elements"
)

#: Abaqus data lines hold at most 16 entries.
_PER_LINE = 16
_ABAQUS_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_\-.]{0,79}$")
#: Corner count of the 2D cell types written (a face is the edge from corner k to k + 1); the
#: 8-node quad and 6-node triangle list their nodes as Abaqus does (corners, then the mid-side
#: nodes of sides 1-2, 2-3, ...), so their rows are written as they are.
_CORNERS = {"quad": 4, "triangle": 3, "quad8": 4, "triangle6": 3}
_LINES = ("line", "line3")
#: The bricks and wedges written, in meshio's (VTK's) node order, which is Abaqus's: corners
#: 1-4 at the bottom, 5-8 above them, then the mid-edge nodes of 1-2, 2-3, 3-4, 4-1, of 5-6,
#: ..., 8-5, and of the vertical edges 1-5, ..., 4-8 (a wedge: 1-3, 4-6; 1-2, 2-3, 3-1; 4-5,
#: 5-6, 6-4; 1-4, 2-5, 3-6).
_SOLIDS = ("hexahedron", "hexahedron20", "wedge", "wedge15")
#: The corners of each face of the elements, in Abaqus's face numbering (S1, S2, ...): a plane
#: element's face k runs from corner k to k + 1; a brick's faces are S1 1-2-3-4, S2 5-8-7-6,
#: S3 1-5-6-2, S4 2-6-7-3, S5 3-7-8-4, S6 4-8-5-1; a wedge's S1 1-2-3, S2 4-5-6, S3 1-2-5-4,
#: S4 2-3-6-5, S5 3-1-4-6 (Abaqus's and CalculiX's numbering, as the Abaqus user-element face
#: tables list it; tests/test_extrude.py loads faces in CalculiX runs and checks the reactions).
_FACES = {
    **{kind: [[k, (k + 1) % c] for k in range(c)] for kind, c in _CORNERS.items()},
    **{kind: [[0, 1, 2, 3], [4, 7, 6, 5], [0, 4, 5, 1], [1, 5, 6, 2], [2, 6, 7, 3], [3, 7, 4, 0]]
       for kind in ("hexahedron", "hexahedron20")},
    **{kind: [[0, 1, 2], [3, 4, 5], [0, 1, 4, 3], [1, 2, 5, 4], [2, 0, 3, 5]] for kind in ("wedge", "wedge15")},
}
#: The corners of a face cell of each type (a quad face of a 3D mesh, a line of a 2D one).
_FACE_CORNERS = {"line": 2, "line3": 2, "triangle": 3, "triangle6": 3, "quad": 4, "quad8": 4, "quad9": 4}


#: CalculiX reads each number of a data line from its first 20 characters (Fortran
#: ``read(..., '(f20.0)')``): ccx 2.20 stops at ``23, 0.1, -6.938893903907228E-18`` (22
#: characters), and a shortest-repr coordinate takes up to 24. Rounded to this many significant
#: digits a double's text has at most 20 characters (``-1.234567890123E-300``), and a node
#: moves by at most 5·10⁻¹⁴ of its coordinate.
FIELD_DIGITS = 13


def fitting_floats(x: np.ndarray) -> np.ndarray:
    """``x`` rounded to :data:`FIELD_DIGITS` significant digits, so that each value's shortest
    text fits the 20 columns CalculiX reads. Vectorised where the power of ten is exact (|v| in
    [10⁻¹⁰, 10¹³)); the few others through Python's formatting."""
    x = np.array(x, dtype=np.float64)
    flat = x.reshape(-1)
    nonzero = np.flatnonzero(flat)
    k = FIELD_DIGITS - 1 - np.floor(np.log10(np.abs(flat[nonzero]))).astype(np.int64)
    exact = (k >= 0) & (k <= 22)  # 10**k is a double exactly up to 10**22
    at, scale = nonzero[exact], 10.0 ** k[exact]
    flat[at] = np.round(flat[at] * scale) / scale
    for i in nonzero[~exact]:
        flat[i] = float(f"{flat[i]:.{FIELD_DIGITS}g}")
    return x


def check_element(element: str, where: str = "element", second_order: bool = False, solid: bool = False) -> str:
    """The Abaqus name of ``element`` (any case), or an InputError saying why it cannot be
    written: not a family here, or an element of the other order than the mesh's (4-node for
    a first-order mesh, 8-node for a second-order serendipity one; for an extruded, ``solid``
    mesh the C3D8 and C3D20 brick families, whose wedges are C3D6 and C3D15)."""
    name = str(element).upper()
    if solid:
        return _check_solid(name, element, where, second_order)
    if name in SOLID_FAMILIES or name in SOLID_FAMILIES_ORDER2:
        raise InputError(f"{where} {element}: a brick element needs an extruded mesh (--extrude; Result.extrude)")
    if name in ELEMENT_FAMILIES and not second_order:
        return name
    if name in ELEMENT_FAMILIES_ORDER2 and second_order:
        return name
    if name in ELEMENT_FAMILIES:
        raise InputError(
            f"{where} {element}: the mesh is second order (8-node quads); use {name[:3]}8"
        )
    if name in ELEMENT_FAMILIES_ORDER2:
        raise InputError(
            f"{where} {element}: 8-node elements need a second-order mesh, serendipity "
            f"(order=2, serendipity=True; --order 2 --serendipity); use {name[:3]}4 for this one"
        )
    families = ELEMENT_FAMILIES_ORDER2 if second_order else ELEMENT_FAMILIES
    raise InputError(f"{where} {element!r} is not an element family; use one of {', '.join(families)}")


def _check_solid(name: str, element: str, where: str, second_order: bool) -> str:
    families = SOLID_FAMILIES_ORDER2 if second_order else SOLID_FAMILIES
    if name in families:
        return name
    if name in SOLID_FAMILIES or name in SOLID_FAMILIES_ORDER2:
        nodes = "20-node" if second_order else "8-node"
        raise InputError(f"{where} {element}: the extruded mesh has {nodes} bricks; use one of {', '.join(families)}")
    raise InputError(
        f"{where} {element!r} is not a brick family for an extruded mesh; use one of {', '.join(families)}"
    )


def element_types(element: str, second_order: bool = False, solid: bool = False) -> dict[str, str]:
    """The Abaqus type of each cell type for the family of ``element`` (CPS4 → quads CPS4,
    triangles CPS3; for a ``second_order`` mesh CPS8 → quad8 CPS8, triangle6 CPS6; for a
    ``solid`` one C3D8 → hexahedron C3D8 and wedge C3D6, C3D20 → hexahedron20 C3D20 and
    wedge15 C3D15)."""
    name = check_element(element, second_order=second_order, solid=solid)
    if solid:
        return {"hexahedron20" if second_order else "hexahedron": name,
                "wedge15" if second_order else "wedge": WEDGE_OF_FAMILY[name]}
    if second_order:
        return {"quad8": name, "triangle6": name[:3] + "6"}
    return {"quad": name, "triangle": name[:3] + "3"}


def default_element(second_order: bool = False, solid: bool = False) -> str:
    """The element written when none is asked for: plane stress, 4- or 8-node; for an extruded
    mesh the full-integration brick, C3D8 or C3D20."""
    if solid:
        return "C3D20" if second_order else "C3D8"
    return DEFAULT_ELEMENT[:3] + ("8" if second_order else "4")


def write_inp(mesh: meshio.Mesh, path: Path, types: dict[str, str]) -> None:
    """Abaqus input: nodes (x, y), plane elements of ``types`` (cell type → Abaqus type), an
    element set per 2D cell set, a node set per point set (the boundary loops, named curves and
    embedded points) and an element-face surface per group of line cells. An extruded mesh
    (hexahedra and wedges) gives nodes (x, y, z), bricks and wedges, an element set per group
    of them, and an element-face surface per group of face cells (bottom, top, the sides)."""
    # meshio's own bookkeeping sets (e.g. gmsh:bounding_entities from a .msh) are not groups.
    cell_sets = {k: v for k, v in mesh.cell_sets.items() if not k.startswith("gmsh:")}
    point_sets = {k: v for k, v in mesh.point_sets.items() if not k.startswith("gmsh:")}
    bad = [s for s in [*cell_sets, *point_sets] if not _ABAQUS_NAME.match(s)]
    if bad:
        raise ValueError(
            f"Abaqus set names must start with a letter and hold only letters, digits, "
            f"'_', '-', '.' (at most 80): {bad}"
        )
    pts = np.asarray(mesh.points, dtype=np.float64)
    planar = pts.shape[1] == 2 or np.all(pts[:, 2] == 0.0)
    coords = pts[:, :2] if planar else pts
    if any(t.startswith("CAX") for t in types.values()) and len(pts):
        span = max(float(np.ptp(pts[:, :2], axis=0).max()), 1.0)
        if pts[:, 0].min() < -1e-12 * span:
            raise InputError(
                f"{path}: {types.get('quad', types.get('quad8', 'CAX4'))} elements are axisymmetric (x is the radius), and "
                f"the mesh reaches x = {pts[:, 0].min():.6g} < 0; move it to x >= 0, or use a CPS or CPE family"
            )
    n = len(pts)
    block_first: list[int | None] = []
    first = 1
    solid = any(cb.type.startswith(("hexahedron", "wedge")) for cb in mesh.cells)
    elements = _SOLIDS if solid else tuple(_CORNERS)
    for cb in mesh.cells:
        if cb.type in ("hexahedron27", "wedge18"):
            raise InputError(f"{path}: {HEX27_REFUSED}")
        if cb.type == "quad9" and not solid:
            raise InputError(f"{path}: {QUAD9_REFUSED}")
        if cb.type in elements:
            if cb.type not in types:
                raise ValueError(f"no Abaqus element type given for {cb.type!r} cells")
            block_first.append(first)
            first += len(cb.data)
        else:
            block_first.append(None)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("*HEADING\nsquarepack mesh\n*NODE\n")
        write_table(fh, np.arange(1, n + 1), fitting_floats(coords), ", ")
        for cb, start in zip(mesh.cells, block_first, strict=True):
            data = np.asarray(cb.data, dtype=np.int64)
            if start is None or len(data) == 0:
                continue
            fh.write(f"*ELEMENT, TYPE={types[cb.type]}\n")
            ids = np.arange(start, start + len(data)).reshape(-1, 1)
            _write_element_rows(fh, np.hstack([ids, data + 1]))
        for name, per_block in cell_sets.items():
            ids = [
                np.asarray(idx, dtype=np.int64) + start
                for idx, start in zip(per_block, block_first, strict=True)
                if start is not None and len(idx)
            ]
            if ids:
                fh.write(f"*ELSET, ELSET={name}\n")
                write_id_lines(fh, np.concatenate(ids), _PER_LINE)
        for name, nodes in point_sets.items():
            nodes = np.asarray(nodes, dtype=np.int64)
            if len(nodes):
                fh.write(f"*NSET, NSET={name}\n")
                write_id_lines(fh, nodes + 1, _PER_LINE)
        _write_surfaces(fh, mesh, cell_sets, block_first, n, solid)


def _padded(corners: np.ndarray, width: int) -> np.ndarray:
    """``corners`` with columns of −1 up to ``width`` (a triangle face beside quad faces)."""
    if corners.shape[1] == width:
        return corners
    return np.hstack([corners, np.full((len(corners), width - corners.shape[1]), -1, dtype=np.int64)])


def _write_element_rows(fh, rows: np.ndarray) -> None:
    """Element rows, each continued on a second line past :data:`_PER_LINE` entries (a C3D20's
    id and 20 nodes: CalculiX stops at a 17th entry on a line; a line ending in a comma goes on)."""
    if rows.shape[1] <= _PER_LINE:
        write_table(fh, rows, sep=", ")
        return
    for k in range(0, len(rows), CHUNK_ROWS):
        part = rows[k : k + CHUNK_ROWS]
        texts = []
        for cols in (part[:, :_PER_LINE], part[:, _PER_LINE:]):
            buf = io.StringIO()
            write_table(buf, cols, sep=", ")
            texts.append(buf.getvalue().splitlines())
        fh.write("".join(f"{a},\n{b}\n" for a, b in zip(*texts, strict=True)))


def _face_keys(corners: np.ndarray, n: int) -> np.ndarray:
    """One number per face, the same for the same corners in any order: an edge's two ends as
    min·n + max; a 3D cell's face (its corners, a triangle's padded with −1) by the rank of its
    sorted corners among the rows given, as two numbers (the two smallest, the two largest) in
    one lexicographic sort: np.unique(axis=0) took 40 s for the 8·10⁶ faces of 10⁶ bricks."""
    if corners.shape[1] == 2:
        return np.minimum(corners[:, 0], corners[:, 1]) * n + np.maximum(corners[:, 0], corners[:, 1])
    # a sorting network on the four columns: np.sort(axis=1) on short rows took 1.2 s for 8·10⁶
    c = [corners[:, k] for k in range(4)]
    for i, j in ((0, 1), (2, 3), (0, 2), (1, 3), (1, 2)):
        c[i], c[j] = np.minimum(c[i], c[j]), np.maximum(c[i], c[j])
    corners = np.column_stack(c)
    low, high = corners[:, 0] * n + corners[:, 1], corners[:, 2] * n + corners[:, 3]
    order = np.lexsort((high, low))
    low, high = low[order], high[order]
    starts = np.ones(len(order), dtype=bool)
    starts[1:] = (low[1:] != low[:-1]) | (high[1:] != high[:-1])
    keys = np.empty(len(order), dtype=np.int64)
    keys[order] = np.cumsum(starts) - 1
    return keys


def _write_surfaces(
    fh, mesh: meshio.Mesh, cell_sets: dict, block_first: list[int | None], n: int, solid: bool = False
) -> None:
    """An element-face surface (``*SURFACE, TYPE=ELEMENT``) per group of face cells (lines of a
    boundary loop or named curve; for an extruded mesh, quads of the bottom, top or a side):
    the faces of the elements on them, Abaqus numbering (:data:`_FACES`); along a curve between
    two regions, both sides' faces."""
    corners, elements, faces = [], [], []
    for cb, start in zip(mesh.cells, block_first, strict=True):
        data = np.asarray(cb.data, dtype=np.int64)
        if start is None or len(data) == 0:
            continue
        for k, face_corners in enumerate(_FACES[cb.type]):
            corners.append(_padded(data[:, face_corners], 4 if solid else 2))
            elements.append(np.arange(start, start + len(data)))
            faces.append(np.full(len(data), k + 1))
    if not corners:
        return
    element = np.concatenate(elements)
    face = np.concatenate(faces)
    element_faces = np.concatenate(corners)
    groups = {}
    for name, per_block in cell_sets.items():
        cells = [
            (cb.type, np.asarray(cb.data, dtype=np.int64)[np.asarray(idx, dtype=np.int64)])
            for cb, idx, start in zip(mesh.cells, per_block, block_first, strict=True)
            if start is None and len(idx) and (cb.type in _LINES if not solid else cb.type in _FACE_CORNERS)
        ]
        if cells:
            groups[name] = np.concatenate([_padded(c[:, : _FACE_CORNERS[t]], 4 if solid else 2) for t, c in cells])
    if not groups:
        return
    # Only an element face whose corners are all nodes of some group can be a group's face: the
    # keys are then made for the few faces along the groups, not for every face of the mesh.
    in_groups = np.zeros(n + 1, dtype=bool)  # the last entry stands for a padding −1
    in_groups[-1] = True
    for group_faces in groups.values():
        in_groups[group_faces] = True
    near = in_groups[element_faces].all(axis=1)
    element, face, element_faces = element[near], face[near], element_faces[near]
    # Keys over the elements' faces and every group's at once, so equal corners get one key.
    keys = _face_keys(np.concatenate([element_faces, *groups.values()]), n)
    key, at = keys[: len(element_faces)], len(element_faces)
    for name, group_faces in groups.items():
        wanted = keys[at : at + len(group_faces)]
        at += len(group_faces)
        on = np.isin(key, wanted)
        if not on.any():
            continue
        # each (element, face) is there once: ordered by element, then face
        pairs = np.column_stack([element[on], face[on]])[np.lexsort((face[on], element[on]))]
        fh.write(f"*SURFACE, NAME={name}, TYPE=ELEMENT\n")
        write_rows(fh, pairs, "%d, S%d\n")
