"""What can go wrong on the command line, and the exit status of each."""

from __future__ import annotations

#: A mesh that could not be made, an output that could not be written, an invalid mesh checked.
EXIT_MESH_ERROR = 1
#: A bad option, input file or output name, found before any work.
EXIT_INPUT_ERROR = 2
EXIT_INTERRUPTED = 130


class OptionError(Exception):
    """A bad command line, found before any work: one line on stderr, exit 2."""


class OutputError(Exception):
    """An output that passed the checks and still could not be written: one line, exit 1."""
