"""Where the per-item work of a stage runs: in this process, in local processes, or on a Dask cluster.

One interface, :class:`Executor`, used by feature extraction and by matching + verification:
``executor.map(fn, items, ..., initializer=..., initargs=...)`` calls ``fn`` on every item in worker
processes and yields the results **in item order** as they arrive, with a bounded number of items in
flight. The stage writes each result to the workspace database as it comes (one transaction per item),
so no whole-dataset array is held in memory and an interrupted run resumes from what was committed.
Results in item order make the database identical (ids, rows) whichever executor ran the work.

- :class:`LocalExecutor` (the default): a ``spawn`` process pool of ``num_workers`` processes (0: one
  per core), or this process when one worker is asked for or there is too little work.
- :class:`DaskExecutor`: a ``dask.distributed`` Client, to a running scheduler (``--scheduler ADDRESS``)
  or to a :class:`~distributed.LocalCluster` of N single-threaded worker processes it starts
  (``--dask-local N``). Workers need the ``photogram`` package and the same view of the workspace and
  image paths as this process (a shared file system); they only read, this process writes.

Worker state (an open read-only database, options) is set up by ``initializer(*initargs)`` once per
worker process; on Dask that happens lazily in the first task a worker runs with a new setup.

numba kernels: before a local pool starts, the kernels its task needs (:data:`photogram._kernels.TASK_KERNELS`)
are compiled once, spread over the cores, when numba's disk cache lacks them ("compiling kernels, first
run only"); the workers then load them from the cache instead of each compiling the same kernels.
Any kernel that still compiles at first use says so, once per process.
"""

from __future__ import annotations

import contextlib
import contextvars
import itertools
import logging
import multiprocessing
import os
import signal
import threading
import uuid
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor

logger = logging.getLogger(__name__)

_ACTIVE: contextvars.ContextVar[Executor | None] = contextvars.ContextVar("photogram_executor", default=None)


class Executor:
    """Runs ``fn`` over items in workers; see the module docstring.

    Attributes:
        parallel: True when the work runs outside this process (stages then ask their workers for one
            thread each, so several workers do not fight over the cores).
    """

    parallel: bool = True

    def map(self, fn: Callable, items: Sequence, *more: Sequence, initializer: Callable | None = None,
            initargs: tuple = (), chunksize: int = 1) -> Iterator:
        """``fn(item, *others)`` for each item (and the matching elements of ``more``), results in order."""
        raise NotImplementedError

    def close(self) -> None:
        """Release the workers (a no-op for executors that own nothing)."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class InProcessExecutor(Executor):
    """Everything in this process, one item after the other."""

    parallel = False

    def map(self, fn, items, *more, initializer=None, initargs=(), chunksize=1):
        _compile_notice()
        if initializer is not None:
            initializer(*initargs)
        return map(fn, items, *more)


class LocalExecutor(Executor):
    """A ``spawn`` process pool of ``num_workers`` processes (0: one per core), created for each
    :meth:`map` call and shut down when its results are consumed (or the consumer stops early)."""

    def __init__(self, num_workers: int = 0) -> None:
        self.num_workers = int(num_workers)

    def workers_for(self, num_items: int) -> int:
        return max(1, min(self.num_workers or (os.cpu_count() or 1), num_items))

    def map(self, fn, items, *more, initializer=None, initargs=(), chunksize=1):
        workers = self.workers_for(len(items))
        if workers <= 1:
            return InProcessExecutor().map(fn, items, *more, initializer=initializer, initargs=initargs)
        return self._pool_map(workers, fn, items, more, initializer, initargs, chunksize)

    @staticmethod
    def _pool_map(workers, fn, items, more, initializer, initargs, chunksize) -> Iterator:
        _warm_kernels_for(fn, workers)
        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"), initializer=_worker_setup,
                                   initargs=(initializer, initargs))
        try:
            with _workers_ignore_ctrl_c():  # the workers are started by the submissions in map()
                results = pool.map(fn, items, *more, chunksize=max(1, chunksize))
            yield from results
        finally:
            pool.shutdown(cancel_futures=True)


@contextlib.contextmanager
def _workers_ignore_ctrl_c() -> Iterator[None]:
    """Processes started inside the block ignore SIGINT (an ignored signal stays ignored across exec, and
    Python then installs no KeyboardInterrupt handler). Ctrl-C in a terminal signals the whole process
    group; only the parent should react, by shutting the pool down, not every worker with a traceback."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _compile_notice() -> None:
    """Say so on screen when a kernel compiles at first use in this process (never fatal)."""
    try:
        from photogram._kernels import install_compile_notice

        install_compile_notice()
    except Exception as err:  # pragma: no cover - a numba without the event API
        logger.debug("kernels: no compile notice: %s", err)


def _warm_kernels_for(fn: Callable, workers: int) -> None:
    """Compile the kernels ``fn`` needs once, here, before ``workers`` processes would each compile them."""
    _compile_notice()
    try:
        from photogram._kernels import kernel_groups_for, warm_kernels

        groups = kernel_groups_for(fn)
        if groups:
            warm_kernels(groups, processes=workers)
    except Exception as err:  # the workers then compile at first use (and say so)
        logger.debug("kernels: warm-up skipped: %s", err)


def _worker_setup(initializer: Callable | None, initargs: tuple) -> None:
    """A local pool worker: the compile notice, then the stage's own ``initializer``."""
    _compile_notice()
    if initializer is not None:
        initializer(*initargs)


def resolve_executor(executor: Executor | None, num_workers: int, num_items: int, min_parallel: int = 1) -> Executor:
    """The executor a stage uses: ``executor``, else the one set by :func:`use_executor`, else a
    :class:`LocalExecutor` of ``num_workers`` (in this process when it would get one worker or fewer
    than ``min_parallel`` items)."""
    chosen = executor or _ACTIVE.get()
    if chosen is not None:
        return chosen
    local = LocalExecutor(num_workers)
    if local.workers_for(num_items) <= 1 or num_items < min_parallel:
        return InProcessExecutor()
    return local


@contextlib.contextmanager
def use_executor(executor: Executor | None) -> Iterator[Executor | None]:
    """Make ``executor`` the default of the stages run inside the ``with`` block (None: no change)."""
    if executor is None:
        yield None
        return
    token = _ACTIVE.set(executor)
    try:
        yield executor
    finally:
        _ACTIVE.reset(token)


# --------------------------------------------------------------------------------------------- Dask

_TASK_STATE = {"setup": None}
_TASK_LOCK = threading.Lock()


def _run_chunk(setup: str, initializer: Callable | None, initargs: tuple, fn: Callable, chunk: list) -> list:
    """A Dask task: set the worker process up once per ``setup`` token, then ``fn`` over a chunk.
    The lock keeps a multi-threaded worker to one task at a time (the worker state is per process)."""
    with _TASK_LOCK:
        if _TASK_STATE["setup"] != setup:
            if initializer is not None:
                initializer(*initargs)
            _TASK_STATE["setup"] = setup
        return [fn(*args) for args in chunk]


class DaskExecutor(Executor):
    """Work on a Dask distributed cluster.

    Args:
        address: a scheduler address (``tcp://host:8786``); None starts a LocalCluster.
        local_workers: with no address, the LocalCluster's worker processes (one thread each).
        client: an existing ``distributed.Client`` to use instead (not closed by :meth:`close`).
        in_flight_per_worker: chunks submitted ahead per worker; bounds memory on both sides.
    """

    def __init__(self, address: str | None = None, local_workers: int = 2, client=None,
                 in_flight_per_worker: int = 4) -> None:
        try:
            import distributed
        except ImportError as err:
            raise RuntimeError("the Dask executor needs dask.distributed: pip install 'photogram[dask]'") from err
        self._own_client = client is None
        self._cluster = None
        if client is None:
            if address:
                client = distributed.Client(address)
            else:
                self._cluster = distributed.LocalCluster(n_workers=int(local_workers), threads_per_worker=1,
                                                         processes=True, dashboard_address=None)
                client = distributed.Client(self._cluster)
        self.client = client
        self.in_flight_per_worker = int(in_flight_per_worker)
        logger.info("dask: %s with %d workers", client.scheduler.address if client.scheduler else "client",
                    self.num_workers())

    def num_workers(self) -> int:
        return max(1, len(self.client.scheduler_info().get("workers", {})))

    def map(self, fn, items, *more, initializer=None, initargs=(), chunksize=1):
        return self._map(fn, items, more, initializer, initargs, max(1, int(chunksize)))

    def _map(self, fn, items, more, initializer, initargs, chunksize) -> Iterator:
        setup = uuid.uuid4().hex
        args = zip(items, *more, strict=True)
        chunks = iter(lambda: list(itertools.islice(args, chunksize)), [])
        window = self.in_flight_per_worker * self.num_workers()
        pending: deque = deque()
        try:
            for chunk in itertools.islice(chunks, window):
                pending.append(self.client.submit(_run_chunk, setup, initializer, initargs, fn, chunk, pure=False))
            while pending:
                future = pending.popleft()
                results = future.result()
                future.release()
                nxt = next(chunks, None)
                if nxt is not None:
                    pending.append(self.client.submit(_run_chunk, setup, initializer, initargs, fn, nxt, pure=False))
                yield from results
        finally:
            for future in pending:
                future.cancel()

    def close(self) -> None:
        if self._own_client:
            self.client.close()
            if self._cluster is not None:
                self._cluster.close()


def executor_from_options(scheduler: str | None = None, dask_local: int | None = None) -> Executor | None:
    """The executor of the ``--scheduler ADDRESS`` / ``--dask-local N`` options (None: the default)."""
    if scheduler and dask_local:
        raise ValueError("give --scheduler ADDRESS or --dask-local N, not both")
    if scheduler:
        return DaskExecutor(address=scheduler)
    if dask_local:
        if int(dask_local) < 1:
            raise ValueError(f"--dask-local needs at least 1 worker, got {dask_local}")
        return DaskExecutor(local_workers=int(dask_local))
    return None


def peak_rss_mb() -> float:
    """Peak resident memory so far, MB (MiB), of this process or of its largest finished worker process."""
    import resource

    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(own, children) / 1024.0  # Linux reports kilobytes
