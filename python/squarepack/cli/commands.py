"""The subcommands `mesh`, `fields` and `check`, run once the command line is parsed (and
what `batch`, in :mod:`.batch`, shares with `mesh`)."""

from __future__ import annotations

import argparse
import contextlib
import json
from io import StringIO
from typing import Any

import numpy as np

from .._core import InputError, MeshError
from ..case import load_case
from ..io import read_mesh
from ..remesh import save_packing, warm_cells
from ..result import mesh, prepare
from .checks import MESH_OUTPUTS, check_drawing_args, check_files, check_mesh_args, check_mesh_reader, check_picture, outputs
from .errors import EXIT_MESH_ERROR, OptionError, OutputError
from .report import ProgressBar, StageClock, format_region_lines, format_report


def _writing(option: str, path: str, write: Any, *args: Any) -> None:
    """Call a writer; whatever it raises (a writer's bug, a full disk) becomes one line."""
    try:
        write(*args)
    except (KeyboardInterrupt, InputError, MeshError):
        raise
    except Exception as e:
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise OutputError(f"{option} {path}: could not be written: {msg}") from None


def write_output(result: Any, path: str, fmt: Any, args: argparse.Namespace) -> None:
    """One -o file, with the options that apply to its format (checked by check_mesh_args):
    the one writer of `mesh` and `batch`, so both give the same bytes."""
    options: dict[str, Any] = {}
    if path.lower().endswith(".msh"):
        options["binary"] = args.msh_binary
    elif path.lower().endswith(".inp") and args.element is not None:
        options["element"] = args.element
    result.write(path, fmt, **options)


def extruded(result: Any, args: argparse.Namespace) -> Any:
    """What the -o files hold: the result, or its extrusion with --extrude (`mesh` and `batch`).
    A cap named as one of the case's groups is refused here, after meshing, before any file is
    written."""
    if getattr(args, "extrude", None) is None:
        return result
    bottom, top = args.cap_names
    try:
        return result.extrude(args.extrude, args.layers, bottom=bottom, top=top)
    except InputError as e:
        raise OptionError(f"--extrude: {e}") from None


def named_by_option(args: argparse.Namespace, run: Any) -> Any:
    """`run`, with the field errors found inside the domain (a size expression negative
    somewhere, say) named by --size or --direction when the field came from there."""

    def wrapped(*a: Any, **kw: Any) -> Any:
        try:
            return run(*a, **kw)
        except InputError as e:
            # The core names the case file first; a field from the command line is not in it.
            msg = str(e).removeprefix(f"{args.case}: ")
            for option, value in (("--size", args.size), ("--direction", args.direction)):
                if value is not None and msg.startswith(option[2:]):
                    raise InputError(f"{option}: {msg}") from None
            raise

    return wrapped


def load_args_case(args: argparse.Namespace) -> Any:
    """The case of ``args.case`` with the field overrides of the command line."""
    return load_case(args.case, size=args.size, direction=args.direction, regions=args.regions,
                     corners=args.corners)


def mesh_keywords(args: argparse.Namespace) -> dict[str, Any]:
    """The keywords of squarepack.mesh the command line's options say (`mesh` and `batch`)."""
    return {
        "mesh": args.mesh,
        "seed": args.seed,
        "max_elements": args.max_elements,
        "merge": args.merge,
        "max_iterations": args.max_iterations,
        "smoothing": args.smoothing,
        "order": args.order,
        "serendipity": args.serendipity,
    }


def mesh_command(args: argparse.Namespace) -> int:
    clock = StageClock()
    formats = check_mesh_args(args)
    warm = sides = angles = None
    if args.warm_from:
        try:
            warm, sides, angles = warm_cells(args.warm_from)
        except InputError as e:
            msg = str(e).removeprefix(f"{args.warm_from}: ")
            raise OptionError(f"--from {args.warm_from}: {msg}") from None
    clock.lap("checks")
    case = load_args_case(args)
    clock.lap("read case")
    bar = ProgressBar(not args.quiet)
    try:
        result = named_by_option(args, mesh)(
            case,
            **mesh_keywords(args),
            progress=bar,
            warm_start=warm,
            warm_sides=sides,
            warm_angles=angles,
        )
    except BaseException:
        bar.abandon()
        raise
    bar.close()
    clock.lap_core(result.timings)
    solid = extruded(result, args)
    for path in args.save_packing:
        _writing("--save-packing", path, save_packing, result, path)
        clock.lap(f"write {path}")
    for out in args.output:
        _writing("-o", out, write_output, solid, out, formats[out], args)
        clock.lap(f"write {out}")
    for path in args.report:
        _writing("--report", path, _write_json, path, _report_document(case.name, result, clock.laps))
        clock.lap(f"write {path}")
    if args.plot or args.stages or args.plot_quality:
        from .. import pictures

        clock.lap("import matplotlib")
        for path in args.plot:
            _writing("--plot", path, pictures.mesh_picture, result, path)
            clock.lap(f"draw {path}")
        for path in args.stages:
            _writing("--stages", path, pictures.stages_picture, result, path)
            clock.lap(f"draw {path}")
        measure = args.quality_measure or "scaled_jacobian"
        for path in args.plot_quality:
            _writing("--plot-quality", path, pictures.quality_picture, result, path, measure)
            clock.lap(f"draw {path}")
    if not args.quiet:
        # The report and the packing statistics come from the core as JSON, read on first use.
        report, packing, regions = result.report, result.packing, result.region_reports
        clock.lap("quality report")
        if args.case.lower().endswith(".dxf"):
            print(f"{case.name}: {case.description}")
        print(format_report(case.name, result.kind, report, clock.laps, packing))
        if result.region_names:
            print(format_region_lines(result.region_names, regions))
        if solid is not result:
            print(f"extruded: {solid!r}")
        for _, path in outputs(args, MESH_OUTPUTS):
            print(f"wrote {path}")
    return 0


def fields_command(args: argparse.Namespace) -> int:
    pictures_named = outputs(args, (("--plot", "plot"),))
    check_drawing_args(args)
    check_files([("case file", args.case)], pictures_named)
    for option, path in pictures_named:
        check_picture(option, path)
    case = load_args_case(args)
    prep = named_by_option(args, prepare)(case, max_elements=args.max_elements)
    lo, hi = prep.size_range
    print(f"{case.name}: area {prep.area:.6g}, size d in [{lo:.4g}, {hi:.4g}]")
    print(f"estimated elements ({prep.kind}): {prep.estimated_elements:,.0f}")
    if args.plot:
        from .. import pictures

        for path in args.plot:
            _writing("--plot", path, pictures.fields_picture, prep, path, case.name)
            print(f"wrote {path}")
    return 0


def check_command(args: argparse.Namespace) -> int:
    check_drawing_args(args)
    check_files([("case file", args.case), ("mesh file", args.mesh_file)],
                outputs(args, (("--report", "report"),)))
    check_mesh_reader("mesh file", args.mesh_file)
    case = load_args_case(args)
    prep = named_by_option(args, prepare)(case)
    points, quads, triangles = _read_mesh_file(args.mesh_file)
    report = json.loads(
        prep.quality(
            np.ascontiguousarray(points[:, :2], dtype=float),
            np.ascontiguousarray(np.asarray(quads, dtype=np.int64).reshape(-1, 4)),
            np.ascontiguousarray(np.asarray(triangles, dtype=np.int64).reshape(-1, 3)),
        )
    )
    for path in args.report:
        _writing("--report", path, _write_json, path, {"case": case.name, "mesh_file": args.mesh_file, **report})
    print(format_report(case.name, "mesh file", report, [], None))
    # An invalid mesh is a finding, not a crash: exit 1 so scripts notice it.
    return 0 if report.get("valid") else EXIT_MESH_ERROR


def _read_mesh_file(path: str) -> Any:
    """read_mesh with meshio's own chatter silenced and every failure as one InputError."""
    sink = StringIO()
    try:
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
            return read_mesh(path)
    except SystemExit:
        raise InputError(f"{path}: meshio cannot read this mesh file") from None
    except Exception as e:  # meshio raises its own ReadError and others
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise InputError(f"{path}: cannot read the mesh file: {msg}") from None


def _report_document(name: str, result: Any, laps: list) -> dict:
    """The --report JSON: the quality report, the packing, the core's stage times, and the
    command's stages up to this file (a list of [stage, seconds])."""
    return {
        "case": name,
        "mesh": result.kind,
        **result.report,
        "packing": {k: v for k, v in result.packing.items() if k != "history"},
        "timings": dict(result.timings),
        "command_seconds": [[k, v] for k, v in laps],
        **({"regions": dict(zip(result.region_names, result.region_reports, strict=True))} if result.region_names else {}),
    }


def _write_json(path: str, doc: dict) -> None:
    with open(path, "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
