"""`load_case(path, size=..., direction=...)`: the file's fields replaced, in the syntax of the
command line's --size and --direction, with the file still read by the core's strict reader."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import squarepack
from conftest import case_file
from squarepack.case import direction_override, size_override


def _edited(tmp_path: Path, name: str, **fields) -> Path:
    doc = json.loads(case_file(name).read_text())
    doc.update(fields)
    path = tmp_path / f"{name}-edited.json"
    path.write_text(json.dumps(doc))
    return path


def test_overrides_give_the_mesh_of_the_edited_file(tmp_path: Path) -> None:
    edited = _edited(tmp_path, "plate_hole", size={"expr": "0.06 + 0.02*x"}, direction={"angle": 30.0})
    a = squarepack.mesh(squarepack.load_case(case_file("plate_hole"), size="0.06 + 0.02*x", direction=30))
    b = squarepack.mesh(squarepack.load_case(edited))
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.quads, b.quads)
    plain = squarepack.mesh(squarepack.load_case(case_file("plate_hole")))
    assert len(plain.quads) != len(a.quads)


@pytest.mark.parametrize(
    "given, spec",
    [(0.05, 0.05), (2, 2.0), ("0.05", 0.05), (" 0.05 ", 0.05), ("0.01 + 0.05*x", {"expr": "0.01 + 0.05*x"}),
     ({"expr": "0.02"}, {"expr": "0.02"})],
)
def test_size_values(given, spec) -> None:
    assert size_override(given) == spec


@pytest.mark.parametrize(
    "given, spec",
    [("boundary", "boundary"), (30, {"angle": 30.0}), ("-12.5", {"angle": -12.5}),
     ("-y, x", {"vector_expr": ["-y", "x"]}), ("atan2(y, x), 1", {"vector_expr": ["atan2(y, x)", "1"]}),
     (("-y", "x"), {"vector_expr": ["-y", "x"]}), ({"angle": 10}, {"angle": 10})],
)
def test_direction_values(given, spec) -> None:
    assert direction_override(given) == spec


def test_overrides_replace_what_the_fields_are(tmp_path: Path) -> None:
    case = squarepack.load_case(case_file("plate_hole"), size=0.05, direction="-y, x")
    prep = squarepack.prepare(case)
    assert prep.size_range == pytest.approx((0.05, 0.05))
    # The vector (-y, x) at (1, 0.5) is (-0.5, 1): a cross at atan2(1, -0.5) - 90° = 26.57°.
    assert np.degrees(prep.angle_at([1.0], [0.5])) == pytest.approx([26.565], abs=0.1)


@pytest.mark.parametrize(
    "field, value, words",
    [("size", -1, "must be > 0"), ("size", "0", "must be > 0"), ("size", "nan", "must be > 0"),
     ("size", "0.01+*x", "is not a valid size"), ("size", "z*2", "is not a valid size"),
     ("size", True, "must be a number"), ("size", [0.1], "must be a number"),
     ("direction", "foo", "must be 'boundary'"), ("direction", "1,2,3", "must be 'boundary'"),
     ("direction", "inf", "finite angle"), ("direction", "x,q", "is not a valid direction"),
     ("direction", "0,0", "is not a valid direction"), ("direction", ["x"], "must be 'boundary'")],
)
def test_a_bad_override_is_named_by_its_field_not_the_file(field: str, value, words: str) -> None:
    with pytest.raises(squarepack.InputError) as err:
        squarepack.load_case(case_file("plate_hole"), **{field: value})
    message = str(err.value)
    assert message.startswith(f"{field}: ") and words in message, message


def test_the_file_is_still_read_strictly(tmp_path: Path) -> None:
    """A key given twice in the file is refused with an override as without one."""
    text = case_file("plate_hole").read_text()
    twice = tmp_path / "twice.json"
    twice.write_text(text.replace('"name":', '"name": "first", "name":', 1))
    assert '"name": "first", "name":' in twice.read_text()
    for overrides in ({}, {"size": 0.05}, {"direction": 10}, {"size": "0.05", "direction": "boundary"}):
        with pytest.raises(squarepack.InputError, match=r"twice\.json.*duplicate key 'name'"):
            squarepack.load_case(twice, **overrides)


def test_an_overridden_file_field_is_not_read(tmp_path: Path) -> None:
    """The file's size names a mesh file that is not there: replaced, it is never opened."""
    path = _edited(tmp_path, "plate_hole", size={"file": "missing.vtu", "array": "d"})
    with pytest.raises(squarepack.InputError, match="missing.vtu"):
        squarepack.prepare(squarepack.load_case(path))
    prep = squarepack.prepare(squarepack.load_case(path, size=0.05))
    assert prep.size_range == pytest.approx((0.05, 0.05))
