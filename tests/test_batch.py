"""`squarepack batch`: many cases (or one over a table) in parallel, locally and on a local
Dask cluster, giving the same files as `squarepack mesh` one by one; and every bad command
line refused before any work."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import pytest

from conftest import case_file, run_cli

#: Three shipped cases of different shapes, each meshed in about a second.
CASES = ("square_aligned", "plate_hole", "annulus")
#: The summary's columns that do not depend on the machine (not seconds, not stage times).
STABLE = ("name", "elements", "quads", "triangles", "eps_t", "eps_g", "scaled_jacobian_min", "valid", "error")


def _clean(run) -> None:
    assert "Traceback" not in run.stderr, run.stderr
    assert "panicked" not in run.stderr, run.stderr


def _summary(outdir: Path) -> list[dict]:
    doc = json.loads((outdir / "summary.json").read_text())
    with open(outdir / "summary.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert [r["name"] for r in table] == [r["name"] for r in doc["runs"]]
    return doc["runs"]


def _stable(rows: list[dict]) -> list[tuple]:
    return [tuple(r[k] for k in STABLE) for r in rows]


@pytest.fixture(scope="module")
def singles(tmp_path_factory) -> dict:
    """Each of CASES meshed by `squarepack mesh` alone: its .msh bytes and its report."""
    out = tmp_path_factory.mktemp("single")
    done = {}
    for name in CASES:
        run = run_cli("mesh", case_file(name), "-o", out / f"{name}.msh", "--report", out / f"{name}.json", "-q")
        assert run.returncode == 0, run.stderr
        done[name] = {"msh": (out / f"{name}.msh").read_bytes(), "report": json.loads((out / f"{name}.json").read_text())}
    return done


@pytest.fixture(scope="module")
def pooled(tmp_path_factory) -> dict:
    """The three cases in one batch on two local processes."""
    out = tmp_path_factory.mktemp("pool") / "meshes"
    run = run_cli("batch", *(case_file(n) for n in CASES), "-o", out, "--jobs", "2")
    return {"run": run, "out": out}


def test_batch_summary_has_the_right_counts_and_valid_meshes(pooled: dict, singles: dict) -> None:
    run, out = pooled["run"], pooled["out"]
    assert run.returncode == 0, run.stderr
    _clean(run)
    rows = _summary(out)
    assert [r["name"] for r in rows] == list(CASES)
    for r in rows:
        report = singles[r["name"]]["report"]
        assert r["error"] is None
        assert r["valid"] is True
        assert (r["quads"], r["triangles"]) == (report["quads"], report["triangles"])
        assert r["elements"] == report["quads"] + report["triangles"] > 100
        assert (r["eps_t"], r["eps_g"], r["scaled_jacobian_min"]) == (
            report["eps_t"], report["eps_g"], report["scaled_jacobian_min"])
        assert r["files"] == [str(out / f"{r['name']}.msh")]
        # Every stage of the run is timed, and the stages make up its seconds.
        stages = [name for name, _ in r["timings"]]
        assert stages[0] == "read case" and "packing" in stages and "to Python" in stages
        assert stages[-2:] == [f"write {r['name']}.msh", "quality report"]
        assert sum(s for _, s in r["timings"]) == pytest.approx(r["seconds"])
    for name in CASES:
        assert name in run.stdout
    assert "3 runs, 0 failed" in run.stdout


def test_batch_files_are_the_bytes_of_single_runs(pooled: dict, singles: dict) -> None:
    for name in CASES:
        assert (pooled["out"] / f"{name}.msh").read_bytes() == singles[name]["msh"], name


def test_the_mesh_is_the_same_at_any_thread_count(tmp_path: Path, singles: dict) -> None:
    """The core's thread count (RAYON_NUM_THREADS, which batch sets to cores/jobs in each
    worker) changes nothing in the files."""
    for threads in ("1", "3"):
        path = tmp_path / f"t{threads}.msh"
        run = run_cli("mesh", case_file("plate_hole"), "-o", path, "-q", env={"RAYON_NUM_THREADS": threads})
        assert run.returncode == 0, run.stderr
        assert path.read_bytes() == singles["plate_hole"]["msh"], threads


def test_the_core_takes_its_thread_count_from_rayon_num_threads() -> None:
    """What batch's cores/N rests on: the core's pool has RAYON_NUM_THREADS threads (counted
    as the process's threads after a mesh; the rest of the process is the same at any count)."""
    import subprocess
    import sys

    script = ("import os, squarepack; squarepack.mesh(squarepack.load_case(%r)); "
              "print(len(os.listdir('/proc/self/task')))" % str(case_file("plate_hole")))
    counts = {}
    for threads in (1, 3):
        p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                           env={**os.environ, "RAYON_NUM_THREADS": str(threads)}, cwd="/")
        counts[threads] = int(p.stdout.strip())
    assert counts[3] - counts[1] == 2, counts


def test_a_broken_case_is_a_row_and_the_others_are_meshed(tmp_path: Path, singles: dict) -> None:
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "squarepack-case/1", "domain": ')
    out = tmp_path / "out"
    run = run_cli("batch", case_file("square_aligned"), broken, case_file("annulus"), "-o", out,
                  "--jobs", "2", "--format", "msh", "vtu")
    assert run.returncode == 1, run.stderr
    _clean(run)
    rows = _summary(out)
    assert [r["name"] for r in rows] == ["square_aligned", "broken", "annulus"]
    bad = rows[1]
    assert bad["valid"] is False and bad["elements"] is None
    assert "broken.json" in bad["error"] and "\n" not in bad["error"]
    assert not list(out.glob("broken.*"))
    for r in (rows[0], rows[2]):
        assert r["error"] is None and r["valid"] is True
        assert (out / f"{r['name']}.msh").read_bytes() == singles[r["name"]]["msh"]
        assert (out / f"{r['name']}.vtu").stat().st_size > 0
    assert "3 runs, 1 failed" in run.stdout


def test_one_case_over_a_table_of_options(tmp_path: Path) -> None:
    table = tmp_path / "params.csv"
    table.write_text("name,seed,smoothing,mesh\n"
                     ",1,0,\n"
                     "coarse_qd,2,5,quad-dominant\n"
                     ",,,all-quad\n")
    out = tmp_path / "out"
    run = run_cli("batch", case_file("plate_hole"), "--table", table, "-o", out, "--jobs", "2",
                  "--size", "0.08")
    assert run.returncode == 0, run.stderr
    _clean(run)
    rows = _summary(out)
    assert [r["name"] for r in rows] == ["plate_hole_row1", "coarse_qd", "plate_hole_row3"]
    assert rows[1]["options"] == {"seed": "2", "smoothing": "5", "mesh": "quad-dominant"}
    with open(out / "summary.csv", newline="") as f:
        assert list(csv.DictReader(f))[1]["seed"] == "2"
    assert all(r["valid"] for r in rows)
    # Each row is the mesh its options make alone.
    for r, options in zip(rows, (["--seed", "1", "--smoothing", "0"],
                                 ["--seed", "2", "--smoothing", "5", "--mesh", "quad-dominant"],
                                 ["--mesh", "all-quad"])):
        single = tmp_path / f"{r['name']}.msh"
        alone = run_cli("mesh", case_file("plate_hole"), "--size", "0.08", *options, "-o", single, "-q")
        assert alone.returncode == 0, alone.stderr
        assert (out / f"{r['name']}.msh").read_bytes() == single.read_bytes(), r["name"]
    assert rows[1]["triangles"] > 0 and rows[0]["triangles"] == 0


def test_batch_extrudes_as_mesh_does(tmp_path: Path) -> None:
    """--extrude and --layers apply to every run of a batch, as to `mesh`: the same hexahedra,
    byte for byte; a bad --layers in a table row is refused before any work."""
    import meshio

    table = tmp_path / "layers.csv"
    table.write_text("name,layers\ntwo,2\n")
    out = tmp_path / "out"
    run = run_cli("batch", case_file("plate_hole"), "--table", table, "-o", out, "--size", "0.08",
                  "--extrude", "0.1")
    assert run.returncode == 0, run.stderr
    (row,) = _summary(out)
    assert row["name"] == "two" and row["valid"]
    single = tmp_path / "two.msh"
    alone = run_cli("mesh", case_file("plate_hole"), "--size", "0.08", "--extrude", "0.1", "--layers", "2",
                    "-o", single, "-q")
    assert alone.returncode == 0, alone.stderr
    assert (out / "two.msh").read_bytes() == single.read_bytes()
    hexes = sum(len(c.data) for c in meshio.read(single).cells if c.type == "hexahedron")
    assert hexes == 2 * row["quads"] > 0

    table.write_text("name,layers\ntwo,2\nnone,0\n")
    bad = run_cli("batch", case_file("plate_hole"), "--table", table, "-o", tmp_path / "bad",
                  "--extrude", "0.1")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1, bad.stderr
    assert "--layers" in bad.stderr and not (tmp_path / "bad").exists()


def test_dask_local_cluster_gives_the_same_summary_and_bytes(tmp_path: Path, pooled: dict) -> None:
    from distributed import LocalCluster

    out = tmp_path / "dask"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        run = run_cli("batch", *(case_file(n) for n in CASES), "-o", out, "--dask", cluster.scheduler_address)
    assert run.returncode == 0, run.stderr
    _clean(run)
    assert _stable(_summary(out)) == _stable(_summary(pooled["out"]))
    for name in CASES:
        assert (out / f"{name}.msh").read_bytes() == (pooled["out"] / f"{name}.msh").read_bytes()


def test_mesh_report_times_every_stage(tmp_path: Path) -> None:
    """`mesh` says the time of every stage, startup to the quality report, and their total."""
    report = tmp_path / "r.json"
    run = run_cli("mesh", case_file("square_aligned"), "-o", tmp_path / "m.msh", "-o", tmp_path / "m.vtu",
                  "--report", report)
    assert run.returncode == 0, run.stderr
    line = next(ln for ln in run.stdout.splitlines() if ln.strip().startswith("seconds"))
    head, stages = line.split(":", 1)
    names = [s.strip().rsplit(" ", 1)[0] for s in stages.split(",")]
    assert names[:3] == ["startup", "checks", "read case"]
    assert {"fields", "packing", "smooth", "quality", "to Python"} <= set(names)
    writes = [f"write {tmp_path / 'm.msh'}", f"write {tmp_path / 'm.vtu'}", f"write {report}"]
    assert names[-4:] == [*writes, "quality report"]
    # The report file has the stages up to its own writing.
    assert [k for k, _ in json.loads(report.read_text())["command_seconds"]] == names[:-2]
    total = float(head.split("total")[1])
    shown = [float(s.strip().rsplit(" ", 1)[1]) for s in stages.split(",")]
    # Each figure is rounded to 0.01 s: the sum of the shown ones is within half of that each.
    assert total == pytest.approx(sum(shown), abs=0.005 * (len(shown) + 1))


def test_ctrl_c_stops_every_process_of_a_batch(tmp_path: Path) -> None:
    """SIGINT to the batch's process group (as a terminal sends it) while both processes mesh:
    exit 130, one line, no job started after it. (A bound, not a timing test.)"""
    import signal
    import subprocess
    import sys
    import time

    big = ["--size", "0.004"]  # each run lasts well past the signal
    argv = [sys.executable, "-m", "squarepack.cli", "batch", *(str(case_file(n)) for n in CASES),
            "-o", str(tmp_path / "out"), "--jobs", "2", *big]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                         text=True, env=env, start_new_session=True)
    try:
        time.sleep(8.0)  # the worker is spawned and both processes are in the core
        os.killpg(p.pid, signal.SIGINT)
        out, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert p.returncode == 130, err
    assert err.strip().splitlines() == ["squarepack: interrupted"]
    assert not (tmp_path / "out" / "summary.csv").exists()


# ---------------------------------------------------------------------------------------------
# Bad command lines: one line, exit 2, nothing written.


def _bad_lines(tmp: Path) -> list[tuple[str, list, str]]:
    plate, square = case_file("plate_hole"), case_file("square_aligned")
    (tmp / "a_file").write_text("x")
    (tmp / "other").mkdir(exist_ok=True)
    twin = tmp / "other" / "plate_hole.json"
    twin.write_text(plate.read_text())
    table = tmp / "t.csv"
    table.write_text("seed,colour\n1,red\n")
    bad_value = tmp / "v.csv"
    bad_value.write_text("seed\n3\n-1\n")
    both = tmp / "b.csv"
    both.write_text("seed\n1\n")
    empty = tmp / "e.csv"
    empty.write_text("seed\n")
    out = tmp / "out"
    return [
        ("missing case", ["batch", square, tmp / "nope.json", "-o", out], "nope.json: no such file"),
        ("outdir is a file", ["batch", square, "-o", tmp / "a_file"], "is a file"),
        ("outdir's folder missing", ["batch", square, "-o", tmp / "no" / "out"], "does not exist"),
        ("outdir not writable", ["batch", square, "-o", "/proc/self/out"], "permission denied"),
        ("jobs 0", ["batch", square, "-o", out, "--jobs", "0"], "--jobs must be ≥ 1"),
        ("jobs text", ["batch", square, "-o", out, "--jobs", "two"], "--jobs must be a whole number"),
        ("unknown column", ["batch", plate, "--table", table, "-o", out], "unknown column 'colour'"),
        ("bad cell", ["batch", plate, "--table", bad_value, "-o", out], "row 2: --seed must be ≥ 0"),
        ("column and option", ["batch", plate, "--table", both, "-o", out, "--seed", "4"], "also given"),
        ("empty table", ["batch", plate, "--table", empty, "-o", out], "at least one row"),
        ("table of two cases", ["batch", plate, square, "--table", both, "-o", out], "one case"),
        ("same names", ["batch", plate, twin, "-o", out], "would both write"),
        ("unknown format", ["batch", square, "-o", out, "--format", "xyz"], "no mesh format"),
        ("lossy format", ["batch", square, "-o", out, "--format", "stl"], "cannot write"),
        ("option without its format", ["batch", square, "-o", out, "--msh-binary", "--format", "vtu"],
         "--format"),
        ("jobs and dask", ["batch", square, "-o", out, "--jobs", "2", "--dask", "tcp://127.0.0.1:1"],
         "--jobs is for local processes"),
        ("no scheduler", ["batch", square, "-o", out, "--dask", "tcp://127.0.0.1:9"], "cannot connect"),
    ]


@pytest.mark.parametrize("index", range(17))
def test_bad_command_lines_exit_2_with_one_line(tmp_path: Path, index: int) -> None:
    cases = _bad_lines(tmp_path)
    assert len(cases) == 17
    what, argv, said = cases[index]
    before = sorted(p.name for p in tmp_path.rglob("*"))
    run = run_cli(*argv)
    assert run.returncode == 2, (what, run.stdout, run.stderr)
    lines = [ln for ln in run.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, (what, run.stderr)
    assert said in lines[0], (what, lines[0])
    assert run.stdout == ""
    assert sorted(p.name for p in tmp_path.rglob("*")) == before, what


def test_dask_missing_is_one_line(tmp_path: Path) -> None:
    """Without dask.distributed installed, --dask is refused in one line (exit 2)."""
    blocker = tmp_path / "blocker" / "distributed"
    blocker.mkdir(parents=True)
    (blocker / "__init__.py").write_text("raise ImportError('no module named distributed')\n")
    run = run_cli("batch", case_file("square_aligned"), "-o", tmp_path / "out", "--dask", "tcp://127.0.0.1:8786",
                  env={"PYTHONPATH": str(tmp_path / "blocker")})
    assert run.returncode == 2, run.stderr
    assert run.stderr.strip().splitlines() == [
        "squarepack: error: --dask needs dask.distributed, which is not installed (pip install 'squarepack[dask]')"
    ]
    assert not (tmp_path / "out").exists()
