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
from .result import Result, mesh, prepare

__all__ = [
    "Case",
    "InputError",
    "MeshError",
    "Result",
    "__version__",
    "load_case",
    "mesh",
    "prepare",
]
