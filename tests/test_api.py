"""The Python API: cases built in code (arrays, shapely, callables), prepare, results, files,
the progress hook."""

from __future__ import annotations

import math
from pathlib import Path

import meshio
import numpy as np
import pytest
import shapely
from shapely.geometry import Point, Polygon

import squarepack
from conftest import RefGeometry, RefLoop, case_file, check_mesh, check_result, reference_for

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
UNIT = RefGeometry([RefLoop(SQUARE, exact=True)], 1.0, 0, math.sqrt(2))


def plate_geometry(r: float = 0.25) -> RefGeometry:
    outer = np.array([[0, 0], [2, 0], [2, 1], [0, 1]], float)
    t = np.linspace(0, 2 * np.pi, 4000, endpoint=False)
    hole = RefLoop(np.column_stack([0.6 + r * np.cos(t), 0.5 + r * np.sin(t)]), circle=(0.6, 0.5, r))
    return RefGeometry([RefLoop(outer, exact=True), hole], 2 - math.pi * r * r, 1, math.hypot(2, 1))


def _mean_interior_edge_angle(result: squarepack.Result) -> float:
    """Mean angle (deg, in [0, 45]) of element edges away from the boundary to the x axis' cross."""
    q = result.quads
    e = np.stack([q, np.roll(q, -1, axis=1)], axis=2).reshape(-1, 2)
    inside = (result.node_loop[e[:, 0]] < 0) & (result.node_loop[e[:, 1]] < 0)
    d = result.points[e[inside, 1]] - result.points[e[inside, 0]]
    a = np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 90.0
    return a


def _cross_error(angles_deg: np.ndarray, target_deg: float) -> np.ndarray:
    d = (angles_deg - target_deg) % 90.0
    return np.minimum(d, 90.0 - d)


# ---------------------------------------------------------------------------------------------
# Domains in code.


def test_case_from_numpy_points_either_orientation() -> None:
    for pts in (SQUARE, SQUARE[::-1].copy(), np.vstack([SQUARE, SQUARE[:1]])):  # cw, closed
        result = squarepack.mesh(squarepack.Case(pts, size=0.1, direction=0))
        check_result(result, UNIT)
        assert result.loop_names == ["outer"]


def test_case_from_lists_and_circle_and_svg_loops() -> None:
    case = squarepack.Case(
        [[0, 0], [2, 0], [2, 1], [0, 1]],
        holes=[{"circle": {"center": [0.6, 0.5], "radius": 0.25}}],
        size=0.04,
        direction="boundary",
    )
    check_result(squarepack.mesh(case), plate_geometry())
    svg = squarepack.Case("M 0 0 L 1 0 L 1 1 L 0 1 Z", size=0.1, direction=0)
    check_result(squarepack.mesh(svg), UNIT)


def test_case_from_shapely_polygon_with_a_hole() -> None:
    hole = Point(0.6, 0.5).buffer(0.25, 64)
    poly = Polygon([(0, 0), (2, 0), (2, 1), (0, 1)], [list(hole.exterior.coords)])
    case = squarepack.Case(poly, size=0.06, direction="boundary", name="shapely_plate")
    result = squarepack.mesh(case)
    assert case.name == "shapely_plate"
    # The hole is shapely's 256-gon, so the reference is the polygon itself (shapely's own area
    # and distances, independent of squarepack).
    boundary = poly.boundary
    dist = lambda p: np.array([boundary.distance(Point(x, y)) for x, y in p])  # noqa: E731
    s = check_mesh(result.points, result.quads, result.triangles, distance=dist, area=poly.area,
                   holes=1, all_quad=True, boundary_atol=1e-9)
    assert s.boundary_loops == 2
    assert result.loop_names == ["outer", "hole_1"]


def test_shapely_holes_and_extra_holes_add_up() -> None:
    poly = Polygon([(0, 0), (2, 0), (2, 1), (0, 1)], [list(Point(0.5, 0.5).buffer(0.2, 32).exterior.coords)])
    case = squarepack.Case(poly, holes=[{"circle": {"center": [1.5, 0.5], "radius": 0.2}}], size=0.04, direction=0)
    result = squarepack.mesh(case)
    s = check_mesh(result.points, result.quads, result.triangles, holes=2, all_quad=True)
    assert result.loop_names == ["outer", "hole_1", "hole_2"]
    assert s.area == pytest.approx(poly.area - math.pi * 0.04, rel=2e-3)


def test_coarse_mesh_of_a_curved_domain_is_not_refused() -> None:
    case = squarepack.Case([[0, 0], [2, 0], [2, 1], [0, 1]],
                           holes=[{"circle": {"center": [0.6, 0.5], "radius": 0.25}}],
                           size=0.08, direction="boundary")
    result = squarepack.mesh(case)
    check_mesh(result.points, result.quads, result.triangles, holes=1, all_quad=True)


# ---------------------------------------------------------------------------------------------
# Size fields in code.


@pytest.mark.parametrize(
    "size",
    [0.05, 1 / 20, "0.05", "0.03 + 0.04*x", lambda x, y: 0.03 + 0.04 * x, lambda x, y: 0.05],
    ids=["number", "fraction", "constant-expr", "expr", "callable", "callable-scalar"],
)
def test_size_kinds(size) -> None:
    result = squarepack.mesh(squarepack.Case(SQUARE, size=size, direction=0))
    check_result(result, UNIT)
    r = result.report
    assert 0.7 < r["size_ratio_median"] < 1.4
    # The mesh follows the size it was given: the callable and the expression agree.
    x = np.array([0.1, 0.5, 0.9])
    want = np.broadcast_to(size(x, x) if callable(size) else (0.03 + 0.04 * x if isinstance(size, str) and "x" in size else float(size)), x.shape)
    assert result.size_at(x, np.full(3, 0.5)) == pytest.approx(want, rel=0.02)


def test_graded_callable_gives_finer_elements_where_asked() -> None:
    result = squarepack.mesh(squarepack.Case(SQUARE, size=lambda x, y: 0.02 + 0.08 * x, direction=0))
    check_result(result, UNIT)
    centres = result.points[result.quads].mean(axis=1)
    left = (centres[:, 0] < 0.25).sum()
    right = (centres[:, 0] > 0.75).sum()
    assert left > 4 * right


# ---------------------------------------------------------------------------------------------
# Direction fields in code.


@pytest.mark.parametrize(
    "direction,target",
    [
        (30, 30.0),
        (30.0, 30.0),
        (["cos(pi/6)", "sin(pi/6)"], 30.0),
        ([[0.2, 0.5, 30], [0.8, 0.5, 30]], 30.0),
        (lambda x, y: 30 + 0 * x, 30.0),
        (lambda x, y: (np.cos(np.pi / 6) + 0 * x, np.sin(np.pi / 6) + 0 * y), 30.0),
        (lambda x, y: 30.0, 30.0),
    ],
    ids=["angle-int", "angle-float", "vector-expr", "samples", "callable-angle", "callable-vector", "callable-scalar"],
)
def test_direction_kinds_give_a_30_degree_field(direction, target) -> None:
    case = squarepack.Case(SQUARE, size=0.05, direction=direction)
    prep = squarepack.prepare(case)
    x = np.linspace(0.1, 0.9, 9)
    got = np.degrees(prep.angle_at(x, np.ascontiguousarray(x[::-1])))
    assert _cross_error(got, target).max() < 0.5
    result = squarepack.mesh(case)
    check_result(result, UNIT)
    # Interior edges follow 30°, not the boundary's 0°.
    err = _cross_error(_mean_interior_edge_angle(result), target)
    assert np.median(err) < 10.0


def test_boundary_direction_follows_the_hole() -> None:
    case = squarepack.Case([[-1, -1], [1, -1], [1, 1], [-1, 1]], holes=[{"circle": {"center": [0, 0], "radius": 0.4}}],
                           size=0.08, direction="boundary")
    prep = squarepack.prepare(case)
    t = np.radians([10.0, 30.0, 60.0])
    x, y = 0.42 * np.cos(t), 0.42 * np.sin(t)
    got = np.degrees(prep.angle_at(x, y))
    assert _cross_error(got, np.degrees(t)).max() < 5.0  # radial/tangential near the hole
    check_mesh(*(lambda r: (r.points, r.quads, r.triangles))(squarepack.mesh(case)), holes=1, all_quad=True)


def test_a_cross_is_a_cross() -> None:
    """θ and θ + 90° (and a reversed vector) give the same field."""
    x = np.linspace(0.1, 0.9, 7)
    ref = squarepack.prepare(squarepack.Case(SQUARE, size=0.1, direction=20)).angle_at(x, x)
    for d in (110, -70, 200, ["-cos(20*pi/180)", "-sin(20*pi/180)"]):
        got = squarepack.prepare(squarepack.Case(SQUARE, size=0.1, direction=d)).angle_at(x, x)
        assert np.abs(np.sin(4 * (got - ref))).max() < 1e-6, d


# ---------------------------------------------------------------------------------------------
# prepare.


def test_prepare_estimate_is_the_integral_of_one_over_d_squared() -> None:
    for size, exact in ((0.05, 400.0), ("0.02 + 0.08*x", 1 / (0.02 * 0.10))):  # ∫0^1 dx/(a+bx)^2 = 1/(a(a+b))
        prep = squarepack.prepare(squarepack.Case(SQUARE, size=size, direction=0))
        # The estimate is a grid quadrature (spacing d_min / 2): a few percent on a steep d.
        assert prep.estimated_elements == pytest.approx(exact, rel=0.05)
    prep = squarepack.prepare(squarepack.load_case(case_file("plate_hole")))
    assert prep.estimated_elements == pytest.approx((2 - math.pi / 16) / 0.04**2, rel=0.02)


def test_prepare_estimate_matches_the_mesh() -> None:
    """An all-quad mesh of size d has about ∫dA/d² elements."""
    for name in ("plate_hole", "annulus", "square_aligned"):
        case = squarepack.load_case(case_file(name))
        est = squarepack.prepare(case).estimated_elements
        n = len(squarepack.mesh(case).quads)
        assert 0.8 * est < n < 1.25 * est, (name, est, n)


def test_prepared_queries() -> None:
    prep = squarepack.prepare(squarepack.load_case(case_file("plate_hole")))
    assert prep.kind == "all-quad"
    assert prep.area == pytest.approx(2 - math.pi / 16, rel=1e-12)
    lo, hi = prep.bbox
    assert lo == pytest.approx([0, 0]) and hi == pytest.approx([2, 1])
    assert prep.loop_names == ["outer", "hole_1"]
    assert prep.size_range == pytest.approx((0.04, 0.04))
    inside = prep.contains(np.array([0.1, 0.6, 1.5, 3.0]), np.array([0.1, 0.5, 0.5, 0.5]))
    assert inside.tolist() == [True, False, True, False]
    lines = prep.polylines(1e-4)
    assert len(lines) == 2 and all(p.shape[1] == 2 for p in lines)
    hole = lines[1]
    assert np.abs(np.hypot(hole[:, 0] - 0.6, hole[:, 1] - 0.5) - 0.25).max() < 2e-4
    assert prep.size_at(np.array([0.5]), np.array([0.5])) == pytest.approx([0.04])
    with pytest.raises(squarepack.InputError):
        prep.size_at(np.zeros(2), np.zeros(3))


def test_prepared_queries_take_any_array_like() -> None:
    prep = squarepack.prepare(squarepack.Case(SQUARE, size=0.1, direction=10))
    x = np.linspace(0.1, 0.9, 9)
    assert prep.angle_at(x[::-1], x[::-1]).shape == (9,)
    assert prep.size_at([0.5], [0.5]) == pytest.approx([0.1])


# ---------------------------------------------------------------------------------------------
# Results, conversion, files.


@pytest.fixture(scope="module")
def plate() -> squarepack.Result:
    return squarepack.mesh(squarepack.load_case(case_file("plate_hole")))


def test_result_arrays(plate: squarepack.Result) -> None:
    assert plate.points.dtype == np.float64 and plate.points.shape[1] == 2
    assert plate.quads.dtype == np.int64 and plate.quads.shape[1] == 4
    assert plate.triangles.shape == (0, 3)
    assert plate.node_loop.shape == (len(plate.points),)
    assert set(np.unique(plate.node_loop)) == {-1, 0, 1}
    assert plate.kind == "all-quad" and "all-quad" in repr(plate)
    assert [name for name, _ in plate.timings][:2] == ["fields", "packing"]
    assert plate.packing["iterations"] > 0
    edges, loop = plate.boundary_edges()
    assert len(edges) == plate.report["boundary_edges"]
    assert set(loop.tolist()) == {0, 1}
    # Boundary nodes of the hole are on the circle.
    hole_nodes = plate.points[plate.node_loop == 1]
    assert np.abs(np.hypot(hole_nodes[:, 0] - 0.6, hole_nodes[:, 1] - 0.5) - 0.25).max() < 1e-9


def test_to_meshio_has_cells_and_named_groups(plate: squarepack.Result) -> None:
    m = plate.to_meshio()
    assert isinstance(m, meshio.Mesh)
    assert m.points.shape == (len(plate.points), 3)
    quads = np.concatenate([c.data for c in m.cells if c.type == "quad"])
    assert np.array_equal(quads, plate.quads)
    assert {"outer", "hole_1", "domain"} <= set(m.field_data)
    assert set(m.point_sets) == {"outer", "hole_1"}
    assert np.array_equal(np.sort(m.point_sets["hole_1"]), np.flatnonzero(plate.node_loop == 1))


@pytest.mark.parametrize("ext", [".msh", ".vtu", ".inp"])
def test_write_reads_back(plate: squarepack.Result, tmp_path: Path, ext: str) -> None:
    path = tmp_path / f"plate{ext}"
    plate.write(str(path))
    m = meshio.read(path)
    quads = np.concatenate([c.data for c in m.cells if c.type == "quad"])
    assert np.allclose(m.points[:, :2], plate.points)
    assert np.array_equal(quads, plate.quads)
    check_mesh(m.points, quads, geometry=plate_geometry(), all_quad=True)


def test_write_msh22(plate: squarepack.Result, tmp_path: Path) -> None:
    path = tmp_path / "plate.msh"
    plate.write(str(path), "gmsh22")
    assert path.read_text().splitlines()[1].startswith("2.2")
    assert len(meshio.read(path).points) == len(plate.points)


def test_quality_of_an_outside_mesh_agrees(plate: squarepack.Result) -> None:
    import json

    prep = squarepack.prepare(squarepack.load_case(case_file("plate_hole")))
    r = json.loads(prep.quality(plate.points, plate.quads, plate.triangles))
    for k in ("eps_t", "eps_g", "scaled_jacobian_min", "alignment_mean_deg", "size_ratio_median", "valid"):
        assert r[k] == pytest.approx(plate.report[k]), k


def test_quad_dominant_result_from_python() -> None:
    result = squarepack.mesh(squarepack.Case(SQUARE, size=0.05, direction=30, mesh="quad-dominant"))
    assert result.kind == "quad-dominant"
    check_result(result, UNIT)
    forced = squarepack.mesh(squarepack.Case(SQUARE, size=0.05, direction=30), mesh="quad-dominant")
    assert forced.kind == "quad-dominant"


def test_check_false_hands_back_the_mesh_anyway() -> None:
    result = squarepack.mesh(squarepack.Case(SQUARE, size=0.1, direction=0), check=False)
    assert result.report["valid"] is True


def test_options_change_the_run_but_not_validity() -> None:
    case = squarepack.load_case(case_file("plate_hole"))
    for kw in (dict(merge="greedy"), dict(smoothing=5), dict(integrator="second-order"), dict(max_iterations=50)):
        result = squarepack.mesh(case, **kw)
        check_result(result, reference_for(case_file("plate_hole")))
    capped = squarepack.mesh(case, max_iterations=20)
    assert capped.packing["iterations"] <= 20 and capped.packing["converged"] is False


# ---------------------------------------------------------------------------------------------
# Progress.


def test_progress_hook_sees_every_stage() -> None:
    calls: list[tuple] = []
    squarepack.mesh(squarepack.Case(SQUARE, size=0.05, direction=0), progress=lambda *a: calls.append(a))
    stages = [c[0] for c in calls]
    for s in ("fields", "packing", "triangulate", "merge", "split", "quality"):
        assert s in stages
    it = [c for c in calls if c[0] == "packing" and c[2] > 0]
    assert it, "packing iterations are reported"
    assert all(c[1] <= c[2] and c[3] > 0 and c[4] >= 0 for c in it)


@pytest.mark.parametrize(
    "stop_at",
    ["fields", "packing", "triangulate", "merge", "split", "quality"],
)
def test_progress_returning_false_raises_keyboard_interrupt(stop_at: str) -> None:
    seen: list[str] = []

    def hook(stage, *rest):
        seen.append(stage)
        return False if stage == stop_at else None

    with pytest.raises(KeyboardInterrupt):
        squarepack.mesh(squarepack.load_case(case_file("plate_hole")), progress=hook)
    assert seen[-1] == stop_at, f"the run went on after the hook said stop: {seen}"


def test_progress_hook_that_raises_stops_the_run() -> None:
    def hook(*a):
        raise RuntimeError("boom")

    with pytest.raises((KeyboardInterrupt, RuntimeError)):
        squarepack.mesh(squarepack.Case(SQUARE, size=0.05, direction=0), progress=hook)


# ---------------------------------------------------------------------------------------------
# The typed stubs cover the compiled module exactly.


def test_core_stubs_match_the_compiled_module() -> None:
    import ast

    from squarepack import _core

    root = Path(squarepack.__file__).parent
    stub = root / "_core.pyi"
    assert stub.exists(), "_core.pyi is not installed next to the package"
    assert (root / "py.typed").exists()
    tree = ast.parse(stub.read_text())
    stubbed: dict[str, set[str]] = {"": set()}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            stubbed[""].add(node.name)
            stubbed[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        elif isinstance(node, ast.FunctionDef):
            stubbed[""].add(node.name)
        elif isinstance(node, ast.AnnAssign):
            stubbed[""].add(node.target.id)
    public = {n for n in dir(_core) if not n.startswith("_")} | {"__version__"}
    aliases = {"FloatArray", "IndexArray", "BoolArray", "ProgressCallback"}  # stub-only names
    assert public == stubbed[""] - aliases, public ^ (stubbed[""] - aliases)
    for cls in ("CoreCase", "Prepared", "MeshResult"):
        real = {n for n in dir(getattr(_core, cls)) if not n.startswith("_")}
        assert real == stubbed[cls], (cls, real ^ stubbed[cls])
