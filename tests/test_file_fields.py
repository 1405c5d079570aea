"""Size and direction fields from a previous analysis (issue 8): a field written on one mesh as
.vtu, read by a case file through `{"file": ..., "array": ...}`, and the mesh follows it."""

from __future__ import annotations

import json
from pathlib import Path

import meshio
import numpy as np
import pytest
import squarepack
from squarepack import InputError

SQUARE = {"outer": {"polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]}}


def _source_grid(n: int = 31, lo: float = -0.1, hi: float = 1.1) -> tuple[np.ndarray, np.ndarray]:
    """A structured quad mesh a little larger than the unit square (points (n², 3), quads)."""
    xs = np.linspace(lo, hi, n)
    X, Y = np.meshgrid(xs, xs)
    pts = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], axis=1)
    i = np.arange(n - 1)[:, None] * n + np.arange(n - 1)[None, :]
    quads = np.stack([i, i + 1, i + 1 + n, i + n], axis=-1).reshape(-1, 4)
    return pts, quads


def far(report: dict) -> float:
    """Mean alignment of the edges 3·d or more from the boundary (the report's last band)."""
    return report["alignment_bands"][2]["mean_deg"]


def _write_case(tmp: Path, size, direction, name: str = "from_file") -> Path:
    path = tmp / f"{name}.json"
    doc = {
        "format": "squarepack-case/1",
        "name": name,
        "domain": SQUARE,
        "size": size,
        "direction": direction,
    }
    path.write_text(json.dumps(doc))
    return path


@pytest.fixture
def field_file(tmp_path: Path) -> Path:
    """field.vtu: a uniform 30° vector, a circular vector field centred at (-0.3, -0.3), a
    graded size, a stress tensor (cell array, principal direction 20°) and a few bad arrays."""
    pts, quads = _source_grid()
    x, y = pts[:, 0], pts[:, 1]
    t = np.radians(30.0)
    rot = np.tile([np.cos(t), np.sin(t), 0.0], (len(pts), 1))
    circ = np.stack([-(y + 0.3), x + 0.3, np.zeros_like(x)], axis=1)
    # Stress with principal axes at 20° (and 110°): R diag(3, -1) Rᵀ, as (xx, yy, xy).
    a = np.radians(20.0)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    S = R @ np.diag([3.0, -1.0]) @ R.T
    stress = np.tile([S[0, 0], S[1, 1], S[0, 1]], (len(quads), 1))
    nan_size = 0.04 + 0 * x
    nan_size[7] = np.nan
    mesh = meshio.Mesh(
        pts,
        [("quad", quads)],
        point_data={
            "v": rot,
            "circle": circ,
            "h": 0.02 + 0.04 * x,
            "negative": 0.04 - 0.1 * x,
            "nan_size": nan_size,
            "five": np.zeros((len(pts), 5)),
        },
        cell_data={"stress": [stress]},
    )
    path = tmp_path / "field.vtu"
    mesh.write(path)
    return path


def test_uniform_vector_field_from_vtu_aligns(field_file: Path) -> None:
    case = squarepack.load_case(
        _write_case(field_file.parent, 0.025, {"file": "field.vtu", "array": "v"})
    )
    prep = squarepack.prepare(case)
    got = np.degrees(prep.angle_at(np.array([0.2, 0.5, 0.9]), np.array([0.3, 0.5, 0.8])))
    np.testing.assert_allclose(got, 30.0, atol=0.1)
    r = squarepack.mesh(case)
    assert r.report["valid"]
    # Measured 0.8° for the same field given directly (3.8° over all edges: the boundary at 0°
    # cannot follow a 30° field).
    assert far(r.report) < 5.0
    direct = squarepack.mesh(squarepack.Case(SQUARE["outer"], size=0.025, direction=30.0)).report
    assert (
        abs(far(r.report) - far(direct)) < 0.5
    )


def test_circular_vector_field_from_vtu(field_file: Path) -> None:
    """A circular field centred outside the square (its cross turns by ~90° across it): the file
    gives the same mesh quality as the same field as a callable, within 1° (the 31 × 31 source
    grid is coarse near the corner closest to the centre). Measured 3·d or more from the
    boundary: 4.1° from the callable."""
    case = squarepack.load_case(
        _write_case(field_file.parent, 0.025, {"file": "field.vtu", "array": "circle"})
    )
    r = squarepack.mesh(case).report
    assert r["valid"]
    assert far(r) < 8.0
    direct = squarepack.mesh(
        squarepack.Case(SQUARE["outer"], size=0.025, direction=lambda x, y: (-(y + 0.3), x + 0.3))
    ).report
    assert abs(far(r) - far(direct)) < 1.0


def test_size_from_file(field_file: Path) -> None:
    case = squarepack.load_case(
        _write_case(field_file.parent, {"file": "field.vtu", "array": "h"}, {"angle": 0})
    )
    prep = squarepack.prepare(case)
    x = np.array([0.0, 0.25, 0.5, 1.0])
    np.testing.assert_allclose(prep.size_at(x, 0.5 + 0 * x), 0.02 + 0.04 * x, rtol=1e-3)
    r = squarepack.mesh(case).report
    assert r["valid"]
    assert 0.9 < r["size_ratio_median"] < 1.1


def test_stress_tensor_principal_direction(field_file: Path) -> None:
    """A cell array of a symmetric tensor (xx, yy, xy): the mesh follows its principal axes."""
    case = squarepack.load_case(
        _write_case(field_file.parent, 0.03, {"file": "field.vtu", "array": "stress"})
    )
    prep = squarepack.prepare(case)
    got = np.degrees(prep.angle_at(np.array([0.3, 0.7]), np.array([0.4, 0.6])))
    assert np.all(np.abs(((got - 20.0) + 45.0) % 90.0 - 45.0) < 0.1)
    r = squarepack.mesh(case).report
    assert r["valid"] and far(r) < 5.0


@pytest.mark.parametrize(
    "k, tensor, expected",
    [
        (4, lambda S: [S[0, 0], S[0, 1], S[1, 0], S[1, 1]], 20.0),
        (6, lambda S: [S[0, 0], S[1, 1], 7.0, S[0, 1], 0.0, 0.0], 20.0),
        (9, lambda S: [S[0, 0], S[0, 1], 0.0, S[1, 0], S[1, 1], 0.0, 0.0, 0.0, 7.0], 20.0),
    ],
)
def test_tensor_layouts(k: int, tensor, expected: float) -> None:
    a = np.radians(expected)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    S = R @ np.diag([-5.0, 1.0]) @ R.T  # compression dominant: largest |eigenvalue| at 20°
    pts, quads = _source_grid(5)
    row = tensor(S)
    assert len(row) == k
    mesh = meshio.Mesh(pts, [("quad", quads)], point_data={"t": np.tile(row, (len(pts), 1))})
    f = squarepack.field_from_mesh(mesh, "t", "direction")
    got = f(np.array([0.5, 0.1]), np.array([0.5, 0.9]))
    np.testing.assert_allclose(((got - expected) + 45.0) % 90.0 - 45.0, 0.0, atol=1e-9)


def test_outside_the_source_mesh_takes_the_nearest_value() -> None:
    pts, quads = _source_grid(11, 0.0, 0.5)  # covers only [0, 0.5]²
    mesh = meshio.Mesh(pts, [("quad", quads)], point_data={"h": 0.01 + pts[:, 0] + 2 * pts[:, 1]})
    f = squarepack.field_from_mesh(mesh, "h", "size")
    np.testing.assert_allclose(
        f(np.array([0.25, 0.9, 0.9, -1.0]), np.array([0.25, 0.25, 0.9, 0.0])),
        [0.01 + 0.75, 0.01 + 0.5 + 0.5, 0.01 + 0.5 + 1.0, 0.01],
    )


def test_cross_interpolation_does_not_cancel() -> None:
    """v and −v, and v and its 90° rotation, are the same cross: interpolating between them must
    keep the direction (interpolating raw vectors or θ would not)."""
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    v = np.array([[1.0, 0.2, 0.0], [-1.0, -0.2, 0.0], [-0.2, 1.0, 0.0]])
    f = squarepack.field_from_mesh(
        meshio.Mesh(pts, [("triangle", np.array([[0, 1, 2]]))], point_data={"v": v}),
        "v",
        "direction",
    )
    np.testing.assert_allclose(
        f(np.array([0.3]), np.array([0.3])), np.degrees(np.arctan2(0.2, 1.0)), atol=1e-9
    )


def test_case_accepts_a_meshio_mesh_and_a_grid(field_file: Path) -> None:
    mesh = meshio.read(field_file)
    case = squarepack.Case(SQUARE["outer"], size=(mesh, "h"), direction=(mesh, "v"))
    prep = squarepack.prepare(case)
    assert abs(np.degrees(prep.angle_at(np.array([0.5]), np.array([0.5])))[0] - 30.0) < 0.1
    assert abs(prep.size_at(np.array([0.5]), np.array([0.5]))[0] - 0.04) < 1e-4
    xs = np.linspace(0, 1, 6)
    grid_case = squarepack.Case(
        SQUARE["outer"],
        size=(xs, xs, np.full((6, 6), 0.05)),
        direction=(xs, xs, np.full((6, 6), -15.0)),
    )
    prep = squarepack.prepare(grid_case)
    assert abs(np.degrees(prep.angle_at(np.array([0.4]), np.array([0.6])))[0] + 15.0) < 0.1
    assert squarepack.mesh(grid_case).report["valid"]


@pytest.mark.parametrize(
    "which, spec, message",
    [
        ("direction", {"file": "missing.vtu", "array": "v"}, "no such file"),
        ("direction", {"file": "garbage.vtu", "array": "v"}, "meshio cannot read it"),
        (
            "direction",
            {"file": "field.vtu", "array": "nope"},
            "available arrays: 'circle', 'five', 'h'",
        ),
        ("direction", {"file": "field.vtu", "array": "five"}, "has 5"),
        ("direction", {"file": "field.vtu", "array": "h"}, "has 1"),
        ("size", {"file": "field.vtu", "array": "v"}, "scalar array; 'v' has 3 components"),
        ("size", {"file": "field.vtu", "array": "negative"}, "must be finite and > 0"),
        ("size", {"file": "field.vtu", "array": "nan_size"}, "must be finite and > 0"),
    ],
)
def test_errors(field_file: Path, which: str, spec: dict, message: str) -> None:
    (field_file.parent / "garbage.vtu").write_text("not a mesh")
    size, direction = (spec, {"angle": 0}) if which == "size" else (0.05, spec)
    path = _write_case(field_file.parent, size, direction)
    with pytest.raises(InputError) as err:
        squarepack.load_case(path)
    text = str(err.value)
    assert message in text
    assert str(path) in text and which in text  # names the case file and the field


def test_available_arrays_include_cell_arrays(field_file: Path) -> None:
    with pytest.raises(InputError, match=r"'stress \(cell\)'"):
        squarepack.read_field(field_file, "nope", "direction")


def test_zero_vector_field_is_an_error() -> None:
    pts, quads = _source_grid(3)
    mesh = meshio.Mesh(pts, [("quad", quads)], point_data={"z": np.zeros((len(pts), 2))})
    with pytest.raises(InputError, match="zero"):
        squarepack.field_from_mesh(mesh, "z", "direction")


def test_cli_meshes_a_case_with_file_fields(field_file: Path, tmp_path: Path) -> None:
    from squarepack.cli import main

    path = _write_case(
        field_file.parent, {"file": "field.vtu", "array": "h"}, {"file": "field.vtu", "array": "v"}
    )
    assert main(["mesh", str(path), "-q", "-o", str(tmp_path / "out.vtu")]) == 0
    assert (tmp_path / "out.vtu").exists()
