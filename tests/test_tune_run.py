"""``omnicert tune`` before any search (``omnicert.tune.run``): what it refuses, and how.

Each refusal is an input error (exit 2, one line naming the file or option, and what is
allowed) raised before any candidate is scored, so none of these tests runs a search or a
check: a bad budget or objective, an objective no certified number covers (a speed margin for
a file with a ``plant:`` box, docs/verdicts.md#speed-margin), and a folder that does not hold
the run it is asked to continue.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from omnicert import tune
from omnicert.cli import main
from omnicert.errors import InputError
from omnicert.input.load import load_spec
from omnicert.tune.objective import refuse_uncovered
from support import EXAMPLE, ROOT

PAYLOAD = ROOT / "certificates" / "paper-payload" / "gains.yaml"


def options(tmp_path: Path, **changes: Any) -> tune.TuneOptions:
    fields: dict[str, Any] = {
        "file": str(EXAMPLE),
        "output": str(tmp_path / "out"),
        "progress": False,
    }
    return tune.TuneOptions(**{**fields, **changes})


def _one_line(err: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.fixture
def no_search(monkeypatch: pytest.MonkeyPatch) -> None:
    """Any search or check these refusals reach is a failure (and would take minutes)."""

    def forbidden(*_args: Any, **_kwargs: Any) -> Any:
        raise AssertionError("a refused tune must not search or check")

    monkeypatch.setattr("omnicert.tune.run.run_search", forbidden)
    monkeypatch.setattr("omnicert.pipeline.check", forbidden)


# ---- the budget and the objective ---------------------------------------------------------


@pytest.mark.parametrize("budget", [0, -3])
def test_a_budget_below_one_is_an_input_error(budget: int, tmp_path: Path, no_search: None) -> None:
    with pytest.raises(InputError) as exc:
        tune.tune(options(tmp_path, budget=budget))
    assert str(exc.value) == f"--budget: {budget} evaluations (a whole number ≥ 1)"
    assert not (tmp_path / "out").exists()


def test_a_bad_budget_through_the_command_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_search: None
) -> None:
    code = main(["tune", str(EXAMPLE), "--budget", "0", "-o", str(tmp_path / "out"), "-q"])
    assert code == 2
    captured = capsys.readouterr()
    assert _one_line(captured.err).startswith("--budget: 0 evaluations")
    assert captured.out == ""
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--maximize", "speed"], "invalid choice: 'speed'"),
        (["--budget", "many"], "invalid int value: 'many'"),
    ],
)
def test_an_unknown_objective_or_a_non_integer_budget_is_a_usage_error(
    args: list[str], words: str, tmp_path: Path, capsys: Any, no_search: None
) -> None:
    assert main(["tune", str(EXAMPLE), *args, "-o", str(tmp_path / "out"), "-q"]) == 2
    assert words in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_tracking_accuracy_without_a_plant_box_is_refused_naming_the_option(
    tmp_path: Path, no_search: None
) -> None:
    assert load_spec(EXAMPLE).plant is None  # paper-table1: no box to bound
    with pytest.raises(InputError) as exc:
        tune.tune(options(tmp_path, objective=tune.Objective.TRACKING_ACCURACY))
    message = str(exc.value)
    assert message.startswith(f"{EXAMPLE}: --maximize: tracking_accuracy needs a plant: section")
    assert message.endswith("(a plant: section, or speed_margin or decay_rate)")
    assert not (tmp_path / "out").exists()


# ---- refuse_uncovered: a speed margin for a plant: box -------------------------------------


def test_a_speed_margin_for_a_plant_box_is_refused(tmp_path: Path, no_search: None) -> None:
    assert load_spec(PAYLOAD).plant is not None  # the committed payload case: mass 9.58-14.58 kg
    with pytest.raises(InputError) as exc:
        tune.tune(options(tmp_path, file=str(PAYLOAD), objective=tune.Objective.SPEED_MARGIN))
    message = str(exc.value)
    assert message.startswith(f"{PAYLOAD}: --maximize: speed_margin: ")
    assert "plant: box" in message and message.endswith("(decay_rate)")
    assert not (tmp_path / "out").exists()  # refused before the output folder is made


def test_a_speed_margin_for_a_plant_box_through_the_command_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_search: None
) -> None:
    out = tmp_path / "out"
    code = main(["tune", str(PAYLOAD), "--maximize", "speed_margin", "-o", str(out), "-q"])
    assert code == 2
    line = _one_line(capsys.readouterr().err)
    assert line.startswith(f"{PAYLOAD}: --maximize: speed_margin") and "(decay_rate)" in line
    assert not out.exists()


def test_what_refuse_uncovered_lets_through() -> None:
    payload, paper = load_spec(PAYLOAD), load_spec(EXAMPLE)
    # The decay rate of a plant box is the robust analysis' certified number: allowed.
    refuse_uncovered(tune.Objective.DECAY_RATE, payload, str(PAYLOAD))
    # Without a plant box the nominal speed margin is certified: allowed.
    refuse_uncovered(tune.Objective.SPEED_MARGIN, paper, str(EXAMPLE))
    with pytest.raises(InputError):
        refuse_uncovered(tune.Objective.SPEED_MARGIN, payload, str(PAYLOAD))


# ---- the output folder and --resume -------------------------------------------------------


def test_resume_needs_a_journal(tmp_path: Path, no_search: None) -> None:
    with pytest.raises(InputError) as exc:
        tune.tune(options(tmp_path, resume=True))
    journal = tmp_path / "out" / "tune.json"
    assert str(exc.value) == f"{journal}: no such file to resume (a tune folder)"


def test_a_folder_with_a_journal_needs_resume(tmp_path: Path, no_search: None) -> None:
    journal = tmp_path / "out" / "tune.json"
    journal.parent.mkdir()
    journal.write_text("{}")
    with pytest.raises(InputError) as exc:
        tune.tune(options(tmp_path))
    assert str(exc.value) == f"{journal}: already exists (--resume, or another folder)"
    assert journal.read_text() == "{}"  # left as it was


def test_resume_refuses_the_journal_of_another_input(tmp_path: Path, no_search: None) -> None:
    journal = tmp_path / "out" / "tune.json"
    journal.parent.mkdir()
    journal.write_text(json.dumps({"settings": {"input_sha256": "0" * 64}, "history": []}))
    with pytest.raises(InputError) as exc:
        tune.tune(options(tmp_path, resume=True))
    message = str(exc.value)
    assert message.startswith(f"{journal}: settings.input_sha256: differs from this run")
    assert "the same input file and options" in message
