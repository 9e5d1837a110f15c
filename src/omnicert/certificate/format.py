"""The certificate file format: its kind, schema versions, statements and field lists.

What a file of each method may hold, and the only texts ``verify`` accepts for its claims
(docs/threat-model.md#format; the robust section: docs/methods/robust.md#certificate).  A field
outside these lists is one ``verify`` cannot re-derive, so the file is rejected.
"""

from __future__ import annotations

import enum

__all__ = [
    "CERTIFICATE_KIND",
    "CERTIFICATE_SCHEMA_VERSION",
    "CLAIM_FIELDS",
    "COMMON_STATEMENT",
    "DECREASE_FIELDS",
    "FACTORISATION",
    "FIELDS",
    "FILE_FIELDS",
    "MAX_CERTIFICATE_BYTES",
    "MAX_FURTHER_PROOFS",
    "MAX_GRID_INTERVALS",
    "PERIODIC_STATEMENT",
    "PROOF_FIELDS",
    "READABLE_VERSIONS",
    "ROBUST_CLAIM_FIELDS",
    "ROBUST_FIELDS",
    "ROBUST_STATEMENT",
    "ROBUST_STATEMENT_ELLIPSOID",
    "STATEMENTS",
    "ClaimKind",
    "ProofRole",
]

CERTIFICATE_KIND = "omnicert-lyapunov-certificate"
#: 2: the main proof and its ``further_proofs`` (docs/threat-model.md#format).  Files of
#: schema version 1 (one proof, no ``further_proofs``) are still read and verified.
CERTIFICATE_SCHEMA_VERSION = 2
READABLE_VERSIONS = (1, 2)
#: Largest certificate file read [bytes]; a periodic certificate with 512 intervals is < 2 MiB.
MAX_CERTIFICATE_BYTES = 16 << 20
#: Most grid intervals of a periodic certificate read (the search stops at 512).
MAX_GRID_INTERVALS = 4096
#: Most further proofs read (a build writes at most two).
MAX_FURTHER_PROOFS = 8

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
#: The claim of the ``robust`` section, in words; ``verify`` accepts no other text for it.
ROBUST_STATEMENT = (
    "for every robot whose parameters lie in the plant: box, driven by the controller built "
    "from the nominal robot: the linear part of the error dynamics is exponentially stable at "
    "rate ≥ robust_stability.decay_rate for every reference velocity in S; every error starting "
    "in the region stays in it; every error enters, in finite time, and stays in the "
    "steady-state ellipsoid or the tube around the forced periodic response, whichever each "
    "bound rests on, on which ‖(e11, e12)‖ ≤ position_error and |e13| ≤ heading_error; every "
    "wheel torque stays ≤ torque_bound on the region"
)
#: The statement of robust sections written before the tube (docs/methods/robust.md#tube):
#: read only in a section without a tube, whose claim it states.
ROBUST_STATEMENT_ELLIPSOID = (
    "for every robot whose parameters lie in the plant: box, driven by the controller built "
    "from the nominal robot: the linear part of the error dynamics is exponentially stable at "
    "rate ≥ robust_stability.decay_rate for every reference velocity in S; every error starting "
    "in the region stays in it and enters, in finite time, the steady-state ellipsoid, on which "
    "‖(e11, e12)‖ ≤ position_error and |e13| ≤ heading_error; every wheel torque stays ≤ "
    "torque_bound on the region"
)
#: The statements verify accepts for each method: this version's, and the periodic one of
#: earlier builds (the committed certificates/coupled-circle), which claims less.
STATEMENTS = {
    "common": (COMMON_STATEMENT,),
    "periodic": (
        PERIODIC_STATEMENT,
        "every tracking error starting in Ω(t0) = {eᵀP(t0)e ≤ c} stays in Ω(t) and its norm "
        "decays at least as fast as e^(−α t); P(t) is piecewise linear and periodic on the "
        "grid; without a level the claim is local (c → 0)",
    ),
}

#: The ``error_dynamics`` text: the factorisation every proof uses.
FACTORISATION = (
    "ė = A(x2*(t) + e23·ê3)·e: C(e2)e2 = a·e23·(e22, −e21, 0) is factorised in e23 "
    "(docs/methods/common-lmi.md#nonlinear-term); Ω = {eᵀPe ≤ c} ⊂ {|e23| ≤ b}"
)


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


#: The fields of a certificate of each method, and of its claim.  A field outside these is
#: something ``verify`` cannot re-derive, so the certificate is rejected (docs/threat-model.md).
#: The fields every certificate file has, whatever its method (and its optional robust section).
FILE_FIELDS = {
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
FIELDS = {
    "robust": FILE_FIELDS,
    "common": FILE_FIELDS | {"claim", "velocity_set", "pieces", "P", "multipliers", "margins"},
    "periodic": FILE_FIELDS | {"claim", "grid", "P", "Y", "margins"},
}
#: The fields of a further proof of each method (schema version 2): its role, method, claim
#: and witnesses; the spec, input and versions are the file's.
PROOF_FIELDS = {
    "common": {"role", "method", "claim", "velocity_set", "pieces", "P", "multipliers", "margins"},
    "periodic": {"role", "method", "claim", "grid", "P", "Y", "margins"},
}
CLAIM_FIELDS = {
    "statement",
    "speed_factors",
    "decay_rate",
    "e23_bound",
    "region_level",
    "initial_error_inside",
    "torque_bound",
}

#: The fields of the ``robust`` section (docs/methods/robust.md#certificate), of its claim, and
#: of each decrease condition in it (region, steady).
ROBUST_FIELDS = {
    "statement",
    "box",
    "vertices",
    "velocity_set",
    "disturbance_bound",
    "robust_stability",
    "region",
    "heading",
    "steady",
    "tube",
    "claim",
    "margins",
}
ROBUST_CLAIM_FIELDS = {
    "decay_rate",
    "position_error",
    "heading_error",
    "initial_error_inside",
    "torque_bound",
}
DECREASE_FIELDS = {"alpha", "e23_bound", "P", "disc_multipliers"}
