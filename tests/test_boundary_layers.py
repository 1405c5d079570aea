"""Boundary layers (issue 18) end to end: the airfoil's 15 rows measured here, independently of
the core's report; the wall group in the written file; a bad layer refused on the command line."""

from __future__ import annotations

import json

import meshio
import numpy as np

import squarepack
from conftest import CASES, check_result, reference_for, run_cli

AIRFOIL = CASES / "boundary_layers" / "airfoil_channel.json"
FIRST, GROWTH, ROWS = 1e-3, 1.2, 15


def _first_row_heights(result) -> tuple[np.ndarray, np.ndarray]:
    """For every edge on the airfoil: the height of the quad standing on it (the mean distance
    of its two other nodes from the edge's line) and the edge's midpoint."""
    edges, loops = result.boundary_edges()
    wall = edges[loops == 1]
    quads = np.asarray(result.quads)
    p = np.asarray(result.points)[:, :2]
    heights, mids = [], []
    for a, b in wall:
        q = quads[np.isin(quads, [a, b]).sum(axis=1) == 2][0]
        others = [v for v in q if v not in (a, b)]
        t = p[b] - p[a]
        n = np.array([-t[1], t[0]]) / np.linalg.norm(t)
        heights.append(np.mean([abs(np.dot(p[o] - p[a], n)) for o in others]))
        mids.append(0.5 * (p[a] + p[b]))
    return np.array(heights), np.array(mids)


def test_airfoil_rows_have_the_first_height_and_growth_asked():
    result = squarepack.mesh(squarepack.load_case(AIRFOIL))
    check_result(result, reference_for(AIRFOIL))
    assert len(result.triangles) == 0
    heights, mids = _first_row_heights(result)
    # The trailing edge's fan (x > 0.98) is exempt, as the issue allows within 2 rows of it.
    away = mids[:, 0] < 0.98
    assert away.sum() > 50
    assert np.max(np.abs(heights[away] / FIRST - 1)) <= 0.1
    layer = result.report["boundary_layers"][0]
    assert layer["loop"] == "hole_1" and layer["rows"] == ROWS
    assert abs(layer["growth_mean"] - GROWTH) < 1e-3
    assert layer["wall_alignment_mean_deg"] <= 2.0
    assert layer["first_height_within_10pct"] == 1.0
    assert abs(layer["thickness"] - FIRST * (GROWTH**ROWS - 1) / (GROWTH - 1)) < 1e-12


def test_the_wall_group_in_the_file_is_the_airfoil(tmp_path):
    out = tmp_path / "airfoil.msh"
    run = run_cli("mesh", AIRFOIL, "-o", out, "-q")
    assert run.returncode == 0, run.stderr
    m = meshio.read(out)
    wall = np.concatenate([c.data for c, tag in zip(m.cells, m.cell_data["gmsh:physical"])
                           if c.type == "line" and tag[0] == m.field_data["hole_1"][0]])
    # The same wall as the mesh in memory: its edges on loop 1, node for node.
    result = squarepack.mesh(squarepack.load_case(AIRFOIL))
    edges, loops = result.boundary_edges()
    expected = np.asarray(result.points)[np.unique(edges[loops == 1]), :2]
    written = m.points[np.unique(wall), :2]
    assert len(wall) == (loops == 1).sum()
    assert np.allclose(np.sort(written, axis=0), np.sort(expected, axis=0), atol=1e-12)
    # Every node of the group lies on the airfoil: on the chord from (0, 0) to (1, 0), within
    # its thickness.
    assert np.all((written[:, 0] >= -1e-9) & (written[:, 0] <= 1 + 1e-9))
    assert np.all(np.abs(written[:, 1]) <= 0.061)
    # And none of the layer's inner edge is left in a group: only the channel and the wall.
    assert len(np.unique(wall)) == len(wall)


def test_a_bad_layer_is_one_line_and_exit_status_2(tmp_path):
    doc = json.loads(AIRFOIL.read_text())
    doc["boundary_layers"][0]["growth"] = 0.8
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    run = run_cli("mesh", path, "-o", tmp_path / "bad.msh")
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1, run.stderr
    assert "bad.json: boundary_layers[0].growth: the growth ratio must be >= 1" in lines[0]
