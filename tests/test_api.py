"""The Python API (``omnicert.load``, ``check``, ``verify``, ``sweep``; docs/api.md#python-api).

Cheap cases only: the paper's case with the closed forms (no solver), the straight line of
``support.LINE_YAML`` under the verdict plan (its LMI certifies by the quick test, without a
solve), and a 2-point sweep of the paper's circle.  Expected values are the paper's and the
errata's hand numbers (docs/paper-errata.md#table-1), file hashes computed here, and the
command line's answer for the same input.
"""

from __future__ import annotations

import hashlib
import html.parser
import json
import math
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

import omnicert
from omnicert import api
from omnicert.cli import main
from omnicert.core.spec import Spec
from omnicert.errors import InputError
from support import EXAMPLE, LINE_YAML, PAPER_DATA, ROOT

CERTIFICATE = ROOT / "certificates" / "paper-table1" / "certificate.json"

#: The example file's content as a notebook would type it: plain floats and ints.
PAPER_PLAIN: dict[str, Any] = {
    "name": "paper-table1",
    "robot": {
        "mass": 9.58,
        "yaw_inertia": 0.17,
        "wheel_inertia": 0.52,
        "wheel_radius": 0.03812,
        "wheel_distance": 0.1877,
        "wheel_angle_deg": 30,
    },
    "gains": {"K1": [200, 200, 200], "K2": [200, 200, 100], "R": [200, 200, 30]},
    "trajectory": {
        "type": "circle",
        "radius": 0.5,
        "center": [0, 0],
        "angular_rate": 0.5,
        "heading": "tangent",
    },
    "initial_state": {"pose": [0, 0, 1.5], "velocity": [0, 0, 0]},
    "requirements": {"min_decay_rate": 0.0},
}


@pytest.fixture(scope="module")
def line_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("line") / "line.yaml"
    path.write_text(LINE_YAML)
    return path


@pytest.fixture(scope="module")
def closed_forms() -> api.CheckResult:
    return omnicert.check(EXAMPLE, analyses="closed_form")


def _no_timing(doc: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in doc.items() if k not in ("timings", "input")}


# ---- load -----------------------------------------------------------------------------------


def test_load_a_path_names_the_file_and_its_hash() -> None:
    spec = omnicert.load(EXAMPLE)
    assert isinstance(spec, Spec)
    assert spec.name == "paper-table1"
    assert spec.source.sha256 == hashlib.sha256(EXAMPLE.read_bytes()).hexdigest()
    assert Path(spec.source.path).resolve() == EXAMPLE.resolve()
    assert omnicert.load(str(EXAMPLE)).source.sha256 == spec.source.sha256


def test_load_a_mapping_takes_floats_as_their_decimal_text() -> None:
    spec = omnicert.load(PAPER_PLAIN)
    assert spec.source.path == "<data>"
    # 0.03812 is 1906/50000 exactly, not the binary double nearest to it.
    assert spec.robot.wheel_radius == Fraction(1906, 50000)
    assert spec.robot.mass == Fraction("9.58")
    # The same numbers as the file: the model constants of docs/paper-errata.md#table-1.
    from_file = omnicert.load(EXAMPLE)
    for name in ("a", "d1", "d3"):
        assert getattr(spec.robot, name) == getattr(from_file.robot, name)
    assert float(spec.robot.a) == pytest.approx(536.771, rel=1e-6)
    assert float(spec.robot.d3) == pytest.approx(37.992, abs=5e-4)
    # Exact data (support.PAPER_DATA holds Fractions) gives the same spec, and the same digest
    # as the floats only if the data are the same: a changed number changes it.
    assert omnicert.load(PAPER_DATA).robot == spec.robot
    other = json.loads(json.dumps(PAPER_PLAIN))
    other["robot"]["mass"] = 9.59
    assert omnicert.load(other).source.sha256 != spec.source.sha256
    assert omnicert.load(dict(PAPER_PLAIN)).source.sha256 == spec.source.sha256


def test_load_a_spec_returns_it() -> None:
    spec = omnicert.load(EXAMPLE)
    assert omnicert.load(spec) is spec


def test_load_an_invalid_mapping_names_the_field() -> None:
    bad = json.loads(json.dumps(PAPER_PLAIN))
    bad["robot"]["mass"] = -9.58
    with pytest.raises(InputError) as exc:
        omnicert.load(bad)
    assert "robot.mass" in str(exc.value) and "must be > 0" in str(exc.value)


def test_load_a_missing_file_is_an_input_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="no such file"):
        omnicert.load(tmp_path / "missing.yaml")


# ---- check ----------------------------------------------------------------------------------


def test_check_gives_the_command_lines_answer(
    closed_forms: api.CheckResult, capsys: pytest.CaptureFixture[str]
) -> None:
    assert isinstance(closed_forms, api.CheckResult)
    assert closed_forms.verdict.kind.value == "certified" and closed_forms.exit_code == 0
    code = main(["check", str(EXAMPLE), "--analyses", "closed_form", "--format", "json"])
    cli = json.loads(capsys.readouterr().out)
    assert code == 0
    assert _no_timing(cli) == _no_timing(json.loads(json.dumps(closed_forms.to_dict())))


def test_check_takes_a_path_a_mapping_or_a_spec_alike(closed_forms: api.CheckResult) -> None:
    doc = closed_forms.to_dict()
    # The paper's printed bound (23) at Table 1: 0.242189 (docs/paper-errata.md#table-1).
    assert doc["analyses"]["closed_form_paper"]["eq23_bound"] == pytest.approx(0.242189, 1e-6)
    assert doc["analyses"]["closed_form_corrected"]["verified"] == "exact"
    from_spec = omnicert.check(omnicert.load(EXAMPLE), ["closed_form"])
    from_data = omnicert.check(PAPER_PLAIN, "closed_form")
    for other in (from_spec, from_data):
        assert other.verdict == closed_forms.verdict
        assert other.to_dict()["analyses"] == doc["analyses"]
    assert from_data.to_dict()["input"]["path"] == "<data>"


def test_check_names_the_analyses_it_did_not_run(closed_forms: api.CheckResult) -> None:
    for name in ("linearised", "lmi", "robust", "simulation"):
        record = closed_forms.analysis(name)
        assert record is not None and record.status.value == "skipped"
        assert record.reason == "not requested"
    with pytest.raises(ValueError, match="unknown analysis 'nope'"):
        omnicert.check(EXAMPLE, "nope")


def test_check_with_the_verdict_plan(line_file: Path) -> None:
    result = omnicert.check(line_file, plan="verdict")
    assert result.verdict.kind.value == "certified"
    assert result.to_dict()["plan"] == "verdict"
    assert result.analysis("simulation").status.value == "skipped"


def test_the_notebook_card_shows_the_verdict_and_escapes_the_name(
    closed_forms: api.CheckResult,
) -> None:
    card = closed_forms._repr_html_()
    assert "CERTIFIED" in card and "(exit 0)" in card and "paper-table1" in card
    data = json.loads(json.dumps(PAPER_PLAIN))
    data["name"] = "<b>x</b>"
    hostile = omnicert.check(data, "closed_form")._repr_html_()
    assert "<b>x</b>" not in hostile and "&lt;b&gt;x&lt;/b&gt;" in hostile


# ---- report and certificate -----------------------------------------------------------------


class _Text(html.parser.HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.text: list[str] = []

    def handle_data(self, data: str) -> None:
        self.text.append(data)


def test_report_writes_the_html_report(closed_forms: api.CheckResult, tmp_path: Path) -> None:
    out = tmp_path / "paper.html"
    closed_forms.report(out)
    page = out.read_text(encoding="utf-8")
    assert page.lstrip().lower().startswith("<!doctype html")
    parser = _Text()
    parser.feed(page)
    text = " ".join(" ".join(parser.text).split())
    assert "paper-table1" in text and "CERTIFIED" in text.upper()
    assert "not run" in text  # the LMI, the Floquet check and the simulation did not run
    assert list(tmp_path.iterdir()) == [out]


def test_write_certificate_writes_a_file_that_verify_accepts(line_file: Path, tmp_path: Path):
    # The line's LMI certifies by its quick test (no solve): a common-P file, re-proved here.
    result = omnicert.check(line_file, "lmi", plan="verdict")
    assert result.analysis("lmi").status.value == "certified"
    path = tmp_path / "certificate.json"
    made = result.write_certificate(path)
    assert made.analysis == "lmi" and made.note == ""
    assert json.loads(path.read_text()) == made.document
    checked = omnicert.verify(path, line_file)
    assert checked.valid, checked.reason
    assert {c.kind.value for c in checked.covered} >= {"rate", "region"}
    assert omnicert.verify(made.document).valid  # the JSON object, without the spec


def test_write_certificate_without_an_lmi_certificate_writes_nothing(
    closed_forms: api.CheckResult, tmp_path: Path
) -> None:
    path = tmp_path / "certificate.json"
    made = api.write_certificate(closed_forms, path)
    assert made.document is None and made.analysis is None
    assert "no LMI certificate" in made.note
    assert not path.exists()


# ---- verify ---------------------------------------------------------------------------------


def test_verify_the_committed_certificate() -> None:
    assert omnicert.verify(CERTIFICATE).valid
    result = omnicert.verify(CERTIFICATE, EXAMPLE)
    assert result.valid, result.reason
    kinds = {c.kind.value for c in result.covered}
    assert {"rate", "region", "torque", "speed_margin"} <= kinds


def test_verify_rejects_another_case_and_a_changed_claim(tmp_path: Path) -> None:
    other = tmp_path / "gains.yaml"
    other.write_text(EXAMPLE.read_text().replace("angular_rate: 0.5 ", "angular_rate: 0.6 "))
    assert "angular_rate: 0.6 " in other.read_text()
    assert not omnicert.verify(CERTIFICATE, other).valid
    doc = json.loads(CERTIFICATE.read_text())
    rate = Fraction(doc["claim"]["decay_rate"])
    # The true (linearised) rate of the case is 0.20700 1/s: 0.21 is not provable.
    assert rate < Fraction(207, 1000)
    doc["claim"]["decay_rate"] = "21/100"
    result = omnicert.verify(doc)
    assert not result.valid and "claim.decay_rate" in result.reason


# ---- sweep ----------------------------------------------------------------------------------


def test_sweep_a_two_point_grid(tmp_path: Path) -> None:
    table = omnicert.sweep(EXAMPLE, ["trajectory.angular_rate=0.5,3"])
    assert list(table["point"]) == [0, 1]
    assert list(table["trajectory.angular_rate"]) == [0.5, 3.0]
    assert list(table["trajectory.angular_rate_exact"]) == ["0.5", "3"]
    # The closed forms of the grid, by the errata's hand values: the printed bound (23) does not
    # depend on the speed; the exact pointwise test holds below w = 1.69931 rad/s only; the
    # reference's speed norm is ρ·w·√(1 + 1/ρ²) for ρ = 0.5 m.
    assert list(table["paper_eq23_bound"].round(6)) == [0.242189, 0.242189]
    assert list(table["pointwise_holds"]) == [True, False]
    for w, norm in zip((0.5, 3.0), table["max_speed_norm"], strict=True):
        assert norm == pytest.approx(w * math.sqrt(0.25 + 1), rel=1e-12)
    # Each row's verdict is check's for that point (the verdict metric is a plan, not a rule).
    for w, verdict, code in zip((0.5, 3), table["verdict"], table["exit_code"], strict=True):
        text = EXAMPLE.read_text().replace("angular_rate: 0.5 ", f"angular_rate: {w} ")
        path = tmp_path / f"w{w}.yaml"
        path.write_text(text)
        result = omnicert.check(path, plan="verdict")
        assert (verdict, code) == (result.verdict.kind.value, result.exit_code)
    # The mapping form of the axes is the same sweep.
    mapped = omnicert.sweep(EXAMPLE, {"trajectory.angular_rate": "0.5,3"})
    keep = [c for c in table.columns if c not in ("seconds", "cpu_seconds", "lmi_seconds")]
    assert mapped[keep].equals(table[keep])


def test_sweep_with_an_output_folder_keeps_its_files(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    table = omnicert.sweep(EXAMPLE, ["requirements.min_decay_rate=0,5"], output=out)
    # A required rate of 5 1/s is above the true 0.207 1/s: refuted; 0 is certified.
    assert list(table["verdict"]) == ["certified", "refuted"]
    assert list(table["exit_code"]) == [0, 1]
    names = {p.name for p in out.iterdir()}
    assert {"rows.jsonl", "rows.parquet", "rows.csv", "sweep.json", "report.html"} <= names
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["state"] == "complete" and meta["summary"]["exit_code"] == 1


def test_sweep_refuses_an_invalid_point_before_any_work(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    with pytest.raises(InputError, match=r"robot\.mass"):
        omnicert.sweep(EXAMPLE, ["robot.mass=9.58,-1"], output=out)
    assert not out.exists()
