"""Second-order meshes in the files: every writer keeps quad9 / quad8, triangle6 and the
boundary lines as line3 through their mid-edge nodes, with the groups of the linear mesh; the
.inp takes the 8-node families and refuses quad9; the command line's --order and --serendipity."""

from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np
import pytest

import squarepack
from conftest import case_file, run_cli
from squarepack.io import MESH_WRITERS, ORDER2_REFUSED, mid_edge_nodes, writable_formats

CENTRE = np.array([3.0, 2.0])
#: An annulus (exact circles, so the mid-edge nodes have a curve to be on), coarse and quick.
ANNULUS = squarepack.Case(
    {"circle": {"center": list(CENTRE), "radius": 2.0}},
    holes=[{"circle": {"center": list(CENTRE), "radius": 0.8}}],
    size=0.25,
    direction="boundary",
)
RADIUS = {"outer": 2.0, "hole_1": 0.8}


@pytest.fixture(scope="module")
def quad9() -> squarepack.Result:
    return squarepack.mesh(ANNULUS, order=2)


@pytest.fixture(scope="module")
def quad8() -> squarepack.Result:
    r = squarepack.mesh(ANNULUS, mesh="quad-dominant", order=2, serendipity=True)
    assert len(r.triangles) > 0
    return r


def _blocks(m: meshio.Mesh) -> dict[str, int]:
    out: dict[str, int] = {}
    for cb in m.cells:
        out[cb.type] = out.get(cb.type, 0) + len(cb.data)
    return out


def test_mid_edge_nodes_of_each_side() -> None:
    # Two quad8 sharing the side 1-4; triangle6 on side 2-5.
    quads = np.array([[0, 1, 4, 3, 10, 11, 12, 13], [1, 2, 5, 4, 14, 15, 16, 11]])
    tris = np.array([[2, 6, 5, 17, 18, 15]])
    got = mid_edge_nodes(np.array([[4, 1], [0, 1], [5, 2], [6, 5]]), quads, tris)
    assert got.tolist() == [[4, 1, 11], [0, 1, 10], [5, 2, 15], [6, 5, 18]]
    with pytest.raises(ValueError, match=r"edge \(0, 4\) is a side of no element"):
        mid_edge_nodes(np.array([[0, 4]]), quads, tris)


@pytest.mark.parametrize("which", ["quad9", "quad8"])
def test_to_meshio_is_the_second_order_mesh_with_its_groups(request, which: str) -> None:
    r = request.getfixturevalue(which)
    h = r.high_order
    m = r.to_meshio()
    blocks = _blocks(m)
    assert blocks[h.quad_type] == len(r.quads) and blocks.get("triangle6", 0) == len(r.triangles)
    assert blocks["line3"] == r.report["boundary_edges"] and "line" not in blocks and "quad" not in blocks
    assert len(m.points) == len(h.points)
    for cb, phys in zip(m.cells, m.cell_data["gmsh:physical"], strict=True):
        if cb.type != "line3":
            continue
        name = r.loop_names[int(phys[0]) - 1]
        # Every node of a boundary line3 (its middle too) is on its circle, and in its node set.
        radius = np.hypot(*(m.points[cb.data.ravel(), :2] - CENTRE).T)
        np.testing.assert_allclose(radius, RADIUS[name], rtol=1e-12)
        assert set(cb.data.ravel()) <= set(m.point_sets[name].tolist())
        # The middle of (a, b) is the node of the element side from a to b.
        assert not set(cb.data[:, 2]) & set(cb.data[:, :2].ravel())


#: Extension and writer options of every format; each reads back whole.
FILES = [("msh", {}), ("msh", {"binary": True}), ("msh", {"fmt": "msh22"}), ("msh", {"fmt": "msh22", "binary": True}),
         ("vtu", {})]


@pytest.mark.parametrize("ext, options", FILES, ids=[f"{e}-{o}" for e, o in FILES])
def test_second_order_files_read_back(tmp_path: Path, quad8: squarepack.Result, ext: str, options: dict) -> None:
    path = tmp_path / f"annulus.{ext}"
    quad8.write(str(path), **options)
    back = meshio.read(path)
    h = quad8.high_order
    assert len(back.points) == len(h.points)
    np.testing.assert_allclose(back.points[:, :2], h.points, rtol=0, atol=1e-12)
    quads = np.concatenate([c.data for c in back.cells if c.type == "quad8"])
    tris = np.concatenate([c.data for c in back.cells if c.type == "triangle6"])
    np.testing.assert_array_equal(quads, h.quads)
    np.testing.assert_array_equal(tris, h.triangles)
    assert _blocks(back)["line3"] == quad8.report["boundary_edges"]


def _card(text: str, head: str) -> list[list[int]]:
    """The integers of each data line after the card ``head`` of an .inp's text."""
    body = text.split(head + "\n")[1].split("*")[0]
    return [[int(v) for v in line.split(",")] for line in body.splitlines() if line.strip()]


def test_inp_writes_the_8_node_family_with_node_sets_and_surfaces(tmp_path: Path, quad8: squarepack.Result) -> None:
    path = tmp_path / "annulus.inp"
    quad8.write(str(path), element="cpe8")
    text = path.read_text()
    assert "*ELEMENT, TYPE=CPE8\n" in text and "*ELEMENT, TYPE=CPE6\n" in text
    # meshio's Abaqus reader knows no CPS8 (CalculiX reads it: tests/test_solvers.py).
    h = quad8.high_order
    np.testing.assert_array_equal(np.array(_card(text, "*ELEMENT, TYPE=CPE8"))[:, 1:] - 1, h.quads)
    np.testing.assert_array_equal(np.array(_card(text, "*ELEMENT, TYPE=CPE6"))[:, 1:] - 1, h.triangles)
    hole = np.concatenate(_card(text, "*NSET, NSET=hole_1")) - 1
    # The node set holds the mid-edge nodes of the loop's edges: twice the corner count.
    assert len(hole) == 2 * np.count_nonzero(quad8.node_loop == 1)
    np.testing.assert_allclose(np.hypot(*(h.points[hole] - CENTRE).T), 0.8, rtol=1e-12)
    faces = text.split("*SURFACE, NAME=hole_1, TYPE=ELEMENT\n")[1].split("*")[0].splitlines()
    assert len(faces) == np.count_nonzero(quad8.node_loop == 1)  # one face a hole edge
    # The default of a second-order mesh is plane stress, 8-node.
    quad8.write(str(tmp_path / "default.inp"))
    assert "*ELEMENT, TYPE=CPS8\n" in (tmp_path / "default.inp").read_text()


@pytest.mark.parametrize("element, message", [("CPS4", "second order .*use CPS8"), ("CPS3", "not an element family")])
def test_inp_refuses_an_element_of_the_other_order(tmp_path: Path, quad8: squarepack.Result, element: str,
                                                  message: str) -> None:
    with pytest.raises(squarepack.InputError, match=message):
        quad8.write(str(tmp_path / "x.inp"), element=element)
    assert not (tmp_path / "x.inp").exists()


def test_inp_refuses_quad9_and_says_serendipity(tmp_path: Path, quad9: squarepack.Result) -> None:
    with pytest.raises(squarepack.InputError, match="no 9-node plane element.*serendipity"):
        quad9.write(str(tmp_path / "x.inp"))
    assert not (tmp_path / "x.inp").exists()
    with pytest.raises(squarepack.InputError, match="8-node elements need a second-order mesh, serendipity"):
        squarepack.mesh(ANNULUS).write(str(tmp_path / "x.inp"), element="CPS8")


def test_msh_opens_in_gmsh_with_the_same_counts(tmp_path: Path, quad9: squarepack.Result) -> None:
    import gmsh

    h = quad9.high_order
    for options in ({}, {"binary": True}, {"fmt": "msh22"}, {"fmt": "msh22", "binary": True}):
        path = tmp_path / "annulus.msh"
        quad9.write(str(path), **options)
        gmsh.initialize(["-noenv"], readConfigFiles=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.open(str(path))
            tags, _, _ = gmsh.model.mesh.getNodes()
            types, elements, _ = gmsh.model.mesh.getElements()
            counts = {int(t): len(e) for t, e in zip(types, elements, strict=True)}
            groups = {gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups()}
        finally:
            gmsh.finalize()
        assert len(tags) == len(h.points), options
        assert counts == {10: len(quad9.quads), 8: quad9.report["boundary_edges"]}, options
        assert groups == {"outer", "hole_1", "domain"}, options


#: The formats written here; the others of MESH_WRITERS are meshio's.
OWN_WRITERS = {"msh41", "gmsh22", "inp", "vtu"}
#: meshio formats it writes but does not read back (checked by size alone).
WRITE_ONLY = {"svg", "avsucd"}


@pytest.mark.parametrize("fmt", sorted(set(MESH_WRITERS) - OWN_WRITERS))
def test_every_meshio_format_holds_order_2_or_is_refused(tmp_path: Path, quad8: squarepack.Result, fmt: str) -> None:
    path = tmp_path / "a.mesh"
    if fmt in ORDER2_REFUSED:
        with pytest.raises(squarepack.InputError, match="cannot write a second-order mesh"):
            quad8.write(str(path), fmt)
        assert not path.exists()
        return
    if fmt not in writable_formats():  # its module is not installed: refused, saying which
        with pytest.raises(squarepack.InputError, match="not installed"):
            quad8.write(str(path), fmt)
        return
    quad8.write(str(path), fmt)
    if fmt in WRITE_ONLY:
        assert path.stat().st_size > 0
        return
    back = _blocks(meshio.read(path, file_format=fmt))
    assert back.get("quad8") == len(quad8.quads) and back.get("triangle6") == len(quad8.triangles), back


def test_cli_order_2_writes_second_order_files(tmp_path: Path) -> None:
    out_msh, out_inp = tmp_path / "a.msh", tmp_path / "a.inp"
    run = run_cli("mesh", str(case_file("plate_hole")), "--size", "0.1", "--order", "2", "--serendipity",
                  "-o", str(out_msh), "-o", str(out_inp), "-q", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "quad8" in _blocks(meshio.read(out_msh)) and "*ELEMENT, TYPE=CPS8" in out_inp.read_text()
    # `check` scores a second-order file by its corners.
    run = run_cli("check", str(case_file("plate_hole")), str(out_msh), "--size", "0.1", cwd=tmp_path)
    assert run.returncode == 0, run.stdout + run.stderr


def test_regions_at_order_2_keep_their_groups(tmp_path: Path) -> None:
    r = squarepack.mesh(squarepack.load_case(case_file("plate_inclusion")), order=2)
    m = r.to_meshio()
    # The interface's node set: its corners and mid-edge nodes, all on the inclusion's circle.
    interface = m.point_sets["interface"]
    assert np.count_nonzero(interface >= len(r.points)) == np.count_nonzero(interface < len(r.points))
    np.testing.assert_allclose(np.hypot(m.points[interface, 0] - 1, m.points[interface, 1] - 0.5), 0.25, rtol=1e-12)
    path = tmp_path / "inclusion.msh"
    r.write(str(path))
    back = meshio.read(path)
    assert _blocks(back) == _blocks(m)
    for name in ("matrix", "inclusion", "interface", "domain"):
        assert sum(len(i) for i in back.cell_sets[name]) == sum(len(i) for i in m.cell_sets[name]), name
