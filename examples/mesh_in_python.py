"""Mesh from Python: a case file, and a case built in code with callables.

    python examples/mesh_in_python.py [OUTPUT_DIR]

Writes plate_hole.vtu, plate_hole.msh and turning.msh into OUTPUT_DIR (default: the current
directory) and prints a few quality numbers.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import squarepack

#: The benchmark cases, in the repository.
CASES = Path(__file__).resolve().parents[1] / "cases"


def from_file(out: Path) -> None:
    case = squarepack.load_case(CASES / "plate_hole.json")
    result = squarepack.mesh(case)  # all-quad, seed 0
    r = result.report
    print(f"{case.name}: {len(result.quads)} quads, eps_t {r['eps_t']:.3f}, "
          f"scaled Jacobian mean {r['scaled_jacobian_mean']:.3f}, valid {r['valid']}")
    result.write(str(out / "plate_hole.vtu"))
    result.write(str(out / "plate_hole.msh"))  # Gmsh 4.1, groups "outer", "hole_1", "domain"
    mesh = result.to_meshio()
    print("  groups:", sorted(mesh.field_data))


def in_code(out: Path) -> None:
    # Every polygon vertex is a corner: give curved holes as circles (or SVG arcs), not as
    # finely sampled polygons.
    try:
        from shapely.geometry import Polygon, box
    except ImportError:  # shapely is optional: the same loops as arrays
        outer = np.array([[0, 0], [2, 0], [2, 1], [0, 1]], float)
        holes = [np.array([[0.4, 0.3], [0.8, 0.3], [0.8, 0.7], [0.4, 0.7]])]
    else:
        outer = Polygon([(0, 0), (2, 0), (2, 1), (0, 1)], [box(0.4, 0.3, 0.8, 0.7).exterior.coords])
        holes = []
    case = squarepack.Case(
        outer,
        holes=holes,
        size=lambda x, y: 0.02 + 0.03 * x,                 # finer on the left
        direction=lambda x, y: 20 * x,                     # degrees: 0° on the left, 40° on the right
        name="turning",
    )
    prep = squarepack.prepare(case)
    print(f"{case.name}: about {prep.estimated_elements:.0f} elements expected")

    def progress(stage: str, iteration: int, max_iterations: int, cells: int, residual: float):
        if stage == "packing" and iteration and iteration % 100 == 0:
            print(f"  packing {iteration}/{max_iterations}, {cells} cells, movement {residual:.1e}")
        return None  # returning False would stop the run (KeyboardInterrupt)

    result = squarepack.mesh(case, seed=1, progress=progress)
    r = result.report
    print(f"  {len(result.quads)} quads, alignment mean {r['alignment_mean_deg']:.1f} deg, valid {r['valid']}")
    result.write(str(out / "turning.msh"))


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(".")
    out.mkdir(parents=True, exist_ok=True)
    from_file(out)
    in_code(out)
