"""A linear-elastic analysis with two materials on a squarepack mesh, with scikit-fem.

The plate with a circular inclusion (cases/plate_inclusion.json) is meshed all-quad; each
element's material comes from its region (``Result.element_region``), the boundary conditions
from the named curves (``Result.curve_edges()``): the curve "left" is clamped, a uniform
traction pulls on "right". Run it from the repository root:

    python examples/two_materials_skfem.py

It prints the mean displacement of the loaded edge for a stiff inclusion and, as a check, for
an inclusion of the matrix's own material, where plane-stress tension with ν = 0 gives exactly
σ·L/E.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import skfem
from skfem.helpers import ddot, eye, sym_grad, trace

import squarepack

CASE = Path(__file__).resolve().parent.parent / "cases" / "plate_inclusion.json"


def analyse(result: squarepack.Result, young: dict[str, float], poisson: float, traction: float) -> float:
    """Mean x-displacement of the curve "right" under `traction` there, "left" clamped.

    `young` gives each region's Young's modulus by name.
    """
    mesh = skfem.MeshQuad(result.points[:, :2].T.copy(), result.quads.T.copy())
    # The named curves as scikit-fem boundaries: their mesh edges are facets of its mesh.
    facet_of = {tuple(sorted(f)): k for k, f in enumerate(mesh.facets.T)}
    edges, curve = result.curve_edges()
    names = result.curve_names
    boundaries = {
        name: np.array([facet_of[tuple(sorted(e))] for e in edges[curve == i]])
        for i, name in enumerate(names)
    }
    element = skfem.ElementVector(skfem.ElementQuad1())
    basis = skfem.Basis(mesh, element)
    # The material of each element, from its region.
    modulus = np.array([young[result.region_names[r]] for r in result.element_region])
    constant = basis.with_element(skfem.ElementQuad0())
    lam = constant.interpolate(modulus * poisson / ((1 + poisson) * (1 - poisson)))  # plane stress
    mu = constant.interpolate(modulus / (2 * (1 + poisson)))

    @skfem.BilinearForm
    def stiffness(u, v, w):
        strain = sym_grad(u)
        stress = 2 * w.mu * strain + w.lam * eye(trace(strain), 2)
        return ddot(stress, sym_grad(v))

    @skfem.LinearForm
    def pull(v, w):
        return traction * v[0]

    K = stiffness.assemble(basis, lam=lam, mu=mu)
    right = skfem.FacetBasis(mesh, element, facets=boundaries["right"])
    f = pull.assemble(right)
    clamped = basis.get_dofs(boundaries["left"]).all()
    u = skfem.solve(*skfem.condense(K, f, D=clamped))
    right_nodes = np.unique(edges[curve == names.index("right")])
    return float(u[basis.nodal_dofs[0]][right_nodes].mean())


def main() -> int:
    result = squarepack.mesh(squarepack.load_case(CASE))
    print(f"{len(result.quads)} quads in regions {result.region_names}")
    traction, length = 0.01, 2.0
    same = analyse(result, {"matrix": 1.0, "inclusion": 1.0}, 0.0, traction)
    stiff = analyse(result, {"matrix": 1.0, "inclusion": 10.0}, 0.3, traction)
    print(f"one material, nu = 0: mean end displacement {same:.6f} (exact {traction * length:.6f})")
    print(f"inclusion 10x stiffer: mean end displacement {stiff:.6f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
