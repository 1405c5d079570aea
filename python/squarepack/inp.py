"""Abaqus / CalculiX .inp writer, from a mesh of :func:`squarepack.io.to_meshio`.

meshio names the elements CAX4P / R3D3 (axisymmetric pore pressure, rigid) and writes boundary
lines as beam elements; here the plane elements of the analysis' family are written (plane
stress CPS, plane strain CPE, axisymmetric CAX), boundary lines are left out (they would add
stiffness), and each group is what a solver addresses: an element set per 2D group, a node set
per point set and an element-face surface (``*SURFACE, TYPE=ELEMENT``) per group of boundary
lines. Everything is formatted a chunk of rows at a time (:mod:`._text`).
"""

from __future__ import annotations

import re
from pathlib import Path

import meshio
import numpy as np

from ._core import InputError
from ._text import write_id_lines, write_rows, write_table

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


def check_element(element: str, where: str = "element", second_order: bool = False) -> str:
    """The Abaqus name of ``element`` (any case), or an InputError saying why it cannot be
    written: not a family here, or an element of the other order than the mesh's (4-node for
    a first-order mesh, 8-node for a second-order serendipity one)."""
    name = str(element).upper()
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


def element_types(element: str, second_order: bool = False) -> dict[str, str]:
    """The Abaqus type of each cell type for the family of ``element`` (CPS4 → quads CPS4,
    triangles CPS3; for a ``second_order`` mesh CPS8 → quad8 CPS8, triangle6 CPS6)."""
    name = check_element(element, second_order=second_order)
    if second_order:
        return {"quad8": name, "triangle6": name[:3] + "6"}
    return {"quad": name, "triangle": name[:3] + "3"}


def default_element(second_order: bool = False) -> str:
    """The element written when none is asked for: plane stress, 4- or 8-node."""
    return DEFAULT_ELEMENT[:3] + ("8" if second_order else "4")


def write_inp(mesh: meshio.Mesh, path: Path, types: dict[str, str]) -> None:
    """Abaqus input: nodes (x, y), plane elements of ``types`` (cell type → Abaqus type), an
    element set per 2D cell set, a node set per point set (the boundary loops, named curves and
    embedded points) and an element-face surface per group of line cells."""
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
    for cb in mesh.cells:
        if cb.type == "quad9":
            raise InputError(f"{path}: {QUAD9_REFUSED}")
        if cb.type in _CORNERS:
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
            write_table(fh, np.hstack([ids, data + 1]), sep=", ")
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
        _write_surfaces(fh, mesh, cell_sets, block_first, n)


def _write_surfaces(fh, mesh: meshio.Mesh, cell_sets: dict, block_first: list[int | None], n: int) -> None:
    """An element-face surface (``*SURFACE, TYPE=ELEMENT``) per group of line cells (a boundary
    loop or named curve): the faces of the elements along its edges, Abaqus numbering (S1 from
    node 1 to 2, S2 from 2 to 3, ...); along a curve between two regions, both sides' faces."""
    keys, elements, faces = [], [], []
    for cb, start in zip(mesh.cells, block_first, strict=True):
        data = np.asarray(cb.data, dtype=np.int64)
        if start is None or len(data) == 0:
            continue
        width = _CORNERS[cb.type]
        for k in range(width):
            a, b = data[:, k], data[:, (k + 1) % width]
            keys.append(np.minimum(a, b) * n + np.maximum(a, b))
            elements.append(np.arange(start, start + len(data)))
            faces.append(np.full(len(data), k + 1))
    if not keys:
        return
    key = np.concatenate(keys)
    element = np.concatenate(elements)
    face = np.concatenate(faces)
    for name, per_block in cell_sets.items():
        lines = [
            np.asarray(cb.data, dtype=np.int64)[np.asarray(idx, dtype=np.int64)]
            for cb, idx, start in zip(mesh.cells, per_block, block_first, strict=True)
            if start is None and cb.type in _LINES and len(idx)
        ]
        if not lines:
            continue
        edges = np.concatenate([line[:, :2] for line in lines])
        wanted = np.minimum(edges[:, 0], edges[:, 1]) * n + np.maximum(edges[:, 0], edges[:, 1])
        on = np.isin(key, wanted)
        if not on.any():
            continue
        pairs = np.unique(np.column_stack([element[on], face[on]]), axis=0)
        fh.write(f"*SURFACE, NAME={name}, TYPE=ELEMENT\n")
        write_rows(fh, pairs, "%d, S%d\n")
