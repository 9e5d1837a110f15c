"""Running a sweep into a folder (``omnicert.sweeps.run``): the journal, resume, the exit code.

Every sweep here is a grid of the straight line of ``support.LINE_YAML`` under the verdict
metric (a few milliseconds a point, evaluated in this process by a recording executor), whose
verdicts are known without the code: a required rate of 0 is certified, one of 1 1/s is above
the line's exact eigenvalue rate 0.366 1/s and refuted.  Other verdicts are made by hand at one
point (a wrapper of ``pipeline.check``) to test the exit-code rule of docs/verdicts.md#exit-codes.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Iterator, Sequence
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

import omnicert.pipeline
from omnicert import sweeps as sweep
from omnicert.cli import main
from omnicert.errors import InputError
from omnicert.pipeline.verdict import Verdict, VerdictKind
from support import LINE_YAML

AXES = ["requirements.min_decay_rate=0,1", "trajectory.velocity[0]=0.1,0.3,0.8"]
#: Point i of AXES: the last axis varies fastest.  Requirement 1 1/s is refuted.
VERDICTS = ["certified"] * 3 + ["refuted"] * 3
TIMING = list(sweep.TIMING_COLUMNS)


class Recording:
    """An executor that evaluates every task in this process and records its points."""

    name = "recording"
    workers = 1

    def __init__(self) -> None:
        self.points: list[int] = []

    def run(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[Any]:
        for task in tasks:
            self.points += [i for i, _ in task.points]
            yield fn(task)

    def close(self) -> None:
        pass


@pytest.fixture(scope="module")
def line_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("case") / "line.yaml"
    path.write_text(LINE_YAML)
    return path


@pytest.fixture(scope="module")
def plan(line_file: Path) -> sweep.SweepPlan:
    return sweep.plan_sweep(line_file, AXES, "verdict")


def _run(plan: sweep.SweepPlan, folder: Path, **kwargs: Any) -> tuple[Any, Recording]:
    executor = Recording()
    outcome = sweep.run_sweep(plan, folder, executor=executor, report=False, **kwargs)
    return outcome, executor


def _journal(folder: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in (folder / "rows.jsonl").read_text().splitlines()]


def _table(folder: Path) -> Any:
    return sweep.read_table(folder).drop(TIMING).replace_schema_metadata(None)


@pytest.fixture(scope="module")
def complete(
    plan: sweep.SweepPlan, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, Any, Recording]:
    """The sweep run once, uninterrupted (compared with by the resume tests)."""
    folder = tmp_path_factory.mktemp("complete")
    outcome, executor = _run(plan, folder)
    return folder, outcome, executor


# ---- the exit-code rule -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("verdicts", "code"),
    [
        (["certified"], 0),
        (["certified"] * 5, 0),
        (["certified", "not_certified"], 3),
        (["not_certified"] * 2, 3),
        (["certified", "not_certified", "refuted"], 1),
        (["refuted"], 1),
        (["refuted", "certified", "internal_error"], 4),
        (["internal_error", "not_certified"], 4),
    ],
)
def test_the_exit_code_rule(verdicts: list[str], code: int) -> None:
    # docs/verdicts.md#exit-codes: 4 if a point is an internal error, else 1 if a point is
    # refuted, else 0 if every point is certified, else 3; the order of the points is no matter.
    assert sweep.sweep_exit_code(verdicts) == code
    assert sweep.sweep_exit_code(reversed(verdicts)) == code


def test_a_sweep_ends_with_the_exit_code_of_its_verdicts(complete: tuple[Path, Any, Any]):
    folder, outcome, _ = complete
    assert [r["verdict"] for r in _journal(folder)] == VERDICTS
    assert outcome.exit_code == 1
    assert dict(outcome.counts) == {
        "certified": 3,
        "not_certified": 0,
        "refuted": 3,
        "internal_error": 0,
    }
    meta = json.loads((folder / "sweep.json").read_text())
    assert meta["summary"]["exit_code"] == 1 and meta["summary"]["counts"] == outcome.counts


def _one_point_made(
    monkeypatch: pytest.MonkeyPatch, velocity: str, make: Callable[[Any], Any]
) -> None:
    """Point ``velocity`` of the grid gets ``make(result)``; the others check's result."""
    real = omnicert.pipeline.check

    def check(spec: Any, *args: Any, **kwargs: Any) -> Any:
        result = real(spec, *args, **kwargs)
        return make(result) if spec.trajectory.velocity[0] == Fraction(velocity) else result

    monkeypatch.setattr(omnicert.pipeline, "check", check)


def test_a_not_certified_point_among_certified_ones_is_exit_3(
    line_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    not_certified = Verdict(VerdictKind.NOT_CERTIFIED, ("made by hand",))
    _one_point_made(monkeypatch, "0.3", lambda r: dataclasses.replace(r, verdict=not_certified))
    certified_only = sweep.plan_sweep(line_file, AXES[1:], "verdict")
    outcome, _ = _run(certified_only, tmp_path)
    assert [r["verdict"] for r in _journal(tmp_path)] == [
        "certified",
        "not_certified",
        "certified",
    ]
    assert outcome.exit_code == 3


def test_a_point_that_cannot_be_evaluated_is_an_internal_error_row(
    plan: sweep.SweepPlan, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def explode(_result: Any) -> Any:
        raise RuntimeError("a bug at one point")

    _one_point_made(monkeypatch, "0.8", explode)
    outcome, _ = _run(plan, tmp_path)
    rows = _journal(tmp_path)
    bad = [r for r in rows if r["failure"]]
    assert [r["point"] for r in bad] == [2, 5]  # velocity 0.8 at both requirements
    assert all(r["verdict"] == "internal_error" and r["exit_code"] == 4 for r in bad)
    assert all("a bug at one point" in r["reason"] for r in bad)
    assert outcome.exit_code == 4  # above the refuted points


# ---- the journal --------------------------------------------------------------------------


def test_the_journal_holds_one_row_per_point_with_its_exact_coordinates(
    plan: sweep.SweepPlan, complete: tuple[Path, Any, Recording]
) -> None:
    folder, outcome, executor = complete
    rows = _journal(folder)
    assert sorted(executor.points) == list(range(6))
    assert sorted(r["point"] for r in rows) == list(range(6))
    requirements = ["0", "0", "0", "1", "1", "1"]
    velocities = ["0.1", "0.3", "0.8"] * 2
    for r in rows:
        i = r["point"]
        assert r["requirements.min_decay_rate_exact"] == requirements[i]
        assert r["trajectory.velocity[0]_exact"] == velocities[i]
        assert r["trajectory.velocity[0]"] == float(velocities[i])
    # The consolidated table holds the journal's rows, sorted by point.
    table = sweep.read_table(folder).to_pylist()
    assert [r["point"] for r in table] == list(range(6))
    by_point = {r["point"]: r for r in rows}
    assert [r["verdict"] for r in table] == [by_point[i]["verdict"] for i in range(6)]
    meta = json.loads((folder / "sweep.json").read_text())
    assert meta["state"] == "complete" and meta["points"] == 6
    assert meta["runs"][0]["computed"] == 6 and meta["runs"][0]["resumed_with"] == 0
    assert outcome.computed == 6
    assert not (folder / ".sweep.lock").exists()


def _copy(src: Path, dst: Path) -> Path:
    dst.mkdir()
    for p in src.iterdir():
        (dst / p.name).write_bytes(p.read_bytes())
    return dst


def test_resume_computes_only_the_points_the_journal_lacks(
    plan: sweep.SweepPlan, complete: tuple[Path, Any, Recording], tmp_path: Path
) -> None:
    folder = _copy(complete[0], tmp_path / "cut")
    journal = folder / "rows.jsonl"
    lines = journal.read_text().splitlines(keepends=True)
    kept = [lines[i] for i in (0, 2, 5)]
    lost = sorted(json.loads(line)["point"] for line in lines if line not in kept)
    journal.write_text("".join(kept))
    outcome, executor = _run(plan, folder, resume=True)
    assert sorted(executor.points) == lost and outcome.computed == 3
    assert _table(folder).equals(_table(complete[0]))
    meta = json.loads((folder / "sweep.json").read_text())
    assert [r["resumed_with"] for r in meta["runs"]] == [0, 3]
    # Resuming a complete sweep computes nothing.
    again, executor = _run(plan, folder, resume=True)
    assert executor.points == [] and again.computed == 0 and again.exit_code == 1


def test_a_cut_last_line_is_dropped_and_its_point_computed_again(
    plan: sweep.SweepPlan, complete: tuple[Path, Any, Recording], tmp_path: Path
) -> None:
    folder = _copy(complete[0], tmp_path / "cut")
    journal = folder / "rows.jsonl"
    lines = journal.read_text().splitlines(keepends=True)
    last = json.loads(lines[-1])["point"]
    journal.write_text("".join(lines[:-1]) + lines[-1][:25])  # an interrupted write
    outcome, executor = _run(plan, folder, resume=True)
    assert executor.points == [last] and outcome.computed == 1
    rows = _journal(folder)  # every line is whole JSON again, each point once
    assert sorted(r["point"] for r in rows) == list(range(6))
    assert _table(folder).equals(_table(complete[0]))


def test_the_first_row_of_a_point_wins(
    plan: sweep.SweepPlan, complete: tuple[Path, Any, Recording], tmp_path: Path
) -> None:
    folder = _copy(complete[0], tmp_path / "twice")
    journal = folder / "rows.jsonl"
    first = journal.read_text().splitlines()[0]
    row = json.loads(first)
    assert row["verdict"] == "certified"
    with journal.open("a") as fh:
        fh.write(json.dumps({**row, "verdict": "refuted", "exit_code": 1}) + "\n")
    outcome, executor = _run(plan, folder, resume=True)
    assert executor.points == []
    table = sweep.read_table(folder).to_pylist()
    assert table[row["point"]]["verdict"] == "certified" and outcome.exit_code == 1


@pytest.mark.parametrize(
    ("line", "where", "words"),
    [
        ("not json at all", "rows.jsonl:7:1", "is not a JSON row of this sweep"),
        ('{"verdict": "certified"}', "rows.jsonl:7:1", "is not a JSON row of this sweep"),
        ('{"point": 6}', "point: 6 is outside the grid", "0 to 5"),
    ],
)
def test_a_journal_line_of_another_sweep_is_an_input_error(
    plan: sweep.SweepPlan,
    complete: tuple[Path, Any, Recording],
    tmp_path: Path,
    line: str,
    where: str,
    words: str,
) -> None:
    folder = _copy(complete[0], tmp_path / "foreign")
    with (folder / "rows.jsonl").open("a") as fh:
        fh.write(line + "\n")
    with pytest.raises(InputError) as exc:
        _run(plan, folder, resume=True)
    message = str(exc.value)
    assert where in message and words in message, message


def test_a_row_with_other_coordinates_is_an_input_error(
    plan: sweep.SweepPlan, complete: tuple[Path, Any, Recording], tmp_path: Path
) -> None:
    folder = _copy(complete[0], tmp_path / "moved")
    journal = folder / "rows.jsonl"
    rows = _journal(folder)
    rows[0]["trajectory.velocity[0]_exact"] = "0.2"
    journal.write_text("".join(json.dumps(r) + "\n" for r in rows))
    with pytest.raises(InputError, match="the journal of this sweep"):
        _run(plan, folder, resume=True)


# ---- what resume refuses ------------------------------------------------------------------


def test_a_folder_holding_a_sweep_needs_resume(
    plan: sweep.SweepPlan, complete: tuple[Path, Any, Recording], tmp_path: Path
) -> None:
    folder = _copy(complete[0], tmp_path / "held")
    with pytest.raises(InputError, match="already holds a sweep"):
        _run(plan, folder)


def test_resume_refuses_another_sweep_and_a_missing_sweep_json(
    line_file: Path, complete: tuple[Path, Any, Recording], tmp_path: Path
) -> None:
    folder = _copy(complete[0], tmp_path / "other")
    other = sweep.plan_sweep(line_file, AXES[:1], "verdict")
    with pytest.raises(InputError, match="holds a different sweep"):
        _run(other, folder, resume=True)
    full = sweep.plan_sweep(line_file, AXES, "full")  # the metric is part of the sweep too
    with pytest.raises(InputError, match="holds a different sweep"):
        _run(full, folder, resume=True)
    (folder / "sweep.json").write_text("{")
    with pytest.raises(InputError, match="is missing or not JSON"):
        _run(sweep.plan_sweep(line_file, AXES, "verdict"), folder, resume=True)


# ---- interrupts and progress --------------------------------------------------------------


def test_an_interrupt_keeps_the_finished_rows_and_resume_ends_the_sweep(
    plan: sweep.SweepPlan, complete: tuple[Path, Any, Recording], tmp_path: Path
) -> None:
    seen: list[tuple[int, int]] = []

    def stop_after_two(done: int, total: int) -> None:
        seen.append((done, total))
        if done >= 2:
            raise KeyboardInterrupt

    with pytest.raises(sweep.SweepInterrupted) as exc:
        _run(plan, tmp_path, progress=stop_after_two)
    assert (exc.value.total, exc.value.folder) == (6, str(tmp_path))
    assert seen[0] == (0, 6) and 2 <= exc.value.done < 6
    assert len(_journal(tmp_path)) == exc.value.done
    meta = json.loads((tmp_path / "sweep.json").read_text())
    assert meta["state"] == "interrupted" and meta["summary"]["exit_code"] is None
    assert meta["summary"]["done"] == exc.value.done
    assert not (tmp_path / ".sweep.lock").exists()
    seen.clear()
    outcome, _ = _run(plan, tmp_path, resume=True, progress=lambda d, t: seen.append((d, t)))
    assert seen[0] == (exc.value.done, 6) and seen[-1] == (6, 6)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)
    assert outcome.computed == 6 - exc.value.done and outcome.exit_code == 1
    assert _table(tmp_path).equals(_table(complete[0]))


def test_the_command_line_exits_130_on_an_interrupt_and_resumes(
    line_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: Any
) -> None:
    # In process: the interrupt arrives through the progress callback, after two rows.
    real = sweep.run_sweep

    def interrupted(*args: Any, **kwargs: Any) -> Any:
        def progress(done: int, total: int) -> None:
            if done >= 2:
                raise KeyboardInterrupt

        return real(*args, **{**kwargs, "progress": progress})

    out = tmp_path / "out"
    argv = ["sweep", str(line_file), *[x for a in AXES for x in ("--vary", a)]]
    argv += ["-o", str(out), "--jobs", "1", "--quiet"]
    with monkeypatch.context() as mp:
        mp.setattr(sweep, "run_sweep", interrupted)
        assert main(argv) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "sweep interrupted after" in err and "of 6 points" in err
    assert f"-o {out} --resume" in err
    assert main([*argv, "--resume"]) == 1  # the refuted points
    printed = capsys.readouterr().out
    assert "EXIT 1" in printed and "3 certified, 3 refuted" in printed
