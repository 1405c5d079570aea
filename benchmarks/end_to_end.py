#!/usr/bin/env python3
"""Case to .msh on disk, squarepack's command against Gmsh's generate + write, by element count.

Two shapes: the unit square with a 15° direction field, and the plate with a hole
(`cases/plate_hole.json`, its direction from the boundary), each at a uniform size chosen for
about N all-quad elements. For every shape and N the two tools run alternately, each run in a
fresh process:
- squarepack: the whole command `squarepack mesh CASE -o OUT.msh` (interpreter start-up, reading,
  meshing, the quality report, writing), wall clock; its stage seconds are parsed from its output;
- Gmsh: algorithm 8 + blossom full-quad (`gmsh8` in gmsh_cases.py), geometry + generate(2) +
  gmsh.write(OUT.msh) timed inside its process (its start-up is not counted: the comparison
  favours Gmsh), on one thread as in the other benchmarks.
Peak memory is each process's own (wait4). Medians of --repeats.

    python benchmarks/end_to_end.py                                   # N = 1e3 ... 1e6, both shapes
    python benchmarks/end_to_end.py --elements 2e5 --shapes plate_hole
    python benchmarks/end_to_end.py --plot end_to_end.png             # the log-log plot
    python benchmarks/end_to_end.py --elements 1e7 --no-gmsh --repeats 1 --json big.json
    python benchmarks/end_to_end.py --from-json run.json big.json --plot end_to_end.png   # tables and plot of saved runs
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import gmsh_cases as G  # noqa: E402

PLATE_AREA = 2.0 - math.pi * 0.25**2


def case_doc(shape: str, elements: float) -> dict:
    """The shape's case at the uniform size that gives about `elements` quads."""
    if shape == "square15":
        return {
            "format": "squarepack-case/1",
            "name": f"square15_{elements:.0e}",
            "domain": {"outer": {"polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]}},
            "size": round(math.sqrt(1.0 / elements), 7),
            "direction": {"angle": 15},
        }
    if shape == "plate_hole":
        doc = G.load_doc(os.path.join(G.default_case_dir(), "plate_hole.json"))
        doc["name"] = f"plate_hole_{elements:.0e}"
        doc["size"] = round(math.sqrt(PLATE_AREA / elements), 7)
        return doc
    raise SystemExit(f"unknown shape {shape}")


def wait_child(cmd: list[str], timeout: float, env=None) -> tuple[str, float, int]:
    """Run cmd; returns (stdout, wall seconds, peak RSS in KiB of that process alone)."""
    t = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    killer = threading.Timer(timeout, p.kill)
    killer.start()
    # communicate() reaps the child, which would lose its rusage: read, then wait4 ourselves.
    assert p.stdout is not None
    out_chunks = list(p.stdout)
    _, status, usage = os.wait4(p.pid, 0)
    killer.cancel()
    p.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - t
    out = "".join(out_chunks)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}): {out[-800:]}")
    return out, wall, usage.ru_maxrss


def squarepack_env() -> dict:
    """The environment squarepack runs in: ours, but Python caching its bytecode, as an
    installed package's (pip compiles it at install). With PYTHONDONTWRITEBYTECODE set (CI and
    some sandboxes set it) an editable install compiles every module at every start, about
    0.2 s of this machine's 0.35 s start-up."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def squarepack_exe() -> str:
    """The installed command."""
    return shutil.which("squarepack") or "squarepack"


def run_squarepack(case: str, out: str, timeout: float) -> dict:
    text, wall, peak = wait_child([squarepack_exe(), "mesh", case, "-o", out, "--max-elements", "3e7"], timeout,
                                  env=squarepack_env())
    m = re.search(r"elements\s+(\d+) quads, (\d+) triangles", text)
    # "seconds  total T: startup 0.59, ..., write OUT.msh 0.41, quality report 0.00"
    listed = re.search(r"seconds\s+total [0-9.]+: (.*)", text).group(1).split(", ")
    stages = {k.split(" ")[0] if k.startswith("write ") else k: float(v)
              for k, v in (item.rsplit(" ", 1) for item in listed)}
    it = re.search(r"packing\s+(\d+) iterations \(([^)]*)\)", text)
    return {"seconds": wall, "elements": int(m.group(1)) + int(m.group(2)), "peak_kb": peak,
            "valid": re.search(r"valid\s+(\w+)", text).group(1) == "True", "stages": stages,
            "iterations": int(it.group(1)), "stop": it.group(2),
            "sj_min": float(re.search(r"scaled Jacobian min / mean\s+([0-9.]+)", text).group(1))}


def gmsh_worker(case: str, out: str) -> None:
    """In a fresh process: Gmsh's geometry + generate + write, timed; prints one JSON line."""
    gmsh = G.gmsh_session(threads=1)
    G.gmsh_mesh(gmsh, G.WARM_UP, "gmsh8", threads=1)  # first-use costs outside the timing
    doc = G.load_doc(case)
    t0 = time.perf_counter()
    G.gmsh_generate(gmsh, doc, "gmsh8", threads=1)
    t1 = time.perf_counter()
    gmsh.write(out)
    t2 = time.perf_counter()
    types, tags, _ = gmsh.model.mesh.getElements(2)
    print(json.dumps({"seconds": t2 - t0, "generate": t1 - t0, "write": t2 - t1,
                      "elements": int(sum(len(t) for t in tags))}))


def run_gmsh(case: str, out: str, timeout: float) -> dict:
    text, wall, peak = wait_child([sys.executable, os.path.abspath(__file__), "--gmsh-worker", case, out], timeout)
    r = json.loads(text.strip().splitlines()[-1])
    r.update(process_seconds=wall, peak_kb=peak)
    return r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--elements", default="1e3,1e4,1e5,2e5,1e6", help="comma-separated element counts")
    ap.add_argument("--shapes", default="square15,plate_hole", help="square15, plate_hole")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-gmsh", action="store_true", help="squarepack only")
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--json", metavar="FILE", help="write every run as JSON")
    ap.add_argument("--plot", metavar="PNG", help="draw seconds against elements, log-log")
    ap.add_argument("--from-json", nargs="+", metavar="FILE",
                    help="no runs: the table and plot of runs saved by --json (later files add rows)")
    ap.add_argument("--gmsh-worker", nargs=2, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.gmsh_worker:
        gmsh_worker(*a.gmsh_worker)
        return
    counts = [float(x) for x in a.elements.split(",")]
    shapes = a.shapes.split(",")
    tools = ["squarepack"] + ([] if a.no_gmsh else ["gmsh"])
    runs: dict[tuple, list[dict]] = {}
    if a.from_json:
        for path in a.from_json:
            with open(path) as f:
                for entry in json.load(f):
                    runs[(entry["shape"], entry["target"], entry["tool"])] = entry["runs"]
        shapes = list(dict.fromkeys(s for s, _, _ in runs))
        counts = sorted({n for _, n, _ in runs})
        report(runs, shapes, counts, a.plot)
        return
    print(G.machine_description())
    # One start before the timed ones, so the bytecode is cached for all of them.
    subprocess.run([squarepack_exe(), "--version"], env=squarepack_env(),
                   stdout=subprocess.DEVNULL, check=True)
    with tempfile.TemporaryDirectory() as tmp:
        for shape in shapes:
            for n in counts:
                case = os.path.join(tmp, f"{shape}_{n:.0e}.json")
                with open(case, "w") as f:
                    json.dump(case_doc(shape, n), f)
                for rep in range(a.repeats):
                    # Alternate, the order rotated each repeat.
                    for tool in tools if rep % 2 == 0 else tools[::-1]:
                        out = os.path.join(tmp, f"{tool}.msh")
                        r = (run_squarepack if tool == "squarepack" else run_gmsh)(case, out, a.timeout)
                        r["file_mb"] = os.path.getsize(out) / 1e6
                        os.remove(out)
                        runs.setdefault((shape, n, tool), []).append(r)
                        print(f"  {shape} N={n:.0e} {tool}: {r['seconds']:.2f} s, {r['elements']} elements",
                              flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump([{"shape": s, "target": n, "tool": t, "runs": v} for (s, n, t), v in runs.items()], f, indent=1)
    report(runs, shapes, counts, a.plot)


def report(runs: dict[tuple, list[dict]], shapes: list[str], counts: list[float], plot: str | None) -> None:
    """The Markdown table of the runs (medians), and the log-log plot if `plot` names a file."""
    print("\n| shape | target | squarepack elements | squarepack s (min–max) | Gmsh elements | Gmsh s (min–max) "
          "| squarepack / Gmsh | packing (iterations, stop) | smooth | quality | write | valid, SJ min | peak MB squarepack / Gmsh "
          "| squarepack bytes per element |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|")
    rows = []
    for shape in shapes:
        for n in counts:
            if (shape, n, "squarepack") not in runs:
                continue
            sp = runs[(shape, n, "squarepack")]
            gm = runs.get((shape, n, "gmsh"))
            ss = sorted(r["seconds"] for r in sp)
            st = {k: G.median([r["stages"].get(k, 0.0) for r in sp]) for k in ("packing", "smooth", "quality")}
            wr = G.median([r["stages"].get("write", 0.0) for r in sp])
            last = sp[-1]
            row = {"shape": shape, "target": n, "squarepack": G.median(ss), "elements": last["elements"]}
            gcols = "— | — | —"
            if gm:
                gs = sorted(r["seconds"] for r in gm)
                row["gmsh"], row["gmsh_elements"] = G.median(gs), gm[-1]["elements"]
                gcols = (f"{gm[-1]['elements']} | {G.median(gs):.2f} ({gs[0]:.2f}–{gs[-1]:.2f}) | "
                         f"{G.median(ss) / G.median(gs):.2f}")
            peak = f"{G.median([r['peak_kb'] for r in sp]) / 1024:.0f}"
            if gm:
                peak += f" / {G.median([r['peak_kb'] for r in gm]) / 1024:.0f}"
            print(f"| {shape} | {n:.0e} | {last['elements']} | {G.median(ss):.2f} ({ss[0]:.2f}–{ss[-1]:.2f}) | {gcols} "
                  f"| {st['packing']:.2f} ({last['iterations']}, {last['stop']}) | {st['smooth']:.2f} | {st['quality']:.2f} "
                  f"| {wr:.2f} | {'yes' if all(r['valid'] for r in sp) else 'NO'}, {last['sj_min']:.2f} | {peak} "
                  f"| {G.median([r['peak_kb'] for r in sp]) * 1024 / last['elements']:.0f} |")
            rows.append(row)
    if plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6.4, 4.6))
        for shape, style in zip(shapes, ("-", "--")):
            rs = [r for r in rows if r["shape"] == shape]
            ax.loglog([r["elements"] for r in rs], [r["squarepack"] for r in rs], "o" + style, color="C0",
                      label=f"squarepack, {shape}")
            gs = [r for r in rs if "gmsh" in r]
            if gs:
                ax.loglog([r["gmsh_elements"] for r in gs], [r["gmsh"] for r in gs], "s" + style, color="C1",
                          label=f"Gmsh 8 + blossom, {shape}")
        ax.set_xlabel("elements")
        ax.set_ylabel("seconds, case → .msh on disk")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(plot, dpi=120)
        print(f"\nwrote {plot}")


if __name__ == "__main__":
    main()
