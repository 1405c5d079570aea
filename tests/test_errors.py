"""Every bad-input class of issues 2 and 7, refused clearly by the CLI and by Python.

Each bad case is written to a file in tmp_path. The CLI must exit with status 2 and print
exactly one line on stderr (no traceback, no Rust panic); Python must raise
`squarepack.InputError` (a `ValueError`) whose message names the cause, and the CLI's line must
carry the same text.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Union

import numpy as np
import pytest

import squarepack
from conftest import case_file, run_cli

SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]


def case_doc(**changes: Any) -> dict:
    doc = {
        "format": "squarepack-case/1",
        "name": "bad",
        "domain": {"outer": {"polygon": SQUARE}, "holes": []},
        "size": 0.1,
        "direction": {"angle": 0},
    }
    doc.update(changes)
    return doc


def domain(outer: dict, *holes: dict) -> dict:
    return {"outer": outer, "holes": list(holes)}


def circle(cx: float, cy: float, r: float) -> dict:
    return {"circle": {"center": [cx, cy], "radius": r}}


def poly(*pts) -> dict:
    return {"polygon": [list(p) for p in pts]}


def xfail(reason: str):
    """A known wrong message, strict: the day it is fixed, the mark must go (XPASS fails)."""
    return pytest.mark.xfail(strict=True, reason=reason)


# (id, the file's content, words of which at least one must be in the message (lower case))
BAD: list = [
    # --- the file itself
    ("malformed-json", '{"format": "squarepack-case/1", "name": ', ["invalid json"]),
    ("trailing-garbage", json.dumps(case_doc()) + " x", ["invalid json"]),
    ("not-an-object", "[1, 2, 3]", ["object", "expected"]),
    ("unknown-format-version", case_doc(format="squarepack-case/3"), ["unsupported format"]),
    ("format-1-document-marked-2", case_doc(format="squarepack-case/2"), ["'domain' belongs to format 1"]),
    ("missing-format", {k: v for k, v in case_doc().items() if k != "format"}, ["missing key 'format'"]),
    ("missing-key-size", {k: v for k, v in case_doc().items() if k != "size"}, ["missing key 'size'"]),
    ("missing-key-domain", {k: v for k, v in case_doc().items() if k != "domain"}, ["missing key 'domain'"]),
    ("unknown-key", case_doc(colour="red"), ["unknown key 'colour'"]),
    ("unknown-nested-key", case_doc(domain={"outer": {"polygon": SQUARE}, "hole": []}), ["unknown key 'hole'"]),
    ("duplicate-key", '{"format": "squarepack-case/1", "format": "squarepack-case/1", "name": "x", '
     '"domain": {"outer": {"polygon": [[0,0],[1,0],[1,1]]}}, "size": 0.1, "direction": "boundary"}',
     ["duplicate"]),
    ("unknown-mesh-kind", case_doc(mesh="hex"), ["mesh kind 'hex'"]),
    ("unknown-direction-kind", case_doc(direction="sideways"), ["unknown direction"]),
    # --- non-finite numbers
    ("nan-literal", json.dumps(case_doc()).replace("0.1", "NaN"), ["invalid json"]),
    ("number-out-of-range", json.dumps(case_doc()).replace("0.1", "1e999"), ["finite", "out of range"]),
    ("infinite-coordinate", json.dumps(case_doc()).replace("[1, 1]", "[1, 1e400]"), ["finite", "out of range"]),
    ("string-for-number", case_doc(direction={"angle": "nan"}), ["expected a number"]),
    # --- polygon loops
    ("polygon-two-points", case_doc(domain=domain(poly((0, 0), (1, 0)))), ["at least 3"]),
    ("polygon-two-distinct", case_doc(domain=domain(poly((0, 0), (1, 0), (1, 0), (0, 0)))), ["distinct"]),
    pytest.param(
        "polygon-two-distinct-nonadjacent",
        case_doc(domain=domain(poly((0, 0), (1, 0), (0, 0), (1, 0)))),
        ["distinct"],
        marks=xfail("geometry/spec.rs counts only adjacent repeats, so non-adjacent ones are refused "
                    "as 'zero area', not as 'fewer than 3 distinct points'"),
    ),
    ("polygon-zero-area", case_doc(domain=domain(poly((0, 0), (1, 0), (2, 0)))), ["zero area"]),
    ("polygon-self-intersecting", case_doc(domain=domain(poly((0, 0), (2, 0), (2, 2), (1, -1), (0, 2)))),
     ["crosses itself at"]),
    ("hole-self-intersecting", case_doc(domain=domain({"polygon": [[-1, -1], [3, -1], [3, 3], [-1, 3]]},
                                                         poly((0, 0), (2, 2), (2, 0), (0, 1)))),
     ["crosses itself at"]),
    ("circle-negative-radius", case_doc(domain=domain(circle(0, 0, -1))), ["radius"]),
    # --- SVG loops
    ("svg-not-closed", case_doc(domain=domain({"svg": "M 0 0 L 1 0 L 1 1 L 0 1"})), ["not closed"]),
    ("svg-several-subpaths", case_doc(domain=domain({"svg": "M 0 0 L 1 0 L 1 1 Z M 2 2 L 3 2 L 3 3 Z"})),
     ["more than one subpath"]),
    ("svg-malformed-command", case_doc(domain=domain({"svg": "M 0 0 L 1 0 K 1 1 Z"})), ["malformed"]),
    ("svg-truncated-arc", case_doc(domain=domain({"svg": "M 0 0 L 1 0 A 1 Z"})), ["malformed"]),
    ("svg-empty", case_doc(domain=domain({"svg": ""})), ["svg", "empty"]),
    # --- holes
    ("hole-outside", case_doc(domain=domain(poly(*SQUARE), circle(3, 3, 0.1))), ["not inside"]),
    ("hole-crossing-outer", case_doc(domain=domain(poly(*SQUARE), circle(1, 0.5, 0.2))), ["crosses", "touches"]),
    ("hole-touching-outer", case_doc(domain=domain(poly(*SQUARE), circle(0.8, 0.5, 0.2))), ["touches"]),
    ("holes-overlapping", case_doc(domain=domain(poly(*SQUARE), circle(0.4, 0.5, 0.15), circle(0.6, 0.5, 0.15))),
     ["overlap"]),
    ("holes-touching", case_doc(domain=domain(poly(*SQUARE), circle(0.35, 0.5, 0.15), circle(0.65, 0.5, 0.15))),
     ["touch"]),
    ("hole-containing-hole", case_doc(domain=domain(poly(*SQUARE), circle(0.5, 0.5, 0.3), circle(0.5, 0.5, 0.1))),
     ["overlap", "inside"]),
    # --- size
    ("size-zero", case_doc(size=0), ["> 0"]),
    ("size-negative", case_doc(size=-0.1), ["> 0"]),
    ("size-negative-in-a-corner", case_doc(size={"expr": "0.1 - 0.2*x*y"}), ["> 0"]),
    ("size-nan-somewhere", case_doc(size={"expr": "log(x - 0.5)"}), ["nan"]),
    ("size-infinite-somewhere", case_doc(size={"expr": "0.1/(0*x)"}), ["inf"]),
    ("size-estimate-over-limit", case_doc(size=1e-5), ["elements estimated", "limit"]),
    ("size-string", case_doc(size="big"), ["size"]),
    # --- expressions (data, never code)
    ("expr-syntax-error", case_doc(size={"expr": "0.1 + * x"}), ["expression error"]),
    ("expr-unbalanced", case_doc(size={"expr": "(0.1 + x"}), ["expression error"]),
    ("expr-unknown-name", case_doc(size={"expr": "0.1 + z"}), ["unknown name 'z'"]),
    ("expr-unknown-function", case_doc(size={"expr": "0.1 + foo(x)"}), ["unknown function 'foo'"]),
    ("expr-python-code", case_doc(size={"expr": "__import__('os').system('true')"}), ["expression error"]),
    ("expr-attribute", case_doc(size={"expr": "x.__class__"}), ["expression error"]),
    ("expr-wrong-arity", case_doc(size={"expr": "atan2(x) + 1"}), ["expression error"]),
    ("expr-in-direction", case_doc(direction={"vector_expr": ["1", "exec(y)"]}), ["expression error"]),
    # --- direction
    ("direction-vanishing-everywhere", case_doc(direction={"vector_expr": ["0*x", "0"]}), ["vanishes"]),
    ("direction-vanishing-in-a-disc",
     case_doc(direction={"vector_expr": ["max(0, (x-0.5)^2 + (y-0.5)^2 - 0.04)", "0"]}), ["vanishes"]),
    ("direction-sample-outside", case_doc(direction={"samples": [[0.5, 0.5, 0], [2, 2, 30]]}), ["outside the domain"]),
    ("direction-no-samples", case_doc(direction={"samples": []}), ["sample"]),
    ("direction-sample-short", case_doc(direction={"samples": [[0.5, 0.5]]}), ["sample"]),
    # --- fields from files: not supported yet, refused clearly
    ("size-from-file", case_doc(size={"file": "result.vtu", "array": "h"}), ["not supported yet", "result.vtu"]),
]


def _ids(entry) -> str:
    return entry.values[0] if hasattr(entry, "values") else entry[0]


def _unpack(entry):
    return entry.values if hasattr(entry, "values") else entry


def _write(tmp_path: Path, name: str, content: Union[str, dict]) -> Path:
    path = tmp_path / f"{name}.json"
    path.write_text(content if isinstance(content, str) else json.dumps(content))
    return path


def _python_error(path: Path) -> squarepack.InputError:
    with pytest.raises(squarepack.InputError) as info:
        squarepack.mesh(squarepack.load_case(path))
    return info.value


def _assert_names(message: str, words: list) -> None:
    low = message.lower()
    assert any(w.lower() in low for w in words), f"message {message!r} names none of {words}"


def _assert_cli_refuses(path: Path, python_message: str, *args: str) -> None:
    run = run_cli("mesh", path, "-q", *args)
    assert run.returncode == 2, f"exit {run.returncode}; stderr: {run.stderr}"
    assert "Traceback" not in run.stderr and "panicked" not in run.stderr, run.stderr
    lines = run.stderr.strip("\n").splitlines()
    assert len(lines) == 1, f"stderr has {len(lines)} lines: {run.stderr!r}"
    assert lines[0] == f"squarepack: error: {python_message}"
    assert run.stdout == ""


@pytest.mark.parametrize("name,content,words", [pytest.param(*_unpack(e), id=_ids(e), marks=getattr(e, "marks", ())) for e in BAD])
def test_bad_case_is_refused(tmp_path: Path, name: str, content, words: list) -> None:
    path = _write(tmp_path, name, content)
    err = _python_error(path)
    assert isinstance(err, ValueError)
    message = str(err)
    assert "\n" not in message, "one line"
    # Every message starts with the file; the words must be in what follows (the file is named
    # after the case, so its name alone would match).
    assert message.startswith(f"{path}: "), message
    _assert_names(message[len(f"{path}: "):], words)
    _assert_cli_refuses(path, message)


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nowhere.json"
    with pytest.raises(squarepack.InputError) as info:
        squarepack.load_case(path)
    assert "nowhere.json" in str(info.value) and "cannot read" in str(info.value)
    # The command checks its files before any work, in its own words.
    for cmd in (["mesh", path, "-q"], ["fields", path], ["check", path, path]):
        run = run_cli(*cmd)
        assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1
        assert "Traceback" not in run.stderr
        assert str(path) in run.stderr and "no such file" in run.stderr, run.stderr
        assert run.stdout == ""


def test_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "binary.json"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(squarepack.InputError) as info:
        squarepack.load_case(path)
    _assert_cli_refuses(path, str(info.value))


def test_file_level_errors_name_the_file(tmp_path: Path) -> None:
    path = _write(tmp_path, "named", case_doc(colour="red"))
    assert str(path) in str(_python_error(path))


def test_estimate_limit_is_an_option(tmp_path: Path) -> None:
    """A lowered limit (Python `max_elements`, CLI `--max-elements`) refuses a case the
    default lets through; a raised one lets a finer case through `prepare`."""
    path = _write(tmp_path, "fine", case_doc(size=0.01))
    with pytest.raises(squarepack.InputError, match="limit"):
        squarepack.mesh(squarepack.load_case(path), max_elements=1000)
    with pytest.raises(squarepack.InputError, match="limit"):
        squarepack.prepare(squarepack.load_case(path), max_elements=1000)
    _assert_cli_refuses(path, str(_limit_message(path, 1000)), "--max-elements", "1000")
    run = run_cli("fields", path, "--max-elements", "1000")
    assert run.returncode == 2 and "limit" in run.stderr
    big = _write(tmp_path, "huge", case_doc(size=2e-4))  # 2.5e7 > 2e7
    with pytest.raises(squarepack.InputError, match="limit"):
        squarepack.prepare(squarepack.load_case(big))
    assert squarepack.prepare(squarepack.load_case(big), max_elements=1e8).estimated_elements > 2e7


def _limit_message(path: Path, limit: float) -> str:
    try:
        squarepack.mesh(squarepack.load_case(path), max_elements=limit)
    except squarepack.InputError as e:
        return str(e)
    raise AssertionError("not refused")


# ---------------------------------------------------------------------------------------------
# Bad input built in Python.


@pytest.mark.parametrize(
    "kwargs,words",
    [
        (dict(outer=np.array([[0, 0], [1, 0], [1, np.nan], [0, 1]])), ["nan"]),
        (dict(outer=np.array([[0, 0], [1, 0], [1, np.inf], [0, 1]])), ["inf"]),
        (dict(outer=np.zeros((4, 3))), ["(n, 2)"]),
        (dict(outer=SQUARE, size=float("inf")), ["inf"]),
        (dict(outer=SQUARE, size=float("nan")), ["nan"]),
        (dict(outer=SQUARE, size=True), ["size"]),
        (dict(outer=SQUARE, size=object()), ["size"]),
        (dict(outer=SQUARE, direction=float("nan")), ["nan"]),
        (dict(outer=SQUARE, direction=True), ["boolean"]),
        (dict(outer=SQUARE, mesh="hex"), ["mesh kind"]),
        (dict(outer=SQUARE, size="0.1 + import"), ["expression error"]),
        (dict(outer=SQUARE, size=lambda x, y: 0.1 - 0.2 * x * y), ["> 0"]),
        (dict(outer=SQUARE, size=lambda x, y: np.where(x > 0.5, np.nan, 0.1)), ["nan"]),
        (dict(outer=SQUARE, size=lambda x, y: -1.0 + 0 * x), ["positive", "> 0"]),
        (dict(outer=SQUARE, size=lambda x, y: 1 / 0), ["callable failed", "zerodivision"]),
        (dict(outer=SQUARE, direction=lambda x, y: np.where(x > 0.5, np.nan, 0.0)), ["non-finite"]),
        (dict(outer=SQUARE, direction=lambda x, y: (0 * x, 0 * y)), ["vanish"]),
        (dict(outer=SQUARE, direction=lambda x, y: (np.maximum(x - 0.5, 0), 0 * y)), ["vanish"]),
    ],
)
def test_bad_case_in_code_is_refused(kwargs: dict, words: list) -> None:
    with pytest.raises(squarepack.InputError) as info:
        squarepack.mesh(squarepack.Case(**kwargs))
    _assert_names(str(info.value), words)


def test_bad_options_are_input_errors() -> None:
    case = squarepack.Case(SQUARE, size=0.1, direction=0)
    with pytest.raises(squarepack.InputError, match="parameters"):
        squarepack.mesh(case, merge="best")
    with pytest.raises(squarepack.InputError, match="parameters"):
        squarepack.mesh(case, mesh="hex")
    with pytest.raises(squarepack.InputError, match="parameters"):
        squarepack.mesh(case, integrator="rk9")


def test_error_types() -> None:
    assert issubclass(squarepack.InputError, ValueError)
    assert issubclass(squarepack.MeshError, RuntimeError)
    assert not issubclass(squarepack.MeshError, ValueError)


def test_check_refuses_a_bad_mesh_file(tmp_path: Path) -> None:
    case = case_file("plate_hole")
    bad = tmp_path / "mesh.msh"
    bad.write_text("$MeshFormat\nthis is not gmsh\n")
    run = run_cli("check", case, bad)
    assert run.returncode == 2, run.stderr
    assert "Traceback" not in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1
    unknown = tmp_path / "mesh.xyz123"
    unknown.write_text("1 2 3\n")
    run = run_cli("check", case, unknown)
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1
