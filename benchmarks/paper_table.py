#!/usr/bin/env python3
"""The paper's Table 1 (Shimada, Liao & Itoh 1998) for the benchmark cases (cases/).

Columns as in the paper, from all-quad runs (the paper's all-quad mesh is the split of its
quad-dominant mesh, and so is ours: the quad-dominant mesh here is the one over the packed cell
centres that the all-quad mesh is split from):
- all-quad elements;
- nodes / quads / triangles of the quad-dominant mesh;
- CPU time of the initial mesh: a run with max_iterations=0 (fields, initial cells, triangulation,
  merge, split; squarepack's quality report excluded);
- CPU time of 100 iterations of the dynamics: packing stage of a run with max_iterations=100 minus
  the packing stage of the max_iterations=0 run (the initial cell placement);
- ε_t and ε_g after convergence (a run with no iteration cap), of the all-quad mesh and of the
  quad-dominant one, both from squarepack's quality module.
Times are medians of --repeats runs (seconds; the paper's were on a 180 MHz R5000).

    python benchmarks/paper_table.py               # every case in cases/
    python benchmarks/paper_table.py CASE.json ...
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import gmsh_cases as G  # noqa: E402

PAPER = """Paper, Table 1 (SGI O2, R5000 180 MHz):
| Mesh | all-quad elements | nodes / quads / tris (quad-dominant) | initial mesh s | 100 iterations s | eps_t | eps_g |
|---|---:|---:|---:|---:|---:|---:|
| Mesh 1 | 743 | 222 / 167 / 25 | 0.787 | 4.366 | 0.18468 | 0.09933 |
| Mesh 2 | 1748 | 488 / 401 / 48 | 1.259 | 11.631 | 0.12705 | 0.08428 |
| Mesh 3 | 617 | 166 / 134 / 27 | 0.660 | 2.480 | 0.19880 | 0.08841 |
| Mesh 4 | 804 | 239 / 180 / 28 | 0.794 | 4.432 | 0.13389 | 0.09867 |"""


def stage(result, name: str) -> float:
    return dict(result.timings).get(name, 0.0)


def row(squarepack, path: str, repeats: int, seed: int) -> dict:
    case = squarepack.load_case(path)
    prepared = squarepack.prepare(case)
    init_total, init_pack, it100 = [], [], []
    for _ in range(repeats):
        t = time.perf_counter()
        r0 = squarepack.mesh(case, mesh="all-quad", seed=seed, max_iterations=0, check=False)
        init_total.append(time.perf_counter() - t - stage(r0, "quality"))
        init_pack.append(stage(r0, "packing"))
        r100 = squarepack.mesh(case, mesh="all-quad", seed=seed, max_iterations=100, check=False)
        it100.append(stage(r100, "packing"))
    t = time.perf_counter()
    final = squarepack.mesh(case, mesh="all-quad", seed=seed, check=False)
    full = time.perf_counter() - t - stage(final, "quality")
    qd_quads, qd_tris = final._core.quad_dominant
    centres = final._core.cell_centres
    qd = G.score(prepared, centres, qd_quads, qd_tris)
    aq = final.report
    return {
        "case": case.name,
        "all_quad_elements": int(len(final.quads) + len(final.triangles)),
        "qd_nodes": int(len(centres)), "qd_quads": int(len(qd_quads)), "qd_triangles": int(len(qd_tris)),
        "initial_s": G.median(init_total),
        "iter100_s": max(0.0, G.median(it100) - G.median(init_pack)),
        "iterations_to_converge": final.packing.get("iterations"),
        "converged": final.packing.get("converged"),
        "full_run_s": full,
        "eps_t": aq["eps_t"], "eps_g": aq["eps_g"],
        "qd_eps_t": qd["eps_t"], "qd_eps_g": qd["eps_g"],
        "valid": aq["valid"],
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cases", nargs="*", help="case files (default: every case in cases/)")
    p.add_argument("--repeats", type=int, default=3, help="timing runs; medians (default 3)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", metavar="FILE", help="write the rows as JSON")
    args = p.parse_args(argv)
    import squarepack

    print(f"# squarepack {squarepack.__version__}; machine: {G.machine_description()}")
    print(f"# times: medians of {args.repeats} runs, seconds\n")
    print(f"# {G.squarepack_defaults()}")
    print("| case | all-quad elements | nodes / quads / tris (quad-dominant) | initial mesh s | 100 iterations s"
          " | iterations to converge (converged) | full run s | eps_t | eps_g | eps_t (q-d) | eps_g (q-d) | valid |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    rows = []
    for path in G.case_paths(args.cases, several_regions=False):
        r = row(squarepack, path, args.repeats, args.seed)
        rows.append(r)
        print(f"| {r['case']} | {r['all_quad_elements']} | {r['qd_nodes']} / {r['qd_quads']} / {r['qd_triangles']}"
              f" | {r['initial_s']:.3f} | {r['iter100_s']:.3f} | {r['iterations_to_converge']} ({'yes' if r['converged'] else 'no'})"
              f" | {r['full_run_s']:.3f} | {r['eps_t']:.4f} | {r['eps_g']:.4f} | {r['qd_eps_t']:.4f} | {r['qd_eps_g']:.4f}"
              f" | {'yes' if r['valid'] else 'NO'} |", flush=True)
    print("\n" + PAPER)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
