"""Shared helpers of the benchmarks: a `squarepack-case/1` file as a Gmsh model, and timing.

Geometry goes to Gmsh through OpenCASCADE with exact curves: polygon edges as lines, circles as
circles, SVG path data (parsed here: M L H V C S Q T A Z, absolute and relative) as lines, cubic and
quadratic Béziers, and circular or elliptical arcs (`occ.addCircleArc` / `occ.addEllipseArc`, both
exact). OCC's three-point arcs are ambiguous at a half turn, so an SVG arc sweeping more than 170°
is cut into equal exact pieces (extra, smooth vertices on the curve; none in the benchmark cases (cases/)).

The size field goes to Gmsh as a MathEval background field: a number, or the case's expression
translated to Gmsh's MathEval syntax. MathEval (the mathex library) has `^`, sqrt exp log sin cos
tan atan abs min max and pi, but not atan2 (an unknown function aborts the whole process), so
atan2(y, x) is rewritten as 2·atan(y / (sqrt(x² + y²) + x)) — the same angle except on the
negative x axis itself, where it divides by zero. Unary minus after `^` does not parse in mathex,
so the translation parenthesises every operand.
"""

from __future__ import annotations

import ast
import json
import math
import os
import re
import statistics
import time
from typing import Any, Callable, Optional, Sequence

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def default_case_dir() -> str:
    """The benchmark cases: $SQUAREPACK_CASES if set, else the repository's cases/."""
    d = os.environ.get("SQUAREPACK_CASES") or os.path.join(HERE, "..", "cases")
    if not (os.path.isdir(d) and any(f.endswith(".json") for f in os.listdir(d))):
        raise SystemExit(f"no case files in {d}: give case files, or set SQUAREPACK_CASES")
    return os.path.normpath(d)


def case_paths(args: Sequence[str]) -> list[str]:
    """The case files to compare: those given, else every case in cases/. Cases of several
    regions (format 2) are left out with a note: the Gmsh side builds one face from a
    format-1 domain."""
    if args:
        paths = list(args)
    else:
        d = default_case_dir()
        paths = sorted(os.path.join(d, f) for f in os.listdir(d) if f.endswith(".json"))
    one_face = [p for p in paths if load_doc(p).get("format") != "squarepack-case/2"]
    left_out = [os.path.basename(p) for p in paths if p not in one_face]
    if left_out:
        print(f"# left out (several regions; the Gmsh side meshes one face): {', '.join(left_out)}")
    return one_face


def load_doc(path: str) -> dict:
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def median(xs: Sequence[float]) -> float:
    return float(statistics.median(xs))


def timed(fn: Callable[[], Any]) -> tuple[Any, float]:
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


# ----------------------------------------------------------------------------------------------
# Expressions: the case's grammar (x y pi numbers + - * / ^ ( ) and a few functions) -> MathEval

_FUNCS = {"sqrt", "exp", "log", "sin", "cos", "tan", "atan2", "abs", "min", "max"}


def mathevel_expr(expr: str, scale: float = 1.0) -> str:
    """The case expression `expr` (times `scale`) in Gmsh MathEval syntax."""
    tree = ast.parse(expr.replace("^", "**"), mode="eval")

    def emit(n: ast.AST) -> str:
        if isinstance(n, ast.Expression):
            return emit(n.body)
        if isinstance(n, ast.Constant) and isinstance(n.value, (int, float)):
            return repr(float(n.value))
        if isinstance(n, ast.Name):
            if n.id in ("x", "y"):
                return n.id
            if n.id == "pi":
                return repr(math.pi)
            raise ValueError(f"unknown name {n.id!r} in {expr!r}")
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, (ast.USub, ast.UAdd)):
            inner = emit(n.operand)
            return f"(-{inner})" if isinstance(n.op, ast.USub) else inner
        if isinstance(n, ast.BinOp):
            ops = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "^"}
            op = ops.get(type(n.op))
            if op is None:
                raise ValueError(f"operator not in the case grammar in {expr!r}")
            return f"(({emit(n.left)}){op}({emit(n.right)}))"
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id in _FUNCS:
            a = [emit(x) for x in n.args]
            f = n.func.id
            if f == "atan2":
                y, x = a
                return f"(2*atan(({y})/(sqrt(({x})^2+({y})^2)+({x}))))"
            if f in ("min", "max") and len(a) > 2:  # mathex min/max take two arguments
                out = a[0]
                for b in a[1:]:
                    out = f"{f}({out},{b})"
                return out
            return f"{f}({','.join(a)})"
        raise ValueError(f"not in the case grammar: {ast.dump(n)} in {expr!r}")

    body = emit(tree)
    return body if scale == 1.0 else f"({repr(float(scale))})*({body})"


def size_expr(doc: dict, scale: float) -> str:
    size = doc["size"]
    if isinstance(size, (int, float)):
        return repr(float(size) * scale)
    if isinstance(size, dict) and "expr" in size:
        return mathevel_expr(size["expr"], scale)
    raise ValueError(f"size {size!r}: only numbers and expressions go to Gmsh here")


# ----------------------------------------------------------------------------------------------
# SVG path data -> segments

_NUM = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_NPARAM = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}


class _Scanner:
    def __init__(self, s: str) -> None:
        self.s, self.i = s, 0

    def skip(self) -> None:
        while self.i < len(self.s) and self.s[self.i] in " \t\r\n,":
            self.i += 1

    def done(self) -> bool:
        self.skip()
        return self.i >= len(self.s)

    def peek_command(self) -> Optional[str]:
        self.skip()
        if self.i < len(self.s) and self.s[self.i].isalpha() and self.s[self.i] not in "eE":
            return self.s[self.i]
        return None

    def command(self) -> str:
        c = self.peek_command()
        if c is None or c.upper() not in _NPARAM:
            raise ValueError(f"SVG path: expected a command at {self.i}: {self.s[self.i:self.i + 20]!r}")
        self.i += 1
        return c

    def number(self) -> float:
        self.skip()
        m = _NUM.match(self.s, self.i)
        if not m:
            raise ValueError(f"SVG path: expected a number at {self.i}: {self.s[self.i:self.i + 20]!r}")
        self.i = m.end()
        return float(m.group())

    def flag(self) -> bool:
        self.skip()
        if self.i < len(self.s) and self.s[self.i] in "01":
            self.i += 1
            return self.s[self.i - 1] == "1"
        raise ValueError(f"SVG path: expected an arc flag at {self.i}")


def parse_svg_path(d: str) -> list[tuple]:
    """Segments of one closed SVG subpath, absolute, y as given:
    ("line", p0, p1) | ("cubic", p0, c1, c2, p1) | ("quad", p0, c, p1) |
    ("arc", p0, p1, rx, ry, phi_deg, large, sweep)."""
    sc = _Scanner(d)
    segs: list[tuple] = []
    cur = start = None
    prev_cmd, prev_ctrl = "", None
    cmd = None
    while not sc.done():
        c = sc.peek_command()
        if c is not None:
            cmd = sc.command()
        elif cmd is None:
            raise ValueError("SVG path: data must start with M")
        elif cmd in "Mm":  # extra coordinate pairs after M are implicit L
            cmd = "L" if cmd == "M" else "l"
        up, rel = cmd.upper(), cmd.islower()
        base = cur if (rel and cur is not None) else (0.0, 0.0)
        if up == "Z":
            if cur is not None and start is not None and np.hypot(cur[0] - start[0], cur[1] - start[1]) > 0:
                segs.append(("line", cur, start))
            cur, prev_cmd, prev_ctrl = start, "Z", None
            cmd = None
            continue
        if up == "M":
            if segs:
                raise ValueError("SVG path: a loop is one subpath (a second M)")
            cur = start = (base[0] + sc.number(), base[1] + sc.number())
            prev_cmd, prev_ctrl = "M", None
            continue
        if cur is None:
            raise ValueError("SVG path: data must start with M")
        if up == "L":
            p = (base[0] + sc.number(), base[1] + sc.number())
            segs.append(("line", cur, p))
            ctrl = None
        elif up == "H":
            x = sc.number()
            p = (cur[0] + x if rel else x, cur[1])
            segs.append(("line", cur, p))
            ctrl = None
        elif up == "V":
            y = sc.number()
            p = (cur[0], cur[1] + y if rel else y)
            segs.append(("line", cur, p))
            ctrl = None
        elif up in "CS":
            if up == "C":
                c1 = (base[0] + sc.number(), base[1] + sc.number())
            else:
                c1 = (2 * cur[0] - prev_ctrl[0], 2 * cur[1] - prev_ctrl[1]) if prev_cmd in "CS" and prev_ctrl else cur
            c2 = (base[0] + sc.number(), base[1] + sc.number())
            p = (base[0] + sc.number(), base[1] + sc.number())
            segs.append(("cubic", cur, c1, c2, p))
            ctrl = c2
        elif up in "QT":
            if up == "Q":
                c1 = (base[0] + sc.number(), base[1] + sc.number())
            else:
                c1 = (2 * cur[0] - prev_ctrl[0], 2 * cur[1] - prev_ctrl[1]) if prev_cmd in "QT" and prev_ctrl else cur
            p = (base[0] + sc.number(), base[1] + sc.number())
            segs.append(("quad", cur, c1, p))
            ctrl = c1
        elif up == "A":
            rx, ry, phi = abs(sc.number()), abs(sc.number()), sc.number()
            large, sweep = sc.flag(), sc.flag()
            p = (base[0] + sc.number(), base[1] + sc.number())
            segs.append(("arc", cur, p, rx, ry, phi, large, sweep))
            ctrl = None
        cur, prev_cmd, prev_ctrl = p, up, ctrl
    if cur is not None and start is not None and np.hypot(cur[0] - start[0], cur[1] - start[1]) > 0:
        segs.append(("line", cur, start))
    # drop zero-length pieces
    return [s for s in segs if s[0] != "line" or np.hypot(s[2][0] - s[1][0], s[2][1] - s[1][1]) > 0]


def arc_center(p0, p1, rx, ry, phi_deg, large, sweep):
    """SVG endpoint -> centre parameterisation (SVG 1.1 F.6.5): centre, rx, ry, theta1, dtheta."""
    phi = math.radians(phi_deg)
    cp, sp = math.cos(phi), math.sin(phi)
    dx, dy = (p0[0] - p1[0]) / 2, (p0[1] - p1[1]) / 2
    x1, y1 = cp * dx + sp * dy, -sp * dx + cp * dy
    lam = (x1 / rx) ** 2 + (y1 / ry) ** 2
    if lam > 1:
        rx, ry = rx * math.sqrt(lam), ry * math.sqrt(lam)
    num = rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1
    den = rx * rx * y1 * y1 + ry * ry * x1 * x1
    co = math.sqrt(max(0.0, num / den)) * (-1 if large == sweep else 1)
    cx1, cy1 = co * rx * y1 / ry, -co * ry * x1 / rx
    cx = cp * cx1 - sp * cy1 + (p0[0] + p1[0]) / 2
    cy = sp * cx1 + cp * cy1 + (p0[1] + p1[1]) / 2

    def ang(ux, uy, vx, vy):
        a = math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)
        return a

    t1 = ang(1, 0, (x1 - cx1) / rx, (y1 - cy1) / ry)
    dt = ang((x1 - cx1) / rx, (y1 - cy1) / ry, (-x1 - cx1) / rx, (-y1 - cy1) / ry)
    if not sweep and dt > 0:
        dt -= 2 * math.pi
    elif sweep and dt < 0:
        dt += 2 * math.pi
    return (cx, cy), rx, ry, phi, t1, dt


def _ellipse_point(c, rx, ry, phi, t):
    cp, sp = math.cos(phi), math.sin(phi)
    x, y = rx * math.cos(t), ry * math.sin(t)
    return (c[0] + cp * x - sp * y, c[1] + sp * x + cp * y)


# ----------------------------------------------------------------------------------------------
# The case as a Gmsh OCC model


class _Points:
    """OCC points, one per distinct location (so consecutive curves share their vertices)."""

    def __init__(self, occ, tol: float) -> None:
        self.occ, self.tol, self.tags = occ, tol, {}

    def get(self, p) -> int:
        key = (round(p[0] / self.tol), round(p[1] / self.tol))
        if key not in self.tags:
            self.tags[key] = self.occ.addPoint(float(p[0]), float(p[1]), 0.0)
        return self.tags[key]


def _loop_curves(occ, loop: dict, pts: _Points) -> list[int]:
    if "polygon" in loop:
        v = [tuple(map(float, p)) for p in loop["polygon"]]
        if len(v) > 1 and v[0] == v[-1]:
            v = v[:-1]
        return [occ.addLine(pts.get(v[k]), pts.get(v[(k + 1) % len(v)])) for k in range(len(v))
                if v[k] != v[(k + 1) % len(v)]]
    if "circle" in loop:
        c, r = loop["circle"]["center"], float(loop["circle"]["radius"])
        return [occ.addCircle(float(c[0]), float(c[1]), 0.0, r)]
    if "svg" in loop:
        curves, temp = [], []
        for s in parse_svg_path(loop["svg"]):
            kind = s[0]
            if kind == "line":
                curves.append(occ.addLine(pts.get(s[1]), pts.get(s[2])))
            elif kind in ("cubic", "quad"):
                ctrl = [occ.addPoint(float(q[0]), float(q[1]), 0.0) for q in s[2:-1]]
                temp += ctrl
                curves.append(occ.addBezier([pts.get(s[1])] + ctrl + [pts.get(s[-1])]))
            elif kind == "arc":
                p0, p1, rx, ry, phi, large, sweep = s[1:]
                if rx == 0 or ry == 0:
                    curves.append(occ.addLine(pts.get(p0), pts.get(p1)))
                    continue
                c, rx, ry, phi, t1, dt = arc_center(p0, p1, rx, ry, phi, large, sweep)
                n = max(1, math.ceil(abs(dt) / math.radians(170)))
                ends = [p0] + [_ellipse_point(c, rx, ry, phi, t1 + dt * k / n) for k in range(1, n)] + [p1]
                ctag = occ.addPoint(c[0], c[1], 0.0)
                temp.append(ctag)
                circular = abs(rx - ry) <= 1e-12 * max(rx, ry)
                if not circular:
                    # the major axis point, as OCC wants
                    t_major = 0.0 if rx >= ry else math.pi / 2
                    mtag = occ.addPoint(*_ellipse_point(c, rx, ry, phi, t_major), 0.0)
                    temp.append(mtag)
                for a, b in zip(ends[:-1], ends[1:]):
                    if circular:
                        curves.append(occ.addCircleArc(pts.get(a), ctag, pts.get(b)))
                    else:
                        curves.append(occ.addEllipseArc(pts.get(a), ctag, mtag, pts.get(b)))
        if temp:  # control points and centres are construction points, not model vertices
            try:
                occ.remove([(0, t) for t in temp])
            except Exception:
                pass
        return curves
    raise ValueError(f"unknown loop {list(loop)}")


def build_model(gmsh, doc: dict) -> int:
    """The case's domain as one OCC plane surface in the current model; returns its tag."""
    occ = gmsh.model.occ
    dom = doc["domain"]
    loops = [dom["outer"]] + list(dom.get("holes", []))
    allxy = []
    for lp in loops:
        if "polygon" in lp:
            allxy += lp["polygon"]
        elif "circle" in lp:
            c, r = lp["circle"]["center"], lp["circle"]["radius"]
            allxy += [[c[0] - r, c[1] - r], [c[0] + r, c[1] + r]]
    ext = float(np.ptp(np.asarray(allxy), axis=0).max()) if allxy else 1.0
    pts = _Points(occ, 1e-9 * max(ext, 1e-300))
    tags = [occ.addCurveLoop(_loop_curves(occ, lp, pts)) for lp in loops]
    surf = occ.addPlaneSurface(tags)
    occ.synchronize()
    return surf


GMSH_ALGORITHMS = {
    # name: (description, Mesh.Algorithm, recombine options, size factor)
    "gmsh8": ("Gmsh alg. 8 + blossom full-quad", 8, {"Mesh.RecombineAll": 1, "Mesh.RecombinationAlgorithm": 3}, 1.0),
    "gmsh11": ("Gmsh alg. 11 quasi-structured (size 2d)", 11, {}, 2.0),
}


def gmsh_mesh(gmsh, doc: dict, algo: str, threads: int = 1, scale: float = 1.0) -> dict:
    """Mesh the case with Gmsh; returns points (n,2) float64, quads (m,4) / triangles (k,3) int64,
    and seconds (geometry + mesh generation + reading the mesh back). `scale` multiplies the size."""
    _, alg, extra, factor = GMSH_ALGORITHMS[algo]
    t0 = time.perf_counter()
    gmsh.clear()
    gmsh.model.add(doc.get("name", "case"))
    gmsh.option.setNumber("General.NumThreads", threads)
    gmsh.option.setNumber("Mesh.MaxNumThreads2D", threads)
    surf = build_model(gmsh, doc)
    f = gmsh.model.mesh.field.add("MathEval")
    gmsh.model.mesh.field.setString(f, "F", size_expr(doc, factor * scale))
    gmsh.model.mesh.field.setAsBackgroundMesh(f)
    for o in ("Mesh.MeshSizeFromPoints", "Mesh.MeshSizeFromCurvature", "Mesh.MeshSizeExtendFromBoundary"):
        gmsh.option.setNumber(o, 0)
    gmsh.option.setNumber("Mesh.Algorithm", alg)
    gmsh.option.setNumber("Mesh.RecombineAll", 0)
    for k, v in extra.items():
        gmsh.option.setNumber(k, v)
    gmsh.model.mesh.generate(2)
    out = read_surface_mesh(gmsh, surf)
    out["seconds"] = time.perf_counter() - t0
    return out


def read_surface_mesh(gmsh, surf: int) -> dict:
    tags, coords, _ = gmsh.model.mesh.getNodes(2, surf, includeBoundary=True)
    coords = np.asarray(coords).reshape(-1, 3)[:, :2]
    tags = np.asarray(tags, dtype=np.int64)
    lookup = np.full(int(tags.max()) + 1 if len(tags) else 1, -1, np.int64)
    lookup[tags] = np.arange(len(tags))
    cells = {3: np.zeros((0, 3), np.int64), 4: np.zeros((0, 4), np.int64)}
    etypes, _, enodes = gmsh.model.mesh.getElements(2, surf)
    for et, en in zip(etypes, enodes):
        name, _, _, nn, _, _ = gmsh.model.mesh.getElementProperties(et)
        if nn not in (3, 4):
            raise RuntimeError(f"unexpected Gmsh element type {name}")
        cells[nn] = np.concatenate([cells[nn], lookup[np.asarray(en, np.int64)].reshape(-1, nn)])
    quads, tris = cells[4], cells[3]
    used = np.unique(np.concatenate([quads.ravel(), tris.ravel()]))
    remap = np.full(len(coords), -1, np.int64)
    remap[used] = np.arange(len(used))
    return {
        "points": np.ascontiguousarray(coords[used], dtype=np.float64),
        "quads": np.ascontiguousarray(remap[quads], dtype=np.int64).reshape(-1, 4),
        "triangles": np.ascontiguousarray(remap[tris], dtype=np.int64).reshape(-1, 3),
    }


def gmsh_session(threads: int = 1):
    import gmsh

    if not gmsh.isInitialized():
        gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.Verbosity", 1)
    gmsh.option.setNumber("General.NumThreads", threads)
    return gmsh


def score(prepared, points: np.ndarray, quads: np.ndarray, triangles: np.ndarray) -> dict:
    """squarepack's own quality report of any mesh."""
    return json.loads(prepared.quality(
        np.ascontiguousarray(points, dtype=np.float64),
        np.ascontiguousarray(quads, dtype=np.int64).reshape(-1, 4),
        np.ascontiguousarray(triangles, dtype=np.int64).reshape(-1, 3),
    ))


def machine_description() -> str:
    import platform

    cpu = "?"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = "?"
    try:
        with open("/proc/meminfo") as f:
            kb = int(f.readline().split()[1])
            mem = f"{kb / 2**20:.1f} GiB"
    except OSError:
        pass
    load = "/".join(f"{x:.1f}" for x in os.getloadavg())
    return (f"{os.cpu_count()} CPUs ({cpu}), {mem} RAM, {platform.system()} {platform.release()}, "
            f"Python {platform.python_version()}; load average now {load}")


def squarepack_defaults() -> str:
    """The keyword defaults of squarepack.mesh() (the benchmarks run with them)."""
    import inspect

    import squarepack

    sig = inspect.signature(squarepack.mesh)
    keep = ("mesh", "seed", "merge", "max_iterations", "smoothing", "integrator")
    args = ", ".join(f"{k}={sig.parameters[k].default!r}" for k in keep if k in sig.parameters)
    return f"squarepack {squarepack.__version__} mesh() defaults: {args}"
