"""Numbers to text fast, for the ASCII mesh writers.

Python formats one number in 0.3 µs (an integer) to 1.5 µs (a float's shortest repr), and
``np.savetxt`` adds a Python call per row, so a 10⁶-element file took seconds.
:func:`write_table` has the binding format whole chunks of rows (``_core.format_rows``: itoa
and zmij, some nanoseconds a number); floats are the shortest text that reads back as the same
double (as Python's repr), so the files are exact. :func:`write_rows` (one ``%`` per chunk) is
for the few small tables with words in their rows.
"""

from __future__ import annotations

from typing import IO, Optional

import numpy as np

from . import _core

#: Rows formatted per call: large enough that the per-call cost vanishes, small enough that one
#: chunk's text (about 60 bytes a row) stays a few tens of MB.
CHUNK_ROWS = 200_000

_NO_INTS = np.zeros((0, 0), dtype=np.int64)


def write_table(fh: IO[str], ints: Optional[np.ndarray], floats: Optional[np.ndarray] = None, sep: str = " ") -> None:
    """Write each row as its integer columns then its float columns, separated by ``sep``, one
    row a line. ``ints`` and ``floats`` are 2D (or 1D: one column) with as many rows, or None."""
    ints = _NO_INTS if ints is None else np.asarray(ints, dtype=np.int64)
    ints = ints.reshape(-1, 1) if ints.ndim == 1 else ints
    rows = len(ints) if floats is None else len(floats)
    floats = np.zeros((rows, 0)) if floats is None else np.asarray(floats, dtype=np.float64)
    floats = floats.reshape(-1, 1) if floats.ndim == 1 else floats
    if ints.size and len(ints) != rows:
        raise ValueError(f"write_table: {len(ints)} integer rows but {rows} float rows")
    if ints.size == 0:
        ints = np.zeros((rows, 0), dtype=np.int64)
    for k in range(0, rows, CHUNK_ROWS):
        text = _core.format_rows(
            np.ascontiguousarray(ints[k : k + CHUNK_ROWS]), np.ascontiguousarray(floats[k : k + CHUNK_ROWS]), sep
        )
        fh.write(text.decode("ascii"))


def write_rows(fh: IO[str], rows: np.ndarray, row_format: str) -> None:
    """Write each row of the 2D array ``rows`` as ``row_format % tuple(row)`` (the format
    ends with its own newline)."""
    rows = np.asarray(rows)
    if rows.ndim == 1:
        rows = rows.reshape(-1, 1)
    for k in range(0, len(rows), CHUNK_ROWS):
        part = rows[k : k + CHUNK_ROWS]
        fh.write((row_format * len(part)) % tuple(part.ravel().tolist()))


def write_id_lines(fh: IO[str], ids: np.ndarray, per_line: int, sep: str = ", ") -> None:
    """Integers ``per_line`` to a line (the last line shorter), separated by ``sep``."""
    ids = np.asarray(ids, dtype=np.int64).reshape(-1)
    full = len(ids) // per_line * per_line
    if full:
        write_table(fh, ids[:full].reshape(-1, per_line), sep=sep)
    if full < len(ids):
        write_table(fh, ids[full:].reshape(1, -1), sep=sep)
