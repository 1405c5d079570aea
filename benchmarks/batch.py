#!/usr/bin/env python3
"""The benchmark cases (cases/*.json) meshed to .msh files: one by one against `squarepack
batch` with one process, with --jobs 2, and on a local Dask cluster (2 worker processes of one
thread each), as commands, wall clock.

- one by one: `squarepack mesh CASE -o CASE.msh -q` for each case in turn (a process each, the
  core on every core): what a user without `batch` runs;
- batch --jobs 1: the cases in turn in one process (no start-up per case);
- batch --jobs 2: two worker processes, each core on cores/2 threads;
- batch --dask: the same cases on a LocalCluster started once beforehand, its workers having
  imported squarepack (its start-up is not timed; connecting and sending the jobs are).

With --study CASE the work is one case over a --table of seeds instead (each run seconds long
at a small --size, where the benchmark cases take a fraction of a second and a process's
start-up, 1-2 s of imports, weighs as much as the meshing).

The modes are run interleaved (mode order rotated each repeat) --repeats times; medians, and
the ratio of each median to one by one. Every mode's files are checked to be the same bytes as
one by one's. The machine may be shared: the load average before and after is printed.

    python benchmarks/batch.py                # every case, 3 repeats
    python benchmarks/batch.py --repeats 5 --cases plate_hole annulus
    python benchmarks/batch.py --study plate_hole --size 0.01 --runs 6   # runs of seconds each
"""

from __future__ import annotations

import argparse
import hashlib
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "squarepack.cli"]


def run(argv: list[str]) -> None:
    p = subprocess.run(argv, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({p.returncode}): {p.stderr.strip()}")


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def digests(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.glob("*.msh"))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cases", nargs="+", help="case names (default: every cases/*.json)")
    ap.add_argument("--study", metavar="CASE", help="instead: one case over a --table of seeds 0..RUNS-1")
    ap.add_argument("--size", help="with --study: the case's size (--size of the commands)")
    ap.add_argument("--runs", type=int, default=6, help="with --study: how many seeds (default 6)")
    ap.add_argument("--no-dask", action="store_true", help="leave the Dask mode out")
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="squarepack-batch-bench-"))
    if a.study:
        case = REPO / "cases" / f"{a.study}.json"
        table = tmp / "seeds.csv"
        table.write_text("name,seed\n" + "".join(f"s{k},{k}\n" for k in range(a.runs)))
        size = ["--size", a.size] if a.size else []
        singles = [(f"s{k}", [str(case), *size, "--seed", str(k)]) for k in range(a.runs)]
        batch_args = [str(case), "--table", str(table), *size]
        what = f"{a.study}{' at size ' + a.size if a.size else ''} over seeds 0-{a.runs - 1} ({a.runs} runs)"
    else:
        cases = [REPO / "cases" / f"{c}.json" for c in a.cases] if a.cases else sorted((REPO / "cases").glob("*.json"))
        singles = [(c.stem, [str(c)]) for c in cases]
        batch_args = [str(c) for c in cases]
        what = f"{len(cases)} cases"
    cluster = None
    modes: dict[str, object] = {
        "one by one": lambda out: [run([*CLI, "mesh", *argv, "-o", str(out / f"{name}.msh"), "-q"])
                                   for name, argv in singles],
        "batch --jobs 1": lambda out: run([*CLI, "batch", *batch_args, "-o", str(out), "-q", "--jobs", "1"]),
        "batch --jobs 2": lambda out: run([*CLI, "batch", *batch_args, "-o", str(out), "-q", "--jobs", "2"]),
    }
    if not a.no_dask:
        from distributed import Client, LocalCluster

        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
        address = cluster.scheduler_address
        # The cluster's start-up is not timed: its workers import squarepack now, once.
        with Client(address) as client:
            client.run(lambda: bool(__import__("squarepack.cli.jobs")))
        modes["batch --dask (2 workers)"] = lambda out: run(
            [*CLI, "batch", *batch_args, "-o", str(out), "-q", "--dask", address])
    load_before = os.getloadavg()
    times: dict[str, list[float]] = {m: [] for m in modes}
    reference: dict[str, str] = {}
    names = list(modes)
    try:
        for rep in range(a.repeats):
            order = names[rep % len(names):] + names[:rep % len(names)]
            for mode in order:
                out = tmp / f"{rep}-{names.index(mode)}"
                out.mkdir()
                t = time.perf_counter()
                modes[mode](out)  # type: ignore[operator]
                times[mode].append(time.perf_counter() - t)
                got = digests(out)
                if mode == "one by one" and not reference:
                    reference = got
                if reference and got != reference:
                    raise SystemExit(f"{mode}: the files differ from one by one's")
                shutil.rmtree(out)
                print(f"  repeat {rep + 1}: {mode}: {times[mode][-1]:.2f} s", file=sys.stderr)
    finally:
        if cluster is not None:
            cluster.close()
        shutil.rmtree(tmp, ignore_errors=True)
    load_after = os.getloadavg()
    base = statistics.median(times["one by one"])
    commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    print(f"command: python benchmarks/batch.py {' '.join(sys.argv[1:])}")
    print(f"machine: {cpu_model()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}; commit {commit}; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    print(f"load average before {load_before[0]:.2f} / {load_before[1]:.2f} / {load_before[2]:.2f}, "
          f"after {load_after[0]:.2f} / {load_after[1]:.2f} / {load_after[2]:.2f}")
    print(f"{what}; every mode's .msh files the same bytes as one by one's: yes")
    print()
    one = statistics.median(times["batch --jobs 1"])
    print("| mode | median s | runs (s) | speed-up over one by one | over batch --jobs 1 |")
    print("|---|---:|---|---:|---:|")
    for mode in names:
        med = statistics.median(times[mode])
        runs = ", ".join(f"{t:.1f}" for t in times[mode])
        print(f"| {mode} | {med:.2f} | {runs} | {base / med:.2f}× | {one / med:.2f}× |")


if __name__ == "__main__":
    main()
