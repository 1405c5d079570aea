"""Gmsh .msh writers: format 4.1 and 2.2, ASCII and binary, from a mesh of :func:`squarepack.io.to_meshio`.

meshio's own 4.1 writer cannot put quads and triangles on one surface (it wants one cell block
per entity) and writes zero entity bounding boxes, and both its writers format one row per
Python call; these write one entity per (dimension, geometrical tag), several element types per
entity, each entity's physical tags and box, and their numbers through :mod:`._text` (ASCII) or
straight from the arrays (binary): 10⁶ elements in about a second of ASCII
(benchmarks/write_speed.py).
The binary files follow Gmsh's layout (``4.1 1 8`` / ``2.2 1 8``: little-endian, 8-byte
``size_t``), which ``gmsh.open`` reads (tests/test_io.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import IO

import meshio
import numpy as np

from ._text import write_table

#: Gmsh element type of each cell type written here; meshio lists the nodes of every one of
#: them in Gmsh's order (second order: corners, then the mid-edge nodes of sides 0-1, 1-2, ...,
#: then a quad9's centre; a line3's two ends, then its middle), so rows are written as they are.
GMSH_TYPE = {
    "vertex": 15, "line": 1, "triangle": 2, "quad": 3,
    "line3": 8, "triangle6": 9, "quad9": 10, "quad8": 16,
    "hexahedron": 5, "hexahedron20": 17, "hexahedron27": 12, "wedge": 6, "wedge15": 18, "wedge18": 13,
}
#: The columns of a meshio (VTK-order) cell that give Gmsh's node order, for the types whose
#: orders differ: Gmsh numbers a hexahedron's edges 0-1, 0-3, 0-4, 1-2, 1-5, 2-3, 2-6, 3-7,
#: 4-5, 4-7, 5-6, 6-7 and its faces bottom, y-min, x-min, x-max, y-max, top (the Gmsh manual's
#: "Node ordering"), VTK its edges bottom, top, vertical and its faces x-min, x-max, y-min,
#: y-max, bottom, top; a prism's edges 0-1, 0-2, 0-3, 1-2, 1-4, 2-5, 3-4, 3-5, 4-5 and side
#: faces 0-1-4-3, 0-2-5-3, 1-2-5-4 against VTK's bottom, top, vertical edges and faces
#: 0-1-4-3, 1-2-5-4, 2-0-3-5. tests/test_extrude.py checks every node against the position
#: Gmsh's reference element gives it, and meshio's own table where it has one (not wedge18).
GMSH_ORDER = {
    "wedge15": [0, 1, 2, 3, 4, 5, 6, 8, 12, 7, 13, 14, 9, 11, 10],
    "wedge18": [0, 1, 2, 3, 4, 5, 6, 8, 12, 7, 13, 14, 9, 11, 10, 15, 17, 16],
    "hexahedron20": [0, 1, 2, 3, 4, 5, 6, 7, 8, 11, 16, 9, 17, 10, 18, 19, 12, 15, 13, 14],
    "hexahedron27": [0, 1, 2, 3, 4, 5, 6, 7, 8, 11, 16, 9, 17, 10, 18, 19, 12, 15, 13, 14,
                     24, 22, 20, 21, 23, 25, 26],
}

_SIZE_T = np.dtype("<u8")
_INT = np.dtype("<i4")
_DOUBLE = np.dtype("<f8")
#: The "one" a binary file starts with, by which a reader tells the byte order.
_ONE = np.array([1], dtype=_INT).tobytes()


@dataclass
class _Block:
    """A run of cells of one type on one entity, with their physical tag (the first one
    for the 2.2 format, which has one per element)."""

    dim: int
    tag: int
    kind: str
    data: np.ndarray
    physical: np.ndarray


@dataclass
class _Model:
    points: np.ndarray  # (n, 3)
    names: list[tuple[int, int, str]]  # (dim, tag, name), sorted
    blocks: list[_Block]
    entities: list[tuple[int, int]]  # (dim, tag), sorted
    entity_physical: dict[tuple[int, int], list[int]]
    node_entity: np.ndarray  # index into entities, per node


def _tags(mesh: meshio.Mesh, key: str) -> list[np.ndarray] | None:
    data = mesh.cell_data.get(key)
    if data is None or len(data) != len(mesh.cells):
        return None
    return [np.asarray(d, dtype=np.int64).reshape(-1) for d in data]


def _model(mesh: meshio.Mesh) -> _Model | None:
    """The entities, blocks and node classification of ``mesh``; None without physical tags."""
    physical = _tags(mesh, "gmsh:physical")
    if physical is None:
        return None
    geometrical = _tags(mesh, "gmsh:geometrical")
    if geometrical is None:
        geometrical = [np.ones(len(b.data), dtype=np.int64) for b in mesh.cells]
    pts = np.asarray(mesh.points, dtype=np.float64)
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    n = len(pts)

    # Blocks: one per run of equal geometrical tag within a meshio block, in order, so a mesh
    # read back lists its cells in the order they were given.
    blocks: list[_Block] = []
    entity_phys: dict[tuple[int, int], list[int]] = {}
    for cb, phys, geo in zip(mesh.cells, physical, geometrical, strict=True):
        data = np.asarray(cb.data, dtype=np.int64)
        if len(data) == 0:
            continue
        if cb.type not in GMSH_TYPE:
            raise ValueError(f"the msh writer has no element type for cell type {cb.type!r}")
        if cb.type in GMSH_ORDER:
            data = data[:, GMSH_ORDER[cb.type]]
        cuts = [0, *(np.flatnonzero(np.diff(geo)) + 1).tolist(), len(data)]
        for a, b in zip(cuts[:-1], cuts[1:]):
            ent = (int(cb.dim), int(geo[a]))
            blocks.append(_Block(*ent, cb.type, data[a:b], phys[a:b]))
            tags = entity_phys.setdefault(ent, [])
            part = phys[a:b]
            for tag in ([int(part[0])] if part.min() == part.max() else np.unique(part).tolist()):
                if tag not in tags:
                    tags.append(tag)
    # A group holding cells of several entities (a case of regions' "domain", whose cells carry
    # their region's tag) is given to each entity through its cell set.
    for name, (tag, dim) in mesh.field_data.items():
        per_block = mesh.cell_sets.get(name)
        if per_block is None or len(per_block) != len(mesh.cells):
            continue
        for cb, idx, geo in zip(mesh.cells, per_block, geometrical, strict=True):
            if int(cb.dim) != int(dim) or len(idx) == 0:
                continue
            for g in np.unique(geo[np.asarray(idx, dtype=np.int64)]).tolist():
                tags = entity_phys[(int(cb.dim), int(g))]
                if int(tag) not in tags:
                    tags.append(int(tag))
    entities = sorted(entity_phys)
    index = {ent: k for k, ent in enumerate(entities)}

    # Each node goes on the lowest-dimension entity using it (Gmsh classifies boundary nodes on
    # curves); nodes no cell uses go with the first entity of the highest dimension.
    node_entity = np.full(n, -1, dtype=np.int64)
    node_dim = np.full(n, 99, dtype=np.int64)
    for blk in blocks:
        better = np.zeros(n, dtype=bool)
        better[blk.data.ravel()] = True
        better &= blk.dim < node_dim
        node_dim[better] = blk.dim
        node_entity[better] = index[(blk.dim, blk.tag)]
    top = max(range(len(entities)), key=lambda k: entities[k][0])
    node_entity[node_entity < 0] = top

    names = []
    for name, (tag, dim) in mesh.field_data.items():
        if '"' in name:
            raise ValueError(f"a Gmsh physical name cannot contain '\"': {name!r}")
        names.append((int(dim), int(tag), name))
    return _Model(pts, sorted(names), blocks, entities, entity_phys, node_entity)


def _plain(mesh: meshio.Mesh) -> meshio.Mesh:
    """``mesh`` without cell/point sets, which meshio's writers would turn into extra arrays."""
    return meshio.Mesh(mesh.points, mesh.cells, point_data=mesh.point_data, cell_data=mesh.cell_data,
                       field_data=mesh.field_data)


def _physical_names(model: _Model) -> str:
    if not model.names:
        return ""
    lines = "".join(f'{dim} {tag} "{name}"\n' for dim, tag, name in model.names)
    return f"$PhysicalNames\n{len(model.names)}\n{lines}$EndPhysicalNames\n"


def _entity_records(model: _Model) -> list[tuple[int, int, np.ndarray, list[int], list[int]]]:
    """(dim, tag, position or box, physical tags, bounding entities) of each entity."""
    pts = model.points
    curves = [tag for dim, tag in model.entities if dim == 1]
    surfaces = sum(1 for dim, _ in model.entities if dim == 2)
    out = []
    for k, (dim, tag) in enumerate(model.entities):
        # Its nodes and those its cells use: a mask, cheaper than gathering 4 points a cell.
        used = model.node_entity == k
        for b in model.blocks:
            if (b.dim, b.tag) == (dim, tag):
                used[b.data.ravel()] = True
        box = pts[used]
        lo, hi = box.min(axis=0), box.max(axis=0)
        values = lo if dim == 0 else np.concatenate([lo, hi])
        # With one surface its boundary is every curve; with several we cannot tell.
        bounding = curves if dim == 2 and surfaces == 1 else []
        out.append((dim, tag, values, model.entity_physical[(dim, tag)], bounding))
    return out


def _node_runs(model: _Model) -> list[tuple[int, int]]:
    """(first, end) of each run of consecutive nodes on one entity: node blocks in index order,
    so readers that number nodes by position (meshio) keep our numbering."""
    n = len(model.points)
    if n == 0:
        return []
    cuts = [0, *(np.flatnonzero(np.diff(model.node_entity)) + 1).tolist(), n]
    return list(zip(cuts[:-1], cuts[1:]))


def write_msh41(mesh: meshio.Mesh, path: Path, binary: bool = False) -> None:
    """Gmsh 4.1, ASCII or binary."""
    model = _model(mesh)
    if model is None:
        # Nothing to group by: meshio's writer handles the single-block meshes this leaves.
        meshio.write(path, _plain(mesh), file_format="gmsh", binary=binary)
        return
    runs = _node_runs(model)
    n = len(model.points)
    total = sum(len(b.data) for b in model.blocks)
    counts = [sum(1 for e in model.entities if e[0] == d) for d in range(4)]
    if binary:
        with open(path, "wb") as fb:
            fb.write(b"$MeshFormat\n4.1 1 8\n" + _ONE + b"\n$EndMeshFormat\n")
            fb.write(_physical_names(model).encode())
            fb.write(b"$Entities\n" + np.array(counts, _SIZE_T).tobytes())
            for dim, tag, values, phys, bounding in _entity_records(model):
                fb.write(np.array([tag], _INT).tobytes() + values.astype(_DOUBLE).tobytes())
                fb.write(np.array([len(phys)], _SIZE_T).tobytes() + np.array(phys, _INT).tobytes())
                if dim >= 1:
                    fb.write(np.array([len(bounding)], _SIZE_T).tobytes())
                    fb.write(np.array(bounding, _INT).tobytes())
            fb.write(b"\n$EndEntities\n$Nodes\n")
            fb.write(np.array([len(runs), n, 1, n], _SIZE_T).tobytes())
            for a, b in runs:
                dim, tag = model.entities[model.node_entity[a]]
                fb.write(np.array([dim, tag, 0], _INT).tobytes() + np.array([b - a], _SIZE_T).tobytes())
                fb.write(np.arange(a + 1, b + 1, dtype=_SIZE_T).tobytes())
                fb.write(model.points[a:b].astype(_DOUBLE).tobytes())
            fb.write(b"\n$EndNodes\n$Elements\n")
            fb.write(np.array([len(model.blocks), total, 1, total], _SIZE_T).tobytes())
            first = 1
            for blk in model.blocks:
                m = len(blk.data)
                fb.write(np.array([blk.dim, blk.tag, GMSH_TYPE[blk.kind]], _INT).tobytes())
                fb.write(np.array([m], _SIZE_T).tobytes())
                ids = np.arange(first, first + m, dtype=np.int64).reshape(-1, 1)
                fb.write(np.hstack([ids, blk.data + 1]).astype(_SIZE_T).tobytes())
                first += m
            fb.write(b"\n$EndElements\n")
        return
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n")
        fh.write(_physical_names(model))
        fh.write("$Entities\n" + " ".join(map(str, counts)) + "\n")
        for dim, tag, values, phys, bounding in _entity_records(model):
            # A point has a position, the others a box; then the physical tags, then (curves,
            # surfaces) the bounding entities of one dimension less.
            head = f"{tag} " + " ".join(repr(float(v)) for v in values)
            head += f" {len(phys)}" + "".join(f" {p}" for p in phys)
            if dim >= 1:
                head += f" {len(bounding)}" + "".join(f" {c}" for c in bounding)
            fh.write(head + "\n")
        fh.write("$EndEntities\n")
        fh.write(f"$Nodes\n{len(runs)} {n} 1 {n}\n")
        for a, b in runs:
            dim, tag = model.entities[model.node_entity[a]]
            fh.write(f"{dim} {tag} 0 {b - a}\n")
            write_table(fh, np.arange(a + 1, b + 1))
            write_table(fh, None, model.points[a:b])
        fh.write("$EndNodes\n")
        fh.write(f"$Elements\n{len(model.blocks)} {total} 1 {total}\n")
        first = 1
        for blk in model.blocks:
            m = len(blk.data)
            fh.write(f"{blk.dim} {blk.tag} {GMSH_TYPE[blk.kind]} {m}\n")
            ids = np.arange(first, first + m, dtype=np.int64).reshape(-1, 1)
            write_table(fh, np.hstack([ids, blk.data + 1]))
            first += m
        fh.write("$EndElements\n")


def write_msh22(mesh: meshio.Mesh, path: Path, binary: bool = False) -> None:
    """Gmsh 2.2 (what gmshToFoam and older readers take), ASCII or binary: each element with
    its physical and elementary tag. The format has one physical tag per element, so an element
    of a case of regions carries its region's, and "domain" is only a name."""
    model = _model(mesh)
    if model is None:
        meshio.write(path, _plain(mesh), file_format="gmsh22", binary=binary)
        return
    n = len(model.points)
    total = sum(len(b.data) for b in model.blocks)
    mode = "wb" if binary else "w"
    with open(path, mode) as f:
        out: IO = f
        put = out.write if binary else (lambda s: out.write(s.decode()))
        head = b"$MeshFormat\n2.2 1 8\n" + _ONE + b"\n$EndMeshFormat\n" if binary else b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
        put(head + _physical_names(model).encode() + f"$Nodes\n{n}\n".encode())
        ids = np.arange(1, n + 1, dtype=np.int64)
        if binary:
            rec = np.empty(n, dtype=[("id", _INT), ("xyz", _DOUBLE, (3,))])
            rec["id"] = ids
            rec["xyz"] = model.points
            put(rec.tobytes() + b"\n")
        else:
            write_table(out, ids, model.points)
        put(f"$EndNodes\n$Elements\n{total}\n".encode())
        first = 1
        for blk in model.blocks:
            m = len(blk.data)
            rows = np.column_stack([
                np.arange(first, first + m), np.full(m, GMSH_TYPE[blk.kind]), np.full(m, 2),
                blk.physical, np.full(m, blk.tag), blk.data + 1,
            ])
            if binary:
                put(np.array([GMSH_TYPE[blk.kind], m, 2], _INT).tobytes())
                put(np.delete(rows, [1, 2], axis=1).astype(_INT).tobytes())
            else:
                write_table(out, rows)
            first += m
        put(b"\n$EndElements\n" if binary else b"$EndElements\n")
