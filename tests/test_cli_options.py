"""Every option of every `squarepack` subcommand, and every mesh extension it cannot write, given
a bad value: exit 2, one line on stderr naming the option, no traceback, nothing written, and
before any work (the case given would take minutes to mesh; the timeout only guards a hang).

The options are read from the parser itself, so an option added without a bad value here fails
`test_every_option_has_bad_values`."""

from __future__ import annotations

import json
import os
import pty
import signal
import subprocess
import sys
import threading
import time
from importlib.util import find_spec
from pathlib import Path

import meshio
import numpy as np
import pytest
from meshio._helpers import extension_to_filetypes

from conftest import case_file, run_cli
from squarepack import cli
from squarepack.io import MESH_WRITERS

#: A hang guard, not a speed bound: a check that let the run through would mesh for minutes.
HANG_GUARD_S = 120

#: d = 0.0007 on plate_hole: about 3.7·10⁶ elements, minutes of meshing on this machine.
SLOW_SIZE = 0.0007

CASE, MESH_FILE, DIRECTORY, TEXT_FILE = "slow.json", "square.vtu", "adir", "notes.xyz"

#: Options that take no value, so they have no bad value.
FLAGS = {"--help", "--version", "--quiet"}


def _refused_extensions() -> list[str]:
    """Every extension meshio knows that `-o` must refuse here: formats that cannot hold the
    mesh, and formats whose writer's module is missing."""
    out = []
    for ext, kinds in sorted(extension_to_filetypes.items()):
        if ext in (".msh", ".inp"):
            continue  # written by squarepack.io
        need = MESH_WRITERS.get(kinds[0], "refused")
        if need == "refused" or (need is not None and find_spec(need) is None):
            out.append(f"out{ext}")
    return out


def _unreadable_mesh_extensions() -> list[str]:
    return [f"in.{ext}" for ext, need in (("med", "h5py"), ("exo", "netCDF4")) if find_spec(need) is None]


#: (subcommand, option) -> bad values; a value is the option's argument, or a list of
#: arguments when the bad thing is the option given twice. "$CASE" and "$MESH" stand for the
#: input files. The subcommand's valid arguments are added in `_argv`.
BAD: dict[tuple[str, str], list] = {
    ("", "COMMAND"): ["frobnicate"],
    ("mesh", "case"): ["missing.json", DIRECTORY],
    ("mesh", "--output"): ["out.xyz", "out", "nodir/out.msh", DIRECTORY, "$CASE",
                           ["out.vtu", "-o", "out.vtu"], *_refused_extensions(),
                           # hexahedra go to .msh, .vtu and .inp only; no 27-node brick in .inp
                           ["out.vtk", "--extrude", "1"], ["out.inp", "--extrude", "1", "--order", "2"]],
    ("mesh", "--extrude"): ["0", "-1", "nan", "inf", "thick", "", ["1", "--extrude", "2"]],
    ("mesh", "--layers"): ["2", ["0", "--extrude", "1"], ["-3", "--extrude", "1"],
                           ["1.5", "--extrude", "1"], ["many", "--extrude", "1"]],
    ("mesh", "--cap-names"): ["z0,z1", ["z0", "--extrude", "1"], ["z0,z0", "--extrude", "1"],
                              ["z0,", "--extrude", "1"], ["a,b,c", "--extrude", "1"]],
    ("mesh", "--size"): ["-1", "0", "nan", "inf", "0.01+*x", "z*2", "", ["0.1", "--size", "0.2"]],
    ("mesh", "--direction"): ["foo", "inf", "x,q", "0,0", "1,2,3", "", ["30", "--direction", "40"]],
    ("mesh", "--corners"): ["0", "180", "-5", "nan", "inf", "sharp", "", ["30", "--corners", "40"]],
    ("mesh", "--mesh"): ["hex", ["all-quad", "--mesh", "all-quad"]],
    ("mesh", "--msh-version"): ["3.0", "2.2"],
    ("mesh", "--msh-binary"): [["-o", "out.vtu"]],
    ("mesh", "--element"): ["CPS3", "cps8", "CAX8", "", "CPE4", ["CPE4", "-o", "out.vtu"], "C3D8",
                            ["C3D20", "--extrude", "1", "-o", "out.inp"], ["CPS4", "--extrude", "1", "-o", "out.inp"],
                            ["CPE4", "-o", "out.inp", "--element", "CAX4"],
                            ["CPS4", "--order", "2", "--serendipity", "-o", "out.inp"]],
    # An .inp of quad9 (Abaqus has no 9-node plane element): the message says --order 2 --serendipity.
    ("mesh", "--order"): ["3", "0", "two", "", ["2", "-o", "out.inp"], ["2", "--order", "2"]],
    ("mesh", "--serendipity"): [["-o", "out.msh"]],
    ("mesh", "--seed"): ["-5", "1.5", "abc", str(2**64), ["1", "--seed", "2"]],
    ("mesh", "--merge"): ["best"],
    ("mesh", "--max-iterations"): ["0", "-1", "ten"],
    ("mesh", "--smoothing"): ["-1", "2.5", "many"],
    ("mesh", "--max-elements"): ["0", "-1", "nan", "inf", "many"],
    ("mesh", "--report"): ["nodir/r.json", DIRECTORY, "$CASE", ["r.json", "--plot", "r.json"]],
    ("mesh", "--plot"): ["p.xyz", "p", "nodir/p.png", ["p.svg", "--plot", "p.svg"]],
    ("mesh", "--stages"): ["s.xyz", "s.gif", "nodir/s.png", ["s.png", "--plot", "s.png"]],
    ("mesh", "--plot-quality"): ["q.xyz", "nodir/q.png", "$CASE"],
    ("mesh", "--quality-measure"): ["worst", "alignment"],
    ("mesh", "--from"): ["missing.npz", DIRECTORY, "$CASE"],
    ("mesh", "--save-packing"): ["p.txt", "nodir/p.npz"],
    ("fields", "case"): ["missing.json", DIRECTORY],
    ("fields", "--size"): ["-1", "0.01+*x", ["0.1", "--size", "0.2"]],
    ("fields", "--direction"): ["foo", "x,q", ["30", "--direction", "40"]],
    ("fields", "--corners"): ["200", "some", ["all", "--corners", "all"]],
    ("check", "--size"): ["0", "z"],
    ("check", "--corners"): ["0", "1e400"],
    ("check", "--direction"): ["nan", "0,0"],
    ("fields", "--plot"): ["f.xyz", "nodir/f.png", "$CASE", ["f.png", "--plot", "f.png"]],
    ("fields", "--max-elements"): ["0", "nan", ["1e6", "--max-elements", "2e6"]],
    ("check", "case"): ["missing.json", DIRECTORY],
    ("check", "mesh_file"): ["missing.vtu", DIRECTORY, TEXT_FILE, *_unreadable_mesh_extensions()],
    ("check", "--report"): ["nodir/r.json", DIRECTORY, "$MESH"],
    # "layers" alone: the case is a JSON file, whose regions are its own.
    ("mesh", "--regions"): ["layer", "layers", ["layers", "--regions", "layers"]],
    ("fields", "--regions"): ["faces", "layers"],
    ("check", "--regions"): ["layers"],
    # batch: its cases are slow.json too; its -o is OUTDIR (a folder, made only after the checks).
    ("batch", "CASE"): ["missing.json", DIRECTORY],
    ("batch", "--output"): [TEXT_FILE, "nodir/out", ["bout", "-o", "bout2"]],
    ("batch", "--format"): ["xyz", "stl", "", ".", ["msh", "msh"], ["msh", "--format", "vtu"],
                            *[f.removeprefix("out.") for f in _refused_extensions() if f.count(".") == 1]],
    ("batch", "--jobs"): ["0", "-1", "two", "2000", ["2", "--jobs", "3"], ["2", "--dask", "tcp://127.0.0.1:9"]],
    ("batch", "--table"): ["missing.csv", DIRECTORY, "unknown.csv", "badcell.csv", "header.csv", "seed.csv",
                           "twice.csv", "names.csv"],
    ("batch", "--dask"): ["tcp://127.0.0.1:9", ["tcp://127.0.0.1:9", "--dask", "tcp://127.0.0.1:10"]],
    ("batch", "--size"): ["-1", "0.01+*x", ["0.1", "--size", "0.2"]],
    ("batch", "--direction"): ["foo", "0,0"],
    ("batch", "--corners"): ["0", "sharp"],
    ("batch", "--regions"): ["layer", "layers"],
    ("batch", "--mesh"): ["hex"],
    ("batch", "--order"): ["3", ["2", "--format", "inp"]],
    ("batch", "--serendipity"): [["--format", "msh"]],
    ("batch", "--msh-version"): ["3.0", ["2.2", "--format", "vtu"]],
    ("batch", "--msh-binary"): [["--format", "vtu"]],
    ("batch", "--element"): ["CPS3", "", ["CPE4", "--format", "vtu"]],
    ("batch", "--extrude"): ["0", "-1", "nan", "inf", "thick"],
    ("batch", "--layers"): ["2", ["0", "--extrude", "1"], ["1.5", "--extrude", "1"]],
    ("batch", "--cap-names"): ["z0,z1", ["z0,z0", "--extrude", "1"], ["a,b,c", "--extrude", "1"]],
    ("batch", "--seed"): ["-5", "abc"],
    ("batch", "--merge"): ["best"],
    ("batch", "--max-iterations"): ["0"],
    ("batch", "--smoothing"): ["-1"],
    ("batch", "--max-elements"): ["0", "nan"],
}

#: The tables of the batch --table values above: (file, text).
TABLES = {
    "unknown.csv": "seed,colour\n1,red\n",
    "badcell.csv": "seed,smoothing\n1,2\n2,-1\n",
    "header.csv": "seed\n",
    "seed.csv": "seed\n1\n",  # with --seed on the command line as well
    "twice.csv": "seed,seed\n1,2\n",
    "names.csv": "name,seed\nrun,1\nrun,2\n",
}

#: What the one line must name for a positional argument.
POSITIONAL_LABEL = {"case": "case file", "CASE": "case file", "mesh_file": "mesh file", "COMMAND": "invalid choice"}


def _options(parser) -> dict[str, object]:
    """Every option (its longest flag) and positional (its metavar or dest) of a parser."""
    out = {}
    for action in parser._actions:
        if action.option_strings:
            out[max(action.option_strings, key=len)] = action
        else:
            out[action.metavar or action.dest] = action
    return out


def _subparsers():
    parser = cli.build_parser()
    (sub,) = [a for a in parser._actions if hasattr(a, "_name_parser_map")]
    return parser, sub._name_parser_map


def test_every_option_has_bad_values() -> None:
    parser, subs = _subparsers()
    missing = []
    for command, options in [("", set(_options(parser))), *[(name, set(_options(p))) for name, p in subs.items()]]:
        for option in options - FLAGS:
            if not BAD.get((command, option)):
                missing.append(f"{command or 'squarepack'} {option}")
    assert not missing, f"options without bad values in BAD: {missing}"
    stale = [k for k in BAD if k[0] and k[1] not in _options(subs[k[0]])]
    assert not stale, f"BAD names options the parser does not have: {stale}"


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    """A directory with a case that would take minutes to mesh, a small mesh file, a
    directory and a text file, all made before any run."""
    d = tmp_path_factory.mktemp("options")
    doc = json.loads(case_file("plate_hole").read_text())
    doc["size"] = SLOW_SIZE
    (d / CASE).write_text(json.dumps(doc))
    x, y = np.meshgrid(np.linspace(-1, 1, 5), np.linspace(-0.5, 0.5, 3))
    i, j = np.meshgrid(np.arange(4), np.arange(2))
    k = (j * 5 + i).ravel()
    meshio.write(d / MESH_FILE, meshio.Mesh(np.column_stack([x.ravel(), y.ravel()]),
                                            [("quad", np.column_stack([k, k + 1, k + 6, k + 5]))]))
    (d / DIRECTORY).mkdir()
    (d / TEXT_FILE).write_text("not a mesh\n")
    for name, text in TABLES.items():
        (d / name).write_text(text)
    for name in _unreadable_mesh_extensions():
        (d / name).write_text("x\n")
    return d


def _argv(command: str, option: str, value) -> list[str]:
    values = value if isinstance(value, list) else [value]
    values = [{"$CASE": CASE, "$MESH": MESH_FILE}.get(v, v) for v in values]
    if command == "":
        return values
    positionals = {"mesh": {"case": CASE}, "fields": {"case": CASE}, "batch": {"CASE": CASE},
                   "check": {"case": CASE, "mesh_file": MESH_FILE}}[command]
    if option in positionals:
        args = [values[0] if k == option else v for k, v in positionals.items()]
    else:
        args = list(positionals.values())
        # An option whose bad value is in what it qualifies: name an output that it needs.
        prefix = "-o" if option == "--output" else option
        args += [prefix, values[0], *values[1:]]
    if command == "batch" and option != "--output":
        # Its OUTDIR, which no check may make; seed.csv is refused for --seed given as well.
        args += ["-o", "bout"] + (["--seed", "3"] if values[0] == "seed.csv" else [])
    return [command, *args]


def _snapshot(d: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(d)): (p.stat().st_size, p.stat().st_mtime_ns) for p in d.rglob("*")}


CASES = [
    pytest.param(cmd, opt, v, id=f"{cmd or 'top'} {opt} {v if isinstance(v, str) else ' '.join(v)}")
    for (cmd, opt), values in BAD.items()
    for v in values
]


@pytest.mark.parametrize("command, option, value", CASES)
def test_bad_value_is_refused_before_any_work(workdir: Path, command: str, option: str, value) -> None:
    before = _snapshot(workdir)
    run = run_cli(*_argv(command, option, value), cwd=workdir, timeout=HANG_GUARD_S)
    lines = run.stderr.strip().splitlines()
    assert run.returncode == 2, (run.returncode, run.stderr)
    assert "Traceback" not in run.stderr and "panicked" not in run.stderr, run.stderr
    assert len(lines) == 1, run.stderr
    assert run.stdout == ""
    name = POSITIONAL_LABEL.get(option, option)
    named = name in lines[0] or (option == "--output" and "-o " in lines[0])
    assert named, f"the message does not name {name}: {lines[0]}"
    assert _snapshot(workdir) == before, "a file was written or changed"


def test_the_picture_checks_need_no_matplotlib(workdir: Path) -> None:
    """Valid picture names are checked from a table (cli/checks.py), not by importing
    matplotlib, which takes longer than a refusal may: a bad option after them is refused
    with matplotlib never imported."""
    pictures = ["--plot", "p.png", "--stages", "s.pdf", "--plot-quality", "q.svg"]
    run = run_cli("mesh", CASE, *pictures, "--save-packing", "p.txt", cwd=workdir,
                  env={"PYTHONPROFILEIMPORTTIME": "1"}, timeout=HANG_GUARD_S)
    assert run.returncode == 2, run.stderr
    errors = [line for line in run.stderr.splitlines() if not line.startswith("import time:")]
    assert len(errors) == 1 and "--save-packing p.txt" in errors[0], errors
    imported = [line.split("|")[-1].strip() for line in run.stderr.splitlines() if line.startswith("import time:")]
    assert "squarepack.cli.checks" in imported  # the profile is on
    assert not [m for m in imported if m.startswith("matplotlib")]


def test_the_picture_table_is_what_matplotlib_writes() -> None:
    """Every extension of the checks' table is one matplotlib lists and saves here; what it
    lists beyond the table is what the table leaves out on purpose (see its comment), so a
    format a new matplotlib adds is a decision, not an accident."""
    import io as bytes_io

    from matplotlib.backend_bases import FigureCanvasBase
    from matplotlib.figure import Figure

    from squarepack.cli.checks import PICTURE_EXTENSIONS

    listed = set(FigureCanvasBase.get_supported_filetypes())
    assert PICTURE_EXTENSIONS <= listed, PICTURE_EXTENSIONS - listed
    assert listed - PICTURE_EXTENSIONS <= {"pgf", "webp", "gif", "avif"}, listed - PICTURE_EXTENSIONS
    for ext in sorted(PICTURE_EXTENSIONS):
        fig = Figure(figsize=(0.5, 0.5))
        fig.text(0.5, 0.5, "x")
        out = bytes_io.BytesIO()
        fig.savefig(out, format=ext, dpi=10)
        assert out.getbuffer().nbytes > 0, ext


def test_every_accepted_extension_writes_the_whole_mesh(tmp_path: Path) -> None:
    """The formats -o accepts give back every quad and triangle (plate_hole, quad-dominant, so
    both kinds of element are there); the two meshio cannot read back are counted in the file."""
    outs = []
    for ext, kinds in sorted(extension_to_filetypes.items()):
        need = MESH_WRITERS.get(kinds[0], "refused")
        if ext in (".msh", ".inp") or (need != "refused" and (need is None or find_spec(need))):
            outs.append(tmp_path / f"m{ext}")
    args = ["mesh", case_file("plate_hole"), "--mesh", "quad-dominant", "-q", "--report", tmp_path / "r.json"]
    for out in outs:
        args += ["-o", out]
    run = run_cli(*args, timeout=HANG_GUARD_S)
    assert run.returncode == 0, run.stderr
    r = json.loads((tmp_path / "r.json").read_text())
    assert r["triangles"] > 0 and r["quads"] > 0
    for out in outs:
        if out.suffix == ".avs":
            nodes, cells = map(int, out.read_text().splitlines()[1].split()[:2])
            assert nodes == r["nodes"] and cells >= r["quads"] + r["triangles"], out
        elif out.suffix == ".svg":
            assert out.read_text().count("<path") >= r["quads"] + r["triangles"], out
        else:
            m = meshio.read(out)
            count = {t: sum(len(c.data) for c in m.cells if c.type == t) for t in ("quad", "triangle")}
            assert (count["quad"], count["triangle"]) == (r["quads"], r["triangles"]), out
            assert len(m.points) == r["nodes"], out


def test_size_and_direction_on_the_command_line_override_the_case(tmp_path: Path) -> None:
    """`--size` and `--direction` give the mesh of the case file with those values written in."""
    doc = json.loads(case_file("plate_hole").read_text())
    doc["size"] = {"expr": "0.04 + 0.02*x"}
    doc["direction"] = {"angle": 30.0}
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(doc))
    a = run_cli("mesh", case_file("plate_hole"), "-q", "--size", "0.04 + 0.02*x", "--direction", "30",
                "--report", tmp_path / "a.json")
    b = run_cli("mesh", edited, "-q", "--report", tmp_path / "b.json")
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    ra, rb = (json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json"))
    for key in ("quads", "nodes", "eps_t", "eps_g", "alignment_mean_deg"):
        assert ra[key] == rb[key], key
    plain = run_cli("mesh", case_file("plate_hole"), "-q", "--report", tmp_path / "c.json")
    assert plain.returncode == 0
    assert json.loads((tmp_path / "c.json").read_text())["quads"] != ra["quads"]


def test_a_vector_direction_on_the_command_line(tmp_path: Path) -> None:
    run = run_cli("mesh", case_file("square_aligned"), "-q", "--direction=-y, x", "--size", "0.1",
                  "--report", tmp_path / "r.json")
    assert run.returncode == 0, run.stderr
    assert json.loads((tmp_path / "r.json").read_text())["valid"] is True


@pytest.mark.parametrize("command", ["mesh", "fields"])
def test_a_size_that_fails_inside_the_domain_is_named_by_its_option(tmp_path: Path, command: str) -> None:
    out = ["-o", tmp_path / "m.vtu"] if command == "mesh" else ["--plot", tmp_path / "m.png"]
    run = run_cli(command, case_file("plate_hole"), "--size", "0.05 - x", *out)
    assert run.returncode == 2, run.stderr
    (line,) = run.stderr.strip().splitlines()
    assert line.startswith("squarepack: error: --size") and "0.05 - x" in line, line
    assert list(tmp_path.iterdir()) == []


def test_fields_shows_the_estimate_of_an_overriding_size() -> None:
    run = run_cli("fields", case_file("plate_hole"), "--size", "0.02")
    assert run.returncode == 0, run.stderr
    assert "size d in [0.02, 0.02]" in run.stdout


@pytest.mark.parametrize(
    "packing, story",
    [
        ({"iterations": 120, "converged": True, "stagnated": False}, "converged"),
        ({"iterations": 212, "converged": False, "stagnated": True}, "stagnated"),
        ({"iterations": 600, "converged": False, "stagnated": False}, "iteration cap reached"),
    ],
)
def test_the_table_tells_how_the_packing_stopped(packing: dict, story: str) -> None:
    table = cli.format_report("c", "all-quad", {}, [], {**packing, "final_cells": 10})
    (row,) = [line for line in table.splitlines() if line.strip().startswith("packing")]
    assert f"{packing['iterations']} iterations ({story}" in row
    others = {"converged", "stagnated", "iteration cap reached"} - {story}
    assert not any(o in row for o in others), row


def test_the_table_says_when_the_packing_was_refined_from_coarser_ones() -> None:
    refined = {"iterations": 27, "converged": True, "stagnated": False, "final_cells": 10}
    table = cli.format_report("c", "all-quad", {}, [], {**refined, "coarse_levels": 3})
    assert "27 iterations (converged), 10 face cells, refined from 3 coarser packings" in table
    table = cli.format_report("c", "all-quad", {}, [], {**refined, "coarse_levels": 0})
    assert "coarser" not in table


#: A report of a mesh without layers, as the core writes one (the keys the table shows).
PLAIN_REPORT = {
    "quads": 1200, "triangles": 0, "nodes": 1281, "valid": True, "eps_t": 0.0123, "eps_g": 0.0456,
    "scaled_jacobian_min": 0.61, "scaled_jacobian_mean": 0.95, "angle_deviation_mean_deg": 4.2,
    "angle_deviation_max_deg": 38.0, "alignment_mean_deg": 1.5, "alignment_p95_deg": 4.0,
    "size_ratio_median": 1.01, "size_ratio_p5": 0.85, "size_ratio_p95": 1.2, "size_ratio_in_range": 0.97,
}
#: One layered loop's entry of the report's "boundary_layers".
LAYER_REPORT = {
    "loop": "hole_1", "rows": 15, "first": 0.001, "growth": 1.2, "thickness": 0.0720, "columns": 160,
    "elements": 2430, "fan_elements": 30, "first_height_mean": 0.001004, "first_height_min": 0.000981,
    "first_height_max": 0.001042, "first_height_error_max": 0.042, "first_height_within_10pct": 0.982,
    "growth_mean": 1.2003, "growth_min": 1.18, "growth_max": 1.23, "wall_alignment_mean_deg": 0.35,
    "wall_alignment_max_deg": 2.1, "aspect_ratio_mean": 45.24, "aspect_ratio_max": 310.04,
}


def _rows(table: str) -> dict:
    """The table's rows by their label (stripped), each its value."""
    rows = {}
    for line in table.splitlines()[1:]:
        label, _, value = line.strip().partition("  ")
        rows[label.strip()] = value.strip()
    return rows


def test_the_table_of_a_report_without_layers_has_no_layer_rows() -> None:
    for report in (PLAIN_REPORT, {**PLAIN_REPORT, "aspect_ratio_mean": None, "aspect_ratio_max": None},
                   {**PLAIN_REPORT, "boundary_layers": []}):
        table = cli.format_report("c", "all-quad", report, [], None)
        assert cli.format_report("c", "all-quad", PLAIN_REPORT, [], None) == table
        assert "aspect" not in table and "layer" not in table and "first height" not in table
        assert _rows(table)["eps_t / eps_g"] == "0.0123 / 0.0456"


def test_the_table_shows_the_aspect_ratio_when_the_report_has_it() -> None:
    report = {**PLAIN_REPORT, "aspect_ratio_mean": 1.0834, "aspect_ratio_max": 2.5}
    table = cli.format_report("c", "all-quad", report, [], None)
    assert _rows(table)["aspect ratio mean / max"] == "1.08 / 2.50"
    lines = table.splitlines()
    # Among the general lines, after the angles; every value starts in the same column.
    at = [k for k, line in enumerate(lines) if "aspect ratio" in line]
    assert at == [[k for k, line in enumerate(lines) if "|angle - 90|" in line][0] + 1]
    _assert_one_value_column(lines)


def _assert_one_value_column(lines: list) -> None:
    """Every row's value starts in the column of the first row's (after the name line)."""
    column = lines[1].index("1200 quads")
    for line in lines[1:]:
        assert line[column - 2:column] == "  " and line[column] != " ", line


def test_the_table_has_two_rows_per_layered_loop() -> None:
    outer = {**LAYER_REPORT, "loop": "outer", "rows": 4, "first_height_error_max": None,
             "first_height_within_10pct": None}
    report = {**PLAIN_REPORT, "aspect_ratio_mean": 8.5, "aspect_ratio_max": 310.04,
              "boundary_layers": [LAYER_REPORT, outer]}
    table = cli.format_report("c", "all-quad", report, [], None)
    lines = table.splitlines()
    start = [k for k, line in enumerate(lines) if line.strip().startswith("boundary layers")]
    assert len(start) == 1 and "outside the layers" in lines[start[0]]
    hole, hole_first, out, out_first = lines[start[0] + 1:start[0] + 5]
    assert hole.strip().startswith("hole_1") and out.strip().startswith("outer")
    for part in ("15 rows (thickness 0.072)", "2430 quads (30 in fans)",
                 "growth 1.200 (target 1.2)", "wall alignment 0.35 deg", "aspect ratio 45.2 / 310.0"):
        assert part in hole, f"{part!r} not in {hole!r}"
    assert hole_first.strip().startswith("first height")
    for part in ("target 0.001", "mean 0.001004", "[0.000981, 0.001042]", "error max 4.2%", "98.2% within 10%"):
        assert part in hole_first, f"{part!r} not in {hole_first!r}"
    # A figure the core could not measure (no first-row quad away from the fans) is a dash.
    assert "4 rows" in out and "error max -, - within 10%" in out_first
    _assert_one_value_column(lines)
    # The layer rows sit under the general ones, before the packing and the seconds.
    table = cli.format_report("c", "all-quad", report, [("packing", 1.0)], {"iterations": 9, "converged": True})
    labels = [line.strip().split("  ")[0] for line in table.splitlines()[1:]]
    assert labels.index("boundary layers") > labels.index("share in [0.7, 1.4]")
    assert labels.index("boundary layers") < labels.index("packing") < labels.index("seconds")


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and terminals")
def test_after_ctrl_c_only_the_interruption_is_printed(tmp_path: Path) -> None:
    """With the progress bar on (stderr a terminal), SIGINT: exit 130 and "interrupted" is the
    last thing said, with no "done in" and no table before it."""
    case = tmp_path / "big.json"
    doc = json.loads(case_file("plate_hole").read_text())
    doc["size"] = 0.0025
    case.write_text(json.dumps(doc))
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    master, slave = pty.openpty()
    p = subprocess.Popen([sys.executable, "-m", "squarepack.cli", "mesh", str(case)],
                         stdout=subprocess.PIPE, stderr=slave, stdin=subprocess.DEVNULL, env=env)
    os.close(slave)
    chunks: list[bytes] = []

    def drain() -> None:  # the bar must never block on a full terminal buffer
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # EIO once the process has closed the terminal
                return
            if not chunk:
                return
            chunks.append(chunk)

    reader = threading.Thread(target=drain, daemon=True)
    reader.start()
    try:
        time.sleep(3.0)
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=HANG_GUARD_S)
    finally:
        if p.poll() is None:
            p.kill()
    reader.join(timeout=10)
    os.close(master)
    err = b"".join(chunks)
    if p.returncode == 0:
        pytest.skip("the run finished before the signal arrived")
    assert p.returncode == 130
    text = err.decode()
    assert "done in" not in text and "Traceback" not in text
    assert text.split("\r\x1b[K")[-1].strip() == "squarepack: interrupted", repr(text[-200:])
    assert out == b""
