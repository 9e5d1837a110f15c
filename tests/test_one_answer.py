"""One answer per input (issue 10): no clock, no load and no choice of analyses changes a result.

- A clock that jumps an hour at every reading, and SDP solves made ten times slower, leave the
  JSON of a check unchanged (timing fields aside): no time value reaches a decision.
- ``--analyses lmi`` and the full check give the same ``analyses.lmi`` record: the periodic
  trigger is decided inside the analysis from the spec's own Floquet rate.
- No source line compares a clock reading or keeps a deadline.
"""

from __future__ import annotations

import re
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

from omnicert.analyses import periodic
from omnicert.input.load import load_spec
from omnicert.numeric import sdp as _sdp
from omnicert.pipeline import check
from support import DROP, EXAMPLE, make_spec

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "omnicert"

#: Keys that measure time (reported, never compared).
TIMING_KEYS = frozenset(
    {"timings", "seconds", "solver_seconds", "cvxpy_seconds", "verify_seconds", "versions"}
    | {"periodic_verify_seconds"}  # the exact proof's share, for bench/bench_periodic.py
)


def strip_timing(x: Any) -> Any:
    """The JSON value with every timing field removed, recursively."""
    if isinstance(x, dict):
        return {k: strip_timing(v) for k, v in x.items() if k not in TIMING_KEYS}
    if isinstance(x, list):
        return [strip_timing(v) for v in x]
    return x


@pytest.fixture
def jumping_clock(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every clock reading is an hour after the last: any deadline would expire at once."""
    state = {"t": 0.0}

    def tick() -> float:
        state["t"] += 3600.0
        return state["t"]

    monkeypatch.setattr(time, "perf_counter", tick)
    monkeypatch.setattr(time, "monotonic", tick)
    monkeypatch.setattr(time, "time", tick)
    monkeypatch.setattr(time, "process_time", tick)


@pytest.fixture
def slow_solver(monkeypatch: pytest.MonkeyPatch) -> None:
    """Each SDP solve takes ten times as long (a loaded machine)."""
    real = _sdp._clarabel_solve

    def slow(*args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        out = real(*args, **kwargs)
        time.sleep(min(9.0 * (time.perf_counter() - t0), 0.5))
        return out

    monkeypatch.setattr(_sdp, "_clarabel_solve", slow)


def test_no_clock_decides_anything_in_the_source() -> None:
    # The periodic search stopped on a wall-clock deadline (issue 10); nothing may again.
    bad = []
    for path in SRC.rglob("*.py"):
        for i, line in enumerate(path.read_text().splitlines(), 1):
            code, _, comment = line.partition("#")
            if "clock-ok:" in comment:  # pacing of I/O or progress output, stated there
                continue
            if re.search(r"\b(deadline|time_budget|TIME_BUDGET)\b", code) or re.search(
                r"\b(if|while|and|or)\b.*\b(perf_counter|monotonic|process_time)\(", code
            ):
                bad.append(f"{path.relative_to(ROOT)}:{i}: {line.strip()}")
    assert not bad, "a clock reaches a decision:\n" + "\n".join(bad)


@pytest.fixture(scope="module")
def paper_json() -> dict[str, Any]:
    return strip_timing(check(load_spec(EXAMPLE)).to_dict())


def test_a_jumping_clock_changes_nothing(paper_json: dict[str, Any], jumping_clock: None) -> None:
    assert strip_timing(check(load_spec(EXAMPLE)).to_dict()) == paper_json


@pytest.mark.slow
def test_ten_times_slower_solves_change_nothing(
    paper_json: dict[str, Any], slow_solver: None
) -> None:
    assert (
        strip_timing(check(load_spec(EXAMPLE), ["lmi"]).to_dict())["analyses"]["lmi"]
        == (paper_json["analyses"]["lmi"])
    )


def _light_lemniscate() -> Any:
    # A light robot on the lemniscate (issue 10 saw it certified, then not, under load).
    return make_spec(
        robot={"mass": Fraction("2.0"), "wheel_inertia": Fraction("0.002")},
        trajectory={"type": "lemniscate", "size": Fraction("0.8"), "angular_rate": Fraction(1)},
        initial_state=DROP,
    )


@pytest.mark.slow
def test_periodic_search_is_the_same_under_a_jumping_clock(jumping_clock: None) -> None:
    spec = _light_lemniscate()
    budget = 32 * 5 + 64 * 5  # two stages: enough to show that no deadline cuts it short
    with_clock, log, _ = periodic.search_local_rate(spec, 10.0, work_budget=budget)
    assert with_clock is not None
    assert [s["intervals"] for s in log.stages] == [32, 64]
    assert log.work == budget


@pytest.mark.slow
@pytest.mark.parametrize(
    ("case", "floquet", "fraction"),
    [
        # The lemniscate of issue 10: with --analyses lmi the periodic method did not run (it
        # certified 0.0430 by the common P); the full check certified 0.150 (periodic).  The
        # Floquet rate 0.15328 is tests/analyses/test_periodic.py's.
        ("lemniscate-table1", 0.15328, 0.95),
        # No common P exists (a frozen system is unstable); Floquet rate 0.06273 (the file).
        ("coupled-circle", 0.06273, 0.8),
    ],
)
def test_analyses_lmi_alone_gives_the_full_checks_lmi_record(
    case: str, floquet: float, fraction: float
) -> None:
    spec = load_spec(ROOT / "certificates" / case / "gains.yaml")
    alone = strip_timing(check(spec, ["lmi"]).to_dict())["analyses"]["lmi"]
    full = strip_timing(check(spec).to_dict())["analyses"]["lmi"]
    assert alone == full
    assert full["status"] == "certified" and full["method"] == "periodic"
    assert fraction * floquet <= full["local_decay_rate"] <= floquet
