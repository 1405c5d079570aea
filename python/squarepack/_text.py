"""Numbers to text fast, for the ASCII mesh writers.

``np.savetxt`` formats one row per Python call (about 2 µs a row, so seconds for 10⁶ elements);
here a whole chunk of rows is one ``%`` between a repeated row format and a flat tuple, which
CPython runs in C. Floats are written with ``%r`` (Python's repr: the shortest text that reads
back as the same double), so the files are exact and shorter than with ``%.17g``.
"""

from __future__ import annotations

from typing import IO

import numpy as np

#: Rows formatted per ``%``: large enough that the per-call cost vanishes, small enough that the
#: tuple and the text of one chunk (about 60 bytes a row) stay a few tens of MB.
CHUNK_ROWS = 200_000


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
        write_rows(fh, ids[:full].reshape(-1, per_line), sep.join(["%d"] * per_line) + "\n")
    if full < len(ids):
        rest = ids[full:]
        write_rows(fh, rest.reshape(1, -1), sep.join(["%d"] * len(rest)) + "\n")
