#!/usr/bin/env python3
"""squarepack next to Gmsh on the benchmark cases (cases/), all scored by squarepack's own quality module.

For each case: squarepack (all-quad, the case's fields), Gmsh algorithm 8 + blossom full-quad
recombination (size d; Gmsh splits the recombined mesh itself) and Gmsh algorithm 11
(quasi-structured quad, size 2·d as issue 6 prescribes, and optionally at size d as well, since
algorithm 11 does not halve the edges in Gmsh 4.15). Gmsh gets the same geometry through
OpenCASCADE with exact curves and the same size field (MathEval), runs single-threaded, and
takes NO direction field: its alignment is scored against the requested direction anyway.
Cases of several regions (format 2) go to Gmsh as a surface per region, conforming along the
curves they share, with their embedded curves and points and each region's own size.

For each mesh, its worst quad: the smallest scaled Jacobian, where that quad is (its centroid,
and the angle of the domain or region corner it has a node on, if any), how many quads are below
0.5 and how many below issue 15's floor (0.5, or 0.9·sin θ at a corner θ sharper than 60°). The
run ends with one table of the worst element per case, squarepack against Gmsh 8; for that table
alone (quality does not depend on timing):

    python benchmarks/compare_gmsh.py --repeats 1 --no-gmsh11

Every table gives the alignment by distance band (the quality report's alignment_bands: edges
by the distance of their midpoint from the boundary, [0,1)·d, [1,3)·d, ≥3·d). With
--quad-dominant the directed cases (a direction field, not the boundary's) are meshed
quad-dominant as well, squarepack and Gmsh 8 with blossom quad-dominant recombination, and the
run ends with a table of the bands for those cases, both mesh kinds (issue 17):

    python benchmarks/compare_gmsh.py --repeats 1 --no-gmsh11 --quad-dominant

Seconds are medians of --repeats runs (squarepack: the `mesh()` call minus its own quality
stage; Gmsh: geometry + generate(2) + reading the mesh back). Each Gmsh run is made in a forked
child process, so that a case on which Gmsh aborts is reported and the run goes on; for timing
runs, --gmsh-in-process runs Gmsh in this process (as the speed figures in RESULTS.md were).

    python benchmarks/compare_gmsh.py                 # every case in cases/
    python benchmarks/compare_gmsh.py CASE.json ...   # given cases
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import gmsh_cases as G  # noqa: E402

ROWS = [
    # label, function of (report, run) -> str
    ("elements (quads + tris)", lambda r, m: f"{r['quads']} + {r['triangles']}"),
    ("nodes", lambda r, m: f"{r['nodes']}"),
    ("seconds (median)", lambda r, m: f"{m['seconds']:.3f}"),
    ("eps_t", lambda r, m: f"{r['eps_t']:.3f}"),
    ("eps_g", lambda r, m: f"{r['eps_g']:.3f}"),
    ("scaled Jacobian min", lambda r, m: _f(r["scaled_jacobian_min"], 2)),
    ("  the worst quad (centroid, corner)", lambda r, m: G.where_text(m["worst"])),
    ("  quads below 0.5", lambda r, m: f"{m['worst']['below_half']}"),
    ("  quads below issue 15's floor", lambda r, m: f"{m['worst']['below_floor']}"),
    ("scaled Jacobian mean", lambda r, m: _f(r["scaled_jacobian_mean"], 3)),
    ("mean abs(angle - 90) (deg)", lambda r, m: _f(r["angle_deviation_mean_deg"], 1)),
    ("alignment mean, all (deg)", lambda r, m: f"{r['alignment_mean_deg']:.1f}"),
    ("alignment p95, all (deg)", lambda r, m: f"{r['alignment_p95_deg']:.1f}"),
    ("alignment [0,1)·d mean / p95 (deg)", lambda r, m: _band(r, 0)),
    ("alignment [1,3)·d mean / p95 (deg)", lambda r, m: _band(r, 1)),
    ("alignment ≥3·d mean / p95 (deg)", lambda r, m: _band(r, 2)),
    ("size ratio median", lambda r, m: f"{r['size_ratio_median']:.2f}"),
    ("size share in [0.7, 1.4]", lambda r, m: f"{r['size_ratio_in_range']:.2f}"),
    ("valid", lambda r, m: "yes" if r["valid"] else "NO"),
]


def _f(v, n):
    return "-" if v is None else f"{v:.{n}f}"


def _band(r: dict, k: int) -> str:
    """Mean / p95 of distance band k of the report's alignment_bands ("-" when empty)."""
    b = r["alignment_bands"][k]
    return "-" if b["mean_deg"] is None else f"{b['mean_deg']:.1f} / {b['p95_deg']:.1f}"


def directed(doc: dict) -> bool:
    """The case (or one of its regions) prescribes a direction field rather than taking the
    boundary's."""
    fields = [doc.get("direction", "boundary")] + [r.get("direction", "boundary") for r in doc.get("regions", [])]
    return any(f != "boundary" for f in fields)


def print_bands(summary: list[tuple[str, dict]], out=sys.stdout) -> None:
    """The closing table of issue 17: per directed case, the alignment mean / p95 in each
    distance band, all-quad and quad-dominant, squarepack against Gmsh 8 + blossom."""
    print("\n### Alignment by distance from the boundary, squarepack / Gmsh 8 + blossom (directed cases)\n", file=out)
    print("| case | mesh | [0,1)·d, squarepack | [0,1)·d, Gmsh | [1,3)·d, squarepack | [1,3)·d, Gmsh "
          "| ≥3·d, squarepack | ≥3·d, Gmsh |", file=out)
    print("|---|---|" + "---:|" * 6, file=out)
    for name, runs in summary:
        for kind, pair in (("all-quad", ("squarepack", "Gmsh 8+blossom")),
                           ("quad-dominant", ("squarepack quad-dominant", "Gmsh 8+blossom quad-dominant"))):
            if not any(lab in runs for lab in pair):
                continue
            cells = [("failed" if lab not in runs else _band(runs[lab]["report"], k)) for k in range(3) for lab in pair]
            print(f"| {name} | {kind} | " + " | ".join(cells) + " |", file=out)


def run_squarepack(squarepack, case, repeats: int, seed: int, kind: str = "all-quad"):
    times, result = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        result = squarepack.mesh(case, seed=seed, check=False, mesh=kind)
        wall = time.perf_counter() - t
        times.append(wall - dict(result.timings).get("quality", 0.0))
    return result, G.median(times)




def run_gmsh(gmsh, doc, algo: str, repeats: int, scale: float = 1.0, isolated: bool = True):
    times, out = [], None
    for _ in range(repeats):
        if isolated:
            out = G.gmsh_mesh_isolated(doc, algo, threads=1, scale=scale)
        else:
            out = G.gmsh_mesh(gmsh, doc, algo, threads=1, scale=scale)
        times.append(out["seconds"])
    out["seconds"] = G.median(times)
    return out


def print_table(name: str, columns: list[tuple[str, dict, dict]], out=sys.stdout) -> None:
    labels = [c[0] for c in columns]
    w0 = max(len(r[0]) for r in ROWS)
    cells = [[fn(rep, run) for _, rep, run in columns] for _, fn in ROWS]
    widths = [max(len(labels[j]), *(len(row[j]) for row in cells)) for j in range(len(columns))]
    print(f"\n### {name}\n", file=out)
    print("| " + "measure".ljust(w0) + " | " + " | ".join(l.rjust(w) for l, w in zip(labels, widths)) + " |", file=out)
    print("|" + "-" * (w0 + 2) + "|" + "|".join("-" * (w + 1) + ":" for w in widths) + "|", file=out)
    for (label, _), row in zip(ROWS, cells):
        print("| " + label.ljust(w0) + " | " + " | ".join(c.rjust(w) for c, w in zip(row, widths)) + " |", file=out)
    for lab, rep, _ in columns:
        if rep.get("problems"):
            print(f"\n{lab}: " + "; ".join(p[:160] for p in rep["problems"]), file=out)


def print_worst(summary: list[tuple[str, dict]], out=sys.stdout) -> None:
    """The closing table: per case, squarepack against Gmsh 8 + blossom, the worst element first."""
    pair = ("squarepack", "Gmsh 8+blossom")
    columns = [
        ("elements", lambda r, m: str(r["quads"] + r["triangles"])),
        ("scaled Jacobian min", lambda r, m: _f(r["scaled_jacobian_min"], 2)),
        ("quads below 0.5", lambda r, m: str(m["worst"]["below_half"])),
        ("below issue 15's floor", lambda r, m: str(m["worst"]["below_floor"])),
        ("ε_t", lambda r, m: f"{r['eps_t']:.3f}"),
        ("ε_g", lambda r, m: f"{r['eps_g']:.3f}"),
        ("valid", lambda r, m: "yes" if r["valid"] else "NO"),
    ]

    def cell(runs, fn):
        return " / ".join("failed" if lab not in runs else fn(runs[lab]["report"], runs[lab]) for lab in pair)

    def where(runs, lab):
        return "failed" if lab not in runs else G.where_text(runs[lab]["worst"])

    print("\n### The worst element per case, squarepack / Gmsh 8 + blossom\n", file=out)
    heads = ([h for h, _ in columns[:4]] + ["the worst quad, squarepack", "the worst quad, Gmsh 8"]
             + [h for h, _ in columns[4:]])
    print("| case | " + " | ".join(heads) + " |", file=out)
    print("|---|" + "---:|" * 4 + "---|---|" + "---:|" * 2 + "---|", file=out)
    for name, runs in summary:
        cells = [cell(runs, fn) for _, fn in columns]
        row = cells[:4] + [where(runs, pair[0]), where(runs, pair[1])] + cells[4:]
        print(f"| {name} | " + " | ".join(row) + " |", file=out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cases", nargs="*", help="case files (default: every case in cases/)")
    p.add_argument("--repeats", type=int, default=3, help="runs per mesher; seconds are medians (default 3)")
    p.add_argument("--seed", type=int, default=0, help="squarepack seed (default 0)")
    p.add_argument("--gmsh11-at-d", action="store_true",
                   help="also run Gmsh algorithm 11 at size d (it does not halve edges in Gmsh 4.15)")
    p.add_argument("--no-gmsh11", action="store_true", help="skip Gmsh algorithm 11")
    p.add_argument("--gmsh-in-process", action="store_true",
                   help="run Gmsh in this process, not in a forked child per run (for timing runs:"
                        " no fork's page copying; a case on which Gmsh aborts then ends the run)")
    p.add_argument("--quad-dominant", action="store_true",
                   help="also mesh the directed cases quad-dominant (squarepack, and Gmsh 8 with blossom"
                        " quad-dominant recombination) for the table of alignment bands")
    p.add_argument("--json", metavar="FILE", help="write every report and time as JSON")
    args = p.parse_args(argv)

    import squarepack

    gmsh = G.warm_session()
    if gmsh is None:
        return 2

    print(f"# squarepack {squarepack.__version__} vs Gmsh {gmsh.__version__}")
    print(f"# machine: {G.machine_description()}")
    print(f"# {G.squarepack_defaults()}")
    print("# Gmsh takes no direction field: its alignment is scored against the requested direction anyway.")
    print("# Gmsh single-threaded (General.NumThreads=1); all scores from squarepack's quality module;")
    print(f"# seconds are medians of {args.repeats} runs (squarepack: mesh() minus its quality stage;"
          " Gmsh: geometry + generate + read-back"
          f"{', in this process' if args.gmsh_in_process else ', each run in a forked child'}).")
    print("# alignment bands: edges by the distance of their midpoint from the domain boundary, in units of the"
          " local size d (the quality report's alignment_bands).")
    everything, summary, paths = {}, [], {}
    for path in G.case_paths(args.cases):
        doc = G.load_doc(path)
        name = doc.get("name", os.path.basename(path))
        paths[name] = path
        try:
            case = squarepack.load_case(path)
            prepared = squarepack.prepare(case)
        except Exception as e:  # a case squarepack refuses is a result too
            print(f"\n### {name}\n\nsquarepack refused the case: {e}")
            summary.append((name, {}))
            continue
        cols = []
        try:
            res, secs = run_squarepack(squarepack, case, args.repeats, args.seed)
            rep = G.score(prepared, res.points, res.quads, res.triangles)
            worst = G.worst_element(doc, res.points, res.quads, res.element_region, res.region_names)
            cols.append(("squarepack", rep, {"seconds": secs, "worst": worst,
                                             "packing": {k: v for k, v in res.packing.items() if k != "history"},
                                             "timings": res.timings}))
        except Exception as e:
            print(f"\nsquarepack failed on {name}: {e}")
        quad_dominant = args.quad_dominant and directed(doc)
        if quad_dominant:
            try:
                res, secs = run_squarepack(squarepack, case, args.repeats, args.seed, "quad-dominant")
                rep = G.score(prepared, res.points, res.quads, res.triangles)
                worst = G.worst_element(doc, res.points, res.quads, res.element_region, res.region_names)
                cols.append(("squarepack quad-dominant", rep, {"seconds": secs, "worst": worst}))
            except Exception as e:
                print(f"\nsquarepack quad-dominant failed on {name}: {e}")
        algos = [("gmsh8", "Gmsh 8+blossom", 1.0)]
        if quad_dominant:
            algos.append(("gmsh8qd", "Gmsh 8+blossom quad-dominant", 1.0))
        if not args.no_gmsh11:
            algos.append(("gmsh11", "Gmsh 11 (2d)", 1.0))
            if args.gmsh11_at_d:
                algos.append(("gmsh11", "Gmsh 11 (d)", 0.5))
        for algo, label, scale in algos:
            try:
                m = run_gmsh(gmsh, doc, algo, args.repeats, scale, isolated=not args.gmsh_in_process)
                rep = G.score(prepared, m["points"], m["quads"], m["triangles"])
                worst = G.worst_element(doc, m["points"], m["quads"], m["element_region"], m["region_names"])
                cols.append((label, rep, {"seconds": m["seconds"], "worst": worst}))
            except Exception as e:  # Gmsh failing on a case is a result, not a crash
                print(f"\n{label} failed on {name}: {e}")
        if cols:
            print_table(name, cols)
        everything[name] = {lab: {"report": rep, **run} for lab, rep, run in cols}
        summary.append((name, everything[name]))
        sys.stdout.flush()
    print_worst(summary)
    print_bands([(n, r) for n, r in summary if r and directed(G.load_doc(paths[n]))])
    if args.json:
        with open(args.json, "w") as f:
            json.dump(everything, f, indent=1, default=str)
    return 0


if __name__ == "__main__":
    sys.exit(main())
