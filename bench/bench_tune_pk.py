"""The alternative method, measured: alternating P–K LMIs on the light-robot case of bench_tune.

For fixed P the decrease condition Aᵢᵀ P + P Aᵢ + 2αP ⪯ −mI is linear in K1 and R + K2 (the
error dynamics see only these, docs/methods/common-lmi.md) and in α; for fixed gains it is an
LMI in P (bisection on α).  The iteration alternates the two from the Table 1 gains on frozen
samples of the reference velocity; the gains it ends with are then scored by tune's pipeline
scoring (the exact proof), like every CMA-ES candidate.  R + K2 is split in the start's ratio.

    python bench/bench_tune_pk.py [--rounds 8]

Float search, certified scoring: only the final number is a certificate.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

MARGIN = 1e-6
KAPPA = 1e4


def _frozen(spec, samples: int = 24) -> list[np.ndarray]:  # type: ignore[no-untyped-def]
    ref = spec.trajectory
    t = np.linspace(0.0, float(ref.period), samples, endpoint=False)
    return list(ref.sample(t).velocity)


def _a_parts(spec, s: np.ndarray):  # type: ignore[no-untyped-def]
    """A(s; k1, c) = A0 + Σ k1_j E_j + Σ c_j F_j, with c = diag(R + K2)."""
    from omnicert.core.error_dynamics import matrix_G

    d_inv = 1.0 / np.diag(spec.robot.inertia).astype(float)
    a = float(spec.robot.a)
    A0 = np.zeros((6, 6))
    A0[:3, 3:] = np.eye(3)
    A0[3:, :3] = -np.diag(d_inv)
    A0[3:, 3:] = np.diag(d_inv) @ (a * matrix_G(np.asarray(s, float)))
    E, F = [], []
    for j in range(3):
        e = np.zeros((6, 6))
        e[3 + j, j] = -d_inv[j]
        E.append(e)
        f = np.zeros((6, 6))
        f[3 + j, 3 + j] = -d_inv[j]
        F.append(f)
    return A0, E, F


def _matrix(parts, k1, c):  # type: ignore[no-untyped-def]
    A0, E, F = parts
    return A0 + sum(k1[j] * E[j] for j in range(3)) + sum(c[j] * F[j] for j in range(3))


def p_step(parts, k1, c):  # type: ignore[no-untyped-def]
    """Largest α (bisection, 14 solves) with a common P for the fixed gains; (α, P)."""
    import cvxpy as cp

    As = [_matrix(p, k1, c) for p in parts]
    hi = min(-max(np.linalg.eigvals(A).real) for A in As)
    lo, best = 0.0, None
    P = cp.Variable((6, 6), symmetric=True)
    alpha = cp.Parameter(nonneg=True)
    cons = [P >> np.eye(6), P << KAPPA * np.eye(6)]
    cons += [A.T @ P + P @ A + 2 * alpha * P << -MARGIN * np.eye(6) for A in As]
    prob = cp.Problem(cp.Minimize(0), cons)
    for _ in range(14):
        mid = 0.5 * (lo + hi)
        alpha.value = mid
        try:
            prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            prob = cp.Problem(cp.Minimize(0), cons)  # a failed solve counts as infeasible
            hi = mid
            continue
        if prob.status == "optimal":
            lo, best = mid, P.value.copy()
        else:
            hi = mid
    return lo, best


def k_step(parts, P):  # type: ignore[no-untyped-def]
    """Largest α and the gains (k1, c) within bounds for the fixed P (one SDP)."""
    import cvxpy as cp

    k1 = cp.Variable(3)
    c = cp.Variable(3)
    alpha = cp.Variable()
    cons = [k1 >= 1, k1 <= 2000, c >= 2, c <= 4000]
    for p in parts:
        A0, E, F = p
        A = A0 + sum(k1[j] * E[j] for j in range(3)) + sum(c[j] * F[j] for j in range(3))
        M = A.T @ P + P @ A + 2 * alpha * P
        cons.append((M + M.T) / 2 << -MARGIN * np.eye(6))
    try:
        cp.Problem(cp.Maximize(alpha), cons).solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return float("nan"), None, None
    if alpha.value is None:
        return float("nan"), None, None
    return float(alpha.value), np.array(k1.value), np.array(c.value)


def main() -> None:
    from bench_tune import CASES
    from omnicert.input.load import load_spec, read_document, spec_from_data
    from omnicert.tune.objective import Objective, Scoring, score_spec
    from omnicert.tune.run import _gains_data
    from omnicert.tune.search import gains_text
    from omnicert.tune.space import GainSpace, Structure, read_bounds

    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=8)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "gains.yaml"
        path.write_text(CASES["light"]["yaml"], "utf-8")
        spec = load_spec(path)
        data, _pos, file, _raw = read_document(path)
        parts = [_a_parts(spec, s) for s in _frozen(spec)]
        k1 = np.array([200.0, 200, 200])
        k2, r = np.array([200.0, 200, 100]), np.array([200.0, 200, 30])
        c = k2 + r
        t0 = time.perf_counter()
        history = []
        for i in range(args.rounds):
            a_p, P = p_step(parts, k1, c)
            if P is None:
                print(f"round {i}: no P at any rate", flush=True)
                break
            a_k, k1_new, c_new = k_step(parts, P)
            if k1_new is None:
                print(f"round {i}: the K-step failed", flush=True)
                break
            k1, c = k1_new, c_new
            history.append((i, a_p, a_k))
            print(
                f"round {i}: P-step α = {a_p:.4f}, K-step α = {a_k:.4f}, "
                f"k1 = {np.round(k1, 1)}, c = {np.round(c, 1)}",
                flush=True,
            )
        share = k2 / (k2 + r)
        space = GainSpace(Structure.DIAGONAL, read_bounds(None))
        x = list(np.log(np.concatenate([k1, c * share, c * (1 - share)])))
        g = gains_text(space.to_gains(x))
        d = dict(data)
        d["gains"] = _gains_data(g)
        cand = spec_from_data(d, file=file, base_dir=path.parent)
        score, _ = score_spec(cand, Objective.DECAY_RATE, Scoring.PIPELINE)
        print(f"P–K: {args.rounds} rounds in {time.perf_counter() - t0:.1f} s; gains {g}")
        print(f"certified decay rate of the P–K gains (pipeline scoring): {score.value}")


if __name__ == "__main__":
    main()
