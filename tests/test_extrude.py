"""Extrusion into hexahedra (squarepack.extrude): counts, groups, volume and Jacobians, read back
by Gmsh (every .msh kind), meshio (.vtu) and CalculiX (.inp: its face numbers, and a thick plate
with a hole whose stress concentration is the 2D one's).

    pytest tests/test_extrude.py     # about a minute; needs gmsh and ccx (installed by .ci/run)
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import meshio
import numpy as np
import pytest

import squarepack
from conftest import case_file, run_cli
from squarepack.extrude import Extruded
from test_solvers import POISSON, RADIUS, SIGMA, WIDTH, YOUNG, _frd_stresses, _quarter_plate, _surface_faces, heywood_kt

#: Height and layers of the extrusions checked (3 layers: the middle one touches neither cap).
HEIGHT, LAYERS = 0.3, 3
#: The issue's bound on the extruded volume against the 2D area × height.
VOLUME_RTOL = 1e-9
#: plate_hole at a coarse size: about 700 quads, so every check runs in a second.
COARSE = 0.1
#: The three kinds of extrusion: (order, serendipity) → hexahedron type.
KINDS = {(1, False): "hexahedron", (2, True): "hexahedron20", (2, False): "hexahedron27"}
#: Where a node of an element with straight sides may be off its reference position (see the test).
NODE_ATOL = 1e-9
GMSH_TYPE = {"hexahedron": 5, "hexahedron20": 17, "hexahedron27": 12}
CCX_TIMEOUT_S = 600


@pytest.fixture(scope="module")
def results() -> dict[tuple[int, bool], squarepack.Result]:
    case = squarepack.load_case(case_file("plate_hole"), size=COARSE)
    return {key: squarepack.mesh(case, order=key[0], serendipity=key[1]) for key in KINDS}


def _straight_case(tmp_path: Path) -> squarepack.Case:
    """An L-shaped plate with a square hole: every side straight, so every node of an element
    sits where the trilinear map of its corners puts the reference element's node."""
    path = tmp_path / "straight.json"
    path.write_text(json.dumps({
        "format": "squarepack-case/1", "name": "straight",
        "domain": {"outer": {"polygon": [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]},
                   "holes": [{"polygon": [[0.3, 0.3], [0.6, 0.3], [0.6, 0.6], [0.3, 0.6]]}]},
        "size": 0.15, "direction": "boundary",
    }))
    return squarepack.load_case(path)


def _two_d(result: squarepack.Result) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    h = result.high_order
    return (result.points, result.quads, result.quads) if h is None else (h.points, h.quads, result.quads)


@pytest.mark.parametrize("key", list(KINDS), ids=list(KINDS.values()))
def test_counts_groups_and_levels(results: dict, key: tuple[int, bool]) -> None:
    result = results[key]
    solid = result.extrude(HEIGHT, LAYERS)
    points2, quads2, _ = _two_d(result)
    kind = KINDS[key]
    assert solid.cell_type == kind and list(solid.cells) == [kind]
    hexes = solid.cells[kind]
    assert hexes.shape == (len(quads2) * LAYERS, {"hexahedron": 8, "hexahedron20": 20, "hexahedron27": 27}[kind])
    n2, corners = len(points2), len(result.points)
    expected_nodes = {
        "hexahedron": n2 * (LAYERS + 1),
        "hexahedron27": n2 * (2 * LAYERS + 1),
        # the 2D mesh at every layer boundary, and a node halfway up every vertical edge
        "hexahedron20": n2 * (LAYERS + 1) + corners * LAYERS,
    }[kind]
    assert solid.points.shape == (expected_nodes, 3)
    assert len(np.unique(hexes)) == expected_nodes  # every node is used, none twice in a cell
    assert all(len(set(row)) == hexes.shape[1] for row in hexes[:50])
    # the 2D nodes at z = 0 keep their ids; the levels are equally spaced and end at H exactly
    np.testing.assert_array_equal(solid.points[:n2, :2], points2)
    levels = np.unique(solid.points[:, 2])
    step = LAYERS * (1 if kind == "hexahedron" else 2)
    np.testing.assert_allclose(levels, np.linspace(0, HEIGHT, step + 1), rtol=0, atol=1e-15)
    assert levels[0] == 0.0 and levels[-1] == HEIGHT
    # groups: caps, a side per loop, the domain's hexahedra
    assert solid.groups == {"outer": 2, "hole_1": 2, "domain": 3, "bottom": 2, "top": 2}
    assert len(solid.faces("bottom")) == len(solid.faces("top")) == len(quads2)
    assert np.all(solid.points[solid.faces("bottom"), 2] == 0)
    assert np.all(solid.points[solid.faces("top"), 2] == HEIGHT)
    edges, loop = result.boundary_edges()
    for i, name in enumerate(result.loop_names):
        faces = solid.faces(name)
        assert len(faces) == np.count_nonzero(loop == i) * LAYERS
        assert faces.shape[1] == {"hexahedron": 4, "hexahedron20": 8, "hexahedron27": 9}[kind]
        # the side nodes are the nodes above the loop's 2D nodes
        assert set(np.unique(faces).tolist()) == set(solid.node_sets[name].tolist())
    assert len(solid.elements("domain")) == len(hexes)
    assert len(solid.node_sets["bottom"]) == n2


def _corner_map(corners: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """The trilinear map of each hexahedron's 8 corners (m, 8, 3), in Gmsh's reference order
    (±1 cube, corners 0-3 at ζ = −1 counter-clockwise, 4-7 above), at reference points (k, 3)."""
    signs = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                      [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], dtype=float)
    shape = np.prod(1 + ref[:, None, :] * signs[None, :, :], axis=2) / 8  # (k, 8)
    return np.einsum("kc,mcd->mkd", shape, corners)


def _gmsh():
    import gmsh  # .ci/run installs it: every read-back here must run, never skip

    gmsh.initialize(["-noenv"], readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    return gmsh


def _integrate(gmsh, element_type: int, tag: int = -1) -> tuple[float, np.ndarray]:
    """∫ 1 over the elements of a type (on entity ``tag``) by Gmsh's own Gauss rule, and the
    determinants of the Jacobian at those points."""
    local, weights = gmsh.model.mesh.getIntegrationPoints(element_type, "Gauss4")
    _, dets, _ = gmsh.model.mesh.getJacobians(element_type, local, tag)
    dets = np.asarray(dets).reshape(-1, len(weights))
    return float((dets * np.asarray(weights)).sum()), dets


@pytest.mark.parametrize("binary", [False, True], ids=["ascii", "binary"])
@pytest.mark.parametrize("version", ["msh41", "msh22"])
@pytest.mark.parametrize("key", list(KINDS), ids=list(KINDS.values()))
def test_gmsh_reads_every_extruded_msh(tmp_path: Path, results: dict, key, version: str, binary: bool) -> None:
    result = results[key]
    solid = result.extrude(HEIGHT, LAYERS)
    kind = KINDS[key]
    path = tmp_path / "solid.msh"
    solid.write(str(path), version if version == "msh22" else None, binary=binary)
    gmsh = _gmsh()
    try:
        gmsh.open(str(path))
        node_tags, _, _ = gmsh.model.mesh.getNodes()
        assert len(node_tags) == len(solid.points)
        groups = {gmsh.model.getPhysicalName(d, t): (d, t) for d, t in gmsh.model.getPhysicalGroups()}
        assert {name: dim for name, (dim, _) in groups.items()} == solid.groups

        def count(name: str) -> int:
            dim, tag = groups[name]
            total = 0
            for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                _, elements, _ = gmsh.model.mesh.getElements(dim, entity)
                total += sum(len(e) for e in elements)
            return total

        assert count("domain") == len(solid.cells[kind])
        for name, dim in solid.groups.items():
            if dim == 2:
                assert count(name) == len(solid.faces(name)), name
        types, _, _ = gmsh.model.mesh.getElements(3)
        assert list(types) == [GMSH_TYPE[kind]]
        # Positive Jacobians at Gmsh's Gauss points and (order 2) at every node of the element.
        volume, dets = _integrate(gmsh, GMSH_TYPE[kind])
        assert dets.min() > 0
        if kind != "hexahedron":
            _, _, _, _, local_nodes, _ = gmsh.model.mesh.getElementProperties(GMSH_TYPE[kind])
            _, at_nodes, _ = gmsh.model.mesh.getJacobians(GMSH_TYPE[kind], local_nodes)
            assert np.min(at_nodes) > 0
        # The volume is the 2D area times the height: the caps' area by the same rule.
        (bottom_entity,) = gmsh.model.getEntitiesForPhysicalGroup(*groups["bottom"])
        face_type = {"hexahedron": 3, "hexahedron20": 16, "hexahedron27": 10}[kind]
        area, _ = _integrate(gmsh, face_type, bottom_entity)
        assert volume == pytest.approx(area * HEIGHT, rel=VOLUME_RTOL)
        assert area == pytest.approx(result.report["area"], rel=1e-2)
    finally:
        gmsh.finalize()


@pytest.mark.parametrize("serendipity", [True, False], ids=["hexahedron20", "hexahedron27"])
def test_gmsh_node_order_is_gmsh_reference_element(tmp_path: Path, serendipity: bool) -> None:
    """Each node Gmsh reads sits where Gmsh's reference element puts it (straight sides: the
    trilinear map of the corners), and meshio's own Gmsh ↔ VTK table gives our cells back."""
    result = squarepack.mesh(_straight_case(tmp_path), order=2, serendipity=serendipity)
    solid = result.extrude(1.0, 2)
    kind = solid.cell_type
    path = tmp_path / "straight.msh"
    solid.write(str(path))
    gmsh = _gmsh()
    try:
        gmsh.open(str(path))
        tags, coords, _ = gmsh.model.mesh.getNodes()
        xyz = np.empty((int(tags.max()) + 1, 3))
        xyz[tags] = np.asarray(coords).reshape(-1, 3)
        _, elem_nodes = gmsh.model.mesh.getElementsByType(GMSH_TYPE[kind])
        _, _, _, n_nodes, local, _ = gmsh.model.mesh.getElementProperties(GMSH_TYPE[kind])
        nodes = xyz[np.asarray(elem_nodes).reshape(-1, n_nodes)]
        ref = np.asarray(local).reshape(-1, 3)
        # A node in the wrong place is off by a side's length (0.1); the mid-edge nodes are
        # made in the core's local frame and mapped back, off their chord's middle by 5·10⁻¹¹.
        np.testing.assert_allclose(nodes, _corner_map(nodes[:, :8], ref), rtol=0, atol=NODE_ATOL)
    finally:
        gmsh.finalize()
    back = meshio.read(path)
    (cells,) = [c.data for c in back.cells if c.type == kind]
    np.testing.assert_array_equal(cells, solid.cells[kind])


@pytest.mark.parametrize("key", list(KINDS), ids=list(KINDS.values()))
def test_meshio_reads_the_vtu_back_with_its_groups(tmp_path: Path, results: dict, key) -> None:
    solid = results[key].extrude(HEIGHT, LAYERS)
    path = tmp_path / "solid.vtu"
    solid.write(str(path))
    # meshio maps VTK's type numbers (12, 25, 29) to its own names: the type read is the one written
    back = meshio.read(path)
    np.testing.assert_array_equal(back.points, solid.points)
    blocks = {}
    for cb in back.cells:
        blocks.setdefault(cb.type, []).append(cb.data)
    np.testing.assert_array_equal(np.concatenate(blocks[solid.cell_type]), solid.cells[solid.cell_type])
    for name, dim in solid.groups.items():
        member = np.concatenate(back.cell_data[name])
        expected = len(solid.cells[solid.cell_type]) if dim == 3 else len(solid.faces(name))
        assert int(member.sum()) == expected, name
    for name, nodes in solid.node_sets.items():
        assert int(back.point_data[name].sum()) == len(nodes), name


def _dat_total_force(dat: Path) -> np.ndarray:
    """The total of the last ``*NODE PRINT ... TOTALS=ONLY`` block of a CalculiX .dat file."""
    totals = re.findall(r"total force \(fx,fy,fz\).*?\n\s*\n\s*(\S+)\s+(\S+)\s+(\S+)", dat.read_text())
    assert totals, dat.read_text()[-2000:]
    return np.array([float(v) for v in totals[-1]])


@pytest.mark.parametrize("order, element", [(1, "C3D8"), (2, "C3D20")])
def test_calculix_face_numbers_of_bottom_and_top(tmp_path: Path, order: int, element: str) -> None:
    """A block pressed on one cap and held on the other: the reaction is the pressure times the
    area, so our S1 (bottom) and S2 (top) faces are CalculiX's, and their orientation too."""
    ccx = shutil.which("ccx")
    assert ccx, "CalculiX ccx is not installed (apt-get install calculix-ccx; .ci/run does)"
    case = squarepack.load_case(case_file("square_aligned"), size=0.25)
    result = squarepack.mesh(case, order=order, serendipity=order == 2)
    solid = result.extrude(0.5, 2)
    job = tmp_path / "block.inp"
    solid.write(str(job))
    inp = job.read_text()
    assert f"*ELEMENT, TYPE={element}\n" in inp
    faces = {name: _surface_faces(inp, name) for name in ("bottom", "top")}
    assert {s for _, s in faces["bottom"]} == {1} and {s for _, s in faces["top"]} == {2}
    assert len(faces["bottom"]) == len(faces["top"]) == len(result.quads)
    pressure = 10.0
    for loaded, held in (("top", "bottom"), ("bottom", "top")):
        job.write_text(inp + (
            f"*MATERIAL, NAME=STEEL\n*ELASTIC\n{YOUNG}, {POISSON}\n"
            "*SOLID SECTION, ELSET=domain, MATERIAL=STEEL\n"
            f"*STEP\n*STATIC\n*BOUNDARY\n{held}, 1, 3\n*DLOAD\n{loaded}, P, {pressure}\n"
            f"*NODE PRINT, NSET={held}, TOTALS=ONLY\nRF\n*END STEP\n"
        ))
        run = subprocess.run([ccx, "-i", "block"], cwd=tmp_path, capture_output=True, text=True,
                             timeout=CCX_TIMEOUT_S)
        assert run.returncode == 0 and "Job finished" in run.stdout, run.stdout[-2000:] + run.stderr[-2000:]
        force = _dat_total_force(tmp_path / "block.dat")
        # A pressure pushes into the solid: down on the top, up on the bottom; the holding
        # cap's reaction is the opposite, the pressure times the unit square's area.
        expected = pressure * (1.0 if loaded == "top" else -1.0)
        np.testing.assert_allclose(force, [0.0, 0.0, expected], atol=1e-6 * pressure)


#: Half the thickness of the thick plate (the model's z = 0 is its mid-plane): t = 2r.
PLATE_HALF_THICKNESS = RADIUS
#: The bound between the 3D Kt (averaged through the thickness at the hole) and Heywood's
#: plane-stress value. Measured: 2.549, +1.5% (the 2D CPS8 test: 2.540, +1.1%); a plate as
#: thick as its hole's diameter is not plane stress, so the mid-plane carries more (2.637) and
#: the free face less (2.279), the 3D effect the classical value averages out.
KT_3D_TOLERANCE = 0.03


def test_calculix_thick_plate_with_hole_on_c3d20(tmp_path: Path) -> None:
    ccx = shutil.which("ccx")
    assert ccx, "CalculiX ccx is not installed (apt-get install calculix-ccx; .ci/run does)"
    result = squarepack.mesh(_quarter_plate(tmp_path), order=2, serendipity=True)
    # The quarter plate has a curve named "top": the caps take other names.
    solid = result.extrude(PLATE_HALF_THICKNESS, 2, bottom="mid_plane", top="face")
    assert solid.cell_type == "hexahedron20"
    job = tmp_path / "plate3d.inp"
    solid.write(str(job), element="C3D20")
    inp = job.read_text()
    assert "*ELEMENT, TYPE=C3D20\n" in inp
    loaded = _surface_faces(inp, "loaded")
    assert len(loaded) == len(solid.faces("loaded")) and {s for _, s in loaded} <= {3, 4, 5, 6}
    load = "".join(f"{e}, P{s}, {-SIGMA}\n" for e, s in loaded)
    job.write_text(inp + (
        f"*MATERIAL, NAME=STEEL\n*ELASTIC\n{YOUNG}, {POISSON}\n"
        "*SOLID SECTION, ELSET=plate, MATERIAL=STEEL\n"
        "*STEP\n*STATIC\n*BOUNDARY\nsym_x, 2, 2\nsym_y, 1, 1\nmid_plane, 3, 3\n"
        f"*DLOAD\n{load}*NODE FILE\nU\n*EL FILE\nS\n*END STEP\n"
    ))
    run = subprocess.run([ccx, "-i", "plate3d"], cwd=tmp_path, capture_output=True, text=True,
                         timeout=CCX_TIMEOUT_S)
    assert run.returncode == 0 and "Job finished" in run.stdout, run.stdout[-2000:] + run.stderr[-2000:]
    stress = _frd_stresses(tmp_path / "plate3d.frd")
    points = solid.points
    # The hole's edge on the cut x = 0, along the whole thickness.
    at_hole = np.flatnonzero(np.hypot(points[:, 0], points[:, 1] - RADIUS) < 1e-9)
    assert len(at_hole) == 2 * 2 + 1  # the corner levels and the vertical edges' midpoints
    net = SIGMA * WIDTH / (WIDTH - 2 * RADIUS)
    kt = np.array([stress[i + 1][0] for i in at_hole]) / net
    z = points[at_hole, 2]
    # the average through the thickness, trapezoids on the levels
    order = np.argsort(z)
    kz, zs = kt[order], z[order]
    kt_mean = float(np.sum((kz[1:] + kz[:-1]) / 2 * np.diff(zs)) / PLATE_HALF_THICKNESS)
    expected = heywood_kt(2 * RADIUS / WIDTH)
    print(f"3D Kt at the hole: mid-plane {kt[order][0]:.4f}, face {kt[order][-1]:.4f}, "
          f"mean {kt_mean:.4f}; Heywood (plane stress) {expected:.4f}")
    assert abs(kt_mean - expected) <= KT_3D_TOLERANCE * expected, (kt_mean, expected)
    assert kz[0] > kt_mean > kz[-1], kz  # the mid-plane above the mean, the free face below
    far = int(np.argmin(np.hypot(points[:, 0] - 1.5, points[:, 1] - WIDTH / 4) + points[:, 2]))
    assert stress[far + 1][0] == pytest.approx(SIGMA, rel=0.01)


def test_inp_groups_and_refusals(tmp_path: Path, results: dict) -> None:
    solid = results[(2, True)].extrude(HEIGHT, LAYERS)
    path = tmp_path / "solid.inp"
    solid.write(str(path), element="c3d20r")
    inp = path.read_text()
    assert "*ELEMENT, TYPE=C3D20R\n" in inp and "*ELSET, ELSET=domain\n" in inp
    for name in ("bottom", "top", "outer", "hole_1"):
        assert f"*NSET, NSET={name}\n" in inp
        assert len(_surface_faces(inp, name)) == len(solid.faces(name))
    with pytest.raises(squarepack.InputError, match="C3D20"):
        solid.write(str(tmp_path / "x.inp"), element="C3D8")
    with pytest.raises(squarepack.InputError, match="brick"):
        solid.write(str(tmp_path / "x.inp"), element="CPS8")
    with pytest.raises(squarepack.InputError, match="--serendipity"):
        results[(2, False)].extrude(HEIGHT).write(str(tmp_path / "x.inp"))
    with pytest.raises(squarepack.InputError, match=r"\.msh, \.vtu or \.inp"):
        solid.write(str(tmp_path / "x.vtk"))
    with pytest.raises(squarepack.InputError, match="extruded mesh"):
        results[(1, False)].write(str(tmp_path / "x.inp"), element="C3D8")
    assert not (tmp_path / "x.inp").exists() and not (tmp_path / "x.vtk").exists()


@pytest.mark.parametrize("height, layers, words", [
    (0, 1, "height must be a finite number > 0, got 0"),
    (-1.0, 1, "height must be a finite number > 0, got -1.0"),
    (float("nan"), 1, "height must be a finite number > 0, got nan"),
    (float("inf"), 1, "height must be a finite number > 0, got inf"),
    ("thick", 1, "height must be a finite number > 0, got 'thick'"),
    (1.0, 0, "layers must be a whole number ≥ 1, got 0"),
    (1.0, 1.5, "layers must be a whole number ≥ 1, got 1.5"),
    (1.0, True, "layers must be a whole number ≥ 1, got True"),
])
def test_bad_extrusion_is_an_input_error(results: dict, height, layers, words: str) -> None:
    with pytest.raises(squarepack.InputError) as err:
        results[(1, False)].extrude(height, layers)
    assert str(err.value) == words


def test_quad_dominant_and_colliding_names_are_refused() -> None:
    case = squarepack.load_case(case_file("plate_hole"), size=COARSE)
    with pytest.raises(squarepack.InputError, match="quad-dominant mesh has triangles"):
        squarepack.mesh(case, mesh="quad-dominant").extrude(1.0)
    inclusion = squarepack.mesh(squarepack.load_case(case_file("plate_inclusion")))
    with pytest.raises(squarepack.InputError, match="group named 'bottom'"):
        inclusion.extrude(1.0)
    with pytest.raises(squarepack.InputError, match="two names"):
        inclusion.extrude(1.0, bottom="z0", top="z0")
    solid = inclusion.extrude(0.5, 2, bottom="z0", top="z1")
    # a case of regions: a group of hexahedra per region, and "domain" holding them all
    assert {name for name, dim in solid.groups.items() if dim == 3} == {"domain", "matrix", "inclusion"}
    assert len(solid.elements("matrix")) + len(solid.elements("inclusion")) == len(solid.elements("domain"))
    assert len(solid.faces("interface")) == 2 * len(
        inclusion.curve_edges()[0][inclusion.curve_edges()[1] == inclusion.curve_names.index("interface")]
    )


def test_the_command_line_extrudes(tmp_path: Path) -> None:
    out = tmp_path / "plate.msh"
    run = run_cli("mesh", case_file("plate_hole"), "--size", str(COARSE), "--extrude", "0.2",
                  "--layers", "2", "--order", "2", "--serendipity", "-o", out, "-o", tmp_path / "plate.inp",
                  "--msh-binary", "-q")
    assert run.returncode == 0, run.stderr
    back = meshio.read(out)
    (hexes,) = [c.data for c in back.cells if c.type == "hexahedron20"]
    assert len(hexes) % 2 == 0 and np.isclose(back.points[:, 2].max(), 0.2)
    assert "*ELEMENT, TYPE=C3D20\n" in (tmp_path / "plate.inp").read_text()
    assert isinstance(squarepack.mesh(squarepack.load_case(case_file("plate_hole"), size=COARSE)).extrude(1), Extruded)
