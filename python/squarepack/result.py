"""Running the pipeline from Python, and what comes back."""

from __future__ import annotations

import contextlib
import functools
import io
import json
import sys
from typing import TYPE_CHECKING, Any, Callable, Iterator, Optional, Union

import numpy as np

from . import _core
from ._core import InputError
from .case import Case

if TYPE_CHECKING:
    from .extrude import Extruded

ProgressHook = Callable[[str, int, int, int, float], Optional[bool]]


def _params_json(
    mesh: Optional[str] = None,
    seed: int = 0,
    max_elements: float = 20e6,
    merge: str = "auto",
    max_iterations: Optional[int] = None,
    smoothing: int = 10,
    integrator: Optional[str] = None,
    order: int = 1,
    serendipity: bool = False,
) -> str:
    params: dict[str, Any] = {
        "seed": int(seed),
        "max_elements": float(max_elements),
        "merge": merge,
        "smoothing_iterations": int(smoothing),
        "order": _order(order),
        "serendipity": bool(serendipity),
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


def _order(order: Any) -> int:
    """``order`` as 1 or 2; anything else is an InputError (the core checks the same)."""
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order not in (1, 2):
        raise InputError(f"order must be 1 or 2, got {order!r}")
    return int(order)


def prepare(case: Case, max_elements: float = 20e6) -> "Prepared":
    """Validate the case and build its fields (the method's Figure 1a), without meshing."""
    return Prepared(_core.prepare(case._core, _params_json(max_elements=max_elements)))


def _xy(x: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
    return _floats(x, "x").ravel(), _floats(y, "y").ravel()


def _floats(a: Any, what: str) -> np.ndarray:
    """`a` as a C-contiguous float64 array; an InputError names `what` when it holds no numbers."""
    try:
        arr = np.asarray(a)
    except ValueError:  # ragged nested lists
        arr = np.asarray(None)
    if arr.dtype.kind not in "biuf":
        raise InputError(f"{what}: must be an array of real numbers, got {type(a).__name__} (dtype {arr.dtype})")
    return np.ascontiguousarray(arr, dtype=float)


def _per_cell(a: Any, what: str, ncols: int = 0) -> Optional[np.ndarray]:
    """A warm-start array: (n, ncols) when ncols, else (n,); None stays None."""
    if a is None:
        return None
    arr = _floats(a, what)
    want = "(n, 2)" if ncols else "(n,)"
    if (arr.ndim != 2 or arr.shape[1] != ncols) if ncols else arr.ndim != 1:
        raise InputError(f"{what}: must be an {want} array, got shape {arr.shape}")
    return arr


def _check_case(case: Any) -> None:
    if not isinstance(case, Case):
        raise InputError(
            f"case: must be a squarepack.Case (from Case(...) or load_case), got {type(case).__name__}"
        )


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
        p = _floats(points, "points")
        if p.ndim != 2 or p.shape[1] not in (2, 3):
            raise InputError(f"points: must be an (n, 2) or (n, 3) array, got shape {p.shape}")
        return self._core.quality(np.ascontiguousarray(p[:, :2]), _cells(quads, 4, "quads"), _cells(triangles, 3, "triangles"))


def _cells(a: Any, n: int, what: str) -> np.ndarray:
    arr = np.asarray(a)
    if arr.size and arr.dtype.kind not in "iu":
        raise InputError(f"{what}: must be an (m, {n}) array of node indices, got dtype {arr.dtype}")
    if arr.size % n:
        raise InputError(f"{what}: must be an (m, {n}) array of node indices, got shape {arr.shape}")
    return np.ascontiguousarray(arr.reshape(-1, n), dtype=np.int64)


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
    progress: Union[bool, ProgressHook, None] = None,
    check: bool = True,
    warm_start: Optional[np.ndarray] = None,
    warm_sides: Optional[np.ndarray] = None,
    warm_angles: Optional[np.ndarray] = None,
    order: int = 1,
    serendipity: bool = False,
) -> "Result":
    """Mesh a case.

    mesh: ``"all-quad"`` or ``"quad-dominant"`` (default: the case's own).
    order: 1, or 2 for second-order elements as well (``Result.high_order``): quad9, or quad8
        with ``serendipity=True``, and triangle6; mid-edge nodes on the exact curve for
        boundary, interface and embedded-curve edges, straight elsewhere.
    seed: the only randomness (initial jitter); the same seed gives the same mesh.
    progress: ``True`` for a progress bar (tqdm) on stderr, or a callable, called as ``progress(stage, iteration,
        max_iterations, cells, residual)``; returning ``False`` stops the run (so does Ctrl-C),
        raising KeyboardInterrupt.
    check: raise MeshError if the final mesh fails the validity check (default).
    warm_start: (n, 2) face-cell centres of a previous packing to start the dynamics from.
    warm_sides, warm_angles: (n,) the spacing and the cross angle (radians) each of those
        cells was packed at; with them a changed size or direction field is seen and the
        previous cells are carried to it before the dynamics (see :func:`squarepack.remesh`).
    """
    _check_case(case)
    params = _params_json(
        mesh, seed, max_elements, merge, max_iterations, smoothing, integrator, order, serendipity
    )
    warm = _per_cell(warm_start, "warm_start", 2)
    sides, angles = _per_cell(warm_sides, "warm_sides"), _per_cell(warm_angles, "warm_angles")
    with progress_hook(progress) as hook:
        core = _core.generate(case._core, params, hook, check, warm, sides, warm_angles=angles)
    return Result(core)


@contextlib.contextmanager
def progress_hook(progress: Union[bool, ProgressHook, None]) -> Iterator[Optional[ProgressHook]]:
    """The core's progress callback for ``progress=``: a callable as it is, ``True`` a tqdm
    bar on stderr (closed when the run ends), ``None``/``False`` none."""
    if progress is None or progress is False:
        yield None
    elif progress is True:
        bar = _ProgressBar()
        try:
            yield bar
        finally:
            bar.close()
    elif callable(progress):
        yield progress
    else:
        raise InputError(
            f"progress: must be True (a progress bar), a callable or None, got {type(progress).__name__}"
        )


class _ProgressBar:
    """The packing's iterations as a tqdm bar; the other stages as its description."""

    def __init__(self) -> None:
        from tqdm import tqdm

        self._bar = tqdm(desc="fields", unit="it", file=sys.stderr, dynamic_ncols=True)

    def __call__(self, stage: str, iteration: int, max_iterations: int, cells: int, residual: float) -> None:
        bar = self._bar
        if stage != "packing":
            if bar.total is not None and bar.n < bar.total:
                bar.total = bar.n  # the packing converged before its last iteration
            bar.set_description(stage)
            return
        if bar.total != max_iterations:
            bar.reset(total=max_iterations)
            bar.set_description("packing")
        bar.n = iteration
        bar.set_postfix(cells=cells, residual=f"{residual:.1e}", refresh=False)
        bar.refresh()

    def close(self) -> None:
        self._bar.close()


#: Size (inches) and resolution of the picture a notebook shows of a Result.
REPR_INCHES = (5.0, 5.0)
REPR_DPI = 100
#: Above this many elements the notebook picture shows only the boundary: drawing a million
#: polygons takes longer than a notebook should wait to show a value.
REPR_MAX_ELEMENTS = 200_000


class HighOrder:
    """The second-order mesh of a run with ``order=2``: the linear mesh's nodes and elements
    with a node on every edge (and, quad9, at every quad's centre).

    points: (n2, 2); the first ``len(Result.points)`` rows are ``Result.points``, same ids.
    quads: (m, 9) for ``quad_type == "quad9"``, (m, 8) for ``"quad8"``; triangles: (k, 6)
        (``triangle6``). Node order is Gmsh's and meshio's: corners counter-clockwise, then
        the mid-edge nodes of edges 0-1, 1-2, 2-3, 3-0 (triangles 0-1, 1-2, 2-0), then the
        centre. Element ``i`` is element ``i`` of ``Result.quads`` / ``Result.triangles``.
    node_loop: (n2,) loop (for a case of regions: named-curve) index of each node, −1 off every
        curve; mid-edge nodes of boundary edges are on the exact curve and carry its index.
    straightened: the mid-edge nodes that a curved side would have folded their element with,
        put back on their chord (off the curve; also ``report["curved"]["straightened_edges"]``).
    """

    def __init__(self, core: "_core.MeshResult") -> None:
        self.points: np.ndarray = core.points2
        self.quads: np.ndarray = core.quads2
        self.triangles: np.ndarray = core.triangles2
        self.quad_type: str = core.quad_type2
        self.triangle_type: str = "triangle6"
        self.node_loop: np.ndarray = core.node_loop2
        self.straightened: np.ndarray = core.straightened2

    def __repr__(self) -> str:
        return (
            f"HighOrder({len(self.points)} nodes, {len(self.quads)} {self.quad_type}, "
            f"{len(self.triangles)} {self.triangle_type})"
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
        #: The regions' names, in the case's order (empty for a case of one face).
        self.region_names: list[str] = core.region_names
        #: The named curves (empty for a case of one face); for a case of regions these are
        #: also ``loop_names``, which ``node_loop`` and ``boundary_edges()`` index.
        self.curve_names: list[str] = core.curve_names
        #: 1, or 2 for a run with ``order=2``.
        self.order: int = core.order
        #: The second-order mesh (:class:`HighOrder`) at order 2, else None.
        self.high_order: Optional[HighOrder] = HighOrder(core) if core.order == 2 else None

    @functools.cached_property
    def element_region(self) -> np.ndarray:
        """(m + k,) int64: the region index (into ``region_names``) of each element, quads
        first, then triangles; zeros for a case of one face."""
        return self._core.element_region

    def curve_edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Every mesh edge along a named curve, (e, 2), and the curve index (into
        ``curve_names``) of each, (e,): edges on the outer boundary, between two regions and on
        embedded curves. Empty for a case of one face (see :meth:`boundary_edges`)."""
        return self._core.curve_edges()

    @property
    def loop_curves(self) -> dict[str, list[int]]:
        """For a case of regions, each loop of the outer boundary ("outer", "hole_1", ...) and
        the named curves (indices into :attr:`curve_names`) it is made of; empty for one face,
        whose groups are its loops already."""
        loops = self._core.union_loop_names
        of_curve = self._core.curve_loop
        return {name: [int(c) for c in np.flatnonzero(of_curve == k)] for k, name in enumerate(loops)}

    @property
    def embedded_points(self) -> dict[str, int]:
        """The embedded points of a case of regions: name → the mesh node there."""
        return {name: int(node) for name, node in zip(self._core.point_names, self._core.point_nodes)}

    @functools.cached_property
    def region_reports(self) -> list[dict[str, Any]]:
        """Each region's quality report (the measures of :attr:`report`, over the region's
        elements and against its own fields), in ``region_names`` order; empty for one face."""
        return [json.loads(text) for text in self._core.region_reports_json]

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
        """Edges used by one element, (e, 2), and the loop index of each, (e,) (from the core);
        for a case of regions, the outer boundary's edges and the curve index of each."""
        return self._core.boundary_edges()

    def to_meshio(self) -> Any:
        """A meshio.Mesh with the boundary loops as named physical groups / node sets; for a
        case of regions, a group per region and one per named curve (interfaces included).
        At order 2 it is the second-order mesh (:attr:`high_order`): quad9 or quad8 and
        triangle6 cells, each boundary or curve edge a line3 through its mid-edge node, and
        each node set holding the mid-edge nodes of its edges."""
        from .io import mid_edge_nodes, to_meshio

        h = self.high_order
        points, quads, triangles = (self.points, self.quads, self.triangles) if h is None else (h.points, h.quads, h.triangles)
        node_loop = self.node_loop if h is None else h.node_loop
        edges, edge_group = self.curve_edges() if self.region_names else self.boundary_edges()
        if h is not None:
            edges = mid_edge_nodes(edges, h.quads, h.triangles)
        if self.region_names:
            return to_meshio(
                points, quads, triangles, edges, edge_group, self.curve_names,
                node_loop, element_region=self.element_region, region_names=self.region_names,
                point_groups=self.embedded_points,
                loop_groups=self.loop_curves,
            )
        return to_meshio(points, quads, triangles, edges, edge_group, self.loop_names, node_loop)

    def write(
        self, path: str, fmt: Optional[str] = None, *, element: Optional[str] = None, binary: bool = False
    ) -> None:
        """Write the mesh; the format follows the extension (.msh, .vtu, .inp, ...) or ``fmt``.

        ``binary=True`` writes a Gmsh .msh (4.1, or 2.2 with ``fmt="msh22"``) in binary;
        ``element`` is the Abaqus element family of an .inp: ``"CPS4"`` (plane stress, the
        default), ``"CPE4"`` (plane strain) or ``"CAX4"`` (axisymmetric, x the radius); for
        an order-2 serendipity mesh ``"CPS8"`` (the default), ``"CPE8"`` or ``"CAX8"``
        (triangles CPS6/CPE6/CAX6). An order-2 mesh is written second order in every format;
        a quad9 mesh cannot be an .inp (Abaqus has no 9-node plane element).
        A format that would lose part of the mesh (.stl keeps only triangles, say), or whose
        module is not installed, or an option the format does not take, raises an InputError
        saying why, and nothing is written (:func:`squarepack.io.write_mesh`).
        """
        from .io import write_mesh

        write_mesh(self.to_meshio(), path, fmt, element=element, binary=binary)

    def extrude(self, height: float, layers: int = 1, *, bottom: str = "bottom", top: str = "top") -> "Extruded":
        """The mesh extruded along z, from 0 to ``height``, in ``layers`` layers of equal
        thickness: every quad a hexahedron per layer (hexahedron; at order 2 hexahedron27, or
        hexahedron20 for a serendipity mesh; the triangles of a quad-dominant mesh wedges:
        wedge, wedge18, wedge15), with the face groups ``bottom`` (z = 0) and
        ``top`` (z = height; other names with ``bottom=`` and ``top=``, for a case with curves
        named so), a side group per boundary loop or named curve (the names of
        :meth:`to_meshio`'s groups) and a group of hexahedra per element group ("domain", each
        region). ``.write(path)`` writes it (.msh, .vtu, .inp). A height that is not a finite
        number > 0, layers not a whole number ≥ 1, or a cap named as another group raise an
        InputError (:mod:`squarepack.extrude`)."""
        from .extrude import Extruded, check_cap_names, check_extrusion, extrude_mesh

        h, n = check_extrusion(height, layers)
        check_cap_names(bottom, top)
        return Extruded(extrude_mesh(self.to_meshio(), h, n, bottom, top), h, n)

    def polylines(self, tolerance: Optional[float] = None) -> list[np.ndarray]:
        lo, hi = self.points.min(axis=0), self.points.max(axis=0)
        tol = tolerance if tolerance is not None else 1e-4 * float(np.hypot(*(hi - lo)))
        return self._core.polylines(tol)

    def angle_at(self, x: Any, y: Any) -> np.ndarray:
        """Cross angle in radians, in (−π/4, π/4], at points of any shape (flattened)."""
        return self._core.angle_at(*_xy(x, y))

    def size_at(self, x: Any, y: Any) -> np.ndarray:
        return self._core.size_at(*_xy(x, y))

    def boundary_distance_at(self, x: Any, y: Any) -> np.ndarray:
        """Distance to the domain boundary (every loop; interfaces between regions are not
        boundary) at points of any shape (flattened): what the report's alignment bands use."""
        return self._core.boundary_distance_at(*_xy(x, y))

    def plot(self, ax: Any = None, *, boundary: bool = True, **style: Any) -> Any:
        """Draw the mesh (quads, triangles in a second colour, and the true boundary when
        ``boundary``) on ``ax``, a new figure's axes when None; returns the axes. ``style``:
        ``quad_color``, ``triangle_color``, ``edge_color`` as for :func:`squarepack.plot.plot_mesh`.
        A case of regions is filled by region, with a legend of their names."""
        from .plot import plot_mesh

        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=REPR_INCHES)
        if self.region_names:
            style = {"element_region": self.element_region, "region_names": self.region_names, **style}
        plot_mesh(ax, self.points, self.quads, self.triangles, self.polylines() if boundary else None, **style)
        return ax

    def _repr_png_(self) -> bytes:
        """The mesh as a PNG, for notebooks (a figure of its own, outside pyplot)."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=REPR_INCHES, dpi=REPR_DPI)
        ax = fig.add_subplot()
        if len(self.quads) + len(self.triangles) <= REPR_MAX_ELEMENTS:
            self.plot(ax)
            what = f"{len(self.quads)} quads, {len(self.triangles)} triangles"
        else:
            from .plot import plot_polylines

            plot_polylines(ax, self.polylines())
            what = f"{len(self.quads)} quads, {len(self.triangles)} triangles (boundary only)"
        ax.set_title(f"{self.kind}: {what}", fontsize="small")
        ax.set_axis_off()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", bbox_inches="tight")
        return buf.getvalue()

    def __repr__(self) -> str:
        return (
            f"Result({self.kind}, {len(self.points)} nodes, {len(self.quads)} quads, "
            f"{len(self.triangles)} triangles, valid={self.report.get('valid')})"
        )

