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
#: The 8-node (serendipity) names of the same families, for second-order meshes.
ELEMENT_FAMILIES_ORDER2: dict[str, str] = {
    "CPS8": "plane stress", "CPE8": "plane strain", "CAX8": "axisymmetric (x is the radius)",
}
DEFAULT_ELEMENT = "CPS4"
"""Plane stress, the usual 2D default."""

#: Abaqus data lines hold at most 16 entries.
_PER_LINE = 16
_ABAQUS_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_\-.]{0,79}$")
#: Corner count of the 2D cell types written (a face is the edge from corner k to k + 1).
_CORNERS = {"quad": 4, "triangle": 3}


def check_element(element: str, where: str = "element") -> str:
    """The Abaqus name of ``element`` (any case), or an InputError saying why it cannot be
    written: not a family here, or an 8-node element of a first-order mesh."""
    name = str(element).upper()
    if name in ELEMENT_FAMILIES:
        return name
    if name in ELEMENT_FAMILIES_ORDER2:
        linear = name[:3] + "4"
        raise InputError(
            f"{where} {element}: 8-node elements need a second-order mesh, and squarepack makes "
            f"first-order (4-node) quads; use {linear}"
        )
    raise InputError(f"{where} {element!r} is not an element family; use one of {', '.join(ELEMENT_FAMILIES)}")


def element_types(element: str) -> dict[str, str]:
    """The Abaqus type of each cell type for the family of ``element`` (CPS4 → quads CPS4,
    triangles CPS3)."""
    name = check_element(element)
    return {"quad": name, "triangle": name[:3] + "3"}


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
                f"{path}: {types.get('quad', 'CAX4')} elements are axisymmetric (x is the radius), and "
                f"the mesh reaches x = {pts[:, 0].min():.6g} < 0; move it to x >= 0, or use CPS4/CPE4"
            )
    n = len(pts)
    block_first: list[int | None] = []
    first = 1
    for cb in mesh.cells:
        if cb.type in _CORNERS:
            if cb.type not in types:
                raise ValueError(f"no Abaqus element type given for {cb.type!r} cells")
            block_first.append(first)
            first += len(cb.data)
        else:
            block_first.append(None)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("*HEADING\nsquarepack mesh\n*NODE\n")
        write_table(fh, np.arange(1, n + 1), coords, ", ")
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
            if start is None and cb.type == "line" and len(idx)
        ]
        if not lines:
            continue
        edges = np.concatenate(lines)
        wanted = np.minimum(edges[:, 0], edges[:, 1]) * n + np.maximum(edges[:, 0], edges[:, 1])
        on = np.isin(key, wanted)
        if not on.any():
            continue
        pairs = np.unique(np.column_stack([element[on], face[on]]), axis=0)
        fh.write(f"*SURFACE, NAME={name}, TYPE=ELEMENT\n")
        write_rows(fh, pairs, "%d, S%d\n")
