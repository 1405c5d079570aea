"""The Rust quality module, through the binding, against the independent numpy reference in
quality_ref.py, on real meshes of the benchmark cases (issue 5: every figure agrees with an
independent computation)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import squarepack
import quality_ref as ref
from conftest import case_file

CASES = ["plate_hole", "vortex", "graded_square", "square_rot30"]


def boundary_distance(doc: dict):
    """Distance of midpoints (k, 2) to the case's boundary, from its polygons and circles (the
    only loops these cases have): point-segment distances over every side, and |ρ − r|."""
    domain = doc["domain"]
    loops = [domain["outer"], *domain.get("holes", [])]

    def distance(m: np.ndarray) -> np.ndarray:
        best = np.full(len(m), np.inf)
        for loop in loops:
            if "circle" in loop:
                c, r = np.asarray(loop["circle"]["center"], float), loop["circle"]["radius"]
                best = np.minimum(best, np.abs(np.linalg.norm(m - c, axis=1) - r))
                continue
            v = np.asarray(loop["polygon"], float)
            for a, b in zip(v, np.roll(v, -1, axis=0)):
                t = np.clip(((m - a) @ (b - a)) / ((b - a) @ (b - a)), 0.0, 1.0)
                best = np.minimum(best, np.linalg.norm(m - (a + t[:, None] * (b - a)), axis=1))
        return best

    return distance


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("kind", ["all-quad", "quad-dominant"])
def test_rust_report_agrees_with_the_numpy_reference(name: str, kind: str) -> None:
    case = squarepack.load_case(case_file(name))
    result = squarepack.mesh(case, mesh=kind)
    prep = squarepack.prepare(case)
    p, q, t = result.points, result.quads, result.triangles
    rust = json.loads(prep.quality(p, q, t))
    # The binding's report of the run and the report of the same arrays agree.
    assert rust["eps_t"] == result.report["eps_t"] and rust["valid"] == result.report["valid"]

    def cross(m: np.ndarray) -> np.ndarray:
        return prep.angle_at(m[:, 0], m[:, 1])

    def size(m: np.ndarray) -> np.ndarray:
        return prep.size_at(m[:, 0], m[:, 1])

    assert rust["eps_t"] == pytest.approx(ref.eps_t(p, q, t), abs=1e-12)
    assert rust["eps_g"] == pytest.approx(ref.eps_g(p, q), abs=1e-12)
    with open(case_file(name)) as f:
        distance = boundary_distance(json.load(f))
    for key, value in ref.alignment(p, q, t, cross, size, distance).items():
        if key == "alignment_bands":
            for got, want in zip(rust[key], value):
                assert got["edges"] == want["edges"], key
                assert got["mean_deg"] == pytest.approx(want["mean_deg"], abs=1e-9), key
                assert got["p95_deg"] == pytest.approx(want["p95_deg"], abs=1e-9), key
        else:
            assert rust[key] == pytest.approx(value, abs=1e-9), key
    for key, value in ref.size_ratios(p, q, t, size).items():
        assert rust[key] == pytest.approx(value, abs=1e-9), key
