"""Warm remeshing (issue 8, paper §4.3): packings saved and loaded, and a remesh from a previous
packing after a small change is valid and as good as meshing from scratch (never timed here:
benchmarks/remesh_warm.py measures the speed)."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import squarepack
from squarepack import InputError
from squarepack.remesh import PACKING_FORMAT

from conftest import CASES


def _doc(name: str) -> dict:
    return json.loads((CASES / f"{name}.json").read_text())


def _write(tmp: Path, doc: dict) -> Path:
    path = tmp / f"{doc['name']}.json"
    path.write_text(json.dumps(doc))
    return path


@pytest.fixture(scope="module")
def plate_hole() -> squarepack.Result:
    return squarepack.mesh(squarepack.load_case(CASES / "plate_hole.json"))


def test_save_load_round_trip(plate_hole: squarepack.Result, tmp_path: Path) -> None:
    path = tmp_path / "p.npz"
    squarepack.save_packing(plate_hole, path)
    d = squarepack.read_packing(path)
    core = plate_hole._core
    np.testing.assert_array_equal(d["centres"], core.cell_centres)
    np.testing.assert_array_equal(d["sides"], core.cell_sides)
    np.testing.assert_array_equal(d["angles"], core.cell_angles)
    np.testing.assert_array_equal(d["is_boundary"], core.cell_is_boundary)
    assert d["kind"] == plate_hole.kind
    face = squarepack.load_packing(path)
    np.testing.assert_array_equal(face, squarepack.face_cells(plate_hole))
    assert face.shape == (int((~core.cell_is_boundary).sum()), 2)


def test_remesh_from_a_file_equals_remesh_from_the_result(
    plate_hole: squarepack.Result, tmp_path: Path
) -> None:
    path = tmp_path / "p.npz"
    squarepack.save_packing(plate_hole, path)
    case = squarepack.load_case(CASES / "plate_hole.json")
    a = squarepack.remesh(plate_hole, case)
    b = squarepack.remesh(path, case)
    np.testing.assert_array_equal(a.points, b.points)
    # The unchanged case from its own packing: already at equilibrium, a few iterations.
    assert a.report["valid"] and a.packing["iterations"] < 60


@pytest.mark.parametrize("kind", ["all-quad", "quad-dominant"])
def test_reused_fields_are_the_fields_a_fresh_build_gives(kind: str, tmp_path: Path) -> None:
    # From a Result the core reuses the domain and fields the case left unchanged; from a file
    # it builds them anew. Both must mesh alike, also when the mesh kind (and so the size
    # grid's resolution) changed.
    case = squarepack.load_case(CASES / "graded_square.json")
    previous = squarepack.mesh(case)
    path = tmp_path / "g.npz"
    squarepack.save_packing(previous, path)
    a = squarepack.remesh(previous, case, mesh=kind)
    b = squarepack.remesh(path, case, mesh=kind)
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.quads, b.quads)
    assert a.report["valid"]


def test_a_size_change_is_seen_and_the_cells_follow_it(tmp_path: Path) -> None:
    # d × 0.9: the previous cells are carried to the new spacing before the dynamics, so the
    # warm run needs far fewer iterations than meshing from scratch and ends with as many cells.
    previous = squarepack.mesh(squarepack.load_case(CASES / "graded_square.json"))
    case = _changed("graded_square", tmp_path)
    cold = squarepack.mesh(case)
    warm = squarepack.remesh(previous, case)
    assert warm.packing["iterations"] < 0.5 * cold.packing["iterations"]
    assert warm.packing["final_cells"] == pytest.approx(cold.packing["final_cells"], rel=0.08)
    # Without the sides (a bare array of centres) the change cannot be seen: more iterations.
    bare = squarepack.remesh(squarepack.face_cells(previous), case)
    assert bare.report["valid"]
    assert warm.packing["iterations"] < bare.packing["iterations"]


def _changed(name: str, tmp: Path) -> squarepack.Case:
    doc = copy.deepcopy(_doc(name))
    if name == "plate_hole":
        doc["domain"]["holes"][0]["circle"]["center"][0] += 0.05
    else:
        doc["size"] = {"expr": f"0.9*({doc['size']['expr']})"}
    doc["name"] += "_changed"
    return squarepack.load_case(_write(tmp, doc))


@pytest.mark.parametrize("name", ["plate_hole", "graded_square"])
def test_warm_remesh_quality_matches_meshing_from_scratch(name: str, tmp_path: Path) -> None:
    previous = squarepack.mesh(squarepack.load_case(CASES / f"{name}.json"))
    case = _changed(name, tmp_path)
    cold = squarepack.mesh(case)
    warm = squarepack.remesh(previous, case)
    assert warm.report["valid"] and cold.report["valid"]
    for eps in ("eps_t", "eps_g"):
        assert warm.report[eps] <= 1.10 * cold.report[eps], (
            eps,
            warm.report[eps],
            cold.report[eps],
        )
    # The warm run did start from the previous cells, not from a fresh seeding.
    assert warm.packing["initial_cells"] >= 0.7 * len(squarepack.face_cells(previous))


def test_warm_remesh_with_a_looser_tolerance(tmp_path: Path) -> None:
    previous = squarepack.mesh(squarepack.load_case(CASES / "plate_hole.json"))
    case = _changed("plate_hole", tmp_path)
    cold = squarepack.mesh(case)
    warm = squarepack.remesh(previous, case, tolerance=1e-3)
    assert warm.report["valid"]
    for eps in ("eps_t", "eps_g"):
        assert warm.report[eps] <= 1.10 * cold.report[eps]
    assert warm.packing["iterations"] < cold.packing["iterations"]


def test_cli_save_packing_and_from(tmp_path: Path) -> None:
    from squarepack.cli import main

    first = tmp_path / "first.npz"
    assert main(["mesh", str(CASES / "plate_hole.json"), "-q", "--save-packing", str(first)]) == 0
    doc = copy.deepcopy(_doc("plate_hole"))
    doc["domain"]["holes"][0]["circle"]["center"][0] += 0.05
    moved = _write(tmp_path, doc)
    report = tmp_path / "r.json"
    second = tmp_path / "second.npz"
    args = [
        "mesh",
        str(moved),
        "-q",
        "--from",
        str(first),
        "--save-packing",
        str(second),
        "--report",
        str(report),
    ]
    assert main(args) == 0
    r = json.loads(report.read_text())
    assert r["valid"] and r["packing"]["initial_cells"] > 0.7 * len(squarepack.load_packing(first))
    assert len(squarepack.load_packing(second)) > 0


def test_cli_from_a_bad_file_is_an_input_error(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    from squarepack.cli import main

    bad = tmp_path / "bad.npz"
    bad.write_text("nope")
    assert main(["mesh", str(CASES / "plate_hole.json"), "-q", "--from", str(bad)]) == 2
    assert "not a packing file" in capsys.readouterr().err


def _npz(path: Path, **arrays) -> Path:
    np.savez(path, **arrays)
    return path


GOOD = {
    "format": np.array(PACKING_FORMAT),
    "version": np.array(1),
    "kind": np.array("all-quad"),
    "centres": np.zeros((3, 2)),
    "sides": np.ones(3),
    "angles": np.zeros(3),
    "is_boundary": np.array([True, False, False]),
}


@pytest.mark.parametrize(
    "change, message",
    [
        ({"format": np.array("something-else")}, "format tag is 'something-else'"),
        ({"version": np.array(99)}, "version 99 is not supported"),
        ({"sides": np.ones(4)}, "sides must have shape (3,)"),
        ({"centres": np.zeros((3, 3))}, "centres must be an (n, 2) float array"),
        ({"is_boundary": np.zeros(3)}, "is_boundary must be boolean"),
        ({"angles": np.array([0.0, np.nan, 0.0])}, "non-finite"),
    ],
)
def test_load_packing_validates(tmp_path: Path, change: dict, message: str) -> None:
    path = _npz(tmp_path / "p.npz", **{**GOOD, **change})
    with pytest.raises(InputError) as err:
        squarepack.load_packing(path)
    assert message in str(err.value) and str(path) in str(err.value)


def test_load_packing_missing_tag_missing_arrays_and_not_a_file(tmp_path: Path) -> None:
    no_tag = {k: v for k, v in GOOD.items() if k != "format"}
    with pytest.raises(InputError, match="no format tag"):
        squarepack.load_packing(_npz(tmp_path / "a.npz", **no_tag))
    no_sides = {k: v for k, v in GOOD.items() if k != "sides"}
    with pytest.raises(InputError, match="lacks sides"):
        squarepack.load_packing(_npz(tmp_path / "b.npz", **no_sides))
    with pytest.raises(InputError, match="no such packing file"):
        squarepack.load_packing(tmp_path / "missing.npz")
    np.testing.assert_array_equal(
        squarepack.load_packing(_npz(tmp_path / "c.npz", **GOOD)), np.zeros((2, 2))
    )


def test_remesh_rejects_a_bad_warm_start() -> None:
    case = squarepack.load_case(CASES / "plate_hole.json")
    with pytest.raises(InputError, match=r"\(n, 2\)"):
        squarepack.remesh(np.zeros((4, 3)), case)
    with pytest.raises(TypeError):
        squarepack.remesh(np.zeros((4, 2)), case, warm_start=np.zeros((4, 2)))
