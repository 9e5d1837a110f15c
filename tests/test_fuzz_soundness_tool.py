"""tools/fuzz_soundness.py: its rules flag what they must, and its draws are valid input.

The fuzz itself (random full checks, minutes) runs by hand; these tests keep its rules honest,
on hand-made check documents whose right answer is stated here.
"""

from __future__ import annotations

import json
import random
import sys
from pathlib import Path
from typing import Any

from omnicert.load import spec_from_data

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import fuzz_soundness as fz  # noqa: E402


def _doc(verdict: str = "certified", **analyses: dict[str, Any]) -> dict[str, Any]:
    base: dict[str, dict[str, Any]] = {
        "linearised": {"status": "corroborates", "decay_rate": 0.2, "error_estimate": 1e-12},
        "lmi": {"status": "certified", "local_decay_rate": 0.19},
        "closed_form_corrected": {"status": "not_certified", "verified": "none"},
        "simulation": {"status": "corroborates"},
    }
    for name, changes in analyses.items():
        base[name] = {**base[name], **changes}
    return {"verdict": verdict, "exit_code": 0, "analyses": base}


def test_a_sound_document_has_no_violation() -> None:
    assert fz.violations(_doc()) == []


def test_a_proved_rate_above_the_floquet_rate_is_flagged_whatever_the_status() -> None:
    above = {"status": "not_certified", "local_decay_rate": 0.2001}
    assert len(fz.violations(_doc("not_certified", lmi=above))) == 1
    periodic = {"periodic_local_decay_rate": 0.25}
    assert "periodic_local_decay_rate" in fz.violations(_doc(lmi=periodic))[0]


def test_the_closed_form_rate_counts_only_when_verified() -> None:
    fast = {"decay_rate": 0.3}
    assert fz.violations(_doc(closed_form_corrected=fast)) == []
    proved = {"decay_rate": 0.3, "verified": "exact", "status": "certified"}
    assert len(fz.violations(_doc(closed_form_corrected=proved))) == 1


def test_a_certified_case_that_a_simulation_refutes_is_flagged() -> None:
    refutes = {"status": "refutes", "reason": "diverges"}
    assert len(fz.violations(_doc(simulation=refutes))) == 1
    assert fz.violations(_doc("refuted", simulation=refutes)) == []


def test_an_internal_error_is_flagged() -> None:
    doc = _doc("internal_error")
    doc["exit_code"] = 4
    assert len(fz.violations(doc)) == 1


def test_the_draws_are_valid_gains_files() -> None:
    rng = random.Random(7)
    for index in range(60):
        data = json.loads(json.dumps(fz._jsonable(fz.draw(rng, index))))
        spec_from_data(data)  # raises InputError on an invalid draw
