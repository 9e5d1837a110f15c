"""Speed work changes no answer.

The benchmarked cases (cheap versions, tests/speed_cases.py) were computed with the code
before the change (tests/data/speed_before.json, recorded from the commit it names with
``PYTHONPATH=<that tree>/src python tests/speed_cases.py --record ...``) and are recomputed
here with the current code.  They must agree by tests/compare.py's rules:

- verdicts, exit codes, statuses, methods, qualifiers and every other string or integer
  exactly (numbers printed inside reasons within the tolerance below);
- every float within 1 % relative (``SOLVER_REL``: about ten steps of the LMI's 2⁻¹⁰ rate
  grid) with the 1e-9 noise floor; the closed forms, Floquet rates and simulations agree to
  far better;
- speed margins (and the numbers printed in reasons, which include them) within 2 %: the
  speed-factor grid is 100^(i/2¹⁰), 0.45 % a step, so 1 % is only two steps, and the
  bisection on it ends a few steps apart when a solve at the edge of feasibility answers
  differently (the 1.5 rad/s point of ``sweep_full``: ×5.598 before, ×5.674 after, three steps);
- not compared: timings, versions, the number of solves, and the float Lyapunov matrices
  (``ACROSS_RELEASES_IGNORED``).  The same problems written another way (cvxpy's
  parametrised canonicalisation, the direct conic form) reach Clarabel with the last bits of
  their data different: the solutions agree to about 1e-9 relative, and a problem at the edge
  of infeasibility may be reported ``infeasible`` where it was ``infeasible_inaccurate`` (both
  a failed solve), which changes how many solves a search takes, never which grid point it
  ends on.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import Any

import pytest

from compare import ACROSS_RELEASES_IGNORED, SOLVER_REL, Tolerance, differences
from omnicert.pipeline.result import upgrade_result
from speed_cases import cases

BEFORE = Path(__file__).parent / "data" / "speed_before.json"
#: The sweep's robust columns came after the record (null on these cases, which have no plant:).
NEW_COLUMNS = {
    "robust_decay_rate",
    "robust_position_error_mm",
    "robust_heading_error_deg",
    "robust_conservatism_ratio",
}
IGNORED = ACROSS_RELEASES_IGNORED | {"lmi_solves"} | NEW_COLUMNS
#: Speed margins: a few steps of the speed-factor grid (module docstring).
RULES = {pattern: Tolerance(rel=2 * SOLVER_REL) for pattern in ("*speed_margin", "*reason*")}


@pytest.fixture(scope="module")
def before() -> dict[str, Any]:
    # The record holds results of output schema 1 (spec as JSON text): read in today's form, so
    # that the comparison is of answers, not of the format (docs/verdicts.md#json-versions).
    doc: dict[str, Any] = json.loads(BEFORE.read_text())
    return {
        k: upgrade_result(v) if isinstance(v, dict) and v.get("schema_version") == 1 else v
        for k, v in doc.items()
    }


@pytest.mark.parametrize(
    "name",
    ["paper_full", "paper_closed_form", "waypoints", "fast_circle", "sweep_verdict", "sweep_full"],
)
def test_benchmarked_case_gives_the_answer_it_gave_before(
    name: str, before: dict[str, Any], tmp_path: Path
) -> None:
    now = json.loads(json.dumps(cases(tmp_path)[name](), default=str))
    diff = differences(before[name], now, rules=RULES, ignore=IGNORED)
    assert not diff, f"{name} changed:\n" + "\n".join(diff)


def test_the_record_comes_from_the_code_before_the_change(before: dict[str, Any]) -> None:
    commit = before["recorded_from"]["commit"]
    assert len(commit) == 40 and all(c in "0123456789abcdef" for c in commit)
    root = Path(__file__).resolve().parents[1]
    if not (root / ".git").exists():
        pytest.skip("not a git checkout")
    out = subprocess.run(
        ["git", "merge-base", "--is-ancestor", commit, "HEAD"], cwd=root, check=False
    )
    assert out.returncode in (0, 128), "the record's commit is not an ancestor of HEAD"
