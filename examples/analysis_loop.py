"""An adaptive analysis loop: mesh, solve, take the mesh's direction and size from the solution,
remesh from the previous packing, repeat.

The problem is the benchmark ``plate_hole`` case (``cases/plate_hole.json``) (a 2 × 1 plate with a hole of radius 0.25) in
plane-stress tension: the left edge slides on a roller (u_x = 0, and u_y = 0 at one corner), the
right edge is pulled with a unit traction. It is solved with scikit-fem's bilinear quads
(``skfem.MeshQuad``, ``ElementQuad1``) on squarepack's all-quad mesh. From each solution:

- direction: the principal stress directions (a symmetric tensor; its two principal directions
  are perpendicular, so they are one cross), written as the 4-component cell array "stress";
- size: a stress-level indicator, d = d0 · clip(sqrt(σ_ref / σ_vm), 0.6, 1.25) with σ_ref the
  applied traction: finer where the von Mises stress concentrates (beside the hole), coarser
  where the plate carries little (ahead of and behind the hole).

Both are handed to the next ``squarepack.Case`` as ``(meshio_mesh, "array")`` and the new mesh
is made by ``squarepack.remesh`` from the previous packing (paper §4.3). Each round writes
``round_<k>.png`` (the mesh, and the von Mises stress on it) and ``round_<k>.vtu`` (the mesh
with its stress, a file a case can read through ``{"file": "round_<k>.vtu", "array": "stress"}``).

    pip install scikit-fem
    python examples/analysis_loop.py [--rounds 3] [--out analysis_loop_out] [--cases DIR]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import meshio  # noqa: E402
import numpy as np  # noqa: E402
import squarepack  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from squarepack import plot  # noqa: E402

#: The benchmark cases, in the repository.
CASES = Path(__file__).resolve().parents[1] / "cases"

E, NU = 1.0, 0.3  # plane stress; only stress directions and ratios matter here
TRACTION = 1.0
D0 = 0.04  # plate_hole's uniform size


def solve(points: np.ndarray, quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Plane-stress linear elasticity; returns the mean stress of each quad as (m, 2, 2), and
    the displacement at the nodes (n, 2)."""
    from skfem import (
        Basis,
        ElementQuad1,
        ElementVector,
        FacetBasis,
        LinearForm,
        MeshQuad,
        asm,
        condense,
        solve,
    )
    from skfem.models.elasticity import linear_elasticity

    mesh = MeshQuad(np.ascontiguousarray(points.T), np.ascontiguousarray(quads.T))
    basis = Basis(mesh, ElementVector(ElementQuad1()), intorder=2)
    mu = E / (2 * (1 + NU))
    lam = E * NU / (1 - NU * NU)  # plane stress: λ* = 2λμ / (λ + 2μ) = E ν / (1 − ν²)
    K = asm(linear_elasticity(lam, mu), basis)

    xmax = points[:, 0].max()
    right = FacetBasis(
        mesh, basis.elem, facets=mesh.facets_satisfying(lambda x: np.isclose(x[0], xmax))
    )

    @LinearForm
    def pull(v, w):
        return TRACTION * v.value[0]

    f = asm(pull, right)
    left = basis.get_dofs(lambda x: np.isclose(x[0], points[:, 0].min())).nodal["u^1"]
    corner = int(
        np.argmin(np.hypot(points[:, 0] - points[:, 0].min(), points[:, 1] - points[:, 1].min()))
    )
    fixed = np.concatenate([left, [basis.nodal_dofs[1, corner]]])
    u = solve(*condense(K, f, D=fixed))

    grad = basis.interpolate(u).grad  # (2, 2, elements, quadrature points)
    strain = 0.5 * (grad + grad.transpose(1, 0, 2, 3)).mean(axis=3)  # (2, 2, m)
    trace = strain[0, 0] + strain[1, 1]
    stress = 2 * mu * strain + lam * trace * np.eye(2)[:, :, None]
    return stress.transpose(2, 0, 1), u[basis.nodal_dofs].T


def von_mises(stress: np.ndarray) -> np.ndarray:
    sx, sy, txy = stress[:, 0, 0], stress[:, 1, 1], stress[:, 0, 1]
    return np.sqrt(sx * sx - sx * sy + sy * sy + 3 * txy * txy)


def analysis_mesh(points: np.ndarray, quads: np.ndarray, stress: np.ndarray) -> meshio.Mesh:
    """The mesh with the analysis results: "stress" (4 components, a flattened 2×2, so it can
    never be taken for a vector) and the size indicator "h", both cell arrays."""
    size = D0 * np.clip(np.sqrt(TRACTION / np.maximum(von_mises(stress), 1e-12)), 0.6, 1.25)
    return meshio.Mesh(
        np.column_stack([points, np.zeros(len(points))]),
        [("quad", quads)],
        cell_data={
            "stress": [stress.reshape(-1, 4)],
            "h": [size],
            "von_mises": [von_mises(stress)],
        },
    )


def picture(path: str, k: int, result: squarepack.Result, stress: np.ndarray, note: str) -> None:
    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 10.5), layout="constrained")
    plot.plot_mesh(a, result.points, result.quads, result.triangles, result.polylines())
    a.set_aspect("equal")
    a.set_title(
        f"round {k}: {len(result.quads)} quads, ε_t {result.report['eps_t']:.3f}, "
        f"ε_g {result.report['eps_g']:.3f}, alignment {result.report['alignment_mean_deg']:.1f}°\n{note}"
    )
    polys = PolyCollection(
        result.points[result.quads], array=von_mises(stress), cmap="viridis", edgecolors="face"
    )
    b.add_collection(polys)
    b.autoscale_view()
    b.set_aspect("equal")
    fig.colorbar(polys, ax=b, label="von Mises stress (unit traction)", shrink=0.8)
    b.set_title("von Mises stress on this mesh")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default="analysis_loop_out")
    ap.add_argument("--cases", default=str(CASES), help="directory holding plate_hole.json")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    base = squarepack.load_case(os.path.join(args.cases, "plate_hole.json"))
    outer = np.array([[0, 0], [2, 0], [2, 1], [0, 1]], float)
    hole = {"circle": {"center": [0.6, 0.5], "radius": 0.25}}

    t = time.perf_counter()
    result = squarepack.mesh(base)
    note = f"from scratch, direction from the boundary, {result.packing['iterations']} packing iterations"
    for k in range(1, args.rounds + 1):
        seconds = time.perf_counter() - t
        stress, u = solve(result.points, result.quads)
        vm = von_mises(stress)
        print(
            f"round {k}: {len(result.quads)} quads, valid {result.report['valid']}, "
            f"eps_t {result.report['eps_t']:.4f}, eps_g {result.report['eps_g']:.4f}, "
            f"mesh {seconds:.2f} s ({result.packing['iterations']} packing iterations); "
            f"max element von Mises {vm.max():.3f} (Heywood, hole of half the width: 4.25 at the edge), "
            f"max u_x {u[:, 0].max():.3f}"
        )
        picture(os.path.join(args.out, f"round_{k}.png"), k, result, stress, note)
        analysis = analysis_mesh(result.points, result.quads, stress)
        analysis.write(os.path.join(args.out, f"round_{k}.vtu"))
        if k == args.rounds:
            break
        case = squarepack.Case(
            outer,
            holes=[hole],
            size=(analysis, "h"),
            direction=(analysis, "stress"),
            name=f"plate_hole_round_{k + 1}",
        )
        t = time.perf_counter()
        result = squarepack.remesh(result, case)
        note = f"warm from round {k}, principal stress directions, {result.packing['iterations']} packing iterations"
    print(f"wrote {args.out}/round_1..{args.rounds}.png and .vtu")


if __name__ == "__main__":
    main()
