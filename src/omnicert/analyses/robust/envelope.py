"""The report's robust figure data: the certified ‖e1,xy‖ envelope over time beside the simulated.

The certified envelope is read from the proved certificate (:mod:`omnicert.proofs.robust`), in
floats (a drawing, not a claim; the claims are the exact bounds).  With V1 = eᵀQe on the region
Ω1 (rate α1, level ρ1) and V2 = ẽᵀPẽ on the steady-state ellipsoid (rate α2, level ρ2),
V̇ ≤ −α(V − ρ) gives (docs/methods/robust.md)

    V1(t) ≤ ρ1 + (V1(0) − ρ1)e^(−α1 t),        ‖e1,xy(t)‖ ≤ √(V1(t) λmax((Q⁻¹)_xy)),

and, from the time t1 at which V1 has fallen to the level whose sublevel set lies in
Ω2 = {V2 ≤ c2} (two stages: V1 ≤ c2/λmax(Q⁻¹P/σ²)), or at which the heading channel has
entered its set (the cascade: V_z(t) ≤ ρ_z + (V_z(0) − ρ_z)e^(−α_z t) reaches its level, and
V2(t1) ≤ λmax(Q⁻¹P)/σ² on Ω1),

    V2(t) ≤ ρ2 + (V2(t1) − ρ2)e^(−α2 (t − t1)),  ‖e1,xy(t)‖ ≤ σ√(V2(t) λmax((P⁻¹)_xy)).

The envelope is the smaller of the two; it decays to the ellipsoids' ultimate bound
σ√(ρ2 λmax((P⁻¹)_xy)).  When the tube around the forced response proves a smaller bound
(docs/methods/robust.md#tube), the figure draws that bound as the ultimate line: the tube is
entered in finite time, which this envelope does not time.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from omnicert.core.spec import Spec
from omnicert.numeric.exact import float_matrix
from omnicert.proofs.robust import RobustCertificate, RobustFacts

if TYPE_CHECKING:
    from omnicert.analyses.robust import RobustProofs, RobustRecord

__all__ = ["certified_envelope", "ellipsoid_ultimate", "figure_series"]

#: Points of the certified envelope's time grid.
_CERTIFIED_POINTS = 400


def _lmax(M: np.ndarray) -> float:
    return float(np.max(np.linalg.eigvalsh(0.5 * (M + M.T))))


def ellipsoid_ultimate(cert: RobustCertificate, facts: RobustFacts) -> float | None:
    """The invariant ellipsoids' own position bound σ√(ρ2 λmax((P⁻¹)_xy)) [m], or None."""
    if cert.steady is None:
        return None if cert.region is None else 0.0
    P = float_matrix(cert.steady.P)
    return float(cert.scale) * math.sqrt(
        float(facts.steady_level) * _lmax(np.linalg.inv(P)[:2, :2])
    )


def certified_envelope(
    spec: Spec, cert: RobustCertificate, facts: RobustFacts, times: np.ndarray
) -> np.ndarray:
    """The ellipsoids' certified bound on ‖e1,xy(t)‖ at ``times`` [s] (from the start time) [m].

    Infinite everywhere when the certificate has no ellipsoids (the tube alone).
    """
    t = np.asarray(times, dtype=float)
    own = ellipsoid_ultimate(cert, facts)
    if own is None:
        return np.full(t.shape, np.inf)
    ultimate = own
    out = np.full(t.shape, np.inf)
    e0 = spec.initial_error()
    sigma = float(cert.scale)
    if cert.steady is None:  # no disturbance: the region's decay to 0
        rho2, alpha2, P = 0.0, 0.0, None
    else:
        P = float_matrix(cert.steady.P)
        rho2, alpha2 = float(facts.steady_level), float(cert.steady.alpha)
    t1 = 0.0
    v2_start = float(cert.level)
    if cert.region is not None and e0 is not None:
        Q = float_matrix(cert.region.P)
        rho1, alpha1 = float(facts.region_level or 0.0), float(cert.region.alpha)
        v10 = float(e0 @ Q @ e0)
        v1 = rho1 + max(v10 - rho1, 0.0) * np.exp(-alpha1 * t)
        out = np.sqrt(v1 * _lmax(np.linalg.inv(Q)[:2, :2]))
        if P is None:
            return np.asarray(out, dtype=float)
        # λmax(Q⁻¹P) (Q⁻¹P is similar to the symmetric Q^(−1/2)PQ^(−1/2): real eigenvalues).
        QP = float(np.max(np.linalg.eigvals(np.linalg.solve(Q, P)).real)) / sigma**2
        if cert.heading is None:
            vstar = float(cert.level) / QP
            if v10 > vstar and vstar > rho1:
                t1 = math.log((v10 - rho1) / (vstar - rho1)) / alpha1
            elif v10 > vstar:
                return np.asarray(out, dtype=float)
        else:
            h = cert.heading
            Pz = float_matrix(h.Pz)
            z0 = np.array([e0[2], e0[5]])
            rz, az, lz = float(h.mu / h.alpha), float(h.alpha), float(h.level)
            vz0 = float(z0 @ Pz @ z0)
            if vz0 > lz:
                t1 = math.log((vz0 - rz) / (lz - rz)) / az
            v2_start = QP
    elif P is None:
        return np.zeros(t.shape)
    assert P is not None
    v2 = rho2 + max(v2_start - rho2, 0.0) * np.exp(-alpha2 * np.clip(t - t1, 0.0, None))
    pos2 = sigma * np.sqrt(v2 * _lmax(np.linalg.inv(P)[:2, :2]))
    pos2 = np.where(t >= t1, pos2, np.inf)
    out = np.minimum(out, pos2)
    return np.asarray(np.maximum(out, ultimate * (1 - 1e-12)), dtype=float)


def figure_series(spec: Spec, record: RobustRecord, proofs: RobustProofs) -> dict[str, Any] | None:
    """The robust figure's series: simulated envelopes and the certified envelope [s], [m]."""
    cc = record.cross_check
    if cc is None or cc.envelope is None:
        return None
    env = cc.envelope
    times = np.array(env.times) - spec.trajectory.start_time
    certified = None
    ultimate = None
    t_cert: list[float] = []
    cert, facts = proofs.certificate, proofs.facts
    if cert is not None and facts is not None:
        ultimate = float(facts.position_error)
        own = ellipsoid_ultimate(cert, facts)
        # On its own grid, long enough to come within 5 % of the ellipsoids' ultimate bound (a
        # proof's transient can outlast the simulation).
        end = float(times[-1]) if len(times) else 1.0
        for _ in range(8):
            grid = np.linspace(0.0, end, _CERTIFIED_POINTS)
            values = certified_envelope(spec, cert, facts, grid)
            if own is None or values[-1] <= 1.05 * own or not np.isfinite(values[-1]):
                break
            end *= 2.0
        t_cert = [float(x) for x in grid]
        certified = [float(x) if np.isfinite(x) else None for x in values]
    return {
        "t": [float(x) for x in times],
        "corners": [list(c) for c in env.corners],
        "samples_max": list(env.samples_max),
        "t_certified": t_cert,
        "certified": certified,
        "ultimate": ultimate,
        "simulated_worst": cc.worst_position_error,
        "window": cc.window,
        "robots": cc.robots,
    }
