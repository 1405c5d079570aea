"""The whole pipeline on every benchmark case (cases/): a valid mesh, checked independently.

Each case is meshed once per mode (module-scoped cache) and every assertion goes through
`conftest.check_mesh`, which recomputes validity from the arrays, and `reference_geometry`,
which reads the case's loops with its own small reader. Exact areas are written out by hand
in conftest.EXACT_AREAS (the airfoil's comes from a fine sampling of its Bézier outline).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import squarepack
from conftest import (
    EXACT_AREAS,
    case_file,
    case_params,
    case_paths,
    check_result,
    reference_for,
)

CASES = case_params()

_cache: dict[tuple[str, str], squarepack.Result] = {}


def meshed(path: Path, kind: str = "all-quad", **kw) -> squarepack.Result:
    key = (str(path), kind)
    if key not in _cache or kw:
        result = squarepack.mesh(squarepack.load_case(path), mesh=kind, **kw)
        if kw:
            return result
        _cache[key] = result
    return _cache[key]


@pytest.mark.parametrize("path", CASES)
def test_all_quad_mesh_is_valid(path: Path) -> None:
    geometry = reference_for(path)
    result = meshed(path)
    assert result.kind == "all-quad"
    s = check_result(result, geometry)
    assert s.triangles == 0
    # The boundary distance the core reports agrees with ours (both ~0: nodes on the curve).
    assert result.report["boundary_distance_max"] <= 1e-7 * geometry.diameter + geometry.sag
    # Holes preserved, and boundary nodes carry their loop.
    assert s.boundary_loops == geometry.holes + 1
    assert (result.node_loop[s.boundary_nodes] >= 0).all(), "a boundary node without a loop id"
    if result.region_names:
        # A case of regions names its curves (node_loop indexes them), not its loops.
        assert result.loop_names == result.curve_names
    else:
        assert len(result.loop_names) == geometry.holes + 1


# Issue 4's target: at most 10% triangles on every benchmark case.
TRIANGLE_SHARE_LIMIT = 0.10


@pytest.mark.parametrize("path", CASES)
def test_quad_dominant_mesh_is_valid_with_few_triangles(path: Path) -> None:
    geometry = reference_for(path)
    result = meshed(path, "quad-dominant")
    assert result.kind == "quad-dominant"
    s = check_result(result, geometry)
    share = s.triangles / (s.quads + s.triangles)
    assert share <= TRIANGLE_SHARE_LIMIT, f"{s.triangles} triangles ({share:.1%})"


@pytest.mark.parametrize("path", CASES)
def test_quality_is_in_a_sane_range(path: Path) -> None:
    """Not the paper's targets, only a floor that catches a broken stage."""
    r = meshed(path).report
    assert 0.0 < r["scaled_jacobian_min"] <= r["scaled_jacobian_mean"] <= 1.0
    assert r["scaled_jacobian_mean"] > 0.6
    assert 0.0 <= r["alignment_mean_deg"] <= 45.0
    assert 0.6 < r["size_ratio_median"] < 1.6, "edges should be about d long"
    assert r["eps_t"] >= 0.0 and r["eps_g"] >= 0.0


def test_exact_areas_agree_with_the_reference_reader() -> None:
    """The hand-written areas and the independent sampled reader agree (a check on both)."""
    for path in case_paths():
        g = reference_for(path)
        if g.exact_area is not None:
            assert g.area == pytest.approx(g.exact_area, rel=1e-6), path.stem
    assert EXACT_AREAS["lbracket"] == pytest.approx(1.9688363, rel=1e-7)


def test_structured_answer_on_the_aligned_square() -> None:
    """square_aligned: 20×20 quads of side 0.05 is the ideal; the packing should find it."""
    path = case_file("square_aligned")
    result = squarepack.mesh(squarepack.load_case(path))
    check_result(result, reference_for(path))
    r = result.report
    assert r["alignment_mean_deg"] < 2.0
    assert r["size_ratio_median"] == pytest.approx(1.0, abs=0.05)


def test_alignment_bands_on_a_uniform_field_square() -> None:
    """square_rot30 (a 30° field on a square whose sides are at 0°): away from the boundary
    the mesh follows the field closely, the band at the boundary is the boundary's own 30°.
    Measured (all-quad, seed 0): [0, 1)·d 20.8° mean / 31.8° p95, [1, 3)·d 4.8° / 16.2°,
    ≥ 3·d 1.2° / 3.9°."""
    r = meshed(case_file("square_rot30")).report
    near, mid, far = r["alignment_bands"]
    assert near["edges"] + mid["edges"] + far["edges"] == r["edges"]
    assert min(b["edges"] for b in (near, mid, far)) > 100
    assert far["mean_deg"] < 2.0 and far["p95_deg"] < 6.0
    assert mid["mean_deg"] < 7.0
    assert 15.0 < near["mean_deg"] < 25.0
    # square_aligned: the field along the sides, a structured grid, every band at 0°.
    aligned = meshed(case_file("square_aligned")).report
    assert all(b["mean_deg"] < 0.1 and b["p95_deg"] < 0.1 for b in aligned["alignment_bands"])


# ---------------------------------------------------------------------------------------------
# Reproducibility.


def _digest(result: squarepack.Result) -> str:
    h = hashlib.sha256()
    for a in (result.points, result.quads, result.triangles, result.node_loop):
        a = np.ascontiguousarray(a)
        h.update(str((a.dtype, a.shape)).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def test_same_seed_gives_identical_arrays() -> None:
    case = squarepack.load_case(case_file("plate_hole"))
    a = squarepack.mesh(case, seed=7)
    b = squarepack.mesh(case, seed=7)
    for name in ("points", "quads", "triangles", "node_loop"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape
        assert x.tobytes() == y.tobytes(), f"{name} differ between two runs with the same seed"


def test_seed_is_the_only_randomness() -> None:
    """The seed enters the mesh (two seeds, two meshes) and nothing else does (one seed, run
    twice, one mesh); every mesh is valid. On vortex the quadtree fill after the lattice keeps
    some of its jittered points; on plate_hole none survive, so the seed changes nothing there."""
    path = case_file("vortex")
    g = reference_for(path)
    case = squarepack.load_case(path)
    digests = {}
    for seed in (1, 12345):
        first, again = squarepack.mesh(case, seed=seed), squarepack.mesh(case, seed=seed)
        assert _digest(first) == _digest(again), f"seed {seed}: two runs, two meshes"
        check_result(first, g)
        digests[seed] = _digest(first)
    assert digests[1] != digests[12345], "seeds 1 and 12345 give the same mesh: the seed does not enter"


_DIGEST_SCRIPT = """
import hashlib, sys
import numpy as np
import squarepack
r = squarepack.mesh(squarepack.load_case(sys.argv[1]), mesh=sys.argv[2], seed=3)
h = hashlib.sha256()
for a in (r.points, r.quads, r.triangles, r.node_loop):
    a = np.ascontiguousarray(a)
    h.update(str((a.dtype, a.shape)).encode())
    h.update(a.tobytes())
print(h.hexdigest())
"""


def _digest_in_subprocess(path: Path, kind: str, threads: int | None) -> str:
    env = dict(os.environ)
    if threads is not None:
        env["RAYON_NUM_THREADS"] = str(threads)
    env.pop("PYTHONPATH", None)
    p = subprocess.run(
        [sys.executable, "-c", _DIGEST_SCRIPT, str(path), kind],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
        stdin=subprocess.DEVNULL,
    )
    assert p.returncode == 0, p.stderr
    return p.stdout.strip()


@pytest.mark.parametrize(
    "name,kind",
    [
        ("plate_hole", "all-quad"),  # "boundary": the CG solve
        ("vortex", "quad-dominant"),  # vector_expr: no solve
        ("lbracket", "all-quad"),
        ("square_aligned", "all-quad"),
    ],
)
def test_mesh_does_not_depend_on_the_thread_count(name: str, kind: str) -> None:
    path = case_file(name)
    one = _digest_in_subprocess(path, kind, 1)
    two = _digest_in_subprocess(path, kind, 2)
    assert one == two, f"{name} ({kind}): RAYON_NUM_THREADS=1 and 2 give different meshes"
    # ... and the same as in this process (whatever its thread pool).
    here = squarepack.mesh(squarepack.load_case(path), mesh=kind, seed=3)
    assert _digest(here) == one


@pytest.mark.parametrize(
    "name",
    ["plate_hole", "square_aligned", "vortex"],
)
def test_same_seed_same_mesh_in_fresh_processes(name: str) -> None:
    """Four fresh interpreters, default thread pool: one mesh, byte for byte."""
    digests = {_digest_in_subprocess(case_file(name), "all-quad", None) for _ in range(4)}
    assert len(digests) == 1, f"{name}: {len(digests)} different meshes from 4 runs with seed 3"


# ---------------------------------------------------------------------------------------------
# The checker itself catches what it claims to.


def _grid(n: int = 3):
    idx = lambda i, j: j * (n + 1) + i  # noqa: E731
    pts = np.array([[i / n, j / n] for j in range(n + 1) for i in range(n + 1)], float)
    quads = np.array([[idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)] for j in range(n) for i in range(n)])
    return pts, quads


def test_checker_accepts_a_grid_and_rejects_broken_meshes() -> None:
    from conftest import check_mesh

    pts, quads = _grid()
    check_mesh(pts, quads, area=1.0, holes=0, all_quad=True, distance=lambda p: np.minimum.reduce(
        [p[:, 0], 1 - p[:, 0], p[:, 1], 1 - p[:, 1]]))
    flipped = quads.copy()
    flipped[4] = flipped[4][::-1]
    broken = {
        "clockwise": (pts, flipped),
        "degenerate": (pts, np.vstack([quads[:-1], [[quads[-1][0], quads[-1][0], quads[-1][2], quads[-1][3]]]])),
        "unused node": (np.vstack([pts, [[0.5, 0.5]]]), quads),
        "hole": (pts, np.delete(quads, 4, axis=0)),
        "overlap": (pts, np.vstack([quads, quads[:1]])),
    }
    for what, (p, q) in broken.items():
        with pytest.raises(AssertionError):
            check_mesh(p, q, holes=0)
        assert what
    # Hanging node: split the middle cell's right neighbour into two quads with a mid node.
    p2 = np.vstack([pts, [[2 / 3, 0.5], [1.0, 0.5]]])
    n = len(pts)
    q2 = [q for k, q in enumerate(quads.tolist()) if k != 5]
    a, b, c, d = quads[5]
    q2 += [[a, b, n + 1, n], [n, n + 1, c, d]]
    with pytest.raises(AssertionError, match="hanging"):
        check_mesh(p2, np.array(q2))
    # Off the curve, wrong area.
    with pytest.raises(AssertionError, match="off the true curve"):
        check_mesh(pts * 1.01, quads, distance=lambda p: np.minimum.reduce(
            [np.abs(p[:, 0]), np.abs(1 - p[:, 0]), np.abs(p[:, 1]), np.abs(1 - p[:, 1])]))
    with pytest.raises(AssertionError, match="area"):
        check_mesh(pts * 1.01, quads, area=1.0)
