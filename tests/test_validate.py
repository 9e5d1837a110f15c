"""The one validator of the input: what ``spec_from_data`` makes of any plain data.

The pydantic models of ``omnicert.input.models`` validate every document
(``omnicert.input.validate``); the spec is built from their tree (``omnicert.input.build``).
On every YAML file of the repository, on documents for the sections those files leave out, and
on random edits of the valid ones (Python values a YAML file cannot hold among them: numpy
scalars, NaN, Fractions), validation

- ends in a spec or in an ``InputError``, never in another exception, and leaves its input as
  it was (a sweep validates the points it then evaluates);
- gives a tree of exact values only: every number a ``Fraction``, every vector a tuple;
- gives a spec whose stored document rebuilds the same spec exactly (certificates and sweeps
  store that document), when its numbers are within the limits of a number's text.

Start-up: pydantic is imported to validate, and only then (docs/methods/closed-forms.md#start-up).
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

from omnicert.core.spec import Spec
from omnicert.errors import InputError
from omnicert.input.build import _decimal_text
from omnicert.input.load import read_document, spec_from_data, spec_from_document
from omnicert.input.validate import _validated_tree
from omnicert.input.yaml import _Positions
from omnicert.numeric.numbers import parse_decimal, parse_rational

ROOT = Path(__file__).resolve().parents[1]
YAML_FILES = sorted(
    p
    for p in [*ROOT.glob("certificates/*/gains.yaml"), *ROOT.glob("tests/**/*.yaml")]
    if ".git" not in p.parts
)
#: Rows of the waypoint CSV of the synthetic documents: closed, so periodic or not.
CSV = "t,x,y,phi\n0,0,0,0\n1,1,0,0.5\n2,1,1,1\n3,0,0,0\n"


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder of the synthetic documents: it holds their waypoint CSV ``w.csv``."""
    out = tmp_path_factory.mktemp("documents")
    (out / "w.csv").write_text(CSV, encoding="utf-8")
    return out


def _tree(data: Any) -> dict[str, Any] | None:
    try:
        return _validated_tree(data, _Positions({}, {}), "<test>")[0]
    except InputError:
        return None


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
        "plant": {"plant": {"mass": [9, 10], "wheel_radius": {"rel": 0.05},
                            "yaw_inertia": {"nominal": 0.17, "rel": 0}}},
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
VALID = [(name, data) for name, data in DOCUMENTS if _tree(data) is not None]


def _leaves(node: Any) -> list[Any]:
    if isinstance(node, dict):
        return [leaf for v in node.values() for leaf in _leaves(v)]
    if isinstance(node, list | tuple):
        assert isinstance(node, tuple), f"a list in the validated tree: {node!r}"
        return [leaf for v in node for leaf in _leaves(v)]
    return [node]


def _spec_or_error(data: Any, folder: Path) -> Spec | None:
    """``spec_from_data`` on a copy: the spec, or None for an InputError; the input unchanged."""
    before = copy.deepcopy(data)
    try:
        spec = spec_from_data(data, base_dir=folder)
    except InputError as exc:
        assert exc.problems and all(p.message for p in exc.problems)
        spec = None
    assert repr(data) == repr(before), "validation changed its input"
    return spec


def _readable(tree: Any) -> bool:
    """Whether every number of the tree's document text is within docs/input-limits.md."""
    for q in _leaves(tree):
        if isinstance(q, Fraction):
            text = _decimal_text(q)
            try:
                parse_rational(text) if "/" in text else parse_decimal(text)
            except ValueError:
                return False
    return True


def _round_trips(spec: Spec, folder: Path, tree: Any) -> None:
    if not _readable(tree):
        # A Python number beyond the limits of a number's text (a float below 1e-300) is
        # accepted from data, and its document is refused as a file's number would be.
        with pytest.raises(InputError, match="must be a number, got the text"):
            spec_from_document(spec.document, base_dir=folder)
        return
    again = spec_from_document(spec.document, base_dir=folder)
    assert again.document == spec.document
    for name in ("robot", "gains", "trajectory", "initial_state", "limits", "requirements"):
        assert getattr(again, name) == getattr(spec, name), name
    assert repr(again.plant) == repr(spec.plant)
    # The same warnings; a diagonal gain's entries are named as a matrix's in the document.
    assert len(again.warnings) == len(spec.warnings)


def _base_dir(name: str, folder: Path) -> Path:
    return (ROOT / name).parent if not name.startswith("synthetic:") else folder


def test_the_corpus_has_valid_and_invalid_documents():
    assert {n for n, _ in VALID} >= {n for n, _ in _synthetic()}  # all valid, as meant
    assert len(VALID) >= 20
    assert len(DOCUMENTS) - len(VALID) >= 25


@pytest.mark.parametrize(("name", "data"), DOCUMENTS, ids=[n for n, _ in DOCUMENTS])
def test_every_repository_document_gives_a_spec_or_an_input_error(name, data, folder):
    spec = _spec_or_error(data, _base_dir(name, folder))
    tree = _tree(data)
    if tree is None:
        assert spec is None
        return
    leaves = _leaves(tree)
    assert all(type(v) in (Fraction, str, bool, type(None)) for v in leaves), leaves
    if spec is not None:  # a waypoint CSV of the repository's bad inputs may still fail
        _round_trips(spec, _base_dir(name, folder), tree)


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
#: The valid documents the random edits start from: their waypoint CSVs are in ``folder``.
STARTS = [(n, d) for n, d in VALID if n.startswith("synthetic:") or "trajectory" not in d
          or d["trajectory"].get("type") != "waypoints"]  # fmt: skip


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


def _check(doc: Any, folder: Path) -> None:
    spec = _spec_or_error(doc, folder)
    if spec is not None:
        tree = _tree(doc)
        assert all(type(v) in (Fraction, str, bool, type(None)) for v in _leaves(tree))
        _round_trips(spec, folder, tree)


EDITS = settings(
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@settings(EDITS, max_examples=100)  # 300 in the slow run (below)
@given(data=st.data())
def test_random_edits_give_a_spec_or_an_input_error(data, folder):
    _, doc = data.draw(st.sampled_from(STARTS))
    for _ in range(data.draw(st.integers(min_value=1, max_value=3))):
        paths = _paths(doc)
        path = data.draw(st.sampled_from(paths))
        how = data.draw(st.sampled_from(["replace", "drop", "add", "scale"]))
        value = data.draw(VALUES)
        key = data.draw(KEYS)
        doc = _edit(doc, path, how, value, key)
    _check(doc, folder)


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


@pytest.mark.slow
@settings(EDITS, max_examples=300)
@given(data=st.data())
def test_random_edits_give_a_spec_or_an_input_error_300(data, folder):
    test_random_edits_give_a_spec_or_an_input_error.hypothesis.inner_test(data, folder)


@settings(max_examples=100, deadline=None, derandomize=True)  # 300 in the slow run (below)
@given(data=st.data())
def test_random_numbers_give_exact_specs(data, folder):
    # Mostly valid documents near the edges of what is allowed: signs, zero, the magnitude
    # limits, definiteness and symmetry of the gains, the 30° angle, the tangent rule.
    _, doc = data.draw(st.sampled_from(STARTS))
    numeric = [p for p in _paths(doc) if p and isinstance(_at(doc, p), Fraction | int | float)]
    for path in data.draw(st.lists(st.sampled_from(numeric), min_size=1, max_size=3)):
        doc = _edit(doc, path, "replace", data.draw(NUMBERS), "")
    _check(doc, folder)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, derandomize=True)
@given(data=st.data())
def test_random_numbers_give_exact_specs_300(data, folder):
    test_random_numbers_give_exact_specs.hypothesis.inner_test(data, folder)


def _at(doc: Any, path: tuple[Any, ...]) -> Any:
    for p in path:
        doc = doc[p]
    return doc


def test_a_float_is_the_rational_of_its_shortest_text():
    # 0.1 is the rational 1/10 its text says, not the double nearest to it.
    doc = copy.deepcopy(dict(_synthetic())["synthetic:line"])
    doc["trajectory"]["velocity"] = [0.1, 0.3]
    spec = spec_from_data(doc)
    assert spec.trajectory.velocity == (Fraction(1, 10), Fraction(3, 10))


def _imports_pydantic(code: str) -> bool:
    probe = f"{code}\nimport sys\nprint('pydantic' in sys.modules)"
    proc = subprocess.run(
        [sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, timeout=120,
        check=True,
    )  # fmt: skip
    return json.loads(proc.stdout.strip().splitlines()[-1].lower())


def test_pydantic_is_imported_to_validate_and_only_then():
    example = ROOT / "certificates" / "paper-table1" / "gains.yaml"
    assert not _imports_pydantic("import omnicert.input.load, omnicert.sweeps.plan")
    assert not _imports_pydantic(f"from omnicert.input.load import read_document\n"
                                 f"read_document({str(example)!r})")  # fmt: skip
    assert _imports_pydantic(f"from omnicert.input.load import load_spec\n"
                             f"load_spec({str(example)!r})")  # fmt: skip
