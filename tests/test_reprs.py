"""The reprs of the public result types: one short line of decimals, and a small HTML table.

The expected lines are written from the inputs (the example's gains.yaml, hand-made results),
not copied from the code's output: a rational is shown as its decimal (9.58, not
``Fraction(479, 50)``), a diagonal gain as ``diag(...)``, a matrix never entry by entry.
"""

from __future__ import annotations

from fractions import Fraction

from flint import fmpq, fmpq_mat

from omnicert.analyses.records import AnalysisResult, LmiRecord, Status
from omnicert.api import load
from omnicert.certificate import CheckCertificate, ClaimKind, CoveredClaim, VerifyResult
from omnicert.pipeline.result import CheckResult
from omnicert.pipeline.verdict import Verdict, VerdictKind
from omnicert.proofs.common import CommonCertificate
from omnicert.proofs.periodic import ChordData, PeriodicCertificate
from omnicert.proofs.velocity_set import VelocitySet
from support import EXAMPLE, make_data


def _p6(value: Fraction) -> fmpq_mat:
    return fmpq_mat(6, 6, [fmpq(value.numerator, value.denominator) if i % 7 == 0 else 0
                           for i in range(36)])  # fmt: skip


def _no_exact_text(text: str) -> None:
    assert "Fraction(" not in text and "fmpq" not in text, text


def test_spec_is_one_line_of_decimals():
    spec = load(EXAMPLE)
    assert repr(spec) == (
        "Spec('paper-table1', circle of radius 0.5 m at 0.5 rad/s, tangent heading, "
        "K1=diag(200, 200, 200), K2=diag(200, 200, 100), R=diag(200, 200, 30))"
    )


def test_spec_with_a_full_gain_a_torque_limit_and_a_plant_box():
    data = make_data(
        gains={"K1": [[200, 1, 0], [1, 200, 0], [0, 0, Fraction(401, 2)]]},
        limits={"wheel_torque": Fraction(20)},
        plant={"mass": [Fraction(9), Fraction(12)]},
    )
    spec = load(data)
    assert repr(spec) == (
        "Spec('paper-table1', circle of radius 0.5 m at 0.5 rad/s, tangent heading, "
        "K1=[[200, 1, 0], [1, 200, 0], [0, 0, 200.5]], K2=diag(200, 200, 100), "
        "R=diag(200, 200, 30), |τ| ≤ 20 N m, plant box over mass)"
    )
    html = spec._repr_html_()
    assert "<table>" in html and "M_p = 9.58 kg" in html and "r = 0.03812 m" in html
    assert "mass ∈ [9, 12]" in html and "≤ 20 N m" in html
    _no_exact_text(html)


def test_verdict():
    v = Verdict(VerdictKind.CERTIFIED, ("lmi: certified at 0.108 1/s", "closed_form: at 0.0136"))
    assert repr(v) == "Verdict(CERTIFIED (exit 0): lmi: certified at 0.108 1/s (+1 more))"
    assert repr(Verdict(VerdictKind.NOT_CERTIFIED, ())) == "Verdict(NOT_CERTIFIED (exit 3))"
    long = Verdict(VerdictKind.REFUTED, ("simulation: " + "x" * 100,))
    assert repr(long) == f"Verdict(REFUTED (exit 1): simulation: {'x' * 47}…)"
    html = v._repr_html_()
    assert "Verdict: certified (exit 0)" in html
    assert html.count("<tr>") == 2


def _analysis(**changes: object) -> AnalysisResult:
    fields: dict[str, object] = {
        "name": "lmi",
        "sound": True,
        "status": Status.CERTIFIED,
        "reason": "common P at α = 1/3 1/s <here>",
        "margin": "α = 0.333 1/s",
        "record": LmiRecord.from_dict(
            {"decay_rate": Fraction(1, 3), "speed_margin": 16.9245, "verified": "exact"}
        ),
        "seconds": 1.25,
    }
    fields.update(changes)
    return AnalysisResult(**fields)  # type: ignore[arg-type]


def test_analysis_result():
    a = _analysis()
    assert repr(a) == "AnalysisResult('lmi', sound, certified, margin 'α = 0.333 1/s', 1.25 s)"
    html = a._repr_html_()
    assert "0.333333" in html and "16.9245" in html and "&lt;here&gt;" in html
    _no_exact_text(html)
    b = _analysis(name="simulation", sound=False, status=Status.SKIPPED, margin="not run",
                  seconds=0.0)  # fmt: skip
    assert repr(b) == "AnalysisResult('simulation', not sound, skipped, margin 'not run', 0 s)"


def test_check_result():
    spec = load(EXAMPLE)
    verdict = Verdict(VerdictKind.CERTIFIED, ("lmi: certified",))
    skipped = _analysis(name="robust", status=Status.SKIPPED)
    result = CheckResult(spec, (_analysis(), skipped), verdict, seconds=2.5)
    assert repr(result) == (
        "CheckResult('paper-table1': CERTIFIED (exit 0), 1 of 2 analyses run, 2.5 s)"
    )


def _common(**changes: object) -> CommonCertificate:
    fields: dict[str, object] = {
        "P": _p6(Fraction(1, 3)),
        "multipliers": (Fraction(1, 7),),
        "alpha": Fraction(1, 8),
        "e23_bound": Fraction(1, 2),
        "level": Fraction(1),
        "factors": (Fraction(1), Fraction(169245, 10000)),
        "velocities": VelocitySet("disc", radius=Fraction(1, 4), yaw=Fraction(1, 2)),
        "min_pivot": Fraction(1, 50000),
        "initial_error_inside": True,
        "torque_bound": Fraction(3048661, 10000),
    }
    fields.update(changes)
    return CommonCertificate(**fields)  # type: ignore[arg-type]


def test_common_certificate_shows_no_matrix_entry():
    cert = _common()
    assert repr(cert) == (
        "CommonCertificate(alpha=0.125 1/s, level=1, factors=[1, 16.9245], "
        "torque_bound=304.866 N m)"
    )
    local = _common(level=None, e23_bound=Fraction(0), factors=(Fraction(1),), torque_bound=None)
    assert repr(local) == (
        "CommonCertificate(alpha=0.125 1/s, level=local, factors=[1], torque_bound=None)"
    )
    html = cert._repr_html_()
    assert "6×6 exact rationals" in html and "disc of planar speed ≤ 0.25 m/s" in html
    assert "2e-05" in html  # the smallest pivot
    _no_exact_text(html)
    assert "1/3" not in html and "0.333" not in html  # no entry of P


def test_periodic_certificate_shows_no_matrix_entry():
    zero = (Fraction(0),) * 3
    chord = ChordData(
        phases=(Fraction(0), Fraction(1, 2), Fraction(1)),
        points=(zero, zero),
        remainders=(zero, zero),
        inv_h=(Fraction(2), Fraction(2)),
        inv_h_err=(Fraction(0), Fraction(0)),
    )
    P = (_p6(Fraction(1, 3)), _p6(Fraction(2, 3)))
    cert = PeriodicCertificate(
        chord=chord, P=P, Y=P, alpha=Fraction(1, 16), e23_bound=Fraction(0), level=None,
        min_pivot=Fraction(1, 3), initial_error_inside=None,
    )  # fmt: skip
    assert repr(cert) == (
        "PeriodicCertificate(alpha=0.0625 1/s, level=local, intervals=2, factors=[1], "
        "torque_bound=None)"
    )
    html = cert._repr_html_()
    assert "2 matrices P_k, 6×6 exact rationals" in html
    _no_exact_text(html)


def test_verify_result_and_covered_claims():
    rate = CoveredClaim(ClaimKind.RATE, "claim", "common", "rate 0.108353 1/s on Ω")
    torque = CoveredClaim(ClaimKind.TORQUE, "claim", "common", "every wheel torque ≤ 304.9 N m")
    local = CoveredClaim(ClaimKind.RATE, "further_proofs[0]", "common", "rate 0.2068 1/s (local)")
    valid = VerifyResult(True, "valid", ("S holds x2*", "P ≻ 0"), (rate, torque, local))
    assert repr(valid) == "VerifyResult(VALID: 3 claims covered (rate, torque); 2 checks)"
    assert repr(rate) == "CoveredClaim(rate by claim (common): rate 0.108353 1/s on Ω)"
    invalid = VerifyResult(False, "P is not positive definite", ("S holds x2*",))
    assert repr(invalid) == "VerifyResult(INVALID: P is not positive definite; 1 check)"
    html = valid._repr_html_()
    assert "Certificate VALID" in html and html.count("further_proofs[0]") == 1
    assert "P ≻ 0" in html
    assert "<th>claim</th>" in rate._repr_html_()


def test_check_certificate_does_not_print_its_document():
    doc = {"method": "common", "P": [["1/3"] * 6] * 6, "further_proofs": [{}, {}]}
    made = CheckCertificate(doc, "lmi", "")
    assert repr(made) == (
        "CheckCertificate(common certificate of the lmi record, main proof and 2 further)"
    )
    none = CheckCertificate(None, None, "no LMI certificate to write (the LMI did not certify)")
    assert repr(none) == (
        "CheckCertificate(no file: no LMI certificate to write (the LMI did not certify))"
    )
    robust = CheckCertificate({"method": "robust", "robust": {}}, "robust", "")
    assert repr(robust) == "CheckCertificate(robust certificate of the robust record)"


def test_a_real_check_and_verify_print_short_lines():
    import omnicert

    result = omnicert.check(EXAMPLE, analyses="closed_form")
    for obj in (result, result.spec, result.verdict, *result.analyses):
        text = repr(obj)
        assert "\n" not in text and len(text) < 220, text
        _no_exact_text(text)
        _no_exact_text(obj._repr_html_())
    assert repr(result).startswith("CheckResult('paper-table1': CERTIFIED (exit 0), 2 of 6")
