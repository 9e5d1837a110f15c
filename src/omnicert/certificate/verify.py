"""Re-proving a certificate file from scratch: ``omnicert verify`` (docs/threat-model.md).

``verify`` recomputes, never trusts.  It rebuilds the spec and compares it with ``--spec``;
proves that S is bounded, re-enumerates its vertices from the H-description and compares them
and the pieces with the file's, and proves that S holds every reference velocity
(:mod:`omnicert.proofs.velocity_set`); rebuilds every matrix from the decimal inputs and proves
every matrix inequality by exact LDLᵀ, that Ω lies in the e23 interval and holds the initial
error (:mod:`omnicert.proofs.common`, :mod:`omnicert.proofs.periodic`, with the chord data rebuilt
from the spec); recomputes the torque bound; and checks that the proved claim meets every
requirement the spec declares (:mod:`omnicert.proofs.requirements`).  A field it does not know,
or a declared value it cannot re-derive, makes the certificate INVALID with the field named.
Every proof of a file is re-proved, the robust section by :mod:`omnicert.certificate.robust`;
``VerifyResult.covered`` says which claims (rate, region, speed margin, torque) each one covered.
The file is parsed once (:class:`~omnicert.certificate.file.CertificateFile`), each proof's
witnesses decoded as it is proved.
"""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from flint import fmpq, fmpq_mat

from omnicert.certificate.codec import (
    Malformed,
    Rejected,
    get_field,
    read_fraction,
    read_matrix,
    read_point,
    read_velocity_set,
)
from omnicert.certificate.file import CertificateFile, ProofPart
from omnicert.certificate.format import (
    CLAIM_FIELDS,
    FACTORISATION,
    MAX_GRID_INTERVALS,
    STATEMENTS,
    ClaimKind,
    ProofRole,
)
from omnicert.core.spec import Spec
from omnicert.errors import InputError
from omnicert.numeric.display import count, html_table, shorten
from omnicert.numeric.exact import inverse_diagonal_entry, prove_positive_definite
from omnicert.proofs.common import verify_common
from omnicert.proofs.periodic import (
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
from omnicert.proofs.velocity_set import Point, verify_velocity_set

if TYPE_CHECKING:
    from omnicert.proofs.robust import RobustFacts

__all__ = ["CoveredClaim", "SpecBuilder", "VerifyResult", "verify_document"]

#: Rebuilds a Spec from a stored document (``omnicert.input.load.spec_from_document``); passed in by
#: the caller because reading specs belongs to the layer above this one.
SpecBuilder = Callable[[Mapping[str, Any]], Spec]


@dataclass(frozen=True, slots=True, repr=False)
class CoveredClaim:
    """One claim a verified file proves: its kind, which proof proves it, and in words.

    Its repr is one line: ``CoveredClaim(rate by claim (common): rate 0.108353 1/s on Ω)``.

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

    def to_json(self, indent: int | None = None) -> str:
        """The JSON text of :meth:`to_dict`, ``indent`` as for :func:`json.dumps`."""
        return json.dumps(self.to_dict(), indent=indent)

    def to_dict(self) -> dict[str, str]:
        """The JSON object of ``omnicert verify --format json`` (``covered``), as plain data."""
        return {
            "claim": self.kind.value,
            "proof": self.proof,
            "method": self.method,
            "text": self.text,
        }

    def __repr__(self) -> str:
        return f"CoveredClaim({self.kind.value} by {self.proof} ({self.method}): {self.text})"

    def _repr_html_(self) -> str:
        """One row: the claim, its proof, the method and the text."""
        return html_table([self._row()], header=("claim", "proof", "method", "what is proved"))

    def _row(self) -> tuple[str, str, str, str]:
        return (self.kind.value, self.proof, self.method, self.text)


@dataclass(frozen=True, slots=True, repr=False)
class VerifyResult:
    """Outcome of ``omnicert verify``: valid, or the first failing condition.

    ``covered`` lists the claims proved (empty unless valid).  Its repr is one line (valid or
    not, the reason, what is covered); a notebook shows the covered claims and the checks.
    """

    valid: bool
    reason: str
    checks: tuple[str, ...]
    covered: tuple[CoveredClaim, ...] = ()

    def __repr__(self) -> str:
        checks = count(len(self.checks), "check")
        if not self.valid:
            return f"VerifyResult(INVALID: {shorten(self.reason, 100)}; {checks})"
        kinds = ", ".join(dict.fromkeys(c.kind.value for c in self.covered))
        claims = count(len(self.covered), "claim")
        return f"VerifyResult(VALID: {claims} covered ({kinds}); {checks})"

    def _repr_html_(self) -> str:
        """The outcome, a table of the covered claims, and the checks made."""
        title = "VALID" if self.valid else f"INVALID: {self.reason}"
        covered = (
            html_table(
                [c._row() for c in self.covered],
                header=("claim", "proof", "method", "what is proved"),
            )
            if self.covered
            else ""
        )
        checks = html_table([(c,) for c in self.checks], header=("checks made",))
        return html_table([], title=f"Certificate {title}") + covered + checks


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
        _verify(CertificateFile.parse(document), rebuild, spec, checks, covered)
    except Malformed as exc:
        raise InputError(file, None, None, "", f"malformed certificate: {exc}") from None
    except Rejected as exc:
        return VerifyResult(False, str(exc), tuple(checks))
    return VerifyResult(True, "valid", tuple(checks), tuple(covered))


def _verify(
    cert: CertificateFile,
    rebuild: SpecBuilder,
    given: Spec | None,
    checks: list[str],
    covered: list[CoveredClaim],
) -> None:
    """Prove every element of ``cert`` or raise :class:`Rejected` naming the first that fails."""
    spec = _spec_of(cert, rebuild, given, checks)
    if cert.error_dynamics != FACTORISATION:
        raise Rejected("error_dynamics: not the factorisation this version proves with")
    if cert.main is None:
        # The robust section is the whole proof (robust_certificate_document).
        if spec.plant is None:
            raise Rejected("method: a robust certificate needs a spec that declares plant:")
        robust_checks, robust = _verify_robust(spec, cert.document)
        assert robust is not None
        checks.extend(robust_checks)
        covered.extend(_covered_robust(robust))
        return
    main = cert.main
    proved = _verify_proof(main, spec, checks, main=True)
    unmet = unmet_requirements(spec, proved)
    if unmet:
        raise Rejected("; ".join(unmet))
    checks.append(f"rate {float(proved.decay_rate):.6g} 1/s meets the requirement")
    if spec.initial_state is not None:
        checks.append("the spec's initial state is inside the proved region")
    if spec.limits is not None and proved.torque_bound is not None:
        checks.append(
            f"the proved torque bound {float(proved.torque_bound):.6g} N m is within "
            f"limits.wheel_torque = {float(spec.limits.wheel_torque):g} N m"
        )
    covered.extend(_covered(proved, main.name, main.method))
    for part in cert.further_proofs():  # each read once the ones before it are proved
        assert part.role is not None
        got = _verify_proof(part, spec, checks, main=False)
        _check_role(spec, part.role, got, part.where)
        covered.extend(_covered(got, part.name, part.method, part.role))

    robust_checks, robust = _verify_robust(spec, cert.document)
    checks.extend(robust_checks)
    if robust is not None:
        covered.extend(_covered_robust(robust))


def _verify_robust(spec: Spec, doc: Mapping[str, Any]) -> tuple[list[str], RobustFacts | None]:
    """The ``robust`` section (``plant:``), re-proved by :mod:`omnicert.certificate.robust`."""
    from omnicert.certificate.robust import verify_robust_section
    from omnicert.proofs.robust import RobustRejected

    try:
        return verify_robust_section(spec, doc)
    except RobustRejected as exc:
        raise Rejected(str(exc)) from None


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


def _verify_proof(part: ProofPart, spec: Spec, checks: list[str], main: bool) -> ProvedClaim:
    """Prove one proof (the file's main one, or a further one) from scratch; its claim."""
    proof, method, where = part.fields, part.method, part.where
    section = get_field(proof, "margins", dict, where)
    if set(section) - {"min_pivot"}:
        extra_key = sorted(set(section) - {"min_pivot"})[0]
        raise Rejected(
            f"{where}margins.{extra_key}: not a field of margins; verify cannot re-derive it"
        )
    claim = get_field(proof, "claim", dict, where)
    extra = sorted(set(claim) - CLAIM_FIELDS)
    if extra:
        raise Rejected(
            f"{where}claim.{extra[0]}: not a field of the claim; verify cannot re-derive it"
        )
    if claim.get("statement") not in STATEMENTS[method]:
        raise Rejected(f"{where}claim.statement: not the statement of a {method} certificate")
    # Whether e0 ∈ Ω is claimed follows from the claim's shape (a level, and an initial state in
    # the spec); the containment itself is proved with the rest.  Decided before the long proof.
    raw_level = claim.get("region_level")
    derived_inside = True if raw_level is not None and spec.initial_state is not None else None
    stated_inside = claim.get("initial_error_inside")
    if stated_inside != derived_inside:
        raise Rejected(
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
    except Rejected as exc:
        raise Rejected(f"{where}{exc}") from None
    if where:
        checks[before:] = [f"{where[:-1]}: {c}" for c in checks[before:]]
    margins = get_field(proof, "margins", dict, where)
    stated_pivot = read_fraction(
        get_field(margins, "min_pivot", (str, int), f"{where}margins."), ""
    )
    if stated_pivot > min_pivot:
        raise Rejected(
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
        raise Rejected(f"{where}role: a local_rate proof is local (region_level null)")
    if role is ProofRole.SPEED_MARGIN:
        if len(proved.factors) != 2 or not min(proved.factors) <= 1 < max(proved.factors):
            raise Rejected(
                f"{where}claim.speed_factors: a speed_margin proof covers [1, K] or [0, K] "
                "with K > 1"
            )
        unmet = unmet_requirements(spec, proved, speed_margin=True)
        if unmet:
            raise Rejected(f"{where}role: a speed_margin proof lacks a requirement: {unmet[0]}")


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
    cert: CertificateFile, rebuild: SpecBuilder, given: Spec | None, checks: list[str]
) -> Spec:
    """The spec the claim is about: ``--spec`` when given (hash and content compared)."""
    stored_spec = cert.spec_document
    try:
        stored = rebuild(stored_spec)
    except InputError as exc:
        raise Malformed(f"spec: {exc.message}") from None
    if given is None:
        checks.append(
            "spec rebuilt from the certificate (no --spec: its name and input hash are not "
            "checked against any file)"
        )
        return stored
    if given.source.sha256 != cert.input_sha256:
        raise Rejected("input.sha256: the spec's SHA-256 differs from the certificate's")
    if json.loads(given.document) != stored_spec:
        raise Rejected("spec: the spec's content differs from the spec stored in the certificate")
    checks.append("spec hash and content match")
    return given


def _claim_numbers(claim: Mapping[str, Any]) -> tuple[Fraction, Fraction, Fraction | None]:
    """The claim's rate α [1/s], e23 bound b [rad/s] and level c (None when local), ≥ 0."""
    alpha = read_fraction(claim.get("decay_rate"), "claim.decay_rate")
    b = read_fraction(claim.get("e23_bound"), "claim.e23_bound")
    raw = claim.get("region_level")
    level = None if raw is None else read_fraction(raw, "claim.region_level")
    if alpha < 0:
        raise Rejected("claim.decay_rate: negative")
    if b < 0:
        raise Rejected("claim.e23_bound: negative")
    if level is not None and level <= 0:
        raise Rejected("claim.region_level: not positive")
    return alpha, b, level


def _factors(claim: Mapping[str, Any]) -> tuple[Fraction, ...]:
    raw = get_field(claim, "speed_factors", list, "claim.")
    factors = tuple(read_fraction(k, "claim.speed_factors") for k in raw)
    if not factors or len(factors) > 2 or any(k < 0 for k in factors):
        raise Malformed("claim.speed_factors: one or two non-negative rationals")
    return factors


def _verify_common(
    doc: Mapping[str, Any], claim: Mapping[str, Any], spec: Spec, checks: list[str]
) -> tuple[ProvedClaim, Fraction]:
    alpha, b, level = _claim_numbers(claim)
    factors = _factors(claim)
    S, declared_vertices = read_velocity_set(get_field(doc, "velocity_set", dict))
    why = verify_velocity_set(spec, S, declared_vertices)
    if why:
        raise Rejected(why)
    bounded = "" if S.kind == "disc" else ", bounded (empty recession cone), vertices re-enumerated"
    checks.append(f"S holds every reference velocity ({S.describe()}{bounded})")
    points, discs = S.pieces(factors, b)
    stated_points, stated_discs = _declared_pieces(doc)
    if sorted(stated_points) != points:
        raise Rejected("pieces.points: not the pieces of S ⊕ [−b, b]ê3 at the speed factors")
    if sorted(stated_discs) != discs:
        raise Rejected("pieces.discs: not the disc pieces of S ⊕ [−b, b]ê3 at the speed factors")
    P = read_matrix(doc.get("P"), 6, "P")
    multipliers = [read_fraction(x, "multipliers") for x in get_field(doc, "multipliers", list)]
    result = verify_common(spec, P, multipliers, alpha, S, factors, b, level)
    if not result.ok:
        raise Rejected(result.reason)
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
        stated = read_fraction(torque, "claim.torque_bound")
        bound = certified_torque_bound(
            spec, P, level if level is not None else Fraction(0), max(factors)
        )
        if bound > stated:
            raise Rejected(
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
        raise Rejected(missing_torque_bound(spec))  # decided before the (long) proof
    grid = get_field(doc, "grid", dict)
    if set(grid) - {"phases", "chord_points", "remainders"}:
        raise Rejected("grid: only phases, chord_points and remainders are read")
    phases_raw = get_field(grid, "phases", list, "grid.")
    if len(phases_raw) > MAX_GRID_INTERVALS + 1:
        raise Rejected(f"grid.phases: more than {MAX_GRID_INTERVALS} intervals")
    phases = [read_fraction(x, "grid.phases") for x in phases_raw]
    if (
        len(phases) < 2
        or phases[0] != 0
        or phases[-1] != 1
        or any(a >= c for a, c in itertools.pairwise(phases))
    ):
        raise Rejected(
            "grid.phases: the phases must increase strictly from 0 to 1 (a cover of [0, T])"
        )
    if spec.trajectory.period is None:
        raise Rejected("method: a periodic certificate needs a periodic reference")
    n = len(phases) - 1
    P_raw = get_field(doc, "P", list)
    Y_raw = get_field(doc, "Y", list)
    if len(P_raw) != n or len(Y_raw) != n:
        raise Malformed("P and Y need one 6x6 matrix per grid interval")
    P = [read_matrix(M, 6, "P") for M in P_raw]
    Y = [read_matrix(M, 6, "Y") for M in Y_raw]
    points = [
        read_point(p, "grid.chord_points") for p in get_field(grid, "chord_points", list, "grid.")
    ]
    remainders = [
        read_point(r, "grid.remainders") for r in get_field(grid, "remainders", list, "grid.")
    ]
    # The chord data is rebuilt from the spec; the file's are used only once proved to enclose.
    rebuilt = chord_data(spec.trajectory, phases)
    why = verify_chord_enclosure(rebuilt, points, remainders)
    if why:
        raise Rejected(why)
    chord = with_declared_chords(rebuilt, points, remainders)
    checks.append(
        f"the grid covers [0, T]; its chord points and remainders enclose the reference "
        f"(rebuilt rigorously from the spec on the {n}-interval grid)"
    )
    factors = _factors(claim)
    if factors[0] != 1 or any(k < 1 for k in factors):
        raise Malformed("claim.speed_factors: [1] or [1, K] with K ≥ 1")
    proved_torque = None
    if torque is not None and _cheap_conditions_hold(P, b, level):
        # Before the decrease conditions: the bound needs only every P_k ≻ 0 (proved just now);
        # a failing P_k or region is left to verify_periodic to name.
        proved_torque = _periodic_torque(spec, P, level, factors, torque)
    result = verify_periodic(spec, chord, P, Y, alpha, b, level)
    if not result.ok:
        raise Rejected(result.reason)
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
            raise Rejected(f"claim.speed_factors: at speed factor {float(k):g}: {at_k.reason}")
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
    stated = read_fraction(torque, "claim.torque_bound")
    bound = periodic_torque_bound(spec, P, level, max(factors))
    if bound > stated:
        raise Rejected(
            f"claim.torque_bound: {float(stated):.6g} N m is not proved (recomputed from the "
            f"spec, every P_k, the level and the speed factors: {float(bound):.6g} N m)"
        )
    return stated


def _declared_pieces(doc: Mapping[str, Any]) -> tuple[list[Point], list[tuple[Point, Fraction]]]:
    pieces = get_field(doc, "pieces", dict)
    if set(pieces) - {"points", "discs"}:
        raise Rejected("pieces: only points and discs are read; verify cannot re-derive others")
    points = [read_point(p, "pieces.points") for p in get_field(pieces, "points", list, "pieces.")]
    discs = []
    for d in get_field(pieces, "discs", list, "pieces."):
        if not isinstance(d, dict):
            raise Malformed("pieces.discs: each must be {centre, radius}")
        discs.append(
            (read_point(d.get("centre"), "pieces.discs"), read_fraction(d.get("radius"), "radius"))
        )
    return points, discs
