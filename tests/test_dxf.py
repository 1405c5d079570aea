"""DXF drawings as domains: drawings written here by ezdxf, read by squarepack.dxf, meshed.

Every drawing's exact area and curves are known in closed form (or, for the spline, from
ezdxf's own evaluation of it), so the checks are independent of the SVG loops read_dxf writes:
the domain's area to 1e-9, every boundary node on the true curves to 1e-9 of the part.
"""

from __future__ import annotations

import json
import math
import random
import warnings

import ezdxf
import meshio
import numpy as np
import pytest

import squarepack
from conftest import check_result, run_cli, segments_distance
from squarepack.dxf import DrawingWarning, read_dxf
from squarepack.dxf_regions import read_dxf_regions

# ---------------------------------------------------------------------------------------------
# Exact distances to the pieces of a drawing.


def _segment_distance(p: np.ndarray, a, b) -> np.ndarray:
    a, b = np.asarray(a, float), np.asarray(b, float)
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.hypot(*(p - (a + t[:, None] * ab)).T)


def _arc_distance(p: np.ndarray, center, r: float, a0_deg: float = 0.0, a1_deg: float = 360.0) -> np.ndarray:
    """Distance to the counter-clockwise arc from a0 to a1 (degrees)."""
    c = np.asarray(center, float)
    rel = p - c
    ang = np.degrees(np.arctan2(rel[:, 1], rel[:, 0]))
    inside = ((ang - a0_deg) % 360.0) <= ((a1_deg - a0_deg) % 360.0 or 360.0)
    on_circle = np.abs(np.hypot(*rel.T) - r)
    ends = [c + r * np.array([math.cos(math.radians(a)), math.sin(math.radians(a))]) for a in (a0_deg, a1_deg)]
    to_ends = np.minimum(*(np.hypot(*(p - e).T) for e in ends))
    return np.where(inside, on_circle, to_ends)


def _nearest(*distances):
    return lambda p: np.min([d(p) for d in distances], axis=0)


def _shuffled_entities(doc, msp, seed: int = 5) -> None:
    """The model space's entities in another order (ezdxf writes them in this order)."""
    entities = list(msp)
    random.Random(seed).shuffle(entities)
    for e in entities:
        msp.unlink_entity(e)
    for e in entities:
        msp.add_entity(e)


def _mesh(case: squarepack.Case):
    return squarepack.mesh(case)


# ---------------------------------------------------------------------------------------------
# The drawings.


def _plate(path, reverse=(1, 3), text=False):
    """4 × 2 plate of four LINEs (some drawn backwards), a CIRCLE hole r 0.5 at (1.5, 1)."""
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 4  # mm
    msp = doc.modelspace()
    corners = [(0, 0), (4, 0), (4, 2), (0, 2)]
    for k, (a, b) in enumerate(zip(corners, corners[1:] + corners[:1])):
        msp.add_line(b, a) if k in reverse else msp.add_line(a, b)
    msp.add_circle((1.5, 1.0), 0.5)
    if text:
        msp.add_text("PLATE 4x2", dxfattribs={"height": 0.2}).set_placement((0.2, 1.7))
    _shuffled_entities(doc, msp)
    doc.saveas(path)
    area = 8.0 - math.pi * 0.25
    distance = _nearest(*(lambda p, a=a, b=b: _segment_distance(p, a, b) for a, b in zip(corners, corners[1:] + corners[:1])),
                        lambda p: _arc_distance(p, (1.5, 1.0), 0.5))
    return area, distance


def _bracket(path):
    """A 4 × 3 bracket, one LWPOLYLINE whose corner at (4, 0) is a fillet of radius 1 (a
    bulge), with a circle hole and a slot hole of two LINEs and two ARCs, shuffled, one
    line reversed."""
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 0  # unitless (ezdxf's default is metres)
    msp = doc.modelspace()
    quarter = math.tan(math.pi / 8)  # bulge of a 90° counter-clockwise arc
    msp.add_lwpolyline([(0, 0, 0), (3, 0, quarter), (4, 1, 0), (4, 3, 0), (0, 3, 0)], format="xyb", close=True)
    msp.add_circle((1.0, 1.0), 0.4)
    msp.add_line((1.7 + 0.3, 1.9), (3.0, 1.9))
    msp.add_line((2.0, 2.5), (3.0, 2.5))  # drawn left to right: against the slot's other line
    msp.add_arc((3.0, 2.2), 0.3, -90, 90)
    msp.add_arc((2.0, 2.2), 0.3, 90, 270)
    _shuffled_entities(doc, msp, seed=11)
    doc.saveas(path)
    area = 12.0 - (1.0 - math.pi / 4) - math.pi * 0.16 - (0.6 + math.pi * 0.09)
    distance = _nearest(
        lambda p: _segment_distance(p, (0, 0), (3, 0)),
        lambda p: _arc_distance(p, (3, 1), 1.0, -90, 0),
        lambda p: _segment_distance(p, (4, 1), (4, 3)),
        lambda p: _segment_distance(p, (4, 3), (0, 3)),
        lambda p: _segment_distance(p, (0, 3), (0, 0)),
        lambda p: _arc_distance(p, (1.0, 1.0), 0.4),
        lambda p: _segment_distance(p, (2.0, 1.9), (3.0, 1.9)),
        lambda p: _segment_distance(p, (2.0, 2.5), (3.0, 2.5)),
        lambda p: _arc_distance(p, (3.0, 2.2), 0.3, -90, 90),
        lambda p: _arc_distance(p, (2.0, 2.2), 0.3, 90, 270),
    )
    return area, distance


SPLINE_CONTROL = [(0, 0), (0.5, 1.2), (1.5, 2.0), (2.5, 2.0), (3.5, 1.2), (4, 0)]


def _spline_part(path):
    """A cubic SPLINE arch of 6 control points (three Bézier pieces) closed by a LINE, with an
    ELLIPSE hole; the area under the spline integrated from ezdxf's own evaluation."""
    doc = ezdxf.new()
    msp = doc.modelspace()
    spline = msp.add_open_spline(SPLINE_CONTROL, degree=3)
    msp.add_line((0, 0), (4, 0))
    msp.add_ellipse((2.0, 0.8), major_axis=(0.6, 0.0), ratio=0.5)
    doc.saveas(path)
    bs = spline.construction_tool()
    knots = sorted(set(bs.knots()))
    g, w = np.polynomial.legendre.leggauss(8)
    under = 0.0  # ∮ x dy along the spline; the line y = 0 adds nothing
    for t0, t1 in zip(knots, knots[1:]):
        for gi, wi in zip(g, w):
            t = 0.5 * (t1 - t0) * gi + 0.5 * (t1 + t0)
            point, d1 = bs.derivative(t, n=1)
            under += 0.5 * (t1 - t0) * wi * point.x * d1.y
    area = abs(under) - math.pi * 0.6 * 0.3
    curve = np.array([(v.x, v.y) for v in bs.approximate(20000)])

    t = np.linspace(0, 2 * math.pi, 20000, endpoint=False)
    ellipse_polyline = np.stack([2.0 + 0.6 * np.cos(t), 0.8 + 0.3 * np.sin(t)], axis=1)

    def ellipse(p):
        # The polyline's sag at this count is below 1e-8.
        return segments_distance(p, ellipse_polyline)

    def arch(p):
        return segments_distance(p, curve)

    return area, _nearest(arch, lambda p: _segment_distance(p, (0, 0), (4, 0)), ellipse), curve


# ---------------------------------------------------------------------------------------------
# Reading and meshing.


def test_plate_of_lines_and_circle_meshes_the_exact_domain(tmp_path):
    area, distance = _plate(tmp_path / "plate.dxf")
    domain = read_dxf(tmp_path / "plate.dxf")
    assert domain.units == "mm" and len(domain["holes"]) == 1
    case = squarepack.Case(domain["outer"], domain["holes"], size=0.15)
    assert abs(squarepack.prepare(case).area - area) <= 1e-9 * area
    # The same domain written as JSON: the same area to 1e-9.
    json_case = squarepack.Case([(0, 0), (4, 0), (4, 2), (0, 2)],
                                [{"circle": {"center": [1.5, 1.0], "radius": 0.5}}], size=0.15)
    assert abs(squarepack.prepare(json_case).area - squarepack.prepare(case).area) <= 1e-9 * area
    check_result(_mesh(case), distance=distance, area=area, area_rtol=5e-3, holes=1, boundary_atol=1e-9)


def test_bracket_with_a_bulged_fillet_and_a_slot(tmp_path):
    area, distance = _bracket(tmp_path / "bracket.dxf")
    domain = read_dxf(tmp_path / "bracket.dxf")
    assert domain.units is None and len(domain["holes"]) == 2
    assert " A " in domain["outer"]["svg"]  # the fillet stays an arc
    case = squarepack.Case(domain["outer"], domain["holes"], size=0.12)
    assert abs(squarepack.prepare(case).area - area) <= 1e-9 * area
    check_result(_mesh(case), distance=distance, area=area, area_rtol=5e-3, holes=2, boundary_atol=1e-9)


def test_spline_outline_with_an_ellipse_hole(tmp_path):
    area, distance, _ = _spline_part(tmp_path / "arch.dxf")
    domain = read_dxf(tmp_path / "arch.dxf")
    assert domain["outer"]["svg"].count(" C ") == 3  # the spline's own three cubic pieces
    case = squarepack.Case(domain["outer"], domain["holes"], size=0.12)
    assert abs(squarepack.prepare(case).area - area) <= 1e-9 * area
    check_result(_mesh(case), distance=distance, area=area, area_rtol=5e-3, holes=1, boundary_atol=1e-8)


def test_a_gap_is_named_by_its_point(tmp_path):
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_line((0, 0), (4, 0))
    msp.add_line((4, 0), (4, 2))
    msp.add_line((4, 2), (0, 2))
    msp.add_line((0, 2), (0, 0.05))  # stops 0.05 short of the first line's start
    doc.saveas(tmp_path / "open.dxf")
    with pytest.raises(squarepack.InputError) as err:
        read_dxf(tmp_path / "open.dxf")
    msg = str(err.value)
    assert msg.startswith(f"{tmp_path / 'open.dxf'}: the outline is open at (0, 0.05): LINE #"), msg
    assert msg.endswith("the nearest free end is 0.05 away, at (0, 0)"), msg
    # Within a tolerance that covers it, the gap is closed.
    domain = read_dxf(tmp_path / "open.dxf", tolerance=0.06)
    case = squarepack.Case(domain["outer"], domain["holes"], size=0.3)
    assert abs(squarepack.prepare(case).area - 8.0) <= 1e-9 * 8


def test_entities_not_read_are_listed_in_one_warning(tmp_path):
    _plate(tmp_path / "plate.dxf", text=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        domain = read_dxf(tmp_path / "plate.dxf")
    notes = [str(w.message) for w in caught if issubclass(w.category, DrawingWarning)]
    assert notes == [f"{tmp_path / 'plate.dxf'}: left out the entities that are not curves: 1 TEXT"], notes
    assert len(domain["holes"]) == 1


def test_no_closed_loop_unreadable_file_and_missing_layer(tmp_path):
    doc = ezdxf.new()
    doc.modelspace().add_text("nothing drawn")
    doc.saveas(tmp_path / "empty.dxf")
    with pytest.raises(squarepack.InputError, match=r"empty\.dxf: no curve to mesh"), pytest.warns(DrawingWarning):
        read_dxf(tmp_path / "empty.dxf")
    (tmp_path / "junk.dxf").write_text("this is not a drawing\n")
    with pytest.raises(squarepack.InputError, match=r"junk\.dxf: cannot read the DXF file"):
        read_dxf(tmp_path / "junk.dxf")
    _plate(tmp_path / "plate.dxf")
    with pytest.raises(squarepack.InputError, match=r"no entity on layer 'OUTLINE'"):
        read_dxf(tmp_path / "plate.dxf", layers=["OUTLINE"])


def test_a_case_file_names_a_drawing_and_its_layers(tmp_path):
    doc = ezdxf.new()
    msp = doc.modelspace()
    doc.layers.add("PART")
    msp.add_lwpolyline([(0, 0), (3, 0), (3, 2), (0, 2)], close=True, dxfattribs={"layer": "PART"})
    msp.add_circle((1.0, 1.0), 0.4, dxfattribs={"layer": "part"})  # layer names ignore case
    msp.add_circle((9.0, 9.0), 5.0, dxfattribs={"layer": "BORDER"})  # not on the layers named
    (tmp_path / "drawings").mkdir()
    doc.saveas(tmp_path / "drawings" / "part.dxf")
    case_path = tmp_path / "part.json"
    case_path.write_text(json.dumps({
        "format": "squarepack-case/1",
        "domain": {"dxf": "drawings/part.dxf", "layers": ["PART"]},
        "size": 0.1,
        "direction": "boundary",
    }))
    case = squarepack.load_case(case_path)
    area = 6.0 - math.pi * 0.16
    assert abs(squarepack.prepare(case).area - area) <= 1e-9 * area
    check_result(squarepack.mesh(case), area=area, area_rtol=5e-3, holes=1,
                 distance=_nearest(lambda p: _arc_distance(p, (1, 1), 0.4),
                                   *(lambda p, a=a, b=b: _segment_distance(p, a, b) for a, b in
                                     [((0, 0), (3, 0)), ((3, 0), (3, 2)), ((3, 2), (0, 2)), ((0, 2), (0, 0))])),
                 boundary_atol=1e-9)
    case_path.write_text(json.dumps({
        "format": "squarepack-case/1", "domain": {"dxf": "drawings/part.dxf", "layer": ["PART"]},
        "size": 0.1, "direction": "boundary",
    }))
    with pytest.raises(squarepack.InputError, match=r"part\.json: domain: unknown key 'layer'"):
        squarepack.load_case(case_path)


def test_cli_meshes_a_drawing(tmp_path):
    _plate(tmp_path / "plate.dxf", text=True)
    out = tmp_path / "plate.msh"
    run = run_cli("mesh", tmp_path / "plate.dxf", "--size", "0.2", "--direction", "30", "-o", out)
    assert run.returncode == 0, run.stderr
    assert "Traceback" not in run.stderr
    assert run.stderr.strip().splitlines() == [
        f"squarepack: warning: {tmp_path / 'plate.dxf'}: left out the entities that are not curves: 1 TEXT"
    ], run.stderr
    assert "lengths in mm" in run.stdout
    m = meshio.read(out)
    quads = np.concatenate([c.data for c in m.cells if c.type == "quad"])
    assert len(quads) > 50
    assert set(np.unique(quads)) <= set(range(len(m.points)))


def test_cli_drawing_without_size_is_one_line_exit_2(tmp_path):
    _plate(tmp_path / "plate.dxf")
    out = tmp_path / "plate.msh"
    run = run_cli("mesh", tmp_path / "plate.dxf", "-o", out)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "--size is required for a drawing" in lines[0], run.stderr
    assert not out.exists()


def test_mirrored_arc_and_a_polyline_circle(tmp_path):
    """An ARC in a mirrored coordinate system (extrusion -z, as CAD writes a mirrored arc)
    closes a half disc; a hole is a closed LWPOLYLINE of two half-circle bulges."""
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_line((-1, 0), (1, 0))
    msp.add_arc((0, 0), 1.0, 0, 180, dxfattribs={"extrusion": (0, 0, -1)})
    msp.add_lwpolyline([(-0.2, 0.4, 1.0), (0.2, 0.4, 1.0)], format="xyb", close=True)
    doc.saveas(tmp_path / "half.dxf")
    domain = read_dxf(tmp_path / "half.dxf")
    case = squarepack.Case(domain["outer"], domain["holes"], size=0.06)
    area = math.pi / 2 - math.pi * 0.04
    assert abs(squarepack.prepare(case).area - area) <= 1e-9 * area
    check_result(_mesh(case), area=area, area_rtol=5e-3, holes=1, boundary_atol=1e-9,
                 distance=_nearest(lambda p: _segment_distance(p, (-1, 0), (1, 0)),
                                   lambda p: _arc_distance(p, (0, 0), 1.0, 0, 180),
                                   lambda p: _arc_distance(p, (0, 0.4), 0.2)))


def test_without_ezdxf_the_error_says_what_to_install(tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "ezdxf", None)  # import ezdxf raises ImportError
    with pytest.raises(squarepack.InputError, match=r"part\.dxf: reading DXF drawings needs the ezdxf package.*pip install \.\[dxf\]"):
        read_dxf(tmp_path / "part.dxf")


def test_one_drawing_of_every_kind_meshes_the_domain_of_its_json_case(tmp_path):
    """Lines, arcs, a bulged polyline, a spline and circle holes, shuffled, some drawn
    backwards: the same domain as the case written by hand in JSON, to 1e-9 of its area."""
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_line((6, 0), (0, 0))  # backwards
    msp.add_lwpolyline([(6, 0, 1.0), (6, 2, 0.0), (4, 2, 0.0)], format="xyb")  # a half circle out, a line
    msp.add_open_spline([(2, 2), (2.5, 2.6), (3.5, 2.6), (4, 2)], degree=3)  # backwards against the loop
    msp.add_arc((1, 2), 1.0, 0, 180)
    msp.add_line((0, 0), (0, 2))  # backwards
    msp.add_circle((1.5, 1.0), 0.4)
    msp.add_circle((4.0, 1.0), 0.5)
    _shuffled_entities(doc, msp, seed=3)
    doc.saveas(tmp_path / "every.dxf")
    case_path = tmp_path / "every.json"
    case_path.write_text(json.dumps({
        "format": "squarepack-case/1",
        "domain": {
            "outer": {"svg": "M 0 0 L 6 0 A 1 1 0 0 1 6 2 L 4 2 C 3.5 2.6 2.5 2.6 2 2 A 1 1 0 0 1 0 2 Z"},
            "holes": [{"circle": {"center": [1.5, 1.0], "radius": 0.4}},
                      {"circle": {"center": [4.0, 1.0], "radius": 0.5}}],
        },
        "size": 0.15,
        "direction": "boundary",
    }))
    drawn = squarepack.load_case(tmp_path / "every.dxf", size=0.15)
    written = squarepack.load_case(case_path)
    # The cubic's area over its chord y = 2: ∫ (y - 2) dx, exact for its degree-5 integrand.
    control = np.array([(2, 2), (2.5, 2.6), (3.5, 2.6), (4, 2)], float)
    g, w = np.polynomial.legendre.leggauss(4)
    t = 0.5 * (g + 1)
    basis = np.stack([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t ** 2 * (1 - t), t ** 3])
    dbasis = np.stack([-3 * (1 - t) ** 2, 3 * (1 - t) ** 2 - 6 * t * (1 - t), 6 * t * (1 - t) - 3 * t ** 2, 3 * t ** 2])
    bump = float(np.sum(0.5 * w * (basis.T @ control[:, 1] - 2) * (dbasis.T @ control[:, 0])))
    area = 12 + math.pi - math.pi * (0.16 + 0.25) + bump
    a_drawn, a_written = squarepack.prepare(drawn).area, squarepack.prepare(written).area
    assert abs(a_drawn - a_written) <= 1e-9 * a_written
    assert abs(a_drawn - area) <= 1e-9 * area
    check_result(_mesh(drawn), area=area, area_rtol=5e-3, holes=2)


# ---------------------------------------------------------------------------------------------
# Regions from layers.


def _layered_plate(path):
    """A 4 × 2 plate of LINEs on layer PLATE with a circular inclusion r 0.5 on layer INCLUSION."""
    doc = ezdxf.new()
    msp = doc.modelspace()
    corners = [(0, 0), (4, 0), (4, 2), (0, 2)]
    for k, (a, b) in enumerate(zip(corners, corners[1:] + corners[:1])):
        msp.add_line(*((b, a) if k % 2 else (a, b)), dxfattribs={"layer": "PLATE"})
    msp.add_circle((2.5, 1.0), 0.5, dxfattribs={"layer": "INCLUSION"})
    _shuffled_entities(doc, msp)
    doc.saveas(path)


PLIES3 = ["PLY_0", "PLY_45", "PLY_90"]


def _laminate(path, twice: bool, seed: int = 7):
    """Three 3 × 1 plies stacked on layers PLY_0, PLY_45, PLY_90: each a closed LWPOLYLINE
    (the shared edges drawn twice), or LINEs in any order and direction with each interface
    drawn once, the lower on the lower ply's layer and the upper on the upper ply's."""
    doc = ezdxf.new()
    msp = doc.modelspace()
    if twice:
        for k, ply in enumerate(PLIES3):
            msp.add_lwpolyline([(0, k), (3, k), (3, k + 1), (0, k + 1)], close=True, dxfattribs={"layer": ply})
    else:
        lines = [((0, 0), (3, 0), "PLY_0"), ((0, 1), (3, 1), "PLY_0"), ((3, 2), (0, 2), "PLY_90"),
                 ((0, 3), (3, 3), "PLY_90")]
        for k, ply in enumerate(PLIES3):
            lines += [((0, k + 1), (0, k), ply), ((3, k), (3, k + 1), ply)]
        rng = random.Random(seed)
        for a, b, ply in lines:
            msp.add_line(*((b, a) if rng.random() < 0.5 else (a, b)), dxfattribs={"layer": ply})
        _shuffled_entities(doc, msp, seed)
    doc.saveas(path)


def _region_areas(result) -> np.ndarray:
    areas = np.zeros(len(result.region_names))
    for k, nodes in enumerate([*result.quads, *result.triangles]):
        x, y = result.points[nodes, 0], result.points[nodes, 1]
        areas[result.element_region[k]] += 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    return areas


def _regions_beside(result, on_curve) -> list:
    """For each mesh edge whose two ends satisfy on_curve, the sorted region names of the
    elements using it."""
    users: dict = {}
    for k, nodes in enumerate([*result.quads, *result.triangles]):
        for a, b in zip(nodes, np.roll(nodes, -1)):
            users.setdefault((min(a, b), max(a, b)), []).append(result.region_names[result.element_region[k]])
    on = on_curve(result.points)
    return [sorted(regs) for (a, b), regs in users.items() if on[a] and on[b]]


def test_a_plate_with_an_inclusion_on_its_own_layer_is_two_regions(tmp_path):
    _layered_plate(tmp_path / "plate.dxf")
    drawn = read_dxf_regions(tmp_path / "plate.dxf")
    assert [r["name"] for r in drawn["regions"]] == ["INCLUSION", "PLATE"]  # by layer name
    assert sorted(drawn["curves"]) == ["INCLUSION-PLATE", "PLATE_boundary"]
    result = squarepack.mesh(squarepack.load_case(tmp_path / "plate.dxf", size=0.12, regions="layers"))
    assert result.report["valid"] is True, result.report["problems"]
    assert result.region_names == ["INCLUSION", "PLATE"]
    inclusion = math.pi * 0.25
    np.testing.assert_allclose(_region_areas(result), [inclusion, 8 - inclusion], rtol=1e-2)
    assert abs(_region_areas(result).sum() - 8.0) <= 1e-9 * 8  # the plate is straight-sided: exact
    # The circle is one interface: an element of either region beside each of its edges.
    beside = _regions_beside(result, lambda p: np.abs(np.hypot(p[:, 0] - 2.5, p[:, 1] - 1.0) - 0.5) <= 1e-9)
    assert len(beside) > 20 and all(regs == ["INCLUSION", "PLATE"] for regs in beside), beside
    # Without regions="layers" the same drawing is one domain with a hole, as before.
    assert squarepack.prepare(squarepack.load_case(tmp_path / "plate.dxf", size=0.12)).area == pytest.approx(8 - inclusion, rel=1e-9)


@pytest.mark.parametrize("twice", [True, False], ids=["edges-drawn-twice", "edges-drawn-once"])
def test_a_laminate_of_three_layers_shares_its_interfaces(tmp_path, twice):
    _laminate(tmp_path / "laminate.dxf", twice)
    result = squarepack.mesh(squarepack.load_case(tmp_path / "laminate.dxf", size=0.1, regions="layers"))
    assert result.report["valid"] is True, result.report["problems"]
    assert result.region_names == PLIES3
    np.testing.assert_allclose(_region_areas(result), [3.0, 3.0, 3.0], rtol=0, atol=1e-9)
    # Which ply is where: its elements' centres lie in its band.
    for j in range(3):
        centres = np.array([result.points[q].mean(axis=0) for q in result.quads[result.element_region == j]])
        assert np.all((centres[:, 1] > j) & (centres[:, 1] < j + 1))
    for y, pair in ((1.0, ["PLY_0", "PLY_45"]), (2.0, ["PLY_45", "PLY_90"])):
        beside = _regions_beside(result, lambda p, y=y: np.abs(p[:, 1] - y) <= 1e-9)
        assert len(beside) >= 30 and all(regs == pair for regs in beside), (y, beside)
    assert sorted(result.curve_names) == sorted(
        ["PLY_0-PLY_45", "PLY_45-PLY_90", "PLY_0_boundary", "PLY_45_boundary", "PLY_45_boundary_2", "PLY_90_boundary"])


def test_a_case_file_takes_its_regions_and_their_fields_from_the_layers(tmp_path):
    _laminate(tmp_path / "laminate.dxf", twice=False)
    case_path = tmp_path / "laminate.json"
    case_path.write_text(json.dumps({
        "format": "squarepack-case/2",
        "regions": {"dxf": "laminate.dxf", "layers": {
            "ply_0": {"direction": {"angle": 0}},  # layer names ignore case
            "PLY_45": {"direction": {"angle": 45}},
            "PLY_90": {"direction": {"angle": 90}, "size": 0.07},
        }},
        "size": 0.1,
        "direction": "boundary",
    }))
    result = squarepack.mesh(squarepack.load_case(case_path))
    assert result.report["valid"] is True, result.report["problems"]
    assert result.region_names == PLIES3
    counts = np.bincount(result.element_region, minlength=3)
    assert counts[2] > 1.5 * counts[0]  # the finer ply: (0.1 / 0.07)² ≈ 2 times the elements
    # PLY_45's edges follow its own 45°, not the boundary's 0° (with the top-level direction,
    # they lie within 1e-6° of 0° on these straight plies; measured: 8.6° from 45° at the median).
    quads = result.quads[result.element_region == 1]
    sides = np.concatenate([result.points[quads[:, (k + 1) % 4]] - result.points[quads[:, k]] for k in range(4)])
    folded = np.degrees(np.arctan2(sides[:, 1], sides[:, 0])) % 90
    assert np.median(np.minimum(np.abs(folded - 45), 90 - np.abs(folded - 45))) < 15
    assert np.median(np.minimum(folded, 90 - folded)) > 30
    case_path.write_text(json.dumps({
        "format": "squarepack-case/2", "regions": {"dxf": "laminate.dxf", "layers": {"PLY_0": {"sise": 1}}},
        "size": 0.1, "direction": "boundary",
    }))
    with pytest.raises(squarepack.InputError, match=r"laminate\.json: regions\.layers\.PLY_0: must be an object of size and direction"):
        squarepack.load_case(case_path)


def test_a_loop_of_the_regions_own_layer_is_a_hole_and_a_rib_meets_its_base_at_a_t(tmp_path):
    """A circle on the plate's layer is a hole in it, one on another layer a region; a rib
    standing on a base ends on the base's top side (T-junctions), which is cut there."""
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (4, 0), (4, 1), (0, 1)], close=True, dxfattribs={"layer": "BASE"})
    msp.add_lwpolyline([(1.5, 1), (2.5, 1), (2.5, 2), (1.5, 2)], close=True, dxfattribs={"layer": "RIB"})
    msp.add_circle((0.7, 0.5), 0.25, dxfattribs={"layer": "BASE"})
    msp.add_circle((3.3, 0.5), 0.25, dxfattribs={"layer": "PIN"})
    msp.add_line((0.2, 0.2), (0.2, 0.2 + 1e-9))  # a point: left out, and said so
    doc.saveas(tmp_path / "rib.dxf")
    with pytest.warns(DrawingWarning, match=r"left out the curves no longer than the tolerance .*: LINE #\w+ \(layer 0\)"):
        drawn = read_dxf_regions(tmp_path / "rib.dxf")
    regions = {r["name"]: r for r in drawn["regions"]}
    assert list(regions) == ["BASE", "PIN", "RIB"]
    assert len(regions["BASE"]["holes"]) == 2 and regions["PIN"]["outer"] == ["BASE-PIN"]
    assert sorted(drawn["curves"]) == ["BASE-PIN", "BASE-RIB", "BASE_boundary", "BASE_boundary_2", "RIB_boundary"]
    with pytest.warns(DrawingWarning):
        result = squarepack.mesh(squarepack.load_case(tmp_path / "rib.dxf", size=0.08, regions="layers"))
    assert result.report["valid"] is True and result.report["holes"] == 1, result.report["problems"]
    pin = math.pi * 0.0625
    # To the chord error: the straight edges cut 2/3 · length · sagitta off each circle, edges
    # up to 1.5 times the size long.
    chord = 2 / 3 * (2 * math.pi * 0.25) * (1.5 * 0.08) ** 2 / (8 * 0.25)
    areas = _region_areas(result)
    assert np.all(np.abs(areas - [4 - 2 * pin, pin, 1.0]) <= [2 * chord, chord, 1e-9]), areas
    beside = _regions_beside(result, lambda p: (np.abs(p[:, 1] - 1) <= 1e-9) & (p[:, 0] >= 1.5) & (p[:, 0] <= 2.5))
    assert len(beside) >= 10 and all(regs == ["BASE", "RIB"] for regs in beside), beside


def test_a_case_file_takes_embedded_curves_from_a_layer(tmp_path):
    """The open curves of layer WELD (two LINEs end to end, one backwards) are one embedded
    curve inside the plate, and the mesh has a chain of edges along it."""
    _layered_plate(tmp_path / "plate.dxf")
    doc = ezdxf.readfile(tmp_path / "plate.dxf")
    doc.modelspace().add_line((0.4, 0.5), (1.0, 1.2), dxfattribs={"layer": "WELD"})
    doc.modelspace().add_line((1.6, 0.5), (1.0, 1.2), dxfattribs={"layer": "WELD"})
    doc.saveas(tmp_path / "plate.dxf")
    case_path = tmp_path / "plate.json"
    case_path.write_text(json.dumps({
        "format": "squarepack-case/2",
        "regions": {"dxf": "plate.dxf", "embedded": ["WELD"]},
        "embedded": {"points": {"probe": [3.5, 1.5]}},
        "size": 0.12,
        "direction": "boundary",
    }))
    result = squarepack.mesh(squarepack.load_case(case_path))
    assert result.report["valid"] is True, result.report["problems"]
    assert result.region_names == ["INCLUSION", "PLATE"] and "WELD" in result.curve_names
    edges, curve = result.curve_edges()
    weld = edges[curve == result.curve_names.index("WELD")]
    length = float(np.hypot(*(result.points[weld[:, 0]] - result.points[weld[:, 1]]).T).sum())
    assert abs(length - 2 * math.hypot(0.6, 0.7)) <= 1e-9
    # Both sides of every weld edge are PLATE elements: the weld is inside one region.
    beside = _regions_beside(result, lambda p: np.isin(np.arange(len(p)), np.unique(weld)))
    assert len(beside) >= len(weld) and all(regs == ["PLATE", "PLATE"] for regs in beside), beside
    assert set(result.embedded_points) == {"probe"}


def test_overlapping_regions_of_two_layers_are_named(tmp_path):
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (2, 0), (2, 1), (0, 1)], close=True, dxfattribs={"layer": "A"})
    msp.add_lwpolyline([(1, 0), (3, 0), (3, 1), (1, 1)], close=True, dxfattribs={"layer": "B"})
    doc.saveas(tmp_path / "overlap.dxf")
    with pytest.raises(squarepack.InputError) as err:
        squarepack.load_case(tmp_path / "overlap.dxf", size=0.1, regions="layers")
    msg = str(err.value)
    assert msg.startswith(f"{tmp_path / 'overlap.dxf'}: the area around (") and "\n" not in msg, msg
    assert "bounded by curves on the layers A, B" in msg and "overlap" in msg, msg


def test_a_layer_loop_crossing_another_is_named(tmp_path):
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (2, 0), (2, 1), (0, 1)], close=True, dxfattribs={"layer": "PLATE"})
    msp.add_circle((1.9, 0.5), 0.3, dxfattribs={"layer": "BOSS"})  # through the side x = 2
    doc.saveas(tmp_path / "cross.dxf")
    with pytest.raises(squarepack.InputError) as err:
        squarepack.load_case(tmp_path / "cross.dxf", size=0.1, regions="layers")
    msg = str(err.value)
    assert "crosses" in msg and "(layer PLATE)" in msg and "(layer BOSS)" in msg and "\n" not in msg, msg


def test_cli_meshes_a_layered_drawing_into_layer_groups(tmp_path):
    _laminate(tmp_path / "laminate.dxf", twice=True)
    out = tmp_path / "laminate.msh"
    run = run_cli("mesh", tmp_path / "laminate.dxf", "--size", "0.15", "--regions", "layers", "-o", out)
    assert run.returncode == 0, run.stderr
    m = meshio.read(out)
    dims = {name: int(dim) for name, (_, dim) in m.field_data.items()}
    assert {n for n, d in dims.items() if d == 2} == {*PLIES3, "domain"}
    for ply in PLIES3:
        quads = [cb.data[ix] for cb, ix in zip(m.cells, m.cell_sets[ply]) if len(ix) and cb.type == "quad"]
        assert sum(map(len, quads)) > 50
    # --regions is for drawings: a case file is refused in one line.
    case = tmp_path / "c.json"
    case.write_text(json.dumps({"format": "squarepack-case/1", "domain": {"outer": {"circle": {"center": [0, 0], "radius": 1}}},
                                "size": 0.3, "direction": "boundary"}))
    run = run_cli("mesh", case, "--regions", "layers", "-o", out)
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1 and "--regions is for a DXF drawing" in run.stderr


def test_a_gap_in_a_layered_drawing_is_named_by_its_point(tmp_path):
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (3, 0), (3, 1), (0, 1)], close=True, dxfattribs={"layer": "PLY_0"})
    for a, b in [((0, 1), (0, 2)), ((0, 2), (3, 2)), ((3, 2), (3, 1.02))]:  # stops 0.02 short
        msp.add_line(a, b, dxfattribs={"layer": "PLY_45"})
    doc.saveas(tmp_path / "gap.dxf")
    with pytest.raises(squarepack.InputError) as err:
        read_dxf_regions(tmp_path / "gap.dxf")
    msg = str(err.value)
    assert msg.startswith(f"{tmp_path / 'gap.dxf'}: the outline is open at (3, 1.02): LINE #"), msg
    assert "(layer PLY_45) ends there" in msg and msg.endswith("the nearest curve end is 0.02 away, at (3, 1)"), msg
