"""Warm remeshing (paper §4.3): start the packing from a previous run's cells.

After a small change of the domain, the size d or the direction v, the previous packing is
already close to the new equilibrium: the core drops the previous face cells that fall outside
the new face (or too near its boundary), packs the boundary anew, and runs the dynamics with
population control from there, then triangulates and merges as usual.

A packing can be kept between runs in a ``.npz`` file (:func:`save_packing`,
:func:`load_packing`); ``squarepack mesh CASE --from prev.npz --save-packing out.npz`` does the
same from the command line.
"""

from __future__ import annotations

import json
import os
import zipfile
from typing import Any, Optional, Union

import numpy as np

from . import _core
from ._core import InputError
from .case import Case
from .result import Result, _check_case, _params_json, mesh, progress_hook

#: The format tag and version written into every packing file.
PACKING_FORMAT = "squarepack-packing"
PACKING_VERSION = 1
_ARRAYS = ("centres", "sides", "angles", "is_boundary")

PackingLike = Union[Result, np.ndarray, str, os.PathLike, None]


def face_cells(previous: PackingLike) -> Optional[np.ndarray]:
    """The (n, 2) face-cell centres of a previous packing: a Result, a packing file or an array
    (None stays None: no warm start)."""
    return warm_cells(previous)[0]


WarmCells = tuple[Optional[np.ndarray], Optional[np.ndarray], Optional[np.ndarray]]


def warm_cells(previous: PackingLike) -> WarmCells:
    """The face-cell centres (n, 2) of a previous packing, and the spacing (n,) and cross angle
    (n,) each was packed at when known (a Result or a packing file; a bare array has neither)."""
    if previous is None:
        return None, None, None
    if isinstance(previous, Result):
        core = previous._core
        data = {
            "centres": np.asarray(core.cell_centres, float),
            "sides": np.asarray(core.cell_sides, float),
            "angles": np.asarray(core.cell_angles, float),
            "is_boundary": np.asarray(core.cell_is_boundary, bool),
        }
    elif isinstance(previous, (str, os.PathLike)):
        data = read_packing(previous)
    else:
        try:
            pts = np.asarray(previous, dtype=float)
        except (TypeError, ValueError):
            raise InputError(
                f"a warm start must be a Result, a packing file or an (n, 2) array of cell "
                f"centres, got {type(previous).__name__}"
            ) from None
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise InputError(
                f"a warm start must be an (n, 2) array of cell centres, got shape {pts.shape}"
            )
        return np.ascontiguousarray(pts), None, None
    return _face_cells(data)


def _face_cells(data: dict[str, Any]) -> WarmCells:
    """The core's choice of the cells a warm start starts from (boundary cells left out)."""
    return _core.face_cells(
        np.ascontiguousarray(data["centres"], float),
        np.ascontiguousarray(data["sides"], float),
        np.ascontiguousarray(data["angles"], float),
        np.ascontiguousarray(data["is_boundary"], bool),
    )


def remesh(
    previous: PackingLike,
    new_case: Case,
    *,
    tolerance: Optional[float] = None,
    **mesh_kwargs: Any,
) -> Result:
    """Mesh ``new_case`` starting from the packing of ``previous`` (a Result, a ``.npz`` packing
    file or an (n, 2) array of face-cell centres; None meshes from scratch); ``mesh_kwargs`` as
    for :func:`squarepack.mesh`.

    What is carried over:

    - the face cells, dropped where they fall outside the new face or too near its boundary
      (which is packed anew), with a lattice grown into the gaps;
    - their sides and cross angles (from a Result or a file, not from a bare array): where d
      or v changed, the cells are first carried to the new spacing along rays from the finest
      point and turned with the cross, and cells whose spacing or cross changed unlike the rest
      are dropped and regrown;
    - from a Result only: the domain and the fields, where ``new_case`` has the same domain,
      size or direction spec (and mesh kind) as the previous case.

    tolerance: the packing stops when the mean cell movement of a step falls below this
        fraction of the spacing. By default a warm start stops at 15× the tolerance of a run
        from scratch (3e-3 against 2e-4): it begins near equilibrium, and its last iterations
        change nothing measurable (benchmarks/remesh_warm.py --wide). A value given here is
        multiplied the same way; measure before relying on it.

    The previous packing should be of the same mesh kind (all-quad packs at 2·d, quad-dominant
    at d); otherwise every cell is the wrong size and the warm start gains little.
    """
    if {"warm_start", "warm_sides", "warm_angles"} & mesh_kwargs.keys():
        raise TypeError("remesh() takes the warm start from `previous`, not from warm_start=")
    progress = mesh_kwargs.pop("progress", None)
    check = mesh_kwargs.pop("check", True)
    params = json.loads(_params_json(**mesh_kwargs))
    if tolerance is not None:
        if not (
            isinstance(tolerance, (int, float)) and tolerance > 0 and np.isfinite(tolerance)
        ):
            raise InputError(f"tolerance must be a number > 0, got {tolerance!r}")
        params.setdefault("packing", {})["tolerance"] = float(tolerance)
    _check_case(new_case)
    with progress_hook(progress) as hook:
        if isinstance(previous, Result):
            # The whole previous run: the core reuses its domain and fields where the case
            # left them as they were, and reads its cells, their sides and angles itself.
            core = _core.generate(
                new_case._core, json.dumps(params), hook, check, previous=previous._core
            )
        else:
            warm, sides, angles = warm_cells(previous)
            core = _core.generate(
                new_case._core,
                json.dumps(params),
                hook,
                check,
                warm,
                sides,
                warm_angles=angles,
            )
    return Result(core)


def save_packing(result: Result, path: Union[str, os.PathLike]) -> None:
    """Write the packing of ``result`` (every cell: centre, side, angle, boundary flag) to a
    ``.npz`` file with a format tag and version."""
    core = result._core
    centres = np.asarray(core.cell_centres, float)
    np.savez(
        path,
        format=np.array(PACKING_FORMAT),
        version=np.array(PACKING_VERSION),
        kind=np.array(result.kind),
        centres=centres,
        sides=np.asarray(core.cell_sides, float),
        angles=np.asarray(core.cell_angles, float),
        is_boundary=np.asarray(core.cell_is_boundary, bool),
    )


def read_packing(path: Union[str, os.PathLike]) -> dict[str, Any]:
    """Every array of a packing file, validated: centres (n, 2), sides (n,), angles (n,),
    is_boundary (n,), and the mesh kind it was packed for."""
    p = os.fspath(path)
    if not os.path.isfile(p):
        raise InputError(f"{p}: no such packing file")
    if not zipfile.is_zipfile(p):
        raise InputError(f"{p}: not a packing file (an .npz archive, as save_packing writes)")
    try:
        with np.load(p, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
        raise InputError(f"{p}: not a packing file (.npz): {e}") from None
    if not isinstance(data, dict) or "format" not in data:
        raise InputError(f"{p}: not a squarepack packing file (no format tag)")
    tag = str(data["format"])
    if tag != PACKING_FORMAT:
        raise InputError(f"{p}: format tag is {tag!r}, expected {PACKING_FORMAT!r}")
    try:
        version = int(data.get("version", -1))
    except (TypeError, ValueError):
        version = -1
    if version != PACKING_VERSION:
        raise InputError(
            f"{p}: packing format version {version} is not supported (this squarepack reads {PACKING_VERSION})"
        )
    missing = [k for k in _ARRAYS if k not in data]
    if missing:
        raise InputError(f"{p}: packing file lacks {', '.join(missing)}")
    c = np.asarray(data["centres"])
    n = len(c) if c.ndim else -1
    if c.ndim != 2 or c.shape[1] != 2 or c.dtype.kind != "f":
        raise InputError(f"{p}: centres must be an (n, 2) float array, got {c.shape} {c.dtype}")
    for k in ("sides", "angles", "is_boundary"):
        a = np.asarray(data[k])
        if a.shape != (n,):
            raise InputError(f"{p}: {k} must have shape ({n},), got {a.shape}")
    if np.asarray(data["is_boundary"]).dtype != bool:
        raise InputError(f"{p}: is_boundary must be boolean")
    if not (
        np.all(np.isfinite(c))
        and np.all(np.isfinite(data["sides"]))
        and np.all(np.isfinite(data["angles"]))
    ):
        raise InputError(f"{p}: packing has non-finite values")
    return {
        "kind": str(data.get("kind", "")),
        "centres": c.astype(float),
        "sides": np.asarray(data["sides"], float),
        "angles": np.asarray(data["angles"], float),
        "is_boundary": np.asarray(data["is_boundary"], bool),
    }


def load_packing(path: Union[str, os.PathLike]) -> np.ndarray:
    """The (n, 2) face-cell centres of a packing file, ready for ``mesh(..., warm_start=)``."""
    return _face_cells(read_packing(path))[0]
