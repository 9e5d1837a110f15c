"""The Python API: ``omnicert.load``, ``omnicert.check``, ``omnicert.verify``, ``omnicert.sweep``.

Thin functions over the same code the command line runs (docs/api.md#python-api): a notebook
gets exactly ``omnicert check``'s verdict and numbers (docs/verdicts.md#one-answer-per-input).

>>> import omnicert
>>> result = omnicert.check("certificates/paper-table1/gains.yaml", analyses="closed_form")
>>> result.verdict.kind.value, result.exit_code
('certified', 0)
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

from omnicert.core.spec import Spec
from omnicert.pipeline import CheckResult as _PipelineResult

if TYPE_CHECKING:
    from omnicert.certificate import CheckCertificate, VerifyResult
    from omnicert.pipeline import Progress

__all__ = ["CheckResult", "check", "load", "sweep", "verify", "write_certificate"]


@dataclass(frozen=True, slots=True, repr=False)
class CheckResult(_PipelineResult):
    """What :func:`check` returns: the pipeline's result, with the reports and the certificate.

    ``.verdict``, ``.exit_code``, ``.analyses``, ``.analysis(name)``, ``.to_dict()`` and
    ``.to_json()`` come from :class:`omnicert.pipeline.CheckResult`; a notebook shows it as a
    verdict card.
    """

    def report(self, path: str | Path | Sequence[str | Path]) -> None:
        """Write the stability report(s): ``.html`` or ``.pdf`` by the suffix.

        Computes the figure data the report draws (speed curves, time series), then renders;
        the same as ``omnicert check FILE --report PATH``.
        """
        from omnicert.pipeline.figure_data import figure_data
        from omnicert.report import ReportOrigin, made_by, render_reports

        outs = [str(path)] if isinstance(path, str | Path) else [str(p) for p in path]
        document = self.to_dict()
        document["figure_data"] = figure_data(self)
        render_reports(made_by(document, ReportOrigin.CHECK), outs)

    def write_certificate(self, path: str | Path) -> CheckCertificate:
        """Write the certificate file of this check (:func:`write_certificate`)."""
        return write_certificate(self, path)


Source = str | Path | Mapping[str, Any] | Spec


def load(source: Source, *, base_dir: str | Path | None = None) -> Spec:
    """A validated spec from a gains.yaml path, its plain data, or a spec.

    Parameters
    ----------
    source
        A path to a gains.yaml file; a mapping with the file's content (numbers as ints,
        ``fractions.Fraction`` or floats, a float taken as its shortest decimal text, so
        ``0.03812`` is 1906/50000); or a :class:`~omnicert.core.spec.Spec` (returned as it is).
    base_dir
        For a mapping: the folder that a waypoints CSV path is relative to (default: the
        working directory).

    Raises
    ------
    InputError
        For an unreadable or invalid input, naming the field and what is allowed
        (docs/input.md).
    """
    from omnicert.input.load import load_spec, spec_from_data

    if isinstance(source, Spec):
        return source
    if isinstance(source, Mapping):
        data = _exact(dict(source))
        digest = hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()
        return spec_from_data(data, file="<data>", sha256=digest, base_dir=Path(base_dir or "."))
    return load_spec(source)


def _exact(x: Any) -> Any:
    """Plain data with floats as their shortest decimal text (what a YAML file would hold)."""
    from fractions import Fraction

    if isinstance(x, dict):
        return {k: _exact(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_exact(v) for v in x]
    if isinstance(x, bool):
        return x
    if isinstance(x, float):
        return Fraction(repr(x))
    if isinstance(x, int):
        return Fraction(x)
    return x


def check(
    source: Source,
    analyses: str | Sequence[str] | None = None,
    *,
    plan: str = "full",
    progress: Progress | None = None,
) -> CheckResult:
    """Check a case: ``omnicert check`` as a function.

    Parameters
    ----------
    source
        What :func:`load` takes.
    analyses
        Group or analysis names (``"closed_form"``, ``"lmi"``, ``"closed_form_paper"``, ...);
        default: all.
    plan
        ``"full"`` (every number) or ``"verdict"`` (the same verdict with less work).
    progress
        Called with a short message before each analysis.

    Returns
    -------
    CheckResult
        ``.verdict``, ``.exit_code``, the per-analysis records, ``.to_dict()`` (the JSON
        object), ``.to_json()`` (its text), ``.report(path)``; shown as a verdict card in a
        notebook.
    """
    from omnicert.pipeline import ANALYSES
    from omnicert.pipeline import check as run

    result = run(
        load(source), ANALYSES if analyses is None else analyses, plan=plan, progress=progress
    )
    return CheckResult(*(getattr(result, f.name) for f in fields(result)))


def write_certificate(result: _PipelineResult, path: str | Path) -> CheckCertificate:
    """Write the certificate file of a check to ``path``, atomically (``check --certificate``).

    Returns what was made (:class:`omnicert.certificate.CheckCertificate`): the document, the
    analysis whose proofs it holds (None when nothing certified: then no file is written) and
    a note for the user (docs/threat-model.md#format).
    """
    from omnicert.certificate import check_certificate
    from omnicert.certificate import write_certificate as write

    made = check_certificate(
        result.spec, result.analysis("lmi"), result.analysis("robust"), result.versions
    )
    if made.document is not None:
        write(path, made.document)
    return made


def verify(certificate: str | Path | Mapping[str, Any], spec: Source | None = None) -> VerifyResult:
    """Re-prove a certificate from scratch: ``omnicert verify`` as a function.

    Parameters
    ----------
    certificate
        A certificate file's path, or its JSON object.
    spec
        The case it must prove (what :func:`load` takes): then VALID also means that every
        requirement the spec declares is proved (docs/threat-model.md).

    Returns
    -------
    VerifyResult
        ``.valid``, ``.reason``, the checks made and ``.covered``: the claims (rate, region,
        speed margin, torque bound) each proof of the file covered (docs/threat-model.md#format).
    """
    from omnicert.certificate import read_certificate, verify_document
    from omnicert.input.load import spec_from_document

    doc = dict(certificate) if isinstance(certificate, Mapping) else read_certificate(certificate)
    given = load(spec) if spec is not None else None
    return verify_document(doc, spec_from_document, given)


def sweep(
    source: str | Path,
    vary: Sequence[str] | Mapping[str, str],
    *,
    metric: str = "verdict",
    jobs: int = 1,
    output: str | Path | None = None,
) -> Any:
    """A design-space sweep: ``omnicert sweep`` as a function, as a pandas DataFrame.

    Parameters
    ----------
    source
        The gains.yaml path.
    vary
        Axes, as ``["PATH=VALUES", ...]`` or ``{"PATH": "VALUES"}``
        (docs/howto/sweeps.md#axes).
    metric
        ``"verdict"`` or ``"full"`` (docs/howto/sweeps.md#metrics).
    jobs
        Local worker processes.
    output
        Folder for the sweep's files (journal, Parquet, CSV, report); a temporary one if None.

    Returns
    -------
    pandas.DataFrame
        One row per point, ordered by point index: the coordinates and the result columns.
    """
    import tempfile

    from omnicert.sweeps.executors import local_executor
    from omnicert.sweeps.plan import plan_sweep
    from omnicert.sweeps.run import run_sweep
    from omnicert.sweeps.table import read_table

    axes = [f"{k}={v}" for k, v in vary.items()] if isinstance(vary, Mapping) else list(vary)
    plan = plan_sweep(source, axes, metric)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(output) if output is not None else Path(tmp) / "sweep"
        # The command line's executor: forked warm workers where that is safe (no threads),
        # else joblib (a notebook's kernel runs threads); the same table either way.
        executor = local_executor(jobs)
        try:
            run_sweep(plan, folder, executor=executor, report=output is not None)
        finally:
            executor.close()
        return read_table(folder).to_pandas()
