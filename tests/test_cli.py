"""The `squarepack` command, run as a subprocess: mesh, fields, check, options and exit codes."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import meshio
import numpy as np
import pytest

import squarepack
from conftest import case_file, case_paths, check_mesh, reference_for, run_cli

#: The report keys issue 5 names.
REPORT_KEYS = {
    "eps_t",
    "eps_g",
    "scaled_jacobian_min",
    "scaled_jacobian_mean",
    "alignment_mean_deg",
    "size_ratio_median",
    "valid",
}

def _is_png(path: Path) -> bool:
    return path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _clean(run) -> None:
    assert "Traceback" not in run.stderr, run.stderr
    assert "panicked" not in run.stderr, run.stderr


@pytest.fixture(scope="module")
def meshed(tmp_path_factory) -> dict:
    """One `squarepack mesh` run on plate_hole with every output option."""
    out = tmp_path_factory.mktemp("cli")
    case = case_file("plate_hole")
    args = ["mesh", case, "-o", out / "out.msh", "-o", out / "out.vtu", "--report", out / "r.json", "--seed", "0",
            "--plot", out / "p.png", "--stages", out / "s.png"]
    run = run_cli(*args, cwd=out)
    return {"run": run, "dir": out, "case": case}


def test_mesh_succeeds_and_prints_the_table(meshed: dict) -> None:
    run = meshed["run"]
    assert run.returncode == 0, run.stderr
    _clean(run)
    assert "plate_hole (all-quad)" in run.stdout
    for label in ("elements", "valid", "eps_t / eps_g", "scaled Jacobian", "alignment", "size ratio"):
        assert label in run.stdout
    assert "wrote " in run.stdout


def test_table_shows_the_alignment_bands(meshed: dict) -> None:
    """One row per distance band, with the figures and edge counts of the JSON report."""
    out = meshed["run"].stdout
    r = json.loads((meshed["dir"] / "r.json").read_text())
    for label, band in zip(("[0, 1) d", "[1, 3) d", ">= 3 d"), r["alignment_bands"]):
        (row,) = [line for line in out.splitlines() if label in line]
        assert f"{band['mean_deg']:.2f} / {band['p95_deg']:.2f} deg ({band['edges']} edges)" in row
    assert sum(b["edges"] for b in r["alignment_bands"]) == r["edges"]


def test_mesh_report_json_has_the_issue_5_keys(meshed: dict) -> None:
    r = json.loads((meshed["dir"] / "r.json").read_text())
    assert REPORT_KEYS <= set(r), REPORT_KEYS - set(r)
    assert r["valid"] is True and r["problems"] == []
    assert r["case"] == "plate_hole" and r["mesh"] == "all-quad"
    assert r["triangles"] == 0 and r["quads"] > 0
    for k in REPORT_KEYS - {"valid"}:
        assert isinstance(r[k], float) and np.isfinite(r[k]), k
    assert 0 < r["scaled_jacobian_min"] <= r["scaled_jacobian_mean"] <= 1
    assert 0 <= r["alignment_mean_deg"] <= 45
    assert r["packing"]["iterations"] > 0


@pytest.mark.parametrize("name", ["out.msh", "out.vtu"])
def test_mesh_files_read_back_valid_with_named_groups(meshed: dict, name: str) -> None:
    m = meshio.read(meshed["dir"] / name)
    r = json.loads((meshed["dir"] / "r.json").read_text())
    quads = np.concatenate([c.data for c in m.cells if c.type == "quad"])
    assert len(m.points) == r["nodes"] and len(quads) == r["quads"]
    check_mesh(m.points, quads, geometry=reference_for(meshed["case"]), all_quad=True)
    if name.endswith(".msh"):
        assert {"outer", "hole_1", "domain"} <= set(m.field_data)


def test_mesh_pictures_are_written(meshed: dict) -> None:
    assert _is_png(meshed["dir"] / "p.png")
    assert _is_png(meshed["dir"] / "s.png")


def test_check_reproduces_the_report_of_a_written_mesh(meshed: dict, tmp_path: Path) -> None:
    run = run_cli("check", meshed["case"], meshed["dir"] / "out.msh", "--report", tmp_path / "c.json")
    assert run.returncode == 0, run.stderr
    _clean(run)
    assert "plate_hole (mesh file)" in run.stdout
    c = json.loads((tmp_path / "c.json").read_text())
    r = json.loads((meshed["dir"] / "r.json").read_text())
    assert REPORT_KEYS <= set(c)
    assert c["valid"] is True
    for k in ("nodes", "quads", "triangles", "holes"):
        assert c[k] == r[k], k
    for k in REPORT_KEYS - {"valid"}:
        assert c[k] == pytest.approx(r[k], rel=1e-6, abs=1e-9), k


def test_check_flags_a_broken_mesh(meshed: dict, tmp_path: Path) -> None:
    """Someone else's mesh with one element turned clockwise: the report says invalid."""
    m = meshio.read(meshed["dir"] / "out.vtu")
    quads = np.concatenate([c.data for c in m.cells if c.type == "quad"]).copy()
    quads[0] = quads[0][::-1]
    path = tmp_path / "broken.vtu"
    meshio.write(path, meshio.Mesh(m.points, [("quad", quads)]))
    run = run_cli("check", meshed["case"], path, "--report", tmp_path / "c.json")
    _clean(run)
    c = json.loads((tmp_path / "c.json").read_text())
    assert c["valid"] is False
    assert c["inverted"] >= 1 or c["nonconforming_edges"] >= 1
    assert c["problems"]


def test_fields_prints_the_estimate(tmp_path: Path) -> None:
    case = case_file("annulus")
    args = ["fields", case, "--plot", tmp_path / "f.png"]
    run = run_cli(*args)
    assert run.returncode == 0, run.stderr
    _clean(run)
    est = squarepack.prepare(squarepack.load_case(case)).estimated_elements
    assert "estimated elements (all-quad)" in run.stdout
    assert f"{est:,.0f}" in run.stdout
    assert "annulus: area 2.63894" in run.stdout
    assert _is_png(tmp_path / "f.png")


def test_fields_plot_on_every_case(tmp_path: Path) -> None:
    for case in case_paths():
        run = run_cli("fields", case, "--plot", tmp_path / f"{case.stem}.png")
        assert run.returncode == 0, run.stderr
        assert _is_png(tmp_path / f"{case.stem}.png")


def test_quad_dominant_option_and_quiet(tmp_path: Path) -> None:
    run = run_cli("mesh", case_file("square_aligned"), "--mesh", "quad-dominant", "-q",
                  "--report", tmp_path / "r.json", "-o", tmp_path / "m.vtu")
    assert run.returncode == 0, run.stderr
    assert run.stdout == "" and run.stderr == ""
    r = json.loads((tmp_path / "r.json").read_text())
    assert r["mesh"] == "quad-dominant" and r["valid"] is True
    m = meshio.read(tmp_path / "m.vtu")
    assert len(m.points) == r["nodes"]


def test_msh_version_22_and_seed_give_reproducible_files(tmp_path: Path) -> None:
    case = case_file("plate_hole")
    for k in (1, 2, 3):
        run = run_cli("mesh", case, "-q", "--seed", "11", "--msh-version", "2.2", "-o", tmp_path / f"m{k}.msh")
        assert run.returncode == 0, run.stderr
    a, b, c = ((tmp_path / f"m{k}.msh").read_bytes() for k in (1, 2, 3))
    assert a.startswith(b"$MeshFormat\n2.2")
    assert a == b == c, "the same seed wrote different files"


def test_merge_greedy_and_smoothing_options(tmp_path: Path) -> None:
    run = run_cli("mesh", case_file("plate_hole"), "-q", "--merge", "greedy", "--smoothing", "3",
                  "--report", tmp_path / "r.json", "-o", tmp_path / "m.vtu")
    assert run.returncode == 0, run.stderr
    r = json.loads((tmp_path / "r.json").read_text())
    assert r["valid"] is True
    m = meshio.read(tmp_path / "m.vtu")
    check_mesh(m.points, m.cells[0].data, geometry=reference_for(case_file("plate_hole")))


def test_max_iterations_cap_is_reported(tmp_path: Path) -> None:
    run = run_cli("mesh", case_file("plate_hole"), "--max-iterations", "5", "--report", tmp_path / "r.json")
    _clean(run)
    assert run.returncode in (0, 1), run.stderr
    if run.returncode == 0:
        r = json.loads((tmp_path / "r.json").read_text())
        assert r["packing"]["converged"] is False
        assert "iteration cap reached" in run.stdout
    else:
        assert len(run.stderr.strip().splitlines()) == 1


def test_version_and_usage_exit_codes() -> None:
    run = run_cli("--version")
    assert run.returncode == 0 and run.stdout.strip() == f"squarepack {squarepack.__version__}"
    run = run_cli()
    assert run.returncode == 2 and "usage" in run.stdout
    run = run_cli("mesh")  # missing CASE: argparse
    assert run.returncode == 2 and "usage" in run.stderr
    run = run_cli("mesh", case_file("plate_hole"), "--mesh", "hex")
    assert run.returncode == 2 and "invalid choice" in run.stderr


def test_console_script_is_installed() -> None:
    exe = shutil.which("squarepack") or str(Path(sys.executable).parent / "squarepack")
    assert Path(exe).exists(), "the squarepack script is not installed (pip install . puts it beside python)"
    p = subprocess.run([exe, "--version"], capture_output=True, text=True, stdin=subprocess.DEVNULL)
    assert p.returncode == 0 and p.stdout.startswith("squarepack ")


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_stops_the_cli_cleanly(tmp_path: Path) -> None:
    """SIGINT during packing: exit 130, one line, no traceback. (A bound, not a timing test.)"""
    case = tmp_path / "big.json"
    doc = json.loads(case_file("plate_hole").read_text())
    # ~250k elements: the run lasts well past the signal (at 0.004 it had become fast enough,
    # about 3 s, for the signal to land as the process exited).
    doc["size"] = 0.0025
    case.write_text(json.dumps(doc))
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    p = subprocess.Popen(
        [sys.executable, "-m", "squarepack.cli", "mesh", str(case), "-q"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL,
        text=True,
        env=env,
    )
    try:
        # Wait until the core is working (the interpreter and module are loaded).
        import time

        time.sleep(3.0)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode != 0, "the run finished before the signal arrived: mesh a finer case"
    assert p.returncode == 130, err
    assert "Traceback" not in err and "panicked" not in err
    assert err.strip().splitlines() == ["squarepack: interrupted"]


def test_example_script_runs(tmp_path: Path) -> None:
    script = Path(__file__).parents[1] / "examples" / "mesh_in_python.py"
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    p = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True, text=True,
                       env=env, stdin=subprocess.DEVNULL, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "valid True" in p.stdout
    for name in ("plate_hole.vtu", "plate_hole.msh", "turning.msh"):
        assert (tmp_path / name).is_file()
    m = meshio.read(tmp_path / "turning.msh")
    check_mesh(m.points, np.concatenate([c.data for c in m.cells if c.type == "quad"]), holes=1, all_quad=True)
