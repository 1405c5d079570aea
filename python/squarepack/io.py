"""Mesh conversion to meshio and mesh files for solvers.

Everything here works on plain numpy arrays, so it is usable (and tested) without meshing
anything. Boundary loops become named physical groups that solvers can address:
Gmsh physical groups (1D per loop, 2D "domain"), Abaqus node sets per loop; a case of
regions adds a 2D group / element set per region, and its loops are its named curves
(interfaces between regions included).

Four formats are written here rather than by meshio, because meshio's output is not what a
solver needs, or not fast enough: Gmsh .msh 4.1 and 2.2, ASCII or binary (:mod:`.msh`),
Abaqus / CalculiX .inp with the element family of the analysis (:mod:`.inp`), and VTU with
each group as a data array named after it (:mod:`.vtu`).

The other formats in :data:`MESH_WRITERS` go through meshio. The formats meshio has that
would lose part of a squarepack mesh are refused, with the reason, by :func:`check_writable`
(:data:`MESH_WRITERS_REFUSED`), as are those whose module is not installed: the one rule of
what can be written, for :func:`write_mesh`, ``Result.write`` and the command line.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from importlib.util import find_spec
from pathlib import Path
from typing import Optional

import meshio
import numpy as np
from meshio import extension_to_filetypes

from ._core import InputError
from .extrude import SOLID_TYPES
from .inp import DEFAULT_ELEMENT, HEX27_REFUSED, QUAD9_REFUSED, check_element, default_element, element_types, write_inp
from .msh import write_msh41, write_msh22
from .vtu import write_vtu

#: meshio's format names, from its public extension table.
_MESHIO_FORMATS = frozenset(name for names in extension_to_filetypes.values() for name in names)

DOMAIN_GROUP = "domain"
"""Name of the 2D physical group / cell set holding every element."""

ABAQUS_ELEMENT_TYPES: dict[str, str] = element_types(DEFAULT_ELEMENT)
"""Plane-stress elements, the usual 2D default; ``element=`` or others to :func:`write_mesh`."""

_MSH_FORMATS = {"msh", "msh41", "gmsh", "gmsh41"}
_MSH22_FORMATS = {"msh22", "gmsh22"}
_INP_FORMATS = {"inp", "abaqus"}
# Higher-order cells list their corner nodes first in meshio's order, so reading keeps those.
_CORNERS = {"quad": 4, "quad8": 4, "quad9": 4, "triangle": 3, "triangle6": 3, "triangle7": 3}


def _as_index_array(a: object, width: int | tuple[int, ...], name: str) -> np.ndarray:
    widths = (width,) if isinstance(width, int) else width
    arr = np.asarray(a, dtype=np.int64)
    if arr.size == 0:
        return np.zeros((0, arr.shape[1] if arr.ndim == 2 and arr.shape[1] in widths else widths[0]), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] not in widths:
        want = " or ".join(f"(m, {w})" for w in widths)
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    return arr


#: meshio cell type of each element width: first order, and second order (quad9 Lagrange,
#: quad8 serendipity, triangle6, and the boundary lines as line3: ends, then the mid node).
QUAD_TYPES = {4: "quad", 8: "quad8", 9: "quad9"}
TRIANGLE_TYPES = {3: "triangle", 6: "triangle6"}
LINE_TYPES = {2: "line", 3: "line3"}
#: The second-order cell types: a mesh holding one is written as a second-order mesh.
SECOND_ORDER_TYPES = frozenset({"quad8", "quad9", "triangle6", "line3", "hexahedron20", "hexahedron27"})
#: The formats an extruded mesh is written to: the ones written here, whose 3D cells, node
#: orders and groups tests/test_extrude.py checks with Gmsh, meshio and CalculiX.
SOLID_WRITERS = ("msh41", "gmsh22", "inp", "vtu")


def mid_edge_nodes(edges: np.ndarray, quads: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """The mid-edge node of each edge (a, b) of ``edges`` (e, 2) in a second-order mesh whose
    ``quads`` (m, 8 or 9) and ``triangles`` (k, 6) list the node of side k (corner k to k + 1)
    in column 4 + k (triangles 3 + k), as Gmsh and meshio do; (e, 3) rows (a, b, mid), the
    node order of a Gmsh/meshio line3. An edge of no element is a ValueError."""
    e = _as_index_array(edges, 2, "edges")
    q = _as_index_array(quads, (8, 9), "quads")
    t = _as_index_array(triangles, 6, "triangles")
    n = int(max(q.max(initial=-1), t.max(initial=-1), e.max(initial=-1))) + 1
    keys, mids = [], []
    for cells, corners in ((q, 4), (t, 3)):
        for k in range(corners):
            a, b = cells[:, k], cells[:, (k + 1) % corners]
            keys.append(np.minimum(a, b) * n + np.maximum(a, b))
            mids.append(cells[:, corners + k])
    key = np.concatenate(keys)
    order = np.argsort(key, kind="stable")
    key, mid = key[order], np.concatenate(mids)[order]
    wanted = np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1])
    at = np.minimum(np.searchsorted(key, wanted), max(len(key) - 1, 0))
    found = key[at] == wanted if len(key) else np.zeros(len(wanted), dtype=bool)
    if not found.all():
        a, b = e[np.flatnonzero(~found)[0]]
        raise ValueError(f"edge ({a}, {b}) is a side of no element")
    return np.column_stack([e, mid[at] if len(key) else np.zeros(0, np.int64)])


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
    block per boundary loop (so each loop is one Gmsh curve entity). A second-order mesh
    passes ``quads`` (m, 9) or (m, 8), ``triangles`` (k, 6) and ``boundary_edges`` (e, 3)
    (:func:`mid_edge_nodes`), which become "quad9" / "quad8", "triangle6" and "line3" blocks
    (Gmsh/meshio node order), and a node set then holds the mid-edge nodes of its edges too.
    Groups are carried three ways, for the writers that read each: ``gmsh:physical`` / ``gmsh:geometrical`` cell data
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
    q = _as_index_array(quads, tuple(QUAD_TYPES), "quads")
    t = _as_index_array(triangles, tuple(TRIANGLE_TYPES), "triangles")
    e = _as_index_array(boundary_edges, tuple(LINE_TYPES), "boundary_edges")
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
    for kind, arr in ((QUAD_TYPES[q.shape[1]], q), (TRIANGLE_TYPES[t.shape[1]], t)):
        if len(arr) or (kind.startswith("quad") and len(t) == 0):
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
            cells.append((LINE_TYPES[e.shape[1]], edges))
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
        if kind in LINE_TYPES.values():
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

#: The formats of :data:`MESH_WRITERS` that cannot hold a second-order mesh (quad8/quad9,
#: triangle6 and line3 cells), and why. Checked with meshio 5.3.5 by writing quad9 and
#: quad8 + triangle6 meshes with line3 boundaries and reading them back (tests/test_io_order2.py):
#: .vtk, .mdpa (and ours: .msh, .vtu, .inp at quad8) give them back whole.
ORDER2_REFUSED: dict[str, str] = {
    "medit": "meshio writes second-order cells to Medit files it cannot read back",
    "nastran": "meshio's Nastran writer has no line3 (boundary) element",
    "netgen": "meshio's Netgen writer has no line3 or quad9 element",
    "permas": "meshio reads a PERMAS quad9 back with its nodes in another order",
    "ply": "PLY holds polygons: the mid-edge nodes would be corners",
    "avsucd": "meshio's AVS-UCD writer has no quad8 or quad9 element",
    "svg": "an SVG picture draws polygons: the mid-edge nodes would be corners",
    "exodus": "not checked here for second-order cells (netCDF4 was not installed); use .msh or .vtu",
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


def check_writable(
    path: str | os.PathLike[str], fmt: str | None = None, quad_type: str = "quad", solid: str | None = None
) -> str:
    """The writer :func:`write_mesh` uses for ``path`` (or ``fmt``), or an :class:`InputError`
    naming ``path`` and why a squarepack mesh cannot be written there: an unknown extension
    or format, a format that cannot hold the mesh (:data:`MESH_WRITERS_REFUSED`), one whose
    module is not installed (:data:`MESH_WRITERS`), or, for a second-order mesh (``quad_type``
    "quad8" or "quad9"), one that cannot hold its elements (:data:`ORDER2_REFUSED`; Abaqus
    .inp has no 9-node plane element). An extruded mesh (``solid``: its hexahedron type, or
    its wedge type if it has no hexahedra) is written to :data:`SOLID_WRITERS` only, and a
    hexahedron27 / wedge18 one not to .inp."""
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
    if solid is not None and writer not in SOLID_WRITERS:
        raise InputError(f"{where}: an extruded mesh (hexahedra) is written as .msh, .vtu or .inp, not {writer}")
    if solid in ("hexahedron27", "wedge18") and writer == "inp":
        raise InputError(f"{where}: {HEX27_REFUSED}")
    if quad_type != "quad" and writer in ORDER2_REFUSED:
        raise InputError(f"{where}: cannot write a second-order mesh as {writer}: {ORDER2_REFUSED[writer]}")
    if quad_type == "quad9" and writer == "inp":
        raise InputError(f"{where}: {QUAD9_REFUSED}")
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
    *,
    element: str | None = None,
    binary: bool = False,
) -> None:
    """Write ``mesh`` to ``path`` in the format its extension names, or ``fmt``.

    ``.msh`` is Gmsh 4.1; ``fmt="msh22"`` (or meshio's ``"gmsh22"``) gives Gmsh 2.2; both are
    ASCII, or binary with ``binary=True``. ``.inp`` is Abaqus / CalculiX with the element family
    ``element`` (``"CPS4"`` plane stress, the default; ``"CPE4"`` plane strain; ``"CAX4"``
    axisymmetric, x the radius; triangles get the family's 3-node type), or the Abaqus type of
    each cell type in ``abaqus_element_types``; a second-order mesh (quad8 + triangle6) takes
    ``"CPS8"`` (the default), ``"CPE8"`` or ``"CAX8"``, and a quad9 mesh no .inp at all. ``.vtu`` is binary and compressed, with a cell
    array per group (1 on its cells) and a point array per node set, named after the group.
    An extruded mesh (:meth:`squarepack.Result.extrude`: hexahedra, wedges) is written to
    .msh, .vtu and .inp only, with brick families ``"C3D8"`` (default), ``"C3D8R"``, ``"C3D8I"``
    or, second order, ``"C3D20"`` (default), ``"C3D20R"``.
    The other formats of :func:`writable_formats` are written by meshio; any other is refused
    by :func:`check_writable` before a file is opened, as is an ``element`` that is no family
    (:func:`squarepack.inp.check_element`) or ``binary`` for a format without a binary kind.
    """
    order2 = {cb.type for cb in mesh.cells} & SECOND_ORDER_TYPES
    quad_type = next((cb.type for cb in mesh.cells if cb.type in QUAD_TYPES.values()), "quad8" if order2 else "quad")
    solid = next((cb.type for cb in mesh.cells if cb.type in SOLID_TYPES), None)
    writer = check_writable(path, fmt, quad_type=quad_type, solid=solid)
    where = os.fspath(path)
    is_solid = solid is not None
    if element is not None:
        if writer != "inp":
            raise InputError(f"{where}: element={element!r} applies to Abaqus .inp files, not {writer}")
        check_element(element, where + ": element", bool(order2), is_solid)
        types = element_types(element, bool(order2), is_solid)
    else:
        types = abaqus_element_types or element_types(
            default_element(bool(order2), is_solid), bool(order2), is_solid
        )
    if binary and writer not in ("msh41", "gmsh22"):
        raise InputError(f"{where}: binary=True applies to Gmsh .msh files, not {writer}")
    p = Path(path)
    if writer == "msh41":
        write_msh41(mesh, p, binary=binary)
    elif writer == "gmsh22":
        write_msh22(mesh, p, binary=binary)
    elif writer == "inp":
        write_inp(mesh, p, types)
    elif writer == "vtu":
        write_vtu(mesh, p)
    else:
        meshio.write(p, _without_sets(mesh), file_format=writer)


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
