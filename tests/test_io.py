"""Mesh files through squarepack.io: every format reads back with the same points, cells
and named groups, and a .msh file opens in Gmsh itself."""

from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np
import pytest

from squarepack.io import DOMAIN_GROUP, read_mesh, to_meshio, write_mesh

LOOPS = ["outer", "hole_1"]


def _ring(nodes: list[int]) -> np.ndarray:
    return np.array([[nodes[k], nodes[(k + 1) % len(nodes)]] for k in range(len(nodes))])


@pytest.fixture
def problem() -> dict[str, np.ndarray | list[str]]:
    """A 3 × 3 grid with the middle cell removed (one hole) and a corner cell split into two
    triangles: quads, triangles and two boundary loops, as the mesher hands them over."""
    n = 3
    idx = lambda i, j: j * (n + 1) + i  # noqa: E731
    points = np.array([[i * 0.5, j * 0.5] for j in range(n + 1) for i in range(n + 1)])
    quads = np.array(
        [
            [idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)]
            for j in range(n)
            for i in range(n)
            if (i, j) not in ((0, 0), (1, 1))
        ]
    )
    triangles = np.array([[idx(0, 0), idx(1, 0), idx(1, 1)], [idx(0, 0), idx(1, 1), idx(0, 1)]])
    outer = (
        [idx(i, 0) for i in range(n)]
        + [idx(n, j) for j in range(n)]
        + [idx(i, n) for i in range(n, 0, -1)]
        + [idx(0, j) for j in range(n, 0, -1)]
    )
    hole = [idx(1, 1), idx(1, 2), idx(2, 2), idx(2, 1)]  # clockwise: the domain is on its left
    edges = np.vstack([_ring(outer), _ring(hole)])
    edge_loop = np.array([0] * len(outer) + [1] * len(hole))
    node_loop = np.full(len(points), -1)
    node_loop[outer] = 0
    node_loop[hole] = 1
    return {
        "points": points,
        "quads": quads,
        "triangles": triangles,
        "boundary_edges": edges,
        "boundary_edge_loop": edge_loop,
        "loop_names": LOOPS,
        "node_loop": node_loop,
    }


@pytest.fixture
def mesh(problem: dict) -> meshio.Mesh:
    return to_meshio(**problem)


def _cells(m: meshio.Mesh, kind: str) -> np.ndarray:
    blocks = [c.data for c in m.cells if c.type == kind]
    return np.concatenate(blocks) if blocks else np.zeros((0, 0), dtype=int)


def _line_tags(m: meshio.Mesh) -> dict[tuple[int, int], int]:
    """Physical tag of each boundary line, keyed by its sorted end nodes."""
    out = {}
    for cb, tags in zip(m.cells, m.cell_data["gmsh:physical"], strict=True):
        if cb.type == "line":
            for (a, b), t in zip(cb.data, tags, strict=True):
                out[(min(a, b), max(a, b))] = int(t)
    return out


def _expected_line_tags(problem: dict) -> dict[tuple[int, int], int]:
    return {
        (min(a, b), max(a, b)): int(loop) + 1
        for (a, b), loop in zip(
            problem["boundary_edges"], problem["boundary_edge_loop"], strict=True
        )
    }


def test_to_meshio_carries_groups_every_way(problem: dict, mesh: meshio.Mesh) -> None:
    assert mesh.points.shape == (16, 3) and np.all(mesh.points[:, 2] == 0)
    assert [c.type for c in mesh.cells] == ["quad", "triangle", "line", "line"]
    assert {k: v.tolist() for k, v in mesh.field_data.items()} == {
        "outer": [1, 1],
        "hole_1": [2, 1],
        DOMAIN_GROUP: [3, 2],
    }
    assert _line_tags(mesh) == _expected_line_tags(problem)
    assert [len(s) for s in mesh.cell_sets[DOMAIN_GROUP]] == [7, 2, 0, 0]
    assert [len(s) for s in mesh.cell_sets["hole_1"]] == [0, 0, 0, 4]
    assert sorted(mesh.point_sets["hole_1"].tolist()) == [5, 6, 9, 10]
    assert len(mesh.point_sets["outer"]) == 12


def test_to_meshio_without_triangles_has_no_triangle_block(problem: dict) -> None:
    problem["triangles"] = np.zeros((0, 3), dtype=int)
    m = to_meshio(**problem)
    assert [c.type for c in m.cells] == ["quad", "line", "line"]


@pytest.mark.parametrize(
    "bad, message",
    [
        ({"loop_names": ["a", "a"]}, "distinct"),
        ({"loop_names": ["outer", DOMAIN_GROUP]}, "distinct"),
        ({"loop_names": ["outer"]}, "names loop 1"),
        ({"quads": np.array([[0, 1, 2, 99]])}, "outside"),
        ({"node_loop": np.zeros(3, dtype=int)}, "node_loop has 3"),
    ],
)
def test_to_meshio_rejects_inconsistent_input(problem: dict, bad: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        to_meshio(**{**problem, **bad})


FORMATS = [
    ("mesh.msh", None, "4.1 0 ", False),
    ("mesh.msh", None, "4.1 1 ", True),
    ("mesh22.msh", "msh22", "2.2 0 ", False),
    ("mesh22.msh", "msh22", "2.2 1 ", True),
    ("mesh.vtu", None, None, False),
    ("mesh.inp", None, None, False),
]


@pytest.mark.parametrize("name, fmt, version, binary", FORMATS)
def test_written_file_reads_back_the_same(
    tmp_path: Path,
    problem: dict,
    mesh: meshio.Mesh,
    name: str,
    fmt: str | None,
    version: str | None,
    binary: bool,
) -> None:
    path = tmp_path / name
    write_mesh(mesh, path, fmt=fmt, binary=binary)
    assert path.stat().st_size > 0
    back = meshio.read(path)
    np.testing.assert_array_equal(back.points[:, :2], problem["points"])
    np.testing.assert_array_equal(_cells(back, "quad"), problem["quads"])
    np.testing.assert_array_equal(_cells(back, "triangle"), problem["triangles"])

    if path.suffix == ".msh":
        assert path.read_bytes().split(b"\n")[1].decode().startswith(version)
        assert {k: v.tolist() for k, v in back.field_data.items()} == {
            k: v.tolist() for k, v in mesh.field_data.items()
        }
        assert _line_tags(back) == _expected_line_tags(problem)
    elif path.suffix == ".vtu":
        # The tags travel as cell data, the names as field data and as one array per group.
        assert _line_tags(back) == _expected_line_tags(problem)
        assert {k: v.tolist() for k, v in back.field_data.items()} == {
            k: v.tolist() for k, v in mesh.field_data.items()
        }
        firsts = np.cumsum([0] + [len(c.data) for c in mesh.cells])
        for group, per_block in mesh.cell_sets.items():
            # meshio joins the consecutive line blocks on reading: compare over all cells.
            got = np.flatnonzero(np.concatenate(back.cell_data[group])).tolist()
            want = np.concatenate([f + np.asarray(i) for f, i in zip(firsts, per_block)]).tolist()
            assert got == want, group
        for group, nodes in mesh.point_sets.items():
            assert np.flatnonzero(back.point_data[group]).tolist() == sorted(nodes.tolist()), group
    else:
        # Abaqus: boundary loops as node sets, all plane elements in the domain set, no lines.
        assert not [c for c in back.cells if c.type == "line"]
        for i, loop in enumerate(LOOPS):
            expected = np.flatnonzero(problem["node_loop"] == i)
            np.testing.assert_array_equal(np.sort(back.point_sets[loop]), expected)
        assert sum(len(s) for s in back.cell_sets[DOMAIN_GROUP]) == 9
        text = path.read_text()
        assert "*ELEMENT, TYPE=CPS4" in text and "*ELEMENT, TYPE=CPS3" in text

    p, q, t = read_mesh(path)
    np.testing.assert_array_equal(p, problem["points"])
    np.testing.assert_array_equal(q, problem["quads"])
    np.testing.assert_array_equal(t, problem["triangles"])


def test_msh_opens_in_gmsh_with_its_physical_groups(tmp_path: Path, mesh: meshio.Mesh) -> None:
    """Every .msh kind written (4.1 and 2.2, ASCII and binary) opens in Gmsh with the same
    nodes, elements and groups."""
    import gmsh  # .ci/run installs it: this read-back must run, never skip

    for name, fmt, binary in (("mesh.msh", None, False), ("mesh.msh", None, True),
                              ("mesh22.msh", "msh22", False), ("mesh22.msh", "msh22", True)):
        path = tmp_path / name
        write_mesh(mesh, path, fmt=fmt, binary=binary)
        gmsh.initialize(["-noenv"], readConfigFiles=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.open(str(path))
            groups = {
                gmsh.model.getPhysicalName(dim, tag): (dim, tag)
                for dim, tag in gmsh.model.getPhysicalGroups()
            }
            assert groups == {"outer": (1, 1), "hole_1": (1, 2), DOMAIN_GROUP: (2, 3)}
            node_tags, _, _ = gmsh.model.mesh.getNodes()
            assert len(node_tags) == 16
            lines = 0
            for loop in ("outer", "hole_1"):
                for entity in gmsh.model.getEntitiesForPhysicalGroup(*groups[loop]):
                    _, elems, _ = gmsh.model.mesh.getElements(1, entity)
                    lines += sum(len(e) for e in elems)
            assert lines == 16
            counts = {}
            for entity in gmsh.model.getEntitiesForPhysicalGroup(*groups[DOMAIN_GROUP]):
                types, elems, _ = gmsh.model.mesh.getElements(2, entity)
                for ty, el in zip(types, elems, strict=True):
                    counts[int(ty)] = counts.get(int(ty), 0) + len(el)
            assert counts == {2: 2, 3: 7}  # Gmsh types: 2 triangle, 3 quad
        finally:
            gmsh.finalize()


def test_other_meshio_formats_pass_through(
    tmp_path: Path, problem: dict, mesh: meshio.Mesh
) -> None:
    path = tmp_path / "mesh.vtk"
    write_mesh(mesh, path)
    p, q, t = read_mesh(path)
    np.testing.assert_array_equal(q, problem["quads"])
    write_mesh(mesh, tmp_path / "mesh.anything", fmt="vtu")
    assert meshio.read(tmp_path / "mesh.anything", file_format="vtu").points.shape == (16, 3)


def test_unknown_extension_names_it_and_the_supported_ones(
    tmp_path: Path, mesh: meshio.Mesh
) -> None:
    with pytest.raises(ValueError, match=r"'\.xyz'.*\.msh.*\.vtu"):
        write_mesh(mesh, tmp_path / "mesh.xyz")
    with pytest.raises(ValueError, match=r"unknown mesh format 'nope'.*msh22"):
        write_mesh(mesh, tmp_path / "mesh.msh", fmt="nope")


def test_msh_read_back_converts_to_inp(tmp_path: Path, mesh: meshio.Mesh) -> None:
    write_mesh(mesh, tmp_path / "mesh.msh")
    write_mesh(meshio.read(tmp_path / "mesh.msh"), tmp_path / "mesh.inp")
    back = meshio.read(tmp_path / "mesh.inp")
    assert sum(len(c.data) for c in back.cells) == 9


def test_abaqus_rejects_set_names_it_cannot_parse(tmp_path: Path, problem: dict) -> None:
    m = to_meshio(**{**problem, "loop_names": ["outer wall", "hole"]})
    with pytest.raises(ValueError, match="outer wall"):
        write_mesh(m, tmp_path / "mesh.inp")


def test_read_mesh_keeps_corners_of_higher_order_cells(tmp_path: Path) -> None:
    pts = np.array(
        [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0], [1, 0.5], [0.5, 1], [0, 0.5], [0.5, 0.5]]
    )
    meshio.write(tmp_path / "q9.vtu", meshio.Mesh(pts, [("quad9", np.arange(9)[None, :])]))
    p, q, t = read_mesh(tmp_path / "q9.vtu")
    assert q.tolist() == [[0, 1, 2, 3]] and t.shape == (0, 3) and p.shape == (9, 2)


def test_read_mesh_rejects_non_planar_and_element_free_meshes(tmp_path: Path) -> None:
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 1.0], [0, 1, 0]])
    meshio.write(tmp_path / "bent.vtu", meshio.Mesh(pts, [("quad", [[0, 1, 2, 3]])]))
    with pytest.raises(ValueError, match="not a planar mesh"):
        read_mesh(tmp_path / "bent.vtu")
    meshio.write(tmp_path / "lines.vtu", meshio.Mesh(pts[:2], [("line", [[0, 1]])]))
    with pytest.raises(ValueError, match=r"no quad or triangle cells \(found \['line'\]\)"):
        read_mesh(tmp_path / "lines.vtu")


# ---------------------------------------------------------------------------------------------
# The formats squarepack refuses to write, from Python as from the command line.


def _refused_extensions() -> list[str]:
    """Every extension meshio knows whose format would lose part of a squarepack mesh, or
    whose writer's module is not installed."""
    from importlib.util import find_spec

    from meshio import extension_to_filetypes

    from squarepack.io import MESH_WRITERS, MESH_WRITERS_REFUSED

    out = []
    for ext, kinds in sorted(extension_to_filetypes.items()):
        if ext in (".msh", ".inp"):
            continue  # written by squarepack.io
        need = MESH_WRITERS.get(kinds[0])
        if kinds[0] in MESH_WRITERS_REFUSED or (need is not None and find_spec(need) is None):
            out.append(ext)
    return out


@pytest.fixture(scope="module")
def small_result():
    import squarepack
    from conftest import case_file

    return squarepack.mesh(squarepack.load_case(case_file("square_aligned")))


def test_refused_extensions_cover_the_refused_formats() -> None:
    from squarepack.io import MESH_WRITERS_REFUSED

    exts = _refused_extensions()
    assert {".stl", ".off", ".obj", ".med"} <= set(exts)
    assert len(exts) >= len(MESH_WRITERS_REFUSED)


@pytest.mark.parametrize("ext", _refused_extensions())
def test_result_write_refuses_each_refused_extension_and_writes_nothing(
    tmp_path: Path, small_result, ext: str
) -> None:
    from squarepack import InputError

    path = tmp_path / f"mesh{ext}"
    with pytest.raises(InputError) as err:
        small_result.write(path)
    message = str(err.value)
    assert message.startswith(str(path)), message
    assert "cannot write" in message or "not installed" in message, message
    assert ".vtu" in message or "pip install" in message, message
    assert list(tmp_path.iterdir()) == []


def test_result_write_refuses_a_refused_fmt_and_names_why(tmp_path: Path, small_result) -> None:
    from squarepack import InputError

    with pytest.raises(InputError, match="STL holds only triangles"):
        small_result.write(tmp_path / "mesh.vtu", fmt="stl")
    assert list(tmp_path.iterdir()) == []
    small_result.write(tmp_path / "mesh.vtu")
    assert meshio.read(tmp_path / "mesh.vtu").points.shape[0] == len(small_result.points)


def test_check_writable_names_the_writer_of_each_accepted_name(tmp_path: Path) -> None:
    from squarepack.io import check_writable, writable_extensions, writable_formats

    assert check_writable("a.msh") == "msh41"
    assert check_writable("a.msh", "msh22") == "gmsh22"
    assert check_writable("a.inp") == "inp"
    assert check_writable("a.vol.gz") == "netgen"
    for ext in writable_extensions():
        check_writable(tmp_path / f"m{ext}")
    for fmt in writable_formats():
        check_writable(tmp_path / "m.anything", fmt)
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------------------------
# The Abaqus element family, the binary option, and the chunked formatting.


@pytest.mark.parametrize("element, quad, tri", [("CPS4", "CPS4", "CPS3"), ("cpe4", "CPE4", "CPE3"),
                                                ("CAX4", "CAX4", "CAX3")])
def test_inp_writes_the_element_family_asked_for(
    tmp_path: Path, mesh: meshio.Mesh, element: str, quad: str, tri: str
) -> None:
    path = tmp_path / "mesh.inp"
    write_mesh(mesh, path, element=element)
    text = path.read_text()
    assert f"*ELEMENT, TYPE={quad}\n" in text and f"*ELEMENT, TYPE={tri}\n" in text
    assert text.count("*ELEMENT,") == 2
    # meshio's reader knows no CPE4: count the data lines of the element blocks.
    blocks = [part.split("*")[0].splitlines()[1:] for part in text.split("*ELEMENT, TYPE=")[1:]]
    assert [len(b) for b in blocks] == [7, 2]
    assert [len(b[0].split(", ")) for b in blocks] == [5, 4]


@pytest.mark.parametrize(
    "kwargs, name, message",
    [
        ({"element": "CPS8"}, "mesh.inp", "8-node elements need a second-order mesh.*use CPS4"),
        ({"element": "CAX8"}, "mesh.inp", "use CAX4"),
        ({"element": "CPS3"}, "mesh.inp", "not an element family; use one of CPS4, CPE4, CAX4"),
        ({"element": "CPE4"}, "mesh.msh", "applies to Abaqus .inp files"),
        ({"binary": True}, "mesh.vtu", "binary=True applies to Gmsh .msh files"),
        ({"binary": True}, "mesh.inp", "binary=True applies to Gmsh .msh files"),
    ],
)
def test_write_options_a_format_cannot_take_are_refused_and_nothing_written(
    tmp_path: Path, mesh: meshio.Mesh, kwargs: dict, name: str, message: str
) -> None:
    from squarepack import InputError

    with pytest.raises(InputError, match=message):
        write_mesh(mesh, tmp_path / name, **kwargs)
    assert list(tmp_path.iterdir()) == []


def test_axisymmetric_elements_refuse_a_mesh_left_of_the_axis(tmp_path: Path, problem: dict) -> None:
    from squarepack import InputError

    shifted = to_meshio(**{**problem, "points": problem["points"] - [0.5, 0.0]})
    with pytest.raises(InputError, match=r"axisymmetric \(x is the radius\).*x = -0.5"):
        write_mesh(shifted, tmp_path / "mesh.inp", element="CAX4")
    write_mesh(shifted, tmp_path / "mesh.inp", element="CPE4")  # plane elements do not mind


def test_inp_surfaces_are_the_element_faces_along_each_loop(tmp_path: Path, mesh: meshio.Mesh) -> None:
    """Each *SURFACE lists, for every edge of its loop, the (element, face) whose face is that
    edge, face k from corner k to k + 1 (Abaqus numbering), elements numbered quads first."""
    path = tmp_path / "mesh.inp"
    write_mesh(mesh, path)
    text = path.read_text()
    elements = [c.data.tolist() for c in mesh.cells if c.type in ("quad", "triangle")]
    faces = {}
    number = 1
    for block in elements:
        for nodes in block:
            for k in range(len(nodes)):
                faces[frozenset((nodes[k], nodes[(k + 1) % len(nodes)]))] = (number, k + 1)
            number += 1
    for cb, loop in zip([c for c in mesh.cells if c.type == "line"], LOOPS, strict=True):
        expected = sorted(faces[frozenset(edge)] for edge in cb.data.tolist())
        body = text.split(f"*SURFACE, NAME={loop}, TYPE=ELEMENT\n")[1].split("*")[0]
        got = [tuple(int(v) for v in line.replace("S", "").split(", ")) for line in body.splitlines()]
        assert got == expected, loop


def test_chunked_formatting_writes_every_row(tmp_path: Path, problem: dict, monkeypatch) -> None:
    """With chunks of 2 rows (and id lists longer than a line) every format still reads back
    whole: the chunk seams lose and repeat nothing."""
    from squarepack import _text

    monkeypatch.setattr(_text, "CHUNK_ROWS", 2)
    m = to_meshio(**problem)
    for name, fmt in (("m.msh", None), ("m22.msh", "msh22"), ("m.inp", None)):
        write_mesh(m, tmp_path / name, fmt=fmt)
        p, q, t = read_mesh(tmp_path / name)
        np.testing.assert_array_equal(p, problem["points"])
        np.testing.assert_array_equal(q, problem["quads"])
        np.testing.assert_array_equal(t, problem["triangles"])
    back = meshio.read(tmp_path / "m.inp")
    assert len(back.point_sets["outer"]) == 12  # 16 to a line: one full line is not all of it


def test_cli_element_and_binary_msh(tmp_path: Path) -> None:
    from conftest import case_file, run_cli

    inp, msh = tmp_path / "m.inp", tmp_path / "m.msh"
    run = run_cli("mesh", case_file("square_aligned"), "-q", "-o", inp, "--element", "cpe4",
                  "-o", msh, "--msh-binary", "--report", tmp_path / "r.json")
    assert run.returncode == 0, run.stderr
    assert "*ELEMENT, TYPE=CPE4\n" in inp.read_text()
    assert msh.read_bytes().split(b"\n")[1] == b"4.1 1 8"
    import json

    report = json.loads((tmp_path / "r.json").read_text())
    back = meshio.read(msh)
    assert len(back.points) == report["nodes"]
    assert sum(len(c.data) for c in back.cells if c.type == "quad") == report["quads"]


def test_format_rows_is_exact_text() -> None:
    """The binding's row formatting: integers as they are, floats back to the same double."""
    from squarepack import _core

    rng = np.random.default_rng(3)
    floats = rng.standard_normal((500, 3)) * 10.0 ** rng.integers(-30, 30, (500, 3))
    floats[0] = [0.0, -0.0, 1.0]
    ints = rng.integers(-(2**62), 2**62, (500, 2))
    text = _core.format_rows(ints, floats, ", ").decode("ascii")
    rows = [line.split(", ") for line in text.splitlines()]
    assert len(rows) == 500 and all(len(r) == 5 for r in rows)
    np.testing.assert_array_equal(np.array([r[:2] for r in rows], dtype=np.int64), ints)
    assert np.array([r[2:] for r in rows], dtype=np.float64).tobytes() == floats.tobytes()
    assert _core.format_rows(np.zeros((2, 0), np.int64), np.array([[0.1], [1e-7]]), " ") in (b"0.1\n1e-7\n", b"0.1\n1e-07\n")
