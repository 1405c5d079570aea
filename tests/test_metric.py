"""Anisotropic sizes (issue 18): a metric from a file, from code and from expressions, and two
lengths along and across a direction. Each mesh is measured here from its arrays against the
analytic metric of cases/anisotropic/make_metric.py, independently of the core's report, and
compared with the report's ``metric_in_band``; bad metrics are refused by name."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import meshio
import numpy as np
import pytest

import squarepack
from conftest import CASES, check_result, reference_for, run_cli
from squarepack import InputError
from squarepack import fields_io
from squarepack.cli.report import format_report

ANISOTROPIC = CASES / "anisotropic"
METRIC_CASE = ANISOTROPIC / "metric_file.json"
ALONG_ACROSS_CASE = ANISOTROPIC / "along_across.json"
SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
#: The issue's target: both edge lengths of at least this share of the elements in the band.
IN_BAND_TARGET = 0.85
#: The band of metric lengths an element's two edges must both fall in.
BAND = (0.7, 1.4)
#: How far our measure and the report's may differ: they take the metric at different points
#: (the quad's centroid here, the core's own rule there) and the file's metric is interpolated.
AGREEMENT = 0.05


def _load_make_metric():
    spec = importlib.util.spec_from_file_location("make_metric", ANISOTROPIC / "make_metric.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


#: The analytic metric the shipped file samples (the one home of its formula).
make_metric = _load_make_metric()


def metric_lengths(points: np.ndarray, quads: np.ndarray, metric) -> tuple[np.ndarray, np.ndarray]:
    """Each quad's two edge lengths in the metric: the mean vectors of its opposite sides,
    m1 = ((p1 − p0) + (p2 − p3))/2 and m2 = ((p3 − p0) + (p2 − p1))/2, measured
    √(mᵀ M m) with M at the quad's centroid."""
    p = np.asarray(points)[:, :2][np.asarray(quads)]
    m1 = 0.5 * ((p[:, 1] - p[:, 0]) + (p[:, 2] - p[:, 3]))
    m2 = 0.5 * ((p[:, 3] - p[:, 0]) + (p[:, 2] - p[:, 1]))
    c = p.mean(axis=1)
    xx, yy, xy = metric(c[:, 0], c[:, 1])

    def length(m: np.ndarray) -> np.ndarray:
        return np.sqrt(xx * m[:, 0] ** 2 + yy * m[:, 1] ** 2 + 2 * xy * m[:, 0] * m[:, 1])

    return length(m1), length(m2)


def _in_band(lengths: np.ndarray) -> np.ndarray:
    return (lengths >= BAND[0]) & (lengths <= BAND[1])


def in_band_share(result, metric=make_metric.metric) -> float:
    """The share of elements whose lengths in the metric are all in the band: a quad's two
    (`metric_lengths`), a triangle's three edges with M at its centroid."""
    a, b = metric_lengths(result.points, result.quads, metric)
    ok = list(_in_band(a) & _in_band(b))
    if len(result.triangles):
        p = np.asarray(result.points)[:, :2][np.asarray(result.triangles)]
        c = p.mean(axis=1)
        xx, yy, xy = metric(c[:, 0], c[:, 1])
        inside = np.ones(len(p), bool)
        for k in range(3):
            e = p[:, (k + 1) % 3] - p[:, k]
            inside &= _in_band(np.sqrt(xx * e[:, 0] ** 2 + yy * e[:, 1] ** 2 + 2 * xy * e[:, 0] * e[:, 1]))
        ok += list(inside)
    return float(np.mean(ok))


def _metric_expressions() -> list[str]:
    """make_metric's metric as three expression strings in x and y."""
    mm = make_metric
    theta = f"(pi/180*({mm.ANGLE_0} + {mm.ANGLE_SLOPE}*x))"
    a = f"(1/{mm.H_ALONG}^2)"
    b = f"(1/({mm.ACROSS_0} + {mm.ACROSS_SLOPE}*y)^2)"
    c, s = f"cos{theta}", f"sin{theta}"
    return [f"{a}*{c}^2 + {b}*{s}^2", f"{a}*{s}^2 + {b}*{c}^2", f"({a} - {b})*{c}*{s}"]


@pytest.fixture(scope="module")
def file_result():
    return squarepack.mesh(squarepack.load_case(METRIC_CASE))


# ---------------------------------------------------------------------------------------------
# Reading metrics from files.


def test_the_shipped_file_holds_the_analytic_metric():
    field = fields_io.read_field(METRIC_CASE.parent / "metric.vtu", "M", "metric")
    rng = np.random.default_rng(7)
    x, y = rng.random(5000), rng.random(5000)
    got = np.stack(field(x, y), axis=1)
    want = np.stack(make_metric.metric(x, y), axis=1)
    assert got.shape == (5000, 3)
    # Interpolated linearly between nodes 0.025 apart: within 1% of the analytic components.
    assert np.max(np.abs(got - want) / np.abs(want).max(axis=1, keepdims=True)) < 0.01


def _tensor_mesh(layout: int) -> tuple[meshio.Mesh, np.ndarray]:
    points, triangles = make_metric.sample_mesh()
    xx, yy, xy = make_metric.metric(points[:, 0], points[:, 1])
    z = np.zeros_like(xx)
    rows = {
        3: [xx, yy, xy],
        4: [xx, xy, xy, yy],
        6: [xx, yy, z + 1.0, xy, z, z],
        9: [xx, xy, z, xy, yy, z, z, z, z + 1.0],
    }[layout]
    return meshio.Mesh(points, [("triangle", triangles)], point_data={"M": np.stack(rows, axis=1)}), points


@pytest.mark.parametrize("layout", [3, 4, 6, 9])
def test_every_tensor_layout_gives_the_same_metric(layout):
    mesh, points = _tensor_mesh(layout)
    field = fields_io.field_from_mesh(mesh, "M", "metric")
    x, y = np.array([0.13, 0.5, 0.87]), np.array([0.21, 0.5, 0.93])
    want = np.stack(fields_io.field_from_mesh(_tensor_mesh(3)[0], "M", "metric")(x, y), axis=1)
    assert np.allclose(np.stack(field(x, y), axis=1), want, rtol=1e-12)


def test_a_cell_array_metric_is_carried_to_the_nodes():
    points, triangles = make_metric.sample_mesh()
    c = points[triangles, :2].mean(axis=1)
    cells = np.stack(make_metric.metric(c[:, 0], c[:, 1]), axis=1)
    mesh = meshio.Mesh(points, [("triangle", triangles)], cell_data={"M": [cells]})
    field = fields_io.field_from_mesh(mesh, "M", "metric")
    got = np.stack(field(np.array([0.5]), np.array([0.5])), axis=1)
    want = np.stack(make_metric.metric(np.array([0.5]), np.array([0.5])), axis=1)
    assert np.allclose(got, want, rtol=0.02)


def _bad_metric_file(tmp_path: Path, node: int = 17, row=(1.0, 1.0, 2.0)) -> Path:
    points, triangles = make_metric.sample_mesh()
    m = np.stack(make_metric.metric(points[:, 0], points[:, 1]), axis=1)
    m[node] = row
    path = tmp_path / "m.vtu"
    meshio.write(path, meshio.Mesh(points, [("triangle", triangles)], point_data={"M": m}))
    return path


@pytest.mark.parametrize("row", [(1.0, 1.0, 2.0), (-1.0, -1.0, 0.0), (np.nan, 1.0, 0.0), (0.0, 1.0, 0.0)])
def test_a_metric_file_not_positive_definite_is_named_with_the_node(tmp_path, row):
    path = _bad_metric_file(tmp_path, 17, row)
    with pytest.raises(InputError) as info:
        fields_io.read_field(path, "M", "metric", relative_to=tmp_path)
    msg = str(info.value)
    x, y = make_metric.sample_mesh()[0][17, :2]
    assert f"{path}: array 'M' is not positive definite at node 17 ({x:g}, {y:g})" in msg


def test_a_metric_array_of_two_components_is_refused(tmp_path):
    points, triangles = make_metric.sample_mesh()
    mesh = meshio.Mesh(points, [("triangle", triangles)], point_data={"V": points[:, :2]})
    with pytest.raises(InputError, match="a metric needs a symmetric tensor.*'V' has 2"):
        fields_io.field_from_mesh(mesh, "V", "metric", source="v.vtu")


# ---------------------------------------------------------------------------------------------
# Meshing with a metric.


def test_the_metric_file_case_meshes_all_quad_and_in_band(file_result):
    check_result(file_result, reference_for(METRIC_CASE))
    assert file_result.kind == "all-quad" and len(file_result.triangles) == 0
    share = in_band_share(file_result)
    assert share >= IN_BAND_TARGET
    reported = file_result.report["metric_in_band"]
    assert reported is not None and abs(reported - share) <= AGREEMENT
    # The cells are rectangles, as the metric asks: from 5 at the bottom to 1.4 at the top.
    a, b = metric_lengths(file_result.points, file_result.quads, lambda x, y: (1 + 0 * x, 1 + 0 * x, 0 * x))
    aspect = np.maximum(a, b) / np.minimum(a, b)
    low = np.asarray(file_result.points)[np.asarray(file_result.quads)].mean(axis=1)[:, 1] < 0.2
    assert np.median(aspect[low]) > 2.5


def test_the_metric_file_case_meshes_quad_dominant_in_band():
    result = squarepack.mesh(squarepack.load_case(METRIC_CASE), mesh="quad-dominant")
    check_result(result, reference_for(METRIC_CASE))
    assert len(result.triangles) > 0
    share = in_band_share(result)
    assert share >= IN_BAND_TARGET
    assert abs(result.report["metric_in_band"] - share) <= AGREEMENT


def test_a_metric_from_a_meshio_mesh_gives_the_file_case_mesh(file_result):
    mesh = meshio.read(METRIC_CASE.parent / "metric.vtu")
    result = squarepack.mesh(squarepack.Case(SQUARE, metric=(mesh, "M"), name="metric_file"))
    assert np.array_equal(result.points, file_result.points)
    assert np.array_equal(result.quads, file_result.quads)


@pytest.mark.parametrize("form", ["callable", "expressions"])
def test_a_metric_from_code_or_expressions_meshes_in_band(form):
    metric = make_metric.metric if form == "callable" else _metric_expressions()
    result = squarepack.mesh(squarepack.Case(SQUARE, metric=metric))
    check_result(result, reference_for(METRIC_CASE))
    assert len(result.triangles) == 0
    share = in_band_share(result)
    assert share >= IN_BAND_TARGET
    assert abs(result.report["metric_in_band"] - share) <= AGREEMENT


def test_two_lengths_along_and_across_mesh_in_band():
    result = squarepack.mesh(squarepack.load_case(ALONG_ACROSS_CASE))
    check_result(result, reference_for(ALONG_ACROSS_CASE))
    assert len(result.triangles) == 0

    def metric(x, y):
        # make_metric's lengths, at the case's fixed 30°.
        along, across, _ = make_metric.lengths(x, y)
        t = np.radians(30.0)
        a, b = 1 / along**2, 1 / across**2
        c, s = np.cos(t), np.sin(t)
        return a * c * c + b * s * s, a * s * s + b * c * c, (a - b) * c * s

    share = in_band_share(result, metric)
    assert share >= IN_BAND_TARGET
    assert abs(result.report["metric_in_band"] - share) <= AGREEMENT
    # The same lengths given in code make the same mesh as the file.
    again = squarepack.mesh(squarepack.Case(
        SQUARE, size={"along": np.float64(0.03), "across": "0.006 + 0.015*y"}, direction=30,
        name="along_across",
    ))
    assert np.array_equal(again.points, result.points) and np.array_equal(again.quads, result.quads)


def test_an_isotropic_case_has_no_metric_share():
    result = squarepack.mesh(squarepack.Case(SQUARE, size=0.1, direction=0))
    assert result.report["metric_in_band"] is None


# ---------------------------------------------------------------------------------------------
# Bad metrics.


def _case_file(tmp_path: Path, **keys) -> Path:
    doc = {"format": "squarepack-case/1", "name": "bad", "domain": {"outer": {"polygon": SQUARE.tolist()}}}
    doc.update(keys)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    return path


def test_a_case_whose_metric_file_is_not_positive_definite_names_both_files(tmp_path):
    _bad_metric_file(tmp_path)
    case = _case_file(tmp_path, metric={"file": "m.vtu", "array": "M"})
    with pytest.raises(InputError) as info:
        squarepack.load_case(case)
    msg = str(info.value)
    assert msg.startswith(f"{case}: ") and "m.vtu: array 'M' is not positive definite at node 17" in msg


def test_a_metric_expression_not_positive_definite_is_refused():
    with pytest.raises(InputError) as info:
        squarepack.mesh(squarepack.Case(SQUARE, metric=["1", "1", "2*x"]))
    msg = str(info.value)
    assert "metric" in msg and "positive definite" in msg


def test_a_metric_callable_not_positive_definite_is_refused():
    with pytest.raises(InputError) as info:
        squarepack.mesh(squarepack.Case(SQUARE, metric=lambda x, y: (1 + 0 * x, 1 + 0 * x, 2 + 0 * x)))
    # The core names the first grid point inside the domain where it fails, and the tensor there.
    msg = str(info.value)
    assert "metric: not a positive definite tensor at (" in msg and "[mxx, myy, mxy] = [1, 1, 2]" in msg


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(metric=[1e4, 1e4, 0], size=0.1), ["metric", "leave size out"]),
        (dict(metric=[1e4, 1e4, 0], direction=30), ["metric", "leave direction out"]),
        (dict(metric=[1e4, 1e4]), ["metric", "2 items"]),
        (dict(metric="1, 1, 0"), ["metric", "str"]),
        (dict(metric=[1e4, None, 0]), ["metric", "myy", "None"]),
        (dict(metric=lambda x, y: (x, y)), ["metric", "three arrays"]),
        (dict(metric=lambda x, y: (x, y, "z")), ["metric (mxy)", "real numbers"]),
        (dict(size={"along": lambda x, y: 0.1 + 0 * x, "across": 0.02}, direction=0), ["size.along", "callable"]),
    ],
)
def test_bad_metric_input_is_refused_by_name(kwargs, words):
    with pytest.raises(InputError) as info:
        squarepack.mesh(squarepack.Case(SQUARE, **kwargs))
    for w in words:
        assert w in str(info.value), (w, str(info.value))


def test_a_metric_with_regions_or_warm_remeshing_is_refused(file_result):
    from shapely.geometry import MultiPolygon, box

    with pytest.raises(InputError, match="metric"):
        squarepack.mesh(squarepack.Case(MultiPolygon([box(0, 0, 1, 1), box(1, 0, 2, 1)]), metric=[1e3, 1e3, 0]))
    with pytest.raises(InputError, match="warm remeshing"):
        squarepack.remesh(file_result, squarepack.load_case(METRIC_CASE))


@pytest.mark.parametrize(
    "keys, words",
    [
        (dict(metric=[1e4, 1e4, 0], size=0.1), ["bad.json", "metric", "size"]),
        (dict(metric=[1e4, 1e4, 0], direction={"angle": 0}), ["bad.json", "metric", "direction"]),
        (dict(metric=[1e4, 1e4, 0], boundary_layers=[{"loop": "outer", "first": 0.001, "growth": 1.2, "layers": 3}]),
         ["bad.json", "metric", "boundary_layers"]),
        (dict(size={"along": 0.05, "across": 0.02}, direction="boundary"), ["bad.json", "direction", "along and across"]),
    ],
)
def test_a_case_file_mixing_a_metric_with_what_it_excludes_is_refused(tmp_path, keys, words):
    path = _case_file(tmp_path, **keys)
    with pytest.raises(InputError) as info:
        squarepack.mesh(squarepack.load_case(path))
    for w in words:
        assert w in str(info.value), (w, str(info.value))


# ---------------------------------------------------------------------------------------------
# The command line.


def test_the_command_line_prints_the_metric_row(tmp_path):
    run = run_cli("mesh", METRIC_CASE, "-o", tmp_path / "m.msh")
    assert run.returncode == 0, run.stderr
    row = [ln for ln in run.stdout.splitlines() if "elements within [0.7, 1.4] of the metric" in ln]
    assert len(row) == 1, run.stdout
    share = float(row[0].split()[-1].rstrip("%")) / 100
    assert share >= IN_BAND_TARGET


def test_a_bad_metric_on_the_command_line_is_one_line_and_exit_status_2(tmp_path):
    _bad_metric_file(tmp_path)
    case = _case_file(tmp_path, metric={"file": "m.vtu", "array": "M"})
    run = run_cli("mesh", case, "-o", tmp_path / "bad.msh")
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1, run.stderr
    assert "bad.json" in lines[0] and "not positive definite at node 17" in lines[0]


def test_the_quality_table_shows_the_metric_share_only_with_a_metric():
    base = {"quads": 10, "triangles": 0, "nodes": 12, "valid": True, "size_ratio_median": 1.0}
    with_metric = format_report("m", "all-quad", {**base, "metric_in_band": 0.9134}, [], None)
    assert "elements within [0.7, 1.4] of the metric  91.3%" in with_metric
    assert "edge metric length median" in with_metric
    without = format_report("m", "all-quad", {**base, "metric_in_band": None}, [], None)
    assert "of the metric" not in without and "size ratio median" in without
