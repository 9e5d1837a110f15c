"""Evaluating one point (runs in the workers): the ``verdict`` and ``full`` metrics."""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from omnicert import __version__
from omnicert.errors import OmnicertError
from omnicert.load import spec_from_data
from omnicert.spec import Spec

#: The analyses ``--metric full`` runs through ``pipeline.check`` (the simulation is left out:
#: it only refutes from the declared initial state, and costs seconds per point).
FULL_ANALYSES = ("closed_form", "linearised", "lmi")

# -------------------------------------------------------------------------------------------
# Evaluating one point (runs in the workers)
# -------------------------------------------------------------------------------------------


def linearised_rate_fast(spec: Spec) -> tuple[float, float | None, str]:
    """The true linearised decay rate by the cheapest exact method: (α [1/s], error, method).

    For a planar velocity running on a circle at a constant yaw rate w (circles, with tangent or
    constant heading) and gains without x–φ or y–φ coupling, the linearisation is
    block-triangular with constant diagonal blocks: the (e13, e23) rows do not see x2* (row 3 of
    G is zero) and the (e11, e12, e21, e22) block sees only x23* = w (through a·w·J), while x21*,
    x22* enter only the column of e23.  The monodromy matrix is then block-triangular with
    blocks exp(T·Aᵢ), so the Floquet multipliers are exactly e^(λT) for the eigenvalues λ of
    A(0, 0, w), whose diagonal blocks are the same: the Floquet rate is −max Re λ(A(0, 0, w)),
    with no integration (method ``"block_eigenvalues"``).  Constant velocities use the exact
    eigenvalues too; everything else :func:`omnicert.analyses.linearised.linearised_rate` (the
    Floquet or rest-state rate that ``check`` computes, with its error estimate).

    Raises
    ------
    SolverFailure
        When an integration fails.
    """
    from omnicert.analyses import linearised
    from omnicert.error_dynamics import error_matrix

    ref = spec.trajectory
    circle = ref.planar_velocity_circle()
    if circle is not None and ref.constant_velocity() is None and spec.gains.phi_decoupled:
        A = error_matrix(spec.robot, spec.gains, np.array([0.0, 0.0, float(circle[1])]))
        rate, err, _ = linearised.eigenvalue_rate(A)
        return rate, err, "block_eigenvalues"
    lr = linearised.linearised_rate(spec.robot, spec.gains, ref, error_estimate=True)
    return lr.decay_rate, lr.error_estimate, lr.method


def _summary(exc: BaseException) -> str:
    return " ".join(f"{type(exc).__name__}: {exc}".split())[:300]


def _linearised_result(spec: Spec) -> Any:
    """The ``linearised`` AnalysisResult of the verdict metric.

    The status rule is that of :func:`omnicert.analyses.linearised.analyse`: refuted when
    α + error < 0 or α + error < the requirement; the frozen-time poles (insight only) are
    not computed.
    """
    from omnicert.analyses.base import AnalysisResult, Status
    from omnicert.errors import SolverFailure

    required = float(spec.requirements.min_decay_rate)
    try:
        rate, err_, method = linearised_rate_fast(spec)
    except (SolverFailure, np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
        return AnalysisResult(
            name="linearised",
            sound=False,
            status=Status.FAILED,
            reason=f"linearised check could not be computed: {_summary(exc)}",
            margin="failed",
            record={"decay_rate": None, "method": None, "error_estimate": None},
        )
    err = err_ or 0.0
    if rate + err < 0.0 or (rate + err <= 0.0 and rate < 0.0):
        status, reason = (
            Status.REFUTED,
            f"the linearised error dynamics are unstable: decay rate {rate:.6g} 1/s < 0",
        )
    elif rate + err < required:
        status = Status.REFUTED
        reason = (
            f"the true linearised decay rate {rate:.6g} 1/s is below the required "
            f"min_decay_rate {required:.6g} 1/s, so no certificate can meet it"
        )
    else:
        status, reason = (
            Status.CORROBORATES,
            f"the linearised error dynamics decay at {rate:.6g} 1/s ({method})",
        )
    rec = {
        "decay_rate": rate if math.isfinite(rate) else None,
        "method": method,
        "error_estimate": err_,
    }
    return AnalysisResult(
        name="linearised", sound=False, status=status, reason=reason, margin="", record=rec
    )


def _evaluate_verdict(spec: Spec, pointwise_hint: bool | None) -> dict[str, Any]:
    """The verdict metric of one point (module docstring); returns the row's result columns."""
    from omnicert.analyses import lmi
    from omnicert.analyses.base import AnalysisResult, Status, skipped
    from omnicert.analyses.closed_form import analyse_corrected
    from omnicert.verdict import decide

    lin = _linearised_result(spec)
    row: dict[str, Any] = {
        "closed_form_paper_status": Status.INFORMATIONAL.value,
        "linearised_decay_rate": lin.record.get("decay_rate"),
        "linearised_method": lin.record.get("method"),
        "linearised_error_estimate": lin.record.get("error_estimate"),
        "solves": 0,
    }
    results = [lin]
    if lin.status is Status.REFUTED:
        why = "not run: the linearised check refutes the point"
        results.append(skipped("lmi", True, why, ()))
        results.append(skipped("closed_form_corrected", True, why, ()))
    else:
        t0 = time.perf_counter()
        try:
            cert = lmi.certify_at(spec)
        except OmnicertError as exc:
            cert = f"analysis failed ({_summary(exc)})"
            status = Status.FAILED
        else:
            status = Status.NOT_CERTIFIED if isinstance(cert, str) else Status.CERTIFIED
        row["lmi_seconds"] = time.perf_counter() - t0
        row["solves"] = 1
        rec: dict[str, Any] = {}
        if isinstance(cert, lmi.CommonCertificate):
            rec = {
                "decay_rate": float(cert.alpha),
                "region_level": float(cert.level) if cert.level is not None else None,
                "e23_bound": float(cert.e23_bound),
            }
            reason = f"common P proved exactly at α = {float(cert.alpha):.6g} 1/s (one solve)"
        else:
            reason = f"no certificate at the required rate from one solve: {cert}"
        results.append(AnalysisResult("lmi", True, status, reason, "", rec))
        if status is Status.CERTIFIED:
            results.append(skipped("closed_form_corrected", True, "not run: the LMI certifies", ()))
        elif pointwise_hint is False:
            results.append(
                AnalysisResult(
                    "closed_form_corrected",
                    True,
                    Status.NOT_CERTIFIED,
                    "V2 pointwise test fails (closed form), so neither C1 test can hold",
                    "",
                    {},
                )
            )
        else:
            try:
                results.append(analyse_corrected(spec))
            except OmnicertError as exc:
                results.append(
                    AnalysisResult(
                        "closed_form_corrected",
                        True,
                        Status.FAILED,
                        f"analysis failed ({_summary(exc)})",
                        "",
                        {},
                    )
                )
    from omnicert.pipeline import unmet_preconditions

    verdict = decide(results, unmet_preconditions(spec))
    by = {r.name: r for r in results}
    lmi_r, cfc = by["lmi"], by["closed_form_corrected"]
    row.update(
        verdict=verdict.kind.value,
        exit_code=verdict.exit_code,
        reason=" | ".join(verdict.reasons)[:1000],
        linearised_status=lin.status.value,
        lmi_status=lmi_r.status.value,
        lmi_decay_rate=lmi_r.record.get("decay_rate"),
        lmi_region_level=lmi_r.record.get("region_level"),
        lmi_e23_bound=lmi_r.record.get("e23_bound"),
        lmi_method="common" if lmi_r.status is not Status.SKIPPED else None,
        closed_form_corrected_status=cfc.status.value,
        closed_form_corrected_decay_rate=cfc.record.get("decay_rate"),
        closed_form_corrected_speed_margin=cfc.record.get("speed_margin"),
        pointwise_margin=cfc.record.get("pointwise_margin"),
    )
    return row


def _evaluate_full(spec: Spec) -> dict[str, Any]:
    """``pipeline.check`` with :data:`FULL_ANALYSES`; the row's result columns."""
    from omnicert.pipeline import check

    result = check(spec, FULL_ANALYSES)
    by = {a.name: a for a in result.analyses}
    lmi_r, lin, cfc = by["lmi"], by["linearised"], by["closed_form_corrected"]
    L, C, N = lmi_r.record, cfc.record, lin.record
    return {
        "verdict": result.verdict.kind.value,
        "exit_code": result.verdict.exit_code,
        "reason": " | ".join(result.verdict.reasons)[:1000],
        "closed_form_paper_status": by["closed_form_paper"].status.value,
        "closed_form_corrected_status": cfc.status.value,
        "closed_form_corrected_decay_rate": C.get("decay_rate"),
        "closed_form_corrected_speed_margin": C.get("speed_margin"),
        "pointwise_margin": C.get("pointwise_margin"),
        "linearised_status": lin.status.value,
        "linearised_decay_rate": N.get("decay_rate"),
        "linearised_method": N.get("method"),
        "linearised_error_estimate": N.get("error_estimate"),
        "lmi_status": lmi_r.status.value,
        "lmi_method": L.get("method"),
        "lmi_decay_rate": L.get("decay_rate"),
        "lmi_local_decay_rate": L.get("local_decay_rate"),
        "lmi_speed_margin": L.get("speed_margin"),
        "lmi_speed_margin_capped": L.get("speed_margin_capped"),
        "lmi_region_level": L.get("region_level"),
        "lmi_e23_bound": L.get("e23_bound"),
        "solves": L.get("solves") or 0,
        "solver_seconds": L.get("solver_seconds"),
        "lmi_seconds": lmi_r.seconds,
    }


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


#: Serialises point evaluations within one process: the compiled cvxpy problems are shared
#: (lru_cache in analyses/_sdp.py) and their Parameters are set before each solve, so two
#: threads of one process (a threaded Dask worker) must not solve at the same time.
_EVAL_LOCK = threading.Lock()


@dataclass(frozen=True, slots=True)
class _Task:
    """A batch of points for one worker call (plain, picklable data)."""

    metric: str
    file: str
    sha256: str
    base_dir: str
    points: tuple[tuple[int, dict[str, Any], bool | None], ...]


@dataclass(frozen=True, slots=True)
class _TaskResult:
    version: str
    rows: tuple[dict[str, Any], ...]


def _evaluate_point(
    task: _Task, index: int, data: dict[str, Any], hint: bool | None
) -> dict[str, Any]:
    t0, c0 = time.perf_counter(), time.process_time()
    row: dict[str, Any]
    try:
        spec = spec_from_data(
            data, file=task.file, sha256=task.sha256, base_dir=Path(task.base_dir)
        )
        row = _evaluate_verdict(spec, hint) if task.metric == "verdict" else _evaluate_full(spec)
        row["failure"] = None
    except Exception as exc:
        row = {
            "verdict": "internal_error",
            "exit_code": 4,
            "reason": f"the point could not be evaluated: {_summary(exc)}",
            "failure": _summary(exc),
        }
    row["point"] = index
    row["seconds"] = time.perf_counter() - t0
    row["cpu_seconds"] = time.process_time() - c0
    return _finish_row(row, task.metric)


def evaluate_task(task: _Task) -> _TaskResult:
    """Evaluate a batch of points (the function workers run)."""
    rows = []
    for index, data, hint in task.points:
        with _EVAL_LOCK:
            rows.append(_evaluate_point(task, index, data, hint))
    return _TaskResult(__version__, tuple(rows))
