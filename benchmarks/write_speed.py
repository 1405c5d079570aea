#!/usr/bin/env python3
"""Time to write 10⁶ all-quad elements in each format, beside the meshing time and Gmsh's own write.

The mesh is the unit square of benchmarks/scaling.py at d = 0.001 (about 10⁶ all-quad
elements), meshed once (its time is the whole `mesh()` call); each format is then written
--repeats times to a temporary directory and the median reported: the seconds (wall clock, and
the process's CPU seconds, which a loaded machine inflates less) of
`Result.write` (what a user waits for: the conversion to meshio and the file), the share of
the meshing time, and the file size. Gmsh (from PyPI) writes a structured 1000 × 1000 quad
mesh of the unit square (10⁶ elements, as many nodes) in the formats it has, also --repeats
times. The machine may be shared: medians, and the load average is printed.

    python benchmarks/write_speed.py                 # d = 0.001, 3 repeats
    python benchmarks/write_speed.py --size 0.003    # a quick look (about 10⁵ elements)
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import time

#: squarepack's outputs: (label, file name, Result.write keyword arguments).
FORMATS = [
    ("msh 4.1 ASCII", "m.msh", {}),
    ("msh 4.1 binary", "m.msh", {"binary": True}),
    ("msh 2.2 ASCII", "m22.msh", {"fmt": "msh22"}),
    ("msh 2.2 binary", "m22.msh", {"fmt": "msh22", "binary": True}),
    ("vtu (binary, zlib)", "m.vtu", {}),
    ("inp (CPS4)", "m.inp", {}),
]

#: Gmsh's outputs of the same labels (Gmsh writes no .vtu).
GMSH_FORMATS = {
    "msh 4.1 ASCII": ("g.msh", {"Mesh.MshFileVersion": 4.1, "Mesh.Binary": 0}),
    "msh 4.1 binary": ("g.msh", {"Mesh.MshFileVersion": 4.1, "Mesh.Binary": 1}),
    "msh 2.2 ASCII": ("g22.msh", {"Mesh.MshFileVersion": 2.2, "Mesh.Binary": 0}),
    "msh 2.2 binary": ("g22.msh", {"Mesh.MshFileVersion": 2.2, "Mesh.Binary": 1}),
    "inp (CPS4)": ("g.inp", {}),
}


def squarepack_times(d: float, repeats: int, tmp: str) -> tuple[dict, dict]:
    import squarepack

    doc = {
        "format": "squarepack-case/1", "name": f"unit_square_d{d:g}",
        "domain": {"outer": {"polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]}},
        "size": d, "direction": {"angle": 0},
    }
    case = squarepack.Case._from_core(squarepack._core.CoreCase.from_json(json.dumps(doc), doc["name"]))
    t = time.perf_counter()
    r = squarepack.mesh(case, check=False)
    meshing = time.perf_counter() - t
    info = {"elements": len(r.quads) + len(r.triangles), "nodes": len(r.points), "meshing_s": meshing}
    t = time.perf_counter()
    r.to_meshio()
    info["to_meshio_s"] = time.perf_counter() - t
    out = {}
    for label, name, kw in FORMATS:
        path = os.path.join(tmp, name)
        secs, cpu = [], []
        for _ in range(repeats):
            t, c = time.perf_counter(), time.process_time()
            r.write(path, **kw)
            secs.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
        out[label] = (statistics.median(secs), os.path.getsize(path), statistics.median(cpu))
        os.remove(path)
    return info, out


def gmsh_times(n: int, repeats: int, tmp: str) -> dict:
    import gmsh

    gmsh.initialize(["-noenv"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("square")
        gmsh.model.occ.addRectangle(0, 0, 0, 1, 1)
        gmsh.model.occ.synchronize()
        for _, c in gmsh.model.getEntities(1):
            gmsh.model.mesh.setTransfiniteCurve(c, n + 1)
        gmsh.model.mesh.setTransfiniteSurface(1)
        gmsh.model.mesh.setRecombine(2, 1)
        gmsh.model.addPhysicalGroup(2, [1], name="domain")
        gmsh.model.addPhysicalGroup(1, [c for _, c in gmsh.model.getEntities(1)], name="outer")
        gmsh.model.mesh.generate(2)
        out = {}
        for label, (name, options) in GMSH_FORMATS.items():
            for key, value in options.items():
                gmsh.option.setNumber(key, value)
            path = os.path.join(tmp, name)
            secs = []
            for _ in range(repeats):
                t = time.perf_counter()
                gmsh.write(path)
                secs.append(time.perf_counter() - t)
            out[label] = (statistics.median(secs), os.path.getsize(path))
            os.remove(path)
        return out
    finally:
        gmsh.finalize()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=float, default=0.001, help="squarepack's d (default 0.001: about 10⁶ quads)")
    ap.add_argument("--gmsh-n", type=int, default=1000, help="Gmsh's structured n × n quads (default 1000)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-gmsh", action="store_true")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        info, ours = squarepack_times(args.size, args.repeats, tmp)
        theirs = {} if args.no_gmsh else gmsh_times(args.gmsh_n, args.repeats, tmp)
    print(f"machine: {platform.machine()} {os.cpu_count()} cpus, {platform.python_implementation()} "
          f"{platform.python_version()}, load average {os.getloadavg()[0]:.1f}")
    print(f"squarepack d = {args.size:g}: {info['elements']} elements, {info['nodes']} nodes, "
          f"meshing {info['meshing_s']:.1f} s (to_meshio {info['to_meshio_s']:.2f} s, inside each write)")
    if theirs:
        print(f"Gmsh: structured {args.gmsh_n} × {args.gmsh_n} quads ({args.gmsh_n ** 2} elements)")
    print()
    print("| format | squarepack write (s) | CPU (s) | / meshing | file (MB) | Gmsh write (s) | Gmsh file (MB) |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for label, _, _ in FORMATS:
        secs, size, cpu = ours[label]
        g = theirs.get(label)
        gs = f"{g[0]:.2f} | {g[1] / 1e6:.0f}" if g else "— | —"
        print(f"| {label} | {secs:.2f} | {cpu:.2f} | {secs / info['meshing_s']:.1%} | {size / 1e6:.0f} | {gs} |")


if __name__ == "__main__":
    main()
