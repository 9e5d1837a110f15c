"""Issue 16: the fork-based local executor gives the table any other executor gives.

Its workers are forked from the process that makes it (they inherit its imports) and import
the analyses at their start; the rows are computed by the same task function, each point from
its own data, so the table (timing columns aside) equals the one-process table.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import warnings
from pathlib import Path
from typing import Any

import pytest

from omnicert import sweeps as sweep
from omnicert.sweeps import executors
from support import LINE_YAML as LINE

pytestmark = pytest.mark.skipif(
    "fork" not in multiprocessing.get_all_start_methods(), reason="no fork start method"
)

#: Certified and refuted (1 1/s is above every true rate) points.
AXES = ["gains.K2*=0.5,1,2", "requirements.min_decay_rate=0,0.2745,1"]


def _fork_executor(workers: int) -> executors.ForkExecutor:
    # pytest-xdist runs tests beside its own threads: forking is safe here (the workers only
    # run the task function), and Python 3.12 warns about it.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return executors.ForkExecutor(workers)


def _table(folder: Path) -> Any:
    return sweep.read_table(folder).drop(list(sweep.TIMING_COLUMNS)).replace_schema_metadata(None)


def test_fork_executor_gives_the_one_process_table(tmp_path: Path) -> None:
    path = tmp_path / "line.yaml"
    path.write_text(LINE)
    plan = sweep.plan_sweep(path, AXES)
    fork = _fork_executor(2)
    try:
        sweep.run_sweep(plan, tmp_path / "fork", executor=fork, report=False)
    finally:
        fork.close()
    sweep.run_sweep(plan, tmp_path / "serial", executor=sweep.JoblibExecutor(1), report=False)
    reference = _table(tmp_path / "serial")
    assert reference.num_rows == 9
    assert {"certified", "refuted"} <= set(reference.column("verdict").to_pylist())
    assert _table(tmp_path / "fork").equals(reference)
    meta = json.loads((tmp_path / "fork" / sweep.FILES["meta"]).read_text())
    assert meta["runs"][0]["backend"] == "fork"
    assert meta["runs"][0]["workers"] == 2


def test_local_executor_choice(monkeypatch: pytest.MonkeyPatch) -> None:
    """One worker: this process; several: forked, unless threads run (then loky)."""
    assert isinstance(sweep.local_executor(1), sweep.JoblibExecutor)
    made: list[int] = []

    class Fake:
        def __init__(self, workers: int) -> None:
            made.append(workers)

    monkeypatch.setattr(executors, "ForkExecutor", Fake)
    monkeypatch.setattr(executors.threading, "active_count", lambda: 1)
    assert isinstance(sweep.local_executor(3), Fake) and made == [3]
    monkeypatch.setattr(executors.threading, "active_count", lambda: 2)
    assert isinstance(sweep.local_executor(3), sweep.JoblibExecutor)


def test_the_plan_keeps_the_specs_it_validated(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The points evaluated in the planning process (or forked from it) start from the specs
    the plan validated: each equals what ``spec_from_data`` builds from the point's data, as
    ``check`` would; a grid above KEPT_SPECS keeps none, and its points are validated again."""
    from omnicert.sweeps import evaluate
    from omnicert.sweeps import plan as plan_module

    path = tmp_path / "line.yaml"
    path.write_text(LINE)
    plan = sweep.plan_sweep(path, AXES)
    kept = evaluate._KEPT[plan.specs_key]
    assert len(kept) == plan.size == 9
    for i in range(plan.size):
        assert kept[i] == sweep.point_spec(plan, i)
        assert kept[i].gains == sweep.point_spec(plan, i).gains
    assert kept[0] != kept[1]
    monkeypatch.setattr(plan_module, "KEPT_SPECS", 8)
    big = sweep.plan_sweep(path, AXES)
    assert big.specs_key == "" and not evaluate._KEPT
    sweep.run_sweep(big, tmp_path / "validated", executor=sweep.JoblibExecutor(1), report=False)
    sweep.run_sweep(plan, tmp_path / "kept", executor=sweep.JoblibExecutor(1), report=False)
    assert _table(tmp_path / "validated").equals(_table(tmp_path / "kept"))


def _die(task: Any) -> Any:
    os._exit(3)  # a worker killed mid-task (out of memory, a crash of a native library)


def test_a_dead_worker_fails_the_sweep_instead_of_hanging_it() -> None:
    from concurrent.futures.process import BrokenProcessPool

    from omnicert.sweeps.evaluate import _Task

    fork = _fork_executor(2)
    try:
        with pytest.raises(BrokenProcessPool):
            list(fork.run(_die, [_Task("verdict", "f", "0", ".", ())]))
    finally:
        fork.close()


def test_the_python_api_sweep_is_one_answer_for_any_worker_count(tmp_path: Path) -> None:
    import omnicert

    gains = tmp_path / "gains.yaml"
    gains.write_text(LINE, encoding="utf-8")
    frames = [omnicert.sweep(gains, AXES, jobs=jobs) for jobs in (1, 2)]
    timing = [c for c in frames[0].columns if c in sweep.TIMING_COLUMNS]
    one, two = (f.drop(columns=timing) for f in frames)
    assert len(one) == 9
    assert one.equals(two)
    # 1 1/s is above every true rate of these gains on a line: those points never certify.
    refuted = one[one["requirements.min_decay_rate"] == 1]
    assert set(refuted["verdict"]) == {"refuted"}
