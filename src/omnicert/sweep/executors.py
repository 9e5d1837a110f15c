"""Where the points run: local processes (joblib) or a Dask cluster."""

from __future__ import annotations

import contextlib
import re
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from omnicert.errors import InputError, exception_summary
from omnicert.sweep.evaluate import _Task, _TaskResult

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
