"""Running the pipeline from Python, and what comes back."""

from __future__ import annotations

import functools
import json
from typing import Any, Callable, Optional

import numpy as np

from . import _core
from .case import Case

ProgressHook = Callable[[str, int, int, int, float], Optional[bool]]


def _params_json(
    mesh: Optional[str] = None,
    seed: int = 0,
    max_elements: float = 20e6,
    merge: str = "auto",
    max_iterations: Optional[int] = None,
    smoothing: int = 10,
    integrator: Optional[str] = None,
) -> str:
    params: dict[str, Any] = {
        "seed": int(seed),
        "max_elements": float(max_elements),
        "merge": merge,
        "smoothing_iterations": int(smoothing),
    }
    if mesh is not None:
        params["mesh"] = mesh
    packing: dict[str, Any] = {}
    if max_iterations is not None:
        packing["max_iterations"] = int(max_iterations)
    if integrator is not None:
        packing["integrator"] = integrator
    if packing:
        params["packing"] = packing
    return json.dumps(params)


def prepare(case: Case, max_elements: float = 20e6) -> "Prepared":
    """Validate the case and build its fields (the method's Figure 1a), without meshing."""
    return Prepared(_core.prepare(case._core, _params_json(max_elements=max_elements)))


def _xy(x: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
    x = np.ascontiguousarray(np.asarray(x, dtype=float).ravel())
    y = np.ascontiguousarray(np.asarray(y, dtype=float).ravel())
    return x, y


class Prepared:
    """A case's validated domain and fields: queries take any array-like x and y."""

    def __init__(self, core: "_core.Prepared") -> None:
        self._core = core

    estimated_elements = property(lambda self: self._core.estimated_elements)
    size_range = property(lambda self: self._core.size_range)
    area = property(lambda self: self._core.area)
    kind = property(lambda self: self._core.kind)
    bbox = property(lambda self: self._core.bbox)
    loop_names = property(lambda self: self._core.loop_names)

    def size_at(self, x: Any, y: Any) -> np.ndarray:
        return self._core.size_at(*_xy(x, y))

    def angle_at(self, x: Any, y: Any) -> np.ndarray:
        """Cross angle in radians, in (−π/4, π/4]."""
        return self._core.angle_at(*_xy(x, y))

    def contains(self, x: Any, y: Any) -> np.ndarray:
        return self._core.contains(*_xy(x, y))

    def polylines(self, tolerance: float) -> list[np.ndarray]:
        return self._core.polylines(float(tolerance))

    def quality(self, points: Any, quads: Any, triangles: Any) -> str:
        """The quality report (JSON text) of any mesh against this case."""
        p = np.ascontiguousarray(np.asarray(points, dtype=float)[:, :2])
        q = np.ascontiguousarray(np.asarray(quads, dtype=np.int64).reshape(-1, 4))
        t = np.ascontiguousarray(np.asarray(triangles, dtype=np.int64).reshape(-1, 3))
        return self._core.quality(p, q, t)


def mesh(
    case: Case,
    *,
    mesh: Optional[str] = None,
    seed: int = 0,
    max_elements: float = 20e6,
    merge: str = "auto",
    max_iterations: Optional[int] = None,
    smoothing: int = 10,
    integrator: Optional[str] = None,
    progress: Optional[ProgressHook] = None,
    check: bool = True,
    warm_start: Optional[np.ndarray] = None,
    warm_sides: Optional[np.ndarray] = None,
    warm_angles: Optional[np.ndarray] = None,
) -> "Result":
    """Mesh a case.

    mesh: ``"all-quad"`` or ``"quad-dominant"`` (default: the case's own).
    seed: the only randomness (initial jitter); the same seed gives the same mesh.
    progress: called as ``progress(stage, iteration, max_iterations, cells, residual)``;
        returning ``False`` stops the run (so does Ctrl-C), raising KeyboardInterrupt.
    check: raise MeshError if the final mesh fails the validity check (default).
    warm_start: (n, 2) face-cell centres of a previous packing to start the dynamics from.
    warm_sides, warm_angles: (n,) the spacing and the cross angle (radians) each of those
        cells was packed at; with them a changed size or direction field is seen and the
        previous cells are carried to it before the dynamics (see :func:`squarepack.remesh`).
    """
    params = _params_json(mesh, seed, max_elements, merge, max_iterations, smoothing, integrator)
    warm = None if warm_start is None else np.ascontiguousarray(warm_start, dtype=float)
    def per_cell(a: Optional[np.ndarray]) -> Optional[np.ndarray]:
        return None if a is None else np.ascontiguousarray(a, dtype=float)

    return Result(
        _core.generate(
            case._core,
            params,
            progress,
            check,
            warm,
            per_cell(warm_sides),
            warm_angles=per_cell(warm_angles),
        )
    )


class Result:
    """The mesh and every stage that led to it, as numpy arrays."""

    def __init__(self, core: "_core.MeshResult") -> None:
        self._core = core
        self.points: np.ndarray = core.points
        self.quads: np.ndarray = core.quads
        self.triangles: np.ndarray = core.triangles
        self.node_loop: np.ndarray = core.node_loop
        self.loop_names: list[str] = core.loop_names
        self.timings: list[tuple[str, float]] = core.timings

    # The report and the packing statistics are read from the core on first use: a remeshing
    # loop that never looks at them does not pay for writing and parsing their JSON.
    @functools.cached_property
    def report(self) -> dict[str, Any]:
        """The quality report (see the README's measures)."""
        return json.loads(self._core.report_json)

    @functools.cached_property
    def packing(self) -> dict[str, Any]:
        """What the packing did: cell counts, iterations, convergence, its history."""
        return json.loads(self._core.packing_json)

    @property
    def kind(self) -> str:
        return self._core.kind

    def boundary_edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Edges used by one element, (e, 2), and the loop index of each, (e,) (from the core)."""
        return self._core.boundary_edges()

    def to_meshio(self) -> Any:
        """A meshio.Mesh with the boundary loops as named physical groups / node sets."""
        from .io import to_meshio

        edges, edge_loop = self.boundary_edges()
        return to_meshio(self.points, self.quads, self.triangles, edges, edge_loop, self.loop_names, self.node_loop)

    def write(self, path: str, fmt: Optional[str] = None) -> None:
        """Write the mesh; the format follows the extension (.msh, .vtu, .inp, ...)."""
        from .io import write_mesh

        write_mesh(self.to_meshio(), path, fmt)

    def polylines(self, tolerance: Optional[float] = None) -> list[np.ndarray]:
        lo, hi = self.points.min(axis=0), self.points.max(axis=0)
        tol = tolerance if tolerance is not None else 1e-4 * float(np.hypot(*(hi - lo)))
        return self._core.polylines(tol)

    def angle_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return self._core.angle_at(np.ascontiguousarray(x, float), np.ascontiguousarray(y, float))

    def size_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return self._core.size_at(np.ascontiguousarray(x, float), np.ascontiguousarray(y, float))

    def __repr__(self) -> str:
        return (
            f"Result({self.kind}, {len(self.points)} nodes, {len(self.quads)} quads, "
            f"{len(self.triangles)} triangles, valid={self.report.get('valid')})"
        )

