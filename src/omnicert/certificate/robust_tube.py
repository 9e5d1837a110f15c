"""``robust.tube`` of a certificate file: the tube around the forced response, written and read.

Every number is an exact rational as text (docs/threat-model.md#format); the fields are those of
:class:`omnicert.proofs.robust_tube.TubeCertificate` (docs/methods/robust.md#certificate).  Reading
is strict: a missing, unknown or malformed field is an unproved element,
:class:`~omnicert.proofs.robust.RobustRejected` naming ``robust.tube.<field>``; what is read is
then proved by :func:`omnicert.proofs.robust_tube.prove_tube`, never trusted.
"""

from __future__ import annotations

from collections.abc import Mapping
from fractions import Fraction
from typing import Any

from flint import fmpq_mat

from omnicert.certificate.codec import read_fraction, read_matrix
from omnicert.numeric.numbers import rational_matrix_text, rational_text
from omnicert.proofs.robust import HeadingCertificate, RobustRejected
from omnicert.proofs.robust_response import (
    MAX_CANDIDATE_DEGREE,
    MAX_PARAMETERS,
    NODE_WIDTH,
    Candidate,
)
from omnicert.proofs.robust_tube import TubeCertificate

__all__ = ["TUBE_FIELDS", "tube_from_document", "tube_json"]

#: The fields of ``robust.tube``, of its candidate and of its heading tube.
TUBE_FIELDS = {
    "candidate",
    "heading",
    "scale",
    "alpha",
    "P",
    "Y",
    "disturbance_multipliers",
    "force_bound",
    "yaw_remainder",
    "position_error",
    "heading_error",
}
_CANDIDATE_FIELDS = {"parameters", "degree", "nodes"}
_HEADING_FIELDS = {"P", "alpha", "multiplier", "level", "disturbance_bound"}
#: Most intervals of a candidate or tube grid read (the analysis writes 128 and 16).
MAX_INTERVALS = 1024


def tube_json(tube: TubeCertificate) -> dict[str, Any]:
    """``robust.tube`` as certificate text."""
    c, h = tube.candidate, tube.heading
    return {
        "candidate": {
            "parameters": list(c.names),
            "degree": c.degree,
            "nodes": [[[rational_text(x) for x in row] for row in node] for node in c.nodes],
        },
        "heading": {
            "P": rational_matrix_text(h.Pz),
            "alpha": rational_text(h.alpha),
            "multiplier": rational_text(h.mu),
            "level": rational_text(h.level),
            "disturbance_bound": rational_text(tube.heading_disturbance),
        },
        "scale": rational_text(tube.scale),
        "alpha": rational_text(tube.alpha),
        "P": [rational_matrix_text(M) for M in tube.P],
        "Y": [rational_matrix_text(M) for M in tube.Y],
        "disturbance_multipliers": [rational_text(x) for x in tube.mu],
        "force_bound": [rational_text(x) for x in tube.force],
        "yaw_remainder": [rational_text(x) for x in tube.yaw_remainder],
        "position_error": rational_text(tube.position_error),
        "heading_error": rational_text(tube.heading_error),
    }


def _frac(x: Any, where: str) -> Fraction:
    return read_fraction(x, f"robust.tube.{where}", RobustRejected)


def _object(doc: Any, where: str, fields: set[str]) -> Mapping[str, Any]:
    if not isinstance(doc, dict):
        raise RobustRejected(f"robust.tube{where}: not an object")
    missing = sorted(fields - set(doc))
    if missing:
        raise RobustRejected(f"robust.tube{where}.{missing[0]}: missing")
    extra = sorted(set(doc) - fields)
    if extra:
        raise RobustRejected(
            f"robust.tube{where}.{extra[0]}: not a field of it; verify cannot re-derive it"
        )
    return doc


def _list(raw: Any, where: str, n: int | None = None) -> list[Any]:
    if not isinstance(raw, list) or (n is not None and len(raw) != n):
        size = "" if n is None else f" of {n}"
        raise RobustRejected(f"robust.tube.{where}: not a list{size}")
    if len(raw) > MAX_INTERVALS * MAX_INTERVALS:
        raise RobustRejected(f"robust.tube.{where}: too long")
    return raw


def _matrix(raw: Any, n: int, where: str) -> fmpq_mat:
    return read_matrix(raw, n, f"robust.tube.{where}", RobustRejected, symmetric=True)


def _candidate(raw: Any) -> Candidate:
    doc = _object(raw, ".candidate", _CANDIDATE_FIELDS)
    names = doc["parameters"]
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise RobustRejected("robust.tube.candidate.parameters: not a list of names")
    degree = doc["degree"]
    if not isinstance(degree, int) or isinstance(degree, bool):
        raise RobustRejected("robust.tube.candidate.degree: not an integer")
    if not 0 <= degree <= MAX_CANDIDATE_DEGREE or len(names) > MAX_PARAMETERS:
        raise RobustRejected("robust.tube.candidate.degree: out of range")
    width = (degree + 1) ** len(names)
    nodes_raw = _list(doc["nodes"], "candidate.nodes")
    if not 1 <= len(nodes_raw) <= MAX_INTERVALS:
        raise RobustRejected("robust.tube.candidate.nodes: not 1 to 1024 nodes")
    nodes = []
    for node in nodes_raw:
        rows = _list(node, "candidate.nodes", width)
        nodes.append(
            tuple(
                tuple(
                    _frac(x, "candidate.nodes") for x in _list(row, "candidate.nodes", NODE_WIDTH)
                )
                for row in rows
            )
        )
    return Candidate(tuple(names), degree, tuple(nodes))


def tube_from_document(raw: Any) -> TubeCertificate:
    """Read ``robust.tube`` strictly (module docstring).

    Raises
    ------
    RobustRejected
        When a field is missing, unknown or of the wrong form.
    """
    doc = _object(raw, "", TUBE_FIELDS)
    cand = _candidate(doc["candidate"])
    h = _object(doc["heading"], ".heading", _HEADING_FIELDS)
    heading = HeadingCertificate(
        _matrix(h["P"], 2, "heading.P"),
        _frac(h["alpha"], "heading.alpha"),
        _frac(h["multiplier"], "heading.multiplier"),
        _frac(h["level"], "heading.level"),
    )
    P_raw = _list(doc["P"], "P")
    n = len(P_raw)
    if not 1 <= n <= MAX_INTERVALS:
        raise RobustRejected("robust.tube.P: not 1 to 1024 matrices")
    lists = {
        key: tuple(_frac(x, key) for x in _list(doc[key], key, n))
        for key in ("disturbance_multipliers", "force_bound", "yaw_remainder")
    }
    return TubeCertificate(
        cand,
        heading,
        _frac(h["disturbance_bound"], "heading.disturbance_bound"),
        _frac(doc["scale"], "scale"),
        _frac(doc["alpha"], "alpha"),
        tuple(_matrix(M, 4, "P") for M in P_raw),
        tuple(_matrix(M, 4, "Y") for M in _list(doc["Y"], "Y", n)),
        lists["disturbance_multipliers"],
        lists["force_bound"],
        lists["yaw_remainder"],
        _frac(doc["position_error"], "position_error"),
        _frac(doc["heading_error"], "heading_error"),
    )
