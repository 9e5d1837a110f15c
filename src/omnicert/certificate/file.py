"""Certificate files on disk, and :class:`CertificateFile`: a file's parts, parsed once.

:func:`read_certificate` reads a file's JSON object (size-limited), :func:`write_certificate`
writes one atomically, and :meth:`CertificateFile.parse` splits a document into its header (the
spec, the input's path and hash, the method, the schema version), its main proof, its further
proofs with their roles, and its robust section (docs/threat-model.md#format).  The proofs'
witnesses stay as written: ``verify`` decodes each as it proves it
(:mod:`omnicert.certificate.verify`), so that a file's first defect is the one it reports.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from omnicert.certificate.codec import Malformed, Rejected, get_field
from omnicert.certificate.format import (
    CERTIFICATE_KIND,
    CERTIFICATE_SCHEMA_VERSION,
    FIELDS,
    MAX_CERTIFICATE_BYTES,
    MAX_FURTHER_PROOFS,
    PROOF_FIELDS,
    READABLE_VERSIONS,
    ProofRole,
)
from omnicert.errors import InputError
from omnicert.files import write_atomic

__all__ = ["CertificateFile", "ProofPart", "read_certificate", "write_certificate"]


@dataclass(frozen=True, slots=True)
class ProofPart:
    """One proof of a certificate file, as written: where it is, its method, role and fields.

    Attributes
    ----------
    where
        The prefix of its fields in messages: ``""`` for the main proof, else
        ``"further_proofs[i]."``.
    method
        ``"common"`` or ``"periodic"``.
    role
        What a further proof stands for; None for the main proof.
    fields
        Its ``claim``, witnesses and ``margins`` (and ``method``, ``role``), as written.
    """

    where: str
    method: str
    role: ProofRole | None
    fields: Mapping[str, Any]

    @property
    def name(self) -> str:
        """``"claim"`` (the main proof) or ``"further_proofs[i]"``: how results name it."""
        return self.where[:-1] if self.where else "claim"


@dataclass(frozen=True, slots=True)
class CertificateFile:
    """A certificate document split into its parts; nothing in it is proved yet.

    Attributes
    ----------
    document
        The JSON object as read.
    schema_version
        1 or 2 (:data:`omnicert.certificate.format.READABLE_VERSIONS`).
    method
        The main proof's method: ``"common"``, ``"periodic"`` or ``"robust"`` (the robust
        section is the whole proof).
    input_path, input_sha256
        The input file's path (provenance) and SHA-256, as written.
    spec_document
        The validated spec the file stores.
    error_dynamics
        The factorisation text, as written (``verify`` compares it).
    main
        The main proof; None for a file of method ``robust``.
    """

    document: Mapping[str, Any]
    schema_version: int
    method: str
    input_path: Any
    input_sha256: Any
    spec_document: Mapping[str, Any]
    error_dynamics: Any
    main: ProofPart | None

    @classmethod
    def parse(cls, doc: Mapping[str, Any]) -> CertificateFile:
        """Check a document's header and fields, and split it into its parts.

        Raises
        ------
        Malformed
            When it is not a certificate file this version reads (the field named).
        Rejected
            When it has a field this version cannot re-derive.
        """
        if doc.get("kind") != CERTIFICATE_KIND:
            raise Malformed(f"kind: expected {CERTIFICATE_KIND!r}")
        version = doc.get("schema_version")
        if version not in READABLE_VERSIONS or isinstance(version, bool):
            raise Malformed(
                f"schema_version: expected one of {', '.join(map(str, READABLE_VERSIONS))} "
                f"(this build writes {CERTIFICATE_SCHEMA_VERSION})"
            )
        method = get_field(doc, "method", str)
        if method not in FIELDS:
            raise Malformed(f"method: {method!r} is not supported by this version")
        if method == "robust" and version < CERTIFICATE_SCHEMA_VERSION:
            raise Malformed(f"method: 'robust' needs schema_version {CERTIFICATE_SCHEMA_VERSION}")
        further_field = {"further_proofs"} if version >= 2 and method != "robust" else set()
        fields = FIELDS[method] | further_field
        unknown = sorted(set(doc) - fields)
        if unknown:
            raise Rejected(
                f"{unknown[0]}: not a field of a {method} certificate of schema version {version}; "
                "verify cannot re-derive it"
            )
        section = get_field(doc, "input", dict)
        if set(section) - {"path", "sha256"}:
            extra_key = sorted(set(section) - {"path", "sha256"})[0]
            raise Rejected(f"input.{extra_key}: not a field of input; verify cannot re-derive it")
        spec_document = get_field(doc, "spec", dict)
        main = None
        if method != "robust":
            main = ProofPart(
                "", method, None, {k: v for k, v in doc.items() if k in PROOF_FIELDS[method]}
            )
        return cls(
            doc,
            version,
            method,
            section.get("path"),
            section.get("sha256"),
            spec_document,
            doc.get("error_dynamics"),
            main,
        )

    def further_proofs(self) -> Iterator[ProofPart]:
        """The further proofs, in file order, each checked for its form when it is reached.

        ``verify`` proves each before it reads the next, as it proves the main proof before
        it reads any: a file's first defect in that order is the one it reports.

        Raises
        ------
        Malformed
            For a list that is not one of proofs, a proof that is not an object, or an unknown
            method or role.
        Rejected
            For too many proofs, or a field a proof of its method does not have.
        """
        further = self.document.get("further_proofs", [])
        if not isinstance(further, list):
            raise Malformed("further_proofs: expected a list of proofs")
        if len(further) > MAX_FURTHER_PROOFS:
            raise Rejected(f"further_proofs: more than {MAX_FURTHER_PROOFS} proofs")
        for i, proof in enumerate(further):
            where = f"further_proofs[{i}]."
            if not isinstance(proof, dict):
                raise Malformed(f"{where[:-1]}: expected an object")
            sub = get_field(proof, "method", str, where)
            if sub not in PROOF_FIELDS:
                raise Malformed(f"{where}method: {sub!r} is not supported by this version")
            extra = sorted(set(proof) - PROOF_FIELDS[sub])
            if extra:
                raise Rejected(
                    f"{where}{extra[0]}: not a field of a {sub} proof; verify cannot re-derive it"
                )
            role_raw = get_field(proof, "role", str, where)
            try:
                role = ProofRole(role_raw)
            except ValueError:
                allowed = ", ".join(r.value for r in ProofRole)
                raise Malformed(f"{where}role: {role_raw[:40]!r} (allowed: {allowed})") from None
            yield ProofPart(where, sub, role, proof)

    @property
    def robust(self) -> Any:
        """The ``robust`` section as written (:mod:`omnicert.certificate.robust`), or None."""
        return self.document.get("robust")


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


def write_certificate(path: str | Path, document: Mapping[str, Any]) -> None:
    """Write a certificate document atomically."""
    write_atomic(path, json.dumps(document, indent=1, sort_keys=False) + "\n")
