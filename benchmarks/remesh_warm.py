"""Warm remeshing against meshing from scratch, on the two changes of issue 8.

- plate_hole with the hole moved by +0.05 in x;
- graded_square with d scaled by 0.9.

For each: the original case is meshed once (its Result is the warm start); then the changed
case is meshed cold (from scratch), warm (``squarepack.remesh``, default settings: a warm start
stops at 15× the tolerance of a cold run), warm with ``tolerance=1e-3`` ("warm-1e-3", so
1.5e-2 for the warm start) and, for reference, cold with tolerance 3e-3 ("cold-3e-3": the warm
start's own default stop, to show that the gain is not the looser stop), in turn,
``--repeats`` times in the same run. Prints median seconds of the whole call (fields,
packing, triangulation, merge, split, quality) and of the packing alone, the packing
iterations, the cold/warm ratios (of the medians, and the quartiles of the per-round ratios)
and the quality (ε_t, ε_g, validity) of each.

``--wide`` adds nine small changes of seven benchmark cases (holes moved, d scaled, the cross
turned): iterations, ratio and quality, warm against cold, to show where the warm start gains
and where it does not.

    python benchmarks/remesh_warm.py [--repeats 15] [--cases DIR] [--json out.json] [--wide]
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
DEFAULT_CASES = os.environ.get(
    "SQUAREPACK_CASES", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "cases")
)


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


def _size_times(k: float):
    def change(doc: dict) -> dict:
        doc = copy.deepcopy(doc)
        s = doc["size"]
        doc["size"] = {"expr": f"{k}*({s['expr']})"} if isinstance(s, dict) else s * k
        return doc

    return change


def _hole_moved(i: int, dx: float, dy: float):
    def change(doc: dict) -> dict:
        doc = copy.deepcopy(doc)
        c = doc["domain"]["holes"][i]["circle"]["center"]
        c[0] += dx
        c[1] += dy
        return doc

    return change


def _inner_radius(r: float):
    def change(doc: dict) -> dict:
        doc = copy.deepcopy(doc)
        doc["domain"]["holes"][0]["circle"]["radius"] = r
        return doc

    return change


def _angle(deg: float):
    def change(doc: dict) -> dict:
        doc = copy.deepcopy(doc)
        doc["direction"] = {"angle": deg}
        return doc

    return change


def _sample_angle(k: int, deg: float):
    def change(doc: dict) -> dict:
        doc = copy.deepcopy(doc)
        doc["direction"]["samples"][k][2] = deg
        return doc

    return change


WIDE = [
    ("plate_hole", moved_hole, "hole moved by 0.05"),
    ("graded_square", scaled_size, "d × 0.9"),
    ("graded_square", _size_times(1.1), "d × 1.1"),
    ("plate_hole", _size_times(0.9), "d × 0.9"),
    ("lbracket", _hole_moved(0, -0.03, 0.02), "hole moved by (−0.03, 0.02)"),
    ("annulus", _inner_radius(0.44), "inner radius 0.4 → 0.44"),
    ("vortex", _size_times(0.95), "d × 0.95"),
    ("square_rot30", _angle(35.0), "cross 30° → 35°"),
    ("partial_directions", _sample_angle(1, 35.0), "one sample 30° → 35°"),
]


def wide(cases_dir: str, repeats: int) -> str:
    lines = [
        f"| case | change | iterations cold → warm | cold/warm (whole run, median of {repeats}) | ε_t warm vs cold | ε_g warm vs cold | valid |",
        "|---|---|---:|---:|---:|---:|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for name, change, what in WIDE:
            previous, case = _previous_and_changed(cases_dir, tmp, name, change)
            t = {"cold": [], "warm": []}
            last = {}
            for _ in range(repeats):
                for tag, prev in (("cold", None), ("warm", previous)):
                    dt, last[tag] = _timed(lambda p=prev: squarepack.remesh(p, case))
                    t[tag].append(dt)
            c, w = last["cold"], last["warm"]
            ratio = statistics.median(t["cold"]) / statistics.median(t["warm"])
            det = w.report["eps_t"] / c.report["eps_t"] - 1
            deg = w.report["eps_g"] / c.report["eps_g"] - 1
            lines.append(
                f"| {name} | {what} | {c.packing['iterations']} → {w.packing['iterations']} | {ratio:.2f}× | {det:+.0%} | {deg:+.0%} | {bool(w.report['valid'])} |"
            )
    return "\n".join(lines)


def _previous_and_changed(cases_dir: str, tmp: str, name: str, change):
    """The benchmark case meshed from scratch (the warm start) and the changed case, loaded from
    a file written next to nothing else so that relative paths behave."""
    with open(os.path.join(cases_dir, f"{name}.json"), encoding="utf-8") as f:
        doc = json.load(f)
    path = os.path.join(tmp, f"{name}_changed.json")
    with open(path, "w", encoding="utf-8") as f:
        json.dump(change(doc), f)
    previous = squarepack.mesh(squarepack.load_case(os.path.join(cases_dir, f"{name}.json")))
    return previous, squarepack.load_case(path)


def _timed(fn):
    t = time.perf_counter()
    r = fn()
    return time.perf_counter() - t, r


def run(cases_dir: str, repeats: int) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, change, what in CHANGES:
            previous, case = _previous_and_changed(cases_dir, tmp, name, change)
            # (previous, tolerance) of each run; None: from scratch / the core's default.
            runs = {
                "cold": (None, None),
                "warm": (previous, None),
                "warm-1e-3": (previous, 1e-3),
                # The warm start's own stop from scratch, so that the tolerance's share shows.
                "cold-3e-3": (None, 3e-3),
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
            for tag in ("warm", "warm-1e-3", "cold-3e-3"):
                per_round = sorted(c / w for c, w in zip(times["cold"], times[tag]))
                q = statistics.quantiles(per_round, n=4) if len(per_round) > 1 else per_round * 3
                row[tag]["ratio_quartiles"] = (q[0], q[2])
                row[tag]["ratio"] = row["cold"]["seconds"] / row[tag]["seconds"]
                row[tag]["packing_ratio"] = (
                    row["cold"]["packing_seconds"] / row[tag]["packing_seconds"]
                )
            rows.append(row)
    return rows


def table(rows: list[dict], repeats: int) -> str:
    head = (
        f"| case | change | run | ms (median of {repeats}) | packing ms (median) | iterations | ε_t | ε_g | valid | quads |\n"
        "|---|---|---|---:|---:|---:|---:|---:|---|---:|"
    )
    lines = [head]
    for r in rows:
        for tag in ("cold", "warm", "warm-1e-3", "cold-3e-3"):
            m = r[tag]
            lines.append(
                f"| {r['case']} | {r['change']} | {tag} | {1e3 * m['seconds']:.2f} | {1e3 * m['packing_seconds']:.2f} | "
                f"{m['iterations']} | {m['eps_t']:.4f} | {m['eps_g']:.4f} | {m['valid']} | {m['quads']} |"
            )
    lines.append("")
    lines.append(
        "| case | run | cold/warm (whole run) | per-round quartiles | cold/warm (packing) | ε_t vs cold | ε_g vs cold |"
    )
    lines.append("|---|---|---:|---:|---:|---:|---:|")
    for r in rows:
        for tag in ("warm", "warm-1e-3", "cold-3e-3"):
            m = r[tag]
            dt = (m["eps_t"] - r["cold"]["eps_t"]) / r["cold"]["eps_t"]
            dg = (m["eps_g"] - r["cold"]["eps_g"]) / r["cold"]["eps_g"]
            lo, hi = m["ratio_quartiles"]
            lines.append(
                f"| {r['case']} | {tag} | {m['ratio']:.2f}× | {lo:.2f}–{hi:.2f}× | {m['packing_ratio']:.2f}× | {dt:+.1%} | {dg:+.1%} |"
            )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--cases", default=DEFAULT_CASES)
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--wide", action="store_true", help="also the nine small changes")
    args = ap.parse_args()
    rows = run(args.cases, args.repeats)
    print(table(rows, args.repeats))
    if args.wide:
        print()
        print(wide(args.cases, max(3, args.repeats // 3)))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
