"""Test hooks: make the SDP solver lie (fault injection).  Off by default, free when off.

The one place solves happen (:mod:`omnicert.numeric.sdp`: the Clarabel calls of the
common-P problems and of the periodic ones) asks :func:`active_fault`
after each solve; with no fault set that is one global read.  A fault is set for a block of
code with :func:`solver_fault`, or for a whole process with the environment variable
``OMNICERT_FAULT=<mode>`` (read once, when this module is imported).  Modes
(:class:`SolverFault`):

``perturbed``
    status "optimal" with a wrong P: the common P's smallest eigen-direction flipped
    (P − 2λ_min·vvᵀ, indefinite), the periodic solution vector negated (every P_k ≺ 0);
``random``
    status "optimal" with a random symmetric P (seeded: the same lie in every run);
``nan``
    status "optimal" with every entry NaN;
``exception``
    the solver raises :class:`InjectedSolverError` instead of returning;
``timeout``
    the solver stops at its iteration or time limit (status ``user_limit`` / ``MaxIterations``;
    simulated, never by waiting).

Whatever the mode, a correct build ends the analysis as "not certified" or "failed" with the
reason: never CERTIFIED, never a traceback (tests/test_fault_injection.py).
"""

from __future__ import annotations

import enum
import os
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

__all__ = [
    "FAULT_ENV",
    "InjectedSolverError",
    "SolverFault",
    "active_fault",
    "lie_matrix",
    "lie_vector",
    "solver_fault",
]

FAULT_ENV = "OMNICERT_FAULT"


class SolverFault(enum.Enum):
    """How the solver lies (module docstring)."""

    PERTURBED = "perturbed"
    RANDOM = "random"
    NAN = "nan"
    EXCEPTION = "exception"
    TIMEOUT = "timeout"


class InjectedSolverError(RuntimeError):
    """The exception the ``exception`` mode raises in place of the solver's answer."""


def _from_env() -> SolverFault | None:
    text = os.environ.get(FAULT_ENV, "").strip()
    if not text:
        return None
    try:
        return SolverFault(text)
    except ValueError:
        allowed = ", ".join(m.value for m in SolverFault)
        raise SystemExit(f"{FAULT_ENV}={text!r}: not a fault mode (allowed: {allowed})") from None


_active: SolverFault | None = _from_env()
_rng = np.random.default_rng(0)


def active_fault() -> SolverFault | None:
    """The fault in force, or None (the normal case)."""
    return _active


@contextmanager
def solver_fault(mode: SolverFault | str) -> Iterator[SolverFault]:
    """Make every solve inside the block lie in the given way (restored on exit)."""
    global _active, _rng
    previous = _active
    _active = SolverFault(mode)
    _rng = np.random.default_rng(0)
    try:
        yield _active
    finally:
        _active = previous


def lie_matrix(P: np.ndarray, fault: SolverFault) -> np.ndarray:
    """The wrong symmetric matrix an "optimal" solve returns in place of P."""
    if fault is SolverFault.NAN:
        return np.full_like(P, np.nan)
    if fault is SolverFault.RANDOM:
        G = _rng.normal(size=P.shape)
        out: np.ndarray = 0.5 * (G + G.T) * float(np.max(np.abs(P)) or 1.0)
        return out
    lam, vec = np.linalg.eigh(0.5 * (P + P.T))
    v = vec[:, 0]
    flipped: np.ndarray = P - (2.0 * lam[0] + 1e-3 * abs(lam[0])) * np.outer(v, v)
    return flipped


def lie_vector(x: np.ndarray, fault: SolverFault) -> np.ndarray:
    """The wrong solution vector an "optimal" conic solve returns in place of x."""
    if fault is SolverFault.NAN:
        return np.full_like(x, np.nan)
    if fault is SolverFault.RANDOM:
        out: np.ndarray = _rng.normal(size=x.shape) * float(np.max(np.abs(x)) or 1.0)
        return out
    negated: np.ndarray = -x
    return negated
