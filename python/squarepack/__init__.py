"""squarepack: quadrilateral meshes that follow a direction field you prescribe.

The method packs square cells sized by a node-spacing field d(x) and turned by a direction
field v(x) (Shimada, Liao & Itoh, IMR 1998), then triangulates their centres and merges the
triangles into quads aligned with v.

    >>> import squarepack
    >>> case = squarepack.load_case("examples/cases/plate_hole.json")   # doctest: +SKIP
    >>> result = squarepack.mesh(case)                                  # doctest: +SKIP
    >>> result.quads.shape                                              # doctest: +SKIP
"""

from __future__ import annotations

from ._core import InputError, MeshError, __version__
from .case import Case, load_case
from .fields_io import MeshField, field_from_grid, field_from_mesh, read_field
from .remesh import face_cells, load_packing, read_packing, remesh, save_packing
from .result import HighOrder, Result, mesh, prepare

__all__ = [
    "Case",
    "HighOrder",
    "InputError",
    "MeshError",
    "MeshField",
    "Result",
    "__version__",
    "face_cells",
    "field_from_grid",
    "field_from_mesh",
    "load_case",
    "load_packing",
    "mesh",
    "prepare",
    "read_field",
    "read_packing",
    "remesh",
    "save_packing",
]
