"""Corners by angle: a polygon vertex is a corner only where the boundary turns by more than the
case's feature angle (`corners`, default 30°), so an outline given as sampled coordinates
meshes as the smooth curve it samples; `corners="all"` makes every vertex a corner."""

from __future__ import annotations

import json

import numpy as np
import pytest

import squarepack
from conftest import case_file, check_result, run_cli, segments_distance
from squarepack import InputError

#: The channel of cases/airfoil_channel.json, whose airfoil is a smooth Bézier path.
CHANNEL = [[-1, -1], [3, -1], [3, 1], [-1, 1]]
SIZE = "min(0.12, 0.008 + 0.15*sqrt(max(0, max(-x, x - 1))^2 + y^2))"

#: Points per surface of the sampled airfoil (the outline has 2·N − 2 of them).
N_SURFACE = 76


def naca0012(n: int = N_SURFACE, chord: float = 1.0) -> np.ndarray:
    """NACA 0012 by the 4-digit thickness formula, closed trailing edge (the 0.1036
    coefficient), cosine spacing: from the trailing edge over the upper surface to the nose and
    back under it, each point once."""
    beta = np.linspace(0.0, np.pi, n)
    x = 0.5 * (1.0 - np.cos(beta))
    t = 0.12
    y = 5 * t * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 - 0.1036 * x**4)
    upper = np.column_stack([x, y])[::-1]  # x from 1 to 0
    lower = np.column_stack([x, -y])[1:-1]  # x from 0 to 1, without the nose and the tail
    return chord * np.vstack([upper, lower])


def turns_deg(pts: np.ndarray) -> np.ndarray:
    """How far the outline turns at each vertex (degrees)."""
    a = pts - np.roll(pts, 1, axis=0)
    b = np.roll(pts, -1, axis=0) - pts
    return np.degrees(np.abs(np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], (a * b).sum(axis=1))))


def airfoil_case(corners=None) -> squarepack.Case:
    return squarepack.Case(CHANNEL, holes=[naca0012()], size=SIZE, direction="boundary",
                           name="naca_polygon", corners=corners)


def figures(result) -> tuple[float, float, float]:
    r = result.report
    return r["scaled_jacobian_min"], r["eps_t"], r["eps_g"]


def test_the_sampled_airfoil_is_what_the_acceptance_asks_for() -> None:
    pts = naca0012()
    assert 100 <= len(pts) <= 200
    turns = turns_deg(pts)
    # Only the trailing edge turns by more than the default 30°; the nose vertex by about 15°.
    assert np.count_nonzero(turns > 30) == 1 and turns[0] > 150, sorted(turns)[-3:]


@pytest.fixture(scope="module")
def meshes() -> dict:
    svg = squarepack.mesh(squarepack.load_case(case_file("airfoil_channel")))
    default = squarepack.mesh(airfoil_case())
    every = squarepack.mesh(airfoil_case("all"), check=False)
    out = {"svg": svg, "default": default, "all": every}
    for k, r in out.items():
        print(k, "sJ min %.3f eps_t %.4f eps_g %.4f" % figures(r), "quads", len(r.quads))
    return out


def test_a_sampled_airfoil_meshes_as_well_as_its_smooth_path(meshes) -> None:
    """The issue's acceptance: NACA 0012 as 150 coordinates in the channel of airfoil_channel
    meshes all-quad with a smallest scaled Jacobian ≥ 0.5 and ε_t, ε_g within 20% of the same
    airfoil given as a smooth SVG path."""
    poly, svg = meshes["default"], meshes["svg"]
    check_result(poly)
    assert len(poly.triangles) == 0
    sj, eps_t, eps_g = figures(poly)
    _, svg_t, svg_g = figures(svg)
    assert sj >= 0.5, figures(poly)
    assert eps_t <= 1.2 * svg_t, (eps_t, svg_t)
    assert eps_g <= 1.2 * svg_g, (eps_g, svg_g)


def test_every_vertex_a_corner_gives_the_airfoil_a_node_at_each(meshes) -> None:
    """With `corners="all"` each of the 150 vertices is a node of the mesh (the old
    behaviour); by default only the trailing edge is."""
    pts = naca0012()

    def on_vertices(result) -> int:
        d = np.linalg.norm(result.points[:, None, :] - pts[None, :, :], axis=2)
        return int(np.count_nonzero(d.min(axis=0) < 1e-9))

    assert on_vertices(meshes["all"]) == len(pts)
    assert on_vertices(meshes["default"]) < len(pts) // 3
    # The boundary is still the polygon: every node of the airfoil lies on it.
    r = meshes["default"]
    on_airfoil = r.points[r.node_loop == 1]
    assert len(on_airfoil) > 50
    assert segments_distance(on_airfoil, pts).max() < 1e-9


def test_corner_flags_of_a_polygon_follow_the_feature_angle() -> None:
    """A square with a vertex that turns by 10° and one that turns by 45° on its top side."""
    pts = [[0, 0], [4, 0], [4, 2], [3, 2.7], [2, 2.7 + np.tan(np.radians(10))], [0, 3]]
    turns = turns_deg(np.array(pts, float))
    shallow = int(np.argmin(turns))

    # The corners show in the mesh: a corner is a node, a smooth vertex is not.
    def nodes_at_vertices(rule) -> list[bool]:
        r = squarepack.mesh(squarepack.Case(pts, size=0.23, direction=0, corners=rule))
        d = np.linalg.norm(r.points[:, None, :] - np.array(pts, float)[None], axis=2)
        return list(d.min(axis=0) < 1e-9)

    expected_default = [t > 30 for t in turns]
    assert nodes_at_vertices(None) == expected_default
    assert nodes_at_vertices(20) == [t > 20 for t in turns] != expected_default
    assert nodes_at_vertices("all") == [True] * len(pts)
    assert not expected_default[shallow]


@pytest.mark.parametrize("bad", [0, 180, -5, 200, float("nan"), float("inf"), "sharp", "", True, [30]])
def test_bad_corners_are_refused_naming_the_key(bad) -> None:
    with pytest.raises(InputError, match='"corners" must be a feature angle'):
        squarepack.Case([[0, 0], [1, 0], [1, 1]], corners=bad)
    with pytest.raises(InputError, match='"corners" must be a feature angle'):
        squarepack.load_case(case_file("plate_hole"), corners=bad)


@pytest.mark.parametrize("bad", [0, 180, -1, 1e300, "some", None, True, [1]])
def test_bad_corners_in_a_case_file_are_refused_naming_the_key(tmp_path, bad) -> None:
    doc = json.loads(case_file("plate_hole").read_text())
    doc["domain"]["corners"] = bad
    path = tmp_path / "c.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=r'domain\.corners: "corners" must be a feature angle'):
        squarepack.load_case(path)
    doc = json.loads(case_file("laminate_3ply").read_text())
    doc["corners"] = bad
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=r'corners: "corners" must be a feature angle'):
        squarepack.load_case(path)


def test_corners_in_either_format_and_as_an_override(tmp_path) -> None:
    """`"corners"` sits in the domain of format 1 and at the top of format 2; load_case's
    `corners=` replaces it; every form reads."""
    doc = json.loads(case_file("plate_hole").read_text())
    doc["domain"]["corners"] = "all"
    path = tmp_path / "one.json"
    path.write_text(json.dumps(doc))
    squarepack.prepare(squarepack.load_case(path))
    squarepack.prepare(squarepack.load_case(path, corners="45"))
    doc = json.loads(case_file("laminate_3ply").read_text())
    doc["corners"] = 20
    path = tmp_path / "two.json"
    path.write_text(json.dumps(doc))
    squarepack.prepare(squarepack.load_case(path, corners="all"))


def test_the_command_line_takes_corners(tmp_path) -> None:
    out = tmp_path / "m.vtu"
    run = run_cli("mesh", str(case_file("square_aligned")), "--corners", "all", "-o", str(out), "-q")
    assert run.returncode == 0, run.stderr
    assert out.exists()
    run = run_cli("fields", str(case_file("plate_hole")), "--corners", "0")
    assert run.returncode == 2 and "--corners" in run.stderr, run.stderr
    assert len(run.stderr.strip().splitlines()) == 1, run.stderr
