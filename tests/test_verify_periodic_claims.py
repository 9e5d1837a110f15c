"""Certificate files with every claim (issue 13): rate, region, speed margin and torque proofs.

The committed ``certificates/lemniscate-torque`` is the Table 1 lemniscate with a 20 N m torque
limit: only a periodic P(t) certifies it (the common P proves 0.28 of the Floquet rate), and its
file holds the periodic main proof (rate, region Ω(t), torque bound over Ω(t)) and further
proofs (the speed margins).  ``verify`` must accept it, say what each proof covered, and reject
each of ten tamperings, one per proof element, naming the element.  Old files (schema version
1) stay verifiable; the common files of ``certificates/paper-table1`` carry the local-rate and
speed-margin proofs too.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from flint import fmpq, fmpq_mat
from hypothesis import given, settings
from hypothesis import strategies as st

from forgery import CERTS, honest, q, rehash, write_spec
from omnicert.certificate import ClaimKind, verify_document
from omnicert.cli import main
from omnicert.errors import InputError
from omnicert.input.load import load_spec, spec_from_document
from omnicert.proofs.periodic import _min_pivot_if_positive_definite

F = Fraction
CASE = "lemniscate-torque"
#: Floquet rate of the Table 1 lemniscate (tests/analyses/test_periodic.py, issue 6).
FLOQUET = 0.15328
#: The simulated peak wheel torque on this reference (the simulation analysis: wheel 3 at
#: 14.5576 N m from the reference's own state, the torque of law (29) at zero error).
SIMULATED_PEAK = 14.55


def verify(doc: dict[str, Any], spec: Any) -> Any:
    return verify_document(doc, spec_from_document, spec)


def _margin_index(doc: dict[str, Any], method: str) -> int:
    for i, proof in enumerate(doc["further_proofs"]):
        if proof["role"] == "speed_margin" and proof["method"] == method:
            return i
    raise AssertionError(f"no {method} speed-margin proof in the file")


def _indefinite(rows: list[list[str]]) -> list[list[str]]:
    """The matrix with its smallest eigenvalue pushed just below zero (symmetric, rational)."""
    P = np.array([[float(Fraction(x)) for x in row] for row in rows])
    lam, vec = np.linalg.eigh(P)
    Q = P - (1 + 1e-3) * lam[0] * np.outer(vec[:, 0], vec[:, 0])
    Q = 0.5 * (Q + Q.T)
    return [[q(Fraction(float(x))) for x in row] for row in Q]


# -------------------------------------------------------------------------------------------
# The honest file
# -------------------------------------------------------------------------------------------


def test_the_periodic_file_with_a_torque_limit_is_valid_and_covers_every_claim(
    tmp_path: Path, capsys: Any
) -> None:
    doc, spec = honest(CASE)
    assert spec.limits is not None and spec.limits.wheel_torque == 20
    assert doc["schema_version"] == 2 and doc["method"] == "periodic"
    cert, gains = CERTS / CASE / "certificate.json", CERTS / CASE / "gains.yaml"
    code = main(["verify", str(cert), "--spec", str(gains), "--format", "json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["valid"], out["reason"]
    kinds = {(c["claim"], c["proof"]) for c in out["covered"]}
    assert {("rate", "claim"), ("region", "claim"), ("torque", "claim")} <= kinds
    periodic_margin = _margin_index(doc, "periodic")
    assert ("speed_margin", f"further_proofs[{periodic_margin}]") in kinds
    # The claims are true by independent numbers: the rate is within the Floquet rate and the
    # torque bound is at least the simulated peak, and within the limit.
    alpha = float(Fraction(doc["claim"]["decay_rate"]))
    assert 0.9 * FLOQUET <= alpha <= FLOQUET
    bound = float(Fraction(doc["claim"]["torque_bound"]))
    assert SIMULATED_PEAK <= bound <= 20


def test_a_common_file_lists_its_claims_in_text(capsys: Any) -> None:
    doc, _ = honest("paper-table1")
    assert [p["role"] for p in doc["further_proofs"]] == ["local_rate", "speed_margin"]
    cert, gains = CERTS / "paper-table1" / "certificate.json", CERTS / "paper-table1" / "gains.yaml"
    code = main(["verify", str(cert), "--spec", str(gains)])
    out = capsys.readouterr().out
    assert code == 0, out
    for kind in ("rate", "region", "torque", "speed_margin"):
        assert f"covered: {kind}: " in out
    assert "(further_proofs[0], common)" in out and "(local)" in out


# -------------------------------------------------------------------------------------------
# Ten tamperings, one per proof element
# -------------------------------------------------------------------------------------------


def _p_entry(doc: dict[str, Any]) -> None:
    doc["P"][5] = _indefinite(doc["P"][5])


def _rate(doc: dict[str, Any]) -> None:
    doc["claim"]["decay_rate"] = q(F(FLOQUET) * F(21, 20))  # above the true rate


def _level(doc: dict[str, Any]) -> None:
    doc["claim"]["region_level"] = q(F(doc["claim"]["region_level"]) * 2)


def _b(doc: dict[str, Any]) -> None:
    doc["claim"]["e23_bound"] = q(F(doc["claim"]["e23_bound"]) / 2)


def _e0(doc: dict[str, Any]) -> None:
    doc["claim"]["initial_error_inside"] = True  # the spec declares no initial state


def _speed_factor(doc: dict[str, Any]) -> None:
    proof = doc["further_proofs"][_margin_index(doc, "periodic")]
    proof["claim"]["speed_factors"] = ["1", q(F(proof["claim"]["speed_factors"][1]) * 10)]


def _margin_torque_dropped(doc: dict[str, Any]) -> None:
    proof = doc["further_proofs"][_margin_index(doc, "periodic")]
    proof["claim"]["torque_bound"] = None  # the spec declares a limit: the margin must carry it


def _torque(doc: dict[str, Any]) -> None:
    doc["claim"]["torque_bound"] = "10"  # within the limit, below the recomputed bound


def _chord(doc: dict[str, Any]) -> None:
    doc["grid"]["remainders"][7] = [q(F(x) / 2) for x in doc["grid"]["remainders"][7]]


def _phases(doc: dict[str, Any]) -> None:
    ph = [F(x) for x in doc["grid"]["phases"]]
    ph[1] = (ph[0] + ph[1]) / 2  # the grid no longer matches the chord data it carries
    doc["grid"]["phases"] = [q(x) for x in ph]


def _margin_matrix(doc: dict[str, Any]) -> None:
    proof = doc["further_proofs"][_margin_index(doc, "periodic")]
    proof["P"][3] = _indefinite(proof["P"][3])


TAMPERINGS: list[tuple[str, Callable[[dict[str, Any]], None], tuple[str, ...]]] = [
    ("a P(t) entry", _p_entry, ("P[5]",)),
    ("the rate above Floquet", _rate, ("claim.decay_rate",)),
    ("the level c doubled", _level, ("claim.region_level",)),
    ("b halved", _b, ("claim.e23_bound",)),
    ("e0 claimed inside", _e0, ("claim.initial_error_inside",)),
    # At ten times the margin the feed-forward alone is 100× its value: the torque bound the
    # file states is recomputed at the new factor and fails.
    ("a speed factor ×10", _speed_factor, ("further_proofs[", "claim.torque_bound")),
    ("the margin's torque bound dropped", _margin_torque_dropped, ("further_proofs[", "torque")),
    ("the torque bound lowered", _torque, ("claim.torque_bound",)),
    ("a chord enclosure halved", _chord, ("grid.remainders",)),
    ("a grid phase moved", _phases, ("grid.",)),
    ("the margin certificate's matrix", _margin_matrix, ("further_proofs[", "P[3]")),
]


@pytest.mark.parametrize(("what", "tamper", "names"), TAMPERINGS, ids=[t[0] for t in TAMPERINGS])
def test_each_tampering_is_rejected_naming_its_element(
    what: str, tamper: Callable[[dict[str, Any]], None], names: tuple[str, ...]
) -> None:
    doc, spec = honest(CASE)
    tamper(doc)
    result = verify(doc, spec)
    assert not result.valid, what
    assert result.covered == ()
    for name in names:
        assert name in result.reason, result.reason


def test_a_periodic_torque_bound_above_the_limit_is_rejected(tmp_path: Path) -> None:
    doc, _ = honest(CASE)
    text = (
        (CERTS / CASE / "gains.yaml").read_text().replace("wheel_torque: 20 ", "wheel_torque: 15 ")
    )
    spec, _ = write_spec(tmp_path, text)
    rehash(doc, spec)
    result = verify(doc, spec)
    assert not result.valid
    assert "claim.torque_bound: the proved bound" in result.reason
    assert "exceeds limits.wheel_torque = 15 N m" in result.reason


def test_a_periodic_file_without_its_torque_bound_is_rejected_against_a_limit() -> None:
    doc, spec = honest(CASE)
    doc["claim"]["torque_bound"] = None
    result = verify(doc, spec)
    assert not result.valid
    assert (
        "the spec declares limits.wheel_torque = 20 N m; the certificate proves no torque bound"
        in result.reason
    )


# -------------------------------------------------------------------------------------------
# Schema versions and roles
# -------------------------------------------------------------------------------------------


def test_a_schema_version_1_file_still_verifies() -> None:
    doc, spec = honest("paper-table1")
    del doc["further_proofs"]
    doc["schema_version"] = 1
    result = verify(doc, spec)
    assert result.valid, result.reason
    assert {c.kind for c in result.covered} == {ClaimKind.RATE, ClaimKind.REGION, ClaimKind.TORQUE}


def test_a_schema_version_1_file_with_further_proofs_is_rejected() -> None:
    doc, spec = honest("paper-table1")
    doc["schema_version"] = 1
    result = verify(doc, spec)
    assert not result.valid
    assert "further_proofs: not a field of a common certificate of schema version 1" in (
        result.reason
    )


def test_an_unknown_schema_version_is_an_input_error() -> None:
    doc, spec = honest("paper-table1")
    doc["schema_version"] = 3
    with pytest.raises(InputError, match="schema_version: expected one of 1, 2"):
        verify(doc, spec)


def test_a_further_proof_must_prove_what_its_role_says() -> None:
    doc, spec = honest("paper-table1")
    margin = copy.deepcopy(doc["further_proofs"][1])
    margin["role"] = "local_rate"  # a region-holding proof at [1, K] is not a local rate
    doc["further_proofs"] = [margin]
    result = verify(doc, spec)
    assert not result.valid
    assert "further_proofs[0].role: a local_rate proof is local" in result.reason


def test_a_further_proof_is_proved_not_read() -> None:
    doc, spec = honest("paper-table1")
    doc["further_proofs"][0]["claim"]["decay_rate"] = q(F(1, 4))  # above the Floquet 0.207
    result = verify(doc, spec)
    assert not result.valid
    assert result.reason.startswith("further_proofs[0].")
    assert "claim.decay_rate" in result.reason


@pytest.mark.slow
def test_a_6d_region_file_verifies_and_a_margin_leaving_e0_behind_is_rejected(
    tmp_path: Path, capsys: Any
) -> None:
    # Full symmetric gains (the 6-D path) from a declared initial state: check writes the
    # region claim and the local rate, and verify re-proves both.  The robot starts on the
    # reference's velocity, so at speed k the initial error gains q̇*(0)(1 − k), which the thin
    # region cannot hold above k = 1: the file has no speed-margin proof, and one forged from
    # the region's own P(t) at [1, 1.05] is rejected for the initial error at 1.05, the
    # requirement a margin must carry at every factor.
    gains = Path(__file__).parent / "analyses" / "periodic_cases" / "coupled-circle-start.yaml"
    cert = tmp_path / "certificate.json"
    assert main(["check", str(gains), "--certificate", str(cert), "--format", "json"]) == 0
    capsys.readouterr()
    assert main(["verify", str(cert), "--spec", str(gains), "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    kinds = {(c["claim"], c["proof"]) for c in out["covered"]}
    assert ("region", "claim") in kinds
    assert not any(kind == "speed_margin" for kind, _ in kinds)
    doc = json.loads(cert.read_text())
    forged = {k: copy.deepcopy(v) for k, v in doc.items() if k in _PROOF_KEYS}
    forged["role"] = "speed_margin"
    forged["claim"]["speed_factors"] = ["1", "21/20"]
    forged["claim"]["torque_bound"] = None  # reported only: the spec declares no limit
    doc["further_proofs"] = [forged]
    result = verify(doc, load_spec(gains))
    assert not result.valid
    assert result.reason.startswith("further_proofs[0]."), result.reason
    assert "claim.initial_error_inside: the initial error at speed factor 1.05" in result.reason


#: The keys of a periodic proof (the main one's, copied into a further proof).
_PROOF_KEYS = ("method", "claim", "grid", "P", "Y", "margins")


@settings(max_examples=60, deadline=None)
@given(
    entries=st.lists(st.integers(-6, 6), min_size=21, max_size=21),
    shift=st.integers(-3, 12),
    den=st.integers(1, 7),
)
def test_the_exact_pivots_are_the_ratios_of_leading_minors(
    entries: list[int], shift: int, den: int
) -> None:
    # Sylvester: M ≻ 0 iff every leading principal minor Δ_k > 0, and then the LDLᵀ pivots are
    # Δ_k/Δ_{k−1}; the minors here are determinants of the leading blocks (python-flint's
    # fmpq_mat.det), independent of the fraction-free elimination under test.  Symmetric
    # 6×6 rationals, definite or not (zero leading minors included: entries are small).
    M = fmpq_mat(6, 6)
    it = iter(entries)
    for i in range(6):
        for j in range(i, 6):
            v = fmpq(next(it) + (shift if i == j else 0), den)
            M[i, j] = M[j, i] = v
    minors = []
    for k in range(1, 7):
        block = fmpq_mat(k, k, [M[i, j] for i in range(k) for j in range(k)])
        minors.append(block.det())
    got = _min_pivot_if_positive_definite(M)
    if all(m > 0 for m in minors):
        pivots = [minors[0]] + [minors[k] / minors[k - 1] for k in range(1, 6)]
        assert got == min(pivots)
    else:
        assert got is None
