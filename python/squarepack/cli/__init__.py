"""The `squarepack` command: `mesh`, `fields`, `check` and `batch` subcommands.

Every option, input file and output file is checked when the command starts, before the case
is meshed: a bad one exits with status 2 and one line on stderr naming the option, and nothing
is written. A mesh that could not be made exits 1; Ctrl-C exits 130.

The parser is in :mod:`.parser`, the checks made before any work in :mod:`.checks`, the
subcommands in :mod:`.commands` (`batch` in :mod:`.batch`, its runs in :mod:`.jobs`), and the
progress bar, the stage times and the quality table in :mod:`.report`.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from typing import Optional, Sequence

from .._core import InputError, MeshError
from . import commands
from .errors import EXIT_INPUT_ERROR, EXIT_INTERRUPTED, EXIT_MESH_ERROR, OptionError, OutputError
from .parser import build_parser
from .report import format_report

__all__ = ["build_parser", "format_report", "main"]


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    if args.version:
        from .. import __version__

        print(f"squarepack {__version__}")
        return 0
    if args.command is None:
        build_parser().print_help()
        return EXIT_INPUT_ERROR
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return {
                "mesh": commands.mesh_command,
                "fields": commands.fields_command,
                "check": commands.check_command,
                "batch": _batch_command,
            }[args.command](args)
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


def _batch_command(args: argparse.Namespace) -> int:
    """`batch`, imported when asked for: the other commands do not pay for its process pool's
    modules at start-up, where Ctrl-C must find the command running."""
    from .batch import batch_command

    return batch_command(args)


def _show_warning(message: Warning | str, category: type, filename: str, lineno: int,
                  file: object = None, line: object = None) -> None:
    """A warning (the entities of a drawing left out, say) as one line, without the source
    line Python would show."""
    print(f"squarepack: warning: {message}", file=sys.stderr)
