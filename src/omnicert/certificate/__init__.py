"""Certificate files: write them, read them, and re-prove them from scratch (``omnicert verify``).

A certificate file holds everything its claim rests on, as exact rationals written as text
(docs/threat-model.md#format); ``verify`` recomputes every element and trusts none
(docs/threat-model.md).  The package, by concept:

- :mod:`~omnicert.certificate.format`: the kind, schema versions, statements, field lists,
  proof roles and claim kinds;
- :mod:`~omnicert.certificate.codec`: exact numbers, points, matrices and velocity sets as text,
  and their strict decoders;
- :mod:`~omnicert.certificate.build`: documents from proved certificates and from a check;
- :mod:`~omnicert.certificate.file`: reading and writing files, and
  :class:`~omnicert.certificate.file.CertificateFile`, a document's parts parsed once;
- :mod:`~omnicert.certificate.verify`: re-proving a document (:func:`verify_document`);
- :mod:`~omnicert.certificate.robust`: the ``robust`` section (docs/methods/robust.md#certificate).
"""

from __future__ import annotations

from omnicert.certificate.build import (
    CheckCertificate,
    FurtherProof,
    certificate_document,
    check_certificate,
    lmi_certificate_document,
    periodic_certificate_document,
    robust_certificate_document,
)
from omnicert.certificate.file import (
    CertificateFile,
    ProofPart,
    read_certificate,
    write_certificate,
)
from omnicert.certificate.format import (
    CERTIFICATE_KIND,
    CERTIFICATE_SCHEMA_VERSION,
    COMMON_STATEMENT,
    PERIODIC_STATEMENT,
    ClaimKind,
    ProofRole,
)
from omnicert.certificate.verify import CoveredClaim, SpecBuilder, VerifyResult, verify_document

__all__ = [
    "CERTIFICATE_KIND",
    "CERTIFICATE_SCHEMA_VERSION",
    "COMMON_STATEMENT",
    "PERIODIC_STATEMENT",
    "CertificateFile",
    "CheckCertificate",
    "ClaimKind",
    "CoveredClaim",
    "FurtherProof",
    "ProofPart",
    "ProofRole",
    "SpecBuilder",
    "VerifyResult",
    "certificate_document",
    "check_certificate",
    "lmi_certificate_document",
    "periodic_certificate_document",
    "read_certificate",
    "robust_certificate_document",
    "verify_document",
    "write_certificate",
]
