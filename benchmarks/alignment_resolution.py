#!/usr/bin/env python3
"""How the alignment bands of the directed cases fall as the size d is refined (issue 17).

A mesh that follows a curved field must carry valence defects: where the field's rows spread
apart (a vortex's columns, a bent fibre), a row of cells is inserted, and around every such
defect a few edges cross the field. Their number per unit area is set by the field's curvature
over d, so their share of the edges, and with it the mean alignment error, falls as d does.
This script meshes each case at its own size d and at d/2, d/4, ... (`--factors`), both mesh
kinds, and prints the bands of the quality report (mean / p95 degrees, edges) beside ε_g and
the smallest scaled Jacobian. Quality does not depend on load or threads.

    python benchmarks/alignment_resolution.py                                   # the directed cases
    python benchmarks/alignment_resolution.py cases/vortex.json --factors 1,0.5,0.25,0.125

A case whose size is not one number (an expression, a field file) is refused by name: scaling
it would need its own rule.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import squarepack as sp

HERE = os.path.dirname(os.path.abspath(__file__))
DIRECTED = ["vortex", "partial_directions", "square_rot30", "plate_weld", "rotor_stator"]
KINDS = ("all-quad", "quad-dominant")


def uniform_case(path: str) -> dict:
    with open(path) as fh:
        doc = json.load(fh)
    if not isinstance(doc.get("size"), (int, float)):
        sys.exit(f"{path}: its size is {doc.get('size')!r}, not one number; only uniform sizes are scaled here")
    return doc


def rows(path: str, doc: dict, factors: list[float]):
    for f in factors:
        case = sp.load_case(path, size=doc["size"] * f)
        for kind in KINDS:
            q = sp.mesh(case, mesh=kind).report
            yield doc["name"], doc["size"] * f, f, kind, q


def band(b) -> str:
    return f"{b['mean_deg']:.2f} / {b['p95_deg']:.1f} ({b['edges']})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cases", nargs="*", help="case files (default: the directed cases in cases/)")
    ap.add_argument("--factors", default="1,0.5,0.25", help="sizes as fractions of the case's own d")
    args = ap.parse_args()
    paths = args.cases or [os.path.join(HERE, "..", "cases", f"{n}.json") for n in DIRECTED]
    factors = [float(x) for x in args.factors.split(",")]
    docs = [uniform_case(p) for p in paths]
    print("| case | d | mesh | elements | [0,1)·d | [1,3)·d | ≥3·d | ε_g | SJ min |")
    print("|---|---:|---|---:|---:|---:|---:|---:|---:|")
    for name, d, f, kind, q in (r for path, doc in zip(paths, docs) for r in rows(path, doc, factors)):
        b = q["alignment_bands"]
        print(
            f"| {name} | {d:g} (×{f:g}) | {kind} | {q['quads'] + q['triangles']} | {band(b[0])} | "
            f"{band(b[1])} | {band(b[2])} | {q['eps_g']:.3f} | {q['scaled_jacobian_min']:.2f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
