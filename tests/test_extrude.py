"""Extrusion into hexahedra and wedges (squarepack.extrude): counts, groups, volume and
Jacobians, read back by Gmsh (every .msh kind), meshio (.vtu) and CalculiX (.inp: its face
numbers, and a thick plate with a hole whose stress concentration is the 2D one's).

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
from squarepack.msh import GMSH_ORDER
from test_solvers import POISSON, RADIUS, SIGMA, WIDTH, YOUNG, _frd_stresses, _quarter_plate, _surface_faces, heywood_kt

#: Height and layers of the extrusions checked (3 layers: the middle one touches neither cap).
HEIGHT, LAYERS = 0.3, 3
#: The issue's bound on the extruded volume against the 2D area × height.
VOLUME_RTOL = 1e-9
#: plate_hole at a coarse size: about 170 quads (and 6 triangles quad-dominant), so every check
#: runs in a second.
COARSE = 0.1
#: The kinds of extrusion: name → (order, serendipity, mesh kind, hexahedron type, wedge type).
VARIANTS = {
    "hex8": (1, False, "all-quad", "hexahedron", None),
    "hex20": (2, True, "all-quad", "hexahedron20", None),
    "hex27": (2, False, "all-quad", "hexahedron27", None),
    "hex8+wedge6": (1, False, "quad-dominant", "hexahedron", "wedge"),
    "hex20+wedge15": (2, True, "quad-dominant", "hexahedron20", "wedge15"),
    "hex27+wedge18": (2, False, "quad-dominant", "hexahedron27", "wedge18"),
}
NODES = {"hexahedron": 8, "hexahedron20": 20, "hexahedron27": 27, "wedge": 6, "wedge15": 15, "wedge18": 18}
GMSH_TYPE = {"hexahedron": 5, "hexahedron20": 17, "hexahedron27": 12, "wedge": 6, "wedge15": 18, "wedge18": 13}
GMSH_FACE_TYPE = {"quad": 3, "quad8": 16, "quad9": 10, "triangle": 2, "triangle6": 9}
#: Where a node of an element with straight sides may be off its reference position (see the test).
NODE_ATOL = 1e-9
CCX_TIMEOUT_S = 600


@pytest.fixture(scope="module")
def results() -> dict[str, squarepack.Result]:
    case = squarepack.load_case(case_file("plate_hole"), size=COARSE)
    out = {}
    for name, (order, serendipity, kind, _, _) in VARIANTS.items():
        out[name] = squarepack.mesh(case, mesh=kind, order=order, serendipity=serendipity)
    assert len(out["hex8+wedge6"].triangles) > 0  # the quad-dominant mesh has wedges to make
    return out


def _straight_case(tmp_path: Path, kind: str) -> squarepack.Case:
    """An L-shaped plate with a square hole: every side straight, so every node of an element
    sits where the linear map of its corners puts the reference element's node."""
    path = tmp_path / "straight.json"
    path.write_text(json.dumps({
        "format": "squarepack-case/1", "name": "straight", "mesh": kind,
        "domain": {"outer": {"polygon": [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]},
                   "holes": [{"polygon": [[0.3, 0.3], [0.6, 0.3], [0.6, 0.6], [0.3, 0.6]]}]},
        "size": 0.15, "direction": "boundary",
    }))
    return squarepack.load_case(path)


def _two_d(result: squarepack.Result) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    h = result.high_order
    return (result.points, result.quads, result.triangles) if h is None else (h.points, h.quads, h.triangles)


def _total(groups: dict[str, np.ndarray]) -> int:
    return sum(len(v) for v in groups.values())


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_counts_groups_and_levels(results: dict, variant: str) -> None:
    result = results[variant]
    order, _, _, hexes, wedges = VARIANTS[variant]
    solid = result.extrude(HEIGHT, LAYERS)
    points2, quads2, triangles2 = _two_d(result)
    assert list(solid.cells) == [hexes] + ([wedges] if wedges else [])
    assert solid.cells[hexes].shape == (len(quads2) * LAYERS, NODES[hexes])
    if wedges:
        assert solid.cells[wedges].shape == (len(triangles2) * LAYERS, NODES[wedges])
    n2, corners = len(points2), len(result.points)
    expected_nodes = {
        "hexahedron": n2 * (LAYERS + 1),
        "hexahedron27": n2 * (2 * LAYERS + 1),
        # the 2D mesh at every layer boundary, and a node halfway up every vertical edge
        "hexahedron20": n2 * (LAYERS + 1) + corners * LAYERS,
    }[hexes]
    assert solid.points.shape == (expected_nodes, 3)
    everything = np.concatenate([c.ravel() for c in solid.cells.values()])
    assert len(np.unique(everything)) == expected_nodes  # every node is used
    for cells in solid.cells.values():
        assert all(len(set(row)) == cells.shape[1] for row in cells)  # none twice in a cell
    # the 2D nodes at z = 0 keep their ids; the levels are equally spaced and end at H exactly
    np.testing.assert_array_equal(solid.points[:n2, :2], points2)
    levels = np.unique(solid.points[:, 2])
    np.testing.assert_allclose(levels, np.linspace(0, HEIGHT, LAYERS * order + 1), rtol=0, atol=1e-15)
    assert levels[0] == 0.0 and levels[-1] == HEIGHT
    # groups: caps, a side per loop, the domain's cells
    assert solid.groups == {"outer": 2, "hole_1": 2, "domain": 3, "bottom": 2, "top": 2}
    for cap, z in (("bottom", 0.0), ("top", HEIGHT)):
        faces = solid.faces(cap)
        assert {k: len(v) for k, v in faces.items()} == {
            k: n for k, n in ((result.high_order.quad_type if order == 2 else "quad", len(quads2)),
                              ("triangle6" if order == 2 else "triangle", len(triangles2))) if n
        }
        assert all(np.all(solid.points[f, 2] == z) for f in faces.values())
        assert solid.count(cap) == len(quads2) + len(triangles2)
    edges, loop = result.boundary_edges()
    for i, name in enumerate(result.loop_names):
        faces = solid.faces(name)
        assert _total(faces) == np.count_nonzero(loop == i) * LAYERS
        assert list(faces) == [result.high_order.quad_type if order == 2 else "quad"]
        # the side nodes are the nodes above the loop's 2D nodes
        assert set(np.unique(np.concatenate([f.ravel() for f in faces.values()])).tolist()) == set(
            solid.node_sets[name].tolist()
        )
    assert {k: len(v) for k, v in solid.elements("domain").items()} == {k: len(v) for k, v in solid.cells.items()}
    assert len(solid.node_sets["bottom"]) == n2


def _corner_map(kind: str, corners: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """The linear map of each cell's corners (m, 8 or 6, 3) at Gmsh's reference points (k, 3):
    trilinear on the ±1 cube (corners 0-3 at ζ = −1 counter-clockwise, 4-7 above), or, for a
    prism, barycentric in (u, v) on the unit triangle times linear in w ∈ [−1, 1]."""
    if kind.startswith("hexahedron"):
        signs = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                          [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], dtype=float)
        shape = np.prod(1 + ref[:, None, :] * signs[None, :, :], axis=2) / 8  # (k, 8)
    else:
        u, v, w = ref.T
        tri = np.column_stack([1 - u - v, u, v])
        shape = np.hstack([tri * ((1 - w) / 2)[:, None], tri * ((1 + w) / 2)[:, None]])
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
@pytest.mark.parametrize("variant", list(VARIANTS))
def test_gmsh_reads_every_extruded_msh(tmp_path: Path, results: dict, variant: str, version: str, binary: bool) -> None:
    result = results[variant]
    solid = result.extrude(HEIGHT, LAYERS)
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

        for name in solid.groups:
            assert count(name) == solid.count(name), name
        types, elements, _ = gmsh.model.mesh.getElements(3)
        assert {int(t): len(e) for t, e in zip(types, elements)} == {
            GMSH_TYPE[k]: len(c) for k, c in solid.cells.items()
        }
        volume = 0.0
        for kind in solid.cells:
            # Positive Jacobians at Gmsh's Gauss points and (order 2) at every node of the cell.
            part, dets = _integrate(gmsh, GMSH_TYPE[kind])
            volume += part
            assert dets.min() > 0, kind
            if NODES[kind] > 8:
                _, _, _, _, local_nodes, _ = gmsh.model.mesh.getElementProperties(GMSH_TYPE[kind])
                _, at_nodes, _ = gmsh.model.mesh.getJacobians(GMSH_TYPE[kind], local_nodes)
                assert np.min(at_nodes) > 0, kind
        # The volume is the 2D area times the height: the bottom cap's area by the same rules.
        (bottom_entity,) = gmsh.model.getEntitiesForPhysicalGroup(*groups["bottom"])
        area = sum(_integrate(gmsh, GMSH_FACE_TYPE[k], bottom_entity)[0] for k in solid.faces("bottom"))
        assert volume == pytest.approx(area * HEIGHT, rel=VOLUME_RTOL)
        assert area == pytest.approx(result.report["area"], rel=1e-2)
    finally:
        gmsh.finalize()


@pytest.mark.parametrize("order, serendipity", [(1, False), (2, True), (2, False)],
                         ids=["hex8+wedge6", "hex20+wedge15", "hex27+wedge18"])
def test_gmsh_node_order_is_gmsh_reference_element(tmp_path: Path, order: int, serendipity: bool) -> None:
    """Each node Gmsh reads sits where Gmsh's reference element puts it (straight sides: the
    linear map of the corners), and meshio's own Gmsh ↔ VTK tables give our cells back."""
    result = squarepack.mesh(_straight_case(tmp_path, "quad-dominant"), order=order, serendipity=serendipity)
    assert len(result.triangles) > 0
    solid = result.extrude(1.0, 2)
    path = tmp_path / "straight.msh"
    solid.write(str(path))
    gmsh = _gmsh()
    try:
        gmsh.open(str(path))
        tags, coords, _ = gmsh.model.mesh.getNodes()
        xyz = np.empty((int(tags.max()) + 1, 3))
        xyz[tags] = np.asarray(coords).reshape(-1, 3)
        for kind in solid.cells:
            _, elem_nodes = gmsh.model.mesh.getElementsByType(GMSH_TYPE[kind])
            _, _, _, n_nodes, local, _ = gmsh.model.mesh.getElementProperties(GMSH_TYPE[kind])
            nodes = xyz[np.asarray(elem_nodes).reshape(-1, n_nodes)]
            corners = 8 if kind.startswith("hexahedron") else 6
            # A node in the wrong place is off by a side's length (0.15); the mid-edge nodes
            # are made in the core's local frame and mapped back, off their chord's middle by
            # up to 8·10⁻¹¹.
            expected = _corner_map(kind, nodes[:, :corners], np.asarray(local).reshape(-1, 3))
            np.testing.assert_allclose(nodes, expected, rtol=0, atol=NODE_ATOL, err_msg=kind)
    finally:
        gmsh.finalize()
    back = meshio.read(path)
    for kind, cells in solid.cells.items():
        (read,) = [c.data for c in back.cells if c.type == kind]
        # meshio 5.3.5 has no Gmsh ↔ VTK table for the 18-node wedge: it reads Gmsh's order.
        np.testing.assert_array_equal(read, cells[:, GMSH_ORDER[kind]] if kind == "wedge18" else cells)


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_meshio_reads_the_vtu_back_with_its_groups(tmp_path: Path, results: dict, variant: str) -> None:
    solid = results[variant].extrude(HEIGHT, LAYERS)
    path = tmp_path / "solid.vtu"
    solid.write(str(path))
    # meshio maps VTK's type numbers (12, 25, 29, 13, 26, 32) to its own names: the types read
    # are the ones written
    back = meshio.read(path)
    np.testing.assert_array_equal(back.points, solid.points)
    blocks: dict[str, list[np.ndarray]] = {}
    for cb in back.cells:
        blocks.setdefault(cb.type, []).append(cb.data)
    for kind, cells in solid.cells.items():
        read = np.concatenate(blocks[kind])
        # meshio's VTU reader turns a linear wedge's triangles over (it follows vtkWedge's
        # documentation); VTK itself puts our wedges' nodes at its parametric coordinates with
        # det J > 0 (VTK 9.7.2, checked by hand), as Gmsh does.
        np.testing.assert_array_equal(read, cells[:, [0, 2, 1, 3, 5, 4]] if kind == "wedge" else cells)
    for name in solid.groups:
        member = np.concatenate(back.cell_data[name])
        assert int(member.sum()) == solid.count(name), name
    for name, nodes in solid.node_sets.items():
        assert int(back.point_data[name].sum()) == len(nodes), name


def _dat_total_force(dat: Path) -> np.ndarray:
    """The total of the last ``*NODE PRINT ... TOTALS=ONLY`` block of a CalculiX .dat file."""
    totals = re.findall(r"total force \(fx,fy,fz\).*?\n\s*\n\s*(\S+)\s+(\S+)\s+(\S+)", dat.read_text())
    assert totals, dat.read_text()[-2000:]
    return np.array([float(v) for v in totals[-1]])


def _square_with_sides(tmp_path: Path, kind: str) -> squarepack.Case:
    """The unit square with its sides named, the cross at 30°: quad-dominant, triangles (so
    wedges) touch every side."""
    path = tmp_path / "square.json"
    path.write_text(json.dumps({
        "format": "squarepack-case/2", "name": "square", "mesh": kind,
        "curves": {"south": {"polyline": [[0, 0], [1, 0]]}, "east": {"polyline": [[1, 0], [1, 1]]},
                   "north": {"polyline": [[1, 1], [0, 1]]}, "west": {"polyline": [[0, 1], [0, 0]]}},
        "regions": [{"name": "plate", "outer": ["south", "east", "north", "west"]}],
        "size": 0.1, "direction": {"angle": 30},
    }))
    return squarepack.load_case(path)


@pytest.mark.parametrize("kind", ["all-quad", "quad-dominant"])
@pytest.mark.parametrize("order, elements", [(1, ("C3D8", "C3D6")), (2, ("C3D20", "C3D15"))])
def test_calculix_face_numbers(tmp_path: Path, kind: str, order: int, elements: tuple[str, str]) -> None:
    """A block pressed on one face group and held on the opposite one: the reaction is the
    pressure times the area, so our faces S1 (bottom), S2 (top) and S3–S6 (a side) of bricks
    and wedges are CalculiX's, oriented as it expects."""
    ccx = shutil.which("ccx")
    assert ccx, "CalculiX ccx is not installed (apt-get install calculix-ccx; .ci/run does)"
    result = squarepack.mesh(_square_with_sides(tmp_path, kind), order=order, serendipity=order == 2)
    thickness = 0.5
    solid = result.extrude(thickness, 2)
    job = tmp_path / "block.inp"
    solid.write(str(job))
    inp = job.read_text()
    assert f"*ELEMENT, TYPE={elements[0]}\n" in inp
    assert (f"*ELEMENT, TYPE={elements[1]}\n" in inp) == (kind == "quad-dominant")
    faces = {name: _surface_faces(inp, name) for name in ("bottom", "top", "east")}
    assert {s for _, s in faces["bottom"]} == {1} and {s for _, s in faces["top"]} == {2}
    assert len(faces["bottom"]) == len(faces["top"]) == len(result.quads) + len(result.triangles)
    hexes = len(solid.cells["hexahedron" if order == 1 else "hexahedron20"])
    on_wedges = [s for e, s in faces["east"] if e > hexes]
    if kind == "quad-dominant":
        assert on_wedges and set(on_wedges) <= {3, 4, 5}  # wedges along the side, faces S3-S5
    pressure = 10.0
    for loaded, held, expected in (("top", "bottom", [0, 0, 1.0]), ("bottom", "top", [0, 0, -1.0]),
                                   ("east", "west", [thickness, 0, 0])):
        job.write_text(inp + (
            f"*MATERIAL, NAME=STEEL\n*ELASTIC\n{YOUNG}, {POISSON}\n"
            "*SOLID SECTION, ELSET=domain, MATERIAL=STEEL\n"
            f"*STEP\n*STATIC\n*BOUNDARY\n{held}, 1, 3\n*DSLOAD\n{loaded}, P, {pressure}\n"
            f"*NODE PRINT, NSET={held}, TOTALS=ONLY\nRF\n*END STEP\n"
        ))
        run = subprocess.run([ccx, "-i", "block"], cwd=tmp_path, capture_output=True, text=True,
                             timeout=CCX_TIMEOUT_S)
        assert run.returncode == 0 and "Job finished" in run.stdout, run.stdout[-2000:] + run.stderr[-2000:]
        force = _dat_total_force(tmp_path / "block.dat")
        # A pressure pushes into the solid; the held face's reaction is the opposite of the
        # load: the pressure times the face's area (the unit square, or 1 × the thickness).
        np.testing.assert_allclose(force, pressure * np.array(expected), atol=1e-6 * pressure,
                                   err_msg=f"{loaded} loaded, {held} held")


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
    assert list(solid.cells) == ["hexahedron20"]
    job = tmp_path / "plate3d.inp"
    solid.write(str(job), element="C3D20")
    inp = job.read_text()
    assert "*ELEMENT, TYPE=C3D20\n" in inp
    loaded = _surface_faces(inp, "loaded")
    assert len(loaded) == solid.count("loaded") and {s for _, s in loaded} <= {3, 4, 5, 6}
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
    order = np.argsort(points[at_hole, 2])
    kz, zs = kt[order], points[at_hole, 2][order]
    # the average through the thickness, trapezoids on the levels
    kt_mean = float(np.sum((kz[1:] + kz[:-1]) / 2 * np.diff(zs)) / PLATE_HALF_THICKNESS)
    expected = heywood_kt(2 * RADIUS / WIDTH)
    print(f"3D Kt at the hole: mid-plane {kz[0]:.4f}, face {kz[-1]:.4f}, "
          f"mean {kt_mean:.4f}; Heywood (plane stress) {expected:.4f}")
    assert abs(kt_mean - expected) <= KT_3D_TOLERANCE * expected, (kt_mean, expected)
    assert kz[0] > kt_mean > kz[-1], kz  # the mid-plane above the mean, the free face below
    far = int(np.argmin(np.hypot(points[:, 0] - 1.5, points[:, 1] - WIDTH / 4) + points[:, 2]))
    assert stress[far + 1][0] == pytest.approx(SIGMA, rel=0.01)


def test_inp_groups_and_refusals(tmp_path: Path, results: dict) -> None:
    solid = results["hex20+wedge15"].extrude(HEIGHT, LAYERS)
    path = tmp_path / "solid.inp"
    solid.write(str(path), element="c3d20r")
    inp = path.read_text()
    assert "*ELEMENT, TYPE=C3D20R\n" in inp and "*ELEMENT, TYPE=C3D15\n" in inp
    assert "*ELSET, ELSET=domain\n" in inp
    for name in ("bottom", "top", "outer", "hole_1"):
        assert f"*NSET, NSET={name}\n" in inp
        assert len(_surface_faces(inp, name)) == solid.count(name)
    with pytest.raises(squarepack.InputError, match="C3D20"):
        solid.write(str(tmp_path / "x.inp"), element="C3D8")
    with pytest.raises(squarepack.InputError, match="brick"):
        solid.write(str(tmp_path / "x.inp"), element="CPS8")
    for lagrange in ("hex27", "hex27+wedge18"):
        with pytest.raises(squarepack.InputError, match="--serendipity"):
            results[lagrange].extrude(HEIGHT).write(str(tmp_path / "x.inp"))
    with pytest.raises(squarepack.InputError, match=r"\.msh, \.vtu or \.inp"):
        solid.write(str(tmp_path / "x.vtk"))
    with pytest.raises(squarepack.InputError, match="extruded mesh"):
        results["hex8"].write(str(tmp_path / "x.inp"), element="C3D8")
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
        results["hex8"].extrude(height, layers)
    assert str(err.value) == words


def test_a_case_of_regions_and_colliding_names() -> None:
    inclusion = squarepack.mesh(squarepack.load_case(case_file("plate_inclusion")))
    with pytest.raises(squarepack.InputError, match="group named 'bottom'"):
        inclusion.extrude(1.0)
    with pytest.raises(squarepack.InputError, match="two names"):
        inclusion.extrude(1.0, bottom="z0", top="z0")
    solid = inclusion.extrude(0.5, 2, bottom="z0", top="z1")
    # a group of hexahedra per region, and "domain" holding them all
    assert {name for name, dim in solid.groups.items() if dim == 3} == {"domain", "matrix", "inclusion"}
    assert solid.count("matrix") + solid.count("inclusion") == solid.count("domain")
    assert solid.count("matrix") == 2 * np.count_nonzero(inclusion.element_region == 0)
    edges, curve = inclusion.curve_edges()
    assert solid.count("interface") == 2 * np.count_nonzero(curve == inclusion.curve_names.index("interface"))


def test_the_command_line_extrudes(tmp_path: Path) -> None:
    out = tmp_path / "plate.msh"
    run = run_cli("mesh", case_file("plate_hole"), "--size", str(COARSE), "--extrude", "0.2",
                  "--layers", "2", "--order", "2", "--serendipity", "--mesh", "quad-dominant",
                  "-o", out, "-o", tmp_path / "plate.inp", "--msh-binary", "-q")
    assert run.returncode == 0, run.stderr
    back = meshio.read(out)
    kinds = {c.type: len(c.data) for c in back.cells if c.dim == 3}
    assert set(kinds) == {"hexahedron20", "wedge15"} and all(n % 2 == 0 for n in kinds.values())
    assert np.isclose(back.points[:, 2].max(), 0.2)
    inp = (tmp_path / "plate.inp").read_text()
    assert "*ELEMENT, TYPE=C3D20\n" in inp and "*ELEMENT, TYPE=C3D15\n" in inp
