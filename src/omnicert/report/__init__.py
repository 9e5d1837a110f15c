"""Stability reports: a self-contained HTML file or a typeset PDF, from a saved result alone.

A report is rendered from a *document*: the JSON object of ``omnicert check --format json``
(:meth:`omnicert.pipeline.CheckResult.to_json`) with the key ``figure_data`` added
(:mod:`omnicert.pipeline.figure_data`).  Rendering never runs an analysis, so a saved result
re-renders without solving again; anything the document lacks is shown as "not run".

This package is the only one that imports matplotlib, Jinja2 and Typst, and it imports them
inside functions, so ``import omnicert.report`` stays cheap.

Files are written atomically (:mod:`omnicert.files`): the report is rendered in memory, then
written to a temporary file beside the target and renamed, so a failed render leaves no
partial file and an existing report is replaced only by a complete one.

Reproducibility: the date comes from ``generated``, else ``SOURCE_DATE_EPOCH``, else the clock;
figures use a fixed ``svg.hashsalt`` and no metadata dates; the PDF has no metadata date and
uses only bundled fonts; numbers are rounded for display.
"""

from __future__ import annotations

import datetime as _dt
import importlib.metadata
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from omnicert.errors import InputError
from omnicert.pipeline.output import ORIGIN_KEY, CheckOutput
from omnicert.report.content import ReportOrigin

__all__ = [
    "FORMATS",
    "ORIGIN_KEY",
    "ReportOrigin",
    "dump_result",
    "made_by",
    "read_result",
    "render_bytes",
    "render_report",
    "render_reports",
    "report_format",
]

#: Report formats by file suffix.
FORMATS: Mapping[str, str] = {".html": "html", ".htm": "html", ".pdf": "pdf"}

_VERDICTS = ("certified", "not_certified", "refuted", "internal_error")


def report_format(path: str | Path) -> str:
    """Return the report format of ``path`` from its suffix: ``"html"`` or ``"pdf"``.

    The CLI calls it before solving, so that a bad ``--report`` name fails fast.

    Raises
    ------
    InputError
        For any other suffix.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise InputError(
            str(path),
            None,
            None,
            "",
            f"unknown report format {suffix or '(no suffix)'!r}",
            "allowed: .html, .pdf",
        )
    return FORMATS[suffix]


def _check_document(document: Any, file: str = "<result>") -> Mapping[str, Any]:
    from omnicert._version import SCHEMA_VERSION

    if not isinstance(document, Mapping):
        raise InputError(
            file,
            None,
            None,
            "",
            "a result must be a JSON object",
            "the output of omnicert check --format json",
        )
    version = document.get("schema_version")
    if version != SCHEMA_VERSION:
        raise InputError(
            file,
            None,
            None,
            "schema_version",
            f"unsupported value {version!r}",
            f"allowed: {SCHEMA_VERSION}",
        )
    if document.get("verdict") not in _VERDICTS:
        raise InputError(
            file,
            None,
            None,
            "verdict",
            f"unknown value {document.get('verdict')!r}",
            "allowed: " + ", ".join(_VERDICTS),
        )
    if not isinstance(document.get("analyses"), Mapping):
        raise InputError(file, None, None, "analyses", "missing or not an object")
    fd = document.get("figure_data")
    if fd is not None and not isinstance(fd, Mapping):
        raise InputError(file, None, None, "figure_data", "not an object")
    return document


def made_by(document: Mapping[str, Any], origin: ReportOrigin) -> dict[str, Any]:
    """A copy of ``document`` that says how its report is made (its footer says so).

    ``omnicert check --report`` and ``CheckResult.report`` render with
    :attr:`ReportOrigin.CHECK`, ``omnicert report`` with :attr:`ReportOrigin.SAVED_RESULT`.
    The key is for rendering only; a saved result (``--output``) does not carry it.
    """
    return {**document, ORIGIN_KEY: origin.value}


def read_result(path: str | Path) -> dict[str, Any]:
    """Read a saved result (``omnicert check --format json --output FILE``) for re-rendering.

    Raises
    ------
    InputError
        If the file cannot be read, is not JSON, or is not a result of a supported schema.
    """
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(
            file, None, None, "", f"cannot read the result ({exc.__class__.__name__}: {exc})"
        ) from exc
    try:
        document = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(file, exc.lineno, exc.colno, "", f"not JSON: {exc.msg}") from exc
    return dict(_check_document(document, file))


def dump_result(document: Mapping[str, Any]) -> str:
    """JSON text of a result for ``--output``: indented, with ``figure_data`` on one line.

    The figure data holds thousands of samples; indenting them would put every number on a
    line of its own (megabytes), so that one key is written compactly.  The text is plain JSON
    that :func:`read_result` (or any JSON reader) reads back.
    """
    body = {k: v for k, v in document.items() if k != "figure_data"}
    text = json.dumps(body, indent=2, ensure_ascii=False, allow_nan=False)
    if "figure_data" in document:
        data = json.dumps(document["figure_data"], separators=(",", ":"), allow_nan=False)
        text = (text[:-2] + ",\n" if body else "{\n") + f'  "figure_data": {data}\n}}'
    return text + "\n"


def _renderer(kind: str) -> str:
    names = ("matplotlib", "jinja2") if kind == "html" else ("matplotlib", "typst")
    parts = []
    for name in names:
        try:
            parts.append(f"{name} {importlib.metadata.version(name)}")
        except importlib.metadata.PackageNotFoundError:
            parts.append(f"{name} (version unknown)")
    return ", ".join(parts)


def _epoch(generated: _dt.datetime | None) -> int:
    if generated is not None:
        return int(generated.timestamp())
    epoch = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if epoch.lstrip("-").isdigit():
        return int(epoch)
    return int(_dt.datetime.now(tz=_dt.UTC).timestamp())


def _render(output: CheckOutput, kind: str, figures: Sequence[Any], epoch: int) -> bytes:
    from omnicert.report.content import build_content, report_date

    date = report_date(_dt.datetime.fromtimestamp(epoch, tz=_dt.UTC))
    content = build_content(output, date, _renderer(kind))
    if kind == "html":
        from omnicert.report.html import render_html

        return render_html(content, figures).encode("utf-8")
    from omnicert.report.pdf import render_pdf

    return render_pdf(content, figures, timestamp=epoch)


def render_bytes(
    document: Mapping[str, Any], kind: str, *, generated: _dt.datetime | None = None
) -> bytes:
    """Render the report of ``document`` to bytes, ``kind`` being ``"html"`` or ``"pdf"``."""
    from omnicert.report.figures import render_figures

    if kind not in ("html", "pdf"):
        raise ValueError(f"unknown report kind {kind!r} (allowed: html, pdf)")
    output = CheckOutput.from_dict(_check_document(document))
    figures = render_figures(output, narrow=kind == "html")
    return _render(output, kind, figures, _epoch(generated))


def render_reports(
    document: Mapping[str, Any],
    paths: Sequence[str | Path],
    *,
    generated: _dt.datetime | None = None,
) -> list[Path]:
    """Render ``document`` to every path (format from each suffix), drawing the figures once.

    Every report is rendered in memory before any file is written; each file is then written
    atomically.  Returns the paths written.

    Raises
    ------
    InputError
        For an unknown suffix or a document that is not a result.
    """
    from omnicert.files import write_atomic
    from omnicert.report.figures import render_figures

    kinds = [report_format(p) for p in paths]
    output = CheckOutput.from_dict(_check_document(document))
    epoch = _epoch(generated)
    figures = render_figures(output, narrow="html" in kinds)
    rendered = [_render(output, kind, figures, epoch) for kind in kinds]
    out = []
    for path, payload in zip(paths, rendered, strict=True):
        write_atomic(path, payload)
        out.append(Path(path))
    return out


def render_report(
    document: Mapping[str, Any], path: str | Path, *, generated: _dt.datetime | None = None
) -> Path:
    """Render the stability report of ``document`` to ``path`` (``.html`` or ``.pdf``).

    Parameters
    ----------
    document
        ``CheckResult.to_json()`` plus ``"figure_data"`` (from ``pipeline.figure_data``), or
        a result read back with :func:`read_result`.  Without figure data the figures say
        "not run".
    path
        The file to write; the suffix chooses the format.
    generated
        The date shown in the header (default: SOURCE_DATE_EPOCH, else now).

    Returns
    -------
    Path
        ``path``.
    """
    return render_reports(document, [path], generated=generated)[0]
