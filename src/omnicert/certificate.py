"""Certificate files: write them, read them, and re-prove them from scratch (``omnicert verify``).

A certificate file holds everything its claim rests on, as exact rationals written as text
("p/q"): the spec (the validated input), the velocity set S, the Lyapunov matrix P and the
discs' multipliers, the rate α, the region (level c and e23 interval b), the speed factors
covered, the torque bound, and the versions that produced it.  ``verify`` trusts none of the
stored derived data: it rebuilds the spec, proves that S (rebuilt from the spec) holds every
reference velocity, re-derives S's vertices, rebuilds every vertex matrix from the decimal
inputs and proves every matrix inequality by exact LDLᵀ, proves that Ω lies in the e23
interval and holds the initial error, and recomputes the torque bound.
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
from omnicert.analyses.lmi import CommonCertificate, VelocitySet, verify_common
from omnicert.analyses.periodic import (
    PeriodicCertificate,
    chord_data,
    scale_chord,
    verify_periodic,
)
from omnicert.errors import InputError
from omnicert.exact import polytope_vertices
from omnicert.files import write_atomic
from omnicert.spec import Spec
from omnicert.torque_bound import certified_torque_bound

__all__ = [
    "CERTIFICATE_KIND",
    "CERTIFICATE_SCHEMA_VERSION",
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
            "statement": (
                "every tracking error starting in Ω = {eᵀPe ≤ c} stays in Ω and its norm decays "
                "at least as fast as e^(−α t), for the declared trajectory run at any speed "
                "factor in the covered range"
            ),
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
            "statement": (
                "every tracking error starting in Ω(t0) = {eᵀP(t0)e ≤ c} stays in Ω(t) and its "
                "norm decays at least as fast as e^(−α t); P(t) is piecewise linear and periodic "
                "on the grid of phases, and the same P(phase) holds for the declared trajectory "
                "run at any speed factor in the covered range; without a level the claim is "
                "local (c → 0)"
            ),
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


def _verify_periodic(doc: Mapping[str, Any], spec: Spec, checks: list[str]) -> VerifyResult:
    def fail(reason: str) -> VerifyResult:
        return VerifyResult(False, reason, tuple(checks))

    claim, alpha, b, level = _claim_numbers(doc)
    grid = _get(doc, "grid", dict)
    phases = [_frac(x, "grid.phases") for x in _get(grid, "phases", list, "grid.")]
    if (
        len(phases) < 2
        or phases[0] != 0
        or phases[-1] != 1
        or any(a >= c for a, c in itertools.pairwise(phases))
    ):
        return fail("the grid's phases must increase strictly from 0 to 1")
    if spec.trajectory.period is None:
        return fail("a periodic certificate needs a periodic reference")
    P_raw = _get(doc, "P", list)
    Y_raw = _get(doc, "Y", list)
    n = len(phases) - 1
    if len(P_raw) != n or len(Y_raw) != n:
        raise _Malformed("P and Y need one 6x6 matrix per grid interval")
    P = [_matrix(M, 6, "P") for M in P_raw]
    Y = [_matrix(M, 6, "Y") for M in Y_raw]
    # The chord data is rebuilt from the spec, never read from the file.
    chord = chord_data(spec.trajectory, phases)
    checks.append(f"chord points and remainders rebuilt rigorously on the {n}-interval grid")
    if alpha < 0 or b < 0 or (level is not None and level < 0):
        return fail("the claim's rate, e23 bound or level is negative")
    factors = [
        _frac(k, "claim.speed_factors") for k in _get(claim, "speed_factors", list, "claim.")
    ]
    if (
        not factors
        or factors[0] != 1
        or any(k < 1 for k in factors)
        or (len(factors) > 1 and level is not None)
    ):
        raise _Malformed("claim.speed_factors: [1] or [1, K] with K ≥ 1 (a local claim)")
    result = verify_periodic(spec, chord, P, Y, alpha, b, level)
    if not result.ok:
        return fail(result.reason)
    for k in factors[1:]:
        # The same P_k at k times the speed: chord data scaled by k and Y by k (periodic.py,
        # search_speed_margin); both ends proved cover [1, K].
        kq = fmpq(k.numerator, k.denominator)
        at_k = verify_periodic(spec, scale_chord(chord, k), P, [M * kq for M in Y], alpha, b, None)
        if not at_k.ok:
            return fail(f"at speed factor {float(k):g}: {at_k.reason}")
        checks.append(
            f"the same P(t) proved at speed factor {float(k):.6g}, so on [1, {float(k):.6g}]"
        )
    checks.append(
        "every P_k ≻ 0 and every interval's decrease condition proved by exact LDLᵀ "
        f"(smallest pivot {float(result.min_pivot or 0):.3e})"
    )
    if level is not None:
        checks.append("Ω(t) lies inside the e23 interval at every grid point")
        if spec.initial_state is not None:
            checks.append("the initial error lies in Ω(t0)")
    return _requirements(claim, spec, alpha, level, checks)


_INSIDE_MISMATCH = (
    "the claim says the initial error is inside Ω, but there is no region or initial state"
)


def _claim_numbers(
    doc: Mapping[str, Any],
) -> tuple[Mapping[str, Any], Fraction, Fraction, Fraction | None]:
    """The claim and its rate α, e23 bound b and level c (None when local)."""
    claim = _get(doc, "claim", dict)
    alpha = _frac(claim.get("decay_rate"), "claim.decay_rate")
    b = _frac(claim.get("e23_bound"), "claim.e23_bound")
    raw = claim.get("region_level")
    level = None if raw is None else _frac(raw, "claim.region_level")
    return claim, alpha, b, level


def _inconsistent_inside(claim: Mapping[str, Any], spec: Spec, level: Fraction | None) -> bool:
    return bool(claim.get("initial_error_inside")) and (spec.initial_state is None or level is None)


def _requirements(
    claim: Mapping[str, Any], spec: Spec, alpha: Fraction, level: Fraction | None, checks: list[str]
) -> VerifyResult:
    """The checks every method ends with: the claim is consistent and meets the spec."""
    if _inconsistent_inside(claim, spec, level):
        return VerifyResult(False, _INSIDE_MISMATCH, tuple(checks))
    if alpha < spec.requirements.min_decay_rate:
        return VerifyResult(
            False,
            f"the rate {float(alpha):.6g} 1/s is below requirements.min_decay_rate",
            tuple(checks),
        )
    checks.append(f"rate {float(alpha):.6g} 1/s meets the requirement")
    return VerifyResult(True, "valid", tuple(checks))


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


def _frac(x: Any, where: str) -> Fraction:
    if not isinstance(x, str | int) or isinstance(x, bool):
        raise _Malformed(f"{where}: expected an exact rational as text")
    try:
        return Fraction(x)
    except (ValueError, ZeroDivisionError):
        raise _Malformed(f"{where}: {x!r} is not a rational") from None


def _get(doc: Mapping[str, Any], key: str, kind: type | tuple[type, ...], where: str = "") -> Any:
    if key not in doc:
        raise _Malformed(f"{where}{key}: missing")
    value = doc[key]
    if not isinstance(value, kind):
        raise _Malformed(f"{where}{key}: wrong type")
    return value


def _velocity_set_from(doc: Mapping[str, Any]) -> VelocitySet:
    kind = _get(doc, "kind", str, "velocity_set.")
    if kind == "disc":
        return VelocitySet(
            "disc",
            radius=_frac(doc.get("radius"), "velocity_set.radius"),
            yaw=_frac(doc.get("yaw"), "velocity_set.yaw"),
        )
    if kind != "polytope":
        raise _Malformed("velocity_set.kind: must be disc or polytope")
    normals_raw = _get(doc, "normals", list, "velocity_set.")
    offsets_raw = _get(doc, "offsets", list, "velocity_set.")
    if len(normals_raw) != len(offsets_raw) or not normals_raw:
        raise _Malformed("velocity_set: normals and offsets differ in number")
    normals = []
    for n in normals_raw:
        if not isinstance(n, list) or len(n) != 3:
            raise _Malformed("velocity_set.normals: each must be 3 rationals")
        normals.append((_frac(n[0], "normal"), _frac(n[1], "normal"), _frac(n[2], "normal")))
    offsets = [_frac(c, "velocity_set.offsets") for c in offsets_raw]
    # The verifier derives the vertices itself: stored vertices are never trusted.
    vertices = polytope_vertices(normals, offsets)
    return VelocitySet(
        "polytope", normals=tuple(normals), offsets=tuple(offsets), vertices=tuple(vertices)
    )


def _velocity_set_holds_reference(spec: Spec, S: VelocitySet) -> str | None:
    """Prove that S holds every reference velocity of the spec; None, or why not."""
    ref = spec.trajectory
    if S.kind == "disc":
        circle = ref.planar_velocity_circle()
        if circle is None or ref.constant_velocity() is not None:
            return "the velocity set is a disc but the reference's planar velocity is not a circle"
        rho, yaw = circle
        if rho > S.radius:
            return (
                f"the reference's planar speed {float(rho):g} exceeds the disc radius "
                f"{float(S.radius):g}"
            )
        if yaw != S.yaw:
            return "the reference's yaw rate differs from the disc's"
        return None
    if not S.vertices:
        return "the velocity polytope is empty"
    for n, c in zip(S.normals, S.offsets, strict=True):
        bound = ref.support_upper(n)
        if bound > c:
            return (
                f"the reference leaves the velocity polytope: sup nᵀx2* ≤ {float(bound):.9g} is "
                f"not below the offset {float(c):.9g} for n = "
                f"({', '.join(f'{float(x):g}' for x in n)})"
            )
    return None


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

    Raises
    ------
    InputError
        When the document is not a well-formed certificate (exit 2 in the CLI).
    """
    try:
        return _verify(document, rebuild, spec)
    except _Malformed as exc:
        raise InputError(file, None, None, "", f"malformed certificate: {exc}") from None


def _verify(doc: Mapping[str, Any], rebuild: SpecBuilder, given: Spec | None) -> VerifyResult:
    checks: list[str] = []

    def fail(reason: str) -> VerifyResult:
        return VerifyResult(False, reason, tuple(checks))

    if doc.get("kind") != CERTIFICATE_KIND:
        raise _Malformed(f"kind: expected {CERTIFICATE_KIND!r}")
    if doc.get("schema_version") != CERTIFICATE_SCHEMA_VERSION:
        raise _Malformed(f"schema_version: expected {CERTIFICATE_SCHEMA_VERSION}")
    method = _get(doc, "method", str)
    if method not in ("common", "periodic"):
        raise _Malformed(f"method: {method!r} is not supported by this version")
    stored_spec = _get(doc, "spec", dict)
    input_info = _get(doc, "input", dict)
    try:
        stored = rebuild(stored_spec)
    except InputError as exc:
        raise _Malformed(f"spec: {exc.message}") from None
    if given is not None:
        if given.source.sha256 != input_info.get("sha256"):
            return fail("the spec's SHA-256 differs from the certificate's input hash")
        if json.loads(given.document) != stored_spec:
            return fail("the spec's content differs from the spec stored in the certificate")
        spec = given
        checks.append("spec hash and content match")
    else:
        spec = stored
        checks.append("spec rebuilt from the certificate")
    if method == "periodic":
        return _verify_periodic(doc, spec, checks)
    claim, alpha, b, level = _claim_numbers(doc)
    factors = tuple(
        _frac(k, "claim.speed_factors") for k in _get(claim, "speed_factors", list, "claim.")
    )
    if not factors or any(k < 0 for k in factors):
        raise _Malformed("claim.speed_factors: must be non-negative rationals")
    S = _velocity_set_from(_get(doc, "velocity_set", dict))
    why = _velocity_set_holds_reference(spec, S)
    if why:
        return fail(why)
    checks.append(f"S holds every reference velocity ({S.describe()})")
    if alpha < 0 or b < 0 or (level is not None and level < 0):
        return fail("the claim's rate, e23 bound or level is negative")
    P = _matrix(doc.get("P"), 6, "P")
    multipliers = [_frac(x, "multipliers") for x in _get(doc, "multipliers", list)]
    result = verify_common(spec, P, multipliers, alpha, S, factors, b, level)
    if not result.ok:
        return fail(result.reason)
    checks.append(
        "P ≻ 0 and every decrease condition proved by exact LDLᵀ "
        f"(smallest pivot {float(result.min_pivot or 0):.3e})"
    )
    if level is not None:
        checks.append("Ω lies inside the e23 interval")
        if spec.initial_state is not None:
            checks.append("the initial error lies in Ω at every covered speed factor")
    if _inconsistent_inside(claim, spec, level):
        return fail(_INSIDE_MISMATCH)
    torque = claim.get("torque_bound")
    if torque is not None:
        stated = _frac(torque, "claim.torque_bound")
        bound = certified_torque_bound(
            spec, P, level if level is not None else Fraction(0), max(factors)
        )
        if bound > stated:
            return fail(
                f"the torque bound {float(stated):.6g} N m is not proved "
                f"(recomputed {float(bound):.6g})"
            )
        checks.append(f"every wheel torque ≤ {float(stated):.6g} N m over Ω")
        if spec.limits is not None and stated > spec.limits.wheel_torque:
            return fail("the torque bound exceeds limits.wheel_torque")
    return _requirements(claim, spec, alpha, level, checks)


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
