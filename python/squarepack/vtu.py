"""VTU writer (VTK XML unstructured grid, binary and zlib-compressed) that keeps the group names.

meshio's VTU writer drops ``field_data`` and turns the cell and point sets into one unnamed
integer array (when they do not overlap) or drops them. Here each group is an array named after
it, which is what ParaView shows and a Threshold picks: per cell set a 0/1 ``UInt8`` cell array,
per point set a 0/1 point array; the ``gmsh:physical`` / ``gmsh:geometrical`` tags stay as cell
arrays and the name → [tag, dim] table as ``FieldData`` (meshio reads all of it back).
"""

from __future__ import annotations

import base64
import os
import zlib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

#: VTK cell type of each meshio cell type written. The second-order ones (VTK_QUADRATIC_EDGE 21,
#: VTK_QUADRATIC_TRIANGLE 22, VTK_QUADRATIC_QUAD 23, VTK_BIQUADRATIC_QUAD 28) take their nodes in
#: meshio's (Gmsh's) order: corners, the mid-edge nodes of sides 0-1, 1-2, ..., a quad9's centre
#: last; a line's ends, then its middle. The cells of an extrusion (VTK_HEXAHEDRON 12,
#: VTK_QUADRATIC_HEXAHEDRON 25, VTK_TRIQUADRATIC_HEXAHEDRON 29, VTK_WEDGE 13,
#: VTK_QUADRATIC_WEDGE 26, VTK_BIQUADRATIC_QUADRATIC_WEDGE 32) are in meshio's order, VTK's.
VTK_TYPE = {
    "vertex": 1, "line": 3, "triangle": 5, "quad": 9,
    "line3": 21, "triangle6": 22, "quad8": 23, "quad9": 28,
    "hexahedron": 12, "hexahedron20": 25, "hexahedron27": 29, "wedge": 13, "wedge15": 26, "wedge18": 32,
}
_VTK_NAME = {np.dtype(t): name for t, name in (
    ("<f8", "Float64"), ("<i4", "Int32"), ("<i8", "Int64"), ("u1", "UInt8"),
)}
#: Uncompressed bytes per zlib block: VTK compresses in blocks so a reader can seek; large blocks
#: keep the per-block Python work negligible for 10⁶ elements.
BLOCK_BYTES = 1 << 20
#: zlib level 1: 3.7 times faster than the default 6 for a file 3% larger (measured on the
#: points, connectivity and offsets of a 1000 × 1000 quad grid: 1.0 s against 3.8 s of CPU,
#: 14.5 MB against 14.1 MB out of 44 MB).
ZLIB_LEVEL = 1


def _encoded(data: np.ndarray) -> str:
    """VTK's compressed binary: a UInt64 header (blocks, block size, last block size, each
    compressed size) and the compressed blocks, each part base64-encoded."""
    raw = memoryview(np.ascontiguousarray(data).tobytes())
    chunks = [raw[k : k + BLOCK_BYTES] for k in range(0, len(raw), BLOCK_BYTES)]
    blocks = _compressed(chunks)
    last = len(raw) - (len(blocks) - 1) * BLOCK_BYTES if blocks else 0
    header = np.array([len(blocks), BLOCK_BYTES, last, *map(len, blocks)], dtype="<u8")
    return base64.b64encode(header.tobytes()).decode() + base64.b64encode(b"".join(blocks)).decode()


def _compressed(chunks: list) -> list[bytes]:
    """The chunks deflated, on every core when there are several: zlib lets go of the GIL while
    it compresses, and the blocks are independent (the same bytes in the same order)."""
    if len(chunks) < 2:
        return [zlib.compress(c, ZLIB_LEVEL) for c in chunks]
    with ThreadPoolExecutor(min(len(chunks), os.cpu_count() or 1)) as pool:
        return list(pool.map(lambda c: zlib.compress(c, ZLIB_LEVEL), chunks))


def _array(name: str, data: np.ndarray, components: int = 1) -> str:
    data = np.asarray(data)
    kind = _VTK_NAME[data.dtype.newbyteorder("<") if data.dtype.byteorder == ">" else data.dtype]
    comps = f' NumberOfComponents="{components}"' if components != 1 else ""
    return (f'<DataArray type="{kind}" Name={quoteattr(name)}{comps} format="binary">'
            f"{_encoded(data)}</DataArray>\n")


def _small_int(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a)
    if a.dtype.kind in "iu" and (a.size == 0 or (a.min() >= -(2**31) and a.max() < 2**31)):
        return a.astype("<i4")
    return a.astype("<f8") if a.dtype.kind == "f" else a.astype("<i8")


def write_vtu(mesh: meshio.Mesh, path: Path) -> None:
    """``mesh`` as a .vtu with its groups as named arrays (see the module docstring)."""
    pts = np.asarray(mesh.points, dtype="<f8")
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    blocks = [(cb.type, np.asarray(cb.data, dtype=np.int64)) for cb in mesh.cells]
    for kind, _ in blocks:
        if kind not in VTK_TYPE:
            raise ValueError(f"the vtu writer has no VTK cell type for cell type {kind!r}")
    m = sum(len(d) for _, d in blocks)
    connectivity = np.concatenate([d.ravel() for _, d in blocks]) if blocks else np.zeros(0, np.int64)
    offsets = np.cumsum(np.concatenate([np.full(len(d), d.shape[1]) for _, d in blocks])) if blocks else np.zeros(0)
    types = np.concatenate([np.full(len(d), VTK_TYPE[k], dtype=np.uint8) for k, d in blocks]) if blocks else np.zeros(0, np.uint8)

    cell_arrays = [(name, np.concatenate([np.asarray(v) for v in per_block]))
                   for name, per_block in mesh.cell_data.items() if len(per_block) == len(blocks)]
    for name, per_block in mesh.cell_sets.items():
        if name.startswith("gmsh:") or name in mesh.cell_data or len(per_block) != len(blocks):
            continue
        member = np.zeros(m, dtype=np.uint8)
        first = 0
        for (_, d), idx in zip(blocks, per_block, strict=True):
            member[first + np.asarray(idx, dtype=np.int64)] = 1
            first += len(d)
        cell_arrays.append((name, member))
    point_arrays = [(name, np.asarray(v)) for name, v in mesh.point_data.items()]
    for name, nodes in mesh.point_sets.items():
        if name.startswith("gmsh:") or name in mesh.point_data:
            continue
        member = np.zeros(len(pts), dtype=np.uint8)
        member[np.asarray(nodes, dtype=np.int64)] = 1
        point_arrays.append((name, member))

    with open(path, "w", encoding="utf-8") as fh:
        fh.write('<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" '
                 'byte_order="LittleEndian" header_type="UInt64" compressor="vtkZLibDataCompressor">\n'
                 "<UnstructuredGrid>\n")
        if mesh.field_data:
            fh.write("<FieldData>\n")
            for name, value in mesh.field_data.items():
                value = _small_int(np.asarray(value).reshape(-1))
                fh.write(_array(name, value).replace("<DataArray ", f'<DataArray NumberOfTuples="{len(value)}" ', 1))
            fh.write("</FieldData>\n")
        fh.write(f'<Piece NumberOfPoints="{len(pts)}" NumberOfCells="{m}">\n<Points>\n')
        fh.write(_array("Points", pts, 3) + "</Points>\n<Cells>\n")
        fh.write(_array("connectivity", _small_int(connectivity)))
        fh.write(_array("offsets", _small_int(offsets)))
        fh.write(_array("types", types) + "</Cells>\n")
        for tag, arrays in (("PointData", point_arrays), ("CellData", cell_arrays)):
            if arrays:
                fh.write(f"<{tag}>\n")
                for name, data in arrays:
                    data = data if data.dtype == np.uint8 else _small_int(data)
                    comps = data.shape[1] if data.ndim == 2 else 1
                    fh.write(_array(name, data, comps))
                fh.write(f"</{tag}>\n")
        fh.write("</Piece>\n</UnstructuredGrid>\n</VTKFile>\n")
