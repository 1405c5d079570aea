"""Typed stubs for `squarepack._core`, the compiled binding (crates/squarepack-py/src/).

Arrays in are 1-D float64 and must be C-contiguous; arrays out are new numpy arrays.
Use the Python layer (`squarepack.Case`, `squarepack.mesh`, `squarepack.prepare`) unless you
need a stage's raw output.
"""

from typing import Callable, Optional

import numpy as np
import numpy.typing as npt

__version__: str

class InputError(ValueError):
    """The input is wrong; the message names the place."""

class MeshError(RuntimeError):
    """No valid mesh could be made."""

FloatArray = npt.NDArray[np.float64]
IndexArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

#: ``progress(stage, iteration, max_iterations, cells, residual)``; return False to stop.
ProgressCallback = Callable[[str, int, int, int, float], Optional[bool]]

#: ``evaluate(x0, y0, h, nx, ny)``: a field's values at the nodes ``(x0 + i·h, y0 + j·h)`` of a
#: grid, as a C-contiguous float64 array indexed ``[j, i]`` (or ``[j, i, k]`` for vectors).
GridEvaluator = Callable[[float, float, float, int, int], FloatArray]

class CoreCase:
    """A case as the core reads it (immutable)."""

    @staticmethod
    def from_json(text: str, source: str) -> CoreCase:
        """Read a `squarepack-case/1` or `/2` document; `source` names it in error messages.

        Raises InputError."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def mesh(self) -> str:
        """``"all-quad"`` or ``"quad-dominant"``."""
    def size_file(self) -> Optional[tuple[str, str]]:
        """``(path, array)`` when the size comes from a mesh file, else None."""
    def direction_file(self) -> Optional[tuple[str, str]]:
        """``(path, array)`` when the direction comes from a mesh file, else None."""
    def metric_file(self) -> Optional[tuple[str, str]]:
        """``(path, array)`` when the metric comes from a mesh file, else None."""
    def with_size_callable(self, evaluate: GridEvaluator) -> CoreCase:
        """This case with d from `evaluate`, which gives an (ny, nx) float64 array of sizes at the
        nodes of each grid the core asks for (chosen and checked as for a size expression).

        Raises InputError (or what `evaluate` raised)."""
    def with_direction_callable(self, evaluate: GridEvaluator) -> CoreCase:
        """This case with the direction from `evaluate`, which gives an (ny, nx, 2) float64 array
        of vectors at the nodes of the grid the core asks for (checked as for a vector
        expression: non-finite values inside the domain and vanishing regions are refused).

        Raises InputError (or what `evaluate` raised)."""
    def with_metric_callable(self, evaluate: GridEvaluator) -> CoreCase:
        """This case with the metric from `evaluate`, which gives an (ny, nx, 3) float64 array
        of (mxx, myy, mxy) at the nodes of the grid the core asks for, in the caller's
        coordinates (checked as for a metric expression: finite and positive definite).

        Raises InputError (or what `evaluate` raised)."""

class Prepared:
    """The validated domain and fields of a case (no mesh yet)."""

    @property
    def estimated_elements(self) -> float:
        """∫ dA / d² over the domain: about the number of elements of the output mesh."""
    @property
    def size_range(self) -> tuple[float, float]:
        """(min d, max d) over the domain."""
    @property
    def area(self) -> float:
        """Exact area of the domain."""
    @property
    def kind(self) -> str:
        """The mesh kind that will be made: ``"all-quad"`` or ``"quad-dominant"``."""
    @property
    def bbox(self) -> tuple[list[float], list[float]]:
        """``([xmin, ymin], [xmax, ymax])``."""
    @property
    def loop_names(self) -> list[str]:
        """``["outer", "hole_1", ...]``: the names of the boundary groups in output files."""
    def size_at(self, x: FloatArray, y: FloatArray) -> FloatArray: ...
    def angle_at(self, x: FloatArray, y: FloatArray) -> FloatArray:
        """Cross angle (radians, in (−π/4, π/4]) at the points."""
    def contains(self, x: FloatArray, y: FloatArray) -> BoolArray: ...
    def polylines(self, tolerance: float) -> list[FloatArray]:
        """Each loop as a closed (n, 2) polyline within `tolerance` of the true curves."""
    def quality(self, points: FloatArray, quads: IndexArray, triangles: IndexArray) -> str:
        """The quality report (JSON text) of any mesh against this case.

        points (n, 2 or 3), quads (m, 4), triangles (k, 3); C-contiguous."""

class MeshResult:
    """Every stage of one run, as arrays (immutable)."""

    @property
    def kind(self) -> str: ...
    @property
    def points(self) -> FloatArray:
        """(n, 2) node coordinates."""
    @property
    def quads(self) -> IndexArray:
        """(m, 4) node indices, counter-clockwise."""
    @property
    def triangles(self) -> IndexArray:
        """(k, 3) node indices, counter-clockwise (empty for all-quad)."""
    @property
    def node_loop(self) -> IndexArray:
        """(n,) loop index of each node, −1 inside."""
    @property
    def node_arclength(self) -> FloatArray:
        """(n,) arc length along its loop of each boundary node, NaN inside."""
    def boundary_edges(self) -> tuple[IndexArray, IndexArray]:
        """Element sides no other element shares, (e, 2) as their element runs them (quads'
        before triangles'), and the loop index of each, (e,) (−1 for none). For a case of
        regions: the outer boundary's edges and the index into `loop_names` (the named
        curves) of the curve each lies on."""
    @property
    def loop_names(self) -> list[str]:
        """What `node_loop` and `boundary_edges` index: the loops of a case of one face
        (``["outer", "hole_1", ...]``), the named curves (`curve_names`) of a case of regions."""
    @property
    def region_names(self) -> list[str]:
        """The regions' names, in the case's order (empty for a case of one face)."""
    @property
    def element_region(self) -> IndexArray:
        """(m + k,) region index of each element, quads first, then triangles (zeros for a
        case of one face)."""
    @property
    def curve_names(self) -> list[str]:
        """The named curves (empty for a case of one face)."""
    def curve_edges(self) -> tuple[IndexArray, IndexArray]:
        """Every mesh edge along a named curve — on the outer boundary, between two regions,
        or embedded — (e, 2), and the index into `curve_names` of each, (e,) (empty for a case
        of one face)."""
    @property
    def union_loop_names(self) -> list[str]:
        """For a case of regions, the loops of their outer boundary: "outer", "hole_1", ..."""
    @property
    def curve_loop(self) -> np.ndarray:
        """For a case of regions, the index into `union_loop_names` of the loop each named
        curve runs along, (c,) int64; -1 for an interface or embedded curve."""
    @property
    def point_names(self) -> list[str]:
        """The embedded points' names, by name (empty without any)."""
    @property
    def point_nodes(self) -> np.ndarray:
        """The mesh node at each embedded point, (p,) int64."""
    @property
    def region_reports_json(self) -> list[str]:
        """Each region's quality report as JSON text, in `region_names` order (empty for a
        case of one face)."""
    @property
    def cell_centres(self) -> FloatArray:
        """(c, 2) packed cell centres (steps 1–4): the nodes that were triangulated."""
    @property
    def cell_sides(self) -> FloatArray:
        """(c,) side length of each cell."""
    @property
    def cell_angles(self) -> FloatArray:
        """(c,) angle of each cell (radians)."""
    @property
    def cell_is_boundary(self) -> BoolArray:
        """(c,) whether the cell sits on the boundary."""
    @property
    def delaunay_triangles(self) -> IndexArray:
        """(t, 3) step 5: the constrained Delaunay triangles over the cell centres."""
    @property
    def quad_dominant(self) -> tuple[IndexArray, IndexArray]:
        """Step 6: (quads (q, 4), triangles (t, 3)) over the cell centres."""
    @property
    def order(self) -> int:
        """1, or 2 when the run elevated the mesh (``order=2``)."""
    @property
    def points2(self) -> Optional[FloatArray]:
        """At order 2: (n2, 2) nodes of the second-order mesh — ``points`` first (same ids),
        then one node per unique edge, then (quad9) one centre per quad; None at order 1."""
    @property
    def quads2(self) -> Optional[IndexArray]:
        """At order 2: (m, 9) quad9 or (m, 8) quad8 node indices into ``points2``, Gmsh/meshio
        order: 4 corners counter-clockwise, mid-edge nodes of edges 0-1, 1-2, 2-3, 3-0, centre."""
    @property
    def triangles2(self) -> Optional[IndexArray]:
        """At order 2: (k, 6) triangle6 node indices: 3 corners, mid-edge nodes of 0-1, 1-2, 2-0."""
    @property
    def quad_type2(self) -> Optional[str]:
        """At order 2: ``"quad9"`` or ``"quad8"`` (meshio's cell type names)."""
    @property
    def node_loop2(self) -> Optional[IndexArray]:
        """At order 2: (n2,) loop (curve) index of each node of ``points2``, −1 off every curve."""
    @property
    def straightened2(self) -> Optional[IndexArray]:
        """At order 2: mid-edge nodes put back on their chord because a curved side folded
        their element (off the curve)."""
    @property
    def report_json(self) -> str:
        """The quality report as JSON text."""
    @property
    def packing_json(self) -> str:
        """Packing statistics (iterations, convergence, cell counts, history) as JSON text."""
    @property
    def timings(self) -> list[tuple[str, float]]:
        """Seconds per stage, in pipeline order."""
    def polylines(self, tolerance: float) -> list[FloatArray]: ...
    def size_at(self, x: FloatArray, y: FloatArray) -> FloatArray: ...
    def boundary_distance_at(self, x: FloatArray, y: FloatArray) -> FloatArray:
        """Distance to the domain boundary (every loop; interfaces are not boundary)."""
    def angle_at(self, x: FloatArray, y: FloatArray) -> FloatArray: ...

def prepare(case: CoreCase, params: Optional[str] = None) -> Prepared:
    """Validate a case and build its fields. `params`: the JSON of core `Params`.

    Raises InputError (also when the element estimate passes `max_elements`)."""

def generate(
    case: CoreCase,
    params: Optional[str] = None,
    progress: Optional[ProgressCallback] = None,
    check: bool = True,
    warm_start: Optional[FloatArray] = None,
    warm_sides: Optional[FloatArray] = None,
    previous: Optional[MeshResult] = None,
    warm_angles: Optional[FloatArray] = None,
) -> MeshResult:
    """Run the whole pipeline. `check`: raise MeshError if the mesh fails the validity check.

    `warm_start`: (n, 2) face-cell centres of a previous packing to start the dynamics from
    (paper §4.3), e.g. ``result.cell_centres[~result.cell_is_boundary]``; `warm_sides` and
    `warm_angles`: (n,) the spacing and cross angle each was packed at (``cell_sides`` and
    ``cell_angles`` of the same cells), so that a changed size or direction field is seen.
    `previous`: a whole previous result instead of `warm_start` (its cells, sides and angles,
    and its domain and fields where the case leaves them unchanged).

    Raises InputError, MeshError, or KeyboardInterrupt (Ctrl-C or the callback returned False)."""

def face_cells(
    centres: FloatArray, sides: FloatArray, angles: FloatArray, is_boundary: BoolArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The face cells of a packing given as arrays, (n, 2) centres and (n,) sides, angles and
    boundary flags: centres, sides and angles of the cells that are not on the boundary, as the
    core picks them from a previous result for a warm start.

    Raises InputError when the arrays differ in length or a centre is not finite."""

def format_rows(ints: IndexArray, floats: FloatArray, sep: str) -> bytes:
    """Each row as its (m, k) integer columns then its (m, j) float columns, separated by
    ``sep``, one row a line, as ASCII bytes; floats as the shortest text that reads back as the
    same double (Python's repr, up to the exponent's spelling: ``1e-7``). Either array may have
    no columns. For the ASCII mesh writers (``squarepack._text``).

    Raises InputError when both have columns and their row counts differ."""
