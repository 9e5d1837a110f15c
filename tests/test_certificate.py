"""Certificate files and `omnicert verify`: the committed certificate proves, tampering fails."""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from omnicert.certificate import CertificateFile, ProofRole, read_certificate, verify_document
from omnicert.certificate.codec import Malformed, Rejected
from omnicert.cli import main
from omnicert.input.load import load_spec, spec_from_document

ROOT = Path(__file__).resolve().parents[1]
CERT = ROOT / "certificates" / "paper-table1" / "certificate.json"
GAINS = ROOT / "certificates" / "paper-table1" / "gains.yaml"


def rebuild(doc: Any) -> Any:
    return spec_from_document(doc)


@pytest.fixture(scope="module")
def document() -> dict[str, Any]:
    return read_certificate(CERT)


def verify(doc: dict[str, Any], spec: Any = None) -> Any:
    return verify_document(doc, rebuild, spec)


def q(x: Fraction) -> str:
    return f"{x.numerator}/{x.denominator}"


def test_committed_certificate_is_valid_through_cli() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "omnicert", "verify", str(CERT), "--spec", str(GAINS)],
        capture_output=True,
        text=True,
        check=False,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "VALID" in proc.stdout


def test_committed_certificate_is_about_the_example(document: dict[str, Any]) -> None:
    spec = load_spec(GAINS)
    assert document["input"]["sha256"] == spec.source.sha256
    result = verify(document, spec)
    assert result.valid, result.reason
    claim = document["claim"]
    assert claim["initial_error_inside"] is True
    assert 0 < float(Fraction(claim["decay_rate"])) < 0.207


def test_a_certificate_file_is_split_into_its_parts(document: dict[str, Any]) -> None:
    spec = load_spec(GAINS)
    parsed = CertificateFile.parse(document)
    assert (parsed.schema_version, parsed.method) == (2, "common")
    assert parsed.input_sha256 == spec.source.sha256
    assert parsed.spec_document == json.loads(spec.document)
    assert parsed.main is not None and parsed.main.name == "claim"
    assert parsed.main.fields["claim"] == document["claim"]
    assert "spec" not in parsed.main.fields  # the header is not part of the proof
    further = list(parsed.further_proofs())
    assert [(p.name, p.role, p.method) for p in further] == [
        ("further_proofs[0]", ProofRole.LOCAL_RATE, "common"),
        ("further_proofs[1]", ProofRole.SPEED_MARGIN, "common"),
    ]
    assert parsed.robust is None


def test_a_further_proof_is_read_only_when_it_is_reached(document: dict[str, Any]) -> None:
    # The header is checked at once; a defect of a further proof shows when the iteration reaches
    # it, after the proofs before it (verify proves each before reading the next).
    doc = copy.deepcopy(document)
    doc["further_proofs"][1]["role"] = "trust_me"
    parsed = CertificateFile.parse(doc)
    proofs = parsed.further_proofs()
    assert next(proofs).role is ProofRole.LOCAL_RATE
    with pytest.raises(Malformed, match=r"further_proofs\[1\]\.role: 'trust_me'"):
        next(proofs)
    doc["extra"] = 1
    with pytest.raises(Rejected, match="extra: not a field of a common certificate"):
        CertificateFile.parse(doc)


def test_rate_just_above_the_truth_fails(document: dict[str, Any]) -> None:
    doc = copy.deepcopy(document)
    # The local linearised rate at w = 0.5 is 0.20700 (exact eigenvalues); no certificate may
    # claim more, whatever its region.
    doc["claim"]["decay_rate"] = q(Fraction(0.2070031) * (1 + Fraction(1, 10**6)))
    assert not verify(doc).valid


def test_P_moved_past_its_smallest_eigenvalue_fails(document: dict[str, Any]) -> None:
    doc = copy.deepcopy(document)
    P = np.array([[float(Fraction(x)) for x in row] for row in doc["P"]])
    lam, vec = np.linalg.eigh(P)
    Q = P - (1 + 1e-6) * lam[0] * np.outer(vec[:, 0], vec[:, 0])
    Q = 0.5 * (Q + Q.T)
    doc["P"] = [[q(Fraction(float(x))) for x in row] for row in Q]
    result = verify(doc)
    assert not result.valid
    assert "positive definite" in result.reason or "decrease" in result.reason


def test_velocity_set_smaller_than_the_reference_fails(document: dict[str, Any]) -> None:
    doc = copy.deepcopy(document)
    r = Fraction(doc["velocity_set"]["radius"])
    doc["velocity_set"]["radius"] = q(r * (1 - Fraction(1, 10**6)))
    result = verify(doc)
    assert not result.valid
    assert "disc radius" in result.reason


@pytest.mark.parametrize(
    ("field", "scale"),
    [("e23_bound", 1 - Fraction(1, 10**3)), ("region_level", 1 + Fraction(1, 10**3))],
)
def test_region_tampering_fails(document: dict[str, Any], field: str, scale: Fraction) -> None:
    doc = copy.deepcopy(document)
    doc["claim"][field] = q(Fraction(doc["claim"][field]) * scale)
    assert not verify(doc).valid


def test_initial_error_outside_fails(document: dict[str, Any]) -> None:
    doc = copy.deepcopy(document)
    doc["spec"]["initial_state"]["pose"] = ["0", "0", "0.5"]  # a 1.07 rad heading error
    result = verify(doc)
    assert not result.valid
    assert "initial error" in result.reason


def test_other_spec_fails_by_hash(tmp_path: Path, document: dict[str, Any]) -> None:
    other = tmp_path / "gains.yaml"
    other.write_text(GAINS.read_text().replace("angular_rate: 0.5", "angular_rate: 0.6"))
    assert not verify(document, load_spec(other)).valid
    assert main(["verify", str(CERT), "--spec", str(other)]) == 1


def test_malformed_certificate_is_an_input_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "cert.json"
    bad.write_text('{"kind": "omnicert-lyapunov-certificate", "schema_version": 1, "P": 3')
    assert main(["verify", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and str(bad) in err
    doc = read_certificate(CERT)
    doc["P"] = [["x"] * 6] * 6
    bad.write_text(json.dumps(doc))
    assert main(["verify", str(bad)]) == 2


def test_certificate_round_trip(tmp_path: Path) -> None:
    out = tmp_path / "c.json"
    code = main(
        ["check", str(GAINS), "--analyses", "lmi", "--certificate", str(out), "--format", "json"]
    )
    assert code == 0
    doc = read_certificate(out)
    assert verify(doc, load_spec(GAINS)).valid
    # Every number of the claim is an exact rational written as text.
    for key in ("decay_rate", "e23_bound", "region_level"):
        Fraction(doc["claim"][key])
    assert math.isclose(float(Fraction(doc["claim"]["region_level"])), 1.0, rel_tol=1e-3)
