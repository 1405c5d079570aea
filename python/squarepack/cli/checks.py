"""The checks made before any work: every input can be read and every output written, in the
format its name asks for. Each failure is an OptionError naming the option and the file."""

from __future__ import annotations

import argparse
import os
from importlib.util import find_spec
from pathlib import Path
from typing import Optional, Sequence

from .._core import InputError
from .errors import OptionError

#: Mesh readers that need a module beyond numpy and meshio (for `check`).
MESH_READERS_NEED: dict[str, str] = {
    "exodus": "netCDF4", "med": "h5py", "cgns": "h5py", "h5m": "h5py", "hmf": "h5py",
}

#: The output options of `mesh`, as (flag, argparse dest).
MESH_OUTPUTS = (("-o", "output"), ("--report", "report"), ("--plot", "plot"), ("--stages", "stages"),
                ("--plot-quality", "plot_quality"), ("--save-packing", "save_packing"))
_PICTURE_OPTIONS = ("--plot", "--stages", "--plot-quality")

#: The picture extensions the checks accept, without importing matplotlib (2 s at start, where
#: every bad option must be refused in well under a second): what its Agg (png, raw, rgba, and
#: through Pillow, a matplotlib requirement, jpeg and tiff), PDF, SVG and PS backends write in
#: every matplotlib squarepack supports (≥ 3.5). Left out: pgf (needs LaTeX), webp (matplotlib
#: ≥ 3.6, and a Pillow codec), gif (broken from matplotlib 2.0 until 3.11), avif (3.11, and a
#: Pillow codec). tests/test_cli_options.py checks the table against matplotlib's own list.
PICTURE_EXTENSIONS = frozenset(
    {"png", "jpg", "jpeg", "tif", "tiff", "raw", "rgba", "pdf", "svg", "svgz", "ps", "eps"}
)


def outputs(args: argparse.Namespace, options: Sequence[tuple[str, str]]) -> list[tuple[str, str]]:
    """(flag, path) of every output file the options name."""
    return [(flag, path) for flag, dest in options for path in getattr(args, dest)]


def check_mesh_args(args: argparse.Namespace) -> dict[str, Optional[str]]:
    """Every check of `mesh` that needs no meshing; returns the writer format of each -o
    (and leaves ``args.element`` in Abaqus's upper case)."""
    check_mesh_options(args)
    if args.quality_measure is not None and not args.plot_quality:
        raise OptionError("--quality-measure applies to --plot-quality, which is not given")
    check_drawing_args(args)
    inputs = [("case file", args.case)] + ([("--from", args.warm_from)] if args.warm_from else [])
    named = outputs(args, MESH_OUTPUTS)
    check_files(inputs, named)
    formats = mesh_formats(args)
    for option, path in named:
        if option in _PICTURE_OPTIONS:
            check_picture(option, path)
        elif option == "--save-packing" and not path.lower().endswith(".npz"):
            raise OptionError(f"--save-packing {path}: a packing file is an .npz archive; name it *.npz")
    return formats


def check_mesh_options(args: argparse.Namespace) -> None:
    """The meshing and writing options agree with each other and with the -o names (of `mesh`
    and of each run of `batch`); leaves ``args.element`` in Abaqus's upper case."""
    if args.msh_version is not None and not any(o.lower().endswith(".msh") for o in args.output):
        raise OptionError("--msh-version applies to .msh outputs, and no -o names one")
    if args.msh_binary and not any(o.lower().endswith(".msh") for o in args.output):
        raise OptionError("--msh-binary applies to .msh outputs, and no -o names one")
    if args.serendipity and args.order != 2:
        raise OptionError("--serendipity applies to --order 2 (8-node quads), which is not given")
    extruded = _check_extrusion_args(args)
    if args.element is not None:
        from ..inp import check_element

        try:
            args.element = check_element(args.element, "--element", args.order == 2, extruded)
        except InputError as e:
            raise OptionError(str(e)) from None
        if not any(o.lower().endswith(".inp") for o in args.output):
            raise OptionError("--element applies to .inp outputs, and no -o names one")


def mesh_formats(args: argparse.Namespace, option: str = "-o") -> dict[str, Optional[str]]:
    """The writer format of each -o file (for Result.write), or OptionError naming `option`
    and the file when the mesh these options make cannot be written there."""
    quad_type = "quad" if args.order == 1 else "quad8" if args.serendipity else "quad9"
    solid = None
    if getattr(args, "extrude", None) is not None:
        from ..extrude import HEX_TYPES

        solid = HEX_TYPES[quad_type]
    return {out: _mesh_writer(option, out, args.msh_version or "4.1", quad_type, solid) for out in args.output}


def _check_extrusion_args(args: argparse.Namespace) -> bool:
    """--extrude and --layers, with the words of Result.extrude; True when extruding."""
    if args.extrude is None:
        for option, value in (("--layers", args.layers), ("--cap-names", args.cap_names)):
            if value is not None:
                raise OptionError(f"{option} applies to --extrude, which is not given")
        return False
    from ..extrude import check_cap_names, check_extrusion

    names = (args.cap_names or "bottom,top").split(",")
    try:
        args.cap_names = check_cap_names(*names, what="--cap-names") if len(names) == 2 else None
    except InputError as e:
        raise OptionError(str(e)) from None
    if args.cap_names is None:
        raise OptionError("--cap-names: give two names, BOTTOM,TOP")

    layers: object = 1
    if args.layers is not None:
        try:
            layers = int(args.layers)
        except ValueError:
            layers = args.layers
    try:
        args.extrude, args.layers = check_extrusion(args.extrude, layers, "--extrude", "--layers")
    except InputError as e:
        raise OptionError(str(e)) from None
    return True


def _mesh_writer(option: str, path: str, msh_version: str, quad_type: str, solid: Optional[str] = None) -> Optional[str]:
    """The `fmt` to pass to Result.write for `path`, or OptionError if it cannot be written
    (for a mesh of `quad_type` elements: "quad", "quad8" or "quad9"; extruded, of `solid`
    hexahedra)."""
    from ..io import check_writable

    fmt = "gmsh22" if msh_version == "2.2" and path.lower().endswith(".msh") else None
    try:
        check_writable(path, fmt, quad_type, solid)
    except InputError as e:
        raise OptionError(f"{option} {e}") from None
    return fmt


def check_mesh_reader(label: str, path: str) -> None:
    import meshio

    # As meshio.read picks a format: the longest run of trailing suffixes it knows (".vtu",
    # ".tar.gz"-like compound names), through its public extension table.
    suffixes = [x.lower() for x in Path(path).suffixes]
    kinds: list = []
    for k in range(len(suffixes)):
        kinds = list(meshio.extension_to_filetypes.get("".join(suffixes[k:]), []))
        if kinds:
            break
    if not kinds:
        ext = "".join(Path(path).suffixes)
        what = f"the extension {ext!r}" if ext else "no extension"
        raise OptionError(f"{label} {path}: meshio reads no mesh format with {what}")
    need = MESH_READERS_NEED.get(kinds[0])
    if need and find_spec(need) is None:
        raise OptionError(
            f"{label} {path}: reading {kinds[0]} files needs the {need} package, which is not "
            f"installed (pip install {need})"
        )


def check_picture(option: str, path: str) -> None:
    ext = Path(path).suffix.lower().lstrip(".")
    if ext not in PICTURE_EXTENSIONS:
        shown = f"'.{ext}'" if ext else "no extension"
        usable = ", ".join(f".{f}" for f in sorted(PICTURE_EXTENSIONS))
        raise OptionError(f"{option} {path}: cannot save a picture with {shown}; use one of {usable}")


def check_files(inputs: list[tuple[str, str]], outputs: list[tuple[str, str]]) -> None:
    """Inputs exist and can be read; outputs can be written, no two outputs are one file and
    no output is an input."""
    for label, path in inputs:
        check_input(label, path)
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


def check_input(label: str, path: str) -> None:
    """An input file exists, is a file and can be read; else OptionError naming `label`."""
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


def check_drawing_args(args: argparse.Namespace) -> None:
    """A DXF drawing is a domain without fields: its size comes from --size."""
    if args.case.lower().endswith(".dxf") and args.size is None:
        raise OptionError(f"--size is required for a drawing ({args.case} has no size field), e.g. --size 2")
    if args.regions is not None and not args.case.lower().endswith(".dxf"):
        raise OptionError(f"--regions is for a DXF drawing; {args.case} says what its regions are")

