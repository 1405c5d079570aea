#!/usr/bin/env python3
"""Anisotropic sizes (issue 18): the metric cases meshed all-quad and quad-dominant, one table.

For every case (default: cases/anisotropic/*.json) and mesh kind: the element count, the share of
elements whose two edge lengths measured in the metric are within [0.7, 1.4] (the report's
`metric_in_band`, a quad's mean opposite sides at its centroid), the edges' metric lengths (5th
percentile / median / 95th), the mean and largest aspect ratio, the smallest scaled Jacobian,
validity, and the seconds of case -> mesh (the median of --repeats runs).

    python benchmarks/anisotropic.py                 # the shipped cases, 3 repeats
    python benchmarks/anisotropic.py CASE.json ...   # other cases
"""

from __future__ import annotations

import argparse
import glob
import os
import statistics
import sys
import time

import squarepack as sp

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_CASES = sorted(glob.glob(os.path.join(HERE, "..", "cases", "anisotropic", "*.json")))
KINDS = ("all-quad", "quad-dominant")


def measure(path: str, kind: str, repeats: int) -> dict:
    seconds = []
    for _ in range(repeats):
        t = time.perf_counter()
        result = sp.mesh(sp.load_case(path), mesh=kind)
        seconds.append(time.perf_counter() - t)
    r = result.report
    return {
        "case": os.path.splitext(os.path.basename(path))[0],
        "kind": kind,
        "elements": r["quads"] + r["triangles"],
        "in_band": r["metric_in_band"],
        "lengths": (r["size_ratio_p5"], r["size_ratio_median"], r["size_ratio_p95"]),
        "aspect": (r["aspect_ratio_mean"], r["aspect_ratio_max"]),
        "sj_min": r["scaled_jacobian_min"],
        "valid": r["valid"],
        "seconds": statistics.median(seconds),
    }


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="*", default=DEFAULT_CASES)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    print(
        "| case | mesh | elements | within [0.7, 1.4] of the metric | metric lengths p5 / median / p95 "
        "| aspect ratio mean / max | scaled Jacobian min | valid | seconds |"
    )
    print("|---|---|---:|---:|---|---|---:|---|---:|")
    for path in args.cases:
        for kind in KINDS:
            m = measure(path, kind, args.repeats)
            print(
                f"| {m['case']} | {kind} | {m['elements']} | {100 * m['in_band']:.1f}% "
                f"| {m['lengths'][0]:.2f} / {m['lengths'][1]:.2f} / {m['lengths'][2]:.2f} "
                f"| {m['aspect'][0]:.2f} / {m['aspect'][1]:.1f} | {m['sj_min']:.2f} "
                f"| {'yes' if m['valid'] else 'no'} | {m['seconds']:.2f} |"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
