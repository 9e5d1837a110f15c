"""Evaluating one point (runs in the workers): the ``verdict`` and ``full`` metrics."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from omnicert._version import __version__
from omnicert.core.spec import Spec
from omnicert.errors import exception_summary
from omnicert.input.load import spec_from_data


def analysis_columns() -> tuple[tuple[str, str], ...]:
    """The sweep columns of every registered analysis: its status, then its declared keys."""
    from omnicert.analyses.registry import REGISTRY, sweep_column

    out: list[tuple[str, str]] = []
    for e in REGISTRY:
        out.append((f"{e.name}_status", "str"))
        out += [
            (sweep_column(e.name, key), "float" if kind == "max" else kind)
            for key, kind in e.sweep_columns
        ]
    return tuple(out)


def _column_value(value: object, kind: str) -> object:
    if kind == "max":
        return max(value) if isinstance(value, tuple | list) and value else None
    return value


def evaluate_spec(spec: Spec, metric: str) -> dict[str, Any]:
    """One point's result columns: ``pipeline.check`` under the metric's plan.

    ``--metric verdict`` is the verdict plan, ``--metric full`` the full plan: both go through
    the one pipeline that ``omnicert check`` uses, so a point's verdict and exit code are
    ``check``'s, and under ``full`` so is every number (docs/verdicts.md#one-answer-per-input).
    """
    from omnicert.analyses.records import LmiRecord
    from omnicert.analyses.registry import REGISTRY, sweep_column
    from omnicert.pipeline import Plan, check

    result = check(spec, plan=Plan.VERDICT if metric == "verdict" else Plan.FULL)
    row: dict[str, Any] = {
        "verdict": result.verdict.kind.value,
        "exit_code": result.verdict.exit_code,
        "reason": " | ".join(result.verdict.reasons)[:1000],
    }
    for e in REGISTRY:
        r = result.analysis(e.name)
        assert r is not None
        row[f"{e.name}_status"] = r.status.value
        for key, kind in e.sweep_columns:
            row[sweep_column(e.name, key)] = _column_value(r.record.column(key), kind)
    lmi = result.analysis("lmi")
    rec = lmi.record if lmi is not None and isinstance(lmi.record, LmiRecord) else None
    row["solves"] = (rec.solves if rec is not None else None) or 0
    row["solver_seconds"] = rec.solver_seconds if rec is not None else None
    row["lmi_seconds"] = lmi.seconds if lmi is not None else None
    return row


def _finish_row(row: dict[str, Any], metric: str) -> dict[str, Any]:
    """Add the derived columns to a row.

    The best certified rate and speed margin over the sound analyses, and (``full`` only,
    where the certified rate is maximised) the rate's ratio to the linearised rate.
    """
    rates = [
        float(r)
        for name in ("lmi", "closed_form_corrected")
        if row.get(f"{name}_status") == "certified"
        and (r := row.get(f"{name}_decay_rate")) is not None
    ]
    best = max(rates) if rates else None
    row["certified_decay_rate"] = best
    margins = [
        float(m)
        for k in ("lmi_speed_margin", "closed_form_corrected_speed_margin")
        if (m := row.get(k)) is not None
    ]
    row["speed_margin"] = max(margins) if margins else None
    lin = row.get("linearised_decay_rate")
    if metric == "full" and best is not None and lin is not None and lin > 0:
        row["rate_ratio"] = best / float(lin)
    else:
        row["rate_ratio"] = None
    return row


#: Serialises point evaluations within one process (a threaded Dask worker): the analyses'
#: caches (the compiled LMIs of numeric/sdp.py and other lru_caches) are shared by its threads.
_EVAL_LOCK = threading.Lock()


@dataclass(frozen=True, slots=True)
class _Task:
    """A batch of points for one worker call (plain, picklable data).

    ``plan_key`` names the plan whose validated specs this process may hold
    (:func:`keep_specs`); empty when it holds none.
    """

    metric: str
    file: str
    sha256: str
    base_dir: str
    points: tuple[tuple[int, dict[str, Any]], ...]
    plan_key: str = ""


#: The validated specs of the last plan made in this process, by its key (:func:`keep_specs`).
_KEPT: dict[str, tuple[Spec, ...]] = {}


def keep_specs(plan_key: str, specs: tuple[Spec, ...]) -> None:
    """Hold the validated specs of a plan's points for the evaluations of this process.

    The plan validates every point before any work (:func:`omnicert.sweeps.plan.plan_sweep`),
    by :func:`~omnicert.input.load.spec_from_data` on the point's data, as ``check`` does: a point
    evaluated in this process, or in a worker forked from it
    (:class:`~omnicert.sweeps.executors.ForkExecutor`), starts from that spec instead of
    validating the same data a second time.  Other workers (loky, Dask) validate the data they
    receive.  Only the last plan's specs are held.
    """
    _KEPT.clear()
    if specs:
        _KEPT[plan_key] = specs


def _point_spec(task: _Task, index: int, data: dict[str, Any]) -> Spec:
    kept = _KEPT.get(task.plan_key) if task.plan_key else None
    if kept is not None and 0 <= index < len(kept):
        return kept[index]
    return spec_from_data(data, file=task.file, sha256=task.sha256, base_dir=Path(task.base_dir))


@dataclass(frozen=True, slots=True)
class _TaskResult:
    version: str
    rows: tuple[dict[str, Any], ...]


def _evaluate_point(task: _Task, index: int, data: dict[str, Any]) -> dict[str, Any]:
    t0, c0 = time.perf_counter(), time.process_time()
    row: dict[str, Any]
    try:
        row = evaluate_spec(_point_spec(task, index, data), task.metric)
        row["failure"] = None
    except Exception as exc:
        row = {
            "verdict": "internal_error",
            "exit_code": 4,
            "reason": f"the point could not be evaluated: {exception_summary(exc)}",
            "failure": exception_summary(exc),
        }
    row["point"] = index
    row["seconds"] = time.perf_counter() - t0
    row["cpu_seconds"] = time.process_time() - c0
    return _finish_row(row, task.metric)


def evaluate_task(task: _Task) -> _TaskResult:
    """Evaluate a batch of points (the function workers run)."""
    rows = []
    for index, data in task.points:
        with _EVAL_LOCK:
            rows.append(_evaluate_point(task, index, data))
    return _TaskResult(__version__, tuple(rows))
