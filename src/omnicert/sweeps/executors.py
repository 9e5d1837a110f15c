"""Where the points run: local processes (joblib) or a Dask cluster."""

from __future__ import annotations

import contextlib
import multiprocessing
import re
import signal
import threading
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from omnicert.errors import InputError, exception_summary
from omnicert.sweeps.evaluate import _Task, _TaskResult

# -------------------------------------------------------------------------------------------
# Executors
# -------------------------------------------------------------------------------------------


class Executor(Protocol):
    """Runs tasks somewhere and yields their results as they finish (any order)."""

    name: str
    workers: int

    def run(
        self, fn: Callable[[_Task], _TaskResult], tasks: Sequence[_Task]
    ) -> Iterator[_TaskResult]:
        """Yield ``fn(task)`` for every task, in completion order."""
        ...

    def close(self) -> None:
        """Release what the executor started."""
        ...


@dataclass(slots=True)
class JoblibExecutor:
    """Local processes through joblib's loky backend (workers are reused across calls).

    ``workers = 1`` evaluates in this process, one task after the other.
    """

    workers: int
    name: str = "joblib"

    def run(
        self, fn: Callable[[_Task], _TaskResult], tasks: Sequence[_Task]
    ) -> Iterator[_TaskResult]:
        """Yield ``fn(task)`` for every task, in completion order."""
        if self.workers <= 1:
            for t in tasks:
                yield fn(t)
            return
        from joblib import Parallel, delayed

        parallel = Parallel(
            n_jobs=self.workers,
            backend="loky",
            return_as="generator_unordered",
            batch_size=1,
            pre_dispatch="2*n_jobs",
        )
        outputs = parallel(delayed(fn)(t) for t in tasks)
        try:
            # A plain loop, not ``yield from``: closing this generator must leave ``outputs``
            # open for the ``finally`` below.
            for out in outputs:  # noqa: UP028 (see above)
                yield out
        finally:
            # An interrupt (Ctrl-C while this process writes the journal) closes the generator
            # early: joblib then warns that the tasks in flight were cancelled, which is what
            # an interrupt means (the journal holds every finished row, --resume the rest).
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", _JOBLIB_EARLY_EXIT, UserWarning)
                outputs.close()

    def close(self) -> None:
        """Nothing to release: loky keeps its workers for the next sweep of this process."""


#: What a point of either metric imports on first use (scipy.linalg alone is ~0.4 s, cvxpy
#: ~1 s): a forked worker imports it once, while the parent process builds the plan.
_WARM_MODULES = ("scipy.linalg", "cvxpy", "clarabel", "omnicert.numeric.sdp")


def warm_imports() -> None:
    """Import every registered analysis' module and :data:`_WARM_MODULES` (a worker's start).

    The first point would otherwise pay for them.  Nothing computed is kept: only modules.
    """
    import importlib

    from omnicert.analyses.registry import REGISTRY

    for e in REGISTRY:
        with contextlib.suppress(ImportError):
            importlib.import_module(e.module)
    for name in _WARM_MODULES:
        with contextlib.suppress(ImportError):
            importlib.import_module(name)


def _warm_worker() -> None:
    """Initializer of a :class:`ForkExecutor` worker: leave Ctrl-C to the parent, import.

    The parent handles an interrupt (it keeps the journal and terminates the pool).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warm_imports()


@dataclass(slots=True)
class ForkExecutor:
    """Local processes forked from this one (``concurrent.futures`` with the fork start method).

    The workers are forked when the executor is made, so they inherit this process's imports
    (omnicert, numpy, pydantic, FLINT, and the analyses' modules after :func:`warm_imports`)
    at no cost; a loky worker instead starts a fresh interpreter and imports everything itself
    (about 2 s here, more than a 300-point verdict sweep takes).  Points are computed exactly
    as in any other executor: each from its own data, by the same
    :func:`~omnicert.sweeps.evaluate.evaluate_task`.  A worker that dies (killed, out of memory)
    fails the sweep with ``BrokenProcessPool`` instead of hanging it.  Make it
    (:func:`local_executor`) before any thread starts in this process.
    """

    workers: int
    name: str = "fork"
    _pool: Any = None

    def __post_init__(self) -> None:
        from concurrent.futures import ProcessPoolExecutor

        self._pool = ProcessPoolExecutor(
            self.workers,
            mp_context=multiprocessing.get_context("fork"),
            initializer=_warm_worker,
        )
        # With fork, the first submission forks every worker, before the executor's own
        # management thread starts: they are all forked now, from a single-threaded process.
        self._pool.submit(int).result()

    def run(
        self, fn: Callable[[_Task], _TaskResult], tasks: Sequence[_Task]
    ) -> Iterator[_TaskResult]:
        """Yield ``fn(task)`` for every task, in completion order; cancel the rest on exit."""
        from concurrent.futures import as_completed

        futures = [self._pool.submit(fn, t) for t in tasks]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()

    def close(self) -> None:
        """Stop the workers; tasks still running are abandoned (what an interrupt means)."""
        if self._pool is None:
            return
        processes = list((getattr(self._pool, "_processes", None) or {}).values())
        self._pool.shutdown(wait=False, cancel_futures=True)
        for proc in processes:  # a running task is not waited for
            proc.terminate()
        for proc in processes:
            proc.join()
        self._pool = None


def local_executor(workers: int) -> Executor:
    """The executor of ``--jobs N`` without ``--dask``.

    :class:`ForkExecutor` for two workers or more where the fork start method exists and this
    process runs a single thread (forking a threaded process may deadlock), else
    :class:`JoblibExecutor` (one worker: in this process).  This process first imports what
    the points need (:func:`warm_imports`): forked workers inherit the modules instead of each
    importing them, and one worker in this process starts as a warm worker would.  The caller
    closes it.
    """
    fork = (
        workers > 1
        and "fork" in multiprocessing.get_all_start_methods()
        and threading.active_count() == 1
    )
    if workers <= 1 or fork:
        warm_imports()
    if fork:
        return ForkExecutor(workers)
    return JoblibExecutor(workers)


#: joblib's warning when its result generator is closed before the end.
_JOBLIB_EARLY_EXIT = r".*(tasks which were still being processed|tasks have been successfully)"


@dataclass(slots=True)
class DaskExecutor:
    """A Dask cluster through ``dask.distributed`` (the same task function as joblib)."""

    client: Any
    owned: Sequence[Any] = ()
    name: str = "dask"
    workers: int = 0

    def __post_init__(self) -> None:
        if not self.workers:
            self.workers = max(
                1,
                sum(w.get("nthreads", 1) for w in self.client.scheduler_info()["workers"].values()),
            )

    def run(
        self, fn: Callable[[_Task], _TaskResult], tasks: Sequence[_Task]
    ) -> Iterator[_TaskResult]:
        """Yield ``fn(task)`` for every task, in completion order; cancel the rest on exit."""
        from distributed import as_completed

        futures = [self.client.submit(fn, t, pure=False) for t in tasks]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                self.client.cancel(pending)

    def close(self) -> None:
        """Close the client and any cluster this executor started."""
        for thing in (self.client, *self.owned):
            with contextlib.suppress(Exception):
                thing.close()


def dask_executor(address: str, workers: int) -> DaskExecutor:
    """Connect to ``tcp://host:port``, or start a local cluster for ``local``.

    Raises
    ------
    InputError
        When dask.distributed is not installed (the ``cluster`` extra), or the address is bad.
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError(
            "--dask",
            None,
            None,
            "",
            "dask.distributed is not installed",
            "pip install 'omnicert[cluster]'",
        ) from None
    if address == "local":
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
        return DaskExecutor(Client(cluster), owned=(cluster,))
    if not re.fullmatch(r"(tcp|tls|inproc|ucx)://[^\s]+", address):
        raise InputError(
            "--dask",
            None,
            None,
            "",
            f"{address!r} is not a scheduler address",
            "tcp://host:port or local",
        )
    try:
        client = Client(address, timeout=30)
    except (OSError, TimeoutError) as exc:
        raise InputError(
            "--dask",
            None,
            None,
            "",
            f"cannot reach the scheduler {address}: {exception_summary(exc)}",
        ) from None
    return DaskExecutor(client)
