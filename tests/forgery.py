"""A certificate forger (tests only): internally consistent files whose claims are false.

Each builder returns a certificate document and the spec it is to be verified against.  The
forged files are *consistent*: every number the file derives from another (vertices from the
H-description, pieces from the vertices, P and the multipliers from the pieces, the level from
P and b, the hash from the spec file) is derived again after the forgery, and P is solved
afresh by the project's own SDP solver on the forged pieces, so that every exact check that
does not look at the forged element itself passes.  What makes each file false is stated with
its builder.  ``tests/test_verify_forgery.py`` checks that ``verify`` rejects each one and names
the element.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
from collections.abc import Callable
from dataclasses import dataclass, replace
from fractions import Fraction
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from omnicert.certificate import certificate_document, read_certificate
from omnicert.core.error_dynamics import error_matrix
from omnicert.core.spec import Spec
from omnicert.input.load import load_spec, spec_from_document
from omnicert.numeric import sdp as _sdp
from omnicert.numeric.exact import dyadic_floor, polytope_vertices, round_dyadic, round_symmetric
from omnicert.proofs.common import CommonCertificate, verify_common
from omnicert.proofs.torque_bound import certified_torque_bound
from omnicert.proofs.velocity_set import VelocitySet

ROOT = Path(__file__).resolve().parents[1]
CERTS = ROOT / "certificates"

F = Fraction

#: Full symmetric gains on a constant-heading circle of radius 0.5 m at 3 rad/s whose
#: linearisation is unstable: a Floquet multiplier ≈ 1.29 (found by a random search over
#: coupled gains; the test checks it with the Floquet code).  No initial state, no limit.
UNSTABLE_YAML = """\
name: unstable-circle
robot:
  mass: 9.58
  yaw_inertia: 0.17
  wheel_inertia: 0.52
  wheel_radius: 0.03812
  wheel_distance: 0.1877
gains:
  K1: [[221.423, 0, -95.988], [0, 38.451, -25.044], [-95.988, -25.044, 89.029]]
  K2: [[170.959, 0, 39.39], [0, 180.459, -32.751], [39.39, -32.751, 30.555]]
  R:  [[87.691, 0, 56.28], [0, 68.1, 9.196], [56.28, 9.196, 43.79]]
trajectory:
  type: circle
  radius: 0.5
  angular_rate: 3
  heading: 0
"""


def q(x: Fraction) -> str:
    """A rational as certificate text."""
    return f"{x.numerator}/{x.denominator}" if x.denominator != 1 else str(x.numerator)


def write_spec(folder: Path, text: str, name: str = "gains.yaml") -> tuple[Spec, Path]:
    """Write a gains.yaml and load it (so that it has a real file hash)."""
    path = folder / name
    path.write_text(text)
    return load_spec(path), path


def paper_text(extra: str = "") -> str:
    """certificates/paper-table1/gains.yaml, with lines appended."""
    return (CERTS / "paper-table1" / "gains.yaml").read_text() + extra


@lru_cache(maxsize=8)
def _honest_cached(name: str) -> str:
    return json.dumps(read_certificate(CERTS / name / "certificate.json"))


def honest(name: str) -> tuple[dict[str, Any], Spec]:
    """A committed certificate (a fresh copy) and its gains.yaml's spec."""
    return json.loads(_honest_cached(name)), load_spec(CERTS / name / "gains.yaml")


def rehash(doc: dict[str, Any], spec: Spec) -> None:
    """Make the document's spec and input hash those of ``spec`` (a consistent forgery)."""
    doc["spec"] = json.loads(spec.document)
    doc["input"] = {"path": spec.source.path, "sha256": spec.source.sha256}


def polytope(normals: list[tuple[int, int, int]], offsets: list[Fraction]) -> VelocitySet:
    """An H-polytope with its vertices enumerated exactly (whatever its boundedness)."""
    N = [tuple(F(x) for x in n) for n in normals]
    vertices = polytope_vertices(N, offsets)  # type: ignore[arg-type]
    return VelocitySet(
        "polytope",
        normals=tuple(N),  # type: ignore[arg-type]
        offsets=tuple(offsets),
        vertices=tuple(vertices),
    )


def prove_on(
    spec: Spec,
    S: VelocitySet,
    alpha: float,
    *,
    factors: tuple[Fraction, ...] = (Fraction(1),),
    b: Fraction = Fraction(0),
    region: bool = False,
    torque: bool = False,
) -> CommonCertificate:
    """Solve the common-P LMI on the pieces of S (whatever S is) and prove P on those pieces.

    This is what a forger does: the solver and the exact LDLᵀ of the pieces are the project's
    own; only the claim that the pieces stand for the reference is false.  With ``region`` the
    region Ω = {eᵀPe ≤ c} holds the initial errors and lies in |e23| ≤ b.
    """
    points, discs = S.pieces(factors, b)
    robot, gains = spec.robot, spec.gains

    def mats(ss: list[Any]) -> np.ndarray:
        if not ss:
            return np.zeros((0, 6, 6))
        out: np.ndarray = error_matrix(robot, gains, np.array([[float(x) for x in p] for p in ss]))
        return out

    g = float(robot.a / robot.d1)
    B = np.zeros((6, 2))
    B[4, 0], B[3, 1] = g, -g
    pieces = _sdp.Pieces(
        points=mats(points),
        discs=mats([c for c, _ in discs]),
        radii2=np.array([float(r) ** 2 for _, r in discs]),
        coupling=B,
    )
    if region:
        errors = [spec.initial_error(float(k)) for k in factors]
        out = _sdp.solve_region(pieces, alpha, float(b), errors)  # type: ignore[arg-type]
        assert out.ok and out.value is not None and out.value < 1 - 1e-6, out.message
    else:
        out = _sdp.solve_rate(pieces, alpha)
        assert out.ok, out.message
    assert out.P is not None and out.multipliers is not None
    P = round_symmetric(out.P)
    mult = tuple(round_dyadic(float(x)) for x in out.multipliers)
    a = dyadic_floor(alpha)
    level = None
    if region:
        level = min(b * b / Fraction(int(P.inv()[5, 5].p), int(P.inv()[5, 5].q)), F(1))
    check = verify_common(spec, P, mult, a, S, factors, b, level)
    assert check.ok, check.reason  # consistent: every piece's condition holds exactly
    assert check.min_pivot is not None
    inside = True if region and spec.initial_state is not None else None
    bound = None
    if torque:
        bound = certified_torque_bound(spec, P, level or F(0), max(factors))
    return CommonCertificate(P, mult, a, b, level, factors, S, check.min_pivot, inside, bound)


def document(spec: Spec, cert: CommonCertificate) -> dict[str, Any]:
    """The certificate file of a (forged) certificate, as ``check --certificate`` writes it."""
    return certificate_document(spec, cert, {"omnicert": "forged"})


def _paper_b(spec: Spec) -> Fraction:
    e0 = spec.initial_error()
    assert e0 is not None
    return (F(5, 4) * F(abs(float(e0[5]))) + F(1, 100)).limit_denominator(1 << 30)


# -------------------------------------------------------------------------------------------
# The three forgeries
# -------------------------------------------------------------------------------------------

#: The cone of the unstable case: apex (0, 0, −3/4), opening towards +yaw, with the planes
#: ±x − 2·yaw ≤ 3/2 and ±y − 2·yaw ≤ 3/2.  It holds every reference velocity (the planar circle
#: of radius 1.5 m/s at yaw rate 0: sup ±x = 1.5) but is unbounded along +yaw.
CONE_NORMALS = [(1, 0, -2), (-1, 0, -2), (0, 1, -2), (0, -1, -2)]
CONE_OFFSETS = [F(3, 2)] * 4


def unbounded_cone(folder: Path) -> tuple[dict[str, Any], Spec, Path]:
    """The unstable case with S a cone: P proved at its one finite vertex claims 0.05 1/s."""
    spec, path = write_spec(folder, UNSTABLE_YAML)
    S = polytope(CONE_NORMALS, CONE_OFFSETS)
    assert len(S.vertices) == 1
    cert = prove_on(spec, S, 0.05)
    return document(spec, cert), spec, path


#: The paper's box left open along the yaw rate: |x|, |y| ≤ ρ = 0.25 m/s and yaw ≥ 0 only.  It
#: holds the reference (yaw rate 0.5) and has its four vertices at yaw rate 0, where the frozen
#: dynamics are faster than along the true reference.
OPEN_BOX_NORMALS = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, -1)]
OPEN_BOX_OFFSETS = [F(1, 4)] * 4 + [F(0)]


def open_yaw_box() -> tuple[dict[str, Any], Spec]:
    """certificates/paper-table1 with S open along the yaw rate, claiming 0.3 1/s (truth 0.207)."""
    spec = load_spec(CERTS / "paper-table1" / "gains.yaml")
    S = polytope(OPEN_BOX_NORMALS, OPEN_BOX_OFFSETS)
    assert len(S.vertices) == 4
    cert = prove_on(spec, S, 0.3)
    return document(spec, cert), spec


#: A wheel-torque limit the paper's robot exceeds from its initial state (the certified bound
#: over Ω of the honest certificate is 54.6 N m; the torque at t = 0 alone is above 1 N m).
TIGHT_LIMIT = "limits:\n  wheel_torque: 1\n"


def dropped_torque_bound(folder: Path) -> tuple[dict[str, Any], Spec]:
    """An honest certificate for the paper's gains against a spec with a limit, bound null."""
    doc, _ = honest("paper-table1")
    spec, _ = write_spec(folder, paper_text(TIGHT_LIMIT))
    rehash(doc, spec)
    doc["claim"]["torque_bound"] = None
    return doc, spec


def periodic_against_limit(
    folder: Path, name: str = "coupled-circle"
) -> tuple[dict[str, Any], Spec]:
    """A committed periodic certificate, its torque bound dropped, against a 0.001 N m limit."""
    doc, _ = honest(name)
    doc["claim"]["torque_bound"] = None
    text = (CERTS / name / "gains.yaml").read_text() + "limits:\n  wheel_torque: 0.001\n"
    spec, _ = write_spec(folder, text, "limited.yaml")
    rehash(doc, spec)
    return doc, spec


# -------------------------------------------------------------------------------------------
# One forgery per structural element
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Forgery:
    """A forged certificate: the element forged, what is false, and the builder."""

    element: str
    what: str
    build: Callable[[Path], tuple[dict[str, Any], Spec]]
    #: Text the rejection must contain (the element's name in the file).
    names: str


def _paper_polytope() -> tuple[VelocitySet, Spec]:
    """An honest octagonal-prism S for the paper's circle (10 planes; flat: the yaw rate is 0.5)."""
    spec = load_spec(CERTS / "paper-table1" / "gains.yaml")
    ref = spec.trajectory
    normals = [
        (i, j, k)
        for i in (-1, 0, 1)
        for j in (-1, 0, 1)
        for k in (-1, 0, 1)
        if (i, j, k) != (0, 0, 0) and (k == 0 or (i, j) == (0, 0))
    ]
    offsets = [ref.support_upper(tuple(F(x) for x in n)) for n in normals]
    return polytope(normals, offsets), spec


def _vertices(folder: Path) -> tuple[dict[str, Any], Spec]:
    # An honest H-description (a flat octagon at the yaw rate 0.5: 8 vertices); the listed
    # vertices, and so the pieces and P, keep only those with x ≥ 0: conv(listed) is not S.
    S, spec = _paper_polytope()
    assert len(S.vertices) == 8
    kept = tuple(v for v in S.vertices if v[0] >= 0)
    fake = VelocitySet("polytope", normals=S.normals, offsets=S.offsets, vertices=kept)
    cert = prove_on(spec, fake, 0.05, b=_paper_b(spec), region=True)
    return document(spec, cert), spec


def _set_shrunk(folder: Path) -> tuple[dict[str, Any], Spec]:
    # A bounded prism whose yaw-rate planes sit at 0.4 instead of 0.5: the reference leaves it.
    S, spec = _paper_polytope()
    offsets = [F(2, 5) if n[2] != 0 else c for n, c in zip(S.normals, S.offsets, strict=True)]
    small = polytope([tuple(int(x) for x in n) for n in S.normals], offsets)  # type: ignore[misc]
    cert = prove_on(spec, small, 0.05, b=_paper_b(spec), region=True)
    return document(spec, cert), spec


def _disc(folder: Path) -> tuple[dict[str, Any], Spec]:
    # The disc of planar speeds shrunk to 90 % of the reference's 0.25 m/s, P solved on it.
    spec = load_spec(CERTS / "paper-table1" / "gains.yaml")
    S = VelocitySet("disc", radius=F(9, 40), yaw=F(1, 2))
    cert = prove_on(spec, S, 0.1, b=_paper_b(spec), region=True, torque=True)
    return document(spec, cert), spec


def _disc_pieces(folder: Path) -> tuple[dict[str, Any], Spec]:
    # The listed disc pieces shrunk (the file's own derived data disagree with S).
    doc, spec = honest("paper-table1")
    for d in doc["pieces"]["discs"]:
        d["radius"] = q(Fraction(d["radius"]) * F(9, 10))
    return doc, spec


def _multipliers(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("paper-table1")
    doc["multipliers"] = [q(Fraction(x) * F(1, 10**6)) for x in doc["multipliers"]]
    return doc, spec


def _multiplier_zero(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("paper-table1")
    doc["multipliers"] = ["0" for _ in doc["multipliers"]]
    return doc, spec


def _phase_grid(folder: Path) -> tuple[dict[str, Any], Spec]:
    # The last interval dropped (with its P, Y, chord point and remainder): the grid covers
    # [0, θ_{N−1}] only, not the whole period.
    doc, spec = honest("coupled-circle")
    grid = doc["grid"]
    grid["phases"] = grid["phases"][:-1]
    for key in ("chord_points", "remainders"):
        grid[key] = grid[key][:-1]
    doc["P"], doc["Y"] = doc["P"][:-1], doc["Y"][:-1]
    return doc, spec


def _phase_grid_moved(folder: Path) -> tuple[dict[str, Any], Spec]:
    # Every inner phase moved by 1 % of its interval while the chord data stay: the grid no
    # longer matches the data it carries.
    doc, spec = honest("coupled-circle")
    ph = [Fraction(x) for x in doc["grid"]["phases"]]
    moved = [ph[0]] + [a + (b - a) / 100 for a, b in itertools.pairwise(ph[1:])] + [ph[-1]]
    doc["grid"]["phases"] = [q(x) for x in moved]
    return doc, spec


def _chord_remainders(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("coupled-circle")
    doc["grid"]["remainders"] = [[q(Fraction(x) / 2) for x in r] for r in doc["grid"]["remainders"]]
    return doc, spec


def _chord_points(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("coupled-circle")
    doc["grid"]["chord_points"] = [
        [q(Fraction(x) + F(1, 1000)) for x in p] for p in doc["grid"]["chord_points"]
    ]
    return doc, spec


def _region_level(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("paper-table1")
    doc["claim"]["region_level"] = q(Fraction(doc["claim"]["region_level"]) * 2)
    return doc, spec


def _region_level_periodic(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("coupled-circle")
    doc["claim"]["region_level"] = q(Fraction(doc["claim"]["region_level"]) * 2)
    return doc, spec


def _e23(folder: Path) -> tuple[dict[str, Any], Spec]:
    # b halved and the level kept.  The pieces are rebuilt for the smaller interval, with the
    # discs' multipliers interpolated (the S-procedure matrix is affine in the centre and λ),
    # so P still decreases on every piece, exactly; but Ω no longer lies in |e23| ≤ b.
    spec = load_spec(CERTS / "paper-table1" / "gains.yaml")
    S = VelocitySet("disc", radius=F(1, 4), yaw=F(1, 2))
    cert = prove_on(spec, S, 0.1, b=_paper_b(spec), region=True, torque=True)
    lo, hi = cert.multipliers
    half = CommonCertificate(
        cert.P,
        (F(3, 4) * lo + F(1, 4) * hi, F(1, 4) * lo + F(3, 4) * hi),
        cert.alpha,
        cert.e23_bound / 2,
        cert.level,
        cert.factors,
        cert.velocities,
        cert.min_pivot,
        cert.initial_error_inside,
        cert.torque_bound,
    )
    return document(spec, half), spec


def _torque_inputs(folder: Path) -> tuple[dict[str, Any], Spec]:
    # A spec with a limit of 40 N m; the certificate states a bound of 5 N m over Ω, which
    # its inputs (spec, P, level, speed factors) do not give (recomputed: 10.7 N m), and which
    # is false: e0 ∈ Ω, and its feedback torque alone reaches 8.97 N m at some heading.
    doc, _ = honest("paper-table1")
    spec, _ = write_spec(folder, paper_text("limits:\n  wheel_torque: 40\n"))
    rehash(doc, spec)
    doc["claim"]["torque_bound"] = "5"
    return doc, spec


def _torque_dropped(folder: Path) -> tuple[dict[str, Any], Spec]:
    return dropped_torque_bound(folder)


def _hash(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("paper-table1")
    doc["input"]["sha256"] = hashlib.sha256(b"another file").hexdigest()
    return doc, spec


def _spec(folder: Path) -> tuple[dict[str, Any], Spec]:
    # The proof is made for a faster trajectory (0.6 rad/s) and stored with its spec, but the
    # input hash is copied from the real gains.yaml (0.5 rad/s) it is presented with.
    faster, _ = write_spec(
        folder, paper_text().replace("angular_rate: 0.5 ", "angular_rate: 0.6 "), "faster.yaml"
    )
    S = VelocitySet("disc", radius=F(3, 10), yaw=F(3, 5))
    cert = prove_on(faster, S, 0.05, b=_paper_b(faster), region=True, torque=True)
    doc = document(faster, cert)
    real = load_spec(CERTS / "paper-table1" / "gains.yaml")
    doc["input"]["sha256"] = real.source.sha256
    return doc, real


def _speed_factors(folder: Path) -> tuple[dict[str, Any], Spec]:
    # Proved at twice the speed only (a local claim on the paper's case without its initial
    # state): the pieces of 2S do not cover the declared trajectory.
    text = paper_text().split("initial_state:")[0]
    spec, _ = write_spec(folder, text, "no-initial-state.yaml")
    S = VelocitySet("disc", radius=F(1, 4), yaw=F(1, 2))
    cert = prove_on(spec, S, 0.05, factors=(F(2),))
    return document(spec, cert), spec


def _local_against_initial_state(folder: Path) -> tuple[dict[str, Any], Spec]:
    # A local claim (no region) presented for a spec that declares an initial state.
    spec = load_spec(CERTS / "paper-table1" / "gains.yaml")
    S = VelocitySet("disc", radius=F(1, 4), yaw=F(1, 2))
    cert = prove_on(spec, S, 0.1)
    return document(spec, cert), spec


def _rate(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("paper-table1")
    doc["claim"]["decay_rate"] = q(F(21, 100))  # above the true rate 0.20700
    return doc, spec


def _P(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("paper-table1")
    P = np.array([[float(Fraction(x)) for x in row] for row in doc["P"]])
    lam, vec = np.linalg.eigh(P)
    Q = P - (1 + 1e-6) * lam[0] * np.outer(vec[:, 0], vec[:, 0])
    doc["P"] = [[q(Fraction(float(x))) for x in row] for row in 0.5 * (Q + Q.T)]
    return doc, spec


def _statement(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("paper-table1")
    doc["claim"]["statement"] += ", and every wheel torque stays below 1 N m"
    return doc, spec


def _extra_claim(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("paper-table1")
    doc["claim"]["tracking_bound"] = "1/100"
    return doc, spec


def _margin(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("paper-table1")
    doc["margins"]["min_pivot"] = q(Fraction(doc["margins"]["min_pivot"]) * 1000)
    return doc, spec


def _inside(folder: Path) -> tuple[dict[str, Any], Spec]:
    doc, spec = honest("paper-table1")
    doc["claim"]["initial_error_inside"] = False  # proved true: the file must say what is proved
    return doc, spec


# -------------------------------------------------------------------------------------------
# The robust tube (docs/methods/robust.md#tube)
# -------------------------------------------------------------------------------------------


@lru_cache(maxsize=4)
def _robust_section(text: str) -> str:
    """The robust section the analysis writes for the spec of a gains file's text (JSON)."""
    from ruamel.yaml import YAML

    from omnicert.analyses import robust
    from omnicert.certificate.robust import robust_document
    from omnicert.input.load import spec_from_data

    spec = spec_from_data(YAML(typ="safe").load(text))
    result = robust.analyse(spec)
    proofs = result.data
    assert isinstance(proofs, robust.RobustProofs), result.reason
    cert, facts = proofs.certificate, proofs.facts
    assert cert is not None and facts is not None and cert.tube is not None, result.reason
    return json.dumps(robust_document(spec, cert, facts))


def honest_with_tube(folder: Path, extra: str = "") -> tuple[dict[str, Any], Spec]:
    """certificates/paper-payload with the robust section (and its tube) the analysis writes.

    ``extra`` is appended to the gains file (a forger's changed spec); the file is rehashed.
    """
    doc, _ = honest("paper-payload")
    text = (CERTS / "paper-payload" / "gains.yaml").read_text() + extra
    spec, _ = write_spec(folder, text)
    rehash(doc, spec)
    doc["robust"] = json.loads(_robust_section(text))
    return doc, spec


def _wider_box_text() -> str:
    text = (CERTS / "paper-payload" / "gains.yaml").read_text()
    return text.replace("  mass: [9.58, 14.58]", "  mass: [9.58, 19.58]")


def _tube_of_a_narrower_box(folder: Path) -> tuple[dict[str, Any], Spec]:
    # Everything honest for 10 kg of payload (box, vertices, S, ellipsoids, recomputed by the
    # analysis of that spec) but the tube, which is the 5 kg box's, and the claim, its bound.
    narrow, _ = honest_with_tube(folder)
    doc, _ = honest("paper-payload")
    text = _wider_box_text()
    spec, _ = write_spec(folder, text, "wider.yaml")
    rehash(doc, spec)
    doc["robust"] = json.loads(_robust_section(text))
    doc["robust"]["tube"] = narrow["robust"]["tube"]
    doc["robust"]["claim"]["position_error"] = narrow["robust"]["tube"]["position_error"]
    return doc, spec


def _claim_below_the_tube(folder: Path) -> tuple[dict[str, Any], Spec]:
    # The claimed bound 1 % below the tube's own: neither the tube nor the ellipsoids prove it.
    doc, spec = honest_with_tube(folder)
    tube = F(doc["robust"]["tube"]["position_error"])
    doc["robust"]["claim"]["position_error"] = q(tube * F(99, 100))
    return doc, spec


def _tube_force_bound(folder: Path) -> tuple[dict[str, Any], Spec]:
    # The force bounds of the planar tube divided by 10⁴ and the P(t) solved again on them: the
    # decrease conditions hold, the defect they stand for is larger.
    from omnicert.analyses import robust
    from omnicert.analyses.robust.response import build_candidate
    from omnicert.analyses.robust.tube import search_tube, unit_heading
    from omnicert.certificate.robust_tube import tube_json
    from omnicert.proofs.robust_tube import grid_bounds

    doc, spec = honest_with_tube(folder)
    assert spec.plant is not None
    problem = robust.problem_of(spec, spec.plant)
    cand = build_candidate(spec, spec.plant)
    assert not isinstance(cand, str)
    gb = grid_bounds(spec, cand, 16)
    small = replace(gb, force_xy=tuple(x / 10**4 for x in gb.force_xy))
    base = unit_heading(problem)
    assert base is not None
    out = search_tube(problem, cand, small, base, 0.2)
    assert not isinstance(out, str), out
    doc["robust"]["tube"] = tube_json(out.certificate)
    return doc, spec


FORGERIES = [
    Forgery(
        "set",
        "S bounded but lowered below the reference's yaw rate",
        _set_shrunk,
        "velocity_set.offsets",
    ),
    Forgery(
        "vertices",
        "half the prism's vertices listed, P proved on them",
        _vertices,
        "velocity_set.vertices",
    ),
    Forgery(
        "discs",
        "the disc's radius below the reference's planar speed",
        _disc,
        "velocity_set.radius",
    ),
    Forgery("discs", "the listed disc pieces shrunk", _disc_pieces, "pieces.discs"),
    Forgery("multipliers", "λ scaled by 10⁻⁶", _multipliers, "multipliers[0]"),
    Forgery("multipliers", "λ = 0", _multiplier_zero, "multipliers[0]"),
    Forgery("phase grid", "the last interval dropped", _phase_grid, "grid.phases"),
    Forgery("phase grid", "inner phases moved, chord data kept", _phase_grid_moved, "grid."),
    Forgery("chords", "remainders halved", _chord_remainders, "grid.remainders"),
    Forgery("chords", "chord points moved by 1e-3", _chord_points, "grid.chord_points"),
    Forgery("region level", "c doubled (common)", _region_level, "claim.region_level"),
    Forgery("region level", "c doubled (periodic)", _region_level_periodic, "claim.region_level"),
    Forgery("e23 bound", "b halved, pieces rebuilt, level kept", _e23, "claim.e23_bound"),
    Forgery(
        "torque inputs",
        "a bound of 5 N m stated, 10.7 recomputed",
        _torque_inputs,
        "claim.torque_bound",
    ),
    Forgery(
        "torque inputs",
        "torque_bound: null against a declared limit",
        _torque_dropped,
        "limits.wheel_torque",
    ),
    Forgery("hash", "input.sha256 of another file", _hash, "input.sha256"),
    Forgery("spec", "proof for 0.6 rad/s with the 0.5 rad/s file's hash", _spec, "spec:"),
    Forgery("speed factors", "proved at 2× speed only", _speed_factors, "claim.speed_factors"),
    Forgery(
        "initial state",
        "a local claim for a spec with an initial state",
        _local_against_initial_state,
        "initial_state",
    ),
    Forgery(
        "initial state",
        "initial_error_inside: false where it is proved",
        _inside,
        "claim.initial_error_inside",
    ),
    Forgery("rate", "0.21 1/s, above the true 0.207", _rate, "claim.decay_rate"),
    Forgery("P", "P moved past its smallest eigenvalue", _P, "P:"),
    Forgery("statement", "a torque promise added to the statement", _statement, "claim.statement"),
    Forgery("unknown field", "claim.tracking_bound added", _extra_claim, "claim.tracking_bound"),
    Forgery("margin", "min_pivot ×1000", _margin, "margins.min_pivot"),
    Forgery(
        "robust tube",
        "the 5 kg box's tube under a 10 kg box's proofs",
        _tube_of_a_narrower_box,
        "robust.tube.force_bound",
    ),
    Forgery(
        "robust tube",
        "the claim 1 % below the tube's bound",
        _claim_below_the_tube,
        "robust.claim.position_error",
    ),
    Forgery(
        "robust tube",
        "force bounds ÷10⁴, P(t) solved on them",
        _tube_force_bound,
        "robust.tube.force_bound",
    ),
]


def copy_doc(doc: dict[str, Any]) -> dict[str, Any]:
    """A deep copy (for edits)."""
    return copy.deepcopy(doc)


__all__ = [
    "FORGERIES",
    "Forgery",
    "dropped_torque_bound",
    "honest",
    "honest_with_tube",
    "open_yaw_box",
    "periodic_against_limit",
    "spec_from_document",
    "unbounded_cone",
]
