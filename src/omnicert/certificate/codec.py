"""The text codec of a certificate file: exact numbers, points, matrices and velocity sets.

Every number of a certificate file is an exact rational written as text, ``p/q``
(:func:`omnicert.numeric.numbers.rational_text`, docs/threat-model.md#format).  The encoders here
write the file's shared pieces; the decoders read a field strictly or fail naming it.  A decoder
raises :class:`Malformed` (the file is not a certificate of this version: an input error) unless
it is given another error: the robust section reports every defect as an unproved element
(:mod:`omnicert.certificate.robust`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from fractions import Fraction
from typing import Any

from flint import fmpq_mat

from omnicert.numeric.exact import polytope_vertices
from omnicert.numeric.numbers import rational_text, read_rational, read_rational_matrix
from omnicert.proofs.velocity_set import MAX_NORMALS, Point, VelocitySet

__all__ = [
    "Error",
    "Malformed",
    "Rejected",
    "get_field",
    "point_text",
    "read_fraction",
    "read_matrix",
    "read_point",
    "read_velocity_set",
    "velocity_set_json",
]

#: What a decoder raises for a defect: called with the message, which names the field.
Error = Callable[[str], Exception]


class Malformed(Exception):
    """A file that is not a well-formed certificate of this version (an input error, exit 2)."""


class Rejected(Exception):
    """A declared element that is not proved: the certificate is INVALID for the reason."""


# -------------------------------------------------------------------------------------------
# Encoders
# -------------------------------------------------------------------------------------------


def point_text(p: Sequence[Fraction]) -> list[str]:
    """A point (of R³, or of the effective parameters) as its rationals' text."""
    return [rational_text(x) for x in p]


def velocity_set_json(S: VelocitySet) -> dict[str, Any]:
    """S as certificate text (the H-description and the vertices; a disc's radius and yaw)."""
    if S.kind == "disc":
        return {"kind": "disc", "radius": rational_text(S.radius), "yaw": rational_text(S.yaw)}
    return {
        "kind": "polytope",
        "normals": [point_text(n) for n in S.normals],
        "offsets": [rational_text(c) for c in S.offsets],
        "vertices": [point_text(v) for v in S.vertices],
    }


# -------------------------------------------------------------------------------------------
# Strict decoders
# -------------------------------------------------------------------------------------------


def get_field(
    doc: Mapping[str, Any], key: str, kind: type | tuple[type, ...], where: str = ""
) -> Any:
    """The field ``key`` of ``doc``, of type ``kind``; :class:`Malformed` names it otherwise."""
    if key not in doc:
        raise Malformed(f"{where}{key}: missing")
    value = doc[key]
    if not isinstance(value, kind):
        raise Malformed(f"{where}{key}: wrong type")
    return value


def read_fraction(x: Any, where: str, error: Error = Malformed) -> Fraction:
    """An exact rational (``p/q`` text or an integer) at the field ``where``."""
    return read_rational(x, where, error)


def read_point(raw: Any, where: str, error: Error = Malformed) -> Point:
    """A point of R³: a list of three exact rationals."""
    if not isinstance(raw, list) or len(raw) != 3:
        raise error(f"{where}: each must be 3 rationals")
    return (
        read_fraction(raw[0], where, error),
        read_fraction(raw[1], where, error),
        read_fraction(raw[2], where, error),
    )


def read_matrix(
    rows: Any, n: int, where: str, error: Error = Malformed, *, symmetric: bool = False
) -> fmpq_mat:
    """An n×n matrix of exact rationals; with ``symmetric``, rejected unless it is symmetric."""
    out = read_rational_matrix(rows, n, where, error)
    if symmetric:
        for i in range(n):
            for j in range(i + 1, n):
                if out[i, j] != out[j, i]:
                    raise error(f"{where}: not symmetric")
    return out


def read_velocity_set(doc: Mapping[str, Any]) -> tuple[VelocitySet, list[Point] | None]:
    """S from its H-description (vertices enumerated here), and the vertices the file lists."""
    kind = get_field(doc, "kind", str, "velocity_set.")
    if kind == "disc":
        if set(doc) - {"kind", "radius", "yaw"}:
            raise Rejected("velocity_set: a disc has only a radius and a yaw rate")
        return VelocitySet(
            "disc",
            radius=read_fraction(doc.get("radius"), "velocity_set.radius"),
            yaw=read_fraction(doc.get("yaw"), "velocity_set.yaw"),
        ), None
    if kind != "polytope":
        raise Malformed("velocity_set.kind: must be disc or polytope")
    if set(doc) - {"kind", "normals", "offsets", "vertices"}:
        raise Rejected("velocity_set: a polytope has only normals, offsets and vertices")
    normals_raw = get_field(doc, "normals", list, "velocity_set.")
    offsets_raw = get_field(doc, "offsets", list, "velocity_set.")
    if len(normals_raw) != len(offsets_raw) or not normals_raw:
        raise Malformed("velocity_set: normals and offsets differ in number")
    if len(normals_raw) > MAX_NORMALS:
        raise Rejected(f"velocity_set.normals: {len(normals_raw)} planes (at most {MAX_NORMALS})")
    normals = [read_point(n, "velocity_set.normals") for n in normals_raw]
    offsets = [read_fraction(c, "velocity_set.offsets") for c in offsets_raw]
    declared = None
    if "vertices" in doc:
        raw = get_field(doc, "vertices", list, "velocity_set.")
        declared = [read_point(v, "velocity_set.vertices") for v in raw]
    # The verifier derives the vertices itself; the listed ones are only compared with them.
    vertices = polytope_vertices(normals, offsets)
    S = VelocitySet(
        "polytope", normals=tuple(normals), offsets=tuple(offsets), vertices=tuple(vertices)
    )
    return S, declared
