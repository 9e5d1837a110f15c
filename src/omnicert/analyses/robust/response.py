"""Robust tube, the candidate: the periodic orbits of sampled robots, interpolated in u (floats).

The candidate ẽ(t, u) of :mod:`omnicert.proofs.robust_response` is data: nothing here is
trusted, the proofs bound its defect whatever it is (docs/methods/robust.md#tube).  A good
candidate is the forced periodic response of every robot of the box:

- the robots at the tensor Chebyshev points of the box, u_i = cos((2l + 1)π/(2n + 2)),
  l = 0..n, in each uncertain parameter (:data:`DEGREES`);
- for each, the periodic orbit of the exact nonlinear error dynamics (docs/methods/robust.md,
  "The mismatch dynamics") under its own w(t, θ): the fixed point of the period map by Newton's
  method with the monodromy matrix of the linear part, Φ(T) (a quasi-Newton step: the quadratic
  term moves the Jacobian by O(‖e‖)), all robots at once by fixed-step RK4;
- its values e1, h·e2, h²·ė2 at the grid nodes, interpolated in u by the tensor polynomial of
  degree n through the Chebyshev points (Trefethen, *Approximation Theory and Approximation
  Practice*, SIAM 2013, ch. 4 and 8: near-best for smooth functions), in the monomial basis, and
  rounded to dyadic rationals.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import numpy.typing as npt

from omnicert.core.plant import ParameterBox, effective_parameters
from omnicert.core.spec import Spec
from omnicert.numeric.exact import round_dyadic
from omnicert.proofs.robust_response import Candidate

__all__ = ["DEGREES", "INTERVALS", "build_candidate", "periodic_orbits"]

FloatArray = npt.NDArray[np.float64]

#: Degree n in each u_i by the number k of uncertain parameters: (n + 1)ᵏ robots are solved
#: (9, 25, 27; more parameters are left to the invariant ellipsoids).  The defect falls fast with
#: n: on a Table 1 lemniscate at 0.88 rad/s with I_φ ± 37 % its force bound is 9.7 N at n = 4,
#: 2.6 N at 6 and 0.6 N at 8 (the largest degree a certificate may have: MAX_DEGREE).
DEGREES = {1: 8, 2: 4, 3: 2}
#: Candidate intervals per period: the reference's Taylor remainder over T/128 is below 10⁻⁵
#: of its size on the Table 1 lemniscate (:mod:`omnicert.proofs.taylor`).
INTERVALS = 128
#: RK4 steps per candidate interval (their error is the candidate's, which the defect bound sees).
SUBSTEPS = 4
#: Newton steps at most; the iteration stops when a step moves e(t0) by less than this [SI].
_NEWTON_STEPS = 40
_NEWTON_TOL = 1e-14
#: Dyadic rounding of the node data [bits below 1 SI unit]: 2⁻⁴⁴ ≈ 6·10⁻¹⁴, short in a
#: certificate file and far below any bound (measured: it moves the payload circle's force defect
#: from 5·10⁻⁸ N to 1.1·10⁻⁷ N, against forces of about 1 N, and its tube radius stays 10⁻⁹ m).
_ROUND_BITS = 44


def _nodes(n: int) -> FloatArray:
    return np.cos((2 * np.arange(n + 1) + 1) * np.pi / (2 * (n + 1)))


def _robots(box: ParameterBox, spec: Spec, points: FloatArray) -> tuple[FloatArray, ...]:
    """(d1′, a′, d3′) of the robots with normalised parameters ``points`` (shape (m, k))."""
    names = box.uncertain
    out = []
    for row in points:
        values = {}
        for n, u in zip(names, row, strict=True):
            lo, hi = box.bounds(n)
            values[n] = (lo + hi) / 2 + (hi - lo) / 2 * Fraction(float(u))
        e = effective_parameters(box.robot(values), spec.robot)
        out.append((float(e.d1), float(e.a), float(e.d3)))
    arr = np.array(out)
    return arr[:, 0], arr[:, 1], arr[:, 2]


def periodic_orbits(
    spec: Spec, d1: FloatArray, a: FloatArray, d3: FloatArray, intervals: int, substeps: int
) -> tuple[FloatArray, FloatArray] | str:
    """E and ė at the grid nodes t0 + jT/N of each robot's periodic orbit; or why not.

    Returns arrays of shape (N, robots, 6).
    """
    ref = spec.trajectory
    T = ref.period
    if T is None:
        return "the reference is not periodic"
    n = len(d1)
    steps = intervals * substeps
    h = T / steps
    grid = ref.start_time + h * np.arange(2 * steps + 1) / 2.0
    sample = ref.sample(grid)
    vel, acc = sample.velocity, sample.acceleration
    K1, K2, R = spec.gains.as_float()
    Kp, Kd = np.eye(3) + K1, R + K2
    d1h, ah, d3h = float(spec.robot.d1), float(spec.robot.a), float(spec.robot.d3)
    wx = ((d1h - d1)[None] * acc[:, :1] + (ah - a)[None] * (vel[:, 2] * vel[:, 1])[:, None]) / d1
    wy = ((d1h - d1)[None] * acc[:, 1:2] - (ah - a)[None] * (vel[:, 2] * vel[:, 0])[:, None]) / d1
    wz = ((d3h - d3)[None] * acc[:, 2:3]) / d3

    Cols = slice | npt.NDArray[np.intp]

    def rhs(k: int, e: FloatArray, cols: Cols, nonlinear: bool, forced: bool) -> FloatArray:
        v = vel[k]
        e1, e2 = e[:3], e[3:]
        force = -(Kp @ e1) - (Kd @ e2)
        s3 = v[2] + (e2[2] if nonlinear else 0.0)
        g1 = a[cols] / d1[cols]
        out = np.empty_like(e)
        out[:3] = e2
        out[3] = force[0] / d1[cols] + g1 * (-s3 * e2[1] - v[1] * e2[2])
        out[4] = force[1] / d1[cols] + g1 * (s3 * e2[0] + v[0] * e2[2])
        out[5] = force[2] / d3[cols]
        if forced:
            out[3] += wx[k][cols]
            out[4] += wy[k][cols]
            out[5] += wz[k][cols]
        return out

    def flow(
        e: FloatArray, cols: Cols, nonlinear: bool, forced: bool, record: bool
    ) -> tuple[FloatArray, list[FloatArray], list[FloatArray]]:
        nodes: list[FloatArray] = []
        slopes: list[FloatArray] = []
        for i in range(steps):
            k = 2 * i
            k1 = rhs(k, e, cols, nonlinear, forced)
            if record and i % substeps == 0:
                nodes.append(e.T.copy())
                slopes.append(k1.T.copy())
            k2 = rhs(k + 1, e + 0.5 * h * k1, cols, nonlinear, forced)
            k3 = rhs(k + 1, e + 0.5 * h * k2, cols, nonlinear, forced)
            k4 = rhs(k + 2, e + h * k3, cols, nonlinear, forced)
            e = e + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        return e, nodes, slopes

    # Monodromy of the linear part: the 6 unit columns of every robot at once.
    cols = np.repeat(np.arange(n), 6)
    unit = np.tile(np.eye(6), (1, n))
    end, _, _ = flow(unit, cols, False, False, False)
    Phi = np.transpose(end.reshape(6, n, 6), (1, 0, 2))  # (robot, row, column)
    with np.errstate(all="ignore"):
        try:
            J = np.linalg.inv(Phi - np.eye(6)[None])
        except np.linalg.LinAlgError:
            return "a sampled robot has a Floquet multiplier 1"
    e0 = np.zeros((6, n))
    everyone = slice(None)
    for _ in range(_NEWTON_STEPS):
        eT, _, _ = flow(e0, everyone, True, True, False)
        step = np.einsum("nij,jn->in", J, eT - e0)
        e0 = e0 - step
        if not np.all(np.isfinite(e0)):
            return "the periodic orbit of a sampled robot diverges"
        if float(np.abs(step).max()) < _NEWTON_TOL:
            break
    else:
        return "the periodic orbit of a sampled robot did not converge"
    _, nodes, slopes = flow(e0, everyone, True, True, True)
    return np.array(nodes), np.array(slopes)


def build_candidate(
    spec: Spec, box: ParameterBox, intervals: int = INTERVALS, degree: int | None = None
) -> Candidate | str:
    """The candidate of the module docstring, or why none was built."""
    names = box.uncertain
    k = len(names)
    if k == 0:
        return "the box has no width"
    if k not in DEGREES and degree is None:
        return f"{k} uncertain parameters (the tube takes at most {max(DEGREES)})"
    n = degree if degree is not None else DEGREES[k]
    nodes = _nodes(n)
    points = np.array(list(itertools.product(nodes, repeat=k)), dtype=float)
    d1, a, d3 = _robots(box, spec, points)
    orbits = periodic_orbits(spec, d1, a, d3, intervals, SUBSTEPS)
    if isinstance(orbits, str):
        return orbits
    E, Edot = orbits
    T = spec.trajectory.period
    assert T is not None
    h = T / intervals
    data = np.concatenate([E[:, :, :3], h * E[:, :, 3:], h * h * Edot[:, :, 3:]], axis=2)
    alphas = list(itertools.product(range(n + 1), repeat=k))
    V = np.array([[math.prod(u[i] ** al[i] for i in range(k)) for al in alphas] for u in points])
    coef = np.linalg.solve(V, np.moveaxis(data, 1, 0).reshape(len(points), -1))
    coef = coef.reshape(len(alphas), intervals, 9)
    if not np.all(np.isfinite(coef)):
        return "the interpolation of the sampled orbits is not finite"
    rows = tuple(
        tuple(
            tuple(round_dyadic(float(x), _ROUND_BITS) for x in coef[al, j])
            for al in range(len(alphas))
        )
        for j in range(intervals)
    )
    return Candidate(tuple(names), n, rows)
