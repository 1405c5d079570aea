"""A shapely MultiPolygon as the named curves and regions of a `squarepack-case/2` document.

Touching parts share the boundary where they touch: every ring is first split at the vertices
of the other rings that lie on its sides (a T-junction), then each ring is cut into curves
wherever the set of parts beside its sides changes, so a run of sides two parts share is one
curve used by both (backwards by one of them), and a run only one part has is a curve of the
outer boundary.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

from ._core import InputError

#: A vertex of another ring closer than this to a side (relative to the geometry's extent)
#: lies on it, and splits it.
ON_SIDE_REL = 1e-9


def regions_document(multi: Any, names: Optional[list[str]] = None) -> tuple[dict, list]:
    """The ``curves`` and ``regions`` of a format-2 document for the parts of ``multi``
    (regions named ``names``, else ``region_1``, ``region_2``, ...)."""
    parts = list(multi.geoms)
    if names is None:
        names = [f"region_{k + 1}" for k in range(len(parts))]
    if len(names) != len(parts) or len(set(names)) != len(names):
        raise InputError(f"regions: {len(parts)} parts need as many distinct names, got {names}")
    rings: list[list[tuple[float, float]]] = []
    owner: list[int] = []
    for k, part in enumerate(parts):
        if part.is_empty:
            raise InputError(f"regions: part {k} ({names[k]}) is empty")
        for ring in [part.exterior, *part.interiors]:
            pts = [tuple(map(float, p[:2])) for p in ring.coords]
            if pts and pts[0] == pts[-1]:
                pts.pop()
            if len(pts) < 3:
                raise InputError(f"regions: part {k} ({names[k]}) has a ring of fewer than 3 points")
            rings.append(pts)
            owner.append(k)
    everything = np.array([p for r in rings for p in r])
    tol = ON_SIDE_REL * float(np.ptp(everything, axis=0).max())
    vertices = list(dict.fromkeys(p for r in rings for p in r))
    rings = [_split_at(r, vertices, tol) for r in rings]
    # The parts beside each side (a side is a sorted vertex pair).
    beside: dict[tuple, set[int]] = {}
    for r, k in zip(rings, owner, strict=True):
        for a, b in _sides(r):
            beside.setdefault(_key(a, b), set()).add(k)
    curves: dict[str, dict] = {}
    by_sides: dict[frozenset, tuple[str, tuple]] = {}
    loops: list[list[str]] = []
    for r in rings:
        runs = _runs(r, beside)
        loop = []
        for run in runs:
            sides = frozenset(_key(a, b) for a, b in zip(run, run[1:]))
            if sides in by_sides:
                name, first = by_sides[sides]
                loop.append(name if run[0] == first[0] and run[1] == first[1] else f"-{name}")
                continue
            name = f"curve_{len(curves) + 1}"
            curves[name] = {"polyline": [list(p) for p in run]}
            by_sides[sides] = (name, tuple(run))
            loop.append(name)
        loops.append(loop)
    regions: list[dict] = [{"name": n, "outer": None, "holes": []} for n in names]
    for loop, k in zip(loops, owner, strict=True):
        if regions[k]["outer"] is None:
            regions[k]["outer"] = loop
        else:
            regions[k]["holes"].append(loop)
    return curves, regions


def _key(a: tuple, b: tuple) -> tuple:
    return (a, b) if a <= b else (b, a)


def _sides(ring: list) -> list[tuple]:
    return list(zip(ring, ring[1:] + ring[:1]))


def _split_at(ring: list, vertices: list, tol: float) -> list:
    """The ring with every vertex of `vertices` that lies inside one of its sides inserted."""
    out = []
    for a, b in _sides(ring):
        out.append(a)
        pa, pb = np.array(a), np.array(b)
        d = pb - pa
        length2 = float(d @ d)
        on = []
        for v in vertices:
            if v == a or v == b:
                continue
            t = float((np.array(v) - pa) @ d) / length2
            if 0.0 < t < 1.0 and float(np.linalg.norm(pa + t * d - np.array(v))) <= tol:
                on.append((t, v))
        out.extend(v for _, v in sorted(on))
    return out


def _runs(ring: list, beside: dict) -> list[list]:
    """The ring cut into runs of sides with the same parts beside them, each a vertex list;
    one closed run (first vertex repeated at its end) when nothing changes around it."""
    sides = _sides(ring)
    owners = [frozenset(beside[_key(a, b)]) for a, b in sides]
    n = len(sides)
    cuts = [i for i in range(n) if owners[i] != owners[i - 1]]
    if not cuts:
        return [ring + ring[:1]]
    runs = []
    for j, start in enumerate(cuts):
        end = cuts[(j + 1) % len(cuts)]
        count = (end - start) % n or n
        runs.append([sides[(start + m) % n][0] for m in range(count)] + [sides[(start + count - 1) % n][1]])
    return runs
