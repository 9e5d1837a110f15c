"""Report fixtures: the committed example result, and live results of variants of the example.

The example is rendered from the committed ``reports/paper-table1.json`` (no solving; a test in
``test_report_committed.py`` keeps that JSON honest).  Variants are real ``check`` runs of a
copy of the example file with one change, restricted to the analyses they need so that the
folder stays fast: the refuted case runs the closed forms and the simulation, the hostile-name
case the closed forms only.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest
from report_support import COMMITTED, GENERATED, HOSTILE_NAME, run_case, variant_file

from omnicert.report import ReportOrigin, made_by, read_result, render_bytes
from omnicert.report.figures import RenderedFigure, render_figures


@pytest.fixture(scope="session")
def example_doc() -> dict[str, Any]:
    """The committed result, marked as ``omnicert report`` (and regenerate.py) renders it."""
    return made_by(read_result(COMMITTED), ReportOrigin.SAVED_RESULT)


@pytest.fixture(scope="session")
def refuted_doc(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The example with a 5 N m torque limit: the simulated peak 8.08 N m refutes it.

    The LMI and the linearised check are not run (they would add seconds of solving and
    25 speeds of curves); their figures say "not run".
    """
    path = variant_file(
        tmp_path_factory.mktemp("refuted"), "torque-limit-5", "limits:\n  wheel_torque: 5\n"
    )
    doc = run_case(path, ("closed_form", "simulation"))
    assert doc["verdict"] == "refuted"
    return doc


@pytest.fixture(scope="session")
def hostile_doc(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The example under a name full of HTML and Typst markup (closed forms only)."""
    quoted = "'" + HOSTILE_NAME.replace("'", "''") + "'"
    path = variant_file(tmp_path_factory.mktemp("hostile"), quoted)
    doc = run_case(path, ("closed_form",))
    assert doc["name"] == HOSTILE_NAME
    return doc


@pytest.fixture(scope="session")
def rendered(request: pytest.FixtureRequest) -> Callable[[str, str], bytes]:
    """``rendered(case, kind)``: the report of ``<case>_doc`` as bytes, rendered once a session."""
    cache: dict[tuple[str, str], bytes] = {}

    def get(case: str, kind: str) -> bytes:
        if (case, kind) not in cache:
            doc = request.getfixturevalue(f"{case}_doc")
            cache[case, kind] = render_bytes(doc, kind, generated=GENERATED)
        return cache[case, kind]

    return get


@pytest.fixture(scope="session")
def example_figures(example_doc: dict[str, Any]) -> tuple[RenderedFigure, ...]:
    return render_figures(example_doc)


@pytest.fixture
def fast_figures(
    monkeypatch: pytest.MonkeyPatch, example_figures: tuple[RenderedFigure, ...]
) -> None:
    """Reuse the example's figures (tests of file handling need not draw them again)."""
    monkeypatch.setattr(
        "omnicert.report.figures.render_figures", lambda _doc, **_kw: example_figures
    )
