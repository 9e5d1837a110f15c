"""The report commands of the CLI: check --report, --figure-data, omnicert report."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from omnicert.cli import main
from support import EXAMPLE


@pytest.mark.slow
def test_check_writes_both_reports_and_a_rerenderable_result(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    html, pdf, result = tmp_path / "r.html", tmp_path / "r.pdf", tmp_path / "r.json"
    args = ["check", str(EXAMPLE), "--analyses", "closed_form,simulation", "--quiet"]
    code = main([*args, "--report", str(html), "--report", str(pdf), "--output", str(result)])
    assert code == 0
    assert html.read_text().lstrip().startswith("<!DOCTYPE html>")
    assert pdf.read_bytes().startswith(b"%PDF")
    saved = json.loads(result.read_text())
    assert "figure_data" in saved and saved["verdict"] == "certified"
    err = capsys.readouterr().err
    assert f"wrote {html}" in err and f"wrote {pdf}" in err
    again = tmp_path / "again.pdf"
    assert main(["report", str(result), "-o", str(again)]) == 0
    assert again.read_bytes().startswith(b"%PDF")


def test_bad_report_suffix_fails_before_solving(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "r.docx"
    assert main(["check", str(EXAMPLE), "--report", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and ".docx" in err and "Traceback" not in err
    assert not out.exists()


def test_report_of_a_result_without_figure_data_warns(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    result = tmp_path / "r.json"
    assert (
        main(
            ["check", str(EXAMPLE), "--analyses", "closed_form", "--output", str(result), "--quiet"]
        )
        == 0
    )
    capsys.readouterr()
    out = tmp_path / "r.html"
    assert main(["report", str(result), "-o", str(out)]) == 0
    assert "no figure data" in capsys.readouterr().err
    assert out.exists()


def test_report_of_a_malformed_result_is_an_input_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    out = tmp_path / "r.html"
    assert main(["report", str(bad), "-o", str(out)]) == 2
    assert "Traceback" not in capsys.readouterr().err
    assert not out.exists()


def test_report_of_a_saved_version_1_result(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Version 1 held the spec as JSON text (docs/verdicts.md#json-versions).  The report reads
    # the input from it: a torque limit written only there is shown.
    saved = tmp_path / "r.json"
    args = ["check", str(EXAMPLE), "--analyses", "closed_form", "--output", str(saved), "--quiet"]
    assert main(args) == 0
    doc = json.loads(saved.read_text())
    assert doc["schema_version"] == 2 and isinstance(doc["spec"], dict)
    doc["spec"]["limits"] = {"wheel_torque": "17.25"}
    old = tmp_path / "v1.json"
    old.write_text(json.dumps({**doc, "schema_version": 1, "spec": json.dumps(doc["spec"])}))
    capsys.readouterr()
    out = tmp_path / "v1.html"
    assert main(["report", str(old), "-o", str(out)]) == 0
    assert "17.25 N m" in out.read_text()
    # A version the reader does not know is still refused, naming what it reads.
    doc["schema_version"] = 7
    old.write_text(json.dumps(doc))
    assert main(["report", str(old), "-o", str(out)]) == 2
    assert "schema_version: unsupported value 7" in capsys.readouterr().err


def test_upgrade_result_turns_the_spec_text_into_its_object() -> None:
    from omnicert.pipeline.result import upgrade_result

    spec = {"name": "x", "robot": {"mass": "9.58"}}
    v1 = {"schema_version": 1, "verdict": "certified", "spec": json.dumps(spec)}
    assert upgrade_result(v1) == {"schema_version": 2, "verdict": "certified", "spec": spec}
    assert v1["spec"] == json.dumps(spec)  # the argument is not changed
    assert upgrade_result({"schema_version": 1, "spec": "{not"}) == {"schema_version": 2}
    v2 = {"schema_version": 2, "spec": spec}
    assert upgrade_result(v2) == v2
