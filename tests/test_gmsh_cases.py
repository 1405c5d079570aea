"""The benchmarks' Gmsh side on a case of regions (benchmarks/gmsh_cases.py): plate_inclusion goes
to Gmsh as two surfaces sharing the circle, each meshed at its own size, and the mesh covers the
case, conforming across the circle, as squarepack's quality module checks.

    pytest tests/test_gmsh_cases.py     # a few seconds; needs gmsh (installed by .ci/run)
"""

from __future__ import annotations

import os
import sys

import numpy as np

import squarepack

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, os.path.join(ROOT, "benchmarks"))

import gmsh_cases as G  # noqa: E402


def test_gmsh_meshes_plate_inclusion_as_two_conforming_surfaces() -> None:
    path = os.path.join(ROOT, "cases", "plate_inclusion.json")
    doc = G.load_doc(path)
    gmsh = G.gmsh_session(threads=1)
    try:
        m = G.gmsh_mesh(gmsh, doc, "gmsh8")
    finally:
        gmsh.finalize()  # other tests initialise Gmsh their own way
    assert m["region_names"] == ["matrix", "inclusion"]
    per_region = np.bincount(m["element_region"], minlength=2)
    assert (per_region > 0).all() and per_region.sum() == len(m["quads"]) + len(m["triangles"])
    prepared = squarepack.prepare(squarepack.load_case(path))
    area = G.cell_areas(m["points"], m["quads"]).sum() + G.cell_areas(m["points"], m["triangles"]).sum()
    assert abs(area - prepared.area) < 1e-3 * prepared.area
    # the circle is shared: its nodes belong to elements of both regions
    on_circle = np.flatnonzero(np.abs(np.hypot(m["points"][:, 0] - 1, m["points"][:, 1] - 0.5) - 0.25) < 1e-9)
    assert len(on_circle) > 20
    quads_at = np.isin(m["quads"], on_circle).any(axis=1)
    assert set(m["element_region"][: len(m["quads"])][quads_at]) == {0, 1}
    # each region at its own size: the inclusion (0.03) is finer than the matrix (0.06)
    density = per_region / np.array([prepared.area - np.pi * 0.25**2, np.pi * 0.25**2])
    assert density[1] > 2 * density[0]
    report = G.score(prepared, m["points"], m["quads"], m["triangles"])
    assert report["valid"], report["problems"]
    worst = G.worst_element(doc, m["points"], m["quads"], m["element_region"], m["region_names"])
    assert abs(worst["min"] - report["scaled_jacobian_min"]) < 1e-9
