"""The `squarepack` command: `mesh`, `fields` and `check` subcommands.

Every option, input file and output file is checked when the command starts, before the case
is meshed: a bad one exits with status 2 and one line on stderr naming the option, and nothing
is written. A mesh that could not be made exits 1; Ctrl-C exits 130.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import time
from importlib.util import find_spec
from pathlib import Path
from typing import Any, NoReturn, Optional, Sequence

import numpy as np

from ._core import InputError, MeshError

EXIT_MESH_ERROR = 1
EXIT_INPUT_ERROR = 2
EXIT_INTERRUPTED = 130

#: The largest value of the core's unsigned 64-bit options (seed, counts).
U64_MAX = 2**64 - 1


class OptionError(Exception):
    """A bad command line, found before any work: one line on stderr, exit 2."""


class OutputError(Exception):
    """An output that passed the checks and still could not be written: one line, exit 1."""


def _writing(option: str, path: str, write: Any, *args: Any) -> None:
    """Call a writer; whatever it raises (a writer's bug, a full disk) becomes one line."""
    try:
        write(*args)
    except (KeyboardInterrupt, InputError, MeshError):
        raise
    except Exception as e:
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise OutputError(f"{option} {path}: could not be written: {msg}") from None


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
        """The run finished: say how long it took."""
        if self.enabled:
            sys.stderr.write(f"\r\033[Kdone in {time.perf_counter() - self.start:.2f} s\n")
            sys.stderr.flush()

    def abandon(self) -> None:
        """The run did not finish: erase the bar, so only the reason is left on the screen."""
        if self.enabled:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


# ---------------------------------------------------------------------------------------------
# The parser: one line per bad option, in the user's words.


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        if message.startswith("the following arguments are required"):
            super().error(message)  # usage, then the message: what to type is the help here
        m = re.match(r"argument ([^:]+): (.*)", message, re.S)
        if m:
            flags = m.group(1).split("/")
            name = max(flags, key=len)
            sep = " " if m.group(2).startswith(("must ", "is ")) else ": "
            message = f"{name}{sep}{m.group(2)}"
            if m.group(2).startswith("expected one argument"):
                message += f" (a value that starts with '-' is written {name}=VALUE)"
        self.exit(EXIT_INPUT_ERROR, f"{self.prog}: error: {message}\n")


class _Once(argparse.Action):
    """An option that takes one value: giving it twice is an error, not "the last one wins"."""

    def __call__(self, parser: argparse.ArgumentParser, ns: argparse.Namespace, value: Any,
                 option_string: Optional[str] = None) -> None:
        seen = ns.__dict__.setdefault("_given", {})
        if self.dest in seen:
            raise argparse.ArgumentError(
                self, f"is given twice ({seen[self.dest]} and {value}); give it once"
            )
        seen[self.dest] = value
        setattr(ns, self.dest, value)


def _integer(low: int, high: int = U64_MAX) -> Any:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a whole number ≥ {low}, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be ≥ {low}, got {value}")
        if value > high:
            raise argparse.ArgumentTypeError(f"must be ≤ {high}, got {value}")
        return value

    return parse


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def _probe_case(field: str, spec: Any) -> None:
    """Compile a size or direction spec on a unit square, so a typo is named by its option."""
    from . import _core

    doc = {
        "format": "squarepack-case/1",
        "name": "probe",
        "domain": {"outer": {"polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]}, "holes": []},
        "size": spec if field == "size" else 1.0,
        "direction": spec if field == "direction" else "boundary",
    }
    try:
        _core.CoreCase.from_json(json.dumps(doc), "probe")
    except InputError as e:
        msg = re.sub(rf"^probe: {field}[^:]*: ", "", str(e))
        raise argparse.ArgumentTypeError(f"is not a valid {field}: {msg}") from None


def _size_option(text: str) -> Any:
    """`--size 0.02` or `--size "0.01 + 0.05*x"`: as the case's "size" number or {"expr": ...}."""
    try:
        value = float(text)
    except ValueError:
        spec: Any = {"expr": text}
    else:
        if not (value > 0 and math.isfinite(value)):
            raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
        spec = value
    _probe_case("size", spec)
    return spec


def _split_top_level(text: str) -> list[str]:
    """Split at the commas outside parentheses: "atan2(y, x), 1" is two expressions."""
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    return [*parts, text[start:]]


def _direction_option(text: str) -> Any:
    """`--direction boundary`, `--direction 30` (degrees) or `--direction "VX, VY"` (a vector
    field of two expressions in x and y), as the case's "direction"."""
    if text.strip() == "boundary":
        return "boundary"
    try:
        degrees = float(text)
    except ValueError:
        parts = [p.strip() for p in _split_top_level(text)]
        if len(parts) != 2 or not all(parts):
            raise argparse.ArgumentTypeError(
                f"must be 'boundary', an angle in degrees or a vector 'VX, VY' of two "
                f"expressions in x and y, got {text!r}"
            ) from None
        spec: Any = {"vector_expr": parts}
    else:
        if not math.isfinite(degrees):
            raise argparse.ArgumentTypeError(f"must be a finite angle in degrees, got {text}")
        spec = {"angle": degrees}
    _probe_case("direction", spec)
    return spec


def _field_overrides(p: argparse.ArgumentParser) -> None:
    """--size and --direction: try other fields without editing the case file."""
    p.add_argument("--size", type=_size_option, metavar="D", action=_Once,
                   help="override the case's size: a number or an expression in x and y (\"0.01+0.05*x\")")
    p.add_argument("--direction", type=_direction_option, metavar="DIR", action=_Once,
                   help="override the case's direction: boundary, an angle in degrees, or \"VX, VY\" "
                        "expressions (a value starting with '-' is written --direction=VALUE)")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="squarepack",
        description="Quadrilateral meshes that follow a direction field, by packing square cells.",
    )
    p.add_argument("--version", action="store_true", help="print the version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    once = {"action": _Once}
    files = {"action": "append", "default": []}

    m = sub.add_parser("mesh", help="mesh a case file", description="Mesh a squarepack-case/1 file. "
                       "Options that name an output file can be repeated (each file is written); "
                       "every other option is given at most once.")
    m.add_argument("case", help="the case file (JSON, format squarepack-case/1)")
    m.add_argument("-o", "--output", metavar="FILE", **files,
                   help="write the mesh; the format follows the extension (.msh .vtu .inp ...)")
    _field_overrides(m)
    m.add_argument("--mesh", choices=["all-quad", "quad-dominant"], **once, help="override the case's mesh kind")
    m.add_argument("--msh-version", choices=["4.1", "2.2"], **once,
                   help="Gmsh file version of the .msh outputs (default 4.1)")
    m.add_argument("--seed", type=_integer(0), default=0, **once, help="seed of the initial jitter (default 0)")
    m.add_argument("--merge", choices=["auto", "greedy", "matching"], default="auto", **once,
                   help="triangle-pair selection: the paper's greedy queue, or greedy plus augmenting "
                        "paths (fewer triangles, worse alignment); auto (default): matching for "
                        "quad-dominant output, greedy for all-quad")
    m.add_argument("--max-iterations", type=_integer(1), **once, help="cap on packing iterations")
    m.add_argument("--smoothing", type=_integer(0), default=10, metavar="N", **once,
                   help="Laplacian smoothing sweeps after the split (default 10; 0 gives the paper's raw mesh)")
    m.add_argument("--max-elements", type=_positive, default=20e6, **once, help="refuse cases estimated above this")
    m.add_argument("--report", metavar="FILE", **files, help="write the quality report as JSON")
    m.add_argument("--plot", metavar="FILE", **files, help="draw the mesh (png, svg, pdf, ...)")
    m.add_argument("--stages", metavar="FILE", **files, help="draw the method's stages side by side")
    m.add_argument("--plot-quality", metavar="FILE", **files, help="colour elements by a quality measure")
    m.add_argument("--quality-measure", choices=["scaled_jacobian", "alignment"], **once,
                   help="the measure of --plot-quality (default scaled_jacobian)")
    m.add_argument("--from", dest="warm_from", metavar="PREV.npz", **once,
                   help="warm start: begin the packing from a packing saved by --save-packing")
    m.add_argument("--save-packing", metavar="OUT.npz", **files, help="save the packing, for a later --from")
    m.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no table")

    f = sub.add_parser("fields", help="show a case's size and direction fields",
                       description="Build the fields of a case, print the element estimate, draw them.")
    f.add_argument("case")
    _field_overrides(f)
    f.add_argument("--plot", metavar="FILE", **files, help="draw the direction crosses coloured by size")
    f.add_argument("--max-elements", type=_positive, default=20e6, **once)

    c = sub.add_parser("check", help="quality report of any mesh file against a case",
                       description="Compute squarepack's quality measures for any mesh file meshio reads.")
    c.add_argument("case")
    c.add_argument("mesh_file")
    _field_overrides(c)
    c.add_argument("--report", metavar="FILE", **files, help="write the report as JSON")
    return p


# ---------------------------------------------------------------------------------------------
# Files: what can be read and written, checked before any work.

#: Mesh writers that give a squarepack mesh (quads, maybe triangles, and one line block per
#: boundary loop) back whole, each with the module it needs beyond numpy and meshio. Checked
#: with meshio 5.3.5 by writing plate_hole in both kinds and reading it back (avsucd and svg,
#: which meshio does not read back, by their element counts). ".msh" is "msh41" or, with
#: --msh-version 2.2, "gmsh22"; ".inp" is "inp" (both written by squarepack.io).
MESH_WRITERS: dict[str, Optional[str]] = {
    "msh41": None, "gmsh22": None, "inp": None, "vtu": None, "vtk": None, "xdmf": "h5py",
    "exodus": "netCDF4", "medit": None, "nastran": None, "netgen": None, "mdpa": None,
    "permas": None, "ply": None, "avsucd": None, "svg": None,
}

#: Writers meshio has that would write a squarepack mesh empty, wrong or not at all.
MESH_WRITERS_REFUSED: dict[str, str] = {
    "stl": "STL holds only triangles, so the quads would be left out",
    "off": "meshio's OFF writer keeps only the triangles, so the quads would be left out",
    "wkt": "meshio's WKT writer keeps only triangles, so the file would be empty",
    "obj": "meshio's Wavefront OBJ writer refuses the boundary line cells",
    "dolfin-xml": "DOLFIN XML holds only triangles and tetrahedra (FEniCS reads .xdmf)",
    "tetgen": "TetGen .node/.ele files hold tetrahedra",
    "tecplot": "meshio's Tecplot writer fails on a squarepack mesh",
    "su2": "meshio's SU2 writer fails on a squarepack mesh",
    "ugrid": "meshio's UGRID writer fails on a squarepack mesh",
    "flac3d": "meshio's FLAC3D writer fails on a squarepack mesh",
    "med": "meshio's MED writer takes one block per cell type, and each boundary loop is its own line block",
    "cgns": "meshio cannot read back the CGNS file it writes for this mesh",
    "h5m": "meshio's H5M writer fails on a squarepack mesh",
    "hmf": "meshio's HMF writer writes cell data that do not match the cells",
}

#: Mesh readers that need a module beyond numpy and meshio (for `check`).
MESH_READERS_NEED: dict[str, str] = {
    "exodus": "netCDF4", "med": "h5py", "cgns": "h5py", "h5m": "h5py", "hmf": "h5py",
}


def _pip_hint(module: str) -> str:
    return f"the {module} package, which is not installed (pip install {module})"


def _writable_extensions() -> str:
    from meshio._helpers import extension_to_filetypes

    exts = {".msh", ".inp"}
    exts |= {
        e for e, kinds in extension_to_filetypes.items()
        if kinds[0] in MESH_WRITERS and (MESH_WRITERS[kinds[0]] is None or find_spec(MESH_WRITERS[kinds[0]]))
    }
    return " ".join(sorted(exts))


def _mesh_writer(option: str, path: str, msh_version: str) -> Optional[str]:
    """The `fmt` to pass to Result.write for `path`, or OptionError if it cannot be written."""
    from .io import _format_for

    if path.lower().endswith(".msh"):
        return "gmsh22" if msh_version == "2.2" else None
    try:
        writer = _format_for(Path(path), None)
    except ValueError:
        ext = "".join(Path(path).suffixes)
        what = f"no mesh format has the extension {ext!r}" if ext else "the format is named by the extension"
        raise OptionError(f"{option} {path}: {what}; use one of {_writable_extensions()}") from None
    if writer in MESH_WRITERS_REFUSED:
        raise OptionError(
            f"{option} {path}: cannot write {writer} files: {MESH_WRITERS_REFUSED[writer]}; "
            f"use one of {_writable_extensions()}"
        )
    if writer not in MESH_WRITERS:
        raise OptionError(f"{option} {path}: squarepack does not write {writer} files; use one of {_writable_extensions()}")
    need = MESH_WRITERS[writer]
    if need and find_spec(need) is None:
        raise OptionError(f"{option} {path}: writing {writer} files needs {_pip_hint(need)}")
    return None


def _check_mesh_reader(label: str, path: str) -> None:
    from meshio._helpers import _filetypes_from_path, reader_map

    try:
        kinds = [k for k in _filetypes_from_path(Path(path)) if k in reader_map]
    except Exception:  # meshio's ReadError for an unknown extension
        kinds = []
    if not kinds:
        ext = "".join(Path(path).suffixes)
        what = f"the extension {ext!r}" if ext else "no extension"
        raise OptionError(f"{label} {path}: meshio reads no mesh format with {what}")
    need = MESH_READERS_NEED.get(kinds[0])
    if need and find_spec(need) is None:
        raise OptionError(f"{label} {path}: reading {kinds[0]} files needs {_pip_hint(need)}")


def _check_picture(option: str, path: str) -> None:
    from .plot import picture_format

    try:
        picture_format(path)
    except ValueError as e:
        raise OptionError(f"{option} {path}: {e}") from None


def _check_input(label: str, path: str) -> None:
    if not os.path.exists(path):
        raise OptionError(f"{label} {path}: no such file")
    if os.path.isdir(path):
        raise OptionError(f"{label} {path}: is a directory, not a file")
    try:
        with open(path, "rb"):
            pass
    except OSError as e:
        raise OptionError(f"{label} {path}: cannot be read ({e.strerror or e})") from None


def _check_output(option: str, path: str) -> None:
    if os.path.isdir(path):
        raise OptionError(f"{option} {path}: is a directory; name a file")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise OptionError(f"{option} {path}: the directory {os.path.dirname(path) or '.'} does not exist")
    if not os.access(folder, os.W_OK) or (os.path.exists(path) and not os.access(path, os.W_OK)):
        raise OptionError(f"{option} {path}: cannot be written (permission denied)")


def _check_files(inputs: list[tuple[str, str]], outputs: list[tuple[str, str]]) -> None:
    """Inputs exist and can be read; outputs can be written, no two outputs are one file and
    no output is an input."""
    for label, path in inputs:
        _check_input(label, path)
    inputs_at = {os.path.realpath(p): label for label, p in inputs}
    written_by: dict[str, str] = {}
    for option, path in outputs:
        _check_output(option, path)
        key = os.path.realpath(path)
        if key in inputs_at:
            raise OptionError(f"{option} {path}: is the {inputs_at[key]}; name another file")
        if key in written_by:
            other = written_by[key]
            said = "is named twice" if other == option else f"is also written by {other}"
            raise OptionError(f"{option} {path}: {said}; name each output file once")
        written_by[key] = option


def _outputs(args: argparse.Namespace, options: Sequence[tuple[str, str]]) -> list[tuple[str, str]]:
    return [(flag, path) for flag, dest in options for path in getattr(args, dest)]


# ---------------------------------------------------------------------------------------------
# The subcommands.


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    if args.version:
        from . import __version__

        print(f"squarepack {__version__}")
        return 0
    if args.command is None:
        build_parser().print_help()
        return EXIT_INPUT_ERROR
    try:
        return {"mesh": _mesh, "fields": _fields, "check": _check}[args.command](args)
    except OptionError as e:
        print(f"squarepack {args.command}: error: {e}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except OutputError as e:
        print(f"squarepack: error: {e}", file=sys.stderr)
        return EXIT_MESH_ERROR
    except InputError as e:
        print(f"squarepack: error: {e}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except MeshError as e:
        print(f"squarepack: mesh error: {e}", file=sys.stderr)
        return EXIT_MESH_ERROR
    except KeyboardInterrupt:
        print("squarepack: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as e:
        print(f"squarepack: error: {e}", file=sys.stderr)
        return EXIT_INPUT_ERROR


_MESH_OUTPUTS = (("-o", "output"), ("--report", "report"), ("--plot", "plot"), ("--stages", "stages"),
                 ("--plot-quality", "plot_quality"), ("--save-packing", "save_packing"))
_PICTURE_OPTIONS = ("--plot", "--stages", "--plot-quality")


def _check_mesh_args(args: argparse.Namespace) -> dict[str, Optional[str]]:
    """Every check of `mesh` that needs no meshing; returns the writer format of each -o."""
    if args.msh_version is not None and not any(o.lower().endswith(".msh") for o in args.output):
        raise OptionError("--msh-version applies to .msh outputs, and no -o names one")
    if args.quality_measure is not None and not args.plot_quality:
        raise OptionError("--quality-measure applies to --plot-quality, which is not given")
    inputs = [("case file", args.case)] + ([("--from", args.warm_from)] if args.warm_from else [])
    outputs = _outputs(args, _MESH_OUTPUTS)
    _check_files(inputs, outputs)
    formats = {out: _mesh_writer("-o", out, args.msh_version or "4.1") for out in args.output}
    for option, path in outputs:
        if option in _PICTURE_OPTIONS:
            _check_picture(option, path)
        elif option == "--save-packing" and not path.lower().endswith(".npz"):
            raise OptionError(f"--save-packing {path}: a packing file is an .npz archive; name it *.npz")
    return formats


def _load_case(path: str, size: Any = None, direction: Any = None) -> Any:
    """The case file, with its size and direction replaced by the command line's when given."""
    from . import load_case

    if size is None and direction is None:
        return load_case(path)
    from . import _core
    from .case import Case, _resolve_file_fields

    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, UnicodeDecodeError, ValueError):
        return load_case(path)  # which names what is wrong with the file
    if not isinstance(doc, dict):
        return load_case(path)
    if size is not None:
        doc["size"] = size
    if direction is not None:
        doc["direction"] = direction
    core = _core.CoreCase.from_json(json.dumps(doc), path)
    return Case._from_core(_resolve_file_fields(core, path))


def _named_by_option(args: argparse.Namespace, run: Any) -> Any:
    """`run`, with the field errors found inside the domain (a size expression negative
    somewhere, say) named by --size or --direction when the field came from there."""

    def wrapped(*a: Any, **kw: Any) -> Any:
        try:
            return run(*a, **kw)
        except InputError as e:
            for option, value in (("--size", args.size), ("--direction", args.direction)):
                if value is not None and str(e).startswith(option[2:]):
                    raise InputError(f"{option}: {e}") from None
            raise

    return wrapped


def _mesh(args: argparse.Namespace) -> int:
    formats = _check_mesh_args(args)
    from . import mesh

    warm = sides = angles = None
    if args.warm_from:
        from .remesh import warm_cells

        try:
            warm, sides, angles = warm_cells(args.warm_from)
        except InputError as e:
            msg = str(e).removeprefix(f"{args.warm_from}: ")
            raise OptionError(f"--from {args.warm_from}: {msg}") from None
    case = _load_case(args.case, args.size, args.direction)
    bar = ProgressBar(not args.quiet)
    try:
        result = _named_by_option(args, mesh)(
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
    except BaseException:
        bar.abandon()
        raise
    bar.close()
    for path in args.save_packing:
        from .remesh import save_packing

        _writing("--save-packing", path, save_packing, result, path)
    for out in args.output:
        _writing("-o", out, result.write, out, formats[out])
    for path in args.report:
        _writing("--report", path, _write_json, path, _report_document(case.name, result))
    if args.plot or args.stages or args.plot_quality:
        from . import pictures

        for path in args.plot:
            _writing("--plot", path, pictures.mesh_picture, result, path)
        for path in args.stages:
            _writing("--stages", path, pictures.stages_picture, result, path)
        measure = args.quality_measure or "scaled_jacobian"
        for path in args.plot_quality:
            _writing("--plot-quality", path, pictures.quality_picture, result, path, measure)
    if not args.quiet:
        print(format_report(case.name, result.kind, result.report, result.timings, result.packing))
        for _, path in _outputs(args, _MESH_OUTPUTS):
            print(f"wrote {path}")
    return 0


def _fields(args: argparse.Namespace) -> int:
    outputs = _outputs(args, (("--plot", "plot"),))
    _check_files([("case file", args.case)], outputs)
    for option, path in outputs:
        _check_picture(option, path)
    from . import prepare

    case = _load_case(args.case, args.size, args.direction)
    prep = _named_by_option(args, prepare)(case, max_elements=args.max_elements)
    lo, hi = prep.size_range
    print(f"{case.name}: area {prep.area:.6g}, size d in [{lo:.4g}, {hi:.4g}]")
    print(f"estimated elements ({prep.kind}): {prep.estimated_elements:,.0f}")
    if args.plot:
        from . import pictures

        for path in args.plot:
            _writing("--plot", path, pictures.fields_picture, prep, path, case.name)
            print(f"wrote {path}")
    return 0


def _check(args: argparse.Namespace) -> int:
    _check_files([("case file", args.case), ("mesh file", args.mesh_file)],
                 _outputs(args, (("--report", "report"),)))
    _check_mesh_reader("mesh file", args.mesh_file)
    from . import prepare
    from .io import read_mesh

    case = _load_case(args.case, args.size, args.direction)
    prep = _named_by_option(args, prepare)(case)
    points, quads, triangles = _read_mesh_file(args.mesh_file, read_mesh)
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


def packing_story(packing: dict) -> str:
    """How the packing stopped, from its statistics: the dynamics end converged, stagnated, or
    at the iteration cap, and nothing else."""
    if packing.get("converged"):
        return "converged"
    if packing.get("stagnated"):
        return "stagnated: the cell movement stopped falling"
    return "iteration cap reached"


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
        rows.append(("packing", f"{packing.get('iterations')} iterations ({packing_story(packing)}), "
                                f"{packing.get('final_cells')} face cells"))
    if timings:
        rows.append(("seconds", ", ".join(f"{k} {v:.2f}" for k, v in timings)))
    if r.get("problems"):
        rows.append(("problems", "; ".join(r["problems"][:3])))
    width = max(len(k) for k, _ in rows)
    lines = [f"{name} ({kind})"] + [f"  {k:<{width}}  {v}" for k, v in rows]
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
