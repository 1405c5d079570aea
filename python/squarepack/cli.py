"""The `squarepack` command: `mesh`, `fields` and `check` subcommands.

Bad input exits with status 2 and one line on stderr; a mesh that could not be made exits 1.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any, Optional, Sequence

import numpy as np

from ._core import InputError, MeshError

EXIT_MESH_ERROR = 1
EXIT_INPUT_ERROR = 2
EXIT_INTERRUPTED = 130


class ProgressBar:
    """A one-line progress bar on stderr, only when stderr is a terminal."""

    WIDTH = 30

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.stage = ""
        self.start = time.perf_counter()

    def __call__(self, stage: str, iteration: int, max_iterations: int, cells: int, residual: float) -> None:
        if not self.enabled:
            return
        if stage != "packing" or max_iterations == 0:
            self.stage = stage
            sys.stderr.write(f"\r\033[K{stage} …")
        else:
            done = int(self.WIDTH * min(1.0, iteration / max(1, max_iterations)))
            bar = "#" * done + "." * (self.WIDTH - done)
            sys.stderr.write(
                f"\r\033[Kpacking [{bar}] it {iteration}/{max_iterations}  {cells} cells  movement {residual:.1e}"
            )
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write(f"\r\033[Kdone in {time.perf_counter() - self.start:.2f} s\n")
            sys.stderr.flush()


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="squarepack",
        description="Quadrilateral meshes that follow a direction field, by packing square cells.",
    )
    p.add_argument("--version", action="store_true", help="print the version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    m = sub.add_parser("mesh", help="mesh a case file", description="Mesh a squarepack-case/1 file.")
    m.add_argument("case", help="the case file (JSON, format squarepack-case/1)")
    m.add_argument("-o", "--output", action="append", default=[], metavar="FILE",
                   help="write the mesh; the format follows the extension (.msh .vtu .inp ...); repeatable")
    m.add_argument("--mesh", choices=["all-quad", "quad-dominant"], help="override the case's mesh kind")
    m.add_argument("--msh-version", choices=["4.1", "2.2"], default="4.1", help="Gmsh file version for .msh")
    m.add_argument("--seed", type=int, default=0, help="seed of the initial jitter (default 0)")
    m.add_argument("--merge", choices=["auto", "greedy", "matching"], default="auto",
                   help="triangle-pair selection: the paper's greedy queue, or greedy plus augmenting "
                        "paths (fewer triangles, worse alignment); auto (default): matching for "
                        "quad-dominant output, greedy for all-quad")
    m.add_argument("--max-iterations", type=int, help="cap on packing iterations")
    m.add_argument("--smoothing", type=int, default=10, metavar="N",
                   help="Laplacian smoothing sweeps after the split (default 10; 0 gives the paper's raw mesh)")
    m.add_argument("--max-elements", type=float, default=20e6, help="refuse cases estimated above this")
    m.add_argument("--report", metavar="FILE", help="write the quality report as JSON")
    m.add_argument("--plot", metavar="FILE", help="draw the mesh (png, svg, pdf)")
    m.add_argument("--stages", metavar="FILE", help="draw the method's stages side by side")
    m.add_argument("--plot-quality", metavar="FILE", help="colour elements by a quality measure")
    m.add_argument("--quality-measure", choices=["scaled_jacobian", "alignment"], default="scaled_jacobian")
    m.add_argument("--from", dest="warm_from", metavar="PREV.npz",
                   help="warm start: begin the packing from a packing saved by --save-packing")
    m.add_argument("--save-packing", metavar="OUT.npz", help="save the packing, for a later --from")
    m.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no table")

    f = sub.add_parser("fields", help="show a case's size and direction fields",
                       description="Build the fields of a case, print the element estimate, draw them.")
    f.add_argument("case")
    f.add_argument("--plot", metavar="FILE", help="draw the direction crosses coloured by size")
    f.add_argument("--max-elements", type=float, default=20e6)

    c = sub.add_parser("check", help="quality report of any mesh file against a case",
                       description="Compute squarepack's quality measures for any mesh file meshio reads.")
    c.add_argument("case")
    c.add_argument("mesh_file")
    c.add_argument("--report", metavar="FILE", help="write the report as JSON")
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = _parser().parse_args(argv)
    if args.version:
        from . import __version__

        print(f"squarepack {__version__}")
        return 0
    if args.command is None:
        _parser().print_help()
        return EXIT_INPUT_ERROR
    try:
        return {"mesh": _mesh, "fields": _fields, "check": _check}[args.command](args)
    except InputError as e:
        print(f"squarepack: error: {e}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except MeshError as e:
        print(f"squarepack: mesh error: {e}", file=sys.stderr)
        return EXIT_MESH_ERROR
    except KeyboardInterrupt:
        print("\nsquarepack: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as e:
        print(f"squarepack: error: {e}", file=sys.stderr)
        return EXIT_INPUT_ERROR


def _mesh(args: argparse.Namespace) -> int:
    from . import load_case, mesh

    case = load_case(args.case)
    warm = sides = angles = None
    if args.warm_from:
        from .remesh import warm_cells

        warm, sides, angles = warm_cells(args.warm_from)
    bar = ProgressBar(not args.quiet)
    try:
        result = mesh(
            case,
            mesh=args.mesh,
            seed=args.seed,
            max_elements=args.max_elements,
            merge=args.merge,
            max_iterations=args.max_iterations,
            smoothing=args.smoothing,
            progress=bar,
            warm_start=warm,
            warm_sides=sides,
            warm_angles=angles,
        )
    finally:
        bar.close()
    if args.save_packing:
        from .remesh import save_packing

        save_packing(result, args.save_packing)
    for out in args.output:
        fmt = "gmsh22" if out.endswith(".msh") and args.msh_version == "2.2" else None
        result.write(out, fmt)
    if args.report:
        _write_json(args.report, _report_document(case.name, result))
    if args.plot or args.stages or args.plot_quality:
        from . import pictures

        if args.plot:
            pictures.mesh_picture(result, args.plot)
        if args.stages:
            pictures.stages_picture(result, args.stages)
        if args.plot_quality:
            pictures.quality_picture(result, args.plot_quality, args.quality_measure)
    if not args.quiet:
        print(format_report(case.name, result.kind, result.report, result.timings, result.packing))
        written = (args.report, args.plot, args.stages, args.plot_quality, args.save_packing)
        for out in args.output + [a for a in written if a]:
            print(f"wrote {out}")
    return 0


def _fields(args: argparse.Namespace) -> int:
    from . import load_case, prepare

    case = load_case(args.case)
    prep = prepare(case, max_elements=args.max_elements)
    lo, hi = prep.size_range
    print(f"{case.name}: area {prep.area:.6g}, size d in [{lo:.4g}, {hi:.4g}]")
    print(f"estimated elements ({prep.kind}): {prep.estimated_elements:,.0f}")
    if args.plot:
        from . import pictures

        pictures.fields_picture(prep, args.plot, title=case.name)
        print(f"wrote {args.plot}")
    return 0


def _check(args: argparse.Namespace) -> int:
    from . import load_case, prepare
    from .io import read_mesh

    case = load_case(args.case)
    prep = prepare(case)
    points, quads, triangles = _read_mesh_file(args.mesh_file, read_mesh)
    report = json.loads(
        prep.quality(
            np.ascontiguousarray(points[:, :2], dtype=float),
            np.ascontiguousarray(np.asarray(quads, dtype=np.int64).reshape(-1, 4)),
            np.ascontiguousarray(np.asarray(triangles, dtype=np.int64).reshape(-1, 3)),
        )
    )
    if args.report:
        _write_json(args.report, {"case": case.name, "mesh_file": args.mesh_file, **report})
    print(format_report(case.name, "mesh file", report, [], None))
    # An invalid mesh is a finding, not a crash: exit 1 so scripts notice it.
    return 0 if report.get("valid") else EXIT_MESH_ERROR


def _read_mesh_file(path: str, read_mesh: Any) -> Any:
    """read_mesh with meshio's own chatter silenced and every failure as one InputError."""
    import contextlib
    import io

    sink = io.StringIO()
    try:
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
            return read_mesh(path)
    except SystemExit:
        raise InputError(f"{path}: meshio cannot read this mesh file") from None
    except (OSError, ValueError, KeyError, IndexError, TypeError) as e:
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise InputError(f"{path}: cannot read the mesh file: {msg}") from None
    except Exception as e:  # meshio raises its own ReadError and others
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise InputError(f"{path}: cannot read the mesh file: {msg}") from None


def _report_document(name: str, result: Any) -> dict:
    return {
        "case": name,
        "mesh": result.kind,
        **result.report,
        "packing": {k: v for k, v in result.packing.items() if k != "history"},
        "timings": dict(result.timings),
    }


def _write_json(path: str, doc: dict) -> None:
    with open(path, "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")


def format_report(name: str, kind: str, r: dict, timings: list, packing: Optional[dict]) -> str:
    """The short quality table printed at the end of a run."""

    def g(key: str, fmt: str = "{:.4f}") -> str:
        v = r.get(key)
        if v is None:
            return "-"
        return fmt.format(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)

    rows = [
        ("elements", f"{g('quads', '{:d}')} quads, {g('triangles', '{:d}')} triangles, {g('nodes', '{:d}')} nodes"),
        ("valid", g("valid")),
        ("eps_t / eps_g", f"{g('eps_t')} / {g('eps_g')}"),
        ("scaled Jacobian min / mean", f"{g('scaled_jacobian_min', '{:.3f}')} / {g('scaled_jacobian_mean', '{:.3f}')}"),
        ("|angle - 90| mean / max", f"{g('angle_deviation_mean_deg', '{:.2f}')} / {g('angle_deviation_max_deg', '{:.2f}')} deg"),
        ("alignment mean / p95", f"{g('alignment_mean_deg', '{:.2f}')} / {g('alignment_p95_deg', '{:.2f}')} deg"),
        ("  away from boundary", f"{g('alignment_interior_mean_deg', '{:.2f}')} / {g('alignment_interior_p95_deg', '{:.2f}')} deg"),
        ("size ratio median [p5, p95]", f"{g('size_ratio_median', '{:.3f}')} [{g('size_ratio_p5', '{:.3f}')}, {g('size_ratio_p95', '{:.3f}')}]"),
        ("  share in [0.7, 1.4]", g("size_ratio_in_range", "{:.1%}")),
    ]
    if packing:
        conv = "converged" if packing.get("converged") else "iteration cap reached"
        rows.append(("packing", f"{packing.get('iterations')} iterations ({conv}), {packing.get('final_cells')} face cells"))
    if timings:
        rows.append(("seconds", ", ".join(f"{k} {v:.2f}" for k, v in timings)))
    if r.get("problems"):
        rows.append(("problems", "; ".join(r["problems"][:3])))
    width = max(len(k) for k, _ in rows)
    lines = [f"{name} ({kind})"] + [f"  {k:<{width}}  {v}" for k, v in rows]
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
