"""The report commands of the CLI: check --report, --figure-data, omnicert report."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from omnicert.cli import main
from support import EXAMPLE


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
