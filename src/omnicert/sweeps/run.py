"""Running a sweep into a folder.

Batches, the journal, resume, interrupts, the folder lock and the progress display.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from omnicert._version import __version__
from omnicert.analyses.registry import REGISTRY
from omnicert.errors import InputError, OmnicertError
from omnicert.files import write_atomic, write_atomic_with
from omnicert.sweeps.evaluate import _Task, evaluate_task
from omnicert.sweeps.executors import Executor, JoblibExecutor
from omnicert.sweeps.plan import SweepPlan
from omnicert.sweeps.table import (
    FILES,
    SWEEP_SCHEMA_VERSION,
    TIMING_COLUMNS,
    _arrow_table,
    _complete_row,
    _csv_text,
    _read_journal,
    _write_parquet,
    columns_of,
)

# -------------------------------------------------------------------------------------------
# Running
# -------------------------------------------------------------------------------------------


class SweepInterrupted(KeyboardInterrupt):
    """The sweep stopped on an interrupt; the journal holds every row that finished."""

    def __init__(self, done: int, total: int, folder: str) -> None:
        self.done, self.total, self.folder = done, total, folder
        super().__init__(f"interrupted after {done} of {total} points")


@dataclass(frozen=True, slots=True)
class SweepOutcome:
    """What a finished sweep produced.

    Attributes
    ----------
    folder
        The output folder.
    counts
        Points per verdict.
    exit_code
        :func:`sweep_exit_code` of the rows.
    computed
        Points computed by this run (the others came from the journal).
    seconds
        Wall time of this run's evaluation [s] (plan and consolidation excluded).
    meta
        The content of sweep.json.
    """

    folder: str
    counts: Mapping[str, int]
    exit_code: int
    computed: int
    seconds: float
    meta: Mapping[str, Any]


def sweep_exit_code(verdicts: Iterable[str]) -> int:
    """Exit code of a sweep (docs/verdicts.md#exit-codes).

    4 if a point is an internal error, else 1 if a point is refuted, else 0 if every point is
    certified, else 3.
    """
    seen = set(verdicts)
    if "internal_error" in seen:
        return 4
    if "refuted" in seen:
        return 1
    if seen == {"certified"}:
        return 0
    return 3


def _batches(plan: SweepPlan, pending: Sequence[int], workers: int) -> list[_Task]:
    """Split the pending points into tasks.

    About 8 tasks per worker of 1 to 16 points each, so that rows reach the journal steadily
    and the load balances.
    """
    size = max(1, min(16, math.ceil(len(pending) / max(1, 8 * workers))))
    tasks = []
    for start in range(0, len(pending), size):
        chunk = pending[start : start + size]
        points = tuple((i, plan.point_data(i)) for i in chunk)
        tasks.append(
            _Task(plan.metric, plan.file, plan.sha256, plan.base_dir, points, plan.specs_key)
        )
    return tasks


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()


def _load_note() -> str:
    try:
        one, five, _ = os.getloadavg()
    except OSError:
        return ""
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


def _summary_of(rows: Sequence[Mapping[str, Any]], total: int) -> dict[str, Any]:
    counts = {v: 0 for v in ("certified", "not_certified", "refuted", "internal_error")}
    for r in rows:
        counts[str(r["verdict"])] = counts.get(str(r["verdict"]), 0) + 1
    solves = [int(r.get("solves") or 0) for r in rows]
    secs = [float(r.get("seconds") or 0.0) for r in rows]
    return {
        "points": total,
        "done": len(rows),
        "counts": counts,
        "failed": sum(1 for r in rows if r.get("failure")),
        "exit_code": sweep_exit_code(str(r["verdict"]) for r in rows)
        if len(rows) == total
        else None,
        "solves_per_point": (sum(solves) / len(rows)) if rows else None,
        "mean_point_seconds": (sum(secs) / len(rows)) if rows else None,
    }


@contextlib.contextmanager
def _folder_lock(folder: Path) -> Iterator[None]:
    """Hold the folder's lock file for the block, and remove it when the block ends.

    The lock is an exclusive, non-blocking :class:`filelock.FileLock` on ``FILES["lock"]`` (an
    ``flock`` on POSIX, ``msvcrt.locking`` on Windows); a second sweep into the same folder
    fails at once.  The file is unlinked while the lock is still held, so a run that ends
    (normally, by an exception or an interrupt) leaves no lock file behind; a process that
    opened the file just before it was unlinked finds its inode orphaned, and filelock tries
    again on a fresh file.  Windows cannot remove an open file: there the file stays, unlocked.
    Only a killed process leaves the file locked by no one; the next run takes it over.
    """
    import filelock

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / FILES["lock"]
    lock = filelock.FileLock(path, timeout=0)
    try:
        lock.acquire()
    except filelock.Timeout:
        raise InputError(
            str(folder), None, None, "", "is in use by another running sweep"
        ) from None
    try:
        yield
    finally:
        with contextlib.suppress(FileNotFoundError, PermissionError):
            path.unlink()
        lock.release()


def run_sweep(
    plan: SweepPlan,
    folder: str | Path,
    *,
    executor: Executor | None = None,
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
    report: bool = True,
) -> SweepOutcome:
    """Run (or continue) a sweep into ``folder``.

    Parameters
    ----------
    plan
        The validated sweep (:func:`plan_sweep`).
    folder
        The output folder (created if needed).
    executor
        Where points run (default: joblib over every core).  The caller closes it.
    resume
        Continue the sweep this folder holds, computing only the points its journal lacks.
        Without it, a folder that already holds a sweep is an error.
    progress
        Called as ``progress(done, total)`` after each batch of rows is journalled (also once at
        the start); a KeyboardInterrupt it raises stops the sweep like Ctrl-C.
    report
        Write ``report.html`` at the end.

    Raises
    ------
    InputError
        When the folder holds another sweep, or a sweep and ``resume`` is false.
    SweepInterrupted
        On KeyboardInterrupt (also SIGTERM under :func:`interrupt_on_sigterm`); the journal keeps
        every finished row and sweep.json says ``"state": "interrupted"``.
    """
    out = Path(folder)
    executor = executor or JoblibExecutor(os.cpu_count() or 1)
    with _folder_lock(out):
        return _run_locked(plan, out, executor, resume, progress, report)


def _run_locked(
    plan: SweepPlan,
    out: Path,
    executor: Executor,
    resume: bool,
    progress: Callable[[int, int], None] | None,
    report: bool,
) -> SweepOutcome:
    journal = out / FILES["journal"]
    meta_path = out / FILES["meta"]
    identity = plan.identity()
    previous: dict[str, Any] | None = None
    if meta_path.exists() or journal.exists():
        if not resume:
            raise InputError(
                str(out),
                None,
                None,
                "",
                "already holds a sweep",
                "--resume to continue it, or another folder",
            )
        try:
            previous = json.loads(meta_path.read_text("utf-8"))
        except (OSError, ValueError):
            raise InputError(
                str(meta_path),
                None,
                None,
                "",
                "is missing or not JSON",
                "the sweep.json of this sweep",
            ) from None
        assert previous is not None
        if previous.get("identity") != identity:
            raise InputError(
                str(out),
                None,
                None,
                "",
                "holds a different sweep (input file, axes, metric or version differ)",
                "--resume with the same file and --vary options, or another folder",
            )
    done_rows = _read_journal(plan, journal)
    pending = [i for i in range(plan.size) if i not in done_rows]
    meta: dict[str, Any] = {
        "schema_version": SWEEP_SCHEMA_VERSION,
        "kind": "omnicert-sweep",
        "identity": identity,
        "name": str(plan.data.get("name") or Path(plan.file).stem),
        "input": {"path": plan.file, "sha256": plan.sha256},
        "metric": plan.metric,
        "analyses": [e.name for e in REGISTRY],
        "plan": "verdict" if plan.metric == "verdict" else "full",
        "axes": [a.describe() for a in plan.axes],
        "points": plan.size,
        "columns": [{"name": n, "type": k} for n, k in columns_of(plan)],
        "timing_columns": list(TIMING_COLUMNS),
        "files": dict(FILES),
        "versions": _versions(),
        "started": (previous or {}).get("started") or _now(),
        "runs": [*((previous or {}).get("runs") or [])],
        "state": "running",
    }
    run_info: dict[str, Any] = {
        "started": _now(),
        "backend": executor.name,
        "workers": executor.workers,
        "resumed_with": len(done_rows),
        "computed": 0,
    }
    meta["runs"].append(run_info)
    write_atomic(meta_path, json.dumps(meta, indent=2) + "\n")
    say = progress or (lambda _d, _t: None)
    t0 = time.perf_counter()
    computed = 0
    try:
        say(len(done_rows), plan.size)
        if pending:
            tasks = _batches(plan, pending, executor.workers)
            last_sync = time.monotonic()
            with journal.open("a", encoding="utf-8", newline="\n") as fh:
                for result in executor.run(evaluate_task, tasks):
                    if result.version != __version__:
                        raise OmnicertError(
                            f"a worker runs omnicert {result.version}, this process {__version__}"
                        )
                    lines = []
                    for r in result.rows:
                        row = _complete_row(plan, r)
                        done_rows[int(row["point"])] = row
                        lines.append(json.dumps(row, allow_nan=False) + "\n")
                    fh.write("".join(lines))
                    fh.flush()
                    if time.monotonic() - last_sync > 1.0:  # clock-ok: fsync pacing, I/O only
                        os.fsync(fh.fileno())
                        last_sync = time.monotonic()
                    computed += len(lines)
                    say(len(done_rows), plan.size)
                os.fsync(fh.fileno())
    except KeyboardInterrupt:
        run_info.update(computed=computed, seconds=time.perf_counter() - t0, finished=_now())
        meta["state"] = "interrupted"
        meta["summary"] = _summary_of(list(done_rows.values()), plan.size)
        write_atomic(meta_path, json.dumps(meta, indent=2) + "\n")
        raise SweepInterrupted(len(done_rows), plan.size, str(out)) from None
    seconds = time.perf_counter() - t0
    rows = [done_rows[i] for i in range(plan.size)]
    summary = _summary_of(rows, plan.size)
    run_info.update(
        computed=computed,
        seconds=seconds,
        finished=_now(),
        points_per_second=(computed / seconds) if computed and seconds > 0 else None,
        machine=_load_note(),
    )
    meta.update(state="complete", summary=summary, finished=_now())
    table_meta = {k: meta[k] for k in ("identity", "input", "metric", "axes")}
    write_atomic_with(
        out / FILES["parquet"],
        lambda tmp: _write_parquet(tmp, _arrow_table(plan, rows, table_meta)),
    )
    write_atomic(out / FILES["csv"], _csv_text(plan, rows))
    if report:
        from omnicert.report.sweep import write_sweep_report

        write_sweep_report(out / FILES["report"], meta, rows)
    write_atomic(meta_path, json.dumps(meta, indent=2) + "\n")
    return SweepOutcome(
        str(out), summary["counts"], int(summary["exit_code"]), computed, seconds, meta
    )


def _versions() -> dict[str, str]:
    from omnicert.pipeline.versions import versions

    out = versions()
    for dist in ("joblib", "pyarrow", "dask", "distributed"):
        try:
            import importlib.metadata

            out[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


# -------------------------------------------------------------------------------------------
# Terminal helpers for the CLI
# -------------------------------------------------------------------------------------------


@contextlib.contextmanager
def interrupt_on_sigterm() -> Iterator[None]:
    """Within the block, SIGTERM stops the sweep like Ctrl-C (the journal is kept)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def time_left(done: int, total: int, rate: float) -> str:
    """The progress bar's last column: the time the remaining points take at ``rate``.

    ``rate`` counts only the points computed since the bar started [points/s], so points a
    resumed sweep had already computed do not make the time left look like nothing.  Before a
    rate is known it says so; once every point is done it says "done".
    """
    if total and done >= total:
        return "done"
    if rate <= 0:
        return "-:--:-- left"
    seconds = round((total - done) / rate)
    hours, rest = divmod(seconds, 3600)
    return f"{hours}:{rest // 60:02d}:{rest % 60:02d} left"


@contextlib.contextmanager
def progress_display(
    enabled: bool, stream: TextIO = sys.stderr
) -> Iterator[Callable[[int, int], None]]:
    """A rich progress bar (points, rate, time elapsed, time left) on a terminal; else silent.

    Yields ``update(done, total)``.  Disabled when ``enabled`` is false or ``stream`` is not a
    terminal; the rate, and the time left from it (:func:`time_left`), count only the points
    computed since the bar started.  It reads, for example,
    ``sweep ━━━━━━━━━━━━━━ 120/300 4.0 points/s elapsed 0:00:30 0:00:45 left``.
    """
    if not enabled or not stream.isatty():
        yield lambda _d, _t: None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
    )

    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[rate]}"),
        TextColumn("elapsed"),
        TimeElapsedColumn(),
        TextColumn("{task.fields[left]}"),
        console=Console(file=stream),
        transient=False,
    ) as bar:
        task = bar.add_task("sweep", total=None, rate="", left="")
        start: list[float] = []

        def update(done: int, total: int) -> None:
            now = time.perf_counter()
            if not start:
                start.extend((now, float(done)))
            rate = (done - start[1]) / (now - start[0]) if now > start[0] else 0.0
            bar.update(
                task,
                completed=done,
                total=total,
                rate=f"{rate:.1f} points/s" if rate else "",
                left=time_left(done, total, rate),
            )

        yield update
