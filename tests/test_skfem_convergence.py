"""scikit-fem solves a Poisson problem with a known solution on squarepack's meshes of an
annulus (cases/annulus.json) at three halved sizes: the L2 error falls at the elements' order,
h² with quad4 and h³ with quad9, and the quad9 rate comes from the mid-edge nodes on the circles
(on their chords instead it falls back to h²).

The solution vanishes on both circles, so the Dirichlet condition is u = 0 at every boundary
node, as an analyst would set it: a mesh whose boundary is only near the circle then solves a
slightly different problem, and that is what the curved nodes correct. (Dirichlet data taken
from the exact u at each node would hide it: u is smooth across the circle, so a polygonal
domain with that data is solved to the elements' order either way.)
"""

from __future__ import annotations

import numpy as np
import pytest
import skfem
from skfem.helpers import dot, grad

import squarepack

CASE = "cases/annulus.json"
#: The annulus of cases/annulus.json, centred at the origin.
INNER, OUTER = 0.4, 1.0
#: Three halved sizes. Measured (seed 0, 1, 2; least-squares slope over the three sizes):
#: 0.06/0.03/0.015 gives quad4 2.01–2.02, quad9 3.05, quad9 on chords 1.94, every halving
#: within 0.1 of that; 0.1/0.05/0.025 is noisier (quad4's last halving 1.95 at seed 0) and
#: 0.05/0.025/0.0125 takes twice as long. About 20 s of CPU on the project's machine.
SIZES = (0.06, 0.03, 0.015)
#: The rates issue 16 asks for: 2 and 3 less a margin for unstructured meshes.
RATE_QUAD4, RATE_QUAD9 = 1.9, 2.8
#: Below this, quad9 on chords has not reached third order (measured 1.9–2.0).
RATE_CHORDS_MAX = 2.5
#: quad9 on chords is this many times less accurate at the finest size (measured 44).
CHORDS_FACTOR = 10
#: Gauss rule order of the assembly and the error integral: exact for the quad9 products and
#: well past the error's order for the transcendental u and f.
INTORDER = 8

#: u = sin(k (r − INNER)) (1 + cos(3θ)/2), zero on both circles, not a polynomial in x, y.
K = np.pi / (OUTER - INNER)


def exact(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    r, t = np.hypot(x, y), np.arctan2(y, x)
    return np.sin(K * (r - INNER)) * (1 + 0.5 * np.cos(3 * t))


def source(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """f = −Δu, in polar coordinates: −(R'' + R'/r) Θ − R Θ'' / r²."""
    r, t = np.hypot(x, y), np.arctan2(y, x)
    radial, d_radial = np.sin(K * (r - INNER)), K * np.cos(K * (r - INNER))
    angular, dd_angular = 1 + 0.5 * np.cos(3 * t), -4.5 * np.cos(3 * t)
    return -((-(K**2) * radial + d_radial / r) * angular + radial * dd_angular / r**2)


def l2_error(mesh: skfem.Mesh, element: skfem.Element) -> float:
    """‖u_h − u‖ over the mesh's domain, u = 0 at every boundary node; u and f are evaluated
    at the quadrature points mapped through the mesh's (isoparametric for MeshQuad2) map."""
    basis = skfem.Basis(mesh, element, intorder=INTORDER)
    stiffness = skfem.BilinearForm(lambda u, v, w: dot(grad(u), grad(v))).assemble(basis)
    load = skfem.LinearForm(lambda v, w: source(*w.x) * v).assemble(basis)
    uh = skfem.solve(*skfem.condense(stiffness, load, D=basis.get_dofs()))
    error = skfem.Functional(lambda w: (w.uh - exact(*w.x)) ** 2)
    return float(np.sqrt(error.assemble(basis, uh=basis.interpolate(uh))))


def on_chords(h: squarepack.HighOrder) -> np.ndarray:
    """The quad9 points with every mid-edge node at its chord's midpoint (and the centres
    blended again), the mesh squarepack would give without curved sides."""
    p = h.points.copy()
    q = h.quads
    for k in range(4):
        p[q[:, 4 + k]] = 0.5 * (h.points[q[:, k]] + h.points[q[:, (k + 1) % 4]])
    p[q[:, 8]] = 0.5 * p[q[:, 4:8]].sum(axis=1) - 0.25 * p[q[:, :4]].sum(axis=1)
    return p


def rates(errors: np.ndarray) -> tuple[float, np.ndarray]:
    """The least-squares slope of log e against log h over all sizes, and each halving's."""
    slope = float(np.polyfit(np.log(SIZES), np.log(errors), 1)[0])
    return slope, np.log2(errors[:-1] / errors[1:])


@pytest.fixture(scope="module")
def errors() -> dict[str, np.ndarray]:
    """L2 errors at each of SIZES for quad4, quad9, and quad9 on chords (one mesh per size)."""
    out: dict[str, list[float]] = {"quad4": [], "quad9": [], "quad9 on chords": []}
    for size in SIZES:
        r = squarepack.mesh(squarepack.load_case(CASE, size=size), order=2)
        h = r.high_order
        assert r.report["valid"] and len(h.straightened) == 0
        linear = skfem.MeshQuad1(r.points.T.copy(), r.quads.T.copy())
        out["quad4"].append(l2_error(linear, skfem.ElementQuad1()))
        # squarepack's quad9 node order (Gmsh's) is scikit-fem's: see the node-order test.
        cells = h.quads.T.copy()
        out["quad9"].append(l2_error(skfem.MeshQuad2(h.points.T.copy(), cells), skfem.ElementQuad2()))
        chords = skfem.MeshQuad2(on_chords(h).T.copy(), cells)
        out["quad9 on chords"].append(l2_error(chords, skfem.ElementQuad2()))
    return {k: np.array(v) for k, v in out.items()}


def test_scikit_fem_quad9_node_order_is_squarepacks() -> None:
    """MeshQuad2 takes the 9 nodes in Gmsh's order (corners counter-clockwise, mid-edge nodes
    of 0–1, 1–2, 2–3, 3–0, centre): its isoparametric map sends ElementQuad2's reference nodes
    to squarepack's nodes of every element, curved sides included."""
    r = squarepack.mesh(squarepack.load_case(CASE, size=0.2), order=2)
    h = r.high_order
    mesh = skfem.MeshQuad2(h.points.T.copy(), h.quads.T.copy())
    mapped = mesh.mapping().F(skfem.ElementQuad2().doflocs.T)  # (2, elements, 9)
    np.testing.assert_allclose(mapped.transpose(1, 2, 0), h.points[h.quads], atol=1e-13)
    # And the basis puts each element's degrees of freedom at those nodes.
    basis = skfem.Basis(mesh, skfem.ElementQuad2())
    dofs_at = basis.doflocs[:, basis.element_dofs].transpose(2, 1, 0)
    np.testing.assert_allclose(dofs_at, h.points[h.quads], atol=1e-13)
    # The curved sides are there: the mapped boundary mid-edge nodes are on the circles.
    mids = np.unique(h.quads[:, 4:8])
    mids = mids[h.node_loop[mids] >= 0]
    radius = np.hypot(*h.points[mids].T)
    assert np.all(np.isclose(radius, OUTER, rtol=1e-12) | np.isclose(radius, INNER, rtol=1e-12))


def test_scikit_fem_poisson_on_an_annulus_converges_at_the_elements_order(errors: dict) -> None:
    for name, floor in (("quad4", RATE_QUAD4), ("quad9", RATE_QUAD9)):
        e = errors[name]
        slope, halvings = rates(e)
        assert np.all(np.diff(e) < 0), f"{name}: errors {e}"
        message = f"{name}: errors {e}, slope {slope:.2f}, halvings {halvings}"
        assert slope >= floor and halvings[-1] >= floor, message


def test_quad9_needs_its_curved_boundary_nodes(errors: dict) -> None:
    """On chords, the quad9 error is the polygon's O(h²), and at the finest size far above the
    curved mesh's (measured 44 times, 9.5 at the coarsest)."""
    slope, halvings = rates(errors["quad9 on chords"])
    assert slope < RATE_CHORDS_MAX and halvings[-1] < RATE_CHORDS_MAX, (slope, halvings)
    assert errors["quad9 on chords"][-1] > CHORDS_FACTOR * errors["quad9"][-1]
