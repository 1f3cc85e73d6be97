"""Run independent sweep-point tasks serially, on a local process pool, or on Dask.

The machinery is generic: a :class:`Task` carries an opaque, picklable payload and
``fn(payload)`` returns one :class:`pandas.DataFrame`. Each finished point is written to a
:class:`~gocfdr_des.results.point_store.PointStore` as soon as it completes, so a killed
sweep resumes where it stopped, and results come back in task order whatever the executor.
"""

from __future__ import annotations

import contextlib
import difflib
import multiprocessing
import os
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import closing
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import pandas as pd

from gocfdr_des.errors import ScenarioError, Terminated, excerpt, termination_requested
from gocfdr_des.progress import progress_bar
from gocfdr_des.results.point_store import BadPointFile, PointStore, validate_key

if TYPE_CHECKING:
    from types import ModuleType

    from distributed import Client

EXECUTORS = ("serial", "processes", "dask")
CLUSTER_HINT = "pip install 'gocfdr-des[cluster]'"

PointFn = Callable[[Any], pd.DataFrame]
Completed = Iterator[tuple[int, pd.DataFrame]]


@dataclass(frozen=True)
class Task:
    """One sweep point: its position in the sweep, its store key and its picklable payload."""

    index: int
    key: str
    payload: Any


def default_workers() -> int:
    """Worker processes used when none are asked for: one per CPU."""
    return os.cpu_count() or 1


def _check_executor(executor: str) -> None:
    if executor in EXECUTORS:
        return
    close = difflib.get_close_matches(str(executor), EXECUTORS, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise ScenarioError(
        f"unknown executor {executor!r}; expected one of {', '.join(EXECUTORS)}{hint}",
        path="executor",
    )


MAX_WORKERS = 256
"""Most worker processes a local pool may start: a pool that large already asks for tens of
GiB; a larger count is a typing error, not a machine."""


def check_workers(workers: int | None, path: str = "workers") -> None:
    """Refuse a worker count that is not ``None`` or an integer from 1 to
    :data:`MAX_WORKERS` (``path``: the option that gave it)."""
    if workers is not None and (
        not isinstance(workers, int) or isinstance(workers, bool) or workers < 1
    ):
        raise ScenarioError(f"workers must be a positive integer, got {workers!r}", path=path)
    if workers is not None and workers > MAX_WORKERS:
        shown = str(workers) if workers < 10**12 else f"a {len(str(workers))}-digit number"
        raise ScenarioError(
            f"{shown} is more than the {MAX_WORKERS} worker processes a local pool may start",
            path=path,
        )


def check_executor_options(executor: str, workers: int | None, dask_address: str | None) -> None:
    """The executor, worker count and Dask address a run is given, checked before its
    output folder is made (so that a refusal leaves nothing behind)."""
    _check_options(executor, workers, dask_address, None, False, None)


def _check_options(
    executor: str,
    workers: int | None,
    dask_address: str | None,
    dask_client: Client | None,
    resume: bool,
    store: PointStore | None,
) -> None:
    _check_executor(executor)
    check_workers(workers)
    if executor != "dask" and (dask_address is not None or dask_client is not None):
        raise ScenarioError(
            f"a Dask scheduler address or client is only used with executor 'dask', "
            f"not {executor!r}",
            path="executor",
        )
    if dask_address is not None and dask_client is not None:
        raise ScenarioError("give a Dask scheduler address or a client, not both", path="dask")
    if dask_address is not None:
        _import_distributed()
        _check_dask_address(dask_address)  # before the progress bar and any task starts
    if resume and store is None:
        raise ScenarioError("resume needs a results store to read finished points from")


def _check_keys(tasks: Sequence[Task]) -> None:
    seen: set[str] = set()
    for task in tasks:
        validate_key(task.key)
        if task.key in seen:
            raise ScenarioError(
                f"point key {task.key!r} is used by more than one task; keys must be unique",
                path="key",
            )
        seen.add(task.key)


def _import_distributed() -> ModuleType:
    try:
        import distributed
    except ImportError as exc:
        raise ScenarioError(
            f"the 'dask' executor needs dask.distributed, which is not installed: {CLUSTER_HINT}",
            path="executor",
        ) from exc
    return distributed


def _mp_context() -> multiprocessing.context.BaseContext:
    """A start method that is safe with threads in the parent (never plain ``fork``)."""
    methods = multiprocessing.get_all_start_methods()
    if "forkserver" in methods:
        context = multiprocessing.get_context("forkserver")
        # workers fork from a server that has imported the simulator once
        context.set_forkserver_preload(["gocfdr_des.studies.latency.point"])
        return context
    return multiprocessing.get_context("spawn")


PARENT_CHECK_S = 1.0  # how often a worker without prctl checks that its parent lives


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, owned by someone else (cannot happen for our parent)
        return True
    return True


def _exit_when_parent_dies(run_pid: int) -> None:
    """Worker initializer: end this worker when the process that started the run dies.

    A forkserver worker's parent is the fork server, which exits when the run's process
    dies. On Linux the kernel then sends this worker SIGKILL (``PR_SET_PDEATHSIG``); as a
    backstop, and on other systems, a daemon thread checks every ``PARENT_CHECK_S`` that
    the run's process and this worker's parent are still there. Either way a killed run
    (SIGKILL, SIGTERM) leaves no worker behind.
    """
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            import ctypes
            import signal

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1

    def orphaned() -> bool:
        return os.getppid() != parent or not _alive(run_pid)

    def watch() -> None:
        while not orphaned():
            time.sleep(PARENT_CHECK_S)
        os._exit(1)

    threading.Thread(target=watch, name="gocfdr-parent-watch", daemon=True).start()
    if orphaned():  # the parent died before prctl took effect
        os._exit(1)


@contextlib.contextmanager
def main_script_hidden() -> Iterator[None]:
    """Start workers without re-running the user's script.

    forkserver and spawn workers re-import ``__main__`` from its file; a script that calls
    :func:`gocfdr_des.run` without an ``if __name__ == "__main__"`` guard would then run
    again in every worker and break the pool. The point functions live in this package,
    so the workers never need ``__main__``: hide its file while the workers start.
    """
    main = sys.modules.get("__main__")
    spec = getattr(main, "__spec__", None)
    path = getattr(main, "__file__", None)
    if main is None or spec is not None or path is None:
        yield
        return
    del main.__file__
    try:
        yield
    finally:
        main.__file__ = path


def _run_serial(pending: Sequence[tuple[int, Task]], fn: PointFn) -> Completed:
    for position, task in pending:
        yield position, fn(task.payload)


def local_pool(max_workers: int) -> ProcessPoolExecutor:
    """A process pool as the sweeps use it: workers started by forkserver (or spawn) from a
    server that has imported the simulator, each ending when the process that started the
    run dies. Callers stop it with :func:`terminate_workers` on an error or interrupt."""
    return ProcessPoolExecutor(
        max_workers=max_workers,
        mp_context=_mp_context(),
        initializer=_exit_when_parent_dies,
        initargs=(os.getpid(),),
    )


def _run_processes(
    pending: Sequence[tuple[int, Task]],
    fn: PointFn,
    workers: int | None,
    tasks_per_worker: int | None = None,
) -> Completed:
    """The pending tasks on one pool; with ``tasks_per_worker``, on a fresh pool for each
    ``workers x tasks_per_worker`` of them (the executor's own ``max_tasks_per_child`` can
    hang on Python 3.11 when a worker exits)."""
    count = min(workers or default_workers(), len(pending))
    size = len(pending) if tasks_per_worker is None else count * tasks_per_worker
    for first in range(0, len(pending), size):
        yield from _run_pool(pending[first : first + size], fn, count)


def _run_pool(pending: Sequence[tuple[int, Task]], fn: PointFn, workers: int) -> Completed:
    pool = local_pool(min(workers, len(pending)))
    try:
        with main_script_hidden():
            futures: dict[Future[pd.DataFrame], int] = {
                pool.submit(fn, task.payload): position for position, task in pending
            }
        not_done = set(futures)
        while not_done:
            done, not_done = wait(not_done, return_when=FIRST_COMPLETED)
            for future in done:
                yield futures[future], future.result()
    except BaseException:
        # An interrupt or an error: stop the workers now, do not wait for running points.
        terminate_workers(pool)
        raise
    finally:
        # Reached on success, on an error from fn or the store, and on generator close.
        pool.shutdown(wait=True, cancel_futures=True)


def terminate_workers(pool: ProcessPoolExecutor) -> None:
    """Stop a pool's workers now (running tasks are lost), waiting up to 5 s for each."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()
    for process in processes:
        with contextlib.suppress(Exception):
            process.join(timeout=5)


DASK_CONNECT_TIMEOUT_S = 15  # a scheduler that does not answer by then is an error
DASK_SCHEMES = ("tcp", "tls", "inproc", "ucx", "ws", "wss")


def _check_dask_address(address: str) -> None:
    """Refuse a malformed scheduler address before a client is built around it (a client
    that fails in its constructor hangs a minute in its own cleanup)."""
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        if scheme not in DASK_SCHEMES:
            raise ValueError(f"unknown protocol {scheme!r} (one of {', '.join(DASK_SCHEMES)})")
        if scheme in ("tcp", "tls", "ws", "wss"):
            host, port = parse_host_port(location)
            if not host or any(ch.isspace() for ch in host) or port is None:
                raise ValueError("expected host:port")
            if not 0 < int(port) < 65536:
                raise ValueError(f"port {port} out of range")
    except (ValueError, TypeError) as exc:
        raise ScenarioError(
            f"malformed Dask scheduler address {excerpt(address)}: {exc} "
            "(expected e.g. tcp://host:8786)",
            path="--dask",
        ) from None


def _run_dask(
    pending: Sequence[tuple[int, Task]],
    fn: PointFn,
    address: str | None,
    client: Client | None,
) -> Completed:
    distributed = _import_distributed()
    own_client = client is None
    if client is None:
        if address is not None:
            _check_dask_address(address)
        try:
            client = distributed.Client(
                address, set_as_default=False, timeout=DASK_CONNECT_TIMEOUT_S
            )
        except (OSError, ValueError) as exc:
            where = f"at {address!r}" if address else "(local cluster)"
            raise ScenarioError(
                f"cannot connect to the Dask scheduler {where}: {exc}", path="dask"
            ) from None
    futures = {client.submit(fn, task.payload, pure=False): position for position, task in pending}
    try:
        for future in distributed.as_completed(list(futures), loop=client.loop):
            yield futures[future], future.result()
    finally:
        unfinished = [future for future in futures if not future.done()]
        if unfinished:
            client.cancel(unfinished)
        if own_client:
            client.close()


def run_tasks(
    tasks: Iterable[Task],
    fn: PointFn,
    *,
    store: PointStore | None = None,
    executor: str = "processes",
    workers: int | None = None,
    dask_address: str | None = None,
    dask_client: Client | None = None,
    resume: bool = False,
    progress: bool = True,
    desc: str = "sweep",
    unit: str = "point",
    tasks_per_worker: int | None = None,
) -> list[pd.DataFrame]:
    """Run ``fn(task.payload)`` for every task and return the frames in task order.

    ``executor`` is ``"serial"`` (in this process), ``"processes"`` (a local pool of
    ``workers`` processes, default one per CPU, started with forkserver or spawn so ``fn``
    must be an importable top-level function) or ``"dask"`` (``dask_client``, or a client
    connected to ``dask_address``; no address starts a local Dask cluster). With a
    ``store``, each point is written as soon as it completes, before the next result is
    awaited; with ``resume`` too, points already in the store are read back instead of run.
    ``tasks_per_worker`` gives the pool fresh workers after that many tasks each (None:
    the same workers for the whole run).
    If ``fn`` raises, pending tasks are cancelled and the error propagates; points finished
    before it stay stored. Raises :class:`ScenarioError` for bad options or keys.
    """
    task_list = list(tasks)
    _check_options(executor, workers, dask_address, dask_client, resume, store)
    _check_keys(task_list)
    if executor == "dask":
        _import_distributed()

    results: dict[int, pd.DataFrame] = {}
    pending: list[tuple[int, Task]] = []
    for position, task in enumerate(task_list):
        if resume and store is not None and store.has(task.key):
            try:
                results[position] = store.read(task.key)
                continue
            except BadPointFile as exc:
                print(f"gocfdr: warning: {exc}; recomputing this point", file=sys.stderr)
        pending.append((position, task))
    if termination_requested():  # a SIGTERM a library swallowed while the run set up
        raise Terminated

    bar = progress_bar(
        total=len(task_list),
        initial=len(results),
        desc=desc,
        unit=unit,
        disable=not progress,
        dynamic_ncols=True,
    )
    with bar:
        if pending:
            with closing(
                _completed(
                    pending, fn, executor, workers, dask_address, dask_client, tasks_per_worker
                )
            ) as it:
                for position, frame in it:
                    if store is not None:
                        store.write(task_list[position].key, frame)
                    results[position] = frame
                    bar.update(1)
    return [results[position] for position in range(len(task_list))]


def completed(
    tasks: Sequence[Task], fn: Callable[[Any], Any], *, executor: str, workers: int | None = None
) -> Iterator[tuple[int, Any]]:
    """``(position, fn(task.payload))`` for each of ``tasks``, in the order they finish, on
    the ``serial`` executor or a local pool of ``processes`` (:func:`local_pool`, stopped at
    once on an error or interrupt). No store, no progress bar: :func:`run_tasks` adds those."""
    if executor not in ("serial", "processes"):
        raise ValueError(f"executor must be 'serial' or 'processes', got {executor!r}")
    return _completed(list(enumerate(tasks)), fn, executor, workers, None, None)


def _completed(
    pending: Sequence[tuple[int, Task]],
    fn: PointFn,
    executor: str,
    workers: int | None,
    dask_address: str | None,
    dask_client: Client | None,
    tasks_per_worker: int | None = None,
) -> Completed:
    """(position, frame) pairs of the pending tasks, in completion order."""
    if executor == "serial":
        return _run_serial(pending, fn)
    if executor == "processes":
        return _run_processes(pending, fn, workers, tasks_per_worker)
    return _run_dask(pending, fn, dask_address, dask_client)
