"""Sweep axes over the widths of ``plant:`` intervals: plant.P.lo, plant.P.hi and plant.P.rel.

Each point's box is checked against the hand value of the interval it should hold (the file's
robot value, the axis value, v(1 ± p)); no analysis runs here.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest

from omnicert.errors import InputError
from omnicert.sweeps.plan import plan_sweep, point_spec

ROOT = Path(__file__).resolve().parents[1]
PAPER = (ROOT / "certificates" / "paper-table1" / "gains.yaml").read_text()

F = Fraction


def _file(tmp_path: Path, extra: str = "") -> Path:
    path = tmp_path / "gains.yaml"
    path.write_text(PAPER + extra)
    return path


def _boxes(tmp_path: Path, vary: list[str], extra: str = "") -> list[tuple[tuple[str, F, F], ...]]:
    plan = plan_sweep(_file(tmp_path, extra), vary)
    out = []
    for i in range(plan.size):
        spec = point_spec(plan, i)
        assert spec.plant is not None
        out.append(spec.plant.intervals)
    return out


def test_the_payload_axis_creates_plant_from_the_exact_robot(tmp_path: Path) -> None:
    boxes = _boxes(tmp_path, ["plant.mass.hi=9.58,12,14.58"])
    assert boxes == [
        (("mass", F("9.58"), F("9.58")),),  # a zero-width box: the nominal robot
        (("mass", F("9.58"), F(12)),),
        (("mass", F("9.58"), F("14.58")),),
    ]


def test_a_relative_width_axis(tmp_path: Path) -> None:
    boxes = _boxes(tmp_path, ["plant.wheel_inertia.rel=0:0.2:3"])
    v = F("0.52")
    assert boxes == [
        (("wheel_inertia", v, v),),
        (("wheel_inertia", v * F("0.9"), v * F("1.1")),),
        (("wheel_inertia", v * F("0.8"), v * F("1.2")),),
    ]


def test_one_end_of_a_relative_entry_keeps_the_other(tmp_path: Path) -> None:
    extra = "plant:\n  wheel_inertia: {rel: 0.1}\n  mass: [9, 10]\n"
    boxes = _boxes(tmp_path, ["plant.wheel_inertia.hi=0.6,0.7", "plant.mass.lo=9.5"], extra)
    lo = F("0.52") * F("0.9")
    assert boxes == [
        (("mass", F("9.5"), F(10)), ("wheel_inertia", lo, F("0.6"))),
        (("mass", F("9.5"), F(10)), ("wheel_inertia", lo, F("0.7"))),
    ]


def test_both_ends_on_two_axes(tmp_path: Path) -> None:
    boxes = _boxes(tmp_path, ["plant.mass.lo=9,9.58", "plant.mass.hi=10,11"])
    assert [b[0][1:] for b in boxes] == [
        (F(9), F(10)),
        (F(9), F(11)),
        (F("9.58"), F(10)),
        (F("9.58"), F(11)),
    ]


@pytest.mark.parametrize(
    ("vary", "words"),
    [
        (["plant.mass.hi*=1,2"], "scale (*) does not apply"),
        (["plant.wheel_angle_deg.hi=31"], "unknown path"),
        (["plant.mass=1,2"], "vary a plant: interval as plant.mass.lo, .hi or .rel"),
        (["plant.mass.rel=0.1", "plant.mass.hi=11"], "two axes vary the same field"),
        (["plant.mass.hi=9"], "plant.mass: has lo > hi at sweep point 0 (plant.mass.hi=9)"),
    ],
)
def test_bad_plant_axes_are_input_errors(tmp_path: Path, vary: list[str], words: str) -> None:
    with pytest.raises(InputError) as err:
        plan_sweep(_file(tmp_path), vary)
    assert words in err.value.one_line()


def test_the_allowed_paths_name_the_plant_axes(tmp_path: Path) -> None:
    with pytest.raises(InputError) as err:
        plan_sweep(_file(tmp_path), ["nowhere=1,2"])
    assert "plant.P.lo, plant.P.hi, plant.P.rel (P: mass, yaw_inertia" in err.value.one_line()


@pytest.mark.slow
def test_payload_rows_carry_the_robust_bounds_that_check_reports(tmp_path: Path) -> None:
    """The robust columns of a row are check's record; the zero-width box has bound 0."""
    from omnicert import sweeps as sweep
    from omnicert.analyses.registry import record_value
    from omnicert.pipeline import check

    path = _file(tmp_path)
    plan = plan_sweep(path, ["plant.mass.hi=9.58,14.58"])
    sweep.run_sweep(plan, tmp_path / "out", executor=sweep.JoblibExecutor(1), report=False)
    rows = sorted(sweep.read_table(tmp_path / "out").to_pylist(), key=lambda r: r["point"])
    for i, row in enumerate(rows):
        record = check(point_spec(plan, i)).to_dict()["analyses"]["robust"]
        assert row["robust_status"] == record["status"] == "certified"
        for key in ("robust_stability.decay_rate", "ultimate_bound.position_error_mm"):
            column = "robust_" + key.rsplit(".", 1)[1]
            assert row[column] == pytest.approx(record_value(record, key), rel=1e-12)
    # The nominal robot alone (mass interval [9.58, 9.58]) has no mismatch, so no steady error;
    # 5 kg of payload leaves a positive bound.
    assert rows[0]["robust_position_error_mm"] == 0
    assert rows[1]["robust_position_error_mm"] > 0
