"""Certificate files: write them, read them, and re-prove them from scratch (``omnicert verify``).

A certificate file holds everything its claim rests on, as exact rationals written as text
("p/q"): the spec (the validated input), the velocity set S, the Lyapunov matrix P and the
discs' multipliers, the rate α, the region (level c and e23 interval b), the speed factors
covered, the torque bound, and the versions that produced it.  Schema version 2 holds the main
proof (the claim the spec's requirements are checked against) and ``further_proofs``: the best
local rate's and the speed margins' certificates, each a whole proof (docs/threat-model.md#format).
Version 1 files (one proof) are still read and verified.

``verify`` recomputes, never trusts (``docs/threat-model.md``).  It rebuilds the spec and
compares it with ``--spec``; proves that S is bounded, re-enumerates its vertices from the
H-description and compares them and the pieces with the file's, and proves that S holds every
reference velocity (:mod:`omnicert.proofs.velocity_set`); rebuilds every matrix from the decimal
inputs and proves every matrix inequality by exact LDLᵀ, that Ω lies in the e23 interval and
holds the initial error (:mod:`omnicert.proofs.common`, :mod:`omnicert.proofs.periodic`, with the
chord data rebuilt from the spec); recomputes the torque bound; and checks that the proved
claim meets every requirement the spec declares (:mod:`omnicert.proofs.requirements`).  A field
it does not know, or a declared value it cannot re-derive, makes the certificate INVALID with
the field named.  Every proof of a file is re-proved; ``VerifyResult.covered`` says which
claims (rate, region, speed margin, torque) each one covered.
"""

from __future__ import annotations

import enum
import itertools
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any

from flint import fmpq, fmpq_mat

from omnicert._version import __version__
from omnicert.core.spec import Spec
from omnicert.errors import InputError
from omnicert.files import write_atomic
from omnicert.numeric.exact import (
    inverse_diagonal_entry,
    polytope_vertices,
    prove_positive_definite,
)
from omnicert.numeric.numbers import read_rational, read_rational_matrix
from omnicert.proofs.common import CommonCertificate, verify_common
from omnicert.proofs.periodic import (
    PeriodicCertificate,
    chord_data,
    scale_chord,
    verify_chord_enclosure,
    verify_periodic,
    with_declared_chords,
)
from omnicert.proofs.requirements import (
    ProvedClaim,
    min_region_held,
    missing_torque_bound,
    unmet_requirements,
)
from omnicert.proofs.torque import periodic_torque_bound
from omnicert.proofs.torque_bound import certified_torque_bound
from omnicert.proofs.velocity_set import MAX_NORMALS, Point, VelocitySet, verify_velocity_set

if TYPE_CHECKING:
    from omnicert.analyses.records import AnalysisResult
    from omnicert.proofs.robust import RobustFacts

__all__ = [
    "CERTIFICATE_KIND",
    "CERTIFICATE_SCHEMA_VERSION",
    "COMMON_STATEMENT",
    "PERIODIC_STATEMENT",
    "CheckCertificate",
    "ClaimKind",
    "CoveredClaim",
    "FurtherProof",
    "ProofRole",
    "SpecBuilder",
    "VerifyResult",
    "certificate_document",
    "check_certificate",
    "lmi_certificate_document",
    "periodic_certificate_document",
    "read_certificate",
    "verify_document",
    "write_certificate",
]

#: Rebuilds a Spec from a stored document (``omnicert.input.load.spec_from_document``); passed in by
#: the caller because reading specs belongs to the layer above this one.
SpecBuilder = Callable[[Mapping[str, Any]], Spec]

CERTIFICATE_KIND = "omnicert-lyapunov-certificate"
#: 2: the main proof and its ``further_proofs`` (docs/threat-model.md#format).  Files of
#: schema version 1 (one proof, no ``further_proofs``) are still read and verified.
CERTIFICATE_SCHEMA_VERSION = 2
_READABLE_VERSIONS = (1, 2)
#: Largest certificate file read [bytes]; a periodic certificate with 512 intervals is < 2 MiB.
MAX_CERTIFICATE_BYTES = 16 << 20

#: The claim of each method, in words; ``verify`` accepts no other text for it.
COMMON_STATEMENT = (
    "every tracking error starting in Ω = {eᵀPe ≤ c} stays in Ω and its norm decays "
    "at least as fast as e^(−α t), for the declared trajectory run at any speed "
    "factor in the covered range"
)
PERIODIC_STATEMENT = (
    "every tracking error starting in Ω(t0) = {eᵀP(t0)e ≤ c} stays in Ω(t) and its "
    "norm decays at least as fast as e^(−α t); P(t) is piecewise linear and periodic "
    "on the grid of phases, and the same P(phase) holds for the declared trajectory "
    "run at any speed factor in the covered range; without a level the claim is "
    "local (c → 0)"
)

_FACTORISATION = (
    "ė = A(x2*(t) + e23·ê3)·e: C(e2)e2 = a·e23·(e22, −e21, 0) is factorised in e23 "
    "(docs/methods/common-lmi.md#nonlinear-term); Ω = {eᵀPe ≤ c} ⊂ {|e23| ≤ b}"
)


def _q(x: Fraction) -> str:
    return f"{x.numerator}/{x.denominator}" if x.denominator != 1 else str(x.numerator)


def _fmpq_text(x: fmpq) -> str:
    return f"{int(x.p)}/{int(x.q)}" if int(x.q) != 1 else str(int(x.p))


def _velocity_set_json(S: VelocitySet) -> dict[str, Any]:
    if S.kind == "disc":
        return {"kind": "disc", "radius": _q(S.radius), "yaw": _q(S.yaw)}
    return {
        "kind": "polytope",
        "normals": [[_q(x) for x in n] for n in S.normals],
        "offsets": [_q(c) for c in S.offsets],
        "vertices": [[_q(x) for x in v] for v in S.vertices],
    }


class ProofRole(enum.Enum):
    """What a further proof of a certificate file stands for (docs/threat-model.md#format)."""

    #: The best local rate (b = 0, c → 0), when the main claim's region proves less.
    LOCAL_RATE = "local_rate"
    #: The claim on a range of speed factors [1, K] (or [0, K]) at the required rate.
    SPEED_MARGIN = "speed_margin"


class ClaimKind(enum.Enum):
    """The kinds of claim a certificate file can prove (``VerifyResult.covered``)."""

    RATE = "rate"
    REGION = "region"
    SPEED_MARGIN = "speed_margin"
    TORQUE = "torque"
    ROBUST_STABILITY = "robust_stability"
    ULTIMATE_BOUND = "ultimate_bound"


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
        "error_dynamics": _FACTORISATION,
    }


def _claim(
    statement: str, cert: CommonCertificate | PeriodicCertificate, torque_bound: Fraction | None
) -> dict[str, Any]:
    """The claim of a certificate's proof part: what is proved, with its exact numbers."""
    return {
        "statement": statement,
        "speed_factors": [_q(k) for k in cert.factors],
        "decay_rate": _q(cert.alpha),
        "e23_bound": _q(cert.e23_bound),
        "region_level": _q(cert.level) if cert.level is not None else None,
        "initial_error_inside": cert.initial_error_inside,
        "torque_bound": _q(torque_bound) if torque_bound is not None else None,
    }


def _common_proof(cert: CommonCertificate) -> dict[str, Any]:
    """The proof part of a common-P certificate: method, claim and witnesses."""
    points, discs = cert.velocities.pieces(cert.factors, cert.e23_bound)
    return {
        "method": "common",
        "claim": _claim(COMMON_STATEMENT, cert, cert.torque_bound),
        "velocity_set": _velocity_set_json(cert.velocities),
        "pieces": {
            "points": [[_q(x) for x in p] for p in points],
            "discs": [{"centre": [_q(x) for x in c], "radius": _q(r)} for c, r in discs],
        },
        "P": [[_fmpq_text(cert.P[i, j]) for j in range(6)] for i in range(6)],
        "multipliers": [_q(x) for x in cert.multipliers],
        "margins": {"min_pivot": _q(cert.min_pivot)},
    }


def _periodic_proof(cert: PeriodicCertificate, torque_bound: Fraction | None) -> dict[str, Any]:
    """The proof part of a periodic certificate: the grid, every P_k and Y_k, exact."""
    chord = cert.chord
    return {
        "method": "periodic",
        "claim": _claim(PERIODIC_STATEMENT, cert, torque_bound),
        "grid": {
            "phases": [_q(x) for x in chord.phases],
            "chord_points": [[_q(x) for x in p] for p in chord.points],
            "remainders": [[_q(x) for x in r] for r in chord.remainders],
        },
        "P": [[[_fmpq_text(M[i, j]) for j in range(6)] for i in range(6)] for M in cert.P],
        "Y": [[[_fmpq_text(M[i, j]) for j in range(6)] for i in range(6)] for M in cert.Y],
        "margins": {"min_pivot": _q(cert.min_pivot)},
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
    spec: Spec, method: str | None, data: Mapping[str, Any], versions: Mapping[str, str]
) -> dict[str, Any] | None:
    """The certificate file of the ``lmi`` entry's result: every proof it made, or None.

    The main proof is the certificate the entry reports (``method``: common or periodic);
    the further proofs are the local rate's certificate when it proves a faster rate than the
    main one, and every speed-margin certificate that covers a factor above 1
    (docs/threat-model.md#format).  ``data`` is the entry's ``AnalysisResult.data``.
    """
    periodic = data.get("periodic_certificate")
    common = data.get("certificate")
    further: list[FurtherProof] = []
    main: CommonCertificate | PeriodicCertificate
    if method == "periodic" and isinstance(periodic, PeriodicCertificate):
        main = periodic
        local = data.get("periodic_local_certificate")
    elif isinstance(common, CommonCertificate):
        main = common
        local = data.get("local_certificate")
    else:
        return None
    if isinstance(local, CommonCertificate | PeriodicCertificate) and local.alpha > main.alpha:
        further.append((ProofRole.LOCAL_RATE, local, None))
    for key in ("speed_certificate", "periodic_speed_certificate"):
        margin = data.get(key)
        if isinstance(margin, CommonCertificate | PeriodicCertificate) and max(margin.factors) > 1:
            further.append((ProofRole.SPEED_MARGIN, margin, margin.torque_bound))
    if isinstance(main, PeriodicCertificate):
        torque = data.get("periodic_torque_bound")
        return periodic_certificate_document(
            spec, main, versions, torque if isinstance(torque, Fraction) else None, further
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


@dataclass(frozen=True, slots=True)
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
    robust_section = None
    if robust is not None and robust.data.get("certificate") is not None:
        from omnicert.proofs.robust import robust_document

        robust_section = robust_document(spec, *robust.data["certificate"])
    doc = None
    if lmi is not None:
        method = lmi.data.get("certificate_method", "common")
        doc = lmi_certificate_document(spec, method, lmi.data, versions)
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


def write_certificate(path: str | Path, document: Mapping[str, Any]) -> None:
    """Write a certificate document atomically."""
    write_atomic(path, json.dumps(document, indent=1, sort_keys=False) + "\n")


@dataclass(frozen=True, slots=True)
class CoveredClaim:
    """One claim a verified file proves: its kind, which proof proves it, and in words.

    Attributes
    ----------
    kind
        Rate, region, speed margin or torque bound.
    proof
        ``"claim"`` (the main proof) or ``"further_proofs[i]"``.
    method
        ``"common"`` or ``"periodic"``.
    text
        What is proved, with its numbers.
    """

    kind: ClaimKind
    proof: str
    method: str
    text: str

    def to_json(self) -> dict[str, str]:
        """The JSON object of ``omnicert verify --format json`` (``covered``)."""
        return {
            "claim": self.kind.value,
            "proof": self.proof,
            "method": self.method,
            "text": self.text,
        }


@dataclass(frozen=True, slots=True)
class VerifyResult:
    """Outcome of ``omnicert verify``: valid, or the first failing condition.

    ``covered`` lists the claims proved (empty unless valid).
    """

    valid: bool
    reason: str
    checks: tuple[str, ...]
    covered: tuple[CoveredClaim, ...] = ()


class _Malformed(Exception):
    pass


class _Rejected(Exception):
    """A declared element that is not proved: the certificate is INVALID for the reason."""


#: The fields of a certificate of each method, and of its claim.  A field outside these is
#: something ``verify`` cannot re-derive, so the certificate is rejected (docs/threat-model.md).
#: The fields every certificate file has, whatever its method (and its optional robust section).
_FILE_FIELDS = {
    "kind",
    "schema_version",
    "omnicert_version",
    "method",
    "input",
    "spec",
    "error_dynamics",
    "versions",
    "robust",
}
_FIELDS = {
    "robust": _FILE_FIELDS,
    "common": _FILE_FIELDS | {"claim", "velocity_set", "pieces", "P", "multipliers", "margins"},
    "periodic": _FILE_FIELDS | {"claim", "grid", "P", "Y", "margins"},
}
#: The fields of a further proof of each method (schema version 2): its role, method, claim
#: and witnesses; the spec, input and versions are the file's.
_PROOF_FIELDS = {
    "common": {"role", "method", "claim", "velocity_set", "pieces", "P", "multipliers", "margins"},
    "periodic": {"role", "method", "claim", "grid", "P", "Y", "margins"},
}
_CLAIM_FIELDS = {
    "statement",
    "speed_factors",
    "decay_rate",
    "e23_bound",
    "region_level",
    "initial_error_inside",
    "torque_bound",
}
#: The statements verify accepts for each method: this version's, and the periodic one of
#: earlier builds (the committed certificates/coupled-circle), which claims less.
_STATEMENTS = {
    "common": (COMMON_STATEMENT,),
    "periodic": (
        PERIODIC_STATEMENT,
        "every tracking error starting in Ω(t0) = {eᵀP(t0)e ≤ c} stays in Ω(t) and its norm "
        "decays at least as fast as e^(−α t); P(t) is piecewise linear and periodic on the "
        "grid; without a level the claim is local (c → 0)",
    ),
}
#: Most grid intervals of a periodic certificate read (the search stops at 512).
MAX_GRID_INTERVALS = 4096


def _frac(x: Any, where: str) -> Fraction:
    return read_rational(x, where, _Malformed)


def _get(doc: Mapping[str, Any], key: str, kind: type | tuple[type, ...], where: str = "") -> Any:
    if key not in doc:
        raise _Malformed(f"{where}{key}: missing")
    value = doc[key]
    if not isinstance(value, kind):
        raise _Malformed(f"{where}{key}: wrong type")
    return value


def _point(raw: Any, where: str) -> Point:
    if not isinstance(raw, list) or len(raw) != 3:
        raise _Malformed(f"{where}: each must be 3 rationals")
    return (_frac(raw[0], where), _frac(raw[1], where), _frac(raw[2], where))


def _velocity_set_from(doc: Mapping[str, Any]) -> tuple[VelocitySet, list[Point] | None]:
    """S from its H-description (vertices enumerated here), and the vertices the file lists."""
    kind = _get(doc, "kind", str, "velocity_set.")
    if kind == "disc":
        if set(doc) - {"kind", "radius", "yaw"}:
            raise _Rejected("velocity_set: a disc has only a radius and a yaw rate")
        return VelocitySet(
            "disc",
            radius=_frac(doc.get("radius"), "velocity_set.radius"),
            yaw=_frac(doc.get("yaw"), "velocity_set.yaw"),
        ), None
    if kind != "polytope":
        raise _Malformed("velocity_set.kind: must be disc or polytope")
    if set(doc) - {"kind", "normals", "offsets", "vertices"}:
        raise _Rejected("velocity_set: a polytope has only normals, offsets and vertices")
    normals_raw = _get(doc, "normals", list, "velocity_set.")
    offsets_raw = _get(doc, "offsets", list, "velocity_set.")
    if len(normals_raw) != len(offsets_raw) or not normals_raw:
        raise _Malformed("velocity_set: normals and offsets differ in number")
    if len(normals_raw) > MAX_NORMALS:
        raise _Rejected(f"velocity_set.normals: {len(normals_raw)} planes (at most {MAX_NORMALS})")
    normals = [_point(n, "velocity_set.normals") for n in normals_raw]
    offsets = [_frac(c, "velocity_set.offsets") for c in offsets_raw]
    declared = None
    if "vertices" in doc:
        raw = _get(doc, "vertices", list, "velocity_set.")
        declared = [_point(v, "velocity_set.vertices") for v in raw]
    # The verifier derives the vertices itself; the listed ones are only compared with them.
    vertices = polytope_vertices(normals, offsets)
    S = VelocitySet(
        "polytope", normals=tuple(normals), offsets=tuple(offsets), vertices=tuple(vertices)
    )
    return S, declared


def _declared_pieces(doc: Mapping[str, Any]) -> tuple[list[Point], list[tuple[Point, Fraction]]]:
    pieces = _get(doc, "pieces", dict)
    if set(pieces) - {"points", "discs"}:
        raise _Rejected("pieces: only points and discs are read; verify cannot re-derive others")
    points = [_point(p, "pieces.points") for p in _get(pieces, "points", list, "pieces.")]
    discs = []
    for d in _get(pieces, "discs", list, "pieces."):
        if not isinstance(d, dict):
            raise _Malformed("pieces.discs: each must be {centre, radius}")
        discs.append((_point(d.get("centre"), "pieces.discs"), _frac(d.get("radius"), "radius")))
    return points, discs


def _matrix(rows: Any, n: int, where: str) -> fmpq_mat:
    return read_rational_matrix(rows, n, where, _Malformed)


def verify_document(
    document: Mapping[str, Any],
    rebuild: SpecBuilder,
    spec: Spec | None = None,
    file: str = "<certificate>",
) -> VerifyResult:
    """Re-prove a certificate document from scratch (see the module docstring).

    Parameters
    ----------
    document
        The certificate's JSON object.
    rebuild
        Builds a Spec from the stored spec document.
    spec
        The spec to check it against (``--spec``); default: the spec stored in the certificate.
    file
        The certificate's name, for error messages.

    Returns
    -------
    VerifyResult
        Valid only when every element is proved and the claim meets every requirement the
        spec declares; else the first failing element, named.

    Raises
    ------
    InputError
        When the document is not a well-formed certificate (exit 2 in the CLI).
    """
    checks: list[str] = []
    covered: list[CoveredClaim] = []
    try:
        _verify(document, rebuild, spec, checks, covered)
    except _Malformed as exc:
        raise InputError(file, None, None, "", f"malformed certificate: {exc}") from None
    except _Rejected as exc:
        return VerifyResult(False, str(exc), tuple(checks))
    return VerifyResult(True, "valid", tuple(checks), tuple(covered))


def _verify(
    doc: Mapping[str, Any],
    rebuild: SpecBuilder,
    given: Spec | None,
    checks: list[str],
    covered: list[CoveredClaim],
) -> None:
    """Prove every element of ``doc`` or raise :class:`_Rejected` naming the first that fails."""
    if doc.get("kind") != CERTIFICATE_KIND:
        raise _Malformed(f"kind: expected {CERTIFICATE_KIND!r}")
    version = doc.get("schema_version")
    if version not in _READABLE_VERSIONS or isinstance(version, bool):
        raise _Malformed(
            f"schema_version: expected one of {', '.join(map(str, _READABLE_VERSIONS))} "
            f"(this build writes {CERTIFICATE_SCHEMA_VERSION})"
        )
    method = _get(doc, "method", str)
    if method not in _FIELDS:
        raise _Malformed(f"method: {method!r} is not supported by this version")
    if method == "robust" and version < CERTIFICATE_SCHEMA_VERSION:
        raise _Malformed(f"method: 'robust' needs schema_version {CERTIFICATE_SCHEMA_VERSION}")
    further_field = {"further_proofs"} if version >= 2 and method != "robust" else set()
    fields = _FIELDS[method] | further_field
    unknown = sorted(set(doc) - fields)
    if unknown:
        raise _Rejected(
            f"{unknown[0]}: not a field of a {method} certificate of schema version {version}; "
            "verify cannot re-derive it"
        )
    section = _get(doc, "input", dict)
    if set(section) - {"path", "sha256"}:
        extra_key = sorted(set(section) - {"path", "sha256"})[0]
        raise _Rejected(f"input.{extra_key}: not a field of input; verify cannot re-derive it")
    spec = _spec_of(doc, rebuild, given, checks)
    if doc.get("error_dynamics") != _FACTORISATION:
        raise _Rejected("error_dynamics: not the factorisation this version proves with")
    if method == "robust":
        # The robust section is the whole proof (robust_certificate_document).
        if spec.plant is None:
            raise _Rejected("method: a robust certificate needs a spec that declares plant:")
        robust_checks, robust = _verify_robust(spec, doc)
        assert robust is not None
        checks.extend(robust_checks)
        covered.extend(_covered_robust(robust))
        return
    proved = _verify_proof(doc, method, spec, checks, "", main=True)
    unmet = unmet_requirements(spec, proved)
    if unmet:
        raise _Rejected("; ".join(unmet))
    checks.append(f"rate {float(proved.decay_rate):.6g} 1/s meets the requirement")
    if spec.initial_state is not None:
        checks.append("the spec's initial state is inside the proved region")
    if spec.limits is not None and proved.torque_bound is not None:
        checks.append(
            f"the proved torque bound {float(proved.torque_bound):.6g} N m is within "
            f"limits.wheel_torque = {float(spec.limits.wheel_torque):g} N m"
        )
    covered.extend(_covered(proved, "claim", method))
    further = doc.get("further_proofs", [])
    if not isinstance(further, list):
        raise _Malformed("further_proofs: expected a list of proofs")
    if len(further) > MAX_FURTHER_PROOFS:
        raise _Rejected(f"further_proofs: more than {MAX_FURTHER_PROOFS} proofs")
    for i, proof in enumerate(further):
        where = f"further_proofs[{i}]."
        if not isinstance(proof, dict):
            raise _Malformed(f"{where[:-1]}: expected an object")
        sub = _get(proof, "method", str, where)
        if sub not in _PROOF_FIELDS:
            raise _Malformed(f"{where}method: {sub!r} is not supported by this version")
        extra = sorted(set(proof) - _PROOF_FIELDS[sub])
        if extra:
            raise _Rejected(
                f"{where}{extra[0]}: not a field of a {sub} proof; verify cannot re-derive it"
            )
        role_raw = _get(proof, "role", str, where)
        try:
            role = ProofRole(role_raw)
        except ValueError:
            allowed = ", ".join(r.value for r in ProofRole)
            raise _Malformed(f"{where}role: {role_raw[:40]!r} (allowed: {allowed})") from None
        got = _verify_proof(proof, sub, spec, checks, where, main=False)
        _check_role(spec, role, got, where)
        covered.extend(_covered(got, where[:-1], sub, role))

    robust_checks, robust = _verify_robust(spec, doc)
    checks.extend(robust_checks)
    if robust is not None:
        covered.extend(_covered_robust(robust))


def _verify_robust(spec: Spec, doc: Mapping[str, Any]) -> tuple[list[str], RobustFacts | None]:
    """The ``robust`` section (``plant:``), re-proved by :mod:`omnicert.proofs.robust`."""
    from omnicert.proofs.robust import RobustRejected, verify_robust_section

    try:
        return verify_robust_section(spec, doc)
    except RobustRejected as exc:
        raise _Rejected(str(exc)) from None


def _covered_robust(facts: RobustFacts) -> list[CoveredClaim]:
    """The claims a verified robust section covers (docs/methods/robust.md)."""
    out = [
        CoveredClaim(
            ClaimKind.ROBUST_STABILITY,
            "robust",
            "robust",
            f"rate {float(facts.decay_rate):.6g} 1/s for every robot in the plant box",
        ),
        CoveredClaim(
            ClaimKind.ULTIMATE_BOUND,
            "robust",
            "robust",
            f"steady-state ‖e1,xy‖ ≤ {1000 * float(facts.position_error):.6g} mm and "
            f"|e13| ≤ {math.degrees(float(facts.heading_error)):.6g}° for every robot in the box",
        ),
    ]
    if facts.torque_bound is not None:
        out.append(
            CoveredClaim(
                ClaimKind.TORQUE,
                "robust",
                "robust",
                f"every wheel torque ≤ {float(facts.torque_bound):.6g} N m over the region, "
                "mismatch included",
            )
        )
    return out


#: Most further proofs read (a build writes at most two).
MAX_FURTHER_PROOFS = 8


def _verify_proof(
    proof: Mapping[str, Any], method: str, spec: Spec, checks: list[str], where: str, main: bool
) -> ProvedClaim:
    """Prove one proof (the file's main one, or a further one) from scratch; its claim."""
    section = _get(proof, "margins", dict, where)
    if set(section) - {"min_pivot"}:
        extra_key = sorted(set(section) - {"min_pivot"})[0]
        raise _Rejected(
            f"{where}margins.{extra_key}: not a field of margins; verify cannot re-derive it"
        )
    claim = _get(proof, "claim", dict, where)
    extra = sorted(set(claim) - _CLAIM_FIELDS)
    if extra:
        raise _Rejected(
            f"{where}claim.{extra[0]}: not a field of the claim; verify cannot re-derive it"
        )
    if claim.get("statement") not in _STATEMENTS[method]:
        raise _Rejected(f"{where}claim.statement: not the statement of a {method} certificate")
    # Whether e0 ∈ Ω is claimed follows from the claim's shape (a level, and an initial state in
    # the spec); the containment itself is proved with the rest.  Decided before the long proof.
    raw_level = claim.get("region_level")
    derived_inside = True if raw_level is not None and spec.initial_state is not None else None
    stated_inside = claim.get("initial_error_inside")
    if stated_inside != derived_inside:
        raise _Rejected(
            f"{where}claim.initial_error_inside: the file says {json.dumps(stated_inside)}, the "
            f"proof gives {json.dumps(derived_inside)}"
        )
    before = len(checks)
    try:
        proved, min_pivot = (
            _verify_common(proof, claim, spec, checks)
            if method == "common"
            else _verify_periodic(proof, claim, spec, checks, main)
        )
    except _Rejected as exc:
        raise _Rejected(f"{where}{exc}") from None
    if where:
        checks[before:] = [f"{where[:-1]}: {c}" for c in checks[before:]]
    margins = _get(proof, "margins", dict, where)
    stated_pivot = _frac(_get(margins, "min_pivot", (str, int), f"{where}margins."), "")
    if stated_pivot > min_pivot:
        raise _Rejected(
            f"{where}margins.min_pivot: the file states {float(stated_pivot):.6g}, the smallest "
            f"pivot proved is {float(min_pivot):.6g}"
        )
    assert (True if proved.initial_error_inside else None) == derived_inside
    return proved


def _check_role(spec: Spec, role: ProofRole, proved: ProvedClaim, where: str) -> None:
    """A further proof must prove what its role says.

    A local-rate proof is local, and its rate is reported, not required.  A speed-margin proof
    covers [1, K] with K > 1 and meets every requirement the spec declares at every factor it
    covers (docs/verdicts.md#speed-margin): the rate, the region holding the initial error, the
    torque bound within the limit, the ``min_region`` ball; and no nominal proof covers a
    ``plant:`` box.  The first requirement it lacks is named.
    """
    if role is ProofRole.LOCAL_RATE and proved.region_level is not None:
        raise _Rejected(f"{where}role: a local_rate proof is local (region_level null)")
    if role is ProofRole.SPEED_MARGIN:
        if len(proved.factors) != 2 or not min(proved.factors) <= 1 < max(proved.factors):
            raise _Rejected(
                f"{where}claim.speed_factors: a speed_margin proof covers [1, K] or [0, K] "
                "with K > 1"
            )
        unmet = unmet_requirements(spec, proved, speed_margin=True)
        if unmet:
            raise _Rejected(f"{where}role: a speed_margin proof lacks a requirement: {unmet[0]}")


def _covered(
    proved: ProvedClaim, proof: str, method: str, role: ProofRole | None = None
) -> list[CoveredClaim]:
    """The claims one verified proof covers (docs/threat-model.md#format)."""
    out: list[CoveredClaim] = []
    alpha = f"{float(proved.decay_rate):.6g} 1/s"
    lo, hi = min(proved.factors), max(proved.factors)
    if role is ProofRole.SPEED_MARGIN or hi > 1 or lo < 1:
        where = " on a region holding the initial error" if proved.initial_error_inside else ""
        if proved.torque_bound is not None:
            where += f", every wheel torque ≤ {float(proved.torque_bound):.6g} N m"
        if proved.min_region_held:
            where += ", Ω holding the ball of requirements.min_region"
        out.append(
            CoveredClaim(
                ClaimKind.SPEED_MARGIN,
                proof,
                method,
                f"rate {alpha}{where} at every speed factor in [{float(lo):g}, {float(hi):.6g}]",
            )
        )
        if role is ProofRole.SPEED_MARGIN:
            return out
    local = proved.region_level is None
    omega = "Ω(t)" if method == "periodic" else "Ω"
    out.append(
        CoveredClaim(
            ClaimKind.RATE,
            proof,
            method,
            f"rate {alpha}" + (" (local)" if local else f" on {omega}"),
        )
    )
    if not local:
        assert proved.region_level is not None
        held = ", holding the initial error" if proved.initial_error_inside else ""
        out.append(
            CoveredClaim(
                ClaimKind.REGION,
                proof,
                method,
                f"{omega} = {{eᵀP{'(t)' if method == 'periodic' else ''}e ≤ "
                f"{float(proved.region_level):.6g}}} invariant{held}",
            )
        )
    if proved.torque_bound is not None:
        out.append(
            CoveredClaim(
                ClaimKind.TORQUE,
                proof,
                method,
                f"every wheel torque ≤ {float(proved.torque_bound):.6g} N m over {omega}",
            )
        )
    return out


def _spec_of(
    doc: Mapping[str, Any], rebuild: SpecBuilder, given: Spec | None, checks: list[str]
) -> Spec:
    """The spec the claim is about: ``--spec`` when given (hash and content compared)."""
    stored_spec = _get(doc, "spec", dict)
    input_info = _get(doc, "input", dict)
    try:
        stored = rebuild(stored_spec)
    except InputError as exc:
        raise _Malformed(f"spec: {exc.message}") from None
    if given is None:
        checks.append(
            "spec rebuilt from the certificate (no --spec: its name and input hash are not "
            "checked against any file)"
        )
        return stored
    if given.source.sha256 != input_info.get("sha256"):
        raise _Rejected("input.sha256: the spec's SHA-256 differs from the certificate's")
    if json.loads(given.document) != stored_spec:
        raise _Rejected("spec: the spec's content differs from the spec stored in the certificate")
    checks.append("spec hash and content match")
    return given


def _claim_numbers(claim: Mapping[str, Any]) -> tuple[Fraction, Fraction, Fraction | None]:
    """The claim's rate α [1/s], e23 bound b [rad/s] and level c (None when local), ≥ 0."""
    alpha = _frac(claim.get("decay_rate"), "claim.decay_rate")
    b = _frac(claim.get("e23_bound"), "claim.e23_bound")
    raw = claim.get("region_level")
    level = None if raw is None else _frac(raw, "claim.region_level")
    if alpha < 0:
        raise _Rejected("claim.decay_rate: negative")
    if b < 0:
        raise _Rejected("claim.e23_bound: negative")
    if level is not None and level <= 0:
        raise _Rejected("claim.region_level: not positive")
    return alpha, b, level


def _factors(claim: Mapping[str, Any]) -> tuple[Fraction, ...]:
    raw = _get(claim, "speed_factors", list, "claim.")
    factors = tuple(_frac(k, "claim.speed_factors") for k in raw)
    if not factors or len(factors) > 2 or any(k < 0 for k in factors):
        raise _Malformed("claim.speed_factors: one or two non-negative rationals")
    return factors


def _verify_common(
    doc: Mapping[str, Any], claim: Mapping[str, Any], spec: Spec, checks: list[str]
) -> tuple[ProvedClaim, Fraction]:
    alpha, b, level = _claim_numbers(claim)
    factors = _factors(claim)
    S, declared_vertices = _velocity_set_from(_get(doc, "velocity_set", dict))
    why = verify_velocity_set(spec, S, declared_vertices)
    if why:
        raise _Rejected(why)
    bounded = "" if S.kind == "disc" else ", bounded (empty recession cone), vertices re-enumerated"
    checks.append(f"S holds every reference velocity ({S.describe()}{bounded})")
    points, discs = S.pieces(factors, b)
    stated_points, stated_discs = _declared_pieces(doc)
    if sorted(stated_points) != points:
        raise _Rejected("pieces.points: not the pieces of S ⊕ [−b, b]ê3 at the speed factors")
    if sorted(stated_discs) != discs:
        raise _Rejected("pieces.discs: not the disc pieces of S ⊕ [−b, b]ê3 at the speed factors")
    P = _matrix(doc.get("P"), 6, "P")
    multipliers = [_frac(x, "multipliers") for x in _get(doc, "multipliers", list)]
    result = verify_common(spec, P, multipliers, alpha, S, factors, b, level)
    if not result.ok:
        raise _Rejected(result.reason)
    assert result.min_pivot is not None
    checks.append(
        "P ≻ 0 and every decrease condition proved by exact LDLᵀ "
        f"(smallest pivot {float(result.min_pivot):.3e})"
    )
    inside = level is not None and spec.initial_state is not None
    if level is not None:
        checks.append("Ω lies inside the e23 interval")
        if inside:
            checks.append("the initial error lies in Ω at every covered speed factor")
    torque = claim.get("torque_bound")
    proved_torque = None
    if torque is not None:
        stated = _frac(torque, "claim.torque_bound")
        bound = certified_torque_bound(
            spec, P, level if level is not None else Fraction(0), max(factors)
        )
        if bound > stated:
            raise _Rejected(
                f"claim.torque_bound: {float(stated):.6g} N m is not proved (recomputed from "
                f"the spec, P, the level and the speed factors: {float(bound):.6g} N m)"
            )
        proved_torque = stated
        checks.append(f"every wheel torque ≤ {float(stated):.6g} N m over Ω (recomputed)")
    held = min_region_held(spec, [P], level)
    if held:
        checks.append("Ω holds the ball of requirements.min_region")
    return ProvedClaim(alpha, factors, level, inside, proved_torque, held), result.min_pivot


def _verify_periodic(
    doc: Mapping[str, Any], claim: Mapping[str, Any], spec: Spec, checks: list[str], main: bool
) -> tuple[ProvedClaim, Fraction]:
    alpha, b, level = _claim_numbers(claim)
    torque = claim.get("torque_bound")
    if main and spec.limits is not None and torque is None:
        raise _Rejected(missing_torque_bound(spec))  # decided before the (long) proof
    grid = _get(doc, "grid", dict)
    if set(grid) - {"phases", "chord_points", "remainders"}:
        raise _Rejected("grid: only phases, chord_points and remainders are read")
    phases_raw = _get(grid, "phases", list, "grid.")
    if len(phases_raw) > MAX_GRID_INTERVALS + 1:
        raise _Rejected(f"grid.phases: more than {MAX_GRID_INTERVALS} intervals")
    phases = [_frac(x, "grid.phases") for x in phases_raw]
    if (
        len(phases) < 2
        or phases[0] != 0
        or phases[-1] != 1
        or any(a >= c for a, c in itertools.pairwise(phases))
    ):
        raise _Rejected(
            "grid.phases: the phases must increase strictly from 0 to 1 (a cover of [0, T])"
        )
    if spec.trajectory.period is None:
        raise _Rejected("method: a periodic certificate needs a periodic reference")
    n = len(phases) - 1
    P_raw = _get(doc, "P", list)
    Y_raw = _get(doc, "Y", list)
    if len(P_raw) != n or len(Y_raw) != n:
        raise _Malformed("P and Y need one 6x6 matrix per grid interval")
    P = [_matrix(M, 6, "P") for M in P_raw]
    Y = [_matrix(M, 6, "Y") for M in Y_raw]
    points = [_point(p, "grid.chord_points") for p in _get(grid, "chord_points", list, "grid.")]
    remainders = [_point(r, "grid.remainders") for r in _get(grid, "remainders", list, "grid.")]
    # The chord data is rebuilt from the spec; the file's are used only once proved to enclose.
    rebuilt = chord_data(spec.trajectory, phases)
    why = verify_chord_enclosure(rebuilt, points, remainders)
    if why:
        raise _Rejected(why)
    chord = with_declared_chords(rebuilt, points, remainders)
    checks.append(
        f"the grid covers [0, T]; its chord points and remainders enclose the reference "
        f"(rebuilt rigorously from the spec on the {n}-interval grid)"
    )
    factors = _factors(claim)
    if factors[0] != 1 or any(k < 1 for k in factors):
        raise _Malformed("claim.speed_factors: [1] or [1, K] with K ≥ 1")
    proved_torque = None
    if torque is not None and _cheap_conditions_hold(P, b, level):
        # Before the decrease conditions: the bound needs only every P_k ≻ 0 (proved just now);
        # a failing P_k or region is left to verify_periodic to name.
        proved_torque = _periodic_torque(spec, P, level, factors, torque)
    result = verify_periodic(spec, chord, P, Y, alpha, b, level)
    if not result.ok:
        raise _Rejected(result.reason)
    assert result.min_pivot is not None
    min_pivot = result.min_pivot
    for k in factors[1:]:
        # The same P_k at k times the speed: chord data scaled by k and Y by k (periodic/margin.py,
        # search_speed_margin); both ends proved cover [1, K].  A region's level c and its e23
        # interval do not depend on the speed, and the decrease condition at k keeps the same
        # ±b in the remainder.
        # The initial error depends on the speed, e0(k) = (q(0) − q*(0), q̇(0) − k q̇*(0)):
        # proved inside Ω(t0) at k as at 1 (it is affine in k, so both ends cover [1, K]).
        kq = fmpq(k.numerator, k.denominator)
        at_k = verify_periodic(
            spec, scale_chord(chord, k), P, [M * kq for M in Y], alpha, b, level, initial_factor=k
        )
        if not at_k.ok:
            raise _Rejected(f"claim.speed_factors: at speed factor {float(k):g}: {at_k.reason}")
        min_pivot = min(min_pivot, at_k.min_pivot or min_pivot)
        checks.append(
            f"the same P(t) proved at speed factor {float(k):.6g}, so on [1, {float(k):.6g}]"
        )
    checks.append(
        "every P_k ≻ 0 and every interval's decrease condition proved by exact LDLᵀ "
        f"(smallest pivot {float(result.min_pivot):.3e})"
    )
    inside = level is not None and spec.initial_state is not None
    if level is not None:
        checks.append("Ω(t) lies inside the e23 interval at every grid point")
        if inside:
            checks.append("the initial error lies in Ω(t0) at every covered speed factor")
    if torque is not None and proved_torque is None:
        proved_torque = _periodic_torque(spec, P, level, factors, torque)
    if proved_torque is not None:
        checks.append(
            f"every wheel torque ≤ {float(proved_torque):.6g} N m over Ω(t) for all t "
            "(recomputed at every grid point; the inverse is operator convex)"
        )
    held = min_region_held(spec, P, level)
    if held:
        checks.append("Ω(t) holds the ball of requirements.min_region at every grid point")
    return ProvedClaim(alpha, factors, level, inside, proved_torque, held), min_pivot


def _cheap_conditions_hold(P: Sequence[fmpq_mat], b: Fraction, level: Fraction | None) -> bool:
    """Every P_k ≻ 0 and Ω(t_k) ⊂ {|e23| ≤ b}, exactly (what verify_periodic proves first)."""
    if not all(prove_positive_definite(M).positive_definite for M in P):
        return False
    return level is None or all(level * inverse_diagonal_entry(M, 5) <= b * b for M in P)


def _periodic_torque(
    spec: Spec,
    P: Sequence[fmpq_mat],
    level: Fraction | None,
    factors: tuple[Fraction, ...],
    torque: Any,
) -> Fraction:
    """The stated torque bound of a periodic claim once recomputed (proofs.torque), or reject."""
    stated = _frac(torque, "claim.torque_bound")
    bound = periodic_torque_bound(spec, P, level, max(factors))
    if bound > stated:
        raise _Rejected(
            f"claim.torque_bound: {float(stated):.6g} N m is not proved (recomputed from the "
            f"spec, every P_k, the level and the speed factors: {float(bound):.6g} N m)"
        )
    return stated


def read_certificate(path: str | Path) -> dict[str, Any]:
    """Read a certificate file's JSON object (size-limited).

    Raises
    ------
    InputError
        When the file cannot be read or is not a JSON object.
    """
    file = str(path)
    try:
        with Path(path).open("rb") as fh:
            raw = fh.read(MAX_CERTIFICATE_BYTES + 1)
    except OSError as exc:
        raise InputError(file, None, None, "", f"cannot be read: {exc.strerror or exc}") from None
    if len(raw) > MAX_CERTIFICATE_BYTES:
        raise InputError(file, None, None, "", f"is larger than {MAX_CERTIFICATE_BYTES} bytes")
    try:
        document = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        line = getattr(exc, "lineno", None)
        col = getattr(exc, "colno", None)
        raise InputError(
            file, line, col, "", f"is not valid JSON ({exc.__class__.__name__})"
        ) from None
    if not isinstance(document, dict):
        raise InputError(file, None, None, "", "is not a JSON object")
    return document
