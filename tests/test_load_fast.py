"""The fast validation path of omnicert.load accepts only what the pydantic models accept.

``load._fast_tree`` validates a well-formed gains.yaml without pydantic (docs/input.md; the
start-up cost, docs/methods/closed-forms.md#start-up); anything it declines goes to the models
of ``omnicert.input.models``, which also write every error message.  The reference here is the
models: on every YAML file of the repository and on random edits of valid documents, the fast
path either declines, or gives exactly the models' tree (same values, same types) for a
document the models accept.
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from omnicert.errors import InputError
from omnicert.input.load import _fast_tree, _Positions, _validated_tree, read_document

ROOT = Path(__file__).resolve().parents[1]
YAML_FILES = sorted(
    p
    for p in [*ROOT.glob("certificates/*/gains.yaml"), *ROOT.glob("tests/**/*.yaml")]
    if ".git" not in p.parts
)


def _typed(value: Any) -> Any:
    """The value with the type of every node spelt out (1 == Fraction(1) == True otherwise)."""
    if isinstance(value, dict):
        return {k: _typed(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return (type(value).__name__, [_typed(v) for v in value])
    return (type(value).__name__, value)


def _models(data: Any) -> tuple[dict[str, Any], Any] | None:
    try:
        return _validated_tree(data, _Positions({}, {}), "<test>")
    except InputError:
        return None


def _agree(data: Any) -> bool:
    """Check the contract on one document; True when the fast path accepted it."""
    before = copy.deepcopy(data)
    fast = _fast_tree(data)
    assert data == before  # the fast path does not change its input
    reference = _models(data)
    if fast is None:
        return False
    assert reference is not None, f"fast path accepts what the models reject: {data!r}"
    tree, box = reference
    assert box is None
    assert _typed(fast) == _typed(tree)
    return True


def _documents() -> list[tuple[str, Any]]:
    out = []
    for path in YAML_FILES:
        try:
            data, _, _, _ = read_document(path)
        except InputError:
            continue  # stops before validation (YAML syntax, tags, sizes)
        out.append((str(path.relative_to(ROOT)), data))
    return out


def _synthetic() -> list[tuple[str, Any]]:
    """Valid documents for the sections the repository's files leave out."""
    base, _, _, _ = read_document(ROOT / "certificates" / "paper-table1" / "gains.yaml")
    q = Fraction
    full = [[q(200), q(3), q(-1, 2)], [q(3), q(200), q(0)], [q(-1, 2), q(0), q(100)]]
    variants: dict[str, dict[str, Any]] = {
        "line": {"trajectory": {"type": "line", "start": [0, 1], "velocity": [q(1, 2), 0],
                                "heading": q(3, 10)}},
        "waypoints": {"trajectory": {"type": "waypoints", "file": "w.csv", "periodic": True}},
        "waypoints-default": {"trajectory": {"type": "waypoints", "file": "w.csv"}},
        "lemniscate": {"trajectory": {"type": "lemniscate", "size": 2, "angular_rate": -0.25,
                                      "heading": 1.25, "center": [1, -1]}},
        "circle-heading": {"trajectory": {"type": "circle", "radius": 1, "angular_rate": 0,
                                          "heading": 0, "phase": 7}},
        "requirements": {"requirements": {"min_decay_rate": 0.01, "min_region": 0.1,
                                          "max_tracking_error": 0.02,
                                          "max_heading_error_deg": 5}},
        "requirements-null": {"requirements": {"min_region": None}},
        "no-requirements": {"requirements": "drop"},
        "limits": {"limits": {"wheel_torque": 2}},
        "nulls": {"name": None, "initial_state": None, "limits": None, "plant": None},
        "full-gains": {"gains": {"K1": full, "K2": full, "R": [1, 2, 3]}},
        "no-name": {"name": "drop"},
        "angle-default": {"robot": {"mass": 9, "yaw_inertia": 0.2, "wheel_inertia": 1e-9,
                                    "wheel_radius": 10**9, "wheel_distance": q(1, 5)}},
    }  # fmt: skip
    out = []
    for name, change in variants.items():
        doc = copy.deepcopy(base)
        for key, value in change.items():
            if value == "drop":
                doc.pop(key, None)
            else:
                doc[key] = value
        out.append((f"synthetic:{name}", doc))
    return out


DOCUMENTS = _documents() + _synthetic()
VALID = [
    (name, data)
    for name, data in DOCUMENTS
    if _models(data) is not None and data.get("plant") is None and "bad_inputs" not in name
]


def test_the_corpus_has_valid_and_invalid_documents():
    assert {n for n, _ in VALID} >= {n for n, _ in _synthetic()}  # all valid, as meant
    assert len(VALID) >= 20
    assert len(DOCUMENTS) - len(VALID) >= 30


@pytest.mark.parametrize(("name", "data"), DOCUMENTS, ids=[n for n, _ in DOCUMENTS])
def test_every_repository_document_agrees(name, data):
    accepted = _agree(data)
    if (name, data) in VALID:
        assert accepted, f"the fast path should cover {name}"


# Random edits of the valid documents: a node replaced, a key dropped or added.
LEAVES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**10), max_value=10**10),
    st.sampled_from([0, 1, -1, 30, 10**9, 10**9 + 1]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([1e-9, 1e-10, 0.5, -0.5, 1e9, 1.0000000001e9, 0.0, -0.0]),
    st.fractions(max_denominator=10**12),
    st.sampled_from(
        [Fraction(1, 10**9), Fraction(1, 10**9 + 1), Fraction(10**9), Fraction(10**9 + 1)]
    ),
    st.sampled_from(["tangent", "circle", "line", "lemniscate", "waypoints", "", "x" * 81]),
    st.text(max_size=5),
)
VALUES = st.recursive(
    LEAVES,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=3), inner, max_size=3)
    ),
    max_leaves=10,
)
KEYS = st.sampled_from(
    [
        "name", "robot", "gains", "trajectory", "initial_state", "limits", "requirements",
        "plant", "mass", "yaw_inertia", "wheel_inertia", "wheel_radius", "wheel_distance",
        "wheel_angle_deg", "K1", "K2", "R", "type", "radius", "size", "angular_rate", "center",
        "phase", "heading", "start", "velocity", "file", "periodic", "pose", "wheel_torque",
        "min_decay_rate", "min_region", "max_tracking_error", "max_heading_error_deg", "rel",
        "nominal", "extra",
    ]
)  # fmt: skip


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, (*prefix, i))
    return out


def _edit(doc: Any, path: tuple[Any, ...], how: str, value: Any, key: str) -> Any:
    doc = copy.deepcopy(doc)
    if not path:
        return value if how == "replace" else doc
    parent = doc
    for p in path[:-1]:
        parent = parent[p]
    last = path[-1]
    if how == "replace":
        parent[last] = value
    elif how == "drop" and isinstance(parent, dict):
        del parent[last]
    elif how == "add" and isinstance(parent[last], dict):
        parent[last][key] = value
    elif how == "scale" and isinstance(parent[last], Fraction | int | float):
        parent[last] = parent[last] * value if isinstance(value, int | Fraction) else value
    return doc


EDITS = settings(
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@settings(EDITS, max_examples=100)  # 400 in the slow run (below)
@given(data=st.data())
def test_random_edits_agree(data):
    _, doc = data.draw(st.sampled_from(VALID))
    for _ in range(data.draw(st.integers(min_value=1, max_value=3))):
        paths = _paths(doc)
        path = data.draw(st.sampled_from(paths))
        how = data.draw(st.sampled_from(["replace", "drop", "add", "scale"]))
        value = data.draw(VALUES)
        key = data.draw(KEYS)
        doc = _edit(doc, path, how, value, key)
    _agree(doc)


@pytest.mark.slow
@settings(EDITS, max_examples=400)
@given(data=st.data())
def test_random_edits_agree_400(data):
    test_random_edits_agree.hypothesis.inner_test(data)


def test_the_closed_form_check_of_a_valid_file_does_not_import_pydantic():
    code = (
        "import contextlib, io, json, sys\nfrom omnicert.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    code = main(['check', sys.argv[1], '--analyses', 'closed_form'])\n"
        "print(json.dumps([code, sorted(m for m in ('pydantic', 'importlib.metadata') "
        "if m in sys.modules)]))"
    )
    example = ROOT / "certificates" / "paper-table1" / "gains.yaml"
    proc = subprocess.run(
        [sys.executable, "-c", code, str(example)],
        cwd=ROOT, capture_output=True, text=True, timeout=120, check=True,
    )  # fmt: skip
    assert json.loads(proc.stdout.strip().splitlines()[-1]) == [0, []]


NUMBERS = st.one_of(
    st.sampled_from([0, 1, -1, 30, 10**9, -(10**9), 10**9 + 1, True, False]),
    st.sampled_from([1e-9, 9.99e-10, 0.5, -0.5, 1e9, 1.0000000001e9, 0.0, -0.0, 2.5e-324]),
    st.sampled_from([Fraction(1, 10**9), Fraction(1, 10**9 + 1), Fraction(10**9 + 1, 1)]),
    # What a script may pass to spec_from_data: numpy scalars (np.float64 is a float).
    st.sampled_from([np.float64(0.5), np.float64(200.0), np.int64(3), np.float32(1.5)]),
    st.integers(min_value=-300, max_value=300),
    st.floats(min_value=-1e3, max_value=1e3),
    st.fractions(min_value=-1000, max_value=1000, max_denominator=1000),
)


@settings(max_examples=100, deadline=None, derandomize=True)  # 400 in the slow run (below)
@given(data=st.data())
def test_random_numbers_agree(data):
    # Mostly valid documents near the edges of what is allowed: signs, zero, the magnitude
    # limits, definiteness and symmetry of the gains, the 30° angle, the tangent rule.
    _, doc = data.draw(st.sampled_from(VALID))
    numeric = [p for p in _paths(doc) if p and isinstance(_at(doc, p), Fraction | int | float)]
    for path in data.draw(st.lists(st.sampled_from(numeric), min_size=1, max_size=3)):
        doc = _edit(doc, path, "replace", data.draw(NUMBERS), "")
    _agree(doc)


@pytest.mark.slow
@settings(max_examples=400, deadline=None, derandomize=True)
@given(data=st.data())
def test_random_numbers_agree_400(data):
    test_random_numbers_agree.hypothesis.inner_test(data)


def _at(doc: Any, path: tuple[Any, ...]) -> Any:
    for p in path:
        doc = doc[p]
    return doc
