"""A case of several regions (format squarepack-case/2) from Python: the laminate strip of three
plies meshes conforming across its interfaces, and every output names its regions and curves."""

from __future__ import annotations

import json
import re
from collections import defaultdict
from pathlib import Path

import meshio
import numpy as np
import pytest

import squarepack
from conftest import case_file, run_cli
from squarepack.io import DOMAIN_GROUP

PLIES = ["ply_0", "ply_45", "ply_m45"]
#: Each ply is 4 × 0.5.
PLY_AREA = 2.0


def _case_document() -> dict:
    return json.loads(case_file("laminate_3ply").read_text())


def _curve_regions() -> dict[str, set[str]]:
    """The regions whose loops use each curve, read from the case file."""
    used: dict[str, set[str]] = defaultdict(set)
    for region in _case_document()["regions"]:
        for loop in [region["outer"], *region.get("holes", [])]:
            for curve in loop:
                used[curve.lstrip("-")].add(region["name"])
    return used


def _elements(result: squarepack.Result) -> list[np.ndarray]:
    """Each element's nodes, quads first then triangles (the order of element_region)."""
    return [*result.quads, *result.triangles]


def _area(points: np.ndarray, nodes: np.ndarray) -> float:
    x, y = points[nodes, 0], points[nodes, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _edge_elements(result: squarepack.Result) -> dict[tuple[int, int], list[int]]:
    """Each mesh edge (sorted node pair) and the elements that use it."""
    users: dict[tuple[int, int], list[int]] = defaultdict(list)
    for k, nodes in enumerate(_elements(result)):
        for a, b in zip(nodes, np.roll(nodes, -1), strict=True):
            users[(min(int(a), int(b)), max(int(a), int(b)))].append(k)
    return users


@pytest.fixture(scope="module", params=["all-quad", "quad-dominant"])
def laminate(request) -> squarepack.Result:
    return squarepack.mesh(squarepack.load_case(str(case_file("laminate_3ply"))), mesh=request.param)


@pytest.fixture(scope="module")
def all_quad() -> squarepack.Result:
    return squarepack.mesh(squarepack.load_case(str(case_file("laminate_3ply"))))


def test_three_plies_mesh_valid_with_their_areas(laminate: squarepack.Result) -> None:
    r = laminate
    assert r.report["valid"] is True, r.report["problems"]
    assert r.region_names == PLIES
    if r.kind == "all-quad":
        assert len(r.triangles) == 0 and len(r.quads) > 0
    else:
        assert r.kind == "quad-dominant"
    region = r.element_region
    assert region.shape == (len(r.quads) + len(r.triangles),)
    assert set(np.unique(region).tolist()) == {0, 1, 2}
    areas = np.zeros(3)
    for k, nodes in enumerate(_elements(r)):
        a = _area(r.points, nodes)
        assert a > 0, f"element {k} is not counter-clockwise"
        areas[region[k]] += a
    np.testing.assert_allclose(areas, PLY_AREA, rtol=0, atol=1e-9)
    assert abs(areas.sum() - 3 * PLY_AREA) <= 1e-9
    # Each region's own report covers its elements and finds them valid.
    assert len(r.region_reports) == 3
    for j, rep in enumerate(r.region_reports):
        assert rep["valid"] is True, (PLIES[j], rep["problems"])
        assert rep["quads"] + rep["triangles"] == int(np.sum(region == j))
        assert abs(rep["area"] - PLY_AREA) <= 1e-9


def test_interfaces_are_conforming(laminate: squarepack.Result) -> None:
    r = laminate
    users = _edge_elements(r)
    assert all(len(els) in (1, 2) for els in users.values())
    # The edges one element uses are the outer boundary's, each on an outer curve.
    outer = {e for e, els in users.items() if len(els) == 1}
    b_edges, b_curve = r.boundary_edges()
    assert {(min(a, b), max(a, b)) for a, b in b_edges.tolist()} == outer
    curve_regions = _curve_regions()
    assert sorted(r.curve_names) == sorted(curve_regions)
    assert all(len(curve_regions[r.curve_names[c]]) == 1 for c in np.unique(b_curve))

    edges, curve = r.curve_edges()
    region = r.element_region
    interfaces = {name: regs for name, regs in curve_regions.items() if len(regs) == 2}
    assert set(interfaces) == {"ply_1_2", "ply_2_3"}
    for name, regs in interfaces.items():
        mine = edges[curve == r.curve_names.index(name)]
        assert len(mine) > 0
        for a, b in mine.tolist():
            els = users[(min(a, b), max(a, b))]
            # One element of each region beside the curve: no gap, overlap or hanging node.
            assert sorted(PLIES[region[k]] for k in els) == sorted(regs), (name, a, b)
        # The edges lie on the curve (y = 0.5 or 1), run its whole length, and every node on
        # the curve's line is one of theirs (a node there on no edge would hang).
        y = {"ply_1_2": 0.5, "ply_2_3": 1.0}[name]
        ends = r.points[mine]
        np.testing.assert_allclose(ends[:, :, 1], y, rtol=0, atol=1e-9)
        length = float(np.abs(ends[:, 0, 0] - ends[:, 1, 0]).sum())
        assert abs(length - 4.0) <= 1e-9
        on_line = np.flatnonzero(np.abs(r.points[:, 1] - y) <= 1e-9)
        assert set(on_line.tolist()) == set(np.unique(mine).tolist())


def test_msh_reads_back_with_region_and_curve_groups(tmp_path: Path, all_quad: squarepack.Result) -> None:
    r = all_quad
    path = tmp_path / "laminate.msh"
    r.write(str(path))
    m = meshio.read(path)
    dims = {name: int(dim) for name, (_, dim) in m.field_data.items()}
    assert {n for n, d in dims.items() if d == 2} == {*PLIES, DOMAIN_GROUP}
    assert {n for n, d in dims.items() if d == 1} == set(r.curve_names)
    counts = np.bincount(r.element_region, minlength=3)
    for j, ply in enumerate(PLIES):
        assert sum(len(ix) for ix in m.cell_sets[ply]) == counts[j]
    assert sum(len(ix) for ix in m.cell_sets[DOMAIN_GROUP]) == len(r.quads)
    edges, curve = r.curve_edges()
    for c, name in enumerate(r.curve_names):
        got = [cb.data[ix] for cb, ix in zip(m.cells, m.cell_sets[name], strict=True) if len(ix)]
        assert all(cb.type == "line" for cb, ix in zip(m.cells, m.cell_sets[name], strict=True) if len(ix))
        got_set = {tuple(sorted(e)) for e in np.concatenate(got).tolist()}
        assert got_set == {tuple(sorted(e)) for e in edges[curve == c].tolist()}, name
    # The quads read back are the mesh's, region by region.
    ply_quads = {
        ply: {tuple(sorted(q)) for cb, ix in zip(m.cells, m.cell_sets[ply], strict=True) for q in cb.data[ix].tolist()}
        for ply in PLIES
    }
    for j, ply in enumerate(PLIES):
        assert ply_quads[ply] == {tuple(sorted(q)) for q in r.quads[r.element_region == j].tolist()}


def test_msh_opens_in_gmsh_with_plies_and_named_curves(tmp_path: Path, all_quad: squarepack.Result) -> None:
    import gmsh  # .ci/run installs it: this read-back must run, never skip

    r = all_quad
    path = tmp_path / "laminate.msh"
    r.write(str(path))
    gmsh.initialize(["-noenv"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        groups = {gmsh.model.getPhysicalName(d, t): (d, t) for d, t in gmsh.model.getPhysicalGroups()}
        surfaces = {n for n, (d, _) in groups.items() if d == 2}
        assert surfaces == {*PLIES, DOMAIN_GROUP}
        assert {n for n, (d, _) in groups.items() if d == 1} == set(r.curve_names)
        counts = np.bincount(r.element_region, minlength=3)
        for j, ply in enumerate(PLIES):
            entities = gmsh.model.getEntitiesForPhysicalGroup(*groups[ply])
            assert len(entities) == 1
            _, elems, _ = gmsh.model.mesh.getElements(2, int(entities[0]))
            assert sum(len(e) for e in elems) == counts[j]
        assert len(gmsh.model.getEntitiesForPhysicalGroup(*groups[DOMAIN_GROUP])) == 3
        edges, curve = r.curve_edges()
        for c, name in enumerate(r.curve_names):
            lines = 0
            for entity in gmsh.model.getEntitiesForPhysicalGroup(*groups[name]):
                _, elems, _ = gmsh.model.mesh.getElements(1, int(entity))
                lines += sum(len(e) for e in elems)
            assert lines == int(np.sum(curve == c)), name
    finally:
        gmsh.finalize()


def test_abaqus_has_an_element_set_per_ply(tmp_path: Path, all_quad: squarepack.Result) -> None:
    r = all_quad
    path = tmp_path / "laminate.inp"
    r.write(str(path))
    sets: dict[tuple[str, str], list[int]] = {}
    current = None
    for line in path.read_text().splitlines():
        if line.startswith("*"):
            head = re.match(r"\*(ELSET|NSET), (?:ELSET|NSET)=(\S+)$", line)
            current = (head.group(1), head.group(2)) if head else None
            if current:
                assert current not in sets, f"{current} written twice"
                sets[current] = []
        elif current:
            sets[current] += [int(v) for v in line.split(",")]
    assert {name for kind, name in sets if kind == "ELSET"} == {*PLIES, DOMAIN_GROUP}
    for j, ply in enumerate(PLIES):
        assert sorted(sets[("ELSET", ply)]) == (np.flatnonzero(r.element_region == j) + 1).tolist()
    # A node set per named curve: the nodes of its edges, both ends of the curve included.
    edges, curve = r.curve_edges()
    # And one per loop of the outer boundary of all plies together.
    assert {name for kind, name in sets if kind == "NSET"} == set(r.curve_names) | set(r.loop_curves)
    for c, name in enumerate(r.curve_names):
        assert sorted(sets[("NSET", name)]) == (np.unique(edges[curve == c]) + 1).tolist()


def test_plot_fills_regions_with_a_legend(all_quad: squarepack.Result) -> None:
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    all_quad.plot(ax)
    legend = ax.get_legend()
    assert legend is not None
    assert [t.get_text() for t in legend.get_texts()] == PLIES
    fills = {tuple(np.round(c.get_facecolor()[0], 6)) for c in ax.collections if len(c.get_facecolor())}
    assert len(fills) >= 3


@pytest.mark.parametrize("kind", ["all-quad", "quad-dominant"])
def test_cli_meshes_the_laminate_and_prints_its_regions(tmp_path: Path, kind: str) -> None:
    out = tmp_path / "out.msh"
    run = run_cli("mesh", case_file("laminate_3ply"), "-o", out, "--mesh", kind, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "Traceback" not in run.stderr
    assert f"({kind})" in run.stdout
    for ply in PLIES:
        line = next((ln for ln in run.stdout.splitlines() if ln.split()[:1] == [ply]), None)
        assert line is not None, run.stdout
        assert re.search(r"\d+ elements, eps_t [\d.]+, eps_g [\d.]+, scaled Jacobian min [\d.]+, valid True", line), line
    m = meshio.read(out)
    assert set(PLIES) <= set(m.field_data)


@pytest.fixture(scope="module", params=["all-quad", "quad-dominant"])
def weld(request) -> squarepack.Result:
    """A plate with an embedded weld line, an embedded arc and two sensor points."""
    return squarepack.mesh(squarepack.load_case(str(case_file("plate_weld"))), mesh=request.param)


def test_embedded_curves_and_points_are_edges_and_nodes(weld: squarepack.Result) -> None:
    assert weld.report["valid"], weld.report["problems"]
    edges, curve = weld.curve_edges()
    names = weld.curve_names
    # The weld line, (0.3, 0.3) to (1.1, 0.55): every node of its edges on it, its edges its
    # length, and each edge has an element on either side.
    a, b = np.array([0.3, 0.3]), np.array([1.1, 0.55])
    line = edges[curve == names.index("weld")]
    p = weld.points[:, :2]
    d = b - a
    off = np.abs(d[0] * (p[line.ravel(), 1] - a[1]) - d[1] * (p[line.ravel(), 0] - a[0])) / np.hypot(*d)
    assert off.max() <= 2e-9
    length = np.hypot(*(p[line[:, 1]] - p[line[:, 0]]).T).sum()
    assert length == pytest.approx(np.hypot(*d), rel=1e-9)
    users = _edge_elements(weld)
    assert all(len(users[(min(e), max(e))]) == 2 for e in map(tuple, line.tolist()))
    # The sensors are nodes, where they were asked for, and groups of their own.
    assert set(weld.embedded_points) == {"sensor_a", "sensor_b"}
    for name, at in (("sensor_a", [0.5, 0.8]), ("sensor_b", [1.75, 0.15])):
        node = weld.embedded_points[name]
        assert p[node] == pytest.approx(at, abs=1e-9)
        assert any(node in el for el in _elements(weld))
    mesh = weld.to_meshio()
    assert list(mesh.point_sets["sensor_a"]) == [weld.embedded_points["sensor_a"]]
    assert {"weld", "ply_drop"} <= set(mesh.field_data)


def test_embedded_point_node_set_in_abaqus(tmp_path: Path, weld: squarepack.Result) -> None:
    path = tmp_path / "weld.inp"
    weld.write(str(path))
    text = path.read_text()
    block = re.search(r"\*NSET, *NSET=sensor_b\s*\n([^*]*)", text, re.IGNORECASE)
    assert block, "no node set for sensor_b"
    nodes = [int(x) for x in re.findall(r"\d+", block.group(1))]
    assert nodes == [weld.embedded_points["sensor_b"] + 1]


def test_two_materials_analysis_runs_with_scikit_fem() -> None:
    """The example: one material gives the exact end displacement of plane-stress tension,
    a 10× stiffer inclusion a smaller one."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "two_materials", Path(__file__).resolve().parent.parent / "examples" / "two_materials_skfem.py"
    )
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    result = squarepack.mesh(squarepack.load_case(str(example.CASE)))
    same = example.analyse(result, {"matrix": 1.0, "inclusion": 1.0}, 0.0, 0.01)
    stiff = example.analyse(result, {"matrix": 1.0, "inclusion": 10.0}, 0.3, 0.01)
    assert same == pytest.approx(0.02, rel=1e-6)
    assert 0.015 < stiff < 0.0199


def test_abaqus_has_an_element_face_surface_per_curve(tmp_path: Path, all_quad: squarepack.Result) -> None:
    """Each named curve is a *SURFACE of the element faces along it: one face per boundary
    edge, two (one per ply) per interface edge, each face's nodes the edge's."""
    path = tmp_path / "laminate.inp"
    all_quad.write(str(path))
    text = path.read_text()
    edges, curve = all_quad.curve_edges()
    quads = all_quad.quads
    for i, name in enumerate(all_quad.curve_names):
        block = re.search(rf"\*SURFACE, NAME={re.escape(name)}, TYPE=ELEMENT\n((?:\d+, S\d\n)+)", text)
        assert block, f"no surface for {name}"
        faces = [tuple(map(int, re.findall(r"\d+", line))) for line in block.group(1).splitlines()]
        sides = 2 if len(_curve_regions()[name]) == 2 else 1
        assert len(faces) == sides * int((curve == i).sum()), name
        on_curve = {tuple(sorted(e)) for e in edges[curve == i].tolist()}
        for element, face in faces:
            q = quads[element - 1]
            assert tuple(sorted((int(q[face - 1]), int(q[face % 4])))) in on_curve


def test_multipolygon_parts_become_regions_sharing_their_sides() -> None:
    """Three touching shapely parts — a tall square, a square beside it whose side meets the
    first one's halfway (a T-junction), and an inclusion filling a hole of the second — mesh as
    three conforming regions with the parts' areas."""
    from shapely.geometry import MultiPolygon, Point, Polygon

    tall = Polygon([(0, 0), (1, 0), (1, 2), (0, 2)])
    hole = Point(1.5, 0.5).buffer(0.2, quad_segs=8)
    square = Polygon([(1, 0), (2, 0), (2, 1), (1, 1)], [hole.exterior.coords])
    inclusion = Polygon(hole.exterior.coords)
    # Every vertex of the 32-gon a node (corners="all"), so the mesh has the parts' areas exactly.
    case = squarepack.Case(MultiPolygon([tall, square, inclusion]), size=0.08, direction=0, corners="all")
    result = squarepack.mesh(case)
    assert result.report["valid"], result.report["problems"]
    assert result.region_names == ["region_1", "region_2", "region_3"]
    areas = np.zeros(3)
    for k, nodes in enumerate(_elements(result)):
        areas[result.element_region[k]] += _area(result.points, np.asarray(nodes))
    assert areas == pytest.approx([tall.area, square.area, inclusion.area], rel=1e-9)
    users = _edge_elements(result)
    assert all(len(u) <= 2 for u in users.values()), "an edge is used by three elements"
    edges, curve = result.curve_edges()
    shared = [e for e, c in zip(edges.tolist(), curve) if len(users[(min(e), max(e))]) == 2]
    assert len(shared) > 10, "the parts share no curve"


def test_multipolygon_with_separate_parts_is_refused_in_one_line() -> None:
    from shapely.geometry import MultiPolygon, Polygon

    apart = MultiPolygon([Polygon([(0, 0), (1, 0), (1, 1)]), Polygon([(3, 0), (4, 0), (4, 1)])])
    with pytest.raises(squarepack.InputError) as e:
        squarepack.mesh(squarepack.Case(apart, size=0.1))
    assert "\n" not in str(e.value)


def test_loops_of_the_outer_boundary_are_groups_too(tmp_path: Path) -> None:
    """Besides its named curves, a case of regions has a group per loop of the boundary of all
    regions together: the plate around the inclusion is 'outer' (its four sides), and the
    interface circle is in no loop."""
    result = squarepack.mesh(squarepack.load_case(str(case_file("plate_inclusion"))))
    assert result.loop_curves == {"outer": sorted(result.curve_names.index(n) for n in ("bottom", "right", "top", "left"))}
    mesh = result.to_meshio()
    edges, curve = result.curve_edges()
    sides = [result.curve_names.index(n) for n in ("bottom", "right", "top", "left")]
    assert set(mesh.point_sets["outer"].tolist()) == set(np.unique(edges[np.isin(curve, sides)]).tolist())
    path = tmp_path / "plate.inp"
    result.write(str(path))
    text = path.read_text()
    assert "*NSET, NSET=outer" in text and "*SURFACE, NAME=outer, TYPE=ELEMENT" in text


def test_nodes_on_straight_sides_keep_the_sides_coordinates(tmp_path: Path, all_quad: squarepack.Result) -> None:
    """Nodes on a named curve are put on the caller's own curve: on the laminate's sides
    y = 0, y = 1.5, x = 0 and x = 4 they have those coordinates to the last bit or two (a
    point of a line is interpolated between its ends), not the local frame's round-off (about
    5e-11 before), so fixed-width formats such as Nastran's write them."""
    edges, curve = all_quad.curve_edges()
    p = all_quad.points
    for name, axis, value in (("bottom", 1, 0.0), ("top", 1, 1.5), ("left_1", 0, 0.0), ("right_2", 0, 4.0)):
        nodes = np.unique(edges[curve == all_quad.curve_names.index(name)])
        assert np.abs(p[nodes, axis] - value).max() <= 4 * np.spacing(max(abs(value), 1.0)), name
    all_quad.write(str(tmp_path / "laminate.nas"))
    assert (tmp_path / "laminate.nas").stat().st_size > 0
