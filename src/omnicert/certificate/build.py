"""Certificate documents: built from proved certificates, and from a check's results.

A document holds the header (the spec, the input's hash, the factorisation), the main proof, the
further proofs with their roles, and the robust section when the spec has a ``plant:`` box, every
number exact text (docs/threat-model.md#format).  :func:`check_certificate` decides what a check
writes: the certificate the verdict rests on as the main proof (:mod:`omnicert.analyses.lyapunov`),
or the robust proofs alone when no nominal certificate was made (docs/methods/robust.md).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from omnicert._version import __version__
from omnicert.certificate.codec import point_text, velocity_set_json
from omnicert.certificate.format import (
    CERTIFICATE_KIND,
    CERTIFICATE_SCHEMA_VERSION,
    COMMON_STATEMENT,
    FACTORISATION,
    PERIODIC_STATEMENT,
    ProofRole,
)
from omnicert.core.spec import Spec
from omnicert.numeric.numbers import rational_matrix_text, rational_text
from omnicert.proofs.common import CommonCertificate
from omnicert.proofs.periodic import PeriodicCertificate

if TYPE_CHECKING:
    from omnicert.analyses.records import AnalysisResult, LmiProofs

__all__ = [
    "CheckCertificate",
    "FurtherProof",
    "certificate_document",
    "check_certificate",
    "lmi_certificate_document",
    "periodic_certificate_document",
    "robust_certificate_document",
]


#: A further proof to write: its role and its certificate (with the periodic torque bound, if
#: one was proved over its Ω(t); a common certificate carries its own).
FurtherProof = tuple[ProofRole, "CommonCertificate | PeriodicCertificate", Fraction | None]


def _header(spec: Spec, versions: Mapping[str, str]) -> dict[str, Any]:
    return {
        "kind": CERTIFICATE_KIND,
        "schema_version": CERTIFICATE_SCHEMA_VERSION,
        "omnicert_version": __version__,
        "input": {"path": spec.source.path, "sha256": spec.source.sha256},
        "spec": json.loads(spec.document),
        "error_dynamics": FACTORISATION,
    }


def _claim(
    statement: str, cert: CommonCertificate | PeriodicCertificate, torque_bound: Fraction | None
) -> dict[str, Any]:
    """The claim of a certificate's proof part: what is proved, with its exact numbers."""
    return {
        "statement": statement,
        "speed_factors": [rational_text(k) for k in cert.factors],
        "decay_rate": rational_text(cert.alpha),
        "e23_bound": rational_text(cert.e23_bound),
        "region_level": rational_text(cert.level) if cert.level is not None else None,
        "initial_error_inside": cert.initial_error_inside,
        "torque_bound": rational_text(torque_bound) if torque_bound is not None else None,
    }


def _common_proof(cert: CommonCertificate) -> dict[str, Any]:
    """The proof part of a common-P certificate: method, claim and witnesses."""
    points, discs = cert.velocities.pieces(cert.factors, cert.e23_bound)
    return {
        "method": "common",
        "claim": _claim(COMMON_STATEMENT, cert, cert.torque_bound),
        "velocity_set": velocity_set_json(cert.velocities),
        "pieces": {
            "points": [point_text(p) for p in points],
            "discs": [{"centre": point_text(c), "radius": rational_text(r)} for c, r in discs],
        },
        "P": rational_matrix_text(cert.P),
        "multipliers": [rational_text(x) for x in cert.multipliers],
        "margins": {"min_pivot": rational_text(cert.min_pivot)},
    }


def _periodic_proof(cert: PeriodicCertificate, torque_bound: Fraction | None) -> dict[str, Any]:
    """The proof part of a periodic certificate: the grid, every P_k and Y_k, exact."""
    chord = cert.chord
    return {
        "method": "periodic",
        "claim": _claim(PERIODIC_STATEMENT, cert, torque_bound),
        "grid": {
            "phases": [rational_text(x) for x in chord.phases],
            "chord_points": [point_text(p) for p in chord.points],
            "remainders": [point_text(r) for r in chord.remainders],
        },
        "P": [rational_matrix_text(M) for M in cert.P],
        "Y": [rational_matrix_text(M) for M in cert.Y],
        "margins": {"min_pivot": rational_text(cert.min_pivot)},
    }


def _document(
    spec: Spec,
    main: dict[str, Any],
    versions: Mapping[str, str],
    further: Sequence[FurtherProof],
) -> dict[str, Any]:
    doc = _header(spec, versions)
    doc.update(main)
    doc["further_proofs"] = [
        {
            "role": role.value,
            **(
                _common_proof(cert)
                if isinstance(cert, CommonCertificate)
                else _periodic_proof(cert, torque)
            ),
        }
        for role, cert, torque in further
    ]
    doc["versions"] = dict(versions)
    return doc


def certificate_document(
    spec: Spec,
    cert: CommonCertificate,
    versions: Mapping[str, str],
    further: Sequence[FurtherProof] = (),
) -> dict[str, Any]:
    """The JSON document of a common-P certificate (exact numbers as "p/q" text).

    ``cert`` is the main claim (the one the spec's requirements are checked against); each of
    ``further`` is written as its own proof, which ``verify`` re-proves from scratch too.
    """
    return _document(spec, _common_proof(cert), versions, further)


def periodic_certificate_document(
    spec: Spec,
    cert: PeriodicCertificate,
    versions: Mapping[str, str],
    torque_bound: Fraction | None = None,
    further: Sequence[FurtherProof] = (),
) -> dict[str, Any]:
    """The JSON document of a periodic certificate, with its torque bound over Ω(t) if proved.

    As :func:`certificate_document`: ``cert`` is the main claim, ``further`` the other proofs.
    """
    return _document(spec, _periodic_proof(cert, torque_bound), versions, further)


def lmi_certificate_document(
    spec: Spec, proofs: LmiProofs, versions: Mapping[str, str]
) -> dict[str, Any] | None:
    """The certificate file of the ``lmi`` entry's result: every proof it made, or None.

    The main proof is the certificate the entry reports (``proofs.certificate_method``: common
    or periodic); the further proofs are the local rate's certificate when it proves a faster
    rate than the main one, and every speed-margin certificate that covers a factor above 1
    (docs/threat-model.md#format).  ``proofs`` is the entry's ``AnalysisResult.data``.
    """
    further: list[FurtherProof] = []
    main: CommonCertificate | PeriodicCertificate
    local: CommonCertificate | PeriodicCertificate | None
    if proofs.certificate_method == "periodic" and proofs.periodic_certificate is not None:
        main, local = proofs.periodic_certificate, proofs.periodic_local_certificate
    elif proofs.certificate is not None:
        main, local = proofs.certificate, proofs.local_certificate
    else:
        return None
    if local is not None and local.alpha > main.alpha:
        further.append((ProofRole.LOCAL_RATE, local, None))
    for margin in (proofs.speed_certificate, proofs.periodic_speed_certificate):
        if margin is not None and max(margin.factors) > 1:
            further.append((ProofRole.SPEED_MARGIN, margin, margin.torque_bound))
    if isinstance(main, PeriodicCertificate):
        return periodic_certificate_document(
            spec, main, versions, proofs.periodic_torque_bound, further
        )
    return certificate_document(spec, main, versions, further)


def robust_certificate_document(
    spec: Spec, robust: Mapping[str, Any], versions: Mapping[str, str]
) -> dict[str, Any]:
    """A certificate file whose only proof is the ``robust`` section (method ``robust``).

    Written when the robust analysis proves the ``plant:`` box but no nominal LMI certificate
    was made (the ``lmi`` analysis not requested, or not certifying): the verdict of such a spec
    rests on the robust proofs alone (docs/methods/robust.md), and ``verify`` re-proves them.
    """
    assert spec.plant is not None
    doc = _header(spec, versions)
    doc["method"] = "robust"
    doc["robust"] = dict(robust)
    doc["versions"] = dict(versions)
    return doc


@dataclass(frozen=True, slots=True, repr=False)
class CheckCertificate:
    """The certificate file of one check: its document, the analysis it is for, and a note.

    Attributes
    ----------
    document
        The certificate's JSON object, or None when no analysis certified anything to write.
    analysis
        The analysis whose record names the file (``lmi`` or ``robust``), or None.
    note
        What the user should know about the file (why there is none; a robust section that is
        missing for a spec with a ``plant:`` box), or "".
    """

    document: dict[str, Any] | None
    analysis: str | None
    note: str

    def __repr__(self) -> str:
        if self.document is None:
            return f"CheckCertificate(no file: {self.note})"
        method = self.document.get("method")
        parts = [f"{method} certificate of the {self.analysis} record"]
        if method != "robust":
            further = len(self.document.get("further_proofs") or ())
            parts.append(f"main proof and {further} further")
            if "robust" in self.document:
                parts.append("robust section")
        if self.note:
            parts.append(self.note)
        return f"CheckCertificate({', '.join(parts)})"


def check_certificate(
    spec: Spec,
    lmi: AnalysisResult | None,
    robust: AnalysisResult | None,
    versions: Mapping[str, str],
) -> CheckCertificate:
    """The certificate file of a check from its ``lmi`` and ``robust`` results.

    The main proof is the certificate the verdict rests on (:mod:`omnicert.analyses.lyapunov`);
    a robust section is added when the robust analysis proved the ``plant:`` box; with no
    nominal certificate the robust proofs alone make the file (docs/threat-model.md#format).
    """
    from omnicert.analyses.records import LmiProofs
    from omnicert.analyses.robust import RobustProofs

    robust_section = None
    proved = robust.data if robust is not None else None
    if isinstance(proved, RobustProofs) and proved.certificate and proved.facts:
        from omnicert.certificate.robust import robust_document

        robust_section = robust_document(spec, proved.certificate, proved.facts)
    doc = None
    if lmi is not None and isinstance(lmi.data, LmiProofs):
        doc = lmi_certificate_document(spec, lmi.data, versions)
    if doc is None and robust_section is not None:
        robust_only = robust_certificate_document(spec, robust_section, versions)
        return CheckCertificate(robust_only, "robust", "")
    if doc is None:
        return CheckCertificate(None, None, "no LMI certificate to write (the LMI did not certify)")
    note = ""
    if robust_section is not None:
        doc["robust"] = robust_section
    elif spec.plant is not None:
        note = (
            "the file has no robust section (the robust analysis did not certify): verify "
            "rejects it for this spec, whose plant: box it does not cover"
        )
    return CheckCertificate(doc, "lmi", note)
