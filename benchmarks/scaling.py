#!/usr/bin/env python3
"""Speed and memory on the unit square (uniform size d, direction 0°), squarepack vs Gmsh.

For every d, squarepack (all-quad) and Gmsh (algorithm 8 + blossom full-quad, single-threaded)
run alternately (optionally also squarepack on one thread, `squarepack-1t`), each run in a fresh subprocess so that its peak memory (ru_maxrss) is its own;
--repeats runs each, medians reported. squarepack's seconds are the whole `mesh()` call (its
stages: fields, packing, triangulate, merge, split, quality = its report); Gmsh's are geometry +
generate(2) + reading the mesh back. Memory is the process's peak RSS, and per element the
peak above the RSS the process had just before meshing (interpreter and libraries excluded).

    python benchmarks/scaling.py                  # d = 0.02 ... 0.002
    python benchmarks/scaling.py --full           # also d = 0.001 (about 10^6 all-quad elements)
    python benchmarks/scaling.py --only 0.002     # one squarepack run in this process (profiling)
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import gmsh_cases as G  # noqa: E402

SIZES = [0.02, 0.01, 0.005, 0.002]
LARGEST = [0.001]
STAGES = ["fields", "packing", "triangulate", "merge", "split", "smooth", "quality"]


def unit_square_doc(d: float) -> dict:
    return {
        "format": "squarepack-case/1",
        "name": f"unit_square_d{d:g}",
        "domain": {"outer": {"polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]}},
        "size": d,
        "direction": {"angle": 0},
    }


def _rss_kb() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def worker(tool: str, d: float) -> dict:
    """One run in this process; returns a JSON-able dict."""
    doc = unit_square_doc(d)
    if tool in ("squarepack", "squarepack-1t"):
        import squarepack

        case = squarepack.Case._from_core(squarepack._core.CoreCase.from_json(json.dumps(doc), doc["name"]))
        base = _rss_kb()
        t = time.perf_counter()
        r = squarepack.mesh(case, check=False)
        secs = time.perf_counter() - t
        out = {"elements": int(len(r.quads) + len(r.triangles)), "quads": int(len(r.quads)),
               "triangles": int(len(r.triangles)), "nodes": int(len(r.points)), "valid": r.report["valid"],
               "stages": dict(r.timings), "iterations": r.packing.get("iterations"),
               "converged": r.packing.get("converged"),
               "quality": {k: r.report.get(k) for k in ("eps_t", "eps_g", "scaled_jacobian_min")}}
    elif tool == "gmsh8":
        gmsh = G.gmsh_session(threads=1)
        base = _rss_kb()
        m = G.gmsh_mesh(gmsh, doc, "gmsh8", threads=1)
        secs = m["seconds"]
        out = {"elements": int(len(m["quads"]) + len(m["triangles"])), "quads": int(len(m["quads"])),
               "triangles": int(len(m["triangles"])), "nodes": int(len(m["points"])), "stages": {}}
    else:
        raise SystemExit(f"unknown tool {tool}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    out.update(tool=tool, d=d, seconds=secs, peak_kb=int(peak), base_kb=int(base))
    return out


def run_sub(tool: str, d: float, timeout: float) -> dict:
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", tool, repr(d)]
    env = dict(os.environ)
    if tool == "squarepack-1t":  # squarepack's rayon pool on one thread, like Gmsh here
        env["RAYON_NUM_THREADS"] = "1"
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    if p.returncode != 0:
        raise RuntimeError(f"{tool} d={d} failed ({p.returncode}): {p.stderr.strip()[-500:]}")
    out = json.loads(p.stdout.strip().splitlines()[-1])
    out["process_seconds"] = time.perf_counter() - t
    return out


def summarise(runs: list[dict]) -> dict:
    r0 = runs[-1]
    secs = [r["seconds"] for r in runs]
    s = {k: r0[k] for k in ("tool", "d", "elements", "quads", "triangles", "nodes")}
    s["valid"] = r0.get("valid", True)
    s["seconds"] = G.median(secs)
    s["seconds_min"], s["seconds_max"] = min(secs), max(secs)
    s["repeats"] = len(runs)
    s["elements_per_s"] = s["elements"] / s["seconds"]
    s["us_per_element"] = 1e6 * s["seconds"] / s["elements"]
    s["peak_mb"] = G.median([r["peak_kb"] for r in runs]) / 1024
    s["bytes_per_element"] = G.median([(r["peak_kb"] - r["base_kb"]) * 1024 / r["elements"] for r in runs])
    s["stages"] = {k: G.median([r["stages"].get(k, 0.0) for r in runs]) for k in STAGES} if r0["stages"] else {}
    s["iterations"] = r0.get("iterations")
    s["converged"] = r0.get("converged")
    s["quality"] = r0.get("quality")
    return s


def print_tables(rows: list[dict]) -> None:
    print("\n| tool | d | elements | s (median) | min–max | elements/s | µs/element | peak MB | bytes/element above baseline |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for s in rows:
        print(f"| {s['tool']} | {s['d']:g} | {s['elements']} | {s['seconds']:.3f} | {s['seconds_min']:.2f}–{s['seconds_max']:.2f}"
              f" | {s['elements_per_s']:.3g} | {s['us_per_element']:.2f} | {s['peak_mb']:.0f} | {s['bytes_per_element']:.0f} |")
    sp = [s for s in rows if s["tool"].startswith("squarepack")]
    if sp:
        print("\nsquarepack, seconds per stage (medians), and the mesh it made:\n")
        print("| tool | d | elements | iterations (converged) | " + " | ".join(STAGES) + " | eps_t | eps_g | SJ min | valid |")
        print("|---|---:|---:|---:|" + "---:|" * len(STAGES) + "---:|---:|---:|---|")
        for s in sp:
            q = s.get("quality") or {}
            print(f"| {s['tool']} | {s['d']:g} | {s['elements']} | {s['iterations']} ({'yes' if s['converged'] else 'no'}) | "
                  + " | ".join(f"{s['stages'][k]:.3f}" for k in STAGES)
                  + f" | {q.get('eps_t', 0):.4f} | {q.get('eps_g', 0):.4f} | {q.get('scaled_jacobian_min') or 0:.2f} | {'yes' if s['valid'] else 'NO'} |")
    by_d = {}
    for s in rows:
        by_d.setdefault(s["d"], {})[s["tool"]] = s
    pairs = [(d, t) for d, t in sorted(by_d.items(), reverse=True) if "gmsh8" in t and len(t) > 1]
    if pairs:
        print("\n| d | tool | s | Gmsh 8 s | tool / Gmsh (target <= 0.10 at 10^6) |")
        print("|---:|---|---:|---:|---:|")
        for d, t in pairs:
            for tool in ("squarepack", "squarepack-1t"):
                if tool in t:
                    print(f"| {d:g} | {tool} | {t[tool]['seconds']:.3f} | {t['gmsh8']['seconds']:.3f} | {t[tool]['seconds'] / t['gmsh8']['seconds']:.2f} |")


def plot(rows: list[dict], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for tool, style, label in (("squarepack", "o-", "squarepack (all-quad, all cores)"),
                               ("squarepack-1t", "^-", "squarepack (all-quad, 1 thread)"), ("gmsh8", "s--", "Gmsh 8 + blossom full-quad, 1 thread")):
        pts = sorted((s["elements"], s["seconds"], s["seconds_min"], s["seconds_max"]) for s in rows if s["tool"] == tool)
        if not pts:
            continue
        e, t, lo, hi = map(np.array, zip(*pts))
        ax.errorbar(e, t, yerr=[t - lo, hi - t], fmt=style, capsize=3, label=label)
    g = sorted((s["elements"], s["seconds"]) for s in rows if s["tool"] == "gmsh8")
    if g:
        e = np.array([x[0] for x in g], float)
        ax.plot(e, np.array([x[1] for x in g]) / 10, ":", color="grey", label="1/10 of Gmsh (issue 6 target)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("elements")
    ax.set_ylabel("seconds (median)")
    ax.set_title("unit square, uniform size")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"\nplot: {path}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", help="comma-separated d values (default 0.02,0.01,0.005,0.002)")
    p.add_argument("--full", action="store_true", help="also d = 0.001 (about 10^6 elements; slow)")
    p.add_argument("--repeats", type=int, default=3, help="runs per tool and size (default 3)")
    p.add_argument("--tools", default="squarepack,gmsh8", help="comma-separated: squarepack, squarepack-1t (RAYON_NUM_THREADS=1), gmsh8 (default squarepack,gmsh8)")
    p.add_argument("--plot", default="scaling.png", metavar="PNG", help="log-log plot (default scaling.png; '' for none)")
    p.add_argument("--json", metavar="FILE", help="write every run as JSON")
    p.add_argument("--timeout", type=float, default=1800, help="seconds per run before giving up (default 1800)")
    p.add_argument("--only", type=float, metavar="D", help="one squarepack run at D in this process (for a profiler)")
    p.add_argument("--worker", nargs=2, metavar=("TOOL", "D"), help=argparse.SUPPRESS)
    args = p.parse_args(argv)

    if args.worker:
        print(json.dumps(worker(args.worker[0], float(args.worker[1]))))
        return 0
    if args.only is not None:
        out = worker("squarepack", args.only)
        print(json.dumps(out, indent=1))
        return 0

    sizes = [float(x) for x in args.sizes.split(",")] if args.sizes else SIZES + (LARGEST if args.full else [])
    tools = [t.strip() for t in args.tools.split(",") if t.strip()]
    if "gmsh8" in tools:
        try:
            import gmsh  # noqa: F401
        except ImportError:
            print("Gmsh is not installed (pip install .[bench]); running squarepack only", file=sys.stderr)
            tools = [t for t in tools if t != "gmsh8"]
    print(f"# machine: {G.machine_description()}")
    print(f"# {G.squarepack_defaults()}")
    print(f"# unit square, sizes {sizes}, tools {tools} alternating, {args.repeats} repeats, medians; one subprocess per run")
    runs: dict = {}
    for d in sizes:
        for rep in range(args.repeats):
            for tool in tools:
                try:
                    r = run_sub(tool, d, args.timeout)
                except (RuntimeError, subprocess.TimeoutExpired) as e:
                    print(f"  {tool} d={d:g} run {rep + 1}: FAILED: {e}", flush=True)
                    continue
                runs.setdefault((tool, d), []).append(r)
                print(f"  {tool:10s} d={d:<6g} run {rep + 1}: {r['elements']:8d} elements  {r['seconds']:8.3f} s"
                      f"  peak {r['peak_kb'] / 1024:7.0f} MB", flush=True)
    rows = [summarise(v) for (tool, d), v in sorted(runs.items(), key=lambda kv: (-kv[0][1], kv[0][0]))]
    print_tables(rows)
    if args.plot and rows:
        plot(rows, args.plot)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"rows": rows, "runs": {f"{t}@{d:g}": v for (t, d), v in runs.items()}}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
