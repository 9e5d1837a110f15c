"""Fuzzing gains.yaml: every input ends in exit 0-3 with a one-line message, and nothing hangs.

A hypothesis-driven fuzzer mutates the paper's gains.yaml: structure (keys dropped, added,
retyped; nodes replaced by lists or mappings; long lists; deep nesting), extreme numbers (1e308,
subnormals, 5001-digit integers, 10⁴-digit decimals, huge exponents, radix forms), unicode and
raw text edits.  Each file runs through ``omnicert check FILE --analyses closed_form`` (the cheap
analyses) in this process.  Exit 2 must come with exactly one line on stderr naming the file;
no input may end as an internal error (exit 4) or a traceback.  Wall time is measured only to
detect hangs (a generous bound); it decides nothing else.

The default run makes :data:`DEFAULT_EXAMPLES` examples and CI's slow run :data:`CI_EXAMPLES`; a
longer run is ``OMNICERT_FUZZ_EXAMPLES=10000 python -m pytest tests/test_fuzz_input.py -p no:xdist
-m slow`` (see docs/input-limits.md), which also prints the counts and the slowest input when
``OMNICERT_FUZZ_REPORT=path`` names a file to write them to.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from omnicert.cli import main

ROOT = Path(__file__).resolve().parents[1]
BASE = (ROOT / "certificates" / "paper-table1" / "gains.yaml").read_text()
CI_EXAMPLES = 150
EXAMPLES = int(os.environ.get("OMNICERT_FUZZ_EXAMPLES", CI_EXAMPLES))
DEFAULT_EXAMPLES = min(40, EXAMPLES)
#: A hang detector only: the slowest input of the 10⁴ run took well under a second.
HANG_SECONDS = 20.0

_STATS: dict[str, Any] = {"examples": 0, "by_exit": {}, "crashes": 0, "hangs": 0, "slowest": 0.0}

EXTREME_NUMBERS = [
    "1e308",
    "1.7976931348623157e308",
    "4.9e-324",
    "2.2250738585072014e-308",
    "1e99999999",
    "-1e-99999999",
    "0e99999999",
    "1" * 5001,
    "9" * 4301,
    "0." + "3" * 10_000,
    "1." + "0" * 10_000 + "1",
    "0." + "0" * 10_000 + "1",
    "0b101",
    "0x" + "f" * 200,
    "0o777",
    "0x1F",
    "1_000",
    "-0",
    "+.5",
    ".inf",
    "-.inf",
    ".nan",
    "1e",
    "--1",
    "1/3",
    "٣",
    "１２",
]
TEXTS = ["", "~", "null", "true", "no", "φ̇", "\u202e", "😀", "a" * 5000, "'quoted'", '"\\u0000"']
PATHS = [
    "robot.mass",
    "robot.yaw_inertia",
    "robot.wheel_inertia",
    "robot.wheel_radius",
    "robot.wheel_distance",
    "robot.wheel_angle_deg",
    "gains.K1",
    "gains.K2",
    "gains.R",
    "trajectory.radius",
    "trajectory.angular_rate",
    "trajectory.heading",
    "trajectory.type",
    "initial_state.pose",
    "initial_state.velocity",
    "requirements.min_decay_rate",
    "name",
]


def _base_data() -> dict[str, Any]:
    return {
        "name": "fuzz",
        "robot": {
            "mass": "9.58",
            "yaw_inertia": "0.17",
            "wheel_inertia": "0.52",
            "wheel_radius": "0.03812",
            "wheel_distance": "0.1877",
            "wheel_angle_deg": "30",
        },
        "gains": {
            "K1": ["200", "200", "200"],
            "K2": ["200", "200", "100"],
            "R": ["200", "200", "30"],
        },
        "trajectory": {
            "type": "circle",
            "radius": "0.5",
            "center": ["0", "0"],
            "angular_rate": "0.5",
            "heading": "tangent",
        },
        "initial_state": {"pose": ["0", "0", "1.5"], "velocity": ["0", "0", "0"]},
        "requirements": {"min_decay_rate": "0.0"},
    }


def _emit(node: Any, indent: int = 0) -> str:
    """A YAML text of plain data whose scalars are written raw (so they can be malformed)."""
    pad = "  " * indent
    if isinstance(node, dict):
        if not node:
            return "{}"
        return "\n" + "\n".join(f"{pad}{k}: {_emit(v, indent + 1)}" for k, v in node.items())
    if isinstance(node, list):
        return "[" + ", ".join(_emit(v, indent + 1).strip() or "~" for v in node) + "]"
    return str(node)


def _set(data: dict[str, Any], path: str, value: Any) -> None:
    keys = path.split(".")
    node: Any = data
    for k in keys[:-1]:
        if not isinstance(node, dict):
            return
        node = node.setdefault(k, {})
    if isinstance(node, dict):
        if value is _DELETE:
            node.pop(keys[-1], None)
        else:
            node[keys[-1]] = value


_DELETE = object()

scalars = st.one_of(
    st.sampled_from(EXTREME_NUMBERS),
    st.sampled_from(TEXTS),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-(10**30), max_value=10**30).map(str),
    st.text(min_size=0, max_size=20).map(json.dumps),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=6), st.dictionaries(st.sampled_from(["a", "K1", "x"]), inner)
    ),
    max_leaves=12,
)
#: Plausible edits, so that some mutated files are valid and reach the analyses.
plausible = st.one_of(
    st.tuples(
        st.sampled_from(
            [p for p in PATHS if p.startswith(("robot.", "trajectory.r", "trajectory.a"))]
        ),
        st.floats(0.01, 500).map(lambda x: f"{x:.6g}"),
    ),
    st.tuples(st.just("limits.wheel_torque"), st.floats(0.001, 100).map(lambda x: f"{x:.4g}")),
    st.tuples(st.just("requirements.min_decay_rate"), st.floats(0, 1).map(lambda x: f"{x:.3g}")),
)
edits = st.one_of(
    plausible,
    plausible,
    plausible,
    st.tuples(st.sampled_from(PATHS), values),
    st.tuples(st.sampled_from(PATHS), st.just(_DELETE)),
    st.tuples(
        st.sampled_from(PATHS),
        st.lists(st.sampled_from(["1", "0.5", "1e308"]), min_size=100, max_size=2000),
    ),
    st.tuples(st.sampled_from(["extra", "robot.extra", "limits.wheel_torque", "limits"]), values),
)


@st.composite
def documents(draw: st.DrawFn) -> str:
    """A mutated gains.yaml text: structured edits, then maybe raw text edits."""
    data = _base_data()
    for path, value in draw(st.lists(edits, min_size=1, max_size=4)):
        _set(data, path, value)
    text = _emit(data).lstrip("\n") + "\n"
    if draw(st.integers(0, 3)) == 0:
        for _ in range(draw(st.integers(1, 3))):
            at = draw(st.integers(0, len(text)))
            junk = draw(
                st.sampled_from(
                    ["[", "{", ":", "- ", "&a ", "*a", "!!python/object ", "\t", "\n  ", "'", "#"]
                )
            )
            text = text[:at] + junk + text[at:]
    return text


def _run(text: str) -> tuple[int, str, str, float]:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "gains.yaml"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        out, err = io.StringIO(), io.StringIO()
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(["check", str(path), "--analyses", "closed_form"])
        return code, out.getvalue(), err.getvalue(), time.perf_counter() - t0


def _record(code: int, seconds: float, crashed: bool) -> None:
    _STATS["examples"] += 1
    _STATS["by_exit"][str(code)] = _STATS["by_exit"].get(str(code), 0) + 1
    _STATS["crashes"] += int(crashed)
    _STATS["hangs"] += int(seconds > HANG_SECONDS)
    _STATS["slowest"] = max(_STATS["slowest"], seconds)


@pytest.fixture(scope="module", autouse=True)
def _report() -> Any:
    yield
    target = os.environ.get("OMNICERT_FUZZ_REPORT")
    if target:
        Path(target).write_text(json.dumps(_STATS, indent=1) + "\n")


FUZZ = settings(
    deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large]
)


@settings(FUZZ, max_examples=DEFAULT_EXAMPLES, derandomize=True)  # EXAMPLES when slow (below)
@given(documents())
def test_every_mutated_file_ends_cleanly(text: str) -> None:
    code, _out, err, seconds = _run(text)
    crashed = code not in (0, 1, 2, 3) or "Traceback" in err or "internal error" in err
    _record(code, seconds, crashed)
    assert not crashed, (code, err[:500], text[:500])
    assert seconds < HANG_SECONDS, (seconds, text[:500])
    if code == 2:
        # Every problem is listed, one line each (issue 12), each naming the file.
        lines = err.splitlines()
        assert lines and all(x.startswith(tempfile.gettempdir()) for x in lines), err[:500]


@pytest.mark.slow
@settings(FUZZ, max_examples=EXAMPLES, derandomize=EXAMPLES <= CI_EXAMPLES)
@given(documents())
def test_every_mutated_file_ends_cleanly_all(text: str) -> None:
    test_every_mutated_file_ends_cleanly.hypothesis.inner_test(text)


@pytest.mark.parametrize(
    ("value", "allowed"),
    [
        ("1e99999999", "|exponent| ≤ 300"),
        ("1" * 5001, "at most 100"),
        ("0b101", "9.58"),
        ("0." + "3" * 10_000, "at most 100"),
        ("1e-400", "|exponent| ≤ 300"),
    ],
)
def test_the_fuzzers_first_findings_are_input_errors(value: str, allowed: str) -> None:
    # The first fuzzing run: 1e99999999 hung (an exact 10^99999999), a 5001-digit integer and
    # 0b101 ended as internal errors.  Each is now exit 2 naming the field and what is allowed.
    code, _, err, seconds = _run(BASE.replace("mass: 9.58", f"mass: {value}"))
    assert code == 2, err
    assert "robot.mass" in err and allowed in err and err.count("\n") == 1
    assert seconds < HANG_SECONDS


def test_a_reused_anchor_is_an_input_error() -> None:
    # Found by the long fuzzing run: ruamel warns on a reused anchor name and goes on (under
    # pytest's warnings-as-errors it became an internal error, exit 4).
    code, _, err, _ = _run("&a [&a name: fuzz\n" + BASE)
    assert code == 2 and "duplicate anchor" in err and err.count("\n") == 1, err
