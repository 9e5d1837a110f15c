"""Fault injection: a lying SDP solver never yields CERTIFIED, a traceback or an internal error.

The hook of :mod:`omnicert.numeric.faults` makes every solve of :mod:`omnicert.numeric.sdp` lie
(status "optimal" with a wrong, random or NaN P; an exception; a stop at the iteration limit).
Each mode runs through ``check`` and ``sweep``: the LMI analysis must end "not certified" (or
"failed") with the reason, and every other analysis keeps its result.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from omnicert.cli import main
from omnicert.errors import NonFiniteValue
from omnicert.numeric import faults as testing
from omnicert.numeric.exact import dyadic_floor, round_dyadic, round_symmetric

ROOT = Path(__file__).resolve().parents[1]
GAINS = ROOT / "certificates" / "paper-table1" / "gains.yaml"
MODES = [m.value for m in testing.SolverFault]


@pytest.fixture
def cheap_case(tmp_path: Path) -> Path:
    """The paper's gains on a fast circle (2.5 rad/s) without an initial state.

    One of the cheapest LMIs (a disc S), which honestly certifies (test below), while the closed
    form does not (its pointwise test fails at this speed): any CERTIFIED here would be the LMI's.
    """
    text = GAINS.read_text().split("initial_state:")[0] + "requirements:\n  min_decay_rate: 0.0\n"
    path = tmp_path / "gains.yaml"
    path.write_text(text.replace("angular_rate: 0.5 ", "angular_rate: 2.5 "))
    return path


def test_the_case_certifies_with_an_honest_solver(cheap_case: Path) -> None:
    assert main(["check", str(cheap_case), "--analyses", "closed_form,lmi"]) == 0


def test_off_by_default() -> None:
    assert testing.active_fault() is None
    with testing.solver_fault("nan") as mode:
        assert testing.active_fault() is mode is testing.SolverFault.NAN
    assert testing.active_fault() is None


@pytest.mark.parametrize("mode", MODES)
def test_check_with_a_lying_solver_is_not_certified(
    mode: str, cheap_case: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out.json"
    with testing.solver_fault(mode):
        code = main(
            ["check", str(cheap_case), "--analyses", "lmi", "--format", "json", "-o", str(out)]
        )
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err
    assert code == 3, err
    doc = json.loads(out.read_text())
    lmi = doc["analyses"]["lmi"]
    assert lmi["status"] in ("not_certified", "failed"), lmi
    assert lmi["reason"]
    assert doc["verdict"] == "not_certified"


def test_a_nan_solution_keeps_the_other_analyses(
    cheap_case: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # The known bug: a NaN P with status "optimal" ended the whole check as "internal error:
    # cannot convert float NaN to integer" (exit 4), losing the closed forms' results.
    out = tmp_path / "out.json"
    with testing.solver_fault("nan"):
        code = main(
            [
                "check",
                str(cheap_case),
                "--analyses",
                "closed_form,lmi",
                "--format",
                "json",
                "-o",
                str(out),
            ]
        )
    assert code == 3, capsys.readouterr().err
    doc = json.loads(out.read_text())
    assert "non-finite" in doc["analyses"]["lmi"]["reason"]
    assert doc["analyses"]["lmi"]["status"] == "not_certified"
    assert doc["analyses"]["closed_form_corrected"]["status"] in ("certified", "not_certified")


@pytest.mark.parametrize("mode", MODES)
def test_sweep_with_a_lying_solver_certifies_nothing_by_lmi(
    mode: str, cheap_case: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "sweep"
    with testing.solver_fault(mode):
        code = main(
            [
                "sweep",
                str(cheap_case),
                "--vary",
                "trajectory.angular_rate=2.4,2.5",
                "-o",
                str(folder),
                "--jobs",
                "1",
                "--quiet",
            ]
        )
    assert code in (0, 3), capsys.readouterr().err
    with (folder / "rows.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2
    assert code == 3
    for row in rows:
        assert row["lmi_status"] != "certified", row
        assert row["verdict"] == "not_certified", row


@pytest.mark.parametrize("x", [float("nan"), float("inf"), -float("inf")])
def test_rounding_a_non_finite_float_is_a_clear_error(x: float) -> None:
    with pytest.raises(NonFiniteValue):
        round_dyadic(x)
    with pytest.raises(NonFiniteValue):
        dyadic_floor(x)
    M = np.eye(6)
    M[2, 3] = M[3, 2] = x
    with pytest.raises(NonFiniteValue):
        round_symmetric(M)


def _tiny_lmi() -> tuple[Any, int]:
    from omnicert.numeric.sdp import LmiProblem

    pr = LmiProblem.empty()
    X = pr.matrix(2)
    pr.minimise_trace(X, 1.0)
    pr.lmi(-np.eye(2), [(X, 0.5 * np.eye(2), np.eye(2))])  # X ⪰ I
    return pr, X


@pytest.mark.parametrize("mode", MODES)
def test_the_periodic_solver_call_lies_too(mode: str) -> None:
    # The problems whose solution the status does not judge (periodic certificates, robust
    # stages): every lie is either no solution (status says why) or a wrong one, which the
    # exact proof then rejects.
    pr, X = _tiny_lmi()
    status, x, _ = pr.solve()
    assert status == "optimal" and x is not None
    assert np.allclose(pr.value(x, X), np.eye(2), atol=1e-6)
    with testing.solver_fault(mode):
        status, x, _ = pr.solve()
    if mode in ("nan", "exception", "timeout"):
        assert x is None
        assert {"nan": "non-finite", "exception": "injected", "timeout": "user_limit"}[mode] in (
            status
        )
    else:
        assert x is not None and not np.allclose(pr.value(x, X), np.eye(2), atol=1e-3)
