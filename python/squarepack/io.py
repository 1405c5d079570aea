"""Mesh conversion to meshio and mesh files for solvers.

Everything here works on plain numpy arrays, so it is usable (and tested) without meshing
anything. Boundary loops become named physical groups that solvers can address:
Gmsh physical groups (1D per loop, 2D "domain"), Abaqus node sets per loop; a case of
regions adds a 2D group / element set per region, and its loops are its named curves
(interfaces between regions included).

Two formats are written here rather than by meshio, because meshio's output is not what a
solver needs:

* Gmsh 4.1: meshio's writer cannot put quads and triangles on one surface (it requires one
  cell block per entity) and writes zero entity bounding boxes.
* Abaqus .inp: meshio names the elements CAX4P / R3D3 (axisymmetric pore pressure, rigid)
  and writes boundary lines as beam elements; here plane elements (CPS4 / CPS3) and node
  sets per loop are written, and boundary lines are left out (they would add stiffness).

The other formats in :data:`MESH_WRITERS` go through meshio. The formats meshio has that
would lose part of a squarepack mesh are refused, with the reason, by :func:`check_writable`
(:data:`MESH_WRITERS_REFUSED`), as are those whose module is not installed: the one rule of
what can be written, for :func:`write_mesh`, ``Result.write`` and the command line.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from importlib.util import find_spec
from pathlib import Path
from typing import IO, Optional

import meshio
import numpy as np
from meshio import extension_to_filetypes

from ._core import InputError

#: meshio's format names, from its public extension table.
_MESHIO_FORMATS = frozenset(name for names in extension_to_filetypes.values() for name in names)
#: Gmsh element type of each cell type our msh 4.1 writer writes (linear cells, whose node
#: order is the same in Gmsh and meshio).
_GMSH_TYPE = {"vertex": 15, "line": 1, "triangle": 2, "quad": 3}

DOMAIN_GROUP = "domain"
"""Name of the 2D physical group / cell set holding every element."""

ABAQUS_ELEMENT_TYPES: dict[str, str] = {"quad": "CPS4", "triangle": "CPS3"}
"""Plane-stress elements, the usual 2D default; pass others to :func:`write_mesh`."""

_MSH_FORMATS = {"msh", "msh41", "gmsh", "gmsh41"}
_MSH22_FORMATS = {"msh22", "gmsh22"}
_INP_FORMATS = {"inp", "abaqus"}
_ELEMENT_TYPES_2D = {"triangle", "quad"}
# Higher-order cells list their corner nodes first in meshio's order, so reading keeps those.
_CORNERS = {"quad": 4, "quad8": 4, "quad9": 4, "triangle": 3, "triangle6": 3, "triangle7": 3}


def _as_index_array(a: object, width: int, name: str) -> np.ndarray:
    arr = np.asarray(a, dtype=np.int64)
    if arr.size == 0:
        return np.zeros((0, width), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError(f"{name} must have shape (m, {width}), got {arr.shape}")
    return arr


def to_meshio(
    points: np.ndarray,
    quads: np.ndarray,
    triangles: np.ndarray,
    boundary_edges: np.ndarray,
    boundary_edge_loop: np.ndarray,
    loop_names: Sequence[str],
    node_loop: np.ndarray,
    element_region: np.ndarray | None = None,
    region_names: Sequence[str] = (),
    point_groups: Optional[dict[str, int]] = None,
    loop_groups: Optional[dict[str, Sequence[int]]] = None,
) -> meshio.Mesh:
    """A meshio mesh with the boundary loops as named groups.

    Cells: one "quad" block, one "triangle" block if there are triangles, and one "line"
    block per boundary loop (so each loop is one Gmsh curve entity). Groups are carried three
    ways, for the writers that read each: ``gmsh:physical`` / ``gmsh:geometrical`` cell data
    with ``field_data`` ``{name: [tag, dim]}`` (loop i has tag i + 1 and dimension 1, "domain"
    tag len(loop_names) + 1 and dimension 2; tags are distinct across dimensions so formats
    without dimensions stay unambiguous), ``cell_sets`` ``{name: [indices per block]}``, and
    ``point_sets`` ``{loop name: nodes with node_loop == i}``.

    A case of regions passes ``element_region`` (the region index of each element, quads
    first) and ``region_names``; then each region is a surface of its own (geometrical tag
    j + 1) and a group of its own (tag len(loop_names) + 2 + j, dimension 2), besides
    "domain", and the "loops" are its named curves: ``boundary_edges`` every mesh edge along
    a curve (interfaces between regions included) and each curve's node set the nodes of its
    edges (a node where curves meet is in each), since one ``node_loop`` per node cannot say
    that. The elements keep their order. ``point_groups`` (name → node, the embedded points)
    become node sets of one node each; ``loop_groups`` (name → the indices into
    ``loop_names`` of the curves a loop of the outer boundary is made of) a cell set over
    those curves' lines and a node set of their nodes (a name some curve already has is
    left out).
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"points must have shape (n, 2), got {pts.shape}")
    n = len(pts)
    q = _as_index_array(quads, 4, "quads")
    t = _as_index_array(triangles, 3, "triangles")
    e = _as_index_array(boundary_edges, 2, "boundary_edges")
    loop_of_edge = np.asarray(boundary_edge_loop, dtype=np.int64).reshape(-1)
    loops = np.asarray(node_loop, dtype=np.int64).reshape(-1)
    names = list(loop_names)

    if len(loop_of_edge) != len(e):
        raise ValueError(
            f"boundary_edge_loop has {len(loop_of_edge)} entries for {len(e)} boundary edges"
        )
    if len(loops) != n:
        raise ValueError(f"node_loop has {len(loops)} entries for {n} points")
    for arr, what in ((q, "quads"), (t, "triangles"), (e, "boundary_edges")):
        if arr.size and (arr.min() < 0 or arr.max() >= n):
            raise ValueError(f"{what} refer to nodes outside 0..{n - 1}")
    if len(set(names)) != len(names) or DOMAIN_GROUP in names or any(not s for s in names):
        raise ValueError(
            f"loop names must be distinct, non-empty and not {DOMAIN_GROUP!r}: {names}"
        )
    for arr, what in ((loop_of_edge, "boundary_edge_loop"), (loops[loops >= 0], "node_loop")):
        if arr.size and arr.max() >= len(names):
            raise ValueError(f"{what} names loop {arr.max()} but there are {len(names)} names")
    if len(q) == 0 and len(t) == 0:
        raise ValueError("the mesh has no elements")
    regions = list(region_names)
    region = None
    if regions:
        if element_region is None:
            raise ValueError("region_names given without element_region (the region of each element)")
        region = np.asarray(element_region, dtype=np.int64).reshape(-1)
        if len(region) != len(q) + len(t):
            raise ValueError(f"element_region has {len(region)} entries for {len(q) + len(t)} elements")
        if region.min() < 0 or region.max() >= len(regions):
            raise ValueError(f"element_region names regions outside 0..{len(regions) - 1}")
        groups = [*names, *regions]
        if len(set(groups)) != len(groups) or DOMAIN_GROUP in regions or any(not s for s in regions):
            raise ValueError(
                f"region names must be distinct, non-empty, not {DOMAIN_GROUP!r} and not a curve's name: {regions}"
            )

    domain_tag = len(names) + 1
    cells: list[tuple[str, np.ndarray]] = []
    physical: list[np.ndarray] = []
    geometrical: list[np.ndarray] = []
    block_group: list[str] = []
    block_region: list[np.ndarray | None] = []
    first = 0
    for kind, arr in (("quad", q), ("triangle", t)):
        if len(arr) or (kind == "quad" and len(t) == 0):
            cells.append((kind, arr))
            if region is None:
                physical.append(np.full(len(arr), domain_tag, dtype=np.int64))
                geometrical.append(np.ones(len(arr), dtype=np.int64))
                block_region.append(None)
            else:
                # The region's tag per element; "domain" joins through its cell set.
                of_block = region[first : first + len(arr)]
                physical.append(domain_tag + 1 + of_block)
                geometrical.append(of_block + 1)
                block_region.append(of_block)
            block_group.append(DOMAIN_GROUP)
        first += len(arr)
    for i, name in enumerate(names):
        edges = e[loop_of_edge == i]
        if len(edges):
            cells.append(("line", edges))
            physical.append(np.full(len(edges), i + 1, dtype=np.int64))
            geometrical.append(np.full(len(edges), i + 1, dtype=np.int64))
            block_group.append(name)

    field_data = {name: np.array([i + 1, 1]) for i, name in enumerate(names)}
    field_data[DOMAIN_GROUP] = np.array([domain_tag, 2])
    cell_sets = {
        group: [
            np.arange(len(block[1])) if owner == group else np.zeros(0, dtype=np.int64)
            for block, owner in zip(cells, block_group, strict=True)
        ]
        for group in [DOMAIN_GROUP, *names]
    }
    for j, name in enumerate(regions):
        field_data[name] = np.array([domain_tag + 1 + j, 2])
        cell_sets[name] = [np.flatnonzero(of_block == j) for of_block in block_region if of_block is not None]
        cell_sets[name] += [np.zeros(0, dtype=np.int64)] * (len(cells) - len(cell_sets[name]))
    if regions:
        point_sets = {name: np.unique(e[loop_of_edge == i]) for i, name in enumerate(names)}
    else:
        point_sets = {name: np.flatnonzero(loops == i) for i, name in enumerate(names)}
    line_block = {}
    for k, (kind, _) in enumerate(cells):
        if kind == "line":
            line_block[block_group[k]] = k
    for name, members in (loop_groups or {}).items():
        if name in cell_sets or name in point_sets or not name:
            continue
        blocks = {line_block[names[i]] for i in members if names[i] in line_block}
        cell_sets[name] = [
            np.arange(len(cells[k][1])) if k in blocks else np.zeros(0, dtype=np.int64)
            for k in range(len(cells))
        ]
        point_sets[name] = np.unique(np.concatenate([cells[k][1].ravel() for k in blocks])) if blocks else np.zeros(0, np.int64)
    for name, node in (point_groups or {}).items():
        if name in point_sets or name in cell_sets or not name:
            raise ValueError(f"point group {name!r} is empty or the name of another group")
        if not 0 <= int(node) < n:
            raise ValueError(f"point group {name!r} names node {node}, outside 0..{n - 1}")
        point_sets[name] = np.array([int(node)], dtype=np.int64)
    pts3 = np.column_stack([pts[:, :2], np.zeros(n)]) if pts.shape[1] == 2 else pts.copy()
    return meshio.Mesh(
        pts3,
        cells,
        cell_data={"gmsh:physical": physical, "gmsh:geometrical": geometrical},
        field_data=field_data,
        cell_sets=cell_sets,
        point_sets=point_sets,
    )


#: The formats that give a squarepack mesh (quads, maybe triangles, and one line block per
#: boundary loop) back whole, each with the module it needs beyond numpy and meshio. Checked
#: with meshio 5.3.5 by writing plate_hole in both kinds and reading it back (avsucd and svg,
#: which meshio does not read back, by their element counts). "msh41" and "inp" are written
#: here; the others by meshio.
MESH_WRITERS: dict[str, str | None] = {
    "msh41": None, "gmsh22": None, "inp": None, "vtu": None, "vtk": None, "xdmf": "h5py",
    "exodus": "netCDF4", "medit": None, "nastran": None, "netgen": None, "mdpa": None,
    "permas": None, "ply": None, "avsucd": None, "svg": None,
}

#: meshio's writers that would write a squarepack mesh empty, wrong or not at all, and why.
MESH_WRITERS_REFUSED: dict[str, str] = {
    "stl": "STL holds only triangles, so the quads would be left out",
    "off": "meshio's OFF writer keeps only the triangles, so the quads would be left out",
    "wkt": "meshio's WKT writer keeps only triangles, so the file would be empty",
    "obj": "meshio's Wavefront OBJ writer refuses the boundary line cells",
    "dolfin-xml": "DOLFIN XML holds only triangles and tetrahedra (FEniCS reads .xdmf)",
    "tetgen": "TetGen .node/.ele files hold tetrahedra",
    "tecplot": "meshio's Tecplot writer fails on a squarepack mesh",
    "su2": "meshio's SU2 writer fails on a squarepack mesh",
    "ugrid": "meshio's UGRID writer fails on a squarepack mesh",
    "flac3d": "meshio's FLAC3D writer fails on a squarepack mesh",
    "med": "meshio's MED writer takes one block per cell type, and each boundary loop is its own line block",
    "cgns": "meshio cannot read back the CGNS file it writes for this mesh",
    "h5m": "meshio's H5M writer fails on a squarepack mesh",
    "hmf": "meshio's HMF writer writes cell data that do not match the cells",
}

#: ``fmt`` names of the two formats written here, besides meshio's own names.
_FMT_ALIASES = {
    **{name: "msh41" for name in _MSH_FORMATS},
    **{name: "gmsh22" for name in _MSH22_FORMATS},
    **{name: "inp" for name in _INP_FORMATS},
}


def _installed(writer: str) -> bool:
    need = MESH_WRITERS.get(writer)
    return need is None or find_spec(need) is not None


def writable_formats() -> list[str]:
    """The ``fmt`` names :func:`write_mesh` writes whole, with the modules they need installed."""
    names = {alias for alias, writer in _FMT_ALIASES.items() if _installed(writer)}
    return sorted(names | {w for w in MESH_WRITERS if _installed(w)})


def writable_extensions() -> list[str]:
    """The file extensions :func:`write_mesh` writes whole, with the modules they need installed."""
    exts = {
        ext for ext, names in extension_to_filetypes.items()
        if names[0] in MESH_WRITERS and _installed(names[0])
    }
    return sorted(exts | {".msh", ".inp"})


def _format_for(path: Path, fmt: str | None) -> str | None:
    """The writer ``fmt`` or the extension of ``path`` names (ours for msh 4.1 and inp,
    otherwise a meshio format name); None when it names none."""
    if fmt is not None:
        key = fmt.lower().lstrip(".")
        if key in _FMT_ALIASES:
            return _FMT_ALIASES[key]
        if key in _MESHIO_FORMATS:
            return key
        return extension_to_filetypes.get("." + key, [None])[0]
    name = path.name.lower()
    # Longest match first, so ".vol.gz" wins over ".gz".
    for ext in sorted(extension_to_filetypes, key=len, reverse=True):
        if name.endswith(ext):
            return {".msh": "msh41", ".inp": "inp"}.get(ext, extension_to_filetypes[ext][0])
    return None


def check_writable(path: str | os.PathLike[str], fmt: str | None = None) -> str:
    """The writer :func:`write_mesh` uses for ``path`` (or ``fmt``), or an :class:`InputError`
    naming ``path`` and why a squarepack mesh cannot be written there: an unknown extension
    or format, a format that cannot hold the mesh (:data:`MESH_WRITERS_REFUSED`), or one whose
    module is not installed (:data:`MESH_WRITERS`)."""
    where = os.fspath(path)
    writer = _format_for(Path(path), fmt)
    use = f"use one of {' '.join(writable_extensions())}"
    if writer is None and fmt is not None:
        raise InputError(f"{where}: unknown mesh format {fmt!r}; use one of {', '.join(writable_formats())}")
    if writer is None:
        ext = "".join(Path(path).suffixes)
        what = f"no mesh format has the extension {ext!r}" if ext else "the format is named by the extension"
        raise InputError(f"{where}: {what}; {use}")
    if writer in MESH_WRITERS_REFUSED:
        raise InputError(f"{where}: cannot write {writer} files: {MESH_WRITERS_REFUSED[writer]}; {use}")
    if writer not in MESH_WRITERS:
        raise InputError(f"{where}: squarepack does not write {writer} files; {use}")
    need = MESH_WRITERS[writer]
    if not _installed(writer):
        raise InputError(
            f"{where}: writing {writer} files needs the {need} package, which is not installed "
            f"(pip install {need})"
        )
    return writer


def _without_sets(mesh: meshio.Mesh) -> meshio.Mesh:
    """A shallow copy without cell/point sets, which meshio would turn into extra arrays
    (with a warning) in formats that cannot store them."""
    return meshio.Mesh(
        mesh.points,
        mesh.cells,
        point_data=mesh.point_data,
        cell_data=mesh.cell_data,
        field_data=mesh.field_data,
    )


def write_mesh(
    mesh: meshio.Mesh,
    path: str | os.PathLike[str],
    fmt: str | None = None,
    abaqus_element_types: dict[str, str] | None = None,
) -> None:
    """Write ``mesh`` to ``path`` in the format its extension names, or ``fmt``.

    ``.msh`` is Gmsh 4.1 (ASCII); ``fmt="msh22"`` (or meshio's ``"gmsh22"``) gives Gmsh 2.2
    ASCII. ``.inp`` is Abaqus with ``abaqus_element_types`` (default
    :data:`ABAQUS_ELEMENT_TYPES`). The other formats of :func:`writable_formats` are written by
    meshio; any other is refused by :func:`check_writable` before a file is opened.
    """
    writer = check_writable(path, fmt)
    p = Path(path)
    if writer == "msh41":
        _write_msh41(mesh, p)
    elif writer == "inp":
        _write_inp(mesh, p, abaqus_element_types or ABAQUS_ELEMENT_TYPES)
    elif writer == "gmsh22":
        meshio.write(p, _without_sets(mesh), file_format="gmsh22", binary=False)
    else:
        meshio.write(p, _without_sets(mesh), file_format=writer)


def _cell_tag_arrays(mesh: meshio.Mesh, key: str) -> list[np.ndarray] | None:
    data = mesh.cell_data.get(key)
    if data is None or len(data) != len(mesh.cells):
        return None
    return [np.asarray(d, dtype=np.int64).reshape(-1) for d in data]


def _write_msh41(mesh: meshio.Mesh, path: Path) -> None:
    """Gmsh 4.1 ASCII with one entity per (dimension, geometrical tag), several element
    types per entity, and each entity's physical tags and bounding box."""
    physical = _cell_tag_arrays(mesh, "gmsh:physical")
    geometrical = _cell_tag_arrays(mesh, "gmsh:geometrical")
    if physical is None:
        # Nothing to group by: meshio's writer handles the single-block meshes this leaves.
        meshio.write(path, _without_sets(mesh), file_format="gmsh", binary=False)
        return
    if geometrical is None:
        geometrical = [np.ones(len(b.data), dtype=np.int64) for b in mesh.cells]
    pts = np.asarray(mesh.points, dtype=np.float64)
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    n = len(pts)

    # Element blocks: one per run of equal geometrical tag within a meshio block, in order,
    # so a mesh read back lists its cells in the order they were given.
    blocks: list[tuple[int, int, str, np.ndarray]] = []
    entity_phys: dict[tuple[int, int], list[int]] = {}
    for cb, phys, geo in zip(mesh.cells, physical, geometrical, strict=True):
        data = np.asarray(cb.data, dtype=np.int64)
        if len(data) == 0:
            continue
        cuts = np.flatnonzero(np.diff(geo)) + 1
        for part in np.split(np.arange(len(data)), cuts):
            ent = (int(cb.dim), int(geo[part[0]]))
            blocks.append((*ent, cb.type, data[part]))
            tags = entity_phys.setdefault(ent, [])
            for tag in np.unique(phys[part]).tolist():
                if tag not in tags:
                    tags.append(tag)
    # A group holding cells of several entities (a case of regions' "domain", whose cells
    # carry their region's tag) is given to each entity through its cell set.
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

    # Each node goes in the node block of the lowest-dimension entity using it (Gmsh
    # classifies boundary nodes on curves); nodes no cell uses go with the first surface.
    node_entity = np.full(n, -1, dtype=np.int64)
    node_dim = np.full(n, 99, dtype=np.int64)
    index = {ent: k for k, ent in enumerate(entities)}
    for dim, geo, _, data in blocks:
        nodes = np.unique(data)
        better = dim < node_dim[nodes]
        node_dim[nodes[better]] = dim
        node_entity[nodes[better]] = index[(dim, geo)]
    top = max(range(len(entities)), key=lambda k: entities[k][0])
    node_entity[node_entity < 0] = top

    curves = [ent[1] for ent in entities if ent[0] == 1]
    surfaces = [ent for ent in entities if ent[0] == 2]

    with open(path, "w", encoding="utf-8") as fh:
        fh.write("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n")
        if mesh.field_data:
            fh.write(f"$PhysicalNames\n{len(mesh.field_data)}\n")
            for name, (tag, dim) in sorted(
                mesh.field_data.items(), key=lambda kv: (kv[1][1], kv[1][0])
            ):
                if '"' in name:
                    raise ValueError(f"a Gmsh physical name cannot contain '\"': {name!r}")
                fh.write(f'{int(dim)} {int(tag)} "{name}"\n')
            fh.write("$EndPhysicalNames\n")

        counts = [sum(1 for e in entities if e[0] == d) for d in range(4)]
        fh.write("$Entities\n" + " ".join(map(str, counts)) + "\n")
        for k, (dim, tag) in enumerate(entities):
            members = np.flatnonzero(node_entity == k)
            used = np.unique(np.concatenate([b[3].ravel() for b in blocks if b[:2] == (dim, tag)]))
            box = pts[np.union1d(members, used)]
            lo, hi = box.min(axis=0), box.max(axis=0)
            phys = entity_phys[(dim, tag)]
            # A point entity has a position, the others a box; then physical tags, then
            # (curves, surfaces) the bounding entities of one dimension less.
            box_values = lo if dim == 0 else np.concatenate([lo, hi])
            head = f"{tag} " + " ".join(f"{v:.17g}" for v in box_values)
            head += f" {len(phys)}" + "".join(f" {p}" for p in phys)
            if dim == 1:
                head += " 0"
            elif dim >= 2:
                # With one surface its boundary is every curve; with several we cannot tell.
                bounding = curves if dim == 2 and len(surfaces) == 1 else []
                head += f" {len(bounding)}" + "".join(f" {c}" for c in bounding)
            fh.write(head.rstrip() + "\n")
        fh.write("$EndEntities\n")

        # Node blocks are runs of consecutive nodes on one entity, so the file lists nodes in
        # index order: readers that number nodes by position (meshio) keep our numbering.
        starts = np.flatnonzero(np.diff(node_entity)) + 1 if n else np.zeros(0, dtype=np.int64)
        runs = np.split(np.arange(n), starts) if n else []
        fh.write(f"$Nodes\n{len(runs)} {n} 1 {n}\n")
        for run in runs:
            dim, tag = entities[node_entity[run[0]]]
            fh.write(f"{dim} {tag} 0 {len(run)}\n")
            _savetxt(fh, (run + 1).reshape(-1, 1), "%d")
            _savetxt(fh, pts[run], "%.17g")
        fh.write("$EndNodes\n")

        total = sum(len(b[3]) for b in blocks)
        fh.write(f"$Elements\n{len(blocks)} {total} 1 {total}\n")
        first = 1
        for dim, tag, kind, data in blocks:
            if kind not in _GMSH_TYPE:
                raise ValueError(f"the msh 4.1 writer has no element type for cell type {kind!r}")
            fh.write(f"{dim} {tag} {_GMSH_TYPE[kind]} {len(data)}\n")
            ids = np.arange(first, first + len(data)).reshape(-1, 1)
            _savetxt(fh, np.hstack([ids, np.asarray(data) + 1]), "%d")
            first += len(data)
        fh.write("$EndElements\n")


def _savetxt(fh: IO[str], rows: np.ndarray, fmt: str) -> None:
    if len(rows):
        np.savetxt(fh, rows, fmt=fmt, delimiter=" ")


_ABAQUS_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_\-.]{0,79}$")


def _write_inp(mesh: meshio.Mesh, path: Path, element_types: dict[str, str]) -> None:
    """Abaqus input: nodes (x, y), plane elements, an element set per 2D cell set, a node
    set per point set (the boundary loops, named curves and embedded points) and an
    element-face surface per group of line cells."""
    # meshio's own bookkeeping sets (e.g. gmsh:bounding_entities from a .msh) are not groups.
    cell_sets = {k: v for k, v in mesh.cell_sets.items() if not k.startswith("gmsh:")}
    point_sets = {k: v for k, v in mesh.point_sets.items() if not k.startswith("gmsh:")}
    names = [*cell_sets, *point_sets]
    bad = [s for s in names if not _ABAQUS_NAME.match(s)]
    if bad:
        raise ValueError(
            f"Abaqus set names must start with a letter and hold only letters, digits, "
            f"'_', '-', '.' (at most 80): {bad}"
        )
    pts = np.asarray(mesh.points, dtype=np.float64)
    planar = pts.shape[1] == 2 or np.all(pts[:, 2] == 0.0)
    coords = pts[:, :2] if planar else pts
    n = len(pts)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("*HEADING\nsquarepack mesh\n*NODE\n")
        np.savetxt(
            fh,
            np.column_stack([np.arange(1, n + 1), coords]),
            fmt=["%d"] + ["%.17g"] * coords.shape[1],
            delimiter=", ",
        )
        first = 1
        block_first: list[int | None] = []
        for cb in mesh.cells:
            if cb.type not in _ELEMENT_TYPES_2D:
                block_first.append(None)
                continue
            if cb.type not in element_types:
                raise ValueError(f"no Abaqus element type given for {cb.type!r} cells")
            block_first.append(first)
            data = np.asarray(cb.data, dtype=np.int64)
            if len(data) == 0:
                continue
            fh.write(f"*ELEMENT, TYPE={element_types[cb.type]}\n")
            ids = np.arange(first, first + len(data)).reshape(-1, 1)
            np.savetxt(fh, np.hstack([ids, data + 1]), fmt="%d", delimiter=", ")
            first += len(data)
        for name, per_block in cell_sets.items():
            ids = [
                np.asarray(idx, dtype=np.int64) + start
                for idx, start in zip(per_block, block_first, strict=True)
                if start is not None and len(idx)
            ]
            if ids:
                fh.write(f"*ELSET, ELSET={name}\n")
                _write_id_list(fh, np.concatenate(ids))
        for name, nodes in point_sets.items():
            nodes = np.asarray(nodes, dtype=np.int64)
            if len(nodes):
                fh.write(f"*NSET, NSET={name}\n")
                _write_id_list(fh, nodes + 1)
        _write_surfaces(fh, mesh, cell_sets, block_first)


def _write_surfaces(
    fh: IO[str], mesh: meshio.Mesh, cell_sets: dict, block_first: list[int | None]
) -> None:
    """An element-face surface (``*SURFACE, TYPE=ELEMENT``) per group of line cells (a boundary
    loop or named curve): the faces of the elements along its edges, Abaqus numbering (S1 from
    node 1 to 2, S2 from 2 to 3, ...); along a curve between two regions, both sides' faces."""
    face_of: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for cb, start in zip(mesh.cells, block_first, strict=True):
        if start is None:
            continue
        data = np.asarray(cb.data, dtype=np.int64)
        width = data.shape[1] if data.ndim == 2 else 0
        for e, nodes in enumerate(data.tolist()):
            for k in range(width):
                a, b = nodes[k], nodes[(k + 1) % width]
                face_of.setdefault((min(a, b), max(a, b)), []).append((start + e, k + 1))
    for name, per_block in cell_sets.items():
        faces: list[tuple[int, int]] = []
        for cb, idx, start in zip(mesh.cells, per_block, block_first, strict=True):
            if start is not None or cb.type != "line" or not len(idx):
                continue
            for a, b in np.asarray(cb.data, dtype=np.int64)[np.asarray(idx, dtype=np.int64)].tolist():
                faces.extend(face_of.get((min(a, b), max(a, b)), []))
        if faces:
            fh.write(f"*SURFACE, NAME={name}, TYPE=ELEMENT\n")
            for element, face in sorted(set(faces)):
                fh.write(f"{element}, S{face}\n")


def _write_id_list(fh: IO[str], ids: np.ndarray) -> None:
    # Abaqus data lines hold at most 16 entries.
    per_line = 16
    for k in range(0, len(ids), per_line):
        fh.write(", ".join(map(str, ids[k : k + per_line].tolist())) + "\n")


def read_mesh(path: str | os.PathLike[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points (n, 2) and the quads (m, 4) and triangles (k, 3) of any mesh meshio reads.

    Higher-order cells keep their corner nodes. Raises if the mesh is not planar (z != 0)
    or has no 2D elements.
    """
    mesh = meshio.read(path)
    pts = np.asarray(mesh.points, dtype=np.float64)
    if pts.shape[1] == 3:
        scale = max(float(np.ptp(pts[:, :2], axis=0).max()) if len(pts) else 0.0, 1.0)
        if len(pts) and np.abs(pts[:, 2]).max() > 1e-12 * scale:
            raise ValueError(f"{os.fspath(path)!r} is not a planar mesh in the xy plane")
    quads = [
        np.asarray(c.data)[:, :4]
        for c in mesh.cells
        if c.type.startswith("quad") and c.type in _CORNERS
    ]
    tris = [
        np.asarray(c.data)[:, :3]
        for c in mesh.cells
        if c.type.startswith("triangle") and c.type in _CORNERS
    ]
    if not quads and not tris:
        kinds = sorted({c.type for c in mesh.cells})
        raise ValueError(f"{os.fspath(path)!r} has no quad or triangle cells (found {kinds})")
    q = np.concatenate(quads).astype(np.int64) if quads else np.zeros((0, 4), dtype=np.int64)
    t = np.concatenate(tris).astype(np.int64) if tris else np.zeros((0, 3), dtype=np.int64)
    return np.ascontiguousarray(pts[:, :2]), q, t
