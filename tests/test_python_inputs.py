"""Every input type the Python API documents: accepted where it makes sense (shapely holes, a
one-part MultiPolygon), otherwise refused with `squarepack.InputError` naming the argument,
hole or field, never a raw TypeError or numpy broadcast error (issue 20)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from shapely.geometry import LinearRing, MultiPolygon, Point, Polygon

import squarepack

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
FAR_SQUARE = SQUARE + 3.0


def _refused(words: list[str], **kwargs) -> str:
    """Build and mesh a case; it must fail with an InputError whose message names all `words`."""
    with pytest.raises(squarepack.InputError) as info:
        squarepack.mesh(squarepack.Case(**kwargs))
    message = str(info.value)
    for w in words:
        assert w.lower() in message.lower(), f"{message!r} does not name {w!r}"
    return message


# ---------------------------------------------------------------------------------------------
# Shapely geometry accepted.


def test_shapely_polygon_holes_use_their_exterior() -> None:
    hole = Point(0.5, 0.5).buffer(0.2, quad_segs=32)
    case = squarepack.Case(SQUARE, holes=[hole], size=0.05, direction=0)
    prep = squarepack.prepare(case)
    assert prep.loop_names == ["outer", "hole_1"]
    assert prep.area == pytest.approx(1.0 - hole.area, rel=1e-9)
    assert not prep.contains([0.5], [0.5])[0]
    result = squarepack.mesh(case)
    assert result.report["valid"]
    assert set(np.unique(result.node_loop)) == {-1, 0, 1}


def test_a_one_part_multipolygon_outer_is_its_polygon() -> None:
    with_interior = Polygon(SQUARE, [Point(0.5, 0.5).buffer(0.2).exterior.coords])
    prep = squarepack.prepare(squarepack.Case(MultiPolygon([with_interior]), size=0.05))
    assert prep.loop_names == ["outer", "hole_1"]
    assert prep.area == pytest.approx(with_interior.area, rel=1e-9)


def test_a_multipolygon_hole_is_one_hole_per_part() -> None:
    holes = MultiPolygon([Point(0.3, 0.3).buffer(0.1), Point(0.7, 0.7).buffer(0.1)])
    prep = squarepack.prepare(squarepack.Case(SQUARE, holes=[holes], size=0.05))
    assert prep.loop_names == ["outer", "hole_1", "hole_2"]
    assert prep.area == pytest.approx(1.0 - holes.area, rel=1e-9)


def test_linear_rings_are_loops() -> None:
    hole = LinearRing([(0.4, 0.4), (0.6, 0.4), (0.6, 0.6), (0.4, 0.6)])
    prep = squarepack.prepare(squarepack.Case(LinearRing(SQUARE), holes=[hole], size=0.05))
    assert prep.area == pytest.approx(1.0 - 0.04, rel=1e-12)


def test_numpy_scalars_are_numbers() -> None:
    case = squarepack.Case(SQUARE, size=np.float32(0.1), direction=np.int64(30))
    prep = squarepack.prepare(case)
    assert prep.size_range == pytest.approx((0.1, 0.1), rel=1e-6)
    # Directions are kept to 2⁻¹⁶ rad (0.001°) in the local frame (geometry/frame.rs ANGLE_BITS).
    assert np.degrees(prep.angle_at([0.5], [0.5]))[0] == pytest.approx(30.0, abs=1e-3)


# ---------------------------------------------------------------------------------------------
# Geometry refused.


@pytest.mark.parametrize(
    "kwargs,words",
    [
        # Several parts are several regions; apart, they are not one domain.
        (dict(outer=MultiPolygon([Polygon(SQUARE), Polygon(FAR_SQUARE)])), ["2 separate parts", "case of its own"]),
        (dict(outer=Polygon()), ["outer", "empty"]),
        (dict(outer=Point(0, 0)), ["outer", "Point"]),
        (dict(outer=[["a", "b"], ["c", "d"], ["e", "f"]]), ["outer", "numbers"]),
        (dict(outer=[[0, 0], [1, 0, 5], [1, 1]]), ["outer", "(n, 2)"]),
        (dict(outer=None), ["outer"]),
        (dict(outer=3.0), ["outer"]),
        (dict(outer=np.zeros((4, 3))), ["outer", "(n, 2)"]),
        (dict(outer=np.zeros(8)), ["outer", "(n, 2)"]),
        (dict(outer=SQUARE, holes=SQUARE * 0.5 + 0.25), ["holes", "list"]),
        (dict(outer=SQUARE, holes=5), ["holes", "int"]),
        (dict(outer=SQUARE, holes=Point(0.5, 0.5).buffer(0.1)), ["holes", "list"]),
        (dict(outer=SQUARE, holes=[[[0.2, 0.2], ["x", 0.3], [0.3, 0.3]]]), ["holes[0]", "numbers"]),
        (dict(outer=SQUARE, holes=[np.zeros((3, 3))]), ["holes[0]", "(n, 2)"]),
        (dict(outer=SQUARE, holes=[SQUARE * 0.2, [[0.5, 0.5], [0.6, np.nan], [0.6, 0.6]]]), ["hole", "nan"]),
        (dict(outer=SQUARE, holes=[Polygon()]), ["holes[0]", "empty"]),
        (dict(outer=SQUARE, holes=[Point(0.5, 0.5)]), ["holes[0]", "Point"]),
        (
            dict(outer=SQUARE, holes=[Polygon(SQUARE * 0.6 + 0.2, [SQUARE * 0.2 + 0.4])]),
            ["holes[0]", "interiors", "not supported"],
        ),
        (
            dict(outer=SQUARE, holes=[MultiPolygon([Polygon(SQUARE * 0.6 + 0.2, [SQUARE * 0.2 + 0.4])])]),
            ["holes[0]", "part 0", "interiors"],
        ),
    ],
    ids=lambda v: v if isinstance(v, str) else None,
)
def test_bad_geometry_is_refused_by_name(kwargs: dict, words: list) -> None:
    _refused(words, **kwargs)


# ---------------------------------------------------------------------------------------------
# Fields refused.


@pytest.mark.parametrize(
    "kwargs,words",
    [
        # Numbers and specs of the wrong type.
        (dict(size=np.bool_(True)), ["size"]),
        (dict(size=[0.1, 0.2]), ["size"]),
        (dict(size=None), ["size"]),
        (dict(direction=None), ["direction"]),
        (dict(direction=np.bool_(False)), ["direction", "boolean"]),
        (dict(direction=[1, 2, 3]), ["direction", "samples[0]"]),
        (dict(direction=[[0.5, 0.5]]), ["direction", "samples[0]", "(x, y, degrees)"]),
        (dict(direction=[[0.5, 0.5, "east"]]), ["direction", "samples[0]"]),
        (dict(direction=[[0.5, 0.5, np.nan]]), ["nan"]),
        # Size callables.
        (dict(size=lambda x, y: "fine"), ["size", "real numbers"]),
        (dict(size=lambda x, y: None), ["size", "real numbers"]),
        (dict(size=lambda x, y: {"d": 0.1}), ["size", "real numbers"]),
        (dict(size=lambda x, y: [[0.1, 0.2], [0.3]]), ["size", "real numbers"]),
        (dict(size=lambda x, y: 0.1 + 0j * x), ["size", "complex"]),
        (dict(size=lambda x, y: np.full(3, 0.1)), ["size", "shape (3,)"]),
        (dict(size=lambda x, y: (0.1 + 0 * x)[:, :-1]), ["size", "shape"]),
        (dict(size=lambda x, y: np.where(x > 0.5, np.inf, 0.1)), ["size", "inf", "inside the domain"]),
        (dict(size=lambda x: 0.1), ["size", "callable failed", "TypeError"]),
        # Direction callables.
        (dict(direction=lambda x, y: "north"), ["direction", "real numbers"]),
        (dict(direction=lambda x, y: (x, y, x)), ["direction", "pair (vx, vy)", "3 items"]),
        (dict(direction=lambda x, y: (x, "y")), ["direction (vy)", "real numbers"]),
        (dict(direction=lambda x, y: (np.ones(3), y)), ["direction (vx)", "shape (3,)"]),
        (dict(direction=lambda x, y: np.ones((2, 2))), ["direction", "shape (2, 2)"]),
        (dict(direction=lambda x, y: 30 + 0j * x), ["direction", "complex"]),
        (dict(direction=lambda x, y: (np.where(x > 0.5, np.nan, 1.0), 0 * y)), ["direction", "non-finite", "inside the domain"]),
        (dict(direction=lambda x, y: 1 / 0), ["direction", "callable failed", "ZeroDivisionError"]),
    ],
    ids=lambda v: v if isinstance(v, str) else None,
)
def test_bad_field_is_refused_by_name(kwargs: dict, words: list) -> None:
    _refused(words, outer=SQUARE, **{"size": 0.1, **kwargs})


def test_a_vector_callable_vanishing_at_a_point_is_a_field() -> None:
    """A vortex's centre is an isolated zero: filled from its neighbours, as for a vector
    expression (only a region of zeros is refused), and the same field as the expression."""
    vortex = squarepack.Case(SQUARE, size=0.1, direction=lambda x, y: (-(y - 0.5), x - 0.5))
    expr = squarepack.Case(SQUARE, size=0.1, direction=["-(y - 0.5)", "x - 0.5"])
    x = np.linspace(0.05, 0.95, 7)
    X, Y = np.meshgrid(x, x)
    got = squarepack.prepare(vortex).angle_at(X, Y)
    want = squarepack.prepare(expr).angle_at(X, Y)
    # As crosses (θ and θ + 90° are one direction), to the frame's angle quantum, away from the
    # centre itself, where the field has no direction and either filling is right.
    turn = np.angle(np.exp(4j * (got - want))) / 4
    away = (np.hypot(X - 0.5, Y - 0.5) > 1e-9).ravel()
    turn = turn.ravel()
    assert np.abs(turn[away]).max() < 1e-3, np.degrees(np.abs(turn[away]).max())
    assert squarepack.mesh(vortex).report["valid"]


def test_a_field_callable_sees_the_grid_the_core_chose() -> None:
    """The callable is called on 2-D grids of points (as an expression is sampled), and the
    prepared field gives back its values inside the domain."""
    shapes = []

    def size(x, y):
        shapes.append(np.shape(x))
        return 0.03 + 0.04 * x

    prep = squarepack.prepare(squarepack.Case(SQUARE, size=size, direction=0))
    assert shapes and all(len(s) == 2 and s[0] > 2 and s[1] > 2 for s in shapes)
    x = np.array([0.1, 0.5, 0.9])
    np.testing.assert_allclose(prep.size_at(x, 0.5 + 0 * x), 0.03 + 0.04 * x, rtol=1e-3)


@pytest.mark.parametrize("offset", [5e6, 1e8])
def test_field_callables_far_from_the_origin_mesh_as_at_the_origin(offset: float) -> None:
    """The callables' grids are picked on the domain in its local frame (callable.rs) and the
    callables asked in the caller's coordinates: a unit square at (5·10⁶, 5·10⁶) meshes as at
    the origin, and at 10⁸, where the square in the caller's numbers has no area to double
    precision's 10⁻¹² of its extent², it meshes at all (it was refused as of zero area)."""

    def mesh_at(o: float) -> dict:
        case = squarepack.Case(
            SQUARE + o,
            size=lambda x, y: 0.03 + 0.03 * (x - o),
            direction=lambda x, y: 20.0 + 15.0 * (y - o),
        )
        return squarepack.mesh(case).report

    here, far = mesh_at(0.0), mesh_at(offset)
    assert far["valid"], far["problems"]
    elements = lambda r: r["quads"] + r["triangles"]  # noqa: E731
    assert elements(far) == pytest.approx(elements(here), rel=0.05)
    assert far["area"] == pytest.approx(1.0, rel=1e-9)


# ---------------------------------------------------------------------------------------------
# mesh(), remesh() and queries.


@pytest.fixture(scope="module")
def square_case() -> squarepack.Case:
    return squarepack.Case(SQUARE, size=0.1, direction=0)


@pytest.mark.parametrize(
    "kwargs,words",
    [
        (dict(warm_start=np.zeros(4)), ["warm_start", "(n, 2)"]),
        (dict(warm_start=np.zeros((4, 3))), ["warm_start", "(n, 2)"]),
        (dict(warm_start="cells.npz"), ["warm_start", "real numbers"]),
        (dict(warm_start=[[0.5, 0.5]], warm_sides=[[0.1]]), ["warm_sides", "(n,)"]),
        (dict(warm_start=[[0.5, 0.5]], warm_sides=[0.1, 0.2]), ["warm_sides", "2 values for 1"]),
        (dict(warm_start=[[0.5, 0.5]], warm_angles=["a"]), ["warm_angles", "real numbers"]),
        (dict(warm_sides=[0.1]), ["warm_sides", "without warm_start"]),
        (dict(progress=5), ["progress", "int"]),
        (dict(progress="yes"), ["progress", "str"]),
    ],
    ids=lambda v: v if isinstance(v, str) else None,
)
def test_bad_mesh_options_are_refused_by_name(square_case, kwargs: dict, words: list) -> None:
    with pytest.raises(squarepack.InputError) as info:
        squarepack.mesh(square_case, **kwargs)
    for w in words:
        assert w.lower() in str(info.value).lower(), f"{info.value!r} does not name {w!r}"


def test_not_a_case_is_refused_by_name() -> None:
    with pytest.raises(squarepack.InputError, match="case: must be a squarepack.Case"):
        squarepack.mesh("examples/cases/plate_hole.json")
    with pytest.raises(squarepack.InputError, match="case: must be a squarepack.Case"):
        squarepack.remesh(None, {"outer": SQUARE})


def test_bad_warm_start_for_remesh_is_refused(square_case) -> None:
    with pytest.raises(squarepack.InputError, match=r"\(n, 2\)"):
        squarepack.remesh(np.zeros(5), square_case)
    with pytest.raises(squarepack.InputError, match="warm start"):
        squarepack.remesh(object(), square_case)
    with pytest.raises(squarepack.InputError, match="progress"):
        squarepack.remesh(None, square_case, progress=1.5)


def test_bad_query_arrays_are_refused_by_name(square_case) -> None:
    prep = squarepack.prepare(square_case)
    with pytest.raises(squarepack.InputError, match="x: must be an array of real numbers"):
        prep.size_at(["left"], [0.5])
    with pytest.raises(squarepack.InputError, match="y: must be an array of real numbers"):
        prep.contains([0.5], None)
    with pytest.raises(squarepack.InputError, match="differ in length"):
        prep.angle_at([0.1, 0.2], [0.5])
    with pytest.raises(squarepack.InputError, match=r"points: must be an \(n, 2\)"):
        prep.quality(np.zeros(6), np.zeros((0, 4), int), np.zeros((0, 3), int))
    with pytest.raises(squarepack.InputError, match="quads: must be an"):
        prep.quality(np.zeros((4, 2)), np.zeros((1, 4)) + 0.5, np.zeros((0, 3), int))
    with pytest.raises(squarepack.InputError, match="triangles: must be an"):
        prep.quality(np.zeros((4, 2)), np.zeros((0, 4), int), np.arange(4))
    result = squarepack.mesh(square_case)
    with pytest.raises(squarepack.InputError, match="x: must be"):
        result.size_at("0.5", [0.5])
    # Query arrays of any shape and list input are read as points.
    assert result.size_at([[0.5, 0.5]], [[0.5, 0.2]]) == pytest.approx([0.1, 0.1])


def test_the_typed_stubs_list_exactly_what_the_binding_exports() -> None:
    """python/squarepack/_core.pyi documents the binding's arguments: it must not drift."""
    import ast
    from pathlib import Path

    from squarepack import _core

    stub_path = Path(squarepack.__file__).with_name("_core.pyi")
    tree = ast.parse(stub_path.read_text(encoding="utf-8"))
    aliases = {"FloatArray", "IndexArray", "BoolArray", "ProgressCallback", "GridEvaluator"}
    top: dict[str, set] = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top[node.name] = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
        elif isinstance(node, ast.FunctionDef):
            top[node.name] = set()
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top[node.target.id] = set()
        elif isinstance(node, ast.Assign):
            top.update({t.id: set() for t in node.targets if isinstance(t, ast.Name)})
    exported = {k for k in dir(_core) if not k.startswith("__")} | {"__version__"}
    assert exported == set(top) - aliases
    for cls in ("CoreCase", "Prepared", "MeshResult"):
        public = {k for k in dir(getattr(_core, cls)) if not k.startswith("_")}
        assert public == top[cls], cls


# ---------------------------------------------------------------------------------------------
# Boundary layers: handed to the core as the case file's "boundary_layers".

LAYER = {"loop": "hole_1", "first": 0.001, "growth": 1.2, "layers": 15}


class _Sent(Exception):
    """Raised by the stand-in core once it has the document (what the core makes of it is the
    core's tests' business)."""


def _document(monkeypatch, **kwargs) -> dict:
    """The case document `squarepack.Case(**kwargs)` hands the core."""
    from types import SimpleNamespace

    from squarepack import case as case_module

    sent = []

    def from_json(text: str, source: str):
        sent.append(json.loads(text))
        raise _Sent

    monkeypatch.setattr(case_module, "_core", SimpleNamespace(CoreCase=SimpleNamespace(from_json=from_json)))
    with pytest.raises(_Sent):
        squarepack.Case(**kwargs)
    (doc,) = sent
    return doc


def test_boundary_layers_go_into_the_case_document(monkeypatch) -> None:
    hole = SQUARE * 0.2 + 0.4
    until = {"loop": "outer", "first": 0.002, "growth": 1.1, "layers": "until isotropic"}
    doc = _document(monkeypatch, outer=SQUARE, holes=[hole], size=0.05, boundary_layers=[LAYER, until])
    assert doc["format"] == "squarepack-case/1"
    assert doc["boundary_layers"] == [LAYER, until]
    assert len(doc["domain"]["holes"]) == 1
    # numpy scalars (a parameter study's values) are sent as plain JSON numbers, a tuple as a list.
    numpy_layer = {"loop": "hole_1", "first": np.float32(0.5), "growth": np.float64(1.25), "layers": np.int64(3)}
    doc = _document(monkeypatch, outer=SQUARE, holes=[hole], boundary_layers=(numpy_layer,))
    assert doc["boundary_layers"] == [{"loop": "hole_1", "first": 0.5, "growth": 1.25, "layers": 3}]
    assert type(doc["boundary_layers"][0]["layers"]) is int


def test_no_boundary_layers_no_key(monkeypatch) -> None:
    assert "boundary_layers" not in _document(monkeypatch, outer=SQUARE)
    assert _document(monkeypatch, outer=SQUARE, boundary_layers=[])["boundary_layers"] == []


@pytest.mark.parametrize(
    "given, words",
    [
        (LAYER, ["boundary_layers", "list", "dict"]),
        ("hole_1", ["boundary_layers", "list", "str"]),
        (15, ["boundary_layers", "list", "int"]),
        ([{**LAYER, "first": {1, 2}}], ["boundary_layers[0].first", "set"]),
    ],
    ids=["a dict", "a string", "a number", "a set inside"],
)
def test_bad_boundary_layers_are_refused_by_name(given, words: list) -> None:
    with pytest.raises(squarepack.InputError) as info:
        squarepack.Case(SQUARE, holes=[SQUARE * 0.2 + 0.4], boundary_layers=given)
    for w in words:
        assert w.lower() in str(info.value).lower(), f"{info.value} does not name {w!r}"


def test_the_core_reads_the_boundary_layers_case_hands_it() -> None:
    # The core's own check of an entry reaches the caller, naming the entry.
    bad = {**LAYER, "loop": "hole_2"}
    with pytest.raises(squarepack.InputError, match=r"boundary_layers\[0\]\.loop: no loop named 'hole_2'"):
        squarepack.Case(SQUARE, holes=[SQUARE * 0.2 + 0.4], boundary_layers=[bad])
    # A field given as a callable is put on the core's case after the document: the layers stay.
    layer = {"loop": "hole_1", "first": 0.005, "growth": 1.2, "layers": 4}
    case = squarepack.Case(SQUARE, holes=[SQUARE * 0.2 + 0.4], size=lambda x, y: 0.05 + 0.0 * x,
                           direction=lambda x, y: 0.0 * x, boundary_layers=[layer])
    report = squarepack.mesh(case).report
    assert report["valid"]
    (got,) = report["boundary_layers"]
    assert (got["loop"], got["rows"], got["first"], got["growth"]) == ("hole_1", 4, 0.005, 1.2)
