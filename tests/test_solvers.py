"""Solvers nobody here wrote read our files and get the textbook answer.

CalculiX (``ccx``, Debian's ``calculix-ccx``, which .ci/run installs) runs a plane-stress
tension analysis of a plate with a central hole on the .inp squarepack writes, with only the
cards an analyst adds appended (material, section, symmetry conditions on our node sets, the
load on the faces of our ``*SURFACE``, the step), and the stress concentration factor at the
hole matches Heywood's formula for the width ratio."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import squarepack

#: Full plate width W (across the load), hole radius r, and the half-length of the quarter
#: plate modelled (along the load): 2r/W = 0.2, and 3 widths between the hole and the loaded
#: end, where the stress is uniform again (Saint-Venant) to well under 0.1%.
WIDTH, RADIUS, HALF_LENGTH = 1.0, 0.1, 1.5
#: Remote tension (any value: Kt is a ratio), Young's modulus and Poisson's ratio of steel.
SIGMA, YOUNG, POISSON = 100.0, 210e3, 0.3
#: The size field: about r/30 at the hole, growing with the distance from it; about 2000
#: CPS8 elements, a second's solve.
SIZE = "0.0035 + 0.06*(sqrt(x^2 + y^2) - 0.1)"
#: The issue's bound between the measured Kt and Heywood's with quad8 elements.
KT_TOLERANCE = 0.02
#: A hang guard, not a speed bound.
CCX_TIMEOUT_S = 600


def heywood_kt(d_over_w: float) -> float:
    """Heywood's stress concentration factor of a hole of diameter d in a strip of width W in
    tension, referred to the net-section stress (within 1% of Howland's exact solution for
    d/W ≤ 0.5; Peterson's Stress Concentration Factors, chart 4.1)."""
    return 2.0 + (1.0 - d_over_w) ** 3


def _quarter_plate(folder: Path) -> squarepack.Case:
    """The quarter x ≥ 0, y ≥ 0 of a plate pulled along x, with the hole's centre at the
    origin; the two cuts are curves of their own, for the symmetry conditions."""
    r, a, b = RADIUS, HALF_LENGTH, WIDTH / 2
    case = folder / "quarter_plate_hole.json"
    case.write_text(json.dumps({
        "format": "squarepack-case/2",
        "name": "quarter_plate_hole",
        "curves": {
            "sym_x": {"polyline": [[r, 0], [a, 0]]},
            "loaded": {"polyline": [[a, 0], [a, b]]},
            "top": {"polyline": [[a, b], [0, b]]},
            "sym_y": {"polyline": [[0, b], [0, r]]},
            "hole": {"svg": f"M 0 {r} A {r} {r} 0 0 0 {r} 0"},
        },
        "regions": [{"name": "plate", "outer": ["sym_x", "loaded", "top", "sym_y", "hole"]}],
        "size": {"expr": SIZE},
        "direction": "boundary",
    }))
    return squarepack.load_case(case)


def _surface_faces(inp: str, name: str) -> list[tuple[int, int]]:
    """(element, face number) of the ``*SURFACE, NAME=name`` of an .inp's text."""
    m = re.search(rf"^\*SURFACE, NAME={name}, TYPE=ELEMENT\n((?:\d+, S\d\n)+)", inp, re.M)
    assert m, f"no *SURFACE {name} in the .inp"
    return [(int(e), int(s)) for e, s in re.findall(r"(\d+), S(\d)", m.group(1))]


def _frd_stresses(frd: Path) -> dict[int, np.ndarray]:
    """Node → (sxx, syy, szz, sxy, syz, szx) of the STRESS block of a CalculiX .frd (ASCII:
    ' -1', the node in 10 columns, six values in 12 columns each)."""
    out: dict[int, np.ndarray] = {}
    inside = False
    for line in frd.read_text().splitlines():
        if line.startswith(" -4  STRESS"):
            inside = True
        elif inside and line.startswith(" -3"):
            break
        elif inside and line.startswith(" -1"):
            out[int(line[3:13])] = np.array([float(line[13 + 12 * k : 25 + 12 * k]) for k in range(6)])
    assert out, f"no STRESS block in {frd}"
    return out


def test_heywood_formula_is_the_classical_one() -> None:
    # A small hole: three times the net stress (Kirsch); a hole filling the strip: 2.
    assert heywood_kt(0.0) == 3.0
    assert heywood_kt(1.0) == 2.0
    assert abs(heywood_kt(0.5) - 2.125) < 1e-12


def test_calculix_plate_with_hole_stress_concentration(tmp_path: Path) -> None:
    ccx = shutil.which("ccx")
    assert ccx, "CalculiX ccx is not installed (apt-get install calculix-ccx; .ci/run does)"
    result = squarepack.mesh(_quarter_plate(tmp_path), order=2, serendipity=True)
    assert result.report["valid"] and result.high_order.quad_type == "quad8"
    job = tmp_path / "plate.inp"
    result.write(str(job), element="CPS8")
    inp = job.read_text()
    assert "*ELEMENT, TYPE=CPS8" in inp
    # What an analyst appends: steel, unit thickness, symmetry on the two cuts, the tension on
    # the loaded end (a pressure of -SIGMA on each face of our surface), nodal stresses out.
    load = "".join(f"{e}, P{s}, {-SIGMA}\n" for e, s in _surface_faces(inp, "loaded"))
    job.write_text(inp + (
        "*MATERIAL, NAME=STEEL\n*ELASTIC\n"
        f"{YOUNG}, {POISSON}\n"
        "*SOLID SECTION, ELSET=plate, MATERIAL=STEEL\n1.\n"
        "*STEP\n*STATIC\n"
        "*BOUNDARY\nsym_x, 2, 2\nsym_y, 1, 1\n"
        f"*DLOAD\n{load}"
        "*NODE FILE\nU\n*EL FILE\nS\n"
        "*END STEP\n"
    ))
    run = subprocess.run([ccx, "-i", "plate"], cwd=tmp_path, capture_output=True, text=True,
                         timeout=CCX_TIMEOUT_S)
    assert run.returncode == 0 and "Job finished" in run.stdout, run.stdout[-2000:] + run.stderr[-2000:]
    stress = _frd_stresses(tmp_path / "plate.frd")

    # The hole's edge on the cut x = 0 (the end of curve "hole"), where sxx is largest.
    points = result.high_order.points
    top = int(np.argmin(np.hypot(points[:, 0], points[:, 1] - RADIUS)))
    assert np.hypot(*(points[top] - [0, RADIUS])) < 1e-9
    sxx = stress[top + 1][0]
    net = SIGMA * WIDTH / (WIDTH - 2 * RADIUS)
    kt, expected = sxx / net, heywood_kt(2 * RADIUS / WIDTH)
    print(f"Kt measured {kt:.4f}, Heywood {expected:.4f} ({len(result.quads)} CPS8 elements)")
    assert abs(kt - expected) <= KT_TOLERANCE * expected, (kt, expected)
    # Far from the hole the stress is the remote tension: the load went in as meant.
    far = int(np.argmin(np.hypot(points[:, 0] - HALF_LENGTH, points[:, 1] - WIDTH / 4)))
    assert stress[far + 1][0] == pytest.approx(SIGMA, rel=0.01)
