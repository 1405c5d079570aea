"""Warm remeshing against meshing from scratch, on the two changes of issue 8.

- plate_hole with the hole moved by +0.05 in x;
- graded_square with d scaled by 0.9.

For each: the original case is meshed once (its packing is the warm start); then the changed
case is meshed cold (from scratch), warm (``squarepack.remesh``, the same stopping tolerance as
cold), warm with ``tolerance=1e-3`` ("warm-1e-3") and, for reference, cold with that same
looser tolerance ("cold-1e-3"), in turn, ``--repeats`` times in the same
run. Prints median seconds of the whole call (fields, packing, triangulation, merge, split,
quality) and of the packing alone, the packing iterations, the cold/warm ratios and the
quality (ε_t, ε_g, validity) of each.

    python benchmarks/remesh_warm.py [--repeats 5] [--cases DIR] [--json out.json]
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import statistics
import tempfile
import time

import squarepack

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_CASES = os.environ.get("SQUAREPACK_CASES", "/work/shared/cases")


def moved_hole(doc: dict) -> dict:
    doc = copy.deepcopy(doc)
    doc["domain"]["holes"][0]["circle"]["center"][0] += 0.05
    doc["name"] += "_hole+0.05"
    return doc


def scaled_size(doc: dict) -> dict:
    doc = copy.deepcopy(doc)
    doc["size"] = {"expr": f"0.9*({doc['size']['expr']})"}
    doc["name"] += "_d*0.9"
    return doc


CHANGES = [
    ("plate_hole", moved_hole, "hole moved by 0.05"),
    ("graded_square", scaled_size, "d scaled by 0.9"),
]


def _timed(fn):
    t = time.perf_counter()
    r = fn()
    return time.perf_counter() - t, r


def run(cases_dir: str, repeats: int) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, change, what in CHANGES:
            with open(os.path.join(cases_dir, f"{name}.json"), encoding="utf-8") as f:
                doc = json.load(f)
            path = os.path.join(tmp, f"{name}_changed.json")
            with open(path, "w", encoding="utf-8") as f:
                json.dump(change(doc), f)
            previous = squarepack.mesh(
                squarepack.load_case(os.path.join(cases_dir, f"{name}.json"))
            )
            case = squarepack.load_case(path)
            # (previous, tolerance) of each run; None: from scratch / the core's default.
            runs = {
                "cold": (None, None),
                "warm": (previous, None),
                "warm-1e-3": (previous, 1e-3),
                # The same looser stop from scratch, so that the tolerance's own share shows.
                "cold-1e-3": (None, 1e-3),
            }
            times = {k: [] for k in runs}
            packing = {k: [] for k in runs}
            last = {}
            for _ in range(repeats):
                for tag, (prev, tol) in runs.items():
                    t, last[tag] = _timed(
                        lambda p=prev, tl=tol, c=case: squarepack.remesh(p, c, tolerance=tl)
                    )
                    times[tag].append(t)
                    packing[tag].append(dict(last[tag].timings)["packing"])
            row = {"case": name, "change": what}
            for tag in runs:
                r = last[tag]
                row[tag] = {
                    "seconds": statistics.median(times[tag]),
                    "packing_seconds": statistics.median(packing[tag]),
                    "iterations": r.packing.get("iterations"),
                    "eps_t": r.report["eps_t"],
                    "eps_g": r.report["eps_g"],
                    "valid": bool(r.report["valid"]),
                    "quads": len(r.quads),
                }
            for tag in ("warm", "warm-1e-3", "cold-1e-3"):
                row[tag]["ratio"] = row["cold"]["seconds"] / row[tag]["seconds"]
                row[tag]["packing_ratio"] = (
                    row["cold"]["packing_seconds"] / row[tag]["packing_seconds"]
                )
            rows.append(row)
    return rows


def table(rows: list[dict], repeats: int) -> str:
    head = (
        f"| case | change | run | s (median of {repeats}) | packing s (median) | iterations | ε_t | ε_g | valid | quads |\n"
        "|---|---|---|---:|---:|---:|---:|---:|---|---:|"
    )
    lines = [head]
    for r in rows:
        for tag in ("cold", "warm", "warm-1e-3", "cold-1e-3"):
            m = r[tag]
            lines.append(
                f"| {r['case']} | {r['change']} | {tag} | {m['seconds']:.3f} | {m['packing_seconds']:.3f} | "
                f"{m['iterations']} | {m['eps_t']:.4f} | {m['eps_g']:.4f} | {m['valid']} | {m['quads']} |"
            )
    lines.append("")
    lines.append(
        "| case | run | cold/warm (whole run) | cold/warm (packing) | ε_t vs cold | ε_g vs cold |"
    )
    lines.append("|---|---|---:|---:|---:|---:|")
    for r in rows:
        for tag in ("warm", "warm-1e-3", "cold-1e-3"):
            m = r[tag]
            dt = (m["eps_t"] - r["cold"]["eps_t"]) / r["cold"]["eps_t"]
            dg = (m["eps_g"] - r["cold"]["eps_g"]) / r["cold"]["eps_g"]
            lines.append(
                f"| {r['case']} | {tag} | {m['ratio']:.2f}× | {m['packing_ratio']:.2f}× | {dt:+.1%} | {dg:+.1%} |"
            )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cases", default=DEFAULT_CASES)
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args()
    rows = run(args.cases, args.repeats)
    print(table(rows, args.repeats))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
