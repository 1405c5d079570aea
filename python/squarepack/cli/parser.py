"""The command line's parser: its options, and one line per bad one, in the user's words."""

from __future__ import annotations

import argparse
import math
import re
from typing import Any, NoReturn, Optional

from .._core import InputError
from ..case import corners_override, direction_override, size_override
from .errors import EXIT_INPUT_ERROR, OptionError

#: The largest value of the core's unsigned 64-bit options (seed, counts).
U64_MAX = 2**64 - 1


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


def _override(field: str, parse: Any) -> Any:
    """The case's own reading of a --size or --direction value (as load_case's size= and
    direction=), its InputError said as the option's."""

    def option(text: str) -> Any:
        try:
            return parse(text)
        except InputError as e:
            raise argparse.ArgumentTypeError(str(e).removeprefix(f"{field}: ")) from None

    return option


def _field_overrides(p: argparse.ArgumentParser) -> None:
    """--size, --direction and --corners: try other fields (and corners) without editing the
    case file."""
    p.add_argument("--size", type=_override("size", size_override), metavar="D", action=_Once,
                   help="override the case's size: a number or an expression in x and y (\"0.01+0.05*x\")")
    p.add_argument("--direction", type=_override("direction", direction_override), metavar="DIR", action=_Once,
                   help="override the case's direction: boundary, an angle in degrees, or \"VX, VY\" "
                        "expressions (a value starting with '-' is written --direction=VALUE)")
    p.add_argument("--corners", type=_override("corners", corners_override), metavar="ANGLE|all", action=_Once,
                   help="which polygon vertices are corners: those where the boundary turns by more "
                        "than ANGLE degrees (default 30), or all of them")


def _drawing_option(p: argparse.ArgumentParser) -> None:
    """--regions layers: a DXF drawing's areas as regions named by their layers."""
    p.add_argument("--regions", choices=["layers"], action=_Once,
                   help="for a DXF drawing: every area its curves enclose is a region, named by the "
                        "layer its outline is drawn on (default: one domain, the largest loop outer, "
                        "the others holes)")


#: Options given at most once (the `_Once` action).
ONCE = {"action": _Once}


def mesh_options(p: argparse.ArgumentParser) -> None:
    """The options that say how a case is meshed and how its meshes are written, shared by
    `mesh` and `batch` (whose --table columns are these options' names)."""
    _field_overrides(p)
    _drawing_option(p)
    p.add_argument("--mesh", choices=["all-quad", "quad-dominant"], **ONCE, help="override the case's mesh kind")
    p.add_argument("--order", type=int, choices=[1, 2], default=1, **ONCE,
                   help="element order: 1 (default), or 2 for quad9 (quad8 with --serendipity) and "
                        "triangle6, mid-edge nodes on the exact curves; every -o file is then second order")
    p.add_argument("--serendipity", action="store_true",
                   help="with --order 2: 8-node quads (quad8, no centre node), which .inp needs (CPS8)")
    p.add_argument("--extrude", metavar="H", **ONCE,
                   help="extrude the mesh along z from 0 to H into hexahedra (hex8; hex27 with --order 2, "
                        "hex20 with --serendipity) and, for triangles, wedges; groups bottom, top, a side "
                        "per loop or curve; -o .msh .vtu .inp")
    p.add_argument("--layers", metavar="N", **ONCE,
                   help="with --extrude: the number of layers of hexahedra, of equal thickness (default 1)")
    p.add_argument("--cap-names", metavar="BOTTOM,TOP", **ONCE,
                   help="with --extrude: the names of the z = 0 and z = H face groups (default bottom,top)")
    p.add_argument("--msh-version", choices=["4.1", "2.2"], **ONCE,
                   help="Gmsh file version of the .msh outputs (default 4.1)")
    p.add_argument("--msh-binary", action="store_true", help="write the .msh outputs in binary (default ASCII)")
    p.add_argument("--element", metavar="TYPE", **ONCE,
                   help="Abaqus element family of the .inp outputs: CPS4 (plane stress, default), "
                        "CPE4 (plane strain), CAX4 (axisymmetric, x the radius); triangles get CPS3/CPE3/CAX3; "
                        "with --order 2 --serendipity CPS8 (default), CPE8, CAX8 (triangles CPS6/CPE6/CAX6); "
                        "with --extrude C3D8 (default), C3D8R, C3D8I, or C3D20 (default), C3D20R (wedges C3D6, C3D15)")
    p.add_argument("--seed", type=_integer(0), default=0, **ONCE, help="seed of the initial jitter (default 0)")
    p.add_argument("--merge", choices=["auto", "greedy", "matching"], default="auto", **ONCE,
                   help="triangle-pair selection: the paper's greedy queue, or greedy plus augmenting "
                        "paths (fewer triangles, worse alignment); auto (default): matching for "
                        "quad-dominant output, greedy for all-quad")
    p.add_argument("--max-iterations", type=_integer(1), **ONCE, help="cap on packing iterations")
    p.add_argument("--smoothing", type=_integer(0), default=10, metavar="N", **ONCE,
                   help="Laplacian smoothing sweeps after the split (default 10; 0 gives the paper's raw mesh)")
    p.add_argument("--max-elements", type=_positive, default=20e6, **ONCE, help="refuse cases estimated above this")


class _RowParser(_Parser):
    """The options of a row of `batch --table`: a bad value is an OptionError, not an exit."""

    def exit(self, status: int = 0, message: Optional[str] = None) -> NoReturn:
        raise OptionError((message or "").strip().removeprefix(f"{self.prog}: error: "))


def row_parser() -> argparse.ArgumentParser:
    """A parser of `mesh_options` alone, whose errors are raised (for the rows of a table)."""
    p = _RowParser(prog="squarepack batch", add_help=False)
    mesh_options(p)
    return p


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="squarepack",
        description="Quadrilateral meshes that follow a direction field, by packing square cells.",
    )
    p.add_argument("--version", action="store_true", help="print the version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    once = ONCE
    files = {"action": "append", "default": []}

    m = sub.add_parser("mesh", help="mesh a case file", description="Mesh a squarepack-case/1 file, or a DXF drawing's closed outlines (with --size). "
                       "Options that name an output file can be repeated (each file is written); "
                       "every other option is given at most once.")
    m.add_argument("case", help="the case file (JSON, format squarepack-case/1), or a DXF drawing "
                                "(part.dxf, with --size)")
    m.add_argument("-o", "--output", metavar="FILE", **files,
                   help="write the mesh; the format follows the extension (.msh .vtu .inp ...)")
    mesh_options(m)
    m.add_argument("--report", metavar="FILE", **files, help="write the quality report as JSON")
    m.add_argument("--plot", metavar="FILE", **files, help="draw the mesh (png, svg, pdf, ...)")
    m.add_argument("--stages", metavar="FILE", **files, help="draw the method's stages side by side")
    m.add_argument("--plot-quality", metavar="FILE", **files, help="colour elements by a quality measure")
    m.add_argument("--quality-measure", choices=["scaled_jacobian", "alignment", "aspect_ratio"], **once,
                   help="the measure of --plot-quality (default scaled_jacobian); aspect_ratio "
                        "on a log scale over [1, 20]")
    m.add_argument("--from", dest="warm_from", metavar="PREV.npz", **once,
                   help="warm start: begin the packing from a packing saved by --save-packing")
    m.add_argument("--save-packing", metavar="OUT.npz", **files, help="save the packing, for a later --from")
    m.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no table")

    f = sub.add_parser("fields", help="show a case's size and direction fields",
                       description="Build the fields of a case, print the element estimate, draw them.")
    f.add_argument("case")
    _field_overrides(f)
    _drawing_option(f)
    f.add_argument("--plot", metavar="FILE", **files, help="draw the direction crosses coloured by size")
    f.add_argument("--max-elements", type=_positive, default=20e6, **once)

    b = sub.add_parser("batch", help="mesh many cases, or one case over a table of options",
                       description="Mesh many case files, or one case file once per row of a --table "
                       "of options, in parallel; one mesh file per case (or row) and format in "
                       "OUTDIR, and a summary table (OUTDIR/summary.csv and summary.json). "
                       "Exit status: 0 every run made a valid mesh, 1 some failed (said in their "
                       "rows), 2 a bad command line, found before any work.")
    b.add_argument("cases", nargs="+", metavar="CASE", help="case files (JSON, or DXF drawings with --size); "
                                                           "one case with --table")
    b.add_argument("-o", "--output", metavar="OUTDIR", required=True, **once,
                   help="the folder the meshes and the summary are written to (made if missing)")
    b.add_argument("--format", nargs="+", metavar="EXT", **once,
                   help="the mesh files of each case, by extension: msh (default), vtu, inp, ...")
    b.add_argument("--jobs", type=_integer(1, 1024), default=1, **once,
                   help="cases meshed at once, each in a process of its own with cores/N threads "
                        "(default 1)")
    b.add_argument("--table", metavar="PARAMS.csv", **once,
                   help="mesh the one case once per row of this CSV, whose header names options "
                        "of this command (size, seed, mesh, smoothing, ...) and optionally 'name', "
                        "the row's output file name")
    b.add_argument("--dask", metavar="ADDRESS", **once,
                   help="run the cases on the Dask cluster whose scheduler is at ADDRESS "
                        "(tcp://host:8786; needs pip install 'squarepack[dask]') instead of local processes")
    mesh_options(b)
    b.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no table")

    c = sub.add_parser("check", help="quality report of any mesh file against a case",
                       description="Compute squarepack's quality measures for any mesh file meshio reads.")
    c.add_argument("case")
    c.add_argument("mesh_file")
    _field_overrides(c)
    _drawing_option(c)
    c.add_argument("--report", metavar="FILE", **files, help="write the report as JSON")
    return p
