"""``omnicert tune``: the search space, the searches, the output files, and soundness.

The soundness test runs one real tune with a tiny budget on the cheapest case (a light robot
on a circle, decay-rate objective) and checks the tuned file with ``omnicert check`` and
``omnicert verify`` from scratch: the claimed objective must be what ``check`` reports.
"""

from __future__ import annotations

import json
import math
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from omnicert.cli import main
from omnicert.errors import InputError
from omnicert.tune.output import tuned_yaml
from omnicert.tune.search import Method, candidate_key, gains_text, run_search
from omnicert.tune.space import DEFAULT_BOUNDS, GainSpace, Structure, _correlation, read_bounds

LIGHT = """# A light robot on a circle: K1 low against R + K2, so the decay is slow.
name: light-circle
robot:
  mass: 2.5
  yaw_inertia: 0.03
  wheel_inertia: 0.05
  wheel_radius: 0.03
  wheel_distance: 0.12
gains:                    # hand-picked
  K1: [20, 20, 20]        # position gain
  K2: [200, 200, 100]
  R:  [200, 200, 30]
trajectory:
  type: circle
  radius: 0.5
  angular_rate: 1.0
  heading: tangent
"""

TABLE1 = {
    "K1": [["200", "0", "0"], ["0", "200", "0"], ["0", "0", "200"]],
    "K2": [["200", "0", "0"], ["0", "200", "0"], ["0", "0", "100"]],
    "R": [["200", "0", "0"], ["0", "200", "0"], ["0", "0", "30"]],
}


def _space(structure: Structure = Structure.DIAGONAL) -> GainSpace:
    return GainSpace(structure, read_bounds(None))


# --- the space ---------------------------------------------------------------------------


def test_table1_gains_are_a_fixed_point_of_the_space() -> None:
    space = _space()
    x = space.from_gains(TABLE1)
    assert x[0] == pytest.approx(math.log(200))
    assert gains_text(space.to_gains(x)) == TABLE1


def test_rounding_gives_four_significant_digits_within_bounds() -> None:
    space = _space()
    x = [math.log(123.456789)] * 3 + [math.log(0.2)] * 3 + [math.log(1e6)] * 3
    g = space.to_gains(x)
    assert g["K1"][0][0] == Decimal("123.5")
    assert g["K2"][1][1] == Decimal(1)  # below the default lower bound 1: clipped
    assert g["R"][2][2] == Decimal(2000)  # above the upper bound 2000: clipped
    assert (Fraction(1), Fraction(2000)) == DEFAULT_BOUNDS


@pytest.mark.parametrize("z", [(0.0, 0.0, 0.0), (0.9, -0.9, 0.9), (-0.94, 0.94, -0.94)])
def test_partial_correlations_give_a_definite_unit_diagonal_matrix(z: tuple[float, ...]) -> None:
    c = np.array(_correlation(*z))
    assert np.allclose(np.diag(c), 1.0)
    assert np.allclose(c, c.T)
    assert np.linalg.eigvalsh(c)[0] > 0
    if z == (0.0, 0.0, 0.0):
        assert np.allclose(c, np.eye(3))


def test_symmetric_candidates_are_exactly_positive_definite() -> None:
    from omnicert.core.gains import Definiteness, definiteness_problem

    space = _space(Structure.SYMMETRIC)
    rng = np.random.default_rng(3)
    lo, hi = space.box()
    for _ in range(20):
        g = space.to_gains(list(rng.uniform(lo, hi)))
        for m in g.values():
            exact = tuple(tuple(Fraction(v) for v in row) for row in m)
            assert definiteness_problem(exact, Definiteness.POSITIVE_DEFINITE) is None  # type: ignore[arg-type]


# --- bounds file ----------------------------------------------------------------------------


def test_bounds_file_per_gain_and_per_entry(tmp_path: Path) -> None:
    f = tmp_path / "b.yaml"
    f.write_text("K1: [10, 500]\nR: [[1, 2], [3, 4], [5, 6]]\n", "utf-8")
    b = read_bounds(f)
    assert b["K1"] == ((Fraction(10), Fraction(500)),) * 3
    assert b["R"][2] == (Fraction(5), Fraction(6))
    assert b["K2"] == (DEFAULT_BOUNDS,) * 3


@pytest.mark.parametrize(
    ("text", "line", "field"),
    [
        ("K1: [10, 500]\nK2: [0, 5]\n", 2, "K2"),
        ("K1: [10, 500]\nKK: [1, 5]\n", 2, "KK"),
        ("R: [[1, 2], [3, x], [5, 6]]\n", 1, "R[1][1]"),
        ("K1: [10]\n", 1, "K1"),
    ],
)
def test_bad_bounds_name_file_line_field(tmp_path: Path, text: str, line: int, field: str) -> None:
    f = tmp_path / "bounds.yaml"
    f.write_text(text, "utf-8")
    with pytest.raises(InputError) as info:
        read_bounds(f)
    msg = info.value.one_line()
    assert msg.startswith(f"{f}:{line}:"), msg
    assert f" {field}: " in msg, msg


def test_bad_bounds_exit_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "g.yaml").write_text(LIGHT, "utf-8")
    (tmp_path / "b.yaml").write_text("K2: [5, 1]\n", "utf-8")
    code = main(
        [
            "tune",
            str(tmp_path / "g.yaml"),
            "--bounds",
            str(tmp_path / "b.yaml"),
            "-o",
            str(tmp_path / "out"),
            "-q",
        ]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and "b.yaml:1:" in err[0] and "K2" in err[0]


def test_tracking_accuracy_without_a_plant_box_is_refused_with_the_reason(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "g.yaml").write_text(LIGHT, "utf-8")
    code = main(
        [
            "tune",
            str(tmp_path / "g.yaml"),
            "--maximize",
            "tracking_accuracy",
            "-o",
            str(tmp_path / "out"),
            "-q",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert "plant:" in err and "robust analysis" in err


# --- the searches, on a hand-solvable score ----------------------------------------------


def _bowl(target: float) -> tuple[list[int], object]:
    """Score = −Σ (ln g − ln target)²: its maximum is every gain equal to ``target``."""
    calls = [0]

    def score(gains: dict[str, list[list[Decimal]]]) -> tuple[float, float, bool, str, float]:
        calls[0] += 1
        s = -sum(
            (math.log(float(m[i][i])) - math.log(target)) ** 2
            for m in gains.values()
            for i in range(3)
        )
        return s, s, True, "bowl", 0.0

    return calls, score


def test_cma_climbs_the_bowl_and_beats_random_search() -> None:
    space = _space()
    x0 = space.from_gains(TABLE1)
    _, bowl = _bowl(50.0)
    cma_best = run_search(Method.CMA, space, x0, 60, 1, bowl).best()  # type: ignore[arg-type]
    rnd_best = run_search(Method.RANDOM, space, x0, 60, 1, bowl).best()  # type: ignore[arg-type]
    assert cma_best is not None and rnd_best is not None
    start = -9 * (math.log(200) - math.log(50)) ** 2 + 0.0  # hand value at Table 1
    assert cma_best.score > rnd_best.score > start - 100
    assert cma_best.score > start


@pytest.mark.parametrize("method", list(Method))
def test_search_is_a_function_of_the_seed_and_resume_replays(method: Method) -> None:
    space = _space()
    x0 = space.from_gains(TABLE1)
    _, bowl = _bowl(50.0)
    full = run_search(method, space, x0, 16, 7, bowl)  # type: ignore[arg-type]
    again = run_search(method, space, x0, 16, 7, bowl)  # type: ignore[arg-type]
    assert [e.gains for e in full.history] == [e.gains for e in again.history]
    first = run_search(method, space, x0, 8, 7, bowl)  # type: ignore[arg-type]
    calls, bowl2 = _bowl(50.0)
    known = {candidate_key(e.gains): e for e in first.history}
    resumed = run_search(method, space, x0, 16, 7, bowl2, known)  # type: ignore[arg-type]
    assert [e.gains for e in resumed.history] == [e.gains for e in full.history]
    assert calls[0] == 8  # only the evaluations the first run had not done


def test_ctrl_c_keeps_every_candidate_scored_so_far() -> None:
    space = _space()
    x0 = space.from_gains(TABLE1)
    _, bowl = _bowl(50.0)
    calls = [0]

    def interrupted(gains):  # type: ignore[no-untyped-def]
        calls[0] += 1
        if calls[0] == 5:
            raise KeyboardInterrupt
        return bowl(gains)  # type: ignore[operator]

    out = run_search(Method.CMA, space, x0, 16, 0, interrupted)
    assert out.interrupted
    assert len(out.history) == 4
    assert out.best() is not None


# --- the tuned file -------------------------------------------------------------------------


def test_tuned_yaml_keeps_comments_and_writes_exact_decimals(tmp_path: Path) -> None:
    from omnicert.input.load import load_spec

    new = dict(TABLE1)
    new["K1"] = [["216.7", "0", "0"], ["0", "0.001", "0"], ["0", "0", "1999"]]
    text = tuned_yaml(LIGHT, new)
    assert "# position gain" in text and text.startswith("# A light")
    # The gains line's comment spoke of the input's gains: it says they were tuned now.
    assert "gains:                    # tuned by omnicert tune (the input's: hand-picked)" in text
    f = tmp_path / "t.yaml"
    f.write_text(text, "utf-8")
    spec = load_spec(f)
    assert spec.gains.K1[0][0] == Fraction(2167, 10)
    assert spec.gains.K1[1][1] == Fraction(1, 1000)
    full = dict(TABLE1)
    full["R"] = [["200", "1.5", "0"], ["1.5", "200", "0"], ["0", "0", "30"]]
    spec2 = load_spec_text(tmp_path, tuned_yaml(LIGHT, full))
    assert spec2.gains.R[0][1] == spec2.gains.R[1][0] == Fraction(3, 2)


def load_spec_text(tmp_path: Path, text: str):  # type: ignore[no-untyped-def]
    from omnicert.input.load import load_spec

    f = tmp_path / "u.yaml"
    f.write_text(text, "utf-8")
    return load_spec(f)


# --- soundness: a real tune, re-checked from scratch ------------------------------------


def test_tuned_objective_is_what_check_reports(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = tmp_path / "gains.yaml"
    src.write_text(LIGHT, "utf-8")
    out = tmp_path / "tuned"
    code = main(
        [
            "tune",
            str(src),
            "--maximize",
            "decay_rate",
            "--budget",
            "6",
            "--seed",
            "0",
            "-o",
            str(out),
            "-q",
        ]
    )
    capsys.readouterr()
    assert code == 0
    for name in ("gains.yaml", "certificate.json", "report.html", "convergence.svg", "tune.json"):
        assert (out / name).is_file(), name
    journal = json.loads((out / "tune.json").read_text("utf-8"))
    claimed = journal["tuned"]["claimed_objective"]
    assert len(journal["history"]) == 6
    assert claimed > journal["start"]["objective"]
    # Hand value: the start's slowest mode of d1 s² + (R + K2) s + (1 + K1) is overdamped with
    # rate ≈ (1 + K1)/(R + K2) = 21/400; no certificate may exceed the true rate.
    assert journal["start"]["objective"] <= journal["start"]["true_rate"] < 0.06
    # From scratch: omnicert check on the written file reports exactly the claimed objective.
    assert main(["check", str(out / "gains.yaml"), "--format", "json", "-q"]) == 0
    doc = json.loads(capsys.readouterr().out)
    rates = [
        doc["analyses"][n]["decay_rate"]
        for n in ("lmi", "closed_form_corrected")
        if doc["analyses"][n]["status"] == "certified"
    ]
    assert max(rates) == claimed
    assert main(["verify", str(out / "certificate.json"), "--spec", str(out / "gains.yaml")]) == 0
    text = (out / "gains.yaml").read_text("utf-8")
    assert "# position gain" in text
    html = (out / "report.html").read_text("utf-8")
    assert "light-circle" in html and "<svg" in html
    # A second run into the same folder without --resume is refused (exit 2).
    capsys.readouterr()
    assert main(["tune", str(src), "--budget", "6", "-o", str(out), "-q"]) == 2


@pytest.mark.slow
def test_tracking_accuracy_is_the_robust_bound_check_certifies(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """On certificates/paper-payload: the objective is the robust bound, minimised; the tuned
    file's bound is below the start's and is what ``check`` reports from scratch."""
    src = Path(__file__).resolve().parents[1] / "certificates" / "paper-payload" / "gains.yaml"
    out = tmp_path / "tuned"
    args = ["tune", str(src), "--maximize", "tracking_accuracy", "--budget", "4", "-o", str(out)]
    code = main([*args, "-q"])
    capsys.readouterr()
    journal = json.loads((out / "tune.json").read_text("utf-8"))
    start = journal["start"]["objective"]
    # The start's bound: the hand solution on this circle, 2.2243684 mm, and 10⁻⁴ above
    # (tests/analyses/test_robust.py), every candidate's value a bound in metres.
    assert 0.0022243684 <= start <= 0.0022243684 * (1 + 1e-4)
    assert journal["settings"]["scoring"] == "robust"
    assert all(e["value"] is None or e["value"] > 0 for e in journal["history"])
    assert code in (0, 3)
    if code == 0:
        claimed = journal["tuned"]["claimed_objective"]
        assert claimed < start
        assert main(["check", str(out / "gains.yaml"), "--format", "json", "-q"]) == 0
        doc = json.loads(capsys.readouterr().out)
        assert doc["analyses"]["robust"]["ultimate_bound"]["position_error"] == claimed
