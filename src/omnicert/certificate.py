"""Certificate files: write them, read them, and re-prove them from scratch (``omnicert verify``).

A certificate file holds everything its claim rests on, as exact rationals written as text
("p/q"): the spec (the validated input), the velocity set S, the Lyapunov matrix P and the
discs' multipliers, the rate α, the region (level c and e23 interval b), the speed factors
covered, the torque bound, and the versions that produced it.

``verify`` recomputes, never trusts (``docs/threat-model.md``).  It rebuilds the spec and
compares it with ``--spec``; proves that S is bounded, re-enumerates its vertices from the
H-description and compares them and the pieces with the file's, and proves that S holds every
reference velocity (:mod:`omnicert.proofs.velocity_set`); rebuilds every matrix from the decimal
inputs and proves every matrix inequality by exact LDLᵀ, that Ω lies in the e23 interval and
holds the initial error (:mod:`omnicert.proofs.common`, :mod:`omnicert.proofs.periodic`, with the
chord data rebuilt from the spec); recomputes the torque bound; and checks that the proved
claim meets every requirement the spec declares (:mod:`omnicert.proofs.requirements`).  A field
it does not know, or a declared value it cannot re-derive, makes the certificate INVALID with
the field named.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from flint import fmpq, fmpq_mat

from omnicert import __version__
from omnicert.errors import InputError
from omnicert.exact import polytope_vertices
from omnicert.files import write_atomic
from omnicert.numbers import parse_rational
from omnicert.proofs.common import CommonCertificate, verify_common
from omnicert.proofs.periodic import (
    PeriodicCertificate,
    chord_data,
    scale_chord,
    verify_chord_enclosure,
    verify_periodic,
    with_declared_chords,
)
from omnicert.proofs.requirements import ProvedClaim, missing_torque_bound, unmet_requirements
from omnicert.proofs.velocity_set import MAX_NORMALS, Point, VelocitySet, verify_velocity_set
from omnicert.spec import Spec
from omnicert.torque_bound import certified_torque_bound

__all__ = [
    "CERTIFICATE_KIND",
    "CERTIFICATE_SCHEMA_VERSION",
    "COMMON_STATEMENT",
    "PERIODIC_STATEMENT",
    "SpecBuilder",
    "VerifyResult",
    "certificate_document",
    "periodic_certificate_document",
    "read_certificate",
    "verify_document",
    "write_certificate",
]

#: Rebuilds a Spec from a stored document (``omnicert.load.spec_from_document``); passed in by
#: the caller because reading specs belongs to the layer above this one.
SpecBuilder = Callable[[Mapping[str, Any]], Spec]

CERTIFICATE_KIND = "omnicert-lyapunov-certificate"
CERTIFICATE_SCHEMA_VERSION = 1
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


def certificate_document(
    spec: Spec, cert: CommonCertificate, versions: Mapping[str, str]
) -> dict[str, Any]:
    """The JSON document of a common-P certificate (exact numbers as "p/q" text)."""
    points, discs = cert.velocities.pieces(cert.factors, cert.e23_bound)
    return {
        "kind": CERTIFICATE_KIND,
        "schema_version": CERTIFICATE_SCHEMA_VERSION,
        "omnicert_version": __version__,
        "method": "common",
        "input": {"path": spec.source.path, "sha256": spec.source.sha256},
        "spec": json.loads(spec.document),
        "claim": {
            "statement": COMMON_STATEMENT,
            "speed_factors": [_q(k) for k in cert.factors],
            "decay_rate": _q(cert.alpha),
            "e23_bound": _q(cert.e23_bound),
            "region_level": _q(cert.level) if cert.level is not None else None,
            "initial_error_inside": cert.initial_error_inside,
            "torque_bound": _q(cert.torque_bound) if cert.torque_bound is not None else None,
        },
        "error_dynamics": _FACTORISATION,
        "velocity_set": _velocity_set_json(cert.velocities),
        "pieces": {
            "points": [[_q(x) for x in p] for p in points],
            "discs": [{"centre": [_q(x) for x in c], "radius": _q(r)} for c, r in discs],
        },
        "P": [[_fmpq_text(cert.P[i, j]) for j in range(6)] for i in range(6)],
        "multipliers": [_q(x) for x in cert.multipliers],
        "margins": {"min_pivot": _q(cert.min_pivot)},
        "versions": dict(versions),
    }


def periodic_certificate_document(
    spec: Spec, cert: PeriodicCertificate, versions: Mapping[str, str]
) -> dict[str, Any]:
    """The JSON document of a periodic certificate: the grid, every P_k and Y_k, exact."""
    chord = cert.chord
    return {
        "kind": CERTIFICATE_KIND,
        "schema_version": CERTIFICATE_SCHEMA_VERSION,
        "omnicert_version": __version__,
        "method": "periodic",
        "input": {"path": spec.source.path, "sha256": spec.source.sha256},
        "spec": json.loads(spec.document),
        "claim": {
            "statement": PERIODIC_STATEMENT,
            "speed_factors": [_q(k) for k in cert.factors],
            "decay_rate": _q(cert.alpha),
            "e23_bound": _q(cert.e23_bound),
            "region_level": _q(cert.level) if cert.level is not None else None,
            "initial_error_inside": cert.initial_error_inside,
        },
        "error_dynamics": _FACTORISATION,
        "grid": {
            "phases": [_q(x) for x in chord.phases],
            "chord_points": [[_q(x) for x in p] for p in chord.points],
            "remainders": [[_q(x) for x in r] for r in chord.remainders],
        },
        "P": [[[_fmpq_text(M[i, j]) for j in range(6)] for i in range(6)] for M in cert.P],
        "Y": [[[_fmpq_text(M[i, j]) for j in range(6)] for i in range(6)] for M in cert.Y],
        "margins": {"min_pivot": _q(cert.min_pivot)},
        "versions": dict(versions),
    }


def write_certificate(path: str | Path, document: Mapping[str, Any]) -> None:
    """Write a certificate document atomically."""
    write_atomic(path, json.dumps(document, indent=1, sort_keys=False) + "\n")


@dataclass(frozen=True, slots=True)
class VerifyResult:
    """Outcome of ``omnicert verify``: valid, or the first failing condition."""

    valid: bool
    reason: str
    checks: tuple[str, ...]


class _Malformed(Exception):
    pass


class _Rejected(Exception):
    """A declared element that is not proved: the certificate is INVALID for the reason."""


#: The fields of a certificate of each method, and of its claim.  A field outside these is
#: something ``verify`` cannot re-derive, so the certificate is rejected (docs/threat-model.md).
_FIELDS = {
    "common": {
        "kind",
        "schema_version",
        "omnicert_version",
        "method",
        "input",
        "spec",
        "claim",
        "error_dynamics",
        "velocity_set",
        "pieces",
        "P",
        "multipliers",
        "margins",
        "versions",
        "robust",
    },
    "periodic": {
        "kind",
        "schema_version",
        "omnicert_version",
        "method",
        "input",
        "spec",
        "claim",
        "error_dynamics",
        "grid",
        "P",
        "Y",
        "margins",
        "versions",
        "robust",
    },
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
    if not isinstance(x, str | int) or isinstance(x, bool):
        raise _Malformed(f"{where}: expected an exact rational as text")
    try:
        return parse_rational(x) if isinstance(x, str) else Fraction(x)
    except ValueError as exc:
        raise _Malformed(f"{where}: {str(x)[:40]!r} {exc}") from None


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
    if (
        not isinstance(rows, list)
        or len(rows) != n
        or any(not isinstance(r, list) or len(r) != n for r in rows)
    ):
        raise _Malformed(f"{where}: must be a {n}x{n} list of rationals")
    out = fmpq_mat(n, n)
    for i in range(n):
        for j in range(n):
            q = _frac(rows[i][j], where)
            out[i, j] = fmpq(q.numerator, q.denominator)
    return out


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
    try:
        _verify(document, rebuild, spec, checks)
    except _Malformed as exc:
        raise InputError(file, None, None, "", f"malformed certificate: {exc}") from None
    except _Rejected as exc:
        return VerifyResult(False, str(exc), tuple(checks))
    return VerifyResult(True, "valid", tuple(checks))


def _verify(
    doc: Mapping[str, Any], rebuild: SpecBuilder, given: Spec | None, checks: list[str]
) -> None:
    """Prove every element of ``doc`` or raise :class:`_Rejected` naming the first that fails."""
    if doc.get("kind") != CERTIFICATE_KIND:
        raise _Malformed(f"kind: expected {CERTIFICATE_KIND!r}")
    if doc.get("schema_version") != CERTIFICATE_SCHEMA_VERSION:
        raise _Malformed(f"schema_version: expected {CERTIFICATE_SCHEMA_VERSION}")
    method = _get(doc, "method", str)
    if method not in _FIELDS:
        raise _Malformed(f"method: {method!r} is not supported by this version")
    unknown = sorted(set(doc) - _FIELDS[method])
    if unknown:
        raise _Rejected(
            f"{unknown[0]}: not a field of a {method} certificate; verify cannot re-derive it"
        )
    for key, allowed in (("input", {"path", "sha256"}), ("margins", {"min_pivot"})):
        section = _get(doc, key, dict)
        if set(section) - allowed:
            extra_key = sorted(set(section) - allowed)[0]
            raise _Rejected(f"{key}.{extra_key}: not a field of {key}; verify cannot re-derive it")
    spec = _spec_of(doc, rebuild, given, checks)
    claim = _get(doc, "claim", dict)
    extra = sorted(set(claim) - _CLAIM_FIELDS)
    if extra:
        raise _Rejected(f"claim.{extra[0]}: not a field of the claim; verify cannot re-derive it")
    if claim.get("statement") not in _STATEMENTS[method]:
        raise _Rejected(f"claim.statement: not the statement of a {method} certificate")
    if doc.get("error_dynamics") != _FACTORISATION:
        raise _Rejected("error_dynamics: not the factorisation this version proves with")
    proved, min_pivot = (
        _verify_common(doc, claim, spec, checks)
        if method == "common"
        else _verify_periodic(doc, claim, spec, checks)
    )
    stated_pivot = _frac(_get(_get(doc, "margins", dict), "min_pivot", (str, int), "margins."), "")
    if stated_pivot > min_pivot:
        raise _Rejected(
            f"margins.min_pivot: the file states {float(stated_pivot):.6g}, the smallest pivot "
            f"proved is {float(min_pivot):.6g}"
        )
    stated_inside = claim.get("initial_error_inside")
    derived_inside = True if proved.initial_error_inside else None
    if stated_inside != derived_inside:
        raise _Rejected(
            f"claim.initial_error_inside: the file says {json.dumps(stated_inside)}, the proof "
            f"gives {json.dumps(derived_inside)}"
        )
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
    checks.extend(_verify_robust(spec, doc))


def _verify_robust(spec: Spec, doc: Mapping[str, Any]) -> list[str]:
    """The ``robust`` section (``plant:``), re-proved by :mod:`omnicert.proofs.robust`."""
    from omnicert.proofs.robust import RobustRejected, verify_robust_section

    try:
        return verify_robust_section(spec, doc)
    except RobustRejected as exc:
        raise _Rejected(str(exc)) from None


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
    return ProvedClaim(alpha, factors, level, inside, proved_torque), result.min_pivot


def _verify_periodic(
    doc: Mapping[str, Any], claim: Mapping[str, Any], spec: Spec, checks: list[str]
) -> tuple[ProvedClaim, Fraction]:
    alpha, b, level = _claim_numbers(claim)
    if claim.get("torque_bound") is not None:
        raise _Rejected(
            "claim.torque_bound: a periodic certificate proves no torque bound (verify has no "
            "proof of one for P(t) to re-derive)"
        )
    if spec.limits is not None:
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
    if factors[0] != 1 or any(k < 1 for k in factors) or (len(factors) > 1 and level is not None):
        raise _Malformed("claim.speed_factors: [1] or [1, K] with K ≥ 1 (a local claim)")
    result = verify_periodic(spec, chord, P, Y, alpha, b, level)
    if not result.ok:
        raise _Rejected(result.reason)
    assert result.min_pivot is not None
    min_pivot = result.min_pivot
    for k in factors[1:]:
        # The same P_k at k times the speed: chord data scaled by k and Y by k (periodic.py,
        # search_speed_margin); both ends proved cover [1, K].
        kq = fmpq(k.numerator, k.denominator)
        at_k = verify_periodic(spec, scale_chord(chord, k), P, [M * kq for M in Y], alpha, b, None)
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
            checks.append("the initial error lies in Ω(t0)")
    return ProvedClaim(alpha, factors, level, inside, None), min_pivot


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
