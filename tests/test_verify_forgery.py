"""`omnicert verify` rejects forged certificates, not only tampered ones (issue 11).

Each forgery of :mod:`forgery` is internally consistent (derived data derived again, P solved
afresh on the forged pieces and proved there exactly) and false; ``verify`` must reject it and
name the forged element.  The issue's three forgeries are rebuilt first, with an independent
check that their claims are false (the Floquet rate of the spec, the controller's torque).  A
hypothesis property closes: random edits of any field of an honest certificate are rejected, or
leave a claim that the Floquet rate of the spec confirms.
"""

from __future__ import annotations

import json
import math
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from forgery import (
    CERTS,
    FORGERIES,
    Forgery,
    dropped_torque_bound,
    honest,
    open_yaw_box,
    periodic_against_limit,
    unbounded_cone,
)
from omnicert.analyses.linearised import decay_rate
from omnicert.certificate import verify_document
from omnicert.cli import main
from omnicert.core.controller import PassivityLaw
from omnicert.errors import InputError
from omnicert.input.load import spec_from_document
from omnicert.proofs.velocity_set import recession_direction

F = Fraction


def verify(doc: dict[str, Any], spec: Any) -> Any:
    return verify_document(doc, spec_from_document, spec)


def _cli_verify(doc: dict[str, Any], gains: Path, folder: Path, capsys: Any) -> tuple[int, str]:
    cert = folder / "forged.json"
    cert.write_text(json.dumps(doc))
    code = main(["verify", str(cert), "--spec", str(gains)])
    return code, capsys.readouterr().out


# -------------------------------------------------------------------------------------------
# The three forgeries
# -------------------------------------------------------------------------------------------


def test_unbounded_cone_on_the_unstable_case(tmp_path: Path, capsys: Any) -> None:
    doc, spec, gains = unbounded_cone(tmp_path)
    # The system truly diverges: the Floquet code's rate is negative, a multiplier is > 1.
    rate = decay_rate(spec)
    T = 2 * math.pi / 3
    assert math.exp(-rate * T) > 1.2
    # The forged file claims a positive rate for it; P holds at the cone's one vertex exactly
    # (forgery.prove_on proved it), which is all the old verify looked at.
    assert doc["velocity_set"]["vertices"] and len(doc["velocity_set"]["vertices"]) == 1
    assert float(Fraction(doc["claim"]["decay_rate"])) > 0.049
    code, out = _cli_verify(doc, gains, tmp_path, capsys)
    assert code == 1
    assert "INVALID: velocity_set: the polytope is unbounded" in out


def test_open_yaw_box_on_the_paper_case(tmp_path: Path, capsys: Any) -> None:
    doc, spec = open_yaw_box()
    truth = decay_rate(spec)
    assert truth == pytest.approx(0.20700, abs=1e-4)
    assert float(Fraction(doc["claim"]["decay_rate"])) > truth + 0.09  # a false claim
    code, out = _cli_verify(doc, CERTS / "paper-table1" / "gains.yaml", tmp_path, capsys)
    assert code == 1
    assert "INVALID: velocity_set: the polytope is unbounded" in out


def test_dropped_torque_bound_against_a_declared_limit(tmp_path: Path, capsys: Any) -> None:
    doc, spec = dropped_torque_bound(tmp_path)
    assert spec.limits is not None and spec.limits.wheel_torque == 1
    # The robot truly exceeds the limit: the law's torque at t = 0 from the initial state.
    law = PassivityLaw.from_gains(spec.robot, spec.gains)
    ref = spec.trajectory.sample(np.array([0.0]))
    tau = law.torque(
        np.array([[0.0, 0.0, 1.5]]), np.zeros((1, 3)), ref.pose, ref.velocity, ref.acceleration
    )
    assert np.max(np.abs(tau)) > 1.0
    code, out = _cli_verify(doc, Path(spec.source.path), tmp_path, capsys)
    assert code == 1
    assert (
        "the spec declares limits.wheel_torque = 1 N m; the certificate proves no torque bound"
        in out
    )


def test_periodic_certificate_against_a_torque_limit(tmp_path: Path) -> None:
    doc, spec = periodic_against_limit(tmp_path)
    result = verify(doc, spec)
    assert not result.valid
    assert (
        "limits.wheel_torque = 0.001 N m; the certificate proves no torque bound" in result.reason
    )


# -------------------------------------------------------------------------------------------
# One forgery per element
# -------------------------------------------------------------------------------------------


#: Forgeries whose build solves a whole robust analysis (10 s and more): in the slow selection.
_SLOW_FORGERIES = ("the 5 kg box's tube under a 10 kg box's proofs",)


@pytest.mark.parametrize(
    "forgery",
    [
        pytest.param(f, marks=pytest.mark.slow) if f.what in _SLOW_FORGERIES else f
        for f in FORGERIES
    ],
    ids=lambda f: f"{f.element}: {f.what}",
)
def test_each_forgery_is_rejected_naming_its_element(forgery: Forgery, tmp_path: Path) -> None:
    doc, spec = forgery.build(tmp_path)
    try:
        result = verify(doc, spec)
    except InputError as exc:  # a malformed file is rejected too (exit 2)
        pytest.fail(f"malformed rather than rejected: {exc.one_line()}")
    assert not result.valid
    assert forgery.names in result.reason, result.reason


def test_every_element_has_a_forgery() -> None:
    elements = {f.element for f in FORGERIES}
    assert {
        "set",
        "vertices",
        "discs",
        "multipliers",
        "phase grid",
        "chords",
        "region level",
        "e23 bound",
        "torque inputs",
        "hash",
        "spec",
    } <= elements


def test_the_honest_certificate_stays_valid() -> None:
    doc, spec = honest("paper-table1")
    result = verify(doc, spec)
    assert result.valid, result.reason


# -------------------------------------------------------------------------------------------
# Boundedness, exactly
# -------------------------------------------------------------------------------------------


def _n(*rows: tuple[int, int, int]) -> list[tuple[Fraction, Fraction, Fraction]]:
    return [(F(a), F(b), F(c)) for a, b, c in rows]


@pytest.mark.parametrize(
    ("normals", "bounded"),
    [
        (_n((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)), True),
        (_n((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1)), False),  # open yaw
        (_n((1, 1, 1), (-1, 0, 0), (0, -1, 0), (0, 0, -1)), True),  # a simplex
        (_n((1, 0, -2), (-1, 0, -2), (0, 1, -2), (0, -1, -2)), False),  # the cone
        (_n((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0)), False),  # rank 2: a whole line
        (_n((1, 0, 0), (-1, 0, 0)), False),  # rank 1
    ],
)
def test_recession_cone(normals: Any, bounded: bool) -> None:
    d = recession_direction(normals)
    assert (d is None) is bounded
    if d is not None:  # a true recession direction: n·d ≤ 0 for every plane, d ≠ 0
        assert any(x != 0 for x in d)
        assert all(sum(a * b for a, b in zip(n, d, strict=True)) <= 0 for n in normals)


# -------------------------------------------------------------------------------------------
# Property: random edits are rejected or leave a true claim
# -------------------------------------------------------------------------------------------

_HONEST, _SPEC = honest("paper-table1")
#: The true rate of the paper's case, by the Floquet code (independent of any certificate).
_TRUTH = decay_rate(_SPEC)


def _leaves(node: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    if isinstance(node, dict):
        return [p for k, v in node.items() for p in _leaves(v, (*path, k))] or [path]
    if isinstance(node, list):
        return [p for i, v in enumerate(node) for p in _leaves(v, (*path, i))] or [path]
    return [path]


_PATHS = _leaves(_HONEST)


def _edit(doc: Any, path: tuple[Any, ...], how: str, factor: Fraction) -> None:
    node = doc
    for p in path[:-1]:
        node = node[p]
    key = path[-1]
    old = node[key]
    if how == "delete" and isinstance(node, dict):
        del node[key]
        return
    if how == "null":
        node[key] = None
    elif how == "text":
        node[key] = "forged"
    elif isinstance(old, str):
        try:
            x = Fraction(old)
        except ValueError:
            node[key] = old + " (forged)"
            return
        node[key] = str(x * factor if how == "scale" else -x)
    elif isinstance(old, bool) or old is None:
        node[key] = not old
    else:
        node[key] = "1"


@settings(
    max_examples=25,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    edits=st.lists(
        st.tuples(
            st.sampled_from(_PATHS),
            st.sampled_from(["scale", "scale", "scale", "negate", "null", "text", "delete"]),
            st.fractions(min_value=F(1, 2), max_value=F(2), max_denominator=10**6),
        ),
        min_size=1,
        max_size=3,
    )
)
def test_random_edits_are_rejected_or_true(edits: list[tuple[Any, str, Fraction]]) -> None:
    doc = json.loads(json.dumps(_HONEST))
    for path, how, factor in edits:
        try:
            _edit(doc, path, how, factor)
        except (KeyError, IndexError, TypeError):
            continue  # an earlier edit removed the path
    try:
        result = verify(doc, _SPEC)
    except InputError:
        return  # rejected as malformed (exit 2)
    if result.valid:
        # What was accepted is true: the claimed rate is at most the spec's Floquet rate.
        assert float(Fraction(doc["claim"]["decay_rate"])) <= _TRUTH
