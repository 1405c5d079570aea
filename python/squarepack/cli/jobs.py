"""The runs of `squarepack batch`: one job a case (or a row of its table), run in a process of
a local pool or on a Dask worker, each returning its row of the summary.

A job meshes and writes exactly as `squarepack mesh` does (the same reading of the case, the
same keywords, the same writer), so its files are the same bytes. Whatever goes wrong inside
a job (a case file that cannot be read, a mesh that fails its check, a writer's exception)
becomes the row's `error`, and the other jobs go on.
"""

from __future__ import annotations

import argparse
import os
import queue
import threading
from collections import deque
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from typing import Any, Callable, Optional, Sequence

from .._core import InputError, MeshError
from .report import StageClock

#: The environment variable rayon's global pool reads its thread count from, once, when the
#: core first runs parallel work in a process. The mesh is the same at any count (the core's
#: parallel stages reduce in a fixed order; tests/test_batch.py compares the files).
THREADS_VARIABLE = "RAYON_NUM_THREADS"

#: The summary's columns, in order (summary.csv; summary.json has these and each run's stage
#: times and files).
COLUMNS = ("name", "case", "elements", "quads", "triangles", "eps_t", "eps_g",
           "scaled_jacobian_min", "valid", "seconds", "error")


@dataclass
class Job:
    """One run: the name of its row, its options (a `mesh` command line's namespace, with
    ``case`` its case file) and the files to write, each (path, writer format)."""

    name: str
    args: argparse.Namespace
    outputs: list[tuple[str, Optional[str]]]
    #: The option values of its table row (empty without --table), shown in the summary.
    options: dict[str, str] = field(default_factory=dict)


def usable_cores() -> int:
    """The cores this process may run on (its affinity, where the system has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def set_threads(threads: int) -> None:
    """The core's thread count in this process, unless the user set one in the environment
    (theirs wins); without effect once the core has run here."""
    os.environ.setdefault(THREADS_VARIABLE, str(max(1, int(threads))))


def run_job(job: Job) -> dict[str, Any]:
    """Mesh and write one job; its summary row (never raises but for Ctrl-C)."""
    from ..result import mesh
    from .commands import extruded, load_args_case, mesh_keywords, named_by_option, write_output

    args = job.args
    row: dict[str, Any] = {c: None for c in COLUMNS}
    row.update(name=job.name, case=args.case, options=dict(job.options), files=[], timings=[])
    clock = StageClock(startup=False)  # the job's time, not its worker's
    try:
        case = load_args_case(args)
        clock.lap("read case")
        result = named_by_option(args, mesh)(case, **mesh_keywords(args))
        clock.lap_core(result.timings)
        solid = extruded(result, args)
        for path, fmt in job.outputs:
            write_output(solid, path, fmt, args)
            row["files"].append(path)
            clock.lap(f"write {os.path.basename(path)}")
        r = result.report
        clock.lap("quality report")
        row.update(
            quads=int(r.get("quads", 0)),
            triangles=int(r.get("triangles", 0)),
            eps_t=r.get("eps_t"),
            eps_g=r.get("eps_g"),
            scaled_jacobian_min=r.get("scaled_jacobian_min"),
            valid=bool(r.get("valid")),
        )
        row["elements"] = row["quads"] + row["triangles"]
    except Exception as e:  # each said in its row, whatever it is: the other jobs go on
        clock.lap("failed")
        row["error"] = _one_line(e)
        row["valid"] = False
    row["seconds"] = clock.total
    row["timings"] = clock.laps
    return row


def _one_line(e: BaseException) -> str:
    """An exception as one line: a mesh error says so, a bug its type."""
    text = str(e).strip().splitlines()[0] if str(e).strip() else ""
    if isinstance(e, MeshError):
        return f"mesh error: {text}"
    if isinstance(e, InputError):
        return text
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def run_here(jobs: Sequence[Job], done: Callable[[int, dict], None]) -> None:
    """The jobs one after the other in this process (--jobs 1), the core on every core."""
    for i, job in enumerate(jobs):
        done(i, run_job(job))


def run_pool(jobs: Sequence[Job], workers: int, done: Callable[[int, dict], None]) -> None:
    """The jobs on `workers` processes: this one and workers − 1 fresh ones (spawned: nothing
    of this process is shared but the job). This process meshes too, from the start, because
    a spawned process takes a second or two to import numpy, meshio and the core, longer than
    a small case takes to mesh. Each process's core gets cores/workers threads, so the jobs do
    not fight over the cores. `done` is called in this thread only."""
    threads = max(1, usable_cores() // workers)
    set_threads(threads)  # this process's core has not run yet: only checks came before
    pending = deque(range(len(jobs)))
    stopping = False  # Ctrl-C: no job is started any more, here or in the pool
    lock = threading.Lock()
    results: queue.Queue = queue.Queue()
    with ProcessPoolExecutor(max_workers=workers - 1, mp_context=get_context("spawn"),
                             initializer=set_threads, initargs=(threads,)) as pool:

        def submit_next() -> None:
            """Give a waiting job to the pool (called again as each of its jobs ends, in the
            pool's own thread, so a worker never waits for this process)."""
            with lock:
                if not pending or stopping:
                    return
                i = pending.popleft()
            try:
                fut = pool.submit(run_job, jobs[i])
            except RuntimeError:  # the pool is shut down or broken: this process takes the job
                with lock:
                    pending.appendleft(i)
                return
            fut.add_done_callback(lambda f, i=i: finished_in_pool(f, i))

        def finished_in_pool(fut: Any, i: int) -> None:
            nonlocal stopping
            try:
                row = _outcome(fut, jobs[i])
            except BaseException as e:  # a worker's Ctrl-C (this process has its own): no more jobs
                with lock:
                    stopping = True
                row = _failed_row(jobs[i], e)
            results.put((i, row))
            submit_next()

        try:
            for _ in range(workers - 1):
                submit_next()
            finished = 0
            while True:
                while not results.empty():
                    done(*results.get())
                    finished += 1
                with lock:
                    i = pending.popleft() if pending else None
                if i is None:
                    break
                done(i, run_job(jobs[i]))
                finished += 1
            while finished < len(jobs):
                done(*results.get())
                finished += 1
        except BaseException:
            with lock:
                stopping = True
            # The jobs not started are dropped; the `with` waits for those running (a Ctrl-C at
            # a terminal has reached their processes too, and stops them at once).
            pool.shutdown(wait=False, cancel_futures=True)
            raise


def connect_dask(address: str) -> Any:
    """A dask.distributed Client of the scheduler at `address`; InputError when dask is not
    installed or the scheduler cannot be reached (found before any case is meshed)."""
    try:
        from distributed import Client
    except ImportError:
        raise InputError(
            "--dask needs dask.distributed, which is not installed (pip install 'squarepack[dask]')"
        ) from None
    try:
        return Client(address, timeout=DASK_CONNECT_SECONDS)
    except Exception as e:  # distributed raises OSError, TimeoutError, ValueError, its own
        raise InputError(f"--dask {address}: cannot connect to a Dask scheduler there: {_one_line(e)}") from None


#: How long connecting to a Dask scheduler may take before --dask is refused: a scheduler on
#: the same network answers in well under a second; distributed's own default is 30 s.
DASK_CONNECT_SECONDS = 10


def run_dask(client: Any, jobs: Sequence[Job], done: Callable[[int, dict], None]) -> None:
    """The jobs on the Dask cluster of `client`, each worker's core given its host's cores
    shared out among the worker threads there."""
    from distributed import as_completed as dask_completed

    workers = client.scheduler_info().get("workers", {})
    per_host: dict[str, int] = {}
    for w in workers.values():
        per_host[w.get("host", "")] = per_host.get(w.get("host", ""), 0) + int(w.get("nthreads", 1))
    for address, w in workers.items():
        client.run(_set_threads_for, per_host.get(w.get("host", ""), 1), workers=[address])
    futures = client.map(run_job, list(jobs), pure=False)
    index = {f.key: i for i, f in enumerate(futures)}
    try:
        for fut in dask_completed(futures):
            i = index[fut.key]
            done(i, _outcome(fut, jobs[i]))
    except BaseException:
        client.cancel(futures)
        raise


def _set_threads_for(threads_on_host: int) -> None:
    """On a Dask worker: the host's cores shared out among the worker threads on the host."""
    set_threads(usable_cores() // max(1, threads_on_host))


def _outcome(fut: Any, job: Job) -> dict[str, Any]:
    """A finished job's row; a job that died without one (its process killed, a job that
    could not be sent) gets a row saying so."""
    try:
        return fut.result()
    except KeyboardInterrupt:
        raise
    except BaseException as e:
        return _failed_row(job, e)


def _failed_row(job: Job, e: BaseException) -> dict[str, Any]:
    row: dict[str, Any] = {c: None for c in COLUMNS}
    row.update(name=job.name, case=job.args.case, options=dict(job.options), files=[], timings=[],
               valid=False, error=f"the run did not finish: {_one_line(e)}")
    return row
