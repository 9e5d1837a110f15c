"""`omnicert verify` re-proves the robust proofs of a certificate file, and rejects every tamper.

Two committed certificates carry a ``robust`` section (``plant:``): certificates/paper-payload
(the paper's circle with up to 5 kg of payload: two invariant-ellipsoid stages) and
certificates/lemniscate-inertia (the Table 1 lemniscate, wheel inertia ±15 %: the heading
cascade).  Each test below changes one element of a proof — the box, its vertices, S, the
robust P, rate and multipliers, the disturbance bound, the region and the initial error in it,
the steady-state ellipsoid and its level, the heading set, the claimed bounds, the torque bound
— and checks that verify rejects it, naming the element.  The honest files stay valid.  Tampers
that leave the nominal part of the file untouched are checked on the section with
:func:`omnicert.certificate.robust.verify_robust_section`, the function ``verify`` calls for it
(``omnicert.certificate.verify._verify_robust``); the others go through the CLI.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from pathlib import Path
from typing import Any

import pytest

from omnicert.certificate import read_certificate, verify_document
from omnicert.certificate.robust import verify_robust_section
from omnicert.cli import main
from omnicert.core.spec import Spec
from omnicert.input.load import load_spec, spec_from_document
from omnicert.proofs.robust import RobustRejected

ROOT = Path(__file__).resolve().parents[1]
CERTS = ROOT / "certificates"
PAYLOAD = "paper-payload"
LEMNISCATE = "lemniscate-inertia"

F = Fraction


@lru_cache(maxsize=4)
def _cached(name: str) -> str:
    return json.dumps(read_certificate(CERTS / name / "certificate.json"))


def honest(name: str) -> tuple[dict[str, Any], Spec]:
    """A committed certificate (a fresh copy) and its gains.yaml's spec."""
    return json.loads(_cached(name)), load_spec(CERTS / name / "gains.yaml")


def q(x: Fraction) -> str:
    return f"{x.numerator}/{x.denominator}" if x.denominator != 1 else str(x.numerator)


def scaled(text: str, factor: Fraction) -> str:
    return q(Fraction(text) * factor)


def respec(doc: dict[str, Any], edit: Callable[[dict[str, Any]], None]) -> Spec:
    """The certificate's stored spec with an edit (a forger who also changes the spec)."""
    data = copy.deepcopy(doc["spec"])
    edit(data)
    return spec_from_document(data)


def reject(doc: dict[str, Any], spec: Spec) -> str:
    """verify_robust_section's reason (the test fails if it accepts)."""
    with pytest.raises(RobustRejected) as err:
        verify_robust_section(spec, doc)
    return str(err.value)


# -------------------------------------------------------------------------------------------
# The honest files
# -------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", [PAYLOAD, LEMNISCATE])
def test_the_honest_robust_certificates_verify_covering_every_proof(name: str) -> None:
    doc, spec = honest(name)
    result = verify_document(doc, spec_from_document, spec)
    assert result.valid, result.reason
    robust = [c for c in result.checks if c.startswith("robust")]
    joined = " | ".join(robust)
    # Every proof of the section is named among the checks.
    for words in (
        "effective-parameter vertices re-derived",
        "common P decreases",
        "‖d_xy‖ ≤",
        "steady state ‖(e11, e12)‖ ≤",
        "meet every requirement",
    ):
        assert words in joined, (words, joined)
    if name == PAYLOAD:
        assert "the initial error lies in Ω1" in joined
        assert "Ω2 = {ẽᵀPẽ ≤" in joined
    else:
        assert "the heading channel enters" in joined


def test_the_cli_says_valid_and_lists_the_robust_checks(tmp_path: Path, capsys: Any) -> None:
    code = main(
        [
            "verify",
            str(CERTS / PAYLOAD / "certificate.json"),
            "--spec",
            str(CERTS / PAYLOAD / "gains.yaml"),
        ]
    )
    out = capsys.readouterr().out
    assert code == 0, out
    assert "ok: robust: a common P decreases" in out
    assert "VALID" in out


# -------------------------------------------------------------------------------------------
# One tamper per element: the two-stage file (paper, payload)
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Tamper:
    element: str
    edit: Callable[[dict[str, Any]], None]
    names: str


def _set(path: str, value: Any) -> Callable[[dict[str, Any]], None]:
    def edit(doc: dict[str, Any]) -> None:
        node: Any = doc
        keys = path.split(".")
        for k in keys[:-1]:
            node = node[int(k)] if isinstance(node, list) else node[k]
        last = keys[-1]
        if isinstance(node, list):
            node[int(last)] = value(node[int(last)]) if callable(value) else value
        else:
            node[last] = value(node[last]) if callable(value) else value

    return edit


def _drop_vertex(doc: dict[str, Any]) -> None:
    doc["robust"]["vertices"].pop()


def _faster_rate(doc: dict[str, Any]) -> None:
    r = doc["robust"]
    r["robust_stability"]["decay_rate"] = scaled(r["robust_stability"]["decay_rate"], F(2))
    r["claim"]["decay_rate"] = r["robust_stability"]["decay_rate"]


def _perturb(key: str, i: int, j: int) -> Callable[[dict[str, Any]], None]:
    def edit(doc: dict[str, Any]) -> None:
        P = doc["robust"][key]["P"]
        P[i][j] = P[j][i] = scaled(P[i][j], F(3, 2)) if P[i][j] != "0" else "1/10"

    return edit


def _drop_disc(doc: dict[str, Any]) -> None:
    doc["robust"]["robust_stability"]["disc_multipliers"].pop()


def _negate_disc(doc: dict[str, Any]) -> None:
    lam = doc["robust"]["robust_stability"]["disc_multipliers"]
    lam[0] = "-" + lam[0]


def _halve_list(key: str, field: str) -> Callable[[dict[str, Any]], None]:
    def edit(doc: dict[str, Any]) -> None:
        doc["robust"][key][field] = [scaled(x, F(1, 2)) for x in doc["robust"][key][field]]

    return edit


def _unknown_field(doc: dict[str, Any]) -> None:
    doc["robust"]["steady"]["trust_me"] = "1"


PAYLOAD_TAMPERS = [
    Tamper("box", _set("robust.box.0.hi", "20"), "robust.box: not the spec's plant: box"),
    Tamper("vertices", _drop_vertex, "robust.vertices: not the vertices"),
    Tamper(
        "velocity set",
        _set("robust.velocity_set.radius", lambda x: scaled(x, F(1, 2))),
        "velocity_set",
    ),
    Tamper("robust rate", _faster_rate, "robust.robust_stability: a vertex decrease"),
    Tamper("robust P", _perturb("robust_stability", 0, 3), "robust.robust_stability"),
    Tamper("disc multipliers (count)", _drop_disc, "robust.robust_stability: 1 disc multipliers"),
    Tamper("disc multipliers (sign)", _negate_disc, "a multiplier is not positive"),
    Tamper(
        "disturbance bound",
        _set("robust.disturbance_bound.xy", lambda x: scaled(x, F(1, 2))),
        "robust.disturbance_bound: ",
    ),
    Tamper("region P", _perturb("region", 0, 0), "robust.region"),
    Tamper(
        "region multipliers",
        _halve_list("region", "disturbance_multipliers"),
        "robust.region: a vertex decrease condition fails",
    ),
    Tamper(
        "region e23 bound",
        _set("robust.region.e23_bound", lambda x: scaled(x, F(1, 4))),
        "robust.region: Ω1 does not lie in its e23 interval",
    ),
    Tamper(
        "steady level",
        _set("robust.steady.level", lambda x: scaled(x, F(1, 4))),
        "robust.steady.level: Ω2 does not hold the end of stage 1",
    ),
    Tamper(
        "steady e23 bound",
        _set("robust.steady.e23_bound", lambda x: scaled(x, F(1, 2))),
        "robust.steady: Ω2 does not lie in its e23 interval",
    ),
    Tamper(
        "steady multipliers",
        _halve_list("steady", "disturbance_multipliers"),
        "robust.steady: a vertex decrease condition fails",
    ),
    Tamper(
        "steady scale",
        _set("robust.steady.scale", lambda x: scaled(x, F(1, 2))),
        "robust.steady: a vertex decrease condition fails",
    ),
    Tamper(
        "position bound",
        _set("robust.claim.position_error", lambda x: scaled(x, F(1, 2))),
        "robust.claim.position_error",
    ),
    Tamper(
        "heading bound",
        _set("robust.claim.heading_error", lambda x: scaled(x, F(1, 2))),
        "robust.claim.heading_error: not proved",
    ),
    Tamper(
        "torque bound",
        _set("robust.claim.torque_bound", "1/1000"),
        "robust.claim.torque_bound: 0.001 N m is not proved",
    ),
    Tamper(
        "e0 in the region (claim)",
        _set("robust.claim.initial_error_inside", None),
        "robust.claim.initial_error_inside",
    ),
    Tamper(
        "statement",
        _set("robust.statement", "every robot is fine"),
        "robust.statement: not the statement",
    ),
    Tamper("unknown field", _unknown_field, "robust.steady.trust_me: not a field"),
    Tamper(
        "pivot margin",
        _set("robust.margins.min_pivot", "1"),
        "robust.margins.min_pivot: above the smallest pivot proved",
    ),
]


@pytest.mark.parametrize("tamper", PAYLOAD_TAMPERS, ids=lambda t: t.element)
def test_each_tamper_of_the_two_stage_file_is_rejected(tamper: Tamper) -> None:
    doc, spec = honest(PAYLOAD)
    tamper.edit(doc)
    assert tamper.names in reject(doc, spec)


def test_the_initial_error_outside_the_region_is_rejected() -> None:
    """A spec whose initial state lies outside Ω1: spinning at 5 rad/s, |e23| = 4.5 rad/s is
    past the region's e23 bound (0.64 rad/s)."""
    doc, _ = honest(PAYLOAD)

    def far(data: dict[str, Any]) -> None:
        data["initial_state"]["velocity"] = ["0", "0", "5"]

    assert "the initial error is not proved to lie in Ω1" in reject(doc, respec(doc, far))


def test_a_wider_box_with_its_own_vertices_is_rejected() -> None:
    """A consistent forgery: the spec's box widened (10 kg of payload) and the section's box and
    vertices rewritten to match; the rest of the proof is for the 5 kg box."""
    doc, _ = honest(PAYLOAD)

    def wider(data: dict[str, Any]) -> None:
        data["plant"]["mass"] = ["9.58", "19.58"]

    spec = respec(doc, wider)
    assert spec.plant is not None
    doc["robust"]["box"][0]["hi"] = "979/50"
    doc["robust"]["vertices"] = [
        [q(t.d1), q(t.a), q(t.d3)]
        for t in sorted(spec.plant.effective_vertices(), key=lambda t: (t.d1, t.a, t.d3))
    ]
    reason = reject(doc, spec)
    assert "robust.robust_stability" in reason or "robust.disturbance_bound" in reason


def test_a_requirement_the_bound_does_not_meet_is_rejected() -> None:
    doc, _ = honest(PAYLOAD)

    def tight(data: dict[str, Any]) -> None:
        data["requirements"]["max_tracking_error"] = "0.001"

    reason = reject(doc, respec(doc, tight))
    assert "exceeds requirements.max_tracking_error = 1 mm" in reason


def test_a_certificate_without_its_robust_section_is_rejected(tmp_path: Path, capsys: Any) -> None:
    doc, _ = honest(PAYLOAD)
    del doc["robust"]
    cert = tmp_path / "forged.json"
    cert.write_text(json.dumps(doc))
    code = main(["verify", str(cert), "--spec", str(CERTS / PAYLOAD / "gains.yaml")])
    out = capsys.readouterr().out
    assert code == 1
    assert "INVALID: robust: the spec declares plant:; the certificate proves nothing" in out


def test_a_robust_section_on_a_spec_without_plant_is_rejected() -> None:
    doc, _ = honest(PAYLOAD)

    def nominal(data: dict[str, Any]) -> None:
        del data["plant"]

    assert "the spec has no plant: section" in reject(doc, respec(doc, nominal))


def test_a_tamper_through_the_cli_names_the_element(tmp_path: Path, capsys: Any) -> None:
    doc, _ = honest(PAYLOAD)
    _set("robust.claim.position_error", lambda x: scaled(x, F(1, 2)))(doc)
    cert = tmp_path / "forged.json"
    cert.write_text(json.dumps(doc))
    code = main(["verify", str(cert), "--spec", str(CERTS / PAYLOAD / "gains.yaml")])
    out = capsys.readouterr().out
    assert code == 1
    assert "INVALID: robust.claim.position_error" in out


# -------------------------------------------------------------------------------------------
# The cascade file (lemniscate, wheel inertia): the heading set's elements
# -------------------------------------------------------------------------------------------


def _heading_level_at_rho(doc: dict[str, Any]) -> None:
    h = doc["robust"]["heading"]
    h["level"] = q(Fraction(h["multiplier"]) / Fraction(h["alpha"]))


LEMNISCATE_TAMPERS = [
    Tamper("heading P", _perturb("heading", 0, 0), "robust.heading"),
    Tamper(
        "heading multiplier",
        _set("robust.heading.multiplier", lambda x: scaled(x, F(1, 2))),
        "robust.heading: a heading decrease condition fails",
    ),
    Tamper("heading level", _heading_level_at_rho, "robust.heading.level: not above μ/α"),
    Tamper(
        "planar heading multiplier",
        _set("robust.steady.heading_multiplier", "-1"),
        "robust.steady.heading_multiplier: negative",
    ),
    Tamper(
        "planar e23 bound",
        _set("robust.steady.e23_bound", lambda x: scaled(x, F(1, 2))),
        "robust.steady.e23_bound: below the heading set's e23 extent",
    ),
    Tamper(
        "heading bound",
        _set("robust.claim.heading_error", lambda x: scaled(x, F(1, 2))),
        "robust.claim.heading_error: not proved",
    ),
]


@pytest.mark.parametrize("tamper", LEMNISCATE_TAMPERS, ids=lambda t: t.element)
def test_each_tamper_of_the_cascade_file_is_rejected(tamper: Tamper) -> None:
    doc, spec = honest(LEMNISCATE)
    tamper.edit(doc)
    assert tamper.names in reject(doc, spec)


def test_the_cascade_on_coupled_heading_gains_is_rejected() -> None:
    """The cascade needs a decoupled heading channel: couple K2's heading row in the spec."""
    doc, _ = honest(LEMNISCATE)

    def coupled(data: dict[str, Any]) -> None:
        data["gains"]["K2"][0][2] = data["gains"]["K2"][2][0] = "1"

    reason = reject(doc, respec(doc, coupled))
    # The robust P is no longer proved for the changed gains, or the cascade is refused.
    assert "robust.robust_stability" in reason or "heading channel is coupled" in reason


def test_every_proof_element_has_a_tamper() -> None:
    elements = {t.element for t in PAYLOAD_TAMPERS + LEMNISCATE_TAMPERS}
    assert {
        "box",
        "vertices",
        "velocity set",
        "robust rate",
        "robust P",
        "disc multipliers (count)",
        "disturbance bound",
        "region P",
        "region e23 bound",
        "steady level",
        "steady e23 bound",
        "position bound",
        "heading bound",
        "torque bound",
        "e0 in the region (claim)",
        "heading P",
        "heading level",
    } <= elements


# -------------------------------------------------------------------------------------------
# A file with the robust proofs alone (method robust: no nominal LMI certificate was made)
# -------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_check_without_the_lmi_writes_a_robust_file_that_verifies(
    tmp_path: Path, capsys: Any
) -> None:
    """`--analyses robust`: the verdict rests on the robust proofs, and the file holds them."""
    gains = CERTS / PAYLOAD / "gains.yaml"
    cert = tmp_path / "robust.json"
    assert main(["check", str(gains), "--analyses", "robust", "--certificate", str(cert)]) == 0
    doc = read_certificate(cert)
    assert doc["method"] == "robust"
    assert "claim" not in doc and "P" not in doc and "further_proofs" not in doc
    capsys.readouterr()
    assert main(["verify", str(cert), "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["valid"] is True
    assert {c["claim"] for c in out["covered"]} >= {"robust_stability", "ultimate_bound"}
    assert "rate" not in {c["claim"] for c in out["covered"]}  # no nominal claim is made


def _robust_only(doc: dict[str, Any]) -> dict[str, Any]:
    """The committed payload file reduced to the robust method (what check writes without lmi)."""
    keep = {"kind", "schema_version", "omnicert_version", "input", "spec", "error_dynamics"}
    out = {k: v for k, v in doc.items() if k in keep | {"versions", "robust"}}
    out["method"] = "robust"
    return out


def test_a_robust_file_is_rejected_for_a_spec_without_plant() -> None:
    doc, _ = honest(PAYLOAD)
    forged = _robust_only(doc)
    del forged["spec"]["plant"]  # verify then rebuilds the spec from the file (no --spec)
    result = verify_document(forged, spec_from_document)
    assert not result.valid
    assert "needs a spec that declares plant:" in result.reason


def test_a_robust_file_with_nominal_proofs_or_a_tampered_section_is_rejected() -> None:
    doc, spec = honest(PAYLOAD)
    honest_result = verify_document(_robust_only(doc), spec_from_document, spec)
    assert honest_result.valid, honest_result.reason
    # A nominal proof smuggled in (it would not be re-proved under method robust).
    for extra in ("claim", "P", "further_proofs"):
        smuggled = _robust_only(doc)
        smuggled[extra] = doc.get(extra, [])
        result = verify_document(smuggled, spec_from_document, spec)
        assert not result.valid and result.reason.startswith(extra), (extra, result.reason)
    # The robust P changed: the section is re-proved, so the tamper is found.
    tampered = _robust_only(doc)
    P = tampered["robust"]["robust_stability"]["P"]
    P[0][0] = scaled(P[0][0], Fraction(1, 4))
    result = verify_document(tampered, spec_from_document, spec)
    assert not result.valid and "robust.robust_stability" in result.reason, result.reason


# -------------------------------------------------------------------------------------------
# The tube around the forced response (docs/methods/robust.md#tube): the section the analysis
# writes for certificates/paper-payload (two stages and the tube) and lemniscate-inertia (the
# cascade and the tube), one tamper per element
# -------------------------------------------------------------------------------------------


@lru_cache(maxsize=2)
def _tube_section(name: str) -> str:
    from omnicert.analyses import robust
    from omnicert.certificate.robust import robust_document

    spec = load_spec(CERTS / name / "gains.yaml")
    proofs = robust.analyse(spec).data
    assert isinstance(proofs, robust.RobustProofs)
    cert, facts = proofs.certificate, proofs.facts
    assert cert is not None and facts is not None and cert.tube is not None
    return json.dumps({"robust": robust_document(spec, cert, facts)})


def with_tube(name: str) -> tuple[dict[str, Any], Spec]:
    return json.loads(_tube_section(name)), load_spec(CERTS / name / "gains.yaml")


@pytest.mark.parametrize(
    "name",
    [PAYLOAD, pytest.param(LEMNISCATE, marks=pytest.mark.slow)],  # 12 s: a slow test
)
def test_a_section_with_a_tube_verifies_and_says_which_proof_gives_each_bound(name: str) -> None:
    doc, spec = with_tube(name)
    checks, facts = verify_robust_section(spec, doc)
    assert facts is not None and facts.tube is not None
    assert facts.position_method == facts.heading_method == "tube"
    joined = " | ".join(checks)
    assert "periodic P(t) on 16 intervals" in joined
    assert "(tube) and |e13|" in joined
    # The tube's bound is the claim, and the claim is above the simulated worst of the box
    # (tests/analyses/test_robust.py compares it with the hand solution on the circle).
    assert facts.position_error == F(doc["robust"]["tube"]["position_error"])


def _scale_node(doc: dict[str, Any]) -> None:
    row = doc["robust"]["tube"]["candidate"]["nodes"][5][1]
    row[0] = scaled(row[0], F(2)) if row[0] != "0" else "1/1000"


def _drop_tube_field(key: str) -> Callable[[dict[str, Any]], None]:
    def edit(doc: dict[str, Any]) -> None:
        del doc["robust"]["tube"][key]

    return edit


def _tube_list(key: str, factor: Fraction) -> Callable[[dict[str, Any]], None]:
    def edit(doc: dict[str, Any]) -> None:
        doc["robust"]["tube"][key] = [scaled(x, factor) for x in doc["robust"]["tube"][key]]

    return edit


def _tube_matrix(
    key: str, k: int, i: int, j: int, factor: Fraction
) -> Callable[[dict[str, Any]], None]:
    def edit(doc: dict[str, Any]) -> None:
        M = doc["robust"]["tube"][key][k]
        M[i][j] = M[j][i] = scaled(M[i][j], factor) if M[i][j] != "0" else "1/10"

    return edit


def _tube_heading_level_at_rho(doc: dict[str, Any]) -> None:
    h = doc["robust"]["tube"]["heading"]
    h["level"] = q(Fraction(h["multiplier"]) / Fraction(h["alpha"]))


def _old_statement(doc: dict[str, Any]) -> None:
    from omnicert.certificate.format import ROBUST_STATEMENT_ELLIPSOID

    doc["robust"]["statement"] = ROBUST_STATEMENT_ELLIPSOID


TUBE_TAMPERS = [
    Tamper("tube candidate", _scale_node, "robust.tube.force_bound"),
    Tamper(
        "tube parameters",
        _set("robust.tube.candidate.parameters", ["wheel_inertia"]),
        "robust.tube.candidate.parameters: not the box's uncertain parameters",
    ),
    Tamper(
        "tube degree",
        _set("robust.tube.candidate.degree", 3),
        "robust.tube.candidate.nodes: not a list of 4",
    ),
    Tamper(
        "tube heading P",
        _set("robust.tube.heading.P.0.0", lambda x: scaled(x, F(1, 3))),
        "robust.tube.heading",
    ),
    Tamper(
        "tube heading level", _tube_heading_level_at_rho, "robust.tube.heading.level: not above μ/α"
    ),
    Tamper(
        "tube scale",
        _set("robust.tube.scale", lambda x: scaled(x, F(1, 2))),
        "robust.tube.P, Y, disturbance_multipliers: decrease condition",
    ),
    Tamper(
        "tube rate",
        _set("robust.tube.alpha", lambda x: scaled(x, F(4))),
        "robust.tube.P, Y, disturbance_multipliers: decrease condition",
    ),
    Tamper("tube P", _tube_matrix("P", 3, 0, 2, F(3)), "robust.tube."),
    Tamper("tube Y", _tube_matrix("Y", 2, 2, 2, F(1, 1000)), "robust.tube."),
    Tamper(
        "tube multipliers",
        _tube_list("disturbance_multipliers", F(1, 2)),
        "robust.tube.P, Y, disturbance_multipliers: decrease condition",
    ),
    Tamper(
        "tube force bound", _tube_list("force_bound", F(1, 2)), "robust.tube.force_bound: interval"
    ),
    Tamper(
        "tube yaw remainder",
        _tube_list("yaw_remainder", F(1, 2)),
        "robust.tube.yaw_remainder: interval",
    ),
    Tamper(
        "tube position bound",
        _set("robust.tube.position_error", lambda x: scaled(x, F(1, 2))),
        "robust.tube.position_error",
    ),
    Tamper(
        "tube heading bound",
        _set("robust.tube.heading_error", lambda x: scaled(x, F(1, 2))),
        "robust.tube.heading_error: not proved",
    ),
    Tamper(
        "claim below the tube",
        _set("robust.claim.position_error", lambda x: scaled(x, F(9, 10))),
        "robust.claim.position_error",
    ),
    Tamper(
        "tube unknown field", _set("robust.tube.trust_me", "1"), "robust.tube.trust_me: not a field"
    ),
    Tamper("tube missing field", _drop_tube_field("Y"), "robust.tube.Y: missing"),
    Tamper("statement without the tube", _old_statement, "robust.statement: not the statement"),
]


@pytest.mark.parametrize("tamper", TUBE_TAMPERS, ids=lambda t: t.element)
def test_each_tamper_of_the_tube_is_rejected(tamper: Tamper) -> None:
    doc, spec = with_tube(PAYLOAD)
    tamper.edit(doc)
    assert tamper.names in reject(doc, spec)


@pytest.mark.slow
def test_the_tube_heading_disturbance_below_the_defect_is_rejected() -> None:
    """On the lemniscate the heading defect is not 0: a heading tube for a tenth of it."""
    doc, spec = with_tube(LEMNISCATE)
    h = doc["robust"]["tube"]["heading"]
    h["disturbance_bound"] = scaled(h["disturbance_bound"], F(1, 10))
    assert "robust.tube.heading.disturbance_bound: below p3·sup|W_z|" in reject(doc, spec)


def test_a_tube_on_coupled_heading_gains_is_rejected() -> None:
    doc, _ = with_tube(LEMNISCATE)
    doc["spec"] = json.loads(load_spec(CERTS / LEMNISCATE / "gains.yaml").document)

    def coupled(data: dict[str, Any]) -> None:
        data["gains"]["K2"][0][2] = data["gains"]["K2"][2][0] = "1"

    reason = reject(doc, respec(doc, coupled))
    assert "robust.robust_stability" in reason or "heading channel is coupled" in reason


def test_every_tube_element_has_a_tamper() -> None:
    assert {t.element for t in TUBE_TAMPERS} >= {
        "tube candidate",
        "tube parameters",
        "tube heading P",
        "tube scale",
        "tube rate",
        "tube P",
        "tube Y",
        "tube multipliers",
        "tube force bound",
        "tube yaw remainder",
        "tube position bound",
        "tube heading bound",
    }


def test_a_section_whose_bounds_rest_on_the_tube_alone_verifies() -> None:
    """Without the ellipsoids (region, heading set, steady state), the tube proves the bounds
    and, entered from any start, covers the declared initial state; without the tube too,
    nothing proves them."""
    doc, spec = with_tube(PAYLOAD)
    for key in ("region", "heading", "steady"):
        doc["robust"][key] = None
    _, facts = verify_robust_section(spec, copy.deepcopy(doc))
    assert facts is not None and facts.position_method == "tube"
    assert facts.initial_error_inside
    doc["robust"]["tube"] = None
    assert "robust.steady: missing" in reject(doc, spec)
