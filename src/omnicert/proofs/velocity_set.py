"""The velocity set S of a common-P certificate, and the exact proof that it is what it claims.

A common-P certificate quantifies over S: the decrease condition is proved at the pieces of S
(its vertices, or its disc), and convexity carries it to every point of S
(:mod:`omnicert.proofs.common`).  That argument needs three facts, each proved here from the
H-description and the spec, never taken from the certificate file:

1. **S is bounded.**  A polyhedron {v : Nv ≤ c} that is not empty is the convex hull of its
   vertices only when its recession cone {d : Nd ≤ 0} is {0} (Minkowski–Weyl); an unbounded S
   (a cone with one finite vertex, a box left open along the yaw rate) has points far from
   every vertex, where nothing was proved.  The cone is {0} exactly when N has rank 3 and no
   extreme ray exists; every extreme ray of a pointed cone in ℝ³ lies on two of its planes with
   independent normals, so it is ±(n_i × n_j) for some pair.  Each candidate is tested exactly.
2. **The vertices are those of the H-description** (every triple of planes, Cramer's rule,
   exact rationals: :func:`omnicert.numeric.exact.polytope_vertices`), compared with any list a file
   declares.
3. **S holds every reference velocity**: sup_t n_jᵀx2*(t) ≤ c_j for every plane, with a rigorous
   upper bound of the supremum (:meth:`omnicert.core.trajectory.Reference.support_upper`); for a
   disc, the reference's planar velocity runs exactly on a circle of radius ρ ≤ r at exactly the
   disc's yaw rate.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

from omnicert.core.spec import Spec
from omnicert.core.trajectory import Reference
from omnicert.numeric.exact import polytope_vertices

__all__ = [
    "MAX_NORMALS",
    "Point",
    "VelocitySet",
    "polytope_directions",
    "recession_direction",
    "velocity_set",
    "verify_velocity_set",
]

Point = tuple[Fraction, Fraction, Fraction]

#: Most planes an H-polytope S may have.  The search uses at most 26 (the cube's directions);
#: vertex enumeration visits every triple, so the bound keeps ``verify`` of a hostile file at
#: a few thousand 3×3 determinants (32 planes: 4960 triples).
MAX_NORMALS = 32


@dataclass(frozen=True, slots=True)
class VelocitySet:
    """S, proved to hold every x2*(t): a planar disc at a yaw rate, or an H-polytope.

    Attributes
    ----------
    kind
        ``"disc"`` (‖(x21*, x22*)‖ ≤ radius, x23* = yaw) or ``"polytope"``.
    radius, yaw
        The disc's radius [m/s] and yaw rate [rad/s] (``kind == "disc"``).
    normals, offsets
        S = {v : n_jᵀv ≤ c_j} (``kind == "polytope"``), c_j rigorous upper bounds of
        sup_t n_jᵀx2*(t).
    vertices
        The polytope's exact vertices (empty for a disc).
    """

    kind: str
    radius: Fraction = Fraction(0)
    yaw: Fraction = Fraction(0)
    normals: tuple[Point, ...] = ()
    offsets: tuple[Fraction, ...] = ()
    vertices: tuple[Point, ...] = ()

    def pieces(
        self, factors: Sequence[Fraction], b: Fraction
    ) -> tuple[list[Point], list[tuple[Point, Fraction]]]:
        """Points and discs whose hull holds k·x2*(t) + e23·ê3 (:mod:`omnicert.proofs.common`).

        k ranges over the factors' range and |e23| ≤ b [rad/s].
        """
        points: set[Point] = set()
        discs: set[tuple[Point, Fraction]] = set()
        shifts = (-b, b) if b > 0 else (Fraction(0),)
        for k in factors:
            if self.kind == "disc":
                for e in shifts:
                    centre = (Fraction(0), Fraction(0), k * self.yaw + e)
                    if k * self.radius == 0:
                        points.add(centre)
                    else:
                        discs.add((centre, k * self.radius))
                continue
            base = (
                [(Fraction(0),) * 3]
                if k == 0
                else [(k * v[0], k * v[1], k * v[2]) for v in self.vertices]
            )
            for v in base:
                for e in shifts:
                    points.add((v[0], v[1], v[2] + e))
        return sorted(points), sorted(discs)

    def describe(self) -> str:
        """One phrase for reasons and reports."""
        if self.kind == "disc":
            return (
                f"disc of planar speed ≤ {float(self.radius):.6g} m/s at yaw rate "
                f"{float(self.yaw):.6g} rad/s"
            )
        return f"polytope with {len(self.vertices)} vertices"


def _cross(a: Point, b: Point) -> Point:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: Point, b: Point) -> Fraction:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def recession_direction(normals: Sequence[Point]) -> Point | None:
    """A direction d ≠ 0 with n_jᵀd ≤ 0 for every j, or None when there is none (exact).

    None means the recession cone of {v : n_jᵀv ≤ c_j} is {0}: a non-empty such polyhedron is
    then bounded, whatever the offsets (module docstring, item 1).
    """
    zero: Point = (Fraction(0), Fraction(0), Fraction(0))
    N: list[Point] = [(Fraction(n[0]), Fraction(n[1]), Fraction(n[2])) for n in normals]
    # Rank < 3: a whole line d ⊥ every normal lies in the cone (the cross product of two
    # normals spanning the rank-2 space, or any vector orthogonal to the one normal direction).
    independent = any(_dot(_cross(a, b), c) != 0 for a, b, c in itertools.combinations(N, 3))
    if not independent:
        nonzero = [d for a, b in itertools.combinations(N, 2) if (d := _cross(a, b)) != zero]
        if nonzero:
            return nonzero[0]
        first = next((n for n in N if n != zero), None)
        if first is None:
            return (Fraction(1), Fraction(0), Fraction(0))
        helper: Point = (
            (Fraction(1), Fraction(0), Fraction(0))
            if first[1] != 0 or first[2] != 0
            else (Fraction(0), Fraction(1), Fraction(0))
        )
        return _cross(first, helper)
    for a, b in itertools.combinations(N, 2):
        ray = _cross(a, b)
        if ray == zero:
            continue
        for d in (ray, (-ray[0], -ray[1], -ray[2])):
            if all(_dot(n, d) <= 0 for n in N):
                return d
    return None


def _fmt(p: Sequence[Fraction]) -> str:
    return "(" + ", ".join(f"{float(x):.6g}" for x in p) + ")"


def verify_velocity_set(
    spec: Spec, S: VelocitySet, declared_vertices: Sequence[Point] | None = None
) -> str | None:
    """Prove that S is a bounded set holding every reference velocity; None, or why not.

    Parameters
    ----------
    spec
        The spec whose reference S must hold.
    S
        The set, as the certificate describes it; for a polytope, ``S.vertices`` must be the
        vertices enumerated from its H-description (:func:`polytope_vertices`).
    declared_vertices
        The vertices a certificate file lists, compared with the enumerated ones (None: none
        listed).

    Returns
    -------
    str or None
        The first failing fact, naming the element (``velocity_set``, ``velocity_set.vertices``,
        ``velocity_set.radius``), or None when all are proved.
    """
    ref = spec.trajectory
    if S.kind == "disc":
        if S.radius < 0:
            return "velocity_set.radius: the disc's radius is negative"
        circle = ref.planar_velocity_circle()
        if circle is None or ref.constant_velocity() is not None:
            return (
                "velocity_set: the set is a disc but the reference's planar velocity does not "
                "run on a circle at a constant yaw rate"
            )
        rho, yaw = circle
        if rho > S.radius:
            return (
                f"velocity_set.radius: the reference's planar speed {float(rho):g} m/s exceeds "
                f"the disc radius {float(S.radius):g} m/s"
            )
        if yaw != S.yaw:
            return (
                f"velocity_set.yaw: the reference's yaw rate {float(yaw):g} rad/s differs from "
                f"the disc's {float(S.yaw):g} rad/s"
            )
        return None
    if S.kind != "polytope":
        return f"velocity_set.kind: {S.kind!r} is neither disc nor polytope"
    if len(S.normals) > MAX_NORMALS:
        return f"velocity_set.normals: {len(S.normals)} planes (at most {MAX_NORMALS})"
    ray = recession_direction(S.normals)
    if ray is not None:
        return (
            f"velocity_set: the polytope is unbounded (it holds every v + t·d, t ≥ 0, for "
            f"d = {_fmt(ray)}), so its vertices do not span it and the vertex conditions "
            "prove nothing between them"
        )
    rebuilt = tuple(polytope_vertices(S.normals, S.offsets))
    if tuple(S.vertices) != rebuilt:
        return "velocity_set.vertices: not the vertices of the H-description"
    if declared_vertices is not None and sorted(declared_vertices) != list(rebuilt):
        return (
            f"velocity_set.vertices: the file lists {len(declared_vertices)} vertices, not the "
            f"{len(rebuilt)} vertices of the H-description"
        )
    if not rebuilt:
        return "velocity_set: the polytope is empty"
    for n, c in zip(S.normals, S.offsets, strict=True):
        bound = ref.support_upper(n)
        if bound > c:
            return (
                f"velocity_set.offsets: the reference leaves the polytope: sup nᵀx2* ≤ "
                f"{float(bound):.9g} is not below the offset {float(c):.9g} for n = {_fmt(n)}"
            )
    return None


# -------------------------------------------------------------------------------------------
# Building S for a reference (the LMI searches and the robust analysis)
# -------------------------------------------------------------------------------------------


def polytope_directions(reference: Reference) -> list[Point]:
    """The rational directions n_j of a polytope S for a reference."""
    if reference.constant_velocity() is not None:
        return [
            tuple(Fraction(s * (i == k)) for k in range(3))  # type: ignore[misc]
            for i in range(3)
            for s in (1, -1)
        ]
    # The axes and the planar diagonals: an octagonal prism (16 vertices).  The yaw-rate range
    # is what binds (the planar velocity only enters the coupling column of A); on the Table 1
    # lemniscate the 26 directions of the cube, with 48 vertices, certify the same rate at three
    # times the cost.
    return [
        (Fraction(i), Fraction(j), Fraction(k))
        for i, j, k in itertools.product((-1, 0, 1), repeat=3)
        if (i, j, k) != (0, 0, 0) and (k == 0 or (i, j) == (0, 0))
    ]


def velocity_set(reference: Reference) -> VelocitySet:
    """Build S for a reference.

    A disc when the planar velocity runs on a circle at constant yaw rate, else an H-polytope
    with rigorous offsets and exact vertices.
    """
    circle = reference.planar_velocity_circle()
    if circle is not None and reference.constant_velocity() is None:
        return VelocitySet("disc", radius=circle[0], yaw=circle[1])
    normals = polytope_directions(reference)
    offsets = [reference.support_upper(n) for n in normals]
    vertices = polytope_vertices(normals, offsets)
    return VelocitySet(
        "polytope", normals=tuple(normals), offsets=tuple(offsets), vertices=tuple(vertices)
    )
