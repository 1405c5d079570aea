"""Shared helpers of the benchmarks: a case file (either format) as a Gmsh model, the worst
element of a mesh, and timing.

Geometry goes to Gmsh through OpenCASCADE with exact curves: polygon edges as lines, circles as
circles, SVG path data (parsed here: M L H V C S Q T A Z, absolute and relative) as lines, cubic and
quadratic Béziers, and circular or elliptical arcs (`occ.addCircleArc` / `occ.addEllipseArc`, both
exact). OCC's three-point arcs are ambiguous at a half turn, so an SVG arc sweeping more than 170°
is cut into equal exact pieces (extra, smooth vertices on the curve; none in the benchmark cases (cases/)).

A case of regions (`squarepack-case/2`) becomes a plane surface per region, built from its named
curves (each made once, so that regions sharing a curve share its edge) and fragmented together
into one conforming model; embedded curves and points are embedded in the surface of the region
holding them (`gmsh.model.mesh.embed`), and each region's size reaches its own surface through a
Restrict field (the smaller size on a shared curve, as squarepack packs it).

The size field goes to Gmsh as a MathEval background field: a number, or the case's expression
translated to Gmsh's MathEval syntax. MathEval (the mathex library) has `^`, sqrt exp log sin cos
tan atan abs min max and pi, but not atan2 (an unknown function aborts the whole process), so
atan2(y, x) is rewritten as 2·atan(y / (sqrt(x² + y²) + x + 10⁻³⁰⁰)) — the same angle except on
the negative x axis itself, where it gives 0 for π: mathex throws on a division by zero, which
aborts the whole process, and the 10⁻³⁰⁰ keeps the denominator off zero (next to the axis the
quotient is huge and the angle ±π, as it should be). Unary minus after `^` does not parse in
mathex, so the translation parenthesises every operand.

compare_gmsh.py runs each Gmsh meshing in a forked child process (`gmsh_mesh_isolated`), so that
a case on which Gmsh aborts is reported as a failure instead of ending the run.
"""

from __future__ import annotations

import ast
import json
import math
import os
import re
import statistics
import sys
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


def case_paths(args: Sequence[str], several_regions: bool = True) -> list[str]:
    """The case files to compare: those given, else every case in cases/. With
    `several_regions=False` the cases of several regions (format 2) are left out with a note."""
    if args:
        paths = list(args)
    else:
        d = default_case_dir()
        paths = sorted(os.path.join(d, f) for f in os.listdir(d) if f.endswith(".json"))
    if several_regions:
        return paths
    one_face = [p for p in paths if load_doc(p).get("format") != "squarepack-case/2"]
    left_out = [os.path.basename(p) for p in paths if p not in one_face]
    if left_out:
        print(f"# left out (several regions): {', '.join(left_out)}")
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

#: Added to the denominator of atan2's half-angle rewrite so that it is never exactly zero
#: (on the negative x axis), where mathex would throw and abort the process; small enough to
#: change no angle anywhere else (a denominator is at least |y|²/(2|x|) off the axis).
_ATAN2_GUARD = 1e-300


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
                return f"(2*atan(({y})/(sqrt(({x})^2+({y})^2)+({x})+{_ATAN2_GUARD!r})))"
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
    """The size of `doc` (a case, or a region of one) in MathEval syntax, times `scale`."""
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


def parse_svg_path(d: str, close: bool = True) -> list[tuple]:
    """Segments of one SVG subpath, absolute, y as given:
    ("line", p0, p1) | ("cubic", p0, c1, c2, p1) | ("quad", p0, c, p1) |
    ("arc", p0, p1, rx, ry, phi_deg, large, sweep). A loop (`close`, format 1) is closed by a
    line back to its start if it does not end there; a curve of format 2 is closed only by Z."""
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
    if close and cur is not None and start is not None and np.hypot(cur[0] - start[0], cur[1] - start[1]) > 0:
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
# Loops and regions as segments (both formats), and the corners between them

#: How many straight pieces sample a curved segment for the loop orientation, the
#: point-in-region test and the area check; these only decide signs and containment, so a
#: coarse polygon is enough.
_SAMPLES = 24


def curve_segments(curve: dict, close: bool) -> list[tuple]:
    """The segments of a format-1 loop (`close`) or of a format-2 curve, forward:
    those of `parse_svg_path`, and ("circle", center, radius) for a circle."""
    if "polygon" in curve or "polyline" in curve:
        v = [tuple(map(float, p)) for p in curve.get("polygon", curve.get("polyline"))]
        if close:
            if len(v) > 1 and v[0] == v[-1]:
                v = v[:-1]
            v = v + v[:1]
        return [("line", a, b) for a, b in zip(v[:-1], v[1:]) if a != b]
    if "circle" in curve:
        c = curve["circle"]["center"]
        return [("circle", (float(c[0]), float(c[1])), float(curve["circle"]["radius"]))]
    if "svg" in curve:
        return parse_svg_path(curve["svg"], close=close)
    raise ValueError(f"unknown curve {list(curve)}")


def reversed_segments(segs: list[tuple]) -> list[tuple]:
    """The same curve run the other way."""
    out = []
    for s in reversed(segs):
        kind = s[0]
        if kind == "line":
            out.append(("line", s[2], s[1]))
        elif kind == "cubic":
            out.append(("cubic", s[4], s[3], s[2], s[1]))
        elif kind == "quad":
            out.append(("quad", s[3], s[2], s[1]))
        elif kind == "arc":
            p0, p1, rx, ry, phi, large, sweep = s[1:]
            out.append(("arc", p1, p0, rx, ry, phi, large, not sweep))
        else:  # a circle is its own loop; its direction does not matter here
            out.append(s)
    return out


def _arc_params(s):
    p0, p1, rx, ry, phi, large, sweep = s[1:]
    return arc_center(p0, p1, rx, ry, phi, large, sweep)


def sample_segment(s: tuple, n: int = _SAMPLES) -> list[tuple]:
    """Points along a segment, its start included and its end left out."""
    kind = s[0]
    if kind == "line":
        return [s[1]]
    ts = [k / n for k in range(n)]
    if kind == "cubic":
        p0, c1, c2, p1 = s[1:]
        return [tuple((1 - t) ** 3 * np.asarray(p0) + 3 * (1 - t) ** 2 * t * np.asarray(c1)
                      + 3 * (1 - t) * t * t * np.asarray(c2) + t ** 3 * np.asarray(p1)) for t in ts]
    if kind == "quad":
        p0, c, p1 = s[1:]
        return [tuple((1 - t) ** 2 * np.asarray(p0) + 2 * (1 - t) * t * np.asarray(c) + t * t * np.asarray(p1))
                for t in ts]
    if kind == "arc":
        if s[3] == 0 or s[4] == 0:
            return [s[1]]
        c, rx, ry, phi, t1, dt = _arc_params(s)
        return [_ellipse_point(c, rx, ry, phi, t1 + dt * t) for t in ts]
    if kind == "circle":
        c, r = s[1], s[2]
        return [(c[0] + r * math.cos(2 * math.pi * k / (4 * n)), c[1] + r * math.sin(2 * math.pi * k / (4 * n)))
                for k in range(4 * n)]
    raise ValueError(kind)


def _tangents(s: tuple) -> tuple[np.ndarray, np.ndarray]:
    """Unit tangents of a segment at its start and at its end, in its direction."""
    kind = s[0]
    if kind == "line":
        t0 = t1 = np.subtract(s[2], s[1])
    elif kind in ("cubic", "quad"):
        pts = [np.asarray(q, float) for q in s[1:]]
        t0 = next((q - pts[0] for q in pts[1:] if np.hypot(*(q - pts[0])) > 0), pts[-1] - pts[0])
        t1 = next((pts[-1] - q for q in reversed(pts[:-1]) if np.hypot(*(pts[-1] - q)) > 0), pts[-1] - pts[0])
    elif kind == "arc":
        if s[3] == 0 or s[4] == 0:
            t0 = t1 = np.subtract(s[2], s[1])
        else:
            c, rx, ry, phi, ta, dt = _arc_params(s)
            cp, sp = math.cos(phi), math.sin(phi)

            def d(t):
                x, y = -rx * math.sin(t), ry * math.cos(t)
                return np.array([cp * x - sp * y, sp * x + cp * y]) * math.copysign(1.0, dt)

            t0, t1 = d(ta), d(ta + dt)
    else:
        raise ValueError(kind)
    return t0 / np.hypot(*t0), t1 / np.hypot(*t1)


def _signed_area(poly: list[tuple]) -> float:
    a = np.asarray(poly, float)
    x, y = a[:, 0], a[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def region_loops(doc: dict) -> list[tuple[str, list[list[tuple]]]]:
    """Each region as (name, [outer loop, hole loops...]), every loop a list of segments
    oriented with its region on the left (outer loops counter-clockwise, holes clockwise).
    A case of one face is the one region "domain"."""
    if doc.get("format") == "squarepack-case/2":
        curves = {k: curve_segments(v, close=False) for k, v in doc["curves"].items()}

        def loop(names):
            segs = []
            for nm in names:
                segs += reversed_segments(curves[nm[1:]]) if nm.startswith("-") else curves[nm]
            return segs

        raw = [(r["name"], [loop(r["outer"])] + [loop(h) for h in r.get("holes", [])]) for r in doc["regions"]]
    else:
        dom = doc["domain"]
        raw = [("domain", [curve_segments(lp, close=True) for lp in [dom["outer"]] + list(dom.get("holes", []))])]
    out = []
    for name, loops in raw:
        fixed = []
        for k, segs in enumerate(loops):
            area = _signed_area([p for s in segs for p in sample_segment(s)])
            fixed.append(segs if (area > 0) == (k == 0) else reversed_segments(segs))
        out.append((name, fixed))
    return out


def region_polygons(doc: dict) -> list[tuple[str, list[np.ndarray]]]:
    """Each region's loops as sampled polygons (for point-in-region tests)."""
    return [(name, [np.asarray([p for s in segs for p in sample_segment(s)], float) for segs in loops])
            for name, loops in region_loops(doc)]


def _inside(polys: list[np.ndarray], p) -> bool:
    """Even-odd test of a point against a region's loops."""
    x, y = p
    inside = False
    for a in polys:
        xa, ya = a[:, 0], a[:, 1]
        xb, yb = np.roll(xa, -1), np.roll(ya, -1)
        cross = (ya > y) != (yb > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xs = xa + (y - ya) * (xb - xa) / (yb - ya)
        inside ^= bool(np.count_nonzero(cross & (x < xs)) % 2)
    return inside


def region_of_point(doc: dict, p) -> Optional[str]:
    """The name of the region holding the point (None if none does)."""
    for name, polys in region_polygons(doc):
        if _inside(polys, p):
            return name
    return None


def corners(doc: dict) -> list[tuple[tuple[float, float], float, str]]:
    """The corners of every region: (point, interior angle in degrees, region name) at each
    joint of its loops where the boundary turns (more than 0.01°), interface corners included."""
    out = []
    for name, loops in region_loops(doc):
        for segs in loops:
            if len(segs) == 1 and segs[0][0] == "circle":
                continue
            for a, b in zip(segs, segs[1:] + segs[:1]):
                _, t_in = _tangents(a)
                t_out, _ = _tangents(b)
                turn = math.degrees(math.atan2(t_in[0] * t_out[1] - t_in[1] * t_out[0], float(t_in @ t_out)))
                if abs(turn) > 0.01:
                    out.append(((float(b[1][0]), float(b[1][1])), 180.0 - turn, name))
    return out


def named_curves(doc: dict) -> dict[str, list[tuple]]:
    """Every curve of the case by name, as segments: a format-2 case's named curves (embedded
    ones included), a format-1 case's loops as `outer`, `hole_1`, … (squarepack's loop names)."""
    if doc.get("format") == "squarepack-case/2":
        return {k: curve_segments(v, close=False) for k, v in doc["curves"].items()}
    dom = doc["domain"]
    loops = [dom["outer"]] + list(dom.get("holes", []))
    return {("outer" if k == 0 else f"hole_{k}"): curve_segments(lp, close=True) for k, lp in enumerate(loops)}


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


def _occ_curves(occ, segs: list[tuple], pts: _Points) -> list[int]:
    """OCC curves of the segments, exact (lines, circles, Béziers, circular and elliptic arcs)."""
    curves, temp = [], []
    for s in segs:
        kind = s[0]
        if kind == "line":
            curves.append(occ.addLine(pts.get(s[1]), pts.get(s[2])))
        elif kind == "spline":
            ids = [pts.get(q) for q in s[1]]
            temp += ids[1:-1]
            curves.append(occ.addSpline(ids))
        elif kind == "circle":
            c, r = s[1], s[2]
            curves.append(occ.addCircle(c[0], c[1], 0.0, r))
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


def _smooth_runs_as_splines(segs: list[tuple], corners) -> list[tuple]:
    """A sampled outline (a polygon whose vertices turn by less than the feature angle) to Gmsh
    as squarepack takes it: each run of lines between corners becomes one spline through their
    vertices, as a Gmsh user does with an airfoil's coordinates. Left as lines, every short side
    is a curve of its own and blossom full-quad recombination fails on them ("1D mesh cannot be
    divided by 2")."""
    if corners == "all" or len(segs) < 3 or any(sg[0] != "line" for sg in segs):
        return segs
    n, limit = len(segs), math.radians(float(corners))

    def turn(a, b):
        u = (a[2][0] - a[1][0], a[2][1] - a[1][1])
        v = (b[2][0] - b[1][0], b[2][1] - b[1][1])
        return abs(math.atan2(u[0] * v[1] - u[1] * v[0], u[0] * v[0] + u[1] * v[1]))

    corner = [turn(segs[i - 1], segs[i]) > limit for i in range(n)]  # at the start of segs[i]
    if not any(corner):
        return segs  # a closed spline would need a periodic curve; leave a cornerless loop as lines
    first = corner.index(True)
    runs, run = [], []
    for k in range(n):
        i = (first + k) % n
        if corner[i] and run:
            runs.append(run)
            run = []
        run.append(segs[i])
    runs.append(run)
    out = []
    for run in runs:
        if len(run) == 1:
            out.append(run[0])
        else:
            out.append(("spline", [sg[1] for sg in run] + [run[-1][2]]))
    return out


def _extent(doc: dict) -> float:
    pts = np.concatenate([poly for _, polys in region_polygons(doc) for poly in polys])
    return float(np.ptp(pts, axis=0).max()) if len(pts) else 1.0


class GmshModel:
    """A case in the current Gmsh model: `regions` maps each region's name ("domain" for a case
    of one face) to its surface tags; `embedded` maps a region's name to the tags of the curves
    (dim 1) and points (dim 0) embedded in it, as (dim, tag) pairs."""

    def __init__(self, regions: dict[str, list[int]], embedded: dict[str, list[tuple[int, int]]]) -> None:
        self.regions, self.embedded = regions, embedded


def build_model(gmsh, doc: dict) -> GmshModel:
    """The case in the current model through OCC. A case of one face is one plane surface. A
    case of regions (format 2) is a plane surface per region built from its named curves, each
    curve made once so that two regions sharing it share its OCC edge; the surfaces are then
    fragmented together so that Gmsh sees one conforming model (an interface is one curve
    bounding two surfaces). Embedded curves and points are added after the fragment and
    embedded (`gmsh.model.mesh.embed`) in the region that holds them."""
    occ = gmsh.model.occ
    tol = 1e-9 * max(_extent(doc), 1e-300)
    pts = _Points(occ, tol)
    loops_of = region_loops(doc)
    if doc.get("format") != "squarepack-case/2":
        (_, loops), = loops_of
        corners = doc.get("domain", {}).get("corners", 30)
        loops = [_smooth_runs_as_splines(segs, corners) for segs in loops]
        surf = occ.addPlaneSurface([occ.addCurveLoop(_occ_curves(occ, segs, pts)) for segs in loops])
        occ.synchronize()
        return GmshModel({"domain": [surf]}, {})
    tags = {k: _occ_curves(occ, curve_segments(v, close=False), pts)
            for k, v in doc["curves"].items() if k not in doc.get("embedded", {}).get("curves", [])}
    surfaces = []
    for r in doc["regions"]:
        wires = []
        for names in [r["outer"]] + list(r.get("holes", [])):
            ids = []
            for nm in names:
                ids += list(reversed(tags[nm[1:]])) if nm.startswith("-") else tags[nm]
            wires.append(occ.addCurveLoop(ids))
        surfaces.append(occ.addPlaneSurface(wires))
    if len(surfaces) > 1:  # OCC's fragment of a single shape returns nothing
        _, children = occ.fragment([(2, s) for s in surfaces], [])
    else:
        children = [[(2, surfaces[0])]]
    regions = {r["name"]: [t for d, t in kids if d == 2] for r, kids in zip(doc["regions"], children)}
    emb = doc.get("embedded", {})
    epts = _Points(occ, tol)
    found: dict[str, list[tuple[int, int]]] = {}
    for nm in emb.get("curves", []):
        segs = curve_segments(doc["curves"][nm], close=False)
        where = region_of_point(doc, sample_segment(segs[0])[0])  # a point on the curve
        found.setdefault(where, []).extend((1, t) for t in _occ_curves(occ, segs, epts))
    for nm, p in emb.get("points", {}).items():
        found.setdefault(region_of_point(doc, p), []).append((0, occ.addPoint(float(p[0]), float(p[1]), 0.0)))
    occ.synchronize()
    for where, ents in found.items():
        if where is None or len(regions.get(where, [])) != 1:
            raise RuntimeError(f"embedded entities {ents}: not inside one surface of one region ({where})")
        for dim in (1, 0):
            ids = [t for d, t in ents if d == dim]
            if ids:
                gmsh.model.mesh.embed(dim, ids, 2, regions[where][0])
    return GmshModel(regions, found)


GMSH_ALGORITHMS = {
    # name: (description, Mesh.Algorithm, recombine options, size factor)
    "gmsh8": ("Gmsh alg. 8 + blossom full-quad", 8, {"Mesh.RecombineAll": 1, "Mesh.RecombinationAlgorithm": 3}, 1.0),
    "gmsh8qd": ("Gmsh alg. 8 + blossom quad-dominant", 8, {"Mesh.RecombineAll": 1, "Mesh.RecombinationAlgorithm": 1}, 1.0),
    "gmsh11": ("Gmsh alg. 11 quasi-structured (size 2d)", 11, {}, 2.0),
}


def _size_field(gmsh, doc: dict, model: GmshModel, scale: float) -> int:
    """The background size field. A case of one face: its size as one MathEval field. A case
    of regions: each region's size (its own, else the case's) as a MathEval field restricted
    to its surfaces, their boundary curves and points and what is embedded in it, and the
    minimum of those, so that a curve two regions share is meshed at the smaller of their
    sizes, as squarepack packs it."""
    field = gmsh.model.mesh.field
    if doc.get("format") != "squarepack-case/2":
        f = field.add("MathEval")
        field.setString(f, "F", size_expr(doc, scale))
        return f
    restricted = []
    for r in doc["regions"]:
        surfs = model.regions[r["name"]]
        f = field.add("MathEval")
        field.setString(f, "F", size_expr({"size": r.get("size", doc["size"])}, scale))
        bnd = gmsh.model.getBoundary([(2, s) for s in surfs], combined=False, oriented=False)
        curves = sorted({abs(t) for _, t in bnd} | {t for d, t in model.embedded.get(r["name"], []) if d == 1})
        down = gmsh.model.getBoundary([(1, c) for c in curves], combined=False, oriented=False) if curves else []
        points = sorted({abs(t) for _, t in down} | {t for d, t in model.embedded.get(r["name"], []) if d == 0})
        g = field.add("Restrict")
        field.setNumber(g, "InField", f)
        field.setNumbers(g, "SurfacesList", surfs)
        field.setNumbers(g, "CurvesList", curves)
        field.setNumbers(g, "PointsList", points)
        restricted.append(g)
    m = field.add("Min")
    field.setNumbers(m, "FieldsList", restricted)
    return m


def gmsh_mesh(gmsh, doc: dict, algo: str, threads: int = 1, scale: float = 1.0) -> dict:
    """Mesh the case with Gmsh; returns points (n,2) float64, quads (m,4) / triangles (k,3) int64,
    element_region (the region index of each element, quads first, in the case's region order),
    region_names, and seconds (geometry + mesh generation + reading the mesh back). `scale`
    multiplies the size."""
    t0 = time.perf_counter()
    model = gmsh_generate(gmsh, doc, algo, threads, scale)
    out = read_mesh(gmsh, model)
    out["seconds"] = time.perf_counter() - t0
    return out


def gmsh_generate(gmsh, doc: dict, algo: str, threads: int = 1, scale: float = 1.0) -> "GmshModel":
    """The case's geometry and size field in a fresh Gmsh model, meshed with `algo`
    (`generate(2)`); the mesh stays in Gmsh, to read back or write."""
    _, alg, extra, factor = GMSH_ALGORITHMS[algo]
    gmsh.clear()
    gmsh.model.add(doc.get("name", "case"))
    gmsh.option.setNumber("General.NumThreads", threads)
    gmsh.option.setNumber("Mesh.MaxNumThreads2D", threads)
    model = build_model(gmsh, doc)
    gmsh.model.mesh.field.setAsBackgroundMesh(_size_field(gmsh, doc, model, factor * scale))
    for o in ("Mesh.MeshSizeFromPoints", "Mesh.MeshSizeFromCurvature", "Mesh.MeshSizeExtendFromBoundary"):
        gmsh.option.setNumber(o, 0)
    gmsh.option.setNumber("Mesh.Algorithm", alg)
    gmsh.option.setNumber("Mesh.RecombineAll", 0)
    for k, v in extra.items():
        gmsh.option.setNumber(k, v)
    gmsh.model.mesh.generate(2)
    return model


def gmsh_mesh_isolated(doc: dict, algo: str, threads: int = 1, scale: float = 1.0) -> dict:
    """`gmsh_mesh` in a forked child process: a Gmsh that aborts (an uncaught C++ exception, a
    crash) on a case raises RuntimeError here instead of ending the caller. The seconds are the
    child's own (geometry + generate + read-back), as `gmsh_mesh` measures them."""
    return isolated(lambda: gmsh_mesh(gmsh_session(threads), doc, algo, threads, scale))


def isolated(fn, *args):
    """fn(*args) in a forked child process, its result sent back: a Gmsh that aborts there (an
    uncaught C++ exception, a crash) raises RuntimeError here instead of ending the caller."""
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)

    def work() -> None:
        try:
            send.send(("ok", fn(*args)))
        except Exception as e:  # noqa: BLE001 - the parent reports it
            send.send(("error", f"{type(e).__name__}: {e}"))

    child = ctx.Process(target=work)
    child.start()
    send.close()
    try:
        status, out = receive.recv()
    except EOFError:
        status, out = "died", None
    child.join()
    if status == "ok":
        return out
    if status == "error":
        raise RuntimeError(out)
    raise RuntimeError(f"Gmsh ended the process (exit code {child.exitcode})")


def read_mesh(gmsh, model: GmshModel) -> dict:
    """The 2D elements of every surface of the model, over the nodes they use (nodes shared
    between surfaces once). Each surface's elements are turned counter-clockwise if the
    surface's total signed area is negative (an OCC face may face −z); single elements are
    left as Gmsh made them."""
    tags, coords, _ = gmsh.model.mesh.getNodes()
    coords = np.asarray(coords).reshape(-1, 3)[:, :2]
    tags = np.asarray(tags, dtype=np.int64)
    lookup = np.full(int(tags.max()) + 1 if len(tags) else 1, -1, np.int64)
    lookup[tags] = np.arange(len(tags))
    cells = {3: [], 4: []}
    for k, surfs in enumerate(model.regions.values()):
        for surf in surfs:
            mine = {3: np.zeros((0, 3), np.int64), 4: np.zeros((0, 4), np.int64)}
            etypes, _, enodes = gmsh.model.mesh.getElements(2, surf)
            for et, en in zip(etypes, enodes):
                name, _, _, nn, _, _ = gmsh.model.mesh.getElementProperties(et)
                if nn not in (3, 4):
                    raise RuntimeError(f"unexpected Gmsh element type {name}")
                mine[nn] = np.concatenate([mine[nn], lookup[np.asarray(en, np.int64)].reshape(-1, nn)])
            area = sum(float(cell_areas(coords, c).sum()) for c in mine.values())
            for nn, c in mine.items():
                cells[nn].append((k, c[:, ::-1] if area < 0 else c))
    quads = np.concatenate([c for _, c in cells[4]] or [np.zeros((0, 4), np.int64)])
    tris = np.concatenate([c for _, c in cells[3]] or [np.zeros((0, 3), np.int64)])
    region = np.concatenate([np.full(len(c), k, np.int64) for k, c in [*cells[4], *cells[3]]]
                            or [np.zeros(0, np.int64)])
    used = np.unique(np.concatenate([quads.ravel(), tris.ravel()]))
    remap = np.full(len(coords), -1, np.int64)
    remap[used] = np.arange(len(used))
    return {
        "points": np.ascontiguousarray(coords[used], dtype=np.float64),
        "quads": np.ascontiguousarray(remap[quads], dtype=np.int64).reshape(-1, 4),
        "triangles": np.ascontiguousarray(remap[tris], dtype=np.int64).reshape(-1, 3),
        "element_region": region,
        "region_names": list(model.regions),
    }


def cell_areas(points: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """Signed areas (shoelace) of polygons given as rows of node indices."""
    if len(cells) == 0:
        return np.zeros(0)
    x, y = points[cells, 0], points[cells, 1]
    return 0.5 * np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)


# ----------------------------------------------------------------------------------------------
# The worst element of a mesh, and where it is

#: Issue 15's quality floor: every all-quad element's scaled Jacobian at least FLOOR, except the
#: elements at a domain corner sharper than SHARP_CORNER_DEG, which need SHARP_FACTOR·sin(angle)
#: (a corner of angle θ forces a corner angle of at most θ on the element there).
FLOOR = 0.5
SHARP_CORNER_DEG = 60.0
SHARP_FACTOR = 0.9

#: A mesh node is at a geometric corner within this share of the domain's extent (both meshers
#: put a node on every corner; the tolerance only absorbs rounding).
_AT_CORNER = 1e-6

#: A mesh node is on a curve within this share of its quad's longest side. The curves are
#: measured as polylines of _FINE pieces per segment, whose chords stay within 2·10⁻⁵ of the
#: curve for every curve in cases/ (a circle of radius r: r·(1 − cos(π / (4·_FINE)))), while a
#: node one element away is at least 10⁻¹ of a side off it.
_ON_CURVE = 1e-3
_FINE = 256


def scaled_jacobians(points: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """Each quad's scaled Jacobian (the smallest sin of its corner angles, in the mesh's
    orientation: the sign of its total area), as squarepack's quality module defines it."""
    if len(quads) == 0:
        return np.zeros(0)
    p = points[quads]  # (m, 4, 2)
    u = np.roll(p, -1, axis=1) - p
    w = np.roll(p, 1, axis=1) - p
    cross = u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]
    norm = np.hypot(u[..., 0], u[..., 1]) * np.hypot(w[..., 0], w[..., 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(norm > 0, cross / norm, -1.0)
    sign = 1.0 if cell_areas(points, quads).sum() >= 0 else -1.0
    return (sign * s).min(axis=1)


def worst_element(doc: dict, points: np.ndarray, quads: np.ndarray,
                  element_region: Optional[np.ndarray] = None,
                  region_names: Optional[Sequence[str]] = None) -> dict:
    """The mesh's worst quad and the count of quads below the floors: min (the smallest
    scaled Jacobian), where (its centroid), corner (the angle of the geometric corner it has
    a node on, in its own region, if any), curves (the named curves or loops it has a node
    on), below_half (quads under FLOOR), below_floor (quads
    under their floor: FLOOR, or SHARP_FACTOR·sin θ at a corner θ < SHARP_CORNER_DEG)."""
    points = np.asarray(points, float)
    quads = np.asarray(quads, np.int64).reshape(-1, 4)
    sj = scaled_jacobians(points, quads)
    if len(sj) == 0:
        return {"min": None, "where": None, "corner": None, "curves": [], "below_half": 0, "below_floor": 0, "quads": 0}
    cs = corners(doc)
    tol = _AT_CORNER * max(_extent(doc), 1e-300)
    names = list(region_names or [])
    region = None
    if element_region is not None and names:
        region = np.asarray(element_region, np.int64)[: len(quads)]
    angle = np.full(len(quads), np.inf)  # the sharpest corner each quad has a node on
    for (cx, cy), a, rname in cs:
        at = np.flatnonzero(np.hypot(points[:, 0] - cx, points[:, 1] - cy) <= tol)
        if len(at) == 0:
            continue
        touch = np.isin(quads, at).any(axis=1)
        if region is not None and rname in names:
            touch &= region == names.index(rname)
        angle[touch] = np.minimum(angle[touch], a)
    floor = np.where(angle < SHARP_CORNER_DEG,
                     SHARP_FACTOR * np.sin(np.radians(np.minimum(angle, 180.0))), FLOOR)
    k = int(np.argmin(sj))
    corner_xy = points[quads[k]]
    c = corner_xy.mean(axis=0)
    side = float(np.hypot(*(np.roll(corner_xy, -1, axis=0) - corner_xy).T).max())
    on = [nm for nm, segs in named_curves(doc).items()
          if _distance_to(segs, corner_xy).min() <= _ON_CURVE * side]
    return {
        "min": float(sj[k]),
        "where": (float(c[0]), float(c[1])),
        "corner": None if not np.isfinite(angle[k]) else float(angle[k]),
        "curves": on,
        "below_half": int(np.count_nonzero(sj < FLOOR)),
        "below_floor": int(np.count_nonzero(sj < floor - 1e-12)),
        "quads": int(len(quads)),
    }


def _distance_to(segs: list[tuple], pts: np.ndarray) -> np.ndarray:
    """Each point's distance to the curve made of the segments (as a fine polyline)."""
    poly = [p for s in segs for p in sample_segment(s, _FINE)]
    if segs[0][0] == "circle":
        poly.append(poly[0])
    else:
        poly.append(segs[-1][2] if segs[-1][0] in ("line", "arc") else segs[-1][-1])
    a = np.asarray(poly, float)
    p0, d = a[:-1], np.diff(a, axis=0)
    dd = np.maximum((d * d).sum(axis=1), 1e-300)
    out = np.empty(len(pts))
    for i, q in enumerate(np.asarray(pts, float)):
        t = np.clip(((q - p0) * d).sum(axis=1) / dd, 0.0, 1.0)
        out[i] = np.hypot(*(p0 + t[:, None] * d - q).T).min()
    return out


def where_text(w: dict) -> str:
    """A worst element's place in a few words: its centroid, and the corner it sits at or
    else the curves it has a node on."""
    if w.get("where") is None:
        return "-"
    x, y = w["where"]
    at = "" if w["corner"] is None else f", at a {w['corner']:.0f}° corner"
    on = "" if w["corner"] is not None or not w.get("curves") else ", on " + ", ".join(w["curves"])
    return f"({x:.2f}, {y:.2f}){at}{on}"


def gmsh_session(threads: int = 1):
    import gmsh

    if not gmsh.isInitialized():
        gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.Verbosity", 1)
    gmsh.option.setNumber("General.NumThreads", threads)
    return gmsh


#: A unit square meshed once before a comparison's runs, so that Gmsh's first-use costs
#: (OpenCASCADE and the mesher setting themselves up, about 0.1 s measured) are paid outside the
#: timings, and by the parent before it forks the isolated runs.
WARM_UP = {"domain": {"outer": {"polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]}}, "size": 0.25}


def warm_session():
    """A single-threaded Gmsh session that has meshed `WARM_UP`, or None (the reason printed)
    when Gmsh is not installed."""
    try:
        import gmsh  # noqa: F401
    except ImportError:
        print("Gmsh is not installed: pip install .[bench]  (or pip install gmsh)", file=sys.stderr)
        return None
    gmsh = gmsh_session(threads=1)
    gmsh_mesh(gmsh, WARM_UP, "gmsh8", threads=1)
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
