"""The files ``omnicert tune`` writes: the tuned gains.yaml, the HTML report, the convergence SVG.

Pure functions from results to text; :mod:`omnicert.tune.run` writes them atomically.

- :func:`tuned_yaml` edits only the gain nodes of the user's file in ruamel.yaml round-trip
  mode, so comments, key order and flow style stay; every entry is the exact decimal that was
  proved.
- :func:`render_html` fills ``templates/tune.html.j2`` (Jinja2, autoescape on); only the SVG,
  drawn from numbers and fixed labels, is inserted as markup.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from typing import Any, TypeVar

from omnicert.analyses.records import (
    ClosedFormCorrectedRecord,
    LinearisedRecord,
    LmiRecord,
    Record,
    SimulationRecord,
    Status,
)
from omnicert.pipeline.result import CheckResult
from omnicert.tune.search import Evaluation
from omnicert.tune.space import GAIN_NAMES

__all__ = ["convergence_svg", "render_html", "summary", "tuned_yaml"]


def _is_diagonal(m: Sequence[Sequence[str]]) -> bool:
    return all(m[i][j] in ("0", "-0") for i in range(3) for j in range(3) if i != j)


def _yaml_number(text: str) -> Any:
    """An int or a float whose shortest repr is ``text`` (so YAML holds that decimal)."""
    if "." not in text:
        return int(text)
    value = float(text)
    if repr(value) != text and f"{value:f}".rstrip("0") != text:
        raise ValueError(f"{text} does not round-trip as a float")  # pragma: no cover
    return value


def tuned_yaml(original: str, gains: Mapping[str, Sequence[Sequence[str]]]) -> str:
    """The user's gains.yaml text with its gains replaced by ``gains`` (decimal text).

    A diagonal gain written as a list of three stays a list of three; a full gain, or a
    diagonal one that became full, is written as a flow-style 3x3 list.  Everything else
    (comments, order, other sections) is kept as the user wrote it, but for a comment on the
    ``gains:`` line, which spoke of the input's gains: it says they were tuned, and quotes it.
    """
    from ruamel.yaml import YAML
    from ruamel.yaml.comments import CommentedSeq

    yaml = YAML(typ="rt")
    yaml.preserve_quotes = True
    yaml.width = 120
    doc = yaml.load(original)
    node = doc["gains"]
    # A comment on the gains: line spoke of the input's gains ("# Table 1", "# hand-picked"):
    # it now says that they were tuned, and what it said of those.
    token = node.ca.comment[0] if node.ca.comment else None
    said = str(getattr(token, "value", "")).strip().lstrip("#").strip()
    if token is not None and said and "\n" not in said:
        token.value = f"# tuned by omnicert tune (the input's: {said})\n"
    for name in GAIN_NAMES:
        m = gains[name]
        old = node.get(name)
        if _is_diagonal(m):
            new_items = [_yaml_number(m[i][i]) for i in range(3)]
            if isinstance(old, CommentedSeq) and len(old) == 3 and not isinstance(old[0], list):
                for i in range(3):
                    old[i] = new_items[i]
                continue
            seq = CommentedSeq(new_items)
        else:
            rows = []
            for i in range(3):
                row = CommentedSeq([_yaml_number(v) for v in m[i]])
                row.fa.set_flow_style()
                rows.append(row)
            seq = CommentedSeq(rows)
        seq.fa.set_flow_style()
        node[name] = seq
    out = io.StringIO()
    yaml.dump(doc, out)
    return out.getvalue()


R = TypeVar("R", bound=Record)


def _fmt(x: Any, digits: int = 4) -> str:
    if x is None:
        return "–"
    if isinstance(x, list):
        return _fmt(max(x), digits) if x else "–"
    return f"{float(x):.{digits}g}"


def summary(result: CheckResult) -> dict[str, Any]:
    """The numbers the report compares, from a full check (JSON-ready, docs/verdicts.md#json)."""
    from omnicert.analyses.robust import RobustRecord

    sound = [
        a
        for a in (result.analysis("lmi"), result.analysis("closed_form_corrected"))
        if a is not None and isinstance(a.record, LmiRecord | ClosedFormCorrectedRecord)
    ]
    rates = [
        a.record.decay_rate
        for a in sound
        if a.status is Status.CERTIFIED
        and isinstance(a.record, LmiRecord | ClosedFormCorrectedRecord)
    ]
    margins = [
        a.record.speed_margin
        for a in sound
        if isinstance(a.record, LmiRecord | ClosedFormCorrectedRecord)
        and a.record.speed_margin is not None
    ]
    lmi = _record(result, "lmi", LmiRecord)
    sim = _record(result, "simulation", SimulationRecord)
    lin = _record(result, "linearised", LinearisedRecord)
    robust = _record(result, "robust", RobustRecord)
    rob = result.analysis("robust")
    certified_box = rob is not None and rob.status is Status.CERTIFIED
    cc = robust.cross_check if robust is not None else None
    return {
        "verdict": result.verdict.kind.value,
        "certified_rate": max((r for r in rates if r is not None), default=None),
        "speed_margin": max((m for m in margins if m is not None), default=None),
        "certified_torque": _listed(lmi.certified_peak_wheel_torque if lmi else None),
        "simulated_peak_torque": _listed(sim.peak_wheel_torque if sim else None),
        "final_error": sim.final_error if sim else None,
        "true_rate": lin.decay_rate if lin else None,
        "robust_position": robust.position_bound if robust and certified_box else None,
        "robust_simulated": cc.worst_position_error if cc is not None else None,
    }


def _record(result: CheckResult, name: str, kind: type[R]) -> R | None:
    """The record of analysis ``name`` when it is one of ``kind``."""
    a = result.analysis(name)
    return a.record if a is not None and isinstance(a.record, kind) else None


def _listed(values: tuple[float | None, ...] | None) -> list[float | None] | None:
    return list(values) if values is not None else None


_ROWS = (
    ("verdict", "verdict"),
    ("certified decay rate α [1/s]", "certified_rate"),
    ("certified speed margin [×]", "speed_margin"),
    ("certified wheel-torque bound [N m]", "certified_torque"),
    ("simulated peak wheel torque [N m]", "simulated_peak_torque"),
    ("simulated final error ‖e(T)‖ [SI]", "final_error"),
    ("linearised (true) rate [1/s]", "true_rate"),
    ("certified ‖(e11, e12)‖∞ over the plant box [m]", "robust_position"),
    ("simulated worst ‖(e11, e12)‖ of the plant box [m]", "robust_simulated"),
)


def _gain_text(m: Sequence[Sequence[str]]) -> str:
    if _is_diagonal(m):
        return "[" + ", ".join(m[i][i] for i in range(3)) + "]"
    return "[" + ", ".join("[" + ", ".join(row) + "]" for row in m) + "]"


def render_html(
    context: Mapping[str, Any],
    start: Mapping[str, Any],
    tuned: Mapping[str, Any],
    start_gains: Mapping[str, Sequence[Sequence[str]]],
    tuned_gains: Mapping[str, Sequence[Sequence[str]]],
    svg: str,
) -> str:
    """The HTML report: start and tuned results and gains side by side, and the convergence.

    ``start`` and ``tuned`` are :func:`summary` dicts; ``context`` holds name, objective, unit,
    structure, method, seed, evaluations, scoring, start_path and certificate.
    """
    import jinja2
    import markupsafe

    env = jinja2.Environment(
        loader=jinja2.PackageLoader("omnicert.tune", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    rows = []
    for label, key in _ROWS:
        cells = [s[key] if key == "verdict" else _fmt(s[key]) for s in (start, tuned)]
        rows.append({"label": label, "cells": cells, "verdict": key == "verdict"})
    gains = [
        {"name": n, "start": _gain_text(start_gains[n]), "tuned": _gain_text(tuned_gains[n])}
        for n in GAIN_NAMES
    ]
    # The SVG is drawn from numbers and fixed labels only (never user text): safe markup.
    markup = markupsafe.Markup(svg)
    return env.get_template("tune.html.j2").render(**context, rows=rows, gains=gains, svg=markup)


def convergence_svg(
    history: Sequence[Evaluation],
    objective: str,
    tuned_value: float | None,
    baseline: Sequence[Evaluation] | None = None,
    minimise: bool = False,
) -> str:
    """The convergence plot: best certified objective so far against evaluations (SVG).

    ``minimise``: the objective is a bound, smaller is better (``tracking_accuracy``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def best_so_far(h: Sequence[Evaluation]) -> tuple[list[int], list[float | None]]:
        xs, ys, best = [], [], None
        for e in h:
            improves = best is None or (
                e.value is not None and (e.value < best if minimise else e.value > best)
            )
            if e.certified and e.value is not None and improves:
                best = e.value
            xs.append(e.index + 1)
            ys.append(best)
        return xs, ys

    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    try:
        xs, ys = best_so_far(history)
        ax.step(
            xs,
            [float("nan") if y is None else y for y in ys],
            where="post",
            label="best certified (search scoring)",
        )
        pts = [(e.index + 1, e.value) for e in history if e.certified and e.value is not None]
        if pts:
            ax.plot(*zip(*pts, strict=True), ".", alpha=0.5, label="certified candidates")
        if baseline:
            bx, by = best_so_far(baseline)
            ax.step(
                bx,
                [float("nan") if y is None else y for y in by],
                where="post",
                linestyle="--",
                label="random search",
            )
        if tuned_value is not None:
            ax.axhline(tuned_value, color="green", linestyle=":", label="tuned (full check)")
        ax.set_xlabel("evaluations (pipeline calls)")
        ax.set_ylabel(objective)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
        fig.tight_layout()
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None})
        return buf.getvalue()
    finally:
        plt.close(fig)
