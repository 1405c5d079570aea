"""`squarepack batch`: many cases, or one case over a table of options, meshed in parallel.

Everything that can be checked without meshing is checked first, for every run (each case
file readable, each option value, each output writable, no two runs writing one file, the
table's columns, dask installed and its scheduler reachable): a bad one is one line and exit
2, and nothing is written. Then each run is a :class:`.jobs.Job`; a run that fails is said in
its row of the summary and the others go on. Exit 0 when every run made a valid mesh, 1 when
some did not.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import re
from pathlib import Path
from typing import Any, Optional

from .checks import check_drawing_args, check_input, check_mesh_options, mesh_formats
from .errors import EXIT_MESH_ERROR, OptionError
from .jobs import COLUMNS, Job, connect_dask, run_dask, run_here, run_pool
from .parser import row_parser
from .report import ProgressBar, StageClock

#: The summary files in OUTDIR.
SUMMARY_CSV = "summary.csv"
SUMMARY_JSON = "summary.json"
#: What a run's name (its output files' stem) may hold: one file name on every system.
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")


def batch_command(args: argparse.Namespace) -> int:
    clock = StageClock()
    given = getattr(args, "_given", {})
    if args.dask is not None and "jobs" in given:
        raise OptionError("--jobs is for local processes; on a Dask cluster (--dask) every worker runs jobs")
    if args.table is not None and len(args.cases) != 1:
        raise OptionError(f"--table runs one case over its rows; {len(args.cases)} case files are given")
    outdir = _check_outdir(args.output)
    exts = _formats(args.format or ["msh"])
    runs = _table_runs(args) if args.table is not None else [(Path(c).stem, c, {}, {}) for c in args.cases]
    _check_names(runs, outdir, f"--table {args.table}: " if args.table is not None else "")
    jobs = [_job(args, outdir, exts, *run) for run in runs]
    clock.lap("checks")
    client = None
    if args.dask is not None:
        client = connect_dask(args.dask)  # importing distributed is most of it: seconds
        clock.lap("connect to Dask")
    try:
        os.makedirs(outdir, exist_ok=True)
        rows = _run(args, jobs, client)
    finally:
        if client is not None:
            client.close()
    clock.lap("meshing")
    _write_summary(outdir, rows)
    clock.lap("summary")
    if not args.quiet:
        print(format_summary(rows))
        failed = sum(1 for r in rows if not _ok(r))
        busy = sum(r["seconds"] or 0.0 for r in rows)
        print(f"{len(rows)} runs, {failed} failed; {busy:.2f} s of meshing in {clock.total:.2f} s "
              f"({', '.join(f'{k} {v:.2f}' for k, v in clock.laps)})")
        print(f"wrote {os.path.join(outdir, SUMMARY_CSV)} and {SUMMARY_JSON}")
    return 0 if all(_ok(r) for r in rows) else EXIT_MESH_ERROR


def _ok(row: dict) -> bool:
    return row.get("error") is None and bool(row.get("valid"))


def _run(args: argparse.Namespace, jobs: list[Job], client: Any) -> list[dict]:
    rows: list[Optional[dict]] = [None] * len(jobs)
    bar = ProgressBar(not args.quiet)
    finished = 0

    def done(i: int, row: dict) -> None:
        nonlocal finished
        rows[i] = row
        finished += 1
        bar.count("cases", finished, len(jobs), f"{row['name']}: {'ok' if _ok(row) else 'failed'}")

    bar.count("cases", 0, len(jobs))
    try:
        if client is not None:
            run_dask(client, jobs, done)
        elif args.jobs == 1 or len(jobs) == 1:
            run_here(jobs, done)
        else:
            run_pool(jobs, min(args.jobs, len(jobs)), done)
    except BaseException:
        bar.abandon()
        raise
    bar.close()
    return [r for r in rows if r is not None]


def _check_outdir(path: str) -> str:
    """OUTDIR is a writable folder, or can be made in one."""
    if os.path.exists(path):
        if not os.path.isdir(path):
            raise OptionError(f"-o {path}: is a file; name the folder the meshes go to")
        if not os.access(path, os.W_OK | os.X_OK):
            raise OptionError(f"-o {path}: cannot be written (permission denied)")
        return path
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise OptionError(f"-o {path}: the directory {os.path.dirname(path) or '.'} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OptionError(f"-o {path}: cannot be made in {parent} (permission denied)")
    return path


def _formats(formats: list[str]) -> list[str]:
    exts = [f.strip().lstrip(".").lower() for f in formats]
    for f, ext in zip(formats, exts):
        if not ext or not _NAME.fullmatch(ext):
            raise OptionError(f"--format {f!r}: give a mesh file extension (msh, vtu, inp, ...)")
    if len(set(exts)) != len(exts):
        raise OptionError(f"--format {' '.join(formats)}: names a format twice; name each once")
    return exts


def _job(args: argparse.Namespace, outdir: str, exts: list[str], name: str, case: str,
         values: dict[str, Any], options: dict[str, str]) -> Job:
    """One run's Job, with the checks `mesh` makes of its options and files."""
    ns = argparse.Namespace(**vars(args))
    for dest, value in values.items():
        setattr(ns, dest, value)
    if args.dask is not None:
        # A Dask worker's working folder is its own: it is given the files by their full paths.
        case, outdir = os.path.abspath(case), os.path.abspath(outdir)
    ns.case = case
    ns.output = [os.path.join(outdir, f"{name}.{ext}") for ext in exts]
    where = f"--table {args.table} row {name}: " if args.table is not None else ""
    try:
        check_mesh_options(ns)
        check_drawing_args(ns)
        check_input("case file", case)
        formats = mesh_formats(ns, "--format")
    except OptionError as e:
        raise OptionError(where + str(e).replace("no -o names one", "no --format names one")) from None
    return Job(name=name, args=ns, outputs=[(out, formats[out]) for out in ns.output], options=options)


def _check_names(runs: list[tuple[str, str, dict, dict]], outdir: str, where: str) -> None:
    """Each run's name is a file name of its own (the stem of its output files)."""
    seen: dict[str, str] = {}
    for k, (name, case, _, _) in enumerate(runs, start=1):
        said = f"row {k}" if where else case
        if not _NAME.fullmatch(name):
            raise OptionError(f"{where}{said}: the run name {name!r} is not a file name "
                              "(letters, digits, '.', '_', '-' only); rename it")
        if name in seen:
            raise OptionError(f"{where}{seen[name]} and {said} would both write {os.path.join(outdir, name)}.*; "
                              "give each run its own name")
        seen[name] = said


# ---------------------------------------------------------------------------------------------
# --table


def table_columns() -> dict[str, argparse.Action]:
    """The columns a --table may have: each option of `mesh_options` by its name (size,
    max_iterations or max-iterations, ...), to the parser's action for it."""
    columns: dict[str, argparse.Action] = {}
    for action in row_parser()._actions:
        for flag in action.option_strings:
            if flag.startswith("--"):
                columns[flag[2:]] = action
                columns[flag[2:].replace("-", "_")] = action
    return columns


#: A table's cell of an on/off option (--serendipity, --msh-binary).
_TRUE, _FALSE = {"true", "yes", "1", "on"}, {"false", "no", "0", "off"}


def _table_runs(args: argparse.Namespace) -> list[tuple[str, str, dict, dict]]:
    """(name, case, option values, the row's cells) of each row of --table."""
    path = args.table
    check_input("--table", path)
    case = args.cases[0]
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            table = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise OptionError(f"--table {path}: cannot be read as CSV ({e})") from None
    table = [r for r in table if any(c.strip() for c in r)]
    if len(table) < 2:
        raise OptionError(f"--table {path}: needs a header of option names and at least one row")
    header = [h.strip() for h in table[0]]
    known = table_columns()
    given = getattr(args, "_given", {})
    for h in header:
        if h == "name":
            continue
        if h not in known:
            raise OptionError(f"--table {path}: unknown column {h!r}; columns are 'name' and options "
                              f"of `squarepack batch`: {', '.join(sorted(k for k in known if '-' not in k))}")
        dest = known[h].dest
        if dest in given or (known[h].nargs == 0 and getattr(args, dest)):
            raise OptionError(f"--table {path}: column {h!r} is also given on the command line; give it once")
    if len(set(header)) != len(header) or len({known[h].dest for h in header if h != "name"}) != len(
            [h for h in header if h != "name"]):
        raise OptionError(f"--table {path}: a column is named twice; name each once")
    width = len(str(len(table) - 1))
    runs = []
    for k, cells in enumerate(table[1:], start=1):
        if len(cells) > len(header):
            raise OptionError(f"--table {path} row {k}: has {len(cells)} cells, the header {len(header)}")
        row = {h: c.strip() for h, c in zip(header, cells)}
        name = row.pop("name", "") or f"{Path(case).stem}_row{k:0{width}d}"
        argv = []
        for h, value in row.items():
            action = known[h]
            flag = max(action.option_strings, key=len)
            if value == "":
                continue
            if action.nargs == 0:
                if value.lower() not in _TRUE | _FALSE:
                    raise OptionError(f"--table {path} row {k}: {h} is true or false, got {value!r}")
                if value.lower() in _TRUE:
                    argv.append(flag)
            else:
                argv.append(f"{flag}={value}")
        try:
            parsed = row_parser().parse_args(argv)
        except OptionError as e:
            raise OptionError(f"--table {path} row {k}: {e}") from None
        dests = {known[h].dest for h, v in row.items() if v != ""}
        runs.append((name, case, {d: getattr(parsed, d) for d in dests}, {h: v for h, v in row.items()}))
    return runs


# ---------------------------------------------------------------------------------------------
# The summary


def _write_summary(outdir: str, rows: list[dict]) -> None:
    option_columns = sorted({k for r in rows for k in r.get("options", {})})
    with open(os.path.join(outdir, SUMMARY_CSV), "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(list(COLUMNS[:2]) + option_columns + list(COLUMNS[2:]))
        for r in rows:
            w.writerow([_cell(r[c]) for c in COLUMNS[:2]] + [r["options"].get(c, "") for c in option_columns]
                       + [_cell(r[c]) for c in COLUMNS[2:]])
    with open(os.path.join(outdir, SUMMARY_JSON), "w", encoding="utf-8") as f:
        json.dump({"runs": rows}, f, indent=2)
        f.write("\n")


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def format_summary(rows: list[dict]) -> str:
    """The summary as a table for the terminal."""
    head = ("run", "elements", "quads", "triangles", "eps_t", "eps_g", "sJ min", "valid", "seconds", "error")
    keys = ("name", "elements", "quads", "triangles", "eps_t", "eps_g", "scaled_jacobian_min", "valid",
            "seconds", "error")
    formats = {"eps_t": "{:.4f}", "eps_g": "{:.4f}", "scaled_jacobian_min": "{:.3f}", "seconds": "{:.2f}"}

    def show(k: str, v: Any) -> str:
        if v is None:
            return "-"
        if isinstance(v, bool):
            return "true" if v else "false"
        return formats.get(k, "{}").format(v)

    table = [head] + [tuple(show(k, r.get(k)) for k in keys) for r in rows]
    widths = [max(len(t[i]) for t in table) for i in range(len(head) - 1)]
    lines = []
    for t in table:
        cells = [t[0].ljust(widths[0])] + [t[i].rjust(widths[i]) for i in range(1, len(head) - 1)]
        lines.append("  ".join(cells) + ("  " + t[-1] if t[-1] != "-" else ""))
    return "\n".join(lines)
