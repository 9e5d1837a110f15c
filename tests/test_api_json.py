"""``to_dict()`` is the JSON object, ``to_json()`` its text; ``spec`` in it is an object.

As in pandas, pydantic and the standard library: ``to_json`` returns a string (``indent`` as
for ``json.dumps``), ``to_dict`` the plain data (docs/howto/notebook.md#json).  The expected
``spec`` is written from certificates/paper-table1/gains.yaml with the loader's defaults
(docs/input.md), every number as its decimal text.
"""

from __future__ import annotations

import contextlib
import io
import json

import omnicert
from omnicert.analyses.records import AnalysisResult, LmiRecord, Status
from omnicert.certificate import ClaimKind, CoveredClaim
from omnicert.cli import main
from omnicert.errors import InputError, InputWarning
from support import EXAMPLE

DIAG = {
    "K1": [["200", "0", "0"], ["0", "200", "0"], ["0", "0", "200"]],
    "K2": [["200", "0", "0"], ["0", "200", "0"], ["0", "0", "100"]],
    "R": [["200", "0", "0"], ["0", "200", "0"], ["0", "0", "30"]],
}
PAPER_SPEC = {
    "name": "paper-table1",
    "robot": {
        "mass": "9.58",
        "yaw_inertia": "0.17",
        "wheel_inertia": "0.52",
        "wheel_radius": "0.03812",
        "wheel_distance": "0.1877",
        "wheel_angle_deg": "30",
    },
    "gains": DIAG,
    "trajectory": {
        "type": "circle",
        "radius": "0.5",
        "center": ["0", "0"],
        "angular_rate": "0.5",
        "phase": "0",
        "heading": "tangent",
    },
    "initial_state": {"pose": ["0", "0", "1.5"], "velocity": ["0", "0", "0"]},
    "requirements": {"min_decay_rate": "0"},
}


def test_check_result_to_dict_and_to_json():
    result = omnicert.check(EXAMPLE, analyses="closed_form_paper")
    doc = result.to_dict()
    assert isinstance(doc, dict) and doc["schema_version"] == 2
    assert doc["spec"] == PAPER_SPEC
    text = result.to_json()
    assert isinstance(text, str) and "\n" not in text
    assert json.loads(text) == doc
    indented = result.to_json(indent=2)
    assert indented.startswith('{\n  "schema_version": 2,\n  "omnicert_version": ')
    assert json.loads(indented) == doc


def test_the_command_line_prints_the_same_spec_object():
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["check", str(EXAMPLE), "--analyses", "closed_form_paper", "--format", "json"])
    assert code == 3  # the paper's closed form alone is not sound: nothing certifies
    assert json.loads(out.getvalue())["spec"] == PAPER_SPEC


def test_analysis_result_and_covered_claim():
    a = AnalysisResult(
        "lmi", True, Status.CERTIFIED, "why", "m", LmiRecord.from_dict({"decay_rate": 0.25})
    )
    expected = {"decay_rate": 0.25, "sound": True, "status": "certified", "reason": "why"}
    assert a.to_dict() == expected
    assert a.to_json() == (
        '{"decay_rate": 0.25, "sound": true, "status": "certified", "reason": "why"}'
    )
    c = CoveredClaim(ClaimKind.RATE, "claim", "common", "rate 0.1 1/s on Ω")
    assert c.to_dict() == {
        "claim": "rate", "proof": "claim", "method": "common", "text": "rate 0.1 1/s on Ω"
    }  # fmt: skip
    assert json.loads(c.to_json()) == c.to_dict()


def test_input_error_and_warning():
    e = InputError("g.yaml", 5, 9, "robot.mass", "must be > 0, got -9.58", "allowed: > 0")
    expected = {
        "file": "g.yaml",
        "line": 5,
        "column": 9,
        "field": "robot.mass",
        "message": "must be > 0, got -9.58",
        "allowed": "allowed: > 0",
        "suggestion": None,
    }
    assert e.to_dict() == expected
    assert json.loads(e.to_json(indent=2)) == expected
    w = InputWarning("g.yaml", 8, 17, "robot.wheel_radius", "looks like millimetres", "plausible")
    assert w.to_dict()["message"] == "looks like millimetres"
    assert json.loads(w.to_json()) == w.to_dict()
