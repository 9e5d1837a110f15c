"""The ``robust`` section of a certificate file (``plant:``): written, read, and re-proved.

The section holds every element the robust claims rest on, as exact rationals in text
(docs/methods/robust.md#certificate, docs/threat-model.md#format).  :func:`robust_document`
writes it from a proved :class:`~omnicert.proofs.robust.RobustCertificate`;
:func:`robust_from_document` reads it back strictly, every defect an unproved element
(:class:`~omnicert.proofs.robust.RobustRejected`, named ``robust.<field>``); and
:func:`verify_robust_section`, what ``omnicert verify`` runs, reads it and proves it from the spec
alone with :func:`omnicert.proofs.robust.prove_robust`.
"""

from __future__ import annotations

from collections.abc import Mapping
from fractions import Fraction
from typing import Any

from flint import fmpq_mat

from omnicert.certificate.codec import (
    point_text,
    read_fraction,
    read_matrix,
    read_point,
    velocity_set_json,
)
from omnicert.certificate.format import (
    DECREASE_FIELDS,
    ROBUST_CLAIM_FIELDS,
    ROBUST_FIELDS,
    ROBUST_STATEMENT,
    ROBUST_STATEMENT_ELLIPSOID,
)
from omnicert.certificate.robust_tube import tube_from_document, tube_json
from omnicert.core.spec import Spec
from omnicert.numeric.exact import polytope_vertices
from omnicert.numeric.numbers import rational_matrix_text, rational_text
from omnicert.proofs.robust import (
    Decrease,
    HeadingCertificate,
    RobustCertificate,
    RobustFacts,
    RobustRejected,
    prove_robust,
    robust_unmet,
)
from omnicert.proofs.velocity_set import MAX_NORMALS, Point, VelocitySet

__all__ = ["robust_document", "robust_from_document", "verify_robust_section"]

# -------------------------------------------------------------------------------------------
# Writing
# -------------------------------------------------------------------------------------------


def _decrease_json(d: Decrease, disturbance: bool) -> dict[str, Any]:
    """A decrease condition as text: α of V̇ ≤ −α(V − ρ) (``alpha``), b, P, λ and μ."""
    out: dict[str, Any] = {
        "alpha": rational_text(d.alpha),
        "e23_bound": rational_text(d.b),
        "P": rational_matrix_text(d.P),
        "disc_multipliers": [rational_text(x) for x in d.lam],
    }
    if disturbance:
        out["disturbance_multipliers"] = [rational_text(x) for x in d.mu]
    return out


def robust_document(spec: Spec, cert: RobustCertificate, facts: RobustFacts) -> dict[str, Any]:
    """The ``robust`` section of a certificate file (exact numbers as "p/q" text)."""
    assert spec.plant is not None
    thetas = sorted((t.d1, t.a, t.d3) for t in spec.plant.effective_vertices())
    steady = None
    if cert.steady is not None:
        steady = _decrease_json(cert.steady, True)
        steady["scale"] = rational_text(cert.scale)
        steady["level"] = rational_text(cert.level)
        steady["heading_multiplier"] = rational_text(cert.steady.tau)
    heading = None
    if cert.heading is not None:
        h = cert.heading
        heading = {
            "P": rational_matrix_text(h.Pz),
            "alpha": rational_text(h.alpha),
            "multiplier": rational_text(h.mu),
            "level": rational_text(h.level),
        }
    return {
        "statement": ROBUST_STATEMENT,
        "box": [
            {"parameter": n, "lo": rational_text(lo), "hi": rational_text(hi)}
            for n, lo, hi in spec.plant.intervals
        ],
        "vertices": [point_text(v) for v in thetas],
        "velocity_set": velocity_set_json(cert.velocities),
        "disturbance_bound": {
            "xy": rational_text(cert.disturbance[0]),
            "z": rational_text(cert.disturbance[1]),
        },
        "robust_stability": {
            "decay_rate": rational_text(cert.rate.alpha / 2),
            "P": rational_matrix_text(cert.rate.P),
            "disc_multipliers": [rational_text(x) for x in cert.rate.lam],
        },
        "region": None if cert.region is None else _decrease_json(cert.region, True),
        "heading": heading,
        "steady": steady,
        "tube": None if cert.tube is None else tube_json(cert.tube),
        "claim": {
            "decay_rate": rational_text(cert.rate.alpha / 2),
            "position_error": rational_text(cert.position_error),
            "heading_error": rational_text(cert.heading_error),
            "initial_error_inside": True if facts.initial_error_inside else None,
            "torque_bound": None if cert.torque_bound is None else rational_text(cert.torque_bound),
        },
        "margins": {"min_pivot": rational_text(facts.min_pivot)},
    }


# -------------------------------------------------------------------------------------------
# Reading: every defect is an unproved element, named robust.<field>
# -------------------------------------------------------------------------------------------


def _frac(x: Any, where: str) -> Fraction:
    return read_fraction(x, f"robust.{where}", RobustRejected)


def _dict(doc: Any, key: str, where: str, allowed: set[str]) -> dict[str, Any]:
    value = doc.get(key) if isinstance(doc, Mapping) else None
    if not isinstance(value, dict):
        raise RobustRejected(f"robust.{where}{key}: missing or not an object")
    extra = sorted(set(value) - allowed)
    if extra:
        raise RobustRejected(
            f"robust.{where}{key}.{extra[0]}: not a field of it; verify cannot re-derive it"
        )
    return value


def _list(doc: Mapping[str, Any], key: str, where: str) -> list[Any]:
    value = doc.get(key)
    if not isinstance(value, list):
        raise RobustRejected(f"robust.{where}{key}: missing or not a list")
    return value


def _matrix(rows: Any, n: int, where: str) -> fmpq_mat:
    return read_matrix(rows, n, f"robust.{where}", RobustRejected, symmetric=True)


def _point(raw: Any, where: str) -> Point:
    return read_point(raw, f"robust.{where}", RobustRejected)


def _velocity_set_from(doc: Mapping[str, Any]) -> VelocitySet:
    """The section's S; the vertices it lists are compared at once with the ones derived here."""
    raw = doc.get("velocity_set")
    if not isinstance(raw, dict):
        raise RobustRejected("robust.velocity_set: missing")
    if raw.get("kind") == "disc":
        if set(raw) - {"kind", "radius", "yaw"}:
            raise RobustRejected("robust.velocity_set: a disc has only a radius and a yaw rate")
        return VelocitySet(
            "disc",
            radius=_frac(raw.get("radius"), "velocity_set.radius"),
            yaw=_frac(raw.get("yaw"), "velocity_set.yaw"),
        )
    if raw.get("kind") != "polytope" or set(raw) - {"kind", "normals", "offsets", "vertices"}:
        raise RobustRejected("robust.velocity_set: a disc or a polytope (normals, offsets)")
    normals = [_point(n, "velocity_set.normals") for n in _list(raw, "normals", "velocity_set.")]
    offsets = [_frac(c, "velocity_set.offsets") for c in _list(raw, "offsets", "velocity_set.")]
    if len(normals) != len(offsets) or not normals or len(normals) > MAX_NORMALS:
        raise RobustRejected("robust.velocity_set: normals and offsets differ in number")
    vertices = polytope_vertices(normals, offsets)  # derived here, never read
    if "vertices" in raw:
        declared = [_point(v, "velocity_set.vertices") for v in _list(raw, "vertices", "")]
        if sorted(declared) != sorted(vertices):
            raise RobustRejected(
                "robust.velocity_set.vertices: not the vertices of the H-description"
            )
    return VelocitySet(
        "polytope", normals=tuple(normals), offsets=tuple(offsets), vertices=tuple(vertices)
    )


def _decrease_from(raw: Mapping[str, Any], where: str, disturbance: bool) -> Decrease:
    P = _matrix(raw.get("P"), 6, f"{where}.P")
    alpha = _frac(raw.get("alpha"), f"{where}.alpha")
    b = _frac(raw.get("e23_bound"), f"{where}.e23_bound")
    lam = tuple(_frac(x, f"{where}.disc_multipliers") for x in _list(raw, "disc_multipliers", ""))
    mu: tuple[Fraction, ...] = ()
    if disturbance:
        mu = tuple(
            _frac(x, f"{where}.disturbance_multipliers")
            for x in _list(raw, "disturbance_multipliers", f"{where}.")
        )
    tau = Fraction(0)
    if "heading_multiplier" in raw:
        tau = _frac(raw["heading_multiplier"], f"{where}.heading_multiplier")
    if b < 0:
        raise RobustRejected(f"robust.{where}.e23_bound: negative")
    return Decrease(P, alpha, mu, lam, (), b, tau)


def robust_from_document(
    spec: Spec, doc: Any
) -> tuple[RobustCertificate, list[tuple[Fraction, Fraction, Fraction]], dict[str, Any]]:
    """Read a ``robust`` section: (certificate, declared vertices, claim object).

    Raises
    ------
    RobustRejected
        When a field is missing, unknown, of the wrong form, or not the spec's.
    """
    if not isinstance(doc, dict):
        raise RobustRejected("robust: not an object")
    extra = sorted(set(doc) - ROBUST_FIELDS)
    if extra:
        raise RobustRejected(f"robust.{extra[0]}: not a field of it; verify cannot re-derive it")
    tube = None if doc.get("tube") is None else tube_from_document(doc["tube"])
    statements = (
        (ROBUST_STATEMENT,) if tube is not None else (ROBUST_STATEMENT, ROBUST_STATEMENT_ELLIPSOID)
    )
    if doc.get("statement") not in statements:
        raise RobustRejected("robust.statement: not the statement of a robust certificate")
    box = spec.plant
    if box is None:
        raise RobustRejected("robust: the spec has no plant: section")
    stated_box = []
    for item in _list(doc, "box", ""):
        if not isinstance(item, dict) or set(item) != {"parameter", "lo", "hi"}:
            raise RobustRejected("robust.box: each entry is {parameter, lo, hi}")
        stated_box.append((item["parameter"], _frac(item["lo"], "box"), _frac(item["hi"], "box")))
    if tuple(stated_box) != box.intervals:
        raise RobustRejected("robust.box: not the spec's plant: box")
    vertices = [_point(v, "vertices") for v in _list(doc, "vertices", "")]
    S = _velocity_set_from(doc)
    dist = _dict(doc, "disturbance_bound", "", {"xy", "z"})
    delta = (
        _frac(dist.get("xy"), "disturbance_bound.xy"),
        _frac(dist.get("z"), "disturbance_bound.z"),
    )
    raw_rate = _dict(doc, "robust_stability", "", {"decay_rate", "P", "disc_multipliers"})
    rate = Decrease(
        _matrix(raw_rate.get("P"), 6, "robust_stability.P"),
        2 * _frac(raw_rate.get("decay_rate"), "robust_stability.decay_rate"),
        (),
        tuple(
            _frac(x, "robust_stability.disc_multipliers")
            for x in _list(raw_rate, "disc_multipliers", "robust_stability.")
        ),
        (),
        Fraction(0),
    )
    region = None
    if doc.get("region") is not None:
        raw = _dict(doc, "region", "", DECREASE_FIELDS | {"disturbance_multipliers"})
        region = _decrease_from(raw, "region", True)
    heading = None
    if doc.get("heading") is not None:
        h = _dict(doc, "heading", "", {"P", "alpha", "multiplier", "level"})
        heading = HeadingCertificate(
            _matrix(h.get("P"), 2, "heading.P"),
            _frac(h.get("alpha"), "heading.alpha"),
            _frac(h.get("multiplier"), "heading.multiplier"),
            _frac(h.get("level"), "heading.level"),
        )
    steady = None
    scale, level = Fraction(1), Fraction(0)
    if doc.get("steady") is not None:
        raw = _dict(
            doc,
            "steady",
            "",
            DECREASE_FIELDS | {"disturbance_multipliers", "scale", "level", "heading_multiplier"},
        )
        steady = _decrease_from(raw, "steady", True)
        scale = _frac(raw.get("scale"), "steady.scale")
        level = _frac(raw.get("level"), "steady.level")
    claim = _dict(doc, "claim", "", ROBUST_CLAIM_FIELDS)
    torque_raw = claim.get("torque_bound")
    cert = RobustCertificate(
        S,
        delta,
        rate,
        region,
        heading,
        steady,
        scale,
        level,
        _frac(claim.get("position_error"), "claim.position_error"),
        _frac(claim.get("heading_error"), "claim.heading_error"),
        None if torque_raw is None else _frac(torque_raw, "claim.torque_bound"),
        tube,
    )
    if _frac(claim.get("decay_rate"), "claim.decay_rate") != rate.alpha / 2:
        raise RobustRejected("robust.claim.decay_rate: not the rate of robust_stability")
    return cert, vertices, claim


# -------------------------------------------------------------------------------------------
# Verifying
# -------------------------------------------------------------------------------------------


def verify_robust_section(
    spec: Spec, doc: Mapping[str, Any]
) -> tuple[list[str], RobustFacts | None]:
    """What ``omnicert verify`` runs on a certificate file: its checks and proved facts.

    The facts are None without a robust section; a failing proof raises RobustRejected.

    A spec with ``plant:`` needs the ``robust`` section (the nominal claim is about one robot
    of the box only); a spec without it must not have one.
    """
    if "robust" not in doc:
        if spec.plant is not None:
            raise RobustRejected(
                "robust: the spec declares plant:; the certificate proves nothing for the box "
                "(no robust section)"
            )
        return [], None
    cert, vertices, claim = robust_from_document(spec, doc["robust"])
    facts = prove_robust(spec, cert, vertices)
    stated_inside = claim.get("initial_error_inside")
    if stated_inside != (True if facts.initial_error_inside else None):
        raise RobustRejected("robust.claim.initial_error_inside: not what the proof gives")
    margins = doc["robust"].get("margins")
    if not isinstance(margins, dict) or set(margins) != {"min_pivot"}:
        raise RobustRejected("robust.margins: only min_pivot")
    if _frac(margins["min_pivot"], "margins.min_pivot") > facts.min_pivot:
        raise RobustRejected("robust.margins.min_pivot: above the smallest pivot proved")
    unmet = robust_unmet(spec, facts)
    if unmet:
        raise RobustRejected("; ".join(unmet))
    return [
        *facts.checks,
        "robust: the proved bounds meet every requirement the spec declares",
    ], facts
