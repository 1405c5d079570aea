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
